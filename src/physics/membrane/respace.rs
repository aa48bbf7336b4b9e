//! The number of characteristic points follows the contour's length: a periodic spline
//! ([`super::spline`]) resamples the contour when its mean spacing leaves a band around the marker
//! spacing (docs/model.md §4).

use super::spline::spline_resample;
use crate::physics::contour::Contour;

/// Largest ratio between the mean spacing of the points and its target (either way) before the
/// contour is resampled to the target spacing.
pub const SPACING_TOLERANCE: f64 = 1.2;

/// The contour with its number of points changed so that the mean spacing is `spacing`, by periodic
/// spline, when the mean spacing has left [spacing / [`SPACING_TOLERANCE`], spacing ×
/// [`SPACING_TOLERANCE`]]; otherwise unchanged.
pub fn respace(c: Contour, spacing: f64) -> Contour {
    let l = c.length();
    let n = ((l / spacing).round() as usize).max(16);
    let mean = l / c.len() as f64;
    let outside = mean > SPACING_TOLERANCE * spacing || mean * SPACING_TOLERANCE < spacing;
    if outside && n != c.len() {
        spline_resample(&c, n)
    } else {
        c
    }
}
