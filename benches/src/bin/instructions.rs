//! Runs one bench case N times, for instruction counts that do not depend on the machine's
//! load: `valgrind --tool=callgrind target/release/instructions CASE N`, once with N = 1 and
//! once with N = 201; the difference over 200 is the cost of one call (set-up excluded).
//! The cases are those of `benches/calibrate.rs` of the same name (docs/method.md 8).
//!
//! Usage: `instructions CASE [N]`, CASE one of `calibrate`, `paper2`, `estimator`,
//! `guaranteed`, `from-data`, `samples-given`, `samples-from-data`, and `python18` (`python6`): what
//! `accalib.calibrate(samples, positions=..., plan=plan18, g=g)` does in the core for 18
//! (6) positions × 100 samples (the averaging with its noise statistics, then the calibration
//! without a budget; issue 21).

use accalib_core::method::estimate::{Estimator, LinearEstimator};
use accalib_core::{
    BudgetSpec, CalibrateRequest, IterationOptions, Noise, Plan, PriorBudget, Simulation,
    calibrate, iterate, simulate,
};
use std::hint::black_box;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(case) = args.first() else {
        eprintln!(
            "usage: instructions CASE [N]  (CASE: calibrate, paper2, estimator, guaranteed, from-data, samples-given, samples-from-data, python18, python6)"
        );
        return ExitCode::from(2);
    };
    let n: usize = match args.get(1).map(|s| s.parse()) {
        None => 1,
        Some(Ok(n)) => n,
        Some(Err(_)) => {
            eprintln!("N must be a whole number of runs, got `{}`", args[1]);
            return ExitCode::from(2);
        }
    };
    let sim = Simulation::rough_stand(Plan::optimal18(), 1).noise(Noise::Uniform { bound: 1e-5 });
    let data = simulate(&sim).expect("the bench's simulation");
    let sampled = simulate(&sim.clone().samples(100)).expect("the bench's simulation");
    let raw = sampled.samples;
    let samples = sampled.observations;
    let given = CalibrateRequest::default().budget(Some(PriorBudget::paper().noise(1.1e-5)));
    let from_data = CalibrateRequest::default().budget(Some(BudgetSpec::from_data()));
    let opts = IterationOptions::default();
    let paper = IterationOptions::fixed_iterations(2);
    let plan = Plan::optimal18();
    let six = Plan::six();
    let raw6 = simulate(
        &Simulation::rough_stand(Plan::six(), 1)
            .noise(Noise::Uniform { bound: 1e-5 })
            .samples(100),
    )
    .expect("the bench's simulation")
    .samples;
    let dirs = data.observations.directions();
    for _ in 0..n {
        match case.as_str() {
            "calibrate" => drop(black_box(iterate(black_box(&data.observations), &opts))),
            "paper2" => drop(black_box(iterate(black_box(&data.observations), &paper))),
            "estimator" => drop(black_box(LinearEstimator::build(
                black_box(&plan),
                &dirs,
                Estimator::Closed,
            ))),
            "guaranteed" => drop(black_box(calibrate(black_box(&data.observations), &given))),
            "from-data" => drop(black_box(calibrate(
                black_box(&data.observations),
                &from_data,
            ))),
            "samples-given" => drop(black_box(calibrate(black_box(&samples), &given))),
            "samples-from-data" => drop(black_box(calibrate(black_box(&samples), &from_data))),
            "python18" => {
                let obs = accalib_core::Observations::from_samples(&plan, black_box(&raw), 9.81)
                    .expect("the bench's samples");
                drop(black_box(calibrate(&obs, &CalibrateRequest::default())))
            }
            "python6" => {
                let obs = accalib_core::Observations::from_samples(&six, black_box(&raw6), 9.81)
                    .expect("the bench's samples");
                drop(black_box(calibrate(&obs, &CalibrateRequest::default())))
            }
            other => {
                eprintln!("unknown case `{other}`");
                return ExitCode::from(2);
            }
        }
    }
    ExitCode::SUCCESS
}
