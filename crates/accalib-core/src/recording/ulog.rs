//! The PX4 ULog reader (feature `ulog`; docs/method.md 8.1): flight-controller logs (`.ulg`) read by
//! PX4's own `px4-ulog` parser, one logged message (a uORB topic and its instance) as the table.
//!
//! * `sensor_accel` (the driver's readings, before PX4's calibration: what accalib should
//!   calibrate), `sensor_gyro` and `sensor_combined` (both triads in one message, after PX4's
//!   calibration) have their columns known: the accelerometer in m/s², the gyro in rad/s, the
//!   time `timestamp_sample` or `timestamp` in µs since boot, axes in the board frame (FRD).
//! * [`crate::recording::ReadOptions::topic`] picks the message (`sensor_accel`,
//!   `sensor_combined`, `sensor_accel.1` for the second instance); without it, `sensor_accel`
//!   when it is logged and no gyro is asked for, else `sensor_combined`; every logged message is
//!   listed in the layout. Any other message can be read by naming its fields.
//!
//! The log is streamed (a thread decodes it ahead of the reader, in batches): memory does not
//! grow with the log. A log cut short (power lost) ends at its last whole message.
//!
//! Entry points: `open` (crate-internal: the sources call it).

use crate::error::{Error, Result};
use crate::io::columns::{normalise_name, quote};
use crate::recording::common::parse_err;
use crate::recording::table::{
    Defaults, FileFormat, Layout, ReadOptions, Rows, Table, TimeUnit, resolve,
};
use px4_ulog::stream_parser::LogParser;
use px4_ulog::stream_parser::model::{FlattenedFieldType, FlattenedFormat};
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, sync_channel};

/// Rows per batch handed from the decoding thread.
const BATCH: usize = 4096;

/// The decoding thread's stack (the format definitions are flattened recursively).
const STACK: usize = 256 << 20;

/// Where the log's bytes come from.
#[derive(Clone)]
enum Src {
    Path(PathBuf),
    Bytes(std::sync::Arc<[u8]>),
}

impl Src {
    fn open(&self) -> std::io::Result<Box<dyn Read + Send>> {
        match self {
            Src::Path(p) => Ok(Box::new(BufReader::with_capacity(
                1 << 20,
                std::fs::File::open(p)?,
            ))),
            Src::Bytes(b) => Ok(Box::new(std::io::Cursor::new(Shared(b.clone())))),
        }
    }
}

struct Shared(std::sync::Arc<[u8]>);

impl AsRef<[u8]> for Shared {
    fn as_ref(&self) -> &[u8] {
        &self.0
    }
}

/// One record of the log: its type and payload.
struct Record {
    kind: u8,
    payload: Vec<u8>,
    bytes: Vec<u8>,
}

/// Why reading stopped.
enum Stop {
    /// The input ended (on a record boundary, or within a record: a log cut short).
    End,
    /// The input failed.
    Io(std::io::Error),
}

/// Read the 16-byte header.
fn header(r: &mut impl Read, label: &str) -> Result<[u8; 16]> {
    let mut h = [0u8; 16];
    r.read_exact(&mut h).map_err(|_| {
        parse_err(
            label,
            None,
            None,
            "not a PX4 ULog log: shorter than its 16-byte header".into(),
        )
    })?;
    if &h[..7] != b"ULog\x01\x12\x35" {
        return Err(parse_err(
            label,
            None,
            None,
            "not a PX4 ULog log: its first bytes are not `ULog` and the format's magic".into(),
        ));
    }
    Ok(h)
}

/// The next record, checked so that the parser's own indexing cannot fail on it.
fn next_record(r: &mut impl Read, rec: &mut Record) -> std::result::Result<(), Stop> {
    let mut head = [0u8; 3];
    if let Err(e) = r.read_exact(&mut head) {
        return Err(if e.kind() == std::io::ErrorKind::UnexpectedEof {
            Stop::End
        } else {
            Stop::Io(e)
        });
    }
    let size = u16::from_le_bytes([head[0], head[1]]) as usize;
    rec.kind = head[2];
    rec.payload.resize(size, 0);
    if let Err(e) = r.read_exact(&mut rec.payload) {
        return Err(if e.kind() == std::io::ErrorKind::UnexpectedEof {
            Stop::End
        } else {
            Stop::Io(e)
        });
    }
    rec.bytes.clear();
    rec.bytes.extend_from_slice(&head);
    rec.bytes.extend_from_slice(&rec.payload);
    Ok(())
}

