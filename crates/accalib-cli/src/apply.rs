//! `accalib apply`: correct raw readings with a calibration file, f = (I + Z)⁻¹ (a − Δ0)
//! ([`accalib_core::TriadModel`]), streaming CSV in and CSV out in constant memory.
//!
//! Every input column is passed through unchanged (the bytes of each row are copied as they
//! are); the corrected specific force is appended as the columns `f1,f2,f3` (same unit as the
//! readings, the shortest decimal that reads back to the same f64). A calibration with a gyro
//! (docs/method.md 10.11) corrects the gyro columns too (`g1,g2,g3`, or `--gyro-columns`):
//! ω = M⁻¹ (r − b − G f), appended as `w1,w2,w3` in rad/s in the accelerometer's frame. Rows without quotes are
//! split at commas in place; quoted rows (also with line breaks inside quotes) go through the
//! csv parser. Empty lines are skipped. The output is written to a temporary file and renamed at the
//! end, so a failure half way (a bad cell in row 9 000 000) leaves no output behind.
//!
//! Entry points: [`ApplyArgs`], [`run`].

use crate::error::{CliError, Context, Result};
use accalib_core::gyro::GyroModel;
use accalib_core::{Calibration, TriadModel};
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::mpsc::{Receiver, SyncSender, channel, sync_channel};

/// The columns holding the raw readings.
const READING_COLUMNS: [&str; 3] = ["a1", "a2", "a3"];

/// The columns appended with the corrected readings.
const CORRECTED_COLUMNS: [&str; 3] = ["f1", "f2", "f3"];

/// The gyro columns looked for when the calibration has a gyro and none are named.
const GYRO_COLUMNS: [&str; 3] = ["g1", "g2", "g3"];

/// The columns appended with the corrected angular rate (rad/s).
const RATE_COLUMNS: [&str; 3] = ["w1", "w2", "w3"];

/// The two models of a calibration file.
struct Corrector {
    accel: TriadModel<f64>,
    /// The gyro model and its three column names, when the rows are corrected for the gyro.
    gyro: Option<(GyroModel<f64>, [String; 3])>,
}

/// Correct raw readings with a calibration file.
///
/// INPUT.csv needs a header with the columns `a1,a2,a3` (the raw readings, in the unit of the
/// calibration's bias); any other columns (time, temperature, position, ...) are passed through
/// unchanged. The output has every input column followed by `f1,f2,f3`, the corrected specific
/// force f = matrix⁻¹ (a − bias) in the same unit. Streams any number of rows in constant
/// memory; the output appears whole or not at all.
///
/// A calibration with a gyro (`calibrate --raw ... --gyro-columns ...`) corrects the gyro
/// columns too: `g1,g2,g3` by default (or --gyro-columns), in the raw unit of the calibration's
/// gyro bias, appended as `w1,w2,w3`, the angular rate in rad/s in the accelerometer's frame,
/// ω = matrix⁻¹ (g − bias − g_sensitivity · f).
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

    /// The three raw gyro columns (names), corrected with the calibration's gyro into
    /// w1,w2,w3 (rad/s). Default: g1,g2,g3 when the calibration has a gyro and the input has
    /// those columns.
    #[arg(long, value_name = "A,B,C", value_parser = three_names)]
    pub gyro_columns: Option<[String; 3]>,

    #[command(flatten)]
    pub force: crate::io::ForceArg,
}

/// Three comma-separated column names.
fn three_names(s: &str) -> std::result::Result<[String; 3], String> {
    let v: Vec<String> = s.split(',').map(|p| p.trim().to_string()).collect();
    match <[String; 3]>::try_from(v) {
        Ok(a) if a.iter().all(|n| !n.is_empty()) => Ok(a),
        _ => Err(format!(
            "expected three comma-separated column names (`g1,g2,g3`), got `{s}`"
        )),
    }
}

fn normalise(name: &[u8]) -> String {
    accalib_core::io::columns::normalise_name(&String::from_utf8_lossy(name))
}

