//! The command line: clap parses it into [`Command`], which becomes one typed request of the
//! library ([`Command::request`]).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use protocell::study::bench;
use protocell::study::report::ReportRequest;
use protocell::study::request::{
    BenchRequest, RenderRequest, ReproduceRequest, RunRequest, Start, StatsRequest, SweepRequest,
};
use protocell::study::run::CHECKPOINT_EVERY;
use protocell::study::stats;

#[derive(Parser)]
#[command(
    name = "protocell",
    version,
    about = "Turing protocells: vesicle self-reproduction through symmetry-breaking instabilities"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run a scenario (the embedded default when no file is given).
    #[command(
        after_help = "Examples:\n  protocell run                                   the embedded default, into runs/default\n  protocell run scenarios/fig5_growth_division.toml --out runs/fig5\n  protocell run --resume runs/fig5                finish an interrupted run"
    )]
    Run {
        scenario: Option<PathBuf>,
        /// Output directory [default: runs/<scenario name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Write PNG frames of every simulated cell at the snapshot interval (the default in
        /// lineage mode).
        #[arg(long, conflicts_with = "no_frames")]
        frames: bool,
        /// Write no PNG frames.
        #[arg(long)]
        no_frames: bool,
        /// Replace the outputs of an earlier run in the output directory.
        #[arg(long)]
        force: bool,
        /// Wall seconds between rewrites of the output files while the run goes on (0: after every
        /// finished cell), stretched to 10 times the last rewrite's duration in large runs. Every
        /// finished cell is in the journal at once, whatever this is.
        #[arg(long, value_name = "SECONDS", default_value_t = CHECKPOINT_EVERY.as_secs_f64())]
        checkpoint: f64,
        /// Finish the interrupted or killed run in DIR (its scenario, seed and options come from
        /// DIR).
        #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "out", "seed", "force", "frames", "no_frames"])]
        resume: Option<PathBuf>,
        /// Run only the founders k with k mod N = I, into OUT/task-I-of-N (`merge OUT` joins the
        /// shares) [default: from the Slurm array variables when they are set].
        #[arg(long, conflicts_with = "resume")]
        task: Option<usize>,
        /// Number of processes sharing the founders [default: $SLURM_ARRAY_TASK_COUNT].
        #[arg(long, conflicts_with = "resume")]
        tasks: Option<usize>,
    },
    /// Join the complete shares DIR/task-I-of-N of a run split with `run --task I --tasks N` into
    /// DIR's output files (the same as the unsplit run's).
    #[command(
        after_help = "Example:\n  protocell merge runs/big      after protocell run SCENARIO --task I --tasks N --out runs/big for every I"
    )]
    Merge { dir: PathBuf },
    /// Run a parameter sweep (or this process's share of it: task I of N).
    #[command(
        after_help = "Examples:\n  protocell sweep scenarios/sweep_td_k3.toml\n  protocell sweep scenarios/sweep_td_k3.toml --task 0 --tasks 2 --threads 1"
    )]
    Sweep {
        sweep: PathBuf,
        /// Output directory [default: runs/<sweep name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// This process's task index [default: $SLURM_ARRAY_TASK_ID − $SLURM_ARRAY_TASK_MIN, or 0].
        #[arg(long)]
        task: Option<usize>,
        /// Number of processes sharing the sweep [default: $SLURM_ARRAY_TASK_COUNT, or 1].
        #[arg(long)]
        tasks: Option<usize>,
        /// Worker threads per task [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Validate a scenario or a sweep file and print the resolved parameters.
    #[command(after_help = "Example:\n  protocell check scenarios/default.toml")]
    Check { scenario: PathBuf },
    /// Linear stability of the homogeneous steady state inside the cell.
    #[command(
        after_help = "Example:\n  protocell dispersion scenarios/fig3_rigid_disc.toml --json"
    )]
    Dispersion {
        scenario: PathBuf,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },
    /// Lineage statistics of a run, from DIR's Parquet files.
    #[command(
        after_help = "Examples:\n  protocell stats runs/default\n  protocell stats runs/default --json --from-generation 2"
    )]
    Stats {
        dir: PathBuf,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
        /// Also write the tidy tables (stats_measures, stats_generations, stats_survival,
        /// stats_extinction .parquet) into this directory; for a sweep, where reliability.parquet
        /// and survival.parquet go (default: the sweep directory).
        #[arg(long)]
        parquet: Option<PathBuf>,
        #[command(flatten)]
        options: StatsOptions,
    },
    /// One self-contained HTML page of a run or a sweep: provenance, lineage statistics with
    /// their intervals, charts, the lineage tree, the first founder's movie and the failures.
    #[command(
        after_help = "Examples:\n  protocell report runs/default                  runs/default/report.html\n  protocell report runs/sweep_td_k3 --out td_k3.html"
    )]
    Report {
        dir: PathBuf,
        /// The HTML file [default: DIR/report.html].
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        options: StatsOptions,
    },
    /// Pictures of one cell over time, from DIR/run.mcap.
    #[command(
        after_help = "Examples:\n  protocell render runs/default --cell 0                   runs/default/render/cell0.gif\n  protocell render runs/default --cell 0 --species g1 --out frames/"
    )]
    Render {
        dir: PathBuf,
        /// The cell id (cells.parquet).
        #[arg(long)]
        cell: u64,
        /// An animated GIF (FILE.gif) or a directory of PNG frames [default:
        /// DIR/render/cell<ID>.gif].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Draw one species (r1, r2, g1, g2, g0) instead of g1 red over g2 blue.
        #[arg(long)]
        species: Option<String>,
    },
    /// Re-run DIR's scenario and seed and compare every output's content with DIR's (exit 1 if
    /// any differs).
    #[command(
        after_help = "Examples:\n  protocell reproduce runs/default\n  protocell reproduce runs/default --hashes-only"
    )]
    Reproduce {
        dir: PathBuf,
        /// Compare with the digests recorded in DIR/manifest.json instead of DIR's files.
        #[arg(long)]
        hashes_only: bool,
        /// Worker threads of the re-run [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Keep the re-run in this directory instead of a temporary one.
        #[arg(long)]
        keep: Option<PathBuf>,
    },
    /// Throughput measurements.
    #[command(
        after_help = "Examples:\n  protocell bench\n  protocell bench --cycle --scenario benchmarks/dx025.toml\n  protocell bench --cost --scenario scenarios/lineage_stats_example.toml"
    )]
    Bench {
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
        /// Instead, write the kernel's input and result on an N×N lattice (see --reference-size) to
        /// this JSON file, for benchmarks/rd_compare.py to reproduce.
        #[arg(long, value_name = "FILE", conflicts_with_all = ["outputs", "cycle", "cost", "scenario", "json"])]
        reference: Option<PathBuf>,
        /// Size of the reference lattice (interior sites per side).
        #[arg(long, default_value_t = 16, requires = "reference")]
        reference_size: usize,
        /// Chemistry steps of the reference case.
        #[arg(long, default_value_t = 20, requires = "reference")]
        reference_steps: u64,
        /// Instead, time the writing of the output files of N recorded cells (copies of the default
        /// run's lives, in a temporary directory) and measure its peak memory.
        #[arg(long, value_name = "N", conflicts_with_all = ["cycle", "cost", "scenario"])]
        outputs: Option<usize>,
        /// Instead, time only the first founder's first cycle, stage by stage.
        #[arg(long, conflicts_with = "cost")]
        cycle: bool,
        /// Instead, estimate the scenario's whole run on this machine from a pilot of some of its
        /// founders on one thread: ended cycles per CPU minute, the share of the work that went to
        /// cells that never divided, CPU and wall time.
        #[arg(long)]
        cost: bool,
        /// Founders of the pilot.
        #[arg(long, default_value_t = bench::PILOT_FOUNDERS, requires = "cost")]
        pilot_founders: u32,
        /// The scenario whose founder's cycle, population and run cost are timed [default: the
        /// embedded default]; the kernel is timed on the default's lattices.
        #[arg(long, value_name = "FILE")]
        scenario: Option<PathBuf>,
    },
}

