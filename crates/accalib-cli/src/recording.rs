//! The command-line side of continuous recordings (issue 6), shared by `segments` and
//! `calibrate --raw`: the reader, detector and raw-unit flags turned into the core's
//! [`RecordingSource`], [`SegmentOptions`] and [`RawUnits`], the plan choice (`NAME|FILE|auto`),
//! the detection spinner on stderr, and the segment, coverage and notes tables. Every number
//! comes from [`accalib_core::recording`].
//!
//! Entry points: [`ReaderArgs`], [`DetectorArgs`], [`UnitsArgs`], [`plan_choice`],
//! [`detection_progress`], [`render_reading`], [`render_segments`], [`render_matching`].

use crate::error::{CliError, Context, Result};
use crate::render::{Align, Table, sci};
use accalib_core::PlanChoice;
use accalib_core::recording::{
    Column, Delimiter, FileFormat, Intervals, ReadOptions, RecordingSource, RowRange, TimeUnit,
    source_for_path,
};
use accalib_core::recording::{
    Matched, Progress, RawUnits, SegmentOptions, SegmentStatus, Segmentation,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// A core parse error as the flag parser's message.
fn reason(e: accalib_core::Error) -> String {
    match e {
        accalib_core::Error::InvalidOption { reason, .. } => reason,
        other => other.to_string(),
    }
}

/// Three comma-separated columns, names or indices from 0 (`ax,ay,az` or `1,2,3`).
fn three_columns(s: &str) -> std::result::Result<[Column; 3], String> {
    accalib_core::recording::parse_columns(s).map_err(reason)
}

/// `NAME=A,B,C`: a named accelerometer and its three columns.
fn sensor(s: &str) -> std::result::Result<(String, [Column; 3]), String> {
    let Some((name, cols)) = s.split_once('=') else {
        return Err(format!(
            "expected NAME=A,B,C (a sensor name and its three columns, names or indices), got `{s}`"
        ));
    };
    let name = name.trim();
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(format!(
            "the sensor name `{name}` must be letters, digits, `_` or `-` (it goes into the output file names)"
        ));
    }
    Ok((name.to_string(), three_columns(cols)?))
}

/// Three comma-separated finite numbers.
pub fn three_numbers(s: &str) -> std::result::Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers (`X,Y,Z`), got `{s}`"
        ));
    }
    let mut v = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = crate::args::finite(p)?;
    }
    Ok(v)
}

fn column(s: &str) -> std::result::Result<Column, String> {
    s.parse::<Column>().map_err(|e| e.to_string())
}

fn delimiter(s: &str) -> std::result::Result<Delimiter, String> {
    s.parse::<Delimiter>().map_err(reason)
}

fn time_unit(s: &str) -> std::result::Result<TimeUnit, String> {
    s.parse::<TimeUnit>().map_err(reason)
}

fn file_format(s: &str) -> std::result::Result<FileFormat, String> {
    s.parse::<FileFormat>().map_err(reason)
}

fn row_range(s: &str) -> std::result::Result<RowRange, String> {
    s.parse::<RowRange>().map_err(reason)
}

fn binary_type(s: &str) -> std::result::Result<FileFormat, String> {
    FileFormat::binary(s).map_err(reason)
}

/// How to read a recording: the format from the file itself (delimited text, raw binary,
/// MATLAB MAT v5, NumPy .npy/.npz, ROS 2 bags in MCAP, PX4 ULog), the columns, topic and time
/// from the file or these flags; the core decides (docs/method.md 8.1).
#[derive(Debug, Clone, Default, clap::Args)]
#[command(next_help_heading = "Recording")]
pub struct ReaderArgs {
    /// The file's format: text, f32, f64, mat, npy, npz, mcap or ulog. Default: from its first
    /// bytes, then its extension, else text.
    #[arg(long, value_name = "NAME", value_parser = file_format)]
    pub format: Option<FileFormat>,

