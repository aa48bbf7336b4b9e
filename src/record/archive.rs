//! Every recorded life of a run, kept on disk: the journal (for a merge, the journals of its
//! shares) holds the lives, a spill file their records and divisions, and the archive in memory
//! only what orders them and where each one is (48 bytes a cell). The output files are then built
//! one life at a time ([`crate::record::write`]), so that a run's memory depends on the cells
//! alive, not on its history.

use std::collections::HashSet;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::cell::fate::Fate;
use crate::cell::life::Life;
use crate::cell::pipeline::CellState;
use crate::cell::rows::{CellRecord, DivisionRow};
use crate::error::Error;
use crate::output::journal::Journal;
use crate::output::layout::RunDir;

/// A followed daughter's state at birth, and its stand-in's ([`crate::population::Followed`]).
pub type FollowedState = (CellState, Option<CellState>);

/// One committed unit, as read back: a finished life, the records of the daughters and stand-ins
/// not run, and the followed daughters' states at birth with their stand-ins'.
#[derive(Debug, Deserialize)]
struct Unit {
    #[serde(rename = "lives")]
    _lives: Vec<(u64, Life)>,
    followed: Vec<FollowedState>,
}

/// The lives of a unit alone (postcard reads a prefix and leaves the followed states undecoded).
#[derive(Deserialize)]
struct UnitLives {
    lives: Vec<(u64, Life)>,
}

/// One unit, as written (the layout of [`Unit`], by reference).
#[derive(Serialize)]
pub struct UnitRef<'a> {
    pub lives: Vec<(u64, &'a Life)>,
    pub followed: Vec<(&'a CellState, Option<&'a CellState>)>,
}

/// Where a value is in the spill file: offset and length, bytes.
#[derive(Debug, Clone, Copy)]
struct Spilled(u64, u32);

/// A recorded life: what orders it among the others, and where the rest of it is. Kept small
/// (48 bytes), since the index holds one for every cell the run has recorded: what the writer needs
/// of a cell only once (its parent, its division's time) is read back from the spill file.
#[derive(Debug, Clone)]
pub struct Entry {
    pub id: u64,
    pub birth_s: f64,
    /// The record's offset in the spill file (its division, if any, follows it there).
    record_at: u64,
    /// The founder's number (its id: [`crate::population::identity`]).
    founder: u32,
    pub generation: u32,
    record_len: u32,
    /// The division's length in the spill file, 0 for none.
    division_len: u32,
    journal: u16,
    pub fate: Fate,
    /// Whether the life ended with a picture of its fields (it was alive at the end of the run).
    pub picture: bool,
    /// Whether the life has samples, snapshots or a picture (else its record is all of it). Such a
    /// life is the first of the unit committed under its own id ([`Archive::add`]).
    content: bool,
}

impl Entry {
    /// Whether the life holds more than its record: samples, snapshots or a picture.
    pub fn has_content(&self) -> bool {
        self.content
    }

    /// Whether the cell divided.
    pub fn divided(&self) -> bool {
        self.division_len > 0
    }

    /// The order of every cell listing ([`CellRecord::order`]).
    pub fn order(&self) -> (u32, u32, u64) {
        (self.founder, self.generation, self.id)
    }

    fn record(&self) -> Spilled {
        Spilled(self.record_at, self.record_len)
    }

    fn division(&self) -> Option<Spilled> {
        self.divided()
            .then_some(Spilled(self.record_at + u64::from(self.record_len), self.division_len))
    }
}

/// What the index takes of a life: its record and division, and what the rest of it amounts to.
pub struct Indexed {
    record: CellRecord,
    division: Option<DivisionRow>,
    /// Whether it has samples, snapshots or a picture.
    content: bool,
    picture: bool,
    /// [`output_bytes`].
    bytes: u64,
}

impl Indexed {
    pub fn of(life: &Life) -> Indexed {
        Indexed {
            record: life.record.clone(),
            division: life.division.clone(),
            content: !(life.samples.is_empty()
                && life.snapshots.is_empty()
                && life.final_picture.is_none()),
            picture: life.final_picture.is_some(),
            bytes: output_bytes(life),
        }
    }
}

/// An append-only file of postcard-encoded values, removed when dropped.
struct Spill {
    path: PathBuf,
    file: Mutex<(File, u64)>,
}

