//! The guaranteed bound of any estimate from the residual equation at that estimate
//! (docs/method.md 4.9): for an estimate (P̂, Δ̃̂) the corrected readings
//! ĉ_s = P̂⁻¹(Ã_s − Δ̃̂) satisfy exactly
//!
//! ẑ_s = ½(|ĉ_s|² − 1) = H(e_s) q̃ + ξ_s,
//!
//! where e_s is the true direction, q̃ collects the remaining calibration error (a
//! rotation-invariant function of P̂ against the truth γP and of Δ̃̂ against Δ̃) and
//! ξ_s = ĉ_sᵀP̂⁻¹δ_s − ½|P̂⁻¹δ_s|² is the noise seen through the estimate. Any estimator E with
//! E H(n) = I then gives (I + G) q̃ = E ẑ − E ξ with G = E (H(e) − H(n)): a linear equation
//! for the error whose right side is computed from the data (r = E ẑ, the next update) and
//! bounded by the noise budget, and whose matrix differs from I by the direction errors times
//! the plan's weights. Its solution is bounded componentwise by (I − Ḡ)⁻¹(|r| + |E| n̄ + …)
//! when the spectral radius of the entrywise bound Ḡ is below 1.
//!
//! The direction error of a stand plan is split into the common rotation ψ of Op* relative to
//! the block frame, which the plan's estimator turns into an exact rotation of q̃ (the plan's
//! cancellations, docs/method.md 4.9), and each position's own stand error. With directions
//! from the data (docs/method.md 3.5) the direction error follows from the calibration error
//! itself.
//!
//! Entry point: [`posterior`].

use crate::guarantee::interval::Interval;
use crate::method::estimate::LinearEstimator;
use crate::method::param::{PARAM_COUNT, SKEW_PAIRS};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// The symmetric entries of a 3 × 3 matrix in q order: 11, 22, 33, 12, 13, 23.
const SYM: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// How the true directions of the specific force may differ from those the estimator uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum DirectionError {
    /// A stand, nominal or measured directions: each position's own orientation error is at
    /// most `stand` per component of its rotation vector, and the rotation of Op* relative to
    /// the block frame (common to all positions) at most `frame` per component.
    Stand { stand: f64, frame: f64 },
    /// Directions taken from the corrected readings themselves (docs/method.md 3.5): their
    /// error is that of the calibration and of the noise.
    FromData,
}

/// What the bound needs.
#[derive(Debug, Clone)]
pub(crate) struct PosteriorInput<'a> {
    /// Normalised readings Ã_s = A'_s/g'.
    pub readings: &'a [Vector3<f64>],
    /// The estimator on the directions it was built for (E H(n) = I on the identified columns).
    pub est: &'a LinearEstimator,
    /// The estimate P̂ = I + Ẑ.
    pub p_hat: Matrix3<f64>,
    /// The estimate Δ̃̂ = Δ0/g'.
    pub d_hat: Vector3<f64>,
    /// Per position, the bound on each accelerometer's noise of the position mean (g').
    pub noise: &'a [[f64; 3]],
    /// The direction error model.
    pub direction_error: DirectionError,
    /// Bound ε̄_g on |g' − g|/g'.
    pub g_error: f64,
    /// Bound on the entries of the true symmetric matrix (scaled by g/g') for cross pairs the
    /// plan does not identify: (1 + ε̄_g)(a + 3a²).
    pub cross_prior: f64,
    /// The prior a itself (|x_ij| ≤ a), for the joint bound of the frame rotation and the
    /// cross terms a plan does not identify.
    pub prior_bound: f64,
}

/// The bound of one estimate.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Posterior {
    /// Bounds on |q̃_j| (unidentified cross terms: the prior's bound).
    pub q_bound: [f64; PARAM_COUNT],
    /// Half-widths of what users read (bias in g', physical scale error, skew in rad) around
    /// the estimate: the largest distance from the estimate to an end of its interval; `None`
    /// where not identified.
    pub half_widths: [Option<f64>; PARAM_COUNT],
    /// The guaranteed intervals [lo, hi] of the true readable parameters (bias in g', physical
    /// scale error, skew in rad): not centred on the estimate in general (docs/method.md 4.9).
    pub intervals: [Option<[f64; 2]>; PARAM_COUNT],
    /// Per position, the bound β_s on ẑ_s − H(n_s) q̃ (noise and direction error).
    pub position_bounds: Vec<f64>,
    /// Per position, the bound n̄_s on the noise term ξ_s alone.
    pub noise_terms: Vec<f64>,
    /// The norm measurements at the estimate, ẑ_s.
    pub z: Vec<f64>,
    /// r = E ẑ: what one more iteration would change.
    pub r: [f64; PARAM_COUNT],
    /// An upper bound on the spectral radius of Ḡ over the identified parameters.
    pub contraction: f64,
}

/// Why no bound exists.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PosteriorFailure {
    /// The spectral radius of Ḡ is at least 1: the direction errors are too large for the
    /// plan's weights.
    NotContracting { rho: f64 },
    /// The bound left the range where its maps are defined (a remaining error comparable to
    /// the calibration itself).
    OutOfRange,
}

/// Spectral norm of a symmetric matrix.
fn sym_norm(m: &Matrix3<f64>) -> f64 {
    SymmetricEigen::new(*m)
        .eigenvalues
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()))
}

/// ∂v/∂q̃_j for v = b̃ + 2Y n, the vector whose cross product with n gives the first-order
/// change of H(n) q̃ under a rotation of n (docs/method.md 4.9).
fn dv(n: &Vector3<f64>) -> [Vector3<f64>; PARAM_COUNT] {
    let mut out = [Vector3::zeros(); PARAM_COUNT];
    for i in 0..3 {
        out[i][i] = 1.0;
        out[3 + i][i] = 2.0 * n[i];
    }
    for (p, &(i, l)) in SKEW_PAIRS.iter().enumerate() {
        out[6 + p][i] = n[l];
        out[6 + p][l] = n[i];
    }
    out
}

/// ‖∂Y/∂q̃_j‖₂: 0 for a bias, 1 for a scale entry, ½ for a cross term (q̃ = 2Y_ij).
const DY_NORM: [f64; PARAM_COUNT] = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.5, 0.5, 0.5];

/// The columns n × ∂v/∂q̃_j (3 × 9): H(e) q̃ − H(n) q̃ = θ·(n × v) + O(θ²) for e = R(θ) n.
fn cross_map(n: &Vector3<f64>) -> [Vector3<f64>; PARAM_COUNT] {
    dv(n).map(|d| n.cross(&d))
}

/// Entrywise bound of |R − I| over rotations with |ψ_k| ≤ ψ̄ (R − I = sin α [u×] +
/// (1 − cos α)[u×]², |ψ|² ≤ 3ψ̄²).
fn rotation_bound(psi: f64) -> Matrix3<f64> {
    Matrix3::from_fn(|k, l| if k == l { 0.0 } else { psi } + 1.5 * psi * psi)
}

