//! The tables of the output contract (docs/outputs.md) as polars frames, built from the rows the
//! lives left ([`crate::cell::rows`]).

use polars::prelude::{Column, DataFrame, NamedFrom, PolarsResult, Series};

use crate::cell::fate::{Ending, Fate};
use crate::cell::mechanism::Mechanism;
use crate::cell::rows::{CellRecord, DivisionRow, TimeseriesRow};

/// A column of `rows` named `name`, one value per row.
fn column<'a, R, T>(rows: &[&'a R], name: &str, get: impl Fn(&'a R) -> T) -> Column
where
    Series: NamedFrom<Vec<T>, [T]>,
{
    Column::new(name.into(), rows.iter().map(|&r| get(r)).collect::<Vec<T>>())
}

/// timeseries.parquet: one row per cell per sampling interval, sorted by cell and time.
pub fn timeseries(rows: &[TimeseriesRow]) -> PolarsResult<DataFrame> {
    let mut rows: Vec<&TimeseriesRow> = rows.iter().collect();
    rows.sort_by(|a, b| {
        a.cell_id.cmp(&b.cell_id).then(a.sample.time_s.total_cmp(&b.sample.time_s))
    });
    let f = |name: &str, get: fn(&TimeseriesRow) -> f64| column(&rows, name, get);
    DataFrame::new(
        rows.len(),
        vec![
            column(&rows, "cell_id", |r| r.cell_id),
            f("time_s", |r| r.sample.time_s),
            f("length_um", |r| r.sample.length_um),
            f("length_target_um", |r| r.sample.length_target_um),
            f("area_um2", |r| r.sample.area_um2),
            f("g1_total", |r| r.sample.totals.g1),
            f("g2_total", |r| r.sample.totals.g2),
            f("g0_total", |r| r.sample.totals.g0),
            f("r1_total", |r| r.sample.totals.r1),
            f("r2_total", |r| r.sample.totals.r2),
            f("polarization", |r| r.sample.polarization),
            f("waist_um", |r| r.sample.waist_um),
            f("pressure_min_pa", |r| r.sample.pressure_min_pa),
            f("pressure_max_pa", |r| r.sample.pressure_max_pa),
        ],
    )
}

/// divisions.parquet: one row per division, sorted by time and parent.
pub fn divisions(rows: &[&DivisionRow]) -> PolarsResult<DataFrame> {
    let mut rows = rows.to_vec();
    rows.sort_by(|a, b| a.time_s.total_cmp(&b.time_s).then(a.parent_id.cmp(&b.parent_id)));
    let f = |name: &str, get: fn(&DivisionRow) -> f64| column(&rows, name, get);
    DataFrame::new(
        rows.len(),
        vec![
            column(&rows, "parent_id", |r| r.parent_id),
            column(&rows, "daughter_a_id", |r| r.daughter_a_id),
            column(&rows, "daughter_b_id", |r| r.daughter_b_id),
            f("time_s", |r| r.time_s),
            column(&rows, "parent_generation", |r| r.parent_generation),
            f("axis_angle_rad", |r| r.axis_angle_rad),
            f("neck_width_um", |r| r.neck_width_um),
            f("area_fraction_a", |r| r.area_fraction_a),
            f("g1_fraction_a", |r| r.g1_fraction_a),
            f("g2_fraction_a", |r| r.g2_fraction_a),
            column(&rows, "dominant_a", |r| r.dominant_a.as_ref()),
            column(&rows, "dominant_b", |r| r.dominant_b.as_ref()),
            f("mass_balance_rel_error", |r| r.mass_balance_rel_error),
        ],
    )
}

/// Where a ruptured contour crossed itself, and the arc fraction between the crossing points.
fn crossing(r: &CellRecord) -> Option<((f64, f64), f64)> {
    match r.ending {
        Some(Ending::SelfIntersection { at_um, arc_fraction, .. }) => Some((at_um, arc_fraction)),
        _ => None,
    }
}

/// cells.parquet: one row per cell that ever existed, sorted by founder, generation and id.
pub fn cells(rows: &[&CellRecord]) -> PolarsResult<DataFrame> {
    let mut rows = rows.to_vec();
    rows.sort_by_key(|r| r.order());
    let f = |name: &str, get: fn(&CellRecord) -> f64| column(&rows, name, get);
    let s = |name: &str, get: fn(&CellRecord) -> &'static str| column(&rows, name, get);
    let o = |name: &str, get: fn(&CellRecord) -> Option<f64>| column(&rows, name, get);
    DataFrame::new(
        rows.len(),
        vec![
            column(&rows, "cell_id", |r| r.cell_id),
            column(&rows, "parent_id", |r| r.parent_id),
            column(&rows, "founder_id", |r| r.founder_id),
            column(&rows, "generation", |r| r.generation),
            f("birth_time_s", |r| r.birth.time_s),
            f("end_time_s", |r| r.end.time_s),
            column(&rows, "cycle_time_s", |r| {
                (r.fate == Fate::Divided).then_some(r.end.time_s - r.birth.time_s)
            }),
            column(&rows, "fate", |r| r.fate.name()),
            column(&rows, "fate_detail", |r| r.fate_detail()),
            s("dominant_at_birth", |r| r.birth.dominant()),
            s("dominant_at_end", |r| r.end.dominant()),
            f("length_birth_um", |r| r.birth.length_um),
            f("length_end_um", |r| r.end.length_um),
            f("area_birth_um2", |r| r.birth.area_um2),
            f("area_end_um2", |r| r.end.area_um2),
            f("g1_birth", |r| r.birth.g1),
            f("g2_birth", |r| r.birth.g2),
            f("g1_end", |r| r.end.g1),
            f("g2_end", |r| r.end.g2),
            f("doubling_time_s", |r| r.doubling_time_s),
            column(&rows, "mechanism", |r| r.mechanism().map(Mechanism::name)),
            o("polarization_max", |r| r.signs.polarization_max),
            o("waist_min_um", |r| r.signs.waist_min_um),
            o("birth_area_fraction", |r| r.signs.birth_area_fraction),
            o("rupture_x_um", |r| crossing(r).map(|c| c.0 .0)),
            o("rupture_y_um", |r| crossing(r).map(|c| c.0 .1)),
            o("rupture_arc_fraction", |r| crossing(r).map(|c| c.1)),
            column(&rows, "lattice_refits", |r| r.counters.lattice_refits),
            column(&rows, "stranded_sites", |r| r.counters.stranded_sites),
        ],
    )
}
