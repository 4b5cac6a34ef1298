//! The gyro stage in the recording pipeline (docs/method.md 10.11): one call that reads the
//! accelerometer and gyro triads of a recording (optionally a range of its rows), calibrates the
//! accelerometer by the recording chain, takes the detector's (or the annotation's) static
//! intervals and the annotated rotations (imucal's `x_rot`, `y_rot`, `z_rot`, by default −360°
//! each), and calibrates the gyro in the accelerometer's frame ([`calibrate_gyro`]). The CLI and
//! the Python package both call [`calibrate_imu`]; [`gyro_from_recording`] is the gyro half on
//! samples already read.
//!
//! This module sits above both [`crate::recording`] and [`crate::pipeline`] (neither imports
//! it), so the accelerometer's [`Calibration`] turns into an [`AccelReference`] here.
//!
//! Entry points: [`ImuOptions`], [`RowRange`], [`RowBound`], [`ImuSamples`],
//! [`read_imu_samples`], [`gyro_from_recording`], [`calibrate_imu`], [`calibrate_imu_samples`],
//! [`ImuCalibration`].

use crate::error::{Error, Result};
use crate::gyro::calibrate::calibrate_gyro;
use crate::gyro::input::{
    AccelReference, DEFAULT_ROTATION_ANGLE_DEG, GyroRecording, KnownRotation, StaticInterval,
};
use crate::gyro::options::GyroOptions;
use crate::gyro::result::GyroCalibration;
use crate::method::plan::PlanChoice;
use crate::pipeline::{CalibrateRequest, Calibration};
use crate::recording::annotations::{Bound, Interval, KnownMotion};
use crate::recording::chain::{Intervals, RecordingCalibration, calibrate_sensors};
use crate::recording::detect::Progress;
use crate::recording::source::{RecordingSource, for_each_record, inspect};
use crate::recording::table::SensorKind;
use crate::recording::units::RawUnits;
use serde::{Deserialize, Serialize};

impl AccelReference {
    /// The reference of an accelerometer calibration; with guaranteed intervals, the direction
    /// error of a pose is bounded by √3·max(scale, skew/2 half-widths) + max(bias half-width)/g'
    /// + 2δ̄ (docs/method.md 10.7).
    pub fn from_calibration(cal: &Calibration) -> AccelReference {
        let direction_error = cal.guaranteed.as_ref().map(|g| {
            let mut a = 0.0f64;
            for v in g.scale_error.iter().flatten() {
                a = a.max(*v);
            }
            for v in g.skew_rad.iter().flatten() {
                a = a.max(0.5 * v);
            }
            let b = g.bias.iter().flatten().fold(0.0f64, |m, v| m.max(*v)) / cal.g;
            let noise = cal.budget.as_ref().map_or(0.0, |bud| {
                bud.noise.value.iter().fold(0.0f64, |m, v| m.max(*v))
            });
            3f64.sqrt() * a + b + 2.0 * noise
        });
        AccelReference {
            model: cal.model,
            g: cal.g,
            direction_error,
        }
    }
}

pub use crate::recording::rows::{RowBound, RowRange};

/// Options of the gyro stage in the recording pipeline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct ImuOptions {
    /// The gyro stage's options (the gyro unit or nominal raw scale, the latitude, ...).
    pub gyro: GyroOptions,
    /// The expected angle (degrees, right-handed about up) of every annotated rotation
    /// (imucal's `x_rot`, `y_rot`, `z_rot`); default −360°, as imucal assumes.
    pub rotation_angle_deg: f64,
    /// The rows of the recording to use (both sensors); default all.
    pub rows: Option<RowRange>,
}

setters!(ImuOptions {
    gyro: GyroOptions,
    rotation_angle_deg: f64,
    rows: Option<RowRange>
});

impl Default for ImuOptions {
    fn default() -> Self {
        ImuOptions {
            gyro: GyroOptions::default(),
            rotation_angle_deg: DEFAULT_ROTATION_ANGLE_DEG,
            rows: None,
        }
    }
}

impl ImuOptions {
    /// The options for a gyro unit, the rest at their defaults.
    pub fn new(gyro: GyroOptions) -> ImuOptions {
        ImuOptions {
            gyro,
            ..ImuOptions::default()
        }
    }

