//! The list of units a production batch calibrates (docs/method.md 12.1): a manifest file,
//! CSV with the header `unit,file` and optionally further columns, one per flag a unit sets
//! for itself; or a folder, every file of which is one unit.
//!
//! * `unit` names the unit; it becomes the name of its calibration file (`UNIT.json`), so it
//!   is letters, digits, `_`, `-` and `.` (not first), at most 100 characters, and no two
//!   units of a manifest have names that differ only in case.
//! * `file` is the unit's file; more files are separated by `;` (a recording and its
//!   companion, imu_tk's gyro log beside its accelerometer log). Relative paths are taken
//!   from the manifest's folder.
//! * Any further column is a flag of that unit (its name as on the command line, `plan`,
//!   `noise`, `stand-error`, `sections`, ...; `_` and `-` are the same); an empty cell leaves
//!   the batch's value. What a flag means is the front end's to say: the manifest keeps the
//!   name and the text.
//! * Blank lines and lines starting with `#` are skipped.
//!
//! Entry points: [`read_manifest`], [`parse_manifest`], [`folder_manifest`], [`Manifest`],
//! [`ManifestEntry`], [`check_unit_name`].

use crate::error::{Error, Result};
use crate::io::columns::quote;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The longest unit name accepted.
pub const MAX_UNIT_NAME: usize = 100;

/// One unit of a batch, as the manifest lists it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ManifestEntry {
    /// The unit's name.
    pub unit: String,
    /// Its files, the first its data (observations or recording), then its companions;
    /// relative paths already joined to the manifest's folder.
    pub files: Vec<PathBuf>,
    /// The flags the unit sets for itself: (column name with `_` written `-`, cell text),
    /// empty cells left out.
    pub flags: Vec<(String, String)>,
    /// The 1-based line of the manifest (0 for a unit of a folder).
    pub line: usize,
}

/// The units of a batch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Manifest {
    /// Where the list came from (the manifest file, or the folder).
    pub source: PathBuf,
    /// The folder relative paths are taken from.
    pub base: PathBuf,
    /// The flag columns after `unit,file`, in order (`_` written `-`).
    pub flag_columns: Vec<String>,
    /// The units, in the manifest's order.
    pub entries: Vec<ManifestEntry>,
}

