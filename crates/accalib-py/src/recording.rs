//! `accalib.segment`, `accalib.calibrate_recording`, `accalib.SegmentOptions` and the
//! segmentation results `accalib.Segmentation` (its `Detection` and `Matching`) and
//! `accalib.Segment` (docs/method.md 8): a whole calibration session, given as an
//! `accalib.Recording` (crate::read), handed to the core's static-interval detection,
//! plan matching ([`match_segments`]) and [`calibrate_segmentation`]. Every threshold, default
//! and decision is the core's; this file only reads the arguments and wraps the results.
//!
//! Entry points: [`PySegmentOptions`], [`units_arg`], [`ChoiceArg`], [`segment`],
//! [`calibrate_recording`], [`PySegmentation`], [`PyDetection`], [`PyMatching`], [`PySegment`].

use crate::calibration::{PyCalibration, request};
use crate::convert::{GravityArg, array_1d, array_n3, array_rows, to_value, vector};
use crate::errors::{CoreError, input_error};
use crate::plan::{PlanArg, PyPlan};
use crate::read::PyRecording;
use crate::simulate::PyObservations;
use accalib_core::PlanChoice;
use accalib_core::recording::{
    Intervals, Matched, RawUnits, Segment, SegmentOptions, SegmentStatus, Segmentation,
    calibrate_segmentation, match_segments, read_sections, read_segments, segmentations,
};
use accalib_core::{CalibrateRequest, Observations};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString, PyTuple};
use std::path::PathBuf;

pub(crate) fn accel_names(obj: &Bound<'_, PyAny>) -> PyResult<[String; 3]> {
    // Names, or indices from 0 (ints, or strings of digits) for a header-less file.
    let names: Option<Vec<String>> = if obj.is_instance_of::<PyString>() {
        None
    } else {
        obj.try_iter().ok().and_then(|it| {
            it.map(|c| {
                let c = c.ok()?;
                c.extract::<String>()
                    .ok()
                    .or_else(|| c.extract::<usize>().ok().map(|i| i.to_string()))
            })
            .collect()
        })
    };
    match names {
        Some(n) if n.len() == 3 => Ok([n[0].clone(), n[1].clone(), n[2].clone()]),
        _ => Err(input_error(format!(
            "accel_columns must be three columns, names or indices from 0 (the accelerometer axes 1, 2, 3, for example (\"ax\", \"ay\", \"az\") or (1, 2, 3)); got {}",
            obj.repr()?
        ))),
    }
}

/// The static-interval detector's options (docs/method.md 8), every one with the core's
/// default. A window of ``window_s`` is static when its spread is at most ``threshold`` noise
/// floors; the floor comes from a quiet initial rest of ``initial_rest_s``, else from the
/// ``floor_quantile`` of all window spreads. Runs of static windows trimmed by ``trim_s`` at
/// both ends are the candidates; those shorter than ``min_dwell_s`` or drifting (total spread
/// beyond ``drift_factor`` thresholds) are rejected with the reason.
///
/// Parameters
/// ----------
/// window_s : float
///     Window length, s.
/// threshold : float
///     A window is static at most this many noise floors.
/// min_dwell_s : float
///     The shortest static interval kept, s.
/// trim_s : float
///     Trimmed from both ends of each static interval, s.
/// initial_rest_s : float
///     The initial rest the noise floor is taken from, s.
/// floor_quantile : float
///     The quantile of window spreads used as the floor without a quiet initial rest.
/// drift_factor : float
///     A kept interval's total spread may be at most this many thresholds.
///
/// Raises
/// ------
/// InputError
///     For an option out of its range (the message names it).
#[pyclass(frozen, eq, module = "accalib", name = "SegmentOptions")]
#[derive(Debug, Clone, PartialEq)]
pub struct PySegmentOptions {
    pub(crate) inner: SegmentOptions,
}

