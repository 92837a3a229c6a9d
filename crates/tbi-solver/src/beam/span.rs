//! A prismatic span and how spans join: the data every bridge model shares (the analytic modes,
//! the finite elements, the resolved parameters).

use serde::{Deserialize, Serialize};

/// How the spans of a bridge join at the inner supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Continuity {
    /// A series of independent simply supported spans end to end (the rail is continuous;
    /// each span has its own modes).
    #[default]
    SimplySupported,
    /// One beam continuous over pinned supports at both ends and between the spans.
    Continuous,
}

/// One prismatic Euler–Bernoulli span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// Length L \[m\], > 0.
    pub length_m: f64,
    /// Flexural rigidity EI \[N·m²\], > 0.
    pub flexural_rigidity_n_m2: f64,
    /// Mass per length m \[kg/m\], > 0.
    pub mass_per_length_kg_m: f64,
}

/// ω_j = (jπ/L)² √(EI/m) of a simply supported span \[rad/s\].
pub fn sine_omega(span: &Span, j: usize) -> f64 {
    (j as f64 * std::f64::consts::PI / span.length_m).powi(2)
        * (span.flexural_rigidity_n_m2 / span.mass_per_length_kg_m).sqrt()
}

/// f_j = ω_j / 2π of a simply supported span \[Hz\].
pub fn sine_frequency_hz(span: &Span, j: usize) -> f64 {
    sine_omega(span, j) / (2.0 * std::f64::consts::PI)
}

/// Number of sine modes of a simply supported span with f_j ≤ f (relative tolerance 1e-12).
pub fn sine_modes_below(span: &Span, f_hz: f64) -> usize {
    let f1 = sine_frequency_hz(span, 1);
    ((f_hz * (1.0 + 1e-12) / f1).sqrt() + 1e-12).floor() as usize
}
