//! One writer per output directory: an exclusive OS lock on `DIR/.lock`, held for as long as the
//! writer lives and released by the operating system when it exits or is killed, so that a crash
//! never leaves a stale lock. The file holds the holder's pid, for the message a second writer gets.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

use crate::error::Error;

/// The lock file's name inside an output directory.
pub const LOCK_FILE: &str = ".lock";

/// An output directory locked by this process; unlocked when dropped.
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

impl DirLock {
    /// Locks `dir` (created if missing), or fails naming the directory and the holder's pid.
    pub fn acquire(dir: &Path) -> Result<DirLock, Error> {
        let fail = |reason: String| Error::Path { path: dir.to_owned(), reason };
        std::fs::create_dir_all(dir).map_err(|e| fail(format!("cannot create the directory: {e}")))?;
        let path = dir.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| fail(format!("cannot open its lock file: {e}")))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                let who = if holder.is_empty() { "another process".to_owned() } else { format!("pid {holder}") };
                return Err(fail(format!("another protocell ({who}) is writing this directory")));
            }
            Err(TryLockError::Error(e)) => return Err(fail(format!("cannot lock it: {e}"))),
        }
        let pid = std::process::id().to_string();
        let written =
            file.set_len(0).and_then(|_| file.seek(SeekFrom::Start(0))).and_then(|_| file.write_all(pid.as_bytes()));
        written.map_err(|e| fail(format!("cannot write its lock file: {e}")))?;
        Ok(DirLock { _file: file })
    }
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
        DirLock::acquire(dir.path()).unwrap();
    }
}
