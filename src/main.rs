//! The `protocell` command: a thin layer over the library. Exit codes: 0 ok, 2 bad input, 1 internal.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use clap::{Parser, Subcommand};
use protocell::cell::stages::StageTime;
use protocell::dispersion::analyse;
use protocell::population::share::Share;
use protocell::population::Progress;
use protocell::study::bench;
use protocell::study::run::{run, RunOptions};
use protocell::{Error, Scenario};

#[derive(Parser)]
#[command(
    name = "protocell",
    version,
    about = "Turing protocells: vesicle self-reproduction through symmetry-breaking instabilities"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (the embedded default when no file is given).
    #[command(after_help = "Examples:\n  protocell run                                   the embedded default, into runs/default\n  protocell run scenarios/fig5_growth_division.toml --out runs/fig5\n  protocell run --resume runs/fig5                finish an interrupted run")]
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
        /// Write PNG frames of every simulated cell at the snapshot interval (the default in lineage mode).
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
        #[arg(long, value_name = "SECONDS", default_value_t = 30.0)]
        checkpoint: f64,
        /// Finish the interrupted or killed run in DIR (its scenario, seed and options come from DIR).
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
    #[command(after_help = "Example:\n  protocell merge runs/big      after protocell run SCENARIO --task I --tasks N --out runs/big for every I")]
    Merge { dir: PathBuf },
    /// Run a parameter sweep (or this process's share of it: task I of N).
    #[command(after_help = "Examples:\n  protocell sweep scenarios/sweep_td_k3.toml\n  protocell sweep scenarios/sweep_td_k3.toml --task 0 --tasks 2 --threads 1")]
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
    /// Validate a scenario and print the resolved parameters.
    #[command(after_help = "Example:\n  protocell check scenarios/default.toml")]
    Check { scenario: PathBuf },
    /// Linear stability of the homogeneous steady state inside the cell.
    #[command(after_help = "Example:\n  protocell dispersion scenarios/fig3_rigid_disc.toml --json")]
    Dispersion {
        scenario: PathBuf,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },
    /// Lineage statistics of a run, from DIR's Parquet files.
    #[command(after_help = "Examples:\n  protocell stats runs/default\n  protocell stats runs/default --json --from-generation 2")]
    Stats {
        dir: PathBuf,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
        /// Also write the tidy tables (stats_measures, stats_generations, stats_survival,
        /// stats_extinction .parquet) into this directory; for a sweep, where reliability.parquet and
        /// survival.parquet go (default: the sweep directory).
        #[arg(long)]
        parquet: Option<PathBuf>,
        /// Leave cells of lower generations out of the run-wide figures (founders start from the
        /// scenario's initial state, not from a division).
        #[arg(long, default_value_t = 1)]
        from_generation: u32,
        /// Bootstrap resamples of the founder trees.
        #[arg(long, default_value_t = 1000)]
        resamples: usize,
        /// Seed of the bootstrap.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Pictures of one cell over time, from DIR/run.mcap.
    #[command(after_help = "Examples:\n  protocell render runs/default --cell 0                   runs/default/render/cell0.gif\n  protocell render runs/default --cell 0 --species g1 --out frames/")]
    Render {
        dir: PathBuf,
        /// The cell id (cells.parquet).
        #[arg(long)]
        cell: u64,
        /// An animated GIF (FILE.gif) or a directory of PNG frames [default: DIR/render/cell<ID>.gif].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Draw one species (r1, r2, g1, g2, g0) instead of g1 red over g2 blue.
        #[arg(long)]
        species: Option<String>,
    },
    /// Re-run DIR's scenario and seed and compare every output's content with DIR's (exit 1 if
    /// any differs).
    #[command(after_help = "Examples:\n  protocell reproduce runs/default\n  protocell reproduce runs/default --hashes-only")]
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
    #[command(after_help = "Examples:\n  protocell bench\n  protocell bench --cycle --scenario benchmarks/dx025.toml")]
    Bench {
        #[arg(long)]
        json: bool,
        #[arg(long)]
        threads: Option<usize>,
        /// Instead, write the kernel's input and result on an N×N lattice (see --reference-size) to
        /// this JSON file, for benchmarks/rd_compare.py to reproduce.
        #[arg(long, value_name = "FILE")]
        reference: Option<PathBuf>,
        /// Size of the reference lattice (interior sites per side).
        #[arg(long, default_value_t = 16)]
        reference_size: usize,
        /// Chemistry steps of the reference case.
        #[arg(long, default_value_t = 20)]
        reference_steps: u64,
        /// Instead, time the writing of the output files of N recorded cells (copies of the default
        /// run's lives, in a temporary directory) and measure its peak memory.
        #[arg(long, value_name = "N")]
        outputs: Option<usize>,
        /// Instead, time only the first founder's first cycle, stage by stage.
        #[arg(long)]
        cycle: bool,
        /// The scenario whose founder's cycle and population are timed [default: the embedded
        /// default]; the kernel is timed on the default's lattices.
        #[arg(long, value_name = "FILE")]
        scenario: Option<PathBuf>,
    },
}

