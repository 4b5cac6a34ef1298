//! Continuous recordings (issue 6): segments found and matched, the calibration as accurate as
//! from hand-cut means, ADC counts, the `auto` plan, and every rejection with its message.

mod common;

use accalib_core::PlanChoice;
use accalib_core::recording::{BinaryType, RecordingSource};
use accalib_core::recording::{
    RawUnits, SegmentOptions, SegmentStatus, calibrate_recording, detect, match_segments,
};
use accalib_core::simulate::{Adc, Rng, SessionOptions, SimulatedSession, simulate_session};
use accalib_core::{
    CalibrateRequest, Error, Noise, Observations, Plan, PriorBudget, Simulation, calibrate,
};
use common::errors;

fn sim(plan: Plan, seed: u64) -> Simulation {
    Simulation::rough_stand(plan, seed).noise(Noise::Gaussian { sigma: 2e-4 })
}

fn memory(s: &SimulatedSession) -> RecordingSource<'_> {
    RecordingSource::Memory {
        readings: &s.readings,
        times: Some(&s.times),
        rate_hz: None,
    }
}

fn request() -> CalibrateRequest {
    // Per position mean of ~400 samples of σ = 2e-4 g: |noise| well below 3e-5 g.
    CalibrateRequest::default().budget(Some(PriorBudget::default().noise(3e-5)))
}

/// Segments matched to the right positions; calibration errors against hand-cut means.
fn check_session(plan: Plan, seeds: std::ops::Range<u64>) -> (usize, usize, f64) {
    let mut correct = 0;
    let mut total = 0;
    let mut worst_excess: f64 = 0.0;
    for seed in seeds {
        total += 1;
        let s = simulate_session(&sim(plan.clone(), seed), &SessionOptions::default()).unwrap();
        let Ok(rc) = calibrate_recording(
            &memory(&s),
            &PlanChoice::Plan(plan.clone()),
            RawUnits::Physical,
            s.g_assumed,
            &SegmentOptions::default(),
            &request(),
        ) else {
            continue;
        };
        // Every kept segment lies inside the dwell of the position it was matched to.
        let ok = rc.matched.segmentation.kept().all(|seg| {
            let p = seg.position.unwrap();
            let (_, a, b) = s.dwells[p - 1];
            seg.start_s >= a && seg.end_s <= b
        }) && rc.matched.coverage.iter().all(|c| !c.is_empty());
        if !ok {
            continue;
        }
        correct += 1;
        let hand = Observations::from_means(&plan, &s.hand_cut, s.g_assumed).unwrap();
        let reference = calibrate(&hand, &request()).unwrap();
        let e_rec = errors(&rc.calibration.parameters, &s.truth);
        let e_hand = errors(&reference.parameters, &s.truth);
        for k in 0..3 {
            worst_excess = worst_excess.max(e_rec[k] - e_hand[k]);
        }
    }
    (correct, total, worst_excess)
}

#[test]
fn optimal18_sessions_are_segmented_and_matched() {
    let (correct, total, excess) = check_session(Plan::optimal18(), 0..100);
    eprintln!(
        "optimal18: {correct}/{total} sessions matched; worst excess error over hand-cut {excess:.2e}"
    );
    assert!(correct as f64 >= 0.99 * total as f64);
    assert!(
        excess < 2e-5,
        "recording calibration worse than hand-cut by {excess:e}"
    );
}

#[test]
fn six_position_sessions_are_segmented_and_matched() {
    let (correct, total, excess) = check_session(Plan::six(), 100..200);
    eprintln!(
        "six: {correct}/{total} sessions matched; worst excess error over hand-cut {excess:.2e}"
    );
    assert!(correct as f64 >= 0.99 * total as f64);
    assert!(excess < 2e-5, "{excess:e}");
}

