//! `protocell stats`: against an independent count on a real run, and on a synthetic lineage whose
//! figures are computed by hand.

use polars::prelude::*;
use protocell::cell::fate::Fate;
use protocell::study::run::{run, RunOptions};
use protocell::study::stats::{compute, from_tables, Options};

use crate::common::scenario;

#[test]
fn stats_match_an_independent_count() {
    let s = scenario("[scenario]\nt_end_s = 700.0\n[membrane]\nrigid = false\n[population]\nmode = \"tree\"\nfounders = 2\nmax_generations = 2\n");
    let tmp = tempfile::tempdir().unwrap();
    let summary = run(
        &s,
        &RunOptions { out_dir: Some(tmp.path().to_owned()), threads: 2, ..Default::default() },
    )
    .unwrap();
    let st = compute(tmp.path(), Options { from_generation: 0, ..Default::default() }).unwrap();
    assert_eq!(st.founders, 2);
    assert_eq!(st.divisions, summary.divisions().unwrap().len());
    let simulated: Vec<_> =
        summary.cells().unwrap().into_iter().filter(|c| c.fate.is_simulated()).collect();
    for g in &st.generations {
        let cells: Vec<_> = simulated.iter().filter(|c| c.generation == g.generation).collect();
        assert_eq!(g.cells, cells.len(), "generation {}", g.generation);
        let divided: Vec<f64> = cells
            .iter()
            .filter(|c| c.fate == Fate::Divided)
            .map(|c| c.end.time_s - c.birth.time_s)
            .collect();
        assert_eq!(g.fates.divided, divided.len());
        let ended = cells.iter().filter(|c| c.fate != Fate::Alive).count();
        assert_eq!(g.reliability.n, ended);
        if !divided.is_empty() {
            let mean = divided.iter().sum::<f64>() / divided.len() as f64;
            assert!((g.cycle_mean_s.unwrap() - mean).abs() < 1e-9);
        }
        let founders: std::collections::BTreeSet<u64> =
            cells.iter().filter(|c| c.fate == Fate::Divided).map(|c| c.founder_id).collect();
        assert!((g.lineage_survival - founders.len() as f64 / 2.0).abs() < 1e-12);
    }
    let segregated = summary
        .divisions()
        .unwrap()
        .into_iter()
        .filter(|d| {
            d.dominant_a != d.dominant_b && d.dominant_a != "none" && d.dominant_b != "none"
        })
        .count();
    let seg = &st.measures["morphogen.segregated"];
    assert_eq!(seg.n, summary.divisions().unwrap().len());
    assert!((seg.estimate.unwrap() * seg.n as f64 - segregated as f64).abs() < 1e-9);
    let json = serde_json::to_value(&st).unwrap();
    assert!(json["measures"]["traits"]["cycle_time_s"]["mean"]["estimate"].is_number(), "{json:#}");
    assert!(json["generations"][0]["fates"]["divided"].is_number());
}

