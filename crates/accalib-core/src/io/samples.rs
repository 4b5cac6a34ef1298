//! The observation file: per-sample or per-position readings with their position labels, as
//! CSV or JSON, read by the CLI and the Python package alike; and any other table of samples or
//! poses (docs/method.md 8.3) through the recording layer's readers.
//!
//! CSV: a header with `position,a1,a2,a3` and optionally `n1,n2,n3` (the measured direction
//! of the specific force in stand coordinates, pointing up); one row per sample or per
//! averaged position; other columns are ignored (a duplicated name among these is refused).
//! Positions are numbered from 1 in plan order. JSON: an array of objects with the same fields.
//!
//! Any other table ([`read_sample_table`]: another delimiter or header, `#` comment headers,
//! text columns, MAT or NumPy files): the readings by the conventional accelerometer names or
//! the columns named, an optional position column ([`POSITION_NAMES`]; without one, each row is
//! a pose) and optional `n1,n2,n3`.
//!
//! Entry points: [`read_samples`], [`read_sample_table`], [`parse_samples_csv`],
//! [`parse_samples_json`], [`write_samples_csv`].

use crate::error::{Error, Result};
use crate::io::columns::{normalise_name, quote, quote_header, suggest_missing};
use crate::method::observe::Sample;
use serde::Deserialize;
use std::collections::BTreeSet;
use std::io::{Read, Write};
use std::path::Path;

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
        std::fs::File::open(path).map_err(|e| Error::io(path, e, "cannot open the input file"))?;
    if path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.eq_ignore_ascii_case("json"))
        == Some(true)
    {
        let mut s = String::new();
        f.read_to_string(&mut s)
            .map_err(|e| Error::io(path, e, "cannot read the input file"))?;
        parse_samples_json(&s, &label)
    } else {
        parse_samples_csv(f, &label)
    }
}

const REQUIRED: [&str; 4] = ["position", "a1", "a2", "a3"];
const DIRECTION: [&str; 3] = ["n1", "n2", "n3"];

