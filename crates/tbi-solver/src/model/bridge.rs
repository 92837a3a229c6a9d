//! The bridge by modal superposition: one simply supported span, a series of simply supported
//! spans end to end, or a beam continuous over pinned supports.
//!
//! w(x,t) = Σ_j φ_j(x) q_j(t); with the modal mass M_j = ∫ m φ_j² dx each mode obeys
//!
//! M_j (q̈_j + 2ξ_j ω_j q̇_j + ω_j² q_j) = Σ_k φ_j(x_k) N_k,
//!
//! N_k the downward contact force of wheel k on the bridge. Displacements positive downward.
//!
//! * **Simply supported spans** (one, or a series): the modes of span s are the sines
//!   φ_j(x) = sin(jπ(x − a_s)/L_s) on the span and zero elsewhere, ω_j = (jπ/L_s)² √(EI_s/m_s),
//!   M_j = m_s L_s/2; modes ordered span by span, each span's by frequency.
//! * **Continuous beam**: the exact modes of prismatic spans joined by continuity of deflection
//!   (zero at every support), slope and moment ([`crate::beam::continuous`]: the dynamic stiffness on
//!   the support rotations, the Wittrick–Williams count so that no mode is missed), each shape
//!   scaled to a largest |φ| of 1 at its knots (positive). The time integration reads φ, φ′ and φ″ from a
//!   table: the exact values at knots of spacing h with λ_max h ≤ [`KNOT_STEP`] (λ the span's
//!   largest wavenumber), interpolated by quintic Hermite polynomials, which keep φ, φ′ and φ″
//!   continuous (the wheel force has no jumps at knots). Interpolation error (measured in the
//!   tests, per unit of each quantity's largest value in the mode, 20 modes of two and of
//!   three spans): φ 1.6e-9, φ′ 2.8e-8, φ″ 8.2e-7.

use std::ops::Range;

use nalgebra::Vector4;

use crate::beam::continuous::{exact_modes, lambda, table_cells, ContinuousBeam};
use crate::beam::span::{sine_frequency_hz, sine_omega, Continuity};
use crate::input::params::{BridgeDamping, BridgeParams};

pub use crate::beam::continuous::KNOT_STEP;

/// One span of the bridge.
#[derive(Debug, Clone)]
pub struct BridgeSpan {
    /// Left support from the bridge's left end \[m\].
    pub start_m: f64,
    pub length_m: f64,
    /// EI \[N·m²\] and m \[kg/m\].
    pub ei_n_m2: f64,
    pub mass_per_length_kg_m: f64,
    /// The modes that move this span (a series: its own; a continuous beam: all).
    pub modes: Range<usize>,
    /// Interior points where the deck acceleration is tracked \[m, from the bridge's left end\].
    pub deck_points_m: Vec<f64>,
    /// Cutoff of the EN 1990 deck acceleration over this span \[Hz\].
    pub deck_cutoff_hz: f64,
}

impl BridgeSpan {
    /// Mid-span position from the bridge's left end \[m\].
    pub fn midspan_m(&self) -> f64 {
        self.start_m + 0.5 * self.length_m
    }
    /// Right support \[m\].
    pub fn end_m(&self) -> f64 {
        self.start_m + self.length_m
    }
}

/// Tabulated mode shapes: per span, knots x_i = a_s + i h_s; at each knot the exact φ, φ′ and
/// φ″ of every mode, knot-major (`data\[(knot · 3 + d) · n + j\]`, d = 0, 1, 2 the derivative).
#[derive(Debug, Clone, PartialEq)]
struct ShapeTable {
    n: usize,
    /// (first knot, cells, h) of every span.
    spans: Vec<(usize, usize, f64)>,
    data: Vec<f64>,
    /// The factor from the exact shape of [`ContinuousBeam::mode_shape`] to the tabulated one
    /// (read by the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    scale: Vec<f64>,
}

/// How the mode shapes are evaluated.
#[derive(Debug, Clone, PartialEq)]
enum Shapes {
    /// Sines of each span.
    Sines,
    /// Tabulated (continuous beam).
    Table(ShapeTable),
}

