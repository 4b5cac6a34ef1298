//! The iterated calibration procedure of docs/method.md 5.2 (steps 1–9), generalised to any number of
//! iterations as in docs/method.md 8, with the Lyapunov step (5.1) or the exact geometric mean (5.2).
//!
//! With P_0 = I and Δ̃_0 = 0, iteration m corrects the readings by the previous estimate,
//! c_s = P_{m−1}⁻¹ (Ã_s − Δ̃_{m−1}), forms z_s = ½(|c_s|² − 1), estimates q = E z and updates
//! * geometric mean: P_m = P_{m−1} (U K U)^{1/2} P_{m−1}, K = I + 2Y, U = P_{m−1}⁻¹, and
//!   Δ̃_m = Δ̃_{m−1} + P_{m−1}² P_m⁻¹ b (the exact bias of 5.2 step 9);
//! * Lyapunov: U Ẑ + Ẑ U = 2(Y + I − U), P_m = I + Ẑ, Δ̃_m = Δ̃_{m−1} + P_{m−1} b (the paper's
//!   formulas; iteration 1 is then the paper-style conversion X^(1)).
//!
//! Entry point: [`iterate`] with [`IterationOptions`].

use crate::error::{Error, Result};
use crate::method::estimate::{Estimator, LinearEstimator};
use crate::method::observe::Observations;
use crate::method::param::{PARAM_COUNT, norm_measurement, split_q};
use crate::method::result::{
    Fit, IterationRecord, Parameters, PositionResidual, Stop, model_from_normalised,
};
use crate::numerics::linalg::{geometric_mean_update, lyapunov_symmetric, symmetrize};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The default cap on the number of iterations (docs/method.md 5.5): far above what a
/// contracting run needs (a factor 0.2 per step from 5e-2 reaches 1e-9 in 11 steps, 0.8 in 80).
pub const DEFAULT_MAX_ITERATIONS: usize = 100;

pub use crate::method::result::METHOD_RANGE;

/// How the symmetric matrix is recovered at each iteration (docs/method.md 5.2 step 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MatrixUpdate {
    /// The exact matrix geometric mean of docs/method.md (5.2): no linearisation.
    #[default]
    GeometricMean,
    /// The Lyapunov equation of docs/method.md (5.1) and the paper's bias formula.
    Lyapunov,
}

/// Options of [`iterate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct IterationOptions {
    /// The point estimator (default [`Estimator::Regularised`], docs/method.md 4.14).
    pub estimator: Estimator,
    /// The matrix-recovery step.
    pub update: MatrixUpdate,
    /// Iterations always done (default 3: the paper's two and the recommended third, docs/method.md 6.3).
    pub min_iterations: usize,
    /// Iterations at most (default 100: the iteration runs to convergence, docs/method.md
    /// 5.5; a run still contracting at the cap is reported as such, not as divergence).
    pub max_iterations: usize,
    /// Stop once the update (largest change of an entry of I + Z or of Δ0/g') is below this
    /// (default 1e-9, three orders below the best noise floor of a real stand).
    pub tolerance: f64,
    /// Re-estimate the directions from the corrected readings before every iteration
    /// (docs/method.md 3.5: no angle information, the `auto` plan). Default false.
    #[serde(default)]
    pub refine_directions: bool,
    /// Parameters held at given values instead of estimated, in q coordinates (docs/method.md
    /// 2.2 order; bias in g', scale entries Y_ii = ½((1 + k_i)² − 1), cross entries 2Y_ij, so a
    /// skew angle held at 0 is 0): for the regularised and weighted least-squares estimators
    /// (docs/method.md 4.14). Default: none held.
    #[serde(default)]
    pub hold: [Option<f64>; crate::method::param::PARAM_COUNT],
}

setters!(IterationOptions {
    estimator: Estimator,
    update: MatrixUpdate,
    min_iterations: usize,
    max_iterations: usize,
    tolerance: f64,
    refine_directions: bool,
    hold: [Option<f64>; crate::method::param::PARAM_COUNT]
});

impl Default for IterationOptions {
    fn default() -> Self {
        IterationOptions {
            estimator: Estimator::default(),
            update: MatrixUpdate::GeometricMean,
            min_iterations: 3,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            tolerance: 1e-9,
            refine_directions: false,
            hold: [None; crate::method::param::PARAM_COUNT],
        }
    }
}

