//! One protocell: its parameters (the one place configuration becomes physics), its step as a
//! pipeline of named stages, its mass budget, its fate, and its life as a schedulable task with
//! the rows it leaves.

pub mod budget;
pub mod fate;
pub mod heredity;
pub mod life;
pub mod mechanism;
pub mod parameters;
pub mod pipeline;
pub mod rows;
pub mod stages;
