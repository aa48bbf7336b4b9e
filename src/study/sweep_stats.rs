//! `protocell stats` on a sweep directory: reliability per parameter point, merged over replicates
//! with polars. Reliability is the fraction of ended cycles (cells that divided, ruptured, stalled,
//! went extinct or were quarantined) that ended in a division.

use std::collections::BTreeMap;
use std::path::Path;

use polars::prelude::*;

use crate::cell::fate::Fate;
use crate::error::Error;
use crate::output::layout::{RunDir, SweepDir, TaskListing};
use crate::output::manifest::{PriorRun, RunStatus};
use crate::study::stats::interval::wilson;
use crate::study::stats::{from_tables, polars_error, read, Options, Stats};

/// A sweep's point: partition column → value.
pub type Point = BTreeMap<String, String>;

/// The complete tasks of the sweep in `dir`, in sweep order, with their run directories.
fn tasks(dir: &Path) -> Result<Vec<(TaskListing, RunDir)>, Error> {
    let sweep = SweepDir::open(dir)?;
    let out: Vec<(TaskListing, RunDir)> = sweep
        .listing()?
        .tasks
        .into_iter()
        .map(|t| {
            let run = sweep.task(&t);
            (t, run)
        })
        .filter(|(_, run)| run.file(RunDir::CELLS).is_file() && complete(run))
        .collect();
    if out.is_empty() {
        return Err(Error::Path { path: dir.to_owned(), reason: "no complete task yet".into() });
    }
    Ok(out)
}

