//! Where a recording comes from and the one place that decides how a path is read
//! (docs/method.md 8.1): [`source_for_path`] takes a path and the user's choices
//! ([`ReadOptions`]) and picks the reader by the file's first bytes, its extension or the format
//! asked for; [`for_each_record`] streams the samples of any source in one pass, bounded in memory.
//!
//! * Delimited text as devices write it ([`crate::recording::text`]), with companion files of
//!   the same session read in step. [`RecordingSource::Csv`] is the short form for one
//!   accelerometer by name.
//! * Raw little-endian binary: interleaved f32 or f64 frames of `channels` values
//!   ([`RecordingSource::Frames`] for several triads; [`RecordingSource::Binary`] for one
//!   accelerometer starting at `first_accel`), at a stated rate.
//! * The other loggers' formats ([`RecordingSource::File`]): MATLAB MAT v5, NumPy `.npy` /
//!   `.npz`, ROS 2 bags in MCAP, PX4 ULog, each read by its module behind its cargo feature.
//! * Arrays in memory (the Python surface).
//!
//! Every reader hands each sample's time and *all* its triads to one callback, in one pass
//! ([`for_each_record`]); [`for_each_sample`] passes the first accelerometer only.
//!
//! Entry points: [`RecordingSource`], [`source_for_path`], [`for_each_record`],
//! [`for_each_sample`], [`inspect`].

use crate::error::{Error, Result};
use crate::recording::sniff::{Sniffed, sniff};
use crate::recording::table::{Column, FileFormat, Layout, ReadOptions, SensorKind, Table, Triad};
use crate::recording::text::TextSource;
use std::path::{Path, PathBuf};

pub use crate::recording::common::BinaryType;

/// Where a recording comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum RecordingSource<'a> {
    /// A text file, the short form of [`RecordingSource::Text`] for one accelerometer (every
    /// layout found from the file).
    Csv {
        /// The file.
        path: PathBuf,
        /// The time column (a name, or an index from 0 when it is a whole number); `None` looks
        /// for a conventional name, and without one the rate is used.
        time_column: Option<String>,
        /// The accelerometer columns (names, or indices from 0); `None` looks for a
        /// conventional triple.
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
    /// Delimited text (one or several files of one session), every option of
    /// [`crate::recording::text`].
    Text(TextSource),
    /// A file in another logger's format (MAT v5, NPY, NPZ, MCAP, ULog), read by its module.
    File {
        /// The file.
        path: PathBuf,
        /// Its format.
        format: FileFormat,
        /// The user's choices (columns, topic, time).
        options: ReadOptions,
    },
    /// A raw binary file with several triads per frame (by channel index, [`Column::Index`]).
    Frames {
        /// The file.
        path: PathBuf,
        /// f32 or f64.
        dtype: BinaryType,
        /// Values per frame.
        channels: usize,
        /// The triads, accelerometers first, each by three channel indices.
        triads: Vec<Triad>,
        /// The sample rate (Hz).
        rate_hz: f64,
    },
    /// Rows `first..end` of another source (row numbers from 0, end excluded; the times as
    /// that source gives them); made by [`RecordingSource::rows`].
    Rows {
        /// The whole recording.
        source: Box<RecordingSource<'a>>,
        /// The first row read.
        first: usize,
        /// The row after the last read (`usize::MAX`: to the end).
        end: usize,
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

/// Call `f(time_s, reading)` for every sample (the first accelerometer triad), in order,
/// until it returns `Ok(false)`. Returns what was seen (up to the stop).
pub fn for_each_sample(
    source: &RecordingSource<'_>,
    mut f: impl FnMut(f64, [f64; 3]) -> Result<bool>,
) -> Result<RecordingInfo> {
    let RecordingSource::Binary {
        path,
        dtype,
        channels,
        first_accel,
        rate_hz,
    } = source
    else {
        return for_each_record(source, |t, triads| f(t, triads[0]));
    };
    // The hot path of one triad in raw binary, reading by value (no slice of triads).
    let mut info = RecordingInfo {
        samples: 0,
        start_s: f64::NAN,
        end_s: f64::NAN,
    };
    crate::recording::binary::read_one(
        path,
        *dtype,
        *channels,
        *first_accel,
        *rate_hz,
        &mut |t, a| {
            if info.samples == 0 {
                info.start_s = t;
            }
            info.end_s = t;
            info.samples += 1;
            f(t, a)
        },
    )?;
    if info.samples == 0 {
        return Err(Error::Empty {
            what: "the recording".into(),
            hint: "it has no samples; record the whole calibration session".into(),
        });
    }
    Ok(info)
}

/// What the reader of a source finds before reading the samples: the triads' names and, for
/// text, the layout (delimiter, header, metadata, time source). Reads only the head of a file.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceInfo {
    /// The triads every record carries, in order (accelerometers first).
    pub triads: Vec<Triad>,
    /// The layout of each file (main file first), empty for arrays and raw binary.
    pub layouts: Vec<Layout>,
}

impl<'a> RecordingSource<'a> {
    /// Only the rows `range` of this source (row numbers from 0; a percentage counts the rows
    /// first, one more pass). The range is checked against the recording when it is read.
    pub fn rows(self, range: &crate::recording::rows::RowRange) -> Result<RecordingSource<'a>> {
        let (first, end) = if range.needs_total() {
            let total = for_each_record(&self, |_, _| Ok(true))?.samples;
            range.resolve(total)?
        } else {
            (
                range.start.map_or(0, |b| b.resolve(0)),
                range.end.map_or(usize::MAX, |b| b.resolve(0)),
            )
        };
        Ok(RecordingSource::Rows {
            source: Box::new(self),
            first,
            end,
        })
    }

    /// The file this source reads (the main file of a text session), or `None` for arrays.
    pub fn path(&self) -> Option<&Path> {
        match self {
            RecordingSource::Csv { path, .. }
            | RecordingSource::Binary { path, .. }
            | RecordingSource::Frames { path, .. }
            | RecordingSource::File { path, .. } => Some(path),
            RecordingSource::Text(t) => Some(&t.path),
            RecordingSource::Rows { source, .. } => source.path(),
            RecordingSource::Memory { .. } => None,
        }
    }

    /// The first row of the recording this source reads (0 unless it is a range of rows).
    pub fn first_row(&self) -> usize {
        match self {
            RecordingSource::Rows { first, .. } => *first,
            _ => 0,
        }
    }
}

