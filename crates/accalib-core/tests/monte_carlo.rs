//! docs/method.md 6.2: Monte Carlo over 500 random blocks per scenario.

mod common;

use accalib_core::{IterationOptions, MatrixUpdate, Noise, Plan, Simulation, iterate, simulate};
use common::{errors_at, errors_physical, f3, max3};

const BLOCKS: u64 = 500;

fn run(
    sim_for: impl Fn(u64) -> Simulation,
    options: &IterationOptions,
) -> ([f64; 3], [f64; 3], [f64; 3], [f64; 3]) {
    let mut it1 = [0.0; 3];
    let mut it2 = [0.0; 3];
    let mut it2_phys = [0.0; 3];
    let mut last = [0.0; 3];
    for seed in 0..BLOCKS {
        let data = simulate(&sim_for(seed)).unwrap();
        let cal = iterate(&data.observations, options).unwrap();
        it1 = max3(it1, errors_at(&cal, 1, &data.truth));
        it2 = max3(it2, errors_at(&cal, 2, &data.truth));
        it2_phys = max3(
            it2_phys,
            errors_physical(&cal.iterations[1].parameters, &data.truth),
        );
        last = max3(last, errors_at(&cal, cal.iterations.len(), &data.truth));
    }
    (it1, it2, it2_phys, last)
}

fn scenario_a(seed: u64) -> Simulation {
    Simulation::rough_stand(Plan::optimal18(), seed)
}

#[test]
fn scenario_a_paper_style_two_iterations() {
    let opts = IterationOptions::fixed_iterations(2).update(MatrixUpdate::Lyapunov);
    let (it1, it2, it2_phys, _) = run(scenario_a, &opts);
    eprintln!(
        "scenario A (Lyapunov, paper-style): it1 {} it2 {} it2 physical k {}",
        f3(it1),
        f3(it2),
        f3(it2_phys)
    );
    // Iteration 1: of order 1e-3 (docs/method.md 6.2: 1.08e-3, 1.32e-3, 1.74e-3).
    for (v, name) in it1.iter().zip(["bias", "k", "phi"]) {
        assert!(
            *v > 3e-4 && *v < 3e-3,
            "iteration 1 {name} max {v:e} not of order 1e-3"
        );
    }
    // Iteration 2: below 1.5e-4 everywhere (physical k, with the g' term), k without g' term below 1e-4.
    assert!(it2_phys.iter().all(|&v| v < 1.5e-4), "{it2_phys:?}");
    assert!(it2[1] < 1e-4, "k without the g' term {:e}", it2[1]);
    assert!(it2[0] < 1e-4 && it2[2] < 1e-4, "{it2:?}");
}

#[test]
fn scenario_a_geometric_mean_to_convergence() {
    let (it1, it2, it2_phys, last) = run(scenario_a, &IterationOptions::default());
    eprintln!(
        "scenario A (geometric mean): it1 {} it2 {} it2 phys {} final {}",
        f3(it1),
        f3(it2),
        f3(it2_phys),
        f3(last)
    );
    assert!(it1.iter().all(|&v| v > 3e-4 && v < 3e-3), "{it1:?}");
    assert!(it2_phys.iter().all(|&v| v < 1.5e-4), "{it2_phys:?}");
    assert!(it2[1] < 1e-4, "{it2:?}");
    // Noise-free, iterated to convergence: exact up to rounding.
    assert!(last.iter().all(|&v| v < 1e-9), "{last:?}");
}

#[test]
fn scenario_d_off_plan_known_directions() {
    let sim = |seed| {
        Simulation::rough_stand(Plan::optimal18(), 10_000 + seed)
            .off_plan(5f64.to_radians())
            .noise(Noise::Uniform { bound: 1e-5 })
    };
    let (it1, it2, it2_phys, last) = run(sim, &IterationOptions::default());
    eprintln!(
        "scenario D: it1 {} it2 {} it2 phys {} final {}",
        f3(it1),
        f3(it2),
        f3(it2_phys),
        f3(last)
    );
    assert!(it1.iter().all(|&v| v > 3e-4 && v < 4e-3), "{it1:?}");
    assert!(it2_phys.iter().all(|&v| v < 1.5e-4), "{it2_phys:?}");
    assert!(it2[1] < 1e-4, "{it2:?}");
}

#[test]
fn scenario_c_noise_limited() {
    let sim = |seed| {
        Simulation::rough_stand(Plan::optimal18(), 20_000 + seed)
            .noise(Noise::Uniform { bound: 1e-4 })
    };
    let (_, it2, _, last) = run(sim, &IterationOptions::default());
    eprintln!("scenario C: it2 {} final {}", f3(it2), f3(last));
    // Noise floor δ̄, δ̄, 2√2 δ̄ (docs/method.md 6.3) plus the small systematic remainder.
    assert!(
        last[0] < 1e-4 + 2e-5 && last[1] < 1e-4 + 2e-5 && last[2] < 2.0 * 2f64.sqrt() * 1e-4 + 2e-5,
        "{last:?}"
    );
}

#[test]
fn the_18_position_plan_is_insensitive_to_pendulosity() {
    // docs/method.md 7.1: χ adds χ g n_i² n_b(i) to z, odd in n; the estimates of (3.1) cancel
    // it (the closed form; least squares, which uses the 45° positions for the biases too,
    // does not: docs/method.md 4.15).
    use accalib_core::simulate::{Block, Rng};
    let mut worst_with = [0.0f64; 3];
    let mut worst_without = [0.0f64; 3];
    for seed in 0..100u64 {
        let mut rng = Rng::new(seed);
        let block = Block::random(&mut rng, 2e-2, 2e-2, 9.81);
        let with = Block {
            pendulosity: [2e-3, -2e-3, 1.5e-3],
            ..block
        };
        for (b, worst) in [(with, &mut worst_with), (block, &mut worst_without)] {
            let sim = Simulation::new(Plan::optimal18(), seed).block(Some(b));
            let data = simulate(&sim).unwrap();
            let closed = IterationOptions::default().estimator(accalib_core::Estimator::Closed);
            let cal = iterate(&data.observations, &closed).unwrap();
            *worst = max3(*worst, common::errors(&cal.parameters, &data.truth));
        }
    }
    eprintln!(
        "pendulosity 2e-3: errors {} (without: {})",
        f3(worst_with),
        f3(worst_without)
    );
    assert!(worst_with.iter().all(|&v| v < 1e-5), "{worst_with:?}");
}
