//! Test plans: the optimal 18-position plan of docs/method.md 3.1 and the other built-in plans, with
//! the parameters each identifies (rank of H(n), docs/method.md 2.2, 3.4) and operator instructions.
//!
//! Entry points: [`Plan::optimal18`], [`Plan::six`], [`Plan::twelve`], [`Plan::fourteen`],
//! [`Plan::from_directions`], [`Plan::by_name`]; [`Plan::identifiable`], and the closed form
//! (the matrix L of docs/method.md (3.1)) when the plan carries one.

use crate::error::{Error, Result, check_finite};
use crate::method::param::{PARAM_COUNT, Param, regressor};
use crate::numerics::linalg::DenseMatrix;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_1_SQRT_2;
use std::sync::{Arc, Mutex, OnceLock};

/// Accepted deviation of a direction's norm from 1; within it directions are renormalised.
pub const DIRECTION_NORM_TOLERANCE: f64 = 1e-3;

/// A parameter whose guaranteed noise factor (or standard error) is more than this many times
/// what the optimal plan (poses covering the sphere) gives is weakly determined by the poses:
/// reported with the pose that would help most (docs/method.md 3.7) and, for a cross term,
/// held towards the prior's centre by the point estimate (docs/method.md 4.14).
pub const WEAK_FACTOR: f64 = 10.0;

/// Relative singular-value threshold below which H(n) is taken to be rank deficient.
pub const RANK_TOLERANCE: f64 = 1e-6;

/// Which built-in plan a plan is, if any.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanKind {
    /// The optimal 18-position plan of docs/method.md 3.1.
    Optimal18,
    /// The six-position plan (±axes).
    Six,
    /// The twelve 45° positions (positions 7–18 of the optimal plan).
    Twelve,
    /// ±axes and the eight cube diagonals.
    Fourteen,
    /// Directions given by the user.
    User,
}

/// A calibration plan: the nominal direction of the specific force (pointing up, stand
/// coordinates) in each position, numbered from 1 in the order given.
#[derive(Debug, Clone)]
pub struct Plan {
    name: String,
    kind: PlanKind,
    directions: Vec<Vector3<f64>>,
    identifiable: [bool; PARAM_COUNT],
    rank: usize,
    /// The estimator for the nominal directions, built once (docs/method.md 8): it does not
    /// depend on the data. Shared by the plan's clones (a plan never changes).
    pub(crate) nominal: NominalCache,
    /// The least-squares estimator for the nominal directions (the linear part of the
    /// regularised estimate, and the hat matrix of the consistency check), built once: it
    /// depends on the directions only.
    pub(crate) least_squares: NominalCache,
    /// The closed-form rows (docs/method.md 3.1), found once: they depend on the directions
    /// only.
    closed: Arc<OnceLock<Option<DenseMatrix>>>,
    /// The minimax rows for the nominal directions (an LP per parameter, docs/method.md 4.4),
    /// per relative per-axis noise bound: the same for every unit calibrated with this plan
    /// under one budget, so a batch solves them once per plan and budget (docs/method.md 12.8).
    pub(crate) minimax: MinimaxCache,
}

/// The per-plan cache of minimax rows, keyed by the per-axis weights (their bits); at most
/// [`MINIMAX_CACHE`] entries (budgets taken from each unit's data all differ, and are not
/// kept beyond that).
#[derive(Clone, Default)]
pub(crate) struct MinimaxCache(Arc<Mutex<Vec<MinimaxEntry>>>);

type MinimaxEntry = ([u64; 3], std::result::Result<DenseMatrix, Error>);

/// The most minimax row sets a plan keeps.
pub(crate) const MINIMAX_CACHE: usize = 8;

impl MinimaxCache {
    /// How many row sets are kept.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.0.lock().map_or(0, |v| v.len())
    }
}

impl std::fmt::Debug for MinimaxCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MinimaxCache({})", self.0.lock().map_or(0, |v| v.len()))
    }
}

impl PartialEq for Plan {
    /// Two plans are equal when their names, kinds and directions are; the cache is not
    /// compared.
    fn eq(&self, other: &Plan) -> bool {
        self.name == other.name
            && self.kind == other.kind
            && self.directions == other.directions
            && self.identifiable == other.identifiable
            && self.rank == other.rank
    }
}

