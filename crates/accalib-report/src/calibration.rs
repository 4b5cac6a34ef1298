//! The report of a calibration (docs/method.md 4.8–4.10, 5.5): the verdict first, then the
//! parameters in the reading unit and in engineering units with their guaranteed intervals,
//! the budget with the source of every entry, the per-position residuals against their
//! bounds, the iteration trace, the inconsistent positions, and the gyro section when the
//! calibration has one ([`crate::gyro`]); and the checks a calibration must pass. The command
//! line prints it (`accalib calibrate`), Python's `str(cal)` and `_repr_html_` show it, and
//! the picture ([`crate::render_svg`]) draws the same figures ([`parameter_rows`]).
//!
//! Every estimate is printed to the nearest, every bound and half-width rounded up and every
//! interval outward ([`accalib_core::io::number`]).
//!
//! Entry points: [`calibration_report`], [`ReportContext`], [`check_failures`],
//! [`parameter_rows`], [`ParameterRow`].

use crate::document::Report;
use crate::table::{Align, Table};
use accalib_core::io::number::{
    Notation, Rounding, bound, estimate, format, interval, interval_of, short_bound,
};
use accalib_core::{
    Budget, BudgetSource, CalibrateRequest, Calibration, Carrier, Observations, Param, Stop, units,
};

/// What a report knows beside the calibration itself: the command line has the observations
/// and the request, a calibration read from a file or held in Python has neither.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReportContext<'a> {
    /// What was calibrated (a file name), for the heading.
    pub source: Option<&'a str>,
    /// The observations: the samples per position and whether the directions were measured.
    pub observations: Option<&'a Observations>,
    /// The request: the budget and the estimator asked for, the tolerance.
    pub request: Option<&'a CalibrateRequest>,
    /// The rows of the recording the gyro used, `(start, end, total)`.
    pub gyro_rows: Option<(usize, usize, usize)>,
}

/// One parameter as every rendering shows it: its estimate and its guaranteed interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterRow {
    /// The parameter.
    pub param: Param,
    /// The estimate, when the plan identifies the parameter.
    pub value: Option<f64>,
    /// The guaranteed half-width, when there is a guarantee.
    pub half_width: Option<f64>,
    /// The guaranteed interval, containing the true parameter (computed outward).
    pub interval: Option<(f64, f64)>,
}

/// The nine parameters with their estimates and guaranteed intervals, in parameter order.
/// The one place the report, the HTML and the picture take an interval from: the guaranteed
/// interval of the calibration (not centred on the estimate in general, docs/method.md 4.14),
/// or for a calibration file of an earlier version `value ± half-width` computed outward
/// ([`interval_of`]).
pub fn parameter_rows(cal: &Calibration) -> [ParameterRow; 9] {
    let g = cal.guaranteed.as_ref();
    std::array::from_fn(|k| {
        let i = k % 3;
        let (value, half_width) = match k / 3 {
            0 => (Some(cal.parameters.bias[i]), g.and_then(|g| g.bias[i])),
            1 => (
                Some(cal.parameters.scale_error[i]),
                g.and_then(|g| g.scale_error[i]),
            ),
            _ => (cal.parameters.skew_rad[i], g.and_then(|g| g.skew_rad[i])),
        };
        let value = value.filter(|_| cal.identified[k]);
        let given = g.and_then(|g| g.intervals.get(k));
        ParameterRow {
            param: Param::ALL[k],
            value,
            half_width: half_width.filter(|_| value.is_some()),
            interval: match (value, given, half_width) {
                (Some(_), Some([lo, hi]), _) => Some((lo, hi)),
                (Some(v), None, Some(h)) => Some(interval_of(v, h)),
                _ => None,
            },
        }
    })
}

