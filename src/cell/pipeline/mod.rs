//! One protocell and its time step, a fixed pipeline of named stages ([`Stage`]).
//!
//! Parameters ([`Physics`], read-only), state ([`CellState`], serializable) and scratch buffers are
//! kept apart. Every step runs, in order:
//! 1. `budget` (only when auditing): the amounts each process will move this step;
//! 2. `chemistry`: reactions, diffusion and membrane transport (eqs. 13, 18-19) in one fused kernel
//!    ([`kernel`]);
//! 3. `noise` (when enabled): chemical Langevin kicks from the cell's stream;
//!
//! and then the clock advances. With a moving membrane, every `steps_per_update` steps also (a
//! rigid cell runs only the health check, every 12 steps):
//! 4. `health`: a non-finite or negative value quarantines the cell;
//! 5. `osmosis`: the osmotic pressure at the contour points ([`crate::physics::osmosis`]);
//! 6. `motion`: the contour moves under its pressure and growth laws
//!    ([`crate::physics::membrane`]);
//! 7. `shape`: a contour that crosses itself or outgrows its area ruptures;
//! 8. `remap`: the lattice is re-fitted if needed and sites re-classified, conserving amounts
//!    ([`crate::physics::remap`]);
//! 9. `exchange`: the membrane sites take the water flux of the move
//!    ([`crate::physics::transport`]);
//! 10. `neck`, `division`, `survival`: division at a neck ([`crate::physics::division`]),
//!     extinction, stall.
//!
//! Every rule that ends a life is in one method, `judge` ([`judge`]), asked at each point where a
//! stage can end it; a division makes the daughters ([`birth`]). Each stage can be timed
//! ([`Protocell::enable_stage_clock`]).

mod birth;
mod judge;

use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

pub use birth::Division;
use judge::{Checkpoint, Verdict};

use crate::cell::budget::Budget;
use crate::cell::fate::Ending;
pub use crate::cell::parameters::{Moving, Physics};
use crate::physics::contour::Contour;
use crate::physics::division::waist;
use crate::physics::fields::Fields;
use crate::physics::kernel;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::membrane::motion::{self, Targets};
use crate::physics::membrane::pressure;
use crate::physics::membrane::Growth;
use crate::physics::noise::{langevin_step, perturb, CellRng};
use crate::physics::observables::polarization;
use crate::physics::remap::{reclassify, refit, transfer};
use crate::population::identity::Identity;

use crate::cell::stages::{Stage, StageClock};
use crate::physics::species::PerSpecies;
use crate::physics::transport::{Exchange, SoluteFlux};

/// The state of one protocell: everything needed to continue it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellState {
    /// Id, parent, founder and generation ([`crate::population::identity`]).
    pub identity: Identity,
    pub birth_time_s: f64,
    /// A daughter's share of the two daughters' area at the cut; None for a founder.
    pub birth_area_fraction: Option<f64>,
    /// The cell's Td of eq. 15, s (infinite for a rigid membrane).
    pub doubling_time_s: f64,
    pub time_s: f64,
    /// Chemistry steps since the start of the run (time = steps × dt).
    pub steps: u64,
    pub lattice: Lattice,
    pub contour: Contour,
    pub fields: Fields,
    pub growth: Growth,
}

/// A measurement of a cell at one time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub time_s: f64,
    pub length_um: f64,
    /// The length eq. 15 prescribes now (the actual length for a rigid membrane).
    pub length_target_um: f64,
    pub area_um2: f64,
    pub totals: PerSpecies<f64>,
    pub polarization: f64,
    /// The contour's waist ([`waist`]), µm.
    pub waist_um: f64,
    pub pressure_min_pa: f64,
    pub pressure_max_pa: f64,
}

/// Chemistry steps between two health checks of a rigid cell; a moving cell is checked before
/// each membrane step.
const HEALTH_CHECK_STEPS: u64 = 12;

/// Repairs and rare paths taken, counted for the event log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Counters {
    pub lattice_refits: u64,
    /// Sites that left the interior with no interior neighbour to take their contents.
    pub stranded_sites: u64,
}