/// A linear estimator's matrices for one set of directions, as the plan caches them for its
/// nominal directions (the estimator module builds and reads them).
#[derive(Debug, Clone)]
pub(crate) struct CachedEstimator {
    /// Whether the closed form applied (otherwise least squares was used).
    pub(crate) closed: bool,
    /// E, 9 × N.
    pub(crate) matrix: DenseMatrix,
    /// H(n), N × 9.
    pub(crate) regressor: DenseMatrix,
}

/// The per-plan cache of the nominal closed-form estimator (`Err` keeps the message of a
/// failed build, so a plan that cannot be estimated fails the same way every time).
#[derive(Clone, Default)]
pub(crate) struct NominalCache(Arc<OnceLock<std::result::Result<CachedEstimator, Error>>>);

impl NominalCache {
    /// Whether the estimator has been built.
    #[cfg(test)]
    pub(crate) fn is_built(&self) -> bool {
        self.0.get().is_some()
    }
}

impl std::fmt::Debug for NominalCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.get().is_some() {
            "NominalCache(built)"
        } else {
            "NominalCache(empty)"
        })
    }
}

/// The 18 directions of docs/method.md 3.1 in their fixed order.
pub(crate) fn optimal18_directions() -> Vec<Vector3<f64>> {
    let c = FRAC_1_SQRT_2;
    [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [c, c, 0.0],
        [c, -c, 0.0],
        [-c, -c, 0.0],
        [-c, c, 0.0],
        [c, 0.0, c],
        [c, 0.0, -c],
        [-c, 0.0, -c],
        [-c, 0.0, c],
        [0.0, c, c],
        [0.0, c, -c],
        [0.0, -c, -c],
        [0.0, -c, c],
    ]
    .iter()
    .map(|v| Vector3::new(v[0], v[1], v[2]))
    .collect()
}

impl Plan {
    /// The optimal 18-position plan (docs/method.md 3.1), in exactly that order.
    pub fn optimal18() -> Plan {
        Plan::build("optimal18", PlanKind::Optimal18, optimal18_directions())
    }

    /// The six-position plan: +p1, −p1, +p2, −p2, +p3, −p3 up. Identifies biases and scale
    /// errors only (docs/method.md 3.4).
    pub fn six() -> Plan {
        Plan::build(
            "six",
            PlanKind::Six,
            optimal18_directions().into_iter().take(6).collect(),
        )
    }

    /// The twelve 45° positions (positions 7–18 of the optimal plan).
    pub fn twelve() -> Plan {
        Plan::build(
            "twelve",
            PlanKind::Twelve,
            optimal18_directions().into_iter().skip(6).collect(),
        )
    }

    /// ±axes followed by the eight cube diagonals (±1, ±1, ±1)/√3.
    pub fn fourteen() -> Plan {
        let mut d: Vec<_> = optimal18_directions().into_iter().take(6).collect();
        let s = 1.0 / 3f64.sqrt();
        for sx in [1.0, -1.0] {
            for sy in [1.0, -1.0] {
                for sz in [1.0, -1.0] {
                    d.push(Vector3::new(sx * s, sy * s, sz * s));
                }
            }
        }
        Plan::build("fourteen", PlanKind::Fourteen, d)
    }

