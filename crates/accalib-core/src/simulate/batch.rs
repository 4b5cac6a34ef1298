//! Synthetic calibration data: a block, a stand, noise and an error in g', always from an
//! explicit seed (the recipe of docs/method.md 6.1), with the exact truth (k, φ from G, docs/method.md 1.3).
//!
//! Readings are A' = g (I + X) e + Δ0 + χ-term + δA with e = exp(−[ν×]) n (docs/method.md 2.1): n the
//! known direction of the position (the plan's, or off-plan by a known rotation), ν the unknown
//! stand error (independent per position, plus a constant mounting rotation).
//!
//! Entry points: [`Simulation`], [`simulate`], [`Block::random`].

use crate::error::{Error, Result};
use crate::method::observe::{Observations, STANDARD_GRAVITY_MPS2, Sample};
use crate::method::param::scale_skew_of_gram;
use crate::method::plan::Plan;
use crate::numerics::linalg::spd_sqrt;
use crate::simulate::rng::Rng;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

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
pub(crate) fn draw_setup(sim: &Simulation, rng: &mut Rng) -> (Block, f64, Vector3<f64>) {
    let block = match sim.block {
        Some(b) => b,
        None => Block::random(rng, sim.block_bound, sim.bias_bound, sim.g),
    };
    let eps = sim.g_relative_error + rng.symmetric(sim.g_relative_error_bound);
    let g_assumed = sim.g * (1.0 + eps);
    let mount = rng.vector(sim.mount_error);
    (block, g_assumed, mount)
}

/// An accelerometer block: A' = (I + X) f + Δ0 + χ-term (docs/method.md 1.1, 1.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Block {
    /// The full matrix X (scale errors on the diagonal, misalignments off it), row-major.
    pub x: [[f64; 3]; 3],
    /// Biases Δ0 in the reading unit.
    pub bias: [f64; 3],
    /// Pendulosity χ_i per g: accelerometer i adds χ_i g (a_i·e)(e_{b(i)}), with pendulum axis
    /// b(1) = p2, b(2) = p3, b(3) = p1 (docs/method.md 7.1). Zero by default.
    #[serde(default)]
    pub pendulosity: [f64; 3],
    /// Second-order (non-linear) scale coefficient K2_i per g, outside the calibration model
    /// (the K2 a_i² term of IEEE Std 1293, docs/method.md 1.1): accelerometer i adds
    /// K2_i g (a_i·e)². Zero by default; consumer MEMS show ~1e-3.
    #[serde(default)]
    pub quadratic: [f64; 3],
}

impl Block {
    /// A random block as in docs/method.md 6.1: every x_ij uniform in [−a, a], Δ0_i/g uniform in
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
            quadratic: [0.0; 3],
        }
    }

    /// M = I + X.
    pub(crate) fn m(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.x[i][j] + if i == j { 1.0 } else { 0.0 })
    }

    /// The exact truth of this block (docs/method.md 1.3): k, φ from G = M Mᵀ and the symmetric
    /// matrix (G)^{1/2}.
    pub fn truth(&self, g_true: f64, g_assumed: f64) -> Truth {
        let m = self.m();
        let gram = m * m.transpose();
        let (k, phi) = scale_skew_of_gram(&gram);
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
    /// construction frame) and gravity g, in the unit of g.
    pub fn reading(&self, e: [f64; 3], g: f64) -> [f64; 3] {
        let a = self.reading_v(&Vector3::from(e), g);
        [a.x, a.y, a.z]
    }

    /// [`Block::reading`] on vectors.
    pub(crate) fn reading_v(&self, e: &Vector3<f64>, g: f64) -> Vector3<f64> {
        let m = self.m();
        let mut a = m * e * g + Vector3::from(self.bias);
        for i in 0..3 {
            if self.pendulosity[i] != 0.0 || self.quadratic[i] != 0.0 {
                let row = m.row(i).transpose();
                let axis = row / row.norm();
                a[i] += self.pendulosity[i] * g * axis.dot(e) * e[(i + 1) % 3];
                a[i] += self.quadratic[i] * g * axis.dot(e).powi(2);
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
    /// Scale errors relative to g' (what a calibration can determine, docs/method.md 4.2):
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
    /// Uniform in [−bound, bound] g per axis (the bounded-error model of docs/method.md 4).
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

/// A simulation recipe (defaults: docs/method.md 6.1 with a precise stand and no noise).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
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

setters!(Simulation { plan: Plan, block: Option<Block>, block_bound: f64, bias_bound: f64, g: f64, g_relative_error: f64, g_relative_error_bound: f64, stand_error: f64, mount_error: f64, off_plan: f64, noise: Noise, samples: usize, seed: u64 });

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

    /// The rough stand of docs/method.md 6.1: stand error 2e-2 rad, g' error up to 1e-4.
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

impl Simulation {
    /// Check the recipe: bounds within the method's range, a positive g, a sample count that
    /// fits in memory, a noise level within range.
    pub fn validate(&self) -> Result<()> {
        check_option("block_bound", self.block_bound, 0.2)?;
        check_option("bias_bound", self.bias_bound, 0.2)?;
        check_option("stand_error", self.stand_error, 0.5)?;
        check_option("mount_error", self.mount_error, 0.5)?;
        check_option("off_plan", self.off_plan, 0.5)?;
        check_option("g_relative_error_bound", self.g_relative_error_bound, 0.1)?;
        if !self.g_relative_error.is_finite() || self.g_relative_error.abs() > 0.1 {
            return Err(Error::InvalidOption {
                option: "g_relative_error".into(),
                reason: format!("must be within ±0.1, got {}", self.g_relative_error),
            });
        }
        if !(self.g > 0.0) || !self.g.is_finite() {
            return Err(Error::InvalidOption {
                option: "g".into(),
                reason: format!("must be positive, got {}", self.g),
            });
        }
        if self.samples == 0
            || self.samples > 2_000_000
            || self.samples.saturating_mul(self.plan.len()) > 20_000_000
        {
            return Err(Error::InvalidOption {
                option: "samples".into(),
                reason: format!(
                    "must be between 1 and 2 000 000 per position and 20 000 000 in all (the samples are held in memory), got {} per position for {} positions",
                    self.samples,
                    self.plan.len()
                ),
            });
        }
        match self.noise {
            Noise::Uniform { bound: v } | Noise::Gaussian { sigma: v } => {
                check_option("noise", v, 0.1)?
            }
            Noise::None => {}
        }
        Ok(())
    }
}

/// Simulate a calibration run.
pub fn simulate(sim: &Simulation) -> Result<SimulatedData> {
    sim.validate()?;
    let mut rng = Rng::new(sim.seed);
    let g = sim.g;
    let (block, g_assumed, mount) = draw_setup(sim, &mut rng);
    let mut samples = Vec::with_capacity(sim.plan.len() * sim.samples);
    let mut measured = Vec::with_capacity(sim.plan.len());
    for (s, n0) in sim.plan.unit_vectors().iter().enumerate() {
        let n = if sim.off_plan > 0.0 {
            Rotation3::new(rng.vector(sim.off_plan)) * n0
        } else {
            *n0
        };
        measured.push([n.x, n.y, n.z]);
        let nu = rng.vector(sim.stand_error) + mount;
        let e = Rotation3::new(-nu) * n;
        let clean = block.reading_v(&e, g);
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
