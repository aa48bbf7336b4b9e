//! The five chemical species of the model and a per-species container.

use serde::{Deserialize, Serialize};

/// A chemical species of the protocell (paper, eqs. 5-7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Species {
    /// Precursor of morphogen g1.
    R1,
    /// Precursor of morphogen g2.
    R2,
    /// Autocatalytic morphogen 1.
    G1,
    /// Autocatalytic morphogen 2.
    G2,
    /// Waste, the product of g1 + g2 annihilation.
    G0,
}

impl Species {
    /// All species, in storage order.
    pub const ALL: [Species; 5] = [Species::R1, Species::R2, Species::G1, Species::G2, Species::G0];

    /// Storage index (the order of [`Species::ALL`]).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The name used in scenario keys and output columns.
    pub const fn name(self) -> &'static str {
        match self {
            Species::R1 => "r1",
            Species::R2 => "r2",
            Species::G1 => "g1",
            Species::G2 => "g2",
            Species::G0 => "g0",
        }
    }
}

/// One value per species, in the order of [`Species::ALL`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PerSpecies<T> {
    pub r1: T,
    pub r2: T,
    pub g1: T,
    pub g2: T,
    pub g0: T,
}

impl<T: Copy> PerSpecies<T> {
    pub const fn new(r1: T, r2: T, g1: T, g2: T, g0: T) -> Self {
        Self { r1, r2, g1, g2, g0 }
    }

    pub fn from_array(a: [T; 5]) -> Self {
        Self::new(a[0], a[1], a[2], a[3], a[4])
    }

    pub fn to_array(self) -> [T; 5] {
        [self.r1, self.r2, self.g1, self.g2, self.g0]
    }

    pub fn get(&self, s: Species) -> T {
        self.to_array()[s.index()]
    }

    pub fn map<U: Copy>(self, f: impl Fn(T) -> U) -> PerSpecies<U> {
        PerSpecies::from_array(self.to_array().map(f))
    }
}
