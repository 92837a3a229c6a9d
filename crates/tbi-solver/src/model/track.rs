//! Rail irregularities r(x) \[m\], positive = rail lower (a dip), with r′ and r″ analytic.
//!
//! * Random roughness by spectral representation (`docs/model.md`):
//!   r(x) = W(x) Σ_{k=1..N} a_k cos(2π n_k x + φ_k), n_k = n_min + (k − ½)Δn, Δn = (n_max − n_min)/N,
//!   φ_k uniform in [0, 2π) from a ChaCha8 stream seeded by `seed` (portable across platforms and
//!   versions), a_k = √(4 S(n_k) Δn) (paper) or √(2 S(n_k) Δn) (one-sided). The variance of the
//!   profile over x is Σ a_k²/2. W is a C² fade-in window (W = 10s³ − 15s⁴ + 6s⁵) over
//!   `fade_in_m` from the train's start position, so the train starts in static equilibrium and
//!   meets no jolt. The sum is tabulated once per job on a grid with r, r′, r″ at the nodes and
//!   evaluated by quintic Hermite interpolation (C², error ≈ (2π n_max h)⁶/46080 relative).
//! * Deterministic defects (paper Eqs. 29–32): r = ½ζ(1 − cos(2π(x − C)/η)) on \[C, C + η\],
//!   evaluated exactly; r″ jumps at both edges (events for the integrator).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::input::params::{
    DefectParams, MeasuredParams, RandomParams, Spectrum, TrackParams, FRA_US_K, FRA_US_OMEGA_C,
};
use crate::numeric::simd::{Baseline, Lanes};

/// Which side of a discontinuity a query is on (left = just before, right = just after, in x).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

/// Positional tolerance for deciding on which side of an edge a point lies \[m\].
pub const EDGE_TOL_M: f64 = 1e-9;

/// Is x inside \[a, b\], deciding points on an edge by `side`.
#[inline]
pub fn inside(x: f64, a: f64, b: f64, side: Side) -> bool {
    inside_within(x, a, b, side, EDGE_TOL_M)
}

/// [`inside`] with the edges `tol` wide.
pub fn inside_within(x: f64, a: f64, b: f64, side: Side, tol: f64) -> bool {
    if (x - a).abs() <= tol {
        side == Side::Right
    } else if (x - b).abs() <= tol {
        side == Side::Left
    } else {
        x > a && x < b
    }
}

impl Spectrum {
    /// S(n) \[m²/(cycle/m)\].
    pub fn psd(&self, n: f64) -> f64 {
        match *self {
            Spectrum::Fryba { a, n1, n2 } => {
                let n2sq = n * n;
                a * n2 * n2 * (n2sq + n1 * n1) / (n2sq * n2sq * (n2sq + n2 * n2))
            }
            Spectrum::FraUs { av_cm2_rad_m } => {
                let om = 2.0 * std::f64::consts::PI * n;
                let oc2 = FRA_US_OMEGA_C * FRA_US_OMEGA_C;
                let sv = FRA_US_K * av_cm2_rad_m * oc2 / (om * om * (om * om + oc2));
                2.0 * std::f64::consts::PI * 1e-4 * sv
            }
        }
    }
}

/// The harmonics of a random profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Harmonics {
    /// Amplitudes a_k \[m\].
    pub amplitude: Vec<f64>,
    /// Wavenumbers κ_k = 2π n_k \[rad/m\].
    pub wavenumber: Vec<f64>,
    /// Phases φ_k \[rad\].
    pub phase: Vec<f64>,
}

impl Harmonics {
    /// The harmonics of a random profile: band, count, convention and the seeded phase stream.
    pub fn new(spec: &RandomParams) -> Harmonics {
        let spectrum = spec.spectrum;
        let n = spec.harmonics;
        let dn = (spec.n_max_cycle_m - spec.n_min_cycle_m) / n as f64;
        let factor = spec.amplitude_psd_factor;
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        let mut h = Harmonics {
            amplitude: Vec::with_capacity(n),
            wavenumber: Vec::with_capacity(n),
            phase: Vec::with_capacity(n),
        };
        for k in 0..n {
            let nk = spec.n_min_cycle_m + (k as f64 + 0.5) * dn;
            h.amplitude.push((factor * spectrum.psd(nk) * dn).sqrt());
            h.wavenumber.push(2.0 * std::f64::consts::PI * nk);
            // 53-bit uniform in [0, 1): rand's `gen::<f64>` is value-stable across versions.
            let u: f64 = rng.gen();
            h.phase.push(2.0 * std::f64::consts::PI * u);
        }
        h
    }

