//! Seeded randomness (docs/model.md §6): one stream per cell, derived from the run seed and the
//! cell id.
//!
//! The generator is ChaCha8 seeded from the run seed, with the cell id as its stream number, so a
//! cell's draws do not depend on which thread runs it or on any other cell.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::physics::fields::Fields;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::reactions::Kinetics;

/// The random stream of one cell.
#[derive(Debug, Clone)]
pub struct CellRng(ChaCha8Rng);

impl CellRng {
    pub fn new(run_seed: u64, cell_id: u64) -> CellRng {
        let mut rng = ChaCha8Rng::seed_from_u64(run_seed);
        rng.set_stream(cell_id);
        CellRng(rng)
    }

    /// A fair coin: 0 or 1.
    pub fn coin(&mut self) -> usize {
        (self.0.next_u64() >> 63) as usize
    }

    /// A standard normal draw.
    pub fn gaussian(&mut self) -> f64 {
        Normal::new(0.0, 1.0).expect("unit normal").sample(&mut self.0)
    }
}

/// Initial perturbation C(r, 0) = C⁰ (1 + ξ), ξ ~ N(0, amplitude²) independent per interior site
/// and species, clipped at zero concentration. Species-major, site order: the draw sequence is
/// fixed.
pub fn perturb(fields: &mut Fields, masks: &Masks, amplitude: f64, rng: &mut CellRng) {
    if amplitude == 0.0 {
        return;
    }
    for v in fields.c.iter_mut() {
        for (c, &m) in v.iter_mut().zip(&masks.inside) {
            if m > 0.0 {
                *c = (*c * (1.0 + amplitude * rng.gaussian())).max(0.0);
            }
        }
    }
}

/// One step of chemical Langevin noise (docs/model.md §6): at every interior site each reaction
/// channel j ([`Kinetics::channels`]) adds √(r_j dt · w) N(0, 1) times its stoichiometry, with w =
/// 1/Ω in M and r_j evaluated on `fields`. A site whose concentration would turn negative is
/// clipped to zero. Returns the amounts added per species (M·µm²), clipping included. Draws are in
/// site order, eight per site.
pub fn langevin_step(
    lattice: &Lattice,
    fields: &mut Fields,
    masks: &Masks,
    k: &Kinetics,
    dt: f64,
    w: f64,
    rng: &mut CellRng,
) -> [f64; 5] {
    let mut added = [0.0; 5];
    let a = lattice.dx * lattice.dx;
    for i in (0..lattice.sites()).filter(|&i| masks.inside[i] > 0.0) {
        let mut dc = [0.0; 5];
        for (rate, nu) in k.channels(std::array::from_fn(|z| fields.c[z][i])) {
            let kick = (rate.max(0.0) * dt * w).sqrt() * rng.gaussian();
            for z in 0..5 {
                dc[z] += nu[z] * kick;
            }
        }
        for z in 0..5 {
            let old = fields.c[z][i];
            let new = (old + dc[z]).max(0.0);
            fields.c[z][i] = new;
            added[z] += (new - old) * a;
        }
    }
    added
}
