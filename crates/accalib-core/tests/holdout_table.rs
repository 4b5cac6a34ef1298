//! The accuracy of the point estimators on poses the calibration did not see (docs/method.md
//! 4.15): simulated sessions built like the real ones of the project's hold-out table
//! (hand-held and hand-placed consumer and industrial MEMS, poses that never tilt two axes
//! together, non-linear sensor terms, hysteresis and settling creep), each calibrated from one
//! recording and scored on another recording of the same block (RMS of |f|/g' − 1 over its
//! poses, the figure of `../shared/tools/holdout.py`), and the Xsens session of
//! `tests/data/real` split 60/40.
//!
//! The table is printed with `cargo test --release -p accalib-core --test holdout_table --
//! --ignored --nocapture`; the assertions of the acceptance (the default never worse
//! than a plain least-squares fit of the same windows, and within 1.1× the fit with the barely
//! determined parameter held at its true value) run in the normal suite on a few seeds.

use accalib_core::recording::{RawUnits, RecordingSource, SegmentOptions, calibrate_recording};
use accalib_core::simulate::{Adc, Block, Rng, SessionOptions, simulate_session};
use accalib_core::{
    BudgetSpec, CalibrateRequest, Calibration, Estimator, IterationOptions, Noise, Plan,
    PlanChoice, Simulation,
};
use nalgebra::{Matrix3, Vector3};

/// One kind of session.
#[derive(Debug, Clone)]
struct Scenario {
    name: &'static str,
    /// Per-sample noise (g).
    noise: f64,
    /// Non-linear K2 per axis (g per g²), drawn in ±this.
    quadratic: f64,
    hysteresis: f64,
    creep: f64,
    /// Poses of the calibration session and of the hold-out session.
    poses: usize,
    holdout_poses: usize,
    /// The calibration poses never tilt axes 1 and 2 together.
    no_12_tilt: bool,
    /// ADC counts per g (None: physical units).
    counts_per_g: Option<f64>,
    dwell_s: f64,
    /// Block error bound a (matrix entries) and bias bound b.
    a: f64,
    b: f64,
}

const SCENARIOS: [Scenario; 7] = [
    Scenario {
        name: "Xsens-like, 23 hand-held poses, counts",
        noise: 1e-3,
        quadratic: 3e-4,
        hysteresis: 1e-4,
        creep: 3e-4,
        poses: 23,
        holdout_poses: 15,
        no_12_tilt: false,
        counts_per_g: Some(4000.0),
        dwell_s: 5.0,
        a: 2e-2,
        b: 2e-2,
    },
    Scenario {
        name: "ADXL355-like, hand-held, low noise",
        noise: 2e-4,
        quadratic: 2e-4,
        hysteresis: 5e-5,
        creep: 2e-4,
        poses: 20,
        holdout_poses: 20,
        no_12_tilt: false,
        counts_per_g: None,
        dwell_s: 4.0,
        a: 5e-3,
        b: 5e-3,
    },
    Scenario {
        name: "BMI160-like, hand-held, non-linear 1e-3",
        noise: 2e-3,
        quadratic: 1e-3,
        hysteresis: 1e-3,
        creep: 1e-3,
        poses: 20,
        holdout_poses: 20,
        no_12_tilt: false,
        counts_per_g: None,
        dwell_s: 4.0,
        a: 2e-2,
        b: 3e-2,
    },
    Scenario {
        name: "MPU-9250-like, hand-placed, counts",
        noise: 3e-3,
        quadratic: 5e-4,
        hysteresis: 3e-4,
        creep: 5e-4,
        poses: 30,
        holdout_poses: 20,
        no_12_tilt: false,
        counts_per_g: Some(16384.0),
        dwell_s: 3.0,
        a: 2e-2,
        b: 3e-2,
    },
    Scenario {
        name: "factory-calibrated IMU, poses never tilt axes 1 and 2 together",
        noise: 2e-3,
        quadratic: 1e-4,
        hysteresis: 1e-4,
        creep: 3e-4,
        poses: 24,
        holdout_poses: 14,
        no_12_tilt: true,
        counts_per_g: None,
        dwell_s: 4.0,
        a: 3e-4,
        b: 2e-3,
    },
    Scenario {
        name: "uncalibrated MEMS (skews of mrad), poses never tilt axes 1 and 2 together",
        noise: 2e-3,
        quadratic: 1e-4,
        hysteresis: 1e-4,
        creep: 3e-4,
        poses: 24,
        holdout_poses: 14,
        no_12_tilt: true,
        counts_per_g: None,
        dwell_s: 4.0,
        a: 2e-3,
        b: 2e-3,
    },
    Scenario {
        name: "MPU-6050-like, few poses",
        noise: 4e-3,
        quadratic: 1e-3,
        hysteresis: 5e-4,
        creep: 5e-4,
        poses: 14,
        holdout_poses: 20,
        no_12_tilt: false,
        counts_per_g: None,
        dwell_s: 3.0,
        a: 2e-2,
        b: 4e-2,
    },
];

