//! The moving membrane: mechanics (eqs. 20-23), growth laws (eqs. 15-16) and the stabilised motion
//! of the contour's characteristic points (docs/model.md §4).

pub mod area;
pub mod geometry;
pub mod growth;
pub mod motion;
pub mod pressure;
pub mod redistribution;
pub mod respace;
pub mod smoothing;
pub mod spline;

pub use growth::Growth;
pub use motion::{Mechanics, Moved};
