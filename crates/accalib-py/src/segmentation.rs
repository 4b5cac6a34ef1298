//! `accalib.Segmentation` (its `Detection` and `Matching`) and `accalib.Segment`
//! (docs/method.md 8): the core's static-interval detection and plan matching of a recording,
//! wrapped as typed, frozen objects. Nothing is computed here.
//!
//! Entry points: [`PySegmentation`], [`PyDetection`], [`PyMatching`], [`PySegment`].

use crate::convert::{array_1d, array_n3, array_rows, to_value};
use crate::plan::PyPlan;
use crate::simulate::PyObservations;
use accalib_core::Observations;
use accalib_core::recording::{Matched, Segment, SegmentStatus, Segmentation};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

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
    pub(crate) fn detected(py: Python<'_>, seg: Segmentation) -> PyResult<Self> {
        Ok(PySegmentation {
            detection: Py::new(py, PyDetection { seg })?,
            matching: None,
        })
    }

    pub(crate) fn from_matched(py: Python<'_>, m: Matched) -> PyResult<Self> {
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
