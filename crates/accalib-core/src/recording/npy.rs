//! The NumPy reader (feature `npy`; docs/method.md 8.1): `.npy` arrays (`np.save`) and `.npz`
//! archives (`np.savez`, `np.savez_compressed`), their headers and dtypes by the `npyz` crate, the
//! archive's directory by `zip`.
//!
//! * A 2-D array N × M of numbers (float, int, uint, bool; either byte order; C or Fortran order):
//!   its columns by index from 0; an array stored with the samples along its second axis
//!   (M × N with fewer than 65 rows) is read transposed.
//! * A structured array (`np.save(f, rec)` of a record dtype, what `df.to_records()` gives): its
//!   fields are the named columns (`t`, `ax`, ...; a field that is itself an array of k values
//!   gives `name_1` .. `name_k`); `datetime64` / `timedelta64` fields are times in their unit.
//! * An `.npz` archive: its arrays of one length make one table, named after them (`t`, `acc_1`,
//!   `acc_2`, `acc_3`, ...), or the array named by [`crate::recording::ReadOptions::topic`].
//!
//! Arrays whose samples are contiguous (C order, samples along the first axis; structured
//! arrays) are streamed, in bounded memory, also from inside an archive; the others are read
//! whole (8 bytes per value read).
//!
//! Entry points: `open`, `open_npz` (crate-internal: the sources call them).

use crate::error::{Error, Result};
use crate::io::columns::{normalise_name, quote};
use crate::recording::common::parse_err;
use crate::recording::table::{
    Defaults, FileFormat, Layout, ReadOptions, Rows, Table, TimeUnit, resolve,
};
use npyz::{DType, Endianness, NpyHeader, Order, TypeChar, TypeStr};
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where the bytes come from: a file (opened once per array streamed) or memory (tests, fuzzing).
#[derive(Clone)]
enum Src {
    Path(PathBuf),
    Bytes(Arc<[u8]>),
}

trait ReadSeek: Read + Seek {}
impl<T: Read + Seek> ReadSeek for T {}

impl Src {
    fn open(&self) -> std::io::Result<Box<dyn ReadSeek>> {
        match self {
            Src::Path(p) => Ok(Box::new(std::fs::File::open(p)?)),
            Src::Bytes(b) => Ok(Box::new(std::io::Cursor::new(ArcBytes(b.clone())))),
        }
    }
}

struct ArcBytes(Arc<[u8]>);

impl AsRef<[u8]> for ArcBytes {
    fn as_ref(&self) -> &[u8] {
        &self.0
    }
}

/// A number of a dtype from its bytes, and the whole number it is for integer types.
fn decode(ts: &TypeStr, b: &[u8]) -> (f64, Option<i64>) {
    let big = ts.endianness() == Endianness::Big;
    macro_rules! num {
        ($t:ty) => {{
            let a: [u8; std::mem::size_of::<$t>()] = b.try_into().expect("the column's width");
            if big {
                <$t>::from_be_bytes(a)
            } else {
                <$t>::from_le_bytes(a)
            }
        }};
    }
    match (ts.type_char(), b.len()) {
        (TypeChar::Float, 4) => (num!(f32) as f64, None),
        (TypeChar::Float, 8) => (num!(f64), None),
        (TypeChar::Int | TypeChar::DateTime | TypeChar::TimeDelta, 8) => {
            let v = num!(i64);
            (v as f64, Some(v))
        }
        (TypeChar::Int, 4) => (num!(i32) as f64, None),
        (TypeChar::Int, 2) => (num!(i16) as f64, None),
        (TypeChar::Int, 1) => (b[0] as i8 as f64, None),
        (TypeChar::Uint, 8) => {
            let v = num!(u64);
            (v as f64, i64::try_from(v).ok())
        }
        (TypeChar::Uint, 4) => (num!(u32) as f64, None),
        (TypeChar::Uint, 2) => (num!(u16) as f64, None),
        (TypeChar::Uint | TypeChar::Bool, 1) => (b[0] as f64, None),
        _ => (f64::NAN, None),
    }
}

