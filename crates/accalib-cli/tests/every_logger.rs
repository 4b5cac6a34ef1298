//! Issue 19, "every logger's file as it is": the files published by people who calibrate IMUs,
//! given to `accalib` the way their owners would give them (docs/method.md 8.1-8.3): CSV with text
//! columns, a `#` header with trailing spaces and epoch times, quoted fields, a MAT v5 matrix, an
//! MCAP ROS 2 bag, a PX4 ULog log, three logs with jumping epochs and a hold-out, pre-averaged
//! poses and labelled samples with `--plan auto`, imucal's section list without `--plan`, `apply`
//! on what `calibrate` reads, duplicated column names and readings in the wrong unit.

mod common;

use accalib_core::simulate::{Rng, SessionOptions, SimulatedSession, simulate_session};
use accalib_core::{Noise, Plan, Simulation};
use accalib_tests::formats::{ImuSample, ulog_bytes, write_mat, write_mcap};
use common::*;
use std::path::{Path, PathBuf};

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn bias_of(v: &serde_json::Value) -> [f64; 3] {
    [0, 1, 2].map(|i| v["bias"][i].as_f64().unwrap())
}

fn session(plan: Plan, seed: u64) -> SimulatedSession {
    let sim = Simulation::rough_stand(plan, seed).noise(Noise::Gaussian { sigma: 1e-4 });
    simulate_session(&sim, &SessionOptions::default()).unwrap()
}

