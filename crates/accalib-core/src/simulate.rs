//! Synthetic calibration data: a block, a stand, noise and an error in g', always from an
//! explicit seed (the recipe of MATH.md 6.1), with the exact truth (k, φ from G, MATH.md 1.3).
//!
//! Readings are A' = g (I + X) e + Δ0 + χ-term + δA with e = exp(−[ν×]) n (MATH.md 2.1): n the
//! known direction of the position (the plan's, or off-plan by a known rotation), ν the unknown
//! stand error (independent per position, plus a constant mounting rotation).
//!
//! Entry points: [`Simulation`], [`simulate`], [`Block::random`], [`Rng`].

use crate::error::{Error, Result};
use crate::linalg::spd_sqrt;
use crate::observe::{Observations, STANDARD_GRAVITY_MPS2, Sample};
use crate::param::gram_to_scale_skew;
use crate::plan::Plan;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// A small, fast, reproducible generator (xoshiro256**, seeded through SplitMix64). Its
/// sequence is fixed by this crate, so a seed gives the same data on every platform and version.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Rng {
        let mut x = seed;
        let mut next = || {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        Rng {
            s: [next(), next(), next(), next()],
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [−bound, bound].
    pub fn symmetric(&mut self, bound: f64) -> f64 {
        bound * (2.0 * self.unit() - 1.0)
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.unit();
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// A vector with components uniform in [−bound, bound].
    pub fn vector(&mut self, bound: f64) -> Vector3<f64> {
        Vector3::new(
            self.symmetric(bound),
            self.symmetric(bound),
            self.symmetric(bound),
        )
    }
}

impl Noise {
    /// One draw for one axis, in g.
    pub fn draw(self, rng: &mut Rng) -> f64 {
        match self {
            Noise::None => 0.0,
            Noise::Uniform { bound } => rng.symmetric(bound),
            Noise::Gaussian { sigma } => sigma * rng.normal(),
        }
    }
}

/// The drawn part of a recipe shared by [`simulate`] and [`simulate_session`]: the block, the
/// g' given with the data and the constant mounting rotation, drawn in that order.
fn draw_setup(sim: &Simulation, rng: &mut Rng) -> (Block, f64, Vector3<f64>) {
    let block = match sim.block {
        Some(b) => b,
        None => Block::random(rng, sim.block_bound, sim.bias_bound, sim.g),
    };
    let eps = sim.g_relative_error + rng.symmetric(sim.g_relative_error_bound);
    let g_assumed = sim.g * (1.0 + eps);
    let mount = rng.vector(sim.mount_error);
    (block, g_assumed, mount)
}

/// An accelerometer block: A' = (I + X) f + Δ0 + χ-term (MATH.md 1.1, 1.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Block {
    /// The full matrix X (scale errors on the diagonal, misalignments off it), row-major.
    pub x: [[f64; 3]; 3],
    /// Biases Δ0 in the reading unit.
    pub bias: [f64; 3],
    /// Pendulosity χ_i per g: accelerometer i adds χ_i g (a_i·e)(e_{b(i)}), with pendulum axis
    /// b(1) = p2, b(2) = p3, b(3) = p1 (MATH.md 7.1). Zero by default.
    #[serde(default)]
    pub pendulosity: [f64; 3],
}

impl Block {
    /// A random block as in MATH.md 6.1: every x_ij uniform in [−a, a], Δ0_i/g uniform in
    /// [−b, b], no pendulosity.
    pub fn random(rng: &mut Rng, a: f64, b: f64, g: f64) -> Block {
        let mut x = [[0.0; 3]; 3];
        for row in x.iter_mut() {
            for v in row.iter_mut() {
                *v = rng.symmetric(a);
            }
        }
        let bias = [
            rng.symmetric(b) * g,
            rng.symmetric(b) * g,
            rng.symmetric(b) * g,
        ];
        Block {
            x,
            bias,
            pendulosity: [0.0; 3],
        }
    }

    /// M = I + X.
    pub fn m(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.x[i][j] + if i == j { 1.0 } else { 0.0 })
    }

    /// The exact truth of this block (MATH.md 1.3): k, φ from G = M Mᵀ and the symmetric
    /// matrix (G)^{1/2}.
    pub fn truth(&self, g_true: f64, g_assumed: f64) -> Truth {
        let m = self.m();
        let gram = m * m.transpose();
        let (k, phi) = gram_to_scale_skew(&gram);
        let p = spd_sqrt(&gram).unwrap_or_else(Matrix3::identity);
        Truth {
            bias: self.bias,
            scale_error: k,
            skew_rad: phi,
            matrix: [0, 1, 2].map(|i| [0, 1, 2].map(|j| p[(i, j)])),
            g_true,
            g_assumed,
        }
    }

    /// The noise-free reading for a true unit direction e of the specific force (in the block's
    /// construction frame) and gravity g.
    pub fn reading(&self, e: &Vector3<f64>, g: f64) -> Vector3<f64> {
        let m = self.m();
        let mut a = m * e * g + Vector3::from(self.bias);
        for i in 0..3 {
            if self.pendulosity[i] != 0.0 {
                let row = m.row(i).transpose();
                let axis = row / row.norm();
                a[i] += self.pendulosity[i] * g * axis.dot(e) * e[(i + 1) % 3];
            }
        }
        a
    }
}

