//! The membrane as a closed polygon of characteristic points Q_k (paper, Fig. 4).
//!
//! Points are stored counter-clockwise, so that the outward normal of the segment from Q_k to
//! Q_{k+1} is its tangent turned clockwise.

use serde::{Deserialize, Serialize};

use crate::physics::simd::multiversion;

/// A closed contour, counter-clockwise, the last point joined to the first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contour {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// Euclidean length √(dx² + dy²), µm: one correctly rounded square root, the same on every
/// platform (libm's `hypot`, which guards against overflow that µm-scale values cannot reach, is
/// several times slower and not required to round the same everywhere).
#[inline(always)]
pub fn norm(dx: f64, dy: f64) -> f64 {
    (dx * dx + dy * dy).sqrt()
}

impl Contour {
    /// A circle of radius `r` centred at (`cx`, `cy`), with points about `spacing` apart. The
    /// number of points is a multiple of 8 (at least 16) and the first octant is reflected into the
    /// others, so the polygon has the exact mirror symmetries of the square lattice.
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
            .flat_map(|&(rc, rs)| {
                quadrant.iter().map(move |&(c, s)| (rc * c - rs * s, rs * c + rc * s))
            })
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

    /// The points (x, y), µm, in order.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.x.iter().copied().zip(self.y.iter().copied())
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The index after `k`, cyclically.
    pub(crate) fn next(&self, k: usize) -> usize {
        if k + 1 == self.len() {
            0
        } else {
            k + 1
        }
    }

    /// The index before `k`, cyclically.
    pub(crate) fn prev(&self, k: usize) -> usize {
        if k == 0 {
            self.len() - 1
        } else {
            k - 1
        }
    }

    /// Segments (start, end) in order.
    pub(crate) fn segments(&self) -> impl Iterator<Item = ((f64, f64), (f64, f64))> + '_ {
        (0..self.len()).map(|k| {
            let j = self.next(k);
            ((self.x[k], self.y[k]), (self.x[j], self.y[j]))
        })
    }

    /// Enclosed area (shoelace formula), positive for a counter-clockwise contour. In 2D this is
    /// the cell "volume" V of eq. 16.
    pub fn area(&self) -> f64 {
        0.5 * self.segments().map(|((x0, y0), (x1, y1))| x0 * y1 - x1 * y0).sum::<f64>()
    }

    /// Contour length; in 2D this is the membrane "area" A of eq. 15.
    pub fn length(&self) -> f64 {
        self.segments().map(|((x0, y0), (x1, y1))| norm(x1 - x0, y1 - y0)).sum()
    }

    /// Length of each segment, from point k to k + 1, µm.
    pub fn segment_lengths(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.len()];
        segment_lengths_into(&self.x, &self.y, &mut out);
        out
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
        let fold = |v: &[f64]| {
            v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| (lo.min(a), hi.max(a)))
        };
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

    /// Its segments laid out for repeated nearest-segment queries.
    pub fn segment_table(&self) -> SegmentTable {
        let blocks = self.len().div_ceil(LANES);
        let column = || Vec::with_capacity(blocks * LANES);
        let mut t = SegmentTable {
            x0: column(),
            y0: column(),
            tx: column(),
            ty: column(),
            l2: column(),
            boxes: Vec::with_capacity(blocks),
        };
        for ((x0, y0), (x1, y1)) in self.segments() {
            let (tx, ty) = (x1 - x0, y1 - y0);
            t.x0.push(x0);
            t.y0.push(y0);
            t.tx.push(tx);
            t.ty.push(ty);
            t.l2.push(tx * tx + ty * ty);
        }
        for start in (0..self.len()).step_by(LANES) {
            // The block's segments join its points and the point after them.
            let end = (start + LANES).min(self.len());
            let ends = (start..end).chain([end % self.len()]);
            t.boxes.push(ends.fold(
                [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY],
                |[xl, xh, yl, yh], i| {
                    [xl.min(self.x[i]), xh.max(self.x[i]), yl.min(self.y[i]), yh.max(self.y[i])]
                },
            ));
        }
        // Padding to whole blocks: zero-length segments, which never count.
        for column in [&mut t.x0, &mut t.y0, &mut t.tx, &mut t.ty, &mut t.l2] {
            column.resize(blocks * LANES, 0.0);
        }
        t
    }
}

/// Segments per block of a [`SegmentTable`]: one AVX-512 vector.
const LANES: usize = 8;

/// The segments of a contour as columns (start point, direction, squared length), in blocks of
/// [`LANES`] consecutive segments with their bounding boxes, for [`SegmentTable::nearest`].
#[derive(Debug, Clone)]
pub struct SegmentTable {
    x0: Vec<f64>,
    y0: Vec<f64>,
    tx: Vec<f64>,
    ty: Vec<f64>,
    l2: Vec<f64>,
    /// Per block, [x min, x max, y min, y max] of its segments' end points, µm.
    boxes: Vec<[f64; 4]>,
}

