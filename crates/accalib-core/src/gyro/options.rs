//! The options of the gyro stage (docs/method.md 10): the nominal scale, the latitude, the
//! g-sensitivity choice, the estimator, the budget entries given, and the fit's limits; with the
//! method's named thresholds.
//!
//! Entry points: [`GyroOptions`], [`GSensitivity`], [`GyroEstimator`].

use crate::error::{Error, Result};
use crate::gyro::budget::GyroBudget;
use crate::gyro::input::GyroUnit;
use serde::{Deserialize, Serialize};

/// The largest entry of X_g before the fit is declared diverged (the model assumes a gyro
/// within a quarter of its nominal scale and axes).
pub const GYRO_METHOD_RANGE: f64 = 0.25;

/// The smallest singular value of the fit's Jacobian (rad of residual per unit of X_g) below
/// which the motions and rotations do not identify a parameter: about 3° of rotation in the
/// weakest direction (docs/method.md 10.4).
pub const MIN_ROTATION_SENSITIVITY: f64 = 0.05;

/// The relative singular value of the same Jacobian below which a parameter is not identified.
pub const GYRO_RANK_TOLERANCE: f64 = 1e-3;

/// A rest whose largest per-axis gyro spread exceeds this multiple of the median over the rests
/// is moving (a turn about the vertical) and not used for the bias (docs/method.md 10.2).
pub const SPREAD_LIMIT: f64 = 3.0;

/// Whether to estimate the g-sensitivity (docs/method.md 10.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GSensitivity {
    /// Estimate it when the static poses identify it, otherwise report it as not identified.
    #[default]
    Auto,
    /// Estimate it; an error when the poses do not identify it.
    Estimate,
    /// Do not model it (the budget's `g_sensitivity` bounds it).
    Off,
}

/// Whether the result models the g-sensitivity, and why not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GSensitivityStatus {
    /// Estimated from the static poses.
    Estimated,
    /// Asked for (`auto`), but the static poses do not identify it (fewer than four, or all
    /// near one plane).
    NotIdentified,
    /// Not modelled, as asked.
    Off,
    /// Estimated from the static poses but not kept: it did not improve the prediction of
    /// motions the fit did not see (docs/method.md 10.12).
    NotKept,
}

/// The linear estimator of the final step (docs/method.md 10.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GyroEstimator {
    /// Least squares, each row weighted by its bound (the fit itself).
    #[default]
    LeastSquares,
    /// The minimax (guaranteed-optimal) weights of the LP (4.2) on the linearised rows, as one
    /// correction step from the least-squares fit.
    Minimax,
}

/// Which information determined the gyro's matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GyroMethod {
    /// Motions between static poses only (imu_tk's way).
    Motions,
    /// Annotated rotations of known angle or rate only (Ferraris, turntables).
    KnownRotations,
    /// Both.
    MotionsAndKnownRotations,
}

impl GyroMethod {
    /// `motions`, `known-rotations`, `motions-and-known-rotations`.
    pub fn as_str(self) -> &'static str {
        match self {
            GyroMethod::Motions => "motions",
            GyroMethod::KnownRotations => "known-rotations",
            GyroMethod::MotionsAndKnownRotations => "motions-and-known-rotations",
        }
    }
}

/// Options of [`crate::gyro::calibrate_gyro`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct GyroOptions {
    /// The nominal scale (the unit of the raw gyro readings). Default rad/s.
    pub unit: GyroUnit,
    /// The latitude (degrees, north positive), to remove the vertical Earth rate.
    pub latitude_deg: Option<f64>,
    /// Whether to estimate the g-sensitivity (default `auto`).
    pub g_sensitivity: GSensitivity,
    /// The final estimator (default least squares).
    pub estimator: GyroEstimator,
    /// The budget entries given; the others come from the data or are assumed.
    pub budget: GyroBudget,
    /// Levenberg–Marquardt steps at most (default 50).
    pub max_iterations: usize,
    /// Stop when a step changes no entry of X_g by more than this (default 1e-12).
    pub tolerance: f64,
    /// A static interval whose two halves' mean rates differ by more than this many standard
    /// errors is drifting and not used for the bias (default 6).
    pub drift_limit: f64,
    /// Fit the motions between consecutive static intervals (Method 2; default true). Off, only
    /// the annotated rotations determine the matrix (imucal's Ferraris method).
    pub motions: bool,
    /// The gyro model: `None` (the default) chooses it by its error on motions the fit did not
    /// see (docs/method.md 10.12); `Some` fits that model whatever the motions say (the report
    /// then says when the nominal gyro predicts unseen motions better).
    #[serde(default)]
    pub model: Option<crate::gyro::select::GyroModelKind>,
}

setters!(GyroOptions {
    unit: GyroUnit,
    latitude_deg: Option<f64>,
    g_sensitivity: GSensitivity,
    estimator: GyroEstimator,
    budget: GyroBudget,
    max_iterations: usize,
    tolerance: f64,
    drift_limit: f64,
    motions: bool,
    model: Option<crate::gyro::select::GyroModelKind>
});

impl Default for GyroOptions {
    fn default() -> Self {
        GyroOptions {
            unit: GyroUnit::RadPerSecond,
            latitude_deg: None,
            g_sensitivity: GSensitivity::Auto,
            estimator: GyroEstimator::LeastSquares,
            budget: GyroBudget::default(),
            max_iterations: 50,
            tolerance: 1e-12,
            drift_limit: 6.0,
            motions: true,
            model: None,
        }
    }
}

impl GyroOptions {
    /// The options for a unit, the rest at their defaults.
    pub fn new(unit: GyroUnit) -> GyroOptions {
        GyroOptions {
            unit,
            ..GyroOptions::default()
        }
    }

    /// Check the options: a positive nominal scale, a latitude within ±90°, a valid budget,
    /// 1 to 1000 iterations, a positive tolerance and drift limit.
    pub fn validate(&self) -> Result<()> {
        self.unit.validate()?;
        if let Some(lat) = self.latitude_deg
            && !(lat.is_finite() && lat.abs() <= 90.0)
        {
            return Err(Error::InvalidOption {
                option: "latitude".into(),
                reason: format!("must be between -90 and 90 degrees, got {lat}"),
            });
        }
        self.budget.validate()?;
        if self.max_iterations == 0 || self.max_iterations > 1000 {
            return Err(Error::InvalidOption {
                option: "max_iterations".into(),
                reason: format!("must be between 1 and 1000, got {}", self.max_iterations),
            });
        }
        for (name, v) in [
            ("tolerance", self.tolerance),
            ("drift_limit", self.drift_limit),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidOption {
                    option: name.into(),
                    reason: format!("must be a positive number, got {v}"),
                });
            }
        }
        Ok(())
    }
}
