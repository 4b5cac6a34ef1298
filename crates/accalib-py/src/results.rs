//! Typed results of a calibration and of the plan bounds (issue 13): `accalib.Guaranteed`,
//! `accalib.IterationRecord`, `accalib.NoGuarantee`, `accalib.BudgetEntry`,
//! `accalib.BudgetUsed`, `accalib.InconsistentPosition`, `accalib.PlanBounds` and
//! `accalib.Truth`. Each wraps the core's value
//! (docs/method.md 4.1, 4.8, 4.9, 5.2), is immutable, documents its attributes, has a short
//! `repr`, `to_dict()` (the core's serialised form, arrays as numpy) and `==`.
//!
//! Entry points: the classes below and their `new` constructors, used by `calibration`, `bound`
//! and `simulate`.

use crate::convert::{array_1d, array_3x3, array_n3, to_value};
use accalib_core::{
    Budget, BudgetEntry, Guaranteed, InconsistentPosition, IterationRecord, NoiseEntry,
    PARAM_COUNT, Param, PlanBounds, Refusal,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A bound in a repr: four significant digits, rounded up (`accalib_report::number`).
pub(crate) fn compact_bound(v: f64) -> String {
    use accalib_report::number::{Notation, Rounding, format};
    format(v, Notation::Compact, 3, Rounding::Up)
}

/// An estimate in a repr: four significant digits, to the nearest.
pub(crate) fn compact_estimate(v: f64) -> String {
    use accalib_report::number::{Notation, Rounding, format};
    format(v, Notation::Compact, 3, Rounding::Nearest)
}

/// Rows of 9 optional values as a (K, 9) float64 array, NaN for None.
fn rows9<'py>(py: Python<'py>, rows: &[[Option<f64>; PARAM_COUNT]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = rows
        .iter()
        .flatten()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect();
    Array2::from_shape_vec((rows.len(), PARAM_COUNT), flat)
        .expect("K × 9 elements (invariant)")
        .into_pyarray(py)
}

/// The `source` tag (and any other fields) of a serialised entry, as a string.
fn tag(value: &impl serde::Serialize, key: &str) -> String {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.get(key).and_then(|s| s.as_str().map(str::to_string)))
        .unwrap_or_default()
}

/// Guaranteed half-widths of the intervals around the reported parameters (docs/method.md 4.9).
///
/// Every true parameter lies within its guaranteed interval (``intervals``) when the budget
/// (``Calibration.budget``) holds; ``statement`` says exactly what is assumed. The intervals
/// are the data's and the budget's, computed with the bounding estimator
/// (``bounding_estimator``) at the reported estimate; they need not be centred on the
/// estimate, and the half-widths are the largest distances from the estimate to their ends.
///
/// Attributes
/// ----------
/// intervals : numpy.ndarray, shape (9, 2), float64
///     [lo, hi] of each true parameter in parameter order (biases in the reading unit, scale
///     errors, skew angles in rad); NaN where not identified.
/// bounding_estimator : str
///     ``"closed"`` or ``"minimax"``: the estimator whose bound this is.
/// bias : numpy.ndarray, shape (3,), float64
///     Half-widths of the biases around the reported biases, reading unit; NaN where not
///     identified.
/// scale_error : numpy.ndarray, shape (3,), float64
///     Half-widths of the scale errors (against the physical scale, so the error of g'
///     is included), dimensionless.
/// skew_rad : numpy.ndarray, shape (3,), float64
///     Half-widths of the skew angles, rad; NaN where not identified.
/// kind : str
///     How they were obtained: ``"a-posteriori"`` (the residual equation at the estimate) or
///     ``"a-priori"`` (the budget alone; read from old files only).
/// statement : str
///     What exactly is guaranteed.
/// contraction : float
///     The bound on the spectral radius of the direction-error matrix (the noise part is
///     amplified by 1 / (1 - contraction)).
/// per_iteration : numpy.ndarray, shape (K, 9), float64
///     The half-width of each iteration's estimate, first to last, in parameter order (bias
///     in units of g'); NaN where not identified.
#[pyclass(frozen, eq, module = "accalib", name = "Guaranteed")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyGuaranteed {
    pub(crate) inner: Guaranteed,
}

