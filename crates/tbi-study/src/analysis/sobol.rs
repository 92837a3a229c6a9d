//! Variance-based sensitivity: first-order and total Sobol indices from a Saltelli design, with
//! bootstrap confidence intervals.
//!
//! **Design** (`"design": "saltelli"`, Saltelli 2002; Saltelli et al. 2010): `samples` = N
//! base rows; row b draws 2d uniform numbers (ChaCha8 keyed by sha256("tbi random_parameters
//! saltelli" ‖ seed), stream b), the first d a row of matrix A, the last d a row of B. The
//! N(d + 2) jobs of a grid point are, for each row b, A_b, B_b and AB⁽ⁱ⁾_b (A_b with its column i
//! from B_b), i = 1 … d: sample s is row b = ⌊s/(d + 2)⌋, role s mod (d + 2) (0: A, 1: B,
//! 2 + i: AB⁽ⁱ⁾).
//!
//! **Estimators**, with f̄ and V the mean and variance of the 2N values f(A), f(B) (divisor
//! 2N − 1): first order Sᵢ = N⁻¹ Σ_b (f(B_b) − f̄)(f(AB⁽ⁱ⁾_b) − f(A_b)) / V (Saltelli et al.
//! 2010, Table 2 (b); centring f(B) leaves the expectation unchanged, as E[f(AB⁽ⁱ⁾) − f(A)] = 0,
//! and removes the variance a large mean adds — a DAF near 2 with a spread of a few per cent);
//! total S_Tᵢ = (2N)⁻¹ Σ_b (f(A_b) − f(AB⁽ⁱ⁾_b))² / V (Jansen 1999).
//!
//! **Roughness**: the random roughness of a job is that of its row (the roughness seed of
//! sample b), held fixed within the row. A and AB⁽ⁱ⁾ then differ in xᵢ alone, so S_Tᵢ is the
//! exact total index of xᵢ with the roughness among the other inputs; and Sᵢ estimates
//! (V(E[f | xᵢ, roughness]) − V(E[f | roughness]))/V: the first-order effect of xᵢ together with
//! its interaction with the roughness. 1 − Σ S_Tᵢ bounds from below what the roughness alone
//! explains.
//!
//! **Intervals**: 95 % percentile intervals of B = 1000 bootstrap replicates that resample the
//! N rows with replacement (ChaCha8 keyed by the study seed, so they are reproducible).

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

pub use crate::study::design::{row_role, saltelli_uniforms};

/// Bootstrap replicates of the intervals.
pub const BOOTSTRAP: usize = 1000;

/// One index with its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Index {
    pub value: f64,
    pub ci95_low: f64,
    pub ci95_high: f64,
}

/// The indices of one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Indices {
    pub first: Index,
    pub total: Index,
}

/// (first, total) of every parameter from the rows `rows` of (f(A), f(B), f(AB⁽ⁱ⁾) for each i).
fn estimate(ya: &[f64], yb: &[f64], yab: &[Vec<f64>], rows: &[usize]) -> Vec<(f64, f64)> {
    let n = rows.len() as f64;
    let all: Vec<f64> = rows.iter().flat_map(|&r| [ya[r], yb[r]]).collect();
    let m = all.iter().sum::<f64>() / all.len() as f64;
    let v = all.iter().map(|y| (y - m).powi(2)).sum::<f64>() / (all.len() as f64 - 1.0);
    yab.iter()
        .map(|yi| {
            let first = rows
                .iter()
                .map(|&r| (yb[r] - m) * (yi[r] - ya[r]))
                .sum::<f64>()
                / n
                / v;
            let total = rows.iter().map(|&r| (ya[r] - yi[r]).powi(2)).sum::<f64>() / (2.0 * n) / v;
            (first, total)
        })
        .collect()
}

