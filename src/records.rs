//! The tables of the output contract (INTERFACE.md), built from samples.

use std::borrow::Cow;

use polars::prelude::{Column, DataFrame, NamedFrom, PolarsResult, Series};
use serde::{Deserialize, Serialize};

use crate::fate::Fate;
use crate::observables::dominant;
use crate::pipeline::Division;
use crate::pipeline::{Counters, Sample};
use crate::species::{PerSpecies, Species};

/// A column of `rows` named `name`, one value per row.
fn column<'a, R, T>(rows: &[&'a R], name: &str, get: impl Fn(&'a R) -> T) -> Column
where
    Series: NamedFrom<Vec<T>, [T]>,
{
    Column::new(name.into(), rows.iter().map(|&r| get(r)).collect::<Vec<T>>())
}

/// One row of timeseries.parquet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeseriesRow {
    pub cell_id: u64,
    pub sample: Sample,
}

/// timeseries.parquet: one row per cell per sampling interval, sorted by cell and time.
pub fn timeseries(rows: &[TimeseriesRow]) -> PolarsResult<DataFrame> {
    let mut rows: Vec<&TimeseriesRow> = rows.iter().collect();
    rows.sort_by(|a, b| a.cell_id.cmp(&b.cell_id).then(a.sample.time_s.total_cmp(&b.sample.time_s)));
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
            f("pressure_min_pa", |r| r.sample.pressure_min_pa),
            f("pressure_max_pa", |r| r.sample.pressure_max_pa),
        ],
    )
}

/// One row of divisions.parquet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DivisionRow {
    pub parent_id: u64,
    pub daughter_a_id: u64,
    pub daughter_b_id: u64,
    pub time_s: f64,
    pub parent_generation: u32,
    pub axis_angle_rad: f64,
    pub neck_width_um: f64,
    pub area_fraction_a: f64,
    pub g1_fraction_a: f64,
    pub g2_fraction_a: f64,
    pub dominant_a: Cow<'static, str>,
    pub dominant_b: Cow<'static, str>,
    pub mass_balance_rel_error: f64,
}

impl DivisionRow {
    pub fn from_division(d: &Division) -> DivisionRow {
        let [a, b] = &d.daughters;
        let (ta, tb) = (a.totals(), b.totals());
        let (aa, ab) = (a.state().contour.area(), b.state().contour.area());
        let name = |t: PerSpecies<f64>| dominant(t.g1, t.g2).map_or("none", Species::name);
        DivisionRow {
            parent_id: d.parent_id,
            daughter_a_id: a.id(),
            daughter_b_id: b.id(),
            time_s: d.time_s,
            parent_generation: d.parent_generation,
            axis_angle_rad: d.axis_angle_rad,
            neck_width_um: d.neck_width_um,
            area_fraction_a: aa / (aa + ab),
            g1_fraction_a: ta.g1 / (ta.g1 + tb.g1),
            g2_fraction_a: ta.g2 / (ta.g2 + tb.g2),
            dominant_a: Cow::Borrowed(name(ta)),
            dominant_b: Cow::Borrowed(name(tb)),
            mass_balance_rel_error: d.mass_balance_rel_error,
        }
    }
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

/// One row of cells.parquet: a cell's identity, its birth and its end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellRecord {
    pub cell_id: u64,
    pub parent_id: Option<u64>,
    pub founder_id: u64,
    pub generation: u32,
    pub birth: Moment,
    pub end: Moment,
    pub fate: Fate,
    /// Why the life ended (for ruptured, stalled, extinct and quarantined cells), else empty.
    pub fate_detail: String,
    /// Repairs and rare paths taken during the life.
    pub counters: Counters,
}

impl CellRecord {
    /// The order of every cell listing: by founder, then generation (parents before daughters),
    /// then id.
    pub fn order(&self) -> (u64, u32, u64) {
        (self.founder_id, self.generation, self.cell_id)
    }
}

/// Size and morphogen amounts of a cell at one moment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Moment {
    pub time_s: f64,
    pub length_um: f64,
    pub area_um2: f64,
    pub g1: f64,
    pub g2: f64,
}

impl Moment {
    pub fn of(sample: &Sample) -> Moment {
        Moment {
            time_s: sample.time_s,
            length_um: sample.length_um,
            area_um2: sample.area_um2,
            g1: sample.totals.g1,
            g2: sample.totals.g2,
        }
    }

    /// g1, g2 or none.
    pub fn dominant(&self) -> &'static str {
        dominant(self.g1, self.g2).map_or("none", Species::name)
    }
}

/// cells.parquet: one row per cell that ever existed, sorted by founder, generation and id.
pub fn cells(rows: &[&CellRecord]) -> PolarsResult<DataFrame> {
    let mut rows = rows.to_vec();
    rows.sort_by_key(|r| r.order());
    let f = |name: &str, get: fn(&CellRecord) -> f64| column(&rows, name, get);
    let s = |name: &str, get: fn(&CellRecord) -> &'static str| column(&rows, name, get);
    DataFrame::new(
        rows.len(),
        vec![
            column(&rows, "cell_id", |r| r.cell_id),
            column(&rows, "parent_id", |r| r.parent_id),
            column(&rows, "founder_id", |r| r.founder_id),
            column(&rows, "generation", |r| r.generation),
            f("birth_time_s", |r| r.birth.time_s),
            f("end_time_s", |r| r.end.time_s),
            column(&rows, "cycle_time_s", |r| (r.fate == Fate::Divided).then_some(r.end.time_s - r.birth.time_s)),
            column(&rows, "fate", |r| r.fate.name()),
            column(&rows, "fate_detail", |r| r.fate_detail.as_str()),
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
            column(&rows, "lattice_refits", |r| r.counters.lattice_refits),
            column(&rows, "stranded_sites", |r| r.counters.stranded_sites),
        ],
    )
}
