//! The point estimate and the guaranteed set are two things (docs/method.md 4.14): over
//! simulated sessions — random, adversarial and with the budget from the data, a third each;
//! budgets up to a = b = ν̄ = 5e-2; non-linear sensor terms (K2 and pendulosity) outside the
//! calibration model but inside the budget — the truth lies inside the printed guaranteed
//! interval every time, and the default (regularised least squares) estimate's error is at
//! the median no worse than the minimax estimate's by more than 5 %.
//!
//! The normal suite runs 150 sessions; the long run (3,000, about a minute in release) is
//! `cargo test --release -p accalib-core --test point_and_set -- --ignored --nocapture`.

use accalib_core::method::estimate::LinearEstimator;
use accalib_core::recording::{RawUnits, RecordingSource, SegmentOptions, calibrate_recording};
use accalib_core::simulate::{Block, Rng, SessionOptions, simulate_session};
use accalib_core::{
    BudgetSpec, CalibrateRequest, Calibration, Estimator, IterationOptions, Noise, Observations,
    Param, Plan, PlanChoice, PriorBudget, Simulation, Truth, calibrate,
};
use nalgebra::{Rotation3, Vector3};

/// One session's outcome: every truth inside its interval, the default's and the minimax
/// estimate's errors (RMS over the nine parameters: biases in g', scale errors, skew angles).
struct Outcome {
    inside: bool,
    /// No guarantee was printed (a refusal with its reason): nothing to be outside.
    refused: bool,
    what: String,
    default_error: f64,
    minimax_error: f64,
}

fn truth_inside(cal: &Calibration, t: &Truth) -> Result<(), String> {
    let Some(g) = cal.guaranteed.as_ref() else {
        return Ok(());
    };
    let iv = &g.intervals;
    for i in 0..3 {
        let checks = [
            (iv.bias[i], Some(t.bias[i]), "bias"),
            (iv.scale_error[i], Some(t.scale_error[i]), "scale_error"),
            (
                iv.skew_rad[i],
                cal.parameters.skew_rad[i].map(|_| t.skew_rad[i]),
                "skew",
            ),
        ];
        for (iv, truth, name) in checks {
            if let (Some([lo, hi]), Some(v)) = (iv, truth)
                && !(lo <= v && v <= hi)
            {
                return Err(format!("{name}_{}: {v:e} outside [{lo:e}, {hi:e}]", i + 1));
            }
        }
    }
    Ok(())
}

fn error(cal: &Calibration, t: &Truth) -> f64 {
    let mut acc = 0.0;
    let mut n = 0.0;
    for i in 0..3 {
        acc += ((cal.parameters.bias[i] - t.bias[i]) / cal.g).powi(2);
        acc += (cal.parameters.scale_error[i] - t.scale_error[i]).powi(2);
        n += 2.0;
        if let Some(phi) = cal.parameters.skew_rad[i] {
            acc += (phi - t.skew_rad[i]).powi(2);
            n += 1.0;
        }
    }
    (acc / n).sqrt()
}

fn with_estimator(request: &CalibrateRequest, e: Estimator) -> CalibrateRequest {
    let o = request.options.clone().estimator(e);
    request.clone().options(o)
}

fn stand_plan(k: u64) -> Plan {
    match k % 5 {
        0 | 1 => Plan::optimal18(),
        2 => Plan::six(),
        3 => Plan::fourteen(),
        _ => Plan::twelve(),
    }
}

/// A block within a with non-linear terms: K2 and pendulosity within `nonlinear` g each.
fn block(rng: &mut Rng, a: f64, nonlinear: f64, corners: bool) -> Block {
    let g = 9.81;
    let mut b = Block::random(rng, a, a, g);
    if corners {
        for row in b.x.iter_mut() {
            for v in row.iter_mut() {
                *v = a * v.signum();
            }
        }
        for v in b.bias.iter_mut() {
            *v = a * g * v.signum();
        }
    }
    b.quadratic = [0, 1, 2].map(|_| rng.symmetric(nonlinear));
    b.pendulosity = [0, 1, 2].map(|_| rng.symmetric(nonlinear));
    b
}

