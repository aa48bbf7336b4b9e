//! The founders' first division does not depend on the membrane numerics: the mean division time
//! and the mean area fraction of daughter a over eight founders agree within 2% between a membrane
//! step of 1 and of 12 chemistry steps, and between marker spacings of 0.25 and 0.125 µm.
//!
//! Means over founders, not one trajectory: a single founder's first division moves by 1-2% under
//! a change of 1e-6 in its initial radius (250.0 → 246.6 s), so one trajectory measures its own
//! sensitivity, not the scheme's error.

use protocell::study::run::{run, RunOptions};

use crate::common::scenario;

/// (mean time of the first division, s; mean area fraction of daughter a) over eight founders.
fn first_divisions(steps_per_membrane_step: u32, marker_spacing_um: f64) -> (f64, f64) {
    let s = scenario(&format!(
        "[scenario]\nname = \"convergence\"\nseed = 1\nt_end_s = 400.0\n\
         [membrane]\nrigid = false\ninitial_radius_um = 1.75\ndoubling_time_s = 300.0\n\
         steps_per_membrane_step = {steps_per_membrane_step}\nmarker_spacing_um = {marker_spacing_um}\n\
         [population]\nmode = \"tree\"\nfounders = 8\nmax_generations = 0\n\
         [output]\nsnapshot_interval_s = 1e9\n"
    ));
    let tmp = tempfile::tempdir().unwrap();
    let r = run(
        &s,
        &RunOptions { out_dir: Some(tmp.path().to_owned()), threads: 2, ..Default::default() },
    )
    .unwrap();
    let d: Vec<_> = r.divisions().unwrap().into_iter().collect();
    assert_eq!(
        d.len(),
        8,
        "membrane step {steps_per_membrane_step}, spacing {marker_spacing_um}: every founder divides"
    );
    let mean = |f: fn(&protocell::cell::rows::DivisionRow) -> f64| {
        d.iter().map(f).sum::<f64>() / d.len() as f64
    };
    (mean(|x| x.time_s), mean(|x| x.area_fraction_a))
}

fn assert_close(what: &str, (t0, f0): (f64, f64), (t1, f1): (f64, f64)) {
    println!("{what}: first division at {t0:.1} s vs {t1:.1} s; area fraction {f0:.4} vs {f1:.4}");
    assert!((t0 / t1 - 1.0).abs() < 0.02, "{what}: first division at {t0:.1} s vs {t1:.1} s");
    assert!((f0 / f1 - 1.0).abs() < 0.02, "{what}: area fraction {f0:.4} vs {f1:.4}");
}

#[test]
fn the_first_division_converges_in_the_membrane_step() {
    assert_close("membrane step 12 vs 1", first_divisions(12, 0.25), first_divisions(1, 0.25));
}

#[test]
fn the_first_division_converges_in_the_marker_spacing() {
    assert_close(
        "marker spacing 0.25 vs 0.125 µm",
        first_divisions(12, 0.25),
        first_divisions(12, 0.125),
    );
}
