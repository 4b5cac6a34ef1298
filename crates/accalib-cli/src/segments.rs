//! `accalib segments`: the static intervals of a continuous recording
//! ([`accalib_core::recording::detect_with_progress`]), optionally matched to a plan
//! ([`accalib_core::recording::match_segments`]), printed as a table with the detector's summary
//! (or as JSON), and drawn as an SVG of the reading norm over time with the segments shaded
//! and labelled (plotters, written whole or not at all).
//!
//! Entry points: [`SegmentsArgs`], [`run`], [`render_svg`].

use crate::error::{CliError, Context, Result};
use crate::recording::{
    DetectorArgs, ReaderArgs, UnitsArgs, detection_progress, plan_choice, plan_name,
    render_matching, render_reading, render_segments,
};
use accalib_core::PlanChoice;
use accalib_core::STANDARD_GRAVITY_MPS2;
use accalib_core::recording::{
    Matched, SegmentStatus, Segmentation, match_segments, segmentations,
};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Find the static positions in a continuous recording and show every decision.
///
/// RECORDING is delimited text (CSV, semicolons, tabs or spaces; a header naming a time column
/// and three accelerometer columns, other columns ignored; or no header, columns by index;
/// metadata lines before the header skipped) or raw little-endian binary (.f32, .f64, or
/// --binary, with --rate). --sections (imucal's section list) or --segments (this command's
/// --json output, edited) give the intervals instead of detecting them. When matching to
/// --plan fails, the detected intervals are printed before the error.
/// Prints every candidate static interval: its number, start, end, samples, mean and spread,
/// whether it was kept or why it was rejected, and with --plan the plan position it matched;
/// then the detector's summary (noise floor, threshold) and the coverage of the plan.
/// --svg draws the reading norm over time with the kept segments shaded green and labelled by
/// position, the rejected ones shaded red.
#[derive(Debug, clap::Args)]
pub struct SegmentsArgs {
    /// The recording (.csv, or binary .f32/.f64/.bin).
    #[arg(value_name = "RECORDING")]
    pub recording: PathBuf,

    /// Match the kept segments to this plan: optimal18, six, twelve, fourteen, a plan file, or
    /// `auto` (the segments' own directions). Without it, the segments are only detected.
    #[arg(long, value_name = "NAME|FILE|auto")]
    pub plan: Option<String>,

    /// g', the local gravity in the readings' unit (used with --plan).
    #[arg(long, value_name = "VALUE", default_value_t = STANDARD_GRAVITY_MPS2, value_parser = crate::args::positive)]
    pub g: f64,

    /// Print the segmentation as JSON (`accalib.segments/1`) instead of the table.
    #[arg(long)]
    pub json: bool,

    /// Draw the reading norm with the segments here (SVG, whole or not at all).
    #[arg(long, value_name = "OUT.svg")]
    pub svg: Option<PathBuf>,

    #[command(flatten)]
    pub reader: ReaderArgs,

    #[command(flatten)]
    pub detector: DetectorArgs,

    #[command(flatten)]
    pub units: UnitsArgs,

    #[command(flatten)]
    pub force: crate::io::ForceArg,
}

