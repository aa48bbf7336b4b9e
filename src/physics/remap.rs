//! Lattice-membrane coupling when the contour moves (docs/model.md §3): re-classification of sites
//! with exact conservation of amounts, and re-fitting of the lattice to a growing contour.
//!
//! A site that becomes exterior hands its contents to its interior neighbours. A site that becomes
//! interior takes an equal share with its interior neighbours: with S the neighbours' sum it gets
//! S/(n+1) and each neighbour keeps n/(n+1) of its own, which conserves the amount and keeps every
//! value non-negative. Eq. 14's dilution −(c/V) dV/dt arises from this bookkeeping alone.

use crate::physics::contour::Contour;
use crate::physics::fields::Fields;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::species::PerSpecies;

/// Neighbours of `i` that pass `keep`: the 4-neighbourhood, else the 8-neighbourhood.
fn neighbours(lattice: &Lattice, i: usize, keep: impl Fn(usize) -> bool) -> Vec<usize> {
    let nx = lattice.nx as isize;
    let (x, y) = ((i % lattice.nx) as isize, (i / lattice.nx) as isize);
    let at = |dx: isize, dy: isize| {
        let (a, b) = (x + dx, y + dy);
        (a >= 0 && b >= 0 && a < nx && (b as usize) < lattice.ny).then(|| (b * nx + a) as usize)
    };
    let pick = |offsets: &[(isize, isize)]| {
        offsets.iter().filter_map(|&(dx, dy)| at(dx, dy)).filter(|&j| keep(j)).collect::<Vec<_>>()
    };
    let four = pick(&[(1, 0), (-1, 0), (0, 1), (0, -1)]);
    if four.is_empty() {
        pick(&[(1, 1), (-1, 1), (1, -1), (-1, -1)])
    } else {
        four
    }
}

/// The interior sites nearest to `i` (by breadth-first search on the lattice), for contents that
/// have no interior neighbour.
pub fn nearest_interior(lattice: &Lattice, masks: &Masks, i: usize) -> Vec<usize> {
    let mut seen = vec![false; lattice.sites()];
    let mut front = vec![i];
    seen[i] = true;
    while !front.is_empty() {
        let found: Vec<usize> =
            front.iter().copied().filter(|&j| masks.inside[j] > 0.0 && j != i).collect();
        if !found.is_empty() {
            return found;
        }
        let mut next = Vec::new();
        for &j in &front {
            for k in neighbours(lattice, j, |_| true) {
                if !seen[k] {
                    seen[k] = true;
                    next.push(k);
                }
            }
        }
        front = next;
    }
    Vec::new()
}

/// Moves the contents of `fields` from the classification `old` to `new` on the same lattice.
/// Returns the number of stranded sites: sites that left the interior with no interior site left
/// to take their contents (their amounts are dropped).
pub fn reclassify(
    lattice: &Lattice,
    old: &Masks,
    new: &Masks,
    fields: &mut Fields,
    bath: &PerSpecies<f64>,
) -> usize {
    let stable = |j: usize| old.inside[j] > 0.0 && new.inside[j] > 0.0;
    let mut stranded = 0;
    for i in 0..lattice.sites() {
        if old.inside[i] > 0.0 && new.inside[i] == 0.0 {
            let mut to = neighbours(lattice, i, stable);
            if to.is_empty() {
                to = nearest_interior(lattice, new, i).into_iter().filter(|&j| stable(j)).collect();
            }
            if to.is_empty() {
                stranded += 1;
            }
            let share = 1.0 / to.len().max(1) as f64;
            for (z, v) in fields.c.iter_mut().enumerate() {
                let amount = v[i];
                for &j in &to {
                    v[j] += amount * share;
                }
                v[i] = bath.to_array()[z];
            }
        }
    }
    for i in 0..lattice.sites() {
        if old.inside[i] == 0.0 && new.inside[i] > 0.0 {
            let from = neighbours(lattice, i, stable);
            let n = from.len() as f64;
            for v in fields.c.iter_mut() {
                let sum: f64 = from.iter().map(|&j| v[j]).sum();
                for &j in &from {
                    v[j] *= n / (n + 1.0);
                }
                v[i] = if from.is_empty() { 0.0 } else { sum / (n + 1.0) };
            }
        }
    }
    stranded
}

/// A larger lattice when the contour has come within half the margin of the edge, else `None`. The
/// new lattice leaves twice the margin, so that it is not re-fitted every step.
pub fn refit(lattice: &Lattice, contour: &Contour, margin: f64) -> Option<Lattice> {
    let (xmin, ymin, xmax, ymax) = contour.bounds();
    let dx = lattice.dx;
    let (x1, y1) = (lattice.x0 + lattice.nx as f64 * dx, lattice.y0 + lattice.ny as f64 * dx);
    let close = 0.5 * margin.max(2.0 * dx);
    let near = xmin - lattice.x0 < close
        || ymin - lattice.y0 < close
        || x1 - xmax < close
        || y1 - ymax < close;
    near.then(|| Lattice::around(contour, dx, 2.0 * margin))
}

/// `fields` copied from lattice `from` to lattice `to` site by site (both aligned to multiples of
/// dx); sites of `to` outside `from` get the bath.
pub fn transfer(from: &Lattice, fields: &Fields, to: &Lattice, bath: &PerSpecies<f64>) -> Fields {
    let b = bath.to_array();
    let c = std::array::from_fn(|z| {
        (0..to.sites()).map(|i| from.local(to.global(i)).map_or(b[z], |j| fields.c[z][j])).collect()
    });
    Fields { c }
}
