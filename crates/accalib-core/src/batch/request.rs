//! One unit of a batch (docs/method.md 12.1): what to calibrate and how, exactly as
//! `accalib calibrate` would (an observation file through [`crate::calibrate`], a recording
//! through [`crate::recording::calibrate_sensors`] or, with a gyro,
//! [`crate::gyro::calibrate_imu`]), its optional hold-out recording, and the outcome: the
//! calibration, its verdict against the spec and its summary row.
//!
//! What is shared across units is shared: every unit of a plan uses one [`Plan`] value
//! ([`BatchContext::share`]), so the plan's nominal estimator is built once for the batch.
//! A unit that fails (or panics, a bug) gives an `error` row and never stops the others.
//!
//! Entry points: [`UnitRequest`], [`UnitInput`], [`HoldOut`], [`BatchContext`],
//! [`UnitOutcome`], [`calibrate_unit`], [`holdout_rms`].

use crate::batch::diagnose::{dead_axis, recorded_order};
use crate::batch::spec::{Spec, check_verdict};
use crate::batch::summary::UnitSummary;
use crate::error::{Error, Result};
use crate::gyro::ImuOptions;
use crate::method::plan::{Plan, PlanChoice, PlanKind};
use crate::pipeline::{CalibrateRequest, Calibration};
use crate::recording::SensorKind;
use crate::recording::chain::{Intervals, RecordingCalibration, calibrate_sensors, segmentations};
use crate::recording::detect::{SegmentOptions, detect};
use crate::recording::source::RecordingSource;
use crate::recording::units::RawUnits;
use std::path::PathBuf;
use std::sync::Mutex;

/// What a unit's data are.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per unit, moved once: boxing buys nothing
pub enum UnitInput {
    /// An observation file (`accalib calibrate INPUT`): CSV or JSON of positions and readings.
    Observations {
        /// The file.
        path: PathBuf,
        /// The plan; `None` infers it from the file as `calibrate` does.
        plan: Option<Plan>,
    },
    /// A continuous recording (`accalib calibrate --raw`).
    Recording {
        /// Where it is read from (a file, with its reader's options).
        source: RecordingSource<'static>,
        /// The static intervals: detected, or annotated.
        intervals: Intervals,
        /// The plan, or `auto`.
        plan: PlanChoice,
        /// How the readings' units relate to the method's range.
        units: RawUnits,
        /// With a gyro: its options (both triads are calibrated).
        imu: Option<ImuOptions>,
    },
    /// A recording held in memory (the Python package's arrays).
    Arrays {
        /// The readings, one row per sample.
        readings: Vec<[f64; 3]>,
        /// Their times (s), or `None` with a rate.
        times: Option<Vec<f64>>,
        /// The sample rate (Hz) when there are no times.
        rate_hz: Option<f64>,
        /// The static intervals: detected, or annotated.
        intervals: Intervals,
        /// The plan, or `auto`.
        plan: PlanChoice,
        /// How the readings' units relate to the method's range.
        units: RawUnits,
    },
}

/// A second recording of the same unit, not used to calibrate it: the calibration's error on
/// its static poses is the unit's hold-out error ([`holdout_rms`]).
#[derive(Debug, Clone, PartialEq)]
// One per unit, built once and read once: the size of the recording's reading options does not
// matter here.
#[allow(clippy::large_enum_variant)]
pub enum HoldOut {
    /// A recording, its static intervals found by the detector with these options.
    Recording(RecordingSource<'static>, SegmentOptions),
    /// An observation file: the mean reading of each of its positions.
    Observations(PathBuf),
    /// A recording in memory: readings, times (or a rate), detector options.
    Arrays(Vec<[f64; 3]>, Option<Vec<f64>>, Option<f64>, SegmentOptions),
}

/// One unit: its name, its data, g', the calibration request and the hold-out.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitRequest {
    /// The unit's name (its calibration file is `NAME.json`).
    pub unit: String,
    /// Its data.
    pub input: UnitInput,
    /// g', the local gravity in the readings' unit (the nominal scale replaces it for raw
    /// units in counts).
    pub g: f64,
    /// The estimator, iteration and budget.
    pub request: CalibrateRequest,
    /// A hold-out recording, when given.
    pub holdout: Option<HoldOut>,
    /// Every file the unit reads (its outputs may be none of them; a rerun redoes the unit
    /// when one changed).
    pub inputs: Vec<PathBuf>,
    /// The options it was asked with, in words: a rerun redoes the unit when they changed.
    pub settings: String,
}

