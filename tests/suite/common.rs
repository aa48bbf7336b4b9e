//! Helpers shared by the tests.

use std::collections::BTreeMap;

use protocell::cell::pipeline::{Physics, Protocell};
use protocell::output::layout::RunDir;
use protocell::Scenario;

/// The Fig. 3 scenario file, with extra TOML appended (later keys of a table must not repeat).
pub fn fig3() -> Scenario {
    Scenario::from_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/fig3_rigid_disc.toml"
    )))
    .unwrap()
}

/// A scenario from TOML text.
pub fn scenario(text: &str) -> Scenario {
    Scenario::from_toml(text, "<test>").unwrap_or_else(|e| panic!("{e}"))
}

/// Table I chemistry switched off: no reactions, no supply, no degradation.
pub const NO_REACTIONS: &str =
    "k1 = 0.0\nk2 = 0.0\nk3 = 0.0\nrho1 = 0.0\nrho2 = 0.0\nrho3 = 0.0\nr1_supply = 0.0\nr2_supply = 0.0\n";

/// The founder cell of a scenario.
pub fn founder(s: &Scenario, seed: u64) -> Protocell {
    Protocell::founder(&std::sync::Arc::new(Physics::from_scenario(s)), seed, 0)
}

/// Interior values of one species.
pub fn interior(cell: &Protocell, z: usize) -> Vec<f64> {
    let m = &cell.masks().inside;
    cell.fields().c[z].iter().zip(m).filter(|(_, &w)| w > 0.0).map(|(&c, _)| c).collect()
}

/// Runs a cell for `seconds` of simulated time, failing the test if its life ends on the way (a
/// quarantine for a NaN, a division, a rupture).
pub fn run_for(cell: &mut Protocell, seconds: f64) {
    let n = (seconds / cell.physics().dt).round() as u64;
    if let Some(end) = cell.advance(n) {
        panic!("the life ended within {seconds} s: {end:?}");
    }
}

pub use protocell::testing::{max_nan, min_nan};

/// The largest of `errors` (0 for none), NaN when any is NaN.
pub fn worst(errors: impl IntoIterator<Item = f64>) -> f64 {
    errors.into_iter().fold(0.0, max_nan)
}

#[test]
fn the_extremes_of_errors_see_a_nan() {
    assert_eq!(worst([1e-14, 3e-13, 2e-14]), 3e-13);
    let within = |x: f64| {
        matches!(x.partial_cmp(&1e-12), Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal))
    };
    assert!(
        worst([1e-14, f64::NAN, 2e-14]).is_nan() && !within(worst([f64::NAN])),
        "a NaN fails a bound"
    );
    assert!(min_nan(0.5, f64::NAN).is_nan() && max_nan(f64::NAN, 0.5).is_nan());
    assert_eq!((min_nan(0.5, 0.25), max_nan(0.5, 0.25)), (0.25, 0.5));
}

#[test]
#[should_panic(expected = "the life ended")]
fn run_for_fails_on_a_nan() {
    let mut cell = founder(&fig3(), 1);
    cell.set_interior(|_, _| [0.1, 0.1, f64::NAN, 0.1, 0.0]);
    run_for(&mut cell, 1.0);
}

/// (topic, log time, payload) of every message of DIR/run.mcap.
pub fn messages(dir: &std::path::Path) -> Vec<(String, u64, Vec<u8>)> {
    let bytes = std::fs::read(dir.join("run.mcap")).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time, m.data.into_owned())
        })
        .collect()
}

/// The cell a run.mcap message belongs to: `cell<id>` (its frame, or its `cell_id`); `lineage` on
/// the lineage's topics; empty for events and log lines.
pub fn message_cell(topic: &str, v: &serde_json::Value) -> String {
    let frame = v["frame_id"].as_str().or_else(|| v["entities"][0]["frame_id"].as_str());
    match (frame, v["cell_id"].as_u64()) {
        _ if topic == "/events" || topic == "/log" => String::new(),
        _ if topic.starts_with("/lineage/") => "lineage".to_owned(),
        (Some(f), _) => f.to_owned(),
        (None, Some(id)) => format!("cell{id}"),
        (None, None) => panic!("{topic}: a message naming no cell"),
    }
}

/// Messages of run.mcap in DIR by (topic, [`message_cell`]).
pub fn messages_per_cell(dir: &std::path::Path) -> BTreeMap<(String, String), usize> {
    let mut per = BTreeMap::new();
    for (topic, _, data) in messages(dir) {
        let v: serde_json::Value = serde_json::from_slice(&data).unwrap();
        *per.entry((message_cell(&topic, &v), topic)).or_default() += 1;
    }
    per.into_iter().map(|((cell, topic), n)| ((topic, cell), n)).collect()
}

/// Asserts that DIR `a` and `b` hold the same output files with the same content (tables, MCAP
/// messages, lineage files, pictures), as `protocell reproduce` compares them.
pub fn same_outputs(a: &std::path::Path, b: &std::path::Path, what: &str) {
    use protocell::output::digest::difference;
    let files = RunDir::new(a).output_files().unwrap();
    assert_eq!(files, RunDir::new(b).output_files().unwrap(), "{what}: the same files");
    for f in files {
        assert_eq!(difference(&a.join(&f), &b.join(&f)).unwrap(), None, "{what}: {f} differs");
    }
}
