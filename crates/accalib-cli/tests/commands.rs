//! The subcommands' outputs through the binary: `plan` in its three formats (the CSV reads back
//! as a plan file), `bound` against the known values of the optimal plan, `report`'s SVG, the
//! exit status 1 of a calibration whose consistency check fails, and `simulate`'s
//! reproducibility.

mod common;

use common::*;

#[test]
fn plan_formats_agree() {
    let run = accalib(&["plan"]);
    run.expect_code(0);
    assert!(
        run.stdout
            .starts_with("Plan optimal18: 18 positions; identifies 9 of 9")
    );
    assert!(run.stdout.contains("p1 up"), "{}", run.stdout);
    let json = accalib(&["plan", "optimal18", "--format", "json"]);
    json.expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&json.stdout).unwrap();
    assert_eq!(v["positions"].as_array().unwrap().len(), 18);
    assert_eq!(v["positions"][0]["instruction"], "p1 up");
    // The optimal plan's guaranteed factors (docs/method.md 4.4): 1 for biases and scale errors,
    // 2√2 for skew angles under per-axis noise, 2 under scalar noise.
    let fa = &v["noise_factors"]["per_axis"];
    let fs = &v["noise_factors"]["scalar"];
    assert!((fa["bias_1"].as_f64().unwrap() - 1.0).abs() < 1e-6);
    assert!((fa["skew_12"].as_f64().unwrap() - 8f64.sqrt()).abs() < 1e-6);
    assert!((fs["skew_23"].as_f64().unwrap() - 2.0).abs() < 1e-6);
    let six = accalib(&["plan", "six", "--format", "json"]);
    let v6: serde_json::Value = serde_json::from_str(&six.stdout).unwrap();
    assert!(v6["noise_factors"]["per_axis"]["skew_12"].is_null());
    assert_eq!(v6["identified"].as_array().unwrap().len(), 6);

    // The CSV is a plan file: feeding it back gives the same plan.
    let dir = scratch("plan-csv");
    let csv = accalib(&["plan", "six", "--format", "csv"]);
    csv.expect_code(0);
    assert!(csv.stdout.contains("\nposition,n1,n2,n3,instruction\n"));
    std::fs::write(dir.join("mine.csv"), &csv.stdout).unwrap();
    let again = accalib_in(&dir, &["plan", "mine.csv", "--format", "json"]);
    again.expect_code(0);
    let va: serde_json::Value = serde_json::from_str(&again.stdout).unwrap();
    assert_eq!(va["plan"], "mine");
    assert_eq!(va["positions"], v6["positions"]);
    assert_eq!(va["noise_factors"], v6["noise_factors"]);
}

#[test]
fn bound_reports_the_lp_values() {
    let run = accalib(&[
        "bound",
        "--plan",
        "optimal18",
        "--noise",
        "1e-5",
        "--format",
        "json",
    ]);
    run.expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let params = v["params"].as_array().unwrap();
    assert_eq!(params.len(), 9);
    assert!((params[0]["bound"].as_f64().unwrap() - 1e-5).abs() < 1e-11);
    assert!((params[6]["bound"].as_f64().unwrap() - 8f64.sqrt() * 1e-5).abs() < 1e-11);
    let table = accalib(&[
        "bound",
        "--plan",
        "six",
        "--noise",
        "1e-5",
        "--g",
        "9.8",
        "--weights",
    ]);
    table.expect_code(0);
    let skew = table
        .stdout
        .lines()
        .find(|l| l.trim_start().starts_with("skew_12"))
        .unwrap();
    assert!(skew.contains("not identified"), "{}", table.stdout);
    // The bias bound in the reading unit, rounded up: 1e-5 (as an f64, a little above) times 9.8.
    assert!(table.stdout.contains("9.8001e-05"), "{}", table.stdout);
    assert!(table.stdout.contains("Optimal weights"));
    let csv = accalib(&[
        "bound",
        "--plan",
        "twelve",
        "--noise",
        "1e-5",
        "--format",
        "csv",
        "--weights",
    ]);
    csv.expect_code(0);
    let header = csv.stdout.lines().next().unwrap();
    assert_eq!(header.split(',').count(), 4 + 12);
}

#[test]
fn report_draws_an_svg() {
    let dir = scratch("report");
    for (name, identified) in [("rough18", true), ("six", false)] {
        let cal = format!("{name}.json");
        let svg = format!("{name}.svg");
        accalib_in(
            &dir,
            &["calibrate", s(&example(&format!("{name}.csv"))), "-o", &cal],
        )
        .expect_code(0);
        let run = accalib_in(&dir, &["report", &cal, "-o", &svg]);
        run.expect_code(0);
        let text = std::fs::read_to_string(dir.join(&svg)).unwrap();
        assert!(text.starts_with("<svg"), "{}", &text[..100]);
        assert!(text.trim_end().ends_with("</svg>"));
        assert!(text.contains("bias_1 = "));
        assert!(text.contains("guaranteed bound on |fit residual|"));
        assert_eq!(text.contains("skew_12: not identified"), !identified);
    }
}

