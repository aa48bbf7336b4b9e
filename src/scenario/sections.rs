//! The tables of a scenario file. Defaults: Table I of the paper, converted to µm, s and M
//! (docs/model.md §1), and the choices docs/model.md fixes where the paper is silent.

use serde::{Deserialize, Serialize};

use super::param::{section, Param, Rule};
use crate::error::Invalid;
use crate::physics::division::DaughterLength;
use crate::physics::membrane::area::AreaLaw;
use crate::physics::membrane::motion::SubstepPressure;
use crate::physics::osmosis::OsmoticSampling;
use crate::physics::reactions::Kinetics;
use crate::physics::species::PerSpecies;
use crate::physics::transport::SoluteFlux;

section! {
    /// `[scenario]`: identity and duration of a run.
    ScenarioMeta, RawScenarioMeta, "scenario" {
        /// Name of the scenario; the default output directory is `runs/<name>`.
        name: String = "default".to_owned(); "-", Any,
        /// Run seed. Each cell's random stream derives from it and the cell id.
        seed: u64 = 1; "-", Any,
        /// Simulated time limit.
        t_end_s: f64 = 6000.0; "s", Positive,
    }
}

section! {
    /// `[lattice]`: the square lattice each protocell carries (docs/model.md §3).
    LatticeParams, RawLattice, "lattice" {
        /// Lattice spacing.
        dx_um: f64 = 0.5; "µm", Positive,
        /// Chemistry time step (explicit Euler); must stay below dx²/(4 max(D, h·dx)).
        dt_s: f64 = 0.0083; "s", Positive,
        /// Exterior margin kept between the membrane and the lattice edge.
        margin_um: f64 = 1.0; "µm", Positive,
        /// Largest lattice a cell may have (about 110 bytes per site): a founder that needs more is
        /// rejected, a cell that outgrows it stops as stalled.
        max_sites: u32 = 4_000_000; "sites", Within(16.0, 1e9),
    }
}

section! {
    /// `[chemistry]`: reactions R1+g1→2g1, R2+g2→2g2, g1+g2→2g0 and degradation (eqs. 8-12).
    ChemistryParams, RawChemistry, "chemistry" {
        /// Autocatalysis rate constant of g1 (R1 + g1 → 2 g1).
        k1: f64 = 1.9; "M⁻¹ s⁻¹", NonNegative,
        /// Autocatalysis rate constant of g2 (R2 + g2 → 2 g2).
        k2: f64 = 1.9; "M⁻¹ s⁻¹", NonNegative,
        /// Mutual annihilation rate constant (g1 + g2 → 2 g0).
        k3: f64 = 0.5; "M⁻¹ s⁻¹", NonNegative,
        /// Degradation rate of g1.
        rho1: f64 = 0.1; "s⁻¹", NonNegative,
        /// Degradation rate of g2.
        rho2: f64 = 0.1; "s⁻¹", NonNegative,
        /// Degradation rate of g0.
        rho3: f64 = 0.1; "s⁻¹", NonNegative,
        /// Uniform internal supply of R1 (R10 in eq. 11).
        r1_supply: f64 = 0.2; "M s⁻¹", NonNegative,
        /// Uniform internal supply of R2 (R20 in eq. 11).
        r2_supply: f64 = 0.2; "M s⁻¹", NonNegative,
        /// Diffusion coefficients (Table I: 6e-8 cm²/s for R1, R2 and g0, 1e-9 cm²/s for g1, g2).
        d_um2_s: PerSpecies<f64> = PerSpecies::new(6.0, 6.0, 0.1, 0.1, 6.0); "µm² s⁻¹", NonNegative,
    }
}

impl ChemistryParams {
    /// The rate constants, as the reaction terms read them.
    pub fn kinetics(&self) -> Kinetics {
        Kinetics {
            k1: self.k1,
            k2: self.k2,
            k3: self.k3,
            rho1: self.rho1,
            rho2: self.rho2,
            rho3: self.rho3,
            s1: self.r1_supply,
            s2: self.r2_supply,
        }
    }
}

