//! The gyro on the command line (issue 11, docs/method.md 10.11): `simulate --continuous
//! --gyro`, `calibrate --raw ... --gyro-columns` (simulated, imu_tk's Xsens log, imucal's
//! session with its section list), `apply` with the gyro columns, and the refusals with their
//! messages.

mod common;

use accalib_core::Calibration;
use accalib_core::gyro::{AccelReference, GyroRecording, StaticInterval, evaluate_motions};
use accalib_core::recording::{RecordingSource, SegmentOptions, detect};
use common::{accalib, accalib_in, repo_root, s, scratch};

fn real(name: &str) -> String {
    repo_root()
        .join("tests/data/real")
        .join(name)
        .display()
        .to_string()
}

/// A simulated session with a gyro, calibrated and applied.
#[test]
fn simulate_calibrate_apply_with_a_gyro() {
    let dir = scratch("gyro-sim");
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "optimal18",
            "--continuous",
            "--gyro",
            "--noise",
            "1e-4",
            "--rate",
            "50",
            "--seed",
            "5",
            "-o",
            "rec.csv",
            "--truth",
            "truth.json",
        ],
    )
    .expect_code(0);
    let text = std::fs::read_to_string(dir.join("rec.csv")).unwrap();
    assert!(
        text.starts_with("time,a1,a2,a3,g1,g2,g3\n"),
        "{}",
        &text[..60]
    );
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("truth.json")).unwrap()).unwrap();
    let gt = &truth["gyro"];
    assert_eq!(gt["unit"], "rad/s");
    let run = accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "rec.csv",
            "--accel-columns",
            "a1,a2,a3",
            "--gyro-columns",
            "g1,g2,g3",
            "--gyro-unit",
            "rad/s",
            "-o",
            "cal.json",
        ],
    );
    assert!(run.code == 0 || run.code == 1, "{}", run.stderr);
    assert!(
        run.stdout.contains("Gyro (docs/method.md 10)"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("gyro_scale_1"));
    assert!(run.stdout.contains("Gyro budget"));
    let cal = Calibration::load(&dir.join("cal.json")).unwrap();
    let g = cal.gyro.as_ref().expect("a gyro section");
    for i in 0..3 {
        let k = gt["scale_error"][i].as_f64().unwrap();
        let b = gt["bias"][i].as_f64().unwrap();
        assert!(
            (g.scale_error[i] - k).abs() < 2e-3,
            "{i}: {} vs {k}",
            g.scale_error[i]
        );
        assert!((g.bias[i] - b).abs() < 2e-3, "{i}: {} vs {b}", g.bias[i]);
    }
    // apply: the gyro columns g1,g2,g3 are found and corrected into w1,w2,w3 (rad/s).
    accalib_in(&dir, &["apply", "cal.json", "rec.csv", "-o", "out.csv"]).expect_code(0);
    let out = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    let mut lines = out.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,a1,a2,a3,g1,g2,g3,f1,f2,f3,w1,w2,w3"
    );
    // The first row is at rest: the corrected rate is the noise (1e-3 rad/s), not the bias.
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    for k in 10..13 {
        assert!(first[k].abs() < 6e-3, "{first:?}");
    }
    // --gyro-columns names them explicitly; a missing one is named.
    accalib_in(
        &dir,
        &[
            "apply",
            "cal.json",
            "rec.csv",
            "-o",
            "out2.csv",
            "--gyro-columns",
            "g1,g2,gz",
        ],
    )
    .expect_code(2)
    .expect_stderr("no gyro `gyro` column `gz`");
    assert!(!dir.join("out2.csv").exists());
}

