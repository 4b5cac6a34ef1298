//! Annotated intervals: the static intervals (and rotations) of a recording given by a file
//! instead of found by the detector, and the statistics of any set of intervals over every
//! triad of a recording in one pass.
//!
//! Two files are read:
//!
//! * **imucal's section list** (`*_session_list.json`, written by imucal's annotation GUI as
//!   `pandas.DataFrame.to_json`, read back by `pd.read_json(...).T`): for each section label
//!   its `start` and `end` sample, positional row numbers from 0 with the end excluded (imucal
//!   slices `data.iloc[start:end]`). Both JSON orientations are accepted
//!   (`{"x_p": {"start": 540, "end": 1271}, ...}` and `{"start": {"x_p": 540, ...}, "end":
//!   {...}}`), and the CSV form `section_list.to_csv()` (`,start,end` then `x_p,540,1271`).
//!   The static faces `x_p … z_a` become the static intervals (in time order); `x_rot … z_rot` are kept as
//!   [`Annotations::rotations`] for the gyro stage ([`crate::gyro::calibrate_imu`]). An entry
//!   may state what it is (an accalib extension, docs/method.md 10.5): `"angle_deg": A` (a
//!   rotation of A degrees about the vertical, instead of `--rotation-angle`) or
//!   `"rate_deg_s": W` (a turntable at the constant rate W deg/s about the vertical over the
//!   whole interval); such an entry may have any label (`turntable_1`). Other labels are
//!   refused.
//! * **accalib's own `segments --json`** (`accalib.segments/1`), edited by hand: each entry of
//!   `segmentation.segments` with `start_s` and `end_s` (s, both included) is an interval; an
//!   entry whose `status` is rejected stays rejected, any other is kept. Means and spreads are
//!   recomputed from the recording, never taken from the file, so a user corrects detection by
//!   moving, deleting or adding intervals. A plain array of `{"start_s", "end_s"}` objects is
//!   accepted too.
//!
//! Entry points: [`Annotations`], [`Interval`], [`parse_sections`], [`parse_segments`],
//! [`read_sections`], [`read_segments`], [`interval_statistics`].

use crate::error::{Error, Result};
use crate::io::columns::quote;
use crate::recording::common::parse_err;
use crate::recording::detect::{FloorSource, Segment, SegmentStatus, Segmentation};
use crate::recording::source::{RecordingSource, for_each_record};
use serde_json::Value;
use std::path::Path;

/// Where an interval starts or ends.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Bound {
    /// A row number from 0 (the first data row is 0).
    Sample(usize),
    /// A time (s).
    Time(f64),
}

/// What an annotated interval is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntervalKind {
    /// The block rests in one position.
    Static,
    /// A rotation about one axis (imucal's `x_rot`, `y_rot`, `z_rot`), for the gyro stage.
    Rotation,
}

/// What the file states about a rotation interval (docs/method.md 10.5).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KnownMotion {
    /// A rotation by this many degrees about the vertical (right-handed about up).
    AngleDeg(f64),
    /// A constant rate (deg/s) about the vertical over the whole interval (a turntable).
    RateDegS(f64),
}

/// One annotated interval: samples `start ≤ i < end` for sample bounds (imucal's slice),
/// times `start ≤ t ≤ end` for time bounds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    /// The label in the file (`x_p`, `z_rot`), when it has one.
    pub label: Option<String>,
    /// Static or rotation.
    pub kind: IntervalKind,
    /// First sample or time.
    pub start: Bound,
    /// End (excluded for samples, included for times).
    pub end: Bound,
    /// Rejected in the file (an accalib segment marked rejected): shown, not used.
    pub rejected: bool,
    /// For a rotation: its angle or rate as the file states it (`None`: the angle of
    /// `--rotation-angle`, imucal's −360° by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub known: Option<KnownMotion>,
}

impl Interval {
    fn contains(&self, row: usize, t: f64) -> bool {
        let after = match self.start {
            Bound::Sample(s) => row >= s,
            Bound::Time(s) => t >= s,
        };
        let before = match self.end {
            Bound::Sample(e) => row < e,
            Bound::Time(e) => t <= e,
        };
        after && before
    }

