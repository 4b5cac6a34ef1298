//! Every logger's file as its owner writes it (docs/method.md 8.1): a MATLAB MAT v5 file with a
//! 41,000 × 10 double matrix (plain and compressed, transposed, as separate variables), NumPy
//! `.npy` (2-D, Fortran order, structured) and `.npz` (stored and deflated), a ROS 2 bag in MCAP
//! with `sensor_msgs/msg/Imu` beside other topics, a PX4 ULog log with `sensor_combined`,
//! `sensor_accel` and `sensor_gyro` (also cut short). Each is read through the one decision of
//! the core ([`source_for_path`]) and calibrates exactly as the same samples in memory do; every
//! refusal names the file, the variable or topic and what was expected.

use accalib_core::PlanChoice;
use accalib_core::recording::{
    Column, FileFormat, RawUnits, ReadOptions, RecordingSource, SegmentOptions, Triad,
    calibrate_recording, for_each_record, inspect, source_for_path,
};
use accalib_core::simulate::{SessionOptions, SimulatedSession, simulate_session};
use accalib_core::{
    CalibrateRequest, Calibration, Noise, Plan, PriorBudget, STANDARD_GRAVITY_MPS2, Simulation,
};
use accalib_tests::formats::{
    ImuSample, npy_bytes, ulog_bytes, write_mat, write_mcap, write_npy, write_npz,
};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "accalib-formats-{name}-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// An 18-position session in m/s² (the unit MCAP and ULog define), `n` samples exactly.
fn session(n: usize, seed: u64) -> SimulatedSession {
    let sim =
        Simulation::rough_stand(Plan::optimal18(), seed).noise(Noise::Gaussian { sigma: 2e-4 });
    let opts = SessionOptions::default().dwell_s(21.0);
    let probe = simulate_session(&sim, &opts).unwrap();
    // A few hundred samples to spare: each pose's samples are rounded at the new rate.
    let rate = 100.0 * (n as f64 + 400.0) / probe.times.len() as f64;
    let mut s = simulate_session(&sim, &opts.rate_hz(rate)).unwrap();
    assert!(s.times.len() >= n, "{} samples", s.times.len());
    s.times.truncate(n);
    s.readings.truncate(n);
    let k = STANDARD_GRAVITY_MPS2 / s.g_assumed;
    for r in s.readings.iter_mut() {
        for v in r.iter_mut() {
            *v *= k;
        }
    }
    s.g_assumed = STANDARD_GRAVITY_MPS2;
    s
}

fn request() -> CalibrateRequest {
    CalibrateRequest::default().budget(Some(PriorBudget::default().noise(3e-5)))
}

fn calibrate(source: &RecordingSource<'_>, g: f64) -> Calibration {
    calibrate_recording(
        source,
        &PlanChoice::Plan(Plan::optimal18()),
        RawUnits::Physical,
        g,
        &SegmentOptions::default(),
        &request(),
    )
    .unwrap()
    .calibration
}

fn memory<'a>(t: &'a [f64], a: &'a [[f64; 3]]) -> RecordingSource<'a> {
    RecordingSource::Memory {
        readings: a,
        times: Some(t),
        rate_hz: None,
    }
}

fn by_index(t: usize, a: [usize; 3]) -> ReadOptions {
    ReadOptions::default()
        .time_column(Some(Column::Index(t)))
        .triads(vec![Triad::accel("accel", a.map(Column::Index))])
}

fn err(path: &Path, options: &ReadOptions) -> String {
    match source_for_path(path, options) {
        Err(e) => e.to_string(),
        Ok(src) => match for_each_record(&src, |_, _| Ok(true)) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{} was read", path.display()),
        },
    }
}

/// The ten columns of the lab's matrix: time, accelerometer, gyro, magnetometer.
fn ten_columns(s: &SimulatedSession) -> Vec<[f64; 10]> {
    s.times
        .iter()
        .zip(&s.readings)
        .enumerate()
        .map(|(i, (t, a))| {
            let w = (i as f64 * 0.01).sin() * 1e-3;
            [*t, a[0], a[1], a[2], w, -w, 0.5 * w, 20.0, -3.0, 41.0]
        })
        .collect()
}