    /// The theoretical variance of the profile, Σ a_k²/2 \[m²\].
    pub fn variance(&self) -> f64 {
        self.amplitude.iter().map(|a| 0.5 * a * a).sum()
    }

    /// Direct sum: (r, r′, r″) without window.
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        let (mut r, mut r1, mut r2) = (0.0, 0.0, 0.0);
        for k in 0..self.amplitude.len() {
            let (a, w) = (self.amplitude[k], self.wavenumber[k]);
            let (s, c) = libm::sincos(w * x + self.phase[k]);
            r += a * c;
            r1 -= a * w * s;
            r2 -= a * w * w * c;
        }
        (r, r1, r2)
    }
}

/// C² fade-in window W(s) = 10s³ − 15s⁴ + 6s⁵ on \[x0, x0 + len\], with derivatives in x.
fn window(x: f64, x0: f64, len: f64) -> (f64, f64, f64) {
    if len <= 0.0 {
        return if x >= x0 {
            (1.0, 0.0, 0.0)
        } else {
            (0.0, 0.0, 0.0)
        };
    }
    let s = (x - x0) / len;
    if s <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if s >= 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let w = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        let w1 = 30.0 * s * s * (1.0 - s) * (1.0 - s) / len;
        let w2 = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (len * len);
        (w, w1, w2)
    }
}

/// Random profile with fade-in, tabulated for fast evaluation.
#[derive(Debug, Clone)]
pub struct RandomProfile {
    pub harmonics: Harmonics,
    /// Start of the fade-in window \[m\].
    pub fade_start_m: f64,
    /// Fade-in length \[m\].
    pub fade_len_m: f64,
    x_lo: f64,
    /// 1/h and 1/h² of the grid spacing h (multiplications in the per-wheel evaluation, not divisions).
    inv_h: f64,
    inv_h2: f64,
    /// Quintic coefficients per interval (6 each), in the local t ∈ \[0, 1\].
    coef: Vec<[f64; 6]>,
}

impl RandomProfile {
    /// Profile with the fade-in starting at `fade_start_m`, tabulated over \[fade_start_m, x_hi\].
    pub fn new(harmonics: Harmonics, fade_start_m: f64, fade_len_m: f64, x_hi: f64) -> Self {
        let kmax = harmonics.wavenumber.iter().cloned().fold(0.0, f64::max);
        // h ≤ 0.1 m and ≤ λ_min/40: r″ interpolation error ≲ 1e-6 relative.
        let h = if kmax > 0.0 {
            0.1_f64.min(2.0 * std::f64::consts::PI / kmax / 40.0)
        } else {
            0.1
        };
        let x_lo = fade_start_m;
        let cells = (((x_hi - x_lo) / h).ceil() as usize).max(1);
        let mut p = RandomProfile {
            harmonics,
            fade_start_m,
            fade_len_m,
            x_lo,
            inv_h: 1.0 / h,
            inv_h2: 1.0 / (h * h),
            coef: Vec::new(),
        };
        // Node values of the sum, harmonics advanced by phasor rotation (four at a time).
        let nodes = cells + 1;
        let mut f = vec![[0.0f64; 3]; nodes];
        tabulate_fastest(&p.harmonics, x_lo, h, &mut f);
        for (i, node) in f.iter_mut().enumerate() {
            let x = x_lo + i as f64 * h;
            let (wv, w1, w2) = window(x, fade_start_m, fade_len_m);
            let (r, r1, r2) = (node[0], node[1], node[2]);
            *node = [wv * r, w1 * r + wv * r1, w2 * r + 2.0 * w1 * r1 + wv * r2];
        }
        p.coef = f
            .windows(2)
            .map(|pair| {
                let ([f0, d0, s0], [f1, d1, s1]) = (pair[0], pair[1]);
                let (d0, d1) = (d0 * h, d1 * h);
                let (s0, s1) = (s0 * h * h, s1 * h * h);
                let df = f1 - f0;
                [
                    f0,
                    d0,
                    0.5 * s0,
                    10.0 * df - (6.0 * d0 + 4.0 * d1) - 0.5 * (3.0 * s0 - s1),
                    -15.0 * df + (8.0 * d0 + 7.0 * d1) + 0.5 * (3.0 * s0 - 2.0 * s1),
                    6.0 * df - 3.0 * (d0 + d1) - 0.5 * (s0 - s1),
                ]
            })
            .collect();
        p
    }

