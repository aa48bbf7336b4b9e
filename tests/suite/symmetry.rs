//! Symmetry: the homogeneous state stays homogeneous without noise; mirror-symmetric data stays
//! mirror-symmetric.

use protocell::dispersion::steady_state;

use crate::common::{fig3, founder, interior, run_for, scenario};

#[test]
fn homogeneous_steady_state_stays_homogeneous_without_noise() {
    let s = scenario("[membrane]\nrigid = true\ninitial_radius_um = 3.0\npermeability_um_s = { r1 = 0.0, r2 = 0.0, g1 = 0.0, g2 = 0.0, g0 = 0.0 }\n[noise]\ninitial_relative = 0.0\n");
    let mut cell = founder(&s, 1);
    run_for(&mut cell, 300.0);
    let ss = steady_state(&s.chemistry.kinetics()).unwrap().to_array();
    for z in 0..4 {
        let v = interior(&cell, z);
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &c| (a.min(c), b.max(c)));
        assert!(hi - lo <= 1e-12 * hi, "species {z}: spread {}", hi - lo);
        assert!((hi / ss[z] - 1.0).abs() < 1e-9, "species {z} left the steady state: {hi} vs {}", ss[z]);
    }
}

#[test]
fn mirror_symmetric_initial_data_stays_mirror_symmetric() {
    let mut s = fig3();
    s.noise.initial_relative = 0.0;
    let mut cell = founder(&s, 1);
    let ss = s.initial.to_array();
    // Asymmetric in y, symmetric in x, with enough structure to seed a pattern.
    cell.set_interior(|x, y| {
        let p = 0.02 * (1.3 * y + 0.7 * x * x).sin();
        [ss[0], ss[1], ss[2] * (1.0 + p), ss[3] * (1.0 - p), ss[4]]
    });
    run_for(&mut cell, 300.0);
    let lat = *cell.lattice();
    assert!((lat.x0 + lat.nx as f64 * lat.dx / 2.0).abs() < 1e-12, "lattice centred on the disc");
    let mut worst: f64 = 0.0;
    for z in 0..5 {
        let c = &cell.fields().c[z];
        for j in 0..lat.ny {
            for i in 0..lat.nx {
                let (a, b) = (c[j * lat.nx + i], c[j * lat.nx + lat.nx - 1 - i]);
                worst = worst.max((a - b).abs() / a.abs().max(b.abs()).max(1e-300));
            }
        }
    }
    let g1 = interior(&cell, 2);
    let spread = g1.iter().cloned().fold(0.0, f64::max) - g1.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 0.5, "a pattern formed (g1 spread {spread} M)");
    assert!(worst <= 1e-12, "mirror asymmetry {worst}");
}
