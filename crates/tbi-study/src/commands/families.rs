//! The commands of `tbi`, one function each, called by [`crate::commands::cli`] with parsed arguments.
//! Each returns the process exit code (0 ok, 1 some jobs or checks failed, 130 interrupted)
//! or an error (exit 2: bad input or I/O).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::analysis::stats::write_summaries;
use crate::files::results::{CaseDir, ResultsDir};
use crate::io::input::{load_case, InputError};
use crate::io::output::{print_summary, write_atomic, write_history_csv, write_json_atomic};
pub use crate::run::runner::run_loaded;
use crate::run::runner::worker_threads;
use crate::study::Study;

pub fn simulate(
    case: Option<PathBuf>,
    out: Option<PathBuf>,
    speed: Option<f64>,
) -> anyhow::Result<u8> {
    let mut c = load_case(case.as_ref())?;
    let file = case
        .clone()
        .unwrap_or_else(|| PathBuf::from("(default case)"));
    if let Some(v) = speed {
        c.speed_m_s = Some(v);
    }
    let params = c.resolve().map_err(|e| {
        let at = if speed.is_some() && e.field() == "speed_m_s" {
            PathBuf::from("--speed")
        } else {
            file.clone()
        };
        InputError::at(&at, e)
    })?;
    let to_dir = out.as_ref().filter(|d| d.as_os_str() != "-");
    let opts = tbi_solver::Options {
        history: to_dir.is_some(),
        ..Default::default()
    };
    let outcome = match tbi_solver::simulate_with(&params, &opts) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: solve failed: {e}");
            return Ok(1);
        }
    };
    let mut so = std::io::stdout().lock();
    match (&out, to_dir) {
        (_, Some(dir)) => {
            let cd = CaseDir::new(dir);
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            write_json_atomic(&cd.summary_json(), &outcome.summary)?;
            if let Some(h) = &outcome.history {
                let mut buf = Vec::new();
                write_history_csv(&mut buf, h)?;
                write_atomic(&cd.history_csv(), &buf)?;
            }
            print_summary(&outcome.summary, &mut so)?;
            writeln!(
                so,
                "wrote {} and {}",
                cd.summary_json().display(),
                cd.history_csv().display()
            )?;
        }
        (Some(_), None) => {
            let text = serde_json::to_string_pretty(&outcome.summary)?;
            writeln!(so, "{text}")?;
        }
        (None, None) => print_summary(&outcome.summary, &mut so)?,
    }
    Ok(0)
}

/// `tbi trains [NAME] [--json]`.
fn resolve_train(n: &str) -> anyhow::Result<tbi_solver::params::VehicleParams> {
    let known = tbi_solver::trains::names();
    if !known.iter().any(|k| k.eq_ignore_ascii_case(n)) {
        return Err(InputError(format!(
            "train `{n}` is not in the library; it has: {}",
            known.join(", ")
        ))
        .into());
    }
    let case = tbi_solver::Case {
        vehicle: tbi_solver::case::VehicleSpec {
            train: Some(n.to_string()),
            ..Default::default()
        },
        ..Default::default()
    };
    Ok(case
        .resolve()
        .map_err(|e| InputError(format!("train `{n}`: {e}")))?
        .vehicle)
}

/// The train library: per train its name, model, number of axles, length \[m\], mass \[t\]
/// and source (axles, length and mass null for HSLM-B, whose N and d the user gives).
pub fn library() -> Vec<serde_json::Value> {
    tbi_solver::trains::entries()
        .iter()
        .map(|e| {
            let (axles, length, mass) = match resolve_train(e.name) {
                Ok(v) => {
                    let (x, p) = v.static_axles();
                    (
                        serde_json::json!(x.len()),
                        serde_json::json!(v.length_m()),
                        serde_json::json!(
                            p.iter().sum::<f64>() / tbi_solver::params::GRAVITY_M_S2 / 1e3
                        ),
                    )
                }
                Err(_) => Default::default(),
            };
            serde_json::json!({"name": e.name, "model": e.kind, "axles": axles,
                "length_m": length, "mass_t": mass, "source": e.source})
        })
        .collect()
}

