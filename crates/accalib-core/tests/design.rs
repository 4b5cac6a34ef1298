//! Plans designed for a stand (docs/method.md 11; issue 22): the sphere reproduces the optimal
//! 18-position plan and beats the twelve; on a 60° tilt cone, a ±90° gimbal in 15° steps and a
//! cube on a bench the designs beat random plans from the same set with their gap to the lower
//! bound stated; simulated calibrations on designed plans stay inside the designed bound; the
//! plan file reads back; bad `SPEC`s are refused with what to do.
//!
//! The figures of docs/method.md 11.7 and benches/RESULTS.md (10,000 random plans per stand and
//! N, 30 simulated calibrations per design) are the `#[ignore]`d test:
//! `cargo test --release -p accalib-core --test design -- --ignored --nocapture`.

use accalib_core::design::{DesignOptions, Objective, Reachable, design_plan};
use accalib_core::method::estimate::Estimator;
use accalib_core::simulate::Rng;
use accalib_core::{
    CalibrateRequest, Error, IterationOptions, Noise, Plan, PlanBudget, Simulation, calibrate,
    plan_bounds, simulate,
};

/// The worst guaranteed noise factor of a plan as `accalib bound` prints it (per-axis noise).
fn worst_factor(plan: &Plan) -> f64 {
    let b = plan_bounds(plan, None, &PlanBudget::per_axis(1.0)).unwrap();
    b.params
        .iter()
        .map(|p| p.bound.unwrap_or(f64::INFINITY))
        .fold(0.0, f64::max)
}

fn design(spec: &str, n: usize) -> accalib_core::Design {
    design_plan(
        &Reachable::parse(spec).unwrap(),
        n,
        &DesignOptions::default(),
    )
    .unwrap()
}

/// The best worst factor of `count` random plans of n distinct candidates of the set.
fn best_random(spec: &str, n: usize, count: usize, seed: u64) -> f64 {
    let cands = Reachable::parse(spec).unwrap().candidates().unwrap();
    let mut rng = Rng::new(seed);
    let mut best = f64::INFINITY;
    for _ in 0..count {
        let mut idx: Vec<usize> = (0..cands.len()).collect();
        for k in 0..n {
            let j = k + (rng.next_u64() % (cands.len() - k) as u64) as usize;
            idx.swap(k, j);
        }
        let d: Vec<[f64; 3]> = idx[..n].iter().map(|&i| cands[i].direction).collect();
        let plan = Plan::from_directions("random", &d).unwrap();
        if plan.identifiable().iter().all(|&b| b) {
            best = best.min(worst_factor(&plan));
        }
    }
    best
}

/// Simulated calibrations of a designed plan: a small block, an exact stand, uniform noise of
/// δ per axis; every error within δ × the designed bound (first-order mapping of
/// docs/method.md 4.1: bias = g' Δ̃, scale error = x_ii, skew = Δ_ij). Returns the largest
/// error / bound.
fn simulated_within_bound(d: &accalib_core::Design, seeds: u64) -> f64 {
    let plan = d.plan().unwrap();
    let noise = 1e-4;
    let mut worst: f64 = 0.0;
    for seed in 0..seeds {
        let sim = Simulation::new(plan.clone(), 1000 + seed)
            .block_bound(1e-3)
            .bias_bound(1e-3)
            .noise(Noise::Uniform { bound: noise })
            .samples(4);
        let data = simulate(&sim).unwrap();
        let request = CalibrateRequest::default()
            .options(IterationOptions::default().estimator(Estimator::Minimax));
        let cal = calibrate(&data.observations, &request).unwrap();
        for i in 0..3 {
            let eb = (cal.parameters.bias[i] - data.truth.bias[i]).abs() / cal.g;
            let ek = (cal.parameters.scale_error[i] - data.truth.scale_error[i]).abs();
            let ephi = (cal.parameters.skew_rad[i].unwrap() - data.truth.skew_rad[i]).abs();
            for (e, b) in [
                (eb, d.bounds[i]),
                (ek, d.bounds[3 + i]),
                (ephi, d.bounds[6 + i]),
            ] {
                let r = e / (b * noise);
                assert!(
                    r <= 1.0,
                    "{} seed {seed}: error {e:e} beyond the designed bound {:e}",
                    d.reachable,
                    b * noise
                );
                worst = worst.max(r);
            }
        }
    }
    worst
}