/// Two founder trees, every cycle 100 s and S_d = S_b + 10 µm² (a perfect adder):
///
/// ```text
/// A: 0 ─┬─ 1 ─┬─ 3 (÷)       B: 20 ─┬─ 21 (ruptured at age 50)
///       │     └─ 4 (ruptured)        └─ 22 (ruptured at age 75)
///       └─ 2 ─┬─ 5 (÷)
///             └─ 6 (÷)       3, 5, 6 divide at 300 s into unfollowed daughters
/// ```
fn synthetic() -> (DataFrame, DataFrame) {
    // id, parent, founder, generation, birth, end, fate, S_b, dominant
    type Row = (u64, Option<u64>, u64, u32, f64, f64, &'static str, f64, &'static str);
    let mut rows: Vec<Row> = vec![
        (0, None, 0, 0, 0.0, 100.0, "divided", 10.0, "g1"),
        (1, Some(0), 0, 1, 100.0, 200.0, "divided", 9.0, "g1"),
        (2, Some(0), 0, 1, 100.0, 200.0, "divided", 11.0, "g2"),
        (3, Some(1), 0, 2, 200.0, 300.0, "divided", 8.0, "g2"),
        (4, Some(1), 0, 2, 200.0, 250.0, "ruptured", 10.0, "g1"),
        (5, Some(2), 0, 2, 200.0, 300.0, "divided", 10.0, "g2"),
        (6, Some(2), 0, 2, 200.0, 300.0, "divided", 12.0, "g1"),
        (20, None, 20, 0, 0.0, 100.0, "divided", 14.0, "g1"),
        (21, Some(20), 20, 1, 100.0, 150.0, "ruptured", 5.0, "g2"),
        (22, Some(20), 20, 1, 100.0, 175.0, "ruptured", 5.0, "g2"),
    ];
    for (k, parent) in [3u64, 3, 5, 5, 6, 6].into_iter().enumerate() {
        rows.push((7 + k as u64, Some(parent), 0, 3, 300.0, 300.0, "unfollowed", 9.0, "g1"));
    }
    let area_end = |r: &Row| if r.6 == "divided" { r.7 + 10.0 } else { r.7 + 2.0 };
    let cells = df!(
        "cell_id" => rows.iter().map(|r| r.0).collect::<Vec<_>>(),
        "parent_id" => rows.iter().map(|r| r.1).collect::<Vec<_>>(),
        "founder_id" => rows.iter().map(|r| r.2).collect::<Vec<_>>(),
        "generation" => rows.iter().map(|r| r.3).collect::<Vec<_>>(),
        "birth_time_s" => rows.iter().map(|r| r.4).collect::<Vec<_>>(),
        "end_time_s" => rows.iter().map(|r| r.5).collect::<Vec<_>>(),
        "fate" => rows.iter().map(|r| r.6).collect::<Vec<_>>(),
        "area_birth_um2" => rows.iter().map(|r| r.7).collect::<Vec<_>>(),
        "area_end_um2" => rows.iter().map(area_end).collect::<Vec<_>>(),
        "dominant_at_birth" => rows.iter().map(|r| r.8).collect::<Vec<_>>(),
    )
    .unwrap();
    let parents = [0u64, 1, 2, 3, 5, 6, 20];
    let divisions = df!(
        "parent_id" => parents.to_vec(),
        "area_fraction_a" => [0.6, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5],
        "dominant_a" => ["g1", "g2", "g2", "g1", "g1", "g1", "g2"],
        "dominant_b" => ["g2", "g1", "g1", "g2", "g2", "g2", "g2"],
    )
    .unwrap();
    (cells, divisions)
}

fn close(got: Option<f64>, want: f64, what: &str) {
    let got = got.unwrap_or_else(|| panic!("{what}: no value"));
    assert!(
        (got - want).abs() < 1e-12 * want.abs().max(1.0),
        "{what}: {got} against {want} by hand"
    );
}

