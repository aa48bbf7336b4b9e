//! What each command asks for, typed. The command line parses into one of these requests; the
//! library validates it once and does the work, and gives back a typed report for the command line
//! to print. No default is defined in two places.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use polars::prelude::DataFrame;

use crate::dispersion::{analyse, Dispersion};
use crate::error::Error;
use crate::output::atomic::write_bytes;
use crate::output::layout::{default_root, RunDir, SweepDir};
use crate::output::table::write_parquet;
use crate::population::share::Share;
use crate::population::Progress;
use crate::scenario::Scenario;
use crate::study::bench::{self, BenchReport, CycleBench, OutputBench, RunCost};
use crate::study::reproduce;
use crate::study::run::{resume, run, RunOptions, RunSummary};
use crate::study::stats::{self, Stats};
use crate::study::sweep::{is_sweep_file, run_share, Sweep, SweepSummary};
use crate::study::sweep_stats::{self, Point};

/// The worker threads asked for, or every core.
pub fn threads_or_all(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Reads a scenario file.
pub fn load(path: &Path) -> Result<Scenario, Error> {
    Scenario::from_file(path).map_err(Error::from)
}

/// Where a run starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// The embedded default scenario.
    Default,
    /// A scenario file.
    File(PathBuf),
    /// The interrupted run in a directory (its scenario, seed and options come from there).
    Resume(PathBuf),
}

/// `protocell run`.
#[derive(Debug, Clone)]
pub struct RunRequest {
    pub start: Start,
    /// Output directory [default: runs/<scenario name>, and a share's directory under it].
    pub out: Option<PathBuf>,
    pub seed: Option<u64>,
    pub threads: Option<usize>,
    /// PNG frames of every simulated cell [default: only in lineage mode].
    pub frames: Option<bool>,
    pub force: bool,
    /// Wall seconds between rewrites of the outputs (the command line's default is
    /// [`crate::study::run::CHECKPOINT_EVERY`]).
    pub checkpoint_s: f64,
    /// This process's share: `--task`, `--tasks` or the Slurm array's.
    pub task: Option<usize>,
    pub tasks: Option<usize>,
    /// The command line, for the manifest.
    pub command: String,
}

/// A run request checked and resolved, ready to execute.
pub struct PreparedRun {
    pub scenario: Scenario,
    /// The counters the run updates, and its stop request.
    pub progress: Arc<Progress>,
    options: RunOptions,
    resume: Option<PathBuf>,
    /// The run's directory.
    pub out_dir: PathBuf,
}

impl RunRequest {
    /// Validates the request (reading the environment through `env` for the Slurm array).
    pub fn prepare(self, env: impl Fn(&str) -> Option<String>) -> Result<PreparedRun, Error> {
        let scenario = match &self.start {
            Start::Default => Scenario::embedded_default(),
            Start::File(path) => load(path)?,
            Start::Resume(dir) => {
                let r = crate::output::manifest::PriorRun::read(dir)?;
                Scenario::from_toml(&r.scenario_text, &r.scenario_file).map_err(Error::from)?
            }
        };
        let share = Share::requested(self.task, self.tasks, env)?;
        let out = match share {
            Some(s) => {
                let base = self.out.unwrap_or_else(|| default_root(&scenario.meta.name));
                Some(base.join(s.dir_name()))
            }
            None => self.out,
        };
        let s = self.checkpoint_s;
        let checkpoint = Duration::try_from_secs_f64(s).map_err(|_| Error::Usage {
            flag: "--checkpoint".into(),
            reason: format!("must be a non-negative number of seconds, not {s}"),
        })?;
        let progress = Arc::new(Progress::default());
        let options = RunOptions {
            share,
            out_dir: out,
            seed: self.seed,
            threads: threads_or_all(self.threads),
            command: self.command,
            frames: self.frames,
            force: self.force,
            checkpoint: Some(checkpoint),
            progress: Some(progress.clone()),
        };
        let resume = match self.start {
            Start::Resume(dir) => Some(dir),
            _ => None,
        };
        let out_dir = match (&resume, &options.out_dir) {
            (Some(dir), _) | (None, Some(dir)) => dir.clone(),
            (None, None) => default_root(&scenario.meta.name),
        };
        Ok(PreparedRun { scenario, progress, options, resume, out_dir })
    }
}