/// imu_tk's Xsens log on the command line: both sensors from the first 60 % of the rows
/// (`--rows ..60%`, the accelerometer by `--plan auto`, the gyro from the datasheet's 4770
/// counts per rad/s); the written calibration carries each pose's vertical into the next
/// across the motions of the last 40 % within 0.70° RMS (imu_tk: 0.70°).
#[test]
fn xsens_on_the_command_line() {
    let dir = scratch("gyro-xsens");
    let cal_path = dir.join("xsens.json");
    let run = accalib(&[
        "calibrate",
        "--raw",
        &real("imu_tk_xsens_acc.txt"),
        "--gyro-file",
        &real("imu_tk_xsens_gyro.txt"),
        "--accel-columns",
        "1,2,3",
        "--time-column",
        "0",
        "--plan",
        "auto",
        "--raw-auto",
        "--g",
        "9.81744",
        "--gyro-raw-scale",
        "4770",
        "--rows",
        "..60%",
        "-o",
        s(&cal_path),
    ]);
    run.expect_code(0);
    assert!(
        run.stdout.contains("rows 0..30705 of 51175"),
        "{}",
        run.stdout
    );
    let cal = Calibration::load(&cal_path).unwrap();
    let g = cal.gyro.as_ref().unwrap();
    // The hold-out: rows 30705.. of both logs.
    let read = |name: &str| -> (Vec<f64>, Vec<[f64; 3]>) {
        let text = std::fs::read_to_string(real(name)).unwrap();
        let mut t = Vec::new();
        let mut v = Vec::new();
        for line in text.lines() {
            let x: Vec<f64> = line
                .split_whitespace()
                .map(|c| c.parse().unwrap())
                .collect();
            t.push(x[0]);
            v.push([x[1], x[2], x[3]]);
        }
        (t, v)
    };
    let (t, a) = read("imu_tk_xsens_acc.txt");
    let (_, w) = read("imu_tk_xsens_gyro.txt");
    let n = t.len() * 6 / 10;
    let hold = GyroRecording {
        times: &t[n..],
        accel: &a[n..],
        gyro: &w[n..],
    };
    let seg = detect(
        &RecordingSource::Memory {
            readings: &a[n..],
            times: Some(&t[n..]),
            rate_hz: None,
        },
        &SegmentOptions::default(),
    )
    .unwrap();
    let statics = StaticInterval::from_segments(seg.segments.iter());
    let checks = evaluate_motions(
        &hold,
        &AccelReference::from_calibration(&cal),
        &g.model,
        &statics,
        None,
    )
    .unwrap();
    let rms =
        (checks.iter().map(|c| c.residual_deg.powi(2)).sum::<f64>() / checks.len() as f64).sqrt();
    eprintln!(
        "Xsens via the CLI: {} hold-out motions, RMS {rms:.3}° (imu_tk 0.70°)",
        checks.len()
    );
    assert!(checks.len() >= 10);
    assert!(rms <= 0.70, "{rms}");
}

/// imucal's session with its section list on the command line: the gyro bias within 0.01 deg/s
/// of imucal's b_g, the scale errors within 3e-3 of its diag(K_g) − 1; the imucal export of
/// that calibration carries the gyro.
#[test]
fn imucal_on_the_command_line() {
    let dir = scratch("gyro-imucal");
    let cal_path = dir.join("imucal.json");
    let run = accalib(&[
        "calibrate",
        "--raw",
        &real("imucal_example_ferraris_session.csv"),
        "--index-column",
        "n_samples",
        "--rate",
        "102.4",
        "--accel-columns",
        "acc_x,acc_y,acc_z",
        "--gyro-columns",
        "gyr_x,gyr_y,gyr_z",
        "--sections",
        &real("imucal_example_ferraris_session_list.json"),
        "--plan",
        "six",
        "--g",
        "9.81",
        "--gyro-unit",
        "deg/s",
        "-o",
        s(&cal_path),
    ]);
    run.expect_code(0);
    assert!(run.stdout.contains("x_rot"), "{}", run.stdout);
    assert!(run.stdout.contains("motions-and-known-rotations"));
    let cal = Calibration::load(&cal_path).unwrap();
    let g = cal.gyro.as_ref().unwrap();
    let b_g = [-0.599669, -0.369843, 0.058774];
    let k_g = [1.027924, 0.982428, 0.998310];
    eprintln!(
        "imucal via the CLI: bias {:?} (imucal {b_g:?}), scale errors {:?} (imucal {:?})",
        g.bias,
        g.scale_error,
        k_g.map(|k| k - 1.0)
    );
    for i in 0..3 {
        assert!((g.bias[i] - b_g[i]).abs() <= 0.01, "{:?}", g.bias);
        assert!(
            (g.scale_error[i] - (k_g[i] - 1.0)).abs() <= 3e-3,
            "{:?}",
            g.scale_error
        );
    }
    let out = dir.join("imucal_export.json");
    accalib(&["export", "--to", "imucal", s(&cal_path), "-o", s(&out)]).expect_code(0);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let b0 = v["b_g"][0].as_f64().unwrap();
    assert!((b0 - g.bias[0]).abs() < 1e-12, "{v}");
    assert!((v["K_g"][1][1].as_f64().unwrap() - (1.0 + g.scale_error[1])).abs() < 1e-12);
}

