//! Issue 10, "Nothing lost, nothing silently wrong": each failure a hostile trial found on the
//! landed CLI, reproduced by its exact command, now refused (or done) without losing data.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn copy_example(dir: &Path, name: &str, to: &str) -> PathBuf {
    let p = dir.join(to);
    std::fs::copy(example(name), &p).unwrap();
    p
}

fn tmp_files(dir: &Path) -> Vec<String> {
    listing(dir)
        .into_iter()
        .filter(|n| n.contains(".tmp-"))
        .collect()
}

#[test]
fn output_that_is_the_input_is_refused() {
    let dir = scratch("same-file");
    let x = copy_example(&dir, "rough18.csv", "x.csv");
    let before = std::fs::read(&x).unwrap();
    // The exact command of the issue, and the same file under other names.
    for out in ["x.csv", "./x.csv", "../accalib-cli-same-file/x.csv"] {
        accalib_in(&dir, &["calibrate", "x.csv", "-o", out])
            .expect_code(2)
            .expect_stderr("same file as the input");
        assert_eq!(std::fs::read(&x).unwrap(), before, "{out}");
    }
    std::fs::hard_link(&x, dir.join("hard.csv")).unwrap();
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "hard.csv"])
        .expect_code(2)
        .expect_stderr("same file as the input");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("x.csv", dir.join("link.csv")).unwrap();
        accalib_in(&dir, &["calibrate", "x.csv", "-o", "link.csv"])
            .expect_code(2)
            .expect_stderr("same file as the input");
    }
    assert_eq!(std::fs::read(&x).unwrap(), before);
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "cal.json"]).expect_code(0);
    let cal = std::fs::read(dir.join("cal.json")).unwrap();
    accalib_in(&dir, &["apply", "cal.json", "x.csv", "-o", "x.csv"])
        .expect_code(2)
        .expect_stderr("same file as the input");
    accalib_in(&dir, &["apply", "cal.json", "x.csv", "-o", "cal.json"])
        .expect_code(2)
        .expect_stderr("same file as the input");
    assert_eq!(std::fs::read(dir.join("cal.json")).unwrap(), cal);
    assert_eq!(std::fs::read(&x).unwrap(), before);
    // A recording and its annotation are inputs too.
    let seg = dir.join("seg.json");
    std::fs::write(&seg, r#"[{"start_s": 0, "end_s": 1}]"#).unwrap();
    accalib_in(
        &dir,
        &[
            "calibrate",
            "--raw",
            "x.csv",
            "--rate",
            "100",
            "--segments",
            "seg.json",
            "-o",
            "seg.json",
        ],
    )
    .expect_code(2)
    .expect_stderr("same file as the input `seg.json`");
    accalib_in(
        &dir,
        &[
            "simulate", "--plan", "six", "--seed", "1", "-o", "s.csv", "--truth", "s.csv",
        ],
    )
    .expect_code(2)
    .expect_stderr("same file");
    assert!(!dir.join("s.csv").exists());
}

