//! The calibration file, `accalib.calibration/1`: everything a [`Calibration`] holds, as JSON,
//! written whole or not at all and checked when read back.
//!
//! Entry points: [`CalibrationFile`], [`Calibration::to_json`], [`Calibration::from_json`],
//! [`Calibration::save`], [`Calibration::load`].

use crate::error::{Error, Result};
use crate::guarantee::budget::{Budget, GuaranteeKind, Guaranteed, Refusal};
use crate::guarantee::consistency::InconsistentPosition;
use crate::io::atomic::{OutputGuard, write_atomic_guarded};
use crate::method::estimate::Estimator;
use crate::method::param::PARAM_COUNT;
use crate::method::result::{IterationRecord, Parameters, PositionResidual, Stop, TriadModel};
use crate::method::vector::{Carrier, MountingRotation};
use crate::pipeline::Calibration;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format tag of the calibration file.
pub const CALIBRATION_FORMAT: &str = "accalib.calibration/1";

/// The correction formula, in words, written into every calibration file.
pub const CORRECTION_TEXT: &str = "f = inverse(matrix) * (a - bias): a is the raw reading (a1, a2, a3) in the unit of bias; f is the specific force in the same unit, in the block frame closest to the sensitive axes (each pair of axes tilted symmetrically by half its skew angle); matrix = I + Z is symmetric, its square is the Gram matrix of the sensitive axes";

fn parse_error(path: &str, line: Option<usize>, column: Option<usize>, message: String) -> Error {
    Error::Parse {
        path: path.to_string(),
        line,
        column,
        message,
    }
}

/// Skew angles keyed by axis pair, as written in the calibration file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SkewMap {
    /// φ12.
    #[serde(rename = "12")]
    pub s12: Option<f64>,
    /// φ13.
    #[serde(rename = "13")]
    pub s13: Option<f64>,
    /// φ23.
    #[serde(rename = "23")]
    pub s23: Option<f64>,
}

impl From<[Option<f64>; 3]> for SkewMap {
    fn from(v: [Option<f64>; 3]) -> Self {
        SkewMap {
            s12: v[0],
            s13: v[1],
            s23: v[2],
        }
    }
}

impl From<SkewMap> for [Option<f64>; 3] {
    fn from(m: SkewMap) -> Self {
        [m.s12, m.s13, m.s23]
    }
}

/// Skew-angle intervals keyed by axis pair, as written in the calibration file.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SkewIntervals {
    /// φ12.
    #[serde(rename = "12")]
    pub s12: Option<[f64; 2]>,
    /// φ13.
    #[serde(rename = "13")]
    pub s13: Option<[f64; 2]>,
    /// φ23.
    #[serde(rename = "23")]
    pub s23: Option<[f64; 2]>,
}

/// The guaranteed intervals of the true parameters as written in the calibration file:
/// `[lo, hi]`, not centred on the reported values in general (docs/method.md 4.14).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntervalsFile {
    /// Bias intervals, reading unit.
    pub bias: [Option<[f64; 2]>; 3],
    /// Scale-error intervals.
    pub scale_error: [Option<[f64; 2]>; 3],
    /// Skew-angle intervals (rad).
    pub skew_rad: SkewIntervals,
}

/// The guaranteed intervals and half-widths as written in the calibration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GuaranteedFile {
    /// Bias half-widths around the reported biases, reading unit.
    pub bias: [Option<f64>; 3],
    /// Scale-error half-widths.
    pub scale_error: [Option<f64>; 3],
    /// Skew-angle half-widths (rad).
    pub skew_rad: SkewMap,
    /// The guaranteed intervals of the true parameters (absent in files of earlier versions:
    /// then the reported value ± its half-width).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intervals: Option<IntervalsFile>,
    /// The estimator whose bound this is (`closed` or `minimax`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounding_estimator: Option<Estimator>,
    /// The intervals too wide to be informative, each with why (docs/method.md 4.16).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wide: Vec<crate::guarantee::budget::WideInterval>,
    /// How the half-widths were obtained.
    pub kind: GuaranteeKind,
    /// What is guaranteed, in words.
    pub statement: String,
    /// Normalised half-widths (q order, bias in g') of each iteration's estimate.
    pub per_iteration: Vec<[Option<f64>; PARAM_COUNT]>,
    /// The bound on the spectral radius of the direction-error matrix (docs/method.md 4.9).
    #[serde(default)]
    pub contraction: f64,
}

/// One iteration as written in the calibration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationFile {
    /// 1-based iteration number.
    pub iteration: usize,
    /// The update size.
    pub update: f64,
    /// RMS of the norm measurements seen.
    pub z_rms: f64,
    /// Biases (reading unit).
    pub bias: [f64; 3],
    /// Scale errors.
    pub scale_error: [f64; 3],
    /// Skew angles (rad).
    pub skew_rad: SkewMap,
    /// I + Z after the iteration.
    pub matrix: [[f64; 3]; 3],
}

