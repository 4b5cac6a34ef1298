//! Observations: one mean reading per plan position, with the direction of the specific force
//! in stand coordinates (from the plan, or measured by the table's angle sensors, docs/method.md 3.3),
//! built from per-position means or from raw samples grouped by position.
//!
//! Entry points: [`Observations::from_means`], [`Observations::from_samples`],
//! [`Observations::with_directions`]; [`Observations::z`] is the norm measurement of
//! docs/method.md (2.2) for every position.

use crate::error::{Error, Result, check_finite};
use crate::method::param::norm_measurement;
use crate::method::plan::{Plan, unit_direction};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Standard gravity, the default g' (m/s²). Readings in another unit need g' in that unit.
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// The relative distance of the median reading norm from g' beyond which the readings are
/// taken to be in another unit than g'.
pub const UNIT_MISMATCH_LIMIT: f64 = 0.2;

/// The relative distance of one position's reading norm from g' beyond which it is outside
/// the method's small-error range.
pub const POSITION_NORM_LIMIT: f64 = 0.3;

/// One position's data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositionData {
    /// 1-based position number in the plan.
    pub position: usize,
    /// Direction of the specific force (unit, pointing up) in stand coordinates: the plan's
    /// nominal one, or the measured one.
    pub direction: [f64; 3],
    /// Whether `direction` was measured (true) or taken from the plan (false).
    pub measured_direction: bool,
    /// Mean reading over the dwell, in the reading unit.
    pub reading: [f64; 3],
    /// Number of samples averaged (1 for a given mean).
    pub samples: usize,
    /// Sample standard deviation of each axis over the dwell (0 for a given mean).
    pub spread: [f64; 3],
    /// The statistics of the position's samples that the noise budget can be taken from
    /// (batch means, quantisation step; docs/method.md 4.8), when the samples were seen.
    #[serde(default)]
    pub noise: Option<PositionNoise>,
}

/// One level of batch means: the samples of a position cut into consecutive batches of equal
/// length, and the spread of the batch means.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchLevel {
    /// Samples per batch (an average, for batches of time windows).
    pub batch_samples: f64,
    /// The number of complete batches.
    pub batches: usize,
    /// The sample variance of the batch means, per axis (reading unit²).
    pub variance: [f64; 3],
}

/// The noise statistics of one position mean (docs/method.md 4.8): batch means at batch
/// lengths doubling from one unit (a sample, or a detector window), and the quantisation step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositionNoise {
    /// Batch-mean levels, shortest batches first (levels with at least two batches).
    pub levels: Vec<BatchLevel>,
    /// The smallest nonzero step between consecutive readings per axis (reading unit), 0 when
    /// no step was seen.
    pub resolution: [f64; 3],
    /// The sample interval (s), when the sample times are known.
    pub sample_interval_s: Option<f64>,
}

impl PositionNoise {
    /// Combine the statistics of two dwells averaged into one position: their levels pooled by
    /// index (degrees of freedom added), the finer resolution.
    pub fn merge(&self, o: &PositionNoise) -> PositionNoise {
        let n = self.levels.len().max(o.levels.len());
        let mut levels = Vec::with_capacity(n);
        for l in 0..n {
            match (self.levels.get(l), o.levels.get(l)) {
                (Some(a), Some(b)) => {
                    let (da, db) = ((a.batches - 1) as f64, (b.batches - 1) as f64);
                    let dof = (da + db).max(1.0);
                    levels.push(BatchLevel {
                        batch_samples: (a.batch_samples * a.batches as f64
                            + b.batch_samples * b.batches as f64)
                            / (a.batches + b.batches) as f64,
                        batches: a.batches + b.batches - 1,
                        variance: std::array::from_fn(|k| {
                            (a.variance[k] * da + b.variance[k] * db) / dof
                        }),
                    });
                }
                (Some(a), None) | (None, Some(a)) => levels.push(a.clone()),
                (None, None) => {}
            }
        }
        let res = std::array::from_fn(|k| {
            let (a, b) = (self.resolution[k], o.resolution[k]);
            match (a > 0.0, b > 0.0) {
                (true, true) => a.min(b),
                (true, false) => a,
                _ => b,
            }
        });
        PositionNoise {
            levels,
            resolution: res,
            sample_interval_s: self.sample_interval_s.or(o.sample_interval_s),
        }
    }
}

/// Streaming batch means at batch lengths doubling from one unit (docs/method.md 4.8): each
/// unit (a sample, or a window's mean with its sample count) is added once, every level keeps
/// a running mean and sum of squares of its completed batches. Memory grows with the
/// logarithm of the number of units only.
#[derive(Debug, Clone, Default)]
pub(crate) struct BatchMeans {
    shift: Option<[f64; 3]>,
    levels: Vec<LevelAcc>,
    last: Option<[f64; 3]>,
    step: [f64; 3],
}

#[derive(Debug, Clone, Copy, Default)]
struct LevelAcc {
    /// Units in the pending batch, its weighted sum and sample count.
    pending_units: usize,
    pending_sum: [f64; 3],
    pending_samples: f64,
    /// Completed batches: count, sums of their means and of the squares (the values are
    /// shifted by the first reading, so the sums stay well conditioned), total samples.
    count: usize,
    sum1: [f64; 3],
    sum2: [f64; 3],
    samples: f64,
}

/// Levels beyond this many doublings are not kept (2^24 units).
const MAX_LEVELS: usize = 24;

