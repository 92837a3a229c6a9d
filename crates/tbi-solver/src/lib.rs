//! # tbi-solver — train–bridge dynamic interaction, pure numerics
//!
//! An Euler–Bernoulli bridge by modal superposition (one simply supported span, a series of
//! simply supported spans, or a beam continuous over its supports), crossed at constant speed
//! by moving forces, moving masses, a sprung mass or a train of 10-DOF cars whose wheelsets stay
//! on the rail; rail irregularities (random by spectral representation, deterministic defects);
//! the coupled system integrated by Newmark-β. No threads, no files, no CLI.
//!
//! **Sign convention:** vertical displacements positive **downward** (deflection, wheel and body
//! motion, rail irregularity = a dip); pitch positive when the leading end moves down.
//!
//! ## The one-line call
//!
//! ```
//! let summary = tbi_solver::simulate(&tbi_solver::Case::at_speed(60.0)).unwrap();
//! assert!(summary.daf > 1.0);
//! ```
//!
//! ## Public surface
//! * [`Case`] ([`case`]) — the JSON schema as the user writes it, every field optional;
//!   [`Case::resolve`] checks it once and gives [`Params`] ([`params`]): plain resolved data,
//!   each field with its unit, range and default.
//! * [`simulate`] (`&Case` → [`Summary`]) and [`simulate_with`] (`&Params` + [`Options`] →
//!   [`Outcome`]: the summary and, when asked, the [`History`]).
//! * [`simulate_batch`] ([`batch`]) — passages that differ only in their random roughness
//!   integrated together in lock-step, each the same bits as [`simulate_with`] alone.
//! * [`Error`] = a [`ParamError`] (bad input, names the field) or a [`SolveError`] (the
//!   integration failed, says when).
//! * [`metrics`] — the registry of reported metrics (name, title, unit, accessor, limits) and
//!   the comfort limits with their sources; [`comfort`] — weighting filters and levels.
//! * [`reference`](mod@reference) — closed forms and benchmarks with known answers; [`verification`] — the
//!   suite behind `tbi validate`.
//!
//! The engine's modules (bridge, vehicle, track, model, kinematics, newmark, structured,
//! monolithic, statics) are public but hidden from these docs: the verification tests and
//! benchmarks reach into them, and they carry no stability promise. The SIMD lanes and the
//! small dense LU are private.
//!
//! # References
//! * Model, equations, conventions and parameters with their sources: `docs/model.md`,
//!   `docs/parameters.md` in the repository.
//! * L. Frýba, *Dynamics of Railway Bridges*, Thomas Telford, 1996 (FRA spectra, moving loads).
//! * Y.B. Yang, J.D. Yau, Y.S. Wu, *Vehicle–Bridge Interaction Dynamics*, World Scientific, 2004.
//! * N.M. Newmark, A method of computation for structural dynamics, J. Eng. Mech. 85 (1959).

pub mod error;

/// Vector lanes and the small dense LU of the step loop (private).
mod numeric;

#[doc(hidden)]
pub mod beam;
pub mod input;
#[doc(hidden)]
pub mod model;
pub mod observe;
pub mod solve;
pub mod standards;
pub mod verify;

// The public paths of the modules before they were grouped by layer: the Python binding, the
// study runner, the tests and the benchmarks use them.
#[doc(hidden)]
pub use beam::{continuous, fe_beam, span};
pub use input::{case, params, trains};
#[doc(hidden)]
pub use model::{bridge, kinematics, statics, track, track_layer, vehicle};
pub use observe::{comfort, metrics, response};
pub use solve::batch;
#[doc(hidden)]
pub use solve::{monolithic, newmark, structured};
pub use standards::{dynamic_factor, en1990, en1991, load_models, screening, signature};
pub use verify::{reference, verification};

pub use batch::simulate_batch;
pub use case::Case;
pub use error::{Error, ParamError, SolveError};
#[doc(hidden)]
pub use model::Model;
pub use params::Params;
pub use response::{History, Summary};
pub use solve::{
    critical_speeds_m_s, simulate, simulate_with, simulate_with_loads, LoadCache, Method, Options,
    Outcome,
};
#[doc(hidden)]
pub use solve::{simulate_model, uses_avx2};
