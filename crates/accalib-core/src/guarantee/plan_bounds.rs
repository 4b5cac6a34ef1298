//! Guaranteed accuracy (docs/method.md 4): for a plan (nominal or actual directions) and a bounded
//! error budget, the best error each parameter's linear estimate can guarantee, the weights l
//! that attain it (docs/method.md (4.1), (4.2)) and the dual certificate (the worst-case parameter
//! vector). The same LP gives the minimax estimator.
//!
//! min Σ_s δ̄_s |l_s| + Σ_k w̄_k |g_kᵀ l|  s.t.  H_Jᵀ l = e_j, over the identified columns J.
//!
//! Entry points: [`PlanBudget`], [`plan_bounds`], [`PlanBounds`]; the minimax estimator's rows come from the same LP ([`crate::method::estimate`]).

use crate::error::{Error, Result};
use crate::method::minimax::solve_one;
use crate::method::param::{PARAM_COUNT, Param};
use crate::method::plan::{Plan, regressor_matrix};
use crate::numerics::lp::LpStatus;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// How the noise of the norm measurement is bounded, in units of g'.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "value", rename_all = "kebab-case")]
pub enum NoiseBound {
    /// One bound δ̄ on the noise of z in every position.
    Scalar(f64),
    /// A bound δ̄ on each accelerometer's noise: position s gets δ̄ ‖n_s‖₁ (docs/method.md 2.2).
    PerAxis(f64),
    /// A bound per position on the noise of z.
    PerPosition(Vec<f64>),
}

/// A systematic error column g with amplitude bound w̄: ξ = δ + g w, |w| ≤ w̄ (docs/method.md 4.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Systematic {
    /// What it is, for reports.
    pub name: String,
    /// The column g (one entry per position).
    pub column: Vec<f64>,
    /// The bound w̄ ≥ 0.
    pub bound: f64,
}

/// An error budget for the bound computation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct PlanBudget {
    /// The noise bound.
    pub noise: NoiseBound,
    /// Bound ε̄_g on the relative error of g', |g' − g|/g' (docs/method.md 4.2, column 1).
    pub g_error: f64,
    /// Further systematic columns.
    #[serde(default)]
    pub systematic: Vec<Systematic>,
}

setters!(PlanBudget { noise: NoiseBound, g_error: f64, systematic: Vec<Systematic> });

impl PlanBudget {
    /// A noise bound and no other error.
    pub fn new(noise: NoiseBound) -> PlanBudget {
        PlanBudget {
            noise,
            g_error: 0.0,
            systematic: Vec::new(),
        }
    }

    /// Per-axis noise δ̄ and no other error.
    pub fn per_axis(noise: f64) -> PlanBudget {
        PlanBudget {
            noise: NoiseBound::PerAxis(noise),
            g_error: 0.0,
            systematic: Vec::new(),
        }
    }

    /// Per-axis noise bounds δ̄_1, δ̄_2, δ̄_3 for a plan: [`PlanBudget::per_axis`] when they are
    /// equal; otherwise position s gets Σ_k |n_sk| δ̄_k on its norm measurement
    /// (docs/method.md 4.1, per-axis budgets), with the plan's nominal directions.
    pub fn per_axis_values(plan: &Plan, noise: [f64; 3]) -> PlanBudget {
        if noise.iter().all(|v| *v == noise[0]) {
            return PlanBudget::per_axis(noise[0]);
        }
        PlanBudget::new(NoiseBound::PerPosition(
            plan.unit_vectors()
                .iter()
                .map(|n| (0..3).map(|k| n[k].abs() * noise[k]).sum())
                .collect(),
        ))
    }

    /// One noise bound δ̄ on z in every position.
    pub fn scalar(noise: f64) -> PlanBudget {
        PlanBudget {
            noise: NoiseBound::Scalar(noise),
            g_error: 0.0,
            systematic: Vec::new(),
        }
    }

