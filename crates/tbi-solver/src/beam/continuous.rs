//! Exact natural frequencies of a beam continuous over pinned supports (the analytic
//! modes): prismatic Euler–Bernoulli spans, each with its own EI and m, joined by continuity of
//! deflection (zero at every support), slope and moment.
//!
//! Method: the exact dynamic stiffness of each span relates the moments at its ends to the
//! rotations there (the deflections are held at the supports); assembled over the support
//! rotations it gives K(ω), singular at a natural frequency. The Wittrick–Williams algorithm
//! counts the frequencies below ω as J(ω) = Σ_spans J₀(ω) + s{K(ω)} (J₀: the frequencies of a
//! span clamped at both ends below ω; s: the negative eigenvalues of K(ω)), so bisection on the
//! count finds every frequency, clustered ones included, none missed.
//!
//! The bridge of a continuous deck takes its modes from here ([`exact_modes`]); `fe_beam.rs` is
//! the cross-check.

use nalgebra::{DMatrix, Matrix4, SymmetricEigen, Vector4};

use crate::beam::span::Span;

/// λ = (ω² m / EI)^¼ of a span \[1/m\].
pub(crate) fn lambda(span: &Span, omega: f64) -> f64 {
    (omega * omega * span.mass_per_length_kg_m / span.flexural_rigidity_n_m2)
        .sqrt()
        .sqrt()
}

/// The exact 2×2 dynamic stiffness of one span on pinned ends: the end moments
/// (M₁ = −EI w″(0), M₂ = EI w″(L), the moments the supports apply) for unit end rotations;
/// its static limit is EI/L [[4, 2], [2, 4]].
pub fn span_dynamic_stiffness(span: &Span, omega: f64) -> [[f64; 2]; 2] {
    let l = span.length_m;
    let lam = lambda(span, omega);
    let b = lam * l;
    if b < 1e-2 {
        // the static stiffness: the dynamic correction is O(β⁴) < 1e-8 here, while the
        // exponential basis degenerates as β → 0
        let k = span.flexural_rigidity_n_m2 / l;
        return [[4.0 * k, 2.0 * k], [2.0 * k, 4.0 * k]];
    }
    let (s, c, e) = (b.sin(), b.cos(), (-b).exp());
    let ginv = boundary_inverse(span, omega);
    // second derivatives at 0 and L of each basis function
    let l2 = lam * lam;
    let d2_0 = Vector4::new(0.0, -l2, l2, l2 * e);
    let d2_l = Vector4::new(-l2 * s, -l2 * c, l2 * e, l2);
    let ei = span.flexural_rigidity_n_m2;
    let mut k = [[0.0; 2]; 2];
    for (j, dof) in [1usize, 3].into_iter().enumerate() {
        let coef = ginv.column(dof);
        k[0][j] = -ei * d2_0.dot(&coef);
        k[1][j] = ei * d2_l.dot(&coef);
    }
    // symmetric in exact arithmetic
    let off = 0.5 * (k[0][1] + k[1][0]);
    k[0][1] = off;
    k[1][0] = off;
    k
}

/// The inverse of the boundary operator of a span at ω: basis coefficients (sin λx, cos λx,
/// e^{−λx}, e^{−λ(L−x)}: bounded for large λL) from the end values (w(0), w′(0), w(L), w′(L)).
fn boundary_inverse(span: &Span, omega: f64) -> Matrix4<f64> {
    try_boundary_inverse(span, omega).expect("the boundary operator is regular")
}

/// [`boundary_inverse`], None where the operator is singular (ω a clamped–clamped frequency of
/// the span).
fn try_boundary_inverse(span: &Span, omega: f64) -> Option<Matrix4<f64>> {
    let lam = lambda(span, omega);
    let b = lam * span.length_m;
    let (s, c, e) = (b.sin(), b.cos(), (-b).exp());
    Matrix4::new(
        0.0,
        1.0,
        1.0,
        e,
        lam,
        0.0,
        -lam,
        lam * e,
        s,
        c,
        e,
        1.0,
        lam * c,
        -lam * s,
        -lam * e,
        lam,
    )
    .try_inverse()
    .filter(|m| m.iter().all(|x| x.is_finite()))
}

