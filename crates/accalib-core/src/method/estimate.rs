//! Linear estimators q̂ = E z of the parameter vector from the norm measurements (docs/method.md 3, 4):
//! the closed form of docs/method.md (3.1) made unbiased for the actual directions,
//! E = (L H(n))⁻¹ L (docs/method.md (3.2)); least squares E = H(n)⁺ for any other plan; and the
//! minimax estimator whose rows are the LP weights of docs/method.md (4.1) (see [`crate::guarantee::plan_bounds`]).
//!
//! Entry points: [`Estimator`], [`LinearEstimator::build`], [`LinearEstimator::apply`].

use crate::error::{Error, Result};
use crate::method::param::{PARAM_COUNT, Param};
use crate::method::plan::{
    CachedEstimator, Plan, RANK_TOLERANCE, identifiable_parameters, regressor_matrix,
};
use crate::numerics::linalg::DenseMatrix;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Which estimator gives the point estimate. The guaranteed intervals do not depend on it: they
/// are those of the guaranteed (minimax) estimator evaluated at the point estimate
/// (docs/method.md 4.9, 4.14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Estimator {
    /// The default: least squares on the norm relation, every pose weighed alike, iterated to
    /// convergence, with the cross terms the poses barely determine held at the prior's centre
    /// (orthogonal axes) instead of fitted to noise (docs/method.md 4.14). The most accurate on
    /// unseen poses of the estimators measured (docs/method.md 4.15).
    #[default]
    #[serde(
        rename = "regularised-least-squares",
        alias = "regularized-least-squares"
    )]
    Regularised,
    /// As [`Estimator::Regularised`], with each pose weighed by the noise its own samples show
    /// besides the model error the poses share, 1/(σ_s² + τ²) (docs/method.md 4.14): the best
    /// linear unbiased weights when the poses' errors are their own white noise; on the real
    /// sessions measured the shared model error dominates and the weights cost accuracy
    /// (docs/method.md 4.15).
    #[serde(rename = "weighted-least-squares")]
    Weighted,
    /// The closed form of docs/method.md (3.1), optimal in the guaranteed sense for the 18-position
    /// plan (and the six-position plan); plans without a closed form fall back to least squares
    /// and the result says so.
    Closed,
    /// Least squares on the actual regressor: better on average for i.i.d. noise, worse in the
    /// guaranteed sense (docs/method.md 4.4).
    LeastSquares,
    /// The optimal guaranteed estimator from the LP of docs/method.md (4.1), for any plan.
    Minimax,
}

impl Estimator {
    /// The spelling used in options, files and the CLI.
    pub fn as_str(self) -> &'static str {
        match self {
            Estimator::Regularised => "regularised-least-squares",
            Estimator::Weighted => "weighted-least-squares",
            Estimator::Closed => "closed",
            Estimator::LeastSquares => "least-squares",
            Estimator::Minimax => "minimax",
        }
    }
}

impl fmt::Display for Estimator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Estimator {
    type Err = Error;
    fn from_str(s: &str) -> Result<Estimator> {
        match s.trim().to_ascii_lowercase().replace('_', "-").as_str() {
            "regularised-least-squares"
            | "regularized-least-squares"
            | "regularised"
            | "regularized"
            | "auto"
            | "default" => Ok(Estimator::Regularised),
            "weighted" | "weighted-least-squares" => Ok(Estimator::Weighted),
            "closed" | "closed-form" => Ok(Estimator::Closed),
            "least-squares" | "lstsq" | "ls" => Ok(Estimator::LeastSquares),
            "minimax" => Ok(Estimator::Minimax),
            other => Err(Error::InvalidOption {
                option: "estimator".into(),
                reason: format!(
                    "unknown estimator `{other}`; choose regularised-least-squares (the default), weighted-least-squares, least-squares, minimax or closed"
                ),
            }),
        }
    }
}