impl BatchMeans {
    /// Add one unit: the mean of `samples` readings (1 for a single sample).
    pub(crate) fn push(&mut self, mean: [f64; 3], samples: usize) {
        if let Some(last) = self.last {
            for k in 0..3 {
                let d = (mean[k] - last[k]).abs();
                if d > 0.0 && (self.step[k] == 0.0 || d < self.step[k]) {
                    self.step[k] = d;
                }
            }
        }
        self.last = Some(mean);
        let sh = *self.shift.get_or_insert(mean);
        let w = samples.max(1) as f64;
        // A completed batch of level l is one of the two halves of a batch of level l + 1:
        // each unit touches level 0, and level l only every 2^l units.
        let x: [f64; 3] = std::array::from_fn(|k| mean[k] - sh[k]);
        if self.levels.is_empty() {
            self.levels.push(LevelAcc::default());
        }
        // Level 0: the unit itself is the batch.
        let l0 = &mut self.levels[0];
        l0.count += 1;
        l0.samples += w;
        for k in 0..3 {
            l0.sum1[k] += x[k];
            l0.sum2[k] += x[k] * x[k];
        }
        let mut sum: [f64; 3] = std::array::from_fn(|k| x[k] * w);
        let mut weight = w;
        for l in 1..MAX_LEVELS {
            if self.levels.len() <= l {
                self.levels.push(LevelAcc::default());
            }
            let lv = &mut self.levels[l];
            lv.pending_units += 1;
            lv.pending_samples += weight;
            for k in 0..3 {
                lv.pending_sum[k] += sum[k];
            }
            if lv.pending_units < 2 {
                break;
            }
            let inv = 1.0 / lv.pending_samples;
            lv.count += 1;
            lv.samples += lv.pending_samples;
            for k in 0..3 {
                let m = lv.pending_sum[k] * inv;
                lv.sum1[k] += m;
                lv.sum2[k] += m * m;
            }
            sum = lv.pending_sum;
            weight = lv.pending_samples;
            lv.pending_units = 0;
            lv.pending_samples = 0.0;
            lv.pending_sum = [0.0; 3];
        }
    }

    /// The statistics: levels with at least two complete batches.
    pub(crate) fn finish(&self, sample_interval_s: Option<f64>) -> PositionNoise {
        let levels = self
            .levels
            .iter()
            .filter(|l| l.count >= 2)
            .map(|l| BatchLevel {
                batch_samples: l.samples / l.count as f64,
                batches: l.count,
                variance: std::array::from_fn(|k| {
                    let c = l.count as f64;
                    ((l.sum2[k] - l.sum1[k] * l.sum1[k] / c) / (c - 1.0)).max(0.0)
                }),
            })
            .collect();
        PositionNoise {
            levels,
            resolution: self.step,
            sample_interval_s,
        }
    }
}

/// Independent running sums per loop, so that the loops run on packed numbers (the sums'
/// order is fixed: the results do not depend on the machine).
const LANES: usize = 4;

/// `(Σx, Σx²)` of `x`, in [`LANES`] interleaved partial sums (the reference `axis_pass` is
/// tested against).
#[cfg(test)]
fn sum_and_squares(x: &[f64]) -> (f64, f64) {
    let (mut a1, mut a2) = ([0.0f64; LANES], [0.0f64; LANES]);
    let (chunks, rest) = x.as_chunks::<LANES>();
    for ch in chunks {
        for l in 0..LANES {
            a1[l] += ch[l];
            a2[l] += ch[l] * ch[l];
        }
    }
    let (mut s1, mut s2) = (
        (a1[0] + a1[1]) + (a1[2] + a1[3]),
        (a2[0] + a2[1]) + (a2[2] + a2[3]),
    );
    for v in rest {
        s1 += v;
        s2 += v * v;
    }
    (s1, s2)
}

/// The smallest nonzero |x[i + 1] − x[i]|, 0 when the values never change.
fn least_step(x: &[f64]) -> f64 {
    let Some(tail) = x.get(1..) else {
        return 0.0;
    };
    let nonzero = |d: f64| if d > 0.0 { d } else { f64::INFINITY };
    let mut least = [f64::INFINITY; LANES];
    let (a, ra) = x[..tail.len()].as_chunks::<LANES>();
    let (b, rb) = tail.as_chunks::<LANES>();
    for (ca, cb) in a.iter().zip(b) {
        for l in 0..LANES {
            let d = nonzero((cb[l] - ca[l]).abs());
            least[l] = if d < least[l] { d } else { least[l] };
        }
    }
    let mut m = least.into_iter().fold(f64::INFINITY, f64::min);
    for (p, q) in ra.iter().zip(rb) {
        m = m.min(nonzero((q - p).abs()));
    }
    if m.is_finite() { m } else { 0.0 }
}

/// The pairs of `src` summed into `dst` (`dst[j] = src[2j] + src[2j + 1]`, `src` twice as
/// long as `dst`), and `(Σm, Σm²)` of the pairs' means `m = sum · inv`.
#[cfg(test)]
fn pair_sums(src: &[f64], dst: &mut [f64], inv: f64) -> (f64, f64) {
    let (mut a1, mut a2) = ([0.0f64; LANES], [0.0f64; LANES]);
    let (s, s_rest) = src.as_chunks::<{ 2 * LANES }>();
    let (d, d_rest) = dst.as_chunks_mut::<LANES>();
    for (cs, cd) in s.iter().zip(d.iter_mut()) {
        for l in 0..LANES {
            let sum = cs[2 * l] + cs[2 * l + 1];
            let m = sum * inv;
            a1[l] += m;
            a2[l] += m * m;
            cd[l] = sum;
        }
    }
    let (mut s1, mut s2) = (
        (a1[0] + a1[1]) + (a1[2] + a1[3]),
        (a2[0] + a2[1]) + (a2[2] + a2[3]),
    );
    for (p, out) in s_rest.as_chunks::<2>().0.iter().zip(d_rest.iter_mut()) {
        let sum = p[0] + p[1];
        let m = sum * inv;
        s1 += m;
        s2 += m * m;
        *out = sum;
    }
    (s1, s2)
}

