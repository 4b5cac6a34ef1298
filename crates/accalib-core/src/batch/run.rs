//! Running a batch into an output folder (docs/method.md 12.6): every unit in parallel over the
//! cores (rayon), its calibration file `UNIT.json` written whole or not at all, a journal of
//! finished units that a rerun reads to skip them, and at the end (or when interrupted) the
//! summary of every finished unit in the units' order, with the fleet's z-scores.
//!
//! * **Nothing lost.** A unit that fails gives an `error` row and the others go on. Every
//!   output is written through [`crate::io::atomic`]: `UNIT.json`, `summary.csv`,
//!   `summary.jsonl` and the compacted journal appear whole or not at all, never over one of
//!   the unit's inputs (or the batch's: manifest, spec, plan) and never over a read-only file
//!   unless forced.
//! * **The journal** (`journal.jsonl` in the output folder) gets one line per finished unit
//!   once its calibration file is on disk: its summary row and a fingerprint of what it was
//!   calibrated from (its settings, and the path, size and modification time of every input).
//!   A rerun skips a unit whose journal line has the same fingerprint and whose calibration
//!   file is there (unless [`BatchOptions::redo`]); a unit that ended in `error` is tried
//!   again. A line cut short by a crash is ignored. The spec is not in the fingerprint: a rerun
//!   with another spec signs every unit off again from its stored row, without recalibrating.
//! * **Interrupted** ([`BatchControl::cancel`] set, the CLI does so on Ctrl-C): no unit is
//!   started after it, the units being calibrated finish and are written, and the summary of
//!   everything finished is written as at the end.
//! * **Flat memory.** A unit's recording and calibration live only while it is calibrated and
//!   written (a bounded queue between the calibrating threads and the writing threads); what
//!   the batch keeps per unit is its name, its journal line's place and, for the fleet's
//!   statistics, its nine estimates.
//! * **Group commit.** A calibration file is durable before its name appears, as every output
//!   of accalib ([`crate::io::atomic`]), but a sync per file is slow (about 5 ms each here, and
//!   kernel time that grows with the cores). So a writing thread stages each finished unit's
//!   file (a temporary file, not synced) while the calibrating threads go on, and a committing
//!   thread makes a group of them durable with one `syncfs` (the units finished within
//!   50 ms, at most 512), renames them into place, and only then appends their lines to the
//!   journal in one write. A crash can lose the renames of the last groups (the journal's lines
//!   may survive them), so a rerun trusts a journal line only when the unit's file is there and
//!   parses; otherwise the unit is calibrated again. The file system is synced once more at the
//!   end, before the summary is written.
//! * **Checked once per batch.** The output folder's path and listing, and the folder of each
//!   unit's inputs, are resolved once; a unit costs one `stat` per input (its fingerprint), and
//!   an output name that did not exist when the batch started is written without further
//!   inspection (it can be neither an input, since no input lies in the output folder, nor a
//!   read-only file). A name that existed (a rerun) is checked as every output is.
//!
//! Entry points: [`run_batch`], [`calibrate_all`], [`BatchOptions`], [`BatchControl`],
//! [`BatchProgress`], [`BatchReport`], [`fingerprint`], [`JOURNAL`], [`SUMMARY_CSV`],
//! [`SUMMARY_JSONL`].

use crate::batch::fleet::Fleet;
use crate::batch::request::{BatchContext, UnitOutcome, UnitRequest, calibrate_unit};
use crate::batch::spec::Verdict;
use crate::batch::summary::{UnitSummary, csv_header, csv_row, json_line};
use crate::error::{Error, Result};
use crate::io::atomic::{AtomicFile, OutputGuard, StagedFile, commit_group};
use crate::method::param::{PARAM_COUNT, Param};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, HashSet};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, mpsc};
use std::time::{Duration, Instant};

/// The journal of finished units, in the output folder.
pub const JOURNAL: &str = "journal.jsonl";
/// The summary table, in the output folder.
pub const SUMMARY_CSV: &str = "summary.csv";
/// The summary as JSON lines, in the output folder.
pub const SUMMARY_JSONL: &str = "summary.jsonl";

