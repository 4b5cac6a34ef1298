//! What the production line needs said about a unit beyond the calibration's own checks
//! (docs/method.md 12.5): a dead axis (one axis that does not follow the orientation, which
//! the matching can only call an ambiguous or repeated position), and positions recorded out
//! of the plan's order (the matching took each rest by its direction, so the calibration is
//! right, but the operator did not follow the plan).
//!
//! Entry points: [`dead_axis`], [`recorded_order`].

use crate::method::plan::PlanChoice;
use crate::recording::detect::Segmentation;
use crate::recording::matching::Matched;

/// An axis whose static means span less than this share of what the plan turns it through
/// (scaled by what the other axes show) is dead.
pub const DEAD_AXIS_SHARE: f64 = 0.05;

/// The axis (1-based) that does not follow the orientation, in words, or `None`: over the
/// kept static intervals each axis's mean spans max − min; the plan's directions say how far
/// it should (in units of g': 2 on a stand plan's faces; 1 assumed for the `auto` plan), and
/// the live axes say what g' is in the reading unit. Needs at least three static intervals.
pub fn dead_axis(seg: &Segmentation, plan: &PlanChoice) -> Option<String> {
    let means: Vec<[f64; 3]> = seg.kept().map(|s| s.mean).collect();
    if means.len() < 3 {
        return None;
    }
    let span = |k: usize, v: &[[f64; 3]]| {
        let lo = v.iter().map(|m| m[k]).fold(f64::INFINITY, f64::min);
        let hi = v.iter().map(|m| m[k]).fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let expected: [f64; 3] = match plan {
        PlanChoice::Plan(p) => {
            let d = p.directions();
            std::array::from_fn(|k| {
                let (lo, hi) = span(k, &d);
                hi - lo
            })
        }
        PlanChoice::Auto => [1.0; 3],
    };
    let seen: [(f64, f64); 3] = std::array::from_fn(|k| span(k, &means));
    let g_est = (0..3)
        .filter(|&k| expected[k] > 0.5)
        .map(|k| (seen[k].1 - seen[k].0) / expected[k])
        .fold(0.0, f64::max);
    if !(g_est > 0.0 && g_est.is_finite()) {
        return None;
    }
    let k = (0..3).find(|&k| {
        expected[k] > 0.5 && seen[k].1 - seen[k].0 < DEAD_AXIS_SHARE * expected[k] * g_est
    })?;
    Some(format!(
        "axis {} does not follow the orientation: its mean reading spans only {:.3e} to {:.3e} over the {} static intervals, where the plan turns it through {:.2} g' (about {:.3e} in the reading unit, as the other axes show): a dead or disconnected axis; check the sensor and its wiring",
        k + 1,
        seen[k].0,
        seen[k].1,
        means.len(),
        expected[k],
        expected[k] * g_est
    ))
}

/// For a stand plan, a note when the positions were recorded out of the plan's order (the
/// matching placed every rest by its direction): which two were swapped, or the order
/// found. `None` in the plan's order.
pub fn recorded_order(matched: &Matched, plan: &PlanChoice) -> Option<String> {
    if !matches!(plan, PlanChoice::Plan(_)) {
        return None;
    }
    // The positions in the order their first segment was recorded.
    let mut firsts: Vec<(usize, usize)> = matched
        .coverage
        .iter()
        .enumerate()
        .filter_map(|(p, segs)| segs.iter().min().map(|&s| (s, p + 1)))
        .collect();
    firsts.sort_unstable();
    let order: Vec<usize> = firsts.iter().map(|&(_, p)| p).collect();
    let mut sorted = order.clone();
    sorted.sort_unstable();
    if order == sorted {
        return None;
    }
    let off: Vec<usize> = (0..order.len())
        .filter(|&i| order[i] != sorted[i])
        .collect();
    if let [a, b] = off[..]
        && order[a] == sorted[b]
        && order[b] == sorted[a]
    {
        return Some(format!(
            "positions {} and {} were recorded in each other's place (the rests were matched to the plan by their directions, so the calibration is unaffected); check the stand's procedure",
            sorted[a], sorted[b]
        ));
    }
    Some(format!(
        "the positions were recorded out of the plan's order ({}; the rests were matched to the plan by their directions, so the calibration is unaffected); check the stand's procedure",
        order
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    ))
}
