//! Simulated continuous sessions: a block moved through the positions of a plan with dwells,
//! moves and settling, sampled at a rate, with noise and an optional ADC front end (the input
//! of the recording chain), and optionally a gyro triad on the same block whose rates are
//! those of the accelerometer's attitude path, with its truth (docs/method.md 10.9).
//!
//! Entry points: [`SessionOptions`], [`simulate_session`], [`GyroSim`].

use crate::error::{Error, Result};
use crate::gyro::input::{KnownRotation, StaticInterval};
use crate::simulate::batch::{Noise, Simulation, Truth, draw_setup, simulate};
use crate::simulate::rng::Rng;
use accalib_model::GyroModel;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// An ADC front end: counts = offset + counts_per_g · (reading / g).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Adc {
    /// Offset per axis (counts).
    pub offset: [f64; 3],
    /// Counts per g.
    pub counts_per_g: f64,
    /// Round to whole counts.
    pub quantize: bool,
}

/// The timeline of a simulated continuous session (issue 6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SessionOptions {
    /// Sample rate (Hz), default 100.
    pub rate_hz: f64,
    /// Rest per position after its settling has decayed to the noise (s), default 4: the dwell
    /// is this (plus the jitter) plus the settling time, settle_s · ln(settle_amplitude /
    /// noise) + creep_s · ln(creep_amplitude / noise).
    pub dwell_s: f64,
    /// Random extra dwell, uniform in [0, this] (s), default 1.
    pub dwell_jitter_s: f64,
    /// Duration of each move between positions (s), default 2.5.
    pub move_s: f64,
    /// Extra rest before the first position (s), default 4.
    pub initial_rest_s: f64,
    /// Time constant of the settling oscillation after each move (s), default 0.3.
    pub settle_s: f64,
    /// Amplitude of the settling oscillation (g), default 0.02.
    pub settle_amplitude: f64,
    /// Amplitude of the dynamic acceleration during moves (g), default 0.3.
    pub motion_amplitude: f64,
    /// Amplitude of a slow creep after each move (g), default 0: a hand-placed block settling
    /// onto its support, an exponential decay along a random direction with time constant
    /// `creep_s`, too slow to show in a window's spread.
    #[serde(default)]
    pub creep_amplitude: f64,
    /// Time constant of the creep (s), default 0.6.
    #[serde(default = "default_creep_s")]
    pub creep_s: f64,
    /// Hysteresis (g), default 0: each axis reads h · tanh(Δe_k / 0.2) g more, Δe the change of
    /// the direction of gravity from the previous pose (a MEMS proof mass that remembers where it
    /// came from), outside the calibration model.
    #[serde(default)]
    pub hysteresis: f64,
    /// Optional ADC scaling of the output.
    pub adc: Option<Adc>,
    /// Arbitrary pose directions instead of the plan's (a hand-held session); `None` uses the plan.
    pub poses: Option<Vec<[f64; 3]>>,
    /// A gyro triad on the same block (docs/method.md 10.9); `None`: accelerometer only.
    #[serde(default)]
    pub gyro: Option<GyroSim>,
}

setters!(SessionOptions { rate_hz: f64, dwell_s: f64, dwell_jitter_s: f64, move_s: f64, initial_rest_s: f64, settle_s: f64, settle_amplitude: f64, motion_amplitude: f64, creep_amplitude: f64, creep_s: f64, hysteresis: f64, adc: Option<Adc>, poses: Option<Vec<[f64; 3]>>, gyro: Option<GyroSim> });

fn default_creep_s() -> f64 {
    0.6
}

/// A known rotation about the vertical in the middle of a pose's dwell (Ferraris, turntables).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimRotation {
    /// The pose (1-based) in whose dwell the rotation happens.
    pub pose: usize,
    /// The angle about the vertical (rad, right-handed about up; imucal's −360° is −2π).
    pub angle_rad: f64,
    /// Its duration (s); the rate rises and falls smoothly over 20 % of it at each end and is
    /// constant in between.
    pub duration_s: f64,
}