#[test]
fn failed_consistency_check_exits_1_with_the_calibration() {
    let dir = scratch("inconsistent");
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "optimal18",
            "--seed",
            "5",
            "--noise",
            "1e-5",
            "--samples",
            "5",
            "-o",
            "clean.csv",
        ],
    )
    .expect_code(0);
    // Position 6's readings off by 0.5 % in norm (a glitch, a saturated sample, a wrong row).
    let text = std::fs::read_to_string(dir.join("clean.csv")).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        if i > 0 && cells[0] == "6" {
            let scaled: Vec<String> = cells[1..4]
                .iter()
                .map(|c| (c.parse::<f64>().unwrap() * 1.005).to_string())
                .collect();
            out.push_str(&format!("6,{}\n", scaled.join(",")));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    std::fs::write(dir.join("glitch.csv"), out).unwrap();
    let run = accalib_in(&dir, &["calibrate", "glitch.csv", "-o", "cal.json"]);
    run.expect_code(1)
        .expect_stderr("check failed: position(s) 6 are inconsistent with the error budget");
    assert!(
        run.stdout.contains("Inconsistent positions\n  position"),
        "{}",
        run.stdout
    );
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cal.json")).unwrap()).unwrap();
    assert_eq!(cal["inconsistent_positions"].as_array().unwrap().len(), 1);
    let json = accalib_in(
        &dir,
        &["calibrate", "glitch.csv", "--json", "--drop-inconsistent"],
    );
    json.expect_code(1).expect_stderr("redone without them");
    let v: serde_json::Value = serde_json::from_str(&json.stdout).unwrap();
    assert!(
        v["inconsistent_positions"]
            .as_array()
            .unwrap()
            .iter()
            .all(|p| p["dropped"] == true)
    );
    // The clean data pass; noise far above the budget fails as a whole.
    accalib_in(&dir, &["calibrate", "clean.csv"]).expect_code(0);
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "optimal18",
            "--seed",
            "5",
            "--noise",
            "1e-3",
            "--samples",
            "5",
            "-o",
            "noisy.csv",
        ],
    )
    .expect_code(0);
    // A given noise bound far below the data's: no guarantee, exit 1, and the reason.
    accalib_in(&dir, &["calibrate", "noisy.csv", "--noise", "1e-5"])
        .expect_code(1)
        .expect_stderr("check failed: no guarantee: the");
    // Without a noise flag the bound comes from the data and the same data pass; with a
    // given budget that admits the noise as well.
    let run = accalib_in(&dir, &["calibrate", "noisy.csv"]);
    run.expect_code(0);
    assert!(
        run.stdout
            .starts_with("guaranteed under: noise from the data"),
        "{}",
        run.stdout
    );
    accalib_in(&dir, &["calibrate", "noisy.csv", "--noise", "1.2e-3"]).expect_code(0);
}

#[test]
fn simulate_is_reproducible_and_writes_the_truth() {
    let dir = scratch("simulate");
    let args = |out: &str, truth: &str| {
        accalib_in(
            &dir,
            &[
                "simulate",
                "--plan",
                "six",
                "--seed",
                "9",
                "--noise",
                "1e-5",
                "--samples",
                "3",
                "-o",
                out,
                "--truth",
                truth,
            ],
        )
    };
    let run = args("a.csv", "a.json");
    run.expect_code(0);
    assert!(
        run.stdout.contains("6 positions × 3 samples = 18 rows"),
        "{}",
        run.stdout
    );
    args("b.csv", "b.json").expect_code(0);
    let a = std::fs::read_to_string(dir.join("a.csv")).unwrap();
    assert_eq!(a, std::fs::read_to_string(dir.join("b.csv")).unwrap());
    assert_eq!(a.lines().count(), 19);
    assert!(a.starts_with("position,a1,a2,a3\n"));
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("a.json")).unwrap()).unwrap();
    assert_eq!(t["g_true"], 9.80665);
    // Off-plan positions carry their measured directions.
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "optimal18",
            "--seed",
            "9",
            "--off-plan",
            "0.01",
            "-o",
            "off.csv",
        ],
    )
    .expect_code(0);
    let off = std::fs::read_to_string(dir.join("off.csv")).unwrap();
    assert!(off.starts_with("position,a1,a2,a3,n1,n2,n3\n"));
    accalib_in(&dir, &["calibrate", "off.csv"]).expect_code(0);
    // A block from a file is simulated as given.
    std::fs::write(
        dir.join("block.json"),
        r#"{"x": [[0.01, 0.002, 0], [0, -0.005, 0.001], [0.003, 0, 0.002]], "bias": [0.05, -0.02, 0.01]}"#,
    )
    .unwrap();
    let run = accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "optimal18",
            "--seed",
            "1",
            "--block",
            "block.json",
            "-o",
            "blk.csv",
            "--truth",
            "blk.json",
        ],
    );
    run.expect_code(0);
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("blk.json")).unwrap()).unwrap();
    assert_eq!(t["bias"], serde_json::json!([0.05, -0.02, 0.01]));
}

