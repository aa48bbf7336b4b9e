//! One writer per output directory: an exclusive OS lock on `DIR/.lock`, held for as long as the
//! writer lives and released by the operating system when it exits or is killed, so that a crash
//! never leaves a stale lock (a killed writer's file stays, unlocked, and is taken over). The file
//! holds the holder's pid, for the message a second writer gets. A writer that ends normally
//! removes the file while it still holds the lock; a writer that locked a file removed meanwhile
//! (it opened it just before) sees that the path no longer names its file and tries again.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::output::layout::RunDir;

/// An output directory locked by this process; unlocked (and its lock file removed) when dropped.
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

impl DirLock {
    /// Locks `dir` (created if missing), or fails naming the directory and the holder's pid.
    pub fn acquire(dir: &Path) -> Result<DirLock, Error> {
        let fail = |reason: String| Error::Path { path: dir.to_owned(), reason };
        std::fs::create_dir_all(dir)
            .map_err(|e| fail(format!("cannot create the directory: {e}")))?;
        let path = RunDir::new(dir).lock();
        loop {
            let file = lock_file(&path).map_err(|e| match e {
                Locked::Refused(reason) => fail(reason),
                Locked::Unwritable(source) => Error::Write { path: path.clone(), source },
            })?;
            if still_named(&file, &path) {
                return Ok(DirLock { file, path });
            }
        }
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Removed while still locked, so that no writer can lock it after it is gone.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// Whether `path` still names the file `file` is open on.
#[cfg(unix)]
fn still_named(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn still_named(_: &File, path: &Path) -> bool {
    path.exists()
}

/// Why a lock file could not be taken: refused (held by another writer, or not openable), or
/// locked but its pid could not be written (an I/O error, not bad input).
enum Locked {
    Refused(String),
    Unwritable(std::io::Error),
}

/// Opens (or creates) the lock file at `path`, locks it and writes this process's pid into it.
fn lock_file(path: &Path) -> Result<File, Locked> {
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| Locked::Refused(format!("cannot open its lock file: {e}")))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            let holder = holder.trim();
            let who = if holder.is_empty() {
                "another process".to_owned()
            } else {
                format!("pid {holder}")
            };
            let reason = format!("another protocell ({who}) is writing this directory");
            return Err(Locked::Refused(reason));
        }
        Err(TryLockError::Error(e)) => return Err(Locked::Refused(format!("cannot lock it: {e}"))),
    }
    let pid = std::process::id().to_string();
    let written = super::fault::check(RunDir::LOCK)
        .and_then(|_| file.set_len(0))
        .and_then(|_| file.seek(SeekFrom::Start(0)))
        .and_then(|_| file.write_all(pid.as_bytes()));
    written.map_err(Locked::Unwritable)?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_until_the_first_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let first = DirLock::acquire(dir.path()).unwrap();
        let second = DirLock::acquire(dir.path()).unwrap_err().to_string();
        assert!(second.contains(&format!("pid {}", std::process::id())), "{second}");
        drop(first);
        assert!(
            !RunDir::new(dir.path()).lock().exists(),
            "a writer that ends removes its lock file"
        );
        DirLock::acquire(dir.path()).unwrap();
    }
}