/// glibc's malloc raises its mmap threshold to the size of every large block freed (up to 32 MB),
/// after which large short-lived buffers (the output writer's row groups and sort orders, rewritten
/// at every checkpoint) come from the heaps of the threads and stay resident once freed. A fixed
/// threshold (the default's starting value) keeps them mapped only while they are used: a capped
/// run of 1e3 recorded cells peaked at 36 MB with it and 43 MB without (docs/appendix/performance-history.md, *Memory*).
fn fix_mmap_threshold() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets a tuning parameter of the allocator, before any thread starts.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 * 1024);
    }
}

/// A closed pipe ends the program quietly, as it does other Unix tools (`protocell check … | head`):
/// the default action of SIGPIPE, which Rust's runtime otherwise ignores, so that a write to a closed
/// pipe panics.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: restores the default disposition of one signal, before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    fix_mmap_threshold();
    quiet_on_closed_pipe();
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let ours = |f: fn(&Error) -> bool| e.chain().any(|c| c.downcast_ref::<Error>().is_some_and(f));
            if ours(|e| matches!(e, Error::Interrupted)) {
                eprintln!("interrupted: the finished cells are written; `protocell run --resume DIR` finishes the run");
                return ExitCode::from(130);
            }
            eprintln!("error: {e:#}");
            ExitCode::from(if ours(Error::is_input) { 2 } else { 1 })
        }
    }
}

/// The scenario recorded in a run directory's manifest, for the progress display of `--resume`.
fn resumed_scenario(dir: &std::path::Path) -> anyhow::Result<Scenario> {
    let r = protocell::output::manifest::PriorRun::read(dir)?;
    Ok(Scenario::from_toml(&r.scenario_text, &r.scenario_file).map_err(Error::from)?)
}

/// `--task` and `--tasks`, or else the Slurm array's, from this process's environment.
fn slurm_share(task: Option<usize>, tasks: Option<usize>) -> (Option<usize>, Option<usize>) {
    protocell::population::share::requested(task, tasks, |k| std::env::var(k).ok())
}

fn load(path: &std::path::Path) -> anyhow::Result<Scenario> {
    Ok(Scenario::from_file(path).map_err(Error::from)?)
}

fn bench_scenario(path: Option<&std::path::Path>) -> anyhow::Result<Scenario> {
    path.map_or_else(|| Ok(Scenario::embedded_default()), load)
}

