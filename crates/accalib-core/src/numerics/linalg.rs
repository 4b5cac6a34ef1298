//! Linear-algebra glue: SPD square roots and the Lyapunov solve of docs/method.md 5.3 (nalgebra, fixed
//! size), and the dynamically sized rank-revealing work on regressors of any plan (faer).
//!
//! Entry points: [`spd_sqrt`], [`lyapunov_symmetric`], [`geometric_mean_update`],
//! [`DenseMatrix`] with [`DenseMatrix::truncated_pinv`] and [`DenseMatrix::singular_values`].
//! No faer type crosses this module's boundary.

use nalgebra::{Matrix3, SymmetricEigen};

/// Symmetrise a 3×3 matrix: ½(A + Aᵀ).
pub fn symmetrize(a: &Matrix3<f64>) -> Matrix3<f64> {
    (a + a.transpose()) * 0.5
}

/// The SPD square root of a symmetric positive definite matrix, by eigen-decomposition
/// (docs/method.md 8: use `eigh` for square roots). Returns `None` if an eigenvalue is not positive.
pub fn spd_sqrt(a: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    near_identity_sqrt(a).or_else(|| spd_sqrt_eigen(a))
}

/// The square root of a symmetric A = I + E with ‖E‖∞ < ¼ (every matrix the iteration takes
/// the root of, docs/method.md 5.3): the Taylor start I + E/2 − E²/8 (error below ‖E‖³/16),
/// then Newton steps R ← ½(R + R⁻¹A), which converge quadratically because every iterate is a
/// polynomial in A and commutes with it. `None` (use the eigen-decomposition) when A is
/// farther from I or the steps do not settle to rounding within four steps.
fn near_identity_sqrt(a: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let a = symmetrize(a);
    let e = a - Matrix3::identity();
    let size = e
        .row_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !(size < 0.25) {
        return None;
    }
    let mut r = Matrix3::identity() + e * 0.5 - e * e * 0.125;
    let scale = a.amax();
    for _ in 0..4 {
        let next = symmetrize(&((r + r.try_inverse()? * a) * 0.5));
        let change = (next - r).amax();
        r = next;
        if change <= 4.0 * f64::EPSILON * scale {
            return Some(r);
        }
    }
    ((r * r - a).amax() <= 8.0 * f64::EPSILON * scale).then_some(r)
}

/// [`spd_sqrt`] by the symmetric eigen-decomposition, for any SPD matrix.
fn spd_sqrt_eigen(a: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let e = SymmetricEigen::new(symmetrize(a));
    if e.eigenvalues.iter().any(|&l| !(l > 0.0) || !l.is_finite()) {
        return None;
    }
    let d = Matrix3::from_diagonal(&e.eigenvalues.map(f64::sqrt));
    let r = symmetrize(&(e.eigenvectors * d * e.eigenvectors.transpose()));
    // One Newton step R ← ½(R + R⁻¹A) removes the eigen-decomposition's rounding (quadratic
    // convergence from a start accurate to a few ulp).
    match r.try_inverse() {
        Some(ri) => Some(symmetrize(&((r + ri * a) * 0.5))),
        None => Some(r),
    }
}

/// The unique symmetric solution Z of U Z + Z U = W for symmetric positive definite U
/// (docs/method.md (5.1), 5.3): Z = V [(VᵀWV)_ij / (λ_i + λ_j)] Vᵀ with U = V Λ Vᵀ.
/// Returns `None` when U is not positive definite (λ_i + λ_j ≤ 0).
pub fn lyapunov_symmetric(u: &Matrix3<f64>, w: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let e = SymmetricEigen::new(symmetrize(u));
    let v = e.eigenvectors;
    let lam = e.eigenvalues;
    if lam.iter().any(|&l| !(l > 0.0)) {
        return None;
    }
    let mut t = v.transpose() * symmetrize(w) * v;
    for i in 0..3 {
        for j in 0..3 {
            t[(i, j)] /= lam[i] + lam[j];
        }
    }
    Some(symmetrize(&(v * t * v.transpose())))
}

/// The exact (non-linearised) update of docs/method.md (5.2) generalised as in docs/method.md 8:
/// given the previous symmetric estimate P_prev and the quadratic form K seen through the
/// correction U = P_prev⁻¹, the new P solving P U² P = K is P_prev (U K U)^{1/2} P_prev.
pub fn geometric_mean_update(p_prev: &Matrix3<f64>, k: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let u = p_prev.try_inverse()?;
    let inner = spd_sqrt(&symmetrize(&(u * k * u)))?;
    Some(symmetrize(&(p_prev * inner * p_prev)))
}

/// A small row-major dense matrix used for regressors and estimator matrices of any plan.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseMatrix {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Entries, row-major, `rows * cols` of them.
    pub data: Vec<f64>,
}

