//! File formats shared by the CLI and the Python package: the observation CSV/JSON input, plan
//! files, the versioned calibration file (`accalib.calibration/1`), and writes that land whole
//! or not at all.
//!
//! Observation CSV: a header with `position,a1,a2,a3` and optionally `n1,n2,n3` (the measured
//! direction of the specific force in stand coordinates, pointing up); one row per sample or
//! per averaged position; other columns are ignored. Positions are numbered from 1 in plan
//! order. JSON input: an array of objects with the same fields.
//!
//! Entry points: [`read_samples`], [`parse_samples_csv`], [`parse_samples_json`],
//! [`write_samples_csv`], [`read_plan`], [`infer_plan`], [`CalibrationFile`],
//! [`write_atomic`].

use crate::error::{Error, Result};
use crate::estimate::Estimator;
use crate::model::{
    Calibration, Guaranteed, InconsistentPosition, IterationRecord, Parameters, PositionResidual,
    Stop, TriadModel,
};
use crate::observe::Sample;
use crate::param::PARAM_COUNT;
use crate::plan::Plan;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::io::{Read, Write};
use std::path::Path;

/// The format tag of the calibration file.
pub const CALIBRATION_FORMAT: &str = "accalib.calibration/1";

/// The correction formula, in words, written into every calibration file.
pub const CORRECTION_TEXT: &str = "f = inverse(matrix) * (a - bias): a is the raw reading (a1, a2, a3) in the unit of bias; f is the specific force in the same unit, in the block frame closest to the sensitive axes (each pair of axes tilted symmetrically by half its skew angle); matrix = I + Z is symmetric, its square is the Gram matrix of the sensitive axes";

fn io_error(path: &Path, e: std::io::Error, what: &str) -> Error {
    Error::Io {
        path: path.display().to_string(),
        message: format!("{what}: {e}"),
    }
}

fn parse_error(path: &str, line: Option<usize>, column: Option<usize>, message: String) -> Error {
    Error::Parse {
        path: path.to_string(),
        line,
        column,
        message,
    }
}

/// Read observation samples from a `.csv` or `.json` file.
pub fn read_samples(path: &Path) -> Result<Vec<Sample>> {
    let label = path.display().to_string();
    let mut f =
        std::fs::File::open(path).map_err(|e| io_error(path, e, "cannot open the input file"))?;
    if path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.eq_ignore_ascii_case("json"))
        == Some(true)
    {
        let mut s = String::new();
        f.read_to_string(&mut s)
            .map_err(|e| io_error(path, e, "cannot read the input file"))?;
        parse_samples_json(&s, &label)
    } else {
        parse_samples_csv(f, &label)
    }
}

const REQUIRED: [&str; 4] = ["position", "a1", "a2", "a3"];
const DIRECTION: [&str; 3] = ["n1", "n2", "n3"];

