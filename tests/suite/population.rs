//! Populations: determinism across thread counts, lineage consistency of the output files, modes.

use std::path::Path;

use polars::prelude::*;
use protocell::study::run::{run, RunOptions};
use protocell::Scenario;

use crate::common::{same_outputs, scenario};

fn small_tree(mode: &str, founders: u32) -> Scenario {
    scenario(&format!(
        "[scenario]\nname = \"small\"\nt_end_s = 700.0\n[membrane]\nrigid = false\n\
         [population]\nmode = \"{mode}\"\nfounders = {founders}\nmax_generations = 2\nmax_cells = 2\n[output]\nsample_interval_s = 20.0\n"
    ))
}

/// Generations of the simulated (not unfollowed) cells of a cells table.
trait Simulated {
    fn simulated_generations(&self) -> Vec<u32>;
}

impl Simulated for DataFrame {
    fn simulated_generations(&self) -> Vec<u32> {
        let fate = self.column("fate").unwrap().str().unwrap().clone();
        let generation = self.column("generation").unwrap().u32().unwrap().clone();
        fate.iter()
            .zip(generation.iter())
            .filter(|(f, _)| *f != Some("unfollowed"))
            .map(|(_, g)| g.unwrap())
            .collect()
    }
}

fn read(dir: &Path, name: &str) -> DataFrame {
    ParquetReader::new(std::fs::File::open(dir.join(name)).unwrap()).finish().unwrap()
}

fn go(s: &Scenario, dir: &Path, threads: usize, seed: u64) {
    run(
        s,
        &RunOptions {
            out_dir: Some(dir.to_owned()),
            threads,
            seed: Some(seed),
            ..Default::default()
        },
    )
    .unwrap();
}

/// With the chemical Langevin noise on, so that both of a cell's streams are covered.
#[test]
fn results_are_identical_for_one_and_two_threads_and_differ_with_the_seed() {
    let mut s = small_tree("tree", 2);
    s.noise.langevin = 1e-6;
    let tmp = tempfile::tempdir().unwrap();
    let (one, two, other) =
        (tmp.path().join("one"), tmp.path().join("two"), tmp.path().join("other"));
    go(&s, &one, 1, 1);
    go(&s, &two, 2, 1);
    go(&s, &other, 2, 2);
    same_outputs(&one, &two, "1 and 2 threads");
    assert!(
        !read(&one, "cells.parquet").equals_missing(&read(&other, "cells.parquet")),
        "another seed, another tree"
    );
}

#[test]
fn lineage_tables_are_consistent() {
    let s = small_tree("tree", 2);
    let tmp = tempfile::tempdir().unwrap();
    go(&s, tmp.path(), 2, 3);
    let cells = read(tmp.path(), "cells.parquet");
    let divisions = read(tmp.path(), "divisions.parquet");
    let id = cells.column("cell_id").unwrap().u64().unwrap().clone();
    let parent = cells.column("parent_id").unwrap().u64().unwrap().clone();
    let generation = cells.column("generation").unwrap().u32().unwrap().clone();
    let fate = cells.column("fate").unwrap().str().unwrap().clone();
    let birth = cells.column("birth_time_s").unwrap().f64().unwrap().clone();
    let end = cells.column("end_time_s").unwrap().f64().unwrap().clone();
    let cycle = cells.column("cycle_time_s").unwrap().f64().unwrap().clone();
    let n = cells.height();
    let row_of = |x: u64| (0..n).find(|&k| id.get(k) == Some(x));
    let founders = (0..n).filter(|&k| parent.get(k).is_none()).count();
    assert_eq!(founders, 2);
    assert!(divisions.height() >= 4, "{} divisions", divisions.height());
    assert_eq!(n, founders + 2 * divisions.height(), "cells = founders + 2 × divisions");
    for k in 0..n {
        if let Some(p) = parent.get(k) {
            let pk = row_of(p).expect("the parent is recorded");
            assert_eq!(fate.get(pk), Some("divided"));
            assert_eq!(generation.get(k).unwrap(), generation.get(pk).unwrap() + 1);
            assert!(
                (birth.get(k).unwrap() - end.get(pk).unwrap()).abs() < 1e-9,
                "born when the parent divided"
            );
        }
        match fate.get(k) {
            Some("divided") => {
                assert!(
                    (cycle.get(k).unwrap() - (end.get(k).unwrap() - birth.get(k).unwrap())).abs()
                        < 1e-9
                )
            }
            _ => assert!(cycle.get(k).is_none()),
        }
    }
    let daughters = |p: u64| (0..n).filter(|&k| parent.get(k) == Some(p)).count();
    for p in divisions.column("parent_id").unwrap().u64().unwrap().into_no_null_iter() {
        assert_eq!(daughters(p), 2);
    }
    // The Newick trees carry the same leaves and branch lengths.
    let nwk = std::fs::read_to_string(tmp.path().join("lineage.nwk")).unwrap();
    assert_eq!(nwk.lines().count(), founders);
    for k in 0..n {
        let label = format!("c{}:", id.get(k).unwrap());
        let at = nwk.find(&label).unwrap_or_else(|| panic!("{label} missing"));
        let rest = &nwk[at + label.len()..];
        let length: f64 = rest[..rest.find('[').unwrap()].parse().unwrap();
        assert!((length - (end.get(k).unwrap() - birth.get(k).unwrap())).abs() < 1e-9);
        let leaf = daughters(id.get(k).unwrap()) == 0;
        let preceded_by_paren = nwk[..at].ends_with(')');
        assert_eq!(leaf, !preceded_by_paren, "c{} leaf {leaf}", id.get(k).unwrap());
    }
}