/// How a batch runs.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct BatchOptions {
    /// The output folder (created when missing).
    pub out_dir: PathBuf,
    /// Calibrate every unit again, even those the journal says are done.
    pub redo: bool,
    /// Replace read-only output files.
    pub force: bool,
    /// Calibrating threads; `None` uses every core.
    pub threads: Option<usize>,
    /// How many finished units may wait for the writing thread, in pairs (the queue between
    /// the calibrating threads and the writing thread holds `2 × writers` units).
    pub writers: usize,
    /// The |z| above which a unit is suspect.
    pub suspect_z: f64,
    /// The batch's own input files (manifest, spec, plan file, ...), which no output may be.
    pub inputs: Vec<PathBuf>,
}

impl BatchOptions {
    /// Run into `out_dir`, every core, 32 finished units queued for writing, suspect beyond
    /// |z| = 3.5.
    pub fn new(out_dir: impl Into<PathBuf>) -> BatchOptions {
        BatchOptions {
            out_dir: out_dir.into(),
            redo: false,
            force: false,
            threads: None,
            writers: 16,
            suspect_z: crate::batch::fleet::SUSPECT_Z,
            inputs: Vec::new(),
        }
    }
}

setters!(BatchOptions {
    redo: bool,
    force: bool,
    threads: Option<usize>,
    writers: usize,
    suspect_z: f64,
    inputs: Vec<PathBuf>
});

/// How far a batch is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BatchProgress {
    /// Units finished (calibrated or skipped) so far.
    pub done: usize,
    /// Units in the batch.
    pub total: usize,
    /// Of those finished, skipped because the journal has them.
    pub skipped: usize,
    /// Of those finished, not passed (fail, no-guarantee or error).
    pub failures: usize,
}

/// What a running batch is told and tells: a flag that stops it (Ctrl-C), and a callback
/// after every finished unit.
pub struct BatchControl<'a> {
    /// Set to stop: no unit starts after it; the summary of what finished is written.
    pub cancel: &'a AtomicBool,
    /// Called after every finished unit (from the writing threads).
    pub progress: &'a (dyn Fn(BatchProgress) + Sync),
}

/// A finished batch (or the part of it done when interrupted).
#[derive(Debug, Clone, PartialEq)]
pub struct BatchReport {
    /// Units in the batch.
    pub total: usize,
    /// Units tried in this run (calibrated, or found in error).
    pub calibrated: usize,
    /// Units skipped because the journal had them.
    pub skipped: usize,
    /// Units in the summary per verdict, in [`Verdict::ALL`]'s order.
    pub counts: [usize; 4],
    /// Whether the run was interrupted (some units not run).
    pub interrupted: bool,
    /// The fleet's statistics over the summary's calibrated units.
    pub fleet: Fleet,
    /// Per parameter, every calibrated unit's estimate (for the fleet picture).
    pub values: [Vec<f64>; PARAM_COUNT],
    /// The suspect units: (unit, parameter, estimate, z).
    pub suspects: Vec<(String, Param, f64, f64)>,
    /// The units that did not pass: (unit, verdict, reason).
    pub not_passed: Vec<(String, Verdict, String)>,
    /// The plan most units were calibrated with.
    pub main_plan: Option<String>,
    /// The summary files written.
    pub summary_csv: PathBuf,
    /// The JSON lines summary.
    pub summary_jsonl: PathBuf,
    /// Wall time of the run.
    pub elapsed: Duration,
}

impl BatchReport {
    /// Units in the summary with this verdict.
    pub fn count(&self, v: Verdict) -> usize {
        self.counts[Verdict::ALL.iter().position(|x| *x == v).unwrap_or(0)]
    }

    /// Whether every unit of the batch ran and passed.
    pub fn all_passed(&self) -> bool {
        !self.interrupted && self.count(Verdict::Pass) == self.total
    }
}