#[pymethods]
impl PySegmentOptions {
    #[new]
    #[pyo3(signature = (*, window_s = 0.25, threshold = 4.0, min_dwell_s = 2.0, trim_s = 0.25, initial_rest_s = 2.0, floor_quantile = 0.1, drift_factor = 2.0))]
    #[allow(clippy::too_many_arguments)]
    fn py_new(
        window_s: f64,
        threshold: f64,
        min_dwell_s: f64,
        trim_s: f64,
        initial_rest_s: f64,
        floor_quantile: f64,
        drift_factor: f64,
    ) -> PyResult<PySegmentOptions> {
        let inner = SegmentOptions::default()
            .window_s(window_s)
            .threshold(threshold)
            .min_dwell_s(min_dwell_s)
            .trim_s(trim_s)
            .initial_rest_s(initial_rest_s)
            .floor_quantile(floor_quantile)
            .drift_factor(drift_factor);
        inner.validate().map_err(CoreError)?;
        Ok(PySegmentOptions { inner })
    }

    /// Window length, s.
    #[getter]
    fn window_s(&self) -> f64 {
        self.inner.window_s
    }
    /// A window is static at most this many noise floors.
    #[getter]
    fn threshold(&self) -> f64 {
        self.inner.threshold
    }
    /// The shortest static interval kept, s.
    #[getter]
    fn min_dwell_s(&self) -> f64 {
        self.inner.min_dwell_s
    }
    /// Trimmed from both ends of each static interval, s.
    #[getter]
    fn trim_s(&self) -> f64 {
        self.inner.trim_s
    }
    /// The initial rest the noise floor is taken from, s.
    #[getter]
    fn initial_rest_s(&self) -> f64 {
        self.inner.initial_rest_s
    }
    /// The quantile of window spreads used as the floor without a quiet initial rest.
    #[getter]
    fn floor_quantile(&self) -> f64 {
        self.inner.floor_quantile
    }
    /// A kept interval's total spread may be at most this many thresholds.
    #[getter]
    fn drift_factor(&self) -> f64 {
        self.inner.drift_factor
    }
    /// The options as a dict (the keyword arguments of ``SegmentOptions``).
    ///
    /// Returns
    /// -------
    /// dict of str to float
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        let o = &self.inner;
        format!(
            "SegmentOptions(window_s={}, threshold={}, min_dwell_s={}, trim_s={}, initial_rest_s={}, floor_quantile={}, drift_factor={})",
            o.window_s,
            o.threshold,
            o.min_dwell_s,
            o.trim_s,
            o.initial_rest_s,
            o.floor_quantile,
            o.drift_factor
        )
    }
}

/// The `raw_units` argument as a keyword default (`"physical"`) can carry.
#[derive(Debug, Clone, Copy)]
pub(crate) struct UnitsArg(pub RawUnits);

impl<'py> FromPyObject<'_, 'py> for UnitsArg {
    type Error = PyErr;
    fn extract(obj: pyo3::Borrowed<'_, 'py, PyAny>) -> PyResult<Self> {
        units_arg(&obj).map(UnitsArg)
    }
}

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

/// A recording argument: a `Recording`, or a path read with the default reader options.
fn recording_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Py<PyRecording>> {
    if let Ok(r) = obj.cast::<PyRecording>() {
        return Ok(r.clone().unbind());
    }
    if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__").unwrap_or(false) {
        let path: PathBuf = obj.extract()?;
        let r = PyRecording::read_path(py, path)?;
        return Py::new(py, r);
    }
    Err(input_error(format!(
        "recording must be an accalib.Recording (Recording.read(path, ...), Recording.from_arrays(raw, times=... or rate_hz=...), Recording.from_dataframe(df)) or a path; got a value of type {}",
        obj.get_type().name()?
    )))
}

const UNITS_HELP: &str = "raw_units must be \"physical\" (readings in the unit of g, near nominal), \"auto\" (a coarse offset and scale fitted to the segment means, for ADC counts or large offsets) or a pair (offset, scale): the offset per axis, shape (3,), in the input unit, and the input units per g'";

