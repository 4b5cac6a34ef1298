//! Issue 10, "Reading what devices write": recordings as loggers and peers' tools write them,
//! read by their exact commands: delimiters, header-less files by column index, metadata lines,
//! time units and sample-index columns, several accelerometers in one file, imucal's section
//! list and an edited `segments --json`, and the two real sessions of `tests/data/real` as
//! they are.

mod common;

use accalib_core::simulate::{SessionOptions, SimulatedSession, simulate_session};
use accalib_core::{Noise, Plan, Simulation};
use common::*;
use std::path::{Path, PathBuf};

fn real(name: &str) -> PathBuf {
    repo_root()
        .join("tests")
        .join("data")
        .join("real")
        .join(name)
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn session(plan: Plan, seed: u64) -> SimulatedSession {
    let sim = Simulation::rough_stand(plan, seed).noise(Noise::Gaussian { sigma: 1e-4 });
    simulate_session(&sim, &SessionOptions::default()).unwrap()
}

/// Write a session with `row(t, a)` giving each line after `head`.
fn write(
    dir: &Path,
    name: &str,
    head: &str,
    s: &SimulatedSession,
    row: impl Fn(f64, [f64; 3]) -> String,
) -> PathBuf {
    let mut text = String::from(head);
    for (t, a) in s.times.iter().zip(&s.readings) {
        text.push_str(&row(*t, *a));
        text.push('\n');
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn bias_of(stdout: &str) -> [f64; 3] {
    let v = json(stdout);
    [0, 1, 2].map(|i| v["bias"][i].as_f64().unwrap())
}

#[test]
fn delimiters_are_found_from_the_header_or_forced() {
    let dir = scratch("delimiters");
    let sess = session(Plan::six(), 21);
    let comma = write(&dir, "comma.csv", "time,a1,a2,a3\n", &sess, |t, a| {
        format!("{t},{},{},{}", a[0], a[1], a[2])
    });
    let semi = write(&dir, "semi.csv", "time;a1;a2;a3\n", &sess, |t, a| {
        format!("{t};{};{};{}", a[0], a[1], a[2]).replace('.', ",")
    });
    let tab = write(&dir, "tab.tsv", "time\ta1\ta2\ta3\n", &sess, |t, a| {
        format!("{t}\t{}\t{}\t{}", a[0], a[1], a[2])
    });
    let spaces = write(
        &dir,
        "spaces.txt",
        "  time    a1    a2    a3\n",
        &sess,
        |t, a| format!("  {t}   {}  {}   {}", a[0], a[1], a[2]),
    );
    let reference = accalib(&["calibrate", "--raw", s(&comma), "--plan", "six", "--json"]);
    reference.expect_code(0);
    let b0 = bias_of(&reference.stdout);
    for (file, name) in [(&semi, "semicolon"), (&tab, "tab"), (&spaces, "whitespace")] {
        let r = accalib(&["calibrate", "--raw", s(file), "--plan", "six", "--json"]);
        r.expect_code(0);
        assert_eq!(bias_of(&r.stdout), b0, "{name}");
        let r = accalib(&["segments", s(file)]);
        r.expect_code(0);
        assert!(
            r.stdout.contains(&format!("read as {name} separated text")),
            "{}",
            r.stdout
        );
    }
    // Forcing the wrong delimiter names it.
    accalib(&["segments", s(&semi), "--delimiter", "comma"])
        .expect_code(2)
        .expect_stderr("check the delimiter (--delimiter)");
    accalib(&["segments", s(&semi), "--delimiter", "pipe"])
        .expect_code(2)
        .expect_stderr("unknown delimiter `pipe`; choose comma, semicolon, tab or whitespace");
}

#[test]
fn metadata_lines_before_the_header_state_the_rate_and_start() {
    let dir = scratch("metadata");
    let sess = session(Plan::six(), 22);
    let rate = SessionOptions::default().rate_hz;
    let head = format!("Fs,{rate}\nInitialization time,36.5\nDevice,logger 7\n\na1,a2,a3\n");
    let f = write(&dir, "logger.csv", &head, &sess, |_, a| {
        format!("{},{},{}", a[0], a[1], a[2])
    });
    let r = accalib(&["segments", s(&f)]);
    r.expect_code(0);
    assert!(
        r.stdout
            .contains(&format!("the file states a sample rate of {rate} Hz")),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("the file states a start time of 36.5 s"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("4 line(s) before the header skipped"),
        "{}",
        r.stdout
    );
    // The stated start time moves every time.
    let seg = json(&accalib(&["segments", s(&f), "--json"]).stdout);
    let first = seg["segmentation"]["segments"][0]["start_s"]
        .as_f64()
        .unwrap();
    assert!(first > 36.5, "{first}");
    // --skip-rows forces the count; a flag's rate wins over the stated one.
    let r = accalib(&["segments", s(&f), "--skip-rows", "4", "--rate", "50"]);
    r.expect_code(0);
    assert!(r.stdout.contains("row number at 50 Hz"), "{}", r.stdout);
    accalib(&["calibrate", "--raw", s(&f), "--plan", "six"]).expect_code(0);
}

#[test]
fn time_units_integer_stamps_and_implausible_rates() {
    let dir = scratch("time-units");
    let sess = session(Plan::six(), 23);
    let ns = write(&dir, "ns.csv", "timestamp,ax,ay,az\n", &sess, |t, a| {
        format!(
            "{},{},{},{}",
            1_700_000_000_000_000_000u64 + (t * 1e9).round() as u64,
            a[0],
            a[1],
            a[2]
        )
    });
    accalib(&["segments", s(&ns)])
        .expect_code(2)
        .expect_stderr("the times are probably in ns")
        .expect_stderr("--time-unit ns");
    let r = accalib(&[
        "calibrate",
        "--raw",
        s(&ns),
        "--time-unit",
        "ns",
        "--plan",
        "six",
        "--json",
    ]);
    r.expect_code(0);
    let ms = write(&dir, "ms.csv", "time_ms,ax,ay,az\n", &sess, |t, a| {
        format!("{},{},{},{}", t * 1e3, a[0], a[1], a[2])
    });
    let r = accalib(&["segments", s(&ms)]);
    r.expect_code(0);
    assert!(
        r.stdout.contains("time column `time_ms` (ms)"),
        "{}",
        r.stdout
    );
    let us = write(&dir, "us.csv", "t,ax,ay,az\n", &sess, |t, a| {
        format!("{},{},{},{}", (t * 1e6).round() as i64, a[0], a[1], a[2])
    });
    accalib(&["segments", s(&us)])
        .expect_code(2)
        .expect_stderr("probably in us");
    accalib(&["segments", s(&us), "--time-unit", "us"]).expect_code(0);
}

#[test]
fn several_accelerometers_in_one_file_one_calibration_each() {
    let dir = scratch("two-accels");
    let sess = session(Plan::optimal18(), 24);
    // Board: accelerometer A as simulated, accelerometer B the same readings scaled by 1000
    // (mg) and offset, and a gyro triad that is carried along.
    let f = write(
        &dir,
        "board.csv",
        "t,ax,ay,az,bx,by,bz,gx,gy,gz\n",
        &sess,
        |t, a| {
            format!(
                "{t},{},{},{},{},{},{},0.01,0.02,0.03",
                a[0],
                a[1],
                a[2],
                a[0] * 1000.0 / 9.80665 + 3.0,
                a[1] * 1000.0 / 9.80665 - 2.0,
                a[2] * 1000.0 / 9.80665
            )
        },
    );
    let r = accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "board.csv",
            "--sensor",
            "a=ax,ay,az",
            "--sensor",
            "b=4,5,6",
            "-o",
            "cal.json",
        ],
    );
    assert!(r.code == 0 || r.code == 1, "{}\n{}", r.stdout, r.stderr);
    assert!(
        r.stdout.contains("2 accelerometers, one calibration each"),
        "{}",
        r.stdout
    );
    let a = json(&std::fs::read_to_string(dir.join("cal.a.json")).unwrap());
    let b = json(&std::fs::read_to_string(dir.join("cal.b.json")).unwrap());
    for i in 0..3 {
        let ba = a["bias"][i].as_f64().unwrap();
        let bb = b["bias"][i].as_f64().unwrap();
        let offset = [3.0, -2.0, 0.0][i];
        assert!(
            (bb - (ba * 1000.0 / 9.80665 + offset)).abs() < 1e-3,
            "axis {i}: {ba} vs {bb}"
        );
        // B is in mg with a fitted g' (raw units): compare the sensitivities g' (1 + k).
        let sa = a["g"].as_f64().unwrap() * (1.0 + a["scale_error"][i].as_f64().unwrap());
        let sb = b["g"].as_f64().unwrap() * (1.0 + b["scale_error"][i].as_f64().unwrap());
        assert!(
            (sb / (sa * 1000.0 / 9.80665) - 1.0).abs() < 1e-6,
            "axis {i}: {sa} vs {sb}"
        );
    }
    assert!(!dir.join("cal.json").exists());
    let _ = f;
}

#[test]
fn header_less_files_by_column_index_and_a_companion_gyro_file() {
    let dir = scratch("headerless");
    let sess = session(Plan::six(), 25);
    let acc = write(&dir, "acc.txt", "", &sess, |t, a| {
        format!("   {t:.7e}   {:.7e}   {:.7e}   {:.7e}", a[0], a[1], a[2])
    });
    let gyro = write(&dir, "gyro.txt", "", &sess, |t, _| {
        format!("   {t:.7e}   1.0e-3   2.0e-3   3.0e-3")
    });
    accalib(&["segments", s(&acc)])
        .expect_code(2)
        .expect_stderr("--time-column 0 --accel-columns 1,2,3");
    // The companion is read with the recording (`segments`); calibrating the gyro needs its
    // unit (and this constant gyro sees no rotation), so `calibrate` says so.
    let r = accalib(&[
        "segments",
        s(&acc),
        "--time-column",
        "0",
        "--accel-columns",
        "1,2,3",
        "--gyro-file",
        s(&gyro),
        "--plan",
        "six",
    ]);
    r.expect_code(0);
    assert!(
        r.stdout.contains("whitespace separated text, no header"),
        "{}",
        r.stdout
    );
    accalib(&[
        "calibrate",
        "--raw",
        s(&acc),
        "--time-column",
        "0",
        "--accel-columns",
        "1,2,3",
        "--gyro-file",
        s(&gyro),
        "--plan",
        "six",
    ])
    .expect_code(2)
    .expect_stderr("the gyro unit is missing");
    // A companion that does not have the same time stamps is refused.
    let other = write(&dir, "other.txt", "", &sess, |t, _| {
        format!("{:.7e} 1 2 3", t + 0.5)
    });
    accalib(&[
        "segments",
        s(&acc),
        "--time-column",
        "0",
        "--accel-columns",
        "1,2,3",
        "--gyro-file",
        s(&other),
    ])
    .expect_code(2)
    .expect_stderr("must have the same time stamps");
}

#[test]
fn segments_shows_the_intervals_when_matching_fails_and_errors_end_their_lines() {
    let dir = scratch("segments-fail");
    let sess = session(Plan::six(), 26);
    let f = write(&dir, "six.csv", "time,a1,a2,a3\n", &sess, |t, a| {
        format!("{t},{},{},{}", a[0], a[1], a[2])
    });
    for plan in ["optimal18", "auto"] {
        let r = accalib(&["segments", s(&f), "--plan", plan]);
        r.expect_code(2);
        assert!(r.stdout.contains("Segments"), "{plan}: {}", r.stdout);
        assert!(r.stdout.contains("kept"), "{plan}: {}", r.stdout);
        assert!(
            r.stdout
                .contains(&format!("Matching to plan {plan} failed")),
            "{}",
            r.stdout
        );
        assert!(r.stdout.ends_with('\n') && r.stderr.ends_with('\n'));
        for line in r.stderr.lines() {
            assert!(
                line.starts_with("error: ")
                    || line.starts_with("  caused by: ")
                    || line.starts_with("    "),
                "{plan}: a message runs into the next: {line:?}"
            );
        }
        assert_eq!(r.stderr.matches("error:").count(), 1, "{}", r.stderr);
    }
}

#[test]
fn segments_json_edited_by_hand_is_accepted_back() {
    let dir = scratch("segments-back");
    let sess = session(Plan::six(), 27);
    write(&dir, "rec.csv", "time,a1,a2,a3\n", &sess, |t, a| {
        format!("{t},{},{},{}", a[0], a[1], a[2])
    });
    let r = accalib_in(&dir, &["segments", "rec.csv", "--json"]);
    r.expect_code(0);
    std::fs::write(dir.join("seg.json"), &r.stdout).unwrap();
    // Unedited, the same intervals give the same calibration.
    let detected = accalib_in(
        &dir,
        &["calibrate", "--raw", "rec.csv", "--plan", "six", "--json"],
    );
    let given = accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "rec.csv",
            "--plan",
            "six",
            "--segments",
            "seg.json",
            "--json",
        ],
    );
    detected.expect_code(0);
    given.expect_code(0);
    let (d, g) = (bias_of(&detected.stdout), bias_of(&given.stdout));
    for i in 0..3 {
        assert!((d[i] - g[i]).abs() < 1e-9, "{d:?} {g:?}");
    }
    // Edited: trim every interval by 0.5 s at both ends and add a bogus one marked rejected.
    let mut v = json(&r.stdout);
    let segs = v["segmentation"]["segments"].as_array_mut().unwrap();
    for seg in segs.iter_mut() {
        let a = seg["start_s"].as_f64().unwrap();
        let b = seg["end_s"].as_f64().unwrap();
        seg["start_s"] = serde_json::json!(a + 0.5);
        seg["end_s"] = serde_json::json!(b - 0.5);
    }
    segs.push(serde_json::json!({"start_s": 0.0, "end_s": 0.1, "status": "rejected"}));
    std::fs::write(dir.join("edited.json"), v.to_string()).unwrap();
    let r = accalib_in(
        &dir,
        &[
            "segments",
            "rec.csv",
            "--segments",
            "edited.json",
            "--plan",
            "six",
        ],
    );
    r.expect_code(0);
    assert!(r.stdout.contains("annotated intervals"), "{}", r.stdout);
    accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "rec.csv",
            "--plan",
            "six",
            "--segments",
            "edited.json",
        ],
    )
    .expect_code(0);
    std::fs::write(dir.join("bad.json"), r#"[{"start_s": 5, "end_s": 1}]"#).unwrap();
    accalib_in(&dir, &["segments", "rec.csv", "--segments", "bad.json"])
        .expect_code(2)
        .expect_stderr("`end_s` 1 is before `start_s` 5");
}

