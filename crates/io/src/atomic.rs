//! Whole-or-nothing writes: a crash or an error mid-way leaves the old file (or no file),
//! never half of a new one.
//!
//! - A regular file (or a new one) is written to a temporary file in the same directory,
//!   flushed to disk and renamed over it. A symbolic link to a regular file is followed: its
//!   target is replaced and the link kept.
//! - A file that is not regular (`/dev/null`, `/dev/stdout`, a FIFO, a terminal) is written in
//!   place; it is never renamed over, so a device node is never replaced by a plain file.
//! - Temporary files are named `.NAME.trajeto-PID-RANDOM.tmp`. One left behind by a process
//!   that was killed mid-write is removed at the next write into that directory (on Linux,
//!   where a process's liveness can be read from `/proc`).

use std::fs::OpenOptions;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::FileError;
use crate::resolve::parent_dir;

/// What marks trajeto's temporary files: `.NAME` then this, the writer's process id, a dash,
/// random letters and `.tmp`.
pub const TEMPORARY_MARK: &str = ".trajeto-";

/// Writes `path` whole through `write` (see the module's documentation for links and
/// devices). On any error nothing is left behind and `path` is untouched.
pub fn write_atomically(path: &Path, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<(), FileError> {
    let staged = Staged::new(path, write)?;
    staged.commit()
}

/// How a path is written.
pub(crate) enum Target {
    /// A new or regular file, replaced through a temporary file: the path to rename onto.
    Replace(PathBuf),
    /// A device, FIFO or terminal, written in place.
    InPlace,
}

pub(crate) fn target(path: &Path) -> Result<Target, FileError> {
    if is_special_path(path) {
        return Ok(Target::InPlace);
    }
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(Target::Replace(path.to_path_buf())),
        Err(e) => Err(FileError::write(path, e)),
        Ok(meta) if meta.file_type().is_symlink() => match std::fs::metadata(path) {
            Err(_) => Err(FileError::DanglingLink { path: path.to_path_buf() }),
            Ok(followed) if followed.is_file() => {
                let real = path.canonicalize().map_err(|e| FileError::write(path, e))?;
                if is_special_path(&real) { Ok(Target::InPlace) } else { Ok(Target::Replace(real)) }
            }
            Ok(followed) if followed.is_dir() => Err(FileError::NotRegular { path: path.to_path_buf() }),
            Ok(_) => Ok(Target::InPlace),
        },
        Ok(meta) if meta.is_file() => Ok(Target::Replace(path.to_path_buf())),
        Ok(meta) if meta.is_dir() => Err(FileError::NotRegular { path: path.to_path_buf() }),
        Ok(_) => Ok(Target::InPlace),
    }
}

/// `/dev/…` and `/proc/…` name streams and devices even when they resolve to a regular file
/// (`/dev/stdout` redirected to a file): renaming over them would lose the output.
fn is_special_path(path: &Path) -> bool {
    cfg!(unix) && (path.starts_with("/dev") || path.starts_with("/proc"))
}

/// One output, written but not yet in place.
pub(crate) enum Staged {
    Temporary { file: tempfile::NamedTempFile, destination: PathBuf, shown: PathBuf },
    InPlace { path: PathBuf, bytes: Vec<u8> },
}

