//! The delimited-text reader (docs/method.md 8.1): CSV and what loggers write as they come, read
//! into the shared table ([`crate::recording::table`]) in one pass.
//!
//! * **Records** by the csv crate's quoting ([`crate::recording::records`]: quoted fields with the
//!   delimiter or a line break inside, doubled quotes, CRLF), bounded in size.
//! * **Delimiter** found from the first data rows (the header above them must split the same
//!   way): a tab, else a semicolon, else a comma, else runs of spaces; [`ReadOptions::delimiter`]
//!   forces one. With a semicolon, tab or space delimiter a decimal comma (`9,81`) is read too.
//!   Trailing delimiters (an empty last field on every row, or on the header) are ignored.
//! * **Data rows**: the first two rows of the same width with at least three numbers each (or
//!   numbers only); other fields may be text (a MAC address, a sensor name): such columns are
//!   ignored unless asked for, and named in the layout.
//! * **Header**: the line just before the data rows when it has as many fields and is not all
//!   numbers; else a `#` comment line before them with as many fields (`# time tx ty tz`); a
//!   file whose first rows are data has none, and its columns are given by index.
//! * **Metadata lines** before the header (`Fs,100`, `Initialization time,36.5`,
//!   `# sample rate: 100 Hz`) are skipped by themselves ([`ReadOptions::skip_rows`] forces a
//!   count); a sample rate or start time they state is used when the caller gives none.
//! * **Time**, **channels** and their defaults: `recording::table::resolve`; a second
//!   file of the same session (a gyro log with the same time stamps) is read in step
//!   ([`TextSource::companions`]).
//! * A binary file (no text, NUL bytes) is refused as such, never split into lines.
//! * **Fast path** (docs/method.md 8.4): a line without a quote, whole in the buffer, is split
//!   in place and its selected fields parsed there (`number_at`: Clinger's exact case);
//!   anything it does not settle (a width that differs, a field that is no plain number, a
//!   value too large for an f64 to hold as a whole number) is read again by the general path,
//!   which gives the same values and every message. A companion file is read on a thread of
//!   its own (`read_source`).
//!
//! Entry points: [`TextSource`], [`Delimiter`], [`read_bytes`], [`inspect`], [`PassThrough`].

use crate::error::{Error, Result};
use crate::io::columns::{normalise_name, quote, quote_bytes};
use crate::recording::common::parse_err;
use crate::recording::records::{Peek, RecordError, Records};
use crate::recording::table::{Defaults, FileFormat, Layout, ReadOptions, Rows, Table, resolve};
use std::io::{BufRead, Read};
use std::path::{Path, PathBuf};

/// The field delimiter of a text recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Delimiter {
    /// `,`
    Comma,
    /// `;`
    Semicolon,
    /// A tab.
    Tab,
    /// Runs of spaces or tabs (leading and trailing ones ignored).
    Whitespace,
}

impl Delimiter {
    /// The name used on the command line and in messages.
    pub fn name(self) -> &'static str {
        match self {
            Delimiter::Comma => "comma",
            Delimiter::Semicolon => "semicolon",
            Delimiter::Tab => "tab",
            Delimiter::Whitespace => "whitespace",
        }
    }

    /// The byte that separates fields (a space for runs of whitespace).
    pub fn byte(self) -> u8 {
        match self {
            Delimiter::Comma => b',',
            Delimiter::Semicolon => b';',
            Delimiter::Tab => b'\t',
            Delimiter::Whitespace => b' ',
        }
    }

    /// The delimiter of a line: a tab, else a semicolon, else a comma, else spaces.
    pub fn of_line(line: &[u8]) -> Delimiter {
        let trimmed = line.trim_ascii();
        if trimmed.contains(&b'\t') {
            Delimiter::Tab
        } else if trimmed.contains(&b';') {
            Delimiter::Semicolon
        } else if trimmed.contains(&b',') {
            Delimiter::Comma
        } else if trimmed.contains(&b' ') {
            Delimiter::Whitespace
        } else {
            Delimiter::Comma
        }
    }
}

impl std::str::FromStr for Delimiter {
    type Err = Error;
    /// `comma` or `,`, `semicolon` or `;`, `tab` or `\t`, `whitespace`, `space` or ` `.
    fn from_str(s: &str) -> Result<Delimiter> {
        match s.to_ascii_lowercase().as_str() {
            "comma" | "," => Ok(Delimiter::Comma),
            "semicolon" | ";" => Ok(Delimiter::Semicolon),
            "tab" | "\t" | "\\t" => Ok(Delimiter::Tab),
            "whitespace" | "space" | "spaces" | " " => Ok(Delimiter::Whitespace),
            other => Err(Error::InvalidOption {
                option: "delimiter".into(),
                reason: format!(
                    "unknown delimiter `{}`; choose comma, semicolon, tab or whitespace",
                    quote(other)
                ),
            }),
        }
    }
}

/// A text recording: the main file and, optionally, further files of the same session with
/// the same time stamps whose triads are appended (a gyro log beside the accelerometer log).
#[derive(Debug, Clone, PartialEq)]
pub struct TextSource {
    /// The main file.
    pub path: PathBuf,
    /// How to read it.
    pub format: ReadOptions,
    /// Further files read in step, row by row (same number of rows, same times).
    pub companions: Vec<(PathBuf, ReadOptions)>,
}

/// How far into the file the head is analysed (bytes).
const HEAD_BYTES: usize = 64 * 1024;

/// A number in a field: plain, padded, quoted, or with a decimal comma (when `comma_ok`).
fn number(f: &[u8], comma_ok: bool) -> Option<f64> {
    let f = unquote(f);
    let s = std::str::from_utf8(f).ok()?;
    match s.parse::<f64>() {
        Ok(v) => Some(v),
        Err(_) if comma_ok && s.bytes().filter(|&b| b == b',').count() == 1 => {
            s.replacen(',', ".", 1).parse().ok()
        }
        Err(_) => None,
    }
}

