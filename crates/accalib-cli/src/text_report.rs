//! The text report of `accalib calibrate` (docs/method.md 4.8–4.10, 5.5): the parameters in
//! engineering units with their guaranteed intervals, the budget with the source of every
//! entry, the iterations, the per-position residuals and the consistency check, and the checks
//! a calibration must pass to exit 0. Used for one accelerometer ([`crate::calibrate`]) and for
//! each of several ([`crate::sensors`]).
//!
//! Entry points: [`render_report`], [`check_failures`].

use crate::render::{Align, Table, sci, sci_opt};
use accalib_core::{
    Budget, BudgetSource, CalibrateRequest, Calibration, Observations, Param, Stop, units,
};
use std::fmt::Write as _;

/// The checks a calibration must pass to exit 0, in words (empty when all pass).
pub fn check_failures(cal: &Calibration, tolerance: f64) -> Vec<String> {
    let mut out = Vec::new();
    if cal.stop == Stop::MaxIterations {
        let u: Vec<f64> = cal.iterations.iter().map(|r| r.update).collect();
        let last = u.last().copied().unwrap_or(f64::NAN);
        let rate = (u.len() >= 2).then(|| u[u.len() - 1] / u[u.len() - 2]);
        out.push(format!(
            "the iteration did not converge in {} iterations (last update {:.3e}, tolerance {:e}{}); the data may be outside the method's small-error range",
            cal.iterations.len(),
            last,
            tolerance,
            match rate {
                Some(c) if c < 1.0 => format!("; still contracting by {c:.3} per iteration"),
                _ => String::new(),
            }
        ));
    }
    if !cal.inconsistent_positions.is_empty() {
        let list: Vec<String> = cal
            .inconsistent_positions
            .iter()
            .map(|p| p.position.to_string())
            .collect();
        let dropped = cal.inconsistent_positions.iter().all(|p| p.dropped);
        out.push(format!(
            "position(s) {} are inconsistent with the error budget{}; check those positions on the stand, or the budget",
            list.join(", "),
            if dropped {
                " (the calibration was redone without them)"
            } else {
                ""
            }
        ));
    }
    if let Some(r) = &cal.no_guarantee {
        out.push(format!("no guarantee: {}", r.message));
    }
    out
}

/// The reading unit's name for the tables: the probable unit, or `reading unit`.
fn reading_unit(g: f64) -> &'static str {
    units::reading_unit(g).unwrap_or("reading unit")
}

fn param_unit(p: Param, g: f64) -> &'static str {
    match p.index() {
        0..=2 => reading_unit(g),
        3..=5 => "1",
        _ => "rad",
    }
}

/// A value in engineering units (mg, ppm, mrad and arcsec), with its half-width.
fn engineering(p: Param, v: f64, hw: Option<f64>, g: f64) -> String {
    let i = p.index();
    let pm = |f: &dyn Fn(f64) -> String| match hw {
        Some(h) => format!("{} ± {}", f(v), f(h)),
        None => f(v),
    };
    match i {
        0..=2 => {
            let mg = pm(&|x| format!("{:.4} mg", units::bias_mg(x, g)));
            if units::reading_unit(g) == Some("m/s²") {
                mg
            } else {
                format!(
                    "{mg} ({})",
                    pm(&|x| format!("{:.3e} m/s²", units::bias_mps2(x, g)))
                )
            }
        }
        3..=5 => pm(&|x| format!("{:.1} ppm", x * units::PPM)),
        _ => format!(
            "{} ({})",
            pm(&|x| format!("{:.4} mrad", x * units::MRAD)),
            pm(&|x| format!("{:.2}″", x * units::ARCSEC))
        ),
    }
}

