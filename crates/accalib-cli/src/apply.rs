//! `accalib apply`: correct raw readings with a calibration file, f = (I + Z)⁻¹ (a − Δ0)
//! ([`accalib_core::Corrector`]), streaming CSV in and CSV out in constant memory.
//!
//! Every input column is passed through unchanged, in its order; the corrected specific force
//! is appended as the columns `f1,f2,f3` (same unit as the readings, shortest decimal that
//! reads back to the same f64). The output is written to a temporary file and renamed at the
//! end, so a failure half way (a bad cell in row 9 000 000) leaves no output behind.
//!
//! Entry points: [`ApplyArgs`], [`run`].

use crate::error::{CliError, Context, Result};
use accalib_core::{Calibration, Corrector};
use std::fmt::Write as _;
use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The columns holding the raw readings.
const READING_COLUMNS: [&str; 3] = ["a1", "a2", "a3"];

/// The columns appended with the corrected readings.
const CORRECTED_COLUMNS: [&str; 3] = ["f1", "f2", "f3"];

/// Correct raw readings with a calibration file.
///
/// INPUT.csv needs a header with the columns `a1,a2,a3` (the raw readings, in the unit of the
/// calibration's bias); any other columns (time, temperature, position, ...) are passed through
/// unchanged. The output has every input column followed by `f1,f2,f3`, the corrected specific
/// force f = matrix⁻¹ (a − bias) in the same unit. Streams any number of rows in constant
/// memory; the output appears whole or not at all.
#[derive(Debug, clap::Args)]
pub struct ApplyArgs {
    /// The calibration file (`accalib.calibration/1`, written by `accalib calibrate -o`).
    #[arg(value_name = "CAL.json")]
    pub calibration: PathBuf,

    /// The raw readings (CSV with a header containing a1,a2,a3).
    #[arg(value_name = "INPUT.csv")]
    pub input: PathBuf,

    /// Write the corrected readings here.
    #[arg(short, long, value_name = "OUTPUT.csv")]
    pub output: PathBuf,
}

fn normalise(name: &[u8]) -> String {
    String::from_utf8_lossy(name)
        .trim()
        .trim_start_matches('\u{feff}')
        .to_ascii_lowercase()
}

fn find_columns(headers: &csv::ByteRecord, label: &str) -> Result<[usize; 3]> {
    let names: Vec<String> = headers.iter().map(normalise).collect();
    if names.iter().all(|n| n.is_empty()) {
        return Err(CliError::Input(format!(
            "{label}: the file is empty; expected a header with the columns a1,a2,a3 and one row per reading"
        )));
    }
    if let Some(clash) = CORRECTED_COLUMNS
        .iter()
        .find(|c| names.iter().any(|n| n == *c))
    {
        return Err(CliError::Input(format!(
            "{label}:1: the input already has a column `{clash}`, which apply appends with the corrected readings; rename or remove it (was this file corrected already?)"
        )));
    }
    let mut idx = [0usize; 3];
    let mut missing = Vec::new();
    for (k, want) in READING_COLUMNS.iter().enumerate() {
        match names.iter().position(|n| n == want) {
            Some(i) => idx[k] = i,
            None => missing.push(*want),
        }
    }
    if !missing.is_empty() {
        let hints: String = missing
            .iter()
            .filter_map(|m| {
                names
                    .iter()
                    .find(|n| {
                        !READING_COLUMNS.contains(&n.as_str())
                            && (n.replace(['_', ' ', '-'], "") == *m || near(n, m))
                    })
                    .map(|n| format!(" (is `{n}` meant to be `{m}`?)"))
            })
            .collect();
        return Err(CliError::Input(format!(
            "{label}:1: missing column(s) {}{hints}; the header has `{}`; apply needs the raw readings in columns a1,a2,a3",
            missing
                .iter()
                .map(|m| format!("`{m}`"))
                .collect::<Vec<_>>()
                .join(", "),
            names.join(",")
        )));
    }
    Ok(idx)
}