/// The powers of ten an f64 holds exactly.
const EXACT_POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A plain decimal (`[+-]digits[.digits][e[+-]digits]`) at `line[i..]`, read without the
/// standard parser when Clinger's exact case holds: at most 19 digits making a whole number of
/// at most 2^53, and a power of ten of at most 22, so one multiplication or division of two
/// exact values, rounded once, is the correctly rounded value (the standard parser's). The
/// value and where the number ends; `None` for anything else (the general path then reads
/// the row).
fn number_at(line: &[u8], mut i: usize) -> Option<(f64, usize)> {
    let len = line.len();
    let neg = match line.get(i)? {
        b'-' => {
            i += 1;
            true
        }
        b'+' => {
            i += 1;
            false
        }
        _ => false,
    };
    let mut m: u64 = 0;
    let int_start = i;
    while let Some(&b) = line.get(i) {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        m = m.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    let mut count = i - int_start;
    let mut scale: i32 = 0;
    if i < len && line[i] == b'.' {
        i += 1;
        let frac_start = i;
        while let Some(&b) = line.get(i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            m = m.wrapping_mul(10).wrapping_add(u64::from(d));
            i += 1;
        }
        count += i - frac_start;
        scale = -((i - frac_start) as i32);
    }
    // No digit at all, or more than 19 (the sum may have wrapped): the standard parser.
    if count == 0 || count > 19 {
        return None;
    }
    if i < len && (line[i] | 0x20) == b'e' {
        i += 1;
        let eneg = match line.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let exp_start = i;
        let mut e: i32 = 0;
        while let Some(&b) = line.get(i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 || i - exp_start >= 4 {
                break;
            }
            e = e * 10 + i32::from(d);
            i += 1;
        }
        if i == exp_start {
            return None;
        }
        scale += if eneg { -e } else { e };
    }
    if m > (1u64 << 53) {
        return None;
    }
    let v = if m == 0 {
        0.0
    } else if scale >= 0 {
        m as f64 * *EXACT_POW10.get(scale as usize)?
    } else {
        m as f64 / *EXACT_POW10.get(scale.unsigned_abs() as usize)?
    };
    Some((if neg { -v } else { v }, i))
}

/// [`number_at`] of a whole field (blanks around it allowed).
#[cfg(test)]
fn fast_number(f: &[u8]) -> Option<f64> {
    let f = f.trim_ascii();
    match number_at(f, 0)? {
        (v, end) if end == f.len() => Some(v),
        _ => None,
    }
}

std::thread_local! {
    /// The fast path, on unless a test turns it off to compare it with the general path.
    static FAST_PATH: std::cell::Cell<bool> = const { std::cell::Cell::new(true) };
}

#[cfg(test)]
std::thread_local! {
    /// Rows the fast path read on this thread (tests: that it is taken).
    static FAST_ROWS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

fn fast_path_on() -> bool {
    FAST_PATH.with(|c| c.get())
}

/// Read with the fast path off (on this thread) and back on: the general path alone, to
/// compare with (tests and the fuzz targets).
pub fn without_fast_path<T>(f: impl FnOnce() -> T) -> T {
    FAST_PATH.with(|c| c.set(false));
    let out = f();
    FAST_PATH.with(|c| c.set(true));
    out
}

/// No field slot: a column the caller did not ask for.
const NO_SLOT: usize = usize::MAX;

/// A row by the fast path (the module's docs): the fields of `line` split at `delimiter`
/// (runs of spaces and tabs for [`Delimiter::Whitespace`]), each field `slot_of` gives a slot
/// parsed by [`number_at`] into `out`, the others skipped. `false` when the general path must
/// read the line: another number of fields than `width`, a `#` first, a field asked for that
/// is not a plain number (a decimal comma, text, a NaN), or a value too large for an f64 to
/// hold as a whole number.
fn fast_fields(
    line: &[u8],
    delimiter: Delimiter,
    width: usize,
    slot_of: &[usize],
    out: &mut [f64],
) -> bool {
    let len = line.len();
    let blank = |b: u8| b == b' ' || b == b'\t';
    let ws = delimiter == Delimiter::Whitespace;
    let d = delimiter.byte();
    let mut i = 0usize;
    let mut field = 0usize;
    loop {
        while i < len && blank(line[i]) && (ws || line[i] != d) {
            i += 1;
        }
        if ws && i == len {
            break;
        }
        if field == 0 && i < len && line[i] == b'#' {
            return false;
        }
        if field >= width {
            return false;
        }
        let k = slot_of[field];
        if k != NO_SLOT {
            let Some((v, end)) = number_at(line, i) else {
                return false;
            };
            if v.abs() >= 9.0e15 {
                return false;
            }
            out[k] = v;
            i = end;
            if !ws {
                while i < len && blank(line[i]) && line[i] != d {
                    i += 1;
                }
            }
            if i < len && !(if ws { blank(line[i]) } else { line[i] == d }) {
                return false;
            }
        } else if ws {
            while i < len && !blank(line[i]) {
                i += 1;
            }
        } else {
            i = match memchr::memchr(d, &line[i..]) {
                Some(p) => i + p,
                None => len,
            };
        }
        field += 1;
        if !ws {
            if i == len {
                break;
            }
            // Past the delimiter.
            i += 1;
            if i == len {
                // A trailing delimiter (an empty last field): the general path.
                return false;
            }
        }
    }
    field == width
}

fn unquote(f: &[u8]) -> &[u8] {
    let f = f.trim_ascii();
    if f.len() >= 2 && f[0] == b'"' && f[f.len() - 1] == b'"' {
        &f[1..f.len() - 1]
    } else {
        f
    }
}

/// A whole number in a field (time stamps read exactly).
fn integer(f: &[u8]) -> Option<i64> {
    let f = unquote(f);
    let digits = f.strip_prefix(b"-").unwrap_or(f);
    if digits.is_empty() || digits.len() > 18 || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    std::str::from_utf8(f).ok()?.parse().ok()
}

fn is_skippable(line: &[u8]) -> bool {
    let t = line.trim_ascii();
    t.is_empty() || t[0] == b'#'
}

/// A metadata line as key and value: split at the first `,` `;` tab `:` `=` (or a run of
/// spaces when there is none).
fn metadata_pair(line: &[u8]) -> Option<(String, String)> {
    let text = String::from_utf8_lossy(line.trim_ascii());
    let text = text.trim_start_matches('#').trim();
    if text.is_empty() {
        return None;
    }
    let at = text
        .find([',', ';', '\t', ':', '='])
        .or_else(|| text.rfind(' '))?;
    let key = text[..at].trim().to_string();
    let value = text[at + 1..]
        .trim()
        .trim_matches([',', ';', '\t', ' '])
        .to_string();
    (!key.is_empty()).then_some((key, value))
}

/// The leading number of a metadata value (`100 Hz`, `100.0`, `36.5 s`).
fn leading_number(v: &str) -> Option<f64> {
    let end = v
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .unwrap_or(v.len());
    let x: f64 = v[..end].parse().ok()?;
    x.is_finite().then_some(x)
}

fn stated(metadata: &[(String, String)]) -> (Option<f64>, Option<f64>) {
    let mut rate = None;
    let mut start = None;
    for (k, v) in metadata {
        let k = k.to_ascii_lowercase().replace(['_', '-'], " ");
        let k = k
            .trim_end_matches("(hz)")
            .trim_end_matches("[hz]")
            .trim_end_matches("(s)")
            .trim();
        let rate_key = matches!(
            k,
            "fs" | "rate"
                | "sample rate"
                | "sampling rate"
                | "sample frequency"
                | "sampling frequency"
                | "frequency"
                | "odr"
                | "output data rate"
                | "rate hz"
                | "sample rate hz"
                | "sampling rate hz"
                | "samplerate"
                | "samplingrate"
        );
        let start_key = matches!(
            k,
            "initialization time"
                | "initialisation time"
                | "start time"
                | "start"
                | "t0"
                | "start time s"
        );
        if rate_key && rate.is_none() {
            let mut r = leading_number(v);
            if v.to_ascii_lowercase().contains("khz") {
                r = r.map(|x| x * 1e3);
            }
            rate = r.filter(|x| *x > 0.0);
        } else if start_key && start.is_none() {
            start = leading_number(v);
        }
    }
    (rate, start)
}

/// The complete lines of the head (without terminators), each with its byte offset.
fn head_lines(head: &[u8], eof: bool) -> Vec<(usize, &[u8])> {
    let complete = match head.iter().rposition(|&b| b == b'\n') {
        Some(p) if !eof => &head[..=p],
        Some(_) => head,
        None if eof => head,
        None => &head[..0],
    };
    let mut out = Vec::new();
    let mut at = 0usize;
    for raw in complete.split(|&b| b == b'\n') {
        let l = raw.strip_suffix(b"\r").unwrap_or(raw);
        out.push((at, l));
        at += raw.len() + 1;
    }
    if complete.ends_with(b"\n") || complete.is_empty() {
        out.pop();
    }
    if let Some(first) = out.first_mut() {
        let bom = "\u{feff}".as_bytes();
        if first.1.starts_with(bom) {
            first.1 = &first.1[bom.len()..];
            first.0 += bom.len();
        }
    }
    out
}

/// The fields of a record as the delimiter splits them: with runs of whitespace, the empty
/// fields between spaces dropped and tabs split too.
#[derive(Debug, Default)]
struct Split {
    /// (field, start, end) of each field within the record's fields.
    spans: Vec<(usize, usize, usize)>,
}

impl Split {
    /// Split the record read; the number of fields (trailing empty fields beyond `width` not
    /// counted).
    fn of<R: BufRead>(&mut self, rec: &Records<R>, d: Delimiter, width: Option<usize>) -> usize {
        self.spans.clear();
        if d == Delimiter::Whitespace {
            for i in 0..rec.len() {
                let f = rec.field(i);
                let mut start = 0usize;
                for (k, &b) in f.iter().chain(std::iter::once(&b'\t')).enumerate() {
                    if b == b'\t' {
                        if k > start {
                            self.spans.push((i, start, k));
                        }
                        start = k + 1;
                    }
                }
            }
            return self.spans.len();
        }
        let mut n = rec.len();
        let keep = width.unwrap_or(0).max(1);
        while n > keep && rec.field(n - 1).trim_ascii().is_empty() {
            n -= 1;
        }
        if width.is_none() {
            while n > 1 && rec.field(n - 1).trim_ascii().is_empty() {
                n -= 1;
            }
        }
        n
    }

    fn get<'a, R: BufRead>(&self, rec: &'a Records<R>, d: Delimiter, i: usize) -> &'a [u8] {
        if d == Delimiter::Whitespace {
            return match self.spans.get(i) {
                Some(&(f, a, b)) => &rec.field(f)[a..b],
                None => b"",
            };
        }
        rec.field(i)
    }
}

