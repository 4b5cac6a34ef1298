//! Methods 2 and 3 (docs/method.md 10.3–10.5): the residual rows of the gyro fit.
//!
//! * A motion between two static poses: the gyro, corrected by the current matrix, is
//!   integrated across the motion; the first pose's measured vertical, carried into the second
//!   pose, is compared with the vertical measured there: d = Rᵀ n_from − n_to (3 rows).
//! * An annotated rotation about the vertical by a known angle α (or at a known rate): the
//!   integral of the corrected rate is compared with α times the measured vertical,
//!   e = M⁻¹ ∫u dt − α n, Ferraris's relation, in the basis (n, a, b) of the vertical: the
//!   angle row nᵀe (the scale) and the two axis rows aᵀe, bᵀe (the cross-axis terms); an
//!   error of the axis enters the axis rows only, to first order.
//!
//! For each row this module also gives its Jacobian in the nine entries of X_g, its
//! first-order error bound from the budget, the systematic columns of the bias and
//! g-sensitivity errors, and its white-noise covariance.

use crate::gyro::input::Span;
use crate::gyro::integrate::{
    M3, V3, from_m3, integrate_arrays, integrate_coarse, integrate_with_sensitivity, log_so3, mm,
    mv, skew, to_m3,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// One motion between two static poses, with its samples prepared.
#[derive(Debug, Clone)]
pub(crate) struct Motion {
    /// The static intervals it joins (indices into the statics, time order).
    pub from: usize,
    pub to: usize,
    pub span: Span,
    pub up_from: Vector3<f64>,
    pub up_to: Vector3<f64>,
    pub t: Vec<f64>,
    /// Raw reading minus bias minus g-sensitivity term, per sample.
    pub u: Vec<V3>,
    /// Corrected specific force per sample (accelerometer unit).
    pub f: Vec<V3>,
}

/// One annotated rotation, prepared.
#[derive(Debug, Clone)]
pub(crate) struct Rotation {
    pub span: Span,
    /// The expected angle about the vertical (rad).
    pub alpha: f64,
    /// The measured vertical (unit).
    pub up: Vector3<f64>,
    /// The rows' basis: the vertical and two unit vectors perpendicular to it (rows of the
    /// matrix).
    pub basis: Matrix3<f64>,
    pub t: Vec<f64>,
    pub u: Vec<V3>,
    pub f: Vec<V3>,
}

/// Trapezoidal weights of the samples at times `t`.
fn trapezoid_weights(t: &[f64]) -> Vec<f64> {
    let n = t.len();
    let mut w = vec![0.0; n];
    for k in 0..n.saturating_sub(1) {
        let h = 0.5 * (t[k + 1] - t[k]);
        w[k] += h;
        w[k + 1] += h;
    }
    w
}

/// The basis (n, a, b) of a vertical n: a ⊥ n from the axis least aligned with n, b = n × a.
pub(crate) fn vertical_basis(n: &Vector3<f64>) -> Matrix3<f64> {
    let k = (0..3)
        .min_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
        .expect("three axes");
    let a = n.cross(&Vector3::ith(k, 1.0)).normalize();
    let b = n.cross(&a);
    Matrix3::from_rows(&[n.transpose(), a.transpose(), b.transpose()])
}

impl Rotation {
    /// ∫ u dt (raw · s), trapezoidal.
    pub fn integral(&self) -> Vector3<f64> {
        trapezoid_weights(&self.t)
            .iter()
            .zip(&self.u)
            .map(|(w, u)| Vector3::from(*u) * *w)
            .sum()
    }

    /// The integral on every other sample (step doubling).
    fn integral_coarse(&self) -> Vector3<f64> {
        let n = self.t.len();
        let mut idx: Vec<usize> = (0..n).step_by(2).collect();
        if *idx.last().expect("nonempty") != n - 1 {
            idx.push(n - 1);
        }
        let t: Vec<f64> = idx.iter().map(|&i| self.t[i]).collect();
        trapezoid_weights(&t)
            .iter()
            .zip(&idx)
            .map(|(w, &i)| Vector3::from(self.u[i]) * *w)
            .sum()
    }

    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
    }
}

