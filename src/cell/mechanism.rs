//! Why a failed cycle failed (docs/failures.md): one of a fixed set of mechanisms, decided from
//! the typed ending of the life and the signs its samples leave, never from text.

use serde::{Deserialize, Serialize};

use crate::cell::fate::Ending;
use crate::cell::pipeline::Sample;

/// Polarization (distance between the g1 and g2 centroids over the radius of a disc of the cell's
/// area) at or above which a cell counts as polarized: a polar cell about to divide is near 1.5,
/// a round unpatterned one near 0.
pub const POLARIZED: f64 = 0.5;

/// A daughter whose share of the two daughters' area is below this, or above one minus it, came
/// from an asymmetric division (its sister had at least twice, or at most half, its area).
pub const ASYMMETRIC_SHARE: f64 = 1.0 / 3.0;

/// What went wrong in a failed cycle. Written in cells.parquet by its snake_case name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mechanism {
    /// Stalled without its polarization ever reaching [`POLARIZED`] after birth.
    NeverPolarized,
    /// Polarized, but no neck closed before the stall age (or the lattice limit).
    NeckNeverClosed,
    /// The contour crossed itself (where: the `rupture_*` columns) or outgrew its area.
    Rupture,
    /// Stalled or went extinct after a birth share outside [1/3, 2/3]
    /// ([`ASYMMETRIC_SHARE`]): the division, not the daughter's own cycle, set it up to fail.
    AsymmetricDivision,
    /// g1 + g2 fell below the extinction threshold.
    Extinction,
    /// A concentration became NaN or infinite.
    NonFinite,
    /// A concentration became negative beyond round-off.
    NegativeValue,
}

impl Mechanism {
    pub const ALL: [Mechanism; 7] = [
        Mechanism::NeverPolarized,
        Mechanism::NeckNeverClosed,
        Mechanism::Rupture,
        Mechanism::AsymmetricDivision,
        Mechanism::Extinction,
        Mechanism::NonFinite,
        Mechanism::NegativeValue,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Mechanism::NeverPolarized => "never_polarized",
            Mechanism::NeckNeverClosed => "neck_never_closed",
            Mechanism::Rupture => "rupture",
            Mechanism::AsymmetricDivision => "asymmetric_division",
            Mechanism::Extinction => "extinction",
            Mechanism::NonFinite => "non_finite",
            Mechanism::NegativeValue => "negative_value",
        }
    }

    pub fn parse(name: &str) -> Option<Mechanism> {
        Mechanism::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The mechanism of a life that ended with `ending` and left `signs`.
    pub fn of(ending: &Ending, signs: &Signs) -> Mechanism {
        match *ending {
            Ending::Unphysical { value_m, .. } if !value_m.is_finite() => Mechanism::NonFinite,
            Ending::Unphysical { .. } => Mechanism::NegativeValue,
            Ending::Overstretched { .. } | Ending::SelfIntersection { .. } => Mechanism::Rupture,
            _ if signs.asymmetric_birth() => Mechanism::AsymmetricDivision,
            Ending::Extinct { .. } => Mechanism::Extinction,
            Ending::NoDivision { .. } | Ending::LatticeLimit { .. } => {
                if signs.polarization_max.is_some_and(|p| p >= POLARIZED) {
                    Mechanism::NeckNeverClosed
                } else {
                    Mechanism::NeverPolarized
                }
            }
        }
    }
}

impl std::fmt::Display for Mechanism {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a life's samples and birth say about how it went, for [`Mechanism::of`] and the columns
/// of cells.parquet.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Signs {
    /// Largest polarization over the samples after birth (the birth sample shows the mother's
    /// pattern); None when the life ended before its next sample.
    pub polarization_max: Option<f64>,
    /// Narrowest waist over the samples after birth, µm.
    pub waist_min_um: Option<f64>,
    /// The cell's share of the two daughters' area at its birth; None for a founder.
    pub birth_area_fraction: Option<f64>,
}

