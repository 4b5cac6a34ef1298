//! Continuous recordings through the binary (issue 6): `simulate --continuous` → `segments` →
//! `calibrate --raw` recovers the simulated truth within the guaranteed intervals it prints
//! (18- and 6-position plans, ADC counts, binary f32, the `auto` plan on a hand-held session),
//! the SVG carries the position labels, and every bad recording exits 2 with its specific
//! message.

mod common;

use accalib_core::simulate::{Rng, SessionOptions, SimulatedSession, simulate_session};
use accalib_core::{Noise, Plan, Simulation};
use common::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// A session simulated in the test (through the core), written as `time,a1,a2,a3` CSV.
fn write_session(dir: &Path, name: &str, session: &SimulatedSession) -> PathBuf {
    let mut text = String::from("time,a1,a2,a3\n");
    for (t, a) in session.times.iter().zip(&session.readings) {
        let _ = writeln!(text, "{t},{},{},{}", a[0], a[1], a[2]);
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn noisy(plan: Plan, seed: u64) -> Simulation {
    Simulation::rough_stand(plan, seed).noise(Noise::Gaussian { sigma: 1e-4 })
}

/// The calibrated biases, scale errors and skew angles against the truth, each within its
/// printed guaranteed half-width. `adc`: (offset, counts per g) of an ADC recording, whose
/// truth is in m/s² and whose calibration is in counts.
fn assert_within_intervals(cal: &serde_json::Value, truth: &serde_json::Value, what: &str) {
    let g = f(&cal["g"]);
    let hw = &cal["guaranteed"];
    assert!(hw.is_object(), "{what}: no guaranteed intervals");
    let adc = truth.get("adc");
    let g_true = f(&truth["g_true"]);
    for i in 0..3 {
        let (est_b, true_b) = match adc {
            Some(a) => (
                f(&cal["bias"][i]),
                f(&a["offset"][i]) + f(&a["counts_per_g"]) * f(&truth["bias"][i]) / g_true,
            ),
            None => (f(&cal["bias"][i]), f(&truth["bias"][i])),
        };
        let h = f(&hw["bias"][i]);
        assert!(
            (est_b - true_b).abs() <= h,
            "{what}: bias[{i}] = {est_b:e}, truth {true_b:e}, outside ±{h:e}"
        );
        // In counts the scale errors are relative to the fitted g'; the sensitivity
        // g' (1 + scale_error) is what must match counts_per_g (1 + true scale error).
        let (est_s, true_s) = match adc {
            Some(a) => (
                g * (1.0 + f(&cal["scale_error"][i])) / f(&a["counts_per_g"]) - 1.0,
                f(&truth["scale_error"][i]),
            ),
            None => (f(&cal["scale_error"][i]), f(&truth["scale_error"][i])),
        };
        let h = f(&hw["scale_error"][i]);
        assert!(
            (est_s - true_s).abs() <= h,
            "{what}: scale_error[{i}] = {est_s:e}, truth {true_s:e}, outside ±{h:e}"
        );
        let pair = ["12", "13", "23"][i];
        if !cal["skew_rad"][pair].is_null() {
            let est = f(&cal["skew_rad"][pair]);
            let tru = f(&truth["skew_rad"][i]);
            let h = f(&hw["skew_rad"][pair]);
            assert!(
                (est - tru).abs() <= h,
                "{what}: skew_{pair} = {est:e}, truth {tru:e}, outside ±{h:e}"
            );
        }
    }
}

fn simulate_continuous(dir: &Path, plan: &str, seed: &str, extra: &[&str]) -> String {
    let mut args = vec![
        "simulate",
        "--plan",
        plan,
        "--seed",
        seed,
        "--continuous",
        "--noise",
        "1e-4",
        "--noise-kind",
        "gaussian",
        "-o",
        "rec.csv",
        "--truth",
        "truth.json",
    ];
    args.extend_from_slice(extra);
    let run = accalib_in(dir, &args);
    run.expect_code(0);
    assert!(run.stdout.contains("accalib calibrate --raw rec.csv"));
    // g' as the simulated engineer believes it, from the printed hint.
    let line = run
        .stdout
        .lines()
        .find(|l| l.starts_with("Calibrate with:"))
        .expect("a calibrate hint");
    let g = line.split("--g ").nth(1).expect("--g in the hint");
    g.split_whitespace().next().unwrap().to_string()
}

fn whole_loop(plan: &str, positions: usize, seed: &str) {
    let dir = scratch(&format!("rec-loop-{plan}-{seed}"));
    let g = simulate_continuous(&dir, plan, seed, &[]);
    let header = std::fs::read_to_string(dir.join("rec.csv")).unwrap();
    assert!(header.starts_with("time,a1,a2,a3\n"));

    // The segment table lists every position once, in order, all kept.
    let run = accalib_in(
        &dir,
        &["segments", "rec.csv", "--plan", plan, "--g", &g, "--json"],
    );
    run.expect_code(0);
    let doc: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(doc["format"], "accalib.segments/1");
    let kept: Vec<&serde_json::Value> = doc["segmentation"]["segments"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["status"]["status"] == "kept")
        .collect();
    assert_eq!(kept.len(), positions, "{}", run.stdout);
    let found: Vec<u64> = kept
        .iter()
        .map(|s| s["position"].as_u64().unwrap())
        .collect();
    assert_eq!(found, (1..=positions as u64).collect::<Vec<_>>());
    let table = accalib_in(&dir, &["segments", "rec.csv", "--plan", plan, "--g", &g]);
    table.expect_code(0);
    assert!(
        table.stdout.contains(&format!(
            "{positions} candidate interval(s): {positions} kept"
        )),
        "{}",
        table.stdout
    );
    let kept_rows = table
        .stdout
        .lines()
        .filter(|l| l.trim_end().ends_with("  kept"))
        .count();
    assert_eq!(kept_rows, positions, "{}", table.stdout);

    // The whole chain recovers the truth within the intervals it prints.
    let run = accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "rec.csv",
            "--plan",
            plan,
            "--g",
            &g,
            "-o",
            "cal.json",
        ],
    );
    run.expect_code(0);
    for needle in [
        "guaranteed interval",
        "Segments of the recording",
        &format!("Coverage of plan {plan}"),
        "detector: ",
        "Calibration file written to cal.json",
    ] {
        assert!(run.stdout.contains(needle), "{needle}:\n{}", run.stdout);
    }
    let cal = read_json(&dir.join("cal.json"));
    assert_eq!(cal["plan"], plan);
    assert_within_intervals(&cal, &read_json(&dir.join("truth.json")), plan);
}

