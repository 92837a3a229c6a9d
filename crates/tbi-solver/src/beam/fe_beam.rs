//! Finite-element model of a beam over several spans on pinned supports (the
//! cross-check of the analytic modes): cubic Hermite Euler–Bernoulli elements with the
//! consistent mass matrix, DOFs (w, θ = dw/dx) at every node, w = 0 at the supports, the
//! rotations free. A series of simply supported spans and a continuous beam differ only in
//! whether the rotation at an inner support is one DOF shared by both spans (continuous) or
//! one per span (a hinge: simply supported spans end to end).
//!
//! Not used by the time integration (the analytic modes of `bridge.rs` and `continuous.rs`
//! are): the independent check of those modes and of the static deflections.

use crate::numeric::hermite;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

pub use crate::beam::span::{Continuity, Span};

/// The assembled model: the free DOFs' stiffness and mass, and where each node's (w, θ) is.
#[derive(Debug, Clone)]
pub struct BeamFe {
    /// Node positions from the left end \[m\] (a node at every support).
    pub x_m: Vec<f64>,
    /// Free-DOF index of each element's four DOFs (w₁, θ₁, w₂, θ₂); None = held (w at a support).
    pub element_dofs: Vec<[Option<usize>; 4]>,
    /// Element lengths \[m\] and the span of each element.
    pub element_length_m: Vec<f64>,
    pub element_span: Vec<usize>,
    pub stiffness: DMatrix<f64>,
    pub mass: DMatrix<f64>,
}

/// The 4×4 Hermite element stiffness (EI/h³ …) and consistent mass (m h/420 …) matrices.
pub fn element_matrices(h: f64, ei: f64, m: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let k = ei / (h * h * h);
    let ke = [
        [12.0 * k, 6.0 * h * k, -12.0 * k, 6.0 * h * k],
        [6.0 * h * k, 4.0 * h * h * k, -6.0 * h * k, 2.0 * h * h * k],
        [-12.0 * k, -6.0 * h * k, 12.0 * k, -6.0 * h * k],
        [6.0 * h * k, 2.0 * h * h * k, -6.0 * h * k, 4.0 * h * h * k],
    ];
    let c = m * h / 420.0;
    let me = [
        [156.0 * c, 22.0 * h * c, 54.0 * c, -13.0 * h * c],
        [
            22.0 * h * c,
            4.0 * h * h * c,
            13.0 * h * c,
            -3.0 * h * h * c,
        ],
        [54.0 * c, 13.0 * h * c, 156.0 * c, -22.0 * h * c],
        [
            -13.0 * h * c,
            -3.0 * h * h * c,
            -22.0 * h * c,
            4.0 * h * h * c,
        ],
    ];
    (ke, me)
}

impl BeamFe {
    /// Assemble `spans` with `elements_per_span` equal elements each.
    pub fn new(spans: &[Span], continuity: Continuity, elements_per_span: usize) -> BeamFe {
        assert!(!spans.is_empty() && elements_per_span > 0);
        // each element's length and right end (local), the last at the span's end exactly
        let cuts: Vec<Vec<(f64, f64)>> = spans
            .iter()
            .map(|span| {
                let h = span.length_m / elements_per_span as f64;
                (0..elements_per_span)
                    .map(|e| (h, (e + 1) as f64 * h))
                    .collect()
            })
            .collect();
        BeamFe::assemble(spans, continuity, &cuts)
    }

    /// Assemble `spans` with nodes at the supports and at the interior points `cuts[s]` of
    /// span s (local x, ascending, strictly inside): elements between consecutive nodes.
    pub fn with_cuts(spans: &[Span], continuity: Continuity, cuts: &[Vec<f64>]) -> BeamFe {
        assert!(!spans.is_empty() && cuts.len() == spans.len());
        let cuts: Vec<Vec<(f64, f64)>> = spans
            .iter()
            .zip(cuts)
            .map(|(span, c)| {
                let mut ends: Vec<f64> = c.clone();
                ends.push(span.length_m);
                let mut prev = 0.0;
                ends.iter()
                    .map(|&x| {
                        let h = x - prev;
                        prev = x;
                        (h, x)
                    })
                    .collect()
            })
            .collect();
        BeamFe::assemble(spans, continuity, &cuts)
    }