#[test]
fn capped_mode_thins_reproducibly_and_lineage_mode_follows_one_daughter() {
    let tmp = tempfile::tempdir().unwrap();
    // Two founders, max_cells = 2: generation 1 (four cells) is thinned already, whatever the
    // later cycles do.
    let capped = small_tree("capped", 2);
    go(&capped, &tmp.path().join("a"), 2, 1);
    go(&capped, &tmp.path().join("b"), 1, 1);
    let (a, b) = (
        read(&tmp.path().join("a"), "cells.parquet"),
        read(&tmp.path().join("b"), "cells.parquet"),
    );
    assert!(a.equals_missing(&b));
    let fates = a.column("fate").unwrap().str().unwrap().clone();
    assert!(
        fates.iter().any(|f| f == Some("sampled_out")),
        "max_cells = 2 thins the four cells of generation 1"
    );
    let lineage = small_tree("lineage", 1);
    go(&lineage, &tmp.path().join("l"), 2, 1);
    let l = read(&tmp.path().join("l"), "cells.parquet");
    let simulated = l.simulated_generations();
    assert_eq!(
        simulated.len() as u32,
        simulated.iter().max().unwrap() + 1,
        "one simulated cell per generation: {simulated:?}"
    );
    assert!(simulated.len() >= 2, "the lineage divided");
    // Frames are the library's default in lineage mode only, whoever calls it (run, sweep).
    let pngs = |d: &Path| std::fs::read_dir(d.join("frames")).map_or(0, |e| e.count());
    assert!(pngs(&tmp.path().join("l")) > 0, "a lineage writes frames by default");
    assert_eq!(pngs(&tmp.path().join("a")), 0, "a capped population does not");
}

