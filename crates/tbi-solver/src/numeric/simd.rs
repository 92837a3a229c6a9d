//! Four-lane vectors of f64 for the step loop's short kernels (n ≈ 20 modes, W ≈ 4 wheels).
//!
//! The compiler's vectoriser handles one dot product well but groups the lanes of a pass
//! with several accumulators across the accumulators instead of along the data, and chose
//! two-lane vectors even in the AVX2 build. The kernels are therefore written against
//! [`Lanes`], a vector of four doubles with exactly the operations they need, implemented
//! three times: AVX (one 256-bit register, chosen at run time), SSE2 (two 128-bit registers,
//! the x86-64 baseline) and plain arrays (other targets). All three do the same IEEE
//! operations lane by lane (no fused multiply-add, horizontal sums in one fixed order), so
//! the results are bit-identical whichever runs; `tests/solver/physics/structured.rs` checks that.
//!
//! A [`Lanes`] value is a token: [`Avx`] can only be obtained from [`Avx::detect`], on a CPU
//! that has AVX, which is what makes its safe methods sound.

/// A vector of four f64 lanes and its operations (see module docs).
pub trait Lanes: Copy {
    type V: Copy;
    fn load(self, s: &[f64; 4]) -> Self::V;
    fn store(self, v: Self::V, s: &mut [f64; 4]);
    fn splat(self, x: f64) -> Self::V;
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    fn to_array(self, v: Self::V) -> [f64; 4];
    /// The vector of four values.
    fn vector(self, a: [f64; 4]) -> Self::V;

    #[inline(always)]
    fn zero(self) -> Self::V {
        self.splat(0.0)
    }
    /// a + b·c (two roundings).
    #[inline(always)]
    fn mul_add(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V {
        self.add(a, self.mul(b, c))
    }
    /// (v₀ + v₂, v₁ + v₃).
    #[inline(always)]
    fn pair_sums(self, v: Self::V) -> (f64, f64) {
        let a = self.to_array(v);
        (a[0] + a[2], a[1] + a[3])
    }
    /// |v| lane by lane (the sign bit cleared, as `f64::abs`).
    #[inline(always)]
    fn abs(self, v: Self::V) -> Self::V {
        let a = self.to_array(v);
        self.vector([a[0].abs(), a[1].abs(), a[2].abs(), a[3].abs()])
    }
    /// Lane by lane: x where a > b, else y (false where either is NaN).
    #[inline(always)]
    fn select_gt(self, a: Self::V, b: Self::V, x: Self::V, y: Self::V) -> Self::V {
        let (a, b, x, y) = (
            self.to_array(a),
            self.to_array(b),
            self.to_array(x),
            self.to_array(y),
        );
        let pick = |i: usize| if a[i] > b[i] { x[i] } else { y[i] };
        self.vector([pick(0), pick(1), pick(2), pick(3)])
    }
    /// The larger of a and b lane by lane, as `a.max(b)` for numbers that are not NaN and
    /// not zeros of opposite signs (b where they are equal).
    #[inline(always)]
    fn max(self, a: Self::V, b: Self::V) -> Self::V {
        self.select_gt(a, b, a, b)
    }
    /// The smaller of a and b lane by lane (b where they are equal; as for [`Lanes::max`]).
    #[inline(always)]
    fn min(self, a: Self::V, b: Self::V) -> Self::V {
        self.select_gt(b, a, a, b)
    }
    /// (v₀ + v₂) + (v₁ + v₃): the order every kernel reduces its lanes in.
    #[inline(always)]
    fn sum(self, v: Self::V) -> f64 {
        let (e, o) = self.pair_sums(v);
        e + o
    }

    // Masks: a lane with every bit set is true, a lane of zero bits false.

    /// The mask of a > b lane by lane (false where either is NaN).
    #[inline(always)]
    fn gt(self, a: Self::V, b: Self::V) -> Self::V {
        let (a, b) = (self.to_array(a), self.to_array(b));
        self.vector(std::array::from_fn(|i| bool_lane(a[i] > b[i])))
    }
    /// !m & v, bit by bit (v where m is false, zero where it is true; with m = −0.0 in a lane,
    /// v's sign bit cleared there).
    #[inline(always)]
    fn and_not(self, m: Self::V, v: Self::V) -> Self::V {
        let (m, v) = (self.to_array(m), self.to_array(v));
        self.vector(std::array::from_fn(|i| {
            f64::from_bits(!m[i].to_bits() & v[i].to_bits())
        }))
    }
    /// a | b, bit by bit.
    #[inline(always)]
    fn or(self, a: Self::V, b: Self::V) -> Self::V {
        let (a, b) = (self.to_array(a), self.to_array(b));
        self.vector(std::array::from_fn(|i| {
            f64::from_bits(a[i].to_bits() | b[i].to_bits())
        }))
    }
    /// x where mask m is true, else y; m a mask (every lane all ones or all zeros: the lanes
    /// select on the sign bit, SSE2 bit by bit, which agree only for such masks).
    #[inline(always)]
    fn blend(self, m: Self::V, x: Self::V, y: Self::V) -> Self::V {
        let (m, x, y) = (self.to_array(m), self.to_array(x), self.to_array(y));
        self.vector(std::array::from_fn(|i| {
            if m[i].to_bits() >> 63 == 1 {
                x[i]
            } else {
                y[i]
            }
        }))
    }
    /// Whether any lane of mask m is true.
    #[inline(always)]
    fn any(self, m: Self::V) -> bool {
        self.to_array(m).iter().any(|x| x.to_bits() >> 63 == 1)
    }
}

/// A mask lane: every bit set for true.
#[inline(always)]
fn bool_lane(b: bool) -> f64 {
    f64::from_bits(if b { u64::MAX } else { 0 })
}

/// Plain arrays: any target.
#[derive(Debug, Clone, Copy, Default)]
#[cfg_attr(all(target_arch = "x86_64", not(test)), allow(dead_code))]
pub struct Portable;

impl Lanes for Portable {
    type V = [f64; 4];
    #[inline(always)]
    fn load(self, s: &[f64; 4]) -> [f64; 4] {
        *s
    }
    #[inline(always)]
    fn store(self, v: [f64; 4], s: &mut [f64; 4]) {
        *s = v;
    }
    #[inline(always)]
    fn splat(self, x: f64) -> [f64; 4] {
        [x; 4]
    }
    #[inline(always)]
    fn add(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
    }
    #[inline(always)]
    fn sub(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
    }
    #[inline(always)]
    fn mul(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]]
    }
    #[inline(always)]
    fn div(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] / b[0], a[1] / b[1], a[2] / b[2], a[3] / b[3]]
    }
    #[inline(always)]
    fn to_array(self, v: [f64; 4]) -> [f64; 4] {
        v
    }
    #[inline(always)]
    fn vector(self, a: [f64; 4]) -> [f64; 4] {
        a
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx, Sse2};