#[test]
fn a_synthetic_lineage_gives_the_figures_computed_by_hand() {
    let (cells, divisions) = synthetic();
    let st =
        from_tables(&cells, &divisions, Options { from_generation: 0, resamples: 200, seed: 5 })
            .unwrap();
    let m = |k: &str| st.measures.get(k).unwrap_or_else(|| panic!("no {k}")).estimate;
    // 10 ended cycles, 7 divided.
    close(m("fates.divided"), 0.7, "reliability");
    close(m("fates.ruptured"), 0.3, "rupture fraction");
    // A perfect adder.
    close(m("size_control.division_on_birth_slope"), 1.0, "S_d slope");
    close(m("size_control.added_on_birth_slope"), 0.0, "Δ slope");
    close(m("traits.cycle_time_s.mean"), 100.0, "τ");
    close(m("traits.cycle_time_s.sd"), 0.0, "sd τ");
    close(m("traits.division_asymmetry.mean"), (0.4 + 6.0 * 0.5) / 7.0, "asymmetry");
    // Birth areas, mother-daughter (10,9) (10,11) (9,8) (11,10) (11,12): Sxy 4, Sxx 2.8, Syy 10.
    close(m("kin.mother_daughter.birth_area_um2"), 4.0 / 28f64.sqrt(), "mother-daughter S_b");
    // Sisters (9,11) and (10,12) in both orders: Sxy −3, Sxx = Syy = 5.
    close(m("kin.sisters.birth_area_um2"), -0.6, "sister S_b");
    // Cousins 3-5 (8,10) and 3-6 (8,12) in both orders: Sxy −9, Sxx = Syy = 11.
    close(m("kin.cousins.birth_area_um2"), -9.0 / 11.0, "cousin S_b");
    assert_eq!(st.measures["kin.sisters.birth_area_um2"].n, 2);
    assert_eq!(m("kin.mother_daughter.cycle_time_s"), None, "τ has no spread");
    // Offspring: 0 → 2, 1 → 1, 2 → 2, 20 → 0 (3, 5 and 6 have unfollowed daughters): q = p0/p2 =
    // 0.5.
    close(m("branching.p0"), 0.25, "p0");
    close(m("branching.p1"), 0.25, "p1");
    close(m("branching.p2"), 0.5, "p2");
    close(m("branching.extinction_probability"), 0.5, "q");
    // Euler-Lotka: 2 · 0.7 · e^(−100 Λ) = 1.
    close(m("growth.euler_lotka_per_s"), 1.4f64.ln() / 100.0, "Euler-Lotka Λ");
    // Alternation 5 of 8 daughters; reliability g1 4/5, g2 3/5; segregated 6 of 7 divisions.
    close(m("morphogen.alternated"), 5.0 / 8.0, "alternation");
    close(m("morphogen.reliability.g1"), 0.8, "g1 reliability");
    close(m("morphogen.reliability.g1_minus_g2"), 0.2, "reliability difference");
    close(m("morphogen.segregated"), 6.0 / 7.0, "segregation");
    // Kaplan-Meier of any failure: ages 50 (2 of 10 at risk), 75 (1 of 8).
    let any = &st.survival[0];
    assert_eq!(any.failure, "any");
    let steps: Vec<_> = any.steps.iter().map(|s| (s.age_s, s.at_risk, s.failures)).collect();
    assert_eq!(steps, [(50.0, 10, 2), (75.0, 8, 1)]);
    close(Some(any.steps[1].survival), 0.7, "S(75 s)");
    let greenwood: f64 = 2.0 / (10.0 * 8.0) + 1.0 / (8.0 * 7.0);
    close(
        Some(any.steps[1].lo),
        0.7 - 1.959963984540054 * 0.7 * greenwood.sqrt(),
        "Greenwood band",
    );
    // Extinct lineages: 0/2, 1/2, 1/2, then censored; predicted 0, p0 = 0.25, f(0.25) = 0.34375.
    let observed: Vec<_> =
        st.extinction.iter().map(|e| e.observed.as_ref().and_then(|o| o.estimate)).collect();
    assert_eq!(observed, [Some(0.0), Some(0.5), Some(0.5), None]);
    let predicted: Vec<_> = st.extinction.iter().map(|e| e.predicted.unwrap()).collect();
    assert_eq!(predicted[..3], [0.0, 0.25, 0.34375]);
    // Per generation: generation 1 has 4 cells, 2 divided and 2 ruptured.
    let g1 = &st.generations[1];
    assert_eq!((g1.cells, g1.fates.divided, g1.fates.ruptured), (4, 2, 2));
}

#[test]
fn the_bootstrap_resamples_whole_trees_reproducibly() {
    let (cells, divisions) = synthetic();
    let opts = Options { from_generation: 0, resamples: 300, seed: 9 };
    let a = from_tables(&cells, &divisions, opts).unwrap();
    assert_eq!(a, from_tables(&cells, &divisions, opts).unwrap(), "same seed, same report");
    // Resamples are AA (mean S_b 10), AB (74/7) and BB (14): the percentile interval is [10, 14].
    let key = "traits.birth_area_um2.mean";
    assert_eq!((a.measures[key].lo, a.measures[key].hi), (Some(10.0), Some(14.0)));
    // Tree A alone: no interval from one tree.
    let only_a = cells.clone().lazy().filter(col("founder_id").eq(lit(0u64))).collect().unwrap();
    let one = from_tables(&only_a, &divisions.head(Some(6)), opts).unwrap();
    assert!(one.measures[key].estimate.is_some() && one.measures[key].lo.is_none());
    // Tree A twice (two replicates): every resample is A twice, so the interval has no width.
    let two_replicates = |df: &DataFrame| {
        let copies = [0u32, 1].map(|r| df.clone().lazy().with_column(lit(r).alias("replicate")));
        concat(copies, UnionArgs::default()).unwrap().collect().unwrap()
    };
    let same =
        from_tables(&two_replicates(&only_a), &two_replicates(&divisions.head(Some(6))), opts)
            .unwrap();
    let i = &same.measures[key];
    assert_eq!((i.lo, i.hi), (i.estimate, i.estimate), "{i:?}");
}
