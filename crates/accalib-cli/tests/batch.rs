//! `accalib batch` through the binary (issue 21): a manifest of observation units with faults
//! (swapped positions, a glitch, a missing file, a bad flag column) gives each its verdict and
//! reason, exit status 1, every file whole; a unit's own columns change its flags; a rerun
//! skips what is done; Ctrl-C leaves a consistent summary that a rerun completes; raw
//! recordings with a hold-out; bad manifests, specs and outputs are refused with exit 2; an
//! output that is an input is refused, a read-only one unless --force.

mod common;

use accalib_core::io::write_samples_csv;
use accalib_core::{Noise, Plan, Simulation, simulate};
use common::*;
use std::path::Path;

/// Observation files (18 positions × 20 samples, rough stand, noise 1e-5 g) of `n` units
/// `u00`, `u01`, ... in `dir`; unit `glitch` (if any) reads 0.5 % high in position 10, unit
/// `swapped` has positions 5 and 6 swapped.
fn observation_units(dir: &Path, n: usize, glitch: Option<usize>, swapped: Option<usize>) {
    for k in 0..n {
        let sim = Simulation::rough_stand(Plan::optimal18(), 500 + k as u64)
            .block_bound(2e-3)
            .bias_bound(2e-3)
            .noise(Noise::Uniform { bound: 1e-5 })
            .samples(20);
        let mut samples = simulate(&sim).unwrap().samples;
        for s in samples.iter_mut() {
            if Some(k) == glitch && s.position == 10 {
                s.reading = s.reading.map(|v| v * 1.005);
            }
            if Some(k) == swapped {
                s.position = match s.position {
                    5 => 6,
                    6 => 5,
                    p => p,
                };
            }
        }
        let mut bytes = Vec::new();
        write_samples_csv(&samples, &mut bytes).unwrap();
        std::fs::write(dir.join(format!("u{k:02}.csv")), bytes).unwrap();
    }
}

fn manifest(dir: &Path, header: &str, lines: &[String]) {
    let mut text = format!("{header}\n");
    for l in lines {
        text.push_str(l);
        text.push('\n');
    }
    std::fs::write(dir.join("units.csv"), text).unwrap();
}