/// Whether a dtype is a number accalib reads (and its width).
fn numeric(ts: &TypeStr) -> Option<usize> {
    let n = ts.num_bytes()?;
    let ok = match ts.type_char() {
        TypeChar::Float => n == 4 || n == 8,
        TypeChar::Int | TypeChar::Uint => matches!(n, 1 | 2 | 4 | 8),
        TypeChar::Bool => n == 1,
        TypeChar::DateTime | TypeChar::TimeDelta => n == 8,
        _ => false,
    };
    ok.then_some(n)
}

/// The time unit of a datetime64 / timedelta64 dtype.
fn time_unit(ts: &TypeStr) -> Option<TimeUnit> {
    if !matches!(ts.type_char(), TypeChar::DateTime | TypeChar::TimeDelta) {
        return None;
    }
    match ts.time_units()? {
        npyz::TimeUnits::Second => Some(TimeUnit::S),
        npyz::TimeUnits::Millisecond => Some(TimeUnit::Ms),
        npyz::TimeUnits::Microsecond => Some(TimeUnit::Us),
        npyz::TimeUnits::Nanosecond => Some(TimeUnit::Ns),
        _ => None,
    }
}

/// One column of an array: its name, where it is in a row (bytes) and its type.
#[derive(Clone)]
struct Col {
    name: String,
    offset: usize,
    ts: TypeStr,
}

/// An array as a table block.
struct Block {
    name: String,
    shape: Vec<u64>,
    samples: usize,
    columns: Vec<Col>,
    /// Bytes per sample when the samples are contiguous (streamed), else `None` (read whole,
    /// with `whole_index(sample, channel)` the element index).
    row_bytes: Option<usize>,
    /// Read whole: (element stride per sample, per channel), element width.
    strides: (usize, usize),
    item: usize,
    /// The byte offset of the data in its stream, and how the stream is decoded.
    data_start: u64,
    entry: Entry,
}

/// How an array's bytes are stored: in the `.npy` file itself, or an entry of an `.npz`.
#[derive(Clone, Copy)]
enum Entry {
    Plain,
    Stored { start: u64, size: u64 },
    Deflated { start: u64, size: u64 },
}