    fn ended(&self, row: usize, t: f64) -> bool {
        match self.end {
            Bound::Sample(e) => row >= e,
            Bound::Time(e) => t > e,
        }
    }

    fn describe(&self) -> String {
        let b = |x: Bound| match x {
            Bound::Sample(s) => format!("sample {s}"),
            Bound::Time(t) => format!("{t} s"),
        };
        format!(
            "{}{} to {}",
            self.label
                .as_ref()
                .map_or_else(String::new, |l| format!("`{}`: ", quote(l))),
            b(self.start),
            b(self.end)
        )
    }
}

/// The file an annotation came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AnnotationFormat {
    /// imucal's section list.
    ImucalSections,
    /// accalib's `segments --json`.
    AccalibSegments,
}

/// Annotated intervals of a recording.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Annotations {
    /// Which file format.
    pub format: AnnotationFormat,
    /// The static intervals, in the file's order.
    pub statics: Vec<Interval>,
    /// The rotations (imucal's `x_rot … z_rot`), kept for the gyro stage.
    pub rotations: Vec<Interval>,
}

impl Annotations {
    /// The same annotations with their sample bounds moved to a range of rows starting at
    /// `first` (row `first` becomes 0; times are kept).
    pub fn shifted(&self, first: usize) -> Annotations {
        let mv = |b: Bound| match b {
            Bound::Sample(s) => Bound::Sample(s.saturating_sub(first)),
            t => t,
        };
        let f = |v: &Vec<Interval>| {
            v.iter()
                .map(|i| Interval {
                    start: mv(i.start),
                    end: mv(i.end),
                    ..i.clone()
                })
                .collect()
        };
        Annotations {
            format: self.format,
            statics: f(&self.statics),
            rotations: f(&self.rotations),
        }
    }

    /// The plan the annotation implies, with why: imucal's six faces (`x_p`, `x_a`, `y_p`,
    /// `y_a`, `z_p`, `z_a`, each once) are the six-position plan; anything else implies none.
    pub fn implied_plan(&self) -> Option<(crate::method::plan::Plan, String)> {
        const FACES: [&str; 6] = ["x_p", "x_a", "y_p", "y_a", "z_p", "z_a"];
        let labels: Vec<&str> = self
            .statics
            .iter()
            .filter(|i| !i.rejected)
            .filter_map(|i| i.label.as_deref())
            .collect();
        let all = FACES
            .iter()
            .all(|f| labels.iter().filter(|l| l.eq_ignore_ascii_case(f)).count() == 1);
        (all && labels.len() == 6).then(|| {
            (
                crate::method::plan::Plan::six(),
                format!(
                    "plan six inferred: the section list names imucal's six faces ({}){}; give --plan to use another",
                    FACES.join(", "),
                    if self.rotations.is_empty() {
                        String::new()
                    } else {
                        format!(
                            ", and its {} rotation(s) are the gyro's annotated motions (the gyro is calibrated too when the recording has gyro columns, its unit told by the rotations unless --gyro-unit gives it)",
                            self.rotations.len()
                        )
                    }
                ),
            )
        })
    }
}

const STATIC_LABELS: [&str; 6] = ["x_p", "x_a", "y_p", "y_a", "z_p", "z_a"];
const ROTATION_LABELS: [&str; 3] = ["x_rot", "y_rot", "z_rot"];

fn sample_of(v: &Value, label: &str, what: &str, name: &str) -> Result<usize> {
    let bad = || {
        parse_err(
            label,
            None,
            None,
            format!(
                "section `{}`: `{what}` must be a sample number (a whole number ≥ 0), got {}",
                quote(name),
                quote(&v.to_string())
            ),
        )
    };
    match v {
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                return usize::try_from(u).map_err(|_| bad());
            }
            let f = n.as_f64().ok_or_else(bad)?;
            if f >= 0.0 && f.fract() == 0.0 && f < 1e15 {
                Ok(f as usize)
            } else {
                Err(bad())
            }
        }
        _ => Err(bad()),
    }
}

