//! The guaranteed bound of a candidate subset (docs/method.md 11.2): the nine LPs (4.1), (4.2)
//! of the plan bounds over the chosen rows, each with its weights l and its certificate y, and
//! the design objectives built on them (the worst parameter, a weighted sum, the corrected
//! specific force over all directions).
//!
//! Entry points: [`Objective`], [`Problem`], [`Problem::evaluate`].

use crate::error::{Error, Result};
use crate::method::minimax::solve_one;
use crate::method::param::{PARAM_COUNT, Param, regressor};
use crate::method::plan::{identifiable_parameters, regressor_matrix};
use crate::numerics::lp::LinearProgram;
use nalgebra::{SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BinaryHeap;

/// What a design minimises.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Objective {
    /// The largest of the nine guaranteed errors (the worst noise factor of `accalib bound`).
    #[default]
    Worst,
    /// Σ_j c_j × (guaranteed error of q_j), with c_j ≥ 0 in q order (docs/method.md 2.2).
    Weighted {
        /// The weights c_j, one per parameter.
        weights: [f64; PARAM_COUNT],
    },
    /// The guaranteed error of the corrected specific force, the largest over its three
    /// components and over every direction of a force of 1 g' (docs/method.md 11.3).
    Force,
}

impl Objective {
    /// Read `worst`, `sum` (all weights 1), `weighted:C1,...,C9` or `force`.
    pub fn parse(text: &str) -> Result<Objective> {
        let bad = |reason: String| Error::InvalidOption {
            option: "objective".into(),
            reason,
        };
        let t = text.trim();
        let (head, rest) = match t.split_once(':') {
            Some((h, r)) => (h.trim().to_ascii_lowercase(), Some(r)),
            None => (t.to_ascii_lowercase(), None),
        };
        match (head.as_str(), rest) {
            ("worst", None) => Ok(Objective::Worst),
            ("force", None) => Ok(Objective::Force),
            ("sum", None) => Ok(Objective::Weighted {
                weights: [1.0; PARAM_COUNT],
            }),
            ("weighted", Some(r)) => {
                let parts: Vec<&str> = r.split(',').map(str::trim).collect();
                if parts.len() != PARAM_COUNT {
                    return Err(bad(format!(
                        "`{t}`: give nine weights c1,...,c9 in the parameter order bias_1..3, scale_error_1..3, skew_12, skew_13, skew_23; got {}",
                        parts.len()
                    )));
                }
                let mut w = [0.0; PARAM_COUNT];
                for (j, p) in parts.iter().enumerate() {
                    w[j] = p
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite() && *v >= 0.0)
                        .ok_or_else(|| {
                            bad(format!(
                                "`{t}`: the weight of {} must be a number ≥ 0, got `{}`",
                                Param::ALL[j].name(),
                                crate::io::columns::quote(p)
                            ))
                        })?;
                }
                Objective::Weighted { weights: w }.validated()
            }
            ("weighted", None) => Err(bad(
                "`weighted` needs its nine weights: `weighted:C1,...,C9`".into(),
            )),
            _ => Err(bad(format!(
                "unknown objective `{}`; give `worst` (the largest of the nine bounds), `sum`, `weighted:C1,...,C9` or `force` (the corrected specific force over all directions)",
                crate::io::columns::quote(t)
            ))),
        }
    }

    /// Check the weights of a weighted objective (≥ 0, finite, not all zero).
    pub fn validated(self) -> Result<Objective> {
        if let Objective::Weighted { weights } = &self
            && (weights.iter().any(|w| !(w.is_finite() && *w >= 0.0))
                || !weights.iter().any(|w| *w > 0.0))
        {
            return Err(Error::InvalidOption {
                option: "objective".into(),
                reason: format!(
                    "the weights of a weighted objective must be ≥ 0 and not all zero, got {weights:?}"
                ),
            });
        }
        Ok(self)
    }

    /// A name for reports.
    pub fn describe(&self) -> String {
        match self {
            Objective::Worst => "the worst of the nine guaranteed errors".into(),
            Objective::Weighted { weights } => {
                if weights.iter().all(|w| *w == 1.0) {
                    "the sum of the nine guaranteed errors".into()
                } else {
                    format!("the weighted sum of the guaranteed errors (weights {weights:?})")
                }
            }
            Objective::Force => {
                "the guaranteed error of the corrected specific force over all directions".into()
            }
        }
    }
}

