//! `--help` snapshots of the binary and every subcommand, compared exactly with the files in
//! tests/snapshots/. Run with `UPDATE_SNAPSHOTS=1` to rewrite them after a deliberate change,
//! then review the diff.

mod common;

use common::*;
use std::path::Path;

const SUBCOMMANDS: [&str; 11] = [
    "calibrate",
    "batch",
    "plan",
    "bound",
    "design",
    "simulate",
    "segments",
    "apply",
    "report",
    "export",
    "import",
];

fn check(name: &str, args: &[&str]) {
    let run = accalib(args);
    run.expect_code(0);
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("snapshots")
        .join(format!("{name}.help.txt"));
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some_and(|v| v == "1") {
        std::fs::write(&path, &run.stdout).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "cannot read the snapshot {} ({e}); run with UPDATE_SNAPSHOTS=1 to create it",
            path.display()
        )
    });
    assert!(
        run.stdout == expected,
        "`accalib {}` differs from {}; if the change is deliberate, run with UPDATE_SNAPSHOTS=1\n--- expected\n{expected}\n--- got\n{}",
        args.join(" "),
        path.display(),
        run.stdout
    );
}

#[test]
fn top_level_help() {
    check("accalib", &["--help"]);
}

#[test]
fn every_subcommand_help() {
    for sub in SUBCOMMANDS {
        check(sub, &[sub, "--help"]);
    }
}

#[test]
fn help_lists_every_subcommand_and_exit_codes() {
    let run = accalib(&["--help"]);
    for sub in SUBCOMMANDS {
        assert!(
            run.stdout.contains(&format!("\n  {sub} ")),
            "{sub} missing:\n{}",
            run.stdout
        );
    }
    assert!(run.stdout.contains("2 bad input or usage"));
}