/// Modal properties of the bridge.
#[derive(Debug, Clone)]
pub struct Bridge {
    pub spans: Vec<BridgeSpan>,
    /// Sum of the spans \[m\].
    pub length_m: f64,
    pub continuity: Continuity,
    /// Modal masses M_j = ∫ m φ_j² dx \[kg\].
    pub modal_mass_kg: Vec<f64>,
    /// Circular frequencies ω_j \[rad/s\].
    pub omega: Vec<f64>,
    /// Damping ratios ξ_j.
    pub xi: Vec<f64>,
    /// Modes kept in the EN 1990 deck acceleration of the span they belong to (f_j ≤ cutoff).
    pub in_deck_band: Vec<bool>,
    /// One span: the number of modes in the band (a prefix of the modes).
    pub deck_modes: usize,
    /// The cutoff of the EN 1990 deck acceleration (the largest over the spans; each span has its
    /// own) \[Hz\].
    pub deck_cutoff_hz: f64,
    /// For the sine modes: the wavenumber jπ/L_s of each mode \[1/m\].
    pub wavenumber: Vec<f64>,
    /// Sections with a bending moment and a shear among the force outputs \[m from the left
    /// end\] (`bridge.sections_m`).
    pub sections_m: Vec<f64>,
    shapes: Shapes,
}

/// The EN 1990 default cutoff max(30 Hz, 1.5 f₁, f₃) \[Hz\].
fn default_cutoff(f1: f64, f3: f64) -> f64 {
    crate::input::params::defaults::DECK_ACCEL_MIN_CUTOFF_HZ
        .max(1.5 * f1)
        .max(f3)
}

/// (φ, φ′, φ″) at local x of a span's basis (sin λx, cos λx, e^{−λx}, e^{−λ(L−x)}).
fn basis_eval(c: &Vector4<f64>, lam: f64, l: f64, x: f64) -> [f64; 3] {
    let (s, co) = (lam * x).sin_cos();
    let (e1, e2) = ((-lam * x).exp(), (-lam * (l - x)).exp());
    [
        c[0] * s + c[1] * co + c[2] * e1 + c[3] * e2,
        lam * (c[0] * co - c[1] * s - c[2] * e1 + c[3] * e2),
        lam * lam * (-c[0] * s - c[1] * co + c[2] * e1 + c[3] * e2),
    ]
}

/// Gauss–Legendre nodes and weights on \[0, 1\], 5 points (also the force outputs' modal
/// rows).
pub(crate) const GAUSS5: [(f64, f64); 5] = [
    (0.046_910_077_030_668, 0.118_463_442_528_094_5),
    (0.230_765_344_947_158_5, 0.239_314_335_249_683_2),
    (0.5, 0.284_444_444_444_444_4),
    (0.769_234_655_052_841_5, 0.239_314_335_249_683_2),
    (0.953_089_922_969_332, 0.118_463_442_528_094_5),
];

/// Quintic Hermite basis on t ∈ [0, 1] and its first two t-derivatives: the weights of
/// (f₀, h f₀′, h² f₀″, f₁, h f₁′, h² f₁″).
#[inline]
pub(crate) fn quintic_hermite(t: f64) -> [[f64; 6]; 3] {
    let (t2, t3) = (t * t, t * t * t);
    let (t4, t5) = (t3 * t, t3 * t2);
    [
        [
            1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
            t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
            0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),
            10.0 * t3 - 15.0 * t4 + 6.0 * t5,
            -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
            0.5 * (t3 - 2.0 * t4 + t5),
        ],
        [
            -30.0 * t2 + 60.0 * t3 - 30.0 * t4,
            1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4,
            0.5 * (2.0 * t - 9.0 * t2 + 12.0 * t3 - 5.0 * t4),
            30.0 * t2 - 60.0 * t3 + 30.0 * t4,
            -12.0 * t2 + 28.0 * t3 - 15.0 * t4,
            0.5 * (3.0 * t2 - 8.0 * t3 + 5.0 * t4),
        ],
        [
            -60.0 * t + 180.0 * t2 - 120.0 * t3,
            -36.0 * t + 96.0 * t2 - 60.0 * t3,
            0.5 * (2.0 - 18.0 * t + 36.0 * t2 - 20.0 * t3),
            60.0 * t - 180.0 * t2 + 120.0 * t3,
            -24.0 * t + 84.0 * t2 - 60.0 * t3,
            0.5 * (6.0 * t - 24.0 * t2 + 20.0 * t3),
        ],
    ]
}

