//! `protocell reproduce DIR`: re-runs the scenario text and seed recorded in DIR's manifest and
//! compares the content of every output file ([`crate::output::digest`]) with DIR's, or with the
//! digests the manifest recorded when the run completed (`--hashes-only`, no data needed).
//!
//! The guarantee checked: the same program version gives the same content for the same scenario
//! text and seed, whatever the thread count, on any x86-64 CPU (every vector width rounds the same
//! way: [`crate::physics::simd`]). `exp`, `ln` and `powf` come from the platform's libm, so another
//! C library version may change the last bits.

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::output::digest::{difference, digest};
use crate::output::layout::RunDir;
use crate::output::manifest::{PriorRun, RunStatus};
use crate::scenario::Scenario;
use crate::study::run::{run, RunOptions};

/// How to reproduce.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Compare with the digests in the manifest instead of DIR's files.
    pub hashes_only: bool,
    /// Worker threads of the re-run.
    pub threads: usize,
    /// Keep the re-run in this directory (default: a temporary directory, removed afterwards).
    pub keep: Option<PathBuf>,
}

/// The verdict on one output file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    Identical,
    /// Where the contents first differ (or the digests, with `--hashes-only`).
    Differs(String),
    OnlyRecorded,
    OnlyRerun,
}

/// The comparison of a run with its re-run.
#[derive(Debug, Clone)]
pub struct Report {
    pub recorded_version: String,
    pub files: Vec<(String, Verdict)>,
}

impl Report {
    pub fn identical(&self) -> bool {
        self.files.iter().all(|(_, v)| *v == Verdict::Identical)
    }
}

/// Removes a temporary directory when dropped, also on error.
struct Scratch(Option<PathBuf>);

impl Drop for Scratch {
    fn drop(&mut self) {
        if let Some(d) = &self.0 {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

/// Re-runs the run in `dir` and compares the outputs.
pub fn reproduce(dir: &Path, opts: &Options) -> Result<Report, Error> {
    let recorded = PriorRun::read(dir)?;
    let refuse = |reason: String| Error::Path { path: dir.to_owned(), reason };
    if recorded.status != RunStatus::Complete {
        return Err(refuse(format!(
            "the run is {}, not complete: finish it with `run --resume` first",
            recorded.status
        )));
    }
    if opts.hashes_only && recorded.outputs.is_empty() {
        return Err(refuse(
            "the manifest records no output digests (written by an older version)".into(),
        ));
    }
    let scenario = Scenario::from_toml(&recorded.scenario_text, &recorded.scenario_file)
        .map_err(Error::from)?;
    let (rerun, _scratch) = match &opts.keep {
        Some(d) => (d.clone(), Scratch(None)),
        None => {
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos());
            let d = std::env::temp_dir()
                .join(format!("protocell-reproduce-{}-{nanos}", std::process::id()));
            (d.clone(), Scratch(Some(d)))
        }
    };
    let options = RunOptions {
        out_dir: Some(rerun.clone()),
        seed: Some(recorded.seed),
        threads: opts.threads,
        command: format!("protocell reproduce {}", dir.display()),
        frames: Some(recorded.frames),
        ..Default::default()
    };
    run(&scenario, &options)?;

    let theirs: Vec<String> = if opts.hashes_only {
        recorded.outputs.keys().cloned().collect()
    } else {
        RunDir::new(dir).output_files()?
    };
    let ours = RunDir::new(&rerun).output_files()?;
    let mut names: Vec<&String> = theirs.iter().chain(&ours).collect();
    names.sort();
    names.dedup();
    let mut files = Vec::with_capacity(names.len());
    for name in names {
        let verdict = match (theirs.contains(name), ours.contains(name)) {
            (true, false) => Verdict::OnlyRecorded,
            (false, _) => Verdict::OnlyRerun,
            (true, true) if opts.hashes_only => {
                let (want, got) = (&recorded.outputs[name], digest(&rerun.join(name))?);
                if *want == got {
                    Verdict::Identical
                } else {
                    Verdict::Differs(format!("digest {got}, the manifest records {want}"))
                }
            }
            (true, true) => match difference(&dir.join(name), &rerun.join(name))? {
                None => Verdict::Identical,
                Some(d) => Verdict::Differs(d),
            },
        };
        files.push((name.clone(), verdict));
    }
    Ok(Report { recorded_version: recorded.version, files })
}