/// A linear estimator for one set of directions: q̂ = E z, rows of unidentified parameters zero.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearEstimator {
    /// The estimator actually used (the closed form falls back to least squares).
    pub kind: Estimator,
    /// Which parameters are estimated.
    pub identified: [bool; PARAM_COUNT],
    /// E, 9 × N.
    pub(crate) matrix: DenseMatrix,
    /// The regressor H(n) of the actual directions, N × 9.
    pub(crate) regressor: DenseMatrix,
    /// The relative per-axis noise bounds the minimax rows weigh the positions with.
    pub(crate) axes: [f64; 3],
}

fn names(params: impl Iterator<Item = usize>) -> Vec<String> {
    params
        .filter_map(Param::from_index)
        .map(|p| p.name().to_string())
        .collect()
}

impl LinearEstimator {
    /// Build the estimator for a plan's identified parameters and the actual directions of the
    /// specific force (`directions[s]` for plan position s + 1, unit vectors in stand
    /// coordinates).
    pub fn build(plan: &Plan, directions: &[[f64; 3]], kind: Estimator) -> Result<LinearEstimator> {
        let d: Vec<Vector3<f64>> = directions.iter().map(|n| Vector3::from(*n)).collect();
        Self::build_v(plan, &d, kind)
    }

    /// [`LinearEstimator::build`] on vectors.
    pub(crate) fn build_v(
        plan: &Plan,
        directions: &[Vector3<f64>],
        kind: Estimator,
    ) -> Result<LinearEstimator> {
        Self::build_weighted(plan, directions, kind, [1.0; 3])
    }

    /// [`LinearEstimator::build_v`] with relative per-axis noise bounds for the minimax rows
    /// (docs/method.md 4.1, per-axis budgets).
    pub(crate) fn build_weighted(
        plan: &Plan,
        directions: &[Vector3<f64>],
        kind: Estimator,
        axes: [f64; 3],
    ) -> Result<LinearEstimator> {
        if kind == Estimator::Closed && directions == plan.unit_vectors() {
            // The nominal directions: the estimator does not depend on the data, so the plan
            // builds it once (docs/method.md 8).
            let c = plan.nominal_estimator(|| {
                let e = Self::with_rows(plan, directions, plan.closed_form(), kind)?;
                Ok(CachedEstimator {
                    closed: e.kind == Estimator::Closed,
                    matrix: e.matrix,
                    regressor: e.regressor,
                })
            })?;
            return Ok(LinearEstimator {
                kind: if c.closed {
                    Estimator::Closed
                } else {
                    Estimator::LeastSquares
                },
                identified: plan.identifiable(),
                matrix: c.matrix.clone(),
                regressor: c.regressor.clone(),
                axes,
            });
        }
        if matches!(
            kind,
            Estimator::LeastSquares | Estimator::Weighted | Estimator::Regularised
        ) && directions == plan.unit_vectors()
        {
            // Least squares at the nominal directions: the plan builds it once.
            let c = plan.nominal_least_squares(|| {
                let e = Self::with_rows(plan, directions, None, Estimator::LeastSquares)?;
                Ok(CachedEstimator {
                    closed: false,
                    matrix: e.matrix,
                    regressor: e.regressor,
                })
            })?;
            return Ok(LinearEstimator {
                kind,
                identified: plan.identifiable(),
                matrix: c.matrix.clone(),
                regressor: c.regressor.clone(),
                axes,
            });
        }
        let l = match kind {
            Estimator::Closed => plan.closed_form(),
            Estimator::LeastSquares | Estimator::Weighted | Estimator::Regularised => None,
            // The nominal directions: the rows depend on the plan and the weights only.
            Estimator::Minimax if directions == plan.unit_vectors() => {
                Some(plan.nominal_minimax(axes, || {
                    crate::method::minimax::minimax_rows(plan, directions, axes)
                })?)
            }
            Estimator::Minimax => Some(crate::method::minimax::minimax_rows(
                plan, directions, axes,
            )?),
        };
        let mut e = Self::with_rows(plan, directions, l, kind)?;
        e.axes = axes;
        if matches!(kind, Estimator::Weighted | Estimator::Regularised) {
            // The linear part of the regularised estimate (its weights and shrinkage follow the
            // data each iteration, docs/method.md 4.14): plain least squares.
            e.kind = kind;
        }
        Ok(e)
    }