/// One library train: name, source, axles from the first \[m\], loads \[N\], length \[m\].
pub fn library_train(n: &str) -> anyhow::Result<serde_json::Value> {
    let v = resolve_train(n)?;
    let e = tbi_solver::trains::entries()
        .into_iter()
        .find(|e| e.name.eq_ignore_ascii_case(n))
        .expect("resolved, so in the library");
    let (x, p) = v.static_axles();
    Ok(serde_json::json!({
        "name": e.name, "source": e.source, "axles_m": x, "loads_n": p,
        "length_m": v.length_m(),
    }))
}

pub fn trains(name: Option<&str>, json: bool) -> anyhow::Result<u8> {
    let mut o = std::io::stdout().lock();
    match name {
        None => {
            let lib = library();
            // columns as wide as their longest entry
            let width = |k: &str, head: &str| {
                lib.iter()
                    .map(|e| e[k].as_str().unwrap_or("").chars().count())
                    .chain([head.len()])
                    .max()
                    .unwrap_or(0)
            };
            let (wn, wm) = (width("name", "name"), width("model", "model"));
            writeln!(
                o,
                "{:<wn$} {:<wm$} {:>6} {:>10} {:>10}  source",
                "name", "model", "axles", "length_m", "mass_t"
            )?;
            for e in lib {
                let s = |k: &str| e[k].as_str().unwrap_or("").to_string();
                match (
                    e["axles"].as_u64(),
                    e["length_m"].as_f64(),
                    e["mass_t"].as_f64(),
                ) {
                    (Some(n), Some(l), Some(m)) => writeln!(
                        o,
                        "{:<wn$} {:<wm$} {:>6} {:>10.3} {:>10.1}  {}",
                        s("name"),
                        s("model"),
                        n,
                        l,
                        m,
                        s("source")
                    )?,
                    // (HSLM-B has no axles until its N and d are given)
                    _ => writeln!(
                        o,
                        "{:<wn$} {:<wm$} {:>6} {:>10} {:>10}  {}",
                        s("name"),
                        s("model"),
                        "N",
                        "(N-1) d",
                        "–",
                        s("source")
                    )?,
                }
            }
        }
        Some(n) => {
            let doc = library_train(n)?;
            if json {
                writeln!(o, "{}", serde_json::to_string_pretty(&doc)?)?;
            } else {
                let e = tbi_solver::trains::entries()
                    .into_iter()
                    .find(|e| e.name.eq_ignore_ascii_case(n))
                    .expect("resolved, so in the library");
                writeln!(o, "{} — {} ({})", e.name, e.kind, e.source)?;
                writeln!(o, "{:>4} {:>10} {:>10}", "axle", "x_m", "load_kN")?;
                let x = doc["axles_m"].as_array().cloned().unwrap_or_default();
                let p = doc["loads_n"].as_array().cloned().unwrap_or_default();
                for (k, (x, p)) in x.iter().zip(&p).enumerate() {
                    let (x, p) = (
                        x.as_f64().unwrap_or(f64::NAN),
                        p.as_f64().unwrap_or(f64::NAN),
                    );
                    writeln!(o, "{:>4} {:>10.4} {:>10.2}", k + 1, x, p / 1e3)?;
                }
            }
        }
    }
    Ok(0)
}

