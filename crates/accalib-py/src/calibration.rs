//! `accalib.calibrate`, `accalib.Calibration` and `accalib.Budget`: the calibration entry
//! point over [`accalib_core::calibrate`] (means or labelled samples) and
//! [`accalib_core::recording::calibrate_recording`] (a continuous recording, through
//! [`crate::recording`]), and its result.

use crate::convert::{
    array_1d, array_3x3, check_keys, from_value, position_labels, py_to_json, rows3, to_columns,
    to_value,
};
use crate::errors::{CoreError, input_error};
use crate::plan::PlanArg;
use crate::results::{
    PyBudgetUsed, PyGuaranteed, PyInconsistentPosition, PyIterationRecord, PyNoGuarantee,
};
use crate::segmentation::PySegmentation;
use accalib_core::io::infer_plan;
use accalib_core::recording::{RawUnits, calibrate_table};
use accalib_core::{BudgetSpec, PerAxis, PriorBudget};
use accalib_core::{
    CalibrateRequest, Calibration, Estimator, IterationOptions, Observations, Plan, PlanChoice,
    Sample,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::path::PathBuf;
use std::str::FromStr;

/// The error budget a guaranteed interval assumes (docs/method.md 4.8).
///
/// Every bound is relative to g' (angles in rad). Give the entries you know; an entry left
/// out (None) is taken from the data or stated as assumed, and the calibration's ``budget``
/// says which (never a silent default). ``Budget.paper()`` is the paper's budget, every entry
/// given.
///
/// Parameters
/// ----------
/// prior_bound : float, optional
///     Bound a on every entry of the block's error matrix (|x_ij| <= a), dimensionless.
///     Left out: assumed 0.02, raised to contain the estimate.
/// bias_bound : float, optional
///     Bound b on |bias_i| / g', dimensionless. Left out: from the estimate and its interval.
/// stand_error : float, optional
///     Bound on each component of the unknown stand (orientation) error per position, rad.
///     Left out: assumed 0.02 on a stand, not used with ``plan="auto"``.
/// noise : float or sequence of 3 floats, optional
///     Bound on each accelerometer's noise of a position mean, in units of g': one value for
///     every axis, or one per axis. Left out: from the data.
/// g_error : float, optional
///     Bound on the relative error of g', |g' - g| / g'. Left out: assumed 1e-4.
#[pyclass(frozen, eq, module = "accalib", name = "Budget")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyBudget {
    inner: BudgetSpec,
}

fn budget_template() -> PyResult<serde_json::Map<String, serde_json::Value>> {
    match serde_json::to_value(BudgetSpec::default()) {
        Ok(serde_json::Value::Object(m)) => Ok(m),
        _ => Err(pyo3::exceptions::PyTypeError::new_err(
            "internal: the budget does not serialise to an object",
        )),
    }
}

/// A budget argument: None, a `Budget`, or a dict with some of its keys (a value of None
/// leaves the entry to the data).
fn budget_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<BudgetSpec>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(b) = obj.cast::<PyBudget>() {
        return Ok(Some(b.get().inner));
    }
    if obj.is_instance_of::<PyDict>() {
        let template = budget_template()?;
        let given = py_to_json(obj, "budget")?;
        let serde_json::Value::Object(given_map) = &given else {
            unreachable!("a dict converts to a JSON object")
        };
        check_keys(given_map, &template, "budget")?;
        return from_value(given, "budget").map(Some);
    }
    Err(input_error(format!(
        "budget must be None, a dict with keys prior_bound, bias_bound, stand_error, noise, g_error (any of them; the others are taken from the data), or an accalib.Budget; got a value of type {}",
        obj.get_type().name()?
    )))
}

/// A noise argument: a number, or a sequence of three.
fn noise_arg(obj: &Bound<'_, PyAny>) -> PyResult<PerAxis> {
    if let Ok(v) = obj.extract::<f64>() {
        return Ok(PerAxis::from(v));
    }
    let v = crate::convert::vector(obj, "noise")?;
    match v.as_slice() {
        [a, b, c] => Ok(PerAxis([*a, *b, *c])),
        _ => Err(input_error(format!(
            "noise must be one bound for every axis or three (axes 1, 2, 3); got {} values",
            v.len()
        ))),
    }
}

#[pymethods]
impl PyBudget {
    #[new]
    #[pyo3(signature = (*, prior_bound = None, bias_bound = None, stand_error = None, noise = None, g_error = None))]
    fn py_new(
        prior_bound: Option<f64>,
        bias_bound: Option<f64>,
        stand_error: Option<f64>,
        noise: Option<&Bound<'_, PyAny>>,
        g_error: Option<f64>,
    ) -> PyResult<PyBudget> {
        let mut b = BudgetSpec::from_data();
        if let Some(v) = prior_bound {
            b = b.prior_bound(v);
        }
        if let Some(v) = bias_bound {
            b = b.bias_bound(v);
        }
        if let Some(v) = stand_error {
            b = b.stand_error(v);
        }
        if let Some(v) = noise.filter(|n| !n.is_none()) {
            b = b.noise(noise_arg(v)?);
        }
        if let Some(v) = g_error {
            b = b.g_error(v);
        }
        Ok(PyBudget { inner: b })
    }

