//! The fused reaction-diffusion-transport kernel: one explicit Euler step of eqs. 8-14 over a
//! lattice.
//!
//! For every site, in one pass over structure-of-arrays storage: c' = c + dt [ D/dx² Σ_faces w
//! (c_nb − c) + E (c_bath − c) + C c_bath + inside · rates(c) ], with E and C the membrane site's
//! exchange and convective coefficients (eqs. 13 and 18, [`crate::physics::transport::Exchange`]).
//! Exterior sites have all weights zero, so they keep their (bath) values without a branch. The
//! lattice is swept as flat chunks of equal-length slices, so that the inner loops have no bounds
//! checks and vectorize.

use crate::physics::diffusion::face_sum;
use crate::physics::fields::Fields;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::reactions::Kinetics;
use crate::physics::simd::multiversion;
use crate::physics::transport::{membrane_inflow, Exchange};

/// Everything the kernel needs besides the fields and masks; built once per cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// D/dx², s⁻¹.
    pub diffusion: [f64; 5],
    /// h/dx, s⁻¹.
    pub permeation: [f64; 5],
    /// Exterior concentrations, M.
    pub bath: [f64; 5],
    pub kinetics: Kinetics,
}

/// Advances `cur` by `dt` into `next`. Both must have the lattice's size, and `next` must already
/// equal `cur` outside [`Masks::span`]: those rows are exterior and are neither written nor read
/// for an update. (The pipeline keeps its two buffers equal there by copying after every
/// re-classification, once per membrane step rather than once per chemistry step.)
///
/// The rows from the first with an interior site to the last ([`Masks::span`]) are swept as one
/// flat range (the exterior sites inside it have all weights zero and keep their values exactly),
/// in chunks of [`CHUNK`] sites. On the lattices of real cells the margin rows are a third or more
/// of the sites, so this skips as much work. The result is that of sweeping every row, except that
/// a non-finite value no longer spreads (0 × ∞) into the margin rows. The span is whole rows so
/// that chunks start at a row's start, as on the full lattice: starting at the first interior site
/// measured 10-25% slower on the 64×64 and 128×128 benchmark lattices. Each chunk is done in two
/// vectorizable passes: the reaction rates of all five species into a chunk buffer, then per
/// species the face sums, membrane inflow and Euler update. (One pass over all five species per
/// site was measured 3× slower: too many streams to vectorize.) The update is written with fused
/// multiply-adds (`mul_add`, one rounding each). On x86-64 CPUs with AVX-512 or AVX2 and FMA the
/// same code is compiled for wider vectors and chosen at run time; elsewhere `mul_add` is still a
/// fused operation (in software on x86-64 CPUs without FMA, which are slow but rare), so results
/// are bitwise identical on every CPU.
pub fn step(
    lattice: &Lattice,
    masks: &Masks,
    ex: &Exchange,
    k: &Coefficients,
    dt: f64,
    cur: &Fields,
    next: &mut Fields,
) {
    RATES.with_borrow_mut(|rates| step_with(lattice, masks, ex, k, dt, cur, next, rates))
}

multiversion! {
    /// [`step`] with a given chunk buffer.
    fn step_with / step_portable, step_avx2, step_avx512(lattice: &Lattice, masks: &Masks, ex: &Exchange, k: &Coefficients, dt: f64, cur: &Fields, next: &mut Fields, rates: &mut Rates) {
        sweep(lattice, masks, ex, k, dt, cur, next, rates)
    }
}

/// The reaction rates of one chunk, per species.
type Rates = [[f64; CHUNK]; 5];

thread_local! {
    /// Kept per thread rather than zeroed on the stack at every step (about 8% of the kernel's time
    /// on the ~200-site lattices of real cells).
    static RATES: std::cell::RefCell<Box<Rates>> = std::cell::RefCell::new(Box::new([[0.0; CHUNK]; 5]));
}

/// Sites per chunk: the five rate buffers (10 KiB) stay in L1 alongside the rows being read.
const CHUNK: usize = 256;

