//! The search for the design (docs/method.md 11.4): the LP over all candidates (its supports
//! are the start, its values the first lower bound), a backward elimination to N positions led
//! by the LP weights, then a dual-guided exchange (a position the LP weights use least out, a
//! candidate where the binding certificates are most violated in), from several starts; then,
//! for small candidate sets, a best-first branch and bound that proves the design optimal or
//! raises the lower bound.
//!
//! Entry points: [`search`], [`branch_and_bound`], [`d_optimal`].

use super::evaluate::{Evaluation, Objective, Problem};
use crate::method::param::PARAM_COUNT;
use nalgebra::{SMatrix, SVector};
use std::collections::HashMap;

/// The search's memory: the subsets evaluated.
pub(crate) struct Search<'a> {
    pub problem: &'a Problem,
    cache: HashMap<Vec<usize>, Evaluation>,
    pub evaluations: usize,
}

impl<'a> Search<'a> {
    pub fn new(problem: &'a Problem) -> Search<'a> {
        Search {
            problem,
            cache: HashMap::new(),
            evaluations: 0,
        }
    }

    /// Evaluate a subset (cached; a solver failure on a candidate subset counts as ∞).
    pub fn eval(&mut self, set: &[usize]) -> Evaluation {
        let mut key = set.to_vec();
        key.sort_unstable();
        if let Some(e) = self.cache.get(&key) {
            return e.clone();
        }
        self.evaluations += 1;
        let e = self
            .problem
            .evaluate(&key)
            .unwrap_or_else(|_| Evaluation::infinite(key.clone()));
        self.cache.insert(key, e.clone());
        e
    }

    /// [`Search::eval`] that may stop early once the objective reaches `cutoff` (a partial
    /// result is not cached), the parameters in `first` solved first.
    pub fn eval_until(
        &mut self,
        set: &[usize],
        cutoff: f64,
        first: &[usize],
        smooth: bool,
    ) -> Evaluation {
        let mut key = set.to_vec();
        key.sort_unstable();
        if let Some(e) = self.cache.get(&key) {
            return e.clone();
        }
        self.evaluations += 1;
        let e = self
            .problem
            .evaluate_until(&key, cutoff, first, smooth)
            .unwrap_or_else(|_| Evaluation::infinite(key.clone()));
        if !e.partial {
            self.cache.insert(key, e.clone());
        }
        e
    }
}

/// The parameters by decreasing bound (the ones that decide first).
fn binding_order(e: &Evaluation) -> Vec<usize> {
    let mut order: Vec<usize> = (0..PARAM_COUNT).collect();
    order.sort_by(|&a, &b| e.bounds[b].total_cmp(&e.bounds[a]));
    order
}

/// The cut-off beyond which a subset cannot beat `e` (by the smooth stand-in or the objective).
fn cutoff(e: &Evaluation, smooth: bool) -> f64 {
    if smooth {
        e.smooth
    } else {
        e.value * (1.0 + 2e-9)
    }
}

/// How much each parameter matters to the objective at this evaluation (0..1).
fn relevance(obj: &Objective, e: &Evaluation) -> [f64; PARAM_COUNT] {
    let mut r = [0.0; PARAM_COUNT];
    match obj {
        Objective::Worst | Objective::Force => {
            let worst = e.bounds.iter().copied().fold(0.0, f64::max);
            for j in 0..PARAM_COUNT {
                r[j] = (e.bounds[j] / worst).powi(4);
            }
        }
        Objective::Weighted { weights } => {
            let m = (0..PARAM_COUNT)
                .map(|j| weights[j] * e.bounds[j])
                .fold(0.0, f64::max);
            for j in 0..PARAM_COUNT {
                r[j] = weights[j] * e.bounds[j] / m;
            }
        }
    }
    r
}

/// Positions of the subset, least used first: usage = max_j relevance_j δ̄_s |l_js| / V_j.
fn removal_order(p: &Problem, e: &Evaluation) -> Vec<usize> {
    let rel = relevance(&p.objective, e);
    let mut usage: Vec<(f64, usize)> = e
        .set
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let u = (0..PARAM_COUNT)
                .map(|j| rel[j] * p.weights[c] * e.rows[j][k].abs() / e.bounds[j])
                .fold(0.0, f64::max);
            (u, k)
        })
        .collect();
    usage.sort_by(|a, b| a.0.total_cmp(&b.0));
    usage.into_iter().map(|(_, k)| k).collect()
}

