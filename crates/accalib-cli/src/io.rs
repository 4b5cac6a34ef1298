//! Input and output plumbing of the CLI: the printed output (stdout, where a closed pipe ends
//! the program quietly), progress bars on stderr that stay silent when stderr is not a
//! terminal, and files written whole or not at all (the core's [`AtomicFile`]: a temporary file
//! beside the target, synced, then renamed; removed again on any failure and on SIGINT, SIGTERM
//! and SIGHUP), never over an input and never over a read-only file unless `--force`: every
//! command lists its inputs (data, plan, sections, calibration, gyro file) in one
//! [`OutputGuard`] ([`guard`]), checks all its outputs against them before any work
//! ([`check_outputs`]) and writes through it.
//!
//! Entry points: [`print()`], [`progress_bar`], [`ForceArg`], [`guard`], [`file_input`],
//! [`check_outputs`], [`write_file_atomically`], [`write_file`],
//! [`remove_temporaries_on_signals`], [`stop_gracefully`], [`stop_signal`].

use crate::error::{Context, Result};
use accalib_core::io::{AtomicFile, OutputGuard};
use indicatif::{ProgressBar, ProgressStyle};
use std::fs::File;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// `--force`, the flag of every command that writes files.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct ForceArg {
    /// Replace an output file even when it is read-only. An output that is one of the
    /// command's inputs is refused whatever this says.
    #[arg(long)]
    pub force: bool,
}

/// The guard of a command's outputs: its inputs, and whether `--force` was given.
pub fn guard<P: AsRef<Path>>(inputs: impl IntoIterator<Item = P>, force: ForceArg) -> OutputGuard {
    OutputGuard::new(inputs).force(force.force)
}

/// A name-or-file argument (`--plan optimal18|FILE`) as an input file, when it names one.
pub fn file_input(name: Option<&str>) -> Option<PathBuf> {
    name.map(PathBuf::from).filter(|p| p.is_file())
}

/// Check every output of a command against its inputs, each other and their permissions,
/// before anything is computed or written.
pub fn check_outputs(guard: &OutputGuard, outputs: &[&Path]) -> Result<()> {
    guard.check_all(outputs).context(|| {
        format!(
            "refusing to write `{}`",
            outputs
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join("`, `")
        )
    })
}

/// Write `bytes` to `path` whole or not at all, once `guard` accepts it.
pub fn write_file(path: &Path, bytes: &[u8], guard: &OutputGuard, what: &str) -> Result<()> {
    accalib_core::io::write_atomic_guarded(path, bytes, guard)
        .context(|| format!("cannot write {what}"))
}

/// Write text to stdout, ending its last line.
pub fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| {
            if text.ends_with('\n') || text.is_empty() {
                Ok(())
            } else {
                out.write_all(b"\n")
            }
        })
        .and_then(|()| out.flush())
        .context(|| "cannot write to standard output".into())
}

/// A progress bar of `total` units on stderr, hidden unless stderr is a terminal. `bytes`
/// selects byte units for the counters.
pub fn progress_bar(total: u64, message: &str, bytes: bool) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let template = if bytes {
        "{msg} [{bar:40}] {bytes}/{total_bytes} ({bytes_per_sec}, {eta} left)"
    } else {
        "{msg} [{bar:40}] {human_pos}/{human_len} ({per_sec}, {eta} left)"
    };
    let style = ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    let bar = ProgressBar::new(total).with_style(style);
    bar.set_message(message.to_string());
    bar
}

/// Write `path` whole or not at all ([`accalib_core::io::AtomicFile`]: a temporary file beside
/// it, synced and renamed over it only when `fill` succeeds; refused when `path` is a device,
/// a FIFO or a directory; written through a symbolic link). Any error (including those of
/// `fill`, such as bad input found half way through a stream) removes the temporary file, and
/// so does a signal ([`remove_temporaries_on_signals`]).
pub fn write_file_atomically<T>(
    path: &Path,
    guard: &OutputGuard,
    fill: impl FnOnce(&mut File) -> Result<T>,
) -> Result<T> {
    let mut out =
        AtomicFile::create_guarded(path, guard).context(|| "cannot write the output".into())?;
    let value = {
        let w = out.writer();
        w.flush()
            .context(|| "cannot write the output".to_string())?;
        fill(w.get_mut())?
    };
    out.commit().context(|| "cannot write the output".into())?;
    Ok(value)
}

/// Set by the first signal while a command stops gracefully ([`stop_gracefully`]).
static STOP: AtomicBool = AtomicBool::new(false);
/// Whether the running command stops gracefully (`accalib batch`).
static GRACEFUL: AtomicBool = AtomicBool::new(false);
/// The signal that asked to stop.
static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// From now on the first SIGINT, SIGTERM or SIGHUP only sets the returned flag (the command
/// finishes what it is doing and writes what it has; `accalib batch`); a second one exits at
/// once as without this ([`remove_temporaries_on_signals`]).
pub fn stop_gracefully() -> &'static AtomicBool {
    GRACEFUL.store(true, Ordering::SeqCst);
    &STOP
}

/// The signal that stopped a graceful command, when one did.
pub fn stop_signal() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// On SIGINT, SIGTERM or SIGHUP: remove the temporary files of outputs being written, say so,
/// and exit with 128 + the signal number (the targets are left as they were). While a command
/// stops gracefully ([`stop_gracefully`]), the first signal sets its flag instead.
pub fn remove_temporaries_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        for sig in signals.forever() {
            if GRACEFUL.load(Ordering::SeqCst) && !STOP.swap(true, Ordering::SeqCst) {
                SIGNAL.store(sig, Ordering::SeqCst);
                let mut err = std::io::stderr().lock();
                let _ = writeln!(
                    err,
                    "\ninterrupted by signal {sig}: finishing the units being calibrated and writing the summary of those done (signal again to stop at once)"
                );
                let _ = err.flush();
                continue;
            }
            let removed = accalib_core::io::remove_pending();
            let mut err = std::io::stderr().lock();
            let _ = writeln!(
                err,
                "\ninterrupted by signal {sig}: {}",
                if removed > 0 {
                    format!("removed {removed} unfinished output file(s); nothing was written")
                } else {
                    "nothing was being written".to_string()
                }
            );
            let _ = err.flush();
            std::process::exit(128 + sig);
        }
    });
}