/// A row's fields as text, for the head analysis.
fn row_fields<R: BufRead>(rec: &Records<R>, d: Delimiter, width: Option<usize>) -> Vec<Vec<u8>> {
    let mut split = Split::default();
    let n = split.of(rec, d, width);
    (0..n).map(|i| split.get(rec, d, i).to_vec()).collect()
}

/// The first records of the head from byte `at` (line `line`, 1-based), split at `d`.
fn first_records(
    head: &[u8],
    at: usize,
    line: usize,
    d: Delimiter,
    count: usize,
) -> Vec<(usize, Vec<Vec<u8>>)> {
    let mut r = Records::new(&head[at..], d.byte(), true, line, false);
    let mut out = Vec::new();
    while out.len() < count {
        match r.read() {
            Ok(true) => {
                let f = row_fields(&r, d, None);
                if f.len() == 1 && f[0].trim_ascii().is_empty() {
                    continue;
                }
                out.push((r.line(), f));
            }
            _ => break,
        }
    }
    out
}

/// Whether a row holds data: at least three numbers, or numbers only.
fn is_data(fields: &[Vec<u8>], comma_ok: bool) -> bool {
    let numbers = fields
        .iter()
        .filter(|f| number(f, comma_ok).is_some())
        .count();
    !fields.is_empty() && (numbers == fields.len() || numbers >= 3)
}

fn all_numbers(fields: &[Vec<u8>], comma_ok: bool) -> bool {
    !fields.is_empty() && fields.iter().all(|f| number(f, comma_ok).is_some())
}

/// The fields of one line alone (a header or a `#` comment line), split at `d`.
fn line_fields(line: &[u8], d: Delimiter, width: usize) -> Vec<Vec<u8>> {
    let mut r = Records::new(line, d.byte(), false, 1, false);
    match r.read() {
        Ok(true) => row_fields(&r, d, Some(width)),
        _ => Vec::new(),
    }
}

/// What the head analysis found: the layout, where the data starts (byte offset in the head
/// and 1-based line) and which columns of the first data row are numbers.
struct Head {
    layout: Layout,
    data_at: usize,
    numeric: Vec<bool>,
}