/// Stage 1 of [`Bridge::new`]: the spans end to end with their deck points (modes and cutoff
/// set by the next stage).
fn span_layout(p: &BridgeParams) -> Vec<BridgeSpan> {
    let starts = p.span_starts_m();
    p.spans
        .iter()
        .zip(&starts)
        .map(|(s, &a)| BridgeSpan {
            start_m: a,
            length_m: s.length_m,
            ei_n_m2: s.flexural_rigidity_n_m2,
            mass_per_length_kg_m: s.mass_per_length_kg_m,
            modes: 0..0,
            deck_points_m: (1..=p.deck_points)
                .map(|i| a + s.length_m * i as f64 / (p.deck_points + 1) as f64)
                .collect(),
            deck_cutoff_hz: 0.0,
        })
        .collect()
}

/// Stage 2 of [`Bridge::new`] for one span or a series: the sine modes of each span, its
/// deck-band cutoff, and the range of modes it owns.
fn series_modes(p: &BridgeParams, spans: &mut [BridgeSpan]) -> ModeSet {
    let n = p.modes();
    let (mut omega, mut xi, mut mm, mut band, mut wavenumber) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for (s, (span, bs)) in p.spans.iter().zip(spans.iter_mut()).enumerate() {
        let cutoff = p.deck_accel_cutoff_hz.unwrap_or_else(|| {
            default_cutoff(sine_frequency_hz(span, 1), sine_frequency_hz(span, 3))
        });
        bs.deck_cutoff_hz = cutoff;
        let first = omega.len();
        for j in 1..=p.mode_counts[s] {
            let w = sine_omega(span, j);
            let f = w / (2.0 * std::f64::consts::PI);
            omega.push(w);
            xi.push(match &p.damping {
                BridgeDamping::PerMode(v) => v[j - 1],
                BridgeDamping::PerSpan(v) => v[s],
            });
            mm.push(0.5 * span.mass_per_length_kg_m * span.length_m);
            band.push(f <= cutoff * (1.0 + 1e-12));
            wavenumber.push(j as f64 * std::f64::consts::PI / span.length_m);
        }
        bs.modes = first..omega.len();
    }
    ModeSet {
        omega,
        xi,
        modal_mass_kg: mm,
        in_band: band,
        wavenumber,
    }
}

