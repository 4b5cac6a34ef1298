//! Plans designed for the stand you have (docs/method.md 11): given the orientations a fixture
//! can reach ([`Reachable`]) and a number of positions N, the N positions (and their order) that
//! minimise the guaranteed bound of docs/method.md 4.1–4.4, with a certificate: the designed
//! bound, the best built-in plan the stand can run, a lower bound on what any N-position plan
//! from that set can reach, and the classical D-optimal plan from the same candidates with its
//! guaranteed bound.
//!
//! The objective is selectable ([`Objective`]): the worst of the nine guaranteed errors (the
//! default, the largest factor `accalib bound` prints), a weighted sum, or the corrected
//! specific force over all directions. The budget ([`DesignOptions`]) is the noise bound (per
//! axis or on the norm measurement), the g' error and, for a rough stand, the stand error with
//! the prior bounds it multiplies (docs/method.md 11.5).
//!
//! Entry points: [`design_plan`], [`Design`], [`DesignOptions`], [`Reachable`], [`Objective`].

mod evaluate;
mod operator;
pub mod reachable;
mod search;

pub use evaluate::Objective;
pub use reachable::{Candidate, MAX_CANDIDATES, Reachable, Setting};

use crate::error::{Error, Result};
use crate::guarantee::budget::PerAxis;
use crate::method::param::{PARAM_COUNT, Param};
use crate::method::plan::{Plan, identifiable_parameters};
use evaluate::{Evaluation, Problem, force_functional};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Candidate sets up to this size get the branch and bound that proves a design optimal or
/// raises its lower bound (docs/method.md 11.4).
pub const EXACT_CANDIDATES: usize = 48;

/// The most subsets the branch and bound evaluates.
pub const EXACT_NODES: usize = 3000;

/// Designs of nine positions try every set of nine candidates when there are at most this
/// many (a 9 × 9 inverse each, docs/method.md 11.4).
pub const EXACT_NINE: u64 = 200_000;

/// The largest number of positions a design takes.
pub const MAX_POSITIONS: usize = 10_000;

/// The budget and the objective of a design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct DesignOptions {
    /// What to minimise.
    pub objective: Objective,
    /// The noise bound δ̄ in g' (per axis, or one number for the norm measurement when
    /// `scalar_noise`). The default 1 makes the bounds the noise factors of `accalib bound`.
    pub noise: PerAxis,
    /// Whether `noise` bounds the norm measurement of each position (one value) instead of each
    /// accelerometer (position s then gets Σ_k |n_sk| δ̄_k).
    pub scalar_noise: bool,
    /// Bound ε̄_g on the relative error of g' (adds exactly ε̄_g to the scale errors).
    pub g_error: f64,
    /// The stand's orientation error ν̄ in rad (0: the directions are taken as exact).
    pub stand_error: f64,
    /// The prior bound a on the entries of X that the stand error multiplies.
    pub prior_bound: f64,
    /// The prior bound b on the normalised biases that the stand error multiplies (g').
    pub bias_bound: f64,
}

impl Default for DesignOptions {
    fn default() -> DesignOptions {
        DesignOptions {
            objective: Objective::Worst,
            noise: PerAxis::from(1.0),
            scalar_noise: false,
            g_error: 0.0,
            stand_error: 0.0,
            prior_bound: 0.02,
            bias_bound: 0.02,
        }
    }
}

setters!(DesignOptions {
    objective: Objective,
    noise: PerAxis,
    scalar_noise: bool,
    g_error: f64,
    stand_error: f64,
    prior_bound: f64,
    bias_bound: f64,
});

