//! Where finished lives go during a run: each one is committed to the journal as a unit (the life,
//! the records of the daughters and stand-ins not run, and the states at birth of the followed
//! daughters and of their stand-ins) before those
//! daughters start, and the output files are rewritten from everything committed so far at most
//! every checkpoint interval, read back from the journal (the recorder keeps only an index of it,
//! an [`Archive`]). A run killed at any moment therefore leaves complete, readable files of
//! its last checkpoint, and a journal from which `resume` finishes it.

use std::path::{Path, PathBuf};
use std::sync::{Condvar, Mutex};
use std::time::{Duration, Instant};

use crate::cell::life::{CellTask, Life};
use crate::error::Error;
use crate::output::journal::Journal;
use crate::output::layout::RunDir;
use crate::output::manifest::RunStatus;
use crate::output::{space, Manifest};
use crate::population::{Followed, Sink};
use crate::record::archive::{Archive, Indexed, UnitRef};
use crate::record::write::{digests, write_outputs};

/// The least ratio of a checkpoint interval to the duration of the rewrite before it.
const CHECKPOINT_DUTY: f64 = 10.0;

/// The journal and the index of the lives committed to it so far.
pub struct Recorder {
    journal: Journal,
    out_dir: PathBuf,
    manifest: Manifest,
    /// How many cells have snapshots in run.mcap ([`write_outputs`]).
    snapshot_cells: usize,
    archive: Mutex<Archive>,
    /// Units committed while a write held the archive, indexed by whoever takes it next: a worker
    /// that finishes a life during a write does not wait for the write.
    backlog: Mutex<Vec<(u64, Vec<Indexed>)>>,
    every: Duration,
    /// Whether lives were committed since the last checkpoint, and whether the run is over.
    pending: Mutex<(bool, bool)>,
    wake: Condvar,
}

impl Recorder {
    /// A recorder whose `archive` (of this run's journal) already holds what was committed before
    /// (when resuming).
    pub fn new(
        out_dir: &Path,
        manifest: Manifest,
        snapshot_cells: usize,
        archive: Archive,
        every: Duration,
    ) -> Result<Self, Error> {
        Ok(Recorder {
            journal: Journal::open(&RunDir::new(out_dir).journal())?,
            out_dir: out_dir.to_owned(),
            manifest,
            snapshot_cells,
            archive: Mutex::new(archive),
            backlog: Mutex::new(Vec::new()),
            every,
            pending: Mutex::new((false, false)),
            wake: Condvar::new(),
        })
    }

    /// Writes the manifest of a run that has started, before any output: from then on the
    /// directory can be resumed, whichever write fails first.
    pub fn write_manifest(&self) -> Result<(), Error> {
        self.manifest.write(&RunDir::new(&self.out_dir).manifest())
    }

    /// Writes the output files from the lives committed so far, the manifest reading `status`.
    pub fn write(&self, status: RunStatus) -> Result<(), Error> {
        let mut manifest = self.manifest.clone();
        if status != RunStatus::Running {
            manifest.finish(status);
        }
        let mut archive = self.archive.lock().expect("lock");
        self.index_backlog(&mut archive)?;
        archive.sort();
        space::ensure(&self.out_dir, largest_output(&self.out_dir)?.max(archive.output_bytes()))?;
        write_outputs(&self.out_dir, &archive, &manifest, self.snapshot_cells)?;
        if status == RunStatus::Complete {
            manifest.outputs = digests(&self.out_dir)?;
        }
        manifest.write(&RunDir::new(&self.out_dir).manifest())
    }

    /// The index of the lives committed, sorted by id.
    pub fn into_archive(self) -> Result<Archive, Error> {
        let mut archive = self.archive.into_inner().expect("lock");
        index(&mut archive, self.backlog.into_inner().expect("lock"))?;
        archive.sort();
        Ok(archive)
    }

    /// Indexes the units in the backlog (the caller holds the archive).
    fn index_backlog(&self, archive: &mut Archive) -> Result<(), Error> {
        index(archive, std::mem::take(&mut *self.backlog.lock().expect("lock")))
    }

    /// Rewrites the output files whenever lives were committed and a checkpoint interval has
    /// passed, until [`Recorder::stop_checkpoints`]. Runs on its own thread: the writers (polars)
    /// must not run inside the scheduler's worker threads. Each rewrite covers every life so far,
    /// so the interval stretches to [`CHECKPOINT_DUTY`] times the last rewrite's duration when that
    /// is longer: checkpoints of a large run then take at most a tenth of a core.
    pub fn checkpoints(&self) -> Result<(), Error> {
        let (mut last, mut every) = (Instant::now(), self.every);
        loop {
            let mut pending = self.pending.lock().expect("lock");
            while !pending.1 && (!pending.0 || last.elapsed() < every) {
                let wait = every.saturating_sub(last.elapsed()).max(Duration::from_millis(1));
                pending = self.wake.wait_timeout(pending, wait).expect("lock").0;
            }
            if pending.1 {
                return Ok(());
            }
            pending.0 = false;
            drop(pending);
            let start = Instant::now();
            self.write(RunStatus::Running)?;
            last = Instant::now();
            every = self.every.max(start.elapsed().mul_f64(CHECKPOINT_DUTY));
        }
    }

