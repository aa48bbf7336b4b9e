//! Reaction kinetics inside the vesicle (paper, eqs. 8-12).
//!
//! R1 + g1 → 2 g1 (k1), R2 + g2 → 2 g2 (k2), g1 + g2 → 2 g0 (k3), degradation of g1, g2, g0
//! (ρ1, ρ2, ρ3), and a uniform internal supply of R1 and R2 (R10, R20 of eq. 11, M/s).
//! Concentrations are ordered as [`crate::Species::ALL`]: [R1, R2, g1, g2, g0].

/// Rate constants in the form the kernel reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinetics {
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    pub rho1: f64,
    pub rho2: f64,
    pub rho3: f64,
    pub s1: f64,
    pub s2: f64,
}

/// The reaction rates split by origin, M/s, for the mass budget.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Terms {
    /// Internal supply (R10, R20).
    pub supply: [f64; 5],
    /// Autocatalysis and annihilation: conversion between species.
    pub conversion: [f64; 5],
    /// First-order degradation (ρ terms).
    pub degradation: [f64; 5],
}

impl Kinetics {
    /// Local reaction rates dc/dt of eqs. 8-12 at concentrations `c`, M/s.
    #[inline(always)]
    pub fn rates(&self, c: [f64; 5]) -> [f64; 5] {
        let [r1, r2, g1, g2, g0] = c;
        let a1 = self.k1 * r1 * g1;
        let a2 = self.k2 * r2 * g2;
        let ann = self.k3 * g1 * g2;
        [
            self.s1 - a1,
            self.s2 - a2,
            a1 - ann - self.rho1 * g1,
            a2 - ann - self.rho2 * g2,
            2.0 * ann - self.rho3 * g0,
        ]
    }

    /// The same rates, split into supply, conversion and degradation.
    pub fn terms(&self, c: [f64; 5]) -> Terms {
        let [r1, r2, g1, g2, g0] = c;
        let a1 = self.k1 * r1 * g1;
        let a2 = self.k2 * r2 * g2;
        let ann = self.k3 * g1 * g2;
        Terms {
            supply: [self.s1, self.s2, 0.0, 0.0, 0.0],
            conversion: [-a1, -a2, a1 - ann, a2 - ann, 2.0 * ann],
            degradation: [0.0, 0.0, -self.rho1 * g1, -self.rho2 * g2, -self.rho3 * g0],
        }
    }

    /// The eight reaction channels at `c`: (propensity, M/s; stoichiometry on [R1, R2, g1, g2,
    /// g0]): supply of R1 and R2, the two autocatalyses, annihilation, three degradations. Σ_j ν_j
    /// r_j is [`Kinetics::rates`] (tested); the chemical Langevin noise's covariance is
    /// Σ_j ν_j ν_jᵀ r_j dt/Ω (`noise::factor`).
    pub fn channels(&self, c: [f64; 5]) -> [(f64, [f64; 5]); 8] {
        let [r1, r2, g1, g2, g0] = c;
        [
            (self.s1, [1.0, 0.0, 0.0, 0.0, 0.0]),
            (self.s2, [0.0, 1.0, 0.0, 0.0, 0.0]),
            (self.k1 * r1 * g1, [-1.0, 0.0, 1.0, 0.0, 0.0]),
            (self.k2 * r2 * g2, [0.0, -1.0, 0.0, 1.0, 0.0]),
            (self.k3 * g1 * g2, [0.0, 0.0, -1.0, -1.0, 2.0]),
            (self.rho1 * g1, [0.0, 0.0, -1.0, 0.0, 0.0]),
            (self.rho2 * g2, [0.0, 0.0, 0.0, -1.0, 0.0]),
            (self.rho3 * g0, [0.0, 0.0, 0.0, 0.0, -1.0]),
        ]
    }

    /// Jacobian ∂(rate_i)/∂(c_j) at `c`.
    pub fn jacobian(&self, c: [f64; 5]) -> [[f64; 5]; 5] {
        let [r1, r2, g1, g2, _] = c;
        let (k1, k2, k3) = (self.k1, self.k2, self.k3);
        [
            [-k1 * g1, 0.0, -k1 * r1, 0.0, 0.0],
            [0.0, -k2 * g2, 0.0, -k2 * r2, 0.0],
            [k1 * g1, 0.0, k1 * r1 - k3 * g2 - self.rho1, -k3 * g1, 0.0],
            [0.0, k2 * g2, -k3 * g2, k2 * r2 - k3 * g1 - self.rho2, 0.0],
            [0.0, 0.0, 2.0 * k3 * g2, 2.0 * k3 * g1, -self.rho3],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table I.
    fn table_one() -> Kinetics {
        Kinetics { k1: 1.9, k2: 1.9, k3: 0.5, rho1: 0.1, rho2: 0.1, rho3: 0.1, s1: 0.2, s2: 0.2 }
    }

    #[test]
    fn split_terms_sum_to_rates() {
        let k = table_one();
        let c = [0.2, 0.15, 0.6, 0.4, 2.0];
        let t = k.terms(c);
        for (z, r) in k.rates(c).iter().enumerate() {
            let sum = t.supply[z] + t.conversion[z] + t.degradation[z];
            assert!((sum - r).abs() <= 1e-15 * r.abs().max(1.0), "species {z}: {sum} vs {r}");
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let k = table_one();
        let c = [0.2, 0.15, 0.6, 0.4, 2.0];
        let jac = k.jacobian(c);
        for j in 0..5 {
            let h = 1e-6;
            let (mut up, mut dn) = (c, c);
            up[j] += h;
            dn[j] -= h;
            let (ru, rd) = (k.rates(up), k.rates(dn));
            for i in 0..5 {
                let fd = (ru[i] - rd[i]) / (2.0 * h);
                assert!((fd - jac[i][j]).abs() < 1e-8, "J[{i}][{j}] = {} vs {fd}", jac[i][j]);
            }
        }
    }

    #[test]
    fn the_channels_drift_is_the_deterministic_rates() {
        let k = table_one();
        for c in
            [[0.2, 0.15, 0.6, 0.4, 2.0], [0.0, 1.0, 0.3, 0.0, 0.5], [0.19, 0.19, 0.54, 0.54, 2.92]]
        {
            let mut drift = [0.0; 5];
            for (rate, nu) in k.channels(c) {
                for z in 0..5 {
                    drift[z] += nu[z] * rate;
                }
            }
            for (z, r) in k.rates(c).iter().enumerate() {
                assert!(
                    (drift[z] - r).abs() <= 1e-15 * r.abs().max(1.0),
                    "species {z} at {c:?}: {} vs {r}",
                    drift[z]
                );
            }
        }
    }

    #[test]
    fn conversion_conserves_mass_of_reactants() {
        // Each reaction conserves molecules: R1 + g1 → 2 g1 and g1 + g2 → 2 g0.
        let t = table_one().terms([0.3, 0.1, 0.7, 0.2, 1.0]);
        assert!(t.conversion.iter().sum::<f64>().abs() < 1e-15);
    }
}
