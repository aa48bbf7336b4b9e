//! How a cell's life ends (docs/model.md §5): the fate the tables record, and the typed ending of
//! a failed life with the numbers that explain it.

use serde::{Deserialize, Serialize};

use crate::physics::species::Species;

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
    pub const SIMULATED: [Fate; 6] = [
        Fate::Divided,
        Fate::Ruptured,
        Fate::Stalled,
        Fate::Extinct,
        Fate::Quarantined,
        Fate::Alive,
    ];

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

/// How a simulated life ended without dividing, with the numbers that explain it. The fate it
/// implies is [`Ending::fate`]; its stable text, the `fate_detail` column of cells.parquet and the
/// `why` of its `/events` message, is its [`Display`](std::fmt::Display) form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Ending {
    /// A value of `species` that is not finite, or negative beyond round-off, at the site centred
    /// at `at_um`, found at chemistry step `step` (time `time_s`). `dt_e` is dt times the membrane
    /// exchange rate of that species there, and `dt_e_max` its largest value on the membrane: the
    /// explicit membrane term keeps concentrations non-negative only while dt·E < 1.
    Unphysical {
        species: Species,
        value_m: f64,
        at_um: (f64, f64),
        step: u64,
        time_s: f64,
        dt_e: f64,
        dt_e_max: f64,
    },
    /// The contour's length outgrew what its area can hold: 4πA/L² fell below 0.05.
    Overstretched { length_um: f64, area_um2: f64, isoperimetric_ratio: f64 },
    /// The contour crossed itself between points `first` and `second`, near `at_um` (their
    /// midpoint); `arc_fraction` is the shorter distance between them along the contour over its
    /// length: near 0 a local fold, above 1/4 two sides of the cell pressed through each other.
    SelfIntersection { first: usize, second: usize, at_um: (f64, f64), arc_fraction: f64 },
    /// The lattice the contour needs (`sites`) exceeds `lattice.max_sites`, at `time_s`.
    LatticeLimit { sites: usize, time_s: f64 },
    /// No division after `age_s` (the stall age).
    NoDivision { age_s: f64 },
    /// g1 + g2 fell to `amount_m_um2`, below the extinction threshold.
    Extinct { amount_m_um2: f64 },
}

impl Ending {
    /// The fate this ending gives the cell.
    pub fn fate(&self) -> Fate {
        match self {
            Ending::Unphysical { .. } => Fate::Quarantined,
            Ending::Overstretched { .. } | Ending::SelfIntersection { .. } => Fate::Ruptured,
            Ending::LatticeLimit { .. } | Ending::NoDivision { .. } => Fate::Stalled,
            Ending::Extinct { .. } => Fate::Extinct,
        }
    }
}

impl std::fmt::Display for Ending {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Ending::Unphysical { species, value_m, at_um: (x, y), step, time_s, dt_e, dt_e_max } => write!(
                f,
                "{} = {value_m:e} M at ({x:.2}, {y:.2}) µm, step {step}, t = {time_s:.4} s; dt·E = {dt_e:.3} there, at most {dt_e_max:.3} on the membrane",
                species.name()
            ),
            Ending::Overstretched { length_um: l, area_um2: a, isoperimetric_ratio: r } => {
                write!(f, "length {l:.2} µm outgrew area {a:.2} µm² (4πA/L² = {r:.3})")
            }
            Ending::SelfIntersection { first, second, .. } => {
                write!(f, "contour crosses itself between points {first} and {second}")
            }
            Ending::LatticeLimit { sites, time_s } => {
                write!(f, "outgrew lattice.max_sites: {sites} sites needed at t = {time_s:.1} s")
            }
            Ending::NoDivision { age_s } => write!(f, "no division after {age_s:.0} s"),
            Ending::Extinct { amount_m_um2 } => write!(f, "g1 + g2 = {amount_m_um2:.3e} M·µm²"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stable text of each ending, as cells.parquet records it.
    #[test]
    fn endings_name_their_fate_and_numbers() {
        let cases = [
            (Ending::NoDivision { age_s: 1500.4 }, Fate::Stalled, "no division after 1500 s"),
            (Ending::Extinct { amount_m_um2: 1.5e-4 }, Fate::Extinct, "g1 + g2 = 1.500e-4 M·µm²"),
            (
                Ending::SelfIntersection {
                    first: 3,
                    second: 17,
                    at_um: (0.5, 1.0),
                    arc_fraction: 0.1,
                },
                Fate::Ruptured,
                "contour crosses itself between points 3 and 17",
            ),
            (
                Ending::LatticeLimit { sites: 4_000_100, time_s: 812.25 },
                Fate::Stalled,
                "outgrew lattice.max_sites: 4000100 sites needed at t = 812.2 s",
            ),
            (
                Ending::Overstretched {
                    length_um: 40.0,
                    area_um2: 5.0,
                    isoperimetric_ratio: 0.0393,
                },
                Fate::Ruptured,
                "length 40.00 µm outgrew area 5.00 µm² (4πA/L² = 0.039)",
            ),
        ];
        for (ending, fate, text) in cases {
            assert_eq!((ending.fate(), ending.to_string().as_str()), (fate, text));
        }
        let nan = Ending::Unphysical {
            species: Species::G2,
            value_m: f64::NAN,
            at_um: (1.0, -0.5),
            step: 60,
            time_s: 0.498,
            dt_e: 0.5,
            dt_e_max: 1.25,
        };
        assert_eq!(nan.fate(), Fate::Quarantined);
        assert_eq!(nan.to_string(), "g2 = NaN M at (1.00, -0.50) µm, step 60, t = 0.4980 s; dt·E = 0.500 there, at most 1.250 on the membrane");
    }

    #[test]
    fn names_parse_back_and_match_serde() {
        for f in Fate::ALL {
            assert_eq!(Fate::parse(f.name()), Some(f));
            assert_eq!(serde_json::to_value(f).unwrap(), f.name());
        }
        assert_eq!(Fate::parse("sampled out"), None);
        let ended: Vec<Fate> = Fate::ALL.into_iter().filter(|f| f.is_ended()).collect();
        assert_eq!(
            ended,
            [Fate::Divided, Fate::Ruptured, Fate::Stalled, Fate::Extinct, Fate::Quarantined]
        );
        assert_eq!(
            Fate::SIMULATED.to_vec(),
            Fate::ALL.into_iter().filter(|f| f.is_simulated()).collect::<Vec<_>>()
        );
    }
}
