//! The one table every recording reader produces (docs/method.md 8.1): columns (named when the
//! file names them), one row per sample, and the choices that pick the time and the triads out of
//! it. Every format module (text, MAT, NPY/NPZ, MCAP, ULog) finds its columns and hands them to
//! `resolve`, which applies the user's choices ([`ReadOptions`]), the conventional names
//! ([`crate::io::columns`]) and the format's own defaults in one place; the `Table` then turns the
//! selected columns of each row into a time in seconds and the triads, with the checks every
//! reader shares (strictly increasing time, a plausible rate, finite readings).
//!
//! Entry points: [`ReadOptions`], [`Layout`], [`Column`], [`Triad`], [`SensorKind`],
//! [`TimeUnit`], [`FileFormat`].

use crate::error::{Error, Result};
use crate::io::columns::{
    ACCEL_NAMES, GYRO_NAMES, INDEX_NAMES, TIME_NAMES, normalise_name, quote, quote_header,
};
use crate::recording::common::{TimeCheck, check_rate, parse_err};
use crate::recording::rows::RowRange;
use crate::recording::text::Delimiter;
use std::path::PathBuf;

/// The unit of a time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimeUnit {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    Us,
    /// Nanoseconds.
    Ns,
}

impl TimeUnit {
    /// Seconds per unit.
    pub fn seconds(self) -> f64 {
        match self {
            TimeUnit::S => 1.0,
            TimeUnit::Ms => 1e-3,
            TimeUnit::Us => 1e-6,
            TimeUnit::Ns => 1e-9,
        }
    }

    /// `s`, `ms`, `us` or `ns`.
    pub fn name(self) -> &'static str {
        match self {
            TimeUnit::S => "s",
            TimeUnit::Ms => "ms",
            TimeUnit::Us => "us",
            TimeUnit::Ns => "ns",
        }
    }

    pub(crate) const ALL: [TimeUnit; 4] = [TimeUnit::S, TimeUnit::Ms, TimeUnit::Us, TimeUnit::Ns];

    /// The unit a column name states by its suffix (`time_ms`, `t_us`, `timestamp (ns)`).
    pub(crate) fn of_name(name: &str) -> Option<TimeUnit> {
        let n = name.trim_end_matches([')', ']']).trim_end();
        TimeUnit::ALL[1..]
            .iter()
            .copied()
            .find(|u| {
                let s = u.name();
                n.ends_with(&format!("_{s}"))
                    || n.ends_with(&format!("({s}"))
                    || n.ends_with(&format!("[{s}"))
                    || n.ends_with(&format!(" {s}"))
            })
            .or_else(|| (n.ends_with("_µs") || n.ends_with("(µs")).then_some(TimeUnit::Us))
    }
}

impl std::str::FromStr for TimeUnit {
    type Err = Error;
    /// `s`, `ms`, `us` (or `µs`), `ns`.
    fn from_str(s: &str) -> Result<TimeUnit> {
        match s.trim().to_ascii_lowercase().as_str() {
            "s" | "sec" | "seconds" => Ok(TimeUnit::S),
            "ms" => Ok(TimeUnit::Ms),
            "us" | "µs" => Ok(TimeUnit::Us),
            "ns" => Ok(TimeUnit::Ns),
            other => Err(Error::InvalidOption {
                option: "time-unit".into(),
                reason: format!(
                    "unknown time unit `{}`; choose s, ms, us or ns",
                    quote(other)
                ),
            }),
        }
    }
}

/// A column, by its name (compared as [`normalise_name`] does) or by its index from 0.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum Column {
    /// 0-based index.
    Index(usize),
    /// Header name.
    Name(String),
}

impl std::str::FromStr for Column {
    type Err = Error;
    /// A whole number is an index, anything else a name.
    fn from_str(s: &str) -> Result<Column> {
        let t = s.trim();
        if t.is_empty() {
            return Err(Error::InvalidOption {
                option: "column".into(),
                reason: "an empty column name; give a header name or an index from 0".into(),
            });
        }
        Ok(match t.parse::<usize>() {
            Ok(i) => Column::Index(i),
            Err(_) => Column::Name(t.to_string()),
        })
    }
}

impl std::fmt::Display for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Column::Index(i) => write!(f, "{i}"),
            Column::Name(n) => f.write_str(&quote(n)),
        }
    }
}

/// What a triad of channels measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorKind {
    /// An accelerometer triad (calibrated by accalib).
    Accelerometer,
    /// A gyro triad (read and carried along; the gyro stage consumes it).
    Gyro,
}

/// Three channels of one sensor triad, by name or index, axes 1, 2, 3 in order.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Triad {
    /// The sensor's name (used in reports and output file names).
    pub name: String,
    /// What it measures.
    pub kind: SensorKind,
    /// Its three columns.
    pub columns: [Column; 3],
}

impl Triad {
    /// An accelerometer triad.
    pub fn accel(name: &str, columns: [Column; 3]) -> Triad {
        Triad {
            name: name.to_string(),
            kind: SensorKind::Accelerometer,
            columns,
        }
    }

    /// A gyro triad.
    pub fn gyro(name: &str, columns: [Column; 3]) -> Triad {
        Triad {
            name: name.to_string(),
            kind: SensorKind::Gyro,
            columns,
        }
    }
}

/// Three columns from `a,b,c` (names or indices).
pub fn parse_columns(s: &str) -> Result<[Column; 3]> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(Error::InvalidOption {
            option: "columns".into(),
            reason: format!(
                "expected three comma-separated column names or indices (`ax,ay,az` or `1,2,3`), got `{}`",
                quote(s)
            ),
        });
    }
    Ok([parts[0].parse()?, parts[1].parse()?, parts[2].parse()?])
}

/// The formats a recording is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FileFormat {
    /// Delimited text (CSV, semicolons, tabs, spaces).
    Text,
    /// Raw little-endian float32 frames.
    F32,
    /// Raw little-endian float64 frames.
    F64,
    /// A MATLAB MAT v5 file (feature `mat`).
    Mat,
    /// A NumPy `.npy` array (feature `npy`).
    Npy,
    /// A NumPy `.npz` archive of arrays (feature `npy`).
    Npz,
    /// A ROS 2 bag (or any MCAP file) with `sensor_msgs/msg/Imu` messages (feature `mcap`).
    Mcap,
    /// A PX4 ULog log (feature `ulog`).
    Ulog,
}