#[test]
fn optimal18_session_is_segmented_and_calibrated() {
    whole_loop("optimal18", 18, "1");
    whole_loop("optimal18", 18, "7");
}

#[test]
fn six_position_session_is_segmented_and_calibrated() {
    whole_loop("six", 6, "2");
}

#[test]
fn adc_counts_calibrate_with_raw_auto() {
    let dir = scratch("rec-adc");
    simulate_continuous(
        &dir,
        "optimal18",
        "3",
        &["--adc-offset", "2000,-1500,800", "--adc-scale", "4096"],
    );
    let first = std::fs::read_to_string(dir.join("rec.csv")).unwrap();
    let row: Vec<f64> = first
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        row[1..].iter().all(|v| v.fract() == 0.0) && row[1].abs() > 1000.0,
        "whole counts: {row:?}"
    );
    // Without a raw-unit flag the core sees that the readings are not in the unit of g'.
    let run = accalib_in(&dir, &["segments", "rec.csv", "--plan", "optimal18"]);
    run.expect_code(0);
    assert!(
        run.stdout.contains("18 candidate interval(s): 18 kept")
            && run.stdout.contains("raw units: coarse fit")
            && run.stdout.contains("        18  18\n"),
        "{}",
        run.stdout
    );
    let run = accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "rec.csv",
            "--plan",
            "optimal18",
            "--raw-auto",
            "-o",
            "cal.json",
        ],
    );
    run.expect_code(0);
    assert!(
        run.stdout.contains("raw units: coarse fit"),
        "{}",
        run.stdout
    );
    assert_within_intervals(
        &read_json(&dir.join("cal.json")),
        &read_json(&dir.join("truth.json")),
        "ADC counts",
    );
    // A nominal scale and offset work as well.
    let run = accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "rec.csv",
            "--raw-offset",
            "2000,-1500,800",
            "--raw-scale",
            "4096",
            "-o",
            "nominal.json",
        ],
    );
    run.expect_code(0);
    assert!(run.stdout.contains("raw units: nominal offset"));
    assert_within_intervals(
        &read_json(&dir.join("nominal.json")),
        &read_json(&dir.join("truth.json")),
        "ADC counts, nominal units",
    );
}

