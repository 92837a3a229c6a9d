//! Characteristic values of a metric from its samples: a distribution-free bound on a
//! fractile from order statistics, and a Gumbel (EV1) fit of the maxima.
//!
//! * **Order-statistic bound** (Wilks 1941): with n independent samples, the r-th smallest
//!   X₍ᵣ₎ exceeds the p-fractile with probability P(Bin(n, p) < r) = Σᵢ₌₀^{r−1} C(n,i) pⁱ(1−p)ⁿ⁻ⁱ,
//!   whatever the distribution. The bound is X₍ᵣ₎ for the smallest r with that probability at
//!   least the confidence γ; for p = γ = 0.95 it needs n ≥ 59 (r = n, the sample maximum), then
//!   n ≥ 93 for the second largest, 124 for the third, …. Below 59 it is unavailable.
//! * **Gumbel fit**: F(x) = exp(−exp(−(x − μ)/β)) by maximum likelihood (β solves
//!   β = x̄ − Σ xᵢ e^{−xᵢ/β} / Σ e^{−xᵢ/β}, by Newton's method from the moment estimate
//!   β₀ = s√6/π inside a bracket of the root, bisecting when a step leaves it — plain Newton can
//!   cycle on skewed samples; μ = −β ln(n⁻¹ Σ e^{−xᵢ/β})), its fractiles x_p = μ − β ln(−ln p), and two
//!   figures of fit: the Kolmogorov–Smirnov distance D between the fitted and the empirical
//!   distribution and the probability-plot correlation coefficient (the correlation of the
//!   sorted values with the fitted quantiles at the Gringorten positions (i − 0.44)/(n + 0.12)).
//!   D has no table p-value with fitted parameters; the report shows it for judgement.

use serde::Serialize;

/// Type-7 percentile of sorted values.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 1 {
        return sorted[0];
    }
    let h = (n - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The rank r (1-based, of the ascending sample) of the distribution-free upper bound of the
/// `p`-fractile at confidence `conf` from `n` samples; None when even the maximum is not
/// enough.
pub fn upper_bound_rank(n: usize, p: f64, conf: f64) -> Option<usize> {
    // P(Bin(n, p) < r) for r = 1 … n, accumulated in log space
    let (lp, lq) = (p.ln(), (1.0 - p).ln());
    let mut log_c = 0.0; // ln C(n, i)
    let mut cum = 0.0;
    for r in 1..=n {
        let i = r - 1;
        if i > 0 {
            log_c += ((n - i + 1) as f64).ln() - (i as f64).ln();
        }
        cum += (log_c + i as f64 * lp + (n - i) as f64 * lq).exp();
        if cum >= conf {
            return Some(r);
        }
    }
    None
}

/// The distribution-free 95 %-confidence upper bound of the 95 % fractile (None below 59
/// samples).
pub fn p95_upper95(sorted: &[f64]) -> Option<f64> {
    upper_bound_rank(sorted.len(), 0.95, 0.95).map(|r| sorted[r - 1])
}

/// A Gumbel (EV1, maxima) fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gumbel {
    /// Location μ.
    pub mu: f64,
    /// Scale β > 0.
    pub beta: f64,
    /// Fractiles of the fit.
    pub p95: f64,
    pub p99: f64,
    /// Kolmogorov–Smirnov distance of the fit from the sample.
    pub ks_d: f64,
    /// Probability-plot correlation coefficient (1 = on the line).
    pub ppcc: f64,
}

impl Gumbel {
    pub fn quantile(&self, p: f64) -> f64 {
        self.mu - self.beta * (-p.ln()).ln()
    }
    pub fn cdf(&self, x: f64) -> f64 {
        (-(-(x - self.mu) / self.beta).exp()).exp()
    }
}

