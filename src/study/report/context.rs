//! What the report's page shows, as the template's context: the statistics' own JSON (so that the
//! page's numbers are those of `protocell stats --json`), the charts as SVG, the movie as base64,
//! and the failures.

use std::path::Path;

use base64::Engine;
use polars::prelude::DataFrame;
use serde_json::{json, Value};

use super::plots::{self, Axes, Branch, Estimate};
use crate::cell::fate::Fate;
use crate::error::Error;
use crate::output::layout::{RunDir, SweepDir};
use crate::output::render;
use crate::study::stats::trees::{self, Morphogen, Tree};
use crate::study::stats::{self, Options, Stats};
use crate::study::sweep_stats;

/// The run-wide measures the page lists: key, what it is, unit.
const HEADLINE: [(&str, &str, &str); 14] = [
    ("fates.divided", "reliability (divided / ended cycles)", ""),
    ("traits.cycle_time_s.mean", "mean cycle time τ", "s"),
    ("traits.cycle_time_s.cv", "coefficient of variation of τ", ""),
    ("traits.birth_area_um2.mean", "mean birth area S_b", "µm²"),
    ("traits.added_area_um2.mean", "mean added area Δ", "µm²"),
    ("size_control.division_on_birth_slope", "slope of S_d on S_b (0 sizer, 1 adder, 2 timer)", ""),
    ("size_control.alpha", "size-control strength α", ""),
    ("kin.mother_daughter.cycle_time_s", "τ correlation, mother-daughter", ""),
    ("kin.sisters.cycle_time_s", "τ correlation, sisters", ""),
    ("kin.cousins.cycle_time_s", "τ correlation, cousins", ""),
    ("kin.mother_daughter.birth_area_um2", "S_b correlation, mother-daughter", ""),
    ("morphogen.segregated", "divisions giving one g1 and one g2 daughter", ""),
    ("branching.extinction_probability", "extinction probability of a line", ""),
    ("growth.euler_lotka_per_s", "population growth rate (Euler-Lotka)", "1/s"),
];

/// The failures the page lists at most; the rest are counted.
const FAILURES_LISTED: usize = 200;

/// The cells the lineage drawing holds at most (whole founder trees, in order).
const TREE_CELLS: usize = 2000;

fn manifest(dir: &Path) -> Result<Value, Error> {
    let path = RunDir::new(dir).manifest();
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Error::Path { path: path.clone(), reason: e.to_string() })?;
    serde_json::from_str(&text).map_err(|e| Error::Path { path, reason: e.to_string() })
}

fn measure_rows(stats: &Stats) -> Vec<Value> {
    HEADLINE
        .iter()
        .filter_map(|&(key, label, unit)| {
            let m = stats.measures.get(key)?;
            Some(json!({ "key": key, "label": label, "unit": unit, "estimate": m.estimate, "lo": m.lo,
                    "hi": m.hi, "n": m.n, "method": m.method }))
        })
        .collect()
}

/// Rows of the lineage drawing: leaves in order, a mother midway between her daughters.
fn branches(trees: &[Tree]) -> (Vec<Branch>, f64) {
    fn place(t: &Tree, k: usize, next: &mut f64, row: &mut [f64]) -> f64 {
        let ds = &t.cells[k].daughters;
        row[k] = if ds.is_empty() {
            *next += 1.0;
            *next - 1.0
        } else {
            ds.iter().map(|&d| place(t, d, next, row)).sum::<f64>() / ds.len() as f64
        };
        row[k]
    }
    let (mut out, mut next, mut cells) = (Vec::new(), 0.0, 0);
    for t in trees.iter().take_while(|t| {
        cells += t.cells.len();
        cells <= TREE_CELLS || cells == t.cells.len()
    }) {
        let mut row = vec![0.0; t.cells.len()];
        for k in (0..t.cells.len()).filter(|&k| t.cells[k].parent.is_none()) {
            place(t, k, &mut next, &mut row);
        }
        for (k, c) in t.cells.iter().enumerate() {
            let colour = match c.dominant {
                Some(Morphogen::G1) => plots::G1,
                Some(Morphogen::G2) => plots::G2,
                None => plots::NONE,
            };
            let daughters = c.daughters.iter().map(|&d| row[d]).collect();
            out.push(Branch { birth_s: c.birth_s, end_s: c.end_s, row: row[k], colour, daughters });
        }
    }
    (out, next)
}