/// Run `accalib segments`.
pub fn run(args: &SegmentsArgs) -> Result<ExitCode> {
    let label = args.recording.display().to_string();
    let mut inputs: Vec<PathBuf> = args
        .reader
        .inputs(&[args.recording.as_path()])
        .into_iter()
        .map(Path::to_path_buf)
        .collect();
    inputs.extend(crate::io::file_input(args.plan.as_deref()));
    let guard = crate::io::guard(inputs, args.force);
    if let Some(svg) = &args.svg {
        crate::io::check_outputs(&guard, &[svg])?;
    }
    let source = args.reader.source(&args.recording, false)?;
    let plan = args.plan.as_deref().map(plan_choice).transpose()?;
    let intervals = args.reader.intervals(&args.detector)?;
    let (bar, mut progress) = detection_progress("detecting static intervals");
    let found = segmentations(&source, &intervals, &mut progress);
    bar.finish_and_clear();
    let (triads, segs) =
        found.context(|| format!("cannot find the static intervals of `{label}`"))?;
    // The first accelerometer's intervals (with several, the others share them).
    let seg = segs.into_iter().next().expect("one segmentation per triad");
    let reading = render_reading(&source);
    let matched = match &plan {
        None => None,
        Some(p) => {
            // Readings said to be in the unit of g' may clearly not be (ADC counts, an
            // offset): the core decides, exactly as in `calibrate --raw`.
            let units = args.units.units().resolve(&seg, args.g);
            match match_segments(seg.clone(), p, units, args.g) {
                Ok(m) => Some(m),
                Err(e) => {
                    // Show what was detected before saying why it does not fit the plan.
                    if !args.json {
                        let mut text = render_text(&label, &reading, &seg, None, None);
                        let _ = writeln!(
                            text,
                            "\nMatching to plan {} failed (see the error below)",
                            plan_name(p)
                        );
                        crate::io::print(&text)?;
                    }
                    return Err(CliError::Core {
                        context: format!(
                            "cannot match the segments of `{label}` to plan `{}`",
                            plan_name(p)
                        ),
                        source: e,
                    });
                }
            }
        }
    };
    let _ = triads;
    let shown = matched.as_ref().map_or(&seg, |m| &m.segmentation);
    if let Some(path) = &args.svg {
        let svg = render_svg(shown, &label, plan.as_ref().map(plan_name).as_deref())?;
        crate::io::write_file_atomically(path, &guard, |f| {
            std::io::Write::write_all(f, svg.as_bytes())
                .context(|| "cannot write the segment picture".into())
        })?;
    }
    if args.json {
        let doc = serde_json::json!({
            "format": "accalib.segments/1",
            "recording": label,
            "plan": plan.as_ref().map(plan_name),
            "summary": shown.summary(),
            "segmentation": shown,
            "coverage": matched.as_ref().map(|m| &m.coverage),
            "offset": matched.as_ref().map(|m| m.offset),
            "g": matched.as_ref().map(|m| m.g),
            "notes": matched.as_ref().map(|m| &m.notes),
            "layout": accalib_core::recording::inspect(&source).map(|i| i.layouts).unwrap_or_default(),
        });
        let mut text =
            serde_json::to_string_pretty(&doc).map_err(|e| CliError::Input(e.to_string()))?;
        text.push('\n');
        crate::io::print(&text)?;
    } else {
        let mut text = render_text(&label, &reading, shown, matched.as_ref(), plan.as_ref());
        if let Some(path) = &args.svg {
            let _ = writeln!(text, "\nPicture written to {}", path.display());
        }
        crate::io::print(&text)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn render_text(
    label: &str,
    reading: &str,
    seg: &Segmentation,
    matched: Option<&Matched>,
    plan: Option<&PlanChoice>,
) -> String {
    let mut s = String::new();
    let kept = seg.kept().count();
    let _ = writeln!(
        s,
        "accalib segments of {label}: {} candidate interval(s), {kept} kept",
        seg.segments.len()
    );
    s.push_str(reading);
    let _ = writeln!(s, "\nSegments");
    s.push_str(&render_segments(seg));
    if let (Some(m), Some(p)) = (matched, plan) {
        let _ = writeln!(s, "\nCoverage of plan {}", plan_name(p));
        s.push_str(&render_matching(m));
    }
    s
}

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> CliError {
    CliError::Render(e.to_string())
}

/// The reading norm over time with the segments shaded (kept: green, labelled `pos N` by plan
/// position, or `#N` by candidate number before matching; rejected: red, labelled `#N`), as
/// SVG text.
pub fn render_svg(seg: &Segmentation, label: &str, plan: Option<&str>) -> Result<String> {
    let trace = &seg.norm_trace;
    let finite = |v: &f64| v.is_finite();
    let t_lo = trace
        .iter()
        .map(|p| p.0)
        .chain(seg.segments.iter().map(|s| s.start_s))
        .filter(finite)
        .fold(f64::INFINITY, f64::min);
    let t_hi = trace
        .iter()
        .map(|p| p.0)
        .chain(seg.segments.iter().map(|s| s.end_s))
        .filter(finite)
        .fold(f64::NEG_INFINITY, f64::max);
    let (t_lo, t_hi) = if t_lo < t_hi {
        (t_lo, t_hi)
    } else if t_lo.is_finite() {
        (t_lo - 1.0, t_lo + 1.0)
    } else {
        (0.0, 1.0)
    };
    let y_lo = trace
        .iter()
        .map(|p| p.1)
        .filter(finite)
        .fold(f64::INFINITY, f64::min);
    let y_hi = trace
        .iter()
        .map(|p| p.1)
        .filter(finite)
        .fold(f64::NEG_INFINITY, f64::max);
    let (y_lo, y_hi) = if y_lo < y_hi {
        let pad = 0.08 * (y_hi - y_lo);
        (y_lo - pad, y_hi + 2.0 * pad)
    } else if y_lo.is_finite() {
        let pad = 0.05 * y_lo.abs().max(1e-9);
        (y_lo - pad, y_lo + 2.0 * pad)
    } else {
        (0.0, 1.0)
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1400, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let title = format!(
            "{label}: {} samples over {:.1} s, {} of {} candidate intervals kept{}",
            seg.samples,
            seg.duration_s,
            seg.kept().count(),
            seg.segments.len(),
            plan.map_or_else(String::new, |p| format!(", plan {p}"))
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(t_lo..t_hi, y_lo..y_hi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("|reading| (input unit)")
            .disable_x_mesh()
            .draw()
            .map_err(draw_err)?;
        let green = RGBColor(30, 150, 70);
        let red = RGBColor(210, 50, 40);
        let label_y = y_hi - 0.02 * (y_hi - y_lo);
        for s in &seg.segments {
            let (color, text) = match (&s.status, s.position) {
                (SegmentStatus::Kept, Some(p)) => (green, format!("pos {p}")),
                (SegmentStatus::Kept, None) => (green, format!("#{}", s.index)),
                (SegmentStatus::Rejected(_), _) => (red, format!("#{}", s.index)),
            };
            let (a, b) = if s.end_s > s.start_s {
                (s.start_s, s.end_s)
            } else {
                (s.start_s - 0.02 * (t_hi - t_lo), s.start_s)
            };
            chart
                .draw_series([Rectangle::new(
                    [(a, y_lo), (b, y_hi)],
                    color.mix(0.22).filled(),
                )])
                .map_err(draw_err)?;
            chart
                .draw_series([Text::new(
                    text,
                    (a, label_y),
                    ("sans-serif", 12).into_font().color(&color),
                )])
                .map_err(draw_err)?;
        }
        chart
            .draw_series(LineSeries::new(
                trace.iter().copied(),
                RGBColor(20, 20, 20).stroke_width(1),
            ))
            .map_err(draw_err)?
            .label("|reading| (window means)")
            .legend(|(x, y)| PathElement::new(vec![(x - 8, y), (x + 8, y)], RGBColor(20, 20, 20)));
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(draw_err)?
            .label("kept segment (labelled by plan position, or #candidate)")
            .legend(move |(x, y)| {
                Rectangle::new([(x - 8, y - 5), (x + 8, y + 5)], green.mix(0.4).filled())
            });
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(draw_err)?
            .label("rejected candidate (#candidate; reason in the table)")
            .legend(move |(x, y)| {
                Rectangle::new([(x - 8, y - 5), (x + 8, y + 5)], red.mix(0.4).filled())
            });
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}
