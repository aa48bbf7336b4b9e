//! How a cell's life ends (MODEL.md §5), as the tables record it.

use serde::{Deserialize, Serialize};

/// The fate of a cell: how a simulated life ended, or why a daughter was recorded at birth only.
/// Written in the tables and JSON by its snake_case name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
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
    /// PriorRun at birth only: past `max_generations`, or the sister of a followed lineage.
    Unfollowed,
    /// PriorRun at birth only: left out by the capped mode's thinning.
    SampledOut,
}

impl Fate {
    /// Every fate, simulated ones first.
    pub const ALL: [Fate; 8] = [
        Fate::Divided,
        Fate::Ruptured,
        Fate::Stalled,
        Fate::Extinct,
        Fate::Quarantined,
        Fate::Alive,
        Fate::Unfollowed,
        Fate::SampledOut,
    ];

    /// The fates of simulated cells.
    pub const SIMULATED: [Fate; 6] =
        [Fate::Divided, Fate::Ruptured, Fate::Stalled, Fate::Extinct, Fate::Quarantined, Fate::Alive];

    pub fn name(self) -> &'static str {
        match self {
            Fate::Divided => "divided",
            Fate::Ruptured => "ruptured",
            Fate::Stalled => "stalled",
            Fate::Extinct => "extinct",
            Fate::Quarantined => "quarantined",
            Fate::Alive => "alive",
            Fate::Unfollowed => "unfollowed",
            Fate::SampledOut => "sampled_out",
        }
    }

    pub fn parse(name: &str) -> Option<Fate> {
        Fate::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Whether the cell was simulated (not recorded at birth only).
    pub fn is_simulated(self) -> bool {
        !matches!(self, Fate::Unfollowed | Fate::SampledOut)
    }

    /// Whether a simulated life ended (alive and recorded-only cells are censored).
    pub fn is_ended(self) -> bool {
        self.is_simulated() && self != Fate::Alive
    }
}

impl std::fmt::Display for Fate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_match_serde() {
        for f in Fate::ALL {
            assert_eq!(Fate::parse(f.name()), Some(f));
            assert_eq!(serde_json::to_value(f).unwrap(), f.name());
        }
        assert_eq!(Fate::parse("sampled out"), None);
        let ended: Vec<Fate> = Fate::ALL.into_iter().filter(|f| f.is_ended()).collect();
        assert_eq!(ended, [Fate::Divided, Fate::Ruptured, Fate::Stalled, Fate::Extinct, Fate::Quarantined]);
        assert_eq!(Fate::SIMULATED.to_vec(), Fate::ALL.into_iter().filter(|f| f.is_simulated()).collect::<Vec<_>>());
    }
}
