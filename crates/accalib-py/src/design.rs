//! `accalib.design`: the plan of N positions that minimises the guaranteed bound over the
//! orientations a stand can reach, with its certificate, from
//! [`accalib_core::design_plan`] (docs/method.md 11).
//!
//! Entry points: [`design`], [`PyDesign`].

use crate::convert::{array_1d, array_n3, rows3, to_value, vector};
use crate::errors::{CoreError, input_error};
use crate::plan::PyPlan;
use accalib_core::design::{Design, DesignOptions, Objective, Reachable, design_plan};
use accalib_core::io::number::{Notation, Rounding, format};
use accalib_core::{PerAxis, Plan};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt, PyString};

/// A plan designed for a stand and its certificate (``accalib.design``).
///
/// Attributes
/// ----------
/// plan : Plan
///     The designed plan (named ``design``), positions in the order to run them.
/// directions : ndarray, shape (N, 3)
///     Its unit directions of the specific force (pointing up), block coordinates.
/// instructions : list of str
///     What the operator does in each position (the stand setting, the axes up, the turn).
/// value : float
///     The designed bound: the objective minimised (per unit noise bound with the default
///     noise).
/// bounds : ndarray, shape (9,)
///     The designed plan's guaranteed error per parameter, parameter order.
/// lower_bound : float
///     A lower bound for any N-position plan from the reachable set.
/// lower_bound_method : str
///     How the lower bound was obtained.
/// gap : float
///     value / lower_bound - 1.
/// best_named : str or None
///     The best built-in plan with at most N positions that the stand reaches.
/// d_optimal_value : float or None
///     The guaranteed bound of the D-optimal plan from the same candidates.
/// d_optimal_directions : ndarray, shape (N, 3)
///     That plan's directions.
/// candidates : int
///     Number of distinct candidate orientations.
/// evaluations : int
///     Candidate subsets evaluated (nine LPs each).
#[pyclass(frozen, eq, module = "accalib", name = "Design")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyDesign {
    pub(crate) inner: Design,
    plan: Plan,
}

#[pymethods]
impl PyDesign {
    /// The reachable set, as a SPEC.
    #[getter]
    fn reachable(&self) -> &str {
        &self.inner.reachable
    }
    /// The designed plan.
    #[getter]
    fn plan(&self) -> PyPlan {
        PyPlan::new(self.plan.clone())
    }
    /// The directions, shape (N, 3).
    #[getter]
    fn directions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let d: Vec<[f64; 3]> = self.inner.positions.iter().map(|p| p.direction).collect();
        array_n3(py, &d)
    }
    /// The operator instructions, one per position.
    #[getter]
    fn instructions(&self) -> Vec<String> {
        self.inner
            .positions
            .iter()
            .map(|p| p.instruction.clone())
            .collect()
    }
    /// The designed bound.
    #[getter]
    fn value(&self) -> f64 {
        self.inner.value
    }
    /// The guaranteed error per parameter, shape (9,).
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<Option<f64>> = self.inner.bounds.iter().map(|b| Some(*b)).collect();
        array_1d(py, &v)
    }
    /// The lower bound for any N-position plan from the set.
    #[getter]
    fn lower_bound(&self) -> f64 {
        self.inner.lower_bound.value
    }
    /// How the lower bound was obtained.
    #[getter]
    fn lower_bound_method(&self) -> &str {
        &self.inner.lower_bound.method
    }
    /// value / lower_bound - 1.
    #[getter]
    fn gap(&self) -> f64 {
        self.inner.gap
    }
    /// The best built-in plan the stand reaches (at most N positions), or None.
    #[getter]
    fn best_named(&self) -> Option<&str> {
        self.inner.best_named.as_deref()
    }
    /// The D-optimal plan's guaranteed bound, or None when it does not identify all nine.
    #[getter]
    fn d_optimal_value(&self) -> Option<f64> {
        self.inner.d_optimal.value
    }
    /// The D-optimal plan's directions, shape (N, 3).
    #[getter]
    fn d_optimal_directions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array_n3(py, &self.inner.d_optimal.directions)
    }
    /// Number of distinct candidate orientations.
    #[getter]
    fn candidates(&self) -> usize {
        self.inner.candidates
    }
    /// Candidate subsets evaluated.
    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.evaluations
    }
    /// The plan file's text: the certificate in ``#`` lines, then
    /// ``position,n1,n2,n3,instruction`` (read back by ``accalib calibrate --plan``).
    fn plan_file_text(&self) -> String {
        self.inner.plan_file_text()
    }
    /// Write the plan file, whole or not at all.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     Where to write it.
    fn write(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        py.detach(|| self.inner.write_plan_file(&path))
            .map_err(|e| CoreError(e).into())
    }
    /// Everything (the positions with their stand settings, the bounds, the whole certificate)
    /// as one dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        format!(
            "Design({} positions from '{}', bound {}, lower bound {}, gap {}%)",
            self.inner.positions.len(),
            self.inner.reachable,
            format(self.inner.value, Notation::Fixed, 4, Rounding::Up),
            format(
                self.inner.lower_bound.value,
                Notation::Fixed,
                4,
                Rounding::Down
            ),
            format(100.0 * self.inner.gap, Notation::Fixed, 1, Rounding::Up)
        )
    }
}

