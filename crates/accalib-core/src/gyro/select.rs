//! The gyro model chosen by its error on motions it did not see (docs/method.md 10.12): bias
//! only (the nominal scale and axes), + the three scale errors, + the six misalignments, +
//! the g-sensitivity. Each candidate is refitted without each motion in turn, on the rows
//! linearised at the full fit (d(X) ≈ c + J X, c = d(X̂) − J X̂: the residual with the nominal
//! matrix, to first order), and predicts that motion's residual; the candidate with the
//! smallest RMS of those predictions is kept, or the simplest one within one standard error of
//! it (the paired per-motion difference). On a
//! hand-held session the integration error of the motions is what the full model would
//! otherwise fit: twelve parameters to it, and unseen motions carried worse than with the
//! nominal gyro.
//!
//! Entry points: [`GyroModelKind`], [`GyroModelChoice`], `leave_motions_out`.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Which parameters of the gyro are fitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GyroModelKind {
    /// The bias from the rests; nominal scale and axes.
    BiasOnly,
    /// The bias and the three scale errors (the diagonal of X_g).
    Scale,
    /// The bias and the whole matrix X_g (scale errors and misalignments).
    Matrix,
    /// The bias, the whole matrix and the g-sensitivity.
    MatrixAndGSensitivity,
}

impl GyroModelKind {
    /// The spelling in files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            GyroModelKind::BiasOnly => "bias-only",
            GyroModelKind::Scale => "scale",
            GyroModelKind::Matrix => "matrix",
            GyroModelKind::MatrixAndGSensitivity => "matrix-and-g-sensitivity",
        }
    }

    /// The entries of X_g (column 3a + b is X_ab) this model fits.
    pub(crate) fn free(self) -> Vec<usize> {
        match self {
            GyroModelKind::BiasOnly => Vec::new(),
            GyroModelKind::Scale => vec![0, 4, 8],
            GyroModelKind::Matrix | GyroModelKind::MatrixAndGSensitivity => (0..9).collect(),
        }
    }
}

impl std::fmt::Display for GyroModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One candidate's score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CandidateScore {
    /// The candidate.
    pub model: GyroModelKind,
    /// The RMS over the motions of the angle between the carried and the measured vertical,
    /// each motion predicted by the candidate fitted without it (degrees).
    pub held_out_rms_deg: f64,
    /// The same with the candidate fitted on every motion (degrees).
    pub in_sample_rms_deg: f64,
    /// Per motion, its residual angle predicted without it (degrees), in time order.
    #[serde(default)]
    pub held_out_deg: Vec<f64>,
}

/// How the gyro model was chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GyroModelChoice {
    /// The model kept.
    pub chosen: GyroModelKind,
    /// Every candidate scored, simplest first.
    pub candidates: Vec<CandidateScore>,
    /// The motions the scores are over.
    pub motions: usize,
}

impl GyroModelChoice {
    /// The score of one candidate.
    pub fn score(&self, model: GyroModelKind) -> Option<&CandidateScore> {
        self.candidates.iter().find(|c| c.model == model)
    }
}

/// A candidate's weighted least-squares solution on the rows `keep` (free columns `free`):
/// minimise Σ w_r² (c_r + J_r,free x)²; `None` when singular.
fn solve(
    j: &DMatrix<f64>,
    c: &DVector<f64>,
    w: &[f64],
    free: &[usize],
    keep: &dyn Fn(usize) -> bool,
) -> Option<DVector<f64>> {
    let k = free.len();
    if k == 0 {
        return Some(DVector::zeros(0));
    }
    let mut a = DMatrix::zeros(k, k);
    let mut b = DVector::zeros(k);
    for r in 0..j.nrows() {
        if !keep(r) {
            continue;
        }
        let w2 = w[r] * w[r];
        for p in 0..k {
            let jp = j[(r, free[p])];
            b[p] -= w2 * jp * c[r];
            for q in p..k {
                a[(p, q)] += w2 * jp * j[(r, free[q])];
            }
        }
    }
    for p in 0..k {
        for q in 0..p {
            a[(p, q)] = a[(q, p)];
        }
    }
    let scale = (0..k).map(|p| a[(p, p)]).fold(0.0f64, f64::max);
    let ch = a.cholesky()?;
    // A direction with almost no information is not a fit.
    if (0..k).any(|p| ch.l_dirty()[(p, p)].powi(2) < 1e-10 * scale) {
        return None;
    }
    Some(ch.solve(&b))
}

