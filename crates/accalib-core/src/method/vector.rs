//! The vector measurement beside the norm, in one minimax estimator (docs/method.md 4.11, 4.12,
//! 5.6).
//!
//! With the stand's directions n_s known to within ν̄, the corrected reading itself is a
//! measurement: in stand coordinates, at an estimate (P̂, Δ̃̂, R̂),
//!
//! v_s = R̂ᵀ P̂⁻¹(Ã_s − Δ̃̂) − n_s = V(n_s) (q; ω) + second order + stand error + noise,
//!
//! three rows per position, linear in the nine parameters q of the norm measurement and in the
//! remaining rotation ω of the block's computational frame Op* against the stand (the
//! mounting rotation R̂ is its running estimate). The minimax LP of docs/method.md (4.1) takes
//! the norm rows (error bound: the noise) and the vector rows (noise plus ν̄) together, each
//! row with its own bound, over the twelve unknowns: with a rough stand the vector rows get no
//! weight, with a precise one they carry the skew angles and the scale errors.
//!
//! Entry points: [`MixedEstimator::build`], [`Carrier`], [`vector_regressor`].

use crate::error::{Error, Result};
use crate::method::iterate::{IterationOptions, StopRule, update_from_q};
use crate::method::observe::Observations;
use crate::method::param::{PARAM_COUNT, Param, SKEW_PAIRS, norm_measurement, regressor};
use crate::method::result::{
    Fit, IterationRecord, METHOD_RANGE, Parameters, PositionResidual, model_from_normalised,
};
use crate::numerics::linalg::DenseMatrix;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// The unknowns of the mixed estimator: the nine parameters q and the remaining rotation ω.
pub const MIXED_COUNT: usize = PARAM_COUNT + 3;

/// A mixed LP is tried only when the stand error is at most this many times the largest noise
/// bound, or when it could identify what the norm rows cannot (docs/method.md 4.12): beyond
/// it a vector row's error exceeds the norm rows' by so much that it cannot lower any bound.
pub const VECTOR_SCREEN: f64 = 10.0;

/// A parameter the norm rows do not identify is taken from the vector rows only when their
/// guaranteed LP bound is below this fraction of the bound the prior already implies
/// (docs/method.md 4.12): on a rough stand the six faces then report what the norm reports.
pub const VECTOR_USEFUL: f64 = 0.25;

/// Which measurements carried a parameter (its LP weights, docs/method.md 4.12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Carrier {
    /// The norm measurements alone (the vector rows' share of the guaranteed error below 1 %).
    Norm,
    /// The vector measurements alone (the norm rows' share below 1 %).
    Vector,
    /// Both (written `norm+vector`).
    #[serde(rename = "norm+vector")]
    Both,
}

impl Carrier {
    /// The spelling in reports and files.
    pub fn as_str(self) -> &'static str {
        match self {
            Carrier::Norm => "norm",
            Carrier::Vector => "vector",
            Carrier::Both => "norm+vector",
        }
    }
}

/// The rotation of the block's computational frame Op* against the stand (docs/method.md
/// 4.12): the true direction of the specific force in Op* is R n_s, n_s the stand's, up to
/// each position's own stand error. Identified only by the vector measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MountingRotation {
    /// The rotation vector (axis times angle, rad) of R.
    pub rotation_vector: [f64; 3],
    /// R, row-major.
    pub matrix: [[f64; 3]; 3],
    /// The guaranteed bound on the angle between R and the true rotation (rad), when there is
    /// a guarantee.
    #[serde(default)]
    pub half_width_rad: Option<f64>,
}

impl MountingRotation {
    /// From the rotation matrix and the bound on its error angle.
    pub(crate) fn of(r: &Matrix3<f64>, half_width_rad: Option<f64>) -> MountingRotation {
        let v = Rotation3::from_matrix_unchecked(*r).scaled_axis();
        MountingRotation {
            rotation_vector: [v.x, v.y, v.z],
            matrix: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
            half_width_rad,
        }
    }
}

/// The three vector rows of one position (docs/method.md 4.11): coefficient of unknown c
/// (q order, then ω) in component k of v = Y n + b + ω × n, with q = (b, Y_11, Y_22, Y_33,
/// 2Y_12, 2Y_13, 2Y_23).
pub fn vector_regressor(n: &[f64; 3]) -> [[f64; MIXED_COUNT]; 3] {
    let mut r = [[0.0; MIXED_COUNT]; 3];
    for k in 0..3 {
        r[k][k] = 1.0;
        r[k][3 + k] = n[k];
    }
    for (p, &(i, l)) in SKEW_PAIRS.iter().enumerate() {
        r[i][6 + p] = 0.5 * n[l];
        r[l][6 + p] = 0.5 * n[i];
    }
    // ω × n = −[n×] ω.
    let cross = [[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]];
    for k in 0..3 {
        for c in 0..3 {
            r[k][PARAM_COUNT + c] = -cross[k][c];
        }
    }
    r
}