    /// Ends the checkpoint loop.
    pub fn stop_checkpoints(&self) {
        self.pending.lock().expect("lock").1 = true;
        self.wake.notify_all();
    }
}

/// The size of the largest output file in `out_dir`, bytes (0 before the first write). A rewrite
/// writes each file beside its old copy, so it needs room for the largest new file: at most this
/// one, grown by what the lives since the last write add, which [`Archive::output_bytes`] bounds.
fn largest_output(out_dir: &Path) -> Result<u64, Error> {
    let sizes = RunDir::new(out_dir)
        .output_files()?
        .into_iter()
        .filter_map(|n| std::fs::metadata(out_dir.join(n)).ok());
    Ok(sizes.map(|m| m.len()).max().unwrap_or(0))
}

/// Indexes `units` of this run's journal (key and lives) in `archive`.
fn index(archive: &mut Archive, units: Vec<(u64, Vec<Indexed>)>) -> Result<(), Error> {
    units.into_iter().try_for_each(|(key, lives)| archive.add(0, key, lives))
}

impl<'a> Sink<CellTask<'a>> for Recorder {
    fn finished(
        &self,
        id: u64,
        life: Life,
        retired: Vec<(u64, Life)>,
        followed: &[Followed<CellTask<'a>>],
    ) -> Result<(), Error> {
        let unit = UnitRef {
            lives: std::iter::once((id, &life))
                .chain(retired.iter().map(|(i, l)| (*i, l)))
                .collect(),
            followed: followed
                .iter()
                .map(|f| (f.agent.cell.state(), f.stand_in.as_ref().map(|s| s.cell.state())))
                .collect(),
        };
        self.journal.commit(id, &unit)?;
        let indexed = unit.lives.iter().map(|(_, l)| Indexed::of(l)).collect();
        self.backlog.lock().expect("lock").push((id, indexed));
        if let Ok(mut archive) = self.archive.try_lock() {
            self.index_backlog(&mut archive)?;
        }
        self.pending.lock().expect("lock").0 = true;
        self.wake.notify_all();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::sync::{mpsc, Arc};

    use super::*;
    use crate::cell::life::Settings;
    use crate::cell::parameters::Physics;
    use crate::cell::pipeline::Protocell;
    use crate::population::{Agent, Retired};
    use crate::scenario::Scenario;

    /// A life that ends while a write holds the archive is committed at once, without waiting for
    /// the write, and indexed by the next one to take the archive.
    #[test]
    fn a_life_finished_during_a_write_does_not_wait_for_it() {
        let dir = tempfile::tempdir().unwrap();
        let physics = Arc::new(Physics::from_scenario(&Scenario::embedded_default()));
        let settings = Settings { end_step: 1, sample_every: 1, snapshot_every: 1, frames: None };
        let life = |k| {
            CellTask { cell: Protocell::founder(&physics, 1, k), settings: &settings }
                .retire(Retired::SampledOut)
        };
        let archive = Archive::new(
            vec![Journal::open(&RunDir::new(dir.path()).journal()).unwrap()],
            &RunDir::new(dir.path()).spill(),
        );
        let manifest = Manifest::new("test".into(), "test", "test.toml", "", 1, 1);
        let recorder =
            Recorder::new(dir.path(), manifest, 0, archive.unwrap(), Duration::from_secs(30))
                .unwrap();
        let none: &[Followed<CellTask>] = &[];
        recorder.finished(0, life(0), Vec::new(), none).unwrap();
        let held = recorder.archive.lock().unwrap();
        let (done, finished) = mpsc::channel();
        std::thread::scope(|s| {
            s.spawn(|| done.send(recorder.finished(1, life(1), Vec::new(), none)).unwrap());
            let waited = finished.recv_timeout(Duration::from_secs(20));
            let indexed = held.entries().len();
            drop(held);
            assert!(
                matches!(waited, Ok(Ok(()))),
                "the second life waited for the archive: {waited:?}"
            );
            assert_eq!(indexed, 1, "the archive changed while it was held");
        });
        assert_eq!(recorder.journal.keys().unwrap(), [0, 1]);
        let ids: Vec<u64> =
            recorder.into_archive().unwrap().entries().iter().map(|e| e.id).collect();
        assert_eq!(ids, [0, 1]);
    }
}