/// Entrywise bound of |T_R − I| (9 × 9, q coordinates) over rotations with |R − I| ≤ r̄:
/// H(R n) q = H(n) T_R q with T_R q = (Rᵀb, RᵀYR).
fn rotation_map_bound(rbar: &Matrix3<f64>) -> [[f64; PARAM_COUNT]; PARAM_COUNT] {
    let dl = |a: usize, b: usize| if a == b { 1.0 } else { 0.0 };
    // |R_ki R_lj − δ_ki δ_lj|
    let b4 = |k: usize, i: usize, l: usize, j: usize| {
        rbar[(k, i)] * dl(l, j) + dl(k, i) * rbar[(l, j)] + rbar[(k, i)] * rbar[(l, j)]
    };
    let mut t = [[0.0; PARAM_COUNT]; PARAM_COUNT];
    for i in 0..3 {
        for k in 0..3 {
            t[i][k] = rbar[(k, i)];
        }
    }
    for (eo, &(i, j)) in SYM.iter().enumerate() {
        let out_factor = if i == j { 1.0 } else { 2.0 };
        for (ei, &(k, l)) in SYM.iter().enumerate() {
            let (cb, in_factor) = if k == l {
                (b4(k, i, k, j), 1.0)
            } else {
                (b4(k, i, l, j) + b4(l, i, k, j), 0.5)
            };
            t[3 + eo][3 + ei] = cb * out_factor * in_factor;
        }
    }
    t
}

/// Per position, the entrywise bound of |H(C n) q − H(n) q| per unit |q_j| over rotations C
/// with |ν_k| ≤ ν̄: the first-order part ν·(n × v) with its correlations kept (through the
/// map `maps`), the second-order part ½(ν × (ν × n))·v + DᵀYD bounded componentwise, and the
/// third-order rest.
fn stand_change(
    n: &Vector3<f64>,
    maps: &[Vector3<f64>; PARAM_COUNT],
    dvs: &[Vector3<f64>; PARAM_COUNT],
    nu: f64,
) -> [f64; PARAM_COUNT] {
    let na = n.abs();
    let t = Vector3::from_fn(|k, _| nu * (na.sum() - na[k]));
    let w = Vector3::from_fn(|k, _| nu * (t.sum() - t[k]));
    // The rest of the exponential series beyond second order: Σ_{k≥3} x^k/k! ≤ x³/6 · e^x for
    // x = |ν| ≤ √3 ν̄ (nothing neglected).
    let x = 3f64.sqrt() * nu;
    let third = x.powi(3) / 6.0 * x.exp();
    let d = t + w * 0.5 + Vector3::from_element(third);
    let mut out = [0.0; PARAM_COUNT];
    for j in 0..PARAM_COUNT {
        let first = nu * maps[j].abs().sum();
        let second = 0.5 * w.dot(&dvs[j].abs()) + third * dvs[j].norm();
        let quad = if (3..6).contains(&j) {
            d[j - 3] * d[j - 3]
        } else if j >= 6 {
            let (i, l) = SKEW_PAIRS[j - 6];
            d[i] * d[l]
        } else {
            0.0
        };
        out[j] = first + second + quad;
    }
    out
}

/// An upper bound on the spectral radius of a nonnegative matrix (Collatz–Wielandt along a
/// power iteration).
fn spectral_radius_bound(m: &[Vec<f64>]) -> f64 {
    let k = m.len();
    if k == 0 {
        return 0.0;
    }
    let mut x = [1.0f64; PARAM_COUNT];
    let mut y = [0.0f64; PARAM_COUNT];
    let mut best = f64::INFINITY;
    for _ in 0..40 {
        for i in 0..k {
            y[i] = (0..k).map(|j| m[i][j] * x[j]).sum::<f64>();
        }
        let cw = (0..k).map(|i| y[i] / x[i]).fold(0.0f64, f64::max);
        best = best.min(cw);
        let ymax = y[..k].iter().copied().fold(0.0f64, f64::max);
        if !(ymax > 0.0) {
            return 0.0;
        }
        for i in 0..k {
            x[i] = y[i] / ymax + 1e-12;
        }
    }
    best
}

/// The least nonnegative solution of h = c + M h for ρ(M) ≤ rho < 1 (Neumann series, with the
/// geometric tail added).
fn neumann(m: &[Vec<f64>], c: &[f64], rho: f64) -> Vec<f64> {
    let k = c.len();
    let mut h = c.to_vec();
    for _ in 0..5000 {
        let next: Vec<f64> = (0..k)
            .map(|i| c[i] + (0..k).map(|j| m[i][j] * h[j]).sum::<f64>())
            .collect();
        let inc = next
            .iter()
            .zip(&h)
            .map(|(a, b)| a - b)
            .fold(0.0f64, f64::max);
        let hmax = next.iter().copied().fold(0.0f64, f64::max);
        h = next;
        if inc <= 1e-15 * hmax || inc == 0.0 {
            let tail = inc * rho / (1.0 - rho);
            return h.iter().map(|v| v + tail).collect();
        }
    }
    h
}

/// Boxes of the true (scaled) symmetric matrix S = γP and of the bias error Δ̃ − Δ̃̂ that
/// follow from bounds h on q̃.
struct Boxes {
    /// S entries in SYM order.
    s: [Interval; 6],
    /// |Δ̃ − Δ̃̂|_i.
    dd: Vector3<f64>,
    /// |S − P̂| per entry (full 3 × 3).
    ds_abs: Matrix3<f64>,
    /// Bound on the entries of P̂²S⁻¹ − P̂ (the bias map's departure from P̂).
    eps_m: f64,
}

/// What users read, bounded: the intervals of the true values and their half-widths around the
/// estimate's values.
struct Readable {
    half_widths: [Option<f64>; PARAM_COUNT],
    intervals: [Option<[f64; 2]>; PARAM_COUNT],
}

struct Geometry {
    p_hat: Matrix3<f64>,
    u: Matrix3<f64>,
    u2: Matrix3<f64>,
    u_norm: f64,
    p_norm: f64,
    /// A (6 × 6): ΔS ↦ P̂⁻¹ΔS + ΔSP̂⁻¹ in SYM coordinates.
    a: [[f64; 6]; 6],
    ident_entry: [bool; 6],
    cross_prior: f64,
    /// A_JJ⁻¹ over the identified entries.
    ainv: Option<nalgebra::DMatrix<f64>>,
}

impl Geometry {
    fn new(
        p_hat: Matrix3<f64>,
        identified: &[bool; PARAM_COUNT],
        cross_prior: f64,
    ) -> Option<Self> {
        let u = p_hat.try_inverse()?;
        let mut a = [[0.0; 6]; 6];
        for (c, &(k, l)) in SYM.iter().enumerate() {
            let mut e = Matrix3::zeros();
            e[(k, l)] = 1.0;
            e[(l, k)] = 1.0;
            let img = u * e + e * u;
            for (r, &(i, j)) in SYM.iter().enumerate() {
                a[r][c] = img[(i, j)];
            }
        }
        let mut ident_entry = [true; 6];
        ident_entry[3..6].copy_from_slice(&identified[6..9]);
        let j: Vec<usize> = (0..6).filter(|&e| ident_entry[e]).collect();
        let ainv = nalgebra::DMatrix::from_fn(j.len(), j.len(), |r, c| a[j[r]][j[c]]).try_inverse();
        Some(Geometry {
            p_hat,
            u,
            u2: u * u,
            u_norm: sym_norm(&u),
            p_norm: sym_norm(&p_hat),
            a,
            ident_entry,
            cross_prior,
            ainv,
        })
    }

    fn s_full(s: &[Interval; 6]) -> [[Interval; 3]; 3] {
        let mut m = [[Interval::point(0.0); 3]; 3];
        for (e, &(i, j)) in SYM.iter().enumerate() {
            m[i][j] = s[e];
            m[j][i] = s[e];
        }
        m
    }