/// The budget of the rows, in the units the rows need.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowBudget {
    /// Noise bound per sample per axis (raw).
    pub noise_raw: f64,
    /// Unmodelled g-sensitivity bound (raw per g').
    pub unmodelled_g_raw: f64,
    /// g' (accelerometer unit).
    pub g: f64,
    /// Earth-rate remainder (rad/s) and whether it is horizontal only.
    pub earth: (f64, bool),
    /// Pose-direction error per component (rad).
    pub direction: f64,
    /// Rotation-axis error per component (rad).
    pub axis: f64,
    /// Error of a known rotation angle (rad).
    pub angle: f64,
    /// A given integration-error bound per motion (rad); `None`: from the data.
    pub integration: Option<f64>,
    /// White-noise standard deviation per axis (raw), for the standard errors.
    pub sigma_raw: Vector3<f64>,
}

/// The budget entries a row's bound is made of, in the order of [`Rows::beta_parts`]: the
/// sample noise (with the unmodelled g-sensitivity), the Earth-rate remainder, the integration
/// error, the pose directions and the known rotations' axes and angles.
pub(crate) const BETA_PARTS: [&str; 5] = [
    "sample noise",
    "Earth-rate remainder",
    "integration",
    "pose direction",
    "rotation axis and angle",
];

/// The rows at one matrix, with everything the guarantee needs.
#[derive(Debug, Clone)]
pub(crate) struct Rows {
    pub d: DVector<f64>,
    pub j: DMatrix<f64>,
    /// Per row, its first-order error bound.
    pub beta: Vec<f64>,
    /// Per row, the parts of its bound by budget entry ([`BETA_PARTS`]), summing to `beta`.
    pub beta_parts: Vec<[f64; BETA_PARTS.len()]>,
    /// The bias's systematic columns (three) and the g-sensitivity's (nine, row-major), per row.
    pub bias_columns: [Vec<f64>; 3],
    pub g_columns: Vec<Vec<f64>>,
    /// White-noise covariance of each block of three rows.
    pub cov: Vec<Matrix3<f64>>,
    /// Per motion: the integrated rotation and the integration-error bound (rad).
    pub motion_rotation: Vec<Matrix3<f64>>,
    pub motion_integration: Vec<f64>,
}

fn rates(u: &[V3], minv: &M3) -> Vec<V3> {
    u.iter().map(|v| mv(minv, v)).collect()
}

fn v(a: &V3) -> Vector3<f64> {
    Vector3::from(*a)
}

/// Residuals only (for the trial steps of the fit).
pub(crate) fn residuals(
    x: &Matrix3<f64>,
    scale: f64,
    motions: &[Motion],
    rotations: &[Rotation],
    vertical: Option<f64>,
) -> Option<DVector<f64>> {
    let minv = ((Matrix3::identity() + x) * scale).try_inverse()?;
    let minv_a = to_m3(&minv);
    let mut d = DVector::zeros(3 * (motions.len() + rotations.len()));
    let dvs = crate::numerics::parallel::map(motions, |mo| {
        let w = rates(&mo.u, &minv_a);
        let up = [mo.up_from.x, mo.up_from.y, mo.up_from.z];
        let r = from_m3(&integrate_arrays(&mo.t, &w, vertical.map(|om| (up, om))));
        r.transpose() * mo.up_from - mo.up_to
    });
    for (m, dv) in dvs.iter().enumerate() {
        d.fixed_rows_mut::<3>(3 * m).copy_from(dv);
    }
    let off = 3 * motions.len();
    for (k, ro) in rotations.iter().enumerate() {
        let e = minv * ro.integral() - ro.up * (ro.alpha + vertical.unwrap_or(0.0) * ro.duration());
        d.fixed_rows_mut::<3>(off + 3 * k)
            .copy_from(&(ro.basis * e));
    }
    Some(d)
}