/// The bound of one subset.
#[derive(Debug, Clone)]
pub(crate) struct Evaluation {
    /// Candidate indices (sorted).
    pub set: Vec<usize>,
    /// The guaranteed error per parameter (∞ when not identified).
    pub bounds: [f64; PARAM_COUNT],
    /// The LP weights l_j over `set`, one row per parameter (empty when not identified).
    pub rows: Vec<Vec<f64>>,
    /// The certificates y_j (the dual of (4.1)).
    pub certificates: Vec<[f64; PARAM_COUNT]>,
    /// The objective's value.
    pub value: f64,
    /// Σ_j bounds, the tie-break.
    pub secondary: f64,
    /// A smooth stand-in for the objective, used first by the exchange: (Σ_j V_j¹⁶)^(1/16)
    /// for the worst parameter (within a factor 9^(1/16) of it, and without its plateaus),
    /// the objective itself otherwise.
    pub smooth: f64,
    /// Whether the LPs stopped early, the value being only a lower bound that reached the
    /// cut-off (docs/method.md 11.4).
    pub partial: bool,
    /// Where the force objective is largest: (component, direction).
    pub force_at: Option<(usize, [f64; 3])>,
}

impl Evaluation {
    /// Whether this is better than `other` (objective first, then the sum of the bounds).
    pub fn better_than(&self, other: &Evaluation) -> bool {
        const REL: f64 = 1e-9;
        // The sum of the bounds only breaks ties, and only by a visible amount.
        const TIE: f64 = 1e-6;
        if !self.value.is_finite() {
            return false;
        }
        if !other.value.is_finite() {
            return true;
        }
        if self.value < other.value * (1.0 - REL) {
            return true;
        }
        self.value <= other.value * (1.0 + REL) && self.secondary < other.secondary * (1.0 - TIE)
    }

    /// Whether this is better than `other` by the smooth stand-in (then the objective).
    pub fn smoother_than(&self, other: &Evaluation) -> bool {
        if !self.smooth.is_finite() {
            return false;
        }
        if !other.smooth.is_finite() {
            return true;
        }
        self.smooth < other.smooth * (1.0 - 1e-9)
    }

    /// Whether the nine parameters are identified.
    pub fn identified(&self) -> bool {
        !self.partial && self.bounds.iter().all(|b| b.is_finite())
    }

    /// The value of a subset that does not identify the nine parameters.
    pub fn infinite(set: Vec<usize>) -> Evaluation {
        Evaluation {
            set,
            bounds: [f64::INFINITY; PARAM_COUNT],
            rows: Vec::new(),
            certificates: Vec::new(),
            value: f64::INFINITY,
            secondary: f64::INFINITY,
            smooth: f64::INFINITY,
            partial: false,
            force_at: None,
        }
    }
}

/// The candidates with their H rows and noise weights, and the objective.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    pub directions: Vec<Vector3<f64>>,
    pub h: Vec<[f64; PARAM_COUNT]>,
    /// δ̄_s of each candidate (noise plus the stand term, docs/method.md 11.5).
    pub weights: Vec<f64>,
    pub g_error: f64,
    pub objective: Objective,
}

impl Problem {
    pub fn new(
        directions: Vec<Vector3<f64>>,
        weights: Vec<f64>,
        g_error: f64,
        objective: Objective,
    ) -> Problem {
        let h = directions.iter().map(regressor).collect();
        Problem {
            directions,
            h,
            weights,
            g_error,
            objective,
        }
    }

    fn systematic(&self, n: usize) -> Vec<(Vec<f64>, f64)> {
        if self.g_error > 0.0 {
            vec![(vec![1.0; n], self.g_error)]
        } else {
            Vec::new()
        }
    }

    /// The nine LPs over the subset `set` (indices into the candidates, repeats allowed) and the
    /// objective. A subset that does not identify all nine parameters gets ∞; an LP the solver
    /// does not solve is an error.
    pub fn evaluate(&self, set: &[usize]) -> Result<Evaluation> {
        self.evaluate_until(set, f64::INFINITY, &[], false)
    }