fn find_columns(
    headers: &csv::ByteRecord,
    label: &str,
    gyro: Option<&[String; 3]>,
) -> Result<[usize; 6]> {
    let names: Vec<String> = headers.iter().map(normalise).collect();
    let a = find_accel(&names, label)?;
    let Some(g) = gyro else {
        return Ok([a[0], a[1], a[2], a[0], a[1], a[2]]);
    };
    if let Some(clash) = RATE_COLUMNS.iter().find(|c| names.iter().any(|n| n == *c)) {
        return Err(CliError::Input(format!(
            "{label}:1: the input already has a column `{clash}`, which apply appends with the corrected angular rate; rename or remove it"
        )));
    }
    let mut idx = [a[0], a[1], a[2], 0, 0, 0];
    let mut missing = Vec::new();
    for (k, want) in g.iter().enumerate() {
        match names.iter().position(|n| *n == normalise(want.as_bytes())) {
            Some(i) => idx[3 + k] = i,
            None => missing.push(want.as_str()),
        }
    }
    if !missing.is_empty() {
        return Err(CliError::Input(format!(
            "{label}:1: missing gyro column(s) {}; the header has `{}`; name the three raw gyro columns with --gyro-columns A,B,C",
            missing
                .iter()
                .map(|m| format!("`{}`", accalib_core::io::columns::quote(m)))
                .collect::<Vec<_>>()
                .join(", "),
            accalib_core::io::columns::quote_header(&names)
        )));
    }
    Ok(idx)
}

fn find_accel(names: &[String], label: &str) -> Result<[usize; 3]> {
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
        // A hint only for a missing required column; extra columns pass through untouched.
        let others: Vec<&str> = names
            .iter()
            .map(|n| n.as_str())
            .filter(|n| !READING_COLUMNS.contains(n))
            .collect();
        let hints: String = missing
            .iter()
            .map(|m| accalib_core::io::columns::suggest_missing(m, &others))
            .collect();
        return Err(CliError::Input(format!(
            "{label}:1: missing column(s) {}{hints}; the header has `{}`; apply needs the raw readings in columns a1,a2,a3",
            missing
                .iter()
                .map(|m| format!("`{m}`"))
                .collect::<Vec<_>>()
                .join(", "),
            accalib_core::io::columns::quote_header(names)
        )));
    }
    Ok(idx)
}

fn parse_cell(bytes: &[u8], label: &str, line: u64, column: usize, name: &str) -> Result<f64> {
    let text = std::str::from_utf8(bytes).unwrap_or("").trim();
    let shown = accalib_core::io::columns::quote_bytes(bytes.trim_ascii());
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(CliError::Input(format!(
            "{label}:{line}:{column}: column `{name}`: `{shown}` is not a finite number; repair or remove that row"
        ))),
        Err(_) => Err(CliError::Input(format!(
            "{label}:{line}:{column}: column `{name}`: `{shown}` is not a number"
        ))),
    }
}

/// Where a CSV scan is: at the start of a field, in an unquoted field, in a quoted field, or
/// just after a quote inside a quoted field (the end of the field, or the first of `""`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quoting {
    FieldStart,
    Unquoted,
    Quoted,
    QuoteInQuoted,
}

impl Quoting {
    fn next(self, b: u8) -> Quoting {
        match (self, b) {
            (Quoting::Quoted, b'"') => Quoting::QuoteInQuoted,
            (Quoting::Quoted, _) => Quoting::Quoted,
            (Quoting::FieldStart | Quoting::QuoteInQuoted, b'"') => Quoting::Quoted,
            (_, b',') => Quoting::FieldStart,
            _ => Quoting::Unquoted,
        }
    }
}

/// The longest record accepted (a quoted field left open would otherwise swallow the file).
const MAX_RECORD: usize = 1 << 20;

/// `read_until(b'\n')` that stops with an error once the record passes [`MAX_RECORD`] (a
/// 150 MB line of garbage is not read into memory, let alone echoed).
fn read_line_bounded(rdr: &mut impl BufRead, buf: &mut Vec<u8>) -> std::io::Result<usize> {
    let mut total = 0;
    loop {
        let available = rdr.fill_buf()?;
        if available.is_empty() {
            return Ok(total);
        }
        if let Some(p) = available.iter().position(|&b| b == b'\n') {
            buf.extend_from_slice(&available[..=p]);
            rdr.consume(p + 1);
            return Ok(total + p + 1);
        }
        let n = available.len();
        buf.extend_from_slice(available);
        rdr.consume(n);
        total += n;
        if buf.len() > MAX_RECORD {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "a line is longer than 1 MiB without a line break (`{}`): not a CSV file of readings",
                    accalib_core::io::columns::quote_bytes(buf)
                ),
            ));
        }
    }
}

