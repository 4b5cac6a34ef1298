//! The argument types shared by the recording functions (`segment`, `calibrate_recording`,
//! `Recording.read`, the simulators): `accalib.SegmentOptions` (the detector's options), the
//! `raw_units` argument, the accelerometer column names and a recording's plan argument
//! (docs/method.md 8). A leaf module: it imports none of the other wrappers.
//!
//! Entry points: [`PySegmentOptions`], [`UnitsArg`], [`units_arg`], [`accel_names`],
//! [`ChoiceArg`].

use crate::convert::{to_value, vector};
use crate::errors::{CoreError, input_error};
use crate::plan::PlanArg;
use accalib_core::PlanChoice;
use accalib_core::recording::{RawUnits, SegmentOptions};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString, PyTuple};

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
///     Trimmed from both ends of each static interval at least, s.
/// initial_rest_s : float
///     The initial rest the noise floor is taken from, s.
/// floor_quantile : float
///     The quantile of window spreads used as the floor without a quiet initial rest.
/// drift_factor : float
///     A kept interval's total spread may be at most this many thresholds.
/// trim_by_data : bool
///     Also trim the settling the data show beyond ``trim_s`` (window means still moving
///     towards the settled level, docs/method.md 4.8); False trims exactly ``trim_s``.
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
    #[pyo3(signature = (*, window_s = 0.25, threshold = 4.0, min_dwell_s = 2.0, trim_s = 0.25, initial_rest_s = 2.0, floor_quantile = 0.1, drift_factor = 2.0, trim_by_data = true))]
    #[allow(clippy::too_many_arguments)]
    fn py_new(
        window_s: f64,
        threshold: f64,
        min_dwell_s: f64,
        trim_s: f64,
        initial_rest_s: f64,
        floor_quantile: f64,
        drift_factor: f64,
        trim_by_data: bool,
    ) -> PyResult<PySegmentOptions> {
        let inner = SegmentOptions::default()
            .window_s(window_s)
            .threshold(threshold)
            .min_dwell_s(min_dwell_s)
            .trim_s(trim_s)
            .initial_rest_s(initial_rest_s)
            .floor_quantile(floor_quantile)
            .drift_factor(drift_factor)
            .trim_by_data(trim_by_data);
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
    /// Whether the settling the data show beyond ``trim_s`` is trimmed too.
    #[getter]
    fn trim_by_data(&self) -> bool {
        self.inner.trim_by_data
    }
    /// The options as a dict (the keyword arguments of ``SegmentOptions``).
    ///
    /// Returns
    /// -------
    /// dict of str to float or bool
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        let o = &self.inner;
        format!(
            "SegmentOptions(window_s={}, threshold={}, min_dwell_s={}, trim_s={}, initial_rest_s={}, floor_quantile={}, drift_factor={}, trim_by_data={})",
            o.window_s,
            o.threshold,
            o.min_dwell_s,
            o.trim_s,
            o.initial_rest_s,
            o.floor_quantile,
            o.drift_factor,
            if o.trim_by_data { "True" } else { "False" }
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