    /// The names accepted by [`Plan::by_name`].
    pub const NAMES: [&'static str; 4] = ["optimal18", "six", "twelve", "fourteen"];

    /// A built-in plan by name: `optimal18` (also `18`), `six` (`6`), `twelve` (`12`),
    /// `fourteen` (`14`).
    pub fn by_name(name: &str) -> Result<Plan> {
        match name.trim().to_ascii_lowercase().as_str() {
            "optimal18" | "18" | "optimal" => Ok(Plan::optimal18()),
            "six" | "6" => Ok(Plan::six()),
            "twelve" | "12" => Ok(Plan::twelve()),
            "fourteen" | "14" => Ok(Plan::fourteen()),
            other => Err(Error::InvalidPlan(format!(
                "unknown plan `{other}`; the built-in plans are {}, or give the directions of a user plan",
                Plan::NAMES.join(", ")
            ))),
        }
    }

    /// A user plan from unit directions of the specific force (stand coordinates). Directions
    /// within [`DIRECTION_NORM_TOLERANCE`] of unit norm are renormalised; others are rejected.
    pub fn from_directions(name: &str, directions: &[[f64; 3]]) -> Result<Plan> {
        if directions.is_empty() {
            return Err(Error::Empty {
                what: "the plan's list of directions".into(),
                hint:
                    "give at least the positions needed to identify the biases and scale errors (6)"
                        .into(),
            });
        }
        let d = directions
            .iter()
            .enumerate()
            .map(|(i, v)| unit_direction(i + 1, v))
            .collect::<Result<Vec<_>>>()?;
        let plan = Plan::build(name, PlanKind::User, d);
        Ok(plan)
    }

    fn build(name: &str, kind: PlanKind, directions: Vec<Vector3<f64>>) -> Plan {
        let (identifiable, rank) = identifiable_parameters(&directions);
        Plan {
            name: name.to_string(),
            kind,
            directions,
            identifiable,
            rank,
            nominal: NominalCache::default(),
            least_squares: NominalCache::default(),
            closed: Arc::default(),
            minimax: MinimaxCache::default(),
        }
    }

    /// The minimax rows for the nominal directions under the per-axis weights `axes`, built
    /// by `build` unless this plan (or a clone) already did for the same weights.
    pub(crate) fn nominal_minimax(
        &self,
        axes: [f64; 3],
        build: impl FnOnce() -> Result<DenseMatrix>,
    ) -> Result<DenseMatrix> {
        let key = axes.map(f64::to_bits);
        let found = |v: &Vec<MinimaxEntry>| v.iter().find(|(k, _)| *k == key).map(|e| e.1.clone());
        if let Some(r) = self.minimax.0.lock().ok().and_then(|v| found(&v)) {
            return r;
        }
        // Built outside the lock: the LPs take a while, and other units go on meanwhile.
        let rows = build();
        if let Ok(mut v) = self.minimax.0.lock()
            && v.len() < MINIMAX_CACHE
            && found(&v).is_none()
        {
            v.push((key, rows.clone()));
        }
        rows
    }

    /// The cached closed-form estimator for the nominal directions, built by `build` on first
    /// use (docs/method.md 8).
    pub(crate) fn nominal_estimator(
        &self,
        build: impl FnOnce() -> Result<CachedEstimator>,
    ) -> Result<&CachedEstimator> {
        self.nominal
            .0
            .get_or_init(build)
            .as_ref()
            .map_err(Clone::clone)
    }

    /// The cached least-squares estimator for the nominal directions, built by `build` on
    /// first use.
    pub(crate) fn nominal_least_squares(
        &self,
        build: impl FnOnce() -> Result<CachedEstimator>,
    ) -> Result<&CachedEstimator> {
        self.least_squares
            .0
            .get_or_init(build)
            .as_ref()
            .map_err(Clone::clone)
    }

    /// The plan's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Which built-in plan this is.
    pub fn kind(&self) -> PlanKind {
        self.kind
    }

    /// Number of positions.
    pub fn len(&self) -> usize {
        self.directions.len()
    }

    /// Whether the plan has no positions (never true for a constructed plan).
    pub fn is_empty(&self) -> bool {
        self.directions.is_empty()
    }

    /// The nominal directions (unit, pointing up, stand coordinates), position 1 first.
    pub fn directions(&self) -> Vec<[f64; 3]> {
        self.directions.iter().map(|n| [n.x, n.y, n.z]).collect()
    }

    /// The nominal directions as vectors.
    pub(crate) fn unit_vectors(&self) -> &[Vector3<f64>] {
        &self.directions
    }

    /// Rank of H(n) over the plan's nominal directions.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// For each parameter of q (docs/method.md 2.2 order), whether the plan identifies it.
    pub fn identifiable(&self) -> [bool; PARAM_COUNT] {
        self.identifiable
    }

    /// The identified parameters, in q order.
    pub fn identified_params(&self) -> Vec<Param> {
        Param::ALL
            .iter()
            .copied()
            .filter(|p| self.identifiable[p.index()])
            .collect()
    }

    /// The regressor H(n) (N × 9) of the nominal directions.
    #[cfg(test)]
    pub(crate) fn regressor(&self) -> DenseMatrix {
        regressor_matrix(&self.directions)
    }

    /// Whether the plan has a closed-form estimator (docs/method.md 3.1, 3.4): it contains the
    /// 18 optimal directions, or identifies only biases and scale errors and contains the six
    /// faces.
    pub fn has_closed_form(&self) -> bool {
        self.closed
            .get_or_init(|| self.find_closed_form())
            .is_some()
    }

    /// The closed-form estimator L (9 × N) of docs/method.md (3.1), when the plan contains the 18
    /// optimal directions (or, for a plan identifying only biases and scale errors, the six
    /// faces). Positions repeated in the plan share their weight equally; other positions get
    /// weight 0. Rows of parameters the plan does not identify are zero. `None` when no closed
    /// form applies.
    pub(crate) fn closed_form(&self) -> Option<DenseMatrix> {
        self.closed.get_or_init(|| self.find_closed_form()).clone()
    }

    fn find_closed_form(&self) -> Option<DenseMatrix> {
        let reference = optimal18_directions();
        let needed = if self.identifiable.iter().all(|&b| b) {
            18
        } else if self.identifiable[..6].iter().all(|&b| b)
            && !self.identifiable[6..].iter().any(|&b| b)
        {
            6
        } else {
            return None;
        };
        // Positions of the plan matching each reference direction.
        let mut matches: Vec<Vec<usize>> = vec![Vec::new(); needed];
        for (s, n) in self.directions.iter().enumerate() {
            for (r, n0) in reference.iter().take(needed).enumerate() {
                if (n - n0).norm() < 1e-9 {
                    matches[r].push(s);
                }
            }
        }
        if matches.iter().any(|m| m.is_empty()) {
            return None;
        }
        // Rows of docs/method.md (3.1) over the reference positions (0-based).
        let mut l_ref = DenseMatrix::zeros(PARAM_COUNT, 18);
        for i in 0..3 {
            l_ref.set(i, 2 * i, 0.5);
            l_ref.set(i, 2 * i + 1, -0.5);
            l_ref.set(3 + i, 2 * i, 0.5);
            l_ref.set(3 + i, 2 * i + 1, 0.5);
        }
        for (p, first) in [(6usize, 6usize), (7, 10), (8, 14)] {
            for (k, sign) in [0.5, -0.5, 0.5, -0.5].iter().enumerate() {
                l_ref.set(p, first + k, *sign);
            }
        }
        let mut l = DenseMatrix::zeros(PARAM_COUNT, self.len());
        for (r, m) in matches.iter().enumerate() {
            let share = 1.0 / m.len() as f64;
            for &s in m {
                for p in 0..PARAM_COUNT {
                    if self.identifiable[p] {
                        l.set(p, s, l_ref.get(p, r) * share);
                    }
                }
            }
        }
        Some(l)
    }

    /// Operator instructions, one per position: which axes point up or down and the turns from
    /// the previous position, each about one of the block's own axes (`turn 90° about +p3`:
    /// by the right-hand rule about the block's +p3; at most two turns).
    pub fn instructions(&self) -> Vec<String> {
        let mut out = Vec::with_capacity(self.len());
        for (s, n) in self.directions.iter().enumerate() {
            let mut text = format!("position {}: {}", s + 1, describe_up(n));
            if s > 0 {
                text.push_str("; ");
                text.push_str(&describe_turn(&self.directions[s - 1], n));
            }
            out.push(text);
        }
        out
    }
}

/// The plan a calibration follows: a plan run on a stand, or the data's own directions.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanChoice {
    /// A plan run on a stand: every position must be found.
    Plan(Plan),
    /// No angle information: the kept segments are the positions and their own directions
    /// are the plan (docs/method.md 3.5), refined at every iteration.
    Auto,
}

