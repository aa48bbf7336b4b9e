//! Free disk space, checked before each write so that a run stops with a clear error, and its
//! journal intact, instead of filling the disk. What a write needs: a journal unit its compressed
//! size; a rewrite of the outputs room for its largest file, since each file is written beside its
//! old copy and replaces it before the next one starts (the caller's estimate, see
//! the recorder's estimate); either one [`RESERVE`] more.

use std::path::Path;

use crate::error::Error;

/// Space kept free beyond what a write needs, bytes: room for the manifest and a journal unit
/// after a refused write.
pub const RESERVE: u64 = 1 << 20;

/// Bytes available to this user on the file system holding `dir`, if the platform says.
#[cfg(unix)]
pub fn available(dir: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let path = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    // SAFETY: `statvfs` is a C struct of integers, for which all-zero bytes are a valid value.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `path` is a NUL-terminated string and `st` a valid out-parameter.
    let ok = unsafe { libc::statvfs(path.as_ptr(), &mut st) } == 0;
    #[allow(clippy::unnecessary_cast)]
    ok.then(|| st.f_bavail as u64 * st.f_frsize as u64)
}

#[cfg(not(unix))]
pub fn available(_: &Path) -> Option<u64> {
    None
}

/// An error unless `dir` has room for `needed` bytes plus [`RESERVE`].
pub fn ensure(dir: &Path, needed: u64) -> Result<(), Error> {
    judge(dir, needed, available(dir))
}

/// The decision of [`ensure`] given the free bytes (`None`: unknown, so allowed).
fn judge(dir: &Path, needed: u64, free: Option<u64>) -> Result<(), Error> {
    match free {
        Some(free) if free < needed.saturating_add(RESERVE) => Err(Error::DiskSpace {
            path: dir.to_owned(),
            needed_mb: needed.div_ceil(1 << 20) + RESERVE.div_ceil(1 << 20),
            available_mb: free >> 20,
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_is_refused_exactly_when_it_would_eat_into_the_reserve() {
        let dir = Path::new("/data");
        let needed = 5 << 20;
        assert!(judge(dir, needed, Some(needed + RESERVE)).is_ok());
        assert!(judge(dir, needed, None).is_ok(), "unknown free space does not stop a run");
        match judge(dir, needed, Some(needed + RESERVE - 1)) {
            Err(Error::DiskSpace { needed_mb, available_mb, .. }) => {
                assert_eq!(
                    (needed_mb, available_mb),
                    (5 + RESERVE.div_ceil(1 << 20), (needed + RESERVE - 1) >> 20)
                );
            }
            other => panic!("not refused: {other:?}"),
        }
    }

    /// statvfs read right: the same free bytes as `df` reports (within what other processes write
    /// in between).
    #[test]
    fn available_space_agrees_with_df() {
        let dir = std::env::temp_dir();
        let ours = available(&dir).expect("statvfs works here") as f64;
        let out = std::process::Command::new("df")
            .args(["-B1", "--output=avail"])
            .arg(&dir)
            .output()
            .unwrap();
        let text = String::from_utf8(out.stdout).unwrap();
        let df: f64 = text.lines().nth(1).unwrap().trim().parse().unwrap();
        assert!((ours - df).abs() <= 0.01 * df + (64 << 20) as f64, "statvfs {ours} B, df {df} B");
    }
}