/// Literal columns naming a point (numbers as f64) and `replicate`.
fn point_columns(lf: LazyFrame, point: &Point, replicate: Option<u32>) -> LazyFrame {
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

/// Table `name` of the given tasks, concatenated, with `replicate` and (optionally) the axis
/// columns.
fn merged(
    tasks: &[&(TaskListing, RunDir)],
    name: &str,
    with_point: bool,
) -> Result<DataFrame, Error> {
    let none = Point::new();
    let frames = tasks
        .iter()
        .map(|(t, run)| {
            let point = if with_point { &t.point } else { &none };
            Ok(point_columns(read(run.root(), name)?.lazy(), point, Some(t.replicate)))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    concat(frames, UnionArgs::default()).and_then(|lf| lf.collect()).map_err(polars_error)
}

/// The cells of every complete task, with one column per axis (numbers as f64) and `replicate`.
pub fn merged_cells(dir: &Path) -> Result<DataFrame, Error> {
    merged(&tasks(dir)?.iter().collect::<Vec<_>>(), RunDir::CELLS, true)
}

/// Every figure of [`crate::study::stats`] per point, the replicates' founder trees pooled, in
/// sweep order.
pub fn point_stats(dir: &Path, options: Options) -> Result<Vec<(Point, Stats)>, Error> {
    let tasks = tasks(dir)?;
    let mut points: Vec<&Point> = Vec::new();
    for (t, _) in &tasks {
        if !points.contains(&&t.point) {
            points.push(&t.point);
        }
    }
    points
        .into_iter()
        .map(|point| {
            let of: Vec<&(TaskListing, RunDir)> =
                tasks.iter().filter(|(t, _)| &t.point == point).collect();
            let (cells, divisions) =
                (merged(&of, RunDir::CELLS, false)?, merged(&of, RunDir::DIVISIONS, false)?);
            Ok((point.clone(), from_tables(&cells, &divisions, options)?))
        })
        .collect()
}

/// [`point_stats`] as a tidy table: the axis columns, then key, estimate, lo, hi, n, method.
pub fn measures(points: &[(Point, Stats)]) -> Result<DataFrame, Error> {
    let mut frames = Vec::new();
    for (point, st) in points {
        let (_, measures) = st.frames().map_err(polars_error)?.swap_remove(0);
        frames.push(point_columns(measures.lazy(), point, None));
    }
    concat(frames, UnionArgs::default()).and_then(|lf| lf.collect()).map_err(polars_error)
}

/// The sweep's tables for `protocell stats`: reliability, survival and measures per point (from
/// [`point_stats`]).
pub fn tables(
    dir: &Path,
    points: &[(Point, Stats)],
    options: Options,
) -> Result<Vec<(&'static str, DataFrame)>, Error> {
    Ok(vec![
        ("reliability.parquet", reliability(dir, options.from_generation)?),
        ("survival.parquet", survival(dir)?),
        ("measures.parquet", measures(points)?),
    ])
}

fn complete(run: &RunDir) -> bool {
    PriorRun::read(run.root()).is_ok_and(|r| r.status == RunStatus::Complete)
}

/// The axis columns of a sweep, in order.
fn axes(dir: &Path) -> Result<Vec<String>, Error> {
    Ok(SweepDir::open(dir)?.listing()?.sweep.axes.into_iter().map(|a| a.column).collect())
}

/// Lineage survival per point and generation: the fraction of founders (over all replicates) with a
/// dividing descendant at that generation.
pub fn survival(dir: &Path) -> Result<DataFrame, Error> {
    let cells = merged_cells(dir)?.lazy();
    let keys: Vec<Expr> = axes(dir)?.iter().map(|a| col(a.as_str())).collect();
    let founders = cells
        .clone()
        .filter(col("parent_id").is_null())
        .group_by(keys.clone())
        .agg([len().alias("founders")]);
    let lineage =
        [keys.clone(), vec![col("replicate"), col("founder_id"), col("generation")]].concat();
    cells
        .filter(fate_is(Fate::Divided))
        .select(lineage)
        .unique(None, UniqueKeepStrategy::First)
        .group_by([keys.clone(), vec![col("generation")]].concat())
        .agg([len().alias("lineages")])
        .join(founders, keys.clone(), keys.clone(), JoinArgs::new(JoinType::Left))
        .with_column(
            (col("lineages").cast(DataType::Float64) / col("founders").cast(DataType::Float64))
                .alias("survival"),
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

/// Reliability per point, sorted by the axes: replicates, cells simulated, divisions (every
/// generation); ended and divided cycles of generation ≥ `from`, reliability = divided / ended with
/// its Wilson 95% interval (`lo`, `hi`), the cycle time of those cycles (mean, sd); the deepest
/// generation that divided (mean over replicates).
pub fn reliability(dir: &Path, from: u32) -> Result<DataFrame, Error> {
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
    // Cycles are counted from generation `from` on, as in the statistics of each point.
    let counted = col("generation").gt_eq(lit(from));
    let ended = fate_in(Fate::ALL.into_iter().filter(|f| f.is_ended())).and(counted.clone());
    let divided = fate_is(Fate::Divided);
    let table = cells
        .lazy()
        .group_by(keys.clone())
        .agg([
            col("replicate").n_unique().cast(DataType::UInt32).alias("replicates"),
            simulated.cast(DataType::UInt32).sum().alias("cells"),
            divided.clone().cast(DataType::UInt32).sum().alias("divisions"),
            ended.cast(DataType::UInt32).sum().alias("ended"),
            divided.and(counted.clone()).cast(DataType::UInt32).sum().alias("divided"),
            col("cycle_time_s").filter(counted.clone()).mean().alias("cycle_mean_s"),
            col("cycle_time_s").filter(counted).std(1).alias("cycle_std_s"),
        ])
        .with_column(
            (col("divided").cast(DataType::Float64) / col("ended").cast(DataType::Float64))
                .alias("reliability"),
        )
        .join(per_replicate, keys.clone(), keys.clone(), JoinArgs::new(JoinType::Left))
        .sort_by_exprs(keys, SortMultipleOptions::default())
        .collect()
        .map_err(polars_error)?;
    with_wilson(table)
}

/// `lo` and `hi`: the Wilson 95% interval of divided / ended, per row.
fn with_wilson(mut table: DataFrame) -> Result<DataFrame, Error> {
    let count = |name: &str| -> Result<Vec<usize>, Error> {
        let c = table.column(name).map_err(polars_error)?.u32().map_err(polars_error)?;
        Ok(c.iter().map(|v| v.unwrap_or(0) as usize).collect())
    };
    let (divided, ended) = (count("divided")?, count("ended")?);
    let bounds: Vec<_> = divided.iter().zip(&ended).map(|(&k, &n)| wilson(k, n)).collect();
    let lo: Vec<Option<f64>> = bounds.iter().map(|w| w.lo).collect();
    let hi: Vec<Option<f64>> = bounds.iter().map(|w| w.hi).collect();
    for (name, values) in [("lo", lo), ("hi", hi)] {
        table.with_column(Column::new(name.into(), values)).map_err(polars_error)?;
    }
    Ok(table)
}