    /// Windowed profile by the direct sum (reference; slow).
    pub fn eval_direct(&self, x: f64) -> (f64, f64, f64) {
        let (w, w1, w2) = window(x, self.fade_start_m, self.fade_len_m);
        if w == 0.0 && w1 == 0.0 && w2 == 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let (r, r1, r2) = self.harmonics.eval(x);
        (w * r, w1 * r + w * r1, w2 * r + 2.0 * w1 * r1 + w * r2)
    }

    /// Windowed profile (tabulated; direct sum outside the table).
    #[inline]
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        if x <= self.fade_start_m {
            return (0.0, 0.0, 0.0);
        }
        let u = (x - self.x_lo) * self.inv_h;
        let i = u.floor() as usize;
        if i >= self.coef.len() {
            return self.eval_direct(x);
        }
        let t = u - i as f64;
        let c = &self.coef[i];
        let p = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
        let p1 = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
        let p2 = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
        (p, p1 * self.inv_h, p2 * self.inv_h2)
    }
}

impl RandomProfile {
    /// Whether `other` is tabulated on the same grid and fades in from the same place (its
    /// table cells then cover the same x; only their coefficients differ).
    pub(crate) fn same_grid(&self, other: &RandomProfile) -> bool {
        self.fade_start_m == other.fade_start_m
            && self.x_lo == other.x_lo
            && self.inv_h == other.inv_h
            && self.inv_h2 == other.inv_h2
            && self.coef.len() == other.coef.len()
    }
}

/// The cells of four profiles on one grid ([`RandomProfile::same_grid`]) interleaved: cell i,
/// coefficient m, lane l at `[i][m][l]` (one contiguous read per cell for the four lanes); a
/// lane without a profile (None) gets zero cells, i.e. a zero rail.
pub(crate) fn interleave_cells(p: [Option<&RandomProfile>; 4]) -> Vec<[[f64; 4]; 6]> {
    let len = p.iter().flatten().map(|q| q.coef.len()).max().unwrap_or(0);
    (0..len)
        .map(|i| {
            std::array::from_fn(|m| std::array::from_fn(|l| p[l].map_or(0.0, |q| q.coef[i][m])))
        })
        .collect()
}

/// [`RandomProfile::eval`] of four profiles on the grid of `p0` at the same x, their cells
/// interleaved in `cells` ([`interleave_cells`]): each lane the same operations as `eval`.
/// None past the table (the caller evaluates lane by lane).
#[inline(always)]
pub(crate) fn eval_lanes<L: Lanes>(
    l: L,
    p0: &RandomProfile,
    cells: &[[[f64; 4]; 6]],
    x: f64,
) -> Option<[L::V; 3]> {
    if x <= p0.fade_start_m {
        return Some([l.zero(); 3]);
    }
    let u = (x - p0.x_lo) * p0.inv_h;
    let i = u.floor() as usize;
    let cell = cells.get(i)?;
    let t = u - i as f64;
    // (no closures here: they would not inherit the caller's target features)
    let mut c = [l.zero(); 6];
    for (c, v) in c.iter_mut().zip(cell) {
        *c = l.load(v);
    }
    let tv = l.splat(t);
    // p = c0 + t(c1 + t(c2 + t(c3 + t(c4 + t c5))))
    let mut pv = l.add(c[4], l.mul(tv, c[5]));
    pv = l.add(c[3], l.mul(tv, pv));
    pv = l.add(c[2], l.mul(tv, pv));
    pv = l.add(c[1], l.mul(tv, pv));
    pv = l.add(c[0], l.mul(tv, pv));
    // p1 = c1 + t(2c2 + t(3c3 + t(4c4 + (5t) c5)))
    let mut p1 = l.add(l.mul(l.splat(4.0), c[4]), l.mul(l.splat(t * 5.0), c[5]));
    p1 = l.add(l.mul(l.splat(3.0), c[3]), l.mul(tv, p1));
    p1 = l.add(l.mul(l.splat(2.0), c[2]), l.mul(tv, p1));
    p1 = l.add(c[1], l.mul(tv, p1));
    // p2 = 2c2 + t(6c3 + t(12c4 + (20t) c5))
    let mut p2 = l.add(l.mul(l.splat(12.0), c[4]), l.mul(l.splat(t * 20.0), c[5]));
    p2 = l.add(l.mul(l.splat(6.0), c[3]), l.mul(tv, p2));
    p2 = l.add(l.mul(l.splat(2.0), c[2]), l.mul(tv, p2));
    Some([
        pv,
        l.mul(p1, l.splat(p0.inv_h)),
        l.mul(p2, l.splat(p0.inv_h2)),
    ])
}