#[test]
fn adc_counts_calibrate_as_well_as_physical_units() {
    for seed in 0..10 {
        let s = sim(Plan::optimal18(), 300 + seed);
        let phys = simulate_session(&s, &SessionOptions::default()).unwrap();
        let adc = Adc {
            offset: [20_000.0, -15_000.0, 31_000.0],
            counts_per_g: 4096.0,
            quantize: false,
        };
        let counts = simulate_session(&s, &SessionOptions::default().adc(Some(adc))).unwrap();
        let rp = calibrate_recording(
            &memory(&phys),
            &PlanChoice::Plan(Plan::optimal18()),
            RawUnits::Physical,
            phys.g_assumed,
            &SegmentOptions::default(),
            &request(),
        )
        .unwrap();
        let rc = calibrate_recording(
            &memory(&counts),
            &PlanChoice::Plan(Plan::optimal18()),
            RawUnits::Auto,
            phys.g_assumed,
            &SegmentOptions::default(),
            &request(),
        )
        .unwrap();
        let cp = &rp.calibration.parameters;
        let cc = &rc.calibration.parameters;
        // Biases in counts: truth = offset + 4096 · bias/g; scale errors relative to the coarse
        // common scale; skew angles are unit-free.
        let scale = rc.matched.g;
        for i in 0..3 {
            let bias_truth_counts = adc.offset[i] + 4096.0 * phys.truth.bias[i] / s.g;
            let e_counts = (cc.bias[i] - bias_truth_counts).abs() / scale;
            let e_phys = (cp.bias[i] - phys.truth.bias[i]).abs() / phys.g_assumed;
            assert!(
                e_counts < e_phys + 2e-5,
                "seed {seed} bias {i}: counts {e_counts:e} vs physical {e_phys:e}"
            );
            let e_skew_c = (cc.skew_rad[i].unwrap() - phys.truth.skew_rad[i]).abs();
            let e_skew_p = (cp.skew_rad[i].unwrap() - phys.truth.skew_rad[i]).abs();
            assert!(
                e_skew_c < e_skew_p + 2e-5,
                "seed {seed} skew {i}: {e_skew_c:e} vs {e_skew_p:e}"
            );
            // Scale factor in counts per g: 4096 (1 + k). In counts the norm itself defines the
            // unit, so no g' error enters (the physical calibrate carries ε_g relative to g').
            let sf_c = scale * (1.0 + cc.scale_error[i]);
            let sf_truth = 4096.0 * (1.0 + phys.truth.scale_error[i]);
            let e_sf = (sf_c / sf_truth - 1.0).abs();
            let e_k = (cp.scale_error[i] - phys.truth.scale_error_relative_to_assumed_g()[i]).abs();
            assert!(
                e_sf < e_k + 2e-5,
                "seed {seed} scale {i}: {e_sf:e} vs {e_k:e}"
            );
        }
    }
}

#[test]
fn auto_plan_recovers_a_hand_held_session() {
    for seed in 0..8u64 {
        let mut rng = Rng::new(500 + seed);
        let n = 20 + (seed as usize * 3) % 21;
        let poses: Vec<[f64; 3]> = (0..n)
            .map(|_| {
                let v =
                    nalgebra::Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
                [v.x, v.y, v.z]
            })
            .collect();
        let s = simulate_session(
            &sim(Plan::optimal18(), 600 + seed).stand_error(0.0),
            &SessionOptions::default().poses(Some(poses)),
        )
        .unwrap();
        let rc = calibrate_recording(
            &memory(&s),
            &PlanChoice::Auto,
            RawUnits::Physical,
            s.g_assumed,
            &SegmentOptions::default(),
            &request(),
        )
        .unwrap();
        assert_eq!(
            rc.matched.coverage.len(),
            n,
            "seed {seed}: {}",
            rc.matched.segmentation.summary()
        );
        let factors = rc
            .matched
            .plan_factors
            .as_ref()
            .and_then(|b| b.factors())
            .expect("auto plan factors");
        assert!(
            factors
                .iter()
                .all(|f| f.is_some_and(|v| v > 0.0 && v < 100.0)),
            "seed {seed}: {factors:?}"
        );
        let cal = &rc.calibration;
        let g = cal.guaranteed.as_ref().unwrap();
        for i in 0..3 {
            let eb = (cal.parameters.bias[i] - s.truth.bias[i]).abs();
            let ek = (cal.parameters.scale_error[i] - s.truth.scale_error[i]).abs();
            let ep = (cal.parameters.skew_rad[i].unwrap() - s.truth.skew_rad[i]).abs();
            assert!(
                eb <= g.bias[i].unwrap()
                    && ek <= g.scale_error[i].unwrap()
                    && ep <= g.skew_rad[i].unwrap(),
                "seed {seed}: errors outside the guaranteed intervals"
            );
            assert!(
                eb / s.g_assumed < 2e-4 && ek < 3e-4 && ep < 3e-4,
                "seed {seed}: errors {eb:e} {ek:e} {ep:e}"
            );
        }
    }
}