/// One protocell: state, the masks derived from its contour, scratch space and its random stream.
#[derive(Debug, Clone)]
pub struct Protocell {
    state: CellState,
    /// Shared by every cell of a run; read-only.
    physics: Arc<Physics>,
    /// The run seed; the cell's stream is (seed, id).
    seed: u64,
    masks: Masks,
    /// Membrane coefficients of the sites, from the masks and the last move's water flux.
    exchange: Exchange,
    scratch: Fields,
    rng: CellRng,
    budget: Option<Budget>,
    counters: Counters,
    /// Wall time per stage, when timing ([`Protocell::enable_stage_clock`]).
    clock: Option<StageClock>,
}

impl Protocell {
    /// A founder: a circle of the initial radius at the origin, at the initial concentrations with
    /// noise from the cell's stream.
    pub fn founder(physics: &Arc<Physics>, run_seed: u64, k: u32) -> Protocell {
        let contour = Contour::circle(0.0, 0.0, physics.initial_radius, physics.marker_spacing);
        Protocell::with_contour(physics, run_seed, Identity::founder(k), contour)
    }

    /// A cell with the given contour, at the initial concentrations with noise.
    pub fn with_contour(
        physics: &Arc<Physics>,
        run_seed: u64,
        identity: Identity,
        contour: Contour,
    ) -> Protocell {
        let lattice = Lattice::around(&contour, physics.dx, physics.margin);
        let masks = Masks::classify(&lattice, &contour);
        let mut fields = Fields::filled(&masks, &physics.initial, &physics.bath);
        let mut rng = CellRng::new(run_seed, identity.id);
        perturb(&mut fields, &masks, physics.noise_amplitude, &mut rng);
        let td = physics.moving.map_or(f64::INFINITY, |m| m.doubling_time_s);
        let af = physics.moving.map_or(1.0, |m| m.area_growth_factor);
        let growth = Growth::new(0.0, contour.length(), contour.area(), td, af);
        let state = CellState {
            identity,
            birth_time_s: 0.0,
            birth_area_fraction: None,
            doubling_time_s: td,
            time_s: 0.0,
            steps: 0,
            lattice,
            contour,
            fields,
            growth,
        };
        Protocell::from_state(physics, run_seed, state, masks, rng)
    }

    /// A cell restarted from its state at birth (the journal of an interrupted run): masks from
    /// its contour, and its stream from (seed, id) as at birth.
    pub fn restore(physics: &Arc<Physics>, seed: u64, state: CellState) -> Protocell {
        let masks = Masks::classify(&state.lattice, &state.contour);
        let rng = CellRng::new(seed, state.identity.id);
        Protocell::from_state(physics, seed, state, masks, rng)
    }

    fn from_state(
        physics: &Arc<Physics>,
        seed: u64,
        state: CellState,
        masks: Masks,
        rng: CellRng,
    ) -> Protocell {
        Protocell {
            scratch: state.fields.clone(),
            state,
            physics: Arc::clone(physics),
            seed,
            exchange: Exchange::still(&masks, &physics.coefficients.permeation),
            masks,
            rng,
            budget: None,
            counters: Counters::default(),
            clock: None,
        }
    }

    pub fn state(&self) -> &CellState {
        &self.state
    }
    pub fn id(&self) -> u64 {
        self.state.identity.id
    }
    pub fn lattice(&self) -> &Lattice {
        &self.state.lattice
    }
    pub fn masks(&self) -> &Masks {
        &self.masks
    }
    pub fn exchange(&self) -> &Exchange {
        &self.exchange
    }
    pub fn fields(&self) -> &Fields {
        &self.state.fields
    }
    pub fn physics(&self) -> &Physics {
        &self.physics
    }
    pub fn counters(&self) -> Counters {
        self.counters
    }
    pub fn rng(&mut self) -> &mut CellRng {
        &mut self.rng
    }

    /// Sets the interior concentrations of every species from `f(x, y)`; exterior sites keep the
    /// bath.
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

    /// Starts timing each stage from now on (for `protocell bench`; daughters are not timed).
    pub fn enable_stage_clock(&mut self) {
        self.clock = Some(StageClock::default());
    }

    pub fn stage_clock(&self) -> Option<&StageClock> {
        self.clock.as_ref()
    }

    /// Amount of each species inside the membrane, M·µm².
    pub fn totals(&self) -> PerSpecies<f64> {
        self.state.fields.totals(&self.state.lattice, &self.masks)
    }