/// A simulated gyro triad on the session's block (docs/method.md 10.9):
/// raw = s (I + X_g) (ω + Ω_E) + b + s G f/g + noise (+ offset, rounding), with ω the block's
/// angular rate in its construction frame, consistent with the accelerometer's attitude path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct GyroSim {
    /// Nominal raw units per rad/s (default 1: readings in rad/s).
    pub scale: f64,
    /// Bound on every entry of a random X_g (default 1e-2).
    pub matrix_bound: f64,
    /// A fixed X_g in the block's construction frame instead of a random one, row-major.
    pub matrix: Option<[[f64; 3]; 3]>,
    /// Bound on each bias of a random gyro (rad/s, default 1e-2).
    pub bias_bound: f64,
    /// A fixed bias (rad/s) instead of a random one.
    pub bias: Option<[f64; 3]>,
    /// Bound on every entry of a random g-sensitivity (rad/s per g, default 0).
    pub g_sensitivity_bound: f64,
    /// The noise of each sample, per axis, in rad/s.
    pub noise: Noise,
    /// Raw offset added to every reading (ADC data; default 0).
    pub offset: [f64; 3],
    /// Round the raw readings to whole units (ADC counts).
    pub quantize: bool,
    /// With a latitude (degrees), the Earth rate is in the readings; `None`: no Earth rate.
    pub latitude_deg: Option<f64>,
    /// Bound on the extra rotation about the vertical during each move (rad, uniform in ±;
    /// default π/2): the accelerometer does not see it, the gyro does.
    pub heading_bound: f64,
    /// Bias instability: a random walk of the bias, rad/s per √s per axis (default 0). The
    /// bias taken from the rests is then only an average, and the motions between them carry
    /// the difference as integration error (hand-held MEMS).
    #[serde(default)]
    pub bias_walk: f64,
    /// Known rotations about the vertical during dwells.
    pub rotations: Vec<SimRotation>,
}

setters!(GyroSim { scale: f64, matrix_bound: f64, matrix: Option<[[f64; 3]; 3]>, bias_bound: f64, bias: Option<[f64; 3]>, g_sensitivity_bound: f64, noise: Noise, offset: [f64; 3], quantize: bool, latitude_deg: Option<f64>, heading_bound: f64, bias_walk: f64, rotations: Vec<SimRotation> });

impl Default for GyroSim {
    fn default() -> Self {
        GyroSim {
            scale: 1.0,
            matrix_bound: 1e-2,
            matrix: None,
            bias_bound: 1e-2,
            bias: None,
            g_sensitivity_bound: 0.0,
            noise: Noise::None,
            offset: [0.0; 3],
            quantize: false,
            latitude_deg: None,
            heading_bound: std::f64::consts::FRAC_PI_2,
            rotations: Vec::new(),
            bias_walk: 0.0,
        }
    }
}

