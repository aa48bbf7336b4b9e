//! Linear stability of the homogeneous steady state inside the cell (the Turing analysis).
//!
//! A perturbation ∝ exp(iq·r + λt) of the homogeneous state grows at the eigenvalues of
//! J − D q², with J the reaction Jacobian (eqs. 8-12) and D the diagonal of diffusion coefficients.
//! In a disc of radius R with zero-flux boundary the admissible wavenumbers are q = j'_{n,m}/R.

pub mod bessel;

use nalgebra::Matrix5;
use serde::Serialize;

use crate::physics::reactions::Kinetics;
use crate::physics::species::PerSpecies;

/// The homogeneous steady state with both morphogens present: R10 = k1 R1 g1,
/// k1 R1 = ρ1 + k3 g2 (and likewise for species 2), 2 k3 g1 g2 = ρ3 g0. For Table I,
/// g1 = g2 = 0.540 M, R1 = R2 = 0.195 M. `None` when no such positive state exists.
pub fn steady_state(p: &Kinetics) -> Option<PerSpecies<f64>> {
    let (s1, s2) = (p.s1, p.s2);
    if [p.k1, p.k2, p.k3, p.rho3, s1, s2].iter().any(|&v| v <= 0.0) {
        return None;
    }
    // g2 from the g1 balance, then the residual of the g2 balance, as functions of g1.
    let g2_of = |g1: f64| (s1 / g1 - p.rho1) / p.k3;
    let residual = |g1: f64| g2_of(g1) * (p.k3 * g1 + p.rho2) - s2;
    let hi = if p.rho1 > 0.0 { s1 / p.rho1 } else { 1e6 };
    let grid: Vec<f64> = (0..=4000)
        .map(|k| hi * 10f64.powf(-9.0 * (1.0 - k as f64 / 4000.0)) * (1.0 - 1e-12))
        .collect();
    let roots = grid
        .windows(2)
        .filter(|w| residual(w[0]) * residual(w[1]) < 0.0)
        .map(|w| bisect(|g| (residual(g) > 0.0) == (residual(w[0]) > 0.0), w[0], w[1]));
    let g1 = roots
        .filter(|&g| g2_of(g) > 0.0)
        .max_by(|&a, &b| a.min(g2_of(a)).total_cmp(&b.min(g2_of(b))))?;
    let g2 = g2_of(g1);
    Some(PerSpecies::new(s1 / (p.k1 * g1), s2 / (p.k2 * g2), g1, g2, 2.0 * p.k3 * g1 * g2 / p.rho3))
}

/// Largest real part of the eigenvalues of J − D q², s⁻¹.
pub fn growth_rate(jacobian: &[[f64; 5]; 5], d: &[f64; 5], q: f64) -> f64 {
    let m = Matrix5::from_fn(|i, j| jacobian[i][j] - if i == j { d[i] * q * q } else { 0.0 });
    m.complex_eigenvalues().iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
}

/// One eigenmode J_n(q r) cos(nθ) of the zero-flux disc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DiscMode {
    pub n: u32,
    pub m: u32,
    /// Wavenumber j'_{n,m}/R, µm⁻¹.
    pub q_per_um: f64,
    pub rate_per_s: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModeIndex {
    pub n: u32,
    pub m: u32,
}

/// The result of `protocell dispersion`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Dispersion {
    pub steady_state: PerSpecies<f64>,
    /// Growth rate of the homogeneous mode (q = 0); negative for a Turing instability.
    pub homogeneous_rate_per_s: f64,
    /// [shortest, longest] unstable wavelength, µm; absent when no wavelength is unstable.
    pub band_um: Option<[f64; 2]>,
    pub fastest_wavelength_um: f64,
    pub fastest_rate_per_s: f64,
    pub disc_radius_um: f64,
    pub disc_modes: Vec<DiscMode>,
    pub disc_fastest: ModeIndex,
}

/// Modes listed per disc: n = 0..=MAX_N angular orders, MODES_PER_ORDER radial ones each.
const MAX_N: u32 = 8;
const MODES_PER_ORDER: usize = 3;

/// Linear stability of the steady state of `p` with diffusion coefficients `d` (µm²/s), and the
/// modes of a disc of radius `radius` (µm). `None` when there is no positive steady state.
pub fn analyse(p: &Kinetics, d: &PerSpecies<f64>, radius: f64) -> Option<Dispersion> {
    let state = steady_state(p)?;
    let jac = p.jacobian(state.to_array());
    let d = d.to_array();
    let rate = |q: f64| growth_rate(&jac, &d, q);

    // Scan wavelengths 0.1 µm to 10 mm on a log grid, then refine the band edges and the maximum.
    let qs: Vec<f64> = (0..=3000)
        .map(|k| std::f64::consts::TAU / 10f64.powf(-1.0 + 5.0 * k as f64 / 3000.0))
        .collect();
    let rates: Vec<f64> = qs.iter().map(|&q| rate(q)).collect();
    let best =
        (0..qs.len()).max_by(|&a, &b| rates[a].total_cmp(&rates[b])).expect("non-empty grid");
    let q_fast = golden_max(&rate, qs[(best + 1).min(qs.len() - 1)], qs[best.saturating_sub(1)]);
    let edge = |a: f64, b: f64| bisect(|q| rate(q) > 0.0, a, b);
    let band_um = (rate(q_fast) > 0.0).then(|| {
        let first = (0..qs.len()).rev().find(|&k| rates[k] > 0.0).unwrap_or(best);
        let last = (0..qs.len()).find(|&k| rates[k] > 0.0).unwrap_or(best);
        let q_lo = if first + 1 < qs.len() { edge(qs[first], qs[first + 1]) } else { 0.0 };
        let q_hi = if last > 0 { edge(qs[last], qs[last - 1]) } else { f64::INFINITY };
        [std::f64::consts::TAU / q_hi, std::f64::consts::TAU / q_lo]
    });

    let disc_modes: Vec<DiscMode> = (0..=MAX_N)
        .flat_map(|n| {
            bessel::derivative_zeros(n as i32, MODES_PER_ORDER)
                .into_iter()
                .enumerate()
                .map(move |(m, z)| (n, m, z))
        })
        .map(|(n, m, z)| DiscMode {
            n,
            m: m as u32 + 1,
            q_per_um: z / radius,
            rate_per_s: rate(z / radius),
        })
        .collect();
    let top =
        disc_modes.iter().max_by(|a, b| a.rate_per_s.total_cmp(&b.rate_per_s)).expect("modes");
    Some(Dispersion {
        steady_state: state,
        homogeneous_rate_per_s: rate(0.0),
        band_um,
        fastest_wavelength_um: std::f64::consts::TAU / q_fast,
        fastest_rate_per_s: rate(q_fast),
        disc_radius_um: radius,
        disc_fastest: ModeIndex { n: top.n, m: top.m },
        disc_modes,
    })
}

/// The boundary between `inside(a)` and its negation on [a, b] (either order), by bisection.
pub(crate) fn bisect(inside: impl Fn(f64) -> bool, mut a: f64, mut b: f64) -> f64 {
    let ia = inside(a);
    for _ in 0..100 {
        let mid = 0.5 * (a + b);
        if inside(mid) == ia {
            a = mid;
        } else {
            b = mid;
        }
    }
    0.5 * (a + b)
}

/// Maximum of a unimodal function on [a, b] by golden-section search.
fn golden_max(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}