    /// Check the options: the gyro options, and a finite nonzero rotation angle.
    pub fn validate(&self) -> Result<()> {
        self.gyro.validate()?;
        let a = self.rotation_angle_deg;
        if !(a.is_finite() && a != 0.0) {
            return Err(Error::InvalidOption {
                option: "rotation angle".into(),
                reason: format!(
                    "the expected angle of an annotated rotation must be a nonzero number of degrees (imucal's is -360), got {a}"
                ),
            });
        }
        Ok(())
    }
}

/// The accelerometer and gyro samples of a recording (the rows asked for), in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuSamples {
    /// Sample times (s).
    pub times: Vec<f64>,
    /// Raw accelerometer readings (the first accelerometer triad).
    pub accel: Vec<[f64; 3]>,
    /// Raw gyro readings.
    pub gyro: Vec<[f64; 3]>,
    /// The recording's row number of the first sample kept.
    pub first_row: usize,
    /// The recording's rows in all.
    pub total_rows: usize,
}

impl ImuSamples {
    /// Samples from arrays of one recording: its times (s, increasing), accelerometer and gyro
    /// readings, one row each, cut to `rows` (all when `None`).
    pub fn from_arrays(
        times: &[f64],
        accel: &[[f64; 3]],
        gyro: &[[f64; 3]],
        rows: Option<&RowRange>,
    ) -> Result<ImuSamples> {
        let total = times.len();
        for (what, n) in [
            ("accelerometer readings", accel.len()),
            ("gyro readings", gyro.len()),
        ] {
            if n != total {
                return Err(Error::CountMismatch {
                    what: format!("number of {what}"),
                    expected: total,
                    found: n,
                    hint: "give one accelerometer and one gyro reading per time stamp".into(),
                });
            }
        }
        let (a, b) = match rows {
            Some(r) => r.resolve(total)?,
            None if total == 0 => {
                return Err(Error::InvalidOption {
                    option: "recording".into(),
                    reason: "the recording has no rows".into(),
                });
            }
            None => (0, total),
        };
        Ok(ImuSamples {
            times: times[a..b].to_vec(),
            accel: accel[a..b].to_vec(),
            gyro: gyro[a..b].to_vec(),
            first_row: a,
            total_rows: total,
        })
    }

    /// The samples as the gyro stage takes them.
    pub fn recording(&self) -> GyroRecording<'_> {
        GyroRecording {
            times: &self.times,
            accel: &self.accel,
            gyro: &self.gyro,
        }
    }

    /// The accelerometer samples as a source for the recording chain.
    pub fn accel_source(&self) -> RecordingSource<'_> {
        RecordingSource::Memory {
            readings: &self.accel,
            times: Some(&self.times),
            rate_hz: None,
        }
    }
}

