//! The named stages of a protocell's step ([`crate::cell::pipeline`]) and a wall-time counter per
//! stage, which `protocell bench` reports.

use std::time::Duration;

use serde::Serialize;

/// The stages of one step, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The amounts each process moves this step (only when auditing the mass budget).
    Budget,
    /// Reactions, diffusion and membrane transport: the fused kernel.
    Chemistry,
    /// Chemical Langevin kicks.
    Noise,
    /// Every field finite and non-negative, before the membrane moves.
    Health,
    /// Osmotic pressure at the contour points.
    Osmosis,
    /// The contour moved under pressure, tension, bending and growth.
    Motion,
    /// Rupture: the moved contour crossing itself or outgrowing its area.
    Shape,
    /// The lattice re-fitted when needed and the sites re-classified, amounts conserved.
    Remap,
    /// The membrane sites' coefficients after the move (water flux).
    Exchange,
    /// The search for a neck narrow enough to divide at.
    Neck,
    /// The cut and the two daughters.
    Division,
    /// Extinction (the morphogens' total) and stall by age.
    Survival,
}

impl Stage {
    pub const ALL: [Stage; 12] = [
        Stage::Budget,
        Stage::Chemistry,
        Stage::Noise,
        Stage::Health,
        Stage::Osmosis,
        Stage::Motion,
        Stage::Shape,
        Stage::Remap,
        Stage::Exchange,
        Stage::Neck,
        Stage::Division,
        Stage::Survival,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Budget => "budget",
            Stage::Chemistry => "chemistry",
            Stage::Noise => "noise",
            Stage::Health => "health",
            Stage::Osmosis => "osmosis",
            Stage::Motion => "motion",
            Stage::Shape => "shape",
            Stage::Remap => "remap",
            Stage::Exchange => "exchange",
            Stage::Neck => "neck",
            Stage::Division => "division",
            Stage::Survival => "survival",
        }
    }
}

/// Wall time and number of runs of each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageClock {
    seconds: [f64; Stage::ALL.len()],
    calls: [u64; Stage::ALL.len()],
}

/// One stage's total in a [`StageClock`].
#[derive(Debug, Clone, Serialize)]
pub struct StageTime {
    pub stage: &'static str,
    pub seconds: f64,
    pub calls: u64,
}

impl StageClock {
    pub fn add(&mut self, stage: Stage, elapsed: Duration) {
        self.seconds[stage as usize] += elapsed.as_secs_f64();
        self.calls[stage as usize] += 1;
    }

    pub fn seconds(&self, stage: Stage) -> f64 {
        self.seconds[stage as usize]
    }

    pub fn calls(&self, stage: Stage) -> u64 {
        self.calls[stage as usize]
    }

    /// Every stage that ran, in pipeline order.
    pub fn times(&self) -> Vec<StageTime> {
        Stage::ALL
            .iter()
            .filter(|&&s| self.calls(s) > 0)
            .map(|&s| StageTime { stage: s.name(), seconds: self.seconds(s), calls: self.calls(s) })
            .collect()
    }
}