    /// Check the budget: a positive noise bound (each of a per-position list), ε̄_g ≥ 0, and
    /// systematic columns with bounds ≥ 0.
    pub fn validate(&self) -> Result<()> {
        let n = match &self.noise {
            NoiseBound::PerPosition(v) => v.len(),
            _ => self.systematic.first().map_or(1, |s| s.column.len()),
        };
        let dirs = vec![Vector3::new(1.0, 0.0, 0.0); n];
        self.position_weights(&dirs).map(|_| ())
    }

    /// The per-position weights δ̄_s for the given directions; validates the budget.
    pub(crate) fn position_weights(&self, directions: &[Vector3<f64>]) -> Result<Vec<f64>> {
        let bad = |option: &str, reason: String| Error::InvalidOption {
            option: option.into(),
            reason,
        };
        let w = match &self.noise {
            NoiseBound::Scalar(d) | NoiseBound::PerAxis(d) => {
                if !(d.is_finite() && *d > 0.0) {
                    return Err(bad(
                        "noise",
                        format!("the noise bound must be a positive number (in g'), got {d}"),
                    ));
                }
                match self.noise {
                    NoiseBound::Scalar(_) => vec![*d; directions.len()],
                    _ => directions.iter().map(|n| d * n.abs().sum()).collect(),
                }
            }
            NoiseBound::PerPosition(v) => {
                if v.len() != directions.len() {
                    return Err(Error::CountMismatch {
                        what: "number of per-position noise bounds".into(),
                        expected: directions.len(),
                        found: v.len(),
                        hint: "give one bound per plan position".into(),
                    });
                }
                if let Some((s, d)) = v
                    .iter()
                    .enumerate()
                    .find(|(_, d)| !(d.is_finite() && **d > 0.0))
                {
                    return Err(bad(
                        "noise",
                        format!(
                            "the noise bound of position {} must be a positive number, got {d}",
                            s + 1
                        ),
                    ));
                }
                v.clone()
            }
        };
        if !(self.g_error.is_finite() && self.g_error >= 0.0) {
            return Err(bad(
                "g_error",
                format!("must be a number ≥ 0, got {}", self.g_error),
            ));
        }
        for s in &self.systematic {
            if s.column.len() != directions.len() || !(s.bound.is_finite() && s.bound >= 0.0) {
                return Err(bad(
                    "systematic",
                    format!(
                        "column `{}` needs one entry per position and a bound ≥ 0",
                        s.name
                    ),
                ));
            }
        }
        Ok(w)
    }
}

/// The guaranteed error of one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamBound {
    /// The parameter.
    pub param: Param,
    /// The guaranteed error of q_j (units of g' for biases, dimensionless otherwise);
    /// `None` when the plan does not identify it.
    pub bound: Option<f64>,
    /// The optimal weights l (one per position; entries below the threshold exactly zero).
    pub weights: Vec<f64>,
    /// The dual certificate: a parameter vector (q order) the data cannot tell from zero
    /// whose j-th component equals the bound (the worst case).
    pub certificate: Vec<f64>,
    /// The solver's status.
    pub status: Option<LpStatus>,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// All bounds of a plan under a budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanBounds {
    /// The plan's name.
    pub plan: String,
    /// The budget assumed.
    pub budget: PlanBudget,
    /// One entry per parameter, q order.
    pub params: Vec<ParamBound>,
}

/// Half-widths of the guaranteed intervals on what users read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReadableBounds {
    /// Biases, in units of g' (multiply by g' for the reading unit).
    pub bias_g: [Option<f64>; 3],
    /// Scale errors (first order: k ≈ y_ii).
    pub scale_error: [Option<f64>; 3],
    /// Skew angles in rad (first order: φ ≈ −(x_ij + x_ji)).
    pub skew_rad: [Option<f64>; 3],
}

impl PlanBounds {
    /// The bound of one parameter.
    pub fn get(&self, p: Param) -> Option<f64> {
        self.params[p.index()].bound
    }

    /// Mapped to biases, scale errors and skew angles.
    pub fn readable(&self) -> ReadableBounds {
        let b = |i: usize| self.params[i].bound;
        ReadableBounds {
            bias_g: [b(0), b(1), b(2)],
            scale_error: [b(3), b(4), b(5)],
            skew_rad: [b(6), b(7), b(8)],
        }
    }

