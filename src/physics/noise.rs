//! Seeded randomness (docs/model.md §6): one stream per cell, derived from the run seed and the
//! cell id.
//!
//! The generator is ChaCha8 seeded from the run seed, with the cell id as its stream number, so a
//! cell's draws do not depend on which thread runs it or on any other cell. The chemical Langevin
//! noise, eight normal draws per site and step, has its own generator, xoshiro256++ (Blackman and
//! Vigna 2021), seeded from a far position of the same ChaCha8 stream: the coin and the initial
//! perturbation draw the same numbers with or without it.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::physics::fields::Fields;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::reactions::Kinetics;

/// The ChaCha8 word at which a cell's noise seed is read, far beyond any word its coin and
/// initial perturbation use (2⁶⁴ words).
const NOISE_SEED_WORD: u128 = 1 << 64;

/// The random streams of one cell.
#[derive(Debug, Clone)]
pub struct CellRng {
    main: ChaCha8Rng,
    noise: Xoshiro256PlusPlus,
}

impl CellRng {
    pub fn new(run_seed: u64, cell_id: u64) -> CellRng {
        let mut main = ChaCha8Rng::seed_from_u64(run_seed);
        main.set_stream(cell_id);
        let mut seeder = main.clone();
        seeder.set_word_pos(NOISE_SEED_WORD);
        let mut seed = [0u8; 32];
        seeder.fill_bytes(&mut seed);
        CellRng { main, noise: Xoshiro256PlusPlus::from_seed(seed) }
    }

    /// A fair coin: 0 or 1.
    pub fn coin(&mut self) -> usize {
        (self.main.next_u64() >> 63) as usize
    }

    /// A standard normal draw.
    fn gaussian(&mut self) -> f64 {
        StandardNormal.sample(&mut self.main)
    }

    /// Fills `out` with standard normal draws from the noise generator.
    fn noise_gaussians(&mut self, out: &mut [f64]) {
        for v in out {
            *v = StandardNormal.sample(&mut self.noise);
        }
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
/// clipped to zero. Returns the amounts added per species (M·µm²), clipping included.
///
/// The interior is taken as runs of consecutive interior sites along the rows, in site order; a run
/// of n sites draws 8n normals at once, channel by channel in the order of [`Kinetics::channels`],
/// each channel's n draws in site order. The propensities are mass-action monomials, so
/// √(r_j dt w) = √(k_j dt w) Π √c: five square roots per site instead of eight, the constant
/// factors once per step.
pub fn langevin_step(
    lattice: &Lattice,
    fields: &mut Fields,
    masks: &Masks,
    k: &Kinetics,
    dt: f64,
    w: f64,
    rng: &mut CellRng,
) -> [f64; 5] {
    let scale = |rate: f64| (rate * dt * w).sqrt();
    let amplitudes = [k.s1, k.s2, k.k1, k.k2, k.k3, k.rho1, k.rho2, k.rho3].map(scale);
    let mut added = [0.0; 5];
    let mut normals = Vec::new();
    let span = masks.span.clone();
    for (start, end) in interior_runs(&masks.inside[span.clone()]) {
        let sites = span.start + start..span.start + end;
        normals.resize(8 * sites.len(), 0.0);
        rng.noise_gaussians(&mut normals);
        let moved = kick(&amplitudes, fields.c.each_mut().map(|c| &mut c[sites.clone()]), &normals);
        for (a, m) in added.iter_mut().zip(moved) {
            *a += m * lattice.dx * lattice.dx;
        }
    }
    added
}

/// Kicks one run of sites (`c`, the species' columns over it) with the normals `n` (8 per site,
/// channel by channel), `a` the channels' constant factors √(k_j dt w); returns the change of each
/// species' sum over the run, clipping included.
fn kick(a: &[f64; 8], c: [&mut [f64]; 5], n: &[f64]) -> [f64; 5] {
    let len = c[0].len();
    let z: [&[f64]; 8] = std::array::from_fn(|j| &n[j * len..(j + 1) * len]);
    let mut c = c;
    let mut moved = [0.0; 5];
    for s in 0..len {
        let [r1, r2, g1, g2, g0] = c.each_ref().map(|col| col[s].max(0.0).sqrt());
        let [s1, s2] = [a[0] * z[0][s], a[1] * z[1][s]];
        let [a1, a2] = [a[2] * r1 * g1 * z[2][s], a[3] * r2 * g2 * z[3][s]];
        let ann = a[4] * g1 * g2 * z[4][s];
        let [d1, d2, d0] = [a[5] * g1 * z[5][s], a[6] * g2 * z[6][s], a[7] * g0 * z[7][s]];
        let kicks = [s1 - a1, s2 - a2, a1 - ann - d1, a2 - ann - d2, 2.0 * ann - d0];
        for ((col, d), m) in c.iter_mut().zip(kicks).zip(&mut moved) {
            let old = col[s];
            col[s] = (old + d).max(0.0);
            *m += col[s] - old;
        }
    }
    moved
}

/// The maximal runs [start, end) of interior sites (`inside` > 0), in site order.
fn interior_runs(inside: &[f64]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut i = 0;
    std::iter::from_fn(move || {
        let start = i + inside[i..].iter().position(|&m| m > 0.0)?;
        let len = inside[start..].iter().position(|&m| m <= 0.0).unwrap_or(inside.len() - start);
        i = start + len;
        Some((start, i))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With given normals, a site's kick is Σ_j ν_j √(r_j dt w) z_j over [`Kinetics::channels`],
    /// channel by channel, and the clipped change is what the kick returns.
    #[test]
    fn a_kick_is_the_sum_of_the_channels_kicks() {
        let k = Kinetics {
            k1: 1.9,
            k2: 1.9,
            k3: 0.5,
            rho1: 0.1,
            rho2: 0.1,
            rho3: 0.1,
            s1: 0.2,
            s2: 0.2,
        };
        let (dt, w) = (0.01, 1e-3);
        let a = [k.s1, k.s2, k.k1, k.k2, k.k3, k.rho1, k.rho2, k.rho3].map(|r| (r * dt * w).sqrt());
        let sites = [[0.3, 0.25, 0.6, 0.45, 0.2], [0.1, 0.4, 0.05, 0.8, 1.0]];
        let n: Vec<f64> = (0..16).map(|i| ((i * 7 % 11) as f64 - 5.0) / 3.0).collect();
        let mut cols: [Vec<f64>; 5] = std::array::from_fn(|z| sites.iter().map(|c| c[z]).collect());
        let moved = kick(&a, cols.each_mut().map(|c| &mut c[..]), &n);
        let mut total = [0.0; 5];
        for (s, c) in sites.iter().enumerate() {
            let mut want = *c;
            for (j, (rate, nu)) in k.channels(*c).into_iter().enumerate() {
                for z in 0..5 {
                    want[z] += nu[z] * (rate * dt * w).sqrt() * n[j * 2 + s];
                }
            }
            for z in 0..5 {
                let want = want[z].max(0.0);
                assert!(
                    (cols[z][s] - want).abs() < 1e-15,
                    "site {s}, species {z}: {} against {want}",
                    cols[z][s]
                );
                total[z] += want - c[z];
            }
        }
        for z in 0..5 {
            assert!((moved[z] - total[z]).abs() < 1e-15, "species {z}");
        }
    }
}
