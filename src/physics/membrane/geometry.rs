//! Differential geometry of a closed contour: arclength, uniform resampling, curvature, normals,
//! smoothing along the contour, and self-intersection.

use crate::physics::contour::{norm, Contour};
use crate::physics::simd::multiversion;

/// Cumulative arclength at each point (0 at point 0) and the total length.
pub fn arclengths(c: &Contour) -> (Vec<f64>, f64) {
    let n = c.len();
    let mut s = Vec::with_capacity(n);
    let mut acc = 0.0;
    for k in 0..n {
        s.push(acc);
        let j = c.next(k);
        acc += norm(c.x[j] - c.x[k], c.y[j] - c.y[k]);
    }
    (s, acc)
}

/// The contour resampled to `n` points equally spaced in arclength, starting at point 0.
pub fn resample_n(c: &Contour, n: usize) -> Contour {
    let (s, total) = arclengths(c);
    let m = c.len();
    let mut seg = 0;
    let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 0..n {
        let target = total * k as f64 / n as f64;
        while seg + 1 < m && s[seg + 1] <= target {
            seg += 1;
        }
        let j = (seg + 1) % m;
        let end = if j == 0 { total } else { s[j] };
        let t = if end > s[seg] { (target - s[seg]) / (end - s[seg]) } else { 0.0 };
        x.push(c.x[seg] + t * (c.x[j] - c.x[seg]));
        y.push(c.y[seg] + t * (c.y[j] - c.y[seg]));
    }
    Contour { x, y }
}

/// The contour resampled to points about `spacing` apart (at least 16).
pub fn resample(c: &Contour, spacing: f64) -> Contour {
    let n = ((c.length() / spacing).round() as usize).max(16);
    resample_n(c, n)
}

/// Signed curvature at each point, positive where a counter-clockwise contour is convex: the Menger
/// curvature 2 sin(turning angle) / |chord| of the point and its neighbours (exactly 1/r for points
/// on a circle of radius r).
pub fn curvature(c: &Contour) -> Vec<f64> {
    curvature_with(c, &c.segment_lengths())
}

/// [`curvature`] from the contour's segment lengths (`seg[k]` from point k to k + 1).
pub fn curvature_with(c: &Contour, seg: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; c.len()];
    curvature_into(&c.x, &c.y, seg, &mut out);
    out
}

multiversion! {
    fn curvature_into / curvature_portable, curvature_avx2, curvature_avx512(
        x: &[f64],
        y: &[f64],
        seg: &[f64],
        out: &mut [f64],
    ) {
        each_point(x, y, seg, out, turn);
    }
}

/// A point of a contour as its normal and curvature see it: its sides in (`a`, of length `sa`) and
/// out (`b`, of length `sb`), and the chord between its neighbours, µm.
struct Around {
    a: (f64, f64),
    b: (f64, f64),
    chord: (f64, f64),
    sa: f64,
    sb: f64,
}

/// `out[k] = f(point k)` for every point of the closed contour (`x`, `y`) with segment lengths
/// `seg`: the interior points in one loop over shifted slices, without the wrap-around or bounds
/// checks, which the compiler vectorises in each target-feature version of the caller.
#[inline(always)]
fn each_point<T>(x: &[f64], y: &[f64], seg: &[f64], out: &mut [T], f: impl Fn(Around) -> T) {
    let at = |p: usize, k: usize, q: usize| Around {
        a: (x[k] - x[p], y[k] - y[p]),
        b: (x[q] - x[k], y[q] - y[k]),
        chord: (x[q] - x[p], y[q] - y[p]),
        sa: seg[p],
        sb: seg[k],
    };
    let n = out.len();
    if n < 3 {
        (0..n).for_each(|k| out[k] = f(at((k + n - 1) % n, k, (k + 1) % n)));
        return;
    }
    let m = n - 2;
    let ([xp, xk, xq], [yp, yk, yq]) = (shifted(x, m), shifted(y, m));
    let (sp, sk, inner) = (&seg[..m], &seg[1..m + 1], &mut out[1..m + 1]);
    for i in 0..m {
        inner[i] = f(Around {
            a: (xk[i] - xp[i], yk[i] - yp[i]),
            b: (xq[i] - xk[i], yq[i] - yk[i]),
            chord: (xq[i] - xp[i], yq[i] - yp[i]),
            sa: sp[i],
            sb: sk[i],
        });
    }
    out[0] = f(at(n - 1, 0, 1));
    out[n - 1] = f(at(n - 2, n - 1, 0));
}