    /// (X u² X) in SYM order for the interval matrix X (entries), using squares where the
    /// same entry meets itself.
    fn quad(&self, x: &[Interval; 6]) -> [Interval; 6] {
        let xf = Self::s_full(x);
        let idx = |i: usize, j: usize| {
            SYM.iter()
                .position(|&p| p == (i.min(j), i.max(j)))
                .unwrap_or(0)
        };
        let mut out = [Interval::point(0.0); 6];
        for (e, &(i, j)) in SYM.iter().enumerate() {
            let mut acc = Interval::point(0.0);
            for k in 0..3 {
                for l in 0..3 {
                    let term = if idx(i, k) == idx(l, j) {
                        xf[i][k].sq().scale(self.u2[(k, l)])
                    } else {
                        xf[i][k].mul(xf[l][j]).scale(self.u2[(k, l)])
                    };
                    acc = acc.add(term);
                }
            }
            out[e] = acc;
        }
        out
    }

    /// The boxes implied by |q̃| ≤ h, given the previous bias box (for the ½|β|² term).
    fn boxes(&self, h: &[f64; PARAM_COUNT], dd_prev: &Vector3<f64>) -> Option<Boxes> {
        let beta2 = 0.5 * (self.u_norm * dd_prev.norm()).powi(2);
        // 2Y in SYM order: diagonal 2(q̃_ii − ½|β|²), cross q̃_ij.
        let mut two_y = [Interval::point(0.0); 6];
        for e in 0..6 {
            let hq = h[3 + e];
            two_y[e] = if e < 3 {
                Interval::new(-2.0 * hq - 2.0 * beta2, 2.0 * hq)
            } else {
                Interval::around(0.0, hq)
            };
        }
        let j: Vec<usize> = (0..6).filter(|&e| self.ident_entry[e]).collect();
        let jc: Vec<usize> = (0..6).filter(|&e| !self.ident_entry[e]).collect();
        // ΔS on the unidentified entries: S_e ∈ ±cross_prior.
        let mut ds = [Interval::point(0.0); 6];
        for &e in &jc {
            let (i, k) = SYM[e];
            let p = self.p_hat[(i, k)];
            ds[e] = Interval::new(-self.cross_prior - p, self.cross_prior - p);
        }
        let ainv = self.ainv.as_ref()?;
        // The entries of ΔS on J solve A_JJ ΔS_J = 2Y_J − Q(ΔS)_J − A_{J,Jc} ΔS_Jc with the
        // quadratic Q(ΔS) = ΔS P̂⁻² ΔS: an enclosure X with F(X) ⊆ X is found by ε-inflation.
        let solve = |q: &[Interval; 6], ds: &[Interval; 6]| -> [Interval; 6] {
            let mut next = *ds;
            let rhs: Vec<Interval> = j
                .iter()
                .map(|&r| {
                    let mut v = two_y[r].sub(q[r]);
                    for &c in &jc {
                        v = v.sub(ds[c].scale(self.a[r][c]));
                    }
                    v
                })
                .collect();
            for (ri, &r) in j.iter().enumerate() {
                let mut lo = 0.0;
                let mut hi = 0.0;
                for (ci, v) in rhs.iter().enumerate() {
                    let t = v.scale(ainv[(ri, ci)]);
                    lo += t.lo;
                    hi += t.hi;
                }
                next[r] = Interval::new(lo, hi);
            }
            next
        };
        let mut x = solve(&[Interval::point(0.0); 6], &ds);
        let mut enclosed = false;
        for _ in 0..12 {
            let mut xi = x;
            for &r in &j {
                let w = xi[r].hi - xi[r].lo;
                let m = 0.1 * w + 1e-3 * xi[r].mag() + 1e-300;
                xi[r] = Interval::new(xi[r].lo - m, xi[r].hi + m);
            }
            let y = solve(&self.quad(&xi), &xi);
            if !y.iter().all(|v| v.is_finite()) {
                return None;
            }
            if j.iter()
                .all(|&r| y[r].lo >= xi[r].lo && y[r].hi <= xi[r].hi)
            {
                x = y;
                enclosed = true;
                break;
            }
            x = y;
        }
        if !enclosed {
            return None;
        }
        let ds = x;
        let frob = SYM
            .iter()
            .enumerate()
            .map(|(e, &(i, k))| if i == k { 1.0 } else { 2.0 } * ds[e].mag().powi(2))
            .sum::<f64>()
            .sqrt();
        let f = self.u_norm * frob;
        if !(f < 0.5) {
            return None;
        }
        let eps_m = self.p_norm * self.p_norm * self.u_norm * f / (1.0 - f);
        let dd = Vector3::from_fn(|i, _| {
            (0..3)
                .map(|k| (self.p_hat[(i, k)].abs() + eps_m) * h[k])
                .sum::<f64>()
        });
        let mut s = [Interval::point(0.0); 6];
        for (e, &(i, k)) in SYM.iter().enumerate() {
            s[e] = Interval::point(self.p_hat[(i, k)]).add(ds[e]).widen();
        }
        let mut ds_abs = Matrix3::zeros();
        for (e, &(i, k)) in SYM.iter().enumerate() {
            ds_abs[(i, k)] = ds[e].mag();
            ds_abs[(k, i)] = ds[e].mag();
        }
        Some(Boxes {
            s,
            dd,
            ds_abs,
            eps_m,
        })
    }

    /// Bounds of the unidentified cross components of q̃, 2Y_ij = (S u² S)_ij.
    fn cross_q_bounds(&self, b: &Boxes) -> [f64; 3] {
        let sf = Self::s_full(&b.s);
        let mut out = [0.0; 3];
        for (p, &(i, j)) in SKEW_PAIRS.iter().enumerate() {
            if self.ident_entry[3 + p] {
                continue;
            }
            let mut acc = Interval::point(0.0);
            for k in 0..3 {
                for l in 0..3 {
                    acc = acc.add(sf[i][k].mul(sf[l][j]).scale(self.u2[(k, l)]));
                }
            }
            out[p] = acc.mag();
        }
        out
    }