/// The block of an array header, or why it is not a table.
fn block_of(
    name: &str,
    header: &NpyHeader,
    data_start: u64,
    entry: Entry,
) -> std::result::Result<Block, String> {
    let shape: Vec<u64> = header.shape().to_vec();
    let base = |s: &str| {
        let n = normalise_name(s);
        if n.is_empty() { "x".to_string() } else { n }
    };
    match header.dtype() {
        DType::Plain(ts) => {
            let item = numeric(&ts).ok_or_else(|| format!("its dtype `{ts}` is not a number"))?;
            let (samples, channels, contiguous) = match shape.as_slice() {
                [n] => (*n, 1, true),
                [a, b] => {
                    let along_rows = !(a < b && *a < 65);
                    let (samples, channels) = if along_rows { (*a, *b) } else { (*b, *a) };
                    // Contiguous samples: C order with the samples along the first axis, or
                    // Fortran order with them along the second.
                    let contiguous = (header.order() == Order::C) == along_rows;
                    (samples, channels, contiguous)
                }
                other => return Err(format!("it has {} dimensions, not one or two", other.len())),
            };
            let samples = usize::try_from(samples).map_err(|_| "it is too long".to_string())?;
            let channels = usize::try_from(channels).map_err(|_| "it is too wide".to_string())?;
            if channels > 4096 {
                return Err(format!(
                    "it has {channels} channels per sample (at most 4096)"
                ));
            }
            let columns = (0..channels)
                .map(|c| Col {
                    name: if channels == 1 {
                        base(name)
                    } else {
                        format!("{}_{}", base(name), c + 1)
                    },
                    offset: c * item,
                    ts: ts.clone(),
                })
                .collect();
            let strides = if header.order() == Order::C {
                match shape.as_slice() {
                    [_, b] if shape[0] >= shape[1] || shape[0] >= 65 => (*b as usize, 1),
                    [_, b] => (1, *b as usize),
                    _ => (1, 1),
                }
            } else {
                match shape.as_slice() {
                    [a, _] if shape[0] >= shape[1] || shape[0] >= 65 => (1, *a as usize),
                    [a, _] => (*a as usize, 1),
                    _ => (1, 1),
                }
            };
            Ok(Block {
                name: name.to_string(),
                shape,
                samples,
                columns,
                row_bytes: contiguous.then(|| channels * item),
                strides,
                item,
                data_start,
                entry,
            })
        }
        DType::Record(fields) => {
            let [n] = shape.as_slice() else {
                return Err("it is a structured array of more than one dimension".into());
            };
            let samples = usize::try_from(*n).map_err(|_| "it is too long".to_string())?;
            let mut columns = Vec::new();
            let mut offset = 0usize;
            for f in &fields {
                let width = dtype_bytes(&f.dtype)
                    .ok_or_else(|| format!("its field `{}` has no fixed size", f.name))?;
                match &f.dtype {
                    DType::Plain(ts) if numeric(ts).is_some() => columns.push(Col {
                        name: base(&f.name),
                        offset,
                        ts: ts.clone(),
                    }),
                    DType::Array(k, inner) => {
                        if let DType::Plain(ts) = inner.as_ref()
                            && let Some(item) = numeric(ts)
                            && *k <= 4096
                        {
                            for j in 0..*k as usize {
                                columns.push(Col {
                                    name: format!("{}_{}", base(&f.name), j + 1),
                                    offset: offset + j * item,
                                    ts: ts.clone(),
                                });
                            }
                        }
                    }
                    _ => {}
                }
                offset = offset
                    .checked_add(width)
                    .ok_or("its records are too large")?;
            }
            if offset == 0 || offset > (1 << 20) {
                return Err(format!("its records are {offset} bytes"));
            }
            Ok(Block {
                name: name.to_string(),
                shape,
                samples,
                columns,
                row_bytes: Some(offset),
                strides: (1, 1),
                item: 0,
                data_start,
                entry,
            })
        }
        DType::Array(..) => Err("its dtype is an array".into()),
    }
}

/// The bytes of a dtype.
fn dtype_bytes(d: &DType) -> Option<usize> {
    match d {
        DType::Plain(ts) => ts.num_bytes(),
        DType::Array(k, inner) => dtype_bytes(inner)?.checked_mul(usize::try_from(*k).ok()?),
        DType::Record(fields) => fields
            .iter()
            .try_fold(0usize, |acc, f| acc.checked_add(dtype_bytes(&f.dtype)?)),
    }
}

/// An open stream of an array's data bytes.
fn data_stream(src: &Src, block: &Block) -> std::io::Result<Box<dyn Read>> {
    let mut f = src.open()?;
    match block.entry {
        Entry::Plain => {
            f.seek(SeekFrom::Start(block.data_start))?;
            Ok(Box::new(BufReader::with_capacity(1 << 18, f)))
        }
        Entry::Stored { start, size } => {
            f.seek(SeekFrom::Start(start))?;
            let mut r = BufReader::with_capacity(1 << 18, f.take(size));
            skip(&mut r, block.data_start)?;
            Ok(Box::new(r))
        }
        Entry::Deflated { start, size } => {
            f.seek(SeekFrom::Start(start))?;
            let d = flate2::read::DeflateDecoder::new(BufReader::new(f.take(size)));
            let mut r = BufReader::with_capacity(1 << 18, d);
            skip(&mut r, block.data_start)?;
            Ok(Box::new(r))
        }
    }
}

