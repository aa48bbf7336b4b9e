//! Division (docs/model.md §5): a neck is detected, never scheduled; the contour is cut there into
//! two closed contours and the lattice content is split between them, conserving amounts to
//! round-off.

use serde::{Deserialize, Serialize};

use crate::physics::contour::{norm, Contour};
use crate::physics::fields::Fields;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::membrane::geometry::{arclengths, resample};
use crate::physics::remap::nearest_interior;
use crate::physics::simd::multiversion;
use crate::physics::species::PerSpecies;

/// Two contour points, more than a quarter of the length apart along the contour, closer than the
/// neck threshold in the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neck {
    pub i: usize,
    pub j: usize,
    /// Distance between the two points, µm.
    pub width_um: f64,
}

multiversion! {
    /// The narrowest neck of `c`, if one is narrower than `threshold` (among equally narrow ones,
    /// the first by i, then j). For each point, the squared distances to the later points are
    /// computed in one vector pass (+∞ for points not more than a quarter of the length away along
    /// the contour), and only points with a later point within the threshold are looked at again.
    pub fn find_neck / find_neck_portable, find_neck_avx2, find_neck_avx512(c: &Contour, threshold: f64) -> Option<Neck> {
        let (s, l) = arclengths(c);
        let n = c.len();
        // Pairs surely farther apart than the threshold skip the square root.
        let cutoff2 = threshold * threshold * (1.0 + 1e-9);
        let mut d2 = vec![0.0; n];
        let mut best: Option<Neck> = None;
        for i in 0..n {
            let (xi, yi, si) = (c.x[i], c.y[i], s[i]);
            let m = n - i - 1;
            let (xs, ys, ss, out) = (&c.x[i + 1..], &c.y[i + 1..], &s[i + 1..], &mut d2[..m]);
            let mut near = 0usize;
            for k in 0..m {
                let along = (ss[k] - si).min(l - (ss[k] - si));
                let (dx, dy) = (xi - xs[k], yi - ys[k]);
                let q = if along <= 0.25 * l { f64::INFINITY } else { dx * dx + dy * dy };
                out[k] = q;
                near += usize::from(q <= cutoff2);
            }
            if near == 0 {
                continue;
            }
            for (k, &q) in out.iter().enumerate() {
                if q > cutoff2 {
                    continue;
                }
                let (j, d) = (i + 1 + k, q.sqrt());
                let narrower =
                    best.is_none_or(|b| d < b.width_um || (d == b.width_um && (i, j) < (b.i, b.j)));
                if d < threshold && narrower {
                    best = Some(Neck { i, j, width_um: d });
                }
            }
        }
        best
    }
}

/// The waist of `c`: the narrowest distance between two points more than a quarter of the
/// length apart along the contour, µm (R√2 for a circle of radius R; the neck width as a neck
/// closes). Every such pair is closer than half the length.
pub fn waist(c: &Contour) -> f64 {
    find_neck(c, 0.5 * c.length()).map_or(f64::NAN, |n| n.width_um)
}

/// Cuts `c` at the neck into the two closed contours i..=j and j..=i, resampled to `spacing`.
pub fn cut(c: &Contour, neck: &Neck, spacing: f64) -> [Contour; 2] {
    let n = c.len();
    let run = |from: usize, to: usize| {
        let len = (to + n - from) % n + 1;
        let idx = (0..len).map(|k| (from + k) % n);
        let pts: Vec<(f64, f64)> = idx.map(|k| (c.x[k], c.y[k])).collect();
        resample(&Contour::polygon(&pts), spacing)
    };
    [run(neck.i, neck.j), run(neck.j, neck.i)]
}

/// One daughter's share of the parent's lattice.
#[derive(Debug, Clone, PartialEq)]
pub struct Share {
    pub lattice: Lattice,
    pub masks: Masks,
    pub fields: Fields,
}