    /// The guaranteed intervals of bias (g', added to `d_hat`), physical scale error and skew
    /// angle, and their half-widths around the estimate's values. `r` is the centre of each
    /// identified component of q̃ (the estimator's next update E ẑ; zero for a symmetric box):
    /// q̃_j ∈ [r_j − (h_j − |r_j|), r_j + (h_j − |r_j|)], since q̃ = r − E ξ − G q̃ and
    /// h = |r| + |E| n̄ + Ḡ h (docs/method.md 4.9). The Gram matrix of the sensor axes is taken
    /// as G = S² = P̂(I + 2Y)P̂ + ΔSΔS − VVᵀ with V = P̂ΔSP̂⁻¹ (exact, since S u² S = I + 2Y):
    /// the bounds on Y map through a point sandwich, and the cross terms a plan does not
    /// identify enter only through the small difference ΔSΔS − VVᵀ (docs/method.md 4.9).
    #[allow(clippy::too_many_arguments)]
    fn readable(
        &self,
        b: &Boxes,
        h: &[f64; PARAM_COUNT],
        r: &[f64; PARAM_COUNT],
        d_hat: &Vector3<f64>,
        g_error: f64,
        identified: &[bool; PARAM_COUNT],
    ) -> Option<Readable> {
        let sf = Self::s_full(&b.s);
        let ghat = self.p_hat * self.p_hat;
        let mut out = [None; PARAM_COUNT];
        let mut iv: [Option<[f64; 2]>; PARAM_COUNT] = [None; PARAM_COUNT];
        // The part of q̃ around its centre: w = h − |r| on identified components.
        let w: [f64; PARAM_COUNT] = std::array::from_fn(|j| {
            if identified[j] {
                (h[j] - r[j].abs()).max(0.0)
            } else {
                h[j]
            }
        });
        let c: [f64; PARAM_COUNT] = std::array::from_fn(|j| if identified[j] { r[j] } else { 0.0 });
        // Δ̃ − Δ̃̂ = P̂²S⁻¹ b̃ = P̂ b̃ + (P̂²S⁻¹ − P̂) b̃, with b̃ ∈ c ± w and |b̃| ≤ h.
        let hb: f64 = h[..3].iter().sum();
        for i in 0..3 {
            let centre: f64 = (0..3).map(|k| self.p_hat[(i, k)] * c[k]).sum();
            let half: f64 =
                (0..3).map(|k| self.p_hat[(i, k)].abs() * w[k]).sum::<f64>() + b.eps_m * hb;
            let bias = Interval::around(d_hat[i] + centre, half.min(b.dd[i])).widen();
            iv[i] = Some([bias.lo, bias.hi]);
            out[i] = Some(bias.half_width_around(d_hat[i]).min(b.dd[i]));
        }
        let beta2 = 0.5 * (self.u_norm * b.dd.norm()).powi(2);
        // Y in full: identified entries from h, the others from S u² S.
        let mut y = [[Interval::point(0.0); 3]; 3];
        for i in 0..3 {
            let (ci, wi) = (c[3 + i], w[3 + i]);
            y[i][i] = Interval::new(ci - wi - beta2, ci + wi);
        }
        for (p, &(i, j)) in SKEW_PAIRS.iter().enumerate() {
            let v = if identified[6 + p] {
                Interval::around(0.5 * c[6 + p], 0.5 * w[6 + p])
            } else {
                let mut acc = Interval::point(0.0);
                for k in 0..3 {
                    for l in 0..3 {
                        acc = acc.add(sf[i][k].mul(sf[l][j]).scale(self.u2[(k, l)]));
                    }
                }
                acc.scale(0.5)
            };
            y[i][j] = v;
            y[j][i] = v;
        }
        // G = S² = P̂(I + 2Y)P̂ + ΔS ΔS − V Vᵀ with V = P̂ ΔS u (exact, since
        // S u² S = I + 2Y): the leading term is a point sandwich of the Y box; with
        // V = ΔS + E_V, E_V = (P̂ − I)ΔS u + ΔS(u − I), the quadratic rest is
        // −(ΔS E_Vᵀ + E_V ΔS + E_V E_Vᵀ), small by the factor |P̂ − I|.
        let mut ds = [[Interval::point(0.0); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                ds[i][j] = sf[i][j].sub(Interval::point(self.p_hat[(i, j)]));
            }
        }
        let point_mul_left = |m: &Matrix3<f64>, x: &[[Interval; 3]; 3]| {
            let mut out = [[Interval::point(0.0); 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    let mut acc = Interval::point(0.0);
                    for k in 0..3 {
                        acc = acc.add(x[k][j].scale(m[(i, k)]));
                    }
                    out[i][j] = acc;
                }
            }
            out
        };
        let point_mul_right = |x: &[[Interval; 3]; 3], m: &Matrix3<f64>| {
            let mut out = [[Interval::point(0.0); 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    let mut acc = Interval::point(0.0);
                    for k in 0..3 {
                        acc = acc.add(x[i][k].scale(m[(k, j)]));
                    }
                    out[i][j] = acc;
                }
            }
            out
        };
        let pm = self.p_hat - Matrix3::identity();
        let um = self.u - Matrix3::identity();
        let t1 = point_mul_right(&point_mul_left(&pm, &ds), &self.u);
        let t2 = point_mul_right(&ds, &um);
        let mut ev = [[Interval::point(0.0); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                ev[i][j] = t1[i][j].add(t2[i][j]);
            }
        }
        let q2 = |i: usize, j: usize| -> Interval {
            let mut acc = Interval::point(0.0);
            for k in 0..3 {
                // (ΔS E_Vᵀ)_ij + (E_V ΔS)_ij + (E_V E_Vᵀ)_ij; ΔS symmetric.
                acc = acc
                    .add(ds[i][k].mul(ev[j][k]))
                    .add(ev[i][k].mul(ds[k][j]))
                    .add(if i == j {
                        ev[i][k].sq()
                    } else {
                        ev[i][k].mul(ev[j][k])
                    });
            }
            Interval::new(-acc.hi, -acc.lo)
        };
        // P̂(I + 2Y)P̂ entry by entry, each symmetric Y entry with its combined coefficient.
        let sandwich = |i: usize, j: usize| -> Interval {
            let mut acc = Interval::point(ghat[(i, j)]);
            for (e, &(k, l)) in SYM.iter().enumerate() {
                let _ = e;
                let coef = if k == l {
                    self.p_hat[(i, k)] * self.p_hat[(k, j)]
                } else {
                    self.p_hat[(i, k)] * self.p_hat[(l, j)]
                        + self.p_hat[(i, l)] * self.p_hat[(k, j)]
                };
                acc = acc.add(y[k][l].scale(2.0 * coef));
            }
            acc
        };
        let t = |i: usize, j: usize| -> Interval { sandwich(i, j).add(q2(i, j)) };
        let gamma = Interval::new(1.0 - g_error, 1.0 + g_error);
        let mut gdiag = [Interval::point(0.0); 3];
        for i in 0..3 {
            let gii = t(i, i);
            gdiag[i] = gii;
            let one_plus_k = gii.sqrt()?.div(gamma)?;
            let khat = ghat[(i, i)].sqrt() - 1.0;
            let k = one_plus_k.sub(Interval::point(1.0)).widen();
            iv[3 + i] = Some([k.lo, k.hi]);
            out[3 + i] = Some(k.half_width_around(khat));
        }
        for (p, &(i, j)) in SKEW_PAIRS.iter().enumerate() {
            if !identified[6 + p] {
                continue;
            }
            let gij = t(i, j);
            let den = gdiag[i].mul(gdiag[j]).sqrt()?;
            let c = gij.div(den)?;
            let c = Interval::new(c.lo.max(-1.0), c.hi.min(1.0));
            let phi = c.asin()?;
            let phi = Interval::new(-phi.hi, -phi.lo).widen();
            let chat = ghat[(i, j)] / (ghat[(i, i)] * ghat[(j, j)]).sqrt();
            let phihat = -chat.clamp(-1.0, 1.0).asin();
            iv[6 + p] = Some([phi.lo, phi.hi]);
            out[6 + p] = Some(phi.half_width_around(phihat));
        }
        Some(Readable {
            half_widths: out,
            intervals: iv,
        })
    }
}

/// Ḡ = |E| ΔH̄ over the identified rows.
fn gbar_from(
    e: &crate::numerics::linalg::DenseMatrix,
    j_list: &[usize],
    dh: &[[f64; PARAM_COUNT]],
) -> [[f64; PARAM_COUNT]; PARAM_COUNT] {
    let n = dh.len();
    let mut g = [[0.0; PARAM_COUNT]; PARAM_COUNT];
    for &j in j_list {
        let row = e.row(j);
        for k in 0..PARAM_COUNT {
            g[j][k] = (0..n).map(|s| row[s].abs() * dh[s][k]).sum();
        }
    }
    g
}

