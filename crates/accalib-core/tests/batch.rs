//! Production batches (issue 21, docs/method.md 12): a batch of 200 simulated raw sessions
//! with faults (a glitch, swapped positions, a dead axis, an unreadable file, a damaged unit),
//! each named with its reason, every good unit's truth inside its guaranteed intervals, an
//! interrupted run resumed to a complete summary, and a rerun with a spec that signs every unit
//! off again without recalibrating it.

use accalib_core::batch::{
    BatchContext, BatchControl, BatchOptions, BatchProgress, HoldOut, SUMMARY_CSV, SUMMARY_JSONL,
    UnitInput, UnitRequest, Verdict, parse_spec, run_batch,
};
use accalib_core::recording::{BinaryType, Intervals, RawUnits, RecordingSource, SegmentOptions};
use accalib_core::simulate::{SessionOptions, SimulatedSession, simulate_session};
use accalib_core::{
    BudgetSpec, CalibrateRequest, Noise, Param, Plan, PlanChoice, Simulation, Truth,
};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

const UNITS: usize = 200;
const RATE_HZ: f64 = 80.0;
const GLITCH: usize = 17;
const SWAPPED: usize = 42;
const DEAD: usize = 77;
const UNREADABLE: usize = 123;
const DAMAGED: usize = 150;
const MISSING: usize = 181;

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../target/tmp")
        .join(format!("batch-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 18 poses of 200 samples each (2.5 s at 80 Hz), moves of 1 s.
fn session_options() -> SessionOptions {
    SessionOptions::default()
        .rate_hz(RATE_HZ)
        .dwell_s(2.5)
        .dwell_jitter_s(0.0)
        .move_s(1.0)
        .settle_s(0.05)
        .initial_rest_s(2.0)
}

fn detector() -> SegmentOptions {
    SegmentOptions::default().min_dwell_s(1.25)
}

fn name(k: usize) -> String {
    format!("unit-{k:03}")
}

/// A production unit: small errors (2e-3), a rough stand, noise 1e-5 g; the damaged unit has
/// errors of up to 3e-2.
fn simulate_unit(k: usize) -> SimulatedSession {
    let plan = Plan::optimal18();
    let bound = if k == DAMAGED { 3e-2 } else { 2e-3 };
    let sim = Simulation::rough_stand(plan.clone(), 21_000 + k as u64)
        .block_bound(bound)
        .bias_bound(bound)
        .noise(Noise::Uniform { bound: 1e-5 });
    let mut opts = session_options();
    if k == SWAPPED {
        let mut d = plan.directions();
        d.swap(8, 9);
        opts = opts.poses(Some(d));
    }
    let mut s = simulate_session(&sim, &opts).unwrap();
    let (_, a, b) = s.dwells[6];
    for (t, r) in s.times.iter().zip(s.readings.iter_mut()) {
        if k == GLITCH && *t >= a && *t < b {
            // Position 7 reads 5e-4 high in norm (a knock on the fixture during its dwell).
            for v in r.iter_mut() {
                *v *= 1.0 + 5e-4;
            }
        }
        if k == DEAD {
            r[1] = 0.0;
        }
    }
    s
}

/// Write the units: raw f32 frames (every tenth as CSV text), the unreadable one as bytes
/// that are neither; the truths.
fn write_units(dir: &Path) -> Vec<Option<Truth>> {
    let mut truths = Vec::new();
    for k in 0..UNITS {
        if k == UNREADABLE {
            std::fs::write(
                dir.join(format!("{}.csv", name(k))),
                [0xff, 0xfe, 0x00, 0x81, 0x07],
            )
            .unwrap();
            truths.push(None);
            continue;
        }
        if k == MISSING {
            truths.push(None);
            continue;
        }
        let s = simulate_unit(k);
        if k.is_multiple_of(10) {
            let mut f = std::io::BufWriter::new(
                std::fs::File::create(dir.join(format!("{}.csv", name(k)))).unwrap(),
            );
            accalib_core::io::write_recording_csv(&mut f, &s.times, &s.readings).unwrap();
            f.flush().unwrap();
        } else {
            let mut bytes = Vec::with_capacity(s.readings.len() * 12);
            for r in &s.readings {
                for v in r {
                    bytes.extend_from_slice(&(*v as f32).to_le_bytes());
                }
            }
            std::fs::write(dir.join(format!("{}.f32", name(k))), bytes).unwrap();
        }
        let good = ![GLITCH, DEAD].contains(&k);
        truths.push(good.then_some(s.truth));
    }
    truths
}

fn unit_path(dir: &Path, k: usize) -> PathBuf {
    let ext = if k.is_multiple_of(10) || k == UNREADABLE || k == MISSING {
        "csv"
    } else {
        "f32"
    };
    dir.join(format!("{}.{ext}", name(k)))
}

fn source(path: &Path) -> RecordingSource<'static> {
    if path.extension().is_some_and(|e| e == "f32") {
        RecordingSource::Binary {
            path: path.to_path_buf(),
            dtype: BinaryType::F32,
            channels: 3,
            first_accel: 0,
            rate_hz: RATE_HZ,
        }
    } else {
        RecordingSource::Csv {
            path: path.to_path_buf(),
            time_column: None,
            accel_columns: None,
            rate_hz: None,
        }
    }
}

fn request(dir: &Path, k: usize, plan: &PlanChoice) -> UnitRequest {
    let path = unit_path(dir, k);
    UnitRequest {
        unit: name(k),
        input: UnitInput::Recording {
            source: source(&path),
            intervals: Intervals::Detect(detector()),
            plan: plan.clone(),
            units: RawUnits::Physical,
            imu: None,
        },
        g: 9.81,
        request: CalibrateRequest::default().budget(Some(BudgetSpec::from_data())),
        holdout: (k == 3).then(|| HoldOut::Recording(source(&unit_path(dir, 3)), detector())),
        inputs: vec![path],
        settings: "optimal18, budget from the data, detector min dwell 1.25 s".into(),
    }
}

fn rows(out: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(out.join(SUMMARY_JSONL))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn row(rows: &[serde_json::Value], k: usize) -> &serde_json::Value {
    rows.iter()
        .find(|r| r["unit"] == name(k))
        .unwrap_or_else(|| panic!("{} not in the summary", name(k)))
}

fn truth_values(t: &Truth) -> [f64; 9] {
    [
        t.bias[0],
        t.bias[1],
        t.bias[2],
        t.scale_error[0],
        t.scale_error[1],
        t.scale_error[2],
        t.skew_rad[0],
        t.skew_rad[1],
        t.skew_rad[2],
    ]
}

#[test]
fn a_batch_of_200_names_its_faults_covers_the_truth_and_resumes_after_an_interrupt() {
    let data = scratch("data");
    let out = scratch("out");
    let truths = write_units(&data);
    let names: Vec<String> = (0..UNITS).map(name).collect();
    let plan = PlanChoice::Plan(Plan::optimal18());
    let ctx = BatchContext::new(None);
    let options = BatchOptions::new(&out).threads(Some(2)).writers(8);

    // First run, interrupted once 60 units have started (as Ctrl-C does, whatever the
    // progress says: the progress comes with each group commit, so it may report the first
    // units only after every unit has run when the disk is slow to sync).
    let cancel = AtomicBool::new(false);
    let started = AtomicUsize::new(0);
    let prepare_first = |i: usize| {
        if started.fetch_add(1, Ordering::Relaxed) + 1 >= 60 {
            cancel.store(true, Ordering::Relaxed);
        }
        Ok::<_, String>(request(&data, i, &plan))
    };
    let prepare = |i: usize| Ok::<_, String>(request(&data, i, &plan));
    let seen = AtomicUsize::new(0);
    let progress = |p: BatchProgress| {
        seen.fetch_max(p.done, Ordering::Relaxed);
    };
    let control = BatchControl {
        cancel: &cancel,
        progress: &progress,
    };
    let first = run_batch(&names, &prepare_first, &ctx, &options, &control).unwrap();
    assert!(first.interrupted, "the run was interrupted");
    let partial = rows(&out);
    assert!(
        partial.len() >= 60 && partial.len() < UNITS,
        "{} rows",
        partial.len()
    );
    assert_eq!(partial.len(), first.counts.iter().sum::<usize>());
    // Consistent: every finished unit with a calibration has its file, and the CSV has the
    // same rows.
    for r in &partial {
        if r["verdict"] != "error" {
            let f = out.join(r["file"].as_str().unwrap());
            assert!(f.is_file(), "{f:?}");
        }
    }
    let csv = std::fs::read_to_string(out.join(SUMMARY_CSV)).unwrap();
    assert_eq!(csv.lines().count(), partial.len() + 1);
    assert!(
        std::fs::read_dir(&out).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains(".tmp-")),
        "no temporary file is left"
    );

    // Resumed: only what was not done (and the units in error) is calibrated.
    let never = AtomicBool::new(false);
    let quiet = |_: BatchProgress| {};
    let control = BatchControl {
        cancel: &never,
        progress: &quiet,
    };
    let second = run_batch(&names, &prepare, &ctx, &options, &control).unwrap();
    assert!(!second.interrupted);
    let done_ok = partial.iter().filter(|r| r["verdict"] != "error").count();
    assert_eq!(second.skipped, done_ok);
    assert_eq!(second.calibrated, UNITS - done_ok);
    let all = rows(&out);
    assert_eq!(all.len(), UNITS, "the summary is complete");
    let order: Vec<&str> = all.iter().map(|r| r["unit"].as_str().unwrap()).collect();
    assert_eq!(
        order,
        names.iter().map(String::as_str).collect::<Vec<_>>(),
        "in the units' order"
    );

    // Every fault named with its reason.
    let reason = |k: usize| row(&all, k)["reason"].as_str().unwrap().to_string();
    assert_eq!(row(&all, GLITCH)["verdict"], "no-guarantee");
    assert!(
        reason(GLITCH).contains("position(s) 7 are inconsistent"),
        "{}",
        reason(GLITCH)
    );
    assert_eq!(row(&all, DEAD)["verdict"], "error");
    assert!(
        reason(DEAD).starts_with("axis 2 does not follow the orientation"),
        "{}",
        reason(DEAD)
    );
    assert_eq!(row(&all, UNREADABLE)["verdict"], "error");
    assert!(
        reason(UNREADABLE).contains(&name(UNREADABLE)),
        "{}",
        reason(UNREADABLE)
    );
    assert_eq!(row(&all, MISSING)["verdict"], "error");
    assert!(
        reason(MISSING).contains("No such file"),
        "{}",
        reason(MISSING)
    );
    let swapped = row(&all, SWAPPED);
    assert_eq!(swapped["verdict"], "pass", "{swapped}");
    assert!(
        swapped["notes"][0]
            .as_str()
            .unwrap()
            .starts_with("positions 9 and 10 were recorded in each other's place"),
        "{swapped}"
    );
    let damaged = row(&all, DAMAGED);
    assert_eq!(damaged["verdict"], "pass");
    assert!(
        !damaged["suspect"].as_array().unwrap().is_empty(),
        "the damaged unit stands out: {damaged}"
    );
    let suspects: Vec<&str> = all
        .iter()
        .filter(|r| !r["suspect"].as_array().unwrap().is_empty())
        .map(|r| r["unit"].as_str().unwrap())
        .collect();
    assert!(suspects.len() <= 3, "few false alarms: {suspects:?}");
    eprintln!(
        "suspect units: {suspects:?}; damaged unit suspect on {}",
        damaged["suspect"]
    );
    assert!(row(&all, 3)["holdout_rms"].as_f64().unwrap() < 1e-5);

    // Every good unit passes, and its truth is inside every guaranteed interval.
    let mut checked = 0;
    for (k, t) in truths.iter().enumerate() {
        let Some(t) = t else { continue };
        let r = row(&all, k);
        assert_eq!(r["verdict"], "pass", "{r}");
        for (j, p) in Param::ALL.iter().enumerate() {
            let e = &r["parameters"][p.name()];
            let (lo, hi) = (e["lo"].as_f64().unwrap(), e["hi"].as_f64().unwrap());
            let truth = truth_values(t)[j];
            assert!(
                lo <= truth && truth <= hi,
                "{}: {} = {truth:e} outside [{lo:e}, {hi:e}]",
                name(k),
                p.name()
            );
        }
        checked += 1;
    }
    assert_eq!(checked, UNITS - 4);
    assert_eq!(second.count(Verdict::Pass), UNITS - 4);
    assert_eq!(second.count(Verdict::Error), 3);
    assert_eq!(second.count(Verdict::NoGuarantee), 1);

    // A rerun with a spec: nothing recalibrated (but the units in error), every unit signed
    // off again; the damaged unit is out of a production spec.
    let spec = parse_spec(
        r#"{"plans": {"optimal18": {"scale_error": {"min": -5e-3, "max": 5e-3, "max_half_width": 1e-3}, "skew": {"min": -5e-3, "max": 5e-3}}}}"#,
        "spec.json",
    )
    .unwrap();
    let ctx = BatchContext::new(Some(spec));
    let third = run_batch(&names, &prepare, &ctx, &options, &control).unwrap();
    assert_eq!(third.calibrated, 3);
    assert_eq!(third.skipped, UNITS - 3);
    let signed = rows(&out);
    let d = row(&signed, DAMAGED);
    assert_eq!(d["verdict"], "fail", "{d}");
    assert!(
        d["reason"]
            .as_str()
            .unwrap()
            .contains("scale_error_2 = 0.0287 is above the limit 0.005"),
        "{d}"
    );
    assert_eq!(row(&signed, 5)["verdict"], "pass");
    std::fs::remove_dir_all(&data).ok();
    std::fs::remove_dir_all(&out).ok();
}
