//! `accalib.simulate`, `accalib.simulate_session` and `accalib.Observations`: synthetic
//! calibration runs from [`accalib_core::simulate`] and continuous sessions from
//! [`accalib_core::simulate::simulate_session`], always from an explicit seed.

use crate::convert::{array_n3, from_value, py_to_json, rows3};
use crate::errors::{CoreError, input_error};
use crate::plan::{PlanArg, PyPlan};
use crate::read::PyRecording;
use crate::results::{PyTruth, SessionExtras};
use accalib_core::simulate::{Adc, SessionOptions, simulate_session as core_session};
use accalib_core::{Block, Noise, Observations, Sample, Simulation};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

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

impl PyObservations {
    pub(crate) fn new(obs: Observations, samples: Vec<Sample>) -> Self {
        PyObservations { obs, samples }
    }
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

/// The simulation recipe shared by `simulate` and `simulate_session` (options left at None take
/// the core's defaults).
struct Recipe {
    plan: PlanArg,
    seed: u64,
    stand_error: Option<f64>,
    noise: Option<Noise>,
    block: Option<Block>,
    off_plan: Option<f64>,
    g: Option<f64>,
    mount_error: Option<f64>,
    block_bound: Option<f64>,
    bias_bound: Option<f64>,
    g_relative_error: Option<f64>,
    g_relative_error_bound: Option<f64>,
}

impl Recipe {
    /// The core's recipe (no Python needed, so it runs with the GIL released).
    fn simulation(self) -> accalib_core::Result<Simulation> {
        let mut sim = Simulation::new(self.plan.resolve()?, self.seed);
        sim.block = self.block;
        let set = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut sim.stand_error, self.stand_error);
        set(&mut sim.off_plan, self.off_plan);
        set(&mut sim.g, self.g);
        set(&mut sim.mount_error, self.mount_error);
        set(&mut sim.block_bound, self.block_bound);
        set(&mut sim.bias_bound, self.bias_bound);
        set(&mut sim.g_relative_error, self.g_relative_error);
        set(&mut sim.g_relative_error_bound, self.g_relative_error_bound);
        if let Some(n) = self.noise {
            // A zero noise level is no noise (the core's Noise::None).
            let zero = matches!(n, Noise::Uniform { bound } | Noise::Gaussian { sigma: bound } if bound == 0.0);
            sim.noise = if zero { Noise::None } else { n };
        }
        Ok(sim)
    }
}

fn noise_arg(noise: Option<f64>, kind: &str) -> PyResult<Option<Noise>> {
    match (noise, kind.trim().to_ascii_lowercase().as_str()) {
        (None, "uniform" | "gaussian") => Ok(None),
        (Some(v), "uniform") => Ok(Some(Noise::Uniform { bound: v })),
        (Some(v), "gaussian") => Ok(Some(Noise::Gaussian { sigma: v })),
        (_, other) => Err(input_error(format!(
            "unknown noise_kind `{other}`; choose uniform or gaussian"
        ))),
    }
}

