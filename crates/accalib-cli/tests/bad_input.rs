//! Rejection paths of the binary: each case asserts exit status 2, the specific message (what
//! was wrong, where, what to do) and that nothing panicked; output files are never left half
//! written.

mod common;

use common::*;
use std::path::{Path, PathBuf};

/// Write `text` as `name` in `dir` and return its path.
fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The 18-position example with each line transformed (header kept).
fn example_lines(f: impl Fn(usize, &str) -> Option<String>) -> String {
    let text = std::fs::read_to_string(example("rough18.csv")).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        if let Some(l) = f(i, line) {
            out.push_str(&l);
            out.push('\n');
        }
    }
    out
}

fn calibrate_fails(dir: &Path, input: &Path, extra: &[&str], needles: &[&str]) {
    let mut args = vec!["calibrate", s(input)];
    args.extend_from_slice(extra);
    let run = accalib_in(dir, &args);
    run.expect_code(2).expect_stderr("error: ");
    for n in needles {
        run.expect_stderr(n);
    }
    assert!(run.stdout.is_empty(), "nothing on stdout: {}", run.stdout);
}

#[test]
fn missing_file() {
    let dir = scratch("bad-missing");
    calibrate_fails(
        &dir,
        &dir.join("nope.csv"),
        &[],
        &[
            "error: cannot read the observations",
            "nope.csv: cannot open the input file",
        ],
    );
}

#[test]
fn empty_file() {
    let dir = scratch("bad-empty");
    let p = file(&dir, "empty.csv", "");
    calibrate_fails(&dir, &p, &[], &["empty.csv: the file is empty"]);
    let p = file(&dir, "header.csv", "position,a1,a2,a3\n");
    calibrate_fails(
        &dir,
        &p,
        &[],
        &["header.csv: the file has a header but no data rows"],
    );
    let p = file(&dir, "empty.json", "  \n");
    calibrate_fails(&dir, &p, &[], &["empty.json: the file is empty"]);
}

#[test]
fn missing_and_misspelt_columns() {
    let dir = scratch("bad-columns");
    let p = file(&dir, "missing.csv", "position,a1,a3\n1,9.8,0\n");
    calibrate_fails(&dir, &p, &[], &["missing.csv:1: missing column(s) `a2`"]);
    let p = file(
        &dir,
        "misspelt.csv",
        &example_lines(|i, l| {
            Some(if i == 0 {
                "position,a1,a_2,a3".into()
            } else {
                l.into()
            })
        }),
    );
    calibrate_fails(
        &dir,
        &p,
        &[],
        &["misspelt.csv:1: missing column(s) `a2` (is `a_2` meant to be `a2`?)"],
    );
    let p = file(&dir, "dirs.csv", "position,a1,a2,a3,n1,n2\n1,9.8,0,0,1,0\n");
    calibrate_fails(&dir, &p, &[], &["all of n1, n2, n3 or none"]);
}

#[test]
fn non_numeric_cells_and_nan() {
    let dir = scratch("bad-cells");
    let p = file(
        &dir,
        "text.csv",
        &example_lines(|i, l| {
            Some(if i == 3 {
                let mut f: Vec<&str> = l.split(',').collect();
                f[2] = "abc";
                f.join(",")
            } else {
                l.into()
            })
        }),
    );
    calibrate_fails(
        &dir,
        &p,
        &[],
        &["text.csv:4:3: column `a2`: `abc` is not a number"],
    );
    let p = file(
        &dir,
        "nan.csv",
        &example_lines(|i, l| {
            Some(if i == 7 {
                let mut f: Vec<&str> = l.split(',').collect();
                f[3] = "NaN";
                f.join(",")
            } else {
                l.into()
            })
        }),
    );
    calibrate_fails(
        &dir,
        &p,
        &[],
        &["nan.csv:8:4: column `a3`: `NaN` is not a finite number"],
    );
    let p = file(&dir, "pos.csv", "position,a1,a2,a3\nfirst,9.8,0,0\n");
    calibrate_fails(
        &dir,
        &p,
        &[],
        &["pos.csv:2:1: column `position`: `first` is not a position number"],
    );
}

