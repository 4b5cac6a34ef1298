//! `accalib apply`: correct raw readings with a calibration file, f = (I + Z)⁻¹ (a − Δ0)
//! ([`accalib_core::TriadModel`]), streaming a table in and CSV out in constant memory.
//!
//! The input is read by the core's text reader ([`accalib_core::recording::PassThrough`]: the
//! same delimiters, `#` comment headers, metadata lines, quoting and checks as `calibrate`), and
//! every row is copied through as it is written (its bytes, quotes and all); the corrected
//! specific force is appended as the columns `f1,f2,f3` with the input's delimiter (same unit as
//! the readings, the shortest decimal that reads back to the same f64). A calibration with a gyro
//! (docs/method.md 10.11) corrects the gyro columns too (found by their conventional names, or
//! `--gyro-columns`): ω = M⁻¹ (r − b − G f), appended as `w1,w2,w3` in rad/s in the
//! accelerometer's frame. The corrected readings are checked against g' as `calibrate` checks its
//! input ([`accalib_core::recording::StaticNorms`]: readings in another unit than the
//! calibration's are refused). The output is written to a temporary file and renamed at the end,
//! so a failure half way (a bad cell in row 9 000 000, a unit mix-up found at the end) leaves no
//! output behind.
//!
//! Entry points: [`ApplyArgs`], [`run`].

use crate::error::{CliError, Context, Result};
use accalib_core::gyro::GyroModel;
use accalib_core::recording::{Column, PassThrough, ReadOptions, StaticNorms, Triad};
use accalib_core::{Calibration, TriadModel};
use std::fs::File;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::mpsc::{Receiver, SyncSender, channel, sync_channel};

/// The columns appended with the corrected readings.
const CORRECTED_COLUMNS: [&str; 3] = ["f1", "f2", "f3"];

/// The columns appended with the corrected angular rate (rad/s).
const RATE_COLUMNS: [&str; 3] = ["w1", "w2", "w3"];

/// The two models of a calibration file.
struct Corrector {
    accel: TriadModel<f64>,
    /// The gyro model, when the rows are corrected for the gyro.
    gyro: Option<GyroModel<f64>>,
    /// g' of the calibration (the readings' unit).
    g: f64,
}

/// Correct raw readings with a calibration file.
///
/// INPUT is a table of raw readings as `calibrate` reads them (comma, semicolon, tab or space
/// separated; a header, a `#` comment header, or columns by index; metadata lines above): the
/// accelerometer columns by their conventional names (a1,a2,a3, ax,ay,az, acc_x,acc_y,acc_z,
/// ...) or --accel-columns, in the unit of the calibration's bias; any other columns (time,
/// temperature, position, text, ...) are passed through unchanged. The output has every input
/// row followed by `f1,f2,f3`, the corrected specific force f = matrix⁻¹ (a − bias) in the same
/// unit. Streams any number of rows in constant memory; the output appears whole or not at all.
/// Readings whose corrected static norm is far from the calibration's g' (readings in g against
/// a calibration in m/s²) are refused.
///
/// A calibration with a gyro (`calibrate --raw ... --gyro-columns ...`) corrects the gyro
/// columns too: by their conventional names (g1,g2,g3, gx,gy,gz, gyr_x,...) or --gyro-columns,
/// in the raw unit of the calibration's gyro bias, appended as `w1,w2,w3`, the angular rate in
/// rad/s in the accelerometer's frame, ω = matrix⁻¹ (g − bias − g_sensitivity · f).
#[derive(Debug, clap::Args)]
pub struct ApplyArgs {
    /// The calibration file (`accalib.calibration/1`, written by `accalib calibrate -o`).
    #[arg(value_name = "CAL.json")]
    pub calibration: PathBuf,

    /// The raw readings (a table with the accelerometer columns).
    #[arg(value_name = "INPUT.csv")]
    pub input: PathBuf,

    /// Write the corrected readings here.
    #[arg(short, long, value_name = "OUTPUT.csv")]
    pub output: PathBuf,

    /// The three raw accelerometer columns (names or indices from 0). Default: the
    /// conventional names.
    #[arg(long, value_name = "A,B,C", value_parser = three_columns)]
    pub accel_columns: Option<[Column; 3]>,

    /// The three raw gyro columns (names or indices), corrected with the calibration's gyro
    /// into w1,w2,w3 (rad/s). Default: the conventional names when the calibration has a gyro
    /// and the input has such columns.
    #[arg(long, value_name = "A,B,C", value_parser = three_columns)]
    pub gyro_columns: Option<[Column; 3]>,

    #[command(flatten)]
    pub force: crate::io::ForceArg,
}

/// Three comma-separated columns.
fn three_columns(s: &str) -> std::result::Result<[Column; 3], String> {
    accalib_core::recording::parse_columns(s).map_err(|e| match e {
        accalib_core::Error::InvalidOption { reason, .. } => reason,
        other => other.to_string(),
    })
}

/// What a run of apply did.
struct Summary {
    rows: u64,
}

fn io_err(context: &str) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |e| CliError::Io {
        context: context.to_string(),
        source: e,
    }
}