/// The calibration file, `accalib.calibration/1`. Every field is documented in the README.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationFile {
    /// Always [`CALIBRATION_FORMAT`].
    pub format: String,
    /// The accalib version that wrote it.
    pub version: String,
    /// The plan's name.
    pub plan: String,
    /// g', the local gravity in the reading unit.
    pub g: f64,
    /// The estimator used.
    pub estimator: Estimator,
    /// Biases, reading unit.
    pub bias: [f64; 3],
    /// Scale errors (relative to g').
    pub scale_error: [f64; 3],
    /// Skew angles (rad); null where not identified.
    pub skew_rad: SkewMap,
    /// I + Z, row-major.
    pub matrix: [[f64; 3]; 3],
    /// The correction formula, in words.
    pub correction: String,
    /// The budget used, every entry with its value and source (given, from the data, assumed,
    /// raised, not used), when a budget was asked for.
    #[serde(default)]
    pub budget: Option<Budget>,
    /// Guaranteed half-widths, when the budget supports them (`null` otherwise).
    pub guaranteed: Option<GuaranteedFile>,
    /// Why there is no guarantee, when a budget was asked for and none is given.
    #[serde(default)]
    pub no_guarantee: Option<Refusal>,
    /// Why the iteration stopped.
    pub stop: Stop,
    /// Whether it converged.
    pub converged: bool,
    /// The iteration trace.
    pub iterations: Vec<IterationFile>,
    /// Per-position residuals.
    pub residuals: Vec<PositionResidual>,
    /// Positions rejected by the consistency check.
    pub inconsistent_positions: Vec<InconsistentPosition>,
    /// Which parameters were identified, by name.
    pub identified: Vec<String>,
    /// The gyro triad of the same session, in this accelerometer's calibrated frame
    /// (docs/method.md 10.11); absent (or null) when there is none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro: Option<GyroFile>,
    /// The rotation of the block's frame Op* against the stand (rotation vector and matrix),
    /// when the vector measurement identified it (docs/method.md 4.12); absent otherwise and
    /// in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mounting_rotation: Option<MountingRotation>,
    /// What the weighted point estimate found: the model error the poses share and the
    /// directions held at the prior's centre (docs/method.md 4.14); absent for other
    /// estimators and in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point_estimate: Option<crate::method::weighted::PointEstimate>,
    /// Which measurements (norm, vector, norm+vector) carried each parameter, by name; written
    /// when the vector measurement carried any (absent: the norm carried every identified
    /// parameter).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub carried_by: std::collections::BTreeMap<String, Carrier>,
}

/// The correction formula of the gyro section, in words.
pub const GYRO_CORRECTION_TEXT: &str = "w = inverse(matrix) * (raw - bias - g_sensitivity * f): raw is the gyro reading in the unit of bias; w is the angular rate in rad/s in the accelerometer's calibrated frame; f is the corrected accelerometer output (f = inverse of the accelerometer's matrix times (a - its bias), in its reading unit); without g_sensitivity (null) that term is zero. matrix = nominal * (I + X), nominal the raw units per rad/s";

/// The gyro section of the calibration file (docs/method.md 10.11): raw = matrix · ω + bias +
/// g_sensitivity · f, ω in rad/s in the accelerometer's calibrated frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GyroFile {
    /// The correction formula, in words ([`GYRO_CORRECTION_TEXT`]).
    pub correction: String,
    /// The unit of the raw gyro readings and the nominal scale.
    pub unit: crate::gyro::GyroUnit,
    /// The nominal scale: raw units per rad/s.
    pub nominal_scale: f64,
    /// Biases, raw gyro unit.
    pub bias: [f64; 3],
    /// M_g, raw units per rad/s, row-major: raw = matrix · ω + bias (+ g_sensitivity · f).
    pub matrix: [[f64; 3]; 3],
    /// Scale errors k_i = ‖row_i(matrix)‖ / nominal − 1.
    pub scale_error: [f64; 3],
    /// The cross-axis terms x12, x13, x21, x23, x31, x32 of X = matrix / nominal − I.
    pub cross_axis: [f64; 6],
    /// The g-sensitivity G (raw gyro units per unit of the corrected accelerometer output), or
    /// null when not estimated.
    pub g_sensitivity: Option<[[f64; 3]; 3]>,
    /// Whether the g-sensitivity was estimated, and why not.
    pub g_sensitivity_status: crate::gyro::GSensitivityStatus,
    /// What determined the matrix (motions, known rotations, or both).
    pub method: crate::gyro::GyroMethod,
    /// The estimator of the last step.
    pub estimator: crate::gyro::GyroEstimator,
    /// Levenberg–Marquardt steps taken.
    pub iterations: usize,
    /// Whether the fit converged.
    pub converged: bool,
    /// Residual statistics.
    pub residuals: crate::gyro::GyroResiduals,
    /// The guaranteed half-widths (first order), or null when the data contradict the budget.
    pub intervals: Option<crate::gyro::GyroIntervals>,
    /// The budget, every entry with its source.
    pub budget: crate::gyro::GyroBudgetUsed,
    /// The consistency of the data with the budget.
    pub consistency: crate::gyro::GyroConsistency,
    /// White-noise standard errors.
    pub standard_errors: crate::gyro::GyroStandardErrors,
    /// The latitude used (degrees), if any.
    pub latitude_deg: Option<f64>,
    /// How the gyro model was chosen (docs/method.md 10.12); absent in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_choice: Option<crate::gyro::select::GyroModelChoice>,
    /// The static intervals as the gyro saw them.
    pub statics: Vec<crate::gyro::StaticResult>,
    /// The motions between consecutive static intervals.
    pub motions: Vec<crate::gyro::MotionResult>,
    /// The annotated rotations.
    pub rotations: Vec<crate::gyro::RotationResult>,
    /// Notes.
    #[serde(default)]
    pub notes: Vec<String>,
}

