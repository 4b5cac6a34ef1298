//! docs/method.md 4.4: the guaranteed noise factors of the built-in plans, the closed form attaining
//! the LP optimum, least squares worse in the guaranteed sense, and the g'-error term.

use accalib_core::guarantee::plan_bounds::{NoiseBound, PlanBudget, plan_bounds};
use accalib_core::method::estimate::{Estimator, LinearEstimator};
use accalib_core::{Error, Param, Plan};
use nalgebra::Vector3;

fn factors(plan: &Plan, budget: &PlanBudget) -> Vec<Option<f64>> {
    plan_bounds(plan, None, budget)
        .unwrap()
        .factors()
        .unwrap()
        .to_vec()
}

fn close(v: Option<f64>, want: f64, tol: f64) -> bool {
    v.is_some_and(|x| (x - want).abs() <= tol)
}

#[test]
fn optimal18_scalar_noise_1_1_2() {
    let f = factors(&Plan::optimal18(), &PlanBudget::scalar(1.0));
    for j in 0..3 {
        assert!(close(f[j], 1.0, 1e-7), "bias {:?}", f[j]);
        assert!(close(f[3 + j], 1.0, 1e-7), "scale {:?}", f[3 + j]);
        assert!(close(f[6 + j], 2.0, 1e-7), "cross {:?}", f[6 + j]);
    }
}

#[test]
fn optimal18_per_axis_noise_1_1_2sqrt2() {
    let f = factors(&Plan::optimal18(), &PlanBudget::per_axis(1.0));
    for j in 0..3 {
        assert!(close(f[j], 1.0, 1e-7));
        assert!(close(f[3 + j], 1.0, 1e-7));
        assert!(close(f[6 + j], 2.0 * 2f64.sqrt(), 1e-7), "{:?}", f[6 + j]);
    }
}

fn weighted_l1(l: &[f64], w: &[f64]) -> f64 {
    l.iter().zip(w).map(|(a, b)| a.abs() * b).sum()
}

#[test]
fn closed_form_attains_the_lp_and_least_squares_does_not() {
    let plan = Plan::optimal18();
    let closed = LinearEstimator::build(&plan, &plan.directions(), Estimator::Closed).unwrap();
    let ls = LinearEstimator::build(&plan, &plan.directions(), Estimator::LeastSquares).unwrap();
    let ones = vec![1.0; 18];
    let per_axis: Vec<f64> = plan
        .directions()
        .iter()
        .map(|n| n.iter().map(|v| v.abs()).sum())
        .collect();
    let lp1 = plan_bounds(&plan, None, &PlanBudget::scalar(1.0)).unwrap();
    let lpw = plan_bounds(&plan, None, &PlanBudget::per_axis(1.0)).unwrap();
    for p in Param::ALL {
        let c1 = weighted_l1(closed.weights(p), &ones);
        let cw = weighted_l1(closed.weights(p), &per_axis);
        assert!((c1 - lp1.get(p).unwrap()).abs() < 1e-7, "{p:?}");
        assert!((cw - lpw.get(p).unwrap()).abs() < 1e-7, "{p:?}");
    }
    // Least squares (docs/method.md 4.4 column d and g): 1.276 / 1.889 / 2, weighted 1.667 / 2.349 / 2.828.
    let l1 = |p: Param, w: &[f64]| weighted_l1(ls.weights(p), w);
    assert!(
        (l1(Param::Bias1, &ones) - 1.276).abs() < 1e-3,
        "{}",
        l1(Param::Bias1, &ones)
    );
    assert!(
        (l1(Param::Scale1, &ones) - 1.889).abs() < 1e-3,
        "{}",
        l1(Param::Scale1, &ones)
    );
    assert!((l1(Param::Cross12, &ones) - 2.0).abs() < 1e-9);
    assert!(
        (l1(Param::Bias1, &per_axis) - 1.667).abs() < 1e-3,
        "{}",
        l1(Param::Bias1, &per_axis)
    );
    assert!(
        (l1(Param::Scale1, &per_axis) - 2.349).abs() < 1e-3,
        "{}",
        l1(Param::Scale1, &per_axis)
    );
    assert!((l1(Param::Cross12, &per_axis) - 2.828).abs() < 1e-3);
}

