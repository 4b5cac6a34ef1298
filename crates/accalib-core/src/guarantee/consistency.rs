//! The budget resolved, the guaranteed intervals or the reason there are none, and the
//! set-membership consistency check (docs/method.md 4.7, 4.8, 4.9, 4.10).
//!
//! After the iteration, [`bound_and_check`] resolves the budget (each entry given, from the
//! data, or stated as assumed; docs/method.md 4.8), bounds the reported estimate by the
//! residual equation at that estimate (docs/method.md 4.9), and tests whether some parameter
//! vector explains every position's norm measurement within its bound: the LP
//! min t s.t. |z_s − H_s q| ≤ t β_s, consistent when t ≤ 1. Every position also gets its
//! drop-one residual (what the others predict for it) and that residual's bound, so that a
//! glitch at a face position, where the closed form's fit residual is zero by construction,
//! is named as readily as anywhere else. When the data are inconsistent, positions are
//! removed one at a time (the drop-one ranking first; each candidate re-calibrated) until the
//! rest is consistent; with `drop_inconsistent` the calibration is redone without them.
//!
//! No guarantee is given (docs/method.md 4.10) when the data contradict the budget, an
//! estimate lies beyond its given prior, the bound does not contract, or a half-width is
//! beyond its prior: the result then says which assumption fails and what budget the data
//! would support.
//!
//! Entry points: [`bound_and_check`], [`Checked`], [`consistency`].

use crate::error::Result;
use crate::guarantee::budget::{
    ASSUMED_G_ERROR, ASSUMED_PRIOR_BOUND, ASSUMED_STAND_ERROR, Budget, BudgetEntry, BudgetSource,
    BudgetSpec, DataMethod, GUARANTEE_STATEMENT, GuaranteeKind, Guaranteed, NoiseDetails,
    NoiseEntry, Refusal, RefusalReason, short,
};
use crate::guarantee::noise::{DropOne, model_error_level, statistical};
use crate::guarantee::posterior::{
    DirectionError, MixedInput, Posterior, PosteriorFailure, PosteriorInput, Setup, posterior,
    posterior_mixed,
};
use crate::io::number::short_bound;
use crate::method::estimate::{Estimator, LinearEstimator};
use crate::method::iterate::{IterationOptions, METHOD_RANGE, iterate_from, refined_directions};
use crate::method::observe::Observations;
use crate::method::param::{PARAM_COUNT, Param};
use crate::method::result::{Fit, matrix3, normalised_bias};
use crate::method::vector::{
    Carrier, MixedEstimator, MountingRotation, VECTOR_SCREEN, VECTOR_USEFUL, iterate_mixed,
};
use crate::numerics::linalg::DenseMatrix;
use crate::numerics::lp::LinearProgram;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A position the consistency check found incompatible with the budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InconsistentPosition {
    /// 1-based position number.
    pub position: usize,
    /// Its drop-one residual (dimensionless, relative to g'): its norm measurement minus what
    /// the other positions predict for it.
    pub residual: f64,
    /// The bound that residual exceeds (or would, for a position named by the removal search).
    pub bound: f64,
    /// Whether the calibration was redone without it.
    pub dropped: bool,
}

/// A fit with its budget, its guaranteed intervals (or why there are none) and the outcome of
/// the consistency check.
#[derive(Debug, Clone, PartialEq)]
pub struct Checked {
    /// The fit (without the positions the check dropped, when it dropped any); its residuals
    /// carry their bounds.
    pub fit: Fit,
    /// The budget used, each entry with its source.
    pub budget: Budget,
    /// The guaranteed half-widths, when the budget supports a guarantee.
    pub guaranteed: Option<Guaranteed>,
    /// Why there is no guarantee, when there is none.
    pub refusal: Option<Refusal>,
    /// The positions the check found inconsistent with the budget (empty when consistent).
    pub inconsistent_positions: Vec<InconsistentPosition>,
    /// The rotation of the block's frame Op* against the stand, when the vector measurement
    /// identified it (docs/method.md 4.12).
    pub mounting_rotation: Option<MountingRotation>,
    /// Which measurements carried each parameter (`None`: not identified).
    pub carried_by: [Option<Carrier>; PARAM_COUNT],
    /// What the weighted point estimate found (docs/method.md 4.14).
    pub point_estimate: Option<crate::method::weighted::PointEstimate>,
}

/// The most positions the consistency check will remove.
pub const MAX_DROPPED: usize = 3;

/// The removal search tries at most this many candidates per step (the highest drop-one
/// ratios first).
const CANDIDATES_PER_STEP: usize = 6;

/// The smallest t such that some q explains every z_s within t·bounds_s (consistent when t ≤ 1).
pub fn consistency(
    h: &DenseMatrix,
    identified: &[bool; PARAM_COUNT],
    z: &[f64],
    bounds: &[f64],
) -> Result<f64> {
    let cols: Vec<usize> = (0..PARAM_COUNT).filter(|&j| identified[j]).collect();
    consistency_cols(h, &cols, z, bounds)
}

/// [`consistency`] over the given columns of h (the mixed rows of docs/method.md 4.13 use
/// all twelve).
fn consistency_cols(h: &DenseMatrix, cols: &[usize], z: &[f64], bounds: &[f64]) -> Result<f64> {
    // Work in units of the largest bound: t is scale-free and the LP stays well scaled.
    let scale = bounds.iter().fold(0.0f64, |a, &b| a.max(b));
    if !(scale > 0.0) {
        return Err(crate::Error::InvalidOption {
            option: "noise".into(),
            reason: "the residual bounds are zero; give a positive noise bound".into(),
        });
    }
    let z: Vec<f64> = z.iter().map(|v| v / scale).collect();
    let bounds: Vec<f64> = bounds.iter().map(|v| v / scale).collect();
    let nq = cols.len();
    let mut cost = vec![0.0; nq + 1];
    cost[nq] = 1.0;
    let mut lp = LinearProgram::new(cost);
    for (s, (&zs, &bs)) in z.iter().zip(&bounds).enumerate() {
        // z_s − H_s q ≤ t b_s  and  −(z_s − H_s q) ≤ t b_s
        let mut plus: Vec<(usize, f64)> = cols
            .iter()
            .enumerate()
            .map(|(c, &j)| (c, -h.get(s, j)))
            .collect();
        plus.push((nq, -bs));
        let minus: Vec<(usize, f64)> = plus
            .iter()
            .map(|&(c, v)| if c == nq { (c, v) } else { (c, -v) })
            .collect();
        lp.inequalities.push((plus, -zs));
        lp.inequalities.push((minus, zs));
    }
    lp.inequalities.push((vec![(nq, -1.0)], 0.0));
    Ok(lp.solve("the consistency check")?.objective)
}

/// The bound a prior a implies on a readable parameter (exact for |x_ij| ≤ a): the scale
/// error k_i = |row_i(I + X)| − 1 lies in [−a, a + a²], and the skew angle has
/// |sin φ_ij| = |row_i·row_j|/(|row_i||row_j|) ≤ (2a + 3a²)/(1 − a)² (docs/method.md (1.3),
/// (1.4), 4.10).
fn prior_implied(j: usize, a: f64) -> f64 {
    if (3..6).contains(&j) {
        a + a * a
    } else {
        ((2.0 * a + 3.0 * a * a) / ((1.0 - a) * (1.0 - a)))
            .min(1.0)
            .asin()
    }
}

