//! `protocell merge DIR`: joins the complete shares `DIR/task-<I>-of-<N>` of one run
//! ([`crate::population::share`]) into DIR's output files, from their journals, with the same
//! writers as an unsplit run: the tables, lineage files, pictures and MCAP messages equal those of
//! the run with every founder in one process.

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::output::atomic::write_bytes;
use crate::output::layout::RunDir;
use crate::output::manifest::{PriorRun, RunStatus};
use crate::output::{DirLock, Manifest};
use crate::population::share::Share;
use crate::record::archive::Archive;
use crate::record::write::{digests, write_outputs};
use crate::scenario::Scenario;

/// What a merge joined.
#[derive(Debug, Clone)]
pub struct Merged {
    pub tasks: usize,
    pub cells: usize,
}

fn refuse(dir: &Path, reason: impl Into<String>) -> Error {
    Error::Path { path: dir.to_owned(), reason: reason.into() }
}

/// The share directories in `dir`, by task; every task of one N must be there.
fn shares(dir: &Path) -> Result<Vec<(Share, PathBuf)>, Error> {
    let entries = std::fs::read_dir(dir).map_err(|e| refuse(dir, e.to_string()))?;
    let mut found: Vec<(Share, PathBuf)> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| Share::parse(&e.file_name().to_string_lossy()).map(|s| (s, e.path())))
        .collect();
    found.sort_by_key(|(s, _)| (s.tasks, s.task));
    let tasks = found
        .first()
        .ok_or_else(|| refuse(dir, "holds no share directories (task-<I>-of-<N>)"))?
        .0
        .tasks;
    if found.iter().any(|(s, _)| s.tasks != tasks) {
        return Err(refuse(dir, "holds shares of different task counts"));
    }
    let missing: Vec<String> = (0..tasks)
        .filter(|&t| !found.iter().any(|(s, _)| s.task == t))
        .map(|task| Share { task, tasks }.dir_name())
        .collect();
    if !missing.is_empty() {
        return Err(refuse(dir, format!("misses {}", missing.join(", "))));
    }
    Ok(found)
}

/// Merges the shares in `dir` into `dir`'s output files and manifest.
pub fn merge(dir: &Path, command: String) -> Result<Merged, Error> {
    let _lock = DirLock::acquire(dir)?;
    let found = shares(dir)?;
    let mut first: Option<PriorRun> = None;
    for (share, path) in &found {
        let r = PriorRun::read(path)?;
        if r.status != RunStatus::Complete {
            return Err(refuse(
                path,
                format!("is {}, not complete: finish it with `run --resume`", r.status),
            ));
        }
        if r.share != Some(*share) {
            return Err(refuse(path, format!("its manifest records the share {:?}", r.share)));
        }
        if let Some(f) = &first {
            if (&f.scenario_text, f.seed, f.frames) != (&r.scenario_text, r.seed, r.frames) {
                return Err(refuse(path, "another scenario, seed or frames setting than task 0"));
            }
        }
        copy_frames(path, dir)?;
        first.get_or_insert(r);
    }
    let r = first.expect("at least one share");
    let journals: Vec<PathBuf> =
        found.iter().map(|(_, path)| RunDir::new(path).journal()).collect();
    let archive = Archive::read(
        &journals,
        &dir.join(format!(".merge.spill.partial-{}", std::process::id())),
    )?;
    let ids = |w: &[crate::record::archive::Entry]| (w[0].id, w[1].id);
    if let Some((id, _)) = archive.entries().windows(2).map(ids).find(|(a, b)| a == b) {
        return Err(refuse(dir, format!("cell {id} is in two shares")));
    }
    let scenario = Scenario::from_toml(&r.scenario_text, &r.scenario_file).map_err(Error::from)?;
    let mut manifest =
        Manifest::new(command, &scenario.meta.name, &r.scenario_file, &r.scenario_text, r.seed, 1);
    manifest.frames = r.frames;
    manifest.merged_from = Some(found.len());
    manifest.finish(RunStatus::Complete);
    write_outputs(dir, &archive, &manifest, scenario.output.snapshot_cells as usize)?;
    manifest.outputs = digests(dir)?;
    manifest.write(&RunDir::new(dir).manifest())?;
    Ok(Merged { tasks: found.len(), cells: archive.entries().len() })
}

/// Copies the share's PNG frames into `dir/frames`.
fn copy_frames(share: &Path, dir: &Path) -> Result<(), Error> {
    let from = RunDir::new(share).frames();
    let Ok(entries) = std::fs::read_dir(&from) else { return Ok(()) };
    let to = RunDir::new(dir).frames();
    std::fs::create_dir_all(&to).map_err(|e| refuse(&to, e.to_string()))?;
    for e in entries.filter_map(|e| e.ok()) {
        let bytes = std::fs::read(e.path()).map_err(|err| refuse(&e.path(), err.to_string()))?;
        write_bytes(&to.join(e.file_name()), &bytes)?;
    }
    Ok(())
}
