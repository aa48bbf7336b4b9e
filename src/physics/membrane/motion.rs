//! Motion of the characteristic points along their normals (eq. 23; docs/model.md §4).
//!
//! The normal velocity is v_k = β (P̃_k − ⟨P̃⟩) − U·n_k + λ1 − T κ_k, with P̃ the total pressure
//! smoothed along the contour ([`super::pressure`]), U the rigid translation removed, λ1 the
//! multiplier that makes the enclosed area follow its law ([`super::area`]), and T the tension that
//! holds the length to eq. 15 (negative, a bounded stretch, when the length lags). The tension and
//! a small numerical bending term (k⁴) are integrated implicitly in Fourier space
//! ([`super::smoothing`]).
//!
//! The points are kept equally spaced by moves along the curve ([`super::redistribution`]), not by
//! resampling: every operation of a step has an effect per unit of model time that vanishes as the
//! step shrinks, so the motion converges in the membrane step. The number of points changes
//! ([`super::respace`]) only when the mean spacing leaves a band around its target.

use super::area::{area_weights, match_area, AreaLaw};
use super::geometry::{curvature_with, normals_with};
use super::pressure::pressure_from;
use super::redistribution::equalise;
use super::respace::respace;
use super::smoothing::implicit_smoothing;
use crate::physics::contour::Contour;
use serde::{Deserialize, Serialize};

/// The osmotic pressure a split membrane step's sub-steps move under ([`advance_limited`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SubstepPressure {
    /// Read afresh at each sub-step's points from the fields.
    Fresh,
    /// The step's first reading, carried with the points (read afresh only when the point count
    /// changes). The fields do not change during the step, and a growing cell's points move a
    /// small fraction of a site in one; a newborn's first steps move them farther, by up to a few
    /// sites, and carry a reading from where the step began.
    Carried,
}

/// Read-only parameters of the membrane motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mechanics {
    /// β = b/Δt of eq. 23, µm Pa⁻¹ s⁻¹.
    pub beta: f64,
    /// Standard deviation of the pressure smoothing along the contour, µm.
    pub smoothing_um: f64,
    /// Whether the osmotic pressure arrives smoothed (the band reading), so that only the
    /// mechanical pressure is smoothed here.
    pub osmotic_smoothed: bool,
    /// Whether the rigid translation is removed from the pressure-driven velocity.
    pub remove_translation: bool,
    /// Gain of the length-holding tension, µm² s⁻¹ per unit relative excess length.
    pub tension_gain: f64,
    /// Largest negative tension (stretch) applied when the length lags its target, µm² s⁻¹; 0 makes
    /// the length law one-sided (the prototype's).
    pub max_stretch: f64,
    /// Numerical bending of the implicit step, µm⁴ s⁻¹.
    pub numerical_bending: f64,
    /// How the enclosed area grows.
    pub area_law: AreaLaw,
    /// Lp of eq. 17, µm Pa⁻¹ s⁻¹ (water law).
    pub hydraulic_conductivity: f64,
    /// Relaxation time of the area towards its target, s (balanced law).
    pub area_feedback_s: f64,
    /// γ0, Pa µm.
    pub surface_tension: f64,
    /// κ_b, Pa µm³.
    pub bending: f64,
    /// c0 = 1/r0, µm⁻¹.
    pub spontaneous_curvature: f64,
    /// Spacing of the characteristic points, µm.
    pub marker_spacing: f64,
    /// Largest normal displacement of a point in one step, µm, before the step is split
    /// ([`advance_limited`]).
    pub max_displacement: f64,
    /// The osmotic pressure of a split step's sub-steps.
    pub substep_pressure: SubstepPressure,
}

/// A contour after one membrane step, with what drove it.
#[derive(Debug, Clone, PartialEq)]
pub struct Moved {
    pub contour: Contour,
    /// Tension applied, µm² s⁻¹.
    pub tension: f64,
    /// Outward normal velocity at the points of the contour before the move (pressure-driven part,
    /// area multiplier and tension), µm/s: the water flux entering there (eq. 16).
    pub water_flux: Vec<f64>,
    /// The contour whose points `water_flux` is given at, when the step was split: its last
    /// sub-step's start (else the contour before the step).
    pub flux_at: Option<Contour>,
}

/// The growth laws at one moment: the balanced law's A* and dA*/dt, and L*.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    pub area: f64,
    pub area_rate: f64,
    pub length: f64,
}

