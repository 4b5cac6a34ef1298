//! Exports of a calibration to the formats where calibrations are used, and imports from the
//! peers' formats (docs/method.md 9).
//!
//! A calibration's model is a = M f + b in the reading unit, with M = I + Z symmetric in the
//! frame Op* (docs/method.md 2.4). Every format writes some affine map between a raw reading
//! and a corrected one, in its own units and with its own conventions; this module converts
//! the model once ([`FormatModel`], docs/method.md 9.1), and each format's file (one per
//! format) only writes and reads text:
//!
//! | format | file | what it holds | import |
//! |---|---|---|---|
//! | [`Format::Imucal`] | imucal's `FerrarisCalibrationInfo` JSON | full model (K_a, R_a, b_a), the gyro (K_g, R_g, K_ga, b_g) or identity | yes |
//! | [`Format::CHeader`] | C99 header, `static const` values, inline float/double correction | full model | no |
//! | [`Format::Rust`] | a `const` [`accalib_model::TriadModel`] | full model | no |
//! | [`Format::Px4`] | QGroundControl parameter file, `CAL_ACC0_*` | per-axis offset and scale | no |
//! | [`Format::Ardupilot`] | `.parm` file, `INS_ACCOFFS_*`, `INS_ACCSCAL_*` | per-axis offset and scale | no |
//! | [`Format::Openvins`] | OpenVINS / Kalibr IMU intrinsics YAML (`Ta`, `R_IMUtoACC`, ...) | full matrix; the bias in an extra key | yes |
//! | [`Format::RosImuCalib`] | YAML of the ROS `imu_calib` package (`SM`, `bias`) | full model | yes |
//!
//! The per-axis formats get the offsets and scales that minimise the worst-case error over all
//! orientations, and that error (docs/method.md 9.2, [`PerAxisFit`]); with a guarantee, every
//! export states the guaranteed bound on the error of its correction (docs/method.md 9.3).
//! A calibration with a gyro ([`Calibration::gyro`]) writes it into the formats with a gyro
//! section (imucal's K_g, R_g, K_ga, b_g by [`crate::gyro::convention::to_imucal`]; OpenVINS'
//! Tw, R_IMUtoGYRO, Tg; the C and Rust code; docs/method.md 9.12); without one those formats get
//! an identity gyro model and say so ([`Export::notes`]).
//!
//! Entry points: [`export`], [`import`], [`import_file`], [`ExportOptions`], [`ImportOptions`].

mod ardupilot;
mod c_header;
mod imucal;
mod openvins;
mod per_axis;
mod px4;
mod ros_imu_calib;
mod rust_const;
mod text;
mod yaml;

pub use per_axis::{PerAxisFit, correction_error_bound, fit_per_axis};

use crate::error::{Error, Result};
use crate::io::number::{Notation, Rounding, format as number};
use crate::method::estimate::Estimator;
use crate::method::observe::STANDARD_GRAVITY_MPS2;
use crate::method::param::PARAM_COUNT;
use crate::method::result::{Parameters, Stop, TriadModel};
use crate::pipeline::Calibration;
use nalgebra::Matrix3;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

/// A target (or source) format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// imucal's `FerrarisCalibrationInfo` JSON (`_format_version` 2.0.0).
    Imucal,
    /// A C99 header with `static const` values and inline correction functions.
    CHeader,
    /// A `const` value of the `no_std` run-time crate `accalib-model`.
    Rust,
    /// A QGroundControl parameter file for PX4 (`CAL_ACC0_XOFF` ... `CAL_ACC0_ZSCALE`).
    Px4,
    /// An ArduPilot `.parm` file (`INS_ACCOFFS_X` ... `INS_ACCSCAL_Z`).
    Ardupilot,
    /// The IMU intrinsics YAML of OpenVINS and Kalibr-style stacks.
    Openvins,
    /// The YAML of the ROS `imu_calib` package.
    RosImuCalib,
}

impl Format {
    /// Every format, in the order of the documentation.
    pub const ALL: [Format; 7] = [
        Format::Imucal,
        Format::CHeader,
        Format::Rust,
        Format::Px4,
        Format::Ardupilot,
        Format::Openvins,
        Format::RosImuCalib,
    ];