impl GyroFile {
    /// The file view of a gyro calibration.
    pub fn from_calibration(c: &crate::gyro::GyroCalibration) -> GyroFile {
        GyroFile {
            correction: GYRO_CORRECTION_TEXT.to_string(),
            unit: c.unit,
            nominal_scale: c.unit.per_rad_s(),
            bias: c.model.bias(),
            matrix: c.model.matrix(),
            scale_error: c.scale_error,
            cross_axis: c.cross_axis,
            g_sensitivity: c.model.g_sensitivity(),
            g_sensitivity_status: c.g_sensitivity_status,
            method: c.method,
            estimator: c.estimator,
            iterations: c.iterations,
            converged: c.converged,
            residuals: c.residuals.clone(),
            intervals: c.intervals.clone(),
            budget: c.budget.clone(),
            consistency: c.consistency.clone(),
            standard_errors: c.standard_errors.clone(),
            latitude_deg: c.latitude_deg,
            model_choice: c.model_choice.clone(),
            statics: c.statics.clone(),
            motions: c.motions.clone(),
            rotations: c.rotations.clone(),
            notes: c.notes.clone(),
        }
    }

    /// Check the section (a hand-edited file is not trusted) and build the calibration:
    /// * `unit` a valid unit whose scale is `nominal_scale`; `bias` finite and within
    ///   [`GYRO_PLAUSIBLE_BIAS_RAD_S`] times the nominal scale;
    /// * `matrix` finite, invertible and well conditioned ([`crate::gyro::GyroModel::new`]),
    ///   X = matrix / nominal − I within the gyro's range ([`crate::gyro::GYRO_METHOD_RANGE`]);
    /// * `scale_error` and `cross_axis` the ones the matrix gives, to [`DERIVED_TOLERANCE`];
    /// * `g_sensitivity` finite, present exactly when `g_sensitivity_status` is `estimated`;
    /// * the half-widths of `intervals` finite and ≥ 0.
    ///
    /// Every refusal names the field (`gyro.matrix`, ...).
    pub fn into_calibration(self, label: &str) -> Result<crate::gyro::GyroCalibration> {
        use crate::gyro::{GSensitivityStatus, GYRO_METHOD_RANGE, GyroParam};
        let bad = |field: &str, why: String| {
            parse_error(
                label,
                None,
                None,
                format!(
                    "field `gyro.{field}`: {why}; the file was edited or is corrupted (re-run `accalib calibrate --raw ... --gyro-columns ... -o` to write it again)"
                ),
            )
        };
        self.unit
            .validate()
            .map_err(|e| bad("unit", e.to_string()))?;
        let s = self.unit.per_rad_s();
        if !(self.nominal_scale.is_finite()
            && (self.nominal_scale - s).abs() <= DERIVED_TOLERANCE * s)
        {
            return Err(bad(
                "nominal_scale",
                format!(
                    "{} but the unit `{}` gives {s} raw units per rad/s",
                    self.nominal_scale,
                    self.unit.as_str()
                ),
            ));
        }
        if let Some(v) = self.bias.iter().find(|v| !v.is_finite()) {
            return Err(bad("bias", format!("{v} is not a finite number")));
        }
        let limit = GYRO_PLAUSIBLE_BIAS_RAD_S * s;
        if let Some((k, v)) = self.bias.iter().enumerate().find(|(_, v)| v.abs() > limit) {
            return Err(bad(
                "bias",
                format!(
                    "bias[{k}] = {v:e} is beyond any gyro's range (at most {GYRO_PLAUSIBLE_BIAS_RAD_S} rad/s, {limit} in the raw unit `{}`)",
                    self.unit.as_str()
                ),
            ));
        }
        if self.matrix.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad("matrix", "has a non-finite entry".into()));
        }
        match (&self.g_sensitivity, self.g_sensitivity_status) {
            (Some(_), GSensitivityStatus::Estimated)
            | (
                None,
                GSensitivityStatus::NotIdentified
                | GSensitivityStatus::Off
                | GSensitivityStatus::NotKept,
            ) => {}
            (Some(_), other) => {
                return Err(bad(
                    "g_sensitivity",
                    format!(
                        "is given but `g_sensitivity_status` is {other:?}; null it or mark it estimated"
                    ),
                ));
            }
            (None, _) => {
                return Err(bad(
                    "g_sensitivity",
                    "is null but `g_sensitivity_status` says it was estimated".into(),
                ));
            }
        }
        let model = crate::gyro::GyroModel::new(self.bias, self.matrix, self.g_sensitivity)
            .map_err(|e| bad("matrix", e.to_string()))?;
        let x: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| self.matrix[i][j] / s - if i == j { 1.0 } else { 0.0 })
        });
        for (i, row) in x.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                if v.abs() > GYRO_METHOD_RANGE {
                    return Err(bad(
                        "matrix",
                        format!(
                            "entry ({}, {}) is {:.3} from the nominal scale times the identity (relative), beyond the gyro stage's range {GYRO_METHOD_RANGE}: not a calibrated gyro of this unit",
                            i + 1,
                            j + 1,
                            v.abs()
                        ),
                    ));
                }
            }
        }
        for k in 0..3 {
            let d =
                ((1.0 + x[k][k]).powi(2) + x[k][(k + 1) % 3].powi(2) + x[k][(k + 2) % 3].powi(2))
                    .sqrt()
                    - 1.0;
            let v = self.scale_error[k];
            if !(v.is_finite() && (v - d).abs() <= DERIVED_TOLERANCE) {
                return Err(bad(
                    "scale_error",
                    format!(
                        "scale_error[{k}] = {v} but the matrix gives {d:.12e}: the derived fields must agree with the matrix to {DERIVED_TOLERANCE:e}"
                    ),
                ));
            }
        }
        for (k, p) in GyroParam::CROSS.iter().enumerate() {
            let (i, j) = p.entry();
            let v = self.cross_axis[k];
            if !(v.is_finite() && (v - x[i][j]).abs() <= DERIVED_TOLERANCE) {
                return Err(bad(
                    "cross_axis",
                    format!(
                        "cross_axis[{k}] ({}) = {v} but the matrix gives {:.12e}: the derived fields must agree with the matrix to {DERIVED_TOLERANCE:e}",
                        p.name(),
                        x[i][j]
                    ),
                ));
            }
        }
        if let Some(iv) = &self.intervals {
            let all = iv
                .bias
                .iter()
                .chain(&iv.scale_error)
                .chain(&iv.cross_axis)
                .chain(&iv.matrix_error)
                .chain(iv.g_sensitivity.iter().flatten().flatten());
            if let Some(v) = all.into_iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(bad(
                    "intervals",
                    format!("a half-width is {v}; half-widths are finite numbers ≥ 0"),
                ));
            }
        }
        Ok(crate::gyro::GyroCalibration {
            model,
            unit: self.unit,
            bias: self.bias,
            scale_error: self.scale_error,
            cross_axis: self.cross_axis,
            matrix_error: x,
            g_sensitivity: self.g_sensitivity,
            g_sensitivity_status: self.g_sensitivity_status,
            method: self.method,
            estimator: self.estimator,
            iterations: self.iterations,
            converged: self.converged,
            statics: self.statics,
            motions: self.motions,
            rotations: self.rotations,
            residuals: self.residuals,
            budget: self.budget,
            intervals: self.intervals,
            consistency: self.consistency,
            standard_errors: self.standard_errors,
            latitude_deg: self.latitude_deg,
            model_choice: self.model_choice,
            notes: self.notes,
        })
    }
}