/// FNV-1a, 64 bits: a hash that stays the same across builds and versions.
fn fnv(bytes: &[u8], mut h: u64) -> u64 {
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// What a unit was calibrated from, as a hash: its name, its settings, and the path, size and
/// modification time of each of its inputs (a missing input hashes as missing).
pub fn fingerprint(req: &UnitRequest) -> u64 {
    fingerprint_with(req, |p| std::fs::metadata(p).ok())
}

/// [`fingerprint`] with the inputs' metadata from `meta` (`None`: missing).
fn fingerprint_with(
    req: &UnitRequest,
    mut meta: impl FnMut(&Path) -> Option<std::fs::Metadata>,
) -> u64 {
    let mut h = fnv(req.unit.as_bytes(), 0xcbf2_9ce4_8422_2325);
    h = fnv(b"\0", h);
    h = fnv(req.settings.as_bytes(), h);
    for p in &req.inputs {
        h = fnv(b"\0", h);
        h = fnv(p.to_string_lossy().as_bytes(), h);
        match meta(p) {
            Some(m) => {
                h = fnv(&m.len().to_le_bytes(), h);
                let t = m
                    .modified()
                    .ok()
                    .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                    .map_or(0, |d| d.as_nanos());
                h = fnv(&t.to_le_bytes(), h);
            }
            None => h = fnv(b"missing", h),
        }
    }
    h
}

/// One journal line.
#[derive(Debug, Serialize, Deserialize)]
struct JournalLine {
    fingerprint: String,
    summary: UnitSummary,
}

/// The journal's lines: each unit's last whole line (its byte range), fingerprint and verdict.
/// Read line by line: the journal is never held in memory.
struct JournalIndex {
    lines: HashMap<String, JournalEntry>,
}

/// Where a unit's line is in the journal (offset, length), its fingerprint and its verdict.
type JournalEntry = (u64, usize, u64, Verdict);

/// What the index needs of a journal line (the rest is read again when the summary is
/// written).
#[derive(Deserialize)]
struct JournalHead {
    fingerprint: String,
    summary: SummaryHead,
}

#[derive(Deserialize)]
struct SummaryHead {
    unit: String,
    verdict: Verdict,
}

impl JournalIndex {
    fn read(path: &Path) -> Result<JournalIndex> {
        use std::io::BufRead;
        let mut lines = HashMap::new();
        let file = match std::fs::File::open(path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Ok(JournalIndex { lines });
            }
            Err(e) => return Err(Error::io(path, e, "cannot read the batch's journal")),
        };
        let mut reader = std::io::BufReader::new(file);
        let mut buf = Vec::new();
        let mut offset = 0u64;
        loop {
            buf.clear();
            let n = reader
                .read_until(b'\n', &mut buf)
                .map_err(|e| Error::io(path, e, "cannot read the batch's journal"))?;
            if n == 0 {
                break;
            }
            let body = buf.strip_suffix(b"\n").unwrap_or(&buf);
            // A line cut short (no newline, or not JSON) is not a finished unit.
            if buf.ends_with(b"\n")
                && let Ok(line) = serde_json::from_slice::<JournalHead>(body)
                && let Ok(fp) = u64::from_str_radix(&line.fingerprint, 16)
            {
                lines.insert(
                    line.summary.unit,
                    (offset, body.len(), fp, line.summary.verdict),
                );
            }
            offset += n as u64;
        }
        Ok(JournalIndex { lines })
    }
    /// The unit's last whole journal line, without its newline.
    fn raw(&self, file: &mut std::fs::File, unit: &str) -> Option<Vec<u8>> {
        let (offset, len, _, _) = self.lines.get(unit)?;
        let mut buf = vec![0u8; *len];
        file.seek(std::io::SeekFrom::Start(*offset)).ok()?;
        file.read_exact(&mut buf).ok()?;
        Some(buf)
    }
}

/// The journal opened for appending, ending in a newline (a line cut short stays alone).
fn open_journal(path: &Path) -> Result<std::fs::File> {
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .read(true)
        .open(path)
        .map_err(|e| Error::io(path, e, "cannot open the batch's journal"))?;
    let len = f
        .metadata()
        .map_err(|e| Error::io(path, e, "cannot read the batch's journal"))?
        .len();
    if len > 0 {
        let mut last = [0u8; 1];
        f.seek(std::io::SeekFrom::Start(len - 1))
            .and_then(|_| f.read_exact(&mut last))
            .map_err(|e| Error::io(path, e, "cannot read the batch's journal"))?;
        if last[0] != b'\n' {
            f.write_all(b"\n")
                .map_err(|e| Error::io(path, e, "cannot write the batch's journal"))?;
        }
    }
    Ok(f)
}