/// Natural frequencies below ω of a span clamped at both ends: the roots of cos β cosh β = 1
/// below β = λL, by the closed count i − ½[1 − (−1)^i sgn(1 − cos β cosh β)], i = ⌊β/π⌋.
pub fn clamped_count(beta: f64) -> usize {
    let i = (beta / std::f64::consts::PI).floor() as i64;
    let f = 1.0 - beta.cos() * beta.cosh();
    let sg = if f > 0.0 {
        1.0
    } else if f < 0.0 {
        -1.0
    } else {
        0.0
    };
    let sign_i = if i % 2 == 0 { 1.0 } else { -1.0 };
    (i as f64 - 0.5 * (1.0 - sign_i * sg)).round().max(0.0) as usize
}

/// A beam continuous over its supports.
#[derive(Debug, Clone)]
pub struct ContinuousBeam {
    pub spans: Vec<Span>,
}

impl ContinuousBeam {
    /// K(ω) over the n + 1 support rotations.
    pub fn dynamic_stiffness(&self, omega: f64) -> DMatrix<f64> {
        let n = self.spans.len();
        let mut k = DMatrix::zeros(n + 1, n + 1);
        for (s, span) in self.spans.iter().enumerate() {
            let d = span_dynamic_stiffness(span, omega);
            for a in 0..2 {
                for b in 0..2 {
                    k[(s + a, s + b)] += d[a][b];
                }
            }
        }
        k
    }

    /// J(ω): the number of natural frequencies below ω (Wittrick–Williams).
    pub fn count_below(&self, omega: f64) -> usize {
        let j0: usize = self
            .spans
            .iter()
            .map(|s| clamped_count(lambda(s, omega) * s.length_m))
            .sum();
        let k = self.dynamic_stiffness(omega);
        let negative = SymmetricEigen::new(k)
            .eigenvalues
            .iter()
            .filter(|&&x| x < 0.0)
            .count();
        j0 + negative
    }

    /// The mode shape at a natural frequency ω: the basis coefficients of each span (see
    /// [`ContinuousBeam::deflection`]), from the support rotations that K(ω) maps to zero (the
    /// eigenvector of its smallest |eigenvalue|), scaled to a largest |rotation| of 1.
    pub fn mode_shape(&self, omega: f64) -> Option<Vec<Vector4<f64>>> {
        let eig = SymmetricEigen::new(self.dynamic_stiffness(omega));
        let i = (0..eig.eigenvalues.len())
            .min_by(|&a, &b| {
                eig.eigenvalues[a]
                    .abs()
                    .total_cmp(&eig.eigenvalues[b].abs())
            })
            .expect("at least one rotation");
        let theta = eig.eigenvectors.column(i).into_owned();
        let theta = &theta / theta.amax();
        self.spans
            .iter()
            .enumerate()
            .map(|(s, span)| {
                Some(
                    try_boundary_inverse(span, omega)?
                        * Vector4::new(0.0, theta[s], 0.0, theta[s + 1]),
                )
            })
            .collect()
    }

    /// The deflection at `x_m` (from the left end) of a mode shape's coefficients.
    pub fn deflection(&self, omega: f64, coef: &[Vector4<f64>], x_m: f64) -> f64 {
        let mut start = 0.0;
        for (s, span) in self.spans.iter().enumerate() {
            let l = span.length_m;
            if x_m <= start + l + 1e-12 || s + 1 == self.spans.len() {
                let lam = lambda(span, omega);
                let x = (x_m - start).clamp(0.0, l);
                let basis = Vector4::new(
                    (lam * x).sin(),
                    (lam * x).cos(),
                    (-lam * x).exp(),
                    (-lam * (l - x)).exp(),
                );
                return basis.dot(&coef[s]);
            }
            start += l;
        }
        0.0
    }