/// The maximum-likelihood Gumbel fit of `xs` (None below three values, for equal values or
/// when Newton's method does not converge).
pub fn gumbel_fit(xs: &[f64]) -> Option<Gumbel> {
    let n = xs.len();
    if n < 3 || xs.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let nf = n as f64;
    let mean = xs.iter().sum::<f64>() / nf;
    let s = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt();
    if s.is_nan() || s <= 0.0 {
        return None;
    }
    // centred on the mean; the weights w = exp(−(z − z_min)/β) ≤ 1 never overflow, and the
    // ratio Σ z w / Σ w does not depend on the shift
    let z: Vec<f64> = xs.iter().map(|x| x - mean).collect();
    let zmin = z.iter().copied().fold(f64::INFINITY, f64::min);
    // g(β) = β + Σ z w / Σ w (z̄ = 0) is increasing, g(0⁺) = z_min < 0 < g(∞) = ∞; its root is
    // the ML β. Newton's step inside a bracket, bisection when the step leaves it.
    let g = |b: f64| -> (f64, f64) {
        let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
        for &zi in &z {
            let w = (-(zi - zmin) / b).exp();
            s0 += w;
            s1 += zi * w;
            s2 += zi * zi * w;
        }
        let r = s1 / s0;
        // d/dβ (s1/s0) = (s2 s0 − s1²)/(β² s0²) ≥ 0
        (b + r, 1.0 + (s2 * s0 - s1 * s1) / (b * b * s0 * s0))
    };
    let b0 = s * 6f64.sqrt() / std::f64::consts::PI;
    let (mut lo, mut hi) = (b0, b0);
    while g(lo).0 > 0.0 {
        lo /= 2.0;
        if lo < 1e-300 {
            return None;
        }
    }
    while g(hi).0 < 0.0 {
        hi *= 2.0;
        if !hi.is_finite() {
            return None;
        }
    }
    let mut b = b0;
    let mut converged = false;
    for _ in 0..200 {
        let (f, df) = g(b);
        if f == 0.0 {
            converged = true;
            break;
        }
        if f < 0.0 {
            lo = b;
        } else {
            hi = b;
        }
        let newton = b - f / df;
        let nb = if newton > lo && newton < hi && newton.is_finite() {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (nb - b).abs() <= 1e-14 * b || hi - lo <= 1e-15 * hi {
            b = nb;
            converged = true;
            break;
        }
        b = nb;
    }
    if !converged {
        return None;
    }
    // μ = x̄ − β ln(n⁻¹ Σ e^{−z/β}) = x̄ + z_min − β ln(n⁻¹ Σ w)
    let s0 = z.iter().map(|zi| (-(zi - zmin) / b).exp()).sum::<f64>() / nf;
    let mu = mean + zmin - b * s0.ln();
    let mut fit = Gumbel {
        mu,
        beta: b,
        p95: 0.0,
        p99: 0.0,
        ks_d: 0.0,
        ppcc: 0.0,
    };
    fit.p95 = fit.quantile(0.95);
    fit.p99 = fit.quantile(0.99);
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    fit.ks_d = sorted
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = fit.cdf(x);
            (f - i as f64 / nf).max((i + 1) as f64 / nf - f)
        })
        .fold(0.0, f64::max);
    let q: Vec<f64> = (0..n)
        .map(|i| fit.quantile((i as f64 + 1.0 - 0.44) / (nf + 0.12)))
        .collect();
    fit.ppcc = correlation(&sorted, &q);
    Some(fit)
}

/// Pearson's correlation coefficient.
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    sab / (saa * sbb).sqrt()
}

/// Ranks 1 … n of the values, ties given their mean rank.
pub fn ranks(x: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..x.len()).collect();
    idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]).then(a.cmp(&b)));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && x[idx[j + 1]] == x[idx[i]] {
            j += 1;
        }
        let mean = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            r[k] = mean;
        }
        i = j + 1;
    }
    r
}