    /// The paper's budget, every entry given: a = b = stand_error = 2e-2, noise = 1e-5,
    /// g_error = 1e-4.
    ///
    /// Returns
    /// -------
    /// Budget
    #[staticmethod]
    fn paper() -> PyBudget {
        PyBudget {
            inner: BudgetSpec::from(PriorBudget::paper()),
        }
    }

    /// Bound a on every entry of the block's error matrix, or None (assumed, raised to the
    /// estimate).
    #[getter]
    fn prior_bound(&self) -> Option<f64> {
        self.inner.prior_bound
    }

    /// Bound b on |bias_i| / g', or None (from the estimate).
    #[getter]
    fn bias_bound(&self) -> Option<f64> {
        self.inner.bias_bound
    }

    /// Bound on each component of the stand error per position, rad, or None (assumed).
    #[getter]
    fn stand_error(&self) -> Option<f64> {
        self.inner.stand_error
    }

    /// Bound on each accelerometer's noise of a position mean, per axis (units of g'), or
    /// None (from the data).
    #[getter]
    fn noise(&self) -> Option<(f64, f64, f64)> {
        self.inner.noise.map(|n| (n.0[0], n.0[1], n.0[2]))
    }

    /// Bound on |g' - g| / g', or None (assumed).
    #[getter]
    fn g_error(&self) -> Option<f64> {
        self.inner.g_error
    }

    /// The budget as a dict (the keys ``calibrate(budget=...)`` accepts; None where left to
    /// the data).
    ///
    /// Returns
    /// -------
    /// dict of str to float, list of float or None
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }

    fn __repr__(&self) -> String {
        let b = &self.inner;
        let f = |v: Option<f64>| v.map_or("None".to_string(), |x| format!("{x:e}"));
        let noise = b.noise.map_or("None".to_string(), |n| {
            if n.0.iter().all(|v| *v == n.0[0]) {
                format!("{:e}", n.0[0])
            } else {
                format!("({:e}, {:e}, {:e})", n.0[0], n.0[1], n.0[2])
            }
        });
        format!(
            "Budget(prior_bound={}, bias_bound={}, stand_error={}, noise={noise}, g_error={})",
            f(b.prior_bound),
            f(b.bias_bound),
            f(b.stand_error),
            f(b.g_error)
        )
    }
}

/// The result of a calibration (immutable): the run-time model, the parameters, the
/// iteration trace, residuals and, with a budget, guaranteed intervals.
///
/// Not-identified parameters (the skew angles of a six-position plan) are NaN in the arrays
/// and ``None`` in the calibration file; ``identified`` names what was estimated.
///
/// Attributes
/// ----------
/// bias : numpy.ndarray, shape (3,), float64
///     Biases, in the reading unit (the unit of ``g``).
/// scale_error : numpy.ndarray, shape (3,), float64
///     Scale errors k_i, relative to g' (dimensionless).
/// skew_rad : numpy.ndarray, shape (3,), float64
///     Skew angles phi_12, phi_13, phi_23 in rad (positive when the axes are splayed beyond
///     90°); NaN where the plan does not identify them.
/// matrix : numpy.ndarray, shape (3, 3), float64
///     The symmetric matrix I + Z; the correction is ``f = inv(matrix) @ (a - bias)``.
/// identified : list of str
///     Names of the estimated parameters.
/// verdict : str
///     One line: what is guaranteed under which budget, or why nothing is.
/// budget : BudgetUsed or None
///     The budget used, when one was asked for: ``prior_bound``, ``bias_bound``,
///     ``stand_error``, ``g_error`` (each a ``BudgetEntry`` with ``value`` and ``source``:
///     ``given``, ``from-data``, ``assumed``, ``raised`` or ``not-used``), ``noise`` per axis
///     and ``noise_source``; ``to_dict()`` has every detail (the data's own figures).
/// guaranteed : Guaranteed or None
///     Guaranteed half-widths (``bias``, ``scale_error``, ``skew_rad`` arrays, NaN where not
///     identified; ``kind``, ``statement``, ``contraction``, ``per_iteration`` of shape
///     (iterations, 9)) when the budget supports them, else None.
/// no_guarantee : NoGuarantee or None
///     Why there is no guarantee (``reason``, ``message``, ``details``), when a budget was
///     asked for and the data contradict it or the bound is vacuous; else None.
/// residuals : dict of str to numpy.ndarray
///     Per-position columns, each of shape (N,): ``position`` (int64), ``norm_error_before``,
///     ``norm_error_after``, ``fit_residual`` (relative to g') and ``bound`` (NaN without a
///     budget).
/// iterations : int
///     Number of iterations done.
/// trace : list of IterationRecord
///     One record per iteration: ``iteration``, ``update``, ``z_rms`` and the estimate after
///     it (``bias``, ``scale_error``, ``skew_rad``, ``matrix``).
/// stop : str
///     ``"converged"``, ``"fixed-count"`` or ``"max-iterations"``.
/// converged : bool
///     False only when the maximum number of iterations was reached.
/// inconsistent_positions : list of InconsistentPosition
///     Positions the consistency check rejected: ``position``, ``residual``, ``bound``,
///     ``dropped``.
/// estimator : str
///     The estimator of the reported values (``"regularised-least-squares"``,
///     ``"weighted-least-squares"``, ``"closed"``, ``"least-squares"`` or ``"minimax"``).
/// plan : str
///     The plan's name.
/// g : float
///     g', the local gravity in the reading unit (for a recording in raw units, the input
///     units per g').
/// segmentation : Segmentation or None
///     For a calibration from a recording (``calibrate_recording``):
///     the static intervals found and their plan positions. None otherwise. It is not part of
///     the calibration file: ``save``, ``to_json``, pickling and ``==`` concern the calibration
///     only.
#[pyclass(frozen, eq, module = "accalib", name = "Calibration")]
#[derive(Debug)]
pub struct PyCalibration {
    inner: Calibration,
    segmentation: Option<Py<PySegmentation>>,
    holdout: Option<accalib_core::recording::HoldoutScore>,
    /// The notes of an import ([`accalib_core::io::export::Imported::notes`]).
    import_notes: Vec<String>,
}

