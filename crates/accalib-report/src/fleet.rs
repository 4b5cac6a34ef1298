//! The fleet at a glance (docs/method.md 12.4): the picture of a batch (SVG: each parameter's
//! distribution across the calibrated units, the spec's limits, the fleet's median, and the
//! suspect units marked and named) and its report (the verdict counts, the units that did not
//! pass with their reasons, the suspect units with their z-scores, each parameter's robust
//! statistics), as text for the command line and HTML for a notebook. Every number comes from
//! [`accalib_core::batch`] and is printed by [`accalib_core::io::number`].
//!
//! Entry points: [`FleetView`], [`fleet_svg`], [`fleet_report`].

use crate::document::Report;
use crate::svg::RenderError;
use crate::table::{Align, Table};
use accalib_core::Param;
use accalib_core::batch::{Fleet, Limits, Verdict};
use accalib_core::io::number::{Notation, Rounding, format};
use plotters::prelude::*;

/// What the picture and the report of a batch show.
#[derive(Debug, Clone, Copy)]
pub struct FleetView<'a> {
    /// What the batch is (the manifest, for the title).
    pub label: &'a str,
    /// Units in the batch.
    pub total: usize,
    /// Units in the summary per verdict, in [`Verdict::ALL`]'s order.
    pub counts: [usize; 4],
    /// Whether the run was interrupted.
    pub interrupted: bool,
    /// The fleet's statistics.
    pub fleet: &'a Fleet,
    /// Per parameter, every calibrated unit's estimate.
    pub values: &'a [Vec<f64>; 9],
    /// The suspect units: (unit, parameter, estimate, z).
    pub suspects: &'a [(String, Param, f64, f64)],
    /// The units that did not pass: (unit, verdict, reason).
    pub not_passed: &'a [(String, Verdict, String)],
    /// The spec's limits drawn (those of `plan`).
    pub limits: Option<&'a Limits>,
    /// The plan whose limits are drawn.
    pub plan: Option<&'a str>,
}

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> RenderError {
    RenderError(e.to_string())
}

fn near(v: f64) -> String {
    format(v, Notation::Short, 4, Rounding::Nearest)
}

