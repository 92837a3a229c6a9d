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
        study.point_count(),
        random
    )?;
    writeln!(o, "jobs         {}", study.job_count())?;
    // adaptive samples: the first rounds are the least a study runs, max per point the most
    let (least, most) = cost_range(&study);
    if let crate::study::Samples::Adaptive(_) = &study.spec.samples {
        let most_jobs: u64 = (0..study.point_count())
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
            study.job_count(),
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
    let least: f64 = (0..study.point_count())
        .map(|p| study.point_cost[p] * study.point_job_count(p) as f64)
        .sum();
    let most: f64 = (0..study.point_count())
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
/// one that integrates anything, a median one and, with kept histories, the cheapest kept one
/// with its history written), giving seconds per unit of the cost model, and one batch of the
/// cheapest family, giving what batching saves; the batches, as the runner cuts them, are then
/// scheduled longest first on the threads as `tbi run` does, and the writing of the kept
/// histories (and reading them back for the report's plots) and the summaries and report are
/// added. Works from the grid points (a job's cost is its point's): no job list is made, so a
/// study of 10⁹ jobs is planned as fast as one of ten.
fn estimate_wall_time(study: &Study, threads: usize) -> Option<Estimate> {
    let np = study.point_count();
    let cost = |p: usize| study.point_cost[p];
    let t0 = std::time::Instant::now();
    // the two solvers' cost models are apart (the exact modal passages and the coupled
    // Newmark ones): each calibrated on its own jobs
    let mut picks = Vec::new();
    let mut rate = [(0.0, 0.0); 2];
    let mut calibrated = [false; 2];
    for exact in [false, true] {
        let mut by_cost: Vec<usize> = (0..np)
            .filter(|&p| {
                study.point_exact[p] == exact
                    && study.point_steps[p] > 0
                    && study.point_job_count(p) > 0
            })
            .collect();
        if by_cost.is_empty() {
            continue;
        }
        calibrated[usize::from(exact)] = true;
        by_cost.sort_by(|&a, &b| cost(a).total_cmp(&cost(b)).then(a.cmp(&b)));
        // the median job in cost order: the point where half the jobs are reached
        let half = by_cost
            .iter()
            .map(|&p| study.point_job_count(p))
            .sum::<u64>()
            .div_ceil(2);
        let mut seen = 0;
        let median = by_cost
            .iter()
            .copied()
            .find(|&p| {
                seen += study.point_job_count(p);
                seen >= half
            })
            .unwrap_or(by_cost[0]);
        let mut these = vec![by_cost[0]];
        if median != by_cost[0] && cost(median) * 2e-7 < 2.0 {
            these.push(median); // (skip a median job that would take long on its own)
        }
        rate[usize::from(exact)] = calibrate(study, &these);
        picks.extend(these);
    }
    if !calibrated.iter().any(|&c| c) {
        return None;
    }
    // the Newmark jobs' rate for the summary line when they were calibrated, else the exact ones'
    let seconds_per_cost = if calibrated[0] { rate[0].1 } else { rate[1].1 };
    let single = |p: usize| {
        let (fixed_s, per_cost) = rate[usize::from(study.point_exact[p])];
        fixed_s + cost(p) * per_cost
    };
    // kept histories: the time to format one value, measured on the cheapest kept job;
    // per point, the seconds its kept histories take
    let kept: Vec<(usize, u64, Option<u64>)> = if study.spec.keep_history.is_empty() {
        Vec::new()
    } else {
        (0..np)
            .map(|p| {
                let (n, first) = study.point_kept(p);
                (p, n, first)
            })
            .filter(|k| k.1 > 0)
            .collect()
    };
    let mut history_s = 0.0;
    let mut point_history_s = vec![0.0; if kept.is_empty() { 0 } else { np }];
    if let Some(&(p, _, Some(s))) = kept.iter().min_by(|a, b| cost(a.0).total_cmp(&cost(b.0))) {
        let mut job = study.make_job(p, s);
        job.keep_history = true;
        let (_, hist, _) = crate::run::runner::execute(study, &job);
        if let Some(h) = hist {
            let t = std::time::Instant::now();
            let mut buf = Vec::new();
            let _ = write_history_csv(&mut buf, &h);
            let per_value = t.elapsed().as_secs_f64() / h.data.len().max(1) as f64;
            let cols = h.columns.len() as f64;
            for &(q, n, _) in &kept {
                // rows ≈ nominal steps; written once, read back (faster) for the plots
                let s = 1.5 * per_value * cols * (study.point_steps[q] as f64 + 2.0) * n as f64;
                point_history_s[q] = s;
                history_s += s;
            }
        }
    }
    // one batch of the cheapest family (its first jobs, as the runner would batch them) run to
    // measure what batching saves against the single-job model: what a job saves depends on
    // how many of its companions share its unit passage, so a whole batch, within about 3 s of
    // its single-job estimate (at least 2 jobs, and none when two would take more than 3 s:
    // the factor then stays 1, an upper bound)
    let (groups, order) = batch_groups(study);
    let mut batch_factor = 1.0;
    let mut batch_jobs = 0;
    if let Some(g) = groups
        .iter()
        .filter(|g| g.size > 1 && study.point_steps[g.point] > 0)
        .min_by(|a, b| cost(a.point).total_cmp(&cost(b.point)))
    {
        let n = (g.size as usize).min(crate::run::runner::DEFAULT_BATCH);
        let fit = ((3.0 / single(g.point).max(1e-12)) as usize).max(2).min(n);
        let jobs: Vec<crate::study::Job> = g.first_jobs(study, &order, fit);
        let predicted = jobs.len() as f64 * single(g.point);
        if predicted <= 3.0 && jobs.len() > 1 {
            let refs: Vec<&crate::study::Job> = jobs.iter().collect();
            let t = std::time::Instant::now();
            let _ = crate::run::runner::execute_batch(study, &refs);
            let measured = t.elapsed().as_secs_f64();
            if predicted > 0.0 {
                batch_factor = (measured / predicted).clamp(0.05, 1.5);
            }
            batch_jobs = jobs.len();
        }
    }
    let calibration_s = t0.elapsed().as_secs_f64();
    // the batches (size, seconds a job, how many such batches), cut as the runner cuts them
    let max = crate::run::runner::DEFAULT_BATCH as u64;
    let mut batches: Vec<(u64, f64, u64)> = Vec::new();
    for g in &groups {
        let per_job = single(g.point) + g.history_s(study, &order, &point_history_s);
        if g.size / max > 0 {
            batches.push((max, per_job, g.repeats * (g.size / max)));
        }
        if g.size % max > 0 {
            batches.push((g.size % max, per_job, g.repeats));
        }
    }
    let time = |&(size, per_job, _): &(u64, f64, u64)| {
        size as f64 * per_job * if size > 1 { batch_factor } else { 1.0 }
    };
    let count: u64 = batches.iter().map(|b| b.2).sum();
    let workers = threads.max(1) as u64;
    // fewer batches than threads: the runner halves the largest until every thread has one
    if count < workers {
        let mut each: Vec<(u64, f64, u64)> = batches
            .iter()
            .flat_map(|b| std::iter::repeat_n((b.0, b.1, 1), b.2 as usize))
            .collect();
        while (each.len() as u64) < workers {
            let Some(i) = (0..each.len())
                .filter(|&i| each[i].0 > 1)
                .max_by(|&a, &b| each[a].0.cmp(&each[b].0).then(b.cmp(&a)))
            else {
                break;
            };
            let (size, per_job, _) = each.remove(i);
            let lo = size.div_ceil(2);
            each.insert(i, (size - lo, per_job, 1));
            each.insert(i, (lo, per_job, 1));
        }
        batches = each;
    }
    let longest = batches.iter().map(time).fold(0.0, f64::max);
    let total: f64 = batches.iter().map(|b| time(b) * b.2 as f64).sum();
    // longest first on `threads` workers, batch by batch, as the runner schedules; with many
    // batches the schedule's end is within one batch of an even share (greedy LPT), which is
    // taken instead of placing each batch
    let makespan = if count <= 100_000 {
        let mut times: Vec<f64> = batches
            .iter()
            .flat_map(|b| std::iter::repeat_n(time(b), b.2 as usize))
            .collect();
        times.sort_by(|a, b| b.total_cmp(a));
        let mut load = vec![0.0f64; workers as usize];
        for t in &times {
            let w = (0..load.len())
                .min_by(|&a, &b| load[a].total_cmp(&load[b]))
                .unwrap_or(0);
            load[w] += t;
        }
        load.iter().copied().fold(0.0, f64::max)
    } else {
        (total / workers as f64).max(longest)
    };
    // summaries and report: measured ≈ 0.015 s plus 0.3 ms per grid point
    let report_s = 0.015 + 3e-4 * np as f64;
    Some(Estimate {
        seconds_per_cost,
        batch_factor,
        calibration_jobs: picks.len() + usize::from(!kept.is_empty()) + batch_jobs,
        calibration_s,
        history_s,
        longest_batch_s: longest,
        wall_s: makespan + report_s,
    })
}

/// Seconds per unit of cost of the jobs at the grid points `picks` (each the best of up to three
/// runs, the first paying for cold caches, within about a second): t = a + b·cost from two jobs
/// of clearly different cost (a the set-up: the model, the rail profile, the static reference),
/// else proportional. Returns (a, b).
fn calibrate(study: &Study, picks: &[usize]) -> (f64, f64) {
    let cost = |p: usize| study.point_cost[p];
    let runs: Vec<(f64, f64)> = picks
        .iter()
        .map(|&p| {
            let j = study.make_job(p, 0);
            let mut best = crate::run::runner::execute(study, &j).2;
            for _ in 0..2 {
                if best > 0.3 {
                    break;
                }
                best = best.min(crate::run::runner::execute(study, &j).2);
            }
            (cost(p), best)
        })
        .collect();
    // a negative set-up clipped to 0 would keep the line's steeper slope and price the costly
    // jobs high (1.6 × the measured wall time of an EN 1991 study with interaction trains):
    // proportional then
    let proportional =
        runs.iter().map(|r| r.1).sum::<f64>() / runs.iter().map(|r| r.0).sum::<f64>().max(1.0);
    match runs.as_slice() {
        [(c1, t1), (c2, t2)] if *c2 > 1.5 * c1 => {
            let b = ((t2 - t1) / (c2 - c1)).max(0.0);
            let a = t1 - b * c1;
            if a >= 0.0 {
                (a, b)
            } else {
                (0.0, proportional)
            }
        }
        _ => (0.0, proportional),
    }
}

/// Jobs that the runner batches together ([`Study::batches`]: one family; with random
/// parameters, one family and sample), counted rather than listed: `repeats` groups of `size`
/// jobs of the family whose grid points are `order[points.0..points.1]` (a family's points
/// share their cost, so the first stands for all).
struct Group {
    point: usize,
    points: (usize, usize),
    size: u64,
    repeats: u64,
    /// With random parameters, the first sample of the groups.
    first_sample: Option<u64>,
}

impl Group {
    /// The first `n` jobs of the first of these groups, in the runner's order.
    fn first_jobs(&self, study: &Study, order: &[usize], n: usize) -> Vec<crate::study::Job> {
        let points = &order[self.points.0..self.points.1];
        let first = self.first_sample.unwrap_or(0);
        let last = match self.first_sample {
            Some(s) => s + 1,
            None => points
                .iter()
                .map(|&p| study.point_job_count(p))
                .max()
                .unwrap_or(0),
        };
        // sample by sample over the family's points, as the runner orders a family
        (first..last)
            .flat_map(|s| {
                points
                    .iter()
                    .filter(move |&&p| study.point_job_count(p) > s)
                    .map(move |&p| (p, s))
            })
            .take(n)
            .map(|(p, s)| study.make_job(p, s))
            .collect()
    }

    /// The kept histories' seconds a job of these groups takes on average.
    fn history_s(&self, study: &Study, order: &[usize], point_history_s: &[f64]) -> f64 {
        if point_history_s.is_empty() {
            return 0.0;
        }
        let points = &order[self.points.0..self.points.1];
        let jobs: u64 = points.iter().map(|&p| study.point_job_count(p)).sum();
        let s: f64 = points.iter().map(|&p| point_history_s[p]).sum();
        s / jobs.max(1) as f64
    }
}

/// The groups of jobs the runner batches together, family by family, and the grid points in
/// family order that they refer to.
fn batch_groups(study: &Study) -> (Vec<Group>, Vec<usize>) {
    let per_sample = !study.spec.random_parameters.is_empty();
    let mut order: Vec<usize> = (0..study.point_count()).collect();
    order.sort_by_key(|&p| (study.point_family[p], p));
    let mut out = Vec::new();
    let mut lo = 0;
    while lo < order.len() {
        let family = study.point_family[order[lo]];
        let hi = lo + order[lo..].partition_point(|&p| study.point_family[p] == family);
        let points = &order[lo..hi];
        if !per_sample {
            out.push(Group {
                point: points[0],
                points: (lo, hi),
                size: points.iter().map(|&p| study.point_job_count(p)).sum(),
                repeats: 1,
                first_sample: None,
            });
        } else {
            // sample s is run by the family's points with more than s jobs: groups of equal
            // size between two consecutive job counts
            let mut counts: Vec<u64> = points.iter().map(|&p| study.point_job_count(p)).collect();
            counts.sort_unstable();
            let mut prev = 0;
            for (i, &c) in counts.iter().enumerate() {
                if c > prev {
                    out.push(Group {
                        point: points[0],
                        points: (lo, hi),
                        size: (counts.len() - i) as u64,
                        repeats: c - prev,
                        first_sample: Some(prev),
                    });
                }
                prev = c;
            }
        }
        lo = hi;
    }
    (out, order)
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
