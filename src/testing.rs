//! Helpers of the unit tests and the integration suite (not part of the library's interface).

/// The larger of two values, NaN when either is NaN: `f64::max` drops a NaN, so that a check of
/// the largest error would pass on one.
pub fn max_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// The smaller of two values, NaN when either is NaN.
pub fn min_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

#[test]
fn the_extremes_see_a_nan() {
    assert!(max_nan(1.0, f64::NAN).is_nan() && min_nan(f64::NAN, 1.0).is_nan());
    assert_eq!((max_nan(1.0, 2.0), min_nan(1.0, 2.0)), (2.0, 1.0));
    assert!([0.1, f64::NAN].into_iter().fold(0.0, max_nan).is_nan(), "a fold keeps the NaN");
}