/// The exact parameters of a simulated block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Biases in the reading unit.
    pub bias: [f64; 3],
    /// Scale errors k_i = ‖row_i(I + X)‖ − 1 (physical, relative to the true g).
    pub scale_error: [f64; 3],
    /// Skew angles φ12, φ13, φ23 (rad).
    pub skew_rad: [f64; 3],
    /// The symmetric matrix (M Mᵀ)^{1/2}, row-major.
    pub matrix: [[f64; 3]; 3],
    /// The true local gravity.
    pub g_true: f64,
    /// The g' the observations were given with.
    pub g_assumed: f64,
}

impl Truth {
    /// Scale errors relative to g' (what a calibration can determine, MATH.md 4.2):
    /// (1 + k) g / g' − 1.
    pub fn scale_error_relative_to_assumed_g(&self) -> [f64; 3] {
        let gamma = self.g_true / self.g_assumed;
        self.scale_error.map(|k| (1.0 + k) * gamma - 1.0)
    }
}

/// The non-parametric error of each sample, per axis, in units of g.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Noise {
    /// No noise.
    #[default]
    None,
    /// Uniform in [−bound, bound] g per axis (the bounded-error model of MATH.md 4).
    Uniform {
        /// The bound, in g.
        bound: f64,
    },
    /// Gaussian with standard deviation sigma g per axis.
    Gaussian {
        /// The standard deviation, in g.
        sigma: f64,
    },
}

/// A simulation recipe (defaults: MATH.md 6.1 with a precise stand and no noise).
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The plan run on the stand.
    pub plan: Plan,
    /// The block; `None` draws a random one ([`Block::random`] with `block_bound`, `bias_bound`).
    pub block: Option<Block>,
    /// Bound a on |x_ij| of a random block (default 2e-2).
    pub block_bound: f64,
    /// Bound b on |Δ0_i|/g of a random block (default 2e-2).
    pub bias_bound: f64,
    /// The true local gravity, in the reading unit (default 9.81).
    pub g: f64,
    /// A fixed relative error ε of the g' given with the data: g' = g (1 + ε) (default 0).
    pub g_relative_error: f64,
    /// A random relative error of g' uniform in ±bound, added to `g_relative_error` (default 0).
    pub g_relative_error_bound: f64,
    /// Unknown stand error: per position, a rotation vector with components uniform in ±this (rad).
    pub stand_error: f64,
    /// Unknown constant mounting rotation, components uniform in ±this (rad).
    pub mount_error: f64,
    /// Known deviation of the positions from the plan: per position, a rotation vector with
    /// components uniform in ±this (rad); the observations then carry the measured directions.
    pub off_plan: f64,
    /// Noise of each sample.
    pub noise: Noise,
    /// Samples per position (default 1).
    pub samples: usize,
    /// The seed.
    pub seed: u64,
}

impl Simulation {
    /// The defaults for a plan and a seed.
    pub fn new(plan: Plan, seed: u64) -> Simulation {
        Simulation {
            plan,
            block: None,
            block_bound: 2e-2,
            bias_bound: 2e-2,
            g: 9.81,
            g_relative_error: 0.0,
            g_relative_error_bound: 0.0,
            stand_error: 0.0,
            mount_error: 0.0,
            off_plan: 0.0,
            noise: Noise::None,
            samples: 1,
            seed,
        }
    }

    /// The rough stand of MATH.md 6.1: stand error 2e-2 rad, g' error up to 1e-4.
    pub fn rough_stand(plan: Plan, seed: u64) -> Simulation {
        Simulation {
            stand_error: 2e-2,
            g_relative_error_bound: 1e-4,
            ..Simulation::new(plan, seed)
        }
    }
}

/// The output of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedData {
    /// Per-position means, with measured directions when the simulation was off-plan.
    pub observations: Observations,
    /// Every sample, labelled by position.
    pub samples: Vec<Sample>,
    /// The block simulated.
    pub block: Block,
    /// The exact truth.
    pub truth: Truth,
}

fn check_option(name: &str, value: f64, max: f64) -> Result<()> {
    if !value.is_finite() || value < 0.0 || value > max {
        return Err(Error::InvalidOption {
            option: name.into(),
            reason: format!("must be a number between 0 and {max}, got {value}"),
        });
    }
    Ok(())
}

