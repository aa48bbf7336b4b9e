//! The growing, deforming, dividing protocell (Figs. 5-7): conservation through membrane motion and
//! division, morphogen segregation, the pressure profile, repeated division.

use protocell::cell::pipeline::{Division, EndOfLife};
use protocell::cell::stages::Stage;
use protocell::physics::division::find_neck;
use protocell::physics::observables::{centroid, dominant};
use protocell::study::run::{run, RunOptions};
use protocell::{Protocell, Scenario, Species};

use crate::common::founder;

/// The Figs. 5-7 scenario: the default cell, followed along one lineage.
fn default() -> Scenario {
    Scenario::from_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/fig5_growth_division.toml"
    )))
    .unwrap()
}

/// Runs a cell until it divides (or panics after `limit` s).
fn until_division(cell: &mut Protocell, limit: f64) -> Division {
    match cell.advance_to(limit) {
        Some(EndOfLife::Divided(d)) => *d,
        other => panic!("no division by {limit} s: {other:?}"),
    }
}

#[test]
fn amounts_change_only_by_accounted_processes_while_the_membrane_moves() {
    let mut cell = founder(&default(), 1);
    cell.enable_budget();
    let start = cell.totals().to_array();
    let d = until_division(&mut cell, 600.0);
    let net = cell.budget().unwrap().net();
    let before = d.parent_totals.to_array();
    for z in 0..5 {
        let err = (before[z] - start[z] - net[z]).abs() / before[z];
        assert!(err <= 1e-9, "species {z}: relative budget error {err:.2e} over a whole cycle");
    }
    assert!(cell.counters().lattice_refits > 0, "the lattice grew with the cell");
    assert_eq!(cell.counters().stranded_sites, 0);
    println!(
        "cycle budget ok; {} lattice refits; division at {:.1} s",
        cell.counters().lattice_refits,
        d.time_s
    );
}

#[test]
fn division_conserves_mass_and_gives_each_daughter_one_morphogen() {
    let mut cell = founder(&default(), 1);
    let d = until_division(&mut cell, 600.0);
    assert!(
        d.mass_balance_rel_error <= 1e-9,
        "mass balance at the cut {:.2e}",
        d.mass_balance_rel_error
    );
    let [a, b] = &d.daughters;
    let (ta, tb) = (a.totals(), b.totals());
    let p = d.parent_totals.to_array();
    for z in 0..5 {
        let sum = ta.to_array()[z] + tb.to_array()[z];
        assert!((sum - p[z]).abs() <= 1e-9 * p[z], "species {z}: {sum} vs {}", p[z]);
    }
    let (da, db) = (dominant(ta.g1, ta.g2), dominant(tb.g1, tb.g2));
    assert!(da.is_some() && db.is_some() && da != db, "daughters dominated by {da:?} and {db:?}");
    let (aa, ab) = (a.state().contour.area(), b.state().contour.area());
    assert!(aa.max(ab) / aa.min(ab) < 1.5, "daughter areas {aa:.2} and {ab:.2} µm²");
    let parent = cell.state().identity;
    assert_eq!((a.state().identity, b.state().identity), (parent.daughter(0), parent.daughter(1)));
    assert_eq!((a.state().identity.parent, a.state().identity.generation), (Some(0), 1));
    println!("division at {:.1} s: areas {aa:.2}, {ab:.2} µm², dominant {da:?} / {db:?}", d.time_s);
}

