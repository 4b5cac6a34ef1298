//! The ROS 2 bag reader (feature `mcap`; docs/method.md 8.1): MCAP files (rosbag2's default
//! storage, `ros2 bag record -s mcap`) with `sensor_msgs/msg/Imu` messages, read by the `mcap`
//! crate (chunks compressed with zstd or lz4 included) and decoded from CDR by the `cdr` crate.
//!
//! * The topic is [`crate::recording::ReadOptions::topic`] (`/imu/data`, the leading `/` may be
//!   left out); without it, the only `sensor_msgs/msg/Imu` topic of the file, and with several
//!   (or none) the error lists them, with their message counts.
//! * The table's columns: `time` (the header stamp, or the log time when the stamp is zero, in
//!   ns), `header.stamp`, `log_time`, `linear_acceleration.x` .. `.z` (the accelerometer, m/s² as
//!   sensor_msgs/Imu defines), `angular_velocity.x` .. `.z` (the gyro, rad/s), `orientation.x` ..
//!   `.w`. The axes are the message's frame (`header.frame_id`, ROS: x forward, y left, z up).
//!
//! Messages are streamed: memory does not grow with the bag.
//!
//! Entry points: `open` (crate-internal: the sources call it).

use crate::error::{Error, Result};
use crate::io::columns::quote;
use crate::recording::common::parse_err;
use crate::recording::table::{
    Defaults, FileFormat, Layout, ReadOptions, Rows, Table, TimeUnit, resolve,
};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::io::{BufReader, Read, Seek};
use std::path::Path;

/// The ROS 2 message type read.
pub const IMU_SCHEMA: &str = "sensor_msgs/msg/Imu";

/// The largest record accepted (bytes): a damaged length is not an allocation of memory.
const RECORD_LIMIT: usize = 256 << 20;

#[derive(Debug, Deserialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}

#[derive(Debug, Deserialize)]
struct Header {
    stamp: Time,
    #[allow(dead_code)]
    frame_id: String,
}

#[derive(Debug, Deserialize)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Debug, Deserialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

/// `sensor_msgs/msg/Imu`, as CDR lays it out.
#[derive(Debug, Deserialize)]
struct Imu {
    header: Header,
    orientation: Quaternion,
    #[allow(dead_code)]
    orientation_covariance: [f64; 9],
    angular_velocity: Vector3,
    #[allow(dead_code)]
    angular_velocity_covariance: [f64; 9],
    linear_acceleration: Vector3,
    #[allow(dead_code)]
    linear_acceleration_covariance: [f64; 9],
}

/// The table's column names, in order.
const COLUMNS: [&str; 13] = [
    "time",
    "header.stamp",
    "log_time",
    "linear_acceleration.x",
    "linear_acceleration.y",
    "linear_acceleration.z",
    "angular_velocity.x",
    "angular_velocity.y",
    "angular_velocity.z",
    "orientation.x",
    "orientation.y",
    "orientation.z",
    "orientation.w",
];

/// Decode one CDR `sensor_msgs/msg/Imu` (its `frame_id` length checked against the message
/// first, so that a damaged length is not an allocation).
fn decode(data: &[u8]) -> std::result::Result<Imu, String> {
    if data.len() < 16 {
        return Err(format!(
            "{} bytes, too short for a sensor_msgs/msg/Imu",
            data.len()
        ));
    }
    let big = match data[1] {
        0 | 2 => true,
        1 | 3 => false,
        other => return Err(format!("unknown CDR encapsulation {other}")),
    };
    let b: [u8; 4] = data[12..16].try_into().expect("4 bytes");
    let len = if big {
        u32::from_be_bytes(b)
    } else {
        u32::from_le_bytes(b)
    } as usize;
    if len > data.len() - 16 {
        return Err(format!(
            "its frame_id claims {len} bytes of a {}-byte message",
            data.len()
        ));
    }
    cdr::deserialize_from::<_, Imu, _>(data, cdr::Bounded(data.len() as u64))
        .map_err(|e| e.to_string())
}

/// The values of a decoded message in [`COLUMNS`] order (times in ns).
fn values(m: &Imu, log_time: u64) -> [f64; 13] {
    let stamp = m.header.stamp.sec as i64 * 1_000_000_000 + m.header.stamp.nanosec as i64;
    let time = if stamp == 0 { log_time as i64 } else { stamp };
    [
        time as f64,
        stamp as f64,
        log_time as f64,
        m.linear_acceleration.x,
        m.linear_acceleration.y,
        m.linear_acceleration.z,
        m.angular_velocity.x,
        m.angular_velocity.y,
        m.angular_velocity.z,
        m.orientation.x,
        m.orientation.y,
        m.orientation.z,
        m.orientation.w,
    ]
}

/// A topic of the file: its name, schema, encoding and message count (when the summary says).
struct Topic {
    id: u16,
    name: String,
    schema: String,
    encoding: String,
    count: Option<u64>,
}