fn normalise_name(s: &str) -> String {
    s.trim().trim_start_matches('\u{feff}').to_ascii_lowercase()
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Parse observation samples from CSV text (see the module docs for the columns).
pub fn parse_samples_csv(reader: impl Read, label: &str) -> Result<Vec<Sample>> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(reader);
    let headers = rdr
        .headers()
        .map_err(|e| parse_error(label, Some(1), None, format!("cannot read the header: {e}")))?
        .clone();
    let names: Vec<String> = headers.iter().map(normalise_name).collect();
    if names.iter().all(|n| n.is_empty()) {
        return Err(parse_error(
            label,
            None,
            None,
            "the file is empty; expected a header `position,a1,a2,a3` (optionally `,n1,n2,n3`) and one row per sample or position".into(),
        ));
    }
    let find = |want: &str| names.iter().position(|n| n == want);
    let known: BTreeSet<&str> = REQUIRED.iter().chain(DIRECTION.iter()).copied().collect();
    let unknown: Vec<&String> = names
        .iter()
        .filter(|n| !known.contains(n.as_str()))
        .collect();
    let mut missing = Vec::new();
    let mut idx = [0usize; 4];
    for (k, want) in REQUIRED.iter().enumerate() {
        match find(want) {
            Some(i) => idx[k] = i,
            None => missing.push(*want),
        }
    }
    let suggest = |want: &str| -> String {
        unknown
            .iter()
            .filter(|u| edit_distance(u, want) <= 2 || u.replace(['_', ' ', '-'], "") == want)
            .map(|u| format!(" (is `{u}` meant to be `{want}`?)"))
            .next()
            .unwrap_or_default()
    };
    if !missing.is_empty() {
        let hints: String = missing.iter().map(|m| suggest(m)).collect();
        return Err(parse_error(
            label,
            Some(1),
            None,
            format!(
                "missing column(s) {}{hints}; the header has `{}`; expected `position,a1,a2,a3` and optionally `n1,n2,n3`",
                missing
                    .iter()
                    .map(|m| format!("`{m}`"))
                    .collect::<Vec<_>>()
                    .join(", "),
                headers.iter().collect::<Vec<_>>().join(","),
            ),
        ));
    }
    let dir_idx: Vec<Option<usize>> = DIRECTION.iter().map(|d| find(d)).collect();
    let n_dirs = dir_idx.iter().filter(|d| d.is_some()).count();
    if n_dirs != 0 && n_dirs != 3 {
        let absent: Vec<&str> = DIRECTION
            .iter()
            .zip(&dir_idx)
            .filter(|(_, i)| i.is_none())
            .map(|(d, _)| *d)
            .collect();
        let hints: String = absent.iter().map(|m| suggest(m)).collect();
        return Err(parse_error(
            label,
            Some(1),
            None,
            format!(
                "the direction columns must come as all of n1, n2, n3 or none; missing {}{hints}",
                absent.join(", ")
            ),
        ));
    }
    if n_dirs == 0 {
        for d in DIRECTION {
            let h = suggest(d);
            if !h.is_empty() {
                return Err(parse_error(
                    label,
                    Some(1),
                    None,
                    format!("unrecognised column{h}; rename it or remove it"),
                ));
            }
        }
    }
    let mut out = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map(|p| p.line() as usize);
                return Err(parse_error(
                    label,
                    line,
                    None,
                    format!("malformed CSV: {e}"),
                ));
            }
        }
        let line = record.position().map(|p| p.line() as usize);
        let cell = |i: usize, name: &str| -> Result<f64> {
            let text = record.get(i).unwrap_or("");
            let v: f64 = text.parse().map_err(|_| {
                parse_error(
                    label,
                    line,
                    Some(i + 1),
                    format!("column `{name}`: `{text}` is not a number"),
                )
            })?;
            if !v.is_finite() {
                return Err(parse_error(
                    label,
                    line,
                    Some(i + 1),
                    format!(
                        "column `{name}`: `{text}` is not a finite number; repair or remove that row"
                    ),
                ));
            }
            Ok(v)
        };
        let ptext = record.get(idx[0]).unwrap_or("");
        let position: usize = ptext.parse().ok().filter(|&p| p > 0).ok_or_else(|| {
            parse_error(
                label,
                line,
                Some(idx[0] + 1),
                format!("column `position`: `{ptext}` is not a position number (1, 2, ...)"),
            )
        })?;
        let reading = [
            cell(idx[1], "a1")?,
            cell(idx[2], "a2")?,
            cell(idx[3], "a3")?,
        ];
        let direction = if n_dirs == 3 {
            Some([
                cell(dir_idx[0].expect("checked"), "n1")?,
                cell(dir_idx[1].expect("checked"), "n2")?,
                cell(dir_idx[2].expect("checked"), "n3")?,
            ])
        } else {
            None
        };
        out.push(Sample {
            position,
            reading,
            direction,
        });
    }
    if out.is_empty() {
        return Err(parse_error(
            label,
            None,
            None,
            "the file has a header but no data rows; expected one row per sample or position"
                .into(),
        ));
    }
    Ok(out)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonRow {
    position: usize,
    a1: f64,
    a2: f64,
    a3: f64,
    n1: Option<f64>,
    n2: Option<f64>,
    n3: Option<f64>,
}