/// The smallest a whose implied bound is at least m (the inverse of [`prior_implied`], by
/// bisection on [0, 0.5]).
fn prior_needed(j: usize, m: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 0.5f64);
    if prior_implied(j, hi) < m {
        return hi;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if prior_implied(j, mid) >= m {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The readable estimate of parameter j, normalised (bias in g').
fn readable_estimate(fit: &Fit, j: usize) -> Option<f64> {
    match j {
        0..=2 => Some(fit.parameters.bias[j] / fit.g),
        3..=5 => Some(fit.parameters.scale_error[j - 3]),
        _ => fit.parameters.skew_rad[j - 6],
    }
}

/// One calibration with its budget resolved, its bound and its checks.
#[derive(Debug, Clone)]
struct Assessment {
    fit: Fit,
    /// The estimator whose bound is reported.
    est: LinearEstimator,
    /// Least squares on the final directions: the fit residuals and their bounds.
    ls: LinearEstimator,
    /// What the weighted point estimate adds (its model error, the directions held at the
    /// prior's centre), for [`Estimator::Regularised`] and [`Estimator::Weighted`].
    point: Option<crate::method::weighted::PointEstimate>,
    budget: Budget,
    post: std::result::Result<Posterior, PosteriorFailure>,
    refusal: Option<Refusal>,
    per_iteration: Vec<[Option<f64>; PARAM_COUNT]>,
    /// The consistency measure t* (≤ 1: consistent).
    t: f64,
    /// Per position, the drop-one residual and its bound.
    drop_one: Vec<(Option<f64>, Option<f64>)>,
    /// The norm measurements at the estimate and the per-axis weights ‖P̂⁻¹ĉ_s‖ pattern.
    z: Vec<f64>,
    weights: Vec<f64>,
    positions: Vec<usize>,
    noise_given: bool,
    /// The mixed estimator, when the vector rows carried weight (docs/method.md 4.12).
    mixed: Option<MixedState>,
    /// The bound at the bounding estimator's own fixed point (docs/method.md 4.14), whose
    /// intervals are intersected with those at the point estimate.
    post_fixed: Option<Posterior>,
}

/// The mixed path of an assessment: the estimator, the mounting rotation R̂ and the bound on
/// its error angle.
#[derive(Debug, Clone)]
struct MixedState {
    est: MixedEstimator,
    rotation: Matrix3<f64>,
    rotation_bound: Option<f64>,
}

/// The mixed estimator when it is worth it (docs/method.md 4.12): a cheap screen on the stand
/// error first (at most [`VECTOR_SCREEN`] times the largest noise bound, or small enough to
/// identify what the norm rows cannot); then, when the norm rows identify every parameter,
/// their LPs, whose dual certificates tell exactly when the vector rows cannot lower any bound
/// ([`vector_rows_idle`]: the twelve LPs over both kinds of rows are then not solved); else the
/// LP over both kinds of rows, kept when it identifies a parameter the norm rows do not, with a
/// bound below [`VECTOR_USEFUL`] of the prior's, or lowers some parameter's bound by more than
/// 1 %.
fn mixed_estimator(
    obs: &Observations,
    est: &LinearEstimator,
    noise: &[[f64; 3]],
    stand: f64,
    a: f64,
) -> Option<MixedEstimator> {
    let dmax = noise
        .iter()
        .flat_map(|d| d.iter().copied())
        .fold(0.0f64, f64::max);
    let full = est.identified.iter().all(|&b| b);
    let skew_prior = prior_implied(6, a);
    let screen =
        stand <= VECTOR_SCREEN * dmax || (!full && 2.0 * stand < VECTOR_USEFUL * skew_prior);
    if !screen {
        return None;
    }
    let dirs = obs.unit_vectors();
    let w = crate::method::vector::row_bounds(&dirs, noise, stand);
    let n = dirs.len();
    let cols: Vec<usize> = (0..PARAM_COUNT).filter(|&j| est.identified[j]).collect();
    let h = est.regressor.select_columns(&cols);
    // The norm rows' LP with the same row bounds, scale-free.
    let wmax = w[..n].iter().copied().fold(0.0f64, f64::max);
    if !(wmax > 0.0) {
        return None;
    }
    let ws: Vec<f64> = w[..n].iter().map(|v| v / wmax).collect();
    let norm = crate::numerics::parallel::map(&cols, |&j| {
        crate::method::minimax::solve_one(&h, &cols, j, &ws, &[], "the norm rows")
    });
    let mut norm_bounds = [f64::NAN; PARAM_COUNT];
    let mut certificates = Vec::with_capacity(cols.len());
    for (&j, r) in cols.iter().zip(norm) {
        let (_, cert, v, _, _) = r.ok()?;
        norm_bounds[j] = v * wmax;
        certificates.push((j, v, cert));
    }
    if full {
        let reg = crate::method::vector::stacked_regressor(&dirs);
        let scaled: Vec<f64> = w.iter().map(|v| v / wmax).collect();
        if certificates
            .iter()
            .all(|(j, v, y)| vector_rows_idle(&reg, *j, *v, y, &scaled))
        {
            return None;
        }
    }
    let mixed = MixedEstimator::build_v(&dirs, noise, stand).ok()?;
    let mut gain = false;
    for j in 0..PARAM_COUNT {
        if est.identified[j] {
            if mixed.lp_bounds[j] < 0.99 * norm_bounds[j] {
                gain = true;
            }
        } else {
            if !(mixed.lp_bounds[j] < VECTOR_USEFUL * prior_implied(j, a)) {
                return None;
            }
            gain = true;
        }
    }
    gain.then_some(mixed)
}

/// Whether the vector rows cannot lower parameter `j`'s minimax bound by more than 1 %
/// (docs/method.md 4.12): the dual certificate `y` of the norm rows' LP (max y_j subject to
/// |H_s y| ≤ w_s), extended by zeros on the mounting rotation, satisfies every row's
/// constraint |R_t y| ≤ w_t of the LP over both kinds of rows (within 10⁻⁶, the solver's
/// tolerance), and its objective is the norm LP's `value` (within 0.5 %). Then y / (1 + 10⁻⁶)
/// is feasible for the dual of the mixed LP, whose value is therefore at least 0.99 of the
/// norm rows' alone. `reg` is the stacked regressor (norm rows first, `n` of them), `w` the
/// rows' bounds on the norm LP's scale. Any doubt (a constraint beyond the margin) answers
/// `false`: the mixed LP is then solved.
fn vector_rows_idle(reg: &DenseMatrix, j: usize, value: f64, y: &[f64], w: &[f64]) -> bool {
    let m = PARAM_COUNT.min(y.len());
    y.get(j).is_some_and(|yj| yj.abs() >= 0.995 * value)
        && (0..reg.rows).all(|t| {
            let dot: f64 = (0..m).map(|c| reg.get(t, c) * y[c]).sum();
            dot.abs() <= w[t] * (1.0 + 1e-6)
        })
}

struct Resolved {
    noise: Vec<[f64; 3]>,
    entry: NoiseEntry,
}

/// The noise per position and its entry: given, or from the data (docs/method.md 4.8).
fn resolve_noise(
    obs: &Observations,
    spec: &BudgetSpec,
    drop: Option<&DropOne>,
    h: &DenseMatrix,
    identified: &[bool; PARAM_COUNT],
    z: &[f64],
    weights: &[f64],
) -> std::result::Result<Resolved, Box<NoiseEntry>> {
    let stat = statistical(obs);
    // With a given noise bound the leave-one-out level is reported only (no glitch search).
    let loo =
        drop.and_then(|d| model_error_level(h, identified, z, weights, d, spec.noise.is_none()));
    let mut details = NoiseDetails {
        batch_means: stat.as_ref().map(|s| s.worst),
        quantisation: stat
            .as_ref()
            .map(|s| s.quantisation)
            .filter(|q| q.iter().any(|v| *v > 0.0)),
        leave_one_out: loo.as_ref().map(|(l, _)| *l),
        chebyshev_floor: None,
        set_aside: loo
            .as_ref()
            .map(|(_, s)| s.iter().map(|&i| obs.positions()[i].position).collect())
            .unwrap_or_default(),
    };
    if let Some(given) = spec.noise {
        details.set_aside.clear();
        return Ok(Resolved {
            noise: vec![given.0; obs.len()],
            entry: NoiseEntry {
                value: given.0,
                source: BudgetSource::Given,
                per_position: None,
                details: Some(details),
            },
        });
    }
    if stat.is_none() && loo.is_none() {
        return Err(Box::new(NoiseEntry {
            value: [0.0; 3],
            source: BudgetSource::NotUsed,
            per_position: None,
            details: Some(details),
        }));
    }
    let mu = loo.as_ref().map_or(0.0, |(l, _)| *l);
    let n = obs.len();
    let mut noise = Vec::with_capacity(n);
    for s in 0..n {
        let st = stat.as_ref().map_or([0.0; 3], |x| x.per_position[s]);
        noise.push(std::array::from_fn(|k| st[k].max(mu).max(1e-12)));
    }
    let value: [f64; 3] =
        std::array::from_fn(|k| noise.iter().map(|v: &[f64; 3]| v[k]).fold(0.0, f64::max));
    // The part that decided the largest bound.
    let worst_stat = stat
        .as_ref()
        .map_or(0.0, |s| s.worst.iter().copied().fold(0.0, f64::max));
    let worst_q = stat
        .as_ref()
        .map_or(0.0, |s| s.quantisation.iter().copied().fold(0.0, f64::max));
    let method = if mu >= worst_stat && mu >= worst_q {
        DataMethod::LeaveOneOut
    } else if worst_q > worst_stat {
        DataMethod::Quantisation
    } else {
        let s = stat.as_ref().expect("a statistical part decided");
        DataMethod::BatchMeans {
            kappa: crate::guarantee::noise::KAPPA,
            batch_samples: s.batch_samples,
            batch_s: s.batch_s,
        }
    };
    let differs = noise.windows(2).any(|w| w[0] != w[1]);
    Ok(Resolved {
        entry: NoiseEntry {
            value,
            source: BudgetSource::FromData { method },
            per_position: differs.then(|| noise.clone()),
            details: Some(details),
        },
        noise,
    })
}

/// The estimator whose guaranteed bound is reported (docs/method.md 4.14): the plan's closed
/// form where it has one (it attains the LP bound of docs/method.md 4.4 and costs nothing),
/// otherwise the minimax estimator of docs/method.md (4.1): for a stand plan on its nominal
/// directions the plan's own rows (built once per plan), else each position weighed by the
/// noise term of its norm measurement at the estimate, Σ_k |(P̂⁻¹ĉ_s)_k| δ̄_{s,k} — the noise
/// part of the bound of docs/method.md 4.9, which this choice minimises.
fn bounding_estimator(
    obs: &Observations,
    noise: &[[f64; 3]],
    c: &[Vector3<f64>],
    u: &Matrix3<f64>,
    axes: [f64; 3],
    ident: [bool; PARAM_COUNT],
) -> Result<LinearEstimator> {
    let plan = obs.plan();
    let dirs = obs.unit_vectors();
    if ident != plan.identifiable() {
        let weights = noise_weights(noise, c, u);
        let rows = crate::method::minimax::minimax_rows_masked(plan, &dirs, &weights, ident)?;
        let mut e =
            LinearEstimator::with_rows_for(plan, &dirs, Some(rows), Estimator::Minimax, ident)?;
        e.axes = axes;
        return Ok(e);
    }
    if plan.closed_form().is_some()
        && let Ok(e) = LinearEstimator::build_weighted(plan, &dirs, Estimator::Closed, axes)
        && e.kind == Estimator::Closed
    {
        return Ok(e);
    }
    // A stand plan on its nominal directions with equal per-axis bounds: the plan's rows, built
    // once (the same for every unit of a production line, docs/method.md 4.14, 12.8).
    if dirs == plan.unit_vectors() && axes == [1.0; 3] {
        let rows = plan.nominal_minimax(axes, || {
            crate::method::minimax::minimax_rows(plan, &dirs, axes)
        })?;
        return LinearEstimator::with_rows(plan, &dirs, Some(rows), Estimator::Minimax);
    }
    let w = noise_weights(noise, c, u);
    let rows = crate::method::minimax::minimax_rows_for(plan, &dirs, &w)?;
    let mut e = LinearEstimator::with_rows(plan, &dirs, Some(rows), Estimator::Minimax)?;
    e.axes = axes;
    Ok(e)
}

/// Each position's weight in the minimax LP: the noise term of its norm measurement at the
/// estimate, Σ_k |(P̂⁻¹ĉ_s)_k| δ̄_{s,k}, relative to the largest (docs/method.md 4.14).
fn noise_weights(noise: &[[f64; 3]], c: &[Vector3<f64>], u: &Matrix3<f64>) -> Vec<f64> {
    let weights: Vec<f64> = c
        .iter()
        .zip(noise)
        .map(|(cs, d)| {
            let v = u * cs;
            (0..3).map(|k| v[k].abs() * d[k]).sum::<f64>()
        })
        .collect();
    let wmax = weights.iter().copied().fold(0.0f64, f64::max);
    if !(wmax > 0.0) {
        return vec![1.0; c.len()];
    }
    weights.iter().map(|v| (v / wmax).max(1e-9)).collect()
}

/// Calibrate, resolve the budget, bound and check (see the module docs).
fn assess(obs: Observations, options: &IterationOptions, spec: &BudgetSpec) -> Result<Assessment> {
    let axes = spec.noise.map_or([1.0; 3], |n| {
        let m = n.max();
        n.0.map(|v| v / m)
    });
    let point_est =
        LinearEstimator::build_weighted(obs.plan(), &obs.unit_vectors(), options.estimator, axes)?;
    let (mut fit, point) = iterate_from(&obs, &point_est, options, None)?;
    let mut p_hat = matrix3(&fit.model);
    let mut d_hat = normalised_bias(&fit.model, fit.g);
    let obs = if options.refine_directions {
        // Directions from the data: bound on the final refined directions (docs/method.md 3.5).
        let a = obs.normalised_readings();
        let dirs = refined_directions(&a, &p_hat, &d_hat);
        obs.with_directions(&dirs.iter().map(|n| [n.x, n.y, n.z]).collect::<Vec<_>>())?
    } else {
        obs
    };
    // Least squares on the final directions: its hat matrix gives the drop-one residuals and
    // the model-error level of the noise from the data (docs/method.md 4.8).
    let ls = LinearEstimator::build_weighted(
        obs.plan(),
        &obs.unit_vectors(),
        Estimator::LeastSquares,
        axes,
    )?;
    let readings = obs.normalised_readings();
    let mut u = p_hat.try_inverse().unwrap_or_else(Matrix3::identity);
    let mut c: Vec<Vector3<f64>> = readings.iter().map(|a| u * (a - d_hat)).collect();
    let mut z: Vec<f64> = c.iter().map(|c| 0.5 * (c.norm_squared() - 1.0)).collect();
    let mut weights: Vec<f64> = c.iter().map(|c| (u * c).abs().sum()).collect();
    let drop = DropOne::new(&ls.regressor, &ls.identified);
    let positions: Vec<usize> = obs.positions().iter().map(|p| p.position).collect();

    let g_error = BudgetEntry {
        value: spec.g_error.unwrap_or(ASSUMED_G_ERROR),
        source: if spec.g_error.is_some() {
            BudgetSource::Given
        } else {
            BudgetSource::Assumed
        },
    };
    let stand_error = match (spec.stand_error, options.refine_directions) {
        (Some(v), false) => BudgetEntry::given(v),
        (None, false) => BudgetEntry::assumed(ASSUMED_STAND_ERROR),
        (v, true) => BudgetEntry {
            value: v.unwrap_or(0.0),
            source: BudgetSource::NotUsed,
        },
    };
    let mut prior = match spec.prior_bound {
        Some(v) => BudgetEntry::given(v),
        None => BudgetEntry::assumed(ASSUMED_PRIOR_BOUND),
    };
    let placeholder_bias = BudgetEntry {
        value: spec.bias_bound.unwrap_or(0.0),
        source: if spec.bias_bound.is_some() {
            BudgetSource::Given
        } else {
            BudgetSource::FromData {
                method: DataMethod::Estimate,
            }
        },
    };
    let resolved = resolve_noise(
        &obs,
        spec,
        drop.as_ref(),
        &ls.regressor,
        &ls.identified,
        &z,
        &weights,
    );
    let (noise, noise_entry) = match resolved {
        Ok(r) => (r.noise, r.entry),
        Err(entry) => {
            let budget = Budget {
                prior_bound: prior,
                bias_bound: placeholder_bias,
                stand_error,
                noise: *entry,
                g_error,
            };
            let refusal = Refusal {
                reason: RefusalReason::NoiseNotDerivable,
                message: "the noise cannot be taken from the data: the positions carry no samples to estimate it from and the plan has too few redundant positions to see it; give the noise bound (--noise, or budget noise=)".into(),
            };
            return Ok(Assessment {
                fit,
                est: ls.clone(),
                ls,
                point,
                budget,
                post: Err(PosteriorFailure::OutOfRange),
                refusal: Some(refusal),
                per_iteration: Vec::new(),
                t: 0.0,
                drop_one: vec![(None, None); positions.len()],
                z,
                weights,
                positions,
                noise_given: false,
                mixed: None,
                post_fixed: None,
            });
        }
    };
    // The estimator whose bound is reported (docs/method.md 4.9, 4.14): the closed form where
    // the plan has one (it attains the LP bound), otherwise the minimax estimator for the
    // resolved noise of every position. The bound holds for any estimate; it is evaluated at
    // the point estimate, and its intervals are not centred on it.
    let mut est = bounding_estimator(&obs, &noise, &c, &u, axes, obs.plan().identifiable())?;
    // With directions from the data, a cross term the poses barely determine can get an
    // interval wider than its prior: it is then left to the prior in the bound (its interval is
    // the prior's, as for a cross term a plan does not identify), weakest first, as long as the
    // bound without it still exists (docs/method.md 4.14).
    if options.refine_directions {
        let a = prior.value;
        let cross_prior = (1.0 + g_error.value) * (a + 3.0 * a * a);
        let trial = |est: &LinearEstimator| {
            let setup = Setup::new(est, DirectionError::FromData);
            posterior(
                &PosteriorInput {
                    readings: &readings,
                    est,
                    p_hat,
                    d_hat,
                    noise: &noise,
                    direction_error: DirectionError::FromData,
                    g_error: g_error.value,
                    cross_prior,
                    prior_bound: a,
                },
                &setup,
            )
        };
        let too_wide = |p: &Posterior| {
            (6..PARAM_COUNT).any(|j| p.half_widths[j].is_some_and(|h| h > prior_implied(j, a)))
        };
        let mut current = trial(&est);
        for _ in 0..3 {
            if !current.as_ref().is_ok_and(too_wide) {
                break;
            }
            // The weakest identified cross term: the largest noise factor Σ_s |E_js| ‖n_s‖₁.
            let factor = |j: usize| -> f64 {
                (0..est.regressor.rows)
                    .map(|s| {
                        est.matrix.get(j, s).abs()
                            * (0..3).map(|k| est.regressor.get(s, k).abs()).sum::<f64>()
                    })
                    .sum()
            };
            let Some(weakest) = (6..PARAM_COUNT)
                .filter(|&j| est.identified[j])
                .max_by(|&x, &y| factor(x).total_cmp(&factor(y)))
            else {
                break;
            };
            let mut ident = est.identified;
            ident[weakest] = false;
            let Ok(e) = bounding_estimator(&obs, &noise, &c, &u, axes, ident) else {
                break;
            };
            let t = trial(&e);
            if t.is_err() {
                break;
            }
            est = e;
            current = t;
        }
    }
    // The vector measurement beside the norm (docs/method.md 4.12): with the stand's
    // directions good enough, the mixed estimator replaces the norm one, and the iteration is
    // redone with it (the noise stays the one resolved on the norm fit).
    let mixed = if options.refine_directions || options.estimator == Estimator::LeastSquares {
        None
    } else {
        mixed_estimator(&obs, &est, &noise, stand_error.value, prior.value)
    }
    .and_then(|m| {
        iterate_mixed(&obs, &m, options)
            .ok()
            .map(|f| (m, f.fit, f.rotation))
    });
    let mixed = mixed.map(|(m, f, r)| {
        fit = f;
        p_hat = matrix3(&fit.model);
        d_hat = normalised_bias(&fit.model, fit.g);
        u = p_hat.try_inverse().unwrap_or_else(Matrix3::identity);
        c = readings.iter().map(|a| u * (a - d_hat)).collect();
        z = c.iter().map(|c| 0.5 * (c.norm_squared() - 1.0)).collect();
        weights = c.iter().map(|c| (u * c).abs().sum()).collect();
        MixedState {
            est: m,
            rotation: r,
            rotation_bound: None,
        }
    });
    let direction = |a: f64, stand: f64| {
        if options.refine_directions {
            DirectionError::FromData
        } else {
            DirectionError::Stand {
                stand,
                frame: a * (1.0 + 2.0 * a),
            }
        }
    };
    let setup_cache: std::cell::RefCell<Option<((f64, f64), Setup)>> =
        std::cell::RefCell::new(None);
    let mixed_at = |stand: f64, p: &Matrix3<f64>, d: &Vector3<f64>| {
        let m = mixed.as_ref().expect("the mixed path");
        posterior_mixed(&MixedInput {
            readings: &readings,
            est: &m.est,
            p_hat: *p,
            d_hat: *d,
            r_hat: m.rotation,
            noise: &noise,
            stand,
            g_error: g_error.value,
        })
    };
    let bound_at = |a: f64, stand: f64, p: &Matrix3<f64>, d: &Vector3<f64>| {
        if mixed.is_some() {
            return mixed_at(stand, p, d).map(|(post, _)| post);
        }
        let mut cache = setup_cache.borrow_mut();
        if cache.as_ref().is_none_or(|(k, _)| *k != (a, stand)) {
            *cache = Some(((a, stand), Setup::new(&est, direction(a, stand))));
        }
        let setup = &cache.as_ref().expect("set above").1;
        posterior(
            &PosteriorInput {
                readings: &readings,
                est: &est,
                p_hat: *p,
                d_hat: *d,
                noise: &noise,
                direction_error: direction(a, stand),
                g_error: g_error.value,
                cross_prior: (1.0 + g_error.value) * (a + 3.0 * a * a),
                prior_bound: a,
            },
            setup,
        )
    };
    // The prior a: given, or assumed and raised until the estimate and its interval lie inside
    // (a fixed point: the half-widths depend on a through the frame rotation it bounds).
    let needed = |post: &Posterior| -> f64 {
        (3..PARAM_COUNT)
            .filter_map(|j| {
                let v = readable_estimate(&fit, j)?;
                let hw = post.half_widths[j]?;
                Some(prior_needed(j, v.abs() + hw))
            })
            .fold(0.0, f64::max)
    };
    let mut post = bound_at(prior.value, stand_error.value, &p_hat, &d_hat);
    if spec.prior_bound.is_none() {
        for _ in 0..12 {
            let Ok(p) = &post else { break };
            let need = needed(p);
            if need <= prior.value {
                break;
            }
            prior = BudgetEntry {
                value: (need * (1.0 + 1e-6)).min(0.2),
                source: BudgetSource::Raised {
                    assumed: ASSUMED_PRIOR_BOUND,
                },
            };
            post = bound_at(prior.value, stand_error.value, &p_hat, &d_hat);
            if prior.value >= 0.2 {
                break;
            }
        }
    }
    let bias_bound = match (&post, spec.bias_bound) {
        (_, Some(b)) => BudgetEntry::given(b),
        (Ok(p), None) => BudgetEntry {
            value: (0..3)
                .map(|i| d_hat[i].abs() + p.half_widths[i].unwrap_or(0.0))
                .fold(0.0, f64::max),
            source: BudgetSource::FromData {
                method: DataMethod::Estimate,
            },
        },
        (Err(_), None) => placeholder_bias,
    };
    let mut budget = Budget {
        prior_bound: prior,
        bias_bound,
        stand_error,
        noise: noise_entry,
        g_error,
    };
    // Consistency and the drop-one residuals.
    let mut t = 0.0;
    let mut drop_one = vec![(None, None); positions.len()];
    if let (Ok(p), Some(m)) = (&post, &mixed) {
        // The mixed rows: the estimator's own fit first, then the LP over all 4N rows.
        let y = m
            .est
            .measurements(&readings, &p_hat, &d_hat, &m.rotation)
            .unwrap_or_default();
        let theta = m.est.apply(&y);
        let beta = &p.position_bounds;
        let t_fit = (0..y.len())
            .map(|s| {
                let f: f64 = (0..theta.len())
                    .map(|k| m.est.regressor.get(s, k) * theta[k])
                    .sum();
                (y[s] - f).abs() / beta[s]
            })
            .fold(0.0f64, f64::max);
        t = if t_fit <= 1.0 {
            t_fit
        } else {
            let cols: Vec<usize> = (0..theta.len()).collect();
            consistency_cols(&m.est.regressor, &cols, &y, beta)?
        };
        if let Some(d) = &drop {
            let res = d.residuals(&z);
            for s in 0..z.len() {
                drop_one[s] = (res[s], res[s].and(d.bound(s, &beta[..z.len()])));
            }
        }
    } else if let Ok(p) = &post {
        let beta = &p.position_bounds;
        let q = est.apply(&z);
        let t_est = (0..z.len())
            .map(|s| (z[s] - est.fitted(s, &q)).abs() / beta[s])
            .fold(0.0f64, f64::max);
        let t_ls = drop.as_ref().map_or(f64::INFINITY, |d| {
            d.fit_residuals(&z)
                .iter()
                .zip(beta)
                .map(|(e, b)| e.abs() / b)
                .fold(0.0f64, f64::max)
        });
        let t_fit = t_est.min(t_ls);
        t = if t_fit <= 1.0 {
            t_fit
        } else {
            consistency(&est.regressor, &est.identified, &z, beta)?
        };
        if let Some(d) = &drop {
            let res = d.residuals(&z);
            for s in 0..z.len() {
                drop_one[s] = (res[s], res[s].and(d.bound(s, beta)));
            }
        }
        if t > 1.0
            && spec.noise.is_some()
            && let Some(details) = budget.noise.details.as_mut()
        {
            // The Chebyshev residual for the given per-axis pattern.
            let m = spec.noise.map_or(1.0, |n| n.max());
            let pattern: Vec<f64> = c
                .iter()
                .zip(&noise)
                .map(|(cs, d)| {
                    let v = u * cs;
                    (0..3).map(|k| v[k].abs() * d[k] / m).sum::<f64>()
                })
                .collect();
            details.chebyshev_floor =
                Some(consistency(&est.regressor, &est.identified, &z, &pattern)?);
        }
    }
    // The guaranteed set is a property of the data and the budget, not of the point estimate:
    // the bounding estimator's bound is tightest at its own fixed point (where its next update
    // r is zero), reached in a few steps from the point estimate; it is intersected with the
    // bound at the point estimate (docs/method.md 4.14).
    let post_fixed = match (&post, &mixed) {
        (Ok(_), None) => {
            let opts = IterationOptions::default()
                .estimator(est.kind)
                .min_iterations(1)
                .max_iterations(50)
                .tolerance(1e-12);
            iterate_from(&obs, &est, &opts, Some((p_hat, d_hat)))
                .ok()
                .and_then(|(f, _)| {
                    let p = matrix3(&f.model);
                    let d = normalised_bias(&f.model, f.g);
                    bound_at(budget.prior_bound.value, budget.stand_error.value, &p, &d).ok()
                })
        }
        _ => None,
    };
    let per_iteration = match &post {
        Ok(_) => fit
            .iterations
            .iter()
            .map(|rec| {
                let p = matrix3(&rec.model);
                let d = normalised_bias(&rec.model, fit.g);
                bound_at(budget.prior_bound.value, budget.stand_error.value, &p, &d)
                    .map_or([None; PARAM_COUNT], |b| b.half_widths)
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    // The weakly determined parameters, by the bounding estimator's noise factors.
    let weak: Vec<(String, f64)> = (0..PARAM_COUNT)
        .filter(|&j| est.identified[j])
        .map(|j| {
            let f: f64 = (0..est.regressor.rows)
                .map(|s| {
                    est.matrix.get(j, s).abs()
                        * (0..3).map(|k| est.regressor.get(s, k).abs()).sum::<f64>()
                })
                .sum();
            (j, f)
        })
        .filter(|&(j, f)| {
            f > crate::method::plan::WEAK_FACTOR * [1.0, 1.0, 2.0 * 2f64.sqrt()][j / 3]
        })
        .map(|(j, f)| (Param::ALL[j].name().to_string(), f))
        .collect();
    let mut refusal = refusal_of(
        &fit,
        &budget,
        &post,
        spec,
        &|stand: f64| bound_at(budget.prior_bound.value, stand, &p_hat, &d_hat).is_ok(),
        &weak,
    );
    // A given noise bound below the standard error the positions' own samples show.
    if let (Some(given), Some(stat), None) = (spec.noise, statistical(&obs), &refusal) {
        for k in 0..3 {
            let se = stat
                .standard_error
                .iter()
                .map(|v| v[k])
                .fold(0.0f64, f64::max);
            if given.0[k] < se {
                refusal = Some(Refusal {
                    reason: RefusalReason::NoiseBelowScatter {
                        axis: k + 1,
                        given: given.0[k],
                        standard_error: se,
                        supported: stat.worst[k].max(stat.quantisation[k]),
                    },
                    message: format!(
                        "the noise bound {} g' of axis {} is below the standard error {} g' of the position means that their own samples show; the data support a bound of {} g' ({} standard errors; leave the noise out to take it from the data)",
                        short(given.0[k]),
                        k + 1,
                        short(se),
                        short_bound(stat.worst[k].max(stat.quantisation[k])),
                        crate::guarantee::noise::KAPPA
                    ),
                });
                break;
            }
        }
    }
    let rotation_bound = mixed.as_ref().and_then(|_| {
        mixed_at(budget.stand_error.value, &p_hat, &d_hat)
            .ok()
            .map(|(_, r)| r)
    });
    let mixed_out = mixed.clone().map(|mut m| {
        m.rotation_bound = rotation_bound;
        m
    });
    Ok(Assessment {
        fit,
        est,
        ls,
        point,
        budget,
        post,
        refusal,
        per_iteration,
        t,
        drop_one,
        z,
        weights,
        positions,
        noise_given: spec.noise.is_some(),
        mixed: mixed_out,
        post_fixed,
    })
}

/// The first assumption the estimate and its bound contradict, if any (docs/method.md 4.10).
fn refusal_of(
    fit: &Fit,
    budget: &Budget,
    post: &std::result::Result<Posterior, PosteriorFailure>,
    spec: &BudgetSpec,
    contracts_with: &dyn Fn(f64) -> bool,
    weak: &[(String, f64)],
) -> Option<Refusal> {
    let p = match post {
        Err(PosteriorFailure::NotContracting { rho }) => {
            let stand = budget.stand_error.value;
            let supported = (!matches!(budget.stand_error.source, BudgetSource::NotUsed))
                .then(|| {
                    let (mut lo, mut hi) = (0.0, stand);
                    if !contracts_with(lo) {
                        return None;
                    }
                    for _ in 0..30 {
                        let mid = 0.5 * (lo + hi);
                        if contracts_with(mid) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    Some(lo)
                })
                .flatten();
            let from_data = matches!(budget.stand_error.source, BudgetSource::NotUsed);
            let message = if from_data {
                // Directions from the data: their errors are the noise and the remaining
                // calibration error, amplified by the weights of the weakly determined
                // parameters (docs/method.md 4.16).
                let worst = budget.noise.value.iter().copied().fold(0.0f64, f64::max);
                let weak = if weak.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; the weakest parameters on these poses: {} (noise factor; the optimal plan's are 1, 1 and 2.83)",
                        weak.iter()
                            .map(|(n, f)| format!("{n} {}", short_bound(*f)))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                };
                format!(
                    "the bound does not contract (spectral radius {:.3} ≥ 1): with directions from the data their errors are the noise budget ({} g' per axis at most, {}) and the calibration's own remaining error, and these poses' weights amplify them{weak}; more poses, above all ones that tilt the weakly determined axes together, would restore it{}",
                    rho,
                    short_bound(worst),
                    budget.noise.source.describe(),
                    match &budget.noise.source {
                        BudgetSource::FromData {
                            method: DataMethod::LeaveOneOut,
                        } =>
                            " (the noise is the model error the poses show, so longer dwells would not)",
                        BudgetSource::FromData {
                            method: DataMethod::BatchMeans { .. },
                        } =>
                            ", and so would longer dwells (the noise is the scatter of the poses' own samples)",
                        _ => "",
                    }
                )
            } else {
                format!(
                "the bound does not contract: the direction errors are too large for this plan's weights (spectral radius {:.3} ≥ 1 with stand error {} rad and prior a = {}){}",
                rho,
                short_bound(stand),
                short_bound(budget.prior_bound.value),
                match supported {
                    Some(s) => format!(
                        "; with a stand error of at most {} rad it would",
                        crate::io::number::format(
                            s,
                            crate::io::number::Notation::Short,
                            4,
                            crate::io::number::Rounding::Down
                        )
                    ),
                    None =>
                        "; a plan with more positions, or directions measured more precisely, would"
                            .into(),
                }
            )
            };
            return Some(Refusal {
                reason: RefusalReason::NotContracting {
                    rho: *rho,
                    supported_stand_error: supported,
                },
                message,
            });
        }
        Err(PosteriorFailure::OutOfRange) => {
            return Some(Refusal {
                reason: RefusalReason::OutOfRange,
                message: "the remaining error is too large for the bound (the estimate is as far from the data as the calibration itself); check the data".into(),
            });
        }
        Ok(p) => p,
    };
    let a = budget.prior_bound.value;
    // An estimate beyond a given prior, even allowing for its interval.
    for j in 0..PARAM_COUNT {
        let (Some(v), Some(hw)) = (readable_estimate(fit, j), p.half_widths[j]) else {
            continue;
        };
        let name = Param::ALL[j].name();
        let (bound, entry, given, supported) = if j < 3 {
            let b = budget.bias_bound.value;
            let sup = (0..3)
                .filter_map(|i| Some(readable_estimate(fit, i)?.abs() + p.half_widths[i]?))
                .fold(0.0, f64::max);
            (b, "bias_bound", spec.bias_bound.is_some(), sup)
        } else {
            let sup = (3..PARAM_COUNT)
                .filter_map(|i| {
                    Some(prior_needed(
                        i,
                        readable_estimate(fit, i)?.abs() + p.half_widths[i]?,
                    ))
                })
                .fold(0.0, f64::max);
            (
                prior_implied(j, a),
                "prior_bound",
                spec.prior_bound.is_some(),
                sup,
            )
        };
        if given && v.abs() - hw > bound {
            let what = match j {
                0..=2 => format!("{name} {} g'", short(v)),
                _ => format!("{name} {}", short(v)),
            };
            return Some(Refusal {
                reason: RefusalReason::EstimateBeyondPrior {
                    parameter: name.into(),
                    estimate: v,
                    prior: bound,
                    entry: entry.into(),
                    supported,
                },
                message: format!(
                    "the {what} (± {}) lies beyond the bound {} that the prior {entry} = {} allows; the data would support {entry} ≥ {} (give that, or leave {entry} out to take it from the estimate)",
                    short_bound(hw),
                    short_bound(bound),
                    short_bound(if j < 3 { budget.bias_bound.value } else { a }),
                    short_bound(supported * (1.0 + 1e-3))
                ),
            });
        }
    }
    // A half-width beyond its prior says nothing the prior did not.
    for j in 0..PARAM_COUNT {
        let Some(hw) = p.half_widths[j] else { continue };
        let prior = if j < 3 {
            if spec.bias_bound.is_some() {
                budget.bias_bound.value
            } else {
                METHOD_RANGE
            }
        } else {
            prior_implied(j, a)
        };
        if hw > prior {
            return Some(Refusal {
                reason: RefusalReason::Vacuous {
                    parameter: Param::ALL[j].name().into(),
                    half_width: hw,
                    prior,
                },
                message: format!(
                    "the half-width of {} ({}) is beyond its prior bound {}: the interval would say nothing the prior did not; a smaller noise or stand error, or a plan with more positions, would",
                    Param::ALL[j].name(),
                    short_bound(hw),
                    short_bound(prior)
                ),
            });
        }
    }
    None
}

/// The guaranteed intervals wider than [`crate::guarantee::budget::INFORMATIVE`], each with
/// the share of its bound the noise budget takes, the parameter's noise factor on these
/// positions, the budget entry responsible and what would narrow it (docs/method.md 4.16).
fn wide_intervals(
    a: &Assessment,
    p: &Posterior,
    iv: &[Option<[f64; 2]>; PARAM_COUNT],
) -> Vec<crate::guarantee::budget::WideInterval> {
    use crate::guarantee::budget::{INFORMATIVE, WideInterval};
    let e = &a.est.matrix;
    let h = &a.est.regressor;
    let n = h.rows;
    let mut out = Vec::new();
    for j in 0..PARAM_COUNT {
        let Some([lo, hi]) = iv[j] else { continue };
        let half = 0.5 * (hi - lo);
        let limit = INFORMATIVE[j / 3];
        if !(half > limit) {
            continue;
        }
        let name = Param::ALL[j].name();
        let noise: f64 = (0..n).map(|s| e.get(j, s).abs() * p.noise_terms[s]).sum();
        let w = (p.q_bound[j] - p.r[j].abs()).max(1e-300);
        let share = (noise / w).clamp(0.0, 1.0);
        // Per unit per-axis noise: Σ_s |E_js| ‖n_s‖₁.
        let factor: f64 = (0..n)
            .map(|s| {
                e.get(j, s).abs() * (h.get(s, 0).abs() + h.get(s, 1).abs() + h.get(s, 2).abs())
            })
            .sum();
        let optimal = [1.0, 1.0, 2.0 * 2f64.sqrt()][j / 3];
        let unit = if j < 3 {
            " g'"
        } else if j < 6 {
            ""
        } else {
            " rad"
        };
        let geometry = if factor > crate::method::plan::WEAK_FACTOR * optimal / 2.0 {
            match Param::ALL[j].pair() {
                Some((i, l)) => format!(
                    "; the poses determine it {:.0} times worse than the optimal plan would: poses tilting axes {} and {} together (near 45° to the vertical) would narrow it",
                    factor / optimal,
                    i + 1,
                    l + 1
                ),
                None => format!(
                    "; the poses determine it {:.0} times worse than the optimal plan would: poses with axis {} up and down would narrow it",
                    factor / optimal,
                    j % 3 + 1
                ),
            }
        } else {
            String::new()
        };
        let cause = if share >= 0.5 {
            match &a.budget.noise.source {
                BudgetSource::FromData {
                    method: DataMethod::LeaveOneOut,
                } => "the noise budget, which is the model error the poses show (leave-one-out: non-linearity, hysteresis, settling; longer dwells would not narrow it, more poses only through the factor)".to_string(),
                BudgetSource::FromData {
                    method: DataMethod::BatchMeans { .. },
                } => "the noise budget, from the scatter of the poses' own samples (longer dwells would narrow it: the standard error falls as one over the square root of the dwell)".to_string(),
                BudgetSource::FromData {
                    method: DataMethod::Quantisation,
                } => "the noise budget, which is the readings' quantisation step (a finer resolution would narrow it)".to_string(),
                _ => "the noise budget given".to_string(),
            }
        } else if matches!(a.budget.stand_error.source, BudgetSource::NotUsed) {
            "the direction errors, which for directions from the data are the remaining calibration errors themselves (more poses, or a plan, would narrow it)".to_string()
        } else {
            format!(
                "the stand error {} rad and the prior a = {} (a more precise stand would narrow it)",
                short_bound(a.budget.stand_error.value),
                short_bound(a.budget.prior_bound.value)
            )
        };
        out.push(WideInterval {
            parameter: name.into(),
            half_length: half,
            noise_share: share,
            factor,
            message: format!(
                "the interval of {name} is wide (± {}{unit}, informative below {}{unit}): {:.0} % of its bound is {cause}{geometry}",
                short_bound(half),
                short_bound(limit),
                100.0 * share
            ),
        });
    }
    out
}

/// The guaranteed half-widths of an assessment that has a bound and no refusal.
fn guaranteed_of(a: &Assessment) -> Option<Guaranteed> {
    if a.refusal.is_some() {
        return None;
    }
    let p = a.post.as_ref().ok()?;
    let g = a.fit.g;
    // The intersection of the intervals at the point estimate and at the bounding estimator's
    // fixed point; the half-widths are the largest distances from the reported values to it.
    let mut iv = p.intervals;
    let mut hw = p.half_widths;
    if let Some(f) = &a.post_fixed {
        for j in 0..PARAM_COUNT {
            if let (Some([lo, hi]), Some([flo, fhi])) = (iv[j], f.intervals[j]) {
                let (l, h) = (lo.max(flo), hi.min(fhi));
                if l <= h {
                    iv[j] = Some([l, h]);
                }
            }
        }
    }
    // A cross term the fit estimates but the bound leaves to the prior (barely determined by
    // the poses): its interval is the prior's (docs/method.md 4.14).
    let mut by_prior = Vec::new();
    for j in 6..PARAM_COUNT {
        if a.fit.identified[j] && !a.est.identified[j] && a.mixed.is_none() {
            let b = prior_implied(j, a.budget.prior_bound.value);
            iv[j] = Some([-b, b]);
            by_prior.push(j);
        }
    }
    for j in 0..PARAM_COUNT {
        if let (Some([lo, hi]), Some(v)) = (iv[j], readable_estimate(&a.fit, j)) {
            hw[j] = Some((v - lo).max(hi - v).max(0.0));
        }
    }
    let mut wide = if a.mixed.is_none() {
        wide_intervals(a, p, &iv)
    } else {
        Vec::new()
    };
    for &j in &by_prior {
        let name = Param::ALL[j].name();
        let b = 0.5 * iv[j].map_or(0.0, |[lo, hi]| hi - lo);
        wide.retain(|w| w.parameter != name);
        let (i, l) = Param::ALL[j].pair().unwrap_or((0, 1));
        wide.push(crate::guarantee::budget::WideInterval {
            parameter: name.into(),
            half_length: b,
            noise_share: 0.0,
            factor: f64::INFINITY,
            message: format!(
                "the interval of {name} is the prior's (± {} rad, from prior a = {}): the poses barely determine it, so the bound leaves it to the prior (the estimate holds it near the prior's centre); poses tilting axes {} and {} together (near 45° to the vertical) would determine it",
                short_bound(b),
                short_bound(a.budget.prior_bound.value),
                i + 1,
                l + 1
            ),
        });
    }
    Some(Guaranteed {
        intervals: crate::guarantee::budget::GuaranteedIntervals {
            bias: [0, 1, 2].map(|i| iv[i].map(|[lo, hi]| [lo * g, hi * g])),
            scale_error: [3, 4, 5].map(|i| iv[i]),
            skew_rad: [6, 7, 8].map(|i| iv[i]),
        },
        wide,
        bounding_estimator: if a.mixed.is_some() {
            Estimator::Minimax
        } else {
            a.est.kind
        },
        bias: [0, 1, 2].map(|i| hw[i].map(|v| v * g)),
        scale_error: [3, 4, 5].map(|i| hw[i]),
        skew_rad: [6, 7, 8].map(|i| hw[i]),
        kind: GuaranteeKind::APosteriori,
        statement: GUARANTEE_STATEMENT.into(),
        per_iteration: a.per_iteration.clone(),
        contraction: p.contraction,
    })
}

/// The mounting rotation and the measurements that carried each parameter (docs/method.md
/// 4.12): the mixed estimator's, or the norm for every identified parameter.
fn extras(a: &Assessment) -> (Option<MountingRotation>, [Option<Carrier>; PARAM_COUNT]) {
    match &a.mixed {
        Some(m) => (
            Some(MountingRotation::of(
                &m.rotation,
                m.rotation_bound.filter(|_| a.refusal.is_none()),
            )),
            m.est.carried.map(Some),
        ),
        None => (
            None,
            std::array::from_fn(|j| a.fit.identified[j].then_some(Carrier::Norm)),
        ),
    }
}

/// The fit with its residual bounds and drop-one residuals attached.
fn finish_fit(a: &Assessment) -> Fit {
    let mut fit = a.fit.clone();
    if let (Ok(p), Some(m)) = (&a.post, &a.mixed) {
        // The mixed rows: |((I − R E) ζ)_s| ≤ Σ_t |(I − R E)_st| β_t over all 4N rows.
        let re = m.est.regressor.matmul(&m.est.matrix);
        let rows = re.rows;
        for (s, r) in fit.residuals.iter_mut().enumerate() {
            let bound: f64 = (0..rows)
                .map(|t| {
                    ((if s == t { 1.0 } else { 0.0 }) - re.get(s, t)).abs() * p.position_bounds[t]
                })
                .sum();
            r.bound = Some(bound);
        }
    } else if let Ok(p) = &a.post {
        // The least-squares fit residual of each position and its bound: for any unbiased E,
        // (I − H E) ẑ = (I − H E) ζ, so |((I − H E) ẑ)_s| ≤ Σ_t |(I − H E)_st| β_t.
        let he = a.ls.regressor.matmul(&a.ls.matrix);
        let n = he.rows;
        let q = a.ls.apply(&a.z);
        for (s, r) in fit.residuals.iter_mut().enumerate() {
            let bound: f64 = (0..n)
                .map(|t| {
                    ((if s == t { 1.0 } else { 0.0 }) - he.get(s, t)).abs() * p.position_bounds[t]
                })
                .sum();
            r.fit_residual = a.z[s] - a.ls.fitted(s, &q);
            r.bound = Some(bound);
        }
    }
    for (r, (d, b)) in fit.residuals.iter_mut().zip(&a.drop_one) {
        r.drop_one = *d;
        r.drop_one_bound = *b;
    }
    fit
}

/// Resolve the budget, iterate, bound and check (see the module docs); with
/// `drop_inconsistent` the fit is redone without the positions the check rejects, when the
/// rest still identifies every parameter.
pub fn bound_and_check(
    obs: &Observations,
    spec: &BudgetSpec,
    options: &IterationOptions,
    drop_inconsistent: bool,
) -> Result<Checked> {
    spec.validate()?;
    let full = assess(obs.clone(), options, spec)?;
    let consistent = full.t <= 1.0 || full.post.is_err();
    if consistent {
        let (mounting_rotation, carried_by) = extras(&full);
        return Ok(Checked {
            mounting_rotation,
            carried_by,
            fit: finish_fit(&full),
            guaranteed: guaranteed_of(&full),
            refusal: full.refusal.clone(),
            budget: full.budget.clone(),
            inconsistent_positions: Vec::new(),
            point_estimate: full.point.clone(),
        });
    }
    // The drop-one ranking: positions whose prediction by the others is furthest beyond its
    // bound first.
    let ratio = |a: &Assessment, s: usize| match a.drop_one[s] {
        (Some(r), Some(b)) if b > 0.0 => r.abs() / b,
        _ => 0.0,
    };
    let ident = obs.plan().identifiable();
    let mut dropped: Vec<usize> = Vec::new();
    let mut best_t = full.t;
    let mut current: Option<Assessment> = None;
    while dropped.len() < MAX_DROPPED {
        let base = current.as_ref().unwrap_or(&full);
        let mut order: Vec<usize> = (0..base.positions.len()).collect();
        order.sort_by(|&x, &y| ratio(base, y).total_cmp(&ratio(base, x)));
        let mut best: Option<(usize, Assessment)> = None;
        for &s in order.iter().take(CANDIDATES_PER_STEP) {
            let p = base.positions[s];
            let mut trial = dropped.clone();
            trial.push(p);
            let Ok(reduced) = obs.without_positions(&trial) else {
                continue;
            };
            if reduced.plan().identifiable() != ident {
                continue;
            }
            let Ok(c) = assess(reduced, options, spec) else {
                continue;
            };
            if c.post.is_err() {
                continue;
            }
            if best.as_ref().is_none_or(|(_, b)| c.t < b.t) {
                best = Some((p, c));
            }
        }
        let Some((p, c)) = best else { break };
        if c.t >= best_t {
            break;
        }
        best_t = c.t;
        dropped.push(p);
        let done = c.t <= 1.0;
        current = Some(c);
        if done {
            break;
        }
    }
    let restored = best_t <= 1.0;
    let index_of = |p: usize| full.positions.iter().position(|&x| x == p);
    let mut inconsistent_positions: Vec<InconsistentPosition> = if restored {
        dropped
            .iter()
            .map(|&p| {
                let s = index_of(p).unwrap_or(0);
                let (r, b) = full.drop_one[s];
                InconsistentPosition {
                    position: p,
                    residual: r.unwrap_or(f64::NAN),
                    bound: b.unwrap_or(f64::NAN),
                    dropped: drop_inconsistent,
                }
            })
            .collect()
    } else {
        (0..full.positions.len())
            .filter(|&s| ratio(&full, s) > 1.0)
            .map(|s| InconsistentPosition {
                position: full.positions[s],
                residual: full.drop_one[s].0.unwrap_or(f64::NAN),
                bound: full.drop_one[s].1.unwrap_or(f64::NAN),
                dropped: false,
            })
            .collect()
    };
    if inconsistent_positions.is_empty() {
        // Inconsistent as a whole without a single culprit.
        inconsistent_positions = (0..full.positions.len())
            .map(|s| InconsistentPosition {
                position: full.positions[s],
                residual: full.drop_one[s].0.unwrap_or(f64::NAN),
                bound: full.drop_one[s].1.unwrap_or(f64::NAN),
                dropped: false,
            })
            .collect();
    }
    if let (true, true, Some(c)) = (restored, drop_inconsistent, current.as_ref()) {
        let (mounting_rotation, carried_by) = extras(c);
        return Ok(Checked {
            mounting_rotation,
            carried_by,
            fit: finish_fit(c),
            guaranteed: guaranteed_of(c),
            refusal: c.refusal.clone(),
            budget: c.budget.clone(),
            inconsistent_positions,
            point_estimate: c.point.clone(),
        });
    }
    let list = inconsistent_positions
        .iter()
        .map(|p| p.position.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let refusal = if full.noise_given && !restored {
        let given = full.budget.noise.value.iter().copied().fold(0.0, f64::max);
        let floor = full
            .budget
            .noise
            .details
            .as_ref()
            .and_then(|d| d.chebyshev_floor)
            .unwrap_or(given * full.t);
        Refusal {
            reason: RefusalReason::NoiseContradicted { given, floor },
            message: format!(
                "the data contradict the noise bound {} g': no parameter vector explains every position within it (the Chebyshev residual needs at least {} g'; positions furthest beyond: {list}); give a noise bound of at least that, or leave it out to take it from the data",
                short_bound(given),
                short_bound(floor)
            ),
        }
    } else {
        Refusal {
            reason: RefusalReason::InconsistentPositions {
                positions: inconsistent_positions.iter().map(|p| p.position).collect(),
            },
            message: format!(
                "position(s) {list} are inconsistent with the budget{}; check them on the stand, or recalibrate without them (--drop-inconsistent)",
                if restored {
                    " (the other positions are consistent without them)"
                } else {
                    ""
                }
            ),
        }
    };
    let _ = &full.weights;
    let _ = &full.z;
    let (mounting_rotation, carried_by) = extras(&full);
    Ok(Checked {
        mounting_rotation,
        carried_by,
        fit: finish_fit(&full),
        guaranteed: None,
        refusal: Some(refusal),
        budget: full.budget.clone(),
        inconsistent_positions,
        point_estimate: full.point.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::plan::{Plan, regressor_matrix};
    use nalgebra::Vector3;

    /// The dual screen against the LPs it spares: wherever it says the vector rows are idle,
    /// the LP over both kinds of rows gives no bound 1 % below the norm rows' alone; and on a
    /// stand rough enough for the vector rows to bring nothing it spares every LP.
    #[test]
    fn the_dual_screen_spares_only_lps_that_bring_nothing() {
        let mut spared_somewhere = false;
        let mut solved_somewhere = false;
        for plan in [Plan::optimal18(), Plan::six()] {
            let dirs: Vec<Vector3<f64>> = plan
                .directions()
                .iter()
                .map(|d| Vector3::from(*d))
                .collect();
            let n = dirs.len();
            let noise = vec![[1e-5, 2e-5, 1e-5]; n];
            let ident = plan.identifiable();
            if !ident.iter().all(|&b| b) {
                continue;
            }
            let cols: Vec<usize> = (0..PARAM_COUNT).collect();
            let h = regressor_matrix(&dirs).select_columns(&cols);
            let reg = crate::method::vector::stacked_regressor(&dirs);
            for stand in [1e-7, 1e-6, 5e-6, 2e-5, 1e-4, 1e-3, 1.7e-2] {
                let w = crate::method::vector::row_bounds(&dirs, &noise, stand);
                let wmax = w[..n].iter().copied().fold(0.0f64, f64::max);
                let ws: Vec<f64> = w[..n].iter().map(|v| v / wmax).collect();
                let scaled: Vec<f64> = w.iter().map(|v| v / wmax).collect();
                let mixed = MixedEstimator::build_v(&dirs, &noise, stand).unwrap();
                let mut all_idle = true;
                for j in 0..PARAM_COUNT {
                    let (_, y, v, _, _) =
                        crate::method::minimax::solve_one(&h, &cols, j, &ws, &[], "test").unwrap();
                    let idle = vector_rows_idle(&reg, j, v, &y, &scaled);
                    if idle {
                        assert!(
                            mixed.lp_bounds[j] >= 0.99 * v * wmax,
                            "{} ν̄ {stand}: parameter {j} screened out, but the mixed LP gives {} against {}",
                            plan.name(),
                            mixed.lp_bounds[j],
                            v * wmax
                        );
                    }
                    all_idle &= idle;
                }
                if all_idle {
                    spared_somewhere = true;
                } else {
                    solved_somewhere = true;
                }
            }
        }
        assert!(spared_somewhere, "the screen never spares the mixed LPs");
        assert!(solved_somewhere, "the screen always spares the mixed LPs");
    }
}