impl Topic {
    fn is_imu(&self) -> bool {
        self.schema == IMU_SCHEMA && self.encoding == "cdr"
    }

    fn describe(&self) -> String {
        format!(
            "{} ({}{})",
            self.name,
            if self.schema.is_empty() {
                "no schema"
            } else {
                &self.schema
            },
            self.count
                .map_or(String::new(), |c| format!(", {c} messages"))
        )
    }
}

fn options() -> mcap::sans_io::LinearReaderOptions {
    mcap::sans_io::LinearReaderOptions::default().with_record_length_limit(RECORD_LIMIT)
}

/// The topics, from the summary section when the file has one, else from a pass over it.
fn topics<R: Read + Seek>(mut file: R, label: &str) -> Result<Vec<Topic>> {
    let mut reader = mcap::sans_io::SummaryReader::new();
    let mut failed = false;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(mcap::sans_io::SummaryReadEvent::ReadRequest(need)) => {
                match file.read(reader.insert(need)) {
                    Ok(n) => reader.notify_read(n),
                    Err(_) => {
                        failed = true;
                        break;
                    }
                }
            }
            Ok(mcap::sans_io::SummaryReadEvent::SeekRequest(to)) => match file.seek(to) {
                Ok(p) => reader.notify_seeked(p),
                Err(_) => {
                    failed = true;
                    break;
                }
            },
            Err(_) => {
                failed = true;
                break;
            }
        }
    }
    let summary = if failed { None } else { reader.finish() };
    if let Some(s) = summary.filter(|s| !s.channels.is_empty()) {
        let counts = s
            .stats
            .as_ref()
            .map(|st| st.channel_message_counts.clone())
            .unwrap_or_default();
        let mut out: Vec<Topic> = s
            .channels
            .values()
            .map(|c| Topic {
                id: c.id,
                name: c.topic.clone(),
                schema: c.schema.as_ref().map_or(String::new(), |s| s.name.clone()),
                encoding: c.message_encoding.clone(),
                count: counts.get(&c.id).copied(),
            })
            .collect();
        out.sort_by_key(|t| t.id);
        return Ok(out);
    }
    // No summary (a bag cut short): the channels as the messages show them.
    file.seek(std::io::SeekFrom::Start(0))
        .map_err(|e| Error::io(Path::new(label), e, "cannot read the MCAP file"))?;
    let mut seen: BTreeMap<u16, Topic> = BTreeMap::new();
    for m in mcap::io::MessageReader::new_with_options(BufReader::new(file), options()) {
        let m = m.map_err(|e| mcap_error(label, e))?;
        let c = &m.channel;
        let topic = seen.entry(c.id).or_insert_with(|| Topic {
            id: c.id,
            name: c.topic.clone(),
            schema: c.schema.as_ref().map_or(String::new(), |s| s.name.clone()),
            encoding: c.message_encoding.clone(),
            count: Some(0),
        });
        if let Some(n) = topic.count.as_mut() {
            *n += 1;
        }
    }
    Ok(seen.into_values().collect())
}

fn mcap_error(label: &str, e: mcap::McapError) -> Error {
    match e {
        mcap::McapError::Io(e) => Error::io(Path::new(label), e, "cannot read the MCAP file"),
        other => parse_err(
            label,
            None,
            None,
            format!("not an MCAP file that can be read ({other})"),
        ),
    }
}

/// The rows of an MCAP table: the chosen topic's messages.
struct McapRows<R: Read> {
    messages: mcap::io::MessageReader<R>,
    channel: u16,
    selection: Vec<usize>,
    ints: Vec<Option<i64>>,
    label: String,
    count: usize,
}

impl<R: Read> Rows for McapRows<R> {
    fn next_row(&mut self, out: &mut [f64]) -> Result<bool> {
        for m in self.messages.by_ref() {
            let m = m.map_err(|e| mcap_error(&self.label, e))?;
            if m.channel.id != self.channel {
                continue;
            }
            self.count += 1;
            let imu = decode(&m.data).map_err(|why| {
                parse_err(
                    &self.label,
                    None,
                    None,
                    format!(
                        "message {} of `{}` is not a CDR sensor_msgs/msg/Imu: {why}",
                        self.count,
                        quote(&m.channel.topic)
                    ),
                )
            })?;
            let v = values(&imu, m.log_time);
            for (k, &c) in self.selection.iter().enumerate() {
                out[k] = v[c];
                self.ints[k] = (c < 3).then_some(v[c] as i64);
                if !v[c].is_finite() {
                    return Err(Error::NonFinite {
                        what: format!(
                            "`{}` of message {} on `{}`",
                            COLUMNS[c],
                            self.count,
                            quote(&m.channel.topic)
                        ),
                        value: v[c],
                    });
                }
            }
            if self.selection.iter().any(|&c| c < 3) {
                // The exact nanoseconds of the time columns.
                let stamp =
                    imu.header.stamp.sec as i64 * 1_000_000_000 + imu.header.stamp.nanosec as i64;
                let exact = [
                    if stamp == 0 { m.log_time as i64 } else { stamp },
                    stamp,
                    m.log_time as i64,
                ];
                for (k, &c) in self.selection.iter().enumerate() {
                    if c < 3 {
                        self.ints[k] = Some(exact[c]);
                    }
                }
            }
            return Ok(true);
        }
        Ok(false)
    }