impl RecordingSource<'_> {
    /// The text source a [`RecordingSource::Csv`] stands for.
    fn csv_as_text(&self) -> Option<TextSource> {
        let RecordingSource::Csv {
            path,
            time_column,
            accel_columns,
            rate_hz,
        } = self
        else {
            return None;
        };
        // A name that is a whole number is a column index, as on the command line.
        let column = |n: &String| n.parse::<Column>().unwrap_or(Column::Name(n.clone()));
        let triads = accel_columns.as_ref().map_or_else(Vec::new, |c| {
            vec![Triad::accel("accel", c.each_ref().map(column))]
        });
        Some(TextSource {
            path: path.clone(),
            format: ReadOptions::default()
                .time_column(time_column.as_ref().map(column))
                .triads(triads)
                .rate_hz(*rate_hz),
            companions: Vec::new(),
        })
    }
}

/// The triads and layout of a source, from the head of its files (no pass over the samples).
pub fn inspect(source: &RecordingSource<'_>) -> Result<SourceInfo> {
    match source {
        RecordingSource::Csv { .. } => {
            inspect(&RecordingSource::Text(source.csv_as_text().expect("csv")))
        }
        RecordingSource::Text(t) => {
            let mut layouts = vec![crate::recording::text::inspect(&t.path, &t.format)?];
            for (p, f) in &t.companions {
                let mut f = f.clone();
                f.companion = true;
                layouts.push(crate::recording::text::inspect(p, &f)?);
            }
            let triads = layouts
                .iter()
                .flat_map(|l| l.triads.iter().map(|(t, _)| t.clone()))
                .collect();
            Ok(SourceInfo { triads, layouts })
        }
        RecordingSource::File {
            path,
            format,
            options,
        } => {
            let layout = open_table(path, *format, options)?.layout;
            Ok(SourceInfo {
                triads: layout.triads.iter().map(|(t, _)| t.clone()).collect(),
                layouts: vec![layout],
            })
        }
        RecordingSource::Rows { source, .. } => inspect(source),
        RecordingSource::Frames { triads, .. } => Ok(SourceInfo {
            triads: triads.clone(),
            layouts: Vec::new(),
        }),
        RecordingSource::Binary { .. } | RecordingSource::Memory { .. } => Ok(SourceInfo {
            triads: vec![Triad::accel(
                "accel",
                [Column::Index(0), Column::Index(1), Column::Index(2)],
            )],
            layouts: Vec::new(),
        }),
    }
}