/// The `raw_units` argument: `"physical"`, `"auto"` or `(offset, scale)`.
pub(crate) fn units_arg(obj: &Bound<'_, PyAny>) -> PyResult<RawUnits> {
    if let Ok(s) = obj.cast::<PyString>() {
        return match s.to_str()?.trim().to_ascii_lowercase().as_str() {
            "physical" => Ok(RawUnits::Physical),
            "auto" => Ok(RawUnits::Auto),
            other => Err(input_error(format!(
                "unknown raw_units `{other}`; {UNITS_HELP}"
            ))),
        };
    }
    if (obj.is_instance_of::<PyTuple>() || obj.is_instance_of::<PyList>()) && obj.len()? == 2 {
        let offset = vector(&obj.get_item(0)?, "the offset of raw_units")?;
        let offset: [f64; 3] = offset.try_into().map_err(|o: Vec<f64>| {
            input_error(format!(
                "the offset of raw_units must have shape (3,), one offset per axis; got {} values",
                o.len()
            ))
        })?;
        let scale: f64 = obj.get_item(1)?.extract().map_err(|_| {
            input_error(format!(
                "the scale of raw_units must be a number (input units per g'); {UNITS_HELP}"
            ))
        })?;
        return Ok(RawUnits::Nominal { offset, scale });
    }
    Err(input_error(format!(
        "{UNITS_HELP}; got a value of type {}",
        obj.get_type().name()?
    )))
}

/// A plan argument for a recording: a `Plan`, a built-in name, or `"auto"`.
pub(crate) enum ChoiceArg {
    Auto,
    Plan(PlanArg),
}

impl ChoiceArg {
    pub fn extract(obj: &Bound<'_, PyAny>) -> PyResult<ChoiceArg> {
        if let Ok(s) = obj.cast::<PyString>()
            && s.to_str()?.trim().eq_ignore_ascii_case("auto")
        {
            return Ok(ChoiceArg::Auto);
        }
        PlanArg::extract(obj).map(ChoiceArg::Plan)
    }

    /// The core's choice (no Python needed, so it runs with the GIL released).
    pub fn resolve(self) -> accalib_core::Result<PlanChoice> {
        match self {
            ChoiceArg::Auto => Ok(PlanChoice::Auto),
            ChoiceArg::Plan(p) => p.resolve().map(PlanChoice::Plan),
        }
    }
}

/// One candidate static interval of a recording.
///
/// Attributes
/// ----------
/// index : int
///     1-based candidate number, in time order.
/// start_s, end_s : float
///     Start and end of the kept (trimmed) part, s.
/// samples : int
///     Samples in the kept part.
/// mean : numpy.ndarray, shape (3,), float64
///     Mean reading, input unit.
/// spread : numpy.ndarray, shape (3,), float64
///     Standard deviation per axis over the kept part, input unit.
/// kept : bool
///     Whether it is used as a static position.
/// reason : str or None
///     Why it was rejected (too short, drifting, matching no plan position), None when kept.
/// position : int or None
///     The 1-based plan position it was matched to, None before matching or when rejected.
#[pyclass(frozen, eq, module = "accalib", name = "Segment")]
#[derive(Debug, Clone, PartialEq)]
pub struct PySegment {
    inner: Segment,
}

#[pymethods]
impl PySegment {
    /// 1-based candidate number.
    #[getter]
    fn index(&self) -> usize {
        self.inner.index
    }

    /// Start of the kept part, s.
    #[getter]
    fn start_s(&self) -> f64 {
        self.inner.start_s
    }

    /// End of the kept part, s.
    #[getter]
    fn end_s(&self) -> f64 {
        self.inner.end_s
    }

    /// Samples in the kept part.
    #[getter]
    fn samples(&self) -> usize {
        self.inner.samples
    }

    /// Mean reading, shape (3,), input unit.
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.mean.map(Some))
    }

    /// Standard deviation per axis, shape (3,), input unit.
    #[getter]
    fn spread<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.spread.map(Some))
    }

    /// Whether the segment is used as a static position.
    #[getter]
    fn kept(&self) -> bool {
        self.inner.status == SegmentStatus::Kept
    }

    /// Why it was rejected, or None.
    #[getter]
    fn reason(&self) -> Option<String> {
        match &self.inner.status {
            SegmentStatus::Kept => None,
            SegmentStatus::Rejected(r) => Some(r.to_string()),
        }
    }

    /// The matched 1-based plan position, or None.
    #[getter]
    fn position(&self) -> Option<usize> {
        self.inner.position
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        let status = match (&s.status, s.position) {
            (SegmentStatus::Kept, Some(p)) => format!("kept, position={p}"),
            (SegmentStatus::Kept, None) => "kept".to_string(),
            (SegmentStatus::Rejected(r), _) => format!("rejected: {:?}", r.to_string()),
        };
        format!(
            "Segment(index={}, {:.2}-{:.2} s, samples={}, {status})",
            s.index, s.start_s, s.end_s, s.samples
        )
    }
}