#[test]
fn the_sphere_gives_the_optimal_18_position_plan() {
    let d = design("sphere", 18);
    let optimal = worst_factor(&Plan::optimal18());
    assert!((optimal - 2.0 * 2f64.sqrt()).abs() < 1e-7, "{optimal}");
    assert!((d.value - optimal).abs() < 1e-7, "{} vs {optimal}", d.value);
    // The plan file's plan evaluated by `plan_bounds` gives the designed bound.
    assert!((worst_factor(&d.plan().unwrap()) - d.value).abs() < 1e-7);
    assert!(d.gap < 1e-7, "{}", d.gap);
    assert_eq!(d.best_named.as_deref(), Some("optimal18"));
    // Every parameter at its floor over the sphere: 1, 1, 2√2.
    for j in 0..6 {
        assert!((d.bounds[j] - 1.0).abs() < 1e-7, "{:?}", d.bounds);
    }
    // The D-optimal plan from the same candidates is worse in the guaranteed sense.
    assert!(
        d.d_optimal.value.unwrap() > d.value * 1.2,
        "{:?}",
        d.d_optimal.value
    );
}

/// Release only (a few seconds there, minutes unoptimised): the `--ignored` run.
#[test]
#[ignore]
fn the_sphere_with_12_positions_beats_the_twelve_plan() {
    let d = design("sphere", 12);
    let twelve = worst_factor(&Plan::twelve());
    assert!((twelve - 3.0 * 2f64.sqrt()).abs() < 1e-6, "{twelve}");
    assert!(d.value <= twelve + 1e-9, "{} vs {twelve}", d.value);
    assert!((worst_factor(&d.plan().unwrap()) - d.value).abs() < 1e-7);
    assert!(d.lower_bound.value <= d.value);
    assert_eq!(d.positions.len(), 12);
    assert_eq!(d.distinct, 12);
}

/// Release only: the `--ignored` run.
#[test]
#[ignore]
fn the_cube_on_a_bench_with_12_positions_is_proven_optimal() {
    let d = design("cube-bench", 12);
    // Three faces and nine edges (three per plane): 4√2 − 2 for the skews, optimal.
    assert!(
        (d.value - (4.0 * 2f64.sqrt() - 2.0)).abs() < 1e-6,
        "{}",
        d.value
    );
    assert_eq!(d.gap, 0.0);
    assert!(
        d.lower_bound.method.contains("optimal"),
        "{}",
        d.lower_bound.method
    );
    assert!(d.value <= best_random("cube-bench", 12, 100, 7) + 1e-9);
    assert!(d.value < worst_factor(&Plan::twelve()));
    assert!(
        d.positions[0].instruction.starts_with("on the bench on "),
        "{}",
        d.positions[0].instruction
    );
}

/// Release only: the `--ignored` run.
#[test]
#[ignore]
fn restricted_stands_reach_the_bound_of_all_their_orientations() {
    for (spec, floor) in [("cone:60", 66.73), ("gimbal:90,15", 10.46)] {
        let d = design(spec, 12);
        assert!((d.value - floor).abs() < 0.01, "{spec}: {}", d.value);
        // The lower bound is the LP over every candidate, reached: the design is optimal.
        assert!(d.gap < 1e-6, "{spec}: gap {}", d.gap);
        assert!(d.value <= best_random(spec, 12, 100, 11) + 1e-9, "{spec}");
        assert!(d.best_named.is_none(), "{spec}: {:?}", d.best_named);
    }
    let g = design("gimbal:90,15", 12);
    assert!(
        g.positions[0].instruction.starts_with("gimbal outer α = "),
        "{}",
        g.positions[0].instruction
    );
}