impl SegmentTable {
    /// The outward unit normal of the segment nearest to a point ([`SegmentTable::nearest`]), or
    /// (0, 0) where every segment has zero length.
    #[inline(always)]
    pub fn nearest_normal(&self, px: f64, py: f64) -> (f64, f64) {
        let Some((at, _)) = self.nearest(px, py) else {
            return (0.0, 0.0);
        };
        let l = self.l2[at].sqrt();
        (self.ty[at] / l, -self.tx[at] / l)
    }

    /// The segment nearest to a point (the first one, in contour order, of those at the least
    /// distance; zero-length segments never count) and the parameter t ∈ [0, 1] of its point
    /// nearest to it, or `None` where every segment has zero length.
    ///
    /// The block whose bounding box is nearest is searched first, then every block whose box is
    /// not farther than the least distance found (with a margin far above the rounding of the
    /// distances), so the answer is that of a search of every segment. A block's squared
    /// distances are computed without branches and the least is kept per vector lane, the first
    /// of equal ones by index, so the loops vectorize when inlined into a caller compiled for
    /// wide vectors, as [`crate::physics::lattice::Masks::classify`] is.
    #[inline(always)]
    pub fn nearest(&self, px: f64, py: f64) -> Option<(usize, f64)> {
        let bound = |[xl, xh, yl, yh]: [f64; 4]| {
            let (dx, dy) = ((xl - px).max(px - xh).max(0.0), (yl - py).max(py - yh).max(0.0));
            dx * dx + dy * dy
        };
        if self.boxes.is_empty() {
            return None;
        }
        let mut lanes = ([f64::INFINITY; LANES], [usize::MAX; LANES]);
        let (start, _) = self.boxes.iter().enumerate().fold((0, f64::INFINITY), |m, (b, &bx)| {
            let d = bound(bx);
            if d < m.1 {
                (b, d)
            } else {
                m
            }
        });
        let mut least = self.search(start, (px, py), &mut lanes);
        for (b, &bx) in self.boxes.iter().enumerate() {
            if b != start && bound(bx) <= least * (1.0 + 1e-6) + 1e-12 {
                least = self.search(b, (px, py), &mut lanes);
            }
        }
        let (best, first) = lanes;
        let mut lane = 0;
        for l in 1..LANES {
            if best[l] < best[lane] || (best[l] == best[lane] && first[l] < first[lane]) {
                lane = l;
            }
        }
        let at = first[lane];
        (at != usize::MAX).then(|| (at, self.parameter(at, (px, py))))
    }

    /// The parameter t ∈ [0, 1] of the point of segment `i` nearest to `p` (NaN for a
    /// zero-length segment).
    #[inline(always)]
    fn parameter(&self, i: usize, (px, py): (f64, f64)) -> f64 {
        let (x0, y0, tx, ty) = (self.x0[i], self.y0[i], self.tx[i], self.ty[i]);
        (((px - x0) * tx + (py - y0) * ty) / self.l2[i]).clamp(0.0, 1.0)
    }

    /// Block `b`'s squared distances to `p`, each kept in `lanes` (least, index) where it is less
    /// than its lane's, or equal with a lower index; the least of the lanes'.
    #[inline(always)]
    fn search(
        &self,
        b: usize,
        (px, py): (f64, f64),
        (best, first): &mut ([f64; LANES], [usize; LANES]),
    ) -> f64 {
        let r = b * LANES..(b + 1) * LANES;
        let (x0, y0, tx, ty) =
            (&self.x0[r.clone()], &self.y0[r.clone()], &self.tx[r.clone()], &self.ty[r.clone()]);
        let l2 = &self.l2[r];
        for l in 0..LANES {
            // A zero-length segment gives 0/0: NaN, which is never less than the best.
            let s = (((px - x0[l]) * tx[l] + (py - y0[l]) * ty[l]) / l2[l]).clamp(0.0, 1.0);
            let (dx, dy) = (x0[l] + s * tx[l] - px, y0[l] + s * ty[l] - py);
            let d = dx * dx + dy * dy;
            let i = b * LANES + l;
            let better = d < best[l] || (d == best[l] && i < first[l]);
            best[l] = if better { d } else { best[l] };
            first[l] = if better { i } else { first[l] };
        }
        best.iter().fold(f64::INFINITY, |m, &d| m.min(d))
    }
}

