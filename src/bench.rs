//! `protocell bench`: throughput measurements (not tests).

use std::time::Instant;

use serde::Serialize;

use crate::contour::Contour;
use crate::fate::Outcome;
use crate::pipeline::{Physics, Protocell};
use crate::scenario::Scenario;

/// Measured figures; keys follow INTERFACE.md.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Site updates per second of the fused kernel on a rigid lattice of 64×64 interior sites, one core.
    pub rd_site_updates_per_s: f64,
    /// The same on 128×128 interior sites.
    pub rd_128_site_updates_per_s: f64,
    /// Lattice site updates per second of the full step of the default scenario's founder (moving
    /// membrane, remap, division checks), over its first cycle.
    pub step_site_updates_per_s: f64,
    /// Wall time of the founder's first cell cycle in the default scenario, s.
    pub cycle_wall_s: f64,
    /// Simulated length of that cycle, s.
    pub cycle_model_s: f64,
}

/// Site updates per second of the chemistry step on an `n`×`n` block of interior sites (Table I
/// chemistry near its steady state), timed over at least `min_seconds`.
pub fn rd_throughput(n: usize, min_seconds: f64) -> f64 {
    let mut scenario = Scenario::embedded_default();
    scenario.membrane.rigid = true;
    scenario.lattice.margin_um = scenario.lattice.dx_um;
    let physics = Physics::from_scenario(&scenario);
    let h = 0.5 * n as f64 * physics.dx;
    let square = Contour::polygon(&[(-h, -h), (h, -h), (h, h), (-h, h)]);
    let mut cell = Protocell::with_contour(&physics, 1, 0, square);
    // Computed sites: every site off the outer ring.
    let lattice = *cell.lattice();
    let sites = ((lattice.nx - 2) * (lattice.ny - 2)) as f64;
    cell.advance(50);
    let mut steps = 0u64;
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < min_seconds {
        cell.advance(100);
        steps += 100;
    }
    sites * steps as f64 / start.elapsed().as_secs_f64()
}

/// The default founder's first cycle: (wall s, model s, lattice site updates per s).
pub fn cycle_throughput() -> (f64, f64, f64) {
    let scenario = Scenario::embedded_default();
    let physics = Physics::from_scenario(&scenario);
    let mut cell = Protocell::founder(&physics, scenario.meta.seed, 0);
    let (mut updates, mut model) = (0.0, 0.0);
    let start = Instant::now();
    while model < scenario.meta.t_end_s {
        let l = *cell.lattice();
        let stop = cell.advance(12);
        updates += ((l.nx - 2) * (l.ny - 2) * 12) as f64;
        model = cell.state().time_s;
        if matches!(stop, Some(Outcome::Divided(_)) | Some(Outcome::Ended(..))) {
            break;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    (wall, model, updates / wall)
}

pub fn run_all() -> BenchReport {
    let (cycle_wall_s, cycle_model_s, step_site_updates_per_s) = cycle_throughput();
    BenchReport {
        rd_site_updates_per_s: rd_throughput(64, 2.0),
        rd_128_site_updates_per_s: rd_throughput(128, 2.0),
        step_site_updates_per_s,
        cycle_wall_s,
        cycle_model_s,
    }
}
