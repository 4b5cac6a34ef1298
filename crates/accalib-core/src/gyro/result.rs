//! What the gyro stage returns (docs/method.md 10): the model and the parameters read off it,
//! each static interval, motion and rotation with its residual, the budget with its sources,
//! the guaranteed intervals (none when the data contradict the budget), the consistency check
//! and the white-noise standard errors.
//!
//! Entry point: [`GyroCalibration`].

use crate::gyro::budget::GyroBudgetUsed;
use crate::gyro::input::GyroUnit;
use crate::gyro::options::{GSensitivityStatus, GyroEstimator, GyroMethod};
use crate::gyro::param::GYRO_PARAM_COUNT;
use accalib_model::GyroModel;
use serde::{Deserialize, Serialize};

/// One static interval, as the gyro saw it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticResult {
    /// 1-based number, time order.
    pub interval: usize,
    /// Start and end of the samples used (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// Samples.
    pub samples: usize,
    /// Mean raw gyro reading.
    pub mean: [f64; 3],
    /// Per-axis standard deviation of the raw gyro (raw unit).
    pub spread: [f64; 3],
    /// The measured up direction in the accelerometer's frame.
    pub up: [f64; 3],
    /// The drift statistic: the largest z-score of the two halves' mean difference.
    pub drift: f64,
    /// Whether it was used for the bias (not drifting).
    pub used_for_bias: bool,
    /// The residual of the static fit (raw unit), when used.
    pub residual: Option<[f64; 3]>,
}

/// One motion between two static poses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionResult {
    /// The static interval it starts from (1-based).
    pub from: usize,
    /// The static interval it ends in (1-based).
    pub to: usize,
    /// Start (s): the last sample of `from`.
    pub start_s: f64,
    /// End (s): the first sample of `to`.
    pub end_s: f64,
    /// The angle of the integrated rotation (degrees).
    pub rotation_deg: f64,
    /// The angle between the carried and the measured vertical with the calibration (degrees).
    pub residual_deg: f64,
    /// The same with the nominal scale and axes and the static bias (degrees).
    pub nominal_residual_deg: f64,
    /// The integration-error bound of the motion (rad per component).
    pub integration_error: f64,
}

/// A motion checked with a given calibration ([`crate::gyro::evaluate_motions`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionCheck {
    /// The static interval it starts from (1-based).
    pub from: usize,
    /// The static interval it ends in (1-based).
    pub to: usize,
    /// Start (s): the last sample of `from`.
    pub start_s: f64,
    /// End (s): the first sample of `to`.
    pub end_s: f64,
    /// The angle of the integrated rotation (degrees).
    pub rotation_deg: f64,
    /// The angle between the carried and the measured vertical (degrees).
    pub residual_deg: f64,
}

/// One annotated rotation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RotationResult {
    /// 1-based number.
    pub index: usize,
    /// Its label, if any.
    pub label: Option<String>,
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// The expected angle about the vertical (degrees).
    pub expected_deg: f64,
    /// The calibrated gyro's angle about the measured vertical (degrees).
    pub measured_deg: f64,
    /// The angle between the integrated rate vector and the measured vertical (degrees).
    pub axis_deviation_deg: f64,
}

/// Residual statistics of the fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GyroResiduals {
    /// RMS of the motions' residual angles (degrees), if any motion.
    pub motion_rms_deg: Option<f64>,
    /// The largest motion residual (degrees).
    pub motion_max_deg: Option<f64>,
    /// RMS over the motions with the nominal scale (degrees).
    pub nominal_motion_rms_deg: Option<f64>,
    /// RMS of the rotations' angle errors (degrees), if any rotation.
    pub rotation_rms_deg: Option<f64>,
    /// RMS of the static fit's residuals per axis (raw unit).
    pub static_rms: [f64; 3],
}

/// The first-order guaranteed half-widths (docs/method.md 10.7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GyroIntervals {
    /// Biases (raw unit).
    pub bias: [f64; 3],
    /// Scale errors.
    pub scale_error: [f64; 3],
    /// Cross-axis terms, in the order of [`GyroCalibration::cross_axis`].
    pub cross_axis: [f64; 6],
    /// Every entry of X_g, indexed by [`crate::gyro::GyroParam`].
    pub matrix_error: [f64; GYRO_PARAM_COUNT],
    /// The g-sensitivity entries (raw per accelerometer unit), when estimated.
    pub g_sensitivity: Option<[[f64; 3]; 3]>,
    /// What is guaranteed.
    pub statement: String,
}