impl CalibrationFile {
    /// The file view of a calibration.
    pub fn from_calibration(c: &Calibration) -> CalibrationFile {
        CalibrationFile {
            format: CALIBRATION_FORMAT.to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            plan: c.plan.clone(),
            g: c.g,
            estimator: c.estimator,
            bias: c.parameters.bias,
            scale_error: c.parameters.scale_error,
            skew_rad: c.parameters.skew_rad.into(),
            matrix: c.model.matrix(),
            correction: CORRECTION_TEXT.to_string(),
            budget: c.budget.clone(),
            guaranteed: c.guaranteed.as_ref().map(|g| GuaranteedFile {
                bias: g.bias,
                scale_error: g.scale_error,
                skew_rad: g.skew_rad.into(),
                intervals: Some(IntervalsFile {
                    bias: g.intervals.bias,
                    scale_error: g.intervals.scale_error,
                    skew_rad: SkewIntervals {
                        s12: g.intervals.skew_rad[0],
                        s13: g.intervals.skew_rad[1],
                        s23: g.intervals.skew_rad[2],
                    },
                }),
                bounding_estimator: Some(g.bounding_estimator),
                wide: g.wide.clone(),
                kind: g.kind,
                statement: g.statement.clone(),
                per_iteration: g.per_iteration.clone(),
                contraction: g.contraction,
            }),
            no_guarantee: c.no_guarantee.clone(),
            stop: c.stop,
            converged: c.converged(),
            iterations: c
                .iterations
                .iter()
                .map(|r| IterationFile {
                    iteration: r.iteration,
                    update: r.update,
                    z_rms: r.z_rms,
                    bias: r.parameters.bias,
                    scale_error: r.parameters.scale_error,
                    skew_rad: r.parameters.skew_rad.into(),
                    matrix: r.model.matrix(),
                })
                .collect(),
            residuals: c.residuals.clone(),
            inconsistent_positions: c.inconsistent_positions.clone(),
            identified: crate::method::param::Param::ALL
                .iter()
                .filter(|p| c.identified[p.index()])
                .map(|p| p.name().to_string())
                .collect(),
            gyro: c.gyro.as_ref().map(GyroFile::from_calibration),
            mounting_rotation: c.mounting_rotation.clone(),
            point_estimate: c.point_estimate.clone(),
            carried_by: if c.carried_by.iter().flatten().all(|k| *k == Carrier::Norm) {
                Default::default()
            } else {
                crate::method::param::Param::ALL
                    .iter()
                    .filter_map(|p| Some((p.name().to_string(), c.carried_by[p.index()]?)))
                    .collect()
            },
        }
    }

    /// Back to a calibration (the file holds everything a [`Calibration`] does), checked as
    /// [`CalibrationFile::check`] does; warnings are dropped (see [`Calibration::load_checked`]).
    pub fn into_calibration(self, label: &str) -> Result<Calibration> {
        self.into_checked(label).map(|(c, _)| c)
    }

