//! Seeded randomness (docs/model.md §6): one stream per cell, derived from the run seed and the
//! cell id.
//!
//! The generator is ChaCha8 seeded from the run seed, with the cell id as its stream number, so a
//! cell's draws do not depend on which thread runs it or on any other cell. The chemical Langevin
//! noise, eight normal draws per site and step, has its own generator, four interleaved
//! xoshiro256++ streams ([`Xoshiro4`]) seeded from a far position of the same ChaCha8 stream: the
//! coin and the initial perturbation draw the same numbers with or without it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::physics::fields::Fields;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::reactions::Kinetics;
use crate::physics::simd::multiversion;
use crate::physics::xoshiro4::Xoshiro4;
use crate::physics::ziggurat;

/// The ChaCha8 word at which a cell's noise seed is read, far beyond any word its coin and
/// initial perturbation use (2⁶⁴ words).
const NOISE_SEED_WORD: u128 = 1 << 64;

/// The random streams of one cell, and the buffers of its noise draws.
#[derive(Debug, Clone)]
pub struct CellRng {
    main: ChaCha8Rng,
    noise: Xoshiro4,
    normals: Vec<f64>,
    draws: ziggurat::Scratch,
    /// The interior sites' concentrations, species by species, packed in site order.
    packed: [Vec<f64>; 5],
}

impl CellRng {
    pub fn new(run_seed: u64, cell_id: u64) -> CellRng {
        let mut main = ChaCha8Rng::seed_from_u64(run_seed);
        main.set_stream(cell_id);
        let mut seeder = main.clone();
        seeder.set_word_pos(NOISE_SEED_WORD);
        let mut seed = [0u8; 128];
        seeder.fill_bytes(&mut seed);
        CellRng {
            main,
            noise: Xoshiro4::from_seed(seed),
            normals: Vec::new(),
            draws: Default::default(),
            packed: Default::default(),
        }
    }

    /// A fair coin: 0 or 1.
    pub fn coin(&mut self) -> usize {
        (self.main.next_u64() >> 63) as usize
    }

    /// A standard normal draw.
    fn gaussian(&mut self) -> f64 {
        StandardNormal.sample(&mut self.main)
    }

