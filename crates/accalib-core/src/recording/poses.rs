//! Tables of poses without directions (docs/method.md 8.3): pre-averaged poses (one row of three
//! means per pose, in any unit, no labels) and labelled samples (a position number and three
//! readings per row) calibrated by the norm relation with the data's own directions (`auto`,
//! docs/method.md 3.5): the same estimator, guarantee and report as a raw log, built on the
//! recording chain ([`calibrate_segmentation`]). Each position is a static segment whose mean,
//! spread and noise statistics are its samples'; a pose given as a mean only has no noise
//! statistics, which the notes say (the budget then takes the noise from the model error the
//! poses show, docs/method.md 4.8, unless it is given).
//!
//! [`calibrate_table`] is the one decision for a table of samples: the plan named (`auto`: the
//! data's own directions), else the plan the table implies (18 or 6 positions, measured
//! directions; the error names `auto` when none fits); the result says what was inferred.
//!
//! Entry points: [`pose_segmentation`], [`calibrate_table`], [`TableCalibration`].

use crate::error::{Error, Result};
use crate::method::observe::{BatchMeans, Observations, Sample};
use crate::method::plan::PlanChoice;
use crate::pipeline::{CalibrateRequest, Calibration};
use crate::recording::chain::calibrate_segmentation;
use crate::recording::detect::{FloorSource, Segment, SegmentStatus, Segmentation};
use crate::recording::matching::Matched;
use crate::recording::units::RawUnits;

/// The positions of a table of samples as a segmentation: one kept segment per position (in
/// position order), its mean, spread, sample count and noise statistics from its samples.
pub fn pose_segmentation(samples: &[Sample]) -> Result<Segmentation> {
    let count = samples.iter().map(|s| s.position).max().unwrap_or(0);
    if samples.is_empty() || count == 0 {
        return Err(Error::Empty {
            what: "the table of poses".into(),
            hint: "give one row per pose (three mean readings) or per sample (a position number and three readings)".into(),
        });
    }
    if count > samples.len() {
        return Err(Error::BadPosition {
            position: count,
            message: format!(
                "a sample is labelled position {count}, but there are only {} rows; number the positions 1, 2, ... without gaps",
                samples.len()
            ),
        });
    }
    let mut batches = vec![BatchMeans::default(); count];
    let mut n = vec![0usize; count];
    let mut sum = vec![[0.0f64; 3]; count];
    let mut sum2 = vec![[0.0f64; 3]; count];
    let mut shift: Vec<Option<[f64; 3]>> = vec![None; count];
    for s in samples {
        if s.position == 0 {
            return Err(Error::BadPosition {
                position: 0,
                message: "a sample is labelled position 0; positions are numbered from 1".into(),
            });
        }
        let p = s.position - 1;
        if s.reading.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: format!("a reading of position {}", s.position),
                value: s
                    .reading
                    .iter()
                    .copied()
                    .find(|v| !v.is_finite())
                    .unwrap_or(f64::NAN),
            });
        }
        batches[p].push(s.reading, 1);
        let sh = *shift[p].get_or_insert(s.reading);
        for k in 0..3 {
            let d = s.reading[k] - sh[k];
            sum[p][k] += d;
            sum2[p][k] += d * d;
        }
        n[p] += 1;
    }
    if let Some(p) = n.iter().position(|&c| c == 0) {
        return Err(Error::BadPosition {
            position: p + 1,
            message: format!(
                "position {} has no rows; number the positions 1 to {count} without gaps",
                p + 1
            ),
        });
    }
    let mut segments = Vec::with_capacity(count);
    for p in 0..count {
        let c = n[p] as f64;
        let sh = shift[p].expect("every position has a row (checked)");
        let mut mean = [0.0; 3];
        let mut spread = [0.0; 3];
        for k in 0..3 {
            let m = sum[p][k] / c;
            mean[k] = sh[k] + m;
            spread[k] = if n[p] > 1 {
                ((sum2[p][k] - c * m * m).max(0.0) / (c - 1.0)).sqrt()
            } else {
                0.0
            };
        }
        segments.push(Segment {
            index: p + 1,
            start_s: p as f64,
            end_s: p as f64,
            samples: n[p],
            mean,
            spread,
            status: SegmentStatus::Kept,
            position: None,
            noise: (n[p] > 1).then(|| batches[p].finish(None)),
        });
    }
    let mut spreads: Vec<f64> = segments
        .iter()
        .map(|s| (s.spread.iter().map(|v| v * v).sum::<f64>() / 3.0).sqrt())
        .collect();
    spreads.sort_by(|a, b| a.total_cmp(b));
    let floor = spreads[spreads.len() / 2];
    Ok(Segmentation {
        segments,
        noise_floor: floor,
        floor_source: FloorSource::Annotated,
        threshold: floor,
        windows: 0,
        samples: samples.len(),
        duration_s: 0.0,
        norm_trace: Vec::new(),
    })
}