impl IterationOptions {
    /// Exactly `n` iterations of the paper's closed-form estimator (n = 2 is the paper's
    /// procedure, docs/method.md 5.2; plans without a closed form fall back to least squares).
    pub fn fixed_iterations(n: usize) -> Self {
        IterationOptions {
            min_iterations: n,
            max_iterations: n,
            estimator: Estimator::Closed,
            ..Default::default()
        }
    }

    /// Check the options: iteration counts between 1 and 1000, min ≤ max, a positive tolerance,
    /// held values finite and within the method's range, and held only with the least-squares
    /// estimators that support it.
    pub fn validate(&self) -> Result<()> {
        if let Some((j, v)) = self.hold.iter().enumerate().find_map(|(j, v)| {
            v.filter(|v| !(v.is_finite() && v.abs() <= METHOD_RANGE))
                .map(|v| (j, v))
        }) {
            return Err(Error::InvalidOption {
                option: "hold".into(),
                reason: format!(
                    "{} is held at {v}; a held value must be finite and within ±{METHOD_RANGE}",
                    crate::method::param::Param::ALL[j].name()
                ),
            });
        }
        if self.hold.iter().any(Option::is_some)
            && !matches!(self.estimator, Estimator::Regularised | Estimator::Weighted)
        {
            return Err(Error::InvalidOption {
                option: "hold".into(),
                reason: format!(
                    "parameters can be held with the regularised or weighted least-squares estimator, not with {}",
                    self.estimator
                ),
            });
        }
        if self.max_iterations == 0 || self.max_iterations > 1000 {
            return Err(Error::InvalidOption {
                option: "max_iterations".into(),
                reason: format!("must be between 1 and 1000, got {}", self.max_iterations),
            });
        }
        if self.min_iterations == 0 || self.min_iterations > self.max_iterations {
            return Err(Error::InvalidOption {
                option: "min_iterations".into(),
                reason: format!(
                    "must be between 1 and max_iterations ({}), got {}",
                    self.max_iterations, self.min_iterations
                ),
            });
        }
        if !(self.tolerance > 0.0) || !self.tolerance.is_finite() {
            return Err(Error::InvalidOption {
                option: "tolerance".into(),
                reason: format!("must be a positive number, got {}", self.tolerance),
            });
        }
        Ok(())
    }
}

fn max_abs_entry(m: &Matrix3<f64>) -> f64 {
    m.iter().fold(0.0f64, |a, &b| a.max(b.abs()))
}

/// One step of the iteration: from (P_{m−1}, Δ̃_{m−1}) and the z the corrected readings give.
struct Step {
    p: Matrix3<f64>,
    d: Vector3<f64>,
    z: Vec<f64>,
}

fn corrected_z(u: &Matrix3<f64>, d: &Vector3<f64>, a: &[Vector3<f64>], z: &mut Vec<f64>) {
    z.clear();
    z.extend(a.iter().map(|a_s| norm_measurement(&(u * (a_s - d)))));
}

fn step(
    est: &LinearEstimator,
    update: MatrixUpdate,
    p: &Matrix3<f64>,
    d: &Vector3<f64>,
    a: &[Vector3<f64>],
    iteration: usize,
    mut z: Vec<f64>,
) -> Result<Step> {
    let diverged = |upd: f64| Error::Diverged {
        iteration,
        update: upd,
        range: METHOD_RANGE,
    };
    let u = p.try_inverse().ok_or_else(|| diverged(f64::INFINITY))?;
    corrected_z(&u, d, a, &mut z);
    let q = est.apply(&z);
    let (p_new, d_new) = update_from_q(update, p, d, &q, iteration)?;
    Ok(Step {
        p: p_new,
        d: d_new,
        z,
    })
}

