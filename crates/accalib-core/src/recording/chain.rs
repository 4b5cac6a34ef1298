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
use crate::recording::matching::{Matched, match_segments_in};
use crate::recording::source::{RecordingSource, inspect};
use crate::recording::table::{SensorKind, Triad};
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

impl Intervals {
    /// Where the static intervals come from, as the front-ends take it: imucal's section list
    /// at `sections` ([`crate::recording::read_sections`]), else an edited segments file at
    /// `segments` ([`crate::recording::read_segments`]), else detection with `detect`. (Both
    /// files at once is the front-ends' argument error, said in their words.)
    ///
    /// # Errors
    /// As the two readers.
    pub fn from_files(
        sections: Option<&std::path::Path>,
        segments: Option<&std::path::Path>,
        detect: SegmentOptions,
    ) -> Result<Intervals> {
        match (sections, segments) {
            (Some(p), _) => crate::recording::read_sections(p).map(Intervals::Given),
            (None, Some(p)) => crate::recording::read_segments(p).map(Intervals::Given),
            (None, None) => Ok(Intervals::Detect(detect)),
        }
    }

    /// The annotated rotations kept (imucal's `x_rot`, `y_rot`, `z_rot`): the gyro's known
    /// motions, which also tell its unit when none is given
    /// ([`crate::gyro::gyro_unit_from_rotations`]). Zero for detected intervals.
    pub fn annotated_rotations(&self) -> usize {
        match self {
            Intervals::Detect(_) => 0,
            Intervals::Given(a) => a.rotations.iter().filter(|r| !r.rejected).count(),
        }
    }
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
    // Annotated sample bounds count the whole recording's rows: moved to the rows read.
    let moved;
    let intervals = match (intervals, source) {
        (Intervals::Given(a), RecordingSource::Rows { first, end, .. }) => {
            for i in &a.statics {
                let outside = match (i.start, i.end) {
                    (Bound::Sample(s), Bound::Sample(e)) => s < *first || e > *end,
                    (Bound::Sample(s), _) => s < *first || s >= *end,
                    _ => false,
                };
                if outside && !i.rejected {
                    return Err(crate::error::Error::InvalidOption {
                        option: "rows".into(),
                        reason: format!(
                            "the annotated interval {} lies outside the rows used ({first}..{}); check that the section list belongs to this recording, or widen the rows",
                            i.label.as_ref().map_or_else(
                                || "without a label".to_string(),
                                |l| format!("`{}`", crate::io::columns::quote(l))
                            ),
                            if *end == usize::MAX {
                                String::new()
                            } else {
                                end.to_string()
                            }
                        ),
                    });
                }
            }
            moved = Intervals::Given(a.shifted(*first));
            &moved
        }
        _ => intervals,
    };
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
    calibrate_segmentation_in(seg, &[], plan, units, g, request)
}

