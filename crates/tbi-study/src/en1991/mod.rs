//! `tbi en1991`: the dynamic analysis of EN 1991-2:2003 §6.4.6 for the bridge of a case, as a
//! study that tbi writes and runs like any other (resumable, shardable with
//! `tbi slurm DIR/en1991_study.json --out DIR`), then a verification sheet (`DIR/en1991.json`)
//! and its report section.
//!
//! What it does, clause by clause (docs/en1991.md):
//! * trains: HSLM-A1 … A10 (§6.4.6.1.1(3), Annex E; Table 6.4 asks all ten for continuous
//!   or complex structures, and they cover the single critical train of a simple span), plus
//!   every `--train` of the library;
//! * speeds (§6.4.6.2(1), (3)): from 40 m/s to the maximum design speed 1.2 V in equal steps of
//!   at most 5 km/h, with extra speeds at each train's resonances v = f₀ D / k (k = 1 … 6, D
//!   the train's regular load spacing, f₀ of each mass variant) and half a step either side;
//! * damping (§6.4.6.3.1): the lower limit of Table 6.6 for `--bridge-type` and the span, plus
//!   for moving-force models only the additional Δζ of Eq. (6.13) (L < 30 m; recalled, not
//!   read, see docs) — never for an interaction model, whose cars model the interaction;
//! * mass (§6.4.6.3.2): with `--mass-kg-m LOW,HIGH` both bounds with the stiffness unchanged;
//! * deck acceleration (§6.4.6.5(1), EN 1990 A2.4.4.2.1(4)P): the modes up to
//!   max(30 Hz, 1.5 f₁, f₃), limit 3.5 m/s² (ballasted) or 5 m/s² (direct fastening);
//! * φ'dyn = max y_dyn / y_stat − 1 per train and speed (§6.4.6.5(3), Eq. 6.14), with y_stat
//!   the maximum static mid-span deflection of the same train.
//!
//! [`setup`]: the analysis as a study; `sheet`: running it and the checks; `report`: the
//! sheet's report section.

mod report;
mod rough;
mod screen;
mod setup;
mod sheet;
mod statics;
#[cfg(test)]
mod tests;

use report::*;
pub use rough::*;
pub use screen::*;
pub use setup::*;
pub use sheet::*;
pub use statics::*;
