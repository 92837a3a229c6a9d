//! The study file as the user writes it: its blocks, samples, targets and axes, parsed with
//! unknown fields refused.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::study::design::{Design, RandomParameter};

/// A study file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Study name (used in reports).
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Assumptions the study makes (shown in reports).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub assumptions: Vec<String>,
    /// Study seed: sample i's roughness seed derives from (seed, i).
    pub seed: u64,
    /// Monte Carlo samples per grid point with random roughness or random parameters: a
    /// number (≥ 1), or adaptive rounds until confidence targets hold ([`Samples`]).
    #[serde(default)]
    pub samples: Samples,
    /// Uncertain design parameters: a path into the case and a distribution each; sample i
    /// draws one value of each ([`crate::study::design`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub random_parameters: Vec<RandomParameter>,
    /// How the random parameters are sampled: `mc` (default) or `lhs`.
    #[serde(default, skip_serializing_if = "is_default")]
    pub design: Design,
    /// The base case (the `tbi simulate` schema, partial; defaults as there).
    #[serde(default = "empty_object")]
    pub base: Value,
    /// The axes of the grid, first outermost.
    #[serde(default)]
    pub grid: Vec<AxisSpec>,
    /// Jobs whose time histories are kept: each entry maps paths (and optionally `sample`)
    /// to values; a job matching every pair of an entry keeps its history.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub keep_history: Vec<Map<String, Value>>,
}

pub(crate) fn is_default<T: Default + PartialEq>(x: &T) -> bool {
    *x == T::default()
}

/// The samples of a random grid point: a fixed number, or adaptive rounds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Samples {
    Fixed(u64),
    Adaptive(AdaptiveSpec),
}

impl<'de> Deserialize<'de> for Samples {
    /// A whole number, or an object read strictly as [`AdaptiveSpec`] (unknown fields named).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        match Value::deserialize(d)? {
            Value::Number(n) => n.as_u64().map(Samples::Fixed).ok_or_else(|| {
                D::Error::custom(format!(
                    "`samples` must be a whole number >= 1 or an object {{min, max, batch, until}}, got {n}"
                ))
            }),
            v @ Value::Object(_) => serde_json::from_value::<AdaptiveSpec>(v)
                .map(Samples::Adaptive)
                .map_err(|e| D::Error::custom(format!("adaptive `samples`: {e}"))),
            other => Err(D::Error::custom(format!(
                "`samples` must be a whole number >= 1 or an object {{min, max, batch, until}}, got {other}"
            ))),
        }
    }
}

impl std::fmt::Display for Samples {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Samples::Fixed(n) => write!(f, "{n}"),
            Samples::Adaptive(a) => write!(
                f,
                "adaptive, {} then rounds of {} up to {}",
                a.min, a.batch, a.max
            ),
        }
    }
}

impl Default for Samples {
    fn default() -> Self {
        Samples::Fixed(1)
    }
}

/// Adaptive samples: rounds of `batch` after a first round of `min`, until every target of
/// `until` holds or `max` samples are used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveSpec {
    pub min: u64,
    pub max: u64,
    pub batch: u64,
    pub until: Vec<Target>,
}

/// A confidence target on the mean of a metric: the Student-t 95 % half-width at most
/// `ci95_half_width` (absolute, in the metric's unit) or `ci95_half_width_rel` times |mean|.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    pub metric: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ci95_half_width: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ci95_half_width_rel: Option<f64>,
}

impl Samples {
    /// The samples of the first round (all of them when fixed).
    pub fn first(&self) -> u64 {
        match self {
            Samples::Fixed(n) => *n,
            Samples::Adaptive(a) => a.min,
        }
    }
    /// The most samples a point can use.
    pub fn most(&self) -> u64 {
        match self {
            Samples::Fixed(n) => *n,
            Samples::Adaptive(a) => a.max,
        }
    }
    /// The round (first sample, size) sample `s` belongs to; None beyond the most samples.
    pub fn round_of(&self, s: u64) -> Option<(u64, u64)> {
        match self {
            Samples::Fixed(n) => (s < *n).then_some((0, *n)),
            Samples::Adaptive(a) if s >= a.max => None,
            Samples::Adaptive(a) if s < a.min => Some((0, a.min)),
            Samples::Adaptive(a) => {
                let first = a.min + (s - a.min) / a.batch * a.batch;
                Some((first, a.batch.min(a.max - first)))
            }
        }
    }

    /// The rounds as (first sample, size), up to the most samples: each round is its own
    /// Latin hypercube under `"design": "lhs"`.
    pub fn rounds(&self) -> Vec<(u64, u64)> {
        match self {
            Samples::Fixed(n) => vec![(0, *n)],
            Samples::Adaptive(a) => {
                let mut out = vec![(0, a.min)];
                let mut n = a.min;
                while n < a.max {
                    let k = a.batch.min(a.max - n);
                    out.push((n, k));
                    n += k;
                }
                out
            }
        }
    }
}

pub(crate) fn empty_object() -> Value {
    Value::Object(Map::new())
}

/// One axis as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<Value>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<RangeSpec>,
    /// Axes whose values move together (equal lengths).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zip: Option<Vec<AxisSpec>>,
    /// Display name of the axis (default: its path, or the paths joined by `+`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Display labels of the values (as many as values).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels: Option<Vec<String>>,
    /// The values from a catalogue file (relative to the study file): with `path: "bridge"` a
    /// bridge CSV (one simply supported span per row, labelled by its `id`), with
    /// `path: "vehicle"` (or `"vehicle.train"`) train formations as axle lists (a CSV with a
    /// `formation` column or a folder of CSV files), each a train of moving axle loads
    /// labelled by its name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub catalogue: Option<String>,
}

/// An inclusive range from, from + step, …, ≤ to (exact in decimal).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    pub from: f64,
    pub to: f64,
    pub step: f64,
}

/// Decimal places of the shortest representation of x.
pub(crate) fn decimals(x: f64) -> usize {
    let s = format!("{x}");
    if s.contains('e') {
        return 12;
    }
    s.split('.').nth(1).map_or(0, |f| f.len())
}

impl RangeSpec {
    /// The values, computed as from + i·step rounded to the inputs' decimal precision.
    pub fn values(&self, field: &str) -> Result<Vec<f64>, String> {
        if !(self.from.is_finite() && self.to.is_finite() && self.step.is_finite()) {
            return Err(format!("{field}: from, to and step must be finite"));
        }
        if self.step <= 0.0 {
            return Err(format!("{field}.step must be > 0, got {}", self.step));
        }
        if self.to < self.from {
            return Err(format!(
                "{field}: to ({}) must be >= from ({})",
                self.to, self.from
            ));
        }
        let d = decimals(self.from)
            .max(decimals(self.step))
            .max(decimals(self.to));
        let n = ((self.to - self.from) / self.step + 1e-9).floor() as usize + 1;
        if n > 1_000_000 {
            return Err(format!("{field}: {n} values is more than 1e6"));
        }
        Ok((0..n)
            .map(|i| {
                let x = self.from + i as f64 * self.step;
                format!("{x:.d$}").parse::<f64>().unwrap_or(x)
            })
            .collect())
    }
}