/// A random unit direction; with `no_12_tilt`, one that never tilts axes 1 and 2 together
/// (|n1 n2| ≤ 0.016: either n1 or n2 near zero).
fn pose(rng: &mut Rng, no_12_tilt: bool) -> [f64; 3] {
    loop {
        let v = Vector3::new(rng.normal(), rng.normal(), rng.normal());
        let mut n = v.normalize();
        if no_12_tilt {
            if rng.unit() < 0.5 {
                n.x *= 0.02;
            } else {
                n.y *= 0.02;
            }
            n = n.normalize();
            if (n.x * n.y).abs() > 0.016 {
                continue;
            }
        }
        return [n.x, n.y, n.z];
    }
}

struct Session {
    times: Vec<f64>,
    readings: Vec<[f64; 3]>,
    /// Interior means of the dwells, in the readings' unit.
    means: Vec<[f64; 3]>,
    g: f64,
}

fn block_for(sc: &Scenario, seed: u64) -> Block {
    let mut rng = Rng::new(7_000 + seed);
    let mut b = Block::random(&mut rng, sc.a, sc.b, 9.81);
    b.quadratic = [0, 1, 2].map(|_| rng.symmetric(sc.quadratic));
    b
}

fn session(sc: &Scenario, block: &Block, seed: u64, poses: usize, no_12: bool) -> Session {
    let mut rng = Rng::new(11_000 + seed);
    let dirs: Vec<[f64; 3]> = (0..poses).map(|_| pose(&mut rng, no_12)).collect();
    let sim = Simulation::new(Plan::optimal18(), seed)
        .block(Some(*block))
        .noise(Noise::Gaussian { sigma: sc.noise });
    let opts = SessionOptions::default()
        .poses(Some(dirs))
        .dwell_s(sc.dwell_s)
        .dwell_jitter_s(2.0)
        .creep_amplitude(sc.creep)
        .hysteresis(sc.hysteresis)
        .adc(sc.counts_per_g.map(|c| Adc {
            offset: [32768.0, 32768.0, 32768.0],
            counts_per_g: c,
            quantize: true,
        }));
    let s = simulate_session(&sim, &opts).unwrap();
    Session {
        times: s.times,
        readings: s.readings,
        means: s.hand_cut,
        g: s.g_assumed,
    }
}

fn request(estimator: Estimator) -> CalibrateRequest {
    CalibrateRequest::default()
        .options(IterationOptions::default().estimator(estimator))
        .budget(Some(BudgetSpec::from_data()))
}

fn calibrate(s: &Session, estimator: Estimator, counts: bool) -> Option<Calibration> {
    calibrate_with(s, &request(estimator), counts)
}