#[pymethods]
impl PyGuaranteed {
    /// The guaranteed intervals [lo, hi], shape (9, 2), parameter order (biases in the reading
    /// unit); NaN where not identified.
    #[getter]
    fn intervals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let iv = &self.inner.intervals;
        Array2::from_shape_fn((PARAM_COUNT, 2), |(j, e)| {
            iv.get(j).map_or(f64::NAN, |v| v[e])
        })
        .into_pyarray(py)
    }
    /// ``"closed"`` or ``"minimax"``: the estimator whose bound this is.
    #[getter]
    fn bounding_estimator(&self) -> &'static str {
        self.inner.bounding_estimator.as_str()
    }
    /// The intervals too wide to be informative (bias beyond 5e-3 g', scale error beyond 5e-3,
    /// skew angle beyond 1e-2 rad), each a dict with ``parameter``, ``half_length``,
    /// ``noise_share`` (the fraction of the bound that is the noise budget), ``factor`` (the
    /// parameter's noise factor on these positions) and ``message`` (which budget entry makes
    /// it wide and what data would narrow it).
    #[getter]
    fn wide<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, pyo3::types::PyDict>>> {
        self.inner
            .wide
            .iter()
            .map(|w| {
                let d = pyo3::types::PyDict::new(py);
                d.set_item("parameter", &w.parameter)?;
                d.set_item("half_length", w.half_length)?;
                d.set_item("noise_share", w.noise_share)?;
                d.set_item("factor", w.factor)?;
                d.set_item("message", &w.message)?;
                Ok(d)
            })
            .collect()
    }
    /// Half-widths of the biases, shape (3,), reading unit.
    #[getter]
    fn bias<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.bias)
    }
    /// Half-widths of the scale errors, shape (3,).
    #[getter]
    fn scale_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.scale_error)
    }
    /// Half-widths of the skew angles, shape (3,), rad.
    #[getter]
    fn skew_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.skew_rad)
    }
    /// ``"a-posteriori"`` or ``"a-priori"``.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind.as_str()
    }
    /// What exactly is guaranteed.
    #[getter]
    fn statement(&self) -> &str {
        &self.inner.statement
    }
    /// The bound on the spectral radius of the direction-error matrix.
    #[getter]
    fn contraction(&self) -> f64 {
        self.inner.contraction
    }
    /// Half-widths per iteration, shape (K, 9).
    #[getter]
    fn per_iteration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows9(py, &self.inner.per_iteration)
    }
    /// The half-widths by parameter name (bias in the reading unit), NaN where not identified.
    ///
    /// Returns
    /// -------
    /// dict of str to float
    fn by_name(&self) -> std::collections::BTreeMap<&'static str, f64> {
        let g = &self.inner;
        let all: Vec<Option<f64>> = g
            .bias
            .iter()
            .chain(&g.scale_error)
            .chain(&g.skew_rad)
            .copied()
            .collect();
        Param::ALL
            .iter()
            .map(|p| (p.name(), all[p.index()].unwrap_or(f64::NAN)))
            .collect()
    }
    /// The core's serialised form (``bias``, ``scale_error``, ``skew_rad``, ``kind``,
    /// ``statement``, ``per_iteration``, ``contraction``).
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        // Half-widths rounded up (accalib_report::number).
        let f = |v: &[Option<f64>; 3]| {
            let s: Vec<String> = v
                .iter()
                .map(|x| x.map_or("nan".into(), compact_bound))
                .collect();
            format!("[{}]", s.join(", "))
        };
        format!(
            "Guaranteed({}, bias=±{}, scale_error=±{}, skew_rad=±{})",
            self.inner.kind.as_str(),
            f(&self.inner.bias),
            f(&self.inner.scale_error),
            f(&self.inner.skew_rad)
        )
    }
}

/// One iteration of the procedure (docs/method.md 5.2).
///
/// Attributes
/// ----------
/// iteration : int
///     1-based iteration number.
/// update : float
///     Size of the update: the largest change of an entry of I + Z or of bias / g'.
/// z_rms : float
///     RMS of the norm measurements this iteration saw, dimensionless.
/// bias : numpy.ndarray, shape (3,), float64
///     The biases after this iteration, reading unit.
/// scale_error : numpy.ndarray, shape (3,), float64
///     The scale errors after this iteration.
/// skew_rad : numpy.ndarray, shape (3,), float64
///     The skew angles after this iteration, rad; NaN where not identified.
/// matrix : numpy.ndarray, shape (3, 3), float64
///     The model's matrix I + Z after this iteration.
#[pyclass(frozen, eq, module = "accalib", name = "IterationRecord")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyIterationRecord {
    pub(crate) inner: IterationRecord,
}