/// Find the layout of a text recording from its head (the first [`HEAD_BYTES`] or the whole
/// file when shorter): the lines are read once; the reader goes on from there.
fn analyse(head: &[u8], label: &str, options: &ReadOptions, eof: bool) -> Result<Head> {
    options.validate()?;
    if !crate::recording::sniff::looks_like_text(head) {
        return Err(parse_err(
            label,
            None,
            None,
            format!(
                "this is not a text recording: its first bytes (`{}`) hold NUL or control bytes; {}",
                quote_bytes(&head[..head.len().min(16)]),
                match crate::recording::sniff::sniff(head, Path::new(label)) {
                    crate::recording::sniff::Sniffed::Format(f) if f != FileFormat::Text =>
                        format!(
                            "it is {}: read it as such (--format {})",
                            f.describe(),
                            f.name()
                        ),
                    crate::recording::sniff::Sniffed::Unsupported(what) => format!("it is {what}"),
                    _ =>
                        "give its format with --format (f32, f64, mat, npy, npz, mcap, ulog)".into(),
                }
            ),
        ));
    }
    let lines = head_lines(head, eof);
    if lines.is_empty() && !eof {
        return Err(parse_err(
            label,
            Some(1),
            None,
            format!(
                "the first line is longer than {} kB without a line break: not a text recording (`{}`)",
                HEAD_BYTES / 1024,
                quote_bytes(head)
            ),
        ));
    }
    if lines.iter().all(|(_, l)| is_skippable(l)) {
        return Err(parse_err(
            label,
            None,
            None,
            "the file is empty; expected a header with a time column and three accelerometer columns, or numeric rows".into(),
        ));
    }
    let start = options.skip_rows.unwrap_or(0);
    if start >= lines.len() {
        return Err(parse_err(
            label,
            None,
            None,
            format!(
                "--skip-rows {start} skips past the first {} lines read; nothing is left",
                lines.len()
            ),
        ));
    }
    let complete_end = lines.last().map_or(0, |(at, l)| at + l.len());
    let body = &head[..(complete_end + 1).min(head.len())];
    let delim_of = |line: &[u8]| {
        options
            .delimiter
            .unwrap_or_else(|| Delimiter::of_line(line))
    };
    let comma_ok = |d: Delimiter| d != Delimiter::Comma;
    let candidates: Vec<usize> = (start..lines.len())
        .filter(|&i| !is_skippable(lines[i].1))
        .collect();
    // The first record from which on the rows hold data (two in a row of the same width, or
    // the last record of the head).
    let mut found: Option<(usize, Delimiter, usize, Vec<bool>)> = None;
    for &i in &candidates {
        let d = delim_of(lines[i].1);
        let recs = first_records(body, lines[i].0, i + 1, d, 2);
        let Some((line, first)) = recs.first() else {
            continue;
        };
        if *line != i + 1 || !is_data(first, comma_ok(d)) {
            continue;
        }
        if let Some((_, second)) = recs.get(1)
            && !(second.len() == first.len() && is_data(second, comma_ok(d)))
        {
            continue;
        }
        let numeric = first
            .iter()
            .map(|f| number(f, comma_ok(d)).is_some())
            .collect();
        found = Some((i, d, first.len(), numeric));
        break;
    }
    let Some((data, delimiter, width, numeric)) = found else {
        return Err(parse_err(
            label,
            None,
            None,
            format!(
                "no numeric rows found in the first {} lines (the first is `{}`); check the delimiter (--delimiter) and the lines to skip (--skip-rows)",
                lines.len(),
                quote_bytes(lines[start].1)
            ),
        ));
    };
    // The header: the line before the data with as many fields, not all numbers; else a `#`
    // comment line before the data with as many fields.
    let before = candidates.iter().copied().take_while(|&i| i < data).last();
    let mut header_line: Option<(usize, bool)> = None;
    if options.header != Some(false) {
        if let Some(h) = before {
            let f = line_fields(lines[h].1, delimiter, width);
            if f.len() == width && !all_numbers(&f, comma_ok(delimiter)) {
                header_line = Some((h, false));
            }
        }
        if header_line.is_none() {
            let from = before.map_or(start, |b| b + 1);
            for j in (from..data).rev() {
                let t = lines[j].1.trim_ascii();
                let Some(rest) = t.strip_prefix(b"#") else {
                    continue;
                };
                let mut rest = rest;
                while let Some(r) = rest.strip_prefix(b"#") {
                    rest = r;
                }
                let f = line_fields(rest, delimiter, width);
                if f.len() == width && !all_numbers(&f, comma_ok(delimiter)) {
                    header_line = Some((j, true));
                    break;
                }
            }
        }
    }
    // No header fits the data: a line with the data's width further up that names columns
    // means the lines between are damaged rows (a quote left open); a header right above the
    // data with another width means the first row is.
    if header_line.is_none() && options.header != Some(false) {
        let named = |i: usize| {
            let f = line_fields(lines[i].1, delimiter, width);
            (f.len(), !all_numbers(&f, comma_ok(delimiter)))
        };
        let first = candidates.first().copied().filter(|&c| c < data);
        if let Some(h) = candidates
            .iter()
            .copied()
            .take_while(|&i| i < data)
            .find(|&i| named(i) == (width, true))
            && let Some(bad) = candidates.iter().copied().find(|&i| i > h && i < data)
        {
            return Err(parse_err(
                label,
                Some(bad + 1),
                None,
                format!(
                    "the row has {} fields, the header (line {}) {width}: a damaged row, or a quote left open (`{}`)",
                    named(bad).0,
                    h + 1,
                    quote_bytes(lines[bad].1)
                ),
            ));
        }
        if let (Some(b), Some(f)) = (before, first)
            && b == f
            && b + 1 == data
            && named(b).1
            && options.skip_rows.is_none()
        {
            return Err(parse_err(
                label,
                Some(data + 1),
                None,
                format!(
                    "the row has {width} fields, the header (line {}) {}: a short or damaged row (`{}`); give one value per header column",
                    b + 1,
                    named(b).0,
                    quote_bytes(lines[data].1)
                ),
            ));
        }
    }
    if options.header == Some(true) && header_line.is_none() {
        return Err(parse_err(
            label,
            Some(data + 1),
            None,
            format!(
                "no header line with {width} {} separated fields before the first numeric row (line {})",
                delimiter.name(),
                data + 1
            ),
        ));
    }
    let header: Option<Vec<String>> = header_line.map(|(h, comment)| {
        let line = lines[h].1;
        let line = if comment {
            line.trim_ascii()
                .strip_prefix(b"#")
                .unwrap_or(line)
                .trim_ascii_start()
        } else {
            line
        };
        let line = if comment {
            let mut l = line;
            while let Some(r) = l.strip_prefix(b"#") {
                l = r.trim_ascii_start();
            }
            l
        } else {
            line
        };
        line_fields(line, delimiter, width)
            .iter()
            .map(|f| normalise_name(&String::from_utf8_lossy(f)))
            .collect()
    });
    let preamble_end = match header_line {
        Some((h, false)) => h,
        _ => data,
    };
    let metadata: Vec<(String, String)> = (0..preamble_end)
        .filter(|&i| header_line.map(|(h, _)| h) != Some(i))
        .filter_map(|i| metadata_pair(lines[i].1))
        .collect();
    let (stated_rate_hz, stated_start_s) = stated(&metadata);
    let mut layout = Layout::new(FileFormat::Text);
    layout.delimiter = Some(delimiter);
    layout.skipped_lines = preamble_end;
    layout.header = header;
    layout.comment_header_line = header_line.filter(|h| h.1).map(|h| h.0 + 1);
    layout.width = width;
    layout.first_data_line = data + 1;
    layout.metadata = metadata;
    layout.stated_rate_hz = stated_rate_hz;
    layout.stated_start_s = stated_start_s;
    let defaults = Defaults {
        rate_hz: stated_rate_hz,
        start_s: stated_start_s,
        line: Some(header_line.map_or(data + 1, |h| h.0 + 1)),
        data_line: Some(data + 1),
        text: true,
        ..Defaults::default()
    };
    resolve(label, &mut layout, options, &defaults)?;
    let selected = layout.selection();
    layout.ignored_columns = (0..width)
        .filter(|i| !numeric[*i] && !selected.contains(i))
        .map(|i| match &layout.header {
            Some(h) if !h[i].is_empty() => h[i].clone(),
            _ => format!("column {i}"),
        })
        .collect();
    Ok(Head {
        layout,
        data_at: lines[data].0,
        numeric,
    })
}

/// The rows of a text table: records from the first data row on.
struct TextRows<R: BufRead> {
    records: Records<R>,
    split: Split,
    label: String,
    delimiter: Delimiter,
    comma_ok: bool,
    width: usize,
    selection: Vec<usize>,
    /// Per field, its slot in the row (the inverse of `selection`; [`NO_SLOT`] for a field
    /// not asked for); empty when the fast path is off (a field asked for twice).
    slot_of: Vec<usize>,
    names: Option<Vec<String>>,
    header_present: bool,
}

impl<R: BufRead> TextRows<R> {
    fn new(records: Records<R>, label: &str, layout: &Layout) -> TextRows<R> {
        let d = layout.delimiter.unwrap_or(Delimiter::Comma);
        let selection = layout.selection();
        let mut slot_of = vec![NO_SLOT; layout.width];
        for (k, &i) in selection.iter().enumerate() {
            match slot_of.get_mut(i) {
                Some(s) if *s == NO_SLOT => *s = k,
                _ => {
                    slot_of.clear();
                    break;
                }
            }
        }
        TextRows {
            records,
            split: Split::default(),
            label: label.to_string(),
            delimiter: d,
            comma_ok: d != Delimiter::Comma,
            width: layout.width,
            selection,
            slot_of,
            names: layout.header.clone(),
            header_present: layout.header.is_some(),
        }
    }

    fn err(&self, column: Option<usize>, message: String) -> Error {
        parse_err(&self.label, Some(self.records.line()), column, message)
    }

    fn record_error(&self, e: RecordError) -> Error {
        match e {
            RecordError::Io(e) => Error::io(Path::new(&self.label), e, "cannot read the recording"),
            other => parse_err(&self.label, None, None, other.message()),
        }
    }

    /// The next record that is a row (blank and comment lines skipped); its field count.
    fn next_record(&mut self) -> Result<Option<usize>> {
        loop {
            if !self.records.read().map_err(|e| self.record_error(e))? {
                return Ok(None);
            }
            let n = self
                .split
                .of(&self.records, self.delimiter, Some(self.width));
            let first = self
                .split
                .get(&self.records, self.delimiter, 0)
                .trim_ascii();
            if n == 0 || (n == 1 && first.is_empty()) || first.starts_with(b"#") {
                continue;
            }
            return Ok(Some(n));
        }
    }

    fn width_error(&self, count: usize) -> Error {
        let fields: Vec<&[u8]> = (0..count)
            .map(|i| self.split.get(&self.records, self.delimiter, i))
            .collect();
        let shown = fields.join(&self.delimiter.byte());
        self.err(
            None,
            format!(
                "the row has {count} fields, the {} {}: the file is truncated mid-row or a row is damaged (`{}`)",
                if self.header_present {
                    "header"
                } else {
                    "first row"
                },
                self.width,
                quote_bytes(&shown)
            ),
        )
    }