/// `tbi trains --check CASE.json`: the case's train against EN 1991-2 Annex E.1.
pub fn trains_check(case: &Path) -> anyhow::Result<u8> {
    let c = load_case(Some(&case.to_path_buf()))?;
    let p = c.resolve().map_err(|e| InputError::at(case, e))?;
    let checks = tbi_solver::en1991::annex_e_checks(&p.vehicle);
    let mut o = std::io::stdout().lock();
    writeln!(
        o,
        "{:<52} {:>16} {:>14}  covered by HSLM",
        "EN 1991-2 Annex E.1 limit", "limit", "train"
    )?;
    for k in &checks {
        writeln!(
            o,
            "{:<52} {:>16} {:>14}  {}",
            k.name,
            k.limit,
            k.value
                .map_or("–".to_string(), |v| format!("{v:.3} {}", k.unit)),
            match k.covered {
                Some(true) => "yes",
                Some(false) => "NO",
                None => "not determined",
            }
        )?;
    }
    let outside = checks.iter().filter(|k| k.covered == Some(false)).count();
    writeln!(
        o,
        "{}",
        if outside == 0 {
            "HSLM covers this train wherever its model tells (EN 1991-2 §6.4.6.1.1(6))".to_string()
        } else {
            format!("{outside} limit(s) exceeded: HSLM does not cover this train; analyse it as a real train (EN 1991-2 §6.4.6.1.1(6))")
        }
    )?;
    Ok(if outside == 0 { 0 } else { 1 })
}

pub fn validate(json: bool) -> anyhow::Result<u8> {
    let checks = tbi_solver::verification::run_all();
    let failed = checks.iter().filter(|c| !c.pass).count();
    let mut o = std::io::stdout().lock();
    if json {
        writeln!(o, "{}", serde_json::to_string_pretty(&checks)?)?;
    } else {
        writeln!(
            o,
            "{:<72} {:>14} {:>14} {:>10} {:>9}  result",
            "check", "tbi", "reference", "error", "tol"
        )?;
        for c in &checks {
            writeln!(
                o,
                "{:<72} {:>14.6e} {:>14.6e} {:>10.2e} {:>9.1e}  {}",
                c.name,
                c.value,
                c.reference,
                c.error,
                c.tolerance,
                if c.pass { "ok" } else { "FAIL" }
            )?;
        }
        writeln!(
            o,
            "validate: {} passed, {} failed",
            checks.len() - failed,
            failed
        )?;
    }
    Ok(if failed == 0 { 0 } else { 1 })
}

