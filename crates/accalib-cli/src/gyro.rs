//! The gyro side of `accalib calibrate --raw` (docs/method.md 10.11): the flags (`--gyro-unit`,
//! `--gyro-raw-scale`, `--rotation-angle`, `--latitude`, and the recording's `--rows`) turned
//! into the core's [`ImuOptions`]. The gyro section of the report is the report crate's
//! ([`accalib_report::gyro_section`]).
//!
//! Entry points: [`GyroArgs`].

use crate::error::{CliError, Result};
use accalib_core::gyro::{DEFAULT_ROTATION_ANGLE_DEG, GyroOptions, GyroUnit, ImuOptions, RowRange};

fn gyro_unit(s: &str) -> std::result::Result<GyroUnit, String> {
    s.parse::<GyroUnit>().map_err(|e| match e {
        accalib_core::Error::InvalidOption { reason, .. } => reason,
        other => other.to_string(),
    })
}

/// The gyro stage's options (with --gyro-columns, --gyro-file, or the gyro found by its
/// conventional column names when one of these is given).
#[derive(Debug, Clone, clap::Args)]
#[command(next_help_heading = "Gyro")]
pub struct GyroArgs {
    /// The unit of the raw gyro readings: rad/s or deg/s. One of --gyro-unit and
    /// --gyro-raw-scale is needed with gyro columns, unless a section list's rotations
    /// (--sections with x_rot, y_rot, z_rot) tell it; without --gyro-columns they are found by
    /// their conventional names (gx,gy,gz, gyr_x,gyr_y,gyr_z, ...; MCAP and ULog have their own).
    #[arg(long, value_name = "rad/s|deg/s", value_parser = gyro_unit, conflicts_with = "gyro_raw_scale")]
    pub gyro_unit: Option<GyroUnit>,

    /// ADC gyro data: the nominal raw units (counts) per rad/s, the datasheet's sensitivity
    /// (4770 for imu_tk's Xsens log). The fit starts from this scale.
    #[arg(long, value_name = "S", value_parser = crate::args::positive)]
    pub gyro_raw_scale: Option<f64>,

    /// The expected angle (degrees, right-handed about up) of every annotated rotation of the
    /// section list (imucal's x_rot, y_rot, z_rot). Default -360, as imucal assumes.
    #[arg(long, value_name = "DEG", value_parser = crate::args::finite)]
    pub rotation_angle: Option<f64>,

    /// The latitude (degrees, north positive): the vertical Earth rate is removed from the
    /// gyro bias and only the horizontal part is left to the guarantee.
    #[arg(long, value_name = "DEG", value_parser = crate::args::finite)]
    pub latitude: Option<f64>,

    /// Calibrate the accelerometer alone, although the section list names rotations and the
    /// recording has gyro columns (which calibrate the gyro too by default).
    #[arg(long, conflicts_with_all = ["gyro_unit", "gyro_raw_scale", "rotation_angle", "latitude", "gyro_columns", "gyro_file"])]
    pub no_gyro: bool,
}

impl GyroArgs {
    /// The flags given that only the gyro stage uses.
    pub fn given(&self) -> Option<&'static str> {
        [
            ("--gyro-unit", self.gyro_unit.is_some()),
            ("--gyro-raw-scale", self.gyro_raw_scale.is_some()),
            ("--rotation-angle", self.rotation_angle.is_some()),
            ("--latitude", self.latitude.is_some()),
        ]
        .iter()
        .find(|(_, g)| *g)
        .map(|(f, _)| *f)
    }

    /// The core's options when the recording has gyro columns (`Some`), checked: the unit is
    /// given, or told by the `rotations` annotated rotations (the core infers it); without gyro
    /// columns, no gyro flag may be (`None`). `rows`: the recording's rows for both sensors.
    pub fn options(
        &self,
        has_gyro: bool,
        rows: Option<RowRange>,
        rotations: usize,
    ) -> Result<Option<ImuOptions>> {
        if !has_gyro {
            if let Some(flag) = self.given() {
                return Err(CliError::Input(format!(
                    "{flag} is for the gyro stage, but no gyro columns are named; give them with --gyro-columns gx,gy,gz (and the accelerometer's --accel-columns), or --gyro-file FILE"
                )));
            }
            return Ok(None);
        }
        let unit = match (self.gyro_unit, self.gyro_raw_scale) {
            (Some(u), _) => Some(u),
            (None, Some(s)) => Some(GyroUnit::Raw { per_rad_s: s }),
            (None, None) if rotations > 0 => None,
            (None, None) => {
                return Err(CliError::Input(
                    "the gyro unit is missing: give --gyro-unit rad/s or --gyro-unit deg/s, or --gyro-raw-scale S (nominal counts per rad/s) for ADC data (a section list with rotations, --sections, tells it)".into(),
                ));
            }
        };
        let gyro = GyroOptions::default().latitude_deg(self.latitude);
        let options = ImuOptions::new(match unit {
            Some(u) => gyro.unit(u),
            None => gyro,
        })
        .unit_from_rotations(unit.is_none())
        .rotation_angle_deg(self.rotation_angle.unwrap_or(DEFAULT_ROTATION_ANGLE_DEG))
        .rows(rows);
        options
            .validate()
            .map_err(|e| CliError::Input(format!("invalid gyro option: {e}")))?;
        Ok(Some(options))
    }
}