/// The part of the bound that does not depend on the estimate (docs/method.md 4.9): E H(n),
/// the first-order maps of the directions, and for a stand the stand-error bounds ΔH̄^ν, Ḡ and
/// its spectral radius, and T̄. Computed once per estimator and budget.
#[derive(Debug, Clone)]
pub(crate) struct Setup {
    eh: crate::numerics::linalg::DenseMatrix,
    dirs: Vec<Vector3<f64>>,
    /// Per position and column, the parts of ∂v/∂q̃_j perpendicular to and along the
    /// estimator's direction n_s (the direction error e − n is perpendicular to n to first
    /// order).
    dv_norms: Vec<[(f64, f64); PARAM_COUNT]>,
    tbar: [[f64; PARAM_COUNT]; PARAM_COUNT],
    dh: Vec<[f64; PARAM_COUNT]>,
    gbar: [[f64; PARAM_COUNT]; PARAM_COUNT],
    rho: Option<f64>,
    /// For a stand, (I − Ḡ_JJ)⁻¹ = Σ_k Ḡ_JJ^k (entrywise nonnegative), with its tail.
    inverse: Option<Vec<Vec<f64>>>,
}

/// (I − M)⁻¹ = Σ_k M^k for a nonnegative M with spectral radius below 1, entrywise
/// nonnegative: by LU, negative rounding clamped to zero, and every entry raised by the
/// residual's effect (|X − (I − M)⁻¹| ≤ ‖(I − M)⁻¹‖∞ ‖I − (I − M)X‖∞, at most twice ‖X‖∞ times
/// the residual for a residual below ½).
fn neumann_matrix(m: &[Vec<f64>], _rho: f64) -> Vec<Vec<f64>> {
    let k = m.len();
    let a = nalgebra::DMatrix::from_fn(k, k, |i, j| if i == j { 1.0 } else { 0.0 } - m[i][j]);
    let Some(x) = a.clone().try_inverse() else {
        return vec![vec![f64::INFINITY; k]; k];
    };
    let x = x.map(|v| v.max(0.0));
    let resid = nalgebra::DMatrix::<f64>::identity(k, k) - &a * &x;
    let rn = (0..k)
        .map(|i| (0..k).map(|j| resid[(i, j)].abs()).sum::<f64>())
        .fold(0.0f64, f64::max);
    let xn = (0..k)
        .map(|i| (0..k).map(|j| x[(i, j)]).sum::<f64>())
        .fold(0.0f64, f64::max);
    if !(rn < 0.5) {
        return vec![vec![f64::INFINITY; k]; k];
    }
    let slack = 2.0 * xn * rn + 1e-15 * xn;
    (0..k)
        .map(|i| (0..k).map(|j| x[(i, j)] + slack).collect())
        .collect()
}

impl Setup {
    pub(crate) fn new(est: &LinearEstimator, direction_error: DirectionError) -> Setup {
        let e = &est.matrix;
        let hreg = &est.regressor;
        let n = hreg.rows;
        let j_list: Vec<usize> = (0..PARAM_COUNT).filter(|&j| est.identified[j]).collect();
        let dirs: Vec<Vector3<f64>> = (0..n)
            .map(|s| Vector3::new(hreg.get(s, 0), hreg.get(s, 1), hreg.get(s, 2)))
            .collect();
        let dv_norms: Vec<[(f64, f64); PARAM_COUNT]> = dirs
            .iter()
            .map(|n| {
                dv(n).map(|d| {
                    let along = d.dot(n);
                    ((d - n * along).norm(), along.abs())
                })
            })
            .collect();
        // e_s = R_ψ C_s n_s, and H(R_ψ m) q = H(m) T_ψ q for every unit m: with q' = T_ψ q̃,
        // E ẑ = E H(C n) q' + E ξ = E H(n) q' + E [H(C n) − H(n)] q' + E ξ (docs/method.md
        // 4.9). The common rotation leaves the equation for q' and enters once, through
        // |T_ψ − I| ≤ T̄; each position's own error ΔH^ν_s = H(C_s n_s) − H(n_s) is what the
        // Neumann series sees. With directions from the data there is no common rotation
        // (T̄ = 0) and ΔH follows from the calibration error itself.
        let (tbar, dh, rho) = match direction_error {
            DirectionError::Stand { stand, frame } => {
                let maps: Vec<[Vector3<f64>; PARAM_COUNT]> = dirs.iter().map(cross_map).collect();
                let dvs: Vec<[Vector3<f64>; PARAM_COUNT]> = dirs.iter().map(dv).collect();
                let dh: Vec<[f64; PARAM_COUNT]> = (0..n)
                    .map(|s| stand_change(&dirs[s], &maps[s], &dvs[s], stand))
                    .collect();
                let g = gbar_from(e, &j_list, &dh);
                let m: Vec<Vec<f64>> = j_list
                    .iter()
                    .map(|&a| j_list.iter().map(|&b| g[a][b]).collect())
                    .collect();
                (
                    rotation_map_bound(&rotation_bound(frame)),
                    dh,
                    Some(spectral_radius_bound(&m)),
                )
            }
            DirectionError::FromData => (
                [[0.0; PARAM_COUNT]; PARAM_COUNT],
                vec![[0.0; PARAM_COUNT]; n],
                None,
            ),
        };
        let gbar = gbar_from(e, &j_list, &dh);
        let inverse = rho.filter(|r| *r < 0.995).map(|r| {
            let m: Vec<Vec<f64>> = j_list
                .iter()
                .map(|&a| j_list.iter().map(|&b| gbar[a][b]).collect())
                .collect();
            neumann_matrix(&m, r)
        });
        Setup {
            eh: e.matmul(hreg),
            dirs,
            dv_norms,
            tbar,
            dh,
            gbar,
            rho,
            inverse,
        }
    }
}

/// The noise of each position's norm measurement at the estimate (docs/method.md 4.9):
/// Σ_k |(Û c_s)_k| δ̄_sk + ½ ‖Û‖² ‖δ̄_s‖², c_s = Û (a_s − Δ̃̂) the corrected reading.
fn norm_noise_terms(
    c: &[Vector3<f64>],
    noise: &[[f64; 3]],
    u: &Matrix3<f64>,
    u_norm: f64,
) -> Vec<f64> {
    c.iter()
        .zip(noise)
        .map(|(cs, d)| {
            let v = u * cs;
            let lin: f64 = (0..3).map(|k| v[k].abs() * d[k]).sum();
            let sq: f64 = d.iter().map(|x| x * x).sum();
            lin + 0.5 * u_norm * u_norm * sq
        })
        .collect()
}

