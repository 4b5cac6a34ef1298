//! `accalib report`: a calibration file drawn as one SVG picture ([`accalib_report`], plotters): per position, the
//! norm errors before and after calibration and the fit residual against its guaranteed bound
//! (log scale); per parameter, the estimate with its guaranteed interval; the gyro panel when
//! the calibration has a gyro. Written atomically, never over the calibration file.
//!
//! Entry points: [`ReportArgs`], [`run`]; the picture is [`accalib_report::render_svg`].

use crate::error::{CliError, Context, Result};
use accalib_core::Calibration;
use std::path::PathBuf;
use std::process::ExitCode;

/// Draw a calibration file as an SVG picture.
///
/// The verdict first: the budget with the source of every entry, or why there is no guarantee
/// (then marked in red and in the title). Top: for each position, |A|/g' − 1 before
/// calibration, |f|/g' − 1 after, the fit residual and the drop-one residual with their
/// guaranteed bounds (absolute values, log scale; exact zeros and rounding below 1e-12 on the
/// bottom edge). Bottom: each bias, scale error and skew angle with its guaranteed interval
/// ("not identified" where the plan does not determine it, "NO GUARANTEE" when refused). A
/// calibration with a gyro adds its panel: the residual angle of every motion between poses
/// (calibrated and with the nominal scale), and each gyro bias and scale error with its
/// guaranteed interval. Half-widths are printed rounded up. The output is never the
/// calibration file itself (`--force` replaces a read-only output, never an input).
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The calibration file (`accalib.calibration/1`).
    #[arg(value_name = "CAL.json")]
    pub calibration: PathBuf,

    /// Write the SVG here (whole or not at all; never over the calibration file).
    #[arg(short, long, value_name = "REPORT.svg")]
    pub output: PathBuf,

    #[command(flatten)]
    pub force: crate::io::ForceArg,
}

/// Run `accalib report`.
pub fn run(args: &ReportArgs) -> Result<ExitCode> {
    let guard = crate::io::guard([&args.calibration], args.force);
    crate::io::check_outputs(&guard, &[&args.output])?;
    let cal = Calibration::load(&args.calibration)
        .context(|| "cannot read the calibration file".into())?;
    let svg = accalib_report::render_svg(&cal, &args.calibration.display().to_string())
        .map_err(|e| CliError::Render(e.0))?;
    crate::io::write_file(&args.output, svg.as_bytes(), &guard, "the report")?;
    crate::io::print(&format!("report written to {}\n", args.output.display()))?;
    Ok(ExitCode::SUCCESS)
}
