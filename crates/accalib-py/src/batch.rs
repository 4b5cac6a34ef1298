//! `accalib.calibrate_many`: many units of a production line in one call (docs/method.md 12),
//! each calibrated as `accalib.calibrate_recording` would, in parallel on the core's threads
//! with the GIL released, each signed off against a spec, and the fleet's robust z-scores; and
//! `Batch.from_rows`, the fleet of rows gathered from several calls (a Dask cluster's
//! workers). Plain arrays in, plain rows out (`Batch.rows()`: picklable dicts). Every number
//! and decision is the core's ([`accalib_core::batch`]); the picture and the report are
//! `accalib-report`'s.
//!
//! Entry points: [`calibrate_many`], [`PyBatch`], [`PyUnitResult`].

use crate::args::ChoiceArg;
use crate::calibration::{PyCalibration, request};
use crate::convert::{GravityArg, from_value, py_to_json, rows3, to_value, vector};
use crate::errors::{CoreError, input_error};
use crate::plan::PlanArg;
use accalib_core::batch::{
    BatchContext, Fleet, ParamSummary, SUSPECT_Z, Spec, UnitInput, UnitRequest, UnitSummary,
    Verdict, calibrate_all, fleet_of, parse_spec, read_spec,
};
use accalib_core::recording::{Intervals, RawUnits, SegmentOptions};
use accalib_core::{BudgetSpec, Param};
use accalib_report::{FleetView, fleet_report, fleet_svg};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use std::path::PathBuf;

/// A unit's readings, their times (or none) and the rate (or none).
type UnitArrays = (Vec<[f64; 3]>, Option<Vec<f64>>, Option<f64>);

/// One unit's readings: an array, a `(times, readings)` pair, or a `Recording`.
fn unit_arrays(obj: &Bound<'_, PyAny>, k: usize, rate: Option<f64>) -> PyResult<UnitArrays> {
    let what = format!("units[{k}]");
    if let Ok(r) = obj.cast::<crate::read::PyRecording>() {
        let readings = rows3(&r.getattr("accel")?, &what)?;
        let times = r.getattr("times")?;
        let rate_hz: Option<f64> = r.getattr("rate_hz")?.extract()?;
        let times = if times.is_none() {
            None
        } else {
            Some(vector(&times, &format!("{what}.times"))?)
        };
        return Ok((readings, times, rate_hz));
    }
    if let Ok(t) = obj.cast::<PyTuple>() {
        if t.len() != 2 {
            return Err(input_error(format!(
                "{what} is a tuple of {} items; give (times, readings): times (N,) in s and readings (N, 3)",
                t.len()
            )));
        }
        let times = vector(&t.get_item(0)?, &format!("{what} times"))?;
        let readings = rows3(&t.get_item(1)?, &format!("{what} readings"))?;
        if times.len() != readings.len() {
            return Err(input_error(format!(
                "{what}: {} times but {} readings; give one time per reading",
                times.len(),
                readings.len()
            )));
        }
        return Ok((readings, Some(times), None));
    }
    let readings = rows3(obj, &what)?;
    if rate.is_none() {
        return Err(input_error(format!(
            "{what} is an array of readings without times; give the sample rate (rate=HZ) or the unit as (times, readings)"
        )));
    }
    Ok((readings, None, rate))
}

/// A spec argument: a path to a spec file, or the spec as a dict.
fn spec_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Spec>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if obj.is_instance_of::<PyDict>() {
        let text = py_to_json(obj, "spec")?.to_string();
        return parse_spec(&text, "spec")
            .map(Some)
            .map_err(|e| CoreError(e).into());
    }
    if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__").unwrap_or(false) {
        let path: PathBuf = obj.extract()?;
        return read_spec(&path).map(Some).map_err(|e| CoreError(e).into());
    }
    Err(input_error(format!(
        "spec must be a path to a spec file (accalib.spec/1), a dict with the key `plans`, or None; got a value of type {}",
        obj.get_type().name()?
    )))
}

/// One unit of a batch (immutable): its verdict and reasons, its parameters with their
/// guaranteed intervals and fleet z-scores, and its calibration.
#[pyclass(name = "UnitResult", module = "accalib", frozen)]
pub struct PyUnitResult {
    summary: UnitSummary,
    z: [Option<f64>; 9],
    suspect: Vec<Param>,
    calibration: Option<Py<PyCalibration>>,
}