pub fn plan(file: &Path, threads: Option<usize>, calibrate: bool) -> anyhow::Result<u8> {
    let study = Study::load(file)?;
    let threads = worker_threads(threads, false);
    let mut o = std::io::stdout().lock();
    writeln!(o, "study        {}", study.spec.name)?;
    writeln!(o, "seed         {}", study.spec.seed)?;
    match &study.spec.samples {
        crate::study::Samples::Fixed(n) if study.jobs_per_sample() > 1 => writeln!(
            o,
            "samples      {n} base rows of the Saltelli design per grid point, {} jobs each",
            study.jobs_per_sample()
        )?,
        crate::study::Samples::Fixed(n) => writeln!(
            o,
            "samples      {n} per grid point with random roughness or parameters"
        )?,
        crate::study::Samples::Adaptive(a) => writeln!(
            o,
            "samples      adaptive: {} then rounds of {} up to {} per grid point, until {}",
            a.min,
            a.batch,
            a.max,
            a.until
                .iter()
                .map(|t| match (t.ci95_half_width, t.ci95_half_width_rel) {
                    (Some(h), _) => format!("{} ±{h:e}", t.metric),
                    (_, Some(r)) => format!("{} ±{}%", t.metric, r * 100.0),
                    _ => t.metric.clone(),
                })
                .collect::<Vec<_>>()
                .join(", ")
        )?,
    }
    for r in &study.spec.random_parameters {
        writeln!(
            o,
            "random       {} ~ {} ({})",
            r.path,
            serde_json::to_string(&r.distribution).unwrap_or_default(),
            match study.spec.design {
                crate::study::design::Design::Mc => "Monte Carlo",
                crate::study::design::Design::Lhs => "Latin hypercube",
                crate::study::design::Design::Saltelli => "Saltelli design for Sobol indices",
            }
        )?;
    }
    for a in &study.axes {
        let shown: Vec<&str> = a.labels.iter().map(|s| s.as_str()).collect();
        let text = if shown.len() > 12 {
            format!(
                "{} … {} ({} values)",
                shown[..6].join(", "),
                shown[shown.len() - 3..].join(", "),
                shown.len()
            )
        } else {
            format!("{} ({} values)", shown.join(", "), shown.len())
        };
        writeln!(
            o,
            "axis         {} [{}]: {}",
            a.name,
            a.paths.join(" + "),
            text
        )?;
    }
    let random = study.point_random.iter().filter(|r| **r).count();
    writeln!(
        o,
        "grid points  {} ({} with random roughness)",
        study.points.len(),
        random
    )?;
    writeln!(o, "jobs         {}", study.jobs.len())?;
    // adaptive samples: the first rounds are the least a study runs, max per point the most
    let (least, most) = cost_range(&study);
    if let crate::study::Samples::Adaptive(_) = &study.spec.samples {
        let most_jobs: u64 = (0..study.points.len())
            .map(|p| {
                if study.point_sampled(p) {
                    study.most_jobs_per_point()
                } else {
                    1
                }
            })
            .sum();
        writeln!(
            o,
            "adaptive     {} jobs in the first rounds (the least), at most {most_jobs} ({:.1}× the cost of the least)",
            study.jobs.len(),
            most / least.max(f64::MIN_POSITIVE)
        )?;
    }
    let steps = study.total_steps();
    writeln!(o, "time steps   {steps}")?;
    if calibrate {
        if let Some(est) = estimate_wall_time(&study, threads) {
            writeln!(
                o,
                "calibration  {:.3} µs per unit of cost ({} job(s), {:.3} s){}",
                est.seconds_per_cost * 1e6,
                est.calibration_jobs,
                est.calibration_s,
                if est.history_s > 0.0 {
                    format!("; kept histories {:.2} s to write and plot", est.history_s)
                } else {
                    String::new()
                }
            )?;
            writeln!(
                o,
                "estimate     {} on {} thread(s) in batches of up to {} (a job in a batch {:.2} of its time alone; the longest batch {})",
                human_time(est.wall_s),
                threads,
                crate::run::runner::DEFAULT_BATCH,
                est.batch_factor,
                human_time(est.longest_batch_s)
            )?;
            if most > least {
                writeln!(
                    o,
                    "estimate     at most {} if every point runs to its max samples",
                    human_time(est.wall_s * most / least)
                )?;
            }
        }
    }
    Ok(0)
}

/// The estimated cost of the study's jobs as they are (under adaptive samples the first rounds:
/// the least) and with every sampled point at its most samples.
fn cost_range(study: &Study) -> (f64, f64) {
    let least: f64 = study.jobs.iter().map(|j| study.point_cost[j.point]).sum();
    let most: f64 = (0..study.points.len())
        .map(|p| {
            let n = if study.point_sampled(p) {
                study.most_jobs_per_point()
            } else {
                1
            };
            study.point_cost[p] * n as f64
        })
        .sum();
    (least, most.max(least))
}

/// A wall-time estimate of a study.
struct Estimate {
    seconds_per_cost: f64,
    /// Measured time of a job in a batch over its single-job estimate.
    batch_factor: f64,
    calibration_jobs: usize,
    calibration_s: f64,
    history_s: f64,
    longest_batch_s: f64,
    wall_s: f64,
}

