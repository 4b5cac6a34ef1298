//! The calibrated triad model and the calibration result.
//!
//! The model is A' = (I + Z) f + Δ0 in the computational frame Op* (MATH.md (2.5)): I + Z is
//! symmetric and (I + Z)² = G is the rotation-invariant Gram matrix of MATH.md (1.5). Scale
//! errors and skew angles come from G exactly (MATH.md (1.6)); the run-time correction is
//! f = (I + Z)⁻¹ (A' − Δ0).
//!
//! Entry points: [`TriadModel`] ([`TriadModel::correct`], [`Corrector`]), [`Calibration`].

use crate::estimate::Estimator;
use crate::param::{PARAM_COUNT, gram_to_scale_skew};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A calibrated accelerometer triad: everything a navigation stack needs at run time.
///
/// `correct(a)` turns a raw reading `a` (any unit, the same as `bias`) into the specific force
/// in the computational frame Op* of the block, in the same unit:
/// `f = matrix⁻¹ (a − bias)`. Op* is the block-fixed frame closest to the sensitive axes
/// (MATH.md 2.4); each pair of axes is tilted symmetrically by half its skew angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TriadModel {
    /// Bias Δ0 in the reading unit.
    pub bias: [f64; 3],
    /// The symmetric matrix I + Z, row-major (dimensionless).
    pub matrix: [[f64; 3]; 3],
}

impl TriadModel {
    /// The ideal triad: no bias, identity matrix.
    pub fn identity() -> TriadModel {
        TriadModel {
            bias: [0.0; 3],
            matrix: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        }
    }

    /// From the normalised estimates of the iteration: P = I + Z and Δ̃ = Δ0/g'.
    pub fn from_normalised(p: &Matrix3<f64>, bias_normalised: &Vector3<f64>, g: f64) -> TriadModel {
        let mut m = [[0.0; 3]; 3];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = p[(i, j)];
            }
        }
        let b = bias_normalised * g;
        TriadModel {
            bias: [b.x, b.y, b.z],
            matrix: m,
        }
    }

    /// I + Z as a matrix.
    pub fn matrix3(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.matrix[i][j])
    }

    /// The Gram matrix G = (I + Z)².
    pub fn gram(&self) -> Matrix3<f64> {
        let p = self.matrix3();
        p * p
    }

    /// Scale errors k_i = √G_ii − 1 (relative to g', MATH.md 8).
    pub fn scale_errors(&self) -> [f64; 3] {
        gram_to_scale_skew(&self.gram()).0
    }

    /// Skew angles φ12, φ13, φ23 in rad (MATH.md 1.2 sign: positive when splayed beyond 90°).
    pub fn skew_rad(&self) -> [f64; 3] {
        gram_to_scale_skew(&self.gram()).1
    }

    /// A run-time corrector with the inverse matrix precomputed; `None` if the matrix is
    /// singular (never for a calibrated model).
    pub fn corrector(&self) -> Option<Corrector> {
        let inv = self.matrix3().try_inverse()?;
        Some(Corrector {
            inverse: inv,
            bias: Vector3::from(self.bias),
        })
    }

    /// The specific force (reading unit, frame Op*) for one raw reading:
    /// (I + Z)⁻¹ (reading − bias). Returns NaNs if the matrix is singular.
    pub fn correct(&self, reading: [f64; 3]) -> [f64; 3] {
        match self.corrector() {
            Some(c) => c.correct(reading),
            None => [f64::NAN; 3],
        }
    }
}

/// A [`TriadModel`] prepared for correcting many readings: f = (I + Z)⁻¹ (a − Δ0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corrector {
    inverse: Matrix3<f64>,
    bias: Vector3<f64>,
}

impl Corrector {
    /// Correct one reading.
    #[inline]
    pub fn correct(&self, reading: [f64; 3]) -> [f64; 3] {
        let f = self.inverse * (Vector3::from(reading) - self.bias);
        [f.x, f.y, f.z]
    }

    /// Correct readings in place.
    pub fn correct_in_place(&self, readings: &mut [[f64; 3]]) {
        for r in readings {
            *r = self.correct(*r);
        }
    }
}

/// The calibrated parameters at one iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameters {
    /// Biases in the reading unit.
    pub bias: [f64; 3],
    /// Scale errors k_i (relative to g').
    pub scale_error: [f64; 3],
    /// Skew angles φ12, φ13, φ23 (rad); `None` where the plan does not identify them.
    pub skew_rad: [Option<f64>; 3],
}

impl Parameters {
    /// The parameters of a model; skew angles the plan does not identify are `None`.
    pub fn of(model: &TriadModel, identified: &[bool; PARAM_COUNT]) -> Parameters {
        let (k, phi) = gram_to_scale_skew(&model.gram());
        Parameters {
            bias: model.bias,
            scale_error: k,
            skew_rad: [0, 1, 2].map(|p| identified[6 + p].then_some(phi[p])),
        }
    }
}