/// Read one CSV record into `buf` without its line terminator: one physical line, or several
/// when a quoted field holds a line break. Returns the number of physical lines and bytes
/// consumed; `(0, 0)` at the end of the input.
fn read_record(rdr: &mut impl BufRead, buf: &mut Vec<u8>) -> std::io::Result<(u64, u64)> {
    buf.clear();
    let (mut lines, mut bytes) = (0u64, 0u64);
    let mut state = Quoting::FieldStart;
    loop {
        let start = buf.len();
        let n = read_line_bounded(rdr, buf)?;
        if n == 0 {
            break;
        }
        lines += 1;
        bytes += n as u64;
        let segment = &buf[start..];
        if state == Quoting::Quoted || segment.contains(&b'"') {
            state = segment.iter().fold(state, |q, &b| q.next(b));
        } else {
            state = Quoting::Unquoted;
        }
        if state != Quoting::Quoted {
            break;
        }
        if buf.len() > MAX_RECORD {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                "a quoted field is not closed within 1 MiB; close the quote (`\"`) of that field",
            ));
        }
    }
    while matches!(buf.last(), Some(b'\n' | b'\r')) {
        buf.pop();
    }
    Ok((lines, bytes))
}

/// The number of fields of a record and its cells at `idx`. Records without quotes are split
/// at commas in place; quoted ones go through the csv parser.
fn cells<'a, const N: usize>(
    record: &'a [u8],
    idx: &[usize; N],
    quoted: &'a mut csv::ByteRecord,
) -> std::result::Result<(usize, [&'a [u8]; N]), String> {
    if !record.contains(&b'"') {
        let mut out: [&[u8]; N] = [b""; N];
        let mut count = 0;
        for (i, field) in record.split(|&b| b == b',').enumerate() {
            for k in 0..N {
                if idx[k] == i {
                    out[k] = field;
                }
            }
            count = i + 1;
        }
        return Ok((count, out));
    }
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(record);
    if !rdr.read_byte_record(quoted).map_err(|e| e.to_string())? {
        quoted.clear();
    }
    let quoted: &'a csv::ByteRecord = quoted;
    Ok((quoted.len(), idx.map(|i| quoted.get(i).unwrap_or(b""))))
}

/// What a run of apply did.
struct Summary {
    rows: u64,
}

/// Read, correct and write every row: the work of the reading thread.
fn produce(
    corrector: &Corrector,
    file: File,
    size: u64,
    w: &mut impl Write,
    label: &str,
) -> Result<Summary> {
    let mut rdr = BufReader::with_capacity(1 << 20, file);
    let mut line: u64 = 0;
    let read_err = |e, line: u64| CliError::Io {
        context: format!("cannot read the input `{label}` after line {line}"),
        source: e,
    };
    let write_err = |e| CliError::Io {
        context: "cannot write the output".into(),
        source: e,
    };
    let mut record = Vec::with_capacity(256);
    // The header: the first non-empty record.
    let mut consumed = 0u64;
    loop {
        let (lines, bytes) = read_record(&mut rdr, &mut record).map_err(|e| read_err(e, line))?;
        line += lines;
        consumed += bytes;
        if lines == 0 || !record.is_empty() {
            break;
        }
    }
    let mut header = csv::ByteRecord::new();
    let mut hdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(record.as_slice());
    hdr.read_byte_record(&mut header).map_err(|e| {
        CliError::Input(format!(
            "{label}:{line}: cannot read the header: {}",
            accalib_core::io::columns::quote(&e.to_string())
        ))
    })?;
    let gyro_names = corrector.gyro.as_ref().map(|(_, n)| n);
    let idx = find_columns(&header, label, gyro_names)?;
    let width = header.len();
    w.write_all(&record).map_err(write_err)?;
    let appended: &[&str] = if corrector.gyro.is_some() {
        &["f1", "f2", "f3", "w1", "w2", "w3"]
    } else {
        &CORRECTED_COLUMNS
    };
    for c in appended {
        w.write_all(b",").map_err(write_err)?;
        w.write_all(c.as_bytes()).map_err(write_err)?;
    }
    w.write_all(b"\n").map_err(write_err)?;

    let bar = crate::io::progress_bar(size, "correcting", true);
    let mut quoted = csv::ByteRecord::new();
    let mut rows: u64 = 0;
    loop {
        let (lines, bytes) = read_record(&mut rdr, &mut record).map_err(|e| read_err(e, line))?;
        if lines == 0 {
            break;
        }
        let first_line = line + 1;
        line += lines;
        consumed += bytes;
        if record.is_empty() {
            continue;
        }
        let (count, cell) = cells(&record, &idx, &mut quoted).map_err(|e| {
            CliError::Input(format!(
                "{label}:{first_line}: malformed CSV: {}",
                accalib_core::io::columns::quote(&e)
            ))
        })?;
        if count != width {
            return Err(CliError::Input(format!(
                "{label}:{first_line}: malformed CSV: the row has {count} fields but the header has {width}; give one value per header column"
            )));
        }
        let mut a = [0.0; 3];
        for k in 0..3 {
            a[k] = parse_cell(cell[k], label, first_line, idx[k] + 1, READING_COLUMNS[k])?;
        }
        let f = corrector.accel.correct(a);
        let mut out = [f[0], f[1], f[2], 0.0, 0.0, 0.0];
        let n = match &corrector.gyro {
            Some((model, names)) => {
                let mut r = [0.0; 3];
                for k in 0..3 {
                    r[k] = parse_cell(cell[3 + k], label, first_line, idx[3 + k] + 1, &names[k])?;
                }
                let w3 = model.correct(r, f);
                out[3..].copy_from_slice(&w3);
                6
            }
            None => 3,
        };
        w.write_all(&record).map_err(write_err)?;
        for &v in &out[..n] {
            if !v.is_finite() {
                return Err(CliError::Input(format!(
                    "{label}:{first_line}: the corrected reading is not finite (the raw reading is far outside the sensor's range)"
                )));
            }
            w.write_all(b",").map_err(write_err)?;
            // serde_json writes the shortest decimal that reads back to the same f64.
            serde_json::to_writer(&mut *w, &v).map_err(|e| write_err(std::io::Error::other(e)))?;
        }
        w.write_all(b"\n").map_err(write_err)?;
        rows += 1;
        if rows.is_multiple_of(262_144) {
            bar.set_position(consumed);
        }
    }
    w.flush().map_err(write_err)?;
    bar.finish_and_clear();
    Ok(Summary { rows })
}

/// The size of the chunks handed to the writing thread.
const CHUNK: usize = 1 << 20;

/// The number of full chunks that may wait for the writing thread (bounds the memory).
const CHUNKS_IN_FLIGHT: usize = 4;

/// A writer that fills chunks and hands them to the writing thread, recycling the buffers it
/// gets back: at most `CHUNKS_IN_FLIGHT + 3` chunks exist at any time.
struct ChunkWriter {
    buf: Vec<u8>,
    full: SyncSender<Vec<u8>>,
    empty: Receiver<Vec<u8>>,
}

impl ChunkWriter {
    fn ship(&mut self) -> std::io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        let next = self
            .empty
            .try_recv()
            .unwrap_or_else(|_| Vec::with_capacity(CHUNK + 4096));
        let full = std::mem::replace(&mut self.buf, next);
        self.full
            .send(full)
            .map_err(|_| std::io::Error::other("the writing thread stopped"))
    }
}