/// Parse observation samples from JSON: an array of `{position, a1, a2, a3[, n1, n2, n3]}`.
pub fn parse_samples_json(text: &str, label: &str) -> Result<Vec<Sample>> {
    if text.trim().is_empty() {
        return Err(parse_error(
            label,
            None,
            None,
            "the file is empty; expected a JSON array of {position, a1, a2, a3} objects".into(),
        ));
    }
    let rows: Vec<JsonRow> = serde_json::from_str(text).map_err(|e| {
        parse_error(
            label,
            Some(e.line()),
            Some(e.column()),
            format!("{e}; expected an array of {{\"position\", \"a1\", \"a2\", \"a3\"}} objects (optionally \"n1\", \"n2\", \"n3\")"),
        )
    })?;
    if rows.is_empty() {
        return Err(parse_error(
            label,
            None,
            None,
            "the array is empty; expected one object per sample or position".into(),
        ));
    }
    rows.into_iter()
        .enumerate()
        .map(|(i, r)| {
            let direction = match (r.n1, r.n2, r.n3) {
                (Some(a), Some(b), Some(c)) => Some([a, b, c]),
                (None, None, None) => None,
                _ => {
                    return Err(parse_error(
                        label,
                        None,
                        None,
                        format!("row {}: give all of n1, n2, n3 or none", i + 1),
                    ));
                }
            };
            if r.position == 0 {
                return Err(parse_error(
                    label,
                    None,
                    None,
                    format!("row {}: positions are numbered from 1", i + 1),
                ));
            }
            Ok(Sample {
                position: r.position,
                reading: [r.a1, r.a2, r.a3],
                direction,
            })
        })
        .collect()
}

/// Write samples as observation CSV (with `n1,n2,n3` when the samples carry directions).
pub fn write_samples_csv(samples: &[Sample], mut w: impl Write) -> std::io::Result<()> {
    let dirs = samples.first().and_then(|s| s.direction).is_some();
    if dirs {
        writeln!(w, "position,a1,a2,a3,n1,n2,n3")?;
    } else {
        writeln!(w, "position,a1,a2,a3")?;
    }
    for s in samples {
        write!(
            w,
            "{},{:e},{:e},{:e}",
            s.position, s.reading[0], s.reading[1], s.reading[2]
        )?;
        if let Some(d) = s.direction {
            write!(w, ",{:e},{:e},{:e}", d[0], d[1], d[2])?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// A plan by name, or from a file: CSV with a header `n1,n2,n3` (one row per position) or JSON
/// `{"name": ..., "directions": [[n1, n2, n3], ...]}`.
pub fn read_plan(name_or_path: &str) -> Result<Plan> {
    let path = Path::new(name_or_path);
    if !path.exists() {
        return Plan::by_name(name_or_path).map_err(|e| match e {
            Error::InvalidPlan(m) => {
                Error::InvalidPlan(format!("{m} (no file `{name_or_path}` exists either)"))
            }
            other => other,
        });
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| io_error(path, e, "cannot read the plan file"))?;
    let label = path.display().to_string();
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("user");
    if path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.eq_ignore_ascii_case("json"))
        == Some(true)
    {
        #[derive(Deserialize)]
        struct PlanJson {
            name: Option<String>,
            directions: Vec<[f64; 3]>,
        }
        let p: PlanJson = serde_json::from_str(&text).map_err(|e| {
            parse_error(
                &label,
                Some(e.line()),
                Some(e.column()),
                format!("{e}; expected {{\"directions\": [[n1, n2, n3], ...]}}"),
            )
        })?;
        return Plan::from_directions(p.name.as_deref().unwrap_or(stem), &p.directions);
    }
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| {
            parse_error(
                &label,
                Some(1),
                None,
                format!("cannot read the header: {e}"),
            )
        })?
        .iter()
        .map(normalise_name)
        .collect();
    let idx: Vec<usize> = DIRECTION
        .iter()
        .map(|d| {
            headers.iter().position(|h| h == d).ok_or_else(|| {
                parse_error(
                    &label,
                    Some(1),
                    None,
                    format!("missing column `{d}`; a plan file has the header `n1,n2,n3`"),
                )
            })
        })
        .collect::<Result<_>>()?;
    let mut dirs = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            parse_error(
                &label,
                e.position().map(|p| p.line() as usize),
                None,
                format!("malformed CSV: {e}"),
            )
        })?;
        let line = rec.position().map(|p| p.line() as usize);
        let mut d = [0.0; 3];
        for k in 0..3 {
            let t = rec.get(idx[k]).unwrap_or("");
            d[k] = t
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    parse_error(
                        &label,
                        line,
                        Some(idx[k] + 1),
                        format!("column `{}`: `{t}` is not a finite number", DIRECTION[k]),
                    )
                })?;
        }
        dirs.push(d);
    }
    Plan::from_directions(stem, &dirs)
}

