//! Reading user files with errors that name the file, the field and the value ([`input`]),
//! and writing results atomically ([`output`]).

pub mod input;
pub mod output;
