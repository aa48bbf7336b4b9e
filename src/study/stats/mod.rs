//! `protocell stats`: lineage statistics with their uncertainty, from a run's Parquet tables (read
//! with polars) or any tables with the same columns.
//!
//! Per generation: cells, fates, reliability (divided / ended, Wilson interval), cycle time,
//! daughter size balance and lineage survival. Over the cycles of generation ≥ `from_generation`
//! (default 1: a founder's first cycle starts from the scenario's initial state, not from a
//! division): fates, trait summaries, size control, kin correlations, the branching process,
//! Euler-Lotka growth, morphogen inheritance ([`measures`]), Kaplan-Meier time to failure and
//! lineage extinction by generation ([`survival`]). Proportions carry Wilson intervals; every other
//! figure a percentile interval from a seeded bootstrap that resamples whole founder trees, since
//! cells of one tree are not independent. Cells alive at the end are censored, never counted as
//! failures.

pub mod family;
pub mod interval;
pub mod measures;
pub mod moments;
mod report;
pub mod survival;
pub mod trees;

use std::collections::BTreeMap;
use std::path::Path;

use polars::prelude::*;
use rayon::prelude::*;
use serde::{Serialize, Serializer};

use crate::cell::fate::Fate;
use crate::error::Error;
use crate::output::layout::RunDir;
use interval::{draws, percentile, wilson, Interval};
use measures::{counts, values, ENDED};
use survival::{curves, extinction, Curve, Extinction};
use trees::Tree;

/// How the statistics are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Options {
    /// Cells of lower generations are left out of the run-wide figures.
    pub from_generation: u32,
    /// Bootstrap resamples of the founder trees.
    pub resamples: usize,
    /// Seed of the bootstrap (SplitMix64, reproducible in the Python port).
    pub seed: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options { from_generation: 1, resamples: 1000, seed: 1 }
    }
}

/// Simulated cells of one generation by fate.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FateCounts {
    pub divided: usize,
    pub ruptured: usize,
    pub stalled: usize,
    pub extinct: usize,
    pub quarantined: usize,
    pub alive: usize,
}

impl FateCounts {
    /// The counter of `f`, in the order of [`Fate::SIMULATED`]; None for the recorded-only fates.
    fn slot(&mut self, f: Fate) -> Option<&mut usize> {
        let FateCounts { divided, ruptured, stalled, extinct, quarantined, alive } = self;
        let i = Fate::SIMULATED.iter().position(|&s| s == f)?;
        Some(
            [divided, ruptured, stalled, extinct, quarantined, alive]
                .into_iter()
                .nth(i)
                .expect("six counters"),
        )
    }

    fn add(&mut self, f: Fate) {
        if let Some(n) = self.slot(f) {
            *n += 1;
        }
    }

    /// Cells of fate `f` (0 for the recorded-only fates).
    pub fn get(&self, f: Fate) -> usize {
        let FateCounts { divided, ruptured, stalled, extinct, quarantined, alive } = *self;
        let i = Fate::SIMULATED.iter().position(|&s| s == f);
        i.map_or(0, |i| [divided, ruptured, stalled, extinct, quarantined, alive][i])
    }
}

/// One generation's row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GenerationStats {
    pub generation: u32,
    /// Simulated cells.
    pub cells: usize,
    pub fates: FateCounts,
    /// Divided among ended cycles.
    pub reliability: Interval,
    pub cycle_mean_s: Option<f64>,
    pub cycle_std_s: Option<f64>,
    /// Mean over this generation's divisions of smaller / larger daughter area.
    pub size_balance: Option<f64>,
    /// Fraction of founders with a descendant of this generation that divided.
    pub lineage_survival: f64,
}

/// The report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stats {
    pub founders: usize,
    pub divisions: usize,
    pub options: Options,
    /// How the intervals are obtained.
    pub intervals: &'static str,
    /// Simulated cells of generation ≥ from_generation alive at the end (censored).
    pub censored: usize,
    /// Every run-wide figure by dotted key (`fates.divided`, `traits.cycle_time_s.mean`, ...); the
    /// JSON nests them by key.
    #[serde(serialize_with = "nested")]
    pub measures: BTreeMap<String, Interval>,
    /// Sister against mother-daughter cycle-time correlation, in words.
    pub kin_pattern: String,
    pub generations: Vec<GenerationStats>,
    pub extinction: Vec<Extinction>,
    pub survival: Vec<Curve>,
}

pub const INTERVALS: &str =
    "95%: Wilson for proportions; otherwise percentile bootstrap resampling whole founder trees";

fn nested<S: Serializer>(m: &BTreeMap<String, Interval>, s: S) -> Result<S::Ok, S::Error> {
    let mut root = serde_json::Map::new();
    for (key, v) in m {
        let mut node = &mut root;
        let mut parts: Vec<&str> = key.split('.').collect();
        let last = parts.pop().unwrap_or_default();
        for p in parts {
            node = node
                .entry(p)
                .or_insert_with(|| serde_json::Value::Object(Default::default()))
                .as_object_mut()
                .expect("a measure key is not also a prefix");
        }
        node.insert(last.to_owned(), serde_json::to_value(v).map_err(serde::ser::Error::custom)?);
    }
    root.serialize(s)
}