fn charts(trees: &[Tree], st: &Stats) -> Result<Value, Error> {
    let from = st.options.from_generation;
    let cells: Vec<&trees::Cell> = trees.iter().flat_map(|t| &t.cells).collect();
    let cycles: Vec<&&trees::Cell> =
        cells.iter().filter(|c| c.generation >= from && c.fate == Fate::Divided).collect();
    let tau: Vec<f64> = cycles.iter().filter_map(|c| c.cycle_s()).collect();
    let births: Vec<f64> = cycles.iter().map(|c| c.area_birth).collect();
    let sizes: Vec<(f64, f64)> = cycles.iter().map(|c| (c.area_birth, c.area_end)).collect();
    let generations: Vec<Estimate> = st
        .generations
        .iter()
        .filter_map(|g| {
            let r = &g.reliability;
            Some(Estimate {
                x: f64::from(g.generation),
                estimate: r.estimate?,
                lo: r.lo?,
                hi: r.hi?,
            })
        })
        .collect();
    let (tree, rows) = branches(trees);
    let shown = tree.len();
    let cycles_title = format!("Cycle time of {} divided cycles (generation ≥ {from})", tau.len());
    let slope = st.measures.get("size_control.division_on_birth_slope").and_then(|m| m.estimate);
    Ok(json!({
        "reliability": plots::estimates(&generations, (0.0, 1.05), Axes {
            title: "Reliability by generation (Wilson 95%)", x: "generation", y: "divided / ended cycles" })?,
        "cycle_time": plots::histogram(&tau, 20, Axes {
            title: &cycles_title, x: "cycle time τ (s)", y: "cycles (count)" })?,
        "birth_area": plots::histogram(&births, 20, Axes {
            title: "Birth area of the same cycles", x: "birth area S_b (µm²)", y: "cycles (count)" })?,
        "size_control": plots::scatter(&sizes, slope, Axes {
            title: "Size control: division against birth area, fitted slope", x: "birth area S_b (µm²)",
            y: "division area S_d (µm²)" })?,
        "lineage": plots::lineage(&tree, rows, Axes {
            title: "Lineage tree (red: g1-dominated at birth, blue: g2, grey: neither)", x: "time (s)",
            y: "cells (one row each)" })?,
        "lineage_cells": shown,
        "cells": cells.len(),
    }))
}

/// Every failed cycle (the first [`FAILURES_LISTED`] by time): id, generation, ending, mechanism,
/// why, and when; and how many there are.
fn failures(cells: &DataFrame) -> Result<(Vec<Value>, usize), Error> {
    let (ids, generation) = (trees::ints(cells, "cell_id")?, trees::ints(cells, "generation")?);
    let (fate, why) = (trees::strings(cells, "fate")?, trees::strings(cells, "fate_detail")?);
    let (birth, end) = (trees::floats(cells, "birth_time_s")?, trees::floats(cells, "end_time_s")?);
    let mechanism = trees::optional_strings(cells, "mechanism")?;
    let failed = [Fate::Ruptured, Fate::Stalled, Fate::Extinct, Fate::Quarantined].map(Fate::name);
    let mut rows: Vec<usize> = (0..cells.height())
        .filter(|&k| fate[k].as_deref().is_some_and(|f| failed.contains(&f)))
        .collect();
    rows.sort_by(|&a, &b| {
        end[a].unwrap_or(0.0).total_cmp(&end[b].unwrap_or(0.0)).then(ids[a].cmp(&ids[b]))
    });
    let listed = rows
        .iter()
        .take(FAILURES_LISTED)
        .map(|&k| {
            json!({ "cell_id": ids[k], "generation": generation[k], "fate": fate[k],
                    "mechanism": mechanism[k], "why": why[k], "birth_s": birth[k], "end_s": end[k] })
        })
        .collect();
    Ok((listed, rows.len()))
}

