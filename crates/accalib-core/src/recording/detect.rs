//! Static positions in a continuous recording (issue 6): detect the static intervals, match them
//! to the positions of a plan (or take the data's own directions, docs/method.md 3.5), bring raw units
//! (ADC counts, large offsets) into the method's range, and build the observations.
//!
//! Detection works on windows of `window_s` seconds: a window is static when the spread of its
//! readings (RMS over the axes of the per-axis standard deviation) is at most `threshold` times
//! the noise floor. The floor comes from an initial rest (the first `initial_rest_s` seconds, when
//! they are quiet and uniform) or, failing that, from a robust quantile of all window spreads.
//! Runs of static windows, trimmed by `trim_s` at both ends, are the candidate segments; those
//! shorter than `min_dwell_s`, or drifting (a settling sensor), are rejected with the reason.
//! Two streaming passes over the recording; memory does not grow with its length.
//!
//! Entry points: [`SegmentOptions`], [`detect`], [`Segmentation`]; matching and raw units are in
//! [`crate::recording::matching`] and [`crate::recording::units`].

use crate::error::{Error, Result};
use crate::recording::source::{RecordingInfo, RecordingSource, for_each_sample};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Options of the static-interval detector.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SegmentOptions {
    /// Window length (s), default 0.25.
    pub window_s: f64,
    /// A window is static when its spread is at most this many noise floors (default 4).
    pub threshold: f64,
    /// The shortest static interval kept (s), default 2.
    pub min_dwell_s: f64,
    /// Trimmed at least from both ends of each static interval (s), default 0.25; with
    /// `trim_by_data` the settling the data show beyond it is trimmed too.
    pub trim_s: f64,
    /// Trim each static interval further where the data show it still settling: windows whose
    /// mean lies beyond the settled level's scatter, or whose spread is above twice the
    /// interval's own (default true; docs/method.md 4.8).
    #[serde(default = "default_true")]
    pub trim_by_data: bool,
    /// The initial rest used for the noise floor (s), default 2.
    pub initial_rest_s: f64,
    /// The quantile of window spreads used as the floor when there is no initial rest (default 0.1).
    pub floor_quantile: f64,
    /// A kept interval's total spread may be at most this many times the threshold spread
    /// (default 2); beyond, it drifts (still settling) and is rejected.
    pub drift_factor: f64,
}

fn default_true() -> bool {
    true
}

setters!(SegmentOptions {
    window_s: f64,
    threshold: f64,
    min_dwell_s: f64,
    trim_s: f64,
    trim_by_data: bool,
    initial_rest_s: f64,
    floor_quantile: f64,
    drift_factor: f64
});

impl Default for SegmentOptions {
    fn default() -> Self {
        SegmentOptions {
            window_s: 0.25,
            threshold: 4.0,
            min_dwell_s: 2.0,
            trim_s: 0.25,
            trim_by_data: true,
            initial_rest_s: 2.0,
            floor_quantile: 0.1,
            drift_factor: 2.0,
        }
    }
}

impl SegmentOptions {
    /// Check the detector's options: positive window, threshold, dwell, rest and drift factor;
    /// a trim ≥ 0; a floor quantile in (0, 1).
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("window_s", self.window_s),
            ("threshold", self.threshold),
            ("min_dwell_s", self.min_dwell_s),
            ("initial_rest_s", self.initial_rest_s),
            ("drift_factor", self.drift_factor),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidOption {
                    option: name.into(),
                    reason: format!("must be a positive number, got {v}"),
                });
            }
        }
        if !(self.trim_s.is_finite() && self.trim_s >= 0.0) {
            return Err(Error::InvalidOption {
                option: "trim_s".into(),
                reason: format!("must be a number ≥ 0, got {}", self.trim_s),
            });
        }
        if !(self.floor_quantile > 0.0 && self.floor_quantile < 1.0) {
            return Err(Error::InvalidOption {
                option: "floor_quantile".into(),
                reason: format!("must be between 0 and 1, got {}", self.floor_quantile),
            });
        }
        Ok(())
    }
}

