//! The fused reaction-diffusion-transport kernel: one explicit Euler step of eqs. 8-14 over a lattice.
//!
//! For every site, in one pass over structure-of-arrays storage:
//! c' = c + dt [ D/dx² Σ_faces w (c_nb − c) + (h/dx) w_m (c_bath − c) + inside · rates(c) ].
//! Exterior sites have all weights zero, so they keep their (bath) values without a branch. Rows are
//! cut into equal-length slices so that the inner loop has no bounds checks and vectorizes.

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
pub fn step(
    lattice: &Lattice,
    masks: &Masks,
    k: &Coefficients,
    dt: f64,
    cur: &Fields,
    next: &mut Fields,
) {
    let nx = lattice.nx;
    let m = nx - 2;
    for row in 1..lattice.ny - 1 {
        let b = row * nx + 1;
        let span = |v, off| window(v, b, off, m);
        let ins = span(&masks.inside, 0);
        let mem = span(&masks.membrane, 0);
        let we = span(&masks.east, 0);
        let ww = span(&masks.east, -1);
        let wn = span(&masks.north, 0);
        let ws = span(&masks.north, -(nx as isize));
        let win = cur.c.each_ref().map(|v| {
            [
                span(v, 0),
                span(v, 1),
                span(v, -1),
                span(v, nx as isize),
                span(v, -(nx as isize)),
            ]
        });
        let out = next.c.each_mut().map(|v| &mut v[b..b + m]);
        for i in 0..m {
            let c = win.map(|w| w[0][i]);
            let r = k.kinetics.rates(c);
            let faces = [we[i], ww[i], wn[i], ws[i]];
            for z in 0..5 {
                let w = &win[z];
                let lap = face_sum(c[z], [w[1][i], w[2][i], w[3][i], w[4][i]], faces);
                let dc = k.diffusion[z] * lap
                    + inflow(k.permeation[z], mem[i], k.bath[z], c[z])
                    + ins[i] * r[z];
                out[z][i] = c[z] + dt * dc;
            }
        }
    }
}

/// The `len` values of `v` starting at `base + offset`.
#[inline(always)]
fn window(v: &[f64], base: usize, offset: isize, len: usize) -> &[f64] {
    let s = base.wrapping_add_signed(offset);
    &v[s..s + len]
}