impl Staged {
    pub(crate) fn new(path: &Path, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<Self, FileError> {
        let err = |e| FileError::write(path, e);
        match target(path)? {
            Target::InPlace => {
                let mut bytes = Vec::new();
                write(&mut bytes).map_err(err)?;
                Ok(Staged::InPlace { path: path.to_path_buf(), bytes })
            }
            Target::Replace(destination) => {
                let directory = parent_dir(&destination);
                remove_stale_temporaries(directory);
                let name = destination.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                let prefix = format!(".{name}{TEMPORARY_MARK}{}-", std::process::id());
                let mut builder = tempfile::Builder::new();
                builder.prefix(&prefix).suffix(".tmp");
                #[cfg(unix)]
                {
                    use std::os::unix::fs::PermissionsExt;
                    // An existing file keeps its mode; a new one gets 0666 less the umask, as
                    // `File::create` would give it.
                    let mode =
                        std::fs::metadata(&destination).map(|m| m.permissions().mode() & 0o7777).unwrap_or(0o666);
                    builder.permissions(std::fs::Permissions::from_mode(mode));
                }
                let temporary = builder.tempfile_in(directory).map_err(|e| err(without_temporary_name(e)))?;
                let mut out = BufWriter::with_capacity(1 << 16, temporary);
                write(&mut out).map_err(err)?;
                let file = out.into_inner().map_err(|e| err(e.into_error()))?;
                file.as_file().sync_all().map_err(err)?;
                Ok(Staged::Temporary { file, destination, shown: path.to_path_buf() })
            }
        }
    }

    /// True for a device or stream, written in place (it cannot be put back).
    pub(crate) fn in_place(&self) -> bool {
        matches!(self, Staged::InPlace { .. })
    }

    /// What to put back if this output has to be undone after it is in place: the file it
    /// replaces, kept beside it under a temporary name (a hard link, or a copy where links
    /// are refused), or nothing for a new file (undoing removes it). None for a device or a
    /// stream, which cannot be undone.
    pub(crate) fn keep_old(&self) -> Result<Option<Kept>, FileError> {
        let Staged::Temporary { destination, shown, .. } = self else { return Ok(None) };
        let err = |e| FileError::write(shown, e);
        if !destination.exists() {
            return Ok(Some(Kept { destination: destination.clone(), old: None }));
        }
        let name = destination.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let prefix = format!(".{name}{TEMPORARY_MARK}{}-", std::process::id());
        let old = tempfile::Builder::new()
            .prefix(&prefix)
            .suffix(".tmp")
            .tempfile_in(parent_dir(destination))
            .map_err(|e| err(without_temporary_name(e)))?
            .into_temp_path();
        std::fs::remove_file(&old).map_err(err)?;
        if std::fs::hard_link(destination, &old).is_err() {
            std::fs::copy(destination, &old).map_err(err)?;
        }
        Ok(Some(Kept { destination: destination.clone(), old: Some(old) }))
    }

    pub(crate) fn commit(self) -> Result<(), FileError> {
        match self {
            Staged::Temporary { file, destination, shown } => {
                file.persist(&destination).map_err(|e| FileError::write(&shown, e.error))?;
                // Make the rename itself durable.
                #[cfg(unix)]
                if let Ok(dir) = std::fs::File::open(parent_dir(&destination)) {
                    let _ = dir.sync_all();
                }
                Ok(())
            }
            Staged::InPlace { path, bytes } => {
                let err = |e| FileError::write(&path, e);
                let mut file = OpenOptions::new().write(true).open(&path).map_err(err)?;
                file.write_all(&bytes).map_err(err)?;
                file.flush().map_err(err)
            }
        }
    }
}

/// The file an output replaced, kept until the whole set is in place (dropped: removed).
pub(crate) struct Kept {
    destination: PathBuf,
    old: Option<tempfile::TempPath>,
}

impl Kept {
    /// Undoes the output: the old file back in its place, or the new file removed. Best
    /// effort: this runs after another output failed, whose error is the one reported.
    pub(crate) fn restore(self) {
        match self.old {
            Some(old) => {
                let _ = old.persist(&self.destination);
            }
            None => {
                let _ = std::fs::remove_file(&self.destination);
            }
        }
    }
}

/// The cause of a failure to create a temporary file, without the temporary's name that
/// `tempfile` appends to it (` at path "…"`): the user named the output, not the temporary.
fn without_temporary_name(e: io::Error) -> io::Error {
    let text = e.to_string();
    match text.rfind(" at path \"") {
        Some(end) => io::Error::new(e.kind(), &text[..end]),
        None => e,
    }
}

/// Removes temporary files of ours in `directory` whose writer is no longer running.
fn remove_stale_temporaries(directory: &Path) {
    if !cfg!(target_os = "linux") {
        return;
    }
    let Ok(entries) = std::fs::read_dir(directory) else { return };
    let own = std::process::id();
    for entry in entries.filter_map(Result::ok) {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(writer_of_temporary) else { continue };
        if pid != own && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// The process id in a temporary file's name, if the name is one of ours.
fn writer_of_temporary(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (_, after) = rest.rsplit_once(TEMPORARY_MARK)?;
    let (pid, random) = after.split_once('-')?;
    (!random.is_empty()).then_some(())?;
    pid.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<_> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        names
    }

    #[test]
    fn replaces_the_file_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, "old").unwrap();
        write_atomically(&path, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(entries(dir.path()), ["a.txt"]);
    }

    #[test]
    fn an_error_leaves_the_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, "old").unwrap();
        let result = write_atomically(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("stop"))
        });
        assert!(matches!(result, Err(FileError::Write { .. })));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(entries(dir.path()), ["a.txt"]);
    }

    #[test]
    fn a_missing_directory_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no/such/dir/a.txt");
        assert!(write_atomically(&path, |w| w.write_all(b"x")).is_err());
    }

    #[cfg(unix)]
    #[test]
    fn a_new_file_gets_the_mode_of_a_plain_create() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain.txt");
        std::fs::write(&plain, "x").unwrap();
        let path = dir.path().join("a.txt");
        write_atomically(&path, |w| w.write_all(b"x")).unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode();
        assert_eq!(mode(&path), mode(&plain));
    }

    #[cfg(unix)]
    #[test]
    fn a_link_is_followed_and_kept() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.txt");
        std::fs::write(&target, "old").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomically(&link, |w| w.write_all(b"new")).unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        let dangling = dir.path().join("dangling.txt");
        std::os::unix::fs::symlink(dir.path().join("nothing"), &dangling).unwrap();
        assert!(matches!(write_atomically(&dangling, |w| w.write_all(b"x")), Err(FileError::DanglingLink { .. })));
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn devices_are_written_in_place_and_never_replaced() {
        write_atomically(Path::new("/dev/null"), |w| w.write_all(b"nothing")).unwrap();
        assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
        let e = write_atomically(Path::new("/dev/full"), |w| w.write_all(b"x")).unwrap_err();
        assert!(matches!(e, FileError::Write { .. }), "{e:?}");
        assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn stale_temporaries_of_dead_writers_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        // No process has pid 4194304 (above Linux's pid_max).
        let stale = dir.path().join(".a.txt.trajeto-4194304-AbCdEf.tmp");
        let live = dir.path().join(format!(".b.txt.trajeto-{}-AbCdEf.tmp", std::process::id()));
        let foreign = dir.path().join(".c.txt.tmp");
        for p in [&stale, &live, &foreign] {
            std::fs::write(p, "x").unwrap();
        }
        write_atomically(&dir.path().join("a.txt"), |w| w.write_all(b"x")).unwrap();
        assert!(!stale.exists());
        assert!(live.exists() && foreign.exists());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn an_unwritable_directory_is_reported_under_the_output_s_name() {
        // sysfs refuses new files even to root.
        let e = write_atomically(Path::new("/sys/x.ref"), |w| w.write_all(b"x")).unwrap_err();
        let text = crate::message_chain(&e);
        assert!(text.starts_with("/sys/x.ref: cannot write: "), "{text}");
        assert!(!text.contains(TEMPORARY_MARK) && !text.contains(".tmp"), "{text}");
    }

    #[test]
    fn temporary_names_are_recognised() {
        assert_eq!(writer_of_temporary(".pin.ref.trajeto-123-xYz.tmp"), Some(123));
        assert_eq!(writer_of_temporary(".pin.ref.tmp"), None);
        assert_eq!(writer_of_temporary("pin.ref.trajeto-123-x.tmp"), None);
    }
}
