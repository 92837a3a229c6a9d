//! Vector lanes (`f64` × 4 on SSE2 pairs or AVX2, bit-identical) and the small dense LU
//! of the step loop: the primitives every layer above may use.

pub mod banded;
pub(crate) mod simd;
pub(crate) mod small_lu;