/// The checks a calibration must pass to exit 0, in words (empty when all pass). `tolerance`
/// is the iteration's, when known. They are the core's
/// ([`accalib_core::batch::spec::check_failures`]), which a batch signs units off with.
pub fn check_failures(cal: &Calibration, tolerance: Option<f64>) -> Vec<String> {
    accalib_core::batch::spec::check_failures(cal, tolerance)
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

/// A value and its half-width in one engineering unit: the value to the nearest, the
/// half-width up.
fn with_half_width(
    v: f64,
    hw: Option<f64>,
    notation: Notation,
    digits: usize,
    unit: &str,
) -> String {
    let value = format(v, notation, digits, Rounding::Nearest);
    match hw {
        Some(h) => format!(
            "{value}{unit} ± {}{unit}",
            format(h, notation, digits, Rounding::Up)
        ),
        None => format!("{value}{unit}"),
    }
}

/// A value in engineering units (mg, ppm, mrad and arcsec), with its half-width.
fn engineering(p: Param, v: f64, hw: Option<f64>, g: f64) -> String {
    match p.index() {
        0..=2 => {
            let scale = |x: f64| units::bias_mg(x, g);
            let mg = with_half_width(scale(v), hw.map(scale), Notation::Fixed, 4, " mg");
            if units::reading_unit(g) == Some("m/s²") {
                mg
            } else {
                let s = |x: f64| units::bias_mps2(x, g);
                format!(
                    "{mg} ({})",
                    with_half_width(s(v), hw.map(s), Notation::Compact, 3, " m/s²")
                )
            }
        }
        3..=5 => with_half_width(
            v * units::PPM,
            hw.map(|h| h * units::PPM),
            Notation::Fixed,
            1,
            " ppm",
        ),
        _ => format!(
            "{} ({})",
            with_half_width(
                v * units::MRAD,
                hw.map(|h| h * units::MRAD),
                Notation::Fixed,
                4,
                " mrad"
            ),
            with_half_width(
                v * units::ARCSEC,
                hw.map(|h| h * units::ARCSEC),
                Notation::Fixed,
                2,
                "″"
            )
        ),
    }
}

fn stop_text(cal: &Calibration, tolerance: Option<f64>) -> String {
    let last = cal.iterations.last().map_or(f64::NAN, |r| r.update);
    let last = format(last, Notation::Compact, 2, Rounding::Nearest);
    let tol = |sep: &str| tolerance.map_or_else(String::new, |t| format!(" {sep} tolerance {t:e}"));
    match cal.stop {
        Stop::Converged => format!("converged (last update {last}{})", tol("<")),
        Stop::FixedCount => format!("fixed number of iterations done (last update {last})"),
        Stop::MaxIterations => format!(
            "NOT CONVERGED: maximum number of iterations reached (last update {last}{})",
            tol("≥")
        ),
    }
}

/// A residual (a value, to the nearest): exact zeros say so, rounding-level values (below
/// 1e-12) are not printed as numbers.
fn residual_text(v: f64) -> String {
    if v == 0.0 {
        "0 (exact)".into()
    } else if v.abs() < 1e-12 {
        "0 (< 1e-12)".into()
    } else {
        estimate(v, 3)
    }
}

/// A residual's bound, rounded up (an exact zero says so).
fn bound_text(v: f64) -> String {
    if v == 0.0 {
        "0 (exact)".into()
    } else {
        bound(v, 3)
    }
}

fn per_axis_text(v: &[f64; 3], unit: &str) -> String {
    if v.iter().all(|x| *x == v[0]) {
        format!("{}{unit}", short_bound(v[0]))
    } else {
        format!(
            "{}, {}, {}{unit}",
            short_bound(v[0]),
            short_bound(v[1]),
            short_bound(v[2])
        )
    }
}

/// The budget table: every entry with its value (rounded up: each is a bound) and source, and
/// what the data said.
fn budget_section(b: &Budget, report: &mut Report) {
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
                format!("{}{unit}", short_bound(e.value))
            },
            e.source.describe(),
        ]);
    }
    report.table(t, 2);
    if let Some(d) = &n.details {
        let mut parts = Vec::new();
        if let Some(v) = &d.batch_means {
            parts.push(format!("batch means {}", per_axis_text(v, " g'")));
        }
        if let Some(v) = &d.quantisation {
            parts.push(format!("quantisation step {}", per_axis_text(v, " g'")));
        }
        if let Some(v) = d.leave_one_out {
            parts.push(format!("leave-one-out model error {} g'", short_bound(v)));
        }
        if let Some(v) = d.chebyshev_floor {
            parts.push(format!("Chebyshev floor {} g'", short_bound(v)));
        }
        if !d.set_aside.is_empty() {
            parts.push(format!(
                "position(s) {:?} set aside as glitches",
                d.set_aside
            ));
        }
        if !parts.is_empty() {
            report.line(format!("  the data: {}", parts.join("; ")));
        }
    }
}

