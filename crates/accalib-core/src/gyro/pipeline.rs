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
//! [`ImuCalibration`], [`gyro_unit_from_rotations`] (the gyro's unit told by the annotated
//! rotations when none is given).

use crate::error::{Error, Result};
use crate::gyro::calibrate::calibrate_gyro;
use crate::gyro::input::{
    AccelReference, DEFAULT_ROTATION_ANGLE_DEG, GyroRecording, GyroUnit, KnownRotation,
    StaticInterval,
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
    /// Tell the gyro's unit (rad/s or deg/s) from the annotated rotations instead of taking
    /// `gyro.unit` ([`gyro_unit_from_rotations`]); default false.
    #[serde(default)]
    pub unit_from_rotations: bool,
}

setters!(ImuOptions {
    gyro: GyroOptions,
    rotation_angle_deg: f64,
    rows: Option<RowRange>,
    unit_from_rotations: bool
});

impl Default for ImuOptions {
    fn default() -> Self {
        ImuOptions {
            gyro: GyroOptions::default(),
            rotation_angle_deg: DEFAULT_ROTATION_ANGLE_DEG,
            rows: None,
            unit_from_rotations: false,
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
    let reference = AccelReference::from_calibration(&accel.calibration);
    calibrate_gyro(
        &samples.recording(),
        &reference,
        &statics,
        &rotations,
        &options.gyro,
    )
    .map_err(|e| match e {
        // A fit that fails on data a gyro cannot give says why, in the data's words.
        Error::Diverged { .. } | Error::NotIdentifiable { .. } => {
            diagnose_gyro_failure(samples, &reference, &statics, &rotations, &options.gyro)
                .unwrap_or(e)
        }
        other => other,
    })
}

/// The largest spread of a gyro's mean readings at rest between static poses that a real
/// gyro gives (rad/s): its g-sensitivity (at most ~0.1 deg/s per g) and the Earth rate
/// (7.3e-5 rad/s) stay far below.
const REST_SPREAD_LIMIT_RAD_S: f64 = 0.05;

/// The motion residual (degrees, RMS) above which the gyro columns as given do not carry the
/// poses' verticals (a nominal gyro carries them within a few degrees).
const MIXED_COLUMNS_RMS_DEG: f64 = 5.0;

/// How far (degrees) the angle a nominal gyro measures about the vertical may be from an
/// annotated rotation's stated angle, at least; 10 % of the angle when larger.
const ROTATION_ANGLE_SLACK_DEG: f64 = 15.0;

/// Why the gyro fit failed, when the data show it without the fit (docs/method.md 10.11):
/// readings at rest that change with the pose (not a gyro's columns, or another sensor's), the
/// gyro's columns in another order or sign than the accelerometer's (the motions between the
/// poses fit a signed permutation of them far better than the columns as given), or an
/// annotated rotation whose stated angle is not the one the gyro measures about the vertical.
/// `None` when none of these is plain: the fit's own error stands.
fn diagnose_gyro_failure(
    samples: &ImuSamples,
    accel: &AccelReference,
    statics: &[StaticInterval],
    rotations: &[KnownRotation],
    options: &GyroOptions,
) -> Option<Error> {
    let rec = samples.recording();
    let s = options.unit.per_rad_s();
    let unit = options.unit.as_str();
    // Mean raw gyro reading of each static interval.
    let rests = rest_means(&rec, statics);
    if rests.len() >= 2 {
        let mut worst = (0.0, 0, 0, 0);
        for i in 0..3 {
            let (lo, hi) = rests.iter().enumerate().fold((0, 0), |(lo, hi), (k, r)| {
                (
                    if r.1[i] < rests[lo].1[i] { k } else { lo },
                    if r.1[i] > rests[hi].1[i] { k } else { hi },
                )
            });
            let spread = (rests[hi].1[i] - rests[lo].1[i]) / s;
            if spread > worst.0 {
                worst = (spread, i, lo, hi);
            }
        }
        let (spread, axis, lo, hi) = worst;
        if spread > REST_SPREAD_LIMIT_RAD_S {
            return Some(Error::InvalidOption {
                option: "gyro columns".into(),
                reason: format!(
                    "the gyro's mean reading at rest differs between static poses by {} rad/s ({} deg/s) on axis {} (the intervals starting at {:.2} s and {:.2} s), read as {unit}; a gyro at rest reads the same bias in every pose (its g-sensitivity and the Earth rate change it by far less than {REST_SPREAD_LIMIT_RAD_S} rad/s), so these columns are not a gyro's in that unit: check --gyro-columns (are they the accelerometer's?) and the gyro unit",
                    crate::io::number::format(
                        spread,
                        crate::io::number::Notation::Compact,
                        3,
                        crate::io::number::Rounding::Nearest
                    ),
                    crate::io::number::format(
                        spread.to_degrees(),
                        crate::io::number::Notation::Compact,
                        3,
                        crate::io::number::Rounding::Nearest
                    ),
                    axis + 1,
                    rests[lo].0,
                    rests[hi].0
                ),
            });
        }
    }
    // The motions between poses with a nominal gyro whose columns are a signed permutation of
    // the ones given: the columns as given should fit as well as any.
    let bias = mean_bias(&rests);
    let rms_of = |p: &[[f64; 3]; 3]| -> Option<f64> {
        let m: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| s * p[i][j]));
        let model = crate::gyro::GyroModel::new(bias, m, None).ok()?;
        let checks =
            crate::gyro::evaluate_motions(&rec, accel, &model, statics, options.latitude_deg)
                .ok()?;
        (!checks.is_empty()).then(|| {
            (checks.iter().map(|c| c.residual_deg.powi(2)).sum::<f64>() / checks.len() as f64)
                .sqrt()
        })
    };
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    if let Some(given) = rms_of(&identity) {
        let perms = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ];
        let mut best: Option<(f64, [[f64; 3]; 3])> = None;
        for perm in perms {
            for signs in 0..8u32 {
                let mut p = [[0.0; 3]; 3];
                for (axis, &col) in perm.iter().enumerate() {
                    // Raw column `col` reads axis `axis`.
                    p[col][axis] = if signs & (1 << axis) == 0 { 1.0 } else { -1.0 };
                }
                if p == identity {
                    continue;
                }
                if let Some(r) = rms_of(&p)
                    && best.is_none_or(|(b, _)| r < b)
                {
                    best = Some((r, p));
                }
            }
        }
        if let Some((r, p)) = best
            && given > MIXED_COLUMNS_RMS_DEG
            && r * 3.0 < given
        {
            let order: Vec<String> = (0..3)
                .map(|axis| {
                    let col = (0..3).find(|&c| p[c][axis] != 0.0).unwrap_or(axis);
                    format!("{}{}", if p[col][axis] < 0.0 { "-" } else { "" }, col + 1)
                })
                .collect();
            return Some(Error::InvalidOption {
                option: "gyro columns".into(),
                reason: format!(
                    "the gyro columns are mixed up: with the columns as given, a nominal gyro carries each pose's vertical to the next within {given:.1}° RMS, but taking them in the order {} (a minus sign: that column reversed) it does within {r:.1}°; give the gyro columns in the accelerometer's axis order and sign (--gyro-columns)",
                    order.join(", ")
                ),
            });
        }
    }
    // Each annotated rotation's angle about the vertical, with a nominal gyro.
    for RotationAngle {
        index: k,
        stated,
        measured,
        symbol: what,
        slack,
    } in rotation_angles(&rec, accel, rotations, bias, s)
    {
        let rot = &rotations[k];
        if (measured - stated).abs() > slack {
            // A ratio of 180/π either way is the unit, not the angle.
            let ratio = (measured / stated).abs();
            let deg = 180.0 / std::f64::consts::PI;
            let hint = if (ratio / deg - 1.0).abs() < 0.1 {
                format!(
                    "; the ratio is 180/π: the readings look like deg/s read as {unit} (give the gyro unit deg/s)"
                )
            } else if (ratio * deg - 1.0).abs() < 0.1 {
                format!(
                    "; the ratio is π/180: the readings look like rad/s read as {unit} (give the gyro unit rad/s)"
                )
            } else {
                String::new()
            };
            return Some(Error::InvalidOption {
                option: "rotation angle".into(),
                reason: format!(
                    "{} is stated as {stated}{what} about the vertical (right-handed about up), but the gyro at its nominal scale measures {measured:.1}{what} there{hint}; give the angle the block was turned by (--rotation-angle for the section list's x_rot, y_rot, z_rot, or the entry's own angle_deg / rate_deg_s)",
                    rot.name(k + 1)
                ),
            });
        }
    }
    None
}