impl PyCalibration {
    /// An imported calibration with the import's notes.
    pub(crate) fn imported(inner: Calibration, notes: Vec<String>) -> Self {
        PyCalibration {
            import_notes: notes,
            ..PyCalibration::new(inner)
        }
    }

    pub(crate) fn new(inner: Calibration) -> Self {
        PyCalibration {
            inner,
            segmentation: None,
            holdout: None,
            import_notes: Vec::new(),
        }
    }

    /// A calibration from a recording, with its segmentation.
    pub(crate) fn with_segmentation(
        py: Python<'_>,
        inner: Calibration,
        seg: PySegmentation,
    ) -> PyResult<Self> {
        Ok(PyCalibration {
            inner,
            segmentation: Some(Py::new(py, seg)?),
            holdout: None,
            import_notes: Vec::new(),
        })
    }

    /// The same calibration with its hold-out score (docs/method.md 8.2).
    pub(crate) fn with_holdout(
        mut self,
        score: Option<accalib_core::recording::HoldoutScore>,
    ) -> PyResult<Self> {
        self.holdout = score;
        Ok(self)
    }
}

/// Two calibrations are equal when their calibration files are (the segmentation of a
/// recording is how the calibration was obtained, not part of it).
impl PartialEq for PyCalibration {
    fn eq(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}

#[pymethods]
impl PyCalibration {
    /// Biases, shape (3,), in the reading unit.
    #[getter]
    fn bias<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let b = self.inner.parameters.bias.map(Some);
        array_1d(py, &b)
    }