/// The calibration file of a unit in the output folder.
pub fn unit_file(out_dir: &Path, unit: &str) -> PathBuf {
    out_dir.join(format!("{unit}.json"))
}

/// What the calibrating threads hand the writing thread.
struct Finished {
    summary: UnitSummary,
    json: Option<String>,
    /// The guard of a unit whose calibration file exists already (a rerun); a new file in the
    /// output folder needs none (see [`Inspector`]).
    guard: Option<OutputGuard>,
    fingerprint: u64,
    skipped: bool,
}

/// What the writing thread hands the committing thread: the unit's calibration file staged
/// (written, not yet synced nor renamed), or the reason it could not be.
struct Staged {
    summary: UnitSummary,
    file: Option<StagedFile>,
    fingerprint: u64,
    skipped: bool,
}

/// The longest a finished unit waits for others to share its group commit.
const GROUP_WAIT: Duration = Duration::from_millis(50);
/// The most units in one group commit.
const GROUP_MAX: usize = 512;
/// Units staged and not yet committed, at most (what the committing thread may lag behind).
const STAGED_MAX: usize = 2 * GROUP_MAX;

/// What the batch resolves once rather than per unit: the output folder (its canonical path
/// and the names in it when the batch started) and the canonical folder of each folder the
/// units' inputs are in.
struct Inspector {
    out_canon: PathBuf,
    existing: HashSet<std::ffi::OsString>,
    folders: Mutex<HashMap<PathBuf, Option<PathBuf>>>,
}

impl Inspector {
    fn new(out: &Path) -> Result<Inspector> {
        let out_canon = std::fs::canonicalize(out)
            .map_err(|e| Error::io(out, e, "cannot resolve the output folder"))?;
        let existing = std::fs::read_dir(out)
            .map_err(|e| Error::io(out, e, "cannot list the output folder"))?
            .filter_map(|e| e.ok().map(|e| e.file_name()))
            .collect();
        Ok(Inspector {
            out_canon,
            existing,
            folders: Mutex::new(HashMap::new()),
        })
    }

    /// Whether the output folder had a file of this name when the batch started.
    fn exists(&self, name: &str) -> bool {
        self.existing.contains(std::ffi::OsStr::new(name))
    }

    /// The canonical folder of a file (its folder resolved once per folder; a symbolic link
    /// resolved itself).
    fn folder(&self, p: &Path, link: bool) -> Option<PathBuf> {
        if link {
            return Some(std::fs::canonicalize(p).ok()?.parent()?.to_path_buf());
        }
        let parent = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut folders = self.folders.lock().unwrap_or_else(|e| e.into_inner());
        folders
            .entry(parent)
            .or_insert_with_key(|d| std::fs::canonicalize(d).ok())
            .clone()
    }

    /// The unit's fingerprint ([`fingerprint`]) and, when one of its inputs lies in the output
    /// folder, that input: one `stat` per input.
    fn inspect(&self, req: &UnitRequest) -> (u64, Option<PathBuf>) {
        let mut inside = None;
        let fp = fingerprint_with(req, |p| {
            let m = std::fs::symlink_metadata(p).ok()?;
            let link = m.file_type().is_symlink();
            if inside.is_none() && self.folder(p, link).as_deref() == Some(&self.out_canon) {
                inside = Some(p.to_path_buf());
            }
            if link {
                std::fs::metadata(p).ok()
            } else {
                Some(m)
            }
        });
        (fp, inside)
    }
}

/// Whether a unit's calibration file is there and whole (it parses): a journal line is
/// trusted only with it (docs/method.md 12.6: a crash may have lost the file's rename).
fn file_whole(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| serde_json::from_slice::<serde::de::IgnoredAny>(&b).is_ok())
}

