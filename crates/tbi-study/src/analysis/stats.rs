//! Aggregation of job records into per-grid-point statistics (`summary.csv`, `summary.json`).
//!
//! For each grid point and metric, over the point's successful jobs (sorted by sample index,
//! so the numbers do not depend on completion order or thread count): mean, sample standard
//! deviation (n − 1), min, p05, p50, p95 (linear interpolation between order statistics,
//! Hyndman–Fan type 7, numpy's default), max, and the 95 % confidence interval of the mean,
//! mean ± t₀.₉₇₅,ₙ₋₁ · s/√n (Student t). Failed jobs are counted per point.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;
use serde_json::{Map, Value};
use statrs::distribution::{ContinuousCDF, StudentsT};

use tbi_solver::metrics::METRICS;

use crate::files::records::{self, Status};
use crate::files::results::ResultsDir;
use crate::io::output::{write_atomic, write_json_atomic};
use crate::study::{Samples, Study, Target};

/// Statistics of one metric at one grid point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Stats {
    pub n: usize,
    pub mean: f64,
    pub std: Option<f64>,
    pub min: f64,
    pub p05: f64,
    pub p50: f64,
    pub p95: f64,
    pub max: f64,
    pub ci95_low: Option<f64>,
    pub ci95_high: Option<f64>,
}

/// The statistics and characteristic values of one metric at one point: [`Stats`], the
/// distribution-free 95 %-confidence upper bound of the 95 % fractile (`p95_upper95`, None
/// below 59 values) and the Gumbel fit (`gumbel_*`, None below three distinct values),
/// [`crate::analysis::extremes`].
///
/// For a metric whose worst value is its minimum (a contact force) the characteristic values
/// are those of the lower tail: the bound and the fit are those of −x, negated (the lower
/// 95 %-confidence bound of the 5 % fractile; the 5 % and 1 % fractiles of a Gumbel fit of the
/// minima; `gumbel_mu` and `gumbel_beta` are those of the fit of −x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MetricStats {
    #[serde(flatten)]
    pub stats: Stats,
    pub p95_upper95: Option<f64>,
    pub gumbel_mu: Option<f64>,
    pub gumbel_beta: Option<f64>,
    pub gumbel_p95: Option<f64>,
    pub gumbel_p99: Option<f64>,
    pub gumbel_ks_d: Option<f64>,
    pub gumbel_ppcc: Option<f64>,
}

impl MetricStats {
    /// The columns of `summary.csv` for one metric, in order: (name, value).
    pub fn columns(&self) -> [(&'static str, Option<f64>); 13] {
        [
            ("mean", Some(self.stats.mean)),
            ("std", self.stats.std),
            ("min", Some(self.stats.min)),
            ("p05", Some(self.stats.p05)),
            ("p50", Some(self.stats.p50)),
            ("p95", Some(self.stats.p95)),
            ("max", Some(self.stats.max)),
            ("ci95_low", self.stats.ci95_low),
            ("ci95_high", self.stats.ci95_high),
            ("p95_upper95", self.p95_upper95),
            ("gumbel_p95", self.gumbel_p95),
            ("gumbel_p99", self.gumbel_p99),
            ("gumbel_ks_d", self.gumbel_ks_d),
        ]
    }
}

/// Values named by a metric or a random parameter, in the study's order (the registry's for
/// metrics), looked up by name. Serialised as a JSON object with sorted keys, each value's own
/// objects with sorted keys too, so `summary.json` has one layout whatever the field order of
/// the types inside.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Named<T>(pub Vec<(String, T)>);

impl<T> Named<T> {
    /// The value named `name`.
    pub fn get(&self, name: &str) -> Option<&T> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

impl<T> FromIterator<(String, T)> for Named<T> {
    fn from_iter<I: IntoIterator<Item = (String, T)>>(it: I) -> Self {
        Named(it.into_iter().collect())
    }
}

impl<T: Serialize> Serialize for Named<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut sorted: Vec<&(String, T)> = self.0.iter().collect();
        sorted.sort_by(|a, b| a.0.cmp(&b.0));
        let mut m = s.serialize_map(Some(sorted.len()))?;
        for (k, v) in sorted {
            let v = serde_json::to_value(v).map_err(serde::ser::Error::custom)?;
            m.serialize_entry(k, &v)?;
        }
        m.end()
    }
}