pub(crate) fn read(dir: &Path, name: &str) -> Result<DataFrame, Error> {
    let path = dir.join(name);
    let file = std::fs::File::open(&path)
        .map_err(|e| Error::Path { path: path.clone(), reason: e.to_string() })?;
    ParquetReader::new(file)
        .finish()
        .map_err(|e| Error::Path { path, reason: format!("not a readable Parquet file: {e}") })
}

pub(crate) fn polars_error(e: PolarsError) -> Error {
    Error::Internal { what: "statistics".into(), source: e.into() }
}

/// The statistics of the run in `dir`.
pub fn compute(dir: &Path, options: Options) -> Result<Stats, Error> {
    let run = RunDir::open(dir)?;
    from_tables(&read(run.root(), RunDir::CELLS)?, &read(run.root(), RunDir::DIVISIONS)?, options)
}

/// The statistics of `cells` and `divisions` tables (a `replicate` column separates runs).
pub fn from_tables(
    cells: &DataFrame,
    divisions: &DataFrame,
    options: Options,
) -> Result<Stats, Error> {
    let trees = trees::build(cells, divisions)?;
    Ok(of_trees(&trees, divisions.height(), options))
}

/// The statistics of founder trees.
pub fn of_trees(trees: &[Tree], divisions: usize, options: Options) -> Stats {
    let all: Vec<&Tree> = trees.iter().collect();
    let from = options.from_generation;
    let mut measures = BTreeMap::new();
    for c in counts(&all, from).into_iter().chain(family::counts(&all, from)) {
        measures.insert(c.key, wilson(c.k, c.n));
    }
    let resampled: Vec<Vec<measures::Value>> = draws(trees.len(), options.resamples, options.seed)
        .par_iter()
        .map(|draw| all_values(&draw.iter().map(|&i| &trees[i]).collect::<Vec<_>>(), from))
        .collect();
    for (k, v) in all_values(&all, from).into_iter().enumerate() {
        let boot = resampled.iter().filter_map(|r| r[k].value).collect();
        measures.insert(v.key, percentile(v.value, v.n, boot, trees.len()));
    }
    let p = |k: usize| measures[&format!("branching.p{k}")].estimate;
    let offspring = p(0).zip(p(1)).zip(p(2)).map(|((a, b), c)| [a, b, c]);
    let censored = all
        .iter()
        .flat_map(|t| &t.cells)
        .filter(|c| c.generation >= from && c.fate == Fate::Alive)
        .count();
    Stats {
        founders: trees.len(),
        divisions,
        options,
        intervals: INTERVALS,
        censored,
        kin_pattern: kin_pattern(&measures),
        generations: per_generation(&all),
        extinction: extinction(&all, offspring),
        survival: curves(&all, from),
        measures,
    }
}

/// The figures reported with bootstrap intervals, in a fixed order.
fn all_values(trees: &[&Tree], from: u32) -> Vec<measures::Value> {
    let mut v = values(trees, from);
    v.extend(family::values(trees, from));
    v
}

fn kin_pattern(m: &BTreeMap<String, Interval>) -> String {
    let (md, si) = (&m["kin.mother_daughter.cycle_time_s"], &m["kin.sisters.cycle_time_s"]);
    match (md.estimate, si.estimate) {
        (Some(a), Some(b)) if b > a => {
            let separate = si.lo.zip(md.hi).is_some_and(|(lo, hi)| lo > hi);
            format!(
                "sister τ correlation {b:.2} above mother-daughter {a:.2} ({}): a variable inherited by both sisters sets τ",
                if separate { "intervals separate" } else { "intervals overlap" }
            )
        }
        (Some(a), Some(b)) => {
            format!("sister τ correlation {b:.2} not above mother-daughter {a:.2}")
        }
        _ => "too few pairs".to_owned(),
    }
}

fn per_generation(trees: &[&Tree]) -> Vec<GenerationStats> {
    let all = || trees.iter().flat_map(|t| &t.cells);
    let deepest = all().map(|c| c.generation).max();
    (0..=deepest.unwrap_or(0))
        .filter(|&g| all().any(|c| c.generation == g && c.fate.is_simulated()))
        .map(|g| {
            let mut fates = FateCounts::default();
            let of = || all().filter(move |c| c.generation == g);
            for c in of().filter(|c| c.fate.is_simulated()) {
                fates.add(c.fate);
            }
            let ended: usize = ENDED.iter().map(|&f| fates.get(f)).sum();
            let tau: Vec<f64> = of().filter_map(|c| c.cycle_s()).collect();
            let balance: Vec<f64> =
                of().filter_map(|c| c.smaller_fraction).map(|f| f / (1.0 - f)).collect();
            let surviving = trees
                .iter()
                .filter(|t| t.cells.iter().any(|c| c.generation == g && c.fate == Fate::Divided));
            GenerationStats {
                generation: g,
                cells: of().filter(|c| c.fate.is_simulated()).count(),
                reliability: wilson(fates.divided, ended),
                cycle_mean_s: moments::mean(&tau),
                cycle_std_s: moments::sd(&tau),
                size_balance: moments::mean(&balance),
                lineage_survival: surviving.count() as f64 / trees.len().max(1) as f64,
                fates,
            }
        })
        .collect()
}