impl Spill {
    fn create(path: &Path) -> Result<Spill, Error> {
        let file = File::options().read(true).write(true).create(true).truncate(true).open(path);
        let file = file.map_err(|source| Error::Write { path: path.to_owned(), source })?;
        Ok(Spill { path: path.to_owned(), file: Mutex::new((file, 0)) })
    }

    /// Appends `first` and, right after it, `then`: their offset and lengths (0 for no `then`).
    fn push<A: Serialize, B: Serialize>(
        &self,
        first: &A,
        then: Option<&B>,
    ) -> Result<(u64, u32, u32), Error> {
        let encode = |bytes: postcard::Result<Vec<u8>>| {
            bytes.map_err(|e| Error::Internal {
                what: format!("{}: cannot encode a record", self.path.display()),
                source: e.into(),
            })
        };
        let mut bytes = encode(postcard::to_stdvec(first))?;
        let first_len = bytes.len();
        if let Some(then) = then {
            bytes.extend(encode(postcard::to_stdvec(then))?);
        }
        let mut guard = self.file.lock().expect("lock");
        let (file, end) = &mut *guard;
        let at = *end;
        crate::output::fault::check(RunDir::SPILL)
            .and_then(|_| file.seek(SeekFrom::Start(at)))
            .and_then(|_| file.write_all(&bytes))
            .map_err(|source| Error::Write { path: self.path.clone(), source })?;
        *end += bytes.len() as u64;
        Ok((at, first_len as u32, (bytes.len() - first_len) as u32))
    }

    fn get<T: DeserializeOwned>(&self, Spilled(at, len): Spilled) -> Result<T, Error> {
        let unreadable = |reason: String| Error::Path { path: self.path.clone(), reason };
        let mut bytes = vec![0u8; len as usize];
        let mut guard = self.file.lock().expect("lock");
        let file = &mut guard.0;
        file.seek(SeekFrom::Start(at))
            .and_then(|_| file.read_exact(&mut bytes))
            .map_err(|e| unreadable(e.to_string()))?;
        postcard::from_bytes(&bytes).map_err(|e| unreadable(format!("corrupt record: {e}")))
    }
}

impl Drop for Spill {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The journals of a run and the index of the lives they hold.
pub struct Archive {
    journals: Vec<Journal>,
    spill: Spill,
    entries: Vec<Entry>,
    /// The latest end of a recorded life, s.
    last_end_s: f64,
    /// The sum of [`output_bytes`] over the lives indexed.
    output_bytes: u64,
}

impl Archive {
    /// An empty index over `journals`, its records spilled to a new file at `spill`.
    pub fn new(journals: Vec<Journal>, spill: &Path) -> Result<Archive, Error> {
        Ok(Archive {
            journals,
            spill: Spill::create(spill)?,
            entries: Vec::new(),
            last_end_s: 0.0,
            output_bytes: 0,
        })
    }

    /// The index of every unit committed in the journals at `dirs`.
    pub fn read(dirs: &[PathBuf], spill: &Path) -> Result<Archive, Error> {
        let journals = dirs.iter().map(|d| Journal::open(d)).collect::<Result<Vec<_>, _>>()?;
        let mut archive = Archive::new(journals, spill)?;
        for j in 0..archive.journals.len() {
            for key in archive.journals[j].keys()? {
                let unit: UnitLives = archive.journals[j].read(key)?;
                archive.add(j, key, unit.lives.iter().map(|(_, l)| Indexed::of(l)))?;
            }
        }
        archive.sort();
        Ok(archive)
    }

    /// The followed daughters that have no life of their own in the archive (they were running or
    /// waiting when the run stopped), with their stand-ins, in the order of their units.
    pub fn waiting(&self) -> Result<Vec<FollowedState>, Error> {
        let done: HashSet<u64> = self.entries.iter().map(|e| e.id).collect();
        let mut waiting = Vec::new();
        for journal in &self.journals {
            for key in journal.keys()? {
                let unit: Unit = journal.read(key)?;
                waiting.extend(
                    unit.followed.into_iter().filter(|(s, _)| !done.contains(&s.identity.id)),
                );
            }
        }
        Ok(waiting)
    }