impl Write for ChunkWriter {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.buf.extend_from_slice(bytes);
        if self.buf.len() >= CHUNK {
            self.ship()?;
        }
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.ship()
    }
}

/// Correct `input` into `output`: one thread reads, parses, corrects and formats; a second
/// writes the formatted chunks, so the kernel's copying overlaps the arithmetic.
fn stream(corrector: &Corrector, input: &Path, output: &mut File, label: &str) -> Result<Summary> {
    let file = File::open(input).context(|| format!("cannot open the input `{label}`"))?;
    let size = file.metadata().map(|m| m.len()).unwrap_or(0);
    std::thread::scope(|scope| {
        let (full_tx, full_rx) = sync_channel::<Vec<u8>>(CHUNKS_IN_FLIGHT);
        let (empty_tx, empty_rx) = channel::<Vec<u8>>();
        let writer = scope.spawn(move || -> std::io::Result<()> {
            for mut buf in full_rx {
                output.write_all(&buf)?;
                buf.clear();
                let _ = empty_tx.send(buf);
            }
            Ok(())
        });
        let mut w = ChunkWriter {
            buf: Vec::with_capacity(CHUNK + 4096),
            full: full_tx,
            empty: empty_rx,
        };
        let produced = produce(corrector, file, size, &mut w, label);
        drop(w);
        let written = writer
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("the writing thread failed")));
        match written {
            Err(e) => Err(CliError::Io {
                context: "cannot write the output".into(),
                source: e,
            }),
            Ok(()) => produced,
        }
    })
}