    /// MCAP: the sensor_msgs/msg/Imu topic (default: the only one; several are listed); ULog:
    /// the message (default sensor_accel, or sensor_combined with a gyro; sensor_accel.1 for
    /// instance 1); MAT and NPZ: the variable.
    #[arg(long, value_name = "NAME")]
    pub topic: Option<String>,

    /// The time column, by name or index from 0. Default: the format's own (ULog timestamp,
    /// MCAP header stamp), else the first of t, time, time_s, timestamp, t_s, seconds, time_ms;
    /// without one, a sample-index column (n_samples, sample, index) or the row number, with
    /// --rate.
    #[arg(long, value_name = "NAME|INDEX", value_parser = column)]
    pub time_column: Option<Column>,

    /// The unit of the time column (default: the format's, the unit its name states, as in
    /// time_ms, else s). Integer time stamps are read exactly.
    #[arg(long, value_name = "s|ms|us|ns", value_parser = time_unit)]
    pub time_unit: Option<TimeUnit>,

    /// A sample-index column (times are index / --rate), by name or index.
    #[arg(long, value_name = "NAME|INDEX", value_parser = column)]
    pub index_column: Option<Column>,

    /// The three accelerometer columns (names or indices from 0; binary: channel indices).
    /// Give it more than once for several accelerometers in one file (named accel1, accel2,
    /// ...; or use --sensor). Default: the format's own (MCAP linear_acceleration, ULog
    /// accelerometer_m_s2 or x,y,z), else a1,a2,a3, ax,ay,az, acc_x,acc_y,acc_z,
    /// accel_x,accel_y,accel_z, acc_1,acc_2,acc_3 or accx,accy,accz; other columns (text ones too)
    /// are ignored.
    #[arg(long, value_name = "A,B,C", value_parser = three_columns, action = clap::ArgAction::Append)]
    pub accel_columns: Vec<[Column; 3]>,

    /// A named accelerometer and its columns, NAME=A,B,C; more than once for several
    /// accelerometers in one file: one calibration each from one reading of the file, written
    /// to OUT.NAME.json for -o OUT.json.
    #[arg(long, value_name = "NAME=A,B,C", value_parser = sensor, action = clap::ArgAction::Append, conflicts_with = "accel_columns")]
    pub sensor: Vec<(String, [Column; 3])>,

    /// The three gyro columns (names or indices), read alongside (for the gyro stage). Without
    /// --accel-columns the accelerometer is found by its conventional names.
    #[arg(long, value_name = "A,B,C", value_parser = three_columns)]
    pub gyro_columns: Option<[Column; 3]>,

    /// Text: a second file of the same session with the same time stamps (imu_tk's gyro log
    /// beside its accelerometer log), read row by row with the recording; its gyro columns are
    /// --gyro-columns (default 1,2,3), its time column the same as the recording's.
    #[arg(long, value_name = "FILE")]
    pub gyro_file: Option<PathBuf>,

    /// Text: the delimiter. Default: found from the first data rows and the header line (a
    /// tab, else a semicolon, else a comma, else runs of spaces).
    #[arg(long, value_name = "comma|semicolon|tab|whitespace", value_parser = delimiter)]
    pub delimiter: Option<Delimiter>,

    /// Text: skip this many lines before the header (or the data). Default: metadata lines
    /// (`Fs,100`, `Initialization time,36.5`) are found by themselves, and a rate or start
    /// time they state is used when --rate is not given.
    #[arg(long, value_name = "N")]
    pub skip_rows: Option<usize>,

    /// Text: the file has no header line (default: decided from the lines; a file whose first
    /// line is numeric has none, and its columns are given by index; a `#` comment line with
    /// as many names as the rows have fields is a header).
    #[arg(long)]
    pub no_header: bool,

    /// The sample rate (Hz): required for a binary recording and for text without a time
    /// column (unless a metadata line states it).
    #[arg(long, value_name = "HZ", value_parser = crate::args::positive)]
    pub rate: Option<f64>,

    /// Read raw little-endian binary of this type (interleaved frames of --channels values);
    /// the same as --format f32|f64. Also chosen by the extension .f32 or .f64 (.bin needs it).
    #[arg(long, value_name = "f32|f64", value_parser = binary_type, conflicts_with = "format")]
    pub binary: Option<FileFormat>,