/// Splits the parent's interior content between the two contours. Each parent interior site goes to
/// the contour that contains its centre (or the nearer one, for sites in the cut); on the
/// daughter's own lattice it lands on the same site if that site is interior, else on the nearest
/// interior sites. Every amount goes to exactly one daughter.
pub fn split(
    lattice: &Lattice,
    masks: &Masks,
    fields: &Fields,
    parts: &[Contour; 2],
    margin: f64,
    bath: &PerSpecies<f64>,
) -> [Share; 2] {
    let dx = lattice.dx;
    let mut shares = parts.clone().map(|c| {
        let lat = Lattice::around(&c, dx, margin);
        let m = Masks::classify(&lat, &c);
        let f = Fields::filled(&m, &PerSpecies::default(), bath);
        Share { lattice: lat, masks: m, fields: f }
    });
    for i in (0..lattice.sites()).filter(|&i| masks.inside[i] > 0.0) {
        let (x, y) = lattice.centre(i);
        let owner = if parts[0].contains(x, y) {
            0
        } else if parts[1].contains(x, y) {
            1
        } else {
            usize::from(distance(&parts[1], x, y) < distance(&parts[0], x, y))
        };
        let share = &mut shares[owner];
        let target = share.lattice.local(lattice.global(i));
        let receivers = match target {
            Some(t) if share.masks.inside[t] > 0.0 => vec![t],
            Some(t) => nearest_interior(&share.lattice, &share.masks, t),
            None => nearest_interior_to(share, x, y),
        };
        let w = 1.0 / receivers.len().max(1) as f64;
        for z in 0..5 {
            for &r in &receivers {
                share.fields.c[z][r] += fields.c[z][i] * w;
            }
        }
    }
    shares
}

fn nearest_interior_to(share: &Share, x: f64, y: f64) -> Vec<usize> {
    let d = |k: usize| {
        let (a, b) = share.lattice.centre(k);
        norm(a - x, b - y)
    };
    (0..share.lattice.sites())
        .filter(|&k| share.masks.inside[k] > 0.0)
        .min_by(|&a, &b| d(a).total_cmp(&d(b)))
        .into_iter()
        .collect()
}

/// Distance from a point to the nearest vertex of a contour.
fn distance(c: &Contour, x: f64, y: f64) -> f64 {
    c.x.iter().zip(&c.y).map(|(&a, &b)| norm(a - x, b - y)).fold(f64::INFINITY, f64::min)
}

