//! Pure diffusion of a Gaussian on an open lattice against the analytic solution.

use protocell::cell::pipeline::{Physics, Protocell};
use protocell::physics::contour::Contour;
use protocell::population::identity::Identity;

use crate::common::{scenario, NO_REACTIONS};

/// Relative L2 error at t = 2 s of a Gaussian of initial variance 2 D t0 (t0 = 1 s), D = 1 µm²/s,
/// on a 24 µm square, far from its walls.
fn gaussian_error(dx: f64) -> f64 {
    let dt = 0.2 * dx * dx;
    let s = scenario(&format!(
        "[lattice]\ndx_um = {dx}\ndt_s = {dt}\n[chemistry]\n{NO_REACTIONS}d_um2_s = {{ r1 = 1.0, r2 = 1.0, g1 = 1.0, g2 = 1.0, g0 = 1.0 }}\n\
         [membrane]\nrigid = true\npermeability_um_s = {{ r1 = 0.0, r2 = 0.0, g1 = 0.0, g2 = 0.0, g0 = 0.0 }}\n[noise]\ninitial_relative = 0.0\n"
    ));
    let physics = std::sync::Arc::new(Physics::from_scenario(&s));
    let h = 12.0;
    let mut cell = Protocell::with_contour(
        &physics,
        1,
        Identity::founder(0),
        Contour::polygon(&[(-h, -h), (h, -h), (h, h), (-h, h)]),
    );
    let exact = |x: f64, y: f64, t: f64| {
        let tau = 1.0 + t; // D (t0 + t) with D = 1
        (-(x * x + y * y) / (4.0 * tau)).exp() / (4.0 * std::f64::consts::PI * tau)
    };
    cell.set_interior(|x, y| [exact(x, y, 0.0); 5]);
    let steps = (2.0 / dt).round() as u64;
    cell.advance(steps);
    let t = steps as f64 * dt;
    let (mut num, mut den) = (0.0, 0.0);
    for (i, &m) in cell.masks().inside.iter().enumerate() {
        if m > 0.0 {
            let (x, y) = cell.lattice().centre(i);
            let e = exact(x, y, t);
            num += (cell.fields().c[0][i] - e).powi(2);
            den += e * e;
        }
    }
    (num / den).sqrt()
}

#[test]
fn gaussian_matches_analytic_solution_with_second_order_convergence() {
    let coarse = gaussian_error(0.5);
    let fine = gaussian_error(0.25);
    println!(
        "relative L2 error: dx = 0.5: {coarse:.3e}, dx = 0.25: {fine:.3e}, ratio {:.2}",
        coarse / fine
    );
    assert!(coarse < 1e-2, "dx = 0.5 error {coarse}");
    assert!(fine < coarse / 3.0, "error must fall roughly as dx²: {coarse} -> {fine}");
}
