//! Pressure at the membrane (eq. 22 with physical signs; docs/model.md §4): the osmotic excess
//! pushes out, the tension γ0 resists bulging, and the bending κ_b resists departure from the
//! spontaneous curvature c0 = 1/r0:
//! P_k = P_osm,k − γ0 κ_k + κ_b [κ_ss + ½ κ (κ² − c0²)], smoothed along the contour.

use super::geometry::{curvature_with, smooth, wrapped};
use super::motion::Mechanics;
use crate::physics::contour::Contour;

/// Mechanical pressure (tension and bending) at each point of a uniformly sampled contour, Pa.
pub fn mechanical_pressure(kappa: &[f64], ds: f64, m: &Mechanics) -> Vec<f64> {
    let n = kappa.len();
    if n == 0 {
        return Vec::new();
    }
    let c0 = m.spontaneous_curvature;
    let padded = wrapped(kappa, 1);
    let (before, after) = (&padded[..n], &padded[2..]);
    kappa
        .iter()
        .zip(before.iter().zip(after))
        .map(|(&b, (&a, &c))| {
            let kss = (a - 2.0 * b + c) / (ds * ds);
            -m.surface_tension * b + m.bending * (kss + 0.5 * b * (b * b - c0 * c0))
        })
        .collect()
}

/// Total pressure (osmotic plus mechanical) at the points of a uniformly sampled contour, smoothed
/// along it (the mechanical part alone where the osmotic arrives smoothed), Pa. Points where the
/// osmotic pressure could not be sampled take the mean of the others.
pub fn total_pressure(contour: &Contour, p_osm: &[f64], m: &Mechanics) -> Vec<f64> {
    let seg = contour.segment_lengths();
    pressure_from(
        p_osm,
        &curvature_with(contour, &seg),
        seg.iter().sum::<f64>() / contour.len() as f64,
        m,
    )
}

/// [`total_pressure`] from the curvature `kappa` at the points and their spacing `ds`.
pub(super) fn pressure_from(p_osm: &[f64], kappa: &[f64], ds: f64, m: &Mechanics) -> Vec<f64> {
    let finite: Vec<f64> = p_osm.iter().copied().filter(|p| p.is_finite()).collect();
    let fallback = finite.iter().sum::<f64>() / finite.len().max(1) as f64;
    let osmotic = p_osm.iter().map(|&p| if p.is_finite() { p } else { fallback });
    let mech = mechanical_pressure(kappa, ds, m);
    if m.osmotic_smoothed {
        osmotic.zip(smooth(&mech, ds, m.smoothing_um)).map(|(p, q)| p + q).collect()
    } else {
        let total: Vec<f64> = osmotic.zip(mech).map(|(p, q)| p + q).collect();
        smooth(&total, ds, m.smoothing_um)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::membrane::geometry::{curvature, curvature_with};
    use crate::physics::membrane::motion::tests::mech;

    #[test]
    fn tension_pulls_in_and_bending_pushes_a_small_circle_out() {
        let r = 2.0;
        let c = Contour::circle(0.0, 0.0, r, 0.25);
        let m = mech();
        let p = mechanical_pressure(&curvature(&c), c.length() / c.len() as f64, &m);
        let c0 = m.spontaneous_curvature;
        let expected = -m.surface_tension / r + m.bending * 0.5 / r * (1.0 / (r * r) - c0 * c0);
        assert!(
            p.iter().all(|&v| (v - expected).abs() < 1e-9 * expected.abs()),
            "{} vs {expected}",
            p[0]
        );
        let bend_only = Mechanics { surface_tension: 0.0, ..m };
        assert!(
            mechanical_pressure(&curvature(&c), 0.25, &bend_only)[0] > 0.0,
            "r < r0: bending favours growth"
        );
        let at_r0 = Contour::circle(0.0, 0.0, 6.0, 0.25);
        assert!(
            mechanical_pressure(&curvature(&at_r0), 0.25, &bend_only)[0].abs() < 1e-12,
            "no bending stress at r0"
        );
    }

    /// An osmotic pressure that arrives smoothed passes through unchanged, and only the mechanical
    /// pressure is smoothed; otherwise the two are smoothed together.
    #[test]
    fn a_smoothed_osmotic_pressure_is_not_smoothed_again() {
        let c = Contour::polygon(
            &(0..96)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / 96.0;
                    let r = 2.0 + 0.3 * (2.0 * a).cos();
                    (r * a.cos(), r * a.sin())
                })
                .collect::<Vec<_>>(),
        );
        let seg = c.segment_lengths();
        let ds = seg.iter().sum::<f64>() / c.len() as f64;
        let kappa = curvature_with(&c, &seg);
        let p_osm: Vec<f64> = (0..c.len()).map(|k| 1e5 * (k % 2) as f64).collect();
        let m = mech();
        let mech_smoothed = smooth(&mechanical_pressure(&kappa, ds, &m), ds, m.smoothing_um);
        let band = pressure_from(&p_osm, &kappa, ds, &Mechanics { osmotic_smoothed: true, ..m });
        for ((p, o), q) in band.iter().zip(&p_osm).zip(&mech_smoothed) {
            assert!((p - o - q).abs() < 1e-9 * o.abs().max(1.0), "{p} against {o} + {q}");
        }
        let together: Vec<f64> =
            p_osm.iter().zip(mechanical_pressure(&kappa, ds, &m)).map(|(o, q)| o + q).collect();
        assert_eq!(pressure_from(&p_osm, &kappa, ds, &m), smooth(&together, ds, m.smoothing_um));
    }
}