/// Where a daughter's length target (eq. 15) restarts at division.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DaughterLength {
    /// From the membrane it inherits: its contour without the segment that closes the cut, so
    /// that the sisters' targets add up to the mother's membrane (lipid is conserved at the cut).
    Inherited,
    /// From its whole contour, closing segment included (docs/model.md §5 as written).
    Contour,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A circle's waist is R√2 (the chord across a quarter of it), to the marker spacing.
    #[test]
    fn a_circles_waist_is_r_root_two() {
        for r in [1.5, 3.0] {
            let w = waist(&Contour::circle(0.0, 0.0, r, 0.1));
            assert!((w / (r * 2f64.sqrt()) - 1.0).abs() < 0.01, "r = {r}: waist {w}");
        }
    }

    /// A dumbbell: two discs of radius 1.5 joined by a waist of half-width `w`.
    fn dumbbell(w: f64) -> Contour {
        let pts: Vec<(f64, f64)> = (0..400)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 400.0;
                let (x, y) = (3.0 * t.cos(), 1.5 * t.sin());
                (x, y * (w + (1.0 - w) * (x / 3.0).powi(2)).sqrt())
            })
            .collect();
        resample(&Contour::polygon(&pts), 0.25)
    }

    #[test]
    fn neck_found_only_when_narrow() {
        assert!(find_neck(&dumbbell(0.9), 1.0).is_none());
        let neck = find_neck(&dumbbell(0.02), 1.0).expect("a pinched waist is a neck");
        assert!(neck.width_um < 1.0);
        let (xi, xj) = (dumbbell(0.02).x[neck.i], dumbbell(0.02).x[neck.j]);
        assert!(xi.abs() < 0.3 && xj.abs() < 0.3, "the neck is at the waist");
    }

    /// Every version of the search finds the neck that testing every pair in order finds.
    #[test]
    fn the_search_finds_the_neck_of_all_pairs() {
        let all_pairs = |c: &Contour, threshold: f64| {
            let (s, l) = arclengths(c);
            let mut best: Option<Neck> = None;
            for i in 0..c.len() {
                for j in i + 1..c.len() {
                    let along = (s[j] - s[i]).min(l - (s[j] - s[i]));
                    let d = norm(c.x[i] - c.x[j], c.y[i] - c.y[j]);
                    if along > 0.25 * l && d < threshold && best.is_none_or(|b| d < b.width_um) {
                        best = Some(Neck { i, j, width_um: d });
                    }
                }
            }
            best
        };
        for (w, angle) in [(0.02, 0.0), (0.1, 0.7), (0.3, 1.6), (0.9, 0.2)] {
            let d = dumbbell(w);
            let (sin, cos) = f64::sin_cos(angle);
            let pts: Vec<(f64, f64)> =
                d.x.iter()
                    .zip(&d.y)
                    .map(|(&x, &y)| (cos * x - sin * y, sin * x + cos * y))
                    .collect();
            let c = Contour::polygon(&pts);
            for threshold in [0.5, 1.0, 2.0] {
                let expected = all_pairs(&c, threshold);
                let at = format!("w {w}, angle {angle}, threshold {threshold}");
                assert_eq!(find_neck(&c, threshold), expected, "{at}");
                assert_eq!(find_neck_portable(&c, threshold), expected, "{at}, portable");
                #[cfg(target_arch = "x86_64")]
                {
                    let (avx2, avx512) = crate::physics::simd::wide_support();
                    if avx2 {
                        // SAFETY: the CPU supports AVX2 and FMA (wide_support).
                        let found = unsafe { find_neck_avx2(&c, threshold) };
                        assert_eq!(found, expected, "{at}, AVX2");
                    }
                    if avx512 {
                        // SAFETY: the CPU supports AVX-512F and FMA (wide_support).
                        let found = unsafe { find_neck_avx512(&c, threshold) };
                        assert_eq!(found, expected, "{at}, AVX-512");
                    }
                }
            }
        }
    }

    #[test]
    fn split_conserves_amounts() {
        let c = dumbbell(0.02);
        let lat = Lattice::around(&c, 0.5, 1.0);
        let masks = Masks::classify(&lat, &c);
        let mut fields = Fields::filled(
            &masks,
            &PerSpecies::new(0.2, 0.2, 0.5, 0.5, 1.0),
            &PerSpecies::default(),
        );
        for (i, v) in fields.c[2].iter_mut().enumerate() {
            *v *= 1.0 + lat.centre(i).0;
        }
        let before = fields.totals(&lat, &masks).to_array();
        let neck = find_neck(&c, 1.0).unwrap();
        let parts = cut(&c, &neck, 0.25);
        let shares = split(&lat, &masks, &fields, &parts, 1.0, &PerSpecies::default());
        let after: Vec<f64> = (0..5)
            .map(|z| {
                shares.iter().map(|s| s.fields.totals(&s.lattice, &s.masks).to_array()[z]).sum()
            })
            .collect();
        for z in 0..5 {
            assert!(
                (after[z] - before[z]).abs() <= 1e-12 * before[z],
                "species {z}: {} vs {}",
                after[z],
                before[z]
            );
        }
        let (a0, a1) = (parts[0].area(), parts[1].area());
        assert!((a0 / a1 - 1.0).abs() < 0.05, "symmetric halves: {a0} {a1}");
    }
}