/// Calibrate the units `names` (in their order; `prepare(i)` makes unit `i`'s request on the
/// calibrating thread, or says why it cannot: that unit's `error`) into `options.out_dir`,
/// skipping those the journal has, and write the summary of every finished unit
/// ([`SUMMARY_CSV`], [`SUMMARY_JSONL`]). The units are signed off against `ctx`'s spec.
///
/// The calibration files are written in group commits ([`crate::io::atomic::commit_group`]):
/// the writing thread stages each file as its unit finishes, the committing thread makes the
/// staged files durable with one sync of the file system for the units finished within 50 ms
/// (at most 512), renames them into place and then appends their units to the journal.
/// At the end the file system is synced once more, so that every rename is durable too.
///
/// # Errors
/// When the output folder cannot be made or written, or the journal or summary cannot be
/// read or written; a unit's own failure is its `error` row, never an error of the batch.
pub fn run_batch(
    names: &[String],
    prepare: &(dyn Fn(usize) -> std::result::Result<UnitRequest, String> + Sync),
    ctx: &BatchContext,
    options: &BatchOptions,
    control: &BatchControl<'_>,
) -> Result<BatchReport> {
    let start = Instant::now();
    let out = &options.out_dir;
    std::fs::create_dir_all(out)
        .map_err(|e| Error::io(out, e, "cannot create the output folder"))?;
    let inspector = Inspector::new(out)?;
    let journal_path = out.join(JOURNAL);
    let summary_csv = out.join(SUMMARY_CSV);
    let summary_jsonl = out.join(SUMMARY_JSONL);
    let batch_guard = OutputGuard::new(&options.inputs).force(options.force);
    batch_guard.check_all(&[&summary_csv, &summary_jsonl, &journal_path])?;
    let previous = if options.redo {
        JournalIndex {
            lines: HashMap::new(),
        }
    } else {
        JournalIndex::read(&journal_path)?
    };
    let mut journal = open_journal(&journal_path)?;
    let total = names.len();
    let done = AtomicUsize::new(0);
    let skipped = AtomicUsize::new(0);
    let failures = AtomicUsize::new(0);
    let calibrated = AtomicUsize::new(0);
    let write_error: Mutex<Option<Error>> = Mutex::new(None);
    let (tx, rx) = mpsc::sync_channel::<Finished>(2 * options.writers.max(1));
    let (staged_tx, staged_rx) = mpsc::sync_channel::<Staged>(STAGED_MAX);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.unwrap_or(0))
        .thread_name(|k| format!("accalib-batch-{k}"))
        .build()
        .map_err(|e| Error::InvalidOption {
            option: "threads".into(),
            reason: format!("cannot start the calibrating threads: {e}"),
        })?;
    std::thread::scope(|scope| {
        // The writing thread: each unit's calibration file staged (a temporary file, no sync).
        let inspector = &inspector;
        scope.spawn(move || {
            for item in rx {
                let mut summary = item.summary;
                let file = match &item.json {
                    None => None,
                    Some(json) => {
                        let path = unit_file(out, &summary.unit);
                        match StagedFile::stage(&path, json.as_bytes(), item.guard.as_ref()) {
                            Ok(f) => Some(f),
                            Err(e) => {
                                summary = not_written(&summary.unit, &e);
                                None
                            }
                        }
                    }
                };
                let staged = Staged {
                    summary,
                    file,
                    fingerprint: item.fingerprint,
                    skipped: item.skipped,
                };
                if staged_tx.send(staged).is_err() {
                    break;
                }
            }
        });
        // The committing thread: groups of staged files made durable at once, renamed, then
        // journaled.
        let (journal, done, skipped, failures, write_error) =
            (&mut journal, &done, &skipped, &failures, &write_error);
        scope.spawn(move || {
            let mut renamed = false;
            while let Ok(first) = staged_rx.recv() {
                let deadline = Instant::now() + GROUP_WAIT;
                let mut group = vec![first];
                while group.len() < GROUP_MAX {
                    let left = deadline.saturating_duration_since(Instant::now());
                    match staged_rx.recv_timeout(left) {
                        Ok(s) => group.push(s),
                        Err(_) => break,
                    }
                }
                let mut files = Vec::new();
                let mut owners = Vec::new();
                for (k, s) in group.iter_mut().enumerate() {
                    if let Some(f) = s.file.take() {
                        files.push(f);
                        owners.push(k);
                    }
                }
                for (k, res) in owners.into_iter().zip(commit_group(out, files)) {
                    let s = &mut group[k];
                    match res {
                        Ok(()) => {
                            renamed = true;
                            s.summary.file = Some(format!("{}.json", s.summary.unit));
                        }
                        Err(e) => s.summary = not_written(&s.summary.unit, &e),
                    }
                }
                let mut text = String::new();
                for s in group.iter().filter(|s| !s.skipped) {
                    let line = JournalLine {
                        fingerprint: format!("{:016x}", s.fingerprint),
                        summary: s.summary.clone(),
                    };
                    text.push_str(
                        &serde_json::to_string(&line)
                            .expect("a summary row serialises (plain data)"),
                    );
                    text.push('\n');
                }
                if journal.write_all(text.as_bytes()).is_err() {
                    let mut w = write_error.lock().unwrap_or_else(|e| e.into_inner());
                    w.get_or_insert_with(|| {
                        Error::io_other(
                            out,
                            std::io::ErrorKind::Other,
                            "cannot append to the batch's journal (is the disk full?)".into(),
                        )
                    });
                }
                for s in &group {
                    if s.skipped {
                        skipped.fetch_add(1, Ordering::Relaxed);
                    }
                    if s.summary.verdict != Verdict::Pass {
                        failures.fetch_add(1, Ordering::Relaxed);
                    }
                    let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                    (control.progress)(BatchProgress {
                        done: d,
                        total,
                        skipped: skipped.load(Ordering::Relaxed),
                        failures: failures.load(Ordering::Relaxed),
                    });
                }
            }
            // Every rename of the batch durable before the summary is written.
            if renamed && let Err(e) = crate::io::atomic::sync_file_system(out) {
                let mut w = write_error.lock().unwrap_or_else(|e| e.into_inner());
                w.get_or_insert(e);
            }
        });
        let unit_guard = |req: &UnitRequest| {
            let mut g =
                OutputGuard::new(req.inputs.iter().chain(&options.inputs)).force(options.force);
            g.add_input(&journal_path);
            g
        };
        pool.install(|| {
            (0..total).into_par_iter().for_each_with(tx, |tx, i| {
                if control.cancel.load(Ordering::Relaxed) {
                    return;
                }
                let item = match prepare(i) {
                    Err(reason) => {
                        calibrated.fetch_add(1, Ordering::Relaxed);
                        Finished {
                            summary: UnitSummary::error(&names[i], reason),
                            json: None,
                            guard: None,
                            fingerprint: 0,
                            skipped: false,
                        }
                    }
                    Ok(req) => {
                        let (fp, inside) = inspector.inspect(&req);
                        let known = previous.lines.get(&req.unit);
                        let name = format!("{}.json", req.unit);
                        let exists = inspector.exists(&name);
                        match known {
                            Some((_, _, f, v))
                                if *f == fp
                                    && *v != Verdict::Error
                                    && exists
                                    && file_whole(&out.join(&name)) =>
                            {
                                Finished {
                                    summary: UnitSummary::error(&req.unit, String::new())
                                        .with_verdict(*v),
                                    json: None,
                                    guard: None,
                                    fingerprint: fp,
                                    skipped: true,
                                }
                            }
                            _ => {
                                calibrated.fetch_add(1, Ordering::Relaxed);
                                if let Some(p) = inside {
                                    Finished {
                                        summary: UnitSummary::error(
                                            &req.unit,
                                            format!("its file `{}` is in the output folder, where the batch writes; move the units' files out of it or write elsewhere (-o)", p.display()),
                                        ),
                                        json: None,
                                        guard: None,
                                        fingerprint: fp,
                                        skipped: false,
                                    }
                                } else {
                                    let UnitOutcome {
                                        summary,
                                        calibration,
                                    } = calibrate_unit(&req, ctx);
                                    Finished {
                                        json: calibration.map(|c| {
                                            let mut t = c.to_json();
                                            t.push('\n');
                                            t
                                        }),
                                        summary,
                                        guard: exists.then(|| unit_guard(&req)),
                                        fingerprint: fp,
                                        skipped: false,
                                    }
                                }
                            }
                        }
                    }
                };
                let _ = tx.send(item);
            });
        });
    });
    if let Some(e) = write_error.lock().unwrap_or_else(|e| e.into_inner()).take() {
        return Err(e);
    }
    let interrupted =
        control.cancel.load(Ordering::Relaxed) && done.load(Ordering::Relaxed) < total;
    drop(journal);
    let mut report =
        pool.install(|| write_summary(names, &journal_path, ctx, options, &batch_guard))?;
    report.total = total;
    report.calibrated = calibrated.load(Ordering::Relaxed);
    report.skipped = skipped.load(Ordering::Relaxed);
    report.interrupted = interrupted;
    report.summary_csv = summary_csv;
    report.summary_jsonl = summary_jsonl;
    report.elapsed = start.elapsed();
    Ok(report)
}