section! {
    /// `[membrane]`: geometry, permeability and mechanics of the vesicle (eqs. 13-23).
    MembraneParams, RawMembrane, "membrane" {
        /// A fixed circle (Fig. 3) instead of a growing, deforming membrane.
        rigid: bool = false; "-", Any,
        /// Radius of the initial circle (a newborn daughter's size, docs/model.md §2); at least
        /// 2 `lattice.dx_um`, and small enough for its lattice to fit `lattice.max_sites`.
        initial_radius_um: f64 = 1.75; "µm", Positive,
        /// Permeabilities h (Table I: 5e-6 cm/s for R1, R2, 2e-9 for g1, g2, 1e-4 for g0).
        permeability_um_s: PerSpecies<f64> = PerSpecies::new(0.05, 0.05, 2e-5, 2e-5, 1.0); "µm s⁻¹", NonNegative,
        /// Reflection coefficients σ of eqs. 17-19 (not in Table I; docs/model.md §4).
        reflection: PerSpecies<f64> = PerSpecies::new(0.0, 0.0, 1.0, 1.0, 0.0); "-", Within(0.0, 1.0),
        /// Solute flux through the membrane: patlak (eqs. 18-19, with the water flux) or diffusive
        /// (eq. 13, h·Δc alone).
        solute_flux: SoluteFlux = SoluteFlux::Patlak; "-", Any,
        /// Species counted in the osmotic pressure: reflected (Σ σ_j Δc_j, eq. 17) or all (Σ Δc_j,
        /// eq. 21).
        osmotic_sum: OsmoticSum = OsmoticSum::Reflected; "-", Any,
        /// Doubling time Td of the membrane length (eq. 15).
        doubling_time_s: f64 = 300.0; "s", Positive,
        /// Hydraulic conductivity Lp of eq. 17 (Table I: 4.1e-13 cm Pa⁻¹ s⁻¹).
        hydraulic_conductivity_um_pa_s: f64 = 4.1e-9; "µm Pa⁻¹ s⁻¹", NonNegative,
        /// Displacement per unit pressure and time step, b of eq. 23 (Table I: 1.57e-13 cm/Pa).
        b_um_pa: f64 = 1.57e-9; "µm Pa⁻¹", NonNegative,
        /// The time step b refers to; the velocity factor is β = b / this (1.89e-7 µm Pa⁻¹ s⁻¹).
        b_time_step_s: f64 = 0.0083; "s", Positive,
        /// Standard deviation of the smoothing of the pressure along the contour.
        pressure_smoothing_um: f64 = 0.4; "µm", NonNegative,
        /// Remove the rigid translation from the pressure-driven velocity (else the cell drifts).
        remove_translation: bool = true; "-", Any,
        /// Gain of the tension that holds the length to eq. 15 when it runs ahead.
        tension_gain_um2_s: f64 = 100.0; "µm² s⁻¹", NonNegative,
        /// Largest stretch (negative tension) applied when the length lags eq. 15; 0: one-sided.
        max_stretch_um2_s: f64 = 0.0; "µm² s⁻¹", NonNegative,
        /// Numerical bending of the implicit contour step (stabilisation, not physics).
        numerical_bending_um4_s: f64 = 0.001; "µm⁴ s⁻¹", NonNegative,
        /// How the enclosed area grows: balanced (a target doubling with the length) or water (eq.
        /// 17).
        area_law: AreaLaw = AreaLaw::Balanced; "-", Any,
        /// An impermeant osmolyte in the bath (σ = 1). With the water law it sets the mean osmotic
        /// excess, hence how fast water enters; 0 is a pure-water bath.
        bath_osmolyte_m: f64 = 0.0; "M", NonNegative,
        /// Balanced law: relative growth rate of the area over that of the length (1: both double
        /// in Td).
        area_growth_factor: f64 = 1.0; "-", Within(0.1, 10.0),
        /// Balanced law: relaxation time of the enclosed area towards its target.
        area_feedback_s: f64 = 5.0; "s", Positive,
        /// Chemistry steps per membrane step.
        steps_per_membrane_step: u32 = 12; "-", Within(1.0, 1e4),
        /// Surface tension γ0 of eq. 22 (Table I: 1.98 Pa cm).
        surface_tension_pa_um: f64 = 1.98e4; "Pa µm", NonNegative,
        /// Bending modulus κ of eq. 22 (Table I: 1.34e-19 Pa cm³).
        bending_pa_um3: f64 = 1.34e-7; "Pa µm³", NonNegative,
        /// Spontaneous curvature radius r0 of eq. 22 (a mechanical parameter, not the cell size).
        spontaneous_radius_um: f64 = 6.0; "µm", Positive,
        /// Radius, in lattice spacings, of the interior sites around a contour point's site whose
        /// mean is the c_in of its osmotic pressure (1.5: the 3×3 block; numerical; the band
        /// reading does not use it).
        osmotic_sampling_radius: f64 = 1.5; "lattice spacings", Within(1.0, 8.0),
        /// How c_in is read: the mean of the interior sites within the radius of the point's site
        /// (mean), the value at the point of the least-squares plane through the interior sites
        /// within the radius of the point itself (linear), or the mean of the sites with membrane
        /// faces, weighed by the pressure smoothing's Gaussian along the contour and by the
        /// contour length their faces carry, in place of smoothing the osmotic pressure again
        /// (band; needs `pressure_smoothing_um` > 0; numerical).
        osmotic_sampling: OsmoticSampling = OsmoticSampling::Mean; "-", Any,
        /// Temperature; RT converts concentration differences to osmotic pressure (eq. 17).
        temperature_k: f64 = 273.0; "K", Positive,
        /// Spacing of the contour's characteristic points.
        marker_spacing_um: f64 = 0.25; "µm", Positive,
        /// Largest normal displacement of a contour point in one membrane step, in marker spacings;
        /// a step that would move a point farther is split into equal sub-steps (numerical).
        max_step_displacement: f64 = 0.25; "marker spacings", Positive,
        /// The osmotic pressure of a split membrane step's sub-steps: fresh (read at each
        /// sub-step's points) or carried (the step's first reading, carried with the points;
        /// numerical).
        substep_pressure: SubstepPressure = SubstepPressure::Fresh; "-", Any,
    }
}