    /// The spelling used on the command line and in Python: `imucal`, `c-header`, `rust`,
    /// `px4`, `ardupilot`, `openvins`, `ros-imu-calib`.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::Imucal => "imucal",
            Format::CHeader => "c-header",
            Format::Rust => "rust",
            Format::Px4 => "px4",
            Format::Ardupilot => "ardupilot",
            Format::Openvins => "openvins",
            Format::RosImuCalib => "ros-imu-calib",
        }
    }

    /// Whether the format holds the whole model (a 3 × 3 matrix and a bias); PX4 and
    /// ArduPilot hold a per-axis offset and scale only.
    pub fn holds_full_model(self) -> bool {
        !matches!(self, Format::Px4 | Format::Ardupilot)
    }

    /// Whether [`import`] reads the format: those that carry a full model as data (imucal,
    /// OpenVINS, ROS `imu_calib`). Code (C, Rust) and per-axis parameter files are not read.
    pub fn can_import(self) -> bool {
        matches!(
            self,
            Format::Imucal | Format::Openvins | Format::RosImuCalib
        )
    }

    /// Whether the format has a gyro section (the calibration's gyro when it has one, an
    /// identity model otherwise).
    pub fn has_gyro_section(self) -> bool {
        matches!(
            self,
            Format::Imucal | Format::Openvins | Format::CHeader | Format::Rust
        )
    }

    fn names() -> String {
        Format::ALL
            .iter()
            .map(|f| f.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Format {
    type Err = Error;
    fn from_str(s: &str) -> Result<Format> {
        let t = s.trim().to_ascii_lowercase();
        Format::ALL
            .iter()
            .copied()
            .find(|f| f.as_str() == t)
            .ok_or_else(|| Error::InvalidOption {
                option: "format".into(),
                reason: format!("unknown format `{s}`; the formats are {}", Format::names()),
            })
    }
}

/// An accelerometer unit: of the calibration's readings, or of a format's input or output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AccelUnit {
    /// m/s².
    MetersPerSecond2,
    /// Standard gravity, 9.80665 m/s².
    G,
    /// 10⁻³ standard gravity.
    MilliG,
    /// ADC counts (or any raw unit): converted to m/s² through g' and the local gravity.
    Counts,
}

impl AccelUnit {
    /// Every unit.
    pub const ALL: [AccelUnit; 4] = [
        AccelUnit::MetersPerSecond2,
        AccelUnit::G,
        AccelUnit::MilliG,
        AccelUnit::Counts,
    ];

    /// The spelling used in options and files: `m/s^2`, `g`, `mg`, `counts`.
    pub fn as_str(self) -> &'static str {
        match self {
            AccelUnit::MetersPerSecond2 => "m/s^2",
            AccelUnit::G => "g",
            AccelUnit::MilliG => "mg",
            AccelUnit::Counts => "counts",
        }
    }

    /// One unit in m/s², for the physical units.
    pub fn in_mps2(self) -> Option<f64> {
        match self {
            AccelUnit::MetersPerSecond2 => Some(1.0),
            AccelUnit::G => Some(STANDARD_GRAVITY_MPS2),
            AccelUnit::MilliG => Some(STANDARD_GRAVITY_MPS2 / 1000.0),
            AccelUnit::Counts => None,
        }
    }

    /// The unit whose local gravity is `g` (g' of a calibration): m/s² for g' near 9.8, g near
    /// 1, mg near 1000, counts otherwise ([`UNIT_TOLERANCE`]).
    pub fn infer(g: f64) -> AccelUnit {
        [AccelUnit::MetersPerSecond2, AccelUnit::G, AccelUnit::MilliG]
            .into_iter()
            .find(|u| u.matches_gravity(g))
            .unwrap_or(AccelUnit::Counts)
    }

    fn matches_gravity(self, g: f64) -> bool {
        match self.in_mps2() {
            Some(s) => ((g * s) / STANDARD_GRAVITY_MPS2 - 1.0).abs() <= UNIT_TOLERANCE,
            None => true,
        }
    }
}

impl fmt::Display for AccelUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for AccelUnit {
    type Err = Error;
    fn from_str(s: &str) -> Result<AccelUnit> {
        let t = s.trim().to_ascii_lowercase().replace(' ', "");
        match t.as_str() {
            "m/s^2" | "m/s2" | "m/s²" | "mps2" => Ok(AccelUnit::MetersPerSecond2),
            "g" => Ok(AccelUnit::G),
            "mg" => Ok(AccelUnit::MilliG),
            "counts" | "count" | "adc" | "lsb" | "a.u." | "raw" => Ok(AccelUnit::Counts),
            _ => Err(Error::InvalidOption {
                option: "unit".into(),
                reason: format!(
                    "unknown accelerometer unit `{s}`; the units are m/s^2, g, mg and counts"
                ),
            }),
        }
    }
}