/// The guaranteed bound of the estimate (P̂, Δ̃̂) (docs/method.md 4.9), with the
/// estimate-independent part precomputed ([`Setup`] for the same estimator and direction error).
pub(crate) fn posterior(
    inp: &PosteriorInput<'_>,
    setup: &Setup,
) -> Result<Posterior, PosteriorFailure> {
    let est = inp.est;
    let n = inp.readings.len();
    let ident = est.identified;
    let geo =
        Geometry::new(inp.p_hat, &ident, inp.cross_prior).ok_or(PosteriorFailure::OutOfRange)?;
    let u = geo.u;
    let c: Vec<Vector3<f64>> = inp.readings.iter().map(|a| u * (a - inp.d_hat)).collect();
    let z: Vec<f64> = c.iter().map(|c| 0.5 * (c.norm_squared() - 1.0)).collect();
    let r = est.apply(&z);
    let noise_terms = norm_noise_terms(&c, inp.noise, &u, geo.u_norm);
    let e = &est.matrix;
    let hreg = &est.regressor;
    let j_list: Vec<usize> = (0..PARAM_COUNT).filter(|&j| ident[j]).collect();
    let jc_list: Vec<usize> = (0..PARAM_COUNT).filter(|&j| !ident[j]).collect();
    let abs_e = |j: usize, s: usize| e.get(j, s).abs();
    let noise_part: Vec<f64> = (0..PARAM_COUNT)
        .map(|j| (0..n).map(|s| abs_e(j, s) * noise_terms[s]).sum())
        .collect();
    let eh = &setup.eh;
    let dirs = &setup.dirs;
    let dv_norms = &setup.dv_norms;
    let gbar_of = |dh: &[[f64; PARAM_COUNT]]| gbar_from(e, &j_list, dh);
    let tbar = setup.tbar;
    let from_data = inp.direction_error == DirectionError::FromData;
    let mut dh_own: Vec<[f64; PARAM_COUNT]> = if from_data {
        setup.dh.clone()
    } else {
        Vec::new()
    };
    let mut gbar = setup.gbar;
    // |T^{±1} x| ≤ (I + T̄)|x|. Back to Op*, the scale error of axis i gets ψ_l q'_ik from a
    // cross term the plan does not identify; both come from the block's X (ψ_l ≈ ½(x_ki − x_ik),
    // q'_ik ≈ x_ik + x_ki), so their product is ½(x_ki² − x_ik²) + O(a³), at most ½a² + 4a³
    // (the "column minus row" term of docs/method.md 3.4), not ψ̄ q̄.
    let a_prior = inp.prior_bound;
    let joint = 0.5 * a_prior * a_prior + 4.0 * a_prior.powi(3);
    let rotate = |x: &[f64; PARAM_COUNT]| -> [f64; PARAM_COUNT] {
        std::array::from_fn(|k| x[k] + (0..PARAM_COUNT).map(|m| tbar[k][m] * x[m]).sum::<f64>())
    };
    let rotate_back = |x: &[f64; PARAM_COUNT]| -> [f64; PARAM_COUNT] {
        std::array::from_fn(|k| {
            x[k] + (0..PARAM_COUNT)
                .map(|m| {
                    let v = tbar[k][m] * x[m];
                    let pairs_axis = (3..6).contains(&k) && m >= 6 && !ident[m] && {
                        let (i, l) = SKEW_PAIRS[m - 6];
                        k - 3 == i || k - 3 == l
                    };
                    if pairs_axis { v.min(joint) } else { v }
                })
                .sum::<f64>()
        })
    };
    // h bounds q̃ (Op*), hp bounds q' = T_ψ q̃.
    let mut h = [0.0f64; PARAM_COUNT];
    let mut hp = [0.0f64; PARAM_COUNT];
    let mut dd = Vector3::zeros();
    let mut rho = 0.0;
    let mut boxes = geo.boxes(&h, &dd).ok_or(PosteriorFailure::OutOfRange)?;
    let mut dir_err = vec![0.0f64; n];
    // The distance from each direction the estimator was built for to the direction the
    // readings corrected by this estimate show (zero when it was built at this estimate).
    let own_offset: Vec<f64> = (0..n)
        .map(|s| {
            let nrm = c[s].norm();
            if nrm > 0.0 {
                (dirs[s] - c[s] / nrm).norm()
            } else {
                2.0
            }
        })
        .collect();
    for round in 0..60 {
        let cross = geo.cross_q_bounds(&boxes);
        for p in 0..3 {
            if !ident[6 + p] {
                h[6 + p] = cross[p];
            }
        }
        let rot = rotate(&h);
        for &k in &jc_list {
            hp[k] = rot[k];
        }
        if inp.direction_error == DirectionError::FromData {
            for s in 0..n {
                // w = ĉ_s − e_s = P̂⁻¹(S − P̂)e_s + β + η_s, entrywise at most
                // b = |P̂⁻¹|(|S − P̂||e| + |Δ̃ − Δ̃̂| + δ̄_s) with |e_k| ≤ |n_k| + (the previous
                // direction bound). The direction n̂ = ĉ/|ĉ| turns from e only by the part of w
                // perpendicular to e: sin θ = |w_⊥|/|ĉ| with |ĉ| ≥ 1 − |w|, and
                // |w_⊥| ≤ |(I − n nᵀ) w| + 2|n − e||w| for the estimator's direction n; the chord
                // |n̂ − e| ≤ θ ≤ y(1 + y²) for y = |w_⊥|/(1 − |w|) ≤ ½. The estimator's own
                // direction n_s (built at another estimate) is |n_s − n̂| further, a known
                // distance. (A scale error moves a pose along its direction, which the norm
                // sees and the direction does not.)
                let prev = dir_err[s];
                let n_s = dirs[s];
                let e_abs = n_s.abs().map(|x| (x + prev).min(1.0));
                let inner =
                    boxes.ds_abs * e_abs + boxes.dd.abs() + Vector3::from(inp.noise[s]).abs();
                let b = geo.u.abs() * inner;
                let full = b.norm().min(geo.u_norm * (inner.norm()));
                let q = Matrix3::identity() - n_s * n_s.transpose();
                let perp = (q.abs() * b).norm().min(full) + 2.0 * prev.min(2.0) * full;
                if !(full < 0.5) {
                    return Err(PosteriorFailure::OutOfRange);
                }
                let y = (perp / (1.0 - full)).min(full / (1.0 - full));
                if !(y <= 0.5) {
                    return Err(PosteriorFailure::OutOfRange);
                }
                let eps = y * (1.0 + y * y) + own_offset[s];
                dir_err[s] = eps;
                // H(e) q̃ − H(n) q̃ = vᵀd + dᵀYd, d = e − n: for unit e and n,
                // |n·d| = 1 − n·e = |d|²/2, so |vᵀd| ≤ |v_⊥| ε + |v·n| ε²/2 (v_⊥ the part of v
                // perpendicular to n), and |dᵀYd| ≤ ε²‖Y‖.
                dh_own[s] = std::array::from_fn(|j| {
                    let (perp, along) = dv_norms[s][j];
                    eps * perp + 0.5 * eps * eps * along + eps * eps * DY_NORM[j]
                });
            }
            gbar = gbar_of(&dh_own);
        }
        let cached = !from_data && setup.inverse.is_some();
        let m: Vec<Vec<f64>> = if cached {
            Vec::new()
        } else {
            j_list
                .iter()
                .map(|&a| j_list.iter().map(|&b| gbar[a][b]).collect())
                .collect()
        };
        rho = match (inp.direction_error, setup.rho) {
            (DirectionError::Stand { .. }, Some(r)) => r,
            _ => spectral_radius_bound(&m),
        };
        if !(rho < 0.995) {
            return Err(PosteriorFailure::NotContracting { rho });
        }
        let rhs: Vec<f64> = j_list
            .iter()
            .map(|&a| {
                r[a].abs()
                    + noise_part[a]
                    + jc_list
                        .iter()
                        .map(|&k| (gbar[a][k] + eh.get(a, k).abs()) * hp[k])
                        .sum::<f64>()
            })
            .collect();
        let hj = match (&setup.inverse, inp.direction_error) {
            (Some(inv), DirectionError::Stand { .. }) => inv
                .iter()
                .map(|row| row.iter().zip(&rhs).map(|(a, b)| a * b).sum::<f64>())
                .collect(),
            _ => neumann(&m, &rhs, rho),
        };
        for (i, &a) in j_list.iter().enumerate() {
            hp[a] = hj[i];
        }
        let back = rotate_back(&hp);
        let mut changed = false;
        for &a in &j_list {
            if (back[a] - h[a]).abs() > 1e-13 * back[a].abs() {
                changed = true;
            }
            h[a] = back[a];
        }
        let next = geo.boxes(&h, &dd).ok_or(PosteriorFailure::OutOfRange)?;
        let dd_changed = (next.dd - dd).amax() > 1e-13 * next.dd.amax();
        dd = next.dd;
        boxes = next;
        if round > 0 && !changed && !dd_changed {
            break;
        }
    }
    let Readable {
        half_widths,
        intervals,
    } = geo
        .readable(&boxes, &h, &r, &inp.d_hat, inp.g_error, &ident)
        .ok_or(PosteriorFailure::OutOfRange)?;
    // ẑ_s − H(n_s) q̃ = ΔH^ν_s q' + H(n_s)(q' − q̃) + ξ_s, and |q' − q̃| ≤ T̄ h.
    let shift: [f64; PARAM_COUNT] =
        std::array::from_fn(|k| (0..PARAM_COUNT).map(|m| tbar[k][m] * h[m]).sum::<f64>());
    let position_bounds: Vec<f64> = (0..n)
        .map(|s| {
            let mut b = noise_terms[s];
            let dhs = if from_data { &dh_own[s] } else { &setup.dh[s] };
            b += (0..PARAM_COUNT).map(|k| dhs[k] * hp[k]).sum::<f64>();
            b += (0..PARAM_COUNT)
                .map(|k| hreg.get(s, k).abs() * shift[k])
                .sum::<f64>();
            b += jc_list
                .iter()
                .map(|&k| hreg.get(s, k).abs() * h[k])
                .sum::<f64>();
            b
        })
        .collect();
    if !half_widths.iter().flatten().all(|v| v.is_finite()) {
        return Err(PosteriorFailure::OutOfRange);
    }
    Ok(Posterior {
        q_bound: h,
        half_widths,
        intervals,
        position_bounds,
        noise_terms,
        z,
        r,
        contraction: rho,
    })
}