    /// Check a file read back (a hand-edited file is not trusted), returning the warnings:
    /// * `format` is [`CALIBRATION_FORMAT`]; `version` is `MAJOR.MINOR.PATCH`, a future major
    ///   version is refused and a newer minor version warned about;
    /// * `g` is positive and plausible ([`PLAUSIBLE_G`]), `bias` finite and within
    ///   [`PLAUSIBLE_BIAS_G`] times g', `identified` names known parameters;
    /// * `matrix` is finite, symmetric (to [`DERIVED_TOLERANCE`]), positive definite, within the
    ///   method's range of the identity (|entry of Z| ≤ `METHOD_RANGE`) and well conditioned
    ///   ([`TriadModel::new`]);
    /// * `scale_error` and `skew_rad` are the ones the matrix gives (docs/method.md (1.5)), to
    ///   [`DERIVED_TOLERANCE`].
    ///
    /// Every refusal names the field.
    pub fn check(&self, label: &str) -> Result<Vec<String>> {
        let bad = |field: &str, why: String| {
            parse_error(
                label,
                None,
                None,
                format!(
                    "field `{field}`: {why}; the file was edited or is corrupted (re-run `accalib calibrate -o` to write it again)"
                ),
            )
        };
        let mut warnings = Vec::new();
        if self.format != CALIBRATION_FORMAT {
            return Err(bad(
                "format",
                format!(
                    "unsupported format `{}`; this accalib reads `{CALIBRATION_FORMAT}`",
                    crate::io::columns::quote(&self.format)
                ),
            ));
        }
        let ours = parse_version(env!("CARGO_PKG_VERSION")).expect("our own version parses");
        match parse_version(&self.version) {
            None => {
                return Err(bad(
                    "version",
                    format!(
                        "`{}` is not a version MAJOR.MINOR.PATCH of the accalib that wrote the file",
                        crate::io::columns::quote(&self.version)
                    ),
                ));
            }
            Some(v) if v.0 > ours.0 => {
                return Err(bad(
                    "version",
                    format!(
                        "written by accalib {}, a newer major version than this one ({}), whose file may mean something else; use that accalib or a newer one",
                        self.version,
                        env!("CARGO_PKG_VERSION")
                    ),
                ));
            }
            Some(v) if v.0 == ours.0 && v.1 > ours.1 => warnings.push(format!(
                "{label}: written by accalib {}, newer than this one ({}); fields it added are ignored",
                self.version,
                env!("CARGO_PKG_VERSION")
            )),
            Some(_) => {}
        }
        if !(self.g.is_finite() && self.g > 0.0) {
            return Err(bad(
                "g",
                format!(
                    "{} is not a positive number (the local gravity in the reading unit)",
                    self.g
                ),
            ));
        }
        plausible_g(self.g).map_err(|why| bad("g", why))?;
        plausible_bias(&self.bias, self.g).map_err(|why| bad("bias", why))?;
        for name in &self.identified {
            if !crate::method::param::Param::ALL
                .iter()
                .any(|p| p.name() == name)
            {
                return Err(bad(
                    "identified",
                    format!(
                        "unknown parameter name `{}`",
                        crate::io::columns::quote(name)
                    ),
                ));
            }
        }
        check_matrix(&self.matrix).map_err(|why| bad("matrix", why))?;
        let model =
            TriadModel::new(self.bias, self.matrix).map_err(|e| bad("matrix", e.to_string()))?;
        let derived = Parameters::of(&model, &self.identified_mask());
        for k in 0..3 {
            let (v, d) = (self.scale_error[k], derived.scale_error[k]);
            if !(v.is_finite() && (v - d).abs() <= DERIVED_TOLERANCE) {
                return Err(bad(
                    "scale_error",
                    format!(
                        "scale_error[{k}] = {v} but the matrix gives {d:.12e}: the derived fields must agree with the matrix to {DERIVED_TOLERANCE:e}"
                    ),
                ));
            }
        }
        let skews: [Option<f64>; 3] = self.skew_rad.into();
        for k in 0..3 {
            match (skews[k], derived.skew_rad[k]) {
                (None, _) => {}
                (Some(v), Some(d)) if v.is_finite() && (v - d).abs() <= DERIVED_TOLERANCE => {}
                (Some(v), Some(d)) => {
                    return Err(bad(
                        "skew_rad",
                        format!(
                            "skew_rad[\"{}\"] = {v} but the matrix gives {d:.12e}: the derived fields must agree with the matrix to {DERIVED_TOLERANCE:e}",
                            ["12", "13", "23"][k]
                        ),
                    ));
                }
                (Some(v), None) => {
                    return Err(bad(
                        "skew_rad",
                        format!(
                            "skew_rad[\"{}\"] = {v} is given but `identified` does not list that skew angle",
                            ["12", "13", "23"][k]
                        ),
                    ));
                }
            }
        }
        if let Some(g) = &self.guaranteed {
            let skews: [Option<f64>; 3] = g.skew_rad.into();
            let all = g.bias.iter().chain(&g.scale_error).chain(&skews);
            if let Some(v) = all.flatten().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(bad(
                    "guaranteed",
                    format!("a half-width is {v}; half-widths are finite numbers ≥ 0 (or null)"),
                ));
            }
            if let Some(iv) = &g.intervals {
                let sk = [iv.skew_rad.s12, iv.skew_rad.s13, iv.skew_rad.s23];
                let all = iv.bias.iter().chain(&iv.scale_error).chain(&sk);
                if let Some([lo, hi]) = all
                    .flatten()
                    .find(|[lo, hi]| !(lo.is_finite() && hi.is_finite() && lo <= hi))
                {
                    return Err(bad(
                        "guaranteed",
                        format!(
                            "an interval is [{lo}, {hi}]; intervals are [lo, hi] with finite lo ≤ hi (or null)"
                        ),
                    ));
                }
            }
        }
        if let Some(g) = &self.gyro {
            g.clone().into_calibration(label)?;
        }
        Ok(warnings)
    }

    fn identified_mask(&self) -> [bool; PARAM_COUNT] {
        let mut identified = [false; PARAM_COUNT];
        for name in &self.identified {
            if let Some(p) = crate::method::param::Param::ALL
                .iter()
                .find(|p| p.name() == name)
            {
                identified[p.index()] = true;
            }
        }
        identified
    }

    /// [`CalibrationFile::into_calibration`] with the check's warnings.
    pub fn into_checked(self, label: &str) -> Result<(Calibration, Vec<String>)> {
        let warnings = self.check(label)?;
        let identified = self.identified_mask();
        let gyro = self.gyro.map(|g| g.into_calibration(label)).transpose()?;
        if let Some(m) = &self.mounting_rotation {
            let r = nalgebra::Matrix3::from_fn(|i, j| m.matrix[i][j]);
            let off = (r.transpose() * r - nalgebra::Matrix3::identity()).amax();
            let v = nalgebra::Vector3::from(m.rotation_vector);
            let from_v = nalgebra::Rotation3::new(v).into_inner();
            if !(off < 1e-6 && (from_v - r).amax() < 1e-6 && r.determinant() > 0.0) {
                return Err(parse_error(
                    label,
                    None,
                    None,
                    "field `mounting_rotation`: `matrix` is not the rotation of `rotation_vector` (orthonormal, determinant 1); the file is corrupted".into(),
                ));
            }
        }
        let carried_by: [Option<Carrier>; PARAM_COUNT] = std::array::from_fn(|j| {
            identified[j].then(|| {
                self.carried_by
                    .get(crate::method::param::Param::ALL[j].name())
                    .copied()
                    .unwrap_or(Carrier::Norm)
            })
        });
        let model = TriadModel::new(self.bias, self.matrix)
            .map_err(|e| parse_error(label, None, None, format!("field `matrix`: {e}")))?;
        let cal = Calibration {
            model,
            parameters: Parameters {
                bias: self.bias,
                scale_error: self.scale_error,
                skew_rad: self.skew_rad.into(),
            },
            identified,
            estimator: self.estimator,
            iterations: self
                .iterations
                .into_iter()
                .map(|r| {
                    let model = TriadModel::new(r.bias, r.matrix).map_err(|e| {
                        parse_error(
                            label,
                            None,
                            None,
                            format!("iteration {}: {e}; the file is corrupted", r.iteration),
                        )
                    })?;
                    Ok(IterationRecord {
                        iteration: r.iteration,
                        update: r.update,
                        z_rms: r.z_rms,
                        parameters: Parameters {
                            bias: r.bias,
                            scale_error: r.scale_error,
                            skew_rad: r.skew_rad.into(),
                        },
                        model,
                    })
                })
                .collect::<Result<Vec<_>>>()?,
            stop: self.stop,
            residuals: self.residuals,
            plan: self.plan,
            g: self.g,
            budget: self.budget,
            guaranteed: self.guaranteed.map(|g| {
                let skew: [Option<f64>; 3] = g.skew_rad.into();
                // Files of earlier versions: the reported value ± its half-width.
                let around = |v: Option<f64>, h: Option<f64>| Some([v? - h?, v? + h?]);
                let intervals = match &g.intervals {
                    Some(iv) => crate::guarantee::budget::GuaranteedIntervals {
                        bias: iv.bias,
                        scale_error: iv.scale_error,
                        skew_rad: [iv.skew_rad.s12, iv.skew_rad.s13, iv.skew_rad.s23],
                    },
                    None => crate::guarantee::budget::GuaranteedIntervals {
                        bias: std::array::from_fn(|i| around(Some(self.bias[i]), g.bias[i])),
                        scale_error: std::array::from_fn(|i| {
                            around(Some(self.scale_error[i]), g.scale_error[i])
                        }),
                        skew_rad: {
                            let est: [Option<f64>; 3] = self.skew_rad.into();
                            std::array::from_fn(|i| around(est[i], skew[i]))
                        },
                    },
                };
                Guaranteed {
                    intervals,
                    wide: g.wide,
                    bounding_estimator: g.bounding_estimator.unwrap_or(Estimator::Closed),
                    bias: g.bias,
                    scale_error: g.scale_error,
                    skew_rad: skew,
                    kind: g.kind,
                    statement: g.statement,
                    per_iteration: g.per_iteration,
                    contraction: g.contraction,
                }
            }),
            no_guarantee: self.no_guarantee,
            inconsistent_positions: self.inconsistent_positions,
            gyro,
            mounting_rotation: self.mounting_rotation,
            point_estimate: self.point_estimate,
            carried_by,
        };
        Ok((cal, warnings))
    }
}