#[test]
fn json_observations_give_the_same_calibration_as_csv() {
    let dir = scratch("json-input");
    let mut rdr = csv::Reader::from_path(example("six.csv")).unwrap();
    let rows: Vec<serde_json::Value> = rdr
        .records()
        .map(|r| {
            let r = r.unwrap();
            let x = |i: usize| r[i].parse::<f64>().unwrap();
            serde_json::json!({"position": r[0].parse::<usize>().unwrap(), "a1": x(1), "a2": x(2), "a3": x(3)})
        })
        .collect();
    std::fs::write(dir.join("six.json"), serde_json::to_string(&rows).unwrap()).unwrap();
    let from_json = accalib_in(&dir, &["calibrate", "six.json", "--json"]);
    from_json.expect_code(0);
    let from_csv = accalib(&["calibrate", s(&example("six.csv")), "--json"]);
    assert_eq!(from_json.stdout, from_csv.stdout);
    std::fs::write(
        dir.join("bad.json"),
        r#"[{"position": 1, "a1": 9.8, "a2": 0}]"#,
    )
    .unwrap();
    accalib_in(&dir, &["calibrate", "bad.json"])
        .expect_code(2)
        .expect_stderr("bad.json:1:")
        .expect_stderr("missing field `a3`");
}

#[test]
fn report_survives_extreme_values_in_a_calibration_file() {
    let dir = scratch("report-extreme");
    accalib_in(
        &dir,
        &["calibrate", s(&example("rough18.csv")), "-o", "cal.json"],
    )
    .expect_code(0);
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cal.json")).unwrap()).unwrap();
    let mut huge_residuals = cal.clone();
    for r in huge_residuals["residuals"].as_array_mut().unwrap() {
        r["norm_error_before"] = serde_json::json!(1e300);
        r["fit_residual"] = serde_json::json!(1e-300);
    }
    std::fs::write(dir.join("res.json"), huge_residuals.to_string()).unwrap();
    accalib_in(&dir, &["report", "res.json", "-o", "res.svg"]).expect_code(0);
    // An edited scale error no longer matches the matrix: refused on load (issue 10).
    let mut edited = cal.clone();
    edited["scale_error"][0] = serde_json::json!(1e308);
    std::fs::write(dir.join("edited.json"), edited.to_string()).unwrap();
    accalib_in(&dir, &["report", "edited.json", "-o", "edited.svg"])
        .expect_code(2)
        .expect_stderr("field `scale_error`");
    assert!(!dir.join("edited.svg").exists());
    // A guaranteed half-width too wide for any axis (finite, but its interval overflows):
    // drawn as a value without interval, quickly, instead of hanging in the axis ticks.
    let mut wide = cal.clone();
    wide["guaranteed"]["scale_error"][0] = serde_json::json!(1e308);
    std::fs::write(dir.join("wide.json"), wide.to_string()).unwrap();
    let started = std::time::Instant::now();
    accalib_in(&dir, &["report", "wide.json", "-o", "wide.svg"]).expect_code(0);
    assert!(started.elapsed() < std::time::Duration::from_secs(30));
    let svg = std::fs::read_to_string(dir.join("wide.svg")).unwrap();
    assert!(
        svg.contains("interval too wide to draw"),
        "{}",
        &svg[..svg.len().min(400)]
    );
}

