//! An advisory lock against a second writer of one results file: `NAME.lock` next to `NAME` (the full file name),
//! holding the writer's process id, locked with the operating system's file lock while the sweep runs and removed
//! when it ends.
//!
//! The operating system releases the file lock of a process that dies (SIGKILL, power loss of a cluster node
//! aside), so a lock file left behind by a killed run is taken over by the next run instead of blocking it; a lock
//! file that is not of this format (a user's file of that name) is never written to.

use std::{
    fs::{File, OpenOptions, TryLockError},
    io::{Read, Seek, Write},
    path::{Path, PathBuf},
};

use super::results::sibling;
use crate::error::{MorphologyError, Result};

const TAG: &str = "sweep writer pid ";

/// The lock of one results file, released (and its file removed) on drop.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
    file: File,
}

impl OutputLock {
    /// Takes the lock of `results` (the file `RESULTS.lock`), or fails with [`MorphologyError::Locked`] naming the
    /// process that holds it.
    ///
    /// ```
    /// let dir = std::env::temp_dir().join(format!("lock-doc-{}", std::process::id()));
    /// std::fs::create_dir_all(&dir).unwrap();
    /// let results = dir.join("shared.csv");
    /// let lock = morphology::sweep::OutputLock::acquire(&results).unwrap();
    /// assert!(dir.join("shared.csv.lock").exists());
    /// let second = morphology::sweep::OutputLock::acquire(&results).unwrap_err();
    /// assert!(second.to_string().contains(&std::process::id().to_string()), "{second}");
    /// drop(lock);
    /// assert!(!dir.join("shared.csv.lock").exists());
    /// std::fs::remove_dir_all(dir).unwrap();
    /// ```
    pub fn acquire(results: &Path) -> Result<Self> {
        let path = sibling(results, ".lock");
        let err = |message: String| MorphologyError::ResultsFile {
            path: path.display().to_string(),
            message,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| err(format!("cannot create the folder: {e}")))?;
        }
        // A few attempts: the holder may remove its file between our open and our lock.
        for _ in 0..8 {
            let (mut file, created) = match OpenOptions::new()
                .create_new(true)
                .read(true)
                .write(true)
                .open(&path)
            {
                Ok(f) => (f, true),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    match OpenOptions::new().read(true).write(true).open(&path) {
                        Ok(f) => (f, false),
                        Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                        Err(e) => return Err(err(format!("cannot open: {e}"))),
                    }
                }
                Err(e) => return Err(err(format!("cannot create: {e}"))),
            };
            let mut text = String::new();
            if !created {
                let _ = file.read_to_string(&mut text);
                if !text.is_empty() && !text.starts_with(TAG) {
                    return Err(err(
                        "exists and is not a lock file of a sweep; it is left untouched: remove it or choose \
                         another output file"
                            .into(),
                    ));
                }
            }
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let holder = text
                        .strip_prefix(TAG)
                        .and_then(|s| s.trim().parse::<u32>().ok());
                    return Err(MorphologyError::Locked {
                        path: results.display().to_string(),
                        lock: path.display().to_string(),
                        holder,
                    });
                }
                Err(TryLockError::Error(e)) => return Err(err(format!("cannot lock: {e}"))),
            }
            if !same_file(&file, &path) {
                // Removed (and perhaps re-created) by the previous holder after we opened it.
                continue;
            }
            file.set_len(0)
                .and_then(|_| file.rewind())
                .and_then(|_| writeln!(file, "{TAG}{}", std::process::id()))
                .and_then(|_| file.sync_data())
                .map_err(|e| err(format!("cannot write: {e}")))?;
            return Ok(Self { path, file });
        }
        Err(err(
            "could not take the lock after 8 attempts (other writers start and stop)".into(),
        ))
    }
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &File, path: &Path) -> bool {
    path.exists()
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Removed while still locked, so that no other writer takes a lock on a file that is about to vanish
        // without noticing (it checks that its locked file is still the one at the path).
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}