/// How far the derived fields (`scale_error`, `skew_rad`) and the matrix's symmetry may be
/// from what the matrix gives (absolute).
pub const DERIVED_TOLERANCE: f64 = 1e-9;

/// The largest plausible accelerometer bias, in units of g': a thousand times the local
/// gravity is beyond any accelerometer's range, the mid-scale offset of a raw ADC's counts
/// included. A larger bias is an edited or corrupted file.
pub const PLAUSIBLE_BIAS_G: f64 = 1e3;

/// The range of a plausible g' (the local gravity in the reading unit): from 1e-6 (a unit a
/// million times g) to 1e9 (counts of a 32-bit ADC).
pub const PLAUSIBLE_G: (f64, f64) = (1e-6, 1e9);

/// The largest plausible gyro bias, rad/s (in the raw unit: times the nominal scale).
pub const GYRO_PLAUSIBLE_BIAS_RAD_S: f64 = 1e3;

/// The plausibility of a calibration's g' ([`PLAUSIBLE_G`]), for every reader of a
/// calibration (the file, an import).
pub fn plausible_g(g: f64) -> std::result::Result<(), String> {
    let (lo, hi) = PLAUSIBLE_G;
    if !(g.is_finite() && (lo..=hi).contains(&g)) {
        return Err(format!(
            "{g} is not a plausible local gravity in the reading unit (between {lo:e} and {hi:e})"
        ));
    }
    Ok(())
}

