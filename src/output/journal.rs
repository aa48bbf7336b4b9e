//! The journal: one file per completed unit of work, written atomically, so that a run killed at
//! any moment can be resumed from what it had finished. Units are serialized with postcard
//! (compact, exact for every f64, NaN included) and compressed with zstd.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::atomic::write_bytes;
use crate::error::Error;

/// The extension of a unit file.
pub const EXTENSION: &str = "unit";

/// The layout of the units this program writes and reads, kept in the journal's `FORMAT` file.
/// A journal without one is format 1. Format 2: pictures as the data they show, contours
/// without colours. Format 3: each followed daughter with its stand-in. Format 4: a failed life's
/// ending as a typed value, not as text. Format 5: a life's failure signs and doubling time, the
/// samples' waist, a self-intersection's place.
const FORMAT: u32 = 5;
const FORMAT_FILE: &str = "FORMAT";

/// A directory of committed units, each named by a u64 key.
#[derive(Debug, Clone)]
pub struct Journal {
    dir: PathBuf,
}

impl Journal {
    /// The journal in `dir`, created if missing; one written in another format is refused.
    pub fn open(dir: &Path) -> Result<Journal, Error> {
        std::fs::create_dir_all(dir).map_err(|e| Error::Path {
            path: dir.to_owned(),
            reason: format!("cannot create the journal: {e}"),
        })?;
        let journal = Journal { dir: dir.to_owned() };
        let marker = dir.join(FORMAT_FILE);
        let found = match std::fs::read_to_string(&marker) {
            Ok(text) => text
                .trim()
                .parse::<u32>()
                .map_err(|_| unreadable(&marker, format!("not a format: {text:?}")))?,
            Err(_) if journal.keys()?.is_empty() => {
                write_bytes(&marker, format!("{FORMAT}\n").as_bytes())?;
                FORMAT
            }
            Err(_) => 1,
        };
        if found != FORMAT {
            let reason = format!(
                "journal format {found}, but this protocell reads format {FORMAT}: finish the run with the version that started it, or start it again"
            );
            return Err(Error::Path { path: dir.to_owned(), reason });
        }
        Ok(journal)
    }

    /// Commits one unit under `key`; once this returns, the unit survives a crash.
    pub fn commit<T: Serialize>(&self, key: u64, unit: &T) -> Result<(), Error> {
        let path = self.path(key);
        let encoded = postcard::to_stdvec(unit).map_err(|e| Error::Internal {
            what: format!("{}: cannot encode a unit", path.display()),
            source: e.into(),
        })?;
        let packed = zstd::encode_all(&encoded[..], 3)
            .map_err(|source| Error::Write { path: path.clone(), source })?;
        super::space::ensure(&self.dir, packed.len() as u64)?;
        write_bytes(&path, &packed)
    }

    /// The keys of every committed unit, in order. Temporary files of an interrupted commit are
    /// ignored.
    pub fn keys(&self) -> Result<Vec<u64>, Error> {
        let entries =
            std::fs::read_dir(&self.dir).map_err(|e| unreadable(&self.dir, e.to_string()))?;
        let mut keys: Vec<u64> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == EXTENSION))
            .filter_map(|p| p.file_stem()?.to_str()?.parse().ok())
            .collect();
        keys.sort_unstable();
        Ok(keys)
    }

    /// The unit committed under `key` (or its leading fields, when `T` is a prefix of its layout).
    pub fn read<T: DeserializeOwned>(&self, key: u64) -> Result<T, Error> {
        let p = self.path(key);
        let packed = std::fs::read(&p).map_err(|e| unreadable(&p, e.to_string()))?;
        let bytes = zstd::decode_all(&packed[..])
            .map_err(|e| unreadable(&p, format!("corrupt unit: {e}")))?;
        postcard::from_bytes(&bytes).map_err(|e| unreadable(&p, format!("corrupt unit: {e}")))
    }

    fn path(&self, key: u64) -> PathBuf {
        self.dir.join(format!("{key:020}.{EXTENSION}"))
    }
}

fn unreadable(path: &Path, reason: String) -> Error {
    Error::Path { path: path.to_owned(), reason }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_round_trip_exactly_by_key_and_partial_files_are_ignored() {
        let dir = std::env::temp_dir().join(format!("protocell-journal-{}", std::process::id()));
        let j = Journal::open(&dir).unwrap();
        j.commit(2, &(2u64, vec![f64::NAN, -0.0, 1e-300])).unwrap();
        j.commit(1, &(1u64, vec![0.1])).unwrap();
        std::fs::write(dir.join(".00000000000000000003.unit.partial-1"), b"half").unwrap();
        assert_eq!(j.keys().unwrap(), [1, 2]);
        let units: Vec<(u64, Vec<f64>)> = [1, 2].map(|k| j.read(k).unwrap()).into();
        let prefix: u64 = j.read(2).unwrap();
        assert_eq!(prefix, 2, "a prefix of the layout reads alone");
        assert_eq!(units[0], (1, vec![0.1]));
        assert!(units[1].1[0].is_nan() && units[1].1[1].to_bits() == (-0.0f64).to_bits());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_journal_of_another_format_is_refused_with_both_formats_named() {
        let dir =
            std::env::temp_dir().join(format!("protocell-journal-format-{}", std::process::id()));
        let j = Journal::open(&dir).unwrap();
        j.commit(1, &1u64).unwrap();
        assert!(Journal::open(&dir).is_ok(), "this program reopens its own journal");
        std::fs::remove_file(dir.join(FORMAT_FILE)).unwrap();
        let e = Journal::open(&dir).unwrap_err().to_string();
        assert!(
            e.contains("journal format 1") && e.contains(&format!("reads format {FORMAT}")),
            "{e}"
        );
        std::fs::write(dir.join(FORMAT_FILE), "2\n").unwrap();
        assert!(Journal::open(&dir).unwrap_err().to_string().contains("journal format 2"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