#[test]
fn minimax_estimator_coincides_with_the_closed_form() {
    let plan = Plan::optimal18();
    let closed = LinearEstimator::build(&plan, &plan.directions(), Estimator::Closed).unwrap();
    let mm = LinearEstimator::build(&plan, &plan.directions(), Estimator::Minimax).unwrap();
    assert_eq!(mm.kind, Estimator::Minimax);
    let worst = Param::ALL
        .iter()
        .flat_map(|&p| closed.weights(p).iter().zip(mm.weights(p)))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "max |l_minimax - l_closed| = {worst:e}");
}

#[test]
fn other_plans() {
    let twelve = factors(&Plan::twelve(), &PlanBudget::scalar(1.0));
    assert!(
        close(twelve[0], 2f64.sqrt(), 1e-6)
            && close(twelve[3], 3.0, 1e-6)
            && close(twelve[6], 2.0, 1e-6),
        "{twelve:?}"
    );
    let fourteen = factors(&Plan::fourteen(), &PlanBudget::scalar(1.0));
    assert!(
        close(fourteen[0], 1.0, 1e-6)
            && close(fourteen[3], 1.0, 1e-6)
            && close(fourteen[6], 3.0, 1e-6),
        "{fourteen:?}"
    );
    let mut d: Vec<[f64; 3]> = Plan::optimal18().directions();
    d.extend_from_slice(&Plan::fourteen().directions()[6..]);
    let f26 = factors(
        &Plan::from_directions("26", &d).unwrap(),
        &PlanBudget::scalar(1.0),
    );
    assert!(
        close(f26[0], 1.0, 1e-6) && close(f26[3], 1.0, 1e-6) && close(f26[6], 2.0, 1e-6),
        "{f26:?}"
    );
    let six = plan_bounds(&Plan::six(), None, &PlanBudget::scalar(1.0)).unwrap();
    for j in 0..6 {
        assert!(close(six.params[j].bound, 1.0, 1e-6));
    }
    for j in 6..9 {
        assert_eq!(
            six.params[j].bound, None,
            "cross terms of the six-position plan are not identified"
        );
    }
}

#[test]
fn g_error_adds_exactly_its_bound_to_the_scale_errors() {
    let plan = Plan::optimal18();
    let base = plan_bounds(&plan, None, &PlanBudget::per_axis(1e-5)).unwrap();
    let with_g = plan_bounds(&plan, None, &PlanBudget::per_axis(1e-5).g_error(1e-4)).unwrap();
    for p in Param::ALL {
        let added = with_g.get(p).unwrap() - base.get(p).unwrap();
        let want = if matches!(p, Param::Scale1 | Param::Scale2 | Param::Scale3) {
            1e-4
        } else {
            0.0
        };
        assert!((added - want).abs() < 1e-10, "{p:?}: added {added:e}");
    }
}

#[test]
fn certificates_are_worst_cases() {
    // The dual certificate y: |H_s y| ≤ δ̄_s for every s, and y_j equals the bound.
    let plan = Plan::optimal18();
    let b = plan_bounds(&plan, None, &PlanBudget::scalar(1.0)).unwrap();
    let h: Vec<[f64; 9]> = plan
        .directions()
        .iter()
        .map(accalib_core::method::param::regressor_row)
        .collect();
    for pb in &b.params {
        let y = &pb.certificate;
        assert!(
            (y[pb.param.index()] - pb.bound.unwrap()).abs() < 1e-6,
            "{:?}",
            pb.param
        );
        for s in 0..18 {
            let hy: f64 = h[s].iter().zip(y).map(|(a, b)| a * b).sum();
            assert!(hy.abs() <= 1.0 + 1e-6);
        }
        // Sparsity: the thresholded weights have exactly the closed form's support.
        let nonzero = pb.weights.iter().filter(|w| **w != 0.0).count();
        assert!(
            nonzero == 2 || nonzero == 4,
            "{:?}: {nonzero} nonzero weights",
            pb.param
        );
    }
}

