//! How well a calibration does on readings it did not see (docs/method.md 8.2): the hold-out
//! error on another recording (or other rows of the same one) and the unit check of corrected
//! readings, in one place for the CLI (`calibrate --holdout`, `apply`) and Python.
//!
//! * [`holdout_error`]: the RMS over the recording's static windows of |c|/g' − 1, where
//!   c = M⁻¹(a − b) is a window's mean reading corrected by the calibration and g' the
//!   calibration's local gravity in the readings' unit. The static windows are the kept segments
//!   of the detector (docs/method.md 8, [`mod@crate::recording::detect`]) on that recording.
//! * [`StaticNorms`]: the same figure from a stream of corrected readings (no time stamps
//!   needed): the quietest blocks of [`BLOCK`] samples stand for the static windows, and a median
//!   norm far from g' (more than [`crate::method::observe::UNIT_MISMATCH_LIMIT`]) is the unit
//!   mix-up `calibrate` refuses too (readings in g against a calibration in m/s²).
//!
//! Entry points: [`holdout_error`], [`HoldoutScore`], [`StaticNorms`].

use crate::error::{Error, Result};
use crate::method::observe::{STANDARD_GRAVITY_MPS2, UNIT_MISMATCH_LIMIT};
use crate::recording::chain::{Intervals, segmentations};
use crate::recording::detect::{Progress, SegmentStatus};
use crate::recording::source::RecordingSource;
use crate::recording::table::SensorKind;
use accalib_model::TriadModel;

/// The hold-out error of a calibration on one recording.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HoldoutScore {
    /// The recording scored (its path, or a description).
    pub recording: String,
    /// The accelerometer scored (the triad's name).
    pub sensor: String,
    /// The static windows scored.
    pub windows: usize,
    /// RMS over the windows of |c|/g' − 1 (dimensionless, in units of g').
    pub rms: f64,
    /// The largest |(|c|/g' − 1)| over the windows.
    pub worst: f64,
    /// Each window: start and end (s, the recording's own time base) and |c|/g' − 1.
    pub residuals: Vec<(f64, f64, f64)>,
}

impl HoldoutScore {
    /// The score in words, one line (through [`crate::io::number`]: the RMS to the nearest,
    /// the worst window rounded up).
    pub fn describe(&self) -> String {
        use crate::io::number::{Notation, Rounding, format};
        format!(
            "hold-out on {}: {} static windows, RMS |c|/g' - 1 = {} g', worst {} g' (c = M⁻¹(a − b) of each window's mean)",
            self.recording,
            self.windows,
            format(self.rms, Notation::Compact, 3, Rounding::Nearest),
            format(self.worst, Notation::Compact, 3, Rounding::Up)
        )
    }
}

/// The hold-out error of the calibration `model` (g' = `g` in the readings' unit) on the
/// accelerometer `sensor` (None: the first) of `source`: its static windows are found by the
/// detector (`intervals`: detected with options, or annotated), each window's mean corrected.
pub fn holdout_error(
    source: &RecordingSource<'_>,
    label: &str,
    sensor: Option<&str>,
    model: &TriadModel<f64>,
    g: f64,
    intervals: &Intervals,
    progress: &mut dyn FnMut(Progress),
) -> Result<HoldoutScore> {
    if !(g.is_finite() && g > 0.0) {
        return Err(Error::InvalidOption {
            option: "g".into(),
            reason: format!("g' must be a positive number, got {g}"),
        });
    }
    let (triads, segs) = segmentations(source, intervals, progress)?;
    let k = triads
        .iter()
        .position(|t| {
            t.kind == SensorKind::Accelerometer && sensor.is_none_or(|name| t.name == name)
        })
        .ok_or_else(|| Error::InvalidOption {
            option: "sensor".into(),
            reason: format!(
                "the hold-out recording `{label}` has no accelerometer{}",
                sensor.map_or(String::new(), |s| format!(
                    " `{}`",
                    crate::io::columns::quote(s)
                ))
            ),
        })?;
    let seg = &segs[k];
    let mut residuals = Vec::new();
    for s in &seg.segments {
        if s.status != SegmentStatus::Kept {
            continue;
        }
        let c = model.correct(s.mean);
        let norm = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        residuals.push((s.start_s, s.end_s, norm / g - 1.0));
    }
    if residuals.is_empty() {
        return Err(Error::Empty {
            what: format!("the static windows of the hold-out recording `{label}`"),
            hint: format!(
                "no static window was found to score the calibration on; the detector saw: {}",
                seg.summary()
            ),
        });
    }
    let n = residuals.len() as f64;
    let rms = (residuals.iter().map(|r| r.2 * r.2).sum::<f64>() / n).sqrt();
    let worst = residuals.iter().map(|r| r.2.abs()).fold(0.0, f64::max);
    Ok(HoldoutScore {
        recording: label.to_string(),
        sensor: triads[k].name.clone(),
        windows: residuals.len(),
        rms,
        worst,
        residuals,
    })
}