/// The mixed estimator: θ̂ = E y with y = (z_1..z_N, v_1, …, v_N) (norm rows first, then three
/// vector rows per position), E (12 × 4N) unbiased, E R = I, for the stacked regressor R.
#[derive(Debug, Clone, PartialEq)]
pub struct MixedEstimator {
    /// E, 12 × 4N.
    pub(crate) matrix: DenseMatrix,
    /// R, 4N × 12: H(n_s) (zero on ω) over V(n_s).
    pub(crate) regressor: DenseMatrix,
    /// The stand's directions n_s.
    pub(crate) directions: Vec<Vector3<f64>>,
    /// Which measurements carried each parameter.
    pub carried: [Carrier; PARAM_COUNT],
    /// The LP's guaranteed value per unknown for the budget it was built with (noise and
    /// stand error only, docs/method.md 4.12), in q coordinates; the mounting rotation last.
    pub lp_bounds: [f64; MIXED_COUNT],
}

/// The error bounds of the rows for per-position noise bounds and a stand error ν̄: norm row
/// Σ_k |n_k| δ̄_k; vector row k: δ̄_k + ν̄ Σ_{l≠k} |n_l| + 1.5 ν̄² ‖n‖₁ (docs/method.md 4.11).
pub(crate) fn row_bounds(dirs: &[Vector3<f64>], noise: &[[f64; 3]], stand: f64) -> Vec<f64> {
    let n = dirs.len();
    let mut w = vec![0.0; 4 * n];
    for s in 0..n {
        let a = dirs[s].abs();
        w[s] = (0..3).map(|k| a[k] * noise[s][k]).sum();
        for k in 0..3 {
            w[n + 3 * s + k] =
                noise[s][k] + stand * (a.sum() - a[k]) + 1.5 * stand * stand * a.sum();
        }
    }
    w
}

/// The stacked regressor R (4N × 12).
pub(crate) fn stacked_regressor(dirs: &[Vector3<f64>]) -> DenseMatrix {
    let n = dirs.len();
    let mut r = DenseMatrix::zeros(4 * n, MIXED_COUNT);
    for (s, d) in dirs.iter().enumerate() {
        let h = regressor(d);
        for (j, v) in h.iter().enumerate() {
            r.set(s, j, *v);
        }
        let v = vector_regressor(&[d.x, d.y, d.z]);
        for k in 0..3 {
            for c in 0..MIXED_COUNT {
                r.set(n + 3 * s + k, c, v[k][c]);
            }
        }
    }
    r
}

impl MixedEstimator {
    /// The minimax estimator over norm and vector rows (docs/method.md (4.12)) for the stand's
    /// directions, per-position per-axis noise bounds (g') and the stand error ν̄ (rad).
    pub fn build(
        directions: &[[f64; 3]],
        noise: &[[f64; 3]],
        stand: f64,
    ) -> Result<MixedEstimator> {
        let d: Vec<Vector3<f64>> = directions.iter().map(|n| Vector3::from(*n)).collect();
        Self::build_v(&d, noise, stand)
    }

