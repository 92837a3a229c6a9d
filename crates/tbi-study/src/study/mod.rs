//! Study files and their expansion into jobs: the file as written (`spec`), its axes
//! (`axes`), the resolved study (`resolved`), job keys and seeds (`keys`), extension in
//! place (`extension`), the schedule (`schedule`), the designs of the random parameters
//! ([`design`]) and the bridge and train catalogues of a screen ([`catalogue`]); everything
//! else re-exported here.
//!
//! Parsed in two stages (like Dakota's study blocks): [`StudySpec`] is what the user wrote
//! (unknown fields rejected, with their path); [`Study`] is resolved: axes with their values,
//! grid points in grid order, and jobs with stable keys and seeds.
//!
//! * An axis is a dotted path into the case (`speed_m_s`, `track.random.class`, …) with a list
//!   of `values` (numbers, strings, objects — merged into what the base has there — or `null`
//!   to remove that part) or an inclusive `range` {from, to, step}, exact in decimal; or a
//!   `zip` of such axes whose values move together.
//! * The grid is the Cartesian product, first axis outermost.
//! * A grid point whose case has random roughness runs `samples` jobs; one without runs once.
//! * Sample i's roughness seed is derived from (study seed, i) alone (ChaCha8 stream i of the
//!   study seed), so the same sample has the same phases at every speed and class (common
//!   random numbers).
//! * A job's key is a hash of its parameters (path → value) and sample index, not of its
//!   position: adding a grid value leaves the other jobs' keys, seeds and results unchanged.

mod axes;
pub mod catalogue;
pub mod design;
mod extension;
mod keys;
mod resolved;
mod schedule;
mod spec;
#[cfg(test)]
mod tests;

pub use axes::*;
pub use extension::*;
pub use keys::*;
pub use resolved::*;
pub use schedule::*;
pub use spec::*;