impl Signs {
    /// The signs of a life whose samples, birth first, are `samples`.
    pub fn of<'a>(
        samples: impl IntoIterator<Item = &'a Sample>,
        birth_area_fraction: Option<f64>,
    ) -> Signs {
        let after_birth: Vec<&Sample> = samples.into_iter().skip(1).collect();
        let largest = |f: fn(&Sample) -> f64| after_birth.iter().map(|s| f(s)).reduce(f64::max);
        let smallest = |f: fn(&Sample) -> f64| after_birth.iter().map(|s| f(s)).reduce(f64::min);
        Signs {
            polarization_max: largest(|s| s.polarization),
            waist_min_um: smallest(|s| s.waist_um),
            birth_area_fraction,
        }
    }

    fn asymmetric_birth(&self) -> bool {
        self.birth_area_fraction.is_some_and(|f| f.min(1.0 - f) < ASYMMETRIC_SHARE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::species::Species;

    fn signs(polarization: Option<f64>, share: Option<f64>) -> Signs {
        Signs {
            polarization_max: polarization,
            waist_min_um: Some(2.0),
            birth_area_fraction: share,
        }
    }

    /// Each ending with the signs that decide it, and the mechanism it must give.
    #[test]
    fn each_ending_and_sign_gives_its_mechanism() {
        let stall = Ending::NoDivision { age_s: 1500.0 };
        let limit = Ending::LatticeLimit { sites: 10, time_s: 1.0 };
        let extinct = Ending::Extinct { amount_m_um2: 1e-4 };
        let bad = |value_m| Ending::Unphysical {
            species: Species::G1,
            value_m,
            at_um: (0.0, 0.0),
            step: 1,
            time_s: 0.01,
            dt_e: 0.0,
            dt_e_max: 0.0,
        };
        let crossed =
            Ending::SelfIntersection { first: 1, second: 9, at_um: (0.0, 0.0), arc_fraction: 0.05 };
        let stretched =
            Ending::Overstretched { length_um: 40.0, area_um2: 5.0, isoperimetric_ratio: 0.04 };
        let even = Some(0.48);
        let cases = [
            (&stall, signs(Some(0.2), even), Mechanism::NeverPolarized),
            (&stall, signs(None, None), Mechanism::NeverPolarized),
            (&stall, signs(Some(1.1), even), Mechanism::NeckNeverClosed),
            (&stall, signs(Some(POLARIZED), None), Mechanism::NeckNeverClosed),
            (&limit, signs(Some(1.1), even), Mechanism::NeckNeverClosed),
            (&stall, signs(Some(1.1), Some(0.8)), Mechanism::AsymmetricDivision),
            (&extinct, signs(Some(0.0), Some(0.1)), Mechanism::AsymmetricDivision),
            (&extinct, signs(Some(0.0), even), Mechanism::Extinction),
            (&extinct, signs(None, None), Mechanism::Extinction),
            (&crossed, signs(Some(1.0), Some(0.1)), Mechanism::Rupture),
            (&stretched, signs(Some(1.0), even), Mechanism::Rupture),
            (&bad(f64::NAN), signs(None, Some(0.1)), Mechanism::NonFinite),
            (&bad(f64::INFINITY), signs(None, None), Mechanism::NonFinite),
            (&bad(-0.5), signs(None, None), Mechanism::NegativeValue),
        ];
        for (ending, signs, expected) in cases {
            assert_eq!(Mechanism::of(ending, &signs), expected, "{ending:?} with {signs:?}");
        }
    }

    /// The birth sample shows the mother's pattern and is left out; the others give the extremes.
    #[test]
    fn signs_leave_out_the_birth_sample() {
        let sample = |polarization, waist_um| Sample {
            time_s: 0.0,
            length_um: 10.0,
            length_target_um: 10.0,
            area_um2: 8.0,
            totals: Default::default(),
            polarization,
            waist_um,
            pressure_min_pa: 0.0,
            pressure_max_pa: 0.0,
        };
        let life = [sample(1.2, 0.5), sample(0.3, 2.5), sample(0.1, 2.0), sample(0.2, 2.2)];
        let signs = Signs::of(&life, Some(0.45));
        assert_eq!(
            signs,
            Signs {
                polarization_max: Some(0.3),
                waist_min_um: Some(2.0),
                birth_area_fraction: Some(0.45)
            }
        );
        let stall = Ending::NoDivision { age_s: 1500.0 };
        assert_eq!(Mechanism::of(&stall, &signs), Mechanism::NeverPolarized);
        assert_eq!(Signs::of(&life[..1], None).polarization_max, None);
    }

    #[test]
    fn names_parse_back_and_match_serde() {
        for m in Mechanism::ALL {
            assert_eq!(Mechanism::parse(m.name()), Some(m));
            assert_eq!(serde_json::to_value(m).unwrap(), m.name());
        }
    }
}