/// Whether a candidate segment was kept.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", content = "reason", rename_all = "kebab-case")]
pub enum SegmentStatus {
    /// Kept as a static position.
    Kept,
    /// Rejected, with the reason.
    Rejected(RejectReason),
}

/// Why a candidate static interval was not used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum RejectReason {
    /// Shorter than the minimum dwell after trimming.
    TooShort {
        /// Its duration after trimming (s).
        duration_s: f64,
        /// The minimum dwell (s).
        min_dwell_s: f64,
    },
    /// The readings drift over the interval (a settling sensor).
    Drifting {
        /// The spread over the whole interval (input unit).
        spread: f64,
        /// The allowed multiple of the static threshold.
        factor: f64,
    },
    /// Its direction is far from every position of the plan.
    NoPlanPosition {
        /// The nearest plan position (1-based).
        nearest: usize,
        /// The angle to it (degrees).
        angle_deg: f64,
    },
}

impl RejectReason {
    /// A short name of the reason, for summaries: `too short`, `drifting`,
    /// `matches no plan position`.
    pub fn kind(&self) -> &'static str {
        match self {
            RejectReason::TooShort { .. } => "too short",
            RejectReason::Drifting { .. } => "drifting",
            RejectReason::NoPlanPosition { .. } => "matches no plan position",
        }
    }
}

impl std::fmt::Display for RejectReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RejectReason::TooShort {
                duration_s,
                min_dwell_s,
            } => write!(
                f,
                "too short: {duration_s:.2} s after trimming, the minimum dwell is {min_dwell_s} s"
            ),
            RejectReason::Drifting { spread, factor } => write!(
                f,
                "drifting: spread {spread:.3e} over the interval, more than {factor} × the threshold (still settling?)"
            ),
            RejectReason::NoPlanPosition { nearest, angle_deg } => write!(
                f,
                "matches no plan position: nearest is position {nearest} at {angle_deg:.1}°"
            ),
        }
    }
}

/// Where the detector's noise floor came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FloorSource {
    /// The quiet initial rest of the recording.
    InitialRest,
    /// A robust quantile of all window spreads.
    Quantile,
    /// No detection: the intervals were annotated (`--sections`, `--segments`); the floor is
    /// the median spread of the intervals ([`crate::recording::annotations`]).
    Annotated,
}

impl FloorSource {
    /// `initial rest` or `quantile`.
    pub fn as_str(self) -> &'static str {
        match self {
            FloorSource::InitialRest => "initial rest",
            FloorSource::Quantile => "quantile",
            FloorSource::Annotated => "annotated intervals",
        }
    }
}

impl std::fmt::Display for FloorSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One candidate static interval.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// 1-based candidate number, in time order.
    pub index: usize,
    /// Start time of the kept (trimmed) part (s).
    pub start_s: f64,
    /// End time (s).
    pub end_s: f64,
    /// Samples in the kept part.
    pub samples: usize,
    /// Mean reading (input unit).
    pub mean: [f64; 3],
    /// Standard deviation per axis over the kept part (input unit).
    pub spread: [f64; 3],
    /// Kept or rejected.
    pub status: SegmentStatus,
    /// The plan position it was matched to (1-based), after matching.
    pub position: Option<usize>,
    /// The noise statistics of its mean (batch means of its windows, the quantisation step;
    /// docs/method.md 4.8), gathered in the same pass.
    #[serde(default)]
    pub noise: Option<crate::method::observe::PositionNoise>,
}

/// The detector's output: every candidate and what the detector saw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segmentation {
    /// All candidates, time order.
    pub segments: Vec<Segment>,
    /// The noise floor (window spread, input unit).
    pub noise_floor: f64,
    /// Where the noise floor came from.
    pub floor_source: FloorSource,
    /// The static threshold (window spread, input unit).
    pub threshold: f64,
    /// Number of windows.
    pub windows: usize,
    /// Number of samples.
    pub samples: usize,
    /// Duration (s).
    pub duration_s: f64,
    /// A decimated trace (time s, |reading|) for plots, at most a few thousand points.
    pub norm_trace: Vec<(f64, f64)>,
}