impl DesignOptions {
    /// Check the budget: positive finite noise bounds (one value for a scalar bound), ε̄_g,
    /// ν̄, a and b finite and ≥ 0, ν̄ below 0.5 rad, and the objective's weights.
    pub fn validate(&self) -> Result<()> {
        let bad = |option: &str, reason: String| Error::InvalidOption {
            option: option.into(),
            reason,
        };
        for (k, v) in self.noise.0.iter().enumerate() {
            if !(v.is_finite() && *v > 0.0) {
                return Err(bad(
                    "noise",
                    format!(
                        "the noise bound of axis {} must be a positive number (in g'), got {v}",
                        k + 1
                    ),
                ));
            }
        }
        if self.scalar_noise && self.noise.0.iter().any(|v| *v != self.noise.0[0]) {
            return Err(bad(
                "noise",
                "a scalar noise bound applies to the norm measurement of every position: give one value, or per-axis noise for three".into(),
            ));
        }
        for (name, v) in [
            ("g_error", self.g_error),
            ("stand_error", self.stand_error),
            ("prior_bound", self.prior_bound),
            ("bias_bound", self.bias_bound),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(name, format!("must be a number ≥ 0, got {v}")));
            }
        }
        if self.stand_error >= 0.5 {
            return Err(bad(
                "stand_error",
                format!(
                    "{} rad is not a stand error the first-order term covers; give the orientation error in rad (0.02 for about a degree)",
                    self.stand_error
                ),
            ));
        }
        self.objective.clone().validated().map(|_| ())
    }

    /// The weight δ̄(n) of a position in the LP: the noise (Σ_k |n_k| δ̄_k per axis, δ̄ scalar)
    /// plus the stand term √3 ν̄ (b + 2a‖n‖₁) (docs/method.md 11.5).
    pub fn position_weight(&self, n: &[f64; 3]) -> f64 {
        let l1: f64 = n.iter().map(|v| v.abs()).sum();
        let noise = if self.scalar_noise {
            self.noise.0[0]
        } else {
            (0..3).map(|k| n[k].abs() * self.noise.0[k]).sum()
        };
        noise + 3f64.sqrt() * self.stand_error * (self.bias_bound + 2.0 * self.prior_bound * l1)
    }
}

/// One position of the designed plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignedPosition {
    /// 1-based, in the order to run them.
    pub position: usize,
    /// The unit direction of the specific force (pointing up), block coordinates.
    pub direction: [f64; 3],
    /// The stand setting that reaches it.
    pub setting: Setting,
    /// What the operator does: the stand setting, the axes up and the turn from the previous
    /// position.
    pub instruction: String,
}

/// A plan with its guaranteed bounds, for comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Its name.
    pub name: String,
    /// Its directions, in order.
    pub directions: Vec<[f64; 3]>,
    /// Its objective value (`None` when it does not identify all nine parameters).
    pub value: Option<f64>,
    /// Its guaranteed error per parameter, q order (`None`: not identified).
    pub bounds: [Option<f64>; PARAM_COUNT],
    /// log det(HᵀH), the D-criterion (`None` when singular).
    pub log_det: Option<f64>,
}

/// The lower bound on what any N-position plan from the reachable set can reach.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LowerBound {
    /// The bound on the objective.
    pub value: f64,
    /// How it was obtained.
    pub method: String,
    /// The guaranteed error of each parameter with every candidate in the plan (a lower bound
    /// for every plan from the set, whatever N).
    pub all_candidates: [f64; PARAM_COUNT],
}

/// A designed plan and its certificate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// The reachable set, as a `SPEC`.
    pub reachable: String,
    /// Number of distinct candidate orientations.
    pub candidates: usize,
    /// The budget and objective.
    pub options: DesignOptions,
    /// The positions, in the order to run them.
    pub positions: Vec<DesignedPosition>,
    /// Number of distinct positions (below N only when N exceeds the candidates).
    pub distinct: usize,
    /// The designed plan's objective value (the guaranteed bound minimised).
    pub value: f64,
    /// Its guaranteed error per parameter, q order.
    pub bounds: [f64; PARAM_COUNT],
    /// Its D-criterion log det(HᵀH).
    pub log_det: f64,
    /// The lower bound for any N-position plan from the set.
    pub lower_bound: LowerBound,
    /// value / lower bound − 1.
    pub gap: f64,
    /// The built-in plans whose every position the stand reaches.
    pub named: Vec<Comparison>,
    /// The best of those with at most N positions, by name.
    pub best_named: Option<String>,
    /// The classical D-optimal plan of N positions from the same candidates.
    pub d_optimal: Comparison,
    /// Candidate subsets evaluated (nine LPs each).
    pub evaluations: usize,
}

