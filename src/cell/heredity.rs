//! Heredity (docs/model.md §7): a daughter inherits her mother's doubling time, changed at each
//! division by a seeded log-normal mutation, Td' = Td·e^(s·N(0, 1)). N comes from a hash of (run
//! seed, daughter id), so it depends on neither the thread nor the order in which cells run, and
//! draws nothing from the cell's own stream.

use crate::population::splitmix::unit_hash;

/// Salts that make the mutation's two uniforms independent of every other use of (seed, id).
const SALTS: [u64; 2] = [0x6865_7265_6469_7479, 0x6d75_7461_7469_6f6e];

/// The doubling time of the daughter `daughter_id` of a mother whose doubling time is `mother_s`,
/// under a mutation of log-standard deviation `sd`.
pub fn daughter_doubling_time(mother_s: f64, sd: f64, seed: u64, daughter_id: u64) -> f64 {
    if sd == 0.0 {
        return mother_s;
    }
    mother_s * (sd * standard_normal(seed, daughter_id)).exp()
}

/// A standard normal number from (seed, id), by Box-Muller.
fn standard_normal(seed: u64, id: u64) -> f64 {
    let u1 = 1.0 - unit_hash(seed ^ SALTS[0], id);
    let u2 = unit_hash(seed ^ SALTS[1], id);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_mutation_inherits_exactly() {
        assert_eq!(daughter_doubling_time(200.0, 0.0, 7, 12345), 200.0);
    }

    /// Over many daughters the log ratio has mean 0 and standard deviation s; the same (seed, id)
    /// gives the same value, another seed another.
    #[test]
    fn the_log_ratio_is_normal_with_the_given_sd() {
        let n = 20_000u64;
        let logs: Vec<f64> =
            (0..n).map(|id| (daughter_doubling_time(200.0, 0.1, 3, id) / 200.0).ln()).collect();
        let mean = logs.iter().sum::<f64>() / n as f64;
        let sd = (logs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        assert!(mean.abs() < 0.003, "{mean}");
        assert!((sd - 0.1).abs() < 0.003, "{sd}");
        let above = logs.iter().filter(|&&x| x > 0.196).count() as f64 / n as f64;
        assert!((above - 0.025).abs() < 0.005, "tail {above}");
        assert_eq!(
            daughter_doubling_time(200.0, 0.1, 3, 9),
            daughter_doubling_time(200.0, 0.1, 3, 9)
        );
        assert_ne!(
            daughter_doubling_time(200.0, 0.1, 3, 9),
            daughter_doubling_time(200.0, 0.1, 4, 9)
        );
    }
}
