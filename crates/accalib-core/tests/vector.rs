//! The vector measurement beside the norm (docs/method.md 4.11–4.13, 5.6; issue 14): on an
//! exact six-face stand the mixed estimator identifies all nine parameters and the mounting
//! rotation, within twice the error of a Ferraris-style least-squares fit of the same data,
//! with the truth inside the guaranteed intervals; on a rough stand nothing changes; coverage
//! across the stand error from 1e-6 to 2e-2 rad. The long coverage run (2,100 calibrations)
//! is `#[ignore]`d: `cargo test --release -p accalib-core --test vector -- --ignored
//! --nocapture`.

use accalib_core::simulate::{Block, Rng};
use accalib_core::{
    BudgetSpec, CalibrateRequest, Calibration, Carrier, MixedEstimator, Observations, Plan,
    PriorBudget, Truth, calibrate,
};
use nalgebra::{Matrix3, Rotation3, Vector3};

const G: f64 = 9.81;

fn budget(a: f64, stand: f64, noise: f64) -> BudgetSpec {
    BudgetSpec::from(
        PriorBudget::paper()
            .prior_bound(a)
            .bias_bound(a)
            .stand_error(stand)
            .noise([noise; 3])
            .g_error(1e-4),
    )
}

/// The true rotation of Op* against the block's construction frame: R = P⁻¹ M.
fn true_rotation(block: &Block) -> Matrix3<f64> {
    let m = Matrix3::from_fn(|i, j| block.x[i][j] + if i == j { 1.0 } else { 0.0 });
    let e = (m * m.transpose()).symmetric_eigen();
    let p = e.eigenvectors
        * Matrix3::from_diagonal(&e.eigenvalues.map(f64::sqrt))
        * e.eigenvectors.transpose();
    p.try_inverse().unwrap() * m
}

struct Case {
    cal: Calibration,
    truth: Truth,
    block: Block,
    readings: Vec<[f64; 3]>,
    plan: Plan,
}

/// A block with entries and biases up to `a`, a stand error up to `stand` per component and
/// per position, uniform per-axis noise up to `noise` (or at its bound with the sign that
/// hurts, `adversarial`).
fn case(plan: Plan, seed: u64, a: f64, stand: f64, noise: f64, adversarial: bool) -> Case {
    let mut rng = Rng::new(140_000 + seed);
    let mut block = Block::random(&mut rng, a, a, G);
    if adversarial {
        for row in block.x.iter_mut() {
            for v in row.iter_mut() {
                *v = a * v.signum();
            }
        }
        for v in block.bias.iter_mut() {
            *v = a * G * v.signum();
        }
    }
    // Adversarial: the noise and the stand error at their bounds with the signs that push the
    // mixed estimate of one unknown (by seed) the furthest, through its weights: δ_{s,k} enters
    // z_s with n_{s,k} and v_{s,k} with 1; ν_s enters v_s as n_s × ν_s.
    let dirs = plan.directions();
    let n_pos = dirs.len();
    let mixed = MixedEstimator::build(&dirs, &vec![[noise; 3]; n_pos], stand).ok();
    let target = (seed as usize / 3) % 12;
    let w = mixed.as_ref().and_then(|m| m.weights(target));
    let readings: Vec<[f64; 3]> = dirs
        .iter()
        .enumerate()
        .map(|(s, n)| {
            let mut nu = Vector3::new(
                rng.symmetric(stand),
                rng.symmetric(stand),
                rng.symmetric(stand),
            );
            let wv = |k: usize| w.map_or(0.0, |w| w[n_pos + 3 * s + k]);
            if adversarial {
                nu = Vector3::from_fn(|c, _| {
                    // (n × ν)_k = Σ_c [n×]_kc ν_c.
                    let cross = Matrix3::new(0.0, -n[2], n[1], n[2], 0.0, -n[0], -n[1], n[0], 0.0);
                    let wc: f64 = (0..3).map(|k| wv(k) * cross[(k, c)]).sum();
                    let sign = if wc != 0.0 {
                        wc.signum()
                    } else {
                        rng.symmetric(1.0).signum()
                    };
                    stand * sign
                });
            }
            let e = Rotation3::new(-nu) * Vector3::from(*n);
            let mut r = block.reading([e.x, e.y, e.z], G);
            for k in 0..3 {
                let d = if adversarial {
                    let wk = w.map_or(0.0, |w| w[s] * n[k]) + wv(k);
                    let sign = if wk != 0.0 {
                        wk.signum()
                    } else {
                        rng.symmetric(1.0).signum()
                    };
                    noise * sign
                } else {
                    rng.symmetric(noise)
                };
                r[k] += d * G;
            }
            r
        })
        .collect();
    let obs = Observations::from_means(&plan, &readings, G).unwrap();
    let request = CalibrateRequest::default().budget(Some(budget(a, stand, noise * 1.0001)));
    let cal = calibrate(&obs, &request).unwrap();
    Case {
        cal,
        truth: block.truth(G, G),
        block,
        readings,
        plan,
    }
}

