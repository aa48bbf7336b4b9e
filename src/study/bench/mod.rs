//! `protocell bench`: throughput measurements (not tests).

use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use crate::cell::pipeline::EndOfLife;
use crate::cell::pipeline::{Physics, Protocell};
use crate::cell::stages::{StageClock, StageTime};
use crate::physics::contour::Contour;
use crate::physics::kernel;
use crate::population::identity::Identity;
use crate::scenario::Scenario;
use crate::study::run::{run, RunOptions};

mod cost;
mod writing;
pub use cost::{run_cost, RunCost, PILOT_FOUNDERS};
pub use writing::{output_throughput, OutputBench};

/// Measured figures, as `protocell bench` prints them (docs/performance.md).
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Site updates per second of the fused kernel on a rigid lattice of 64×64 interior sites, one
    /// core.
    pub rd_site_updates_per_s: f64,
    /// The same on 128×128 interior sites.
    pub rd_128_site_updates_per_s: f64,
    /// Lattice site updates per second of the full step of the benchmarked scenario's first founder
    /// (the default's unless `--scenario`; moving membrane, remap, division checks), over its first
    /// cycle.
    pub step_site_updates_per_s: f64,
    /// The kernel alone on the same lattices (copies of the founder's along its first cycle): the
    /// full step's overhead is the ratio of the two.
    pub rd_cell_site_updates_per_s: f64,
    /// Wall time of that founder's first cell cycle, s.
    pub cycle_wall_s: f64,
    /// Simulated length of that cycle, s.
    pub cycle_model_s: f64,
    /// Wall time of each stage of the step over that cycle ([`crate::cell::stages`]).
    pub cycle_stages: Vec<StageTime>,
    /// Cell cycles (divisions) per wall minute of a tree of the benchmarked scenario's cell, 4
    /// founders over 3 generations, outputs included, with 1 thread and with 2.
    pub population_cycles_per_min_1_thread: f64,
    pub population_cycles_per_min_2_threads: f64,
    /// The benchmarked scenario's whole run, estimated from a pilot ([`run_cost`]).
    pub run_cost: RunCost,
}

/// A rigid square of `n`×`n` interior sites with Table I chemistry near its steady state (1%
/// noise), its membrane open to the default bath: the benchmark lattice.
fn square_cell(n: usize) -> (Arc<Physics>, Protocell) {
    let mut scenario = Scenario::embedded_default();
    scenario.membrane.rigid = true;
    scenario.lattice.margin_um = scenario.lattice.dx_um;
    let physics = Arc::new(Physics::from_scenario(&scenario));
    let h = 0.5 * n as f64 * physics.dx;
    let square = Contour::polygon(&[(-h, -h), (h, -h), (h, h), (-h, h)]);
    let cell = Protocell::with_contour(&physics, 1, Identity::founder(0), square);
    (physics, cell)
}

/// The kernel's input and its result after `steps` steps on the `n`×`n` benchmark lattice, for an
/// independent implementation to reproduce (benchmarks/rd_compare.py).
pub fn reference_case(n: usize, steps: u64) -> serde_json::Value {
    let (physics, mut cell) = square_cell(n);
    let (l, m, k) = (*cell.lattice(), cell.masks().clone(), physics.coefficients);
    let initial = cell.fields().c.clone();
    cell.advance(steps);
    let kin = &k.kinetics;
    serde_json::json!({
        "nx": l.nx, "ny": l.ny, "dt": physics.dt, "steps": steps,
        "diffusion": k.diffusion, "permeation": k.permeation, "bath": k.bath,
        "kinetics": { "k1": kin.k1, "k2": kin.k2, "k3": kin.k3, "rho1": kin.rho1, "rho2": kin.rho2,
                      "rho3": kin.rho3, "s1": kin.s1, "s2": kin.s2 },
        "inside": m.inside, "east": m.east, "north": m.north, "membrane": m.membrane,
        "initial": initial, "final": cell.fields().c,
    })
}