impl Track {
    /// Add the defects' (r, r′, r″) at x to the lanes of four whose `mask` is 1 (each such lane
    /// as [`Track::eval`] adds them: t·1 = t exactly; a lane whose mask is 0 gets a zero added).
    #[inline(always)]
    pub(crate) fn add_defects_lanes<L: Lanes>(
        &self,
        l: L,
        x: f64,
        side: Side,
        mask: L::V,
        out: &mut [L::V; 3],
    ) {
        for d in &self.defects {
            if let Some(t) = d.terms(x, side) {
                for (o, t) in out.iter_mut().zip(t) {
                    *o = l.add(*o, l.mul(l.splat(t), mask));
                }
            }
        }
    }
}

/// The sum (r, r′, r″) of the harmonics at the nodes x_lo + i h into `f`, on the widest lanes
/// the CPU has (the same bits on every width).
fn tabulate_fastest(hs: &Harmonics, x_lo: f64, h: f64, f: &mut [[f64; 3]]) {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = crate::numeric::simd::Avx::detect() {
        // SAFETY: the token proves the CPU has AVX2.
        return unsafe { tabulate_avx2(avx, hs, x_lo, h, f) };
    }
    tabulate(Baseline::default(), hs, x_lo, h, f);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn tabulate_avx2(
    l: crate::numeric::simd::Avx,
    hs: &Harmonics,
    x_lo: f64,
    h: f64,
    f: &mut [[f64; 3]],
) {
    tabulate(l, hs, x_lo, h, f);
}

/// [`tabulate_fastest`] on `l`: node by node, the harmonics four at a time, each harmonic's
/// (sin, cos) advanced by the rotation by w h and re-anchored every 256 nodes to keep the
/// round-off at machine level. Padding harmonics have zero amplitude.
#[inline(always)]
pub(crate) fn tabulate<L: Lanes>(l: L, hs: &Harmonics, x_lo: f64, h: f64, f: &mut [[f64; 3]]) {
    let nh = hs.amplitude.len();
    let np = nh.div_ceil(4) * 4;
    let pad = |v: &dyn Fn(usize) -> f64| -> Vec<f64> {
        (0..np).map(|k| if k < nh { v(k) } else { 0.0 }).collect()
    };
    let (a, w, ph) = (&hs.amplitude, &hs.wavenumber, &hs.phase);
    let amp = pad(&|k| a[k]);
    let aw = pad(&|k| a[k] * w[k]);
    let aw2 = pad(&|k| a[k] * w[k] * w[k]);
    let (mut ds, mut dc) = (vec![0.0; np], vec![1.0; np]);
    for k in 0..nh {
        (ds[k], dc[k]) = libm::sincos(w[k] * h);
    }
    let (mut s, mut c) = (vec![0.0; np], vec![0.0; np]);
    let blocks = |v: &[f64]| -> Vec<[f64; 4]> { v.as_chunks::<4>().0.to_vec() };
    let (amp, aw, aw2, ds, dc) = (
        blocks(&amp),
        blocks(&aw),
        blocks(&aw2),
        blocks(&ds),
        blocks(&dc),
    );
    let nb = np / 4;
    for (i, node) in f.iter_mut().enumerate() {
        if i % 256 == 0 {
            let x = x_lo + i as f64 * h;
            for k in 0..nh {
                (s[k], c[k]) = libm::sincos(w[k] * x + ph[k]);
            }
        }
        let (sb, cb) = (
            &mut s.as_chunks_mut::<4>().0[..nb],
            &mut c.as_chunks_mut::<4>().0[..nb],
        );
        let mut acc = [l.zero(); 3];
        for b in 0..nb {
            let (sv, cv) = (l.load(&sb[b]), l.load(&cb[b]));
            acc[0] = l.mul_add(acc[0], l.load(&amp[b]), cv);
            acc[1] = l.sub(acc[1], l.mul(l.load(&aw[b]), sv));
            acc[2] = l.sub(acc[2], l.mul(l.load(&aw2[b]), cv));
            let (dsv, dcv) = (l.load(&ds[b]), l.load(&dc[b]));
            l.store(l.add(l.mul(sv, dcv), l.mul(cv, dsv)), &mut sb[b]);
            l.store(l.sub(l.mul(cv, dcv), l.mul(sv, dsv)), &mut cb[b]);
        }
        *node = acc.map(|v| l.sum(v));
    }
}

impl DefectParams {
    /// The dip's (r, r′, r″) at x when x is on it (`side` deciding an edge).
    #[inline]
    fn terms(&self, x: f64, side: Side) -> Option<[f64; 3]> {
        inside(x, self.start_m, self.start_m + self.length_m, side).then(|| {
            let k = 2.0 * std::f64::consts::PI / self.length_m;
            let (s, c) = libm::sincos(k * (x - self.start_m));
            let h = 0.5 * self.depth_m;
            [h * (1.0 - c), h * k * s, h * k * k * c]
        })
    }

    #[inline]
    fn add(&self, x: f64, side: Side, out: &mut (f64, f64, f64)) {
        if let Some([r, r1, r2]) = self.terms(x, side) {
            out.0 += r;
            out.1 += r1;
            out.2 += r2;
        }
    }
}

/// [`Track::band_sigma_m`] of harmonics `h` faded in over (start, length), on \[x0, x1\]
/// (the batched integration calls it with a job's own harmonics, so both paths agree to the bit).
pub fn band_sigma_m(h: &Harmonics, fade: (f64, f64), range: (f64, f64), band: (f64, f64)) -> f64 {
    band_sigma_of_sum(&[(h, fade)], range, band)
}

/// The standard deviation on \[x0, x1\] of the sum of several faded harmonic sums, each
/// band-passed to \[λ_lo, λ_hi\] (a random and a measured level together).
pub fn band_sigma_of_sum(
    parts: &[(&Harmonics, (f64, f64))],
    (x0, x1): (f64, f64),
    (lambda_lo, lambda_hi): (f64, f64),
) -> f64 {
    let (k_lo, k_hi) = (
        2.0 * std::f64::consts::PI / lambda_hi,
        2.0 * std::f64::consts::PI / lambda_lo,
    );
    let cells = (((x1 - x0) / (lambda_lo / 20.0)).ceil() as usize).max(20);
    let dx = (x1 - x0) / cells as f64;
    // per part: the harmonics of the band, each as a phasor turned by e^{iκ dx} from point to
    // point
    struct Part<'a> {
        h: &'a Harmonics,
        fade: (f64, f64),
        band: Vec<usize>,
        z: Vec<(f64, f64)>,
        turn: Vec<(f64, f64)>,
    }
    let mut ps: Vec<Part> = parts
        .iter()
        .map(|&(h, fade)| {
            let band: Vec<usize> = (0..h.wavenumber.len())
                .filter(|&k| (k_lo..=k_hi).contains(&h.wavenumber[k]))
                .collect();
            let z = band
                .iter()
                .map(|&k| libm::sincos(h.wavenumber[k] * x0 + h.phase[k]))
                .map(|(s, c)| (c, s))
                .collect();
            let turn = band
                .iter()
                .map(|&k| libm::sincos(h.wavenumber[k] * dx))
                .map(|(s, c)| (c, s))
                .collect();
            Part {
                h,
                fade,
                band,
                z,
                turn,
            }
        })
        .collect();
    let (mut sum, mut sum_sq, mut weight) = (0.0, 0.0, 0.0);
    for i in 0..=cells {
        let x = x0 + i as f64 * dx;
        let mut r = 0.0;
        for p in ps.iter_mut() {
            r += p
                .band
                .iter()
                .zip(&p.z)
                .map(|(&k, &(c, _))| p.h.amplitude[k] * c)
                .sum::<f64>()
                * window(x, p.fade.0, p.fade.1).0;
            for (zk, &(tc, ts)) in p.z.iter_mut().zip(&p.turn) {
                *zk = (zk.0 * tc - zk.1 * ts, zk.0 * ts + zk.1 * tc);
            }
        }
        let w = if i == 0 || i == cells { 0.5 } else { 1.0 };
        (sum, sum_sq, weight) = (sum + w * r, sum_sq + w * r * r, weight + w);
    }
    let mean = sum / weight;
    (sum_sq / weight - mean * mean).max(0.0).sqrt()
}

