//! The command line ([`cli`]: parsing and dispatch) and the commands it calls.

pub mod cli;
mod cluster;
mod export;
mod plan;
mod results;
mod screen;
mod simulate;
mod trains;
mod validate;

// every command, one function each, called by `cli` with parsed arguments: each returns the
// process exit code (0 ok, 1 some jobs or checks failed, 130 interrupted) or an error (exit 2:
// bad input or I/O)
pub use crate::run::runner::run_loaded;
pub use cluster::{merge, run_shard, slurm};
pub use export::{counted_keys, export};
pub use plan::plan;
pub use results::{paper, report, run_study, summarize, PAPER_STUDIES};
pub use screen::{screen_command, ScreenArgs, DEFAULT_MARGIN};
pub use simulate::simulate;
pub use trains::{library, library_train, trains, trains_check, trains_signature};
pub use validate::validate;
