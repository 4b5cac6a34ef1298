//! The gyro section of a calibration's report (docs/method.md 10.11): the parameters with
//! their first-order guaranteed half-widths (rounded up) and white-noise standard errors, the
//! g-sensitivity, the method, the budget with its sources, the residuals per motion and
//! rotation, and the guarantee statement; and the gyro's checks. Every number comes from
//! [`accalib_core::gyro`].
//!
//! Entry points: [`gyro_section`], [`gyro_failures`], [`gyro_parameter_rows`].

use crate::document::Report;
use crate::table::{Align, Table};
use accalib_core::gyro::{GSensitivityStatus, GyroCalibration, GyroEstimator, GyroParam};
use accalib_core::io::number::{
    Notation, Rounding, bound, bound_opt, estimate, format, interval_of, short_bound,
};

fn fixed(v: f64, decimals: usize) -> String {
    format(v, Notation::Fixed, decimals, Rounding::Nearest)
}

fn fixed_opt(v: Option<f64>, decimals: usize) -> String {
    v.map_or_else(|| "-".into(), |x| fixed(x, decimals))
}

/// One gyro parameter as the report and the picture show it.
#[derive(Debug, Clone, PartialEq)]
pub struct GyroParameterRow {
    /// Its name (`gyro_bias_1`, `gyro_scale_error_1`, `x12`, ...).
    pub name: String,
    /// Its unit (the raw gyro unit for the biases, `1` otherwise).
    pub unit: String,
    /// The estimate.
    pub value: f64,
    /// The first-order guaranteed half-width, when the data respect the budget.
    pub half_width: Option<f64>,
    /// The guaranteed interval (computed outward).
    pub interval: Option<(f64, f64)>,
    /// The white-noise standard error (1σ).
    pub standard_error: f64,
}

/// The gyro's biases, scale errors and cross-axis terms with their intervals, in that order.
pub fn gyro_parameter_rows(g: &GyroCalibration) -> Vec<GyroParameterRow> {
    let iv = g.intervals.as_ref();
    let se = &g.standard_errors;
    let unit = g.unit.as_str().to_string();
    let row = |name: String, unit: &str, value: f64, hw: Option<f64>, s: f64| GyroParameterRow {
        name,
        unit: unit.to_string(),
        value,
        half_width: hw,
        interval: hw.map(|h| interval_of(value, h)),
        standard_error: s,
    };
    let mut rows = Vec::new();
    for i in 0..3 {
        rows.push(row(
            format!("gyro_bias_{}", i + 1),
            &unit,
            g.bias[i],
            iv.map(|v| v.bias[i]),
            se.bias[i],
        ));
    }
    for i in 0..3 {
        rows.push(row(
            GyroParam::ALL[i].name().into(),
            "1",
            g.scale_error[i],
            iv.map(|v| v.scale_error[i]),
            se.scale_error[i],
        ));
    }
    for (k, p) in GyroParam::CROSS.iter().enumerate() {
        rows.push(row(
            p.name().into(),
            "1",
            g.cross_axis[k],
            iv.map(|v| v.cross_axis[k]),
            se.cross_axis[k],
        ));
    }
    rows
}