#[test]
fn the_cell_elongates_along_the_morphogen_axis_and_necks_where_pressure_is_lowest() {
    let mut cell = founder(&default(), 1);
    // Advance until the contour has a waist narrower than 2 µm, well before the 1 µm cut.
    let mut neck = None;
    while neck.is_none() {
        assert!(cell.advance(12).is_none(), "divided before a 2 µm waist was seen");
        assert!(cell.state().time_s < 600.0, "no waist formed");
        neck = find_neck(&cell.state().contour, 2.0);
    }
    let neck = neck.unwrap();
    let c = &cell.state().contour;
    let (g1, g2) = (
        centroid(cell.lattice(), cell.masks(), cell.fields(), Species::G1),
        centroid(cell.lattice(), cell.masks(), cell.fields(), Species::G2),
    );
    // Elongation axis: from the waist's midpoint, the farthest contour point.
    let (mx, my) = (0.5 * (c.x[neck.i] + c.x[neck.j]), 0.5 * (c.y[neck.i] + c.y[neck.j]));
    let far = (0..c.len())
        .max_by(|&a, &b| {
            (c.x[a] - mx).hypot(c.y[a] - my).total_cmp(&(c.x[b] - mx).hypot(c.y[b] - my))
        })
        .unwrap();
    let axis = (c.y[far] - my).atan2(c.x[far] - mx);
    let morph = (g1.1 - g2.1).atan2(g1.0 - g2.0);
    let diff = ((axis - morph).rem_euclid(std::f64::consts::PI))
        .min(std::f64::consts::PI - (axis - morph).rem_euclid(std::f64::consts::PI));
    assert!(diff < 0.35, "elongation axis {axis:.2} rad vs g1-g2 axis {morph:.2} rad");
    // The waist sits at the g1/g2 interface: between the two centroids, near their midpoint.
    let (cx, cy) = (0.5 * (g1.0 + g2.0), 0.5 * (g1.1 + g2.1));
    let half = 0.5 * (g1.0 - g2.0).hypot(g1.1 - g2.1);
    assert!(
        (mx - cx).hypot(my - cy) < 0.5 * half,
        "waist at ({mx:.2}, {my:.2}), interface at ({cx:.2}, {cy:.2})"
    );
    // Fig. 6: pressure lowest at the neck, highest at the poles.
    let p = cell.pressure();
    let (lo, hi) = (0..p.len()).fold((0, 0), |(lo, hi), k| {
        (if p[k] < p[lo] { k } else { lo }, if p[k] > p[hi] { k } else { hi })
    });
    let to_neck = |k: usize| {
        (c.x[k] - c.x[neck.i])
            .hypot(c.y[k] - c.y[neck.i])
            .min((c.x[k] - c.x[neck.j]).hypot(c.y[k] - c.y[neck.j]))
    };
    assert!(
        to_neck(lo) < 0.75,
        "minimum pressure {:.2e} Pa is {:.2} µm from the neck",
        p[lo],
        to_neck(lo)
    );
    assert!(
        to_neck(hi) > 1.5,
        "maximum pressure {:.2e} Pa is only {:.2} µm from the neck",
        p[hi],
        to_neck(hi)
    );
    let mean = p.iter().sum::<f64>() / p.len() as f64;
    println!(
        "waist {:.2} µm at t = {:.1} s: pressure at neck {:+.2e}, at pole {:+.2e} Pa relative to the mean",
        neck.width_um,
        cell.state().time_s,
        p[lo] - mean,
        p[hi] - mean
    );
}

/// Four lineages of the Fig. 5 cell to 1000 s (three cycles each). Every division segregates and
/// conserves mass, and each lineage is a chain. Single trajectories are chaotic (a change of
/// round-off, such as fused multiply-adds in the kernel, changes which cells become giants, about
/// one cycle in 10-20), so the count is over all four: at least 8 of the 12 possible divisions.
#[test]
fn lineages_divide_repeatedly_with_segregated_daughters() {
    let mut s = default();
    s.meta.t_end_s = 1000.0;
    s.population.founders = 4;
    let tmp = tempfile::tempdir().unwrap();
    let summary = run(
        &s,
        &RunOptions {
            out_dir: Some(tmp.path().to_owned()),
            frames: Some(true),
            ..Default::default()
        },
    )
    .unwrap();
    let mut divs = summary.divisions().unwrap().into_iter().collect::<Vec<_>>();
    divs.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let founder_of = |id: u64| {
        summary.cells().unwrap().into_iter().find(|c| c.cell_id == id).map(|c| c.founder_id)
    };
    let per_founder: Vec<usize> = (0..4)
        .map(|f| divs.iter().filter(|d| founder_of(d.parent_id) == Some(f)).count())
        .collect();
    println!(
        "divisions per lineage {per_founder:?} at {:?}",
        divs.iter().map(|d| d.time_s).collect::<Vec<_>>()
    );
    assert!(per_founder.iter().all(|&n| n >= 1), "every founder divides: {per_founder:?}");
    assert!(divs.len() >= 8, "{} of 12 possible divisions by 1000 s: {per_founder:?}", divs.len());
    for (k, d) in divs.iter().enumerate() {
        assert!(
            d.dominant_a != "none" && d.dominant_b != "none" && d.dominant_a != d.dominant_b,
            "division {k}: {} / {}",
            d.dominant_a,
            d.dominant_b
        );
        assert!(d.mass_balance_rel_error <= 1e-9);
        if let Some(prev) =
            divs[..k].iter().rev().find(|p| founder_of(p.parent_id) == founder_of(d.parent_id))
        {
            assert!(
                d.parent_id == prev.daughter_a_id || d.parent_id == prev.daughter_b_id,
                "a lineage: each parent is a daughter of its lineage's previous division"
            );
        }
    }
    assert!(tmp.path().join("divisions.parquet").exists() && tmp.path().join("frames").exists());
}