    /// Binary: values per frame (default 3).
    #[arg(long, value_name = "N")]
    pub channels: Option<usize>,

    /// Binary: index (from 0) of the first of the three accelerometer channels in a frame
    /// (default 0).
    #[arg(long, value_name = "K")]
    pub first_accel: Option<usize>,

    /// Use only these rows of the recording, A..B (row numbers from 0, end excluded) or
    /// percentages (`..60%` uses the first 60 %); for both sensors with a gyro.
    #[arg(long, value_name = "A..B", value_parser = row_range)]
    pub rows: Option<RowRange>,

    /// Use imucal's section list (its `*_session_list.json`, or the CSV form) as the static
    /// intervals instead of detecting them: start and end samples (row numbers from 0, end
    /// excluded) of x_p, x_a, y_p, y_a, z_p, z_a (which imply plan six when --plan is not
    /// given); the rotations x_rot, y_rot, z_rot are read and kept for the gyro stage.
    #[arg(long, value_name = "FILE", conflicts_with = "segments")]
    pub sections: Option<PathBuf>,

    /// Use these static intervals instead of detecting them: the output of `accalib segments
    /// --json`, edited by hand (move, delete or add entries with start_s and end_s; a status
    /// "rejected" drops one). Means are recomputed from the recording.
    #[arg(long, value_name = "FILE")]
    pub segments: Option<PathBuf>,
}

impl ReaderArgs {
    /// The user's choices as the core takes them; `find_gyro`: read a gyro by its
    /// conventional columns when none are named (the gyro stage is asked for).
    pub fn options(&self, find_gyro: bool) -> ReadOptions {
        ReadOptions::default()
            .format(self.format.or(self.binary))
            .topic(self.topic.clone())
            .delimiter(self.delimiter)
            .skip_rows(self.skip_rows)
            .header(self.no_header.then_some(false))
            .time_column(self.time_column.clone())
            .time_unit(self.time_unit)
            .index_column(self.index_column.clone())
            .gyro_columns(self.gyro_columns.clone())
            .find_gyro(find_gyro)
            .gyro_file(self.gyro_file.clone())
            .rate_hz(self.rate)
            .channels(self.channels)
            .first_accel(self.first_accel)
            .rows(self.rows)
            .accelerometers(self.accel_columns.clone(), self.sensor.clone())
            .expect("clap refuses --accel-columns with --sensor (invariant)")
    }

    /// Where the static intervals come from: the annotation file, or detection.
    pub fn intervals(&self, detector: &DetectorArgs) -> Result<Intervals> {
        Intervals::from_files(
            self.sections.as_deref(),
            self.segments.as_deref(),
            detector.options(),
        )
        .context(|| "cannot read the static intervals".into())
    }

    /// Every input file the reader opens (for the output-is-not-an-input check).
    pub fn inputs<'a>(&'a self, recordings: &[&'a Path]) -> Vec<&'a Path> {
        let mut v: Vec<&Path> = recordings.to_vec();
        v.extend(self.gyro_file.as_deref());
        v.extend(self.sections.as_deref());
        v.extend(self.segments.as_deref());
        v
    }

    /// The core's source for the recording at `path`, cut to `--rows` when given: the core
    /// decides how a path is read ([`source_for_path`], as for Python); its refusals are said
    /// here in the flags' words.
    pub fn source(&self, path: &Path, find_gyro: bool) -> Result<RecordingSource<'static>> {
        source_for_path(path, &self.options(find_gyro)).map_err(|e| flag_error(e, path))
    }

    /// [`ReaderArgs::source`] with every row (a hold-out cuts its own).
    pub fn whole_source(&self, path: &Path, find_gyro: bool) -> Result<RecordingSource<'static>> {
        source_for_path(path, &self.options(find_gyro).rows(None)).map_err(|e| flag_error(e, path))
    }
}

