//! Rules of the standards applied to resolved inputs (EN 1991-2 Annex E).

pub mod en1991;