fn hand_held(seed: u64, poses: usize, rng: &mut Rng) -> SimulatedSession {
    let p: Vec<[f64; 3]> = (0..poses)
        .map(|_| {
            let v = nalgebra::Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            [v.x, v.y, v.z]
        })
        .collect();
    let sim = Simulation::rough_stand(Plan::optimal18(), seed)
        .noise(Noise::Gaussian { sigma: 1e-4 })
        .stand_error(0.0);
    simulate_session(&sim, &SessionOptions::default().poses(Some(p))).unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn rows(s: &SimulatedSession, row: impl Fn(f64, [f64; 3]) -> String) -> String {
    s.times
        .iter()
        .zip(&s.readings)
        .map(|(t, a)| row(*t, *a) + "\n")
        .collect()
}

#[test]
fn csv_with_text_columns_a_comment_header_and_quoted_fields() {
    let dir = scratch("logger-text");
    let sess = session(Plan::optimal18(), 31);
    let g = sess.g_assumed.to_string();
    // A hand-held logger's CSV: the sensor's MAC address and name among the numbers.
    let mac = write(
        &dir,
        "mac.csv",
        &("mac,sensor,time,ax,ay,az,temp\n".to_string()
            + &rows(&sess, |t, a| {
                format!("00:1a:7d:da:71:13,imu9,{t},{},{},{},24.5", a[0], a[1], a[2])
            })),
    );
    let r = accalib(&["calibrate", "--raw", s(&mac), "--g", &g]);
    r.expect_code(0);
    assert!(
        r.stdout.contains("text columns ignored: `mac`, `sensor`"),
        "{}",
        r.stdout
    );
    let reference = json(&accalib(&["calibrate", "--raw", s(&mac), "--g", &g, "--json"]).stdout);
    // The same with the accelerometer named, and with a label column read by `segments`.
    let r = accalib(&["segments", s(&mac), "--accel-columns", "ax,ay,az"]);
    r.expect_code(0);
    // A space-separated log whose names stand in a `#` comment line, epoch seconds, rows
    // ending in a space.
    let hash = write(
        &dir,
        "log.txt",
        &("# time tx ty tz gx gy gz\n".to_string()
            + &rows(&sess, |t, a| {
                format!(
                    "{:.6} {} {} {} 0.001 -0.002 0.0005 ",
                    1_733_050_000.0 + t,
                    a[0],
                    a[1],
                    a[2]
                )
            })),
    );
    let r = accalib(&[
        "calibrate",
        "--raw",
        s(&hash),
        "--accel-columns",
        "tx,ty,tz",
        "--g",
        &g,
        "--json",
    ]);
    r.expect_code(0);
    let v = json(&r.stdout);
    for i in 0..3 {
        // The epoch times shift the detector's windows by a sample here and there.
        assert!(
            (bias_of(&v)[i] - bias_of(&reference)[i]).abs() < 1e-4,
            "{:?} {:?}",
            bias_of(&v),
            bias_of(&reference)
        );
    }
    let r = accalib(&["segments", s(&hash), "--accel-columns", "tx,ty,tz"]);
    assert!(
        r.stdout.contains("column names from the comment line 1"),
        "{}",
        r.stdout
    );
    // Quoted fields with the delimiter inside.
    let quoted = write(
        &dir,
        "quoted.csv",
        &("time,ax,ay,az,note\n".to_string()
            + &rows(&sess, |t, a| {
                format!("{t},{},{},{},\"pose, hand-held\"", a[0], a[1], a[2])
            })),
    );
    let r = accalib(&["calibrate", "--raw", s(&quoted), "--g", &g, "--json"]);
    r.expect_code(0);
    assert_eq!(bias_of(&json(&r.stdout)), bias_of(&reference));
    // A text column beside the readings in `time,a1,a2,a3,label` is ignored by segments too.
    let label = write(
        &dir,
        "label.csv",
        &("time,a1,a2,a3,label\n".to_string()
            + &rows(&sess, |t, a| format!("{t},{},{},{},pose", a[0], a[1], a[2]))),
    );
    accalib(&["segments", s(&label), "--accel-columns", "a1,a2,a3"]).expect_code(0);
    accalib(&["calibrate", "--raw", s(&label), "--g", &g]).expect_code(0);
    // Duplicated column names are refused with the column numbers.
    let dup = write(
        &dir,
        "dup.csv",
        "time,a1,a2,a3,a1\n0,1,0,0,1\n0.01,1,0,0,1\n",
    );
    accalib(&["calibrate", "--raw", s(&dup)])
        .expect_code(2)
        .expect_stderr("the column name `a1` appears 2 times (columns 1 and 4, numbered from 0)");
    let dup = write(&dir, "dup_obs.csv", "position,a1,a2,a3,a1\n1,1,0,0,1\n");
    accalib(&["calibrate", s(&dup)])
        .expect_code(2)
        .expect_stderr("`a1` appears 2 times (columns 1 and 4, numbered from 0)");
    // A binary file given as text is named, not read as lines.
    let bin = dir.join("x.csv");
    std::fs::write(&bin, b"\x93NUMPY\x01\x00v\x00{'descr': '<f8'}").unwrap();
    accalib(&["segments", s(&bin), "--format", "text"])
        .expect_code(2)
        .expect_stderr("not a text recording");
}

#[test]
fn a_mat_file_a_ros2_bag_and_a_px4_log_by_their_own_columns() {
    let dir = scratch("logger-binary");
    let sess = session(Plan::optimal18(), 33);
    let g = sess.g_assumed.to_string();
    let n = sess.times.len();
    // A lab's MAT file: data = [t, acc, gyr, mag], N × 10.
    let mut cols = vec![0.0; n * 10];
    for (i, (t, a)) in sess.times.iter().zip(&sess.readings).enumerate() {
        let row = [*t, a[0], a[1], a[2], 0.0, 0.0, 0.0, 20.0, -3.0, 41.0];
        for (c, v) in row.iter().enumerate() {
            cols[c * n + i] = *v;
        }
    }
    let mat = dir.join("session.mat");
    write_mat(&mat, &[("data", n, 10, &cols)], true).unwrap();
    let csv = write(
        &dir,
        "session.csv",
        &("time,ax,ay,az\n".to_string()
            + &rows(&sess, |t, a| format!("{t},{},{},{}", a[0], a[1], a[2]))),
    );
    let from_csv = json(&accalib(&["calibrate", "--raw", s(&csv), "--g", &g, "--json"]).stdout);
    let r = accalib(&[
        "calibrate",
        "--raw",
        s(&mat),
        "--time-column",
        "0",
        "--accel-columns",
        "1,2,3",
        "--g",
        &g,
        "--json",
    ]);
    r.expect_code(0);
    assert_eq!(bias_of(&json(&r.stdout)), bias_of(&from_csv));
    accalib(&["segments", s(&mat)])
        .expect_code(2)
        .expect_stderr("name them by index with --accel-columns A,B,C");
    // A ROS 2 bag: the only sensor_msgs/msg/Imu topic, in m/s² as the message defines.
    let imu: Vec<ImuSample> = sess
        .times
        .iter()
        .zip(&sess.readings)
        .map(|(t, a)| ImuSample {
            t: *t,
            accel: *a,
            gyro: [0.0; 3],
        })
        .collect();
    let bag = dir.join("bag_0.mcap");
    write_mcap(
        std::fs::File::create(&bag).unwrap(),
        "/imu/data_raw",
        &imu,
        1_733_050_000_000_000_000,
        &[],
    )
    .unwrap();
    let r = accalib(&["calibrate", "--raw", s(&bag), "--g", &g]);
    r.expect_code(0);
    assert!(
        r.stdout
            .contains("read as an MCAP file (ROS 2 bag) (`/imu/data_raw`)"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("in m/s² (as the format defines)"),
        "{}",
        r.stdout
    );
    accalib(&["segments", s(&bag), "--topic", "/imu/data"])
        .expect_code(2)
        .expect_stderr(
            "the bag has no topic `/imu/data`; its topics are: /imu/data_raw (sensor_msgs/msg/Imu",
        );
    // A PX4 log: sensor_accel, the driver's readings.
    let ulg = dir.join("log.ulg");
    std::fs::write(&ulg, ulog_bytes(&imu, 1_000_000, 0)).unwrap();
    let r = accalib(&["calibrate", "--raw", s(&ulg), "--g", &g]);
    r.expect_code(0);
    assert!(
        r.stdout
            .contains("`sensor_accel` taken: the driver's readings"),
        "{}",
        r.stdout
    );
    let r = accalib(&["segments", s(&ulg), "--topic", "sensor_combined"]);
    r.expect_code(0);
    assert!(r.stdout.contains("`accelerometer_m_s2[0]`"), "{}", r.stdout);
    // A text option for a bag is refused in the flags' words.
    accalib(&["segments", s(&bag), "--delimiter", "tab"])
        .expect_code(2)
        .expect_stderr("--delimiter is for delimited text");
}

#[test]
fn three_logs_with_jumping_epochs_and_a_hold_out() {
    let dir = scratch("logger-three");
    let mut rng = Rng::new(91);
    let mut files = Vec::new();
    for (k, epoch) in [1_733_050_000.0, 1_733_052_000.0, 1_733_054_100.0]
        .iter()
        .enumerate()
    {
        let sess = hand_held(70, 16, &mut rng);
        files.push(write(
            &dir,
            &format!("log{k}.csv"),
            &("timestamp,ax,ay,az\n".to_string()
                + &rows(&sess, |t, a| {
                    format!("{:.4},{},{},{}", epoch + t, a[0], a[1], a[2])
                })),
        ));
    }
    let g = hand_held(70, 1, &mut rng).g_assumed.to_string();
    let r = accalib(&[
        "calibrate",
        "--raw",
        s(&files[0]),
        s(&files[1]),
        "--plan",
        "auto",
        "--g",
        &g,
        "--holdout",
        s(&files[2]),
    ]);
    r.expect_code(0);
    assert!(
        r.stdout.contains("2 recordings calibrated together"),
        "{}",
        r.stdout
    );
    let line = r
        .stdout
        .lines()
        .find(|l| l.contains("hold-out on"))
        .unwrap_or_else(|| panic!("{}", r.stdout));
    let rms: f64 = line
        .split("RMS |c|/g' - 1 = ")
        .nth(1)
        .and_then(|x| x.split(' ').next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    assert!(rms < 1e-4, "{line}");
    assert!(line.contains("16 static windows"), "{line}");
    // Every recording and the hold-out file are inputs: -o over any of them is refused (also
    // with --force), and each is left as it was.
    let before: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(f).unwrap()).collect();
    for (out, force) in [(1, false), (2, false), (2, true)] {
        let mut args = vec![
            "calibrate",
            "--raw",
            s(&files[0]),
            s(&files[1]),
            "--plan",
            "auto",
            "--g",
            &g,
            "--holdout",
            s(&files[2]),
            "-o",
            s(&files[out]),
        ];
        if force {
            args.push("--force");
        }
        accalib(&args)
            .expect_code(2)
            .expect_stderr("same file as the input");
    }
    for (f, b) in files.iter().zip(&before) {
        assert_eq!(&std::fs::read(f).unwrap(), b, "{f:?} changed");
    }
    // The gyro cannot integrate across files: said before anything is read.
    accalib(&[
        "calibrate",
        "--raw",
        s(&files[0]),
        s(&files[1]),
        "--plan",
        "auto",
        "--gyro-unit",
        "rad/s",
    ])
    .expect_code(2)
    .expect_stderr("the gyro stage integrates the motions between the poses of one recording");
    // Rows of one file: calibrated on the first 60 %, scored on the rest.
    let big = {
        let sess = hand_held(71, 36, &mut rng);
        write(
            &dir,
            "one.csv",
            &("t,ax,ay,az\n".to_string()
                + &rows(&sess, |t, a| format!("{t},{},{},{}", a[0], a[1], a[2]))),
        )
    };
    let r = accalib(&[
        "calibrate",
        "--raw",
        s(&big),
        "--plan",
        "auto",
        "--g",
        &g,
        "--rows",
        "..60%",
        "--holdout-rows",
        "rest",
    ]);
    r.expect_code(0);
    assert!(r.stdout.contains("rows 60%..: "), "{}", r.stdout);
    accalib(&[
        "calibrate",
        "--raw",
        s(&big),
        "--plan",
        "auto",
        "--holdout-rows",
        "rest",
    ])
    .expect_code(2)
    .expect_stderr("--holdout-rows rest scores the rows --rows leaves out");
}

#[test]
fn pre_averaged_poses_and_labelled_samples_with_plan_auto() {
    let dir = scratch("logger-poses");
    let mut rng = Rng::new(13);
    let sess = hand_held(72, 30, &mut rng);
    let g = sess.g_assumed;
    // One row of three means per pose, in g, no labels, no directions.
    let mut text = String::from("ax,ay,az\n");
    for m in &sess.hand_cut {
        text.push_str(&format!("{},{},{}\n", m[0] / g, m[1] / g, m[2] / g));
    }
    let poses = write(&dir, "poses.csv", &text);
    accalib(&["calibrate", s(&poses), "--g", "1"])
        .expect_code(2)
        .expect_stderr("or --plan auto for the data's own directions");
    let r = accalib(&["calibrate", s(&poses), "--g", "1", "--plan", "auto"]);
    r.expect_code(0);
    assert!(r.stdout.contains("one row per pose"), "{}", r.stdout);
    assert!(r.stdout.contains("only means are given"), "{}", r.stdout);
    // Labelled samples: a position number and three readings per row.
    let mut text = String::from("position;a1;a2;a3\n");
    for (p, m) in sess.hand_cut.iter().enumerate() {
        for j in 0..20 {
            let w = 1e-4 * ((j * 3 + p) as f64).cos();
            text.push_str(&format!("{};{};{};{}\n", p + 1, m[0] + w, m[1] - w, m[2]));
        }
    }
    let labelled = write(&dir, "labelled.csv", &text);
    let r = accalib(&[
        "calibrate",
        s(&labelled),
        "--g",
        &g.to_string(),
        "--plan",
        "auto",
        "--json",
    ]);
    r.expect_code(0);
    let v = json(&r.stdout);
    for i in 0..3 {
        assert!(
            (bias_of(&v)[i] - sess.truth.bias[i]).abs() < 3e-4 * g,
            "{:?}",
            bias_of(&v)
        );
    }
}

#[test]
fn imucal_section_list_without_plan_is_plan_six() {
    let csv = repo_root().join("tests/data/real/imucal_example_ferraris_session.csv");
    let list = repo_root().join("tests/data/real/imucal_example_ferraris_session_list.json");
    let base = [
        "calibrate",
        "--raw",
        s(&csv),
        "--rate",
        "102.4",
        "--sections",
        s(&list),
        "--g",
        "9.81",
    ];
    let with = accalib(&[&base[..], &["--plan", "six", "--json"]].concat());
    with.expect_code(0);
    let without = accalib(&[&base[..], &["--json"]].concat());
    without.expect_code(0);
    assert_eq!(json(&with.stdout), json(&without.stdout));
    let r = accalib(&base);
    r.expect_code(0);
    assert!(
        r.stdout
            .contains("plan six inferred: the section list names imucal's six faces"),
        "{}",
        r.stdout
    );
    // With a gyro flag the gyro columns (gyr_x, gyr_y, gyr_z) are found and the section list's
    // rotations calibrate it; the accelerometer columns need not be named either.
    let r = accalib(&[&base[..], &["--gyro-unit", "deg/s"]].concat());
    r.expect_code(0);
    assert!(
        r.stdout
            .contains("the gyro columns were not named: `gyr_x,gyr_y,gyr_z` taken"),
        "{}",
        r.stdout
    );
    let r = accalib(
        &[
            &base[..],
            &[
                "--gyro-columns",
                "gyr_x,gyr_y,gyr_z",
                "--gyro-unit",
                "deg/s",
            ],
        ]
        .concat(),
    );
    r.expect_code(0);
    // Without --gyro-unit the list's three -360° rotations tell it: deg/s, the same result.
    let json_of = |extra: &[&str]| {
        let r = accalib(
            &[
                &base[..],
                &["--gyro-columns", "gyr_x,gyr_y,gyr_z", "--json"],
                extra,
            ]
            .concat(),
        );
        r.expect_code(0);
        json(&r.stdout)
    };
    assert_eq!(json_of(&[]), json_of(&["--gyro-unit", "deg/s"]));
    let told = accalib(&[&base[..], &["--gyro-columns", "gyr_x,gyr_y,gyr_z"]].concat());
    told.expect_code(0);
    assert!(
        told.stdout.contains(
            "the gyro unit was not given: deg/s inferred from the 3 annotated rotation(s)"
        ),
        "{}",
        told.stdout
    );
    assert!(
        r.stdout
            .contains("the accelerometer columns were not named: `acc_x,acc_y,acc_z` taken"),
        "{}",
        r.stdout
    );
}

/// Item 5 of issue 19: a section list with rotations selects the gyro plan. imucal's real
/// session names three rotations and has gyro columns (gyr_x, gyr_y, gyr_z): with no gyro flag
/// the gyro is calibrated too (its unit told by the rotations), the report says so and how to
/// skip it; the accelerometer is the same as with `--plan six` and as with `--no-gyro`; a
/// recording without gyro columns is calibrated as before.
#[test]
fn imucal_section_list_with_rotations_calibrates_the_gyro() {
    let csv = repo_root().join("tests/data/real/imucal_example_ferraris_session.csv");
    let list = repo_root().join("tests/data/real/imucal_example_ferraris_session_list.json");
    let text = std::fs::read_to_string(&list).unwrap();
    assert!(
        ["x_rot", "y_rot", "z_rot"].iter().all(|r| text.contains(r)),
        "the real list has rotations"
    );
    let sections = |recording: &Path| {
        let args = ["calibrate", "--raw", "", "--rate", "102.4", "--sections"];
        let mut v: Vec<String> = args.iter().map(|a| a.to_string()).collect();
        v[2] = s(recording).to_string();
        v.extend([s(&list).to_string(), "--g".into(), "9.81".into()]);
        v
    };
    let owned = sections(&csv);
    let base: Vec<&str> = owned.iter().map(String::as_str).collect();
    let run = |extra: &[&str]| {
        let r = accalib(&[&base[..], extra].concat());
        r.expect_code(0);
        r
    };
    let inferred = json(&run(&["--json"]).stdout);
    assert_eq!(inferred["plan"], "six");
    assert_eq!(
        inferred["gyro"]["unit"]["kind"], "deg-per-second",
        "{inferred}"
    );
    // The same as naming the gyro columns (the unit still told by the rotations).
    let named = json(&run(&["--gyro-columns", "gyr_x,gyr_y,gyr_z", "--json"]).stdout);
    assert_eq!(inferred, named);
    // The accelerometer is the same with --plan six and without the gyro.
    let six = json(&run(&["--plan", "six", "--json"]).stdout);
    assert_eq!(inferred, six);
    let alone = json(&run(&["--no-gyro", "--json"]).stdout);
    assert!(alone.get("gyro").is_none(), "{alone}");
    for key in [
        "plan",
        "bias",
        "scale_error",
        "skew_rad",
        "matrix",
        "guaranteed",
    ] {
        assert_eq!(inferred[key], alone[key], "{key}");
    }
    let report = run(&[]).stdout;
    assert!(
        report.contains("the section list names 3 rotation(s) and the recording has gyro columns `gyr_x,gyr_y,gyr_z`: the gyro is calibrated too, its unit told by the rotations unless given (to calibrate the accelerometer alone: --no-gyro, Python gyro=False)"),
        "{report}"
    );
    assert!(report.contains("Gyro (docs/method.md 10)"), "{report}");
    let alone = run(&["--no-gyro"]).stdout;
    assert!(!alone.contains("Gyro (docs/method.md 10)"), "{alone}");
    assert!(!alone.contains("the gyro is calibrated too,"), "{alone}");
    accalib(&[&base[..], &["--no-gyro", "--gyro-unit", "deg/s"]].concat())
        .expect_code(2)
        .expect_stderr("cannot be used with");
    // The same session without its gyro columns: the accelerometer alone, nothing inferred.
    let dir = scratch("logger-rotations-no-gyro");
    let acc_only: String = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            format!("{},{},{},{}\n", f[0], f[4], f[5], f[6])
        })
        .collect();
    let acc_csv = write(&dir, "acc_only.csv", &acc_only);
    let owned = sections(&acc_csv);
    let acc_base: Vec<&str> = owned.iter().map(String::as_str).collect();
    let r = accalib(&[&acc_base[..], &["--json"]].concat());
    r.expect_code(0);
    let v = json(&r.stdout);
    assert!(v.get("gyro").is_none(), "{v}");
    assert_eq!(v["bias"], inferred["bias"]);
}