/// The plausibility of a calibration's bias ([`PLAUSIBLE_BIAS_G`] times g'), for every reader
/// of a calibration (the file, an import).
pub fn plausible_bias(bias: &[f64; 3], g: f64) -> std::result::Result<(), String> {
    for (k, v) in bias.iter().enumerate() {
        if !v.is_finite() {
            return Err(format!("{v} is not a finite number"));
        }
        if v.abs() > PLAUSIBLE_BIAS_G * g {
            return Err(format!(
                "bias[{k}] = {v:e} is beyond any accelerometer's range (at most {PLAUSIBLE_BIAS_G} g' = {} in the reading unit)",
                PLAUSIBLE_BIAS_G * g
            ));
        }
    }
    Ok(())
}

/// `MAJOR.MINOR.PATCH` (a pre-release or build suffix after `-` or `+` is ignored).
fn parse_version(v: &str) -> Option<(u64, u64, u64)> {
    let core = v.trim().split(['-', '+']).next()?;
    let mut it = core.split('.');
    let major = it.next()?.parse().ok()?;
    let minor = it.next()?.parse().ok()?;
    let patch = it.next()?.parse().ok()?;
    it.next().is_none().then_some((major, minor, patch))
}

/// The matrix of a calibration file: finite, symmetric, positive definite (Sylvester's
/// criterion on the leading minors) and within the method's range of the identity.
fn check_matrix(m: &[[f64; 3]; 3]) -> std::result::Result<(), String> {
    if m.iter().flatten().any(|v| !v.is_finite()) {
        return Err("has a non-finite entry".into());
    }
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        if (m[i][j] - m[j][i]).abs() > DERIVED_TOLERANCE {
            return Err(format!(
                "is not symmetric: entry ({}, {}) = {} but ({}, {}) = {}; I + Z of a calibration is symmetric",
                i + 1,
                j + 1,
                m[i][j],
                j + 1,
                i + 1,
                m[j][i]
            ));
        }
    }
    let d1 = m[0][0];
    let d2 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let d3 = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if !(d1 > 0.0 && d2 > 0.0 && d3 > 0.0) {
        return Err(format!(
            "is not positive definite (leading minors {d1:.3e}, {d2:.3e}, {d3:.3e}); I + Z of a calibration is"
        ));
    }
    let range = crate::method::iterate::METHOD_RANGE;
    for i in 0..3 {
        for j in 0..3 {
            let z = m[i][j] - if i == j { 1.0 } else { 0.0 };
            if z.abs() > range {
                return Err(format!(
                    "entry ({}, {}) = {} is {:.3} from the identity, beyond the method's range {range}: not a calibrated triad's I + Z",
                    i + 1,
                    j + 1,
                    m[i][j],
                    z.abs()
                ));
            }
        }
    }
    Ok(())
}

impl Calibration {
    /// The calibration file as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&CalibrationFile::from_calibration(self))
            .expect("calibration file serialises (plain data)")
    }

    /// Read a calibration file's JSON text (`label` names it in errors), checked
    /// ([`CalibrationFile::check`]); warnings are dropped.
    pub fn from_json(text: &str, label: &str) -> Result<Calibration> {
        Calibration::from_json_checked(text, label).map(|(c, _)| c)
    }

    /// [`Calibration::from_json`] with the warnings of the check (a newer minor version).
    pub fn from_json_checked(text: &str, label: &str) -> Result<(Calibration, Vec<String>)> {
        let f: CalibrationFile = serde_json::from_str(text).map_err(|e| {
            parse_error(
                label,
                Some(e.line()),
                Some(e.column()),
                format!(
                    "not a valid accalib calibration file: {}",
                    crate::io::columns::quote(&e.to_string())
                ),
            )
        })?;
        f.into_checked(label)
    }

    /// Write the calibration file, whole or not at all (a read-only target is refused).
    pub fn save(&self, path: &Path) -> Result<()> {
        self.save_guarded(path, &OutputGuard::default())
    }

    /// [`Calibration::save`] once `guard` accepts the path (not an input; a read-only target
    /// only when forced).
    pub fn save_guarded(&self, path: &Path, guard: &OutputGuard) -> Result<()> {
        let mut text = self.to_json();
        text.push('\n');
        write_atomic_guarded(path, text.as_bytes(), guard)
    }

    /// Read a calibration file (checked, [`CalibrationFile::check`]; warnings dropped).
    pub fn load(path: &Path) -> Result<Calibration> {
        Calibration::load_checked(path).map(|(c, _)| c)
    }

    /// [`Calibration::load`] with the warnings of the check, for the caller to show.
    pub fn load_checked(path: &Path) -> Result<(Calibration, Vec<String>)> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(path, e, "cannot read the calibration file"))?;
        Calibration::from_json_checked(&text, &path.display().to_string())
    }
}

