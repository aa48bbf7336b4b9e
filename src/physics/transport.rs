//! Transport across the membrane (paper, eqs. 13 and 18-19; docs/model.md §3).
//!
//! Through a membrane of permeability h and reflection coefficient σ, crossed by the water flux Jw
//! (volume per unit length and time, positive inwards), the solute flux into the cell is Patlak's
//! solution of convection-diffusion across the membrane (eq. 18), with the Péclet number of eq. 19,
//! Pe = Jw (1 − σ) / h:
//!
//! J_in = h · Pe/(e^Pe − 1) · (c_out − c_in) + Jw (1 − σ) c_out,
//!
//! which is the same as J_in = Jw (1 − σ) (c_out − c_in e^−Pe)/(1 − e^−Pe), and as the form with
//! the convective term carrying c_in when Jw < 0. At Jw = 0 it is eq. 13's h·(c_out − c_in).
//!
//! On the lattice, an interior site i whose membrane faces have summed weight w_i
//! ([`crate::physics::lattice::Masks::membrane`]) gains (w_i/dx)·J_in per unit time. The water flux
//! at a site is the outward normal velocity of the nearest contour point in the last membrane step,
//! plus a uniform correction (a few % of the local values) that makes the lattice's membrane carry
//! exactly the step's area change: the enclosed area changes only by water crossing the membrane
//! (eq. 16), so Σ_i w_i dx Jw_i = dV/dt. A cell's first membrane step starts from Jw = 0. The
//! exterior is a well-mixed bath at fixed concentrations.

use serde::{Deserialize, Serialize};

use crate::physics::contour::Contour;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::species::PerSpecies;

/// h/dx for each species, s⁻¹.
pub fn rate_constants(h_um_s: &PerSpecies<f64>, dx: f64) -> [f64; 5] {
    h_um_s.to_array().map(|h| h / dx)
}

/// Pe/(e^Pe − 1) of eq. 18: 1 at Pe = 0 (the limit taken by its series, no 0/0), → 0 as Pe → ∞,
/// → −Pe as Pe → −∞.
pub fn peclet_factor(pe: f64) -> f64 {
    if pe.abs() < 1e-6 {
        1.0 - 0.5 * pe + pe * pe / 12.0
    } else {
        pe / pe.exp_m1()
    }
}

/// The coefficient of (c_out − c_in) in eq. 18, h·Pe/(e^Pe − 1), for permeability `h` and
/// convective velocity `u` = Jw (1 − σ) (both in the same unit; any common factor, such as 1/dx,
/// passes through). A species that does not permeate (h = 0) is carried by the water alone.
pub fn exchange_coefficient(h: f64, u: f64) -> f64 {
    if h > 0.0 {
        h * peclet_factor(u / h)
    } else {
        (-u).max(0.0)
    }
}

/// Inward solute flux through unit membrane length (eq. 18), M µm s⁻¹, for permeability `h`
/// (µm/s), reflection `sigma`, inward water flux `jw` (µm/s) and the two concentrations (M).
pub fn solute_inflow(h: f64, sigma: f64, jw: f64, c_out: f64, c_in: f64) -> f64 {
    let u = jw * (1.0 - sigma);
    exchange_coefficient(h, u) * (c_out - c_in) + u * c_out
}

/// The per-site membrane coefficients of one cell, s⁻¹: site i gains
/// `exchange[z][i]·(c_bath − c_i) + carried[z][i]·c_bath` per unit time. Derived from the masks and
/// the water flux; not part of the cell's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Exchange {
    pub exchange: [Vec<f64>; 5],
    pub carried: [Vec<f64>; 5],
}

/// `rest` plus the membrane term of a site (eq. 18 on the lattice), M/s: `exchange`·(c_bath − c) +
/// `carried`·c_bath, in fused multiply-adds. The kernel's form, and the budget's.
#[inline(always)]
pub fn membrane_inflow(exchange: f64, carried: f64, bath: f64, c: f64, rest: f64) -> f64 {
    exchange.mul_add(bath - c, carried.mul_add(bath, rest))
}

impl Exchange {
    /// The inflow into site `i` of species `z` at concentration `c` against the bath, M/s.
    pub fn inflow(&self, z: usize, i: usize, bath: f64, c: f64) -> f64 {
        membrane_inflow(self.exchange[z][i], self.carried[z][i], bath, c, 0.0)
    }

    /// No water flow: eq. 13, (h/dx)·w at every site.
    pub fn still(masks: &Masks, h_over_dx: &[f64; 5]) -> Exchange {
        let mut ex = Exchange { exchange: Default::default(), carried: Default::default() };
        ex.set_still(masks, h_over_dx);
        ex
    }

