//! Delimited records with the csv crate's quoting (`csv-core`: quoted fields, doubled quotes,
//! line breaks inside quotes, CRLF, blank and `#` comment lines skipped), in bounded memory (a
//! record of more than [`MAX_RECORD`] bytes, such as a quote left open, is an error, not an
//! allocation of the whole file), with the line each record starts on and, on request, its raw
//! bytes (the `apply` command copies them through). docs/method.md 8.1.
//!
//! Entry points: [`Records`], [`RecordError`].

use std::io::BufRead;

/// The longest record accepted (bytes).
pub const MAX_RECORD: usize = 1 << 20;

/// The most fields of a record.
const MAX_FIELDS: usize = 1 << 16;

/// Why a record could not be read.
#[derive(Debug)]
pub enum RecordError {
    /// The input failed.
    Io(std::io::Error),
    /// A record longer than [`MAX_RECORD`] (an unclosed quote, or not text at all), with the
    /// line it starts on and its first bytes.
    TooLong {
        /// The 1-based line the record starts on.
        line: usize,
        /// Its first bytes.
        head: Vec<u8>,
        /// Whether a quoted field is open.
        quoted: bool,
    },
    /// More than 65 536 fields in one record.
    TooManyFields {
        /// The 1-based line the record starts on.
        line: usize,
    },
}

impl RecordError {
    /// The message, naming the line.
    pub fn message(&self) -> String {
        match self {
            RecordError::Io(e) => e.to_string(),
            RecordError::TooLong { line, head, quoted } => {
                if *quoted {
                    format!(
                        "a quoted field opened on line {line} is not closed within {} MiB (`{}`); close the quote (`\"`) of that field",
                        MAX_RECORD >> 20,
                        crate::io::columns::quote_bytes(head)
                    )
                } else {
                    format!(
                        "line {line} is longer than {} MiB (`{}`): not a recording row",
                        MAX_RECORD >> 20,
                        crate::io::columns::quote_bytes(head)
                    )
                }
            }
            RecordError::TooManyFields { line } => {
                format!("line {line} has more than {MAX_FIELDS} fields: not a recording row")
            }
        }
    }
}

/// What [`Records::plain_line`] found.
enum Plain {
    Record,
    Skipped,
    End,
    Quoted,
}

/// What [`Records::peek_plain`] found: the next record's line, the end, or a line that
/// needs csv-core ([`Records::read`]).
pub enum Peek<'a> {
    /// The next record's line (without its terminator), whole in the buffer, without a quote
    /// or a carriage return inside; not consumed until [`Records::accept_plain`].
    Line(&'a [u8]),
    /// The end of the input.
    End,
    /// A line that needs [`Records::read`] (quoted, split across the buffer, or too long).
    Other,
}

/// A reader of delimited records.
pub struct Records<R: BufRead> {
    core: csv_core::Reader,
    delimiter: u8,
    comments: bool,
    input: R,
    out: Vec<u8>,
    ends: Vec<usize>,
    fields: usize,
    raw: Vec<u8>,
    keep_raw: bool,
    /// Lines fully consumed so far (the count of `\n` read), plus the base.
    lines: usize,
    start_line: usize,
    /// Where the record proper starts in `raw` (after skipped blank and comment lines).
    record_at: usize,
    done: bool,
    consumed: u64,
    first: [u8; 256],
    first_len: usize,
    /// The length (with its terminator) of the line [`Records::peek_plain`] handed out.
    peeked: usize,
}

impl<R: BufRead> Records<R> {
    /// Records split at `delimiter`, the first byte of `input` on line `first_line` (1-based);
    /// `comments`: lines starting with `#` are skipped; `keep_raw`: each record's raw bytes are
    /// kept ([`Records::raw`]).
    pub fn new(
        input: R,
        delimiter: u8,
        comments: bool,
        first_line: usize,
        keep_raw: bool,
    ) -> Records<R> {
        let core = csv_core::ReaderBuilder::new()
            .delimiter(delimiter)
            .comment(comments.then_some(b'#'))
            .build();
        Records {
            core,
            delimiter,
            comments,
            input,
            out: vec![0; 1024],
            ends: vec![0; 64],
            fields: 0,
            raw: Vec::new(),
            keep_raw,
            lines: first_line.saturating_sub(1),
            start_line: first_line,
            record_at: 0,
            done: false,
            consumed: 0,
            first: [0; 256],
            first_len: 0,
            peeked: 0,
        }
    }