#[test]
fn auto_plan_near_the_six_faces_warns_and_names_the_poses_to_add() {
    // Poses within 2° of the six faces: the cross terms are determined, but weakly. The
    // matching warns with each weak parameter's LP factor and the pose that would help
    // (docs/method.md 3.7); it no longer refuses (issue 9).
    let mut rng = Rng::new(77);
    let mut poses = Vec::new();
    for n in Plan::six().directions() {
        for _ in 0..4 {
            let axis = nalgebra::Vector3::new(
                rng.symmetric(0.03),
                rng.symmetric(0.03),
                rng.symmetric(0.03),
            );
            let v = nalgebra::Rotation3::new(axis) * nalgebra::Vector3::from(n);
            poses.push([v.x, v.y, v.z]);
        }
    }
    let s = simulate_session(
        &sim(Plan::six(), 78).stand_error(0.0),
        &SessionOptions::default().poses(Some(poses)),
    )
    .unwrap();
    let seg = detect(&memory(&s), &SegmentOptions::default()).unwrap();
    let m = match_segments(seg, &PlanChoice::Auto, RawUnits::Physical, s.g_assumed).unwrap();
    let weak: Vec<&str> = m
        .factor_warnings
        .iter()
        .map(|w| w.parameter.name())
        .collect();
    assert_eq!(weak, ["skew_12", "skew_13", "skew_23"], "{:?}", m.notes);
    for w in &m.factor_warnings {
        assert!(w.factor > accalib_core::recording::WEAK_FACTOR);
        // The pose to add tilts the two axes of the pair (near 45° to the vertical).
        let (i, j) = w.parameter.pair().unwrap();
        assert!(
            w.add_pose[i].abs() > 0.5 && w.add_pose[j].abs() > 0.5,
            "{}",
            w.describe()
        );
        assert!(m.notes.iter().any(|n| n == &w.describe()));
    }
    assert!(
        m.notes
            .iter()
            .any(|n| n.contains("skew_12 is weakly determined by these poses"))
    );
}