/// Removes from `v` its least-squares fit by a rigid translation, U·n.
fn remove_translation(v: &mut [f64], n: &[(f64, f64)]) {
    let (mut a, mut b, mut c, mut rx, mut ry) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&vk, &(nx, ny)) in v.iter().zip(n) {
        a += nx * nx;
        b += nx * ny;
        c += ny * ny;
        rx += vk * nx;
        ry += vk * ny;
    }
    let det = a * c - b * b;
    if det.abs() < 1e-300 {
        return;
    }
    let (ux, uy) = ((c * rx - b * ry) / det, (a * ry - b * rx) / det);
    for (vk, &(nx, ny)) in v.iter_mut().zip(n) {
        *vk -= ux * nx + uy * ny;
    }
}

/// The contour solver's step of `dt`: each point moves along its normal (`normal`, from
/// [`super::geometry::normals`]) with velocity `v` (µm s⁻¹, outward positive), then the tension
/// `tension` (µm² s⁻¹) and the bending `nu` (µm⁴ s⁻¹) act implicitly, the points are moved along
/// the curve to equal spacing ([`equalise`]), and the point count follows the length ([`respace`]).
pub fn evolve(
    c: &Contour,
    normal: &[(f64, f64)],
    v: &[f64],
    (tension, nu): (f64, f64),
    dt: f64,
    spacing: f64,
) -> Contour {
    let moved = Contour {
        x: (0..c.len()).map(|k| c.x[k] + dt * v[k] * normal[k].0).collect(),
        y: (0..c.len()).map(|k| c.y[k] + dt * v[k] * normal[k].1).collect(),
    };
    let l = moved.length();
    respace(equalise(implicit_smoothing(&moved, l, tension, nu, dt)), spacing)
}

/// One membrane step of `dt`: `contour` has nearly equally spaced points, `p_osm` the osmotic
/// pressure at its points (Pa), `area_target` and `area_rate` the balanced law's A* and dA*/dt,
/// `length_target` L*.
pub fn advance(
    contour: &Contour,
    p_osm: &[f64],
    area_target: f64,
    area_rate: f64,
    length_target: f64,
    dt: f64,
    m: &Mechanics,
) -> Moved {
    let targets = Targets { area: area_target, area_rate, length: length_target };
    Drive::at(contour, p_osm, targets, m).apply(contour, dt, m)
}

/// What moves the points of a contour in a membrane step (eq. 23), whatever the step's length:
/// the normals, curvatures and normal velocities at its points, the tension and the area rate.
struct Drive {
    normal: Vec<(f64, f64)>,
    kappa: Vec<f64>,
    /// v_k, µm/s: the pressure-driven part and λ1 (the tension acts in the implicit step).
    v: Vec<f64>,
    tension: f64,
    area: f64,
    /// The area rate the law wants, µm² s⁻¹.
    wanted: f64,
}

impl Drive {
    fn at(contour: &Contour, p_osm: &[f64], g: Targets, m: &Mechanics) -> Drive {
        let n = contour.len();
        let seg = contour.segment_lengths();
        let l: f64 = seg.iter().sum();
        let normal = normals_with(contour, &seg);
        let kappa = curvature_with(contour, &seg);
        let pressure = pressure_from(p_osm, &kappa, l / n as f64, m);
        let mean = pressure.iter().sum::<f64>() / n as f64;
        let mut v: Vec<f64> = pressure.iter().map(|p| m.beta * (p - mean)).collect();
        if m.remove_translation {
            remove_translation(&mut v, &normal);
        }

        let excess = (l - g.length) / g.length;
        let tension = (m.tension_gain * excess).max(-m.max_stretch);
        let area = contour.area();
        let wanted = match m.area_law {
            AreaLaw::Balanced => g.area_rate + (g.area - area) / m.area_feedback_s,
            AreaLaw::Water => m.hydraulic_conductivity * mean * l,
        };
        let weights = area_weights(contour, &normal);
        let flux: f64 = v.iter().zip(&weights).map(|(vk, wk)| vk * wk).sum();
        let lambda1 =
            (wanted - flux + std::f64::consts::TAU * tension) / weights.iter().sum::<f64>();
        v.iter_mut().for_each(|vk| *vk += lambda1);
        Drive { normal, kappa, v, tension, area, wanted }
    }