    /// The first `n` circular frequencies \[rad/s\], each by bisection on the count to a
    /// relative width of 1e-14.
    pub fn frequencies(&self, n: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(n);
        // an upper bound: double until the count passes n
        let mut hi = 1.0;
        while self.count_below(hi) < n {
            hi *= 2.0;
        }
        for k in 1..=n {
            let (mut a, mut b) = (out.last().copied().unwrap_or(0.0), hi);
            while (b - a) > 1e-14 * b {
                let c = 0.5 * (a + b);
                if self.count_below(c) >= k {
                    b = c;
                } else {
                    a = c;
                }
            }
            out.push(0.5 * (a + b));
        }
        out
    }
}

/// Largest λh of the knot spacing of tabulated mode shapes (`bridge.rs`): λ of the highest
/// mode in the span.
pub const KNOT_STEP: f64 = 0.2;

/// Cells of the shape table of a span whose highest mode is at ω: λ_max h ≤ [`KNOT_STEP`], at
/// least 8.
pub fn table_cells(span: &Span, omega_max: f64) -> usize {
    ((lambda(span, omega_max) * span.length_m / KNOT_STEP).ceil() as usize).max(8)
}

/// The basis coefficients of one mode shape in every span (see [`ContinuousBeam::deflection`]).
pub type ModeCoefficients = Vec<Vector4<f64>>;

