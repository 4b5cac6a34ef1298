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
use crate::plan::PlanArg;
use crate::read::PyRecording;
use crate::segmentation::PySegmentation;
use accalib_core::CalibrateRequest;
use accalib_core::recording::source::source_for_path;
use accalib_core::recording::{
    Intervals, Matched, RawUnits, RecordingSource, SegmentOptions, Segmentation, SensorKind,
    TextFormat, Triad, calibrate_segmentation, match_segments, read_sections, read_segments,
    segmentations,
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
    match (sections, segments) {
        (Some(_), Some(_)) => Err(input_error(
            "give the static intervals either as sections= (imucal's section list) or as segments= (an edited `accalib segments --json`), not both",
        )),
        (Some(p), None) => Ok(Intervals::Given(read_sections(&p).map_err(CoreError)?)),
        (None, Some(p)) => Ok(Intervals::Given(read_segments(&p).map_err(CoreError)?)),
        (None, None) => Ok(Intervals::Detect(options)),
    }
}

/// A recording argument: a `Recording` in memory, or a path, streamed by the core's readers
/// with their default options (the file is never held whole in memory).
enum RecordingArg {
    Memory(Py<PyRecording>),
    File(RecordingSource<'static>),
}

impl RecordingArg {
    /// The core's source and the raw units (a path: physical units, as `Recording.read`).
    fn source(&self, sensor: Option<&str>) -> PyResult<(RecordingSource<'_>, RawUnits)> {
        match self {
            RecordingArg::Memory(r) => {
                let r = r.get();
                Ok((r.source(sensor)?, r.raw_units))
            }
            RecordingArg::File(src) => Ok((src.clone(), RawUnits::Physical)),
        }
    }
}

fn recording_arg(obj: &Bound<'_, PyAny>) -> PyResult<RecordingArg> {
    if let Ok(r) = obj.cast::<PyRecording>() {
        return Ok(RecordingArg::Memory(r.clone().unbind()));
    }
    if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__").unwrap_or(false) {
        let path: PathBuf = obj.extract()?;
        let src = source_for_path(&path, None, TextFormat::default(), Vec::new(), 3, 0)
            .map_err(CoreError)?;
        return Ok(RecordingArg::File(src));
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

/// Calibrate an accelerometer triad from a whole recording of the session: its static
/// intervals are found (or given), matched to ``plan``, brought into the method's range when
/// the recording is in raw units, and calibrated; the result's ``segmentation`` shows every
/// decision, and its biases are in the recording's own unit.
///
/// Parameters
/// ----------
/// recording : Recording or str or os.PathLike
///     The session (a path is read with ``Recording.read``'s defaults).
/// plan : Plan or str, optional
///     The plan run (a ``Plan`` or a built-in name), or ``"auto"``: the kept segments' own
///     directions are the plan (a hand-held session of arbitrary poses, at least 9, directions
///     refined at every iteration). Default ``"optimal18"``, as ``accalib calibrate --raw``.
/// g : float, optional
///     g', the local gravity in the readings' unit (standard gravity, m/s²). For a recording
///     in raw units it only serves to notice that the readings are not near g.
/// iterations, estimator, budget, drop_inconsistent : optional
///     As for ``calibrate``.
/// options, sections, segments, sensor : optional
///     As for ``segment``.
///
/// Returns
/// -------
/// Calibration
///     With ``segmentation`` set.
///
/// Raises
/// ------
/// InputError
///     As for ``segment``, and for an invalid calibration option.
/// IdentifiabilityError, ConvergenceError, SolverError
///     As for ``calibrate``.
#[pyfunction]
#[pyo3(signature = (recording, *, plan = None, g = GravityArg::STANDARD, iterations = None, estimator = "regularised-least-squares", budget = None, drop_inconsistent = false, options = None, sections = None, segments = None, sensor = None, gyro_unit = None, gyro_raw_scale = None, latitude = None, rotation_angle = None, rows = None))]
#[pyo3(
    text_signature = "(recording, *, plan='optimal18', g=9.80665, iterations=None, estimator='regularised-least-squares', budget=None, drop_inconsistent=False, options=None, sections=None, segments=None, sensor=None, gyro_unit=None, gyro_raw_scale=None, latitude=None, rotation_angle=None, rows=None)"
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
    gyro_unit: Option<&str>,
    gyro_raw_scale: Option<f64>,
    latitude: Option<f64>,
    rotation_angle: Option<f64>,
    rows: Option<&str>,
) -> PyResult<PyCalibration> {
    let rec = recording_arg(recording)?;
    let intervals = intervals(options.as_deref(), sections, segments)?;
    let imu = crate::gyro::gyro_options(gyro_unit, gyro_raw_scale, latitude, rotation_angle, rows)?;
    if imu.is_none() && rows.is_some() {
        return Err(input_error(
            "rows selects the rows of both sensors for the gyro stage: give gyro_unit or gyro_raw_scale too",
        ));
    }
    // The optimal 18-position plan unless told otherwise, as `accalib calibrate --raw`.
    let choice = match plan.filter(|p| !p.is_none()) {
        Some(p) => ChoiceArg::extract(p)?,
        None => ChoiceArg::Plan(PlanArg::Name(
            accalib_core::recording::DEFAULT_RECORDING_PLAN.to_string(),
        )),
    };
    let request: CalibrateRequest = request(iterations, estimator, budget, drop_inconsistent)?;
    let g = g.0;
    if let Some(imu) = imu {
        // The whole IMU (docs/method.md 10.11): the accelerometer on the rows kept, then the
        // gyro in its frame.
        let out = match &rec {
            RecordingArg::Memory(r) => {
                let r = r.get();
                let samples = r.imu_samples(sensor.as_deref(), imu.rows.as_ref())?;
                let units = r.raw_units;
                py.detach(|| {
                    accalib_core::gyro::calibrate_imu_samples(
                        &samples,
                        &intervals,
                        &choice.resolve()?,
                        units,
                        g,
                        &request,
                        &imu,
                        &mut |_| {},
                    )
                })
            }
            RecordingArg::File(src) => py.detach(|| {
                accalib_core::gyro::calibrate_imu(
                    src,
                    &intervals,
                    &choice.resolve()?,
                    RawUnits::Physical,
                    g,
                    &request,
                    &imu,
                    &mut |_| {},
                )
            }),
        }
        .map_err(CoreError)?;
        let seg = PySegmentation::from_matched(py, out.accel.matched)?;
        return PyCalibration::with_segmentation(py, out.accel.calibration, seg);
    }
    let (source, units) = rec.source(sensor.as_deref())?;
    let rc = py
        .detach(|| {
            let (triads, segs) = segmentations(&source, &intervals, &mut |_| {})?;
            let seg = pick(triads, segs, sensor.as_deref())?;
            calibrate_segmentation(seg, &choice.resolve()?, units, g, &request)
        })
        .map_err(CoreError)?;
    let seg = PySegmentation::from_matched(py, rc.matched)?;
    PyCalibration::with_segmentation(py, rc.calibration, seg)
}
