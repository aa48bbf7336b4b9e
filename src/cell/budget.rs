//! The mass budget: the amount each process moves, accumulated step by step, so that conservation
//! can be checked to round-off (docs/model.md §3). Interior amounts change only by supply,
//! conversion, degradation and membrane flux; diffusion only moves material between interior sites.

use crate::physics::fields::Fields;
use crate::physics::kernel::Coefficients;
use crate::physics::lattice::{Lattice, Masks};
use crate::physics::transport::Exchange;

/// A running sum with Neumaier compensation: adding many small step totals to a large total must
/// not bias the budget by the accumulator's rounding.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sum {
    sum: f64,
    compensation: f64,
}

impl Sum {
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.compensation +=
            if self.sum.abs() >= x.abs() { (self.sum - t) + x } else { (x - t) + self.sum };
        self.sum = t;
    }

    pub fn value(&self) -> f64 {
        self.sum + self.compensation
    }
}

/// Amounts (M·µm²) moved by each process since auditing began, per species.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Budget {
    pub supply: [Sum; 5],
    pub conversion: [Sum; 5],
    pub degradation: [Sum; 5],
    pub membrane: [Sum; 5],
    /// Chemical Langevin noise, after the clipping that keeps concentrations non-negative.
    pub noise: [Sum; 5],
}

impl Budget {
    /// Net change the processes account for, per species.
    pub fn net(&self) -> [f64; 5] {
        std::array::from_fn(|z| {
            let mut s = Sum::default();
            for part in
                [&self.supply, &self.conversion, &self.degradation, &self.membrane, &self.noise]
            {
                s.add(part[z].value());
            }
            s.value()
        })
    }

    /// Adds the amounts the kernel will move in one step of `dt` from `fields`, with the same
    /// terms.
    pub fn record_step(
        &mut self,
        lattice: &Lattice,
        masks: &Masks,
        ex: &Exchange,
        k: &Coefficients,
        dt: f64,
        fields: &Fields,
    ) {
        let mut step = [[0.0; 5]; 4];
        for i in (0..lattice.sites()).filter(|&i| masks.inside[i] > 0.0) {
            let c: [f64; 5] = std::array::from_fn(|z| fields.c[z][i]);
            let t = k.kinetics.terms(c);
            for z in 0..5 {
                step[0][z] += t.supply[z];
                step[1][z] += t.conversion[z];
                step[2][z] += t.degradation[z];
                step[3][z] += ex.inflow(z, i, k.bath[z], c[z]);
            }
        }
        let w = dt * lattice.dx * lattice.dx;
        for (part, sums) in
            [&mut self.supply, &mut self.conversion, &mut self.degradation, &mut self.membrane]
                .into_iter()
                .zip(step)
        {
            for (acc, s) in part.iter_mut().zip(sums) {
                acc.add(w * s);
            }
        }
    }
}

impl Budget {
    /// Adds amounts (M·µm²) moved by the Langevin noise.
    pub fn record_noise(&mut self, amounts: [f64; 5]) {
        for (acc, a) in self.noise.iter_mut().zip(amounts) {
            acc.add(a);
        }
    }
}
