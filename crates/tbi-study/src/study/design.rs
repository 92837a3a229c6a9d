//! Uncertain design parameters: their distributions and the sampling designs (plain Monte
//! Carlo and Latin hypercube).
//!
//! Sample i of a study draws one value of every random parameter. The values depend only on
//! the study seed, the design and i (for a Latin hypercube also on the hypercube the sample
//! belongs to: its first sample and size), never on the grid point — every grid point sees the
//! same parameter values in sample i (common random numbers) — and never on the roughness
//! phases of sample i, which come from another stream ([`crate::study::sample_seed`]).
//!
//! * **Uniform numbers**: u = (k + ½)·2⁻⁵² from the top 52 bits k of a ChaCha8 word (exact
//!   in a double), so 0 < u < 1 always and every quantile function below is finite.
//! * **Monte Carlo** (`"mc"`): ChaCha8 keyed by sha256("tbi random_parameters mc" ‖ seed),
//!   stream i; the k-th word gives parameter k.
//! * **Latin hypercube** (`"lhs"`, McKay, Beckman & Conover 1979): for a hypercube of n
//!   samples starting at sample o and for parameter k, a ChaCha8 keyed by
//!   sha256("tbi random_parameters lhs" ‖ seed ‖ o ‖ n), stream k, draws a permutation π of
//!   0..n (Fisher–Yates, j = ⌊w·(i+1)/2⁶⁴⌋) and then n jitters uⱼ; sample o + j takes
//!   u = (π(j) + uⱼ)/n, one value in each of the n equiprobable strata.
//! * The value is the distribution's quantile F⁻¹(u).

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use statrs::distribution::{ContinuousCDF, Normal};

/// One uncertain parameter as written: a dotted path into the case and its distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomParameter {
    pub path: String,
    pub distribution: Distribution,
}

/// A distribution of an uncertain parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on \[low, high\].
    Uniform { low: f64, high: f64 },
    /// Normal with this mean and standard deviation.
    Normal { mean: f64, std: f64 },
    /// Lognormal with this mean and standard deviation of the variable itself (not of its
    /// logarithm): σ² = ln(1 + (std/mean)²), μ = ln(mean) − σ²/2.
    Lognormal { mean: f64, std: f64 },
    /// The normal (mean, std) restricted to \[low, high\] (mean and std are those of the
    /// untruncated normal).
    TruncatedNormal {
        mean: f64,
        std: f64,
        low: f64,
        high: f64,
    },
}

/// The sampling design of the random parameters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Design {
    /// Independent draws per sample (plain Monte Carlo).
    #[default]
    Mc,
    /// A Latin hypercube over the samples of a point (each adaptive round its own).
    Lhs,
    /// Saltelli's design for Sobol indices: `samples` base rows, d + 2 jobs each
    /// ([`crate::analysis::sobol`]).
    Saltelli,
}

fn std_normal() -> Normal {
    Normal::new(0.0, 1.0).expect("standard normal")
}

/// Φ at the standardised bounds of a truncated normal: (Φ((low − mean)/std), Φ((high − mean)/std)).
fn truncation(mean: f64, std: f64, low: f64, high: f64) -> (f64, f64) {
    let n = std_normal();
    (n.cdf((low - mean) / std), n.cdf((high - mean) / std))
}

