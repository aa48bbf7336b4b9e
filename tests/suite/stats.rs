//! `protocell stats` (polars) against the same numbers computed directly from the run's records.

use protocell::run::{run, RunOptions};
use protocell::stats::{compute, FATES};

use crate::common::scenario;

#[test]
fn stats_match_an_independent_count() {
    let s = scenario("[scenario]\nt_end_s = 700.0\n[membrane]\nrigid = false\n[population]\nmode = \"tree\"\nfounders = 2\nmax_generations = 2\n");
    let tmp = tempfile::tempdir().unwrap();
    let summary =
        run(&s, &RunOptions { out_dir: Some(tmp.path().to_owned()), threads: 2, ..Default::default() }).unwrap();
    let st = compute(tmp.path()).unwrap();
    assert_eq!(st.founders, 2);
    assert_eq!(st.divisions as usize, summary.divisions.len());
    let simulated: Vec<_> = summary.cells.iter().filter(|c| FATES.contains(&c.fate.as_ref())).collect();
    for g in &st.generations {
        let cells: Vec<_> = simulated.iter().filter(|c| c.generation == g.generation).collect();
        assert_eq!(g.cells as usize, cells.len(), "generation {}", g.generation);
        let divided: Vec<f64> =
            cells.iter().filter(|c| c.fate == "divided").map(|c| c.end.time_s - c.birth.time_s).collect();
        assert!((g.divided_fraction - divided.len() as f64 / cells.len() as f64).abs() < 1e-12);
        assert_eq!(g.fates.iter().sum::<u32>() as usize, cells.len());
        if !divided.is_empty() {
            let mean = divided.iter().sum::<f64>() / divided.len() as f64;
            assert!((g.cycle_mean_s.unwrap() - mean).abs() < 1e-9);
        }
        let founders: std::collections::BTreeSet<u64> =
            cells.iter().filter(|c| c.fate == "divided").map(|c| c.founder_id).collect();
        assert!((g.lineage_survival - founders.len() as f64 / 2.0).abs() < 1e-12);
    }
    let segregated = summary
        .divisions
        .iter()
        .filter(|d| d.dominant_a != d.dominant_b && d.dominant_a != "none" && d.dominant_b != "none")
        .count();
    assert!((st.segregated_fraction.unwrap() - segregated as f64 / summary.divisions.len() as f64).abs() < 1e-12);
    println!("{st:#?}");
}