fn stop_text(cal: &Calibration, tolerance: f64) -> String {
    let last = cal.iterations.last().map_or(f64::NAN, |r| r.update);
    match cal.stop {
        Stop::Converged => format!("converged (last update {last:.2e} < tolerance {tolerance:e})"),
        Stop::FixedCount => format!("fixed number of iterations done (last update {last:.2e})"),
        Stop::MaxIterations => format!(
            "NOT CONVERGED: maximum number of iterations reached (last update {last:.2e} ≥ tolerance {tolerance:e})"
        ),
    }
}

/// A residual: exact zeros say so, rounding-level values (below 1e-12) are not printed as
/// numbers.
fn residual_text(v: f64) -> String {
    if v == 0.0 {
        "0 (exact)".into()
    } else if v.abs() < 1e-12 {
        "0 (< 1e-12)".into()
    } else {
        sci(v, 3)
    }
}

fn per_axis_text(v: &[f64; 3], unit: &str) -> String {
    let f = accalib_core::guarantee::budget::short;
    if v.iter().all(|x| *x == v[0]) {
        format!("{}{unit}", f(v[0]))
    } else {
        format!("{}, {}, {}{unit}", f(v[0]), f(v[1]), f(v[2]))
    }
}

/// The budget table: every entry with its value and source, and what the data said.
fn render_budget(b: &Budget) -> String {
    let mut s = String::new();
    let mut t = Table::new(&[
        ("entry", Align::Left),
        ("value", Align::Right),
        ("source", Align::Left),
    ]);
    let n = &b.noise;
    t.row(vec![
        "noise δ̄ (per axis)".into(),
        if matches!(n.source, BudgetSource::NotUsed) {
            "-".into()
        } else {
            per_axis_text(&n.value, " g'")
        },
        format!(
            "{}{}",
            n.source.describe(),
            if n.per_position.is_some() {
                "; per position, the worst shown"
            } else {
                ""
            }
        ),
    ]);
    for (name, e, unit) in [
        ("stand error ν̄", &b.stand_error, " rad"),
        ("prior a", &b.prior_bound, ""),
        ("bias prior b", &b.bias_bound, " g'"),
        ("g' error ε̄g", &b.g_error, ""),
    ] {
        t.row(vec![
            name.into(),
            if matches!(e.source, BudgetSource::NotUsed) {
                "-".into()
            } else {
                format!("{}{unit}", accalib_core::guarantee::budget::short(e.value))
            },
            e.source.describe(),
        ]);
    }
    s.push_str(&t.render(2));
    if let Some(d) = &n.details {
        let mut parts = Vec::new();
        if let Some(v) = &d.batch_means {
            parts.push(format!("batch means {}", per_axis_text(v, " g'")));
        }
        if let Some(v) = &d.quantisation {
            parts.push(format!("quantisation step {}", per_axis_text(v, " g'")));
        }
        let f = accalib_core::guarantee::budget::short;
        if let Some(v) = d.leave_one_out {
            parts.push(format!("leave-one-out model error {} g'", f(v)));
        }
        if let Some(v) = d.chebyshev_floor {
            parts.push(format!("Chebyshev floor {} g'", f(v)));
        }
        if !d.set_aside.is_empty() {
            parts.push(format!(
                "position(s) {:?} set aside as glitches",
                d.set_aside
            ));
        }
        if !parts.is_empty() {
            let _ = writeln!(s, "  the data: {}", parts.join("; "));
        }
    }
    s
}