/// Step 9 of docs/method.md 5.2: the new (P, Δ̃) from the previous one and the estimate q of
/// the remaining error (shared by the norm and the mixed iteration, docs/method.md 5.6).
pub(crate) fn update_from_q(
    update: MatrixUpdate,
    p: &Matrix3<f64>,
    d: &Vector3<f64>,
    q: &[f64; crate::method::param::PARAM_COUNT],
    iteration: usize,
) -> Result<(Matrix3<f64>, Vector3<f64>)> {
    let diverged = |upd: f64| Error::Diverged {
        iteration,
        update: upd,
        range: METHOD_RANGE,
    };
    let u = p.try_inverse().ok_or_else(|| diverged(f64::INFINITY))?;
    let (b, y) = split_q(q);
    let (p_new, d_new) = match update {
        MatrixUpdate::GeometricMean => {
            let k = Matrix3::identity() + y * 2.0;
            let p_new = geometric_mean_update(p, &k).ok_or_else(|| diverged(f64::INFINITY))?;
            let p_new_inv = p_new.try_inverse().ok_or_else(|| diverged(f64::INFINITY))?;
            (p_new, d + p * p * p_new_inv * b)
        }
        MatrixUpdate::Lyapunov => {
            let w = (y + Matrix3::identity() - u) * 2.0;
            let zhat = lyapunov_symmetric(&u, &w).ok_or_else(|| diverged(f64::INFINITY))?;
            (symmetrize(&(Matrix3::identity() + zhat)), d + p * b)
        }
    };
    if !p_new.iter().chain(d_new.iter()).all(|x| x.is_finite())
        || nalgebra::Cholesky::new(p_new).is_none()
    {
        return Err(diverged(f64::INFINITY));
    }
    Ok((p_new, d_new))
}

/// The stopping rule of the iteration (docs/method.md 5.5), shared by the norm iteration and
/// the mixed one (docs/method.md 5.6): converged when the update is below `tolerance` after at
/// least `min_iterations` (never with a fixed count), diverged when the update grows twice in a
/// row from the third iteration on (and is not at rounding level).
pub(crate) struct StopRule<'a> {
    options: &'a IterationOptions,
    previous: f64,
    growth: usize,
    /// Why the iteration stopped (or will, if it runs to `max_iterations`).
    pub(crate) stop: Stop,
}

impl<'a> StopRule<'a> {
    pub(crate) fn new(options: &'a IterationOptions) -> StopRule<'a> {
        StopRule {
            options,
            previous: f64::INFINITY,
            growth: 0,
            stop: if options.min_iterations == options.max_iterations {
                Stop::FixedCount
            } else {
                Stop::MaxIterations
            },
        }
    }

    /// After iteration `m` with this update: `Ok(true)` when converged (and `stop` says so),
    /// [`Error::Diverged`] when the update grew twice in a row.
    pub(crate) fn after(&mut self, m: usize, update: f64) -> Result<bool> {
        let o = self.options;
        if m >= 3 && update > self.previous && update > 1e3 * o.tolerance {
            self.growth += 1;
            if self.growth >= 2 {
                return Err(Error::Diverged {
                    iteration: m,
                    update,
                    range: METHOD_RANGE,
                });
            }
        } else {
            self.growth = 0;
        }
        self.previous = update;
        if m >= o.min_iterations && update < o.tolerance && o.min_iterations != o.max_iterations {
            self.stop = Stop::Converged;
            return Ok(true);
        }
        Ok(false)
    }
}

/// Iterate on observations: the procedure of docs/method.md 5.2.
///
/// Returns the model, the parameters, the per-iteration trace and the per-position residuals.
/// Stops when the update is below `tolerance` after at least `min_iterations`, or after
/// `max_iterations` ([`Stop::MaxIterations`], reported, not an error). An update that grows
/// twice in a row, or an estimate outside the method's range, is [`Error::Diverged`].
pub fn iterate(obs: &Observations, options: &IterationOptions) -> Result<Fit> {
    options.validate()?;
    let plan = obs.plan();
    let directions = obs.unit_vectors();
    let est = LinearEstimator::build_v(plan, &directions, options.estimator)?;
    iterate_with(obs, &est, options)
}

/// [`iterate`] with a prebuilt estimator (its directions must be those of `obs`). For
/// [`Estimator::Weighted`] the estimator only names the kind and the identified parameters:
/// the weighted regression is rebuilt each iteration (docs/method.md 4.14).
pub fn iterate_with(
    obs: &Observations,
    est: &LinearEstimator,
    options: &IterationOptions,
) -> Result<Fit> {
    iterate_from(obs, est, options, None).map(|(fit, _)| fit)
}

/// The steps of an iteration: a fixed linear estimator (rebuilt on refined directions), or the
/// weighted regression of docs/method.md 4.14.
enum Steps<'a> {
    Linear {
        est: &'a LinearEstimator,
        refined: Option<LinearEstimator>,
    },
    Weighted(crate::method::weighted::WeightedSteps),
}

