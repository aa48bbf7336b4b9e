//! Concentration fields of one protocell: five species, structure of arrays.

use serde::{Deserialize, Serialize};

use crate::physics::lattice::{Lattice, Masks};
use crate::physics::species::{PerSpecies, Species};

/// Negative concentrations down to this are round-off, M.
pub const NEGATIVE_ROUND_OFF_M: f64 = 1e-12;

/// Concentrations (M) of the five species at every lattice site, one array per species in the
/// order of [`Species::ALL`]. Exterior sites hold the bath concentrations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fields {
    pub c: [Vec<f64>; 5],
}

impl Fields {
    /// Interior sites at `inner`, exterior sites at `outer`.
    pub fn filled(masks: &Masks, inner: &PerSpecies<f64>, outer: &PerSpecies<f64>) -> Fields {
        let c = Species::ALL.map(|s| {
            let (a, b) = (inner.get(s), outer.get(s));
            masks.inside.iter().map(|&m| if m > 0.0 { a } else { b }).collect()
        });
        Fields { c }
    }

    pub fn species(&self, s: Species) -> &[f64] {
        &self.c[s.index()]
    }

    /// Amount of each species inside the membrane, Σ c dx² over interior sites (M·µm²).
    pub fn totals(&self, lattice: &Lattice, masks: &Masks) -> PerSpecies<f64> {
        let a = lattice.dx * lattice.dx;
        PerSpecies::from_array(
            self.c
                .each_ref()
                .map(|v| v.iter().zip(&masks.inside).map(|(c, m)| c * m).sum::<f64>() * a),
        )
    }

    /// The first value that is not finite or is negative beyond round-off (−1e-12 M), as (species
    /// index, site, value).
    pub fn first_unphysical(&self) -> Option<(usize, usize, f64)> {
        let physical = |x: f64| (-NEGATIVE_ROUND_OFF_M..f64::INFINITY).contains(&x);
        self.c.iter().enumerate().find_map(|(z, v)| {
            // A branch-free pass (vectorizes) first; the search only when something failed.
            let all = v.iter().fold(true, |ok, &x| ok & physical(x));
            (!all).then(|| v.iter().position(|&x| !physical(x)).map(|i| (z, i, v[i]))).flatten()
        })
    }
}
