//! How a cell's life ends (MODEL.md §5), and the division event that hands over its daughters.

use serde::Serialize;

use crate::pipeline::Protocell;
use crate::species::PerSpecies;

/// The fate of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Fate {
    Divided,
    /// The contour crossed itself away from a neck, or the length outgrew what the area can hold.
    Ruptured,
    /// No division within the stall age.
    Stalled,
    /// g1 and g2 both vanished.
    Extinct,
    /// A non-finite or negative value appeared.
    Quarantined,
    /// Still running when the run ended.
    Alive,
}

impl Fate {
    pub fn name(self) -> &'static str {
        match self {
            Fate::Divided => "divided",
            Fate::Ruptured => "ruptured",
            Fate::Stalled => "stalled",
            Fate::Extinct => "extinct",
            Fate::Quarantined => "quarantined",
            Fate::Alive => "alive",
        }
    }
}

/// A division: the cut and the two daughters, ready to be scheduled as independent cells.
#[derive(Debug, Clone)]
pub struct Division {
    pub parent_id: u64,
    pub parent_generation: u32,
    pub time_s: f64,
    pub neck_width_um: f64,
    /// Angle of the line from daughter a's centroid to daughter b's, rad.
    pub axis_angle_rad: f64,
    /// Parent amounts just before the cut, M·µm².
    pub parent_totals: PerSpecies<f64>,
    /// Largest relative difference over species between the parent's amount and the daughters' sum.
    pub mass_balance_rel_error: f64,
    pub daughters: [Protocell; 2],
}

/// What ended a stretch of simulation.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// The time limit was reached.
    Running,
    Divided(Box<Division>),
    /// A terminal fate other than division, with a reason.
    Ended(Fate, String),
}