/// Sobol indices with bootstrap intervals from f(A) `ya`, f(B) `yb` and f(AB⁽ⁱ⁾) `yab[i]`
/// (N rows each); None below 3 rows or without variance.
pub fn sobol_indices(ya: &[f64], yb: &[f64], yab: &[Vec<f64>], seed: u64) -> Option<Vec<Indices>> {
    let n = ya.len();
    if n < 3 || yb.len() != n || yab.iter().any(|y| y.len() != n) {
        return None;
    }
    let rows: Vec<usize> = (0..n).collect();
    let point = estimate(ya, yb, yab, &rows);
    if point.iter().any(|(f, t)| !f.is_finite() || !t.is_finite()) {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut reps: Vec<Vec<(f64, f64)>> = Vec::with_capacity(BOOTSTRAP);
    let mut pick = vec![0usize; n];
    for _ in 0..BOOTSTRAP {
        for p in pick.iter_mut() {
            *p = ((rng.next_u64() as u128 * n as u128) >> 64) as usize;
        }
        reps.push(estimate(ya, yb, yab, &pick));
    }
    let interval = |mut xs: Vec<f64>, value: f64| {
        xs.retain(|x| x.is_finite());
        xs.sort_by(f64::total_cmp);
        if xs.is_empty() {
            return Index {
                value,
                ci95_low: f64::NAN,
                ci95_high: f64::NAN,
            };
        }
        Index {
            value,
            ci95_low: crate::analysis::extremes::percentile(&xs, 0.025),
            ci95_high: crate::analysis::extremes::percentile(&xs, 0.975),
        }
    };
    Some(
        point
            .iter()
            .enumerate()
            .map(|(i, &(f, t))| Indices {
                first: interval(reps.iter().map(|r| r[i].0).collect(), f),
                total: interval(reps.iter().map(|r| r[i].1).collect(), t),
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The Ishigami function (a = 7, b = 0.1) on [−π, π]³.
    fn ishigami(x: &[f64]) -> f64 {
        x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
    }

    #[test]
    fn sobol_indices_of_the_ishigami_function() {
        // analytic (Ishigami & Homma 1990; e.g. Saltelli et al. 2010 / Sobol' 2007):
        // V = a²/8 + b π⁴/5 + b² π⁸/18 + 1/2, V1 = (1 + b π⁴/5)²/2, V2 = a²/8,
        // V13 = b² π⁸ (1/18 − 1/50)
        let (a, b) = (7.0f64, 0.1f64);
        let v = a * a / 8.0 + b * PI.powi(4) / 5.0 + b * b * PI.powi(8) / 18.0 + 0.5;
        let v1 = (1.0 + b * PI.powi(4) / 5.0).powi(2) / 2.0;
        let v2 = a * a / 8.0;
        let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
        let want_first = [v1 / v, v2 / v, 0.0];
        let want_total = [(v1 + v13) / v, v2 / v, v13 / v];
        // the textbook values 0.3139, 0.4424, 0; 0.5576, 0.4424, 0.2437
        assert!((want_first[0] - 0.3139).abs() < 1e-4 && (want_total[2] - 0.2437).abs() < 1e-4);

        let n = 20_000u64;
        let d = 3;
        let f = |s: u64| {
            let u = saltelli_uniforms(9, s, d);
            ishigami(&u.iter().map(|u| -PI + 2.0 * PI * u).collect::<Vec<_>>())
        };
        let k = d as u64 + 2;
        let ya: Vec<f64> = (0..n).map(|r| f(r * k)).collect();
        let yb: Vec<f64> = (0..n).map(|r| f(r * k + 1)).collect();
        let yab: Vec<Vec<f64>> = (0..d)
            .map(|i| (0..n).map(|r| f(r * k + 2 + i as u64)).collect())
            .collect();
        let ix = sobol_indices(&ya, &yb, &yab, 1).unwrap();
        for i in 0..d {
            let (s, st) = (ix[i].first, ix[i].total);
            // N = 20 000: measured errors 3.3e-3, 1.7e-3, 1.9e-4 (first) and 8.5e-3, 1.3e-3,
            // 1.6e-3 (total)
            assert!((s.value - want_first[i]).abs() < 0.02, "S{} = {s:?}", i + 1);
            assert!(
                (st.value - want_total[i]).abs() < 0.03,
                "ST{} = {st:?}",
                i + 1
            );
            // the intervals hold the values they estimate and the analytic index
            assert!(s.ci95_low <= s.value && s.value <= s.ci95_high);
            assert!(st.ci95_low <= st.value && st.value <= st.ci95_high);
            assert!(s.ci95_low - 0.01 < want_first[i] && want_first[i] < s.ci95_high + 0.01);
            assert!(st.ci95_low - 0.01 < want_total[i] && want_total[i] < st.ci95_high + 0.01);
        }
    }

    #[test]
    fn rows_and_roles_of_the_design() {
        assert_eq!(row_role(0, 2), (0, 0));
        assert_eq!(row_role(3, 2), (0, 3));
        assert_eq!(row_role(4, 2), (1, 0));
        let (a, b) = (saltelli_uniforms(5, 8, 2), saltelli_uniforms(5, 9, 2));
        let ab1 = saltelli_uniforms(5, 10, 2);
        let ab2 = saltelli_uniforms(5, 11, 2);
        assert_eq!((ab1[0], ab1[1]), (b[0], a[1]));
        assert_eq!((ab2[0], ab2[1]), (a[0], b[1]));
        assert!(a[0] != b[0] && a[1] != b[1]);
    }
}