/// The gyro section of the report; `rows` are the recording's rows the gyro used and their
/// total, when known.
pub fn gyro_section(g: &GyroCalibration, rows: Option<(usize, usize, usize)>) -> Report {
    let mut r = Report::new();
    let unit = g.unit.as_str();
    r.line(format!(
        "  raw unit {unit} ({} raw units per rad/s nominal){}; method {}; estimator {}; {} Levenberg–Marquardt step(s), {}",
        g.unit.per_rad_s(),
        rows.map_or_else(String::new, |(a, b, total)| format!(
            "; rows {a}..{b} of {total}"
        )),
        g.method.as_str(),
        match g.estimator {
            GyroEstimator::LeastSquares => "least squares",
            GyroEstimator::Minimax => "minimax",
        },
        g.iterations,
        if g.converged {
            "converged"
        } else {
            "NOT CONVERGED"
        }
    ));
    r.line(
        "  model: raw = matrix · w + bias + g_sensitivity · f, w in rad/s in the accelerometer's calibrated frame; matrix = nominal · (I + X)",
    );
    let iv = g.intervals.as_ref();
    let mut t = Table::new(&[
        ("parameter", Align::Left),
        ("estimate", Align::Right),
        ("± guaranteed (1st order)", Align::Right),
        ("± 1σ white noise", Align::Right),
        ("unit", Align::Left),
    ]);
    for p in gyro_parameter_rows(g) {
        t.row(vec![
            p.name,
            estimate(p.value, 6),
            bound_opt(p.half_width, 2, "-"),
            estimate(p.standard_error, 2),
            p.unit,
        ]);
    }
    r.table(t, 2);
    match (&g.g_sensitivity, g.g_sensitivity_status) {
        (Some(m), _) => {
            r.line(format!(
                "  g-sensitivity G ({unit} per unit of the corrected accelerometer output), rows:"
            ));
            for (i, row) in m.iter().enumerate() {
                let hw = iv
                    .and_then(|v| v.g_sensitivity)
                    .map(|h| {
                        format!(
                            "  ± [{}, {}, {}]",
                            bound(h[i][0], 2),
                            bound(h[i][1], 2),
                            bound(h[i][2], 2)
                        )
                    })
                    .unwrap_or_default();
                r.line(format!(
                    "    [{}, {}, {}]{hw}",
                    estimate(row[0], 4),
                    estimate(row[1], 4),
                    estimate(row[2], 4)
                ));
            }
        }
        (None, GSensitivityStatus::NotIdentified) => r.line(
            "  g-sensitivity: not identified (the static poses do not determine it: fewer than four, or near one plane)",
        ),
        (None, _) => r.line("  g-sensitivity: not modelled"),
    }
    match iv {
        Some(v) => r.line(format!("  guaranteed: {}", v.statement)),
        None => r.line(format!(
            "  NO GUARANTEE: the data contradict the gyro budget (consistency ratio {} > 1); the rows beyond their bounds are listed below",
            fixed(g.consistency.ratio, 3)
        )),
    }
    r.line(format!(
        "  consistency with the budget: {} (ratio {})",
        if g.consistency.consistent {
            "consistent"
        } else {
            "INCONSISTENT"
        },
        fixed(g.consistency.ratio, 3)
    ));
    for row in &g.consistency.rows {
        r.line(format!(
            "    {:?} {}: residual {} × its bound",
            row.kind,
            row.index,
            fixed(row.ratio, 3)
        ));
    }

    r.heading("  Gyro budget");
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
                short_bound(e.value),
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
    r.table(t, 4);

    let res = &g.residuals;
    r.heading(format!(
        "  Gyro residuals: motions RMS {}° (largest {}°; nominal scale and axes {}°), rotations RMS {}°, static fit RMS [{}, {}, {}] {unit}",
        fixed_opt(res.motion_rms_deg, 3),
        fixed_opt(res.motion_max_deg, 3),
        fixed_opt(res.nominal_motion_rms_deg, 3),
        fixed_opt(res.rotation_rms_deg, 3),
        estimate(res.static_rms[0], 2),
        estimate(res.static_rms[1], 2),
        estimate(res.static_rms[2], 2)
    ));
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
                fixed(m.start_s, 2),
                fixed(m.end_s, 2),
                fixed(m.rotation_deg, 2),
                fixed(m.residual_deg, 3),
                fixed(m.nominal_residual_deg, 3),
            ]);
        }
        r.table(t, 4);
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
        for rot in &g.rotations {
            t.row(vec![
                rot.label.clone().unwrap_or_else(|| rot.index.to_string()),
                fixed(rot.start_s, 2),
                fixed(rot.end_s, 2),
                fixed(rot.expected_deg, 1),
                fixed(rot.measured_deg, 3),
                fixed(rot.axis_deviation_deg, 3),
            ]);
        }
        r.table(t, 4);
    }
    let used = g.statics.iter().filter(|x| x.used_for_bias).count();
    r.line(format!(
        "  static intervals: {} ({used} used for the bias, the others drifting or turning)",
        g.statics.len()
    ));
    if let Some(lat) = g.latitude_deg {
        r.line(format!(
            "  latitude {lat}°: the vertical Earth rate removed"
        ));
    }
    for n in &g.notes {
        r.line(format!("  note: {n}"));
    }
    r
}

/// The gyro's checks, in words (empty when all pass): not converged, or no guarantee (the
/// core's, [`accalib_core::batch::spec::gyro_failures`]).
pub fn gyro_failures(g: &GyroCalibration) -> Vec<String> {
    accalib_core::batch::spec::gyro_failures(g)
}