    /// The bytes of the input consumed so far.
    pub fn consumed(&self) -> u64 {
        self.consumed
    }

    /// Read the next record; `Ok(false)` at the end.
    pub fn read(&mut self) -> Result<bool, RecordError> {
        if self.done {
            return Ok(false);
        }
        // Lines without a quote, whole in the buffer, split by the delimiter directly: csv-core
        // would split them the same way (no quoting in them to follow), at a third of the cost.
        loop {
            match self.plain_line()? {
                Plain::Record => return Ok(true),
                Plain::Skipped => continue,
                Plain::End => {
                    self.done = true;
                    return Ok(false);
                }
                Plain::Quoted => break,
            }
        }
        let line_before = self.lines;
        let mut nout = 0usize;
        let mut nend = 0usize;
        self.raw.clear();
        // The first bytes of the record are kept for a message (without a copy of the whole).
        self.first_len = 0;
        let mut newlines_before_record: Option<usize> = None;
        let mut leading = LeadScan::default();
        loop {
            let buf = self.input.fill_buf().map_err(RecordError::Io)?;
            let (res, nin, o, e) =
                self.core
                    .read_record(buf, &mut self.out[nout..], &mut self.ends[nend..]);
            let consumed = &buf[..nin];
            let nl = memchr::memchr_iter(b'\n', consumed).count();
            if newlines_before_record.is_none()
                && let Some(k) = leading.scan(consumed)
            {
                newlines_before_record = Some(k);
            }
            if self.keep_raw {
                self.raw.extend_from_slice(consumed);
            } else if self.first_len < self.first.len() {
                let take = (self.first.len() - self.first_len).min(consumed.len());
                self.first[self.first_len..self.first_len + take]
                    .copy_from_slice(&consumed[..take]);
                self.first_len += take;
            }
            self.lines += nl;
            self.consumed += nin as u64;
            self.input.consume(nin);
            nout += o;
            nend += e;
            let size = if self.keep_raw { self.raw.len() } else { nout };
            match res {
                csv_core::ReadRecordResult::InputEmpty => {}
                csv_core::ReadRecordResult::OutputFull => {
                    if self.out.len() >= MAX_RECORD {
                        return Err(self.too_long(line_before, &leading));
                    }
                    let n = (self.out.len() * 2).min(MAX_RECORD);
                    self.out.resize(n, 0);
                }
                csv_core::ReadRecordResult::OutputEndsFull => {
                    if self.ends.len() >= MAX_FIELDS {
                        return Err(RecordError::TooManyFields {
                            line: line_before + 1 + newlines_before_record.unwrap_or(0),
                        });
                    }
                    let n = self.ends.len() * 2;
                    self.ends.resize(n, 0);
                }
                csv_core::ReadRecordResult::Record => {
                    self.fields = nend;
                    self.start_line = line_before + 1 + newlines_before_record.unwrap_or(0);
                    self.record_at = if self.keep_raw { leading.record_at } else { 0 };
                    return Ok(true);
                }
                csv_core::ReadRecordResult::End => {
                    self.done = true;
                    return Ok(false);
                }
            }
            if size > MAX_RECORD {
                return Err(self.too_long(line_before, &leading));
            }
        }
    }

