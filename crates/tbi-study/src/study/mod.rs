//! What a study is: the study file as written and resolved, its axes, grid points, jobs with
//! their keys and seeds, extension and schedule ([`spec`], re-exported here), and the designs
//! of the random parameters ([`design`]).

pub mod design;
mod spec;

pub use spec::*;
