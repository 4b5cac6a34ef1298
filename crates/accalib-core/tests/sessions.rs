//! Several recordings of one unit, rows of a recording, the hold-out error, and tables of poses
//! without directions (docs/method.md 8.2, 8.3): a three-log session with jumping epochs
//! calibrated from two logs and scored on the third; pre-averaged poses in ADC counts and
//! labelled samples calibrated with the `auto` plan.

mod common;

use accalib_core::io::{read_sample_table, write_recording_csv};
use accalib_core::recording::{
    Intervals, RawUnits, ReadOptions, RecordingSource, RowRange, SegmentOptions,
    calibrate_recordings, calibrate_table, holdout_error, source_for_path,
};
use accalib_core::simulate::{Rng, SessionOptions, SimulatedSession, simulate_session};
use accalib_core::{CalibrateRequest, Noise, Plan, PlanChoice, PriorBudget, Sample, Simulation};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("accalib-sessions-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn poses(rng: &mut Rng, n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|_| {
            let v = nalgebra::Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            [v.x, v.y, v.z]
        })
        .collect()
}

/// One hand-held log of the unit of `seed`: its own poses, epoch times from `epoch`.
fn log(
    dir: &Path,
    name: &str,
    seed: u64,
    poses: Vec<[f64; 3]>,
    epoch: f64,
) -> (PathBuf, SimulatedSession) {
    let sim = Simulation::rough_stand(Plan::optimal18(), seed)
        .noise(Noise::Gaussian { sigma: 2e-4 })
        .stand_error(0.0);
    let s = simulate_session(&sim, &SessionOptions::default().poses(Some(poses))).unwrap();
    let times: Vec<f64> = s.times.iter().map(|t| epoch + t).collect();
    let p = dir.join(name);
    let mut f = std::fs::File::create(&p).unwrap();
    write_recording_csv(&mut f, &times, &s.readings).unwrap();
    (p, s)
}

fn request() -> CalibrateRequest {
    CalibrateRequest::default().budget(Some(PriorBudget::default().noise(3e-5)))
}

