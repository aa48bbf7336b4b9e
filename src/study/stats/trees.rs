//! The lineage tables as founder trees: the unit a cluster bootstrap resamples.

use std::collections::HashMap;

use polars::prelude::*;

use super::polars_error;
use crate::cell::fate::Fate;
use crate::cell::mechanism::Mechanism;
use crate::error::Error;

/// Dominant morphogen at birth.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Morphogen {
    G1,
    G2,
}

/// One cell of a tree; `parent` and `daughters` index the same tree.
#[derive(Debug, Clone)]
pub struct Cell {
    pub generation: u32,
    pub parent: Option<usize>,
    pub daughters: Vec<usize>,
    pub fate: Fate,
    pub birth_s: f64,
    pub end_s: f64,
    pub area_birth: f64,
    pub area_end: f64,
    pub dominant: Option<Morphogen>,
    /// The larger of g1 and g2 over g1 + g2 at birth.
    pub dominance_birth: f64,
    /// Why the cycle failed, for a failed one (tables without the column: None).
    pub mechanism: Option<Mechanism>,
    /// For a divided cell: the smaller daughter's share of the area at the cut.
    pub smaller_fraction: Option<f64>,
    /// For a divided cell: whether its daughters are each dominated by a morphogen, and by
    /// different ones.
    pub segregated: Option<bool>,
}

impl Cell {
    /// τ, for a divided cell.
    pub fn cycle_s(&self) -> Option<f64> {
        (self.fate == Fate::Divided).then_some(self.end_s - self.birth_s)
    }
}

/// All cells descended from one founder (in one replicate).
#[derive(Debug, Clone, Default)]
pub struct Tree {
    pub cells: Vec<Cell>,
}

fn column<'a>(df: &'a DataFrame, name: &str) -> Result<&'a Column, Error> {
    df.column(name).map_err(polars_error)
}

pub(crate) fn floats(df: &DataFrame, name: &str) -> Result<Vec<Option<f64>>, Error> {
    let c = column(df, name)?.cast(&DataType::Float64).map_err(polars_error)?;
    Ok(c.f64().map_err(polars_error)?.iter().collect())
}

pub(crate) fn ints(df: &DataFrame, name: &str) -> Result<Vec<Option<u64>>, Error> {
    let c = column(df, name)?.cast(&DataType::UInt64).map_err(polars_error)?;
    Ok(c.u64().map_err(polars_error)?.iter().collect())
}

pub(crate) fn strings(df: &DataFrame, name: &str) -> Result<Vec<Option<String>>, Error> {
    let c = column(df, name)?.cast(&DataType::String).map_err(polars_error)?;
    Ok(c.str().map_err(polars_error)?.iter().map(|s| s.map(str::to_owned)).collect())
}

/// A string column that tables of earlier versions may lack (then all null).
pub(crate) fn optional_strings(df: &DataFrame, name: &str) -> Result<Vec<Option<String>>, Error> {
    match df.column(name) {
        Ok(_) => strings(df, name),
        Err(_) => Ok(vec![None; df.height()]),
    }
}

/// A number column the lineage figures can do without (then all null: the figures that need it
/// have no estimate).
fn optional_floats(df: &DataFrame, name: &str) -> Result<Vec<Option<f64>>, Error> {
    match df.column(name) {
        Ok(_) => floats(df, name),
        Err(_) => Ok(vec![None; df.height()]),
    }
}

fn morphogen(name: Option<&str>) -> Option<Morphogen> {
    match name {
        Some("g1") => Some(Morphogen::G1),
        Some("g2") => Some(Morphogen::G2),
        _ => None,
    }
}

/// max(g1, g2) / (g1 + g2); NaN without either.
fn dominance(g1: Option<f64>, g2: Option<f64>) -> f64 {
    let (a, b) = (g1.unwrap_or(f64::NAN), g2.unwrap_or(f64::NAN));
    a.max(b) / (a + b)
}

fn bad(reason: String) -> Error {
    Error::Internal { what: "statistics: inconsistent tables".into(), source: reason.into() }
}

