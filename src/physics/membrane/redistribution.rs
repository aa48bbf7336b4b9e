//! Tangential redistribution of the characteristic points (after Hou, Lowengrub and Shelley 1994;
//! Mikula and Ševčovič 2001): after each membrane step the points are moved along the curve, each
//! on its osculating circle, to equal spacing in arclength. Tangential moves do not change the
//! curve, so, unlike resampling by linear interpolation after every step (whose chords cut corners;
//! measured, it removed division as the membrane step shrank), the redistribution's effect on the
//! shape is proportional to how far the points move, which is what one step unsettles: it vanishes
//! as the membrane step shrinks.
//!
//! Segment k (from point k to k + 1) has length s_k; the shifts a_k along the curve make every
//! segment the mean length L/N to first order: a_{k+1} − a_k = L/N − s_k, with a of zero mean (no
//! net drift of the labels).

use crate::physics::contour::Contour;
use crate::physics::membrane::geometry::{curvature_with, normals_with};

/// Unit tangent at each point, along the counter-clockwise direction: the outward normal
/// `(nx, ny)` turned anticlockwise.
fn tangents(normals: &[(f64, f64)]) -> Vec<(f64, f64)> {
    normals.iter().map(|&(nx, ny)| (-ny, nx)).collect()
}

/// The shifts along the curve (µm, counter-clockwise positive) that equalise the spacing.
pub fn equalising_shifts(c: &Contour) -> Vec<f64> {
    shifts_from(&c.segment_lengths())
}

/// [`equalising_shifts`] from the segment lengths.
fn shifts_from(seg: &[f64]) -> Vec<f64> {
    let n = seg.len();
    let mean_spacing = seg.iter().sum::<f64>() / n as f64;
    let mut a = Vec::with_capacity(n);
    let mut acc = 0.0;
    for s in seg {
        a.push(acc);
        acc += mean_spacing - s;
    }
    let mean = a.iter().sum::<f64>() / n as f64;
    a.iter().map(|x| x - mean).collect()
}

/// Largest shift of one pass, in mean spacings: longer moves (a badly spaced contour, not one
/// that a membrane step has unsettled) are made in several passes (at most 64), each on the
/// curvature and normals of the last.
const MAX_PASS_SHIFT: f64 = 0.25;

/// The contour with its points moved along the curve to equal spacing.
pub fn equalise(mut c: Contour) -> Contour {
    let mut seg = c.segment_lengths();
    let spacing = seg.iter().sum::<f64>() / c.len() as f64;
    for _ in 0..64 {
        let shifts = shifts_from(&seg);
        let largest = shifts.iter().fold(0.0, |m: f64, a| m.max(a.abs()));
        let fraction = (MAX_PASS_SHIFT * spacing / largest.max(1e-300)).min(1.0);
        let step: Vec<f64> = shifts.iter().map(|a| fraction * a).collect();
        c = slide(&c, &step, &normals_with(&c, &seg), &curvature_with(&c, &seg));
        if fraction == 1.0 {
            break;
        }
        seg = c.segment_lengths();
    }
    c
}

/// Moves point k by the arclength `shifts[k]` along its osculating circle (curvature `kappa[k]`,
/// outward normal `normals[k]`): exact on a circle, and on a smooth curve off it only by the error
/// of the discrete curvature and normal.
fn slide(c: &Contour, shifts: &[f64], normals: &[(f64, f64)], kappa: &[f64]) -> Contour {
    let t = tangents(normals);
    let n = c.len();
    let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 0..n {
        let (along, sag) = arc(kappa[k], shifts[k]);
        x.push(c.x[k] - sag * normals[k].0 + along * t[k].0);
        y.push(c.y[k] - sag * normals[k].1 + along * t[k].1);
    }
    Contour { x, y }
}

/// The tangential and inward components of a move by arclength `a` along a circle of curvature
/// `kappa`: (sin(κa)/κ, (1 − cos κa)/κ), by their series when κa is small.
fn arc(kappa: f64, a: f64) -> (f64, f64) {
    let phi = kappa * a;
    if phi.abs() < 1e-4 {
        (a * (1.0 - phi * phi / 6.0), 0.5 * a * phi)
    } else {
        (phi.sin() / kappa, (1.0 - phi.cos()) / kappa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{max_nan, min_nan};

    #[test]
    fn a_uniform_circle_needs_no_redistribution() {
        let c = Contour::circle(0.0, 0.0, 2.0, 0.25);
        assert!(equalising_shifts(&c).iter().all(|x| x.abs() < 1e-12));
    }

    /// Points bunched on one side of a circle spread out, and stay on the circle.
    #[test]
    fn bunched_points_spread_out_along_the_curve() {
        let r = 2.0;
        let pts: Vec<(f64, f64)> = (0..48)
            .map(|k| {
                let u = std::f64::consts::TAU * k as f64 / 48.0;
                let a = u + 0.4 * u.sin();
                (r * a.cos(), r * a.sin())
            })
            .collect();
        let mut c = Contour::polygon(&pts);
        let spread = |c: &Contour| {
            let seg = c.segment_lengths();
            seg.iter().cloned().fold(0.0, max_nan)
                / seg.iter().cloned().fold(f64::INFINITY, min_nan)
        };
        let before = spread(&c);
        for _ in 0..5 {
            c = equalise(c);
        }
        assert!(before > 2.0 && spread(&c) < 1.01, "max/min segment {before} → {}", spread(&c));
        let off = c.x.iter().zip(&c.y).map(|(x, y)| (x.hypot(*y) - r).abs()).fold(0.0, max_nan);
        assert!(off < 1e-9, "points left the circle by {off} µm");
    }
}
