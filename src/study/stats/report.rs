//! The readable `protocell stats` report.

use std::fmt::Write;

use super::interval::Interval;
use super::measures::ENDED;
use super::Stats;
use crate::cell::fate::Fate;
use crate::cell::mechanism::Mechanism;
use crate::scenario::table_one::significant;

fn num(x: Option<f64>) -> String {
    x.map_or("-".to_owned(), significant)
}

/// "estimate [lo, hi]".
fn ci(i: &Interval) -> String {
    match (i.lo, i.hi) {
        (Some(lo), Some(hi)) => {
            format!("{} [{}, {}]", num(i.estimate), significant(lo), significant(hi))
        }
        _ => num(i.estimate),
    }
}

impl Stats {
    fn m(&self, key: &str) -> &Interval {
        &self.measures[key]
    }

    /// Mechanisms of the failed cycles, and failure given the fate of a sister and of an aunt.
    fn failures(&self, s: &mut String) {
        let failed = self.m("mechanisms.rupture").n;
        let _ = writeln!(s, "\nMechanisms of {failed} failed cycles");
        for m in Mechanism::ALL {
            let i = self.m(&format!("mechanisms.{}", m.name()));
            let k = i.estimate.map_or(0.0, |p| p * i.n as f64).round();
            let _ = writeln!(s, "  {:<20} {:>5}  {}", m.name(), k, ci(i));
        }
        let _ = writeln!(
            s,
            "\nFailures in families (independence: every probability = P(fail), odds ratios 1)"
        );
        let _ = writeln!(s, "  P(fail)                   {}", ci(self.m("family.failure")));
        for kin in ["sister", "aunt"] {
            let f = |k: &str| ci(self.m(&format!("family.{k}")));
            let _ = writeln!(
                s,
                "  {kin:<6} {:>5} ordered pairs  P(fail | {kin} failed) {}  P(fail | {kin} divided) {}  odds ratio {}",
                self.m(&format!("family.{kin}_odds_ratio")).n,
                f(&format!("failure_given_{kin}_failed")),
                f(&format!("failure_given_{kin}_divided")),
                f(&format!("{kin}_odds_ratio")),
            );
        }
        let _ = writeln!(
            s,
            "  logistic model of failure, log odds per sd ({} cycles):",
            self.m("family.logistic.intercept").n
        );
        for (k, label) in [
            ("intercept", "intercept"),
            ("birth_area_log_deviation", "|ln(S_b / median)|"),
            ("mother_cycle_time", "mother's cycle time"),
            ("dominance_at_birth", "dominance at birth"),
        ] {
            let _ = writeln!(s, "    {label:<22} {}", ci(self.m(&format!("family.logistic.{k}"))));
        }
    }

    /// The report as text.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let o = &self.options;
        let _ = writeln!(
            s,
            "{} founder trees, {} divisions. Run-wide figures over cells of generation ≥ {}; {} ({} resamples, seed {}).",
            self.founders, self.divisions, o.from_generation, self.intervals, o.resamples, o.seed
        );
        if self.founders < 2 {
            let _ =
                writeln!(s, "One founder tree: its cells are not independent, so only proportions carry intervals.");
        }
        let _ = writeln!(s, "\nPer generation");
        // One column per simulated fate, as wide as its name.
        let fates = |s: &mut String, cell: &dyn Fn(Fate) -> String| {
            for f in Fate::SIMULATED {
                let _ = write!(s, " {:>w$}", cell(f), w = f.name().len());
            }
        };
        let _ = write!(s, "{:>3} {:>6}", "gen", "cells");
        fates(&mut s, &|f| f.name().to_owned());
        let _ = writeln!(
            s,
            "  {:<26} {:>9} {:>8} {:>7} {:>8}",
            "reliability [95%]", "cycle (s)", "± sd", "balance", "survival"
        );
        for g in &self.generations {
            let _ = write!(s, "{:>3} {:>6}", g.generation, g.cells);
            fates(&mut s, &|f| g.fates.get(f).to_string());
            let _ = writeln!(
                s,
                "  {:<26} {:>9} {:>8} {:>7} {:>8.3}",
                ci(&g.reliability),
                num(g.cycle_mean_s),
                num(g.cycle_std_s),
                num(g.size_balance),
                g.lineage_survival
            );
        }

        let ended = self.m("fates.divided").n;
        let _ = writeln!(
            s,
            "\nFates of {ended} ended cycles ({} cells alive at the end, censored)",
            self.censored
        );
        for f in ENDED {
            let i = self.m(&format!("fates.{}", f.name()));
            let k = i.estimate.map_or(0.0, |p| p * i.n as f64).round();
            let _ = writeln!(s, "  {:<12} {:>5}  {}", f.name(), k, ci(i));
        }

        self.failures(&mut s);

