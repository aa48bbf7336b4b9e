//! `protocell stats` on a sweep directory: reliability per parameter point, merged over replicates
//! with polars. Reliability is the fraction of ended cycles (cells that divided, ruptured, stalled,
//! went extinct or were quarantined) that ended in a division.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::cell::fate::Fate;
use crate::error::Error;
use crate::output::manifest::{PriorRun, RunStatus};
use crate::study::stats::{from_tables, polars_error, read, Options};

/// Whether `dir` holds a sweep (its `sweep.json`).
pub fn is_sweep(dir: &Path) -> bool {
    dir.join("sweep.json").is_file()
}

/// A complete task of the sweep: its point (axis key → value), replicate and directory.
struct Task {
    point: Vec<(String, String)>,
    replicate: u32,
    dir: PathBuf,
}

/// The complete tasks of the sweep in `dir`, in sweep order.
fn tasks(dir: &Path) -> Result<Vec<Task>, Error> {
    let path = dir.join("sweep.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::Path { path: path.clone(), reason: e.to_string() })?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::Path { path: path.clone(), reason: e.to_string() })?;
    let tasks = v["tasks"].as_array().ok_or_else(|| Error::Path { path: path.clone(), reason: "no tasks".into() })?;
    let out: Vec<Task> = tasks
        .iter()
        .map(|t| Task {
            point: t["point"]
                .as_object()
                .into_iter()
                .flatten()
                .map(|(k, value)| (k.clone(), value.as_str().unwrap_or_default().to_owned()))
                .collect(),
            replicate: t["replicate"].as_u64().unwrap_or(0) as u32,
            dir: dir.join(t["dir"].as_str().unwrap_or_default()),
        })
        .filter(|t| t.dir.join("cells.parquet").is_file() && complete(&t.dir))
        .collect();
    if out.is_empty() {
        return Err(Error::Path { path: dir.to_owned(), reason: "no complete task yet".into() });
    }
    Ok(out)
}

/// Literal columns naming a point (numbers as f64) and `replicate`.
fn point_columns(lf: LazyFrame, point: &[(String, String)], replicate: Option<u32>) -> LazyFrame {
    let mut lf = lf;
    for (k, s) in point {
        lf = lf.with_column(match s.parse::<f64>() {
            Ok(x) => lit(x).alias(k.as_str()),
            Err(_) => lit(s.as_str()).alias(k.as_str()),
        });
    }
    match replicate {
        Some(r) => lf.with_column(lit(r).alias("replicate")),
        None => lf,
    }
}

/// Table `name` of the given tasks, concatenated, with `replicate` and (optionally) the axis columns.
fn merged(tasks: &[&Task], name: &str, with_point: bool) -> Result<DataFrame, Error> {
    let frames = tasks
        .iter()
        .map(|t| {
            let point: &[(String, String)] = if with_point { &t.point } else { &[] };
            Ok(point_columns(read(&t.dir, name)?.lazy(), point, Some(t.replicate)))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    concat(frames, UnionArgs::default()).and_then(|lf| lf.collect()).map_err(polars_error)
}

/// The cells of every complete task, with one column per axis (numbers as f64) and `replicate`.
pub fn merged_cells(dir: &Path) -> Result<DataFrame, Error> {
    merged(&tasks(dir)?.iter().collect::<Vec<_>>(), "cells.parquet", true)
}

/// Every figure of [`crate::study::stats`] per point (replicates' founder trees pooled), as a tidy table:
/// the axis columns, then key, estimate, lo, hi, n, method.
pub fn measures(dir: &Path, options: Options) -> Result<DataFrame, Error> {
    let tasks = tasks(dir)?;
    let mut points: Vec<&Vec<(String, String)>> = Vec::new();
    for t in &tasks {
        if !points.contains(&&t.point) {
            points.push(&t.point);
        }
    }
    let mut frames = Vec::new();
    for point in points {
        let of: Vec<&Task> = tasks.iter().filter(|t| &t.point == point).collect();
        let st =
            from_tables(&merged(&of, "cells.parquet", false)?, &merged(&of, "divisions.parquet", false)?, options)?;
        let (_, measures) = st.frames().map_err(polars_error)?.swap_remove(0);
        frames.push(point_columns(measures.lazy(), point, None));
    }
    concat(frames, UnionArgs::default()).and_then(|lf| lf.collect()).map_err(polars_error)
}

/// The sweep's tables for `protocell stats`: reliability, survival and measures per point.
pub fn tables(dir: &Path, options: Options) -> Result<Vec<(&'static str, DataFrame)>, Error> {
    Ok(vec![
        ("reliability.parquet", reliability(dir)?),
        ("survival.parquet", survival(dir)?),
        ("measures.parquet", measures(dir, options)?),
    ])
}

fn complete(dir: &Path) -> bool {
    PriorRun::read(dir).is_ok_and(|r| r.status == RunStatus::Complete)
}

/// The axis columns of a sweep, in order.
fn axes(dir: &Path) -> Result<Vec<String>, Error> {
    let path = dir.join("sweep.json");
    let unreadable =
        |e: &dyn std::fmt::Display| Error::Path { path: path.clone(), reason: format!("cannot read: {e}") };
    let text = std::fs::read_to_string(&path).map_err(|e| unreadable(&e))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| unreadable(&e))?;
    Ok(v["sweep"]["axes"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|a| a["column"].as_str().map(str::to_owned))
        .collect())
}

/// Lineage survival per point and generation: the fraction of founders (over all replicates) with a
/// dividing descendant at that generation.
pub fn survival(dir: &Path) -> Result<DataFrame, Error> {
    let cells = merged_cells(dir)?.lazy();
    let keys: Vec<Expr> = axes(dir)?.iter().map(|a| col(a.as_str())).collect();
    let founders =
        cells.clone().filter(col("parent_id").is_null()).group_by(keys.clone()).agg([len().alias("founders")]);
    let lineage = [keys.clone(), vec![col("replicate"), col("founder_id"), col("generation")]].concat();
    cells
        .filter(fate_is(Fate::Divided))
        .select(lineage)
        .unique(None, UniqueKeepStrategy::First)
        .group_by([keys.clone(), vec![col("generation")]].concat())
        .agg([len().alias("lineages")])
        .join(founders, keys.clone(), keys.clone(), JoinArgs::new(JoinType::Left))
        .with_column(
            (col("lineages").cast(DataType::Float64) / col("founders").cast(DataType::Float64)).alias("survival"),
        )
        .sort_by_exprs([keys, vec![col("generation")]].concat(), SortMultipleOptions::default())
        .collect()
        .map_err(polars_error)
}

/// Rows whose `fate` is `f`.
fn fate_is(f: Fate) -> Expr {
    col("fate").eq(lit(f.name()))
}

/// Rows whose `fate` is one of `fates`.
fn fate_in(fates: impl Iterator<Item = Fate>) -> Expr {
    fates.map(fate_is).reduce(Expr::or).unwrap_or(lit(false))
}

/// Reliability per point: replicates, cells simulated, ended cycles, divisions, reliability, cycle
/// time (mean, sd), the deepest generation that divided (mean over replicates), sorted by the axes.
pub fn reliability(dir: &Path) -> Result<DataFrame, Error> {
    let cells = merged_cells(dir)?;
    let keys: Vec<Expr> = axes(dir)?.iter().map(|a| col(a.as_str())).collect();
    let simulated = fate_in(Fate::SIMULATED.into_iter());
    let per_replicate = cells
        .clone()
        .lazy()
        .filter(fate_is(Fate::Divided))
        .group_by([keys.clone(), vec![col("replicate")]].concat())
        .agg([col("generation").max().cast(DataType::Float64).alias("deepest")])
        .group_by(keys.clone())
        .agg([col("deepest").mean().alias("deepest_divided_generation")]);
    let ended = fate_in(Fate::ALL.into_iter().filter(|f| f.is_ended()));
    let divided = fate_is(Fate::Divided);
    cells
        .lazy()
        .group_by(keys.clone())
        .agg([
            col("replicate").n_unique().cast(DataType::UInt32).alias("replicates"),
            simulated.cast(DataType::UInt32).sum().alias("cells"),
            ended.clone().cast(DataType::UInt32).sum().alias("ended"),
            divided.clone().cast(DataType::UInt32).sum().alias("divided"),
            col("cycle_time_s").mean().alias("cycle_mean_s"),
            col("cycle_time_s").std(1).alias("cycle_std_s"),
        ])
        .with_column(
            (col("divided").cast(DataType::Float64) / col("ended").cast(DataType::Float64)).alias("reliability"),
        )
        .join(per_replicate, keys.clone(), keys.clone(), JoinArgs::new(JoinType::Left))
        .sort_by_exprs(keys, SortMultipleOptions::default())
        .collect()
        .map_err(polars_error)
}
