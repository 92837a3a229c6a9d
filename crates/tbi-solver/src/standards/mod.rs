//! Rules of the standards applied to resolved inputs (EN 1991-2 Annex E) and the train
//! signatures with the DER estimate of the resonant response (ERRI D214).

pub mod en1991;
pub mod signature;