/// The D1 wavelength band of the longitudinal level, EN 13848-1 (3 m < λ ≤ 25 m; recalled from
/// the standard, not read in it) \[m\].
pub const D1_WAVELENGTHS_M: (f64, f64) = (3.0, 25.0);

/// The rail profile the wheels follow.
#[derive(Debug, Clone, Default)]
pub struct Track {
    pub random: Option<RandomProfile>,
    /// A measured level, band-passed, as a sum of harmonics (faded in over its first metres).
    pub measured: Option<RandomProfile>,
    pub defects: Vec<DefectParams>,
}

/// out += the measured level at x (kept out of line: the batched integration inlines
/// [`Track::eval`] and never has a measured level).
#[inline(never)]
fn add_measured(m: &RandomProfile, x: f64, out: &mut (f64, f64, f64)) {
    let (r, r1, r2) = m.eval(x);
    *out = (out.0 + r, out.1 + r1, out.2 + r2);
}

/// The harmonics of a measured level in its band, with the record's first position and the
/// length it is tapered over at each end \[m\].
///
/// The record is cropped to the wheels' range `(x_lo, x_hi)` with 2 λ_max on each side (what
/// the record has of it), resampled by linear interpolation every h = min(λ_min/8, the median
/// spacing), its least-squares line removed, tapered over T = min(10 m, 5 % of its length) at
/// each end by the C² window 10s³ − 15s⁴ + 6s⁵, and transformed (a direct DFT of the N samples
/// at the harmonics k/(N h) whose wavelengths lie in \[λ_min, λ_max\]): z(x) = Σ_k a_k
/// cos(2π k (x − x₀)/(N h) + φ_k), an ideal band-pass of the record.
pub fn measured_harmonics(m: &MeasuredParams, (x_lo, x_hi): (f64, f64)) -> (Harmonics, f64, f64) {
    use std::f64::consts::PI;
    let margin = 2.0 * m.max_wavelength_m;
    let (from, to) = (
        (x_lo - margin).max(m.x_m[0]),
        (x_hi + margin).min(m.x_m[m.x_m.len() - 1]),
    );
    let mut gaps: Vec<f64> = m.x_m.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_by(f64::total_cmp);
    let median = gaps[gaps.len() / 2];
    let h = (m.min_wavelength_m / 8.0).min(median);
    let n = (((to - from) / h).floor() as usize).max(8);
    // linear interpolation at x₀ + j h
    let mut z = Vec::with_capacity(n);
    let mut i = 0;
    for j in 0..n {
        let x = from + j as f64 * h;
        while i + 2 < m.x_m.len() && m.x_m[i + 1] < x {
            i += 1;
        }
        let (xa, xb) = (m.x_m[i], m.x_m[i + 1]);
        let s = ((x - xa) / (xb - xa)).clamp(0.0, 1.0);
        z.push(m.z_m[i] + s * (m.z_m[i + 1] - m.z_m[i]));
    }
    // the least-squares line
    let nf = n as f64;
    let (mut sx, mut sz, mut sxx, mut sxz) = (0.0, 0.0, 0.0, 0.0);
    for (j, &v) in z.iter().enumerate() {
        let t = j as f64;
        sx += t;
        sz += v;
        sxx += t * t;
        sxz += t * v;
    }
    let slope = (nf * sxz - sx * sz) / (nf * sxx - sx * sx);
    let icpt = (sz - slope * sx) / nf;
    let len = nf * h;
    let taper = (10.0f64).min(0.05 * len);
    for (j, v) in z.iter_mut().enumerate() {
        let x = j as f64 * h;
        let w = window(x, 0.0, taper).0 * window(len - h - x, 0.0, taper).0;
        *v = (*v - (icpt + slope * j as f64)) * w;
    }
    // the harmonics of the band
    let (k_lo, k_hi) = (
        (len / m.max_wavelength_m).ceil().max(1.0) as usize,
        (len / m.min_wavelength_m).floor() as usize,
    );
    let mut out = Harmonics {
        amplitude: Vec::new(),
        wavenumber: Vec::new(),
        phase: Vec::new(),
    };
    for k in k_lo..=k_hi.min(n / 2 - 1) {
        // Σ z_j e^{−2πi k j/N}, the phasor turned sample by sample and reset every 64
        let (mut re, mut im) = (0.0, 0.0);
        let (ts, tc) = libm::sincos(-2.0 * PI * k as f64 / nf);
        let (mut c, mut s) = (1.0, 0.0);
        for (j, &v) in z.iter().enumerate() {
            if j % 64 == 0 {
                (s, c) = libm::sincos(-2.0 * PI * ((k * j) % n) as f64 / nf);
            }
            re += v * c;
            im += v * s;
            (c, s) = (c * tc - s * ts, c * ts + s * tc);
        }
        let (re, im) = (2.0 * re / nf, 2.0 * im / nf);
        let kappa = 2.0 * PI * k as f64 / len;
        out.amplitude.push(re.hypot(im));
        out.wavenumber.push(kappa);
        out.phase.push(libm::atan2(im, re) - kappa * from);
    }
    (out, from, taper)
}