/// One axis of a position's samples reduced in one pass over its values `x` (the readings as
/// they are): the smallest step ([`least_step`]), the shifted sums `(Σy, Σy²)` with
/// `y = x − shift` in [`LANES`] interleaved partial sums (as `sum_and_squares` over the
/// shifted values), and the level-1 batch sums `half[j] = y[2j] + y[2j + 1]` with `(Σm, Σm²)` of
/// their means `m = ½ half[j]` (as `pair_sums`). The same operations in the same order as
/// those functions one after the other, so the same numbers, without the passes in between.
fn axis_pass(x: &[f64], shift: f64, half: &mut [f64]) -> (f64, (f64, f64), (f64, f64)) {
    let step = least_step(x);
    let pairs = x.len() / 2;
    let (mut a1, mut a2) = ([0.0f64; LANES], [0.0f64; LANES]);
    let (mut p1, mut p2) = ([0.0f64; LANES], [0.0f64; LANES]);
    let (chunks, rest) = x.as_chunks::<{ 2 * LANES }>();
    let (d, d_rest) = half[..pairs].as_chunks_mut::<LANES>();
    for (cs, cd) in chunks.iter().zip(d.iter_mut()) {
        let y: [f64; 2 * LANES] = std::array::from_fn(|i| cs[i] - shift);
        for l in 0..LANES {
            a1[l] += y[l];
            a2[l] += y[l] * y[l];
        }
        for l in 0..LANES {
            a1[l] += y[LANES + l];
            a2[l] += y[LANES + l] * y[LANES + l];
        }
        for l in 0..LANES {
            let sum = y[2 * l] + y[2 * l + 1];
            let m = sum * 0.5;
            p1[l] += m;
            p2[l] += m * m;
            cd[l] = sum;
        }
    }
    // What is left after the chunks: one more chunk of LANES for the sums when there is one,
    // then one value at a time; the pairs one at a time.
    let mut tail = [0.0f64; 2 * LANES];
    let t = rest.len();
    for (o, v) in tail.iter_mut().zip(rest) {
        *o = v - shift;
    }
    let (mut k0, mut s1, mut s2);
    if t >= LANES {
        for l in 0..LANES {
            a1[l] += tail[l];
            a2[l] += tail[l] * tail[l];
        }
        k0 = LANES;
    } else {
        k0 = 0;
    }
    s1 = (a1[0] + a1[1]) + (a1[2] + a1[3]);
    s2 = (a2[0] + a2[1]) + (a2[2] + a2[3]);
    while k0 < t {
        s1 += tail[k0];
        s2 += tail[k0] * tail[k0];
        k0 += 1;
    }
    let (mut q1, mut q2) = (
        (p1[0] + p1[1]) + (p1[2] + p1[3]),
        (p2[0] + p2[1]) + (p2[2] + p2[3]),
    );
    for (j, out) in d_rest.iter_mut().enumerate() {
        let sum = tail[2 * j] + tail[2 * j + 1];
        let m = sum * 0.5;
        q1 += m;
        q2 += m * m;
        *out = sum;
    }
    (step, (s1, s2), (q1, q2))
}

/// `pair_sums` in place: the first `pairs` values of `buf` become the sums of the pairs of
/// its first `2 · pairs` (each chunk is read before it is written, and a sum lands at or before
/// the values it came from).
fn pair_sums_in_place(buf: &mut [f64], pairs: usize, inv: f64) -> (f64, f64) {
    let (mut a1, mut a2) = ([0.0f64; LANES], [0.0f64; LANES]);
    let full = pairs / LANES;
    for c in 0..full {
        let mut src = [0.0f64; 2 * LANES];
        src.copy_from_slice(&buf[2 * LANES * c..2 * LANES * (c + 1)]);
        let mut dst = [0.0f64; LANES];
        for l in 0..LANES {
            let sum = src[2 * l] + src[2 * l + 1];
            let m = sum * inv;
            a1[l] += m;
            a2[l] += m * m;
            dst[l] = sum;
        }
        buf[LANES * c..LANES * (c + 1)].copy_from_slice(&dst);
    }
    let (mut s1, mut s2) = (
        (a1[0] + a1[1]) + (a1[2] + a1[3]),
        (a2[0] + a2[1]) + (a2[2] + a2[3]),
    );
    for j in LANES * full..pairs {
        let sum = buf[2 * j] + buf[2 * j + 1];
        let m = sum * inv;
        s1 += m;
        s2 += m * m;
        buf[j] = sum;
    }
    (s1, s2)
}

