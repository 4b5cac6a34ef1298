//! `accalib.simulate` and `accalib.Observations`: synthetic calibration runs from
//! [`accalib_core::simulate`], always from an explicit seed.

use crate::convert::{array_n3, from_value, py_to_json, to_value};
use crate::errors::{CoreError, input_error};
use crate::plan::{PlanArg, PyPlan};
use accalib_core::{Block, Noise, Observations, Sample, Simulation};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Simulated observations: per-position means and the raw samples behind them.
///
/// Calibrate the means with ``calibrate(obs.readings, plan=obs.plan, g=obs.g)`` (add
/// ``directions=obs.directions`` when ``obs.measured_directions``), or the raw samples with
/// ``calibrate(obs.samples, positions=obs.sample_positions, plan=obs.plan, g=obs.g)``.
///
/// Attributes
/// ----------
/// plan : Plan
///     The plan that was run.
/// g : float
///     g', the local gravity the data are given with (reading unit).
/// readings : numpy.ndarray, shape (N, 3), float64
///     Mean reading per position, in plan order (reading unit).
/// directions : numpy.ndarray, shape (N, 3), float64
///     The direction of the specific force per position: measured when the simulation was
///     off-plan, else the plan's nominal one.
/// measured_directions : bool
///     Whether ``directions`` are measured.
/// positions : numpy.ndarray, shape (N,), int64
///     The 1-based position numbers.
/// counts : numpy.ndarray, shape (N,), int64
///     Samples averaged per position.
/// spread : numpy.ndarray, shape (N, 3), float64
///     Sample standard deviation per position and axis (reading unit; 0 for one sample).
/// samples : numpy.ndarray, shape (M, 3), float64
///     Every raw sample.
/// sample_positions : numpy.ndarray, shape (M,), int64
///     The 1-based position of every sample.
/// sample_directions : numpy.ndarray, shape (M, 3), float64, or None
///     The measured direction at every sample when off-plan, else None.
#[pyclass(frozen, module = "accalib", name = "Observations")]
#[derive(Debug, Clone)]
pub struct PyObservations {
    obs: Observations,
    samples: Vec<Sample>,
}

#[pymethods]
impl PyObservations {
    /// The plan that was run.
    #[getter]
    fn plan(&self) -> PyPlan {
        PyPlan::new(self.obs.plan().clone())
    }

    /// g', the local gravity the data are given with.
    #[getter]
    fn g(&self) -> f64 {
        self.obs.g()
    }