/// Estimate a study's wall time on `threads` threads: a few of its jobs are run (the cheapest
/// one that integrates anything, a median one and, with kept histories, the shortest kept one
/// with its history written), giving seconds per unit of the cost model, and one batch of the
/// cheapest family, giving what batching saves; the batches are then scheduled longest first on
/// the threads as `tbi run` does, and the writing of the kept
/// histories (and reading them back for the report's plots) and the summaries and report
/// are added.
fn estimate_wall_time(study: &Study, threads: usize) -> Option<Estimate> {
    let cost = |j: &crate::study::Job| study.point_cost[j.point];
    let mut by_cost: Vec<&crate::study::Job> = study
        .jobs
        .iter()
        .filter(|j| study.point_steps[j.point] > 0)
        .collect();
    if by_cost.is_empty() {
        return None;
    }
    by_cost.sort_by(|a, b| cost(a).total_cmp(&cost(b)));
    let mut picks = vec![by_cost[0]];
    let median = by_cost[by_cost.len() / 2];
    if median.key != by_cost[0].key && cost(median) * 2e-7 < 2.0 {
        picks.push(median); // (skip a median job that would take long on its own)
    }
    let t0 = std::time::Instant::now();
    // each calibration job the best of up to three runs (the first pays for cold caches),
    // within about a second of calibration
    let runs: Vec<(f64, f64)> = picks
        .iter()
        .map(|j| {
            let mut best = crate::run::runner::execute(study, j).2;
            for _ in 0..2 {
                if best > 0.3 {
                    break;
                }
                best = best.min(crate::run::runner::execute(study, j).2);
            }
            (cost(j), best)
        })
        .collect();
    // t = a + b·cost: with two jobs of clearly different cost, a (set-up: the model, the rail
    // profile, the static reference) and b from both; otherwise proportional
    let (fixed_s, seconds_per_cost) = match runs.as_slice() {
        [(c1, t1), (c2, t2)] if *c2 > 1.5 * c1 => {
            let b = ((t2 - t1) / (c2 - c1)).max(0.0);
            ((t1 - b * c1).max(0.0), b)
        }
        _ => (
            0.0,
            runs.iter().map(|r| r.1).sum::<f64>() / runs.iter().map(|r| r.0).sum::<f64>().max(1.0),
        ),
    };
    // kept histories: the time to format one value, measured on the shortest kept job
    let kept: Vec<&crate::study::Job> = study.jobs.iter().filter(|j| j.keep_history).collect();
    let mut history_s = 0.0;
    let mut per_job_history = std::collections::HashMap::new();
    if let Some(j) = kept.iter().min_by(|a, b| cost(a).total_cmp(&cost(b))) {
        let mut job = (*j).clone();
        job.keep_history = true;
        let (_, hist, _) = crate::run::runner::execute(study, &job);
        if let Some(h) = hist {
            let t = std::time::Instant::now();
            let mut buf = Vec::new();
            let _ = write_history_csv(&mut buf, &h);
            let per_value = t.elapsed().as_secs_f64() / h.data.len().max(1) as f64;
            let cols = h.columns.len() as f64;
            for k in &kept {
                // rows ≈ nominal steps; written once, read back (faster) for the plots
                let s = 1.5 * per_value * cols * (study.point_steps[k.point] as f64 + 2.0);
                per_job_history.insert(k.key.clone(), s);
                history_s += s;
            }
        }
    }
    // batches as the runner makes them; one batch of the cheapest family (up to 8 jobs) run
    // to measure what batching saves against the single-job model
    let all: Vec<usize> = (0..study.jobs.len()).collect();
    let batches = study.batches(&all, crate::run::runner::DEFAULT_BATCH, threads);
    let single = |j: &crate::study::Job| fixed_s + cost(j) * seconds_per_cost;
    let mut batch_factor = 1.0;
    let mut batch_jobs = 0;
    if let Some(b) = batches
        .iter()
        .filter(|b| b.len() > 1 && study.point_steps[study.jobs[b[0]].point] > 0)
        .min_by(|a, b| cost(&study.jobs[a[0]]).total_cmp(&cost(&study.jobs[b[0]])))
    {
        // up to 8 jobs, within about a second of their single-job estimate (at least 2, and
        // none when two would take more than 3 s: the factor then stays 1, an upper bound)
        let mut jobs: Vec<&crate::study::Job> = Vec::new();
        let mut predicted = 0.0;
        for &i in b.iter().take(8) {
            let t = single(&study.jobs[i]);
            if jobs.len() >= 2 && predicted + t > 1.0 {
                break;
            }
            jobs.push(&study.jobs[i]);
            predicted += t;
        }
        if predicted <= 3.0 {
            let t = std::time::Instant::now();
            let _ = crate::run::runner::execute_batch(study, &jobs);
            let measured = t.elapsed().as_secs_f64();
            if predicted > 0.0 {
                batch_factor = (measured / predicted).clamp(0.05, 1.5);
            }
            batch_jobs = jobs.len();
        }
    }
    let calibration_s = t0.elapsed().as_secs_f64();
    // longest-first on `threads` workers, batch by batch, as the runner schedules
    let mut times: Vec<f64> = batches
        .iter()
        .map(|b| {
            let f = if b.len() > 1 { batch_factor } else { 1.0 };
            b.iter()
                .map(|&i| {
                    let j = &study.jobs[i];
                    f * single(j) + per_job_history.get(&j.key).copied().unwrap_or(0.0)
                })
                .sum::<f64>()
        })
        .collect();
    times.sort_by(|a, b| b.total_cmp(a));
    let mut load = vec![0.0f64; threads.max(1)];
    for t in &times {
        let w = (0..load.len())
            .min_by(|&a, &b| load[a].total_cmp(&load[b]))
            .unwrap_or(0);
        load[w] += t;
    }
    let makespan = load.iter().copied().fold(0.0, f64::max);
    // summaries and report: measured ≈ 0.015 s plus 0.3 ms per grid point
    let report_s = 0.015 + 3e-4 * study.points.len() as f64;
    Some(Estimate {
        seconds_per_cost,
        batch_factor,
        calibration_jobs: picks.len() + usize::from(!kept.is_empty()) + batch_jobs,
        calibration_s,
        history_s,
        longest_batch_s: times.first().copied().unwrap_or(0.0),
        wall_s: makespan + report_s,
    })
}