    pub(crate) fn build_v(
        dirs: &[Vector3<f64>],
        noise: &[[f64; 3]],
        stand: f64,
    ) -> Result<MixedEstimator> {
        let n = dirs.len();
        if noise.len() != n {
            return Err(Error::CountMismatch {
                what: "number of noise bounds".into(),
                expected: n,
                found: noise.len(),
                hint: "give one noise bound per position".into(),
            });
        }
        if !(stand.is_finite() && stand >= 0.0) {
            return Err(Error::InvalidOption {
                option: "stand_error".into(),
                reason: format!("must be a non-negative number of radians, got {stand}"),
            });
        }
        let reg = stacked_regressor(dirs);
        let w = row_bounds(dirs, noise, stand);
        // Scale-free LP: weights relative to the largest.
        let wmax = w.iter().copied().fold(0.0f64, f64::max);
        if !(wmax > 0.0) {
            return Err(Error::InvalidOption {
                option: "noise".into(),
                reason: "the row error bounds are zero; give a positive noise bound".into(),
            });
        }
        let ws: Vec<f64> = w.iter().map(|v| v / wmax).collect();
        let cols: Vec<usize> = (0..MIXED_COUNT).collect();
        let rows = 4 * n;
        let mut l = DenseMatrix::zeros(MIXED_COUNT, rows);
        let mut lp_bounds = [0.0; MIXED_COUNT];
        let mut carried = [Carrier::Norm; PARAM_COUNT];
        for j in 0..MIXED_COUNT {
            let what = if j < PARAM_COUNT {
                format!(
                    "the mixed (norm and vector) estimator of {}",
                    Param::ALL[j].name()
                )
            } else {
                format!(
                    "the mixed estimator of mounting rotation component {}",
                    j - PARAM_COUNT + 1
                )
            };
            let (wts, _, value, _, _) =
                crate::method::minimax::solve_one(&reg, &cols, j, &ws, &[], &what).map_err(
                    |_| Error::NotIdentifiable {
                        parameters: vec![what.clone()],
                        reason: "the norm and vector rows together do not determine it; the directions must include each axis up and down".into(),
                    },
                )?;
            lp_bounds[j] = value * wmax;
            if j < PARAM_COUNT {
                let norm: f64 = (0..n).map(|s| wts[s].abs() * ws[s]).sum();
                let vect: f64 = (n..rows).map(|s| wts[s].abs() * ws[s]).sum();
                carried[j] = if vect <= 0.01 * (norm + vect) {
                    Carrier::Norm
                } else if norm <= 0.01 * (norm + vect) {
                    Carrier::Vector
                } else {
                    Carrier::Both
                };
            }
            l.data[j * rows..(j + 1) * rows].copy_from_slice(&wts);
        }
        // Exact unbiasedness after thresholding: E = (L R)⁻¹ L.
        let lr = l.matmul(&reg);
        let e = lr.solve(&l).ok_or_else(|| Error::NotIdentifiable {
            parameters: Param::ALL.iter().map(|p| p.name().to_string()).collect(),
            reason: "the mixed estimator's L R is singular for these directions".into(),
        })?;
        Ok(MixedEstimator {
            matrix: e,
            regressor: reg,
            directions: dirs.to_vec(),
            carried,
            lp_bounds,
        })
    }

    /// θ̂ = E y.
    pub(crate) fn apply(&self, y: &[f64]) -> [f64; MIXED_COUNT] {
        let n = self.matrix.cols;
        std::array::from_fn(|j| {
            self.matrix.data[j * n..(j + 1) * n]
                .iter()
                .zip(y)
                .map(|(a, b)| a * b)
                .sum()
        })
    }

    /// Number of positions.
    pub fn positions(&self) -> usize {
        self.directions.len()
    }

    /// The weights of unknown `j` (0–8 the parameters in q order, 9–11 the mounting rotation):
    /// row j of E, the N norm rows first, then three vector rows per position. `None` for
    /// j ≥ 12.
    pub fn weights(&self, j: usize) -> Option<&[f64]> {
        (j < MIXED_COUNT).then(|| self.matrix.row(j))
    }

    /// The measurements at an estimate: the norm rows ẑ_s and the vector rows
    /// v_s = R̂ᵀ ĉ_s − n_s, ĉ_s = P̂⁻¹(Ã_s − Δ̃̂) (docs/method.md 4.11).
    pub(crate) fn measurements(
        &self,
        a: &[Vector3<f64>],
        p: &Matrix3<f64>,
        d: &Vector3<f64>,
        r: &Matrix3<f64>,
    ) -> Option<Vec<f64>> {
        let u = p.try_inverse()?;
        let n = a.len();
        let mut y = vec![0.0; 4 * n];
        for (s, a_s) in a.iter().enumerate() {
            let c = u * (a_s - d);
            y[s] = norm_measurement(&c);
            let v = r.transpose() * c - self.directions[s];
            for k in 0..3 {
                y[n + 3 * s + k] = v[k];
            }
        }
        Some(y)
    }
}

/// T_R q = (Rᵀb, RᵀYR) in q coordinates (docs/method.md 4.9): H(R m) q = H(m) T_R q.
pub(crate) fn rotate_q(r: &Matrix3<f64>, q: &[f64; PARAM_COUNT]) -> [f64; PARAM_COUNT] {
    let (b, y) = split_y(q);
    let b2 = r.transpose() * b;
    let y2 = r.transpose() * y * r;
    join_y(&b2, &y2)
}

fn split_y(q: &[f64; PARAM_COUNT]) -> (Vector3<f64>, Matrix3<f64>) {
    let b = Vector3::new(q[0], q[1], q[2]);
    let mut y = Matrix3::zeros();
    for i in 0..3 {
        y[(i, i)] = q[3 + i];
    }
    for (p, &(i, l)) in SKEW_PAIRS.iter().enumerate() {
        y[(i, l)] = 0.5 * q[6 + p];
        y[(l, i)] = 0.5 * q[6 + p];
    }
    (b, y)
}

