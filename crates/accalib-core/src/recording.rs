//! Continuous recordings: streaming readers for a whole calibration session (issue 6), so a
//! log of any length is processed in bounded memory.
//!
//! * CSV with a header: a time column (`t`, `time`, `time_s`, `timestamp`, or named by the
//!   caller) and three accelerometer columns (`a1,a2,a3`, `ax,ay,az`, `acc_x,acc_y,acc_z`,
//!   `accel_x,accel_y,accel_z`, or named by the caller); other columns (gyros, temperature) are
//!   ignored. Without a time column the rate must be given.
//! * Raw little-endian binary: interleaved f32 or f64 frames of `channels` values, the three
//!   accelerometer channels starting at `first_accel`, at a stated rate.
//! * Arrays in memory (the Python surface).
//!
//! Entry points: [`RecordingSource`], [`for_each_sample`].

use crate::error::{Error, Result};
use std::io::{BufReader, Read};
use std::path::PathBuf;

/// The element type of a raw binary recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinaryType {
    /// Little-endian IEEE 754 single precision.
    F32,
    /// Little-endian IEEE 754 double precision.
    F64,
}

impl std::str::FromStr for BinaryType {
    type Err = Error;
    /// `f32` or `f64` (any case).
    fn from_str(s: &str) -> Result<BinaryType> {
        match s.trim().to_ascii_lowercase().as_str() {
            "f32" => Ok(BinaryType::F32),
            "f64" => Ok(BinaryType::F64),
            other => Err(Error::InvalidOption {
                option: "binary".into(),
                reason: format!(
                    "unknown binary type `{other}`; choose f32 (little-endian float32) or f64 (little-endian float64)"
                ),
            }),
        }
    }
}

impl BinaryType {
    /// The type a file's extension names: `.f32` or `.f64` (any case); `None` otherwise.
    pub fn from_extension(path: &std::path::Path) -> Option<BinaryType> {
        match path
            .extension()?
            .to_string_lossy()
            .to_ascii_lowercase()
            .as_str()
        {
            "f32" => Some(BinaryType::F32),
            "f64" => Some(BinaryType::F64),
            _ => None,
        }
    }
}

/// Where a recording comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum RecordingSource<'a> {
    /// A CSV file.
    Csv {
        /// The file.
        path: PathBuf,
        /// The time column; `None` looks for a conventional name, and without one the rate is used.
        time_column: Option<String>,
        /// The accelerometer columns; `None` looks for a conventional triple.
        accel_columns: Option<[String; 3]>,
        /// The sample rate (Hz), needed when there is no time column.
        rate_hz: Option<f64>,
    },
    /// A raw binary file.
    Binary {
        /// The file.
        path: PathBuf,
        /// f32 or f64.
        dtype: BinaryType,
        /// Values per frame (at least 3).
        channels: usize,
        /// Index of the first of the three accelerometer channels in a frame.
        first_accel: usize,
        /// The sample rate (Hz).
        rate_hz: f64,
    },
    /// Samples in memory, with optional times (s) or a rate.
    Memory {
        /// The readings.
        readings: &'a [[f64; 3]],
        /// Times in seconds, one per reading.
        times: Option<&'a [f64]>,
        /// The rate (Hz) when there are no times.
        rate_hz: Option<f64>,
    },
}

/// What a pass over a recording saw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordingInfo {
    /// Number of samples.
    pub samples: usize,
    /// Time of the first sample (s).
    pub start_s: f64,
    /// Time of the last sample (s).
    pub end_s: f64,
}

const TIME_NAMES: [&str; 6] = ["t", "time", "time_s", "timestamp", "t_s", "seconds"];
const ACCEL_NAMES: [[&str; 3]; 5] = [
    ["a1", "a2", "a3"],
    ["ax", "ay", "az"],
    ["acc_x", "acc_y", "acc_z"],
    ["accel_x", "accel_y", "accel_z"],
    ["acc_1", "acc_2", "acc_3"],
];