/// Means on a stand plan, or hand-held poses with directions from the data, with a given
/// budget: the noise of each mean plus the non-linear terms within the noise bound per axis.
fn given_budget_case(seed: u64, adversarial: bool) -> Outcome {
    let mut rng = Rng::new(210_000 + seed);
    let g = 9.81;
    let a = [1e-2, 2e-2, 5e-2][(seed % 3) as usize];
    let base = [1e-5, 3e-5, 1e-4][((seed / 3) % 3) as usize];
    let noise = [base, 1.5 * base, 2.0 * base];
    let auto = seed % 6 == 5;
    // |noise| ≤ 0.4 δ̄, |K2 term| ≤ 0.3 δ̄, |pendulosity term| ≤ 0.3 δ̄: within δ̄ per axis.
    let nonlinear = 0.3 * base;
    let b = block(&mut rng, a, nonlinear, adversarial);
    let eps = 1e-4 * rng.symmetric(1.0);
    let g_assumed = g
        * (1.0
            + if adversarial {
                1e-4 * eps.signum()
            } else {
                eps
            });
    let (plan, directions): (Plan, Vec<Vector3<f64>>) = if auto {
        let n = 20 + (seed as usize) % 21;
        let dirs: Vec<Vector3<f64>> = (0..n)
            .map(|_| Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize())
            .collect();
        let list: Vec<[f64; 3]> = dirs.iter().map(|v| [v.x, v.y, v.z]).collect();
        (Plan::from_directions("auto", &list).unwrap(), dirs)
    } else {
        let p = stand_plan(seed / 6);
        let d = p.directions().iter().map(|v| Vector3::from(*v)).collect();
        (p, d)
    };
    // The adversarial noise pushes one parameter through the bounding estimator's weights.
    let weights: Option<Vec<f64>> = (adversarial && !auto).then(|| {
        let kind = if plan.has_closed_form() {
            Estimator::Closed
        } else {
            Estimator::Minimax
        };
        let est = LinearEstimator::build(&plan, &plan.directions(), kind).unwrap();
        let ident = plan.identified_params();
        let target = ident[(seed as usize / 3) % ident.len()];
        est.weights(Param::ALL[target.index()]).to_vec()
    });
    let readings: Vec<[f64; 3]> = directions
        .iter()
        .enumerate()
        .map(|(s, n)| {
            let e = if auto {
                *n
            } else {
                let nu = if adversarial {
                    Vector3::from_fn(|_, _| a * rng.symmetric(1.0).signum())
                } else {
                    Vector3::from_fn(|_, _| rng.symmetric(a))
                };
                Rotation3::new(-nu) * n
            };
            let mut r = b.reading([e.x, e.y, e.z], g);
            for k in 0..3 {
                let d = match &weights {
                    Some(l) => {
                        let sign = if l[s] >= 0.0 { 1.0 } else { -1.0 };
                        sign * e[k].signum() * 0.4 * noise[k]
                    }
                    None => rng.symmetric(0.4 * noise[k]),
                };
                r[k] += d * g_assumed;
            }
            r
        })
        .collect();
    let readings_dirs: Vec<[f64; 3]> = readings
        .iter()
        .map(|r| {
            let v = Vector3::from(*r).normalize();
            [v.x, v.y, v.z]
        })
        .collect();
    let (plan, options) = if auto {
        (
            Plan::from_directions("auto", &readings_dirs).unwrap(),
            IterationOptions::default().refine_directions(true),
        )
    } else {
        (plan, IterationOptions::default())
    };
    let obs = Observations::from_means(&plan, &readings, g_assumed).unwrap();
    let budget = PriorBudget::paper()
        .prior_bound(a)
        .bias_bound(a)
        .stand_error(a)
        .noise(noise.map(|v| v * 1.0001))
        .g_error(1e-4);
    let request = CalibrateRequest::default()
        .options(options)
        .budget(Some(budget));
    let truth = b.truth(g, g_assumed);
    let what = format!(
        "{} seed {seed} ({}, a = {a}, noise {base:e})",
        if adversarial { "adversarial" } else { "random" },
        plan.name()
    );
    finish(
        &obs_calibrate(&obs, &request),
        &obs_calibrate(&obs, &with_estimator(&request, Estimator::Minimax)),
        &truth,
        what,
    )
}

fn obs_calibrate(obs: &Observations, request: &CalibrateRequest) -> Result<Calibration, String> {
    calibrate(obs, request).map_err(|e| e.to_string())
}

fn finish(
    default: &Result<Calibration, String>,
    minimax: &Result<Calibration, String>,
    truth: &Truth,
    what: String,
) -> Outcome {
    let (d, m) = match (default, minimax) {
        (Ok(d), Ok(m)) => (d, m),
        (Err(e), _) | (_, Err(e)) => {
            return Outcome {
                inside: false,
                refused: false,
                what: format!("{what}: {e}"),
                default_error: f64::NAN,
                minimax_error: f64::NAN,
            };
        }
    };
    let inside = truth_inside(d, truth);
    Outcome {
        refused: d.guaranteed.is_none(),
        inside: inside.is_ok(),
        what: format!("{what}: {}", inside.err().unwrap_or_default()),
        default_error: error(d, truth),
        minimax_error: error(m, truth),
    }
}

