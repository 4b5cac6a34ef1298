//! The gyro side of `accalib calibrate --raw` (docs/method.md 10.11): the flags (`--gyro-unit`,
//! `--gyro-raw-scale`, `--rotation-angle`, `--latitude`, and the recording's `--rows`) turned into the core's
//! [`ImuOptions`], and the gyro section of the text report: the parameters with their
//! first-order guaranteed intervals and white-noise standard errors, the method, the budget
//! with its sources, the residuals and the guarantee statement. Every number comes from
//! [`accalib_core::gyro`].
//!
//! Entry points: [`GyroArgs`], [`render_gyro`], [`gyro_failures`].

use crate::error::{CliError, Result};
use crate::render::{Align, Table, sci};
use accalib_core::gyro::{
    DEFAULT_ROTATION_ANGLE_DEG, GSensitivityStatus, GyroCalibration, GyroOptions, GyroParam,
    GyroUnit, ImuOptions, RowRange,
};
use std::fmt::Write as _;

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
    /// --gyro-raw-scale is needed with gyro columns; without --gyro-columns they are found by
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
    /// given; without gyro columns, no gyro flag may be (`None`). `rows`: the recording's rows
    /// for both sensors.
    pub fn options(&self, has_gyro: bool, rows: Option<RowRange>) -> Result<Option<ImuOptions>> {
        if !has_gyro {
            if let Some(flag) = self.given() {
                return Err(CliError::Input(format!(
                    "{flag} is for the gyro stage, but no gyro columns are named; give them with --gyro-columns gx,gy,gz (and the accelerometer's --accel-columns), or --gyro-file FILE"
                )));
            }
            return Ok(None);
        }
        let unit = match (self.gyro_unit, self.gyro_raw_scale) {
            (Some(u), _) => u,
            (None, Some(s)) => GyroUnit::Raw { per_rad_s: s },
            (None, None) => {
                return Err(CliError::Input(
                    "the gyro unit is missing: give --gyro-unit rad/s or --gyro-unit deg/s, or --gyro-raw-scale S (nominal counts per rad/s) for ADC data".into(),
                ));
            }
        };
        let options = ImuOptions::new(GyroOptions::new(unit).latitude_deg(self.latitude))
            .rotation_angle_deg(self.rotation_angle.unwrap_or(DEFAULT_ROTATION_ANGLE_DEG))
            .rows(rows);
        options
            .validate()
            .map_err(|e| CliError::Input(format!("invalid gyro option: {e}")))?;
        Ok(Some(options))
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".into(), |x| sci(x, digits))
}

