//! Do failures run in families? Failure mechanisms' shares, the fate of a cycle given its
//! sister's and its aunt's (the mother's sister's), and a logistic model of failure on traits
//! known at birth (docs/failures.md).
//!
//! A daughter exists only if its mother divided, so the mother's own fate carries no information;
//! the mother's line enters through the aunt, whose birth shares the grandmother with the
//! mother's, and through the mother's cycle time in the logistic model. Under independence every
//! conditional probability equals the failure probability and every odds ratio is 1.

use super::measures::{Count, Value};
use super::moments::{mean, median, sd};
use super::trees::{Cell, Tree};
use crate::cell::fate::Fate;
use crate::cell::mechanism::Mechanism;

/// A cycle of generation ≥ `from` that ended (divided or failed).
fn ended(c: &Cell, from: u32) -> bool {
    c.generation >= from && c.fate.is_ended()
}

fn failed(c: &Cell) -> bool {
    c.fate.is_ended() && c.fate != Fate::Divided
}

/// The sister of `t.cells[i]`, if it has one.
fn sister(t: &Tree, i: usize) -> Option<usize> {
    let p = t.cells[i].parent?;
    t.cells[p].daughters.iter().copied().find(|&d| d != i)
}

/// Failed cycles by mechanism (Wilson intervals over the failed cycles that have one: tables
/// without the column give no estimate).
pub fn counts(trees: &[&Tree], from: u32) -> Vec<Count> {
    let failures: Vec<&Cell> = trees
        .iter()
        .flat_map(|t| &t.cells)
        .filter(|c| ended(c, from) && failed(c) && c.mechanism.is_some())
        .collect();
    Mechanism::ALL
        .into_iter()
        .map(|m| Count {
            key: format!("mechanisms.{}", m.name()),
            k: failures.iter().filter(|c| c.mechanism == Some(m)).count(),
            n: failures.len(),
        })
        .collect()
}

/// Pairs (cell failed, relative failed) over ended cycles of generation ≥ `from` whose relative
/// `of` also ended.
fn pairs(
    trees: &[&Tree],
    from: u32,
    of: impl Fn(&Tree, usize) -> Option<usize>,
) -> Vec<(bool, bool)> {
    let mut out = Vec::new();
    for t in trees {
        for (i, c) in t.cells.iter().enumerate() {
            if !ended(c, from) {
                continue;
            }
            if let Some(r) = of(t, i).map(|r| &t.cells[r]).filter(|r| r.fate.is_ended()) {
                out.push((failed(c), failed(r)));
            }
        }
    }
    out
}

/// P(cell failed | relative failed), P(cell failed | relative divided) and the odds ratio of the
/// 2×2 table with the Haldane-Anscombe correction (0.5 added to each count, so that a table with
/// an empty count, common in a resample, still has a finite ratio), by key prefix.
fn conditional(prefix: &str, pairs: &[(bool, bool)]) -> [Value; 3] {
    let count = |a: bool, b: bool| pairs.iter().filter(|&&p| p == (a, b)).count() as f64;
    let (ff, fd, df, dd) =
        (count(true, true), count(true, false), count(false, true), count(false, false));
    let ratio = |k: f64, n: f64| (n > 0.0).then(|| k / n);
    let odds = (!pairs.is_empty()).then(|| (ff + 0.5) * (dd + 0.5) / ((fd + 0.5) * (df + 0.5)));
    let n = pairs.len();
    [
        Value {
            key: format!("family.failure_given_{prefix}_failed"),
            value: ratio(ff, ff + df),
            n,
        },
        Value {
            key: format!("family.failure_given_{prefix}_divided"),
            value: ratio(fd, fd + dd),
            n,
        },
        Value { key: format!("family.{prefix}_odds_ratio"), value: odds, n },
    ]
}

/// The predictors of the logistic model, by key: traits known when the cycle starts. The birth
/// area enters as |ln(S_b / median S_b)|, its distance from the typical size either way, since
/// both buds and oversized daughters fail.
const PREDICTORS: [&str; 3] =
    ["birth_area_log_deviation", "mother_cycle_time", "dominance_at_birth"];

