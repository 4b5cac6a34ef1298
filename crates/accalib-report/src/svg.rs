//! The picture of a calibration (docs/method.md 4.9, 4.10, 10.11): one SVG (plotters) with
//! the verdict and the budget's sources, the per-position residuals against their guaranteed
//! bounds, each parameter with its guaranteed interval, and, for a calibration with a gyro,
//! the gyro panel: the residual angle of every motion between poses (calibrated and with the
//! nominal scale) and each gyro bias and scale error with its guaranteed interval. The
//! intervals are those of the report ([`crate::parameter_rows`], [`crate::gyro_parameter_rows`]);
//! the captions print estimates to the nearest and half-widths rounded up.
//!
//! Entry points: [`render_svg`], [`RenderError`].

use crate::calibration::parameter_rows;
use crate::gyro::gyro_parameter_rows;
use accalib_core::io::number::{bound, estimate};
use accalib_core::{Calibration, Stop};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A calibration that cannot be drawn (a value the axes cannot hold), in words.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderError(pub String);

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RenderError {}

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> RenderError {
    RenderError(e.to_string())
}

const WIDTH: u32 = 1200;
const HEIGHT: u32 = 1300;
/// The height the gyro panel adds.
const GYRO_HEIGHT: u32 = 700;

/// The picture of a calibration, as SVG text.
pub fn render_svg(cal: &Calibration, label: &str) -> Result<String, RenderError> {
    let mut svg = String::new();
    {
        let height = HEIGHT + if cal.gyro.is_some() { GYRO_HEIGHT } else { 0 };
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let status = match cal.stop {
            Stop::Converged => "converged",
            Stop::FixedCount => "fixed iteration count",
            Stop::MaxIterations => "NOT CONVERGED",
        };
        let checked = if cal.inconsistent_positions.is_empty() {
            String::new()
        } else {
            format!(
                ", INCONSISTENT positions {}",
                cal.inconsistent_positions
                    .iter()
                    .map(|p| p.position.to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
            )
        };
        let refused = if cal.no_guarantee.is_some() {
            ", NO GUARANTEE"
        } else {
            ""
        };
        let title = format!(
            "{label}: plan {}, estimator {}, g' = {}, {} iterations ({status}{checked}{refused})",
            cal.plan,
            cal.estimator,
            cal.g,
            cal.iterations.len()
        );
        let root = root.titled(&title, ("sans-serif", 20)).map_err(draw_err)?;
        // The verdict: the budget with every entry's source, or why there is no guarantee.
        let (band, root) = root.split_vertically(70);
        let verdict = cal.verdict();
        let colour = if cal.no_guarantee.is_some() {
            RGBColor(190, 20, 20)
        } else {
            RGBColor(20, 20, 20)
        };
        for (k, line) in wrap(&verdict, 170).iter().take(4).enumerate() {
            band.draw(&Text::new(
                line.clone(),
                (12, 4 + 16 * k as i32),
                ("sans-serif", 14).into_font().color(&colour),
            ))
            .map_err(draw_err)?;
        }
        let (top, bottom) = root.split_vertically(520);
        draw_residuals(cal, &top)?;
        let (params, gyro_area) = if cal.gyro.is_some() {
            let (p, g) = bottom.split_vertically((HEIGHT - 70 - 520 - 40) as i32);
            (p, Some(g))
        } else {
            (bottom, None)
        };
        let panels = params.split_evenly((3, 3));
        for (panel, row) in panels.iter().zip(parameter_rows(cal)) {
            let k = row.param.index();
            let unit = match k / 3 {
                0 => "reading unit",
                1 => "",
                _ => "rad",
            };
            // Which measurements carried it, when not the norm alone (docs/method.md 4.12).
            let name = match cal.carried_by[k] {
                Some(c) if c != accalib_core::Carrier::Norm => {
                    format!("{} [{}]", row.param.name(), c.as_str())
                }
                _ => row.param.name().to_string(),
            };
            draw_parameter(
                panel,
                &name,
                unit,
                row.value,
                row.half_width.zip(row.interval),
                &cal.plan,
                cal.no_guarantee.is_some(),
            )?;
        }
        if let (Some(g), Some(area)) = (&cal.gyro, gyro_area) {
            draw_gyro(g, &area, &cal.plan)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Words wrapped to lines of at most `width` characters.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Values below this are rounding (the method's quantities are relative to g'): drawn as zero.
const ROUNDING: f64 = 1e-12;

fn draw_residuals(
    cal: &Calibration,
    area: &DrawingArea<SVGBackend, Shift>,
) -> Result<(), RenderError> {
    let n = cal.residuals.len().max(1);
    let values: Vec<f64> = cal
        .residuals
        .iter()
        .flat_map(|r| {
            [
                r.norm_error_before.abs(),
                r.norm_error_after.abs(),
                r.fit_residual.abs(),
            ]
            .into_iter()
            .chain(r.bound)
            .chain(r.drop_one.map(f64::abs))
            .chain(r.drop_one_bound)
        })
        .filter(|v| *v >= ROUNDING)
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(0.0f64, f64::max);
    // Headroom above for the legend; exact zeros are drawn on the bottom edge.
    // Values beyond [1e-20, 1e3] (never met by data the core accepts) are drawn on the edge, so
    // that a damaged file cannot ask for hundreds of decades.
    let (lo, hi) = if lo.is_finite() && hi > 0.0 {
        ((lo / 3.0).clamp(1e-20, 1e2), (hi * 300.0).clamp(1e-18, 1e5))
    } else {
        (1e-12, 1.0)
    };
    let (lo, hi) = if lo < hi { (lo, hi) } else { (1e-12, 1.0) };
    let x_of = |k: usize| k as f64 + 1.0;
    let labels: Vec<String> = cal
        .residuals
        .iter()
        .map(|r| r.position.to_string())
        .collect();
    let label_of = |x: &f64| {
        let k = x.round() - 1.0;
        if (x - x.round()).abs() < 1e-6 && k >= 0.0 {
            labels.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let mut chart = ChartBuilder::on(area)
        .caption(
            "per-position residuals, |value| relative to g' (log scale; exact zeros and values below 1e-12 on the bottom edge)",
            ("sans-serif", 16),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d(0.5f64..(n as f64 + 0.5), (lo..hi).log_scale())
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_labels(n.min(40))
        .x_label_formatter(&label_of)
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .x_desc("position")
        .disable_x_mesh()
        .draw()
        .map_err(draw_err)?;
    let pts = |f: &dyn Fn(&accalib_core::PositionResidual) -> f64| -> Vec<(f64, f64)> {
        cal.residuals
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let v = f(r).abs();
                (x_of(k), if v < ROUNDING { lo } else { v.clamp(lo, hi) })
            })
            .collect()
    };
    let before = pts(&|r| r.norm_error_before);
    let after = pts(&|r| r.norm_error_after);
    let fit = pts(&|r| r.fit_residual);
    let red = RGBColor(200, 40, 40);
    let blue = RGBColor(30, 90, 200);
    let black = RGBColor(20, 20, 20);
    chart
        .draw_series(
            before
                .iter()
                .map(|&(x, y)| Circle::new((x - 0.15, y), 4, red.filled())),
        )
        .map_err(draw_err)?
        .label("|A|/g' − 1 before calibration")
        .legend(move |(x, y)| Circle::new((x, y), 4, red.filled()));
    chart
        .draw_series(
            after
                .iter()
                .map(|&(x, y)| TriangleMarker::new((x, y), 5, blue.filled())),
        )
        .map_err(draw_err)?
        .label("|f|/g' − 1 after calibration")
        .legend(move |(x, y)| TriangleMarker::new((x, y), 5, blue.filled()));
    chart
        .draw_series(
            fit.iter()
                .map(|&(x, y)| Cross::new((x + 0.15, y), 4, black.stroke_width(2))),
        )
        .map_err(draw_err)?
        .label("|fit residual|")
        .legend(move |(x, y)| Cross::new((x, y), 4, black.stroke_width(2)));
    let drop: Vec<(f64, f64)> = cal
        .residuals
        .iter()
        .enumerate()
        .filter_map(|(k, r)| {
            r.drop_one.map(|v| {
                let v = v.abs();
                (x_of(k), if v < ROUNDING { lo } else { v.clamp(lo, hi) })
            })
        })
        .collect();
    if !drop.is_empty() {
        let purple = RGBColor(130, 40, 160);
        chart
            .draw_series(drop.iter().map(|&(x, y)| {
                Rectangle::new([(x + 0.22, y * 0.9), (x + 0.34, y * 1.1)], purple.filled())
            }))
            .map_err(draw_err)?
            .label("|drop-one residual| (what the other positions predict)")
            .legend(move |(x, y)| {
                Rectangle::new([(x - 4, y - 4), (x + 4, y + 4)], purple.filled())
            });
        let drop_bounds: Vec<(f64, f64)> = cal
            .residuals
            .iter()
            .enumerate()
            .filter_map(|(k, r)| {
                r.drop_one_bound
                    .map(|b| (x_of(k), b.max(ROUNDING).clamp(lo, hi)))
            })
            .collect();
        chart
            .draw_series(drop_bounds.iter().map(|&(x, b)| {
                PathElement::new(vec![(x + 0.1, b), (x + 0.45, b)], purple.stroke_width(2))
            }))
            .map_err(draw_err)?
            .label("its bound")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x - 8, y), (x + 8, y)], purple.stroke_width(2))
            });
    }
    let bounds: Vec<(f64, f64)> = cal
        .residuals
        .iter()
        .enumerate()
        .filter_map(|(k, r)| {
            r.bound
                .map(|b| (x_of(k), if b < ROUNDING { lo } else { b.clamp(lo, hi) }))
        })
        .collect();
    if !bounds.is_empty() {
        let green = RGBColor(20, 140, 60);
        chart
            .draw_series(bounds.iter().map(|&(x, b)| {
                PathElement::new(vec![(x - 0.4, b), (x + 0.4, b)], green.stroke_width(3))
            }))
            .map_err(draw_err)?
            .label("guaranteed bound on |fit residual|")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x - 8, y), (x + 8, y)], green.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