fn section(
    name: &str,
    start: usize,
    end: usize,
    known: Option<KnownMotion>,
    label: &str,
) -> Result<Interval> {
    let n = name.trim().to_ascii_lowercase();
    let kind = if STATIC_LABELS.contains(&n.as_str()) {
        if known.is_some() {
            return Err(parse_err(
                label,
                None,
                None,
                format!(
                    "section `{}` is a static face; `angle_deg` and `rate_deg_s` are for rotations",
                    quote(name)
                ),
            ));
        }
        IntervalKind::Static
    } else if ROTATION_LABELS.contains(&n.as_str()) || known.is_some() {
        IntervalKind::Rotation
    } else {
        return Err(parse_err(
            label,
            None,
            None,
            format!(
                "unknown section `{}`; imucal's section list has x_p, x_a, y_p, y_a, z_p, z_a (static faces) and x_rot, y_rot, z_rot (rotations); a rotation of another name needs its `angle_deg` or its turntable rate `rate_deg_s`",
                quote(name)
            ),
        ));
    };
    if end <= start {
        return Err(parse_err(
            label,
            None,
            None,
            format!(
                "section `{}` ends (sample {end}) before it starts (sample {start}); the end is the first sample after the section",
                quote(name)
            ),
        ));
    }
    Ok(Interval {
        label: Some(n),
        kind,
        start: Bound::Sample(start),
        end: Bound::Sample(end),
        rejected: false,
        known,
    })
}

/// The optional `angle_deg` or `rate_deg_s` of a section entry.
fn known_motion(
    entry: &serde_json::Map<String, Value>,
    name: &str,
    label: &str,
) -> Result<Option<KnownMotion>> {
    let number = |k: &str| -> Result<Option<f64>> {
        match entry.get(k) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => match v.as_f64().filter(|x| x.is_finite()) {
                Some(x) => Ok(Some(x)),
                None => Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "section `{}`: `{k}` must be a finite number, got {v}",
                        quote(name)
                    ),
                )),
            },
        }
    };
    match (number("angle_deg")?, number("rate_deg_s")?) {
        (Some(_), Some(_)) => Err(parse_err(
            label,
            None,
            None,
            format!(
                "section `{}` gives both `angle_deg` and `rate_deg_s`; give the angle of a rotation or the rate of a turntable",
                quote(name)
            ),
        )),
        (Some(a), None) if a != 0.0 => Ok(Some(KnownMotion::AngleDeg(a))),
        (None, Some(w)) if w != 0.0 => Ok(Some(KnownMotion::RateDegS(w))),
        (None, None) => Ok(None),
        _ => Err(parse_err(
            label,
            None,
            None,
            format!(
                "section `{}`: a rotation of 0 is no rotation; give a nonzero `angle_deg` or `rate_deg_s`",
                quote(name)
            ),
        )),
    }
}

fn from_sections(mut list: Vec<Interval>, label: &str) -> Result<Annotations> {
    // In time order (a JSON object's keys come in any order).
    list.sort_by_key(|i| match i.start {
        Bound::Sample(s) => s,
        Bound::Time(_) => 0,
    });
    let (statics, rotations): (Vec<_>, Vec<_>) = list
        .into_iter()
        .partition(|i| i.kind == IntervalKind::Static);
    if statics.is_empty() {
        return Err(parse_err(
            label,
            None,
            None,
            "the section list has no static section (x_p, x_a, y_p, y_a, z_p, z_a)".into(),
        ));
    }
    for (i, a) in statics.iter().chain(&rotations).enumerate() {
        if statics
            .iter()
            .chain(&rotations)
            .take(i)
            .any(|b| b.label == a.label)
        {
            return Err(parse_err(
                label,
                None,
                None,
                format!(
                    "section `{}` is given twice",
                    a.label.as_deref().unwrap_or("")
                ),
            ));
        }
    }
    Ok(Annotations {
        format: AnnotationFormat::ImucalSections,
        statics,
        rotations,
    })
}

