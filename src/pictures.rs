//! Pictures of a cell for a person to look at: g1 (red), g2 (blue), g0 (green) and a composite
//! (g1 red over g2 blue), each spanning its own interior range, with the membrane contour in white.

use crate::output::image::{tint_ramp, Canvas};
use crate::pipeline::Protocell;
use crate::species::Species;

const RED: [u8; 3] = [230, 40, 30];
const BLUE: [u8; 3] = [40, 90, 240];
const GREEN: [u8; 3] = [40, 200, 70];
const EXTERIOR: [u8; 3] = [28, 28, 32];
const GAP: usize = 6;

/// Four panels side by side: g1, g2, g0, composite.
pub fn fields_picture(cell: &Protocell) -> Canvas {
    let lat = cell.lattice();
    let masks = cell.masks();
    let scale = (256 / lat.nx.max(lat.ny)).max(3);
    let (pw, ph) = (lat.nx * scale, lat.ny * scale);
    let mut canvas = Canvas::new(4 * pw + 3 * GAP, ph, [255, 255, 255]);
    let inside = |i: usize| masks.inside[i] > 0.0;
    let field = |s: Species| cell.fields().species(s);
    // Each panel spans the interior's [min, max] of its species.
    let range = |s: Species| {
        let (lo, hi) = field(s)
            .iter()
            .zip(&masks.inside)
            .filter(|(_, &m)| m > 0.0)
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), (&c, _)| (lo.min(c), hi.max(c)));
        (lo, (hi - lo).max(1e-300))
    };
    for (k, (s, tint)) in [(Species::G1, RED), (Species::G2, BLUE), (Species::G0, GREEN)].into_iter().enumerate() {
        let ((lo, span), f) = (range(s), field(s));
        canvas.blit(k * (pw + GAP), 0, scale, lat.nx, lat.ny, |i| {
            Some(if inside(i) { tint_ramp(tint, (f[i] - lo) / span) } else { EXTERIOR })
        });
    }
    let ((l1, s1), (l2, s2)) = (range(Species::G1), range(Species::G2));
    canvas.blit(3 * (pw + GAP), 0, scale, lat.nx, lat.ny, |i| {
        if !inside(i) {
            return Some(EXTERIOR);
        }
        let (a, b) = ((field(Species::G1)[i] - l1) / s1, (field(Species::G2)[i] - l2) / s2);
        Some([
            (255.0 * a.clamp(0.0, 1.0)) as u8,
            (60.0 * a.min(b).clamp(0.0, 1.0)) as u8,
            (255.0 * b.clamp(0.0, 1.0)) as u8,
        ])
    });
    let contour = &cell.state().contour;
    for k in 0..4 {
        let left = (k * (pw + GAP)) as f64;
        let pts: Vec<(f64, f64)> = contour
            .x
            .iter()
            .zip(&contour.y)
            .map(|(&x, &y)| {
                (left + (x - lat.x0) / lat.dx * scale as f64, ph as f64 - (y - lat.y0) / lat.dx * scale as f64)
            })
            .collect();
        canvas.polyline(&pts, [255, 255, 255]);
    }
    canvas
}