/// The first n exact modes of a continuous beam: (ω_j, coefficients per span), or why they
/// cannot be had.
pub fn exact_modes(spans: &[Span], n: usize) -> Result<(Vec<f64>, Vec<ModeCoefficients>), String> {
    let beam = ContinuousBeam {
        spans: spans.to_vec(),
    };
    let omega = beam.frequencies(n);
    let mut coefs = Vec::with_capacity(n);
    for (j, &w) in omega.iter().enumerate() {
        let c = beam
            .mode_shape(w)
            .filter(|c| c.iter().all(|v| v.iter().all(|x| x.is_finite())))
            .ok_or_else(|| {
                format!(
                    "mode {} ({:.4} Hz) is clamped in a whole span: the analytic modes do not reach it; change a span slightly",
                    j + 1,
                    w / (2.0 * std::f64::consts::PI)
                )
            })?;
        coefs.push(c);
    }
    // two modes at one frequency (symmetric layouts can have them) would get one shape twice
    for j in 1..n {
        if omega[j] - omega[j - 1] <= 1e-9 * omega[j] {
            return Err(format!(
                "modes {j} and {} share a frequency ({:.6} Hz): repeated modes of a continuous beam are not supported",
                j + 1,
                omega[j] / (2.0 * std::f64::consts::PI)
            ));
        }
    }
    Ok((omega, coefs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam::fe_beam::BeamFe;
    use crate::beam::span::Continuity;
    use std::f64::consts::PI;

    fn span(l: f64, ei: f64, m: f64) -> Span {
        Span {
            length_m: l,
            flexural_rigidity_n_m2: ei,
            mass_per_length_kg_m: m,
        }
    }

    /// The static limit of the span stiffness, and the clamped count against a scan of the
    /// roots of cos β cosh β = 1.
    #[test]
    fn span_stiffness_and_clamped_count() {
        // β = λL = 0.05: the exact stiffness is the static one to O(β⁴)
        let s = span(20.0, 1e10, 1e4);
        let omega = (0.05f64 / 20.0).powi(2) * (1e10f64 / 1e4).sqrt();
        let k = span_dynamic_stiffness(&s, omega);
        let ei_l = 1e10 / 20.0;
        // measured 1.5e-8 and 2.2e-8 (the O(β⁴) dynamic correction)
        assert!((k[0][0] - 4.0 * ei_l).abs() / (4.0 * ei_l) < 2e-7, "{k:?}");
        assert!((k[0][1] - 2.0 * ei_l).abs() / (2.0 * ei_l) < 2e-7, "{k:?}");
        let mut roots = 0;
        let mut prev = 1.0 - 0.01f64.cos() * 0.01f64.cosh();
        for i in 2..200_000 {
            let b = i as f64 * 1e-4 * 0.5;
            let f = 1.0 - b.cos() * b.cosh();
            if f.signum() != prev.signum() {
                roots += 1;
            }
            prev = f;
            if i % 997 == 0 {
                assert_eq!(clamped_count(b), roots, "β = {b}");
            }
        }
    }

    /// Two equal spans: π/L (antisymmetric) and the root of tan λL = tanh λL (symmetric), then
    /// 2π/L …; three unequal spans with different sections: the FE modes converge to these.
    #[test]
    fn continuous_frequencies_against_closed_forms_and_fe() {
        let (l, ei, m) = (25.0, 1.2e11, 2.0e4);
        let beam = ContinuousBeam {
            spans: vec![span(l, ei, m), span(l, ei, m)],
        };
        let w = beam.frequencies(4);
        let c = (ei / m).sqrt();
        let (mut a, mut b) = (PI + 1e-9, 1.5 * PI - 1e-9);
        for _ in 0..200 {
            let x = 0.5 * (a + b);
            if x.tan() - x.tanh() > 0.0 {
                b = x;
            } else {
                a = x;
            }
        }
        let sym = (0.5 * (a + b) / l).powi(2) * c;
        let anti = (PI / l).powi(2) * c;
        // measured 3.7e-16, 1.9e-15, 3.7e-16: the round-off of the bisection; 2e-14 is 10× the worst
        assert!((w[0] - anti).abs() / anti < 2e-14, "{} vs {anti}", w[0]);
        assert!((w[1] - sym).abs() / sym < 2e-14, "{} vs {sym}", w[1]);
        assert!((w[2] - 4.0 * anti).abs() / (4.0 * anti) < 2e-14);
        // three unequal spans, different sections
        let spans = vec![
            span(18.0, 0.9e11, 1.6e4),
            span(27.0, 1.5e11, 2.2e4),
            span(21.0, 1.1e11, 1.9e4),
        ];
        let exact = ContinuousBeam {
            spans: spans.clone(),
        }
        .frequencies(6);
        let mut prev = f64::NAN;
        for ne in [20, 40, 80] {
            let (wf, _) = BeamFe::new(&spans, Continuity::Continuous, ne).modes();
            let err = (0..6)
                .map(|j| (wf[j] - exact[j]).abs() / exact[j])
                .fold(0.0, f64::max);
            println!("FE {ne} elements per span: worst frequency error {err:e}");
            if prev.is_finite() {
                let rate = (prev / err).log2();
                // measured 4.0
                assert!((rate - 4.0).abs() < 0.3, "ne = {ne}: rate {rate}");
            }
            prev = err;
        }
        // measured 1.7e-5, 1.0e-6, 6.5e-8 at 20, 40, 80 elements per span: the FE error, falling
        // as h⁴; 6e-7 is 10× the finest
        assert!(prev < 6e-7, "{prev:e}");
        // the mode shapes: the analytic deflection at the FE nodes, both scaled to a largest
        // |deflection| of 1 with the same sign
        let beam = ContinuousBeam {
            spans: spans.clone(),
        };
        let fe = BeamFe::new(&spans, Continuity::Continuous, 80);
        let (_, phi) = fe.modes();
        let mut worst: f64 = 0.0;
        for j in 0..6 {
            let coef = beam.mode_shape(exact[j]).expect("a regular mode");
            // the FE deflection at every node (a support node has none: zero)
            let nodes: Vec<(f64, f64)> = fe
                .x_m
                .iter()
                .map(|&x| (x, fe.deflection_at(&phi[j], x)))
                .collect();
            let an: Vec<f64> = nodes
                .iter()
                .map(|&(x, _)| beam.deflection(exact[j], &coef, x))
                .collect();
            let scale = |v: &[f64]| {
                let k = v
                    .iter()
                    .copied()
                    .fold(0.0, |a: f64, b| if b.abs() > a.abs() { b } else { a });
                v.iter().map(|x| x / k).collect::<Vec<f64>>()
            };
            let a = scale(&an);
            let f = scale(&nodes.iter().map(|n| n.1).collect::<Vec<_>>());
            let err = a
                .iter()
                .zip(&f)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            worst = worst.max(err);
        }
        println!("mode shapes: analytic vs FE (80 elements per span) {worst:e}");
        // measured 2.0e-7 (the FE error of the shapes at 80 elements); 2e-6 is 10× it
        assert!(worst < 2e-6, "{worst:e}");
    }
}