/// Ferraris-style least squares on the six faces: K's column i and the bias from the half
/// difference and half sum of ±p_i, then k and φ from the rows of K.
fn ferraris(readings: &[[f64; 3]], plan: &Plan) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let dirs = plan.directions();
    let mut k = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for i in 0..3 {
        let plus = (0..dirs.len()).find(|&s| dirs[s][i] > 0.5).unwrap();
        let minus = (0..dirs.len()).find(|&s| dirs[s][i] < -0.5).unwrap();
        let ap = Vector3::from(readings[plus]) / G;
        let am = Vector3::from(readings[minus]) / G;
        k.set_column(i, &((ap - am) * 0.5));
        b += (ap + am) * 0.5 / 3.0;
    }
    let gram = k * k.transpose();
    let g: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| gram[(i, j)]));
    let (scale, skew) = accalib_core::method::param::gram_to_scale_skew(&g);
    ([b.x * G, b.y * G, b.z * G], scale, skew)
}

/// Largest |error| / half-width per group (bias, k, φ), and the mounting rotation's.
fn ratios(c: &Case) -> [f64; 4] {
    let g = c
        .cal
        .guaranteed
        .as_ref()
        .unwrap_or_else(|| panic!("no guarantee: {}", c.cal.verdict()));
    let mut r = [0.0f64; 4];
    for i in 0..3 {
        let eb = (c.cal.parameters.bias[i] - c.truth.bias[i]).abs();
        r[0] = r[0].max(eb / g.bias[i].unwrap());
        let ek = (c.cal.parameters.scale_error[i] - c.truth.scale_error[i]).abs();
        r[1] = r[1].max(ek / g.scale_error[i].unwrap());
        if let (Some(phi), Some(b)) = (c.cal.parameters.skew_rad[i], g.skew_rad[i]) {
            r[2] = r[2].max((phi - c.truth.skew_rad[i]).abs() / b);
        }
    }
    if let Some(m) = &c.cal.mounting_rotation {
        let rh = Matrix3::from_fn(|i, j| m.matrix[i][j]);
        let angle =
            Rotation3::from_matrix_unchecked(rh.transpose() * true_rotation(&c.block)).angle();
        r[3] = angle / m.half_width_rad.expect("a guaranteed rotation");
    }
    r
}