/// One iteration of the procedure (MATH.md 5.2, generalised as in MATH.md 8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// 1-based iteration number.
    pub iteration: usize,
    /// Size of the update: the largest change of an entry of I + Z or of Δ0/g'.
    pub update: f64,
    /// RMS of the norm measurements z this iteration saw (after correcting by the previous
    /// estimate), dimensionless.
    pub z_rms: f64,
    /// The estimate after this iteration.
    pub parameters: Parameters,
    /// The model after this iteration.
    pub model: TriadModel,
}

/// The per-position residuals of a calibration, dimensionless (relative to g').
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositionResidual {
    /// 1-based position number.
    pub position: usize,
    /// |A'/g'| − 1 before calibration.
    pub norm_error_before: f64,
    /// |f/g'| − 1 after calibration, f the corrected reading.
    pub norm_error_after: f64,
    /// The final norm measurement minus what the final estimate explains, z − H(n) q̂.
    pub fit_residual: f64,
    /// The guaranteed bound on |fit_residual| for consistent data (noise plus the position's
    /// second-order residual bound), when a budget was given.
    #[serde(default)]
    pub bound: Option<f64>,
}

/// The a-priori error budget a guaranteed interval assumes (all relative to g', angles in rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PriorBudget {
    /// Bound a on every entry of the block's error matrix X (|x_ij| ≤ a).
    pub prior_bound: f64,
    /// Bound b on |Δ0_i|/g'.
    pub bias_bound: f64,
    /// Bound ν̄ on each component of the unknown stand (orientation) error, per position.
    pub stand_error: f64,
    /// Bound δ̄ on each accelerometer's noise of a position mean, in g'.
    pub noise: f64,
    /// Bound ε̄_g on |g' − g|/g'.
    pub g_error: f64,
}

impl Default for PriorBudget {
    /// The paper's budget (MATH.md 0.6): a = b = ν̄ = 2e-2, δ̄ = 1e-5, ε̄_g = 1e-4.
    fn default() -> Self {
        PriorBudget {
            prior_bound: 2e-2,
            bias_bound: 2e-2,
            stand_error: 2e-2,
            noise: 1e-5,
            g_error: 1e-4,
        }
    }
}

/// Guaranteed half-widths of the intervals around the reported parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Guaranteed {
    /// Biases, in the reading unit.
    pub bias: [Option<f64>; 3],
    /// Scale errors (relative to g'; includes ε̄_g).
    pub scale_error: [Option<f64>; 3],
    /// Skew angles (rad).
    pub skew_rad: [Option<f64>; 3],
    /// The budget assumed.
    pub budget: PriorBudget,
    /// `a-priori` (from the budget alone) or `a-posteriori` (the estimate plus its bound in
    /// place of the prior bounds).
    pub kind: String,
    /// What exactly is guaranteed.
    pub statement: String,
    /// The half-widths after each iteration, first to last (normalised: bias in g').
    pub per_iteration: Vec<[Option<f64>; 9]>,
}

/// A position the consistency check found incompatible with the budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InconsistentPosition {
    /// 1-based position number.
    pub position: usize,
    /// Its fit residual (dimensionless, relative to g').
    pub residual: f64,
    /// The bound the residual exceeds.
    pub bound: f64,
    /// Whether the calibration was redone without it.
    pub dropped: bool,
}

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stop {
    /// The update fell below the tolerance.
    Converged,
    /// A fixed number of iterations was asked for and done.
    FixedCount,
    /// The maximum number of iterations was reached with the update still above tolerance.
    MaxIterations,
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// The run-time model.
    pub model: TriadModel,
    /// The final parameters.
    pub parameters: Parameters,
    /// Which of the 9 parameters (MATH.md 2.2 order) were estimated.
    pub identified: [bool; PARAM_COUNT],
    /// The estimator used.
    pub estimator: Estimator,
    /// Every iteration, first to last.
    pub iterations: Vec<IterationRecord>,
    /// Why the iteration stopped.
    pub stop: Stop,
    /// Per-position residuals.
    pub residuals: Vec<PositionResidual>,
    /// The plan's name.
    pub plan: String,
    /// g', the local gravity in the reading unit.
    pub g: f64,
    /// Guaranteed intervals, when an a-priori budget was given.
    #[serde(default)]
    pub guaranteed: Option<Guaranteed>,
    /// Positions the consistency check rejected (empty when consistent or not checked).
    #[serde(default)]
    pub inconsistent_positions: Vec<InconsistentPosition>,
}

impl Calibration {
    /// Whether the iteration converged (or ran the fixed number of iterations asked for).
    pub fn converged(&self) -> bool {
        self.stop != Stop::MaxIterations
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correct_inverts_the_model() {
        let p = Matrix3::new(1.01, 0.003, -0.002, 0.003, 0.99, 0.001, -0.002, 0.001, 1.02);
        let model = TriadModel::from_normalised(&p, &Vector3::new(0.01, -0.02, 0.005), 9.81);
        let f = Vector3::new(1.0, -2.0, 9.0);
        let a = p * f + Vector3::from(model.bias);
        let back = model.correct([a.x, a.y, a.z]);
        for k in 0..3 {
            assert!((back[k] - f[k]).abs() < 1e-13);
        }
        let json = serde_json::to_string(&model).unwrap();
        let again: TriadModel = serde_json::from_str(&json).unwrap();
        assert_eq!(again, model);
    }
}