/// A recording read whole into memory: what the reader found, the sample times (s) and each
/// triad's readings (in the order of [`SourceInfo::triads`]).
#[derive(Debug, Clone)]
pub struct WholeRecording {
    /// The triads and layouts, as [`inspect`] gives them.
    pub info: SourceInfo,
    /// The time of each sample, s.
    pub times: Vec<f64>,
    /// One vector of readings per triad, each as long as `times`.
    pub readings: Vec<Vec<[f64; 3]>>,
}

/// The file at `path` read whole with the user's choices ([`source_for_path`], its rows
/// only when [`ReadOptions::rows`] is given): the one reading a front-end that holds a
/// recording in memory does (Python's `Recording.read`).
///
/// # Errors
/// As [`source_for_path`], [`inspect`] and [`for_each_record`].
pub fn read_whole(path: &Path, options: &ReadOptions) -> Result<WholeRecording> {
    let source = source_for_path(path, options)?;
    let info = inspect(&source)?;
    let mut times = Vec::new();
    let mut readings: Vec<Vec<[f64; 3]>> = vec![Vec::new(); info.triads.len()];
    for_each_record(&source, |t, a| {
        times.push(t);
        for (k, r) in a.iter().enumerate() {
            readings[k].push(*r);
        }
        Ok(true)
    })?;
    Ok(WholeRecording {
        info,
        times,
        readings,
    })
}

/// Call `f(time_s, triads)` for every sample with all its triads (accelerometers first, in
/// the order of the source), in order and in one pass, until it returns `Ok(false)`.
pub fn for_each_record(
    source: &RecordingSource<'_>,
    mut f: impl FnMut(f64, &[[f64; 3]]) -> Result<bool>,
) -> Result<RecordingInfo> {
    records(source, &mut f)
}

/// The callback of [`for_each_record`]: a sample's time and triads, `Ok(false)` to stop.
type RecordFn<'f> = dyn FnMut(f64, &[[f64; 3]]) -> Result<bool> + 'f;