impl Track {
    /// Build a track; `fade_start_m` is where the train's front axle starts, `x_hi` the
    /// largest position any wheel reaches.
    pub fn new(p: &TrackParams, fade_start_m: f64, x_hi: f64) -> Track {
        let random = p
            .roughness
            .random()
            .map(|r| RandomProfile::new(Harmonics::new(r), fade_start_m, r.fade_in_m, x_hi));
        // a measured level, like the random one, faded in from the front axle's start over the
        // lead-in (at most 20 m): the train starts on a level rail in static equilibrium
        let measured = p.measured.as_ref().map(|m| {
            let (h, _, _) = measured_harmonics(m, m.wheel_range_m);
            RandomProfile::new(
                h,
                fade_start_m,
                p.lead_in_m.min(crate::input::params::defaults::FADE_IN_M),
                x_hi,
            )
        });
        Track {
            random,
            measured,
            defects: p.defects.clone(),
        }
    }

    /// (r, r′, r″) at x, on `side` of any defect edge.
    #[inline(always)]
    pub fn eval(&self, x: f64, side: Side) -> (f64, f64, f64) {
        let mut out = match &self.random {
            Some(p) => p.eval(x),
            None => (0.0, 0.0, 0.0),
        };
        if let Some(m) = &self.measured {
            add_measured(m, x, &mut out);
        }
        for d in &self.defects {
            d.add(x, side, &mut out);
        }
        out
    }

