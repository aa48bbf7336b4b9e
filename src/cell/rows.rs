//! The rows a life leaves for the tables of the output contract (docs/outputs.md): its record, its
//! samples and its division.

use std::borrow::Cow;

use serde::{Deserialize, Serialize};

use crate::cell::fate::{Ending, Fate};
use crate::cell::mechanism::{Mechanism, Signs};
use crate::cell::pipeline::Division;
use crate::cell::pipeline::{Counters, Sample};
use crate::physics::observables::dominant;
use crate::physics::species::{PerSpecies, Species};

/// One row of timeseries.parquet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeseriesRow {
    pub cell_id: u64,
    pub sample: Sample,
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
    /// How a failed life ended (ruptured, stalled, extinct and quarantined cells): its fate is
    /// `fate`, and its text the `fate_detail` column.
    pub ending: Option<Ending>,
    /// The cell's own Td of eq. 15, s ([`crate::cell::heredity`]).
    pub doubling_time_s: f64,
    /// What the life's samples and birth say about it ([`Signs`]).
    pub signs: Signs,
    /// Repairs and rare paths taken during the life.
    pub counters: Counters,
}

impl CellRecord {
    /// The `fate_detail` column: why a failed life ended, empty for the others.
    pub fn fate_detail(&self) -> String {
        self.ending.as_ref().map(ToString::to_string).unwrap_or_default()
    }

    /// Why a failed life failed; None for the others.
    pub fn mechanism(&self) -> Option<Mechanism> {
        self.ending.as_ref().map(|e| Mechanism::of(e, &self.signs))
    }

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
