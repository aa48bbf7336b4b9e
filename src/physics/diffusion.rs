//! Finite-volume diffusion on the lattice (docs/model.md §3).
//!
//! An interior-interior face carries D (c_j − c_i)/dx² into site i; membrane faces carry no
//! diffusive flux (they carry the transmembrane flux of [`crate::physics::transport`] instead). The
//! kernel evaluates the 5-point sum of [`face_sum`] with the face masks of
//! [`crate::physics::lattice::Masks`].

use crate::physics::species::PerSpecies;

/// Σ over the four faces of site i of w_face (c_neighbour − c_i): the masked 5-point Laplacian
/// times dx². The face weights are 1.0 (diffusion face) or 0.0 (membrane or exterior face).
/// Evaluated with fused multiply-adds, south face first.
#[inline(always)]
pub fn face_sum(c: f64, [e, w, n, s]: [f64; 4], [we, ww, wn, ws]: [f64; 4]) -> f64 {
    we.mul_add(e - c, ww.mul_add(w - c, wn.mul_add(n - c, ws * (s - c))))
}

/// D/dx² for each species, s⁻¹.
pub fn rate_constants(d_um2_s: &PerSpecies<f64>, dx: f64) -> [f64; 5] {
    d_um2_s.to_array().map(|d| d / (dx * dx))
}

/// Largest explicit Euler step that keeps every site's self-coefficient non-negative:
/// dt < 1 / (4 max_z max(D_z/dx², h_z/dx)), which is dx²/(4 D_max) when diffusion dominates
/// (0.0104 s at the defaults).
pub fn explicit_dt_limit(dx: f64, d_um2_s: &PerSpecies<f64>, h_um_s: &PerSpecies<f64>) -> f64 {
    let worst = d_um2_s
        .to_array()
        .iter()
        .zip(h_um_s.to_array())
        .map(|(&d, h)| (d / (dx * dx)).max(h / dx))
        .fold(0.0, f64::max);
    if worst > 0.0 {
        1.0 / (4.0 * worst)
    } else {
        f64::INFINITY
    }
}