/// Whether a record is well formed enough for the parser (which indexes some payloads without
/// checking their length).
/// Every record of a log from where `r` stands, read whole and checked sound ([`sound`]),
/// handed to `f` with its number (from 1) until `f` says to stop (`Ok(false)`) or the log ends
/// (a record cut short ends it, as a power loss leaves a log).
fn each_record(
    r: &mut impl Read,
    label: &str,
    mut f: impl FnMut(&Record, usize) -> Result<bool>,
) -> Result<()> {
    let mut rec = Record {
        kind: 0,
        payload: Vec::new(),
        bytes: Vec::new(),
    };
    let mut at = 0usize;
    loop {
        at += 1;
        match next_record(r, &mut rec) {
            Ok(()) => {}
            Err(Stop::End) => return Ok(()),
            Err(Stop::Io(e)) => {
                return Err(Error::io(Path::new(label), e, "cannot read the log"));
            }
        }
        if !sound(&rec) {
            return Err(ulog_error(
                label,
                at,
                format!(
                    "a `{}` record of {} bytes is too short",
                    rec.kind as char,
                    rec.payload.len()
                ),
            ));
        }
        if !f(&rec, at)? {
            return Ok(());
        }
    }
}

fn sound(rec: &Record) -> bool {
    let p = &rec.payload;
    match rec.kind {
        b'A' => p.len() >= 3,
        b'P' => !p.is_empty() && (p[0] as usize) < p.len(),
        _ => true,
    }
}

fn ulog_error(label: &str, at: usize, what: impl std::fmt::Display) -> Error {
    parse_err(
        label,
        None,
        None,
        format!("not a PX4 ULog log that can be read (record {at}: {what})"),
    )
}

/// A subscription: the message's name, its instance and its msg_id.
#[derive(Debug, Clone)]
struct Subscription {
    name: String,
    instance: u8,
    id: u16,
}

/// What the definitions say: the logged messages with their formats, and the info messages.
struct Definitions {
    subscriptions: Vec<(Subscription, FlattenedFormat)>,
    info: Vec<(String, String)>,
}

/// Read the log up to its first data record: the subscriptions and their flattened formats.
fn definitions(mut r: impl Read, label: &str) -> Result<Definitions> {
    let h = header(&mut r, label)?;
    let mut info: Vec<(String, String)> = Vec::new();
    let mut on_info = |m: &px4_ulog::stream_parser::model::InfoMessage| {
        if m.type_str.starts_with("char[") && info.len() < 16 {
            let v = String::from_utf8_lossy(m.value)
                .trim_end_matches('\0')
                .to_string();
            info.push((m.key.to_string(), v));
        }
    };
    let mut subs: Vec<Subscription> = Vec::new();
    let data = {
        let mut parser = LogParser::default();
        parser.set_info_message_callback(&mut on_info);
        parser
            .consume_bytes(&h)
            .map_err(|e| ulog_error(label, 0, e))?;
        each_record(&mut r, label, |rec, at| {
            if rec.kind == b'D' {
                return Ok(false);
            }
            if rec.kind == b'A' {
                subs.push(Subscription {
                    instance: rec.payload[0],
                    id: u16::from_le_bytes([rec.payload[1], rec.payload[2]]),
                    name: String::from_utf8_lossy(&rec.payload[3..]).to_string(),
                });
            }
            parser
                .consume_bytes(&rec.bytes)
                .map_err(|e| ulog_error(label, at, e.description))?;
            Ok(true)
        })?;
        parser.get_final_data_format()
    };
    let mut data = data;
    let mut subscriptions = Vec::new();
    for s in subs {
        if let Some((f, _, _)) = data.get_message_description(s.id) {
            subscriptions.push((s, f.clone()));
        }
    }
    Ok(Definitions {
        subscriptions,
        info,
    })
}

/// The width of a field type, for numbers (chars are not).
fn numeric(t: &FlattenedFieldType) -> Option<usize> {
    use FlattenedFieldType as T;
    Some(match t {
        T::Int8 | T::UInt8 | T::Bool => 1,
        T::Int16 | T::UInt16 => 2,
        T::Int32 | T::UInt32 | T::Float => 4,
        T::Int64 | T::UInt64 | T::Double => 8,
        T::Char => return None,
    })
}