multiversion! {
    /// [`Contour::segment_lengths`] into `out`, the points' coordinates `x` and `y`: one loop
    /// without the wrap-around, which the compiler vectorises.
    fn segment_lengths_into / segment_lengths_portable, segment_lengths_avx2, segment_lengths_avx512(
        x: &[f64],
        y: &[f64],
        out: &mut [f64],
    ) {
        let n = out.len();
        if n == 0 {
            return;
        }
        let (x, y) = (&x[..n], &y[..n]);
        for k in 0..n - 1 {
            out[k] = norm(x[k + 1] - x[k], y[k + 1] - y[k]);
        }
        out[n - 1] = norm(x[0] - x[n - 1], y[0] - y[n - 1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The segment lengths of every version are the portable version's bits, and each is the
    /// distance from its point to the next.
    #[test]
    fn every_version_gives_the_same_segment_lengths() {
        for n in [1, 2, 3, 29] {
            let c = Contour::polygon(
                &(0..n).map(|k| (0.3 * k as f64, (0.7 * k as f64).sin())).collect::<Vec<_>>(),
            );
            let mut portable = vec![0.0; n];
            segment_lengths_portable(&c.x, &c.y, &mut portable);
            for (k, s) in portable.iter().enumerate() {
                let j = c.next(k);
                assert_eq!(*s, norm(c.x[j] - c.x[k], c.y[j] - c.y[k]), "segment {k} of {n}");
            }
            #[cfg(target_arch = "x86_64")]
            {
                let (avx2, avx512) = crate::physics::simd::wide_support();
                let mut wide = vec![0.0; n];
                if avx2 {
                    // SAFETY: the CPU supports AVX2 and FMA (wide_support).
                    unsafe { segment_lengths_avx2(&c.x, &c.y, &mut wide) };
                    assert_eq!(wide, portable, "AVX2, {n} points");
                }
                if avx512 {
                    // SAFETY: the CPU supports AVX-512F and FMA (wide_support).
                    unsafe { segment_lengths_avx512(&c.x, &c.y, &mut wide) };
                    assert_eq!(wide, portable, "AVX-512, {n} points");
                }
            }
        }
    }

    /// A search of every segment in order: the first nearest one and its parameter (NaN for a
    /// zero-length one, which never counts).
    fn first_nearest(c: &Contour, px: f64, py: f64) -> Option<(usize, f64)> {
        let mut best = (f64::INFINITY, None);
        for (k, ((x0, y0), (x1, y1))) in c.segments().enumerate() {
            let (tx, ty) = (x1 - x0, y1 - y0);
            let l2 = tx * tx + ty * ty;
            let s = (((px - x0) * tx + (py - y0) * ty) / l2).clamp(0.0, 1.0);
            let (dx, dy) = (x0 + s * tx - px, y0 + s * ty - py);
            if dx * dx + dy * dy < best.0 {
                best = (dx * dx + dy * dy, Some((k, s)));
            }
        }
        best.1
    }

    /// Two segments in the same lane of two blocks, 1 and 9, exactly as near to the origin, the
    /// later block's box nearer (searched first): the first by index wins.
    #[test]
    fn a_tie_across_blocks_goes_to_the_first_segment() {
        let points = [
            (-3.0, 1.0),
            (-1.0, 1.0),
            (1.0, 1.0),
            (3.0, 1.0),
            (4.0, 2.0),
            (5.0, 3.0),
            (6.0, 3.0),
            (7.0, 2.0),
            (7.0, 1.0),
            (1.0, -1.0),
            (-1.0, -1.0),
            (-3.0, -1.0),
            (-5.0, -1.0),
            (-6.0, 0.0),
            (-5.0, 1.0),
            (-4.0, 1.0),
        ];
        let table = Contour::polygon(&points).segment_table();
        assert_eq!(table.boxes[0][2], 1.0, "block 0 lies above the origin, one away");
        assert!(table.boxes[1][2] < 0.0 && table.boxes[1][3] > 0.0, "block 1 spans it");
        assert_eq!(table.nearest(0.0, 0.0), Some((1, 0.5)));
    }

    #[test]
    fn the_nearest_segment_is_the_first_of_the_nearest_ones() {
        // A star of 150 points (19 blocks, the last one part padding), a repeated point (a zero-length
        // segment) and query points at vertices, where two segments are equally near.
        let mut points: Vec<(f64, f64)> = (0..150)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 150.0;
                let r = 3.0 + 0.8 * (7.0 * a).sin();
                (r * a.cos(), r * a.sin())
            })
            .collect();
        points.insert(40, points[40]);
        let star = Contour::polygon(&points);
        let table = star.segment_table();
        let queries = (0..400).map(|k| {
            let a = 0.37 * k as f64;
            (4.5 * (k as f64 / 400.0) * a.cos(), 4.5 * (k as f64 / 400.0) * a.sin())
        });
        for (px, py) in queries.chain(points.iter().copied()) {
            let want = first_nearest(&star, px, py);
            assert_eq!(table.nearest(px, py), want, "at ({px}, {py})");
            let ((x0, y0), (x1, y1)) = star.segments().nth(want.expect("segments").0).expect("k");
            let (tx, ty) = (x1 - x0, y1 - y0);
            let l = (tx * tx + ty * ty).sqrt();
            assert_eq!(table.nearest_normal(px, py), (ty / l, -tx / l), "its normal");
        }
    }
}