impl Segmentation {
    /// The kept segments.
    pub fn kept(&self) -> impl Iterator<Item = &Segment> {
        self.segments
            .iter()
            .filter(|s| s.status == SegmentStatus::Kept)
    }

    /// A one-line account of what the detector saw.
    pub fn summary(&self) -> String {
        let kept = self.kept().count();
        let mut reasons: Vec<(&str, usize)> = Vec::new();
        for s in &self.segments {
            if let SegmentStatus::Rejected(r) = &s.status {
                let key = r.kind();
                match reasons.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, n)) => *n += 1,
                    None => reasons.push((key, 1)),
                }
            }
        }
        let rejected: Vec<String> = reasons.iter().map(|(k, n)| format!("{n} {k}")).collect();
        format!(
            "{} samples over {:.1} s in {} windows; noise floor {:.3e} ({}), threshold {:.3e}; {} candidate interval(s): {kept} kept{}",
            self.samples,
            self.duration_s,
            self.windows,
            self.noise_floor,
            self.floor_source,
            self.threshold,
            self.segments.len(),
            if rejected.is_empty() {
                String::new()
            } else {
                format!(", rejected: {}", rejected.join(", "))
            }
        )
    }
}

/// Running mean and M2 per axis (Welford), combinable.
#[derive(Debug, Clone, Copy)]
struct Acc {
    n: usize,
    mean: [f64; 3],
    m2: [f64; 3],
    t0: f64,
    t1: f64,
    /// The smallest positive step between consecutive samples of the window (any axis).
    step: f64,
    /// The same per axis (0 when none seen).
    step3: [f64; 3],
    last: [f64; 3],
}

impl Default for Acc {
    fn default() -> Self {
        Acc {
            n: 0,
            mean: [0.0; 3],
            m2: [0.0; 3],
            t0: 0.0,
            t1: 0.0,
            step: f64::INFINITY,
            step3: [0.0; 3],
            last: [0.0; 3],
        }
    }
}

impl Acc {
    fn push(&mut self, t: f64, a: [f64; 3]) {
        if self.n == 0 {
            self.t0 = t;
        } else {
            for k in 0..3 {
                let d = (a[k] - self.last[k]).abs();
                if d > 0.0 && d < self.step {
                    self.step = d;
                }
                if d > 0.0 && (self.step3[k] == 0.0 || d < self.step3[k]) {
                    self.step3[k] = d;
                }
            }
        }
        self.last = a;
        self.t1 = t;
        self.n += 1;
        let n = self.n as f64;
        for k in 0..3 {
            let d = a[k] - self.mean[k];
            self.mean[k] += d / n;
            self.m2[k] += d * (a[k] - self.mean[k]);
        }
    }

    fn merge(&mut self, o: &Acc) {
        if o.n == 0 {
            return;
        }
        if self.n == 0 {
            *self = *o;
            return;
        }
        let (na, nb) = (self.n as f64, o.n as f64);
        let n = na + nb;
        for k in 0..3 {
            let d = o.mean[k] - self.mean[k];
            self.mean[k] += d * nb / n;
            self.m2[k] += o.m2[k] + d * d * na * nb / n;
        }
        self.n += o.n;
        self.t1 = o.t1;
        for k in 0..3 {
            let d = o.step3[k];
            if d > 0.0 && (self.step3[k] == 0.0 || d < self.step3[k]) {
                self.step3[k] = d;
            }
        }
    }

    fn std(&self) -> [f64; 3] {
        if self.n < 2 {
            return [0.0; 3];
        }
        self.m2.map(|m| (m / (self.n - 1) as f64).max(0.0).sqrt())
    }

    fn spread(&self) -> f64 {
        let s = self.std();
        ((s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) / 3.0).sqrt()
    }
}