/// A field's value from the message bytes (which start with the msg_id), and the whole number
/// it is for 64-bit integers.
fn value(t: &FlattenedFieldType, b: &[u8]) -> (f64, Option<i64>) {
    use FlattenedFieldType as T;
    macro_rules! le {
        ($ty:ty) => {
            <$ty>::from_le_bytes(
                b[..std::mem::size_of::<$ty>()]
                    .try_into()
                    .expect("the field's width"),
            )
        };
    }
    match t {
        T::Int8 => (b[0] as i8 as f64, None),
        T::UInt8 | T::Bool => (b[0] as f64, None),
        T::Int16 => (le!(i16) as f64, None),
        T::UInt16 => (le!(u16) as f64, None),
        T::Int32 => (le!(i32) as f64, None),
        T::UInt32 => (le!(u32) as f64, None),
        T::Float => (le!(f32) as f64, None),
        T::Int64 => {
            let v = le!(i64);
            (v as f64, Some(v))
        }
        T::UInt64 => {
            let v = le!(u64);
            (v as f64, i64::try_from(v).ok())
        }
        T::Double => (le!(f64), None),
        T::Char => (f64::NAN, None),
    }
}

/// A batch of decoded rows (slot values, exact integers), or why decoding stopped.
type Batch = Result<(Vec<f64>, Vec<Option<i64>>)>;

/// Decode the chosen message's selected fields on a thread, in batches.
fn spawn(
    src: Src,
    label: String,
    name: String,
    instance: u8,
    fields: Vec<(usize, FlattenedFieldType)>,
) -> Result<(Receiver<Batch>, std::thread::JoinHandle<()>)> {
    let (tx, rx) = sync_channel::<Batch>(4);
    let slots = fields.len();
    let handle = std::thread::Builder::new()
        .name("ulog".into())
        .stack_size(STACK)
        .spawn(move || {
            let run = || -> Result<()> {
                let mut r = src
                    .open()
                    .map_err(|e| Error::io(Path::new(&label), e, "cannot open the recording"))?;
                let h = header(&mut r, &label)?;
                let mut values = Vec::with_capacity(BATCH * slots);
                let mut ints = Vec::with_capacity(BATCH * slots);
                let stopped = std::cell::Cell::new(false);
                let mut on_data = |m: &px4_ulog::stream_parser::DataMessage| {
                    if stopped.get()
                        || m.multi_id.value() != instance
                        || m.flattened_format.message_name() != name
                    {
                        return;
                    }
                    for (offset, t) in &fields {
                        let (v, i) = value(t, &m.data[*offset..]);
                        values.push(v);
                        ints.push(i);
                    }
                    if values.len() >= BATCH * slots {
                        let batch = (std::mem::take(&mut values), std::mem::take(&mut ints));
                        if tx.send(Ok(batch)).is_err() {
                            stopped.set(true);
                        }
                    }
                };
                let mut parser = LogParser::default();
                parser.set_data_message_callback(&mut on_data);
                parser
                    .consume_bytes(&h)
                    .map_err(|e| ulog_error(&label, 0, e))?;
                each_record(&mut r, &label, |rec, at| {
                    parser
                        .consume_bytes(&rec.bytes)
                        .map_err(|e| ulog_error(&label, at, e.description))?;
                    Ok(!stopped.get())
                })?;
                drop(parser);
                if !stopped.get() && !values.is_empty() {
                    let _ = tx.send(Ok((values, ints)));
                }
                Ok(())
            };
            if let Err(e) = run() {
                let _ = tx.send(Err(e));
            }
        })
        .map_err(|e| {
            Error::io(
                Path::new("ulog"),
                e,
                "cannot start the ULog decoding thread",
            )
        })?;
    Ok((rx, handle))
}

/// What the decoding thread needs: the log, the fields (offset, type) and the instance.
type Pending = (Src, Vec<(usize, FlattenedFieldType)>, u8);

/// The rows of a ULog table, from the decoding thread.
struct UlogRows {
    /// The decoding thread's input until the first row is asked for (an inspection of the
    /// layout starts no thread).
    pending: Option<Pending>,
    rx: Option<Receiver<Batch>>,
    thread: Option<std::thread::JoinHandle<()>>,
    values: Vec<f64>,
    ints: Vec<Option<i64>>,
    at: usize,
    slots: usize,
    row: Vec<Option<i64>>,
    label: String,
    name: String,
    count: usize,
}

