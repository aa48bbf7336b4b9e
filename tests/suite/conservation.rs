//! Mass balance: with an impermeable membrane, amounts change exactly by supply, conversion and
//! degradation; with a permeable one, also by the accounted membrane flux.

use crate::common::{fig3, founder, scenario};

fn check_budget(mut cell: protocell::Protocell, steps: u64) {
    cell.enable_budget();
    let start = cell.totals().to_array();
    let mut prev = start;
    let mut prev_net = [0.0; 5];
    let mut worst_step: f64 = 0.0;
    for _ in 0..steps {
        cell.step();
        let now = cell.totals().to_array();
        let net = cell.budget().unwrap().net();
        for z in 0..5 {
            let change = now[z] - prev[z];
            let accounted = net[z] - prev_net[z];
            worst_step = worst_step.max((change - accounted).abs() / now[z].abs().max(1e-300));
        }
        prev = now;
        prev_net = net;
    }
    let net = cell.budget().unwrap().net();
    let end = cell.totals().to_array();
    let total_err = (0..5).map(|z| (end[z] - start[z] - net[z]).abs() / end[z].abs()).fold(0.0, f64::max);
    println!("worst per-step relative error {worst_step:.2e}; over {steps} steps {total_err:.2e}");
    assert!(worst_step <= 1e-12, "per-step budget error {worst_step}");
    assert!(total_err <= 1e-12 * steps as f64, "cumulative budget error {total_err}");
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
    let s = scenario("[membrane]\nrigid = true\ninitial_radius_um = 3.0\n[bath]\nr1 = 0.3\ng0 = 0.1\n");
    check_budget(founder(&s, 7), 20_000);
}