fn interval_tuple(p: &ParamSummary) -> (Option<f64>, Option<f64>, Option<f64>, Option<f64>) {
    (
        p.value,
        p.interval.map(|i| i.0),
        p.interval.map(|i| i.1),
        p.half_width,
    )
}

#[pymethods]
impl PyUnitResult {
    /// The unit's name.
    #[getter]
    fn name(&self) -> &str {
        &self.summary.unit
    }

    /// ``"pass"``, ``"fail"``, ``"no-guarantee"`` or ``"error"``.
    #[getter]
    fn verdict(&self) -> &'static str {
        self.summary.verdict.as_str()
    }

    /// Why (empty for a plain pass): the failed checks, the limits not met, the error.
    #[getter]
    fn reasons(&self) -> Vec<String> {
        self.summary.reasons.clone()
    }

    /// The reasons as one text.
    #[getter]
    fn reason(&self) -> String {
        self.summary.reason()
    }

    /// What to know even when it passes (positions recorded out of order, ...).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.summary.notes.clone()
    }

    /// The parameters on which it stands out from the fleet (robust |z| beyond the
    /// threshold).
    #[getter]
    fn suspect(&self) -> Vec<&'static str> {
        self.suspect.iter().map(|p| p.name()).collect()
    }

    /// Every parameter by name: ``(estimate, lo, hi, half_width)``, None where not
    /// identified or not guaranteed; [lo, hi] contains the true parameter.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (p, s) in Param::ALL.iter().zip(&self.summary.parameters) {
            d.set_item(p.name(), interval_tuple(s))?;
        }
        Ok(d)
    }

    /// Every parameter's robust z-score across the fleet, by name (None with too few units).
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (p, z) in Param::ALL.iter().zip(&self.z) {
            d.set_item(p.name(), *z)?;
        }
        Ok(d)
    }

    /// The RMS of |f|/g' − 1 over the hold-out's static poses, or None.
    #[getter]
    fn holdout_rms(&self) -> Option<f64> {
        self.summary.holdout_rms
    }

    /// The calibration (None for a unit in error, and for rows gathered with
    /// ``Batch.from_rows``).
    #[getter]
    fn calibration(&self, py: Python<'_>) -> Option<Py<PyCalibration>> {
        self.calibration.as_ref().map(|c| c.clone_ref(py))
    }

    /// The unit's summary row as a plain dict (picklable; ``Batch.from_rows`` reads it back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.summary)
    }

    fn __repr__(&self) -> String {
        format!(
            "UnitResult({:?}, verdict={:?}{})",
            self.summary.unit,
            self.summary.verdict.as_str(),
            if self.summary.reasons.is_empty() {
                String::new()
            } else {
                format!(", reason={:?}", self.summary.reason())
            }
        )
    }
}

/// A batch of units (immutable): every unit's result in order, the verdict counts, the
/// fleet's statistics and the suspect units; ``str()`` is its report, ``_repr_html_`` the
/// report with the fleet picture.
#[pyclass(name = "Batch", module = "accalib", frozen)]
pub struct PyBatch {
    units: Vec<Py<PyUnitResult>>,
    rows: Vec<UnitSummary>,
    fleet: Fleet,
    spec: Option<Spec>,
}

impl PyBatch {
    fn new(
        py: Python<'_>,
        rows: Vec<UnitSummary>,
        calibrations: Vec<Option<accalib_core::Calibration>>,
        spec: Option<Spec>,
        suspect_z: f64,
    ) -> PyResult<PyBatch> {
        if !(suspect_z.is_finite() && suspect_z > 0.0) {
            return Err(input_error(format!(
                "suspect_z must be a positive number (the |z| beyond which a unit is suspect), got {suspect_z}"
            )));
        }
        let fleet = fleet_of(&rows, suspect_z);
        let mut units = Vec::with_capacity(rows.len());
        for (row, cal) in rows.iter().zip(calibrations) {
            let values: [Option<f64>; 9] = std::array::from_fn(|j| row.parameters[j].value);
            let z = if row.calibrated() {
                fleet.z(&values)
            } else {
                [None; 9]
            };
            let suspect = fleet.suspect(&z);
            let calibration = cal
                .map(|c| Py::new(py, PyCalibration::new(c)))
                .transpose()?;
            units.push(Py::new(
                py,
                PyUnitResult {
                    summary: row.clone(),
                    z,
                    suspect,
                    calibration,
                },
            )?);
        }
        Ok(PyBatch {
            units,
            rows,
            fleet,
            spec,
        })
    }