/// Windows by time, handed to a callback as they close; the callback returns false to stop.
fn windows(
    source: &RecordingSource<'_>,
    window_s: f64,
    progress: &mut dyn FnMut(Progress),
    pass: u8,
    mut f: impl FnMut(&Acc) -> bool,
) -> Result<RecordingInfo> {
    let mut cur = Acc::default();
    let mut stopped = false;
    let mut seen = 0usize;
    let info = for_each_sample(source, |t, a| {
        seen += 1;
        if seen.is_multiple_of(1 << 16) {
            progress(Progress {
                pass,
                samples: seen,
            });
        }
        if cur.n > 0 && t - cur.t0 >= window_s {
            if !f(&cur) {
                stopped = true;
                return Ok(false);
            }
            cur = Acc::default();
        }
        cur.push(t, a);
        Ok(true)
    })?;
    if cur.n > 0 && !stopped {
        f(&cur);
    }
    Ok(info)
}

/// The noise floor from the initial rest's window spreads, when they are quiet and uniform
/// (at least 3 windows, largest at most 3 × smallest).
fn initial_rest_floor(spreads: &[f64], mean: [f64; 3]) -> Option<f64> {
    let tiny = 1e-12 * Vector3::from(mean).norm().max(1e-300);
    let mut s = spreads.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    (s.len() >= 3 && s[s.len() - 1] <= 3.0 * s[0].max(tiny)).then(|| s[s.len() / 2])
}

/// A run of static windows longer than this commits its head-trimmed windows as it goes
/// (keeping the last [`RUN_KEEP`]), so that memory stays bounded on long rests.
const RUN_BUFFER: usize = 4096;

/// The windows a long run keeps buffered for its tail trim.
const RUN_KEEP: usize = 512;

/// How many standard deviations of a settled window mean a window's mean may lie from the
/// settled level before it counts as settling (per axis).
pub const SETTLE_SIGMAS: f64 = 4.0;

/// The numbers of windows to trim at the head and the tail of a run of static windows, by the
/// data (docs/method.md 4.8): the settled level is the median of the windows' means over the
/// middle half of the run, its scatter the robust spread (1.4826 × the median absolute
/// deviation) of those means, never below a window's own standard error; a window at the head
/// (in the first half) or the tail (in the last half) whose mean lies more than
/// [`SETTLE_SIGMAS`] scatters from the settled level on any axis, or whose spread is more than
/// twice the run's median spread (never below the detector's noise floor `floor`), is still
/// settling, and the trim reaches past the last such window connected to the edge (fewer than
/// `SETTLED_WINDOWS` settled windows in a row before it, `settling_from_edge`). At least `min_trim` windows go at
/// each end (`trim_s`); `head_done`: the head of a long run was trimmed already.
fn settled_part(windows: &[Acc], min_trim: usize, head_done: bool, floor: f64) -> (usize, usize) {
    let n = windows.len();
    let head_min = if head_done { 0 } else { min_trim };
    if n <= head_min + min_trim + 2 {
        return (head_min, min_trim);
    }
    let mid: Vec<&Acc> = if n >= 8 {
        windows[n / 4..n - n / 4].iter().collect()
    } else {
        windows[head_min..n - min_trim].iter().collect()
    };
    let median = |mut v: Vec<f64>| -> f64 {
        v.sort_by(|a, b| a.total_cmp(b));
        if v.is_empty() { 0.0 } else { v[v.len() / 2] }
    };
    let level: [f64; 3] = std::array::from_fn(|k| median(mid.iter().map(|w| w.mean[k]).collect()));
    // The scatter of a settled window mean: its robust spread over the middle, never below the
    // window's own standard error nor half the readings' resolution (quantised readings that
    // barely flicker).
    let resolution: [f64; 3] = std::array::from_fn(|k| {
        mid.iter()
            .map(|w| w.step3[k])
            .filter(|v| *v > 0.0)
            .fold(0.0f64, |a, b| if a == 0.0 { b } else { a.min(b) })
    });
    let scatter: [f64; 3] = std::array::from_fn(|k| {
        let mad = 1.4826 * median(mid.iter().map(|w| (w.mean[k] - level[k]).abs()).collect());
        let own = median(
            mid.iter()
                .map(|w| w.std()[k] / (w.n.max(1) as f64).sqrt())
                .collect(),
        );
        mad.max(own).max(0.5 * resolution[k])
    });
    let spread = median(mid.iter().map(|w| w.spread()).collect()).max(floor);
    let settling = |w: &Acc| {
        (0..3).any(|k| (w.mean[k] - level[k]).abs() > SETTLE_SIGMAS * scatter[k])
            || w.spread() > 2.0 * spread
    };
    let head = if head_done {
        0
    } else {
        settling_from_edge(windows[..n / 2].iter(), &settling).max(head_min)
    };
    let tail = settling_from_edge(windows[n - n / 2..].iter().rev(), &settling).max(min_trim);
    (head, tail)
}