/// The options of the lineage statistics (`stats`, `report`).
#[derive(Debug, Args)]
pub struct StatsOptions {
    /// Leave cells of lower generations out of the run-wide figures (founders start from the
    /// scenario's initial state, not from a division).
    #[arg(long, default_value_t = stats::Options::default().from_generation)]
    from_generation: u32,
    /// Bootstrap resamples of the founder trees.
    #[arg(long, default_value_t = stats::Options::default().resamples)]
    resamples: usize,
    /// Seed of the bootstrap.
    #[arg(long, default_value_t = stats::Options::default().seed)]
    seed: u64,
}

impl From<StatsOptions> for stats::Options {
    fn from(o: StatsOptions) -> Self {
        stats::Options { from_generation: o.from_generation, resamples: o.resamples, seed: o.seed }
    }
}

/// A command as the library's request, with what only the command line decides (quiet, JSON).
pub enum Request {
    Run { request: RunRequest, quiet: bool },
    Merge { dir: PathBuf, command: String },
    Sweep(SweepRequest),
    Check(PathBuf),
    Dispersion { scenario: PathBuf, json: bool },
    Stats { request: StatsRequest, json: bool },
    Report(ReportRequest),
    Render(RenderRequest),
    Reproduce(ReproduceRequest),
    Bench { request: BenchRequest, json: bool },
}