/// The lanes of the baseline build on this target.
#[cfg(target_arch = "x86_64")]
pub type Baseline = Sse2;
/// The lanes of the baseline build on this target.
#[cfg(not(target_arch = "x86_64"))]
pub type Baseline = Portable;

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Lanes;
    use std::arch::x86_64::*;

    /// Two SSE2 registers (SSE2 is part of x86-64).
    #[derive(Debug, Clone, Copy, Default)]
    pub struct Sse2;

    impl Lanes for Sse2 {
        type V = (__m128d, __m128d);
        #[inline(always)]
        fn load(self, s: &[f64; 4]) -> Self::V {
            // SAFETY: SSE2 is part of x86-64 (its ABI passes f64 in SSE registers); `s` has
            // four elements (unaligned loads).
            unsafe { (_mm_loadu_pd(s.as_ptr()), _mm_loadu_pd(s.as_ptr().add(2))) }
        }
        #[inline(always)]
        fn store(self, v: Self::V, s: &mut [f64; 4]) {
            // SAFETY: as in `load`.
            unsafe {
                _mm_storeu_pd(s.as_mut_ptr(), v.0);
                _mm_storeu_pd(s.as_mut_ptr().add(2), v.1);
            }
        }
        #[inline(always)]
        fn splat(self, x: f64) -> Self::V {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe { (_mm_set1_pd(x), _mm_set1_pd(x)) }
        }
        #[inline(always)]
        fn add(self, a: Self::V, b: Self::V) -> Self::V {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe { (_mm_add_pd(a.0, b.0), _mm_add_pd(a.1, b.1)) }
        }
        #[inline(always)]
        fn sub(self, a: Self::V, b: Self::V) -> Self::V {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe { (_mm_sub_pd(a.0, b.0), _mm_sub_pd(a.1, b.1)) }
        }
        #[inline(always)]
        fn mul(self, a: Self::V, b: Self::V) -> Self::V {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe { (_mm_mul_pd(a.0, b.0), _mm_mul_pd(a.1, b.1)) }
        }
        #[inline(always)]
        fn div(self, a: Self::V, b: Self::V) -> Self::V {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe { (_mm_div_pd(a.0, b.0), _mm_div_pd(a.1, b.1)) }
        }
        #[inline(always)]
        fn to_array(self, v: Self::V) -> [f64; 4] {
            let mut a = [0.0; 4];
            self.store(v, &mut a);
            a
        }
        #[inline(always)]
        fn vector(self, a: [f64; 4]) -> Self::V {
            self.load(&a)
        }
        #[inline(always)]
        fn pair_sums(self, v: Self::V) -> (f64, f64) {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe {
                let p = _mm_add_pd(v.0, v.1);
                (_mm_cvtsd_f64(p), _mm_cvtsd_f64(_mm_unpackhi_pd(p, p)))
            }
        }
        #[inline(always)]
        fn gt(self, a: Self::V, b: Self::V) -> Self::V {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe { (_mm_cmpgt_pd(a.0, b.0), _mm_cmpgt_pd(a.1, b.1)) }
        }
        #[inline(always)]
        fn and_not(self, m: Self::V, v: Self::V) -> Self::V {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe { (_mm_andnot_pd(m.0, v.0), _mm_andnot_pd(m.1, v.1)) }
        }
        #[inline(always)]
        fn or(self, a: Self::V, b: Self::V) -> Self::V {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe { (_mm_or_pd(a.0, b.0), _mm_or_pd(a.1, b.1)) }
        }
        #[inline(always)]
        fn blend(self, m: Self::V, x: Self::V, y: Self::V) -> Self::V {
            // SAFETY: SSE2 is baseline on x86-64 (no blendv there: and/andnot/or).
            unsafe {
                (
                    _mm_or_pd(_mm_and_pd(m.0, x.0), _mm_andnot_pd(m.0, y.0)),
                    _mm_or_pd(_mm_and_pd(m.1, x.1), _mm_andnot_pd(m.1, y.1)),
                )
            }
        }
        #[inline(always)]
        fn any(self, m: Self::V) -> bool {
            // SAFETY: SSE2 is baseline on x86-64.
            unsafe { _mm_movemask_pd(_mm_or_pd(m.0, m.1)) != 0 }
        }
    }

    /// One AVX register. Only [`Avx::detect`] makes one, so holding it proves the CPU has AVX.
    #[derive(Debug, Clone, Copy)]
    pub struct Avx(());

    impl Avx {
        /// The token, if this CPU has AVX2 (the step loop is compiled for AVX2).
        pub fn detect() -> Option<Avx> {
            std::arch::is_x86_feature_detected!("avx2").then(|| Avx(()))
        }
    }

    impl Lanes for Avx {
        type V = __m256d;
        #[inline(always)]
        fn load(self, s: &[f64; 4]) -> __m256d {
            // SAFETY: the token proves AVX; `s` has four elements (unaligned load).
            unsafe { _mm256_loadu_pd(s.as_ptr()) }
        }
        #[inline(always)]
        fn store(self, v: __m256d, s: &mut [f64; 4]) {
            // SAFETY: as in `load`.
            unsafe { _mm256_storeu_pd(s.as_mut_ptr(), v) }
        }
        #[inline(always)]
        fn splat(self, x: f64) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_set1_pd(x) }
        }
        #[inline(always)]
        fn add(self, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_add_pd(a, b) }
        }
        #[inline(always)]
        fn sub(self, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_sub_pd(a, b) }
        }
        #[inline(always)]
        fn mul(self, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_mul_pd(a, b) }
        }
        #[inline(always)]
        fn div(self, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_div_pd(a, b) }
        }
        #[inline(always)]
        fn to_array(self, v: __m256d) -> [f64; 4] {
            let mut a = [0.0; 4];
            self.store(v, &mut a);
            a
        }
        #[inline(always)]
        fn vector(self, a: [f64; 4]) -> __m256d {
            self.load(&a)
        }
        #[inline(always)]
        fn pair_sums(self, v: __m256d) -> (f64, f64) {
            // SAFETY: the token proves AVX.
            unsafe {
                let p = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
                (_mm_cvtsd_f64(p), _mm_cvtsd_f64(_mm_unpackhi_pd(p, p)))
            }
        }
        #[inline(always)]
        fn abs(self, v: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), v) }
        }
        #[inline(always)]
        fn select_gt(self, a: __m256d, b: __m256d, x: __m256d, y: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_blendv_pd(y, x, _mm256_cmp_pd::<_CMP_GT_OQ>(a, b)) }
        }
        #[inline(always)]
        fn gt(self, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(a, b) }
        }
        #[inline(always)]
        fn and_not(self, m: __m256d, v: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_andnot_pd(m, v) }
        }
        #[inline(always)]
        fn or(self, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_or_pd(a, b) }
        }
        #[inline(always)]
        fn blend(self, m: __m256d, x: __m256d, y: __m256d) -> __m256d {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_blendv_pd(y, x, m) }
        }
        #[inline(always)]
        fn any(self, m: __m256d) -> bool {
            // SAFETY: the token proves AVX.
            unsafe { _mm256_movemask_pd(m) != 0 }
        }
    }
}

