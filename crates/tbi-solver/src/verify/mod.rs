//! Known answers: closed forms and benchmarks ([`reference`](mod@reference)) and the suite behind
//! `tbi validate` ([`verification`]).

pub mod reference;
pub mod verification;