#[cfg(unix)]
#[test]
fn device_nodes_and_fifos_are_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("devices");
    copy_example(&dir, "rough18.csv", "x.csv");
    let status = Command::new("mkfifo")
        .arg(dir.join("fifo"))
        .status()
        .unwrap();
    assert!(status.success());
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "fifo"])
        .expect_code(2)
        .expect_stderr("is a FIFO (named pipe); accalib replaces only regular files");
    assert!(
        std::fs::symlink_metadata(dir.join("fifo"))
            .unwrap()
            .file_type()
            .is_fifo()
    );
    // `-o /dev/null`-style: a character device is left a character device.
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "/dev/null"])
        .expect_code(2)
        .expect_stderr("is a character device");
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    std::fs::create_dir(dir.join("sub")).unwrap();
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "sub"])
        .expect_code(2)
        .expect_stderr("is a directory");
    // A symbolic link is written through: its target is replaced, the link kept.
    std::fs::write(dir.join("real.json"), "old").unwrap();
    std::os::unix::fs::symlink("real.json", dir.join("link.json")).unwrap();
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "link.json"]).expect_code(0);
    assert!(
        std::fs::symlink_metadata(dir.join("link.json"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let text = std::fs::read_to_string(dir.join("real.json")).unwrap();
    assert!(text.contains("accalib.calibration/1"));
    assert!(tmp_files(&dir).is_empty(), "{:?}", tmp_files(&dir));
}

/// Start `accalib ARGS` in `dir`, wait for its temporary output file, send `signal`, and
/// return the exit status with the listing afterwards.
#[cfg(unix)]
fn interrupt(dir: &Path, args: &[&str], signal: &str) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_accalib"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while tmp_files(dir).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary file appeared"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("finished before it could be interrupted: {status}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let killed = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[cfg(unix)]
#[test]
fn interrupted_apply_and_simulate_leave_no_temporary_files() {
    let dir = scratch("signals");
    copy_example(&dir, "rough18.csv", "x.csv");
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "cal.json"]).expect_code(0);
    // The input is a FIFO nobody writes to: apply has created its temporary output and waits
    // for the input when the signal comes, however fast the machine.
    let status = Command::new("mkfifo")
        .arg(dir.join("in.fifo"))
        .status()
        .unwrap();
    assert!(status.success());
    for (signal, code) in [("TERM", 143), ("INT", 130)] {
        let (status, stderr) = interrupt(
            &dir,
            &["apply", "cal.json", "in.fifo", "-o", "out.csv"],
            signal,
        );
        assert_eq!(status, Some(code), "{stderr}");
        assert!(stderr.contains("nothing was written"), "{stderr}");
        assert!(tmp_files(&dir).is_empty(), "{:?}", tmp_files(&dir));
        assert!(!dir.join("out.csv").exists());
    }
    let (status, stderr) = interrupt(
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
            "--rate",
            "5000",
            "-o",
            "rec.csv",
            "--truth",
            "t.json",
        ],
        "TERM",
    );
    assert_eq!(status, Some(143), "{stderr}");
    assert!(tmp_files(&dir).is_empty(), "{:?}", tmp_files(&dir));
    assert!(!dir.join("rec.csv").exists() && !dir.join("t.json").exists());
}

#[test]
fn simulate_writes_both_files_or_neither() {
    let dir = scratch("all-or-none");
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "six",
            "--seed",
            "1",
            "-o",
            "s.csv",
            "--truth",
            "missing-dir/t.json",
        ],
    )
    .expect_code(2)
    .expect_stderr("nothing was written");
    assert!(!dir.join("s.csv").exists());
    assert!(tmp_files(&dir).is_empty());
    accalib_in(
        &dir,
        &[
            "simulate", "--plan", "six", "--seed", "1", "-o", "s.csv", "--truth", "t.json",
        ],
    )
    .expect_code(0);
    assert!(dir.join("s.csv").exists() && dir.join("t.json").exists());
}

#[test]
fn a_huge_garbage_line_is_quoted_briefly() {
    let dir = scratch("garbage");
    // 150 MB on one line, made here.
    let line = vec![b'Z'; 150 << 20];
    std::fs::write(dir.join("garbage.csv"), &line).unwrap();
    drop(line);
    copy_example(&dir, "rough18.csv", "x.csv");
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "cal.json"]).expect_code(0);
    for args in [
        vec!["calibrate", "garbage.csv"],
        vec!["calibrate", "--raw", "garbage.csv", "--rate", "100"],
        vec!["segments", "garbage.csv", "--rate", "100"],
        vec!["apply", "cal.json", "garbage.csv", "-o", "out.csv"],
        vec!["calibrate", "x.csv", "--plan", "garbage.csv"],
    ] {
        let r = accalib_in(&dir, &args);
        r.expect_code(2);
        assert!(
            r.stderr.len() <= 600,
            "{args:?}: {} bytes on stderr:\n{}",
            r.stderr.len(),
            &r.stderr[..r.stderr.len().min(2000)]
        );
        assert!(r.stderr.ends_with('\n'));
    }
    assert!(!dir.join("out.csv").exists());
}

