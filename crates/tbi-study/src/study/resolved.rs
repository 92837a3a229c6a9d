//! The resolved study: grid points in grid order, jobs with keys, seeds and random
//! parameters, and each job's case and parameters.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use sha2::{Digest, Sha256};

use serde_json::{Map, Value};
use tbi_solver::{Case, Params};

use crate::io::input::{from_value, parse_json, read_text, InputError};
use crate::study::design::Design;

use super::*;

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

/// The most grid points a study holds (about 70 bytes each when loaded, whatever its number
/// of jobs: 0.7 GB at this bound).
pub const MAX_GRID_POINTS: usize = 10_000_000;

/// The most jobs a results folder holds (every sampled point at its most samples). Job keys
/// are 64-bit digests: at 10⁷ jobs two keys collide with a probability of about 3·10⁻⁶ (n²/2⁶⁵),
/// at 10⁹ with about 3 %; and the statistics keep every job's metrics in memory (about
/// 0.4 kB a job, 4 GB at this bound). A larger study is refused by `tbi run`, `tbi slurm` and
/// shard runs (`tbi plan` still plans it); split its grid into several studies.
pub const MAX_RUN_JOBS: u64 = 10_000_000;

/// A `fmt::Write` into a SHA-256 digest (a debug text digested without being kept).
struct DigestWriter(Sha256);

impl std::fmt::Write for DigestWriter {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.0.update(s.as_bytes());
        Ok(())
    }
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
    /// Whether each grid point has random roughness.
    pub point_random: Vec<bool>,
    /// Nominal time steps of each grid point's case.
    pub point_steps: Vec<usize>,
    /// Estimated relative cost of one job at each grid point (steps × per-step work).
    pub point_cost: Vec<f64>,
    /// Whether each grid point's passage runs the exact modal solver (moving forces), whose
    /// cost model is its own.
    pub point_exact: Vec<bool>,
    /// Batch family of each grid point: points whose resolved parameters differ only in the
    /// random roughness share one (their jobs can be integrated as one batch,
    /// [`tbi_solver::batch`]); numbered in order of first appearance.
    pub point_family: Vec<usize>,
    /// Jobs of each grid point so far: samples × jobs per sample at a sampled point (under
    /// adaptive samples, the rounds added so far), 1 otherwise. The jobs themselves are made
    /// when asked for ([`Study::job`], [`Study::jobs`]): a study holds a few numbers per grid
    /// point, whatever its number of jobs.
    point_jobs: Vec<u64>,
    /// Index of each point's first job, and the job count last (grid points + 1 entries): the
    /// jobs are numbered in (point, sample) order.
    job_first: Vec<u64>,
    /// The random parameter values of samples 0, 1, … up to the most samples a point can use
    /// (empty without random parameters).
    pub sample_values: Vec<Vec<f64>>,
    /// sha256 of the canonical JSON of the spec.
    pub hash: String,
}