impl PlanChoice {
    /// The plan's name, `auto` for the data's own directions.
    pub fn name(&self) -> &str {
        match self {
            PlanChoice::Plan(p) => p.name(),
            PlanChoice::Auto => "auto",
        }
    }
}

/// Validate and renormalise one direction (1-based `position` for the message).
pub(crate) fn unit_direction(position: usize, v: &[f64; 3]) -> Result<Vector3<f64>> {
    for (k, &x) in v.iter().enumerate() {
        check_finite(x, || {
            format!("direction of position {position}, component n{}", k + 1)
        })?;
    }
    let n = Vector3::new(v[0], v[1], v[2]);
    let norm = n.norm();
    if (norm - 1.0).abs() > DIRECTION_NORM_TOLERANCE {
        return Err(Error::NotUnitDirection {
            position,
            norm,
            tolerance: DIRECTION_NORM_TOLERANCE,
        });
    }
    Ok(n / norm)
}

/// The regressor H(n) (N × 9) of docs/method.md (2.3) for the given directions.
pub(crate) fn regressor_matrix(directions: &[Vector3<f64>]) -> DenseMatrix {
    let mut h = DenseMatrix::zeros(directions.len(), PARAM_COUNT);
    for (s, n) in directions.iter().enumerate() {
        h.data[s * PARAM_COUNT..(s + 1) * PARAM_COUNT].copy_from_slice(&regressor(n));
    }
    h
}

