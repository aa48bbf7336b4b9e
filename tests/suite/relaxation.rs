//! Relaxation through a permeable rigid membrane, reactions off: a well-mixed interior decays to
//! the bath at the rate h·L/A.

use crate::common::{founder, interior, run_for, scenario, NO_REACTIONS};

#[test]
fn decay_rate_is_permeability_times_length_over_area() {
    for r in [3.0, 5.0] {
        let s = scenario(&format!(
            "[chemistry]\n{NO_REACTIONS}\n[membrane]\nrigid = true\ninitial_radius_um = {r}\n\
             permeability_um_s = {{ r1 = 0.05, r2 = 0.0, g1 = 0.0, g2 = 0.0, g0 = 0.0 }}\n\
             [initial]\nr1 = 1.0\n[noise]\ninitial_relative = 0.0\n"
        ));
        let mut cell = founder(&s, 1);
        let (length, area) = (cell.state().contour.length(), cell.state().contour.area());
        let expected = 0.05 * length / area;
        let amount = |c: &protocell::Protocell| interior(c, 0).iter().sum::<f64>();
        run_for(&mut cell, 10.0);
        let a0 = amount(&cell);
        run_for(&mut cell, 40.0);
        let measured = (a0 / amount(&cell)).ln() / 40.0;
        let staircase = cell.masks().membrane_length(cell.lattice().dx);
        println!("r = {r}: rate {measured:.5} s⁻¹, h L/A = {expected:.5} s⁻¹; face length {staircase:.3} vs contour {length:.3} µm");
        assert!((measured / expected - 1.0).abs() < 0.03, "r = {r}: {measured} vs {expected}");
        assert!(
            (staircase / length - 1.0).abs() < 0.03,
            "r = {r}: membrane faces carry {staircase} µm of {length}"
        );
    }
}
