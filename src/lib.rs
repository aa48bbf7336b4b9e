//! Turing protocells: vesicle self-reproduction through symmetry-breaking instabilities.
//!
//! A simulator of the model of J. Maciá and R. V. Solé. Each protocell is a 2D square lattice
//! holding five species (precursors R1, R2, morphogens g1, g2, waste g0) inside a closed membrane
//! contour. Equation numbers in the documentation are the paper's; `docs/model.md` fixes the
//! choices the paper leaves open.
//!
//! Layers, each importing only from those before it: [`error`]; the generic scheduler
//! ([`population`]); one module per physical process ([`physics`]); files and formats, which know
//! nothing of physics ([`output`]); linear stability ([`dispersion`]); typed configuration
//! ([`scenario`]); one protocell and its step pipeline ([`cell`]); what a run keeps ([`record`]);
//! and what a user asks for: runs, sweeps, statistics, benchmarks ([`study`]).

#![deny(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]
// Per-species loops index several per-species arrays with one `z`; an iterator over one of them
// would hide the others.
#![allow(clippy::needless_range_loop)]

pub mod cell;
pub mod dispersion;
pub mod error;
pub mod output;
pub mod physics;
pub mod population;
pub mod record;
pub mod scenario;
pub mod study;
#[doc(hidden)]
pub mod testing;

pub use cell::pipeline::Protocell;
pub use error::{Error, ScenarioError};
pub use physics::species::{PerSpecies, Species};
pub use scenario::Scenario;