#[pymethods]
impl PyIterationRecord {
    /// 1-based iteration number.
    #[getter]
    fn iteration(&self) -> usize {
        self.inner.iteration
    }
    /// Size of the update.
    #[getter]
    fn update(&self) -> f64 {
        self.inner.update
    }
    /// RMS of the norm measurements.
    #[getter]
    fn z_rms(&self) -> f64 {
        self.inner.z_rms
    }
    /// Biases after this iteration, shape (3,).
    #[getter]
    fn bias<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.parameters.bias.map(Some))
    }
    /// Scale errors after this iteration, shape (3,).
    #[getter]
    fn scale_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.parameters.scale_error.map(Some))
    }
    /// Skew angles after this iteration, shape (3,), rad.
    #[getter]
    fn skew_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.parameters.skew_rad)
    }
    /// I + Z after this iteration, shape (3, 3).
    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array_3x3(py, &self.inner.model.matrix())
    }
    /// The core's serialised form (``iteration``, ``update``, ``z_rms``, ``parameters``,
    /// ``model``).
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        format!(
            "IterationRecord(iteration={}, update={}, z_rms={})",
            self.inner.iteration,
            compact_estimate(self.inner.update),
            compact_estimate(self.inner.z_rms)
        )
    }
}

/// Why a calibration carries no guarantee (docs/method.md 4.8): the data contradict the budget,
/// or the bound would be vacuous.
///
/// Attributes
/// ----------
/// reason : str
///     The kind of refusal (``"estimate-beyond-prior"``, ``"noise-contradicted"``,
///     ``"noise-below-scatter"``, ...).
/// message : str
///     The explanation: which assumption fails, and what would hold.
/// details : dict
///     The refusal's own fields (for example ``given`` and ``floor``).
#[pyclass(frozen, eq, module = "accalib", name = "NoGuarantee")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyNoGuarantee {
    pub(crate) inner: Refusal,
}

#[pymethods]
impl PyNoGuarantee {
    /// The kind of refusal.
    #[getter]
    fn reason(&self) -> String {
        tag(&self.inner, "reason")
    }
    /// The explanation a person reads.
    #[getter]
    fn message(&self) -> &str {
        &self.inner.message
    }
    /// The refusal's own fields.
    #[getter]
    fn details<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = to_value(py, &self.inner.reason)?;
        if let Ok(d) = d.cast::<PyDict>() {
            d.del_item("reason").ok();
        }
        Ok(d)
    }
    /// ``reason``, ``message`` and the details in one dict.
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        format!("NoGuarantee({}: {})", self.reason(), self.inner.message)
    }
}

/// One entry of the budget a calibration used, with where its value came from.
///
/// Attributes
/// ----------
/// value : float
///     The value (relative to g', angles in rad).
/// source : str
///     ``"given"``, ``"from-data"``, ``"assumed"``, ``"raised"`` or ``"not-used"``.
#[pyclass(frozen, eq, module = "accalib", name = "BudgetEntry")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyBudgetEntry {
    inner: BudgetEntry,
}

#[pymethods]
impl PyBudgetEntry {
    /// The value.
    #[getter]
    fn value(&self) -> f64 {
        self.inner.value
    }
    /// Where it comes from.
    #[getter]
    fn source(&self) -> String {
        tag(&self.inner, "source")
    }
    /// ``value``, ``source`` and the source's own fields (such as ``method``).
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        format!("BudgetEntry({:e}, {})", self.inner.value, self.source())
    }
}

/// The budget a calibration used (docs/method.md 4.8): every entry with its value and source.
///
/// Attributes
/// ----------
/// prior_bound, bias_bound, stand_error, g_error : BudgetEntry
///     The entries (bound a on the error matrix, b on bias / g', the stand error in rad, the
///     relative error of g').
/// noise : numpy.ndarray, shape (3,), float64
///     The noise bound of a position mean per axis, units of g'.
/// noise_source : str
///     Where the noise bound came from (``"given"``, ``"from-data"``, ...).
#[pyclass(frozen, eq, module = "accalib", name = "BudgetUsed")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyBudgetUsed {
    pub(crate) inner: Budget,
}

