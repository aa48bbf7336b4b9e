//! Transport across the membrane (paper, eqs. 13-19; MODEL.md §3).
//!
//! A membrane face between interior site i and the exterior carries the passive flux
//! (h/dx)·w·(c_bath − c_i) per site and unit time, where w is the face's contour-length weight
//! ([`crate::lattice::Masks::membrane`]). The exterior is a well-mixed bath at fixed
//! concentrations. The Kedem-Katchalsky form with water flow (eqs. 18-19) comes with the moving
//! membrane.

use crate::species::PerSpecies;

/// h/dx for each species, s⁻¹.
pub fn rate_constants(h_um_s: &PerSpecies<f64>, dx: f64) -> [f64; 5] {
    h_um_s.to_array().map(|h| h / dx)
}

/// Flux into a site through its membrane faces of summed weight `weight`, M/s.
#[inline(always)]
pub fn inflow(h_over_dx: f64, weight: f64, bath: f64, c: f64) -> f64 {
    h_over_dx * weight * (bath - c)
}
