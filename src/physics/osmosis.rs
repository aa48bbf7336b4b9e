//! Osmotic pressure at the membrane (paper, eq. 17 and eqs. 20-21; docs/model.md §4).
//!
//! P_osm = RT Σ_j w_j (c_j,in − c_j,out) at each characteristic point, with c_in read from the
//! interior sites near the point (by default the mean of the 3×3 block around its site, or the
//! membrane's sites weighed along the contour) and c_out the bath, plus an optional impermeant
//! bath osmolyte (σ = 1). The weights w_j are the reflection
//! coefficients σ_j (eq. 17) or all 1 (eq. 21), by the scenario's `membrane.osmotic_sum`.

use crate::physics::contour::Contour;
use crate::physics::fields::Fields;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::species::PerSpecies;
use serde::{Deserialize, Serialize};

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

/// How a contour point's c_in is read from the interior sites within the sampling radius.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OsmoticSampling {
    /// Their mean: the value near the centre of the sites, which lies inside the membrane by a
    /// distance that scales with dx.
    Mean,
    /// The value at the point of the least-squares plane through the interior sites within the
    /// radius of the point itself: exact for a field linear in x and y, so the reading tends to
    /// the interior field at the point at second order in dx. Their mean where they do not span a
    /// plane (fewer than three, or all in one row).
    Linear,
    /// The Gaussian mean, along the contour with the pressure smoothing's standard deviation, of
    /// the interior sites that have membrane faces, each at the arc position of its nearest point
    /// of the contour and weighed by the contour length its faces carry (the weights cut at four
    /// standard deviations). The pressure arrives smoothed along the contour by that Gaussian
    /// alone at any dx, read from sites about dx/2 inside the membrane. Near a neck narrower than
    /// about two spacings a site can be nearest to the far side of the neck and count there.
    Band,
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
    /// Offsets (di, dj) from the site holding a point of the sites read, row by row: those
    /// within the sampling radius (of the site for the mean, of any point in it for the linear
    /// reading, which keeps those within the radius of the point).
    block: Vec<(isize, isize)>,
    /// The sampling radius, lattice spacings.
    radius: f64,
    /// How the sites' values become the point's c_in.
    sampling: OsmoticSampling,
    /// The band reading's standard deviation along the contour, µm.
    smoothing_um: f64,
}

impl Osmometer {
    /// Reads the interior sites within `radius_sites` lattice spacings of the site holding a
    /// point (1.5: the 3×3 block) as `sampling` says; the band reading instead weighs the
    /// membrane's sites by a Gaussian of `smoothing_um` along the contour.
    pub fn new(
        weights: PerSpecies<f64>,
        outside: f64,
        rt: f64,
        radius_sites: f64,
        smoothing_um: f64,
        sampling: OsmoticSampling,
    ) -> Osmometer {
        // The linear reading takes the sites within the radius of the point itself, which lies
        // within half a spacing of its site's centre along each axis.
        let (reach, within) = match sampling {
            OsmoticSampling::Mean | OsmoticSampling::Band => (radius_sites.floor(), radius_sites),
            OsmoticSampling::Linear => ((radius_sites + 0.5).floor(), radius_sites + 0.5f64.sqrt()),
        };
        let reach = reach as isize;
        let block = (-reach..=reach)
            .flat_map(|dj| (-reach..=reach).map(move |di| (di, dj)))
            .filter(|&(di, dj)| ((di * di + dj * dj) as f64) <= within * within)
            .collect();
        Osmometer { weights, outside, rt, block, radius: radius_sites, sampling, smoothing_um }
    }

    /// Whether the pressure arrives smoothed along the contour (the band reading).
    pub fn smoothed(&self) -> bool {
        self.sampling == OsmoticSampling::Band
    }

    /// Σ_j w_j c_j at site `i`, M.
    fn excess(&self, fields: &Fields, i: usize) -> f64 {
        self.weights.to_array().iter().zip(&fields.c).map(|(s, c)| s * c[i]).sum()
    }

    /// Osmotic pressure at every point of the contour, Pa: NaN where no interior site is near.
    pub fn pressure(
        &self,
        lattice: &Lattice,
        masks: &Masks,
        fields: &Fields,
        contour: &Contour,
    ) -> Vec<f64> {
        if self.sampling == OsmoticSampling::Band {
            return self.band(lattice, masks, fields, contour);
        }
        let excess = |i: usize| self.excess(fields, i);
        (0..contour.len())
            .map(|k| {
                let Some(centre) = lattice.site_at(contour.x[k], contour.y[k]) else {
                    return f64::NAN;
                };
                let (ci, cj) = ((centre % lattice.nx) as isize, (centre / lattice.nx) as isize);
                // The sites' offsets from the point, in lattice spacings, and their values.
                let (px, py) = (
                    (contour.x[k] - lattice.x0) / lattice.dx,
                    (contour.y[k] - lattice.y0) / lattice.dx,
                );
                let mut fit = Plane::default();
                for &(di, dj) in &self.block {
                    let (i, j) = (ci + di, cj + dj);
                    if i < 0 || j < 0 || i as usize >= lattice.nx || j as usize >= lattice.ny {
                        continue;
                    }
                    let idx = j as usize * lattice.nx + i as usize;
                    let (x, y) = (i as f64 + 0.5 - px, j as f64 + 0.5 - py);
                    let near = self.sampling == OsmoticSampling::Mean
                        || x * x + y * y <= self.radius * self.radius;
                    if masks.inside[idx] > 0.0 && near {
                        fit.add(x, y, excess(idx));
                    }
                }
                let c_in = if self.sampling == OsmoticSampling::Linear {
                    fit.at_origin().unwrap_or_else(|| fit.mean())
                } else {
                    fit.mean()
                };
                self.rt * (c_in - self.outside)
            })
            .collect()
    }