/// What matching to a plan decided.
#[derive(Debug, Clone, PartialEq)]
struct MatchInfo {
    coverage: Vec<Vec<usize>>,
    offset: [f64; 3],
    g: f64,
    notes: Vec<String>,
    observations: Observations,
    factors: Option<[Option<f64>; 9]>,
}

/// What the static-interval detector saw in a recording: every candidate with why it was kept
/// or rejected (after matching, each kept one's plan position).
///
/// Attributes
/// ----------
/// segments : list of Segment
///     Every candidate interval, in time order.
/// kept : list of Segment
///     The kept ones.
/// noise_floor : float
///     The noise floor: the spread (RMS over the axes of the per-axis standard deviation) of a
///     quiet window, input unit.
/// floor_source : str
///     ``"initial rest"`` or ``"quantile"`` (no quiet initial rest: a low quantile of all
///     window spreads).
/// threshold : float
///     A window is static when its spread is at most this, input unit.
/// windows : int
///     Number of windows.
/// samples : int
///     Number of samples read.
/// duration_s : float
///     Time from the first sample to the last, s.
/// norm_trace : numpy.ndarray, shape (K, 2), float64
///     A decimated trace for plots: time (s) and the norm of the window mean (input unit).
#[pyclass(frozen, eq, module = "accalib", name = "Detection")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyDetection {
    seg: Segmentation,
}

fn wrap(segments: &[Segment]) -> Vec<PySegment> {
    segments
        .iter()
        .map(|s| PySegment { inner: s.clone() })
        .collect()
}

#[pymethods]
impl PyDetection {
    /// Every candidate interval, in time order.
    #[getter]
    fn segments(&self) -> Vec<PySegment> {
        wrap(&self.seg.segments)
    }

    /// The kept segments.
    #[getter]
    fn kept(&self) -> Vec<PySegment> {
        self.seg
            .kept()
            .map(|s| PySegment { inner: s.clone() })
            .collect()
    }

    /// The noise floor (window spread), input unit.
    #[getter]
    fn noise_floor(&self) -> f64 {
        self.seg.noise_floor
    }

    /// ``"initial rest"`` or ``"quantile"``.
    #[getter]
    fn floor_source(&self) -> &str {
        self.seg.floor_source.as_str()
    }

    /// The static threshold (window spread), input unit.
    #[getter]
    fn threshold(&self) -> f64 {
        self.seg.threshold
    }

    /// Number of windows.
    #[getter]
    fn windows(&self) -> usize {
        self.seg.windows
    }

    /// Number of samples.
    #[getter]
    fn samples(&self) -> usize {
        self.seg.samples
    }

    /// Duration, s.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.seg.duration_s
    }

    /// Time (s) and norm of the window mean (input unit), shape (K, 2).
    #[getter]
    fn norm_trace<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<[f64; 2]> = self.seg.norm_trace.iter().map(|&(t, n)| [t, n]).collect();
        array_rows(py, &rows)
    }

    /// A one-line account of what the detector saw: samples, duration, windows, noise floor and
    /// threshold, candidates kept and rejected (with the reasons).
    ///
    /// Returns
    /// -------
    /// str
    fn summary(&self) -> String {
        self.seg.summary()
    }

    /// The detection as plain Python data (the core's serialised form: ``segments`` as a list
    /// of dicts, numbers as floats and arrays).
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.seg)
    }

    /// The means of the kept segments, shape (K, 3), input unit (K kept segments, time order).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (K, 3), float64
    fn kept_means<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<[f64; 3]> = self.seg.kept().map(|s| s.mean).collect();
        array_n3(py, &rows)
    }

    fn __len__(&self) -> usize {
        self.seg.segments.len()
    }

    fn __repr__(&self) -> String {
        format!("Detection({})", self.seg.summary())
    }
}