#[test]
fn apply_reads_what_calibrate_reads_and_refuses_another_unit() {
    let dir = scratch("logger-apply");
    accalib_in(
        &dir,
        &["calibrate", s(&example("rough18.csv")), "-o", "cal.json"],
    )
    .expect_code(0);
    let cal = json(&std::fs::read_to_string(dir.join("cal.json")).unwrap());
    // Semicolon-separated readings with `#` comment lines, as calibrate reads them.
    let src = std::fs::read_to_string(example("rough18.csv")).unwrap();
    let mut semi = String::from("# exported by the stand software\n# units: m/s^2\n");
    for (k, l) in src.lines().enumerate() {
        semi.push_str(&l.replace(',', ";"));
        semi.push('\n');
        if k == 10 {
            semi.push_str("# pause\n");
        }
    }
    write(&dir, "semi.csv", &semi);
    let r = accalib_in(&dir, &["apply", "cal.json", "semi.csv", "-o", "out.csv"]);
    r.expect_code(0).expect_stderr("corrected 900 rows");
    let out = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    assert!(
        out.starts_with(
            "# exported by the stand software\n# units: m/s^2\nposition;a1;a2;a3;f1;f2;f3\n"
        ),
        "{}",
        &out[..200]
    );
    let row = out.lines().nth(3).unwrap();
    let f: Vec<f64> = row.split(';').skip(4).map(|x| x.parse().unwrap()).collect();
    let norm = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
    assert!(
        (norm / cal["g"].as_f64().unwrap() - 1.0).abs() < 1e-3,
        "{row}"
    );
    // The same readings in g against the m/s² calibration: refused, nothing written.
    let mut in_g = String::from("position,a1,a2,a3\n");
    for l in src.lines().skip(1) {
        let v: Vec<&str> = l.split(',').collect();
        let a: Vec<String> = v[1..4]
            .iter()
            .map(|x| (x.parse::<f64>().unwrap() / 9.80665).to_string())
            .collect();
        in_g.push_str(&format!("{},{}\n", v[0], a.join(",")));
    }
    write(&dir, "in_g.csv", &in_g);
    accalib_in(&dir, &["apply", "cal.json", "in_g.csv", "-o", "g_out.csv"])
        .expect_code(2)
        .expect_stderr(
            "the readings look like they are in g while the calibration was made in m/s²",
        );
    assert!(!dir.join("g_out.csv").exists());
}

