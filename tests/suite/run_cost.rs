//! `protocell bench --cost`: a pilot of some founders, scaled to the whole run, on cases whose
//! answer is known.

use protocell::study::bench::run_cost;

use crate::common::scenario;

fn tree(extra: &str) -> protocell::Scenario {
    scenario(&format!(
        "[scenario]\nname = \"cost\"\nt_end_s = 400.0\n[membrane]\nrigid = false\n\
         [population]\nfounders = 3\nmax_generations = 1\n[output]\nsample_interval_s = 10.0\n{extra}"
    ))
}

/// Every founder stalls at 150 s, before any division: one failed cycle per pilot founder, and
/// all the lattice work is a failing cell's.
#[test]
fn a_pilot_of_stalling_cells_puts_all_the_work_on_failures() {
    let c = run_cost(&tree("[division]\nstall_doubling_times = 0.5\n"), 1, 2).unwrap();
    assert_eq!((c.pilot_founders, c.founders), (1, 3));
    assert_eq!((c.ended_cycles, c.divisions, c.failures), (1, 0, 1));
    assert_eq!(c.failed_work_share, 1.0);
    assert!((c.run_cpu_s / c.pilot_cpu_s - 3.0).abs() < 1e-12, "{c:?}");
    assert!((c.run_wall_s * 2.0 - c.run_cpu_s).abs() < 1e-12, "{c:?}");
    assert!((c.ended_cycles_per_cpu_min - 60.0 / c.pilot_cpu_s).abs() < 1e-9, "{c:?}");
}

/// Founders divide and their daughters are alive at the end: no work on failures; a pilot larger
/// than the scenario is the scenario.
#[test]
fn a_pilot_of_dividing_cells_puts_no_work_on_failures() {
    let c = run_cost(&tree(""), 5, 1).unwrap();
    assert_eq!((c.pilot_founders, c.founders), (3, 3));
    assert_eq!((c.ended_cycles, c.divisions, c.failures), (3, 3, 0));
    assert_eq!(c.failed_work_share, 0.0);
    assert_eq!(c.run_cpu_s, c.pilot_cpu_s);
}