/// Simulate a calibration run.
pub fn simulate(sim: &Simulation) -> Result<SimulatedData> {
    check_option("block_bound", sim.block_bound, 0.2)?;
    check_option("bias_bound", sim.bias_bound, 0.2)?;
    check_option("stand_error", sim.stand_error, 0.5)?;
    check_option("mount_error", sim.mount_error, 0.5)?;
    check_option("off_plan", sim.off_plan, 0.5)?;
    check_option("g_relative_error_bound", sim.g_relative_error_bound, 0.1)?;
    if !sim.g_relative_error.is_finite() || sim.g_relative_error.abs() > 0.1 {
        return Err(Error::InvalidOption {
            option: "g_relative_error".into(),
            reason: format!("must be within ±0.1, got {}", sim.g_relative_error),
        });
    }
    if !(sim.g > 0.0) || !sim.g.is_finite() {
        return Err(Error::InvalidOption {
            option: "g".into(),
            reason: format!("must be positive, got {}", sim.g),
        });
    }
    if sim.samples == 0
        || sim.samples > 2_000_000
        || sim.samples.saturating_mul(sim.plan.len()) > 20_000_000
    {
        return Err(Error::InvalidOption {
            option: "samples".into(),
            reason: format!(
                "must be between 1 and 2 000 000 per position and 20 000 000 in all (the samples are held in memory), got {} per position for {} positions",
                sim.samples,
                sim.plan.len()
            ),
        });
    }
    match sim.noise {
        Noise::Uniform { bound: v } | Noise::Gaussian { sigma: v } => {
            check_option("noise", v, 0.1)?
        }
        Noise::None => {}
    }
    let mut rng = Rng::new(sim.seed);
    let g = sim.g;
    let (block, g_assumed, mount) = draw_setup(sim, &mut rng);
    let mut samples = Vec::with_capacity(sim.plan.len() * sim.samples);
    let mut measured = Vec::with_capacity(sim.plan.len());
    for (s, n0) in sim.plan.directions().iter().enumerate() {
        let n = if sim.off_plan > 0.0 {
            Rotation3::new(rng.vector(sim.off_plan)) * n0
        } else {
            *n0
        };
        measured.push([n.x, n.y, n.z]);
        let nu = rng.vector(sim.stand_error) + mount;
        let e = Rotation3::new(-nu) * n;
        let clean = block.reading(&e, g);
        for _ in 0..sim.samples {
            let mut r = clean;
            for k in 0..3 {
                r[k] += g * sim.noise.draw(&mut rng);
            }
            samples.push(Sample {
                position: s + 1,
                reading: [r.x, r.y, r.z],
                direction: (sim.off_plan > 0.0).then_some([n.x, n.y, n.z]),
            });
        }
    }
    let observations = Observations::from_samples(&sim.plan, &samples, g_assumed)?;
    let truth = block.truth(g, g_assumed);
    Ok(SimulatedData {
        observations,
        samples,
        block,
        truth,
    })
}

/// The standard gravity, re-exported for simulations in m/s².
pub const STANDARD_GRAVITY: f64 = STANDARD_GRAVITY_MPS2;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_data_and_exact_truth() {
        let sim = Simulation::rough_stand(Plan::optimal18(), 7);
        let a = simulate(&sim).unwrap();
        let b = simulate(&sim).unwrap();
        assert_eq!(a.observations, b.observations);
        let c = simulate(&Simulation { seed: 8, ..sim }).unwrap();
        assert_ne!(a.observations, c.observations);
        // Truth: the rows of M have norm 1 + k.
        let m = a.block.m();
        for i in 0..3 {
            assert!((m.row(i).norm() - 1.0 - a.truth.scale_error[i]).abs() < 1e-15);
        }
        let p = Matrix3::from_fn(|i, j| a.truth.matrix[i][j]);
        assert!((p * p - m * m.transpose()).norm() < 1e-14);
    }

    #[test]
    fn rng_is_uniform_enough() {
        let mut rng = Rng::new(1);
        let n = 100_000;
        let mean: f64 = (0..n).map(|_| rng.unit()).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 5e-3);
        let var: f64 = (0..n).map(|_| rng.normal().powi(2)).sum::<f64>() / n as f64;
        assert!((var - 1.0).abs() < 2e-2);
    }

    #[test]
    fn rejects_bad_options() {
        let mut sim = Simulation::new(Plan::six(), 1);
        sim.samples = 0;
        assert!(matches!(simulate(&sim), Err(Error::InvalidOption { .. })));
        let mut sim = Simulation::new(Plan::six(), 1);
        sim.stand_error = f64::NAN;
        assert!(matches!(simulate(&sim), Err(Error::InvalidOption { .. })));
    }
}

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
pub struct SessionOptions {
    /// Sample rate (Hz), default 100.
    pub rate_hz: f64,
    /// Dwell per position (s), default 4.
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
    /// Optional ADC scaling of the output.
    pub adc: Option<Adc>,
    /// Arbitrary pose directions instead of the plan's (a hand-held session); `None` uses the plan.
    pub poses: Option<Vec<[f64; 3]>>,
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
            adc: None,
            poses: None,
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
}

