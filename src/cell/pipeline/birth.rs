//! Division of a protocell into its two daughters at a neck (docs/model.md §5): the cut, the
//! daughters' lattices, identities, growth laws and streams.

use super::{CellState, Moving, Protocell};
use crate::cell::heredity::daughter_doubling_time;
use crate::physics::contour::Contour;
use crate::physics::division::{cut, split, DaughterLength, Neck, Share};
use crate::physics::membrane::Growth;
use crate::physics::noise::CellRng;
use crate::physics::species::PerSpecies;

/// A division: the cut and the two daughters, ready to be scheduled as independent cells.
#[derive(Debug, Clone)]
pub struct Division {
    pub parent_id: u64,
    pub parent_generation: u32,
    pub time_s: f64,
    pub neck_width_um: f64,
    /// Angle of the line from daughter a's centroid to daughter b's, rad.
    pub axis_angle_rad: f64,
    /// Parent amounts just before the cut, M·µm².
    pub parent_totals: PerSpecies<f64>,
    /// Largest relative difference over species between the parent's amount and the daughters' sum.
    pub mass_balance_rel_error: f64,
    pub daughters: [Protocell; 2],
}

impl Protocell {
    pub(super) fn divide(&mut self, neck: &Neck, mv: &Moving) -> Division {
        let s = &self.state;
        let parts = cut(&s.contour, neck, mv.mechanics.marker_spacing);
        let shares = split(
            &s.lattice,
            &self.masks,
            &s.fields,
            &parts,
            self.physics.margin.max(neck.width_um + s.lattice.dx),
            &self.physics.bath,
        );
        let parent_totals = self.totals();
        let sums: Vec<[f64; 5]> =
            shares.iter().map(|sh| sh.fields.totals(&sh.lattice, &sh.masks).to_array()).collect();
        let error = (0..5)
            .map(|z| {
                let p = parent_totals.to_array()[z];
                ((sums[0][z] + sums[1][z]) - p).abs() / p.abs().max(1e-300)
            })
            .fold(0.0, f64::max);
        let (ca, cb) = (parts[0].centroid(), parts[1].centroid());
        let [a, b] = shares;
        let [pa, pb] = parts;
        let whole = pa.area() + pb.area();
        let daughters =
            [self.daughter(0, a, pa, whole, neck, mv), self.daughter(1, b, pb, whole, neck, mv)];
        Division {
            parent_id: s.identity.id,
            parent_generation: s.identity.generation,
            time_s: s.time_s,
            neck_width_um: neck.width_um,
            axis_angle_rad: (cb.1 - ca.1).atan2(cb.0 - ca.0),
            parent_totals,
            mass_balance_rel_error: error,
            daughters,
        }
    }

    /// Daughter `side` (0 or 1) of this cell, with its lineage id and its own stream; `whole` is
    /// the two daughters' area.
    fn daughter(
        &self,
        side: u64,
        share: Share,
        contour: Contour,
        whole: f64,
        neck: &Neck,
        mv: &Moving,
    ) -> Protocell {
        let s = &self.state;
        let identity = s.identity.daughter(side);
        let length = match mv.daughter_length {
            DaughterLength::Inherited => contour.length() - neck.width_um,
            DaughterLength::Contour => contour.length(),
        };
        let td = daughter_doubling_time(
            s.doubling_time_s,
            mv.doubling_time_mutation_sd,
            self.seed,
            identity.id,
        );
        let growth = Growth::new(s.time_s, length, contour.area(), td, mv.area_growth_factor);
        let state = CellState {
            identity,
            birth_time_s: s.time_s,
            birth_area_fraction: Some(contour.area() / whole),
            doubling_time_s: td,
            time_s: s.time_s,
            steps: s.steps,
            lattice: share.lattice,
            contour,
            fields: share.fields,
            growth,
        };
        Protocell::from_state(
            &self.physics,
            self.seed,
            state,
            share.masks,
            CellRng::new(self.seed, identity.id),
        )
    }
}