#[test]
fn a_lineage_is_reproducible_from_its_seed() {
    let mut s = default();
    // Two cycles: the founder's (≈ 255 s) and its daughter's (≈ 320 ± 30 s).
    s.meta.t_end_s = 700.0;
    let go = |seed| {
        let tmp = tempfile::tempdir().unwrap();
        let r = run(
            &s,
            &RunOptions {
                out_dir: Some(tmp.path().to_owned()),
                seed: Some(seed),
                ..Default::default()
            },
        )
        .unwrap();
        (
            r.divisions().unwrap().into_iter().collect::<Vec<_>>(),
            r.cells().unwrap().into_iter().collect::<Vec<_>>(),
        )
    };
    let (a, b, c) = (go(5), go(5), go(6));
    assert_eq!(a, b);
    assert_ne!(a.1, c.1);
    assert!(
        a.0.len() >= 2,
        "the lineage divided twice: {:?}",
        a.0.iter().map(|d| d.time_s).collect::<Vec<_>>()
    );
}

/// Follows daughter a of each division for `cycles` cycles, sampling every second: (cycle times,
/// birth areas, L/L* − 1 at ages over `settle_s`).
fn follow(cycles: usize, settle_s: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let s = default();
    let mut cell = founder(&s, 0);
    let (mut times, mut areas, mut excess) = (vec![], vec![], vec![]);
    for _ in 0..cycles {
        let birth = cell.state().time_s;
        areas.push(cell.state().contour.area());
        let division = loop {
            if let Some(outcome) = cell.advance((1.0 / s.lattice.dt_s).round() as u64) {
                match outcome {
                    EndOfLife::Divided(d) => break *d,
                    other => panic!("cycle {} ended as {other:?}", times.len()),
                }
            }
            let m = cell.sample();
            if m.time_s - birth > settle_s {
                excess.push(m.length_um / m.length_target_um - 1.0);
            }
        };
        times.push(division.time_s - birth);
        let [a, _] = division.daughters;
        cell = a;
    }
    (times, areas, excess)
}

/// Fig. 7 and 7e. Daughters inherit their share of the mother's membrane, so their cycle lasts Td
/// and their size holds. The first 30 s of a cycle are left out: the contour that closes the cut is
/// not inherited membrane, and at birth it keeps the length a few per cent above L*.
#[test]
fn cycles_track_the_doubling_time_at_a_steady_size_and_the_length_follows_eq_15() {
    let td = default().membrane.doubling_time_s;
    let (times, areas, excess) = follow(4, 30.0);
    println!("cycle times {times:.0?} s, birth areas {areas:.2?} µm²");
    for (k, t) in times.iter().enumerate().skip(1) {
        assert!((t / td - 1.0).abs() < 0.2, "cycle {k}: {t:.0} s for Td = {td} s");
    }
    let (first, last) = (areas[1], areas[areas.len() - 1]);
    assert!(
        (last / first - 1.0).abs() < 0.15,
        "birth area drifts from {first:.2} to {last:.2} µm²"
    );
    let within = excess.iter().filter(|e| e.abs() <= 0.02).count() as f64 / excess.len() as f64;
    let mut abs: Vec<f64> = excess.iter().map(|e| e.abs()).collect();
    abs.sort_by(f64::total_cmp);
    let median = abs[abs.len() / 2];
    println!(
        "L/L* − 1 after 30 s of age: median |.| {median:.4}, within 2%: {within:.3}, max {:.3}",
        abs[abs.len() - 1]
    );
    assert!(median < 0.01 && within > 0.9, "median {median:.4}, within 2% {within:.3}");
}

#[test]
fn every_stage_of_a_cycle_runs_in_order_and_timing_it_changes_nothing() {
    let s = default();
    let (mut timed, mut plain) = (founder(&s, 1), founder(&s, 1));
    timed.enable_stage_clock();
    let (a, b) = (until_division(&mut timed, 600.0), until_division(&mut plain, 600.0));
    assert_eq!(a.time_s, b.time_s);
    for (x, y) in a.daughters.iter().zip(&b.daughters) {
        assert_eq!(x.state(), y.state(), "a timed cell's daughters equal an untimed cell's");
    }
    let clock = timed.stage_clock().unwrap();
    let steps = timed.state().steps;
    let membrane_steps = steps / s.membrane.steps_per_membrane_step as u64;
    assert_eq!(clock.calls(Stage::Chemistry), steps);
    for stage in
        [Stage::Health, Stage::Osmosis, Stage::Motion, Stage::Shape, Stage::Remap, Stage::Exchange]
    {
        assert_eq!(clock.calls(stage), membrane_steps, "{} once per membrane step", stage.name());
    }
    assert_eq!(clock.calls(Stage::Division), 1);
    // The last membrane step found the neck, so it never asked about survival.
    assert_eq!(clock.calls(Stage::Survival), membrane_steps - 1);
    let neck = clock.calls(Stage::Neck);
    assert!(
        neck > 0 && neck <= membrane_steps,
        "the neck searched {neck} times in {membrane_steps} steps"
    );
    assert_eq!(
        clock.calls(Stage::Budget) + clock.calls(Stage::Noise),
        0,
        "no audit and no noise were asked"
    );
    let total: f64 = clock.times().iter().map(|t| t.seconds).sum();
    assert!(total > 0.0 && clock.seconds(Stage::Chemistry) > 0.0);
}