/// Which residual row a consistency report names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RowKind {
    /// A static interval's mean.
    Static,
    /// A motion between two poses.
    Motion,
    /// An annotated rotation.
    Rotation,
}

/// A residual beyond its bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InconsistentRow {
    /// Static, motion or rotation.
    pub kind: RowKind,
    /// Its 1-based number (the static interval, the motion in time order, the rotation).
    pub index: usize,
    /// |residual| / bound at the fit (> 1).
    pub ratio: f64,
}

/// Whether the data respect the budget (docs/method.md 10.7, the set-membership test of 4.7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GyroConsistency {
    /// The data are consistent with the budget (to first order).
    pub consistent: bool,
    /// The smallest multiple of the budget that explains the data (≤ 1: consistent).
    pub ratio: f64,
    /// The rows beyond their bounds at the fit, worst first (empty when consistent).
    pub rows: Vec<InconsistentRow>,
}

/// White-noise standard errors (1σ) for the noise seen at rest: what averaging gives when the
/// noise is white, beside the guaranteed half-widths.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GyroStandardErrors {
    /// The noise's standard deviation per axis at rest (raw unit), pooled over the intervals.
    pub noise: [f64; 3],
    /// Biases (raw unit).
    pub bias: [f64; 3],
    /// Scale errors.
    pub scale_error: [f64; 3],
    /// Cross-axis terms.
    pub cross_axis: [f64; 6],
}

/// The result of [`crate::gyro::calibrate_gyro`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GyroCalibration {
    /// The run-time model: raw = matrix · ω + bias + g_sensitivity · f, ω in rad/s in the
    /// accelerometer's calibrated frame.
    pub model: GyroModel<f64>,
    /// The nominal scale assumed (raw units per rad/s) and its unit.
    pub unit: GyroUnit,
    /// Biases (raw unit).
    pub bias: [f64; 3],
    /// Scale errors k_i = ‖row_i(I + X_g)‖ − 1.
    pub scale_error: [f64; 3],
    /// The cross-axis terms x12, x13, x21, x23, x31, x32 of X_g.
    pub cross_axis: [f64; 6],
    /// X_g, M_g = nominal · (I + X_g), row-major.
    pub matrix_error: [[f64; 3]; 3],
    /// The g-sensitivity (raw per unit of the corrected accelerometer output), when estimated.
    pub g_sensitivity: Option<[[f64; 3]; 3]>,
    /// Whether it was estimated.
    pub g_sensitivity_status: GSensitivityStatus,
    /// What determined the matrix.
    pub method: GyroMethod,
    /// The estimator of the last step.
    pub estimator: GyroEstimator,
    /// Levenberg–Marquardt steps taken.
    pub iterations: usize,
    /// Whether the fit converged (the step fell below the tolerance).
    pub converged: bool,
    /// The static intervals.
    pub statics: Vec<StaticResult>,
    /// The motions between consecutive static intervals.
    pub motions: Vec<MotionResult>,
    /// The annotated rotations.
    pub rotations: Vec<RotationResult>,
    /// Residual statistics.
    pub residuals: GyroResiduals,
    /// The budget assumed, every entry with its source.
    pub budget: GyroBudgetUsed,
    /// The guaranteed half-widths; `None` when the data contradict the budget.
    pub intervals: Option<GyroIntervals>,
    /// The consistency of the data with the budget.
    pub consistency: GyroConsistency,
    /// White-noise standard errors.
    pub standard_errors: GyroStandardErrors,
    /// The latitude used (degrees), if any.
    pub latitude_deg: Option<f64>,
    /// How the gyro model was chosen: every candidate's error on motions the fit did not see
    /// (docs/method.md 10.12); `None` with fewer than three motions.
    #[serde(default)]
    pub model_choice: Option<crate::gyro::select::GyroModelChoice>,
    /// Notes for the report.
    pub notes: Vec<String>,
}