/// Candidates outside the subset, most promising first: Σ_j relevance_j (|h_cᵀ y_j|/δ̄_c − 1)₊,
/// how far each would cut the certificates of the parameters that matter.
fn addition_order(p: &Problem, e: &Evaluation) -> Vec<usize> {
    let rel = relevance(&p.objective, e);
    let inside: std::collections::HashSet<usize> = e.set.iter().copied().collect();
    let mut score: Vec<(f64, usize)> = (0..p.h.len())
        .filter(|c| !inside.contains(c))
        .map(|c| {
            let mut s = 0.0;
            for j in 0..PARAM_COUNT {
                if rel[j] == 0.0 {
                    continue;
                }
                let hy: f64 = (0..PARAM_COUNT)
                    .map(|k| p.h[c][k] * e.certificates[j][k])
                    .sum();
                s += rel[j] * (hy.abs() / p.weights[c] - 1.0).max(0.0);
            }
            (s, c)
        })
        .collect();
    score.sort_by(|a, b| b.0.total_cmp(&a.0));
    score.into_iter().map(|(_, c)| c).collect()
}

/// Drop the least used positions, without trials, until at most `target` remain: half the
/// excess at a time, as long as the nine parameters stay identified.
fn shrink(s: &mut Search, start: Vec<usize>, target: usize) -> Evaluation {
    let mut cur = s.eval(&start);
    while cur.set.len() > target && cur.identified() {
        let order = removal_order(s.problem, &cur);
        let drop = ((cur.set.len() - target).div_ceil(2)).max(1);
        let mut gone: Vec<usize> = order[..drop].to_vec();
        gone.sort_unstable();
        let next: Vec<usize> = cur
            .set
            .iter()
            .enumerate()
            .filter(|(k, _)| gone.binary_search(k).is_err())
            .map(|(_, &c)| c)
            .collect();
        let e = s.eval(&next);
        if !e.identified() {
            break;
        }
        cur = e;
    }
    cur
}

/// Backward elimination from `start` to n positions: [`shrink`] to 2n, then at each step try
/// removing each of the six least used positions and keep the best.
fn eliminate(s: &mut Search, start: Vec<usize>, n: usize, smooth: bool) -> Evaluation {
    let mut cur = shrink(s, start, 2 * n);
    while cur.set.len() > n && cur.identified() {
        let order = removal_order(s.problem, &cur);
        let tries = if cur.set.len() > 2 * n { 1 } else { 6 };
        let first = binding_order(&cur);
        let mut best: Option<Evaluation> = None;
        for &k in order.iter().take(tries) {
            let mut next = cur.set.clone();
            next.remove(k);
            let limit = best.as_ref().map_or(f64::INFINITY, |b| cutoff(b, smooth));
            let e = s.eval_until(&next, limit, &first, smooth);
            let better = if smooth {
                best.as_ref().is_none_or(|b| e.smoother_than(b))
            } else {
                best.as_ref().is_none_or(|b| e.better_than(b))
            };
            if better {
                best = Some(e);
            }
        }
        match best {
            Some(b) if b.identified() => cur = b,
            _ => break,
        }
    }
    cur
}

/// Forward additions from `start` to n positions, the most promising candidates tried first.
fn augment(s: &mut Search, start: Vec<usize>, n: usize) -> Evaluation {
    let mut cur = s.eval(&start);
    while cur.set.len() < n && cur.set.len() < s.problem.h.len() {
        let order = if cur.identified() {
            addition_order(s.problem, &cur)
        } else {
            let inside: std::collections::HashSet<usize> = cur.set.iter().copied().collect();
            (0..s.problem.h.len())
                .filter(|c| !inside.contains(c))
                .collect()
        };
        let mut best: Option<Evaluation> = None;
        for &c in order.iter().take(6) {
            let mut next = cur.set.clone();
            next.push(c);
            let e = s.eval(&next);
            if best.as_ref().is_none_or(|b| e.smoother_than(b)) {
                best = Some(e);
            }
        }
        match best {
            Some(b) => cur = b,
            None => break,
        }
    }
    cur
}