fn join_y(b: &Vector3<f64>, y: &Matrix3<f64>) -> [f64; PARAM_COUNT] {
    let mut q = [0.0; PARAM_COUNT];
    for i in 0..3 {
        q[i] = b[i];
        q[3 + i] = y[(i, i)];
    }
    for (p, &(i, l)) in SKEW_PAIRS.iter().enumerate() {
        q[6 + p] = y[(i, l)] + y[(l, i)];
    }
    q
}

/// The matrix of T_R (9 × 9) as an array of columns' images: row k, column m.
pub(crate) fn rotation_matrix_q(r: &Matrix3<f64>) -> [[f64; PARAM_COUNT]; PARAM_COUNT] {
    let mut t = [[0.0; PARAM_COUNT]; PARAM_COUNT];
    for m in 0..PARAM_COUNT {
        let mut e = [0.0; PARAM_COUNT];
        e[m] = 1.0;
        let img = rotate_q(r, &e);
        for k in 0..PARAM_COUNT {
            t[k][m] = img[k];
        }
    }
    t
}

/// A fit of the mixed iteration and its mounting rotation estimate R̂ (Op* against the stand:
/// the true direction in Op* is R̂ n_s up to the stand error).
#[derive(Debug, Clone)]
pub(crate) struct MixedFit {
    pub fit: Fit,
    pub rotation: Matrix3<f64>,
}