#[test]
fn auto_plan_of_the_six_faces_only_names_the_skew_angles() {
    // Two dwells on each face and nothing else: the corrected directions are a rotated set of
    // faces, which cannot determine the cross terms; named, not "diverged".
    let faces: Vec<[f64; 3]> = Plan::six()
        .directions()
        .iter()
        .flat_map(|n| [*n, *n])
        .collect();
    let s = simulate_session(
        &sim(Plan::six(), 14).stand_error(0.0),
        &SessionOptions::default().poses(Some(faces)),
    )
    .unwrap();
    let e = calibrate_recording(
        &memory(&s),
        &PlanChoice::Auto,
        RawUnits::Physical,
        s.g_assumed,
        &SegmentOptions::default(),
        &CalibrateRequest::default(),
    )
    .unwrap_err();
    match &e {
        Error::NotIdentifiable { parameters, reason } => {
            assert!(
                parameters.iter().all(|p| p.starts_with("skew_")),
                "{parameters:?}"
            );
            assert!(reason.contains("do not determine them"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn auto_plan_refuses_rank_deficient_poses() {
    // Static poses whose directions all lie in one plane (n3 = 0): H(n) is rank deficient and
    // the parameters out of the plane are named.
    use accalib_core::recording::{Segment, Segmentation};
    let segments: Vec<Segment> = (0..12)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / 12.0;
            Segment {
                index: k + 1,
                start_s: 10.0 * k as f64,
                end_s: 10.0 * k as f64 + 5.0,
                samples: 500,
                mean: [9.81 * t.cos(), 9.81 * t.sin(), 0.0],
                spread: [1e-3; 3],
                status: SegmentStatus::Kept,
                position: None,
                noise: None,
            }
        })
        .collect();
    let seg = Segmentation {
        segments,
        noise_floor: 1e-3,
        floor_source: accalib_core::recording::FloorSource::Quantile,
        threshold: 4e-3,
        windows: 480,
        samples: 12_000,
        duration_s: 120.0,
        norm_trace: Vec::new(),
    };
    match match_segments(seg, &PlanChoice::Auto, RawUnits::Physical, 9.81) {
        Err(Error::NotIdentifiable { parameters, reason }) => {
            assert_eq!(
                parameters,
                ["bias_3", "scale_error_3", "skew_13", "skew_23"],
                "{reason}"
            );
            assert!(reason.contains("rank deficient"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn quantised_counts_without_noise_are_still_segmented() {
    let adc = Adc {
        offset: [2000.0, -1500.0, 800.0],
        counts_per_g: 4096.0,
        quantize: true,
    };
    let s = simulate_session(
        &sim(Plan::six(), 5).noise(Noise::None),
        &SessionOptions::default().adc(Some(adc)),
    )
    .unwrap();
    let seg = detect(&memory(&s), &SegmentOptions::default()).unwrap();
    assert_eq!(seg.kept().count(), 6, "{}", seg.summary());
    assert!(
        seg.noise_floor >= 0.5,
        "floor {} below half a count",
        seg.noise_floor
    );
}

#[test]
fn session_options_are_validated() {
    let base = sim(Plan::six(), 1);
    for bad in [
        SessionOptions::default().settle_s(0.0),
        SessionOptions::default().dwell_jitter_s(f64::NAN),
        SessionOptions::default().dwell_s(1e300),
        SessionOptions::default().poses(Some(vec![[0.0, 0.0, 0.0]])),
        SessionOptions::default().adc(Some(Adc {
            offset: [0.0; 3],
            counts_per_g: -1.0,
            quantize: false,
        })),
    ] {
        assert!(
            matches!(
                simulate_session(&base, &bad),
                Err(Error::InvalidOption { .. })
            ),
            "{bad:?}"
        );
    }
}

#[test]
fn a_recording_with_no_rest_at_all() {
    // Continuous slow tumbling: never still.
    let times: Vec<f64> = (0..6000).map(|i| i as f64 * 0.01).collect();
    let readings: Vec<[f64; 3]> = times
        .iter()
        .map(|t| {
            [
                9.81 * (0.7 * t).cos(),
                9.81 * (0.7 * t).sin() * (0.3 * t).cos(),
                9.81 * (0.7 * t).sin() * (0.3 * t).sin(),
            ]
        })
        .collect();
    let src = RecordingSource::Memory {
        readings: &readings,
        times: Some(&times),
        rate_hz: None,
    };
    let seg = detect(&src, &SegmentOptions::default()).unwrap();
    let e = match_segments(
        seg,
        &PlanChoice::Plan(Plan::six()),
        RawUnits::Physical,
        9.81,
    )
    .unwrap_err();
    assert!(e.to_string().contains("no rest at all"), "{e}");
}

#[test]
fn too_few_static_segments_say_what_was_seen() {
    let mut s = simulate_session(&sim(Plan::six(), 1), &SessionOptions::default()).unwrap();
    let cut = s.dwells[3].1;
    let keep = s.times.iter().take_while(|t| **t < cut).count();
    s.times.truncate(keep);
    s.readings.truncate(keep);
    let seg = detect(&memory(&s), &SegmentOptions::default()).unwrap();
    let e = match_segments(
        seg,
        &PlanChoice::Plan(Plan::six()),
        RawUnits::Physical,
        s.g_assumed,
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("expected 6, found 3"), "{msg}");
    assert!(
        msg.contains("too few static segments") && msg.contains("noise floor"),
        "{msg}"
    );
}

#[test]
fn a_missing_or_doubled_position_is_named() {
    // Position 4 skipped: the session goes 1, 2, 3, 5, 6 (directions of a six-plan).
    let plan = Plan::six();
    let mut poses: Vec<[f64; 3]> = plan.directions();
    poses.remove(3);
    let s = simulate_session(
        &sim(plan.clone(), 2).stand_error(0.0),
        &SessionOptions::default().poses(Some(poses.clone())),
    )
    .unwrap();
    let seg = detect(&memory(&s), &SegmentOptions::default()).unwrap();
    let e = match_segments(
        seg,
        &PlanChoice::Plan(plan.clone()),
        RawUnits::Physical,
        s.g_assumed,
    );
    let msg = e.unwrap_err().to_string();
    // Five segments for a six-position plan is "too few"; name the plan's count.
    assert!(msg.contains("expected 6, found 5"), "{msg}");
    // Seven dwells with position 2 again at the end: recorded twice.
    poses.insert(3, [0.0, -1.0, 0.0]);
    poses.push([-1.0, 0.0, 0.0]);
    let s = simulate_session(
        &sim(plan.clone(), 3).stand_error(0.0),
        &SessionOptions::default().poses(Some(poses)),
    )
    .unwrap();
    let seg = detect(&memory(&s), &SegmentOptions::default()).unwrap();
    let e = match_segments(
        seg,
        &PlanChoice::Plan(plan.clone()),
        RawUnits::Physical,
        s.g_assumed,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("position 2 was recorded twice"),
        "{e}"
    );
    // Six dwells but one of them a repeat: position 4 missing.
    let poses: Vec<[f64; 3]> = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let s = simulate_session(
        &sim(plan.clone(), 4).stand_error(0.0),
        &SessionOptions::default().poses(Some(poses)),
    )
    .unwrap();
    let seg = detect(&memory(&s), &SegmentOptions::default()).unwrap();
    let e = match_segments(
        seg,
        &PlanChoice::Plan(plan),
        RawUnits::Physical,
        s.g_assumed,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("position 1 was recorded twice")
            || e.to_string().contains("position(s) 4"),
        "{e}"
    );
}

fn temp(name: &str, content: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("accalib-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p
}

fn csv_source(path: std::path::PathBuf) -> RecordingSource<'static> {
    RecordingSource::Csv {
        path,
        time_column: None,
        accel_columns: None,
        rate_hz: None,
    }
}

#[test]
fn csv_time_column_problems() {
    let p = temp(
        "backwards.csv",
        b"time,ax,ay,az,gx\n0.0,0,0,9.8,1\n0.01,0,0,9.8,1\n0.005,0,0,9.8,1\n",
    );
    let e = detect(&csv_source(p), &SegmentOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("time goes backwards") && e.to_string().contains(":4:"),
        "{e}"
    );
    let p = temp(
        "dup.csv",
        b"t,a1,a2,a3\n0.0,0,0,9.8\n0.01,0,0,9.8\n0.01,0,0,9.8\n",
    );
    let e = detect(&csv_source(p), &SegmentOptions::default()).unwrap_err();
    assert!(e.to_string().contains("duplicated time 0.01"), "{e}");
    let p = temp(
        "trunc.csv",
        b"t,a1,a2,a3\n0.0,0,0,9.8\n0.01,0,0,9.8\n0.02,0,0",
    );
    let e = detect(&csv_source(p), &SegmentOptions::default()).unwrap_err();
    assert!(e.to_string().contains("truncated mid-row"), "{e}");
    let p = temp("nocols.csv", b"t,x,y,z\n0.0,0,0,9.8\n");
    let e = detect(&csv_source(p), &SegmentOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("no accelerometer columns found"),
        "{e}"
    );
    let p = temp("notime.csv", b"a1,a2,a3\n0,0,9.8\n");
    let e = detect(&csv_source(p), &SegmentOptions::default()).unwrap_err();
    assert!(e.to_string().contains("no time column"), "{e}");
}

#[test]
fn binary_recordings_stream_and_reject_truncation() {
    let s = simulate_session(&sim(Plan::six(), 9), &SessionOptions::default()).unwrap();
    let mut bytes = Vec::new();
    for r in &s.readings {
        for v in r {
            bytes.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    let p = temp("s.f32", &bytes);
    let src = RecordingSource::Binary {
        path: p,
        dtype: BinaryType::F32,
        channels: 3,
        first_accel: 0,
        rate_hz: 100.0,
    };
    let seg = detect(&src, &SegmentOptions::default()).unwrap();
    assert_eq!(seg.kept().count(), 6, "{}", seg.summary());
    assert!(
        seg.segments
            .iter()
            .all(|x| x.status == SegmentStatus::Kept
                || matches!(x.status, SegmentStatus::Rejected(_)))
    );
    bytes.truncate(bytes.len() - 5);
    let p = temp("t.f32", &bytes);
    let src = RecordingSource::Binary {
        path: p,
        dtype: BinaryType::F32,
        channels: 3,
        first_accel: 0,
        rate_hz: 100.0,
    };
    let e = detect(&src, &SegmentOptions::default()).unwrap_err();
    assert!(e.to_string().contains("truncated mid-frame"), "{e}");
    let e = detect(
        &RecordingSource::Binary {
            path: "x".into(),
            dtype: BinaryType::F64,
            channels: 2,
            first_accel: 0,
            rate_hz: 100.0,
        },
        &SegmentOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::InvalidOption { .. }), "{e}");
}

/// A session of two files (accelerometer and gyro) of `n` rows; `edit` changes the gyro
/// file's rows (by row number) before it is written.
fn two_files(
    tag: &str,
    n: usize,
    edit: impl Fn(usize, String) -> Option<String>,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let mut acc = String::from("t,ax,ay,az\n");
    let mut gyr = String::from("t,gx,gy,gz\n");
    for k in 0..n {
        let t = k as f64 * 0.01;
        acc.push_str(&format!("{t},0.1,0.2,{}\n", 1.0 + k as f64 * 1e-6));
        if let Some(line) = edit(k, format!("{t},{k},{},0.5\n", -(k as f64))) {
            gyr.push_str(&line);
        }
    }
    (
        temp(&format!("{tag}-acc.csv"), acc.as_bytes()),
        temp(&format!("{tag}-gyr.csv"), gyr.as_bytes()),
    )
}

fn read_two(
    acc: &std::path::Path,
    gyr: &std::path::Path,
    stop_at: usize,
) -> accalib_core::Result<Vec<(f64, Vec<[f64; 3]>)>> {
    let mut options = accalib_core::recording::ReadOptions::default();
    options.gyro_file = Some(gyr.to_path_buf());
    let source = accalib_core::recording::source_for_path(acc, &options)?;
    let mut rows = Vec::new();
    accalib_core::recording::for_each_record(&source, |t, a| {
        rows.push((t, a.to_vec()));
        Ok(rows.len() < stop_at)
    })?;
    Ok(rows)
}

#[test]
fn a_companion_file_is_read_in_step_with_its_errors_at_their_rows() {
    // More rows than one block of the companion's thread.
    let n = 10_000;
    let (acc, gyr) = two_files("step", n, |_, l| Some(l));
    let rows = read_two(&acc, &gyr, usize::MAX).unwrap();
    assert_eq!(rows.len(), n);
    for (k, (t, a)) in rows.iter().enumerate() {
        assert_eq!(*t, k as f64 * 0.01);
        assert_eq!(a[1], [k as f64, -(k as f64), 0.5], "row {k}");
    }
    // Stopped early: no hang, the rows read so far.
    assert_eq!(read_two(&acc, &gyr, 100).unwrap().len(), 100);

    let msg = |r: accalib_core::Result<Vec<(f64, Vec<[f64; 3]>)>>| r.unwrap_err().to_string();
    let (acc, short) = two_files("short", n, |k, l| (k + 1 < n).then_some(l));
    let e = msg(read_two(&acc, &short, usize::MAX));
    assert!(e.contains("ends after 9999 rows"), "{e}");
    assert!(e.contains("short-gyr.csv"), "{e}");

    let (acc, long) = two_files("long", n, |k, l| {
        Some(if k + 1 == n {
            format!("{l}{},1,1,1\n", n as f64 * 0.01)
        } else {
            l
        })
    });
    let e = msg(read_two(&acc, &long, usize::MAX));
    assert!(e.contains("more rows than"), "{e}");
    assert!(e.contains("long-gyr.csv"), "{e}");

    let (acc, shifted) = two_files("shift", n, |k, l| {
        Some(if k == 7000 { "70.5,1,1,1\n".into() } else { l })
    });
    let e = msg(read_two(&acc, &shifted, usize::MAX));
    assert!(e.contains("same time stamps"), "{e}");
    // Row 7000 is line 7002 of the gyro file (the header is line 1).
    assert!(e.contains("7002"), "{e}");

    let (acc, bad) = two_files("bad", n, |k, l| {
        Some(if k == 9000 { "90,1,x,1\n".into() } else { l })
    });
    let e = msg(read_two(&acc, &bad, usize::MAX));
    assert!(e.contains("bad-gyr.csv") && e.contains("9002"), "{e}");
    // The main file's error at an earlier row comes first, as when read one after the other.
    let text = std::fs::read_to_string(&acc).unwrap();
    let broken: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 5001 {
                "50,1,y,1\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let acc_bad = temp("bad-main-acc.csv", broken.as_bytes());
    let e = msg(read_two(&acc_bad, &bad, usize::MAX));
    assert!(e.contains("bad-main-acc.csv") && e.contains("5002"), "{e}");

    let e = msg(read_two(
        &acc,
        std::path::Path::new("/nonexistent/gyro.csv"),
        usize::MAX,
    ));
    assert!(e.contains("/nonexistent/gyro.csv"), "{e}");
}
