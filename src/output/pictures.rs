//! Pictures of a cell for a person to look at: g1 (red), g2 (blue), g0 (green) and a composite
//! (g1 red over g2 blue), each spanning its own interior range, with the membrane contour in white.

use serde::{Deserialize, Serialize};

use crate::output::image::{composite, tint_ramp, Canvas};

const RED: [u8; 3] = [230, 40, 30];
const BLUE: [u8; 3] = [40, 90, 240];
const GREEN: [u8; 3] = [40, 200, 70];
const EXTERIOR: [u8; 3] = [28, 28, 32];
const GAP: usize = 6;

/// What a picture of a cell shows: its lattice, interior, morphogen and waste fields and contour,
/// copied out of the cell so that it is drawn away from the simulation threads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Portrait {
    pub nx: usize,
    pub ny: usize,
    /// Lower-left corner of the lattice, µm.
    pub origin: (f64, f64),
    /// Lattice spacing, µm.
    pub dx: f64,
    /// Whether each site is inside the membrane.
    pub inside: Vec<bool>,
    /// Concentrations of g1, g2 and g0 at each site, M.
    pub g1: Vec<f64>,
    pub g2: Vec<f64>,
    pub g0: Vec<f64>,
    /// The contour's points, µm.
    pub contour: Vec<(f64, f64)>,
}

/// Four panels side by side: g1, g2, g0, composite.
pub fn fields_picture(cell: &Portrait) -> Canvas {
    let (nx, ny) = (cell.nx, cell.ny);
    let scale = (256 / nx.max(ny)).max(3);
    let (pw, ph) = (nx * scale, ny * scale);
    let mut canvas = Canvas::new(4 * pw + 3 * GAP, ph, [255, 255, 255]);
    let inside = |i: usize| cell.inside[i];
    // Each panel spans the interior's [min, max] of its species.
    let range = |f: &[f64]| {
        let (lo, hi) = f
            .iter()
            .zip(&cell.inside)
            .filter(|(_, &m)| m)
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), (&c, _)| (lo.min(c), hi.max(c)));
        (lo, (hi - lo).max(1e-300))
    };
    for (k, (f, tint)) in
        [(&cell.g1, RED), (&cell.g2, BLUE), (&cell.g0, GREEN)].into_iter().enumerate()
    {
        let (lo, span) = range(f);
        canvas.blit(k * (pw + GAP), 0, scale, nx, ny, |i| {
            Some(if inside(i) { tint_ramp(tint, (f[i] - lo) / span) } else { EXTERIOR })
        });
    }
    let ((l1, s1), (l2, s2)) = (range(&cell.g1), range(&cell.g2));
    canvas.blit(3 * (pw + GAP), 0, scale, nx, ny, |i| {
        if !inside(i) {
            return Some(EXTERIOR);
        }
        let (a, b) = ((cell.g1[i] - l1) / s1, (cell.g2[i] - l2) / s2);
        Some(composite(a, b))
    });
    let (x0, y0, dx) = (cell.origin.0, cell.origin.1, cell.dx);
    for k in 0..4 {
        let left = (k * (pw + GAP)) as f64;
        let pts: Vec<(f64, f64)> = cell
            .contour
            .iter()
            .map(|&(x, y)| {
                (left + (x - x0) / dx * scale as f64, ph as f64 - (y - y0) / dx * scale as f64)
            })
            .collect();
        canvas.polyline(&pts, [255, 255, 255]);
    }
    canvas
}
