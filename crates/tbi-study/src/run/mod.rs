//! Running jobs: the parallel resumable runner ([`runner`]), adaptive rounds ([`adaptive`]) and
//! Slurm shards and merging ([`cluster`]). A finished run writes its summaries and report.

pub mod adaptive;
pub mod cluster;
pub mod runner;