fn execute(command: Command) -> anyhow::Result<()> {
    match command {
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
            let scenario = match (&scenario, &resume) {
                (Some(p), _) => load(p)?,
                (None, Some(dir)) => resumed_scenario(dir)?,
                (None, None) => Scenario::embedded_default(),
            };
            let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let command = std::env::args().collect::<Vec<_>>().join(" ");
            let frames = (frames || no_frames).then_some(frames);
            let progress = Arc::new(Progress::default());
            let share = match slurm_share(task, tasks) {
                (None, None) => None,
                (task, tasks) => Some(Share { task: task.unwrap_or(0), tasks: tasks.unwrap_or(1) }),
            };
            if let Some(s) = share.filter(|s| s.task >= s.tasks) {
                let reason = format!("--task {} must be below --tasks {}", s.task, s.tasks);
                return Err(Error::Usage { flag: "--task".into(), reason }.into());
            }
            let out = match share {
                Some(s) => {
                    Some(out.unwrap_or_else(|| PathBuf::from("runs").join(&scenario.meta.name)).join(s.dir_name()))
                }
                None => out,
            };
            let opts = RunOptions {
                share,
                out_dir: out,
                seed,
                threads,
                command,
                frames,
                force,
                checkpoint: Some(Duration::try_from_secs_f64(checkpoint).map_err(|_| Error::Usage {
                    flag: "--checkpoint".into(),
                    reason: format!("must be a non-negative number of seconds, not {checkpoint}"),
                })?),
                progress: Some(progress.clone()),
            };
            let stop = progress.clone();
            ctrlc::set_handler(move || {
                if stop.stop.swap(true, Ordering::Relaxed) {
                    std::process::exit(130);
                }
                eprintln!("\ninterrupted: finishing the journal and the outputs (again to quit at once)");
            })
            .context("cannot install the interrupt handler")?;
            let done = AtomicBool::new(false);
            let result = std::thread::scope(|scope| {
                if !quiet {
                    scope.spawn(|| show_progress(&progress, &done, scenario.meta.t_end_s));
                }
                let r = match &resume {
                    Some(dir) => protocell::study::run::resume(dir, &opts),
                    None => run(&scenario, &opts),
                };
                done.store(true, Ordering::Relaxed);
                r
            });
            let s = result.with_context(|| format!("scenario `{}`", scenario.meta.name))?;
            if !quiet {
                print_summary(&scenario.meta.name, &s)?;
            }
        }
        Command::Sweep { sweep, out, task, tasks, threads } => {
            let sw = protocell::study::sweep::Sweep::from_file(&sweep).map_err(Error::from)?;
            let (task, tasks) = slurm_share(task, tasks);
            let tasks = tasks.unwrap_or(1);
            let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&sw.name));
            let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let r = protocell::study::sweep::run_share(&sw, &out, task.unwrap_or(0), tasks, threads)?;
            println!(
                "{}: {} points × {} replicates = {} tasks; this share {}: {} run, {} resumed, {} already complete; output in {}",
                sw.name, sw.points(), sw.replicates, r.total, r.mine, r.ran, r.resumed, r.skipped, out.display()
            );
        }
        Command::Stats { dir, json, parquet, from_generation, resamples, seed } => {
            let options = protocell::study::stats::Options { from_generation, resamples, seed };
            if protocell::study::sweep_stats::is_sweep(&dir) {
                let out = parquet.unwrap_or_else(|| dir.clone());
                let mut tables = protocell::study::sweep_stats::tables(&dir, options)?;
                for (name, df) in &mut tables {
                    protocell::output::table::write_parquet(&out.join(name), df, &[])?;
                }
                if json {
                    return Err(Error::Usage {
                        flag: "--json".into(),
                        reason: "for a sweep, read the Parquet tables it writes".into(),
                    }
                    .into());
                }
                println!(
                    "{}\nwritten to {}: reliability.parquet, survival.parquet, measures.parquet (every figure per point)",
                    tables[0].1,
                    out.display()
                );
            } else {
                let st = protocell::study::stats::compute(&dir, options)?;
                if let Some(out) = parquet {
                    std::fs::create_dir_all(&out)
                        .map_err(|e| Error::Path { path: out.clone(), reason: e.to_string() })?;
                    let frames =
                        st.frames().map_err(|e| Error::Parquet { path: out.clone(), message: e.to_string() })?;
                    for (name, mut df) in frames {
                        protocell::output::table::write_parquet(&out.join(name), &mut df, &[])?;
                    }
                }
                if json {
                    println!("{}", serde_json::to_string_pretty(&st)?);
                } else {
                    print!("{}", st.text());
                }
            }
        }
        Command::Render { dir, cell, out, species } => {
            let out = out.unwrap_or_else(|| dir.join("render").join(format!("cell{cell}.gif")));
            if let Some(parent) = out.parent().filter(|_| out.extension().is_some_and(|e| e == "gif")) {
                std::fs::create_dir_all(parent)
                    .map_err(|e| Error::Path { path: parent.to_owned(), reason: e.to_string() })?;
            }
            let n = protocell::output::render::render(&dir, cell, &out, species.as_deref())?;
            println!("{n} frames of cell {cell} in {}", out.display());
        }
        Command::Check { scenario } if protocell::study::sweep::is_sweep_file(&scenario) => {
            let sw = protocell::study::sweep::Sweep::from_file(&scenario).map_err(Error::from)?;
            let axes: Vec<String> = sw.axes.iter().map(|a| format!("{} = [{}]", a.key, a.values.join(", "))).collect();
            println!("sweep {}: {} points × {} replicates, every point valid", sw.name, sw.points(), sw.replicates);
            for a in axes {
                println!("  {a}");
            }
        }
        Command::Check { scenario } => print_check(&load(&scenario)?),
        Command::Dispersion { scenario, json } => {
            let s = load(&scenario)?;
            let d = analyse(&s.chemistry.kinetics(), &s.chemistry.d_um2_s, s.membrane.initial_radius_um)
                .ok_or_else(|| Error::NoSteadyState { file: s.source.file.clone() })?;
            if json {
                println!("{}", serde_json::to_string_pretty(&d)?);
            } else {
                print_dispersion(&d);
            }
        }
        Command::Merge { dir } => {
            let command = std::env::args().collect::<Vec<_>>().join(" ");
            let m = protocell::study::merge::merge(&dir, command)?;
            println!("{}: {} shares merged, {} cells", dir.display(), m.tasks, m.cells);
        }
        Command::Reproduce { dir, hashes_only, threads, keep } => {
            let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let opts = protocell::study::reproduce::Options { hashes_only, threads, keep };
            let report = protocell::study::reproduce::reproduce(&dir, &opts)?;
            print_reproduction(&dir, &report);
            if !report.identical() {
                return Err(anyhow::anyhow!("{}: the re-run differs", dir.display()));
            }
        }
        Command::Bench { reference: Some(path), reference_size, reference_steps, .. } => {
            let case = bench::reference_case(reference_size.max(2), reference_steps);
            protocell::output::atomic::write_bytes(&path, case.to_string().as_bytes())?;
        }
        Command::Bench { outputs: Some(n), json, .. } => {
            let dir = std::env::temp_dir().join(format!("protocell-bench-outputs-{}", std::process::id()));
            let r = bench::output_throughput(n, &dir);
            let _ = std::fs::remove_dir_all(&dir);
            let r = r?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                let mb = |b: Option<u64>| b.map_or("unknown".to_owned(), |b| format!("{:.0} MB", b as f64 / 1e6));
                println!(
                    "{} cells recorded: outputs written in {:.1} s ({:.0} MB from a {:.0} MB journal); resident memory {} before, {} at the peak",
                    r.recorded,
                    r.write_s,
                    r.output_bytes as f64 / 1e6,
                    r.journal_bytes as f64 / 1e6,
                    mb(r.rss_before_bytes),
                    mb(r.rss_peak_bytes)
                );
            }
        }
        Command::Bench { cycle: true, json, scenario, .. } => {
            let c = bench::cycle_throughput(&bench_scenario(scenario.as_deref())?);
            if json {
                println!(
                    "{}",
                    serde_json::json!({ "cycle_wall_s": c.wall_s, "cycle_model_s": c.model_s, "cycle_stages": c.stages })
                );
            } else {
                print_cycle(c.wall_s, c.model_s, &c.stages);
            }
        }
        Command::Bench { json, scenario, .. } => {
            let r = bench::run_all(&bench_scenario(scenario.as_deref())?)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!(
                    "rd_site_updates_per_s      {:.3e}  (rigid, 64x64 interior sites, one core)",
                    r.rd_site_updates_per_s
                );
                println!(
                    "rd_128_site_updates_per_s  {:.3e}  (rigid, 128x128 interior sites, one core)",
                    r.rd_128_site_updates_per_s
                );
                println!(
                    "step_site_updates_per_s    {:.3e}  (first founder, moving membrane, one core)",
                    r.step_site_updates_per_s
                );
                println!(
                    "rd_cell_site_updates_per_s {:.3e}  (the kernel alone on the same lattices: the step is {:.2} of it)",
                    r.rd_cell_site_updates_per_s,
                    r.step_site_updates_per_s / r.rd_cell_site_updates_per_s
                );
                print_cycle(r.cycle_wall_s, r.cycle_model_s, &r.cycle_stages);
                let (one, two) = (r.population_cycles_per_min_1_thread, r.population_cycles_per_min_2_threads);
                println!("population_cycles_per_min  {one:.0} (1 thread), {two:.0} (2 threads): {:.2}x", two / one);
            }
        }
    }
    Ok(())
}