/// Samples per block of [`StaticNorms`].
pub const BLOCK: usize = 32;

/// The fraction of the quietest blocks taken as static.
const STATIC_FRACTION: f64 = 0.2;

/// A block is static when its spread is at most this fraction of its mean's norm.
const STATIC_SPREAD: f32 = 0.05;

/// The fewest static blocks for a verdict.
const MIN_STATIC_BLOCKS: usize = 3;

/// The norms of corrected readings over their quietest blocks, gathered one reading at a time
/// (for `apply`, which streams rows without time stamps): the check that the readings are in
/// the calibration's unit, and their hold-out figure.
#[derive(Debug, Clone)]
pub struct StaticNorms {
    g: f64,
    n: usize,
    sum: [f64; 3],
    sum2: [f64; 3],
    /// (|mean|, spread) of each closed block.
    blocks: Vec<(f32, f32)>,
}

impl StaticNorms {
    /// Norms against g' = `g` (the calibration's, in the readings' unit).
    pub fn new(g: f64) -> StaticNorms {
        StaticNorms {
            g,
            n: 0,
            sum: [0.0; 3],
            sum2: [0.0; 3],
            blocks: Vec::new(),
        }
    }

    /// Add one corrected reading.
    pub fn push(&mut self, c: [f64; 3]) {
        for k in 0..3 {
            self.sum[k] += c[k];
            self.sum2[k] += c[k] * c[k];
        }
        self.n += 1;
        if self.n == BLOCK {
            self.close();
        }
    }

    fn close(&mut self) {
        if self.n == 0 {
            return;
        }
        let n = self.n as f64;
        let mean = self.sum.map(|s| s / n);
        let var: f64 = (0..3)
            .map(|k| (self.sum2[k] / n - mean[k] * mean[k]).max(0.0))
            .sum::<f64>()
            / 3.0;
        let norm = (mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]).sqrt();
        self.blocks.push((norm as f32, var.sqrt() as f32));
        self.n = 0;
        self.sum = [0.0; 3];
        self.sum2 = [0.0; 3];
    }

    /// The median of |c|/g' over the quietest blocks (None with fewer readings than one block:
    /// too few to tell static readings from a few arbitrary ones).
    pub fn median_ratio(&mut self) -> Option<f64> {
        if self.blocks.is_empty() {
            return None;
        }
        if self.n >= BLOCK / 2 {
            self.close();
        }
        // Static blocks: among the quietest, those whose spread is small against their norm
        // (readings at rest, in whatever unit); arbitrary readings (motion, noise) give none,
        // and then there is no verdict.
        let mut spreads: Vec<f32> = self.blocks.iter().map(|b| b.1).collect();
        spreads.sort_by(|a, b| a.total_cmp(b));
        let q = spreads[((spreads.len() as f64 * STATIC_FRACTION) as usize).min(spreads.len() - 1)];
        let limit = 2.0 * q;
        let mut norms: Vec<f64> = self
            .blocks
            .iter()
            .filter(|b| b.1 <= limit && b.1 <= STATIC_SPREAD * b.0)
            .map(|b| b.0 as f64 / self.g)
            .collect();
        if norms.len() < MIN_STATIC_BLOCKS {
            return None;
        }
        norms.sort_by(|a, b| a.total_cmp(b));
        Some(norms[norms.len() / 2])
    }

    /// Refuse readings whose corrected static norm is far from g': they are not in the unit the
    /// calibration was made in.
    pub fn check(&mut self) -> Result<()> {
        let Some(r) = self.median_ratio() else {
            return Ok(());
        };
        if (r - 1.0).abs() <= UNIT_MISMATCH_LIMIT {
            return Ok(());
        }
        Err(Error::UnitMismatch {
            median_norm: r * self.g,
            ratio: r,
            g: self.g,
            hint: apply_unit_hint(r, self.g),
        })
    }
}

