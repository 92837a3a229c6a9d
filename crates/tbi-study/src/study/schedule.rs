//! Scheduling: the cost of a job, batches of one family, and shards balanced by cost.

use std::collections::BTreeMap;

use tbi_solver::Params;

use super::*;

/// The version of the rule that assigns jobs to shards ([`Study::shards`] with the batches of
/// [`Study::batches`]), recorded in `shards/meta.json`. Bump it whenever a change of either
/// moves a job to another shard: a folder half run on each rule is then refused by name.
/// Version 2: exact modal passages priced by their own cost model, vehicles by their DOFs.
pub const SHARD_RULE_VERSION: u32 = 2;

/// Estimated relative cost of one job: its nominal steps (the passage over the whole bridge)
/// times the per-step work, which grows with the vehicle units and with the modes times the
/// wheels on the bridge at a time (measured with tbi-bench: a 20-mode span under 5 cars ≈ 60
/// units of work, about 240 instructions a unit). A passage of moving forces on the exact modal
/// solver samples every step too, at a cost of its own ([`exact_modal_cost`]).
pub fn job_cost(params: &Params, steps: usize) -> f64 {
    if params.solver.integrator == tbi_solver::params::Integrator::ExactModal {
        return exact_modal_cost(params, steps);
    }
    // the vehicle's work grows with its degrees of freedom: 8 units per 10-DOF car (its six
    // body and bogie DOFs), an articulated set of n bodies 8 (4n + 2)/6, a unit of axle loads
    // (one padding DOF, no mass) 8/6; another model 8
    use tbi_solver::params::{UnitModel, VehicleParams};
    let units = match &params.vehicle {
        VehicleParams::Train(t) => {
            let dofs: usize = t
                .units
                .iter()
                .map(|u| match &u.model {
                    UnitModel::Car10(_) => 6,
                    UnitModel::Articulated(a) => 4 * a.bodies + 2,
                    UnitModel::Axles(_) => 1,
                })
                .sum();
            (dofs as f64 / 6.0).max(1.0)
        }
        _ => 1.0,
    };
    let (axles, _) = params.vehicle.static_axles();
    let length = params.vehicle.length_m().max(1.0);
    let on_bridge = axles.len() as f64 * (params.bridge.length_m() / length).min(1.0);
    let per_step = 20.0 + params.bridge.modes() as f64 * (1.0 + on_bridge) / 8.0 + 8.0 * units;
    1.0 + steps as f64 * per_step
}

/// The cost of an exact modal passage in the units of [`job_cost`], from instruction counts
/// (callgrind, HSLM-A1 at 35 and 70 m/s; the whole process less its start): a sample of sine
/// modes costs about 520 + 99 n instructions (n modes), one of a continuous deck's modes in
/// cubic Hermite sub-steps about 1 600 n, and its load table about 6.5e6 n once. Not modelled:
/// the extra samples the exact solver takes where Δt samples its fastest mode under five times
/// a period (modes far above the EN 1990 band: 20 modes of a 5 Hz span take ten a Δt of 1 ms),
/// where the estimate is low by that factor.
pub fn exact_modal_cost(params: &Params, steps: usize) -> f64 {
    let n = params.bridge.modes() as f64;
    let sines = params.bridge.spans.len() == 1
        || params.bridge.continuity != tbi_solver::beam::span::Continuity::Continuous;
    if sines {
        1.0 + steps as f64 * (2.2 + 0.42 * n)
    } else {
        1.0 + steps as f64 * 6.8 * n + 27_000.0 * n
    }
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
            let np = self.point_count();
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
            for i in 0..self.job_count() {
                out[owner[self.job_point(i)]].push(i);
            }
            return out;
        }
        let all: Vec<usize> = (0..self.job_count()).collect();
        let batches = self.batches(&all, DEFAULT_BATCH, n);
        // by decreasing cost, ties by the key of the first job
        let mut batches: Vec<(f64, String, Vec<usize>)> = batches
            .into_iter()
            .map(|b| (self.batch_cost(&b), self.job(b[0]).key, b))
            .collect();
        batches.sort_by(|a, b| b.0.total_cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
        let cost = |b: &Vec<usize>| self.batch_cost(b);
        let mut load = vec![0.0f64; n];
        let mut out = vec![Vec::new(); n];
        for (_, _, b) in batches {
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
            .map(|&j| self.point_cost[self.job_point(j)])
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
            let (point, sample) = self.job_position(j);
            let sample = if per_sample { sample } else { 0 };
            families
                .entry((self.point_family[point], sample))
                .or_default()
                .push(j);
        }
        let mut out: Vec<Vec<usize>> = Vec::new();
        for (_, mut f) in families {
            // sample by sample: the jobs of one sample at several classes (the same phases)
            // share one integration of their unit profile in a batch
            f.sort_by_key(|&j| (self.job_position(j).1, j));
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
            .map(|s| s.iter().map(|&j| self.point_cost[self.job_point(j)]).sum())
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