#[inline(always)]
fn sweep(
    lattice: &Lattice,
    masks: &Masks,
    ex: &Exchange,
    k: &Coefficients,
    dt: f64,
    cur: &Fields,
    next: &mut Fields,
    rates: &mut Rates,
) {
    let nx = lattice.nx;
    let (mut b, end) = (masks.span.start, masks.span.end);
    while b < end {
        let m = CHUNK.min(end - b);
        let span = |v, off| window(v, b, off, m);
        reaction_chunk(
            &k.kinetics,
            cur.c.each_ref().map(|v| span(v, 0)),
            span(&masks.inside, 0),
            rates,
        );
        let faces = [
            span(&masks.east, 0),
            span(&masks.east, -1),
            span(&masks.north, 0),
            span(&masks.north, -(nx as isize)),
        ];
        for z in 0..5 {
            let v = &cur.c[z];
            let nb = [span(v, 1), span(v, -1), span(v, nx as isize), span(v, -(nx as isize))];
            let rule = Update { d: k.diffusion[z], bath: k.bath[z], dt };
            let membrane = [span(&ex.exchange[z], 0), span(&ex.carried[z], 0)];
            rule.apply(span(v, 0), nb, faces, membrane, &rates[z][..m], &mut next.c[z][b..b + m]);
        }
        b += m;
    }
}

/// Reaction rates of one chunk, masked to the interior, into `out`.
#[inline(always)]
fn reaction_chunk(kin: &Kinetics, c: [&[f64]; 5], ins: &[f64], out: &mut Rates) {
    let m = ins.len();
    let [c0, c1, c2, c3, c4] = c.map(|v| &v[..m]);
    let [o0, o1, o2, o3, o4] = out.each_mut().map(|v| &mut v[..m]);
    for i in 0..m {
        let r = kin.rates([c0[i], c1[i], c2[i], c3[i], c4[i]]);
        let w = ins[i];
        o0[i] = w * r[0];
        o1[i] = w * r[1];
        o2[i] = w * r[2];
        o3[i] = w * r[3];
        o4[i] = w * r[4];
    }
}

/// The Euler update of one species along one chunk.
struct Update {
    d: f64,
    bath: f64,
    dt: f64,
}

impl Update {
    #[inline(always)]
    fn apply(
        &self,
        c: &[f64],
        nb: [&[f64]; 4],
        faces: [&[f64]; 4],
        membrane: [&[f64]; 2],
        rate: &[f64],
        out: &mut [f64],
    ) {
        let m = out.len();
        let (c, rate) = (&c[..m], &rate[..m]);
        let [ex, carried] = membrane.map(|v| &v[..m]);
        let [e, w, n, s] = nb.map(|v| &v[..m]);
        let [fe, fw, fn_, fs] = faces.map(|v| &v[..m]);
        for i in 0..m {
            let x = c[i];
            let lap = face_sum(x, [e[i], w[i], n[i], s[i]], [fe[i], fw[i], fn_[i], fs[i]]);
            // D lap + membrane inflow (eq. 18) + rate, fused.
            let src =
                self.d.mul_add(lap, membrane_inflow(ex[i], carried[i], self.bath, x, rate[i]));
            out[i] = self.dt.mul_add(src, x);
        }
    }
}