/// Read, correct and write every row: the work of the reading thread.
fn produce(
    corrector: &Corrector,
    pass: &mut PassThrough,
    preamble: &[u8],
    size: u64,
    w: &mut impl Write,
    label: &str,
) -> Result<Summary> {
    let write_err = io_err("cannot write the output");
    let layout = pass.layout().clone();
    let sep = layout
        .delimiter
        .map_or(b',', accalib_core::recording::Delimiter::byte);
    let names = layout.header.clone().unwrap_or_default();
    let appended: Vec<&str> = if corrector.gyro.is_some() {
        CORRECTED_COLUMNS
            .iter()
            .chain(RATE_COLUMNS.iter())
            .copied()
            .collect()
    } else {
        CORRECTED_COLUMNS.to_vec()
    };
    if let Some(clash) = appended.iter().find(|c| names.iter().any(|n| n == *c)) {
        return Err(CliError::Input(format!(
            "{label}:1: the input already has a column `{clash}`, which apply appends with the corrected {}; rename or remove it (was this file corrected already?)",
            if clash.starts_with('w') {
                "angular rate"
            } else {
                "readings"
            }
        )));
    }
    // The lines above the data as written, the header line with the new columns' names.
    let header_line = match (layout.comment_header_line, &layout.header) {
        (Some(l), _) => Some(l - 1),
        (None, Some(_)) => Some(layout.skipped_lines),
        (None, None) => None,
    };
    for (k, line) in preamble.split_inclusive(|&b| b == b'\n').enumerate() {
        if Some(k) == header_line {
            let body = line.strip_suffix(b"\n").unwrap_or(line);
            let body = body.strip_suffix(b"\r").unwrap_or(body);
            let body = body.trim_ascii_end();
            w.write_all(body).map_err(&write_err)?;
            for c in &appended {
                w.write_all(&[sep]).map_err(&write_err)?;
                w.write_all(c.as_bytes()).map_err(&write_err)?;
            }
            w.write_all(b"\n").map_err(&write_err)?;
        } else {
            w.write_all(line).map_err(&write_err)?;
        }
    }
    let bar = crate::io::progress_bar(size, "correcting", true);
    let mut norms = StaticNorms::new(corrector.g);
    let mut rows: u64 = 0;
    let mut out = vec![[0.0; 3]; layout.triads.len()];
    while let Some(raw) = pass
        .next(&mut out)
        .context(|| format!("cannot read the input `{label}`"))?
    {
        let raw = raw.trim_ascii_end().to_vec();
        let f = corrector.accel.correct(out[0]);
        let mut values = [f[0], f[1], f[2], 0.0, 0.0, 0.0];
        let n = match &corrector.gyro {
            Some(model) => {
                values[3..].copy_from_slice(&model.correct(out[1], f));
                6
            }
            None => 3,
        };
        w.write_all(&raw).map_err(&write_err)?;
        for &v in &values[..n] {
            if !v.is_finite() {
                return Err(CliError::Input(format!(
                    "{label}:{}: the corrected reading is not finite (the raw reading is far outside the sensor's range)",
                    pass.line()
                )));
            }
            w.write_all(&[sep]).map_err(&write_err)?;
            // serde_json writes the shortest decimal that reads back to the same f64.
            serde_json::to_writer(&mut *w, &v).map_err(|e| write_err(std::io::Error::other(e)))?;
        }
        w.write_all(b"\n").map_err(&write_err)?;
        norms.push(f);
        rows += 1;
        if rows.is_multiple_of(262_144) {
            bar.set_position(pass.bytes_read());
        }
    }
    w.flush().map_err(&write_err)?;
    bar.finish_and_clear();
    norms.check().map_err(|e| CliError::Core {
        context: format!(
            "the readings of `{label}` are not in the unit of the calibration (nothing was written)"
        ),
        source: e,
    })?;
    Ok(Summary { rows })
}

/// The size of the chunks handed to the writing thread.
const CHUNK: usize = 1 << 20;

/// The number of full chunks that may wait for the writing thread (bounds the memory).
const CHUNKS_IN_FLIGHT: usize = 4;

/// A writer that fills chunks and hands them to the writing thread, recycling the buffers it
/// gets back: at most `CHUNKS_IN_FLIGHT + 3` chunks exist at any time.
struct ChunkWriter {
    buf: Vec<u8>,
    full: SyncSender<Vec<u8>>,
    empty: Receiver<Vec<u8>>,
}

impl ChunkWriter {
    fn ship(&mut self) -> std::io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        let next = self
            .empty
            .try_recv()
            .unwrap_or_else(|_| Vec::with_capacity(CHUNK + 4096));
        let full = std::mem::replace(&mut self.buf, next);
        self.full
            .send(full)
            .map_err(|_| std::io::Error::other("the writing thread stopped"))
    }
}

impl Write for ChunkWriter {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.buf.extend_from_slice(bytes);
        if self.buf.len() >= CHUNK {
            self.ship()?;
        }
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.ship()
    }
}