fn skip(r: &mut impl Read, n: u64) -> std::io::Result<()> {
    let copied = std::io::copy(&mut r.take(n), &mut std::io::sink())?;
    if copied < n {
        return Err(std::io::ErrorKind::UnexpectedEof.into());
    }
    Ok(())
}

/// The longest header accepted (bytes): numpy writes a few hundred, and its own reader refuses
/// more than 10,000 unless told otherwise (`max_header_size`, numpy 1.24 on, for the same
/// reason as here: the header is a Python literal, costly to parse).
const MAX_HEADER: usize = 10_000;

/// The deepest nesting of brackets in a header accepted: a structured dtype with sub-arrays
/// nests `{ [ ( [ ( (`, six; one more nested record, eight. The `npyz` crate's parser (pest,
/// through `py_literal`) backtracks: a header that fails deep inside costs about twice as much
/// per level (fuzzing found 450-byte headers nested 16 deep that took seconds).
const MAX_HEADER_NESTING: usize = 8;

/// Why a header's text is not a Python literal numpy could have written, found in one pass
/// before it is parsed: a bracket that does not close or closes the wrong one, a string
/// that does not end, or nesting deeper than [`MAX_HEADER_NESTING`] (brackets inside quoted
/// strings are text, not nesting).
fn header_shape_problem(text: &[u8]) -> Option<String> {
    let mut open: Vec<u8> = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let b = text[i];
        match b {
            b'\'' | b'"' => {
                i += 1;
                while i < text.len() && text[i] != b {
                    if text[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                if i >= text.len() {
                    return Some("its header has a quoted string that does not end".into());
                }
            }
            b'(' | b'[' | b'{' => {
                open.push(b);
                if open.len() > MAX_HEADER_NESTING {
                    return Some(format!(
                        "its header nests brackets deeper than {MAX_HEADER_NESTING} levels (numpy writes at most a few)"
                    ));
                }
            }
            b')' | b']' | b'}' => {
                let want = match b {
                    b')' => b'(',
                    b']' => b'[',
                    _ => b'{',
                };
                if open.pop() != Some(want) {
                    return Some(format!(
                        "its header closes a `{}` that is not open",
                        b as char
                    ));
                }
            }
            _ => {}
        }
        i += 1;
    }
    (!open.is_empty()).then(|| {
        format!(
            "its header leaves {} bracket(s) open (a header cut short?)",
            open.len()
        )
    })
}

/// The header of an array in a stream, and the data's offset after it. Its stated length is
/// checked first (the `npyz` crate allocates it before reading it).
fn header_of(mut r: impl Read) -> std::io::Result<(NpyHeader, u64)> {
    let mut prefix = [0u8; 12];
    let mut got = 0;
    while got < prefix.len() {
        let n = r.read(&mut prefix[got..])?;
        if n == 0 {
            break;
        }
        got += n;
    }
    let mut head = prefix[..got].to_vec();
    if got >= 10 && head.starts_with(b"\x93NUMPY") {
        let (start, len) = match head[6] {
            1 => (10, u16::from_le_bytes([head[8], head[9]]) as usize),
            _ if got >= 12 => (
                12,
                u32::from_le_bytes([head[8], head[9], head[10], head[11]]) as usize,
            ),
            _ => (got, 0),
        };
        if len > MAX_HEADER {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "its header claims {len} bytes (numpy writes a few hundred and reads at most {MAX_HEADER})"
                ),
            ));
        }
        // The header text is read here and its brackets, strings and nesting checked before
        // `npyz` parses it (its backtracking parser takes time exponential in the depth of
        // nested brackets at which it fails).
        let want = (start + len).saturating_sub(head.len());
        (&mut r).take(want as u64).read_to_end(&mut head)?;
        let text = &head[start.min(head.len())..];
        if let Some(why) = header_shape_problem(text) {
            return Err(std::io::Error::new(std::io::ErrorKind::InvalidData, why));
        }
    }
    let mut counted = Counted {
        inner: std::io::Cursor::new(head).chain(&mut r),
        n: 0,
    };
    let header = NpyHeader::from_reader(&mut counted)?;
    Ok((header, counted.n))
}