/// A calibration from a table of samples or poses, with what was decided.
#[derive(Debug, Clone, PartialEq)]
pub struct TableCalibration {
    /// The calibration (biases in the readings' unit).
    pub calibration: Calibration,
    /// The observations it was computed from (in the method's units: for raw units, after the
    /// offset).
    pub observations: Observations,
    /// The plan's name (`auto` for the data's own directions).
    pub plan: String,
    /// What was inferred and noted (the plan, the noise of means without samples, units).
    pub notes: Vec<String>,
    /// For the `auto` plan: the matching (positions, units, factors, weak parameters).
    pub matched: Option<Matched>,
}

/// Calibrate from a table of samples (labelled samples or one row per pose): with `plan`, that
/// plan (`auto`: the data's own directions); without, the plan the table implies (18 positions:
/// optimal18, 6: six, measured directions: a user plan), else an error that names `auto`. `units` apply to `auto` (readings in counts or with large offsets are brought
/// into range); a stand plan takes the readings in the unit of `g`.
pub fn calibrate_table(
    samples: &[Sample],
    plan: Option<&PlanChoice>,
    units: RawUnits,
    g: f64,
    request: &CalibrateRequest,
) -> Result<TableCalibration> {
    let mut notes = Vec::new();
    let choice = match plan {
        Some(c) => c.clone(),
        None => match crate::io::infer_plan(samples) {
            Ok(p) => {
                notes.push(format!(
                    "plan {} inferred from the table ({}); give --plan to use another",
                    p.name(),
                    if samples.iter().all(|s| s.direction.is_some()) && p.name() == "user" {
                        "its measured directions n1,n2,n3".to_string()
                    } else {
                        format!("{} positions", p.len())
                    }
                ));
                PlanChoice::Plan(p)
            }
            Err(Error::InvalidPlan(why)) => {
                return Err(Error::InvalidPlan(format!(
                    "{why}; or take the poses' directions from the data with the plan `auto` (the norm relation, docs/method.md 3.5)"
                )));
            }
            Err(e) => return Err(e),
        },
    };
    match choice {
        PlanChoice::Plan(p) => {
            let obs = Observations::from_samples(&p, samples, g)?;
            let calibration = crate::pipeline::calibrate(&obs, request)?;
            Ok(TableCalibration {
                calibration,
                observations: obs,
                plan: p.name().to_string(),
                notes,
                matched: None,
            })
        }
        PlanChoice::Auto => {
            let seg = pose_segmentation(samples)?;
            if seg.segments.iter().all(|s| s.samples == 1) {
                notes.push(
                    "only means are given (one row per pose): the noise of each mean is not known from its samples; the budget takes it from the model error the poses show (docs/method.md 4.8) unless --noise states it".into(),
                );
            } else if seg.segments.iter().any(|s| s.samples == 1) {
                notes.push(
                    "some poses have a single row: their noise is not known from their samples"
                        .into(),
                );
            }
            let rc = calibrate_segmentation(seg, &PlanChoice::Auto, units, g, request)?;
            let matched = rc.matched;
            notes.extend(matched.notes.iter().cloned());
            Ok(TableCalibration {
                calibration: rc.calibration,
                observations: matched.observations.clone(),
                plan: "auto".into(),
                notes,
                matched: Some(matched),
            })
        }
    }
}