/// Bad gyro input: every refusal says what is wrong and how to fix it (exit status 2).
#[test]
fn bad_gyro_input_is_refused_with_its_message() {
    let csv = real("imucal_example_ferraris_session.csv");
    let base = [
        "calibrate",
        "--raw",
        csv.as_str(),
        "--index-column",
        "n_samples",
        "--rate",
        "102.4",
        "--accel-columns",
        "acc_x,acc_y,acc_z",
        "--plan",
        "six",
        "--g",
        "9.81",
    ];
    let with = |extra: &[&str]| {
        let mut v: Vec<&str> = base.to_vec();
        v.extend_from_slice(extra);
        accalib(&v)
    };
    // The gyro unit missing.
    with(&["--gyro-columns", "gyr_x,gyr_y,gyr_z"])
        .expect_code(2)
        .expect_stderr("the gyro unit is missing: give --gyro-unit rad/s or --gyro-unit deg/s, or --gyro-raw-scale S");
    // An unknown unit.
    with(&["--gyro-columns", "gyr_x,gyr_y,gyr_z", "--gyro-unit", "rpm"])
        .expect_code(2)
        .expect_stderr("unknown gyro unit `rpm`");
    // Both a unit and a raw scale.
    with(&[
        "--gyro-columns",
        "gyr_x,gyr_y,gyr_z",
        "--gyro-unit",
        "deg/s",
        "--gyro-raw-scale",
        "100",
    ])
    .expect_code(2)
    .expect_stderr("cannot be used with");
    // Gyro columns the file does not have.
    with(&["--gyro-columns", "gx,gy,gz", "--gyro-unit", "deg/s"])
        .expect_code(2)
        .expect_stderr("no gyro `gyro` column `gx`; the header has `n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z`");
    // A gyro flag without gyro columns: they are found by their conventional names (gyr_x,
    // gyr_y, gyr_z here), and the unit is still needed.
    with(&["--latitude", "48"])
        .expect_code(2)
        .expect_stderr("the gyro unit is missing");
    // A latitude out of range, a zero rotation angle, a bad row range.
    with(&[
        "--gyro-columns",
        "gyr_x,gyr_y,gyr_z",
        "--gyro-unit",
        "deg/s",
        "--latitude",
        "95",
    ])
    .expect_code(2)
    .expect_stderr("latitude");
    with(&[
        "--gyro-columns",
        "gyr_x,gyr_y,gyr_z",
        "--gyro-unit",
        "deg/s",
        "--rotation-angle",
        "0",
    ])
    .expect_code(2)
    .expect_stderr("nonzero number of degrees");
    with(&[
        "--gyro-columns",
        "gyr_x,gyr_y,gyr_z",
        "--gyro-unit",
        "deg/s",
        "--rows",
        "60%",
    ])
    .expect_code(2)
    .expect_stderr("is not a row range");
    // One pose only: no motion and no rotation determines the scale.
    let r = with(&[
        "--gyro-columns",
        "gyr_x,gyr_y,gyr_z",
        "--gyro-unit",
        "deg/s",
        "--rows",
        "0..1300",
    ]);
    assert_ne!(r.code, 0, "{}", r.stdout);
    // apply --gyro-columns with a calibration without a gyro.
    let dir = scratch("gyro-bad");
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "optimal18",
            "--seed",
            "3",
            "--continuous",
            "--noise",
            "1e-4",
            "-o",
            "rec.csv",
        ],
    )
    .expect_code(0);
    let run = accalib_in(&dir, &["calibrate", "--raw", "rec.csv", "-o", "cal.json"]);
    assert!(run.code == 0 || run.code == 1, "{}", run.stderr);
    accalib_in(
        &dir,
        &[
            "apply",
            "cal.json",
            "rec.csv",
            "-o",
            "out.csv",
            "--gyro-columns",
            "g1,g2,g3",
        ],
    )
    .expect_code(2)
    .expect_stderr("has no gyro calibration");
    // --gyro-columns needs three names.
    accalib_in(
        &dir,
        &[
            "apply",
            "cal.json",
            "rec.csv",
            "-o",
            "out.csv",
            "--gyro-columns",
            "g1,g2",
        ],
    )
    .expect_code(2)
    .expect_stderr("expected three comma-separated column names");
}