    /// [`Problem::evaluate`], stopping as soon as the LPs solved so far put the objective (or,
    /// with `smooth`, its smooth stand-in) at or above `cutoff` (the worst parameter or a
    /// weighted sum; the result is then `partial`), solving the parameters in the order `first`
    /// (then the others).
    pub fn evaluate_until(
        &self,
        set: &[usize],
        cutoff: f64,
        first: &[usize],
        smooth: bool,
    ) -> Result<Evaluation> {
        let dirs: Vec<Vector3<f64>> = set.iter().map(|&i| self.directions[i]).collect();
        let mut set_sorted = set.to_vec();
        set_sorted.sort_unstable();
        let infinite = || Evaluation::infinite(set_sorted.clone());
        if dirs.len() < PARAM_COUNT {
            return Ok(infinite());
        }
        let (ident, _) = identifiable_parameters(&dirs);
        if !ident.iter().all(|&b| b) {
            return Ok(infinite());
        }
        let h = regressor_matrix(&dirs);
        let cols: Vec<usize> = (0..PARAM_COUNT).collect();
        let w: Vec<f64> = set.iter().map(|&i| self.weights[i]).collect();
        let systematic = self.systematic(dirs.len());
        let mut bounds = [0.0; PARAM_COUNT];
        let mut rows = vec![Vec::new(); PARAM_COUNT];
        let mut certificates = vec![[0.0; PARAM_COUNT]; PARAM_COUNT];
        let mut order: Vec<usize> = first.iter().copied().filter(|&j| j < PARAM_COUNT).collect();
        order.extend((0..PARAM_COUNT).filter(|j| !first.contains(j)));
        // Nine positions and no systematic column: Hᵀl = e_j has the one solution
        // l = H⁻ᵀe_j, and y = H⁻¹(δ̄ ∘ sign l) is its certificate (docs/method.md 11.2).
        let square = if dirs.len() == PARAM_COUNT && systematic.is_empty() {
            SMatrix::<f64, PARAM_COUNT, PARAM_COUNT>::from_fn(|s, k| h.get(s, k)).try_inverse()
        } else {
            None
        };
        let mut so_far = 0.0;
        for &j in &order {
            let (l, y, value) = match &square {
                Some(inv) => {
                    let l: Vec<f64> = (0..PARAM_COUNT).map(|s| inv[(j, s)]).collect();
                    let value: f64 = l.iter().zip(&w).map(|(a, b)| a.abs() * b).sum();
                    let v = SVector::<f64, PARAM_COUNT>::from_fn(|s, _| {
                        w[s] * if l[s] > 0.0 {
                            1.0
                        } else if l[s] < 0.0 {
                            -1.0
                        } else {
                            0.0
                        }
                    });
                    let y: Vec<f64> = (inv * v).iter().copied().collect();
                    (l, y, value)
                }
                None => {
                    let what = format!(
                        "the guaranteed error of {} (a candidate plan of the design)",
                        Param::ALL[j].name()
                    );
                    let (l, y, value, _, _) = solve_one(&h, &cols, j, &w, &systematic, &what)?;
                    (l, y, value)
                }
            };
            bounds[j] = value;
            rows[j] = l;
            certificates[j].copy_from_slice(&y[..PARAM_COUNT]);
            so_far = match &self.objective {
                Objective::Worst if smooth => so_far + value.powi(16),
                Objective::Worst => f64::max(so_far, value),
                Objective::Weighted { weights } => so_far + weights[j] * value,
                Objective::Force => 0.0,
            };
            let reached = match &self.objective {
                Objective::Worst if smooth => so_far.powf(1.0 / 16.0),
                _ => so_far,
            };
            if reached >= cutoff {
                let so_far = reached;
                let mut e = infinite();
                e.value = so_far;
                e.smooth = so_far;
                e.partial = true;
                return Ok(e);
            }
        }
        let mut e = Evaluation {
            set: set_sorted,
            bounds,
            rows,
            certificates,
            value: 0.0,
            secondary: bounds.iter().sum(),
            smooth: 0.0,
            partial: false,
            force_at: None,
        };
        match &self.objective {
            Objective::Worst => e.value = bounds.iter().copied().fold(0.0, f64::max),
            Objective::Weighted { weights } => {
                e.value = weights.iter().zip(&bounds).map(|(c, b)| c * b).sum()
            }
            Objective::Force => {
                let (v, at) = force_bound(&dirs, &w, self.g_error, &e.rows);
                e.value = v;
                e.force_at = Some(at);
            }
        }
        e.smooth = match &self.objective {
            Objective::Worst => bounds
                .iter()
                .map(|b| b.powi(16))
                .sum::<f64>()
                .powf(1.0 / 16.0),
            _ => e.value,
        };
        // The rows belong to the order of `set`; keep them aligned with the sorted set.
        let mut order: Vec<usize> = (0..set.len()).collect();
        order.sort_by_key(|&k| set[k]);
        for r in e.rows.iter_mut() {
            *r = order.iter().map(|&k| r[k]).collect();
        }
        Ok(e)
    }