    /// `n` standard normal draws from the noise generator ([`ziggurat::fill`]).
    fn noise_gaussians(&mut self, n: usize) {
        self.normals.resize(n, 0.0);
        ziggurat::fill(&mut self.noise, &mut self.normals, &mut self.draws);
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
/// channel j ([`Kinetics::channels`]) adds √(r_j · dt·w) N(0, 1) times its stoichiometry, with
/// `dt_w` the step times w = 1/Ω (M·s) and r_j evaluated on `fields`. A site whose concentration
/// would turn negative is clipped to zero. When `added` is given, the amounts added per species
/// (M·µm², clipping included) are added to it.
///
/// The step draws 8 normals per interior site at once, channel by channel in the order of
/// [`Kinetics::channels`], each channel's draws in site order. The propensities are mass-action
/// monomials, so √(r_j dt w) = √(k_j dt w) Π √c: five square roots per site instead of eight, the
/// constant factors once per step. The interior is packed into contiguous columns for the kick (its
/// rows are short, too short for vector code row by row) and written back.
pub fn langevin_step(
    lattice: &Lattice,
    fields: &mut Fields,
    masks: &Masks,
    k: &Kinetics,
    dt_w: f64,
    rng: &mut CellRng,
    added: Option<&mut [f64; 5]>,
) {
    let amplitudes =
        [k.s1, k.s2, k.k1, k.k2, k.k3, k.rho1, k.rho2, k.rho3].map(|r| (r * dt_w).sqrt());
    rng.noise_gaussians(8 * masks.interior);
    for (p, c) in rng.packed.iter_mut().zip(&fields.c) {
        p.clear();
        for sites in masks.runs.iter().cloned() {
            p.extend_from_slice(&c[sites]);
        }
    }
    let columns = rng.packed.each_mut().map(|p| &mut p[..]);
    match added {
        None => kick_fast(&amplitudes, columns, &rng.normals),
        Some(total) => {
            let moved = kick::<true>(&amplitudes, columns, &rng.normals);
            for (a, m) in total.iter_mut().zip(moved) {
                *a += m * lattice.dx * lattice.dx;
            }
        }
    }
    for (p, c) in rng.packed.iter().zip(&mut fields.c) {
        let mut from = 0;
        for sites in masks.runs.iter().cloned() {
            let n = sites.len();
            c[sites].copy_from_slice(&p[from..from + n]);
            from += n;
        }
    }
}

multiversion! {
    /// [`kick`] without the amounts, compiled for the widest vectors the CPU has.
    fn kick_fast / kick_portable, kick_avx2, kick_avx512(a: &[f64; 8], c: [&mut [f64]; 5], n: &[f64]) {
        kick::<false>(a, c, n);
    }
}

/// Kicks sites (`c`, the species' columns over them) with the normals `n` (8 per site, channel by
/// channel), `a` the channels' constant factors √(k_j dt w); returns, when `AMOUNTS`, the change of
/// each species' sum over the sites, clipping included (zero otherwise).
#[inline(always)]
fn kick<const AMOUNTS: bool>(a: &[f64; 8], c: [&mut [f64]; 5], n: &[f64]) -> [f64; 5] {
    let [r1c, r2c, g1c, g2c, g0c] = c;
    let len = r1c.len();
    let (r2c, g1c, g2c, g0c) = (&mut r2c[..len], &mut g1c[..len], &mut g2c[..len], &mut g0c[..len]);
    let z = |j: usize| &n[j * len..][..len];
    let (z0, z1, z2, z3, z4, z5, z6, z7) = (z(0), z(1), z(2), z(3), z(4), z(5), z(6), z(7));
    let mut moved = [0.0; 5];
    for s in 0..len {
        let old = [r1c[s], r2c[s], g1c[s], g2c[s], g0c[s]];
        let (r1, r2) = (old[0].max(0.0).sqrt(), old[1].max(0.0).sqrt());
        let (g1, g2, g0) = (old[2].max(0.0).sqrt(), old[3].max(0.0).sqrt(), old[4].max(0.0).sqrt());
        let (s1, s2) = (a[0] * z0[s], a[1] * z1[s]);
        let (a1, a2) = (a[2] * r1 * g1 * z2[s], a[3] * r2 * g2 * z3[s]);
        let ann = a[4] * g1 * g2 * z4[s];
        let (d1, d2, d0) = (a[5] * g1 * z5[s], a[6] * g2 * z6[s], a[7] * g0 * z7[s]);
        let new = [
            (old[0] + (s1 - a1)).max(0.0),
            (old[1] + (s2 - a2)).max(0.0),
            (old[2] + (a1 - ann - d1)).max(0.0),
            (old[3] + (a2 - ann - d2)).max(0.0),
            (old[4] + (2.0 * ann - d0)).max(0.0),
        ];
        (r1c[s], r2c[s], g1c[s], g2c[s], g0c[s]) = (new[0], new[1], new[2], new[3], new[4]);
        if AMOUNTS {
            for ((m, n), o) in moved.iter_mut().zip(new).zip(old) {
                *m += n - o;
            }
        }
    }
    moved
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each wide version of the kick this CPU runs gives the portable kick's bits, on sites some
    /// of which clip.
    #[test]
    fn every_vector_width_the_cpu_runs_kicks_as_the_portable_code() {
        let a = [3e-3, 2e-3, 4e-3, 5e-3, 1e-3, 2e-3, 3e-3, 1e-3];
        let len = 37;
        let cols: [Vec<f64>; 5] = std::array::from_fn(|z| {
            (0..len).map(|s| ((s * 7 + z * 3) % 11) as f64 * 1e-3).collect()
        });
        let n: Vec<f64> = (0..8 * len).map(|i| ((i * 13 % 17) as f64 - 8.0) / 2.0).collect();
        let kicked = |f: &dyn Fn([&mut [f64]; 5])| {
            let mut c = cols.clone();
            f(c.each_mut().map(|c| &mut c[..]));
            c
        };
        let portable = kicked(&|c| kick_portable(&a, c, &n));
        let zeros = |c: &[Vec<f64>; 5]| c.iter().flatten().filter(|&&v| v == 0.0).count();
        assert!(zeros(&portable) > zeros(&cols), "some sites clip");
        assert_eq!(kicked(&|c| kick_fast(&a, c, &n)), portable, "the dispatched kick");
        let audited = kicked(&|c| {
            kick::<true>(&a, c, &n);
        });
        assert_eq!(audited, portable, "the audited kick");
        #[cfg(target_arch = "x86_64")]
        {
            let (avx2, avx512) = crate::physics::simd::wide_support();
            if avx2 {
                // SAFETY: the CPU supports AVX2 and FMA (wide_support).
                assert_eq!(kicked(&|c| unsafe { kick_avx2(&a, c, &n) }), portable, "AVX2");
            }
            if avx512 {
                // SAFETY: the CPU supports AVX-512F and FMA (wide_support).
                assert_eq!(kicked(&|c| unsafe { kick_avx512(&a, c, &n) }), portable, "AVX-512");
            }
        }
    }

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
        let moved = kick::<true>(&a, cols.each_mut().map(|c| &mut c[..]), &n);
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