/// Capped mode holds its cap: one founder, max_cells = 6, followed to generation 7. Generations 0-2
/// are whole (1, 2, 4), generation 3 crosses the cap (each of 4 divisions keeps one or two
/// daughters: 4 to 8 cells), and from then on every division of a followed cell passes on exactly
/// one followed daughter, so each later generation holds as many cells as its parents' generation
/// divided.
#[test]
fn capped_mode_holds_its_cap_generation_after_generation() {
    let s = scenario(
        "[scenario]\nname = \"cap\"\nt_end_s = 2500.0\n[membrane]\nrigid = false\n\
         [population]\nmode = \"capped\"\nfounders = 1\nmax_generations = 7\nmax_cells = 6\n[output]\nsample_interval_s = 50.0\n",
    );
    let tmp = tempfile::tempdir().unwrap();
    go(&s, tmp.path(), 2, 3);
    let cells = read(tmp.path(), "cells.parquet");
    let generation = cells.column("generation").unwrap().u32().unwrap().clone();
    let fate = cells.column("fate").unwrap().str().unwrap().clone();
    let count = |g: u32, pick: &dyn Fn(&str) -> bool| {
        generation
            .iter()
            .zip(fate.iter())
            .filter(|(x, f)| *x == Some(g) && f.is_some_and(pick))
            .count()
    };
    let followed = |g| count(g, &|f| f != "sampled_out" && f != "unfollowed");
    let divided = |g| count(g, &|f| f == "divided");
    let counts: Vec<usize> = (0..=7).map(followed).collect();
    println!(
        "followed per generation {counts:?}; divided {:?}",
        (0..=7).map(divided).collect::<Vec<_>>()
    );
    assert_eq!(&counts[..3], &[1, 2, 4]);
    assert!((4..=8).contains(&counts[3]), "generation 3 crosses the cap of 6: {counts:?}");
    for g in 4..=7 {
        assert_eq!(
            counts[g as usize],
            divided(g - 1),
            "generation {g}: one followed daughter per division"
        );
    }
    assert!(counts[7] >= 3, "the cap held to generation 7: {counts:?}");
}

/// A failed cell's sampled-out sister stands in for it. The capped population of the test above,
/// with a stall age of 1.03 Td (309 s) that about one cycle in ten outlasts: past the cap no
/// stalled cell leaves its sister sampled out, the sister runs from its birth instead, and each
/// generation goes on (divides) with as many cells as the one before divided, less the pairs of
/// sisters that both stalled.
#[test]
fn a_stalled_cells_sister_stands_in_for_it_on_any_number_of_threads() {
    let s = scenario(
        "[scenario]\nname = \"stand-in\"\nt_end_s = 2500.0\n[membrane]\nrigid = false\n[division]\nstall_doubling_times = 1.03\n\
         [population]\nmode = \"capped\"\nfounders = 1\nmax_generations = 7\nmax_cells = 6\n[output]\nsample_interval_s = 50.0\n",
    );
    let tmp = tempfile::tempdir().unwrap();
    go(&s, &tmp.path().join("a"), 2, 3);
    go(&s, &tmp.path().join("b"), 1, 3);
    same_outputs(&tmp.path().join("a"), &tmp.path().join("b"), "1 and 2 threads");
    let cells = read(&tmp.path().join("a"), "cells.parquet");
    let column = |name: &str| cells.column(name).unwrap().clone();
    let (generation, parent, fate) = (column("generation"), column("parent_id"), column("fate"));
    let mut sisters: std::collections::BTreeMap<(u32, u64), Vec<String>> = Default::default();
    for k in 0..cells.height() {
        if let (Some(g), Some(p)) = (generation.u32().unwrap().get(k), parent.u64().unwrap().get(k))
        {
            sisters.entry((g, p)).or_default().push(fate.str().unwrap().get(k).unwrap().to_owned());
        }
    }
    let count = |g: u32, pick: &dyn Fn(&[String]) -> usize| {
        sisters.iter().filter(|((x, _), _)| *x == g).map(|(_, f)| pick(f)).sum::<usize>()
    };
    let divided = |f: &[String]| f.iter().filter(|x| *x == "divided").count();
    let stalled = |f: &[String]| f.iter().filter(|x| *x == "stalled").count();
    let (mut stood_in, mut lost) = (0, 0);
    for g in 4..=7 {
        for f in sisters.iter().filter(|((x, _), _)| *x == g).map(|(_, f)| f) {
            assert!(
                !(f.contains(&"stalled".into()) && f.contains(&"sampled_out".into())),
                "generation {g}: {f:?}"
            );
        }
        let both = count(g, &|f| usize::from(stalled(f) == 2));
        assert_eq!(count(g, &divided), count(g - 1, &divided) - both, "generation {g}");
        stood_in += count(g, &|f| usize::from(stalled(f) == 1 && divided(f) == 1));
        lost += both;
    }
    println!("stand-ins that divided {stood_in}, lines lost {lost}");
    assert!(stood_in > 0, "a stand-in ran");
}