/// The samples of one position, held together (in their order), reduced at once (`col` and
/// `half` are scratch space, reused from one position to the next): the batch
/// means of [`BatchMeans`] (levels with at least two batches, the quantisation step; the same
/// statistics as pushing the samples one by one, up to the sums' rounding) and the level-0
/// shifted sums `(shift, Σx, Σx²)` that the position's mean and spread are taken from. The
/// samples are laid out by axis in one pass; each axis is then reduced in one pass for the
/// step, the level-0 sums and the level-1 batches ([`axis_pass`]), and each further level's
/// batch sums are the pairs of the level below, in place: a few packed operations per sample
/// instead of [`BatchMeans::push`]'s bookkeeping, since `Observations::from_samples` is the
/// per-unit cost from raw samples (docs/method.md 4.8, 12.7).
pub(crate) fn position_statistics(
    xs: &[Sample],
    col: &mut Vec<f64>,
    half: &mut Vec<f64>,
) -> (PositionNoise, [[f64; 3]; 3]) {
    let n = xs.len();
    let Some(shift) = xs.first().map(|x| x.reading) else {
        let empty = PositionNoise {
            levels: Vec::new(),
            resolution: [0.0; 3],
            sample_interval_s: None,
        };
        return (empty, [[0.0; 3]; 3]);
    };
    // The levels kept: those with at least two batches (level l has ⌊n / 2^l⌋).
    let mut kept = 0;
    while kept < MAX_LEVELS && (n >> kept) >= 2 {
        kept += 1;
    }
    let mut level_sums = [([0.0f64; 3], [0.0f64; 3]); MAX_LEVELS];
    let (mut sum1, mut sum2, mut step) = ([0.0f64; 3], [0.0f64; 3], [0.0f64; 3]);
    col.clear();
    col.resize(3 * n, 0.0);
    half.clear();
    half.resize(n / 2, 0.0);
    {
        let (c0, rest) = col.split_at_mut(n);
        let (c1, c2) = rest.split_at_mut(n);
        for (((a, b), c), r) in c0.iter_mut().zip(c1.iter_mut()).zip(c2.iter_mut()).zip(xs) {
            *a = r.reading[0];
            *b = r.reading[1];
            *c = r.reading[2];
        }
    }
    for k in 0..3 {
        let x = &col[k * n..(k + 1) * n];
        let (st, (a1, a2), (b1, b2)) = axis_pass(x, shift[k], half);
        step[k] = st;
        sum1[k] = a1;
        sum2[k] = a2;
        if kept > 0 {
            level_sums[0].0[k] = a1;
            level_sums[0].1[k] = a2;
        }
        if kept > 1 {
            level_sums[1].0[k] = b1;
            level_sums[1].1[k] = b2;
        }
        // Level l ≥ 2: sums of 2^l samples, each the pair of level l − 1's sums, its mean the
        // sum over 2^l.
        let mut len = n / 2;
        let mut weight = 2.0f64;
        for sums in level_sums[..kept].iter_mut().skip(2) {
            let pairs = len / 2;
            let inv = 1.0 / (weight + weight);
            let (a1, a2) = pair_sums_in_place(half, pairs, inv);
            sums.0[k] = a1;
            sums.1[k] = a2;
            len = pairs;
            weight += weight;
        }
    }
    let levels = level_sums[..kept]
        .iter()
        .enumerate()
        .map(|(l, (s1, s2))| {
            let c = (n >> l) as f64;
            BatchLevel {
                batch_samples: (1u64 << l) as f64,
                batches: n >> l,
                variance: std::array::from_fn(|k| {
                    ((s2[k] - s1[k] * s1[k] / c) / (c - 1.0)).max(0.0)
                }),
            }
        })
        .collect();
    let noise = PositionNoise {
        levels,
        resolution: step,
        sample_interval_s: None,
    };
    (noise, [shift, sum1, sum2])
}

/// One raw sample: its position label (1-based), its reading, and optionally the measured
/// direction of the specific force at that sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// 1-based position number in the plan.
    pub position: usize,
    /// The reading, in the reading unit.
    pub reading: [f64; 3],
    /// The measured direction, if the stand gives one.
    pub direction: Option<[f64; 3]>,
}

/// The data of a calibration: a plan and one [`PositionData`] per plan position.
#[derive(Debug, Clone, PartialEq)]
pub struct Observations {
    plan: Plan,
    positions: Vec<PositionData>,
    g: f64,
}

fn check_g(g: f64) -> Result<f64> {
    check_finite(g, || "g' (the local gravity in the reading unit)".into())?;
    if g <= 0.0 {
        return Err(Error::InvalidOption {
            option: "g".into(),
            reason: format!(
                "g' must be positive (the local gravity in the readings' unit), got {g}"
            ),
        });
    }
    Ok(g)
}

/// A batch-means level enters the pooled estimate when it has at least this many degrees of
/// freedom over all positions (docs/method.md 4.8).
pub const MIN_POOLED_DOF: usize = 20;

/// A position contributes to a level when it has at least this many batches there.
pub const MIN_BATCHES: usize = 4;

/// The standard error of every position mean from its samples' batch means, pooled per axis
/// over the positions (docs/method.md 4.8), normalised (units of g').
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PooledNoise {
    /// Per position: the standard error of its mean, per axis.
    pub standard_error: Vec<[f64; 3]>,
    /// The quantisation step per axis (0 where none seen).
    pub quantisation: [f64; 3],
    /// The batch length that decided (samples), and in seconds when known.
    pub batch_samples: f64,
    pub batch_s: Option<f64>,
}