impl Distribution {
    /// Why the distribution's parameters are not valid, if they are not.
    pub fn check(&self) -> Result<(), String> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match *self {
            Distribution::Uniform { low, high } => {
                if !finite(&[low, high]) || low >= high {
                    return Err(format!(
                        "uniform needs finite low < high, got low = {low}, high = {high}"
                    ));
                }
            }
            Distribution::Normal { mean, std } => {
                if !finite(&[mean, std]) || std <= 0.0 {
                    return Err(format!(
                        "normal needs a finite mean and std > 0, got mean = {mean}, std = {std}"
                    ));
                }
            }
            Distribution::Lognormal { mean, std } => {
                if !finite(&[mean, std]) || mean <= 0.0 || std <= 0.0 {
                    return Err(format!(
                        "lognormal needs mean > 0 and std > 0 (of the variable), got mean = {mean}, std = {std}"
                    ));
                }
            }
            Distribution::TruncatedNormal {
                mean,
                std,
                low,
                high,
            } => {
                if !finite(&[mean, std, low, high]) || std <= 0.0 || low >= high {
                    return Err(format!(
                        "truncated_normal needs std > 0 and finite low < high, got mean = {mean}, std = {std}, low = {low}, high = {high}"
                    ));
                }
                let (a, b) = truncation(mean, std, low, high);
                let mass = b - a;
                if mass < 1e-12 {
                    return Err(format!(
                        "truncated_normal: [{low}, {high}] holds a probability of {mass:e} of normal({mean}, {std}); at least 1e-12 is needed"
                    ));
                }
            }
        }
        Ok(())
    }

    /// The quantile F⁻¹(u), 0 < u < 1.
    pub fn quantile(&self, u: f64) -> f64 {
        let n = std_normal();
        match *self {
            Distribution::Uniform { low, high } => low + u * (high - low),
            Distribution::Normal { mean, std } => mean + std * n.inverse_cdf(u),
            Distribution::Lognormal { mean, std } => {
                let (mu, sigma) = self.log_parameters().unwrap_or((mean.ln(), std));
                (mu + sigma * n.inverse_cdf(u)).exp()
            }
            Distribution::TruncatedNormal {
                mean,
                std,
                low,
                high,
            } => {
                let (a, b) = truncation(mean, std, low, high);
                (mean + std * n.inverse_cdf(a + u * (b - a))).clamp(low, high)
            }
        }
    }

    /// The distribution function F(x).
    pub fn cdf(&self, x: f64) -> f64 {
        let n = std_normal();
        match *self {
            Distribution::Uniform { low, high } => ((x - low) / (high - low)).clamp(0.0, 1.0),
            Distribution::Normal { mean, std } => n.cdf((x - mean) / std),
            Distribution::Lognormal { .. } => {
                let (mu, sigma) = self.log_parameters().expect("lognormal");
                if x <= 0.0 {
                    0.0
                } else {
                    n.cdf((x.ln() - mu) / sigma)
                }
            }
            Distribution::TruncatedNormal {
                mean,
                std,
                low,
                high,
            } => {
                let (a, b) = truncation(mean, std, low, high);
                ((std_normal().cdf((x.clamp(low, high) - mean) / std) - a) / (b - a))
                    .clamp(0.0, 1.0)
            }
        }
    }

    /// (μ, σ) of ln X for a lognormal.
    pub fn log_parameters(&self) -> Option<(f64, f64)> {
        match *self {
            Distribution::Lognormal { mean, std } => {
                let s2 = (1.0 + (std / mean).powi(2)).ln();
                Some((mean.ln() - 0.5 * s2, s2.sqrt()))
            }
            _ => None,
        }
    }

    /// The median, a value every distribution can take (used to check the path).
    pub fn median(&self) -> f64 {
        self.quantile(0.5)
    }
}

/// A uniform number in (0, 1) from a 64-bit word.
fn unit(w: u64) -> f64 {
    ((w >> 12) as f64 + 0.5) * (1.0 / (1u64 << 52) as f64)
}

fn keyed(label: &str, words: &[u64]) -> ChaCha8Rng {
    let mut h = Sha256::new();
    h.update(label.as_bytes());
    for w in words {
        h.update(w.to_le_bytes());
    }
    ChaCha8Rng::from_seed(h.finalize().into())
}

/// The uniform numbers of `sample` under plain Monte Carlo, one per parameter.
pub fn mc_uniforms(seed: u64, sample: u64, dims: usize) -> Vec<f64> {
    keyed_uniforms("tbi random_parameters mc", seed, sample, dims)
}