#[test]
fn actual_directions_and_per_position_bounds() {
    let plan = Plan::optimal18();
    let dirs: Vec<[f64; 3]> = plan
        .directions()
        .iter()
        .enumerate()
        .map(|(s, n)| {
            let v = nalgebra::Rotation3::new(Vector3::new(0.03 * (s as f64).sin(), 0.02, -0.01))
                * Vector3::from(*n);
            [v.x, v.y, v.z]
        })
        .collect();
    let b = plan_bounds(&plan, Some(&dirs), &PlanBudget::per_axis(1.0)).unwrap();
    assert!(b.get(Param::Bias1).unwrap() > 0.99 && b.get(Param::Bias1).unwrap() < 1.1);
    let per = PlanBudget::new(NoiseBound::PerPosition(vec![2.0; 18]));
    let b2 = plan_bounds(&plan, None, &per).unwrap();
    assert!(close(b2.get(Param::Scale2), 2.0, 1e-6));
}

#[test]
fn bad_budgets_are_specific_errors() {
    let plan = Plan::optimal18();
    for bad in [0.0, -1.0, f64::NAN] {
        let e = plan_bounds(&plan, None, &PlanBudget::per_axis(bad)).unwrap_err();
        assert!(
            matches!(e, Error::InvalidOption { ref option, .. } if option == "noise"),
            "{e}"
        );
        assert!(e.to_string().contains("positive"), "{e}");
    }
    let per = PlanBudget::new(NoiseBound::PerPosition(vec![1.0; 17]));
    assert!(matches!(
        plan_bounds(&plan, None, &per),
        Err(Error::CountMismatch {
            expected: 18,
            found: 17,
            ..
        })
    ));
    let per = PlanBudget::new(NoiseBound::PerPosition(vec![]));
    assert!(plan_bounds(&plan, None, &per).is_err());
}

#[test]
fn a_parameter_the_plan_cannot_identify_is_an_error() {
    use accalib_core::guarantee::plan_bounds::param_bound;
    let e = param_bound(
        &Plan::six(),
        None,
        &PlanBudget::per_axis(1e-5),
        Param::Cross13,
    )
    .unwrap_err();
    assert!(
        matches!(&e, Error::NotIdentifiable { parameters, .. } if parameters == &["skew_13"]),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("plan `six` (rank 6) cannot determine it"),
        "{e}"
    );
    let ok = param_bound(
        &Plan::optimal18(),
        None,
        &PlanBudget::per_axis(1e-5),
        Param::Cross13,
    )
    .unwrap();
    assert!((ok.bound.unwrap() - 2.0 * 2f64.sqrt() * 1e-5).abs() < 1e-11);
}

/// Differing per-axis bounds: position s gets Σ_k |n_sk| δ̄_k (docs/method.md 4.1); equal ones
/// are the per-axis budget itself. The factors relative to a reference level are the bounds
/// divided by it.
#[test]
fn per_axis_values_make_per_position_bounds() {
    let plan = Plan::optimal18();
    assert_eq!(
        PlanBudget::per_axis_values(&plan, [2e-5; 3]),
        PlanBudget::per_axis(2e-5)
    );
    let b = PlanBudget::per_axis_values(&plan, [1e-5, 2e-5, 4e-5]);
    let accalib_core::NoiseBound::PerPosition(d) = &b.noise else {
        panic!("expected per-position bounds, got {:?}", b.noise);
    };
    assert_eq!(d.len(), 18);
    assert!((d[0] - 1e-5).abs() < 1e-20 && (d[5] - 4e-5).abs() < 1e-20);
    // Position 7 is (1, 1, 0)/√2.
    assert!((d[6] - 3e-5 * std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-18);
    let bounds = plan_bounds(&plan, None, &b).unwrap();
    assert!(bounds.factors().is_none());
    let f = bounds.factors_relative_to(4e-5);
    for (j, p) in bounds.params.iter().enumerate() {
        assert_eq!(f[j], p.bound.map(|v| v / 4e-5));
    }
    // Bias 3 is measured on axis 3, the noisiest: its factor is exactly 1 (the LP value).
    assert!((f[2].unwrap() - 1.0).abs() < 1e-6, "{:?}", f[2]);
}
