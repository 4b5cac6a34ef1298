//! The cross-language golden cases of accalib: each case in `tests/data/` is an input CSV, a
//! case description (`<name>.case.json`: plan, g', estimator, budget), the simulation truth and
//! the expected calibration file. The Rust test here, the CLI tests and the Python tests all
//! read the same files and must reproduce the expected file to 1e-12.
//!
//! Regenerate with `bash scripts/regenerate-golden.sh` (only when the method changes on
//! purpose; say so in the commit). No test rewrites them.

pub mod formats;

use accalib_core::io::{read_plan, read_samples, write_atomic, write_samples_csv};
use accalib_core::{
    BudgetSpec, CalibrateRequest, Calibration, Estimator, IterationOptions, Noise, Observations,
    Plan, PriorBudget, Result, Simulation, calibrate, simulate,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A golden case description (`<name>.case.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// The case name.
    pub name: String,
    /// The input CSV, relative to `tests/data/`.
    pub input: String,
    /// The plan name.
    pub plan: String,
    /// g' in the readings' unit.
    pub g: f64,
    /// The estimator.
    pub estimator: Estimator,
    /// The budget: the entries given (the others from the data or assumed, as `calibrate`
    /// does without the flag).
    pub budget: BudgetSpec,
    /// The expected calibration file, relative to `tests/data/`.
    pub expected: String,
    /// The simulation truth, relative to `tests/data/`.
    pub truth: String,
}

/// The directory of the golden cases.
pub fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data")
}

/// The simulations behind the cases.
pub fn recipes() -> Vec<(String, Simulation, BudgetSpec)> {
    let budget = |noise: f64| BudgetSpec::from(PriorBudget::paper().noise(noise));
    vec![
        (
            "rough18".into(),
            Simulation::rough_stand(Plan::optimal18(), 2026)
                .noise(Noise::Uniform { bound: 1e-5 })
                .samples(20),
            budget(1.1e-5),
        ),
        (
            "six".into(),
            Simulation::rough_stand(Plan::six(), 2027)
                .noise(Noise::Uniform { bound: 1e-5 })
                .samples(20),
            budget(1.1e-5),
        ),
        (
            "offplan18".into(),
            Simulation::rough_stand(Plan::optimal18(), 2028)
                .noise(Noise::Uniform { bound: 3e-5 })
                .off_plan(5f64.to_radians())
                .samples(5),
            budget(3.1e-5),
        ),
        (
            // Every budget entry from the data or stated as assumed (`calibrate` without flags).
            "rough18_data".into(),
            Simulation::rough_stand(Plan::optimal18(), 2029)
                .noise(Noise::Gaussian { sigma: 3e-4 })
                .samples(50),
            BudgetSpec::from_data(),
        ),
        (
            // Per-axis noise bounds, given.
            "fourteen_axes".into(),
            Simulation::rough_stand(Plan::fourteen(), 2030)
                .noise(Noise::Uniform { bound: 1e-5 })
                .samples(20),
            BudgetSpec::from_data().noise([1.1e-5, 2e-5, 3e-5]),
        ),
    ]
}

/// All cases found in `tests/data/`.
pub fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    let Ok(dir) = std::fs::read_dir(data_dir()) else {
        return out;
    };
    let mut paths: Vec<PathBuf> = dir.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.to_string_lossy().ends_with(".case.json") {
            let text = std::fs::read_to_string(&p).expect("case file readable");
            out.push(serde_json::from_str(&text).expect("case file is valid"));
        }
    }
    out
}

/// Calibrate a case from its files, exactly as every surface must.
pub fn calibrate_case(case: &Case) -> Result<Calibration> {
    let samples = read_samples(&data_dir().join(&case.input))?;
    let plan = read_plan(&case.plan)?;
    let obs = Observations::from_samples(&plan, &samples, case.g)?;
    let request = CalibrateRequest::default()
        .options(IterationOptions::default().estimator(case.estimator))
        .budget(Some(case.budget))
        .drop_inconsistent(false);
    calibrate(&obs, &request)
}

/// Write every case (inputs, truth, case description, expected output).
pub fn regenerate() -> Result<()> {
    let dir = data_dir();
    std::fs::create_dir_all(&dir)
        .map_err(|e| accalib_core::Error::io(&dir, e, "cannot create the data directory"))?;
    for (name, sim, budget) in recipes() {
        let data = simulate(&sim)?;
        let input = format!("{name}.input.csv");
        let mut csv = Vec::new();
        write_samples_csv(&data.samples, &mut csv).expect("writing to memory");
        write_atomic(&dir.join(&input), &csv)?;
        let truth = format!("{name}.truth.json");
        write_atomic(
            &dir.join(&truth),
            serde_json::to_string_pretty(&data.truth)
                .expect("plain data")
                .as_bytes(),
        )?;
        let case = Case {
            name: name.clone(),
            input,
            plan: sim.plan.name().to_string(),
            g: data.observations.g(),
            estimator: Estimator::Closed,
            budget,
            expected: format!("{name}.expected.json"),
            truth,
        };
        write_atomic(
            &dir.join(format!("{name}.case.json")),
            serde_json::to_string_pretty(&case)
                .expect("plain data")
                .as_bytes(),
        )?;
        let cal = calibrate_case(&case)?;
        cal.save(&dir.join(&case.expected))?;
    }
    Ok(())
}

/// The largest absolute difference between two JSON documents' numbers, and the first
/// structural difference, if any.
pub fn json_max_diff(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &str,
) -> std::result::Result<f64, String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            Ok((x.as_f64().unwrap_or(f64::NAN) - y.as_f64().unwrap_or(f64::NAN)).abs())
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                return Err(format!("{path}: lengths {} and {}", x.len(), y.len()));
            }
            let mut m = 0.0f64;
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                m = m.max(json_max_diff(u, v, &format!("{path}[{i}]"))?);
            }
            Ok(m)
        }
        (Value::Object(x), Value::Object(y)) => {
            let mut m = 0.0f64;
            for (k, u) in x {
                if k == "version" {
                    continue;
                }
                let v = y.get(k).ok_or_else(|| format!("{path}.{k}: missing"))?;
                m = m.max(json_max_diff(u, v, &format!("{path}.{k}"))?);
            }
            if let Some(k) = y.keys().find(|k| !x.contains_key(*k)) {
                return Err(format!("{path}.{k}: unexpected"));
            }
            Ok(m)
        }
        _ if a == b => Ok(0.0),
        _ => Err(format!("{path}: {a} != {b}")),
    }
}

/// The README, so that its Rust quickstart is compiled and calibrate as a doctest.
#[doc = include_str!("../../README.md")]
pub mod readme {}