/// Σ a_j b_j: four lanes over the blocks of four, reduced as [`Lanes::sum`], then the tail
/// in order.
#[inline(always)]
pub fn dot<L: Lanes>(l: L, a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = l.zero();
    for (x, y) in a.as_chunks::<4>().0.iter().zip(b.as_chunks::<4>().0.iter()) {
        acc = l.mul_add(acc, l.load(x), l.load(y));
    }
    let mut s = l.sum(acc);
    for j in n / 4 * 4..n {
        s += a[j] * b[j];
    }
    s
}

/// M dot products a·b_m in one pass over `a`, each exactly as [`dot`] computes it (all cut to
/// the shortest length; the callers pass rows of one length).
#[inline(always)]
pub fn dots<L: Lanes, const M: usize>(l: L, a: &[f64], b: [&[f64]; M]) -> [f64; M] {
    let n = b.iter().fold(a.len(), |n, x| n.min(x.len()));
    let (a, nb) = (&a[..n], n / 4);
    let ab = &a.as_chunks::<4>().0[..nb];
    // loops, not `b.map` / `acc.map`: the array maps are not inlined into the step
    let mut bb: [&[[f64; 4]]; M] = [&[]; M];
    for (r, x) in bb.iter_mut().zip(b) {
        *r = &x[..n].as_chunks::<4>().0[..nb];
    }
    let mut acc = [l.zero(); M];
    for k in 0..nb {
        let xv = l.load(&ab[k]);
        for m in 0..M {
            acc[m] = l.mul_add(acc[m], xv, l.load(&bb[m][k]));
        }
    }
    let mut out = [0.0; M];
    for (o, v) in out.iter_mut().zip(acc) {
        *o = l.sum(v);
    }
    for j in nb * 4..n {
        for m in 0..M {
            out[m] += a[j] * b[m][j];
        }
    }
    out
}