        let _ = writeln!(
            s,
            "\nTraits of {} cycles: mean, sd, CV, median [95%]",
            self.m("traits.cycle_time_s.mean").n
        );
        for (key, label) in [
            ("cycle_time_s", "τ (s)"),
            ("birth_area_um2", "S_b (µm²)"),
            ("division_area_um2", "S_d (µm²)"),
            ("added_area_um2", "Δ (µm²)"),
            ("growth_rate_per_s", "λ = ln(S_d/S_b)/τ (1/s)"),
            ("division_asymmetry", "smaller daughter's share"),
        ] {
            let _ = writeln!(s, "  {label}");
            for stat in ["mean", "sd", "cv", "median"] {
                let _ =
                    writeln!(s, "    {stat:<7} {}", ci(self.m(&format!("traits.{key}.{stat}"))));
            }
        }

        let _ = writeln!(
            s,
            "\nSize control (adder: S_d slope 1, Δ slope 0, α ½; sizer: S_d slope 0, α 1; timer: S_d slope 2, α 0)"
        );
        for (key, label) in [
            ("division_on_birth_slope", "slope of S_d on S_b"),
            ("added_on_birth_slope", "slope of Δ on S_b"),
            ("birth_division_correlation", "corr(S_b, S_d)"),
            ("alpha", "α = 1 − d ln S_d / d ln S_b"),
            ("cycle_on_log_birth_slope_s", "slope of τ on ln(S_b/⟨S_b⟩) (s)"),
        ] {
            let _ = writeln!(s, "  {label:<36} {}", ci(self.m(&format!("size_control.{key}"))));
        }

        let _ =
            writeln!(s, "\nKin correlations (Pearson)          τ                             S_b");
        for kin in ["mother_daughter", "sisters", "cousins"] {
            let (t, b) = (
                self.m(&format!("kin.{kin}.cycle_time_s")),
                self.m(&format!("kin.{kin}.birth_area_um2")),
            );
            let _ = writeln!(s, "  {kin:<16} {:>6} pairs  {:<29} {}", t.n, ci(t), ci(b));
        }
        let _ = writeln!(s, "  {}", self.kin_pattern);

        let _ = writeln!(
            s,
            "\nBranching process (offspring: daughters that divided, of {} cycles)",
            self.m("branching.p0").n
        );
        for k in 0..3 {
            let _ = writeln!(s, "  p{k}  {}", ci(self.m(&format!("branching.p{k}"))));
        }
        let _ = writeln!(
            s,
            "  extinction probability q  {}",
            ci(self.m("branching.extinction_probability"))
        );
        let _ =
            writeln!(s, "  lineages extinct by generation: observed [95%] against Galton-Watson");
        for e in &self.extinction {
            let _ = writeln!(
                s,
                "    {:>3}  {:<26} {}",
                e.generation,
                e.observed.as_ref().map_or("- (censored)".to_owned(), ci),
                num(e.predicted)
            );
        }

        let _ = writeln!(s, "\nPopulation growth rate (1/s)");
        let _ = writeln!(s, "  observed, ln N(t)         {}", ci(self.m("growth.observed_per_s")));
        let _ =
            writeln!(s, "  Euler-Lotka prediction    {}", ci(self.m("growth.euler_lotka_per_s")));

        let _ = writeln!(
            s,
            "\nMorphogen inheritance (dominant at birth: g1 or g2 above 60% of g1 + g2, else none)"
        );
        let _ = writeln!(s, "  segregated divisions      {}", ci(self.m("morphogen.segregated")));
        let _ = writeln!(s, "  alternated from mother    {}", ci(self.m("morphogen.alternated")));
        for m in ["g1", "g2", "none", "g1_minus_g2"] {
            let _ = writeln!(
                s,
                "  {m:<11} reliability {:<26} τ (s) {}",
                ci(self.m(&format!("morphogen.reliability.{m}"))),
                ci(self.m(&format!("morphogen.cycle_time_s.{m}")))
            );
        }

        let _ = writeln!(
            s,
            "\nTime to failure (Kaplan-Meier, Greenwood 95% band; division, quarantine and the run's end censor)"
        );
        let median = self.m("traits.cycle_time_s.median").estimate;
        for c in &self.survival {
            let at = |age: f64| {
                let step = c.steps.iter().take_while(|st| st.age_s <= age).last();
                step.map_or("1".to_owned(), |st| {
                    format!(
                        "{} [{}, {}]",
                        significant(st.survival),
                        significant(st.lo),
                        significant(st.hi)
                    )
                })
            };
            let ages = median.map_or(String::new(), |m| {
                format!(
                    "; S(median τ = {}) = {}, S(2 median τ) = {}",
                    significant(m),
                    at(m),
                    at(2.0 * m)
                )
            });
            let last = c.steps.last().map_or(String::new(), |st| {
                format!("; last failure at age {} s", significant(st.age_s))
            });
            let _ = writeln!(
                s,
                "  {:<9} {} failures of {} cells{ages}{last}",
                c.failure, c.failures, c.cells
            );
        }
        s
    }
}