/// What the units of a batch share: one value per plan (and so one cached nominal estimator),
/// the spec, the iteration tolerance for the messages.
#[derive(Debug, Default)]
pub struct BatchContext {
    plans: Mutex<Vec<Plan>>,
    /// The specification the units are signed off against.
    pub spec: Option<Spec>,
}

impl BatchContext {
    /// A context for a batch signed off against `spec`.
    pub fn new(spec: Option<Spec>) -> BatchContext {
        BatchContext {
            plans: Mutex::new(Vec::new()),
            spec,
        }
    }

    /// The batch's value of this plan: the first equal plan it met (its clones share the
    /// nominal estimator's cache), or this one, kept for the next units.
    pub fn share(&self, plan: Plan) -> Plan {
        let mut plans = self.plans.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = plans.iter().find(|p| **p == plan) {
            return p.clone();
        }
        plans.push(plan.clone());
        plan
    }

    fn share_choice(&self, plan: &PlanChoice) -> PlanChoice {
        match plan {
            PlanChoice::Plan(p) => PlanChoice::Plan(self.share(p.clone())),
            PlanChoice::Auto => PlanChoice::Auto,
        }
    }

    /// How many different plans the batch has met.
    pub fn plan_count(&self) -> usize {
        self.plans.lock().map_or(0, |p| p.len())
    }
}

/// A unit's outcome: its summary row, and its calibration when it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitOutcome {
    /// The summary row (verdict, reasons, parameters and intervals).
    pub summary: UnitSummary,
    /// The calibration (every verdict but `error`).
    pub calibration: Option<Calibration>,
}

/// The mean readings of a unit's data, for the hold-out error.
fn static_means(h: &HoldOut) -> Result<Vec<[f64; 3]>> {
    let kept = |seg: crate::recording::detect::Segmentation| -> Vec<[f64; 3]> {
        seg.kept().map(|s| s.mean).collect()
    };
    match h {
        HoldOut::Recording(source, opts) => Ok(kept(detect(source, opts)?)),
        HoldOut::Arrays(readings, times, rate_hz, opts) => {
            let source = RecordingSource::Memory {
                readings,
                times: times.as_deref(),
                rate_hz: *rate_hz,
            };
            Ok(kept(detect(&source, opts)?))
        }
        HoldOut::Observations(path) => {
            let samples = crate::io::read_samples(path)?;
            let mut sums: std::collections::BTreeMap<usize, ([f64; 3], f64)> = Default::default();
            for s in &samples {
                let e = sums.entry(s.position).or_insert(([0.0; 3], 0.0));
                for k in 0..3 {
                    e.0[k] += s.reading[k];
                }
                e.1 += 1.0;
            }
            Ok(sums
                .values()
                .map(|(s, n)| [s[0] / n, s[1] / n, s[2] / n])
                .collect())
        }
    }
}

/// The hold-out error of a calibration: the RMS over the hold-out's static poses of
/// |f|/g' − 1, f the corrected mean reading (docs/method.md 12.2).
pub fn holdout_rms(cal: &Calibration, holdout: &HoldOut) -> Result<f64> {
    let means = static_means(holdout)?;
    if means.is_empty() {
        return Err(Error::Empty {
            what: "the hold-out recording's static poses".into(),
            hint: "the detector found no rest in it; check the file or its detector options".into(),
        });
    }
    let sum: f64 = means
        .iter()
        .map(|m| {
            let f = cal.model.correct(*m);
            let e = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt() / cal.g - 1.0;
            e * e
        })
        .sum();
    Ok((sum / means.len() as f64).sqrt())
}

