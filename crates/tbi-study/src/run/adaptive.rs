//! Adaptive samples: a grid point runs rounds of samples until its confidence targets hold.
//!
//! A point with `"samples": {"min", "max", "batch", "until"}` starts with samples 0 … min − 1.
//! Once every sample of its rounds so far has a record, the targets are checked on the
//! successful samples 0 … n − 1 in sample order ([`crate::analysis::stats::target_check`]: the
//! Student-t 95 % half-width of the mean, absolute or relative to |mean|); when one fails and
//! n < max, the next round (samples n … n + batch − 1, at most max) is added. The decision
//! uses only complete rounds and the records' values, never the order or the time in which
//! they finished, so any thread count, shard layout, interruption or resume reaches the same
//! samples. [`settle`] replays these decisions from the records there are: the runner calls
//! it between rounds, the summary, report and merge before they read the records.

use std::collections::HashMap;
use std::path::Path;

use tbi_solver::metrics::METRICS;

use crate::analysis::stats::target_check;
use crate::files::records::{self, Status};
use crate::files::results::ResultsDir;
use crate::study::{Samples, Study};

/// Add the rounds the records call for (see the module text); whether any job was added.
/// The jobs stay in (point, sample) order.
pub fn settle(study: &mut Study, files: &[&Path]) -> anyhow::Result<bool> {
    let Samples::Adaptive(a) = study.spec.samples.clone() else {
        return Ok(false);
    };
    let getters: Vec<_> = a
        .until
        .iter()
        .map(|t| {
            METRICS
                .iter()
                .find(|m| m.name == t.metric)
                .expect("targets name metrics (checked on load)")
                .get
        })
        .collect();
    // the target metrics of every record (None: the job failed)
    let mut values: HashMap<String, Option<Vec<f64>>> = HashMap::new();
    for f in files {
        records::for_each(f, |r| {
            let v = match (r.status, &r.summary) {
                (Status::Ok, Some(s)) => Some(getters.iter().map(|g| g(s)).collect()),
                _ => None,
            };
            values.entry(r.key).or_insert(v);
        })?;
    }
    let mut grown: Vec<(usize, u64)> = Vec::new();
    for p in 0..study.point_count() {
        if !study.point_sampled(p) {
            continue;
        }
        let mut keys: Vec<String> = (0..study.point_job_count(p))
            .map(|s| study.make_job(p, s).key)
            .collect();
        loop {
            let n = keys.len() as u64;
            let Some(got) = keys
                .iter()
                .map(|k| values.get(k))
                .collect::<Option<Vec<_>>>()
            else {
                break; // a round is still running
            };
            let ok: Vec<&Vec<f64>> = got.iter().filter_map(|v| v.as_ref()).collect();
            let met = a.until.iter().enumerate().all(|(i, t)| {
                let xs: Vec<f64> = ok.iter().map(|v| v[i]).filter(|x| x.is_finite()).collect();
                target_check(t, &xs).2
            });
            if met || n >= a.max {
                break;
            }
            for s in n..(n + a.batch).min(a.max) {
                keys.push(study.make_job(p, s).key);
            }
        }
        if keys.len() as u64 > study.point_job_count(p) {
            grown.push((p, keys.len() as u64));
        }
    }
    // the jobs renumbered once for all the points that grew
    study.set_point_jobs(&grown);
    Ok(!grown.is_empty())
}

/// The study of a results folder with the adaptive rounds its `jobs.jsonl` calls for.
pub fn study_of(dir: &ResultsDir) -> anyhow::Result<Study> {
    let mut study = dir.study()?;
    settle(&mut study, &[&dir.jobs()])?;
    Ok(study)
}