#[test]
fn mat_v5_41000_by_10_double_matrix_calibrates_as_the_samples_in_memory() {
    let dir = scratch("mat");
    let s = session(41_000, 3);
    let rows = ten_columns(&s);
    let col_major: Vec<f64> = (0..10)
        .flat_map(|c| rows.iter().map(move |r| r[c]))
        .collect();
    let expected = calibrate(&memory(&s.times, &s.readings), s.g_assumed);
    for compressed in [false, true] {
        let p = dir.join(format!("log{}.mat", if compressed { "-v7" } else { "-v6" }));
        write_mat(&p, &[("data", 41_000, 10, &col_major)], compressed).unwrap();
        let src = source_for_path(&p, &by_index(0, [1, 2, 3])).unwrap();
        assert!(matches!(
            src,
            RecordingSource::File {
                format: FileFormat::Mat,
                ..
            }
        ));
        let info = inspect(&src).unwrap();
        let l = &info.layouts[0];
        assert_eq!(l.width, 10);
        assert_eq!(l.table.as_deref(), Some("data"));
        assert!(
            l.describe()[0].contains("MATLAB MAT v5"),
            "{:?}",
            l.describe()
        );
        let cal = calibrate(&src, s.g_assumed);
        assert_eq!(
            cal.parameters, expected.parameters,
            "compressed {compressed}"
        );
        // The gyro by index too, read in the same pass.
        let g = by_index(0, [1, 2, 3]).gyro_columns(Some([4, 5, 6].map(Column::Index)));
        let mut n = 0;
        for_each_record(&source_for_path(&p, &g).unwrap(), |_, a| {
            assert_eq!(a.len(), 2);
            assert_eq!(a[1], [rows[n][4], rows[n][5], rows[n][6]]);
            n += 1;
            Ok(true)
        })
        .unwrap();
        assert_eq!(n, 41_000);
    }
    // Saved with the samples along the columns (10 × 41000): read transposed, said so.
    let transposed: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    let p = dir.join("wide.mat");
    write_mat(&p, &[("data", 10, 41_000, &transposed)], true).unwrap();
    let src = source_for_path(&p, &by_index(0, [1, 2, 3])).unwrap();
    assert!(inspect(&src).unwrap().layouts[0].notes[0].contains("10 × 41000"));
    assert_eq!(calibrate(&src, s.g_assumed).parameters, expected.parameters);
    // Separate variables of one length: named columns, found by their conventional names.
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let acc: Vec<f64> = (1..4)
        .flat_map(|c| rows.iter().map(move |r| r[c]))
        .collect();
    let gyr: Vec<f64> = (4..7)
        .flat_map(|c| rows.iter().map(move |r| r[c]))
        .collect();
    let p = dir.join("vars.mat");
    write_mat(
        &p,
        &[
            ("t", 41_000, 1, &t),
            ("acc", 41_000, 3, &acc),
            ("gyr", 41_000, 3, &gyr),
            ("note", 1, 1, &[7.0]),
        ],
        true,
    )
    .unwrap();
    let src = source_for_path(&p, &ReadOptions::default()).unwrap();
    let l = inspect(&src).unwrap().layouts.remove(0);
    assert_eq!(
        l.header.as_ref().unwrap()[..4],
        ["t", "acc_1", "acc_2", "acc_3"]
    );
    assert_eq!(calibrate(&src, s.g_assumed).parameters, expected.parameters);
    // Refusals name the file, the variable and what was expected.
    let e = err(&p, &ReadOptions::default().topic(Some("imu".into())));
    assert!(
        e.contains("vars.mat")
            && e.contains("no numeric variable `imu`")
            && e.contains("acc (41000 × 3)"),
        "{e}"
    );
    let e = err(&dir.join("log-v6.mat"), &ReadOptions::default());
    assert!(
        e.contains("no accelerometer columns") && e.contains("by index"),
        "{e}"
    );
    let mut v73 = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Dec  1 10:00:00 2025 HDF5 schema 1.00 .".to_vec();
    v73.resize(512, b' ');
    std::fs::write(dir.join("v73.mat"), &v73).unwrap();
    let e = err(&dir.join("v73.mat"), &ReadOptions::default());
    assert!(e.contains("-v7.3") && e.contains("'-v7'"), "{e}");
    // A MAT file is never read as lines of text, even when the format says text.
    let e = err(
        &dir.join("log-v6.mat"),
        &by_index(0, [1, 2, 3]).format(Some(FileFormat::Text)),
    );
    assert!(
        e.contains("not a text recording") && e.contains("MATLAB MAT v5"),
        "{e}"
    );
}