#[test]
fn extra_columns_are_ignored() {
    let dir = scratch("extra-columns");
    let text = std::fs::read_to_string(example("rough18.csv")).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        if i == 0 {
            out.push_str(&format!("id,ts,x,t1,a4,{line}\n"));
        } else {
            out.push_str(&format!("{i},0.5,7,8,9,{line}\n"));
        }
    }
    std::fs::write(dir.join("extra.csv"), out).unwrap();
    accalib_in(&dir, &["calibrate", "extra.csv"]).expect_code(0);
    // A near miss of a missing required column still gets its hint.
    std::fs::write(dir.join("miss.csv"), "position,a1,a_2,a3\n1,1,2,3\n").unwrap();
    accalib_in(&dir, &["calibrate", "miss.csv"])
        .expect_code(2)
        .expect_stderr("(is `a_2` meant to be `a2`?)");
}

fn edited(dir: &Path, cal: &serde_json::Value, name: &str, f: impl Fn(&mut serde_json::Value)) {
    let mut v = cal.clone();
    f(&mut v);
    std::fs::write(dir.join(name), v.to_string()).unwrap();
}

#[test]
fn hand_edited_calibration_files_are_refused_naming_the_field() {
    let dir = scratch("edited-cal");
    copy_example(&dir, "rough18.csv", "x.csv");
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "cal.json"]).expect_code(0);
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cal.json")).unwrap()).unwrap();
    edited(&dir, &cal, "singular.json", |v| {
        v["matrix"][0][0] = serde_json::json!(1e-12)
    });
    edited(&dir, &cal, "tiny.json", |v| {
        v["matrix"] = serde_json::json!([[1e-12, 0, 0], [0, 1e-12, 0], [0, 0, 1e-12]])
    });
    edited(&dir, &cal, "asym.json", |v| {
        v["matrix"][0][1] = serde_json::json!(0.01)
    });
    edited(&dir, &cal, "scale.json", |v| {
        v["scale_error"][1] = serde_json::json!(0.5)
    });
    edited(&dir, &cal, "v99.json", |v| {
        v["version"] = serde_json::json!("99.0.0")
    });
    edited(&dir, &cal, "banana.json", |v| {
        v["version"] = serde_json::json!("banana")
    });
    edited(&dir, &cal, "format.json", |v| {
        v["format"] = serde_json::json!("accalib.calibration/9")
    });
    for (file, field) in [
        ("singular.json", "field `matrix`"),
        ("tiny.json", "field `matrix`"),
        ("asym.json", "field `matrix`: is not symmetric"),
        ("scale.json", "field `scale_error`"),
        (
            "v99.json",
            "field `version`: written by accalib 99.0.0, a newer major version",
        ),
        ("banana.json", "field `version`: `banana` is not a version"),
        ("format.json", "field `format`"),
    ] {
        accalib_in(&dir, &["apply", file, "x.csv", "-o", "out.csv"])
            .expect_code(2)
            .expect_stderr(field);
        assert!(!dir.join("out.csv").exists(), "{file}");
    }
    // A newer minor version is read, with a warning.
    edited(&dir, &cal, "minor.json", |v| {
        v["version"] = serde_json::json!("0.99.0")
    });
    accalib_in(&dir, &["apply", "minor.json", "x.csv", "-o", "out.csv"])
        .expect_code(0)
        .expect_stderr("warning: minor.json: written by accalib 0.99.0, newer than this one");
}

