//! The run-wide lineage statistics, as pure functions of a set of founder trees (so that a
//! bootstrap can recompute them on resampled trees). Definitions follow the mother-machine
//! literature:
//!
//! - a *cycle* is a cell of generation ≥ `from` that divided; τ = division − birth time, S_b and
//!   S_d the areas at birth and at the cut, Δ = S_d − S_b, λ = ln(S_d/S_b)/τ (Taheri-Araghi et
//!   al. 2015);
//! - α = 1 − d ln S_d / d ln S_b: 0 timer, ½ adder, 1 sizer (Amir 2014);
//! - kin correlations are Pearson correlations over pairs of cycles; sister and cousin pairs enter
//!   in both orders (Hashimoto et al. 2016);
//! - the offspring of a cycle are its daughters that divided in turn (counted when both daughters'
//!   cycles ended); the Galton-Watson extinction probability is the smallest root of
//!   q = p0 + p1 q + p2 q²;
//! - the Euler-Lotka rate Λ solves 2 Σ e^(−Λτ_i) / N_ended = 1 over the divided cycles among all
//!   ended ones (a defective cycle-time density; Powell 1956, Lin and Amir 2017).

use super::moments::{mean, median, pearson, sd, slope};
use super::trees::{Cell, Morphogen, Tree};
use crate::cell::fate::Fate;

/// A statistic's value on one set of trees, and what it is computed over.
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    pub key: String,
    pub value: Option<f64>,
    pub n: usize,
}

/// A proportion: `k` of `n`.
#[derive(Debug, Clone, PartialEq)]
pub struct Count {
    pub key: String,
    pub k: usize,
    pub n: usize,
}

/// The fates a cycle can end in, in report order.
pub const ENDED: [Fate; 5] =
    [Fate::Divided, Fate::Ruptured, Fate::Stalled, Fate::Extinct, Fate::Quarantined];

