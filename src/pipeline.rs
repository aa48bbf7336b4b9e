//! One protocell and its time step, a fixed pipeline of named stages.
//!
//! Parameters ([`Physics`], read-only), state ([`CellState`], serializable) and scratch buffers are
//! kept apart. A step runs, in order:
//! 1. `budget` (only when auditing): the amounts each process will move this step;
//! 2. `chemistry`: reactions, diffusion and membrane transport in one fused kernel ([`kernel`]);
//! 3. `clock`: time and step count.
//!
//! The rigid membrane of this version never moves, so the site classification is computed once.

use serde::{Deserialize, Serialize};

use crate::budget::Budget;
use crate::contour::Contour;
use crate::fields::Fields;
use crate::kernel::{self, Coefficients};
use crate::lattice::{Lattice, Masks};
use crate::noise::{perturb, CellRng};
use crate::observables::polarization;
use crate::osmosis::{osmotic_pressure, rt_pa_per_molar};
use crate::reactions::Kinetics;
use crate::scenario::Scenario;
use crate::species::PerSpecies;
use crate::{diffusion, transport};

/// The read-only parameters a cell needs, derived once from a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Physics {
    /// Chemistry time step, s.
    pub dt: f64,
    /// Lattice spacing, µm.
    pub dx: f64,
    /// Exterior margin around the contour, µm.
    pub margin: f64,
    pub coefficients: Coefficients,
    pub reflection: PerSpecies<f64>,
    pub bath: PerSpecies<f64>,
    pub initial: PerSpecies<f64>,
    /// RT, Pa per M.
    pub rt: f64,
    /// Relative amplitude of the initial noise.
    pub noise_amplitude: f64,
    /// Radius of a founder's circle, µm.
    pub initial_radius: f64,
    /// Spacing of the contour points, µm.
    pub marker_spacing: f64,
}

impl Physics {
    pub fn from_scenario(s: &Scenario) -> Physics {
        let dx = s.lattice.dx_um;
        Physics {
            dt: s.lattice.dt_s,
            dx,
            margin: s.lattice.margin_um,
            coefficients: Coefficients {
                diffusion: diffusion::rate_constants(&s.chemistry.d_um2_s, dx),
                permeation: transport::rate_constants(&s.membrane.permeability_um_s, dx),
                bath: s.bath.to_array(),
                kinetics: Kinetics::from(&s.chemistry),
            },
            reflection: s.membrane.reflection,
            bath: s.bath,
            initial: s.initial,
            rt: rt_pa_per_molar(s.membrane.temperature_k),
            noise_amplitude: s.noise.initial_relative,
            initial_radius: s.membrane.initial_radius_um,
            marker_spacing: s.membrane.marker_spacing_um,
        }
    }
}

/// The state of one protocell: everything needed to continue it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellState {
    /// Deterministic lineage id.
    pub id: u64,
    pub time_s: f64,
    pub steps: u64,
    pub lattice: Lattice,
    pub contour: Contour,
    pub fields: Fields,
}

/// A measurement of a cell at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub time_s: f64,
    pub length_um: f64,
    pub area_um2: f64,
    pub totals: PerSpecies<f64>,
    pub polarization: f64,
    pub pressure_min_pa: f64,
    pub pressure_max_pa: f64,
}

/// One protocell: state, the masks derived from its contour, scratch space and its random stream.
#[derive(Debug, Clone)]
pub struct Protocell {
    state: CellState,
    physics: Physics,
    masks: Masks,
    scratch: Fields,
    rng: CellRng,
    budget: Option<Budget>,
}

impl Protocell {
    /// A founder: a circle of the initial radius at the origin, at the initial concentrations with
    /// noise from the cell's stream.
    pub fn founder(physics: &Physics, run_seed: u64, id: u64) -> Protocell {
        let contour = Contour::circle(0.0, 0.0, physics.initial_radius, physics.marker_spacing);
        Protocell::with_contour(physics, run_seed, id, contour)
    }