fn counts_line(v: &FleetView<'_>) -> String {
    let done: usize = v.counts.iter().sum();
    let mut s = format!(
        "{done} of {} units: {}",
        v.total,
        Verdict::ALL
            .iter()
            .zip(v.counts)
            .map(|(verdict, n)| format!("{n} {verdict}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let suspect: std::collections::BTreeSet<&str> =
        v.suspects.iter().map(|s| s.0.as_str()).collect();
    s.push_str(&format!(
        "; {} suspect (|z| > {})",
        suspect.len(),
        near(v.fleet.threshold)
    ));
    if v.interrupted {
        s.push_str("; INTERRUPTED: the others were not run");
    }
    s
}

const WIDTH: u32 = 1200;
const HEIGHT: u32 = 1000;
const BINS: usize = 30;

/// The picture of a batch, as SVG text: a 3 × 3 grid, one histogram per parameter with the
/// fleet's median (dashed), the spec's limits (red) and the suspect units (red marks, named).
pub fn fleet_svg(v: &FleetView<'_>) -> Result<String, RenderError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let title = format!("{}: {}", v.label, counts_line(v));
        let root = root.titled(&title, ("sans-serif", 18)).map_err(draw_err)?;
        for (k, area) in root.split_evenly((3, 3)).iter().enumerate() {
            draw_param(v, Param::ALL[k], area)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

fn draw_param(
    v: &FleetView<'_>,
    p: Param,
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
) -> Result<(), RenderError> {
    let k = p.index();
    let values: Vec<f64> = v.values[k]
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    let unit = match k / 3 {
        0 => " (reading unit)",
        1 => "",
        _ => " (rad)",
    };
    if values.is_empty() {
        let caption = format!("{}{unit}: no unit identifies it", p.name());
        area.draw(&Text::new(caption, (20, 20), ("sans-serif", 14)))
            .map_err(draw_err)?;
        return Ok(());
    }
    let limit = v.limits.map(|l| l.params[k]);
    let mut lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let mut hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for x in [limit.and_then(|l| l.min), limit.and_then(|l| l.max)]
        .into_iter()
        .flatten()
    {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1e-12) * 0.05
    };
    let (lo, hi) = (lo - pad, hi + pad);
    let width = (hi - lo) / BINS as f64;
    let mut counts = [0usize; BINS];
    for x in &values {
        let b = (((x - lo) / width) as usize).min(BINS - 1);
        counts[b] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.25;
    let stats = v.fleet.stats[k];
    let caption = match stats {
        Some(s) => format!(
            "{}{unit}: median {}, robust σ {}",
            p.name(),
            near(s.median),
            format(s.scale, Notation::Short, 3, Rounding::Nearest)
        ),
        None => format!("{}{unit}: {} units", p.name(), values.len()),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 13))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(lo..hi, 0f64..top)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_labels(4)
        .y_labels(4)
        .x_label_formatter(&|x| format(*x, Notation::Short, 3, Rounding::Nearest))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .disable_mesh()
        .draw()
        .map_err(draw_err)?;
    let grey = RGBColor(120, 140, 170);
    chart
        .draw_series(
            counts
                .iter()
                .enumerate()
                .filter(|(_, c)| **c > 0)
                .map(|(b, c)| {
                    let x0 = lo + b as f64 * width;
                    Rectangle::new([(x0, 0.0), (x0 + width, *c as f64)], grey.filled())
                }),
        )
        .map_err(draw_err)?;
    if let Some(s) = stats {
        let dashes = (0..20).map(|i| {
            let y0 = top * i as f64 / 20.0;
            PathElement::new(vec![(s.median, y0), (s.median, y0 + top / 40.0)], BLACK)
        });
        chart.draw_series(dashes).map_err(draw_err)?;
    }
    let red = RGBColor(200, 30, 30);
    for x in [limit.and_then(|l| l.min), limit.and_then(|l| l.max)]
        .into_iter()
        .flatten()
    {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x, 0.0), (x, top)],
                red.stroke_width(2),
            )))
            .map_err(draw_err)?;
    }
    let suspects: Vec<&(String, Param, f64, f64)> =
        v.suspects.iter().filter(|s| s.1 == p).collect();
    chart
        .draw_series(
            suspects
                .iter()
                .map(|s| TriangleMarker::new((s.2.clamp(lo, hi), top * 0.08), 6, red.filled())),
        )
        .map_err(draw_err)?;
    for (n, s) in suspects.iter().take(4).enumerate() {
        chart
            .draw_series(std::iter::once(Text::new(
                format!(
                    "{} (z {})",
                    s.0,
                    format(s.3, Notation::Fixed, 1, Rounding::Nearest)
                ),
                (s.2.clamp(lo, hi), top * (0.95 - 0.1 * n as f64)),
                ("sans-serif", 11).into_font().color(&red),
            )))
            .map_err(draw_err)?;
    }
    if suspects.len() > 4 {
        chart
            .draw_series(std::iter::once(Text::new(
                format!("and {} more suspect", suspects.len() - 4),
                (lo, top * 0.5),
                ("sans-serif", 11).into_font().color(&red),
            )))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// The most units of a kind a report lists.
pub const LISTED: usize = 40;

/// The report of a batch: the counts, the units that did not pass with their reasons (the
/// first [`LISTED`]), the suspect units and each parameter's robust statistics.
pub fn fleet_report(v: &FleetView<'_>) -> Report {
    let mut r = Report::new();
    r.line(format!("{}: {}", v.label, counts_line(v)));
    if !v.not_passed.is_empty() {
        r.heading(format!("Units that did not pass ({})", v.not_passed.len()));
        let mut t = Table::new(&[
            ("unit", Align::Left),
            ("verdict", Align::Left),
            ("reason", Align::Left),
        ]);
        for (unit, verdict, reason) in v.not_passed.iter().take(LISTED) {
            t.row(vec![unit.clone(), verdict.to_string(), reason.clone()]);
        }
        r.table(t, 2);
        if v.not_passed.len() > LISTED {
            r.line(format!(
                "  and {} more (see the summary)",
                v.not_passed.len() - LISTED
            ));
        }
    }
    if !v.suspects.is_empty() {
        r.heading(format!(
            "Suspect units: they stand out from the fleet (robust |z| > {}), even when they pass",
            near(v.fleet.threshold)
        ));
        let mut t = Table::new(&[
            ("unit", Align::Left),
            ("parameter", Align::Left),
            ("estimate", Align::Right),
            ("z", Align::Right),
        ]);
        for (unit, p, x, z) in v.suspects.iter().take(LISTED) {
            t.row(vec![
                unit.clone(),
                p.name().to_string(),
                format(*x, Notation::Scientific, 4, Rounding::Nearest),
                format(*z, Notation::Fixed, 1, Rounding::Nearest),
            ]);
        }
        r.table(t, 2);
        if v.suspects.len() > LISTED {
            r.line(format!(
                "  and {} more (see the summary's `suspect` column)",
                v.suspects.len() - LISTED
            ));
        }
    }
    r.heading("The fleet: each parameter across the calibrated units");
    let mut t = Table::new(&[
        ("parameter", Align::Left),
        ("units", Align::Right),
        ("median", Align::Right),
        ("robust σ", Align::Right),
        ("min", Align::Right),
        ("max", Align::Right),
    ]);
    for p in Param::ALL {
        let row = match v.fleet.stats[p.index()] {
            Some(s) => vec![
                p.name().to_string(),
                s.count.to_string(),
                format(s.median, Notation::Scientific, 4, Rounding::Nearest),
                format(s.scale, Notation::Scientific, 2, Rounding::Nearest),
                format(s.min, Notation::Scientific, 4, Rounding::Nearest),
                format(s.max, Notation::Scientific, 4, Rounding::Nearest),
            ],
            None => vec![
                p.name().to_string(),
                v.values[p.index()].len().to_string(),
                format!("(fewer than {} units)", accalib_core::batch::MIN_FLEET),
                String::new(),
                String::new(),
                String::new(),
            ],
        };
        t.row(row);
    }
    r.table(t, 2);
    r
}
