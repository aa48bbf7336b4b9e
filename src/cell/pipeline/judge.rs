//! The end-of-life rules of a step, all in one place ([`Protocell::judge`]), and the verdicts
//! they give.

use super::{EndOfLife, Moving, Protocell};
use crate::cell::fate::Ending;
use crate::cell::stages::Stage;
use crate::physics::contour::Contour;
use crate::physics::division::{find_neck, Neck};
use crate::physics::lattice::Lattice;
use crate::physics::membrane::geometry::{arclengths, self_intersection};
use crate::physics::species::Species;

/// The points of a step at which a life can end, in the order they come.
pub(super) enum Checkpoint<'a> {
    /// Before the membrane moves: the fields must be physical.
    Fields,
    /// The moved contour, before it is kept.
    Moved(&'a Contour),
    /// The larger lattice the moved contour needs.
    Refit(&'a Lattice),
    /// After the remap: division at a neck, extinction, stall by age.
    Remapped(&'a Moving),
}

/// What the judge decided.
pub(super) enum Verdict {
    Divide(Neck),
    End(Ending),
}

impl Protocell {
    /// The end-of-life rules, all in one place. The step asks at each [`Checkpoint`], in the order
    /// they come, so that a cell quarantined for its fields never moves, a ruptured contour is
    /// never remapped, and division is looked for only on a valid, remapped cell.
    pub(super) fn judge(&mut self, at: Checkpoint<'_>) -> Option<Verdict> {
        match at {
            Checkpoint::Fields => {
                let (z, i, v) = self.timed(Stage::Health, |c| c.state.fields.first_unphysical())?;
                let s = &self.state;
                let (x, y) = s.lattice.centre(i);
                // The explicit membrane term keeps c ≥ 0 only while dt·E < 1 at a membrane site (E
                // grows with the outward water flux), so the ending carries the largest dt·E of the
                // species.
                let dt = self.physics.dt;
                let dt_e_max = self.exchange.exchange[z].iter().fold(0.0f64, |m, &e| m.max(e * dt));
                Some(Verdict::End(Ending::Unphysical {
                    species: Species::ALL[z],
                    value_m: v,
                    at_um: (x, y),
                    step: s.steps,
                    time_s: s.time_s,
                    dt_e: self.exchange.exchange[z][i] * dt,
                    dt_e_max,
                }))
            }
            Checkpoint::Moved(contour) => {
                self.timed(Stage::Shape, |_| rupture(contour)).map(Verdict::End)
            }
            Checkpoint::Refit(bigger) => (bigger.sites() > self.physics.max_sites).then(|| {
                Verdict::End(Ending::LatticeLimit {
                    sites: bigger.sites(),
                    time_s: self.state.time_s,
                })
            }),
            Checkpoint::Remapped(mv) => {
                let age = self.state.time_s - self.state.birth_time_s;
                if age >= mv.min_age_s {
                    let neck = self
                        .timed(Stage::Neck, |c| find_neck(&c.state.contour, mv.neck_threshold_um));
                    if let Some(neck) = neck {
                        return Some(Verdict::Divide(neck));
                    }
                }
                let tot = self.timed(Stage::Survival, |c| c.totals());
                if tot.g1 + tot.g2 < mv.extinct_amount {
                    return Some(Verdict::End(Ending::Extinct { amount_m_um2: tot.g1 + tot.g2 }));
                }
                let stall_age = mv.stall_doubling_times * self.state.doubling_time_s;
                (age > stall_age).then_some(Verdict::End(Ending::NoDivision { age_s: age }))
            }
        }
    }

    /// Carries out a verdict: the daughters of a division, or the fate of a life that ends.
    pub(super) fn conclude(&mut self, verdict: Verdict) -> EndOfLife {
        match verdict {
            Verdict::End(ending) => EndOfLife::Ended(ending),
            Verdict::Divide(neck) => {
                let mv = self.physics.moving.expect("only a moving membrane divides");
                EndOfLife::Divided(Box::new(self.timed(Stage::Division, |c| c.divide(&neck, &mv))))
            }
        }
    }
}

/// Why a moved contour is no longer a cell, if it is not: it crossed itself, or its length outgrew
/// what its area can hold (isoperimetric ratio 4πA/L² below 0.05; a circle has 1).
fn rupture(c: &Contour) -> Option<Ending> {
    let (a, l) = (c.area(), c.length());
    let ratio = 4.0 * std::f64::consts::PI * a / (l * l);
    if ratio.is_nan() || ratio < 0.05 {
        return Some(Ending::Overstretched {
            length_um: l,
            area_um2: a,
            isoperimetric_ratio: ratio,
        });
    }
    let (first, second) = self_intersection(c)?;
    let (s, _) = arclengths(c);
    let along = s[second] - s[first];
    Some(Ending::SelfIntersection {
        first,
        second,
        at_um: (0.5 * (c.x[first] + c.x[second]), 0.5 * (c.y[first] + c.y[second])),
        arc_fraction: along.min(l - along) / l,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dumbbell whose neck's two sides have pressed through each other: the crossing joins
    /// opposite sides (arc fraction near one half) near the neck.
    #[test]
    fn a_crossed_neck_is_a_self_intersection_between_opposite_sides() {
        let pts = [
            (-3.0, -2.0),
            (-1.0, -2.0),
            (0.0, 0.3),
            (1.0, -2.0),
            (3.0, -2.0),
            (3.0, 2.0),
            (1.0, 2.0),
            (0.0, -0.3),
            (-1.0, 2.0),
            (-3.0, 2.0),
        ];
        match rupture(&Contour::polygon(&pts)) {
            Some(Ending::SelfIntersection { first, second, at_um, arc_fraction }) => {
                assert_eq!((first, second), (1, 7));
                assert!((0.4..=0.5).contains(&arc_fraction), "{arc_fraction}");
                assert_eq!(at_um, (-0.5, -1.15));
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(rupture(&Contour::circle(0.0, 0.0, 2.0, 0.25)), None);
    }
}