    fn counts_array(&self) -> [usize; 4] {
        let mut c = [0usize; 4];
        for r in &self.rows {
            c[Verdict::ALL
                .iter()
                .position(|v| *v == r.verdict)
                .unwrap_or(3)] += 1;
        }
        c
    }

    /// The picture and the report's view of the batch.
    fn render<T>(&self, py: Python<'_>, f: impl FnOnce(&FleetView<'_>) -> T) -> T {
        let mut values: [Vec<f64>; 9] = Default::default();
        let mut suspects = Vec::new();
        let mut not_passed = Vec::new();
        let mut plans: std::collections::BTreeMap<&str, usize> = Default::default();
        for (row, u) in self.rows.iter().zip(&self.units) {
            if row.calibrated() {
                for (j, p) in row.parameters.iter().enumerate() {
                    if let Some(v) = p.value {
                        values[j].push(v);
                    }
                }
                if let Some(p) = &row.plan {
                    *plans.entry(p).or_default() += 1;
                }
            }
            let u = u.bind(py).get();
            for p in &u.suspect {
                suspects.push((
                    row.unit.clone(),
                    *p,
                    row.parameters[p.index()].value.unwrap_or(f64::NAN),
                    u.z[p.index()].unwrap_or(f64::NAN),
                ));
            }
            if row.verdict != Verdict::Pass {
                not_passed.push((row.unit.clone(), row.verdict, row.reason()));
            }
        }
        let plan = plans.iter().max_by_key(|(_, n)| **n).map(|(p, _)| *p);
        let limits = plan.and_then(|p| self.spec.as_ref().and_then(|s| s.limits(p)));
        let view = FleetView {
            label: "batch",
            total: self.rows.len(),
            counts: self.counts_array(),
            interrupted: false,
            fleet: &self.fleet,
            values: &values,
            suspects: &suspects,
            not_passed: &not_passed,
            limits,
            plan,
        };
        f(&view)
    }
}

#[pymethods]
impl PyBatch {
    /// Every unit's result, in the order given.
    #[getter]
    fn units(&self, py: Python<'_>) -> Vec<Py<PyUnitResult>> {
        self.units.iter().map(|u| u.clone_ref(py)).collect()
    }

