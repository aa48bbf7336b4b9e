//! `protocell run`: a scenario from t = 0 to its end, written to an output directory; and
//! `protocell run --resume DIR`, which finishes a run that was killed or interrupted.
//!
//! Founders and every followed daughter run as independent tasks ([`crate::population`]); the
//! `[population]` mode decides which daughters are followed: all (tree), one chosen by a coin from
//! the parent's stream (lineage, as the paper does), or a reproducible thinning (capped). Every
//! finished life is committed to the journal before its daughters start
//! ([`crate::record::recorder`]).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::cell::life::{CellTask, Settings};
use crate::cell::pipeline::{Physics, Protocell};
use crate::cell::rows::{CellRecord, DivisionRow};
use crate::error::Error;
use crate::output::frames::{draw, FrameQueue};
use crate::output::journal::Journal;
use crate::output::layout::{default_root, RunDir};
use crate::output::manifest::{PriorRun, RunStatus};
use crate::output::{DirLock, Manifest};
use crate::population::share::Share;
use crate::population::{schedule, Followed, Policy, Progress};
use crate::record::archive::{Archive, FollowedState};
use crate::record::recorder::Recorder;
use crate::scenario::{PopulationMode, Scenario};

/// Wall time between two rewrites of the output files during a run, by default.
pub const CHECKPOINT_EVERY: Duration = Duration::from_secs(30);

/// How to run, besides the scenario.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output directory; default `runs/<scenario name>`.
    pub out_dir: Option<PathBuf>,
    /// Replaces the scenario's seed.
    pub seed: Option<u64>,
    /// Worker threads (0 or 1: one).
    pub threads: usize,
    /// The command line, recorded in the manifest.
    pub command: String,
    /// Write PNG frames of every simulated cell at the snapshot interval; by default only in
    /// lineage mode (a lineage is few cells, and its frames show the cycle).
    pub frames: Option<bool>,
    /// Replace the outputs of an earlier run in the output directory.
    pub force: bool,
    /// Wall time between checkpoints of the output files; default [`CHECKPOINT_EVERY`].
    pub checkpoint: Option<Duration>,
    /// Counters the run updates as it goes, for a progress display, and its stop request.
    pub progress: Option<std::sync::Arc<Progress>>,
    /// Run only this share of the founders ([`Share`]); `out_dir` is then the share's directory.
    pub share: Option<Share>,
}

/// What a finished run reports: where its files are, its times, and the index of its lives (their
/// records and divisions; the rest is in the journal).
pub struct RunSummary {
    pub out_dir: PathBuf,
    pub archive: Archive,
    /// Simulated time at the end, s.
    pub t_end_s: f64,
    pub wall_s: f64,
}

impl RunSummary {
    /// Every recorded cell, by id.
    pub fn cells(&self) -> Result<Vec<CellRecord>, Error> {
        (0..self.archive.entries().len()).map(|k| self.archive.record(k)).collect()
    }

    /// Every division, by the parent's id.
    pub fn divisions(&self) -> Result<Vec<DivisionRow>, Error> {
        (0..self.archive.entries().len())
            .filter_map(|k| self.archive.division(k).transpose())
            .collect()
    }
}

pub(crate) fn policy(s: &Scenario, seed: u64) -> Policy {
    let p = &s.population;
    let max_generation = p.max_generations;
    match p.mode {
        PopulationMode::Tree => Policy::Tree { max_generation },
        PopulationMode::Lineage => Policy::Lineage { max_generation },
        PopulationMode::Capped => Policy::Capped {
            max_generation,
            max_cells: u64::from(p.max_cells),
            founders: u64::from(p.founders),
            seed,
        },
    }
}

fn path_error(path: &Path, reason: impl Into<String>) -> Error {
    Error::Path { path: path.to_owned(), reason: reason.into() }
}