    fn field(&self, i: usize) -> &[u8] {
        self.split.get(&self.records, self.delimiter, i)
    }

    fn value_error(&self, i: usize) -> Error {
        let field = self.field(i);
        let name = self.names.as_ref().map_or_else(
            || format!("column {i}"),
            |h| format!("column `{}`", quote(&h[i])),
        );
        let what = match number(field, self.comma_ok) {
            Some(_) => "is not a finite number",
            None => "is not a number",
        };
        self.err(
            Some(i + 1),
            format!("{name}: `{}` {what}", quote_bytes(field.trim_ascii())),
        )
    }
}

impl<R: BufRead> TextRows<R> {
    /// The next row by the fast path (the module's docs): `Some(true)` a row read into `out`,
    /// `Some(false)` the end, `None` when the general path must read the next line.
    fn fast_row(&mut self, out: &mut [f64]) -> Result<Option<bool>> {
        if self.slot_of.is_empty() || !fast_path_on() {
            return Ok(None);
        }
        let line = match self.records.peek_plain() {
            Ok(Peek::Line(l)) => l,
            Ok(Peek::End) => return Ok(Some(false)),
            Ok(Peek::Other) => return Ok(None),
            Err(e) => {
                return Err(match e {
                    RecordError::Io(e) => {
                        Error::io(Path::new(&self.label), e, "cannot read the recording")
                    }
                    other => parse_err(&self.label, None, None, other.message()),
                });
            }
        };
        if !fast_fields(line, self.delimiter, self.width, &self.slot_of, out) {
            return Ok(None);
        }
        #[cfg(test)]
        FAST_ROWS.with(|c| c.set(c.get() + 1));
        self.records.accept_plain();
        Ok(Some(true))
    }
}

impl<R: BufRead> Rows for TextRows<R> {
    fn next_row(&mut self, out: &mut [f64]) -> Result<bool> {
        if let Some(read) = self.fast_row(out)? {
            return Ok(read);
        }
        let Some(n) = self.next_record()? else {
            return Ok(false);
        };
        if n != self.width {
            return Err(self.width_error(n));
        }
        for (k, &i) in self.selection.iter().enumerate() {
            match number(self.field(i), self.comma_ok) {
                Some(v) if v.is_finite() => out[k] = v,
                _ => return Err(self.value_error(i)),
            }
        }
        Ok(true)
    }

    fn exact(&self, k: usize) -> Option<i64> {
        integer(self.field(*self.selection.get(k)?))
    }

    fn place(&self) -> Option<usize> {
        Some(self.records.line())
    }
}

/// The stream of a file after its head was read: the head from the data on, then the rest.
type FileStream = std::io::BufReader<std::io::Chain<std::io::Cursor<Vec<u8>>, std::fs::File>>;

/// Read the head of a file (at most [`HEAD_BYTES`]); whether the file ended within it.
fn read_head(path: &Path) -> Result<(std::fs::File, Vec<u8>, bool)> {
    let mut file =
        std::fs::File::open(path).map_err(|e| Error::io(path, e, "cannot open the recording"))?;
    if file.metadata().map(|m| m.is_dir()).unwrap_or(false) {
        return Err(Error::io_other(
            path,
            std::io::ErrorKind::IsADirectory,
            "is a directory, not a recording".into(),
        ));
    }
    let mut head = vec![0u8; HEAD_BYTES];
    let mut filled = 0;
    while filled < head.len() {
        let n = file
            .read(&mut head[filled..])
            .map_err(|e| Error::io(path, e, "cannot read the recording"))?;
        if n == 0 {
            break;
        }
        filled += n;
    }
    head.truncate(filled);
    Ok((file, head, filled < HEAD_BYTES))
}

/// Open a text recording as a table (the head once; no second pass).
pub(crate) fn open(path: &Path, options: &ReadOptions) -> Result<Table<'static>> {
    let label = path.display().to_string();
    let (file, head, eof) = read_head(path)?;
    let h = analyse(&head, &label, options, eof)?;
    let stream = std::io::BufReader::with_capacity(
        1 << 20,
        std::io::Cursor::new(head[h.data_at..].to_vec()).chain(file),
    );
    let records: Records<FileStream> = Records::new(
        stream,
        h.layout.delimiter.unwrap_or(Delimiter::Comma).byte(),
        true,
        h.layout.first_data_line,
        false,
    );
    let rows = TextRows::new(records, &label, &h.layout);
    Ok(Table::new(label, h.layout, Box::new(rows)))
}

/// A reader over bytes in memory (tests and fuzzing): every row's time and triads to `f`.
pub fn read_bytes(
    bytes: &[u8],
    label: &str,
    options: &ReadOptions,
    mut f: impl FnMut(f64, &[[f64; 3]]) -> Result<bool>,
) -> Result<Layout> {
    let head = &bytes[..bytes.len().min(HEAD_BYTES)];
    let h = analyse(head, label, options, bytes.len() <= HEAD_BYTES)?;
    let records = Records::new(
        &bytes[h.data_at..],
        h.layout.delimiter.unwrap_or(Delimiter::Comma).byte(),
        true,
        h.layout.first_data_line,
        false,
    );
    let rows = TextRows::new(records, label, &h.layout);
    let mut table = Table::new(label.to_string(), h.layout.clone(), Box::new(rows));
    let mut out = vec![[0.0; 3]; h.layout.triads.len()];
    while let Some(t) = table.next(&mut out)? {
        if !f(t, &out)? {
            return Ok(h.layout);
        }
    }
    table.finish()?;
    Ok(h.layout)
}

/// The layout of a text recording, from its head alone (no pass over the file).
pub fn inspect(path: &Path, options: &ReadOptions) -> Result<Layout> {
    let label = path.display().to_string();
    let (_, head, eof) = read_head(path)?;
    analyse(&head, &label, options, eof).map(|h| h.layout)
}

