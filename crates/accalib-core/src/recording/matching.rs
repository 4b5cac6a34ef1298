//! Matching static segments to the positions of a plan, or taking the data's own directions
//! as the plan (docs/method.md 3.5), and building the observations.
//!
//! Entry points: [`PlanChoice`], [`match_segments`], [`Matched`].

use crate::error::{Error, Result};
use crate::method::observe::Observations;
use crate::method::plan::{Plan, PlanChoice};
use crate::recording::detect::{RejectReason, SegmentStatus, Segmentation};
use crate::recording::units::{RawUnits, coarse_units};
use nalgebra::Vector3;

/// The plan a recording is matched to when none is named.
pub const DEFAULT_RECORDING_PLAN: &str = "optimal18";

/// The outcome of matching.
#[derive(Debug, Clone, PartialEq)]
pub struct Matched {
    /// Observations in the method's units (after the offset; g' in input units).
    pub observations: Observations,
    /// The offset subtracted (input unit); add it back to report biases in the input's units.
    pub offset: [f64; 3],
    /// g' in input units.
    pub g: f64,
    /// For each plan position, the segments averaged into it (1-based candidate numbers).
    pub coverage: Vec<Vec<usize>>,
    /// The segmentation, with positions filled in.
    pub segmentation: Segmentation,
    /// Notes for the report (units, averaged segments, unmatched segments).
    pub notes: Vec<String>,
    /// For the `auto` plan, its guaranteed noise factors (the LP of docs/method.md 4.1 with per-axis
    /// noise 1 on the data's own directions; after calibration, on the refined directions).
    pub plan_factors: Option<crate::guarantee::plan_bounds::PlanBounds>,
    /// For the `auto` plan, the parameters the poses determine only weakly (an LP factor
    /// above [`WEAK_FACTOR`]) with the pose that would help most (docs/method.md 3.7).
    pub factor_warnings: Vec<FactorWarning>,
}

pub use crate::method::plan::WEAK_FACTOR;

/// A parameter the poses determine only weakly, and the pose to add.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FactorWarning {
    /// The parameter.
    pub parameter: crate::method::param::Param,
    /// Its guaranteed noise factor (error per unit per-axis noise).
    pub factor: f64,
    /// The factor of the optimal 18-position plan for the same parameter.
    pub optimal: f64,
    /// The direction (unit, specific force up, block axes) of the pose that would help most:
    /// where the LP's worst-case parameter vector (its certificate) shows most.
    pub add_pose: [f64; 3],
}

impl FactorWarning {
    /// In words.
    pub fn describe(&self) -> String {
        let n = self.add_pose;
        let tilted: Vec<String> = (0..3)
            .filter(|&k| n[k].abs() > 0.2)
            .map(|k| format!("p{} {}", k + 1, if n[k] > 0.0 { "up" } else { "down" }))
            .collect();
        format!(
            "{} is weakly determined by these poses: guaranteed noise factor {:.1} (the optimal plan: {:.2}); add a pose near n = ({:.2}, {:.2}, {:.2}) ({}) to determine it better",
            self.parameter.name(),
            self.factor,
            self.optimal,
            n[0],
            n[1],
            n[2],
            tilted.join(", ")
        )
    }
}

/// Unit directions on a Fibonacci sphere (for the pose suggestion).
fn sphere(count: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as f64 + 0.5) / count as f64;
            let r = (1.0 - y * y).max(0.0).sqrt();
            let t = golden * i as f64;
            Vector3::new(r * t.cos(), y, r * t.sin())
        })
        .collect()
}