impl Observations {
    /// Observations from one mean reading per plan position, in plan order. `g` is the local
    /// gravity g' in the readings' unit ([`STANDARD_GRAVITY_MPS2`] for m/s², 1 for readings in g).
    pub fn from_means(plan: &Plan, readings: &[[f64; 3]], g: f64) -> Result<Observations> {
        let g = check_g(g)?;
        if readings.is_empty() {
            return Err(Error::Empty {
                what: "the readings".into(),
                hint: format!(
                    "give one mean reading per position of plan `{}`",
                    plan.name()
                ),
            });
        }
        if readings.len() != plan.len() {
            return Err(Error::CountMismatch {
                what: format!("number of readings for plan `{}`", plan.name()),
                expected: plan.len(),
                found: readings.len(),
                hint: "give one mean reading per plan position, in plan order (or raw samples with position labels)".into(),
            });
        }
        let positions = readings
            .iter()
            .enumerate()
            .map(|(s, r)| {
                for (k, &x) in r.iter().enumerate() {
                    check_finite(x, || {
                        format!("reading of position {}, axis a{}", s + 1, k + 1)
                    })?;
                }
                let n = plan.unit_vectors()[s];
                Ok(PositionData {
                    position: s + 1,
                    direction: [n.x, n.y, n.z],
                    measured_direction: false,
                    reading: *r,
                    samples: 1,
                    spread: [0.0; 3],
                    noise: None,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let obs = Observations {
            plan: plan.clone(),
            positions,
            g,
        };
        obs.check_units()?;
        Ok(obs)
    }

    /// Observations from raw samples labelled by position (1-based). Samples of one position
    /// are averaged; their count and spread are kept. Measured directions, when given, must be
    /// given for every sample or for none; they are averaged and renormalised per position.
    pub fn from_samples(plan: &Plan, samples: &[Sample], g: f64) -> Result<Observations> {
        let g = check_g(g)?;
        if samples.is_empty() {
            return Err(Error::Empty {
                what: "the samples".into(),
                hint: format!(
                    "give samples for each of the {} positions of plan `{}`",
                    plan.len(),
                    plan.name()
                ),
            });
        }
        let n = plan.len();
        let with_dirs = samples[0].direction.is_some();
        let mut dir_sum = vec![[0.0f64; 3]; if with_dirs { n } else { 0 }];
        let mut count = vec![0usize; n];
        // Every sample checked, in order (the first fault is the one named), and counted.
        for (i, smp) in samples.iter().enumerate() {
            if smp.position == 0 || smp.position > n {
                return Err(Error::BadPosition {
                    position: smp.position,
                    message: format!(
                        "sample {} is labelled position {}, but plan `{}` has positions 1 to {n}; check the position column (numbers start at 1)",
                        i + 1,
                        smp.position,
                        plan.name()
                    ),
                });
            }
            if !smp.reading.iter().all(|x| x.is_finite()) {
                for (k, &x) in smp.reading.iter().enumerate() {
                    check_finite(x, || {
                        format!(
                            "reading of sample {} (position {}), axis a{}",
                            i + 1,
                            smp.position,
                            k + 1
                        )
                    })?;
                }
            }
            let s = smp.position - 1;
            match (with_dirs, smp.direction) {
                (true, Some(d)) => {
                    for (k, &x) in d.iter().enumerate() {
                        check_finite(x, || {
                            format!("direction of sample {}, component n{}", i + 1, k + 1)
                        })?;
                        dir_sum[s][k] += x;
                    }
                }
                (false, None) => {}
                _ => {
                    return Err(Error::CountMismatch {
                        what: "samples with a measured direction".into(),
                        expected: if with_dirs { samples.len() } else { 0 },
                        found: samples.iter().filter(|x| x.direction.is_some()).count(),
                        hint: "give the measured direction for every sample or for none".into(),
                    });
                }
            }
            count[s] += 1;
        }
        if let Some(missing) = count.iter().position(|&c| c == 0) {
            let all_missing: Vec<String> = count
                .iter()
                .enumerate()
                .filter(|(_, c)| **c == 0)
                .map(|(s, _)| (s + 1).to_string())
                .collect();
            return Err(Error::BadPosition {
                position: missing + 1,
                message: format!(
                    "plan `{}` has {n} positions but there are no samples for position(s) {}; record every position or choose the plan that was run",
                    plan.name(),
                    all_missing.join(", ")
                ),
            });
        }
        // The readings grouped by position, each position's in their order: as they are when
        // the positions come in order (the usual case), else by a counting sort.
        let mut start = Vec::with_capacity(n + 1);
        start.push(0usize);
        for c in &count {
            start.push(start[start.len() - 1] + c);
        }
        let sorted;
        let grouped: &[Sample] = if samples.is_sorted_by_key(|smp| smp.position) {
            samples
        } else {
            let mut order = vec![0usize; samples.len()];
            let mut next = start[..n].to_vec();
            for (i, smp) in samples.iter().enumerate() {
                let s = smp.position - 1;
                order[next[s]] = i;
                next[s] += 1;
            }
            sorted = order.into_iter().map(|i| samples[i]).collect::<Vec<_>>();
            &sorted
        };
        let (mut col, mut half) = (Vec::new(), Vec::new());
        let mut positions = Vec::with_capacity(n);
        for s in 0..n {
            let c = count[s] as f64;
            let (noise, [sh, sum, sum_sq]) =
                position_statistics(&grouped[start[s]..start[s + 1]], &mut col, &mut half);
            let mut mean = [0.0; 3];
            let mut spread = [0.0; 3];
            for k in 0..3 {
                let m = sum[k] / c;
                mean[k] = sh[k] + m;
                spread[k] = if count[s] > 1 {
                    ((sum_sq[k] - c * m * m).max(0.0) / (c - 1.0)).sqrt()
                } else {
                    0.0
                };
            }
            let direction = if with_dirs {
                let d = [dir_sum[s][0] / c, dir_sum[s][1] / c, dir_sum[s][2] / c];
                let u = unit_direction(s + 1, &d)?;
                [u.x, u.y, u.z]
            } else {
                let u = plan.unit_vectors()[s];
                [u.x, u.y, u.z]
            };
            positions.push(PositionData {
                position: s + 1,
                direction,
                measured_direction: with_dirs,
                reading: mean,
                samples: count[s],
                spread,
                noise: (count[s] > 1).then_some(noise),
            });
        }
        let obs = Observations {
            plan: plan.clone(),
            positions,
            g,
        };
        obs.check_units()?;
        Ok(obs)
    }

    /// Replace the nominal directions by measured ones (table angle sensors, docs/method.md 3.3), one
    /// unit vector per position in plan order.
    pub fn with_directions(mut self, directions: &[[f64; 3]]) -> Result<Observations> {
        if directions.len() != self.positions.len() {
            return Err(Error::CountMismatch {
                what: "number of measured directions".into(),
                expected: self.positions.len(),
                found: directions.len(),
                hint: "give one direction per position, in plan order".into(),
            });
        }
        for (p, d) in self.positions.iter_mut().zip(directions) {
            let u = unit_direction(p.position, d)?;
            p.direction = [u.x, u.y, u.z];
            p.measured_direction = true;
        }
        Ok(self)
    }

    /// Record how many samples each position mean was averaged from (plan order), for means
    /// computed elsewhere (a segmented recording).
    pub fn with_sample_counts(mut self, counts: &[usize]) -> Result<Observations> {
        if counts.len() != self.positions.len() {
            return Err(Error::CountMismatch {
                what: "number of sample counts".into(),
                expected: self.positions.len(),
                found: counts.len(),
                hint: "give one count per position, in plan order".into(),
            });
        }
        for (p, &c) in self.positions.iter_mut().zip(counts) {
            p.samples = c.max(1);
        }
        Ok(self)
    }

    /// Attach the noise statistics of each position's samples (plan order; `None` where
    /// unknown), for means computed elsewhere (a segmented recording).
    pub fn with_noise(mut self, noise: Vec<Option<PositionNoise>>) -> Result<Observations> {
        if noise.len() != self.positions.len() {
            return Err(Error::CountMismatch {
                what: "number of noise statistics".into(),
                expected: self.positions.len(),
                found: noise.len(),
                hint: "give one per position, in plan order".into(),
            });
        }
        for (p, n) in self.positions.iter_mut().zip(noise) {
            p.noise = n;
        }
        Ok(self)
    }

    fn check_units(&self) -> Result<()> {
        let mut ratios: Vec<f64> = self
            .positions
            .iter()
            .map(|p| Vector3::from(p.reading).norm() / self.g)
            .collect();
        let mut sorted = ratios.clone();
        sorted.sort_by(|a, b| a.total_cmp(b));
        let median = if sorted.len() % 2 == 1 {
            sorted[sorted.len() / 2]
        } else {
            0.5 * (sorted[sorted.len() / 2 - 1] + sorted[sorted.len() / 2])
        };
        if (median - 1.0).abs() > UNIT_MISMATCH_LIMIT {
            return Err(Error::UnitMismatch {
                median_norm: median * self.g,
                ratio: median,
                g: self.g,
                hint: unit_hint(median, self.g),
            });
        }
        for (s, r) in ratios.drain(..).enumerate() {
            if (r - 1.0).abs() > POSITION_NORM_LIMIT {
                return Err(Error::ReadingOutOfRange {
                    position: s + 1,
                    ratio: r,
                    limit: POSITION_NORM_LIMIT,
                });
            }
        }
        Ok(())
    }

    /// The long-run variance per sample of each axis from the positions' batch means
    /// (m · var(batch means) at every batch length where at least `min_dof` degrees of freedom
    /// pool over the positions, each contributing with at least `min_batches` batches; the
    /// largest over the batch lengths), and from it the standard error of every position mean,
    /// σ_LR/√N_s (docs/method.md 4.8). `None` when a position carries no statistics (means
    /// given directly) or no batch length has enough degrees of freedom.
    pub(crate) fn pooled_standard_errors(
        &self,
        min_batches: usize,
        min_dof: usize,
    ) -> Option<PooledNoise> {
        let g = self.g();
        let stats: Vec<_> = self.positions().iter().map(|p| p.noise.as_ref()).collect();
        if stats.iter().any(|s| s.is_none()) {
            return None;
        }
        let stats: Vec<_> = stats.into_iter().flatten().collect();
        let levels = stats.iter().map(|s| s.levels.len()).max().unwrap_or(0);
        // Long-run variance per sample, σ²_LR ≈ m · var(batch mean), pooled over positions.
        let mut best: Option<([f64; 3], f64)> = None;
        for l in 0..levels {
            let mut dof = 0usize;
            let mut acc = [0.0f64; 3];
            let mut size = 0.0;
            for s in &stats {
                if let Some(lv) = s.levels.get(l)
                    && lv.batches >= min_batches
                {
                    let d = lv.batches - 1;
                    dof += d;
                    for k in 0..3 {
                        acc[k] += d as f64 * lv.batch_samples * lv.variance[k];
                    }
                    size += d as f64 * lv.batch_samples;
                }
            }
            if dof < min_dof {
                continue;
            }
            let var: [f64; 3] = acc.map(|a| a / dof as f64);
            let m = size / dof as f64;
            best = Some(match best {
                None => (var, m),
                Some((b, bm)) => {
                    let mut v = b;
                    let mut mm = bm;
                    if var.iter().sum::<f64>() > b.iter().sum::<f64>() {
                        mm = m;
                    }
                    for k in 0..3 {
                        v[k] = v[k].max(var[k]);
                    }
                    (v, mm)
                }
            });
        }
        let (var, batch_samples) = best?;
        let interval = stats.iter().find_map(|s| s.sample_interval_s);
        let mut quantisation = [0.0f64; 3];
        for s in &stats {
            for k in 0..3 {
                let r = s.resolution[k] / g;
                if r > 0.0 && (quantisation[k] == 0.0 || r < quantisation[k]) {
                    quantisation[k] = r;
                }
            }
        }
        let standard_error = self
            .positions()
            .iter()
            .map(|p| {
                let n = p.samples.max(1) as f64;
                var.map(|v| (v / n).sqrt() / g)
            })
            .collect();
        Some(PooledNoise {
            standard_error,
            quantisation,
            batch_samples,
            batch_s: interval.map(|dt| dt * batch_samples),
        })
    }

    /// The plan the data follow.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// g', the local gravity in the readings' unit.
    pub fn g(&self) -> f64 {
        self.g
    }

    /// The per-position data, position 1 first.
    pub fn positions(&self) -> &[PositionData] {
        &self.positions
    }

    /// Number of positions.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no positions (never true for constructed observations).
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The direction of the specific force in each position (unit, stand coordinates).
    pub fn directions(&self) -> Vec<[f64; 3]> {
        self.positions.iter().map(|p| p.direction).collect()
    }

    /// The directions as vectors.
    pub(crate) fn unit_vectors(&self) -> Vec<Vector3<f64>> {
        self.positions
            .iter()
            .map(|p| Vector3::from(p.direction))
            .collect()
    }

    /// The normalised readings Ã = A'/g'.
    pub(crate) fn normalised_readings(&self) -> Vec<Vector3<f64>> {
        self.positions
            .iter()
            .map(|p| Vector3::from(p.reading) / self.g)
            .collect()
    }

    /// The norm measurement z_s = ½(|Ã_s|² − 1) of docs/method.md (2.2) for every position.
    pub fn z(&self) -> Vec<f64> {
        self.normalised_readings()
            .iter()
            .map(norm_measurement)
            .collect()
    }

    /// A copy without the listed positions (1-based); the plan is rebuilt as a user plan of the
    /// remaining nominal directions, and position numbers keep referring to the original plan
    /// through [`PositionData::position`].
    pub fn without_positions(&self, drop: &[usize]) -> Result<Observations> {
        let keep: Vec<&PositionData> = self
            .positions
            .iter()
            .filter(|p| !drop.contains(&p.position))
            .collect();
        let nominal: Vec<[f64; 3]> = keep
            .iter()
            .map(|p| {
                let n = self.plan.unit_vectors()[p.position - 1];
                [n.x, n.y, n.z]
            })
            .collect();
        let plan = Plan::from_directions(
            &format!("{} without {:?}", self.plan.name(), drop),
            &nominal,
        )?;
        Ok(Observations {
            plan,
            positions: keep.into_iter().cloned().collect(),
            g: self.g,
        })
    }
}

fn unit_hint(ratio: f64, g: f64) -> String {
    let guesses: [(f64, &str); 5] = [
        (
            1.0 / STANDARD_GRAVITY_MPS2,
            "the readings look like they are in g: pass g = 1",
        ),
        (
            STANDARD_GRAVITY_MPS2,
            "the readings look like they are in m/s² while g' was given in g: pass g = 9.80665 (or your local gravity in m/s²)",
        ),
        (
            1000.0 / STANDARD_GRAVITY_MPS2,
            "the readings look like they are in mg: pass g = 1000",
        ),
        (
            STANDARD_GRAVITY_MPS2 / 1000.0,
            "the readings look like m/s² with g' given in mg: pass g in m/s²",
        ),
        (
            1000.0,
            "the readings look like they are in mg while g' was given in g: pass g = 1000",
        ),
    ];
    for (r, text) in guesses {
        if (ratio / r - 1.0).abs() < 0.1 {
            return text.to_string();
        }
    }
    format!(
        "give g' in the readings' own unit (now {g}); readings in ADC counts or with large offsets must first be brought near nominal by a coarse scale and offset"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ideal_means(plan: &Plan, g: f64) -> Vec<[f64; 3]> {
        plan.unit_vectors()
            .iter()
            .map(|n| [g * n.x, g * n.y, g * n.z])
            .collect()
    }

    #[test]
    fn z_is_zero_for_ideal_readings() {
        let plan = Plan::optimal18();
        let obs = Observations::from_means(&plan, &ideal_means(&plan, 9.81), 9.81).unwrap();
        assert!(obs.z().iter().all(|z| z.abs() < 1e-15));
    }

    #[test]
    fn the_fused_passes_are_the_passes_one_after_the_other() {
        let mut rng = crate::simulate::rng::Rng::new(5);
        for n in (0usize..40).chain([63, 64, 65, 100, 1000, 1001, 4097]) {
            let x: Vec<f64> = (0..n)
                .map(|i| 9.81 + 1e-3 * rng.normal() + if i % 5 == 0 { 1e-4 } else { 0.0 })
                .collect();
            let shift = x.first().copied().unwrap_or(0.0);
            let mut half = vec![0.0; n / 2];
            let (step, sums, level1) = axis_pass(&x, shift, &mut half);
            // The reference: shift, sum, pair, one pass after the other.
            let y: Vec<f64> = x.iter().map(|v| v - shift).collect();
            let mut half_ref = vec![0.0; n / 2];
            let level1_ref = pair_sums(&y[..2 * (n / 2)], &mut half_ref, 0.5);
            assert_eq!(step, least_step(&x), "n = {n}");
            assert_eq!(sums, sum_and_squares(&y), "n = {n}");
            assert_eq!(level1, level1_ref, "n = {n}");
            assert_eq!(half, half_ref, "n = {n}");
            // The next level in place against the copy.
            let pairs = half.len() / 2;
            let mut next = vec![0.0; pairs];
            let want = pair_sums(&half_ref[..2 * pairs], &mut next, 0.25);
            assert_eq!(pair_sums_in_place(&mut half, pairs, 0.25), want, "n = {n}");
            assert_eq!(&half[..pairs], &next[..], "n = {n}");
        }
    }

    #[test]
    fn position_statistics_are_the_streamed_batch_means() {
        let mut rng = crate::simulate::rng::Rng::new(21);
        for n in [1usize, 2, 3, 4, 5, 7, 8, 100, 1000, 1025, 4097] {
            let xs: Vec<Sample> = (0..n)
                .map(|i| Sample {
                    position: 1,
                    direction: None,
                    reading: [
                        9.81 + 1e-3 * rng.normal(),
                        -0.02 + ((i % 7) as f64) * 0.5e-4,
                        if i % 3 == 0 { 0.0 } else { -0.0 },
                    ],
                })
                .collect();
            let mut bm = BatchMeans::default();
            for x in &xs {
                bm.push(x.reading, 1);
            }
            let (noise, [shift, s1, s2]) =
                position_statistics(&xs, &mut Vec::new(), &mut Vec::new());
            let streamed = bm.finish(None);
            // The same levels, batch counts and step exactly; the sums up to their rounding.
            assert_eq!(noise.resolution, streamed.resolution, "n = {n}");
            assert_eq!(noise.levels.len(), streamed.levels.len(), "n = {n}");
            for (a, b) in noise.levels.iter().zip(&streamed.levels) {
                assert_eq!((a.batches, a.batch_samples), (b.batches, b.batch_samples));
                for k in 0..3 {
                    let scale = b.variance[k].max(1e-300);
                    assert!(
                        (a.variance[k] - b.variance[k]).abs() <= 1e-9 * scale,
                        "n = {n}, level {}: {} against {}",
                        a.batch_samples,
                        a.variance[k],
                        b.variance[k]
                    );
                }
            }
            assert_eq!(shift, xs[0].reading);
            let l0 = &bm.levels[0];
            for k in 0..3 {
                assert!((s1[k] - l0.sum1[k]).abs() <= 1e-12 * (1.0 + l0.sum1[k].abs()));
                assert!((s2[k] - l0.sum2[k]).abs() <= 1e-12 * l0.sum2[k].max(1e-300));
            }
        }
        let (empty, _) = position_statistics(&[], &mut Vec::new(), &mut Vec::new());
        assert!(empty.levels.is_empty());
    }

    #[test]
    fn interleaved_samples_give_the_same_observations_as_grouped_ones() {
        let plan = Plan::six();
        let mut rng = crate::simulate::rng::Rng::new(3);
        let per: Vec<Vec<Sample>> = plan
            .unit_vectors()
            .iter()
            .enumerate()
            .map(|(s, n)| {
                (0..37)
                    .map(|_| Sample {
                        position: s + 1,
                        reading: [
                            9.8 * n.x + 1e-3 * rng.normal(),
                            9.8 * n.y + 1e-3 * rng.normal(),
                            9.8 * n.z,
                        ],
                        direction: None,
                    })
                    .collect()
            })
            .collect();
        let grouped: Vec<Sample> = per.iter().flatten().copied().collect();
        // Round robin over the positions, each position's samples in their order.
        let interleaved: Vec<Sample> = (0..37)
            .flat_map(|i| per.iter().rev().map(move |p| p[i]))
            .collect();
        let a = Observations::from_samples(&plan, &grouped, 9.8).unwrap();
        let b = Observations::from_samples(&plan, &interleaved, 9.8).unwrap();
        assert_eq!(a, b);
        let noise = a.positions()[2].noise.as_ref().unwrap();
        assert_eq!(noise.levels[0].batches, 37);
        assert_eq!(noise.levels.len(), 5); // batches of 1, 2, 4, 8, 16 samples (37, 18, 9, 4, 2)
    }

    #[test]
    fn samples_are_averaged_with_counts_and_spread() {
        let plan = Plan::six();
        let mut samples = Vec::new();
        for (s, n) in plan.unit_vectors().iter().enumerate() {
            for k in 0..4 {
                let e = if k % 2 == 0 { 0.01 } else { -0.01 };
                samples.push(Sample {
                    position: s + 1,
                    reading: [9.8 * n.x + e, 9.8 * n.y, 9.8 * n.z],
                    direction: None,
                });
            }
        }
        let obs = Observations::from_samples(&plan, &samples, 9.8).unwrap();
        for p in obs.positions() {
            assert_eq!(p.samples, 4);
            assert!((p.spread[0] - (4.0f64 * 1e-4 / 3.0).sqrt()).abs() < 1e-12);
        }
        assert!((obs.positions()[0].reading[0] - 9.8).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_have_specific_errors() {
        let plan = Plan::optimal18();
        let mut r = ideal_means(&plan, 9.81);
        assert!(matches!(
            Observations::from_means(&plan, &r[..17], 9.81),
            Err(Error::CountMismatch {
                expected: 18,
                found: 17,
                ..
            })
        ));
        r[3][1] = f64::NAN;
        let e = Observations::from_means(&plan, &r, 9.81).unwrap_err();
        assert!(e.to_string().contains("position 4, axis a2"), "{e}");
        let r = ideal_means(&plan, 1.0);
        let e = Observations::from_means(&plan, &r, 9.80665).unwrap_err();
        assert!(matches!(e, Error::UnitMismatch { .. }));
        assert!(e.to_string().contains("pass g = 1"), "{e}");
        let mut r = ideal_means(&plan, 9.81);
        r[5] = [0.0, 0.0, -5.0];
        assert!(matches!(
            Observations::from_means(&plan, &r, 9.81),
            Err(Error::ReadingOutOfRange { position: 6, .. })
        ));
        let samples = vec![Sample {
            position: 19,
            reading: [9.81, 0.0, 0.0],
            direction: None,
        }];
        assert!(matches!(
            Observations::from_samples(&plan, &samples, 9.81),
            Err(Error::BadPosition { position: 19, .. })
        ));
        let samples = vec![Sample {
            position: 1,
            reading: [9.81, 0.0, 0.0],
            direction: None,
        }];
        let e = Observations::from_samples(&plan, &samples, 9.81).unwrap_err();
        assert!(
            e.to_string().contains("no samples for position(s) 2, 3"),
            "{e}"
        );
        assert!(matches!(
            Observations::from_means(&plan, &ideal_means(&plan, 9.81), -1.0),
            Err(Error::InvalidOption { .. })
        ));
    }

    #[test]
    fn measured_directions_are_checked_and_kept() {
        let plan = Plan::six();
        let obs = Observations::from_means(&plan, &ideal_means(&plan, 9.81), 9.81).unwrap();
        let mut d: Vec<[f64; 3]> = plan
            .unit_vectors()
            .iter()
            .map(|n| [n.x, n.y, n.z])
            .collect();
        d[2] = [0.0, 1.2, 0.0];
        assert!(matches!(
            obs.clone().with_directions(&d),
            Err(Error::NotUnitDirection { position: 3, .. })
        ));
        d[2] = [0.0, 1.0, 0.0];
        let obs = obs.with_directions(&d).unwrap();
        assert!(obs.positions().iter().all(|p| p.measured_direction));
        assert!(obs.clone().with_directions(&d[..5]).is_err());
    }
}