/// Stage 2 of [`Bridge::new`] for a continuous beam: the exact modes, scaled to a largest |φ| of
/// 1, their modal masses and strain-energy-weighted damping, and the table of their shapes.
fn continuous_modes(p: &BridgeParams, spans: &mut [BridgeSpan]) -> (ModeSet, Shapes) {
    let n = p.modes();
    let span_xi = |s: usize| match &p.damping {
        BridgeDamping::PerSpan(v) => v[s],
        BridgeDamping::PerMode(_) => unreachable!("per-mode damping has one span"),
    };
    let (mut omega, mut xi, mut mm, mut band, mut wavenumber) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (w, coefs) = exact_modes(&p.spans, n).expect("continuous modes checked when resolving");
    let cutoff = p.deck_accel_cutoff_hz.unwrap_or_else(|| {
        let f3 = if n >= 3 {
            w[2]
        } else {
            ContinuousBeam {
                spans: p.spans.clone(),
            }
            .frequencies(3)[2]
        };
        default_cutoff(
            w[0] / (2.0 * std::f64::consts::PI),
            f3 / (2.0 * std::f64::consts::PI),
        )
    });
    for bs in spans.iter_mut() {
        bs.modes = 0..n;
        bs.deck_cutoff_hz = cutoff;
    }
    // knots: λ_max h ≤ KNOT_STEP in every span, at least 8 cells
    let w_max = w[n - 1];
    let mut layout = Vec::with_capacity(p.spans.len());
    let mut knots = 0;
    for span in &p.spans {
        let cells = table_cells(span, w_max);
        layout.push((knots, cells, span.length_m / cells as f64));
        knots += cells + 1;
    }
    let mut data = vec![0.0; knots * 3 * n];
    let mut scales = Vec::with_capacity(n);
    for (j, (&wj, c)) in w.iter().zip(&coefs).enumerate() {
        // exact values at the knots; scale to a largest |φ| of 1, positive
        let (mut peak, mut signed) = (0.0f64, 1.0);
        for (s, span) in p.spans.iter().enumerate() {
            let (k0, cells, h) = layout[s];
            let lam = lambda(span, wj);
            for i in 0..=cells {
                let v = basis_eval(&c[s], lam, span.length_m, i as f64 * h);
                for (d, v) in v.iter().enumerate() {
                    data[((k0 + i) * 3 + d) * n + j] = *v;
                }
                if v[0].abs() > peak {
                    peak = v[0].abs();
                    signed = v[0];
                }
            }
        }
        let scale = 1.0 / signed;
        scales.push(scale);
        for k in 0..knots {
            for d in 0..3 {
                data[(k * 3 + d) * n + j] *= scale;
            }
        }
        // modal mass and strain energy per span by 5-point Gauss on every cell
        let (mut mass, mut energy) = (0.0, vec![0.0; p.spans.len()]);
        for (s, span) in p.spans.iter().enumerate() {
            let (_, cells, h) = layout[s];
            let lam = lambda(span, wj);
            for i in 0..cells {
                for (t, g) in GAUSS5 {
                    let v = basis_eval(&c[s], lam, span.length_m, (i as f64 + t) * h);
                    mass += span.mass_per_length_kg_m * g * h * (v[0] * scale).powi(2);
                    energy[s] += span.flexural_rigidity_n_m2 * g * h * (v[2] * scale).powi(2);
                }
            }
        }
        let total: f64 = energy.iter().sum();
        omega.push(wj);
        mm.push(mass);
        xi.push(
            energy
                .iter()
                .enumerate()
                .map(|(s, e)| span_xi(s) * e)
                .sum::<f64>()
                / total,
        );
        band.push(wj / (2.0 * std::f64::consts::PI) <= cutoff * (1.0 + 1e-12));
        wavenumber.push(0.0);
    }
    let modes = ModeSet {
        omega,
        xi,
        modal_mass_kg: mm,
        in_band: band,
        wavenumber,
    };
    let shapes = Shapes::Table(ShapeTable {
        n,
        spans: layout,
        data,
        scale: scales,
    });
    (modes, shapes)
}

/// The modal properties of a bridge's modes, in mode order, as the stages of [`Bridge::new`]
/// build them.
#[derive(Default)]
struct ModeSet {
    omega: Vec<f64>,
    xi: Vec<f64>,
    modal_mass_kg: Vec<f64>,
    in_band: Vec<bool>,
    wavenumber: Vec<f64>,
}

impl Bridge {
    /// Build from resolved parameters: the spans and their deck points, then the modes (the
    /// sines of each span of a series, or the exact modes of a continuous beam with their shape
    /// table), then the bridge.
    pub fn new(p: &BridgeParams) -> Bridge {
        let continuous = p.spans.len() > 1 && p.continuity == Continuity::Continuous;
        let mut spans = span_layout(p);
        let (modes, shapes) = if continuous {
            continuous_modes(p, &mut spans)
        } else {
            (series_modes(p, &mut spans), Shapes::Sines)
        };
        let deck_modes = modes.in_band.iter().take_while(|b| **b).count();
        let deck_cutoff_hz = spans.iter().map(|s| s.deck_cutoff_hz).fold(0.0, f64::max);
        Bridge {
            spans,
            length_m: p.length_m(),
            continuity: if continuous {
                Continuity::Continuous
            } else {
                Continuity::SimplySupported
            },
            modal_mass_kg: modes.modal_mass_kg,
            omega: modes.omega,
            xi: modes.xi,
            in_deck_band: modes.in_band,
            deck_modes,
            deck_cutoff_hz,
            wavenumber: modes.wavenumber,
            sections_m: p.sections_m.clone(),
            shapes,
        }
    }

    /// Number of modes n.
    pub fn modes(&self) -> usize {
        self.omega.len()
    }