/// The Sobol indices of one metric at one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolEntry {
    /// The complete rows of the design used.
    pub rows: usize,
    /// Per random parameter (by path), None below three complete rows.
    pub indices: Named<Option<crate::analysis::sobol::Indices>>,
}

pub use crate::analysis::extremes::percentile;

/// Statistics of values given in sample order (None if empty).
pub fn stats(values: &[f64]) -> Option<Stats> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let std = (n > 1)
        .then(|| (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let (lo, hi) = match std {
        Some(s) => {
            let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
                .map(|d| d.inverse_cdf(0.975))
                .unwrap_or(f64::NAN);
            // rounded to 12 significant digits: statrs computes it with the platform's libm,
            // whose last bits may differ between machines; the rounded value does not
            let t: f64 = format!("{t:.11e}").parse().unwrap_or(t);
            let half = t * s / (n as f64).sqrt();
            (Some(mean - half), Some(mean + half))
        }
        None => (None, None),
    };
    Some(Stats {
        n,
        mean,
        std,
        min: sorted[0],
        p05: percentile(&sorted, 0.05),
        p50: percentile(&sorted, 0.5),
        p95: percentile(&sorted, 0.95),
        max: sorted[n - 1],
        ci95_low: lo,
        ci95_high: hi,
    })
}

/// The achieved Student-t 95 % half-width of the mean of `values` (None below two values),
/// the half-width the target asks for in the metric's unit (a relative target times |mean|;
/// None without values) and whether the first meets the second.
pub fn target_check(t: &Target, values: &[f64]) -> (Option<f64>, Option<f64>, bool) {
    let Some(s) = stats(values) else {
        return (None, None, false);
    };
    let asked = match (t.ci95_half_width, t.ci95_half_width_rel) {
        (Some(h), _) => Some(h),
        (_, Some(r)) => Some(r * s.mean.abs()),
        _ => None,
    };
    let half = s.ci95_high.map(|high| high - s.mean);
    let met = matches!((half, asked), (Some(h), Some(a)) if h <= a);
    (half, asked, met)
}

/// Aggregate of one grid point.
#[derive(Debug, Clone, Serialize)]
pub struct PointSummary {
    pub index: usize,
    pub labels: Vec<String>,
    pub params: Map<String, Value>,
    pub n_jobs: usize,
    pub n_ok: usize,
    pub n_failed: usize,
    pub n_missing: usize,
    /// Up to three failure reasons.
    pub failures: Vec<String>,
    /// Per metric, in the study's metric order (None without a value).
    pub stats: Named<Option<MetricStats>>,
    /// Spearman rank correlations, metric → random parameter → ρ (absent without random
    /// parameters; None below three samples or for a constant metric).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spearman: Option<Named<Named<Option<f64>>>>,
    /// Under the Saltelli design: metric → random parameter → first-order and total Sobol
    /// indices with bootstrap intervals ([`crate::analysis::sobol`]; null below three complete rows),
    /// and `rows`, the complete rows used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sobol: Option<Named<SobolEntry>>,
    /// Adaptive samples: the samples used and the targets reached (absent with a fixed number).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adaptive: Option<AdaptivePoint>,
}

/// Where the rounds of an adaptive point ended.
#[derive(Debug, Clone, Serialize)]
pub struct AdaptivePoint {
    /// Samples in the point's rounds (finished or not).
    pub samples: usize,
    /// Every target holds.
    pub target_met: bool,
    /// `met` (every target holds), `max` (stopped at the most samples without) or `running`
    /// (a round is not finished).
    pub state: &'static str,
    pub targets: Vec<TargetState>,
}

/// One target at one point.
#[derive(Debug, Clone, Serialize)]
pub struct TargetState {
    pub metric: String,
    /// The half-width asked for, in the metric's unit (a relative target times |mean|).
    pub target_half_width: Option<f64>,
    /// The achieved Student-t 95 % half-width of the mean.
    pub half_width: Option<f64>,
    pub met: bool,
}

/// The aggregate of a study (`summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct StudySummary {
    pub study: String,
    pub study_hash: String,
    pub axes: Vec<AxisInfo>,
    pub metrics: Vec<String>,
    pub jobs: usize,
    pub jobs_ok: usize,
    pub jobs_failed: usize,
    /// The failed jobs counted by kind (`param`, `non_finite`, `singular`, `contact_loss`,
    /// `panic`; `unknown` for records without a kind); absent when no job failed.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub failures_by_kind: BTreeMap<String, usize>,
    pub jobs_missing: usize,
    pub points: Vec<PointSummary>,
    /// For every metric, the worst value over the whole study and the state it comes with.
    pub envelope: Vec<EnvelopeEntry>,
}

