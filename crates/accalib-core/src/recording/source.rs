//! Continuous recordings: streaming readers for a whole calibration session (issue 6), so a
//! log of any length is processed in bounded memory.
//!
//! * Delimited text as devices write it ([`crate::recording::text`]): CSV, semicolon, tab or
//!   whitespace separated, with or without a header, metadata lines before it, a time column in
//!   any unit, a sample-index column or a rate; one or several accelerometer triads and other
//!   triads (a gyro) by name or index, and companion files of the same session read in step.
//!   [`RecordingSource::Csv`] is the short form for one accelerometer by name.
//! * Raw little-endian binary: interleaved f32 or f64 frames of `channels` values
//!   ([`RecordingSource::Frames`] for several triads; [`RecordingSource::Binary`] for one
//!   accelerometer starting at `first_accel`), at a stated rate.
//! * Arrays in memory (the Python surface).
//!
//! Every reader hands each sample's time and *all* its triads to one callback, in one pass
//! ([`for_each_record`]); [`for_each_sample`] passes the first accelerometer only. The gyro
//! stage reads its triad from the same records.
//!
//! One reader per format (the modules `text`, `binary` and `memory` beside this one); this
//! module holds the source description and the dispatch.
//!
//! Entry points: [`RecordingSource`], [`for_each_record`], [`for_each_sample`], [`inspect`].

use crate::error::{Error, Result};
use crate::recording::text::{Column, TextFormat, TextLayout, TextSource, Triad};
use std::path::PathBuf;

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
    /// The layout of each text file (main file first), empty for other sources.
    pub layouts: Vec<TextLayout>,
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
            format: TextFormat::default()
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
                layouts.push(crate::recording::text::inspect(p, f)?);
            }
            let triads = layouts
                .iter()
                .flat_map(|l| l.triads.iter().map(|(t, _)| t.clone()))
                .collect();
            Ok(SourceInfo { triads, layouts })
        }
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

/// Call `f(time_s, triads)` for every sample with all its triads (accelerometers first, in
/// the order of the source), in order and in one pass, until it returns `Ok(false)`.
pub fn for_each_record(
    source: &RecordingSource<'_>,
    mut f: impl FnMut(f64, &[[f64; 3]]) -> Result<bool>,
) -> Result<RecordingInfo> {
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
    }
    if info.samples == 0 {
        return Err(Error::Empty {
            what: "the recording".into(),
            hint: "it has no samples; record the whole calibration session".into(),
        });
    }
    Ok(info)
}

/// The source for the recording file at `path`, the one place that decides how a path is read
/// (used by the Python package; the CLI's reader options map onto the same arguments).
///
/// Raw little-endian binary when `binary` is given or the extension is `.f32` or `.f64` (any
/// case); a `.bin` file needs `binary`. Otherwise delimited text read with `format`, with
/// `companions` (other files of the same session, read row by row with it).
///
/// For binary, `format` may carry only the triads (by channel index, [`Column::Index`]) and
/// the sample rate, which is required; without triads the one accelerometer is the three
/// channels from `first_accel`. Frame sizes and channel indices are checked by the reader
/// (3 to 4096 values per frame).
///
/// # Errors
/// [`Error::InvalidOption`] for a `.bin` file without `binary`, a binary file without a rate,
/// a text option (a column, time unit, delimiter, skipped rows, header or companion file)
/// given for a binary file, or `first_accel` together with triads.
pub fn source_for_path(
    path: &std::path::Path,
    binary: Option<BinaryType>,
    format: TextFormat,
    companions: Vec<(PathBuf, TextFormat)>,
    channels: usize,
    first_accel: usize,
) -> Result<RecordingSource<'static>> {
    let invalid = |option: &str, reason: String| Error::InvalidOption {
        option: option.into(),
        reason,
    };
    let shown = path.display();
    let is_bin = path
        .extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("bin"));
    let dtype = match binary.or_else(|| BinaryType::from_extension(path)) {
        Some(t) => t,
        None if is_bin => {
            return Err(invalid(
                "binary",
                format!(
                    "`{shown}` is a binary recording (.bin) of unknown element type; give the binary type (f32 or f64), the sample rate and the values per frame"
                ),
            ));
        }
        None => {
            return Ok(RecordingSource::Text(TextSource {
                path: path.to_path_buf(),
                format,
                companions,
            }));
        }
    };
    let text_only = [
        ("time_column", format.time_column.is_some()),
        ("time_unit", format.time_unit.is_some()),
        ("index_column", format.index_column.is_some()),
        ("delimiter", format.delimiter.is_some()),
        ("skip_rows", format.skip_rows.is_some()),
        ("header", format.header.is_some()),
        ("gyro_path", !companions.is_empty()),
    ];
    if let Some((option, _)) = text_only.iter().find(|(_, given)| *given) {
        return Err(invalid(
            option,
            format!(
                "`{shown}` is read as raw binary, which has no columns or lines; `{option}` is for text recordings (a binary frame is described by its channels, the first accelerometer channel or the triads' channel indices)"
            ),
        ));
    }
    let Some(rate_hz) = format.rate_hz else {
        return Err(invalid(
            "rate_hz",
            format!(
                "`{shown}` is a raw binary recording, which has no time stamps; give its sample rate (Hz)"
            ),
        ));
    };
    if format.triads.is_empty() {
        return Ok(RecordingSource::Binary {
            path: path.to_path_buf(),
            dtype,
            channels,
            first_accel,
            rate_hz,
        });
    }
    if first_accel != 0 {
        return Err(invalid(
            "first_accel",
            "give the accelerometer either by its first channel or by the triads' channel indices, not both".into(),
        ));
    }
    Ok(RecordingSource::Frames {
        path: path.to_path_buf(),
        dtype,
        channels,
        triads: format.triads,
        rate_hz,
    })
}

#[cfg(test)]
mod path_tests {
    use super::*;
    use std::path::Path;

    fn src(p: &str, binary: Option<BinaryType>, f: TextFormat) -> Result<RecordingSource<'static>> {
        source_for_path(Path::new(p), binary, f, Vec::new(), 3, 0)
    }

    #[test]
    fn extension_or_type_picks_binary() {
        let f = TextFormat::default().rate_hz(Some(100.0));
        assert!(matches!(
            src("x.f32", None, f.clone()),
            Ok(RecordingSource::Binary {
                dtype: BinaryType::F32,
                ..
            })
        ));
        assert!(matches!(
            src("x.F64", None, f.clone()),
            Ok(RecordingSource::Binary {
                dtype: BinaryType::F64,
                ..
            })
        ));
        assert!(matches!(
            src("x.dat", Some(BinaryType::F64), f.clone()),
            Ok(RecordingSource::Binary { .. })
        ));
        assert!(matches!(
            src("x.csv", None, f),
            Ok(RecordingSource::Text(_))
        ));
    }

    #[test]
    fn refusals_say_what_to_give() {
        let f = TextFormat::default().rate_hz(Some(100.0));
        let e = src("x.bin", None, f.clone()).unwrap_err().to_string();
        assert!(
            e.contains("unknown element type") && e.contains("f32 or f64"),
            "{e}"
        );
        let e = src("x.f32", None, TextFormat::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("give its sample rate"), "{e}");
        let e = src(
            "x.f32",
            None,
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
            src("x.f32", None, t.clone()),
            Ok(RecordingSource::Frames { .. })
        ));
        let e = source_for_path(Path::new("x.f32"), None, t, Vec::new(), 6, 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not both"), "{e}");
    }
}
