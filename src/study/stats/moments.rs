//! Sample summaries: moments, median, least-squares slope, Pearson correlation.

use super::interval::quantile;

pub fn mean(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

/// Sample standard deviation (n − 1).
pub fn sd(x: &[f64]) -> Option<f64> {
    let m = mean(x).filter(|_| x.len() >= 2)?;
    Some((x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt())
}

pub fn median(x: &[f64]) -> Option<f64> {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    quantile(&s, 0.5)
}

/// Centred sums (Sxx, Sxy, Syy); None for fewer than three pairs.
fn centred(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    if x.len() < 3 {
        return None;
    }
    let (mx, my) = (mean(x)?, mean(y)?);
    let mut s = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        s.0 += (a - mx) * (a - mx);
        s.1 += (a - mx) * (b - my);
        s.2 += (b - my) * (b - my);
    }
    Some(s)
}

/// Least-squares slope of y on x; None for fewer than three pairs or no spread in x.
pub fn slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let (sxx, sxy, _) = centred(x, y)?;
    let b = sxy / sxx;
    b.is_finite().then_some(b)
}

/// Pearson correlation; None for fewer than three pairs or no spread.
pub fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let (sxx, sxy, syy) = centred(x, y)?;
    let r = sxy / (sxx * syy).sqrt();
    r.is_finite().then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_values() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let y = [2.0, 4.0, 5.0, 9.0];
        assert_eq!(mean(&x), Some(2.5));
        assert!((sd(&x).unwrap() - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(median(&y), Some(4.5));
        // Sxx = 5, Sxy = 11, Syy = 26.
        assert!((slope(&x, &y).unwrap() - 2.2).abs() < 1e-12);
        assert!((pearson(&x, &y).unwrap() - 11.0 / (5.0f64 * 26.0).sqrt()).abs() < 1e-12);
        assert_eq!(slope(&[1.0, 1.0, 1.0], &y[..3]), None);
    }
}