/// The mean raw gyro reading of each static interval, with the interval's start (s).
fn rest_means(rec: &GyroRecording<'_>, statics: &[StaticInterval]) -> Vec<(f64, [f64; 3])> {
    use crate::gyro::input::span;
    statics
        .iter()
        .enumerate()
        .filter_map(|(k, st)| {
            let sp = span(rec.times, st.start_s, st.end_s, "static interval", k + 1).ok()?;
            let n = (sp.last - sp.first + 1) as f64;
            let mut m = [0.0; 3];
            for r in &rec.gyro[sp.first..=sp.last] {
                for i in 0..3 {
                    m[i] += r[i] / n;
                }
            }
            Some((st.start_s, m))
        })
        .collect()
}

/// The mean of the rest readings (zero without any).
fn mean_bias(rests: &[(f64, [f64; 3])]) -> [f64; 3] {
    if rests.is_empty() {
        [0.0; 3]
    } else {
        std::array::from_fn(|i| rests.iter().map(|r| r.1[i]).sum::<f64>() / rests.len() as f64)
    }
}

/// One annotated rotation as a nominal gyro measures it about the vertical.
struct RotationAngle {
    /// Its index among the rotations.
    index: usize,
    /// The stated angle (degrees), or rate (°/s) for a turntable.
    stated: f64,
    /// The measured angle (degrees), or mean rate (°/s).
    measured: f64,
    /// `°` or `°/s`.
    symbol: &'static str,
    /// How far the measured value may be from the stated one for a gyro in the unit assumed.
    slack: f64,
}