/// imucal's section list (JSON in either orientation, or its CSV form), see the module docs.
pub fn parse_sections(text: &str, label: &str) -> Result<Annotations> {
    let trimmed = text.trim_start_matches('\u{feff}').trim_start();
    if !trimmed.starts_with('{') {
        return parse_sections_csv(trimmed, label);
    }
    let v: Value = serde_json::from_str(trimmed).map_err(|e| {
        parse_err(
            label,
            Some(e.line()),
            Some(e.column()),
            format!(
                "not an imucal section list: {}; expected {{\"x_p\": {{\"start\": N, \"end\": M}}, ...}}",
                quote(&e.to_string())
            ),
        )
    })?;
    let Value::Object(map) = v else {
        unreachable!("starts with a brace")
    };
    let mut list = Vec::new();
    let columns_orient = map.contains_key("start") && map.contains_key("end");
    if columns_orient {
        let (Some(Value::Object(starts)), Some(Value::Object(ends))) =
            (map.get("start"), map.get("end"))
        else {
            return Err(parse_err(
                label,
                None,
                None,
                "`start` and `end` must map section labels to sample numbers".into(),
            ));
        };
        for (name, s) in starts {
            let e = ends.get(name).ok_or_else(|| {
                parse_err(
                    label,
                    None,
                    None,
                    format!("section `{}` has a start but no end", quote(name)),
                )
            })?;
            list.push(section(
                name,
                sample_of(s, label, "start", name)?,
                sample_of(e, label, "end", name)?,
                None,
                label,
            )?);
        }
    } else {
        for (name, entry) in &map {
            let Value::Object(se) = entry else {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "section `{}` must be {{\"start\": N, \"end\": M}}",
                        quote(name)
                    ),
                ));
            };
            let get = |k: &str| {
                se.get(k).ok_or_else(|| {
                    parse_err(
                        label,
                        None,
                        None,
                        format!("section `{}` has no `{k}`", quote(name)),
                    )
                })
            };
            list.push(section(
                name,
                sample_of(get("start")?, label, "start", name)?,
                sample_of(get("end")?, label, "end", name)?,
                known_motion(se, name, label)?,
                label,
            )?);
        }
    }
    from_sections(list, label)
}

fn parse_sections_csv(text: &str, label: &str) -> Result<Annotations> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(parse_err(
            label,
            None,
            None,
            "the section list is empty".into(),
        ));
    };
    let names: Vec<String> = header
        .split(',')
        .map(crate::io::columns::normalise_name)
        .collect();
    let (Some(si), Some(ei)) = (
        names.iter().position(|n| n == "start"),
        names.iter().position(|n| n == "end"),
    ) else {
        return Err(parse_err(
            label,
            Some(1),
            None,
            format!(
                "not an imucal section list: the header `{}` has no `start` and `end` columns (expected `,start,end` then one row per section)",
                quote(header)
            ),
        ));
    };
    let mut list = Vec::new();
    for (i, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != names.len() {
            return Err(parse_err(
                label,
                Some(i + 1),
                None,
                format!(
                    "the row has {} fields, the header {}: `{}`",
                    f.len(),
                    names.len(),
                    quote(line)
                ),
            ));
        }
        let li = (0..f.len()).find(|&k| k != si && k != ei).unwrap_or(0);
        let num = |k: usize, what: &str| -> Result<usize> {
            f[k].parse::<usize>().map_err(|_| {
                parse_err(
                    label,
                    Some(i + 1),
                    Some(k + 1),
                    format!("`{what}` must be a sample number, got `{}`", quote(f[k])),
                )
            })
        };
        list.push(section(
            f[li],
            num(si, "start")?,
            num(ei, "end")?,
            None,
            label,
        )?);
    }
    from_sections(list, label)
}

