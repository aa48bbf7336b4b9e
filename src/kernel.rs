//! The fused reaction-diffusion-transport kernel: one explicit Euler step of eqs. 8-14 over a lattice.
//!
//! For every site, in one pass over structure-of-arrays storage:
//! c' = c + dt [ D/dx² Σ_faces w (c_nb − c) + (h/dx) w_m (c_bath − c) + inside · rates(c) ].
//! Exterior sites have all weights zero, so they keep their (bath) values without a branch. Rows are
//! cut into equal-length slices so that the inner loops have no bounds checks and vectorize.

use crate::diffusion::face_sum;
use crate::fields::Fields;
use crate::lattice::{Lattice, Masks};
use crate::reactions::Kinetics;
use crate::transport::inflow;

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

/// Advances `cur` by `dt` into `next`. Both must have the lattice's size; the outer ring of `next`
/// must already equal that of `cur` (it is never written).
///
/// Each row is done in two vectorizable passes: the reaction rates of all five species into a row
/// buffer, then per species the face sums, membrane inflow and Euler update. (One pass over all
/// five species per site was measured 3× slower: too many streams to vectorize.) On x86-64 CPUs
/// with AVX2 the same code is compiled for 256-bit vectors and chosen at run time; the arithmetic
/// is the same operation for operation (no fused multiply-add), so results are bitwise identical.
pub fn step(lattice: &Lattice, masks: &Masks, k: &Coefficients, dt: f64, cur: &Fields, next: &mut Fields) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { step_avx2(lattice, masks, k, dt, cur, next) };
    }
    step_portable(lattice, masks, k, dt, cur, next)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn step_avx2(lattice: &Lattice, masks: &Masks, k: &Coefficients, dt: f64, cur: &Fields, next: &mut Fields) {
    step_portable(lattice, masks, k, dt, cur, next)
}

#[inline(always)]
fn step_portable(lattice: &Lattice, masks: &Masks, k: &Coefficients, dt: f64, cur: &Fields, next: &mut Fields) {
    let nx = lattice.nx;
    let m = nx - 2;
    let mut rates = [vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]];
    for row in 1..lattice.ny - 1 {
        let b = row * nx + 1;
        let span = |v, off| window(v, b, off, m);
        let ins = span(&masks.inside, 0);
        reaction_row(&k.kinetics, cur.c.each_ref().map(|v| span(v, 0)), ins, &mut rates);
        let mem = span(&masks.membrane, 0);
        let faces =
            [span(&masks.east, 0), span(&masks.east, -1), span(&masks.north, 0), span(&masks.north, -(nx as isize))];
        for z in 0..5 {
            let v = &cur.c[z];
            let nb = [span(v, 1), span(v, -1), span(v, nx as isize), span(v, -(nx as isize))];
            let rule = Update { d: k.diffusion[z], h: k.permeation[z], bath: k.bath[z], dt };
            rule.apply(span(v, 0), nb, faces, mem, &rates[z], &mut next.c[z][b..b + m]);
        }
    }
}

/// Reaction rates of one row, masked to the interior, into `out`.
#[inline(always)]
fn reaction_row(kin: &Kinetics, c: [&[f64]; 5], ins: &[f64], out: &mut [Vec<f64>; 5]) {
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

/// The Euler update of one species along one row.
struct Update {
    d: f64,
    h: f64,
    bath: f64,
    dt: f64,
}

impl Update {
    #[inline(always)]
    fn apply(&self, c: &[f64], nb: [&[f64]; 4], faces: [&[f64]; 4], mem: &[f64], rate: &[f64], out: &mut [f64]) {
        let m = out.len();
        let (c, mem, rate) = (&c[..m], &mem[..m], &rate[..m]);
        let [e, w, n, s] = nb.map(|v| &v[..m]);
        let [fe, fw, fn_, fs] = faces.map(|v| &v[..m]);
        for i in 0..m {
            let lap = face_sum(c[i], [e[i], w[i], n[i], s[i]], [fe[i], fw[i], fn_[i], fs[i]]);
            out[i] = c[i] + self.dt * (self.d * lap + inflow(self.h, mem[i], self.bath, c[i]) + rate[i]);
        }
    }
}

/// The `len` values of `v` starting at `base + offset`.
#[inline(always)]
fn window(v: &[f64], base: usize, offset: isize, len: usize) -> &[f64] {
    let s = base.wrapping_add_signed(offset);
    &v[s..s + len]
}
