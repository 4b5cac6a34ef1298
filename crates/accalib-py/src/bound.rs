//! `accalib.bound`: the guaranteed errors of a plan under a noise budget, from
//! [`accalib_core::plan_bounds`] (the LP of docs/method.md 4.1, 4.2).

use crate::convert::{rows3, vector};
use crate::errors::CoreError;
use crate::plan::PlanArg;
use crate::results::PyPlanBounds;
use accalib_core::guarantee::plan_bounds::NoiseBound;
use accalib_core::{PlanBudget, plan_bounds};
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt};

/// The guaranteed error of every parameter's optimal linear estimate for a plan under a
/// bounded noise (and optionally an error of g').
///
/// Parameters
/// ----------
/// plan : Plan or str
///     The plan (its nominal directions are used unless ``directions`` is given).
/// noise : float or array_like, shape (N,)
///     The noise bound in units of g': per accelerometer (``per_axis=True``), on the norm
///     measurement of every position (``per_axis=False``), or one bound per position (an
///     array).
/// per_axis : bool, optional
///     Whether a scalar ``noise`` bounds each accelerometer (True, default) or the norm
///     measurement directly.
/// g_error : float, optional
///     Bound on the relative error of g', |g' - g| / g' (default 0).
/// directions : array_like, shape (N, 3), optional
///     Actual directions of the positions, when they differ from the plan's.
///
/// Returns
/// -------
/// PlanBounds
///     ``plan``; ``parameters`` (the 9 names in parameter order); ``bound`` (9,) the
///     guaranteed errors (biases in units of g', the rest dimensionless; NaN where the plan
///     does not identify the parameter); ``factor`` (9,) the bounds divided by the noise
///     level, or None for per-position noise; ``bias_g``, ``scale_error``, ``skew_rad`` (3,)
///     each, the same bounds on what a calibration reports (first order); ``weights`` (9, N)
///     the optimal weights on the norm measurements; ``certificate`` (9, 9) the worst-case
///     parameter vectors; ``status`` and ``lp_iterations`` from the solver; ``budget``.
///     ``to_dict()`` gives them as one dict.
///
/// Raises
/// ------
/// InputError
///     For a non-positive noise bound, a negative g_error or mismatched lengths.
/// SolverError
///     When a linear program is not solved.
#[pyfunction]
#[pyo3(signature = (plan, *, noise, per_axis = true, g_error = 0.0, directions = None))]
pub fn bound<'py>(
    py: Python<'py>,
    plan: &Bound<'py, PyAny>,
    noise: &Bound<'py, PyAny>,
    per_axis: bool,
    g_error: f64,
    directions: Option<&Bound<'py, PyAny>>,
) -> PyResult<PyPlanBounds> {
    let plan = PlanArg::extract(plan)?;
    let noise = if noise.is_instance_of::<PyFloat>() || noise.is_instance_of::<PyInt>() {
        let d: f64 = noise.extract()?;
        if per_axis {
            NoiseBound::PerAxis(d)
        } else {
            NoiseBound::Scalar(d)
        }
    } else {
        NoiseBound::PerPosition(vector(noise, "noise")?)
    };
    let directions: Option<Vec<[f64; 3]>> = match directions.filter(|d| !d.is_none()) {
        None => None,
        Some(d) => Some(rows3(d, "directions")?),
    };
    let budget = PlanBudget::new(noise).g_error(g_error);
    let bounds = py
        .detach(|| -> accalib_core::Result<_> {
            let plan = plan.resolve()?;
            plan_bounds(&plan, directions.as_deref(), &budget)
        })
        .map_err(CoreError)?;

    Ok(PyPlanBounds { inner: bounds })
}