/// The plan to use when none is named: the optimal 18-position plan for 18 positions, the
/// six-position plan for 6, otherwise a user plan of the measured directions (averaged per
/// position), or an error saying to name the plan.
pub fn infer_plan(samples: &[Sample]) -> Result<Plan> {
    if samples.is_empty() {
        return Err(Error::Empty {
            what: "the samples".into(),
            hint: "give at least one sample per plan position".into(),
        });
    }
    if let Some(s) = samples.iter().find(|s| s.position == 0) {
        return Err(Error::BadPosition {
            position: s.position,
            message: "a sample is labelled position 0; positions are numbered from 1 in plan order"
                .into(),
        });
    }
    let count = samples.iter().map(|s| s.position).max().unwrap_or(0);
    if count > samples.len() {
        return Err(Error::BadPosition {
            position: count,
            message: format!(
                "a sample is labelled position {count}, but there are only {} samples, so some positions between 1 and {count} have none; number the positions 1, 2, ... in plan order",
                samples.len()
            ),
        });
    }
    match count {
        18 => return Ok(Plan::optimal18()),
        6 => return Ok(Plan::six()),
        _ => {}
    }
    if samples.iter().all(|s| s.direction.is_some()) && count > 0 {
        let mut sum = vec![[0.0f64; 3]; count];
        let mut n = vec![0usize; count];
        for s in samples {
            let d = s.direction.expect("checked");
            for k in 0..3 {
                sum[s.position - 1][k] += d[k];
            }
            n[s.position - 1] += 1;
        }
        if let Some(p) = n.iter().position(|&c| c == 0) {
            return Err(Error::BadPosition {
                position: p + 1,
                message: format!(
                    "position {} has no samples; positions must be numbered 1 to {count} without gaps",
                    p + 1
                ),
            });
        }
        let dirs: Vec<[f64; 3]> = sum
            .iter()
            .zip(&n)
            .map(|(s, &c)| {
                let v = [s[0] / c as f64, s[1] / c as f64, s[2] / c as f64];
                let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if norm > 0.0 {
                    [v[0] / norm, v[1] / norm, v[2] / norm]
                } else {
                    v
                }
            })
            .collect();
        return Plan::from_directions("user", &dirs);
    }
    Err(Error::InvalidPlan(format!(
        "the data have {count} positions, which matches no built-in plan by count (optimal18 has 18, six has 6); name the plan ({}) or give a plan file, or add the measured directions n1,n2,n3",
        Plan::NAMES.join(", ")
    )))
}

/// Skew angles keyed by axis pair, as written in the calibration file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SkewMap {
    /// φ12.
    #[serde(rename = "12")]
    pub s12: Option<f64>,
    /// φ13.
    #[serde(rename = "13")]
    pub s13: Option<f64>,
    /// φ23.
    #[serde(rename = "23")]
    pub s23: Option<f64>,
}