    /// Mean reading per position, shape (N, 3).
    #[getter]
    fn readings<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<[f64; 3]> = self.obs.positions().iter().map(|p| p.reading).collect();
        array_n3(py, &rows)
    }

    /// Direction of the specific force per position, shape (N, 3).
    #[getter]
    fn directions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<[f64; 3]> = self.obs.positions().iter().map(|p| p.direction).collect();
        array_n3(py, &rows)
    }

    /// Whether the directions are measured.
    #[getter]
    fn measured_directions(&self) -> bool {
        self.obs.positions().iter().any(|p| p.measured_direction)
    }

    /// The 1-based position numbers, shape (N,).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.obs
            .positions()
            .iter()
            .map(|p| p.position as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Samples averaged per position, shape (N,).
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.obs
            .positions()
            .iter()
            .map(|p| p.samples as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Sample standard deviation per position and axis, shape (N, 3).
    #[getter]
    fn spread<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<[f64; 3]> = self.obs.positions().iter().map(|p| p.spread).collect();
        array_n3(py, &rows)
    }

    /// Every raw sample, shape (M, 3).
    #[getter]
    fn samples<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<[f64; 3]> = self.samples.iter().map(|s| s.reading).collect();
        array_n3(py, &rows)
    }

    /// The 1-based position of every sample, shape (M,).
    #[getter]
    fn sample_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.samples
            .iter()
            .map(|s| s.position as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// The measured direction at every sample, shape (M, 3), or None.
    #[getter]
    fn sample_directions<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let rows: Option<Vec<[f64; 3]>> = self.samples.iter().map(|s| s.direction).collect();
        rows.filter(|r| !r.is_empty()).map(|r| array_n3(py, &r))
    }

    fn __len__(&self) -> usize {
        self.obs.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Observations(plan={:?}, positions={}, samples={}, g={}, measured_directions={})",
            self.obs.plan().name(),
            self.obs.len(),
            self.samples.len(),
            self.obs.g(),
            if self.measured_directions() {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// Simulate a calibration run on a stand: a block (random or given), stand errors, noise, an
/// error of g', all from an explicit seed (reproducible on every platform).
///
/// Every option left at None takes the core's default (shown in brackets).
///
/// Parameters
/// ----------
/// plan : Plan or str
///     The plan run on the stand.
/// seed : int
///     The seed (0 to 2**64 - 1).
/// stand_error : float, optional
///     Unknown stand error per position: rotation-vector components uniform in
///     ±stand_error, rad [0.0]. 0.01745 is a 1° stand.
/// noise : float, optional
///     Noise of each sample per axis, in units of g: the bound of a uniform noise or the
///     standard deviation of a Gaussian one (see ``noise_kind``) [0.0: no noise].
/// noise_kind : str, optional
///     ``"uniform"`` (default) or ``"gaussian"``.
/// samples : int, optional
///     Samples per position [1].
/// block : dict, optional
///     The block: ``{"x": (3, 3) error matrix, "bias": (3,) biases in the reading unit,
///     "pendulosity": (3,) optional}``. None draws a random one with ``block_bound`` and
///     ``bias_bound``.
/// off_plan : float, optional
///     Known deviation of each position from the plan, rotation-vector components uniform
///     in ±off_plan, rad; the observations then carry measured directions [0.0].
/// g : float, optional
///     The true local gravity in the reading unit [9.81].
/// mount_error : float, optional
///     Unknown constant mounting rotation, components uniform in ±mount_error, rad [0.0].
/// block_bound : float, optional
///     Bound on |x_ij| of a random block [0.02].
/// bias_bound : float, optional
///     Bound on |bias_i| / g of a random block [0.02].
/// g_relative_error : float, optional
///     A fixed relative error of the g' given with the data, g' = g (1 + e) [0.0].
/// g_relative_error_bound : float, optional
///     A random relative error of g' uniform in ±bound, added to ``g_relative_error`` [0.0].
///
/// Returns
/// -------
/// observations : Observations
/// truth : dict
///     The exact parameters: ``bias`` (3,), ``scale_error`` (3,) (relative to the true g),
///     ``scale_error_relative_to_assumed_g`` (3,) (what a calibration with g' determines),
///     ``skew_rad`` (3,), ``matrix`` (3, 3), ``g_true``, ``g_assumed`` and ``block``.
///
/// Raises
/// ------
/// InputError
///     For an option out of its range.
#[pyfunction]
#[pyo3(signature = (plan, *, seed, stand_error = None, noise = None, noise_kind = "uniform", samples = None, block = None, off_plan = None, g = None, mount_error = None, block_bound = None, bias_bound = None, g_relative_error = None, g_relative_error_bound = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    plan: &Bound<'py, PyAny>,
    seed: u64,
    stand_error: Option<f64>,
    noise: Option<f64>,
    noise_kind: &str,
    samples: Option<usize>,
    block: Option<&Bound<'py, PyAny>>,
    off_plan: Option<f64>,
    g: Option<f64>,
    mount_error: Option<f64>,
    block_bound: Option<f64>,
    bias_bound: Option<f64>,
    g_relative_error: Option<f64>,
    g_relative_error_bound: Option<f64>,
) -> PyResult<(PyObservations, Bound<'py, PyDict>)> {
    let plan = PlanArg::extract(plan)?;
    let noise = match (noise, noise_kind.trim().to_ascii_lowercase().as_str()) {
        (None, "uniform" | "gaussian") => None,
        (Some(v), "uniform") => Some(Noise::Uniform { bound: v }),
        (Some(v), "gaussian") => Some(Noise::Gaussian { sigma: v }),
        (_, other) => {
            return Err(input_error(format!(
                "unknown noise_kind `{other}`; choose uniform or gaussian"
            )));
        }
    };
    let block: Option<Block> = match block.filter(|b| !b.is_none()) {
        None => None,
        Some(b) => Some(from_value(py_to_json(b, "block")?, "block")?),
    };
    let data = py
        .detach(|| -> accalib_core::Result<accalib_core::SimulatedData> {
            let mut sim = Simulation::new(plan.resolve()?, seed);
            sim.block = block;
            let set = |slot: &mut f64, v: Option<f64>| {
                if let Some(v) = v {
                    *slot = v;
                }
            };
            set(&mut sim.stand_error, stand_error);
            set(&mut sim.off_plan, off_plan);
            set(&mut sim.g, g);
            set(&mut sim.mount_error, mount_error);
            set(&mut sim.block_bound, block_bound);
            set(&mut sim.bias_bound, bias_bound);
            set(&mut sim.g_relative_error, g_relative_error);
            set(&mut sim.g_relative_error_bound, g_relative_error_bound);
            if let Some(n) = noise {
                // A zero noise level is no noise (the core's Noise::None).
                let zero = matches!(n, Noise::Uniform { bound } | Noise::Gaussian { sigma: bound } if bound == 0.0);
                sim.noise = if zero { Noise::None } else { n };
            }
            if let Some(s) = samples {
                sim.samples = s;
            }
            accalib_core::simulate(&sim)
        })
        .map_err(CoreError)?;
    let truth = to_value(py, &data.truth)?.cast_into::<PyDict>()?;
    let relative = data.truth.scale_error_relative_to_assumed_g();
    truth.set_item(
        "scale_error_relative_to_assumed_g",
        relative.to_vec().into_pyarray(py),
    )?;
    truth.set_item("block", to_value(py, &data.block)?)?;
    Ok((
        PyObservations {
            obs: data.observations,
            samples: data.samples,
        },
        truth,
    ))
}