/// The rows (predictors, failed) of the logistic model: the ended cycles of generation ≥ `from`
/// that have a mother (she divided, so her cycle time is known), with finite predictors.
fn design(trees: &[&Tree], from: u32) -> Vec<([f64; 3], bool)> {
    let mut rows = raw_design(trees, from);
    let logs: Vec<f64> = rows.iter().map(|r| r.0[0]).collect();
    if let Some(m) = median(&logs) {
        rows.iter_mut().for_each(|r| r.0[0] = (r.0[0] - m).abs());
    }
    rows
}

/// [`design`] with ln S_b itself in the first column.
fn raw_design(trees: &[&Tree], from: u32) -> Vec<([f64; 3], bool)> {
    let mut rows = Vec::new();
    for t in trees {
        for c in t.cells.iter().filter(|c| ended(c, from)) {
            let Some(tau) = c.parent.and_then(|p| t.cells[p].cycle_s()) else { continue };
            let x = [c.area_birth.ln(), tau, c.dominance_birth];
            if x.iter().all(|v| v.is_finite()) {
                rows.push((x, failed(c)));
            }
        }
    }
    rows
}

/// Fewest failures and fewest divisions for which the logistic model is fitted.
const MIN_OUTCOMES: usize = 10;

/// Logistic regression of failure on the standardised predictors by Newton's method (IRLS):
/// intercept and log odds ratio per standard deviation of each predictor. None with fewer than
/// [`MIN_OUTCOMES`] of either outcome, a predictor without spread, or separation (a coefficient
/// beyond ±20, or no convergence in 50 iterations).
pub fn logistic(rows: &[([f64; 3], bool)]) -> Option<[f64; 4]> {
    let failures = rows.iter().filter(|r| r.1).count();
    if failures < MIN_OUTCOMES || rows.len() - failures < MIN_OUTCOMES {
        return None;
    }
    let mut z: Vec<[f64; 4]> = rows.iter().map(|r| [1.0, r.0[0], r.0[1], r.0[2]]).collect();
    for k in 1..4 {
        let col: Vec<f64> = z.iter().map(|r| r[k]).collect();
        let (m, s) = (mean(&col)?, sd(&col).filter(|&s| s > 0.0)?);
        z.iter_mut().for_each(|r| r[k] = (r[k] - m) / s);
    }
    let mut beta = [0.0; 4];
    for _ in 0..50 {
        let mut grad = [0.0; 4];
        let mut hess = [[0.0; 4]; 4];
        for (x, (_, y)) in z.iter().zip(rows) {
            let eta: f64 = (0..4).map(|k| beta[k] * x[k]).sum();
            let p = 1.0 / (1.0 + (-eta).exp());
            let w = p * (1.0 - p);
            for a in 0..4 {
                grad[a] += (f64::from(u8::from(*y)) - p) * x[a];
                for b in 0..4 {
                    hess[a][b] += w * x[a] * x[b];
                }
            }
        }
        let step = solve(hess, grad)?;
        (0..4).for_each(|k| beta[k] += step[k]);
        if beta.iter().any(|b| !b.is_finite() || b.abs() > 20.0) {
            return None;
        }
        if step.iter().all(|s| s.abs() < 1e-10) {
            return Some(beta);
        }
    }
    None
}

/// x with a x = b, by Gaussian elimination with partial pivoting; None when a is singular.
fn solve(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..4 {
            let f = a[row][col] / a[col][col];
            for k in col..4 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 4];
    for row in (0..4).rev() {
        let rest: f64 = (row + 1..4).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - rest) / a[row][row];
    }
    Some(x)
}