#[cfg(test)]
mod prior_bounds {
    use crate::numerics::linalg::spd_sqrt;
    use nalgebra::{Matrix3, Rotation3};

    /// The bounds the chain takes from the prior a, checked over blocks at the corners of the
    /// box |x_ij| ≤ a (and inside it): the symmetric factor |Z_ij| ≤ a + 3a² and the rotation
    /// of Op* against the block |ψ_k| ≤ a(1 + 2a) (docs/method.md 4.9). The search finds
    /// at most a + 0.99a² and a + 1.58a² at a = 5e-2 (recorded).
    #[test]
    fn prior_implied_bounds_hold() {
        let mut rng = crate::simulate::rng::Rng::new(3);
        for a in [1e-2, 2e-2, 5e-2, 0.1] {
            let (mut zmax, mut psimax) = (0.0f64, 0.0f64);
            for t in 0..20_000 {
                let m = Matrix3::from_fn(|i, j| {
                    let x = if t % 2 == 0 {
                        a * rng.symmetric(1.0).signum()
                    } else {
                        rng.symmetric(a)
                    };
                    if i == j { 1.0 + x } else { x }
                });
                let p = spd_sqrt(&(m * m.transpose())).unwrap();
                let r = Rotation3::from_matrix_unchecked(p.try_inverse().unwrap() * m);
                let psi = r.scaled_axis();
                for i in 0..3 {
                    for j in 0..3 {
                        let z = p[(i, j)] - if i == j { 1.0 } else { 0.0 };
                        zmax = zmax.max(z.abs());
                    }
                    psimax = psimax.max(psi[i].abs());
                }
            }
            eprintln!(
                "a = {a}: max |Z_ij| = {zmax:.5} ((z - a)/a² = {:.3}), max |psi_k| = {psimax:.5} ((psi - a)/a² = {:.3})",
                (zmax - a) / (a * a),
                (psimax - a) / (a * a)
            );
            assert!(zmax <= a + 3.0 * a * a, "a = {a}: {zmax}");
            assert!(psimax <= a * (1.0 + 2.0 * a), "a = {a}: {psimax}");
        }
    }
}

/// What the bound of a mixed (norm and vector) estimate needs (docs/method.md 4.13).
#[derive(Debug, Clone)]
pub(crate) struct MixedInput<'a> {
    /// Normalised readings Ã_s = A'_s/g'.
    pub readings: &'a [Vector3<f64>],
    /// The mixed estimator (E R = I over the nine parameters and the rotation).
    pub est: &'a crate::method::vector::MixedEstimator,
    /// The estimate P̂ = I + Ẑ.
    pub p_hat: Matrix3<f64>,
    /// The estimate Δ̃̂ = Δ0/g'.
    pub d_hat: Vector3<f64>,
    /// The estimate R̂ of the mounting rotation (Op* against the stand).
    pub r_hat: Matrix3<f64>,
    /// Per position, the bound on each accelerometer's noise of the position mean (g').
    pub noise: &'a [[f64; 3]],
    /// Bound ν̄ on each component of each position's own stand error.
    pub stand: f64,
    /// Bound ε̄_g on |g' − g|/g'.
    pub g_error: f64,
}

/// The bound of a mixed estimate: the [`Posterior`] (position bounds of the norm rows, then
/// the three vector rows per position) and the bound on the angle between R̂ and the true
/// mounting rotation.
pub(crate) type MixedPosterior = (Posterior, f64);

