//! The whole recording chain: detect the static intervals (or take annotated ones), match them
//! to the plan, bring the units into range and calibrate (docs/method.md 3.5 for the `auto`
//! plan); for a recording with several accelerometers, one calibration per accelerometer.
//!
//! Several accelerometers on one board rest at the same times, so the static intervals are
//! found once, on the first accelerometer, and one more pass over the file takes every
//! triad's means over those intervals ([`crate::recording::annotations::interval_statistics`]):
//! three passes in all however many accelerometers there are (one pass with annotated
//! intervals), instead of two per accelerometer.
//!
//! Entry points: [`calibrate_recording`], [`calibrate_recording_with_progress`],
//! [`Intervals`], [`segmentations`], [`calibrate_segmentation`], [`calibrate_sensors`].

use crate::error::Result;
use crate::method::plan::PlanChoice;
use crate::recording::annotations::{
    Annotations, Bound, Interval, IntervalKind, interval_statistics,
};
use crate::recording::detect::{Progress, SegmentOptions, detect_with_progress};
use crate::recording::detect::{SegmentStatus, Segmentation};
use crate::recording::matching::{Matched, match_segments};
use crate::recording::source::{RecordingSource, inspect};
use crate::recording::text::{SensorKind, Triad};
use crate::recording::units::RawUnits;

/// A calibration from a continuous recording, with every decision of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingCalibration {
    /// The calibration, biases in the input's units (the offset added back).
    pub calibration: crate::pipeline::Calibration,
    /// The matching (segments, coverage, units, notes).
    pub matched: Matched,
}

/// The whole chain on a recording: detect, match, bring the units into range, calibrate (with
/// direction refinement for the `auto` plan), and report the biases in the input's units.
pub fn calibrate_recording(
    source: &RecordingSource<'_>,
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
    options: &SegmentOptions,
    request: &crate::pipeline::CalibrateRequest,
) -> Result<RecordingCalibration> {
    calibrate_recording_with_progress(source, plan, units, g, options, request, &mut |_| {})
}

/// [`calibrate_recording`] with a progress callback for the detection passes.
pub fn calibrate_recording_with_progress(
    source: &RecordingSource<'_>,
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
    options: &SegmentOptions,
    request: &crate::pipeline::CalibrateRequest,
    progress: &mut dyn FnMut(Progress),
) -> Result<RecordingCalibration> {
    let seg = detect_with_progress(source, options, progress)?;
    calibrate_segmentation(seg, plan, units, g, request)
}

/// Where the static intervals come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Intervals {
    /// Found by the detector on the first accelerometer.
    Detect(SegmentOptions),
    /// Annotated (imucal's section list or an edited `segments --json`).
    Given(Annotations),
}

/// The segmentation of every triad of a source (accelerometers first, in the source's
/// order), with the triads' descriptions: detected on the first triad and, when there are
/// several, measured on all over the same intervals in one more pass; or measured over the
/// annotated intervals in one pass.
pub fn segmentations(
    source: &RecordingSource<'_>,
    intervals: &Intervals,
    progress: &mut dyn FnMut(Progress),
) -> Result<(Vec<Triad>, Vec<Segmentation>)> {
    let triads = inspect(source)?.triads;
    match intervals {
        Intervals::Detect(options) => {
            let seg = detect_with_progress(source, options, progress)?;
            if triads.len() == 1 {
                return Ok((triads, vec![seg]));
            }
            let list: Vec<Interval> = seg
                .segments
                .iter()
                .map(|s| Interval {
                    label: Some(s.index.to_string()),
                    kind: IntervalKind::Static,
                    start: Bound::Time(s.start_s),
                    end: Bound::Time(s.end_s),
                    rejected: s.status != SegmentStatus::Kept,
                    known: None,
                })
                .collect();
            if list.is_empty() {
                return Ok((triads.clone(), vec![seg; triads.len()]));
            }
            let mut all = interval_statistics(source, &list)?;
            for s in all.iter_mut() {
                // The detector's account (floor, threshold, windows, trace, reasons) is the
                // first accelerometer's; the means and spreads are each triad's own.
                for (mine, found) in s.segments.iter_mut().zip(&seg.segments) {
                    mine.status = found.status.clone();
                }
                s.noise_floor = seg.noise_floor;
                s.floor_source = seg.floor_source;
                s.threshold = seg.threshold;
                s.windows = seg.windows;
                s.norm_trace = seg.norm_trace.clone();
            }
            all[0] = seg;
            Ok((triads, all))
        }
        Intervals::Given(a) => Ok((triads, interval_statistics(source, &a.statics)?)),
    }
}

