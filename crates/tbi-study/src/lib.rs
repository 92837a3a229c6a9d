//! # tbi-study — the tbi study runner
//!
//! Case and study files, expansion of a study grid into jobs, parallel resumable runs,
//! statistics, reports, and the `tbi` command line. Exit codes are a contract:
//! 0 success, 1 some jobs (or validation checks) failed, 2 bad input or I/O, 130 interrupted
//! (Ctrl-C; finished jobs kept, a re-run resumes).

pub mod adaptive;
pub mod cli;
pub mod cluster;
pub mod commands;
pub mod design;
pub mod en1991;
pub mod export;
pub mod extremes;
pub mod input;
pub mod output;
pub mod records;
pub mod report;
pub mod results;
pub mod runner;
pub mod sobol;
pub mod stats;
pub mod study;
