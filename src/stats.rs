//! `protocell stats`: lineage statistics from a run's Parquet files, computed with polars.
//!
//! Per generation: cells simulated, the fraction that divided, fates, cycle time (mean, standard
//! deviation), and the balance of daughter sizes (smaller over larger area). Over the run: how often
//! the two daughters of a division are dominated by different morphogens, how often a daughter's
//! dominant morphogen differs from its parent's, the mother-daughter cycle-time correlation, and
//! lineage survival (the fraction of founders with a dividing descendant at each generation).

use std::path::Path;

use polars::prelude::*;
use serde::Serialize;

use crate::error::Error;

/// Fates of simulated cells, in table order (`unfollowed` and `sampled_out` cells are recorded only).
pub const FATES: [&str; 6] = ["divided", "ruptured", "stalled", "extinct", "quarantined", "alive"];

/// One generation's row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GenerationStats {
    pub generation: u32,
    pub cells: u32,
    pub divided_fraction: f64,
    /// Counts per fate, in the order of [`FATES`].
    pub fates: Vec<u32>,
    pub cycle_mean_s: Option<f64>,
    pub cycle_std_s: Option<f64>,
    /// Mean over divisions of this generation of smaller / larger daughter area.
    pub size_balance: Option<f64>,
    /// Fraction of founders with a descendant of this generation that divided.
    pub lineage_survival: f64,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stats {
    pub founders: u32,
    pub divisions: u32,
    pub generations: Vec<GenerationStats>,
    /// Fraction of divisions whose daughters are dominated by different morphogens.
    pub segregated_fraction: Option<f64>,
    /// Fraction of daughters whose dominant morphogen at birth differs from their parent's at birth.
    pub alternation_fraction: Option<f64>,
    /// Pearson correlation of mother and daughter cycle times (pairs where both divided).
    pub mother_daughter_cycle_correlation: Option<f64>,
    pub mother_daughter_pairs: u32,
}

pub(crate) fn read(dir: &Path, name: &str) -> Result<DataFrame, Error> {
    let path = dir.join(name);
    let file = std::fs::File::open(&path).map_err(|e| Error::Path { path: path.clone(), reason: e.to_string() })?;
    ParquetReader::new(file)
        .finish()
        .map_err(|e| Error::Path { path, reason: format!("not a readable Parquet file: {e}") })
}

pub(crate) fn polars_error(e: PolarsError) -> Error {
    Error::Numerical(format!("statistics: {e}"))
}

fn f64_at(df: &DataFrame, column: &str, row: usize) -> Result<Option<f64>, Error> {
    Ok(df
        .column(column)
        .map_err(polars_error)?
        .cast(&DataType::Float64)
        .map_err(polars_error)?
        .f64()
        .map_err(polars_error)?
        .get(row))
}

