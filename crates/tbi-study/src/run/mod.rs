//! Running jobs: the parallel resumable runner ([`runner`]), adaptive rounds ([`adaptive`]) and
//! Slurm shards and merging ([`cluster`]), and the two-stage compatibility screen of trains on
//! bridges ([`screen`]). A finished run writes its summaries and report.

pub mod adaptive;
pub mod cluster;
pub mod runner;
pub mod screen;
