//! Quantities measured on a cell: amounts, centroids, polarization, dominance.

use crate::physics::contour::norm;
use crate::physics::fields::Fields;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::species::Species;

/// Concentration-weighted centroid of one species over the interior, µm.
pub fn centroid(lattice: &Lattice, masks: &Masks, fields: &Fields, s: Species) -> (f64, f64) {
    let c = fields.species(s);
    let (mut w, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (i, (&v, &m)) in c.iter().zip(&masks.inside).enumerate() {
        let a = v * m;
        let (x, y) = lattice.centre(i);
        w += a;
        sx += a * x;
        sy += a * y;
    }
    if w > 0.0 {
        (sx / w, sy / w)
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// Distance between the g1 and g2 centroids divided by the equivalent radius √(area/π).
pub fn polarization(lattice: &Lattice, masks: &Masks, fields: &Fields, area: f64) -> f64 {
    let (a, b) = (
        centroid(lattice, masks, fields, Species::G1),
        centroid(lattice, masks, fields, Species::G2),
    );
    norm(a.0 - b.0, a.1 - b.1) / (area / std::f64::consts::PI).sqrt()
}

/// The morphogen holding more than 60% of g1 + g2, if any (docs/model.md §5).
pub fn dominant(g1: f64, g2: f64) -> Option<Species> {
    let total = g1 + g2;
    if total <= 0.0 {
        None
    } else if g1 > 0.6 * total {
        Some(Species::G1)
    } else if g2 > 0.6 * total {
        Some(Species::G2)
    } else {
        None
    }
}

/// Number of connected patches (4-neighbour) of interior sites where g1 > g2, plus those where g2 >
/// g1. Two halves give 2; stripes give more.
pub fn domains(lattice: &Lattice, masks: &Masks, fields: &Fields) -> usize {
    let (g1, g2) = (fields.species(Species::G1), fields.species(Species::G2));
    let label = |i: usize| (masks.inside[i] > 0.0).then(|| g1[i] > g2[i]);
    let mut seen = vec![false; lattice.sites()];
    let mut count = 0;
    for start in 0..lattice.sites() {
        let Some(kind) = label(start) else { continue };
        if seen[start] {
            continue;
        }
        count += 1;
        seen[start] = true;
        let mut stack = vec![start];
        while let Some(i) = stack.pop() {
            for j in [i + 1, i - 1, i + lattice.nx, i - lattice.nx] {
                if !seen[j] && label(j) == Some(kind) {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    count
}
