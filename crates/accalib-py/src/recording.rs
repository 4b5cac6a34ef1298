//! `accalib.segment`, `accalib.calibrate_recording`, `accalib.SegmentOptions` and the
//! segmentation results `accalib.Segmentation` (its `Detection` and `Matching`) and
//! `accalib.Segment` (docs/method.md 8): a whole calibration session, given as an
//! `accalib.Recording` (crate::read), handed to the core's static-interval detection,
//! plan matching ([`match_segments`]) and [`calibrate_segmentation`]. Every threshold, default
//! and decision is the core's; this file only reads the arguments and wraps the results.
//!
//! Entry points: [`segment`], [`calibrate_recording`]; the options are in `crate::args`, the
//! results in `crate::segmentation`.

use crate::args::{ChoiceArg, PySegmentOptions};
use crate::calibration::{PyCalibration, request};
use crate::convert::GravityArg;
use crate::errors::{CoreError, input_error};
use crate::read::PyRecording;
use crate::segmentation::PySegmentation;
use accalib_core::CalibrateRequest;
use accalib_core::recording::{
    GyroProbe, HoldoutScore, Intervals, Matched, RawUnits, ReadOptions, RecordingSource, RowRange,
    SegmentOptions, Segmentation, SensorKind, Triad, calibrate_recordings, calibrate_segmentation,
    default_plan, gyro_choice, holdout_error, match_segments, segmentations, source_for_path,
};
use pyo3::prelude::*;
use pyo3::types::PyString;
use std::path::PathBuf;

/// Where the static intervals come from: an annotation file (small, read here), else
/// detection with `options`.
fn intervals(
    options: Option<&PySegmentOptions>,
    sections: Option<PathBuf>,
    segments: Option<PathBuf>,
) -> PyResult<Intervals> {
    let options = options.map_or_else(SegmentOptions::default, |o| o.inner);
    if sections.is_some() && segments.is_some() {
        return Err(input_error(
            "give the static intervals either as sections= (imucal's section list) or as segments= (an edited `accalib segments --json`), not both",
        ));
    }
    Ok(
        Intervals::from_files(sections.as_deref(), segments.as_deref(), options)
            .map_err(CoreError)?,
    )
}

/// A recording argument: a `Recording` in memory, or a path, streamed by the core's readers
/// with their default options (the file is never held whole in memory).
enum RecordingArg {
    Memory(Py<PyRecording>),
    File(Box<RecordingSource<'static>>),
}

impl RecordingArg {
    /// The core's source and the raw units (a path: physical units, as `Recording.read`).
    fn source(&self, sensor: Option<&str>) -> PyResult<(RecordingSource<'_>, RawUnits)> {
        match self {
            RecordingArg::Memory(r) => {
                let r = r.get();
                Ok((r.source(sensor)?, r.raw_units))
            }
            RecordingArg::File(src) => Ok(((**src).clone(), RawUnits::Physical)),
        }
    }
}

fn recording_arg(obj: &Bound<'_, PyAny>) -> PyResult<RecordingArg> {
    if let Ok(r) = obj.cast::<PyRecording>() {
        return Ok(RecordingArg::Memory(r.clone().unbind()));
    }
    if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__").unwrap_or(false) {
        let path: PathBuf = obj.extract()?;
        let src = source_for_path(&path, &ReadOptions::default()).map_err(CoreError)?;
        return Ok(RecordingArg::File(Box::new(src)));
    }
    Err(input_error(format!(
        "recording must be an accalib.Recording (Recording.read(path, ...), Recording.from_arrays(raw, times=... or rate_hz=...), Recording.from_dataframe(df)) or a path; got a value of type {}",
        obj.get_type().name()?
    )))
}

