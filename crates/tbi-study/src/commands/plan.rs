//! `tbi plan`: a study's axes, grid points, jobs and steps, and the wall-time estimate from a
//! short calibration run.

use std::io::Write;
use std::path::Path;

use crate::io::output::write_history_csv;
use crate::run::runner::worker_threads;
use crate::study::Study;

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
        // the whole batch, as the runner would run it (what a job saves depends on how many
        // of its companions share its unit passage: a part of a batch saves less), within
        // about 3 s of its single-job estimate (at least 2 jobs, and none when two would take
        // more than 3 s: the factor then stays 1, an upper bound)
        let mut jobs: Vec<&crate::study::Job> = Vec::new();
        let mut predicted = 0.0;
        for &i in b.iter() {
            let t = single(&study.jobs[i]);
            if jobs.len() >= 2 && predicted + t > 3.0 {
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