/// What a corrected norm of `ratio` × g' says about the units (the calibration's g' is `g`).
fn apply_unit_hint(ratio: f64, g: f64) -> String {
    let guesses: [(f64, &str); 5] = [
        (
            1.0 / STANDARD_GRAVITY_MPS2,
            "these are the corrected static readings: the readings look like they are in g while the calibration was made in m/s²",
        ),
        (
            STANDARD_GRAVITY_MPS2,
            "these are the corrected static readings: the readings look like they are in m/s² while the calibration was made in g",
        ),
        (
            1000.0 / STANDARD_GRAVITY_MPS2,
            "these are the corrected static readings: the readings look like they are in mg while the calibration was made in m/s²",
        ),
        (
            1000.0,
            "these are the corrected static readings: the readings look like they are in mg while the calibration was made in g",
        ),
        (
            1e-3,
            "these are the corrected static readings: the readings look like they are in g while the calibration was made in mg",
        ),
    ];
    let what = guesses
        .iter()
        .find(|(r, _)| (ratio / r - 1.0).abs() < 0.25)
        .map_or(
            "these are the corrected static readings: the readings are not in the unit the calibration was made in (or not from this sensor)",
            |(_, t)| t,
        );
    format!(
        "{what} (its g' is {g}); give apply readings in the calibration's unit, or calibrate again in this one"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corrected_norms_in_another_unit_are_refused() {
        let mut ok = StaticNorms::new(STANDARD_GRAVITY_MPS2);
        let mut bad = StaticNorms::new(STANDARD_GRAVITY_MPS2);
        for i in 0..1000 {
            let w = (i as f64 * 0.37).sin() * 1e-3;
            ok.push([9.80665 + w, w, -w]);
            bad.push([1.029 + w, w, 0.0]);
        }
        ok.check().unwrap();
        // Arbitrary readings (no block at rest) give no verdict.
        let mut noise = StaticNorms::new(STANDARD_GRAVITY_MPS2);
        for i in 0..1000 {
            let x = (i as f64 * 1.37).sin() * 9.8;
            noise.push([x, -x * 0.5, (i as f64 * 0.91).cos() * 9.8]);
        }
        assert_eq!(noise.median_ratio(), None);
        noise.check().unwrap();
        let e = bad.check().unwrap_err().to_string();
        assert!(
            e.contains("in g while the calibration was made in m/s²"),
            "{e}"
        );
        assert!(StaticNorms::new(1.0).check().is_ok());
    }

    #[test]
    fn the_worst_window_prints_rounded_up_and_the_rms_to_the_nearest() {
        let score = HoldoutScore {
            recording: "c.csv".into(),
            sensor: "accel".into(),
            windows: 6,
            rms: 1.23449e-3,
            worst: 2.00001e-3,
            residuals: Vec::new(),
        };
        let text = score.describe();
        assert!(text.contains("RMS |c|/g' - 1 = 1.234e-3 g'"), "{text}");
        assert!(text.contains("worst 2.001e-3 g'"), "{text}");
        assert!(
            text.starts_with("hold-out on c.csv: 6 static windows"),
            "{text}"
        );
    }
}
