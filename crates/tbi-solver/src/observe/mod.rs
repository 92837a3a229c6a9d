//! What a passage reports: the summary and history types, the one-job recorder and the lane
//! peaks ([`response`]), the comfort filters and levels ([`comfort`]) and the metric registry
//! ([`metrics`]). The observer never steps the system; the driver in [`crate::solve`] feeds it.

pub mod comfort;
pub mod metrics;
pub mod response;