fn cells<'a>(trees: &'a [&'a Tree]) -> impl Iterator<Item = (&'a Tree, &'a Cell)> + 'a {
    trees.iter().flat_map(|t| t.cells.iter().map(move |c| (*t, c)))
}

/// A cell of generation ≥ `from` that divided.
fn is_cycle(c: &Cell, from: u32) -> bool {
    c.generation >= from && c.fate == Fate::Divided
}

/// The dominant morphogen at birth, by key (`none`: neither holds 60% of g1 + g2).
const BIRTH_DOMINANCE: [(&str, Option<Morphogen>); 3] =
    [("g1", Some(Morphogen::G1)), ("g2", Some(Morphogen::G2)), ("none", None)];

/// The traits of a cycle, by key.
/// How a trait is read from a cell.
type Trait = fn(&Cell) -> Option<f64>;

const TRAITS: [(&str, Trait); 6] = [
    ("cycle_time_s", Cell::cycle_s),
    ("birth_area_um2", |c| Some(c.area_birth)),
    ("division_area_um2", |c| Some(c.area_end)),
    ("added_area_um2", |c| Some(c.area_end - c.area_birth)),
    ("growth_rate_per_s", |c| Some((c.area_end / c.area_birth).ln() / c.cycle_s()?)),
    ("division_asymmetry", |c| c.smaller_fraction),
];

/// The proportions (reported with Wilson intervals).
pub fn counts(trees: &[&Tree], from: u32) -> Vec<Count> {
    let mut out = Vec::new();
    let mut push = |key: &str, k: usize, n: usize| out.push(Count { key: key.to_owned(), k, n });
    let ended: Vec<(Fate, &Cell)> = cells(trees)
        .filter(|(_, c)| c.generation >= from)
        .filter_map(|(_, c)| c.fate.is_ended().then_some((c.fate, c)))
        .collect();
    for f in ENDED {
        push(
            &format!("fates.{}", f.name()),
            ended.iter().filter(|(e, _)| *e == f).count(),
            ended.len(),
        );
    }
    let offspring = offspring(trees, from);
    for k in 0..3 {
        push(
            &format!("branching.p{k}"),
            offspring.iter().filter(|&&o| o == k).count(),
            offspring.len(),
        );
    }
    let segregated: Vec<bool> =
        cells(trees).filter(|(_, c)| is_cycle(c, from)).filter_map(|(_, c)| c.segregated).collect();
    push("morphogen.segregated", segregated.iter().filter(|&&s| s).count(), segregated.len());
    let alternated: Vec<bool> = cells(trees)
        .filter(|(_, c)| c.generation >= from.max(1) && c.fate.is_simulated())
        .filter_map(|(t, c)| Some(c.dominant? != t.cells[c.parent?].dominant?))
        .collect();
    push("morphogen.alternated", alternated.iter().filter(|&&a| a).count(), alternated.len());
    for (name, m) in BIRTH_DOMINANCE {
        let of: Vec<Fate> =
            ended.iter().filter(|(_, c)| c.dominant == m).map(|(f, _)| *f).collect();
        push(
            &format!("morphogen.reliability.{name}"),
            of.iter().filter(|&&f| f == Fate::Divided).count(),
            of.len(),
        );
    }
    out
}

/// Dividing daughters of each cycle whose daughters' cycles both ended.
fn offspring(trees: &[&Tree], from: u32) -> Vec<usize> {
    cells(trees)
        .filter(|(_, c)| is_cycle(c, from) && c.daughters.len() == 2)
        .filter(|(t, c)| c.daughters.iter().all(|&d| t.cells[d].fate.is_ended()))
        .map(|(t, c)| c.daughters.iter().filter(|&&d| t.cells[d].fate == Fate::Divided).count())
        .collect()
}

/// The smallest root in [0, 1] of q = p0 + p1 q + p2 q², for offspring probabilities summing to 1:
/// (q − 1)(p2 q − p0) = 0.
pub fn extinction_probability(p: [f64; 3]) -> f64 {
    if p[2] > 0.0 {
        (p[0] / p[2]).min(1.0)
    } else if p[0] > 0.0 {
        1.0
    } else {
        0.0
    }
}

/// Λ with 2 Σ e^(−Λτ_i) / ended = 1, by bisection between bounds that bracket the root.
pub fn euler_lotka(cycles: &[f64], ended: usize) -> Option<f64> {
    let tmin = cycles.iter().copied().fold(f64::INFINITY, f64::min);
    if cycles.is_empty() || tmin.is_nan() || tmin <= 0.0 {
        return None;
    }
    let g = |l: f64| 2.0 * cycles.iter().map(|t| (-l * t).exp()).sum::<f64>() / ended as f64 - 1.0;
    let r = cycles.len() as f64 / ended as f64;
    let (mut lo, mut hi) =
        if g(0.0) >= 0.0 { (0.0, 2f64.ln() / tmin) } else { ((2.0 * r).ln() / tmin, 0.0) };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Points of the window over which the number of cells is fitted.
const GROWTH_POINTS: usize = 101;

/// The observed exponential growth rate of the number of cells: least-squares slope of ln N(t) at
/// the midpoints of 101 equal intervals from the first division to the first birth of an unfollowed
/// cell (or the end of the run). Only for populations in which every daughter is followed (no
/// sampled-out cells), over at least one mean cycle.
pub fn observed_growth(trees: &[&Tree]) -> Option<f64> {
    if cells(trees).any(|(_, c)| c.fate == Fate::SampledOut) {
        return None;
    }
    let first = |f: &dyn Fn(&Cell) -> bool| {
        cells(trees).filter(|(_, c)| f(c)).map(|(_, c)| c.birth_s).fold(f64::INFINITY, f64::min)
    };
    let t_a = first(&|c| c.parent.is_some());
    let run_end = cells(trees)
        .filter(|(_, c)| c.fate.is_ended() || c.fate == Fate::Alive)
        .map(|(_, c)| c.end_s)
        .fold(f64::NEG_INFINITY, f64::max);
    let t_b = first(&|c| c.fate == Fate::Unfollowed).min(run_end);
    let tau = mean(&cells(trees).filter_map(|(_, c)| c.cycle_s()).collect::<Vec<_>>())?;
    let span = t_b - t_a;
    if span.is_nan() || span < tau {
        return None;
    }
    let times: Vec<f64> = (0..GROWTH_POINTS)
        .map(|k| t_a + (t_b - t_a) * (k as f64 + 0.5) / GROWTH_POINTS as f64)
        .collect();
    let mut log_n = Vec::with_capacity(GROWTH_POINTS);
    for &t in &times {
        let n = cells(trees).filter(|(_, c)| c.birth_s <= t && t < c.end_s).count();
        log_n.push((n > 0).then(|| (n as f64).ln())?);
    }
    slope(&times, &log_n)
}

/// Pairs of cycles by kinship, as (first, second) with sisters and cousins in both orders.
fn kin_pairs<'a>(
    trees: &'a [&'a Tree],
    from: u32,
) -> [(&'static str, Vec<(&'a Cell, &'a Cell)>); 3] {
    let mut mother = Vec::new();
    let mut sister = Vec::new();
    let mut cousin = Vec::new();
    let cycle_daughters = |t: &'a Tree, c: &Cell| -> Vec<&'a Cell> {
        c.daughters.iter().map(|&d| &t.cells[d]).filter(|d| is_cycle(d, from)).collect()
    };
    for (t, c) in cells(trees) {
        let daughters = cycle_daughters(t, c);
        if is_cycle(c, from) {
            mother.extend(daughters.iter().map(|d| (c, *d)));
        }
        if let [a, b] = daughters[..] {
            sister.extend([(a, b), (b, a)]);
        }
        if let [p, q] = c.daughters[..] {
            for a in cycle_daughters(t, &t.cells[p]) {
                for b in cycle_daughters(t, &t.cells[q]) {
                    cousin.extend([(a, b), (b, a)]);
                }
            }
        }
    }
    [("mother_daughter", mother), ("sisters", sister), ("cousins", cousin)]
}

/// The statistics reported with bootstrap intervals.
pub fn values(trees: &[&Tree], from: u32) -> Vec<Value> {
    let mut out = Vec::new();
    let mut push = |key: String, value: Option<f64>, n: usize| out.push(Value { key, value, n });
    let cycles: Vec<&Cell> = cells(trees).map(|(_, c)| c).filter(|c| is_cycle(c, from)).collect();
    let trait_of = |f: fn(&Cell) -> Option<f64>, of: &[&Cell]| -> Vec<f64> {
        of.iter().filter_map(|c| f(c)).collect()
    };
    for (name, f) in TRAITS {
        let x = trait_of(f, &cycles);
        let (m, s) = (mean(&x), sd(&x));
        push(format!("traits.{name}.mean"), m, x.len());
        push(format!("traits.{name}.sd"), s, x.len());
        push(format!("traits.{name}.cv"), m.zip(s).map(|(m, s)| s / m), x.len());
        push(format!("traits.{name}.median"), median(&x), x.len());
    }

    let sb: Vec<f64> = cycles.iter().map(|c| c.area_birth).collect();
    let sd_: Vec<f64> = cycles.iter().map(|c| c.area_end).collect();
    let added: Vec<f64> = cycles.iter().map(|c| c.area_end - c.area_birth).collect();
    let tau: Vec<f64> = cycles.iter().filter_map(|c| c.cycle_s()).collect();
    let ln = |x: &[f64]| -> Vec<f64> { x.iter().map(|v| v.ln()).collect() };
    let n = cycles.len();
    push("size_control.division_on_birth_slope".into(), slope(&sb, &sd_), n);
    push("size_control.added_on_birth_slope".into(), slope(&sb, &added), n);
    push("size_control.birth_division_correlation".into(), pearson(&sb, &sd_), n);
    push("size_control.alpha".into(), slope(&ln(&sb), &ln(&sd_)).map(|b| 1.0 - b), n);
    push("size_control.cycle_on_log_birth_slope_s".into(), slope(&ln(&sb), &tau), n);

    for (kin, pairs) in kin_pairs(trees, from) {
        for (name, f) in [("cycle_time_s", TRAITS[0].1), ("birth_area_um2", TRAITS[1].1)] {
            let (x, y): (Vec<f64>, Vec<f64>) =
                pairs.iter().filter_map(|(a, b)| Some((f(a)?, f(b)?))).unzip();
            let distinct = if kin == "mother_daughter" { x.len() } else { x.len() / 2 };
            push(format!("kin.{kin}.{name}"), pearson(&x, &y), distinct);
        }
    }

    let offspring = offspring(trees, from);
    let p =
        |k: usize| offspring.iter().filter(|&&o| o == k).count() as f64 / offspring.len() as f64;
    let q = (!offspring.is_empty()).then(|| extinction_probability([p(0), p(1), p(2)]));
    push("branching.extinction_probability".into(), q, offspring.len());

    let ended = cells(trees).filter(|(_, c)| c.generation >= from && c.fate.is_ended()).count();
    push(
        "growth.euler_lotka_per_s".into(),
        (ended > 0).then(|| euler_lotka(&tau, ended)).flatten(),
        ended,
    );
    push("growth.observed_per_s".into(), observed_growth(trees), cells(trees).count());

    let by = |m: Option<Morphogen>| -> Vec<f64> {
        trait_of(
            Cell::cycle_s,
            &cycles.iter().copied().filter(|c| c.dominant == m).collect::<Vec<_>>(),
        )
    };
    for (name, m) in BIRTH_DOMINANCE {
        let t = by(m);
        push(format!("morphogen.cycle_time_s.{name}"), mean(&t), t.len());
    }
    let (t1, t2) = (by(Some(Morphogen::G1)), by(Some(Morphogen::G2)));
    push(
        "morphogen.cycle_time_s.g1_minus_g2".into(),
        mean(&t1).zip(mean(&t2)).map(|(a, b)| a - b),
        t1.len() + t2.len(),
    );
    let reliability = |m: Morphogen| -> (Option<f64>, usize) {
        let of: Vec<bool> = cells(trees)
            .filter(|(_, c)| c.generation >= from && c.dominant == Some(m) && c.fate.is_ended())
            .map(|(_, c)| c.fate == Fate::Divided)
            .collect();
        (mean(&of.iter().map(|&d| f64::from(u8::from(d))).collect::<Vec<_>>()), of.len())
    };
    let ((r1, n1), (r2, n2)) = (reliability(Morphogen::G1), reliability(Morphogen::G2));
    push("morphogen.reliability.g1_minus_g2".into(), r1.zip(r2).map(|(a, b)| a - b), n1 + n2);
    out
}
