//! Symmetry: below the Turing band the homogeneous state is stable; mirror-symmetric data stays
//! mirror-symmetric.

use protocell::dispersion::{analyse, steady_state};

use crate::common::{fig3, founder, interior, max_nan, min_nan, run_for, scenario};

/// Below the Turing band the homogeneous steady state is stable: on a disc too small for any
/// unstable mode (the dipole's wavelength, 2πr/1.84, under the band's 4 µm), a 1% perturbation
/// decays and the fields return to the steady state that `steady_state` computes.
#[test]
fn below_the_turing_band_a_perturbed_disc_returns_to_the_homogeneous_steady_state() {
    let radius = 0.9;
    let s = scenario(&format!(
        "[lattice]\ndx_um = 0.125\ndt_s = 0.0005\n[membrane]\nrigid = true\ninitial_radius_um = {radius}\npermeability_um_s = {{ r1 = 0.0, r2 = 0.0, g1 = 0.0, g2 = 0.0, g0 = 0.0 }}\n"
    ));
    let d = analyse(&s.chemistry.kinetics(), &s.chemistry.d_um2_s, radius).unwrap();
    let fastest = d.disc_modes.iter().map(|m| m.rate_per_s).fold(d.homogeneous_rate_per_s, max_nan);
    assert!(fastest < 0.0, "no unstable mode fits a disc of {radius} µm: fastest rate {fastest}");
    let ss = steady_state(&s.chemistry.kinetics()).unwrap().to_array();
    let mut cell = founder(&s, 1);
    let deviation = |cell: &protocell::Protocell| {
        (0..4)
            .flat_map(|z| interior(cell, z).into_iter().map(move |c| (c / ss[z] - 1.0).abs()))
            .fold(0.0, max_nan)
    };
    let start = deviation(&cell);
    assert!(start > 1e-3, "the perturbation: {start:.2e}");
    // At least as fast as the slowest mode decays (−0.10/s; measured −0.22/s then −0.15/s), down
    // to round-off (2e-12).
    run_for(&mut cell, 100.0);
    let (now, bound) = (deviation(&cell), start * (fastest * 100.0).exp());
    println!("slowest mode {fastest:.4}/s; deviation {start:.2e} -> {now:.2e} in 100 s (bound {bound:.2e})");
    assert!(
        now <= bound,
        "the deviation decays slower than the slowest mode: {now:.2e} > {bound:.2e}"
    );
    run_for(&mut cell, 100.0);
    let end = deviation(&cell);
    assert!(end < 1e-10, "the disc stays {end:.2e} away from the steady state");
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
                worst = max_nan(worst, (a - b).abs() / a.abs().max(b.abs()).max(1e-300));
            }
        }
    }
    let g1 = interior(&cell, 2);
    let spread =
        g1.iter().cloned().fold(0.0, max_nan) - g1.iter().cloned().fold(f64::INFINITY, min_nan);
    assert!(spread > 0.5, "a pattern formed (g1 spread {spread} M)");
    assert!(worst <= 1e-12, "mirror asymmetry {worst}");
}
