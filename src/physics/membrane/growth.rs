//! Growth laws. Length, eq. 15: dL/dt = (ln 2 / Td) L, lipid added from outside. Enclosed area: the
//! target grows at `area_growth_factor` times the same relative rate; 1 is the "balanced" law of
//! docs/model.md §4 (length and area double together).

use serde::{Deserialize, Serialize};

/// The growth targets of one cell, restarted at birth from its actual length and area.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Growth {
    pub birth_time_s: f64,
    pub length_birth_um: f64,
    pub area_birth_um2: f64,
    /// ln 2 / Td, s⁻¹: the length's relative growth rate.
    pub rate_per_s: f64,
    /// The area's relative growth rate, s⁻¹.
    pub area_rate_per_s: f64,
}

impl Growth {
    /// Targets from birth at `birth_time_s`; the area grows `area_factor` times as fast as the
    /// length.
    pub fn new(
        birth_time_s: f64,
        length: f64,
        area: f64,
        doubling_time_s: f64,
        area_factor: f64,
    ) -> Growth {
        let rate = std::f64::consts::LN_2 / doubling_time_s;
        Growth {
            birth_time_s,
            length_birth_um: length,
            area_birth_um2: area,
            rate_per_s: rate,
            area_rate_per_s: area_factor * rate,
        }
    }

    /// L*(t), µm (eq. 15 integrated).
    pub fn length_target(&self, t: f64) -> f64 {
        self.length_birth_um * (self.rate_per_s * (t - self.birth_time_s)).exp()
    }

    /// A*(t), µm².
    pub fn area_target(&self, t: f64) -> f64 {
        self.area_birth_um2 * (self.area_rate_per_s * (t - self.birth_time_s)).exp()
    }
}