/// Read a text source (the main file and its companions in step) and pass every row's time and
/// triads to `push` until it returns `Ok(false)`.
pub(crate) fn read_source(
    source: &TextSource,
    push: &mut impl FnMut(f64, &[[f64; 3]]) -> Result<bool>,
) -> Result<()> {
    let mut main = open(&source.path, &source.format)?;
    if source.companions.is_empty() {
        let mut out = vec![[0.0; 3]; main.layout.triads.len()];
        while let Some(t) = main.next(&mut out)? {
            if !push(t, &out)? {
                return Ok(());
            }
        }
        return main.finish();
    }
    // Each companion is read on a thread of its own, a block of rows at a time, while this
    // thread reads the main file: the rows meet here in order, and every error comes at the
    // row it belongs to, as when the files are read one after another.
    std::thread::scope(|scope| {
        let mut others = Vec::with_capacity(source.companions.len());
        for (p, f) in &source.companions {
            // A companion carries only its own triads (no accelerometer is looked for).
            let mut f = f.clone();
            f.companion = true;
            let (tx, rx) = std::sync::mpsc::sync_channel::<Block>(COMPANION_BLOCKS);
            scope.spawn(move || read_companion(p, &f, &tx));
            let first = rx
                .recv()
                .unwrap_or_else(|_| Block::failed_thread(&p.display().to_string()));
            others.push(Companion {
                label: p.display().to_string(),
                rx,
                block: first,
                at: 0,
            });
        }
        // A companion that cannot be opened is refused before the main file's rows.
        for o in &mut others {
            if let Some(e) = o.block.open_error.take() {
                return Err(e);
            }
        }
        let counts: Vec<usize> = std::iter::once(main.layout.triads.len())
            .chain(others.iter().map(|o| o.block.triads))
            .collect();
        let total: usize = counts.iter().sum();
        let mut out = vec![[0.0; 3]; total];
        loop {
            let (head, mut rest) = out.split_at_mut(counts[0]);
            let Some(t) = main.next(head)? else {
                for o in others.iter_mut() {
                    if let Some(row) = o.next()? {
                        let place = row.place;
                        return Err(parse_err(
                            &o.label,
                            place,
                            None,
                            format!(
                                "this file has more rows than `{}` ({} rows): the files of one session must have one row per sample each",
                                main.label,
                                main.rows_read()
                            ),
                        ));
                    }
                }
                break;
            };
            for (k, o) in others.iter_mut().enumerate() {
                let (mine, tail) = rest.split_at_mut(counts[k + 1]);
                rest = tail;
                match o.next()? {
                    None => {
                        return Err(main.err(format!(
                            "`{}` ends after {} rows, this file goes on: the files of one session must have one row per sample each",
                            o.label, o.block.rows_read
                        )));
                    }
                    Some(row) if (row.t - t).abs() > 1e-9 * t.abs().max(1.0) => {
                        let (u, place) = (row.t, row.place);
                        return Err(parse_err(
                            &o.label,
                            place,
                            None,
                            format!(
                                "time {u} s, but row {} of `{}` is at {t} s: the files of one session must have the same time stamps",
                                main.rows_read(),
                                main.label
                            ),
                        ));
                    }
                    Some(row) => mine.copy_from_slice(row.values),
                }
            }
            if !push(t, &out)? {
                return Ok(());
            }
        }
        main.finish()?;
        for o in others.iter_mut() {
            o.finish()?;
        }
        Ok(())
    })
}

/// Rows per block a companion's thread hands over, and blocks in flight.
const COMPANION_ROWS: usize = 4096;
const COMPANION_BLOCKS: usize = 4;

/// A block of a companion file's rows, as its reading thread hands them over.
struct Block {
    triads: usize,
    times: Vec<f64>,
    places: Vec<Option<usize>>,
    values: Vec<[f64; 3]>,
    /// Rows read before and within this block.
    rows_read: usize,
    /// The error after the block's rows (a row that cannot be read).
    error: Option<Error>,
    /// The end's checks failed ([`Table::finish`]), after the last block.
    finish_error: Option<Error>,
    /// The file could not be opened.
    open_error: Option<Error>,
    /// The file ended (checks passed) after this block.
    end: bool,
}

impl Block {
    fn failed_thread(label: &str) -> Block {
        Block {
            triads: 0,
            times: Vec::new(),
            places: Vec::new(),
            values: Vec::new(),
            rows_read: 0,
            error: None,
            finish_error: None,
            open_error: Some(Error::io_other(
                Path::new(label),
                std::io::ErrorKind::Other,
                "the thread reading this file stopped".into(),
            )),
            end: true,
        }
    }
}

/// A row of a companion.
struct CompanionRow<'a> {
    t: f64,
    place: Option<usize>,
    values: &'a [[f64; 3]],
}

/// The receiving end of a companion's thread.
struct Companion {
    label: String,
    rx: std::sync::mpsc::Receiver<Block>,
    block: Block,
    at: usize,
}