    /// Scale errors, shape (3,), relative to g'.
    #[getter]
    fn scale_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let k = self.inner.parameters.scale_error.map(Some);
        array_1d(py, &k)
    }

    /// Skew angles phi_12, phi_13, phi_23, shape (3,), rad; NaN where not identified.
    #[getter]
    fn skew_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.parameters.skew_rad)
    }

    /// The symmetric matrix I + Z, shape (3, 3).
    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array_3x3(py, &self.inner.model.matrix())
    }

    /// Names of the estimated parameters, in parameter order.
    #[getter]
    fn identified(&self) -> Vec<&'static str> {
        accalib_core::Param::ALL
            .iter()
            .filter(|p| self.inner.identified[p.index()])
            .map(|p| p.name())
            .collect()
    }

    /// Guaranteed half-widths when the budget supports them, else None.
    #[getter]
    fn guaranteed(&self) -> Option<PyGuaranteed> {
        self.inner
            .guaranteed
            .clone()
            .map(|inner| PyGuaranteed { inner })
    }

    /// The budget used, every entry with its value and source; None without a budget.
    #[getter]
    fn budget(&self) -> Option<PyBudgetUsed> {
        self.inner
            .budget
            .clone()
            .map(|inner| PyBudgetUsed { inner })
    }

    /// Why there is no guarantee (reason and message); None when there is one or no budget
    /// was asked for.
    #[getter]
    fn no_guarantee(&self) -> Option<PyNoGuarantee> {
        self.inner
            .no_guarantee
            .clone()
            .map(|inner| PyNoGuarantee { inner })
    }

    /// The one-line verdict: guaranteed under which budget, or why not.
    #[getter]
    fn verdict(&self) -> String {
        self.inner.verdict()
    }

    /// Per-position residual columns, each of shape (N,).
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        to_columns(py, &self.inner.residuals)
    }

    /// Number of iterations done.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations.len()
    }

    /// The iteration trace, one record per iteration.
    #[getter]
    fn trace(&self) -> Vec<PyIterationRecord> {
        self.inner
            .iterations
            .iter()
            .map(|r| PyIterationRecord { inner: r.clone() })
            .collect()
    }

    /// Why the iteration stopped.
    #[getter]
    fn stop<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner.stop)
    }

    /// Whether the iteration converged (or ran the fixed number asked for).
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged()
    }

    /// Positions the consistency check rejected.
    #[getter]
    fn inconsistent_positions(&self) -> Vec<PyInconsistentPosition> {
        self.inner
            .inconsistent_positions
            .iter()
            .map(|p| PyInconsistentPosition { inner: p.clone() })
            .collect()
    }

    /// The estimator used.
    #[getter]
    fn estimator(&self) -> &'static str {
        self.inner.estimator.as_str()
    }

    /// The plan's name.
    #[getter]
    fn plan(&self) -> &str {
        &self.inner.plan
    }

    /// g', the local gravity in the reading unit.
    #[getter]
    fn g(&self) -> f64 {
        self.inner.g
    }

    /// What the regularised (default) point estimate found (docs/method.md 4.14): a dict with
    /// ``model_error_rms`` (the model error the poses share beyond their own noise, g') and
    /// ``held`` (the cross terms the poses barely determine, held towards the prior's centre:
    /// a list of dicts with ``parameter``, ``kept`` (the fraction of the least-squares estimate
    /// kept), ``t`` (that estimate in standard errors) and ``standard_error`` (its RMS effect on
    /// unseen poses, g')). None for the other estimators.
    #[getter]
    fn point_estimate<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(pe) = &self.inner.point_estimate else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("model_error_rms", pe.model_error_variance.max(0.0).sqrt())?;
        let held = pyo3::types::PyList::empty(py);
        for s in &pe.shrunk {
            let e = PyDict::new(py);
            e.set_item("parameter", &s.parameter)?;
            e.set_item("kept", s.kept)?;
            e.set_item("t", s.t)?;
            e.set_item("standard_error", s.standard_error)?;
            held.append(e)?;
        }
        d.set_item("held", held)?;
        Ok(Some(d))
    }

    /// The rotation of the block's frame against the stand, when the vector measurement
    /// identified it (a precise stand; docs/method.md 4.12): a dict with ``rotation_vector``
    /// (3,) (axis times angle, rad), ``matrix`` (3, 3) and ``half_width_rad`` (the guaranteed
    /// bound on its error angle, or None). None on a rough stand.
    #[getter]
    fn mounting_rotation<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(m) = &self.inner.mounting_rotation else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item(
            "rotation_vector",
            array_1d(py, &m.rotation_vector.map(Some)),
        )?;
        d.set_item("matrix", array_3x3(py, &m.matrix))?;
        d.set_item("half_width_rad", m.half_width_rad)?;
        Ok(Some(d))
    }

    /// Which measurements carried each identified parameter: ``"norm"``, ``"vector"`` or
    /// ``"norm+vector"``, by parameter name (docs/method.md 4.12).
    #[getter]
    fn carried_by(&self) -> std::collections::BTreeMap<&'static str, &'static str> {
        accalib_core::Param::ALL
            .iter()
            .filter_map(|p| Some((p.name(), self.inner.carried_by[p.index()]?.as_str())))
            .collect()
    }

    /// The gyro triad's calibration (``GyroCalibration``), or None when the recording had no
    /// gyro or it was not asked for.
    #[getter]
    fn gyro(&self) -> Option<crate::gyro::PyGyroCalibration> {
        self.inner
            .gyro
            .clone()
            .map(|inner| crate::gyro::PyGyroCalibration { inner })
    }

    /// The segmentation of the recording this calibration came from, or None.
    #[getter]
    fn segmentation(&self, py: Python<'_>) -> Option<Py<PySegmentation>> {
        self.segmentation.as_ref().map(|s| s.clone_ref(py))
    }

    /// The hold-out score when the calibration was scored on a recording it did not see
    /// (``calibrate_recording(..., holdout=...)``): a dict with ``recording``, ``sensor``,
    /// ``windows``, ``rms`` and ``worst`` (|c|/g' - 1 over its static windows, in units of g'),
    /// ``residuals`` (start s, end s, residual per window) and ``description``; else None.
    #[getter]
    fn holdout<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.holdout
            .as_ref()
            .map(|h| crate::recording::holdout_dict(py, h))
            .transpose()
    }

    /// Correct raw readings: ``f = inv(matrix) @ (a - bias)`` for every row, computed in Rust
    /// with the GIL released.
    ///
    /// Parameters
    /// ----------
    /// raw : array_like, shape (3,) or (M, 3)
    ///     One reading, or M readings, in the unit of ``bias``; any M (including 0), any float
    ///     or int dtype, any memory layout. NaN propagates to its row.
    ///
    /// gyro : array_like, shape (M, 3), optional
    ///     The raw gyro readings of the same rows (a calibration with ``gyro``): then both
    ///     triads are corrected.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (3,) or (M, 3), float64
    ///     The specific force in the same unit and the same shape, in the block frame closest
    ///     to the sensitive axes. With ``gyro``: the tuple ``(f, w)``, ``w`` (M, 3) the angular
    ///     rate in rad/s in the same frame.
    #[pyo3(signature = (raw, gyro = None))]
    fn apply<'py>(
        &self,
        py: Python<'py>,
        raw: &Bound<'py, PyAny>,
        gyro: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Some(graw) = gyro.filter(|g| !g.is_none()) {
            // Both triads, row by row: (f, ω), ω in rad/s in the accelerometer's frame.
            let Some(gc) = &self.inner.gyro else {
                return Err(input_error(
                    "this calibration has no gyro: calibrate a recording with a gyro triad (calibrate_recording(..., gyro_unit=...)) to correct gyro readings",
                ));
            };
            let mut rows = rows3(raw, "raw")?;
            let grows = rows3(graw, "gyro")?;
            if grows.len() != rows.len() {
                return Err(input_error(format!(
                    "gyro has {} rows but raw has {}; give one gyro reading per accelerometer reading",
                    grows.len(),
                    rows.len()
                )));
            }
            let model = self.inner.model;
            let m = rows.len();
            model.correct_in_place(&mut rows);
            let w = crate::gyro::correct_gyro(py, gc, grows, Some(rows.clone()))?;
            let f = Array2::from_shape_vec((m, 3), rows.into_flattened())
                .expect("M × 3 elements (invariant)")
                .into_pyarray(py);
            return Ok(PyTuple::new(py, [f.into_any(), w.into_any()])?.into_any());
        }
        let model = self.inner.model;
        let ndim = numpy::PyUntypedArrayMethods::ndim;
        let one = match raw.cast::<numpy::PyUntypedArray>() {
            Ok(a) => ndim(a) == 1,
            Err(_) => {
                // A plain sequence: one reading when its first item is a number.
                !raw.is_instance_of::<pyo3::types::PyString>()
                    && raw.get_item(0).is_ok_and(|x| x.extract::<f64>().is_ok())
            }
        };
        if one {
            let v = crate::convert::vector(raw, "raw")?;
            let r: [f64; 3] = v.as_slice().try_into().map_err(|_| {
                input_error(format!(
                    "raw must have shape (3,) (one reading) or (M, 3) (M readings); got shape ({},)",
                    v.len()
                ))
            })?;
            let mut rows = [r];
            model.correct_in_place(&mut rows);
            return Ok(rows[0].to_vec().into_pyarray(py).into_any());
        }
        let mut rows = rows3(raw, "raw")?;
        let m = rows.len();
        let flat = py.detach(move || {
            model.correct_in_place(&mut rows);
            rows.into_flattened()
        });
        let arr = Array2::from_shape_vec((m, 3), flat).expect("M × 3 elements (invariant)");
        Ok(arr.into_pyarray(py).into_any())
    }

    /// The calibration exported to a format where calibrations are used, as text (the file
    /// ``accalib export --to FORMAT`` writes; see ``crates/accalib-py/src/export.rs``).
    ///
    /// Parameters
    /// ----------
    /// format : str
    ///     ``"imucal"``, ``"c-header"``, ``"rust"``, ``"px4"``, ``"ardupilot"``,
    ///     ``"openvins"`` or ``"ros-imu-calib"``.
    /// unit : str, optional
    ///     The unit of the readings (``"m/s^2"``, ``"g"``, ``"mg"``, ``"counts"``); default
    ///     inferred from ``g``.
    /// output_unit : str, optional
    ///     ``c-header`` and ``rust``: the unit of the corrected readings (default the
    ///     readings' unit).
    /// gravity : float, optional
    ///     The local gravity in m/s² (the physical value of g' for readings in counts).
    /// name : str, optional
    ///     ``c-header`` and ``rust``: the identifier prefix (default ``"accel"``).
    /// gyro_unit : str, optional
    ///     ``imucal``: the unit of the identity gyro section (``"deg/s"`` or ``"rad/s"``).
    ///
    /// Returns
    /// -------
    /// str
    ///     The file's text. Its comments (imucal: the ``comment`` field) say what the file
    ///     cannot hold, the per-axis worst-case error of ``px4``/``ardupilot`` and, with a
    ///     guarantee, the guaranteed bound on the error of the exported correction.
    ///
    /// Raises
    /// ------
    /// InputError
    ///     An unknown format or unit, an option the format does not take, or a calibration the
    ///     format cannot hold (``variant`` ``"NotRepresentable"``: ArduPilot's ranges, raw
    ///     counts for a format that reads m/s²).
    #[pyo3(signature = (format, *, unit = None, output_unit = None, gravity = None, name = None, gyro_unit = None))]
    #[allow(clippy::too_many_arguments)]
    fn export(
        &self,
        py: Python<'_>,
        format: &str,
        unit: Option<&str>,
        output_unit: Option<&str>,
        gravity: Option<f64>,
        name: Option<String>,
        gyro_unit: Option<&str>,
    ) -> PyResult<String> {
        crate::export::export_text(
            py,
            &self.inner,
            format,
            unit,
            output_unit,
            gravity,
            name,
            gyro_unit,
        )
    }

    /// The calibration file (``accalib.calibration/1``, the CLI's format) as JSON text.
    ///
    /// Returns
    /// -------
    /// str
    fn to_json(&self, py: Python<'_>) -> String {
        py.detach(|| self.inner.to_json())
    }

    /// Read a calibration from the JSON text of a calibration file.
    ///
    /// Parameters
    /// ----------
    /// text : str
    ///
    /// Returns
    /// -------
    /// Calibration
    ///
    /// Raises
    /// ------
    /// InputError
    ///     When the text is not a valid calibration file.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<PyCalibration> {
        let text = text.to_string();
        let inner = py
            .detach(|| Calibration::from_json(&text, "<string>"))
            .map_err(CoreError)?;
        Ok(PyCalibration::new(inner))
    }

    /// Write the calibration file (whole or not at all).
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    /// force : bool, optional
    ///     Replace the file even when it is read-only (default False: a read-only file is
    ///     refused with a ``FilePermissionError``).
    #[pyo3(signature = (path, *, force = false))]
    fn save(&self, py: Python<'_>, path: PathBuf, force: bool) -> PyResult<()> {
        let guard = accalib_core::io::OutputGuard::default().force(force);
        py.detach(|| self.inner.save_guarded(&path, &guard))
            .map_err(CoreError)?;
        Ok(())
    }

    /// What an import could not carry over (the rotation of the peer's frame, a missing bias,
    /// a gyro section left out); empty for a calibration that was not imported.
    #[getter]
    fn import_notes(&self) -> Vec<String> {
        self.import_notes.clone()
    }

    /// Read a calibration file written by ``save`` or by the CLI.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///
    /// Returns
    /// -------
    /// Calibration
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyCalibration> {
        let inner = py.detach(|| Calibration::load(&path)).map_err(CoreError)?;
        Ok(PyCalibration::new(inner))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let from_json = py.get_type::<PyCalibration>().getattr("from_json")?;
        PyTuple::new(
            py,
            [from_json, PyTuple::new(py, [self.to_json(py)])?.into_any()],
        )
    }

    /// One line: plan, estimator, iterations and the verdict.
    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "<Calibration plan={:?} estimator={:?} iterations={}{}: {}>",
            c.plan,
            c.estimator.as_str(),
            c.iterations.len(),
            if c.converged() {
                ""
            } else {
                " (not converged)"
            },
            c.verdict()
        )
    }

    /// The report, as ``accalib calibrate`` prints it (the verdict, the parameters with
    /// their guaranteed intervals, the budget, the residuals, the iteration trace, the gyro):
    /// one rendering of [`accalib_report::calibration_report`].
    fn __str__(&self) -> String {
        self.report().to_text()
    }

    /// The same report as HTML for notebooks, with the report picture (the SVG of
    /// `accalib report`, [`accalib_report::render_svg`]) folded under it.
    fn _repr_html_(&self) -> String {
        let c = &self.inner;
        let picture = match accalib_report::render_svg(c, &format!("plan {}", c.plan)) {
            Ok(svg) => format!(
                "<details><summary>report picture</summary><div style=\"max-width:100%;overflow:auto\">{svg}</div></details>"
            ),
            Err(e) => format!("<p>(no picture: {})</p>", accalib_report::escape(&e.0)),
        };
        let html = self.report().to_html();
        match html.strip_suffix("</div>") {
            Some(body) => format!("{body}{picture}</div>"),
            None => format!("{html}{picture}"),
        }
    }
}