/// y ← y + a·x, element by element (blocks of four, then the tail).
#[inline(always)]
pub fn axpy<L: Lanes>(l: L, y: &mut [f64], a: f64, x: &[f64]) {
    let n = y.len().min(x.len());
    let (y, x) = (&mut y[..n], &x[..n]);
    let av = l.splat(a);
    for (yb, xb) in y
        .as_chunks_mut::<4>()
        .0
        .iter_mut()
        .zip(x.as_chunks::<4>().0.iter())
    {
        l.store(l.mul_add(l.load(yb), l.load(xb), av), yb);
    }
    for j in n / 4 * 4..n {
        y[j] += x[j] * a;
    }
}

/// out ← x ∘ d, element by element.
#[inline(always)]
pub fn scale_into<L: Lanes>(l: L, out: &mut [f64], x: &[f64], d: &[f64]) {
    let n = out.len().min(x.len()).min(d.len());
    let (out, x, d) = (&mut out[..n], &x[..n], &d[..n]);
    for ((ob, xb), db) in out
        .as_chunks_mut::<4>()
        .0
        .iter_mut()
        .zip(x.as_chunks::<4>().0.iter())
        .zip(d.as_chunks::<4>().0.iter())
    {
        l.store(l.mul(l.load(xb), l.load(db)), ob);
    }
    for j in n / 4 * 4..n {
        out[j] = x[j] * d[j];
    }
}

// Four jobs to a vector (the batched integration): lane l of every [f64; 4] is job l's.

/// Σ_j a_j b_j for every lane, with [`dot`]'s association: four accumulators
/// (index mod 4 from the start of the slices), summed (0 + 2) + (1 + 3), then the tail.
#[inline(always)]
pub(crate) fn ldot<L: Lanes>(l: L, a: &[f64], b: &[[f64; 4]]) -> L::V {
    let n = a.len().min(b.len());
    let nb = n / 4;
    let mut acc = [l.zero(); 4];
    for (ab, bb) in a[..nb * 4]
        .as_chunks::<4>()
        .0
        .iter()
        .zip(b[..nb * 4].as_chunks::<4>().0)
    {
        for r in 0..4 {
            acc[r] = l.mul_add(acc[r], l.splat(ab[r]), l.load(&bb[r]));
        }
    }
    let mut s = l.add(l.add(acc[0], acc[2]), l.add(acc[1], acc[3]));
    for j in nb * 4..n {
        s = l.add(s, l.mul(l.splat(a[j]), l.load(&b[j])));
    }
    s
}