struct Counted<R> {
    inner: R,
    n: u64,
}

impl<R: Read> Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let k = self.inner.read(buf)?;
        self.n += k as u64;
        Ok(k)
    }
}

/// A decoded value, and the whole number it is for 64-bit integer types.
type Value = (f64, Option<i64>);

/// One array of the table being read.
struct Part {
    stream: Option<Box<dyn Read>>,
    row: Vec<u8>,
    /// (slot, column) of the selection taken from this array.
    slots: Vec<(usize, Col)>,
    /// Read whole: the selected columns' values, one vector per slot of `slots`.
    whole: Vec<Vec<Value>>,
}

/// The rows of a NumPy table.
struct NpyRows {
    parts: Vec<Part>,
    samples: usize,
    row: usize,
    ints: Vec<Option<i64>>,
    label: String,
}

impl Rows for NpyRows {
    fn next_row(&mut self, out: &mut [f64]) -> Result<bool> {
        if self.row >= self.samples {
            return Ok(false);
        }
        for p in self.parts.iter_mut() {
            if let Some(s) = p.stream.as_mut() {
                s.read_exact(&mut p.row).map_err(|e| {
                    parse_err(
                        &self.label,
                        None,
                        None,
                        format!(
                            "the data ends at sample {} of {} ({e}): the file is truncated",
                            self.row + 1,
                            self.samples
                        ),
                    )
                })?;
                for (slot, c) in &p.slots {
                    let b = &p.row[c.offset..c.offset + c.ts.num_bytes().unwrap_or(0)];
                    let (v, i) = decode(&c.ts, b);
                    out[*slot] = v;
                    self.ints[*slot] = i;
                }
            } else {
                for (k, (slot, _)) in p.slots.iter().enumerate() {
                    let (v, i) = p.whole[k][self.row];
                    out[*slot] = v;
                    self.ints[*slot] = i;
                }
            }
        }
        for (k, v) in out.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: format!(
                        "sample {} (from 1), value {k} of {}",
                        self.row + 1,
                        self.label
                    ),
                    value: *v,
                });
            }
        }
        self.row += 1;
        Ok(true)
    }

    fn exact(&self, k: usize) -> Option<i64> {
        self.ints.get(k).copied().flatten()
    }

    fn place(&self) -> Option<usize> {
        None
    }
}

/// Read a whole (non-contiguous) array's selected columns.
fn read_whole(
    src: &Src,
    block: &Block,
    cols: &[(usize, Col)],
    label: &str,
) -> Result<Vec<Vec<Value>>> {
    let total = block
        .shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(usize::try_from(d).ok()?))
        .and_then(|n| n.checked_mul(block.item))
        .ok_or_else(|| parse_err(label, None, None, "the array is too large".into()))?;
    let mut bytes = Vec::new();
    let mut s = data_stream(src, block)
        .map_err(|e| Error::io(Path::new(label), e, "cannot read the array"))?;
    s.by_ref()
        .take(total as u64)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(Path::new(label), e, "cannot read the array"))?;
    if bytes.len() < total {
        return Err(parse_err(
            label,
            None,
            None,
            format!(
                "`{}` holds {} of its {} bytes: the file is truncated",
                quote(&block.name),
                bytes.len(),
                total
            ),
        ));
    }
    let (per_sample, per_channel) = block.strides;
    Ok(cols
        .iter()
        .map(|(_, c)| {
            let channel = c.offset / block.item.max(1);
            (0..block.samples)
                .map(|j| {
                    let e = j * per_sample + channel * per_channel;
                    decode(&c.ts, &bytes[e * block.item..(e + 1) * block.item])
                })
                .collect()
        })
        .collect())
}