    fn too_long(&self, line_before: usize, leading: &LeadScan) -> RecordError {
        let head = if self.keep_raw {
            self.raw[..self.raw.len().min(256)].to_vec()
        } else {
            self.first[..self.first_len].to_vec()
        };
        // csv-core does not expose its state: a record this long that holds a quote and spans
        // lines has a quote left open.
        let body = &head[leading.record_at.min(head.len())..];
        let quoted =
            memchr::memchr(b'"', body).is_some_and(|q| memchr::memchr(b'\n', &body[q..]).is_some());
        RecordError::TooLong {
            line: line_before + 1 + leading.newlines,
            head: body.to_vec(),
            quoted,
        }
    }

    /// The next line when it needs no quoting: a record (split into the fields), a blank or
    /// comment line (skipped), the end; or `Quoted` when csv-core must read it.
    fn plain_line(&mut self) -> Result<Plain, RecordError> {
        let buf = self.input.fill_buf().map_err(RecordError::Io)?;
        if buf.is_empty() {
            return Ok(Plain::End);
        }
        let Some(p) = memchr::memchr(b'\n', buf) else {
            return Ok(Plain::Quoted);
        };
        let mut line = &buf[..p];
        if let Some(l) = line.strip_suffix(b"\r") {
            line = l;
        }
        if memchr::memchr2(b'"', b'\r', line).is_some() || p > MAX_RECORD {
            return Ok(Plain::Quoted);
        }
        let skip = line.is_empty() || (self.comments && line[0] == b'#');
        if !skip {
            if line.len() > self.out.len() {
                self.out.resize(line.len().next_power_of_two(), 0);
            }
            // The fields one after another, without their delimiters (as csv-core writes them).
            let mut n = 0usize;
            let mut at = 0usize;
            let mut start = 0usize;
            for d in memchr::memchr_iter(self.delimiter, line).chain(std::iter::once(line.len())) {
                if n >= self.ends.len() {
                    if self.ends.len() >= MAX_FIELDS {
                        return Err(RecordError::TooManyFields {
                            line: self.lines + 1,
                        });
                    }
                    let k = self.ends.len() * 2;
                    self.ends.resize(k, 0);
                }
                let len = d - start;
                self.out[at..at + len].copy_from_slice(&line[start..d]);
                at += len;
                self.ends[n] = at;
                n += 1;
                start = d + 1;
            }
            self.fields = n;
            if self.keep_raw {
                self.raw.clear();
                self.raw.extend_from_slice(line);
                self.record_at = 0;
            }
        }
        self.input.consume(p + 1);
        self.consumed += (p + 1) as u64;
        self.lines += 1;
        if skip {
            return Ok(Plain::Skipped);
        }
        self.start_line = self.lines;
        Ok(Plain::Record)
    }

    /// The next record's line for a caller that splits it itself (the text reader's fast
    /// path): blank and comment lines before it are consumed as [`Records::read`] skips them;
    /// the line is consumed by [`Records::accept_plain`], or read again by [`Records::read`]
    /// when the caller leaves it. Never used with raw bytes kept.
    pub fn peek_plain(&mut self) -> Result<Peek<'_>, RecordError> {
        self.peeked = 0;
        if self.done {
            return Ok(Peek::End);
        }
        if self.keep_raw {
            return Ok(Peek::Other);
        }
        let end = loop {
            let buf = self.input.fill_buf().map_err(RecordError::Io)?;
            if buf.is_empty() {
                return Ok(Peek::End);
            }
            let Some(p) = memchr::memchr(b'\n', buf) else {
                return Ok(Peek::Other);
            };
            let end = if p > 0 && buf[p - 1] == b'\r' {
                p - 1
            } else {
                p
            };
            let line = &buf[..end];
            if p > MAX_RECORD || memchr::memchr2(b'"', b'\r', line).is_some() {
                return Ok(Peek::Other);
            }
            if line.is_empty() || (self.comments && line[0] == b'#') {
                self.input.consume(p + 1);
                self.consumed += (p + 1) as u64;
                self.lines += 1;
                continue;
            }
            self.peeked = p + 1;
            break end;
        };
        let buf = self.input.fill_buf().map_err(RecordError::Io)?;
        Ok(Peek::Line(&buf[..end]))
    }

    /// Consume the line [`Records::peek_plain`] handed out, as the record read (its fields are
    /// the caller's: [`Records::len`] is 0 after it).
    pub fn accept_plain(&mut self) {
        let p = std::mem::take(&mut self.peeked);
        if p == 0 {
            return;
        }
        self.input.consume(p);
        self.consumed += p as u64;
        self.lines += 1;
        self.start_line = self.lines;
        self.fields = 0;
    }

    /// The number of fields of the record read.
    pub fn len(&self) -> usize {
        self.fields
    }

    /// Whether the record has no fields.
    pub fn is_empty(&self) -> bool {
        self.fields == 0
    }

    /// Field `i` of the record read (unquoted), empty beyond its last.
    pub fn field(&self, i: usize) -> &[u8] {
        if i >= self.fields {
            return b"";
        }
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        &self.out[start..self.ends[i]]
    }

    /// The 1-based line the record starts on.
    pub fn line(&self) -> usize {
        self.start_line
    }

    /// The raw bytes of the record (as in the file, without its line terminator), when kept.
    pub fn raw(&self) -> &[u8] {
        let mut r = &self.raw[self.record_at.min(self.raw.len())..];
        while let Some((&last, rest)) = r.split_last() {
            if last == b'\n' || last == b'\r' {
                r = rest;
            } else {
                break;
            }
        }
        r
    }
}