    /// Build from given rows L (9 × N, or `None` for least squares): E = (L_J H_J)⁻¹ L_J.
    pub(crate) fn with_rows(
        plan: &Plan,
        directions: &[Vector3<f64>],
        rows: Option<DenseMatrix>,
        kind: Estimator,
    ) -> Result<LinearEstimator> {
        Self::with_rows_for(plan, directions, rows, kind, plan.identifiable())
    }

    /// [`LinearEstimator::with_rows`] on the identified columns `ident` (a subset of the
    /// plan's): the others are left to the prior, as the cross terms a plan does not identify
    /// (docs/method.md 4.9, 4.14).
    pub(crate) fn with_rows_for(
        plan: &Plan,
        directions: &[Vector3<f64>],
        rows: Option<DenseMatrix>,
        kind: Estimator,
        ident: [bool; PARAM_COUNT],
    ) -> Result<LinearEstimator> {
        if directions.len() != plan.len() {
            return Err(Error::CountMismatch {
                what: "number of directions".into(),
                expected: plan.len(),
                found: directions.len(),
                hint: "give one direction per plan position".into(),
            });
        }
        let missing_core: Vec<usize> = (0..6).filter(|&j| !ident[j]).collect();
        if !missing_core.is_empty() {
            return Err(Error::NotIdentifiable {
                parameters: names(missing_core.into_iter()),
                reason: format!(
                    "plan `{}` cannot determine them (rank of H(n) is {}); biases and scale errors need each axis both up and down",
                    plan.name(),
                    plan.rank()
                ),
            });
        }
        let cols: Vec<usize> = (0..PARAM_COUNT).filter(|&j| ident[j]).collect();
        let h = regressor_matrix(directions);
        let hj = h.select_columns(&cols);
        let n = plan.len();
        let not_identified = || {
            let (actual, _) = identifiable_parameters(directions);
            let lost: Vec<usize> = cols.iter().copied().filter(|&j| !actual[j]).collect();
            let lost = if lost.is_empty() { cols.clone() } else { lost };
            Error::NotIdentifiable {
                parameters: names(lost.into_iter()),
                reason: "the actual directions of the positions do not determine them (duplicated positions, or positions far from the plan); check the directions or repeat the missing positions".into(),
            }
        };
        // The actual directions must identify what the plan identifies: the smallest singular
        // value of H_J relative to the largest above RANK_TOLERANCE.
        let well_conditioned =
            |s: &[f64]| s.last().is_some_and(|&smin| smin > RANK_TOLERANCE * s[0]);
        let (ej, kind) = match rows {
            Some(l) => {
                let mut lj = DenseMatrix::zeros(cols.len(), n);
                for (r, &j) in cols.iter().enumerate() {
                    lj.data[r * n..(r + 1) * n].copy_from_slice(l.row(j));
                }
                let m = lj.matmul(&hj);
                // Fast path: ‖L_J H_J − I‖∞ < ½ makes L_J H_J invertible with condition below 3,
                // and then H_J has full column rank. Otherwise check the SVD of H_J.
                let k = cols.len();
                let dist = (0..k)
                    .map(|i| {
                        (0..k)
                            .map(|j| (m.get(i, j) - if i == j { 1.0 } else { 0.0 }).abs())
                            .sum::<f64>()
                    })
                    .fold(0.0f64, f64::max);
                if !(dist < 0.5) {
                    let s = hj.singular_values().ok_or_else(not_identified)?;
                    if !well_conditioned(&s) {
                        return Err(not_identified());
                    }
                }
                let e = m.solve(&lj).ok_or_else(|| Error::NotIdentifiable {
                    parameters: names(cols.iter().copied()),
                    reason: "L H(n) is singular for the actual directions; use the least-squares estimator".into(),
                })?;
                (e, kind)
            }
            None => {
                let (p, s) = hj.truncated_pinv(cols.len()).ok_or_else(not_identified)?;
                if !well_conditioned(&s) {
                    return Err(not_identified());
                }
                (p, Estimator::LeastSquares)
            }
        };
        let mut e = DenseMatrix::zeros(PARAM_COUNT, n);
        for (r, &j) in cols.iter().enumerate() {
            e.data[j * n..(j + 1) * n].copy_from_slice(ej.row(r));
        }
        Ok(LinearEstimator {
            kind,
            identified: ident,
            matrix: e,
            regressor: h,
            axes: [1.0; 3],
        })
    }

