//! The membrane as a closed polygon of characteristic points Q_k (paper, Fig. 4).
//!
//! Points are stored counter-clockwise, so that the outward normal of the segment from Q_k to
//! Q_{k+1} is its tangent turned clockwise.

use serde::{Deserialize, Serialize};

/// A closed contour, counter-clockwise, the last point joined to the first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contour {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

impl Contour {
    /// A circle of radius `r` centred at (`cx`, `cy`), with points about `spacing` apart. The number of
    /// points is a multiple of 8 (at least 16) and the first octant is reflected into the others, so
    /// the polygon has the exact mirror symmetries of the square lattice.
    pub fn circle(cx: f64, cy: f64, r: f64, spacing: f64) -> Contour {
        let n = ((std::f64::consts::TAU * r / spacing).ceil() as usize).max(16).next_multiple_of(8);
        let octant = n / 8;
        let unit = |k: usize| (std::f64::consts::TAU * k as f64 / n as f64).sin_cos();
        // (cos, sin) of angle k·2π/n for k in one quadrant, built from the first octant.
        let quadrant: Vec<(f64, f64)> = (0..2 * octant)
            .map(|k| {
                if k <= octant {
                    let (s, c) = unit(k);
                    (c, s)
                } else {
                    let (s, c) = unit(2 * octant - k);
                    (s, c)
                }
            })
            .collect();
        let rotations = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)];
        let (x, y) = rotations
            .iter()
            .flat_map(|&(rc, rs)| quadrant.iter().map(move |&(c, s)| (rc * c - rs * s, rs * c + rc * s)))
            .map(|(c, s)| (cx + r * c, cy + r * s))
            .unzip();
        Contour { x, y }
    }

    /// A polygon from its vertices, counter-clockwise.
    pub fn polygon(points: &[(f64, f64)]) -> Contour {
        let (x, y) = points.iter().copied().unzip();
        Contour { x, y }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    fn next(&self, k: usize) -> usize {
        if k + 1 == self.len() {
            0
        } else {
            k + 1
        }
    }

    /// Segments (start, end) in order.
    fn segments(&self) -> impl Iterator<Item = ((f64, f64), (f64, f64))> + '_ {
        (0..self.len()).map(|k| {
            let j = self.next(k);
            ((self.x[k], self.y[k]), (self.x[j], self.y[j]))
        })
    }

    /// Enclosed area (shoelace formula), positive for a counter-clockwise contour. In 2D this is the
    /// cell "volume" V of eq. 16.
    pub fn area(&self) -> f64 {
        0.5 * self.segments().map(|((x0, y0), (x1, y1))| x0 * y1 - x1 * y0).sum::<f64>()
    }

    /// Contour length; in 2D this is the membrane "area" A of eq. 15.
    pub fn length(&self) -> f64 {
        self.segments().map(|((x0, y0), (x1, y1))| (x1 - x0).hypot(y1 - y0)).sum()
    }

    /// Centroid of the enclosed region.
    pub fn centroid(&self) -> (f64, f64) {
        let (mut sx, mut sy) = (0.0, 0.0);
        for ((x0, y0), (x1, y1)) in self.segments() {
            let cross = x0 * y1 - x1 * y0;
            sx += (x0 + x1) * cross;
            sy += (y0 + y1) * cross;
        }
        let a6 = 6.0 * self.area();
        (sx / a6, sy / a6)
    }

    /// Axis-aligned bounding box (xmin, ymin, xmax, ymax).
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        let fold = |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| (lo.min(a), hi.max(a)));
        let ((x0, x1), (y0, y1)) = (fold(&self.x), fold(&self.y));
        (x0, y0, x1, y1)
    }

    /// Whether a point lies inside (even-odd rule).
    pub fn contains(&self, px: f64, py: f64) -> bool {
        let mut inside = false;
        for ((x0, y0), (x1, y1)) in self.segments() {
            if (y0 > py) != (y1 > py) && px < x0 + (py - y0) * (x1 - x0) / (y1 - y0) {
                inside = !inside;
            }
        }
        inside
    }

    /// The outward unit normal of the segment nearest to a point.
    pub fn nearest_normal(&self, px: f64, py: f64) -> (f64, f64) {
        let mut best = (f64::INFINITY, (0.0, 0.0));
        for ((x0, y0), (x1, y1)) in self.segments() {
            // A segment whose bounding box is surely farther than the best so far cannot win.
            let gap = |a: f64, b: f64, p: f64| (a.min(b) - p).max(p - a.max(b)).max(0.0);
            let (gx, gy) = (gap(x0, x1, px), gap(y0, y1, py));
            if gx * gx + gy * gy > best.0 * (1.0 + 1e-9) {
                continue;
            }
            let (tx, ty) = (x1 - x0, y1 - y0);
            let l2 = tx * tx + ty * ty;
            if l2 == 0.0 {
                continue;
            }
            let s = (((px - x0) * tx + (py - y0) * ty) / l2).clamp(0.0, 1.0);
            let d2 = (x0 + s * tx - px).powi(2) + (y0 + s * ty - py).powi(2);
            if d2 < best.0 {
                let l = l2.sqrt();
                best = (d2, (ty / l, -tx / l));
            }
        }
        best.1
    }
}
