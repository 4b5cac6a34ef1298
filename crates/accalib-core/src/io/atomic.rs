//! Output files written whole or not at all, and never over something that is not an output.
//!
//! * A temporary file beside the target (`.NAME.tmp-PID-N`, created new) is filled, synced and
//!   renamed over the target; on any error, and when an [`AtomicFile`] is dropped without
//!   [`AtomicFile::commit`], it is removed. Temporary files still open are listed, so a signal
//!   handler can remove them ([`remove_pending`]; the CLI does so on SIGINT, SIGTERM and SIGHUP).
//! * Only a regular file is replaced: a directory, a FIFO, a device node or a socket as the
//!   target is refused (it was replaced by a regular file before). A symbolic link is written
//!   *through*: its target file is replaced and the link is kept (a dangling link creates its
//!   target).
//! * An output that is the same file as an input (same device and inode, whatever the path
//!   says: `./x`, a hard link and a symbolic link to the input are all the input) is refused
//!   before anything is written ([`check_not_input`]); a command lists every input it reads
//!   (data, plan, sections, calibration, gyro file) in an [`OutputGuard`], which checks every
//!   output against all of them and the outputs against each other.
//! * A read-only target (no write permission, `chmod 444`) is refused unless the guard is
//!   forced (`--force`, `force=True`): replacing it by a rename would bypass its permission.
//! * Several files of one command are written all or none ([`commit_all`]): every temporary
//!   file is filled and synced first, then they are renamed in turn, and when a rename fails
//!   the files already replaced are put back.
//!
//! **Durability.** A file written by [`AtomicFile`] (and every function here but the group
//! commit) is synced (`fsync`) before it is renamed: when the call returns its content is on
//! disk, and the rename reaches the disk with the file system's next commit (on ext4 within
//! its commit interval, 5 s by default, or at the next sync). Many files written at once (a
//! batch's calibration files, docs/method.md 12.6) are written in a **group commit**
//! ([`StagedFile`], [`commit_group`]): each is written to its temporary file without a sync,
//! then one `syncfs` of the file system they are on (Linux; elsewhere each file is synced as it
//! is staged) makes all of them durable at once, and only then are they renamed in turn. So a
//! name never shows a file that is not whole on disk, as with one file; what a crash can lose is
//! the renames since the last commit of the file system, which leaves the old content (or no
//! file) under that name, never a part of the new one. A caller that records a renamed file
//! elsewhere (the batch's journal) checks the file is there and whole before trusting the
//! record, and [`sync_file_system`] makes the renames themselves durable (the batch does so once
//! at its end).
//!
//! Entry points: [`write_atomic`], [`write_atomic_with`], [`AtomicFile`], [`commit_all`],
//! [`StagedFile`], [`commit_group`], [`sync_file_system`], [`OutputGuard`],
//! [`check_not_input`], [`remove_pending`].

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Temporary files created and not yet renamed or removed.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// This process's id, asked of the system once (it names the temporary files).
fn pid() -> u32 {
    static PID: std::sync::OnceLock<u32> = std::sync::OnceLock::new();
    *PID.get_or_init(std::process::id)
}

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

fn forget(tmp: &Path) {
    pending().retain(|p| p != tmp);
}

/// Remove every temporary file an [`AtomicFile`] of this process still holds; returns how
/// many were removed. For signal handlers (the process is about to exit): the targets are
/// left as they were.
pub fn remove_pending() -> usize {
    let list = std::mem::take(&mut *pending());
    list.iter()
        .filter(|p| std::fs::remove_file(p).is_ok())
        .count()
}

/// What kind of thing a path is, in words, for the refusal.
fn kind_of(ft: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if ft.is_char_device() {
            return "a character device";
        }
        if ft.is_block_device() {
            return "a block device";
        }
        if ft.is_socket() {
            return "a socket";
        }
    }
    if ft.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// The file an output path really names: symbolic links followed (also a dangling one, whose