section! {
    /// `[noise]`: initial perturbation and chemical Langevin noise (docs/model.md §6).
    NoiseParams, RawNoise, "noise" {
        /// Relative amplitude of the Gaussian initial perturbation ξ(r, 0).
        initial_relative: f64 = 0.01; "-", NonNegative,
        /// Chemical Langevin noise: the concentration of one molecule in a site's volume, 1/Ω
        /// (about 1.3e-8 M for a 0.5 µm cube). Each reaction channel j adds √(r_j dt / Ω) N(0, 1);
        /// 0: off.
        langevin: f64 = 0.0; "M", NonNegative,
    }
}

/// Declares a lowercase enum-valued scenario key, read as a string.
macro_rules! choice {
    ($(#[$doc:meta])* $name:ident { $($(#[$vdoc:meta])* $variant:ident),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum $name {
            $($(#[$vdoc])* $variant),+
        }

        choice_param!($name { $($variant),+ });
    };
}

/// [`Param`] for an enum of named choices (serde's snake_case names), defined here or by the
/// physics module that uses it.
macro_rules! choice_param {
    ($name:ident { $($variant:ident),+ }) => {
        impl Param for $name {
            type Raw = $name;
            fn resolve(raw: Option<Self>, default: Self, _: &str, _: Rule) -> Result<Self, Invalid> {
                Ok(raw.unwrap_or(default))
            }
            fn show(&self) -> String {
                serde_json::to_value(self).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
            }
            fn domain(_: Rule) -> String {
                [$($name::$variant),+].map(|v| v.show()).join(", ")
            }
        }
    };
}

choice_param!(AreaLaw { Balanced, Water });
choice_param!(SoluteFlux { Patlak, Diffusive });
choice_param!(SubstepPressure { Fresh, Carried });
choice_param!(OsmoticSampling { Mean, Linear, Band });
choice_param!(DaughterLength { Inherited, Contour });

choice! {
    /// How the population follows daughters.
    PopulationMode {
        /// Follow every daughter up to `max_generations`.
        Tree,
        /// Follow one daughter per division.
        Lineage,
        /// Follow every daughter, keeping at most `max_cells` alive.
        Capped,
    }
}

choice! {
    /// The species that make the osmotic pressure at the membrane (docs/model.md §4).
    OsmoticSum {
        /// Σ_j σ_j (c_in − c_out): each species as far as the membrane reflects it (eq. 17).
        Reflected,
        /// Σ_j (c_in − c_out) over all five species (eq. 21 as written).
        All,
    }
}

section! {
    /// `[heredity]`: what a daughter inherits from its mother beyond her contents.
    HeredityParams, RawHeredity, "heredity" {
        /// Each daughter's doubling time is her mother's times e^(s·N(0, 1)), N drawn from (run seed, daughter id); founders have `membrane.doubling_time_s`. 0: every cell has that value.
        doubling_time_mutation_sd: f64 = 0.0; "-", Within(0.0, 2.0),
    }
}

section! {
    /// `[population]`: which daughters are simulated.
    PopulationParams, RawPopulation, "population" {
        /// tree, lineage or capped.
        mode: PopulationMode = PopulationMode::Tree; "-", Any,
        /// Number of founder cells.
        founders: u32 = 1; "-", Within(1.0, 1e6),
        /// Generations followed (founders are generation 0).
        max_generations: u32 = 3; "-", Within(0.0, 1e9),
        /// Largest number of cells alive at once in capped mode.
        max_cells: u32 = 4096; "-", Within(1.0, 1e7),
    }
}

section! {
    /// `[output]`: what is recorded and how often.
    OutputParams, RawOutput, "output" {
        /// Interval of the rows of timeseries.parquet.
        sample_interval_s: f64 = 10.0; "s", Positive,
        /// Interval of the field and membrane snapshots.
        snapshot_interval_s: f64 = 50.0; "s", Positive,
        /// Cells whose snapshots and states go into run.mcap: the first by founder, generation and
        /// id, and the shown lineage's (every cell keeps its events). A snapshot holds the five
        /// fields as FLOAT32 in base64: about 110 kB for 64 × 64 sites before compression.
        snapshot_cells: u32 = 1024; "-", Within(0.0, u32::MAX as f64),
    }
}

section! {
    /// `[division]`: neck detection and the fates of docs/model.md §5.
    DivisionParams, RawDivision, "division" {
        /// Two contour points more than L/4 apart along it and closer than this form a neck.
        neck_threshold_um: f64 = 1.0; "µm", Positive,
        /// Where a daughter's length target restarts: inherited or contour.
        daughter_length: DaughterLength = DaughterLength::Inherited; "-", Any,
        /// A newborn cannot divide again before this age.
        min_age_s: f64 = 5.0; "s", NonNegative,
        /// A cell that has not divided after this many doubling times is stalled.
        stall_doubling_times: f64 = 5.0; "-", Positive,
        /// A cell whose g1 + g2 amount falls below this is extinct.
        extinct_amount_m_um2: f64 = 1e-3; "M µm²", NonNegative,
    }
}