/// The human report of a calibration: the verdict first.
pub fn render_report(
    input: &str,
    obs: &Observations,
    cal: &Calibration,
    request: &CalibrateRequest,
) -> String {
    let mut s = String::new();
    let samples: usize = obs.positions().iter().map(|p| p.samples).sum();
    let measured = obs.positions().iter().any(|p| p.measured_direction);
    let verdict = if request.budget.is_none() {
        "no guarantee computed (--no-bounds)".to_string()
    } else {
        cal.verdict()
    };
    let _ = writeln!(s, "{verdict}");
    let _ = writeln!(s, "\naccalib calibration of {input}");
    let _ = writeln!(
        s,
        "  plan {} ({} positions, {} samples, {} directions), g' = {} ({})",
        cal.plan,
        obs.len(),
        samples,
        if measured { "measured" } else { "nominal" },
        cal.g,
        reading_unit(cal.g)
    );
    let asked = request.options.estimator;
    let _ = writeln!(
        s,
        "  estimator {}{}, {} iterations: {}",
        cal.estimator,
        if cal.mounting_rotation.is_some() {
            " over the norm and vector measurements (the stand error admits the directions)"
                .to_string()
        } else if cal.estimator != asked {
            format!(" (asked for {asked}; no closed form for this plan)")
        } else {
            String::new()
        },
        cal.iterations.len(),
        stop_text(cal, request.options.tolerance)
    );

    let _ = writeln!(s, "\nParameters");
    let g = cal.guaranteed.as_ref();
    let mut t = Table::new(&[
        ("parameter", Align::Left),
        ("estimate", Align::Right),
        ("± guaranteed", Align::Right),
        ("guaranteed interval", Align::Left),
        ("unit", Align::Left),
        ("engineering units", Align::Left),
    ]);
    for p in Param::ALL {
        let i = p.index();
        let (value, hw) = match i {
            0..=2 => (Some(cal.parameters.bias[i]), g.and_then(|g| g.bias[i])),
            3..=5 => (
                Some(cal.parameters.scale_error[i - 3]),
                g.and_then(|g| g.scale_error[i - 3]),
            ),
            _ => (
                cal.parameters.skew_rad[i - 6],
                g.and_then(|g| g.skew_rad[i - 6]),
            ),
        };
        match value {
            Some(v) if cal.identified[i] => {
                let interval = hw.map_or_else(
                    || "-".to_string(),
                    |h| format!("[{}, {}]", sci(v - h, 4), sci(v + h, 4)),
                );
                t.row(vec![
                    p.name().into(),
                    sci(v, 6),
                    sci_opt(hw, 2, "-"),
                    interval,
                    param_unit(p, cal.g).into(),
                    engineering(p, v, hw, cal.g),
                ]);
            }
            _ => t.row(vec![
                p.name().into(),
                "not identified".into(),
                String::new(),
                format!("(plan {} does not determine it)", cal.plan),
                param_unit(p, cal.g).into(),
                String::new(),
            ]),
        }
    }
    s.push_str(&t.render(2));
    match (g, &cal.no_guarantee, &request.budget) {
        (Some(g), _, _) => {
            let _ = writeln!(
                s,
                "  guaranteed ({}; direction-error contraction {:.3}): {}",
                g.kind, g.contraction, g.statement
            );
        }
        (None, Some(r), _) => {
            let _ = writeln!(s, "  NO GUARANTEE: {}", r.message);
        }
        (None, None, Some(_)) => {
            let _ = writeln!(s, "  no guaranteed intervals");
        }
        (None, None, None) => {
            let _ = writeln!(s, "  no guaranteed intervals (--no-bounds)");
        }
    }
    // Which measurements carried each parameter, and the mounting rotation they identify
    // (docs/method.md 4.12).
    if cal.budget.is_some() {
        let group = |c: accalib_core::Carrier| -> Vec<&str> {
            Param::ALL
                .iter()
                .filter(|p| cal.carried_by[p.index()] == Some(c))
                .map(|p| p.name())
                .collect()
        };
        let parts: Vec<String> = [
            accalib_core::Carrier::Norm,
            accalib_core::Carrier::Vector,
            accalib_core::Carrier::Both,
        ]
        .into_iter()
        .filter_map(|c| {
            let names = group(c);
            (!names.is_empty()).then(|| format!("{} ({})", names.join(", "), c.as_str()))
        })
        .collect();
        let _ = writeln!(s, "  carried by the measurements: {}", parts.join("; "));
    }
    if let Some(m) = &cal.mounting_rotation {
        let v = m.rotation_vector;
        let _ = writeln!(
            s,
            "  mounting rotation of the block frame against the stand (vector measurement): rotation vector ({}, {}, {}) rad, angle {} rad{}",
            sci(v[0], 4),
            sci(v[1], 4),
            sci(v[2], 4),
            sci((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(), 4),
            m.half_width_rad
                .map_or_else(String::new, |h| format!(", error angle ≤ {}", sci(h, 2)))
        );
    }
    if let Some(b) = &cal.budget {
        let _ = writeln!(s, "\nBudget (relative to g', angles in rad)");
        s.push_str(&render_budget(b));
    }

    let _ = writeln!(s, "\nResiduals per position (relative to g')");
    let mut t = Table::new(&[
        ("position", Align::Right),
        ("samples", Align::Right),
        ("|A|/g'-1 before", Align::Right),
        ("|f|/g'-1 after", Align::Right),
        ("fit residual", Align::Right),
        ("bound", Align::Right),
        ("drop-one residual", Align::Right),
        ("bound", Align::Right),
        ("within bounds", Align::Left),
    ]);
    for r in &cal.residuals {
        let n = obs
            .positions()
            .iter()
            .find(|p| p.position == r.position)
            .map_or(String::new(), |p| p.samples.to_string());
        let fit_ok = r.bound.map(|b| r.fit_residual.abs() <= b);
        let drop_ok = match (r.drop_one, r.drop_one_bound) {
            (Some(d), Some(b)) => Some(d.abs() <= b),
            _ => None,
        };
        let within = match (fit_ok, drop_ok) {
            (None, None) => "-",
            (Some(false), _) | (_, Some(false)) => "NO",
            _ => "yes",
        };
        t.row(vec![
            r.position.to_string(),
            n,
            residual_text(r.norm_error_before),
            residual_text(r.norm_error_after),
            residual_text(r.fit_residual),
            r.bound.map_or("-".into(), residual_text),
            r.drop_one.map_or("-".into(), residual_text),
            r.drop_one_bound.map_or("-".into(), residual_text),
            within.into(),
        ]);
    }
    s.push_str(&t.render(2));

    let _ = writeln!(s, "\nIteration trace");
    let mut t = Table::new(&[
        ("iteration", Align::Right),
        ("update", Align::Right),
        ("z rms", Align::Right),
        ("bias_1", Align::Right),
        ("bias_2", Align::Right),
        ("bias_3", Align::Right),
        ("scale_error_1", Align::Right),
        ("scale_error_2", Align::Right),
        ("scale_error_3", Align::Right),
        ("skew_12", Align::Right),
        ("skew_13", Align::Right),
        ("skew_23", Align::Right),
    ]);
    for r in &cal.iterations {
        let mut row = vec![r.iteration.to_string(), sci(r.update, 2), sci(r.z_rms, 2)];
        row.extend(r.parameters.bias.iter().map(|v| sci(*v, 4)));
        row.extend(r.parameters.scale_error.iter().map(|v| sci(*v, 4)));
        row.extend(r.parameters.skew_rad.iter().map(|v| sci_opt(*v, 4, "-")));
        t.row(row);
    }
    s.push_str(&t.render(2));

    let _ = writeln!(s, "\nInconsistent positions");
    if cal.inconsistent_positions.is_empty() {
        let _ = writeln!(
            s,
            "  {}",
            if request.budget.is_some() {
                "none"
            } else {
                "not checked (--no-bounds)"
            }
        );
    } else {
        let mut t = Table::new(&[
            ("position", Align::Right),
            ("drop-one residual", Align::Right),
            ("bound", Align::Right),
            ("dropped", Align::Left),
        ]);
        for p in &cal.inconsistent_positions {
            t.row(vec![
                p.position.to_string(),
                sci(p.residual, 3),
                sci(p.bound, 3),
                if p.dropped { "yes" } else { "no" }.into(),
            ]);
        }
        s.push_str(&t.render(2));
    }
    s
}