    /// Assemble with the elements (length, local right end) of every span.
    fn assemble(spans: &[Span], continuity: Continuity, cuts: &[Vec<(f64, f64)>]) -> BeamFe {
        let mut x_m = vec![0.0];
        let mut element_dofs = Vec::new();
        let mut element_length_m = Vec::new();
        let mut element_span = Vec::new();
        let mut next = 0usize;
        let mut fresh = || {
            next += 1;
            next - 1
        };
        // the left support: w held, θ free
        let mut left_w: Option<usize> = None;
        let mut left_t: Option<usize> = Some(fresh());
        let mut start = 0.0;
        for (s, span) in spans.iter().enumerate() {
            if s > 0 && continuity == Continuity::SimplySupported {
                // a hinge over the support: the new span gets a rotation of its own
                left_t = Some(fresh());
            }
            let count = cuts[s].len();
            for (e, &(h, end)) in cuts[s].iter().enumerate() {
                let last = e + 1 == count;
                let (w2, t2) = if last {
                    (None, Some(fresh()))
                } else {
                    (Some(fresh()), Some(fresh()))
                };
                element_dofs.push([left_w, left_t, w2, t2]);
                element_length_m.push(h);
                element_span.push(s);
                x_m.push(if last {
                    start + span.length_m
                } else {
                    start + end
                });
                (left_w, left_t) = (w2, t2);
            }
            start += span.length_m;
        }
        let n = next;
        let mut stiffness = DMatrix::zeros(n, n);
        let mut mass = DMatrix::zeros(n, n);
        for (e, dofs) in element_dofs.iter().enumerate() {
            let sp = &spans[element_span[e]];
            let (ke, me) = element_matrices(
                element_length_m[e],
                sp.flexural_rigidity_n_m2,
                sp.mass_per_length_kg_m,
            );
            for (a, da) in dofs.iter().enumerate() {
                let Some(i) = da else { continue };
                for (b, db) in dofs.iter().enumerate() {
                    let Some(j) = db else { continue };
                    stiffness[(*i, *j)] += ke[a][b];
                    mass[(*i, *j)] += me[a][b];
                }
            }
        }
        BeamFe {
            x_m,
            element_dofs,
            element_length_m,
            element_span,
            stiffness,
            mass,
        }
    }

    /// Number of free DOFs.
    pub fn dofs(&self) -> usize {
        self.stiffness.nrows()
    }

    /// The circular frequencies ω_j \[rad/s\] (ascending) and mass-normalised mode vectors
    /// (φᵀ M φ = 1) of K φ = ω² M φ, by Cholesky M = L Lᵀ and the symmetric eigenproblem of
    /// L⁻¹ K L⁻ᵀ.
    pub fn modes(&self) -> (Vec<f64>, Vec<DVector<f64>>) {
        let l = self
            .mass
            .clone()
            .cholesky()
            .expect("the consistent mass matrix is positive definite");
        let linv = l
            .l()
            .try_inverse()
            .expect("a Cholesky factor is invertible");
        let a = &linv * &self.stiffness * linv.transpose();
        let a = 0.5 * (&a + a.transpose());
        let eig = SymmetricEigen::new(a);
        let mut order: Vec<usize> = (0..self.dofs()).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let omegas = order
            .iter()
            .map(|&i| eig.eigenvalues[i].max(0.0).sqrt())
            .collect();
        let shapes = order
            .iter()
            .map(|&i| linv.transpose() * eig.eigenvectors.column(i))
            .collect();
        (omegas, shapes)
    }

    /// The static displacement under a point force `p_n` \[N\] (downward positive) at `x_m`:
    /// the nodal vector of K u = F, F the consistent load of the element holding x.
    pub fn static_point_load(&self, x_m: f64, p_n: f64) -> DVector<f64> {
        let mut f = DVector::zeros(self.dofs());
        let e = (0..self.element_dofs.len())
            .find(|&e| x_m <= self.x_m[e + 1] + 1e-12)
            .unwrap_or(self.element_dofs.len() - 1);
        let h = self.element_length_m[e];
        let s = ((x_m - self.x_m[e]) / h).clamp(0.0, 1.0);
        for (a, n) in hermite(s, h).iter().enumerate() {
            if let Some(i) = self.element_dofs[e][a] {
                f[i] += p_n * n;
            }
        }
        self.stiffness
            .clone()
            .cholesky()
            .expect("the supported beam is stiff")
            .solve(&f)
    }