fn print_cycle(wall_s: f64, model_s: f64, stages: &[StageTime]) {
    println!("cycle_wall_s               {wall_s:.3}  (first founder's first cycle, {model_s:.1} s of model time)");
    for st in stages {
        let share = 100.0 * st.seconds / wall_s;
        println!("  stage {:<20} {:.3} s  {share:4.1}%  ({} runs)", st.stage, st.seconds, st.calls);
    }
}

fn print_check(s: &Scenario) {
    println!("# {}: valid", s.source.file);
    for e in s.entries() {
        println!("{:<42} = {:<48} [{}]  {}", e.key, e.value, e.unit, e.doc);
    }
    let limit = s.dt_limit_s();
    println!(
        "\ntime step: dt = {} s; explicit stability limit {:.6} s (dx²/(4 max(D, h·dx))); margin {:.2}× ({:.0}% of the limit)",
        s.lattice.dt_s,
        limit,
        limit / s.lattice.dt_s,
        100.0 * s.lattice.dt_s / limit
    );
    println!("\nTable I of the paper, converted (docs/model.md §1), against this scenario:");
    use protocell::scenario::table_one::{significant, TABLE_ONE};
    for r in TABLE_ONE {
        let verdict =
            if r.agrees(s) { "Table I".to_owned() } else { format!("departs: {}× Table I", significant(r.ratio(s))) };
        let paper = format!("{} {}", significant(r.paper), r.paper_unit);
        let ours = format!("{} {}", significant(r.converted()), r.unit);
        let value = significant((r.value)(s));
        println!("  {:<5} {paper:<20} = {ours:<22} {:<40} = {value:<10} {verdict}", r.symbol, r.key);
    }
}