/// Issue 9, as a new user would try it: simulated noise of 3e-4 g per sample, 50 samples,
/// `calibrate` with no flags. The noise budget comes from the data (and says so in the first
/// line), and the truth lies inside every interval.
#[test]
fn calibrate_without_flags_takes_the_noise_from_the_data() {
    let dir = scratch("new-user");
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "optimal18",
            "--seed",
            "11",
            "--noise",
            "3e-4",
            "--samples",
            "50",
            "-o",
            "run.csv",
            "--truth",
            "truth.json",
        ],
    )
    .expect_code(0);
    let run = accalib_in(&dir, &["calibrate", "run.csv", "-o", "cal.json"]);
    run.expect_code(0);
    let first = run.stdout.lines().next().unwrap();
    assert!(
        first.starts_with("guaranteed under: noise from the data (per-axis batch means"),
        "{first}"
    );
    assert!(first.contains("stand error assumed 0.02 rad"), "{first}");
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cal.json")).unwrap()).unwrap();
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("truth.json")).unwrap()).unwrap();
    assert_eq!(cal["budget"]["noise"]["source"], "from-data");
    assert_eq!(cal["budget"]["noise"]["method"], "batch-means");
    assert_eq!(cal["budget"]["g_error"]["source"], "assumed");
    let g = &cal["guaranteed"];
    for i in 0..3 {
        let f = |v: &serde_json::Value| v.as_f64().unwrap();
        assert!((f(&cal["bias"][i]) - f(&truth["bias"][i])).abs() <= f(&g["bias"][i]));
        assert!(
            (f(&cal["scale_error"][i]) - f(&truth["scale_error"][i])).abs()
                <= f(&g["scale_error"][i])
        );
    }
    for (k, key) in ["12", "13", "23"].iter().enumerate() {
        let v = cal["skew_rad"][key].as_f64().unwrap();
        let t = truth["skew_rad"][k].as_f64().unwrap();
        assert!((v - t).abs() <= g["skew_rad"][key].as_f64().unwrap());
    }
}

/// The printed report: the verdict first, engineering units beside the reading unit, the
/// budget entry by entry, exact zeros shown as exact; the SVG carries the verdict and marks a
/// result without a guarantee (issue 9, item 11).
#[test]
fn report_and_svg_show_the_budget_and_mark_a_refusal() {
    let dir = scratch("report-budget");
    let input = example("six.csv");
    let run = accalib_in(
        &dir,
        &["calibrate", s(&input), "--noise", "2e-5", "-o", "ok.json"],
    );
    run.expect_code(0);
    let text = &run.stdout;
    assert!(
        text.starts_with("guaranteed under: noise given 2e-5 g'"),
        "{text}"
    );
    for needle in [
        " mg ± ",
        " ppm ± ",
        "Budget (relative to g', angles in rad)",
        "noise δ̄ (per axis)",
        "stand error ν̄",
        "assumed",
        "0 (exact)",
        "drop-one residual",
    ] {
        assert!(text.contains(needle), "missing `{needle}`:\n{text}");
    }
    let svg = dir.join("ok.svg");
    accalib_in(&dir, &["report", "ok.json", "-o", s(&svg)]).expect_code(0);
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(
        drawn.contains("guaranteed under: noise given"),
        "no verdict in the SVG"
    );
    assert!(!drawn.contains("NO GUARANTEE"));
    // A given bias prior the estimate contradicts: no guarantee, exit 1, and the SVG says so.
    let run = accalib_in(
        &dir,
        &[
            "calibrate",
            s(&input),
            "--noise",
            "2e-5",
            "--bias-bound",
            "1e-4",
            "-o",
            "no.json",
        ],
    );
    run.expect_code(1)
        .expect_stderr("check failed: no guarantee: the bias_");
    assert!(
        run.stdout.starts_with("no guarantee: the bias_"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("NO GUARANTEE: "), "{}", run.stdout);
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("no.json")).unwrap()).unwrap();
    assert!(cal["guaranteed"].is_null());
    assert_eq!(cal["no_guarantee"]["reason"], "estimate-beyond-prior");
    assert_eq!(cal["budget"]["bias_bound"]["source"], "given");
    let svg = dir.join("no.svg");
    accalib_in(&dir, &["report", "no.json", "-o", s(&svg)]).expect_code(0);
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(
        drawn.contains("NO GUARANTEE"),
        "the SVG does not mark the refusal"
    );
}

