//! The command line ([`cli`]: parsing and dispatch) and the commands it calls.

pub mod cli;
mod families;

pub use families::*;