    /// A cell with the given contour, at the initial concentrations with noise.
    pub fn with_contour(physics: &Physics, run_seed: u64, id: u64, contour: Contour) -> Protocell {
        let lattice = Lattice::around(&contour, physics.dx, physics.margin);
        let masks = Masks::classify(&lattice, &contour);
        let mut fields = Fields::filled(&masks, &physics.initial, &physics.bath);
        let mut rng = CellRng::new(run_seed, id);
        perturb(&mut fields, &masks, physics.noise_amplitude, &mut rng);
        Protocell {
            scratch: fields.clone(),
            state: CellState {
                id,
                time_s: 0.0,
                steps: 0,
                lattice,
                contour,
                fields,
            },
            physics: physics.clone(),
            masks,
            rng,
            budget: None,
        }
    }

    pub fn state(&self) -> &CellState {
        &self.state
    }
    pub fn lattice(&self) -> &Lattice {
        &self.state.lattice
    }
    pub fn masks(&self) -> &Masks {
        &self.masks
    }
    pub fn fields(&self) -> &Fields {
        &self.state.fields
    }
    pub fn physics(&self) -> &Physics {
        &self.physics
    }
    pub fn rng(&mut self) -> &mut CellRng {
        &mut self.rng
    }

    /// Sets the interior concentrations of every species from `f(x, y)`; exterior sites keep the bath.
    pub fn set_interior(&mut self, f: impl Fn(f64, f64) -> [f64; 5]) {
        for i in 0..self.state.lattice.sites() {
            if self.masks.inside[i] > 0.0 {
                let (x, y) = self.state.lattice.centre(i);
                for (z, v) in f(x, y).into_iter().enumerate() {
                    self.state.fields.c[z][i] = v;
                }
            }
        }
        self.scratch = self.state.fields.clone();
    }

    /// Starts accumulating the mass budget from now on.
    pub fn enable_budget(&mut self) {
        self.budget = Some(Budget::default());
    }

    pub fn budget(&self) -> Option<&Budget> {
        self.budget.as_ref()
    }

    /// Amount of each species inside the membrane, M·µm².
    pub fn totals(&self) -> PerSpecies<f64> {
        self.state.fields.totals(&self.state.lattice, &self.masks)
    }

    /// Advances the cell by one chemistry step.
    pub fn step(&mut self) {
        let dt = self.physics.dt;
        if let Some(b) = self.budget.as_mut() {
            b.record_step(
                &self.state.lattice,
                &self.masks,
                &self.physics.coefficients,
                dt,
                &self.state.fields,
            );
        }
        let s = &mut self.state;
        kernel::step(
            &s.lattice,
            &self.masks,
            &self.physics.coefficients,
            dt,
            &s.fields,
            &mut self.scratch,
        );
        std::mem::swap(&mut s.fields, &mut self.scratch);
        s.steps += 1;
        s.time_s = s.steps as f64 * dt;
    }

    /// Advances the cell by `n` steps.
    pub fn advance(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Osmotic pressure at each contour point, Pa.
    pub fn pressure(&self) -> Vec<f64> {
        let s = &self.state;
        let p = &self.physics;
        osmotic_pressure(
            &s.lattice,
            &self.masks,
            &s.fields,
            &s.contour,
            &p.reflection,
            &p.bath,
            p.rt,
        )
    }

    /// Measures the cell now.
    pub fn sample(&self) -> Sample {
        let s = &self.state;
        let area = s.contour.area();
        let p = self.pressure();
        let fold = |f: fn(f64, f64) -> f64, init| {
            p.iter().copied().filter(|v| v.is_finite()).fold(init, f)
        };
        Sample {
            time_s: s.time_s,
            length_um: s.contour.length(),
            area_um2: area,
            totals: self.totals(),
            polarization: polarization(&s.lattice, &self.masks, &s.fields, area),
            pressure_min_pa: fold(f64::min, f64::INFINITY),
            pressure_max_pa: fold(f64::max, f64::NEG_INFINITY),
        }
    }
}