fn npy_f64(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

#[test]
fn numpy_arrays_structured_arrays_and_archives() {
    let dir = scratch("npy");
    let s = session(14_000, 5);
    let rows = ten_columns(&s);
    let expected = calibrate(&memory(&s.times, &s.readings), s.g_assumed);
    // np.save(FILE, data) of an N × 10 float64 array (C order), written by npyz.
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    let p = dir.join("log.npy");
    write_npy(&p, rows.len(), 10, &flat).unwrap();
    let src = source_for_path(&p, &by_index(0, [1, 2, 3])).unwrap();
    assert!(matches!(
        src,
        RecordingSource::File {
            format: FileFormat::Npy,
            ..
        }
    ));
    assert_eq!(calibrate(&src, s.g_assumed).parameters, expected.parameters);
    // The same in Fortran order, and saved transposed (10 × N).
    let col_major: Vec<f64> = (0..10)
        .flat_map(|c| rows.iter().map(move |r| r[c]))
        .collect();
    for (name, fortran, shape, data) in [
        ("f.npy", true, vec![rows.len(), 10], &col_major),
        ("wide.npy", false, vec![10, rows.len()], &col_major),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, npy_bytes("'<f8'", fortran, &shape, &npy_f64(data))).unwrap();
        let src = source_for_path(&p, &by_index(0, [1, 2, 3])).unwrap();
        assert_eq!(
            calibrate(&src, s.g_assumed).parameters,
            expected.parameters,
            "{name}"
        );
    }
    // A structured array (df.to_records(index=False)): the fields name the columns; the time as
    // datetime64[ns] since the epoch, an int16 status field beside.
    let descr =
        "[('time', '<M8[ns]'), ('ax', '<f8'), ('ay', '<f8'), ('az', '<f8'), ('status', '<i2')]";
    let t0: i64 = 1_733_050_000_000_000_000;
    let mut rec = Vec::new();
    for (t, a) in s.times.iter().zip(&s.readings) {
        rec.extend_from_slice(&(t0 + (t * 1e9).round() as i64).to_le_bytes());
        for v in a {
            rec.extend_from_slice(&v.to_le_bytes());
        }
        rec.extend_from_slice(&3i16.to_le_bytes());
    }
    let p = dir.join("records.npy");
    std::fs::write(&p, npy_bytes(descr, false, &[s.times.len()], &rec)).unwrap();
    let src = source_for_path(&p, &ReadOptions::default()).unwrap();
    let l = inspect(&src).unwrap().layouts.remove(0);
    assert!(l.time_source.contains("`time` (ns)"), "{}", l.time_source);
    let cal = calibrate(&src, s.g_assumed);
    for k in 0..3 {
        assert!((cal.parameters.bias[k] - expected.parameters.bias[k]).abs() < 1e-9);
    }
    // np.savez and np.savez_compressed of t (N,), acc (N, 3), gyr (N, 3).
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let acc: Vec<f64> = rows.iter().flat_map(|r| r[1..4].to_vec()).collect();
    let gyr: Vec<f64> = rows.iter().flat_map(|r| r[4..7].to_vec()).collect();
    for compressed in [false, true] {
        let p = dir.join(format!("log{compressed}.npz"));
        write_npz(
            &p,
            &[
                ("t", npy_bytes("'<f8'", false, &[rows.len()], &npy_f64(&t))),
                (
                    "acc",
                    npy_bytes("'<f8'", false, &[rows.len(), 3], &npy_f64(&acc)),
                ),
                (
                    "gyr",
                    npy_bytes("'<f8'", false, &[rows.len(), 3], &npy_f64(&gyr)),
                ),
                ("rate", npy_bytes("'<f8'", false, &[1], &npy_f64(&[100.0]))),
            ],
            compressed,
        )
        .unwrap();
        let src = source_for_path(&p, &ReadOptions::default()).unwrap();
        assert!(matches!(
            src,
            RecordingSource::File {
                format: FileFormat::Npz,
                ..
            }
        ));
        assert_eq!(calibrate(&src, s.g_assumed).parameters, expected.parameters);
        let e = err(&p, &ReadOptions::default().topic(Some("imu".into())));
        assert!(
            e.contains("no array `imu`") && e.contains("acc [14000, 3]"),
            "{e}"
        );
    }
    // A 1-D array alone is no recording.
    let p = dir.join("one.npy");
    std::fs::write(&p, npy_bytes("'<f8'", false, &[5], &npy_f64(&[1.0; 5]))).unwrap();
    let e = err(&p, &ReadOptions::default());
    assert!(
        e.contains("one.npy") && e.contains("three or more numeric columns"),
        "{e}"
    );
}