    /// The band reading ([`OsmoticSampling::Band`]), Pa: NaN at a point with no membrane site
    /// within four standard deviations along the contour.
    fn band(&self, lat: &Lattice, masks: &Masks, fields: &Fields, c: &Contour) -> Vec<f64> {
        let seg = c.segment_lengths();
        let starts: Vec<f64> = seg
            .iter()
            .scan(0.0, |s, l| {
                *s += l;
                Some(*s - l)
            })
            .collect();
        let length: f64 = seg.iter().sum();
        let table = c.segment_table();
        // (arc position, weight, Σ w c) of each interior site with membrane faces: the arc length
        // from the contour's first point to the point of it nearest to the site's centre.
        let sites: Vec<(f64, f64, f64)> = masks
            .sites
            .iter()
            .map(|&i| i as usize)
            .filter(|&i| masks.membrane[i] > 0.0)
            .map(|i| {
                let (x, y) = lat.centre(i);
                let s = table.nearest(x, y).map_or(0.0, |(k, t)| starts[k] + t * seg[k]);
                (s, masks.membrane[i], self.excess(fields, i))
            })
            .collect();
        let (reach, inv) = (4.0 * self.smoothing_um, 0.5 / (self.smoothing_um * self.smoothing_um));
        starts
            .iter()
            .map(|&at| {
                let (mut weight, mut sum) = (0.0, 0.0);
                for &(s, w, e) in &sites {
                    let d = at - s;
                    let d = d - length * nearest_turn(d / length);
                    if d.abs() < reach {
                        let g = w * (-d * d * inv).exp();
                        (weight, sum) = (weight + g, sum + g * e);
                    }
                }
                self.rt * (sum / weight - self.outside)
            })
            .collect()
    }
}

/// `x.round()` for |x| < 1.5 (here x, a difference of arc positions in units of the contour's
/// length, lies in [-1, 1]): the whole turns nearest to it, by comparisons where `round` is a
/// call to the C library.
#[inline(always)]
fn nearest_turn(x: f64) -> f64 {
    if x >= 0.5 {
        1.0
    } else if x <= -0.5 {
        -1.0
    } else {
        0.0
    }
}

/// The sums of a least-squares plane v ≈ a + b x + c y through sites (x, y, v).
#[derive(Debug, Default)]
struct Plane {
    n: f64,
    x: f64,
    y: f64,
    xx: f64,
    xy: f64,
    yy: f64,
    v: f64,
    xv: f64,
    yv: f64,
}

impl Plane {
    fn add(&mut self, x: f64, y: f64, v: f64) {
        self.n += 1.0;
        (self.x, self.y, self.v) = (self.x + x, self.y + y, self.v + v);
        (self.xx, self.xy, self.yy) = (self.xx + x * x, self.xy + x * y, self.yy + y * y);
        (self.xv, self.yv) = (self.xv + x * v, self.yv + y * v);
    }

    /// The sites' mean value: NaN without sites.
    fn mean(&self) -> f64 {
        if self.n > 0.0 {
            self.v / self.n
        } else {
            f64::NAN
        }
    }

