//! The tables of the output contract (INTERFACE.md), built from samples.

use polars::prelude::{Column, DataFrame, PolarsResult};

use crate::pipeline::Sample;

/// One row of timeseries.parquet.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeseriesRow {
    pub cell_id: u64,
    /// Length the growth law (eq. 15) prescribes at this time, µm.
    pub length_target_um: f64,
    pub sample: Sample,
}

/// timeseries.parquet: one row per cell per sampling interval, sorted by cell and time.
pub fn timeseries(rows: &[TimeseriesRow]) -> PolarsResult<DataFrame> {
    let mut rows: Vec<&TimeseriesRow> = rows.iter().collect();
    rows.sort_by(|a, b| {
        a.cell_id
            .cmp(&b.cell_id)
            .then(a.sample.time_s.total_cmp(&b.sample.time_s))
    });
    let f = |name: &str, get: fn(&TimeseriesRow) -> f64| {
        Column::new(
            name.into(),
            rows.iter().map(|r| get(r)).collect::<Vec<f64>>(),
        )
    };
    DataFrame::new(
        rows.len(),
        vec![
            Column::new(
                "cell_id".into(),
                rows.iter().map(|r| r.cell_id).collect::<Vec<u64>>(),
            ),
            f("time_s", |r| r.sample.time_s),
            f("length_um", |r| r.sample.length_um),
            f("length_target_um", |r| r.length_target_um),
            f("area_um2", |r| r.sample.area_um2),
            f("g1_total", |r| r.sample.totals.g1),
            f("g2_total", |r| r.sample.totals.g2),
            f("g0_total", |r| r.sample.totals.g0),
            f("r1_total", |r| r.sample.totals.r1),
            f("r2_total", |r| r.sample.totals.r2),
            f("polarization", |r| r.sample.polarization),
            f("pressure_min_pa", |r| r.sample.pressure_min_pa),
            f("pressure_max_pa", |r| r.sample.pressure_max_pa),
        ],
    )
}
