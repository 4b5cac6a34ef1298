//! The point estimate (docs/method.md 4.14): least squares on the norm relation, each pose
//! weighted by its own noise, iterated to convergence, with the directions the poses barely
//! determine held near the prior's centre instead of fitted to noise.
//!
//! One step, from the norm measurements z at the current estimate (P, Δ̃):
//!
//! * weights ω_s = 1/(σ_s² + τ²): σ_s² is the variance of pose s's norm measurement from its own
//!   samples (Σ_k n_k² se_k², the standard errors of the mean per axis), τ² the model error the
//!   poses share (non-linearity, hysteresis, settling), estimated by the Paule–Mandel equation
//!   Σ_s e_s²/(σ_s² + τ²) = N − p from the residuals e of the previous step;
//! * the weighted least-squares step q_LS = (HᵀΩH)⁻¹HᵀΩz, whose covariance is (HᵀΩH)⁻¹;
//! * the cross terms (the skew angles: their prior's centre, orthogonal axes, is the sensor's
//!   design whatever the units of the readings) in the coordinates w that make their
//!   covariance diagonal, with the biases and scale errors free (the Schur complement of the
//!   information) — the hold-out metric M = E_n[H(n)ᵀH(n)] over the sphere is I/15 on them —
//!   are shrunk where the poses barely determine them — a coordinate whose standard error is
//!   more than WEAK_FACTOR (10) times what poses covering the sphere would give; elsewhere the
//!   estimate is plain least squares — coordinate by coordinate (`keep_fraction`): by the
//!   posterior mean of a prior
//!   N(0, τ²) whose spread τ² the sensor's own three cross terms give (empirical Bayes,
//!   `cross_prior_variance`), but never below the positive-part rule (1 − 4 var_k/w_k²)₊ that
//!   keeps an estimate more than two standard errors out. A coordinate the poses barely
//!   determine is held at the prior's centre, since the data cannot tell it from there and
//!   fitting it would add its variance to every unseen pose; a well determined one is kept; the
//!   biases and scale errors then follow by least squares given the cross terms;
//! * the step moves the estimate to that target.
//!
//! Entry points: `WeightedSteps` (the step [`crate::method::iterate::iterate`] takes for
//! [`crate::Estimator::Regularised`] and [`crate::Estimator::Weighted`]), [`PointEstimate`],
//! [`Shrunk`].

use crate::error::{Error, Result};
use crate::method::estimate::{Estimator, LinearEstimator};
use crate::method::observe::Observations;
use crate::method::param::{PARAM_COUNT, Param};
use crate::method::plan::{Plan, regressor_matrix};
use crate::numerics::linalg::DenseMatrix;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The hold-out metric M = E_n[H(n)ᵀH(n)] for n uniform on the unit sphere (E n_i² = 1/3,
/// E n_i⁴ = 1/5, E n_i²n_j² = 1/15, odd moments zero), in q order (docs/method.md 2.2).
pub(crate) fn sphere_metric() -> [[f64; PARAM_COUNT]; PARAM_COUNT] {
    let mut m = [[0.0; PARAM_COUNT]; PARAM_COUNT];
    for i in 0..3 {
        m[i][i] = 1.0 / 3.0;
        for j in 0..3 {
            m[3 + i][3 + j] = if i == j { 1.0 / 5.0 } else { 1.0 / 15.0 };
        }
        m[6 + i][6 + i] = 1.0 / 15.0;
    }
    m
}

/// The total estimate in q coordinates: the bias Δ̃ and the quadratic form Y = ½(P² − I) as
/// (Y11, Y22, Y33, 2Y12, 2Y13, 2Y23); zero at the prior's centre P = I, Δ̃ = 0.
pub(crate) fn total_q(p: &Matrix3<f64>, d: &Vector3<f64>) -> [f64; PARAM_COUNT] {
    let y = (p * p - Matrix3::identity()) * 0.5;
    [
        d.x,
        d.y,
        d.z,
        y[(0, 0)],
        y[(1, 1)],
        y[(2, 2)],
        2.0 * y[(0, 1)],
        2.0 * y[(0, 2)],
        2.0 * y[(1, 2)],
    ]
}

/// Per pose, the variance of its norm measurement from its own samples, Σ_k n_k² se_k² (g'²):
/// zero for a pose given as a mean without samples.
pub(crate) fn pose_variances(obs: &Observations, dirs: &[Vector3<f64>]) -> Vec<f64> {
    match obs.pooled_standard_errors(
        crate::method::observe::MIN_BATCHES,
        crate::method::observe::MIN_POOLED_DOF,
    ) {
        Some(stat) => stat
            .standard_error
            .iter()
            .zip(dirs)
            .map(|(se, n)| (0..3).map(|k| n[k] * n[k] * se[k] * se[k]).sum())
            .collect(),
        None => vec![0.0; obs.len()],
    }
}

/// A direction of the parameter space the point estimate held towards the prior's centre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shrunk {
    /// The parameter this direction mostly moves (the largest share of its hold-out effect).
    pub parameter: String,
    /// The fraction of the least-squares estimate kept along it (0: held at the prior's centre).
    pub kept: f64,
    /// The least-squares estimate along it in units of its standard error (|t| ≤ 1: within the
    /// noise).
    pub t: f64,
    /// Its standard error's effect on unseen poses (RMS over the sphere, g').
    pub standard_error: f64,
}