/// One motion's three rows of [`analyse`]: the residual, the Jacobian and, with a budget,
/// the bound, its parts, the systematic columns and the covariance.
struct MotionRows {
    d: Vector3<f64>,
    j: [[f64; 9]; 3],
    r: Matrix3<f64>,
    integration: f64,
    beta: [f64; 3],
    beta_parts: [[f64; BETA_PARTS.len()]; 3],
    /// Per bias entry a, the column's three rows.
    bias: [[f64; 3]; 3],
    /// Per g-sensitivity entry 3a + b, the column's three rows.
    g: [[f64; 3]; 9],
    cov: Matrix3<f64>,
}

fn motion_rows(
    mo: &Motion,
    minv_a: &M3,
    bmat_a: &M3,
    budget: Option<&RowBudget>,
    vertical: Option<f64>,
) -> MotionRows {
    let mut coef: Vec<M3> = Vec::new();
    let mut ups: Vec<V3> = Vec::new();
    let mut scratch = Vec::new();
    let w = rates(&mo.u, minv_a);
    let up = [mo.up_from.x, mo.up_from.y, mo.up_from.z];
    let r = from_m3(&integrate_with_sensitivity(
        &mo.t,
        &w,
        up,
        vertical,
        &mut coef,
        &mut ups,
        &mut scratch,
    ));
    let p = r.transpose() * mo.up_from;
    let mut out = MotionRows {
        d: p - mo.up_to,
        j: [[0.0; 9]; 3],
        r,
        integration: 0.0,
        beta: [0.0; 3],
        beta_parts: [[0.0; BETA_PARTS.len()]; 3],
        bias: [[0.0; 3]; 3],
        g: [[0.0; 3]; 9],
        cov: Matrix3::zeros(),
    };
    let px = skew(&p);
    // ∂ε/∂X_ab = −(K_b B)[:, a], K_b = Σ_i ω̂_i[b] C_i.
    let mut kb = [[[0.0; 3]; 3]; 3];
    for (c, wi) in coef.iter().zip(&w) {
        for b in 0..3 {
            for i in 0..3 {
                for q in 0..3 {
                    kb[b][i][q] += c[i][q] * wi[b];
                }
            }
        }
    }
    for a in 0..3 {
        for b in 0..3 {
            let kbb = from_m3(&mm(&kb[b], bmat_a));
            let dd = px * (-kbb.column(a));
            for c in 0..3 {
                out.j[c][3 * a + b] = dd[c];
            }
        }
    }
    let Some(bud) = budget else {
        return out;
    };
    // Rate errors: noise and unmodelled g-sensitivity (raw, through M⁻¹), Earth rate.
    let mut e_bound = [0.0; 3];
    let mut e_noise = [0.0; 3];
    let mut e_earth = [0.0; 3];
    let mut sum_cm = [[0.0; 3]; 3];
    let mut f_cm = [[[0.0; 3]; 3]; 3];
    let mut c_cov = [[0.0; 3]; 3];
    let sig2 = [
        bud.sigma_raw.x * bud.sigma_raw.x,
        bud.sigma_raw.y * bud.sigma_raw.y,
        bud.sigma_raw.z * bud.sigma_raw.z,
    ];
    let (rem, horizontal) = bud.earth;
    for (i, c) in coef.iter().enumerate() {
        let cm = mm(c, minv_a);
        let fi = mo.f[i];
        let per_sample = bud.noise_raw
            + bud.unmodelled_g_raw * (fi[0].abs() + fi[1].abs() + fi[2].abs()) / bud.g;
        let ni = ups[i];
        for k in 0..3 {
            let row = cm[k];
            let l1 = row[0].abs() + row[1].abs() + row[2].abs();
            // The Earth-rate remainder: any vector of length rem, or a horizontal one
            // (perpendicular to the carried vertical) with a latitude.
            let crow = c[k];
            let mut e2 = crow[0] * crow[0] + crow[1] * crow[1] + crow[2] * crow[2];
            if horizontal {
                let dot = crow[0] * ni[0] + crow[1] * ni[1] + crow[2] * ni[2];
                e2 = (e2 - dot * dot).max(0.0);
            }
            e_bound[k] += l1 * per_sample + e2.sqrt() * rem;
            e_noise[k] += l1 * per_sample;
            e_earth[k] += e2.sqrt() * rem;
            for q in 0..3 {
                sum_cm[k][q] += row[q];
                for b in 0..3 {
                    f_cm[b][k][q] += row[q] * fi[b];
                }
            }
            for q in 0..3 {
                c_cov[k][q] += row[0] * sig2[0] * cm[q][0]
                    + row[1] * sig2[1] * cm[q][1]
                    + row[2] * sig2[2] * cm[q][2];
            }
        }
    }
    let integration = match bud.integration {
        Some(val) => Vector3::repeat(val),
        None => {
            let coarse = from_m3(&integrate_coarse(&mo.t, &w, vertical.map(|om| (up, om))));
            log_so3(&(r.transpose() * coarse)).abs()
        }
    };
    out.integration = integration.amax();
    let e_bound = Vector3::from(e_bound) + integration;
    for c in 0..3 {
        let mut b = 0.0;
        let mut parts = [0.0; BETA_PARTS.len()];
        for k in 0..3 {
            let a = px[(c, k)].abs();
            b += a * e_bound[k];
            parts[0] += a * e_noise[k];
            parts[1] += a * e_earth[k];
            parts[2] += a * integration[k];
        }
        parts[3] = bud.direction * (r.column(c).abs().sum() + 1.0);
        b += parts[3];
        out.beta[c] = b.max(1e-300);
        out.beta_parts[c] = parts;
    }
    let sum_cm = from_m3(&sum_cm);
    for a in 0..3 {
        let col = -(px * sum_cm.column(a));
        for c in 0..3 {
            out.bias[a][c] = col[c];
        }
        for b in 0..3 {
            let col = -(px * from_m3(&f_cm[b]).column(a));
            for c in 0..3 {
                out.g[3 * a + b][c] = col[c];
            }
        }
    }
    out.cov = px * from_m3(&c_cov) * px.transpose();
    out
}