/// The table of the chosen blocks.
fn table(
    src: Src,
    label: &str,
    blocks: Vec<Block>,
    listing: Vec<String>,
    format: FileFormat,
    options: &ReadOptions,
) -> Result<Table<'static>> {
    let usable: Vec<usize> = (0..blocks.len())
        .filter(|&i| !blocks[i].columns.is_empty())
        .collect();
    let chosen: Vec<usize> = match &options.topic {
        Some(name) => match blocks.iter().position(|b| b.name == *name) {
            Some(i) => vec![i],
            None => {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "there is no array `{}`; the file holds {}",
                        quote(name),
                        listing.join(", ")
                    ),
                ));
            }
        },
        None => {
            let longest = usable.iter().map(|&i| blocks[i].samples).max().unwrap_or(0);
            let same: Vec<usize> = usable
                .iter()
                .copied()
                .filter(|&i| blocks[i].samples == longest)
                .collect();
            if same.iter().map(|&i| blocks[i].columns.len()).sum::<usize>() < 3 {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "no array of three or more numeric columns to read as a recording; the file holds {}",
                        if listing.is_empty() {
                            "nothing".to_string()
                        } else {
                            listing.join(", ")
                        }
                    ),
                ));
            }
            same
        }
    };
    // Column names: the arrays' (an archive, several arrays) or the fields' (a structured array).
    let named = format == FileFormat::Npz || chosen.len() > 1 || blocks[chosen[0]].item == 0;
    let mut all: Vec<(usize, Col)> = Vec::new();
    for &b in &chosen {
        for c in &blocks[b].columns {
            all.push((b, c.clone()));
        }
    }
    let mut layout = Layout::new(format);
    layout.width = all.len();
    let names: Vec<String> = all.iter().map(|(_, c)| c.name.clone()).collect();
    layout.header = named.then(|| names.clone());
    layout.table = Some(
        chosen
            .iter()
            .map(|&b| blocks[b].name.clone())
            .collect::<Vec<_>>()
            .join(", "),
    );
    layout.tables = listing;
    let mut defaults = Defaults::default();
    if let Some((_, c)) = all.iter().find(|(_, c)| time_unit(&c.ts).is_some()) {
        defaults.time = Some((c.name.clone(), time_unit(&c.ts).expect("checked")));
    }
    resolve(label, &mut layout, options, &defaults)?;
    let selection = layout.selection();
    let samples = blocks[chosen[0]].samples;
    let mut parts = Vec::new();
    for &b in &chosen {
        let block = &blocks[b];
        let slots: Vec<(usize, Col)> = selection
            .iter()
            .enumerate()
            .filter(|(_, s)| all[**s].0 == b)
            .map(|(k, &s)| (k, all[s].1.clone()))
            .collect();
        if slots.is_empty() {
            continue;
        }
        let part = match block.row_bytes {
            Some(n) => Part {
                stream: Some(
                    data_stream(&src, block)
                        .map_err(|e| Error::io(Path::new(label), e, "cannot read the array"))?,
                ),
                row: vec![0; n],
                whole: Vec::new(),
                slots,
            },
            None => Part {
                whole: read_whole(&src, block, &slots, label)?,
                stream: None,
                row: Vec::new(),
                slots,
            },
        };
        parts.push(part);
    }
    let rows = NpyRows {
        ints: vec![None; selection.len().max(1)],
        parts,
        samples,
        row: 0,
        label: label.to_string(),
    };
    Ok(Table::new(label.to_string(), layout, Box::new(rows)))
}

/// Open a `.npy` file as a table.
pub(crate) fn open(path: &Path, options: &ReadOptions) -> Result<Table<'static>> {
    open_npy(
        Src::Path(path.to_path_buf()),
        &path.display().to_string(),
        options,
    )
}

fn npy_error(label: &str, e: std::io::Error) -> Error {
    parse_err(
        label,
        None,
        None,
        format!("not a NumPy .npy array that can be read ({e})"),
    )
}