    /// The guaranteed noise factors: bounds divided by the noise level (for scalar and
    /// per-axis budgets).
    pub fn factors(&self) -> Option<[Option<f64>; PARAM_COUNT]> {
        let d = match self.budget.noise {
            NoiseBound::Scalar(d) | NoiseBound::PerAxis(d) => d,
            NoiseBound::PerPosition(_) => return None,
        };
        Some(self.factors_relative_to(d))
    }

    /// The bounds divided by a reference noise level (for per-position budgets, say the
    /// largest of the per-axis bounds they were made from).
    pub fn factors_relative_to(&self, noise: f64) -> [Option<f64>; PARAM_COUNT] {
        std::array::from_fn(|j| self.params[j].bound.map(|b| b / noise))
    }
}

/// The guaranteed errors of every parameter for a plan, at its nominal directions or at the
/// given actual ones (docs/method.md 4.1, 4.2). Parameters the plan does not identify get `None`.
pub fn plan_bounds(
    plan: &Plan,
    directions: Option<&[[f64; 3]]>,
    budget: &PlanBudget,
) -> Result<PlanBounds> {
    let d: Option<Vec<Vector3<f64>>> =
        directions.map(|d| d.iter().map(|n| Vector3::from(*n)).collect());
    plan_bounds_v(plan, d.as_deref(), budget)
}

/// [`plan_bounds`] on vectors.
pub(crate) fn plan_bounds_v(
    plan: &Plan,
    directions: Option<&[Vector3<f64>]>,
    budget: &PlanBudget,
) -> Result<PlanBounds> {
    let dirs = directions.unwrap_or(plan.unit_vectors());
    if dirs.len() != plan.len() {
        return Err(Error::CountMismatch {
            what: "number of directions".into(),
            expected: plan.len(),
            found: dirs.len(),
            hint: "give one direction per plan position".into(),
        });
    }
    let weights = budget.position_weights(dirs)?;
    let mut systematic: Vec<(Vec<f64>, f64)> = Vec::new();
    if budget.g_error > 0.0 {
        systematic.push((vec![1.0; dirs.len()], budget.g_error));
    }
    for s in &budget.systematic {
        if s.bound > 0.0 {
            systematic.push((s.column.clone(), s.bound));
        }
    }
    let ident = plan.identifiable();
    let cols: Vec<usize> = (0..PARAM_COUNT).filter(|&j| ident[j]).collect();
    let h = regressor_matrix(dirs).select_columns(&cols);
    // One LP per parameter, independent of the others: spread over the cores.
    let params = crate::numerics::parallel::map(&Param::ALL, |&p| {
        if !ident[p.index()] {
            return Ok(ParamBound {
                param: p,
                bound: None,
                weights: vec![0.0; dirs.len()],
                certificate: vec![0.0; PARAM_COUNT],
                status: None,
                iterations: 0,
            });
        }
        let what = format!(
            "the guaranteed error of {} (plan `{}`)",
            p.name(),
            plan.name()
        );
        let (l, cert, value, status, iterations) =
            solve_one(&h, &cols, p.index(), &weights, &systematic, &what)?;
        Ok(ParamBound {
            param: p,
            bound: Some(value),
            weights: l,
            certificate: cert,
            status: Some(status),
            iterations,
        })
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    Ok(PlanBounds {
        plan: plan.name().to_string(),
        budget: budget.clone(),
        params,
    })
}

/// determine it (for example a skew angle of the six-position plan).
pub fn param_bound(
    plan: &Plan,
    directions: Option<&[[f64; 3]]>,
    budget: &PlanBudget,
    param: Param,
) -> Result<ParamBound> {
    if !plan.identifiable()[param.index()] {
        return Err(Error::NotIdentifiable {
            parameters: vec![param.name().to_string()],
            reason: format!(
                "plan `{}` (rank {}) cannot determine it; add positions with two axes at 45° to the vertical, as in the optimal 18-position plan",
                plan.name(),
                plan.rank()
            ),
        });
    }
    let all = plan_bounds(plan, directions, budget)?;
    Ok(all.params[param.index()].clone())
}
