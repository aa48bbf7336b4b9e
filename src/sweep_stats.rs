//! `protocell stats` on a sweep directory: reliability per parameter point, merged over replicates
//! with polars. Reliability is the fraction of ended cycles (cells that divided, ruptured, stalled,
//! went extinct or were quarantined) that ended in a division.

use std::path::Path;

use polars::prelude::*;

use crate::error::Error;
use crate::output::manifest::Recorded;
use crate::stats::{polars_error, read};

/// Whether `dir` holds a sweep (its `sweep.json`).
pub fn is_sweep(dir: &Path) -> bool {
    dir.join("sweep.json").is_file()
}

/// The cells of every complete task, with one column per axis (numbers as f64) and `replicate`.
pub fn merged_cells(dir: &Path) -> Result<DataFrame, Error> {
    let path = dir.join("sweep.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::Path { path: path.clone(), reason: e.to_string() })?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::Path { path: path.clone(), reason: e.to_string() })?;
    let tasks = v["tasks"].as_array().ok_or_else(|| Error::Path { path: path.clone(), reason: "no tasks".into() })?;
    let mut frames = Vec::new();
    for t in tasks {
        let task_dir = dir.join(t["dir"].as_str().unwrap_or_default());
        if !task_dir.join("cells.parquet").is_file() || !complete(&task_dir) {
            continue;
        }
        let mut lf = read(&task_dir, "cells.parquet")?.lazy();
        for (k, value) in t["point"].as_object().into_iter().flatten() {
            let s = value.as_str().unwrap_or_default();
            lf = lf.with_column(match s.parse::<f64>() {
                Ok(x) => lit(x).alias(k.as_str()),
                Err(_) => lit(s).alias(k.as_str()),
            });
        }
        let r = t["replicate"].as_u64().unwrap_or(0) as u32;
        frames.push(lf.with_column(lit(r).alias("replicate")));
    }
    if frames.is_empty() {
        return Err(Error::Path { path: dir.to_owned(), reason: "no complete task yet".into() });
    }
    concat(frames, UnionArgs::default()).and_then(|lf| lf.collect()).map_err(polars_error)
}

fn complete(dir: &Path) -> bool {
    Recorded::read(dir).is_ok_and(|r| r.status == "complete")
}

/// The axis columns of a sweep, in order.
fn axes(dir: &Path) -> Result<Vec<String>, Error> {
    let text = std::fs::read_to_string(dir.join("sweep.json")).map_err(|e| Error::Numerical(e.to_string()))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Numerical(e.to_string()))?;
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
        .filter(col("fate").eq(lit("divided")))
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

/// Reliability per point: replicates, cells simulated, ended cycles, divisions, reliability, cycle
/// time (mean, sd), the deepest generation that divided (mean over replicates), sorted by the axes.
pub fn reliability(dir: &Path) -> Result<DataFrame, Error> {
    let cells = merged_cells(dir)?;
    let keys: Vec<Expr> = axes(dir)?.iter().map(|a| col(a.as_str())).collect();
    let simulated = col("fate").neq(lit("unfollowed")).and(col("fate").neq(lit("sampled_out")));
    let per_replicate = cells
        .clone()
        .lazy()
        .filter(simulated.clone().and(col("fate").eq(lit("divided"))))
        .group_by([keys.clone(), vec![col("replicate")]].concat())
        .agg([col("generation").max().cast(DataType::Float64).alias("deepest")])
        .group_by(keys.clone())
        .agg([col("deepest").mean().alias("deepest_divided_generation")]);
    let ended = simulated.clone().and(col("fate").neq(lit("alive")));
    let divided = col("fate").eq(lit("divided"));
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
