//! What a run keeps: the journal's index ([`archive`]), the recorder that commits finished lives
//! and checkpoints the outputs, the lineage tree, and the output files written from the journal.

pub mod archive;
pub mod lineage;
pub mod recorder;
pub mod tables;
pub mod write;