/// How far (relative) g' times the unit may be from standard gravity for the unit to be
/// taken as the calibration's: local gravity is within 0.3% of standard gravity on Earth's
/// surface, so 2% separates m/s², g and mg from each other and from counts.
pub const UNIT_TOLERANCE: f64 = 0.02;

/// The gyro unit: the one of the gyro stage ([`crate::gyro::GyroUnit`]); an export's gyro
/// output unit is rad/s or deg/s.
pub use crate::gyro::GyroUnit;

/// Options of an export.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ExportOptions {
    /// The unit of the calibration's readings; `None` infers it from g' ([`AccelUnit::infer`]).
    /// A physical unit must agree with g' (g' is the local gravity in that unit).
    pub unit: Option<AccelUnit>,
    /// The unit of the corrected readings, for `c-header` and `rust` (the other formats have
    /// a fixed unit); `None` keeps the reading unit, like `accalib apply`.
    pub output_unit: Option<AccelUnit>,
    /// The local gravity in m/s²: the physical value of g' when the readings are in counts.
    pub gravity_mps2: f64,
    /// The identifier prefix of the `c-header` and `rust` exports (`accel` by default).
    pub name: Option<String>,
    /// The output unit of the gyro section of an `imucal` export (deg/s by default; rad/s).
    pub gyro_unit: Option<GyroUnit>,
    /// What the calibration is called in the output's comments (its file name).
    pub source: String,
}

setters!(ExportOptions {
    unit: Option<AccelUnit>,
    output_unit: Option<AccelUnit>,
    gravity_mps2: f64,
    name: Option<String>,
    gyro_unit: Option<GyroUnit>,
    source: String
});

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            unit: None,
            output_unit: None,
            gravity_mps2: STANDARD_GRAVITY_MPS2,
            name: None,
            gyro_unit: None,
            source: "a calibration".into(),
        }
    }
}

/// The default identifier prefix of the code exports.
pub const DEFAULT_NAME: &str = "accel";

impl ExportOptions {
    /// Check the options on their own (their fit to a format is checked by [`export`]).
    pub fn validate(&self) -> Result<()> {
        check_gravity(self.gravity_mps2)?;
        if let Some(n) = &self.name {
            check_identifier(n)?;
        }
        Ok(())
    }

    fn check_for(&self, format: Format) -> Result<()> {
        self.validate()?;
        if self.output_unit.is_some() && !matches!(format, Format::CHeader | Format::Rust) {
            return Err(Error::InvalidOption {
                option: "output_unit".into(),
                reason: format!(
                    "{format} has a fixed output unit (m/s^2); the output unit can be chosen for c-header and rust only"
                ),
            });
        }
        if self.name.is_some() && !matches!(format, Format::CHeader | Format::Rust) {
            return Err(Error::InvalidOption {
                option: "name".into(),
                reason: format!(
                    "{format} has no identifiers to name; the name is for c-header and rust"
                ),
            });
        }
        if self.gyro_unit.is_some() && format != Format::Imucal {
            return Err(Error::InvalidOption {
                option: "gyro_unit".into(),
                reason: format!("{format} has no gyro unit to choose; the gyro unit is for imucal"),
            });
        }
        if let Some(GyroUnit::Raw { .. }) = self.gyro_unit {
            return Err(Error::InvalidOption {
                option: "gyro_unit".into(),
                reason: "the gyro section's output unit is deg/s or rad/s, not raw units".into(),
            });
        }
        Ok(())
    }
}

fn check_gravity(g: f64) -> Result<()> {
    if !(g.is_finite() && (9.7..=9.9).contains(&g)) {
        return Err(Error::InvalidOption {
            option: "gravity".into(),
            reason: format!(
                "the local gravity must be given in m/s^2, between 9.7 and 9.9 (standard gravity is 9.80665), got {g}"
            ),
        });
    }
    Ok(())
}

fn check_identifier(n: &str) -> Result<()> {
    let mut chars = n.chars();
    let ok = matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ok {
        return Err(Error::InvalidOption {
            option: "name".into(),
            reason: format!(
                "`{n}` is not an identifier; use letters, digits and `_`, starting with a letter (for example `imu0_accel`)"
            ),
        });
    }
    Ok(())
}