/// [`for_each_record`] with the callback behind a reference (one instantiation, so a range of
/// rows can read its source through it).
fn records(source: &RecordingSource<'_>, f: &mut RecordFn<'_>) -> Result<RecordingInfo> {
    let mut info = RecordingInfo {
        samples: 0,
        start_s: f64::NAN,
        end_s: f64::NAN,
    };
    let mut push = |t: f64, a: &[[f64; 3]]| -> Result<bool> {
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
        } => crate::recording::memory::read(readings, *times, *rate_hz, &mut |t, a| {
            push(t, std::slice::from_ref(&a))
        })?,
        RecordingSource::Binary {
            path,
            dtype,
            channels,
            first_accel,
            rate_hz,
        } => {
            let k = *first_accel;
            let triads = vec![Triad::accel(
                "accel",
                [
                    Column::Index(k),
                    Column::Index(k.saturating_add(1)),
                    Column::Index(k.saturating_add(2)),
                ],
            )];
            crate::recording::binary::read(path, *dtype, *channels, &triads, *rate_hz, &mut push)?
        }
        RecordingSource::Frames {
            path,
            dtype,
            channels,
            triads,
            rate_hz,
        } => crate::recording::binary::read(path, *dtype, *channels, triads, *rate_hz, &mut push)?,
        RecordingSource::Csv { .. } => {
            crate::recording::text::read_source(&source.csv_as_text().expect("csv"), &mut push)?
        }
        RecordingSource::Text(t) => crate::recording::text::read_source(t, &mut push)?,
        RecordingSource::Rows { source, first, end } => {
            let mut row = 0usize;
            let mut total = 0usize;
            let inner = records(source, &mut |t, a| {
                let r = row;
                row += 1;
                total = row;
                if r < *first {
                    return Ok(true);
                }
                if r >= *end {
                    return Ok(false);
                }
                push(t, a)
            });
            match inner {
                Ok(_) => {}
                // No row at all in the whole recording is the whole recording's error.
                Err(e) if total == 0 => return Err(e),
                Err(e) => return Err(e),
            }
            if info.samples == 0 {
                return Err(Error::InvalidOption {
                    option: "rows".into(),
                    reason: format!(
                        "the rows {first}..{} hold no row of the recording ({total} rows, numbered from 0); give a range A..B with A < B ≤ {total}",
                        if *end == usize::MAX {
                            String::new()
                        } else {
                            end.to_string()
                        }
                    ),
                });
            }
        }
        RecordingSource::File {
            path,
            format,
            options,
        } => {
            let mut table = open_table(path, *format, options)?;
            let mut out = vec![[0.0; 3]; table.layout.triads.len()];
            let mut stopped = false;
            while let Some(t) = table.next(&mut out)? {
                if !push(t, &out)? {
                    stopped = true;
                    break;
                }
            }
            if !stopped {
                table.finish()?;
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

/// The refusal of a format this build does not read.
fn not_built(path: &Path, format: FileFormat) -> Error {
    Error::InvalidOption {
        option: "format".into(),
        reason: format!(
            "`{}` is {}, which this build of accalib does not read: build it with the cargo feature `{}` (the accalib command and the Python package have it)",
            path.display(),
            format.describe(),
            format.feature().unwrap_or("formats")
        ),
    }
}

/// Open a file of a table format as a table (its layout resolved against `options`).
pub(crate) fn open_table(
    path: &Path,
    format: FileFormat,
    options: &ReadOptions,
) -> Result<Table<'static>> {
    if !format.available() {
        return Err(not_built(path, format));
    }
    match format {
        FileFormat::Text => crate::recording::text::open(path, options),
        #[cfg(feature = "mat")]
        FileFormat::Mat => crate::recording::mat::open(path, options),
        #[cfg(feature = "npy")]
        FileFormat::Npy => crate::recording::npy::open(path, options),
        #[cfg(feature = "npy")]
        FileFormat::Npz => crate::recording::npy::open_npz(path, options),
        #[cfg(feature = "mcap")]
        FileFormat::Mcap => crate::recording::mcap::open(path, options),
        #[cfg(feature = "ulog")]
        FileFormat::Ulog => crate::recording::ulog::open(path, options),
        _ => Err(Error::InvalidOption {
            option: "format".into(),
            reason: format!(
                "`{}`: {} is raw binary, not a table; it is read with a rate and the channels of a frame",
                path.display(),
                format.describe()
            ),
        }),
    }
}

/// The format of the file at `path`: the one asked for, else what its first bytes say, else
/// what its extension says, else text.
pub fn file_format(path: &Path, asked: Option<FileFormat>) -> Result<FileFormat> {
    if let Some(f) = asked {
        return Ok(f);
    }
    // Raw binary by its extension: there are no magic bytes to read.
    match path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("f32") => return Ok(FileFormat::F32),
        Some("f64") => return Ok(FileFormat::F64),
        _ => {}
    }
    let mut head = [0u8; 4096];
    let n = match std::fs::File::open(path) {
        Ok(mut f) => {
            if f.metadata().map(|m| m.is_dir()).unwrap_or(false) {
                return Err(Error::io_other(
                    path,
                    std::io::ErrorKind::IsADirectory,
                    "is a directory, not a recording".into(),
                ));
            }
            let mut filled = 0;
            loop {
                match std::io::Read::read(&mut f, &mut head[filled..]) {
                    Ok(0) => break,
                    Ok(k) => {
                        filled += k;
                        if filled == head.len() {
                            break;
                        }
                    }
                    Err(e) => return Err(Error::io(path, e, "cannot read the recording")),
                }
            }
            filled
        }
        Err(e) => return Err(Error::io(path, e, "cannot open the recording")),
    };
    match sniff(&head[..n], path) {
        Sniffed::Format(f) => Ok(f),
        Sniffed::Unknown => Ok(FileFormat::Text),
        Sniffed::Unsupported(what) => Err(Error::Parse {
            path: path.display().to_string(),
            line: None,
            column: None,
            message: format!("this is {what}"),
        }),
    }
}

/// The source for the recording file at `path` with the user's choices: the one place that
/// decides how a path is read (the CLI and the Python package hand it their flags and keyword
/// arguments as they are).
///
/// The format is [`ReadOptions::format`] when given, else what the file's first bytes say
/// (MAT v5, NPY, NPZ, MCAP, ULog), else its extension (`.f32`, `.f64`; a `.bin` file needs the
/// format), else delimited text. For text, a gyro file ([`ReadOptions::gyro_file`]) is read in step
/// with its gyro columns (default 1,2,3). For raw binary the rate is required, and the
/// triads are channel indices: without an accelerometer triad, three channels from
/// `first_accel` (default 0); frame sizes and channel indices are checked by the reader (3 to
/// 4096 values per frame). [`ReadOptions::rows`], when given, cuts the source to those rows.
///
/// # Errors
/// [`Error::InvalidOption`] naming the option (by its field name) that does not fit the file's
/// format: a `.bin` file without a format, a binary file without a rate, a text option for a
/// binary or table file, a topic for text, `first_accel` together with triads; a format this
/// build does not read. [`Error::Parse`] for a file of a format accalib does not read (HDF5,
/// MAT v7.3, SQLite or ROS 1 bags), [`Error::Io`] when it cannot be opened.
pub fn source_for_path(path: &Path, options: &ReadOptions) -> Result<RecordingSource<'static>> {
    let whole = whole_source_for_path(path, options)?;
    let Some(range) = &options.rows else {
        return Ok(whole);
    };
    whole.rows(range).map_err(|e| Error::InvalidOption {
        option: "rows".into(),
        reason: format!(
            "cannot use the rows {range} of `{}`: {}",
            path.display(),
            match e {
                Error::InvalidOption { reason, .. } => reason,
                other => other.to_string(),
            }
        ),
    })
}