/// The family statistics reported with bootstrap intervals.
pub fn values(trees: &[&Tree], from: u32) -> Vec<Value> {
    let ended_cycles: Vec<bool> =
        trees.iter().flat_map(|t| &t.cells).filter(|c| ended(c, from)).map(failed).collect();
    let share = ended_cycles.iter().filter(|&&f| f).count() as f64 / ended_cycles.len() as f64;
    let mut out = vec![Value {
        key: "family.failure".into(),
        value: (!ended_cycles.is_empty()).then_some(share),
        n: ended_cycles.len(),
    }];
    out.extend(conditional("sister", &pairs(trees, from, sister)));
    let aunt = |t: &Tree, i: usize| sister(t, t.cells[i].parent?);
    out.extend(conditional("aunt", &pairs(trees, from, aunt)));
    let rows = design(trees, from);
    let beta = logistic(&rows);
    let names = ["intercept"].into_iter().chain(PREDICTORS);
    out.extend(names.enumerate().map(|(k, name)| Value {
        key: format!("family.logistic.{name}"),
        value: beta.map(|b| b[k]),
        n: rows.len(),
    }));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(generation: u32, parent: Option<usize>, daughters: Vec<usize>, fate: Fate) -> Cell {
        let mechanism = (fate == Fate::Stalled).then_some(Mechanism::NeckNeverClosed);
        Cell {
            generation,
            parent,
            daughters,
            fate,
            birth_s: 0.0,
            end_s: 1.0,
            area_birth: 6.0,
            area_end: 12.0,
            dominant: None,
            dominance_birth: 0.9,
            mechanism,
            smaller_fraction: None,
            segregated: None,
        }
    }

    /// A founder whose daughters A (divided) and B (stalled) leave A's daughters A1 and A2, both
    /// stalled: counted by hand.
    #[test]
    fn conditional_fates_of_a_small_tree() {
        let mut tree = Tree {
            cells: vec![
                cell(0, None, vec![1, 2], Fate::Divided),
                cell(1, Some(0), vec![3, 4], Fate::Divided),
                cell(1, Some(0), vec![], Fate::Stalled),
                cell(2, Some(1), vec![], Fate::Stalled),
                cell(2, Some(1), vec![], Fate::Stalled),
            ],
        };
        tree.cells[2].mechanism = Some(Mechanism::AsymmetricDivision);
        let v = values(&[&tree], 1);
        let get = |k: &str| v.iter().find(|x| x.key == k).unwrap_or_else(|| panic!("{k}"));
        // Sister pairs, both orders: (A, B) divided|failed, (B, A) failed|divided, (A1, A2) twice
        // failed|failed.
        assert_eq!(get("family.failure").value, Some(0.75));
        assert_eq!(get("family.failure_given_sister_failed").value, Some(2.0 / 3.0));
        assert_eq!(get("family.failure_given_sister_divided").value, Some(1.0));
        let corrected = 2.5 * 0.5 / (1.5 * 1.5);
        assert_eq!(
            get("family.sister_odds_ratio").value,
            Some(corrected),
            "0.5 added to each count"
        );
        // A1 and A2 have the failed aunt B; A and B have no aunt.
        assert_eq!(get("family.failure_given_aunt_failed").value, Some(1.0));
        assert_eq!(get("family.failure_given_aunt_divided").value, None);
        assert_eq!(get("family.failure_given_aunt_failed").n, 2);
        assert_eq!(get("family.logistic.intercept").value, None, "too few outcomes");
        let c = counts(&[&tree], 1);
        let share = |m: Mechanism| {
            let c = c.iter().find(|c| c.key == format!("mechanisms.{}", m.name())).unwrap();
            (c.k, c.n)
        };
        assert_eq!(share(Mechanism::NeckNeverClosed), (2, 3));
        assert_eq!(share(Mechanism::AsymmetricDivision), (1, 3));
        assert_eq!(share(Mechanism::Rupture), (0, 3));
    }

    /// Rows drawn from a known logistic law give back its coefficients (per SD of each predictor).
    #[test]
    fn logistic_recovers_a_known_law() {
        let mut rng = crate::population::splitmix::SplitMix64::new(7);
        let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let rows: Vec<([f64; 3], bool)> = (0..20_000)
            .map(|_| {
                let x = [uniform() * 2.0 - 1.0, uniform() * 2.0 - 1.0, uniform() * 2.0 - 1.0];
                // Uniform on [-1, 1] has SD 1/√3; coefficients per unit: 3, 0, -1.5.
                let eta = -1.0 + 3.0 * x[0] - 1.5 * x[2];
                (x, uniform() < 1.0 / (1.0 + (-eta).exp()))
            })
            .collect();
        let b = logistic(&rows).unwrap();
        let per_sd = 1.0 / 3f64.sqrt();
        for (got, want) in b[1..].iter().zip([3.0 * per_sd, 0.0, -1.5 * per_sd]) {
            assert!((got - want).abs() < 0.08, "{b:?}");
        }
        let separated: Vec<([f64; 3], bool)> = rows.iter().map(|(x, _)| (*x, x[0] > 0.0)).collect();
        assert_eq!(logistic(&separated), None, "perfect separation has no estimate");
    }
}