    /// The standard deviation \[m\] over \[x0, x1\] of the random and measured profiles' harmonics whose
    /// wavelengths lie in \[λ_lo, λ_hi\] (EN 13848-1's D1 band of the longitudinal level is
    /// 3–25 m): an ideal band-pass of the harmonic sum (the standard's filter has finite
    /// slopes), with the fade-in window, sampled at 20 points per λ_lo at least and integrated by
    /// the trapezoidal rule; the mean over the interval removed. Defects are not part of it.
    /// None without a random or measured profile.
    pub fn band_sigma_m(&self, x0: f64, x1: f64, lambda_lo: f64, lambda_hi: f64) -> Option<f64> {
        let parts: Vec<(&Harmonics, (f64, f64))> = [&self.random, &self.measured]
            .into_iter()
            .flatten()
            .map(|p| (&p.harmonics, (p.fade_start_m, p.fade_len_m)))
            .collect();
        if parts.is_empty() {
            return None;
        }
        Some(band_sigma_of_sum(&parts, (x0, x1), (lambda_lo, lambda_hi)))
    }

    /// Positions where r″ is discontinuous (defect edges).
    pub fn edges(&self) -> Vec<f64> {
        self.defects
            .iter()
            .flat_map(|d| [d.start_m, d.start_m + d.length_m])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::simd::Portable;
    #[test]
    fn the_d1_band_deviation_of_a_long_track_is_the_band_integral_of_the_psd() {
        // over 20 km the deviation of the band-passed profile tends to √(½∫ f S(n) dn) over the
        // part of the D1 band (1/25 … 1/3 cycle/m) the profile has (its harmonics span
        // n_min … n_max, here 0.0233 … 0.131 cycle/m), f the amplitude convention: the integral
        // by Simpson's rule on the PSD itself (not on the harmonics); a_k = √(f S(n_k) Δn), so the
        // variance of the sum is Σ a_k²/2 → ½∫ f S dn
        let case: crate::input::case::Case =
            serde_json::from_str(r#"{"track": {"random": {"class": 4, "harmonics": 400}}}"#)
                .unwrap();
        let p = case.resolve().unwrap();
        let r = p.track.roughness.random().expect("a random profile");
        let (lo, hi) = D1_WAVELENGTHS_M;
        let sigma = band_sigma_m(&Harmonics::new(r), (-1.0, 0.0), (0.0, 20_000.0), (lo, hi));
        let (a, b) = (
            (1.0 / hi).max(r.n_min_cycle_m),
            (1.0 / lo).min(r.n_max_cycle_m),
        );
        let m = 20_000;
        let h = (b - a) / m as f64;
        let f = |n: f64| 0.5 * r.amplitude_psd_factor * r.spectrum.psd(n);
        let integral = (0..=m)
            .map(|i| {
                let w = if i == 0 || i == m {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(a + i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0;
        let rel = (sigma - integral.sqrt()).abs() / integral.sqrt();
        println!(
            "σ_D1 over 20 km {sigma:.4e} m, band integral {:.4e} m: {rel:.1e}",
            integral.sqrt()
        );
        // measured: 3.8e-3, a finite sample of the random phases (with 4 000 harmonics their
        // spacing is not resolved over 20 km, and the cross terms leave 3.3e-2)
        assert!(rel < 2e-2, "{rel}");
    }

    #[test]
    fn the_d1_band_deviation_takes_the_harmonics_of_the_band_only() {
        // harmonics of 10 m and 5 m (in the 3–25 m band), 50 m and 1 m (outside): over 40 m,
        // whole periods of both in-band ones, the deviation is √((a₁² + a₂²)/2) — the
        // out-of-band harmonics, however large, do not enter
        let harmonics = Harmonics {
            amplitude: vec![2e-3, 1e-3, 5e-3, 4e-3],
            wavenumber: [10.0, 5.0, 50.0, 1.0]
                .map(|l: f64| 2.0 * std::f64::consts::PI / l)
                .to_vec(),
            phase: vec![0.3, 1.1, 2.0, 0.7],
        };
        let track = Track {
            random: Some(RandomProfile::new(harmonics, -100.0, 0.0, 200.0)),
            measured: None,
            defects: Vec::new(),
        };
        let sigma = track
            .band_sigma_m(0.0, 40.0, 3.0, 25.0)
            .expect("a random profile");
        let exact = ((2e-3f64.powi(2) + 1e-3f64.powi(2)) / 2.0).sqrt();
        // measured: 2.2e-16 relative (the trapezoidal rule is exact for whole periods)
        assert!((sigma - exact).abs() < 1e-14 * exact, "{sigma} vs {exact}");
        assert_eq!(Track::default().band_sigma_m(0.0, 40.0, 3.0, 25.0), None);
    }

    /// The tabulated node sums on every lane width: the same bits, and the direct sum of the
    /// harmonics to round-off (181 harmonics: a partial last block of four).
    #[test]
    fn node_sums_equal_on_every_width_and_match_the_direct_sum() {
        let spec = crate::input::case::RandomSpec {
            class: Some(4),
            harmonics: Some(181),
            seed: Some(3),
            ..Default::default()
        };
        let track = crate::input::case::TrackSpec {
            random: Some(spec),
            ..Default::default()
        };
        let p = crate::input::case::Case {
            track,
            ..Default::default()
        }
        .resolve()
        .unwrap();
        let hs = Harmonics::new(p.track.roughness.random().unwrap());
        let (x_lo, h, nodes) = (-40.0, 0.1, 1300);
        let mut f = vec![[0.0; 3]; nodes];
        tabulate(Portable, &hs, x_lo, h, &mut f);
        // the largest each sum can be: Σ a, Σ a w, Σ a w²
        let bound = |p: i32| -> f64 {
            (0..181)
                .map(|k| hs.amplitude[k] * hs.wavenumber[k].powi(p))
                .sum()
        };
        let bounds = [bound(0), bound(1), bound(2)];
        let mut worst: f64 = 0.0;
        for (i, node) in f.iter().enumerate().step_by(7) {
            let (r, r1, r2) = hs.eval(x_lo + i as f64 * h);
            for (d, b) in [node[0] - r, node[1] - r1, node[2] - r2].iter().zip(bounds) {
                worst = worst.max(d.abs() / b);
            }
        }
        println!("tabulated node sums vs direct sum: max error {worst:.2e} of Σ a w^p");
        // measured 1.4e-15
        assert!(worst < 2e-14, "tabulated node sums vs direct: {worst:e}");
        let bits = |v: &[[f64; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        #[cfg(target_arch = "x86_64")]
        {
            let mut g = vec![[0.0; 3]; nodes];
            tabulate(crate::numeric::simd::Sse2, &hs, x_lo, h, &mut g);
            assert_eq!(bits(&f), bits(&g));
            match crate::numeric::simd::Avx::detect() {
                Some(avx) => {
                    let mut g = vec![[0.0; 3]; nodes];
                    tabulate(avx, &hs, x_lo, h, &mut g);
                    assert_eq!(bits(&f), bits(&g));
                    let mut g = vec![[0.0; 3]; nodes];
                    tabulate_fastest(&hs, x_lo, h, &mut g);
                    assert_eq!(bits(&f), bits(&g));
                }
                None => eprintln!("no AVX2 on this CPU: the AVX lanes are not compared"),
            }
        }
        let _ = bits;
    }
}
