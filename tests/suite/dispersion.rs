//! The dispersion relation of Table I chemistry (docs/model.md §2).

use protocell::dispersion::{analyse, growth_rate};

use crate::common::fig3;

#[test]
fn table_one_steady_state_band_and_fastest_modes() {
    let s = fig3();
    let d = analyse(&s.chemistry.kinetics(), &s.chemistry.d_um2_s, 3.0).unwrap();
    let ss = d.steady_state;
    assert!((ss.g1 - 0.540).abs() < 5e-4 && (ss.g2 - 0.540).abs() < 5e-4, "{ss:?}");
    assert!((ss.r1 - 0.195).abs() < 5e-4 && (ss.r2 - 0.195).abs() < 5e-4, "{ss:?}");
    let [lo, hi] = d.band_um.unwrap();
    assert!((lo - 4.0).abs() < 0.1 && (hi - 23.8).abs() < 0.3, "band {lo}..{hi}");
    assert!((d.fastest_wavelength_um - 8.1).abs() < 0.1, "{}", d.fastest_wavelength_um);
    assert!((d.fastest_rate_per_s - 0.13).abs() < 0.005, "{}", d.fastest_rate_per_s);
    assert_eq!((d.disc_fastest.n, d.disc_fastest.m), (1, 1), "the dipole leads at r = 3 µm");
    let rate = |n, m| d.disc_modes.iter().find(|x| x.n == n && x.m == m).unwrap().rate_per_s;
    assert!((rate(1, 1) - 0.121).abs() < 0.002 && (rate(2, 1) - 0.115).abs() < 0.002);
    assert!(d.homogeneous_rate_per_s < 0.0, "a Turing instability: the homogeneous mode is stable");
}

#[test]
fn band_edges_are_marginal_and_large_discs_prefer_higher_modes() {
    let s = fig3();
    let d = analyse(&s.chemistry.kinetics(), &s.chemistry.d_um2_s, 6.0).unwrap();
    let k = s.chemistry.kinetics();
    let jac = k.jacobian(d.steady_state.to_array());
    let dd = s.chemistry.d_um2_s.to_array();
    for edge in d.band_um.unwrap() {
        let q = std::f64::consts::TAU / edge;
        assert!(growth_rate(&jac, &dd, q).abs() < 1e-9, "rate at the edge {edge} µm");
    }
    assert!(
        d.disc_fastest.n >= 2 || d.disc_fastest.m >= 2,
        "r = 6 µm: fastest {:?}",
        d.disc_fastest
    );
}
