//! Temp-and-rename file writing.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::output::layout::RunDir;

/// Writes `dest` through `fill`: the content goes to a hidden temporary file in the same directory,
/// which is synced and renamed over `dest` only when `fill` succeeds. On failure nothing is left.
pub fn write_atomic<T>(
    dest: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> Result<T, Error>,
) -> Result<T, Error> {
    let tmp = temporary_name(dest);
    let fail = |source| Error::Write { path: dest.to_owned(), source };
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp).map_err(fail)?);
        let value = fill(&mut w)?;
        super::fault::check(&site(dest)).map_err(fail)?;
        let file = w.into_inner().map_err(|e| fail(e.into_error()))?;
        file.sync_all().map_err(fail)?;
        std::fs::rename(&tmp, dest).map_err(fail)?;
        Ok(value)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes bytes atomically.
pub fn write_bytes(dest: &Path, bytes: &[u8]) -> Result<(), Error> {
    write_atomic(dest, |w| {
        w.write_all(bytes).map_err(|source| Error::Write { path: dest.to_owned(), source })
    })
}

/// The fault site of a file ([`super::fault`]): its name, `unit` for a journal unit, or the
/// folder of a picture or frame.
fn site(dest: &Path) -> String {
    if dest.extension().is_some_and(|e| e == super::journal::EXTENSION) {
        return super::journal::EXTENSION.to_owned();
    }
    let folder = dest.parent().and_then(|p| p.file_name()).map(|n| n.to_string_lossy());
    if let Some(folder) = folder.filter(|f| [RunDir::PICTURES, RunDir::FRAMES].contains(&&**f)) {
        return folder.into_owned();
    }
    dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

fn temporary_name(dest: &Path) -> PathBuf {
    let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    dest.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failure_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("protocell-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let dest = dir.join("x.bin");
        let r: Result<(), Error> = write_atomic(&dest, |w| {
            w.write_all(b"half").unwrap();
            Err(Error::Numerical("stop".into()))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        write_bytes(&dest, b"whole").unwrap();
        assert_eq!(std::fs::read(&dest).unwrap(), b"whole");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