fn draw_parameter(
    area: &DrawingArea<SVGBackend, Shift>,
    name: &str,
    unit: &str,
    value: Option<f64>,
    guaranteed: Option<(f64, (f64, f64))>,
    plan: &str,
    refused: bool,
) -> Result<(), RenderError> {
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    let Some(v) = value else {
        let chart = ChartBuilder::on(area)
            .caption(format!("{name}: not identified"), ("sans-serif", 15))
            .margin(10)
            .build_cartesian_2d(0.0f64..1.0, 0.0f64..1.0)
            .map_err(draw_err)?;
        chart
            .plotting_area()
            .draw(&Text::new(
                format!("plan {plan} does not determine it"),
                (0.2, 0.5),
                ("sans-serif", 14),
            ))
            .map_err(draw_err)?;
        return Ok(());
    };
    // An interval whose drawing range would overflow (a half-width near f64::MAX, from an
    // edited file) is stated in the caption and not drawn.
    let (guaranteed, too_wide) = match guaranteed {
        Some((h, (lo, hi)))
            if !(v.abs() + 1.6 * h.abs()).is_finite()
                || h.abs() > 1e100
                || !(lo.is_finite() && hi.is_finite()) =>
        {
            (None, Some(h))
        }
        other => (other, None),
    };
    let caption = match (guaranteed, too_wide) {
        (_, Some(h)) => format!(
            "{name} = {}{unit} ± {} (interval too wide to draw)",
            estimate(v, 4),
            bound(h, 2)
        ),
        (Some((h, _)), None) => format!("{name} = {} ± {}{unit}", estimate(v, 4), bound(h, 2)),
        (None, None) if refused => format!("{name} = {}{unit} (NO GUARANTEE)", estimate(v, 4)),
        (None, None) => format!("{name} = {}{unit} (no guaranteed interval)", estimate(v, 4)),
    };
    let span = guaranteed
        .map(|(_, (lo, hi))| (hi - v).max(v - lo))
        .filter(|h| *h > 0.0)
        .unwrap_or_else(|| (v.abs() * 0.1).max(1e-12));
    let (lo, hi) = (v - 1.6 * span, v + 1.6 * span);
    if !(lo.is_finite() && hi.is_finite()) || lo >= hi {
        return Err(RenderError(format!(
            "{name} = {v:e} ± {span:e} cannot be drawn; the calibration file holds unusable values"
        )));
    }
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(10)
        .y_label_area_size(85)
        .build_cartesian_2d(0.0f64..1.0, lo..hi)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_labels(5)
        .y_label_formatter(&|y| estimate(if y.abs() < 1e-9 * span { 0.0 } else { *y }, 4))
        .draw()
        .map_err(draw_err)?;
    let blue = RGBColor(30, 90, 200);
    if let Some((_, (a, b))) = guaranteed {
        let style = blue.stroke_width(2);
        chart
            .draw_series([
                PathElement::new(vec![(0.5, a), (0.5, b)], style),
                PathElement::new(vec![(0.4, a), (0.6, a)], style),
                PathElement::new(vec![(0.4, b), (0.6, b)], style),
            ])
            .map_err(draw_err)?;
    }
    chart
        .draw_series([Circle::new((0.5, v), 5, blue.filled())])
        .map_err(draw_err)?;
    Ok(())
}

