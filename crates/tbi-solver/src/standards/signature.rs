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