#[cfg(test)]
mod tests {
    use crate::pipeline::Calibration;

    fn good() -> serde_json::Value {
        let sim = crate::simulate::batch::Simulation::rough_stand(crate::Plan::optimal18(), 3);
        let data = crate::simulate::batch::simulate(&sim).unwrap();
        let request = crate::pipeline::CalibrateRequest::default()
            .budget(Some(crate::PriorBudget::default()));
        let cal = crate::pipeline::calibrate(&data.observations, &request).unwrap();
        serde_json::from_str(&cal.to_json()).unwrap()
    }

    fn refused(v: &serde_json::Value) -> String {
        Calibration::from_json(&v.to_string(), "cal.json")
            .unwrap_err()
            .to_string()
    }

    /// The mounting rotation (docs/method.md 4.12) round-trips, a file without it still loads,
    /// and one whose matrix is not the rotation of its rotation vector is refused.
    #[test]
    fn mounting_rotation_round_trips_and_is_checked() {
        let g = good();
        assert!(g.get("mounting_rotation").is_none() && g.get("carried_by").is_none());
        let cal = Calibration::from_json(&g.to_string(), "cal.json").unwrap();
        assert!(cal.mounting_rotation.is_none());
        assert!(
            cal.carried_by
                .iter()
                .all(|c| *c == Some(crate::Carrier::Norm))
        );
        let r = nalgebra::Rotation3::new(nalgebra::Vector3::new(1e-3, -2e-3, 5e-3));
        let m = crate::method::vector::MountingRotation::of(r.matrix(), Some(1e-5));
        let mut v = g.clone();
        v["mounting_rotation"] = serde_json::to_value(&m).unwrap();
        v["carried_by"] = serde_json::json!({"skew_12": "vector", "bias_1": "norm+vector"});
        let back = Calibration::from_json(&v.to_string(), "cal.json").unwrap();
        assert_eq!(back.mounting_rotation.as_ref(), Some(&m));
        assert_eq!(back.carried_by[6], Some(crate::Carrier::Vector));
        assert_eq!(back.carried_by[0], Some(crate::Carrier::Both));
        assert_eq!(back.carried_by[7], Some(crate::Carrier::Norm));
        let again: serde_json::Value = serde_json::from_str(&back.to_json()).unwrap();
        assert_eq!(again["mounting_rotation"], v["mounting_rotation"]);
        v["mounting_rotation"]["matrix"][0][1] = serde_json::json!(0.3);
        let e = refused(&v);
        assert!(e.contains("field `mounting_rotation`"), "{e}");
    }

    #[test]
    fn edited_files_are_refused_naming_the_field() {
        let g = good();
        assert!(Calibration::from_json(&g.to_string(), "cal.json").is_ok());
        let mut v = g.clone();
        v["matrix"][0][0] = serde_json::json!(1e-12);
        assert!(refused(&v).contains("field `matrix`"), "{}", refused(&v));
        let mut v = g.clone();
        v["matrix"][1][0] = serde_json::json!(0.3);
        assert!(refused(&v).contains("is not symmetric"), "{}", refused(&v));
        let mut v = g.clone();
        v["matrix"] = serde_json::json!([[1.0, 0.9, 0.0], [0.9, 1.0, 0.0], [0.0, 0.0, -1.0]]);
        assert!(
            refused(&v).contains("not positive definite"),
            "{}",
            refused(&v)
        );
        let mut v = g.clone();
        v["skew_rad"]["12"] = serde_json::json!(0.1);
        assert!(refused(&v).contains("field `skew_rad`"), "{}", refused(&v));
        let mut v = g.clone();
        v["guaranteed"]["bias"][0] = serde_json::json!(-1.0);
        assert!(
            refused(&v).contains("field `guaranteed`"),
            "{}",
            refused(&v)
        );
        // Absurd values (issue 20): refused by every reader, since every reader checks here.
        let mut v = g.clone();
        v["bias"][0] = serde_json::json!(1e300);
        let e = refused(&v);
        assert!(
            e.contains("field `bias`") && e.contains("beyond any accelerometer's range"),
            "{e}"
        );
        let mut v = g.clone();
        v["g"] = serde_json::json!(1e300);
        assert!(refused(&v).contains("field `g`"), "{}", refused(&v));
        let mut v = g.clone();
        v["version"] = serde_json::json!("1.0");
        assert!(refused(&v).contains("field `version`"), "{}", refused(&v));
        let mut v = g;
        v["version"] = serde_json::json!("0.9.0");
        let (_, warnings) = Calibration::from_json_checked(&v.to_string(), "cal.json").unwrap();
        assert!(warnings[0].contains("newer than this one"), "{warnings:?}");
    }
}
