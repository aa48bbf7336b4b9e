//! Chemical Langevin noise: it breaks the symmetry the initial state lacks, and its amounts are
//! accounted in the mass budget.

use protocell::observables::domains;

use crate::common::{fig3, founder, run_for};

#[test]
fn langevin_noise_alone_breaks_the_symmetry_of_a_homogeneous_disc() {
    let mut s = fig3();
    s.noise.initial_relative = 0.0;
    let mut quiet = founder(&s, 1);
    run_for(&mut quiet, 600.0);
    assert!(quiet.sample().polarization < 1e-9, "no noise, no pattern");
    s.noise.langevin = 1e-6;
    let mut halves = 0;
    for seed in 1..=3 {
        let mut noisy = founder(&s, seed);
        run_for(&mut noisy, 600.0);
        let n = domains(noisy.lattice(), noisy.masks(), noisy.fields());
        let p = noisy.sample().polarization;
        println!("seed {seed}: polarization {p:.3}, {n} domains");
        assert!(n >= 2, "seed {seed}: no pattern");
        halves += usize::from(p > 0.8 && n == 2);
    }
    // From white noise the r = 3 µm disc usually ends in two halves; a three-stripe state also occurs.
    assert!(halves >= 2, "{halves} of 3 seeds polarized into two halves");
}

#[test]
fn the_budget_accounts_for_the_noise() {
    let mut s = fig3();
    s.noise.langevin = 1e-4;
    let mut cell = founder(&s, 2);
    cell.enable_budget();
    let start = cell.totals().to_array();
    run_for(&mut cell, 100.0);
    let (end, net) = (cell.totals().to_array(), cell.budget().unwrap().net());
    let noise: Vec<f64> = cell.budget().unwrap().noise.iter().map(|n| n.value()).collect();
    for z in 0..5 {
        let err = (end[z] - start[z] - net[z]).abs() / end[z];
        assert!(err < 1e-11, "species {z}: {err:.2e}");
    }
    assert!(noise.iter().any(|n| n.abs() > 0.0), "the noise moved something: {noise:?}");
}
