//! Criterion benches of the gyro stage (docs/method.md 10) on imu_tk's real Xsens log, first
//! 60 % of the rows (30,705 samples at 100 Hz, 23 static poses, 22 motions): the gyro fit
//! alone, and both sensors from the samples in memory (detection, the accelerometer, the
//! gyro) — the core part of `accalib calibrate` with gyro columns on that log; and the whole
//! command's work through the pipeline function (`calibrate_imu`: the two text files read,
//! `--rows ..60%`, both sensors with the CLI's default budget, docs/method.md 10.11).

use accalib_core::gyro::{
    AccelReference, GyroOptions, GyroRecording, GyroUnit, StaticInterval, calibrate_gyro,
};
use accalib_core::method::estimate::Estimator;
use accalib_core::recording::{
    RawUnits, RecordingSource, SegmentOptions, calibrate_recording, detect,
};
use accalib_core::{
    CalibrateRequest, Error, IterationOptions, Observations, Plan, PlanChoice, calibrate,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn read(name: &str) -> (Vec<f64>, Vec<[f64; 3]>) {
    let path = format!("{}/../tests/data/real/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("the Xsens log in tests/data/real");
    let mut t = Vec::new();
    let mut v = Vec::new();
    for line in text.lines() {
        let x: Vec<f64> = line
            .split_whitespace()
            .map(|s| s.parse().expect("a number"))
            .collect();
        if x.len() == 4 {
            t.push(x[0]);
            v.push([x[1], x[2], x[3]]);
        }
    }
    (t, v)
}

/// Both sensors from the samples: detect, the accelerometer (the recording chain's `auto` plan;
/// while it refuses this session, the same least-squares iteration on the detector's segment
/// means, as in the gyro tests), the gyro.
fn both(t: &[f64], a: &[[f64; 3]], g: &[[f64; 3]]) -> f64 {
    let src = RecordingSource::Memory {
        readings: a,
        times: Some(t),
        rate_hz: None,
    };
    let options = SegmentOptions::default();
    let seg = detect(&src, &options).expect("segments");
    let accel = match calibrate_recording(
        &src,
        &PlanChoice::Auto,
        RawUnits::Auto,
        9.81744,
        &options,
        &CalibrateRequest::default(),
    ) {
        Ok(rc) => AccelReference::from_calibration(&rc.calibration),
        Err(Error::NotIdentifiable { .. }) => {
            let offset = 32768.0;
            let readings: Vec<[f64; 3]> = seg.kept().map(|s| s.mean.map(|v| v - offset)).collect();
            let dirs: Vec<[f64; 3]> = readings
                .iter()
                .map(|r| {
                    let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                    r.map(|v| v / n)
                })
                .collect();
            let plan = Plan::from_directions("xsens", &dirs).expect("directions");
            let obs = Observations::from_means(&plan, &readings, 414.0 * 9.81744).expect("obs");
            let request = CalibrateRequest::default().options(
                IterationOptions::default()
                    .refine_directions(true)
                    .estimator(Estimator::LeastSquares)
                    .max_iterations(50),
            );
            let cal = calibrate(&obs, &request).expect("accelerometer");
            let b = cal.model.bias();
            AccelReference::new(cal.model.with_bias(b.map(|v| v + offset)), cal.g)
        }
        Err(e) => panic!("{e}"),
    };
    let statics = StaticInterval::from_segments(seg.segments.iter());
    let c = calibrate_gyro(
        &GyroRecording {
            times: t,
            accel: a,
            gyro: g,
        },
        &accel,
        &statics,
        &[],
        &GyroOptions::new(GyroUnit::Raw { per_rad_s: 4770.0 }),
    )
    .expect("gyro");
    c.scale_error[0]
}

/// imu_tk's two logs, read in step by column index.
fn xsens_source() -> RecordingSource<'static> {
    use accalib_core::recording::{Column, ReadOptions, TextSource, Triad};
    let dir = format!("{}/../tests/data/real", env!("CARGO_MANIFEST_DIR"));
    let idx = Column::Index;
    let fmt = |t: Triad| {
        ReadOptions::default()
            .time_column(Some(idx(0)))
            .triads(vec![t])
    };
    RecordingSource::Text(TextSource {
        path: format!("{dir}/imu_tk_xsens_acc.txt").into(),
        format: fmt(Triad::accel("accel", [idx(1), idx(2), idx(3)])),
        companions: vec![(
            format!("{dir}/imu_tk_xsens_gyro.txt").into(),
            fmt(Triad::gyro("gyro", [idx(1), idx(2), idx(3)])),
        )],
    })
}

/// What `accalib calibrate --raw acc.txt --gyro-file gyro.txt --accel-columns 1,2,3
/// --time-column 0 --plan auto --raw-auto --g 9.81744 --gyro-raw-scale 4770 --rows ..60%`
/// computes: the files read (once; the percentage cut at the end), both sensors with
/// the budget from the data (the CLI's default).
fn whole_command() -> f64 {
    use accalib_core::BudgetSpec;
    use accalib_core::gyro::{ImuOptions, RowRange, calibrate_imu};
    use accalib_core::recording::Intervals;
    let src = xsens_source();
    let imu = calibrate_imu(
        &src,
        &Intervals::Detect(SegmentOptions::default()),
        &PlanChoice::Auto,
        RawUnits::Auto,
        9.81744,
        &CalibrateRequest::default().budget(Some(BudgetSpec::from_data())),
        &ImuOptions::new(GyroOptions::new(GyroUnit::Raw { per_rad_s: 4770.0 }))
            .rows(Some(RowRange::first_percent(60.0))),
        &mut |_| {},
    )
    .expect("both sensors");
    imu.gyro().scale_error[0]
}

fn benches(c: &mut Criterion) {
    let mut whole = c.benchmark_group("gyro_command");
    whole.sample_size(10);
    whole.bench_function("xsens_60pct/calibrate_imu_from_the_files", |b| {
        b.iter(|| black_box(whole_command()))
    });
    let src = xsens_source();
    let rows = accalib_core::gyro::RowRange::first_percent(60.0);
    whole.bench_function("xsens_60pct/read_imu_samples", |b| {
        b.iter(|| accalib_core::gyro::read_imu_samples(black_box(&src), Some(&rows)).expect("read"))
    });
    whole.finish();
    let (t, a) = read("imu_tk_xsens_acc.txt");
    let (_, g) = read("imu_tk_xsens_gyro.txt");
    let n = t.len() * 6 / 10;
    let (t, a, g) = (&t[..n], &a[..n], &g[..n]);
    let mut group = c.benchmark_group("gyro");
    group.sample_size(30);
    group.bench_function("xsens_60pct/accel_and_gyro_from_samples", |b| {
        b.iter(|| both(black_box(t), black_box(a), black_box(g)))
    });
    // The gyro fit alone, on the accelerometer and static intervals of the run above.
    let src = RecordingSource::Memory {
        readings: a,
        times: Some(t),
        rate_hz: None,
    };
    let seg = detect(&src, &SegmentOptions::default()).expect("segments");
    let statics = StaticInterval::from_segments(seg.segments.iter());
    let offset = 32768.0;
    let readings: Vec<[f64; 3]> = seg.kept().map(|s| s.mean.map(|v| v - offset)).collect();
    let dirs: Vec<[f64; 3]> = readings
        .iter()
        .map(|r| {
            let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            r.map(|v| v / n)
        })
        .collect();
    let plan = Plan::from_directions("xsens", &dirs).expect("directions");
    let obs = Observations::from_means(&plan, &readings, 414.0 * 9.81744).expect("obs");
    let cal = calibrate(
        &obs,
        &CalibrateRequest::default().options(
            IterationOptions::default()
                .refine_directions(true)
                .estimator(Estimator::LeastSquares)
                .max_iterations(50),
        ),
    )
    .expect("accelerometer");
    let accel = AccelReference::new(
        cal.model.with_bias(cal.model.bias().map(|v| v + offset)),
        cal.g,
    );
    let rec = GyroRecording {
        times: t,
        accel: a,
        gyro: g,
    };
    let options = GyroOptions::new(GyroUnit::Raw { per_rad_s: 4770.0 });
    group.bench_function("xsens_60pct/gyro_fit", |b| {
        b.iter(|| calibrate_gyro(black_box(&rec), &accel, &statics, &[], &options).expect("gyro"))
    });
    group.finish();
}

criterion_group!(gyro, benches);
criterion_main!(gyro);
