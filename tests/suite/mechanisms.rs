//! The failure classifier on cells whose failure is known by construction: a perfectly symmetric
//! cell that cannot polarize, a polarized cell whose growth is frozen, an injected NaN and
//! morphogens removed.

use polars::prelude::*;
use protocell::cell::fate::Fate;
use protocell::cell::life::{CellTask, Settings};
use protocell::cell::mechanism::{Mechanism, POLARIZED};
use protocell::population::{Agent, Progress};
use protocell::study::run::{run, RunOptions};

/// The founder's mechanism in cells.parquet and its polarization_max, for a one-cell lineage run of
/// the embedded default with a moving membrane and `changes` (which go on in `[membrane]`).
fn founder_mechanism(changes: &str) -> (Option<String>, Option<f64>, Fate) {
    let s = crate::common::scenario(&format!(
        "[population]\nmax_generations = 0\n[membrane]\nrigid = false\n{changes}"
    ));
    let tmp = tempfile::tempdir().unwrap();
    run(&s, &RunOptions { out_dir: Some(tmp.path().to_owned()), ..Default::default() }).unwrap();
    let file = std::fs::File::open(tmp.path().join("cells.parquet")).unwrap();
    let cells = ParquetReader::new(file).finish().unwrap();
    let text = |c: &str| cells.column(c).unwrap().str().unwrap().get(0).map(str::to_owned);
    let fate = Fate::parse(&text("fate").unwrap()).unwrap();
    let p = cells.column("polarization_max").unwrap().f64().unwrap().get(0);
    (text("mechanism"), p, fate)
}

/// Without the initial perturbation the founder stays mirror-symmetric: g1 and g2 share every
/// site, the pattern never forms, and under fast growth (Td = 30 s) the cell stalls at 150 s.
#[test]
fn a_cell_that_cannot_break_symmetry_never_polarizes() {
    let (mechanism, p, fate) = founder_mechanism(
        "doubling_time_s = 30.0\n[noise]\ninitial_relative = 0.0\n[scenario]\nt_end_s = 300.0\n",
    );
    assert_eq!(fate, Fate::Stalled);
    assert_eq!(mechanism.as_deref(), Some(Mechanism::NeverPolarized.name()));
    assert!(p.unwrap() < 1e-6, "polarization_max {p:?}");
}

/// With growth frozen (Td = 10⁶ s) the founder polarizes (the n = 1 disc mode grows at 0.11 s⁻¹)
/// but never makes a neck; stalled at 200 s by a stall age of 2·10⁻⁴ doubling times.
#[test]
fn a_polarized_cell_whose_growth_is_frozen_never_closes_a_neck() {
    let (mechanism, p, fate) = founder_mechanism(
        "doubling_time_s = 1e6\n[division]\nstall_doubling_times = 2e-4\n[scenario]\nt_end_s = 400.0\n",
    );
    assert_eq!(fate, Fate::Stalled);
    assert_eq!(mechanism.as_deref(), Some(Mechanism::NeckNeverClosed.name()));
    assert!(p.unwrap() >= POLARIZED, "polarization_max {p:?}");
}

/// The life of the default moving founder after `plant` has set its interior.
fn life_after(plant: [f64; 5]) -> protocell::cell::life::Life {
    let s = crate::common::scenario("[membrane]\nrigid = false\n");
    let mut cell = crate::common::founder(&s, 1);
    cell.set_interior(|_, _| plant);
    let settings =
        Settings { end_step: 10_000, sample_every: 600, snapshot_every: 6000, frames: None };
    let (life, _) = CellTask { cell, settings: &settings }.live(&Progress::default()).unwrap();
    life
}

#[test]
fn an_injected_nan_is_non_finite() {
    let life = life_after([0.2, 0.2, 0.5, f64::NAN, 0.0]);
    assert_eq!(life.record.fate, Fate::Quarantined);
    assert_eq!(life.record.mechanism(), Some(Mechanism::NonFinite));
    let life = life_after([0.2, 0.2, 0.5, -0.5, 0.0]);
    assert_eq!(life.record.mechanism(), Some(Mechanism::NegativeValue));
}

/// With no g1 or g2 the autocatalysis has nothing to start from.
#[test]
fn a_cell_without_morphogens_goes_extinct() {
    let life = life_after([0.2, 0.2, 0.0, 0.0, 0.0]);
    assert_eq!(life.record.fate, Fate::Extinct);
    assert_eq!(life.record.mechanism(), Some(Mechanism::Extinction));
}