fn open_npy(src: Src, label: &str, options: &ReadOptions) -> Result<Table<'static>> {
    let f = src
        .open()
        .map_err(|e| Error::io(Path::new(label), e, "cannot open the recording"))?;
    let (header, start) = header_of(BufReader::new(f)).map_err(|e| npy_error(label, e))?;
    let stem = Path::new(label)
        .file_stem()
        .map_or("x".to_string(), |s| s.to_string_lossy().to_string());
    let block = block_of(&stem, &header, start, Entry::Plain).map_err(|why| {
        parse_err(
            label,
            None,
            None,
            format!(
                "the array (shape {:?}) cannot be read as a recording: {why}",
                header.shape()
            ),
        )
    })?;
    let listing = vec![format!("{} {:?}", block.name, block.shape)];
    table(src, label, vec![block], listing, FileFormat::Npy, options)
}

/// Open an `.npz` archive as a table.
pub(crate) fn open_npz(path: &Path, options: &ReadOptions) -> Result<Table<'static>> {
    open_archive(
        Src::Path(path.to_path_buf()),
        &path.display().to_string(),
        options,
    )
}

fn open_archive(src: Src, label: &str, options: &ReadOptions) -> Result<Table<'static>> {
    let f = src
        .open()
        .map_err(|e| Error::io(Path::new(label), e, "cannot open the recording"))?;
    let zerr = |e: zip::result::ZipError| {
        parse_err(
            label,
            None,
            None,
            format!("not a NumPy .npz archive that can be read ({e})"),
        )
    };
    let mut archive = zip::ZipArchive::new(f).map_err(zerr)?;
    let mut blocks = Vec::new();
    let mut listing = Vec::new();
    for i in 0..archive.len().min(4096) {
        let (name, entry) = {
            let e = archive.by_index_raw(i).map_err(zerr)?;
            let name = e.name().map_err(zerr)?.to_string();
            let Some(start) = e.data_start() else {
                continue;
            };
            let size = e.compressed_size();
            let entry = match e.compression() {
                zip::CompressionMethod::Stored => Entry::Stored { start, size },
                zip::CompressionMethod::Deflated => Entry::Deflated { start, size },
                other => {
                    listing.push(format!("{name} (compressed by {other}, not read)"));
                    continue;
                }
            };
            (name, entry)
        };
        let Some(array) = name.strip_suffix(".npy") else {
            continue;
        };
        let probe = Block {
            name: array.to_string(),
            shape: Vec::new(),
            samples: 0,
            columns: Vec::new(),
            row_bytes: Some(0),
            strides: (1, 1),
            item: 0,
            data_start: 0,
            entry,
        };
        let header = data_stream(&src, &probe).and_then(header_of);
        match header {
            Ok((h, start)) => match block_of(array, &h, start, entry) {
                Ok(b) => {
                    listing.push(format!("{} {:?}", b.name, b.shape));
                    blocks.push(b);
                }
                Err(why) => listing.push(format!("{array} {:?} (not read: {why})", h.shape())),
            },
            Err(e) => listing.push(format!("{array} (not an array: {e})")),
        }
    }
    table(src, label, blocks, listing, FileFormat::Npz, options)
}