impl Command {
    /// The request; `command` is the command line, for the manifests.
    pub fn request(self, command: String) -> Request {
        match self {
            Command::Run {
                scenario,
                out,
                seed,
                threads,
                quiet,
                frames,
                no_frames,
                force,
                checkpoint,
                resume,
                task,
                tasks,
            } => {
                let start = match (scenario, resume) {
                    (Some(file), _) => Start::File(file),
                    (None, Some(dir)) => Start::Resume(dir),
                    (None, None) => Start::Default,
                };
                let frames = (frames || no_frames).then_some(frames);
                let checkpoint_s = checkpoint;
                let request = RunRequest {
                    start,
                    out,
                    seed,
                    threads,
                    frames,
                    force,
                    checkpoint_s,
                    task,
                    tasks,
                    command,
                };
                Request::Run { request, quiet }
            }
            Command::Merge { dir } => Request::Merge { dir, command },
            Command::Sweep { sweep, out, task, tasks, threads } => {
                Request::Sweep(SweepRequest { file: sweep, out, task, tasks, threads })
            }
            Command::Check { scenario } => Request::Check(scenario),
            Command::Dispersion { scenario, json } => Request::Dispersion { scenario, json },
            Command::Stats { dir, json, parquet, options } => Request::Stats {
                request: StatsRequest { dir, per_point: json, parquet, options: options.into() },
                json,
            },
            Command::Report { dir, out, options } => {
                Request::Report(ReportRequest { dir, out, options: options.into() })
            }
            Command::Render { dir, cell, out, species } => {
                Request::Render(RenderRequest { dir, cell, out, field: species })
            }
            Command::Reproduce { dir, hashes_only, threads, keep } => {
                Request::Reproduce(ReproduceRequest { dir, hashes_only, threads, keep })
            }
            Command::Bench {
                json,
                reference,
                reference_size,
                reference_steps,
                outputs,
                cycle,
                cost,
                pilot_founders,
                scenario,
            } => {
                let request = match (reference, outputs, cycle, cost) {
                    (Some(path), ..) => BenchRequest::Reference {
                        path,
                        size: reference_size,
                        steps: reference_steps,
                    },
                    (None, Some(n), ..) => BenchRequest::Outputs(n),
                    (None, None, true, _) => BenchRequest::Cycle { scenario },
                    (None, None, false, true) => BenchRequest::Cost { scenario, pilot_founders },
                    (None, None, false, false) => BenchRequest::All { scenario },
                };
                Request::Bench { request, json }
            }
        }
    }
}
