//! A set of outputs written together: checked against the inputs and each other before any
//! work starts, staged to temporary files, and put in place only when every one of them has
//! been written. Devices and streams are written first (they cannot be undone); the files the
//! others replace are kept aside until the last rename has succeeded, and put back if one
//! fails, so a set is never left half replaced.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use crate::FileError;
use crate::atomic::{Kept, Staged, Target, target};
use crate::resolve::parent_dir;

/// The outputs of one command or request.
///
/// ```
/// # use std::io::Write;
/// # let dir = tempfile::tempdir().unwrap();
/// # let (task, out, report) = (dir.path().join("t.toml"), dir.path().join("t.ref"), dir.path().join("t.json"));
/// # std::fs::write(&task, "x").unwrap();
/// let mut outputs = trajeto_io::Outputs::new();
/// outputs.input("task", &task);
/// outputs.claim("trajectory", &out)?;
/// outputs.claim("report", &report)?;
/// assert!(outputs.claim("spatial trace", &task).is_err()); // would overwrite the task
/// // … the work …
/// outputs.stage(&out, |w| w.write_all(b"points"))?;
/// outputs.stage(&report, |w| w.write_all(b"{}"))?;
/// outputs.commit()?; // both appear, or neither
/// # Ok::<(), trajeto_io::FileError>(())
/// ```
#[derive(Default)]
pub struct Outputs {
    /// What each path is, and the file it is (see [`identity`]).
    seen: Vec<(String, PathBuf)>,
    staged: Vec<Staged>,
}

impl std::fmt::Debug for Outputs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Outputs").field("seen", &self.seen).field("staged", &self.staged.len()).finish()
    }
}

impl Outputs {
    pub fn new() -> Self {
        Self::default()
    }

    /// Notes an input (`what` names it in messages: "task", "trajectory").
    pub fn input(&mut self, what: &str, path: &Path) {
        if let Some(id) = identity(path) {
            self.seen.push((what.to_string(), id));
        }
    }

    /// Claims `path` for an output, refusing it when it is an input or another output.
    /// Devices and streams (`/dev/null`, `/dev/stdout`) may be claimed any number of times.
    pub fn claim(&mut self, what: &str, path: &Path) -> Result<(), FileError> {
        let Some(id) = identity(path) else { return Ok(()) };
        if let Some((other, _)) = self.seen.iter().find(|(_, seen)| *seen == id) {
            return Err(FileError::Clash { path: path.to_path_buf(), what: what.to_string(), other: other.clone() });
        }
        if let Target::Replace(_) = target(path)? {
            let directory = parent_dir(path);
            if !directory.is_dir() {
                return Err(FileError::write(path, io::Error::new(io::ErrorKind::NotFound, "no such directory")));
            }
        }
        self.seen.push((what.to_string(), id));
        Ok(())
    }

    /// Writes `path`'s content to a temporary file (or, for a device, to memory).
    pub fn stage(
        &mut self,
        path: &Path,
        write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> Result<(), FileError> {
        self.staged.push(Staged::new(path, write)?);
        Ok(())
    }

    /// Puts every staged output in place: the devices and streams first, then the files in
    /// the order staged. When one fails, the files already replaced get their old content
    /// back (new ones are removed) and the error is returned.
    pub fn commit(self) -> Result<(), FileError> {
        let (in_place, files): (Vec<Staged>, Vec<Staged>) = self.staged.into_iter().partition(Staged::in_place);
        in_place.into_iter().try_for_each(Staged::commit)?;
        let kept = files.iter().map(Staged::keep_old).collect::<Result<Vec<_>, _>>()?;
        let mut done = Vec::with_capacity(kept.len());
        for (staged, old) in files.into_iter().zip(kept) {
            if let Err(e) = staged.commit() {
                old.into_iter().chain(done.into_iter().rev().flatten()).for_each(Kept::restore);
                return Err(e);
            }
            done.push(old);
        }
        Ok(())
    }
}

/// The file `path` is, to tell whether two paths are one file: the canonical path of an
/// existing file, or of its directory joined with its name for a new one. `None` for devices
/// and streams, which are never "the same file" in the sense of losing an input.
fn identity(path: &Path) -> Option<PathBuf> {
    match target(path) {
        Ok(Target::InPlace) => None,
        Ok(Target::Replace(real)) => Some(match real.canonicalize() {
            Ok(canonical) => canonical,
            Err(_) => {
                let dir = parent_dir(&real);
                let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
                real.file_name().map_or(dir.clone(), |name| dir.join(name))
            }
        }),
        Err(_) => Some(path.to_path_buf()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_may_not_be_an_input_or_another_output() {
        let dir = tempfile::tempdir().unwrap();
        let task = dir.path().join("t.toml");
        std::fs::write(&task, "x").unwrap();
        let mut outputs = Outputs::new();
        outputs.input("task", &task);
        let e = outputs.claim("trajectory", &dir.path().join("./t.toml")).unwrap_err();
        assert!(e.to_string().contains("the trajectory would overwrite the task"), "{e}");
        outputs.claim("trajectory", &dir.path().join("same.out")).unwrap();
        let e = outputs.claim("report", &dir.path().join("same.out")).unwrap_err();
        assert!(e.to_string().contains("report would overwrite the trajectory"), "{e}");
        #[cfg(unix)]
        {
            outputs.claim("report", Path::new("/dev/null")).unwrap();
            outputs.claim("spatial trace", Path::new("/dev/null")).unwrap();
        }
    }

    #[test]
    fn nothing_is_replaced_until_every_output_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.ref"), dir.path().join("nodir/b.esp"));
        std::fs::write(&a, "old").unwrap();
        let mut outputs = Outputs::new();
        outputs.claim("trajectory", &a).unwrap();
        assert!(outputs.claim("spatial trace", &b).is_err(), "a missing directory is caught before any work");
        outputs.stage(&a, |w| w.write_all(b"new")).unwrap();
        assert!(outputs.stage(&b, |w| w.write_all(b"x")).is_err());
        drop(outputs);
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary left");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_device_that_fails_leaves_every_file_as_it_was() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.ref"), dir.path().join("b.esp"));
        std::fs::write(&a, "old a").unwrap();
        let mut outputs = Outputs::new();
        outputs.stage(&a, |w| w.write_all(b"new a")).unwrap();
        outputs.stage(&b, |w| w.write_all(b"new b")).unwrap();
        outputs.stage(Path::new("/dev/full"), |w| w.write_all(b"report")).unwrap();
        assert!(outputs.commit().is_err());
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert!(!b.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary left");
    }

    #[test]
    fn a_rename_that_fails_puts_the_files_before_it_back() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.ref"), dir.path().join("b.esp"));
        std::fs::write(&a, "old a").unwrap();
        // The last member's rename fails, as a rename over a `chattr +i` file does: a
        // directory that is not empty stands in its way once it is staged.
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        let c = sub.join("c.json");
        let mut outputs = Outputs::new();
        outputs.stage(&a, |w| w.write_all(b"new a")).unwrap();
        outputs.stage(&b, |w| w.write_all(b"new b")).unwrap();
        outputs.stage(&c, |w| w.write_all(b"{}")).unwrap();
        std::fs::create_dir(&c).unwrap();
        std::fs::write(c.join("x"), "keeps the directory from being renamed over").unwrap();
        assert!(outputs.commit().is_err());
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert!(!b.exists(), "a new file of the set is removed");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left.len(), 2, "a.ref and sub, no temporary: {left:?}");
    }
}