/// Builds the founder trees from `cells` and `divisions` tables (the columns of `cells.parquet` and
/// `divisions.parquet`; a `replicate` column, when present, separates runs). Trees come in order of
/// (replicate, founder id), cells within a tree in order of (generation, id), parents first.
pub fn build(cells: &DataFrame, divisions: &DataFrame) -> Result<Vec<Tree>, Error> {
    let n = cells.height();
    let replicate = if cells.column("replicate").is_ok() {
        ints(cells, "replicate")?
    } else {
        vec![Some(0); n]
    };
    let (ids, parents, founders) =
        (ints(cells, "cell_id")?, ints(cells, "parent_id")?, ints(cells, "founder_id")?);
    let generation = ints(cells, "generation")?;
    let (birth, end) = (floats(cells, "birth_time_s")?, floats(cells, "end_time_s")?);
    let (area_birth, area_end) = (floats(cells, "area_birth_um2")?, floats(cells, "area_end_um2")?);
    let (fate, dominant) = (strings(cells, "fate")?, strings(cells, "dominant_at_birth")?);
    let (g1, g2) = (optional_floats(cells, "g1_birth")?, optional_floats(cells, "g2_birth")?);
    let mechanism = optional_strings(cells, "mechanism")?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&r| (replicate[r], founders[r], generation[r], ids[r]));

    let mut trees: Vec<Tree> = Vec::new();
    let mut key = None;
    let mut index: HashMap<(Option<u64>, u64), (usize, usize)> = HashMap::new();
    for &r in &order {
        let id = ids[r].ok_or_else(|| bad("a cell without cell_id".into()))?;
        if key != Some((replicate[r], founders[r])) {
            key = Some((replicate[r], founders[r]));
            trees.push(Tree::default());
        }
        let cell_fate = fate[r]
            .as_deref()
            .and_then(Fate::parse)
            .ok_or_else(|| bad(format!("cell {id}: unknown fate {:?}", fate[r])))?;
        let t = trees.len() - 1;
        let parent = match parents[r] {
            None => None,
            Some(p) => Some(
                index
                    .get(&(replicate[r], p))
                    .filter(|(pt, _)| *pt == t)
                    .ok_or_else(|| {
                        bad(format!(
                            "cell {id}: parent {p} is not an earlier cell of its founder's tree"
                        ))
                    })?
                    .1,
            ),
        };
        let tree = &mut trees[t];
        let local = tree.cells.len();
        if let Some(p) = parent {
            tree.cells[p].daughters.push(local);
        }
        tree.cells.push(Cell {
            generation: generation[r].unwrap_or(0) as u32,
            parent,
            daughters: Vec::new(),
            fate: cell_fate,
            birth_s: birth[r].unwrap_or(f64::NAN),
            end_s: end[r].unwrap_or(f64::NAN),
            area_birth: area_birth[r].unwrap_or(f64::NAN),
            area_end: area_end[r].unwrap_or(f64::NAN),
            dominant: morphogen(dominant[r].as_deref()),
            dominance_birth: dominance(g1[r], g2[r]),
            mechanism: match mechanism[r].as_deref() {
                None => None,
                Some(m) => Some(
                    Mechanism::parse(m)
                        .ok_or_else(|| bad(format!("cell {id}: unknown mechanism {m:?}")))?,
                ),
            },
            smaller_fraction: None,
            segregated: None,
        });
        index.insert((replicate[r], id), (t, local));
    }

    let m = divisions.height();
    let d_replicate = if divisions.column("replicate").is_ok() {
        ints(divisions, "replicate")?
    } else {
        vec![Some(0); m]
    };
    let (d_parent, fraction) =
        (ints(divisions, "parent_id")?, floats(divisions, "area_fraction_a")?);
    let (dom_a, dom_b) = (strings(divisions, "dominant_a")?, strings(divisions, "dominant_b")?);
    for r in 0..m {
        let p = d_parent[r].ok_or_else(|| bad("a division without parent_id".into()))?;
        let &(t, c) = index
            .get(&(d_replicate[r], p))
            .ok_or_else(|| bad(format!("division of unknown cell {p}")))?;
        let cell = &mut trees[t].cells[c];
        cell.smaller_fraction = fraction[r].map(|f| f.min(1.0 - f));
        let (a, b) = (morphogen(dom_a[r].as_deref()), morphogen(dom_b[r].as_deref()));
        cell.segregated = Some(a.is_some() && b.is_some() && a != b);
    }
    Ok(trees)
}