impl PyCalibration {
    /// The report of this calibration (the one `accalib calibrate` prints; the observations
    /// and the request are not kept, so the samples per position are not shown).
    fn report(&self) -> accalib_report::Report {
        accalib_report::calibration_report(&self.inner, &accalib_report::ReportContext::default())
    }
}

/// Samples from per-position means: position s + 1 for row s.
fn mean_samples(readings: &[[f64; 3]], directions: Option<&[[f64; 3]]>) -> Vec<Sample> {
    readings
        .iter()
        .enumerate()
        .map(|(s, r)| Sample {
            position: s + 1,
            reading: *r,
            direction: directions.map(|d| d[s]),
        })
        .collect()
}

/// The observations the arguments describe: the one place that picks the core constructor.
fn observations(
    plan: Option<Plan>,
    readings: &[[f64; 3]],
    positions: Option<&[usize]>,
    directions: Option<&[[f64; 3]]>,
    g: f64,
) -> accalib_core::Result<Observations> {
    match positions {
        None => {
            let plan = match plan {
                Some(p) => p,
                None => infer_plan(&mean_samples(readings, directions))?,
            };
            let obs = Observations::from_means(&plan, readings, g)?;
            match directions {
                Some(d) => obs.with_directions(d),
                None => Ok(obs),
            }
        }
        Some(labels) => {
            let per_sample = directions.filter(|d| d.len() == readings.len());
            let samples: Vec<Sample> = readings
                .iter()
                .zip(labels)
                .enumerate()
                .map(|(i, (r, &p))| Sample {
                    position: p,
                    reading: *r,
                    direction: per_sample.map(|d| d[i]),
                })
                .collect();
            let plan = match plan {
                Some(p) => p,
                None => infer_plan(&samples)?,
            };
            let obs = Observations::from_samples(&plan, &samples, g)?;
            match (directions, per_sample) {
                (Some(d), None) => obs.with_directions(d),
                _ => Ok(obs),
            }
        }
    }
}

