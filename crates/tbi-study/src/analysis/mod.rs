//! Statistics of the job records: per-point aggregation ([`stats`]), characteristic values and
//! rank correlation ([`extremes`]) and Sobol indices ([`sobol`]).

pub mod extremes;
pub mod sobol;
pub mod stats;