    fn exact(&self, k: usize) -> Option<i64> {
        self.ints.get(k).copied().flatten()
    }

    fn place(&self) -> Option<usize> {
        None
    }
}

/// Open an MCAP file as a table.
pub(crate) fn open(path: &Path, options: &ReadOptions) -> Result<Table<'static>> {
    let label = path.display().to_string();
    let open =
        || std::fs::File::open(path).map_err(|e| Error::io(path, e, "cannot open the recording"));
    let list = topics(open()?, &label)?;
    let messages = mcap::io::MessageReader::new_with_options(
        BufReader::with_capacity(1 << 20, open()?),
        self::options(),
    );
    table(messages, list, &label, options)
}

/// A table of MCAP bytes in memory (the tests and the fuzz harness).
pub(crate) fn table_of_bytes(
    bytes: &[u8],
    label: &str,
    options: &ReadOptions,
) -> Result<Table<'static>> {
    let list = topics(std::io::Cursor::new(bytes), label)?;
    let messages = mcap::io::MessageReader::new_with_options(
        std::io::Cursor::new(bytes.to_vec()),
        self::options(),
    );
    table(messages, list, label, options)
}

fn table<R: Read + 'static>(
    messages: mcap::io::MessageReader<R>,
    list: Vec<Topic>,
    label: &str,
    options: &ReadOptions,
) -> Result<Table<'static>> {
    let shown = |ts: &[&Topic]| {
        if ts.is_empty() {
            "none".to_string()
        } else {
            ts.iter()
                .map(|t| t.describe())
                .collect::<Vec<_>>()
                .join("; ")
        }
    };
    let all: Vec<&Topic> = list.iter().collect();
    let imus: Vec<&Topic> = list.iter().filter(|t| t.is_imu()).collect();
    let mut notes = Vec::new();
    let chosen: &Topic = match &options.topic {
        Some(name) => {
            let want = name.trim_start_matches('/');
            let Some(t) = list.iter().find(|t| t.name.trim_start_matches('/') == want) else {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "the bag has no topic `{}`; its topics are: {}",
                        quote(name),
                        shown(&all)
                    ),
                ));
            };
            if !t.is_imu() {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "the topic `{}` carries {} ({} encoded), not {IMU_SCHEMA} in CDR; the IMU topics are: {}",
                        quote(&t.name),
                        if t.schema.is_empty() {
                            "no schema"
                        } else {
                            &t.schema
                        },
                        t.encoding,
                        shown(&imus)
                    ),
                ));
            }
            t
        }
        None => match imus.as_slice() {
            [one] => {
                notes.push(format!(
                    "the topic `{}` taken: the bag's only {IMU_SCHEMA} topic",
                    quote(&one.name)
                ));
                one
            }
            [] => {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "the bag has no {IMU_SCHEMA} topic in CDR; its topics are: {}",
                        shown(&all)
                    ),
                ));
            }
            several => {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "the bag has {} {IMU_SCHEMA} topics; choose one with --topic NAME (Python: topic=): {}",
                        several.len(),
                        shown(several)
                    ),
                ));
            }
        },
    };
    let mut layout = Layout::new(FileFormat::Mcap);
    layout.width = COLUMNS.len();
    layout.header = Some(COLUMNS.iter().map(|c| c.to_string()).collect());
    layout.table = Some(chosen.name.clone());
    layout.tables = list.iter().map(|t| t.describe()).collect();
    layout.notes = notes;
    let defaults = Defaults {
        time: Some(("time".into(), TimeUnit::Ns)),
        accel: Some((
            [
                "linear_acceleration.x",
                "linear_acceleration.y",
                "linear_acceleration.z",
            ]
            .map(String::from),
            "m/s²".into(),
        )),
        gyro: Some((
            [
                "angular_velocity.x",
                "angular_velocity.y",
                "angular_velocity.z",
            ]
            .map(String::from),
            "rad/s".into(),
        )),
        ..Defaults::default()
    };
    resolve(label, &mut layout, options, &defaults)?;
    let selection = layout.selection();
    let rows = McapRows {
        messages,
        channel: chosen.id,
        ints: vec![None; selection.len().max(1)],
        selection,
        label: label.to_string(),
        count: 0,
    };
    Ok(Table::new(label.to_string(), layout, Box::new(rows)))
}