/// Calibrate an accelerometer triad (the iterated procedure, optionally with guaranteed
/// intervals and the consistency check) from per-position means or labelled samples. For a
/// whole continuous recording use ``calibrate_recording``.
///
/// Parameters
/// ----------
/// readings : array_like, shape (N, 3) or (M, 3)
///     Without ``positions``: one mean reading per plan position, in plan order. With
///     ``positions``: raw samples, one row each. Any unit, as long as ``g`` is in the same
///     unit.
/// plan : Plan or str, optional
///     The plan run on the stand (a ``Plan`` or a built-in name). None infers it from the
///     number of positions (18: optimal18, 6: six) or, with ``directions``, builds a user plan
///     of the measured directions. ``"auto"`` calibrates a table without directions
///     (pre-averaged poses, one row each, or labelled samples with ``positions``) by the norm
///     relation with the data's own directions, as ``accalib calibrate TABLE --plan auto``;
///     what it noted (for instance that only means are given, so the noise comes from the
///     model error the poses show) is in ``segmentation.matching.notes``.
/// directions : array_like, shape (N, 3) or (M, 3), optional
///     Measured unit directions of the specific force (stand coordinates, pointing up): one
///     per position, or with ``positions`` one per sample. None uses the plan's nominal ones.
/// positions : array_like of int, shape (M,), optional
///     The 1-based plan position of every sample row of ``readings``.
/// g : float, optional
///     g', the local gravity in the readings' unit (default 9.80665, standard gravity in
///     m/s²; pass 1 for readings in g).
/// iterations : int, optional
///     None iterates to convergence (at least 3, at most 100 iterations); an int runs exactly
///     that many (2 is the paper's procedure).
/// estimator : str, optional
///     ``"regularised-least-squares"`` (default: least squares with the cross terms the poses
///     barely determine held at the prior's centre; the most accurate on unseen poses),
///     ``"weighted-least-squares"`` (each pose weighed by its own noise too), ``"closed"``
///     (the paper's closed form; least squares for plans without one), ``"least-squares"``
///     or ``"minimax"``. The guaranteed intervals do not depend on it.
/// budget : dict or Budget, optional
///     The error budget (keys ``prior_bound``, ``bias_bound``, ``stand_error``, ``noise`` (a
///     number or three, per axis), ``g_error``). Omitted keys are taken from the data or
///     stated as assumed (``Budget`` documents which); ``{}`` takes everything from the data.
///     With it the result carries the resolved budget, guaranteed intervals or the reason
///     there are none, and the consistency check.
/// drop_inconsistent : bool, optional
///     Re-calibrate without the positions the consistency check rejects (needs a budget).
///
/// Returns
/// -------
/// Calibration
///
/// Raises
/// ------
/// InputError
///     For a wrong shape, NaN, mismatched lengths, an unknown plan or estimator name, a unit
///     mix-up between the readings and ``g``, a recording given here, or another invalid
///     option.
/// IdentifiabilityError
///     When the plan or the directions cannot determine a parameter.
/// ConvergenceError
///     When the iteration diverges.
/// SolverError
///     When a linear program (minimax estimator, bounds) is not solved.
#[pyfunction]
#[pyo3(signature = (readings, *, plan = None, directions = None, positions = None, g = crate::convert::GravityArg::STANDARD, iterations = None, estimator = "regularised-least-squares", budget = None, drop_inconsistent = false))]
#[pyo3(
    text_signature = "(readings, *, plan=None, directions=None, positions=None, g=9.80665, iterations=None, estimator='regularised-least-squares', budget=None, drop_inconsistent=False)"
)]
#[allow(clippy::too_many_arguments)]
pub fn calibrate(
    py: Python<'_>,
    readings: &Bound<'_, PyAny>,
    plan: Option<&Bound<'_, PyAny>>,
    directions: Option<&Bound<'_, PyAny>>,
    positions: Option<&Bound<'_, PyAny>>,
    g: crate::convert::GravityArg,
    iterations: Option<i64>,
    estimator: &str,
    budget: Option<&Bound<'_, PyAny>>,
    drop_inconsistent: bool,
) -> PyResult<PyCalibration> {
    let g = g.0;
    if readings.is_instance_of::<crate::read::PyRecording>() {
        return Err(input_error(
            "readings is a Recording; calibrate a whole recording with accalib.calibrate_recording(recording, plan=...)",
        ));
    }
    if readings.is_none() {
        return Err(input_error(
            "readings is None; expected an array of shape (N, 3) (one mean per plan position, or samples with positions=); for a whole recording use accalib.calibrate_recording",
        ));
    }
    let readings = rows3(readings, "readings")?;
    if readings.is_empty() {
        return Err(input_error(
            "readings is empty (shape (0, 3)); give one mean reading per plan position, or raw samples with their positions",
        ));
    }
    let labels = match positions.filter(|p| !p.is_none()) {
        None => None,
        Some(p) => {
            let labels = position_labels(p)?;
            if labels.len() != readings.len() {
                return Err(input_error(format!(
                    "positions has {} labels but readings has {} rows; give one position label per reading row",
                    labels.len(),
                    readings.len()
                )));
            }
            Some(labels)
        }
    };
    let directions = match directions.filter(|d| !d.is_none()) {
        None => None,
        Some(d) => Some(rows3(d, "directions")?),
    };
    let plan = match plan.filter(|p| !p.is_none()) {
        None => None,
        Some(p) => match crate::args::ChoiceArg::extract(p)? {
            crate::args::ChoiceArg::Plan(p) => Some(p),
            crate::args::ChoiceArg::Auto => {
                if directions.is_some() {
                    return Err(input_error(
                        "plan='auto' takes each pose's direction from its own reading (the norm relation); drop directions=, or give the plan the directions belong to",
                    ));
                }
                let request = request(iterations, estimator, budget, drop_inconsistent)?;
                return calibrate_auto_table(py, &readings, labels.as_deref(), g, &request);
            }
        },
    };
    if let Some(d) = &directions {
        if labels.is_none() && d.len() != readings.len() {
            return Err(input_error(format!(
                "directions has {} rows but readings has {}; give one measured direction per position, in the same order as the readings",
                d.len(),
                readings.len()
            )));
        }
        // Guard for plan inference over labelled samples: labels beyond the sample count
        // cannot all have samples, and inferring would size a table by the largest label.
        if let (None, Some(l)) = (&plan, &labels) {
            let max = l.iter().copied().max().unwrap_or(0);
            if d.len() == readings.len() && max > readings.len() {
                return Err(input_error(format!(
                    "positions go up to {max} but there are only {} samples, so some positions have none; number the positions 1 to N without gaps, or pass the plan",
                    readings.len()
                )));
            }
        }
    }
    let request = request(iterations, estimator, budget, drop_inconsistent)?;
    let inner = py
        .detach(|| -> accalib_core::Result<Calibration> {
            let inferred = plan.is_none() && directions.is_none();
            let plan = plan.map(PlanArg::resolve).transpose()?;
            let obs = observations(plan, &readings, labels.as_deref(), directions.as_deref(), g)
                .map_err(|e| match e {
                    // A table without directions that fits no plan: the auto plan fits it.
                    accalib_core::Error::InvalidPlan(why) if inferred => {
                        accalib_core::Error::InvalidPlan(format!(
                            "{why}; or plan='auto' to take the poses' directions from the data (the norm relation)"
                        ))
                    }
                    other => other,
                })?;
            accalib_core::calibrate(&obs, &request)
        })
        .map_err(CoreError)?;
    Ok(PyCalibration::new(inner))
}