/// accalib's `segments --json` output (possibly edited), or a plain array of
/// `{"start_s", "end_s"}`; see the module docs.
pub fn parse_segments(text: &str, label: &str) -> Result<Annotations> {
    let v: Value = serde_json::from_str(text).map_err(|e| {
        parse_err(
            label,
            Some(e.line()),
            Some(e.column()),
            format!(
                "not a segments file: {}; expected the output of `accalib segments --json`",
                quote(&e.to_string())
            ),
        )
    })?;
    let list = match &v {
        Value::Array(a) => a,
        Value::Object(m) => {
            if let Some(Value::String(f)) = m.get("format")
                && f != "accalib.segments/1"
            {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!("field `format`: `{}` is not `accalib.segments/1`", quote(f)),
                ));
            }
            match m
                .get("segmentation")
                .and_then(|s| s.get("segments"))
                .or_else(|| m.get("segments"))
            {
                Some(Value::Array(a)) => a,
                _ => {
                    return Err(parse_err(
                        label,
                        None,
                        None,
                        "no `segmentation.segments` array; expected the output of `accalib segments --json`".into(),
                    ));
                }
            }
        }
        _ => {
            return Err(parse_err(
                label,
                None,
                None,
                "expected the JSON object `accalib segments --json` writes, or an array of {\"start_s\", \"end_s\"}".into(),
            ));
        }
    };
    let mut statics = Vec::with_capacity(list.len());
    for (i, s) in list.iter().enumerate() {
        let field = |k: &str| -> Result<f64> {
            s.get(k)
                .and_then(Value::as_f64)
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    parse_err(
                        label,
                        None,
                        None,
                        format!("segment {}: `{k}` must be a number of seconds", i + 1),
                    )
                })
        };
        let (a, b) = (field("start_s")?, field("end_s")?);
        if b < a {
            return Err(parse_err(
                label,
                None,
                None,
                format!("segment {}: `end_s` {b} is before `start_s` {a}", i + 1),
            ));
        }
        // `status` is {"status": "kept"} as written, or a plain string when edited.
        let status = s.get("status");
        let word = status
            .and_then(|x| x.get("status").or(Some(x)))
            .and_then(Value::as_str)
            .unwrap_or("kept");
        statics.push(Interval {
            label: Some(format!("{}", i + 1)),
            kind: IntervalKind::Static,
            start: Bound::Time(a),
            end: Bound::Time(b),
            rejected: word.eq_ignore_ascii_case("rejected"),
            known: None,
        });
    }
    if statics.iter().all(|s| s.rejected) {
        return Err(Error::Empty {
            what: format!("the segments file {label}"),
            hint: "it lists no kept interval; give at least one `start_s`, `end_s` pair".into(),
        });
    }
    Ok(Annotations {
        format: AnnotationFormat::AccalibSegments,
        statics,
        rotations: Vec::new(),
    })
}

fn read_text(path: &Path, what: &str) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e, what))
}

/// Read imucal's section list ([`parse_sections`]).
pub fn read_sections(path: &Path) -> Result<Annotations> {
    parse_sections(
        &read_text(path, "cannot read the section list")?,
        &path.display().to_string(),
    )
}

/// Read a segments file ([`parse_segments`]).
pub fn read_segments(path: &Path) -> Result<Annotations> {
    parse_segments(
        &read_text(path, "cannot read the segments file")?,
        &path.display().to_string(),
    )
}

/// Running mean and M2 per axis (Welford).
#[derive(Debug, Clone, Copy, Default)]
struct Stats {
    n: usize,
    mean: [f64; 3],
    m2: [f64; 3],
    t0: f64,
    t1: f64,
}

impl Stats {
    fn push(&mut self, t: f64, a: [f64; 3]) {
        if self.n == 0 {
            self.t0 = t;
        }
        self.t1 = t;
        self.n += 1;
        let n = self.n as f64;
        for k in 0..3 {
            let d = a[k] - self.mean[k];
            self.mean[k] += d / n;
            self.m2[k] += d * (a[k] - self.mean[k]);
        }
    }

    fn std(&self) -> [f64; 3] {
        if self.n < 2 {
            return [0.0; 3];
        }
        self.m2.map(|m| (m / (self.n - 1) as f64).max(0.0).sqrt())
    }
}