/// target is created), and checked to be a regular file or absent.
pub fn resolve_output(path: &Path) -> Result<PathBuf> {
    let mut target = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&target) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(target),
            Err(e) => return Err(Error::io(path, e, "cannot inspect the output path")),
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&target)
                    .map_err(|e| Error::io(path, e, "cannot read the symbolic link"))?;
                target = match target.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            Ok(m) if m.file_type().is_file() => return Ok(target),
            Ok(m) => {
                return Err(Error::io_other(
                    path,
                    std::io::ErrorKind::InvalidInput,
                    format!(
                        "the output `{}` is {}; accalib replaces only regular files (nothing was written); give the path of a file to write",
                        target.display(),
                        kind_of(&m.file_type())
                    ),
                ));
            }
        }
    }
    Err(Error::io_other(
        path,
        std::io::ErrorKind::InvalidInput,
        "too many levels of symbolic links in the output path (nothing was written)".into(),
    ))
}

/// The identity of a file (device and inode on Unix; the canonical path elsewhere).
fn identity(path: &Path) -> Option<(u64, u64, PathBuf)> {
    let m = std::fs::metadata(path).ok()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        Some((m.dev(), m.ino(), PathBuf::new()))
    }
    #[cfg(not(unix))]
    {
        let _ = m;
        Some((0, 0, std::fs::canonicalize(path).ok()?))
    }
}

/// Refuse an output that is the same file as one of the inputs (compared by device and inode,
/// so `./x.csv`, a hard link or a symbolic link to the input are all caught).
pub fn check_not_input(output: &Path, inputs: &[&Path]) -> Result<()> {
    let Some(out) = identity(output) else {
        return Ok(());
    };
    for input in inputs {
        if identity(input).as_ref() == Some(&out) {
            return Err(Error::io_other(
                output,
                std::io::ErrorKind::AlreadyExists,
                format!(
                    "the output is the same file as the input `{}`; writing it would destroy the input (nothing was written); give another output path",
                    input.display()
                ),
            ));
        }
    }
    Ok(())
}

/// The identity of an output, existing or not: the file's identity when it exists (after
/// following links), else the canonical directory and the name it will have.
fn output_identity(path: &Path) -> Option<(u64, u64, PathBuf)> {
    if let Some(id) = identity(path) {
        return Some(id);
    }
    let target = resolve_output(path).ok()?;
    let name = target.file_name()?;
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Some((0, 0, std::fs::canonicalize(dir).ok()?.join(name)))
}

/// Refuse a read-only target (no write permission for anyone, or none for this process).
fn check_writable(output: &Path) -> Result<()> {
    let target = resolve_output(output)?;
    let Ok(meta) = std::fs::metadata(&target) else {
        return Ok(());
    };
    let denied = meta.permissions().readonly()
        || matches!(
            std::fs::OpenOptions::new().append(true).open(&target),
            Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied
        );
    if denied {
        return Err(Error::io_other(
            output,
            std::io::ErrorKind::PermissionDenied,
            "the output is a read-only file; accalib does not replace it (nothing was written): give another output path, or force it (--force on the command line, force=True in Python)".into(),
        ));
    }
    Ok(())
}

/// What a command may not write over: every input it reads (compared by identity, so another
/// name, a hard link or a symbolic link is still the input), another of its own outputs, and a
/// read-only file unless forced. Check every output before writing any ([`OutputGuard::check_all`]);
/// [`AtomicFile::create_guarded`] checks again when the file is opened.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct OutputGuard {
    inputs: Vec<PathBuf>,
    force: bool,
}

impl OutputGuard {
    /// A guard over these inputs (paths that do not exist are no file to protect).
    pub fn new<P: AsRef<Path>>(inputs: impl IntoIterator<Item = P>) -> OutputGuard {
        OutputGuard {
            inputs: inputs
                .into_iter()
                .map(|p| p.as_ref().to_path_buf())
                .collect(),
            force: false,
        }
    }

    /// Whether a read-only target may be replaced.
    #[must_use]
    pub fn force(mut self, force: bool) -> OutputGuard {
        self.force = force;
        self
    }

    /// One more input.
    pub fn add_input(&mut self, input: impl AsRef<Path>) {
        self.inputs.push(input.as_ref().to_path_buf());
    }

    /// The inputs.
    pub fn inputs(&self) -> &[PathBuf] {
        &self.inputs
    }

    /// Check one output: a regular file or nothing ([`resolve_output`]), not an input, and
    /// writable unless forced.
    pub fn check(&self, output: &Path) -> Result<()> {
        resolve_output(output)?;
        let inputs: Vec<&Path> = self.inputs.iter().map(PathBuf::as_path).collect();
        check_not_input(output, &inputs)?;
        if !self.force {
            check_writable(output)?;
        }
        Ok(())
    }