#[test]
fn exact_six_face_stand_identifies_all_nine_within_twice_ferraris() {
    let plan = Plan::six();
    let mut worst_acc = [0.0f64; 3];
    let mut worst_fer = [0.0f64; 3];
    let mut worst_ratio = [0.0f64; 4];
    for seed in 0..20 {
        let c = case(plan.clone(), seed, 2e-2, 1e-6, 1e-5, false);
        assert!(c.cal.identified.iter().all(|&b| b), "seed {seed}");
        assert!(c.cal.mounting_rotation.is_some(), "seed {seed}");
        for p in 6..9 {
            assert_eq!(c.cal.carried_by[p], Some(Carrier::Vector), "seed {seed}");
        }
        let r = ratios(&c);
        assert!(
            r.iter().all(|&x| x <= 1.0),
            "seed {seed}: truth outside, ratios {r:?}: {}",
            c.cal.verdict()
        );
        let (fb, fk, fphi) = ferraris(&c.readings, &c.plan);
        for i in 0..3 {
            worst_acc[0] = worst_acc[0].max((c.cal.parameters.bias[i] - c.truth.bias[i]).abs() / G);
            worst_acc[1] =
                worst_acc[1].max((c.cal.parameters.scale_error[i] - c.truth.scale_error[i]).abs());
            worst_acc[2] = worst_acc[2]
                .max((c.cal.parameters.skew_rad[i].unwrap() - c.truth.skew_rad[i]).abs());
            worst_fer[0] = worst_fer[0].max((fb[i] - c.truth.bias[i]).abs() / G);
            worst_fer[1] = worst_fer[1].max((fk[i] - c.truth.scale_error[i]).abs());
            worst_fer[2] = worst_fer[2].max((fphi[i] - c.truth.skew_rad[i]).abs());
        }
        for k in 0..4 {
            worst_ratio[k] = worst_ratio[k].max(r[k]);
        }
    }
    eprintln!(
        "six faces, stand 1e-6 rad, noise 1e-5 g', 20 blocks up to 2e-2: accalib max errors bias {:.3e} g' k {:.3e} phi {:.3e}; Ferraris LS {:.3e} / {:.3e} / {:.3e}; tightness {:?}",
        worst_acc[0],
        worst_acc[1],
        worst_acc[2],
        worst_fer[0],
        worst_fer[1],
        worst_fer[2],
        worst_ratio
    );
    for k in 0..3 {
        assert!(
            worst_acc[k] <= 2.0 * worst_fer[k],
            "group {k}: accalib {} vs Ferraris {}",
            worst_acc[k],
            worst_fer[k]
        );
    }
}

#[test]
fn rough_stand_reports_what_the_norm_reports() {
    for plan in [Plan::six(), Plan::optimal18()] {
        for seed in 0..4 {
            let c = case(plan.clone(), seed, 2e-2, 0.0175, 1e-5, false);
            assert!(c.cal.mounting_rotation.is_none());
            let ident = plan.identifiable();
            for j in 0..9 {
                assert_eq!(
                    c.cal.carried_by[j],
                    ident[j].then_some(Carrier::Norm),
                    "{} seed {seed} parameter {j}",
                    plan.name()
                );
            }
            if plan.name() == "six" {
                assert!(c.cal.parameters.skew_rad.iter().all(|v| v.is_none()));
            }
            let r = ratios(&c);
            assert!(r.iter().all(|&x| x <= 1.0), "{r:?}");
        }
    }
}

/// Coverage across ν̄ = 1e-6 … 2e-2 rad on the six- and 18-position plans, a third of the
/// cases adversarial (the corners of the box, the stand and the noise at their bounds).
fn coverage(n: u64) {
    let stands = [1e-6, 1e-5, 1e-4, 1e-3, 2e-2];
    let mut worst = [0.0f64; 4];
    let mut mixed = 0;
    for seed in 0..n {
        let plan = if seed % 2 == 0 {
            Plan::six()
        } else {
            Plan::optimal18()
        };
        let stand = stands[((seed / 2) % stands.len() as u64) as usize];
        let noise = [1e-6, 1e-5, 1e-4][((seed / 10) % 3) as usize];
        let adversarial = seed % 3 == 2;
        let c = case(plan, 7_000 + seed, 2e-2, stand, noise, adversarial);
        let r = ratios(&c);
        assert!(
            r.iter().all(|&x| x <= 1.0),
            "seed {seed} (stand {stand}, noise {noise}, adversarial {adversarial}): ratios {r:?}"
        );
        if c.cal.mounting_rotation.is_some() {
            mixed += 1;
        }
        for k in 0..4 {
            worst[k] = worst[k].max(r[k]);
        }
    }
    eprintln!(
        "coverage: {n} of {n} calibrations inside ({mixed} with the vector rows; stand 1e-6 to 2e-2 rad, noise 1e-6 to 1e-4 g', plans six and 18, a third adversarial); tightness bias {:.3} k {:.3} phi {:.3} rotation {:.3}",
        worst[0], worst[1], worst[2], worst[3]
    );
}

