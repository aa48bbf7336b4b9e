//! The integration suite: one test binary (`cargo test --release`).

// Per-species loops index several arrays with one `z`.
#![allow(clippy::needless_range_loop)]

mod cli;
mod common;
mod conservation;
mod contour_solver;
mod crash_resume;
mod cycle;
mod diffusion;
mod disk_full;
mod dispersion;
mod docs;
mod faults;
mod heredity;
mod io_faults;
mod kills;
mod langevin;
mod linear_regime;
mod mcap_output;
mod mechanisms;
mod membrane_convergence;
mod patterns;
mod population;
mod relaxation;
mod report;
mod reproduce;
mod reproducibility;
mod run_cost;
mod run_outputs;
mod scenario_errors;
mod scenario_fuzz;
mod split;
mod stats;
mod sweep;
mod symmetry;