/// The segmentation of every triad of `source` over the given intervals, in one pass: each
/// interval's samples, mean and spread per triad (in the source's triad order). Intervals
/// marked rejected keep a rejection (too short, with their own duration) and are not used
/// by matching. An interval with no sample in the recording is an error naming it.
pub fn interval_statistics(
    source: &RecordingSource<'_>,
    intervals: &[Interval],
) -> Result<Vec<Segmentation>> {
    if intervals.is_empty() {
        return Err(Error::Empty {
            what: "the annotated intervals".into(),
            hint: "give at least one static interval".into(),
        });
    }
    let mut order: Vec<usize> = (0..intervals.len()).collect();
    let key = |i: &Interval| match i.start {
        Bound::Sample(s) => s as f64,
        Bound::Time(t) => t,
    };
    let by_samples = matches!(intervals[0].start, Bound::Sample(_));
    order.sort_by(|&a, &b| key(&intervals[a]).total_cmp(&key(&intervals[b])));
    let mut stats: Vec<Vec<Stats>> = Vec::new();
    // Batch means of every interval's samples, for the noise of its mean (docs/method.md 4.8).
    let mut batches: Vec<Vec<crate::method::observe::BatchMeans>> = Vec::new();
    let mut next = 0usize;
    let mut active: Vec<usize> = Vec::new();
    let mut row = 0usize;
    let mut triads = 0usize;
    let info = for_each_record(source, |t, a| {
        if stats.is_empty() {
            triads = a.len();
            stats = vec![vec![Stats::default(); a.len()]; intervals.len()];
            batches = vec![vec![Default::default(); a.len()]; intervals.len()];
        }
        while next < order.len() && {
            let iv = &intervals[order[next]];
            match iv.start {
                Bound::Sample(s) => row >= s,
                Bound::Time(s) => t >= s,
            }
        } {
            active.push(order[next]);
            next += 1;
        }
        active.retain(|&i| !intervals[i].ended(row, t));
        for &i in &active {
            if intervals[i].contains(row, t) {
                for (k, r) in a.iter().enumerate() {
                    stats[i][k].push(t, *r);
                    batches[i][k].push(*r, 1);
                }
            }
        }
        row += 1;
        Ok(true)
    })?;
    let mut out = Vec::with_capacity(triads);
    for k in 0..triads {
        let mut segments = Vec::with_capacity(intervals.len());
        for (i, iv) in intervals.iter().enumerate() {
            let s = stats[i][k];
            if s.n == 0 && !iv.rejected {
                return Err(parse_err(
                    "the annotations",
                    None,
                    None,
                    format!(
                        "interval {} ({}) holds no sample of the recording ({} samples{}); check the annotation belongs to this recording",
                        i + 1,
                        iv.describe(),
                        row,
                        if by_samples {
                            String::new()
                        } else {
                            format!(", {:.3} s to {:.3} s", info.start_s, info.end_s)
                        }
                    ),
                ));
            }
            let std = s.std();
            let noise = (s.n > 0)
                .then(|| batches[i][k].finish((s.n > 1).then(|| (s.t1 - s.t0) / (s.n - 1) as f64)));
            segments.push(Segment {
                index: i + 1,
                start_s: s.t0,
                end_s: s.t1,
                samples: s.n,
                mean: s.mean,
                spread: std,
                status: if iv.rejected {
                    SegmentStatus::Rejected(crate::recording::detect::RejectReason::TooShort {
                        duration_s: s.t1 - s.t0,
                        min_dwell_s: f64::INFINITY,
                    })
                } else {
                    SegmentStatus::Kept
                },
                position: None,
                noise,
            });
        }
        let mut spreads: Vec<f64> = segments
            .iter()
            .map(|s| {
                ((s.spread[0].powi(2) + s.spread[1].powi(2) + s.spread[2].powi(2)) / 3.0).sqrt()
            })
            .collect();
        spreads.sort_by(|a, b| a.total_cmp(b));
        let floor = spreads[spreads.len() / 2];
        out.push(Segmentation {
            segments,
            noise_floor: floor,
            floor_source: FloorSource::Annotated,
            threshold: floor,
            windows: 0,
            samples: info.samples,
            duration_s: info.end_s - info.start_s,
            norm_trace: Vec::new(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn imucal_section_lists_in_every_form() {
        let index = r#"{"x_p":{"start":540,"end":1271},"x_a":{"start":1620,"end":2361},"y_p":{"start":2814,"end":3298},"y_a":{"start":3740,"end":4152},"z_p":{"start":4522,"end":4975},"z_a":{"start":5376,"end":5983},"x_rot":{"start":6770,"end":7093},"y_rot":{"start":8081,"end":8405},"z_rot":{"start":9205,"end":9512}}"#;
        let a = parse_sections(index, "s.json").unwrap();
        assert_eq!(a.statics.len(), 6);
        assert_eq!(a.rotations.len(), 3);
        assert_eq!(a.statics[0].start, Bound::Sample(540));
        assert_eq!(a.rotations[2].end, Bound::Sample(9512));
        let columns = r#"{"start":{"x_p":540,"x_rot":6770},"end":{"x_p":1271,"x_rot":7093}}"#;
        let b = parse_sections(columns, "s.json").unwrap();
        assert_eq!(b.statics[0].end, Bound::Sample(1271));
        assert_eq!(b.rotations[0].kind, IntervalKind::Rotation);
        let csv = ",start,end\nx_p,540,1271\nz_rot,9205,9512\n";
        let c = parse_sections(csv, "s.csv").unwrap();
        assert_eq!(c.statics[0].start, Bound::Sample(540));
        let e = parse_sections(r#"{"w_p":{"start":1,"end":2}}"#, "s.json").unwrap_err();
        assert!(e.to_string().contains("unknown section `w_p`"), "{e}");
        let e = parse_sections(r#"{"x_p":{"start":5,"end":2}}"#, "s.json").unwrap_err();
        assert!(e.to_string().contains("ends (sample 2) before"), "{e}");
        let e = parse_sections(r#"{"x_p":{"start":-5,"end":2}}"#, "s.json").unwrap_err();
        assert!(e.to_string().contains("must be a sample number"), "{e}");
    }

    #[test]
    fn segments_files_edited_by_hand() {
        let text = r#"{"format": "accalib.segments/1", "segmentation": {"segments": [
            {"index": 1, "start_s": 1.0, "end_s": 3.0, "status": {"status": "kept"}},
            {"index": 2, "start_s": 4.0, "end_s": 5.0, "status": {"status": "rejected", "reason": {"kind": "too-short"}}},
            {"start_s": 6.0, "end_s": 9.5, "status": "kept"}]}}"#;
        let a = parse_segments(text, "seg.json").unwrap();
        assert_eq!(a.statics.len(), 3);
        assert!(a.statics[1].rejected && !a.statics[2].rejected);
        assert_eq!(a.statics[2].end, Bound::Time(9.5));
        let e = parse_segments(r#"[{"start_s": 2, "end_s": 1}]"#, "seg.json").unwrap_err();
        assert!(e.to_string().contains("before `start_s`"), "{e}");
    }

    #[test]
    fn statistics_of_every_triad_in_one_pass() {
        let readings: Vec<[f64; 3]> = (0..100)
            .map(|i| {
                if i < 50 {
                    [1.0, 0.0, 0.0]
                } else {
                    [0.0, 2.0, 0.0]
                }
            })
            .collect();
        let src = RecordingSource::Memory {
            readings: &readings,
            times: None,
            rate_hz: Some(10.0),
        };
        let iv = |s, e| Interval {
            label: None,
            kind: IntervalKind::Static,
            start: Bound::Sample(s),
            end: Bound::Sample(e),
            rejected: false,
            known: None,
        };
        let seg = interval_statistics(&src, &[iv(10, 40), iv(60, 90)]).unwrap();
        assert_eq!(seg.len(), 1);
        assert_eq!(seg[0].segments[0].samples, 30);
        assert_eq!(seg[0].segments[1].mean, [0.0, 2.0, 0.0]);
        assert!((seg[0].segments[1].start_s - 6.0).abs() < 1e-12);
        let e = interval_statistics(&src, &[iv(10, 40), iv(200, 300)]).unwrap_err();
        assert!(e.to_string().contains("holds no sample"), "{e}");
    }
}