impl From<[Option<f64>; 3]> for SkewMap {
    fn from(v: [Option<f64>; 3]) -> Self {
        SkewMap {
            s12: v[0],
            s13: v[1],
            s23: v[2],
        }
    }
}

impl From<SkewMap> for [Option<f64>; 3] {
    fn from(m: SkewMap) -> Self {
        [m.s12, m.s13, m.s23]
    }
}

/// The guaranteed half-widths as written in the calibration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GuaranteedFile {
    /// Bias half-widths, reading unit.
    pub bias: [Option<f64>; 3],
    /// Scale-error half-widths.
    pub scale_error: [Option<f64>; 3],
    /// Skew-angle half-widths (rad).
    pub skew_rad: SkewMap,
    /// The budget they assume.
    pub budget: crate::model::PriorBudget,
    /// a-priori or a-posteriori.
    pub kind: String,
    /// What is guaranteed, in words.
    pub statement: String,
    /// Normalised half-widths (q order, bias in g') after each iteration.
    pub per_iteration: Vec<[Option<f64>; PARAM_COUNT]>,
}

/// One iteration as written in the calibration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationFile {
    /// 1-based iteration number.
    pub iteration: usize,
    /// The update size.
    pub update: f64,
    /// RMS of the norm measurements seen.
    pub z_rms: f64,
    /// Biases (reading unit).
    pub bias: [f64; 3],
    /// Scale errors.
    pub scale_error: [f64; 3],
    /// Skew angles (rad).
    pub skew_rad: SkewMap,
    /// I + Z after the iteration.
    pub matrix: [[f64; 3]; 3],
}

/// The calibration file, `accalib.calibration/1`. Every field is documented in the README.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationFile {
    /// Always [`CALIBRATION_FORMAT`].
    pub format: String,
    /// The accalib version that wrote it.
    pub version: String,
    /// The plan's name.
    pub plan: String,
    /// g', the local gravity in the reading unit.
    pub g: f64,
    /// The estimator used.
    pub estimator: Estimator,
    /// Biases, reading unit.
    pub bias: [f64; 3],
    /// Scale errors (relative to g').
    pub scale_error: [f64; 3],
    /// Skew angles (rad); null where not identified.
    pub skew_rad: SkewMap,
    /// I + Z, row-major.
    pub matrix: [[f64; 3]; 3],
    /// The correction formula, in words.
    pub correction: String,
    /// Guaranteed half-widths, when a budget was given.
    pub guaranteed: Option<GuaranteedFile>,
    /// Why the iteration stopped.
    pub stop: Stop,
    /// Whether it converged.
    pub converged: bool,
    /// The iteration trace.
    pub iterations: Vec<IterationFile>,
    /// Per-position residuals.
    pub residuals: Vec<PositionResidual>,
    /// Positions rejected by the consistency check.
    pub inconsistent_positions: Vec<InconsistentPosition>,
    /// Which parameters were identified, by name.
    pub identified: Vec<String>,
}

impl CalibrationFile {
    /// The file view of a calibration.
    pub fn from_calibration(c: &Calibration) -> CalibrationFile {
        CalibrationFile {
            format: CALIBRATION_FORMAT.to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            plan: c.plan.clone(),
            g: c.g,
            estimator: c.estimator,
            bias: c.parameters.bias,
            scale_error: c.parameters.scale_error,
            skew_rad: c.parameters.skew_rad.into(),
            matrix: c.model.matrix,
            correction: CORRECTION_TEXT.to_string(),
            guaranteed: c.guaranteed.as_ref().map(|g| GuaranteedFile {
                bias: g.bias,
                scale_error: g.scale_error,
                skew_rad: g.skew_rad.into(),
                budget: g.budget,
                kind: g.kind.clone(),
                statement: g.statement.clone(),
                per_iteration: g.per_iteration.clone(),
            }),
            stop: c.stop,
            converged: c.converged(),
            iterations: c
                .iterations
                .iter()
                .map(|r| IterationFile {
                    iteration: r.iteration,
                    update: r.update,
                    z_rms: r.z_rms,
                    bias: r.parameters.bias,
                    scale_error: r.parameters.scale_error,
                    skew_rad: r.parameters.skew_rad.into(),
                    matrix: r.model.matrix,
                })
                .collect(),
            residuals: c.residuals.clone(),
            inconsistent_positions: c.inconsistent_positions.clone(),
            identified: crate::param::Param::ALL
                .iter()
                .filter(|p| c.identified[p.index()])
                .map(|p| p.name().to_string())
                .collect(),
        }
    }

