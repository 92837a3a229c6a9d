//! Study files and their expansion into jobs.
//!
//! Parsed in two stages (like Dakota's study blocks): [`StudySpec`] is what the user wrote
//! (unknown fields rejected, with their path); [`Study`] is resolved: axes with their values,
//! grid points in grid order, and jobs with stable keys and seeds.
//!
//! * An axis is a dotted path into the case (`speed_m_s`, `track.random.class`, …) with a list
//!   of `values` (numbers, strings, objects — merged into what the base has there — or `null`
//!   to remove that part) or an inclusive `range` {from, to, step}, exact in decimal; or a
//!   `zip` of such axes whose values move together.
//! * The grid is the Cartesian product, first axis outermost.
//! * A grid point whose case has random roughness runs `samples` jobs; one without runs once.
//! * Sample i's roughness seed is derived from (study seed, i) alone (ChaCha8 stream i of the
//!   study seed), so the same sample has the same phases at every speed and class (common
//!   random numbers).
//! * A job's key is a hash of its parameters (path → value) and sample index, not of its
//!   position: adding a grid value leaves the other jobs' keys, seeds and results unchanged.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand::RngCore;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use sha2::{Digest, Sha256};
use tbi_solver::{Case, Params};

use crate::io::input::{from_value, parse_json, read_text, InputError};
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

