//! Reference problems with known answers for the contour solver (`membrane::motion::evolve`):
//! curve-shortening flow, a prescribed normal velocity field, and redistribution alone.

use crate::common::{max_nan, min_nan};
use protocell::physics::contour::{norm, Contour};
use protocell::physics::membrane::geometry::normals;
use protocell::physics::membrane::motion::evolve;
use protocell::physics::membrane::spline::spline_resample;

/// An ellipse with semi-axes a, b as a polygon of n points at equal steps of the parametric angle
/// (so unequally spaced in arclength when a ≠ b).
fn ellipse(a: f64, b: f64, n: usize) -> Contour {
    let pts: Vec<(f64, f64)> = (0..n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            (a * t.cos(), b * t.sin())
        })
        .collect();
    Contour::polygon(&pts)
}

/// Distance from a point to the polygon `c`.
fn to_polygon(c: &Contour, px: f64, py: f64) -> f64 {
    (0..c.len())
        .map(|k| {
            let j = (k + 1) % c.len();
            let (tx, ty) = (c.x[j] - c.x[k], c.y[j] - c.y[k]);
            let s =
                (((px - c.x[k]) * tx + (py - c.y[k]) * ty) / (tx * tx + ty * ty)).clamp(0.0, 1.0);
            norm(c.x[k] + s * tx - px, c.y[k] + s * ty - py)
        })
        .fold(f64::INFINITY, min_nan)
}

/// Symmetric Hausdorff distance between two polygons (over their vertices), µm.
fn distance(a: &Contour, b: &Contour) -> f64 {
    let one = |p: &Contour, q: &Contour| {
        (0..p.len()).map(|k| to_polygon(q, p.x[k], p.y[k])).fold(0.0, max_nan)
    };
    one(a, b).max(one(b, a))
}

/// Largest over smallest distance from the centroid: 1 for a circle.
fn aspect(c: &Contour) -> f64 {
    let (cx, cy) = c.centroid();
    let r: Vec<f64> = (0..c.len()).map(|k| norm(c.x[k] - cx, c.y[k] - cy)).collect();
    r.iter().cloned().fold(0.0, max_nan) / r.iter().cloned().fold(f64::INFINITY, min_nan)
}

/// Largest over smallest segment length.
fn spacing_ratio(c: &Contour) -> f64 {
    let s = c.segment_lengths();
    s.iter().cloned().fold(0.0, max_nan) / s.iter().cloned().fold(f64::INFINITY, min_nan)
}

/// Runs the solver for `t` s in steps of `dt` with normal velocity `v(x, y)`, tension `tension`.
fn run(
    mut c: Contour,
    v: impl Fn(f64, f64) -> f64,
    tension: f64,
    t: f64,
    dt: f64,
    spacing: f64,
) -> Contour {
    let steps = (t / dt).round() as usize;
    for _ in 0..steps {
        let vel: Vec<f64> = (0..c.len()).map(|k| v(c.x[k], c.y[k])).collect();
        c = evolve(&c, &normals(&c), &vel, (tension, 0.0), dt, spacing);
    }
    c
}

/// Curve-shortening flow x_t = T x_ss: dA/dt = −2πT exactly for any simple closed curve (the
/// integral of curvature is 2π), and an ellipse rounds up (Gage-Hamilton) at about the rate of
/// the linearised flow. The area error of the implicit step is first order in Δt (it halves when
/// Δt halves), and its extrapolation to Δt → 0 misses the exact area by an error that falls
/// with the spacing (measured: 5.4e-4 at h = 0.2 µm, 2.0e-4 at 0.1 µm, order ≈ 1.4).
#[test]
fn curve_shortening_loses_area_at_two_pi_t_and_rounds_an_ellipse() {
    let (tension, t) = (0.5, 2.0);
    // Relative area error at time t with spacing h and step dt, against −2πT t from the start.
    let err = |h: f64, dt: f64| {
        let start = spline_resample(&ellipse(3.0, 1.5, 400), (14.5 / h).round() as usize);
        let exact = start.area() - std::f64::consts::TAU * tension * t;
        (run(start, |_, _| 0.0, tension, t, dt, h).area() - exact) / exact
    };
    let (e1, e2, e3) = (err(0.1, 0.04), err(0.1, 0.02), err(0.1, 0.01));
    let extrapolated = |h: f64| 2.0 * err(h, 0.01) - err(h, 0.02);
    let (x_coarse, x_fine) = (extrapolated(0.2), extrapolated(0.1));
    println!(
        "curve shortening: relative area error {e1:.2e}, {e2:.2e}, {e3:.2e} at Δt 0.04, 0.02, 0.01 s (h = 0.1 µm); \
         extrapolated to Δt → 0: {x_coarse:.1e} (h = 0.2 µm), {x_fine:.1e} (h = 0.1 µm)"
    );
    assert!(e3.abs() < 5e-3, "area {e3:.2e} from −2πT t");
    assert!(x_fine.abs() < 5e-4, "the Δt → 0 limit misses −2πT t by {x_fine:.1e}");
    assert!(
        x_coarse.abs() / x_fine.abs() > 2.0,
        "the limit converges in h: {x_coarse:.1e} → {x_fine:.1e}"
    );
    for (coarse, fine) in [(e1, e2), (e2, e3)] {
        let order = (coarse / fine).log2();
        assert!((0.8..1.3).contains(&order), "order {order:.2} in Δt ({coarse:.2e} → {fine:.2e})");
    }
    let start = spline_resample(&ellipse(3.0, 1.5, 400), 145);
    let mut c = start.clone();
    let mut last = aspect(&c);
    assert!(last > 1.9);
    for _ in 0..6 {
        c = run(c, |_, _| 0.0, tension, 0.5, 0.01, 0.1);
        let now = aspect(&c);
        assert!(now < last, "the aspect ratio falls monotonically: {last:.4} → {now:.4}");
        last = now;
    }
    // Near a circle the mode-2 deformation over the radius decays as r² (∝ A) under curve
    // shortening: aspect − 1 falls roughly as the area does.
    let (shrink, rounding) = (c.area() / start.area(), (last - 1.0) / (aspect(&start) - 1.0));
    println!("after 3 s: area × {shrink:.3}, aspect − 1 × {rounding:.3}");
    assert!(
        shrink < 0.4 && (0.5 * shrink..1.2 * shrink).contains(&rounding),
        "area × {shrink:.3}, aspect − 1 × {rounding:.3}"
    );
}