/// `count` uniform numbers of stream `stream` of ChaCha8 keyed by sha256(label ‖ seed).
pub fn keyed_uniforms(label: &str, seed: u64, stream: u64, count: usize) -> Vec<f64> {
    let mut r = keyed(label, &[seed]);
    r.set_stream(stream);
    (0..count).map(|_| unit(r.next_u64())).collect()
}

/// The uniform numbers of the `size` samples of the Latin hypercube that starts at sample
/// `first`: `out[j][k]` for sample first + j and parameter k.
pub fn lhs_uniforms(seed: u64, first: u64, size: usize, dims: usize) -> Vec<Vec<f64>> {
    let mut out = vec![vec![0.0; dims]; size];
    for k in 0..dims {
        let mut r = keyed("tbi random_parameters lhs", &[seed, first, size as u64]);
        r.set_stream(k as u64);
        let mut perm: Vec<usize> = (0..size).collect();
        for i in (1..size).rev() {
            let j = ((r.next_u64() as u128 * (i as u128 + 1)) >> 64) as usize;
            perm.swap(i, j);
        }
        for (j, row) in out.iter_mut().enumerate() {
            row[k] = (perm[j] as f64 + unit(r.next_u64())) / size as f64;
        }
    }
    out
}

/// The sample's row and role (0: A, 1: B, 2 + i: AB⁽ⁱ⁾) in a design of `dims` parameters.
pub fn row_role(sample: u64, dims: usize) -> (u64, usize) {
    let k = dims as u64 + 2;
    (sample / k, (sample % k) as usize)
}