fn human_time(s: f64) -> String {
    if s < 10.0 {
        format!("{s:.2} s")
    } else if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

pub fn run_study(
    file: &Path,
    out: &Path,
    threads: Option<usize>,
    quiet: bool,
    batch: usize,
) -> anyhow::Result<u8> {
    let study = Study::load(file)?;
    run_loaded(&study, out, threads, quiet, batch)
}

/// The study of a results folder that holds finished jobs; an error that says what to do
/// when it holds none.
fn finished_study(rd: &ResultsDir) -> anyhow::Result<Study> {
    let study = crate::run::adaptive::study_of(rd)?;
    let jobs = rd.jobs();
    let n = crate::files::records::read_all(&jobs)?.len();
    if n == 0 {
        let hint = if rd.shards().exists() {
            format!(
                "it holds shards: merge them with `tbi merge {}`",
                rd.root().display()
            )
        } else {
            "run the study first (`tbi run STUDY --out DIR`)".to_string()
        };
        return Err(InputError(format!(
            "{}: no finished jobs ({} is missing or empty); {hint}",
            rd.root().display(),
            jobs.display()
        ))
        .into());
    }
    Ok(study)
}

pub fn summarize(dir: &Path) -> anyhow::Result<u8> {
    let rd = ResultsDir::new(dir);
    let study = finished_study(&rd)?;
    let s = write_summaries(&study, &rd, &[&rd.jobs()])?;
    eprintln!(
        "{}: {} of {} jobs recorded ({} ok, {} failed); wrote {}/summary.csv and summary.json",
        study.spec.name,
        s.jobs_ok + s.jobs_failed,
        s.jobs,
        s.jobs_ok,
        s.jobs_failed,
        dir.display()
    );
    Ok(0)
}

pub fn report(dir: &Path) -> anyhow::Result<u8> {
    let rd = ResultsDir::new(dir);
    let study = finished_study(&rd)?;
    let s = write_summaries(&study, &rd, &[&rd.jobs()])?;
    crate::report::write_report(&study, &s, &rd, &[&rd.jobs()])?;
    eprintln!("wrote {}/report.html and report.md", dir.display());
    Ok(0)
}

/// The paper's studies, embedded: (file stem, JSON, part of the reference set).
pub const PAPER_STUDIES: &[(&str, &str, bool)] = &[
    (
        "fig06_09_10",
        include_str!("../../../../studies/paper/fig06_09_10.json"),
        true,
    ),
    (
        "fig12",
        include_str!("../../../../studies/paper/fig12.json"),
        true,
    ),
    (
        "fig04",
        include_str!("../../../../studies/paper/fig04.json"),
        false,
    ),
    (
        "fig07_08",
        include_str!("../../../../studies/paper/fig07_08.json"),
        false,
    ),
    (
        "fig13_14",
        include_str!("../../../../studies/paper/fig13_14.json"),
        false,
    ),
    (
        "fig15",
        include_str!("../../../../studies/paper/fig15.json"),
        false,
    ),
    (
        "fig16",
        include_str!("../../../../studies/paper/fig16.json"),
        false,
    ),
    (
        "calibration_mass",
        include_str!("../../../../studies/paper/calibration_mass.json"),
        false,
    ),
    (
        "spectrum_sensitivity",
        include_str!("../../../../studies/paper/spectrum_sensitivity.json"),
        false,
    ),
];

pub fn paper(
    out: &Path,
    all: bool,
    fresh: bool,
    threads: Option<usize>,
    quiet: bool,
) -> anyhow::Result<u8> {
    let mut worst = 0;
    for (stem, text, reference) in PAPER_STUDIES {
        if !all && !reference {
            continue;
        }
        let file = PathBuf::from(format!("studies/paper/{stem}.json (embedded)"));
        let spec = crate::io::input::parse_json(&file, text)?;
        let study = Study::from_spec(&file, spec)?;
        let dir = out.join(stem);
        if fresh {
            ResultsDir::new(&dir).clean()?;
        }
        if !quiet {
            eprintln!("== {} -> {}", study.spec.name, dir.display());
        }
        let code = run_loaded(
            &study,
            &dir,
            threads,
            quiet,
            crate::run::runner::DEFAULT_BATCH,
        )?;
        worst = worst.max(code);
    }
    Ok(worst)
}

pub fn run_shard(
    file: &Path,
    out: &Path,
    threads: Option<usize>,
    quiet: bool,
    shard: crate::study::ShardSpec,
    batch: usize,
) -> anyhow::Result<u8> {
    let study = Study::load(file)?;
    let t0 = std::time::Instant::now();
    let dir = ResultsDir::new(out);
    let rep = crate::run::cluster::run_shard(
        &study,
        &dir,
        shard,
        worker_threads(threads, quiet),
        quiet,
        batch,
    )?;
    eprintln!(
        "{} shard {}/{}: {} jobs ({} run now, {} already done), {} failed, {:.1} s -> {}",
        study.spec.name,
        shard.index,
        shard.count,
        rep.owned,
        rep.ran,
        rep.already_done,
        rep.failed_total,
        t0.elapsed().as_secs_f64(),
        dir.shard(shard.index).display()
    );
    if rep.interrupted {
        return Ok(130);
    }
    Ok(if rep.failed_total > 0 { 1 } else { 0 })
}

pub fn merge(dir: &Path) -> anyhow::Result<u8> {
    let rd = ResultsDir::new(dir);
    let study = rd.study()?;
    let c = crate::run::cluster::merge(&study, &rd)?;
    if !c.missing.is_empty() {
        let ids: Vec<usize> = c.missing.iter().map(|m| m.0).collect();
        eprintln!(
            "{}: {} of {} jobs present; {} shard(s) incomplete:",
            dir.display(),
            c.present,
            c.jobs,
            c.missing.len()
        );
        for (s, n) in &c.missing {
            eprintln!(
                "  shard {s}: {n} job(s) missing ({})",
                rd.shard(*s).display()
            );
        }
        eprintln!(
            "re-run them with:\n  sbatch --array={} {}\nor locally: tbi run STUDY --out {} --shard I/{}",
            crate::run::cluster::array_line(&ids),
            rd.slurm_array().display(),
            dir.display(),
            c.shards
        );
        return Ok(1);
    }
    if c.duplicates > 0 {
        eprintln!(
            "note: {} job(s) were recorded twice (a re-run task); each is kept once",
            c.duplicates
        );
    }
    eprintln!(
        "{}: merged {} shards, {} jobs ({} failed); wrote jobs.jsonl, summary.csv, summary.json, report.html, report.md",
        dir.display(),
        c.shards,
        c.jobs,
        c.failed
    );
    Ok(if c.failed > 0 { 1 } else { 0 })
}

pub fn slurm(file: &Path, out: &Path, o: crate::run::cluster::SlurmOptions) -> anyhow::Result<u8> {
    if o.shards == 0 || o.shards > 100_000 {
        return Err(InputError(format!("--shards must be in 1..=100000, got {}", o.shards)).into());
    }
    if o.cpus_per_task == 0 {
        return Err(InputError("--cpus-per-task must be >= 1".into()).into());
    }
    let study = Study::load(file)?;
    let shards = study.shards(o.shards);
    let costs = study.shard_costs(&shards);
    let (lo, hi) = costs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), c| (a.min(*c), b.max(*c)));
    let rd = ResultsDir::new(out);
    let ids = crate::run::cluster::slurm(&study, &rd, &o)?;
    let mut so = std::io::stdout().lock();
    writeln!(
        so,
        "{} jobs in {} shards ({} to {} jobs each; estimated cost spread {:.1} %)",
        study.jobs.len(),
        o.shards,
        shards.iter().map(|s| s.len()).min().unwrap_or(0),
        shards.iter().map(|s| s.len()).max().unwrap_or(0),
        if hi > 0.0 {
            100.0 * (hi - lo) / hi
        } else {
            0.0
        }
    )?;
    for p in [rd.slurm_array(), rd.slurm_merge()] {
        writeln!(so, "---- {} ----", p.display())?;
        write!(so, "{}", std::fs::read_to_string(&p)?)?;
    }
    match ids {
        Some((a, m)) => {
            writeln!(so, "submitted array job {a} and merge job {m}")?;
            writeln!(so, "follow:   squeue -j {a},{m}")?;
            writeln!(so, "logs:     {}", rd.slurm_logs().display())?;
            writeln!(
                so,
                "results:  {} once job {m} has run",
                rd.report_html().display()
            )?;
        }
        None => {
            writeln!(
                so,
                "submit with:  sbatch {}, then",
                rd.slurm_array().display()
            )?;
            writeln!(
                so,
                "              sbatch --dependency=afterok:<ARRAY_ID> --kill-on-invalid-dep=yes {}",
                rd.slurm_merge().display()
            )?;
            writeln!(so, "(or run again with --submit)")?;
        }
    }
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `tbi paper --all` regenerates every study of `studies/paper/`, with the file's text.
    #[test]
    fn every_paper_study_file_is_embedded() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../studies/paper");
        let mut files: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .collect();
        files.sort();
        let mut embedded: Vec<String> = PAPER_STUDIES.iter().map(|s| s.0.to_string()).collect();
        embedded.sort();
        assert_eq!(files, embedded);
        for (stem, text, _) in PAPER_STUDIES {
            let on_disk = std::fs::read_to_string(dir.join(format!("{stem}.json"))).unwrap();
            assert_eq!(&on_disk, text, "{stem}");
        }
    }
}