/// Everything at one matrix I + X (docs/method.md (10.6), (10.10)): the residuals and their
/// Jacobian in the entries of X (column 3a + b is X_ab), and with a budget the rows' bounds,
/// the systematic columns of the bias and g-sensitivity errors and the white-noise
/// covariances. `vertical` is the vertical Earth rate removed (rad/s), with a latitude.
pub(crate) fn analyse(
    x: &Matrix3<f64>,
    scale: f64,
    motions: &[Motion],
    rotations: &[Rotation],
    budget: Option<&RowBudget>,
    vertical: Option<f64>,
) -> Option<Rows> {
    let ip = Matrix3::identity() + x;
    let bmat = ip.try_inverse()?;
    let minv = bmat / scale;
    let n_rows = 3 * (motions.len() + rotations.len());
    let mut d = DVector::zeros(n_rows);
    let mut j = DMatrix::zeros(n_rows, 9);
    let mut beta = vec![0.0; n_rows];
    let mut beta_parts = vec![[0.0; BETA_PARTS.len()]; n_rows];
    let mut bias_columns: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n_rows]);
    let mut g_columns = vec![vec![0.0; n_rows]; 9];
    let mut cov = Vec::with_capacity(motions.len() + rotations.len());
    let mut motion_rotation = Vec::with_capacity(motions.len());
    let mut motion_integration = Vec::with_capacity(motions.len());
    let minv_a = to_m3(&minv);
    let bmat_a = to_m3(&bmat);
    // Each motion's rows on their own (in parallel over the cores), placed in order.
    let parts: Vec<MotionRows> = crate::numerics::parallel::map(motions, |mo| {
        motion_rows(mo, &minv_a, &bmat_a, budget, vertical)
    });
    for (m, part) in parts.into_iter().enumerate() {
        d.fixed_rows_mut::<3>(3 * m).copy_from(&part.d);
        for c in 0..3 {
            for k in 0..9 {
                j[(3 * m + c, k)] = part.j[c][k];
            }
        }
        motion_rotation.push(part.r);
        motion_integration.push(part.integration);
        if budget.is_none() {
            continue;
        }
        for c in 0..3 {
            beta[3 * m + c] = part.beta[c];
            beta_parts[3 * m + c] = part.beta_parts[c];
            for a in 0..3 {
                bias_columns[a][3 * m + c] = part.bias[a][c];
            }
            for k in 0..9 {
                g_columns[k][3 * m + c] = part.g[k][c];
            }
        }
        cov.push(part.cov);
    }
    let off = 3 * motions.len();
    for (k, ro) in rotations.iter().enumerate() {
        let wint = ro.integral();
        let what = minv * wint;
        let expected = ro.alpha + vertical.unwrap_or(0.0) * ro.duration();
        let q = ro.basis;
        let e = q * (what - ro.up * expected);
        d.fixed_rows_mut::<3>(off + 3 * k).copy_from(&e);
        // ∂e/∂X_ab = −Q B[:, a] ŵ[b].
        let qb = q * bmat;
        for a in 0..3 {
            for b in 0..3 {
                let de = -qb.column(a) * what[b];
                for c in 0..3 {
                    j[(off + 3 * k + c, 3 * a + b)] = de[c];
                }
            }
        }
        let Some(bud) = budget else { continue };
        let tw = trapezoid_weights(&ro.t);
        let duration = ro.duration();
        let mut fsum = Vector3::zeros();
        let mut g_abs = 0.0;
        for (wi, fi) in tw.iter().zip(&ro.f) {
            fsum += v(fi) * *wi;
            g_abs += wi * (v(fi) / bud.g).abs().sum();
        }
        let qm = q * minv;
        let integration = match bud.integration {
            Some(v) => Vector3::repeat(v),
            None => (qm * (ro.integral_coarse() - wint)).abs(),
        };
        let (rem, _) = bud.earth;
        for c in 0..3 {
            let noise =
                qm.row(c).abs().sum() * (duration * bud.noise_raw + bud.unmodelled_g_raw * g_abs);
            // The angle row carries the error of the known angle; the axis rows the axis's.
            let known = if c == 0 {
                bud.angle
            } else {
                expected.abs() * bud.axis
            };
            let b = noise + duration * rem + integration[c] + known;
            beta[off + 3 * k + c] = b.max(1e-300);
            beta_parts[off + 3 * k + c] = [noise, duration * rem, integration[c], 0.0, known];
        }
        for a in 0..3 {
            let col = -(qm.column(a) * duration);
            for c in 0..3 {
                bias_columns[a][off + 3 * k + c] = col[c];
            }
            for b in 0..3 {
                let col = -(qm.column(a) * fsum[b]);
                for c in 0..3 {
                    g_columns[3 * a + b][off + 3 * k + c] = col[c];
                }
            }
        }
        let sig2 = Matrix3::from_diagonal(&bud.sigma_raw.component_mul(&bud.sigma_raw));
        let s2: f64 = tw.iter().map(|w| w * w).sum();
        cov.push(qm * sig2 * qm.transpose() * s2);
    }
    Some(Rows {
        d,
        j,
        beta,
        beta_parts,
        bias_columns,
        g_columns,
        cov,
        motion_rotation,
        motion_integration,
    })
}
