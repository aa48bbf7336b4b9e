//! Numerical faults: a cell that blows up is quarantined, recorded and logged; the others go on.

use protocell::cell::fate::Fate;
use protocell::study::run::{run, RunOptions};
use protocell::Scenario;

#[test]
fn a_cell_that_blows_up_is_quarantined_and_the_others_finish() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenarios/faults/stiff_annihilation.toml");
    let s = Scenario::from_file(&path).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let summary =
        run(&s, &RunOptions { out_dir: Some(tmp.path().to_owned()), threads: 2, ..Default::default() }).unwrap();
    let (sick, well): (Vec<_>, Vec<_>) =
        summary.cells().unwrap().into_iter().partition(|c| c.fate == Fate::Quarantined);
    assert!(!sick.is_empty() && !well.is_empty(), "{} quarantined, {} not", sick.len(), well.len());
    for c in &sick {
        assert!(
            c.fate_detail.contains("step") && c.fate_detail.contains(" M at ") && c.fate_detail.contains("dt·E = "),
            "{}",
            c.fate_detail
        );
        assert!(c.end.time_s < s.meta.t_end_s, "stopped early");
    }
    for c in &well {
        assert_eq!(c.fate, Fate::Alive);
        assert!(
            (c.end.time_s - s.meta.t_end_s).abs() < s.lattice.dt_s,
            "cell {} ended at {} s",
            c.cell_id,
            c.end.time_s
        );
    }
    let bytes = std::fs::read(tmp.path().join("run.mcap")).unwrap();
    let mut logged = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/events" {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            if v["kind"] == "quarantine" {
                logged.push(v["cell_id"].as_u64().unwrap());
                assert!(v["detail"]["why"].as_str().unwrap().contains("step"), "{v}");
            }
        }
    }
    logged.sort();
    let mut ids: Vec<u64> = sick.iter().map(|c| c.cell_id).collect();
    ids.sort();
    assert_eq!(logged, ids, "one /events message per quarantined cell");
}

#[test]
fn a_cell_that_outgrows_the_lattice_limit_stalls_with_the_reason() {
    let s = crate::common::scenario(
        "[scenario]\nt_end_s = 200.0\n[lattice]\nmax_sites = 200\n[membrane]\nrigid = false\n[population]\nmax_generations = 0\n",
    );
    let tmp = tempfile::tempdir().unwrap();
    let summary = run(&s, &RunOptions { out_dir: Some(tmp.path().to_owned()), ..Default::default() }).unwrap();
    let c = summary.cells().unwrap().into_iter().next().unwrap();
    assert_eq!(c.fate, Fate::Stalled);
    assert!(c.fate_detail.contains("lattice.max_sites"), "{}", c.fate_detail);
}

/// A moving cell is checked before every membrane step, whatever the membrane step: a negative
/// value planted after step 3 stops the cell at the membrane step of step 5, before the contour
/// moves on it.
#[test]
fn a_moving_cell_is_checked_before_each_membrane_step() {
    let s = crate::common::scenario("[membrane]\nrigid = false\nsteps_per_membrane_step = 5\n");
    let mut cell = crate::common::founder(&s, 1);
    assert!(cell.advance(3).is_none());
    let contour = cell.state().contour.clone();
    cell.set_interior(|_, _| [0.1, 0.1, -1.0, 0.1, 0.0]);
    match cell.advance(2) {
        Some(protocell::cell::pipeline::EndOfLife::Ended(Fate::Quarantined, why)) => {
            assert!(why.contains("step 5"), "{why}")
        }
        other => panic!("no quarantine at the membrane step: {other:?}"),
    }
    assert_eq!(cell.state().contour, contour, "the contour did not move on the planted value");
}
