//! Time to failure (Kaplan-Meier, Greenwood band) and lineage extinction by generation, observed
//! against the Galton-Watson prediction.

use serde::Serialize;

use super::interval::{wilson, Interval, Z95};
use super::trees::Tree;
use crate::cell::fate::Fate;

/// The failures a survival curve can follow. Division, the end of the run and quarantine (a
/// numerical failure, not a physical one) censor a cell's time to failure.
pub const FAILURES: [Fate; 3] = [Fate::Ruptured, Fate::Stalled, Fate::Extinct];

/// One step of a Kaplan-Meier curve, at an age (time since birth) where failures happened.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Step {
    pub age_s: f64,
    pub at_risk: usize,
    pub failures: usize,
    pub survival: f64,
    /// Greenwood's 95% band, S ± 1.96 S √(Σ d / (n (n − d))), clipped to [0, 1].
    pub lo: f64,
    pub hi: f64,
}

/// The survival curve of one kind of failure (`any` for all of them).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Curve {
    pub failure: String,
    pub cells: usize,
    pub failures: usize,
    pub steps: Vec<Step>,
}

/// Kaplan-Meier estimate from (age, failed) pairs.
pub fn kaplan_meier(failure: &str, mut lives: Vec<(f64, bool)>) -> Curve {
    lives.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut survival, mut greenwood, mut steps) = (1.0, 0.0, Vec::new());
    let mut i = 0;
    while i < lives.len() {
        let age = lives[i].0;
        let at_risk = lives.len() - i;
        let same = lives[i..].iter().take_while(|l| l.0 == age).count();
        let failures = lives[i..i + same].iter().filter(|l| l.1).count();
        if failures > 0 {
            survival *= 1.0 - failures as f64 / at_risk as f64;
            if failures < at_risk {
                greenwood += failures as f64 / (at_risk as f64 * (at_risk - failures) as f64);
            }
            let half = Z95 * survival * greenwood.sqrt();
            steps.push(Step {
                age_s: age,
                at_risk,
                failures,
                survival,
                lo: (survival - half).max(0.0),
                hi: (survival + half).min(1.0),
            });
        }
        i += same;
    }
    Curve {
        failure: failure.to_owned(),
        cells: lives.len(),
        failures: lives.iter().filter(|l| l.1).count(),
        steps,
    }
}

/// Curves for any failure and for each kind that occurred, over simulated cells of generation ≥
/// `from`.
pub fn curves(trees: &[&Tree], from: u32) -> Vec<Curve> {
    let lives: Vec<(f64, Option<Fate>)> = trees
        .iter()
        .flat_map(|t| &t.cells)
        .filter(|c| c.generation >= from && c.fate.is_simulated())
        .map(|c| (c.end_s - c.birth_s, c.fate.is_ended().then_some(c.fate)))
        .collect();
    let curve = |name: &str, failed: &dyn Fn(Option<Fate>) -> bool| {
        kaplan_meier(name, lives.iter().map(|&(a, f)| (a, failed(f))).collect())
    };
    let mut out = vec![curve("any", &|f| f.is_some_and(|f| FAILURES.contains(&f)))];
    for kind in FAILURES {
        if lives.iter().any(|l| l.1 == Some(kind)) {
            out.push(curve(kind.name(), &|f| f == Some(kind)));
        }
    }
    out
}

/// Lineage extinction by generation g: a founder's lineage is extinct by g when none of its
/// generation-g descendants divided.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Extinction {
    pub generation: u32,
    /// Galton-Watson prediction: 1 − r0 (1 − f^(g)(0)), with r0 the founders' reliability and f the
    /// offspring generating function.
    pub predicted: Option<f64>,
    /// Extinct founders among all, with a Wilson interval; None while some cell of generation ≤ g
    /// was not simulated to its end (alive, sampled out or unfollowed).
    pub observed: Option<Interval>,
}

pub fn extinction(trees: &[&Tree], offspring: Option<[f64; 3]>) -> Vec<Extinction> {
    let founders: Vec<_> = trees.iter().filter_map(|t| t.cells.first()).collect();
    let ended: Vec<_> = founders.iter().filter(|c| c.fate.is_ended()).collect();
    let r0 = (!ended.is_empty()).then(|| {
        ended.iter().filter(|c| c.fate == Fate::Divided).count() as f64 / ended.len() as f64
    });
    let deepest = trees.iter().flat_map(|t| &t.cells).map(|c| c.generation).max().unwrap_or(0);
    let mut determined = true;
    let mut pgf_iterate = 0.0;
    (0..=deepest)
        .map(|g| {
            determined &= trees
                .iter()
                .flat_map(|t| &t.cells)
                .filter(|c| c.generation == g)
                .all(|c| c.fate.is_ended());
            let predicted =
                r0.filter(|_| offspring.is_some()).map(|r0| 1.0 - r0 * (1.0 - pgf_iterate));
            if let Some(p) = offspring {
                pgf_iterate = p[0] + p[1] * pgf_iterate + p[2] * pgf_iterate * pgf_iterate;
            }
            let extinct = trees
                .iter()
                .filter(|t| !t.cells.iter().any(|c| c.generation == g && c.fate == Fate::Divided))
                .count();
            Extinction {
                generation: g,
                predicted,
                observed: determined.then(|| wilson(extinct, trees.len())),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kaplan_meier_steps_by_hand() {
        // Ages 1, 2 (censored), 3, 3, 5 (censored): S(1) = 4/5, S(3) = 4/5 · 1/3 (3 at risk, 2
        // fail).
        let c = kaplan_meier(
            "any",
            vec![(3.0, true), (1.0, true), (2.0, false), (3.0, true), (5.0, false)],
        );
        assert_eq!(c.steps.len(), 2);
        assert_eq!((c.steps[0].at_risk, c.steps[0].failures), (5, 1));
        assert!((c.steps[0].survival - 0.8).abs() < 1e-15);
        assert_eq!((c.steps[1].at_risk, c.steps[1].failures), (3, 2));
        assert!((c.steps[1].survival - 0.8 / 3.0).abs() < 1e-15);
        // Greenwood: Σ d/(n(n−d)) = 1/20 + 2/3.
        let half = Z95 * (0.8 / 3.0) * (1.0f64 / 20.0 + 2.0 / 3.0).sqrt();
        assert!((c.steps[1].lo - (0.8 / 3.0 - half).max(0.0)).abs() < 1e-12);
        assert!((c.steps[1].hi - (0.8 / 3.0 + half)).abs() < 1e-12);
    }
}