/// What an export produced.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Export {
    /// The format written.
    pub format: Format,
    /// The file's text, whole.
    pub text: String,
    /// What the user must know about the file (no gyro calibration, what the format cannot
    /// hold, the worst-case error of a per-axis format, the guaranteed bound); also in the
    /// file's comments where the format has comments.
    pub notes: Vec<String>,
    /// For the per-axis formats: the exported offsets and scales and their worst-case error.
    pub per_axis: Option<PerAxisFit>,
    /// With a guarantee: the guaranteed bound on the error of the exported correction over all
    /// orientations, in g' (docs/method.md 9.3; for a per-axis format it includes the
    /// worst-case error of dropping the cross-axis terms).
    pub guaranteed_error: Option<f64>,
}

/// The affine map a format writes: a raw reading in the format's input unit relates to the
/// corrected reading in its output unit by `raw = matrix · corrected + offset`, corrected
/// = `inverse · (raw − offset)` (docs/method.md 9.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormatModel {
    /// A = (σ_r/σ_f) M.
    pub matrix: [[f64; 3]; 3],
    /// A⁻¹.
    pub inverse: [[f64; 3]; 3],
    /// c = σ_r b, in the input unit.
    pub offset: [f64; 3],
    /// The input unit (of the raw readings the format expects).
    pub input: AccelUnit,
    /// The output unit (of the corrected readings).
    pub output: AccelUnit,
    /// σ_r: one reading unit in the input unit.
    pub input_factor: f64,
    /// σ_f: one reading unit in the output unit.
    pub output_factor: f64,
}

impl FormatModel {
    /// The corrected reading, output unit, for a raw reading in the input unit.
    pub fn correct(&self, raw: [f64; 3]) -> [f64; 3] {
        let d = [
            raw[0] - self.offset[0],
            raw[1] - self.offset[1],
            raw[2] - self.offset[2],
        ];
        std::array::from_fn(|i| (0..3).map(|j| self.inverse[i][j] * d[j]).sum())
    }
}

/// The resolved units of an export: the reading unit and its value in m/s².
#[derive(Debug, Clone, Copy)]
struct Units {
    reading: AccelUnit,
    /// One reading unit in m/s².
    mps2: f64,
}

fn resolve_units(cal: &Calibration, options: &ExportOptions) -> Result<Units> {
    let g = cal.g;
    let reading = match options.unit {
        None => AccelUnit::infer(g),
        Some(u) => {
            if !u.matches_gravity(g) {
                let guess = AccelUnit::infer(g);
                return Err(Error::InvalidOption {
                    option: "unit".into(),
                    reason: format!(
                        "the calibration's g' = {g} is not the local gravity in {u} (which is near {:.5}); its readings look like {guess}: give that unit (or counts for raw readings)",
                        STANDARD_GRAVITY_MPS2 / u.in_mps2().unwrap_or(1.0)
                    ),
                });
            }
            u
        }
    };
    let mps2 = reading.in_mps2().unwrap_or(options.gravity_mps2 / g);
    Ok(Units { reading, mps2 })
}

/// One unit `u` in m/s² given the resolved reading unit (counts only as the reading unit).
fn unit_factor(u: AccelUnit, units: &Units, format: Format) -> Result<f64> {
    match u.in_mps2() {
        Some(s) => Ok(s),
        None if units.reading == AccelUnit::Counts => Ok(units.mps2),
        None => Err(Error::InvalidOption {
            option: "output_unit".into(),
            reason: format!(
                "{format}: counts as the output unit needs readings in counts; the calibration's readings are in {}",
                units.reading
            ),
        }),
    }
}

fn mat3(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[i][j])
}