    /// Units per verdict: ``{"pass": n, "fail": n, "no-guarantee": n, "error": n}``.
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (v, n) in Verdict::ALL.iter().zip(self.counts_array()) {
            d.set_item(v.as_str(), n)?;
        }
        Ok(d)
    }

    /// Whether every unit passed.
    #[getter]
    fn all_passed(&self) -> bool {
        self.rows.iter().all(|r| r.verdict == Verdict::Pass)
    }

    /// The suspect units: ``(unit, parameter, estimate, z)`` for every parameter on which a
    /// unit stands out from the fleet.
    #[getter]
    fn suspects(&self, py: Python<'_>) -> Vec<(String, &'static str, f64, f64)> {
        let mut out = Vec::new();
        for (row, u) in self.rows.iter().zip(&self.units) {
            let u = u.bind(py).get();
            for p in &u.suspect {
                out.push((
                    row.unit.clone(),
                    p.name(),
                    row.parameters[p.index()].value.unwrap_or(f64::NAN),
                    u.z[p.index()].unwrap_or(f64::NAN),
                ));
            }
        }
        out
    }

    /// Each parameter's robust statistics across the calibrated units, by name: a dict with
    /// ``count``, ``median``, ``mad``, ``scale``, ``min``, ``max`` (None with too few units).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (p, s) in Param::ALL.iter().zip(&self.fleet.stats) {
            d.set_item(p.name(), to_value(py, s)?)?;
        }
        Ok(d)
    }

    /// Every unit's summary row as a plain dict (picklable), in order: what a worker of a
    /// cluster sends back, read again by ``Batch.from_rows``.
    fn rows<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        self.rows.iter().map(|r| to_value(py, r)).collect()
    }

    /// The fleet picture (SVG text): each parameter's distribution with the spec's limits and
    /// the suspect units.
    fn svg(&self, py: Python<'_>) -> PyResult<String> {
        self.render(py, fleet_svg)
            .map_err(|e| input_error(format!("cannot draw the fleet: {}", e.0)))
    }

    /// The fleet of rows gathered from several ``calibrate_many`` calls (their ``rows()``),
    /// signed off again against ``spec`` (a path or a dict; None keeps the rows' own
    /// verdicts' checks without limits), with its z-scores.
    #[staticmethod]
    #[pyo3(signature = (rows, *, spec = None, suspect_z = SUSPECT_Z))]
    #[pyo3(text_signature = "(rows, *, spec=None, suspect_z=3.5)")]
    fn from_rows(
        py: Python<'_>,
        rows: &Bound<'_, PyAny>,
        spec: Option<&Bound<'_, PyAny>>,
        suspect_z: f64,
    ) -> PyResult<PyBatch> {
        let spec = spec_arg(spec)?;
        let mut out = Vec::new();
        for (k, item) in rows.try_iter()?.enumerate() {
            let item = item?;
            let row: UnitSummary = from_value(
                py_to_json(&item, &format!("rows[{k}]"))?,
                &format!("rows[{k}]"),
            )?;
            out.push(accalib_core::batch::spec::resign(row, spec.as_ref()));
        }
        let n = out.len();
        PyBatch::new(py, out, vec![None; n], spec, suspect_z)
    }

    fn __len__(&self) -> usize {
        self.rows.len()
    }

    fn __str__(&self, py: Python<'_>) -> String {
        self.render(py, |v| fleet_report(v).to_text())
    }

    fn __repr__(&self) -> String {
        let c = self.counts_array();
        format!(
            "Batch({} units: {} pass, {} fail, {} no-guarantee, {} error)",
            self.rows.len(),
            c[0],
            c[1],
            c[2],
            c[3]
        )
    }

    fn _repr_html_(&self, py: Python<'_>) -> String {
        let html = self.render(py, |v| fleet_report(v).to_html());
        let picture = match self.render(py, fleet_svg) {
            Ok(svg) => format!("<div style=\"max-width:100%;overflow:auto\">{svg}</div>"),
            Err(e) => format!("<p>(no picture: {})</p>", accalib_report::escape(&e.0)),
        };
        match html.strip_suffix("</div>") {
            Some(body) => format!("{body}{picture}</div>"),
            None => format!("{html}{picture}"),
        }
    }
}