fn summary(out: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(out.join("summary.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn unit<'a>(rows: &'a [serde_json::Value], name: &str) -> &'a serde_json::Value {
    rows.iter()
        .find(|r| r["unit"] == name)
        .unwrap_or_else(|| panic!("no row {name}"))
}

#[test]
fn a_batch_names_its_faults_and_a_rerun_skips_what_is_done() {
    let dir = scratch("batch-obs");
    observation_units(&dir, 12, Some(3), Some(7));
    let mut lines: Vec<String> = (0..12).map(|k| format!("u{k:02},u{k:02}.csv,,")).collect();
    lines[4] = "u04,u04.csv,2e-5,".into();
    lines[5] = "u05,u05.csv,,yes".into();
    lines[6] = "u06,u06.csv,nope,".into();
    lines.push("gone,gone.csv,,".into());
    manifest(&dir, "unit,file,noise,drop_inconsistent", &lines);
    let run = accalib_in(&dir, &["batch", "units.csv", "-o", "out"]);
    run.expect_code(1);
    let rows = summary(&dir.join("out"));
    assert_eq!(rows.len(), 13);
    assert_eq!(unit(&rows, "u00")["verdict"], "pass");
    let glitch = unit(&rows, "u03");
    assert_eq!(glitch["verdict"], "no-guarantee", "{glitch}");
    assert!(
        glitch["reason"]
            .as_str()
            .unwrap()
            .contains("position(s) 10 are inconsistent"),
        "{glitch}"
    );
    let swapped = unit(&rows, "u07");
    assert_eq!(swapped["verdict"], "error");
    assert!(
        swapped["reason"]
            .as_str()
            .unwrap()
            .contains("positions 5 and 6 are swapped"),
        "{swapped}"
    );
    let bad_flag = unit(&rows, "u06");
    assert_eq!(bad_flag["verdict"], "error");
    assert!(
        bad_flag["reason"]
            .as_str()
            .unwrap()
            .contains("`nope` is not a number"),
        "{bad_flag}"
    );
    let gone = unit(&rows, "gone");
    assert!(
        gone["reason"]
            .as_str()
            .unwrap()
            .contains("gone.csv: cannot open the input file"),
        "{gone}"
    );
    // The unit's own columns: its noise budget as given, everyone else's from the data.
    let given = std::fs::read_to_string(dir.join("out/u04.json")).unwrap();
    let given: serde_json::Value = serde_json::from_str(&given).unwrap();
    assert_eq!(
        given["budget"]["noise"]["source"], "given",
        "{}",
        given["budget"]["noise"]
    );
    let own = std::fs::read_to_string(dir.join("out/u00.json")).unwrap();
    assert!(own.contains("accalib.calibration/1"));
    assert!(!dir.join("out/u06.json").exists());
    assert!(
        run.stdout
            .contains("13 of 13 units: 9 pass, 0 fail, 1 no-guarantee, 3 error"),
        "{}",
        run.stdout
    );
    assert!(dir.join("out/fleet.svg").is_file());
    let svg = std::fs::read_to_string(dir.join("out/fleet.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("skew_23"),
        "{}",
        &svg[..200.min(svg.len())]
    );
    let csv = std::fs::read_to_string(dir.join("out/summary.csv")).unwrap();
    assert!(
        csv.starts_with("unit,verdict,reason,suspect,notes,plan,g,holdout_rms,bias_1,bias_1_lo,")
    );
    assert_eq!(csv.lines().count(), 14);
    assert!(
        listing(&dir.join("out"))
            .iter()
            .all(|f| !f.contains(".tmp-"))
    );

    // A rerun: only the units in error are tried again.
    let again = accalib_in(&dir, &["batch", "units.csv", "-o", "out"]);
    again.expect_code(1);
    assert!(
        again.stdout.contains("3 units calibrated, 10 done before"),
        "{}",
        again.stdout
    );
    // A changed file is redone.
    observation_units(&dir, 1, None, None);
    std::fs::write(
        dir.join("u00.csv"),
        std::fs::read(dir.join("u00.csv")).unwrap(),
    )
    .unwrap();
    let touched = std::fs::read_to_string(dir.join("u01.csv")).unwrap();
    std::fs::write(dir.join("u01.csv"), touched + "\n").unwrap();
    let third = accalib_in(&dir, &["batch", "units.csv", "-o", "out"]);
    assert!(third.stdout.contains("done before"), "{}", third.stdout);
    let n: usize = third
        .stdout
        .split(" units calibrated")
        .next()
        .unwrap()
        .rsplit('\n')
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert!((4..=5).contains(&n), "{}", third.stdout);
    // --force: everything again.
    let forced = accalib_in(&dir, &["batch", "units.csv", "-o", "out", "--force"]);
    assert!(
        forced.stdout.contains("13 units calibrated, 0 done before"),
        "{}",
        forced.stdout
    );
    // A unit whose calibration file is gone, or not whole (a crash lost its rename, or someone
    // cut it), is calibrated again although the journal has it.
    std::fs::remove_file(dir.join("out/u02.json")).unwrap();
    let cut = std::fs::read(dir.join("out/u08.json")).unwrap();
    std::fs::write(dir.join("out/u08.json"), &cut[..cut.len() / 2]).unwrap();
    let redone = accalib_in(&dir, &["batch", "units.csv", "-o", "out"]);
    redone.expect_code(1);
    assert!(
        redone.stdout.contains("5 units calibrated, 8 done before"),
        "{}",
        redone.stdout
    );
    assert_eq!(std::fs::read(dir.join("out/u08.json")).unwrap(), cut);
    assert!(dir.join("out/u02.json").is_file());
}

#[test]
fn a_spec_signs_every_unit_off_and_all_passing_exits_0() {
    let dir = scratch("batch-spec");
    observation_units(&dir, 6, None, None);
    manifest(
        &dir,
        "unit,file",
        &(0..6)
            .map(|k| format!("u{k:02},u{k:02}.csv"))
            .collect::<Vec<_>>(),
    );
    accalib_in(&dir, &["batch", "units.csv", "-o", "out"]).expect_code(0);
    std::fs::write(
        dir.join("tight.json"),
        r#"{"format": "accalib.spec/1", "plans": {"optimal18": {"bias": {"max_half_width": 1e-9}}}}"#,
    )
    .unwrap();
    let run = accalib_in(
        &dir,
        &["batch", "units.csv", "-o", "out", "--spec", "tight.json"],
    );
    run.expect_code(1);
    assert!(
        run.stdout.contains("0 units calibrated, 6 done before"),
        "{}",
        run.stdout
    );
    let rows = summary(&dir.join("out"));
    assert!(rows.iter().all(|r| r["verdict"] == "fail"));
    assert!(
        rows[0]["reason"]
            .as_str()
            .unwrap()
            .contains("bias_1: the guaranteed half-width"),
        "{}",
        rows[0]
    );
    std::fs::write(
        dir.join("other.json"),
        r#"{"plans": {"six": {"bias": {"max": 1}}}}"#,
    )
    .unwrap();
    let run = accalib_in(
        &dir,
        &["batch", "units.csv", "-o", "out", "--spec", "other.json"],
    );
    run.expect_code(1);
    assert!(
        summary(&dir.join("out"))[0]["reason"]
            .as_str()
            .unwrap()
            .contains("no limits for plan `optimal18`")
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_leaves_a_consistent_summary_and_a_rerun_finishes() {
    use std::io::Write;
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let dir = scratch("batch-interrupt");
    observation_units(&dir, 20, None, None);
    // Unit u10 is a FIFO: the (single) calibrating thread blocks on it until the test writes
    // it, after the signal; the units before it are done, those after it never start.
    let content = std::fs::read(dir.join("u10.csv")).unwrap();
    std::fs::remove_file(dir.join("u10.csv")).unwrap();
    assert!(
        Command::new("mkfifo")
            .arg(dir.join("u10.csv"))
            .status()
            .unwrap()
            .success()
    );
    manifest(
        &dir,
        "unit,file",
        &(0..20)
            .map(|k| format!("u{k:02},u{k:02}.csv"))
            .collect::<Vec<_>>(),
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_accalib"))
        .args(["batch", "units.csv", "-o", "out", "--threads", "1"])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let journal = dir.join("out/journal.jsonl");
    let start = Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 10 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the units before the FIFO did not finish"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the interrupt"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    std::thread::sleep(Duration::from_millis(200));
    std::fs::OpenOptions::new()
        .write(true)
        .open(dir.join("u10.csv"))
        .unwrap()
        .write_all(&content)
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("finishing the units being calibrated"),
        "{stderr}"
    );
    assert!(stderr.contains("11 of 20 units done"), "{stderr}");
    let rows = summary(&dir.join("out"));
    assert_eq!(
        rows.len(),
        11,
        "the ten before the FIFO and the one being calibrated"
    );
    assert!(rows.iter().all(|r| r["verdict"] == "pass"), "{rows:?}");
    for r in &rows {
        assert!(dir.join("out").join(r["file"].as_str().unwrap()).is_file());
    }
    assert!(
        listing(&dir.join("out"))
            .iter()
            .all(|f| !f.contains(".tmp-"))
    );
    std::fs::remove_file(dir.join("u10.csv")).unwrap();
    std::fs::write(dir.join("u10.csv"), &content).unwrap();
    let rerun = accalib_in(&dir, &["batch", "units.csv", "-o", "out"]);
    rerun.expect_code(0);
    assert!(
        rerun.stdout.contains("10 units calibrated, 10 done before"),
        "{}",
        rerun.stdout
    );
    assert_eq!(summary(&dir.join("out")).len(), 20);
}

#[test]
fn raw_recordings_with_a_hold_out_and_a_folder() {
    let dir = scratch("batch-raw");
    std::fs::create_dir_all(dir.join("units")).unwrap();
    for k in 0..3 {
        accalib_in(
            &dir,
            &[
                "simulate",
                "--plan",
                "optimal18",
                "--seed",
                &(40 + k).to_string(),
                "--noise",
                "1e-4",
                "--noise-kind",
                "gaussian",
                "--continuous",
                "-o",
                &format!("units/r{k}.csv"),
            ],
        )
        .expect_code(0);
    }
    manifest(
        &dir,
        "unit,file,holdout",
        &[
            "r0,units/r0.csv,units/r1.csv".into(),
            "r1,units/r1.csv,".into(),
        ],
    );
    let run = accalib_in(&dir, &["batch", "units.csv", "--raw", "-o", "out"]);
    run.expect_code(0);
    let rows = summary(&dir.join("out"));
    // The hold-out is another unit's recording: its error is that unit's difference.
    let h = rows[0]["holdout_rms"].as_f64().unwrap();
    assert!(h > 0.0 && h < 0.05, "{}", rows[0]);
    assert!(rows[1]["holdout_rms"].is_null());
    // A folder: every file one unit.
    let run = accalib_in(
        &dir,
        &[
            "batch",
            "units",
            "--raw",
            "-o",
            "folder-out",
            "--plan",
            "optimal18",
        ],
    );
    run.expect_code(0);
    let rows = summary(&dir.join("folder-out"));
    let names: Vec<&str> = rows.iter().map(|r| r["unit"].as_str().unwrap()).collect();
    assert_eq!(names, ["r0", "r1", "r2"]);
    // Observation files given to --raw are refused per unit, named.
    observation_units(&dir, 1, None, None);
    manifest(&dir, "unit,file", &["u00,u00.csv".into()]);
    let run = accalib_in(&dir, &["batch", "units.csv", "--raw", "-o", "wrong"]);
    run.expect_code(1);
    assert_eq!(summary(&dir.join("wrong"))[0]["verdict"], "error");
}

#[test]
fn bad_manifests_specs_and_outputs_are_refused() {
    let dir = scratch("batch-bad");
    observation_units(&dir, 1, None, None);
    let cases: [(&str, &str, &[&str], &str); 6] = [
        (
            "m1.csv",
            "name,path\nu,u00.csv\n",
            &[],
            "must start with `unit,file`",
        ),
        (
            "m2.csv",
            "unit,file,nosie\nu,u00.csv,1e-5\n",
            &[],
            "the manifest's column `nosie` is not a flag of a unit",
        ),
        (
            "m3.csv",
            "unit,file\nu,u00.csv\nu,u00.csv\n",
            &[],
            "listed twice",
        ),
        ("m4.csv", "unit,file\nu 1,u00.csv\n", &[], "holds ` `"),
        (
            "m5.csv",
            "unit,file\nu,u00.csv\n",
            &["--spec", "nospec.json"],
            "cannot read the spec",
        ),
        (
            "m6.csv",
            "unit,file\nu,u00.csv\n",
            &["--spec", "m6.csv"],
            "the spec is not valid JSON",
        ),
    ];
    for (name, text, extra, want) in cases {
        std::fs::write(dir.join(name), text).unwrap();
        let mut args = vec!["batch", name, "-o", "out"];
        args.extend_from_slice(extra);
        accalib_in(&dir, &args).expect_code(2).expect_stderr(want);
    }
    std::fs::write(dir.join("file.txt"), "x").unwrap();
    std::fs::write(dir.join("ok.csv"), "unit,file\nu,u00.csv\n").unwrap();
    accalib_in(&dir, &["batch", "ok.csv", "-o", "file.txt"])
        .expect_code(2)
        .expect_stderr("is a file; give a folder");
    accalib_in(&dir, &["batch", "missing.csv", "-o", "out"])
        .expect_code(2)
        .expect_stderr("cannot read the manifest");
    // The units' files may not be in the output folder.
    std::fs::create_dir_all(dir.join("o")).unwrap();
    std::fs::copy(dir.join("u00.csv"), dir.join("o/u.json")).unwrap();
    std::fs::write(dir.join("in-out.csv"), "unit,file\nu,o/u.json\n").unwrap();
    accalib_in(&dir, &["batch", "in-out.csv", "-o", "o"]).expect_code(1);
    let rows = summary(&dir.join("o"));
    assert!(
        rows[0]["reason"]
            .as_str()
            .unwrap()
            .contains("is in the output folder"),
        "{}",
        rows[0]
    );
    assert!(
        std::fs::read_to_string(dir.join("o/u.json"))
            .unwrap()
            .starts_with("position")
    );
}

/// The outputs follow the rules of every command: none is one of the inputs (the manifest,
/// the spec), a read-only output is refused unless --force, and nothing is written then.
#[cfg(unix)]
#[test]
fn an_output_that_is_an_input_or_read_only_is_refused() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("batch-guard");
    observation_units(&dir, 2, None, None);
    manifest(
        &dir,
        "unit,file",
        &["u00,u00.csv".into(), "u01,u01.csv".into()],
    );
    accalib_in(&dir, &["batch", "units.csv", "-o", "out"]).expect_code(0);
    // The manifest (or the spec) in the output folder under an output's name.
    std::fs::copy(dir.join("units.csv"), dir.join("out/summary.csv")).unwrap();
    let before = std::fs::read(dir.join("out/summary.jsonl")).unwrap();
    for force in [false, true] {
        let mut args = vec!["batch", "out/summary.csv", "-o", "out"];
        if force {
            args.push("--force");
        }
        accalib_in(&dir, &args)
            .expect_code(2)
            .expect_stderr("is the same file as the input");
    }
    std::fs::write(
        dir.join("out/fleet.svg"),
        r#"{"format": "accalib.spec/1", "plans": {"*": {"bias": {"max": 1}}}}"#,
    )
    .unwrap();
    accalib_in(
        &dir,
        &[
            "batch",
            "units.csv",
            "-o",
            "out",
            "--spec",
            "out/fleet.svg",
            "--force",
        ],
    )
    .expect_code(2)
    .expect_stderr("cannot write the fleet picture");
    assert_eq!(
        std::fs::read(dir.join("out/summary.jsonl")).unwrap(),
        before
    );
    // A read-only summary: refused before any unit runs, replaced with --force.
    std::fs::remove_file(dir.join("out/fleet.svg")).unwrap();
    accalib_in(&dir, &["batch", "units.csv", "-o", "out"]).expect_code(0);
    let summary_csv = dir.join("out/summary.csv");
    std::fs::set_permissions(&summary_csv, std::fs::Permissions::from_mode(0o444)).unwrap();
    accalib_in(
        &dir,
        &["batch", "units.csv", "-o", "out", "--noise", "2e-5"],
    )
    .expect_code(2)
    .expect_stderr("the output is a read-only file");
    assert_eq!(
        std::fs::read(dir.join("out/summary.jsonl")).unwrap(),
        before
    );
    accalib_in(
        &dir,
        &[
            "batch",
            "units.csv",
            "-o",
            "out",
            "--noise",
            "2e-5",
            "--force",
        ],
    )
    .expect_code(0);
    assert_ne!(
        std::fs::read(dir.join("out/summary.jsonl")).unwrap(),
        before
    );
    // (The replaced file keeps its mode.)
    std::fs::set_permissions(&summary_csv, std::fs::Permissions::from_mode(0o644)).unwrap();
    // A read-only calibration file: that unit's row says so; the others are written.
    let u00 = dir.join("out/u00.json");
    let cal_before = std::fs::read(&u00).unwrap();
    std::fs::set_permissions(&u00, std::fs::Permissions::from_mode(0o444)).unwrap();
    accalib_in(
        &dir,
        &["batch", "units.csv", "-o", "out", "--noise", "3e-5"],
    )
    .expect_code(1);
    let rows = summary(&dir.join("out"));
    assert_eq!(unit(&rows, "u00")["verdict"], "error");
    assert!(
        unit(&rows, "u00")["reason"]
            .as_str()
            .unwrap()
            .contains("the output is a read-only file"),
        "{}",
        unit(&rows, "u00")
    );
    assert_eq!(unit(&rows, "u01")["verdict"], "pass");
    assert_eq!(std::fs::read(&u00).unwrap(), cal_before);
    accalib_in(
        &dir,
        &[
            "batch",
            "units.csv",
            "-o",
            "out",
            "--noise",
            "3e-5",
            "--force",
        ],
    )
    .expect_code(0);
    assert_ne!(std::fs::read(&u00).unwrap(), cal_before);
}