/// The guaranteed bound of a mixed estimate (P̂, Δ̃̂, R̂) (docs/method.md 4.13). In stand
/// coordinates the unknowns θ = (q^st, ω), q^st = T_R̂ q̃, satisfy E y = θ + E ζ exactly, where
/// ζ collects per row: for a norm row the noise ξ_s, H(n_s)(T_ρ − I) q^st and
/// [H(C_s n_s) − H(n_s)] T_ρ q^st (ρ the remaining rotation, R_ψ = R̂ R_ρ); for a vector row
/// the noise R̂ᵀ P̂⁻¹ δ_s, the stand error R_ρ(C_s − I) n_s and the second-order rest
/// −½AᵀA n − Aᵀβ − ½|β|² n + A(R_ρ C_s − I) n + (R_ρ − I − [ρ×]) n with A = R̂ᵀP̂⁻¹(γP − P̂)R̂.
/// The bound h on |θ| is the least fixed point of h = |E y| + |E| ζ̄(h), reached from below.
pub(crate) fn posterior_mixed(inp: &MixedInput<'_>) -> Result<MixedPosterior, PosteriorFailure> {
    use crate::method::vector::{MIXED_COUNT, rotation_matrix_q};
    let est = inp.est;
    let n = inp.readings.len();
    let ident = [true; PARAM_COUNT];
    let geo = Geometry::new(inp.p_hat, &ident, 0.0).ok_or(PosteriorFailure::OutOfRange)?;
    let u = geo.u;
    let y = est
        .measurements(inp.readings, &inp.p_hat, &inp.d_hat, &inp.r_hat)
        .ok_or(PosteriorFailure::OutOfRange)?;
    let r = est.apply(&y);
    let c: Vec<Vector3<f64>> = inp.readings.iter().map(|a| u * (a - inp.d_hat)).collect();
    let z: Vec<f64> = y[..n].to_vec();
    // Noise of the norm rows (as in docs/method.md 4.9) and of the vector rows.
    let noise_terms = norm_noise_terms(&c, inp.noise, &u, geo.u_norm);
    let ru = inp.r_hat.transpose() * u;
    let vec_noise: Vec<[f64; 3]> = inp
        .noise
        .iter()
        .map(|d| std::array::from_fn(|k| (0..3).map(|l| ru[(k, l)].abs() * d[l]).sum()))
        .collect();
    let dirs = &est.directions;
    let nu = inp.stand;
    let maps: Vec<[Vector3<f64>; PARAM_COUNT]> = dirs.iter().map(cross_map).collect();
    let dvs: Vec<[Vector3<f64>; PARAM_COUNT]> = dirs.iter().map(dv).collect();
    let dh: Vec<[f64; PARAM_COUNT]> = (0..n)
        .map(|s| stand_change(&dirs[s], &maps[s], &dvs[s], nu))
        .collect();
    let nub = rotation_bound(nu);
    let stand_vec: Vec<Vector3<f64>> = dirs.iter().map(|m| nub * m.abs()).collect();
    let t_back = rotation_matrix_q(&inp.r_hat.transpose());
    let rows = 4 * n;
    let e = &est.matrix;
    let hreg = &est.regressor;
    // ζ̄(h) per row, and h ↦ |r| + |E| ζ̄(h).
    let zeta = |h: &[f64; MIXED_COUNT],
                boxes: &Boxes|
     -> (Vec<f64>, f64, [[f64; PARAM_COUNT]; PARAM_COUNT]) {
        let frob = boxes.ds_abs.iter().map(|v| v * v).sum::<f64>().sqrt();
        let abar = geo.u_norm * frob;
        let bbar = geo.u_norm * boxes.dd.norm();
        let hw = Vector3::new(h[9], h[10], h[11]).norm();
        let rho = hw + abar;
        let tb = rotation_map_bound(&rotation_bound(rho));
        let hq = &h[..PARAM_COUNT];
        let shift: [f64; PARAM_COUNT] =
            std::array::from_fn(|k| (0..PARAM_COUNT).map(|m| tb[k][m] * hq[m]).sum::<f64>());
        let full: [f64; PARAM_COUNT] = std::array::from_fn(|k| hq[k] + shift[k]);
        let second = 0.5 * abar * abar
            + abar * bbar
            + 0.5 * bbar * bbar
            + abar * (rho + 3f64.sqrt() * nu)
            + 0.5 * rho * rho
            + rho.powi(3) / 6.0;
        let rb = rotation_bound(rho);
        let mut out = vec![0.0; rows];
        for s in 0..n {
            out[s] = noise_terms[s]
                + (0..PARAM_COUNT)
                    .map(|k| hreg.get(s, k).abs() * shift[k] + dh[s][k] * full[k])
                    .sum::<f64>();
            let sv = stand_vec[s] + rb * stand_vec[s];
            for k in 0..3 {
                out[n + 3 * s + k] = vec_noise[s][k] + sv[k] + second;
            }
        }
        (out, rho, tb)
    };
    let mut h: [f64; MIXED_COUNT] = std::array::from_fn(|j| r[j].abs());
    let mut dd = Vector3::zeros();
    let mut last: Option<(Vec<f64>, QMap)> = None;
    for _round in 0..200 {
        let hq: [f64; PARAM_COUNT] = std::array::from_fn(|k| {
            (0..PARAM_COUNT)
                .map(|m| t_back[k][m].abs() * h[m])
                .sum::<f64>()
        });
        let boxes = geo.boxes(&hq, &dd).ok_or(PosteriorFailure::OutOfRange)?;
        dd = boxes.dd;
        let (zb, _, tb) = zeta(&h, &boxes);
        let next: [f64; MIXED_COUNT] = std::array::from_fn(|j| {
            r[j].abs() + (0..rows).map(|t| e.get(j, t).abs() * zb[t]).sum::<f64>()
        });
        if !next.iter().all(|v| v.is_finite()) || next.iter().any(|v| *v > METHOD_RANGE_Q) {
            return Err(PosteriorFailure::OutOfRange);
        }
        let changed = (0..MIXED_COUNT).any(|j| (next[j] - h[j]).abs() > 1e-12 * next[j].abs());
        h = next;
        last = Some((zb, tb));
        if !changed {
            break;
        }
    }
    let (zb, tb) = last.ok_or(PosteriorFailure::OutOfRange)?;
    let hq: [f64; PARAM_COUNT] = std::array::from_fn(|k| {
        (0..PARAM_COUNT)
            .map(|m| t_back[k][m].abs() * h[m])
            .sum::<f64>()
    });
    let boxes = geo.boxes(&hq, &dd).ok_or(PosteriorFailure::OutOfRange)?;
    let frob = boxes.ds_abs.iter().map(|v| v * v).sum::<f64>().sqrt();
    let rho = Vector3::new(h[9], h[10], h[11]).norm() + geo.u_norm * frob;
    let Readable {
        half_widths,
        intervals,
    } = geo
        .readable(
            &boxes,
            &hq,
            &[0.0; PARAM_COUNT],
            &inp.d_hat,
            inp.g_error,
            &ident,
        )
        .ok_or(PosteriorFailure::OutOfRange)?;
    if !half_widths.iter().flatten().all(|v| v.is_finite()) {
        return Err(PosteriorFailure::OutOfRange);
    }
    // The linear part of h ↦ |E| ζ̄(h) over q: its spectral radius bound, reported as the
    // contraction.
    let lin: Vec<Vec<f64>> = (0..PARAM_COUNT)
        .map(|j| {
            (0..PARAM_COUNT)
                .map(|m| {
                    (0..n)
                        .map(|s| {
                            let a: f64 = (0..PARAM_COUNT)
                                .map(|k| hreg.get(s, k).abs() * tb[k][m])
                                .sum::<f64>();
                            let b: f64 = dh[s][m]
                                + (0..PARAM_COUNT).map(|k| dh[s][k] * tb[k][m]).sum::<f64>();
                            e.get(j, s).abs() * (a + b)
                        })
                        .sum::<f64>()
                })
                .collect()
        })
        .collect();
    let contraction = spectral_radius_bound(&lin);
    let mut q_bound = [0.0; PARAM_COUNT];
    q_bound.copy_from_slice(&hq);
    let mut r9 = [0.0; PARAM_COUNT];
    r9.copy_from_slice(&r[..PARAM_COUNT]);
    Ok((
        Posterior {
            q_bound,
            half_widths,
            intervals,
            position_bounds: zb,
            noise_terms,
            z,
            r: r9,
            contraction,
        },
        rho,
    ))
}

/// A 9 × 9 map in q coordinates.
type QMap = [[f64; PARAM_COUNT]; PARAM_COUNT];

/// Beyond this bound on a remaining-error component the mixed bound is out of its range.
const METHOD_RANGE_Q: f64 = 0.25;