/// The exchange: swap a little-used position for a promising candidate while that improves
/// the objective (first improvement; the neighbourhood widens from 6 × 6 to 12 × 12 before it
/// stops).
fn exchange(s: &mut Search, start: Evaluation, floor: (f64, f64), smooth: bool) -> Evaluation {
    let better = |a: &Evaluation, b: &Evaluation| {
        if smooth {
            a.smoother_than(b)
        } else {
            a.better_than(b)
        }
    };
    let mut cur = start;
    if !cur.identified() {
        return cur;
    }
    // The whole neighbourhood when it is small (every position out, every candidate in).
    let (n, m) = (cur.set.len(), s.problem.h.len());
    // Nine positions cost a 9 × 9 inverse each (no LP): the whole neighbourhood is cheap.
    let small = n * (m - n) <= 256 || (n == PARAM_COUNT && n * (m - n) <= 20_000);
    let (narrow, wide) = if small { (m, m) } else { (6, 12) };
    let mut width = narrow;
    for _ in 0..400 {
        if cur.value <= floor.0 * (1.0 + 1e-9) && cur.secondary <= floor.1 * (1.0 + 1e-9) {
            // Every parameter at the bound of all candidates: nothing can be better.
            break;
        }
        let outs = removal_order(s.problem, &cur);
        let ins = addition_order(s.problem, &cur);
        let first = binding_order(&cur);
        let limit = cutoff(&cur, smooth);
        let mut improved = None;
        'search: for &k in outs.iter().take(width) {
            for &c in ins.iter().take(width) {
                let mut next = cur.set.clone();
                next[k] = c;
                let e = s.eval_until(&next, limit, &first, smooth);
                if better(&e, &cur) {
                    improved = Some(e);
                    break 'search;
                }
            }
        }
        match improved {
            Some(e) => {
                cur = e;
                width = narrow;
            }
            None if width < wide => width = wide,
            None => break,
        }
    }
    cur
}

/// The design of n distinct positions from the candidates: starts from the elimination of the
/// supports of the LP over all candidates and from the given plans (each brought to n
/// positions by elimination or addition), then the exchange from the two best starts; the
/// best result. `floor` is the objective and the sum of the bounds over all candidates (no
/// subset does better), `None` when the objective has no such floor.
pub(crate) fn search(
    s: &mut Search,
    full: &Evaluation,
    n: usize,
    extra_starts: &[Vec<usize>],
    floor: Option<(f64, f64)>,
) -> Evaluation {
    let m = s.problem.h.len();
    if n >= m {
        return full.clone();
    }
    // The supports of the LP solutions over all candidates (nonzero weights).
    let mut support: Vec<usize> = Vec::new();
    for row in &full.rows {
        for (k, v) in row.iter().enumerate() {
            if *v != 0.0 && !support.contains(&full.set[k]) {
                support.push(full.set[k]);
            }
        }
    }
    support.sort_unstable();
    let floor = floor.unwrap_or((0.0, 0.0));
    let at_floor =
        |e: &Evaluation| e.value <= floor.0 * (1.0 + 1e-9) && e.secondary <= floor.1 * (1.0 + 1e-9);
    // A given plan of n positions already at the floor (a built-in plan that fits) is optimal.
    for start in extra_starts {
        if start.len() == n {
            let e = s.eval(start);
            if e.identified() && at_floor(&e) {
                return e;
            }
        }
    }
    let mut begun: Vec<Evaluation> = Vec::new();
    if support.len() > n {
        // The elimination led by the smooth stand-in, and by the objective itself (the batches
        // far from n are the same for both).
        let near = shrink(s, support, 2 * n).set;
        begun.push(eliminate(s, near.clone(), n, true));
        begun.push(eliminate(s, near, n, false));
    } else {
        begun.push(augment(s, support, n));
    }
    for start in extra_starts {
        let mut st: Vec<usize> = start.clone();
        st.sort_unstable();
        st.dedup();
        begun.push(if st.len() > n {
            eliminate(s, st, n, true)
        } else {
            augment(s, st, n)
        });
    }
    begun.retain(|e| e.set.len() == n && e.identified());
    begun.sort_by(|a, b| {
        if a.better_than(b) {
            std::cmp::Ordering::Less
        } else if b.better_than(a) {
            std::cmp::Ordering::Greater
        } else {
            std::cmp::Ordering::Equal
        }
    });
    let mut best: Option<Evaluation> = None;
    let keep = if m <= 64 { begun.len() } else { 2 };
    for e in begun.into_iter().take(keep) {
        // First the smooth stand-in (no plateaus), then the objective itself.
        let e = exchange(s, e, floor, true);
        let e = exchange(s, e, floor, false);
        if best.as_ref().is_none_or(|b| e.better_than(b)) {
            best = Some(e);
        }
    }
    best.unwrap_or_else(|| full.clone())
}

