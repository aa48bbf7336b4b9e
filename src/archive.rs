//! Every recorded life of a run, kept on disk: the journal (for a merge, the journals of its shares)
//! holds the lives, and the archive only their records and where each one is. The output files are
//! then built one life at a time ([`crate::output_files`]), so that a run's memory depends on the cells
//! alive, not on its history.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::life::Life;
use crate::output::journal::Journal;
use crate::pipeline::CellState;
use crate::records::{CellRecord, DivisionRow};

/// One committed unit, as read back: a finished life, its unfollowed daughters' records and its
/// followed daughters' states at birth.
#[derive(Debug, Deserialize)]
struct Unit {
    #[serde(rename = "lives")]
    _lives: Vec<(u64, Life)>,
    followed: Vec<CellState>,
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
    pub followed: Vec<&'a CellState>,
}

/// A recorded life: its record and division (small), and where the rest of it is.
#[derive(Debug, Clone)]
pub struct Entry {
    pub record: CellRecord,
    pub division: Option<Box<DivisionRow>>,
    /// An upper bound of the bytes the life takes in the output files (fields as f32 and samples
    /// before compression).
    pub output_bytes: u64,
    /// Whether the life ended with a picture of its fields (it was alive at the end of the run).
    pub picture: bool,
    /// Whether the life has samples, snapshots or a picture (else its record is all of it).
    content: bool,
    journal: usize,
    unit: u64,
    slot: usize,
}

impl Entry {
    /// Whether the life holds more than its record: samples, snapshots or a picture.
    pub fn has_content(&self) -> bool {
        self.content
    }
}

/// The journals of a run and the index of the lives they hold.
pub struct Archive {
    journals: Vec<Journal>,
    entries: Vec<Entry>,
}

impl Archive {
    /// An empty index over `journals`.
    pub fn new(journals: Vec<Journal>) -> Archive {
        Archive { journals, entries: Vec::new() }
    }

    /// The index of every unit committed in the journals at `dirs`.
    pub fn read(dirs: &[PathBuf]) -> Result<Archive, Error> {
        let journals = dirs.iter().map(|d| Journal::open(d)).collect::<Result<Vec<_>, _>>()?;
        let mut archive = Archive::new(journals);
        for j in 0..archive.journals.len() {
            for key in archive.journals[j].keys()? {
                let unit: UnitLives = archive.journals[j].read(key)?;
                archive.add(j, key, unit.lives.iter().map(|(_, l)| l));
            }
        }
        archive.sort();
        Ok(archive)
    }

    /// The followed daughters that have no life of their own in the archive (they were running or
    /// waiting when the run stopped), in the order of their units.
    pub fn waiting(&self) -> Result<Vec<CellState>, Error> {
        let done: HashSet<u64> = self.entries.iter().map(|e| e.record.cell_id).collect();
        let mut waiting = Vec::new();
        for journal in &self.journals {
            for key in journal.keys()? {
                let unit: Unit = journal.read(key)?;
                waiting.extend(unit.followed.into_iter().filter(|s| !done.contains(&s.identity.id)));
            }
        }
        Ok(waiting)
    }

    /// Indexes the lives of the unit committed under `key` in journal `journal`, in their order there.
    pub fn add<'a>(&mut self, journal: usize, key: u64, lives: impl Iterator<Item = &'a Life>) {
        for (slot, life) in lives.enumerate() {
            self.entries.push(Entry {
                record: life.record.clone(),
                division: life.division.clone().map(Box::new),
                output_bytes: output_bytes(life),
                picture: life.final_picture.is_some(),
                content: !(life.samples.is_empty() && life.snapshots.is_empty() && life.final_picture.is_none()),
                journal,
                unit: key,
                slot,
            });
        }
    }

    /// Orders the index by cell id.
    pub fn sort(&mut self) {
        self.entries.sort_by_key(|e| e.record.cell_id);
    }

    /// The indexed lives, in the order of the last [`Archive::sort`] (by id), then as added.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The life of entry `k`, read from its journal when it holds more than its record (a unit
    /// holds one such life: the others are its unfollowed daughters).
    pub fn life(&self, k: usize) -> Result<Life, Error> {
        let e = &self.entries[k];
        if !e.has_content() {
            let record = e.record.clone();
            let division = e.division.as_deref().cloned();
            return Ok(Life { record, division, samples: Vec::new(), final_picture: None, snapshots: Vec::new() });
        }
        let mut unit: UnitLives = self.journals[e.journal].read(e.unit)?;
        if e.slot >= unit.lives.len() {
            let what = format!("unit {} of journal {} holds no life {}", e.unit, e.journal, e.slot);
            return Err(Error::Internal { what, source: "the journal changed during the run".into() });
        }
        Ok(unit.lives.swap_remove(e.slot).1)
    }
}

fn output_bytes(l: &Life) -> u64 {
    let grids: usize = l.snapshots.iter().map(|(g, c)| 4 * g.nx * g.ny * g.fields.len() + 40 * c.points.len()).sum();
    (grids + 160 * l.samples.len() + 1024) as u64
}

/// The journal of the run in `out_dir`.
pub fn journal_dir(out_dir: &Path) -> PathBuf {
    out_dir.join("journal")
}