/// The worst value of a metric over a study (the largest, or the smallest for a contact
/// force), with the job it comes from and, within that job, when and where.
#[derive(Debug, Clone, Serialize)]
pub struct EnvelopeEntry {
    pub metric: String,
    /// `max` or `min`.
    pub worst: &'static str,
    pub value: f64,
    pub key: String,
    pub point: usize,
    pub labels: Vec<String>,
    pub params: Map<String, Value>,
    pub sample: u64,
    /// Reported time of the peak in that job \[s\] (t = 0: first axle on the bridge).
    pub time_s: Option<f64>,
    /// Where in the structure or the train (a deck point, a car, a wheel).
    pub place: Option<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct AxisInfo {
    pub name: String,
    pub paths: Vec<String>,
    pub labels: Vec<String>,
}

/// The worst value of a metric so far: (value, job index, time, place).
type Worst = (f64, usize, Option<f64>, Option<String>);

/// The records of `files` that belong to the study's jobs (the first record of a key counts),
/// gathered per grid point, with the failures counted by kind and each metric's worst value.
struct Collected {
    /// The metrics of the statistics: the registry's, then each force output's largest and
    /// smallest found in the records ([`force_metric_name`]).
    metrics: Vec<StatMetric>,
    /// Per point: (sample, metric values in `metrics` order, NaN where a job has none) of the
    /// successful jobs.
    ok: Vec<Vec<(u64, Vec<f64>)>>,
    /// Per point: (sample, message) of the failed jobs.
    failed: Vec<Vec<(u64, String)>>,
    failures_by_kind: BTreeMap<String, usize>,
    /// Per metric: the worst value so far with its job, time and place.
    env: Vec<Option<Worst>>,
}

/// Whether the finite value `v` of job `ji` is worse than the worst so far `e` (the largest,
/// or the smallest when `is_min`); ties keep the first job in job order, so the envelope does
/// not depend on the order of the records.
fn worse_than(e: &Option<Worst>, v: f64, ji: usize, is_min: bool) -> bool {
    if !v.is_finite() {
        return false;
    }
    match e {
        None => true,
        Some((w, j, _, _)) => {
            let strictly = if is_min { v < *w } else { v > *w };
            strictly || (v == *w && ji < *j)
        }
    }
}

/// A metric of the statistics: (name, whether its worst value is the smallest).
#[derive(Debug, Clone, PartialEq)]
struct StatMetric {
    name: String,
    worst_is_min: bool,
}

/// The statistics' name of a force output's extreme (`solver.force_outputs`): its id, `max`
/// or `min`, and its unit (`bending_moment_span1_max_n_m`, `shear_span1_left_min_n`).
pub fn force_metric_name(id: &str, extreme: &str, unit: &str) -> String {
    let unit = match unit {
        "N·m" | "N m" | "Nm" => "n_m",
        "N" => "n",
        _ => "si",
    };
    format!("{id}_{extreme}_{unit}")
}

/// A force output's extreme in a job: (metric name, value, time, worst is the smallest).
type ForceValue = (String, f64, f64, bool);

/// Where a metric first appears: (job, place in its summary), and whether its worst is the
/// smallest.
type FirstSeen = ((usize, usize), bool);

/// A successful job's force-output extremes.
fn force_values(s: &tbi_solver::Summary) -> Vec<ForceValue> {
    s.forces
        .iter()
        .flat_map(|f| {
            [
                (
                    force_metric_name(&f.id, "max", &f.unit),
                    f.max,
                    f.time_of_max_s,
                    false,
                ),
                (
                    force_metric_name(&f.id, "min", &f.unit),
                    f.min,
                    f.time_of_min_s,
                    true,
                ),
            ]
        })
        .collect()
}

/// Stage 1 of [`aggregate`]: read the records.
fn collect(study: &Study, files: &[&Path]) -> anyhow::Result<Collected> {
    let index: HashMap<String, usize> = study.jobs().enumerate().map(|(i, j)| (j.key, i)).collect();
    let np = study.point_count();
    // per point: (sample, metric values) of ok jobs
    let mut ok: Vec<Vec<(u64, Vec<f64>)>> = vec![Vec::new(); np];
    let mut failed: Vec<Vec<(u64, String)>> = vec![Vec::new(); np];
    let mut failures_by_kind: BTreeMap<String, usize> = BTreeMap::new();
    let mut seen = vec![false; study.job_count()];
    // per metric: (value, job index, time, place) of the worst so far; ties keep the first job
    // in job order, so the envelope does not depend on the order of the records
    let mut env: Vec<Option<Worst>> = vec![None; METRICS.len()];
    // the force outputs' extremes of each successful job: (point, slot in `ok`, job, values);
    // their metrics are ordered by the first job (in job order) that has them and their place
    // in its summary, so that the columns do not depend on the order of the records
    let mut forces: Vec<(usize, usize, usize, Vec<ForceValue>)> = Vec::new();
    for f in files {
        records::for_each(f, |r| {
            let Some(&ji) = index.get(r.key.as_str()) else {
                return;
            };
            if seen[ji] {
                return;
            }
            seen[ji] = true;
            let (point, sample) = study.job_position(ji);
            match (r.status, r.summary) {
                (Status::Ok, Some(s)) => {
                    let vals: Vec<f64> = METRICS.iter().map(|m| (m.get)(&s)).collect();
                    for ((m, &v), e) in METRICS.iter().zip(&vals).zip(env.iter_mut()) {
                        if worse_than(e, v, ji, m.worst_is_min) {
                            *e = Some((v, ji, m.time.map(|t| t(&s)), m.place.map(|p| p(&s))));
                        }
                    }
                    let fv = force_values(&s);
                    if !fv.is_empty() {
                        forces.push((point, ok[point].len(), ji, fv));
                    }
                    ok[point].push((sample, vals));
                }
                _ => {
                    let kind = r.error_kind.map_or("unknown", |k| k.name());
                    *failures_by_kind.entry(kind.to_string()).or_default() += 1;
                    failed[point].push((sample, r.error.unwrap_or_default()))
                }
            }
        })?;
    }
    let mut metrics: Vec<StatMetric> = METRICS
        .iter()
        .map(|m| StatMetric {
            name: m.name.to_string(),
            worst_is_min: m.worst_is_min,
        })
        .collect();
    let mut first: HashMap<&str, FirstSeen> = HashMap::new();
    for (_, _, ji, fv) in &forces {
        for (k, (name, _, _, is_min)) in fv.iter().enumerate() {
            let e = first.entry(name.as_str()).or_insert(((*ji, k), *is_min));
            e.0 = e.0.min((*ji, k));
        }
    }
    let mut order: Vec<(&str, FirstSeen)> = first.into_iter().collect();
    order.sort_by_key(|(_, (at, _))| *at);
    let column: HashMap<String, usize> = order
        .iter()
        .enumerate()
        .map(|(i, (n, _))| (n.to_string(), METRICS.len() + i))
        .collect();
    metrics.extend(order.iter().map(|(n, (_, is_min))| StatMetric {
        name: n.to_string(),
        worst_is_min: *is_min,
    }));
    for v in ok.iter_mut().flatten() {
        v.1.resize(metrics.len(), f64::NAN);
    }
    env.resize(metrics.len(), None);
    for (point, slot, ji, fv) in forces {
        for (name, v, t, is_min) in fv {
            let c = column[&name];
            ok[point][slot].1[c] = v;
            if worse_than(&env[c], v, ji, is_min) {
                env[c] = Some((v, ji, Some(t), None));
            }
        }
    }
    Ok(Collected {
        metrics,
        ok,
        failed,
        failures_by_kind,
        env,
    })
}

/// Stage 2 of [`aggregate`]: one grid point's statistics, sensitivities, adaptive state and
/// Sobol indices from its jobs (`n_jobs` of them in the study).
fn point_summary(
    study: &Study,
    metrics: &[StatMetric],
    p: usize,
    ok: &mut [(u64, Vec<f64>)],
    failed: &mut [(u64, String)],
    n_jobs: usize,
) -> PointSummary {
    ok.sort_by_key(|(s, _)| *s);
    failed.sort_by_key(|(s, _)| *s);
    let mut st = Vec::new();
    // the independent samples: under the Saltelli design only the rows of A (the B and
    // AB rows of a row share its roughness, and parameters, with it)
    let k = study.jobs_per_sample();
    let independent: Vec<&(u64, Vec<f64>)> = ok.iter().filter(|(smp, _)| smp % k == 0).collect();
    for (mi, m) in metrics.iter().enumerate() {
        let vals: Vec<f64> = independent
            .iter()
            .map(|(_, v)| v[mi])
            .filter(|x| x.is_finite())
            .collect();
        st.push((m.name.clone(), metric_stats(&vals, m.worst_is_min)));
    }
    // Spearman rank correlation of every metric with every random parameter
    let sensitivity = (!study.spec.random_parameters.is_empty()).then(|| {
        let mut out = Vec::new();
        for (mi, m) in metrics.iter().enumerate() {
            let pairs: Vec<(&[f64], f64)> = independent
                .iter()
                .filter(|(_, v)| v[mi].is_finite())
                .map(|(smp, v)| (study.sample_values[*smp as usize].as_slice(), v[mi]))
                .collect();
            let y: Vec<f64> = pairs.iter().map(|x| x.1).collect();
            let per = study
                .spec
                .random_parameters
                .iter()
                .enumerate()
                .map(|(k, r)| {
                    let x: Vec<f64> = pairs.iter().map(|x| x.0[k]).collect();
                    let rho = crate::analysis::extremes::spearman(&x, &y);
                    (r.path.clone(), rho.filter(|r| r.is_finite()))
                })
                .collect();
            out.push((m.name.clone(), per));
        }
        Named(out)
    });
    let n_ok = ok.len();
    let n_failed = failed.len();
    let adaptive = match &study.spec.samples {
        Samples::Adaptive(a) if study.point_sampled(p) => {
            let targets: Vec<TargetState> = a
                .until
                .iter()
                .map(|t| {
                    let mi = METRICS
                        .iter()
                        .position(|m| m.name == t.metric)
                        .expect("a metric (checked on load)");
                    let xs: Vec<f64> = ok
                        .iter()
                        .map(|(_, v)| v[mi])
                        .filter(|x| x.is_finite())
                        .collect();
                    let (half, asked, met) = target_check(t, &xs);
                    TargetState {
                        metric: t.metric.clone(),
                        target_half_width: asked,
                        half_width: half,
                        met,
                    }
                })
                .collect();
            let target_met = targets.iter().all(|t| t.met);
            let complete = n_ok + n_failed == n_jobs;
            Some(AdaptivePoint {
                samples: n_jobs,
                target_met,
                // a complete point short of max with a target unmet waits for its next
                // round (an interrupt between rounds)
                state: if target_met && complete {
                    "met"
                } else if complete && n_jobs as u64 >= a.max {
                    "max"
                } else {
                    "running"
                },
                targets,
            })
        }
        _ => None,
    };
    let sobol = (study.spec.design == crate::study::design::Design::Saltelli)
        .then(|| sobol_of_point(study, metrics, ok));
    PointSummary {
        index: p,
        labels: study.point_labels(p),
        params: study.point_params(p),
        n_jobs,
        n_ok,
        n_failed,
        n_missing: n_jobs - n_ok - n_failed,
        failures: failed
            .iter()
            .take(3)
            .map(|(s, e)| format!("sample {s}: {e}"))
            .collect(),
        stats: Named(st),
        adaptive,
        spearman: sensitivity,
        sobol,
    }
}

/// Stage 3 of [`aggregate`]: every metric's worst value over the study, with its job.
fn envelope(study: &Study, metrics: &[StatMetric], env: Vec<Option<Worst>>) -> Vec<EnvelopeEntry> {
    metrics
        .iter()
        .zip(env)
        .filter_map(|(m, e)| {
            let (value, ji, time_s, place) = e?;
            let job = study.job(ji);
            Some(EnvelopeEntry {
                metric: m.name.clone(),
                worst: if m.worst_is_min { "min" } else { "max" },
                value,
                key: job.key,
                point: job.point,
                labels: study.point_labels(job.point),
                params: study.point_params(job.point),
                sample: job.sample,
                time_s,
                place,
            })
        })
        .collect()
}

/// Aggregate the records in `files` (duplicates by key counted once): read them, then each
/// grid point's summary, then the study's envelope.
pub fn aggregate(study: &Study, files: &[&Path]) -> anyhow::Result<StudySummary> {
    let Collected {
        metrics,
        mut ok,
        mut failed,
        failures_by_kind,
        env,
    } = collect(study, files)?;
    let points: Vec<PointSummary> = (0..study.point_count())
        .map(|p| {
            let n = study.point_job_count(p) as usize;
            point_summary(study, &metrics, p, &mut ok[p], &mut failed[p], n)
        })
        .collect();
    let jobs_ok = points.iter().map(|p| p.n_ok).sum();
    let jobs_failed = points.iter().map(|p| p.n_failed).sum();
    Ok(StudySummary {
        study: study.spec.name.clone(),
        study_hash: study.hash.clone(),
        axes: study
            .axes
            .iter()
            .map(|a| AxisInfo {
                name: a.name.clone(),
                paths: a.paths.clone(),
                labels: a.labels.clone(),
            })
            .collect(),
        metrics: metrics.iter().map(|m| m.name.clone()).collect(),
        jobs: study.job_count(),
        jobs_ok,
        jobs_failed,
        failures_by_kind,
        jobs_missing: study.job_count() - jobs_ok - jobs_failed,
        points,
        envelope: envelope(study, &metrics, env),
    })
}

/// The Sobol indices of every metric at one point from its successful jobs (sample, values):
/// the rows of the Saltelli design whose d + 2 jobs all succeeded with finite values.
fn sobol_of_point(
    study: &Study,
    metrics: &[StatMetric],
    ok: &[(u64, Vec<f64>)],
) -> Named<SobolEntry> {
    let d = study.spec.random_parameters.len();
    let k = d + 2;
    let by_sample: HashMap<u64, &Vec<f64>> = ok.iter().map(|(s, v)| (*s, v)).collect();
    let rows = ok
        .iter()
        .map(|(s, _)| s / k as u64)
        .max()
        .map_or(0, |r| r + 1);
    let mut out = Vec::new();
    for (mi, m) in metrics.iter().enumerate() {
        let (mut ya, mut yb) = (Vec::new(), Vec::new());
        let mut yab: Vec<Vec<f64>> = vec![Vec::new(); d];
        for r in 0..rows {
            let vals: Option<Vec<f64>> = (0..k as u64)
                .map(|role| {
                    by_sample
                        .get(&(r * k as u64 + role))
                        .map(|v| v[mi])
                        .filter(|x| x.is_finite())
                })
                .collect();
            if let Some(v) = vals {
                ya.push(v[0]);
                yb.push(v[1]);
                for i in 0..d {
                    yab[i].push(v[2 + i]);
                }
            }
        }
        let ix = crate::analysis::sobol::sobol_indices(&ya, &yb, &yab, study.spec.seed);
        let indices = study
            .spec
            .random_parameters
            .iter()
            .enumerate()
            .map(|(i, r)| (r.path.clone(), ix.as_ref().map(|ix| ix[i])))
            .collect();
        out.push((
            m.name.to_string(),
            SobolEntry {
                rows: ya.len(),
                indices,
            },
        ));
    }
    Named(out)
}

/// The [`MetricStats`] of the values `vals` of a metric (None without values); `worst_is_min`
/// for a metric whose worst value is its minimum.
fn metric_stats(vals: &[f64], worst_is_min: bool) -> Option<MetricStats> {
    let st = stats(vals)?;
    let sign = if worst_is_min { -1.0 } else { 1.0 };
    let worst: Vec<f64> = vals.iter().map(|x| sign * x).collect();
    let mut sorted = worst.clone();
    sorted.sort_by(f64::total_cmp);
    let num = |x: Option<f64>| x.filter(|x| x.is_finite());
    let g = crate::analysis::extremes::gumbel_fit(&worst);
    Some(MetricStats {
        stats: st,
        p95_upper95: num(crate::analysis::extremes::p95_upper95(&sorted).map(|x| sign * x)),
        gumbel_mu: num(g.map(|g| g.mu)),
        gumbel_beta: num(g.map(|g| g.beta)),
        gumbel_p95: num(g.map(|g| sign * g.p95)),
        gumbel_p99: num(g.map(|g| sign * g.p99)),
        gumbel_ks_d: num(g.map(|g| g.ks_d)),
        gumbel_ppcc: num(g.map(|g| g.ppcc)),
    })
}

fn cell(v: Option<f64>) -> String {
    match v {
        // shortest round-trip form, always with a decimal point or exponent (5.0, not 5)
        Some(x) if x.is_finite() => format!("{x:?}"),
        _ => String::new(),
    }
}

/// Write `summary.csv`: one row per grid point, in grid order.
pub fn write_csv(s: &StudySummary) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(s.axes.iter().map(|a| a.name.clone()));
    head.extend(["n_jobs", "n_ok", "n_failed", "n_missing"].map(String::from));
    // adaptive samples: where each point's rounds ended and the half-widths reached
    let targets: Vec<String> = s
        .points
        .iter()
        .find_map(|p| p.adaptive.as_ref())
        .map(|a| a.targets.iter().map(|t| t.metric.clone()).collect())
        .unwrap_or_default();
    if !targets.is_empty() {
        head.extend(["adaptive_state", "target_met"].map(String::from));
        for m in &targets {
            head.push(format!("{m}_ci95_half_width"));
            head.push(format!("{m}_ci95_half_width_target"));
        }
    }
    let names = MetricStats::default().columns().map(|(name, _)| name);
    for m in &s.metrics {
        for f in names {
            head.push(format!("{m}_{f}"));
        }
    }
    w.write_record(&head)?;
    for p in &s.points {
        let mut row: Vec<String> = vec![p.index.to_string()];
        row.extend(p.labels.iter().cloned());
        row.extend([p.n_jobs, p.n_ok, p.n_failed, p.n_missing].map(|x| x.to_string()));
        if !targets.is_empty() {
            match &p.adaptive {
                Some(a) => {
                    row.push(a.state.to_string());
                    row.push(a.target_met.to_string());
                    for t in &a.targets {
                        row.push(cell(t.half_width));
                        row.push(cell(t.target_half_width));
                    }
                }
                None => row.extend(std::iter::repeat_n(String::new(), 2 + 2 * targets.len())),
            }
        }
        for m in &s.metrics {
            match p.stats.get(m).copied().flatten() {
                Some(st) => row.extend(st.columns().map(|(_, v)| cell(v))),
                None => row.extend(names.map(|_| String::new())),
            }
        }
        w.write_record(&row)?;
    }
    Ok(w.into_inner()?)
}