/// The identified parameters the refined directions `dirs` lose (numerically rank deficient).
fn lost_on(dirs: &[Vector3<f64>], identified: &[bool; PARAM_COUNT]) -> Result<()> {
    let (ident, _) = crate::method::plan::identifiable_parameters_with(
        dirs,
        crate::method::plan::DATA_RANK_TOLERANCE,
    );
    let lost: Vec<String> = crate::method::param::Param::ALL
        .iter()
        .filter(|q| identified[q.index()] && !ident[q.index()])
        .map(|q| q.name().to_string())
        .collect();
    if lost.is_empty() {
        return Ok(());
    }
    Err(Error::NotIdentifiable {
        parameters: lost,
        reason: format!(
            "the poses' own directions, corrected by the calibration, do not determine them: H(n) is numerically rank deficient (relative singular value below {:e}; poses only at the six faces, or all in one plane); add poses with two or three axes tilted",
            crate::method::plan::DATA_RANK_TOLERANCE
        ),
    })
}

/// [`iterate_with`] from a starting estimate (P, Δ̃) (the identity and zero when `None`); also
/// returns what the weighted iteration estimated (its model error and the directions it held
/// at the prior's centre) for [`Estimator::Weighted`].
pub(crate) fn iterate_from(
    obs: &Observations,
    est: &LinearEstimator,
    options: &IterationOptions,
    start: Option<(Matrix3<f64>, Vector3<f64>)>,
) -> Result<(Fit, Option<crate::method::weighted::PointEstimate>)> {
    options.validate()?;
    let g = obs.g();
    let a = obs.normalised_readings();
    let (mut p, mut d) = start.unwrap_or((Matrix3::identity(), Vector3::zeros()));
    let mut records: Vec<IterationRecord> = Vec::with_capacity(options.max_iterations);
    let mut rule = StopRule::new(options);
    let mut z = Vec::with_capacity(a.len());
    let identified = est.identified;
    let kind = est.kind;
    let mut steps = if matches!(kind, Estimator::Weighted | Estimator::Regularised) {
        Steps::Weighted(crate::method::weighted::WeightedSteps::new(
            obs,
            kind == Estimator::Weighted,
            true,
            options.hold,
        ))
    } else {
        Steps::Linear { est, refined: None }
    };
    let nominal = obs.unit_vectors();
    let mut dirs = nominal.clone();
    for m in 1..=options.max_iterations {
        let refine = options.refine_directions && (m > 1 || start.is_some());
        if refine {
            dirs = refined_directions(&a, &p, &d);
            lost_on(&dirs, &identified)?;
        }
        let s = match &mut steps {
            Steps::Linear { est, refined } => {
                if refine {
                    let plan = crate::method::plan::Plan::from_directions(
                        obs.plan().name(),
                        &dirs.iter().map(|n| [n.x, n.y, n.z]).collect::<Vec<_>>(),
                    )?;
                    *refined = Some(LinearEstimator::build_weighted(
                        &plan, &dirs, est.kind, est.axes,
                    )?);
                }
                let e = refined.as_ref().unwrap_or(est);
                match step(e, options.update, &p, &d, &a, m, z) {
                    Ok(s) => s,
                    Err(err @ Error::Diverged { .. }) if options.refine_directions => {
                        return Err(weak_directions(&a, &p, &d, e).unwrap_or(err));
                    }
                    Err(err) => return Err(err),
                }
            }
            Steps::Weighted(ws) => {
                let diverged = |upd: f64| Error::Diverged {
                    iteration: m,
                    update: upd,
                    range: METHOD_RANGE,
                };
                let u = p.try_inverse().ok_or_else(|| diverged(f64::INFINITY))?;
                corrected_z(&u, &d, &a, &mut z);
                let q = ws.step(&dirs, &p, &d, &z)?;
                match update_from_q(options.update, &p, &d, &q, m) {
                    Ok((p_new, d_new)) => Step {
                        p: p_new,
                        d: d_new,
                        z,
                    },
                    Err(err @ Error::Diverged { .. }) if options.refine_directions => {
                        return Err(weak_directions(&a, &p, &d, est).unwrap_or(err));
                    }
                    Err(err) => return Err(err),
                }
            }
        };
        let update = max_abs_entry(&(s.p - p)).max((s.d - d).amax());
        let z_rms = (s.z.iter().map(|x| x * x).sum::<f64>() / s.z.len() as f64).sqrt();
        let model = model_from_normalised(&s.p, &s.d, g, m)?;
        records.push(IterationRecord {
            iteration: m,
            update,
            z_rms,
            parameters: Parameters::of(&model, &identified),
            model,
        });
        if max_abs_entry(&(s.p - Matrix3::identity())) > METHOD_RANGE || s.d.amax() > METHOD_RANGE {
            let err = Error::Diverged {
                iteration: m,
                update,
                range: METHOD_RANGE,
            };
            if options.refine_directions
                && let Some(e) = weak_directions(&a, &p, &d, est)
            {
                return Err(e);
            }
            return Err(err);
        }
        let done = rule.after(m, update)?;
        p = s.p;
        d = s.d;
        z = s.z;
        if done {
            break;
        }
    }
    let model = model_from_normalised(&p, &d, g, records.len())?;
    let (final_est, point) = match &steps {
        Steps::Linear { est, refined } => (refined.clone().unwrap_or_else(|| (*est).clone()), None),
        Steps::Weighted(ws) => {
            let dirs = if options.refine_directions {
                refined_directions(&a, &p, &d)
            } else {
                nominal.clone()
            };
            (ws.final_estimator(&dirs)?, Some(ws.point.clone()))
        }
    };
    let residuals = residuals(obs, &a, &p, &d, &final_est);
    Ok((
        Fit {
            parameters: Parameters::of(&model, &identified),
            model,
            identified,
            estimator: kind,
            iterations: records,
            stop: rule.stop,
            residuals,
            plan: obs.plan().name().to_string(),
            g,
        },
        point,
    ))
}