#[test]
fn binary_f32_recording_with_gyro_channels_recovers_the_truth() {
    let dir = scratch("rec-binary");
    let session = simulate_session(&noisy(Plan::optimal18(), 11), &SessionOptions::default())
        .expect("simulate");
    // Six channels per frame, the accelerometer in channels 2..5 (after two gyro channels).
    let mut bytes = Vec::new();
    for a in &session.readings {
        for v in [0.01, -0.02, a[0], a[1], a[2], 0.5] {
            bytes.extend_from_slice(&(v as f32).to_le_bytes());
        }
    }
    std::fs::write(dir.join("rec.f32"), &bytes).unwrap();
    let rate = "100";
    let run = accalib_in(
        &dir,
        &[
            "segments",
            "rec.f32",
            "--rate",
            rate,
            "--channels",
            "6",
            "--first-accel",
            "2",
            "--plan",
            "optimal18",
        ],
    );
    run.expect_code(0);
    assert!(
        run.stdout.contains("18 candidate interval(s): 18 kept"),
        "{}",
        run.stdout
    );
    let run = accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "rec.f32",
            "--rate",
            rate,
            "--channels",
            "6",
            "--first-accel",
            "2",
            "--g",
            &session.g_assumed.to_string(),
            "-o",
            "cal.json",
        ],
    );
    run.expect_code(0);
    let truth = serde_json::to_value(session.truth).unwrap();
    assert_within_intervals(&read_json(&dir.join("cal.json")), &truth, "binary f32");

    // Without the rate, or as `.bin` without a type, the CLI says what to add.
    let run = accalib_in(&dir, &["segments", "rec.f32"]);
    run.expect_code(2)
        .expect_stderr("has no time column; give the sample rate with --rate HZ");
    std::fs::copy(dir.join("rec.f32"), dir.join("rec.bin")).unwrap();
    let run = accalib_in(&dir, &["segments", "rec.bin", "--rate", "100"]);
    run.expect_code(2)
        .expect_stderr("give --binary f32 or --binary f64");
}

#[test]
fn auto_plan_on_a_hand_held_session() {
    let dir = scratch("rec-auto");
    let mut rng = Rng::new(42);
    let poses: Vec<[f64; 3]> = (0..30)
        .map(|_| {
            let v = [rng.normal(), rng.normal(), rng.normal()];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            [v[0] / n, v[1] / n, v[2] / n]
        })
        .collect();
    // Hand held: no stand, so the directions are only what the data show.
    let sim = noisy(Plan::optimal18(), 5).stand_error(0.0).off_plan(0.0);
    let session =
        simulate_session(&sim, &SessionOptions::default().poses(Some(poses))).expect("simulate");
    write_session(&dir, "hand.csv", &session);
    let g = session.g_assumed.to_string();
    let run = accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "hand.csv",
            "--plan",
            "auto",
            "--g",
            &g,
            "-o",
            "cal.json",
        ],
    );
    run.expect_code(0);
    assert!(
        run.stdout.contains("Coverage of plan auto")
            && run
                .stdout
                .contains("guaranteed noise factors of the auto plan"),
        "{}",
        run.stdout
    );
    let cal = read_json(&dir.join("cal.json"));
    assert_eq!(cal["plan"], "auto");
    assert_eq!(cal["identified"].as_array().unwrap().len(), 9);
    let truth = serde_json::to_value(session.truth).unwrap();
    assert_within_intervals(&cal, &truth, "auto plan");
    let run = accalib_in(&dir, &["segments", "hand.csv", "--plan", "auto", "--g", &g]);
    run.expect_code(0);
    assert!(
        run.stdout.contains("30 candidate interval(s): 30 kept"),
        "{}",
        run.stdout
    );
}