/// The `len` values of `v` starting at `base + offset`.
#[inline(always)]
fn window(v: &[f64], base: usize, offset: isize, len: usize) -> &[f64] {
    let s = base.wrapping_add_signed(offset);
    &v[s..s + len]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::contour::Contour;

    /// A disc on a lattice of several chunks, with water flowing through its membrane, and fields
    /// that differ at every site.
    fn case() -> (Lattice, Masks, Exchange, Coefficients, Fields) {
        let disc = Contour::circle(0.0, 0.0, 3.1, 0.3);
        let lattice = Lattice::around(&disc, 0.25, 1.0);
        assert!(lattice.sites() > 3 * CHUNK, "{} sites", lattice.sites());
        let masks = Masks::classify(&lattice, &disc);
        let kinetics = Kinetics {
            k1: 1.0,
            k2: 1.2,
            k3: 0.5,
            rho1: 0.1,
            rho2: 0.1,
            rho3: 0.05,
            s1: 0.3,
            s2: 0.3,
        };
        let k = Coefficients {
            diffusion: [8.0, 8.0, 0.4, 0.4, 4.0],
            permeation: [1.0, 1.0, 0.0, 0.0, 2.0],
            bath: [1.0, 1.0, 0.0, 0.0, 0.0],
            kinetics,
        };
        let c = std::array::from_fn(|z| {
            (0..lattice.sites())
                .map(|i| 0.5 + 0.3 * ((i * 7 + z * 13) % 17) as f64 / 17.0)
                .collect()
        });
        let jw: Vec<f64> = (0..disc.len()).map(|p| 0.05 * (p as f64).sin()).collect();
        let mut ex = Exchange::still(&masks, &k.permeation);
        ex.set_water(
            &lattice,
            &masks,
            &k.permeation,
            &[0.0, 0.2, 1.0, 1.0, 0.0],
            (&disc, &jw),
            0.1,
        );
        (lattice, masks, ex, k, Fields { c })
    }

    /// The chunked sweep equals the update written site by site from its four neighbours, bit for
    /// bit, on every site off the outer ring, whatever `next` held inside the interior's span; the
    /// outer ring and the margin rows outside the span keep their values.
    #[test]
    fn the_chunked_sweep_equals_the_site_by_site_update() {
        let (l, m, ex, k, cur) = case();
        assert!(
            m.span.start > 2 * l.nx && m.span.end < l.sites() - 2 * l.nx,
            "margin rows to skip"
        );
        let dt = 0.01;
        let mut swept = cur.clone();
        swept.c.iter_mut().for_each(|v| v[m.span.clone()].fill(f64::NAN));
        step(&l, &m, &ex, &k, dt, &cur, &mut swept);
        let nx = l.nx;
        for z in 0..5 {
            let c = &cur.c[z];
            for i in 0..l.sites() {
                let (x, y) = (i % nx, i / nx);
                let expected = if y == 0 || y + 1 == l.ny {
                    c[i]
                } else {
                    let r = m.inside[i] * k.kinetics.rates(std::array::from_fn(|s| cur.c[s][i]))[z];
                    let nb = [c[i + 1], c[i - 1], c[i + nx], c[i - nx]];
                    let w = [m.east[i], m.east[i - 1], m.north[i], m.north[i - nx]];
                    let src = k.diffusion[z].mul_add(
                        face_sum(c[i], nb, w),
                        membrane_inflow(ex.exchange[z][i], ex.carried[z][i], k.bath[z], c[i], r),
                    );
                    dt.mul_add(src, c[i])
                };
                assert_eq!(
                    swept.c[z][i].to_bits(),
                    expected.to_bits(),
                    "species {z} at site ({x}, {y})"
                );
            }
        }
        assert_ne!(swept, cur);
    }

    /// Each wide version this CPU runs gives the portable result bit for bit, and the dispatcher
    /// takes the widest (a CPU without AVX2 has none to compare: the test says so).
    #[test]
    fn every_vector_width_the_cpu_runs_equals_the_portable_step_bitwise() {
        let (l, m, ex, k, cur) = case();
        let run = |f: &dyn Fn(&mut Fields)| {
            let mut out = cur.clone();
            f(&mut out);
            out
        };
        let portable =
            run(&|o| step_portable(&l, &m, &ex, &k, 0.01, &cur, o, &mut [[0.0; CHUNK]; 5]));
        assert_eq!(run(&|o| step(&l, &m, &ex, &k, 0.01, &cur, o)), portable, "the dispatched step");
        #[cfg(target_arch = "x86_64")]
        {
            let (avx2, avx512) = crate::physics::simd::wide_support();
            if avx2 {
                // SAFETY: the CPU supports AVX2 and FMA (wide_support).
                let wide = run(&|o| unsafe {
                    step_avx2(&l, &m, &ex, &k, 0.01, &cur, o, &mut [[0.0; CHUNK]; 5])
                });
                assert_eq!(wide, portable, "AVX2");
            }
            if avx512 {
                // SAFETY: the CPU supports AVX-512F and FMA (wide_support).
                let wide = run(&|o| unsafe {
                    step_avx512(&l, &m, &ex, &k, 0.01, &cur, o, &mut [[0.0; CHUNK]; 5])
                });
                assert_eq!(wide, portable, "AVX-512");
            }
            println!("compared with the portable step: AVX2 {avx2}, AVX-512 {avx512}");
        }
    }
}