/// [`calibrate_segmentation`] of the segments of several recordings in one segmentation
/// (`starts`: where each recording after the first begins, [`combine_segmentations`]).
fn calibrate_segmentation_in(
    seg: Segmentation,
    starts: &[usize],
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
    request: &crate::pipeline::CalibrateRequest,
) -> Result<RecordingCalibration> {
    let units = units.resolve(&seg, g);
    let matched = match_segments_in(seg, starts, plan, units, g)?;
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

/// The segmentations of several recordings as one, their segments renumbered one after another
/// (each keeps the times of its own recording), with where each recording's segments begin
/// (0-based indices of the second, third, ... recording's first segment). The detector's
/// floor and threshold are the first recording's; counts and durations add up.
pub fn combine_segmentations(parts: Vec<Segmentation>) -> (Segmentation, Vec<usize>) {
    let mut it = parts.into_iter();
    let Some(mut all) = it.next() else {
        return (
            Segmentation {
                segments: Vec::new(),
                noise_floor: 0.0,
                floor_source: crate::recording::detect::FloorSource::Annotated,
                threshold: 0.0,
                windows: 0,
                samples: 0,
                duration_s: 0.0,
                norm_trace: Vec::new(),
            },
            Vec::new(),
        );
    };
    let mut starts = Vec::new();
    for p in it {
        starts.push(all.segments.len());
        for mut s in p.segments {
            s.index = all.segments.len() + 1;
            all.segments.push(s);
        }
        all.samples += p.samples;
        all.windows += p.windows;
        all.duration_s += p.duration_s;
        all.norm_trace.extend(p.norm_trace);
    }
    (all, starts)
}

/// One calibration per accelerometer from several recordings of one unit (docs/method.md 8.2):
/// each recording's static intervals are found on its own (a segment never straddles two
/// files, each file keeps its own time base), then all their kept segments are matched to the
/// plan together (a position recorded in several files is averaged) and calibrated. With one
/// recording this is [`calibrate_sensors`]. Annotated intervals belong to one recording: with
/// several, they are refused. `labels` name the recordings in the notes.
#[allow(clippy::too_many_arguments)]
pub fn calibrate_recordings(
    sources: &[RecordingSource<'_>],
    labels: &[String],
    intervals: &Intervals,
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
    request: &crate::pipeline::CalibrateRequest,
    progress: &mut dyn FnMut(Progress),
) -> Result<Vec<SensorCalibration>> {
    use crate::error::Error;
    match sources {
        [] => {
            return Err(Error::Empty {
                what: "the recordings".into(),
                hint: "give at least one recording".into(),
            });
        }
        [one] => return calibrate_sensors(one, intervals, plan, units, g, request, progress),
        _ => {}
    }
    if matches!(intervals, Intervals::Given(_)) {
        return Err(Error::InvalidOption {
            option: "sections".into(),
            reason: "a section list or segments file annotates one recording; with several recordings the static intervals are detected in each".into(),
        });
    }
    let label = |k: usize| {
        labels
            .get(k)
            .cloned()
            .unwrap_or_else(|| format!("recording {}", k + 1))
    };
    let mut per_file = Vec::with_capacity(sources.len());
    let mut triads0: Option<Vec<Triad>> = None;
    for (k, src) in sources.iter().enumerate() {
        let (triads, segs) = segmentations(src, intervals, progress)?;
        let names: Vec<(&str, SensorKind)> =
            triads.iter().map(|t| (t.name.as_str(), t.kind)).collect();
        if let Some(t0) = &triads0 {
            let names0: Vec<(&str, SensorKind)> =
                t0.iter().map(|t| (t.name.as_str(), t.kind)).collect();
            if names != names0 {
                return Err(Error::InvalidOption {
                    option: "recordings".into(),
                    reason: format!(
                        "`{}` has the sensors {:?}, but `{}` has {:?}: the recordings of one calibration must carry the same sensors",
                        crate::io::columns::quote(&label(k)),
                        names.iter().map(|n| n.0).collect::<Vec<_>>(),
                        crate::io::columns::quote(&label(0)),
                        names0.iter().map(|n| n.0).collect::<Vec<_>>()
                    ),
                });
            }
        } else {
            triads0 = Some(triads.clone());
        }
        per_file.push(segs);
    }
    let triads = triads0.expect("two recordings or more");
    let several = triads
        .iter()
        .filter(|t| t.kind == SensorKind::Accelerometer)
        .count()
        > 1;
    let mut out = Vec::new();
    for (j, triad) in triads.into_iter().enumerate() {
        if triad.kind != SensorKind::Accelerometer {
            continue;
        }
        let parts: Vec<Segmentation> = per_file.iter().map(|segs| segs[j].clone()).collect();
        let counts: Vec<usize> = parts.iter().map(|p| p.segments.len()).collect();
        let (seg, starts) = combine_segmentations(parts);
        let mut result =
            calibrate_segmentation_in(seg, &starts, plan, units, g, request).map_err(|e| {
                if several {
                    name_sensor(e, &triad.name)
                } else {
                    e
                }
            })?;
        let mut first = 1usize;
        let mut lines = Vec::new();
        for (k, c) in counts.iter().enumerate() {
            lines.push(format!(
                "recording `{}`: candidate segments {}",
                crate::io::columns::quote(&label(k)),
                if *c == 0 {
                    "none".to_string()
                } else {
                    format!("{first}–{}", first + c - 1)
                }
            ));
            first += c;
        }
        lines.push(format!(
            "{} recordings calibrated together: each one's static intervals found on its own (none straddles two files; each keeps its own time base)",
            sources.len()
        ));
        lines.append(&mut result.matched.notes);
        result.matched.notes = lines;
        out.push(SensorCalibration { triad, result });
    }
    Ok(out)
}

/// The plan of a recording when none is named: the plan the annotation implies (imucal's six
/// faces: `six`), with why, else [`crate::recording::DEFAULT_RECORDING_PLAN`].
pub fn default_plan(intervals: &Intervals) -> (PlanChoice, Option<String>) {
    if let Intervals::Given(a) = intervals
        && let Some((plan, why)) = a.implied_plan()
    {
        return (PlanChoice::Plan(plan), Some(why));
    }
    let plan = crate::method::plan::Plan::by_name(crate::recording::DEFAULT_RECORDING_PLAN)
        .expect("the default recording plan is a built-in plan (invariant)");
    (PlanChoice::Plan(plan), None)
}

/// Whether the gyro of a recording is calibrated, decided once for every front-end
/// (docs/method.md 10.11): see [`gyro_choice`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GyroChoice {
    /// The gyro stage runs.
    pub stage: bool,
    /// The gyro's columns are to be found by their names (the format's own or the
    /// conventional ones): [`crate::recording::ReadOptions::find_gyro`].
    pub find_columns: bool,
    /// What was inferred and how to override it, for the report; `None` when the user asked.
    pub note: Option<String>,
}

/// The recording whose gyro [`gyro_choice`] decides on.
#[derive(Debug, Clone, Copy)]
pub enum GyroProbe<'a> {
    /// A file, read with these options: its gyro columns are looked for by their names.
    File(&'a std::path::Path, &'a crate::recording::ReadOptions),
    /// A recording already in memory, with or without a gyro triad (none is named).
    Memory {
        /// It has a gyro triad.
        has_gyro: bool,
    },
    /// Several recordings: the gyro stage integrates over one, nothing is inferred.
    Several,
}