/// Parse observation samples from CSV text (see the module docs for the columns).
pub fn parse_samples_csv(reader: impl Read, label: &str) -> Result<Vec<Sample>> {
    // The delimiter from the header line (the first line that is not a comment): a tab,
    // else a semicolon, else a comma.
    let mut reader = std::io::BufReader::with_capacity(1 << 16, reader);
    let head = std::io::BufRead::fill_buf(&mut reader)
        .map_err(|e| Error::io(Path::new(label), e, "cannot read the input file"))?;
    let header_line = head
        .split(|&b| b == b'\n')
        .find(|l| !l.trim_ascii().is_empty() && l.trim_ascii()[0] != b'#')
        .unwrap_or(b"");
    let delimiter = if header_line.contains(&b'\t') {
        b'\t'
    } else if header_line.contains(&b';') && !header_line.contains(&b',') {
        b';'
    } else {
        b','
    };
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .delimiter(delimiter)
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
    // A column that is read must be named once: which of two is meant cannot be told.
    for want in REQUIRED.iter().chain(DIRECTION.iter()) {
        let hits: Vec<usize> = names
            .iter()
            .enumerate()
            .filter(|(_, n)| n == want)
            .map(|(i, _)| i)
            .collect();
        if hits.len() > 1 {
            return Err(parse_error(
                label,
                Some(1),
                None,
                format!(
                    "the column name `{want}` appears {} times (columns {}, numbered from 0): the one meant cannot be told; rename the others",
                    hits.len(),
                    hits.iter()
                        .map(|i| i.to_string())
                        .collect::<Vec<_>>()
                        .join(" and ")
                ),
            ));
        }
    }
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
    let unknown: Vec<&str> = unknown.iter().map(|u| u.as_str()).collect();
    // A hint only for a missing required column; extra columns are ignored, never rejected.
    let suggest = |want: &str| -> String { suggest_missing(want, &unknown) };
    if !missing.is_empty() {
        let hints: String = missing.iter().map(|m| suggest(m)).collect();
        return Err(parse_error(
            label,
            Some(1),
            None,
            format!(
                "missing column(s) {}{hints}; the header ({}-separated) has `{}`; expected `position,a1,a2,a3` and optionally `n1,n2,n3` (comma, semicolon or tab separated)",
                missing
                    .iter()
                    .map(|m| format!("`{m}`"))
                    .collect::<Vec<_>>()
                    .join(", "),
                match delimiter {
                    b'\t' => "tab",
                    b';' => "semicolon",
                    _ => "comma",
                },
                quote_header(&headers.iter().collect::<Vec<_>>()),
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
                    format!("malformed CSV: {}", quote(&e.to_string())),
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
                    format!("column `{name}`: `{}` is not a number", quote(text)),
                )
            })?;
            if !v.is_finite() {
                return Err(parse_error(
                    label,
                    line,
                    Some(i + 1),
                    format!(
                        "column `{name}`: `{}` is not a finite number; repair or remove that row",
                        quote(text)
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
                format!(
                    "column `position`: `{}` is not a position number (1, 2, ...)",
                    quote(ptext)
                ),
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

/// Conventional names of a position column in a table of samples.
pub const POSITION_NAMES: [&str; 5] = ["position", "pose", "pos", "position_index", "label"];

/// A table of samples as read, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleTable {
    /// The samples, positions from 1 (each row its own position when the table has no position
    /// column).
    pub samples: Vec<Sample>,
    /// Whether the rows carry position numbers (labelled samples); else each row is a pose.
    pub labelled: bool,
    /// How the file was read (`None` for accalib's own observation file and JSON).
    pub layout: Option<crate::recording::Layout>,
}

/// Whether a text file's header (its first line that is not blank or a comment) names a
/// `position` column: accalib's own observation file.
fn is_observation_file(path: &Path) -> bool {
    let Ok(f) = std::fs::File::open(path) else {
        return false;
    };
    let mut head = Vec::new();
    if std::io::Read::read_to_end(&mut std::io::Read::take(f, 65_536), &mut head).is_err() {
        return false;
    }
    let Some(line) = head
        .split(|&b| b == b'\n')
        .find(|l| !l.trim_ascii().is_empty() && l.trim_ascii()[0] != b'#')
    else {
        return false;
    };
    let text = String::from_utf8_lossy(line);
    text.split([',', ';', '\t'])
        .any(|f| normalise_name(f) == "position")
        && text
            .split([',', ';', '\t'])
            .any(|f| normalise_name(f) == "a1")
}

/// Read a table of samples or poses from `path` (docs/method.md 8.3): accalib's observation
/// file (`.json`, or CSV with `position,a1,a2,a3`) by its own parser when no column is named;
/// any other table, in any format the recording layer reads (text, MAT, NumPy), by those
/// readers: the readings by `options` (the first accelerometer triad; conventional names by
/// default), the position by a column of [`POSITION_NAMES`] (without one each row is a pose),
/// the directions by `n1,n2,n3` when present.
pub fn read_sample_table(
    path: &Path,
    options: &crate::recording::ReadOptions,
) -> Result<SampleTable> {
    // The file must open (said as for the observation file).
    std::fs::File::open(path).map_err(|e| Error::io(path, e, "cannot open the input file"))?;
    let plain = *options == crate::recording::ReadOptions::default();
    let is_json = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let format = crate::recording::source::file_format(path, options.format);
    if plain
        && (is_json
            || (matches!(format, Ok(crate::recording::FileFormat::Text))
                && is_observation_file(path)))
    {
        return Ok(SampleTable {
            samples: read_samples(path)?,
            labelled: true,
            layout: None,
        });
    }
    let format = format?;
    let label = path.display().to_string();
    let mut opts = options.clone();
    opts.no_time = true;
    opts.extra = POSITION_NAMES
        .iter()
        .chain(DIRECTION.iter())
        .map(|s| s.to_string())
        .collect();
    let mut table = crate::recording::source::open_table(path, format, &opts)?;
    let extra = table.layout.extra.clone();
    let positions = POSITION_NAMES.len();
    let position_at = extra[..positions].iter().position(|e| e.is_some());
    let dirs: Vec<bool> = extra[positions..].iter().map(|e| e.is_some()).collect();
    let n_dirs = dirs.iter().filter(|d| **d).count();
    if n_dirs != 0 && n_dirs != 3 {
        let absent: Vec<&str> = DIRECTION
            .iter()
            .zip(&dirs)
            .filter(|(_, d)| !**d)
            .map(|(n, _)| *n)
            .collect();
        return Err(parse_error(
            &label,
            None,
            None,
            format!(
                "the direction columns must come as all of n1, n2, n3 or none; missing {}",
                absent.join(", ")
            ),
        ));
    }
    let mut out = vec![[0.0; 3]; table.layout.triads.len()];
    let mut samples = Vec::new();
    while table.next(&mut out)?.is_some() {
        let e = table.extras();
        let row = samples.len();
        let position = match position_at {
            None => row + 1,
            Some(k) => {
                let v = e[k].unwrap_or(f64::NAN);
                if !(v >= 1.0 && v.fract() == 0.0 && v < 1e9) {
                    return Err(parse_error(
                        &label,
                        None,
                        None,
                        format!(
                            "row {} (from 1): the position `{v}` is not a position number (1, 2, ...)",
                            row + 1
                        ),
                    ));
                }
                v as usize
            }
        };
        let direction = (n_dirs == 3).then(|| {
            [
                e[positions].unwrap_or(f64::NAN),
                e[positions + 1].unwrap_or(f64::NAN),
                e[positions + 2].unwrap_or(f64::NAN),
            ]
        });
        samples.push(Sample {
            position,
            reading: out[0],
            direction,
        });
    }
    table.finish()?;
    if samples.is_empty() {
        return Err(parse_error(
            &label,
            None,
            None,
            "the table has no rows; expected one row per sample or pose".into(),
        ));
    }
    Ok(SampleTable {
        samples,
        labelled: position_at.is_some(),
        layout: Some(table.layout),
    })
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
            format!("{}; expected an array of {{\"position\", \"a1\", \"a2\", \"a3\"}} objects (optionally \"n1\", \"n2\", \"n3\")", quote(&e.to_string())),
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
    fn semicolon_and_tab_files_are_read() {
        for text in [
            "position;a1;a2;a3\n1;1.5;2;3\n",
            "position\ta1\ta2\ta3\n1\t1.5\t2\t3\n",
        ] {
            let s = parse_samples_csv(text.as_bytes(), "in.csv").unwrap();
            assert_eq!(s[0].reading, [1.5, 2.0, 3.0]);
        }
        let e = parse_samples_csv("position|a1|a2|a3\n1|1|2|3\n".as_bytes(), "in.csv").unwrap_err();
        assert!(
            e.to_string().contains("the header (comma-separated)"),
            "{e}"
        );
    }

    #[test]
    fn a_duplicated_column_is_refused_with_its_numbers() {
        let e = parse_samples_csv("position,a1,a2,a3,a1\n1,1,2,3,4\n".as_bytes(), "in.csv")
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("`a1` appears 2 times (columns 1 and 4, numbered from 0)"),
            "{e}"
        );
    }

    #[test]
    fn extra_columns_are_ignored() {
        for extra in ["id", "ts", "x", "t1", "a4"] {
            let text = format!("position,a1,a2,a3,{extra}\n1,1,2,3,9\n");
            let s = parse_samples_csv(text.as_bytes(), "in.csv").unwrap();
            assert_eq!(s[0].reading, [1.0, 2.0, 3.0], "{extra}");
        }
        let long = format!("position,a1,a2,a3\n1,{},2,3\n", "y".repeat(1 << 20));
        let e = parse_samples_csv(long.as_bytes(), "in.csv").unwrap_err();
        assert!(e.to_string().len() < 400, "{}", e.to_string().len());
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
}