    /// Back to a calibration (the file holds everything a [`Calibration`] does).
    pub fn into_calibration(self, label: &str) -> Result<Calibration> {
        if self.format != CALIBRATION_FORMAT {
            return Err(parse_error(
                label,
                None,
                None,
                format!(
                    "unsupported format `{}`; this accalib reads `{CALIBRATION_FORMAT}`",
                    self.format
                ),
            ));
        }
        let mut identified = [false; PARAM_COUNT];
        for name in &self.identified {
            let p = crate::param::Param::ALL
                .iter()
                .find(|p| p.name() == name)
                .ok_or_else(|| {
                    parse_error(
                        label,
                        None,
                        None,
                        format!("unknown parameter name `{name}` in `identified`"),
                    )
                })?;
            identified[p.index()] = true;
        }
        let check_matrix = |m: &[[f64; 3]; 3]| -> Result<()> {
            if m.iter().flatten().any(|v| !v.is_finite()) {
                return Err(parse_error(
                    label,
                    None,
                    None,
                    "`matrix` has a non-finite entry".into(),
                ));
            }
            Ok(())
        };
        check_matrix(&self.matrix)?;
        if self.bias.iter().any(|v| !v.is_finite()) || !(self.g > 0.0) {
            return Err(parse_error(
                label,
                None,
                None,
                "`bias` or `g` is not a valid number".into(),
            ));
        }
        let model = TriadModel {
            bias: self.bias,
            matrix: self.matrix,
        };
        if model.corrector().is_none() {
            return Err(parse_error(
                label,
                None,
                None,
                "`matrix` is singular; the file is corrupted".into(),
            ));
        }
        Ok(Calibration {
            model,
            parameters: Parameters {
                bias: self.bias,
                scale_error: self.scale_error,
                skew_rad: self.skew_rad.into(),
            },
            identified,
            estimator: self.estimator,
            iterations: self
                .iterations
                .into_iter()
                .map(|r| IterationRecord {
                    iteration: r.iteration,
                    update: r.update,
                    z_rms: r.z_rms,
                    parameters: Parameters {
                        bias: r.bias,
                        scale_error: r.scale_error,
                        skew_rad: r.skew_rad.into(),
                    },
                    model: TriadModel {
                        bias: r.bias,
                        matrix: r.matrix,
                    },
                })
                .collect(),
            stop: self.stop,
            residuals: self.residuals,
            plan: self.plan,
            g: self.g,
            guaranteed: self.guaranteed.map(|g| Guaranteed {
                bias: g.bias,
                scale_error: g.scale_error,
                skew_rad: g.skew_rad.into(),
                budget: g.budget,
                kind: g.kind,
                statement: g.statement,
                per_iteration: g.per_iteration,
            }),
            inconsistent_positions: self.inconsistent_positions,
        })
    }
}