/// Run `accalib apply`.
pub fn run(args: &ApplyArgs) -> Result<ExitCode> {
    let guard = crate::io::guard([&args.calibration, &args.input], args.force);
    crate::io::check_outputs(&guard, &[&args.output])?;
    let (cal, warnings) = Calibration::load_checked(&args.calibration)
        .context(|| "cannot read the calibration file".into())?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let label = args.input.display().to_string();
    let gyro = match (&cal.gyro, &args.gyro_columns) {
        (None, Some(_)) => {
            return Err(CliError::Input(format!(
                "--gyro-columns: the calibration file `{}` has no gyro calibration; calibrate with the recording's gyro columns (`accalib calibrate --raw ... --gyro-columns gx,gy,gz --gyro-unit deg/s -o CAL.json`)",
                args.calibration.display()
            )));
        }
        (None, None) => None,
        (Some(g), Some(c)) => Some((g.model, c.clone())),
        (Some(g), None) => {
            // The default names, when the input has them.
            let has = header_names(&args.input)
                .is_some_and(|h| GYRO_COLUMNS.iter().all(|c| h.iter().any(|n| n == c)));
            has.then(|| (g.model, GYRO_COLUMNS.map(String::from)))
        }
    };
    let corrector = Corrector {
        accel: cal.model,
        gyro,
    };
    let summary = crate::io::write_file_atomically(&args.output, &guard, |file| {
        stream(&corrector, &args.input, file, &label)
    })?;
    let mut err = std::io::stderr().lock();
    let _ = writeln!(
        err,
        "corrected {} rows of {} into {} (columns f1,f2,f3{})",
        summary.rows,
        label,
        args.output.display(),
        match (&corrector.gyro, &cal.gyro) {
            (Some(_), _) => ", w1,w2,w3 in rad/s",
            (None, Some(_)) =>
                "; the calibration has a gyro but the input has no columns g1,g2,g3: give --gyro-columns to correct the gyro",
            (None, None) => "",
        }
    );
    Ok(ExitCode::SUCCESS)
}

/// The normalised names of the first non-empty line of a CSV file (None when unreadable).
fn header_names(path: &Path) -> Option<Vec<String>> {
    let file = File::open(path).ok()?;
    let mut rdr = BufReader::new(file);
    let mut record = Vec::new();
    loop {
        let (lines, _) = read_record(&mut rdr, &mut record).ok()?;
        if lines == 0 {
            return None;
        }
        if !record.is_empty() {
            break;
        }
    }
    let mut header = csv::ByteRecord::new();
    csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(record.as_slice())
        .read_byte_record(&mut header)
        .ok()?;
    Some(header.iter().map(normalise).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn records(text: &str) -> Vec<String> {
        let mut rdr = text.as_bytes();
        let mut buf = Vec::new();
        let mut out = Vec::new();
        while read_record(&mut rdr, &mut buf).unwrap().0 > 0 {
            out.push(String::from_utf8(buf.clone()).unwrap());
        }
        out
    }

    #[test]
    fn records_follow_quotes_across_lines() {
        assert_eq!(records("a,b\r\n1,2\n"), ["a,b", "1,2"]);
        assert_eq!(records("1,\"x\ny\",2\n3,4"), ["1,\"x\ny\",2", "3,4"]);
        assert_eq!(records("1,\"x\"\"\ny\",2\n"), ["1,\"x\"\"\ny\",2"]);
        // A quote inside an unquoted field is a literal and does not open a field.
        assert_eq!(records("1,5\"x,2\n3,4\n"), ["1,5\"x,2", "3,4"]);
        assert_eq!(records("\n\n"), ["", ""]);
    }

    #[test]
    fn cells_split_plain_and_quoted_records() {
        let mut q = csv::ByteRecord::new();
        let (n, c) = cells(b"t,1.5,x,2,3", &[1, 3, 4], &mut q).unwrap();
        assert_eq!((n, c), (5, [&b"1.5"[..], b"2", b"3"]));
        let (n, c) = cells(b"\"a,b\",1,2,3", &[1, 2, 3], &mut q).unwrap();
        assert_eq!((n, c), (4, [&b"1"[..], b"2", b"3"]));
    }
}