/// The values before, at and after the points 1..=m of a closed contour: `v[0..m]`, `v[1..m + 1]`,
/// `v[2..m + 2]`, each of length m.
#[inline(always)]
fn shifted(v: &[f64], m: usize) -> [&[f64]; 3] {
    [&v[..m], &v[1..m + 1], &v[2..m + 2]]
}

/// The Menger curvature of a point.
#[inline(always)]
fn turn(Around { a: (ax, ay), b: (bx, by), chord, sa, sb }: Around) -> f64 {
    let sin_turn = (ax * by - ay * bx) / (sa * sb).max(1e-300);
    2.0 * sin_turn / norm(chord.0, chord.1).max(1e-300)
}

/// Outward unit normal at each point: the tangent of the parabola through the point and its
/// neighbours, parametrised by chord length, turned clockwise. With equal neighbouring segments it
/// is the normal of the chord between the neighbours; with unequal ones it is still exact on a
/// circle (the chord normal is off by a quarter of the spacings' difference over the radius).
pub fn normals(c: &Contour) -> Vec<(f64, f64)> {
    normals_with(c, &c.segment_lengths())
}

/// [`normals`] from the contour's segment lengths (`seg[k]` from point k to k + 1).
pub fn normals_with(c: &Contour, seg: &[f64]) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0); c.len()];
    normals_into(&c.x, &c.y, seg, &mut out);
    out
}

multiversion! {
    fn normals_into / normals_portable, normals_avx2, normals_avx512(
        x: &[f64],
        y: &[f64],
        seg: &[f64],
        out: &mut [(f64, f64)],
    ) {
        each_point(x, y, seg, out, normal);
    }
}

/// The outward unit normal of a point.
#[inline(always)]
fn normal(Around { a: (ax, ay), b: (bx, by), sa, sb, .. }: Around) -> (f64, f64) {
    let (sa, sb) = (sa.max(1e-300), sb.max(1e-300));
    let (tx, ty) = (sb / sa * ax + sa / sb * bx, sb / sa * ay + sa / sb * by);
    let l = norm(tx, ty).max(1e-300);
    (ty / l, -tx / l)
}

/// Circular Gaussian smoothing of values at equally spaced points (spacing `ds`), standard
/// deviation `sigma` in the same length unit. `sigma` = 0 returns the values unchanged.
pub fn smooth(values: &[f64], ds: f64, sigma: f64) -> Vec<f64> {
    let n = values.len();
    if sigma <= 0.0 || n == 0 {
        return values.to_vec();
    }
    let reach = ((3.0 * sigma / ds).ceil() as usize).min(n / 2);
    let weights: Vec<f64> =
        (0..=reach).map(|d| (-0.5 * (d as f64 * ds / sigma).powi(2)).exp()).collect();
    let norm = weights[0] + 2.0 * weights[1..].iter().sum::<f64>();
    // reach ≤ n/2: each offset is one pass over contiguous values.
    let padded = wrapped(values, reach);
    let mut acc: Vec<f64> = values.iter().map(|v| weights[0] * v).collect();
    for (d, w) in weights.iter().enumerate().skip(1) {
        let (ahead, behind) = (&padded[reach + d..][..n], &padded[reach - d..][..n]);
        for ((a, x), y) in acc.iter_mut().zip(ahead).zip(behind) {
            *a += w * (x + y);
        }
    }
    acc.iter_mut().for_each(|a| *a /= norm);
    acc
}

/// The values of a closed contour's points with the last `reach` of them before and the first
/// `reach` after (`reach` ≤ the number of values), so that neighbours `d` ≤ `reach` away are at
/// fixed offsets without wrapping indices.
pub(super) fn wrapped(values: &[f64], reach: usize) -> Vec<f64> {
    let n = values.len();
    values[n - reach..].iter().chain(values).chain(&values[..reach]).copied().collect()
}

