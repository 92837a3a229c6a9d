//! Integration: the Newmark-β step ([`newmark`]) with its linear algebra (structured
//! elimination [`structured`], dense reference [`monolithic`]), the exact modal solver of
//! moving forces ([`exact_modal`]), the passage driver ([`driver`]: one job) and the lock-step
//! batch of lanes ([`batch`]).

pub mod batch;
pub mod contact;
pub mod driver;
pub mod exact_modal;
pub mod monolithic;
pub mod newmark;
pub mod structured;
pub mod track;

pub use driver::{
    critical_speeds_m_s, simulate, simulate_model, simulate_with, simulate_with_loads, uses_avx2,
    Method, Options, Outcome,
};
pub use exact_modal::LoadCache;
