//! The fuzz harnesses of every parser and loader, in one place: the fuzz targets of
//! `tests/fuzz` (cargo-fuzz, nightly) call them with the fuzzer's bytes, and the regular test
//! `tests/fuzz_corpus.rs` (stable, part of `cargo test`) replays every committed corpus file
//! through them. Each returns `Ok` or a typed [`crate::Error`]; a panic anywhere is a finding.
//!
//! Not part of the API (hidden from the docs); the harnesses may change with the parsers.
//!
//! Entry points: [`run`], [`Target`].

use crate::error::Result;
use crate::recording::binary;
use crate::recording::source::BinaryType;
use crate::recording::table::{Column, ReadOptions, TimeUnit, Triad};
use crate::recording::text::{Delimiter, read_bytes};

/// The fuzz targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Observation files, CSV and JSON.
    Observations,
    /// Plan files, CSV and JSON.
    PlanFile,
    /// Calibration files, with the checks of a loaded file.
    CalibrationJson,
    /// Text recordings, with the detection of their layout; the first byte picks the options.
    RecordingText,
    /// Raw binary frames; the first bytes pick the type, frame and triads.
    BinaryFrames,
    /// imucal's section lists and accalib's segments files.
    Annotations,
    /// MATLAB MAT v5 files; the first byte picks the options.
    Mat,
    /// NumPy `.npy` arrays and `.npz` archives; the first byte picks which, and the options.
    Npy,
    /// MCAP files (ROS 2 bags); the first byte picks the options.
    Mcap,
    /// PX4 ULog logs; the first byte picks the message and the options.
    Ulog,
}