/// Which parameters the directions identify (e_j in the row space of H(n)), and rank H(n).
pub(crate) fn identifiable_parameters(directions: &[Vector3<f64>]) -> ([bool; PARAM_COUNT], usize) {
    identifiable_parameters_with(directions, RANK_TOLERANCE)
}

/// Relative singular-value threshold for directions taken from the data once the calibration
/// has corrected them (docs/method.md 3.7): below it H(n̂) is numerically rank deficient for
/// this problem, its LP factors beyond 10³, so that even a noise of 10⁻⁵ g' would leave errors
/// of the size of the parameters themselves (poses only at the six faces, which the corrected
/// directions show as a rotated set of faces, or all in one plane).
pub const DATA_RANK_TOLERANCE: f64 = 1e-3;

/// [`identifiable_parameters`] with a chosen relative singular-value threshold.
pub(crate) fn identifiable_parameters_with(
    directions: &[Vector3<f64>],
    tolerance: f64,
) -> ([bool; PARAM_COUNT], usize) {
    let h = regressor_matrix(directions);
    let Some((_, s, v)) = h.thin_svd() else {
        return ([false; PARAM_COUNT], 0);
    };
    let smax = s.first().copied().unwrap_or(0.0);
    let rank = s.iter().filter(|&&x| x > tolerance * smax).count();
    let mut out = [false; PARAM_COUNT];
    for (j, o) in out.iter_mut().enumerate() {
        let proj: f64 = (0..rank).map(|k| v.get(j, k).powi(2)).sum();
        // A parameter is identified when its unit vector lies in the kept singular subspace;
        // with a coarse threshold the weak directions mix slightly into the others.
        *o = proj > 1.0 - (tolerance / 5.0).max(1e-9);
    }
    (out, rank)
}

fn axis_name(i: usize) -> &'static str {
    ["p1", "p2", "p3"][i]
}

fn describe_up(n: &Vector3<f64>) -> String {
    let mut parts = Vec::new();
    for i in 0..3 {
        let c = n[i];
        if c.abs() < 1e-9 {
            continue;
        }
        let angle_from_up = c.clamp(-1.0, 1.0).acos().to_degrees();
        if angle_from_up < 1e-6 {
            parts.push(format!("{} up", axis_name(i)));
        } else if (180.0 - angle_from_up) < 1e-6 {
            parts.push(format!("{} down", axis_name(i)));
        } else if c > 0.0 {
            parts.push(format!("{} {:.1}° from up", axis_name(i), angle_from_up));
        } else {
            parts.push(format!(
                "{} {:.1}° from down",
                axis_name(i),
                180.0 - angle_from_up
            ));
        }
    }
    let horizontal: Vec<_> = (0..3)
        .filter(|&i| n[i].abs() < 1e-9)
        .map(axis_name)
        .collect();
    let mut s = parts.join(", ");
    if !horizontal.is_empty() && parts.len() > 1 {
        s.push_str(&format!(" ({} horizontal)", horizontal.join(", ")));
    }
    s
}