#[test]
fn negative_values_get_range_errors_not_usage_errors() {
    let dir = scratch("negative");
    copy_example(&dir, "rough18.csv", "x.csv");
    let r = accalib_in(&dir, &["calibrate", "x.csv", "--g", "-9.8"]);
    r.expect_code(2).expect_stderr(
        "invalid value '-9.8' for '--g <VALUE>': out of range: must be greater than zero, got -9.8",
    );
    assert!(!r.stderr.contains("unexpected argument"), "{}", r.stderr);
    let r = accalib_in(
        &dir,
        &[
            "simulate", "--plan", "six", "--seed", "1", "-o", "s.csv", "--noise", "-1",
        ],
    );
    r.expect_code(2).expect_stderr(
        "invalid value '-1' for '--noise <D>': out of range: must be zero or more, got -1",
    );
    assert!(!r.stderr.contains("unexpected argument"), "{}", r.stderr);
    // Negative values where they are valid are accepted.
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "six",
            "--seed",
            "1",
            "-o",
            "s.csv",
            "--g-error",
            "-1e-4",
        ],
    )
    .expect_code(0);
}

/// Issue 20, "no file lost": every input of a command (data, plan, sections, calibration, the
/// peer's file) is compared with every output by identity (another name, a symbolic link), and
/// a read-only output is refused unless `--force`. Each case is the issue's command; each file
/// is unchanged afterwards.
#[test]
fn no_input_of_any_command_is_overwritten() {
    let dir = scratch("issue20-inputs");
    copy_example(&dir, "rough18.csv", "r18.csv");
    accalib_in(&dir, &["calibrate", "r18.csv", "-o", "cal.json"]).expect_code(0);
    accalib_in(
        &dir,
        &["plan", "optimal18", "--format", "csv", "-o", "plan18.csv"],
    )
    .expect_code(0);
    accalib_in(
        &dir,
        &["export", "cal.json", "--to", "imucal", "-o", "x.imucal"],
    )
    .expect_code(0);
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "optimal18",
            "--seed",
            "1",
            "--continuous",
            "--noise",
            "1e-4",
            "-o",
            "sess.csv",
        ],
    )
    .expect_code(0);
    #[cfg(unix)]
    std::os::unix::fs::symlink("cal.json", dir.join("cal.link.svg")).unwrap();
    let files = ["r18.csv", "cal.json", "plan18.csv", "x.imucal", "sess.csv"];
    let before: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(dir.join(f)).unwrap())
        .collect();
    let mut cases: Vec<Vec<&str>> = vec![
        vec!["report", "cal.json", "-o", "cal.json"],
        vec!["export", "cal.json", "--to", "imucal", "-o", "cal.json"],
        vec!["export", "cal.json", "--to", "openvins", "-o", "cal.json"],
        vec!["export", "cal.json", "--to", "c-header", "-o", "./cal.json"],
        vec!["import", "x.imucal", "--from", "imucal", "-o", "x.imucal"],
        vec![
            "calibrate",
            "r18.csv",
            "--plan",
            "plan18.csv",
            "-o",
            "plan18.csv",
        ],
        vec![
            "calibrate",
            "--raw",
            "sess.csv",
            "--plan",
            "plan18.csv",
            "-o",
            "plan18.csv",
        ],
        vec![
            "segments",
            "sess.csv",
            "--plan",
            "plan18.csv",
            "--svg",
            "plan18.csv",
        ],
        vec!["plan", "plan18.csv", "--format", "csv", "-o", "plan18.csv"],
        vec!["plan", "--plan", "plan18.csv", "-o", "./plan18.csv"],
        vec![
            "simulate",
            "--plan",
            "plan18.csv",
            "--seed",
            "2",
            "-o",
            "plan18.csv",
        ],
        vec!["apply", "cal.json", "r18.csv", "-o", "cal.json"],
    ];
    if cfg!(unix) {
        cases.push(vec!["report", "cal.json", "-o", "cal.link.svg"]);
        cases.push(vec![
            "export",
            "cal.json",
            "--to",
            "px4",
            "-o",
            "cal.link.svg",
        ]);
    }
    for args in &cases {
        let run = accalib_in(&dir, args);
        run.expect_code(2).expect_stderr("same file as the input");
        // --force replaces read-only files, never inputs.
        let mut forced = args.clone();
        forced.push("--force");
        accalib_in(&dir, &forced)
            .expect_code(2)
            .expect_stderr("same file as the input");
        for (f, b) in files.iter().zip(&before) {
            assert_eq!(
                &std::fs::read(dir.join(f)).unwrap(),
                b,
                "{args:?} changed {f}"
            );
        }
    }
    assert!(tmp_files(&dir).is_empty(), "{:?}", tmp_files(&dir));
}