    /// Indexes the lives of the unit committed under `key` in journal `journal`, in their order
    /// there. Only the first, the life of the cell whose id is `key`, may hold more than its record
    /// (the others are daughters and stand-ins not run): [`Archive::life`] reads it from there.
    pub fn add(
        &mut self,
        journal: usize,
        key: u64,
        lives: impl IntoIterator<Item = Indexed>,
    ) -> Result<(), Error> {
        for (slot, life) in lives.into_iter().enumerate() {
            let r = &life.record;
            let founder = u32::try_from(r.founder_id).ok();
            if (life.content && (slot > 0 || r.cell_id != key)) || founder.is_none() {
                let what = format!(
                    "unit {key} of journal {journal}: life {slot} (cell {}) cannot be indexed",
                    r.cell_id
                );
                let why = "only a unit's first life, its own, has content, and founders are numbered by u32";
                return Err(Error::Internal { what, source: why.into() });
            }
            self.last_end_s = self.last_end_s.max(r.end.time_s);
            let (record_at, record_len, division_len) =
                self.spill.push(r, life.division.as_ref())?;
            self.output_bytes += life.bytes;
            if self.entries.len() == self.entries.capacity() {
                // A quarter more, not twice as much: the index is what grows with the run's
                // history.
                self.entries.reserve_exact(self.entries.len() / 4 + 64);
            }
            self.entries.push(Entry {
                id: r.cell_id,
                birth_s: r.birth.time_s,
                record_at,
                founder: founder.unwrap_or_default(),
                generation: r.generation,
                record_len,
                division_len,
                journal: journal as u16,
                fate: r.fate,
                picture: life.picture,
                content: life.content,
            });
        }
        Ok(())
    }

    /// Orders the index by cell id, in place (a stable sort's scratch would be as large as the
    /// index; ids are distinct, and the writer reports two that are not).
    pub fn sort(&mut self) {
        self.entries.sort_unstable_by_key(|e| e.id);
    }

    /// The indexed lives, in the order of the last [`Archive::sort`] (by id), then as added.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The latest end of a recorded life, s (0 when none is).
    pub fn last_end_s(&self) -> f64 {
        self.last_end_s
    }

    /// An upper bound of the bytes the indexed lives take in the output files (fields as f32 and
    /// samples before compression).
    pub fn output_bytes(&self) -> u64 {
        self.output_bytes
    }

    /// The record of entry `k`.
    pub fn record(&self, k: usize) -> Result<CellRecord, Error> {
        self.spill.get(self.entries[k].record())
    }

    /// The division of entry `k`, if it divided.
    pub fn division(&self, k: usize) -> Result<Option<DivisionRow>, Error> {
        self.entries[k].division().map(|d| self.spill.get(d)).transpose()
    }

    /// The life of entry `k`, read from its journal when it holds more than its record (then it is
    /// the first life of the unit committed under its id).
    pub fn life(&self, k: usize) -> Result<Life, Error> {
        let e = &self.entries[k];
        if !e.has_content() {
            let (record, division) = (self.record(k)?, self.division(k)?);
            return Ok(Life {
                record,
                division,
                samples: Vec::new(),
                final_picture: None,
                snapshots: Vec::new(),
            });
        }
        let unit: UnitLives = self.journals[usize::from(e.journal)].read(e.id)?;
        match unit.lives.into_iter().next() {
            Some((_, life)) if life.record.cell_id == e.id => Ok(life),
            _ => {
                let what = format!(
                    "unit {} of journal {} does not begin with its own life",
                    e.id, e.journal
                );
                Err(Error::Internal { what, source: "the journal changed during the run".into() })
            }
        }
    }
}

fn output_bytes(l: &Life) -> u64 {
    let grids: usize = l
        .snapshots
        .iter()
        .map(|(g, c)| 4 * g.nx * g.ny * g.fields.len() + 40 * c.points.len())
        .sum();
    (grids + 160 * l.samples.len() + 1024) as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The index holds an entry for every cell the run has recorded: its size is the run's memory
    /// per cell of history (docs/appendix/performance-history.md, Memory).
    #[test]
    fn an_index_entry_takes_48_bytes() {
        assert_eq!(std::mem::size_of::<Entry>(), 48);
    }
}