/// imucal's example session, as it is: `n_samples` is the sample index at 102.4 Hz, and its
/// section list gives the six static faces (and the rotations, kept for the gyro stage).
#[test]
fn real_imucal_session_with_its_section_list() {
    let csv = real("imucal_example_ferraris_session.csv");
    let list = real("imucal_example_ferraris_session_list.json");
    let r = accalib(&[
        "calibrate",
        "--raw",
        s(&csv),
        "--rate",
        "102.4",
        "--sections",
        s(&list),
        "--plan",
        "six",
        "--g",
        "9.81",
        "--json",
    ]);
    r.expect_code(0);
    // imucal 2.6.0's own b_a on this session (tests/data/real/README.md): the biases are the
    // half-sums of opposite faces in both methods.
    let b = bias_of(&r.stdout);
    for (i, want) in [0.537117, -0.616203, 0.398867].iter().enumerate() {
        assert!(
            (b[i] - want).abs() < 1e-3,
            "bias {i}: {} vs imucal {want}",
            b[i]
        );
    }
    let r = accalib(&[
        "segments",
        s(&csv),
        "--rate",
        "102.4",
        "--sections",
        s(&list),
    ]);
    r.expect_code(0);
    assert!(
        r.stdout
            .contains("sample-index column `n_samples` at 102.4 Hz"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("6 candidate interval(s), 6 kept"),
        "{}",
        r.stdout
    );
    // Without the rate the index column is named.
    accalib(&["segments", s(&csv)])
        .expect_code(2)
        .expect_stderr("the column `n_samples` is a sample index, not a time; give the sample rate (--rate HZ)");
}

/// imu_tk's Xsens recording, as it is: two header-less whitespace files (time, x, y, z in ADC
/// counts), read together by column index, hand-held poses calibrated with the `auto` plan.
#[test]
fn real_imu_tk_session_two_files_by_column_index() {
    let acc = real("imu_tk_xsens_acc.txt");
    let gyro = real("imu_tk_xsens_gyro.txt");
    let r = accalib(&[
        "calibrate",
        "--raw",
        s(&acc),
        "--time-column",
        "0",
        "--accel-columns",
        "1,2,3",
        "--gyro-file",
        s(&gyro),
        "--gyro-raw-scale",
        "4770",
        "--plan",
        "auto",
        "--raw-auto",
        "--json",
    ]);
    assert!(r.code == 0 || r.code == 1, "{}\n{}", r.stdout, r.stderr);
    let b = bias_of(&r.stdout);
    // imu_tk's own accelerometer biases on the whole log (tests/data/real/README.md), counts.
    for (i, want) in [33124.18, 33275.18, 32364.42].iter().enumerate() {
        assert!(
            (b[i] - want).abs() < 2.0,
            "bias {i}: {} vs imu_tk {want}",
            b[i]
        );
    }
    let r = accalib(&[
        "segments",
        s(&acc),
        "--time-column",
        "0",
        "--accel-columns",
        "1,2,3",
        "--gyro-file",
        s(&gyro),
    ]);
    r.expect_code(0);
    assert!(
        r.stdout
            .contains("read as whitespace separated text, no header, 4 columns"),
        "{}",
        r.stdout
    );
}