fn calibrate_with(s: &Session, request: &CalibrateRequest, counts: bool) -> Option<Calibration> {
    calibrate_recording(
        &RecordingSource::Memory {
            readings: &s.readings,
            times: Some(&s.times),
            rate_hz: None,
        },
        &PlanChoice::Auto,
        if counts {
            RawUnits::Auto
        } else {
            RawUnits::Physical
        },
        s.g,
        &SegmentOptions::default()
            .initial_rest_s(2.0)
            .trim_by_data(std::env::var("HOLDOUT_FIXED_TRIM").is_err()),
        request,
    )
    .map_err(|e| eprintln!("  calibration failed ({}): {e}", request.options.estimator))
    .ok()
    .map(|rc| rc.calibration)
}

/// RMS over the hold-out poses of |M⁻¹(a − b)|/g' − 1 (in g).
fn holdout(cal: &Calibration, s: &Session) -> f64 {
    let m = cal.model.matrix();
    let m = Matrix3::from_fn(|i, j| m[i][j]);
    let inv = m.try_inverse().unwrap();
    let b = Vector3::from(cal.model.bias());
    let g = cal.g;
    let mut acc = 0.0;
    for a in &s.means {
        let c = inv * (Vector3::from(*a) - b);
        acc += (c.norm() / g - 1.0).powi(2);
    }
    (acc / s.means.len() as f64).sqrt()
}

/// The fit with the skew term of axes 1 and 2 held at its true value (q coordinates: the
/// entry 12 of the true Gram matrix, docs/method.md 2.2).
fn held_at_truth(s: &Session, block: &Block) -> Option<Calibration> {
    let t = block.truth(9.81, s.g);
    let p = Matrix3::from_fn(|i, j| t.matrix[i][j]);
    let gamma = 9.81 / s.g;
    let gram = p * p * gamma * gamma;
    let mut hold = [None; 9];
    hold[6] = Some(gram[(0, 1)]);
    let req = CalibrateRequest::default()
        .options(IterationOptions::default().hold(hold))
        .budget(Some(BudgetSpec::from_data()));
    calibrate_with(s, &req, false)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    if v.is_empty() {
        return f64::NAN;
    }
    v[v.len() / 2]
}

const ESTIMATORS: [Estimator; 4] = [
    Estimator::Regularised,
    Estimator::Weighted,
    Estimator::LeastSquares,
    Estimator::Minimax,
];

/// Per scenario: the median hold-out of each estimator over `seeds` blocks.
fn table(seeds: u64) -> Vec<(&'static str, [f64; 4], usize)> {
    let mut out = Vec::new();
    for sc in &SCENARIOS {
        let mut h: [Vec<f64>; 4] = Default::default();
        let mut failed = 0;
        for seed in 0..seeds {
            let block = block_for(sc, seed);
            let cal_s = session(sc, &block, seed, sc.poses, sc.no_12_tilt);
            let hold = session(sc, &block, 1_000 + seed, sc.holdout_poses, false);
            let only = std::env::var("HOLDOUT_ONLY").ok();
            let cals: Vec<Option<Calibration>> = ESTIMATORS
                .iter()
                .map(|&e| match &only {
                    Some(o) if o != e.as_str() => None,
                    _ => calibrate(&cal_s, e, sc.counts_per_g.is_some()),
                })
                .collect();
            if only.is_some() {
                for (k, c) in cals.iter().enumerate() {
                    if let Some(c) = c {
                        h[k].push(holdout(c, &hold));
                    }
                }
                continue;
            }
            if cals.iter().any(|c| c.is_none()) {
                failed += 1;
                continue;
            }
            for (k, c) in cals.iter().enumerate() {
                h[k].push(holdout(c.as_ref().unwrap(), &hold));
            }
            if sc.no_12_tilt
                && let Some(c) = held_at_truth(&cal_s, &block)
            {
                let held = holdout(&c, &hold);
                let d = holdout(cals[0].as_ref().unwrap(), &hold);
                let ls = holdout(cals[2].as_ref().unwrap(), &hold);
                eprintln!(
                    "  seed {seed}: default {d:.3e}, skew_12 held at its true value {held:.3e} (ratio {:.3}), plain least squares {ls:.3e} (ratio {:.3}); true skew_12 {:.2e}",
                    d / held,
                    d / ls,
                    block.truth(9.81, cal_s.g).skew_rad[0]
                );
            }
        }
        let med = [0, 1, 2, 3].map(|k| median(&mut h[k]));
        eprintln!(
            "{:<66} default {:.3e}  weighted {:.3e}  least-squares {:.3e}  minimax {:.3e}  ({} of {seeds})",
            sc.name,
            med[0],
            med[1],
            med[2],
            med[3],
            seeds as usize - failed
        );
        out.push((sc.name, med, seeds as usize - failed));
    }
    out
}