/// The core's option names (the fields of [`ReadOptions`]) as the command line's flags.
const FLAGS: [(&str, &str); 17] = [
    ("format", "--format"),
    ("binary", "--binary"),
    ("accel_columns", "--accel-columns"),
    ("sensors", "--sensor"),
    ("topic", "--topic"),
    ("delimiter", "--delimiter"),
    ("skip_rows", "--skip-rows"),
    ("header", "--no-header"),
    ("time_column", "--time-column"),
    ("time_unit", "--time-unit"),
    ("index_column", "--index-column"),
    ("gyro_columns", "--gyro-columns"),
    ("gyro_file", "--gyro-file"),
    ("rate_hz", "--rate"),
    ("channels", "--channels"),
    ("first_accel", "--first-accel"),
    ("rows", "--rows"),
];

/// A refusal of the core in the command line's words: its option names (the fields of
/// [`ReadOptions`]) said as the flags.
fn flag_error(e: accalib_core::Error, path: &Path) -> CliError {
    let shown = path.display();
    let accalib_core::Error::InvalidOption { option, reason } = &e else {
        return CliError::Input(e.to_string());
    };
    // The one refusal said otherwise than the core's words.
    if option == "rate_hz" && reason.contains("raw binary") {
        return CliError::Input(format!(
            "`{shown}` is a raw binary recording, which has no time column; give the sample rate with --rate HZ"
        ));
    }
    let mut text = e.to_string();
    for (field, flag) in FLAGS {
        text = text.replace(&format!("`{field}`"), flag);
    }
    CliError::Input(text)
}

/// What the reader found in a recording (format, delimiter, header, metadata, time source,
/// columns), as report lines; empty for arrays and raw binary.
pub fn render_reading(source: &RecordingSource<'_>) -> String {
    let Ok(info) = accalib_core::recording::inspect(source) else {
        return String::new();
    };
    let mut s = String::new();
    for l in &info.layouts {
        for line in l.describe() {
            let _ = writeln!(s, "  {line}");
        }
    }
    s
}

fn defaults() -> SegmentOptions {
    SegmentOptions::default()
}

/// The static-interval detector's options.
#[derive(Debug, Clone, clap::Args)]
#[command(next_help_heading = "Static-interval detection")]
pub struct DetectorArgs {
    /// Window length (s) of the moving spread.
    #[arg(long, value_name = "S", default_value_t = defaults().window_s, value_parser = crate::args::positive)]
    pub window: f64,

    /// A window is static when its spread is at most K noise floors.
    #[arg(long, value_name = "K", default_value_t = defaults().threshold, value_parser = crate::args::positive)]
    pub threshold: f64,

    /// The shortest static interval kept (s), after trimming.
    #[arg(long, value_name = "S", default_value_t = defaults().min_dwell_s, value_parser = crate::args::positive)]
    pub min_dwell: f64,

    /// Trimmed from both ends of each static interval (s) at least; the settling the data show
    /// beyond it is trimmed too (docs/method.md 4.8), unless --fixed-trim.
    #[arg(long, value_name = "S", default_value_t = defaults().trim_s, value_parser = crate::args::non_negative)]
    pub trim: f64,

    /// Trim exactly --trim from each end of a static interval, not the settling the data show.
    #[arg(long)]
    pub fixed_trim: bool,

    /// The initial rest (s) that gives the noise floor; when it is not quiet, a quantile of all
    /// window spreads is used instead (--floor-quantile).
    #[arg(long, value_name = "S", default_value_t = defaults().initial_rest_s, value_parser = crate::args::positive)]
    pub initial_rest: f64,

    /// The quantile of window spreads taken as the noise floor without an initial rest.
    #[arg(long, value_name = "Q", default_value_t = defaults().floor_quantile, value_parser = crate::args::positive)]
    pub floor_quantile: f64,

    /// An interval whose total spread exceeds this many thresholds is rejected as drifting.
    #[arg(long, value_name = "F", default_value_t = defaults().drift_factor, value_parser = crate::args::positive)]
    pub drift_factor: f64,
}