impl Drop for UlogRows {
    /// The decoding thread stops at its next batch once the receiver is gone; it is waited for,
    /// so that no thread outlives the table.
    fn drop(&mut self) {
        drop(self.rx.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Rows for UlogRows {
    fn next_row(&mut self, out: &mut [f64]) -> Result<bool> {
        if let Some((src, fields, instance)) = self.pending.take() {
            let (rx, thread) = spawn(src, self.label.clone(), self.name.clone(), instance, fields)?;
            self.rx = Some(rx);
            self.thread = Some(thread);
        }
        let Some(rx) = self.rx.as_ref() else {
            return Ok(false);
        };
        if self.at >= self.values.len() {
            match rx.recv() {
                Ok(Ok((v, i))) => {
                    self.values = v;
                    self.ints = i;
                    self.at = 0;
                }
                Ok(Err(e)) => return Err(e),
                Err(_) => {
                    // The thread is done: at the end of the log, or it failed.
                    if let Some(t) = self.thread.take()
                        && t.join().is_err()
                    {
                        return Err(ulog_error(
                            &self.label,
                            self.count,
                            "the parser failed on it",
                        ));
                    }
                    return Ok(false);
                }
            }
            if self.values.is_empty() {
                return Ok(false);
            }
        }
        self.count += 1;
        for k in 0..self.slots {
            let v = self.values[self.at + k];
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: format!(
                        "value {k} of message {} of `{}` in {}",
                        self.count,
                        quote(&self.name),
                        self.label
                    ),
                    value: v,
                });
            }
            out[k] = v;
            self.row[k] = self.ints[self.at + k];
        }
        self.at += self.slots;
        Ok(true)
    }

    fn exact(&self, k: usize) -> Option<i64> {
        self.row.get(k).copied().flatten()
    }

    fn place(&self) -> Option<usize> {
        None
    }
}

/// The known messages: (name, time column, accelerometer, gyro).
fn defaults_of(name: &str, fields: &[String]) -> Defaults {
    let has = |n: &str| fields.iter().any(|f| f == n);
    let triple = |a: &str, b: &str, c: &str| [a, b, c].map(String::from);
    let time = if has("timestamp_sample") {
        "timestamp_sample"
    } else {
        "timestamp"
    };
    let mut d = Defaults {
        time: has(time).then(|| (time.to_string(), TimeUnit::Us)),
        ..Defaults::default()
    };
    match name {
        "sensor_combined" => {
            d.accel = Some((
                triple(
                    "accelerometer_m_s2[0]",
                    "accelerometer_m_s2[1]",
                    "accelerometer_m_s2[2]",
                ),
                "m/s²".into(),
            ));
            d.gyro = Some((
                triple("gyro_rad[0]", "gyro_rad[1]", "gyro_rad[2]"),
                "rad/s".into(),
            ));
            d.time = has("timestamp").then(|| ("timestamp".to_string(), TimeUnit::Us));
        }
        "sensor_accel" | "vehicle_acceleration" => {
            d.accel = Some((triple("x", "y", "z"), "m/s²".into()));
        }
        "sensor_gyro" | "vehicle_angular_velocity" => {
            d.gyro = Some((triple("x", "y", "z"), "rad/s".into()));
        }
        _ => {}
    }
    d
}

/// Open a ULog log as a table.
pub(crate) fn open(path: &Path, options: &ReadOptions) -> Result<Table<'static>> {
    table(
        Src::Path(path.to_path_buf()),
        &path.display().to_string(),
        options,
    )
}

/// A table of ULog bytes in memory (the tests and the fuzz harness).
pub(crate) fn table_of_bytes(
    bytes: &[u8],
    label: &str,
    options: &ReadOptions,
) -> Result<Table<'static>> {
    table(Src::Bytes(std::sync::Arc::from(bytes)), label, options)
}