/// The uniform numbers of a sample of the Saltelli design: A's row for role 0, B's for 1,
/// A's with column i from B for 2 + i.
pub fn saltelli_uniforms(seed: u64, sample: u64, dims: usize) -> Vec<f64> {
    let (row, role) = row_role(sample, dims);
    let ab = keyed_uniforms("tbi random_parameters saltelli", seed, row, 2 * dims);
    let (a, b) = ab.split_at(dims);
    match role {
        0 => a.to_vec(),
        1 => b.to_vec(),
        r => {
            let mut x = a.to_vec();
            x[r - 2] = b[r - 2];
            x
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One distribution of each kind.
    fn four() -> [Distribution; 4] {
        [
            Distribution::Uniform {
                low: 0.01,
                high: 0.03,
            },
            Distribution::Normal {
                mean: 25000.0,
                std: 1500.0,
            },
            Distribution::Lognormal {
                mean: 2.0,
                std: 0.5,
            },
            Distribution::TruncatedNormal {
                mean: 0.02,
                std: 0.01,
                low: 0.005,
                high: 0.05,
            },
        ]
    }

    #[test]
    fn quantiles_invert_the_distribution_functions() {
        let ds = four();
        for d in ds {
            d.check().unwrap();
            for u in [1e-9, 0.01, 0.3, 0.5, 0.77, 0.999] {
                let x = d.quantile(u);
                // measured ≤ 3e-10 (statrs' erfc inverse); the tail 1e-9 is the hardest
                assert!((d.cdf(x) - u).abs() < 1e-9 * u.max(1e-3) * 1e3, "{d:?} {u}");
            }
        }
        // lognormal: the mean and std of the variable, E X = exp(μ + σ²/2)
        let (mu, s) = ds[2].log_parameters().unwrap();
        assert!(((mu + 0.5 * s * s).exp() - 2.0).abs() < 1e-14);
        assert!((((s * s).exp() - 1.0).sqrt() * 2.0 - 0.5).abs() < 1e-14);
        // truncated: the bounds hold
        assert!(ds[3].quantile(1e-15) >= 0.005 && ds[3].quantile(1.0 - 1e-15) <= 0.05);
    }

    #[test]
    fn bad_distributions_say_why() {
        let bad = [
            (
                Distribution::Uniform {
                    low: 1.0,
                    high: 1.0,
                },
                "low < high",
            ),
            (
                Distribution::Normal {
                    mean: 0.0,
                    std: 0.0,
                },
                "std > 0",
            ),
            (
                Distribution::Lognormal {
                    mean: -1.0,
                    std: 1.0,
                },
                "mean > 0",
            ),
            (
                Distribution::TruncatedNormal {
                    mean: 0.0,
                    std: 1.0,
                    low: 40.0,
                    high: 41.0,
                },
                "probability",
            ),
        ];
        for (d, why) in bad {
            assert!(d.check().unwrap_err().contains(why), "{d:?}");
        }
    }

    #[test]
    fn a_latin_hypercube_has_one_sample_in_each_stratum() {
        for size in [1, 2, 7, 50] {
            let u = lhs_uniforms(11, 30, size, 3);
            for k in 0..3 {
                let mut strata: Vec<usize> = u
                    .iter()
                    .map(|r| (r[k] * size as f64).floor() as usize)
                    .collect();
                strata.sort_unstable();
                assert_eq!(strata, (0..size).collect::<Vec<_>>());
            }
        }
        // the hypercube depends on its place and size; the columns differ
        assert_ne!(lhs_uniforms(11, 0, 7, 2), lhs_uniforms(11, 7, 7, 2));
        let u = lhs_uniforms(11, 0, 7, 2);
        assert!(u.iter().any(|r| r[0] != r[1]));
    }

    /// Kolmogorov–Smirnov statistic of values against F.
    fn ks(values: &mut [f64], d: &Distribution) -> f64 {
        values.sort_by(f64::total_cmp);
        let n = values.len() as f64;
        values
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let f = d.cdf(x);
                (f - i as f64 / n).max((i + 1) as f64 / n - f)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn marginals_follow_their_distributions_kolmogorov_smirnov() {
        let ds = four();
        let n = 2000;
        // Monte Carlo: below the 5 % critical value 1.358/√n = 0.0304 (measured 0.0250,
        // 0.0153, 0.0130, 0.0149: a draw, not a tolerance; a broken quantile gives D ≫ 0.03)
        for (k, d) in ds.iter().enumerate() {
            let mut x: Vec<f64> = (0..n)
                .map(|i| d.quantile(mc_uniforms(42, i as u64, 4)[k]))
                .collect();
            let dn = ks(&mut x, d);
            assert!(dn < 1.358 / (n as f64).sqrt(), "mc {d:?}: D = {dn}");
        }
        // Latin hypercube: one value per stratum bounds D by 1/n = 5e-4 (measured 4.9998e-4)
        let u = lhs_uniforms(42, 0, n, 4);
        for (k, d) in ds.iter().enumerate() {
            let mut x: Vec<f64> = u.iter().map(|r| d.quantile(r[k])).collect();
            let dn = ks(&mut x, d);
            assert!(dn <= 1.0 / n as f64 + 1e-9, "lhs {d:?}: D = {dn}");
        }
    }

    #[test]
    fn monte_carlo_numbers_depend_on_seed_and_sample_only() {
        assert_eq!(mc_uniforms(3, 5, 4), mc_uniforms(3, 5, 4));
        assert_eq!(mc_uniforms(3, 5, 4)[..2], mc_uniforms(3, 5, 2)[..]);
        assert_ne!(mc_uniforms(3, 5, 2), mc_uniforms(3, 6, 2));
        assert_ne!(mc_uniforms(3, 5, 2), mc_uniforms(4, 5, 2));
        assert!(mc_uniforms(3, 5, 100).iter().all(|&u| u > 0.0 && u < 1.0));
        // the extremes stay inside (0, 1): (2⁵² − ½)·2⁻⁵² is exact
        assert_eq!(unit(0), 0.5 / (1u64 << 52) as f64);
        assert_eq!(unit(u64::MAX), 1.0 - 0.5 / (1u64 << 52) as f64);
    }
}