impl DetectorArgs {
    /// The core's options (validated by the core).
    pub fn options(&self) -> SegmentOptions {
        SegmentOptions::default()
            .window_s(self.window)
            .threshold(self.threshold)
            .min_dwell_s(self.min_dwell)
            .trim_s(self.trim)
            .initial_rest_s(self.initial_rest)
            .floor_quantile(self.floor_quantile)
            .drift_factor(self.drift_factor)
            .trim_by_data(!self.fixed_trim)
    }
}

/// How the readings' units relate to the method's range.
#[derive(Debug, Clone, clap::Args)]
#[command(next_help_heading = "Raw units")]
pub struct UnitsArgs {
    /// Nominal offset per axis (input unit) subtracted before calibrating (ADC zero counts).
    #[arg(long, value_name = "X,Y,Z", value_parser = three_numbers, allow_hyphen_values = true, requires = "raw_scale")]
    pub raw_offset: Option<[f64; 3]>,

    /// Nominal input units per g' (counts per g), common to the three axes; g' is then this
    /// value and --g is not used.
    #[arg(long, value_name = "S", value_parser = crate::args::positive)]
    pub raw_scale: Option<f64>,

    /// Fit a coarse offset per axis and a common scale from the segment means (readings in ADC
    /// counts or with large offsets). Without any raw-unit flag, readings are taken to be in
    /// the unit of --g, unless they clearly are not (then the coarse fit is used).
    #[arg(long, conflicts_with_all = ["raw_offset", "raw_scale"])]
    pub raw_auto: bool,
}

impl UnitsArgs {
    /// The core's raw-unit choice.
    pub fn units(&self) -> RawUnits {
        match (self.raw_auto, self.raw_scale) {
            (true, _) => RawUnits::Auto,
            (false, Some(scale)) => RawUnits::Nominal {
                offset: self.raw_offset.unwrap_or([0.0; 3]),
                scale,
            },
            (false, None) => RawUnits::Physical,
        }
    }
}

/// `auto` (the data's own directions) or a plan name or file.
pub fn plan_choice(name: &str) -> Result<PlanChoice> {
    accalib_core::io::read_plan_choice(name).context(|| format!("cannot use the plan `{name}`"))
}

/// The name of a plan choice.
pub fn plan_name(plan: &PlanChoice) -> String {
    plan.name().to_string()
}

