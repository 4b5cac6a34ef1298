//! `accalib export`: a calibration file written in the format of the place it is used
//! (imucal, a C header, Rust code, PX4 or ArduPilot parameters, OpenVINS or ROS `imu_calib`
//! YAML), by [`accalib_core::io::export::export`] (docs/method.md 9). Also the value parsers
//! `accalib import` shares.
//!
//! Entry points: [`ExportArgs`], [`run`].

use crate::error::{Context, Result};
use accalib_core::Calibration;
use accalib_core::io::export::{AccelUnit, Export, ExportOptions, Format, GyroUnit, export};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Export a calibration to where calibrations are used.
///
/// FORMAT is one of: imucal (imucal's FerrarisCalibrationInfo JSON), c-header (C99, static
/// const values and inline float/double correction functions), rust (a const
/// accalib_model::TriadModel), px4 (QGroundControl parameter file, CAL_ACC0_*), ardupilot
/// (.parm file, INS_ACCOFFS_*, INS_ACCSCAL_*), openvins (OpenVINS/Kalibr IMU intrinsics YAML),
/// ros-imu-calib (the YAML of the ROS imu_calib package).
///
/// PX4 and ArduPilot hold a per-axis offset and scale only: accalib writes the values that
/// minimise the worst-case error over all orientations and prints that error. With a
/// guaranteed calibration every export states the guaranteed bound on the error of its
/// correction (rounded up). A calibration with a gyro writes it where the format has a gyro
/// section (imucal, openvins, c-header and rust, with its g-sensitivity). What the file cannot
/// hold (a gyro for px4, ardupilot and ros-imu-calib; OpenVINS reads no accelerometer bias) is
/// printed on stderr and written in the file's comments.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The calibration file (`accalib.calibration/1`).
    #[arg(value_name = "CAL.json")]
    pub calibration: PathBuf,

    /// The format: imucal, c-header, rust, px4, ardupilot, openvins or ros-imu-calib.
    #[arg(long = "to", value_name = "FORMAT", value_parser = format_arg)]
    pub to: Format,

    /// Write the file here (whole or not at all); without it, print it on stdout.
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,

    /// The unit of the calibration's readings: m/s^2, g, mg or counts [default: from g'].
    #[arg(long, value_name = "UNIT", value_parser = unit_arg)]
    pub unit: Option<AccelUnit>,

    /// c-header and rust: the unit of the corrected readings: m/s^2, g, mg (or counts)
    /// [default: the readings' unit].
    #[arg(long, value_name = "UNIT", value_parser = unit_arg)]
    pub output_unit: Option<AccelUnit>,

    /// The local gravity in m/s^2: the physical value of g' for readings in counts
    /// [default: standard gravity, 9.80665].
    #[arg(long, value_name = "M/S^2", value_parser = crate::args::positive)]
    pub gravity: Option<f64>,

    /// c-header and rust: the identifier prefix [default: accel].
    #[arg(long, value_name = "IDENT")]
    pub name: Option<String>,

    /// imucal: the output unit of the gyro section: deg/s or rad/s [default: deg/s].
    #[arg(long, value_name = "UNIT", value_parser = gyro_arg)]
    pub gyro_unit: Option<GyroUnit>,

    #[command(flatten)]
    pub force: crate::io::ForceArg,
}

/// A format name.
pub fn format_arg(s: &str) -> std::result::Result<Format, String> {
    s.parse::<Format>().map_err(|e| match e {
        accalib_core::Error::InvalidOption { reason, .. } => reason,
        other => other.to_string(),
    })
}

/// An accelerometer unit.
pub fn unit_arg(s: &str) -> std::result::Result<AccelUnit, String> {
    s.parse::<AccelUnit>().map_err(|e| match e {
        accalib_core::Error::InvalidOption { reason, .. } => reason,
        other => other.to_string(),
    })
}

fn gyro_arg(s: &str) -> std::result::Result<GyroUnit, String> {
    s.parse::<GyroUnit>().map_err(|e| match e {
        accalib_core::Error::InvalidOption { reason, .. } => reason,
        other => other.to_string(),
    })
}

fn summary(e: &Export, out: Option<&PathBuf>) -> String {
    let mut text = String::new();
    for n in &e.notes {
        text.push_str(&format!("note: {n}\n"));
    }
    if let Some(p) = out {
        text.push_str(&format!("{} export written to {}\n", e.format, p.display()));
    }
    text
}

/// Run `accalib export`.
pub fn run(args: &ExportArgs) -> Result<ExitCode> {
    let guard = crate::io::guard([&args.calibration], args.force);
    if let Some(path) = &args.output {
        crate::io::check_outputs(&guard, &[path])?;
    }
    let cal = Calibration::load(&args.calibration)
        .context(|| "cannot read the calibration file".into())?;
    let mut options = ExportOptions::default()
        .unit(args.unit)
        .output_unit(args.output_unit)
        .name(args.name.clone())
        .gyro_unit(args.gyro_unit)
        .source(args.calibration.display().to_string());
    if let Some(g) = args.gravity {
        options = options.gravity_mps2(g);
    }
    let e = export(&cal, args.to, &options).context(|| {
        format!(
            "cannot export {} to {}",
            args.calibration.display(),
            args.to
        )
    })?;
    match &args.output {
        Some(path) => crate::io::write_file(
            path,
            e.text.as_bytes(),
            &guard,
            &format!("the {} export", args.to),
        )?,
        None => crate::io::print(&e.text)?,
    }
    let mut err = std::io::stderr().lock();
    let _ = err.write_all(summary(&e, args.output.as_ref()).as_bytes());
    Ok(ExitCode::SUCCESS)
}