/// Check the `samples` field.
pub(crate) fn check_samples(s: &Samples) -> Result<(), String> {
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
pub(crate) fn check_random_parameters(spec: &StudySpec, axes: &[Axis]) -> Result<(), String> {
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
pub(crate) fn sample_values(spec: &StudySpec) -> Vec<Vec<f64>> {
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
        let mut base_case: Case = from_value(file, "base: ", spec.base.clone())?;
        // a measured level is read once, into the base (the study's header then holds it)
        let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
        crate::io::input::read_profile_file(&mut base_case, &dir, file)?;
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
                if p == "track.profile_file"
                    || p.starts_with("track.profile.")
                    || p == "track.profile"
                {
                    return Err(err(format!(
                        "axis `{p}`: a measured level is read once, from the base; run one study per record (an axis over `track.profile_band_m` is fine)"
                    )));
                }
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
        // Grid points in order (first axis outermost), numbered, their levels computed when
        // asked for ([`Study::point_levels`]).
        let total = axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.len()))
            .filter(|&n| n <= MAX_GRID_POINTS)
            .ok_or_else(|| {
                let sizes: Vec<String> = axes.iter().map(|a| a.len().to_string()).collect();
                err(format!(
                    "the grid has {} points (axes of {} values), more than the {MAX_GRID_POINTS} a study holds; split it into several studies",
                    axes.iter().map(|a| a.len() as f64).product::<f64>(),
                    sizes.join(" × ")
                ))
            })?;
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
            point_random: Vec::with_capacity(total),
            point_steps: Vec::with_capacity(total),
            point_exact: Vec::with_capacity(total),
            point_cost: Vec::with_capacity(total),
            point_family: Vec::with_capacity(total),
            point_jobs: Vec::new(),
            job_first: Vec::new(),
            sample_values: Vec::new(),
        };
        study.sample_values = sample_values(&study.spec);
        // Each point resolved (in parallel, a chunk at a time: a large grid spends its load
        // time here), its family by a 128-bit digest of the shared part's full debug text
        // (equal exactly when the parameters are, up to a collision of probability n²/2¹²⁹; a
        // digest instead of the text keeps a few bytes per point)
        let mut families: std::collections::HashMap<u128, usize> = Default::default();
        const CHUNK: usize = 1 << 16;
        for lo in (0..total).step_by(CHUNK) {
            let chunk: Vec<(bool, usize, f64, u128, bool)> = (lo..(lo + CHUNK).min(total))
                .into_par_iter()
                .map(|p| {
                    let params = study.point_params_resolved(p).map_err(|e| {
                        InputError::at(file, format!("grid point {}: {}", study.point_text(p), e.0))
                    })?;
                    let steps = params.nominal_steps();
                    let mut digest = DigestWriter(Sha256::new());
                    let _ = write!(digest, "{:?}", tbi_solver::batch::shared_part(&params));
                    let bytes: [u8; 32] = digest.0.finalize().into();
                    let mut head = [0u8; 16];
                    head.copy_from_slice(&bytes[..16]);
                    Ok((
                        params.track.roughness.random().is_some(),
                        steps,
                        job_cost(&params, steps),
                        u128::from_le_bytes(head),
                        params.solver.integrator == tbi_solver::params::Integrator::ExactModal,
                    ))
                })
                .collect::<Result<_, InputError>>()?;
            for (random, steps, cost, digest, exact) in chunk {
                study.point_random.push(random);
                study.point_exact.push(exact);
                study.point_steps.push(steps);
                study.point_cost.push(cost);
                let next = families.len();
                study
                    .point_family
                    .push(*families.entry(digest).or_insert(next));
            }
        }
        let first = study.spec.samples.first() * study.jobs_per_sample();
        study.point_jobs = (0..total)
            .map(|p| if study.point_sampled(p) { first } else { 1 })
            .collect();
        study.number_jobs();
        for (i, entry) in keep.iter().enumerate() {
            // against every job the study can run (adaptive: up to max samples a point)
            let sample = entry.get("sample").and_then(|v| v.as_u64());
            let hit = (0..study.point_count()).any(|p| {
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

    /// The number of grid points.
    pub fn point_count(&self) -> usize {
        self.point_random.len()
    }

    /// The level of each axis at grid point `p` (the first axis outermost).
    pub fn point_levels(&self, p: usize) -> Vec<usize> {
        let mut levels = vec![0; self.axes.len()];
        let mut rest = p;
        for (a, axis) in self.axes.iter().enumerate().rev() {
            levels[a] = rest % axis.len();
            rest /= axis.len();
        }
        levels
    }

    /// The most jobs the study can run: every sampled point at its most samples.
    pub fn most_job_count(&self) -> u64 {
        let most = self.most_jobs_per_point();
        (0..self.point_count())
            .map(|p| if self.point_sampled(p) { most } else { 1 })
            .sum()
    }

    /// Refuse a study too large for one results folder ([`MAX_RUN_JOBS`]).
    pub fn check_runnable(&self) -> Result<(), InputError> {
        let most = self.most_job_count();
        if most > MAX_RUN_JOBS {
            return Err(InputError::at(
                &self.file,
                format!(
                    "the study can run {most} jobs ({} grid points × up to {} samples × {} job(s) a sample), more than the {MAX_RUN_JOBS} a results folder holds (64-bit job keys stay unique with a probability of 1 − 3·10⁻⁶ there; the statistics keep about 0.4 kB a job in memory); split the grid into several studies or take fewer samples",
                    self.point_count(),
                    self.spec.samples.most(),
                    self.jobs_per_sample()
                ),
            ));
        }
        Ok(())
    }

    /// The number of jobs (so far, under adaptive samples).
    pub fn job_count(&self) -> usize {
        self.job_first.last().copied().unwrap_or(0) as usize
    }

    /// The number of jobs of grid point `p` (so far, under adaptive samples).
    pub fn point_job_count(&self, p: usize) -> u64 {
        self.point_jobs[p]
    }

    /// The grid point of job `i`.
    pub fn job_point(&self, i: usize) -> usize {
        self.job_first.partition_point(|&f| f <= i as u64) - 1
    }

    /// The grid point and sample index of job `i`.
    pub fn job_position(&self, i: usize) -> (usize, u64) {
        let p = self.job_point(i);
        (p, i as u64 - self.job_first[p])
    }

    /// Job `i` (in (point, sample) order).
    pub fn job(&self, i: usize) -> Job {
        let (p, s) = self.job_position(i);
        self.make_job(p, s)
    }

    /// Every job, in (point, sample) order, made one by one.
    pub fn jobs(&self) -> impl Iterator<Item = Job> + '_ {
        (0..self.point_count())
            .flat_map(move |p| (0..self.point_jobs[p]).map(move |s| self.make_job(p, s)))
    }

    /// The jobs of grid point `p` whose histories are kept (so far): how many, and the first
    /// of them.
    pub fn point_kept(&self, p: usize) -> (u64, Option<u64>) {
        let n = self.point_jobs[p];
        let params = self.point_params(p);
        let mut named: Vec<u64> = Vec::new();
        for entry in &self.spec.keep_history {
            let rest_match = entry
                .iter()
                .filter(|(k, _)| k.as_str() != "sample")
                .all(|(k, v)| params.get(k).is_some_and(|pv| values_equal(pv, v)));
            if !rest_match {
                continue;
            }
            match entry.get("sample").and_then(|v| v.as_u64()) {
                None => return (n, (n > 0).then_some(0)),
                Some(s) if s < n => named.push(s),
                Some(_) => {}
            }
        }
        named.sort_unstable();
        named.dedup();
        (named.len() as u64, named.first().copied())
    }

    /// Give each grid point p of `counts` its jobs 0 … n − 1 (adaptive rounds), then number
    /// the jobs again (once).
    pub(crate) fn set_point_jobs(&mut self, counts: &[(usize, u64)]) {
        if counts.is_empty() {
            return;
        }
        for &(p, n) in counts {
            self.point_jobs[p] = n;
        }
        self.number_jobs();
    }

    fn number_jobs(&mut self) {
        self.job_first.clear();
        self.job_first.reserve(self.point_jobs.len() + 1);
        let mut n = 0u64;
        for &k in &self.point_jobs {
            self.job_first.push(n);
            n += k;
        }
        self.job_first.push(n);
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
        for (a, lvl) in self.axes.iter().zip(self.point_levels(p)) {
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
            .zip(self.point_levels(p))
            .map(|(a, l)| a.labels[l].clone())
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
        self.point_steps
            .iter()
            .zip(&self.point_jobs)
            .map(|(&s, &n)| s as u64 * n)
            .sum()
    }
}

pub(crate) fn base_has_seed(base: &Value) -> bool {
    base.pointer("/track/random/seed").is_some()
}

pub(crate) fn matches(
    entry: &Map<String, Value>,
    params: &Map<String, Value>,
    sample: u64,
) -> bool {
    entry.iter().all(|(k, v)| {
        if k == "sample" {
            v.as_u64() == Some(sample)
        } else {
            params.get(k).is_some_and(|pv| values_equal(pv, v))
        }
    })
}

pub(crate) fn values_equal(a: &Value, b: &Value) -> bool {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}
