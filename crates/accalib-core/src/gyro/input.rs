//! What the gyro stage takes (docs/method.md 10.1–10.5): the samples of one session in memory,
//! the accelerometer calibration that defines the frame, the static intervals and the
//! annotated rotations, and the checks every input passes before any arithmetic.
//!
//! Entry points: [`GyroRecording`], [`AccelReference`], [`StaticInterval`], [`KnownRotation`],
//! [`GyroUnit`].

use crate::error::{Error, Result};
use crate::recording::common::TimeCheck;
use crate::recording::detect::Segment;
use accalib_model::TriadModel;
use serde::{Deserialize, Serialize};

/// The expected angle of an annotated rotation when none is given: −360°, as imucal assumes
/// (a full turn, clockwise seen from above).
pub const DEFAULT_ROTATION_ANGLE_DEG: f64 = -360.0;

/// The samples of one session, in memory: one time (s) per sample, the raw accelerometer and
/// the raw gyro reading of that instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GyroRecording<'a> {
    /// Sample times (s), strictly increasing.
    pub times: &'a [f64],
    /// Raw accelerometer readings, in the unit the accelerometer calibration was made in.
    pub accel: &'a [[f64; 3]],
    /// Raw gyro readings.
    pub gyro: &'a [[f64; 3]],
}

/// The gyro's nominal scale: the unit of its raw readings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum GyroUnit {
    /// Readings in rad/s.
    RadPerSecond,
    /// Readings in deg/s.
    DegPerSecond,
    /// Raw readings (ADC counts) with a nominal scale.
    Raw {
        /// Nominal raw units per rad/s (the datasheet's sensitivity; 4770 for imu_tk's Xsens).
        per_rad_s: f64,
    },
}

impl GyroUnit {
    /// Raw units per rad/s: 1, 180/π or the nominal raw scale.
    pub fn per_rad_s(self) -> f64 {
        match self {
            GyroUnit::RadPerSecond => 1.0,
            GyroUnit::DegPerSecond => 180.0 / std::f64::consts::PI,
            GyroUnit::Raw { per_rad_s } => per_rad_s,
        }
    }

    /// `rad/s`, `deg/s` or `raw`.
    pub fn as_str(self) -> &'static str {
        match self {
            GyroUnit::RadPerSecond => "rad/s",
            GyroUnit::DegPerSecond => "deg/s",
            GyroUnit::Raw { .. } => "raw",
        }
    }

    /// Check a raw scale: finite and positive.
    pub fn validate(self) -> Result<()> {
        let s = self.per_rad_s();
        if !(s.is_finite() && s > 0.0) {
            return Err(Error::InvalidOption {
                option: "gyro raw scale".into(),
                reason: format!(
                    "the nominal scale must be a positive number of raw units per rad/s, got {s}"
                ),
            });
        }
        Ok(())
    }
}

impl std::str::FromStr for GyroUnit {
    type Err = Error;
    /// `rad/s` or `deg/s` (also `rad_s`, `rps`, `deg_s`, `dps`); any case.
    fn from_str(s: &str) -> Result<GyroUnit> {
        match s.trim().to_ascii_lowercase().as_str() {
            "rad/s" | "rad_s" | "rads" | "rps" => Ok(GyroUnit::RadPerSecond),
            "deg/s" | "deg_s" | "dps" => Ok(GyroUnit::DegPerSecond),
            other => Err(Error::InvalidOption {
                option: "gyro unit".into(),
                reason: format!(
                    "unknown gyro unit `{other}`; choose rad/s or deg/s, or give the nominal raw scale (raw units per rad/s) for ADC data"
                ),
            }),
        }
    }
}

/// The accelerometer calibration the gyro is calibrated against: its model defines the frame
/// (Op*, docs/method.md 2.4) and the measured vertical of every pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelReference {
    /// The accelerometer's run-time model (raw readings in, specific force in Op* out).
    pub model: TriadModel<f64>,
    /// g' in the accelerometer's reading unit.
    pub g: f64,
    /// The bound on each component of a pose direction's error (rad) that the accelerometer
    /// calibration guarantees, when it has guaranteed intervals.
    pub direction_error: Option<f64>,
}

impl AccelReference {
    /// A reference from a model and g' (no guaranteed direction error).
    pub fn new(model: TriadModel<f64>, g: f64) -> AccelReference {
        AccelReference {
            model,
            g,
            direction_error: None,
        }
    }
}

/// A static interval of the session (the gyro is at rest relative to the Earth).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticInterval {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
}

impl StaticInterval {
    /// An interval from its start and end times (s).
    pub fn new(start_s: f64, end_s: f64) -> StaticInterval {
        StaticInterval { start_s, end_s }
    }