/// Each annotated rotation's angle (a turntable's: mean rate) about the vertical as the gyro
/// measures it with `per_rad_s` raw units per rad/s and `bias` removed, the vertical being the
/// calibrated accelerometer's mean direction over the rotation. Rotations outside the samples
/// or without a vertical are left out.
fn rotation_angles(
    rec: &GyroRecording<'_>,
    accel: &AccelReference,
    rotations: &[KnownRotation],
    bias: [f64; 3],
    per_rad_s: f64,
) -> Vec<RotationAngle> {
    use crate::gyro::input::{RotationKind, span};
    let s = per_rad_s;
    let mut out = Vec::new();
    for (k, rot) in rotations.iter().enumerate() {
        let Ok(sp) = span(rec.times, rot.start_s, rot.end_s, "rotation", k + 1) else {
            continue;
        };
        let mut up = nalgebra::Vector3::zeros();
        for a in &rec.accel[sp.first..=sp.last] {
            up += nalgebra::Vector3::from(accel.model.correct(*a));
        }
        let Some(up) = up.try_normalize(0.0) else {
            continue;
        };
        let rate = |i: usize| -> f64 {
            let r = rec.gyro[i];
            (0..3).map(|j| (r[j] - bias[j]) / s * up[j]).sum()
        };
        let angle: f64 = (sp.first..sp.last)
            .map(|i| 0.5 * (rate(i) + rate(i + 1)) * (rec.times[i + 1] - rec.times[i]))
            .sum();
        let duration = rec.times[sp.last] - rec.times[sp.first];
        let (stated, measured, symbol) = match rot.kind {
            RotationKind::Angle { rad } => (rad.to_degrees(), angle.to_degrees(), "°"),
            RotationKind::Rate { rad_per_s } => (
                rad_per_s.to_degrees(),
                (angle / duration.max(f64::MIN_POSITIVE)).to_degrees(),
                "°/s",
            ),
        };
        let slack = match rot.kind {
            RotationKind::Angle { .. } => ROTATION_ANGLE_SLACK_DEG.max(0.1 * stated.abs()),
            RotationKind::Rate { .. } => {
                (ROTATION_ANGLE_SLACK_DEG / duration.max(1.0)).max(0.1 * stated.abs())
            }
        };
        out.push(RotationAngle {
            index: k,
            stated,
            measured,
            symbol,
            slack,
        });
    }
    out
}