/// Release only: the `--ignored` run.
#[test]
#[ignore]
fn simulated_calibrations_stay_inside_the_designed_bound() {
    for d in [design("cube-bench", 12), design("cube-bench", 9)] {
        let r = simulated_within_bound(&d, 10);
        assert!(r > 0.0 && r <= 1.0, "{}: {r}", d.reachable);
    }
}

#[test]
fn the_plan_file_reads_back_with_its_bound() {
    // A turntable with 45° steps and three mountings reaches the 18 positions of the cube.
    let d = design("turntable:45", 16);
    assert_eq!(d.candidates, 18);
    // Removing two of the 18 leaves one cross term with three of its four 45° positions.
    assert!(d.gap < 1e-7, "{} ({})", d.gap, d.lower_bound.method);
    assert!(d.value <= worst_factor(&Plan::twelve()) + 1e-9);
    assert_eq!(d.best_named.as_deref(), Some("twelve"));
    let text = d.plan_file_text();
    assert!(text.starts_with("# accalib design: 16 positions"), "{text}");
    assert!(text.contains("# designed bound: "), "{text}");
    assert!(text.contains("table at "), "{text}");
    let dir = std::env::temp_dir().join(format!("accalib-design-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("turntable.csv");
    d.write_plan_file(&path).unwrap();
    let plan = accalib_core::io::read_plan(path.to_str().unwrap()).unwrap();
    assert_eq!(plan.len(), 16);
    for (p, q) in plan.directions().iter().zip(&d.positions) {
        for k in 0..3 {
            assert!((p[k] - q.direction[k]).abs() < 1e-11);
        }
    }
    assert!((worst_factor(&plan) - d.value).abs() < 1e-7);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Release only: the `--ignored` run.
#[test]
#[ignore]
fn the_objective_can_be_a_weighted_sum_or_the_corrected_force() {
    let worst = design("cube-bench", 12);
    let sum = design_plan(
        &Reachable::parse("cube-bench").unwrap(),
        12,
        &DesignOptions::default().objective(Objective::parse("sum").unwrap()),
    )
    .unwrap();
    let sum_of = |b: &[f64; 9]| b.iter().sum::<f64>();
    assert!(sum_of(&sum.bounds) <= sum_of(&worst.bounds) + 1e-9);
    assert!((sum.value - sum_of(&sum.bounds)).abs() < 1e-9);
    assert!(sum.lower_bound.value <= sum.value);
    let force = design_plan(
        &Reachable::parse("cube-bench").unwrap(),
        12,
        &DesignOptions::default().objective(Objective::Force),
    )
    .unwrap();
    // The corrected force at least as good as the bias alone and no better than the lower
    // bound allows.
    assert!(force.value >= force.lower_bound.value - 1e-9);
    assert!(force.lower_bound.value > 0.0);
    // The force bound of the worst-parameter design, for the same candidates: every candidate
    // of that plan as the reachable set, so the plan is those candidates.
    let plan_dirs: Vec<[f64; 3]> = worst.positions.iter().map(|p| p.direction).collect();
    let of_worst = design_plan(
        &Reachable::Directions {
            name: "worst".into(),
            directions: plan_dirs,
        },
        12,
        &DesignOptions::default().objective(Objective::Force),
    )
    .unwrap();
    assert!(
        force.value <= of_worst.value * (1.0 + 1e-6),
        "{} vs {}",
        force.value,
        of_worst.value
    );
}

/// Release only: the `--ignored` run.
#[test]
#[ignore]
fn a_stand_error_budget_raises_the_weights_and_the_bound() {
    let spec = Reachable::parse("cube-bench").unwrap();
    let exact = design_plan(&spec, 12, &DesignOptions::default()).unwrap();
    let rough = design_plan(
        &spec,
        12,
        &DesignOptions::default()
            .noise(1e-4.into())
            .stand_error(0.02),
    )
    .unwrap();
    // ν̄ √3 (b + 2a‖n‖₁) with a = b = 0.02 is 6.9e-4 at a face: more than the noise.
    let w = DesignOptions::default()
        .noise(1e-4.into())
        .stand_error(0.02)
        .position_weight(&[1.0, 0.0, 0.0]);
    assert!(
        (w - (1e-4 + 3f64.sqrt() * 0.02 * 0.06)).abs() < 1e-15,
        "{w}"
    );
    assert!(rough.value > 5.0 * 1e-4 * exact.value, "{}", rough.value);
}

#[test]
fn nine_positions_are_bounded_by_the_inverse_as_by_the_lp() {
    // Nine positions: Hᵀl = e_j has one solution, the bound is Σ δ̄_s |l_s| without an LP; the
    // same as `plan_bounds`, per axis and scalar.
    // Nine directions spread over the sphere (a Fibonacci lattice): no special structure.
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let dirs: Vec<[f64; 3]> = (0..9)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / 9.0;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            [r * phi.cos(), r * phi.sin(), z]
        })
        .collect();
    let plan = Plan::from_directions("nine", &dirs).unwrap();
    for scalar in [false, true] {
        let d = design_plan(
            &Reachable::Directions {
                name: "nine".into(),
                directions: dirs.clone(),
            },
            9,
            &DesignOptions::default().scalar_noise(scalar),
        )
        .unwrap();
        let budget = if scalar {
            PlanBudget::scalar(1.0)
        } else {
            PlanBudget::per_axis(1.0)
        };
        let b = plan_bounds(&plan, None, &budget).unwrap();
        for (j, p) in b.params.iter().enumerate() {
            let lp = p.bound.unwrap();
            assert!(
                (d.bounds[j] - lp).abs() <= 1e-7 * lp,
                "{j}: {} vs {lp}",
                d.bounds[j]
            );
        }
    }
}

#[test]
fn bad_specs_and_options_are_refused_with_what_to_do() {
    let msg = |e: Error| e.to_string();
    let e = Reachable::parse("gimbal:90").unwrap_err();
    assert!(matches!(e, Error::InvalidOption { ref option, .. } if option == "reachable"));
    assert!(msg(e).contains("expected `gimbal:LIMIT_DEG,STEP_DEG`, got 1 value(s)"));
    assert!(
        msg(Reachable::parse("cone:200").unwrap_err())
            .contains("the cone angle must be more than 0° and at most 180°, got 200°")
    );
    assert!(
        msg(Reachable::parse("sphere:x").unwrap_err()).contains("the step `x` is not a number")
    );
    assert!(msg(Reachable::parse("turntable:").unwrap_err()).contains("an empty value"));
    assert!(msg(Reachable::parse("turntable:30,p1,p1").unwrap_err()).contains("listed twice"));
    let unknown = msg(Reachable::parse("helix:3").unwrap_err());
    assert!(
        unknown.contains("unknown reachable set `helix`"),
        "{unknown}"
    );
    assert!(unknown.contains("gimbal:LIMIT_DEG,STEP_DEG"), "{unknown}");
    // One axis of a turntable cannot identify the cross terms of the other two axes.
    let e = design_plan(
        &Reachable::parse("turntable:15,p1").unwrap(),
        12,
        &DesignOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::NotIdentifiable { .. }), "{e}");
    assert!(msg(e).contains("no plan from `turntable:15,p1`"));
    let e = design_plan(&Reachable::CubeBench, 8, &DesignOptions::default()).unwrap_err();
    assert!(msg(e).contains("at least 9 positions"));
    let e = design_plan(
        &Reachable::CubeBench,
        12,
        &DesignOptions::default().noise([1.0, 0.0, 1.0].into()),
    )
    .unwrap_err();
    assert!(msg(e).contains("the noise bound of axis 2 must be a positive number"));
    let e = Objective::parse("weighted:1,2").unwrap_err();
    assert!(msg(e).contains("give nine weights"));
    let e = Objective::parse("median").unwrap_err();
    assert!(msg(e).contains("unknown objective `median`"));
    let e = Objective::parse("weighted:0,0,0,0,0,0,0,0,0").unwrap_err();
    assert!(msg(e).contains("not all zero"));
}