/// `calibrate(readings, plan="auto")`: a table of pre-averaged poses (one row each) or of
/// labelled samples (`positions`), calibrated by the core's [`calibrate_table`] with the data's
/// own directions (docs/method.md 8.3); what the core noted (only means given, units) is in
/// `segmentation.matching.notes`.
fn calibrate_auto_table(
    py: Python<'_>,
    readings: &[[f64; 3]],
    labels: Option<&[usize]>,
    g: f64,
    request: &CalibrateRequest,
) -> PyResult<PyCalibration> {
    let samples: Vec<Sample> = readings
        .iter()
        .enumerate()
        .map(|(i, r)| Sample {
            position: labels.map_or(i + 1, |l| l[i]),
            reading: *r,
            direction: None,
        })
        .collect();
    let table = py
        .detach(|| {
            calibrate_table(
                &samples,
                Some(&PlanChoice::Auto),
                RawUnits::Physical,
                g,
                request,
            )
        })
        .map_err(CoreError)?;
    match table.matched {
        Some(mut matched) => {
            // The table's notes include the matching's.
            matched.notes = table.notes;
            let seg = PySegmentation::from_matched(py, matched)?;
            PyCalibration::with_segmentation(py, table.calibration, seg)
        }
        None => Ok(PyCalibration::new(table.calibration)),
    }
}

/// The estimator, iteration and budget options of a calibration.
pub(crate) fn request(
    iterations: Option<i64>,
    estimator: &str,
    budget: Option<&Bound<'_, PyAny>>,
    drop_inconsistent: bool,
) -> PyResult<CalibrateRequest> {
    let mut options = match iterations {
        None => IterationOptions::default(),
        Some(n) if n < 0 => {
            return Err(input_error(format!(
                "iterations must be a positive number of iterations (2 is the paper's procedure) or None to iterate to convergence; got {n}"
            )));
        }
        Some(n) => IterationOptions::fixed_iterations(n as usize),
    };
    options.estimator = Estimator::from_str(estimator).map_err(CoreError)?;
    Ok(CalibrateRequest::default()
        .options(options)
        .budget(budget_arg(budget)?)
        .drop_inconsistent(drop_inconsistent))
}
