//! `tbi en1991`: the EN 1991-2 dynamic verification of a case as a study, and its sheet.

mod sheet;

pub use sheet::*;