/// The contents of the SVG's `<text>` elements, trimmed.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

#[test]
fn svg_shows_the_segments_labelled_by_position() {
    let dir = scratch("rec-svg");
    simulate_continuous(&dir, "six", "4", &[]);
    let run = accalib_in(
        &dir,
        &["segments", "rec.csv", "--plan", "six", "--svg", "seg.svg"],
    );
    run.expect_code(0);
    assert!(run.stdout.contains("Picture written to seg.svg"));
    let svg = std::fs::read_to_string(dir.join("seg.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..100.min(svg.len())]);
    let labels = texts(&svg);
    for p in 1..=6 {
        assert!(
            labels.contains(&format!("pos {p}")),
            "label pos {p} missing: {labels:?}"
        );
    }
    assert!(!labels.iter().any(|l| l == "pos 7"));
    assert!(labels.iter().any(|l| l.starts_with("rec.csv: ")));
    // Without a plan, kept segments carry their candidate number.
    let run = accalib_in(&dir, &["segments", "rec.csv", "--svg", "plain.svg"]);
    run.expect_code(0);
    let labels = texts(&std::fs::read_to_string(dir.join("plain.svg")).unwrap());
    assert!(labels.iter().any(|l| l == "#1"), "{labels:?}");
    assert!(!labels.iter().any(|l| l.starts_with("pos ")), "{labels:?}");
    assert_eq!(
        listing(&dir),
        ["plain.svg", "rec.csv", "seg.svg", "truth.json"]
    );
}

// ---------------------------------------------------------------------------------------------
// Bad recordings: exit 2, the specific message, nothing on stdout, no file written.

fn fails(dir: &Path, args: &[&str], needles: &[&str]) {
    let run = accalib_in(dir, args);
    run.expect_code(2).expect_stderr("error: ");
    for n in needles {
        run.expect_stderr(n);
    }
    assert!(run.stdout.is_empty(), "nothing on stdout: {}", run.stdout);
    assert!(
        !dir.join("cal.json").exists(),
        "no calibration file is written"
    );
}

#[test]
fn a_recording_with_no_rest_at_all() {
    let dir = scratch("rec-bad-no-rest");
    // The block turns all the time: the direction of gravity sweeps round.
    let mut text = String::from("t,ax,ay,az\n");
    for i in 0..6000 {
        let t = i as f64 / 100.0;
        let phi = 0.7 * t + 0.3 * (2.3 * t).sin();
        let _ = writeln!(
            text,
            "{t},{},{},{}",
            9.8 * phi.cos(),
            9.8 * phi.sin(),
            0.05 * (5.0 * t).sin()
        );
    }
    std::fs::write(dir.join("moving.csv"), text).unwrap();
    fails(
        &dir,
        &["calibrate", "--raw", "moving.csv", "-o", "cal.json"],
        &[
            "error: cannot calibrate from the recording `moving.csv` with plan `optimal18`",
            "caused by: no data in the static intervals of the recording; no rest at all was found",
            "candidate interval(s): 0 kept",
        ],
    );
}

#[test]
fn too_few_static_segments_for_the_plan() {
    let dir = scratch("rec-bad-too-few");
    simulate_continuous(&dir, "six", "8", &[]);
    fails(
        &dir,
        &[
            "calibrate",
            "--raw",
            "rec.csv",
            "--plan",
            "optimal18",
            "-o",
            "cal.json",
        ],
        &[
            "static segments found in the recording: expected 18, found 6",
            "the detector saw: ",
            "noise floor",
            "6 candidate interval(s): 6 kept",
        ],
    );
    // `segments` shows what it detected before the error (issue 10).
    let run = accalib_in(&dir, &["segments", "rec.csv", "--plan", "optimal18"]);
    run.expect_code(2)
        .expect_stderr("error: cannot match the segments of `rec.csv` to plan `optimal18`")
        .expect_stderr("expected 18, found 6");
    assert!(
        run.stdout.contains("6 candidate interval(s), 6 kept")
            && run.stdout.contains("Matching to plan optimal18 failed"),
        "{}",
        run.stdout
    );
}

/// An 18-position session whose poses are the plan's with position `replace` taken as
/// position `with`.
fn session_with_pose(dir: &Path, replace: usize, with: usize) -> PathBuf {
    let plan = Plan::optimal18();
    let mut poses: Vec<[f64; 3]> = plan.directions();
    poses[replace - 1] = poses[with - 1];
    let session = simulate_session(
        &noisy(plan, 9),
        &SessionOptions::default().poses(Some(poses)),
    )
    .expect("simulate");
    write_session(dir, "rec.csv", &session)
}

#[test]
fn a_position_recorded_twice() {
    let dir = scratch("rec-bad-twice");
    session_with_pose(&dir, 9, 2);
    fails(
        &dir,
        &["calibrate", "--raw", "rec.csv", "-o", "cal.json"],
        &[
            "position 2 was recorded twice: segments 2 (",
            "and 9 (",
            "remove one dwell",
        ],
    );
}

#[test]
fn a_position_missing() {
    let dir = scratch("rec-bad-missing");
    // Position 5 was never set up: the block stayed in position 4 for two dwells.
    session_with_pose(&dir, 5, 4);
    fails(
        &dir,
        &["calibrate", "--raw", "rec.csv", "-o", "cal.json"],
        &[
            "position(s) 5 of plan `optimal18` not found in the recording",
            "the detector saw: ",
        ],
    );
}

fn small_csv(dir: &Path, name: &str, times: &[f64]) -> PathBuf {
    let mut text = String::from("time,a1,a2,a3,gx\n");
    for t in times {
        let _ = writeln!(text, "{t},0.01,-0.02,9.81,0.1");
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_non_monotonic_or_duplicated_time_column() {
    let dir = scratch("rec-bad-time");
    let mut times: Vec<f64> = (0..500).map(|i| i as f64 * 0.01).collect();
    times[300] = 2.5;
    small_csv(&dir, "backwards.csv", &times);
    fails(
        &dir,
        &["calibrate", "--raw", "backwards.csv", "-o", "cal.json"],
        &[
            "backwards.csv:302: time goes backwards (2.99 then 2.5): the time column must increase strictly",
        ],
    );
    let mut times: Vec<f64> = (0..500).map(|i| i as f64 * 0.01).collect();
    times[3] = times[2];
    small_csv(&dir, "dup.csv", &times);
    fails(
        &dir,
        &["segments", "dup.csv"],
        &[
            "error: cannot find the static intervals of `dup.csv`",
            "dup.csv:5: duplicated time 0.02: the time column must increase strictly",
        ],
    );
}

#[test]
fn a_file_truncated_mid_row() {
    let dir = scratch("rec-bad-truncated");
    simulate_continuous(&dir, "six", "6", &[]);
    let text = std::fs::read_to_string(dir.join("rec.csv")).unwrap();
    let lines = text.lines().count();
    // Cut the file in the middle of its last row (after the second field).
    let last_start = text.trim_end().rfind('\n').unwrap() + 1;
    let cut = last_start + text[last_start..].find(',').unwrap() + 3;
    std::fs::write(dir.join("cut.csv"), &text[..cut]).unwrap();
    fails(
        &dir,
        &[
            "calibrate",
            "--raw",
            "cut.csv",
            "--plan",
            "six",
            "-o",
            "cal.json",
        ],
        &[&format!(
            "cut.csv:{lines}: the row has 2 fields, the header 4: the file is truncated mid-row"
        )],
    );
}

#[test]
fn a_truncated_binary_file() {
    let dir = scratch("rec-bad-binary");
    let mut bytes = Vec::new();
    for i in 0..1000 {
        for v in [0.0f32, 0.0, 9.81 + i as f32 * 1e-6] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    bytes.extend_from_slice(&[0, 0, 128, 63, 0, 0]);
    std::fs::write(dir.join("rec.f32"), &bytes).unwrap();
    fails(
        &dir,
        &[
            "calibrate",
            "--raw",
            "rec.f32",
            "--rate",
            "100",
            "-o",
            "cal.json",
        ],
        &[
            "rec.f32: the file is 12006 bytes, not a whole number of 12-byte frames (3 × f32): truncated mid-frame (6 trailing bytes)",
        ],
    );
}

#[test]
fn recording_flags_need_raw_and_exclude_input() {
    let dir = scratch("rec-bad-flags");
    let p = example("rough18.csv");
    let run = accalib_in(&dir, &["calibrate", s(&p), "--window", "0.5"]);
    run.expect_code(2).expect_stderr("cannot be used with");
    let run = accalib_in(&dir, &["calibrate", s(&p), "--raw", "x.csv"]);
    run.expect_code(2).expect_stderr("cannot be used with");
    let run = accalib_in(&dir, &["calibrate", "--raw-auto"]);
    run.expect_code(2);
    let run = accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "x.csv",
            "--raw-auto",
            "--raw-scale",
            "4096",
        ],
    );
    run.expect_code(2).expect_stderr("cannot be used with");
    let run = accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "six",
            "--seed",
            "1",
            "--continuous",
            "-o",
            "r.csv",
        ],
    );
    run.expect_code(2).expect_stderr("--noise");
    let run = accalib_in(
        &dir,
        &[
            "simulate", "--plan", "six", "--seed", "1", "--rate", "50", "-o", "r.csv",
        ],
    );
    run.expect_code(2).expect_stderr("--continuous");
    assert!(listing(&dir).is_empty(), "{:?}", listing(&dir));
}

/// The kept segments' (start, samples) of `segments --json`.
fn kept_spans(dir: &Path, extra: &[&str]) -> Vec<(f64, u64)> {
    let mut args = vec!["segments", "slow.csv", "--json"];
    args.extend_from_slice(extra);
    let run = accalib_in(dir, &args);
    run.expect_code(0);
    let doc: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    doc["segmentation"]["segments"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["status"]["status"] == "kept")
        .map(|s| (f(&s["start_s"]), s["samples"].as_u64().unwrap()))
        .collect()
}

#[test]
fn the_settling_is_trimmed_by_the_data_unless_fixed_trim() {
    // A slow, large settling after each move (0.6 s, 0.05 g): by default the detector trims what
    // the window means show beyond --trim (docs/method.md 4.8); --fixed-trim keeps exactly
    // --trim off each end, so its intervals start earlier, in the settling.
    let dir = scratch("rec-fixed-trim");
    let opts = SessionOptions::default()
        .settle_s(0.6)
        .settle_amplitude(0.05);
    let session = simulate_session(&noisy(Plan::six(), 7), &opts).unwrap();
    write_session(&dir, "slow.csv", &session);
    let by_data = kept_spans(&dir, &[]);
    let fixed = kept_spans(&dir, &["--fixed-trim"]);
    assert_eq!(by_data.len(), fixed.len());
    assert!(by_data.len() >= 6);
    let mut later = 0;
    for (a, b) in by_data.iter().zip(&fixed) {
        assert!(a.0 >= b.0 - 1e-9 && a.1 <= b.1, "{a:?} against {b:?}");
        later += usize::from(a.1 < b.1);
    }
    assert!(later >= 3, "{by_data:?} against {fixed:?}");
}