/// A table of `.npy` or `.npz` bytes in memory (the fuzz harness, the tests).
pub(crate) fn table_of_bytes(
    bytes: &[u8],
    label: &str,
    npz: bool,
    options: &ReadOptions,
) -> Result<Table<'static>> {
    let src = Src::Bytes(Arc::from(bytes));
    if npz {
        open_archive(src, label, options)
    } else {
        open_npy(src, label, options)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An NPY v1 stream with this header text.
    fn npy_with_header(text: &str) -> Vec<u8> {
        let mut v = b"\x93NUMPY\x01\x00".to_vec();
        v.extend_from_slice(&(text.len() as u16).to_le_bytes());
        v.extend_from_slice(text.as_bytes());
        v
    }

    #[test]
    fn headers_nested_too_deep_are_refused_before_they_are_parsed() {
        let deep = format!(
            "{{'descr': {}'<f8'{}, 'fortran_order': False, 'shape': (1,), }}\n",
            "[".repeat(40),
            "]".repeat(40)
        );
        let Err(e) = header_of(std::io::Cursor::new(npy_with_header(&deep))) else {
            panic!("a header nested 40 deep was accepted");
        };
        let e = e.to_string();
        assert!(e.contains("nests brackets deeper than 8 levels"), "{e}");
        // numpy's own header of a structured array passes the check and parses.
        let ok = "{'descr': [('t', '<f8'), ('acc', '<f8', (3,))], 'fortran_order': False, 'shape': (2,), }\n";
        let mut bytes = npy_with_header(ok);
        bytes.extend_from_slice(&[0u8; 64]);
        let Ok((header, start)) = header_of(std::io::Cursor::new(bytes)) else {
            panic!("numpy's structured header was refused");
        };
        assert_eq!(header.shape(), &[2]);
        assert_eq!(start as usize, 10 + ok.len());
        assert_eq!(header_shape_problem(ok.as_bytes()), None);
        // Two records nested in a record, with a sub-array: eight levels, the most accepted.
        let nested = "{'descr': [('imu', [('acc', [('xyz', '<f8', (3,))])])], 'fortran_order': False, 'shape': (1,), }\n";
        let mut bytes = npy_with_header(nested);
        bytes.extend_from_slice(&[0u8; 64]);
        let Ok((header, _)) = header_of(std::io::Cursor::new(bytes)) else {
            panic!("a header nested eight deep was refused");
        };
        assert_eq!(header.shape(), &[1]);
        // Brackets inside quoted names are text.
        assert_eq!(
            header_shape_problem(b"{'descr': [('a(]', '<M8[ns]')]}"),
            None
        );
    }

    /// The two inputs fuzzing found slow (10-14 s each in the npy target): headers cut short
    /// 16 brackets deep, on which the crate's backtracking parser retried every level. They
    /// are refused by their depth, with a clear error, before the crate parses them; so is a
    /// header as deep that closes, and a shallow one cut short is refused as such.
    #[test]
    fn the_slow_fuzz_findings_are_refused_before_they_are_parsed() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/fuzz/seeds/npy");
        for name in ["regress-slow-header-1", "regress-slow-header-2"] {
            let bytes = std::fs::read(format!("{dir}/{name}")).expect("the seed is committed");
            // (The fuzz target's first byte picks the options; the file starts after it.)
            let Err(e) = header_of(std::io::Cursor::new(&bytes[1..])) else {
                panic!("{name}: accepted");
            };
            let e = e.to_string();
            assert_eq!(
                e, "its header nests brackets deeper than 8 levels (numpy writes at most a few)",
                "{name}"
            );
            let err = table_of_bytes(&bytes[1..], "finding.npy", false, &ReadOptions::default())
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(
                err.contains("finding.npy") && err.contains("deeper than 8 levels"),
                "{err}"
            );
        }
        let closed = format!(
            "{{'descr': {}'<f8', ('x', 1){}, 'fortran_order': False, 'shape': (1,), }}\n",
            "[('a', ".repeat(8),
            ")]".repeat(8)
        );
        // Each header refused with its reason.
        let refusal = |text: &str| {
            header_of(std::io::Cursor::new(npy_with_header(text)))
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        };
        assert!(refusal(&closed).contains("deeper than 8 levels"));
        for (text, why) in [
            (
                "{'descr': [('t', '<f8'), ('a', '<f8', (3",
                "its header leaves 4 bracket(s) open (a header cut short?)",
            ),
            (
                "{'descr': '<f8, 'shape': (1,)}",
                "its header has a quoted string that does not end",
            ),
            (
                "{'descr': ['<f8'), 'shape': (1,)}",
                "its header closes a `)` that is not open",
            ),
        ] {
            assert_eq!(refusal(text), why, "{text}");
        }
    }
}