    /// [`Exchange::still`] in place, reusing the buffers.
    pub fn set_still(&mut self, masks: &Masks, h_over_dx: &[f64; 5]) {
        let n = masks.membrane.len();
        for (z, (e, c)) in self.exchange.iter_mut().zip(&mut self.carried).enumerate() {
            e.resize(n, 0.0);
            for (e, &w) in e.iter_mut().zip(&masks.membrane) {
                *e = h_over_dx[z] * w;
            }
            c.resize(n, 0.0);
            c.fill(0.0);
        }
    }

    /// In place: water flux `jw` (µm/s, inwards) at the points of `contour`, each membrane site
    /// taking the value of its nearest point, shifted uniformly so that the sites carry `area_rate`
    /// (µm²/s); `reflection` the σ of each species.
    pub fn set_water(
        &mut self,
        lattice: &Lattice,
        masks: &Masks,
        h_over_dx: &[f64; 5],
        reflection: &[f64; 5],
        (contour, jw): (&Contour, &[f64]),
        area_rate: f64,
    ) {
        self.set_still(masks, h_over_dx);
        let mut d2 = Vec::with_capacity(contour.len());
        let (mut carried, mut length) = (0.0, 0.0);
        // carried[0] holds each site's nearest-point flux until the second pass.
        for (i, &w) in masks.membrane.iter().enumerate().filter(|(_, &w)| w > 0.0) {
            let j = jw[nearest_point(contour, lattice.centre(i), &mut d2)];
            self.carried[0][i] = j;
            (carried, length) = (carried + w * j, length + w);
        }
        let shift = if length > 0.0 { (area_rate / lattice.dx - carried) / length } else { 0.0 };
        for (i, &w) in masks.membrane.iter().enumerate().filter(|(_, &w)| w > 0.0) {
            let q = (self.carried[0][i] + shift) / lattice.dx;
            for z in 0..5 {
                let u = q * (1.0 - reflection[z]);
                self.exchange[z][i] = w * exchange_coefficient(h_over_dx[z], u);
                self.carried[z][i] = w * u;
            }
        }
    }
}

/// Index of the point of `c` nearest to `p` (the first of equally near ones), with `d2` as scratch:
/// all squared distances, their minimum, then its first position (branch-free passes, which
/// vectorize, rather than a running comparison).
fn nearest_point(c: &Contour, p: (f64, f64), d2: &mut Vec<f64>) -> usize {
    d2.clear();
    d2.extend(c.x.iter().zip(&c.y).map(|(&x, &y)| (x - p.0) * (x - p.0) + (y - p.1) * (y - p.1)));
    let least = d2.iter().fold(f64::INFINITY, |m, &d| if d < m { d } else { m });
    d2.iter().position(|&d| d == least).unwrap_or(0)
}

