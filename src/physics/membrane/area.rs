//! The enclosed area: its law (eq. 17 or the balanced growth law; docs/model.md §4), the weight of
//! each point's normal velocity in its rate of change, and the exact area match that applies the
//! multiplier λ1 of eq. 23.

use serde::{Deserialize, Serialize};

use super::geometry::normals_with;
use crate::physics::contour::Contour;

/// The law of the enclosed area (docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AreaLaw {
    /// The area target grows as the length does, `area_growth_factor` times as fast; the
    /// multiplier λ1 holds the area to it.
    Balanced,
    /// Water flux of eq. 17: dA/dt = ∮ Lp P ds, with P the total pressure (osmotic minus
    /// mechanical) at the membrane.
    Water,
}

/// The weight of each point's normal velocity in the rate of change of the polygon's area,
/// dA/dt = Σ v_k w_k exactly to first order: half the chord from its predecessor to its successor,
/// projected on its normal, µm.
pub(super) fn area_weights(c: &Contour, normal: &[(f64, f64)]) -> Vec<f64> {
    (0..c.len())
        .map(|k| {
            let (p, q) = (c.prev(k), c.next(k));
            0.5 * ((c.y[q] - c.y[p]) * normal[k].0 - (c.x[q] - c.x[p]) * normal[k].1)
        })
        .collect()
}

/// Shifts every point along its normal by the same distance so that the enclosed area is `target`:
/// the area multiplier λ1 applied exactly, after the implicit step has taken its share (what is
/// left: second order in the step, and the implicit step's departure from the exact polygon).
pub(super) fn match_area(mut c: Contour, target: f64) -> Contour {
    for _ in 0..3 {
        let seg = c.segment_lengths();
        let shift = (target - c.area()) / seg.iter().sum::<f64>();
        for (k, (nx, ny)) in normals_with(&c, &seg).into_iter().enumerate() {
            c.x[k] += shift * nx;
            c.y[k] += shift * ny;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::membrane::geometry::normals;

    /// Σ v_k w_k is the polygon's rate of change of area when each point moves along its normal
    /// with velocity v_k: against a finite difference on an unequally spaced, non-convex polygon.
    #[test]
    fn area_weights_give_the_first_order_area_change() {
        let pts: Vec<(f64, f64)> = (0..60)
            .map(|k| {
                let u = std::f64::consts::TAU * k as f64 / 60.0;
                let r = 2.0 + 0.5 * (3.0 * u).cos();
                let a = u + 0.2 * u.sin();
                (r * a.cos(), r * a.sin())
            })
            .collect();
        let c = Contour::polygon(&pts);
        let normal = normals(&c);
        let v: Vec<f64> = (0..c.len()).map(|k| 0.3 + (0.7 * k as f64).sin()).collect();
        let rate: f64 = v.iter().zip(area_weights(&c, &normal)).map(|(vk, wk)| vk * wk).sum();
        let eps = 1e-6;
        let moved = Contour {
            x: (0..c.len()).map(|k| c.x[k] + eps * v[k] * normal[k].0).collect(),
            y: (0..c.len()).map(|k| c.y[k] + eps * v[k] * normal[k].1).collect(),
        };
        let fd = (moved.area() - c.area()) / eps;
        assert!((fd - rate).abs() < 1e-5 * rate.abs(), "finite difference {fd} vs Σ v w {rate}");
    }
}
