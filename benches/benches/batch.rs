//! The production batch (issue 21, docs/method.md 12): 200 simulated units of 18-position raw
//! sessions (200 samples per pose, raw f32 files), budget from the data, guaranteed intervals.
//! Side by side in one run: one unit as one `accalib calibrate --raw FILE -o CAL.json` does it
//! (its own plan, its calibration file written), the same without the file, and the whole
//! batch (`run_batch`: files, journal, summary) on 1 and on 2 calibrating threads, and in
//! memory (`calibrate_all`, no file written) on 1 and on 2 threads.
//!
//! `cargo bench -p accalib-benches --bench batch`; the units are written once to
//! target/tmp/bench-batch-units (by `accalib_benches::write_batch`).

use accalib_benches::{detector, unit_path, unit_request, write_batch};
use accalib_core::batch::{
    BatchContext, BatchControl, BatchOptions, BatchProgress, calibrate_all, run_batch,
};
use accalib_core::io::read_plan_choice;
use accalib_core::recording::{
    BinaryType, Intervals, RawUnits, RecordingSource, calibrate_sensors,
};
use accalib_core::{BudgetSpec, CalibrateRequest};
use criterion::{Criterion, criterion_group, criterion_main};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

const UNITS: usize = 200;

fn units_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/tmp/bench-batch-units");
    if !accalib_benches::batch_is_current(&dir, UNITS) {
        std::fs::create_dir_all(&dir).unwrap();
        write_batch(&dir, UNITS).unwrap();
    }
    dir
}

fn benches(c: &mut Criterion) {
    let dir = units_dir();
    let out = dir.join("out");
    let names: Vec<String> = (0..UNITS).map(accalib_benches::unit_name).collect();
    let mut group = c.benchmark_group("batch");
    group.sample_size(10);
    // One unit as one command: the plan made from its name, calibrate_sensors, the file.
    let mut k = 0;
    let single = dir.join("single.json");
    let request = CalibrateRequest::default().budget(Some(BudgetSpec::from_data()));
    let one = |k: usize, write: bool| {
        let plan = read_plan_choice("optimal18").unwrap();
        let source = RecordingSource::Binary {
            path: unit_path(&dir, k),
            dtype: BinaryType::F32,
            channels: 3,
            first_accel: 0,
            rate_hz: accalib_benches::RATE_HZ,
        };
        let done = calibrate_sensors(
            &source,
            &Intervals::Detect(detector()),
            &plan,
            RawUnits::Physical,
            accalib_core::STANDARD_GRAVITY_MPS2,
            &request,
            &mut |_| {},
        )
        .unwrap();
        if write {
            done[0].result.calibration.save(&single).unwrap();
        }
        done
    };
    group.bench_function("one_unit_as_calibrate_with_its_file", |b| {
        b.iter(|| {
            k = (k + 1) % UNITS;
            one(k, true)
        })
    });
    group.bench_function("one_unit_as_calibrate_without_a_file", |b| {
        b.iter(|| {
            k = (k + 1) % UNITS;
            one(k, false)
        })
    });
    let plan = read_plan_choice("optimal18").unwrap();
    let prepare = |i: usize| Ok::<_, String>(unit_request(&dir, i, &plan));
    let never = AtomicBool::new(false);
    let quiet = |_: BatchProgress| {};
    let control = BatchControl {
        cancel: &never,
        progress: &quiet,
    };
    for threads in [1usize, 2] {
        group.bench_function(format!("{UNITS}_units_run_batch_{threads}_threads"), |b| {
            b.iter(|| {
                let ctx = BatchContext::new(None);
                let options = BatchOptions::new(&out).redo(true).threads(Some(threads));
                let r = run_batch(&names, &prepare, &ctx, &options, &control).unwrap();
                assert_eq!(r.counts[0], UNITS, "every unit passes");
                r
            })
        });
    }
    let requests: Vec<_> = (0..UNITS).map(|i| unit_request(&dir, i, &plan)).collect();
    for threads in [1usize, 2] {
        group.bench_function(format!("{UNITS}_units_in_memory_{threads}_threads"), |b| {
            b.iter(|| calibrate_all(&requests, &BatchContext::new(None), Some(threads)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(batch, benches);
criterion_main!(batch);