/// The residual of motion `m` (rows 3m..3m+3) at the candidate's solution `x`.
fn motion_residual(
    j: &DMatrix<f64>,
    c: &DVector<f64>,
    free: &[usize],
    x: &DVector<f64>,
    m: usize,
) -> f64 {
    (0..3)
        .map(|i| {
            let r = 3 * m + i;
            let v = c[r]
                + free
                    .iter()
                    .zip(x.iter())
                    .map(|(&f, v)| j[(r, f)] * v)
                    .sum::<f64>();
            v * v
        })
        .sum::<f64>()
        .sqrt()
}

/// The held-out and in-sample RMS residual angles (degrees) of a candidate: rows of `motions`
/// motions (three each) first, then the annotated rotations' rows (always in the fit). `None`
/// when a fit without one motion is singular (the candidate is not determined).
pub(crate) fn leave_motions_out(
    j: &DMatrix<f64>,
    c: &DVector<f64>,
    w: &[f64],
    motions: usize,
    model: GyroModelKind,
) -> Option<CandidateScore> {
    let free = model.free();
    let all = solve(j, c, w, &free, &|_| true)?;
    let mut per_motion = Vec::with_capacity(motions);
    let mut inside = 0.0;
    for m in 0..motions {
        let x = solve(j, c, w, &free, &|r| r / 3 != m || r >= 3 * motions)?;
        per_motion.push(motion_residual(j, c, &free, &x, m));
        inside += motion_residual(j, c, &free, &all, m).powi(2);
    }
    let n = motions.max(1) as f64;
    Some(CandidateScore {
        model,
        held_out_rms_deg: (per_motion.iter().map(|v| v * v).sum::<f64>() / n)
            .sqrt()
            .to_degrees(),
        in_sample_rms_deg: (inside / n).sqrt().to_degrees(),
        held_out_deg: per_motion.iter().map(|v| v.to_degrees()).collect(),
    })
}

/// The model kept (the one-standard-error rule): the simplest candidate whose held-out error
/// exceeds the best candidate's by no more than one standard error of their per-motion
/// difference. A richer model is kept only when the motions it did not see say, beyond their
/// own scatter, that it predicts better.
pub(crate) fn choose(candidates: &[CandidateScore]) -> Option<GyroModelKind> {
    let best = candidates
        .iter()
        .min_by(|a, b| a.held_out_rms_deg.total_cmp(&b.held_out_rms_deg))?;
    candidates
        .iter()
        .find(|c| {
            let n = c.held_out_deg.len().min(best.held_out_deg.len());
            if n < 2 {
                return c.model == best.model;
            }
            let d: Vec<f64> = (0..n)
                .map(|m| c.held_out_deg[m].powi(2) - best.held_out_deg[m].powi(2))
                .collect();
            let mean = d.iter().sum::<f64>() / n as f64;
            let var = d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            mean <= (var / n as f64).sqrt()
        })
        .map(|c| c.model)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows whose residuals are pure noise: every fitted model is worse on unseen motions than
    /// the nominal one, and the nominal one is chosen; rows with a real scale error choose the
    /// scale.
    #[test]
    fn the_held_out_error_chooses_what_the_motions_support() {
        let mut rng = crate::simulate::rng::Rng::new(9);
        let motions = 20;
        let j = DMatrix::from_fn(3 * motions, 9, |_, _| rng.symmetric(1.0));
        let noise = DVector::from_fn(3 * motions, |_, _| 1e-3 * rng.normal());
        let w = vec![1.0; 3 * motions];
        let score = |c: &DVector<f64>| -> Vec<CandidateScore> {
            [
                GyroModelKind::BiasOnly,
                GyroModelKind::Scale,
                GyroModelKind::Matrix,
            ]
            .iter()
            .map(|&m| leave_motions_out(&j, c, &w, motions, m).unwrap())
            .collect()
        };
        let s = score(&noise);
        assert_eq!(choose(&s), Some(GyroModelKind::BiasOnly), "{s:?}");
        assert!(s[2].in_sample_rms_deg < s[0].in_sample_rms_deg);
        assert!(s[2].held_out_rms_deg > s[0].held_out_rms_deg);
        // A real scale error of 1e-2 on axis 2 (column 4): the residual at nominal is −J x.
        let mut x = DVector::zeros(9);
        x[4] = 1e-2;
        let c = &noise - &j * &x;
        let s = score(&c);
        assert_eq!(choose(&s), Some(GyroModelKind::Scale), "{s:?}");
    }
}