    /// The plane's value a at x = y = 0, by Cramer's rule on the normal equations; `None` where
    /// the sites do not span a plane (the determinant below 1e-9 of its scale n³, with x and y
    /// in lattice spacings).
    fn at_origin(&self) -> Option<f64> {
        let Plane { n, x, y, xx, xy, yy, v, xv, yv } = *self;
        let minor = xx * yy - xy * xy;
        let det = n * minor - x * (x * yy - xy * y) + y * (x * xy - xx * y);
        if n < 3.0 || det <= 1e-9 * n * n * n {
            return None;
        }
        let a = v * minor - x * (xv * yy - xy * yv) + y * (xv * xy - xx * yv);
        Some(a / det)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::membrane::geometry::smooth;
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
            for sampling in [OsmoticSampling::Mean, OsmoticSampling::Linear, OsmoticSampling::Band]
            {
                let meter = Osmometer::new(sigma, outside, rt, radius, 0.4, sampling);
                for p in meter.pressure(&lat, &masks, &fields, &c) {
                    assert!(
                        (p - expected).abs() < 1e-6 * expected,
                        "radius {radius}, {sampling:?}: {p} vs {expected}"
                    );
                }
            }
        }
    }

    /// The lattice of spacing `dx` around `c`, its masks, and fields holding `field` as g1 at the
    /// interior sites and nothing else.
    fn g1_field(c: &Contour, dx: f64, field: impl Fn(f64, f64) -> f64) -> (Lattice, Masks, Fields) {
        let lat = Lattice::around(c, dx, 1.0);
        let masks = Masks::classify(&lat, c);
        let zero = PerSpecies::new(0.0, 0.0, 0.0, 0.0, 0.0);
        let mut fields = Fields::filled(&masks, &zero, &zero);
        for (i, g1) in fields.c[2].iter_mut().enumerate() {
            let (x, y) = lat.centre(i);
            *g1 = masks.inside[i] * field(x, y);
        }
        (lat, masks, fields)
    }

    /// With a morphogen linear in x and y, the linear reading is the field at each contour point,
    /// at any dx; the mean reads it about a site inside, off by a part of the gradient times dx.
    #[test]
    fn the_linear_reading_is_the_field_at_the_point() {
        let c = Contour::circle(0.3, -0.2, 2.0, 0.25);
        let sigma = PerSpecies::new(0.0, 0.0, 1.0, 0.0, 0.0);
        let (gx, gy) = (0.05, -0.03);
        let field = |x: f64, y: f64| 0.5 + gx * x + gy * y;
        for dx in [0.5, 0.25] {
            let (lat, masks, fields) = g1_field(&c, dx, field);
            let read = |sampling| {
                Osmometer::new(sigma, 0.0, 1.0, 2.5, 0.4, sampling)
                    .pressure(&lat, &masks, &fields, &c)
            };
            let truth: Vec<f64> = (0..c.len()).map(|k| field(c.x[k], c.y[k])).collect();
            let worst =
                |p: Vec<f64>| p.iter().zip(&truth).map(|(p, t)| (p - t).abs()).fold(0.0, f64::max);
            let (linear, mean) =
                (worst(read(OsmoticSampling::Linear)), worst(read(OsmoticSampling::Mean)));
            assert!(linear < 1e-12, "dx {dx}: linear reading off by {linear:e}");
            assert!(mean > 0.1 * gx.hypot(gy) * dx, "dx {dx}: the mean is off by {mean:e} only");
        }
    }

    /// A mode cos(mθ) around a circle comes out of the band reading damped by the Gaussian's
    /// factor exp(−(mσ/R)²/2) at every dx; the mean then smoothed damps it further by the spread
    /// of its sites along the contour, by less at each finer dx.
    #[test]
    fn the_band_reading_smooths_along_the_contour_by_its_gaussian_alone() {
        let (r, m, sigma_um, amplitude) = (2.0, 3.0, 0.4, 0.1);
        let c = Contour::circle(0.1, -0.2, r, 0.25);
        let weights = PerSpecies::new(0.0, 0.0, 1.0, 0.0, 0.0);
        let field = |x: f64, y: f64| 0.5 + amplitude * (m * (y + 0.2).atan2(x - 0.1)).cos();
        let damping = (-0.5 * (m * sigma_um / r).powi(2)).exp();
        let ds = c.length() / c.len() as f64;
        let mut extra = f64::INFINITY;
        for dx in [0.5, 0.25, 0.125] {
            let (lat, masks, fields) = g1_field(&c, dx, field);
            let read = |sampling| {
                Osmometer::new(weights, 0.0, 1.0, 1.5, sigma_um, sampling)
                    .pressure(&lat, &masks, &fields, &c)
            };
            // The amplitude of the mode in a reading: its projection on cos(mθ).
            let amplitude_of = |p: &[f64]| {
                let n = p.len() as f64;
                2.0 / n
                    * p.iter()
                        .enumerate()
                        .map(|(k, v)| v * (m * (c.y[k] + 0.2).atan2(c.x[k] - 0.1)).cos())
                        .sum::<f64>()
            };
            let band = amplitude_of(&read(OsmoticSampling::Band)) / amplitude;
            let mean =
                amplitude_of(&smooth(&read(OsmoticSampling::Mean), ds, sigma_um)) / amplitude;
            assert!(
                (band / damping - 1.0).abs() < 0.02,
                "dx {dx}: band {band}, Gaussian {damping}"
            );
            assert!(
                mean < band && band - mean < extra,
                "dx {dx}: the mean smoothed keeps {mean}, the band {band}, coarser dx {extra}"
            );
            extra = band - mean;
        }
    }

    #[test]
    fn the_sampling_radius_picks_the_sites_of_a_disc_row_by_row() {
        let ones = PerSpecies::new(1.0, 1.0, 1.0, 1.0, 1.0);
        let meter = |r| Osmometer::new(ones, 0.0, 1.0, r, 0.4, OsmoticSampling::Mean);
        let three: Vec<(isize, isize)> =
            (-1..=1).flat_map(|dj| (-1..=1).map(move |di| (di, dj))).collect();
        assert_eq!(meter(1.5).block, three);
        assert_eq!(meter(1.0).block, vec![(0, -1), (-1, 0), (0, 0), (1, 0), (0, 1)]);
        assert_eq!(meter(3.0).block.len(), 29);
    }
}