#[test]
fn position_count_does_not_match_the_plan() {
    let dir = scratch("bad-count");
    let seventeen = example_lines(|i, l| (i == 0 || !l.starts_with("18,")).then(|| l.into()));
    let p = file(&dir, "seventeen.csv", &seventeen);
    calibrate_fails(
        &dir,
        &p,
        &["--plan", "optimal18"],
        &["plan `optimal18` has 18 positions but there are no samples for position(s) 18"],
    );
    calibrate_fails(
        &dir,
        &p,
        &[],
        &[
            "cannot tell which plan the data follow",
            "the data have 17 positions, which matches no built-in plan by count",
        ],
    );
    calibrate_fails(
        &dir,
        &example("rough18.csv"),
        &["--plan", "six"],
        &["labelled position 7, but plan `six` has positions 1 to 6"],
    );
}

#[test]
fn readings_in_another_unit_than_g() {
    let dir = scratch("bad-unit");
    let in_g = example_lines(|i, l| {
        if i == 0 {
            return Some(l.into());
        }
        let f: Vec<&str> = l.split(',').collect();
        let v: Vec<String> = f[1..4]
            .iter()
            .map(|x| format!("{:e}", x.parse::<f64>().unwrap() / 9.80665))
            .collect();
        Some(format!("{},{}", f[0], v.join(",")))
    });
    let p = file(&dir, "in_g.csv", &in_g);
    calibrate_fails(
        &dir,
        &p,
        &[],
        &[
            "do not fit plan `optimal18` with g' = 9.80665",
            "the readings look like they are in g: pass g = 1",
        ],
    );
    let run = accalib_in(&dir, &["calibrate", s(&p), "--g", "1", "--json"]);
    run.expect_code(0);
    calibrate_fails(
        &dir,
        &example("rough18.csv"),
        &["--g", "1"],
        &["look like they are in m/s²"],
    );
}

#[test]
fn unknown_plan_name() {
    let dir = scratch("bad-plan");
    calibrate_fails(
        &dir,
        &example("rough18.csv"),
        &["--plan", "seventeen"],
        &[
            "cannot use the plan `seventeen`",
            "unknown plan `seventeen`",
            "optimal18, six, twelve, fourteen",
        ],
    );
    for sub in [
        vec!["plan", "seventeen"],
        vec!["bound", "--plan", "seventeen", "--noise", "1e-5"],
        vec![
            "simulate",
            "--plan",
            "seventeen",
            "--seed",
            "1",
            "-o",
            "x.csv",
        ],
    ] {
        accalib_in(&dir, &sub)
            .expect_code(2)
            .expect_stderr("unknown plan `seventeen`");
    }
    assert_eq!(listing(&dir), Vec::<String>::new());
}

#[test]
fn unwritable_output_leaves_nothing_behind() {
    let dir = scratch("bad-output");
    let target = dir.join("no-such-dir").join("cal.json");
    calibrate_fails(
        &dir,
        &example("rough18.csv"),
        &["-o", s(&target)],
        &["cannot write the calibration file", "nothing was written"],
    );
    // A directory in the way of the file name: refused before anything is computed.
    std::fs::create_dir(dir.join("taken")).unwrap();
    calibrate_fails(
        &dir,
        &example("rough18.csv"),
        &["-o", "taken"],
        &["refusing to write `taken`", "is a directory"],
    );
    assert_eq!(listing(&dir), ["taken"]);
    assert!(listing(&dir.join("taken")).is_empty());

    accalib_in(
        &dir,
        &["calibrate", s(&example("rough18.csv")), "-o", "cal.json"],
    )
    .expect_code(0);
    for args in [
        vec![
            "apply",
            "cal.json",
            s(&example("rough18.csv")),
            "-o",
            "no-such-dir/out.csv",
        ],
        vec!["report", "cal.json", "-o", "no-such-dir/r.svg"],
        vec![
            "simulate",
            "--plan",
            "six",
            "--seed",
            "1",
            "-o",
            "no-such-dir/d.csv",
        ],
    ] {
        accalib_in(&dir, &args)
            .expect_code(2)
            .expect_stderr("cannot write");
    }
    assert_eq!(listing(&dir), ["cal.json", "taken"]);
}