/// Computes the statistics of the run in `dir`.
pub fn compute(dir: &Path) -> Result<Stats, Error> {
    let cells = read(dir, "cells.parquet")?;
    let divisions = read(dir, "divisions.parquet")?;
    let recorded_only = col("fate").eq(lit("unfollowed")).or(col("fate").eq(lit("sampled_out")));
    let simulated = cells.clone().lazy().filter(recorded_only.clone().not());
    let mut fate_counts: Vec<Expr> =
        FATES.iter().map(|f| col("fate").eq(lit(*f)).sum().cast(DataType::UInt32).alias(*f)).collect();
    fate_counts.extend([
        len().cast(DataType::UInt32).alias("cells"),
        col("fate").eq(lit("divided")).mean().alias("divided_fraction"),
        col("cycle_time_s").mean().alias("cycle_mean_s"),
        col("cycle_time_s").std(1).alias("cycle_std_s"),
    ]);
    let per_gen =
        simulated.clone().group_by([col("generation")]).agg(fate_counts).sort(["generation"], Default::default());
    let balance = divisions
        .clone()
        .lazy()
        .with_column({
            let (a, b) = (col("area_fraction_a"), lit(1.0) - col("area_fraction_a"));
            when(a.clone().lt(b.clone())).then(a.clone() / b.clone()).otherwise(b / a).alias("balance")
        })
        .group_by([col("parent_generation").alias("generation")])
        .agg([col("balance").mean().alias("size_balance")]);
    let founders =
        cells.clone().lazy().filter(col("parent_id").is_null()).collect().map_err(polars_error)?.height() as u32;
    let survival = cells
        .clone()
        .lazy()
        .filter(col("fate").eq(lit("divided")))
        .group_by([col("generation")])
        .agg([col("founder_id").n_unique().alias("surviving")]);
    let table = per_gen
        .join(balance, [col("generation")], [col("generation")], JoinArgs::new(JoinType::Left))
        .join(survival, [col("generation")], [col("generation")], JoinArgs::new(JoinType::Left))
        .sort(["generation"], Default::default())
        .collect()
        .map_err(polars_error)?;

    let mut generations = Vec::new();
    for row in 0..table.height() {
        let u = |c: &str| -> Result<u32, Error> { Ok(f64_at(&table, c, row)?.unwrap_or(0.0) as u32) };
        generations.push(GenerationStats {
            generation: u("generation")?,
            cells: u("cells")?,
            divided_fraction: f64_at(&table, "divided_fraction", row)?.unwrap_or(0.0),
            fates: FATES.iter().map(|f| u(f)).collect::<Result<_, _>>()?,
            cycle_mean_s: f64_at(&table, "cycle_mean_s", row)?,
            cycle_std_s: f64_at(&table, "cycle_std_s", row)?,
            size_balance: f64_at(&table, "size_balance", row)?,
            lineage_survival: f64_at(&table, "surviving", row)?.unwrap_or(0.0) / f64::from(founders.max(1)),
        });
    }

    let segregated = divisions
        .clone()
        .lazy()
        .select([(col("dominant_a")
            .neq(col("dominant_b"))
            .and(col("dominant_a").neq(lit("none")))
            .and(col("dominant_b").neq(lit("none"))))
        .mean()
        .alias("s")])
        .collect()
        .map_err(polars_error)?;
    let parents = cells.clone().lazy().select([
        col("cell_id").alias("parent_id"),
        col("dominant_at_birth").alias("parent_dominant"),
        col("cycle_time_s").alias("parent_cycle_s"),
    ]);
    let pairs = cells.lazy().filter(col("parent_id").is_not_null().and(recorded_only.not())).join(
        parents,
        [col("parent_id")],
        [col("parent_id")],
        JoinArgs::new(JoinType::Inner),
    );
    let alternation = pairs
        .clone()
        .select([col("dominant_at_birth").neq(col("parent_dominant")).mean().alias("a")])
        .collect()
        .map_err(polars_error)?;
    let cycles = pairs
        .filter(col("cycle_time_s").is_not_null().and(col("parent_cycle_s").is_not_null()))
        .select([col("parent_cycle_s"), col("cycle_time_s")])
        .collect()
        .map_err(polars_error)?;
    let column = |name: &str| -> Result<Vec<f64>, Error> {
        Ok(cycles.column(name).map_err(polars_error)?.f64().map_err(polars_error)?.into_no_null_iter().collect())
    };
    let (mothers, daughters) = (column("parent_cycle_s")?, column("cycle_time_s")?);
    let n_pairs = mothers.len() as u32;
    Ok(Stats {
        founders,
        divisions: divisions.height() as u32,
        generations,
        segregated_fraction: f64_at(&segregated, "s", 0)?,
        alternation_fraction: f64_at(&alternation, "a", 0)?,
        mother_daughter_cycle_correlation: pearson(&mothers, &daughters),
        mother_daughter_pairs: n_pairs,
    })
}

impl Stats {
    /// The per-generation table as a DataFrame (for `--parquet`).
    pub fn generation_frame(&self) -> PolarsResult<DataFrame> {
        let g = &self.generations;
        let mut columns = vec![
            Column::new("generation".into(), g.iter().map(|r| r.generation).collect::<Vec<u32>>()),
            Column::new("cells".into(), g.iter().map(|r| r.cells).collect::<Vec<u32>>()),
            Column::new("divided_fraction".into(), g.iter().map(|r| r.divided_fraction).collect::<Vec<f64>>()),
        ];
        for (k, f) in FATES.iter().enumerate() {
            columns.push(Column::new((*f).into(), g.iter().map(|r| r.fates[k]).collect::<Vec<u32>>()));
        }
        columns.extend([
            Column::new("cycle_mean_s".into(), g.iter().map(|r| r.cycle_mean_s).collect::<Vec<Option<f64>>>()),
            Column::new("cycle_std_s".into(), g.iter().map(|r| r.cycle_std_s).collect::<Vec<Option<f64>>>()),
            Column::new("size_balance".into(), g.iter().map(|r| r.size_balance).collect::<Vec<Option<f64>>>()),
            Column::new("lineage_survival".into(), g.iter().map(|r| r.lineage_survival).collect::<Vec<f64>>()),
        ]);
        DataFrame::new(g.len(), columns)
    }
}

/// Pearson correlation; `None` for fewer than three pairs or no spread.
fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    if x.len() < 3 {
        return None;
    }
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    let r = sxy / (sxx * syy).sqrt();
    r.is_finite().then_some(r)
}