/// The gyro section of the report.
pub fn render_gyro(g: &GyroCalibration, rows: (usize, usize), total: usize) -> String {
    let mut s = String::new();
    let unit = g.unit.as_str();
    let _ = writeln!(
        s,
        "  raw unit {unit} ({} raw units per rad/s nominal); rows {}..{} of {total}; method {}; estimator {}; {} Levenberg–Marquardt step(s), {}",
        g.unit.per_rad_s(),
        rows.0,
        rows.1,
        g.method.as_str(),
        match g.estimator {
            accalib_core::gyro::GyroEstimator::LeastSquares => "least squares",
            accalib_core::gyro::GyroEstimator::Minimax => "minimax",
        },
        g.iterations,
        if g.converged {
            "converged"
        } else {
            "NOT CONVERGED"
        }
    );
    let _ = writeln!(
        s,
        "  model: raw = matrix · w + bias + g_sensitivity · f, w in rad/s in the accelerometer's calibrated frame; matrix = nominal · (I + X)"
    );
    let iv = g.intervals.as_ref();
    let se = &g.standard_errors;
    let mut t = Table::new(&[
        ("parameter", Align::Left),
        ("estimate", Align::Right),
        ("± guaranteed (1st order)", Align::Right),
        ("± 1σ white noise", Align::Right),
        ("unit", Align::Left),
    ]);
    for i in 0..3 {
        t.row(vec![
            format!("gyro_bias_{}", i + 1),
            sci(g.bias[i], 6),
            opt(iv.map(|v| v.bias[i]), 2),
            sci(se.bias[i], 2),
            unit.into(),
        ]);
    }
    for i in 0..3 {
        t.row(vec![
            GyroParam::ALL[i].name().into(),
            sci(g.scale_error[i], 6),
            opt(iv.map(|v| v.scale_error[i]), 2),
            sci(se.scale_error[i], 2),
            "1".into(),
        ]);
    }
    for (k, p) in GyroParam::CROSS.iter().enumerate() {
        t.row(vec![
            p.name().into(),
            sci(g.cross_axis[k], 6),
            opt(iv.map(|v| v.cross_axis[k]), 2),
            sci(se.cross_axis[k], 2),
            "1".into(),
        ]);
    }
    s.push_str(&t.render(2));
    match (&g.g_sensitivity, g.g_sensitivity_status) {
        (Some(m), _) => {
            let _ = writeln!(
                s,
                "  g-sensitivity G ({unit} per unit of the corrected accelerometer output), rows:"
            );
            for (i, row) in m.iter().enumerate() {
                let hw = iv
                    .and_then(|v| v.g_sensitivity)
                    .map(|h| {
                        format!(
                            "  ± [{}, {}, {}]",
                            sci(h[i][0], 2),
                            sci(h[i][1], 2),
                            sci(h[i][2], 2)
                        )
                    })
                    .unwrap_or_default();
                let _ = writeln!(
                    s,
                    "    [{}, {}, {}]{hw}",
                    sci(row[0], 4),
                    sci(row[1], 4),
                    sci(row[2], 4)
                );
            }
        }
        (None, GSensitivityStatus::NotIdentified) => {
            let _ = writeln!(
                s,
                "  g-sensitivity: not identified (the static poses do not determine it: fewer than four, or near one plane)"
            );
        }
        (None, _) => {
            let _ = writeln!(s, "  g-sensitivity: not modelled");
        }
    }
    match iv {
        Some(v) => {
            let _ = writeln!(s, "  guaranteed: {}", v.statement);
        }
        None => {
            let _ = writeln!(
                s,
                "  NO GUARANTEE: the data contradict the gyro budget (consistency ratio {:.3} > 1); the rows beyond their bounds are listed below",
                g.consistency.ratio
            );
        }
    }
    let _ = writeln!(
        s,
        "  consistency with the budget: {} (ratio {:.3})",
        if g.consistency.consistent {
            "consistent"
        } else {
            "INCONSISTENT"
        },
        g.consistency.ratio
    );
    for r in &g.consistency.rows {
        let _ = writeln!(
            s,
            "    {:?} {}: residual {:.3} × its bound",
            r.kind, r.index, r.ratio
        );
    }

    let _ = writeln!(s, "\n  Gyro budget");
    let b = &g.budget;
    let mut t = Table::new(&[
        ("entry", Align::Left),
        ("value", Align::Right),
        ("source", Align::Left),
        ("how", Align::Left),
    ]);
    let entries = [
        ("sample noise (rad/s)", Some(&b.sample_noise)),
        ("interval mean noise (rad/s)", Some(&b.mean_noise)),
        ("integration (rad)", Some(&b.integration)),
        ("pose direction (rad)", Some(&b.direction)),
        ("rotation axis (rad)", Some(&b.rotation_axis)),
        ("rotation angle (rad)", Some(&b.rotation_angle)),
        ("Earth-rate remainder (rad/s)", Some(&b.earth_rate)),
        (
            "unmodelled g-sensitivity (rad/s per g')",
            b.g_sensitivity.as_ref(),
        ),
    ];
    for (name, e) in entries {
        match e {
            Some(e) => t.row(vec![
                name.into(),
                accalib_core::guarantee::budget::short(e.value),
                e.source.as_str().into(),
                e.note.clone(),
            ]),
            None => t.row(vec![
                name.into(),
                "-".into(),
                "not used".into(),
                String::new(),
            ]),
        }
    }
    s.push_str(&t.render(4));

    let r = &g.residuals;
    let _ = writeln!(
        s,
        "\n  Gyro residuals: motions RMS {}° (largest {}°; nominal scale and axes {}°), rotations RMS {}°, static fit RMS [{}, {}, {}] {unit}",
        opt(r.motion_rms_deg, 3),
        opt(r.motion_max_deg, 3),
        opt(r.nominal_motion_rms_deg, 3),
        opt(r.rotation_rms_deg, 3),
        sci(r.static_rms[0], 2),
        sci(r.static_rms[1], 2),
        sci(r.static_rms[2], 2)
    );
    if !g.motions.is_empty() {
        let mut t = Table::new(&[
            ("motion", Align::Left),
            ("start s", Align::Right),
            ("end s", Align::Right),
            ("rotation °", Align::Right),
            ("residual °", Align::Right),
            ("nominal residual °", Align::Right),
        ]);
        for m in &g.motions {
            t.row(vec![
                format!("{} → {}", m.from, m.to),
                format!("{:.2}", m.start_s),
                format!("{:.2}", m.end_s),
                format!("{:.2}", m.rotation_deg),
                format!("{:.3}", m.residual_deg),
                format!("{:.3}", m.nominal_residual_deg),
            ]);
        }
        s.push_str(&t.render(4));
    }
    if !g.rotations.is_empty() {
        let mut t = Table::new(&[
            ("rotation", Align::Left),
            ("start s", Align::Right),
            ("end s", Align::Right),
            ("expected °", Align::Right),
            ("measured °", Align::Right),
            ("axis from vertical °", Align::Right),
        ]);
        for r in &g.rotations {
            t.row(vec![
                r.label.clone().unwrap_or_else(|| r.index.to_string()),
                format!("{:.2}", r.start_s),
                format!("{:.2}", r.end_s),
                format!("{:.1}", r.expected_deg),
                format!("{:.3}", r.measured_deg),
                format!("{:.3}", r.axis_deviation_deg),
            ]);
        }
        s.push_str(&t.render(4));
    }
    let used = g.statics.iter().filter(|x| x.used_for_bias).count();
    let _ = writeln!(
        s,
        "  static intervals: {} ({used} used for the bias, the others drifting or turning)",
        g.statics.len()
    );
    if let Some(lat) = g.latitude_deg {
        let _ = writeln!(s, "  latitude {lat}°: the vertical Earth rate removed");
    }
    for n in &g.notes {
        let _ = writeln!(s, "  note: {n}");
    }
    s
}

/// The gyro's checks, in words (empty when all pass): not converged, or no guarantee.
pub fn gyro_failures(g: &GyroCalibration) -> Vec<String> {
    let mut out = Vec::new();
    if !g.converged {
        out.push(format!(
            "gyro: the Levenberg–Marquardt fit did not converge in {} steps",
            g.iterations
        ));
    }
    if g.intervals.is_none() {
        out.push(format!(
            "gyro: no guarantee: the data contradict the gyro budget (consistency ratio {:.3})",
            g.consistency.ratio
        ));
    }
    out
}