/// Whether two short names differ by at most one edit (substitution, insertion or deletion).
fn near(a: &str, b: &str) -> bool {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let (short, long) = if a.len() <= b.len() { (a, b) } else { (b, a) };
    match long.len() - short.len() {
        0 => short.iter().zip(&long).filter(|(x, y)| x != y).count() <= 1,
        1 => (0..long.len()).any(|skip| {
            long.iter()
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .map(|(_, c)| c)
                .eq(short.iter())
        }),
        _ => false,
    }
}

fn parse_cell(bytes: &[u8], label: &str, line: u64, column: usize, name: &str) -> Result<f64> {
    let text = std::str::from_utf8(bytes).unwrap_or("").trim();
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(CliError::Input(format!(
            "{label}:{line}:{column}: column `{name}`: `{text}` is not a finite number; repair or remove that row"
        ))),
        Err(_) => Err(CliError::Input(format!(
            "{label}:{line}:{column}: column `{name}`: `{}` is not a number",
            String::from_utf8_lossy(bytes).trim()
        ))),
    }
}

/// What a run of apply did.
struct Summary {
    rows: u64,
}

fn stream(corrector: &Corrector, input: &Path, output: &mut File, label: &str) -> Result<Summary> {
    let file = File::open(input).context(|| format!("cannot open the input `{label}`"))?;
    let size = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .buffer_capacity(1 << 20)
        .from_reader(file);
    let malformed = |e: csv::Error| {
        let line = e.position().map_or(0, |p| p.line());
        CliError::Input(format!("{label}:{line}: malformed CSV: {e}"))
    };
    let headers = rdr.byte_headers().map_err(malformed)?.clone();
    let idx = find_columns(&headers, label)?;
    let mut wtr = csv::WriterBuilder::new()
        .buffer_capacity(1 << 20)
        .from_writer(output);
    let write_err = |e: csv::Error| CliError::Input(format!("cannot write the output: {e}"));
    let mut out_header = headers.clone();
    for c in CORRECTED_COLUMNS {
        out_header.push_field(c.as_bytes());
    }
    wtr.write_byte_record(&out_header).map_err(write_err)?;

    let bar = crate::io::progress_bar(size, "correcting", true);
    let mut record = csv::ByteRecord::new();
    let mut out = csv::ByteRecord::new();
    let mut number = String::with_capacity(32);
    let mut rows: u64 = 0;
    while rdr.read_byte_record(&mut record).map_err(malformed)? {
        let line = record.position().map_or(0, |p| p.line());
        let mut a = [0.0; 3];
        for k in 0..3 {
            let cell = record.get(idx[k]).unwrap_or(b"");
            a[k] = parse_cell(cell, label, line, idx[k] + 1, READING_COLUMNS[k])?;
        }
        let f = corrector.correct(a);
        out.clear();
        for field in record.iter() {
            out.push_field(field);
        }
        for v in f {
            number.clear();
            let _ = write!(number, "{v}");
            out.push_field(number.as_bytes());
        }
        wtr.write_byte_record(&out).map_err(write_err)?;
        rows += 1;
        if rows.is_multiple_of(262_144) {
            bar.set_position(record.position().map_or(0, |p| p.byte()));
        }
    }
    wtr.flush()
        .context(|| "cannot write the output".to_string())?;
    bar.finish_and_clear();
    Ok(Summary { rows })
}

/// Run `accalib apply`.
pub fn run(args: &ApplyArgs) -> Result<ExitCode> {
    let cal = Calibration::load(&args.calibration)
        .context(|| "cannot read the calibration file".into())?;
    let corrector = cal.model.corrector().ok_or_else(|| {
        CliError::Input(format!(
            "{}: the calibration matrix is singular; the file is corrupted",
            args.calibration.display()
        ))
    })?;
    let label = args.input.display().to_string();
    let summary = crate::io::write_file_atomically(&args.output, |file| {
        stream(&corrector, &args.input, file, &label)
    })?;
    let mut err = std::io::stderr().lock();
    let _ = writeln!(
        err,
        "corrected {} rows of {} into {} (columns f1,f2,f3)",
        summary.rows,
        label,
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