impl FileFormat {
    /// Every format, in the order of the README's table.
    pub const ALL: [FileFormat; 8] = [
        FileFormat::Text,
        FileFormat::F32,
        FileFormat::F64,
        FileFormat::Mat,
        FileFormat::Npy,
        FileFormat::Npz,
        FileFormat::Mcap,
        FileFormat::Ulog,
    ];

    /// The name on the command line (`--format NAME`) and in Python (`format=`).
    pub fn name(self) -> &'static str {
        match self {
            FileFormat::Text => "text",
            FileFormat::F32 => "f32",
            FileFormat::F64 => "f64",
            FileFormat::Mat => "mat",
            FileFormat::Npy => "npy",
            FileFormat::Npz => "npz",
            FileFormat::Mcap => "mcap",
            FileFormat::Ulog => "ulog",
        }
    }

    /// The format in words, for messages.
    pub fn describe(self) -> &'static str {
        match self {
            FileFormat::Text => "delimited text",
            FileFormat::F32 => "raw float32 frames",
            FileFormat::F64 => "raw float64 frames",
            FileFormat::Mat => "a MATLAB MAT v5 file",
            FileFormat::Npy => "a NumPy .npy array",
            FileFormat::Npz => "a NumPy .npz archive",
            FileFormat::Mcap => "an MCAP file (ROS 2 bag)",
            FileFormat::Ulog => "a PX4 ULog log",
        }
    }

    /// The cargo feature that builds its reader, `None` for the formats always read.
    pub fn feature(self) -> Option<&'static str> {
        match self {
            FileFormat::Text | FileFormat::F32 | FileFormat::F64 => None,
            FileFormat::Mat => Some("mat"),
            FileFormat::Npy | FileFormat::Npz => Some("npy"),
            FileFormat::Mcap => Some("mcap"),
            FileFormat::Ulog => Some("ulog"),
        }
    }

    /// Whether this build reads the format (its feature is on).
    pub fn available(self) -> bool {
        match self {
            FileFormat::Text | FileFormat::F32 | FileFormat::F64 => true,
            FileFormat::Mat => cfg!(feature = "mat"),
            FileFormat::Npy | FileFormat::Npz => cfg!(feature = "npy"),
            FileFormat::Mcap => cfg!(feature = "mcap"),
            FileFormat::Ulog => cfg!(feature = "ulog"),
        }
    }
}

impl std::str::FromStr for FileFormat {
    type Err = Error;
    /// `text` (or `csv`), `f32`, `f64`, `mat`, `npy`, `npz`, `mcap`, `ulog` (any case).
    fn from_str(s: &str) -> Result<FileFormat> {
        let t = s.trim().to_ascii_lowercase();
        if t == "csv" || t == "txt" {
            return Ok(FileFormat::Text);
        }
        if t == "ulg" {
            return Ok(FileFormat::Ulog);
        }
        FileFormat::ALL
            .iter()
            .copied()
            .find(|f| f.name() == t)
            .ok_or_else(|| Error::InvalidOption {
                option: "format".into(),
                reason: format!(
                    "unknown format `{}`; choose one of {}",
                    quote(s),
                    FileFormat::ALL.map(FileFormat::name).join(", ")
                ),
            })
    }
}

impl FileFormat {
    /// A raw binary element type by name: `f32` or `f64` (any case).
    ///
    /// # Errors
    /// [`Error::InvalidOption`] (`binary`) for any other name.
    pub fn binary(name: &str) -> Result<FileFormat> {
        match name.trim().to_ascii_lowercase().as_str() {
            "f32" => Ok(FileFormat::F32),
            "f64" => Ok(FileFormat::F64),
            _ => Err(Error::InvalidOption {
                option: "binary".into(),
                reason: format!(
                    "unknown binary type `{}`; choose f32 (little-endian float32) or f64 (little-endian float64)",
                    quote(name)
                ),
            }),
        }
    }
}

/// Where the times of a table of named columns come from ([`named_columns`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NamedTime {
    /// A time column, its values times `scale` in seconds (the unit its name states, as in
    /// `time_ms`, else s).
    Column {
        /// The column's index.
        index: usize,
        /// Seconds per unit of the column.
        scale: f64,
    },
    /// A sample-index column: the times are its values over the rate.
    Index(usize),
    /// Neither: the row number over the rate.
    Rows,
}

/// The accelerometer and time columns of a table of named columns held by a front-end (a
/// pandas DataFrame), found as the readers find a header's ([`named_columns`]).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedColumns {
    /// The accelerometer's three columns, axes 1, 2, 3.
    pub accel: [usize; 3],
    /// Where the times come from.
    pub time: NamedTime,
}

impl NamedColumns {
    /// The sample times (s) from the time or index column's `values` (empty for
    /// [`NamedTime::Rows`]) and the rate; `None` when the times are the row number (the
    /// rate then serves as it is).
    ///
    /// # Errors
    /// [`Error::InvalidOption`] (`rate_hz`) for a sample index without a positive rate.
    pub fn times(
        &self,
        names: &[String],
        values: &[f64],
        rate_hz: Option<f64>,
    ) -> Result<Option<Vec<f64>>> {
        match self.time {
            NamedTime::Column { scale, .. } => Ok(Some(values.iter().map(|v| v * scale).collect())),
            NamedTime::Rows => Ok(None),
            NamedTime::Index(i) => {
                let Some(rate) = rate_hz else {
                    return Err(Error::InvalidOption {
                        option: "rate_hz".into(),
                        reason: format!(
                            "the DataFrame's column `{}` is a sample index, not a time; give rate_hz= (the sample rate, Hz)",
                            quote(&names[i])
                        ),
                    });
                };
                check_rate(rate)?;
                Ok(Some(values.iter().map(|v| v * (1.0 / rate)).collect()))
            }
        }
    }
}