/// Solve the Paule–Mandel equation Σ_s e_s²/(σ_s² + τ²) = dof for τ² ≥ 0 (0 when the
/// samples' own noise already explains the residuals).
fn paule_mandel(e: &[f64], sigma2: &[f64], dof: usize) -> f64 {
    if dof == 0 {
        return 0.0;
    }
    let f = |t: f64| -> f64 {
        e.iter()
            .zip(sigma2)
            .map(|(e, s)| e * e / (s + t))
            .sum::<f64>()
            - dof as f64
    };
    if sigma2.iter().all(|&s| s <= 0.0) {
        return e.iter().map(|e| e * e).sum::<f64>() / dof as f64;
    }
    if f(0.0) <= 0.0 {
        return 0.0;
    }
    let mut hi = e.iter().map(|e| e * e).sum::<f64>() / dof as f64 + 1e-300;
    while f(hi) > 0.0 && hi < 1e6 {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The fraction of a cross-term coordinate's least-squares estimate w kept (docs/method.md
/// 4.14), from its variance v and the spread τ² of the sensor's cross terms
/// (`cross_prior_variance`): the posterior mean τ²/(τ² + v) of a prior N(0, τ²) whose spread
/// the sensor's own cross terms give, but never less than (1 − 4v/w²)₊, so that an estimate more
/// than two standard errors out (not noise at the 5 % level) is not pulled to the centre by a
/// prior learnt from the other, smaller terms. A coordinate the poses barely determine
/// (v ≫ τ², within twice its noise) is held at the prior's centre; a well determined one is
/// kept.
pub(crate) fn keep_fraction(w: f64, v: f64, tau2: f64) -> f64 {
    let bayes = if tau2 + v > 0.0 {
        tau2 / (tau2 + v)
    } else {
        1.0
    };
    let significant = (1.0 - 4.0 * v / (w * w).max(1e-300)).max(0.0);
    bayes.max(significant)
}

/// The spread τ² of the sensor's cross terms, from their estimates w_d with variances v_d
/// (empirical Bayes: w_d ~ N(0, τ² + v_d), the maximum of the marginal likelihood over τ² ≥ 0,
/// docs/method.md 4.14). The cross terms borrow strength from each other: a direction the
/// poses barely determine is held at the centre when the well determined ones show the
/// sensor's skews to be small, and kept when they are large.
pub(crate) fn cross_prior_variance(w: &[f64], v: &[f64]) -> f64 {
    let nll = |t: f64| -> f64 {
        w.iter()
            .zip(v)
            .map(|(w, v)| w * w / (t + v) + (t + v).ln())
            .sum()
    };
    // The likelihood is flat far out; search log τ² over a range that covers every scale the
    // estimates show, then refine by golden section.
    let top = w
        .iter()
        .map(|x| x * x)
        .chain(v.iter().copied())
        .fold(0.0f64, f64::max)
        .max(1e-300);
    let (lo_e, hi_e) = ((top * 1e-12).ln(), (top * 10.0).ln());
    let steps = 120;
    let mut best = (0.0, nll(0.0));
    for i in 0..=steps {
        let t = (lo_e + (hi_e - lo_e) * i as f64 / steps as f64).exp();
        let f = nll(t);
        if f < best.1 {
            best = (t, f);
        }
    }
    if best.0 == 0.0 {
        return 0.0;
    }
    let (mut a, mut b) = (best.0 * 0.8, best.0 * 1.25);
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let c = b - phi * (b - a);
        let d = a + phi * (b - a);
        if nll(c) < nll(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// One weighted, shrunk step (module docs) on the identified columns `cols`.
struct Step {
    q: [f64; PARAM_COUNT],
    tau2: f64,
    shrunk: Vec<Shrunk>,
}

fn weighted_step(
    h: &DenseMatrix,
    cols: &[usize],
    z: &[f64],
    sigma2: &[f64],
    tau2: f64,
    q_tot: &[f64; PARAM_COUNT],
    shrink: bool,
) -> Option<Step> {
    let n = h.rows;
    let k = cols.len();
    let no_variance = sigma2.iter().all(|&s| s <= 0.0) && tau2 <= 0.0;
    let omega: Vec<f64> = sigma2
        .iter()
        .map(|&s| if no_variance { 1.0 } else { 1.0 / (s + tau2) })
        .collect();
    let hj = DMatrix::from_fn(n, k, |s, c| h.get(s, cols[c]));
    let mut b = DMatrix::zeros(k, k);
    let mut g = DVector::zeros(k);
    for s in 0..n {
        for a in 0..k {
            g[a] += omega[s] * hj[(s, a)] * z[s];
            for c in a..k {
                b[(a, c)] += omega[s] * hj[(s, a)] * hj[(s, c)];
            }
        }
    }
    for a in 0..k {
        for c in 0..a {
            b[(a, c)] = b[(c, a)];
        }
    }
    let chol = b.clone().cholesky()?;
    let q_ls = chol.solve(&g);
    let e: Vec<f64> = (0..n)
        .map(|s| z[s] - (0..k).map(|a| hj[(s, a)] * q_ls[a]).sum::<f64>())
        .collect();
    let dof = n.saturating_sub(k);
    let tau2_next = paule_mandel(&e, sigma2, dof);
    let mut q = [0.0; PARAM_COUNT];
    for (a, &j) in cols.iter().enumerate() {
        q[j] = q_ls[a];
    }
    // Without a noise model (means only and no redundancy) the covariance is unknown: plain
    // weighted least squares.
    if !shrink || (no_variance && dof == 0) {
        return Some(Step {
            q,
            tau2: tau2_next,
            shrunk: Vec::new(),
        });
    }
    // The covariance of q_LS is (HᵀΩH)⁻¹ when Ω is the inverse variance; with no sample noise
    // the residual scale stands in (Ω = 1 above).
    let scale = if no_variance {
        e.iter().map(|v| v * v).sum::<f64>() / dof as f64
    } else {
        1.0
    };
    let info = &b / scale.max(1e-300);
    // Only the cross terms are held towards the prior's centre: their centre, orthogonal axes,
    // is the sensor's design whatever the units, while the centre of the biases and scale
    // errors is only the nominal conversion of the readings (a coarse fit for ADC counts). The
    // biases and scale errors are free: the cross terms' information is the Schur complement
    // I_CC − I_CR I_RR⁻¹ I_RC, and with the cross terms at their target the others follow by
    // least squares given them.
    let cross: Vec<usize> = (0..k).filter(|&a| cols[a] >= 6).collect();
    let rest: Vec<usize> = (0..k).filter(|&a| cols[a] < 6).collect();
    let total = DVector::from_fn(k, |a, _| q_tot[cols[a]] + q_ls[a]);
    let mut target = total.clone();
    let mut shrunk = Vec::new();
    if !cross.is_empty() {
        let sub = |r: &[usize], c: &[usize]| {
            DMatrix::from_fn(r.len(), c.len(), |i, j| info[(r[i], c[j])])
        };
        let i_cc = sub(&cross, &cross);
        let i_cr = sub(&cross, &rest);
        let i_rr = sub(&rest, &rest);
        let i_rr_inv = if rest.is_empty() {
            DMatrix::zeros(0, 0)
        } else {
            i_rr.clone().cholesky()?.inverse()
        };
        let schur = &i_cc - &i_cr * &i_rr_inv * i_cr.transpose();
        let schur = (&schur + schur.transpose()) * 0.5;
        // The hold-out metric of the cross terms is I/15 (docs/method.md 4.14): the eigenvectors
        // of the Schur complement are the coordinates that decouple.
        let eig = schur.symmetric_eigen();
        let tc = DVector::from_fn(cross.len(), |i, _| total[cross[i]]);
        let w = eig.eigenvectors.transpose() * &tc;
        let var: Vec<f64> = (0..cross.len()).map(|d| 1.0 / eig.eigenvalues[d]).collect();
        if !var.iter().all(|v| v.is_finite() && *v > 0.0) {
            return None;
        }
        // What poses covering the sphere would give a cross term with the same weights: Σω/15
        // (the sphere metric); a coordinate with less than 1/WEAK_FACTOR² of it (a standard
        // error more than WEAK_FACTOR times the sphere's) is barely determined.
        let iso = omega.iter().sum::<f64>() * sphere_metric()[6][6] / scale.max(1e-300);
        let weak = iso / (crate::method::plan::WEAK_FACTOR.powi(2));
        // The prior's spread only matters for a barely determined coordinate: not searched for
        // when there is none (the usual case on a stand plan).
        let tau2 = if eig.eigenvalues.iter().any(|&e| e < weak) {
            let wv: Vec<f64> = w.iter().copied().collect();
            cross_prior_variance(&wv, &var)
        } else {
            0.0
        };
        let mut wt = w.clone();
        for d in 0..cross.len() {
            let rho = if eig.eigenvalues[d] < weak {
                keep_fraction(w[d], var[d], tau2)
            } else {
                1.0
            };
            wt[d] = rho * w[d];
            if rho < 0.5 {
                let col = eig.eigenvectors.column(d);
                let best = (0..cross.len())
                    .max_by(|&x, &y| col[x].abs().total_cmp(&col[y].abs()))
                    .unwrap_or(0);
                // The RMS effect on unseen poses of one standard error: √(var · M_cc).
                shrunk.push(Shrunk {
                    parameter: Param::ALL[cols[cross[best]]].name().to_string(),
                    kept: rho,
                    t: w[d] / var[d].sqrt(),
                    standard_error: (var[d] * sphere_metric()[6][6]).sqrt(),
                });
            }
        }
        let target_c = &eig.eigenvectors * wt;
        let delta_c = &target_c - &tc;
        let delta_r = if rest.is_empty() {
            DVector::zeros(0)
        } else {
            -(&i_rr_inv * i_cr.transpose() * &delta_c)
        };
        for (i, &a) in cross.iter().enumerate() {
            target[a] = target_c[i];
        }
        for (i, &a) in rest.iter().enumerate() {
            target[a] += delta_r[i];
        }
    }
    let mut step = [0.0; PARAM_COUNT];
    for (a, &j) in cols.iter().enumerate() {
        step[j] = target[a] - q_tot[j];
    }
    Some(Step {
        q: step,
        tau2: tau2_next,
        shrunk,
    })
}

/// What the weighted iteration adds to a fit: the model error it estimated and the directions
/// it held towards the prior's centre.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PointEstimate {
    /// The model-error variance τ² the poses share (g'²), beyond their samples' own noise.
    pub model_error_variance: f64,
    /// The directions held towards the prior's centre at the final estimate.
    pub shrunk: Vec<Shrunk>,
}

/// The step provider of the weighted iteration: rebuilds the weighted regression at the
/// current directions each iteration (the directions from the data change with the estimate).
pub(crate) struct WeightedSteps {
    plan: Plan,
    sigma2: Vec<f64>,
    tau2: f64,
    shrink: bool,
    hold: [Option<f64>; PARAM_COUNT],
    kind: Estimator,
    /// The final state, for the fit's report.
    pub(crate) point: PointEstimate,
}

impl WeightedSteps {
    /// The steps for `obs`: with `pose_weights` each pose weighed by its own samples' noise
    /// besides the model error ([`Estimator::Weighted`]), otherwise every pose alike
    /// ([`Estimator::Regularised`]); with `shrink` the cross terms held towards the prior's
    /// centre as far as the data leave them undetermined.
    pub(crate) fn new(
        obs: &Observations,
        pose_weights: bool,
        shrink: bool,
        hold: [Option<f64>; PARAM_COUNT],
    ) -> WeightedSteps {
        let dirs = obs.unit_vectors();
        WeightedSteps {
            plan: obs.plan().clone(),
            sigma2: if pose_weights {
                pose_variances(obs, &dirs)
            } else {
                vec![0.0; obs.len()]
            },
            tau2: 0.0,
            shrink,
            hold,
            kind: if pose_weights {
                Estimator::Weighted
            } else {
                Estimator::Regularised
            },
            point: PointEstimate::default(),
        }
    }

    /// The step from the norm measurements `z` at (P, Δ̃) on directions `dirs`.
    pub(crate) fn step(
        &mut self,
        dirs: &[Vector3<f64>],
        p: &Matrix3<f64>,
        d: &Vector3<f64>,
        z: &[f64],
    ) -> Result<[f64; PARAM_COUNT]> {
        let ident = self.plan.identifiable();
        let cols: Vec<usize> = (0..PARAM_COUNT)
            .filter(|&j| ident[j] && self.hold[j].is_none())
            .collect();
        let h = regressor_matrix(dirs);
        // Held parameters move straight to their values; the others are fitted to what is left.
        let q_tot = total_q(p, d);
        let mut held = [0.0; PARAM_COUNT];
        let mut z_left = z.to_vec();
        for j in 0..PARAM_COUNT {
            if let (true, Some(v)) = (ident[j], self.hold[j]) {
                held[j] = v - q_tot[j];
                for (s, zs) in z_left.iter_mut().enumerate() {
                    *zs -= h.get(s, j) * held[j];
                }
            }
        }
        let z = &z_left[..];
        // The first iteration's residuals carry the block's second-order terms (docs/method.md
        // 4.5) beside the model error, so its shrinkage is strong; the target is recomputed at
        // every iteration, and held directions come back as far as the later, smaller residuals
        // leave them determined.
        let s = weighted_step(
            &h,
            &cols,
            z,
            &self.sigma2,
            self.tau2,
            &q_tot,
            self.shrink,
        )
        .ok_or_else(|| Error::NotIdentifiable {
            parameters: cols
                .iter()
                .map(|&j| Param::ALL[j].name().to_string())
                .collect(),
            reason: "the weighted normal equations of the poses are singular; check the directions or repeat the missing positions".into(),
        })?;
        self.tau2 = s.tau2;
        self.point = PointEstimate {
            model_error_variance: s.tau2,
            shrunk: s.shrunk,
        };
        let mut q = s.q;
        for j in 0..PARAM_COUNT {
            if self.hold[j].is_some() {
                q[j] = held[j];
            }
        }
        Ok(q)
    }

    /// The plain weighted least-squares estimator at the final directions (for the fit's
    /// residuals).
    pub(crate) fn final_estimator(&self, dirs: &[Vector3<f64>]) -> Result<LinearEstimator> {
        if dirs == self.plan.unit_vectors() {
            // The plan's own directions (a stand plan): its cached least squares, the same
            // estimator as for a plan rebuilt from them.
            let mut e = LinearEstimator::build_weighted(
                &self.plan,
                dirs,
                Estimator::LeastSquares,
                [1.0; 3],
            )?;
            e.kind = self.kind;
            e.identified = self.plan.identifiable();
            return Ok(e);
        }
        let plan = Plan::from_directions(
            self.plan.name(),
            &dirs.iter().map(|n| [n.x, n.y, n.z]).collect::<Vec<_>>(),
        )?;
        let mut e = LinearEstimator::with_rows(&plan, dirs, None, Estimator::LeastSquares)?;
        e.kind = self.kind;
        e.identified = self.plan.identifiable();
        Ok(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sphere_metric_is_the_mean_of_h_h_over_the_sphere() {
        // A Fibonacci sphere of 20,000 directions.
        let n = 20_000;
        let mut acc = [[0.0; PARAM_COUNT]; PARAM_COUNT];
        for i in 0..n {
            let zc = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - zc * zc).sqrt();
            let phi = i as f64 * std::f64::consts::PI * (3.0 - 5f64.sqrt());
            let h = crate::method::param::regressor_row(&[r * phi.cos(), r * phi.sin(), zc]);
            for a in 0..PARAM_COUNT {
                for b in 0..PARAM_COUNT {
                    acc[a][b] += h[a] * h[b] / n as f64;
                }
            }
        }
        let m = sphere_metric();
        for a in 0..PARAM_COUNT {
            for b in 0..PARAM_COUNT {
                assert!((acc[a][b] - m[a][b]).abs() < 1e-3, "M[{a}][{b}]");
            }
        }
    }

    #[test]
    fn the_keep_fraction_holds_noise_and_keeps_signal() {
        // No spread among the sensor's cross terms: only the significance guard keeps.
        assert_eq!(keep_fraction(0.0, 1.0, 0.0), 0.0);
        assert_eq!(keep_fraction(1.9, 1.0, 0.0), 0.0);
        assert!((keep_fraction(-4.0, 1.0, 0.0) - 0.75).abs() < 1e-15);
        // A spread as large as the variance: half kept, unless significant.
        assert!((keep_fraction(0.5, 1.0, 1.0) - 0.5).abs() < 1e-15);
        assert!((keep_fraction(10.0, 1.0, 1.0) - 0.96).abs() < 1e-15);
    }

    #[test]
    fn the_cross_prior_spread_follows_the_estimates() {
        // Three well determined cross terms of a few 1e-3: τ² of their size, no shrinkage.
        let t = cross_prior_variance(&[3e-3, -4e-3, 5e-3], &[1e-10; 3]);
        assert!((t.sqrt() / 4.08e-3 - 1.0).abs() < 0.01, "{t}");
        // Two near zero and one barely determined (within its noise): held at the centre.
        let t = cross_prior_variance(&[1e-5, -2e-5, 4e-3], &[1e-10, 1e-10, 4e-5]);
        assert!(t / (t + 4e-5) < 0.3, "{t}");
        // Everything within its noise: τ² = 0.
        assert_eq!(cross_prior_variance(&[1e-6, -1e-6, 2e-6], &[1e-10; 3]), 0.0);
    }

    #[test]
    fn paule_mandel_recovers_the_shared_variance() {
        // Residuals of exactly the expected size for τ² = 4e-8 over sample variances 1e-8.
        let sigma2 = vec![1e-8; 40];
        let e: Vec<f64> = (0..40)
            .map(|s| if s % 2 == 0 { 1.0 } else { -1.0 } * (5e-8f64 * 31.0 / 40.0).sqrt())
            .collect();
        let t = paule_mandel(&e, &sigma2, 31);
        assert!((t - 4e-8).abs() < 1e-12, "{t}");
        // Residuals the samples explain: no model error.
        assert_eq!(paule_mandel(&[1e-5; 10], &[1e-8; 10], 5), 0.0);
        // Without sample noise: the residual variance.
        assert!((paule_mandel(&[2.0; 10], &[0.0; 10], 5) - 8.0).abs() < 1e-12);
    }

    #[test]
    fn a_direction_within_its_noise_is_held_at_the_centre_and_a_clear_one_kept() {
        // Poses that never tilt axes 1 and 2 together: Δ12 is determined only by the small
        // n1 n2 of nearly-face poses.
        let mut dirs = Vec::new();
        for (i, base) in [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [0.7, 0.0, 0.7],
            [-0.7, 0.0, 0.7],
            [0.7, 0.0, -0.7],
            [0.0, 0.7, 0.7],
            [0.0, -0.7, 0.7],
            [0.0, 0.7, -0.7],
            [0.0, -0.7, -0.7],
            [-0.7, 0.0, -0.7],
        ]
        .iter()
        .enumerate()
        {
            let t = 0.01 * ((i as f64) * 1.3).sin();
            dirs.push(Vector3::new(base[0] + t, base[1] - t, base[2]).normalize());
        }
        let h = regressor_matrix(&dirs);
        let cols: Vec<usize> = (0..PARAM_COUNT).collect();
        // The truth: biases and scale errors of a few 1e-3, Δ12 = 0; noise 1e-4 per pose.
        let truth = [3e-3, -2e-3, 1e-3, 4e-3, -3e-3, 2e-3, 0.0, 5e-3, -4e-3];
        let mut rng = crate::simulate::rng::Rng::new(5);
        let z: Vec<f64> = (0..dirs.len())
            .map(|s| {
                (0..PARAM_COUNT)
                    .map(|j| h.get(s, j) * truth[j])
                    .sum::<f64>()
                    + rng.normal() * 1e-4
            })
            .collect();
        let sigma2 = vec![1e-8; dirs.len()];
        let s = weighted_step(&h, &cols, &z, &sigma2, 0.0, &[0.0; PARAM_COUNT], true).unwrap();
        assert!(
            s.shrunk.iter().any(|d| d.parameter == "skew_12"),
            "{:?}",
            s.shrunk
        );
        // Everything the poses determine is kept to within its noise.
        for j in [0, 1, 2, 3, 4, 5, 7, 8] {
            assert!((s.q[j] - truth[j]).abs() < 5e-4, "q[{j}] = {}", s.q[j]);
        }
        // Δ12 stays near the centre although the plain estimate has its full noise.
        let plain = weighted_step(&h, &cols, &z, &sigma2, 0.0, &[0.0; PARAM_COUNT], false).unwrap();
        assert!(
            s.q[6].abs() <= plain.q[6].abs(),
            "{} vs {}",
            s.q[6],
            plain.q[6]
        );
    }
}