/// The figures of docs/method.md 11.7 and benches/RESULTS.md.
#[test]
#[ignore]
fn figures_against_random_plans() {
    println!(
        "| stand | N | designed | lower bound | gap | best of 10,000 random | D-optimal | best named | simulated (max error / bound) |"
    );
    for spec in ["cone:60", "gimbal:90,15", "cube-bench", "sphere"] {
        for n in [9, 12, 18] {
            let t = std::time::Instant::now();
            let d = design(spec, n);
            let took = t.elapsed();
            let random = best_random(spec, n, 10_000, 1);
            assert!(
                d.value <= random + 1e-9,
                "{spec} {n}: {} vs {random}",
                d.value
            );
            if n >= 12 && spec != "sphere" {
                assert!(d.gap < 0.25, "{spec} {n}: gap {}", d.gap);
            }
            let sim = simulated_within_bound(&d, 30);
            println!(
                "| {spec} | {n} | {:.4} | {:.4} ({}) | {:.1} % | {random:.4} | {} | {} | {sim:.3} | {took:.2?}",
                d.value,
                d.lower_bound.value,
                d.lower_bound.method,
                100.0 * d.gap,
                d.d_optimal.value.map_or("-".into(), |v| format!("{v:.4}")),
                d.best_named.clone().unwrap_or("-".into()),
            );
        }
    }
}

