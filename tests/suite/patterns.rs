//! Fig. 3: a rigid disc of r = 3 µm polarizes into two halves; a disc of r = 6 µm forms stripes.

use protocell::physics::observables::domains;

use crate::common::{fig3, founder, run_for};

#[test]
fn fig3_disc_of_radius_3_polarizes_into_two_halves() {
    let s = fig3();
    for seed in [1, 2, 3] {
        let mut cell = founder(&s, seed);
        run_for(&mut cell, 600.0);
        let p = cell.sample().polarization;
        let n = domains(cell.lattice(), cell.masks(), cell.fields());
        println!("seed {seed}: polarization {p:.3}, domains {n}");
        assert!(p >= 0.8, "seed {seed}: centroids {p:.3} r apart");
        assert_eq!(n, 2, "seed {seed}: one g1 half and one g2 half");
    }
}

#[test]
fn disc_of_radius_6_forms_several_stripes() {
    let mut s = fig3();
    s.membrane.initial_radius_um = 6.0;
    for seed in [1, 2] {
        let mut cell = founder(&s, seed);
        run_for(&mut cell, 600.0);
        let p = cell.sample().polarization;
        let n = domains(cell.lattice(), cell.masks(), cell.fields());
        println!("r = 6, seed {seed}: polarization {p:.3}, domains {n}");
        assert!(n >= 3, "seed {seed}: {n} domains; expected stripes");
        assert!(p < 0.5, "seed {seed}: polarization {p:.3}; expected no single dipole");
    }
}
