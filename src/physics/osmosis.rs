//! Osmotic pressure at the membrane (paper, eq. 17 and eqs. 20-21; docs/model.md §4).
//!
//! P_osm = RT Σ_j w_j (c_j,in − c_j,out) at each characteristic point, with c_in the mean of the
//! interior sites near the point (by default the 3×3 block around its site) and c_out the bath,
//! plus an optional impermeant bath osmolyte (σ = 1). The weights w_j are the reflection
//! coefficients σ_j (eq. 17) or all 1 (eq. 21), by the scenario's `membrane.osmotic_sum`.

use crate::physics::contour::Contour;
use crate::physics::fields::Fields;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::species::PerSpecies;

/// Gas constant, J mol⁻¹ K⁻¹. RT/1000 converts M to Pa (2.27e6 Pa per M at 273 K).
pub const GAS_CONSTANT: f64 = 8.314_462_618;

/// RT in Pa per M at temperature `t_k`.
pub fn rt_pa_per_molar(t_k: f64) -> f64 {
    GAS_CONSTANT * t_k * 1000.0
}

/// Σ_j w_j c_j,out plus an impermeant bath osmolyte: the osmolarity the interior works against, M.
pub fn outside_osmolarity(weights: &PerSpecies<f64>, bath: &PerSpecies<f64>, osmolyte: f64) -> f64 {
    weights.to_array().iter().zip(bath.to_array()).map(|(s, b)| s * b).sum::<f64>() + osmolyte
}

/// How the osmotic pressure is read at the membrane: the species' weights, the osmolarity outside,
/// RT, and which interior sites around a contour point are averaged for its c_in.
#[derive(Debug, Clone, PartialEq)]
pub struct Osmometer {
    /// Weight of each species: σ (eq. 17) or 1 (eq. 21).
    pub weights: PerSpecies<f64>,
    /// Σ w c_out plus the impermeant bath osmolyte, M.
    pub outside: f64,
    /// RT, Pa per M.
    pub rt: f64,
    /// Offsets (di, dj) from the site holding a point of the sites averaged, row by row: those
    /// within the sampling radius.
    block: Vec<(isize, isize)>,
}

impl Osmometer {
    /// Averages the interior sites within `radius_sites` lattice spacings of the site holding a
    /// point (1.5: the 3×3 block).
    pub fn new(weights: PerSpecies<f64>, outside: f64, rt: f64, radius_sites: f64) -> Osmometer {
        let reach = radius_sites.floor() as isize;
        let block = (-reach..=reach)
            .flat_map(|dj| (-reach..=reach).map(move |di| (di, dj)))
            .filter(|&(di, dj)| ((di * di + dj * dj) as f64) <= radius_sites * radius_sites)
            .collect();
        Osmometer { weights, outside, rt, block }
    }

    /// Osmotic pressure at every point of the contour, Pa: NaN where no interior site is near.
    pub fn pressure(
        &self,
        lattice: &Lattice,
        masks: &Masks,
        fields: &Fields,
        contour: &Contour,
    ) -> Vec<f64> {
        let sigma = self.weights.to_array();
        let excess = |i: usize| -> f64 { sigma.iter().zip(&fields.c).map(|(s, c)| s * c[i]).sum() };
        (0..contour.len())
            .map(|k| {
                let Some(centre) = lattice.site_at(contour.x[k], contour.y[k]) else {
                    return f64::NAN;
                };
                let (ci, cj) = ((centre % lattice.nx) as isize, (centre / lattice.nx) as isize);
                let (mut sum, mut n) = (0.0, 0.0);
                for &(di, dj) in &self.block {
                    let (i, j) = (ci + di, cj + dj);
                    if i < 0 || j < 0 || i as usize >= lattice.nx || j as usize >= lattice.ny {
                        continue;
                    }
                    let idx = j as usize * lattice.nx + i as usize;
                    if masks.inside[idx] > 0.0 {
                        sum += excess(idx);
                        n += 1.0;
                    }
                }
                if n > 0.0 {
                    self.rt * (sum / n - self.outside)
                } else {
                    f64::NAN
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::species::PerSpecies;

    #[test]
    fn uniform_interior_gives_rt_sigma_delta_c() {
        let c = Contour::circle(0.0, 0.0, 2.0, 0.25);
        let lat = Lattice::around(&c, 0.5, 1.0);
        let masks = Masks::classify(&lat, &c);
        let inner = PerSpecies::new(0.2, 0.2, 0.5, 0.3, 2.0);
        let bath = PerSpecies::new(0.1, 0.0, 0.0, 0.0, 0.5);
        let fields = Fields::filled(&masks, &inner, &bath);
        let sigma = PerSpecies::new(0.0, 0.0, 1.0, 1.0, 0.5);
        let rt = rt_pa_per_molar(273.0);
        assert!((rt / 2.27e6 - 1.0).abs() < 1e-3, "RT at 273 K = {rt} Pa/M");
        let osmolyte = 0.1;
        let expected = rt * (0.5 + 0.3 + 0.5 * (2.0 - 0.5) - osmolyte);
        let outside = outside_osmolarity(&sigma, &bath, osmolyte);
        // A uniform interior gives the same pressure whatever the sampling radius.
        for radius in [1.0, 1.5, 3.0] {
            let meter = Osmometer::new(sigma, outside, rt, radius);
            for p in meter.pressure(&lat, &masks, &fields, &c) {
                assert!(
                    (p - expected).abs() < 1e-6 * expected,
                    "radius {radius}: {p} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn the_sampling_radius_picks_the_sites_of_a_disc_row_by_row() {
        let meter = |r| Osmometer::new(PerSpecies::new(1.0, 1.0, 1.0, 1.0, 1.0), 0.0, 1.0, r);
        let three: Vec<(isize, isize)> =
            (-1..=1).flat_map(|dj| (-1..=1).map(move |di| (di, dj))).collect();
        assert_eq!(meter(1.5).block, three);
        assert_eq!(meter(1.0).block, vec![(0, -1), (-1, 0), (0, 0), (1, 0), (0, 1)]);
        assert_eq!(meter(3.0).block.len(), 29);
    }
}