/// Σ a_j b_j over the even and over the odd indices j for every lane, with the association of
/// the recorder's `lane_sums`: four accumulators, (0 + 2, 1 + 3), then the tail by parity.
#[inline(always)]
pub(crate) fn lane_sums<L: Lanes>(l: L, a: &[f64], b: &[[f64; 4]]) -> (L::V, L::V) {
    let n = a.len().min(b.len());
    let nb = n / 4;
    let mut acc = [l.zero(); 4];
    for (ab, bb) in a[..nb * 4]
        .as_chunks::<4>()
        .0
        .iter()
        .zip(b[..nb * 4].as_chunks::<4>().0)
    {
        for r in 0..4 {
            acc[r] = l.mul_add(acc[r], l.splat(ab[r]), l.load(&bb[r]));
        }
    }
    let (mut even, mut odd) = (l.add(acc[0], acc[2]), l.add(acc[1], acc[3]));
    for j in nb * 4..n {
        let t = l.mul(l.splat(a[j]), l.load(&b[j]));
        if j % 2 == 0 {
            even = l.add(even, t);
        } else {
            odd = l.add(odd, t);
        }
    }
    (even, odd)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kernels<L: Lanes>(l: L) -> Vec<f64> {
        let a: Vec<f64> = (0..23).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
        let b: Vec<f64> = (0..23).map(|i| (i as f64 * 1.91).cos() / 7.0).collect();
        let mut out = Vec::new();
        for n in 0..a.len() {
            out.push(dot(l, &a[..n], &b[..n]));
        }
        let (x, y) = (
            l.load(a[..4].try_into().unwrap()),
            l.load(b[3..7].try_into().unwrap()),
        );
        for v in [
            l.add(x, y),
            l.sub(x, y),
            l.mul(x, y),
            l.mul_add(x, y, x),
            l.splat(0.1),
            l.abs(l.sub(x, y)),
            l.max(x, y),
            l.min(x, y),
            l.select_gt(x, y, l.splat(1.0), l.splat(2.0)),
            l.max(l.abs(l.vector([-0.0, 0.0, -3.0, 1.0])), l.splat(0.0)),
            l.blend(l.gt(x, y), x, y),
            l.and_not(l.vector([-0.0, 0.0, -0.0, 0.0]), l.sub(y, x)),
            l.blend(l.or(l.gt(x, y), l.gt(y, l.splat(0.0))), y, l.splat(7.0)),
            l.and_not(l.gt(x, y), l.splat(1.0)),
        ] {
            out.extend(l.to_array(v));
            out.push(l.sum(v));
            let (e, o) = l.pair_sums(v);
            out.extend([e, o]);
        }
        let mut s = [0.0; 5];
        l.store(
            l.vector([1.0, 2.0, 3.0, 4.0]),
            (&mut s[1..]).try_into().unwrap(),
        );
        out.extend(s);
        for (a, b) in [(x, y), (y, x), (x, x)] {
            out.push(if l.any(l.gt(a, b)) { 1.0 } else { 0.0 });
        }
        for n in [0, 3, 4, 9, 23] {
            let [d0, d1, d2] = dots(l, &a[..n], [&b[..n], &a[..n], &b[..n]]);
            assert_eq!(
                [d0, d1, d2],
                [dot(l, &a[..n], &b[..n]), dot(l, &a[..n], &a[..n]), d0]
            );
            out.extend([d0, d1]);
            let mut y = b.clone();
            axpy(l, &mut y[..n], -3.7, &a);
            out.extend(&y);
            scale_into(l, &mut y[..n], &a, &b[1..]);
            out.extend(&y);
        }
        out
    }

    #[test]
    fn every_implementation_gives_the_same_bits() {
        let p = kernels(Portable);
        let direct: f64 = (0..5)
            .map(|i| (i as f64 * 0.37).sin() * 1e3 * ((i as f64 * 1.91).cos() / 7.0))
            .sum();
        assert!((p[5] - direct).abs() <= 1e-12 * direct.abs().max(1.0));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        #[cfg(target_arch = "x86_64")]
        {
            assert_eq!(bits(&p), bits(&kernels(Sse2)));
            match Avx::detect() {
                Some(avx) => assert_eq!(bits(&p), bits(&kernels(avx))),
                None => eprintln!("no AVX2 on this CPU: the AVX lanes are not compared"),
            }
        }
        let _ = bits;
    }
}