/// Why a unit name cannot be used, or `Ok`.
pub fn check_unit_name(name: &str) -> std::result::Result<(), String> {
    if name.is_empty() {
        return Err("the unit name is empty".into());
    }
    if name.len() > MAX_UNIT_NAME {
        return Err(format!(
            "the unit name `{}` is longer than {MAX_UNIT_NAME} characters",
            quote(name)
        ));
    }
    if name.starts_with('.') {
        return Err(format!(
            "the unit name `{}` starts with `.` (it names the unit's calibration file, which would be hidden)",
            quote(name)
        ));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
    {
        return Err(format!(
            "the unit name `{}` holds `{}`; use letters, digits, `_`, `-` and `.` (the name becomes the file UNIT.json)",
            quote(name),
            c.escape_default()
        ));
    }
    Ok(())
}

/// The manifest at `path`: a CSV file ([`parse_manifest`]) or a folder ([`folder_manifest`]).
pub fn read_manifest(path: &Path) -> Result<Manifest> {
    let meta =
        std::fs::metadata(path).map_err(|e| Error::io(path, e, "cannot read the manifest"))?;
    if meta.is_dir() {
        return folder_manifest(path);
    }
    let text = std::fs::read(path).map_err(|e| Error::io(path, e, "cannot read the manifest"))?;
    let text = String::from_utf8(text).map_err(|e| Error::Parse {
        path: path.display().to_string(),
        line: None,
        column: None,
        message: format!(
            "the manifest is not UTF-8 text (byte {} is not); save it as UTF-8 CSV with the header `unit,file`",
            e.utf8_error().valid_up_to()
        ),
    })?;
    let base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut m = parse_manifest(&text, &path.display().to_string(), &base)?;
    m.source = path.to_path_buf();
    Ok(m)
}

fn parse_error(label: &str, line: usize, message: String) -> Error {
    Error::Parse {
        path: label.to_string(),
        line: Some(line),
        column: None,
        message,
    }
}

/// Unit names seen so far, by their lower-case form (names differing only in case would
/// name the same file on a case-insensitive file system).
#[derive(Default)]
struct Names(HashMap<String, (String, usize)>);

impl Names {
    fn add(&mut self, name: &str, line: usize) -> std::result::Result<(), String> {
        if let Some((first, at)) = self.0.get(&name.to_lowercase()) {
            let place = if *at > 0 {
                format!(" on line {at}")
            } else {
                String::new()
            };
            return Err(if first == name {
                format!(
                    "the unit `{}` is listed twice (first{place}); give every unit its own name",
                    quote(name)
                )
            } else {
                format!(
                    "the units `{}`{place} and `{}` differ only in case, so their calibration files would be one file on some systems; rename one",
                    quote(first),
                    quote(name)
                )
            });
        }
        self.0.insert(name.to_lowercase(), (name.to_string(), line));
        Ok(())
    }
}

/// A flag column's name as the manifest keeps it: trimmed, lower case, `_` written `-`.
pub fn flag_name(column: &str) -> String {
    column.trim().to_ascii_lowercase().replace('_', "-")
}

/// Parse a manifest's text (`label` names it in messages, `base` is the folder relative paths
/// are taken from).
pub fn parse_manifest(text: &str, label: &str, base: &Path) -> Result<Manifest> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut records = reader.records();
    let header = loop {
        match records.next() {
            None => {
                return Err(Error::Empty {
                    what: format!("the manifest `{label}`"),
                    hint: "write the header `unit,file` and one line per unit (`unit7,unit7.csv`)"
                        .into(),
                });
            }
            Some(Err(e)) => return Err(csv_error(label, &e)),
            Some(Ok(r)) if skipped(&r) => continue,
            Some(Ok(r)) => break r,
        }
    };
    let line_of = |r: &csv::StringRecord| r.position().map_or(0, |p| p.line() as usize);
    let header_line = line_of(&header);
    let names: Vec<String> = header.iter().map(flag_name).collect();
    if names.len() < 2 || names[0] != "unit" || names[1] != "file" {
        return Err(parse_error(
            label,
            header_line,
            format!(
                "the manifest's header is `{}`; it must start with `unit,file` (then any per-unit flag columns, such as `plan` or `noise`)",
                quote(&header.iter().collect::<Vec<_>>().join(","))
            ),
        ));
    }
    let flag_columns: Vec<String> = names[2..].to_vec();
    for (k, c) in flag_columns.iter().enumerate() {
        if c.is_empty() {
            return Err(parse_error(
                label,
                header_line,
                format!(
                    "column {} of the header has no name; name every flag column",
                    k + 3
                ),
            ));
        }
        if flag_columns[..k].contains(c) || c == "unit" || c == "file" {
            return Err(parse_error(
                label,
                header_line,
                format!("the column `{}` appears twice in the header", quote(c)),
            ));
        }
    }
    let mut seen = Names::default();
    let mut entries = Vec::new();
    for record in records {
        let record = record.map_err(|e| csv_error(label, &e))?;
        if skipped(&record) {
            continue;
        }
        let line = line_of(&record);
        if record.len() > names.len() {
            return Err(parse_error(
                label,
                line,
                format!(
                    "{} cells, but the header names {} columns; quote a cell that holds a comma",
                    record.len(),
                    names.len()
                ),
            ));
        }
        let unit = record.get(0).unwrap_or("").to_string();
        check_unit_name(&unit).map_err(|m| parse_error(label, line, m))?;
        seen.add(&unit, line)
            .map_err(|m| parse_error(label, line, m))?;
        let files: Vec<PathBuf> = record
            .get(1)
            .unwrap_or("")
            .split(';')
            .map(str::trim)
            .filter(|f| !f.is_empty())
            .map(|f| base.join(f))
            .collect();
        if files.is_empty() {
            return Err(parse_error(
                label,
                line,
                format!(
                    "the unit `{}` has no file; give its file in the `file` column",
                    quote(&unit)
                ),
            ));
        }
        let flags = flag_columns
            .iter()
            .enumerate()
            .filter_map(|(k, c)| {
                let v = record.get(k + 2).unwrap_or("");
                (!v.is_empty()).then(|| (c.clone(), v.to_string()))
            })
            .collect();
        entries.push(ManifestEntry {
            unit,
            files,
            flags,
            line,
        });
    }
    if entries.is_empty() {
        return Err(Error::Empty {
            what: format!("the manifest `{label}`"),
            hint: "it has a header but no unit; add one line per unit (`unit7,unit7.csv`)".into(),
        });
    }
    Ok(Manifest {
        source: PathBuf::from(label),
        base: base.to_path_buf(),
        flag_columns,
        entries,
    })
}