    /// The deflection at `x_m` of the nodal vector `u` (Hermite interpolation in its element).
    pub fn deflection_at(&self, u: &DVector<f64>, x_m: f64) -> f64 {
        let e = (0..self.element_dofs.len())
            .find(|&e| x_m <= self.x_m[e + 1] + 1e-12)
            .unwrap_or(self.element_dofs.len() - 1);
        let h = self.element_length_m[e];
        let s = ((x_m - self.x_m[e]) / h).clamp(0.0, 1.0);
        hermite(s, h)
            .iter()
            .zip(&self.element_dofs[e])
            .map(|(n, d)| d.map_or(0.0, |i| n * u[i]))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const EI: f64 = 1.2e11;
    const M: f64 = 20_000.0;

    fn span(l: f64) -> Span {
        Span {
            length_m: l,
            flexural_rigidity_n_m2: EI,
            mass_per_length_kg_m: M,
        }
    }

    /// One simply supported span: ω_j = (jπ/L)² √(EI/m), the FE error falling as h⁴.
    #[test]
    fn one_span_converges_to_the_analytic_frequencies() {
        let l = 30.0;
        let exact = |j: usize| (j as f64 * PI / l).powi(2) * (EI / M).sqrt();
        let mut prev = f64::NAN;
        for ne in [4, 8, 16, 32] {
            let (w, _) = BeamFe::new(&[span(l)], Continuity::Continuous, ne).modes();
            let err = (w[0] - exact(1)).abs() / exact(1);
            if prev.is_finite() {
                let rate = (prev / err).log2();
                // measured rates 4.0 (h⁴ for the frequency of Hermite elements)
                assert!((rate - 4.0).abs() < 0.2, "ne = {ne}: rate {rate}");
            }
            prev = err;
        }
        // measured 6.4e-8 at 32 elements
        assert!(prev < 3e-7, "{prev:e}");
        // a series of two equal simply supported spans: each span's modes, twice (measured
        // 6.4e-8 for mode 1, 1.0e-6 for mode 2 = 16 × mode 1: the h⁴ law in the wavelength)
        let (w, _) = BeamFe::new(&[span(l), span(l)], Continuity::SimplySupported, 32).modes();
        assert!((w[0] - exact(1)).abs() / exact(1) < 3e-7);
        assert!((w[1] - exact(1)).abs() / exact(1) < 3e-7);
        assert!((w[2] - exact(2)).abs() / exact(2) < 3e-6);
        assert!((w[3] - exact(2)).abs() / exact(2) < 3e-6);
    }

    /// Two equal continuous spans: the antisymmetric modes are the single span's (sin), the
    /// symmetric ones have λL the roots of tan λL = tanh λL; central point load: the mid-span
    /// deflection 23 P L³ / (1536 EI).
    #[test]
    fn two_equal_continuous_spans_against_the_closed_forms() {
        let l = 25.0;
        let fe = BeamFe::new(&[span(l), span(l)], Continuity::Continuous, 40);
        let (w, _) = fe.modes();
        // tan x = tanh x: first root by bisection on tan x − tanh x in (π, 1.5π)
        let (mut a, mut b) = (PI + 1e-9, 1.5 * PI - 1e-9);
        for _ in 0..200 {
            let c = 0.5 * (a + b);
            if (c.tan() - c.tanh()) > 0.0 {
                b = c;
            } else {
                a = c;
            }
        }
        let lam = 0.5 * (a + b) / l;
        let sym = lam * lam * (EI / M).sqrt();
        let anti = (PI / l).powi(2) * (EI / M).sqrt();
        // ordering: the antisymmetric (π) before the symmetric (3.9266)
        // measured 2.6e-8 and 6.4e-8 (40 elements per span)
        assert!((w[0] - anti).abs() / anti < 2e-7, "{} vs {anti}", w[0]);
        assert!((w[1] - sym).abs() / sym < 5e-7, "{} vs {sym}", w[1]);
        let p = 1.0e5;
        let u = fe.static_point_load(0.5 * l, p);
        let d = fe.deflection_at(&u, 0.5 * l);
        let exact = 23.0 * p * l.powi(3) / (1536.0 * EI);
        // measured 5.6e-12: the Hermite element is exact for a beam under nodal point loads, so
        // only the round-off of the solve (K's condition grows as the element count⁴) is left
        assert!((d - exact).abs() / exact < 5e-11, "{d} vs {exact}");
    }
}
