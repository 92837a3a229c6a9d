//! Observing the jobs of a batch: each job's state combined from its passages (base + √A ×
//! unit), its comfort meters and its peaks, four jobs to a vector
//! ([`crate::observe::response::peaks`]).

use crate::error::SolveError;
use crate::model::Model;
use crate::numeric::simd::Lanes;
use crate::observe::response::Strided;

use super::step::*;
use super::*;

/// The jobs of a batch and what observing them needs.
pub(super) struct Observer<'a> {
    pub(super) obs: &'a mut [ObsGroup],
    pub(super) jobs: &'a mut [Job],
    pub(super) s: &'a mut Scratch,
    /// Each car's comfort window and bounce DOF.
    pub(super) cars: &'a [((f64, f64), usize)],
    /// The state entries the recorders read.
    pub(super) need: &'a [usize],
}

impl Observer<'_> {
    pub(super) fn any_alive(&self) -> bool {
        self.obs.iter().any(|g| g.alive.iter().any(|&a| a))
    }

    /// Feed every living job its state: a failed passage fails the jobs made of it; each
    /// job's state is its source combined (the base passage, or base + scale × unit, the same
    /// operations in vectors and lane by lane); then the modal projections and, at the nominal
    /// steps, the comfort meters of the cars four jobs at a time, then each job's peaks.
    #[inline(always)]
    pub(super) fn observe<L: Lanes>(
        &mut self,
        l: L,
        model: &Model,
        groups: &mut [Group],
        lanes: &[Lane],
        t: f64,
        nominal: bool,
    ) {
        let n = model.modes();
        // the modal projections of every passage (linear in the state: a job's are its
        // source's combined like its state)
        let Some(rec) = self.jobs.iter().find_map(|j| j.rec.as_ref()) else {
            return;
        };
        for g in groups.iter_mut() {
            rec.project_lanes(l, &g.u[..n], &g.a[..n], &mut g.proj);
        }
        let groups: &[Group] = groups;
        let base = lanes.len() - 1;
        let (gb, lb) = (base / LANES, base % LANES);
        let at = |lane: usize| (&groups[lane / LANES], lane % LANES);
        for g in self.obs.iter_mut() {
            for i in 0..LANES {
                let Some(j) = g.jobs[i].filter(|_| g.alive[i]) else {
                    continue;
                };
                let failed = match self.jobs[j].src {
                    Source::Base => lanes[base].error.as_ref(),
                    Source::Unit { lane, .. } => {
                        lanes[lane].error.as_ref().or(lanes[base].error.as_ref())
                    }
                };
                if let Some(e) = failed {
                    kill_job(g, self.jobs, i, e.clone());
                }
            }
            if !g.alive.iter().any(|&a| a) {
                continue;
            }
            let bg = &groups[gb];
            let srcs: [Option<Source>; LANES] = g.jobs.map(|j| j.map(|j| self.jobs[j].src));
            let sv = l.load(&g.scale);
            // base + scale × unit of one entry, lane by lane or in vectors
            macro_rules! combine {
                ($field:ident, $out:expr, $idx:expr) => {{
                    let b = bg.$field[$idx][lb];
                    match g.combine {
                        Combine::Aligned(k) => {
                            let x = l.load(&groups[k].$field[$idx]);
                            l.store(l.add(l.splat(b), l.mul(sv, x)), &mut $out[$idx]);
                        }
                        Combine::Gather(at) => {
                            // (no closures here: they would not inherit the target features)
                            let x = l.vector([
                                groups[at[0].0].$field[$idx][at[0].1],
                                groups[at[1].0].$field[$idx][at[1].1],
                                groups[at[2].0].$field[$idx][at[2].1],
                                groups[at[3].0].$field[$idx][at[3].1],
                            ]);
                            l.store(l.add(l.splat(b), l.mul(sv, x)), &mut $out[$idx]);
                        }
                        Combine::Mixed => {
                            for (i, src) in srcs.iter().enumerate() {
                                $out[$idx][i] = match src {
                                    Some(Source::Unit { lane, scale }) => {
                                        let (ug, ul) = at(*lane);
                                        b + scale * ug.$field[$idx][ul]
                                    }
                                    _ => b,
                                };
                            }
                        }
                    }
                }};
            }
            if let Combine::Aligned(k) = g.combine {
                // whole vectors over runs of entries: the projections, the contacts, each body
                // DOF
                let ug = &groups[k];
                combine_run(l, &mut g.proj, &bg.proj, lb, &ug.proj, sv);
                combine_run(l, &mut g.contact, &bg.contact, lb, &ug.contact, sv);
                for &d in self.need {
                    let r = d..d + 1;
                    combine_run(
                        l,
                        &mut g.u[r.clone()],
                        &bg.u[r.clone()],
                        lb,
                        &ug.u[r.clone()],
                        sv,
                    );
                    combine_run(l, &mut g.a[r.clone()], &bg.a[r.clone()], lb, &ug.a[r], sv);
                }
            } else {
                for k in 0..g.proj.len() {
                    combine!(proj, g.proj, k);
                }
                for &d in self.need {
                    combine!(u, g.u, d);
                    combine!(a, g.a, d);
                }
                for k in 0..g.contact.len() {
                    combine!(contact, g.contact, k);
                }
            }
            if nominal {
                for (m, &((t_in, t_out), bounce)) in g.meters.iter_mut().zip(self.cars) {
                    if t > t_out + 1e-12 {
                        continue; // the car's window is over: its meters are final
                    }
                    let inside = t >= t_in - 1e-12;
                    for m in m.iter_mut() {
                        m.push(l, &g.a[bounce], inside);
                    }
                }
            }
            let first = (0..LANES).find(|&i| g.alive[i]).expect("a living lane");
            let j0 = g.jobs[first].expect("a living lane has a job");
            let rec = self.jobs[j0]
                .rec
                .as_ref()
                .expect("a living job has its recorder");
            if let Some(peaks) = g.peaks.as_mut() {
                let t_rep = t - model.t_shift_s;
                let (u, a, c, p) = (&g.u, &g.a, &g.contact, &g.proj);
                let failed = peaks.observe(l, rec, t, t_rep, u, a, c, p, g.alive);
                for (i, e) in failed.into_iter().enumerate() {
                    if let Some(e) = e {
                        kill_job(g, self.jobs, i, e);
                    }
                }
                continue;
            }
            for i in 0..LANES {
                let Some(j) = g.jobs[i].filter(|_| g.alive[i]) else {
                    continue;
                };
                for (x, v) in self.s.contact.iter_mut().zip(&g.contact) {
                    *x = v[i];
                }
                for (x, v) in self.s.proj.iter_mut().zip(&g.proj) {
                    *x = v[i];
                }
                let rec = self.jobs[j]
                    .rec
                    .as_mut()
                    .expect("a living job has its recorder");
                let out = rec.observe_projected(
                    model,
                    t,
                    Strided::lane(&g.u, i),
                    Strided::lane(&g.a, i),
                    &self.s.contact,
                    nominal,
                    &self.s.proj,
                );
                if let Err(e) = out {
                    kill_job(g, self.jobs, i, e);
                }
            }
        }
    }
}

/// out_i ← base_i\[lb\] + s·unit_i over a run of entries, whole vectors (the lane-by-lane
/// `b + scale * x` of [`Combine::Mixed`] in every lane).
#[inline(always)]
pub(super) fn combine_run<L: Lanes>(
    l: L,
    out: &mut [Lv],
    base: &[Lv],
    lb: usize,
    unit: &[Lv],
    sv: L::V,
) {
    for ((o, b), x) in out.iter_mut().zip(base).zip(unit) {
        l.store(l.add(l.splat(b[lb]), l.mul(sv, l.load(x))), o);
    }
}

/// Take job lane `i` of observed group `g` out of the batch with error `e`.
pub(super) fn kill_job(g: &mut ObsGroup, jobs: &mut [Job], i: usize, e: SolveError) {
    g.alive[i] = false;
    if let Some(j) = g.jobs[i] {
        jobs[j].error.get_or_insert(e);
        jobs[j].rec = None;
    }
}
