//! What a scenario's whole run costs, before it runs: a pilot of a few of its founders on one
//! thread, scaled by the founder count (founders' trees are independent).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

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
    /// CPU time of the pilot, outputs included (user and system time of every thread of this
    /// process; its wall time where the platform does not say), s.
    pub pilot_cpu_s: f64,
    /// The pilot's ended cycles (lives that divided or failed), divisions and failures.
    pub ended_cycles: usize,
    pub divisions: usize,
    pub failures: usize,
    /// Ended cycles per CPU minute.
    pub ended_cycles_per_cpu_min: f64,
    /// The share of the pilot's lattice work (Σ area over each life's samples, roughly ∝ ∫ sites
    /// dt) that went to lives that ended without dividing: a stalled cell grows until the stall
    /// age.
    pub failed_work_share: f64,
    /// The whole run's CPU time, s: the pilot's × founders / pilot founders.
    pub run_cpu_s: f64,
    /// The threads of the wall-time estimate, and that estimate, s: CPU time / threads, a lower
    /// bound (a tree's first generations hold fewer cells than threads).
    pub threads: usize,
    pub run_wall_s: f64,
}

/// Runs `pilot_founders` of `scenario`'s founders (all, if it has fewer) on one thread, without
/// frames, in a temporary directory of its own; a capped population's cap is scaled by the same
/// factor.
pub fn run_cost(
    scenario: &Scenario,
    pilot_founders: u32,
    threads: usize,
) -> Result<RunCost, Error> {
    static PILOTS: AtomicU64 = AtomicU64::new(0);
    let founders = scenario.population.founders;
    let pilot_size = pilot_founders.clamp(1, founders);
    let scale = f64::from(pilot_size) / f64::from(founders);
    let mut pilot = scenario.clone();
    pilot.population.founders = pilot_size;
    pilot.population.max_cells =
        ((f64::from(scenario.population.max_cells) * scale).round() as u32).max(1);
    let n = PILOTS.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("protocell-cost-{}-{n}", std::process::id()));
    let opts = RunOptions {
        out_dir: Some(dir.clone()),
        threads: 1,
        frames: Some(false),
        force: true,
        ..Default::default()
    };
    let (wall, cpu) = (Instant::now(), process_cpu_s());
    let r = run(&pilot, &opts);
    let cpu_s = match (cpu, process_cpu_s()) {
        (Some(a), Some(b)) => b - a,
        _ => wall.elapsed().as_secs_f64(),
    };
    let summary = r.and_then(|r| {
        let (mut work, mut failed_work) = (0.0, 0.0);
        for (k, e) in r.archive.entries().iter().enumerate().filter(|(_, e)| e.fate.is_simulated())
        {
            let area: f64 = r.archive.life(k)?.samples.iter().map(|s| s.sample.area_um2).sum();
            work += area;
            if e.fate.is_ended() && e.fate != Fate::Divided {
                failed_work += area;
            }
        }
        let count = |f: fn(Fate) -> bool| r.archive.entries().iter().filter(|e| f(e.fate)).count();
        Ok((count(Fate::is_ended), count(|f| f == Fate::Divided), work, failed_work))
    });
    let _ = std::fs::remove_dir_all(&dir);
    let (ended, divisions, work, failed_work) = summary?;
    let run_cpu_s = cpu_s / scale;
    Ok(RunCost {
        pilot_founders: pilot_size,
        founders,
        pilot_cpu_s: cpu_s,
        ended_cycles: ended,
        divisions,
        failures: ended - divisions,
        ended_cycles_per_cpu_min: ended as f64 / (cpu_s / 60.0),
        failed_work_share: if work > 0.0 { failed_work / work } else { 0.0 },
        run_cpu_s,
        threads,
        run_wall_s: run_cpu_s / threads.max(1) as f64,
    })
}

/// User and system time of this process so far, s.
#[cfg(unix)]
fn process_cpu_s() -> Option<f64> {
    // SAFETY: `rusage` is a C struct of integers, for which all-zero bytes are a valid value.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `usage` is a valid out-parameter.
    let ok = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } == 0;
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    ok.then(|| seconds(usage.ru_utime) + seconds(usage.ru_stime))
}

#[cfg(not(unix))]
fn process_cpu_s() -> Option<f64> {
    None
}
