//! The physical processes of one protocell, one module each, and the lattice, fields and contour
//! they act on: reactions (eqs. 8-12), diffusion, membrane transport (eqs. 13, 18-19), osmotic
//! pressure (eqs. 17, 21), membrane mechanics and growth (eqs. 15-16, 20), remapping, division,
//! the fused kernel and chemical Langevin noise. Nothing here knows the configuration or the cell
//! pipeline.

pub mod contour;
pub mod diffusion;
pub mod division;
pub mod fields;
pub mod kernel;
pub mod lattice;
pub mod membrane;
pub mod noise;
pub mod observables;
pub mod osmosis;
pub mod reactions;
pub mod remap;
pub(crate) mod simd;
pub mod species;
pub mod transport;
pub mod xoshiro4;
pub mod ziggurat;