/// What matching the kept segments to a plan decided.
///
/// Attributes
/// ----------
/// plan : Plan
///     The plan matched to; for ``plan="auto"`` the plan of the kept segments' own directions.
/// coverage : list of list of int
///     For each plan position, the candidate numbers (``Segment.index``) averaged into it.
/// offset : numpy.ndarray, shape (3,), float64
///     The offset subtracted before matching (zero for physical units), input unit.
/// g : float
///     g' in input units (the given g, or the scale of raw counts per g').
/// notes : list of str
///     What matching decided: units, averaged or unmatched segments.
/// observations : Observations
///     The per-position means the calibration uses, in the method's units (input minus
///     ``offset``; ``g`` input units per g'), with no samples attached.
/// factors : dict of str to float, or None
///     For ``plan="auto"``: the plan's guaranteed noise factors (the LP bound per unit of
///     per-axis noise) by parameter name, NaN where not identified; None for a named plan.
#[pyclass(frozen, eq, module = "accalib", name = "Matching")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyMatching {
    info: MatchInfo,
}

#[pymethods]
impl PyMatching {
    /// The plan matched to.
    #[getter]
    fn plan(&self) -> PyPlan {
        PyPlan::new(self.info.observations.plan().clone())
    }

    /// For each plan position, the candidate numbers averaged into it.
    #[getter]
    fn coverage(&self) -> Vec<Vec<usize>> {
        self.info.coverage.clone()
    }

    /// The offset subtracted before matching, shape (3,), input unit.
    #[getter]
    fn offset<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.info.offset.map(Some))
    }

    /// g' in input units.
    #[getter]
    fn g(&self) -> f64 {
        self.info.g
    }

    /// What matching decided.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.info.notes.clone()
    }

    /// For the ``auto`` plan, its guaranteed noise factors by parameter name; None otherwise.
    #[getter]
    fn factors(&self) -> Option<std::collections::BTreeMap<String, f64>> {
        let f = self.info.factors?;
        Some(
            accalib_core::Param::ALL
                .iter()
                .zip(f)
                .map(|(p, v)| (p.name().to_string(), v.unwrap_or(f64::NAN)))
                .collect(),
        )
    }

    /// The per-position means in the method's units.
    #[getter]
    fn observations(&self) -> PyObservations {
        PyObservations::new(self.info.observations.clone(), Vec::new())
    }

    fn __repr__(&self) -> String {
        format!(
            "Matching(plan={:?}, {} positions, g={})",
            self.info.observations.plan().name(),
            self.info.coverage.len(),
            self.info.g
        )
    }
}

/// The static intervals of a recording: what the detector saw (``detection``) and, after
/// matching to a plan, what matching decided (``matching``).
///
/// Returned by ``accalib.segment`` and attached to a calibration from a recording as
/// ``Calibration.segmentation``.
///
/// Attributes
/// ----------
/// detection : Detection
///     Every candidate, kept or rejected, and what the detector saw (after matching, every
///     kept segment carries its plan position).
/// matching : Matching or None
///     The plan matching; None when no plan was given.
#[pyclass(frozen, module = "accalib", name = "Segmentation")]
#[derive(Debug)]
pub struct PySegmentation {
    detection: Py<PyDetection>,
    matching: Option<Py<PyMatching>>,
}

impl PySegmentation {
    fn detected(py: Python<'_>, seg: Segmentation) -> PyResult<Self> {
        Ok(PySegmentation {
            detection: Py::new(py, PyDetection { seg })?,
            matching: None,
        })
    }

    fn from_matched(py: Python<'_>, m: Matched) -> PyResult<Self> {
        let factors = m.plan_factors.as_ref().and_then(|b| b.factors());
        Ok(PySegmentation {
            detection: Py::new(
                py,
                PyDetection {
                    seg: m.segmentation,
                },
            )?,
            matching: Some(Py::new(
                py,
                PyMatching {
                    info: MatchInfo {
                        coverage: m.coverage,
                        offset: m.offset,
                        g: m.g,
                        notes: m.notes,
                        observations: m.observations,
                        factors,
                    },
                },
            )?),
        })
    }
}

#[pymethods]
impl PySegmentation {
    /// What the detector saw.
    #[getter]
    fn detection(&self, py: Python<'_>) -> Py<PyDetection> {
        self.detection.clone_ref(py)
    }

    /// What matching decided, or None.
    #[getter]
    fn matching(&self, py: Python<'_>) -> Option<Py<PyMatching>> {
        self.matching.as_ref().map(|m| m.clone_ref(py))
    }