fn imu_samples(s: &SimulatedSession) -> Vec<ImuSample> {
    s.times
        .iter()
        .zip(&s.readings)
        .enumerate()
        .map(|(i, (t, a))| ImuSample {
            t: *t,
            accel: *a,
            gyro: [1e-3 * (i as f64 * 0.02).sin(), 0.0, -2e-3],
        })
        .collect()
}

#[test]
fn ros2_bag_in_mcap_with_sensor_msgs_imu() {
    let dir = scratch("mcap");
    let s = session(12_000, 7);
    let imu = imu_samples(&s);
    let t0 = 1_733_050_000_123_000_000i64;
    let p = dir.join("bag_0.mcap");
    let tf: Vec<Vec<u8>> = (0..50).map(|_| vec![0, 1, 0, 0, 1, 2, 3, 4]).collect();
    write_mcap(
        std::fs::File::create(&p).unwrap(),
        "/imu/data",
        &imu,
        t0,
        &[("/tf", "tf2_msgs/msg/TFMessage", tf)],
    )
    .unwrap();
    let src = source_for_path(&p, &ReadOptions::default()).unwrap();
    let l = inspect(&src).unwrap().layouts.remove(0);
    assert_eq!(l.table.as_deref(), Some("/imu/data"));
    assert!(
        l.notes
            .iter()
            .any(|n| n.contains("only sensor_msgs/msg/Imu topic")),
        "{:?}",
        l.notes
    );
    assert!(
        l.tables
            .iter()
            .any(|t| t.contains("/tf (tf2_msgs/msg/TFMessage, 50 messages)")),
        "{:?}",
        l.tables
    );
    assert_eq!(l.units, [("accel".to_string(), "m/s²".to_string())]);
    // The header stamps are the times: the same as in memory, to the nanosecond.
    let mut times = Vec::new();
    let mut readings = Vec::new();
    for_each_record(&src, |t, a| {
        times.push(t);
        readings.push(a[0]);
        Ok(true)
    })
    .unwrap();
    assert_eq!(readings, s.readings);
    for (t, u) in times.iter().zip(&s.times) {
        assert!((t - (t0 as f64 * 1e-9 + u)).abs() < 1e-6, "{t} {u}");
    }
    let expected = calibrate(&memory(&times, &readings), s.g_assumed);
    assert_eq!(calibrate(&src, s.g_assumed).parameters, expected.parameters);
    // The gyro, in rad/s as sensor_msgs/Imu defines it, by the format's own columns.
    let g = ReadOptions::default().find_gyro(true);
    let mut n = 0;
    for_each_record(&source_for_path(&p, &g).unwrap(), |_, a| {
        assert_eq!(a[1], imu[n].gyro);
        n += 1;
        Ok(true)
    })
    .unwrap();
    assert_eq!(n, imu.len());
    // Two IMU topics: choose one; the list says which there are.
    let p2 = dir.join("two.mcap");
    let other: Vec<Vec<u8>> = imu
        .iter()
        .take(100)
        .map(|x| accalib_tests::formats::imu_cdr(x, t0, "imu2"))
        .collect();
    write_mcap(
        std::fs::File::create(&p2).unwrap(),
        "/imu/data",
        &imu,
        t0,
        &[("/imu2/data", "sensor_msgs/msg/Imu", other)],
    )
    .unwrap();
    let e = err(&p2, &ReadOptions::default());
    assert!(
        e.contains("two.mcap")
            && e.contains("2 sensor_msgs/msg/Imu topics")
            && e.contains("--topic"),
        "{e}"
    );
    assert!(e.contains("/imu2/data"), "{e}");
    let one = ReadOptions::default().topic(Some("imu/data".into()));
    assert_eq!(
        for_each_record(&source_for_path(&p2, &one).unwrap(), |_, _| Ok(true))
            .unwrap()
            .samples,
        imu.len()
    );
    let e = err(&p2, &ReadOptions::default().topic(Some("/tf".into())));
    assert!(e.contains("no topic `/tf`"), "{e}");
    let e = err(&p, &ReadOptions::default().topic(Some("/tf".into())));
    assert!(e.contains("`/tf` carries tf2_msgs/msg/TFMessage"), "{e}");
    // A text option does not fit a bag.
    let e = err(&p, &ReadOptions::default().skip_rows(Some(2)));
    assert!(e.contains("`skip_rows` is for delimited text"), "{e}");
}