    /// The LP (4.1) for a general functional: min Σ δ̄_s |l_s| + ε̄_g |1ᵀl| s.t. Hᵀl = c over all
    /// candidates (a lower bound for every subset, docs/method.md 11.4).
    pub fn functional_bound(&self, c: &[f64; PARAM_COUNT]) -> Result<f64> {
        let n = self.directions.len();
        let mut cost = vec![0.0; 2 * n + 1];
        cost[n..2 * n].copy_from_slice(&self.weights);
        cost[2 * n] = self.g_error;
        let mut lp = LinearProgram::new(cost);
        for (j, cj) in c.iter().enumerate() {
            let row: Vec<(usize, f64)> = (0..n)
                .filter_map(|s| {
                    let v = self.h[s][j];
                    (v != 0.0).then_some((s, v))
                })
                .collect();
            lp.equalities.push((row, *cj));
        }
        for s in 0..n {
            lp.inequalities.push((vec![(s, 1.0), (n + s, -1.0)], 0.0));
            lp.inequalities.push((vec![(s, -1.0), (n + s, -1.0)], 0.0));
        }
        let mut plus: Vec<(usize, f64)> = (0..n).map(|s| (s, 1.0)).collect();
        let mut minus: Vec<(usize, f64)> = (0..n).map(|s| (s, -1.0)).collect();
        plus.push((2 * n, -1.0));
        minus.push((2 * n, -1.0));
        lp.inequalities.push((plus, 0.0));
        lp.inequalities.push((minus, 0.0));
        let sol =
            lp.solve("the lower bound of the corrected specific force over all candidates")?;
        Ok(sol.objective)
    }
}

/// The functional of component i of the corrected specific force error at a force of 1 g'
/// along n: e_i(n) = δΔ̃_i + Σ_k δS_ik n_k, with S_ii = x_ii and S_ik = Δ_ik / 2
/// (docs/method.md 11.3).
pub(crate) fn force_functional(i: usize, n: &[f64; 3]) -> [f64; PARAM_COUNT] {
    let mut c = [0.0; PARAM_COUNT];
    c[i] = 1.0;
    for k in 0..3 {
        if k == i {
            c[3 + i] += n[k];
        } else {
            let p = Param::ALL[6..]
                .iter()
                .position(|p| p.pair() == Some((i.min(k), i.max(k))))
                .expect("every pair of axes has a skew parameter");
            c[6 + p] += 0.5 * n[k];
        }
    }
    c
}

/// The guaranteed bound of the corrected specific force for the estimate with rows `rows`
/// (9 × n): the largest over i and unit n of Σ_s δ̄_s |c_i(n)ᵀ L_s| + ε̄_g |c_i(n)ᵀ L 1|, by a
/// Lipschitz branch and bound over the six faces of the cube (docs/method.md 11.3). The value
/// returned is an upper bound within 10⁻³ (relative) of the supremum (looser when the 20,000
/// cells run out), and the point where the largest value was found.
pub(crate) fn force_bound(
    _dirs: &[Vector3<f64>],
    w: &[f64],
    g_error: f64,
    rows: &[Vec<f64>],
) -> (f64, (usize, [f64; 3])) {
    let n = w.len();
    let mut best_upper: f64 = 0.0;
    let mut best_at = (0usize, [0.0, 0.0, 1.0]);
    for i in 0..3 {
        // e_i(n) per position s: a_s + b_s · n, with c_i(n) = e_i + Σ_k n_k d_k.
        let a: Vec<f64> = rows[i].clone();
        let mut b = vec![[0.0; 3]; n];
        for k in 0..3 {
            let mut unit = [0.0; 3];
            unit[k] = 1.0;
            let mut d = force_functional(i, &unit);
            d[i] -= 1.0;
            for s in 0..n {
                b[s][k] = (0..PARAM_COUNT).map(|j| d[j] * rows[j][s]).sum();
            }
        }
        let sa: f64 = a.iter().sum();
        let sb: [f64; 3] = std::array::from_fn(|k| b.iter().map(|v| v[k]).sum());
        let f = |v: &[f64; 3]| -> f64 {
            let mut t = 0.0;
            for s in 0..n {
                t += w[s] * (a[s] + b[s][0] * v[0] + b[s][1] * v[1] + b[s][2] * v[2]).abs();
            }
            t + g_error * (sa + sb[0] * v[0] + sb[1] * v[1] + sb[2] * v[2]).abs()
        };
        let lip: f64 = (0..n)
            .map(|s| w[s] * (b[s][0].powi(2) + b[s][1].powi(2) + b[s][2].powi(2)).sqrt())
            .sum::<f64>()
            + g_error * (sb[0].powi(2) + sb[1].powi(2) + sb[2].powi(2)).sqrt();
        let (upper, at) = maximise_on_sphere(&f, lip);
        if upper > best_upper {
            best_upper = upper;
            best_at = (i, at);
        }
    }
    (best_upper, best_at)
}