/// A turn of the block about one of its own axes: `angle_deg` by the right-hand rule about
/// +p_{axis+1} (negative: about −p).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Turn {
    pub axis: usize,
    pub angle_deg: f64,
}

/// The rotation about block axis k taking the up direction `a` to `b` (both unit, in block
/// coordinates), as a block turn; `None` when it does not exist. Turning the block by +α about
/// its own +p_k turns the up direction, seen in block coordinates, by −α about p_k.
fn single_turn(a: &Vector3<f64>, b: &Vector3<f64>, k: usize) -> Option<Turn> {
    if (a[k] - b[k]).abs() > 1e-9 {
        return None;
    }
    let e = Vector3::ith(k, 1.0);
    let pa = a - e * a[k];
    let pb = b - e * b[k];
    if pa.norm() < 1e-9 {
        return None;
    }
    let beta = pa.cross(&pb).dot(&e).atan2(pa.dot(&pb));
    Some(Turn {
        axis: k,
        angle_deg: -beta.to_degrees(),
    })
}

/// The turns about the block's own axes that take the up direction `prev` to `cur`: none, one,
/// or two (the pair with the smallest total angle), so that every turn names its axis.
pub(crate) fn turns_between(prev: &Vector3<f64>, cur: &Vector3<f64>) -> Vec<Turn> {
    if (prev - cur).norm() < 1e-9 {
        return Vec::new();
    }
    let small = |t: &Turn| t.angle_deg.abs();
    let mut best: Option<Vec<Turn>> = None;
    for k in 0..3 {
        if let Some(t) = single_turn(prev, cur, k)
            && best
                .as_ref()
                .is_none_or(|b| small(&t) < b.iter().map(small).sum())
        {
            best = Some(vec![t]);
        }
    }
    if best.is_some() {
        return best.unwrap_or_default();
    }
    for k1 in 0..3 {
        for k2 in 0..3 {
            if k1 == k2 {
                continue;
            }
            let k3 = 3 - k1 - k2;
            let rest = 1.0 - prev[k1] * prev[k1] - cur[k2] * cur[k2];
            if rest < -1e-12 {
                continue;
            }
            for sign in [1.0, -1.0] {
                let mut m = Vector3::zeros();
                m[k1] = prev[k1];
                m[k2] = cur[k2];
                m[k3] = sign * rest.max(0.0).sqrt();
                let (Some(t1), Some(t2)) = (single_turn(prev, &m, k1), single_turn(&m, cur, k2))
                else {
                    continue;
                };
                let total = small(&t1) + small(&t2);
                if best
                    .as_ref()
                    .is_none_or(|b| total < b.iter().map(small).sum::<f64>() - 1e-9)
                {
                    best = Some(vec![t1, t2]);
                }
            }
        }
    }
    best.unwrap_or_default()
}

