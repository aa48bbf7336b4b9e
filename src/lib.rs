//! Turing protocells: vesicle self-reproduction through symmetry-breaking instabilities.
//!
//! A simulator of the model of J. Maciá and R. V. Solé. Each protocell is a 2D square lattice holding
//! five species (precursors R1, R2, morphogens g1, g2, waste g0) inside a closed membrane contour.
//! Equation numbers in the documentation are the paper's; `MODEL.md` (shared with this repository)
//! fixes the choices the paper leaves open.
//!
//! Layout: one module per physical process ([`reactions`], [`diffusion`], [`transport`],
//! [`osmosis`]), the lattice and its site classification ([`lattice`]), the membrane contour
//! ([`contour`]), the per-cell step pipeline ([`pipeline`]), linear stability ([`dispersion`]), typed
//! configuration ([`scenario`]) and the writers ([`output`]), which know nothing of physics.

#![deny(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]
// Per-species loops index several per-species arrays with one `z`; an iterator over one of them
// would hide the others.
#![allow(clippy::needless_range_loop)]

pub mod archive;
pub mod bench;
pub mod budget;
pub mod contour;
pub mod diffusion;
pub mod dispersion;
pub mod division;
pub mod error;
pub mod fate;
pub mod fields;
pub mod frames;
pub mod identity;
pub mod kernel;
pub mod lattice;
pub mod life;
pub mod lineage;
pub mod membrane;
pub mod merge;
pub mod noise;
pub mod observables;
pub mod osmosis;
pub mod output;
pub mod output_files;
pub mod physics;
pub mod pictures;
pub mod pipeline;
pub mod population;
pub mod reactions;
pub mod recorder;
pub mod records;
pub mod remap;
pub mod render;
pub mod reproduce;
pub mod run;
pub mod scenario;
pub mod share;
mod simd;
pub mod species;
pub mod splitmix;
pub mod stages;
pub mod stats;
pub mod sweep;
pub mod sweep_stats;
pub mod transport;

pub use error::{Error, ScenarioError};
pub use pipeline::Protocell;
pub use scenario::Scenario;
pub use species::{PerSpecies, Species};
