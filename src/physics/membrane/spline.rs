//! Periodic cubic-spline resampling of a closed contour: the interpolant used when the number of
//! characteristic points must change. Unlike linear resampling, whose chords cut every corner by
//! O(h² κ) and so act as a contour diffusion when repeated, the spline's error is O(h⁴), and it is
//! applied only when the point count changes, not at every membrane step.

use crate::physics::contour::Contour;

/// Solves the cyclic tridiagonal system `sub[i] x[i−1] + diag[i] x[i] + sup[i] x[i+1] = rhs[i]`
/// (indices mod n, n ≥ 3) by the Sherman-Morrison correction of the Thomas algorithm. The matrices
/// met here (spline second derivatives) are strictly diagonally dominant.
fn solve_cyclic(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Vec<f64> {
    let n = diag.len();
    let (alpha, beta) = (sup[n - 1], sub[0]);
    let gamma = -diag[0];
    let mut d = diag.to_vec();
    d[0] -= gamma;
    d[n - 1] -= alpha * beta / gamma;
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = alpha;
    let x = solve_tridiagonal(sub, &d, sup, rhs);
    let z = solve_tridiagonal(sub, &d, sup, &u);
    let fact = (x[0] + beta * x[n - 1] / gamma) / (1.0 + z[0] + beta * z[n - 1] / gamma);
    x.iter().zip(&z).map(|(xi, zi)| xi - fact * zi).collect()
}

/// Thomas algorithm; `sub[0]` and `sup[n − 1]` are ignored.
fn solve_tridiagonal(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Vec<f64> {
    let n = diag.len();
    let (mut c, mut x) = (vec![0.0; n], vec![0.0; n]);
    c[0] = sup[0] / diag[0];
    x[0] = rhs[0] / diag[0];
    for i in 1..n {
        let m = diag[i] - sub[i] * c[i - 1];
        c[i] = sup[i] / m;
        x[i] = (rhs[i] - sub[i] * x[i - 1]) / m;
    }
    for i in (0..n - 1).rev() {
        x[i] -= c[i] * x[i + 1];
    }
    x
}

/// Second derivatives of the periodic cubic spline through `v` at knots spaced `h` (h[k] from knot
/// k to k + 1).
fn second_derivatives(v: &[f64], h: &[f64]) -> Vec<f64> {
    let n = v.len();
    let prev = |k: usize| (k + n - 1) % n;
    let slope = |k: usize| (v[(k + 1) % n] - v[k]) / h[k];
    let sub: Vec<f64> = (0..n).map(|k| h[prev(k)]).collect();
    let diag: Vec<f64> = (0..n).map(|k| 2.0 * (h[prev(k)] + h[k])).collect();
    let rhs: Vec<f64> = (0..n).map(|k| 6.0 * (slope(k) - slope(prev(k)))).collect();
    solve_cyclic(&sub, &diag, h, &rhs)
}

/// The contour resampled to `n` points at equal steps of the chord-length parameter of the periodic
/// cubic spline through its points, starting at point 0.
pub fn spline_resample(c: &Contour, n: usize) -> Contour {
    let m = c.len();
    let h: Vec<f64> = c.segment_lengths().into_iter().map(|s| s.max(1e-12)).collect();
    let total: f64 = h.iter().sum();
    let (mx, my) = (second_derivatives(&c.x, &h), second_derivatives(&c.y, &h));
    let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut seg, mut start) = (0, 0.0);
    for j in 0..n {
        let t = total * j as f64 / n as f64;
        while seg + 1 < m && start + h[seg] <= t {
            start += h[seg];
            seg += 1;
        }
        let (k, k1, hk) = (seg, (seg + 1) % m, h[seg]);
        let (a, b) = ((start + hk - t) / hk, (t - start) / hk);
        let eval = |v: &[f64], dd: &[f64]| {
            a * v[k]
                + b * v[k1]
                + ((a * a * a - a) * dd[k] + (b * b * b - b) * dd[k1]) * hk * hk / 6.0
        };
        x.push(eval(&c.x, &mx));
        y.push(eval(&c.y, &my));
    }
    Contour { x, y }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::max_nan;

    fn radii(c: &Contour) -> impl Iterator<Item = f64> + '_ {
        c.x.iter().zip(&c.y).map(|(x, y)| x.hypot(*y))
    }

    #[test]
    fn cyclic_solver_solves() {
        let n = 7;
        let sub: Vec<f64> = (0..n).map(|k| 0.5 + 0.1 * k as f64).collect();
        let sup: Vec<f64> = (0..n).map(|k| 0.3 - 0.02 * k as f64).collect();
        let diag: Vec<f64> = (0..n).map(|k| 3.0 + 0.2 * k as f64).collect();
        let rhs: Vec<f64> = (0..n).map(|k| (k as f64).sin()).collect();
        let x = solve_cyclic(&sub, &diag, &sup, &rhs);
        for i in 0..n {
            let lhs = sub[i] * x[(i + n - 1) % n] + diag[i] * x[i] + sup[i] * x[(i + 1) % n];
            assert!((lhs - rhs[i]).abs() < 1e-12, "row {i}: {lhs} vs {}", rhs[i]);
        }
    }

    /// Resampling a circle's polygon stays on the circle to O(h⁴): the error falls about 16-fold
    /// when the spacing halves (linear resampling: 4-fold, and 10⁴ times larger at h = 0.25 µm).
    #[test]
    fn a_circle_stays_a_circle_to_fourth_order() {
        let r = 2.0;
        let error = |spacing: f64| {
            let c = Contour::circle(0.0, 0.0, r, spacing);
            let out = spline_resample(&c, c.len() + 3);
            radii(&out).map(|q| (q - r).abs()).fold(0.0, max_nan)
        };
        // 32 and 64 points.
        let (coarse, fine) = (error(0.5), error(0.2));
        assert!(coarse < 2e-4, "error {coarse} µm at h = 0.5 µm");
        assert!(coarse / fine > 12.0, "order: {coarse} → {fine}");
    }

    #[test]
    fn resampling_to_the_same_knots_returns_them() {
        let c = Contour::circle(0.3, -0.1, 1.5, 0.25);
        let out = spline_resample(&c, c.len());
        for k in 0..c.len() {
            assert!(
                (out.x[k] - c.x[k]).abs() < 1e-12 && (out.y[k] - c.y[k]).abs() < 1e-12,
                "point {k}"
            );
        }
    }
}