/// A prescribed, non-uniform normal velocity field in the plane: the contours reached with membrane
/// steps of 12 chemistry steps (0.1 s) and of one (0.0083 s) differ by O(Δt), and the difference
/// falls about twofold when Δt halves.
#[test]
fn a_prescribed_velocity_field_converges_at_first_order_in_the_step() {
    let v = |x: f64, y: f64| {
        let th = y.atan2(x);
        0.05 + 0.1 * (2.0 * th).cos() + 0.05 * (3.0 * th).sin()
    };
    let start = Contour::circle(0.0, 0.0, 2.0, 0.25);
    let (t, h) = (4.0, 0.25);
    let reference = run(start.clone(), v, 0.0, t, 0.1 / 12.0, h);
    let gap = |dt: f64| distance(&run(start.clone(), v, 0.0, t, dt, h), &reference);
    let (g1, g2, g3) = (gap(0.1), gap(0.05), gap(0.025));
    println!(
        "prescribed field: distance to the Δt = 0.0083 s contour {g1:.2e}, {g2:.2e}, {g3:.2e} µm at 0.1, 0.05, 0.025 s"
    );
    assert!(
        g1 < 0.01,
        "the 0.1 s step ends {g1:.3} µm from the fine one (moved ≈ {:.1} µm)",
        0.2 * t
    );
    assert!(g1 / g2 > 1.6 && g2 / g3 > 1.4, "first order: {g1:.2e} → {g2:.2e} → {g3:.2e}");
    assert!(
        spacing_ratio(&reference) < 1.1,
        "points stay equally spaced: ratio {:.3}",
        spacing_ratio(&reference)
    );
}

/// With zero normal velocity the tangential redistribution alone evens out the spacing of an
/// ellipse sampled at equal parametric angles and leaves the curve where it was: points move along
/// the osculating circles of the polygon, so they leave the ellipse only by the error of its
/// discrete curvature and normals (a fraction of the sag of one chord, of second order in the
/// spacing: it falls about fourfold when the spacing halves), and area and length
/// change by less than the polygon's own O(h²) departure from the ellipse.
#[test]
fn redistribution_alone_evens_the_spacing_and_keeps_the_shape() {
    let (a, b) = (3.0, 1.2);
    let exact_area = std::f64::consts::PI * a * b;
    let exact_length =
        std::f64::consts::PI * (3.0 * (a + b) - ((3.0 * a + b) * (a + 3.0 * b)).sqrt());
    let trial = |n: usize| {
        let c = ellipse(a, b, n);
        let h = c.length() / c.len() as f64;
        let (area, length) = (c.area(), c.length());
        let before = spacing_ratio(&c);
        let out = run(c, |_, _| 0.0, 0.0, 20.0, 0.1, h);
        let after = spacing_ratio(&out);
        let off = (0..out.len())
            .map(|k| (((out.x[k] / a).powi(2) + (out.y[k] / b).powi(2)).sqrt() - 1.0).abs() * b)
            .fold(0.0, max_nan);
        let sag = h * h / (8.0 * b * b / a);
        println!("redistribution, {n} points: spacing ratio {before:.2} → {after:.4}; off the ellipse {off:.1e} µm, chord sag {sag:.1e} µm");
        assert!(before > 2.0 && after < 1.02, "spacing ratio {before:.2} → {after:.4}");
        assert!(
            off < 0.15 * sag,
            "points {off:.1e} µm off the ellipse (one chord's sag {sag:.1e})"
        );
        let (sag_a, sag_l) = ((area / exact_area - 1.0).abs(), (length / exact_length - 1.0).abs());
        assert!(
            (out.area() / area - 1.0).abs() < sag_a,
            "area {area} → {} (polygon vs ellipse {sag_a:.1e})",
            out.area()
        );
        assert!(
            (out.length() / length - 1.0).abs() < sag_l,
            "length {length} → {} ({sag_l:.1e})",
            out.length()
        );
        off
    };
    let (coarse, fine) = (trial(120), trial(240));
    assert!(coarse / fine > 3.0, "second order in the spacing: {coarse:.1e} → {fine:.1e} µm");
}