fn arr3(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

/// The format's affine map of a calibration (docs/method.md 9.1): the input unit is the
/// reading unit (`imucal`, `c-header`, `rust`) or m/s² (the autopilots and ROS stacks, whose
/// drivers deliver m/s²), the output unit the format's.
fn format_model(
    cal: &Calibration,
    format: Format,
    units: &Units,
    options: &ExportOptions,
) -> Result<FormatModel> {
    let (input, output) = match format {
        Format::Imucal => (units.reading, AccelUnit::MetersPerSecond2),
        Format::CHeader | Format::Rust => {
            (units.reading, options.output_unit.unwrap_or(units.reading))
        }
        Format::Px4 | Format::Ardupilot | Format::Openvins | Format::RosImuCalib => {
            if units.reading == AccelUnit::Counts {
                return Err(Error::NotRepresentable {
                    format: format.as_str().into(),
                    message: format!(
                        "{format} applies its calibration to readings its driver has already converted to m/s^2, but this calibration is of raw readings (counts, g' = {}); calibrate the readings the driver publishes, or export to c-header, rust or imucal, which take raw readings",
                        cal.g
                    ),
                });
            }
            (AccelUnit::MetersPerSecond2, AccelUnit::MetersPerSecond2)
        }
    };
    let input_factor = units.mps2 / unit_factor(input, units, format)?;
    let output_factor = units.mps2 / unit_factor(output, units, format)?;
    let m = cal.model.matrix();
    let b = cal.model.bias();
    let a = mat3(&m) * (input_factor / output_factor);
    let inverse = a.try_inverse().ok_or_else(|| Error::NotRepresentable {
        format: format.as_str().into(),
        message: "the calibration's matrix is singular; the calibration file is corrupted".into(),
    })?;
    Ok(FormatModel {
        matrix: arr3(&a),
        inverse: arr3(&inverse),
        offset: b.map(|v| v * input_factor),
        input,
        output,
        input_factor,
        output_factor,
    })
}

/// The note of an export whose format requires a gyro section, for a calibration without a
/// gyro.
pub const IDENTITY_GYRO_NOTE: &str = "the file has no gyro calibration: the calibration has none (calibrate with the gyro columns of the recording, --gyro-columns), so the gyro section the format requires is the identity model (no bias, unit scale, no misalignment)";

/// The note of a code export (C, Rust) for a calibration without a gyro.
pub const NO_GYRO_NOTE: &str = "the file has no gyro calibration: the calibration has none (calibrate with the gyro columns of the recording, --gyro-columns)";

/// The gyro section of an export (docs/method.md 9.12): raw = matrix · ω + offset in the
/// format's units, ω in `output` in the accelerometer's calibrated frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GyroFormat {
    /// The gyro's affine map (`input`/`output` of the accelerometer type are not used).
    pub model: FormatModel,
    /// The raw gyro unit the format reads (`rad/s`, `deg/s`, `raw`).
    pub input: &'static str,
    /// The unit of the corrected rate (`rad/s`, `deg/s`).
    pub output: &'static str,
    /// The g-sensitivity in raw gyro units per output unit of the accelerometer, when the
    /// format holds it.
    pub g_sensitivity: Option<[[f64; 3]; 3]>,
}

/// The gyro section of a format: imucal reads the raw gyro and writes `gyro_unit`; the code
/// exports read the raw gyro and give rad/s; OpenVINS reads rad/s (its driver's conversion by
/// the nominal scale) and gives rad/s, with the g-sensitivity per m/s² (its `Tg`).
fn gyro_format(
    gyro: &crate::gyro::GyroCalibration,
    format: Format,
    units: &Units,
    accel: &FormatModel,
    options: &ExportOptions,
) -> Result<GyroFormat> {
    let m = mat3(&gyro.model.matrix());
    let b = gyro.model.bias();
    let nominal = gyro.unit.per_rad_s();
    let (input, output, per_out, scale_in) = match format {
        Format::Imucal => {
            let out = options.gyro_unit.unwrap_or(GyroUnit::DegPerSecond);
            (gyro.unit.as_str(), out.as_str(), 1.0 / out.per_rad_s(), 1.0)
        }
        Format::Openvins => ("rad/s", "rad/s", 1.0, 1.0 / nominal),
        _ => (gyro.unit.as_str(), "rad/s", 1.0, 1.0),
    };
    // raw' = scale_in · raw = scale_in · M · per_out · ω_out + scale_in · b.
    let a = m * (scale_in * per_out);
    let inverse = a.try_inverse().ok_or_else(|| Error::NotRepresentable {
        format: format.as_str().into(),
        message: "the gyro matrix is singular; the calibration file is corrupted".into(),
    })?;
    let g_sensitivity = gyro.model.g_sensitivity().map(|g| match format {
        // Per m/s² of the corrected acceleration.
        Format::Imucal | Format::Openvins => arr3(&(mat3(&g) * (scale_in / units.mps2))),
        // Per unit of the accelerometer's corrected output as the code writes it (f_out =
        // σ_f f, so G f = (G / σ_f) f_out).
        _ => arr3(&(mat3(&g) * (scale_in / accel.output_factor))),
    });
    Ok(GyroFormat {
        model: FormatModel {
            matrix: arr3(&a),
            inverse: arr3(&inverse),
            offset: b.map(|v| v * scale_in),
            input: units.reading,
            output: units.reading,
            input_factor: scale_in,
            output_factor: 1.0 / per_out,
        },
        input,
        output,
        g_sensitivity,
    })
}

/// Everything a format writer needs.
struct Context<'a> {
    cal: &'a Calibration,
    model: FormatModel,
    units: Units,
    options: &'a ExportOptions,
    /// The gyro section, when the calibration has a gyro (the writers write an identity gyro
    /// section for `None`).
    gyro: Option<GyroFormat>,
    notes: Vec<String>,
}

