//! The minimax estimator (docs/method.md 4.1, 4.2): for each parameter q_j the weights l that
//! minimise the guaranteed error Σ_s δ̄_s |l_s| + Σ_k w̄_k |g_kᵀ l| subject to unbiasedness
//! H_Jᵀ l = e_j over the identified columns J. The same LP gives the plan bounds of
//! [`crate::guarantee::plan_bounds`]; here it gives the estimator's rows.

use crate::error::Result;
use crate::method::param::PARAM_COUNT;
use crate::method::plan::{Plan, regressor_matrix};
use crate::numerics::linalg::DenseMatrix;
use crate::numerics::lp::{LinearProgram, LpStatus};
use nalgebra::Vector3;

/// Weights below this fraction of the largest weight are set to exactly zero.
pub const WEIGHT_THRESHOLD: f64 = 1e-7;

/// One solved LP (4.2): weights, certificate, guaranteed value, status, iterations.
pub(crate) type OneBound = (Vec<f64>, Vec<f64>, f64, LpStatus, u32);

/// Solve the LP (4.2) for parameter j of the identified columns `cols` of H.
pub(crate) fn solve_one(
    h_cols: &DenseMatrix,
    cols: &[usize],
    j: usize,
    weights: &[f64],
    systematic: &[(Vec<f64>, f64)],
    what: &str,
) -> Result<OneBound> {
    let n = h_cols.rows;
    let m = systematic.len();
    // x = [l (n); t (n); u (m)]
    let mut cost = vec![0.0; 2 * n + m];
    cost[n..2 * n].copy_from_slice(weights);
    for (k, (_, w)) in systematic.iter().enumerate() {
        cost[2 * n + k] = *w;
    }
    let mut lp = LinearProgram::new(cost);
    let jj = cols
        .iter()
        .position(|&c| c == j)
        .expect("j is an identified column (invariant)");
    for (c, _) in cols.iter().enumerate() {
        let row: Vec<(usize, f64)> = (0..n)
            .filter_map(|s| {
                let v = h_cols.get(s, c);
                (v != 0.0).then_some((s, v))
            })
            .collect();
        lp.equalities.push((row, if c == jj { 1.0 } else { 0.0 }));
    }
    for s in 0..n {
        lp.inequalities.push((vec![(s, 1.0), (n + s, -1.0)], 0.0));
        lp.inequalities.push((vec![(s, -1.0), (n + s, -1.0)], 0.0));
    }
    for (k, (g, _)) in systematic.iter().enumerate() {
        let mut plus: Vec<(usize, f64)> = g
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .map(|(s, v)| (s, *v))
            .collect();
        let mut minus: Vec<(usize, f64)> = plus.iter().map(|(s, v)| (*s, -v)).collect();
        plus.push((2 * n + k, -1.0));
        minus.push((2 * n + k, -1.0));
        lp.inequalities.push((plus, 0.0));
        lp.inequalities.push((minus, 0.0));
    }
    let sol = lp.solve(what)?;
    let mut l = sol.x[..n].to_vec();
    let lmax = l.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for v in l.iter_mut() {
        if v.abs() < WEIGHT_THRESHOLD * lmax {
            *v = 0.0;
        }
    }
    let mut cert = vec![0.0; cols.iter().map(|c| c + 1).fold(PARAM_COUNT, usize::max)];
    for (c, &col) in cols.iter().enumerate() {
        cert[col] = sol.y_equalities[c];
    }
    // The guaranteed error of the thresholded weights, recomputed exactly.
    let mut value: f64 = l.iter().zip(weights).map(|(a, w)| a.abs() * w).sum();
    for (g, w) in systematic {
        value += w * g.iter().zip(&l).map(|(a, b)| a * b).sum::<f64>().abs();
    }
    Ok((l, cert, value, sol.status, sol.iterations))
}

/// The rows L (9 × N) of the minimax estimator for the actual directions: the LP weights
/// under per-axis noise (docs/method.md 4.1): position s weighs Σ_k |n_sk| δ̄_k with the
/// per-axis bounds `axes` (‖n_s‖₁ for equal bounds). Rows of unidentified parameters are zero.
pub(crate) fn minimax_rows(
    plan: &Plan,
    directions: &[Vector3<f64>],
    axes: [f64; 3],
) -> Result<DenseMatrix> {
    let weights: Vec<f64> = directions
        .iter()
        .map(|n| (0..3).map(|k| n[k].abs() * axes[k]).sum())
        .collect();
    minimax_rows_for(plan, directions, &weights)
}

/// [`minimax_rows`] with each position's error bound given (relative; docs/method.md (4.1)
/// with δ̄_s per position).
pub(crate) fn minimax_rows_for(
    plan: &Plan,
    directions: &[Vector3<f64>],
    weights: &[f64],
) -> Result<DenseMatrix> {
    minimax_rows_masked(plan, directions, weights, plan.identifiable())
}

/// [`minimax_rows_for`] on the identified columns `ident` only.
pub(crate) fn minimax_rows_masked(
    plan: &Plan,
    directions: &[Vector3<f64>],
    weights: &[f64],
    ident: [bool; PARAM_COUNT],
) -> Result<DenseMatrix> {
    let cols: Vec<usize> = (0..PARAM_COUNT).filter(|&j| ident[j]).collect();
    let h = regressor_matrix(directions).select_columns(&cols);
    let n = directions.len();
    let mut l = DenseMatrix::zeros(PARAM_COUNT, n);
    // One LP per parameter, independent of the others: spread over the cores.
    let rows = crate::numerics::parallel::map(&cols, |&j| {
        let what = format!(
            "the minimax estimator of {} (plan `{}`)",
            crate::method::param::Param::ALL[j].name(),
            plan.name()
        );
        solve_one(&h, &cols, j, weights, &[], &what).map(|r| r.0)
    });
    for (&j, w) in cols.iter().zip(rows) {
        l.data[j * n..(j + 1) * n].copy_from_slice(&w?);
    }
    Ok(l)
}
