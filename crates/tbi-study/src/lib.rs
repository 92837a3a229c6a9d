//! # tbi-study — the tbi study runner
//!
//! Case and study files, expansion of a study grid into jobs, parallel resumable runs,
//! statistics, reports, and the `tbi` command line. Exit codes are a contract:
//! 0 success, 1 some jobs (or validation checks) failed, 2 bad input or I/O, 130 interrupted
//! (Ctrl-C; finished jobs kept, a re-run resumes).

// Layers, bottom to top (`ARCHITECTURE.md`; `tests/study/repo.rs` holds every module to them).
pub mod analysis;
pub mod commands;
pub mod en1991;
pub mod files;
pub mod io;
pub mod report;
pub mod run;
pub mod study;

// The module paths from before the grouping by layer (the Python binding and the tests use them).
pub use analysis::{extremes, sobol, stats};
pub use commands::cli;
pub use files::{export, records, results};
pub use io::{input, output};
pub use run::{adaptive, cluster, runner};
pub use study::design;
