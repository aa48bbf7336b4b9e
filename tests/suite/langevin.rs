//! Chemical Langevin noise: it breaks the symmetry the initial state lacks, and its amounts are
//! accounted in the mass budget.

use protocell::physics::noise::{langevin_step, CellRng};
use protocell::physics::observables::domains;

use crate::common::{fig3, founder, run_for};

/// The kicks have the covariance of the chemical Langevin equation: Σ_j ν_j ν_jᵀ r_j dt w over the
/// eight channels, species by species and between species, within 5 standard errors of the sample
/// (about 22 000 sites' kicks), and mean zero.
#[test]
fn the_kicks_have_the_covariance_of_the_chemical_langevin_equation() {
    let s = fig3();
    let mut cell = founder(&s, 1);
    let c = [0.3, 0.25, 0.6, 0.45, 0.2];
    cell.set_interior(|_, _| c);
    let (k, dt, w) = (s.chemistry.kinetics(), 0.005, 1e-6);
    let mut expected = [[0.0; 5]; 5];
    for (rate, nu) in k.channels(c) {
        for a in 0..5 {
            for b in 0..5 {
                expected[a][b] += nu[a] * nu[b] * rate * dt * w;
            }
        }
    }
    let mut rng = CellRng::new(9, 0);
    let (mut sum, mut cov, mut n) = ([0.0; 5], [[0.0; 5]; 5], 0.0);
    for _ in 0..200 {
        let mut f = cell.fields().clone();
        langevin_step(cell.lattice(), &mut f, cell.masks(), &k, dt * w, &mut rng, None);
        for i in (0..cell.lattice().sites()).filter(|&i| cell.masks().inside[i] > 0.0) {
            let d: [f64; 5] = std::array::from_fn(|z| f.c[z][i] - c[z]);
            for a in 0..5 {
                sum[a] += d[a];
                for b in 0..5 {
                    cov[a][b] += d[a] * d[b];
                }
            }
            n += 1.0;
        }
    }
    for a in 0..5 {
        let sd = expected[a][a].sqrt();
        assert!(
            (sum[a] / n).abs() <= 5.0 * sd / n.sqrt(),
            "species {a}: mean kick {:.3e}",
            sum[a] / n
        );
        for b in 0..5 {
            let (got, want) = (cov[a][b] / n, expected[a][b]);
            // The standard error of a sample covariance: √((σ_aa σ_bb + σ_ab²) / n).
            let se = ((expected[a][a] * expected[b][b] + want * want) / n).sqrt();
            assert!(
                (got - want).abs() <= 5.0 * se,
                "covariance ({a}, {b}): {got:.4e} against {want:.4e} ± {se:.1e}"
            );
        }
    }
    assert!(expected[2][2] > 0.0 && expected[0][2] != 0.0, "the check covers a coupled pair");
}

#[test]
fn langevin_noise_alone_breaks_the_symmetry_of_a_homogeneous_disc() {
    let mut s = fig3();
    s.noise.initial_relative = 0.0;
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
    // From white noise the r = 3 µm disc usually ends in two halves; a three-stripe state also
    // occurs.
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