impl Context<'_> {
    fn name(&self) -> &str {
        self.options.name.as_deref().unwrap_or(DEFAULT_NAME)
    }

    /// The header lines every file's comments start with.
    fn header_lines(&self, format: Format) -> Vec<String> {
        let mut lines = vec![
            format!(
                "accalib {} export ({}) of {}",
                env!("CARGO_PKG_VERSION"),
                format,
                self.options.source
            ),
            format!(
                "calibration: plan {}, g' = {} {}; readings in {}, corrected readings in {}",
                self.cal.plan, self.cal.g, self.units.reading, self.model.input, self.model.output
            ),
        ];
        lines.extend(self.notes.iter().map(|n| format!("note: {n}")));
        lines
    }
}

/// Export a calibration to a format (docs/method.md 9).
///
/// Errors: [`Error::InvalidOption`] for options that do not fit the calibration or the format
/// (a unit that disagrees with g', an output unit for a format with a fixed one),
/// [`Error::NotRepresentable`] when the format cannot hold the calibration (ArduPilot's ranges,
/// raw counts for a format that reads m/s²).
pub fn export(cal: &Calibration, format: Format, options: &ExportOptions) -> Result<Export> {
    options.check_for(format)?;
    let units = resolve_units(cal, options)?;
    let model = format_model(cal, format, &units, options)?;
    let mut notes = Vec::new();
    let gyro = match (&cal.gyro, format.has_gyro_section()) {
        (Some(g), true) => Some(gyro_format(g, format, &units, &model, options)?),
        (Some(_), false) => {
            notes.push(format!(
                "{format} has no gyro section: the calibration's gyro is not in the file"
            ));
            None
        }
        (None, _) => None,
    };
    if gyro.is_none() {
        match format {
            Format::Imucal | Format::Openvins => notes.push(IDENTITY_GYRO_NOTE.to_string()),
            Format::CHeader | Format::Rust => notes.push(NO_GYRO_NOTE.to_string()),
            _ => {}
        }
    }
    let per_axis = if format.holds_full_model() {
        None
    } else {
        Some(fit_per_axis(cal, &model)?)
    };
    let correction = match &per_axis {
        Some(p) => Matrix3::from_diagonal(&p.scale.into()),
        None => mat3(&cal.model.inverse()),
    };
    // The offsets' f32 rounding adds its constant error to the guaranteed bound as well.
    let rounding = per_axis.map_or(0.0, |p| p.worst_case - p.matrix_part);
    let guaranteed_error = correction_error_bound(cal, &correction).map(|b| b + rounding);
    // Every stated bound rounds up (docs/method.md 8, "Printed numbers").
    let at_most = |v: f64| number(v, Notation::Compact, 3, Rounding::Up);
    if let Some(p) = &per_axis {
        notes.push(format!(
            "{format} holds a per-axis offset and scale only: dropping the cross-axis terms and the skew costs at most {} g' ({} m/s^2) over all orientations (docs/method.md 9.2)",
            at_most(p.worst_case),
            at_most(p.worst_case * cal.g * units.mps2)
        ));
    }
    match (&cal.guaranteed, guaranteed_error) {
        (Some(g), Some(e)) => notes.push(format!(
            "guaranteed: under the calibration's budget ({} guarantee) the error of this correction is at most {} g' ({} m/s^2) over all orientations{}",
            g.kind,
            at_most(e),
            at_most(e * cal.g * units.mps2),
            if per_axis.is_some() { ", the per-axis worst case included" } else { "" }
        )),
        (Some(_), None) => notes.push(
            "the calibration's guarantee does not cover every scale error and skew angle (the plan does not identify them all), so no guaranteed bound on the error of this correction is stated".into(),
        ),
        (None, _) => {}
    }
    let mut ctx = Context {
        cal,
        model,
        units,
        options,
        gyro,
        notes,
    };
    let text = match format {
        Format::Imucal => imucal::write(&ctx)?,
        Format::CHeader => c_header::write(&ctx),
        Format::Rust => rust_const::write(&ctx),
        Format::Px4 => px4::write(&ctx, per_axis.as_ref().expect("per-axis format"))?,
        Format::Ardupilot => ardupilot::write(&ctx, per_axis.as_ref().expect("per-axis format"))?,
        Format::Openvins => openvins::write(&mut ctx)?,
        Format::RosImuCalib => ros_imu_calib::write(&ctx),
    };
    Ok(Export {
        format,
        text,
        notes: ctx.notes,
        per_axis,
        guaranteed_error,
    })
}