/// A blank line, or a comment (its first cell starts with `#`).
fn skipped(r: &csv::StringRecord) -> bool {
    r.iter().all(str::is_empty) || r.get(0).is_some_and(|c| c.starts_with('#'))
}

fn csv_error(label: &str, e: &csv::Error) -> Error {
    Error::Parse {
        path: label.to_string(),
        line: e.position().map(|p| p.line() as usize),
        column: None,
        message: format!("the manifest is not valid CSV: {e}"),
    }
}

/// Every regular, visible file of a folder is one unit, named by its file name up to the first
/// `.` after the first character (`unit7.f32` is `unit7`), in name order.
pub fn folder_manifest(dir: &Path) -> Result<Manifest> {
    let read = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e, "cannot list the folder"))?;
    let mut files: Vec<PathBuf> = Vec::new();
    for item in read {
        let item = item.map_err(|e| Error::io(dir, e, "cannot list the folder"))?;
        let name = item.file_name();
        let visible = !name.to_string_lossy().starts_with('.');
        let path = item.path();
        if visible && path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    let label = dir.display().to_string();
    let mut seen = Names::default();
    let mut entries = Vec::with_capacity(files.len());
    for f in files {
        let name = f.file_name().map(|n| n.to_string_lossy().to_string());
        let name = name.unwrap_or_default();
        let unit = match name[1.min(name.len())..].find('.') {
            Some(k) => name[..k + 1].to_string(),
            None => name.clone(),
        };
        let bad = |m: String| Error::InvalidOption {
            option: "manifest".into(),
            reason: format!("the folder `{label}` holds `{}`: {m}", quote(&name)),
        };
        check_unit_name(&unit).map_err(bad)?;
        seen.add(&unit, 0).map_err(bad)?;
        entries.push(ManifestEntry {
            unit,
            files: vec![f],
            flags: Vec::new(),
            line: 0,
        });
    }
    if entries.is_empty() {
        return Err(Error::Empty {
            what: format!("the folder `{label}`"),
            hint: "put one file per unit in it, or give a manifest (CSV `unit,file`)".into(),
        });
    }
    Ok(Manifest {
        source: dir.to_path_buf(),
        base: dir.to_path_buf(),
        flag_columns: Vec::new(),
        entries,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Manifest> {
        parse_manifest(text, "m.csv", Path::new("/base"))
    }

    #[test]
    fn units_files_and_flags() {
        let m = parse(
            "unit,file,plan,Stand_Error\n# a comment\nu1,a.csv,six,\n\nu2, b.txt ; b_gyro.txt ,,0.01\n",
        )
        .unwrap();
        assert_eq!(m.flag_columns, ["plan", "stand-error"]);
        assert_eq!(m.entries.len(), 2);
        assert_eq!(m.entries[0].files, [PathBuf::from("/base/a.csv")]);
        assert_eq!(m.entries[0].flags, [("plan".into(), "six".into())]);
        assert_eq!(m.entries[0].line, 3);
        assert_eq!(
            m.entries[1].files,
            [
                PathBuf::from("/base/b.txt"),
                PathBuf::from("/base/b_gyro.txt")
            ]
        );
        assert_eq!(m.entries[1].flags, [("stand-error".into(), "0.01".into())]);
    }

    #[test]
    fn refusals_name_the_line_and_the_fix() {
        let cases = [
            ("", "no data in the manifest"),
            ("name,path\nu,a\n", "must start with `unit,file`"),
            ("unit,file\n", "has a header but no unit"),
            ("unit,file\nu1,a\nu1,b\n", "listed twice (first on line 2)"),
            ("unit,file\nAb,a\nab,b\n", "differ only in case"),
            ("unit,file\nu/1,a\n", "holds `/`"),
            ("unit,file\n.u,a\n", "starts with `.`"),
            ("unit,file\nu1,\n", "has no file"),
            ("unit,file\nu1,a,b\n", "quote a cell that holds a comma"),
            ("unit,file,plan,plan\nu1,a,six,six\n", "appears twice"),
        ];
        for (text, want) in cases {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.contains(want), "{text:?}: {e}");
        }
        let e = parse("unit,file\nu1,a\nu1,b\n").unwrap_err().to_string();
        assert!(e.starts_with("m.csv:3: "), "{e}");
    }
}