    /// The outward normal velocity at each point, tension included, µm/s (eq. 16's water flux).
    fn water_flux(&self) -> impl Iterator<Item = f64> + '_ {
        self.v.iter().zip(&self.kappa).map(|(vk, kk)| vk - self.tension * kk)
    }

    /// The step of `dt` from `contour`, the contour this drive was taken at.
    fn apply(&self, contour: &Contour, dt: f64, m: &Mechanics) -> Moved {
        let evolved = evolve(
            contour,
            &self.normal,
            &self.v,
            (self.tension, m.numerical_bending),
            dt,
            m.marker_spacing,
        );
        Moved {
            contour: match_area(evolved, self.area + dt * self.wanted),
            tension: self.tension,
            water_flux: self.water_flux().collect(),
            flux_at: None,
        }
    }
}

/// One membrane step of `dt` ([`advance`]) from `contour` with the osmotic pressure `p_osm` at its
/// points, split into n equal sub-steps when its velocities would move a point farther than
/// `m.max_displacement` in one: n = ⌈max|v| dt / max_displacement⌉, with the growth laws
/// (`targets`, at the time since the step began) taken afresh at each, and the osmotic pressure
/// (`osmotic`, at the sub-step's points) as `m.substep_pressure` says. The explicit velocities
/// are first-order accurate only while a step moves a point by a fraction of the spacing. A
/// newborn daughter breaks that in its first steps: the cut leaves two corners of ~90° and a
/// length up to w/L above its target, and the tension and area multiplier then move points at up
/// to ~110 µm/s, 44 spacings in one 0.1 s step (a growing cell stays below 0.06 of one). Steps
/// within the limit are taken as they are.
pub fn advance_limited(
    (contour, p_osm): (&Contour, &[f64]),
    osmotic: &dyn Fn(&Contour) -> Vec<f64>,
    targets: &dyn Fn(f64) -> Targets,
    dt: f64,
    m: &Mechanics,
) -> Moved {
    let step =
        |c: &Contour, p: &[f64], t: f64, h: f64| Drive::at(c, p, targets(t), m).apply(c, h, m);
    let first = Drive::at(contour, p_osm, targets(0.0), m);
    let reach = first.water_flux().fold(0.0f64, |r, v| r.max(v.abs())) * dt;
    if reach.is_nan() || reach <= m.max_displacement {
        return first.apply(contour, dt, m);
    }
    let n = (reach / m.max_displacement).ceil().min(MAX_SUBSTEPS);
    let h = dt / n;
    let (mut at, mut moved) = (contour.clone(), first.apply(contour, h, m));
    let mut p = p_osm.to_vec();
    for k in 1..n as usize {
        if m.substep_pressure == SubstepPressure::Fresh || moved.contour.len() != p.len() {
            p = osmotic(&moved.contour);
        }
        let next = step(&moved.contour, &p, k as f64 * h, h);
        at = std::mem::replace(&mut moved, next).contour;
    }
    Moved { flux_at: Some(at), ..moved }
}