/// Aggregate `files` and write the folder's `summary.csv` and `summary.json`.
pub fn write_summaries(
    study: &Study,
    dir: &ResultsDir,
    files: &[&Path],
) -> anyhow::Result<StudySummary> {
    let s = aggregate(study, files)?;
    write_atomic(&dir.summary_csv(), &write_csv(&s)?)?;
    write_json_atomic(&dir.summary_json(), &s)?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert_eq!(percentile(&v, 1.0), 5.0);
        // type 7: h = (n − 1) p = 0.2 → 1 + 0.2 (2 − 1)
        assert!((percentile(&v, 0.05) - 1.2).abs() < 1e-15);
        assert!((percentile(&v, 0.95) - 4.8).abs() < 1e-15);
        assert_eq!(percentile(&[7.0], 0.95), 7.0);
    }

    #[test]
    fn statistics_with_the_student_t_interval() {
        assert!(stats(&[]).is_none());
        let one = stats(&[2.0]).unwrap();
        assert_eq!(
            (one.n, one.mean, one.std, one.ci95_low),
            (1, 2.0, None, None)
        );
        // 1, 2, 3, 4, 5: mean 3, s = √2.5; t(0.975, 4) = 2.776445105 (tables)
        let s = stats(&[5.0, 1.0, 4.0, 2.0, 3.0]).unwrap();
        assert_eq!(s.mean, 3.0);
        assert!((s.std.unwrap() - 2.5f64.sqrt()).abs() < 1e-15);
        let half = 2.776445105 * 2.5f64.sqrt() / 5f64.sqrt();
        assert!((s.ci95_high.unwrap() - 3.0 - half).abs() < 1e-8);
        assert!((3.0 - s.ci95_low.unwrap() - half).abs() < 1e-8);
        assert_eq!((s.min, s.max, s.p50), (1.0, 5.0, 3.0));
    }

    #[test]
    fn named_values_serialise_as_objects_with_sorted_keys_at_every_level() {
        // inserted in the study's order (b before a), fields in the type's order (n first):
        // written sorted at both levels, as summary.json has always been
        let st = metric_stats(&[1.0, 2.0, 4.0], false);
        let n = Named(vec![("b".to_string(), st), ("a".to_string(), None)]);
        assert_eq!(n.get("b"), Some(&st));
        assert_eq!(n.get("c"), None);
        let text = serde_json::to_string(&n).unwrap();
        assert!(text.starts_with(r#"{"a":null,"b":{"ci95_high":"#), "{text}");
        let keys: Vec<&str> = text
            .split('"')
            .skip(5)
            .step_by(2)
            .filter(|k| {
                k.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            })
            .collect();
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        assert_eq!(keys, sorted);
        assert_eq!(keys.len(), 17);
    }
}