#[test]
fn three_logs_with_jumping_epochs_calibrate_on_two_and_score_on_the_third() {
    let dir = scratch("three");
    let mut rng = Rng::new(77);
    let epoch = 1_733_050_000.0;
    let (a, sa) = log(&dir, "a.csv", 40, poses(&mut rng, 16), epoch);
    let (b, sb) = log(&dir, "b.csv", 40, poses(&mut rng, 16), epoch + 2_000.0);
    let (c, sc) = log(&dir, "c.csv", 40, poses(&mut rng, 16), epoch + 4_137.5);
    assert_eq!(sa.truth, sb.truth);
    assert_eq!(sa.truth, sc.truth);
    let sources: Vec<RecordingSource<'static>> = [&a, &b]
        .iter()
        .map(|p| source_for_path(p, &ReadOptions::default()).unwrap())
        .collect();
    let labels = vec!["a.csv".to_string(), "b.csv".to_string()];
    let cals = calibrate_recordings(
        &sources,
        &labels,
        &Intervals::Detect(SegmentOptions::default()),
        &PlanChoice::Auto,
        RawUnits::Physical,
        sa.g_assumed,
        &request(),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(cals.len(), 1);
    let rc = &cals[0].result;
    // 32 poses, none made of the 2,000 s gap: every kept segment inside one file's own span.
    assert_eq!(rc.matched.coverage.len(), 32, "{:?}", rc.matched.notes);
    let (ta, tb) = (epoch + sa.times[sa.times.len() - 1], epoch + 2_000.0);
    for s in rc.matched.segmentation.kept() {
        assert!(
            s.end_s <= ta || s.start_s >= tb,
            "{} .. {}",
            s.start_s,
            s.end_s
        );
    }
    assert!(
        rc.matched.notes[0].contains("recording `a.csv`: candidate segments 1–"),
        "{:?}",
        rc.matched.notes
    );
    let cal = &rc.calibration;
    let e = common::errors(&cal.parameters, &sa.truth);
    assert!(e[0] < 2e-4 && e[1] < 3e-4 && e[2] < 3e-4, "{e:?}");
    // The hold-out error on the third log: |c|/g' − 1 over its static windows.
    let third = source_for_path(&c, &ReadOptions::default()).unwrap();
    let score = holdout_error(
        &third,
        "c.csv",
        None,
        &cal.model,
        cal.g,
        &Intervals::Detect(SegmentOptions::default()),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(score.windows, 16);
    // By hand: the windows' means corrected, the same figure.
    let by_hand =
        (score.residuals.iter().map(|r| r.2 * r.2).sum::<f64>() / score.windows as f64).sqrt();
    assert_eq!(score.rms, by_hand);
    assert!(
        score.rms < 1e-4 && score.worst < 3e-4,
        "{}",
        score.describe()
    );
    // An uncalibrated model does much worse on the same windows.
    let raw = holdout_error(
        &third,
        "c.csv",
        None,
        &accalib_core::TriadModel::identity(),
        cal.g,
        &Intervals::Detect(SegmentOptions::default()),
        &mut |_| {},
    )
    .unwrap();
    assert!(raw.rms > 10.0 * score.rms, "{} vs {}", raw.rms, score.rms);
}

#[test]
fn a_stand_plan_recorded_twice_in_two_files_averages_each_position() {
    let dir = scratch("twice");
    let sim = Simulation::rough_stand(Plan::six(), 21).noise(Noise::Gaussian { sigma: 2e-4 });
    let mut sources = Vec::new();
    let mut g = 0.0;
    for (k, epoch) in [1_733_050_000.0, 1_733_059_000.0].iter().enumerate() {
        let s = simulate_session(&sim, &SessionOptions::default()).unwrap();
        g = s.g_assumed;
        let times: Vec<f64> = s.times.iter().map(|t| epoch + t).collect();
        let p = dir.join(format!("six{k}.csv"));
        write_recording_csv(std::fs::File::create(&p).unwrap(), &times, &s.readings).unwrap();
        sources.push(source_for_path(&p, &ReadOptions::default()).unwrap());
    }
    let rc = calibrate_recordings(
        &sources,
        &["six0.csv".into(), "six1.csv".into()],
        &Intervals::Detect(SegmentOptions::default()),
        &PlanChoice::Plan(Plan::six()),
        RawUnits::Physical,
        g,
        &request(),
        &mut |_| {},
    )
    .unwrap()
    .remove(0)
    .result;
    assert!(
        rc.matched.coverage.iter().all(|c| c.len() == 2),
        "{:?}",
        rc.matched.coverage
    );
    assert!(
        rc.matched
            .notes
            .iter()
            .any(|n| n.contains("recorded again in another recording")),
        "{:?}",
        rc.matched.notes
    );
    // Within one file a position may not come back.
    let one = calibrate_recordings(
        &sources[..1],
        &[],
        &Intervals::Detect(SegmentOptions::default()),
        &PlanChoice::Plan(Plan::six()),
        RawUnits::Physical,
        g,
        &request(),
        &mut |_| {},
    )
    .unwrap();
    assert!(one[0].result.matched.coverage.iter().all(|c| c.len() == 1));
}

#[test]
fn rows_of_one_recording_calibrate_and_the_rest_scores() {
    let dir = scratch("rows");
    let mut rng = Rng::new(5);
    let (p, s) = log(&dir, "one.csv", 41, poses(&mut rng, 36), 0.0);
    let whole = source_for_path(&p, &ReadOptions::default()).unwrap();
    let first = whole
        .clone()
        .rows(&"..60%".parse::<RowRange>().unwrap())
        .unwrap();
    let rest = whole
        .clone()
        .rows(&"60%..".parse::<RowRange>().unwrap())
        .unwrap();
    let n = s.times.len();
    assert_eq!(first.first_row(), 0);
    assert_eq!(rest.first_row(), (0.6 * n as f64).floor() as usize);
    let cal = calibrate_recordings(
        std::slice::from_ref(&first),
        &[],
        &Intervals::Detect(SegmentOptions::default()),
        &PlanChoice::Auto,
        RawUnits::Physical,
        s.g_assumed,
        &request(),
        &mut |_| {},
    )
    .unwrap()
    .remove(0)
    .result
    .calibration;
    let score = holdout_error(
        &rest,
        "one.csv rows 60%..",
        None,
        &cal.model,
        cal.g,
        &Intervals::Detect(SegmentOptions::default()),
        &mut |_| {},
    )
    .unwrap();
    assert!(
        score.windows >= 10 && score.rms < 1e-4,
        "{}",
        score.describe()
    );
    // A range beyond the recording is refused with its size.
    let bad = whole.rows(&RowRange::rows(10_000_000, 10_000_001)).unwrap();
    let e = accalib_core::recording::for_each_record(&bad, |_, _| Ok(true))
        .unwrap_err()
        .to_string();
    assert!(e.contains(&format!("({n} rows")), "{e}");
}

#[test]
fn pre_averaged_poses_in_counts_and_labelled_samples_calibrate_with_auto() {
    let dir = scratch("poses");
    let mut rng = Rng::new(9);
    let sim = Simulation::rough_stand(Plan::optimal18(), 12)
        .noise(Noise::Gaussian { sigma: 2e-4 })
        .stand_error(0.0);
    let s = simulate_session(
        &sim,
        &SessionOptions::default().poses(Some(poses(&mut rng, 30))),
    )
    .unwrap();
    // The hand-cut means of the poses, as ADC counts (32768 + 414 counts per m/s²).
    let k = 414.0 * 9.80665 / s.g_assumed;
    let mut text = String::from("# poses averaged by the lab's script\nax ay az\n");
    for m in &s.hand_cut {
        text.push_str(&format!(
            "{} {} {}\n",
            32768.0 + k * m[0],
            33100.0 + k * m[1],
            32400.0 + k * m[2]
        ));
    }
    let p = dir.join("poses.txt");
    std::fs::write(&p, text).unwrap();
    let table = read_sample_table(&p, &ReadOptions::default()).unwrap();
    assert!(!table.labelled);
    assert_eq!(table.samples.len(), 30);
    let e = calibrate_table(&table.samples, None, RawUnits::Physical, 1.0, &request())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("30 positions") && e.contains("plan `auto`"),
        "{e}"
    );
    let tc = calibrate_table(
        &table.samples,
        Some(&PlanChoice::Auto),
        RawUnits::Physical,
        1.0,
        &request(),
    )
    .unwrap();
    assert_eq!(tc.plan, "auto");
    assert!(
        tc.notes.iter().any(|n| n.contains("only means are given")),
        "{:?}",
        tc.notes
    );
    assert!(
        tc.notes.iter().any(|n| n.contains("raw units: coarse fit")),
        "{:?}",
        tc.notes
    );
    for i in 0..3 {
        let off = [32768.0, 33100.0, 32400.0][i];
        let b = tc.calibration.parameters.bias[i];
        assert!(
            (b - (off + k * s.truth.bias[i])).abs() < 0.5,
            "bias {i}: {b}"
        );
    }
    // Labelled samples: a position number and three readings per row, no directions.
    let mut text = String::from("position,a1,a2,a3\n");
    let mut samples = Vec::new();
    for (pos, m) in s.hand_cut.iter().enumerate() {
        for j in 0..40 {
            let w = 2e-4 * ((j * 7 + pos) as f64).sin();
            let r = [m[0] + w, m[1] - w, m[2] + 0.5 * w];
            text.push_str(&format!("{},{},{},{}\n", pos + 1, r[0], r[1], r[2]));
            samples.push(Sample {
                position: pos + 1,
                reading: r,
                direction: None,
            });
        }
    }
    let p = dir.join("labelled.csv");
    std::fs::write(&p, text).unwrap();
    let table = read_sample_table(&p, &ReadOptions::default()).unwrap();
    assert!(table.labelled);
    assert_eq!(table.samples, samples);
    let tc = calibrate_table(
        &table.samples,
        Some(&PlanChoice::Auto),
        RawUnits::Physical,
        s.g_assumed,
        &request(),
    )
    .unwrap();
    assert!(
        !tc.notes.iter().any(|n| n.contains("only means")),
        "{:?}",
        tc.notes
    );
    assert!(
        tc.observations
            .positions()
            .iter()
            .all(|p| p.samples == 40 && p.noise.is_some())
    );
    let e = common::errors(&tc.calibration.parameters, &s.truth);
    assert!(e[0] < 3e-4 && e[1] < 5e-4 && e[2] < 5e-4, "{e:?}");
}