/// [`source_for_path`] before [`ReadOptions::rows`] cuts it.
fn whole_source_for_path(path: &Path, options: &ReadOptions) -> Result<RecordingSource<'static>> {
    options.validate()?;
    let invalid = |option: &str, reason: String| Error::InvalidOption {
        option: option.into(),
        reason,
    };
    let shown = path.display();
    let is_bin = path
        .extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("bin"));
    if is_bin && options.format.is_none() {
        return Err(invalid(
            "format",
            format!(
                "`{shown}` is a binary recording (.bin) of unknown element type (f32 or f64); give `binary` f32 or `binary` f64 (or `format`), with `rate_hz` HZ and `channels` N"
            ),
        ));
    }
    let format = file_format(path, options.format)?;
    let text_only = [
        ("delimiter", options.delimiter.is_some()),
        ("skip_rows", options.skip_rows.is_some()),
        ("header", options.header.is_some()),
        ("gyro_file", options.gyro_file.is_some()),
    ];
    let binary_only = [
        ("channels", options.channels.is_some()),
        ("first_accel", options.first_accel.is_some()),
    ];
    match format {
        FileFormat::Text => {
            if let Some((option, _)) = binary_only.iter().find(|(_, given)| *given) {
                return Err(invalid(
                    option,
                    format!(
                        "`{shown}` is read as delimited text; `{option}` is for raw binary frames (text columns are given by name or index)"
                    ),
                ));
            }
            if options.topic.is_some() {
                return Err(invalid(
                    "topic",
                    format!(
                        "`{shown}` is read as delimited text, which has no topics or variables; `topic` is for MCAP, ULog, MAT and NPZ files"
                    ),
                ));
            }
            let companions = match &options.gyro_file {
                None => Vec::new(),
                Some(g) => {
                    let cols = options.gyro_columns.clone().unwrap_or([
                        Column::Index(1),
                        Column::Index(2),
                        Column::Index(3),
                    ]);
                    let mut f = options.clone();
                    f.triads = vec![Triad::gyro("gyro", cols)];
                    f.gyro_columns = None;
                    f.gyro_file = None;
                    f.find_gyro = false;
                    f.companion = true;
                    vec![(g.clone(), f)]
                }
            };
            let mut main = options.clone();
            if main.gyro_file.is_some() {
                // The gyro is the companion file's: none is looked for in the main one.
                main.gyro_columns = None;
                main.find_gyro = false;
            }
            main.gyro_file = None;
            Ok(RecordingSource::Text(TextSource {
                path: path.to_path_buf(),
                format: main,
                companions,
            }))
        }
        FileFormat::F32 | FileFormat::F64 => {
            let dtype = if format == FileFormat::F32 {
                BinaryType::F32
            } else {
                BinaryType::F64
            };
            let frame_only = [
                ("time_column", options.time_column.is_some()),
                ("time_unit", options.time_unit.is_some()),
                ("index_column", options.index_column.is_some()),
                ("topic", options.topic.is_some()),
            ];
            if let Some((option, _)) = text_only
                .iter()
                .chain(frame_only.iter())
                .find(|(_, given)| *given)
            {
                return Err(invalid(
                    option,
                    format!(
                        "`{shown}` is read as raw binary, which has no columns or lines; `{option}` is for text recordings (a binary frame is described by its channels, the first accelerometer channel or the triads' channel indices)"
                    ),
                ));
            }
            let Some(rate_hz) = options.rate_hz else {
                return Err(invalid(
                    "rate_hz",
                    format!(
                        "`{shown}` is a raw binary recording, which has no time stamps; give its sample rate (Hz)"
                    ),
                ));
            };
            let channels = options.channels.unwrap_or(3);
            let mut triads = options.triads.clone();
            let has_accel = triads.iter().any(|t| t.kind == SensorKind::Accelerometer);
            if has_accel && options.first_accel.is_some_and(|k| k != 0) {
                return Err(invalid(
                    "first_accel",
                    "give the accelerometer of a binary frame either by `first_accel` or by `accel_columns` with channel indices, not both".into(),
                ));
            }
            let gyro = options.gyro_columns.clone();
            if triads.is_empty() && gyro.is_none() {
                return Ok(RecordingSource::Binary {
                    path: path.to_path_buf(),
                    dtype,
                    channels,
                    first_accel: options.first_accel.unwrap_or(0),
                    rate_hz,
                });
            }
            if !has_accel {
                let k = options.first_accel.unwrap_or(0);
                triads.insert(
                    0,
                    Triad::accel(
                        "accel",
                        [0, 1, 2].map(|a| Column::Index(k.saturating_add(a))),
                    ),
                );
            }
            if let Some(g) = gyro {
                triads.push(Triad::gyro("gyro", g));
            }
            Ok(RecordingSource::Frames {
                path: path.to_path_buf(),
                dtype,
                channels,
                triads,
                rate_hz,
            })
        }
        table => {
            if !table.available() {
                return Err(not_built(path, table));
            }
            if let Some((option, _)) = text_only
                .iter()
                .chain(binary_only.iter())
                .find(|(_, given)| *given)
            {
                return Err(invalid(
                    option,
                    format!(
                        "`{shown}` is {}, whose columns are named by the file; `{option}` is for {}",
                        table.describe(),
                        if binary_only.iter().any(|(o, _)| o == option) {
                            "raw binary frames"
                        } else {
                            "delimited text"
                        }
                    ),
                ));
            }
            Ok(RecordingSource::File {
                path: path.to_path_buf(),
                format: table,
                options: options.clone(),
            })
        }
    }
}