    /// q̂ = E z.
    pub fn apply(&self, z: &[f64]) -> [f64; PARAM_COUNT] {
        let n = self.matrix.cols;
        let mut q = [0.0; PARAM_COUNT];
        for (j, qj) in q.iter_mut().enumerate() {
            let row = &self.matrix.data[j * n..(j + 1) * n];
            *qj = row.iter().zip(z).map(|(a, b)| a * b).sum();
        }
        q
    }

    /// The weights l (row of E) of one parameter.
    pub fn weights(&self, p: Param) -> &[f64] {
        self.matrix.row(p.index())
    }

    /// Number of positions.
    pub fn positions(&self) -> usize {
        self.matrix.cols
    }

    /// H(n_s) q for position s (0-based): the part of z the estimate explains.
    pub fn fitted(&self, s: usize, q: &[f64; PARAM_COUNT]) -> f64 {
        self.regressor
            .row(s)
            .iter()
            .zip(q)
            .map(|(a, b)| a * b)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn max_abs_diff(a: &DenseMatrix, b: &DenseMatrix) -> f64 {
        a.data
            .iter()
            .zip(&b.data)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn closed_form_on_the_ideal_plan_is_l_itself() {
        let plan = Plan::optimal18();
        let e = LinearEstimator::build_v(&plan, plan.unit_vectors(), Estimator::Closed).unwrap();
        assert_eq!(e.kind, Estimator::Closed);
        assert!(max_abs_diff(&e.matrix, &plan.closed_form().unwrap()) < 1e-15);
    }

    #[test]
    fn estimators_are_unbiased_for_off_plan_directions() {
        let plan = Plan::optimal18();
        let dirs: Vec<Vector3<f64>> = plan
            .unit_vectors()
            .iter()
            .enumerate()
            .map(|(s, n)| {
                let t = 0.05 * ((s as f64) * 1.7).sin();
                let r = nalgebra::Rotation3::new(Vector3::new(t, -0.7 * t, 0.4 * t));
                r * n
            })
            .collect();
        for kind in [Estimator::Closed, Estimator::LeastSquares] {
            let e = LinearEstimator::build_v(&plan, &dirs, kind).unwrap();
            let eh = e.matrix.matmul(&e.regressor);
            for i in 0..9 {
                for j in 0..9 {
                    let t = if i == j { 1.0 } else { 0.0 };
                    assert!(
                        (eh.get(i, j) - t).abs() < 1e-12,
                        "{kind}: EH[{i},{j}] = {}",
                        eh.get(i, j)
                    );
                }
            }
        }
    }

    #[test]
    fn minimax_rows_are_solved_once_per_plan_and_weights() {
        // The twelve-position plan has no closed form: a budget makes it minimax.
        let plan = Plan::twelve();
        let dirs = plan.unit_vectors().to_vec();
        let axes = [1.0, 0.5, 2.0];
        let first =
            LinearEstimator::build_weighted(&plan, &dirs, Estimator::Minimax, axes).unwrap();
        assert_eq!(plan.minimax.len(), 1);
        // A clone (another unit of the batch) reuses the rows.
        let unit = plan.clone();
        let again =
            LinearEstimator::build_weighted(&unit, &dirs, Estimator::Minimax, axes).unwrap();
        assert_eq!(plan.minimax.len(), 1);
        assert_eq!(first, again);
        let fresh = crate::method::minimax::minimax_rows(&plan, &dirs, axes).unwrap();
        assert_eq!(
            plan.nominal_minimax(axes, || unreachable!()).unwrap(),
            fresh
        );
        // Other weights are another budget: solved, and kept beside the first.
        LinearEstimator::build_weighted(&plan, &dirs, Estimator::Minimax, [1.0; 3]).unwrap();
        assert_eq!(plan.minimax.len(), 2);
        // Directions off the plan's are the unit's own: never cached.
        let off: Vec<Vector3<f64>> = dirs
            .iter()
            .map(|n| nalgebra::Rotation3::new(Vector3::new(0.01, 0.0, -0.02)) * n)
            .collect();
        LinearEstimator::build_weighted(&plan, &off, Estimator::Minimax, axes).unwrap();
        assert_eq!(plan.minimax.len(), 2);
        // The cache is bounded (budgets from each unit's data all differ).
        for k in 0..20 {
            let w = [1.0, 1.0 + k as f64 * 0.01, 1.0];
            LinearEstimator::build_weighted(&plan, &dirs, Estimator::Minimax, w).unwrap();
        }
        assert_eq!(plan.minimax.len(), crate::method::plan::MINIMAX_CACHE);
    }

    #[test]
    fn the_nominal_estimator_is_cached_and_equals_a_fresh_build() {
        for plan in [Plan::optimal18(), Plan::six(), Plan::twelve()] {
            let dirs = plan.unit_vectors().to_vec();
            let fresh =
                LinearEstimator::with_rows(&plan, &dirs, plan.closed_form(), Estimator::Closed)
                    .unwrap();
            let first = LinearEstimator::build_v(&plan, &dirs, Estimator::Closed).unwrap();
            assert!(plan.nominal.is_built(), "{}: cache filled", plan.name());
            let again = LinearEstimator::build_v(&plan.clone(), &dirs, Estimator::Closed).unwrap();
            assert_eq!(first, fresh, "{}", plan.name());
            assert_eq!(again, fresh, "{}", plan.name());
        }
        // A failed build fails the same way from the cache.
        let plan = Plan::from_directions("two", &[[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]).unwrap();
        let dirs = plan.unit_vectors().to_vec();
        let a = LinearEstimator::build_v(&plan, &dirs, Estimator::Closed).unwrap_err();
        let b = LinearEstimator::build_v(&plan, &dirs, Estimator::Closed).unwrap_err();
        assert_eq!(a, b);
        assert!(matches!(a, Error::NotIdentifiable { .. }));
    }

    #[test]
    fn twelve_falls_back_to_least_squares() {
        let plan = Plan::twelve();
        let e = LinearEstimator::build_v(&plan, plan.unit_vectors(), Estimator::Closed).unwrap();
        assert_eq!(e.kind, Estimator::LeastSquares);
    }

    #[test]
    fn duplicated_position_names_the_lost_parameters() {
        let plan = Plan::six();
        let mut dirs = plan.unit_vectors().to_vec();
        dirs[1] = dirs[0];
        let err = LinearEstimator::build_v(&plan, &dirs, Estimator::Closed).unwrap_err();
        match err {
            Error::NotIdentifiable { parameters, .. } => {
                assert_eq!(parameters, ["bias_1", "scale_error_1"]);
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn estimator_names_parse() {
        assert_eq!("closed".parse::<Estimator>().unwrap(), Estimator::Closed);
        assert_eq!(
            "least_squares".parse::<Estimator>().unwrap(),
            Estimator::LeastSquares
        );
        assert_eq!("MINIMAX".parse::<Estimator>().unwrap(), Estimator::Minimax);
        let e = "kalman".parse::<Estimator>().unwrap_err();
        assert!(e.to_string().contains("unknown estimator `kalman`"));
    }
}