/// Correct the input into `output`: one thread reads, parses, corrects and formats; a second
/// writes the formatted chunks, so the kernel's copying overlaps the arithmetic.
fn stream(
    corrector: &Corrector,
    pass: &mut PassThrough,
    preamble: &[u8],
    size: u64,
    output: &mut File,
    label: &str,
) -> Result<Summary> {
    std::thread::scope(|scope| {
        let (full_tx, full_rx) = sync_channel::<Vec<u8>>(CHUNKS_IN_FLIGHT);
        let (empty_tx, empty_rx) = channel::<Vec<u8>>();
        let writer = scope.spawn(move || -> std::io::Result<()> {
            for mut buf in full_rx {
                output.write_all(&buf)?;
                buf.clear();
                let _ = empty_tx.send(buf);
            }
            Ok(())
        });
        let mut w = ChunkWriter {
            buf: Vec::with_capacity(CHUNK + 4096),
            full: full_tx,
            empty: empty_rx,
        };
        let produced = produce(corrector, pass, preamble, size, &mut w, label);
        drop(w);
        let written = writer
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("the writing thread failed")));
        match written {
            Err(e) => Err(CliError::Io {
                context: "cannot write the output".into(),
                source: e,
            }),
            Ok(()) => produced,
        }
    })
}

/// Run `accalib apply`.
pub fn run(args: &ApplyArgs) -> Result<ExitCode> {
    let guard = crate::io::guard([&args.calibration, &args.input], args.force);
    crate::io::check_outputs(&guard, &[&args.output])?;
    let (cal, warnings) = Calibration::load_checked(&args.calibration)
        .context(|| "cannot read the calibration file".into())?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let label = args.input.display().to_string();
    if cal.gyro.is_none() && args.gyro_columns.is_some() {
        return Err(CliError::Input(format!(
            "--gyro-columns: the calibration file `{}` has no gyro calibration; calibrate with the recording's gyro columns (`accalib calibrate --raw ... --gyro-columns gx,gy,gz --gyro-unit deg/s -o CAL.json`)",
            args.calibration.display()
        )));
    }
    let options = ReadOptions::default()
        .triads(
            args.accel_columns
                .clone()
                .map(|c| vec![Triad::accel("accel", c)])
                .unwrap_or_default(),
        )
        .gyro_columns(args.gyro_columns.clone());
    // The output is created first (an interrupt while the input is opened leaves nothing).
    let summary = crate::io::write_file_atomically(&args.output, &guard, |file| {
        let size = File::open(&args.input)
            .and_then(|f| f.metadata())
            .map_err(|e| CliError::Io {
                context: format!("cannot open the input `{label}`"),
                source: e,
            })?
            .len();
        let open = |o: &ReadOptions| {
            PassThrough::open(&args.input, o).context(|| format!("cannot read the input `{label}`"))
        };
        // A calibration with a gyro corrects the gyro columns the input has (by their
        // conventional names when none are named).
        let (mut pass, preamble) = match (&cal.gyro, &args.gyro_columns) {
            (Some(_), None) => {
                match PassThrough::open(&args.input, &options.clone().find_gyro(true)) {
                    Ok(p) => p,
                    Err(_) => open(&options)?,
                }
            }
            _ => open(&options)?,
        };
        let has_gyro = pass.layout().triads.len() > 1;
        let corrector = Corrector {
            accel: cal.model,
            gyro: cal.gyro.as_ref().filter(|_| has_gyro).map(|g| g.model),
            g: cal.g,
        };
        stream(&corrector, &mut pass, &preamble, size, file, &label)
            .map(|s| (s, corrector.gyro.is_some()))
    })?;
    let (summary, gyro_corrected) = summary;
    let mut err = std::io::stderr().lock();
    let _ = writeln!(
        err,
        "corrected {} rows of {} into {} (columns f1,f2,f3{})",
        summary.rows,
        label,
        args.output.display(),
        match (gyro_corrected, &cal.gyro) {
            (true, _) => ", w1,w2,w3 in rad/s",
            (false, Some(_)) =>
                "; the calibration has a gyro but the input has no gyro columns by the conventional names: give --gyro-columns to correct the gyro",
            (false, None) => "",
        }
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_reach_the_writer_in_order() {
        let (full_tx, full_rx) = sync_channel::<Vec<u8>>(CHUNKS_IN_FLIGHT);
        let (empty_tx, empty_rx) = channel::<Vec<u8>>();
        let mut w = ChunkWriter {
            buf: Vec::new(),
            full: full_tx,
            empty: empty_rx,
        };
        let collector = std::thread::spawn(move || {
            let mut all = Vec::new();
            for b in full_rx {
                all.extend_from_slice(&b);
                let _ = empty_tx.send(Vec::new());
            }
            all
        });
        for k in 0..3000u32 {
            w.write_all(format!("{k}\n").repeat(500).as_bytes())
                .unwrap();
        }
        w.flush().unwrap();
        drop(w);
        let all = collector.join().unwrap();
        let expected: Vec<u8> = (0..3000u32)
            .flat_map(|k| format!("{k}\n").repeat(500).into_bytes())
            .collect();
        assert_eq!(all, expected);
    }
}