/// A node of the branch and bound: the candidates removed (increasing), and the objective of
/// all the others (a lower bound for every plan inside them, as each LP value can only grow
/// when rows are removed).
struct Node {
    bound: f64,
    removed: Vec<usize>,
}

impl PartialEq for Node {
    fn eq(&self, o: &Self) -> bool {
        self.bound == o.bound
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        // The smallest bound first (BinaryHeap is a max-heap).
        o.bound.total_cmp(&self.bound)
    }
}

/// The outcome of the branch and bound.
pub(crate) struct Exact {
    /// A lower bound on the objective of every n-position plan from the candidates.
    pub lower: f64,
    /// Whether the incumbent was proven optimal.
    pub proven: bool,
    /// Subsets evaluated by the branch and bound.
    pub nodes: usize,
}

/// Best-first branch and bound over the candidates to remove (docs/method.md 11.4), for the
/// objectives that never grow when a candidate is added (the worst parameter, weighted sums):
/// a node removes a set R (each set once, by increasing index) and is bounded by the objective
/// of C \ R; a node whose bound reaches the incumbent is pruned; the smallest open bound is a
/// lower bound for every n-position plan, and when it reaches the incumbent (or a leaf of n
/// positions is the smallest open node) the incumbent is optimal. At most `budget` subsets.
pub(crate) fn branch_and_bound(
    s: &mut Search,
    n: usize,
    incumbent: &mut Evaluation,
    budget: usize,
) -> Exact {
    let m = s.problem.h.len();
    let all: Vec<usize> = (0..m).collect();
    let root = s.eval(&all);
    let mut heap = std::collections::BinaryHeap::new();
    heap.push(Node {
        bound: root.value,
        removed: Vec::new(),
    });
    let mut nodes = 0usize;
    let mut pops = 0usize;
    let tol = |v: f64| v * (1.0 - 1e-9);
    while let Some(node) = heap.pop() {
        if node.bound >= tol(incumbent.value) {
            return Exact {
                lower: incumbent.value,
                proven: true,
                nodes,
            };
        }
        if m - node.removed.len() == n {
            // The smallest open node is a plan of n positions: it is optimal.
            let keep: Vec<usize> = all
                .iter()
                .copied()
                .filter(|c| node.removed.binary_search(c).is_err())
                .collect();
            let e = s.eval(&keep);
            if e.better_than(incumbent) {
                *incumbent = e;
            }
            return Exact {
                lower: incumbent.value.min(node.bound),
                proven: true,
                nodes,
            };
        }
        // Now and then a dive: the elimination and the exchange from this node's candidates,
        // for a better incumbent (which prunes more).
        pops += 1;
        if pops.is_power_of_two() || pops.is_multiple_of(128) {
            let keep: Vec<usize> = all
                .iter()
                .copied()
                .filter(|c| node.removed.binary_search(c).is_err())
                .collect();
            let e = eliminate(s, keep, n, true);
            if e.set.len() == n && e.identified() {
                let e = exchange(s, e, (0.0, 0.0), false);
                if e.better_than(incumbent) {
                    *incumbent = e;
                }
            }
            if node.bound >= tol(incumbent.value) {
                continue;
            }
        }
        if nodes >= budget {
            return Exact {
                lower: node.bound.min(incumbent.value),
                proven: false,
                nodes,
            };
        }
        let first = node.removed.last().map_or(0, |r| r + 1);
        let parent: Vec<usize> = all
            .iter()
            .copied()
            .filter(|c| node.removed.binary_search(c).is_err())
            .collect();
        let pe = s.eval(&parent);
        let mut binding: Vec<usize> = (0..PARAM_COUNT).collect();
        binding.sort_by(|&a, &b| pe.bounds[b].total_cmp(&pe.bounds[a]));
        // Removing c leaves m − |R| − 1 candidates, which must stay ≥ n; and the indices left
        // after c must suffice for the removals still to come.
        let still = m - node.removed.len() - n;
        for c in first..m {
            if m - c < still {
                break;
            }
            let mut removed = node.removed.clone();
            removed.push(c);
            let keep: Vec<usize> = all
                .iter()
                .copied()
                .filter(|x| removed.binary_search(x).is_err())
                .collect();
            // Solve the parameters that bound the parent first: a node stops as soon as one of
            // them reaches the incumbent.
            let e = s.eval_until(&keep, tol(incumbent.value), &binding, false);
            nodes += 1;
            if keep.len() == n && e.better_than(incumbent) {
                *incumbent = e.clone();
            }
            if e.value < tol(incumbent.value) {
                heap.push(Node {
                    bound: e.value,
                    removed,
                });
            }
        }
    }
    Exact {
        lower: incumbent.value,
        proven: true,
        nodes,
    }
}