#[test]
fn px4_ulog_sensor_accel_sensor_combined_and_a_log_cut_short() {
    let dir = scratch("ulog");
    let s = session(12_000, 11);
    let imu = imu_samples(&s);
    let bytes = ulog_bytes(&imu, 5_000_000, 0);
    let p = dir.join("log_1_2025-12-1-10-00-00.ulg");
    std::fs::write(&p, &bytes).unwrap();
    let f32s: Vec<[f64; 3]> = s
        .readings
        .iter()
        .map(|a| a.map(|v| v as f32 as f64))
        .collect();
    // sensor_accel: the driver's readings, timestamp_sample in µs.
    let src = source_for_path(&p, &ReadOptions::default()).unwrap();
    let l = inspect(&src).unwrap().layouts.remove(0);
    assert_eq!(l.table.as_deref(), Some("sensor_accel"));
    assert!(
        l.time_source.contains("`timestamp_sample` (us)"),
        "{}",
        l.time_source
    );
    assert!(
        l.metadata
            .contains(&("sys_name".to_string(), "PX4".to_string())),
        "{:?}",
        l.metadata
    );
    let mut readings = Vec::new();
    let mut times = Vec::new();
    for_each_record(&src, |t, a| {
        times.push(t);
        readings.push(a[0]);
        Ok(true)
    })
    .unwrap();
    assert_eq!(readings, f32s);
    assert!((times[1] - times[0] - (s.times[1] - s.times[0])).abs() < 2e-6);
    let expected = calibrate(&memory(&times, &readings), s.g_assumed);
    assert_eq!(calibrate(&src, s.g_assumed).parameters, expected.parameters);
    // sensor_combined when the gyro is asked for: both triads in one message.
    let g = ReadOptions::default().find_gyro(true);
    let src = source_for_path(&p, &g).unwrap();
    let l = inspect(&src).unwrap().layouts.remove(0);
    assert_eq!(l.table.as_deref(), Some("sensor_combined"));
    assert_eq!(l.units.len(), 2);
    let mut n = 0;
    for_each_record(&src, |_, a| {
        assert_eq!(a[1], imu[n].gyro.map(|v| v as f32 as f64));
        n += 1;
        Ok(true)
    })
    .unwrap();
    assert_eq!(n, imu.len());
    // A log cut short mid-message (the last sensor_accel and sensor_gyro records, 49 bytes
    // each) ends at its last whole message.
    let p3 = dir.join("cut.ulg");
    std::fs::write(&p3, ulog_bytes(&imu, 5_000_000, 49 + 17)).unwrap();
    let info = for_each_record(
        &source_for_path(&p3, &ReadOptions::default()).unwrap(),
        |_, _| Ok(true),
    )
    .unwrap();
    assert_eq!(info.samples, imu.len() - 1);
    // Refusals list what the log holds.
    let e = err(
        &p,
        &ReadOptions::default().topic(Some("vehicle_imu".into())),
    );
    assert!(
        e.contains("no message `vehicle_imu`") && e.contains("sensor_combined (14 fields)"),
        "{e}"
    );
    let e = err(
        &p,
        &ReadOptions::default().topic(Some("sensor_gyro".into())),
    );
    assert!(e.contains("`sensor_gyro` has no accelerometer"), "{e}");
    std::fs::write(dir.join("short.ulg"), b"ULog\x01\x12").unwrap();
    let e = err(&dir.join("short.ulg"), &ReadOptions::default());
    assert!(
        e.contains("short.ulg") && e.contains("not a PX4 ULog log"),
        "{e}"
    );
}