    /// The detector's one-line account (``detection.summary()``).
    ///
    /// Returns
    /// -------
    /// str
    fn summary(&self) -> String {
        self.detection.get().seg.summary()
    }

    /// ``{"detection": ..., "matching": ...}`` as plain Python data (matching: ``plan``,
    /// ``coverage``, ``offset``, ``g``, ``notes``; None without a plan).
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(py);
        d.set_item("detection", to_value(py, &self.detection.get().seg)?)?;
        match &self.matching {
            None => d.set_item("matching", py.None())?,
            Some(m) => {
                let i = &m.get().info;
                let md = pyo3::types::PyDict::new(py);
                md.set_item("plan", i.observations.plan().name())?;
                md.set_item("coverage", i.coverage.clone())?;
                md.set_item("offset", array_1d(py, &i.offset.map(Some)))?;
                md.set_item("g", i.g)?;
                md.set_item("notes", i.notes.clone())?;
                d.set_item("matching", md)?;
            }
        }
        Ok(d)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        let Ok(o) = other.cast::<PySegmentation>() else {
            return false;
        };
        let o = o.get();
        self.detection.get() == o.detection.get()
            && match (&self.matching, &o.matching) {
                (None, None) => true,
                (Some(a), Some(b)) => a.get() == b.get(),
                _ => false,
            }
    }

    fn __repr__(&self) -> String {
        let matched = match &self.matching {
            Some(m) => format!(
                ", matched to plan {:?} ({} positions)",
                m.get().info.observations.plan().name(),
                m.get().info.coverage.len()
            ),
            None => String::new(),
        };
        format!("Segmentation({}{matched})", self.summary())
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
    let rec = recording_arg(py, recording)?;
    let rec = rec.get();
    let intervals = intervals(options.as_deref(), sections, segments)?;
    let choice = plan
        .filter(|p| !p.is_none())
        .map(ChoiceArg::extract)
        .transpose()?;
    let source = rec.source(sensor.as_deref())?;
    let units = rec.raw_units;
    let g = g.0;
    enum Out {
        Detected(Segmentation),
        Matched(Box<Matched>),
    }
    let out = py
        .detach(|| -> accalib_core::Result<Out> {
            let (_, segs) = segmentations(&source, &intervals, &mut |_| {})?;
            let seg = segs.into_iter().next().expect("one segmentation per triad");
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
#[pyo3(signature = (recording, *, plan = None, g = GravityArg::STANDARD, iterations = None, estimator = "closed", budget = None, drop_inconsistent = false, options = None, sections = None, segments = None, sensor = None, gyro_unit = None, gyro_raw_scale = None, latitude = None, rotation_angle = None, rows = None))]
#[pyo3(
    text_signature = "(recording, *, plan='optimal18', g=9.80665, iterations=None, estimator='closed', budget=None, drop_inconsistent=False, options=None, sections=None, segments=None, sensor=None, gyro_unit=None, gyro_raw_scale=None, latitude=None, rotation_angle=None, rows=None)"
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
    let rec = recording_arg(py, recording)?;
    let rec = rec.get();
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
    let units = rec.raw_units;
    let g = g.0;
    if let Some(imu) = imu {
        // The whole IMU (docs/method.md 10.11): the accelerometer on the rows kept, then the
        // gyro in its frame.
        let samples = rec.imu_samples(sensor.as_deref(), imu.rows.as_ref())?;
        let out = py
            .detach(|| {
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
            .map_err(CoreError)?;
        let seg = PySegmentation::from_matched(py, out.accel.matched)?;
        return PyCalibration::with_segmentation(py, out.accel.calibration, seg);
    }
    let source = rec.source(sensor.as_deref())?;
    let rc = py
        .detach(|| {
            let (_, segs) = segmentations(&source, &intervals, &mut |_| {})?;
            let seg = segs.into_iter().next().expect("one segmentation per triad");
            calibrate_segmentation(seg, &choice.resolve()?, units, g, &request)
        })
        .map_err(CoreError)?;
    let seg = PySegmentation::from_matched(py, rc.matched)?;
    PyCalibration::with_segmentation(py, rc.calibration, seg)
}