/// Every subset of nine candidates (when there are at most `limit` of them), for the objectives
/// that the LPs stop early on: the optimum, proven. Each subset costs a 9 × 9 inverse; those
/// already beyond the best found stop after their first parameter.
pub(crate) fn enumerate_nine(
    s: &mut Search,
    limit: u64,
    incumbent: &mut Evaluation,
) -> Option<usize> {
    let m = s.problem.h.len();
    let k = PARAM_COUNT;
    if m < k || binomial(m, k) > limit {
        return None;
    }
    let mut idx: Vec<usize> = (0..k).collect();
    let mut count = 0usize;
    loop {
        count += 1;
        let first = binding_order(incumbent);
        let e = s
            .problem
            .evaluate_until(&idx, cutoff(incumbent, false), &first, false)
            .unwrap_or_else(|_| Evaluation::infinite(idx.clone()));
        if e.identified() && e.better_than(incumbent) {
            *incumbent = e;
        }
        // The next combination in lexicographic order.
        let mut i = k;
        loop {
            if i == 0 {
                s.evaluations += count;
                return Some(count);
            }
            i -= 1;
            if idx[i] < m - k + i {
                break;
            }
        }
        idx[i] += 1;
        for t in i + 1..k {
            idx[t] = idx[t - 1] + 1;
        }
    }
}

fn binomial(n: usize, k: usize) -> u64 {
    let mut r: u128 = 1;
    for i in 0..k as u128 {
        r = r * (n as u128 - i) / (i + 1);
        if r > u64::MAX as u128 {
            return u64::MAX;
        }
    }
    r as u64
}

type Mat9 = SMatrix<f64, PARAM_COUNT, PARAM_COUNT>;
type Vec9 = SVector<f64, PARAM_COUNT>;

/// log det(HᵀH) of a subset (−∞ when singular).
pub(crate) fn log_det(p: &Problem, set: &[usize]) -> f64 {
    let mut m = Mat9::zeros();
    for &i in set {
        let h = Vec9::from(p.h[i]);
        m += h * h.transpose();
    }
    m.cholesky()
        .map(|c| 2.0 * c.l().diagonal().iter().map(|d| d.ln()).sum::<f64>())
        .unwrap_or(f64::NEG_INFINITY)
}

/// The classical D-optimal exact design of n positions from the candidates (repeats allowed):
/// the greedy sequential start, then Fedorov's exchange, each swap the largest increase of
/// det(HᵀH) (det ratio (1 + d_c)(1 − d_s) + d_sc²), until none exceeds 1 + 10⁻¹⁰.
pub(crate) fn d_optimal(p: &Problem, n: usize) -> Vec<usize> {
    let m = p.h.len();
    let hv: Vec<Vec9> = p.h.iter().map(|h| Vec9::from(*h)).collect();
    let info = |set: &[usize], reg: f64| {
        let mut a = Mat9::identity() * reg;
        for &i in set {
            a += hv[i] * hv[i].transpose();
        }
        a
    };
    let mut set: Vec<usize> = Vec::with_capacity(n);
    for _ in 0..n {
        let inv = info(&set, 1e-6)
            .try_inverse()
            .unwrap_or_else(Mat9::identity);
        let best = (0..m)
            .max_by(|&a, &b| {
                (hv[a].transpose() * inv * hv[a])[0]
                    .total_cmp(&(hv[b].transpose() * inv * hv[b])[0])
            })
            .unwrap_or(0);
        set.push(best);
    }
    for _ in 0..500 {
        let Some(inv) = info(&set, 0.0).try_inverse() else {
            break;
        };
        let pm: Vec<Vec9> = hv.iter().map(|h| inv * h).collect();
        let d: Vec<f64> = (0..m).map(|c| hv[c].dot(&pm[c])).collect();
        let mut best = (1.0 + 1e-10, usize::MAX, 0usize);
        for (k, &s) in set.iter().enumerate() {
            for c in 0..m {
                if c == s {
                    continue;
                }
                let dsc = hv[s].dot(&pm[c]);
                let ratio = (1.0 + d[c]) * (1.0 - d[s]) + dsc * dsc;
                if ratio > best.0 {
                    best = (ratio, k, c);
                }
            }
        }
        if best.1 == usize::MAX {
            break;
        }
        set[best.1] = best.2;
    }
    set
}