fn is_default<T: Default + PartialEq>(x: &T) -> bool {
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
fn empty_object() -> Value {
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
fn decimals(x: f64) -> usize {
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

/// A resolved axis: one or more paths whose values move together.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    pub name: String,
    pub paths: Vec<String>,
    /// The values of each level, one per path: `values[level][path]`.
    pub values: Vec<Vec<Value>>,
    pub labels: Vec<String>,
}

impl Axis {
    pub fn len(&self) -> usize {
        self.values.len()
    }
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// A compact text of a value for labels and CSV cells.
pub fn value_label(v: &Value) -> String {
    match v {
        Value::Null => "none".into(),
        Value::String(s) => s.clone(),
        // a whole float reads as the integer (60.0 → "60")
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() && x.fract() == 0.0 && x.abs() < 1e15 => format!("{}", x as i64),
            _ => n.to_string(),
        },
        other => other.to_string(),
    }
}

fn number_value(x: f64) -> Value {
    if x.fract() == 0.0 && x.abs() < 9e15 {
        Value::from(x as i64)
    } else {
        Value::from(x)
    }
}

/// One job: a grid point and a sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    pub point: usize,
    pub sample: u64,
    /// Roughness seed (None when the case has no random roughness).
    pub seed: Option<u64>,
    /// The values of the random parameters in this sample, in the order of
    /// `random_parameters` (empty without).
    pub random: Vec<f64>,
    pub key: String,
    pub keep_history: bool,
}

/// Default batch size of `tbi run` and of the shard split: 32 jobs (eight vectors of four
/// lanes, [`tbi_solver::batch`]).
pub const DEFAULT_BATCH: usize = 32;

/// A resolved study.
#[derive(Debug, Clone)]
pub struct Study {
    pub file: PathBuf,
    pub spec: StudySpec,
    pub axes: Vec<Axis>,
    /// Level index of each axis, per grid point, in grid order.
    pub points: Vec<Vec<usize>>,
    /// Whether each grid point has random roughness.
    pub point_random: Vec<bool>,
    /// Nominal time steps of each grid point's case.
    pub point_steps: Vec<usize>,
    /// Estimated relative cost of one job at each grid point (steps × per-step work).
    pub point_cost: Vec<f64>,
    /// Batch family of each grid point: points whose resolved parameters differ only in the
    /// random roughness share one (their jobs can be integrated as one batch,
    /// [`tbi_solver::batch`]); numbered in order of first appearance.
    pub point_family: Vec<usize>,
    pub jobs: Vec<Job>,
    /// The random parameter values of samples 0, 1, … up to the most samples a point can use
    /// (empty without random parameters).
    pub sample_values: Vec<Vec<f64>>,
    /// sha256 of the canonical JSON of the spec.
    pub hash: String,
}

/// Why `new` does not extend `old` (None when it does): `new` may add values to the grid's
/// axes (the axes themselves, their paths, names and the labels of the old values unchanged),
/// raise a fixed sample count, raise the `max` of adaptive samples (same `min` and `batch`) and
/// change the adaptive targets; everything else must be equal. Under `"design": "lhs"` a fixed
/// sample count cannot be raised (the hypercube spans all samples: every value would change).
pub fn extension_error(old: &Study, new: &Study) -> Option<String> {
    let (o, n) = (&old.spec, &new.spec);
    // everything but the grid and the samples
    let strip = |sp: &StudySpec| {
        let mut v = serde_json::to_value(sp).unwrap_or(Value::Null);
        if let Value::Object(m) = &mut v {
            m.remove("grid");
            m.remove("samples");
        }
        v
    };
    let (so, sn) = (strip(o), strip(n));
    if so != sn {
        let keys: std::collections::BTreeSet<String> = so
            .as_object()
            .into_iter()
            .chain(sn.as_object())
            .flat_map(|m| m.keys().cloned())
            .collect();
        let differ: Vec<String> = keys
            .into_iter()
            .filter(|k| so.get(k) != sn.get(k))
            .map(|k| format!("`{k}`"))
            .collect();
        return Some(format!(
            "{} differ{} (only grid values, samples and adaptive targets may be added)",
            differ.join(", "),
            if differ.len() == 1 { "s" } else { "" }
        ));
    }
    if old.axes.len() != new.axes.len() {
        return Some(format!(
            "the grid has {} axes, the folder's study {} (axes cannot be added or removed)",
            new.axes.len(),
            old.axes.len()
        ));
    }
    for (i, (a, b)) in old.axes.iter().zip(&new.axes).enumerate() {
        if a.paths != b.paths || a.name != b.name {
            return Some(format!(
                "`grid[{i}]` is `{}` ({}), the folder's study has `{}` ({})",
                b.name,
                b.paths.join(" + "),
                a.name,
                a.paths.join(" + ")
            ));
        }
        for (l, v) in a.values.iter().enumerate() {
            match b.values.iter().position(|w| w == v) {
                None => {
                    return Some(format!(
                        "`grid[{i}]` (`{}`) lacks the value {} of the folder's study (values can be added, not removed)",
                        a.name, a.labels[l]
                    ))
                }
                Some(m) if b.labels[m] != a.labels[l] => {
                    return Some(format!(
                        "`grid[{i}]` (`{}`) labels the value {} `{}`, the folder's study `{}`",
                        a.name, a.labels[l], b.labels[m], a.labels[l]
                    ))
                }
                Some(_) => {}
            }
        }
    }
    match (&o.samples, &n.samples) {
        (Samples::Fixed(x), Samples::Fixed(y)) => {
            if y < x {
                return Some(format!("`samples` is {y}, the folder's study has {x} (it may only grow)"));
            }
            if y > x && o.design == Design::Lhs && !o.random_parameters.is_empty() {
                return Some(format!(
                    "`samples` grows from {x} to {y} under `\"design\": \"lhs\"`: the Latin hypercube spans all the samples, so every value would change; use adaptive samples (each round its own hypercube) to grow an LHS study"
                ));
            }
        }
        (Samples::Adaptive(x), Samples::Adaptive(y)) => {
            if x.min != y.min || x.batch != y.batch {
                return Some(format!(
                    "`samples.min`/`samples.batch` are {}/{}, the folder's study has {}/{} (only `max` and `until` may change)",
                    y.min, y.batch, x.min, x.batch
                ));
            }
            if y.max < x.max {
                return Some(format!(
                    "`samples.max` is {}, the folder's study has {} (it may only grow)",
                    y.max, x.max
                ));
            }
            if y.max > x.max
                && o.design == Design::Lhs
                && !o.random_parameters.is_empty()
                && (x.max - x.min) % x.batch != 0
            {
                return Some(format!(
                    "`samples.max` grows from {} under `\"design\": \"lhs\"`, whose last round ({} samples) is shorter than `batch` ({}): a longer round is another Latin hypercube, so its samples would change; choose a `max` with (max − min) a multiple of `batch` from the start",
                    x.max,
                    (x.max - x.min) % x.batch,
                    x.batch
                ));
            }
        }
        (a, b) => {
            return Some(format!(
                "`samples` is {b}, the folder's study has {a} (fixed and adaptive samples cannot be exchanged)"
            ))
        }
    }
    None
}

/// Check the `samples` field.
fn check_samples(s: &Samples) -> Result<(), String> {
    const MOST: u64 = 1_000_000;
    match s {
        Samples::Fixed(n) => {
            if *n == 0 || *n > MOST {
                return Err(format!("field `samples` must be in 1..=1000000, got {n}"));
            }
        }
        Samples::Adaptive(a) => {
            if a.min < 2 || a.min > MOST {
                return Err(format!(
                    "field `samples.min` must be in 2..=1000000 (a confidence interval needs two samples), got {}",
                    a.min
                ));
            }
            if a.max < a.min || a.max > MOST {
                return Err(format!(
                    "field `samples.max` must be in {}..=1000000 (at least `min`), got {}",
                    a.min, a.max
                ));
            }
            if a.batch == 0 || a.batch > MOST {
                return Err(format!(
                    "field `samples.batch` must be in 1..=1000000, got {}",
                    a.batch
                ));
            }
            if a.until.is_empty() {
                return Err("field `samples.until` must name at least one target (or give `samples` as a number)".into());
            }
            for (i, t) in a.until.iter().enumerate() {
                if !tbi_solver::metrics::METRICS
                    .iter()
                    .any(|m| m.name == t.metric)
                {
                    let names: Vec<&str> = tbi_solver::metrics::METRICS
                        .iter()
                        .map(|m| m.name)
                        .collect();
                    return Err(format!(
                        "field `samples.until[{i}].metric`: `{}` is not a metric (metrics: {})",
                        t.metric,
                        names.join(", ")
                    ));
                }
                match (t.ci95_half_width, t.ci95_half_width_rel) {
                    (Some(h), None) | (None, Some(h)) if h.is_finite() && h > 0.0 => {}
                    (Some(_), Some(_)) | (None, None) => {
                        return Err(format!(
                            "field `samples.until[{i}]`: give one of `ci95_half_width` (absolute) or `ci95_half_width_rel` (relative to |mean|)"
                        ))
                    }
                    (Some(h), None) | (None, Some(h)) => {
                        return Err(format!(
                            "field `samples.until[{i}]`: the half-width must be finite and > 0, got {h}"
                        ))
                    }
                }
            }
        }
    }
    Ok(())
}

/// Check the `random_parameters`: paths into the case that take a float, set by no axis,
/// valid distributions.
fn check_random_parameters(spec: &StudySpec, axes: &[Axis]) -> Result<(), String> {
    if spec.design != Design::Mc && spec.random_parameters.is_empty() {
        return Err(format!(
            "field `design`: `{}` samples random parameters, and `random_parameters` is empty",
            serde_json::to_value(spec.design)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default()
        ));
    }
    if spec.design == Design::Saltelli {
        match spec.samples {
            Samples::Fixed(n) if n >= 3 => {}
            Samples::Fixed(n) => {
                return Err(format!(
                    "field `samples`: the Saltelli design needs at least 3 base samples, got {n}"
                ))
            }
            Samples::Adaptive(_) => {
                return Err("field `samples`: the Saltelli design takes a fixed number of base samples (each runs d + 2 jobs), not adaptive rounds".into())
            }
        }
    }
    let mut seen = BTreeMap::new();
    for (i, r) in spec.random_parameters.iter().enumerate() {
        let at = format!("random_parameters[{i}]");
        let path = &r.path;
        if path.is_empty() || path.split('.').any(|p| p.is_empty()) {
            return Err(format!("field `{at}.path`: `{path}` is not a dotted path"));
        }
        if path == "track.random.seed" || path.starts_with("track.random.seed.") {
            return Err(format!(
                "field `{at}.path`: the roughness seed is set by the study (from `seed` and the sample index)"
            ));
        }
        if seen.insert(path.clone(), i).is_some() {
            return Err(format!("field `{at}.path`: `{path}` is given twice"));
        }
        let overlaps = |a: &str, b: &str| {
            a == b || b.starts_with(&format!("{a}.")) || a.starts_with(&format!("{b}."))
        };
        if let Some(a) = axes
            .iter()
            .find(|a| a.paths.iter().any(|p| overlaps(p, path)))
        {
            return Err(format!(
                "field `{at}.path`: `{path}` is also set by the grid axis `{}`; a parameter is either on the grid or random",
                a.name
            ));
        }
        r.distribution
            .check()
            .map_err(|e| format!("field `{at}.distribution`: {e}"))?;
        // the path must take a float in the case schema
        let x = r.distribution.median();
        let mut c = spec.base.clone();
        set_path(&mut c, path, &Value::from(x));
        let case: Case = serde_json::from_value(c).map_err(|e| {
            format!("field `{at}.path`: `{path}` = {x} does not make a valid case: {e}")
        })?;
        let typed = serde_json::to_value(&case).unwrap_or(Value::Null);
        let pointer = format!("/{}", path.replace('.', "/"));
        match typed.pointer(&pointer) {
            Some(Value::Number(n)) if n.is_f64() => {}
            other => {
                return Err(format!(
                    "field `{at}.path`: `{path}` is not a real-valued parameter of the case (it reads {})",
                    other.map_or("nothing".to_string(), |v| v.to_string())
                ))
            }
        }
    }
    Ok(())
}

/// The random parameter values of samples 0 .. the most a point can use.
fn sample_values(spec: &StudySpec) -> Vec<Vec<f64>> {
    let dims = spec.random_parameters.len();
    if dims == 0 {
        return Vec::new();
    }
    let dists: Vec<_> = spec
        .random_parameters
        .iter()
        .map(|r| r.distribution)
        .collect();
    let to_values =
        |u: &[f64]| -> Vec<f64> { dists.iter().zip(u).map(|(d, &u)| d.quantile(u)).collect() };
    match spec.design {
        Design::Mc => (0..spec.samples.most())
            .map(|i| to_values(&crate::study::design::mc_uniforms(spec.seed, i, dims)))
            .collect(),
        Design::Saltelli => (0..spec.samples.most() * (dims as u64 + 2))
            .map(|i| to_values(&crate::study::design::saltelli_uniforms(spec.seed, i, dims)))
            .collect(),
        Design::Lhs => spec
            .samples
            .rounds()
            .into_iter()
            .flat_map(|(first, size)| {
                crate::study::design::lhs_uniforms(spec.seed, first, size as usize, dims)
                    .into_iter()
                    .map(|u| to_values(&u))
                    .collect::<Vec<_>>()
            })
            .collect(),
    }
}

/// Set `path` (dotted) in `root` to `value`: null removes, objects merge into objects, other
/// values replace. Intermediate objects are created.
pub fn set_path(root: &mut Value, path: &str, value: &Value) {
    let mut cur = root;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        if !cur.is_object() {
            *cur = Value::Object(Map::new());
        }
        let obj = cur.as_object_mut().expect("object");
        if i + 1 == parts.len() {
            match value {
                Value::Null => {
                    obj.remove(*p);
                }
                Value::Object(new) => {
                    let slot = obj
                        .entry(p.to_string())
                        .or_insert_with(|| Value::Object(Map::new()));
                    if let Value::Object(existing) = slot {
                        for (k, v) in new {
                            set_path_in_map(existing, k, v);
                        }
                    } else {
                        *slot = value.clone();
                    }
                }
                _ => {
                    obj.insert(p.to_string(), value.clone());
                }
            }
            return;
        }
        cur = obj
            .entry(p.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
    }
}

fn set_path_in_map(map: &mut Map<String, Value>, key: &str, v: &Value) {
    let mut tmp = Value::Object(std::mem::take(map));
    set_path(&mut tmp, key, v);
    if let Value::Object(m) = tmp {
        *map = m;
    }
}

/// Derived roughness seed of sample `i`: the first word of ChaCha8 stream `i` of the study seed.
pub fn sample_seed(study_seed: u64, sample: u64) -> u64 {
    let mut r = ChaCha8Rng::seed_from_u64(study_seed);
    r.set_stream(sample);
    r.next_u64()
}

/// Stable key of a job: sha256 of its canonical parameters and sample, 16 hex digits.
pub fn job_key(params: &Map<String, Value>, sample: u64) -> String {
    job_key_random(params, sample, &Map::new())
}

/// Stable key of a job with random design parameters, given what fixes their values
/// ([`Study::random_identity`]): without any, the same as [`job_key`]; with them, a changed
/// distribution, design or hypercube gives new jobs.
pub fn job_key_random(
    params: &Map<String, Value>,
    sample: u64,
    random: &Map<String, Value>,
) -> String {
    let canon = if random.is_empty() {
        serde_json::json!({ "params": params, "sample": sample })
    } else {
        serde_json::json!({ "params": params, "random": random, "sample": sample })
    };
    let digest = Sha256::digest(canon.to_string().as_bytes());
    digest[..8].iter().map(|b| format!("{b:02x}")).collect()
}

fn hash_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Study {
    /// Read, check and expand a study file.
    pub fn load(file: &Path) -> Result<Study, InputError> {
        let text = read_text(file)?;
        if let Ok(Value::Object(m)) = serde_json::from_str::<Value>(&text) {
            let case_keys = ["speed_m_s", "bridge", "vehicle", "track", "solver"];
            if !m.contains_key("name") && case_keys.iter().any(|k| m.contains_key(*k)) {
                return Err(InputError::at(
                    file,
                    "this is a case file (it has `speed_m_s`, `bridge`, …), not a study; simulate it with `tbi simulate FILE`, or put it under `base` of a study",
                ));
            }
        }
        let spec: StudySpec = parse_json(file, &text)?;
        Study::from_spec(file, spec)
    }

    /// Check and expand a parsed spec.
    pub fn from_spec(file: &Path, mut spec: StudySpec) -> Result<Study, InputError> {
        let err = |m: String| InputError::at(file, m);
        check_samples(&spec.samples).map_err(err)?;
        if !spec.base.is_object() {
            return Err(err(
                "field `base` must be a JSON object (a partial case)".into()
            ));
        }
        // The base must be a valid case by itself; it and every grid value are kept in their
        // schema types (a float field as a float, `60` → `60.0`), so the records and the
        // header read anywhere and `60` and `60.0` are the same study.
        let base_case: Case = from_value(file, "base: ", spec.base.clone())?;
        spec.base = serde_json::to_value(&base_case).unwrap_or(spec.base);
        for a in spec.grid.iter_mut() {
            canonical_axis(a, &spec.base);
        }
        for entry in spec.keep_history.iter_mut() {
            for (path, v) in entry.iter_mut() {
                if path != "sample" {
                    if let Some(c) = typed_value(&spec.base, path, v) {
                        *v = c;
                    }
                }
            }
        }
        let mut axes = Vec::new();
        for (i, a) in spec.grid.iter().enumerate() {
            axes.push(resolve_axis(file, &format!("grid[{i}]"), a, &spec.base)?);
        }
        let mut seen = BTreeMap::new();
        for a in &axes {
            for p in &a.paths {
                if p == "track.random.seed" {
                    return Err(err(format!(
                        "axis `{p}`: the roughness seed is set by the study (from `seed` and the sample index); vary `seed` or `samples` instead"
                    )));
                }
                if let Some(prev) = seen.insert(p.clone(), a.name.clone()) {
                    return Err(err(format!(
                        "path `{p}` appears in two axes (`{prev}` and `{}`)",
                        a.name
                    )));
                }
            }
        }
        check_random_parameters(&spec, &axes).map_err(err)?;
        if base_has_seed(&spec.base) {
            return Err(err(
                "field `base.track.random.seed`: the roughness seed is set by the study (from `seed` and the sample index); remove it".into(),
            ));
        }
        // Grid points in order (first axis outermost).
        let total: usize = axes.iter().map(|a| a.len()).product();
        if total > 10_000_000 {
            return Err(err(format!("the grid has {total} points, more than 1e7")));
        }
        let mut points = Vec::with_capacity(total);
        let mut idx = vec![0usize; axes.len()];
        for _ in 0..total {
            points.push(idx.clone());
            for a in (0..axes.len()).rev() {
                idx[a] += 1;
                if idx[a] < axes[a].len() {
                    break;
                }
                idx[a] = 0;
            }
        }
        let keep: Vec<Map<String, Value>> = spec.keep_history.clone();
        // every keep_history entry names grid axes (or `sample`) only
        let axis_paths: BTreeMap<&str, ()> = axes
            .iter()
            .flat_map(|a| a.paths.iter().map(|p| (p.as_str(), ())))
            .collect();
        for (i, entry) in keep.iter().enumerate() {
            for (k, v) in entry {
                if k == "sample" {
                    if v.as_u64().is_none() {
                        return Err(err(format!(
                            "field `keep_history[{i}].sample` must be a sample index (0, 1, …), got {v}"
                        )));
                    }
                } else if !axis_paths.contains_key(k.as_str()) {
                    let known: Vec<&str> = axis_paths.keys().copied().collect();
                    return Err(err(format!(
                        "field `keep_history[{i}]`: `{k}` is not a grid axis (axes: {}; or `sample`)",
                        if known.is_empty() { "none".to_string() } else { known.join(", ") }
                    )));
                }
            }
        }
        let mut study = Study {
            file: file.to_path_buf(),
            hash: hash_hex(serde_json::to_string(&spec).unwrap_or_default().as_bytes()),
            spec,
            axes,
            points,
            point_random: Vec::with_capacity(total),
            point_steps: Vec::with_capacity(total),
            point_cost: Vec::with_capacity(total),
            point_family: Vec::with_capacity(total),
            jobs: Vec::new(),
            sample_values: Vec::new(),
        };
        study.sample_values = sample_values(&study.spec);
        let mut families: std::collections::HashMap<String, usize> = Default::default();
        for p in 0..total {
            let params = study.point_params_resolved(p).map_err(|e| {
                InputError::at(file, format!("grid point {}: {}", study.point_text(p), e.0))
            })?;
            study
                .point_random
                .push(params.track.roughness.random().is_some());
            let steps = params.nominal_steps();
            study.point_steps.push(steps);
            study.point_cost.push(job_cost(&params, steps));
            // the shared part's full debug text: equal exactly when the parameters are
            let key = format!("{:?}", tbi_solver::batch::shared_part(&params));
            let next = families.len();
            study
                .point_family
                .push(*families.entry(key).or_insert(next));
        }
        for p in 0..total {
            let samples = if study.point_sampled(p) {
                study.spec.samples.first() * study.jobs_per_sample()
            } else {
                1
            };
            for s in 0..samples {
                let job = study.make_job(p, s);
                study.jobs.push(job);
            }
        }
        for (i, entry) in keep.iter().enumerate() {
            // against every job the study can run (adaptive: up to max samples a point)
            let sample = entry.get("sample").and_then(|v| v.as_u64());
            let hit = (0..study.points.len()).any(|p| {
                let most = if study.point_sampled(p) {
                    study.most_jobs_per_point()
                } else {
                    1
                };
                let s = sample.unwrap_or(0);
                s < most && matches(entry, &study.point_params(p), s)
            });
            if !hit {
                return Err(err(format!(
                    "field `keep_history[{i}]` ({}) matches no job of the study",
                    Value::Object(entry.clone())
                )));
            }
        }
        Ok(study)
    }

    /// Jobs per sample: d + 2 under the Saltelli design (a row of A, of B and of each AB⁽ⁱ⁾,
    /// [`crate::analysis::sobol`]), else 1.
    pub fn jobs_per_sample(&self) -> u64 {
        if self.spec.design == Design::Saltelli {
            self.spec.random_parameters.len() as u64 + 2
        } else {
            1
        }
    }

    /// The most jobs a sampled grid point can run.
    pub fn most_jobs_per_point(&self) -> u64 {
        self.spec.samples.most() * self.jobs_per_sample()
    }

    /// Whether grid point `p` runs samples (random roughness or random parameters).
    pub fn point_sampled(&self, p: usize) -> bool {
        self.point_random[p] || !self.spec.random_parameters.is_empty()
    }

    /// The job of sample `s` at point `p`.
    pub fn make_job(&self, p: usize, s: u64) -> Job {
        let params = self.point_params(p);
        let random: Vec<f64> = if self.spec.random_parameters.is_empty() {
            Vec::new()
        } else {
            self.sample_values[s as usize].clone()
        };
        let key = job_key_random(&params, s, &self.random_identity(s));
        Job {
            point: p,
            sample: s,
            seed: self.point_random[p]
                .then(|| sample_seed(self.spec.seed, s / self.jobs_per_sample())),
            keep_history: self
                .spec
                .keep_history
                .iter()
                .any(|m| matches(m, &params, s)),
            random,
            key,
        }
    }

    /// What fixes sample `s`'s random parameter values besides the study seed (which a folder
    /// cannot change): the design, the parameters with their distributions and, for a Latin
    /// hypercube, the round (first sample, size) `s` belongs to. Part of the job key instead of
    /// the values themselves, whose last bits come from the platform's `ln`/`exp` (a key must be
    /// the same on every machine that merges or extends a folder). Empty without random
    /// parameters.
    pub fn random_identity(&self, s: u64) -> Map<String, Value> {
        let mut m = Map::new();
        if self.spec.random_parameters.is_empty() {
            return m;
        }
        m.insert(
            "design".into(),
            serde_json::to_value(self.spec.design).unwrap_or(Value::Null),
        );
        m.insert(
            "parameters".into(),
            serde_json::to_value(&self.spec.random_parameters).unwrap_or(Value::Null),
        );
        if self.spec.design == Design::Lhs {
            if let Some((first, size)) = self.spec.samples.round_of(s) {
                m.insert("round".into(), serde_json::json!([first, size]));
            }
        }
        m
    }

    /// The random parameter values of a job as path → value.
    pub fn random_map(&self, values: &[f64]) -> Map<String, Value> {
        self.spec
            .random_parameters
            .iter()
            .zip(values)
            .map(|(r, &v)| (r.path.clone(), Value::from(v)))
            .collect()
    }

    /// (path → value) of a grid point.
    pub fn point_params(&self, p: usize) -> Map<String, Value> {
        let mut m = Map::new();
        for (a, &lvl) in self.axes.iter().zip(&self.points[p]) {
            for (path, v) in a.paths.iter().zip(&a.values[lvl]) {
                m.insert(path.clone(), v.clone());
            }
        }
        m
    }

    /// Labels of a grid point, axis by axis.
    pub fn point_labels(&self, p: usize) -> Vec<String> {
        self.axes
            .iter()
            .zip(&self.points[p])
            .map(|(a, &l)| a.labels[l].clone())
            .collect()
    }

    /// "axis=label, …" of a grid point.
    pub fn point_text(&self, p: usize) -> String {
        if self.axes.is_empty() {
            return "(base)".into();
        }
        self.axes
            .iter()
            .zip(self.point_labels(p))
            .map(|(a, l)| format!("{}={}", a.name, l))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The case of a grid point as written (seed not yet set; not yet checked).
    pub fn point_case(&self, p: usize) -> Result<Case, InputError> {
        from_value(&self.file, "", self.point_value(p))
    }

    fn point_value(&self, p: usize) -> Value {
        let mut v = self.spec.base.clone();
        for (path, val) in self.point_params(p) {
            set_path(&mut v, &path, &val);
        }
        v
    }

    /// The resolved parameters of a grid point (seed not yet set).
    pub fn point_params_resolved(&self, p: usize) -> Result<Params, InputError> {
        self.point_case(p)?
            .resolve()
            .map_err(|e| InputError(e.to_string()))
    }

    /// The case of a job, with its roughness seed.
    pub fn job_case(&self, job: &Job) -> Result<Case, InputError> {
        let mut v = self.point_value(job.point);
        for (path, val) in self.random_map(&job.random) {
            set_path(&mut v, &path, &val);
        }
        let mut case: Case = from_value(&self.file, "", v)?;
        if let (Some(r), Some(seed)) = (case.track.random.as_mut(), job.seed) {
            r.seed = Some(seed);
        }
        Ok(case)
    }

    /// The resolved parameters of a job, with its roughness seed.
    pub fn job_params(&self, job: &Job) -> Result<Params, InputError> {
        self.job_case(job)?
            .resolve()
            .map_err(|e| InputError(e.to_string()))
    }

    /// Nominal time steps of all jobs.
    pub fn total_steps(&self) -> u64 {
        self.jobs
            .iter()
            .map(|j| self.point_steps[j.point] as u64)
            .sum()
    }
}

/// Estimated relative cost of one job: its nominal steps (the passage over the whole bridge)
/// times the per-step work, which grows with the vehicle units and with the modes times the
/// wheels on the bridge at a time (measured with tbi-bench: a 20-mode span under 5 cars ≈ 60
/// units of work).
pub fn job_cost(params: &Params, steps: usize) -> f64 {
    let units = match &params.vehicle {
        tbi_solver::params::VehicleParams::Train(t) => t.units.len(),
        _ => 1,
    };
    let (axles, _) = params.vehicle.static_axles();
    let length = params.vehicle.length_m().max(1.0);
    let on_bridge = axles.len() as f64 * (params.bridge.length_m() / length).min(1.0);
    let per_step =
        20.0 + params.bridge.modes() as f64 * (1.0 + on_bridge) / 8.0 + 8.0 * units as f64;
    1.0 + steps as f64 * per_step
}

/// `v` set at `path` of `base` in its schema types: numbers as the case schema reads them (a
/// float field gives a float), objects and lists field by field; None when the result is no
/// valid case (the caller reports that error).
fn typed_value(base: &Value, path: &str, v: &Value) -> Option<Value> {
    let mut c = base.clone();
    set_path(&mut c, path, v);
    let case: Case = serde_json::from_value(c).ok()?;
    let typed = serde_json::to_value(&case).ok()?;
    let pointer = format!("/{}", path.replace('.', "/"));
    Some(retype(v, typed.pointer(&pointer)))
}

/// `v` with its numbers replaced by those of `typed` at the same place.
fn retype(v: &Value, typed: Option<&Value>) -> Value {
    match (v, typed) {
        (Value::Number(_), Some(t @ Value::Number(_))) => t.clone(),
        (Value::Object(m), Some(Value::Object(t))) => Value::Object(
            m.iter()
                .map(|(k, x)| (k.clone(), retype(x, t.get(k))))
                .collect(),
        ),
        (Value::Array(a), Some(Value::Array(t))) if a.len() == t.len() => {
            Value::Array(a.iter().zip(t).map(|(x, y)| retype(x, Some(y))).collect())
        }
        _ => v.clone(),
    }
}

/// The values of an axis (and of its zipped axes) in their schema types.
fn canonical_axis(a: &mut AxisSpec, base: &Value) {
    if let Some(zip) = a.zip.as_mut() {
        for s in zip.iter_mut() {
            canonical_axis(s, base);
        }
    }
    if let (Some(path), Some(values)) = (a.path.as_ref(), a.values.as_mut()) {
        for v in values.iter_mut() {
            if let Some(c) = typed_value(base, path, v) {
                *v = c;
            }
        }
    }
}

fn base_has_seed(base: &Value) -> bool {
    base.pointer("/track/random/seed").is_some()
}

fn matches(entry: &Map<String, Value>, params: &Map<String, Value>, sample: u64) -> bool {
    entry.iter().all(|(k, v)| {
        if k == "sample" {
            v.as_u64() == Some(sample)
        } else {
            params.get(k).is_some_and(|pv| values_equal(pv, v))
        }
    })
}

fn values_equal(a: &Value, b: &Value) -> bool {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

fn resolve_axis(file: &Path, at: &str, a: &AxisSpec, base: &Value) -> Result<Axis, InputError> {
    let err = |m: String| InputError::at(file, format!("{at}: {m}"));
    if let Some(zip) = &a.zip {
        if a.path.is_some() || a.values.is_some() || a.range.is_some() {
            return Err(err(
                "an axis has either `zip` or `path` with `values`/`range`, not both".into(),
            ));
        }
        if zip.is_empty() {
            return Err(err("`zip` is empty".into()));
        }
        let subs: Vec<Axis> = zip
            .iter()
            .enumerate()
            .map(|(i, s)| {
                if s.zip.is_some() {
                    Err(err("nested `zip` is not supported".into()))
                } else {
                    resolve_axis(file, &format!("{at}.zip[{i}]"), s, base)
                }
            })
            .collect::<Result<_, _>>()?;
        let n = subs[0].len();
        if let Some(bad) = subs.iter().find(|s| s.len() != n) {
            return Err(err(format!(
                "zipped axes must have equal lengths: `{}` has {} values, `{}` has {}",
                subs[0].name,
                n,
                bad.name,
                bad.len()
            )));
        }
        let name = a.name.clone().unwrap_or_else(|| {
            subs.iter()
                .map(|s| s.name.as_str())
                .collect::<Vec<_>>()
                .join("+")
        });
        let values: Vec<Vec<Value>> = (0..n)
            .map(|l| subs.iter().map(|s| s.values[l][0].clone()).collect())
            .collect();
        let labels = match &a.labels {
            Some(l) => check_labels(file, at, l, n)?,
            None => (0..n)
                .map(|l| {
                    subs.iter()
                        .map(|s| s.labels[l].clone())
                        .collect::<Vec<_>>()
                        .join("/")
                })
                .collect(),
        };
        return Ok(Axis {
            name,
            paths: subs.iter().flat_map(|s| s.paths.clone()).collect(),
            values,
            labels,
        });
    }
    let path = a
        .path
        .clone()
        .ok_or_else(|| err("an axis needs a `path` (or a `zip` of axes)".into()))?;
    if path.is_empty() || path.split('.').any(|p| p.is_empty()) {
        return Err(err(format!("path `{path}` is not a dotted path")));
    }
    let values: Vec<Value> = match (&a.values, &a.range) {
        (Some(_), Some(_)) => {
            return Err(err(format!(
                "axis `{path}`: give `values` or `range`, not both"
            )))
        }
        (None, None) => return Err(err(format!("axis `{path}`: give `values` or `range`"))),
        (Some(v), None) => v.clone(),
        (None, Some(r)) => r
            .values(&format!("axis `{path}` range"))
            .map_err(err)?
            .into_iter()
            .map(number_value)
            .collect(),
    };
    if values.is_empty() {
        return Err(err(format!("axis `{path}` has no values")));
    }
    // range values in their schema types too (a float field: 40 → 40.0)
    let values: Vec<Value> = values
        .into_iter()
        .map(|v| typed_value(base, &path, &v).unwrap_or(v))
        .collect();
    // The path must exist in the case schema: every value applied to the base must parse.
    for v in &values {
        let mut c = base.clone();
        set_path(&mut c, &path, v);
        if let Err(e) = from_value::<Case>(file, "", c) {
            return Err(err(format!(
                "axis `{path}` = {}: {}",
                value_label(v),
                strip_file(file, &e.0)
            )));
        }
    }
    let labels = match &a.labels {
        Some(l) => check_labels(file, at, l, values.len())?,
        None => values.iter().map(value_label).collect(),
    };
    Ok(Axis {
        name: a.name.clone().unwrap_or_else(|| path.clone()),
        paths: vec![path],
        values: values.into_iter().map(|v| vec![v]).collect(),
        labels,
    })
}

fn strip_file(file: &Path, msg: &str) -> String {
    msg.strip_prefix(&format!("{}: ", file.display()))
        .unwrap_or(msg)
        .to_string()
}

fn check_labels(file: &Path, at: &str, l: &[String], n: usize) -> Result<Vec<String>, InputError> {
    if l.len() != n {
        return Err(InputError::at(
            file,
            format!("{at}: `labels` has {} entries for {n} values", l.len()),
        ));
    }
    Ok(l.to_vec())
}

impl Study {
    /// Deterministic balanced split of the jobs into `n` shards by estimated cost, batch by
    /// batch: the jobs in batches of at most [`DEFAULT_BATCH`] of one family
    /// ([`Study::batches`], at least `n` of them when there are enough jobs), then longest
    /// processing time first (batches by decreasing cost, ties by their first key, each to the
    /// least loaded shard, ties to the lowest index). Returns the job indices of each shard, in
    /// job order.
    ///
    /// Under adaptive samples a shard takes whole grid points instead (longest processing time
    /// first on a point's first-round cost, ties by the key of its sample 0), so that it runs
    /// their later rounds itself: the split depends on the study alone, not on the rounds run.
    pub fn shards(&self, n: usize) -> Vec<Vec<usize>> {
        if let Samples::Adaptive(a) = &self.spec.samples {
            let np = self.points.len();
            let cost = |p: usize| {
                self.point_cost[p]
                    * if self.point_sampled(p) {
                        a.min as f64
                    } else {
                        1.0
                    }
            };
            let first_key: Vec<String> = (0..np).map(|p| self.make_job(p, 0).key).collect();
            let mut order: Vec<usize> = (0..np).collect();
            order.sort_by(|&x, &y| {
                cost(y)
                    .total_cmp(&cost(x))
                    .then_with(|| first_key[x].cmp(&first_key[y]))
            });
            let mut load = vec![0.0f64; n];
            let mut owner = vec![0usize; np];
            for p in order {
                let s = (0..n)
                    .min_by(|&x, &y| load[x].total_cmp(&load[y]).then(x.cmp(&y)))
                    .expect("n > 0");
                load[s] += cost(p);
                owner[p] = s;
            }
            let mut out = vec![Vec::new(); n];
            for (i, j) in self.jobs.iter().enumerate() {
                out[owner[j.point]].push(i);
            }
            return out;
        }
        let all: Vec<usize> = (0..self.jobs.len()).collect();
        let mut batches = self.batches(&all, DEFAULT_BATCH, n);
        let cost = |b: &Vec<usize>| self.batch_cost(b);
        batches.sort_by(|a, b| {
            cost(b)
                .total_cmp(&cost(a))
                .then_with(|| self.jobs[a[0]].key.cmp(&self.jobs[b[0]].key))
        });
        let mut load = vec![0.0f64; n];
        let mut out = vec![Vec::new(); n];
        for b in batches {
            let s = (0..n)
                .min_by(|&x, &y| load[x].total_cmp(&load[y]).then(x.cmp(&y)))
                .expect("n > 0");
            load[s] += cost(&b);
            out[s].extend(b);
        }
        for v in &mut out {
            v.sort_unstable();
        }
        out
    }

    /// Estimated cost of a set of jobs (the sum of their points' costs).
    pub fn batch_cost(&self, jobs: &[usize]) -> f64 {
        jobs.iter()
            .map(|&j| self.point_cost[self.jobs[j].point])
            .sum()
    }

    /// The jobs `jobs` (indices into `self.jobs`) in batches: the jobs of one family
    /// ([`Study::point_family`]; with random parameters, of one family and sample) in sample
    /// order (job order within a sample), cut into runs of at most `max` (`max` ≤ 1: every
    /// job alone); while there are fewer batches than `workers` the largest is halved (at a
    /// multiple of four jobs, the vector width, when it has more than eight), so that every
    /// worker has one. Deterministic; the batch a job lands in never changes its result.
    pub fn batches(&self, jobs: &[usize], max: usize, workers: usize) -> Vec<Vec<usize>> {
        let max = max.max(1);
        // with random design parameters the jobs of one family share their parameters only
        // within one sample
        let per_sample = !self.spec.random_parameters.is_empty();
        let mut families: BTreeMap<(usize, u64), Vec<usize>> = BTreeMap::new();
        let mut sorted = jobs.to_vec();
        sorted.sort_unstable();
        for j in sorted {
            let job = &self.jobs[j];
            let sample = if per_sample { job.sample } else { 0 };
            families
                .entry((self.point_family[job.point], sample))
                .or_default()
                .push(j);
        }
        let mut out: Vec<Vec<usize>> = Vec::new();
        for (_, mut f) in families {
            // sample by sample: the jobs of one sample at several classes (the same phases)
            // share one integration of their unit profile in a batch
            f.sort_by_key(|&j| (self.jobs[j].sample, j));
            out.extend(f.chunks(max).map(|c| c.to_vec()));
        }
        while out.len() < workers {
            // the largest batch (first of equals), halved
            let Some((i, _)) = out
                .iter()
                .enumerate()
                .filter(|(_, b)| b.len() > 1)
                .max_by(|a, b| a.1.len().cmp(&b.1.len()).then(b.0.cmp(&a.0)))
            else {
                break;
            };
            let b = out.remove(i);
            // halves in whole vectors of four lanes where the batch allows
            let half = b.len().div_ceil(2);
            let cut = (half.div_ceil(tbi_solver::batch::LANES) * tbi_solver::batch::LANES)
                .min(b.len() - 1);
            let (lo, hi) = b.split_at(if half > tbi_solver::batch::LANES {
                cut
            } else {
                half
            });
            out.insert(i, hi.to_vec());
            out.insert(i, lo.to_vec());
        }
        out
    }

    /// Estimated cost of each shard (same units as `point_cost`).
    pub fn shard_costs(&self, shards: &[Vec<usize>]) -> Vec<f64> {
        shards
            .iter()
            .map(|s| s.iter().map(|&j| self.point_cost[self.jobs[j].point]).sum())
            .collect()
    }
}

/// A shard spec `I/N` (0 ≤ I < N).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardSpec {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for ShardSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not I/N (e.g. 3/8)"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("shard index `{i}` is not a number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("shard count `{n}` is not a number"))?;
        if count == 0 || count > 100_000 {
            return Err(format!("shard count must be in 1..=100000, got {count}"));
        }
        if index >= count {
            return Err(format!(
                "shard index must be in 0..{count} (0-based, as SLURM_ARRAY_TASK_ID), got {index}"
            ));
        }
        Ok(ShardSpec { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn ranges_are_exact_in_decimal_and_inclusive() {
        let r = |from, to, step| RangeSpec { from, to, step }.values("r");
        assert_eq!(
            r(0.1, 0.7, 0.1).unwrap(),
            [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
        );
        assert_eq!(r(45.0, 140.0, 5.0).unwrap().len(), 20);
        assert_eq!(r(1.0, 1.0, 0.5).unwrap(), [1.0]);
        // the last value is kept when round-off puts it a hair past `to`
        assert_eq!(*r(0.0, 0.3, 0.1).unwrap().last().unwrap(), 0.3);
        assert!(r(0.0, 1.0, 0.0).unwrap_err().contains("step must be > 0"));
        assert!(r(2.0, 1.0, 0.5).unwrap_err().contains("must be >= from"));
        assert!(r(f64::NAN, 1.0, 0.5).unwrap_err().contains("finite"));
        assert!(r(0.0, 1e7, 1.0).unwrap_err().contains("more than 1e6"));
    }

    #[test]
    fn set_path_creates_merges_replaces_and_removes() {
        let mut v = json!({"track": {"random": {"class": 4}}, "speed_m_s": 1.0});
        set_path(&mut v, "bridge.modes", &json!(10));
        set_path(&mut v, "track.random", &json!({"harmonics": 90}));
        set_path(&mut v, "speed_m_s", &json!(60.0));
        assert_eq!(
            v,
            json!({"track": {"random": {"class": 4, "harmonics": 90}}, "speed_m_s": 60.0,
                   "bridge": {"modes": 10}})
        );
        set_path(&mut v, "track.random", &Value::Null);
        assert_eq!(v["track"], json!({}));
        // a scalar in the way becomes an object
        let mut w = json!({"a": 1});
        set_path(&mut w, "a.b", &json!(2));
        assert_eq!(w, json!({"a": {"b": 2}}));
    }

    #[test]
    fn shard_specs_parse_or_say_why_not() {
        let s: ShardSpec = "3/8".parse().unwrap();
        assert_eq!((s.index, s.count), (3, 8));
        assert_eq!(" 0 / 1 ".parse::<ShardSpec>().unwrap().count, 1);
        for (bad, why) in [
            ("3", "is not I/N"),
            ("a/2", "index `a`"),
            ("1/b", "count `b`"),
            ("0/0", "in 1..=100000"),
            ("2/2", "in 0..2"),
        ] {
            let e = bad.parse::<ShardSpec>().unwrap_err();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }

    #[test]
    fn keys_and_seeds_depend_only_on_parameters_and_sample() {
        let mut a = Map::new();
        a.insert("speed_m_s".into(), json!(60));
        let mut b = Map::new();
        b.insert("speed_m_s".into(), json!(60));
        assert_eq!(job_key(&a, 0), job_key(&b, 0));
        assert_ne!(job_key(&a, 0), job_key(&a, 1));
        b.insert("speed_m_s".into(), json!(65));
        assert_ne!(job_key(&a, 0), job_key(&b, 0));
        assert_eq!(job_key(&a, 0).len(), 16);
        assert_eq!(sample_seed(7, 3), sample_seed(7, 3));
        assert_ne!(sample_seed(7, 3), sample_seed(7, 4));
        assert_ne!(sample_seed(7, 3), sample_seed(8, 3));
    }

    #[test]
    fn the_round_of_a_sample_is_the_round_that_holds_it() {
        let ad = |min, max, batch| {
            Samples::Adaptive(AdaptiveSpec {
                min,
                max,
                batch,
                until: Vec::new(),
            })
        };
        for samples in [
            Samples::Fixed(7),
            ad(10, 25, 10),
            ad(4, 40, 4),
            ad(5, 5, 3),
            ad(3, 11, 5),
        ] {
            let rounds = samples.rounds();
            let most = samples.most();
            for s in 0..most + 3 {
                let want = rounds.iter().copied().find(|(f, n)| s >= *f && s < f + n);
                assert_eq!(samples.round_of(s), want, "{samples:?} sample {s}");
            }
        }
    }

    #[test]
    fn labels_of_values() {
        assert_eq!(value_label(&Value::Null), "none");
        assert_eq!(value_label(&json!("class 4")), "class 4");
        assert_eq!(value_label(&json!(77.5)), "77.5");
        assert_eq!(value_label(&json!({"class": 4})), r#"{"class":4}"#);
        assert_eq!(decimals(0.125), 3);
        assert_eq!(decimals(5.0), 0);
    }
}
