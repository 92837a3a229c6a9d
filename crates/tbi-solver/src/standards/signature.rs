//! Train signatures and the DER estimate of the resonant deck acceleration of a simply
//! supported span: the decomposition of the excitation at resonance behind the ERRI D214
//! report (ERRI D214/RP9, 1999) and EN 1991-2 Annex E, after Domínguez Barbero (2001); derived
//! again here from the first mode of the span, in our notation.
//!
//! **The residual vibration of one axle.** A force P crossing a simply supported span L at v
//! loads the first mode (φ = sin πx/L, modal mass M₁ = mL/2, frequency f₁) with P sin(Ωt),
//! Ω = πv/L, for T = L/v. Once it has left, the undamped mode vibrates freely with the
//! acceleration amplitude at mid-span (Duhamel's integral over [0, T])
//!
//! ```text
//! a₁ = (4P/(mL)) · A(K),   A(K) = | K/(1 − K²) · cos(π/(2K)) |,   K = λ/(2L), λ = v/f₁,
//! ```
//!
//! with A(1) = π/4 in the limit (the load period equal to twice the span).
//!
//! **The train.** The free vibrations left by axles k = 1 … i (positions x_k behind the first
//! axle) add with the phases 2πx_k/λ and decay by e^{−2πζ(x_i − x_k)/λ} between the k-th and
//! the i-th leaving the span; their amplitude after the i-th is |Σ_{k≤i} P_k e^{2πi x_k/λ}
//! e^{−2πζ(x_i − x_k)/λ}|, and the **signature** of the train is its largest value over i:
//!
//! ```text
//! G(λ) = max_i | Σ_{k≤i} P_k exp(2πi x_k/λ − 2πζ (x_i − x_k)/λ) |   [N].
//! ```
//!
//! **The estimate** of the largest mid-span acceleration at speed v: a ≈ (4/(mL)) A(K) G(λ).
//! It is a product of a bridge factor (span, mass, frequency) and a train factor (the
//! signature), the property that makes a screen of many trains on many bridges cheap; it
//! leaves out the forced response while the axles are on the span and the higher modes, so its
//! ratio to an exact passage is measured, not assumed (`tests/solver/signature.rs`).

/// The DER bridge factor A(K) = |K/(1 − K²) cos(π/(2K))|, K = λ/(2L) (π/4 at K = 1).
pub fn der_influence(span_m: f64, wavelength_m: f64) -> f64 {
    let k = wavelength_m / (2.0 * span_m);
    if (k - 1.0).abs() < 1e-6 {
        // the limit of the 0/0 at K = 1 (the factor's slope there is O(1): an error ≤ 1e-6)
        return std::f64::consts::FRAC_PI_4;
    }
    (k / (1.0 - k * k) * (std::f64::consts::PI / (2.0 * k)).cos()).abs()
}

/// The signature G(λ) \[N\] of axles (position behind the first \[m\], ascending; force \[N\])
/// for the wavelength λ and the damping ratio ζ.
pub fn signature_n(axles: &[(f64, f64)], wavelength_m: f64, zeta: f64) -> f64 {
    let (mut re, mut im) = (0.0f64, 0.0f64);
    let mut best = 0.0f64;
    let mut last = axles.first().map_or(0.0, |a| a.0);
    for &(x, p) in axles {
        let decay = (-2.0 * std::f64::consts::PI * zeta * (x - last) / wavelength_m).exp();
        let (s, c) = (2.0 * std::f64::consts::PI * x / wavelength_m).sin_cos();
        re = re * decay + p * c;
        im = im * decay + p * s;
        best = best.max(re.hypot(im));
        last = x;
    }
    best
}

/// A simply supported span for the DER estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DerSpan {
    pub span_m: f64,
    pub mass_per_length_kg_m: f64,
    pub first_frequency_hz: f64,
    pub damping_ratio: f64,
}

impl DerSpan {
    /// The estimate of the largest mid-span acceleration \[m/s²\] under `axles` at `speed_m_s`.
    pub fn acceleration_m_s2(&self, axles: &[(f64, f64)], speed_m_s: f64) -> f64 {
        let lambda = speed_m_s / self.first_frequency_hz;
        4.0 / (self.mass_per_length_kg_m * self.span_m)
            * der_influence(self.span_m, lambda)
            * signature_n(axles, lambda, self.damping_ratio)
    }