impl Design {
    /// The designed plan (named `design`), positions in the order to run them.
    pub fn plan(&self) -> Result<Plan> {
        let d: Vec<[f64; 3]> = self.positions.iter().map(|p| p.direction).collect();
        Plan::from_directions("design", &d)
    }

    /// The certificate as `#` lines (what the plan file starts with and the CLI prints).
    pub fn summary_lines(&self) -> Vec<String> {
        let mut v = Vec::new();
        v.push(format!(
            "accalib design: {} positions ({} distinct) from `{}` ({} candidates), minimising {}",
            self.positions.len(),
            self.distinct,
            self.reachable,
            self.candidates,
            self.options.objective.describe()
        ));
        v.push(format!(
            "noise {} δ̄ = {} g', g' error {}, stand error {} rad",
            if self.options.scalar_noise {
                "scalar"
            } else {
                "per-axis"
            },
            noise_text(&self.options.noise),
            self.options.g_error,
            self.options.stand_error
        ));
        // Bounds round up, the lower bound down, the gap up (docs/method.md 8, printed numbers).
        use crate::io::number::{Notation, Rounding, format as num};
        let up = |x: f64| num(x, Notation::Fixed, 6, Rounding::Up);
        v.push(format!("designed bound: {}", up(self.value)));
        v.push(format!(
            "lower bound for any {}-position plan from this set: {} ({}); gap {} %",
            self.positions.len(),
            num(self.lower_bound.value, Notation::Fixed, 6, Rounding::Down),
            self.lower_bound.method,
            num(100.0 * self.gap, Notation::Fixed, 1, Rounding::Up)
        ));
        match self
            .best_named
            .as_ref()
            .and_then(|n| self.named.iter().find(|c| &c.name == n))
        {
            Some(c) => v.push(format!(
                "best built-in plan the stand reaches: {} ({} positions), bound {}",
                c.name,
                c.directions.len(),
                c.value.map_or("not identified".into(), up)
            )),
            None => v.push(format!(
                "best built-in plan the stand reaches: none with at most {} positions",
                self.positions.len()
            )),
        }
        v.push(format!(
            "D-optimal plan from the same candidates ({} positions): bound {}, log det(HᵀH) {} (designed plan {:.3})",
            self.d_optimal.directions.len(),
            self.d_optimal.value.map_or("not identified".into(), up),
            self.d_optimal
                .log_det
                .map_or("-inf".into(), |x| format!("{x:.3}")),
            self.log_det
        ));
        let per: Vec<String> = Param::ALL
            .iter()
            .map(|p| format!("{} {}", p.name(), up(self.bounds[p.index()])))
            .collect();
        v.push(format!("designed bounds: {}", per.join(", ")));
        v
    }

    /// The plan file: the certificate in `#` lines, then `position,n1,n2,n3,instruction`, one
    /// row per position (read back by [`crate::io::read_plan`], so `calibrate --plan` and
    /// `bound --plan` take it).
    pub fn plan_file_text(&self) -> String {
        let mut s = String::new();
        for l in self.summary_lines() {
            let _ = writeln!(s, "# {l}");
        }
        s.push_str("position,n1,n2,n3,instruction\n");
        for p in &self.positions {
            let d = p.direction.map(|v| if v.abs() < 5e-13 { 0.0 } else { v });
            let _ = writeln!(
                s,
                "{},{:.12},{:.12},{:.12},\"{}\"",
                p.position,
                d[0],
                d[1],
                d[2],
                p.instruction.replace('"', "'")
            );
        }
        s
    }

    /// Write the plan file whole or not at all.
    pub fn write_plan_file(&self, path: &Path) -> Result<()> {
        crate::io::atomic::write_atomic(path, self.plan_file_text().as_bytes())
    }
}

fn noise_text(n: &PerAxis) -> String {
    if n.0.iter().all(|v| *v == n.0[0]) {
        format!("{}", n.0[0])
    } else {
        format!("{}, {}, {}", n.0[0], n.0[1], n.0[2])
    }
}

fn comparison(p: &Problem, name: &str, set: &[usize], e: &Evaluation) -> Comparison {
    let ld = search::log_det(p, set);
    Comparison {
        name: name.to_string(),
        directions: set
            .iter()
            .map(|&i| {
                let d = p.directions[i];
                [d.x, d.y, d.z]
            })
            .collect(),
        value: e.value.is_finite().then_some(e.value),
        bounds: e.bounds.map(|b| b.is_finite().then_some(b)),
        log_det: ld.is_finite().then_some(ld),
    }
}