/// Read the first accelerometer triad and the gyro triad of a recording, in one pass (with a
/// percentage row bound every row is read and the range cut at the end). Errors when the source has no gyro
/// triad (name its columns), or more than one accelerometer (the gyro is calibrated against
/// one).
pub fn read_imu_samples(
    source: &RecordingSource<'_>,
    rows: Option<&RowRange>,
) -> Result<ImuSamples> {
    let triads = inspect(source)?.triads;
    let accels = triads
        .iter()
        .filter(|t| t.kind == SensorKind::Accelerometer)
        .count();
    let Some(gi) = triads.iter().position(|t| t.kind == SensorKind::Gyro) else {
        return Err(Error::InvalidOption {
            option: "gyro columns".into(),
            reason: "the recording has no gyro triad to calibrate; name its three columns (--gyro-columns gx,gy,gz with the accelerometer's --accel-columns, or --gyro-file FILE for a second file; Python: gyro=...)".into(),
        });
    };
    if accels != 1 {
        return Err(Error::InvalidOption {
            option: "accelerometer columns".into(),
            reason: format!(
                "the gyro is calibrated in the frame of one accelerometer, but the recording names {accels}; give one accelerometer triad with the gyro"
            ),
        });
    }
    let ai = triads
        .iter()
        .position(|t| t.kind == SensorKind::Accelerometer)
        .expect("one accelerometer (checked)");
    // Rows by number are kept as they are read; with a percentage every row is read (one
    // pass) and the range cut once the number of rows is known.
    let by_number = !rows.is_some_and(RowRange::needs_total);
    let (first, end) = match rows {
        Some(r) if by_number => (
            r.start.map_or(0, |b| b.resolve(0)),
            r.end.map_or(usize::MAX, |b| b.resolve(0)),
        ),
        _ => (0, usize::MAX),
    };
    let mut out = ImuSamples {
        times: Vec::new(),
        accel: Vec::new(),
        gyro: Vec::new(),
        first_row: first,
        total_rows: 0,
    };
    let mut row = 0usize;
    let info = for_each_record(source, |t, a| {
        if row >= first && row < end {
            out.times.push(t);
            out.accel.push(a[ai]);
            out.gyro.push(a[gi]);
        }
        row += 1;
        Ok(true)
    })?;
    out.total_rows = info.samples;
    let (first, end) = match rows {
        Some(r) if !by_number => {
            let (a, b) = r.resolve(info.samples)?;
            out.times.truncate(b);
            out.accel.truncate(b);
            out.gyro.truncate(b);
            out.times.drain(..a);
            out.accel.drain(..a);
            out.gyro.drain(..a);
            out.first_row = a;
            (a, b)
        }
        _ => (first, end),
    };
    if out.times.is_empty() {
        return Err(Error::InvalidOption {
            option: "rows".into(),
            reason: format!(
                "the rows {first}..{} hold no row of the recording ({} rows, numbered from 0)",
                if end == usize::MAX {
                    String::new()
                } else {
                    end.to_string()
                },
                info.samples
            ),
        });
    }
    Ok(out)
}

/// The time of row `row` of the samples (numbered in the recording), for an annotated bound.
fn time_of(samples: &ImuSamples, row: usize, what: &str) -> Result<f64> {
    row.checked_sub(samples.first_row)
        .and_then(|i| samples.times.get(i).copied())
        .ok_or_else(|| Error::InvalidOption {
            option: "sections".into(),
            reason: format!(
                "{what}: row {row} is outside the rows used ({}..{} of {} rows); check the section list belongs to this recording, or widen --rows",
                samples.first_row,
                samples.first_row + samples.times.len(),
                samples.total_rows
            ),
        })
}

/// The annotated rotations as the gyro stage takes them: sample bounds (start included, end
/// excluded, imucal's slice) become the times of the first and last sample, each with the
/// angle or turntable rate its entry states ([`KnownMotion`]), else `angle_deg`, about the
/// vertical, and its label.
pub fn known_rotations(
    samples: &ImuSamples,
    rotations: &[Interval],
    angle_deg: f64,
) -> Result<Vec<KnownRotation>> {
    let mut out = Vec::with_capacity(rotations.len());
    for (k, r) in rotations.iter().enumerate() {
        if r.rejected {
            continue;
        }
        let what = match &r.label {
            Some(l) => format!("rotation `{}`", crate::io::columns::quote(l)),
            None => format!("rotation {}", k + 1),
        };
        let start = match r.start {
            Bound::Sample(s) => time_of(samples, s, &what)?,
            Bound::Time(t) => t,
        };
        let end = match r.end {
            Bound::Sample(e) => time_of(samples, e.saturating_sub(1), &what)?,
            Bound::Time(t) => t,
        };
        let mut kr = match r.known {
            None => KnownRotation::angle_deg(start, end, angle_deg),
            Some(KnownMotion::AngleDeg(a)) => KnownRotation::angle_deg(start, end, a),
            Some(KnownMotion::RateDegS(w)) => KnownRotation::rate_deg_s(start, end, w),
        };
        if let Some(l) = &r.label {
            kr = kr.label(l);
        }
        out.push(kr);
    }
    Ok(out)
}