/// The gyro's unit told by the annotated rotations (docs/method.md 10.11), when none was given:
/// each rotation's angle about the vertical is measured with the readings taken as rad/s (the
/// bias the mean at rest); a gyro in rad/s measures the stated angles, one in deg/s 180/π times
/// them. Every rotation must agree on one of the two, else the unit has to be given. Returns
/// the unit and a note for the report saying what was inferred and how to override it.
pub fn gyro_unit_from_rotations(
    samples: &ImuSamples,
    accel: &RecordingCalibration,
    rotations: &[Interval],
    angle_deg: f64,
) -> Result<(GyroUnit, String)> {
    let give = "give the gyro unit (--gyro-unit rad/s|deg/s, or --gyro-raw-scale S for counts; Python: gyro_unit=)";
    let known = known_rotations(samples, rotations, angle_deg)?;
    let statics = StaticInterval::from_segments(accel.matched.segmentation.segments.iter());
    let reference = AccelReference::from_calibration(&accel.calibration);
    let rec = samples.recording();
    let bias = mean_bias(&rest_means(&rec, &statics));
    let angles = rotation_angles(&rec, &reference, &known, bias, 1.0);
    if angles.is_empty() {
        return Err(Error::InvalidOption {
            option: "gyro unit".into(),
            reason: format!(
                "the gyro unit is not given and there is no annotated rotation (a section list's x_rot, y_rot, z_rot) to tell it from; {give}"
            ),
        });
    }
    let deg = 180.0 / std::f64::consts::PI;
    let fits = |factor: f64| {
        angles
            .iter()
            .all(|a| (a.measured / factor - a.stated).abs() <= a.slack)
    };
    let describe = |a: &RotationAngle, factor: f64| {
        format!(
            "{} stated as {}{}, measured {:.1}{}",
            known[a.index].name(a.index + 1),
            a.stated,
            a.symbol,
            a.measured / factor,
            a.symbol
        )
    };
    let (unit, factor) = match (fits(1.0), fits(deg)) {
        (true, false) => (GyroUnit::RadPerSecond, 1.0),
        (false, true) => (GyroUnit::DegPerSecond, deg),
        _ => {
            let seen: Vec<String> = angles.iter().map(|a| describe(a, 1.0)).collect();
            return Err(Error::InvalidOption {
                option: "gyro unit".into(),
                reason: format!(
                    "the gyro unit is not given and the annotated rotations do not tell it: with the readings taken as rad/s, {} (neither the stated angles nor 180/π times them); {give}",
                    seen.join("; ")
                ),
            });
        }
    };
    Ok((
        unit,
        format!(
            "the gyro unit was not given: {} inferred from the {} annotated rotation(s) ({}); give the gyro unit to use another",
            unit.as_str(),
            angles.len(),
            angles
                .iter()
                .map(|a| describe(a, factor))
                .collect::<Vec<_>>()
                .join("; ")
        ),
    ))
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
    let mut options = options.clone();
    if options.unit_from_rotations {
        let (unit, note) =
            gyro_unit_from_rotations(samples, &accel, rotations, options.rotation_angle_deg)?;
        options.gyro.unit = unit;
        options.unit_from_rotations = false;
        accel.matched.notes.push(note);
    }
    let gyro = gyro_from_recording(samples, &accel, rotations, &options)?;
    accel.calibration.gyro = Some(gyro);
    Ok(ImuCalibration {
        accel,
        rows: (samples.first_row, samples.first_row + samples.times.len()),
        total_rows: samples.total_rows,
    })
}