/// The first founder's life (the first cell by founder, generation and id) as a base64 GIF, or
/// why there is none.
fn movie(dir: &Path, cells: &DataFrame) -> Value {
    let first = cells.column("cell_id").ok().and_then(|c| c.u64().ok().and_then(|ids| ids.get(0)));
    let Some(id) = first else { return json!({ "missing": "the run has no cell" }) };
    match render::movie(dir, id) {
        Ok(gif) => {
            json!({ "cell": id, "gif": base64::engine::general_purpose::STANDARD.encode(gif) })
        }
        Err(e) => json!({ "cell": id, "missing": e.to_string() }),
    }
}

/// The context of a run's page.
pub fn run(dir: &Path, options: Options) -> Result<Value, Error> {
    let run = RunDir::open(dir)?;
    let cells = stats::read(run.root(), RunDir::CELLS)?;
    let divisions = stats::read(run.root(), RunDir::DIVISIONS)?;
    let trees = trees::build(&cells, &divisions)?;
    let st = stats::of_trees(&trees, divisions.height(), options);
    let cells = cells
        .sort(["founder_id", "generation", "cell_id"], Default::default())
        .map_err(stats::polars_error)?;
    let (failures, failed) = failures(&cells)?;
    Ok(json!({
        "kind": "run",
        "manifest": manifest(dir)?,
        "stats": serde_json::to_value(&st).map_err(|e| Error::Internal { what: "report".into(), source: e.into() })?,
        "headline": measure_rows(&st),
        "charts": charts(&trees, &st)?,
        "failures": failures,
        "failed": failed,
        "movie": movie(dir, &cells),
    }))
}

/// The context of a sweep's page: every point's reliability, and its map over two axes.
pub fn sweep(dir: &Path, options: Options) -> Result<Value, Error> {
    let listing = SweepDir::open(dir)?.listing()?;
    let points = sweep_stats::point_stats(dir, options)?;
    let axes: Vec<String> = listing.sweep.axes.iter().map(|a| a.column.clone()).collect();
    let rows: Vec<Value> = points
        .iter()
        .map(|(point, st)| {
            let (reliability, cycle) =
                (st.measures.get("fates.divided"), st.measures.get("traits.cycle_time_s.mean"));
            json!({ "point": point, "point_json": serde_json::to_string(point).unwrap_or_default(),
                    "values": axes.iter().map(|a| point.get(a).cloned().unwrap_or_default()).collect::<Vec<_>>(),
                    "reliability": reliability, "cycle": cycle, "founders": st.founders })
        })
        .collect();
    let map = match axes.as_slice() {
        [y, x] => {
            let values = |axis: &str| {
                listing
                    .sweep
                    .axes
                    .iter()
                    .find(|a| a.column == axis)
                    .map(|a| a.values.clone())
                    .unwrap_or_default()
            };
            let (columns, lines) = (values(x), values(y));
            let cells: Vec<(usize, usize, f64, String)> = points
                .iter()
                .filter_map(|(p, st)| {
                    let r = st.measures.get("fates.divided")?;
                    let i = columns.iter().position(|v| Some(v) == p.get(x))?;
                    let j = lines.iter().position(|v| Some(v) == p.get(y))?;
                    Some((i, j, r.estimate?, format!("{:.2} (n = {})", r.estimate?, r.n)))
                })
                .collect();
            let title = "Reliability (divided / ended cycles) over the sweep";
            Some(plots::map(&columns, &lines, &cells, Axes { title, x, y })?)
        }
        [x] => {
            let estimates: Vec<Estimate> = points
                .iter()
                .filter_map(|(p, st)| {
                    let r = st.measures.get("fates.divided")?;
                    let at = p.get(x)?.parse().ok()?;
                    Some(Estimate { x: at, estimate: r.estimate?, lo: r.lo?, hi: r.hi? })
                })
                .collect();
            let title = "Reliability over the sweep (Wilson 95%)";
            Some(plots::estimates(
                &estimates,
                (0.0, 1.05),
                Axes { title, x, y: "divided / ended cycles" },
            )?)
        }
        _ => None,
    };
    Ok(json!({ "kind": "sweep", "sweep": listing.sweep, "axes": axes, "points": rows, "map": map,
               "options": options }))
}