    /// Advances the cell by one chemistry step (and a membrane step when one is due). Returns how
    /// the cell's life ended when it ends in this step.
    pub fn step(&mut self) -> Option<EndOfLife> {
        self.budget_stage();
        self.chemistry_stage();
        self.noise_stage();
        let s = &mut self.state;
        s.steps += 1;
        s.time_s = s.steps as f64 * self.physics.dt;
        let moving = self.physics.moving;
        // Before every membrane step, so that the contour never moves on unphysical fields.
        let health_every = moving.as_ref().map_or(HEALTH_CHECK_STEPS, |m| m.steps_per_update);
        if !self.state.steps.is_multiple_of(health_every) {
            return None;
        }
        if let Some(v) = self.judge(Checkpoint::Fields) {
            return Some(self.conclude(v));
        }
        moving.and_then(|mv| self.membrane_stages(&mv))
    }

    /// Runs `f` as `stage`, timed when the cell's clock runs.
    fn timed<T>(&mut self, stage: Stage, f: impl FnOnce(&mut Self) -> T) -> T {
        let started = self.clock.is_some().then(Instant::now);
        let result = f(self);
        if let (Some(clock), Some(t)) = (self.clock.as_mut(), started) {
            clock.add(stage, t.elapsed());
        }
        result
    }

    fn budget_stage(&mut self) {
        if self.budget.is_none() {
            return;
        }
        self.timed(Stage::Budget, |c| {
            let (s, p) = (&c.state, &c.physics);
            let b = c.budget.as_mut().expect("auditing");
            b.record_step(&s.lattice, &c.masks, &c.exchange, &p.coefficients, p.dt, &s.fields);
        })
    }

    fn chemistry_stage(&mut self) {
        self.timed(Stage::Chemistry, |c| {
            let (s, p) = (&mut c.state, &c.physics);
            kernel::step(
                &s.lattice,
                &c.masks,
                &c.exchange,
                &p.coefficients,
                p.dt,
                &s.fields,
                &mut c.scratch,
            );
            std::mem::swap(&mut s.fields, &mut c.scratch);
        })
    }

    fn noise_stage(&mut self) {
        if self.physics.langevin <= 0.0 {
            return;
        }
        self.timed(Stage::Noise, |c| {
            let (s, p) = (&mut c.state, &c.physics);
            let k = &p.coefficients.kinetics;
            let mut added = c.budget.as_ref().map(|_| [0.0; 5]);
            let dt_w = p.dt * p.langevin;
            langevin_step(&s.lattice, &mut s.fields, &c.masks, k, dt_w, &mut c.rng, added.as_mut());
            if let (Some(b), Some(added)) = (c.budget.as_mut(), added) {
                b.record_noise(added);
            }
        })
    }

    /// Advances by `n` steps or until the cell's life ends.
    pub fn advance(&mut self, n: u64) -> Option<EndOfLife> {
        (0..n).find_map(|_| self.step())
    }

    /// Advances until time `t_end` (s) or until the cell's life ends (then its end).
    pub fn advance_to(&mut self, t_end: f64) -> Option<EndOfLife> {
        let last = (t_end / self.physics.dt).round() as u64;
        self.advance(last.saturating_sub(self.state.steps))
    }

    /// The membrane step: osmosis, motion, shape, remap and exchange, judged after each stage
    /// that can end the life.
    fn membrane_stages(&mut self, mv: &Moving) -> Option<EndOfLife> {
        let t = self.state.time_s;
        let g = self.state.growth;
        let dt = mv.steps_per_update as f64 * self.physics.dt;
        let p_osm = self.timed(Stage::Osmosis, |c| c.osmotic());
        let moved = self.timed(Stage::Motion, |c| {
            let osmotic = |contour: &Contour| c.osmotic_at(contour);
            let targets = |since: f64| {
                let area = g.area_target(t + since);
                Targets {
                    area,
                    area_rate: g.area_rate_per_s * area,
                    length: g.length_target(t + since),
                }
            };
            motion::advance_limited(
                (&c.state.contour, &p_osm),
                &osmotic,
                &targets,
                dt,
                &mv.mechanics,
            )
        });
        if let Some(v) = self.judge(Checkpoint::Moved(&moved.contour)) {
            return Some(self.conclude(v));
        }
        let area_rate = (moved.contour.area() - self.state.contour.area()) / dt;
        let before = match self.timed(Stage::Remap, |c| c.remap(moved.contour)) {
            Ok(before) => before,
            Err(v) => return Some(self.conclude(v)),
        };
        let flux_at = moved.flux_at.as_ref().unwrap_or(&before);
        self.timed(Stage::Exchange, |c| c.membrane_exchange(flux_at, &moved.water_flux, area_rate));
        self.judge(Checkpoint::Remapped(mv)).map(|v| self.conclude(v))
    }