/// The gyro half of the pipeline on samples already read: the static intervals are the kept
/// segments of the accelerometer's matching (detected or annotated), the rotations the
/// annotated ones ([`known_rotations`]), the frame the accelerometer calibration's.
pub fn gyro_from_recording(
    samples: &ImuSamples,
    accel: &RecordingCalibration,
    rotations: &[Interval],
    options: &ImuOptions,
) -> Result<GyroCalibration> {
    options.validate()?;
    let statics = StaticInterval::from_segments(accel.matched.segmentation.segments.iter());
    let rotations = known_rotations(samples, rotations, options.rotation_angle_deg)?;
    calibrate_gyro(
        &samples.recording(),
        &AccelReference::from_calibration(&accel.calibration),
        &statics,
        &rotations,
        &options.gyro,
    )
}

/// Both sensors of one session.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuCalibration {
    /// The accelerometer, by the recording chain (its calibration carries the gyro too, in
    /// [`Calibration::gyro`]).
    pub accel: RecordingCalibration,
    /// The rows used, `start..end` in the recording's numbering.
    pub rows: (usize, usize),
    /// The recording's rows in all.
    pub total_rows: usize,
}

impl ImuCalibration {
    /// The gyro calibration.
    pub fn gyro(&self) -> &GyroCalibration {
        self.accel
            .calibration
            .gyro
            .as_ref()
            .expect("calibrate_imu sets the gyro (invariant)")
    }
}

/// The whole IMU from one recording: read the accelerometer and gyro triads (the rows of
/// `options.rows`), calibrate the accelerometer by the recording chain on those rows
/// ([`calibrate_sensors`]: the static intervals detected or annotated, matched to `plan`),
/// then the gyro ([`gyro_from_recording`]) with the annotation's rotations. The result's
/// calibration carries the gyro in [`Calibration::gyro`].
#[allow(clippy::too_many_arguments)]
pub fn calibrate_imu(
    source: &RecordingSource<'_>,
    intervals: &Intervals,
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
    request: &CalibrateRequest,
    options: &ImuOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<ImuCalibration> {
    options.validate()?;
    let samples = read_imu_samples(source, options.rows.as_ref())?;
    calibrate_imu_samples(
        &samples, intervals, plan, units, g, request, options, progress,
    )
}

/// [`calibrate_imu`] on samples already in memory (read by [`read_imu_samples`], or made by
/// [`ImuSamples::from_arrays`] from arrays, as the Python package does). `options.rows` was
/// applied when the samples were made; annotated intervals count rows of the whole recording.
#[allow(clippy::too_many_arguments)]
pub fn calibrate_imu_samples(
    samples: &ImuSamples,
    intervals: &Intervals,
    plan: &PlanChoice,
    units: RawUnits,
    g: f64,
    request: &CalibrateRequest,
    options: &ImuOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<ImuCalibration> {
    options.validate()?;
    let given = match intervals {
        Intervals::Given(a) => Some(a),
        Intervals::Detect(_) => None,
    };
    let shifted = given.map(|a| Intervals::Given(a.shifted(samples.first_row)));
    if let Some(a) = given {
        // Annotated statics outside the rows kept would be moved onto row 0: refuse them.
        let end = samples.first_row + samples.times.len();
        for i in a.statics.iter().chain(&a.rotations) {
            let what = || {
                i.label.as_ref().map_or_else(
                    || "an annotated interval".to_string(),
                    |l| format!("interval `{}`", crate::io::columns::quote(l)),
                )
            };
            if let Bound::Sample(s) = i.start
                && (s < samples.first_row || s >= end)
            {
                time_of(samples, s, &what())?;
            }
            if let Bound::Sample(e) = i.end
                && e > end
            {
                time_of(samples, e.saturating_sub(1), &what())?;
            }
        }
    }
    let accel_intervals = shifted.as_ref().unwrap_or(intervals);
    let mut sensors = calibrate_sensors(
        &samples.accel_source(),
        accel_intervals,
        plan,
        units,
        g,
        request,
        progress,
    )?;
    let mut accel = sensors.remove(0).result;
    let rotations = given.map_or(&[][..], |a| &a.rotations[..]);
    let gyro = gyro_from_recording(samples, &accel, rotations, options)?;
    accel.calibration.gyro = Some(gyro);
    Ok(ImuCalibration {
        accel,
        rows: (samples.first_row, samples.first_row + samples.times.len()),
        total_rows: samples.total_rows,
    })
}