/// One file per pose (a logger started and stopped at each face of the stand): each file its
/// own recording, the positions matched across the files to the plan, the same calibration as
/// the session in one file.
#[test]
fn one_file_per_pose_calibrates_as_the_whole_session() {
    let dir = scratch("logger-per-pose");
    let sess = session(Plan::optimal18(), 35);
    let g = sess.g_assumed.to_string();
    let whole = write(
        &dir,
        "session.csv",
        &("time,ax,ay,az\n".to_string()
            + &rows(&sess, |t, a| format!("{t},{},{},{}", a[0], a[1], a[2]))),
    );
    // Cut half way between one dwell's end and the next one's start.
    let mut dwells = sess.dwells.clone();
    dwells.sort_by(|a, b| a.1.total_cmp(&b.1));
    assert_eq!(dwells.len(), 18);
    let cuts: Vec<f64> = dwells.windows(2).map(|w| 0.5 * (w[0].2 + w[1].1)).collect();
    let mut files: Vec<String> = vec!["time,ax,ay,az\n".to_string(); 18];
    for (t, a) in sess.times.iter().zip(&sess.readings) {
        let k = cuts.iter().filter(|c| *t > **c).count();
        files[k].push_str(&format!("{t},{},{},{}\n", a[0], a[1], a[2]));
    }
    let paths: Vec<PathBuf> = files
        .iter()
        .enumerate()
        .map(|(k, text)| write(&dir, &format!("pose{:02}.csv", k + 1), text))
        .collect();
    let mut args = vec!["calibrate", "--raw"];
    args.extend(paths.iter().map(|p| s(p)));
    args.extend(["--plan", "optimal18", "--g", &g, "--json"]);
    let per_pose = accalib(&args);
    per_pose.expect_code(0);
    let one = accalib(&[
        "calibrate",
        "--raw",
        s(&whole),
        "--plan",
        "optimal18",
        "--g",
        &g,
        "--json",
    ]);
    one.expect_code(0);
    let (a, b) = (
        bias_of(&json(&per_pose.stdout)),
        bias_of(&json(&one.stdout)),
    );
    for i in 0..3 {
        // The detector trims each file's edges on its own: a few samples of each dwell differ,
        // which moves the estimate by a fraction of the noise (sigma 1e-4).
        assert!((a[i] - b[i]).abs() < 1e-4, "{a:?} {b:?}");
        assert!(
            (a[i] - sess.truth.bias[i]).abs() < 1e-3,
            "{a:?} {:?}",
            sess.truth.bias
        );
    }
    // The report names every file read.
    let mut text_args = args.clone();
    text_args.pop();
    let r = accalib(&text_args);
    r.expect_code(0);
    assert!(
        r.stdout.contains("18 recordings calibrated together"),
        "{}",
        r.stdout
    );
}