/// Design an N-position plan over the reachable set (docs/method.md 11): minimise the
/// objective of `options` over N distinct candidates (every candidate, then repeats, when N
/// exceeds them), order the positions for the stand and certify the result.
///
/// Refused: N below 9 (nine parameters) or above [`MAX_POSITIONS`], a bad budget, and a
/// reachable set whose candidates together do not identify all nine parameters (the message
/// names them).
pub fn design_plan(reachable: &Reachable, n: usize, options: &DesignOptions) -> Result<Design> {
    options.validate()?;
    if !(PARAM_COUNT..=MAX_POSITIONS).contains(&n) {
        return Err(Error::InvalidOption {
            option: "positions".into(),
            reason: format!(
                "a design needs at least {PARAM_COUNT} positions (nine parameters) and at most {MAX_POSITIONS}, got {n}"
            ),
        });
    }
    let cands = reachable.candidates()?;
    let dirs: Vec<Vector3<f64>> = cands.iter().map(|c| Vector3::from(c.direction)).collect();
    let (ident, rank) = identifiable_parameters(&dirs);
    if !ident.iter().all(|&b| b) {
        let missing: Vec<String> = Param::ALL
            .iter()
            .filter(|p| !ident[p.index()])
            .map(|p| p.name().to_string())
            .collect();
        return Err(Error::NotIdentifiable {
            parameters: missing,
            reason: format!(
                "no plan from `{}` ({} candidate orientations, rank {rank}) determines them: the stand must reach directions off one plane and with two axes tilted together (a wider range, more mountings, or a finer step)",
                reachable.spec(),
                cands.len()
            ),
        });
    }
    let weights: Vec<f64> = cands
        .iter()
        .map(|c| options.position_weight(&c.direction))
        .collect();
    let problem = Problem::new(dirs, weights, options.g_error, options.objective.clone());
    let m = cands.len();
    let all: Vec<usize> = (0..m).collect();
    let full = problem.evaluate(&all)?;
    let mut s = search::Search::new(&problem);

    // The built-in plans the stand reaches.
    let mut named = Vec::new();
    let mut starts = Vec::new();
    for plan in [
        Plan::optimal18(),
        Plan::twelve(),
        Plan::fourteen(),
        Plan::six(),
    ] {
        let idx: Option<Vec<usize>> = plan
            .directions()
            .iter()
            .map(|d| {
                cands
                    .iter()
                    .position(|c| (0..3).all(|k| (c.direction[k] - d[k]).abs() < 1e-6))
            })
            .collect();
        if let Some(idx) = idx {
            let e = s.eval(&idx);
            if plan.len() <= n && e.identified() {
                starts.push(idx.clone());
            }
            named.push(comparison(&problem, plan.name(), &idx, &e));
        }
    }
    let best_named = named
        .iter()
        .filter(|c| c.directions.len() <= n && c.value.is_some())
        .min_by(|a, b| {
            a.value
                .unwrap_or(f64::INFINITY)
                .total_cmp(&b.value.unwrap_or(f64::INFINITY))
        })
        .map(|c| c.name.clone());

    // The D-optimal plan from the same candidates.
    let dset = search::d_optimal(&problem, n);
    let de = s.eval(&dset);
    let d_optimal = comparison(&problem, "d-optimal", &dset, &de);
    let mut dd = dset.clone();
    dd.sort_unstable();
    dd.dedup();
    if n < m {
        starts.push(dd);
    }

    if !matches!(options.objective, Objective::Worst) && n < m {
        // The design for the worst parameter is a start too (the objectives mostly agree).
        let worst = Problem::new(
            problem.directions.clone(),
            problem.weights.clone(),
            options.g_error,
            Objective::Worst,
        );
        let mut sw = search::Search::new(&worst);
        let full_w = worst.evaluate(&all)?;
        let w = search::search(
            &mut sw,
            &full_w,
            n,
            &starts,
            Some((full_w.value, full_w.secondary)),
        );
        s.evaluations += sw.evaluations;
        if w.set.len() == n {
            starts.push(w.set);
        }
    }
    let floor = match options.objective {
        Objective::Force => None,
        _ => Some((full.value, full.secondary)),
    };
    let mut best = search::search(&mut s, &full, n, &starts, floor);

    // Lower bounds.
    let lb_all = match &options.objective {
        Objective::Worst => full.value,
        Objective::Weighted { weights } => {
            weights.iter().zip(&full.bounds).map(|(c, b)| c * b).sum()
        }
        Objective::Force => {
            let mut lb: f64 = 0.0;
            let mut probes: Vec<(usize, [f64; 3])> = (0..3)
                .map(|i| {
                    let mut e = [0.0; 3];
                    e[i] = 1.0;
                    (i, e)
                })
                .collect();
            if let Some(at) = best.force_at {
                probes.push(at);
            }
            for (i, nn) in probes {
                lb = lb.max(problem.functional_bound(&force_functional(i, &nn))?);
            }
            lb
        }
    };
    let mut lower = LowerBound {
        value: lb_all.min(best.value),
        method: "the LP over every candidate".into(),
        all_candidates: full.bounds,
    };
    if n >= m {
        lower = LowerBound {
            value: best.value,
            method: "every candidate is in the plan".into(),
            all_candidates: full.bounds,
        };
    } else if !matches!(options.objective, Objective::Force)
        && n == PARAM_COUNT
        && best.value > lower.value * (1.0 + 1e-9)
        && let Some(count) = search::enumerate_nine(&mut s, EXACT_NINE, &mut best)
    {
        lower.value = best.value;
        lower.method =
            format!("every set of nine of the {m} candidates ({count}): the design is optimal");
    } else if !matches!(options.objective, Objective::Force)
        && best.value > lower.value * (1.0 + 1e-9)
        && m <= EXACT_CANDIDATES
    {
        let exact = search::branch_and_bound(&mut s, n, &mut best, EXACT_NODES);
        if exact.proven {
            lower.value = best.value;
            lower.method = format!(
                "branch and bound over the {m} candidates: the design is optimal ({} subsets)",
                exact.nodes
            );
        } else if exact.lower > lower.value * (1.0 + 1e-9) {
            lower.value = exact.lower;
            lower.method = format!(
                "branch and bound over the {m} candidates, stopped after {} subsets",
                exact.nodes
            );
        }
    }
    let gap = if lower.value > 0.0 {
        (best.value / lower.value - 1.0).max(0.0)
    } else {
        0.0
    };

    // The positions, in the order to run them (repeats after every candidate when N > M).
    let mut chosen: Vec<usize> = best.set.clone();
    let distinct = chosen.len();
    let picked: Vec<Candidate> = chosen.iter().map(|&i| cands[i].clone()).collect();
    let order = operator::order_positions(&picked);
    chosen = order.iter().map(|&k| best.set[k]).collect();
    let mut k = 0;
    while chosen.len() < n {
        chosen.push(chosen[k % distinct]);
        k += 1;
    }
    let plan_dirs: Vec<[f64; 3]> = chosen.iter().map(|&i| cands[i].direction).collect();
    let plan = Plan::from_directions("design", &plan_dirs)?;
    let positions = chosen
        .iter()
        .zip(plan.instructions())
        .enumerate()
        .map(|(p, (&i, text))| {
            let prefix = format!("position {}: ", p + 1);
            let generic = text.strip_prefix(&prefix).unwrap_or(&text).to_string();
            let stand = operator::instruction(&cands[i]);
            DesignedPosition {
                position: p + 1,
                direction: cands[i].direction,
                setting: cands[i].setting.clone(),
                instruction: if stand.is_empty() {
                    generic
                } else {
                    format!("{stand}; {generic}")
                },
            }
        })
        .collect();
    Ok(Design {
        reachable: reachable.spec(),
        candidates: m,
        options: options.clone(),
        positions,
        distinct,
        value: best.value,
        bounds: best.bounds,
        log_det: search::log_det(&problem, &best.set),
        lower_bound: lower,
        gap,
        named,
        best_named,
        d_optimal,
        evaluations: s.evaluations,
    })
}
