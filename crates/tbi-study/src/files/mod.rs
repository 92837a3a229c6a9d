//! What a results folder holds: the records format ([`records`]), the folder and its header
//! ([`results`]) and the columnar exports ([`export`]).

pub mod export;
pub mod records;
pub mod results;