/// Whether the gyro of a recording is calibrated:
/// - never with `skip` (CLI `--no-gyro`, Python `gyro=False`);
/// - when it is asked for: gyro columns or a gyro file named in the file's options, or an
///   option only the gyro stage uses given (`option_given`; the columns then found by their
///   names);
/// - else when the section list names rotations (imucal's `x_rot`, `y_rot`, `z_rot`) and the
///   recording has gyro columns found by their names, as the accelerometer's are: the gyro
///   plan the section list implies, said in the note.
pub fn gyro_choice(
    recording: GyroProbe<'_>,
    intervals: &Intervals,
    option_given: bool,
    skip: bool,
) -> GyroChoice {
    let no = GyroChoice {
        stage: false,
        find_columns: false,
        note: None,
    };
    if skip {
        return no;
    }
    let named = match recording {
        GyroProbe::File(_, options) => {
            options.gyro_columns.is_some()
                || options.gyro_file.is_some()
                || options.triads.iter().any(|t| t.kind == SensorKind::Gyro)
        }
        _ => false,
    };
    if named || option_given {
        return GyroChoice {
            stage: true,
            find_columns: !named,
            note: None,
        };
    }
    let rotations = intervals.annotated_rotations();
    if rotations == 0 {
        return no;
    }
    let columns = match recording {
        GyroProbe::File(path, options) => {
            let probe = options.clone().find_gyro(true).rows(None);
            let found = crate::recording::source_for_path(path, &probe)
                .and_then(|s| inspect(&s))
                .ok()
                .and_then(|info| info.triads.into_iter().find(|t| t.kind == SensorKind::Gyro));
            let Some(gyro) = found else {
                return no;
            };
            let names: Vec<String> = gyro.columns.iter().map(|c| c.to_string()).collect();
            format!("gyro columns `{}`", names.join(","))
        }
        GyroProbe::Memory { has_gyro: true } => "a gyro triad".to_string(),
        GyroProbe::Memory { has_gyro: false } | GyroProbe::Several => return no,
    };
    GyroChoice {
        stage: true,
        find_columns: true,
        note: Some(format!(
            "the section list names {rotations} rotation(s) and the recording has {columns}: the gyro is calibrated too, its unit told by the rotations unless given (to calibrate the accelerometer alone: --no-gyro, Python gyro=False)"
        )),
    }
}