/// The parameters whose LP factor exceeds [`WEAK_FACTOR`], each with the pose that would help
/// most: the unit n maximising |H(n) y| / ‖n‖₁ for the LP certificate y, the parameter vector
/// the present poses cannot tell from zero (docs/method.md 4.1, 3.7).
pub fn weak_parameters(bounds: &crate::guarantee::plan_bounds::PlanBounds) -> Vec<FactorWarning> {
    let optimal = [
        1.0,
        1.0,
        1.0,
        1.0,
        1.0,
        1.0,
        2.0 * 2f64.sqrt(),
        2.0 * 2f64.sqrt(),
        2.0 * 2f64.sqrt(),
    ];
    let d = match bounds.budget.noise {
        crate::guarantee::plan_bounds::NoiseBound::PerAxis(d) => d,
        _ => return Vec::new(),
    };
    let candidates = sphere(400);
    let mut out = Vec::new();
    for pb in &bounds.params {
        let Some(b) = pb.bound else { continue };
        let factor = b / d;
        if factor <= WEAK_FACTOR {
            continue;
        }
        let y = &pb.certificate;
        let best = candidates
            .iter()
            .map(|n| {
                let h = crate::method::param::regressor(n);
                let v: f64 = h.iter().zip(y).map(|(a, b)| a * b).sum();
                (v.abs() / n.abs().sum(), *n)
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, n)| n)
            .unwrap_or_else(|| Vector3::new(0.0, 0.0, 1.0));
        let n = best;
        out.push(FactorWarning {
            parameter: pb.param,
            factor,
            optimal: optimal[pb.param.index()],
            add_pose: [n.x, n.y, n.z],
        });
    }
    out
}

/// Largest angle (rad) between a segment's direction and its plan position.
pub const MATCH_ANGLE: f64 = 0.35;

/// Match the kept segments to a plan and build the observations.
pub fn match_segments(
    seg: Segmentation,
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
) -> Result<Matched> {
    match_segments_in(seg, &[], plan, units, g)
}