/// The gyro panel: the motions' residual angles (calibrated and nominal, degrees) above, each
/// gyro bias and scale error with its guaranteed interval below.
fn draw_gyro(
    g: &accalib_core::gyro::GyroCalibration,
    area: &DrawingArea<SVGBackend, Shift>,
    plan: &str,
) -> Result<(), RenderError> {
    let (top, bottom) = area.split_vertically(300);
    let n = g.motions.len();
    if n == 0 {
        let chart = ChartBuilder::on(&top)
            .caption(
                format!(
                    "gyro ({}, method {}): no motions between poses to show",
                    g.unit.as_str(),
                    g.method.as_str()
                ),
                ("sans-serif", 16),
            )
            .margin(12)
            .build_cartesian_2d(0.0f64..1.0, 0.0f64..1.0)
            .map_err(draw_err)?;
        chart
            .plotting_area()
            .draw(&Text::new(
                format!(
                    "{} rotation(s), {} static interval(s)",
                    g.rotations.len(),
                    g.statics.len()
                ),
                (0.05, 0.5),
                ("sans-serif", 14),
            ))
            .map_err(draw_err)?;
    } else {
        let finite = |v: f64| if v.is_finite() { v.abs() } else { 0.0 };
        let hi = g
            .motions
            .iter()
            .map(|m| finite(m.residual_deg).max(finite(m.nominal_residual_deg)))
            .fold(0.0f64, f64::max)
            .clamp(1e-6, 1e6)
            * 1.25;
        let mut chart = ChartBuilder::on(&top)
            .caption(
                format!(
                    "gyro ({}, method {}): residual angle of each motion between poses, degrees",
                    g.unit.as_str(),
                    g.method.as_str()
                ),
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(0.5f64..(n as f64 + 0.5), 0.0f64..hi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_labels(n.min(40))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .x_desc("motion")
            .disable_x_mesh()
            .draw()
            .map_err(draw_err)?;
        let blue = RGBColor(30, 90, 200);
        let grey = RGBColor(150, 150, 150);
        let clamp = |v: f64| finite(v).min(hi);
        chart
            .draw_series(g.motions.iter().enumerate().map(|(k, m)| {
                Circle::new(
                    (k as f64 + 0.9, clamp(m.nominal_residual_deg)),
                    4,
                    grey.filled(),
                )
            }))
            .map_err(draw_err)?
            .label("nominal scale and axes")
            .legend(move |(x, y)| Circle::new((x, y), 4, grey.filled()));
        chart
            .draw_series(g.motions.iter().enumerate().map(|(k, m)| {
                TriangleMarker::new((k as f64 + 1.1, clamp(m.residual_deg)), 5, blue.filled())
            }))
            .map_err(draw_err)?
            .label("calibrated")
            .legend(move |(x, y)| TriangleMarker::new((x, y), 5, blue.filled()));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)?;
    }
    let rows = gyro_parameter_rows(g);
    let panels = bottom.split_evenly((2, 3));
    for (panel, row) in panels.iter().zip(rows.iter().take(6)) {
        let unit = if row.unit == "1" {
            ""
        } else {
            row.unit.as_str()
        };
        draw_parameter(
            panel,
            &row.name,
            unit,
            Some(row.value),
            row.half_width.zip(row.interval),
            plan,
            g.intervals.is_none(),
        )?;
    }
    Ok(())
}