/// A spinner on stderr for the two detection passes (hidden unless stderr is a terminal) and
/// the callback that drives it.
pub fn detection_progress(label: &str) -> (ProgressBar, impl FnMut(Progress)) {
    let bar = if std::io::stderr().is_terminal() {
        let style = ProgressStyle::with_template(
            "{spinner} {msg}: {human_pos} samples read ({per_sec}, {elapsed})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_spinner());
        ProgressBar::new_spinner().with_style(style)
    } else {
        ProgressBar::hidden()
    };
    let label = label.to_string();
    let driven = bar.clone();
    let mut pass = 0u8;
    let callback = move |p: Progress| {
        if p.pass != pass {
            pass = p.pass;
            let what = if p.pass == 1 {
                "noise floor"
            } else {
                "segments"
            };
            driven.reset();
            driven.set_message(format!("{label}: pass {} of 2 ({what})", p.pass));
        }
        driven.set_position(p.samples as u64);
        driven.tick();
    };
    (bar, callback)
}

fn status_text(status: &SegmentStatus) -> String {
    match status {
        SegmentStatus::Kept => "kept".into(),
        SegmentStatus::Rejected(reason) => format!("rejected: {reason}"),
    }
}

/// The segment table (every candidate) and the detector's summary.
pub fn render_segments(seg: &Segmentation) -> String {
    let mut s = String::new();
    let mut t = Table::new(&[
        ("segment", Align::Right),
        ("start s", Align::Right),
        ("end s", Align::Right),
        ("samples", Align::Right),
        ("mean_1", Align::Right),
        ("mean_2", Align::Right),
        ("mean_3", Align::Right),
        ("spread_1", Align::Right),
        ("spread_2", Align::Right),
        ("spread_3", Align::Right),
        ("position", Align::Right),
        ("status", Align::Left),
    ]);
    for g in &seg.segments {
        let mut row = vec![
            g.index.to_string(),
            format!("{:.2}", g.start_s),
            format!("{:.2}", g.end_s),
            g.samples.to_string(),
        ];
        row.extend(g.mean.iter().map(|v| sci(*v, 6)));
        row.extend(g.spread.iter().map(|v| sci(*v, 2)));
        row.push(g.position.map_or_else(|| "-".into(), |p| p.to_string()));
        row.push(status_text(&g.status));
        t.row(row);
    }
    if seg.segments.is_empty() {
        let _ = writeln!(s, "  no candidate static interval");
    } else {
        s.push_str(&t.render(2));
    }
    let _ = writeln!(s, "  detector: {}", seg.summary());
    s
}

/// Coverage (the segments averaged into each position), the raw units and the notes.
pub fn render_matching(m: &Matched) -> String {
    let mut s = String::new();
    let mut t = Table::new(&[("position", Align::Right), ("segments", Align::Left)]);
    for (k, segs) in m.coverage.iter().enumerate() {
        let list: Vec<String> = segs.iter().map(|i| i.to_string()).collect();
        t.row(vec![(k + 1).to_string(), list.join(", ")]);
    }
    s.push_str(&t.render(2));
    let _ = writeln!(
        s,
        "  offset subtracted [{}, {}, {}] (input unit); g' = {} input units",
        sci(m.offset[0], 6),
        sci(m.offset[1], 6),
        sci(m.offset[2], 6),
        m.g
    );
    if m.notes.is_empty() {
        let _ = writeln!(s, "  notes: none");
    } else {
        for n in &m.notes {
            let _ = writeln!(s, "  note: {n}");
        }
    }
    if let Some(f) = m.plan_factors.as_ref().and_then(|b| b.factors()) {
        let _ = writeln!(
            s,
            "  guaranteed noise factors of the auto plan (per-axis noise 1; multiply by δ̄):"
        );
        for (p, v) in accalib_core::Param::ALL.iter().zip(f) {
            let text = v.map_or("not identified".to_string(), |x| format!("{x:.3}"));
            let _ = writeln!(s, "    {:<14} {text}", p.name());
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn list_parsers() {
        assert_eq!(
            three_columns("ax, ay,1").unwrap(),
            [
                Column::Name("ax".into()),
                Column::Name("ay".into()),
                Column::Index(1)
            ]
        );
        assert!(three_columns("ax,ay").is_err());
        assert!(three_columns("ax,,az").is_err());
        assert_eq!(sensor("imu2=4,5,6").unwrap().0, "imu2");
        assert!(sensor("a b=1,2,3").is_err());
        assert_eq!(three_numbers("1,-2,3.5").unwrap(), [1.0, -2.0, 3.5]);
        assert!(three_numbers("1,2").is_err());
        assert!(three_numbers("1,NaN,2").is_err());
    }

    #[test]
    fn binary_is_chosen_by_flag_or_extension() {
        let args = ReaderArgs {
            rate: Some(100.0),
            channels: Some(6),
            ..ReaderArgs::default()
        };
        assert!(matches!(
            args.source(Path::new("x.F64"), false).unwrap(),
            RecordingSource::Binary {
                dtype: accalib_core::recording::BinaryType::F64,
                channels: 6,
                ..
            }
        ));
        assert!(
            args.source(Path::new("x.bin"), false)
                .unwrap_err()
                .to_string()
                .contains("--binary f32")
        );
        let no_rate = ReaderArgs {
            rate: None,
            ..args.clone()
        };
        assert!(
            no_rate
                .source(Path::new("x.f32"), false)
                .unwrap_err()
                .to_string()
                .contains("--rate HZ")
        );
        let text = ReaderArgs {
            delimiter: Some(Delimiter::Tab),
            ..args
        };
        assert!(
            text.source(Path::new("x.f32"), false)
                .unwrap_err()
                .to_string()
                .contains("--delimiter is for text recordings")
        );
    }
}
