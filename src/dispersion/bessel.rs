//! Bessel functions of the first kind and the zeros of their derivatives, for the eigenmodes of a
//! disc with zero-flux boundary: J_n(q r) cos(nθ) with J_n'(q R) = 0.

/// J_n(x) from Bessel's integral (1/2π) ∫₀^{2π} cos(nτ − x sin τ) dτ. The trapezoidal rule is
/// exponentially accurate for this periodic integrand; 256 nodes give round-off accuracy for x <
/// 60.
pub fn bessel_j(n: i32, x: f64) -> f64 {
    const NODES: usize = 256;
    let h = std::f64::consts::TAU / NODES as f64;
    (0..NODES)
        .map(|k| {
            let t = k as f64 * h;
            (f64::from(n) * t - x * t.sin()).cos()
        })
        .sum::<f64>()
        / NODES as f64
}

/// J_n'(x) = (J_{n−1}(x) − J_{n+1}(x)) / 2.
pub fn bessel_j_prime(n: i32, x: f64) -> f64 {
    0.5 * (bessel_j(n - 1, x) - bessel_j(n + 1, x))
}

/// The first `count` positive zeros j'_{n,m} of J_n', in increasing order. The scan starts at
/// √(n(n+2)), a lower bound of j'_{n,1} (Watson §15.3): below it J_n' ~ xⁿ⁻¹ falls under round-off,
/// and its sign, read from noise, would give spurious zeros near 0.
pub fn derivative_zeros(n: i32, count: usize) -> Vec<f64> {
    let f = |x| bessel_j_prime(n, x);
    let mut zeros = Vec::with_capacity(count);
    let step = 0.05;
    let mut a = f64::from(n * (n + 2)).sqrt().max(1e-3);
    while zeros.len() < count && a < 200.0 {
        let b = a + step;
        if f(a) * f(b) < 0.0 {
            zeros.push(super::bisect(|x| (f(x) > 0.0) == (f(a) > 0.0), a, b));
        }
        a = b;
    }
    zeros
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        // Abramowitz & Stegun, Table 9.1 and 9.5.
        assert!((bessel_j(0, 1.0) - 0.765_197_686_557_966_6).abs() < 1e-14);
        assert!((bessel_j(1, 2.5) - 0.497_094_102_464_274_4).abs() < 1e-14);
        let tabulated = [
            (0, 3.831_705_970),
            (1, 1.841_183_781),
            (2, 3.054_236_928),
            (3, 4.201_188_941),
            (4, 5.317_553_126),
            (5, 6.415_616_376),
            (6, 7.501_266_145),
            (7, 8.577_836_489),
            (8, 9.647_421_652),
        ];
        for (n, z) in tabulated {
            assert!((derivative_zeros(n, 1)[0] - z).abs() < 1e-8, "j'_{n},1");
        }
        assert!((derivative_zeros(1, 2)[1] - 5.331_442_774).abs() < 1e-8);
    }
}