/// The one accelerometer of a recording's calibrations, or why a batch unit cannot be several.
fn one_sensor(
    mut sensors: Vec<crate::recording::chain::SensorCalibration>,
) -> Result<RecordingCalibration> {
    if sensors.len() != 1 {
        return Err(Error::InvalidOption {
            option: "sensor".into(),
            reason: format!(
                "the recording has {} accelerometers ({}); a batch unit is one accelerometer: list each in its own manifest line with its own columns",
                sensors.len(),
                sensors
                    .iter()
                    .map(|s| s.triad.name.clone())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        });
    }
    Ok(sensors.remove(0).result)
}

/// Why a recording could not be calibrated, with a dead axis named when the segments show
/// one.
fn with_diagnosis(
    e: Error,
    source: &RecordingSource<'_>,
    intervals: &Intervals,
    plan: &PlanChoice,
) -> String {
    let found = segmentations(source, intervals, &mut |_| {})
        .ok()
        .and_then(|(triads, segs)| {
            triads
                .iter()
                .zip(&segs)
                .find(|(t, _)| t.kind == SensorKind::Accelerometer)
                .and_then(|(_, s)| dead_axis(s, plan))
        });
    match found {
        Some(d) => format!("{d} ({e})"),
        None => e.to_string(),
    }
}

/// Calibrate one recording as `calibrate --raw` does.
fn calibrate_source(
    source: &RecordingSource<'_>,
    intervals: &Intervals,
    plan: &PlanChoice,
    units: RawUnits,
    imu: Option<&ImuOptions>,
    g: f64,
    request: &CalibrateRequest,
) -> std::result::Result<(Calibration, Vec<String>), String> {
    let done = match imu {
        Some(o) => {
            crate::gyro::calibrate_imu(source, intervals, plan, units, g, request, o, &mut |_| {})
                .map(|c| c.accel)
        }
        None => calibrate_sensors(source, intervals, plan, units, g, request, &mut |_| {})
            .and_then(one_sensor),
    };
    match done {
        Ok(rc) => {
            let notes = recorded_order(&rc.matched, plan).into_iter().collect();
            Ok((rc.calibration, notes))
        }
        Err(e) => Err(with_diagnosis(e, source, intervals, plan)),
    }
}

fn calibrate_input(
    req: &UnitRequest,
    ctx: &BatchContext,
) -> std::result::Result<(Calibration, Vec<String>), String> {
    match &req.input {
        UnitInput::Observations { path, plan } => {
            let samples = crate::io::read_samples(path).map_err(|e| e.to_string())?;
            let plan = match plan {
                Some(p) => p.clone(),
                None => crate::io::infer_plan(&samples).map_err(|e| {
                    format!(
                        "cannot tell which plan the data follow ({e}); name it with the plan flag"
                    )
                })?,
            };
            // Built-in and repeated plans: the batch's one value.
            let plan = if plan.kind() == PlanKind::User {
                plan
            } else {
                ctx.share(plan)
            };
            let obs = crate::method::observe::Observations::from_samples(&plan, &samples, req.g)
                .map_err(|e| {
                    format!(
                        "the observations do not fit plan `{}` with g' = {}: {e}",
                        plan.name(),
                        req.g
                    )
                })?;
            crate::calibrate(&obs, &req.request)
                .map(|c| (c, Vec::new()))
                .map_err(|e| e.to_string())
        }
        UnitInput::Recording {
            source,
            intervals,
            plan,
            units,
            imu,
        } => calibrate_source(
            source,
            intervals,
            &ctx.share_choice(plan),
            *units,
            imu.as_ref(),
            req.g,
            &req.request,
        ),
        UnitInput::Arrays {
            readings,
            times,
            rate_hz,
            intervals,
            plan,
            units,
        } => {
            let source = RecordingSource::Memory {
                readings,
                times: times.as_deref(),
                rate_hz: *rate_hz,
            };
            calibrate_source(
                &source,
                intervals,
                &ctx.share_choice(plan),
                *units,
                None,
                req.g,
                &req.request,
            )
        }
    }
}

/// Calibrate one unit, sign it off against the context's spec and make its summary row. Never
/// fails: an error (or a panic, which is a bug) becomes the row's reason.
pub fn calibrate_unit(req: &UnitRequest, ctx: &BatchContext) -> UnitOutcome {
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| calibrate_input(req, ctx)));
    let (cal, mut notes) = match run {
        Ok(Ok(done)) => done,
        Ok(Err(reason)) => {
            return UnitOutcome {
                summary: UnitSummary::error(&req.unit, reason),
                calibration: None,
            };
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            return UnitOutcome {
                summary: UnitSummary::error(
                    &req.unit,
                    format!(
                        "internal error while calibrating this unit (a bug in accalib; please report it with the unit's files): {what}"
                    ),
                ),
                calibration: None,
            };
        }
    };
    let holdout = match &req.holdout {
        None => None,
        Some(h) => match holdout_rms(&cal, h) {
            Ok(r) => Some(r),
            Err(e) => {
                notes.push(format!("no hold-out error: {e}"));
                None
            }
        },
    };
    let checked = check_verdict(&cal, Some(req.request.options.tolerance));
    UnitOutcome {
        summary: UnitSummary::of(&req.unit, &cal, checked, notes, holdout, ctx.spec.as_ref()),
        calibration: Some(cal),
    }
}