#[cfg(unix)]
#[test]
fn a_read_only_output_is_kept_unless_forced() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("issue20-read-only");
    copy_example(&dir, "rough18.csv", "r18.csv");
    accalib_in(&dir, &["calibrate", "r18.csv", "-o", "cal.json"]).expect_code(0);
    let ro = dir.join("ro.json");
    std::fs::write(&ro, "keep me").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    for args in [
        vec!["calibrate", "r18.csv", "-o", "ro.json"],
        vec!["report", "cal.json", "-o", "ro.json"],
        vec!["export", "cal.json", "--to", "px4", "-o", "ro.json"],
        vec!["apply", "cal.json", "r18.csv", "-o", "ro.json"],
        vec!["plan", "six", "-o", "ro.json"],
        vec!["simulate", "--plan", "six", "--seed", "1", "-o", "ro.json"],
    ] {
        accalib_in(&dir, &args)
            .expect_code(2)
            .expect_stderr("is a read-only file");
        assert_eq!(std::fs::read_to_string(&ro).unwrap(), "keep me", "{args:?}");
    }
    accalib_in(&dir, &["calibrate", "r18.csv", "-o", "ro.json", "--force"]).expect_code(0);
    let text = std::fs::read_to_string(&ro).unwrap();
    assert!(text.contains("accalib.calibration/1"));
    assert!(tmp_files(&dir).is_empty(), "{:?}", tmp_files(&dir));
}

/// Issue 20: a calibration file with a bias edited to 1e300 was accepted by `export --to
/// c-header` (which still printed a guarantee) and by `apply` (which wrote −9.9e299); only
/// `report` refused it. Every reader applies the file's plausibility checks, with one message.
#[test]
fn absurd_calibration_values_are_refused_by_every_reader() {
    let dir = scratch("issue20-absurd");
    copy_example(&dir, "rough18.csv", "x.csv");
    accalib_in(&dir, &["calibrate", "x.csv", "-o", "cal.json"]).expect_code(0);
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cal.json")).unwrap()).unwrap();
    edited(&dir, &cal, "bias.json", |v| {
        v["bias"][0] = serde_json::json!(1e300)
    });
    edited(&dir, &cal, "g.json", |v| v["g"] = serde_json::json!(1e300));
    for (file, field) in [
        (
            "bias.json",
            "field `bias`: bias[0] = 1e300 is beyond any accelerometer's range",
        ),
        ("g.json", "field `g`"),
    ] {
        for args in [
            vec!["export", file, "--to", "c-header"],
            vec!["export", file, "--to", "px4", "-o", "out.params"],
            vec!["apply", file, "x.csv", "-o", "out.csv"],
            vec!["report", file, "-o", "out.svg"],
        ] {
            let run = accalib_in(&dir, &args);
            run.expect_code(2).expect_stderr(field);
            assert!(
                !run.stdout.contains("guaranteed"),
                "{args:?}: {}",
                run.stdout
            );
        }
    }
    for out in ["out.params", "out.csv", "out.svg"] {
        assert!(!dir.join(out).exists(), "{out}");
    }
}
