//! Vector lanes (`f64` × 4 on SSE2 pairs or AVX2, bit-identical), the small dense LU of the
//! step loop, banded Cholesky and the cubic Hermite basis: the primitives every layer above
//! may use.

pub mod banded;
pub(crate) mod simd;
pub(crate) mod small_lu;

/// The cubic Hermite shape functions at s = ξ/h ∈ \[0, 1\] of an interval of length h: the
/// weights of the value and the slope at ξ = 0 and of the value and the slope at ξ = h.
pub fn hermite(s: f64, h: f64) -> [f64; 4] {
    let (s2, s3) = (s * s, s * s * s);
    [
        1.0 - 3.0 * s2 + 2.0 * s3,
        h * (s - 2.0 * s2 + s3),
        3.0 * s2 - 2.0 * s3,
        h * (s3 - s2),
    ]
}

/// The derivatives d/dξ of [`hermite`]'s shape functions at s = ξ/h.
pub fn hermite_rates(s: f64, h: f64) -> [f64; 4] {
    let s2 = s * s;
    [
        6.0 * (s2 - s) / h,
        1.0 - 4.0 * s + 3.0 * s2,
        6.0 * (s - s2) / h,
        3.0 * s2 - 2.0 * s,
    ]
}