impl Stats {
    /// Tidy tables for `--parquet`: measures, generations, survival and extinction.
    pub fn frames(&self) -> PolarsResult<Vec<(&'static str, DataFrame)>> {
        let interval_columns = |prefix: &str, v: Vec<&Interval>| {
            let name =
                |s: &str| if prefix.is_empty() { s.to_owned() } else { format!("{prefix}_{s}") };
            vec![
                Column::new(
                    name("estimate").into(),
                    v.iter().map(|i| i.estimate).collect::<Vec<_>>(),
                ),
                Column::new(name("lo").into(), v.iter().map(|i| i.lo).collect::<Vec<_>>()),
                Column::new(name("hi").into(), v.iter().map(|i| i.hi).collect::<Vec<_>>()),
                Column::new(name("n").into(), v.iter().map(|i| i.n as u64).collect::<Vec<_>>()),
            ]
        };
        let m: Vec<(&String, &Interval)> = self.measures.iter().collect();
        let mut cols =
            vec![Column::new("key".into(), m.iter().map(|(k, _)| k.as_str()).collect::<Vec<_>>())];
        cols.extend(interval_columns("", m.iter().map(|(_, i)| *i).collect()));
        cols.push(Column::new(
            "method".into(),
            m.iter()
                .map(|(_, i)| {
                    serde_json::to_value(i.method)
                        .map(|v| v.as_str().unwrap_or_default().to_owned())
                        .unwrap_or_default()
                })
                .collect::<Vec<_>>(),
        ));
        let measures = DataFrame::new(m.len(), cols)?;

        let g = &self.generations;
        let mut cols = vec![
            Column::new("generation".into(), g.iter().map(|r| r.generation).collect::<Vec<_>>()),
            Column::new("cells".into(), g.iter().map(|r| r.cells as u64).collect::<Vec<_>>()),
        ];
        for f in ENDED.iter().chain([&Fate::Alive]) {
            cols.push(Column::new(
                f.name().into(),
                g.iter().map(|r| r.fates.get(*f) as u64).collect::<Vec<_>>(),
            ));
        }
        cols.extend(interval_columns("reliability", g.iter().map(|r| &r.reliability).collect()));
        cols.extend([
            Column::new(
                "cycle_mean_s".into(),
                g.iter().map(|r| r.cycle_mean_s).collect::<Vec<_>>(),
            ),
            Column::new("cycle_std_s".into(), g.iter().map(|r| r.cycle_std_s).collect::<Vec<_>>()),
            Column::new(
                "size_balance".into(),
                g.iter().map(|r| r.size_balance).collect::<Vec<_>>(),
            ),
            Column::new(
                "lineage_survival".into(),
                g.iter().map(|r| r.lineage_survival).collect::<Vec<_>>(),
            ),
        ]);
        let generations = DataFrame::new(g.len(), cols)?;

        let steps: Vec<(&str, &survival::Step)> = self
            .survival
            .iter()
            .flat_map(|c| c.steps.iter().map(move |s| (c.failure.as_str(), s)))
            .collect();
        let survival = DataFrame::new(
            steps.len(),
            vec![
                Column::new("failure".into(), steps.iter().map(|s| s.0).collect::<Vec<_>>()),
                Column::new("age_s".into(), steps.iter().map(|s| s.1.age_s).collect::<Vec<_>>()),
                Column::new(
                    "at_risk".into(),
                    steps.iter().map(|s| s.1.at_risk as u64).collect::<Vec<_>>(),
                ),
                Column::new(
                    "failures".into(),
                    steps.iter().map(|s| s.1.failures as u64).collect::<Vec<_>>(),
                ),
                Column::new(
                    "survival".into(),
                    steps.iter().map(|s| s.1.survival).collect::<Vec<_>>(),
                ),
                Column::new("lo".into(), steps.iter().map(|s| s.1.lo).collect::<Vec<_>>()),
                Column::new("hi".into(), steps.iter().map(|s| s.1.hi).collect::<Vec<_>>()),
            ],
        )?;

        let e = &self.extinction;
        let missing =
            Interval { estimate: None, lo: None, hi: None, n: 0, method: interval::Method::Wilson };
        let mut cols = vec![
            Column::new("generation".into(), e.iter().map(|r| r.generation).collect::<Vec<_>>()),
            Column::new("predicted".into(), e.iter().map(|r| r.predicted).collect::<Vec<_>>()),
        ];
        cols.extend(interval_columns(
            "observed",
            e.iter().map(|r| r.observed.as_ref().unwrap_or(&missing)).collect(),
        ));
        let extinction = DataFrame::new(e.len(), cols)?;
        Ok(vec![
            ("stats_measures.parquet", measures),
            ("stats_generations.parquet", generations),
            ("stats_survival.parquet", survival),
            ("stats_extinction.parquet", extinction),
        ])
    }
}