/// A raw session with the budget from the data: the optimal plan on a rough stand or hand-held
/// poses, Gaussian noise, K2 and pendulosity, settling creep and hysteresis.
fn data_budget_case(seed: u64) -> Outcome {
    let mut rng = Rng::new(260_000 + seed);
    let auto = seed % 2 == 1;
    let sigma = [2e-4, 1e-3, 3e-3][(seed % 3) as usize];
    let a = [1e-2, 2e-2, 5e-2][((seed / 3) % 3) as usize];
    let b = block(&mut rng, a, 0.3 * sigma * 0.1, false);
    let plan = Plan::optimal18();
    let mut opts = SessionOptions::default()
        .creep_amplitude(0.1 * sigma)
        .hysteresis(0.05 * sigma);
    if auto {
        let n = 20 + (seed as usize) % 21;
        opts = opts.poses(Some(
            (0..n)
                .map(|_| {
                    let v = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
                    [v.x, v.y, v.z]
                })
                .collect(),
        ));
    }
    let sim = Simulation::rough_stand(plan.clone(), 270_000 + seed)
        .block(Some(b))
        .block_bound(a)
        .bias_bound(a)
        .noise(Noise::Gaussian { sigma });
    let s = simulate_session(&sim, &opts).unwrap();
    let source = RecordingSource::Memory {
        readings: &s.readings,
        times: Some(&s.times),
        rate_hz: None,
    };
    let choice = if auto {
        PlanChoice::Auto
    } else {
        PlanChoice::Plan(plan)
    };
    let spec = BudgetSpec::from_data().prior_bound(a);
    let spec = if auto { spec } else { spec.stand_error(a) };
    let request = CalibrateRequest::default().budget(Some(spec));
    let run = |r: &CalibrateRequest| {
        calibrate_recording(
            &source,
            &choice,
            RawUnits::Physical,
            s.g_assumed,
            &SegmentOptions::default(),
            r,
        )
        .map(|rc| rc.calibration)
        .map_err(|e| e.to_string())
    };
    let what = format!(
        "budget from the data seed {seed} ({}, a = {a}, sigma {sigma:e})",
        if auto { "hand-held" } else { "optimal18" }
    );
    finish(
        &run(&request),
        &run(&with_estimator(&request, Estimator::Minimax)),
        &s.truth,
        what,
    )
}

fn run(n: u64) {
    let mut outside = Vec::new();
    let mut refused = Vec::new();
    let mut errs: [Vec<f64>; 2] = Default::default();
    let mut ratios = Vec::new();
    for seed in 0..n {
        let o = match seed % 3 {
            0 => given_budget_case(seed / 3, false),
            1 => given_budget_case(seed / 3, true),
            _ => data_budget_case(seed / 3),
        };
        if !o.inside {
            outside.push(o.what.clone());
        } else if o.refused {
            refused.push(o.what.clone());
        }
        if o.default_error.is_finite() && o.minimax_error.is_finite() {
            errs[0].push(o.default_error);
            errs[1].push(o.minimax_error);
            ratios.push(o.default_error / o.minimax_error.max(1e-300));
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let (md, mm, mr) = (
        median(&mut errs[0]),
        median(&mut errs[1]),
        median(&mut ratios),
    );
    eprintln!(
        "{} sessions: {} with the truth outside a printed interval, {} without a guarantee (stated); median error: default {md:.3e}, minimax {mm:.3e} (ratio of medians {:.3}, median of ratios {mr:.3})",
        n,
        outside.len(),
        refused.len(),
        md / mm
    );
    for r in &refused {
        eprintln!("  no guarantee: {r}");
    }
    assert!(outside.is_empty(), "{outside:#?}");
    assert!(refused.len() * 100 <= n as usize, "{refused:#?}");
    assert!(md <= 1.05 * mm, "default {md:e} against minimax {mm:e}");
}

#[test]
fn the_truth_is_inside_and_the_default_is_as_accurate() {
    run(150);
}

#[test]
#[ignore = "the long run (3,000 sessions, about a minute in release); run with --ignored"]
fn long_run_over_three_thousand_sessions() {
    run(3000);
}