/// The solute flux through the membrane (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SoluteFlux {
    /// Eqs. 18-19: h·Pe/(e^Pe − 1)·Δc plus the convective Jw(1 − σ)c, with the water flux of
    /// the moving membrane.
    Patlak,
    /// Eq. 13: h·Δc, as if no water crossed.
    Diffusive,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A circle with a uniform inward water flux: every membrane site gets it, the uniform
    /// correction that makes the sites carry the area rate exactly being only the lattice's error
    /// in the membrane length.
    #[test]
    fn a_uniform_water_flux_reaches_every_membrane_site() {
        let (r, jw) = (2.0, 0.1);
        let c = Contour::circle(0.0, 0.0, r, 0.25);
        let lat = Lattice::around(&c, 0.5, 1.0);
        let masks = Masks::classify(&lat, &c);
        let h = [0.1, 0.1, 4e-5, 4e-5, 2.0];
        let flux = vec![jw; c.len()];
        let mut ex = Exchange::still(&masks, &h);
        ex.set_water(&lat, &masks, &h, &[0.0; 5], (&c, &flux), jw * std::f64::consts::TAU * r);
        let total: f64 = ex.carried[0].iter().sum::<f64>() * lat.dx * lat.dx;
        assert!((total - jw * std::f64::consts::TAU * r).abs() < 1e-12);
        for (i, &w) in masks.membrane.iter().enumerate().filter(|(_, &w)| w > 0.0) {
            let site = ex.carried[0][i] * lat.dx / w;
            assert!((site / jw - 1.0).abs() < 0.05, "site {i}: Jw {site} against {jw}");
            let pe = jw / (h[4] * lat.dx);
            assert!((ex.exchange[4][i] / (w * h[4] * peclet_factor(pe)) - 1.0).abs() < 0.05);
        }
    }

    #[test]
    fn the_peclet_factor_is_smooth_through_zero_and_has_its_limits() {
        assert_eq!(peclet_factor(0.0), 1.0);
        for pe in [1e-9_f64, -1e-9, 1e-7, -1e-7, 2e-6, -2e-6, 1e-3, -1e-3] {
            let exact = pe / pe.exp_m1();
            assert!(
                (peclet_factor(pe) - exact).abs() < 1e-15,
                "Pe = {pe}: {} vs {exact}",
                peclet_factor(pe)
            );
        }
        assert!(
            (peclet_factor(1e-6 * (1.0 + 1e-12)) - peclet_factor(1e-6 * (1.0 - 1e-12))).abs()
                < 1e-15
        );
        assert_eq!(peclet_factor(800.0), 0.0);
        assert!((peclet_factor(-800.0) - 800.0).abs() < 1e-12);
        assert!((peclet_factor(1.0) - 1.0 / (std::f64::consts::E - 1.0)).abs() < 1e-15);
    }

    /// Eq. 18 as Patlak wrote it, Jw(1 − σ)(c_out − c_in e^−Pe)/(1 − e^−Pe), at chosen Péclet
    /// numbers of both signs, and its limits: h·Δc at Jw = 0, pure convection of the upstream
    /// concentration when h = 0.
    #[test]
    fn the_flux_is_patlaks_closed_form() {
        let (h, cout, cin) = (0.05, 0.2, 0.7);
        for sigma in [0.0, 0.3, 0.9] {
            for pe in [-20.0_f64, -3.0, -0.5, 0.01, 0.5, 3.0, 20.0] {
                let jw = pe * h / (1.0 - sigma);
                let u = jw * (1.0 - sigma);
                let patlak = u * (cout - cin * (-pe).exp()) / (1.0 - (-pe).exp());
                let ours = solute_inflow(h, sigma, jw, cout, cin);
                assert!(
                    (ours - patlak).abs() < 1e-12 * patlak.abs().max(1e-3),
                    "σ {sigma}, Pe {pe}: {ours} vs {patlak}"
                );
            }
        }
        assert_eq!(solute_inflow(h, 0.0, 0.0, cout, cin), h * (cout - cin));
        assert_eq!(solute_inflow(h, 1.0, 0.3, cout, cin), h * (cout - cin));
        assert_eq!(solute_inflow(0.0, 0.0, 0.3, cout, cin), 0.3 * cout);
        assert!((solute_inflow(0.0, 0.0, -0.3, cout, cin) + 0.3 * cin).abs() < 1e-15);
    }

    /// The reference problem behind eq. 18: steady convection-diffusion across a membrane of
    /// thickness δ (x = 0 inside, x = δ outside) with the water entering at speed u:
    /// D c'' + u c' = 0, c(0) = c_in, c(δ) = c_out, solved by central finite differences on a fine
    /// grid. Its inward flux D c' + u c, with h = D/δ, is eq. 18.
    #[test]
    fn eq_18_is_the_steady_convection_diffusion_flux_through_the_membrane() {
        let (d, delta, cin, cout) = (2.0, 0.1, 0.7, 0.2);
        let h = d / delta;
        for u in [-60.0, -5.0, 5.0, 60.0] {
            let n = 4000;
            let dz = delta / n as f64;
            let (a, b, cc) = (
                d / (dz * dz) - u / (2.0 * dz),
                -2.0 * d / (dz * dz),
                d / (dz * dz) + u / (2.0 * dz),
            );
            let m = n - 1;
            let mut rhs = vec![0.0; m];
            rhs[0] -= a * cin;
            rhs[m - 1] -= cc * cout;
            let (mut cp, mut dp) = (vec![0.0; m], vec![0.0; m]);
            cp[0] = cc / b;
            dp[0] = rhs[0] / b;
            for k in 1..m {
                let den = b - a * cp[k - 1];
                cp[k] = cc / den;
                dp[k] = (rhs[k] - a * dp[k - 1]) / den;
            }
            let mut c = vec![0.0; m];
            c[m - 1] = dp[m - 1];
            for k in (0..m - 1).rev() {
                c[k] = dp[k] - cp[k] * c[k + 1];
            }
            // Inward flux (towards x = 0) at the middle face: D c' + u c.
            let k = m / 2;
            let flux = d * (c[k + 1] - c[k]) / dz + u * 0.5 * (c[k] + c[k + 1]);
            let eq18 = solute_inflow(h, 0.0, u, cout, cin);
            assert!(
                (flux - eq18).abs() < 1e-5 * eq18.abs(),
                "u = {u}: finite differences {flux}, eq. 18 {eq18}"
            );
        }
    }
}
