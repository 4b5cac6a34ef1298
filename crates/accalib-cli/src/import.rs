//! `accalib import`: a peer's calibration file (imucal, OpenVINS/Kalibr, ROS `imu_calib`) read
//! into an accalib calibration file by [`accalib_core::io::export::import_file`]
//! (docs/method.md 9.4). What the import cannot carry (the rotation of the peer's frame, a
//! missing bias, a gyro section) is printed on stderr.
//!
//! Entry points: [`ImportArgs`], [`run`].

use crate::error::{Context, Result};
use crate::export::{format_arg, unit_arg};
use accalib_core::io::export::{AccelUnit, Format, ImportOptions, import_file};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Import a peer's calibration into an accalib calibration file.
///
/// FORMAT is one of the formats that carry a full model as data: imucal (imucal's
/// FerrarisCalibrationInfo JSON), openvins (OpenVINS/Kalibr IMU intrinsics YAML), ros-imu-calib
/// (the YAML of the ROS imu_calib package). The imported calibration is the model (bias and
/// the symmetric matrix I + Z in the frame closest to the sensitive axes) and g'; it has no
/// iteration trace, residuals or guarantee. Notes on what could not be carried over go to
/// stderr.
#[derive(Debug, clap::Args)]
pub struct ImportArgs {
    /// The peer's calibration file.
    #[arg(value_name = "FILE")]
    pub input: PathBuf,

    /// Its format: imucal, openvins or ros-imu-calib.
    #[arg(long = "from", value_name = "FORMAT", value_parser = format_arg)]
    pub from: Format,

    /// Write the accalib calibration file here (whole or not at all).
    #[arg(short, long, value_name = "CAL.json")]
    pub output: PathBuf,

    /// The unit of the raw readings, when the file does not name it: m/s^2, g, mg or counts.
    #[arg(long, value_name = "UNIT", value_parser = unit_arg)]
    pub unit: Option<AccelUnit>,

    /// The local gravity in m/s^2: g' of the imported calibration
    /// [default: standard gravity, 9.80665].
    #[arg(long, value_name = "M/S^2", value_parser = crate::args::positive)]
    pub gravity: Option<f64>,

    #[command(flatten)]
    pub force: crate::io::ForceArg,
}

/// Run `accalib import`.
pub fn run(args: &ImportArgs) -> Result<ExitCode> {
    let guard = crate::io::guard([&args.input], args.force);
    crate::io::check_outputs(&guard, &[&args.output])?;
    let mut options = ImportOptions::default().unit(args.unit);
    if let Some(g) = args.gravity {
        options = options.gravity_mps2(g);
    }
    let imported = import_file(&args.input, args.from, &options)
        .context(|| format!("cannot import {} as {}", args.input.display(), args.from))?;
    imported
        .calibration
        .save_guarded(&args.output, &guard)
        .context(|| "cannot write the calibration file".into())?;
    let c = &imported.calibration;
    let mut text = String::new();
    for n in &imported.notes {
        text.push_str(&format!("note: {n}\n"));
    }
    text.push_str(&format!(
        "imported {} ({}) into {}: g' = {}, bias {:?}, scale errors {:?}\n",
        args.input.display(),
        args.from,
        args.output.display(),
        c.g,
        c.parameters.bias,
        c.parameters.scale_error
    ));
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
    Ok(ExitCode::SUCCESS)
}