/// Finds where a record proper starts after the blank and comment lines csv-core skips: the
/// number of line breaks before it and its offset in the consumed bytes.
#[derive(Debug, Default)]
struct LeadScan {
    newlines: usize,
    offset: usize,
    record_at: usize,
    in_comment: bool,
    at_line_start: bool,
    started: bool,
}

impl LeadScan {
    /// Scan more consumed bytes; `Some(newlines)` once the record's first byte is seen.
    fn scan(&mut self, bytes: &[u8]) -> Option<usize> {
        if !self.started {
            self.started = true;
            self.at_line_start = true;
        }
        for &b in bytes {
            if self.in_comment {
                if b == b'\n' {
                    self.in_comment = false;
                    self.newlines += 1;
                    self.at_line_start = true;
                }
            } else if b == b'\n' {
                self.newlines += 1;
                self.at_line_start = true;
            } else if b == b'\r' {
            } else if b == b'#' && self.at_line_start {
                self.in_comment = true;
            } else {
                self.record_at = self.offset;
                return Some(self.newlines);
            }
            self.offset += 1;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(text: &str, comments: bool) -> Vec<(usize, Vec<String>, String)> {
        let mut r = Records::new(text.as_bytes(), b',', comments, 1, true);
        let mut out = Vec::new();
        while r.read().unwrap() {
            let f = (0..r.len())
                .map(|i| String::from_utf8_lossy(r.field(i)).to_string())
                .collect();
            out.push((r.line(), f, String::from_utf8_lossy(r.raw()).to_string()));
        }
        out
    }

    #[test]
    fn quotes_lines_and_comments() {
        let r = all("a,b\r\n\n# note\n1,\"x,\ny\"\n\"q\"\"\",2", true);
        assert_eq!(r.len(), 3);
        assert_eq!(r[0], (1, vec!["a".into(), "b".into()], "a,b".into()));
        assert_eq!(r[1].0, 4);
        assert_eq!(r[1].1, vec!["1".to_string(), "x,\ny".into()]);
        assert_eq!(r[1].2, "1,\"x,\ny\"");
        assert_eq!(r[2].0, 6);
        assert_eq!(r[2].1, vec!["q\"".to_string(), "2".into()]);
    }

    #[test]
    fn an_open_quote_is_bounded() {
        let text = format!("1,\"2\n{}", "3,4\n".repeat(400_000));
        let mut r = Records::new(text.as_bytes(), b',', true, 1, false);
        let e = r.read().unwrap_err();
        assert!(e.message().contains("line 1"), "{}", e.message());
        assert!(e.message().contains("not closed"), "{}", e.message());
    }
}
