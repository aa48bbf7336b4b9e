//! What a scenario's whole run costs, before it runs: a pilot of a few of its founders on one
//! thread, scaled by the founder count (founders' trees are independent).

use serde::Serialize;

use crate::cell::fate::Fate;
use crate::error::Error;
use crate::scenario::Scenario;
use crate::study::run::{run, RunOptions};

/// Founders of the pilot unless asked otherwise.
pub const PILOT_FOUNDERS: u32 = 2;

/// A pilot's measurements and the whole run's estimate.
#[derive(Debug, Clone, Serialize)]
pub struct RunCost {
    /// Founders of the pilot and of the scenario.
    pub pilot_founders: u32,
    pub founders: u32,
    /// Wall time of the pilot on one thread, outputs included: its CPU time, s.
    pub pilot_cpu_s: f64,
    /// The pilot's ended cycles (lives that divided or failed), divisions and failures.
    pub ended_cycles: usize,
    pub divisions: usize,
    pub failures: usize,
    /// Ended cycles per CPU minute.
    pub ended_cycles_per_cpu_min: f64,
    /// The share of the pilot's lattice work (Σ area over each life's samples, ∝ ∫ sites dt) that
    /// went to lives that ended without dividing: a stalled cell grows until the stall age.
    pub failed_work_share: f64,
    /// The whole run's CPU time, s: the pilot's × founders / pilot founders.
    pub run_cpu_s: f64,
    /// The threads of the wall-time estimate, and that estimate, s: CPU time / threads, a lower
    /// bound (a tree's first generations hold fewer cells than threads).
    pub threads: usize,
    pub run_wall_s: f64,
}

/// Runs `pilot_founders` of `scenario`'s founders (all, if it has fewer) on one thread in a
/// temporary directory; a capped population's cap is scaled by the same factor.
pub fn run_cost(
    scenario: &Scenario,
    pilot_founders: u32,
    threads: usize,
) -> Result<RunCost, Error> {
    let founders = scenario.population.founders;
    let k = pilot_founders.clamp(1, founders);
    let mut pilot = scenario.clone();
    let scale = f64::from(k) / f64::from(founders);
    pilot.population.founders = k;
    pilot.population.max_cells =
        ((f64::from(scenario.population.max_cells) * scale).round() as u32).max(1);
    let dir = std::env::temp_dir().join(format!("protocell-cost-{}", std::process::id()));
    let opts =
        RunOptions { out_dir: Some(dir.clone()), threads: 1, force: true, ..Default::default() };
    let r = run(&pilot, &opts);
    let summary = r.and_then(|r| {
        let (mut work, mut failed_work) = (0.0, 0.0);
        for (k, e) in r.archive.entries().iter().enumerate() {
            if !e.fate.is_simulated() {
                continue;
            }
            let area: f64 = r.archive.life(k)?.samples.iter().map(|s| s.sample.area_um2).sum();
            work += area;
            if e.fate.is_ended() && e.fate != Fate::Divided {
                failed_work += area;
            }
        }
        let count = |f: fn(Fate) -> bool| r.archive.entries().iter().filter(|e| f(e.fate)).count();
        Ok((r.wall_s, count(Fate::is_ended), count(|f| f == Fate::Divided), work, failed_work))
    });
    let _ = std::fs::remove_dir_all(&dir);
    let (cpu, ended, divisions, work, failed_work) = summary?;
    let run_cpu_s = cpu / scale;
    Ok(RunCost {
        pilot_founders: k,
        founders,
        pilot_cpu_s: cpu,
        ended_cycles: ended,
        divisions,
        failures: ended - divisions,
        ended_cycles_per_cpu_min: ended as f64 / (cpu / 60.0),
        failed_work_share: if work > 0.0 { failed_work / work } else { 0.0 },
        run_cpu_s,
        threads,
        run_wall_s: run_cpu_s / threads.max(1) as f64,
    })
}