fn describe_turn(prev: &Vector3<f64>, cur: &Vector3<f64>) -> String {
    let turns = turns_between(prev, cur);
    if turns.is_empty() {
        return "no turn from the previous position".into();
    }
    let parts: Vec<String> = turns
        .iter()
        .map(|t| {
            let a = t.angle_deg;
            let deg = if (a.abs() - a.abs().round()).abs() < 1e-6 {
                format!("{:.0}°", a.abs())
            } else {
                format!("{:.1}°", a.abs())
            };
            format!(
                "{deg} about {}{}",
                if a >= 0.0 { "+" } else { "-" },
                axis_name(t.axis)
            )
        })
        .collect();
    format!("from the previous position turn {}", parts.join(", then "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn optimal18_has_rank_9_and_lh_is_identity() {
        let plan = Plan::optimal18();
        assert_eq!(plan.len(), 18);
        assert_eq!(plan.rank(), 9);
        assert!(plan.identifiable().iter().all(|&b| b));
        let l = plan.closed_form().unwrap();
        let lh = l.matmul(&plan.regressor());
        let mut worst: f64 = 0.0;
        for i in 0..9 {
            for j in 0..9 {
                let e = if i == j { 1.0 } else { 0.0 };
                worst = worst.max((lh.get(i, j) - e).abs());
            }
        }
        assert!(worst <= 1e-15, "|LH - I| = {worst:e}");
    }

    #[test]
    fn closed_form_reproduces_the_fragment_for_delta12() {
        let l = Plan::optimal18().closed_form().unwrap();
        // Δ̃12 = (z7 − z8 + z9 − z10)/2, positions 1-based.
        let row: Vec<f64> = l.row(6).to_vec();
        let mut expected = vec![0.0; 18];
        expected[6] = 0.5;
        expected[7] = -0.5;
        expected[8] = 0.5;
        expected[9] = -0.5;
        assert_eq!(row, expected);
    }

    #[test]
    fn six_position_plan_identifies_biases_and_scales_only() {
        let plan = Plan::six();
        assert_eq!(plan.rank(), 6);
        let names: Vec<_> = plan.identified_params().iter().map(|p| p.name()).collect();
        assert_eq!(
            names,
            [
                "bias_1",
                "bias_2",
                "bias_3",
                "scale_error_1",
                "scale_error_2",
                "scale_error_3"
            ]
        );
        let l = plan.closed_form().unwrap();
        let lh = l.matmul(&plan.regressor());
        for i in 0..6 {
            for j in 0..9 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((lh.get(i, j) - e).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn other_plans_identify_everything_without_closed_form() {
        for plan in [Plan::twelve(), Plan::fourteen()] {
            assert_eq!(plan.rank(), 9, "{}", plan.name());
            assert!(plan.closed_form().is_none());
        }
    }

    #[test]
    fn closed_form_survives_reordering_and_extra_positions() {
        let mut d: Vec<[f64; 3]> = optimal18_directions()
            .iter()
            .rev()
            .map(|v| [v.x, v.y, v.z])
            .collect();
        d.push([1.0, 0.0, 0.0]);
        let plan = Plan::from_directions("shuffled", &d).unwrap();
        let l = plan.closed_form().unwrap();
        let lh = l.matmul(&plan.regressor());
        for i in 0..9 {
            for j in 0..9 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((lh.get(i, j) - e).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn rejects_bad_directions() {
        assert!(matches!(
            Plan::from_directions("x", &[[1.1, 0.0, 0.0]]),
            Err(Error::NotUnitDirection { position: 1, .. })
        ));
        assert!(matches!(
            Plan::from_directions("x", &[[1.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]]),
            Err(Error::NonFinite { .. })
        ));
        assert!(matches!(
            Plan::from_directions("x", &[]),
            Err(Error::Empty { .. })
        ));
        let e = Plan::by_name("seventeen").unwrap_err();
        assert!(e.to_string().contains("unknown plan `seventeen`"), "{e}");
    }

    #[test]
    fn instructions_name_axes_and_turns() {
        let text = Plan::optimal18().instructions();
        assert_eq!(text.len(), 18);
        assert!(text[0].starts_with("position 1: p1 up"), "{}", text[0]);
        assert!(text[1].contains("p1 down"), "{}", text[1]);
        assert!(text[7].contains("turn 90° about +p3"), "{}", text[7]);
        assert!(text[6].contains("45.0° from up"), "{}", text[6]);
        // From −p3 up to (c, c, 0): two turns, each about a named axis.
        assert!(text[6].contains(", then "), "{}", text[6]);
    }

    #[test]
    fn every_turn_names_a_block_axis_and_reaches_the_next_position() {
        for plan in [
            Plan::optimal18(),
            Plan::six(),
            Plan::twelve(),
            Plan::fourteen(),
        ] {
            let d = plan.unit_vectors();
            for s in 1..d.len() {
                let text = &plan.instructions()[s];
                assert!(!text.contains("about ("), "{text}");
                let turns = turns_between(&d[s - 1], &d[s]);
                assert!(!turns.is_empty() && turns.len() <= 2, "{text}");
                // Turning the block by +α about +p_k turns the up direction by −α about p_k.
                let mut n = d[s - 1];
                for t in &turns {
                    let r = nalgebra::Rotation3::from_axis_angle(
                        &nalgebra::Vector3::ith_axis(t.axis),
                        -t.angle_deg.to_radians(),
                    );
                    n = r * n;
                }
                assert!((n - d[s]).norm() < 1e-9, "{}: {text}", plan.name());
            }
        }
    }
}