/// [`match_segments`] on the segments of several recordings one after another: `starts` are
/// the indices (0-based, into `seg.segments`) where the second, third, ... recording's segments
/// begin. A plan position may come again in another recording (its dwells are averaged); within
/// one recording it may not, unless its dwells follow each other.
pub(crate) fn match_segments_in(
    mut seg: Segmentation,
    starts: &[usize],
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
) -> Result<Matched> {
    let recording_of = |i: usize| starts.iter().filter(|&&s| s <= i).count();
    let kept: Vec<usize> = seg
        .segments
        .iter()
        .enumerate()
        .filter(|(_, s)| s.status == SegmentStatus::Kept)
        .map(|(i, _)| i)
        .collect();
    let needed = match plan {
        PlanChoice::Plan(p) => p.len(),
        PlanChoice::Auto => 9,
    };
    if kept.is_empty() {
        return Err(Error::Empty {
            what: "the static intervals of the recording".into(),
            hint: format!(
                "no rest at all was found: {}; the block must dwell still in each position for at least the minimum dwell (lower the threshold options only if the noise floor is wrong)",
                seg.summary()
            ),
        });
    }
    if kept.len() < needed {
        return Err(Error::CountMismatch {
            what: "static segments found in the recording".into(),
            expected: needed,
            found: kept.len(),
            hint: format!(
                "too few static segments for the plan; the detector saw: {}",
                seg.summary()
            ),
        });
    }
    let means: Vec<Vector3<f64>> = kept
        .iter()
        .map(|&i| Vector3::from(seg.segments[i].mean))
        .collect();
    let mut notes = Vec::new();
    let (offset, gp) = match units {
        RawUnits::Physical => ([0.0; 3], g),
        RawUnits::Nominal { offset, scale } => {
            if !(scale.is_finite() && scale > 0.0) || offset.iter().any(|v| !v.is_finite()) {
                return Err(Error::InvalidOption {
                    option: "raw scale".into(),
                    reason: format!(
                        "the nominal scale must be positive and the offset finite, got {scale} and {offset:?}"
                    ),
                });
            }
            notes.push(format!(
                "raw units: nominal offset {offset:?}, {scale} input units per g'"
            ));
            (offset, scale)
        }
        RawUnits::Auto => {
            let (o, s) = coarse_units(&means);
            notes.push(format!(
                "raw units: coarse fit offset [{:.6e}, {:.6e}, {:.6e}], {:.6e} input units per g'",
                o[0], o[1], o[2], s
            ));
            (o, s)
        }
    };
    let off = Vector3::from(offset);
    let norm_dirs: Vec<Vector3<f64>> = means.iter().map(|m| (m - off).normalize()).collect();
    match plan {
        PlanChoice::Auto => {
            let readings: Vec<[f64; 3]> = means
                .iter()
                .map(|m| {
                    let v = m - off;
                    [v.x, v.y, v.z]
                })
                .collect();
            let dirs: Vec<[f64; 3]> = norm_dirs.iter().map(|n| [n.x, n.y, n.z]).collect();
            let auto_plan = Plan::from_directions("auto", &dirs)?;
            // Refused only when H(n̂) is numerically rank deficient; a weakly determined
            // parameter is calibrated, with its LP factor and a warning (docs/method.md 3.7).
            let ident = auto_plan.identifiable();
            let missing: Vec<String> = crate::method::param::Param::ALL
                .iter()
                .filter(|p| !ident[p.index()])
                .map(|p| p.name().to_string())
                .collect();
            if !missing.is_empty() {
                return Err(Error::NotIdentifiable {
                    parameters: missing,
                    reason: format!(
                        "the {} static poses of the recording do not determine them: H(n) of their directions is rank deficient (poses all in one plane, or only at the six faces); add poses with two or three axes tilted",
                        kept.len()
                    ),
                });
            }
            for (s, &i) in kept.iter().enumerate() {
                seg.segments[i].position = Some(s + 1);
            }
            let counts: Vec<usize> = kept.iter().map(|&i| seg.segments[i].samples).collect();
            let noise: Vec<_> = kept
                .iter()
                .map(|&i| seg.segments[i].noise.clone())
                .collect();
            let observations = Observations::from_means(&auto_plan, &readings, gp)?
                .with_sample_counts(&counts)?
                .with_noise(noise)?;
            let factors = crate::guarantee::plan_bounds::plan_bounds_v(
                &auto_plan,
                None,
                &crate::guarantee::plan_bounds::PlanBudget::per_axis(1.0),
            )?;
            let factor_warnings = weak_parameters(&factors);
            for w in &factor_warnings {
                notes.push(w.describe());
            }
            let plan_factors = Some(factors);
            Ok(Matched {
                factor_warnings,
                observations,
                offset,
                g: gp,
                coverage: kept.iter().map(|&i| vec![i + 1]).collect(),
                segmentation: seg,
                notes,
                plan_factors,
            })
        }
        PlanChoice::Plan(p) => {
            let mut assigned: Vec<Vec<usize>> = vec![Vec::new(); p.len()];
            // The recording each position was last seen in.
            let mut seen_in: Vec<Option<usize>> = vec![None; p.len()];
            let mut last_position: Option<usize> = None;
            let mut last_recording = 0usize;
            for (k, &i) in kept.iter().enumerate() {
                let rec = recording_of(i);
                if rec != last_recording {
                    last_position = None;
                    last_recording = rec;
                }
                let u = norm_dirs[k];
                let mut angles: Vec<(f64, usize)> = p
                    .unit_vectors()
                    .iter()
                    .enumerate()
                    .map(|(s, n)| (u.dot(n).clamp(-1.0, 1.0).acos(), s))
                    .collect();
                angles.sort_by(|a, b| a.0.total_cmp(&b.0));
                let (best, s) = angles[0];
                let second = angles.get(1).map(|a| a.0).unwrap_or(std::f64::consts::PI);
                if best > MATCH_ANGLE {
                    seg.segments[i].status =
                        SegmentStatus::Rejected(RejectReason::NoPlanPosition {
                            nearest: s + 1,
                            angle_deg: best.to_degrees(),
                        });
                    notes.push(format!(
                        "segment {} matches no plan position (nearest {} at {:.1}°)",
                        i + 1,
                        s + 1,
                        best.to_degrees()
                    ));
                    continue;
                }
                if second - best < 0.5 * best.max(0.05) {
                    return Err(Error::BadPosition {
                        position: s + 1,
                        message: format!(
                            "segment {} ({:.1}–{:.1} s) is ambiguous: {:.1}° from position {} and {:.1}° from position {}; check the plan or the recording",
                            i + 1,
                            seg.segments[i].start_s,
                            seg.segments[i].end_s,
                            best.to_degrees(),
                            s + 1,
                            second.to_degrees(),
                            angles[1].1 + 1
                        ),
                    });
                }
                if seen_in[s] == Some(rec) && last_position != Some(s) {
                    let first = assigned[s][0];
                    return Err(Error::BadPosition {
                        position: s + 1,
                        message: format!(
                            "position {} was recorded twice: segments {first} ({:.1} s) and {} ({:.1} s); remove one dwell or use a plan that repeats the position",
                            s + 1,
                            seg.segments[first - 1].start_s,
                            i + 1,
                            seg.segments[i].start_s
                        ),
                    });
                }
                if !assigned[s].is_empty() {
                    if seen_in[s] == Some(rec) {
                        notes.push(format!("position {}: segments {:?} and {} averaged (one dwell split by the detector)", s + 1, assigned[s], i + 1));
                    } else {
                        notes.push(format!("position {}: segments {:?} and {} averaged (the position recorded again in another recording)", s + 1, assigned[s], i + 1));
                    }
                }
                seen_in[s] = Some(rec);
                assigned[s].push(i + 1);
                seg.segments[i].position = Some(s + 1);
                last_position = Some(s);
            }
            let missing: Vec<String> = assigned
                .iter()
                .enumerate()
                .filter(|(_, a)| a.is_empty())
                .map(|(s, _)| (s + 1).to_string())
                .collect();
            if !missing.is_empty() {
                return Err(Error::BadPosition {
                    position: missing[0].parse().unwrap_or(0),
                    message: format!(
                        "position(s) {} of plan `{}` not found in the recording; the detector saw: {}",
                        missing.join(", "),
                        p.name(),
                        seg.summary()
                    ),
                });
            }
            // Average the segments of each position, weighted by their sample counts.
            let readings: Vec<[f64; 3]> = assigned
                .iter()
                .map(|segs| {
                    let mut sum = Vector3::zeros();
                    let mut n = 0.0;
                    for &i in segs {
                        let sg = &seg.segments[i - 1];
                        sum += Vector3::from(sg.mean) * sg.samples as f64;
                        n += sg.samples as f64;
                    }
                    let v = sum / n - off;
                    [v.x, v.y, v.z]
                })
                .collect();
            let counts: Vec<usize> = assigned
                .iter()
                .map(|segs| segs.iter().map(|&i| seg.segments[i - 1].samples).sum())
                .collect();
            // The noise statistics of each position: its segments' pooled.
            let noise: Vec<_> = assigned
                .iter()
                .map(|segs| {
                    let mut it = segs.iter().map(|&i| seg.segments[i - 1].noise.as_ref());
                    let first = it.next().flatten().cloned();
                    it.fold(first, |acc, n| match (acc, n) {
                        (Some(a), Some(b)) => Some(a.merge(b)),
                        _ => None,
                    })
                })
                .collect();
            let observations = Observations::from_means(p, &readings, gp)?
                .with_sample_counts(&counts)?
                .with_noise(noise)?;
            Ok(Matched {
                observations,
                offset,
                g: gp,
                coverage: assigned,
                segmentation: seg,
                notes,
                plan_factors: None,
                factor_warnings: Vec::new(),
            })
        }
    }
}