fn parse_err(path: &str, line: Option<usize>, column: Option<usize>, message: String) -> Error {
    Error::Parse {
        path: path.to_string(),
        line,
        column,
        message,
    }
}

fn check_rate(rate: f64) -> Result<f64> {
    if rate.is_finite() && rate > 0.0 {
        Ok(rate)
    } else {
        Err(Error::InvalidOption {
            option: "rate_hz".into(),
            reason: format!("the sample rate must be a positive number of Hz, got {rate}"),
        })
    }
}

/// Checks the time column: strictly increasing.
struct TimeCheck {
    last: Option<f64>,
}

impl TimeCheck {
    fn check(&mut self, t: f64, label: &str, line: Option<usize>) -> Result<()> {
        if let Some(prev) = self.last {
            if t == prev {
                return Err(parse_err(
                    label,
                    line,
                    None,
                    format!(
                        "duplicated time {t}: the time column must increase strictly (a repeated row?)"
                    ),
                ));
            }
            if t < prev {
                return Err(parse_err(
                    label,
                    line,
                    None,
                    format!(
                        "time goes backwards ({prev} then {t}): the time column must increase strictly; sort the log or fix the logger's clock"
                    ),
                ));
            }
        }
        self.last = Some(t);
        Ok(())
    }
}

/// Call `f(time_s, reading)` for every sample, in order, until it returns `Ok(false)`. Returns
/// what was seen (up to the stop).
pub fn for_each_sample(
    source: &RecordingSource<'_>,
    mut f: impl FnMut(f64, [f64; 3]) -> Result<bool>,
) -> Result<RecordingInfo> {
    let mut info = RecordingInfo {
        samples: 0,
        start_s: f64::NAN,
        end_s: f64::NAN,
    };
    let mut push = |t: f64, a: [f64; 3], info: &mut RecordingInfo| -> Result<bool> {
        if info.samples == 0 {
            info.start_s = t;
        }
        info.end_s = t;
        info.samples += 1;
        f(t, a)
    };
    match source {
        RecordingSource::Memory {
            readings,
            times,
            rate_hz,
        } => {
            let label = "the recording";
            if let Some(t) = times
                && t.len() != readings.len()
            {
                return Err(Error::CountMismatch {
                    what: "number of times".into(),
                    expected: readings.len(),
                    found: t.len(),
                    hint: "give one time per reading".into(),
                });
            }
            let dt = match (times, rate_hz) {
                (Some(_), _) => 0.0,
                (None, Some(r)) => 1.0 / check_rate(*r)?,
                (None, None) => {
                    return Err(Error::InvalidOption {
                        option: "rate_hz".into(),
                        reason: "the recording has no times; give the sample rate".into(),
                    });
                }
            };
            let mut tc = TimeCheck { last: None };
            for (i, a) in readings.iter().enumerate() {
                let t = match times {
                    Some(ts) => ts[i],
                    None => i as f64 * dt,
                };
                if !t.is_finite() || a.iter().any(|v| !v.is_finite()) {
                    return Err(Error::NonFinite {
                        what: format!("sample {} of the recording", i + 1),
                        value: if t.is_finite() {
                            a.iter()
                                .copied()
                                .find(|v| !v.is_finite())
                                .unwrap_or(f64::NAN)
                        } else {
                            t
                        },
                    });
                }
                tc.check(t, label, Some(i + 1))?;
                if !push(t, *a, &mut info)? {
                    break;
                }
            }
        }
        RecordingSource::Binary {
            path,
            dtype,
            channels,
            first_accel,
            rate_hz,
        } => {
            let label = path.display().to_string();
            let dt = 1.0 / check_rate(*rate_hz)?;
            if *channels < 3
                || *channels > 4096
                || first_accel.checked_add(3).is_none_or(|end| end > *channels)
            {
                return Err(Error::InvalidOption {
                    option: "channels".into(),
                    reason: format!(
                        "a frame of {channels} values (3 to 4096) cannot hold three accelerometer channels from index {first_accel}"
                    ),
                });
            }
            let width = match dtype {
                BinaryType::F32 => 4,
                BinaryType::F64 => 8,
            };
            let frame = width * channels;
            let file = std::fs::File::open(path).map_err(|e| Error::Io {
                path: label.clone(),
                message: format!("cannot open the recording: {e}"),
            })?;
            let len = file.metadata().map(|m| m.len()).unwrap_or(0);
            if len % frame as u64 != 0 {
                return Err(parse_err(
                    &label,
                    None,
                    None,
                    format!(
                        "the file is {len} bytes, not a whole number of {frame}-byte frames ({channels} × {}): truncated mid-frame ({} trailing bytes), or wrong channel count or type",
                        if width == 4 { "f32" } else { "f64" },
                        len % frame as u64
                    ),
                ));
            }
            let mut reader = BufReader::with_capacity(1 << 20, file);
            // About 4 MiB of whole frames per read.
            let mut buf = vec![0u8; frame * (4usize << 20).div_ceil(frame)];
            let mut index = 0usize;
            'frames: loop {
                let mut filled = 0;
                while filled < buf.len() {
                    let n = reader.read(&mut buf[filled..]).map_err(|e| Error::Io {
                        path: label.clone(),
                        message: format!("read failed: {e}"),
                    })?;
                    if n == 0 {
                        break;
                    }
                    filled += n;
                }
                if filled == 0 {
                    break;
                }
                for chunk in buf[..filled - filled % frame].chunks_exact(frame) {
                    let mut a = [0.0; 3];
                    for (k, v) in a.iter_mut().enumerate() {
                        let o = (first_accel + k) * width;
                        *v = match dtype {
                            BinaryType::F32 => {
                                f32::from_le_bytes(chunk[o..o + 4].try_into().expect("4 bytes"))
                                    as f64
                            }
                            BinaryType::F64 => {
                                f64::from_le_bytes(chunk[o..o + 8].try_into().expect("8 bytes"))
                            }
                        };
                    }
                    if a.iter().any(|v| !v.is_finite()) {
                        return Err(Error::NonFinite {
                            what: format!("frame {} of {label}", index + 1),
                            value: a
                                .iter()
                                .copied()
                                .find(|v| !v.is_finite())
                                .unwrap_or(f64::NAN),
                        });
                    }
                    if !push(index as f64 * dt, a, &mut info)? {
                        break 'frames;
                    }
                    index += 1;
                }
                if filled < buf.len() {
                    break;
                }
            }
        }
        RecordingSource::Csv {
            path,
            time_column,
            accel_columns,
            rate_hz,
        } => {
            let label = path.display().to_string();
            let file = std::fs::File::open(path).map_err(|e| Error::Io {
                path: label.clone(),
                message: format!("cannot open the recording: {e}"),
            })?;
            let mut rdr = csv::ReaderBuilder::new()
                .trim(csv::Trim::All)
                .comment(Some(b'#'))
                .flexible(true)
                .buffer_capacity(1 << 20)
                .from_reader(file);
            let headers: Vec<String> = rdr
                .headers()
                .map_err(|e| {
                    parse_err(
                        &label,
                        Some(1),
                        None,
                        format!("cannot read the header: {e}"),
                    )
                })?
                .iter()
                .map(|h| h.trim().trim_start_matches('\u{feff}').to_ascii_lowercase())
                .collect();
            if headers.iter().all(|h| h.is_empty()) {
                return Err(parse_err(&label, None, None, "the recording is empty; expected a header with a time column and three accelerometer columns".into()));
            }
            let find = |name: &str| headers.iter().position(|h| h == &name.to_ascii_lowercase());
            let accel_idx: [usize; 3] = match accel_columns {
                Some(names) => {
                    let mut idx = [0; 3];
                    for (k, n) in names.iter().enumerate() {
                        idx[k] = find(n).ok_or_else(|| {
                            parse_err(&label, Some(1), None, format!("no column `{n}`; the header has `{}`", headers.join(",")))
                        })?;
                    }
                    idx
                }
                None => ACCEL_NAMES
                    .iter()
                    .find_map(|names| {
                        let i: Vec<usize> = names.iter().filter_map(|n| find(n)).collect();
                        (i.len() == 3).then(|| [i[0], i[1], i[2]])
                    })
                    .ok_or_else(|| {
                        parse_err(
                            &label,
                            Some(1),
                            None,
                            format!(
                                "no accelerometer columns found (looked for a1,a2,a3 / ax,ay,az / acc_x,acc_y,acc_z / accel_x,accel_y,accel_z); the header has `{}`; name them with the accelerometer-columns option",
                                headers.join(",")
                            ),
                        )
                    })?,
            };
            let time_idx = match time_column {
                Some(n) => Some(find(n).ok_or_else(|| {
                    parse_err(
                        &label,
                        Some(1),
                        None,
                        format!(
                            "no time column `{n}`; the header has `{}`",
                            headers.join(",")
                        ),
                    )
                })?),
                None => TIME_NAMES.iter().find_map(|n| find(n)),
            };
            let dt = match (time_idx, rate_hz) {
                (Some(_), _) => 0.0,
                (None, Some(r)) => 1.0 / check_rate(*r)?,
                (None, None) => {
                    return Err(parse_err(&label, Some(1), None, "no time column (t, time, time_s, timestamp) and no sample rate; give the rate or name the time column".into()));
                }
            };
            let width = headers.len();
            let mut tc = TimeCheck { last: None };
            let mut record = csv::ByteRecord::new();
            let mut index = 0usize;
            loop {
                match rdr.read_byte_record(&mut record) {
                    Ok(false) => break,
                    Ok(true) => {}
                    Err(e) => {
                        return Err(parse_err(
                            &label,
                            e.position().map(|p| p.line() as usize),
                            None,
                            format!("malformed CSV: {e}"),
                        ));
                    }
                }
                let line = record.position().map(|p| p.line() as usize);
                if record.len() != width {
                    return Err(parse_err(
                        &label,
                        line,
                        None,
                        format!(
                            "the row has {} fields, the header {width}: the file is truncated mid-row or a row is damaged",
                            record.len()
                        ),
                    ));
                }
                let num = |i: usize, name: &str| -> Result<f64> {
                    let bytes = &record[i];
                    let v = std::str::from_utf8(bytes)
                        .ok()
                        .and_then(|s| s.parse::<f64>().ok())
                        .ok_or_else(|| {
                            parse_err(
                                &label,
                                line,
                                Some(i + 1),
                                format!(
                                    "column `{name}`: `{}` is not a number",
                                    String::from_utf8_lossy(bytes)
                                ),
                            )
                        })?;
                    if !v.is_finite() {
                        return Err(parse_err(
                            &label,
                            line,
                            Some(i + 1),
                            format!("column `{name}` is not finite"),
                        ));
                    }
                    Ok(v)
                };
                let a = [
                    num(accel_idx[0], &headers[accel_idx[0]])?,
                    num(accel_idx[1], &headers[accel_idx[1]])?,
                    num(accel_idx[2], &headers[accel_idx[2]])?,
                ];
                let t = match time_idx {
                    Some(ti) => {
                        let t = num(ti, &headers[ti])?;
                        tc.check(t, &label, line)?;
                        t
                    }
                    None => index as f64 * dt,
                };
                if !push(t, a, &mut info)? {
                    break;
                }
                index += 1;
            }
        }
    }
    if info.samples == 0 {
        return Err(Error::Empty {
            what: "the recording".into(),
            hint: "it has no samples; record the whole calibration session".into(),
        });
    }
    Ok(info)
}