    /// The largest estimate over `speeds_m_s` and the speed where it occurs (the first of
    /// equal ones); (0, NaN) without speeds.
    pub fn max_acceleration(&self, axles: &[(f64, f64)], speeds_m_s: &[f64]) -> (f64, f64) {
        let mut best = (0.0, f64::NAN);
        for &v in speeds_m_s {
            let a = self.acceleration_m_s2(axles, v);
            if a > best.0 || best.1.is_nan() {
                best = (a, v);
            }
        }
        best
    }
}

/// The wavelengths in [`lo_m`, `hi_m`] where the signature G(λ, ζ) of `axles` has its largest
/// local maxima — at most `count` of them, each at least `share` of the largest G over the
/// range, in increasing order: the speeds v = f λ at which a mode of frequency f is excited
/// most, the resonances of a train without one regular load spacing (for a train of coaches of
/// length D they are D/k).
///
/// G is scanned on an even grid in 1/λ, where a regular train's peaks are evenly spaced and
/// have a width of about one over the train's length: the grid's step is an eighth of that,
/// and the grid reaches a step beyond either end so that a peak at an end is found. Each local
/// maximum of the grid is refined by golden-section search between its neighbours (to 1e-10
/// of the wavenumber). The axles may come in any order.
pub fn signature_peaks_m(
    axles: &[(f64, f64)],
    zeta: f64,
    (lo_m, hi_m): (f64, f64),
    count: usize,
    share: f64,
) -> Vec<f64> {
    if axles.len() < 2 || !(lo_m > 0.0 && hi_m > lo_m && hi_m.is_finite()) || count == 0 {
        return Vec::new();
    }
    let mut axles = axles.to_vec();
    axles.sort_by(|a, b| a.0.total_cmp(&b.0));
    let length = axles[axles.len() - 1].0 - axles[0].0;
    if length.is_nan() || length <= 0.0 {
        return Vec::new();
    }
    let (k_lo, k_hi) = (1.0 / hi_m, 1.0 / lo_m);
    let cells = (((k_hi - k_lo) * 8.0 * length).ceil() as usize).max(8);
    let dk = (k_hi - k_lo) / cells as f64;
    let g = |k: f64| signature_n(&axles, 1.0 / k, zeta);
    // one step beyond either end (not below a wavenumber of half the first step's)
    let at = |i: usize| (k_lo + dk * (i as f64 - 1.0)).max(0.5 * k_lo);
    let grid: Vec<f64> = (0..=cells + 2).map(|i| g(at(i))).collect();
    let largest = grid[1..=cells + 1].iter().cloned().fold(0.0, f64::max);
    let mut peaks: Vec<(f64, f64)> = Vec::new();
    for i in 1..=cells + 1 {
        if grid[i] >= grid[i - 1] && grid[i] > grid[i + 1] {
            // golden section on [k_{i−1}, k_{i+1}] for the largest G
            let r = 0.5 * (5f64.sqrt() - 1.0);
            let (mut a, mut b) = (at(i - 1), at(i + 1));
            let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
            let (mut gc, mut gd) = (g(c), g(d));
            while b - a > 1e-10 * a {
                if gc >= gd {
                    (b, d, gd) = (d, c, gc);
                    c = b - r * (b - a);
                    gc = g(c);
                } else {
                    (a, c, gc) = (c, d, gd);
                    d = a + r * (b - a);
                    gd = g(d);
                }
            }
            let k = 0.5 * (a + b);
            let gk = g(k);
            // (the refined point, unless the grid's own was higher)
            peaks.push(if gk >= grid[i] {
                (gk, 1.0 / k)
            } else {
                (grid[i], 1.0 / at(i))
            });
        }
    }
    let largest = peaks.iter().map(|p| p.0).fold(largest, f64::max);
    peaks.retain(|p| p.0 >= share * largest);
    peaks.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.total_cmp(&y.1)));
    peaks.truncate(count);
    let mut out: Vec<f64> = peaks.into_iter().map(|p| p.1).collect();
    out.sort_by(f64::total_cmp);
    out
}