    /// Whether `other` has the same mode shapes along the same spans (equal values: what a
    /// train's modal load as a function of its position depends on; the frequencies, modal
    /// masses and damping may differ).
    pub fn same_shapes(&self, other: &Bridge) -> bool {
        self.shapes == other.shapes
            && self.wavenumber.len() == other.wavenumber.len()
            && self
                .wavenumber
                .iter()
                .zip(&other.wavenumber)
                .all(|(a, b)| a.to_bits() == b.to_bits())
            && self.length_m.to_bits() == other.length_m.to_bits()
            && self.spans.len() == other.spans.len()
            && self.spans.iter().zip(&other.spans).all(|(a, b)| {
                a.start_m.to_bits() == b.start_m.to_bits()
                    && a.length_m.to_bits() == b.length_m.to_bits()
                    && a.modes == b.modes
            })
    }

    /// One simply supported span (the sine recurrences of the fast paths apply).
    pub fn is_single_span(&self) -> bool {
        self.spans.len() == 1
    }

    /// Whether the shapes are sines (simply supported spans).
    pub fn has_sine_modes(&self) -> bool {
        matches!(self.shapes, Shapes::Sines)
    }

    /// The lowest natural frequency f₁ \[Hz\].
    pub fn first_frequency_hz(&self) -> f64 {
        self.omega.iter().copied().fold(f64::INFINITY, f64::min) / (2.0 * std::f64::consts::PI)
    }

    /// Natural frequencies f_j \[Hz\] in mode order.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }

    /// The span holding x, a point at an inner support (within the edge tolerance: an event's
    /// x lands a few ulps either side) counted in the span on `side` of it.
    pub fn span_on_side(&self, x: f64, side: crate::model::track::Side) -> usize {
        use crate::model::track::{Side, EDGE_TOL_M};
        let s = self.span_at(x);
        if side == Side::Right
            && s + 1 < self.spans.len()
            && (x - self.spans[s].end_m()).abs() <= EDGE_TOL_M
        {
            s + 1
        } else if side == Side::Left && s > 0 && (x - self.spans[s].start_m).abs() <= EDGE_TOL_M {
            s - 1
        } else {
            s
        }
    }

    /// The span holding x (the left one at an inner support; the first/last beyond the ends).
    pub fn span_at(&self, x: f64) -> usize {
        self.spans
            .iter()
            .position(|s| x <= s.end_m())
            .unwrap_or(self.spans.len() - 1)
    }

    /// φ_j(x) for all modes (zero off the bridge). One span: by the angle-addition recurrence
    /// (one sin/cos pair per call).
    pub fn shapes(&self, x: f64, phi: &mut [f64]) {
        if !(0.0..=self.length_m).contains(&x) {
            phi.fill(0.0);
            return;
        }
        if self.is_single_span() && self.has_sine_modes() {
            let theta = std::f64::consts::PI * x / self.length_m;
            let (s1, c1) = libm::sincos(theta);
            let (mut s, mut c) = (s1, c1);
            for p in phi.iter_mut() {
                *p = s;
                let sn = s * c1 + c * s1;
                c = c * c1 - s * s1;
                s = sn;
            }
            return;
        }
        let n = self.modes();
        let mut d1 = vec![0.0; n];
        let mut d2 = vec![0.0; n];
        self.shapes3(x, phi, &mut d1, &mut d2);
    }

    /// φ_j, φ′_j and φ″_j at x for all modes (zero off the bridge; at an inner support of a
    /// series, the left span's values).
    pub fn shapes3(&self, x: f64, phi: &mut [f64], dphi: &mut [f64], ddphi: &mut [f64]) {
        let n = self.modes();
        let (phi, dphi, ddphi) = (&mut phi[..n], &mut dphi[..n], &mut ddphi[..n]);
        phi.fill(0.0);
        dphi.fill(0.0);
        ddphi.fill(0.0);
        if !(0.0..=self.length_m).contains(&x) {
            return;
        }
        self.shapes3_in_span(self.span_at(x), x, phi, dphi, ddphi);
    }

