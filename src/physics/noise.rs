//! Seeded randomness (docs/model.md §6): one stream per cell, derived from the run seed and the
//! cell id.
//!
//! The generator is ChaCha8 seeded from the run seed, with the cell id as its stream number, so a
//! cell's draws do not depend on which thread runs it or on any other cell. The chemical Langevin
//! noise, five normal draws per site and step, has its own generator, four interleaved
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
    /// The interior sites' concentrations, species by species, packed in site order and padded
    /// with zeros to a whole number of blocks of [`LANES`] sites.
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

    /// `n` standard normal draws from the noise generator ([`ziggurat::fill`]), followed by
    /// [`LANES`] slots that the kick's last block reads and discards.
    fn noise_gaussians(&mut self, n: usize) {
        self.normals.resize(n + LANES, 0.0);
        ziggurat::fill(&mut self.noise, &mut self.normals[..n], &mut self.draws);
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
/// channel j ([`Kinetics::channels`]) adds √(r_j · dt·w) N(0, 1) times its stoichiometry ν_j, with
/// `dt_w` the step times w = 1/Ω (M·s) and r_j evaluated on `fields`. A site whose concentration
/// would turn negative is clipped to zero. When `added` is given, the amounts added per species
/// (M·µm², clipping included) are added to it.
///
/// The eight channels' kicks sum to one Gaussian vector over the five species, of covariance
/// Σ_j ν_j ν_jᵀ r_j dt w. The step draws it as L y, L that matrix's Cholesky factor ([`factor`])
/// and y five standard normals per site: the same law as eight draws, from five. The draws of a
/// step are made at once, component by component, each component's draws in site order. The
/// interior is gathered into contiguous columns for the kick (its rows are short, too short for
/// vector code row by row), padded to whole blocks of [`LANES`] sites, and scattered back, site by
/// site.
pub fn langevin_step(
    lattice: &Lattice,
    fields: &mut Fields,
    masks: &Masks,
    k: &Kinetics,
    dt_w: f64,
    rng: &mut CellRng,
    added: Option<&mut [f64; 5]>,
) {
    let factors = channel_factors(k, dt_w);
    let sites = masks.sites.len();
    rng.noise_gaussians(5 * sites);
    gather(&fields.c, &masks.sites, &mut rng.packed);
    let columns = rng.packed.each_mut().map(|p| &mut p[..]);
    match added {
        None => kick_fast(&factors, columns, &rng.normals, sites),
        Some(total) => {
            let moved = kick::<true>(&factors, columns, &rng.normals, sites);
            for (a, m) in total.iter_mut().zip(moved) {
                *a += m * lattice.dx * lattice.dx;
            }
        }
    }
    scatter(&rng.packed, &masks.sites, &mut fields.c);
}

/// Packs the fields `c` at `sites` into the columns `packed`, padded with zeros to a whole number
/// of blocks of [`LANES`] sites.
fn gather(c: &[Vec<f64>; 5], sites: &[u32], packed: &mut [Vec<f64>; 5]) {
    for (p, c) in packed.iter_mut().zip(c) {
        p.resize(sites.len().next_multiple_of(LANES), 0.0);
        let (p, padding) = p.split_at_mut(sites.len());
        for (p, &i) in p.iter_mut().zip(sites) {
            *p = c[i as usize];
        }
        padding.fill(0.0);
    }
}

/// Writes the columns `packed` back to the fields `c` at `sites`.
fn scatter(packed: &[Vec<f64>; 5], sites: &[u32], c: &mut [Vec<f64>; 5]) {
    for (p, c) in packed.iter().zip(c) {
        for (&p, &i) in p.iter().zip(sites) {
            c[i as usize] = p;
        }
    }
}

/// The channels' constant factors k_j dt w, in the order of [`Kinetics::channels`]: each
/// channel's variance r_j dt w is its factor times its concentrations.
fn channel_factors(k: &Kinetics, dt_w: f64) -> [f64; 8] {
    [k.s1, k.s2, k.k1, k.k2, k.k3, k.rho1, k.rho2, k.rho3].map(|r| r * dt_w)
}

/// `n / d`, or 0 where `d` is 0 (the factor's entries below a zero pivot, whose numerators are
/// zero too).
#[inline(always)]
fn ratio(n: f64, d: f64) -> f64 {
    if d > 0.0 {
        n / d
    } else {
        0.0
    }
}

/// The lower Cholesky factor L of the kick's covariance Σ_j ν_j ν_jᵀ v_j at a site of
/// concentrations `c` (R1, R2, g1, g2, g0; a negative one counts as zero), v_j = r_j dt w its
/// channels' variances, `a` their constant factors ([`channel_factors`]): the entries (L11, L31,
/// L22, L42, L33, L43, L53, L44, L54, L55), the others zero. The covariance's sparsity (R1 meets only g1, R2 only g2) keeps L this sparse, and
/// every pivot is a sum of non-negative terms, so no cancellation: with t₁ = v_a1/L11², p = v_d1 +
/// v_s1 t₁, u = v_ann/L33², m = p u, t₂ = v_a2/L22², q = v_d2 + v_s2 t₂ and v = m/L44²,
/// L11² = v_s1 + v_a1, L22² = v_s2 + v_a2, L33² = p + v_ann, L44² = q + m, L55² = v_d0 + 4 q v.
#[inline(always)]
fn factor(a: &[f64; 8], c: [f64; 5]) -> [f64; 10] {
    let [r1, r2, g1, g2, g0] = c.map(|c| c.max(0.0));
    let (vs1, vs2) = (a[0], a[1]);
    let (va1, va2, vann) = (a[2] * r1 * g1, a[3] * r2 * g2, a[4] * g1 * g2);
    let (vd1, vd2, vd0) = (a[5] * g1, a[6] * g2, a[7] * g0);
    let c11 = vs1 + va1;
    let t1 = ratio(va1, c11);
    let c22 = vs2 + va2;
    let t2 = ratio(va2, c22);
    let p = vd1 + vs1 * t1;
    let c33 = p + vann;
    let u = ratio(vann, c33);
    let m = p * u;
    let q = vd2 + vs2 * t2;
    let c44 = q + m;
    let v = ratio(m, c44);
    let (l11, l22, l33, l44) = (c11.sqrt(), c22.sqrt(), c33.sqrt(), c44.sqrt());
    let l55 = (vd0 + 4.0 * q * v).sqrt();
    [l11, -t1 * l11, l22, -t2 * l22, l33, u * l33, -2.0 * u * l33, l44, -2.0 * v * l44, l55]
}

/// Sites per block of the kick: the packed interior is kicked [`LANES`] sites at a time, a block of
/// fixed size that the compiler vectorizes whole (one AVX-512 vector, two AVX2 ones), where a
/// trailing part block would run as scalar code.
const LANES: usize = 8;

multiversion! {
    /// [`kick`] without the amounts, compiled for the widest vectors the CPU has.
    fn kick_fast / kick_portable, kick_avx2, kick_avx512(a: &[f64; 8], c: [&mut [f64]; 5], n: &[f64], sites: usize) {
        kick::<false>(a, c, n, sites);
    }
}

/// Kicks `sites` sites (`c`, the species' columns over them, padded to whole blocks of [`LANES`])
/// by L y ([`factor`]), y the normals `n` (`sites` per component, component by component, then
/// [`LANES`] slots of slack), `a` the channels' constant factors k_j dt w; returns, when `AMOUNTS`,
/// the change of each species' sum over the sites, clipping included (zero otherwise). The
/// padding's lanes are kicked by whatever normals follow and mean nothing.
#[inline(always)]
fn kick<const AMOUNTS: bool>(
    a: &[f64; 8],
    mut c: [&mut [f64]; 5],
    n: &[f64],
    sites: usize,
) -> [f64; 5] {
    let mut moved = [0.0; 5];
    for first in (0..sites).step_by(LANES) {
        let old: [[f64; LANES]; 5] =
            std::array::from_fn(|z| c[z][first..][..LANES].try_into().expect("padded columns"));
        let y = std::array::from_fn(|z| n[z * sites + first..][..LANES].try_into().expect("slack"));
        let new = kick_lanes(a, &old, &y);
        for (c, new) in c.iter_mut().zip(&new) {
            c[first..][..LANES].copy_from_slice(new);
        }
        if AMOUNTS {
            for l in 0..LANES.min(sites - first) {
                for (m, (new, old)) in moved.iter_mut().zip(new.iter().zip(&old)) {
                    *m += new[l] - old[l];
                }
            }
        }
    }
    moved
}

/// One block's lanes `c` (species by species) kicked by L `y` ([`factor`]) and clipped at zero.
#[inline(always)]
fn kick_lanes(a: &[f64; 8], c: &[[f64; LANES]; 5], y: &[[f64; LANES]; 5]) -> [[f64; LANES]; 5] {
    let mut new = [[0.0; LANES]; 5];
    for s in 0..LANES {
        let old = [c[0][s], c[1][s], c[2][s], c[3][s], c[4][s]];
        let [l11, l31, l22, l42, l33, l43, l53, l44, l54, l55] = factor(a, old);
        let (y1, y2, y3, y4, y5) = (y[0][s], y[1][s], y[2][s], y[3][s], y[4][s]);
        new[0][s] = (old[0] + l11 * y1).max(0.0);
        new[1][s] = (old[1] + l22 * y2).max(0.0);
        new[2][s] = (old[2] + (l31 * y1 + l33 * y3)).max(0.0);
        new[3][s] = (old[3] + (l42 * y2 + l43 * y3 + l44 * y4)).max(0.0);
        new[4][s] = (old[4] + (l53 * y3 + l54 * y4 + l55 * y5)).max(0.0);
    }
    new
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each wide version of the kick this CPU runs gives the portable kick's bits, on sites some
    /// of which clip, with a part block at the end.
    #[test]
    fn every_vector_width_the_cpu_runs_kicks_as_the_portable_code() {
        let a = [9e-6, 4e-6, 16e-6, 25e-6, 1e-6, 4e-6, 9e-6, 1e-6];
        let len = 37;
        let cols: [Vec<f64>; 5] = std::array::from_fn(|z| {
            let mut c: Vec<f64> = (0..len).map(|s| ((s * 7 + z * 3) % 11) as f64 * 1e-3).collect();
            c.resize(len.next_multiple_of(LANES), 0.0);
            c
        });
        let n: Vec<f64> =
            (0..5 * len + LANES).map(|i| ((i * 13 % 17) as f64 - 8.0) / 2.0).collect();
        let kicked = |f: &dyn Fn([&mut [f64]; 5])| {
            let mut c = cols.clone();
            f(c.each_mut().map(|c| &mut c[..]));
            c.map(|c| c[..len].to_vec())
        };
        let portable = kicked(&|c| kick_portable(&a, c, &n, len));
        let bits = |c: &[Vec<f64>; 5]| c.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&portable), bits(&site_by_site(&a, &cols, &n, len)), "the formula's bits");
        let zeros = |c: &[Vec<f64>; 5]| c.iter().flatten().filter(|&&v| v == 0.0).count();
        assert!(zeros(&portable) > zeros(&cols.clone().map(|c| c[..len].to_vec())), "some clip");
        assert_eq!(kicked(&|c| kick_fast(&a, c, &n, len)), portable, "the dispatched kick");
        let audited = kicked(&|c| {
            kick::<true>(&a, c, &n, len);
        });
        assert_eq!(audited, portable, "the audited kick");
        #[cfg(target_arch = "x86_64")]
        {
            let (avx2, avx512) = crate::physics::simd::wide_support();
            if avx2 {
                // SAFETY: the CPU supports AVX2 and FMA (wide_support).
                assert_eq!(kicked(&|c| unsafe { kick_avx2(&a, c, &n, len) }), portable, "AVX2");
            }
            if avx512 {
                // SAFETY: the CPU supports AVX-512F and FMA (wide_support).
                let wide = kicked(&|c| unsafe { kick_avx512(&a, c, &n, len) });
                assert_eq!(wide, portable, "AVX-512");
            }
        }
    }

    /// The kick written site by site, the order of each sum as in [`kick_lanes`]: the reference
    /// for the blocks' bits.
    fn site_by_site(a: &[f64; 8], cols: &[Vec<f64>; 5], n: &[f64], len: usize) -> [Vec<f64>; 5] {
        let mut c = cols.clone().map(|c| c[..len].to_vec());
        for s in 0..len {
            let old = [c[0][s], c[1][s], c[2][s], c[3][s], c[4][s]];
            let [l11, l31, l22, l42, l33, l43, l53, l44, l54, l55] = factor(a, old);
            let y: [f64; 5] = std::array::from_fn(|j| n[j * len + s]);
            c[0][s] = (old[0] + l11 * y[0]).max(0.0);
            c[1][s] = (old[1] + l22 * y[1]).max(0.0);
            c[2][s] = (old[2] + (l31 * y[0] + l33 * y[2])).max(0.0);
            c[3][s] = (old[3] + (l42 * y[1] + l43 * y[2] + l44 * y[3])).max(0.0);
            c[4][s] = (old[4] + (l53 * y[2] + l54 * y[3] + l55 * y[4])).max(0.0);
        }
        c
    }

    /// Kinetics with every channel on, and sites where channels vanish: no morphogen, no
    /// precursor, nothing at all, and with the sources off.
    fn kinetics() -> Kinetics {
        Kinetics { k1: 1.9, k2: 1.7, k3: 0.5, rho1: 0.1, rho2: 0.2, rho3: 0.3, s1: 0.2, s2: 0.25 }
    }

    const SITES: [[f64; 5]; 6] = [
        [0.3, 0.25, 0.6, 0.45, 0.2],
        [0.1, 0.4, 0.05, 0.8, 1.0],
        [0.3, 0.25, 0.0, 0.45, 0.2],
        [0.0, 0.0, 0.6, 0.45, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0],
        [2.0, 1e-9, 3.0, 1e-12, 5.0],
    ];

    /// L as a 5 × 5 matrix.
    fn matrix(l: [f64; 10]) -> [[f64; 5]; 5] {
        let [l11, l31, l22, l42, l33, l43, l53, l44, l54, l55] = l;
        [
            [l11, 0.0, 0.0, 0.0, 0.0],
            [0.0, l22, 0.0, 0.0, 0.0],
            [l31, 0.0, l33, 0.0, 0.0],
            [0.0, l42, l43, l44, 0.0],
            [0.0, 0.0, l53, l54, l55],
        ]
    }

    /// L Lᵀ is the covariance of the eight channels' kicks, Σ_j ν_j ν_jᵀ r_j dt w, at sites with
    /// every channel on and at sites where some vanish (zero pivots included); L is finite.
    #[test]
    fn the_factor_carries_the_eight_channels_covariance() {
        for sources in [true, false] {
            let mut k = kinetics();
            if !sources {
                (k.s1, k.s2) = (0.0, 0.0);
            }
            let dt_w = 0.01 * 1e-3;
            let a = channel_factors(&k, dt_w);
            for c in SITES {
                let l = matrix(factor(&a, c));
                let mut want = [[0.0; 5]; 5];
                for (rate, nu) in k.channels(c) {
                    for a in 0..5 {
                        for b in 0..5 {
                            want[a][b] += nu[a] * nu[b] * rate * dt_w;
                        }
                    }
                }
                let (negative, zero) =
                    ([c[0], -c[1] - 0.1, c[2], -1.0, c[4]], [c[0], 0.0, c[2], 0.0, c[4]]);
                assert_eq!(factor(&a, negative), factor(&a, zero), "a negative one counts as zero");
                let scale = (0..5).map(|a| want[a][a]).fold(0.0, f64::max);
                for a in 0..5 {
                    for b in 0..5 {
                        let got: f64 = (0..5).map(|j| l[a][j] * l[b][j]).sum();
                        assert!(l[a][b].is_finite(), "site {c:?}: L[{a}][{b}] = {}", l[a][b]);
                        assert!(
                            (got - want[a][b]).abs() <= 1e-14 * scale,
                            "sources {sources}, site {c:?}, ({a}, {b}): {got:e} against {:e}",
                            want[a][b]
                        );
                    }
                }
            }
        }
    }

    /// With given normals y, a site's kick is L y clipped at zero, and the clipped change is what
    /// the kick returns: the padding's lanes are not counted.
    #[test]
    fn a_kick_is_the_factor_times_the_normals() {
        let a = channel_factors(&kinetics(), 0.01 * 1e-3);
        let len = SITES.len();
        let n: Vec<f64> = (0..5 * len + LANES).map(|i| ((i * 7 % 11) as f64 - 5.0) / 3.0).collect();
        let mut cols: [Vec<f64>; 5] = std::array::from_fn(|z| {
            let mut c: Vec<f64> = SITES.iter().map(|c| c[z]).collect();
            c.resize(len.next_multiple_of(LANES), 0.0);
            c
        });
        let moved = kick::<true>(&a, cols.each_mut().map(|c| &mut c[..]), &n, len);
        let mut total = [0.0; 5];
        for (s, c) in SITES.iter().enumerate() {
            let l = matrix(factor(&a, *c));
            for z in 0..5 {
                let kick: f64 = (0..5).map(|j| l[z][j] * n[j * len + s]).sum();
                let want = (c[z] + kick).max(0.0);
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
