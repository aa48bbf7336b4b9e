//! Confidence intervals: Wilson score intervals for proportions, and a percentile cluster bootstrap
//! that resamples whole founder trees (cells of one tree are not independent).

use serde::Serialize;

use crate::population::splitmix::SplitMix64;

/// z for a two-sided 95% interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// An estimate with its 95% interval; `n` counts what the estimate is computed over (cycles, pairs,
/// trials), and `method` says how the interval was obtained.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Interval {
    pub estimate: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    pub n: usize,
    pub method: Method,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Wilson score interval (binomial proportion).
    Wilson,
    /// Percentile interval of a bootstrap over founder trees.
    TreeBootstrap,
}

/// The Wilson score interval for `k` successes in `n` trials.
pub fn wilson(k: usize, n: usize) -> Interval {
    if n == 0 {
        return Interval { estimate: None, lo: None, hi: None, n, method: Method::Wilson };
    }
    let (k, m) = (k as f64, n as f64);
    let p = k / m;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * m)) / (1.0 + z2 / m);
    let half = Z95 / (1.0 + z2 / m) * (p * (1.0 - p) / m + z2 / (4.0 * m * m)).sqrt();
    let lo = if k == 0.0 { 0.0 } else { (centre - half).max(0.0) };
    let hi = if k == m { 1.0 } else { (centre + half).min(1.0) };
    Interval { estimate: Some(p), lo: Some(lo), hi: Some(hi), n, method: Method::Wilson }
}

/// The `p`-quantile of sorted values, linear between order statistics (numpy's and polars'
/// default).
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    let h = last as f64 * p;
    let i = h.floor() as usize;
    let j = (i + 1).min(last);
    Some(sorted[i] + (h - i as f64) * (sorted[j] - sorted[i]))
}

/// The resampled tree indices of `resamples` bootstrap draws over `trees` trees, seeded.
pub fn draws(trees: usize, resamples: usize, seed: u64) -> Vec<Vec<usize>> {
    let mut rng = SplitMix64::new(seed);
    (0..resamples).map(|_| (0..trees).map(|_| rng.below(trees)).collect()).collect()
}

/// The percentile interval from the bootstrap values of one statistic (non-finite draws, where the
/// statistic is undefined on a resample, are left out). None with fewer than two trees or no
/// values.
pub fn percentile(estimate: Option<f64>, n: usize, mut values: Vec<f64>, trees: usize) -> Interval {
    values.retain(|v| v.is_finite());
    values.sort_by(f64::total_cmp);
    let usable = trees >= 2 && estimate.is_some();
    let bound = |p| if usable { quantile(&values, p) } else { None };
    Interval { estimate, lo: bound(0.025), hi: bound(0.975), n, method: Method::TreeBootstrap }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_a_hand_computation() {
        // 8 of 10: centre (0.8 + 0.19207)/1.38415 = 0.71674, half 1.41599·√0.025604 = 0.22658.
        let i = wilson(8, 10);
        assert!(
            (i.lo.unwrap() - 0.4902).abs() < 1e-4 && (i.hi.unwrap() - 0.9433).abs() < 1e-4,
            "{i:?}"
        );
        let all = wilson(10, 10);
        assert_eq!((all.hi, wilson(0, 10).lo), (Some(1.0), Some(0.0)));
        assert!((all.lo.unwrap() - 0.7225).abs() < 1e-4);
        assert_eq!(wilson(0, 0).estimate, None);
    }

    #[test]
    fn quantiles_interpolate_linearly() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&x, 0.0), Some(1.0));
        assert_eq!(quantile(&x, 0.5), Some(2.5));
        assert_eq!(quantile(&x, 1.0), Some(4.0));
        assert!((quantile(&x, 0.025).unwrap() - 1.075).abs() < 1e-12);
    }

    #[test]
    fn draws_are_seeded_and_in_range() {
        let a = draws(5, 20, 3);
        assert_eq!(a, draws(5, 20, 3));
        assert_ne!(a, draws(5, 20, 4));
        assert!(a.iter().flatten().all(|&i| i < 5));
    }
}