    /// The kept segments of the accelerometer's detector ([`crate::recording::detect()`]), in
    /// their order.
    pub fn from_segments<'a>(
        segments: impl IntoIterator<Item = &'a Segment>,
    ) -> Vec<StaticInterval> {
        segments
            .into_iter()
            .filter(|s| s.status == crate::recording::detect::SegmentStatus::Kept)
            .map(|s| StaticInterval::new(s.start_s, s.end_s))
            .collect()
    }
}

/// What is known about an annotated rotation (docs/method.md 10.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum RotationKind {
    /// A rotation by a known angle about the vertical (rad, right-handed about up: negative is
    /// clockwise seen from above; imucal's −360° is −2π).
    Angle {
        /// The angle (rad).
        rad: f64,
    },
    /// A turntable turning at a known constant rate about the vertical over the whole
    /// interval (rad/s, right-handed about up).
    Rate {
        /// The rate (rad/s).
        rad_per_s: f64,
    },
}

/// An annotated rotation about the vertical: imucal's `x_rot`, `y_rot`, `z_rot`, or a
/// turntable segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KnownRotation {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// The known angle or rate.
    pub kind: RotationKind,
    /// A name for reports (`x_rot`), if any.
    #[serde(default)]
    pub label: Option<String>,
}

impl KnownRotation {
    /// A rotation by `angle_deg` degrees (imucal's convention, [`DEFAULT_ROTATION_ANGLE_DEG`]
    /// when it gives none) between two times.
    pub fn angle_deg(start_s: f64, end_s: f64, angle_deg: f64) -> KnownRotation {
        KnownRotation {
            start_s,
            end_s,
            kind: RotationKind::Angle {
                rad: angle_deg.to_radians(),
            },
            label: None,
        }
    }

    /// A constant-rate segment (rate in deg/s).
    pub fn rate_deg_s(start_s: f64, end_s: f64, rate_deg_s: f64) -> KnownRotation {
        KnownRotation {
            start_s,
            end_s,
            kind: RotationKind::Rate {
                rad_per_s: rate_deg_s.to_radians(),
            },
            label: None,
        }
    }

    /// The same rotation with a label.
    #[must_use]
    pub fn label(mut self, label: &str) -> KnownRotation {
        self.label = Some(label.to_string());
        self
    }

    pub(crate) fn name(&self, index: usize) -> String {
        match &self.label {
            Some(l) => format!("rotation {index} (`{l}`)"),
            None => format!("rotation {index}"),
        }
    }
}

/// An interval resolved to sample indices, inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Span {
    pub first: usize,
    pub last: usize,
}

/// The inputs, checked: lengths, finite values, strictly increasing times, intervals inside
/// the recording, ordered and disjoint, each with at least two samples.
pub(crate) fn check_recording(rec: &GyroRecording<'_>) -> Result<()> {
    let n = rec.times.len();
    for (what, len) in [
        ("accelerometer samples", rec.accel.len()),
        ("gyro samples", rec.gyro.len()),
    ] {
        if len != n {
            return Err(Error::CountMismatch {
                what: format!("number of {what}"),
                expected: n,
                found: len,
                hint: "give one accelerometer and one gyro reading per time stamp (resample or cut the longer stream)".into(),
            });
        }
    }
    if n < 2 {
        return Err(Error::Empty {
            what: "the gyro recording".into(),
            hint: "it needs at least two samples; record the whole calibration session".into(),
        });
    }
    let mut tc = TimeCheck { last: None };
    for (i, &t) in rec.times.iter().enumerate() {
        if !t.is_finite() {
            return Err(Error::NonFinite {
                what: format!("time of sample {}", i + 1),
                value: t,
            });
        }
        tc.check(t, "the gyro recording", Some(i + 1))?;
        for (what, v) in [("accelerometer", rec.accel[i]), ("gyro", rec.gyro[i])] {
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(Error::NonFinite {
                    what: format!("{what} reading of sample {}", i + 1),
                    value: *x,
                });
            }
        }
    }
    Ok(())
}

/// The sample indices of an interval, checked.
pub(crate) fn span(times: &[f64], start: f64, end: f64, what: &str, number: usize) -> Result<Span> {
    let bad = |message: String| Error::BadPosition {
        position: number,
        message,
    };
    if !(start.is_finite() && end.is_finite() && end > start) {
        return Err(bad(format!(
            "{what} has start {start} s and end {end} s; give finite times with start < end"
        )));
    }
    let first = times.partition_point(|&t| t < start);
    let last = times.partition_point(|&t| t <= end);
    if last < first + 2 {
        return Err(bad(format!(
            "{what} ({start:.3}–{end:.3} s) holds {} sample(s) of the recording ({:.3}–{:.3} s); it needs at least two",
            last.saturating_sub(first),
            times[0],
            times[times.len() - 1]
        )));
    }
    Ok(Span {
        first,
        last: last - 1,
    })
}