fn entry(e: &BudgetEntry) -> PyBudgetEntry {
    PyBudgetEntry { inner: *e }
}

fn noise_source(n: &NoiseEntry) -> String {
    tag(n, "source")
}

#[pymethods]
impl PyBudgetUsed {
    /// Bound a on every entry of the error matrix.
    #[getter]
    fn prior_bound(&self) -> PyBudgetEntry {
        entry(&self.inner.prior_bound)
    }
    /// Bound b on |bias_i| / g'.
    #[getter]
    fn bias_bound(&self) -> PyBudgetEntry {
        entry(&self.inner.bias_bound)
    }
    /// Bound on each component of the stand error per position, rad.
    #[getter]
    fn stand_error(&self) -> PyBudgetEntry {
        entry(&self.inner.stand_error)
    }
    /// Bound on |g' - g| / g'.
    #[getter]
    fn g_error(&self) -> PyBudgetEntry {
        entry(&self.inner.g_error)
    }
    /// The noise bound per axis, shape (3,), units of g'.
    #[getter]
    fn noise<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.noise.value.map(Some))
    }
    /// Where the noise bound came from.
    #[getter]
    fn noise_source(&self) -> String {
        noise_source(&self.inner.noise)
    }
    /// The one-line account of the budget.
    ///
    /// Returns
    /// -------
    /// str
    fn describe(&self) -> String {
        self.inner.describe()
    }
    /// The core's serialised form: every entry as ``{"value", "source", ...}``, ``noise`` with
    /// ``per_position`` and ``details``.
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        format!("BudgetUsed({})", self.inner.describe())
    }
}

/// Guaranteed errors of a plan under a noise budget (docs/method.md 4.1, 4.2): the result of
/// ``accalib.bound``.
///
/// Attributes
/// ----------
/// plan : str
///     The plan's name.
/// parameters : list of str
///     The parameter names, in order.
/// bound : numpy.ndarray, shape (9,), float64
///     The guaranteed bound per parameter (bias in units of g'); NaN where not identified.
/// factor : numpy.ndarray, shape (9,), float64, or None
///     The bound per unit of noise (None for a per-position noise budget).
/// bias_g, scale_error, skew_rad : numpy.ndarray, shape (3,), float64
///     The bounds by group (biases in units of g', skew angles in rad).
/// weights : numpy.ndarray, shape (9, N), float64
///     The optimal weights of each parameter's linear estimate over the N positions.
/// certificate : numpy.ndarray, shape (9, 9), float64
///     Each row: the weights times H (the identity where exact).
/// status : list of str or None
///     The LP status per parameter (None where not identified).
/// lp_iterations : list of int
///     Interior-point iterations per parameter.
/// budget : dict
///     The budget assumed (noise and g_error).
#[pyclass(frozen, eq, module = "accalib", name = "PlanBounds")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyPlanBounds {
    pub(crate) inner: PlanBounds,
    /// The noise level the factors are relative to when the budget is per position (the
    /// largest of three per-axis bounds); `None` otherwise.
    pub(crate) reference: Option<f64>,
}

impl PyPlanBounds {
    fn flat(
        &self,
        f: impl Fn(&accalib_core::guarantee::plan_bounds::ParamBound) -> &Vec<f64>,
    ) -> Vec<f64> {
        self.inner
            .params
            .iter()
            .flat_map(|p| f(p).iter().copied())
            .collect()
    }
}