/// The iteration of docs/method.md 5.2 with the mixed estimator (docs/method.md 5.6): each step
/// estimates θ̂ = E y at the current (P̂, Δ̃̂, R̂), turns the stand-coordinate q back into Op*
/// (q = T_R̂⁻¹ q^st), updates P̂ and Δ̃̂ exactly as the norm iteration does, and turns R̂ by the
/// remaining rotation: R̂ ← exp([R̂ω̂×]) R̂.
pub(crate) fn iterate_mixed(
    obs: &Observations,
    est: &MixedEstimator,
    options: &IterationOptions,
) -> Result<MixedFit> {
    options.validate()?;
    let g = obs.g();
    let a = obs.normalised_readings();
    let n = a.len();
    let mut p = Matrix3::identity();
    let mut d = Vector3::zeros();
    let mut r = Matrix3::identity();
    let mut records: Vec<IterationRecord> = Vec::new();
    let mut rule = StopRule::new(options);
    let identified = [true; PARAM_COUNT];
    for m in 1..=options.max_iterations {
        let diverged = |upd: f64| Error::Diverged {
            iteration: m,
            update: upd,
            range: METHOD_RANGE,
        };
        let y = est
            .measurements(&a, &p, &d, &r)
            .ok_or_else(|| diverged(f64::INFINITY))?;
        let theta = est.apply(&y);
        let q_st: [f64; PARAM_COUNT] = std::array::from_fn(|j| theta[j]);
        // q̃ = T_R̂⁻¹ q^st = T_{R̂ᵀ} q^st.
        let q = rotate_q(&r.transpose(), &q_st);
        let omega = r * Vector3::new(theta[9], theta[10], theta[11]);
        let (p_new, d_new) = update_from_q(options.update, &p, &d, &q, m)?;
        let r_new = Rotation3::new(omega).into_inner() * r;
        let update = (p_new - p).amax().max((d_new - d).amax()).max(omega.amax());
        let z_rms = ((0..n).map(|s| y[s] * y[s]).sum::<f64>() / n as f64).sqrt();
        let model = model_from_normalised(&p_new, &d_new, g, m)?;
        records.push(IterationRecord {
            iteration: m,
            update,
            z_rms,
            parameters: Parameters::of(&model, &identified),
            model,
        });
        if (p_new - Matrix3::identity()).amax() > METHOD_RANGE
            || d_new.amax() > METHOD_RANGE
            || omega.amax() > METHOD_RANGE
        {
            return Err(diverged(update));
        }
        let done = rule.after(m, update)?;
        p = p_new;
        d = d_new;
        r = r_new;
        if done {
            break;
        }
    }
    let model = model_from_normalised(&p, &d, g, records.len())?;
    let y = est.measurements(&a, &p, &d, &r).ok_or(Error::Diverged {
        iteration: records.len(),
        update: f64::INFINITY,
        range: METHOD_RANGE,
    })?;
    let theta = est.apply(&y);
    let u = p.try_inverse().unwrap_or_else(Matrix3::identity);
    let residuals = a
        .iter()
        .enumerate()
        .map(|(s, a_s)| {
            let fitted: f64 = (0..MIXED_COUNT)
                .map(|c| est.regressor.get(s, c) * theta[c])
                .sum();
            PositionResidual {
                position: obs.positions()[s].position,
                norm_error_before: a_s.norm() - 1.0,
                norm_error_after: (u * (a_s - d)).norm() - 1.0,
                fit_residual: y[s] - fitted,
                bound: None,
                drop_one: None,
                drop_one_bound: None,
            }
        })
        .collect();
    Ok(MixedFit {
        fit: Fit {
            parameters: Parameters::of(&model, &identified),
            model,
            identified,
            estimator: crate::method::estimate::Estimator::Minimax,
            iterations: records,
            stop: rule.stop,
            residuals,
            plan: obs.plan().name().to_string(),
            g,
        },
        rotation: r,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::plan::Plan;

    #[test]
    fn vector_rows_are_the_linear_model() {
        // v = Y n + b + ω × n for a random small Y, b, ω.
        let n = Vector3::new(0.3, -0.5, 0.81).normalize();
        let q = [1e-3, -2e-3, 3e-3, 4e-3, -5e-3, 6e-3, 7e-3, -8e-3, 9e-3];
        let w = Vector3::new(1e-3, 2e-3, -3e-3);
        let (b, y) = split_y(&q);
        let v = y * n + b + w.cross(&n);
        let r = vector_regressor(&[n.x, n.y, n.z]);
        for k in 0..3 {
            let lin: f64 = (0..PARAM_COUNT).map(|c| r[k][c] * q[c]).sum::<f64>()
                + (0..3).map(|c| r[k][9 + c] * w[c]).sum::<f64>();
            assert!((lin - v[k]).abs() < 1e-15, "{k}: {lin} vs {}", v[k]);
        }
    }

    #[test]
    fn rotation_of_q_matches_the_norm_regressor() {
        let r = Rotation3::new(Vector3::new(0.1, -0.2, 0.05)).into_inner();
        let q = [1e-3, -2e-3, 3e-3, 4e-3, -5e-3, 6e-3, 7e-3, -8e-3, 9e-3];
        let m = Vector3::new(0.2, 0.7, -0.3).normalize();
        let lhs: f64 = regressor(&(r * m)).iter().zip(&q).map(|(a, b)| a * b).sum();
        let tq = rotate_q(&r, &q);
        let rhs: f64 = regressor(&m).iter().zip(&tq).map(|(a, b)| a * b).sum();
        assert!((lhs - rhs).abs() < 1e-15);
    }

    #[test]
    fn six_faces_on_a_precise_stand_identify_everything_with_the_vector_rows() {
        let plan = Plan::six();
        let dirs = plan.unit_vectors().to_vec();
        let noise = vec![[1e-5; 3]; 6];
        let e = MixedEstimator::build_v(&dirs, &noise, 1e-6).unwrap();
        let eh = e.matrix.matmul(&e.regressor);
        for i in 0..MIXED_COUNT {
            for j in 0..MIXED_COUNT {
                let t = if i == j { 1.0 } else { 0.0 };
                assert!((eh.get(i, j) - t).abs() < 1e-12);
            }
        }
        for p in 6..9 {
            assert_eq!(e.carried[p], Carrier::Vector, "{p}");
            // skew cross term 2Y_ij from two half-differences: 2(δ̄ + 2ν̄) at most.
            assert!(
                e.lp_bounds[p] < 2.0 * (1e-5 + 2e-6) * 1.0001,
                "{}",
                e.lp_bounds[p]
            );
        }
        // On a rough stand the vector rows give the biases and scales nothing.
        let rough = MixedEstimator::build_v(&dirs, &noise, 0.0175).unwrap();
        for j in 0..6 {
            assert_eq!(rough.carried[j], Carrier::Norm, "{j}");
            assert!(
                (rough.lp_bounds[j] - 1e-5).abs() < 1e-10,
                "{}",
                rough.lp_bounds[j]
            );
        }
    }

    #[test]
    fn bad_inputs_are_refused() {
        let plan = Plan::six();
        let dirs = plan.unit_vectors().to_vec();
        let e = MixedEstimator::build_v(&dirs, &[[1e-5; 3]; 5], 1e-6).unwrap_err();
        assert!(e.to_string().contains("noise"), "{e}");
        let e = MixedEstimator::build_v(&dirs, &[[1e-5; 3]; 6], -1.0).unwrap_err();
        assert!(e.to_string().contains("stand_error"), "{e}");
    }
}