/// The columns of a table with these `names` (a DataFrame): the accelerometer's
/// (`accel_columns`, else a conventional triple, [`ACCEL_NAMES`]), the time column
/// (`time_column`, else a conventional name, [`TIME_NAMES`], in the unit its name states),
/// else a sample-index column ([`INDEX_NAMES`]), else the row number. Names compare as the
/// readers compare a header's ([`normalise_name`]).
///
/// # Errors
/// [`Error::InvalidOption`] naming `accel_columns` or `time_column` when a named column is not
/// there, or no conventional accelerometer triple is.
pub fn named_columns(
    names: &[String],
    time_column: Option<&str>,
    accel_columns: Option<&[String; 3]>,
) -> Result<NamedColumns> {
    let norm: Vec<String> = names.iter().map(|n| normalise_name(n)).collect();
    let find = |n: &str| norm.iter().position(|h| *h == normalise_name(n));
    let shown = || quote(&names.join(","));
    let missing = |option: &str, what: &str, n: &str| Error::InvalidOption {
        option: option.into(),
        reason: format!(
            "the DataFrame has no {what}`{}`; its columns are `{}`",
            quote(n),
            shown()
        ),
    };
    let accel = match accel_columns {
        Some(c) => {
            let mut idx = [0; 3];
            for (k, n) in c.iter().enumerate() {
                idx[k] = find(n).ok_or_else(|| missing("accel_columns", "column ", n))?;
            }
            idx
        }
        None => ACCEL_NAMES
            .iter()
            .find_map(|t| Some([find(t[0])?, find(t[1])?, find(t[2])?]))
            .ok_or_else(|| Error::InvalidOption {
                option: "accel_columns".into(),
                reason: format!(
                    "no accelerometer columns in the DataFrame (looked for {}); its columns are `{}`; name them with accel_columns=",
                    ACCEL_NAMES.map(|t| t.join(",")).join(" / "),
                    shown()
                ),
            })?,
    };
    let time = match time_column {
        Some(n) => Some(find(n).ok_or_else(|| missing("time_column", "time column ", n))?),
        None => TIME_NAMES.iter().find_map(|n| find(n)),
    };
    let time = match (time, INDEX_NAMES.iter().find_map(|n| find(n))) {
        (Some(i), _) => NamedTime::Column {
            index: i,
            scale: TimeUnit::of_name(&norm[i]).unwrap_or(TimeUnit::S).seconds(),
        },
        (None, Some(i)) => NamedTime::Index(i),
        (None, None) => NamedTime::Rows,
    };
    Ok(NamedColumns { accel, time })
}

/// How to read a recording: the user's choices, every `None` found from the file. The same
/// options serve every format; a choice that does not fit the file's format is refused by name.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct ReadOptions {
    /// The format; `None`: from the file's first bytes, then its extension, else text.
    pub format: Option<FileFormat>,
    /// Text: the delimiter; `None` takes it from the header line (or the first data line).
    pub delimiter: Option<Delimiter>,
    /// Text: lines to skip before the header (or the data); `None` finds the metadata lines.
    pub skip_rows: Option<usize>,
    /// Text: whether there is a header line; `None` decides from the lines themselves.
    pub header: Option<bool>,
    /// The time column; `None` looks for the format's own or a conventional name ([`TIME_NAMES`]).
    pub time_column: Option<Column>,
    /// The unit of the time column; `None`: the format's, the unit its name states (`time_ms`),
    /// else seconds.
    pub time_unit: Option<TimeUnit>,
    /// A sample-index column (times are index / rate); `None` looks for a conventional name
    /// ([`INDEX_NAMES`]) when there is no time column.
    pub index_column: Option<Column>,
    /// The triads to read, accelerometers first; without an accelerometer, one by the format's
    /// own or a conventional triple of names ([`ACCEL_NAMES`]) is read first.
    pub triads: Vec<Triad>,
    /// The gyro's three columns, read after the accelerometers (a triad named `gyro`).
    pub gyro_columns: Option<[Column; 3]>,
    /// Read a gyro triad without naming its columns: the format's own (ULog, MCAP) or a
    /// conventional triple ([`GYRO_NAMES`]).
    pub find_gyro: bool,
    /// Text: a second file of the same session with the same time stamps whose gyro columns
    /// (`gyro_columns`, default 1,2,3) are read in step with the recording.
    pub gyro_file: Option<PathBuf>,
    /// The sample rate (Hz): needed without a time column (and for raw binary), unless the file
    /// states it.
    pub rate_hz: Option<f64>,
    /// MCAP: the topic; ULog: the message (`sensor_accel`, `sensor_combined`, `sensor_accel.1`
    /// for instance 1); MAT and NPZ: the variable. `None`: the only one that fits, else a list.
    pub topic: Option<String>,
    /// Raw binary: values per frame (default 3).
    pub channels: Option<usize>,
    /// Raw binary: the channel of the first of the three accelerometer values (default 0).
    pub first_accel: Option<usize>,
    /// Only these rows of the recording (for every sensor read); `None`: all of them.
    pub rows: Option<RowRange>,
    /// Further columns read beside the triads when the file has them, by name (a table of
    /// poses: its position and direction columns); not a user choice.
    #[serde(skip)]
    pub(crate) extra: Vec<String>,
    /// No time is needed (a table of poses, the rows `apply` corrects): the row number serves.
    #[serde(skip)]
    pub(crate) no_time: bool,
    /// A companion file of a session (a gyro log beside the accelerometer's): only its triads
    /// are read, no accelerometer is looked for.
    #[serde(skip)]
    pub(crate) companion: bool,
}

setters!(ReadOptions {
    format: Option<FileFormat>,
    delimiter: Option<Delimiter>,
    skip_rows: Option<usize>,
    header: Option<bool>,
    time_column: Option<Column>,
    time_unit: Option<TimeUnit>,
    index_column: Option<Column>,
    triads: Vec<Triad>,
    gyro_columns: Option<[Column; 3]>,
    find_gyro: bool,
    gyro_file: Option<PathBuf>,
    rate_hz: Option<f64>,
    topic: Option<String>,
    channels: Option<usize>,
    first_accel: Option<usize>,
    rows: Option<RowRange>
});

impl ReadOptions {
    /// The accelerometers asked for, as the front-ends take them: `columns`, one triple per
    /// accelerometer (one is named `accel`, several `accel1`, `accel2`, ...), or `sensors`,
    /// named triples; both empty: the format's own or conventional columns.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] (`sensors`) when both are given.
    pub fn accelerometers(
        self,
        columns: Vec<[Column; 3]>,
        sensors: Vec<(String, [Column; 3])>,
    ) -> Result<Self> {
        if !columns.is_empty() && !sensors.is_empty() {
            return Err(Error::InvalidOption {
                option: "sensors".into(),
                reason:
                    "give the accelerometers either as `accel_columns` or as `sensors`, not both"
                        .into(),
            });
        }
        let triads = if !sensors.is_empty() {
            sensors
                .into_iter()
                .map(|(n, c)| Triad::accel(&n, c))
                .collect()
        } else if columns.len() == 1 {
            columns
                .into_iter()
                .map(|c| Triad::accel("accel", c))
                .collect()
        } else {
            columns
                .into_iter()
                .enumerate()
                .map(|(i, c)| Triad::accel(&format!("accel{}", i + 1), c))
                .collect()
        };
        Ok(self.triads(triads))
    }