impl PreparedRun {
    /// The lives this process is expected to simulate when each divides with probability `p`
    /// after `cycle_s` of model time: the generations born before the run's end, as far as the
    /// population's limits allow, for the founders of its share. `None` for a resumed run (its
    /// counters start at the interruption, the expected count at the start).
    pub fn expected_lives(&self, p: f64, cycle_s: f64) -> Option<f64> {
        if self.resume.is_some() {
            return None;
        }
        let s = &self.scenario;
        let founders = (0..s.population.founders)
            .filter(|&k| self.options.share.is_none_or(|share| share.takes(k)))
            .count() as u64;
        let generations = (s.meta.t_end_s / cycle_s).floor().min(u32::MAX as f64) as u32;
        Some(crate::study::run::policy(s, 0).expected_lives(founders, p, generations))
    }

    pub fn execute(&self) -> Result<RunSummary, Error> {
        match &self.resume {
            Some(dir) => resume(dir, &self.options),
            None => run(&self.scenario, &self.options),
        }
    }
}

/// `protocell sweep`.
#[derive(Debug, Clone)]
pub struct SweepRequest {
    pub file: PathBuf,
    /// Output directory [default: runs/<sweep name>].
    pub out: Option<PathBuf>,
    pub task: Option<usize>,
    pub tasks: Option<usize>,
    pub threads: Option<usize>,
}

/// What a sweep's share did.
pub struct SweepReport {
    pub sweep: Sweep,
    pub out: PathBuf,
    pub summary: SweepSummary,
}

impl SweepRequest {
    pub fn execute(self, env: impl Fn(&str) -> Option<String>) -> Result<SweepReport, Error> {
        let sweep = Sweep::from_file(&self.file).map_err(Error::from)?;
        let share =
            Share::requested(self.task, self.tasks, env)?.unwrap_or(Share { task: 0, tasks: 1 });
        let out = self.out.unwrap_or_else(|| default_root(&sweep.name));
        let summary = run_share(&sweep, &out, share, threads_or_all(self.threads))?;
        Ok(SweepReport { sweep, out, summary })
    }
}

/// `protocell stats`.
#[derive(Debug, Clone)]
pub struct StatsRequest {
    pub dir: PathBuf,
    /// Also the statistics of every point of a sweep (for JSON output).
    pub per_point: bool,
    /// Where the tidy tables go [default: nowhere for a run, the sweep directory for a sweep].
    pub parquet: Option<PathBuf>,
    pub options: stats::Options,
}

/// The statistics of a run, or of every point of a sweep.
pub enum StatsReport {
    Run(Box<Stats>),
    Sweep {
        /// Reliability per point, as written to reliability.parquet.
        reliability: DataFrame,
        /// Where the sweep's tables were written.
        written_to: PathBuf,
        /// Every point's statistics, when asked for.
        points: Option<Vec<(Point, Stats)>>,
    },
}

impl StatsRequest {
    pub fn execute(self) -> Result<StatsReport, Error> {
        if SweepDir::is_sweep(&self.dir) {
            let out = self.parquet.unwrap_or_else(|| self.dir.clone());
            let points = sweep_stats::point_stats(&self.dir, self.options)?;
            let mut tables = sweep_stats::tables(&self.dir, &points, self.options)?;
            create_dir(&out)?;
            for (name, df) in &mut tables {
                write_parquet(&out.join(name), df, &[])?;
            }
            let points = self.per_point.then_some(points);
            return Ok(StatsReport::Sweep {
                reliability: tables.swap_remove(0).1,
                written_to: out,
                points,
            });
        }
        let st = stats::compute(&self.dir, self.options)?;
        if let Some(out) = &self.parquet {
            create_dir(out)?;
            let frames = st
                .frames()
                .map_err(|e| Error::Parquet { path: out.clone(), message: e.to_string() })?;
            for (name, mut df) in frames {
                write_parquet(&out.join(name), &mut df, &[])?;
            }
        }
        Ok(StatsReport::Run(Box::new(st)))
    }
}

/// Creates `dir` and its parents, as an output of the request.
fn create_dir(dir: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::Path { path: dir.to_owned(), reason: e.to_string() })
}

/// `protocell render`.
#[derive(Debug, Clone)]
pub struct RenderRequest {
    pub dir: PathBuf,
    pub cell: u64,
    /// A GIF file or a directory of PNG frames [default: DIR/render/cell<ID>.gif].
    pub out: Option<PathBuf>,
    /// One recorded field instead of g1 over g2.
    pub field: Option<String>,
}