    /// φ_j, φ′_j and φ″_j at x, taken in span s (x within it), for all modes.
    pub fn shapes3_in_span(
        &self,
        s: usize,
        x: f64,
        phi: &mut [f64],
        dphi: &mut [f64],
        ddphi: &mut [f64],
    ) {
        let n = self.modes();
        let (phi, dphi, ddphi) = (&mut phi[..n], &mut dphi[..n], &mut ddphi[..n]);
        match &self.shapes {
            Shapes::Sines => {
                let span = &self.spans[s];
                phi.fill(0.0);
                dphi.fill(0.0);
                ddphi.fill(0.0);
                let r = span.modes.clone();
                let k1 = std::f64::consts::PI / span.length_m;
                let (s1, c1) = libm::sincos(k1 * (x - span.start_m));
                let (mut sn, mut cn) = (s1, c1);
                for j in r {
                    let k = self.wavenumber[j];
                    phi[j] = sn;
                    dphi[j] = k * cn;
                    ddphi[j] = -k * k * sn;
                    let t = sn * c1 + cn * s1;
                    cn = cn * c1 - sn * s1;
                    sn = t;
                }
            }
            Shapes::Table(t) => t.eval(s, x - self.spans[s].start_m, phi, dphi, ddphi),
        }
    }

    /// Static deflection at `a` under a unit load at `x` with the same n modes as the
    /// dynamics: Σ_j φ_j(a) φ_j(x) / (M_j ω_j²) \[m/N\].
    pub fn modal_influence(&self, a: f64, x: f64) -> f64 {
        let n = self.modes();
        let (mut pa, mut px) = (vec![0.0; n], vec![0.0; n]);
        self.shapes(a, &mut pa);
        self.shapes(x, &mut px);
        (0..n)
            .map(|j| pa[j] * px[j] / (self.modal_mass_kg[j] * self.omega[j] * self.omega[j]))
            .sum()
    }
}

impl ShapeTable {
    /// Interpolate at local x of span s.
    #[inline]
    fn eval(&self, s: usize, x: f64, phi: &mut [f64], dphi: &mut [f64], ddphi: &mut [f64]) {
        let n = self.n;
        let (k0, cells, h) = self.spans[s];
        let u = (x / h).clamp(0.0, cells as f64);
        let i = (u.floor() as usize).min(cells - 1);
        let t = u - i as f64;
        let [b0, b1, b2] = quintic_hermite(t);
        // weights of the six knot values for φ, φ′, φ″ (derivatives scaled by h, h²)
        let sc = [1.0, h, h * h, 1.0, h, h * h];
        let w0: [f64; 6] = std::array::from_fn(|q| b0[q] * sc[q]);
        let w1: [f64; 6] = std::array::from_fn(|q| b1[q] * sc[q] / h);
        let w2: [f64; 6] = std::array::from_fn(|q| b2[q] * sc[q] / (h * h));
        let base = (k0 + i) * 3 * n;
        let row = |q: usize| {
            let (knot, d) = (q / 3, q % 3);
            &self.data[base + (knot * 3 + d) * n..base + (knot * 3 + d + 1) * n]
        };
        let (f0, d0, e0, f1, d1, e1) = (row(0), row(1), row(2), row(3), row(4), row(5));
        for j in 0..n {
            let v = [f0[j], d0[j], e0[j], f1[j], d1[j], e1[j]];
            let mut a = [0.0; 3];
            for q in 0..6 {
                a[0] += w0[q] * v[q];
                a[1] += w1[q] * v[q];
                a[2] += w2[q] * v[q];
            }
            phi[j] = a[0];
            dphi[j] = a[1];
            ddphi[j] = a[2];
        }
    }
}

