//! Growth laws. Length, eq. 15: dL/dt = (ln 2 / Td) L, lipid added from outside. Enclosed area, the
//! "balanced" law of MODEL.md §4: the area target grows at the same rate, so that length and area
//! double together and a cycle ends in two daughters of the birth size.

use serde::{Deserialize, Serialize};

/// The growth targets of one cell, restarted at birth from its actual length and area.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Growth {
    pub birth_time_s: f64,
    pub length_birth_um: f64,
    pub area_birth_um2: f64,
    /// ln 2 / Td, s⁻¹.
    pub rate_per_s: f64,
}

impl Growth {
    pub fn new(birth_time_s: f64, length: f64, area: f64, doubling_time_s: f64) -> Growth {
        Growth {
            birth_time_s,
            length_birth_um: length,
            area_birth_um2: area,
            rate_per_s: std::f64::consts::LN_2 / doubling_time_s,
        }
    }

    fn factor(&self, t: f64) -> f64 {
        (self.rate_per_s * (t - self.birth_time_s)).exp()
    }

    /// L*(t), µm (eq. 15 integrated).
    pub fn length_target(&self, t: f64) -> f64 {
        self.length_birth_um * self.factor(t)
    }

    /// A*(t), µm².
    pub fn area_target(&self, t: f64) -> f64 {
        self.area_birth_um2 * self.factor(t)
    }
}