fn table(src: Src, label: &str, options: &ReadOptions) -> Result<Table<'static>> {
    let r = src
        .open()
        .map_err(|e| Error::io(Path::new(label), e, "cannot open the recording"))?;
    // The definitions run on a thread with a large stack too (formats nest).
    let label_owned = label.to_string();
    let defs = std::thread::Builder::new()
        .stack_size(STACK)
        .spawn(move || definitions(r, &label_owned))
        .map_err(|e| Error::io(Path::new(label), e, "cannot start the ULog decoding thread"))?
        .join()
        .map_err(|_| ulog_error(label, 0, "the parser failed"))??;
    let listing: Vec<String> = defs
        .subscriptions
        .iter()
        .map(|(s, f)| {
            format!(
                "{}{} ({} fields)",
                s.name,
                if s.instance > 0 {
                    format!(".{}", s.instance)
                } else {
                    String::new()
                },
                f.fields.len()
            )
        })
        .collect();
    let find = |name: &str, instance: u8| {
        defs.subscriptions
            .iter()
            .find(|(s, _)| s.name == name && s.instance == instance)
    };
    let mut notes = Vec::new();
    let wants_gyro = options.find_gyro || options.gyro_columns.is_some();
    let chosen = match &options.topic {
        Some(t) => {
            let (name, instance) = match t.rsplit_once(['.', ':']) {
                Some((n, i)) if i.parse::<u8>().is_ok() => (n, i.parse::<u8>().unwrap_or(0)),
                _ => (t.as_str(), 0),
            };
            find(name, instance).ok_or_else(|| {
                parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "the log has no message `{}`; it logs: {}",
                        quote(t),
                        listing.join(", ")
                    ),
                )
            })?
        }
        None => {
            let pick = if wants_gyro {
                find("sensor_combined", 0)
            } else {
                find("sensor_accel", 0).or_else(|| find("sensor_combined", 0))
            };
            let Some(p) = pick else {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "the log has no {} message; name the one to read with --topic NAME (Python: topic=); it logs: {}",
                        if wants_gyro {
                            "sensor_combined (the accelerometer and the gyro in one message)"
                        } else {
                            "sensor_accel or sensor_combined"
                        },
                        if listing.is_empty() {
                            "nothing".to_string()
                        } else {
                            listing.join(", ")
                        }
                    ),
                ));
            };
            notes.push(if p.0.name == "sensor_accel" {
                "the message `sensor_accel` taken: the driver's readings, before PX4's calibration (`--topic sensor_combined` for the calibrated ones)".to_string()
            } else if find("sensor_accel", 0).is_some() {
                "the message `sensor_combined` taken: both triads in one message, after PX4's own calibration (the result corrects PX4's); `sensor_accel` holds the driver's accelerometer readings".to_string()
            } else {
                "the message `sensor_combined` taken: its readings are after PX4's own calibration, so the result corrects PX4's (log `sensor_accel` for the driver's)".to_string()
            });
            p
        }
    };
    let (sub, format) = chosen;
    let fields: Vec<(String, usize, FlattenedFieldType)> = format
        .fields
        .iter()
        .filter(|f| numeric(&f.field_type).is_some())
        .map(|f| {
            (
                normalise_name(&f.flattened_field_name),
                f.offset as usize,
                f.field_type.clone(),
            )
        })
        .collect();
    let names: Vec<String> = fields.iter().map(|f| f.0.clone()).collect();
    let mut layout = Layout::new(FileFormat::Ulog);
    layout.width = fields.len();
    layout.header = Some(names.clone());
    layout.table = Some(format!(
        "{}{}",
        sub.name,
        if sub.instance > 0 {
            format!(".{}", sub.instance)
        } else {
            String::new()
        }
    ));
    layout.tables = listing;
    layout.metadata = defs.info;
    layout.notes = notes;
    let defaults = defaults_of(&sub.name, &names);
    if sub.name == "sensor_gyro" && options.triads.is_empty() {
        return Err(parse_err(
            label,
            None,
            None,
            "the message `sensor_gyro` has no accelerometer; read `sensor_combined` (both triads) with --topic sensor_combined".into(),
        ));
    }
    resolve(label, &mut layout, options, &defaults)?;
    let selection = layout.selection();
    let picked: Vec<(usize, FlattenedFieldType)> = selection
        .iter()
        .map(|&s| (fields[s].1, fields[s].2.clone()))
        .collect();
    // A field must lie inside the message (a damaged format could say otherwise).
    let size = format.size() as usize;
    if picked
        .iter()
        .any(|(o, t)| o + numeric(t).unwrap_or(0) > size)
    {
        return Err(ulog_error(label, 0, "a field lies outside its message"));
    }
    let slots = selection.len();
    let rows = UlogRows {
        pending: Some((src, picked, sub.instance)),
        rx: None,
        thread: None,
        values: Vec::new(),
        ints: Vec::new(),
        at: 0,
        slots,
        row: vec![None; slots.max(1)],
        label: label.to_string(),
        name: sub.name.clone(),
        count: 0,
    };
    Ok(Table::new(label.to_string(), layout, Box::new(rows)))
}