#[test]
fn coverage_short() {
    coverage(60);
}

#[test]
#[ignore]
fn coverage_long() {
    coverage(2_100);
}

/// The guaranteed half-widths against the stand error, six- and 18-position plans (benches/
/// RESULTS.md): 10 blocks with entries and biases up to 2e-2, uniform noise 1e-5 g' per axis,
/// the largest half-width per group over the blocks and axes. `cargo test --release -p
/// accalib-core --test vector half_width_table -- --ignored --nocapture`.
#[test]
#[ignore]
fn half_width_table() {
    println!(
        "| plan | ν̄ (rad) | bias (g') | scale error | skew (rad) | mounting rotation (rad) | vector rows carry |"
    );
    println!("|---|---|---|---|---|---|---|");
    for plan in [Plan::six(), Plan::optimal18()] {
        for stand in [1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 2e-2] {
            let mut hw = [0.0f64; 4];
            let mut carry = String::new();
            let mut skew = true;
            for seed in 0..10 {
                let c = case(plan.clone(), 500 + seed, 2e-2, stand, 1e-5, false);
                let g = c.cal.guaranteed.as_ref().expect("guaranteed");
                for i in 0..3 {
                    hw[0] = hw[0].max(g.bias[i].unwrap() / G);
                    hw[1] = hw[1].max(g.scale_error[i].unwrap());
                    match g.skew_rad[i] {
                        Some(v) => hw[2] = hw[2].max(v),
                        None => skew = false,
                    }
                }
                if let Some(m) = &c.cal.mounting_rotation {
                    hw[3] = hw[3].max(m.half_width_rad.unwrap_or(f64::NAN));
                }
                if seed == 0 {
                    let names: Vec<&str> = accalib_core::Param::ALL
                        .iter()
                        .filter(|p| {
                            matches!(
                                c.cal.carried_by[p.index()],
                                Some(Carrier::Vector | Carrier::Both)
                            )
                        })
                        .map(|p| p.name())
                        .collect();
                    carry = if names.is_empty() {
                        "none (norm only)".into()
                    } else {
                        names.join(", ")
                    };
                }
            }
            let s = |v: f64| format!("{v:.2e}");
            println!(
                "| {} | {stand:.0e} | {} | {} | {} | {} | {carry} |",
                plan.name(),
                s(hw[0]),
                s(hw[1]),
                if skew {
                    s(hw[2])
                } else {
                    "not identified".into()
                },
                if hw[3] > 0.0 { s(hw[3]) } else { "—".into() },
            );
        }
    }
}

/// The consistency check over both kinds of rows (docs/method.md 4.13): on a precise stand a
/// position whose reading is off by 5e-3 in norm is named, and re-calibrated without it the
/// truth is inside the intervals again.
#[test]
fn a_glitch_on_a_precise_stand_is_named() {
    let plan = Plan::optimal18();
    for (seed, glitch) in [(1u64, 4usize), (2, 9), (3, 16)] {
        let c = case(plan.clone(), seed, 2e-2, 1e-6, 1e-5, false);
        assert!(c.cal.mounting_rotation.is_some());
        let mut readings = c.readings.clone();
        for v in readings[glitch - 1].iter_mut() {
            *v *= 1.005;
        }
        let obs = Observations::from_means(&plan, &readings, G).unwrap();
        let request = CalibrateRequest::default()
            .budget(Some(budget(2e-2, 1e-6, 1e-5 * 1.0001)))
            .drop_inconsistent(true);
        let cal = calibrate(&obs, &request).unwrap();
        let named: Vec<usize> = cal
            .inconsistent_positions
            .iter()
            .map(|p| p.position)
            .collect();
        assert_eq!(named, vec![glitch], "seed {seed}: {}", cal.verdict());
        let redone = Case {
            cal,
            truth: c.truth.clone(),
            block: c.block,
            readings,
            plan: plan.clone(),
        };
        assert!(redone.cal.mounting_rotation.is_some());
        let r = ratios(&redone);
        assert!(r.iter().all(|&x| x <= 1.0), "seed {seed}: {r:?}");
    }
}