    /// Osmotic pressure at each contour point, Pa.
    fn osmotic(&self) -> Vec<f64> {
        self.osmotic_at(&self.state.contour)
    }

    /// Osmotic pressure at the points of `contour` from the cell's fields, Pa.
    fn osmotic_at(&self, contour: &Contour) -> Vec<f64> {
        let s = &self.state;
        self.physics.osmometer.pressure(&s.lattice, &self.masks, &s.fields, contour)
    }

    /// Total pressure at each contour point, Pa: osmotic alone for a rigid membrane; osmotic plus
    /// mechanical and smoothed, as it drives the motion, for a moving one.
    pub fn pressure(&self) -> Vec<f64> {
        let p = self.osmotic();
        match self.physics.moving {
            Some(mv) => pressure::total_pressure(&self.state.contour, &p, &mv.mechanics),
            None => p,
        }
    }

    /// Sets the membrane sites' coefficients after a move of `contour` with `water_flux` at its
    /// points that changed the area at `area_rate`.
    fn membrane_exchange(&mut self, contour: &Contour, water_flux: &[f64], area_rate: f64) {
        let (p, s) = (&self.physics, &self.state);
        let h = &p.coefficients.permeation;
        match p.solute_flux {
            SoluteFlux::Patlak => {
                let sigma = p.reflection.to_array();
                self.exchange.set_water(
                    &s.lattice,
                    &self.masks,
                    h,
                    &sigma,
                    (contour, water_flux),
                    area_rate,
                )
            }
            SoluteFlux::Diffusive => self.exchange.set_still(&self.masks, h),
        }
    }

    /// Moves the cell's lattice content onto the new contour, re-fitting the lattice when the
    /// contour needs a larger one, and returns the old contour; the judge's verdict instead when
    /// the larger lattice ends the life.
    fn remap(&mut self, contour: Contour) -> Result<Contour, Verdict> {
        let bigger = refit(&self.state.lattice, &contour, self.physics.margin);
        if let Some(v) = bigger.as_ref().and_then(|b| self.judge(Checkpoint::Refit(b))) {
            return Err(v);
        }
        let s = &mut self.state;
        let bath = self.physics.bath;
        if let Some(bigger) = bigger {
            s.fields = transfer(&s.lattice, &s.fields, &bigger, &bath);
            s.lattice = bigger;
            self.masks = Masks::classify(&s.lattice, &s.contour);
            self.counters.lattice_refits += 1;
        }
        let new = Masks::classify(&s.lattice, &contour);
        let stranded = reclassify(&s.lattice, &self.masks, &new, &mut s.fields, &bath);
        self.counters.stranded_sites += stranded as u64;
        self.masks = new;
        // The kernel leaves the rows outside the interior's span alone in both buffers.
        self.scratch.clone_from(&s.fields);
        Ok(std::mem::replace(&mut s.contour, contour))
    }

    /// Measures the cell now.
    pub fn sample(&self) -> Sample {
        let s = &self.state;
        let area = s.contour.area();
        let length = s.contour.length();
        let p = self.pressure();
        let fold = |f: fn(f64, f64) -> f64, init| {
            p.iter().copied().filter(|v| v.is_finite()).fold(init, f)
        };
        Sample {
            time_s: s.time_s,
            length_um: length,
            length_target_um: if self.physics.moving.is_some() {
                s.growth.length_target(s.time_s)
            } else {
                length
            },
            area_um2: area,
            totals: self.totals(),
            polarization: polarization(&s.lattice, &self.masks, &s.fields, area),
            waist_um: waist(&s.contour),
            pressure_min_pa: fold(f64::min, f64::INFINITY),
            pressure_max_pa: fold(f64::max, f64::NEG_INFINITY),
        }
    }
}

/// How a life ended, reported by the step that ended it.
#[derive(Debug, Clone)]
pub enum EndOfLife {
    Divided(Box<Division>),
    /// A terminal fate other than division, with the numbers that explain it.
    Ended(Ending),
}