/// Exact Euler–Bernoulli influence line: deflection at `a` of a simply supported beam under a
/// unit load at `x` \[m/N\] (textbook closed form, not modal).
pub fn exact_influence(span_m: f64, ei_n_m2: f64, a: f64, x: f64) -> f64 {
    if !(0.0..=span_m).contains(&x) {
        return 0.0;
    }
    // load at x, response at a; symmetric in (a, x) (Maxwell).
    let (p, q) = if a <= x { (a, x) } else { (x, a) };
    // point p left of the load at q: w(p) = b p (L² − b² − p²)/(6 EI L), b = L − q
    let b = span_m - q;
    b * p * (span_m * span_m - b * b - p * p) / (6.0 * ei_n_m2 * span_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::case::Case;

    #[test]
    fn quintic_hermite_reproduces_quintics_and_their_derivatives() {
        // p(x) = Σ c_k x^k on a cell [a, a + h]: the interpolant of its end values is p
        let c = [0.3, -1.2, 0.7, 2.1, -0.9, 0.45];
        let p = |x: f64, d: usize| -> f64 {
            (d..6)
                .map(|k| {
                    let f: f64 = ((k - d + 1)..=k).map(|i| i as f64).product();
                    c[k] * f * x.powi((k - d) as i32)
                })
                .sum()
        };
        let (a, h) = (0.7, 0.35);
        let ends = [
            p(a, 0),
            h * p(a, 1),
            h * h * p(a, 2),
            p(a + h, 0),
            h * p(a + h, 1),
            h * h * p(a + h, 2),
        ];
        let mut worst = 0.0f64;
        for i in 0..=20 {
            let t = i as f64 / 20.0;
            for (d, b) in quintic_hermite(t).iter().enumerate() {
                let v: f64 = (0..6).map(|q| b[q] * ends[q]).sum::<f64>() / h.powi(d as i32);
                worst = worst.max((v - p(a + t * h, d)).abs());
            }
        }
        // measured 2.5e-13 (rounding, the φ″ row divided by h²)
        assert!(worst < 2e-12, "{worst:e}");
    }

    /// Worst interpolation error of φ, φ′, φ″ of every mode of a continuous bridge, each over
    /// the largest |value| of that quantity in that mode, at 7 points inside every cell.
    fn table_errors(case: serde_json::Value) -> [f64; 3] {
        let case: Case = serde_json::from_value(case).unwrap();
        let p = case.resolve().unwrap();
        let br = Bridge::new(&p.bridge);
        let Shapes::Table(t) = &br.shapes else {
            panic!("a continuous bridge")
        };
        let n = br.modes();
        let (_, coefs) = exact_modes(&p.bridge.spans, n).unwrap();
        let (mut phi, mut d1, mut d2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut err: [[f64; 3]; 2]; // (error, peak) per quantity
        let mut worst = [0.0f64; 3];
        for j in 0..n {
            err = [[0.0; 3]; 2];
            for (s, span) in p.bridge.spans.iter().enumerate() {
                let (_, cells, h) = t.spans[s];
                let lam = lambda(span, br.omega[j]);
                for i in 0..cells {
                    for f in [0.0, 0.13, 0.31, 0.5, 0.62, 0.87, 0.97] {
                        let x = (i as f64 + f) * h;
                        let exact = basis_eval(&coefs[j][s], lam, span.length_m, x);
                        br.shapes3_in_span(s, br.spans[s].start_m + x, &mut phi, &mut d1, &mut d2);
                        for (d, got) in [phi[j], d1[j], d2[j]].iter().enumerate() {
                            let e = exact[d] * t.scale[j];
                            err[0][d] = err[0][d].max((got - e).abs());
                            err[1][d] = err[1][d].max(e.abs());
                        }
                    }
                }
            }
            for d in 0..3 {
                worst[d] = worst[d].max(err[0][d] / err[1][d]);
            }
        }
        worst
    }

    #[test]
    fn tabulated_continuous_shapes_interpolate_within_the_stated_error() {
        // two equal spans, and three unequal spans of different sections, 20 modes each
        let a = table_errors(serde_json::json!({"bridge": {"spans_m": [30.0, 30.0],
            "continuity": "continuous", "modes": 20}}));
        let b = table_errors(serde_json::json!({"bridge": {"spans_m": [24.0, 36.0, 30.0],
            "continuity": "continuous", "youngs_modulus_pa": [6.0e10, 1.5e11, 9.0e10],
            "second_moment_m4": 1.0, "mass_per_length_kg_m": [20000.0, 28000.0, 24000.0],
            "modes": 20}}));
        eprintln!("table errors: {a:?} {b:?}");
        // measured 1.6e-9, 2.8e-8, 7.4e-7 (two spans) and 1.3e-9, 2.2e-8, 8.2e-7 (three)
        for w in [a, b] {
            assert!(w[0] < 5e-9 && w[1] < 1e-7 && w[2] < 3e-6, "{w:?}");
        }
    }
}