/// How many windows from the edge of a run the settling reaches: the windows are taken from
/// the edge inwards, and the settling ends at the last settling window before
/// [`SETTLED_WINDOWS`] settled ones in a row. Settling is connected to the move it follows
/// (an oscillation may pass through the level for a window); a lone window far out by chance
/// in the settled part (4 scatters: once in about 16,000 window means per axis) is not, and
/// trims nothing.
fn settling_from_edge<'a>(
    windows: impl Iterator<Item = &'a Acc>,
    settling: &impl Fn(&Acc) -> bool,
) -> usize {
    let mut reach = 0;
    let mut settled = 0;
    for (i, w) in windows.enumerate() {
        if settling(w) {
            reach = i + 1;
            settled = 0;
        } else {
            settled += 1;
            if settled >= SETTLED_WINDOWS {
                break;
            }
        }
    }
    reach
}

/// Settled windows in a row that end the settling at the edge of a run.
const SETTLED_WINDOWS: usize = 2;

const HIST_MIN: f64 = -15.0;
const HIST_BINS_PER_DECADE: f64 = 50.0;
const HIST_BINS: usize = 1200;

/// Progress of [`detect_with_progress`]: the pass (1: noise floor, 2: segments; pass 1 stops
/// early after a quiet initial rest) and the samples read so far in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// 1 or 2.
    pub pass: u8,
    /// Samples read so far in this pass.
    pub samples: usize,
}

/// Detect the static intervals of a recording (two streaming passes).
pub fn detect(source: &RecordingSource<'_>, options: &SegmentOptions) -> Result<Segmentation> {
    detect_with_progress(source, options, &mut |_| {})
}