fn rotate_towards(from: &Vector3<f64>, to: &Vector3<f64>, tau: f64) -> Vector3<f64> {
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
    let axis = nalgebra::Unit::new_normalize(axis);
    Rotation3::from_axis_angle(&axis, angle * tau) * from
}

/// Simulate a continuous session: dwells in every position of `sim.plan` (or the given poses),
/// moves between them with dynamic acceleration, settling transients, noise and an optional
/// ADC. The block, stand errors and g' error follow `sim` exactly as [`simulate`] does.
pub fn simulate_session(sim: &Simulation, opts: &SessionOptions) -> Result<SimulatedSession> {
    simulate(&Simulation {
        samples: 1,
        ..sim.clone()
    })?; // validates the recipe
    for (name, v) in [
        ("rate_hz", opts.rate_hz),
        ("dwell_s", opts.dwell_s),
        ("move_s", opts.move_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::InvalidOption {
                option: name.into(),
                reason: format!("must be positive, got {v}"),
            });
        }
    }
    let non_negative = [
        ("dwell_jitter_s", opts.dwell_jitter_s, 1e6),
        ("initial_rest_s", opts.initial_rest_s, 1e6),
        ("settle_amplitude", opts.settle_amplitude, 10.0),
        ("motion_amplitude", opts.motion_amplitude, 10.0),
    ];
    for (name, v, max) in non_negative {
        if !(v.is_finite() && (0.0..=max).contains(&v)) {
            return Err(Error::InvalidOption {
                option: name.into(),
                reason: format!("must be a number between 0 and {max}, got {v}"),
            });
        }
    }
    if !(opts.settle_s.is_finite() && opts.settle_s > 0.0) {
        return Err(Error::InvalidOption {
            option: "settle_s".into(),
            reason: format!(
                "the settling time constant must be positive, got {}",
                opts.settle_s
            ),
        });
    }
    if let Some(adc) = opts.adc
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
    if let Some(poses) = &opts.poses {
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
    let n_poses = opts.poses.as_ref().map_or(sim.plan.len(), Vec::len) as f64;
    let samples = (n_poses * (opts.dwell_s + opts.dwell_jitter_s + opts.move_s)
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
    let mut rng = Rng::new(sim.seed ^ 0x5E55_1011);
    let g = sim.g;
    let (block, g_assumed, mount) = draw_setup(sim, &mut rng);
    let nominal: Vec<Vector3<f64>> = match &opts.poses {
        Some(p) => p
            .iter()
            .map(|v| Vector3::new(v[0], v[1], v[2]).normalize())
            .collect(),
        None => sim.plan.directions().to_vec(),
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
    for (s, e) in truths.iter().enumerate() {
        let dwell = opts.dwell_s
            + rng.unit() * opts.dwell_jitter_s
            + if s == 0 { opts.initial_rest_s } else { 0.0 };
        let settle_dir = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
        let start = t;
        let clean = block.reading(e, g);
        let mut sum = Vector3::zeros();
        let mut count: f64 = 0.0;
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
            };
            let r = clean + settle + noise(&mut rng);
            if since >= 1.0 && since <= dwell - 0.5 {
                let o = out(r);
                sum += Vector3::from(o);
                count += 1.0;
            }
            times.push(t);
            readings.push(out(r));
            t += dt;
        }
        dwells.push((s + 1, start, t));
        hand_cut.push({
            let m = sum / count.max(1.0);
            [m.x, m.y, m.z]
        });
        if s + 1 < truths.len() {
            let next = truths[s + 1];
            let bump_dir = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            let move_start = t;
            while t < move_start + opts.move_s {
                let tau = (t - move_start) / opts.move_s;
                let smooth = tau * tau * (3.0 - 2.0 * tau);
                let dir = rotate_towards(e, &next, smooth);
                let dynamic = bump_dir
                    * (opts.motion_amplitude
                        * g
                        * (std::f64::consts::PI * tau).sin()
                        * (6.0 * std::f64::consts::PI * tau).cos());
                let r = block.reading(&dir, g) + block.m() * dynamic + noise(&mut rng);
                times.push(t);
                readings.push(out(r));
                t += dt;
            }
        }
    }
    Ok(SimulatedSession {
        times,
        readings,
        dwells,
        directions: nominal.iter().map(|n| [n.x, n.y, n.z]).collect(),
        truth: block.truth(g, g_assumed),
        g_assumed,
        hand_cut,
    })
}
