//! Free disk space, checked before large writes so that a run stops with a clear error, and its
//! journal intact, instead of filling the disk.

use std::path::Path;

use crate::error::Error;

/// Space kept free beyond what a write needs, bytes.
pub const RESERVE: u64 = 64 << 20;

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
    match available(dir) {
        Some(free) if free < needed.saturating_add(RESERVE) => Err(Error::DiskSpace {
            path: dir.to_owned(),
            needed_mb: needed.div_ceil(1 << 20) + (RESERVE >> 20),
            available_mb: free >> 20,
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_larger_than_the_disk_is_refused_with_the_numbers() {
        let dir = std::env::temp_dir();
        let free = available(&dir).expect("statvfs works here");
        assert!(ensure(&dir, 1 << 20).is_ok() || free < RESERVE + (1 << 20));
        let e = ensure(&dir, free + (1 << 30)).unwrap_err().to_string();
        assert!(e.contains("disk space") && e.contains("MB"), "{e}");
    }
}