/// docs/method.md 11.5: the design for a rough stand. With per-axis noise 1e-4 and a stand
/// error ν̄ (a = b = 0.02), the bound of the plan designed for ν̄ against the plan designed for
/// an exact stand, both evaluated under ν̄, and how many positions the two share.
#[test]
#[ignore]
fn figures_stand_error_budget() {
    println!(
        "| stand | N | ν̄ (rad) | designed for ν̄ | exact-stand design under ν̄ | positions shared |"
    );
    for (spec, n) in [("cube-bench", 12), ("gimbal:90,15", 12), ("cone:60", 12)] {
        let r = Reachable::parse(spec).unwrap();
        let exact = design_plan(&r, n, &DesignOptions::default().noise(1e-4.into())).unwrap();
        let mut last = 0.0;
        for nu in [0.0, 0.001, 0.005, 0.02, 0.05] {
            let options = DesignOptions::default().noise(1e-4.into()).stand_error(nu);
            let d = design_plan(&r, n, &options).unwrap();
            let dirs: Vec<[f64; 3]> = exact.positions.iter().map(|p| p.direction).collect();
            let old = design_plan(
                &Reachable::Directions {
                    name: "exact".into(),
                    directions: dirs,
                },
                n,
                &options,
            )
            .unwrap();
            assert!(d.value <= old.value * (1.0 + 1e-9), "{spec} {nu}");
            assert!(d.value >= last, "{spec} {nu}: the bound grows with ν̄");
            last = d.value;
            let shared = d
                .positions
                .iter()
                .filter(|p| {
                    exact
                        .positions
                        .iter()
                        .any(|q| (0..3).all(|k| (p.direction[k] - q.direction[k]).abs() < 1e-9))
                })
                .count();
            println!(
                "| {spec} | {n} | {nu} | {:.3e} | {:.3e} | {shared} of {n} |",
                d.value, old.value
            );
        }
    }
}
