//! The figures of docs/method.md 4.9: the half-widths of converged calibrations against the LP
//! noise floor (1, 1 + ε̄_g/δ̄, 2√2 per unit per-axis noise for the 18-position plan, §4.4) at
//! a = b = ν̄ = 2e-2 and 5e-2, and the corner case at 5e-2 that must iterate to convergence.
//! Run with `-- --nocapture` for the table.

use accalib_core::simulate::{Block, Rng};
use accalib_core::{
    BudgetSpec, CalibrateRequest, Calibration, Noise, Observations, Plan, PriorBudget, Simulation,
    Stop, calibrate, simulate,
};
use nalgebra::{Rotation3, Vector3};

const NOISE: f64 = 1e-5;
const G_ERROR: f64 = 1e-4;

fn request(a: f64) -> CalibrateRequest {
    CalibrateRequest::default().budget(Some(BudgetSpec::from(
        PriorBudget::paper()
            .prior_bound(a)
            .bias_bound(a)
            .stand_error(a)
            .noise(NOISE * 1.0001)
            .g_error(G_ERROR),
    )))
}

/// Largest half-length (hi − lo)/2 of the guaranteed intervals of each group over the axes:
/// bias (g'), k, φ. (The intervals are not centred on the point estimate, docs/method.md 4.14;
/// their half-length is what the guarantee is worth.)
fn widths(cal: &Calibration) -> [f64; 3] {
    let g = cal
        .guaranteed
        .as_ref()
        .unwrap_or_else(|| panic!("{}", cal.verdict()));
    let half = |iv: Option<[f64; 2]>| iv.map_or(0.0, |[lo, hi]| 0.5 * (hi - lo));
    let mut w = [0.0f64; 3];
    for i in 0..3 {
        w[0] = w[0].max(half(g.intervals.bias[i]) / cal.g);
        w[1] = w[1].max(half(g.intervals.scale_error[i]));
        w[2] = w[2].max(half(g.intervals.skew_rad[i]));
    }
    w
}

/// Max over seeds of the half-widths divided by the LP floor (bias δ̄, scale δ̄ + ε̄_g, skew
/// 2√2 δ̄), and of the scale's noise part (k − ε̄_g) over δ̄; the largest contraction bound.
fn ratio_to_floor(plan: &Plan, a: f64, seeds: u64) -> ([f64; 4], f64) {
    let floor = [NOISE, NOISE + G_ERROR, 2.0 * 2f64.sqrt() * NOISE];
    let mut worst = [0.0f64; 4];
    let mut rho = 0.0f64;
    for seed in 0..seeds {
        let sim = Simulation::rough_stand(plan.clone(), 7_700 + seed)
            .block_bound(a)
            .bias_bound(a)
            .stand_error(a)
            .noise(Noise::Uniform { bound: NOISE })
            .samples(1);
        let data = simulate(&sim).unwrap();
        let cal = calibrate(&data.observations, &request(a)).unwrap();
        let w = widths(&cal);
        for k in 0..3 {
            worst[k] = worst[k].max(w[k] / floor[k]);
        }
        worst[3] = worst[3].max((w[1] - G_ERROR * (1.0 + a + a * a)) / NOISE);
        rho = rho.max(cal.guaranteed.as_ref().unwrap().contraction);
    }
    (worst, rho)
}

#[test]
fn half_widths_against_the_lp_floor() {
    for (plan, a) in [
        (Plan::optimal18(), 2e-2),
        (Plan::optimal18(), 5e-2),
        (Plan::six(), 2e-2),
        (Plan::fourteen(), 2e-2),
        (Plan::fourteen(), 5e-2),
    ] {
        let (r, rho) = ratio_to_floor(&plan, a, 20);
        eprintln!(
            "{} at a = b = ν̄ = {a}: half-width / LP floor: bias {:.2}, scale {:.2} (noise part {:.2} δ̄), skew {:.2}; contraction bound {rho:.3}",
            plan.name(),
            r[0],
            r[1],
            r[3],
            r[2]
        );
        if plan.name() == "optimal18" {
            // Informative up to 5e-2: within 3× the LP noise floor (issue 9, item 4).
            assert!(
                r[0] <= 3.0 && r[1] <= 3.0 && r[2] <= 3.0 && r[3] <= 3.0,
                "{r:?}"
            );
            if a == 2e-2 {
                assert!(r[0] <= 1.5 && r[2] <= 1.5 && r[3] <= 1.5, "{r:?}");
            }
        }
    }
}

/// A block at the corners of a = 5e-2 with the stand error at its bound: the iteration
/// contracts slowly but surely and is run to convergence (issue 9, item 5); the interval
/// contains the truth and stays within 3× the floor.
#[test]
fn corner_case_at_5e_2_iterates_to_convergence() {
    let a = 5e-2;
    let plan = Plan::optimal18();
    for seed in 0..20u64 {
        let mut rng = Rng::new(31_000 + seed);
        let g = 9.81;
        let mut block = Block::random(&mut rng, a, a, g);
        for row in block.x.iter_mut() {
            for v in row.iter_mut() {
                *v = a * v.signum();
            }
        }
        for v in block.bias.iter_mut() {
            *v = a * g * v.signum();
        }
        let readings: Vec<[f64; 3]> = plan
            .directions()
            .iter()
            .map(|n| {
                let nu = Vector3::new(
                    a * rng.symmetric(1.0).signum(),
                    a * rng.symmetric(1.0).signum(),
                    a * rng.symmetric(1.0).signum(),
                );
                let e = Rotation3::new(-nu) * Vector3::from(*n);
                let mut r = block.reading([e.x, e.y, e.z], g);
                for v in r.iter_mut() {
                    *v += rng.symmetric(NOISE) * g;
                }
                r
            })
            .collect();
        let obs = Observations::from_means(&plan, &readings, g).unwrap();
        let cal = calibrate(&obs, &request(a)).unwrap();
        assert_eq!(
            cal.stop,
            Stop::Converged,
            "seed {seed}: {} iterations",
            cal.iterations.len()
        );
        let truth = block.truth(g, g);
        let gw = cal.guaranteed.as_ref().unwrap();
        let inside = |iv: Option<[f64; 2]>, v: f64| iv.is_some_and(|[lo, hi]| lo <= v && v <= hi);
        for i in 0..3 {
            assert!((cal.parameters.bias[i] - truth.bias[i]).abs() <= gw.bias[i].unwrap());
            assert!(inside(gw.intervals.bias[i], truth.bias[i]));
            assert!(inside(gw.intervals.scale_error[i], truth.scale_error[i]));
            assert!(inside(gw.intervals.skew_rad[i], truth.skew_rad[i]));
            assert!(
                (cal.parameters.scale_error[i] - truth.scale_error[i]).abs()
                    <= gw.scale_error[i].unwrap()
            );
            assert!(
                (cal.parameters.skew_rad[i].unwrap() - truth.skew_rad[i]).abs()
                    <= gw.skew_rad[i].unwrap()
            );
        }
        let w = widths(&cal);
        assert!(
            w[0] <= 3.0 * NOISE && w[2] <= 3.0 * 2.0 * 2f64.sqrt() * NOISE,
            "{w:?}"
        );
        if seed == 0 {
            let u: Vec<String> = cal
                .iterations
                .iter()
                .map(|r| format!("{:.1e}", r.update))
                .collect();
            eprintln!(
                "corner case at 5e-2: converged in {} iterations, updates {}",
                u.len(),
                u.join(" ")
            );
        }
    }
}