impl RenderRequest {
    /// The number of frames drawn and where.
    pub fn execute(self) -> Result<(usize, PathBuf), Error> {
        RunDir::open(&self.dir)?;
        let out = self
            .out
            .unwrap_or_else(|| self.dir.join("render").join(format!("cell{}.gif", self.cell)));
        if let Some(parent) = out.parent().filter(|_| out.extension().is_some_and(|e| e == "gif")) {
            create_dir(parent)?;
        }
        let n = crate::output::render::render(&self.dir, self.cell, &out, self.field.as_deref())?;
        Ok((n, out))
    }
}

/// `protocell reproduce`.
#[derive(Debug, Clone)]
pub struct ReproduceRequest {
    pub dir: PathBuf,
    pub hashes_only: bool,
    pub threads: Option<usize>,
    pub keep: Option<PathBuf>,
}

impl ReproduceRequest {
    pub fn execute(self) -> Result<reproduce::Report, Error> {
        let opts = reproduce::Options {
            hashes_only: self.hashes_only,
            threads: threads_or_all(self.threads),
            keep: self.keep,
        };
        reproduce::reproduce(&self.dir, &opts)
    }
}

/// What `protocell check` found valid.
pub enum Checked {
    Scenario(Box<Scenario>),
    Sweep(Sweep),
}

/// `protocell check`: a scenario or a sweep file.
pub fn check(path: &Path) -> Result<Checked, Error> {
    if is_sweep_file(path) {
        return Ok(Checked::Sweep(Sweep::from_file(path).map_err(Error::from)?));
    }
    Ok(Checked::Scenario(Box::new(load(path)?)))
}

/// `protocell dispersion`: the linear stability of the scenario's homogeneous steady state.
pub fn dispersion(path: &Path) -> Result<Dispersion, Error> {
    let s = load(path)?;
    analyse(&s.chemistry.kinetics(), &s.chemistry.d_um2_s, s.membrane.initial_radius_um)
        .ok_or_else(|| Error::NoSteadyState { file: s.source.file.clone() })
}

/// `protocell bench`: which measurement.
#[derive(Debug, Clone)]
pub enum BenchRequest {
    /// Every throughput figure, on a scenario [default: the embedded default].
    All { scenario: Option<PathBuf> },
    /// The first founder's first cycle, stage by stage.
    Cycle { scenario: Option<PathBuf> },
    /// The whole run's cost, from a pilot of this many founders.
    Cost { scenario: Option<PathBuf>, pilot_founders: u32 },
    /// The writing of the outputs of this many recorded cells.
    Outputs(usize),
    /// The kernel's input and result on an n×n lattice after `steps`, written to `path`.
    Reference { path: PathBuf, size: usize, steps: u64 },
}

/// What a bench request measured.
pub enum BenchOutcome {
    All(BenchReport),
    Cycle(CycleBench),
    Cost(RunCost),
    Outputs(OutputBench),
    Reference(PathBuf),
}

impl BenchRequest {
    pub fn execute(self) -> Result<BenchOutcome, Error> {
        let scenario = |path: Option<PathBuf>| {
            path.map_or_else(|| Ok(Scenario::embedded_default()), |p| load(&p))
        };
        Ok(match self {
            BenchRequest::All { scenario: s } => {
                BenchOutcome::All(bench::run_all(&scenario(s)?, threads_or_all(None))?)
            }
            BenchRequest::Cycle { scenario: s } => {
                BenchOutcome::Cycle(bench::cycle_throughput(&scenario(s)?))
            }
            BenchRequest::Cost { scenario: s, pilot_founders } => BenchOutcome::Cost(
                bench::run_cost(&scenario(s)?, pilot_founders, threads_or_all(None))?,
            ),
            BenchRequest::Outputs(n) => {
                let dir = std::env::temp_dir()
                    .join(format!("protocell-bench-outputs-{}", std::process::id()));
                let r = bench::output_throughput(n, &dir);
                let _ = std::fs::remove_dir_all(&dir);
                BenchOutcome::Outputs(r?)
            }
            BenchRequest::Reference { path, size, steps } => {
                let case = bench::reference_case(size.max(2), steps);
                write_bytes(&path, case.to_string().as_bytes())?;
                BenchOutcome::Reference(path)
            }
        })
    }
}