/// Spearman's rank correlation (Pearson's on the mid-ranks); None below three pairs or for a
/// constant variable.
pub fn spearman(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() < 3 || a.len() != b.len() {
        return None;
    }
    let rho = correlation(&ranks(a), &ranks(b));
    rho.is_finite().then_some(rho)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_statistic_ranks_are_wilks_numbers() {
        // the sample sizes at which the k-th largest first bounds the 95 % fractile at 95 %
        // confidence (Wilks 1941; the tables of nuclear-safety practice): 59, 93, 124, 153, 181
        assert_eq!(upper_bound_rank(58, 0.95, 0.95), None);
        assert_eq!(upper_bound_rank(59, 0.95, 0.95), Some(59));
        assert_eq!(upper_bound_rank(92, 0.95, 0.95), Some(92));
        assert_eq!(upper_bound_rank(93, 0.95, 0.95), Some(92));
        assert_eq!(upper_bound_rank(123, 0.95, 0.95), Some(122));
        assert_eq!(upper_bound_rank(124, 0.95, 0.95), Some(122));
        assert_eq!(upper_bound_rank(152, 0.95, 0.95), Some(150));
        assert_eq!(upper_bound_rank(153, 0.95, 0.95), Some(150));
        assert_eq!(upper_bound_rank(181, 0.95, 0.95), Some(177));
        // 1 − 0.95⁵⁹ = 0.9515 ≥ 0.95 > 1 − 0.95⁵⁸ = 0.9490
        assert!(1.0 - 0.95f64.powi(59) >= 0.95 && 1.0 - 0.95f64.powi(58) < 0.95);
        // the median at 50 %: the rank just above n/2
        assert_eq!(upper_bound_rank(11, 0.5, 0.5), Some(6));
    }

    #[test]
    fn the_gumbel_fit_solves_the_likelihood_equations() {
        // a Gumbel sample by inversion at the plotting positions: μ = 1.2, β = 0.05
        let (mu, beta) = (1.2, 0.05);
        let n = 400;
        let xs: Vec<f64> = (0..n)
            .map(|i| mu - beta * (-((i as f64 + 0.5) / n as f64).ln()).ln())
            .collect();
        let f = gumbel_fit(&xs).unwrap();
        // the ML equations by themselves, w = e^{−(x−μ)/β}: ∂/∂μ: Σ w = n; ∂/∂β:
        // β = x̄ − Σ x w / n
        let e: Vec<f64> = xs.iter().map(|x| (-(x - f.mu) / f.beta).exp()).collect();
        let xbar = xs.iter().sum::<f64>() / n as f64;
        let xw: f64 = xs.iter().zip(&e).map(|(x, w)| x * w).sum::<f64>() / n as f64;
        let (r_mu, r_beta) = (e.iter().sum::<f64>() / n as f64 - 1.0, f.beta - (xbar - xw));
        // measured 1.9e-15 and 2.4e-15
        assert!(
            r_mu.abs() < 2e-14 && r_beta.abs() < 3e-14,
            "{r_mu:e} {r_beta:e}"
        );
        // close to the generating parameters (a quantile sample: measured 3.1e-6 and 1.9e-3
        // relative)
        assert!((f.mu - mu).abs() / mu < 3e-5, "{f:?}");
        assert!((f.beta - beta).abs() / beta < 2e-2, "{f:?}");
        // fractiles from the closed form; a good fit's figures
        assert!((f.p99 - (f.mu - f.beta * (-(0.99f64).ln()).ln())).abs() < 1e-15);
        assert!(f.ks_d < 0.01 && f.ppcc > 0.999, "{f:?}");
        // a sample far from Gumbel (uniform) fits worse
        let u: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
        let fu = gumbel_fit(&u).unwrap();
        assert!(fu.ks_d > 5.0 * f.ks_d && fu.ppcc < f.ppcc, "{fu:?}");
        assert!(gumbel_fit(&[1.0, 1.0, 1.0]).is_none() && gumbel_fit(&[1.0, 2.0]).is_none());
        // a strongly left-skewed sample, on which plain Newton cycles between two values of β:
        // the bracketed iteration converges and the likelihood equations hold
        let mut skew = vec![1.0; 99];
        skew.push(0.0);
        let f = gumbel_fit(&skew).expect("converges");
        let e: Vec<f64> = skew.iter().map(|x| (-(x - f.mu) / f.beta).exp()).collect();
        let xbar = skew.iter().sum::<f64>() / 100.0;
        let xw: f64 = skew.iter().zip(&e).map(|(x, w)| x * w).sum::<f64>() / 100.0;
        let (r_mu, r_beta) = (e.iter().sum::<f64>() / 100.0 - 1.0, f.beta - (xbar - xw));
        // measured 4.4e-16 and 8.3e-16; and the figures of fit say it is no Gumbel sample
        // (D = 0.52, PPCC = 0.18)
        assert!(
            r_mu.abs() < 5e-15 && r_beta.abs() < 8e-15,
            "{f:?}: {r_mu:e} {r_beta:e}"
        );
        assert!(f.ks_d > 0.4 && f.ppcc < 0.5);
    }

    #[test]
    fn spearman_of_monotone_and_tied_data() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(spearman(&a, &[2.0, 4.0, 8.0, 16.0, 32.0]), Some(1.0));
        assert_eq!(spearman(&a, &[5.0, 4.0, 3.0, 2.0, 1.0]), Some(-1.0));
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), [3.5, 1.0, 3.5, 2.0]);
        // ρ = 1 − 6 Σd²/(n(n²−1)) without ties: d = (0, 0, 1, −1, 0) → 1 − 12/120 = 0.9
        let r = spearman(&a, &[1.0, 2.0, 4.0, 3.0, 5.0]).unwrap();
        assert!((r - 0.9).abs() < 1e-15);
        assert_eq!(spearman(&a, &[1.0; 5]), None);
    }
}