/// Site updates per second of the fused kernel ([`kernel::step`]) alone on an `n`×`n` block of
/// interior sites (Table I chemistry near its steady state): the median of five timings of at
/// least `min_seconds` / 5 each, on this thread.
pub fn rd_throughput(n: usize, min_seconds: f64) -> f64 {
    let (physics, cell) = square_cell(n);
    let (lattice, masks, k, dt) = (cell.lattice(), cell.masks(), &physics.coefficients, physics.dt);
    let ex = cell.exchange();
    let (mut cur, mut next) = (cell.fields().clone(), cell.fields().clone());
    // Computed sites: every site off the outer ring.
    let sites = ((lattice.nx - 2) * (lattice.ny - 2)) as f64;
    let mut run = |steps: u64| {
        for _ in 0..steps {
            kernel::step(lattice, masks, ex, k, dt, &cur, &mut next);
            std::mem::swap(&mut cur, &mut next);
        }
    };
    run(50);
    let mut rates: Vec<f64> = (0..5)
        .map(|_| {
            let (mut steps, start) = (0u64, Instant::now());
            while start.elapsed().as_secs_f64() < min_seconds / 5.0 {
                run(100);
                steps += 100;
            }
            sites * steps as f64 / start.elapsed().as_secs_f64()
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    rates[2]
}

/// A founder's first cycle, timed.
#[derive(Debug, Clone, Serialize)]
pub struct CycleBench {
    /// Wall time of the full steps, s.
    pub wall_s: f64,
    /// Simulated time, s.
    pub model_s: f64,
    /// Lattice site updates per second of the full steps.
    pub step_site_updates_per_s: f64,
    /// The same updates by the kernel alone, on copies of the cell's lattice, masks and fields
    /// taken along the way (the kernel's share of the full step is the ratio of the two).
    pub rd_site_updates_per_s: f64,
    /// Wall time of each stage of the full steps.
    pub stages: Vec<StageTime>,
}

/// The first cycle of `scenario`'s first founder, run in blocks of one membrane step's chemistry
/// steps, its stages timed; before each block the kernel alone repeats the block's steps on a copy,
/// timed apart.
pub fn cycle_throughput(scenario: &Scenario) -> CycleBench {
    let physics = Arc::new(Physics::from_scenario(scenario));
    let mut cell = Protocell::founder(&physics, scenario.meta.seed, 0);
    cell.enable_stage_clock();
    let block = physics.moving.map_or(12, |m| m.steps_per_update);
    let (mut updates, mut model, mut wall, mut rd_wall) = (0.0, 0.0, 0.0, 0.0);
    while model < scenario.meta.t_end_s {
        let l = *cell.lattice();
        let (masks, ex, mut cur) =
            (cell.masks().clone(), cell.exchange().clone(), cell.fields().clone());
        let mut next = cur.clone();
        let start = Instant::now();
        for _ in 0..block {
            kernel::step(&l, &masks, &ex, &physics.coefficients, physics.dt, &cur, &mut next);
            std::mem::swap(&mut cur, &mut next);
        }
        rd_wall += start.elapsed().as_secs_f64();
        let start = Instant::now();
        let stop = cell.advance(block);
        wall += start.elapsed().as_secs_f64();
        updates += ((l.nx - 2) * (l.ny - 2)) as f64 * block as f64;
        model = cell.state().time_s;
        if matches!(stop, Some(EndOfLife::Divided(_)) | Some(EndOfLife::Ended(..))) {
            break;
        }
    }
    CycleBench {
        wall_s: wall,
        model_s: model,
        step_site_updates_per_s: updates / wall,
        rd_site_updates_per_s: updates / rd_wall,
        stages: cell.stage_clock().map(StageClock::times).unwrap_or_default(),
    }
}

/// Divisions per wall minute of a tree of `scenario`'s cell (4 founders, 3 generations, 1200 s) on
/// `threads` threads, written to a temporary directory of its own.
pub fn population_throughput(scenario: &Scenario, threads: usize) -> Result<f64, crate::Error> {
    let mut scenario = scenario.clone();
    scenario.population.founders = 4;
    scenario.population.max_generations = 3;
    scenario.meta.t_end_s = 1200.0;
    static RUNS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir =
        std::env::temp_dir().join(format!("protocell-bench-{}-{threads}-{n}", std::process::id()));
    let opts =
        RunOptions { out_dir: Some(dir.clone()), threads, force: true, ..Default::default() };
    let r = run(&scenario, &opts);
    let _ = std::fs::remove_dir_all(&dir);
    let r = r?;
    let divisions = r.archive.entries().iter().filter(|e| e.divided()).count();
    Ok(divisions as f64 / (r.wall_s / 60.0))
}

/// Every measurement; the cycle, the population and the run cost (its wall time on `threads`) are
/// `scenario`'s, the kernel's lattices the default's.
pub fn run_all(scenario: &Scenario, threads: usize) -> Result<BenchReport, crate::Error> {
    let cycle = cycle_throughput(scenario);
    Ok(BenchReport {
        rd_site_updates_per_s: rd_throughput(64, 2.0),
        rd_128_site_updates_per_s: rd_throughput(128, 2.0),
        step_site_updates_per_s: cycle.step_site_updates_per_s,
        rd_cell_site_updates_per_s: cycle.rd_site_updates_per_s,
        cycle_wall_s: cycle.wall_s,
        cycle_model_s: cycle.model_s,
        cycle_stages: cycle.stages,
        population_cycles_per_min_1_thread: population_throughput(scenario, 1)?,
        population_cycles_per_min_2_threads: population_throughput(scenario, 2)?,
        run_cost: run_cost(scenario, PILOT_FOUNDERS, threads)?,
    })
}