/// With a budget and no closed form the minimax estimator is the default (issue 9, item 6);
/// least squares only on request, and its intervals are wider.
#[test]
fn plans_without_a_closed_form_are_bounded_by_the_minimax_estimator() {
    let dir = scratch("minimax-default");
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "fourteen",
            "--seed",
            "3",
            "--noise",
            "1e-5",
            "--samples",
            "1",
            "-o",
            "f.csv",
        ],
    )
    .expect_code(0);
    let json = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "calibrate",
            "f.csv",
            "--plan",
            "fourteen",
            "--noise",
            "1.1e-5",
            "--json",
        ];
        args.extend_from_slice(extra);
        let run = accalib_in(&dir, &args);
        run.expect_code(0);
        serde_json::from_str(&run.stdout).unwrap()
    };
    let default = json(&[]);
    assert_eq!(default["estimator"], "regularised-least-squares");
    assert_eq!(default["guaranteed"]["bounding_estimator"], "minimax");
    let mm = json(&["--estimator", "minimax"]);
    assert_eq!(mm["estimator"], "minimax");
    let ls = json(&["--estimator", "least-squares"]);
    assert_eq!(ls["estimator"], "least-squares");
    // The guaranteed set is the data's and the budget's: whichever point estimate, the
    // intervals are the minimax estimator's (within the slack of evaluating its bound at
    // another estimate, docs/method.md 4.14).
    let interval = |v: &serde_json::Value| {
        let i = &v["guaranteed"]["intervals"]["skew_rad"]["12"];
        (i[0].as_f64().unwrap(), i[1].as_f64().unwrap())
    };
    let (a, b) = (interval(&default), interval(&mm));
    assert!(
        (a.0 - b.0).abs() < 0.05 * (b.1 - b.0) && (a.1 - b.1).abs() < 0.05 * (b.1 - b.0),
        "{a:?} {b:?}"
    );
    eprintln!("fourteen positions: skew_12 interval, regularised {a:?}, minimax {b:?}");
}

/// Per-axis noise bounds in `bound`: each parameter's bound follows its axes (docs/method.md
/// 4.4: on the optimal plan the bias and scale of axis i get δ̄_i, the skew of pair ij
/// √2 (δ̄_i + δ̄_j)).
#[test]
fn bound_takes_per_axis_noise() {
    let run = accalib(&[
        "bound",
        "--plan",
        "optimal18",
        "--noise",
        "1e-5,3e-5,1e-4",
        "--format",
        "json",
    ]);
    run.expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let b = |k: usize| v["params"][k]["bound"].as_f64().unwrap();
    let close = |x: f64, y: f64| (x / y - 1.0).abs() < 1e-5;
    assert!(close(b(0), 1e-5) && close(b(2), 1e-4), "{} {}", b(0), b(2));
    assert!(close(b(6), 2f64.sqrt() * 4e-5), "{}", b(6));
    accalib(&[
        "bound",
        "--plan",
        "six",
        "--noise",
        "1e-5,2e-5,3e-5",
        "--noise-model",
        "scalar",
    ])
    .expect_code(2)
    .expect_stderr("a scalar noise bound applies to the norm measurement of every position");
}

/// A precise stand (issue 14, docs/method.md 4.12): the six faces with `--stand-error 1e-6`
/// give all nine parameters, the report says which measurements carried each and prints the
/// mounting rotation, and the calibration file carries it; with a rough stand's budget the same
/// plan reports what the norm reports.
#[test]
fn precise_stand_uses_the_vector_measurement() {
    let dir = scratch("precise-stand");
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            "six",
            "--seed",
            "3",
            "--stand-error",
            "1e-6",
            "--noise",
            "1e-5",
            "--samples",
            "50",
            "-o",
            "six.csv",
        ],
    )
    .expect_code(0);
    let run = accalib_in(
        &dir,
        &[
            "calibrate",
            "six.csv",
            "--stand-error",
            "1e-6",
            "-o",
            "cal.json",
        ],
    );
    run.expect_code(0);
    assert!(
        run.stdout.contains("skew_12, skew_13, skew_23 (vector)"),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout.contains("mounting rotation of the block frame"),
        "{}",
        run.stdout
    );
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("cal.json")).unwrap()).unwrap();
    assert_eq!(cal["identified"].as_array().unwrap().len(), 9);
    assert_eq!(
        cal["mounting_rotation"]["matrix"].as_array().unwrap().len(),
        3
    );
    assert_eq!(cal["carried_by"]["skew_13"], "vector");
    // The file reads back (the mounting rotation checked as a rotation).
    accalib_in(&dir, &["report", "cal.json", "-o", "cal.svg"]).expect_code(0);
    let svg = std::fs::read_to_string(dir.join("cal.svg")).unwrap();
    assert!(svg.contains("[vector]"), "the SVG names the carrier");
    // The same data with a rough stand's budget: the skew angles are not identified.
    let rough = accalib_in(
        &dir,
        &[
            "calibrate",
            "six.csv",
            "--stand-error",
            "0.0175",
            "-o",
            "rough.json",
        ],
    );
    rough.expect_code(0);
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("rough.json")).unwrap()).unwrap();
    assert_eq!(cal["identified"].as_array().unwrap().len(), 6);
    assert!(cal.get("mounting_rotation").is_none());
}
