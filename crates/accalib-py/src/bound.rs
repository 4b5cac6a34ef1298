//! `accalib.bound`: the guaranteed errors of a plan under a noise budget, from
//! [`accalib_core::plan_bounds`] (the LP of docs/method.md 4.1, 4.2).

use crate::convert::{rows3, vector};
use crate::errors::{CoreError, input_error};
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
/// noise : float or array_like, shape (3,) or (N,)
///     The noise bound in units of g': per accelerometer (``per_axis=True``), one for every
///     axis or three (axes 1, 2, 3, as ``accalib bound --noise D1,D2,D3``); on the norm
///     measurement of every position (``per_axis=False``, a number), or one bound per
///     position on the norm measurement (``per_axis=False``, N values).
/// per_axis : bool, optional
///     Whether ``noise`` bounds each accelerometer (True, default) or the norm measurement
///     directly.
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
///     level (the largest of three per-axis bounds), or None for per-position noise; ``bias_g``, ``scale_error``, ``skew_rad`` (3,)
///     each, the same bounds on what a calibration reports (first order); ``weights`` (9, N)
///     the optimal weights on the norm measurements; ``certificate`` (9, 9) the worst-case
///     parameter vectors; ``status`` and ``lp_iterations`` from the solver; ``budget``.
///     ``to_dict()`` gives them as one dict.
///
/// Raises
/// ------
/// InputError
///     For a non-positive noise bound, a negative g_error, mismatched lengths, or per-axis
///     noise that is neither one value nor three.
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
    /// What the noise argument asks for.
    enum Noise {
        Bound(NoiseBound),
        Axes([f64; 3]),
    }
    let noise = if noise.is_instance_of::<PyFloat>() || noise.is_instance_of::<PyInt>() {
        let d: f64 = noise.extract()?;
        if per_axis {
            Noise::Bound(NoiseBound::PerAxis(d))
        } else {
            Noise::Bound(NoiseBound::Scalar(d))
        }
    } else {
        let v = vector(noise, "noise")?;
        match (per_axis, v.as_slice()) {
            (true, [a, b, c]) => {
                if let Some(v) = [a, b, c].iter().find(|v| !(v.is_finite() && ***v > 0.0)) {
                    return Err(input_error(format!(
                        "each per-axis noise bound must be a positive number (in g'), got {v}"
                    )));
                }
                Noise::Axes([*a, *b, *c])
            }
            (true, _) => {
                return Err(input_error(format!(
                    "per-axis noise is one bound for every axis or three (axes 1, 2, 3); got {} values (for one bound per position on the norm measurement, pass per_axis=False)",
                    v.len()
                )));
            }
            (false, _) => Noise::Bound(NoiseBound::PerPosition(v)),
        }
    };
    let directions: Option<Vec<[f64; 3]>> = match directions.filter(|d| !d.is_none()) {
        None => None,
        Some(d) => Some(rows3(d, "directions")?),
    };
    let (bounds, reference) = py
        .detach(|| -> accalib_core::Result<_> {
            let plan = plan.resolve()?;
            // Three per-axis bounds are the core's per-position budget of the plan
            // (`PlanBudget::per_axis_values`, as `accalib bound --noise D1,D2,D3`); its
            // factors are relative to the largest, as the command line prints them.
            let (budget, reference) = match &noise {
                Noise::Bound(n) => (PlanBudget::new(n.clone()), None),
                Noise::Axes(d) => (
                    PlanBudget::per_axis_values(&plan, *d),
                    Some(accalib_core::PerAxis(*d).max()),
                ),
            };
            let bounds = plan_bounds(&plan, directions.as_deref(), &budget.g_error(g_error))?;
            Ok((bounds, reference))
        })
        .map_err(CoreError)?;

    Ok(PyPlanBounds {
        inner: bounds,
        reference,
    })
}