impl Target {
    /// Every target, with the name of its fuzz target and corpus directory.
    pub const ALL: [(Target, &'static str); 10] = [
        (Target::Observations, "observations"),
        (Target::PlanFile, "plan_file"),
        (Target::CalibrationJson, "calibration_json"),
        (Target::RecordingText, "recording_text"),
        (Target::BinaryFrames, "binary_frames"),
        (Target::Annotations, "annotations"),
        (Target::Mat, "mat"),
        (Target::Npy, "npy"),
        (Target::Mcap, "mcap"),
        (Target::Ulog, "ulog"),
    ];
}

/// Run one target on the fuzzer's bytes: `Ok` when one of its parsers accepts them, else the
/// first typed error (every parser of the target runs on every input).
pub fn run(target: Target, data: &[u8]) -> Result<()> {
    let text = std::str::from_utf8(data).ok();
    match target {
        Target::Observations => {
            let a = crate::io::parse_samples_csv(data, "fuzz.csv").map(|_| ());
            let b = text.map_or(Ok(()), |t| {
                crate::io::parse_samples_json(t, "fuzz.json").map(|_| ())
            });
            a.or(b)
        }
        Target::PlanFile => {
            let Some(t) = text else { return Ok(()) };
            let a = crate::io::parse_plan(t, "fuzz.csv", "fuzz", false).map(|_| ());
            let b = crate::io::parse_plan(t, "fuzz.json", "fuzz", true).map(|_| ());
            a.or(b)
        }
        Target::CalibrationJson => {
            let Some(t) = text else { return Ok(()) };
            let cal = crate::pipeline::Calibration::from_json(t, "fuzz.json")?;
            // A file that loads corrects a reading to finite numbers.
            let f = cal.model.correct([1.0, 2.0, 3.0]);
            assert!(f.iter().all(|v| v.is_finite()), "{f:?}");
            Ok(())
        }
        Target::RecordingText => {
            let (&opt, rest) = data.split_first().unwrap_or((&0, &[]));
            let format = text_format(opt);
            let read = || {
                let mut rows: Vec<u64> = Vec::new();
                let r = read_bytes(rest, "fuzz.txt", &format, |t, triads| {
                    assert!(t.is_finite());
                    assert!(triads.iter().flatten().all(|v| v.is_finite()));
                    rows.push(t.to_bits());
                    rows.extend(triads.iter().flatten().map(|v| v.to_bits()));
                    Ok(rows.len() < 4_000_000)
                });
                (r.map(|_| ()), rows)
            };
            // The fast path reads what the general path reads, and fails where it fails.
            let (fast, fast_rows) = read();
            let (general, general_rows) = crate::recording::text::without_fast_path(read);
            assert_eq!(fast_rows, general_rows, "the fast path read other values");
            assert_eq!(
                fast.as_ref().err().map(|e| e.to_string()),
                general.as_ref().err().map(|e| e.to_string()),
                "the fast path failed otherwise"
            );
            fast
        }
        Target::BinaryFrames => {
            if data.len() < 2 {
                return Ok(());
            }
            let dtype = if data[0] & 1 == 0 {
                BinaryType::F32
            } else {
                BinaryType::F64
            };
            let channels = (data[0] >> 1) as usize % 12;
            let first = data[1] as usize % 12;
            let triads = if data[1] & 0x80 != 0 {
                vec![
                    Triad::accel("a", [0, 1, 2].map(Column::Index)),
                    Triad::gyro("g", [first, first + 1, first + 2].map(Column::Index)),
                ]
            } else {
                vec![Triad::accel(
                    "a",
                    [first, first + 1, first + 2].map(Column::Index),
                )]
            };
            binary::read_bytes(&data[2..], dtype, channels, &triads, 100.0, |t, a| {
                assert!(t.is_finite());
                assert!(a.iter().flatten().all(|v| v.is_finite()));
                Ok(true)
            })
        }
        Target::Mat | Target::Npy | Target::Mcap | Target::Ulog => {
            let (&opt, rest) = data.split_first().unwrap_or((&0, &[]));
            table_target(target, opt, rest)
        }
        Target::Annotations => {
            let Some(t) = text else { return Ok(()) };
            let a = crate::recording::annotations::parse_sections(t, "fuzz.json").map(|_| ());
            let b = crate::recording::annotations::parse_segments(t, "fuzz.json").map(|_| ());
            a.or(b)
        }
    }
}

/// A table format's reader on bytes: every row read (at most a million), each finite.
fn table_target(target: Target, opt: u8, bytes: &[u8]) -> Result<()> {
    let mut options = ReadOptions::default();
    match opt & 3 {
        1 => options = options.find_gyro(true),
        2 => {
            options = options.triads(vec![Triad::accel("a", [1, 2, 3].map(Column::Index))]);
            options = options.time_column(Some(Column::Index(0)));
        }
        3 => options = options.rate_hz(Some(100.0)).time_column(None),
        _ => {}
    }
    if opt & 4 != 0 {
        options = options.topic(Some(
            match target {
                Target::Ulog => "sensor_combined",
                Target::Mcap => "/imu",
                _ => "data",
            }
            .to_string(),
        ));
    }
    let label = "fuzz";
    let table = match target {
        #[cfg(feature = "mat")]
        Target::Mat => crate::recording::mat::table_of_bytes(bytes, label, &options),
        #[cfg(feature = "npy")]
        Target::Npy => crate::recording::npy::table_of_bytes(bytes, label, opt & 8 != 0, &options),
        #[cfg(feature = "mcap")]
        Target::Mcap => crate::recording::mcap::table_of_bytes(bytes, label, &options),
        #[cfg(feature = "ulog")]
        Target::Ulog => crate::recording::ulog::table_of_bytes(bytes, label, &options),
        _ => {
            let _ = (bytes, label, &options);
            return Ok(());
        }
    };
    let mut table = table?;
    let mut out = vec![[0.0; 3]; table.layout.triads.len()];
    let mut rows = 0usize;
    while let Some(t) = table.next(&mut out)? {
        assert!(t.is_finite());
        assert!(out.iter().flatten().all(|v| v.is_finite()));
        rows += 1;
        if rows >= 1_000_000 {
            return Ok(());
        }
    }
    table.finish()
}

/// The text reader's options from one byte: the delimiter forced or found, the header forced
/// or found, the time unit, and columns by name, by index or by convention.
fn text_format(opt: u8) -> ReadOptions {
    let delimiter = match opt & 7 {
        1 => Some(Delimiter::Comma),
        2 => Some(Delimiter::Semicolon),
        3 => Some(Delimiter::Tab),
        4 => Some(Delimiter::Whitespace),
        _ => None,
    };
    let unit = match (opt >> 3) & 3 {
        1 => Some(TimeUnit::Ms),
        2 => Some(TimeUnit::Ns),
        _ => None,
    };
    let mut f = ReadOptions::default()
        .delimiter(delimiter)
        .time_unit(unit)
        .header(if opt & 0x20 != 0 { Some(false) } else { None });
    match opt >> 6 {
        1 => {
            f = f
                .time_column(Some(Column::Index(0)))
                .triads(vec![Triad::accel("a", [1, 2, 3].map(Column::Index))])
        }
        2 => {
            f = f.rate_hz(Some(100.0)).triads(vec![
                Triad::accel("a", [0, 1, 2].map(Column::Index)),
                Triad::gyro("g", [3, 4, 5].map(Column::Index)),
            ])
        }
        3 => f = f.rate_hz(Some(50.0)),
        _ => {}
    }
    f
}