#[cfg(test)]
mod path_tests {
    use super::*;

    fn src(p: &str, f: ReadOptions) -> Result<RecordingSource<'static>> {
        source_for_path(Path::new(p), &f)
    }

    #[test]
    fn extension_or_type_picks_binary() {
        let f = ReadOptions::default().rate_hz(Some(100.0));
        assert!(matches!(
            src("x.f32", f.clone()),
            Ok(RecordingSource::Binary {
                dtype: BinaryType::F32,
                ..
            })
        ));
        assert!(matches!(
            src("x.F64", f.clone()),
            Ok(RecordingSource::Binary {
                dtype: BinaryType::F64,
                ..
            })
        ));
        assert!(matches!(
            src("x.dat", f.clone().format(Some(FileFormat::F64))),
            Ok(RecordingSource::Binary { .. })
        ));
    }

    #[test]
    fn refusals_say_what_to_give() {
        let f = ReadOptions::default().rate_hz(Some(100.0));
        let e = src("x.bin", f.clone()).unwrap_err().to_string();
        assert!(
            e.contains("unknown element type") && e.contains("f32 or f64"),
            "{e}"
        );
        let e = src("x.f32", ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("give its sample rate"), "{e}");
        let e = src(
            "x.f32",
            f.clone().delimiter(Some(crate::recording::Delimiter::Tab)),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("`delimiter` is for text recordings"), "{e}");
        let t = f.triads(vec![Triad::accel(
            "accel",
            [Column::Index(3), Column::Index(4), Column::Index(5)],
        )]);
        assert!(matches!(
            src("x.f32", t.clone()),
            Ok(RecordingSource::Frames { .. })
        ));
        let e = src("x.f32", t.channels(Some(6)).first_accel(Some(1)))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not both"), "{e}");
        // The gyro alone on binary frames: the accelerometer from channel 0.
        let g = ReadOptions::default()
            .rate_hz(Some(100.0))
            .channels(Some(6))
            .gyro_columns(Some([3, 4, 5].map(Column::Index)));
        let Ok(RecordingSource::Frames { triads, .. }) = src("x.f32", g) else {
            panic!("frames expected")
        };
        assert_eq!(triads.len(), 2);
        assert_eq!(triads[0].columns, [0, 1, 2].map(Column::Index));
    }
}