impl Calibration {
    /// The calibration file as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&CalibrationFile::from_calibration(self))
            .expect("calibration file serialises (plain data)")
    }

    /// Read a calibration file's JSON text (`label` names it in errors).
    pub fn from_json(text: &str, label: &str) -> Result<Calibration> {
        let f: CalibrationFile = serde_json::from_str(text).map_err(|e| {
            parse_error(
                label,
                Some(e.line()),
                Some(e.column()),
                format!("not a valid accalib calibration file: {e}"),
            )
        })?;
        f.into_calibration(label)
    }

    /// Write the calibration file, whole or not at all.
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut text = self.to_json();
        text.push('\n');
        write_atomic(path, text.as_bytes())
    }

    /// Read a calibration file.
    pub fn load(path: &Path) -> Result<Calibration> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| io_error(path, e, "cannot read the calibration file"))?;
        Calibration::from_json(&text, &path.display().to_string())
    }
}

/// Write a file whole or not at all: write a temporary file beside it, sync, then rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], with the content produced by a closure writing to a buffered file.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::Io {
            path: path.display().to_string(),
            message: "not a file path".into(),
        })?
        .to_string_lossy()
        .to_string();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let f = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(f);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::Io {
            path: path.display().to_string(),
            message: format!(
                "cannot write the output file ({e}); check that the directory exists and is writable; nothing was written"
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_errors_name_line_and_column() {
        let e =
            parse_samples_csv("position,a1,a2,a3\n1,1.0,x,3\n".as_bytes(), "in.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "in.csv:2:3: column `a2`: `x` is not a number"
        );
        let e =
            parse_samples_csv("position,a1,a_2,a3\n1,1,2,3\n".as_bytes(), "in.csv").unwrap_err();
        assert!(
            e.to_string()
                .contains("missing column(s) `a2` (is `a_2` meant to be `a2`?)"),
            "{e}"
        );
        let e = parse_samples_csv("".as_bytes(), "in.csv").unwrap_err();
        assert!(e.to_string().contains("the file is empty"), "{e}");
        let e =
            parse_samples_csv("position,a1,a2,a3\n1,NaN,2,3\n".as_bytes(), "in.csv").unwrap_err();
        assert!(e.to_string().contains("not a finite number"), "{e}");
        let e = parse_samples_csv("position,a1,a2,a3\n0,1,2,3\n".as_bytes(), "in.csv").unwrap_err();
        assert!(e.to_string().contains("is not a position number"), "{e}");
        let e = parse_samples_csv("position,a1,a2,a3,n1,n2\n".as_bytes(), "in.csv").unwrap_err();
        assert!(e.to_string().contains("all of n1, n2, n3 or none"), "{e}");
        let e = parse_samples_csv("position,a1,a2,a3\n".as_bytes(), "in.csv").unwrap_err();
        assert!(e.to_string().contains("no data rows"), "{e}");
    }

    #[test]
    fn csv_round_trip() {
        let samples = vec![
            Sample {
                position: 1,
                reading: [9.8, 0.01, -0.02],
                direction: Some([1.0, 0.0, 0.0]),
            },
            Sample {
                position: 2,
                reading: [-9.8, 0.01, 0.5],
                direction: Some([-1.0, 0.0, 0.0]),
            },
        ];
        let mut buf = Vec::new();
        write_samples_csv(&samples, &mut buf).unwrap();
        let back = parse_samples_csv(buf.as_slice(), "x").unwrap();
        assert_eq!(back, samples);
        let json = r#"[{"position": 1, "a1": 9.8, "a2": 0.01, "a3": -0.02}]"#;
        let s = parse_samples_json(json, "x").unwrap();
        assert_eq!(s[0].reading, [9.8, 0.01, -0.02]);
        assert!(parse_samples_json(r#"[{"position": 1, "a1": 9.8}]"#, "x").is_err());
    }

    #[test]
    fn atomic_write_leaves_nothing_on_failure() {
        let dir = std::env::temp_dir().join(format!("accalib-fmt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("missing-subdir").join("out.json");
        assert!(matches!(write_atomic(&target, b"x"), Err(Error::Io { .. })));
        let ok = dir.join("out.json");
        write_atomic(&ok, b"hello").unwrap();
        assert_eq!(std::fs::read(&ok).unwrap(), b"hello");
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