#[pymethods]
impl PyPlanBounds {
    /// The plan's name.
    #[getter]
    fn plan(&self) -> &str {
        &self.inner.plan
    }
    /// The parameter names.
    #[getter]
    fn parameters(&self) -> Vec<&'static str> {
        Param::ALL.iter().map(|p| p.name()).collect()
    }
    /// The bound per parameter, shape (9,).
    #[getter]
    fn bound<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<Option<f64>> = self.inner.params.iter().map(|p| p.bound).collect();
        array_1d(py, &v)
    }
    /// The bound per unit of noise, shape (9,): relative to the largest of three per-axis
    /// bounds; None for per-position noise.
    #[getter]
    fn factor<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .factors()
            .or_else(|| self.reference.map(|r| self.inner.factors_relative_to(r)))
            .map(|f| array_1d(py, &f))
    }
    /// Bias bounds, shape (3,), units of g'.
    #[getter]
    fn bias_g<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.readable().bias_g)
    }
    /// Scale-error bounds, shape (3,).
    #[getter]
    fn scale_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.readable().scale_error)
    }
    /// Skew-angle bounds, shape (3,), rad.
    #[getter]
    fn skew_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.readable().skew_rad)
    }
    /// The optimal weights, shape (9, N).
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let w = self.flat(|p| &p.weights);
        let n = w.len() / PARAM_COUNT;
        Array2::from_shape_vec((PARAM_COUNT, n), w)
            .unwrap_or_else(|_| Array2::zeros((PARAM_COUNT, 0)))
            .into_pyarray(py)
    }
    /// Weights times H, shape (9, 9).
    #[getter]
    fn certificate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let c = self.flat(|p| &p.certificate);
        let n = c.len() / PARAM_COUNT;
        Array2::from_shape_vec((PARAM_COUNT, n), c)
            .unwrap_or_else(|_| Array2::zeros((PARAM_COUNT, 0)))
            .into_pyarray(py)
    }
    /// The LP status per parameter.
    #[getter]
    fn status(&self) -> Vec<Option<String>> {
        self.inner
            .params
            .iter()
            .map(|p| p.status.map(|s| s.to_string()))
            .collect()
    }
    /// Interior-point iterations per parameter.
    #[getter]
    fn lp_iterations(&self) -> Vec<u32> {
        self.inner.params.iter().map(|p| p.iterations).collect()
    }
    /// The budget assumed.
    #[getter]
    fn budget<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner.budget)
    }
    /// Every attribute in one dict (the keys above).
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("plan", self.plan())?;
        d.set_item("parameters", self.parameters())?;
        d.set_item("bound", self.bound(py))?;
        d.set_item("factor", self.factor(py))?;
        d.set_item("bias_g", self.bias_g(py))?;
        d.set_item("scale_error", self.scale_error(py))?;
        d.set_item("skew_rad", self.skew_rad(py))?;
        d.set_item("weights", self.weights(py))?;
        d.set_item("certificate", self.certificate(py))?;
        d.set_item("status", self.status())?;
        d.set_item("lp_iterations", self.lp_iterations())?;
        d.set_item("budget", self.budget(py)?)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let b: Vec<String> = self
            .inner
            .params
            .iter()
            .map(|p| p.bound.map_or("nan".into(), compact_bound))
            .collect();
        format!(
            "PlanBounds(plan={:?}, bound=[{}])",
            self.inner.plan,
            b.join(", ")
        )
    }
}

/// What a simulated session adds to the truth: the dwells and the directions.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SessionExtras {
    pub dwells: Vec<[f64; 2]>,
    pub directions: Vec<[f64; 3]>,
    pub hand_cut: Vec<[f64; 3]>,
}

/// The exact parameters of a simulated block (``accalib.simulate``, ``accalib.simulate_session``).
///
/// Attributes
/// ----------
/// bias : numpy.ndarray, shape (3,), float64
///     Biases, reading unit.
/// scale_error : numpy.ndarray, shape (3,), float64
///     Scale errors relative to the true g.
/// scale_error_relative_to_assumed_g : numpy.ndarray, shape (3,), float64
///     Scale errors relative to g' (what a calibration with g' determines).
/// skew_rad : numpy.ndarray, shape (3,), float64
///     Skew angles, rad.
/// matrix : numpy.ndarray, shape (3, 3), float64
///     The symmetric matrix (M M^T)^(1/2).
/// g_true : float
///     The true local gravity.
/// g_assumed : float
///     The g' the observations were given with.
/// block : dict or None
///     The simulated block (``x``, ``bias``, ``pendulosity``) for ``simulate``; None for a session.
/// dwells : numpy.ndarray, shape (P, 2), float64, or None
///     A session's dwell start and end per position, s.
/// directions : numpy.ndarray, shape (P, 3), float64, or None
///     A session's true specific-force direction per position.
/// hand_cut : numpy.ndarray, shape (P, 3), float64, or None
///     A session's per-position means cut by hand from the true dwells.
#[pyclass(frozen, eq, module = "accalib", name = "Truth")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyTruth {
    pub(crate) inner: accalib_core::Truth,
    pub(crate) block: Option<accalib_core::Block>,
    pub(crate) session: Option<SessionExtras>,
}