impl GyroSim {
    /// Check the gyro recipe: a positive scale, bounds within the model's range, finite fixed
    /// parts, a latitude within ±90°, rotations with a pose number from 1, a nonzero angle and a
    /// positive duration. (That the pose exists and its dwell is long enough is checked against
    /// the session by [`simulate_session`].)
    pub fn validate(&self) -> Result<()> {
        let bad = |option: &str, reason: String| Error::InvalidOption {
            option: format!("gyro {option}"),
            reason,
        };
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return Err(bad(
                "scale",
                format!("must be positive, got {}", self.scale),
            ));
        }
        for (name, v, max) in [
            ("matrix_bound", self.matrix_bound, 0.2),
            ("bias_bound", self.bias_bound, 1.0),
            ("g_sensitivity_bound", self.g_sensitivity_bound, 0.1),
            ("heading_bound", self.heading_bound, std::f64::consts::PI),
            ("bias_walk", self.bias_walk, 0.1),
        ] {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(bad(
                    name,
                    format!("must be a number between 0 and {max}, got {v}"),
                ));
            }
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if self.matrix.is_some_and(|m| {
            !finite(m.as_flattened()) || m.as_flattened().iter().any(|x| x.abs() > 0.2)
        }) || self.bias.is_some_and(|b| !finite(&b))
            || !finite(&self.offset)
        {
            return Err(bad(
                "matrix",
                "the fixed matrix (entries within ±0.2), bias and offset must be finite".into(),
            ));
        }
        match self.noise {
            Noise::Uniform { bound: v } | Noise::Gaussian { sigma: v }
                if !(v.is_finite() && (0.0..=1.0).contains(&v)) =>
            {
                return Err(bad(
                    "noise",
                    format!("must be between 0 and 1 rad/s, got {v}"),
                ));
            }
            _ => {}
        }
        if let Some(l) = self.latitude_deg
            && !(l.is_finite() && l.abs() <= 90.0)
        {
            return Err(bad(
                "latitude",
                format!("must be between -90 and 90 degrees, got {l}"),
            ));
        }
        for r in &self.rotations {
            if r.pose == 0 {
                return Err(bad(
                    "rotations",
                    "poses are numbered from 1; pose 0 does not exist".into(),
                ));
            }
            if !(r.angle_rad.is_finite()
                && r.angle_rad != 0.0
                && r.duration_s.is_finite()
                && r.duration_s > 0.0)
            {
                return Err(bad(
                    "rotations",
                    format!(
                        "pose {}: give a nonzero angle and a positive duration",
                        r.pose
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The exact truth of a simulated gyro, in the frame of the accelerometer's truth (Op* of the
/// simulated block, docs/method.md 2.4) and in the gyro's raw unit.
#[derive(Debug, Clone, PartialEq)]
pub struct GyroTruth {
    /// raw = matrix ω + bias + g_sensitivity f, ω in rad/s in Op*, f the accelerometer's
    /// corrected output (its reading unit).
    pub model: GyroModel<f64>,
    /// Biases (raw unit, including the offset).
    pub bias: [f64; 3],
    /// Scale errors k_i = ‖row_i(I + X_g)‖ − 1.
    pub scale_error: [f64; 3],
    /// Cross-axis terms x12, x13, x21, x23, x31, x32 of X_g in Op*.
    pub cross_axis: [f64; 6],
    /// X_g in Op* (M_g = scale · (I + X_g)).
    pub matrix_error: [[f64; 3]; 3],
    /// The g-sensitivity (raw per accelerometer unit), when simulated.
    pub g_sensitivity: Option<[[f64; 3]; 3]>,
}

/// The gyro part of a simulated session.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedGyro {
    /// Raw gyro readings, one per time stamp of the session.
    pub readings: Vec<[f64; 3]>,
    /// The exact truth.
    pub truth: GyroTruth,
    /// The annotations of the known rotations (start and end 0.1 s into the rest around each).
    pub rotations: Vec<KnownRotation>,
    /// The constant-rate part of each known rotation, as a turntable segment of known rate.
    pub rate_segments: Vec<KnownRotation>,
    /// The true rests: each dwell from 1 s after its start to 0.5 s before its end, split
    /// around a known rotation.
    pub rests: Vec<StaticInterval>,
}

impl Default for SessionOptions {
    fn default() -> Self {
        SessionOptions {
            rate_hz: 100.0,
            dwell_s: 4.0,
            dwell_jitter_s: 1.0,
            move_s: 2.5,
            initial_rest_s: 4.0,
            settle_s: 0.3,
            settle_amplitude: 0.02,
            motion_amplitude: 0.3,
            creep_amplitude: 0.0,
            creep_s: default_creep_s(),
            hysteresis: 0.0,
            adc: None,
            poses: None,
            gyro: None,
        }
    }
}

/// A simulated continuous recording with its ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedSession {
    /// Sample times (s).
    pub times: Vec<f64>,
    /// Readings (m/s² or the sim's unit, or counts with an ADC).
    pub readings: Vec<[f64; 3]>,
    /// The dwells: (1-based position, start s, end s).
    pub dwells: Vec<(usize, f64, f64)>,
    /// The nominal directions of the poses (the plan's, or the given poses).
    pub directions: Vec<[f64; 3]>,
    /// The exact truth (in the reading unit before any ADC scaling).
    pub truth: Truth,
    /// g' given with the data (reading unit before any ADC).
    pub g_assumed: f64,
    /// Per-dwell means cut by hand (interior of each dwell), in the output unit.
    pub hand_cut: Vec<[f64; 3]>,
    /// The gyro readings and truth, when the options asked for a gyro.
    pub gyro: Option<SimulatedGyro>,
}

/// The axis and angle of the move from one direction to the next (the shortest turn; about
/// any perpendicular axis for opposite directions).
fn turn_between(from: &Vector3<f64>, to: &Vector3<f64>) -> (nalgebra::Unit<Vector3<f64>>, f64) {
    let cos = from.dot(to).clamp(-1.0, 1.0);
    let angle = cos.acos();
    let mut axis = from.cross(to);
    if axis.norm() < 1e-9 {
        // Opposite (or equal) directions: turn about any perpendicular axis.
        let helper = if from.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        axis = from.cross(&helper);
    }
    (nalgebra::Unit::new_normalize(axis), angle)
}

fn rotate_towards(from: &Vector3<f64>, to: &Vector3<f64>, tau: f64) -> Vector3<f64> {
    let (axis, angle) = turn_between(from, to);
    Rotation3::from_axis_angle(&axis, angle * tau) * from
}

/// The drawn gyro of a session and its attitude state (docs/method.md 10.9).
struct GyroState {
    sim: GyroSim,
    /// s (I + X_g) in the construction frame Op.
    matrix: Matrix3<f64>,
    /// Raw bias (without the offset).
    bias: Vector3<f64>,
    /// s G (raw per g).
    gsens: Matrix3<f64>,
    /// Body to level frame (z up), for the Earth rate.
    attitude: Rotation3<f64>,
    /// The Earth rate in the level frame (rad/s).
    earth: Vector3<f64>,
    rng: Rng,
    g: f64,
    readings: Vec<[f64; 3]>,
    /// Integration steps taken (for the renormalisation).
    steps: u64,
    /// The sample interval (s), for the bias walk.
    dt: f64,
}

impl GyroState {
    fn new(sim: &GyroSim, seed: u64, first_up: &Vector3<f64>, g: f64, dt: f64) -> GyroState {
        let mut rng = Rng::new(seed ^ 0x6759_5EED);
        let x = match sim.matrix {
            Some(m) => Matrix3::from_fn(|i, j| m[i][j]),
            None => Matrix3::from_fn(|_, _| rng.symmetric(sim.matrix_bound)),
        };
        let bias = match sim.bias {
            Some(b) => Vector3::from(b),
            None => rng.vector(sim.bias_bound),
        } * sim.scale;
        let gs = Matrix3::from_fn(|_, _| rng.symmetric(sim.g_sensitivity_bound)) * sim.scale;
        let up = Vector3::z();
        let align = Rotation3::rotation_between(first_up, &up).unwrap_or_else(|| {
            Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        let heading =
            Rotation3::from_axis_angle(&Vector3::z_axis(), rng.symmetric(std::f64::consts::PI));
        let earth = match sim.latitude_deg {
            Some(l) => {
                let l = l.to_radians();
                Vector3::new(l.cos(), 0.0, l.sin()) * crate::gyro::budget::EARTH_RATE_RAD_S
            }
            None => Vector3::zeros(),
        };
        GyroState {
            sim: sim.clone(),
            matrix: (Matrix3::identity() + x) * sim.scale,
            bias,
            gsens: gs,
            attitude: heading * align,
            earth,
            rng,
            g,
            readings: Vec::new(),
            steps: 0,
            dt,
        }
    }

    /// One reading at body rate `w` (rad/s, Op) and specific force `f` (Op, reading unit).
    fn push(&mut self, w: &Vector3<f64>, f: &Vector3<f64>) {
        let earth = self.attitude.inverse() * self.earth;
        let noise = Vector3::new(
            self.sim.noise.draw(&mut self.rng),
            self.sim.noise.draw(&mut self.rng),
            self.sim.noise.draw(&mut self.rng),
        ) * self.sim.scale;
        if self.sim.bias_walk > 0.0 {
            // Drawn only when asked for: sessions without it stay those of earlier versions.
            let step = self.sim.bias_walk * self.dt.sqrt() * self.sim.scale;
            self.bias += Vector3::new(
                self.rng.normal() * step,
                self.rng.normal() * step,
                self.rng.normal() * step,
            );
        }
        let raw = self.matrix * (w + earth) + self.bias + self.gsens * (f / self.g) + noise;
        let out = [0, 1, 2].map(|k| {
            let v = raw[k] + self.sim.offset[k];
            if self.sim.quantize { v.round() } else { v }
        });
        self.readings.push(out);
    }

    /// Advance the attitude by the body rate at the step's midpoint. The product of hundreds
    /// of thousands of small rotations (a session at kHz rates) drifts from orthonormal; it is
    /// renormalised as it goes.
    fn advance(&mut self, w_mid: &Vector3<f64>, h: f64) {
        self.attitude *= Rotation3::new(w_mid * h);
        self.steps += 1;
        if self.steps.is_multiple_of(1024) {
            self.attitude.renormalize();
        }
    }

    /// Re-anchor the attitude so that its up is exactly the pose's (removes the drift of the
    /// step integration; it affects only the Earth rate). The turn from `up` to the current
    /// up takes its angle from atan2(|up × v|, up · v), which stays finite when the two are
    /// nearly equal (`Rotation3::rotation_between` gives NaN there: the arccosine of a cosine
    /// that rounding put above 1).
    fn anchor(&mut self, up: &Vector3<f64>) {
        self.attitude.renormalize();
        let v = self.attitude.inverse() * Vector3::z();
        let axis = up.cross(&v);
        let sin = axis.norm();
        if sin > 0.0 {
            let angle = sin.atan2(up.dot(&v));
            self.attitude *=
                Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(axis / sin), angle);
        }
    }
}

/// The smooth rate profile of a known rotation: rising over the first 20 %, constant, falling
/// over the last 20 %; its integral over [0, 1] is 0.8.
fn ramp(tau: f64) -> f64 {
    if !(0.0..=1.0).contains(&tau) {
        0.0
    } else if tau < 0.2 {
        tau / 0.2
    } else if tau > 0.8 {
        (1.0 - tau) / 0.2
    } else {
        1.0
    }
}

impl SessionOptions {
    /// Check the timeline: positive rate, dwell and move times, amplitudes within range, a
    /// valid ADC and finite nonzero poses. (The session's total size is checked against its
    /// plan by [`simulate_session`].)
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("rate_hz", self.rate_hz),
            ("dwell_s", self.dwell_s),
            ("move_s", self.move_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidOption {
                    option: name.into(),
                    reason: format!("must be positive, got {v}"),
                });
            }
        }
        let non_negative = [
            ("dwell_jitter_s", self.dwell_jitter_s, 1e6),
            ("initial_rest_s", self.initial_rest_s, 1e6),
            ("settle_amplitude", self.settle_amplitude, 10.0),
            ("motion_amplitude", self.motion_amplitude, 10.0),
            ("creep_amplitude", self.creep_amplitude, 0.1),
            ("hysteresis", self.hysteresis, 0.1),
        ];
        for (name, v, max) in non_negative {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(Error::InvalidOption {
                    option: name.into(),
                    reason: format!("must be a number between 0 and {max}, got {v}"),
                });
            }
        }
        if !(self.creep_s.is_finite() && self.creep_s > 0.0) {
            return Err(Error::InvalidOption {
                option: "creep_s".into(),
                reason: format!(
                    "the creep time constant must be positive, got {}",
                    self.creep_s
                ),
            });
        }
        if !(self.settle_s.is_finite() && self.settle_s > 0.0) {
            return Err(Error::InvalidOption {
                option: "settle_s".into(),
                reason: format!(
                    "the settling time constant must be positive, got {}",
                    self.settle_s
                ),
            });
        }
        if let Some(adc) = self.adc
            && (!(adc.counts_per_g.is_finite() && adc.counts_per_g > 0.0)
                || adc.offset.iter().any(|v| !v.is_finite()))
        {
            return Err(Error::InvalidOption {
                option: "adc".into(),
                reason: format!(
                    "counts per g must be positive and the offsets finite, got {} and {:?}",
                    adc.counts_per_g, adc.offset
                ),
            });
        }
        if let Some(poses) = &self.poses {
            if poses.is_empty() {
                return Err(Error::Empty {
                    what: "the poses".into(),
                    hint: "give at least one direction, or none to use the plan".into(),
                });
            }
            if let Some((i, _)) = poses.iter().enumerate().find(|(_, p)| {
                p.iter().any(|v| !v.is_finite()) || Vector3::new(p[0], p[1], p[2]).norm() < 1e-9
            }) {
                return Err(Error::InvalidOption {
                    option: "poses".into(),
                    reason: format!("pose {} is not a finite nonzero direction", i + 1),
                });
            }
        }
        Ok(())
    }
}

/// Simulate a continuous session: dwells in every position of `sim.plan` (or the given poses),
/// moves between them with dynamic acceleration, settling transients, noise and an optional
/// ADC. The block, stand errors and g' error follow `sim` exactly as [`simulate`] does.
pub fn simulate_session(sim: &Simulation, opts: &SessionOptions) -> Result<SimulatedSession> {
    simulate(&Simulation {
        samples: 1,
        ..sim.clone()
    })?; // validates the recipe
    opts.validate()?;
    let n_poses = opts.poses.as_ref().map_or(sim.plan.len(), Vec::len) as f64;
    let samples = (n_poses * (opts.dwell_s + opts.dwell_jitter_s + opts.move_s + 10.0)
        + opts.initial_rest_s)
        * opts.rate_hz;
    if !(samples <= 2e7) {
        return Err(Error::InvalidOption {
            option: "dwell_s".into(),
            reason: format!(
                "the session would hold about {samples:.3e} samples in memory; at most 2e7 (shorten the dwells or lower the rate)"
            ),
        });
    }
    if let Some(gy) = &opts.gyro {
        gy.validate()?;
        for r in &gy.rotations {
            if r.pose > n_poses as usize {
                return Err(Error::InvalidOption {
                    option: "gyro rotations".into(),
                    reason: format!("pose {} does not exist (the session has {n_poses})", r.pose),
                });
            }
            if opts.dwell_s < r.duration_s + 2.0 {
                return Err(Error::InvalidOption {
                    option: "gyro rotations".into(),
                    reason: format!(
                        "the rotation in pose {} lasts {} s; the dwell ({} s) must be at least 2 s longer",
                        r.pose, r.duration_s, opts.dwell_s
                    ),
                });
            }
        }
    }
    let mut rng = Rng::new(sim.seed ^ 0x5E55_1011);
    let g = sim.g;
    let (block, g_assumed, mount) = draw_setup(sim, &mut rng);
    let nominal: Vec<Vector3<f64>> = match &opts.poses {
        Some(p) => p
            .iter()
            .map(|v| Vector3::new(v[0], v[1], v[2]).normalize())
            .collect(),
        None => sim.plan.unit_vectors().to_vec(),
    };
    let truths: Vec<Vector3<f64>> = nominal
        .iter()
        .map(|n| {
            let nu = rng.vector(sim.stand_error) + mount;
            Rotation3::new(-nu) * n
        })
        .collect();
    let dt = 1.0 / opts.rate_hz;
    let mut times = Vec::new();
    let mut readings = Vec::new();
    let mut dwells = Vec::new();
    let mut hand_cut = Vec::new();
    let mut t = 0.0;
    let out = |a: Vector3<f64>| -> [f64; 3] {
        match opts.adc {
            None => [a.x, a.y, a.z],
            Some(adc) => {
                let c = [0, 1, 2].map(|k| adc.offset[k] + adc.counts_per_g * a[k] / g);
                if adc.quantize { c.map(f64::round) } else { c }
            }
        }
    };
    let noise = |rng: &mut Rng| -> Vector3<f64> {
        let x = sim.noise.draw(rng);
        let y = sim.noise.draw(rng);
        let z = sim.noise.draw(rng);
        Vector3::new(x, y, z) * g
    };
    let mut gyro = opts
        .gyro
        .as_ref()
        .map(|gy| GyroState::new(gy, sim.seed, &truths[0], g, dt));
    let mut rotations = Vec::new();
    let mut rate_segments = Vec::new();
    let mut rests = Vec::new();
    // The settling after a move lasts until its oscillation (and creep) has decayed to the
    // noise of a sample: the dwell is `dwell_s` (plus jitter) of rest after that, whatever the
    // noise, so that the detector's minimum dwell and the simulator's agree at every noise
    // level (a navigation-grade 1e-5 g takes longer to settle to than 1e-3 g).
    let level = match sim.noise {
        Noise::Uniform { bound } => bound,
        Noise::Gaussian { sigma } => sigma,
        Noise::None => 0.0,
    }
    .max(opts.adc.map_or(0.0, |a| {
        if a.quantize {
            1.0 / a.counts_per_g
        } else {
            0.0
        }
    }))
    .max(1e-7);
    let settle_time = opts.settle_s * (opts.settle_amplitude / level).max(1.0).ln()
        + opts.creep_s * (opts.creep_amplitude / level).max(1.0).ln();
    for (s, e) in truths.iter().enumerate() {
        let settling = if s == 0 { 0.0 } else { settle_time };
        let dwell = opts.dwell_s
            + rng.unit() * opts.dwell_jitter_s
            + settling
            + if s == 0 { opts.initial_rest_s } else { 0.0 };
        let interior = settling.max(1.0);
        let settle_dir = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
        // Drawn only when asked for, so that sessions without creep stay those of earlier
        // versions seed for seed.
        let creep_dir = if opts.creep_amplitude > 0.0 {
            Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize()
        } else {
            Vector3::zeros()
        };
        let start = t;
        let mut clean = block.reading_v(e, g);
        if s > 0 && opts.hysteresis > 0.0 {
            let prev = truths[s - 1];
            for k in 0..3 {
                clean[k] += opts.hysteresis * g * ((e[k] - prev[k]) / 0.2).tanh();
            }
        }
        let mut sum = Vector3::zeros();
        let mut count: f64 = 0.0;
        // A known rotation about the vertical in the middle of this dwell.
        let turn = gyro.as_ref().and_then(|gs| {
            gs.sim.rotations.iter().find(|r| r.pose == s + 1).map(|r| {
                (
                    start + settling + 0.5 * (dwell - settling - r.duration_s),
                    *r,
                )
            })
        });
        let dwell_rate = |time: f64| -> Vector3<f64> {
            match turn {
                Some((r0, r)) => {
                    let tau = (time - r0) / r.duration_s;
                    e * (r.angle_rad / (0.8 * r.duration_s) * ramp(tau))
                }
                None => Vector3::zeros(),
            }
        };
        while t < start + dwell {
            let since = t - start;
            let settle = if s == 0 {
                Vector3::zeros()
            } else {
                settle_dir
                    * (opts.settle_amplitude
                        * g
                        * (-since / opts.settle_s).exp()
                        * (2.0 * std::f64::consts::PI * 8.0 * since).sin())
                    + creep_dir * (opts.creep_amplitude * g * (-since / opts.creep_s).exp())
            };
            let r = clean + settle + noise(&mut rng);
            if since >= interior && since <= dwell - 0.5 {
                let o = out(r);
                sum += Vector3::from(o);
                count += 1.0;
            }
            times.push(t);
            readings.push(out(r));
            if let Some(gs) = gyro.as_mut() {
                // The specific force the accelerometer sees, settling included.
                let f = e * g + block.m().try_inverse().unwrap_or_else(Matrix3::identity) * settle;
                gs.push(&dwell_rate(t), &f);
                gs.advance(&dwell_rate(t + 0.5 * dt), dt);
            }
            t += dt;
        }
        dwells.push((s + 1, start, t));
        let rest_end = t - dt - 0.5;
        match turn {
            Some((r0, r)) => {
                let r1 = r0 + r.duration_s;
                for (a, b) in [(start + interior, r0 - 0.2), (r1 + 0.2, rest_end)] {
                    if b - a >= 1.0 {
                        rests.push(StaticInterval::new(a, b));
                    }
                }
                rotations.push(KnownRotation {
                    start_s: r0 - 0.1,
                    end_s: r1 + 0.1,
                    kind: crate::gyro::input::RotationKind::Angle { rad: r.angle_rad },
                    label: Some(format!("pose_{}_rot", s + 1)),
                });
                rate_segments.push(KnownRotation {
                    start_s: r0 + 0.2 * r.duration_s,
                    end_s: r1 - 0.2 * r.duration_s,
                    kind: crate::gyro::input::RotationKind::Rate {
                        rad_per_s: r.angle_rad / (0.8 * r.duration_s),
                    },
                    label: Some(format!("pose_{}_rate", s + 1)),
                });
            }
            None => {
                if rest_end - (start + interior) >= 1.0 {
                    rests.push(StaticInterval::new(start + interior, rest_end));
                }
            }
        }
        hand_cut.push({
            let m = sum / count.max(1.0);
            [m.x, m.y, m.z]
        });
        if s + 1 < truths.len() {
            let next = truths[s + 1];
            let bump_dir = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            let move_start = t;
            let (axis, angle) = turn_between(e, &next);
            let heading = gyro
                .as_mut()
                .map_or(0.0, |gs| gs.rng.symmetric(gs.sim.heading_bound));
            // The body rate of the move: −θ' a (the accelerometer's path) plus ψ' along the
            // current vertical (invisible to the accelerometer).
            let move_rate = |time: f64| -> Vector3<f64> {
                let tau = ((time - move_start) / opts.move_s).clamp(0.0, 1.0);
                let ds = 6.0 * tau * (1.0 - tau) / opts.move_s;
                let dir = rotate_towards(e, &next, tau * tau * (3.0 - 2.0 * tau));
                -axis.into_inner() * (angle * ds) + dir * (heading * ds)
            };
            while t < move_start + opts.move_s {
                let tau = (t - move_start) / opts.move_s;
                let smooth = tau * tau * (3.0 - 2.0 * tau);
                let dir = rotate_towards(e, &next, smooth);
                let dynamic = bump_dir
                    * (opts.motion_amplitude
                        * g
                        * (std::f64::consts::PI * tau).sin()
                        * (6.0 * std::f64::consts::PI * tau).cos());
                let r = block.reading_v(&dir, g) + block.m() * dynamic + noise(&mut rng);
                times.push(t);
                readings.push(out(r));
                if let Some(gs) = gyro.as_mut() {
                    gs.push(&move_rate(t), &(dir * g + dynamic));
                    gs.advance(&move_rate(t + 0.5 * dt), dt);
                }
                t += dt;
            }
            if let Some(gs) = gyro.as_mut() {
                gs.anchor(&next);
            }
        }
    }
    let truth = block.truth(g, g_assumed);
    let gyro = match gyro {
        None => None,
        Some(gs) => {
            // The accelerometer's calibrated frame Op*: M = P R, R = P⁻¹ M (docs/method.md 2.4).
            let p = Matrix3::from_fn(|i, j| truth.matrix[i][j]);
            let r = p
                .try_inverse()
                .expect("the simulated block's P is positive definite")
                * block.m();
            let m = gs.matrix * r.transpose();
            let gsens = (gs.sim.g_sensitivity_bound > 0.0).then(|| gs.gsens * r.transpose() / g);
            let x = m / gs.sim.scale - Matrix3::identity();
            let bias = gs.bias + Vector3::from(gs.sim.offset);
            let arr = |m: &Matrix3<f64>| -> [[f64; 3]; 3] {
                std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
            };
            let model = GyroModel::new([bias.x, bias.y, bias.z], arr(&m), gsens.as_ref().map(arr))
                .map_err(|e| Error::InvalidOption {
                    option: "gyro matrix".into(),
                    reason: format!("the simulated gyro's matrix is not usable: {e}"),
                })?;
            let ip = Matrix3::identity() + x;
            Some(SimulatedGyro {
                readings: gs.readings,
                truth: GyroTruth {
                    model,
                    bias: [bias.x, bias.y, bias.z],
                    scale_error: std::array::from_fn(|i| ip.row(i).norm() - 1.0),
                    cross_axis: [
                        x[(0, 1)],
                        x[(0, 2)],
                        x[(1, 0)],
                        x[(1, 2)],
                        x[(2, 0)],
                        x[(2, 1)],
                    ],
                    matrix_error: arr(&x),
                    g_sensitivity: gsens.as_ref().map(arr),
                },
                rotations,
                rate_segments,
                rests,
            })
        }
    };
    Ok(SimulatedSession {
        times,
        readings,
        dwells,
        directions: nominal.iter().map(|n| [n.x, n.y, n.z]).collect(),
        truth,
        g_assumed,
        hand_cut,
        gyro,
    })
}