/// The report of a calibration: the verdict first, then the sections. With a gyro, its
/// section follows the inconsistent positions ([`crate::gyro::gyro_section`]).
pub fn calibration_report(cal: &Calibration, ctx: &ReportContext<'_>) -> Report {
    let mut r = Report::new();
    let tolerance = ctx.request.map(|q| q.options.tolerance);
    let bounds_asked = ctx
        .request
        .map_or(cal.budget.is_some(), |q| q.budget.is_some());
    r.line(cal.verdict());
    r.heading(match ctx.source {
        Some(s) => format!("accalib calibration of {s}"),
        None => "accalib calibration".to_string(),
    });
    let positions = match ctx.observations {
        Some(obs) => {
            let samples: usize = obs.positions().iter().map(|p| p.samples).sum();
            let measured = obs.positions().iter().any(|p| p.measured_direction);
            format!(
                " ({} positions, {samples} samples, {} directions)",
                obs.len(),
                if measured { "measured" } else { "nominal" }
            )
        }
        None => format!(" ({} positions)", cal.residuals.len()),
    };
    r.line(format!(
        "  plan {}{positions}, g' = {} ({})",
        cal.plan,
        cal.g,
        reading_unit(cal.g)
    ));
    let asked = ctx.request.map(|q| q.options.estimator);
    r.line(format!(
        "  estimator {}{}, {} iterations: {}",
        cal.estimator,
        if cal.mounting_rotation.is_some() {
            " over the norm and vector measurements (the stand error admits the directions)"
                .to_string()
        } else {
            match asked {
                Some(a) if a != cal.estimator => {
                    format!(" (asked for {a}; no closed form for this plan)")
                }
                _ => String::new(),
            }
        },
        cal.iterations.len(),
        stop_text(cal, tolerance)
    ));

    r.heading("Parameters");
    let mut t = Table::new(&[
        ("parameter", Align::Left),
        ("estimate", Align::Right),
        ("± guaranteed", Align::Right),
        ("guaranteed interval", Align::Left),
        ("unit", Align::Left),
        ("engineering units", Align::Left),
    ]);
    for row in parameter_rows(cal) {
        let p = row.param;
        match row.value {
            Some(v) => {
                let iv = row.interval.map_or_else(
                    || "-".to_string(),
                    |(lo, hi)| {
                        let (a, b) = interval(lo, hi, Notation::Scientific, 4);
                        format!("[{a}, {b}]")
                    },
                );
                t.row(vec![
                    p.name().into(),
                    estimate(v, 6),
                    row.half_width.map_or("-".into(), |h| bound(h, 2)),
                    iv,
                    param_unit(p, cal.g).into(),
                    engineering(p, v, row.half_width, cal.g),
                ]);
            }
            None => t.row(vec![
                p.name().into(),
                "not identified".into(),
                String::new(),
                format!("(plan {} does not determine it)", cal.plan),
                param_unit(p, cal.g).into(),
                String::new(),
            ]),
        }
    }
    r.table(t, 2);
    match (&cal.guaranteed, &cal.no_guarantee, bounds_asked) {
        (Some(g), _, _) => {
            r.line(format!(
                "  guaranteed ({}; direction-error contraction {}): {}",
                g.kind,
                format(g.contraction, Notation::Fixed, 3, Rounding::Up),
                g.statement
            ));
            for w in &g.wide {
                r.line(format!("  note: {}", w.message));
            }
            if g.bounding_estimator != cal.estimator {
                r.line(format!(
                    "  the intervals are those of the {} estimator evaluated at the {} estimate: the guaranteed set is the data's and the budget's, not the point estimate's, so an interval need not be centred on its estimate (± is the largest distance from the estimate to an end)",
                    g.bounding_estimator, cal.estimator
                ));
            }
        }
        (None, Some(n), _) => r.line(format!("  NO GUARANTEE: {}", n.message)),
        (None, None, true) => r.line("  no guaranteed intervals"),
        (None, None, false) => r.line("  no guaranteed intervals (no budget asked for)"),
    }
    // What the point estimate held at the prior's centre (docs/method.md 4.14).
    if let Some(pe) = &cal.point_estimate {
        for d in &pe.shrunk {
            r.line(format!(
                "  {} held {} the prior's centre (orthogonal axes): the poses barely determine it, and its least-squares estimate lies {} standard errors out (one standard error moves unseen poses by {} g' RMS); {} % of that estimate kept",
                d.parameter,
                if d.kept == 0.0 { "at" } else { "towards" },
                format(d.t.abs(), Notation::Fixed, 2, Rounding::Nearest),
                short_bound(d.standard_error),
                format(100.0 * d.kept, Notation::Fixed, 0, Rounding::Nearest),
            ));
        }
        if pe.model_error_variance > 0.0 {
            r.line(format!(
                "  model error the poses share beyond their own noise (least-squares residuals): {} g' RMS",
                short_bound(pe.model_error_variance.sqrt())
            ));
        }
    }
    // Which measurements carried each parameter, and the mounting rotation they identify
    // (docs/method.md 4.12).
    if cal.budget.is_some() {
        let group = |c: Carrier| -> Vec<&str> {
            Param::ALL
                .iter()
                .filter(|p| cal.carried_by[p.index()] == Some(c))
                .map(|p| p.name())
                .collect()
        };
        let parts: Vec<String> = [Carrier::Norm, Carrier::Vector, Carrier::Both]
            .into_iter()
            .filter_map(|c| {
                let names = group(c);
                (!names.is_empty()).then(|| format!("{} ({})", names.join(", "), c.as_str()))
            })
            .collect();
        r.line(format!(
            "  carried by the measurements: {}",
            parts.join("; ")
        ));
    }
    if let Some(m) = &cal.mounting_rotation {
        let v = m.rotation_vector;
        r.line(format!(
            "  mounting rotation of the block frame against the stand (vector measurement): rotation vector ({}, {}, {}) rad, angle {} rad{}",
            estimate(v[0], 4),
            estimate(v[1], 4),
            estimate(v[2], 4),
            estimate((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(), 4),
            m.half_width_rad
                .map_or_else(String::new, |h| format!(", error angle ≤ {}", bound(h, 2)))
        ));
    }
    if let Some(b) = &cal.budget {
        r.heading("Budget (relative to g', angles in rad)");
        budget_section(b, &mut r);
    }

    r.heading("Residuals per position (relative to g')");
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
    for res in &cal.residuals {
        let n = ctx
            .observations
            .and_then(|o| o.positions().iter().find(|p| p.position == res.position))
            .map_or("-".to_string(), |p| p.samples.to_string());
        let fit_ok = res.bound.map(|b| res.fit_residual.abs() <= b);
        let drop_ok = match (res.drop_one, res.drop_one_bound) {
            (Some(d), Some(b)) => Some(d.abs() <= b),
            _ => None,
        };
        let within = match (fit_ok, drop_ok) {
            (None, None) => "-",
            (Some(false), _) | (_, Some(false)) => "NO",
            _ => "yes",
        };
        t.row(vec![
            res.position.to_string(),
            n,
            residual_text(res.norm_error_before),
            residual_text(res.norm_error_after),
            residual_text(res.fit_residual),
            res.bound.map_or("-".into(), bound_text),
            res.drop_one.map_or("-".into(), residual_text),
            res.drop_one_bound.map_or("-".into(), bound_text),
            within.into(),
        ]);
    }
    r.table(t, 2);

    r.heading("Iteration trace");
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
    for it in &cal.iterations {
        let mut row = vec![
            it.iteration.to_string(),
            estimate(it.update, 2),
            estimate(it.z_rms, 2),
        ];
        row.extend(it.parameters.bias.iter().map(|v| estimate(*v, 4)));
        row.extend(it.parameters.scale_error.iter().map(|v| estimate(*v, 4)));
        row.extend(
            it.parameters
                .skew_rad
                .iter()
                .map(|v| v.map_or("-".into(), |v| estimate(v, 4))),
        );
        t.row(row);
    }
    r.table(t, 2);

    r.heading("Inconsistent positions");
    if cal.inconsistent_positions.is_empty() {
        r.line(if bounds_asked {
            "  none"
        } else {
            "  not checked (no budget asked for)"
        });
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
                estimate(p.residual, 3),
                bound(p.bound, 3),
                if p.dropped { "yes" } else { "no" }.into(),
            ]);
        }
        r.table(t, 2);
    }
    if let Some(g) = &cal.gyro {
        r.heading("Gyro (docs/method.md 10)");
        r.append(crate::gyro::gyro_section(g, ctx.gyro_rows));
    }
    r
}