/// Options of an import.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ImportOptions {
    /// The unit of the raw readings the file calibrates, when the file does not say (imucal
    /// files name it in `from_acc_unit`; OpenVINS and ROS files read m/s²).
    pub unit: Option<AccelUnit>,
    /// The local gravity in m/s²: g' of the imported calibration for readings in m/s².
    pub gravity_mps2: f64,
}

setters!(ImportOptions {
    unit: Option<AccelUnit>,
    gravity_mps2: f64
});

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            unit: None,
            gravity_mps2: STANDARD_GRAVITY_MPS2,
        }
    }
}

impl ImportOptions {
    /// Check the options.
    pub fn validate(&self) -> Result<()> {
        check_gravity(self.gravity_mps2)
    }
}

/// An imported calibration and what the import could not carry over.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Imported {
    /// The calibration (docs/method.md 9.4: the model, g' and the parameters derived from
    /// them; no iteration trace, residuals or guarantee).
    pub calibration: Calibration,
    /// What the user must know: the rotation between the file's frame and Op*, a missing
    /// bias, a gyro section left out.
    pub notes: Vec<String>,
}

/// What a format reader found: raw = matrix · corrected + offset, with the units.
struct Read {
    matrix: [[f64; 3]; 3],
    offset: [f64; 3],
    /// The raw readings' unit.
    input: AccelUnit,
    /// The corrected readings' unit.
    output: AccelUnit,
    notes: Vec<String>,
}

/// The plan name an imported calibration carries: where it came from.
pub fn imported_plan_name(format: Format) -> String {
    format!("imported from {format}")
}

/// Import a calibration from a peer's file text (`label` names it in errors).
pub fn import(
    text: &str,
    format: Format,
    options: &ImportOptions,
    label: &str,
) -> Result<Imported> {
    options.validate()?;
    let read = match format {
        Format::Imucal => imucal::read(text, label, options)?,
        Format::Openvins => openvins::read(text, label)?,
        Format::RosImuCalib => ros_imu_calib::read(text, label)?,
        other => {
            return Err(Error::InvalidOption {
                option: "format".into(),
                reason: format!(
                    "{other} files cannot be imported: {}; import from imucal, openvins or ros-imu-calib, or keep the accalib calibration file the export was made from",
                    if other.holds_full_model() {
                        "they are code, not data"
                    } else {
                        "they hold a per-axis offset and scale only, not the full model"
                    }
                ),
            });
        }
    };
    into_calibration(read, format, options, label)
}

/// Import a calibration from a peer's file.
pub fn import_file(path: &Path, format: Format, options: &ImportOptions) -> Result<Imported> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::io(path, e, "cannot read the file to import"))?;
    import(&text, format, options, &path.display().to_string())
}

fn parse_error(label: &str, line: Option<usize>, message: String) -> Error {
    Error::Parse {
        path: label.to_string(),
        line,
        column: None,
        message,
    }
}

