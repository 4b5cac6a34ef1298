//! `accalib design` (docs/method.md 11): the plan file it writes is read back by `bound --plan`
//! and `calibrate --plan`, `--format json` holds the certificate, `--format csv` is itself a
//! plan file, and bad `SPEC`s, objectives and counts exit 2 saying what to do.

mod common;

use common::{accalib_in, s, scratch};

#[test]
fn the_designed_plan_file_is_read_back_by_bound_and_calibrate() {
    let dir = scratch("design-roundtrip");
    let plan = dir.join("plan.csv");
    let run = accalib_in(
        &dir,
        &[
            "design",
            "--reachable",
            "turntable:45",
            "-n",
            "18",
            "-o",
            s(&plan),
            "--format",
            "json",
        ],
    );
    run.expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let value = v["value"].as_f64().unwrap();
    assert!((value - 2.0 * 2f64.sqrt()).abs() < 1e-7, "{value}");
    assert_eq!(v["positions"].as_array().unwrap().len(), 18);
    assert_eq!(v["positions"][0]["setting"]["kind"], "turntable");
    assert_eq!(v["best_named"], "optimal18");
    assert!(v["d_optimal"]["value"].as_f64().is_some());
    let text = std::fs::read_to_string(&plan).unwrap();
    assert!(text.starts_with("# accalib design: 18 positions"), "{text}");
    assert!(text.contains("table at "), "{text}");

    // bound --plan gives the designed bounds.
    let b = accalib_in(
        &dir,
        &[
            "bound",
            "--plan",
            s(&plan),
            "--noise",
            "1",
            "--format",
            "json",
        ],
    );
    b.expect_code(0);
    let bv: serde_json::Value = serde_json::from_str(&b.stdout).unwrap();
    let worst = bv["params"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["bound"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!((worst - value).abs() < 1e-7, "{worst} vs {value}");
    for (j, p) in bv["params"].as_array().unwrap().iter().enumerate() {
        let designed = v["bounds"][j].as_f64().unwrap();
        assert!((p["bound"].as_f64().unwrap() - designed).abs() < 1e-7);
    }

    // A simulated session on the designed plan, calibrated with it.
    let data = dir.join("run.csv");
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            s(&plan),
            "--seed",
            "3",
            "--noise",
            "1e-5",
            "--samples",
            "20",
            "--stand-error",
            "0.02",
            "-o",
            s(&data),
        ],
    )
    .expect_code(0);
    let cal = accalib_in(
        &dir,
        &[
            "calibrate",
            s(&data),
            "--plan",
            s(&plan),
            "--estimator",
            "minimax",
            "--noise",
            "1.1e-5",
            "--stand-error",
            "0.02",
        ],
    );
    cal.expect_code(0);
    assert!(cal.stdout.contains("plan"), "{}", cal.stdout);
}

#[test]
fn the_csv_output_is_a_plan_file_and_the_table_names_the_stand() {
    let dir = scratch("design-csv");
    let run = accalib_in(
        &dir,
        &[
            "design",
            "--reachable",
            "cube-bench",
            "-n",
            "18",
            "--format",
            "csv",
        ],
    );
    run.expect_code(0);
    let plan = accalib_core::io::parse_plan(&run.stdout, "stdout", "design", false).unwrap();
    assert_eq!(plan.len(), 18);
    let table = accalib_in(&dir, &["design", "--reachable", "cube-bench", "-n", "18"]);
    table.expect_code(0);
    assert!(
        table
            .stdout
            .contains("on the bench on face -p3 (that face down)"),
        "{}",
        table.stdout
    );
    assert!(
        table
            .stdout
            .contains("best built-in plan the stand reaches: optimal18"),
        "{}",
        table.stdout
    );
    assert!(
        table
            .stdout
            .contains("lower bound for any 18-position plan"),
        "{}",
        table.stdout
    );
    assert!(table.stdout.contains("D-optimal"), "{}", table.stdout);
}

#[test]
fn bad_specs_objectives_and_counts_exit_2_with_what_to_do() {
    let dir = scratch("design-bad");
    accalib_in(&dir, &["design", "--reachable", "helix:3", "-n", "12"])
        .expect_code(2)
        .expect_stderr("cannot use the reachable set `helix:3`")
        .expect_stderr("unknown reachable set `helix`");
    accalib_in(&dir, &["design", "--reachable", "cone:-5", "-n", "12"])
        .expect_code(2)
        .expect_stderr("the cone angle must be more than 0° and at most 180°, got -5°");
    accalib_in(
        &dir,
        &["design", "--reachable", "gimbal:90,15,3", "-n", "12"],
    )
    .expect_code(2)
    .expect_stderr("expected `gimbal:LIMIT_DEG,STEP_DEG`, got 3 value(s)");
    accalib_in(&dir, &["design", "--reachable", "cube-bench", "-n", "5"])
        .expect_code(2)
        .expect_stderr("a design needs at least 9 positions");
    accalib_in(
        &dir,
        &[
            "design",
            "--reachable",
            "cube-bench",
            "-n",
            "12",
            "--objective",
            "median",
        ],
    )
    .expect_code(2)
    .expect_stderr("unknown objective `median`");
    accalib_in(
        &dir,
        &["design", "--reachable", "turntable:30,p2", "-n", "12"],
    )
    .expect_code(2)
    .expect_stderr("no plan from `turntable:30,p2`");
    accalib_in(
        &dir,
        &["design", "--reachable", "missing-plan.csv", "-n", "12"],
    )
    .expect_code(2)
    .expect_stderr("is neither a stand");
}