fn block_arg(block: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Block>> {
    match block.filter(|b| !b.is_none()) {
        None => Ok(None),
        Some(b) => Ok(Some(from_value(py_to_json(b, "block")?, "block")?)),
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
/// truth : Truth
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
) -> PyResult<(PyObservations, PyTruth)> {
    let recipe = Recipe {
        plan: PlanArg::extract(plan)?,
        seed,
        stand_error,
        noise: noise_arg(noise, noise_kind)?,
        block: block_arg(block)?,
        off_plan,
        g,
        mount_error,
        block_bound,
        bias_bound,
        g_relative_error,
        g_relative_error_bound,
    };
    let data = py
        .detach(|| -> accalib_core::Result<accalib_core::SimulatedData> {
            let mut sim = recipe.simulation()?;
            if let Some(s) = samples {
                sim.samples = s;
            }
            accalib_core::simulate(&sim)
        })
        .map_err(CoreError)?;
    let truth = PyTruth {
        inner: data.truth.clone(),
        block: Some(data.block),
        session: None,
    };
    Ok((
        PyObservations {
            obs: data.observations,
            samples: data.samples,
        },
        truth,
    ))
}

/// Most samples a simulated session may hold (they are held in memory): the cap the core's
/// `simulate` applies to its samples.
const MAX_SESSION_SAMPLES: f64 = 2e7;

/// Checks of the session timeline that the core's `simulate_session` does not make (reported to
/// its owner): without them a non-finite or huge option would make it loop for ever or exhaust
/// memory, and a zero settling time or a zero pose would fill the session with NaN. Values the
/// core does check (rate_hz, dwell_s, move_s) are left to it unless the total would be too long.
fn check_session(opts: &SessionOptions, positions: usize) -> accalib_core::Result<()> {
    let invalid = |option: &str, reason: String| accalib_core::Error::InvalidOption {
        option: option.into(),
        reason,
    };
    for (name, v) in [
        ("dwell_jitter_s", opts.dwell_jitter_s),
        ("initial_rest_s", opts.initial_rest_s),
        ("settle_amplitude", opts.settle_amplitude),
        ("motion_amplitude", opts.motion_amplitude),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(invalid(name, format!("must be a number >= 0, got {v}")));
        }
    }
    if !(opts.settle_s.is_finite() && opts.settle_s > 0.0) {
        return Err(invalid(
            "settle_s",
            format!(
                "must be a positive number of seconds, got {}",
                opts.settle_s
            ),
        ));
    }
    if let Some(poses) = &opts.poses {
        for (i, p) in poses.iter().enumerate() {
            let norm2: f64 = p.iter().map(|v| v * v).sum();
            if !(norm2.is_finite() && norm2 > 0.0) {
                return Err(invalid(
                    "poses",
                    format!(
                        "poses[{i}] = {p:?} is not a direction; give a non-zero finite vector per pose (it is normalised)"
                    ),
                ));
            }
        }
    }
    let base = [opts.rate_hz, opts.dwell_s, opts.move_s];
    if base.iter().all(|v| v.is_finite() && *v > 0.0) {
        let n = positions as f64;
        let samples = opts.rate_hz
            * (opts.initial_rest_s + n * (opts.dwell_s + opts.dwell_jitter_s + opts.move_s));
        if !(samples <= MAX_SESSION_SAMPLES) {
            return Err(invalid(
                "rate_hz",
                format!(
                    "the session would hold about {samples:.3e} samples, more than {MAX_SESSION_SAMPLES:.0} (they are held in memory); lower rate_hz, shorten dwell_s, move_s or initial_rest_s, or use fewer poses"
                ),
            ));
        }
    }
    Ok(())
}

/// What `simulate_session` returns: times (M,), readings (M, 3) and the truth.
type Session = (PyRecording, PyTruth);

/// Simulate a continuous calibration session: a rest, then a dwell in every position of the
/// plan (or every given pose) with moves between them (dynamic acceleration), settling
/// transients after each move, noise and optionally an ADC (counts with an offset), all from an
/// explicit seed. The block, stand errors and g' error follow the same recipe as ``simulate``.
///
/// Every option left at None takes the core's default (shown in brackets).
///
/// Parameters
/// ----------
/// plan : Plan or str
///     The plan run on the stand (its positions, in order, unless ``poses`` is given).
/// seed : int
///     The seed (0 to 2**64 - 1).
/// stand_error : float, optional
///     Unknown stand error per position, rotation-vector components uniform in ±stand_error,
///     rad [0.0].
/// noise : float, optional
///     Noise of each sample per axis, units of g: the bound of a uniform noise or the standard
///     deviation of a Gaussian one (``noise_kind``) [0.0: no noise].
/// noise_kind : str, optional
///     ``"uniform"`` (default) or ``"gaussian"``.
/// rate_hz : float, optional
///     Sample rate, Hz [100].
/// dwell_s : float, optional
///     Dwell per position, s [4].
/// dwell_jitter_s : float, optional
///     A random extra dwell uniform in [0, dwell_jitter_s], s [1].
/// move_s : float, optional
///     Duration of each move between positions, s [2.5].
/// initial_rest_s : float, optional
///     Extra rest before the first position, s [4].
/// settle_s : float, optional
///     Time constant of the settling oscillation after each move, s [0.3].
/// settle_amplitude : float, optional
///     Amplitude of the settling oscillation, units of g [0.02].
/// motion_amplitude : float, optional
///     Amplitude of the dynamic acceleration during moves, units of g [0.3].
/// adc : dict, optional
///     An ADC front end, ``{"offset": (3,) counts, "counts_per_g": float, "quantize": bool}``:
///     the readings are ``offset + counts_per_g * reading / g`` (rounded with ``quantize``).
///     None gives readings in the unit of ``g``.
/// poses : array_like, shape (P, 3), optional
///     Arbitrary pose directions (a hand-held session; normalised) instead of the plan's.
/// block : dict, optional
///     The block, as for ``simulate``; None draws a random one.
/// g : float, optional
///     The true local gravity in the reading unit [9.81].
/// mount_error, block_bound, bias_bound, g_relative_error, g_relative_error_bound : float, optional
///     As for ``simulate``.
///
/// Returns
/// -------
/// recording : Recording
///     The session: ``times`` (M,) s and ``accel`` (M, 3), the readings (reading unit, or
///     counts with ``adc``; units ``"physical"``, which the chain switches to ``"auto"`` for
///     counts far from g).
/// truth : Truth
///     The exact parameters in the reading unit before any ADC: ``bias`` (3,),
///     ``scale_error`` (3,) (relative to the true g), ``scale_error_relative_to_assumed_g``
///     (3,), ``skew_rad`` (3,), ``matrix`` (3, 3), ``g_true``, ``g_assumed``; and the
///     timeline: ``dwells`` (P, 2) start and end of each dwell (s, pose order), ``directions``
///     (P, 3) the nominal pose directions, ``hand_cut`` (P, 3) the mean of each dwell's
///     interior cut by hand (output unit).
///
/// Raises
/// ------
/// InputError
///     For an option out of its range, or a session too long to hold in memory.
#[pyfunction]
#[pyo3(signature = (plan, *, seed, stand_error = None, noise = None, noise_kind = "uniform", rate_hz = None, dwell_s = None, dwell_jitter_s = None, move_s = None, initial_rest_s = None, settle_s = None, settle_amplitude = None, motion_amplitude = None, adc = None, poses = None, block = None, g = None, mount_error = None, block_bound = None, bias_bound = None, g_relative_error = None, g_relative_error_bound = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_session<'py>(
    py: Python<'py>,
    plan: &Bound<'py, PyAny>,
    seed: u64,
    stand_error: Option<f64>,
    noise: Option<f64>,
    noise_kind: &str,
    rate_hz: Option<f64>,
    dwell_s: Option<f64>,
    dwell_jitter_s: Option<f64>,
    move_s: Option<f64>,
    initial_rest_s: Option<f64>,
    settle_s: Option<f64>,
    settle_amplitude: Option<f64>,
    motion_amplitude: Option<f64>,
    adc: Option<&Bound<'py, PyAny>>,
    poses: Option<&Bound<'py, PyAny>>,
    block: Option<&Bound<'py, PyAny>>,
    g: Option<f64>,
    mount_error: Option<f64>,
    block_bound: Option<f64>,
    bias_bound: Option<f64>,
    g_relative_error: Option<f64>,
    g_relative_error_bound: Option<f64>,
) -> PyResult<Session> {
    let recipe = Recipe {
        plan: PlanArg::extract(plan)?,
        seed,
        stand_error,
        noise: noise_arg(noise, noise_kind)?,
        block: block_arg(block)?,
        off_plan: None,
        g,
        mount_error,
        block_bound,
        bias_bound,
        g_relative_error,
        g_relative_error_bound,
    };
    let d = SessionOptions::default();
    let opts = SessionOptions::default()
        .rate_hz(rate_hz.unwrap_or(d.rate_hz))
        .dwell_s(dwell_s.unwrap_or(d.dwell_s))
        .dwell_jitter_s(dwell_jitter_s.unwrap_or(d.dwell_jitter_s))
        .move_s(move_s.unwrap_or(d.move_s))
        .initial_rest_s(initial_rest_s.unwrap_or(d.initial_rest_s))
        .settle_s(settle_s.unwrap_or(d.settle_s))
        .settle_amplitude(settle_amplitude.unwrap_or(d.settle_amplitude))
        .motion_amplitude(motion_amplitude.unwrap_or(d.motion_amplitude))
        .adc(match adc.filter(|a| !a.is_none()) {
            None => None,
            Some(a) => Some(from_value::<Adc>(py_to_json(a, "adc")?, "adc")?),
        })
        .poses(poses.map(|p| rows3(p, "poses")).transpose()?);
    let session = py
        .detach(
            || -> accalib_core::Result<accalib_core::simulate::SimulatedSession> {
                let sim = recipe.simulation()?;
                let positions = opts.poses.as_ref().map_or(sim.plan.len(), Vec::len);
                check_session(&opts, positions)?;
                core_session(&sim, &opts)
            },
        )
        .map_err(CoreError)?;
    let dwells: Vec<[f64; 2]> = session.dwells.iter().map(|&(_, a, b)| [a, b]).collect();
    let truth = PyTruth {
        inner: session.truth.clone(),
        block: None,
        session: Some(SessionExtras {
            dwells,
            directions: session.directions.clone(),
            hand_cut: session.hand_cut.clone(),
        }),
    };
    let recording = PyRecording::from_session(py, session.times, session.readings)?;
    Ok((recording, truth))
}
