//! Mass balance: with an impermeable membrane, amounts change exactly by supply, conversion and
//! degradation; with a permeable one, also by the accounted membrane flux.

use crate::common::{fig3, founder, run_for, scenario, worst};
use protocell::cell::pipeline::EndOfLife;

fn check_budget(mut cell: protocell::Protocell, steps: u64) {
    cell.enable_budget();
    let start = cell.totals().to_array();
    let mut prev = start;
    let mut prev_net = [0.0; 5];
    let mut worst_step: f64 = 0.0;
    for _ in 0..steps {
        assert!(cell.step().is_none(), "the cell's life ended during the budget");
        let now = cell.totals().to_array();
        let net = cell.budget().unwrap().net();
        for z in 0..5 {
            let change = now[z] - prev[z];
            let accounted = net[z] - prev_net[z];
            worst_step = worst([worst_step, (change - accounted).abs() / now[z].abs().max(1e-300)]);
        }
        prev = now;
        prev_net = net;
    }
    let net = cell.budget().unwrap().net();
    let end = cell.totals().to_array();
    let total_err = worst((0..5).map(|z| (end[z] - start[z] - net[z]).abs() / end[z].abs()));
    println!("worst per-step relative error {worst_step:.2e}; over {steps} steps {total_err:.2e}");
    assert!(worst_step <= 1e-12, "per-step budget error {worst_step}");
    // Round-off accumulates over the steps; 1e-10 is tighter than steps × the per-step bound.
    assert!(total_err <= 1e-10, "cumulative budget error {total_err}");
}

#[test]
fn impermeable_disc_balances_supply_reaction_and_degradation() {
    let s = fig3();
    assert_eq!(s.membrane.permeability_um_s.to_array(), [0.0; 5]);
    check_budget(founder(&s, 7), 40_000); // 200 s, through polarization
}

#[test]
fn permeable_disc_balances_membrane_flux_too() {
    let s =
        scenario("[membrane]\nrigid = true\ninitial_radius_um = 3.0\n[bath]\nr1 = 0.3\ng0 = 0.1\n");
    check_budget(founder(&s, 7), 20_000);
}

/// A growing, deforming cell with eqs. 18-19 on: the water flux of each membrane step carries R and
/// g0 in from a stocked bath and out at the neck, and the amounts still close to round-off,
/// membrane steps (and their remapping) included.
#[test]
fn moving_membrane_balances_the_convective_flux_too() {
    let s = scenario("[scenario]\nseed = 3\n[bath]\nr1 = 0.2\nr2 = 0.1\ng0 = 0.05\n");
    let mut cell = founder(&s, 3);
    run_for(&mut cell, 150.0);
    let carried = cell.exchange().carried[0].iter().filter(|&&c| c != 0.0).count();
    assert!(carried > 10, "the water flux reaches only {carried} membrane sites");
    check_budget(cell, 6000);
}

/// The water flux handed to the membrane sites carries the area's rate of change (eq. 16):
/// Σ_i dx² C_i over the sites of a species with σ = 0 is dA/dt of the membrane step.
#[test]
fn the_sites_water_flux_integrates_to_the_area_rate() {
    let s = scenario("[scenario]\nseed = 3\n");
    let mut cell = founder(&s, 3);
    run_for(&mut cell, 150.0);
    let dx = cell.lattice().dx;
    let mut largest: f64 = 0.0;
    for _ in 0..20 {
        let a0 = cell.state().contour.area();
        assert!(cell.advance(12).is_none());
        let rate = (cell.state().contour.area() - a0) / (12.0 * cell.physics().dt);
        let flux: f64 = cell.exchange().carried[0].iter().sum::<f64>() * dx * dx;
        let local: f64 = cell.exchange().carried[0].iter().map(|c| c.abs()).sum::<f64>() * dx * dx;
        println!("dA/dt {rate:.4} µm²/s, Σ Jw ds {flux:.4}, Σ |Jw| ds {local:.4}");
        largest = worst([largest, (flux - rate).abs() / local]);
    }
    assert!(largest < 1e-9, "the sites' water flux misses dA/dt by {largest:.3e} of Σ|Jw| ds");
}

/// Exterior sites hold the bath at every chemistry step of a founder's cycle and its daughters'
/// first 300 s, while the contours move, neck, round up after the cut and leave sites (the
/// chemistry step leaves the rows outside the interior alone, in both of its buffers).
#[test]
fn exterior_sites_hold_the_bath_through_a_cycle() {
    // The cell drifts (no translation removed), so rows and columns empty on one side.
    let s = scenario("[scenario]\nseed = 3\n[membrane]\nremove_translation = false\n");
    let founder = founder(&s, 3);
    let bath = founder.physics().bath.to_array();
    let mut checked = 0;
    let mut follow = |mut cell: protocell::Protocell, until: f64| loop {
        let end = cell.step();
        let (f, m) = (cell.fields(), cell.masks());
        for i in (0..cell.lattice().sites()).filter(|&i| m.inside[i] == 0.0) {
            for z in 0..5 {
                assert_eq!(
                    f.c[z][i],
                    bath[z],
                    "species {z} at exterior site {i}, t = {}",
                    cell.state().time_s
                );
            }
        }
        checked += 1;
        if end.is_some() || cell.state().time_s >= until {
            return end;
        }
    };
    let Some(EndOfLife::Divided(division)) = follow(founder, 600.0) else {
        panic!("the founder did not divide")
    };
    let t = division.time_s;
    for daughter in division.daughters {
        follow(daughter, t + 300.0);
    }
    assert!(checked > 80_000, "{checked} steps checked");
}

/// The budget check fails on a cell whose fields hold a NaN (the health check quarantines it, and
/// the budget's errors are NaN).
#[test]
#[should_panic]
fn the_budget_check_fails_on_a_nan() {
    let mut cell = founder(&fig3(), 7);
    cell.set_interior(|x, _| [0.2, 0.2, if x > 1.0 { f64::NAN } else { 0.5 }, 0.5, 0.0]);
    check_budget(cell, 24);
}
