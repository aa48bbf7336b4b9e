//! What a user asks for: a run (and its resume), a sweep, lineage statistics and their report
//! page, a merge of split runs, a reproduction check and the benchmarks.

pub mod bench;
pub mod merge;
pub mod report;
pub mod reproduce;
pub mod request;
pub mod run;
pub mod stats;
pub mod sweep;
pub mod sweep_stats;
