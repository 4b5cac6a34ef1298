//! simulate → calibrate → apply, end to end through the binary: the calibration recovers the
//! simulated truth within the guaranteed intervals it prints, and apply's corrected readings
//! invert the calibrated model.

mod common;

use common::*;

fn read_json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn recover(plan: &str, seed: &str, samples: &str) {
    let dir = scratch(&format!("roundtrip-{plan}-{seed}"));
    accalib_in(
        &dir,
        &[
            "simulate",
            "--plan",
            plan,
            "--seed",
            seed,
            "--noise",
            "1e-5",
            "--samples",
            samples,
            "-o",
            "data.csv",
            "--truth",
            "truth.json",
        ],
    )
    .expect_code(0);
    let run = accalib_in(
        &dir,
        &["calibrate", "data.csv", "--plan", plan, "-o", "cal.json"],
    );
    run.expect_code(0);
    assert!(run.stdout.contains("guaranteed interval"), "{}", run.stdout);
    let truth = read_json(&dir.join("truth.json"));
    let cal = read_json(&dir.join("cal.json"));
    let g = f(&cal["g"]);
    let guaranteed = &cal["guaranteed"];
    assert!(guaranteed.is_object(), "the default budget gives intervals");
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for (key, scale) in [("bias", g), ("scale_error", 1.0)] {
            let est = f(&cal[key][i]);
            let tru = f(&truth[key][i]);
            let hw = f(&guaranteed[key][i]);
            assert!(
                (est - tru).abs() <= hw,
                "{plan} seed {seed}: {key}[{i}] = {est:e}, truth {tru:e}, outside ±{hw:e}"
            );
            worst = worst.max((est - tru).abs() / scale);
        }
        let pair = ["12", "13", "23"][i];
        if cal["identified"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p == &serde_json::json!(format!("skew_{pair}")))
        {
            let est = f(&cal["skew_rad"][pair]);
            let tru = f(&truth["skew_rad"][i]);
            let hw = f(&guaranteed["skew_rad"][pair]);
            assert!(
                (est - tru).abs() <= hw,
                "{plan} seed {seed}: skew_{pair} = {est:e}, truth {tru:e}, outside ±{hw:e}"
            );
            worst = worst.max((est - tru).abs());
        } else {
            assert!(cal["skew_rad"][pair].is_null());
        }
    }
    if plan == "optimal18" {
        assert!(worst < 2e-4, "{plan}: worst error {worst:e}");
    }
}

#[test]
fn calibrate_recovers_the_simulated_truth_within_its_intervals() {
    for seed in ["1", "2", "3"] {
        recover("optimal18", seed, "20");
    }
    recover("six", "4", "20");
}

#[test]
fn apply_inverts_the_calibrated_model() {
    let dir = scratch("apply-roundtrip");
    accalib_in(
        &dir,
        &["calibrate", s(&example("rough18.csv")), "-o", "cal.json"],
    )
    .expect_code(0);
    let cal = read_json(&dir.join("cal.json"));
    let m: Vec<Vec<f64>> = (0..3)
        .map(|i| (0..3).map(|j| f(&cal["matrix"][i][j])).collect())
        .collect();
    let bias: Vec<f64> = (0..3).map(|i| f(&cal["bias"][i])).collect();
    let forces = [
        [9.80665, 0.0, 0.0],
        [0.1, -9.7, 1.25],
        [-3.0, 4.0, -8.5],
        [0.0, 0.0, 0.0],
    ];
    let mut csv = String::from("time,a1,note,a2,a3\n");
    for (k, fv) in forces.iter().enumerate() {
        let a: Vec<f64> = (0..3)
            .map(|i| bias[i] + (0..3).map(|j| m[i][j] * fv[j]).sum::<f64>())
            .collect();
        // Quoted commas, a line break inside quotes, CRLF endings and blank lines all pass.
        let note = if k == 1 {
            "row 1,\nsecond line".to_string()
        } else {
            format!("row {k}, quoted")
        };
        let end = if k == 2 { "\r\n\n" } else { "\n" };
        csv.push_str(&format!(
            "{k}.5,{:?},\"{note}\",{:?},{:?}{end}",
            a[0], a[1], a[2]
        ));
    }
    std::fs::write(dir.join("raw.csv"), csv).unwrap();
    let run = accalib_in(&dir, &["apply", "cal.json", "raw.csv", "-o", "out.csv"]);
    run.expect_code(0).expect_stderr("corrected 4 rows");
    let mut rdr = csv::Reader::from_path(dir.join("out.csv")).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, ["time", "a1", "note", "a2", "a3", "f1", "f2", "f3"]);
    let rows: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), forces.len());
    for (k, (row, fv)) in rows.iter().zip(&forces).enumerate() {
        assert_eq!(&row[0], format!("{k}.5"));
        let note = if k == 1 {
            "row 1,\nsecond line".to_string()
        } else {
            format!("row {k}, quoted")
        };
        assert_eq!(&row[2], note);
        for i in 0..3 {
            let got: f64 = row[5 + i].parse().unwrap();
            assert!(
                (got - fv[i]).abs() < 1e-12 * 10.0,
                "row {k} f{}: {got} vs {}",
                i + 1,
                fv[i]
            );
        }
    }
    assert_eq!(listing(&dir), ["cal.json", "out.csv", "raw.csv"]);
}

#[test]
fn corrected_samples_have_the_norm_of_gravity() {
    let dir = scratch("apply-norm");
    accalib_in(
        &dir,
        &["calibrate", s(&example("rough18.csv")), "-o", "cal.json"],
    )
    .expect_code(0);
    accalib_in(
        &dir,
        &[
            "apply",
            "cal.json",
            s(&example("rough18.csv")),
            "-o",
            "out.csv",
        ],
    )
    .expect_code(0);
    let mut rdr = csv::Reader::from_path(dir.join("out.csv")).unwrap();
    let mut n = 0;
    for r in rdr.records() {
        let r = r.unwrap();
        let fv: Vec<f64> = (4..7).map(|i| r[i].parse::<f64>().unwrap()).collect();
        let norm = (fv[0] * fv[0] + fv[1] * fv[1] + fv[2] * fv[2]).sqrt();
        // Per-sample noise is 1e-5 g per axis; the calibrated norm is within a few of that.
        assert!(
            (norm / 9.80665 - 1.0).abs() < 1e-4,
            "sample {n}: |f| = {norm}"
        );
        n += 1;
    }
    assert_eq!(n, 900);
}