#[test]
fn apply_stops_on_a_bad_row_without_partial_output() {
    let dir = scratch("bad-apply");
    accalib_in(
        &dir,
        &["calibrate", s(&example("rough18.csv")), "-o", "cal.json"],
    )
    .expect_code(0);
    let mut text = String::from("t,a1,a2,a3\n");
    for k in 0..50_000 {
        text.push_str(&format!("{k},9.8,0.01,-0.02\n"));
    }
    text.push_str("50000,9.8,NaN,0\n");
    file(&dir, "raw.csv", &text);
    accalib_in(&dir, &["apply", "cal.json", "raw.csv", "-o", "out.csv"])
        .expect_code(2)
        .expect_stderr("raw.csv:50002:3: column `a2`: `NaN` is not a finite number");
    file(&dir, "text.csv", "t,a1,a2,a3\n0,9.8,x,0\n");
    accalib_in(&dir, &["apply", "cal.json", "text.csv", "-o", "out.csv"])
        .expect_code(2)
        .expect_stderr("text.csv:2:3: column `a2`: `x` is not a number");
    file(&dir, "short.csv", "t,a1,a2,a3\n0,9.8,0\n");
    accalib_in(&dir, &["apply", "cal.json", "short.csv", "-o", "out.csv"])
        .expect_code(2)
        .expect_stderr("short.csv:2: the row has 3 fields, the header (line 1) 4");
    file(&dir, "cols.csv", "t,a1,a2,a4\n0,9.8,0,0\n");
    accalib_in(&dir, &["apply", "cal.json", "cols.csv", "-o", "out.csv"])
        .expect_code(2)
        .expect_stderr("cols.csv:1: missing column(s) `a3` (is `a4` meant to be `a3`?)");
    file(&dir, "done.csv", "a1,a2,a3,f1\n0,9.8,0,0\n");
    accalib_in(&dir, &["apply", "cal.json", "done.csv", "-o", "out.csv"])
        .expect_code(2)
        .expect_stderr("already has a column `f1`");
    let mut open = String::from("t,a1,a2,a3\n0,\"9.8,0,0\n");
    for k in 0..60_000 {
        open.push_str(&format!("{k},9.8,0.01,-0.02\n"));
    }
    file(&dir, "open.csv", &open);
    accalib_in(&dir, &["apply", "cal.json", "open.csv", "-o", "out.csv"])
        .expect_code(2)
        .expect_stderr("cannot read the input `open.csv`")
        .expect_stderr("open.csv:2: the row has 2 fields, the header (line 1) 4: a damaged row, or a quote left open");
    // A quote left open further down, past the head read to find the layout, is bounded too.
    let mut late = String::from("t,a1,a2,a3\n");
    for k in 0..20_000 {
        late.push_str(&format!("{k},9.8,0.01,-0.02\n"));
    }
    late.push_str("20000,\"9.8,0,0\n");
    for k in 0..400_000 {
        late.push_str(&format!("{k},9.8,0.01,-0.02\n"));
    }
    file(&dir, "late.csv", &late);
    accalib_in(&dir, &["apply", "cal.json", "late.csv", "-o", "out.csv"])
        .expect_code(2)
        .expect_stderr("a quoted field opened on line 20002 is not closed within 1 MiB");
    file(&dir, "empty.csv", "");
    accalib_in(&dir, &["apply", "cal.json", "empty.csv", "-o", "out.csv"])
        .expect_code(2)
        .expect_stderr("empty.csv: the file is empty");
    accalib_in(&dir, &["apply", "cal.json", "absent.csv", "-o", "out.csv"])
        .expect_code(2)
        .expect_stderr("cannot open the input `absent.csv`");
    assert_eq!(
        listing(&dir),
        [
            "cal.json",
            "cols.csv",
            "done.csv",
            "empty.csv",
            "late.csv",
            "open.csv",
            "raw.csv",
            "short.csv",
            "text.csv"
        ]
    );
}