/// The segmentation of the accelerometer `sensor` (None: the first) among the triads'.
fn pick(
    triads: Vec<Triad>,
    segs: Vec<Segmentation>,
    sensor: Option<&str>,
) -> accalib_core::Result<Segmentation> {
    let accels = || {
        triads
            .iter()
            .filter(|t| t.kind == SensorKind::Accelerometer)
            .map(|t| t.name.clone())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let k = triads.iter().position(|t| {
        t.kind == SensorKind::Accelerometer && sensor.is_none_or(|name| t.name == name)
    });
    match k.and_then(|k| segs.into_iter().nth(k)) {
        Some(seg) => Ok(seg),
        None => Err(accalib_core::Error::InvalidOption {
            option: "sensor".into(),
            reason: match sensor {
                Some(name) => format!(
                    "the recording has no accelerometer `{name}`; its accelerometers are {}",
                    accels()
                ),
                None => "the recording has no accelerometer triad".into(),
            },
        }),
    }
}

/// Find the static intervals of a recording (a whole calibration session) and, with ``plan``,
/// match them to the plan's positions.
///
/// Parameters
/// ----------
/// recording : Recording or str or os.PathLike
///     The session (``Recording.read``, ``Recording.from_arrays``, ``Recording.from_dataframe``;
///     a path is read with ``Recording.read``'s defaults). Its ``raw_units`` are used for
///     matching.
/// plan : Plan or str, optional
///     Match the kept segments to this plan (a ``Plan``, a built-in name, or ``"auto"``: the
///     kept segments are the positions, with their own directions) and fill in ``position``.
///     Matching raises when a position is missing, recorded twice or ambiguous.
/// g : float, optional
///     With ``plan``: g', the local gravity in the readings' unit (standard gravity, m/s²).
/// options : SegmentOptions, optional
///     The detector's options (None: the defaults of ``SegmentOptions()``).
/// sections : str or os.PathLike, optional
///     imucal's section list (``*_session_list.json`` or its CSV form): its static faces are
///     the intervals instead of detection (sample rows from 0, end excluded).
/// segments : str or os.PathLike, optional
///     The output of ``accalib segments --json``, edited by hand: its ``start_s``/``end_s``
///     are the intervals instead of detection (means recomputed from the recording).
/// sensor : str, optional
///     Which accelerometer of the recording (by name; None: the first).
///
/// Returns
/// -------
/// Segmentation
///
/// Raises
/// ------
/// InputError
///     For an invalid option, an unknown sensor, a malformed annotation file, or (with
///     ``plan``) no rest at all, too few static segments (saying what the detector saw), or a
///     position missing, recorded twice or ambiguous.
/// IdentifiabilityError
///     With ``plan="auto"``, when the poses cannot determine every parameter.
#[pyfunction]
#[pyo3(signature = (recording, *, plan = None, g = GravityArg::STANDARD, options = None, sections = None, segments = None, sensor = None))]
#[pyo3(
    text_signature = "(recording, *, plan=None, g=9.80665, options=None, sections=None, segments=None, sensor=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn segment(
    py: Python<'_>,
    recording: &Bound<'_, PyAny>,
    plan: Option<&Bound<'_, PyAny>>,
    g: GravityArg,
    options: Option<PyRef<'_, PySegmentOptions>>,
    sections: Option<PathBuf>,
    segments: Option<PathBuf>,
    sensor: Option<String>,
) -> PyResult<PySegmentation> {
    let rec = recording_arg(recording)?;
    let intervals = intervals(options.as_deref(), sections, segments)?;
    let choice = plan
        .filter(|p| !p.is_none())
        .map(ChoiceArg::extract)
        .transpose()?;
    let (source, units) = rec.source(sensor.as_deref())?;
    let g = g.0;
    enum Out {
        Detected(Segmentation),
        Matched(Box<Matched>),
    }
    let out = py
        .detach(|| -> accalib_core::Result<Out> {
            let (triads, segs) = segmentations(&source, &intervals, &mut |_| {})?;
            let seg = pick(triads, segs, sensor.as_deref())?;
            match choice {
                None => Ok(Out::Detected(seg)),
                Some(choice) => {
                    // The same units as `calibrate_recording` would use for this segmentation.
                    let units = units.resolve(&seg, g);
                    let m = match_segments(seg, &choice.resolve()?, units, g)?;
                    Ok(Out::Matched(Box::new(m)))
                }
            }
        })
        .map_err(CoreError)?;
    match out {
        Out::Detected(seg) => PySegmentation::detected(py, seg),
        Out::Matched(m) => PySegmentation::from_matched(py, *m),
    }
}