fn print_dispersion(d: &protocell::dispersion::Dispersion) {
    let ss = d.steady_state;
    println!(
        "homogeneous steady state (M): R1 = {:.4}, R2 = {:.4}, g1 = {:.4}, g2 = {:.4}, g0 = {:.4}",
        ss.r1, ss.r2, ss.g1, ss.g2, ss.g0
    );
    println!("growth rate of the homogeneous mode: {:.4} s⁻¹", d.homogeneous_rate_per_s);
    match d.band_um {
        Some([a, b]) => println!("unstable band: wavelengths {a:.2} to {b:.2} µm"),
        None => println!("unstable band: none (no Turing instability)"),
    }
    println!("fastest-growing wavelength {:.2} µm at {:.4} s⁻¹", d.fastest_wavelength_um, d.fastest_rate_per_s);
    println!("zero-flux disc of radius {} µm, modes J_n(q r) cos(nθ):", d.disc_radius_um);
    let mut modes = d.disc_modes.clone();
    modes.sort_by(|a, b| b.rate_per_s.total_cmp(&a.rate_per_s));
    for m in modes.iter().take(6) {
        println!(
            "  n = {}, m = {}: q = {:.4} µm⁻¹, wavelength {:.2} µm, rate {:+.4} s⁻¹",
            m.n,
            m.m,
            m.q_per_um,
            std::f64::consts::TAU / m.q_per_um,
            m.rate_per_s
        );
    }
    println!("fastest disc mode: n = {}, m = {}", d.disc_fastest.n, d.disc_fastest.m);
}