#[derive(PartialEq)]
struct Cell {
    upper: f64,
    face: usize,
    u: f64,
    v: f64,
    half: f64,
}

impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cell {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.upper.total_cmp(&o.upper)
    }
}

fn face_point(face: usize, u: f64, v: f64) -> [f64; 3] {
    let sign = if face.is_multiple_of(2) { 1.0 } else { -1.0 };
    let p = match face / 2 {
        0 => [sign, u, v],
        1 => [u, sign, v],
        _ => [u, v, sign],
    };
    let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / r, p[1] / r, p[2] / r]
}

/// Relative precision of the force objective: its upper bound is within this of the supremum.
const FORCE_TOLERANCE: f64 = 1e-3;

/// The supremum over the unit sphere of f, Lipschitz with constant `lip` in R³: cells of the
/// cube's faces, each bounded by f(centre) + lip·(half-diagonal), since the radial projection
/// onto the sphere from outside the ball is 1-Lipschitz. Stops when the largest upper bound is
/// within [`FORCE_TOLERANCE`] of the best value found (or after 20,000 cells, still an upper
/// bound); returns the upper bound.
fn maximise_on_sphere(f: &impl Fn(&[f64; 3]) -> f64, lip: f64) -> (f64, [f64; 3]) {
    const START: usize = 4;
    let mut heap = BinaryHeap::new();
    let mut best = f64::NEG_INFINITY;
    let mut best_at = [0.0, 0.0, 1.0];
    let h0 = 1.0 / START as f64;
    for face in 0..6 {
        for iu in 0..START {
            for iv in 0..START {
                let u = -1.0 + (2 * iu + 1) as f64 * h0;
                let v = -1.0 + (2 * iv + 1) as f64 * h0;
                let p = face_point(face, u, v);
                let val = f(&p);
                if val > best {
                    best = val;
                    best_at = p;
                }
                heap.push(Cell {
                    upper: val + lip * h0 * std::f64::consts::SQRT_2,
                    face,
                    u,
                    v,
                    half: h0,
                });
            }
        }
    }
    let mut cells = 0usize;
    while let Some(c) = heap.pop() {
        if c.upper <= best + FORCE_TOLERANCE * best.abs().max(1e-300) || cells > 20_000 {
            return (c.upper.max(best), best_at);
        }
        cells += 1;
        let h = c.half / 2.0;
        for (du, dv) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            let u = c.u + du * h;
            let v = c.v + dv * h;
            let p = face_point(c.face, u, v);
            let val = f(&p);
            if val > best {
                best = val;
                best_at = p;
            }
            heap.push(Cell {
                upper: val + lip * h * std::f64::consts::SQRT_2,
                face: c.face,
                u,
                v,
                half: h,
            });
        }
    }
    (best, best_at)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_functional_is_the_corrected_force_error() {
        // e_2 at n = (0.6, 0, 0.8): δΔ̃2 + δS21 0.6 + δS23 0.8 = δΔ̃2 + 0.3 δΔ12 + 0.4 δΔ23.
        let c = force_functional(1, &[0.6, 0.0, 0.8]);
        assert_eq!(c, [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.3, 0.0, 0.4]);
    }

    #[test]
    fn the_sphere_maximum_is_found_and_bounded() {
        // f(n) = |n1 + 2 n2| has maximum √5.
        let f = |v: &[f64; 3]| (v[0] + 2.0 * v[1]).abs();
        let (upper, at) = maximise_on_sphere(&f, 5f64.sqrt());
        assert!(upper >= 5f64.sqrt() - 1e-12 && upper <= 5f64.sqrt() * (1.0 + 2e-3));
        assert!((f(&at) - 5f64.sqrt()).abs() < 5e-3);
    }
}