impl DenseMatrix {
    /// A zero matrix.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        DenseMatrix {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// Entry (i, j).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.cols + j]
    }

    /// Set entry (i, j).
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[i * self.cols + j] = v;
    }

    /// Row i as a slice.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Keep only the listed columns, in that order.
    pub fn select_columns(&self, cols: &[usize]) -> DenseMatrix {
        let mut out = DenseMatrix::zeros(self.rows, cols.len());
        for i in 0..self.rows {
            for (jj, &j) in cols.iter().enumerate() {
                out.set(i, jj, self.get(i, j));
            }
        }
        out
    }

    /// Matrix product self · other.
    pub fn matmul(&self, other: &DenseMatrix) -> DenseMatrix {
        assert_eq!(
            self.cols, other.rows,
            "matmul: inner dimensions (invariant)"
        );
        let mut out = DenseMatrix::zeros(self.rows, other.cols);
        for i in 0..self.rows {
            for k in 0..self.cols {
                let a = self.get(i, k);
                if a == 0.0 {
                    continue;
                }
                for j in 0..other.cols {
                    out.data[i * other.cols + j] += a * other.get(k, j);
                }
            }
        }
        out
    }

    /// Transpose.
    pub fn transpose(&self) -> DenseMatrix {
        let mut out = DenseMatrix::zeros(self.cols, self.rows);
        for i in 0..self.rows {
            for j in 0..self.cols {
                out.set(j, i, self.get(i, j));
            }
        }
        out
    }

    fn to_faer(&self) -> faer::Mat<f64> {
        faer::Mat::from_fn(self.rows, self.cols, |i, j| self.get(i, j))
    }

    /// Singular values, nonincreasing. `None` if the SVD did not converge.
    pub fn singular_values(&self) -> Option<Vec<f64>> {
        if self.rows == 0 || self.cols == 0 {
            return Some(Vec::new());
        }
        self.to_faer().singular_values().ok()
    }

    /// The thin SVD: (U (rows×r), σ (r), V (cols×r)), r = min(rows, cols).
    pub fn thin_svd(&self) -> Option<(DenseMatrix, Vec<f64>, DenseMatrix)> {
        let svd = self.to_faer().thin_svd().ok()?;
        let r = self.rows.min(self.cols);
        let s: Vec<f64> = (0..r).map(|i| svd.S()[i]).collect();
        let mut u = DenseMatrix::zeros(self.rows, r);
        let mut v = DenseMatrix::zeros(self.cols, r);
        for k in 0..r {
            for i in 0..self.rows {
                u.set(i, k, svd.U()[(i, k)]);
            }
            for j in 0..self.cols {
                v.set(j, k, svd.V()[(j, k)]);
            }
        }
        Some((u, s, v))
    }

    /// The pseudo-inverse truncated to the `rank` largest singular values (cols × rows).
    /// Returns the pseudo-inverse and all singular values. `None` if the SVD failed or the
    /// requested rank exceeds min(rows, cols).
    pub fn truncated_pinv(&self, rank: usize) -> Option<(DenseMatrix, Vec<f64>)> {
        let (u, s, v) = self.thin_svd()?;
        if rank > s.len() {
            return None;
        }
        let mut out = DenseMatrix::zeros(self.cols, self.rows);
        for k in 0..rank {
            if !(s[k] > 0.0) {
                return None;
            }
            let inv = 1.0 / s[k];
            for i in 0..self.cols {
                let vik = v.get(i, k) * inv;
                for j in 0..self.rows {
                    out.data[i * self.rows + j] += vik * u.get(j, k);
                }
            }
        }
        Some((out, s))
    }

    /// Solve the square system self · X = rhs by LU with full pivoting (nalgebra; these systems
    /// are at most 9 × 9). `None` if the matrix is not square or is numerically singular (the
    /// ratio of the smallest to the largest pivot below `1e-12`).
    pub fn solve(&self, rhs: &DenseMatrix) -> Option<DenseMatrix> {
        if self.rows != self.cols || rhs.rows != self.rows {
            return None;
        }
        let a = nalgebra::DMatrix::from_row_slice(self.rows, self.cols, &self.data);
        let b = nalgebra::DMatrix::from_row_slice(rhs.rows, rhs.cols, &rhs.data);
        let lu = a.full_piv_lu();
        let u = lu.u();
        let diag: Vec<f64> = (0..self.rows).map(|i| u[(i, i)].abs()).collect();
        let dmax = diag.iter().copied().fold(0.0f64, f64::max);
        let dmin = diag.iter().copied().fold(f64::INFINITY, f64::min);
        if !(dmax > 0.0) || !(dmin > 1e-12 * dmax) {
            return None;
        }
        let x = lu.solve(&b)?;
        let mut out = DenseMatrix::zeros(rhs.rows, rhs.cols);
        for i in 0..rhs.rows {
            for j in 0..rhs.cols {
                out.set(i, j, x[(i, j)]);
            }
        }
        out.data.iter().all(|v| v.is_finite()).then_some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn sample_spd() -> Matrix3<f64> {
        Matrix3::new(1.02, 0.01, -0.005, 0.01, 0.97, 0.008, -0.005, 0.008, 1.01)
    }

    #[test]
    fn near_identity_root_agrees_with_the_eigen_decomposition() {
        // Near I (every root the iteration takes), far from it, and at the edge of the fast path.
        for (k, scale) in [1e-12, 1e-6, 1e-3, 2e-2, 0.08, 0.2, 0.6].iter().enumerate() {
            let t = k as f64 + 1.0;
            let e = Matrix3::new(
                0.9 * t.sin(),
                0.3 * (2.0 * t).cos(),
                -0.2,
                0.3 * (2.0 * t).cos(),
                -0.7,
                0.4 * t.cos(),
                -0.2,
                0.4 * t.cos(),
                0.5,
            ) * *scale;
            let a = Matrix3::identity() + e;
            let fast = spd_sqrt(&a).unwrap();
            let slow = spd_sqrt_eigen(&a).unwrap();
            assert!(
                (fast - slow).amax() < 4e-16,
                "scale {scale}: {:e}",
                (fast - slow).amax()
            );
            assert!((fast * fast - a).amax() < 1e-15, "scale {scale}");
            assert_eq!(fast, fast.transpose());
        }
        // Not positive definite, even near I in the fast path's norm: refused.
        assert!(spd_sqrt(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0))).is_none());
    }

    #[test]
    fn spd_sqrt_squares_back() {
        let a = sample_spd();
        let r = spd_sqrt(&a).unwrap();
        let err = (r * r - a).amax();
        assert!(err < 1e-15, "{err:e}");
        assert!(spd_sqrt(&Matrix3::from_diagonal_element(-1.0)).is_none());
    }

    #[test]
    fn lyapunov_solves_its_equation() {
        let u = sample_spd();
        let w = Matrix3::new(0.02, 0.003, 0.001, 0.003, -0.01, 0.002, 0.001, 0.002, 0.005);
        let z = lyapunov_symmetric(&u, &w).unwrap();
        assert!((u * z + z * u - w).norm() < 1e-17 * 100.0);
        assert!((z - z.transpose()).norm() == 0.0);
    }

    #[test]
    fn geometric_mean_solves_p_u2_p_eq_k() {
        let p_prev = sample_spd();
        let k = Matrix3::new(1.01, 0.002, 0.0, 0.002, 0.99, 0.001, 0.0, 0.001, 1.005);
        let p = geometric_mean_update(&p_prev, &k).unwrap();
        let u = p_prev.try_inverse().unwrap();
        let err = (p * u * u * p - k).amax();
        assert!(err < 1e-15, "{err:e}");
    }

    #[test]
    fn pinv_of_full_rank_is_left_inverse() {
        let mut a = DenseMatrix::zeros(5, 3);
        for i in 0..5 {
            for j in 0..3 {
                a.set(
                    i,
                    j,
                    ((i * 3 + j) as f64).sin() + if i == j { 2.0 } else { 0.0 },
                );
            }
        }
        let (p, s) = a.truncated_pinv(3).unwrap();
        assert_eq!(s.len(), 3);
        let id = p.matmul(&a);
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((id.get(i, j) - e).abs() < 1e-13);
            }
        }
        let x = a.transpose().matmul(&a).solve(&a.transpose()).unwrap();
        for (u, v) in x.data.iter().zip(&p.data) {
            assert!((u - v).abs() < 1e-12);
        }
    }

    #[test]
    fn lyapunov_against_the_exact_geometric_mean() {
        let mut rng = crate::simulate::rng::Rng::new(7);
        let mut worst_lyap = 0.0f64;
        let mut worst_exact = 0.0f64;
        for _ in 0..500 {
            // True P = I + Z; iteration-1 estimate P1 off by ~2e-3 (so |X^(2)| ~ 2e-3).
            let s = Matrix3::from_fn(|_, _| rng.symmetric(2e-2));
            let p = spd_sqrt(&((Matrix3::identity() + s) * (Matrix3::identity() + s).transpose()))
                .unwrap();
            let e = Matrix3::from_fn(|_, _| rng.symmetric(2e-3));
            let p1 = Matrix3::identity() + (p - Matrix3::identity()) + (e + e.transpose()) * 0.5;
            let u = p1.try_inverse().unwrap();
            let k = p * u * u * p; // the quadratic form the modulus sees in iteration 2 (5.3)
            let y = (k - Matrix3::identity()) * 0.5;
            let w = (y + Matrix3::identity() - u) * 2.0;
            let z = lyapunov_symmetric(&u, &w).unwrap();
            worst_lyap = worst_lyap.max((Matrix3::identity() + z - p).amax());
            let exact = geometric_mean_update(&p1, &k).unwrap();
            worst_exact = worst_exact.max((exact - p).amax());
        }
        eprintln!("|P_lyapunov - P| = {worst_lyap:.2e}, |P_(5.2) - P| = {worst_exact:.2e}");
        // docs/method.md 5.3: linearisation error 3e-6 at |X^(2)| = 2e-3; (5.2) to machine precision.
        assert!(worst_lyap < 1e-5 && worst_lyap > 1e-8, "{worst_lyap:e}");
        assert!(worst_exact < 1e-14, "{worst_exact:e}");
    }
}
