//! Heredity: daughters inherit their mother's doubling time with the seeded mutation of
//! `[heredity]`, recorded per cell, reproducibly.

use protocell::cell::fate::Fate;
use protocell::cell::heredity::daughter_doubling_time;
use protocell::study::run::{run, RunOptions};

fn tree(sd: f64, threads: usize) -> Vec<protocell::cell::rows::CellRecord> {
    let s = crate::common::scenario(&format!(
        "[scenario]\nt_end_s = 700.0\n[membrane]\nrigid = false\ndoubling_time_s = 200.0\n\
         [population]\nfounders = 2\nmax_generations = 2\n[heredity]\ndoubling_time_mutation_sd = {sd}\n"
    ));
    let tmp = tempfile::tempdir().unwrap();
    let options =
        RunOptions { out_dir: Some(tmp.path().to_owned()), threads, ..Default::default() };
    run(&s, &options).unwrap().cells().unwrap()
}

#[test]
fn daughters_inherit_the_mothers_doubling_time_with_the_seeded_mutation() {
    let cells = tree(0.2, 2);
    let td = |id: u64| cells.iter().find(|c| c.cell_id == id).unwrap().doubling_time_s;
    let founders: Vec<_> = cells.iter().filter(|c| c.parent_id.is_none()).collect();
    assert!(founders.iter().all(|c| c.doubling_time_s == 200.0));
    let ratios: Vec<f64> =
        cells.iter().filter_map(|c| Some((c.doubling_time_s / td(c.parent_id?)).ln())).collect();
    assert!(ratios.len() >= 8, "{} daughters", ratios.len());
    for c in cells.iter().filter(|c| c.parent_id.is_some()) {
        let mother = td(c.parent_id.unwrap());
        let want = daughter_doubling_time(mother, 0.2, 1, c.cell_id);
        assert_eq!(c.doubling_time_s, want, "cell {}: the mutation of (seed 1, its id)", c.cell_id);
        assert_ne!(c.doubling_time_s, mother);
    }
    let again = tree(0.2, 1);
    let pairs = |v: &[protocell::cell::rows::CellRecord]| -> Vec<(u64, u64, Fate)> {
        v.iter().map(|c| (c.cell_id, c.doubling_time_s.to_bits(), c.fate)).collect()
    };
    assert_eq!(pairs(&cells), pairs(&again), "the same on one thread as on two");
    for c in tree(0.0, 2) {
        assert_eq!(c.doubling_time_s, 200.0, "no mutation: every cell has the scenario's");
    }
}

/// The stall age is `division.stall_doubling_times` times the cell's own doubling time: the same
/// frozen founder restored with half the doubling time stalls at half the age.
#[test]
fn the_stall_age_follows_the_cells_own_doubling_time() {
    use protocell::cell::fate::Ending;
    use protocell::cell::pipeline::{EndOfLife, Physics, Protocell};
    let s = crate::common::scenario(
        "[membrane]\nrigid = false\ndoubling_time_s = 1e6\n[division]\nstall_doubling_times = 2e-4\n",
    );
    let physics = std::sync::Arc::new(Physics::from_scenario(&s));
    let stall_age = |td: f64| {
        let mut state = Protocell::founder(&physics, 1, 0).state().clone();
        state.doubling_time_s = td;
        match Protocell::restore(&physics, 1, state).advance_to(1000.0) {
            Some(EndOfLife::Ended(Ending::NoDivision { age_s })) => age_s,
            other => panic!("{other:?}"),
        }
    };
    let membrane_step = 12.0 * s.lattice.dt_s;
    assert!((stall_age(1e6) - 200.0).abs() <= membrane_step, "{}", stall_age(1e6));
    assert!((stall_age(5e5) - 100.0).abs() <= membrane_step, "{}", stall_age(5e5));
}