/// With directions from the data, a diverged step is usually a parameter the poses determine
/// too weakly to iterate on (poses only near the six faces): named as not identifiable when
/// the directions' relative singular values show it (below [`WEAK_DIRECTIONS`]).
fn weak_directions(
    a: &[Vector3<f64>],
    p: &Matrix3<f64>,
    d: &Vector3<f64>,
    est: &LinearEstimator,
) -> Option<Error> {
    let dirs = refined_directions(a, p, d);
    let (ident, _) = crate::method::plan::identifiable_parameters_with(&dirs, WEAK_DIRECTIONS);
    let lost: Vec<String> = crate::method::param::Param::ALL
        .iter()
        .filter(|q| est.identified[q.index()] && !ident[q.index()])
        .map(|q| q.name().to_string())
        .collect();
    (!lost.is_empty()).then(|| Error::NotIdentifiable {
        parameters: lost,
        reason: format!(
            "the poses' own directions do not determine them well enough to iterate on (relative singular value of H(n) below {WEAK_DIRECTIONS:e}; the iteration diverged): poses only near the six faces, or near one plane; add poses with two or three axes tilted"
        ),
    })
}

/// Below this relative singular value a diverged iteration on directions from the data is
/// reported as a weakly determined parameter (docs/method.md 3.7).
pub const WEAK_DIRECTIONS: f64 = 5e-2;

/// The directions the corrected readings show: n̂_s = P⁻¹(Ã_s − Δ̃) / |·| (docs/method.md 3.5).
pub(crate) fn refined_directions(
    a: &[Vector3<f64>],
    p: &Matrix3<f64>,
    d: &Vector3<f64>,
) -> Vec<Vector3<f64>> {
    let u = p.try_inverse().unwrap_or_else(Matrix3::identity);
    a.iter().map(|a_s| (u * (a_s - d)).normalize()).collect()
}

fn residuals(
    obs: &Observations,
    a: &[Vector3<f64>],
    p: &Matrix3<f64>,
    d: &Vector3<f64>,
    est: &LinearEstimator,
) -> Vec<PositionResidual> {
    let u = p.try_inverse().unwrap_or_else(Matrix3::identity);
    let mut z = Vec::with_capacity(a.len());
    corrected_z(&u, d, a, &mut z);
    let q = est.apply(&z);
    a.iter()
        .enumerate()
        .map(|(s, a_s)| PositionResidual {
            position: obs.positions()[s].position,
            norm_error_before: a_s.norm() - 1.0,
            norm_error_after: (u * (a_s - d)).norm() - 1.0,
            fit_residual: z[s] - est.fitted(s, &q),
            bound: None,
            drop_one: None,
            drop_one_bound: None,
        })
        .collect()
}