impl Companion {
    /// The next row; `None` at the end of the file; the file's error where it stands.
    fn next(&mut self) -> Result<Option<CompanionRow<'_>>> {
        while self.at >= self.block.times.len() {
            if let Some(e) = self.block.error.take() {
                return Err(e);
            }
            if self.block.end {
                return Ok(None);
            }
            self.block = self
                .rx
                .recv()
                .unwrap_or_else(|_| Block::failed_thread(&self.label));
            if let Some(e) = self.block.open_error.take() {
                return Err(e);
            }
            self.at = 0;
        }
        let i = self.at;
        self.at += 1;
        let n = self.block.triads;
        Ok(Some(CompanionRow {
            t: self.block.times[i],
            place: self.block.places[i],
            values: &self.block.values[i * n..(i + 1) * n],
        }))
    }

    /// The file's own checks at its end.
    fn finish(&mut self) -> Result<()> {
        match self.block.finish_error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Read a companion file in blocks into `tx` (the thread of [`read_source`]). The first block
/// says how many triads the file has (or why it could not be opened); the end's checks
/// ([`Table::finish`]) run on the thread once the rows are read, and their error comes after
/// the last row.
fn read_companion(path: &Path, format: &ReadOptions, tx: &std::sync::mpsc::SyncSender<Block>) {
    let mut table = match open(path, format) {
        Ok(t) => t,
        Err(e) => {
            let mut b = Block::failed_thread(&path.display().to_string());
            b.open_error = Some(e);
            let _ = tx.send(b);
            return;
        }
    };
    let triads = table.layout.triads.len();
    let new_block = |rows_read: usize| Block {
        triads,
        times: Vec::with_capacity(COMPANION_ROWS),
        places: Vec::with_capacity(COMPANION_ROWS),
        values: Vec::with_capacity(COMPANION_ROWS * triads),
        rows_read,
        error: None,
        finish_error: None,
        open_error: None,
        end: false,
    };
    // The first block is empty: it tells the reader the file opened and its triads.
    if tx.send(new_block(0)).is_err() {
        return;
    }
    let mut row = vec![[0.0; 3]; triads];
    let mut block = new_block(0);
    loop {
        match table.next(&mut row) {
            Ok(Some(t)) => {
                block.times.push(t);
                block.places.push(table.place());
                block.values.extend_from_slice(&row);
                block.rows_read = table.rows_read();
                if block.times.len() == COMPANION_ROWS {
                    let full = std::mem::replace(&mut block, new_block(table.rows_read()));
                    if tx.send(full).is_err() {
                        return;
                    }
                }
            }
            Ok(None) => {
                block.end = true;
                block.finish_error = table.finish().err();
                let _ = tx.send(block);
                return;
            }
            Err(e) => {
                block.error = Some(e);
                block.end = true;
                let _ = tx.send(block);
                return;
            }
        }
    }
}

/// A text table read row by row together with each row's bytes as written, for a command that
/// copies its input through (`accalib apply`): the same layout, quoting and checks as every
/// reader, the times not needed.
pub struct PassThrough {
    rows: TextRows<FileStream>,
    layout: Layout,
    values: Vec<f64>,
    data_at: u64,
}

impl PassThrough {
    /// Open `path`: its layout (the triads asked for in `options`, or the conventional
    /// accelerometer; no time column is needed) and the bytes of every line before the first
    /// data row (the header and anything above it), as written.
    pub fn open(path: &Path, options: &ReadOptions) -> Result<(PassThrough, Vec<u8>)> {
        let label = path.display().to_string();
        let (file, head, eof) = read_head(path)?;
        // The times are not needed: a time column is neither looked for nor checked.
        let mut options = options.clone();
        options.no_time = true;
        let h = analyse(&head, &label, &options, eof)?;
        let layout = h.layout;
        let preamble = head[..h.data_at].to_vec();
        let stream = std::io::BufReader::with_capacity(
            1 << 20,
            std::io::Cursor::new(head[h.data_at..].to_vec()).chain(file),
        );
        let records = Records::new(
            stream,
            layout.delimiter.unwrap_or(Delimiter::Comma).byte(),
            true,
            layout.first_data_line,
            true,
        );
        let rows = TextRows::new(records, &label, &layout);
        let _ = h.numeric;
        Ok((
            PassThrough {
                values: vec![0.0; layout.selection().len().max(1)],
                rows,
                layout,
                data_at: h.data_at as u64,
            },
            preamble,
        ))
    }

    /// The layout read.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The next row: its triads into `out` and its bytes as written (without the line
    /// terminator); `None` at the end.
    pub fn next(&mut self, out: &mut [[f64; 3]]) -> Result<Option<&[u8]>> {
        if !self.rows.next_row(&mut self.values)? {
            return Ok(None);
        }
        for (k, o) in out.iter_mut().enumerate().take(self.layout.triads.len()) {
            *o = [
                self.values[3 * k],
                self.values[3 * k + 1],
                self.values[3 * k + 2],
            ];
        }
        Ok(Some(self.rows.records.raw()))
    }

    /// The 1-based line of the row just read.
    pub fn line(&self) -> usize {
        self.rows.records.line()
    }

    /// The bytes of the file read so far.
    pub fn bytes_read(&self) -> u64 {
        self.data_at + self.rows.records.consumed()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::table::{Column, TimeUnit, Triad};

    type Rows = Vec<(f64, Vec<[f64; 3]>)>;

    fn read(text: &str, format: &ReadOptions) -> Result<(Layout, Rows)> {
        let mut rows = Vec::new();
        let layout = read_bytes(text.as_bytes(), "t.csv", format, |t, a| {
            rows.push((t, a.to_vec()));
            Ok(true)
        })?;
        Ok((layout, rows))
    }

    /// The rows and the error (its message) of `text` read by the fast and the general path.
    fn both_paths(text: &str, format: &ReadOptions) -> (String, String) {
        let show = |r: Result<(Layout, Rows)>| match r {
            Ok((_, rows)) => format!(
                "{:?}",
                rows.iter()
                    .map(|(t, a)| (
                        t.to_bits(),
                        a.iter().map(|v| v.map(f64::to_bits)).collect::<Vec<_>>()
                    ))
                    .collect::<Vec<_>>()
            ),
            Err(e) => format!("error: {e}"),
        };
        let fast = show(read(text, format));
        let general = show(without_fast_path(|| read(text, format)));
        (fast, general)
    }

    #[test]
    fn the_fast_path_reads_what_the_general_path_reads() {
        let cases = [
            "t,ax,ay,az\n0,1,2,3\n0.01,1.5,-2e-3,+3E2\n0.02, 1 ,2 , 3\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1,2,3,\n0.02,1,2,3\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1,,3\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1,2\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1,2,3,4\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1,x,3\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1,nan,3\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1,inf,3\n",
            "t,ax,ay,az\n0,1,2,3\n#0.01,1,2,3\n0.02,1,2,3\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,\"1\",2,3\n0.02,1,2,3\r\n0.03,1,2,3",
            "t,ax,ay,az,name\n0,1,2,3,imu9\n0.01,1,2,3,imu9\n0.02,1,2,3,\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,12345678901234567890,2,3\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1e400,2,3\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1e-400,2,3\n0.02,.5,5.,-.5\n",
            "t,ax,ay,az\n1700000000000000000,1,2,3\n1700000000010000000,1,2,3\n1700000000020000000,1,2,3\n",
            "t;ax;ay;az\n0;1,5;2;3\n0,01;1;2;3\n0,02;1;2;3\n",
            "t\tax\tay\taz\n0\t1\t2\t3\n0.01\t1\t\t3\n0.02\t1\t2\t3\t\n",
            "  t   ax ay  az\n 0 1 2 3\n 0.01  1 2 3 \n0.02\t1 2 3\n\n   \n0.03 1 2 3 4\n",
            "# time tx ty tz\n2.9840000e-02   3.3108000e+04   3.3329000e+04   3.6429000e+04\n3.9857000e-02   3.3096000e+04   3.3336000e+04   3.6437000e+04\n4.9840000e-02 3.3104000e+04 3.3333000e+04 3.6429000e+04\n",
            "t,ax,ay,az\n0,1,2,3\n0.01,1,2,3\n0.005,1,2,3\n",
        ];
        let before = FAST_ROWS.with(|c| c.get());
        for text in cases {
            let (fast, general) = both_paths(text, &ReadOptions::default());
            assert_eq!(fast, general, "{text:?}");
        }
        // The fast path read most of these rows (the rest went to the general path).
        let fast_rows = FAST_ROWS.with(|c| c.get()) - before;
        assert!(fast_rows >= 20, "{fast_rows} rows by the fast path");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]

        #[test]
        fn fast_numbers_are_the_standard_parser_s(
            sign in proptest::option::of(proptest::sample::select(vec!['-', '+'])),
            int in "[0-9]{0,21}",
            frac in proptest::option::of("[0-9]{0,21}"),
            exp in proptest::option::of((proptest::sample::select(vec!['e', 'E']),
                proptest::option::of(proptest::sample::select(vec!['-', '+'])), 0u32..500)),
        ) {
            let mut s = String::new();
            if let Some(c) = sign { s.push(c); }
            s.push_str(&int);
            if let Some(f) = &frac { s.push('.'); s.push_str(f); }
            if let Some((e, es, v)) = exp {
                s.push(e);
                if let Some(c) = es { s.push(c); }
                s.push_str(&v.to_string());
            }
            let std = s.parse::<f64>().ok();
            // Declined (None): the general path reads it (or refuses it) by the standard parser.
            if let Some(v) = fast_number(s.as_bytes()) {
                proptest::prop_assert_eq!(Some(v.to_bits()), std.map(f64::to_bits), "{}", s);
            }
        }

        #[test]
        fn fast_rows_are_the_general_path_s(
            rows in proptest::collection::vec(
                proptest::collection::vec("[ \t]{0,2}[-+]?[0-9]{0,3}[.]?[0-9]{0,3}([eE][-+]?[0-9]{1,2})?[ \t]{0,2}|[a-z#]{1,2}|", 4..=5),
                1..6),
            delimiter in proptest::sample::select(vec![",", ";", "\t", "   "]),
        ) {
            let mut text = format!("t{d}ax{d}ay{d}az\n0{d}1{d}2{d}3\n0.01{d}1{d}2{d}3\n", d = delimiter);
            for (k, r) in rows.iter().enumerate() {
                text.push_str(&format!("{}{}", 0.02 + 0.01 * k as f64, delimiter));
                text.push_str(&r[1..].join(delimiter));
                text.push('\n');
            }
            let (fast, general) = both_paths(&text, &ReadOptions::default());
            proptest::prop_assert_eq!(fast, general, "{:?}", text);
        }
    }

    #[test]
    fn delimiters_are_found_from_the_header() {
        for (d, text) in [
            (
                Delimiter::Comma,
                "t,ax,ay,az\n0,1,2,3\n0.01,1,2,3\n0.02,1,2,3\n",
            ),
            (
                Delimiter::Semicolon,
                "t;ax;ay;az\n0;1,5;2;3\n0,01;1;2;3\n0,02;1;2;3\n",
            ),
            (
                Delimiter::Tab,
                "t\tax\tay\taz\n0\t1\t2\t3\n0.01\t1\t2\t3\n0.02\t1\t2\t3\n",
            ),
            (
                Delimiter::Whitespace,
                "  t   ax ay  az\n 0 1 2 3\n 0.01  1 2 3\n0.02 1 2 3\n",
            ),
        ] {
            let (l, rows) = read(text, &ReadOptions::default()).unwrap();
            assert_eq!(l.delimiter, Some(d), "{text}");
            assert_eq!(rows.len(), 3);
            assert!((rows[1].0 - 0.01).abs() < 1e-12);
        }
        let (_, rows) = read(
            "t;ax;ay;az\n0;1,5;2;3\n0,01;1;2;3\n0,02;1;2;3\n",
            &ReadOptions::default(),
        )
        .unwrap();
        assert_eq!(rows[0].1[0], [1.5, 2.0, 3.0]);
        let e = read(
            "t;ax;ay;az\n0;1;2;3\n1;1;2;3\n2;1;2;3\n",
            &ReadOptions::default().delimiter(Some(Delimiter::Comma)),
        )
        .unwrap_err();
        assert!(e.to_string().contains("--delimiter"), "{e}");
    }

    #[test]
    fn metadata_lines_and_headerless_files() {
        let text = "Fs,100\nInitialization time,36.5\n\nax,ay,az\n1,2,3\n1,2,3\n1,2,3\n";
        let (l, rows) = read(text, &ReadOptions::default()).unwrap();
        assert_eq!(l.stated_rate_hz, Some(100.0));
        assert_eq!(l.stated_start_s, Some(36.5));
        assert_eq!(l.skipped_lines, 3);
        assert!((rows[2].0 - 36.52).abs() < 1e-12, "{}", rows[2].0);
        let text = "   2.98e-02   3.31e+04   3.33e+04   3.64e+04\n   3.98e-02   3.31e+04   3.33e+04   3.64e+04\n   4.98e-02   3.31e+04   3.33e+04   3.64e+04\n";
        let e = read(text, &ReadOptions::default()).unwrap_err();
        assert!(
            e.to_string()
                .contains("--time-column 0 --accel-columns 1,2,3"),
            "{e}"
        );
        let f = ReadOptions::default()
            .time_column(Some(Column::Index(0)))
            .triads(vec![Triad::accel(
                "accel",
                [Column::Index(1), Column::Index(2), Column::Index(3)],
            )]);
        let (l, rows) = read(text, &f).unwrap();
        assert!(l.header.is_none());
        assert_eq!(rows[0].1[0], [3.31e4, 3.33e4, 3.64e4]);
    }

    #[test]
    fn time_units_index_columns_and_implausible_rates() {
        let mut text = String::from("timestamp,ax,ay,az\n");
        for i in 0..100u64 {
            text.push_str(&format!(
                "{},1,2,3\n",
                1_700_000_000_000_000_000u64 + i * 10_000_000
            ));
        }
        let e = read(&text, &ReadOptions::default()).unwrap_err();
        assert!(e.to_string().contains("--time-unit ns"), "{e}");
        let (_, rows) = read(&text, &ReadOptions::default().time_unit(Some(TimeUnit::Ns))).unwrap();
        assert!(
            (rows[1].0 - rows[0].0 - 0.01).abs() < 1e-6,
            "{}",
            rows[1].0 - rows[0].0
        );
        let text = "n_samples,acc_x,acc_y,acc_z\n0,1,2,3\n1,1,2,3\n2,1,2,3\n";
        let e = read(text, &ReadOptions::default()).unwrap_err();
        assert!(e.to_string().contains("sample index"), "{e}");
        let (l, rows) = read(text, &ReadOptions::default().rate_hz(Some(102.4))).unwrap();
        assert!(l.time_source.contains("n_samples"));
        assert!((rows[2].0 - 2.0 / 102.4).abs() < 1e-12);
    }

    #[test]
    fn several_triads_in_one_pass_and_extra_columns() {
        let text = "id,ts,x,t1,a4,ax,ay,az,bx,by,bz,gx,gy,gz\n1,0,0,0,0,1,2,3,4,5,6,7,8,9\n2,1,0,0,0,1,2,3,4,5,6,7,8,9\n3,2,0,0,0,1,2,3,4,5,6,7,8,9\n";
        let name = |s: &str| Column::Name(s.into());
        let f = ReadOptions::default()
            .rate_hz(Some(10.0))
            .time_column(None)
            .triads(vec![
                Triad::accel("a", [name("ax"), name("ay"), name("az")]),
                Triad::accel("b", [name("bx"), name("by"), name("bz")]),
                Triad::gyro("gyro", [name("gx"), name("gy"), name("gz")]),
            ]);
        let (_, rows) = read(text, &f).unwrap();
        assert_eq!(
            rows[1].1,
            vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]]
        );
        let e = read(
            text,
            &f.clone().triads(vec![Triad::accel(
                "a",
                [name("ax"), name("ay"), name("a_z")],
            )]),
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("no accelerometer `a` column `a_z`"),
            "{e}"
        );
    }

    #[test]
    fn bad_rows_are_quoted_briefly() {
        let garbage = "z".repeat(300_000);
        let e = read(&garbage, &ReadOptions::default()).unwrap_err();
        assert!(e.to_string().len() < 600, "{}", e.to_string().len());
        let text = format!(
            "t,ax,ay,az\n0,1,2,3\n1,1,2,3\n2,{},2,3\n",
            "q".repeat(10_000)
        );
        let e = read(&text, &ReadOptions::default()).unwrap_err();
        assert!(e.to_string().len() < 600, "{e}");
        assert!(e.to_string().starts_with("t.csv:4:2: column `ax`"), "{e}");
    }

    #[test]
    fn text_columns_comment_headers_quotes_and_trailing_delimiters() {
        // A MAC address and a sensor name among the numbers.
        let text = "mac,sensor,t,ax,ay,az\n00:1a:7d:da:71:13,imu9,0.00,1,2,3\n00:1a:7d:da:71:13,imu9,0.01,1,2,3\n00:1a:7d:da:71:13,imu9,0.02,1,2,3\n";
        let (l, rows) = read(text, &ReadOptions::default()).unwrap();
        assert_eq!(rows.len(), 3);
        assert_eq!(l.ignored_columns, ["mac", "sensor"]);
        // A `#` header line and rows with a trailing space.
        let text = "# time tx ty tz gx gy gz\n1700000000.00 0.1 0.2 9.8 0.01 0.02 0.03 \n1700000000.01 0.1 0.2 9.8 0.01 0.02 0.03 \n";
        let f = ReadOptions::default().triads(vec![Triad::accel(
            "accel",
            ["tx", "ty", "tz"].map(|n| Column::Name(n.into())),
        )]);
        let (l, rows) = read(text, &f).unwrap();
        assert_eq!(l.comment_header_line, Some(1));
        assert_eq!(rows[1].1[0], [0.1, 0.2, 9.8]);
        assert!((rows[1].0 - rows[0].0 - 0.01).abs() < 1e-6);
        // Quoted fields with the delimiter and a line break inside, a trailing comma.
        let text = "t,ax,note,ay,az,\n0,1,\"a, b\",2,3,\n0.01,1,\"c\nd\",2,3,\n0.02,1,x,2,3,\n";
        let (_, rows) = read(text, &ReadOptions::default()).unwrap();
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[2].1[0], [1.0, 2.0, 3.0]);
        // A duplicated column name that is used is refused with its columns.
        let e = read(
            "time,a1,a2,a3,a1\n0,1,2,3,4\n1,1,2,3,4\n",
            &ReadOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("columns 1 and 4"), "{e}");
        // Binary bytes are not lines.
        let e = read("\u{0}\u{1}\u{2}NUMPY", &ReadOptions::default()).unwrap_err();
        assert!(e.to_string().contains("not a text recording"), "{e}");
    }
}