/// The recordings of a calibration: one, or a list of several of one unit.
fn recordings_arg(obj: &Bound<'_, PyAny>) -> PyResult<Vec<RecordingArg>> {
    let one = obj.cast::<PyRecording>().is_ok()
        || obj.is_instance_of::<PyString>()
        || obj.hasattr("__fspath__").unwrap_or(false);
    if one {
        return Ok(vec![recording_arg(obj)?]);
    }
    match obj.try_iter() {
        Ok(items) => {
            let v: Vec<RecordingArg> =
                items.map(|i| recording_arg(&i?)).collect::<PyResult<_>>()?;
            if v.is_empty() {
                return Err(input_error("recording: the list of recordings is empty"));
            }
            Ok(v)
        }
        Err(_) => recording_arg(obj).map(|r| vec![r]),
    }
}

/// The hold-out score as a dict.
pub(crate) fn holdout_dict<'py>(
    py: Python<'py>,
    h: &HoldoutScore,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let d = pyo3::types::PyDict::new(py);
    d.set_item("recording", &h.recording)?;
    d.set_item("sensor", &h.sensor)?;
    d.set_item("windows", h.windows)?;
    d.set_item("rms", h.rms)?;
    d.set_item("worst", h.worst)?;
    d.set_item("residuals", h.residuals.clone())?;
    d.set_item("description", h.describe())?;
    Ok(d)
}