/// The first pair of non-adjacent segments (i, j), i < j (first by i, then by j), that cross, if
/// any. Only pairs whose x ranges overlap are tested ([`overlapping_pairs`]).
pub fn self_intersection(c: &Contour) -> Option<(usize, usize)> {
    let n = c.len();
    let seg = |k: usize| ((c.x[k], c.y[k]), (c.x[c.next(k)], c.y[c.next(k)]));
    let boxes: Vec<[f64; 4]> = (0..n)
        .map(|k| {
            let (a, b) = seg(k);
            [a.0.min(b.0), a.0.max(b.0), a.1.min(b.1), a.1.max(b.1)]
        })
        .collect();
    let cross = |(ax, ay): (f64, f64), (bx, by): (f64, f64), (px, py): (f64, f64)| {
        (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    };
    let crosses = |i: usize, j: usize| {
        let ((a, b), (p, q)) = (seg(i), seg(j));
        let (d1, d2) = (cross(a, b, p), cross(a, b, q));
        let (d3, d4) = (cross(p, q, a), cross(p, q, b));
        d1 * d2 < 0.0 && d3 * d4 < 0.0
    };
    let (lo, hi): (Vec<f64>, Vec<f64>) = boxes.iter().map(|b| (b[0], b[1])).unzip();
    let mut first: Option<(usize, usize)> = None;
    overlapping_pairs(&lo, &hi, |i, j| {
        let adjacent = j < i + 2 || (i == 0 && j == n - 1);
        let apart_in_y = boxes[j][3] < boxes[i][2] || boxes[j][2] > boxes[i][3];
        if !adjacent && !apart_in_y && first.is_none_or(|f| (i, j) < f) && crosses(i, j) {
            first = Some((i, j));
        }
    });
    first
}

/// Calls `visit(i, j)`, i < j, for every pair of the intervals [lo, hi] that overlap (ends
/// included), in no particular order: a sweep over the intervals sorted by `lo`, so that pairs far
/// apart cost nothing.
pub fn overlapping_pairs(lo: &[f64], hi: &[f64], mut visit: impl FnMut(usize, usize)) {
    let mut order: Vec<usize> = (0..lo.len()).collect();
    order.sort_unstable_by(|&i, &j| lo[i].total_cmp(&lo[j]));
    for (rank, &a) in order.iter().enumerate() {
        for &b in &order[rank + 1..] {
            if lo[b] > hi[a] {
                break;
            }
            visit(a.min(b), a.max(b));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_geometry() {
        let c = Contour::circle(0.3, -0.2, 2.0, 0.25);
        for k in curvature(&c) {
            assert!((k - 0.5).abs() < 1e-12, "curvature {k}");
        }
        let r = resample(&Contour::circle(0.3, -0.2, 2.0, 0.1), 0.25);
        let (s, l) = arclengths(&r);
        assert!((l / (std::f64::consts::TAU * 2.0) - 1.0).abs() < 1e-3);
        let ds = l / r.len() as f64;
        assert!(s.windows(2).all(|w| (w[1] - w[0] - ds).abs() < 1e-3 * ds), "uniform spacing");
        for (k, (nx, ny)) in normals(&c).into_iter().enumerate() {
            let (rx, ry) = ((c.x[k] - 0.3) / 2.0, (c.y[k] + 0.2) / 2.0);
            assert!((nx - rx).abs() < 1e-3 && (ny - ry).abs() < 1e-3);
        }
        assert!(self_intersection(&c).is_none());
    }

    /// On a circle the normals are radial whatever the spacing (the chord normal is not).
    #[test]
    fn normals_are_radial_on_an_unequally_spaced_circle() {
        let pts: Vec<(f64, f64)> = (0..40)
            .map(|k| {
                let u = std::f64::consts::TAU * k as f64 / 40.0;
                let a = u + 0.3 * u.sin();
                (2.0 * a.cos(), 2.0 * a.sin())
            })
            .collect();
        let c = Contour::polygon(&pts);
        for (k, (nx, ny)) in normals(&c).into_iter().enumerate() {
            let (rx, ry) = (c.x[k] / 2.0, c.y[k] / 2.0);
            assert!(
                (nx - rx).abs() < 1e-12 && (ny - ry).abs() < 1e-12,
                "point {k}: ({nx}, {ny}) vs ({rx}, {ry})"
            );
        }
    }

    #[test]
    fn figure_eight_crosses_itself() {
        let pts: Vec<(f64, f64)> = (0..64)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 64.0;
                (t.sin(), (2.0 * t).sin() * 0.5)
            })
            .collect();
        assert!(self_intersection(&Contour::polygon(&pts)).is_some());
    }

    /// The sweep finds the same first crossing as testing every pair in order.
    #[test]
    fn sweep_finds_the_first_crossing_of_all_pairs() {
        let first_of_all_pairs = |c: &Contour| {
            let n = c.len();
            let p = |k: usize| (c.x[k % n], c.y[k % n]);
            let side = |a: (f64, f64), b: (f64, f64), q: (f64, f64)| {
                (b.0 - a.0) * (q.1 - a.1) - (b.1 - a.1) * (q.0 - a.0)
            };
            (0..n).flat_map(|i| (i + 2..n).map(move |j| (i, j))).find(|&(i, j)| {
                let (a, b, q, r) = (p(i), p(i + 1), p(j), p(j + 1));
                !(i == 0 && j == n - 1)
                    && side(a, b, q) * side(a, b, r) < 0.0
                    && side(q, r, a) * side(q, r, b) < 0.0
            })
        };
        for (n, step, wobble) in
            [(40, 1, 0.0), (41, 3, 0.1), (50, 7, 0.3), (64, 13, 0.05), (30, 1, 0.9)]
        {
            let pts: Vec<(f64, f64)> = (0..n)
                .map(|k| {
                    let t = std::f64::consts::TAU * (k * step) as f64 / n as f64;
                    let r = 1.0 + wobble * (5.0 * t).sin() * ((k % 3) as f64 - 1.0);
                    (r * t.cos(), r * t.sin())
                })
                .collect();
            let c = Contour::polygon(&pts);
            let first = self_intersection(&c);
            assert_eq!(first, first_of_all_pairs(&c), "n {n}, step {step}, wobble {wobble}");
            assert_eq!(
                first.is_some(),
                step > 1,
                "n {n}, step {step}: stars cross, near-circles do not"
            );
        }
    }

    #[test]
    fn smoothing_keeps_constants_and_mean() {
        let v: Vec<f64> = (0..40).map(|k| if k < 20 { 1.0 } else { 3.0 }).collect();
        let s = smooth(&v, 0.25, 0.4);
        assert!((s.iter().sum::<f64>() - v.iter().sum::<f64>()).abs() < 1e-12);
        assert!(smooth(&[2.0; 30], 0.25, 0.4).iter().all(|&x| (x - 2.0).abs() < 1e-14));
    }

    /// A version of a function that fills a slice.
    type Fill<'a, T> = &'a dyn Fn(&mut [T]);

    /// The wide versions of the normals and curvatures give the portable version's bits, on
    /// contours of 2, 3 and many unequally spaced points.
    #[test]
    fn every_version_gives_the_same_normals_and_curvatures() {
        for n in [2, 3, 17, 101] {
            let pts: Vec<(f64, f64)> = (0..n)
                .map(|k| {
                    let u = std::f64::consts::TAU * k as f64 / n as f64;
                    let (r, a) = (2.0 + 0.3 * (3.0 * u).cos(), u + 0.2 * u.sin());
                    (r * a.cos(), r * a.sin())
                })
                .collect();
            let c = Contour::polygon(&pts);
            let seg = c.segment_lengths();
            let versions = |normals: Fill<(f64, f64)>, curvature: Fill<f64>| {
                let (mut nm, mut kp) = (vec![(0.0, 0.0); n], vec![0.0; n]);
                normals(&mut nm);
                curvature(&mut kp);
                nm.iter().flat_map(|&(a, b)| [a, b]).chain(kp).map(f64::to_bits).collect::<Vec<_>>()
            };
            let portable = versions(&|o| normals_portable(&c.x, &c.y, &seg, o), &|o| {
                curvature_portable(&c.x, &c.y, &seg, o)
            });
            #[cfg(target_arch = "x86_64")]
            {
                let (avx2, avx512) = crate::physics::simd::wide_support();
                if avx2 {
                    // SAFETY: the CPU supports AVX2 and FMA (wide_support).
                    let wide =
                        versions(&|o| unsafe { normals_avx2(&c.x, &c.y, &seg, o) }, &|o| unsafe {
                            curvature_avx2(&c.x, &c.y, &seg, o)
                        });
                    assert_eq!(wide, portable, "AVX2, {n} points");
                }
                if avx512 {
                    // SAFETY: the CPU supports AVX-512F and FMA (wide_support).
                    let wide = versions(
                        &|o| unsafe { normals_avx512(&c.x, &c.y, &seg, o) },
                        &|o| unsafe { curvature_avx512(&c.x, &c.y, &seg, o) },
                    );
                    assert_eq!(wide, portable, "AVX-512, {n} points");
                }
            }
        }
    }
}