/// Design an N-position plan for the orientations a stand can reach: the positions that
/// minimise the guaranteed bound (docs/method.md 11), with a certificate.
///
/// Parameters
/// ----------
/// reachable : str or array_like, shape (M, 3)
///     ``"sphere"``, ``"sphere:STEP_DEG"``, ``"cone:THETA_DEG[,STEP_DEG]"``,
///     ``"gimbal:LIMIT_DEG,STEP_DEG"``, ``"turntable:STEP_DEG[,p1,p2,p3]"``, ``"cube-bench"``,
///     a built-in plan's name or a plan file; or the candidate unit directions themselves.
/// n : int
///     The number of positions (at least 9).
/// objective : str, optional
///     ``"worst"`` (default: the largest of the nine guaranteed errors), ``"sum"``,
///     ``"weighted:C1,...,C9"`` or ``"force"`` (the corrected specific force over every
///     direction).
/// noise : float or sequence of 3 floats, optional
///     The noise bound in units of g' (default 1: the bounds are noise factors).
/// per_axis : bool, optional
///     Whether ``noise`` bounds each accelerometer (True, default) or the norm measurement.
/// g_error : float, optional
///     Bound on the relative error of g'.
/// stand_error : float, optional
///     The stand's orientation error in rad (default 0).
/// prior_bound, bias_bound : float, optional
///     The prior bounds a (matrix X) and b (normalised biases) the stand error multiplies.
///
/// Returns
/// -------
/// Design
///
/// Raises
/// ------
/// InputError
///     For a bad SPEC, objective, count or budget (the message says which forms exist).
/// IdentifiabilityError
///     When no plan from the set determines all nine parameters.
#[pyfunction]
#[pyo3(signature = (reachable, n, *, objective = None, noise = None, per_axis = true, g_error = None, stand_error = None, prior_bound = None, bias_bound = None))]
#[allow(clippy::too_many_arguments)]
pub fn design(
    py: Python<'_>,
    reachable: &Bound<'_, PyAny>,
    n: usize,
    objective: Option<&str>,
    noise: Option<&Bound<'_, PyAny>>,
    per_axis: bool,
    g_error: Option<f64>,
    stand_error: Option<f64>,
    prior_bound: Option<f64>,
    bias_bound: Option<f64>,
) -> PyResult<PyDesign> {
    enum Spec {
        Text(String),
        List(Vec<[f64; 3]>),
    }
    let spec = if reachable.is_instance_of::<PyString>() {
        Spec::Text(reachable.extract()?)
    } else if let Ok(p) = reachable.extract::<std::path::PathBuf>() {
        Spec::Text(p.to_string_lossy().into_owned())
    } else {
        Spec::List(rows3(reachable, "reachable")?)
    };
    let noise: Option<PerAxis> = match noise.filter(|n| !n.is_none()) {
        None => None,
        Some(v) if v.is_instance_of::<PyFloat>() || v.is_instance_of::<PyInt>() => {
            Some(PerAxis::from(v.extract::<f64>()?))
        }
        Some(v) => {
            let values = vector(v, "noise")?;
            match values.as_slice() {
                [a, b, c] => Some(PerAxis([*a, *b, *c])),
                _ => {
                    return Err(input_error(format!(
                        "noise must be one number or three (axes 1, 2, 3), got {} values",
                        values.len()
                    )));
                }
            }
        }
    };
    let defaults = DesignOptions::default();
    let out = py
        .detach(|| -> accalib_core::Result<(Design, Plan)> {
            let objective = match objective {
                Some(o) => Objective::parse(o)?,
                None => defaults.objective.clone(),
            };
            let mut options = defaults
                .clone()
                .objective(objective)
                .scalar_noise(!per_axis)
                .g_error(g_error.unwrap_or(defaults.g_error))
                .stand_error(stand_error.unwrap_or(defaults.stand_error))
                .prior_bound(prior_bound.unwrap_or(defaults.prior_bound))
                .bias_bound(bias_bound.unwrap_or(defaults.bias_bound));
            if let Some(n) = noise {
                options = options.noise(n);
            }
            let reachable = match spec {
                Spec::Text(t) => Reachable::parse(&t)?,
                Spec::List(d) => Reachable::Directions {
                    name: "directions".into(),
                    directions: d,
                },
            };
            let d = design_plan(&reachable, n, &options)?;
            let plan = d.plan()?;
            Ok((d, plan))
        })
        .map_err(CoreError)?;
    Ok(PyDesign {
        inner: out.0,
        plan: out.1,
    })
}