    /// The format as the front-ends take it: `format`, or `binary` (raw frames, f32 or f64).
    ///
    /// # Errors
    /// [`Error::InvalidOption`] (`binary`) when both are given or `binary` is not a raw
    /// binary type.
    pub fn format_or_binary(
        self,
        format: Option<FileFormat>,
        binary: Option<&str>,
    ) -> Result<Self> {
        let Some(b) = binary else {
            return Ok(self.format(format));
        };
        if format.is_some() {
            return Err(Error::InvalidOption {
                option: "binary".into(),
                reason: "give the format either as `binary` (f32 or f64) or as `format`, not both"
                    .into(),
            });
        }
        Ok(self.format(Some(FileFormat::binary(b)?)))
    }

    /// Check the options that need no file: a positive rate, distinct triad names.
    pub fn validate(&self) -> Result<()> {
        if let Some(r) = self.rate_hz {
            check_rate(r)?;
        }
        for (i, t) in self.triads.iter().enumerate() {
            if self.triads[..i].iter().any(|o| o.name == t.name) {
                return Err(Error::InvalidOption {
                    option: "sensor".into(),
                    reason: format!(
                        "the sensor name `{}` is given twice; give each sensor its own name",
                        quote(&t.name)
                    ),
                });
            }
        }
        if self.gyro_columns.is_some() && self.triads.iter().any(|t| t.kind == SensorKind::Gyro) {
            return Err(Error::InvalidOption {
                option: "gyro_columns".into(),
                reason:
                    "the gyro is given twice (as gyro columns and as a gyro triad); give it once"
                        .into(),
            });
        }
        Ok(())
    }

    /// The triads asked for, the gyro of `gyro_columns` appended (not for a companion file).
    pub(crate) fn asked_triads(&self) -> Vec<Triad> {
        let mut t = self.triads.clone();
        if let (Some(g), None) = (&self.gyro_columns, &self.gyro_file) {
            t.push(Triad::gyro("gyro", g.clone()));
        }
        t
    }
}

/// How a recording was read: what the reader found in the file and how it took the time and
/// the triads out of it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Layout {
    /// The file's format.
    pub format: FileFormat,
    /// Text: the delimiter used.
    pub delimiter: Option<Delimiter>,
    /// Text: lines skipped before the header or the data (metadata, blank or `#` lines).
    pub skipped_lines: usize,
    /// The columns' names (normalised), or `None` when the file names none.
    pub header: Option<Vec<String>>,
    /// Text: the 1-based line of the header when it is a `#` comment line.
    pub comment_header_line: Option<usize>,
    /// Values per row.
    pub width: usize,
    /// Text: the 1-based line of the first data row; other formats: 0.
    pub first_data_line: usize,
    /// Text: the metadata lines' key-value pairs, as written; other formats: what the file
    /// states about itself (ULog's info messages, an MCAP's profile).
    pub metadata: Vec<(String, String)>,
    /// The sample rate the file states (Hz).
    pub stated_rate_hz: Option<f64>,
    /// The start time the file states (s).
    pub stated_start_s: Option<f64>,
    /// Where the times come from, in words (`time column \`t\` (s)`, `index column ... at 100 Hz`).
    pub time_source: String,
    /// The time column's unit, when there is one.
    pub time_unit: Option<TimeUnit>,
    /// The rate used to make times (Hz), when there is no time column.
    pub rate_hz: Option<f64>,
    /// The index of the time column or the sample-index column, when there is one.
    pub time_field: Option<usize>,
    /// The triads read, with their resolved column indices.
    pub triads: Vec<(Triad, [usize; 3])>,
    /// Text columns (not numbers) that were not asked for and are ignored.
    pub ignored_columns: Vec<String>,
    /// MAT or NPZ variable, MCAP topic or ULog message read.
    pub table: Option<String>,
    /// What else the file holds (variables with their shapes, topics or messages with their
    /// counts), for the report and for choosing another.
    pub tables: Vec<String>,
    /// The units the format defines for the triads' readings (`m/s²`, `rad/s`), by triad name.
    pub units: Vec<(String, String)>,
    /// What was decided without being asked (a default column set, a topic picked).
    pub notes: Vec<String>,
    /// The further columns of [`ReadOptions`]'s `extra`, where present.
    #[serde(skip)]
    pub(crate) extra: Vec<Option<usize>>,
}

impl Layout {
    /// An empty layout of `format` (the fields are filled in by the reader and `resolve`).
    pub(crate) fn new(format: FileFormat) -> Layout {
        Layout {
            format,
            delimiter: None,
            skipped_lines: 0,
            header: None,
            comment_header_line: None,
            width: 0,
            first_data_line: 0,
            metadata: Vec::new(),
            stated_rate_hz: None,
            stated_start_s: None,
            time_source: String::new(),
            time_unit: None,
            rate_hz: None,
            time_field: None,
            triads: Vec::new(),
            ignored_columns: Vec::new(),
            table: None,
            tables: Vec::new(),
            units: Vec::new(),
            notes: Vec::new(),
            extra: Vec::new(),
        }
    }