/// One accelerometer's calibration from a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorCalibration {
    /// The accelerometer (its name and columns).
    pub triad: Triad,
    /// Its calibration.
    pub result: RecordingCalibration,
}

/// One calibration per accelerometer triad of the source (gyro triads are read and left for
/// the gyro stage): the static intervals found once or annotated ([`segmentations`]), then each
/// accelerometer matched and calibrated ([`calibrate_segmentation`]). Any accelerometer that
/// cannot be calibrated fails the whole call, naming it.
pub fn calibrate_sensors(
    source: &RecordingSource<'_>,
    intervals: &Intervals,
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
    request: &crate::pipeline::CalibrateRequest,
    progress: &mut dyn FnMut(Progress),
) -> Result<Vec<SensorCalibration>> {
    let (triads, segs) = segmentations(source, intervals, progress)?;
    let several = triads
        .iter()
        .filter(|t| t.kind == SensorKind::Accelerometer)
        .count()
        > 1;
    let mut out = Vec::new();
    for (triad, seg) in triads.into_iter().zip(segs) {
        if triad.kind != SensorKind::Accelerometer {
            continue;
        }
        let result = calibrate_segmentation(seg, plan, units, g, request).map_err(|e| {
            if several {
                name_sensor(e, &triad.name)
            } else {
                e
            }
        })?;
        out.push(SensorCalibration { triad, result });
    }
    Ok(out)
}

/// The error of one of several accelerometers, saying which.
fn name_sensor(e: crate::error::Error, name: &str) -> crate::error::Error {
    use crate::error::Error;
    let who = format!("accelerometer `{}`: ", crate::io::columns::quote(name));
    match e {
        Error::BadPosition { position, message } => Error::BadPosition {
            position,
            message: who + &message,
        },
        Error::Empty { what, hint } => Error::Empty {
            what: who + &what,
            hint,
        },
        Error::CountMismatch {
            what,
            expected,
            found,
            hint,
        } => Error::CountMismatch {
            what: who + &what,
            expected,
            found,
            hint,
        },
        Error::NotIdentifiable { parameters, reason } => Error::NotIdentifiable {
            parameters,
            reason: who + &reason,
        },
        other => other,
    }
}

/// Match one triad's segmentation to the plan, bring the units into range and calibrate
/// (with direction refinement for the `auto` plan), biases in the input's units.
pub fn calibrate_segmentation(
    seg: Segmentation,
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
    request: &crate::pipeline::CalibrateRequest,
) -> Result<RecordingCalibration> {
    let units = units.resolve(&seg, g);
    let matched = match_segments(seg, plan, units, g)?;
    let mut request = request.clone();
    if matches!(plan, PlanChoice::Auto) {
        // The data's own directions, refined at every iteration; no closed form, so the
        // estimator is the minimax one with a budget (least squares without).
        request.options.refine_directions = true;
    }
    let mut cal = crate::pipeline::calibrate(&matched.observations, &request)?;
    let mut matched = matched;
    if matches!(plan, PlanChoice::Auto) {
        // The factors of the plan the calibration ended on: the refined directions.
        let a = matched.observations.normalised_readings();
        let dirs = crate::method::iterate::refined_directions(
            &a,
            &crate::method::result::matrix3(&cal.model),
            &crate::method::result::normalised_bias(&cal.model, cal.g),
        );
        matched.plan_factors = Some(crate::guarantee::plan_bounds::plan_bounds_v(
            matched.observations.plan(),
            Some(&dirs),
            &crate::guarantee::plan_bounds::PlanBudget::per_axis(1.0),
        )?);
    }
    cal.shift_bias(matched.offset);
    Ok(RecordingCalibration {
        calibration: cal,
        matched,
    })
}
