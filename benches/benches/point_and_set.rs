//! The point estimate and the guaranteed set are two things (docs/method.md 4.14, issue 18):
//! their costs per calibration, side by side in one run, on the optimal 18-position plan (rough
//! stand, 100 samples per position) and on a 40-pose plan whose directions come from the data
//! (as `--plan auto` calibrates a hand-held session: the directions refined at every iteration).
//!
//! For each: the default point estimate alone (regularised least squares: least squares to its
//! fixed point, the model error by Paule–Mandel, the barely determined cross terms held),
//! plain least squares alone and the paper's closed form or the minimax estimator alone (no
//! budget, so no LP), and the whole calibration with the guaranteed set (the budget from the
//! data, the bounding estimator's LPs, the bound at the estimate and at the bounding
//! estimator's fixed point, the consistency check). The difference between the last and the
//! first is the cost of the guaranteed set; between the first and plain least squares, the
//! cost of the default's choice.
//!
//! `cargo bench -p accalib-benches --bench point_and_set`

use accalib_core::simulate::Rng;
use accalib_core::{
    BudgetSpec, CalibrateRequest, Estimator, Noise, Observations, Plan, Simulation, calibrate,
    simulate,
};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

/// 40 directions as a hand-held session gives them: random over the sphere.
fn hand_held_plan(n: usize) -> Plan {
    let mut rng = Rng::new(40);
    let dirs: Vec<[f64; 3]> = (0..n)
        .map(|_| {
            let v = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            [v.x, v.y, v.z]
        })
        .collect();
    Plan::from_directions("hand-held40", &dirs).expect("random unit directions")
}

fn session(plan: Plan, seed: u64) -> Observations {
    let sim = Simulation::rough_stand(plan, seed)
        .noise(Noise::Gaussian { sigma: 1e-4 })
        .samples(100);
    simulate(&sim).expect("simulated session").observations
}

fn request(estimator: Estimator, refine: bool, budget: bool) -> CalibrateRequest {
    let mut r = CalibrateRequest::default();
    r.options.estimator = estimator;
    r.options.refine_directions = refine;
    r.budget(budget.then(BudgetSpec::from_data))
}

fn group(c: &mut Criterion, name: &str, obs: &Observations, refine: bool, linear: Estimator) {
    let cases = [
        (
            "estimate_regularised_default",
            request(Estimator::default(), refine, false),
        ),
        (
            "estimate_least_squares",
            request(Estimator::LeastSquares, refine, false),
        ),
        (
            if linear == Estimator::Closed {
                "estimate_closed_form"
            } else {
                "estimate_minimax"
            },
            request(linear, refine, false),
        ),
        (
            "estimate_and_guaranteed_set_budget_from_data",
            request(Estimator::default(), refine, true),
        ),
    ];
    let mut g = c.benchmark_group(format!("point_and_set/{name}"));
    for (label, req) in &cases {
        // Every case must succeed on this session (a bench of an error path measures nothing).
        let cal = calibrate(obs, req).expect("the session calibrates");
        if req.budget.is_some() {
            assert!(
                cal.guaranteed.is_some(),
                "{name}: no guarantee: {}",
                cal.verdict()
            );
        }
        g.bench_function(*label, |b| {
            b.iter(|| calibrate(black_box(obs), black_box(req)).unwrap())
        });
    }
    g.finish();
}

fn benches(c: &mut Criterion) {
    let obs18 = session(Plan::optimal18(), 1);
    group(c, "optimal18_x100", &obs18, false, Estimator::Closed);
    let obs40 = session(hand_held_plan(40), 2);
    group(c, "auto40_x100", &obs40, true, Estimator::Minimax);
}

criterion_group! {
    name = all;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(all);