/// Calibrate many units of a production line in one call, in parallel (the GIL released),
/// each as ``calibrate_recording`` would, each signed off against ``spec``.
///
/// Parameters
/// ----------
/// units : sequence
///     One entry per unit: its raw readings, shape (N, 3), with ``rate``; or a pair
///     ``(times, readings)``, times (N,) in s; or a ``Recording``.
/// names : sequence of str, optional
///     The units' names (default ``unit-0``, ``unit-1``, ...).
/// rate : float, optional
///     The sample rate (Hz) of units given as bare arrays.
/// plan : Plan or str, optional
///     The plan that was run (default ``"optimal18"``; ``"auto"`` takes the data's own
///     directions). One plan value serves every unit.
/// g : float, optional
///     g', the local gravity in the readings' unit (default 9.80665).
/// iterations, estimator, drop_inconsistent
///     As for ``calibrate``.
/// budget : dict or Budget, optional
///     The error budget; None (the default) takes every entry from the data, as ``accalib
///     batch`` does: every unit gets its guarantee (or the reason it has none).
/// options : SegmentOptions, optional
///     The static-interval detector's options.
/// spec : str, path or dict, optional
///     The specification (``accalib.spec/1``): per plan, limits on each parameter's
///     guaranteed interval (``min``, ``max``), its half-width (``max_half_width``) and the
///     hold-out error (``holdout_rms``).
/// threads : int, optional
///     Calibrating threads (default: one per core).
/// suspect_z : float, optional
///     A unit is suspect on a parameter when its robust z-score across the fleet is beyond
///     this (default 3.5).
///
/// Returns
/// -------
/// Batch
///
/// Raises
/// ------
/// InputError
///     For a unit that is not an array, a pair or a Recording, arrays without a rate, names
///     that do not match the units, an invalid option or spec. A unit whose data cannot be
///     calibrated is not an exception: its verdict is ``"error"`` with the reason.
#[pyfunction]
#[pyo3(signature = (units, *, names = None, rate = None, plan = None, g = GravityArg::STANDARD, iterations = None, estimator = "closed", budget = None, drop_inconsistent = false, options = None, spec = None, threads = None, suspect_z = SUSPECT_Z))]
#[pyo3(
    text_signature = "(units, *, names=None, rate=None, plan='optimal18', g=9.80665, iterations=None, estimator='closed', budget=None, drop_inconsistent=False, options=None, spec=None, threads=None, suspect_z=3.5)"
)]
#[allow(clippy::too_many_arguments)]
pub fn calibrate_many(
    py: Python<'_>,
    units: &Bound<'_, PyAny>,
    names: Option<Vec<String>>,
    rate: Option<f64>,
    plan: Option<&Bound<'_, PyAny>>,
    g: GravityArg,
    iterations: Option<i64>,
    estimator: &str,
    budget: Option<&Bound<'_, PyAny>>,
    drop_inconsistent: bool,
    options: Option<PyRef<'_, crate::args::PySegmentOptions>>,
    spec: Option<&Bound<'_, PyAny>>,
    threads: Option<usize>,
    suspect_z: f64,
) -> PyResult<PyBatch> {
    if let Some(r) = rate
        && !(r.is_finite() && r > 0.0)
    {
        return Err(input_error(format!(
            "rate must be a positive sample rate in Hz, got {r}"
        )));
    }
    if threads == Some(0) {
        return Err(input_error(
            "threads must be at least 1 (or None for one per core)",
        ));
    }
    let spec = spec_arg(spec)?;
    let mut req = request(iterations, estimator, budget, drop_inconsistent)?;
    if req.budget.is_none() {
        req.budget = Some(BudgetSpec::from_data());
    }
    let choice = match plan.filter(|p| !p.is_none()) {
        Some(p) => ChoiceArg::extract(p)?,
        None => ChoiceArg::Plan(PlanArg::Name(
            accalib_core::recording::DEFAULT_RECORDING_PLAN.to_string(),
        )),
    };
    let choice = choice.resolve().map_err(CoreError)?;
    let detector = options.map_or_else(SegmentOptions::default, |o| o.inner);
    let items: Vec<Bound<'_, PyAny>> = units.try_iter()?.collect::<PyResult<_>>()?;
    let names = match names {
        Some(n) if n.len() != items.len() => {
            return Err(input_error(format!(
                "names has {} entries but there are {} units; give one name per unit",
                n.len(),
                items.len()
            )));
        }
        Some(n) => n,
        None => (0..items.len()).map(|k| format!("unit-{k}")).collect(),
    };
    let mut requests = Vec::with_capacity(items.len());
    for (k, (item, name)) in items.iter().zip(&names).enumerate() {
        let (readings, times, rate_hz) = unit_arrays(item, k, rate)?;
        requests.push(UnitRequest {
            unit: name.clone(),
            input: UnitInput::Arrays {
                readings,
                times,
                rate_hz,
                intervals: Intervals::Detect(detector),
                plan: choice.clone(),
                units: RawUnits::Physical,
            },
            g: g.0,
            request: req.clone(),
            holdout: None,
            inputs: Vec::new(),
            settings: String::new(),
        });
    }
    let ctx = BatchContext::new(spec.clone());
    let outcomes = py
        .detach(|| calibrate_all(&requests, &ctx, threads))
        .map_err(CoreError)?;
    drop(requests);
    let (rows, cals): (Vec<_>, Vec<_>) = outcomes
        .into_iter()
        .map(|o| (o.summary, o.calibration))
        .unzip();
    PyBatch::new(py, rows, cals, spec, suspect_z)
}