/// The row of a unit whose calibration was computed but whose file could not be written.
fn not_written(unit: &str, e: &Error) -> UnitSummary {
    UnitSummary::error(
        unit,
        format!("the calibration was computed but its file cannot be written: {e}"),
    )
}

impl UnitSummary {
    fn with_verdict(mut self, v: Verdict) -> UnitSummary {
        self.verdict = v;
        self
    }
}

/// A unit's row as the summary shows it: signed off again against today's spec (a stored row
/// keeps its checks' reasons; the limits are applied anew).
fn resign(row: UnitSummary, ctx: &BatchContext) -> UnitSummary {
    crate::batch::spec::resign(row, ctx.spec.as_ref())
}

/// The units are read back from the journal and formatted in chunks of this many, each
/// chunk in parallel (what the summary holds at once).
const SUMMARY_CHUNK: usize = 1024;

/// A unit's journal line, formatted for the summary.
struct Formatted {
    raw: Vec<u8>,
    row: UnitSummary,
    csv: Vec<String>,
    json: String,
    suspects: Vec<(Param, f64, f64)>,
}

/// Read the journal, and write the summary (in the units' order, only units that finished)
/// and the compacted journal. The journal is read twice, chunk by chunk (the fleet's
/// estimates, then the rows), and each chunk is parsed and formatted in parallel.
fn write_summary(
    names: &[String],
    journal_path: &Path,
    ctx: &BatchContext,
    options: &BatchOptions,
    guard: &OutputGuard,
) -> Result<BatchReport> {
    let index = JournalIndex::read(journal_path)?;
    let mut file = std::fs::File::open(journal_path)
        .map_err(|e| Error::io(journal_path, e, "cannot read the batch's journal"))?;
    // The raw journal lines of a chunk of units (those that finished).
    let raw_lines = |file: &mut std::fs::File, chunk: &[String]| -> Vec<Vec<u8>> {
        chunk.iter().filter_map(|n| index.raw(file, n)).collect()
    };
    let mut values: [Vec<f64>; PARAM_COUNT] = Default::default();
    let mut plans: HashMap<String, usize> = HashMap::new();
    for chunk in names.chunks(SUMMARY_CHUNK) {
        let raw = raw_lines(&mut file, chunk);
        let rows: Vec<UnitSummary> = raw
            .par_iter()
            .filter_map(|l| serde_json::from_slice::<JournalLine>(l).ok())
            .map(|l| l.summary)
            .collect();
        for row in rows.iter().filter(|r| r.calibrated()) {
            for (j, p) in row.parameters.iter().enumerate() {
                if let Some(v) = p.value {
                    values[j].push(v);
                }
            }
            if let Some(p) = &row.plan {
                *plans.entry(p.clone()).or_default() += 1;
            }
        }
    }
    let fleet = Fleet::from_values(&values, options.suspect_z);
    let csv_path = options.out_dir.join(SUMMARY_CSV);
    let jsonl_path = options.out_dir.join(SUMMARY_JSONL);
    let mut csv_file = AtomicFile::create_guarded(&csv_path, guard)?;
    let mut jsonl_file = AtomicFile::create_guarded(&jsonl_path, guard)?;
    let mut journal_out = AtomicFile::create_guarded(journal_path, guard)?;
    let csv_err =
        |e: csv::Error| Error::io_other(&csv_path, std::io::ErrorKind::Other, e.to_string());
    let io = |p: &Path, e: std::io::Error| Error::io(p, e, "cannot write the batch's summary");
    let mut counts = [0usize; 4];
    let mut suspects = Vec::new();
    let mut not_passed = Vec::new();
    {
        let mut w = csv::Writer::from_writer(csv_file.writer());
        w.write_record(csv_header()).map_err(csv_err)?;
        for chunk in names.chunks(SUMMARY_CHUNK) {
            let raw = raw_lines(&mut file, chunk);
            let done: Vec<Formatted> = raw
                .into_par_iter()
                .filter_map(|raw| {
                    let line = serde_json::from_slice::<JournalLine>(&raw).ok()?;
                    let row = resign(line.summary, ctx);
                    let vals: [Option<f64>; PARAM_COUNT] =
                        std::array::from_fn(|j| row.parameters[j].value);
                    let z = if row.calibrated() {
                        fleet.z(&vals)
                    } else {
                        [None; PARAM_COUNT]
                    };
                    let sus = fleet.suspect(&z);
                    Some(Formatted {
                        csv: csv_row(&row, &z, &sus),
                        json: json_line(&row, &z, &sus),
                        suspects: sus
                            .iter()
                            .map(|p| {
                                (
                                    *p,
                                    vals[p.index()].unwrap_or(f64::NAN),
                                    z[p.index()].unwrap_or(f64::NAN),
                                )
                            })
                            .collect(),
                        raw,
                        row,
                    })
                })
                .collect();
            for f in done {
                journal_out
                    .write_all(&f.raw)
                    .and_then(|()| journal_out.write_all(b"\n"))
                    .map_err(|e| io(journal_path, e))?;
                for (p, v, z) in f.suspects {
                    suspects.push((f.row.unit.clone(), p, v, z));
                }
                counts[Verdict::ALL
                    .iter()
                    .position(|v| *v == f.row.verdict)
                    .unwrap_or(3)] += 1;
                if f.row.verdict != Verdict::Pass {
                    not_passed.push((f.row.unit.clone(), f.row.verdict, f.row.reason()));
                }
                w.write_record(&f.csv).map_err(csv_err)?;
                jsonl_file
                    .write_all(f.json.as_bytes())
                    .and_then(|()| jsonl_file.write_all(b"\n"))
                    .map_err(|e| io(&jsonl_path, e))?;
            }
        }
        // Units of other manifests stay in the journal.
        let ours: std::collections::HashSet<&str> = names.iter().map(String::as_str).collect();
        let mut others: Vec<(&String, &JournalEntry)> = index
            .lines
            .iter()
            .filter(|(u, _)| !ours.contains(u.as_str()))
            .collect();
        others.sort_by_key(|(_, v)| v.0);
        for (u, _) in others {
            if let Some(raw) = index.raw(&mut file, u) {
                journal_out
                    .write_all(&raw)
                    .and_then(|()| journal_out.write_all(b"\n"))
                    .map_err(|e| io(journal_path, e))?;
            }
        }
        w.flush().map_err(|e| io(&csv_path, e))?;
    }
    let main_plan = plans
        .into_iter()
        .max_by_key(|(p, n)| (*n, std::cmp::Reverse(p.clone())))
        .map(|(p, _)| p);
    crate::io::atomic::commit_all(vec![csv_file, jsonl_file, journal_out])?;
    Ok(BatchReport {
        total: names.len(),
        calibrated: 0,
        skipped: 0,
        counts,
        interrupted: false,
        fleet,
        values,
        suspects,
        not_passed,
        main_plan,
        summary_csv: PathBuf::new(),
        summary_jsonl: PathBuf::new(),
        elapsed: Duration::ZERO,
    })
}

/// Calibrate units held in memory, in parallel (`threads`, `None` every core), each signed
/// off against `ctx`'s spec: the outcomes in the requests' order. No file is written.
pub fn calibrate_all(
    requests: &[UnitRequest],
    ctx: &BatchContext,
    threads: Option<usize>,
) -> Result<Vec<UnitOutcome>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::InvalidOption {
            option: "threads".into(),
            reason: format!("cannot start the calibrating threads: {e}"),
        })?;
    Ok(pool.install(|| {
        requests
            .par_iter()
            .map(|r| calibrate_unit(r, ctx))
            .collect()
    }))
}

/// The fleet statistics of a set of rows (their calibrated units' estimates).
pub fn fleet_of(rows: &[UnitSummary], threshold: f64) -> Fleet {
    let mut values: [Vec<f64>; PARAM_COUNT] = Default::default();
    for r in rows.iter().filter(|r| r.calibrated()) {
        for (j, p) in r.parameters.iter().enumerate() {
            if let Some(v) = p.value {
                values[j].push(v);
            }
        }
    }
    Fleet::from_values(&values, threshold)
}