/// Write the fuzz seeds of the new readers (small files of each format, the first byte the
/// harness's options): `cargo test -p accalib-tests --test formats write_fuzz_seeds -- --ignored`.
#[test]
#[ignore]
fn write_fuzz_seeds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz")
        .join("seeds");
    assert!(root.is_dir(), "{}", root.display());
    let s = session(12_000, 2);
    let n = 120;
    let rows: Vec<[f64; 10]> = ten_columns(&s).into_iter().step_by(97).take(n).collect();
    let col_major: Vec<f64> = (0..10)
        .flat_map(|c| rows.iter().map(move |r| r[c]))
        .collect();
    let dir = scratch("seeds");
    let put = |target: &str, name: &str, opt: u8, bytes: &[u8]| {
        let d = root.join(target);
        std::fs::create_dir_all(&d).unwrap();
        let mut v = vec![opt];
        v.extend_from_slice(bytes);
        std::fs::write(d.join(name), v).unwrap();
    };
    for (compressed, name) in [(false, "v6"), (true, "v7")] {
        let p = dir.join(format!("{name}.mat"));
        write_mat(&p, &[("data", n, 10, &col_major)], compressed).unwrap();
        put(
            "mat",
            &format!("{name}-index"),
            2,
            &std::fs::read(&p).unwrap(),
        );
        let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let acc: Vec<f64> = (1..4)
            .flat_map(|c| rows.iter().map(move |r| r[c]))
            .collect();
        write_mat(&p, &[("t", n, 1, &t), ("acc", n, 3, &acc)], compressed).unwrap();
        put(
            "mat",
            &format!("{name}-vars"),
            0,
            &std::fs::read(&p).unwrap(),
        );
    }
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    put(
        "npy",
        "plain",
        2,
        &npy_bytes("'<f8'", false, &[n, 10], &npy_f64(&flat)),
    );
    put(
        "npy",
        "fortran",
        2,
        &npy_bytes("'<f8'", true, &[n, 10], &npy_f64(&col_major)),
    );
    let mut rec = Vec::new();
    for r in &rows {
        rec.extend_from_slice(&((r[0] * 1e9) as i64).to_le_bytes());
        for v in &r[1..4] {
            rec.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    put(
        "npy",
        "records",
        0,
        &npy_bytes(
            "[('time', '<M8[ns]'), ('ax', '<f4'), ('ay', '<f4'), ('az', '<f4')]",
            false,
            &[n],
            &rec,
        ),
    );
    for (compressed, name) in [(false, "stored"), (true, "deflated")] {
        let p = dir.join(format!("{name}.npz"));
        let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let acc: Vec<f64> = rows.iter().flat_map(|r| r[1..4].to_vec()).collect();
        write_npz(
            &p,
            &[
                ("t", npy_bytes("'<f8'", false, &[n], &npy_f64(&t))),
                ("acc", npy_bytes("'<f8'", false, &[n, 3], &npy_f64(&acc))),
            ],
            compressed,
        )
        .unwrap();
        put("npy", name, 8, &std::fs::read(&p).unwrap());
    }
    let imu: Vec<ImuSample> = imu_samples(&s).into_iter().step_by(97).take(n).collect();
    let mut bag = std::io::Cursor::new(Vec::new());
    write_mcap(&mut bag, "/imu", &imu, 1_733_050_000_000_000_000, &[]).unwrap();
    put("mcap", "bag", 0, bag.get_ref());
    put("mcap", "bag-gyro", 1 | 4, bag.get_ref());
    let u = ulog_bytes(&imu, 1_000_000, 0);
    put("ulog", "log", 0, &u);
    put("ulog", "combined", 1 | 4, &u);
    put("ulog", "cut", 0, &ulog_bytes(&imu, 1_000_000, 30));
}