#[pymethods]
impl PyTruth {
    /// Biases, shape (3,).
    #[getter]
    fn bias<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.bias.map(Some))
    }
    /// Scale errors relative to the true g, shape (3,).
    #[getter]
    fn scale_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.scale_error.map(Some))
    }
    /// Scale errors relative to g', shape (3,).
    #[getter]
    fn scale_error_relative_to_assumed_g<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(
            py,
            &self.inner.scale_error_relative_to_assumed_g().map(Some),
        )
    }
    /// Skew angles, shape (3,), rad.
    #[getter]
    fn skew_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &self.inner.skew_rad.map(Some))
    }
    /// The symmetric matrix, shape (3, 3).
    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array_3x3(py, &self.inner.matrix)
    }
    /// The true local gravity.
    #[getter]
    fn g_true(&self) -> f64 {
        self.inner.g_true
    }
    /// The g' given with the observations.
    #[getter]
    fn g_assumed(&self) -> f64 {
        self.inner.g_assumed
    }
    /// The simulated block, or None.
    #[getter]
    fn block<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.block)
    }
    /// Dwell start and end per position, shape (P, 2), or None.
    #[getter]
    fn dwells<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.session
            .as_ref()
            .map(|s| crate::convert::array_rows(py, &s.dwells))
    }
    /// True directions per position, shape (P, 3), or None.
    #[getter]
    fn directions<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.session.as_ref().map(|s| array_n3(py, &s.directions))
    }
    /// Hand-cut means per position, shape (P, 3), or None.
    #[getter]
    fn hand_cut<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.session.as_ref().map(|s| array_n3(py, &s.hand_cut))
    }
    /// Every attribute in one dict (None ones left out).
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = to_value(py, &self.inner)?.cast_into::<PyDict>()?;
        d.set_item(
            "scale_error_relative_to_assumed_g",
            self.scale_error_relative_to_assumed_g(py),
        )?;
        if self.block.is_some() {
            d.set_item("block", self.block(py)?)?;
        }
        if self.session.is_some() {
            d.set_item("dwells", self.dwells(py))?;
            d.set_item("directions", self.directions(py))?;
            d.set_item("hand_cut", self.hand_cut(py))?;
        }
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let f = |v: &[f64; 3]| {
            format!(
                "[{}, {}, {}]",
                compact_estimate(v[0]),
                compact_estimate(v[1]),
                compact_estimate(v[2])
            )
        };
        format!(
            "Truth(bias={}, scale_error={}, skew_rad={}, g_true={}, g_assumed={})",
            f(&self.inner.bias),
            f(&self.inner.scale_error),
            f(&self.inner.skew_rad),
            self.inner.g_true,
            self.inner.g_assumed
        )
    }
}

/// A position the consistency check rejected (docs/method.md 4.8): its drop-one residual exceeds
/// the bound consistent data allow.
///
/// Attributes
/// ----------
/// position : int
///     1-based position number.
/// residual : float
///     Its drop-one residual (relative to g'): its norm measurement minus what the other
///     positions predict for it.
/// bound : float
///     The bound that residual exceeds.
/// dropped : bool
///     Whether the calibration was redone without it.
#[pyclass(frozen, eq, module = "accalib", name = "InconsistentPosition")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyInconsistentPosition {
    pub(crate) inner: InconsistentPosition,
}

#[pymethods]
impl PyInconsistentPosition {
    /// 1-based position number.
    #[getter]
    fn position(&self) -> usize {
        self.inner.position
    }
    /// Its drop-one residual.
    #[getter]
    fn residual(&self) -> f64 {
        self.inner.residual
    }
    /// The bound it exceeds.
    #[getter]
    fn bound(&self) -> f64 {
        self.inner.bound
    }
    /// Whether the calibration was redone without it.
    #[getter]
    fn dropped(&self) -> bool {
        self.inner.dropped
    }
    /// ``position``, ``residual``, ``bound`` and ``dropped`` in one dict.
    ///
    /// Returns
    /// -------
    /// dict
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        let i = &self.inner;
        format!(
            "InconsistentPosition(position={}, residual={}, bound={}, dropped={})",
            i.position,
            compact_estimate(i.residual),
            compact_bound(i.bound),
            if i.dropped { "True" } else { "False" }
        )
    }
}