    /// What the reader found, in words, one line each (the report's "read as" lines).
    pub fn describe(&self) -> Vec<String> {
        let mut out = Vec::new();
        let header = match (&self.header, self.comment_header_line) {
            (Some(_), Some(l)) => format!("column names from the comment line {l}"),
            (Some(_), None) => "with a header".to_string(),
            (None, _) => "no header".to_string(),
        };
        match self.format {
            FileFormat::Text => out.push(format!(
                "read as {} separated text, {header}, {} columns, data from line {}; times from the {}",
                self.delimiter.map_or("comma", Delimiter::name),
                self.width,
                self.first_data_line,
                self.time_source
            )),
            other => out.push(format!(
                "read as {}{}, {header}, {} columns; times from the {}",
                other.describe(),
                self.table
                    .as_ref()
                    .map_or(String::new(), |t| format!(" (`{}`)", quote(t))),
                self.width,
                self.time_source
            )),
        }
        if self.skipped_lines > 0 {
            out.push(format!(
                "{} line(s) before the {} skipped{}",
                self.skipped_lines,
                if self.header.is_some() {
                    "header"
                } else {
                    "data"
                },
                if self.metadata.is_empty() {
                    String::new()
                } else {
                    format!("; metadata: {}", self.metadata_text())
                }
            ));
        } else if self.format != FileFormat::Text && !self.metadata.is_empty() {
            out.push(format!("the file states: {}", self.metadata_text()));
        }
        if let Some(r) = self.stated_rate_hz {
            out.push(format!("the file states a sample rate of {r} Hz"));
        }
        if let Some(t) = self.stated_start_s {
            out.push(format!("the file states a start time of {t} s"));
        }
        for (t, idx) in &self.triads {
            let names: Vec<String> = idx
                .iter()
                .map(|&i| match &self.header {
                    Some(h) => format!("`{}`", quote(&h[i])),
                    None => format!("column {i}"),
                })
                .collect();
            let unit = self
                .units
                .iter()
                .find(|(n, _)| *n == t.name)
                .map_or(String::new(), |(_, u)| {
                    format!(" in {u} (as the format defines)")
                });
            out.push(format!(
                "{} `{}` from {}{unit}",
                match t.kind {
                    SensorKind::Accelerometer => "accelerometer",
                    SensorKind::Gyro => "gyro",
                },
                quote(&t.name),
                names.join(", ")
            ));
        }
        if !self.ignored_columns.is_empty() {
            out.push(format!(
                "text columns ignored: {}",
                self.ignored_columns
                    .iter()
                    .map(|c| format!("`{}`", quote(c)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if self.tables.len() > 1 {
            out.push(format!(
                "the file also holds: {}",
                self.tables
                    .iter()
                    .take(12)
                    .map(|t| quote(t))
                    .collect::<Vec<_>>()
                    .join("; ")
            ));
        }
        out.extend(self.notes.iter().cloned());
        out
    }

    fn metadata_text(&self) -> String {
        self.metadata
            .iter()
            .take(8)
            .map(|(k, v)| format!("{} = {}", quote(k), quote(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Plausible sample rates (Hz): a time column implying a rate outside is in another unit.
pub const PLAUSIBLE_RATE_HZ: (f64, f64) = (0.1, 1e5);

/// Steps of the time column looked at for the rate's plausibility.
const RATE_STEPS: usize = 64;

/// What a format knows about its own columns: its time column and unit, its triads (ULog's
/// `accelerometer_m_s2[0..2]`, an MCAP Imu's `linear_acceleration.x..z`) and their units.
#[derive(Debug, Clone, Default)]
pub(crate) struct Defaults {
    /// The format's time column and its unit.
    pub time: Option<(String, TimeUnit)>,
    /// The format's accelerometer columns and their unit.
    pub accel: Option<([String; 3], String)>,
    /// The format's gyro columns and their unit.
    pub gyro: Option<([String; 3], String)>,
    /// The sample rate the file states (Hz).
    pub rate_hz: Option<f64>,
    /// The start time the file states (s).
    pub start_s: Option<f64>,
    /// The 1-based line a name's error points to (text: the header's).
    pub line: Option<usize>,
    /// The line of the first data row (text), for index errors.
    pub data_line: Option<usize>,
    /// Whether the names come from a text header (the hints say `--accel-columns`).
    pub text: bool,
}

/// Where the times of a row come from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TimeFrom {
    /// Row number / rate, after a stated start.
    Row(f64, f64),
    /// The value of a sample-index column / rate, after a stated start: (slot, start, rate).
    Index(usize, f64, f64),
    /// The value of a time column times the unit's seconds: (slot, seconds per unit).
    Column(usize, f64),
}

/// Resolve the user's choices against a table's column names (or its width): the triads
/// (accelerometers first; a conventional or the format's accelerometer when none is asked for;
/// the gyro of `gyro_columns` or `find_gyro`), the time column or sample index or rate. Fills
/// the layout's time and triad fields.
pub(crate) fn resolve(
    label: &str,
    layout: &mut Layout,
    options: &ReadOptions,
    defaults: &Defaults,
) -> Result<()> {
    options.validate()?;
    let width = layout.width;
    let header = layout.header.clone();
    let header_line = defaults.line;
    let data_line = defaults.data_line;
    let find_name = |name: &str| -> Result<Option<usize>> {
        let n = normalise_name(name);
        let Some(h) = header.as_ref() else {
            return Ok(None);
        };
        let hits: Vec<usize> = h
            .iter()
            .enumerate()
            .filter(|(_, x)| **x == n)
            .map(|(i, _)| i)
            .collect();
        if hits.len() > 1 {
            return Err(parse_err(
                label,
                header_line,
                None,
                format!(
                    "the column name `{}` appears {} times (columns {}, numbered from 0): the one meant cannot be told; rename the others, or give the column by index",
                    quote(&n),
                    hits.len(),
                    hits.iter()
                        .map(|i| i.to_string())
                        .collect::<Vec<_>>()
                        .join(" and ")
                ),
            ));
        }
        Ok(hits.first().copied())
    };
    // Whether a name is present at all (a duplicated one is refused when it is used).
    let has = |name: &str| -> bool {
        let n = normalise_name(name);
        header.as_ref().is_some_and(|h| h.contains(&n))
    };
    let header_text = || match &header {
        Some(h) if defaults.text => format!("the header has `{}`", quote_header(h)),
        Some(h) => format!("the columns are `{}`", quote_header(h)),
        None if defaults.text => format!("the file has no header and {width} columns"),
        None => format!("the file names no columns and has {width}"),
    };
    let resolve_col = |c: &Column, what: &str| -> Result<usize> {
        match c {
            Column::Index(i) if *i < width => Ok(*i),
            Column::Index(i) => Err(parse_err(
                label,
                data_line,
                None,
                format!(
                    "{what} column index {i} is beyond the {width} columns of a row (indices from 0 to {})",
                    width.saturating_sub(1)
                ),
            )),
            Column::Name(n) => find_name(n)?.ok_or_else(|| {
                let hint = match &header {
                    Some(h) => {
                        let present: Vec<&str> = h.iter().map(|s| s.as_str()).collect();
                        crate::io::columns::suggest_missing(&normalise_name(n), &present)
                    }
                    None => " (give the columns by index from 0)".into(),
                };
                parse_err(
                    label,
                    header_line,
                    None,
                    format!("no {what} column `{}`{hint}; {}", quote(n), header_text()),
                )
            }),
        }
    };
    // The triads: those asked for, an accelerometer found when none is, the gyro.
    let mut triads = options.asked_triads();
    let mut notes = Vec::new();
    if !options.companion && !triads.iter().any(|t| t.kind == SensorKind::Accelerometer) {
        let own = defaults
            .accel
            .as_ref()
            .map(|(c, _)| c.clone())
            .filter(|c| c.iter().all(|n| has(n)));
        let found = own.or_else(|| {
            ACCEL_NAMES
                .iter()
                .find(|names| names.iter().all(|n| has(n)))
                .map(|names| names.map(str::to_string))
        });
        let Some(names) = found else {
            // A conventional triple with all but some of its names: say which are missing, with
            // the near misses.
            if let Some(h) = header.as_ref() {
                let best = ACCEL_NAMES
                    .iter()
                    .max_by_key(|names| names.iter().filter(|n| has(n)).count())
                    .filter(|names| names.iter().filter(|n| has(n)).count() >= 2);
                if let Some(names) = best {
                    let missing: Vec<&str> = names.iter().copied().filter(|n| !has(n)).collect();
                    let others: Vec<&str> = h
                        .iter()
                        .map(|s| s.as_str())
                        .filter(|s| !names.contains(s))
                        .collect();
                    let hints: String = missing
                        .iter()
                        .map(|m| crate::io::columns::suggest_missing(m, &others))
                        .collect();
                    return Err(parse_err(
                        label,
                        header_line,
                        None,
                        format!(
                            "missing column(s) {}{hints} of the accelerometer columns {}; {}; name them with --accel-columns A,B,C (Python: accel_columns=)",
                            missing
                                .iter()
                                .map(|m| format!("`{m}`"))
                                .collect::<Vec<_>>()
                                .join(", "),
                            names.join(","),
                            header_text()
                        ),
                    ));
                }
            }
            return Err(parse_err(
                label,
                header_line,
                None,
                format!(
                    "no accelerometer columns found (looked for a1,a2,a3 / ax,ay,az / acc_x,acc_y,acc_z / accel_x,accel_y,accel_z / acc_1,acc_2,acc_3 / accx,accy,accz); {}; name them{}",
                    header_text(),
                    if header.is_some() {
                        " with --accel-columns A,B,C (Python: accel_columns=)"
                    } else if defaults.text {
                        " by index, for example --time-column 0 --accel-columns 1,2,3"
                    } else {
                        " by index with --accel-columns A,B,C"
                    }
                ),
            ));
        };
        if triads.iter().any(|t| t.kind == SensorKind::Gyro) {
            notes.push(format!(
                "the accelerometer columns were not named: `{}` taken (name others with --accel-columns)",
                names.join(",")
            ));
        }
        triads.insert(0, Triad::accel("accel", names.map(Column::Name)));
    }
    if options.find_gyro
        && !triads.iter().any(|t| t.kind == SensorKind::Gyro)
        && options.gyro_file.is_none()
    {
        let own = defaults
            .gyro
            .as_ref()
            .map(|(c, _)| c.clone())
            .filter(|c| c.iter().all(|n| has(n)));
        let found = own.or_else(|| {
            GYRO_NAMES
                .iter()
                .find(|names| names.iter().all(|n| has(n)))
                .map(|names| names.map(str::to_string))
        });
        let Some(names) = found else {
            return Err(parse_err(
                label,
                header_line,
                None,
                format!(
                    "no gyro columns found (looked for g1,g2,g3 / gx,gy,gz / gyr_x,gyr_y,gyr_z / gyro_x,gyro_y,gyro_z / w1,w2,w3); {}; name them with --gyro-columns A,B,C (Python: gyro_columns=)",
                    header_text()
                ),
            ));
        };
        notes.push(format!(
            "the gyro columns were not named: `{}` taken (name others with --gyro-columns)",
            names.join(",")
        ));
        triads.push(Triad::gyro("gyro", names.map(Column::Name)));
    }
    let mut resolved = Vec::with_capacity(triads.len());
    for t in &triads {
        let what = match t.kind {
            SensorKind::Accelerometer => format!("accelerometer `{}`", quote(&t.name)),
            SensorKind::Gyro => format!("gyro `{}`", quote(&t.name)),
        };
        let idx = [
            resolve_col(&t.columns[0], &what)?,
            resolve_col(&t.columns[1], &what)?,
            resolve_col(&t.columns[2], &what)?,
        ];
        resolved.push((t.clone(), idx));
    }
    // The units the format defines, for the triads on its own columns.
    let mut units = Vec::new();
    for (t, idx) in &resolved {
        let own = match t.kind {
            SensorKind::Accelerometer => defaults.accel.as_ref(),
            SensorKind::Gyro => defaults.gyro.as_ref(),
        };
        if let (Some((cols, unit)), Some(h)) = (own, header.as_ref())
            && idx
                .iter()
                .zip(cols)
                .all(|(&i, c)| h[i] == normalise_name(c))
        {
            units.push((t.name.clone(), unit.clone()));
        }
    }
    // The time: a column, a sample index with a rate, or the row number with a rate.
    let rate = options.rate_hz.or(defaults.rate_hz);
    let own_time = defaults
        .time
        .as_ref()
        .and_then(|(n, u)| find_name(n).ok().flatten().map(|i| (i, *u)));
    let time_col: Option<(usize, Option<TimeUnit>)> = match &options.time_column {
        _ if options.no_time => None,
        Some(c) => Some((resolve_col(c, "time")?, None)),
        None if options.index_column.is_some() => None,
        None => match own_time {
            Some((i, u)) => Some((i, Some(u))),
            None => {
                let mut found = None;
                for n in TIME_NAMES {
                    if let Some(i) = find_name(n)? {
                        found = Some((i, None));
                        break;
                    }
                }
                found
            }
        },
    };
    let index_col = match (&options.index_column, time_col) {
        _ if options.no_time => None,
        (Some(c), _) => Some(resolve_col(c, "sample-index")?),
        (None, Some(_)) => None,
        (None, None) => {
            let mut found = None;
            for n in INDEX_NAMES {
                if let Some(i) = find_name(n)? {
                    found = Some(i);
                    break;
                }
            }
            found
        }
    };
    let name_of = |i: usize| -> String {
        header
            .as_ref()
            .map_or_else(|| format!("{i}"), |h| format!("`{}`", quote(&h[i])))
    };
    let stated = |given: bool| {
        if given {
            ""
        } else {
            " (the rate the file states)"
        }
    };
    let (time_source, time_unit, rate_used, field) = match (time_col, index_col) {
        (Some((t, own_unit)), _) => {
            let unit = options
                .time_unit
                .or(own_unit)
                .or_else(|| header.as_ref().and_then(|h| TimeUnit::of_name(&h[t])))
                .unwrap_or(TimeUnit::S);
            (
                format!("time column {} ({})", name_of(t), unit.name()),
                Some(unit),
                None,
                Some(t),
            )
        }
        (None, Some(i)) => {
            let r = rate.ok_or_else(|| {
                parse_err(
                    label,
                    header_line,
                    None,
                    format!(
                        "the column {} is a sample index, not a time; give the sample rate (--rate HZ)",
                        name_of(i)
                    ),
                )
            })?;
            (
                format!(
                    "sample-index column {} at {} Hz{}",
                    name_of(i),
                    check_rate(r)?,
                    stated(options.rate_hz.is_some())
                ),
                None,
                Some(r),
                Some(i),
            )
        }
        (None, None) if options.no_time => (
            "row number (no time needed)".to_string(),
            None,
            Some(1.0),
            None,
        ),
        (None, None) => {
            let r = rate.ok_or_else(|| {
                parse_err(
                    label,
                    header_line,
                    None,
                    format!(
                        "no time column (t, time, time_s, timestamp) and no sample rate; {}; give the rate (--rate HZ) or the time column (--time-column NAME or INDEX)",
                        header_text()
                    ),
                )
            })?;
            (
                format!(
                    "row number at {} Hz{}",
                    check_rate(r)?,
                    stated(options.rate_hz.is_some())
                ),
                None,
                Some(r),
                None,
            )
        }
    };
    layout.stated_rate_hz = layout.stated_rate_hz.or(defaults.rate_hz);
    layout.stated_start_s = layout.stated_start_s.or(defaults.start_s);
    layout.time_source = time_source;
    layout.time_unit = time_unit;
    layout.rate_hz = rate_used;
    layout.time_field = field;
    let mut extra = Vec::with_capacity(options.extra.len());
    for n in &options.extra {
        extra.push(find_name(n)?);
    }
    layout.extra = extra;
    layout.triads = resolved;
    layout.units = units;
    layout.notes.extend(notes);
    Ok(())
}

impl Layout {
    /// The columns a reader fills per row, in slot order: the triads' (three each), then the
    /// time or sample-index column when there is one.
    pub(crate) fn selection(&self) -> Vec<usize> {
        let mut s: Vec<usize> = self.triads.iter().flat_map(|(_, i)| *i).collect();
        s.extend(self.extra.iter().flatten());
        s.extend(self.time_field);
        s
    }

    /// Where the times come from, in terms of the selection's slots.
    pub(crate) fn time_from(&self) -> TimeFrom {
        let slot = self.triads.len() * 3 + self.extra.iter().flatten().count();
        let start = self.stated_start_s.unwrap_or(0.0);
        match (self.time_unit, self.rate_hz, self.time_field) {
            (Some(u), _, Some(_)) => TimeFrom::Column(slot, u.seconds()),
            (None, Some(r), Some(_)) => TimeFrom::Index(slot, start, r),
            (_, Some(r), _) => TimeFrom::Row(start, r),
            _ => TimeFrom::Row(0.0, 1.0),
        }
    }
}

/// The rows of a table, as a format reads them: the selected columns of each row, in slot order.
pub(crate) trait Rows {
    /// Read the next row's selected values into `out`; `Ok(false)` at the end.
    fn next_row(&mut self, out: &mut [f64]) -> Result<bool>;
    /// The value of slot `k` of the row just read as a whole number, when it is one too large
    /// for an f64 to hold exactly (integer time stamps in ns).
    fn exact(&self, _k: usize) -> Option<i64> {
        None
    }
    /// The 1-based line (text) or row number of the row just read, for messages.
    fn place(&self) -> Option<usize>;
}

/// A table being read: its layout, its rows and the time checks, handing out one sample (its
/// time and triads) at a time.
pub(crate) struct Table<'r> {
    pub(crate) label: String,
    pub(crate) layout: Layout,
    rows: Box<dyn Rows + 'r>,
    time: TimeFrom,
    values: Vec<f64>,
    row: usize,
    tc: TimeCheck,
    int_base: Option<i64>,
    steps: Vec<f64>,
    prev_t: f64,
    rate_checked: bool,
}

impl<'r> Table<'r> {
    /// A table over `rows`, which fill [`Layout::selection`] per row.
    pub(crate) fn new(label: String, layout: Layout, rows: Box<dyn Rows + 'r>) -> Table<'r> {
        let slots = layout.selection().len();
        Table {
            time: layout.time_from(),
            label,
            layout,
            rows,
            values: vec![0.0; slots.max(1)],
            row: 0,
            tc: TimeCheck { last: None },
            int_base: None,
            steps: Vec::new(),
            prev_t: f64::NAN,
            rate_checked: false,
        }
    }

    /// The further columns of the row just read (`None` where the file has none).
    pub(crate) fn extras(&self) -> Vec<Option<f64>> {
        let mut k = self.layout.triads.len() * 3;
        self.layout
            .extra
            .iter()
            .map(|e| {
                e.map(|_| {
                    k += 1;
                    self.values[k - 1]
                })
            })
            .collect()
    }

    /// The 1-based line (text) or row number of the row just read.
    pub(crate) fn place(&self) -> Option<usize> {
        self.rows.place()
    }

    /// Rows read so far.
    pub(crate) fn rows_read(&self) -> usize {
        self.row
    }

    /// An error at the current row.
    pub(crate) fn err(&self, message: String) -> Error {
        parse_err(&self.label, self.rows.place(), None, message)
    }

    /// The next sample: its time (s), the triads written into `out`; `None` at the end.
    pub(crate) fn next(&mut self, out: &mut [[f64; 3]]) -> Result<Option<f64>> {
        if !self.rows.next_row(&mut self.values)? {
            return Ok(None);
        }
        let n = self.layout.triads.len();
        for (k, o) in out.iter_mut().enumerate().take(n) {
            *o = [
                self.values[3 * k],
                self.values[3 * k + 1],
                self.values[3 * k + 2],
            ];
        }
        let t = match self.time {
            // index × (1 / rate), exactly as the binary and in-memory readers make times.
            TimeFrom::Row(start, rate) => start + self.row as f64 * (1.0 / rate),
            TimeFrom::Index(k, start, rate) => start + self.exact(k) * (1.0 / rate),
            TimeFrom::Column(k, scale) => self.exact(k) * scale,
        };
        if !matches!(self.time, TimeFrom::Row(..)) {
            if !t.is_finite() {
                return Err(self.err(format!(
                    "the time {t} is not finite ({})",
                    self.layout.time_source
                )));
            }
            self.tc.check(t, &self.label, self.rows.place())?;
            self.check_rate_step(t)?;
        }
        self.row += 1;
        Ok(Some(t))
    }

    /// The value of slot `k`, exact for whole numbers: relative to the first row's, plus the
    /// first row's.
    fn exact(&mut self, k: usize) -> f64 {
        let parsed = self.values[k];
        if parsed.abs() < 9.0e15 {
            return parsed;
        }
        match (self.rows.exact(k), self.int_base) {
            // In i128: two i64 time stamps can be further apart than an i64 holds.
            (Some(v), Some(b)) => b as f64 + (i128::from(v) - i128::from(b)) as f64,
            (Some(v), None) => {
                self.int_base = Some(v);
                v as f64
            }
            (None, _) => parsed,
        }
    }

    fn check_rate_step(&mut self, t: f64) -> Result<()> {
        if self.rate_checked {
            return Ok(());
        }
        if self.row > 0 {
            self.steps.push(t - self.prev_t);
        }
        self.prev_t = t;
        if self.steps.len() >= RATE_STEPS {
            self.rate_verdict()?;
        }
        Ok(())
    }

    /// The plausibility of the rate the time column implies: the median step of the first rows.
    fn rate_verdict(&mut self) -> Result<()> {
        self.rate_checked = true;
        if self.steps.is_empty() {
            return Ok(());
        }
        let mut s = std::mem::take(&mut self.steps);
        s.sort_by(|a, b| a.total_cmp(b));
        let step = s[s.len() / 2];
        let TimeFrom::Column(_, scale) = self.time else {
            return Ok(());
        };
        let rate = 1.0 / step;
        let (lo, hi) = PLAUSIBLE_RATE_HZ;
        if rate >= lo && rate <= hi {
            return Ok(());
        }
        let unit = self.layout.time_unit.unwrap_or(TimeUnit::S);
        let raw_step = step / scale;
        let likely = TimeUnit::ALL
            .iter()
            .copied()
            .filter(|u| {
                let r = 1.0 / (raw_step * u.seconds());
                r >= lo && r <= hi
            })
            .min_by(|a, b| {
                let ra = (1.0 / (raw_step * a.seconds())).log10() - 2.0;
                let rb = (1.0 / (raw_step * b.seconds())).log10() - 2.0;
                ra.abs().total_cmp(&rb.abs())
            });
        let hint = match likely {
            Some(u) => format!(
                "the times are probably in {} (that gives {:.4} Hz); give --time-unit {}",
                u.name(),
                1.0 / (raw_step * u.seconds()),
                u.name()
            ),
            None => "check the time column and its unit (--time-unit s|ms|us|ns)".into(),
        };
        Err(parse_err(
            &self.label,
            None,
            None,
            format!(
                "the {} implies a sample rate of {rate:.4e} Hz (median step {raw_step} {}), outside the plausible {lo} Hz to {hi:.0} Hz: {hint}",
                self.layout.time_source,
                unit.name()
            ),
        ))
    }

    /// At the end of the table: the rate check of a short one.
    pub(crate) fn finish(&mut self) -> Result<()> {
        if !self.rate_checked && !matches!(self.time, TimeFrom::Row(..)) {
            self.rate_verdict()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn a_dataframes_columns_are_found_as_a_headers() {
        let n = names(&["Time_ms", "AX", "ay", "az", "label"]);
        let found = named_columns(&n, None, None).unwrap();
        assert_eq!(found.accel, [1, 2, 3]);
        assert_eq!(
            found.time,
            NamedTime::Column {
                index: 0,
                scale: 1e-3
            }
        );
        assert_eq!(
            found.times(&n, &[0.0, 10.0], None).unwrap(),
            Some(vec![0.0, 0.01])
        );
        let n = names(&["n_samples", "x", "y", "z"]);
        let cols = ["x", "y", "z"].map(String::from);
        let found = named_columns(&n, None, Some(&cols)).unwrap();
        assert_eq!(found.time, NamedTime::Index(0));
        assert_eq!(
            found.times(&n, &[0.0, 50.0], Some(100.0)).unwrap(),
            Some(vec![0.0, 0.5])
        );
        let e = found.times(&n, &[0.0], None).unwrap_err().to_string();
        assert!(
            e.contains(
                "the DataFrame's column `n_samples` is a sample index, not a time; give rate_hz="
            ),
            "{e}"
        );
        let e = found.times(&n, &[0.0], Some(-1.0)).unwrap_err().to_string();
        assert!(e.contains("positive number of Hz"), "{e}");
        let e = named_columns(&n, None, None).unwrap_err().to_string();
        assert!(
            e.contains("no accelerometer columns in the DataFrame (looked for a1,a2,a3 / ax,ay,az"),
            "{e}"
        );
        assert!(e.contains("its columns are `n_samples,x,y,z`"), "{e}");
        let e = named_columns(&n, Some("t"), Some(&cols))
            .unwrap_err()
            .to_string();
        assert!(e.contains("the DataFrame has no time column `t`"), "{e}");
        let rows = named_columns(&names(&["a1", "a2", "a3"]), None, None).unwrap();
        assert_eq!(rows.time, NamedTime::Rows);
        assert_eq!(rows.times(&n, &[], Some(10.0)).unwrap(), None);
    }

    #[test]
    fn the_front_ends_choices_are_decided_here() {
        let cols = [Column::Index(1), Column::Index(2), Column::Index(3)];
        let one = ReadOptions::default()
            .accelerometers(vec![cols.clone()], Vec::new())
            .unwrap();
        assert_eq!(one.triads[0].name, "accel");
        let two = ReadOptions::default()
            .accelerometers(vec![cols.clone(), cols.clone()], Vec::new())
            .unwrap();
        assert_eq!(two.triads[1].name, "accel2");
        let e = ReadOptions::default()
            .accelerometers(vec![cols.clone()], vec![("imu".into(), cols)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("either as `accel_columns` or as `sensors`, not both"),
            "{e}"
        );
        let f = ReadOptions::default()
            .format_or_binary(None, Some("F64"))
            .unwrap();
        assert_eq!(f.format, Some(FileFormat::F64));
        let e = ReadOptions::default()
            .format_or_binary(Some(FileFormat::Text), Some("f32"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("either as `binary` (f32 or f64) or as `format`, not both"),
            "{e}"
        );
        let e = FileFormat::binary("int16").unwrap_err().to_string();
        assert!(e.contains("unknown binary type `int16`; choose f32"), "{e}");
    }
}