#[test]
fn bad_calibration_and_block_files() {
    let dir = scratch("bad-calfile");
    file(&dir, "bad.json", "{\"format\": \"accalib.calibration/1\"");
    for args in [
        vec!["apply", "bad.json", "x.csv", "-o", "out.csv"],
        vec!["report", "bad.json", "-o", "r.svg"],
    ] {
        accalib_in(&dir, &args)
            .expect_code(2)
            .expect_stderr("cannot read the calibration file")
            .expect_stderr("bad.json:1:");
    }
    accalib_in(&dir, &["report", "missing.json", "-o", "r.svg"])
        .expect_code(2)
        .expect_stderr("missing.json: cannot read the calibration file");
    file(
        &dir,
        "block.json",
        "{\"x\": [[0.01, 0, 0]], \"bias\": [0, 0, 0]}",
    );
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "six",
            "--seed",
            "1",
            "--block",
            "block.json",
            "-o",
            "d.csv",
        ],
    )
    .expect_code(2)
    .expect_stderr("block.json:1:")
    .expect_stderr("not a block");
    assert_eq!(listing(&dir), ["bad.json", "block.json"]);
}

#[test]
fn usage_errors_exit_2() {
    let dir = scratch("bad-usage");
    for args in [
        vec!["calibrate"],
        vec!["calibrate", "x.csv", "--estimator", "median"],
        vec!["calibrate", "x.csv", "--noise", "NaN"],
        vec!["calibrate", "x.csv", "--noise", "-1e-5"],
        vec!["calibrate", "x.csv", "--g", "0"],
        vec!["calibrate", "x.csv", "--no-bounds", "--drop-inconsistent"],
        vec!["bound", "--plan", "six"],
        vec!["simulate", "--plan", "six"],
        vec!["frobnicate"],
    ] {
        let run = accalib_in(&dir, &args);
        run.expect_code(2);
        assert!(run.stderr.contains("error:"), "{args:?}: {}", run.stderr);
    }
    accalib_in(
        &dir,
        &["calibrate", s(&example("rough18.csv")), "--iterations", "0"],
    )
    .expect_code(2)
    .expect_stderr("invalid option `max_iterations`");
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "six",
            "--seed",
            "1",
            "--samples",
            "0",
            "-o",
            "d.csv",
        ],
    )
    .expect_code(2)
    .expect_stderr("invalid option `samples`");
    // Per-axis noise: one value or three.
    accalib_in(
        &dir,
        &["calibrate", s(&example("rough18.csv")), "--noise", "1e-5,2e-5"],
    )
    .expect_code(2)
    .expect_stderr(
        "give one noise bound for every axis or three separated by commas (axes 1, 2, 3), got 2 values",
    );
    accalib_in(
        &dir,
        &[
            "calibrate",
            s(&example("rough18.csv")),
            "--noise",
            "1e-5,x,1e-5",
        ],
    )
    .expect_code(2)
    .expect_stderr("`x` is not a number");
    assert!(listing(&dir).is_empty());
}

/// Readings that do not follow the plan are named before iterating (exit 2), not reported as
/// a diverged iteration.
#[test]
fn swapped_positions_are_named() {
    let dir = scratch("bad-swapped");
    // Positions 5 and 6 of the example (p3 up, p3 down) swapped.
    let text = std::fs::read_to_string(example("rough18.csv")).unwrap();
    let swapped: String = text
        .lines()
        .map(|l| {
            let mut cells: Vec<&str> = l.split(',').collect();
            cells[0] = match cells[0] {
                "5" => "6",
                "6" => "5",
                c => c,
            };
            format!("{}\n", cells.join(","))
        })
        .collect();
    let input = file(&dir, "swapped.csv", &swapped);
    let run = accalib_in(&dir, &["calibrate", s(&input)]);
    run.expect_code(2)
        .expect_stderr("positions 5 and 6 are swapped (each reads like the other)");
    assert!(!run.stderr.contains("diverged"), "{}", run.stderr);
}
