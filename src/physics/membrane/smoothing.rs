//! The implicit part of the membrane step (docs/model.md §4): tension and a small numerical
//! bending, x_t = T x_ss − ν x_ssss, integrated by one backward-Euler step in Fourier space.

use std::collections::HashMap;
use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use crate::physics::contour::Contour;

/// A forward and an inverse FFT of one length.
type Plans = (Arc<dyn Fft<f64>>, Arc<dyn Fft<f64>>);

thread_local! {
    /// FFT plans by length, made once per thread (making one costs more than using it on a contour
    /// of ~100 points).
    static PLANS: std::cell::RefCell<HashMap<usize, Plans>> = std::cell::RefCell::new(HashMap::new());
}

/// The plans for length `n`, each made by a planner of its own: rustfft's planner builds a new
/// length on the lengths it has already planned, so a planner shared across lengths gives plans
/// (and round-off) that depend on which contours the thread has seen before, that is, on the
/// scheduling.
fn plans(n: usize) -> Plans {
    PLANS.with_borrow_mut(|cache| {
        cache
            .entry(n)
            .or_insert_with(|| {
                let mut planner = FftPlanner::new();
                (planner.plan_fft_forward(n), planner.plan_fft_inverse(n))
            })
            .clone()
    })
}

/// Implicit step of x_t = T x_ss − ν x_ssss on a uniformly sampled closed curve of length `l`.
pub fn implicit_smoothing(c: &Contour, l: f64, tension: f64, nu: f64, dt: f64) -> Contour {
    let n = c.len();
    let mut z: Vec<Complex<f64>> =
        c.x.iter().zip(&c.y).map(|(&x, &y)| Complex::new(x, y)).collect();
    let (forward, inverse) = plans(n);
    forward.process(&mut z);
    for (m, zm) in z.iter_mut().enumerate() {
        let freq = if m <= n / 2 { m as f64 } else { m as f64 - n as f64 };
        let k = std::f64::consts::TAU * freq / l;
        *zm /= (1.0 + dt * (tension * k * k + nu * k.powi(4))) * n as f64;
    }
    inverse.process(&mut z);
    Contour { x: z.iter().map(|v| v.re).collect(), y: z.iter().map(|v| v.im).collect() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn implicit_tension_shrinks_a_circle_at_rate_t_over_r() {
        let r = 2.0;
        let c = Contour::circle(0.0, 0.0, r, 0.25);
        let (t, dt) = (0.5, 0.01);
        let out = implicit_smoothing(&c, c.length(), t, 0.0, dt);
        let r1 = out.x.iter().zip(&out.y).map(|(x, y)| x.hypot(*y)).sum::<f64>() / out.len() as f64;
        // Mode 1 is damped by 1/(1 + dt T / r²): dr/dt = −T/r to first order.
        assert!(((r - r1) / dt - t / r).abs() < 0.01 * t / r, "{} vs {}", (r - r1) / dt, t / r);
    }

    /// A wavy contour of `n` points.
    fn wavy(n: usize) -> Contour {
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                let r = 10.0 + 0.3 * (7.0 * a).sin() + 0.01 * (k as f64 * 0.37).cos();
                (r * a.cos(), r * a.sin())
            })
            .collect();
        Contour::polygon(&pts)
    }

    fn smoothed(n: usize) -> Contour {
        let c = wavy(n);
        implicit_smoothing(&c, c.length(), 0.5, 1e-3, 0.05)
    }

    /// The step of a contour is the same bit for bit on a thread that has smoothed contours of
    /// every other length before as on a fresh thread: a giant cell's contour (several hundred
    /// points) must not depend on which cells its worker ran before. With one planner shared by
    /// all lengths, 16 of the lengths 16-599 differ (389, 391, 403, ...).
    #[test]
    fn the_step_does_not_depend_on_the_lengths_the_thread_planned_before() {
        let lengths = 16..600;
        let warm: Vec<Contour> =
            std::thread::spawn(move || lengths.map(smoothed).collect()).join().unwrap();
        for (n, w) in (16..600).zip(warm) {
            let fresh = std::thread::spawn(move || smoothed(n)).join().unwrap();
            let bits =
                |c: &Contour| c.x.iter().chain(&c.y).map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&w), bits(&fresh), "{n} points");
        }
    }
}