/// The most sub-steps a membrane step is split into.
const MAX_SUBSTEPS: f64 = 4096.0;

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::physics::membrane::geometry::normals;
    use crate::testing::{max_nan, min_nan};

    pub(crate) fn mech() -> Mechanics {
        Mechanics {
            beta: 1.9e-7,
            smoothing_um: 0.4,
            osmotic_smoothed: false,
            remove_translation: true,
            tension_gain: 10.0,
            max_stretch: 0.0,
            numerical_bending: 0.0,
            area_law: AreaLaw::Balanced,
            hydraulic_conductivity: 4.1e-9,
            area_feedback_s: 5.0,
            surface_tension: 10.0,
            bending: 0.1,
            spontaneous_curvature: 1.0 / 6.0,
            marker_spacing: 0.25,
            max_displacement: f64::INFINITY,
            substep_pressure: SubstepPressure::Fresh,
        }
    }

    #[test]
    fn a_pressure_dipole_is_a_translation_and_is_removed() {
        let c = Contour::circle(0.3, 0.1, 2.0, 0.25);
        let n = normals(&c);
        let mut v: Vec<f64> = n.iter().map(|&(nx, ny)| 0.7 * nx - 0.2 * ny).collect();
        remove_translation(&mut v, &n);
        assert!(v.iter().all(|x| x.abs() < 1e-12));
    }

    #[test]
    fn the_area_law_is_met_exactly_and_uniform_pressure_moves_nothing_else() {
        let c = Contour::circle(0.0, 0.0, 1.75, 0.25);
        let (a, l) = (c.area(), c.length());
        let p = vec![2.4e6; c.len()];
        let m = Mechanics { numerical_bending: 0.001, ..mech() };
        let rate = 1e-3 * a;
        let moved = advance(&c, &p, a, rate, l, 0.1, &m);
        assert!(
            (moved.contour.area() - (a + 0.1 * rate)).abs() < 1e-9 * a,
            "area {} vs {}",
            moved.contour.area(),
            a + 0.1 * rate
        );
        let spread = |c: &Contour| {
            let r: Vec<f64> = c.x.iter().zip(&c.y).map(|(x, y)| x.hypot(*y)).collect();
            r.iter().cloned().fold(0.0, max_nan) - r.iter().cloned().fold(f64::INFINITY, min_nan)
        };
        assert!(
            spread(&moved.contour) < 1e-12,
            "still a circle: spread {}",
            spread(&moved.contour)
        );
    }

    /// The water flux reported at the points carries the step's area change (eq. 16): Σ Jw_k w_k
    /// over the area weights is dA/dt, for an elongated cell under a pressure dipole with the
    /// length running ahead of its target (so the tension is on).
    #[test]
    fn the_water_flux_integrates_to_the_area_change() {
        let pts: Vec<(f64, f64)> = (0..80)
            .map(|k| {
                let u = std::f64::consts::TAU * k as f64 / 80.0;
                (2.4 * u.cos(), 1.5 * u.sin())
            })
            .collect();
        let c = Contour::polygon(&pts);
        let (a, l) = (c.area(), c.length());
        let p: Vec<f64> = c.x.iter().map(|x| 2.4e6 + 4e5 * (x * x / 2.0 - 1.0)).collect();
        let moved = advance(&c, &p, a, 0.03, 0.97 * l, 0.1, &mech());
        assert!(moved.tension > 0.0);
        let w = area_weights(&c, &normals(&c));
        let carried: f64 = moved.water_flux.iter().zip(&w).map(|(j, wk)| j * wk).sum();
        let local: f64 = moved.water_flux.iter().zip(&w).map(|(j, wk)| (j * wk).abs()).sum();
        let rate = (moved.contour.area() - a) / 0.1;
        println!(
            "Σ Jw w = {carried:.5}, dA/dt = {rate:.5}, Σ|Jw w| = {local:.5}, tension {:.3}",
            moved.tension
        );
        assert!(
            (carried - rate).abs() < 0.02 * local,
            "Σ Jw w = {carried} against dA/dt = {rate} (Σ|Jw w| {local})"
        );
    }

    #[test]
    fn under_the_water_law_the_area_grows_by_lp_times_the_pressure_integral() {
        let c = Contour::circle(0.0, 0.0, 1.75, 0.25);
        let (a, l) = (c.area(), c.length());
        let m =
            Mechanics { area_law: AreaLaw::Water, surface_tension: 0.0, bending: 0.0, ..mech() };
        let (p, dt) = (4.5e5, 0.1);
        let moved = advance(&c, &vec![p; c.len()], 0.0, 0.0, l, dt, &m);
        let expected = a + dt * m.hydraulic_conductivity * p * l;
        assert!(
            (moved.contour.area() - expected).abs() < 1e-9 * a,
            "{} vs {expected}",
            moved.contour.area()
        );
    }

    /// The largest distance from a point of `a` to the polygon `b`, µm.
    fn distance(a: &Contour, b: &Contour) -> f64 {
        let to_b = |px: f64, py: f64| {
            b.segments()
                .map(|((x0, y0), (x1, y1))| {
                    let (tx, ty) = (x1 - x0, y1 - y0);
                    let s =
                        (((px - x0) * tx + (py - y0) * ty) / (tx * tx + ty * ty)).clamp(0.0, 1.0);
                    (x0 + s * tx - px).hypot(y0 + s * ty - py)
                })
                .fold(f64::INFINITY, min_nan)
        };
        a.x.iter().zip(&a.y).map(|(&x, &y)| to_b(x, y)).fold(0.0, max_nan)
    }

    /// A newborn daughter as the cut leaves it: a disc of radius 0.8 µm closed by a chord of 0.9 µm
    /// (two corners of about 70°), its length target the contour less the chord (the inherited
    /// membrane) and the default length gain. One 0.1 s step would move points by 3.7 µm. Split at
    /// the default limit (a quarter spacing) it lands 0.001 µm from the same step split sixteen
    /// times finer; unsplit, 0.075 µm. A step within the limit is the plain step, bit for bit.
    #[test]
    fn a_newborns_first_step_is_split_until_points_move_a_fraction_of_a_spacing() {
        let (r, w): (f64, f64) = (0.8, 0.9);
        let a0 = (0.5 * w / r).asin();
        let arc: Vec<(f64, f64)> = (0..=60)
            .map(|k| {
                let a = a0 + (std::f64::consts::TAU - 2.0 * a0) * k as f64 / 60.0;
                (r * a.cos(), r * a.sin())
            })
            .collect();
        let c = super::super::geometry::resample(&Contour::polygon(&arc), 0.25);
        let (a, l) = (c.area(), c.length());
        let m = Mechanics { tension_gain: 100.0, numerical_bending: 0.001, ..mech() };
        let p = vec![4e6; c.len()];
        let osmotic = |c: &Contour| vec![4e6; c.len()];
        let targets = |_: f64| Targets { area: a, area_rate: 0.0, length: l - w };
        let step = |limit: f64| {
            advance_limited(
                (&c, &p),
                &osmotic,
                &targets,
                0.1,
                &Mechanics { max_displacement: limit, ..m },
            )
        };
        let plain = step(f64::INFINITY);
        let reach = plain.water_flux.iter().fold(0.0f64, |x, v| max_nan(x, v.abs())) * 0.1;
        let (split, fine) = (step(0.25 * 0.25), step(0.25 * 0.25 / 16.0));
        let (off_split, off_plain) =
            (distance(&split.contour, &fine.contour), distance(&plain.contour, &fine.contour));
        println!("reach {reach:.3} µm; off the fine step: split {off_split:.4} µm, unsplit {off_plain:.3} µm");
        assert!(reach > 4.0 * 0.25, "the unsplit step moves points by {reach} µm");
        assert!(split.flux_at.is_some() && plain.flux_at.is_none());
        assert!(off_split < 0.005, "split step {off_split} µm off");
        assert!(off_plain > 10.0 * off_split, "unsplit step {off_plain} µm off");
        let circle = Contour::circle(0.0, 0.0, 1.75, 0.25);
        let (ca, cl) = (circle.area(), circle.length());
        let still = |_: f64| Targets { area: ca, area_rate: 1e-3 * ca, length: cl };
        let q = vec![2.4e6; circle.len()];
        let within = advance_limited(
            (&circle, &q),
            &osmotic,
            &still,
            0.1,
            &Mechanics { max_displacement: 0.0625, ..m },
        );
        assert_eq!(within, advance(&circle, &q, ca, 1e-3 * ca, cl, 0.1, &m));
    }

    /// A split step's sub-steps read the osmotic pressure at their own points (fresh) or carry
    /// the step's first reading (carried); under a uniform pressure both give the same contour.
    #[test]
    fn carried_substep_pressure_reads_the_fields_only_when_the_point_count_changes() {
        let c = Contour::circle(0.0, 0.0, 1.75, 0.25);
        let (ca, cl) = (c.area(), c.length());
        let p = vec![2.4e6; c.len()];
        let reads = std::cell::Cell::new(0);
        let osmotic = |c: &Contour| {
            reads.set(reads.get() + 1);
            vec![2.4e6; c.len()]
        };
        let grow = |_: f64| Targets { area: 1.2 * ca, area_rate: 0.0, length: 1.1 * cl };
        let run = |substep_pressure| {
            reads.set(0);
            let m = Mechanics { max_displacement: 0.0005, substep_pressure, ..mech() };
            (advance_limited((&c, &p), &osmotic, &grow, 0.1, &m), reads.get())
        };
        let (fresh, fresh_reads) = run(SubstepPressure::Fresh);
        let (carried, carried_reads) = run(SubstepPressure::Carried);
        assert!(fresh.flux_at.is_some() && fresh_reads >= 4, "{fresh_reads} reads");
        assert_eq!(fresh.contour.len(), c.len(), "no respacing in the step");
        assert_eq!(carried_reads, 0);
        assert_eq!(fresh.contour, carried.contour);
        // Under a pressure that varies along the points (a quadrupole, which pulls the cell
        // out along x), the two differ.
        let poles = |c: &Contour| c.x.iter().map(|x| 2.4e6 + 1e6 * x * x).collect::<Vec<f64>>();
        let p = poles(&c);
        let m =
            |substep_pressure| Mechanics { max_displacement: 0.0005, substep_pressure, ..mech() };
        let split = |sp| advance_limited((&c, &p), &poles, &grow, 0.1, &m(sp)).contour;
        assert_ne!(split(SubstepPressure::Fresh), split(SubstepPressure::Carried));
    }
}