fn print_summary(name: &str, s: &protocell::study::run::RunSummary) -> Result<(), Error> {
    let mut fates: std::collections::BTreeMap<&str, usize> = Default::default();
    let cells = s.archive.entries();
    for c in cells {
        *fates.entry(c.fate.name()).or_default() += 1;
    }
    let generations = cells.iter().map(|c| c.generation).max().unwrap_or(0);
    let divisions = cells.iter().filter(|c| c.divided()).count();
    let fates: Vec<String> = fates.iter().map(|(f, n)| format!("{n} {f}")).collect();
    println!(
        "{name}: t = {:.0} s in {:.2} s wall; {} cells over {} generations, {} divisions ({}); output in {}",
        s.t_end_s,
        s.wall_s,
        cells.len(),
        generations + 1,
        divisions,
        fates.join(", "),
        s.out_dir.display()
    );
    let mut first = s.divisions()?;
    first.sort_by(|a, b| a.time_s.total_cmp(&b.time_s).then(a.parent_id.cmp(&b.parent_id)));
    for d in first.iter().take(20) {
        println!(
            "  t = {:7.1} s: cell {} -> {} ({}) + {} ({}), area fraction {:.3}, neck {:.2} µm, mass balance {:.1e}",
            d.time_s,
            d.parent_id,
            d.daughter_a_id,
            d.dominant_a,
            d.daughter_b_id,
            d.dominant_b,
            d.area_fraction_a,
            d.neck_width_um,
            d.mass_balance_rel_error
        );
    }
    if divisions > 20 {
        println!("  ... {} more in divisions.parquet", divisions - 20);
    }
    Ok(())
}

/// A progress bar on a terminal (cells, divisions, model time, ETA); plain lines every 10 s otherwise.
fn show_progress(p: &Progress, done: &AtomicBool, t_end: f64) {
    let load = |a: &std::sync::atomic::AtomicU64| a.load(Ordering::Relaxed);
    let status = || {
        let (started, finished) = (load(&p.started), load(&p.finished));
        format!("{} cells running, {} finished, {} divisions", started - finished, finished, load(&p.divisions))
    };
    let total_ms = (t_end * 1e3) as u64;
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(total_ms);
        let style = indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% of model time  {msg}  ETA {eta}")
            .expect("a valid template");
        bar.set_style(style);
        while !done.load(Ordering::Relaxed) {
            bar.set_position(load(&p.frontier_ms).min(total_ms));
            bar.set_message(status());
            std::thread::sleep(Duration::from_millis(200));
        }
        bar.finish_and_clear();
    } else {
        let mut last = std::time::Instant::now();
        while !done.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(100));
            if last.elapsed() >= Duration::from_secs(10) {
                eprintln!("t = {:.0} / {t_end:.0} s: {}", load(&p.frontier_ms) as f64 / 1e3, status());
                last = std::time::Instant::now();
            }
        }
    }
}

fn print_reproduction(dir: &std::path::Path, report: &protocell::study::reproduce::Report) {
    use protocell::study::reproduce::Verdict;
    let version = env!("CARGO_PKG_VERSION");
    if report.recorded_version != version {
        println!("note: {} was written by version {}, re-run with {version}", dir.display(), report.recorded_version);
    }
    for (name, verdict) in &report.files {
        match verdict {
            Verdict::Identical => println!("{name}: identical"),
            Verdict::Differs(how) => println!("{name}: DIFFERS: {how} (recorded against re-run)"),
            Verdict::OnlyRecorded => println!("{name}: MISSING from the re-run"),
            Verdict::OnlyRerun => println!("{name}: MISSING from {}", dir.display()),
        }
    }
    let same = report.files.iter().filter(|(_, v)| *v == Verdict::Identical).count();
    println!("{same} of {} files identical", report.files.len());
}