/// Makes `dir` ready for a new run: refused if it holds anything but its lock, unless `force`,
/// which removes the files of an earlier run (and nothing else).
fn prepare_out_dir(dir: &Path, force: bool) -> Result<(), Error> {
    if let Ok(entries) = std::fs::read_dir(dir) {
        let names: Vec<String> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into())
            .filter(|n| n != RunDir::LOCK)
            .collect();
        if !names.is_empty() && !force {
            return Err(path_error(
                dir,
                "the output directory exists and is not empty: pass --force to replace its run, or --resume to finish it",
            ));
        }
        for name in names {
            let p = dir.join(&name);
            let removed = if !RunDir::is_run_entry(&name) {
                Ok(())
            } else if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            removed.map_err(|e| {
                path_error(&p, format!("cannot remove the earlier run's file: {e}"))
            })?;
        }
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| path_error(dir, format!("cannot create the directory: {e}")))?;
    let probe = dir.join(format!(".write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .map_err(|e| path_error(dir, format!("the directory is not writable: {e}")))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// Runs a scenario and writes its output directory, holding it locked ([`DirLock`]: one writer per
/// directory).
pub fn run(scenario: &Scenario, opts: &RunOptions) -> Result<RunSummary, Error> {
    let out_dir = opts.out_dir.clone().unwrap_or_else(|| default_root(&scenario.meta.name));
    let _lock = DirLock::acquire(&out_dir)?;
    prepare_out_dir(&out_dir, opts.force)?;
    let seed = opts.seed.unwrap_or(scenario.meta.seed);
    let src = &scenario.source;
    let threads = opts.threads.max(1);
    let mut manifest = Manifest::new(
        opts.command.clone(),
        &scenario.meta.name,
        &src.file,
        &src.text,
        seed,
        threads,
    );
    manifest.frames = opts.frames.unwrap_or(scenario.population.mode == PopulationMode::Lineage);
    let archive = Archive::new(
        vec![Journal::open(&RunDir::new(&out_dir).journal())?],
        &RunDir::new(&out_dir).spill(),
    )?;
    execute(scenario, &out_dir, manifest, archive, Vec::new(), opts)
}

/// Finishes the run in `dir` from its journal: the cells it had finished are kept, the cells that
/// were running or waiting start again from their birth. The result is the same as that of an
/// uninterrupted run.
pub fn resume(dir: &Path, opts: &RunOptions) -> Result<RunSummary, Error> {
    let old = PriorRun::read(dir)?;
    let _lock = DirLock::acquire(dir)?;
    RunDir::new(dir).remove_temporaries()?;
    let (file, scenario_text, seed) = (old.scenario_file, old.scenario_text, old.seed);
    let scenario = Scenario::from_toml(&scenario_text, &file).map_err(Error::from)?;
    if !RunDir::new(dir).journal().is_dir() {
        return Err(path_error(dir, "has no journal to resume from"));
    }
    let archive = Archive::read(&[RunDir::new(dir).journal()], &RunDir::new(dir).spill())?;
    let waiting = archive.waiting()?;
    let done = archive.entries().len();
    let threads = opts.threads.max(1);
    let mut manifest = Manifest::new(
        opts.command.clone(),
        &scenario.meta.name,
        &file,
        &scenario_text,
        seed,
        threads,
    );
    manifest.frames = old.frames;
    manifest.resumed_from = Some(done);
    let opts = RunOptions { seed: Some(seed), share: old.share, ..opts.clone() };
    execute(&scenario, dir, manifest, archive, waiting, &opts)
}

/// Runs the founders not yet in `archive` and the `waiting` daughters, then writes the outputs.
fn execute(
    scenario: &Scenario,
    out_dir: &Path,
    mut manifest: Manifest,
    archive: Archive,
    waiting: Vec<FollowedState>,
    opts: &RunOptions,
) -> Result<RunSummary, Error> {
    let frames_dir = manifest.frames.then(|| RunDir::new(out_dir).frames());
    if let Some(d) = &frames_dir {
        std::fs::create_dir_all(d)
            .map_err(|e| path_error(d, format!("cannot create the directory: {e}")))?;
    }
    manifest.share = opts.share;
    let physics = Arc::new(Physics::from_scenario(scenario));
    let seed = manifest.seed;
    let start = Instant::now();
    let steps = |t: f64| ((t / physics.dt).round() as u64).max(1);
    let end_step = steps(scenario.meta.t_end_s);
    // The founders not yet recorded (the founders' ids are their numbers).
    let mine = |k: &u32| opts.share.is_none_or(|s| s.takes(*k));
    let recorded: BTreeSet<u64> =
        archive.entries().iter().filter(|e| e.generation == 0).map(|e| e.id).collect();
    let founders: Vec<u32> = (0..scenario.population.founders)
        .filter(mine)
        .filter(|&k| !recorded.contains(&u64::from(k)))
        .collect();
    drop(recorded);

    let recorder = Recorder::new(
        out_dir,
        manifest,
        scenario.output.snapshot_cells as usize,
        archive,
        opts.checkpoint.unwrap_or(CHECKPOINT_EVERY),
    )?;
    recorder.write_manifest()?;
    recorder.write(RunStatus::Running)?;
    let progress = opts.progress.clone().unwrap_or_default();
    let threads = opts.threads.max(1);
    let outcome = std::thread::scope(|scope| {
        let (frames, drawn) = match &frames_dir {
            Some(dir) => {
                let (queue, received) = FrameQueue::new();
                (Some(queue), Some(scope.spawn(move || draw(dir, received))))
            }
            None => (None, None),
        };
        let settings = Settings {
            end_step,
            sample_every: steps(scenario.output.sample_interval_s),
            snapshot_every: steps(scenario.output.snapshot_interval_s),
            frames,
        };
        let task = |cell| CellTask { cell, settings: &settings };
        let restore = |s| task(Protocell::restore(&physics, seed, s));
        let mut agents: Vec<Followed<CellTask>> = founders
            .iter()
            .map(|&k| Followed::alone(task(Protocell::founder(&physics, seed, k))))
            .collect();
        agents.extend(
            waiting.into_iter().map(|(s, stand_in)| Followed {
                agent: restore(s),
                stand_in: stand_in.map(restore),
            }),
        );
        let checkpoints = scope.spawn(|| {
            // A checkpoint that cannot be written (a full disk) stops the run.
            recorder
                .checkpoints()
                .inspect_err(|_| progress.stop.store(true, std::sync::atomic::Ordering::Relaxed))
        });
        let result = schedule(agents, policy(scenario, seed), threads, &progress, &recorder);
        // The last frame queue closes with the settings, and the frame writer finishes.
        drop(settings);
        let drawn = drawn.map_or(Ok(()), |h| h.join().expect("the frame writer does not panic"));
        recorder.stop_checkpoints();
        let written = checkpoints.join().expect("the checkpoint thread does not panic");
        drawn.and(written).and(result)
    });
    match outcome {
        Ok(()) => recorder.write(RunStatus::Complete)?,
        Err(e) => {
            let status = if matches!(e, Error::Interrupted) {
                RunStatus::Interrupted
            } else {
                RunStatus::Failed
            };
            let _ = recorder.write(status);
            return Err(e);
        }
    }
    Ok(RunSummary {
        out_dir: out_dir.to_owned(),
        archive: recorder.into_archive()?,
        t_end_s: end_step as f64 * physics.dt,
        wall_s: start.elapsed().as_secs_f64(),
    })
}