/// Turn what a reader found into an accalib calibration (docs/method.md 9.4): the matrix in
/// the reading unit, its polar decomposition (the symmetric factor is the calibration's matrix,
/// the rotation between the file's frame and Op* is reported and dropped), g'.
fn into_calibration(
    read: Read,
    format: Format,
    options: &ImportOptions,
    label: &str,
) -> Result<Imported> {
    let mut notes = read.notes;
    if read
        .matrix
        .iter()
        .flatten()
        .chain(read.offset.iter())
        .any(|v| !v.is_finite())
    {
        return Err(parse_error(
            label,
            None,
            "the matrix or the bias has a non-finite entry".into(),
        ));
    }
    let a = mat3(&read.matrix);
    let det = a.determinant();
    if !(det > 0.0) {
        return Err(parse_error(
            label,
            None,
            format!(
                "the calibration matrix has determinant {det:.3e}; a triad's matrix is near the identity (determinant near 1): the file is corrupted or not a calibration of this kind"
            ),
        ));
    }
    let output_mps2 = read.output.in_mps2().ok_or_else(|| {
        parse_error(
            label,
            None,
            "the corrected readings are not in a physical unit".into(),
        )
    })?;
    // One raw unit in m/s²: known for physical units; for counts, the scale that makes the
    // matrix's determinant 1 (g' is then the counts per local gravity).
    let input_mps2 = match read.input.in_mps2() {
        Some(s) => s,
        None => {
            let s = output_mps2 / det.cbrt();
            notes.push(format!(
                "the raw readings are in counts: g' is taken as {:.6} counts (the local gravity {} m/s^2 in the matrix's mean scale), and the scale errors are relative to it",
                options.gravity_mps2 / s,
                options.gravity_mps2
            ));
            s
        }
    };
    let g = options.gravity_mps2 / input_mps2;
    let m = a * (input_mps2 / output_mps2);
    let p = crate::numerics::linalg::spd_sqrt(&(m * m.transpose())).ok_or_else(|| {
        parse_error(
            label,
            None,
            "the calibration matrix is singular; the file is corrupted".into(),
        )
    })?;
    let rotation = p
        .try_inverse()
        .map(|pi| pi * m)
        .unwrap_or_else(Matrix3::identity);
    // The rotation angle from the axis vector and the trace (accurate for small angles,
    // unlike the arccosine of the trace alone).
    let axis = nalgebra::Vector3::new(
        rotation[(2, 1)] - rotation[(1, 2)],
        rotation[(0, 2)] - rotation[(2, 0)],
        rotation[(1, 0)] - rotation[(0, 1)],
    );
    let angle = (0.5 * axis.norm()).atan2(0.5 * (rotation.trace() - 1.0));
    if angle > 1e-9 {
        notes.push(format!(
            "the file's corrected frame is rotated by {angle:.3e} rad from the accelerometer frame Op* (the frame closest to the sensitive axes); accalib's calibration corrects into Op*, so its corrected readings differ from the file's by that rotation (their norms, the scale errors and the skew angles agree)"
        ));
    }
    // The plausibility checks every reader of a calibration applies (the calibration file's).
    crate::io::calibration_file::plausible_g(g)
        .and_then(|()| crate::io::calibration_file::plausible_bias(&read.offset, g))
        .map_err(|why| parse_error(label, None, format!("{why}; the file is corrupted")))?;
    let model = TriadModel::new(read.offset, arr3(&p))
        .map_err(|e| parse_error(label, None, format!("{e}; the file is corrupted")))?;
    let identified = [true; PARAM_COUNT];
    let parameters = Parameters::of(&model, &identified);
    if let Some((i, k)) = parameters
        .scale_error
        .iter()
        .enumerate()
        .find(|(_, k)| k.abs() > IMPORT_SCALE_LIMIT)
    {
        return Err(Error::InvalidOption {
            option: "unit".into(),
            reason: format!(
                "{label}: axis {} has scale error {k:.4} relative to g' = {g} {}: the raw readings are not in {}; give their unit (m/s^2, g, mg or counts)",
                i + 1,
                read.input,
                read.input
            ),
        });
    }
    notes.push(
        "an imported calibration carries the model and g' only: no iteration trace, residuals or guarantee".into(),
    );
    Ok(Imported {
        calibration: Calibration {
            model,
            parameters,
            identified,
            estimator: Estimator::default(),
            iterations: Vec::new(),
            stop: Stop::FixedCount,
            residuals: Vec::new(),
            plan: imported_plan_name(format),
            g,
            budget: None,
            guaranteed: None,
            no_guarantee: None,
            inconsistent_positions: Vec::new(),
            gyro: None,
            mounting_rotation: None,
            point_estimate: None,
            carried_by: std::array::from_fn(|j| {
                identified[j].then_some(crate::method::vector::Carrier::Norm)
            }),
        },
        notes,
    })
}

/// The largest scale error an imported calibration may have: beyond it the raw readings are
/// in another unit than assumed.
pub const IMPORT_SCALE_LIMIT: f64 = 0.5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_inferred_from_g() {
        assert_eq!(AccelUnit::infer(9.80665), AccelUnit::MetersPerSecond2);
        assert_eq!(AccelUnit::infer(9.79), AccelUnit::MetersPerSecond2);
        assert_eq!(AccelUnit::infer(1.0), AccelUnit::G);
        assert_eq!(AccelUnit::infer(999.7), AccelUnit::MilliG);
        assert_eq!(AccelUnit::infer(16384.0), AccelUnit::Counts);
        assert!(AccelUnit::from_str("furlongs").is_err());
        assert_eq!(
            AccelUnit::from_str("m/s²").unwrap(),
            AccelUnit::MetersPerSecond2
        );
    }

    #[test]
    fn formats_round_trip_their_names() {
        for f in Format::ALL {
            assert_eq!(Format::from_str(f.as_str()).unwrap(), f);
        }
        let e = Format::from_str("mavlink").unwrap_err();
        assert!(e.to_string().contains("ros-imu-calib"), "{e}");
    }
}