    /// Check every output of a command, and that no two of them are the same file.
    pub fn check_all(&self, outputs: &[&Path]) -> Result<()> {
        for (k, out) in outputs.iter().enumerate() {
            self.check(out)?;
            let id = output_identity(out);
            if let Some(first) = outputs[..k]
                .iter()
                .find(|o| id.is_some() && output_identity(o) == id)
            {
                return Err(Error::io_other(
                    out,
                    std::io::ErrorKind::AlreadyExists,
                    format!(
                        "the output is the same file as the output `{}`; one would overwrite the other (nothing was written): give each output its own path",
                        first.display()
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The temporary file beside `dir/name`: `.NAME.tmp-PID-N`, N counting this process's files.
/// The temporary file beside `target` (the resolved output of the `path` the user gave, named
/// in the error when `target` is no file path).
fn temporary_beside(path: &Path, target: &Path) -> Result<PathBuf> {
    let name = target.file_name().ok_or_else(|| {
        Error::io_other(
            path,
            std::io::ErrorKind::InvalidInput,
            "not a file path; give the name of the file to write".into(),
        )
    })?;
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok(temporary_name(&dir, name))
}

fn temporary_name(dir: &Path, name: &std::ffi::OsStr) -> PathBuf {
    dir.join(format!(
        ".{}.tmp-{}-{}",
        name.to_string_lossy(),
        pid(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ))
}

/// An output file being written: a temporary file beside the target, renamed over it by
/// [`AtomicFile::commit`], removed when dropped uncommitted.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    target: PathBuf,
    tmp: PathBuf,
    writer: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    /// Start writing `path` (refused when it names anything but a regular file or nothing,
    /// or a read-only file): [`AtomicFile::create_guarded`] with no inputs, not forced.
    pub fn create(path: &Path) -> Result<AtomicFile> {
        AtomicFile::create_guarded(path, &OutputGuard::default())
    }

    /// Start writing `path` once `guard` accepts it ([`OutputGuard::check`]).
    pub fn create_guarded(path: &Path, guard: &OutputGuard) -> Result<AtomicFile> {
        guard.check(path)?;
        let target = resolve_output(path)?;
        let tmp = temporary_beside(path, &target)?;
        let mut list = pending();
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| {
                Error::io(
                    path,
                    e,
                    "cannot create the output file (check that the directory exists and is writable; nothing was written)",
                )
            })?;
        list.push(tmp.clone());
        drop(list);
        if let Ok(m) = std::fs::metadata(&target) {
            let _ = std::fs::set_permissions(&tmp, m.permissions());
        }
        Ok(AtomicFile {
            path: path.to_path_buf(),
            target,
            tmp,
            writer: Some(std::io::BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// The path the caller gave.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The buffered temporary file to write into.
    pub fn writer(&mut self) -> &mut std::io::BufWriter<std::fs::File> {
        self.writer.as_mut().expect("present until commit or drop")
    }

    fn io_err(&self, e: std::io::Error) -> Error {
        Error::io(
            &self.path,
            e,
            "cannot write the output file (nothing was written)",
        )
    }

    /// Flush and sync the temporary file (the first half of a commit).
    fn finish(&mut self) -> Result<()> {
        let w = self.writer.take().expect("present until commit or drop");
        let f = w.into_inner().map_err(|e| self.io_err(e.into_error()))?;
        f.sync_all().map_err(|e| self.io_err(e))
    }

    /// Rename the temporary file over the target.
    fn rename(&self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.target).map_err(|e| self.io_err(e))?;
        forget(&self.tmp);
        Ok(())
    }

    /// Flush, sync and rename over the target: the file appears whole.
    pub fn commit(mut self) -> Result<()> {
        self.finish()?;
        self.rename()
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer().write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.writer().write_all(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.writer().flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if pending().contains(&self.tmp) {
            self.writer = None;
            let _ = std::fs::remove_file(&self.tmp);
            forget(&self.tmp);
        }
    }
}

/// Commit several files all or none: each is flushed and synced, then renamed in turn; when
/// a step fails, the files already renamed are restored to what they were (or removed when
/// they did not exist) and the remaining temporary files removed.
pub fn commit_all(mut files: Vec<AtomicFile>) -> Result<()> {
    for f in files.iter_mut() {
        f.finish()?;
    }
    // Keep the old contents of replaced targets until every rename has succeeded.
    let mut done: Vec<(PathBuf, Option<PathBuf>)> = Vec::new();
    let undo = |done: &[(PathBuf, Option<PathBuf>)]| {
        for (target, backup) in done.iter().rev() {
            match backup {
                Some(b) => {
                    let _ = std::fs::rename(b, target);
                }
                None => {
                    let _ = std::fs::remove_file(target);
                }
            }
        }
    };
    for f in &files {
        let backup = if f.target.exists() {
            let b = f.tmp.with_extension("old");
            if let Err(e) = std::fs::hard_link(&f.target, &b) {
                undo(&done);
                return Err(f.io_err(e));
            }
            Some(b)
        } else {
            None
        };
        if let Err(e) = f.rename() {
            if let Some(b) = &backup {
                let _ = std::fs::remove_file(b);
            }
            undo(&done);
            return Err(e);
        }
        done.push((f.target.clone(), backup));
    }
    for (_, b) in &done {
        if let Some(b) = b {
            let _ = std::fs::remove_file(b);
        }
    }
    Ok(())
}

/// A file of a group commit ([`commit_group`]): its content is in its temporary file beside
/// the target, not yet synced (on Linux) nor renamed. Dropped without being committed, the
/// temporary file is removed.
#[derive(Debug)]
pub struct StagedFile {
    target: PathBuf,
    tmp: PathBuf,
}

impl StagedFile {
    /// Write `bytes` to a new temporary file beside `path` (not synced on Linux: the group's
    /// `syncfs` does it), once `guard` accepts the path. With `guard` `None` the caller vouches
    /// that `path` names nothing yet and is no input (the batch knows its output folder's
    /// listing and that no input lies in it): nothing is inspected, the file is only created.
    ///
    /// # Errors
    /// When the guard refuses the path, or the file cannot be created or written (nothing is
    /// left behind).
    pub fn stage(path: &Path, bytes: &[u8], guard: Option<&OutputGuard>) -> Result<StagedFile> {
        let (target, existing) = match guard {
            Some(g) => {
                g.check(path)?;
                let target = resolve_output(path)?;
                let existing = std::fs::metadata(&target).ok();
                (target, existing)
            }
            None => (path.to_path_buf(), None),
        };
        let tmp = temporary_beside(path, &target)?;
        let io_err = |e: std::io::Error| {
            Error::io(
                path,
                e,
                "cannot write the output file (check that the directory exists and is writable; nothing was written)",
            )
        };
        let mut list = pending();
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(io_err)?;
        list.push(tmp.clone());
        drop(list);
        let staged = StagedFile { target, tmp };
        if let Some(m) = existing {
            let _ = std::fs::set_permissions(&staged.tmp, m.permissions());
        }
        file.write_all(bytes).map_err(io_err)?;
        #[cfg(not(target_os = "linux"))]
        file.sync_all().map_err(io_err)?;
        Ok(staged)
    }

    /// The file it will replace (symbolic links followed).
    pub fn target(&self) -> &Path {
        &self.target
    }

    fn rename(&self) -> std::io::Result<()> {
        std::fs::rename(&self.tmp, &self.target)?;
        forget(&self.tmp);
        Ok(())
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if pending().contains(&self.tmp) {
            let _ = std::fs::remove_file(&self.tmp);
            forget(&self.tmp);
        }
    }
}

/// Make the whole file system that `dir` is on durable: every file written and renamed on it so
/// far is on disk when this returns (`syncfs` on Linux; elsewhere nothing is left to do, since
/// every staged file was synced when staged).
///
/// # Errors
/// When `dir` cannot be opened or the system reports a write-back error.
pub fn sync_file_system(dir: &Path) -> Result<()> {
    #[cfg(target_os = "linux")]
    {
        let d = std::fs::File::open(dir)
            .map_err(|e| Error::io(dir, e, "cannot open the output folder to sync it"))?;
        rustix::fs::syncfs(&d).map_err(|e| {
            Error::io(
                dir,
                std::io::Error::from(e),
                "cannot make the output files durable (syncfs failed: is the disk full or failing?)",
            )
        })?;
    }
    #[cfg(not(target_os = "linux"))]
    let _ = dir;
    Ok(())
}

/// Commit a group of staged files, all in folder `dir`'s file system: one
/// [`sync_file_system`] makes every temporary file durable, then each is renamed over its
/// target. The result per file, in order: a file whose rename fails (or every file, when the
/// sync fails) is not written and its temporary file is removed; the others are in place.
pub fn commit_group(dir: &Path, files: Vec<StagedFile>) -> Vec<Result<()>> {
    if files.is_empty() {
        return Vec::new();
    }
    if let Err(e) = sync_file_system(dir) {
        let msg = e.to_string();
        return files
            .into_iter()
            .map(|f| {
                Err(Error::io_other(
                    &f.target,
                    std::io::ErrorKind::Other,
                    format!("{msg} (nothing was written)"),
                ))
            })
            .collect();
    }
    files
        .into_iter()
        .map(|f| {
            f.rename().map_err(|e| {
                Error::io(
                    &f.target,
                    e,
                    "cannot write the output file (nothing was written)",
                )
            })
        })
        .collect()
}

/// Write a file whole or not at all ([`AtomicFile`]; a read-only target is refused).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_guarded(path, bytes, &OutputGuard::default())
}

/// [`write_atomic`] once `guard` accepts the path.
pub fn write_atomic_guarded(path: &Path, bytes: &[u8], guard: &OutputGuard) -> Result<()> {
    write_atomic_with_guarded(path, guard, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], with the content produced by a closure writing to a buffered file.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    write_atomic_with_guarded(path, &OutputGuard::default(), fill)
}

/// [`write_atomic_with`] once `guard` accepts the path.
pub fn write_atomic_with_guarded(
    path: &Path,
    guard: &OutputGuard,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let mut f = AtomicFile::create_guarded(path, guard)?;
    fill(f.writer()).map_err(|e| f.io_err(e))?;
    f.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory of this test in the target's scratch folder (no fixed path in the
    /// system's temporary folder: two runs at once do not collide).
    fn dir(name: &str) -> PathBuf {
        static N: AtomicUsize = AtomicUsize::new(0);
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/tmp");
        let d = base.join(format!(
            "accalib-atomic-{name}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn leftovers(d: &Path) -> Vec<String> {
        std::fs::read_dir(d)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().to_string())
            .filter(|n| n.contains(".tmp-"))
            .collect()
    }

    #[test]
    fn atomic_write_leaves_nothing_on_failure() {
        let d = dir("fail");
        let target = d.join("missing-subdir").join("out.json");
        assert!(matches!(write_atomic(&target, b"x"), Err(Error::Io { .. })));
        let ok = d.join("out.json");
        write_atomic(&ok, b"hello").unwrap();
        assert_eq!(std::fs::read(&ok).unwrap(), b"hello");
        let e = write_atomic_with(&ok, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("bad row"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("nothing was written"), "{e}");
        assert_eq!(std::fs::read(&ok).unwrap(), b"hello");
        {
            let mut f = AtomicFile::create(&ok).unwrap();
            f.write_all(b"dropped").unwrap();
        }
        assert_eq!(std::fs::read(&ok).unwrap(), b"hello");
        assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn refuses_non_regular_targets_and_writes_through_symlinks() {
        let d = dir("kinds");
        let e = write_atomic(&d, b"x").unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        let real = d.join("real.json");
        std::fs::write(&real, b"old").unwrap();
        let link = d.join("link.json");
        std::os::unix::fs::symlink("real.json", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
        let e = write_atomic(Path::new("/dev/null"), b"x").unwrap_err();
        assert!(e.to_string().contains("character device"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn same_file_as_input_is_refused() {
        let d = dir("same");
        let input = d.join("x.csv");
        std::fs::write(&input, b"data").unwrap();
        let other = d.join(".").join("x.csv");
        let e = check_not_input(&other, &[&input]).unwrap_err();
        assert!(e.to_string().contains("same file as the input"), "{e}");
        assert!(check_not_input(&d.join("y.csv"), &[&input]).is_ok());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn the_guard_refuses_inputs_read_only_files_and_twin_outputs() {
        use std::os::unix::fs::PermissionsExt;
        let d = dir("guard");
        let input = d.join("cal.json");
        std::fs::write(&input, b"input").unwrap();
        std::os::unix::fs::symlink("cal.json", d.join("cal.link.svg")).unwrap();
        let guard = OutputGuard::new([&input]);
        for out in [
            input.clone(),
            d.join("cal.link.svg"),
            d.join(".").join("cal.json"),
        ] {
            let e = write_atomic_guarded(&out, b"x", &guard).unwrap_err();
            assert!(e.to_string().contains("same file as the input"), "{e}");
        }
        assert_eq!(std::fs::read(&input).unwrap(), b"input");
        let ro = d.join("ro.json");
        std::fs::write(&ro, b"keep").unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
        let e = write_atomic(&ro, b"x").unwrap_err();
        assert!(e.to_string().contains("read-only"), "{e}");
        assert_eq!(std::fs::read(&ro).unwrap(), b"keep");
        write_atomic_guarded(&ro, b"forced", &OutputGuard::default().force(true)).unwrap();
        assert_eq!(std::fs::read(&ro).unwrap(), b"forced");
        // Forcing never lets an input be written.
        let e = write_atomic_guarded(&input, b"x", &guard.clone().force(true)).unwrap_err();
        assert!(e.to_string().contains("same file as the input"), "{e}");
        let (a, b) = (d.join("a.csv"), d.join(".").join("a.csv"));
        let e = guard.check_all(&[&a, &b]).unwrap_err();
        assert!(e.to_string().contains("same file as the output"), "{e}");
        guard.check_all(&[&a, &d.join("b.csv")]).unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn several_files_all_or_none() {
        let d = dir("all");
        let a = d.join("a.csv");
        std::fs::write(&a, b"old a").unwrap();
        let mut fa = AtomicFile::create(&a).unwrap();
        fa.write_all(b"new a").unwrap();
        assert!(AtomicFile::create(&d.join("missing").join("t.json")).is_err());
        drop(fa);
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        let mut fa = AtomicFile::create(&a).unwrap();
        fa.write_all(b"new a").unwrap();
        let mut fb = AtomicFile::create(&d.join("b.json")).unwrap();
        fb.write_all(b"b").unwrap();
        commit_all(vec![fa, fb]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"new a");
        assert_eq!(std::fs::read(d.join("b.json")).unwrap(), b"b");
        assert!(leftovers(&d).is_empty());
        // (Not `remove_pending`: it would remove the other tests' files being written.)
        assert!(
            pending().iter().all(|p| !p.starts_with(&d)),
            "nothing of this test is pending"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_group_commit_writes_every_file_whole_and_leaves_nothing() {
        use std::os::unix::fs::PermissionsExt;
        let d = dir("group");
        let old = d.join("old.json");
        std::fs::write(&old, b"before").unwrap();
        std::fs::set_permissions(&old, std::fs::Permissions::from_mode(0o600)).unwrap();
        let input = d.join("input.csv");
        std::fs::write(&input, b"data").unwrap();
        let guard = OutputGuard::new([&input]);
        let a = StagedFile::stage(&d.join("a.json"), b"a", None).unwrap();
        let b = StagedFile::stage(&old, b"after", Some(&guard)).unwrap();
        // Staged, nothing is under the names yet.
        assert!(!d.join("a.json").exists());
        assert_eq!(std::fs::read(&old).unwrap(), b"before");
        assert_eq!(leftovers(&d).len(), 2);
        let e = StagedFile::stage(&input, b"x", Some(&guard)).unwrap_err();
        assert!(e.to_string().contains("same file as the input"), "{e}");
        let e = StagedFile::stage(&d.join("missing").join("c.json"), b"c", None).unwrap_err();
        assert!(e.to_string().contains("nothing was written"), "{e}");
        // Dropped uncommitted: removed.
        drop(StagedFile::stage(&d.join("dropped.json"), b"d", None).unwrap());
        assert_eq!(leftovers(&d).len(), 2);
        let done = commit_group(&d, vec![a, b]);
        assert!(done.iter().all(Result::is_ok), "{done:?}");
        assert_eq!(std::fs::read(d.join("a.json")).unwrap(), b"a");
        assert_eq!(std::fs::read(&old).unwrap(), b"after");
        let mode = std::fs::metadata(&old).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600, "the replaced file keeps its mode");
        assert!(!d.join("dropped.json").exists());
        assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
        // (Not `remove_pending`: it would remove the other tests' files being written.)
        assert!(
            pending().iter().all(|p| !p.starts_with(&d)),
            "nothing of this test is pending"
        );
        assert!(commit_group(&d, Vec::new()).is_empty());
        sync_file_system(&d).unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }
}
