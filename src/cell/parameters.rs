//! The read-only parameters a cell needs, derived once from a validated scenario.

use crate::physics::diffusion;
use crate::physics::division::DaughterLength;
use crate::physics::kernel::Coefficients;
use crate::physics::membrane::Mechanics;
use crate::physics::osmosis::{outside_osmolarity, rt_pa_per_molar, Osmometer};
use crate::physics::species::PerSpecies;
use crate::physics::transport;
use crate::physics::transport::SoluteFlux;
use crate::scenario::{OsmoticSum, Scenario};

/// Parameters of the growing, deforming membrane and of division (absent for a rigid membrane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moving {
    pub mechanics: Mechanics,
    /// Chemistry steps per membrane step.
    pub steps_per_update: u64,
    /// Td of eq. 15 for a founder, s (a daughter's may differ: [`crate::cell::heredity`]).
    pub doubling_time_s: f64,
    /// Relative growth rate of the area over that of the length.
    pub area_growth_factor: f64,
    /// Neck threshold, µm.
    pub neck_threshold_um: f64,
    /// Where a daughter's length target restarts.
    pub daughter_length: DaughterLength,
    /// Youngest age at which a cell may divide, s.
    pub min_age_s: f64,
    /// Age, in the cell's own doubling times, after which a cell that has not divided is stalled.
    pub stall_doubling_times: f64,
    /// Log-standard deviation of the doubling time's mutation at each division (0: none).
    pub doubling_time_mutation_sd: f64,
    /// g1 + g2 amount below which a cell is extinct, M·µm².
    pub extinct_amount: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Physics {
    /// Chemistry time step, s.
    pub dt: f64,
    /// Lattice spacing, µm.
    pub dx: f64,
    /// Exterior margin around the contour, µm.
    pub margin: f64,
    /// Largest lattice a cell may have, sites.
    pub max_sites: usize,
    pub coefficients: Coefficients,
    /// σ of each species in eqs. 18-19.
    pub reflection: PerSpecies<f64>,
    /// How solutes cross the membrane.
    pub solute_flux: SoluteFlux,
    /// How the osmotic pressure is read at the membrane (eqs. 17, 21).
    pub osmometer: Osmometer,
    pub bath: PerSpecies<f64>,
    pub initial: PerSpecies<f64>,
    /// Relative amplitude of the initial noise.
    pub noise_amplitude: f64,
    /// 1/Ω of the chemical Langevin noise, M (0: off).
    pub langevin: f64,
    /// Radius of a founder's circle, µm.
    pub initial_radius: f64,
    /// Spacing of the contour points, µm.
    pub marker_spacing: f64,
    /// `None` for a rigid membrane.
    pub moving: Option<Moving>,
}

impl Physics {
    pub fn from_scenario(s: &Scenario) -> Physics {
        let dx = s.lattice.dx_um;
        let m = &s.membrane;
        let osmotic_weights = match m.osmotic_sum {
            OsmoticSum::Reflected => m.reflection,
            OsmoticSum::All => PerSpecies::new(1.0, 1.0, 1.0, 1.0, 1.0),
        };
        let osmometer = Osmometer::new(
            osmotic_weights,
            outside_osmolarity(&osmotic_weights, &s.bath, m.bath_osmolyte_m),
            rt_pa_per_molar(m.temperature_k),
            m.osmotic_sampling_radius,
            m.pressure_smoothing_um,
            m.osmotic_sampling,
        );
        let moving = (!m.rigid).then(|| Moving {
            mechanics: Mechanics {
                beta: m.b_um_pa / m.b_time_step_s,
                smoothing_um: m.pressure_smoothing_um,
                osmotic_smoothed: osmometer.smoothed(),
                remove_translation: m.remove_translation,
                tension_gain: m.tension_gain_um2_s,
                max_stretch: m.max_stretch_um2_s,
                numerical_bending: m.numerical_bending_um4_s,
                area_law: m.area_law,
                hydraulic_conductivity: m.hydraulic_conductivity_um_pa_s,
                area_feedback_s: m.area_feedback_s,
                surface_tension: m.surface_tension_pa_um,
                bending: m.bending_pa_um3,
                spontaneous_curvature: 1.0 / m.spontaneous_radius_um,
                marker_spacing: m.marker_spacing_um,
                max_displacement: m.max_step_displacement * m.marker_spacing_um,
                substep_pressure: m.substep_pressure,
            },
            steps_per_update: u64::from(m.steps_per_membrane_step),
            doubling_time_s: m.doubling_time_s,
            area_growth_factor: m.area_growth_factor,
            neck_threshold_um: s.division.neck_threshold_um,
            daughter_length: s.division.daughter_length,
            min_age_s: s.division.min_age_s,
            stall_doubling_times: s.division.stall_doubling_times,
            doubling_time_mutation_sd: s.heredity.doubling_time_mutation_sd,
            extinct_amount: s.division.extinct_amount_m_um2,
        });
        Physics {
            dt: s.lattice.dt_s,
            dx,
            margin: s.lattice.margin_um,
            max_sites: s.lattice.max_sites as usize,
            coefficients: Coefficients {
                diffusion: diffusion::rate_constants(&s.chemistry.d_um2_s, dx),
                permeation: transport::rate_constants(&m.permeability_um_s, dx),
                bath: s.bath.to_array(),
                kinetics: s.chemistry.kinetics(),
            },
            reflection: m.reflection,
            solute_flux: m.solute_flux,
            osmometer,
            bath: s.bath,
            initial: s.initial,
            noise_amplitude: s.noise.initial_relative,
            langevin: s.noise.langevin,
            initial_radius: m.initial_radius_um,
            marker_spacing: m.marker_spacing_um,
            moving,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::fields::Fields;
    use crate::physics::lattice::{Lattice, Masks};

    /// `osmotic_sum = "all"` is eq. 21: every species counts against the bath, whatever its σ;
    /// "reflected" (eq. 17) counts each by its σ.
    #[test]
    fn the_osmotic_sum_weighs_every_species_or_only_the_reflected_ones() {
        let bath = "[bath]\nr1 = 0.1\ng0 = 0.2\n[membrane]\nbath_osmolyte_m = 0.3\n";
        let inner = PerSpecies::new(0.2, 0.3, 0.5, 0.4, 0.6);
        let c = crate::physics::contour::Contour::circle(0.0, 0.0, 2.0, 0.25);
        let lat = Lattice::around(&c, 0.5, 1.0);
        let masks = Masks::classify(&lat, &c);
        for (sum, expected) in
            [("all", 0.2 + 0.3 + 0.5 + 0.4 + 0.6 - 0.1 - 0.2 - 0.3), ("reflected", 0.5 + 0.4 - 0.3)]
        {
            let s =
                Scenario::from_toml(&format!("{bath}osmotic_sum = \"{sum}\"\n"), "t.toml").unwrap();
            let p = Physics::from_scenario(&s);
            let fields = Fields::filled(&masks, &inner, &s.bath);
            let rt = p.osmometer.rt;
            for v in p.osmometer.pressure(&lat, &masks, &fields, &c) {
                assert!(
                    (v / (rt * expected) - 1.0).abs() < 1e-12,
                    "{sum}: {v} Pa against {}",
                    rt * expected
                );
            }
        }
    }
}