/// [`detect`], calling `progress` every 65 536 samples.
pub fn detect_with_progress(
    source: &RecordingSource<'_>,
    options: &SegmentOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Segmentation> {
    options.validate()?;
    // Pass 1: the spread distribution and the initial rest.
    let mut hist = vec![0usize; HIST_BINS];
    let mut zero = 0usize;
    let mut count = 0usize;
    let mut initial: Vec<f64> = Vec::new();
    let mut first_t: Option<f64> = None;
    let mut max_norm = 0.0f64;
    let mut rest_ok = false;
    // The resolution of the readings (the smallest step between consecutive samples, `step`):
    // the floor of quantised data (ADC counts) is at least half a step.
    let mut step = f64::INFINITY;
    windows(source, options.window_s, progress, 1, |w| {
        count += 1;
        step = step.min(w.step);
        let s = w.spread();
        let t0 = *first_t.get_or_insert(w.t0);
        if w.t1 - t0 <= options.initial_rest_s {
            if w.n >= 2 {
                initial.push(s);
            }
        } else if !rest_ok {
            // Past the initial rest: if it was quiet and uniform, the floor is known and the
            // rest of this pass is not needed.
            // (Quantised readings that never changed during the rest have not shown their
            // step yet: read on until they do.)
            rest_ok = initial_rest_floor(&initial, w.mean).is_some();
            if rest_ok && step.is_finite() {
                return false;
            }
        }
        max_norm = max_norm.max(Vector3::from(w.mean).norm());
        if s > 0.0 {
            let b = ((s.log10() - HIST_MIN) * HIST_BINS_PER_DECADE)
                .floor()
                .clamp(0.0, (HIST_BINS - 1) as f64) as usize;
            hist[b] += 1;
        } else {
            zero += 1;
        }
        true
    })?;
    // The floor never falls below rounding of the readings themselves.
    let tiny = 1e-12 * max_norm.max(1e-300);
    let quantile = || -> f64 {
        let target = (options.floor_quantile * count as f64).ceil() as usize;
        if zero >= target.max(1) {
            return tiny;
        }
        let mut acc = zero;
        for (b, &c) in hist.iter().enumerate() {
            acc += c;
            if acc >= target {
                return 10f64.powf(HIST_MIN + (b as f64 + 1.0) / HIST_BINS_PER_DECADE);
            }
        }
        tiny
    };
    let resolution = if step.is_finite() { 0.5 * step } else { 0.0 };
    let (floor, source_name) = match initial_rest_floor(&initial, [max_norm, 0.0, 0.0]) {
        Some(f) => (f.max(tiny).max(resolution), FloorSource::InitialRest),
        None => (quantile().max(tiny).max(resolution), FloorSource::Quantile),
    };
    let threshold = options.threshold * floor;
    let trim_windows = (options.trim_s / options.window_s).ceil() as usize;

    // Pass 2: runs of static windows, each trimmed by the data where its settling ends
    // (`settled_part`).
    let mut segments: Vec<Segment> = Vec::new();
    let mut trace: Vec<(f64, f64)> = Vec::new();
    let mut stride = 1usize;
    let mut window_index = 0usize;
    struct Run {
        /// The windows not yet committed to the body, in time order.
        windows: Vec<Acc>,
        /// The committed part of a long run (its head already trimmed).
        body: Acc,
        /// Batch means of the body's windows (docs/method.md 4.8).
        batches: crate::method::observe::BatchMeans,
        /// Whether the head of the run was trimmed already (a long run commits its windows
        /// as it goes).
        head_done: bool,
        last_mean: [f64; 3],
        /// Every window of the run, trimmed ones included: what a candidate trimmed to
        /// nothing is shown as.
        whole: Acc,
    }
    let mut run: Option<Run> = None;
    let close = |mut r: Run, segments: &mut Vec<Segment>| {
        let (head, tail) = if options.trim_by_data {
            settled_part(&r.windows, trim_windows, r.head_done, floor)
        } else {
            (if r.head_done { 0 } else { trim_windows }, trim_windows)
        };
        let n = r.windows.len();
        let lo = head.min(n);
        let keep = &r.windows[lo..n.saturating_sub(tail).max(lo)];
        for w in keep {
            r.body.merge(w);
            r.batches.push(w.mean, w.n);
        }
        let body = r.body;
        let mut noise = r
            .batches
            .finish((body.n > 1).then(|| (body.t1 - body.t0) / (body.n - 1) as f64));
        noise.resolution = body.step3;
        let index = segments.len() + 1;
        let duration = if body.n > 0 { body.t1 - body.t0 } else { 0.0 };
        let total = body.spread();
        let status = if body.n < 2 || duration < options.min_dwell_s {
            SegmentStatus::Rejected(RejectReason::TooShort {
                duration_s: duration,
                min_dwell_s: options.min_dwell_s,
            })
        } else if total > options.drift_factor * threshold {
            SegmentStatus::Rejected(RejectReason::Drifting {
                spread: total,
                factor: options.drift_factor,
            })
        } else {
            SegmentStatus::Kept
        };
        // A candidate the trimming left empty is shown as it was found.
        let shown = if body.n == 0 { &r.whole } else { &body };
        segments.push(Segment {
            index,
            start_s: shown.t0,
            end_s: shown.t1,
            samples: shown.n,
            mean: shown.mean,
            spread: shown.std(),
            status,
            position: None,
            noise: (body.n > 1).then_some(noise),
        });
    };
    let info = windows(source, options.window_s, progress, 2, |w| {
        window_index += 1;
        if window_index.is_multiple_of(stride) {
            trace.push((0.5 * (w.t0 + w.t1), Vector3::from(w.mean).norm()));
            if trace.len() >= 8000 {
                trace = trace.iter().step_by(2).copied().collect();
                stride *= 2;
            }
        }
        let is_static = w.n >= 2 && w.spread() <= threshold;
        let jumped = run.as_ref().is_some_and(|r| {
            let d = Vector3::from(w.mean) - Vector3::from(r.last_mean);
            d.norm() > threshold
        });
        if (!is_static || jumped)
            && let Some(r) = run.take()
        {
            close(r, &mut segments);
        }
        if is_static {
            let r = run.get_or_insert(Run {
                windows: Vec::new(),
                body: Acc::default(),
                batches: crate::method::observe::BatchMeans::default(),
                head_done: false,
                last_mean: w.mean,
                whole: Acc::default(),
            });
            r.last_mean = w.mean;
            r.whole.merge(w);
            r.windows.push(*w);
            // A long run: trim its head now and commit all but its last windows, so that
            // memory does not grow with the length of a rest.
            if r.windows.len() >= RUN_BUFFER {
                let head = if r.head_done {
                    0
                } else if options.trim_by_data {
                    settled_part(&r.windows, trim_windows, false, floor).0
                } else {
                    trim_windows
                };
                let upto = r.windows.len() - RUN_KEEP;
                for w in &r.windows[head.min(upto)..upto] {
                    r.body.merge(w);
                    r.batches.push(w.mean, w.n);
                }
                r.windows.drain(..upto);
                r.head_done = true;
            }
        }
        true
    })?;
    if let Some(r) = run.take() {
        close(r, &mut segments);
    }
    Ok(Segmentation {
        segments,
        noise_floor: floor,
        floor_source: source_name,
        threshold,
        windows: window_index,
        samples: info.samples,
        duration_s: info.end_s - info.start_s,
        norm_trace: trace,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::Rng;

    /// `n` windows of 20 samples of white noise σ around `level + offset(i)` (per axis 1).
    fn windows(n: usize, sigma: f64, offset: impl Fn(usize) -> f64) -> Vec<Acc> {
        let mut rng = Rng::new(5);
        (0..n)
            .map(|i| {
                let mut w = Acc::default();
                for s in 0..20 {
                    let t = (i * 20 + s) as f64 * 0.0125;
                    w.push(
                        t,
                        [
                            1.0 + offset(i) + sigma * rng.normal(),
                            sigma * rng.normal(),
                            sigma * rng.normal(),
                        ],
                    );
                }
                w
            })
            .collect()
    }

    #[test]
    fn settling_connected_to_the_edge_is_trimmed_and_a_lone_window_is_not() {
        let sigma = 1e-4;
        let se = sigma / 20f64.sqrt();
        // A decaying settling over the first three windows and the last two.
        let decay = windows(16, sigma, |i| match i {
            0 => 80.0 * se,
            1 => 30.0 * se,
            2 => 10.0 * se,
            14 => 12.0 * se,
            15 => 50.0 * se,
            _ => 0.0,
        });
        assert_eq!(settled_part(&decay, 1, false, 0.0), (3, 2));
        // An oscillation passing through the level for one window is still settling.
        let swing = windows(16, sigma, |i| match i {
            0 => 60.0 * se,
            1 => 0.0,
            2 => -20.0 * se,
            _ => 0.0,
        });
        assert_eq!(settled_part(&swing, 1, false, 0.0).0, 3);
        // A lone window 6 standard errors out in the settled part trims nothing beyond the
        // fixed trim, at either end.
        let lone = windows(
            16,
            sigma,
            |i| if i == 5 || i == 11 { 6.0 * se } else { 0.0 },
        );
        assert_eq!(settled_part(&lone, 1, false, 0.0), (1, 1));
    }
}