/// Calibrate an accelerometer triad from a whole recording of the session (or several
/// recordings of one unit): its static intervals are found (or given), matched to ``plan``,
/// brought into the method's range when the recording is in raw units, and calibrated; the
/// result's ``segmentation`` shows every decision, and its biases are in the recording's own
/// unit. With ``holdout``, the result is scored on a recording it did not see
/// (docs/method.md 8.2).
///
/// Parameters
/// ----------
/// recording : Recording or str or os.PathLike, or a list of them
///     The session (a path is read with ``Recording.read``'s defaults); a list: several
///     recordings of one unit, each its own recording (its static intervals found on its own,
///     its own time base), calibrated together (not with the gyro).
/// plan : Plan or str, optional
///     The plan run (a ``Plan`` or a built-in name), or ``"auto"``: the kept segments' own
///     directions are the plan (a hand-held session of arbitrary poses, at least 9, directions
///     refined at every iteration). None (the default): ``"six"`` with imucal's section list
///     of the six faces, else ``"optimal18"``, as ``accalib calibrate --raw``.
/// g : float, optional
///     g', the local gravity in the readings' unit (standard gravity, m/s²). For a recording
///     in raw units it only serves to notice that the readings are not near g.
/// iterations, estimator, budget, drop_inconsistent : optional
///     As for ``calibrate``.
/// options, sections, segments, sensor : optional
///     As for ``segment``.
/// gyro : bool, optional
///     Whether the gyro triad is calibrated too (one recording only). None (the default): when
///     a gyro option is given, or when ``sections`` names rotations and the recording has a
///     gyro triad (a path: gyro columns found by their names), as ``accalib calibrate --raw``;
///     the matching notes then say so. ``False``: the accelerometer alone; ``True``: the gyro
///     too (a path: its columns found by their names).
/// gyro_unit, gyro_raw_scale, latitude, rotation_angle : optional
///     The gyro stage (one recording only). ``gyro_unit="auto"``: the unit (rad/s or deg/s)
///     told by the section list's annotated rotations, as when the gyro stage is inferred from
///     them or the gyro columns are named without a unit.
/// rows : str, optional
///     Only these rows of the recording(s), ``"A..B"`` or percentages (``"..60%"``).
/// holdout : Recording or str or os.PathLike, optional
///     Score the calibration on this recording: ``cal.holdout`` is then the RMS over its static
///     windows of |c|/g' - 1, c = M⁻¹(a - b).
///
/// Returns
/// -------
/// Calibration
///     With ``segmentation`` set (and ``holdout`` with a hold-out recording).
///
/// Raises
/// ------
/// InputError
///     As for ``segment``, and for an invalid calibration option.
/// IdentifiabilityError, ConvergenceError, SolverError
///     As for ``calibrate``.
#[pyfunction]
#[pyo3(signature = (recording, *, plan = None, g = GravityArg::STANDARD, iterations = None, estimator = "regularised-least-squares", budget = None, drop_inconsistent = false, options = None, sections = None, segments = None, sensor = None, gyro = None, gyro_unit = None, gyro_raw_scale = None, latitude = None, rotation_angle = None, rows = None, holdout = None))]
#[pyo3(
    text_signature = "(recording, *, plan=None, g=9.80665, iterations=None, estimator='regularised-least-squares', budget=None, drop_inconsistent=False, options=None, sections=None, segments=None, sensor=None, gyro=None, gyro_unit=None, gyro_raw_scale=None, latitude=None, rotation_angle=None, rows=None, holdout=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn calibrate_recording(
    py: Python<'_>,
    recording: &Bound<'_, PyAny>,
    plan: Option<&Bound<'_, PyAny>>,
    g: GravityArg,
    iterations: Option<i64>,
    estimator: &str,
    budget: Option<&Bound<'_, PyAny>>,
    drop_inconsistent: bool,
    options: Option<PyRef<'_, PySegmentOptions>>,
    sections: Option<PathBuf>,
    segments: Option<PathBuf>,
    sensor: Option<String>,
    gyro: Option<bool>,
    gyro_unit: Option<&str>,
    gyro_raw_scale: Option<f64>,
    latitude: Option<f64>,
    rotation_angle: Option<f64>,
    rows: Option<&str>,
    holdout: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyCalibration> {
    let recs = recordings_arg(recording)?;
    let detect = options
        .as_deref()
        .map_or_else(SegmentOptions::default, |o| o.inner);
    let intervals = intervals(options.as_deref(), sections, segments)?;
    let skip = gyro == Some(false);
    if skip
        && (gyro_unit.is_some()
            || gyro_raw_scale.is_some()
            || latitude.is_some()
            || rotation_angle.is_some())
    {
        return Err(input_error(
            "gyro=False calibrates the accelerometer alone: drop gyro_unit, gyro_raw_scale, latitude and rotation_angle (or gyro=False)",
        ));
    }
    // Whether the gyro is calibrated is the core's decision (asked for, or inferred from a
    // section list with rotations when the recording has a gyro).
    let read = ReadOptions::default();
    let gyro_stage = gyro_choice(
        match &recs[..] {
            [RecordingArg::File(src)] => src
                .path()
                .map_or(GyroProbe::Several, |p| GyroProbe::File(p, &read)),
            [RecordingArg::Memory(r)] => GyroProbe::Memory {
                has_gyro: r.get().has_gyro(),
            },
            _ => GyroProbe::Several,
        },
        &intervals,
        gyro_unit.is_some() || gyro_raw_scale.is_some() || gyro == Some(true),
        skip,
    );
    let imu = crate::gyro::gyro_options(
        gyro_unit,
        gyro_raw_scale,
        latitude,
        rotation_angle,
        rows,
        gyro_stage.stage,
    )?;
    let rows_range = rows
        .map(|r| r.parse::<RowRange>().map_err(CoreError))
        .transpose()?;
    // The plan named, else the one the annotation implies, else the optimal 18-position plan.
    let choice = match plan.filter(|p| !p.is_none()) {
        Some(p) => Some(ChoiceArg::extract(p)?),
        None => None,
    };
    let plan_choice: accalib_core::PlanChoice = match choice {
        Some(c) => c.resolve().map_err(CoreError)?,
        None => default_plan(&intervals).0,
    };
    let request: CalibrateRequest = request(iterations, estimator, budget, drop_inconsistent)?;
    let g = g.0;
    let hold = holdout
        .filter(|h| !h.is_none())
        .map(recording_arg)
        .transpose()?;
    let score =
        |py: Python<'_>, cal: &accalib_core::Calibration| -> PyResult<Option<HoldoutScore>> {
            let Some(h) = &hold else { return Ok(None) };
            let (src, _) = h.source(sensor.as_deref())?;
            let label = src
                .path()
                .map_or("the hold-out recording".to_string(), |p| {
                    p.display().to_string()
                });
            let model = cal.model;
            let gp = cal.g;
            py.detach(|| {
                holdout_error(
                    &src,
                    &label,
                    sensor.as_deref(),
                    &model,
                    gp,
                    &Intervals::Detect(detect),
                    &mut |_| {},
                )
            })
            .map(Some)
            .map_err(|e| CoreError(e).into())
        };
    if let Some(imu) = imu {
        if recs.len() > 1 {
            return Err(input_error(
                "the gyro stage integrates the motions between the poses of one recording: give one recording with gyro_unit (or calibrate the accelerometer from several without it)",
            ));
        }
        // The whole IMU (docs/method.md 10.11): the accelerometer on the rows kept, then the
        // gyro in its frame.
        let out = match &recs[0] {
            RecordingArg::Memory(r) => {
                let r = r.get();
                let samples = r.imu_samples(sensor.as_deref(), imu.rows.as_ref())?;
                let units = r.raw_units;
                py.detach(|| {
                    accalib_core::gyro::calibrate_imu_samples(
                        &samples,
                        &intervals,
                        &plan_choice,
                        units,
                        g,
                        &request,
                        &imu,
                        &mut |_| {},
                    )
                })
            }
            RecordingArg::File(src) => {
                // The gyro by its conventional columns (the file's own in MCAP and ULog).
                let src = match src.path() {
                    Some(path) => {
                        source_for_path(path, &read.clone().find_gyro(gyro_stage.find_columns))
                            .map_err(CoreError)?
                    }
                    None => (**src).clone(),
                };
                py.detach(|| {
                    accalib_core::gyro::calibrate_imu(
                        &src,
                        &intervals,
                        &plan_choice,
                        RawUnits::Physical,
                        g,
                        &request,
                        &imu,
                        &mut |_| {},
                    )
                })
            }
        }
        .map_err(CoreError)?;
        let scored = score(py, &out.accel.calibration)?;
        let mut matched = out.accel.matched;
        matched.notes.extend(gyro_stage.note);
        let seg = PySegmentation::from_matched(py, matched)?;
        return PyCalibration::with_segmentation(py, out.accel.calibration, seg)?
            .with_holdout(scored);
    }
    if recs.len() > 1 {
        let mut sources = Vec::new();
        for r in &recs {
            let (src, _) = r.source(sensor.as_deref())?;
            sources.push(match &rows_range {
                Some(rr) => src.rows(rr).map_err(CoreError)?,
                None => src,
            });
        }
        let units = recs[0].source(sensor.as_deref())?.1;
        let mut cals = py
            .detach(|| {
                calibrate_recordings(
                    &sources,
                    &[],
                    &intervals,
                    &plan_choice,
                    units,
                    g,
                    &request,
                    &mut |_| {},
                )
            })
            .map_err(CoreError)?;
        let k = cals
            .iter()
            .position(|c| sensor.as_deref().is_none_or(|n| c.triad.name == n))
            .ok_or_else(|| input_error("the recordings have no such accelerometer"))?;
        let rc = cals.swap_remove(k).result;
        let scored = score(py, &rc.calibration)?;
        let seg = PySegmentation::from_matched(py, rc.matched)?;
        return PyCalibration::with_segmentation(py, rc.calibration, seg)?.with_holdout(scored);
    }
    let (source, units) = recs[0].source(sensor.as_deref())?;
    let source = match &rows_range {
        Some(rr) => source.rows(rr).map_err(CoreError)?,
        None => source,
    };
    let rc = py
        .detach(|| {
            let (triads, segs) = segmentations(&source, &intervals, &mut |_| {})?;
            let seg = pick(triads, segs, sensor.as_deref())?;
            calibrate_segmentation(seg, &plan_choice, units, g, &request)
        })
        .map_err(CoreError)?;
    let scored = score(py, &rc.calibration)?;
    let seg = PySegmentation::from_matched(py, rc.matched)?;
    PyCalibration::with_segmentation(py, rc.calibration, seg)?.with_holdout(scored)
}
