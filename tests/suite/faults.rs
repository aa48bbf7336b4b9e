//! Numerical faults: a cell that blows up is quarantined, recorded and logged; the others go on.

use protocell::cell::fate::{Ending, Fate};
use protocell::study::run::{run, RunOptions};
use protocell::Scenario;

#[test]
fn a_cell_that_blows_up_is_quarantined_and_the_others_finish() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/scenarios/faults/stiff_annihilation.toml");
    let s = Scenario::from_file(&path).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let summary = run(
        &s,
        &RunOptions { out_dir: Some(tmp.path().to_owned()), threads: 2, ..Default::default() },
    )
    .unwrap();
    let (sick, well): (Vec<_>, Vec<_>) =
        summary.cells().unwrap().into_iter().partition(|c| c.fate == Fate::Quarantined);
    assert!(!sick.is_empty() && !well.is_empty(), "{} quarantined, {} not", sick.len(), well.len());
    for c in &sick {
        match c.ending {
            Some(Ending::Unphysical { step, time_s, dt_e_max, .. }) => {
                assert!(
                    step > 0 && (time_s - step as f64 * s.lattice.dt_s).abs() < 1e-9,
                    "{:?}",
                    c.ending
                );
                assert!(dt_e_max.is_finite(), "{:?}", c.ending);
            }
            ref other => panic!("cell {} quarantined with {other:?}", c.cell_id),
        }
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
                let id = v["cell_id"].as_u64().unwrap();
                let cell = sick.iter().find(|c| c.cell_id == id).expect("a quarantined cell");
                assert_eq!(
                    v["detail"]["why"].as_str(),
                    Some(cell.fate_detail().as_str()),
                    "the table's text"
                );
                logged.push(id);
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
    let summary =
        run(&s, &RunOptions { out_dir: Some(tmp.path().to_owned()), ..Default::default() })
            .unwrap();
    let c = summary.cells().unwrap().into_iter().next().unwrap();
    assert_eq!(c.fate, Fate::Stalled);
    match c.ending {
        Some(Ending::LatticeLimit { sites, .. }) => assert!(sites > 200, "{sites} sites"),
        ref other => panic!("stalled with {other:?}"),
    }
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
        Some(protocell::cell::pipeline::EndOfLife::Ended(Ending::Unphysical {
            step,
            species,
            value_m,
            ..
        })) => {
            assert_eq!((step, species), (5, protocell::Species::G1));
            assert!(value_m < 0.0, "{value_m}")
        }
        other => panic!("no quarantine at the membrane step: {other:?}"),
    }
    assert_eq!(cell.state().contour, contour, "the contour did not move on the planted value");
}
