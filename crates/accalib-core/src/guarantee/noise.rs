//! The noise budget from the data (docs/method.md 4.8): the standard error of each position
//! mean from batch means of its own samples (pooled per axis over the positions, so that
//! correlated noise up to the batch length is covered), never below the quantisation step; the
//! model error beyond white noise that leave-one-out predictions show; and the drop-one
//! refit of every position (the least-squares hat matrix), which also names a glitch at any
//! position, faces included.
//!
//! Entry points: [`statistical`], [`DropOne`].

use crate::method::observe::Observations;
use crate::method::param::PARAM_COUNT;
use crate::numerics::linalg::DenseMatrix;

/// The multiple of the standard error taken as the bound on a position mean's noise.
pub const KAPPA: f64 = 4.0;

pub use crate::method::observe::{MIN_BATCHES, MIN_POOLED_DOF};

/// A leave-one-out level more than this many times the largest of the other positions'
/// (refitted without it) is set aside as a glitch, and its position is then checked against
/// the others' budget.
pub const GLITCH_FACTOR: f64 = 5.0;

/// The model error is taken from leave-one-out predictions when the plan has at least this
/// many positions beyond the number of parameters.
pub const MIN_REDUNDANCY: usize = 3;

/// The noise the positions' own samples show, normalised (units of g').
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Statistical {
    /// Per position: max(κ · standard error, quantisation step) per axis.
    pub per_position: Vec<[f64; 3]>,
    /// Per position: the standard error alone (κ = 1), per axis.
    pub standard_error: Vec<[f64; 3]>,
    /// κ × the standard error of the worst position, per axis.
    pub worst: [f64; 3],
    /// The quantisation step per axis (0 where none seen).
    pub quantisation: [f64; 3],
    /// The batch length that decided (samples), and in seconds when known.
    pub batch_samples: f64,
    pub batch_s: Option<f64>,
}

/// The noise of each position mean from its samples' batch means (pooled per axis over the
/// positions, the largest over the batch lengths with enough degrees of freedom,
/// [`Observations::pooled_standard_errors`]), κ standard errors and never below the
/// quantisation step. `None` when the positions carry no statistics (means given directly) or
/// too few batches.
pub(crate) fn statistical(obs: &Observations) -> Option<Statistical> {
    let pooled = obs.pooled_standard_errors(MIN_BATCHES, MIN_POOLED_DOF)?;
    let quantisation = pooled.quantisation;
    let mut per_position = Vec::with_capacity(obs.len());
    let mut worst = [0.0f64; 3];
    for se in &pooled.standard_error {
        let b: [f64; 3] = std::array::from_fn(|k| (KAPPA * se[k]).max(quantisation[k]));
        for k in 0..3 {
            worst[k] = worst[k].max(KAPPA * se[k]);
        }
        per_position.push(b);
    }
    Some(Statistical {
        per_position,
        standard_error: pooled.standard_error,
        worst,
        quantisation,
        batch_samples: pooled.batch_samples,
        batch_s: pooled.batch_s,
    })
}

/// The drop-one refit of every position by least squares on the identified columns: with the
/// hat matrix A = H_J H_J⁺, the prediction of position s from the others is
/// Σ_{t≠s} A_st z_t / (1 − A_ss), so its residual is e_s/(1 − A_ss) with e = (I − A) z.
#[derive(Debug, Clone)]
pub(crate) struct DropOne {
    hat: DenseMatrix,
    /// Positions beyond the number of identified parameters.
    pub redundancy: usize,
}

impl DropOne {
    /// The hat matrix of the regressor `h` (N × 9) over the identified columns; `None` when
    /// the columns do not have full rank.
    pub fn new(h: &DenseMatrix, identified: &[bool; PARAM_COUNT]) -> Option<DropOne> {
        let cols: Vec<usize> = (0..PARAM_COUNT).filter(|&j| identified[j]).collect();
        let hj = h.select_columns(&cols);
        let (n, k) = (hj.rows, cols.len());
        if n < k {
            return None;
        }
        // A = H (HᵀH)⁻¹ Hᵀ by a Cholesky factor of the normal matrix (k ≤ 9); the SVD only
        // when that is ill conditioned.
        let hm = nalgebra::DMatrix::from_row_slice(n, k, &hj.data);
        let normal = hm.transpose() * &hm;
        let dmax = (0..k).map(|i| normal[(i, i)]).fold(0.0f64, f64::max);
        let hat = match nalgebra::Cholesky::new(normal.clone()) {
            Some(ch) if (0..k).all(|i| ch.l_dirty()[(i, i)].powi(2) > 1e-10 * dmax) => {
                let x = ch.solve(&hm.transpose());
                let a = &hm * x;
                let mut out = DenseMatrix::zeros(n, n);
                for i in 0..n {
                    for j in 0..n {
                        out.set(i, j, a[(i, j)]);
                    }
                }
                out
            }
            _ => {
                let (pinv, _) = hj.truncated_pinv(k)?;
                hj.matmul(&pinv)
            }
        };
        Some(DropOne {
            hat,
            redundancy: n.saturating_sub(k),
        })
    }

    /// Whether position s (0-based) can be predicted from the others.
    fn leverage_gap(&self, s: usize) -> Option<f64> {
        let g = 1.0 - self.hat.get(s, s);
        (g > 1e-9).then_some(g)
    }

    /// The least-squares fit residuals e = (I − A) z.
    pub fn fit_residuals(&self, z: &[f64]) -> Vec<f64> {
        let n = z.len();
        (0..n)
            .map(|s| z[s] - (0..n).map(|t| self.hat.get(s, t) * z[t]).sum::<f64>())
            .collect()
    }

