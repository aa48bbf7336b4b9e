//! A reference problem with a known answer: the growth rate of a small dipole perturbation of the
//! steady state in the r = 3 µm disc equals the rate of the disc's n = 1 mode.

use protocell::dispersion::analyse;

use crate::common::{fig3, founder, run_for};

#[test]
fn dipole_grows_at_the_rate_dispersion_predicts() {
    let mut s = fig3();
    s.noise.initial_relative = 0.0;
    let predicted = analyse(&s.chemistry.kinetics(), &s.chemistry.d_um2_s, 3.0)
        .unwrap()
        .disc_modes
        .iter()
        .find(|m| m.n == 1 && m.m == 1)
        .unwrap()
        .rate_per_s;
    let ss = s.initial.to_array();
    let mut cell = founder(&s, 1);
    let eps = 1e-4;
    cell.set_interior(|x, _| {
        [ss[0], ss[1], ss[2] * (1.0 + eps * x / 3.0), ss[3] * (1.0 - eps * x / 3.0), ss[4]]
    });
    let amplitude = |c: &protocell::Protocell| {
        let f = c.fields();
        (0..c.lattice().sites())
            .filter(|&i| c.masks().inside[i] > 0.0)
            .map(|i| (f.c[2][i] - f.c[3][i]) * c.lattice().centre(i).0)
            .sum::<f64>()
    };
    run_for(&mut cell, 20.0);
    let a0 = amplitude(&cell);
    run_for(&mut cell, 30.0);
    let a1 = amplitude(&cell);
    let measured = (a1 / a0).ln() / 30.0;
    println!("dipole growth: measured {measured:.4} s⁻¹, dispersion n = 1: {predicted:.4} s⁻¹");
    assert!((measured / predicted - 1.0).abs() < 0.10, "{measured} vs {predicted}");
    assert!(a1 / a0 < 1e3, "still linear: amplitude grew {}×", a1 / a0);
}