#[test]
#[ignore = "the hold-out table (a few minutes in release); run with --ignored --nocapture"]
fn holdout_table_over_simulated_sessions() {
    let n: u64 = std::env::var("HOLDOUT_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    table(n);
}

/// The stand plans: the optimal 18 positions on a rough stand, the closed form against the
/// regularised least squares, with a non-linear term and pendulosity; scored on random poses of
/// the same block and by the parameter errors.
#[test]
#[ignore = "the stand-plan comparison; run with --ignored --nocapture"]
fn stand_plan_estimators() {
    use accalib_core::{calibrate as cal_obs, simulate};
    for (noise, k2, chi) in [
        (1e-5, 0.0, 0.0),
        (1e-4, 0.0, 0.0),
        (1e-5, 3e-5, 0.0),
        (1e-5, 0.0, 3e-5),
        (1e-4, 1e-4, 1e-4),
    ] {
        let mut acc = [[0.0f64; 4]; 3];
        let n = 200u64;
        for seed in 0..n {
            let mut rng = Rng::new(500 + seed);
            let mut block = Block::random(&mut rng, 2e-2, 2e-2, 9.81);
            block.quadratic = [0, 1, 2].map(|_| rng.symmetric(k2));
            block.pendulosity = [0, 1, 2].map(|_| rng.symmetric(chi));
            let sim = Simulation::rough_stand(Plan::optimal18(), seed)
                .block(Some(block))
                .noise(Noise::Gaussian { sigma: noise })
                .samples(50);
            let data = simulate(&sim).unwrap();
            for (k, e) in [
                Estimator::Closed,
                Estimator::Regularised,
                Estimator::LeastSquares,
            ]
            .iter()
            .enumerate()
            {
                let c = cal_obs(
                    &data.observations,
                    &CalibrateRequest::default().options(IterationOptions::default().estimator(*e)),
                )
                .unwrap();
                let t = &data.truth;
                let ks = t.scale_error_relative_to_assumed_g();
                let mut m = [0.0f64; 3];
                for i in 0..3 {
                    m[0] = m[0].max(((c.parameters.bias[i] - t.bias[i]) / 9.81).abs());
                    m[1] = m[1].max((c.parameters.scale_error[i] - ks[i]).abs());
                    m[2] = m[2].max((c.parameters.skew_rad[i].unwrap() - t.skew_rad[i]).abs());
                }
                // Hold-out: 30 random poses, noise-free readings.
                let mut h = 0.0;
                let mm = c.model.matrix();
                let inv = Matrix3::from_fn(|i, j| mm[i][j]).try_inverse().unwrap();
                for _ in 0..30 {
                    let v = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
                    let r = Vector3::from(block.reading([v.x, v.y, v.z], 9.81));
                    let f = inv * (r - Vector3::from(c.model.bias()));
                    h += (f.norm() / c.g - 1.0).powi(2) / 30.0;
                }
                for q in 0..3 {
                    acc[k][q] += m[q] * m[q] / n as f64;
                }
                acc[k][3] += h / n as f64;
            }
        }
        let r = |a: [f64; 4]| a.map(|v| format!("{:.2e}", v.sqrt())).join(" ");
        eprintln!(
            "noise {noise:e}, K2 {k2:e}, chi {chi:e}: rms of max errors bias/k/phi and hold-out: closed {}  regularised {}  least-squares {}",
            r(acc[0]),
            r(acc[1]),
            r(acc[2])
        );
    }
}

/// The acceptance of a barely determined parameter (docs/method.md 4.14): on sessions of a
/// factory-calibrated IMU whose poses never tilt axes 1 and 2 together, the default's hold-out
/// error is within 1.1× that of the fit with skew_12 held at its true value and no worse than a
/// plain least-squares fit of the same windows, at the median over the blocks.
#[test]
fn a_barely_determined_cross_term_is_held_at_the_prior_centre() {
    let sc = SCENARIOS
        .iter()
        .find(|s| s.name.starts_with("factory-calibrated"))
        .unwrap();
    let (mut to_held, mut def, mut ls) = (Vec::new(), Vec::new(), Vec::new());
    for seed in 0..12u64 {
        let block = block_for(sc, seed);
        let cal_s = session(sc, &block, seed, sc.poses, true);
        let hold = session(sc, &block, 1_000 + seed, sc.holdout_poses, false);
        let d = calibrate(&cal_s, Estimator::Regularised, false).unwrap();
        let l = calibrate(&cal_s, Estimator::LeastSquares, false).unwrap();
        let h = held_at_truth(&cal_s, &block).unwrap();
        let (hd, hl, hh) = (holdout(&d, &hold), holdout(&l, &hold), holdout(&h, &hold));
        eprintln!(
            "seed {seed}: default {hd:.3e}, held at the truth {hh:.3e}, least squares {hl:.3e}"
        );
        to_held.push(hd / hh);
        def.push(hd);
        ls.push(hl);
        // The report says which cross term it held.
        let held: Vec<&str> = d
            .point_estimate
            .as_ref()
            .unwrap()
            .shrunk
            .iter()
            .map(|s| s.parameter.as_str())
            .collect();
        assert!(held.contains(&"skew_12"), "seed {seed}: {held:?}");
    }
    let (r, md, ml) = (median(&mut to_held), median(&mut def), median(&mut ls));
    eprintln!(
        "median: default / held at the truth {r:.3}; default {md:.3e}, least squares {ml:.3e}"
    );
    assert!(r <= 1.1, "{r}");
    assert!(md <= ml, "{md} vs {ml}");
}

/// Informative guarantees on consumer MEMS (docs/method.md 4.16): on a hand-held BMI160-class
/// session (non-linearity and hysteresis of 1e-3 g) every guaranteed interval is within bias
/// 5e-3 g', scale 5e-3, skew 1e-2 rad, or the calibration says which budget entry makes it wide
/// and what would narrow it; and where there is no guarantee at all, the verdict says which
/// budget entry keeps the bound from contracting and what data would restore it.
#[test]
fn consumer_mems_guarantees_are_informative_or_explained() {
    use accalib_core::guarantee::budget::INFORMATIVE;
    let sc = SCENARIOS
        .iter()
        .find(|s| s.name.starts_with("BMI160"))
        .unwrap();
    for seed in 0..3u64 {
        let block = block_for(sc, seed);
        let s = session(sc, &block, seed, sc.poses, false);
        let c = calibrate(&s, Estimator::Regularised, false).unwrap();
        let Some(g) = c.guaranteed.as_ref() else {
            // No guarantee: the verdict names the budget entry and what would restore it.
            let v = c.verdict();
            eprintln!("seed {seed}: {v}");
            assert!(
                v.contains("noise budget") && v.contains("more poses"),
                "seed {seed}: {v}"
            );
            continue;
        };
        for j in 0..9 {
            let Some([lo, hi]) = g.intervals.get(j) else {
                continue;
            };
            let half = 0.5 * (hi - lo) / if j < 3 { c.g } else { 1.0 };
            let name = accalib_core::Param::ALL[j].name();
            let explained = g.wide.iter().find(|w| w.parameter == name);
            eprintln!(
                "seed {seed}: {name} ± {half:.2e}{}",
                explained.map_or(String::new(), |w| format!(" — {}", w.message))
            );
            assert!(
                half <= INFORMATIVE[j / 3] || explained.is_some(),
                "seed {seed}: {name} ± {half:e} neither informative nor explained"
            );
        }
    }
}