    /// The drop-one prediction residual of every position (`None` where the others do not
    /// determine it).
    pub fn residuals(&self, z: &[f64]) -> Vec<Option<f64>> {
        let e = self.fit_residuals(z);
        (0..z.len())
            .map(|s| self.leverage_gap(s).map(|g| e[s] / g))
            .collect()
    }

    /// The bound on the drop-one residual of position s for per-position bounds β:
    /// β_s + Σ_{t≠s} |A_st| β_t / (1 − A_ss).
    pub fn bound(&self, s: usize, beta: &[f64]) -> Option<f64> {
        let g = self.leverage_gap(s)?;
        let others: f64 = (0..beta.len())
            .filter(|&t| t != s)
            .map(|t| self.hat.get(s, t).abs() * beta[t])
            .sum();
        Some(beta[s] + others / g)
    }
}

/// The rows `keep` of a matrix.
fn select_rows(m: &DenseMatrix, keep: &[usize]) -> DenseMatrix {
    let mut out = DenseMatrix::zeros(keep.len(), m.cols);
    for (r, &s) in keep.iter().enumerate() {
        out.data[r * m.cols..(r + 1) * m.cols].copy_from_slice(m.row(s));
    }
    out
}

/// The model-error level from drop-one residuals (docs/method.md 4.8): max over positions of
/// |p_s| / w_s. A position whose level exceeds [`GLITCH_FACTOR`] times the largest level of
/// the others, refitted without it, is set aside as a glitch (at most three, 0-based indices
/// returned): a glitch also spoils the others' predictions, so it is removed before they are
/// judged. `None` with fewer than [`MIN_REDUNDANCY`] redundant positions.
pub(crate) fn model_error_level(
    h: &DenseMatrix,
    identified: &[bool; PARAM_COUNT],
    z: &[f64],
    weights: &[f64],
    full: &DropOne,
    search_glitches: bool,
) -> Option<(f64, Vec<usize>)> {
    let levels_of = |keep: &[usize]| -> Option<Vec<(usize, f64)>> {
        let owned;
        let d = if keep.len() == z.len() {
            full
        } else {
            owned = DropOne::new(&select_rows(h, keep), identified)?;
            &owned
        };
        if d.redundancy < MIN_REDUNDANCY {
            return None;
        }
        let zk: Vec<f64> = keep.iter().map(|&s| z[s]).collect();
        let levels: Vec<(usize, f64)> = d
            .residuals(&zk)
            .iter()
            .enumerate()
            .filter_map(|(r, p)| p.map(|p| (keep[r], p.abs() / weights[keep[r]].max(1e-300))))
            .collect();
        (levels.len() >= MIN_REDUNDANCY).then_some(levels)
    };
    let mut keep: Vec<usize> = (0..z.len()).collect();
    let mut levels = levels_of(&keep)?;
    let mut set_aside = Vec::new();
    while search_glitches && set_aside.len() < 3 {
        let Some(&(worst, lw)) = levels.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else {
            break;
        };
        let rest: Vec<usize> = keep.iter().copied().filter(|&s| s != worst).collect();
        let Some(rest_levels) = levels_of(&rest) else {
            break;
        };
        let others = rest_levels.iter().map(|x| x.1).fold(0.0f64, f64::max);
        if lw > GLITCH_FACTOR * others {
            set_aside.push(worst);
            keep = rest;
            levels = rest_levels;
        } else {
            break;
        }
    }
    let level = levels.iter().map(|x| x.1).fold(0.0f64, f64::max);
    Some((level, set_aside))
}

#[cfg(test)]
mod tests {
    use crate::method::observe::BatchMeans;

    #[test]
    fn batch_means_of_white_noise_give_its_standard_error() {
        // A deterministic pseudo-random sequence with unit variance.
        let mut rng = crate::simulate::rng::Rng::new(5);
        let mut bm = BatchMeans::default();
        let n = 4096;
        for _ in 0..n {
            bm.push([rng.normal(), 2.0 * rng.normal(), 0.5], 1);
        }
        let st = bm.finish(Some(0.01));
        // Every level with enough batches gives m·var ≈ σ² (1 and 4 on the first two axes).
        for l in st.levels.iter().filter(|l| l.batches >= 16) {
            let v0 = l.batch_samples * l.variance[0];
            let v1 = l.batch_samples * l.variance[1];
            assert!((v0 - 1.0).abs() < 0.6, "{l:?}");
            assert!((v1 - 4.0).abs() < 2.4, "{l:?}");
            assert_eq!(l.variance[2], 0.0);
        }
        assert_eq!(st.levels[0].batches, n);
        assert_eq!(st.levels[3].batch_samples, 8.0);
    }

    #[test]
    fn random_walk_shows_at_long_batches() {
        // A random walk: the long-run variance grows with the batch length.
        let mut rng = crate::simulate::rng::Rng::new(9);
        let mut bm = BatchMeans::default();
        let mut x = 0.0;
        for _ in 0..4096 {
            x += 0.01 * rng.normal();
            bm.push([rng.normal() + x, 0.0, 0.0], 1);
        }
        let st = bm.finish(None);
        let lr: Vec<f64> = st
            .levels
            .iter()
            .filter(|l| l.batches >= 8)
            .map(|l| l.batch_samples * l.variance[0])
            .collect();
        assert!(lr.last().unwrap() > &(3.0 * lr[0]), "{lr:?}");
    }

    #[test]
    fn quantised_readings_keep_their_step() {
        let mut bm = BatchMeans::default();
        for i in 0..100 {
            bm.push([(i % 3) as f64 * 0.5, 7.0, 1.0 + (i % 2) as f64 * 0.25], 1);
        }
        let st = bm.finish(None);
        assert_eq!(st.resolution, [0.5, 0.0, 0.25]);
    }
}
