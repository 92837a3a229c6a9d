//! The batched step loop: the Newmark step of every lane in lock-step (the stages of
//! [`crate::solve::newmark`] and [`crate::solve::structured`], lane by lane).

use crate::error::SolveError;
use crate::model::kinematics::Kinematics;
use crate::model::track::{eval_lanes, Side};
use crate::model::Model;
use crate::numeric::simd::{ldot, Lanes};
use crate::numeric::small_lu::solve_small;
use crate::observe::comfort::MeterLanes;
use crate::observe::response::PeaksLanes;
use crate::solve::newmark::{Kernel, Schedule, Step};
use crate::solve::structured::{CapPath, StructuredOn};

use super::observe::*;
use super::*;

/// The shared state of a batch: the structured kernel's job-independent stages and the
/// kinematics.
pub(super) struct Shared<L: Lanes> {
    pub(super) k: StructuredOn<L>,
    pub(super) kin: Kinematics,
    /// A failure planted for the next solve (group, lane; the batch's tests only).
    pub(super) poison: Option<(usize, usize)>,
}

/// Scratch for one lane's recorder: its contact forces and projections as plain slices.
pub(super) struct Scratch {
    pub(super) contact: Vec<f64>,
    pub(super) proj: Vec<f64>,
}

/// The time loop of `crate::solve::newmark::integrate_with`, every passage of `lanes` in lock-step,
/// every job of `jobs` observed from them: the plan (the integration groups, the observation
/// groups), the step loop, and the meters' totals handed back to the jobs' recorders. Returns
/// the number of steps; each job's recorder holds its peaks or its error.
#[inline(always)]
pub(super) fn integrate<L: Lanes>(
    model: &Model,
    lanes: &mut [Lane],
    jobs: &mut [Job],
    l: L,
    hooks: Hooks,
) -> usize {
    let mut sh = Shared {
        k: StructuredOn::with_lanes(model, l),
        kin: Kinematics::new(model),
        poison: None,
    };
    sh.k.per_job_capacitance = hooks.per_job_capacitance;
    let mut groups = integration_groups(model, lanes);
    let plan = observation_plan(model, jobs);
    for g in groups.iter_mut() {
        g.proj = vec![[0.0; LANES]; plan.projections];
    }
    let ObservationPlan {
        mut obs,
        cars,
        need,
        projections: np,
    } = plan;
    for job in jobs.iter_mut() {
        if let Some(r) = job.rec.as_mut() {
            r.external_meters = true;
        }
    }
    let mut scratch = Scratch {
        contact: vec![0.0; model.train.wheels.len()],
        proj: vec![0.0; np],
    };
    let mut ob = Observer {
        obs: &mut obs,
        jobs,
        s: &mut scratch,
        cars: &cars,
        need: &need,
    };
    // the step loop: the equilibrium at t = 0, then the one-job schedule's steps, every lane
    // in lock-step; a failing lane leaves the batch, a failure of the shared kernel fails them
    // all (written here, not as a function of its own: passed the plan's state by reference,
    // the loop measured 2.9 M instructions more on a one-job rough passage, +0.8 %)
    let spec = &model.solver;
    let (beta, gamma) = (spec.newmark_beta, spec.newmark_gamma);
    let nd = model.dofs();
    let planted = |step: usize, kind: testing::Planted| {
        hooks
            .fault
            .filter(|f| f.1 == step && f.2 == kind)
            .map(|f| (f.0 / LANES, f.0 % LANES))
    };
    let fail_all = |lanes: &mut [Lane], groups: &mut [Group], e: SolveError| {
        for g in groups.iter_mut() {
            for i in 0..LANES {
                if g.alive[i] {
                    kill(g, lanes, i, e.clone());
                }
            }
        }
    };

    if let Err(e) = equilibrate(l, model, &mut sh, &mut groups, lanes, 0.0, 0) {
        fail_all(lanes, &mut groups, e);
        return 0;
    }
    ob.observe(l, model, &mut groups, lanes, 0.0, true);

    // the one-job loop's schedule: the same steps
    let mut schedule = Schedule::new();
    let mut steps = 0;
    while let Some(step) = schedule.next(model).filter(|_| ob.any_alive()) {
        let Step {
            t_next,
            h,
            is_event,
            is_nominal,
        } = step;
        let singular = SolveError::Singular {
            time_s: t_next - model.t_shift_s,
            step: steps,
        };
        if sh
            .k
            .set_coefficients(model, gamma * h, beta * h * h)
            .is_err()
        {
            fail_all(lanes, &mut groups, singular);
            return steps;
        }
        let c1 = h * h * (0.5 - beta);
        let c2 = h * (1.0 - gamma);
        let (c1v, c2v, hv) = (l.splat(c1), l.splat(c2), l.splat(h));
        for g in groups.iter_mut() {
            for i in 0..nd {
                let (u, ud, a) = (l.load(&g.u[i]), l.load(&g.ud[i]), l.load(&g.a[i]));
                l.store(l.add(l.add(u, l.mul(hv, ud)), l.mul(c1v, a)), &mut g.ut[i]);
                l.store(l.add(ud, l.mul(c2v, a)), &mut g.vt[i]);
            }
        }
        update_kinematics(l, model, &mut sh, &mut groups, lanes, t_next, Side::Left);
        sh.poison = planted(steps + 1, testing::Planted::Singular);
        if let Err(e) = solve_all(l, model, &mut sh, &mut groups, lanes, true, singular) {
            fail_all(lanes, &mut groups, e);
            return steps;
        }
        if let Some((g, i)) = planted(steps + 1, testing::Planted::NonFinite) {
            groups[g].a[0][i] = f64::NAN;
        }
        let (bh2, gh) = (l.splat(beta * h * h), l.splat(gamma * h));
        steps += 1;
        let zero = l.zero();
        for g in groups.iter_mut() {
            // Σ 0·a is zero where every a is finite, NaN where one is not
            let mut probe = l.zero();
            for i in 0..nd {
                let a = l.load(&g.a[i]);
                l.store(l.add(l.load(&g.ut[i]), l.mul(bh2, a)), &mut g.u[i]);
                l.store(l.add(l.load(&g.vt[i]), l.mul(gh, a)), &mut g.ud[i]);
                probe = l.add(probe, l.mul(zero, a));
            }
            let mut finite = [0.0; LANES];
            l.store(probe, &mut finite);
            for (i, ok) in finite.map(|p| p == 0.0).into_iter().enumerate() {
                if g.alive[i] && !ok {
                    let e = SolveError::NonFinite {
                        time_s: t_next - model.t_shift_s,
                        step: steps,
                    };
                    kill(g, lanes, i, e);
                }
            }
        }
        ob.observe(l, model, &mut groups, lanes, t_next, is_nominal);
        schedule.advance(&step);
        let t = t_next;
        if is_event {
            if let Err(e) = equilibrate(l, model, &mut sh, &mut groups, lanes, t, steps) {
                fail_all(lanes, &mut groups, e);
                return steps;
            }
            ob.observe(l, model, &mut groups, lanes, t, false);
        }
    }
    hand_back(&mut ob);
    steps
}

/// The integration groups of `lanes`, four lanes each: which lanes carry gravity and defects,
/// and the profile cells of the lanes that share one grid.
fn integration_groups(model: &Model, lanes: &[Lane]) -> Vec<Group> {
    let mut groups: Vec<Group> = (0..lanes.len().div_ceil(LANES))
        .map(|g| {
            Group::new(
                model,
                std::array::from_fn(|i| Some(g * LANES + i).filter(|&j| j < lanes.len())),
            )
        })
        .collect();
    for g in groups.iter_mut() {
        for i in 0..LANES {
            let on = |f: fn(&Lane) -> bool| g.jobs[i].is_some_and(|j| f(&lanes[j]));
            g.gravity[i] = if on(|x| x.gravity) { 1.0 } else { 0.0 };
            g.defect_mask[i] = if on(|x| !x.track.defects.is_empty()) {
                1.0
            } else {
                0.0
            };
        }
        let profile = |j: usize| lanes[j].track.random.as_ref();
        let Some(first) = g
            .jobs
            .iter()
            .flatten()
            .copied()
            .find(|&j| profile(j).is_some())
        else {
            continue;
        };
        let p0 = profile(first).expect("a profile");
        // the lanes with a profile on one grid (the defects of the lanes that have them are
        // one list: a batch shares them)
        let shared = g.jobs.iter().flatten().all(|&j| {
            profile(j).is_none_or(|p| p.same_grid(p0))
                && (lanes[j].track.defects.is_empty()
                    || lanes[j].track.defects == lanes[lanes.len() - 1].track.defects)
        });
        if shared {
            let grid = g.jobs.map(|j| match j {
                Some(j) => profile(j).is_some().then_some(j),
                None => Some(first),
            });
            g.cells = crate::model::track::interleave_cells(grid.map(|j| j.and_then(profile)));
            g.grid = Some(grid);
        }
    }
    groups
}

/// The observation groups and what every job observes alike.
struct ObservationPlan {
    obs: Vec<ObsGroup>,
    /// Each car's comfort window and bounce DOF.
    cars: Vec<((f64, f64), usize)>,
    /// The state entries a job's recorder reads.
    need: Vec<usize>,
    /// The projections of one observation.
    projections: usize,
}

/// The jobs observed four at a time: first the fours of one scale (class) whose unit passages
/// are the four lanes of one integration group, in lane order (combined in whole vectors), then
/// the others in job order; each group with its lane peaks where every job's recorder allows.
fn observation_plan(model: &Model, jobs: &[Job]) -> ObservationPlan {
    let nd = model.dofs();
    let rec0 = jobs[0].rec.as_ref().expect("recorders before the run");
    let np = rec0.projections();
    let need = rec0.state_read();
    // each car's comfort window, bounce DOF and meters (the same for every job)
    let cars: Vec<((f64, f64), usize)> = rec0.car_meters().map(|(w, d, _)| (w, d)).collect();
    let meters: Vec<[MeterLanes; 3]> = rec0
        .car_meters()
        .map(|(_, _, m)| m.map(MeterLanes::new))
        .collect();
    // the jobs observed four at a time: first the fours of one scale (class) whose unit
    // passages are the four lanes of one integration group, in lane order (combined in whole
    // vectors), then the others in job order
    let mut fours: std::collections::BTreeMap<(u64, usize), Vec<Option<usize>>> =
        Default::default();
    for (j, job) in jobs.iter().enumerate() {
        if let Source::Unit { lane, scale } = job.src {
            let slots = fours
                .entry((scale.to_bits(), lane / LANES))
                .or_insert_with(|| vec![None; LANES]);
            slots[lane % LANES].get_or_insert(j);
        }
    }
    let mut chunks: Vec<Vec<usize>> = Vec::new();
    let mut placed = vec![false; jobs.len()];
    for slots in fours.values() {
        if slots.iter().all(|x| x.is_some()) {
            let c: Vec<usize> = slots.iter().flatten().copied().collect();
            c.iter().for_each(|&j| placed[j] = true);
            chunks.push(c);
        }
    }
    let rest: Vec<usize> = (0..jobs.len()).filter(|&j| !placed[j]).collect();
    chunks.extend(rest.chunks(LANES).map(|c| c.to_vec()));
    let z = [0.0; LANES];
    let mut obs: Vec<ObsGroup> = chunks
        .iter()
        .map(|c| {
            let ids: [Option<usize>; LANES] = std::array::from_fn(|i| c.get(i).copied());
            let src = |i: usize| ids[i].map(|j| jobs[j].src);
            let unit = |i: usize| match src(i).or(src(0)) {
                Some(Source::Unit { lane, .. }) => Some(lane),
                _ => None,
            };
            let combine = match std::array::from_fn::<_, LANES, _>(unit) {
                u if u.iter().any(|x| x.is_none()) => Combine::Mixed,
                u => {
                    let u = u.map(|x| x.expect("a unit lane"));
                    if u[0] % LANES == 0 && (0..LANES).all(|i| u[i] == u[0] + i) {
                        Combine::Aligned(u[0] / LANES)
                    } else {
                        Combine::Gather(u.map(|x| (x / LANES, x % LANES)))
                    }
                }
            };
            let scale = std::array::from_fn(|i| match src(i).or(src(0)) {
                Some(Source::Unit { scale, .. }) => scale,
                _ => 0.0,
            });
            ObsGroup {
                jobs: ids,
                alive: ids.map(|j| j.is_some()),
                combine,
                scale,
                u: vec![z; nd],
                a: vec![z; nd],
                contact: vec![z; model.train.wheels.len()],
                proj: vec![z; np],
                meters: meters.clone(),
                peaks: None,
            }
        })
        .collect();
    for g in obs.iter_mut() {
        let first = g.jobs[0].expect("a group has a first job");
        let rec = |i: usize| {
            jobs[g.jobs[i].unwrap_or(first)]
                .rec
                .as_ref()
                .expect("recorders before the run")
        };
        let recs = [rec(0), rec(1), rec(2), rec(3)];
        if recs.iter().all(|r| PeaksLanes::applies(r)) {
            g.peaks = Some(PeaksLanes::new(recs));
        }
    }
    ObservationPlan {
        obs,
        cars,
        need,
        projections: np,
    }
}

/// The meters' totals and the lane peaks back to each living job's recorder.
fn hand_back(ob: &mut Observer) {
    // the meters' totals back to each job's recorder
    for g in ob.obs.iter() {
        for i in 0..LANES {
            let (Some(j), true) = (g.jobs[i], g.alive[i]) else {
                continue;
            };
            let rec = ob.jobs[j]
                .rec
                .as_mut()
                .expect("a living job has its recorder");
            if let Some(p) = &g.peaks {
                p.store(i, rec);
            }
            for (c, m) in g.meters.iter().enumerate() {
                for (k, m) in m.iter().enumerate() {
                    rec.set_meter_totals(c, k, m.totals(i));
                }
            }
        }
    }
}

/// Take lane `i` of group `g` out of the batch with error `e` (the jobs made of it fail with
/// it): its state is zeroed here; a later stage of the same step may write non-finite values
/// into it, which no living lane reads.
pub(super) fn kill(g: &mut Group, lanes: &mut [Lane], i: usize, e: SolveError) {
    g.alive[i] = false;
    if let Some(j) = g.jobs[i] {
        lanes[j].error.get_or_insert(e);
    }
    for v in [&mut g.u, &mut g.ud, &mut g.a] {
        v.iter_mut().for_each(|x| x[i] = 0.0);
    }
}

/// Accelerations from equilibrium at t just after an event (`equilibrate` of the unbatched
/// loop) for every job.
#[inline(always)]
pub(super) fn equilibrate<L: Lanes>(
    l: L,
    model: &Model,
    sh: &mut Shared<L>,
    groups: &mut [Group],
    lanes: &mut [Lane],
    t: f64,
    step: usize,
) -> Result<(), SolveError> {
    let singular = SolveError::Singular {
        time_s: t - model.t_shift_s,
        step,
    };
    update_kinematics(l, model, sh, groups, lanes, t, Side::Right);
    sh.k.set_coefficients(model, 0.0, 0.0)
        .map_err(|_| singular.clone())?;
    solve_all(l, model, sh, groups, lanes, false, singular)
}

/// The shared kinematics at t (positions, which wheels are on the bridge, mode shapes) and
/// each job's rail under every wheel.
#[inline(always)]
pub(super) fn update_kinematics<L: Lanes>(
    l: L,
    model: &Model,
    sh: &mut Shared<L>,
    groups: &mut [Group],
    lanes: &[Lane],
    t: f64,
    side: Side,
) {
    sh.kin.update_with(l, model, t, side);
    for g in groups.iter_mut() {
        if let Some(grid) = g.grid {
            // one grid: the cell and its local coordinate shared, the polynomials in vectors
            let p = grid.map(|j| j.and_then(|j| lanes[j].track.random.as_ref()));
            let p0 = p.iter().flatten().next().expect("a grid has a profile");
            // the defects are the base passage's (the lanes without them are masked)
            let track = &lanes[lanes.len() - 1].track;
            let mask = l.load(&g.defect_mask);
            for (k, &x) in sh.kin.x.iter().enumerate() {
                let mut v = match eval_lanes(l, p0, &g.cells, x) {
                    Some(v) => v,
                    None => {
                        let e = p.map(|p| p.map_or((0.0, 0.0, 0.0), |p| p.eval(x)));
                        [
                            l.vector([e[0].0, e[1].0, e[2].0, e[3].0]),
                            l.vector([e[0].1, e[1].1, e[2].1, e[3].1]),
                            l.vector([e[0].2, e[1].2, e[2].2, e[3].2]),
                        ]
                    }
                };
                track.add_defects_lanes(l, x, side, mask, &mut v);
                for (r, v) in g.rail[k].iter_mut().zip(v) {
                    l.store(v, r);
                }
            }
            continue;
        }
        for (i, job) in g.jobs.iter().enumerate() {
            let Some(j) = job else { continue };
            let lane = &lanes[*j];
            if lane.flat {
                continue;
            }
            for (k, &x) in sh.kin.x.iter().enumerate() {
                let (r, r1, r2) = lane.track.eval(x, side);
                let rail = &mut g.rail[k];
                rail[0][i] = r;
                rail[1][i] = r1;
                rail[2][i] = r2;
            }
        }
    }
}

/// Right-hand sides and solves of every job at the current configuration: from the
/// predictors (`predicted`) or from the state (an equilibrium after an event), then the
/// contact forces. The shared stages (coupling rows, capacitance matrix) run once.
#[inline(always)]
pub(super) fn solve_all<L: Lanes>(
    l: L,
    model: &Model,
    sh: &mut Shared<L>,
    groups: &mut [Group],
    lanes: &mut [Lane],
    predicted: bool,
    singular: SolveError,
) -> Result<(), SolveError> {
    let poison = sh.poison.take();
    let (cc, ck) = sh.k.fac[sh.k.cur]
        .coeffs
        .expect("coefficients set before solve");
    // shared: which slot each wheel has, κ, the coupling rows and the capacitance factors
    sh.k.slot_of.iter_mut().for_each(|s| *s = None);
    for (i, &k) in sh.kin.on.iter().enumerate() {
        sh.k.slot_of[k] = Some(i);
        let wh = &model.train.wheels[k];
        sh.k.kappa[i] = cc * wh.damping_n_s_m + ck * wh.stiffness_n_m;
    }
    sh.k.coupling_rows(model, &sh.kin, cc, ck);
    sh.k.capacitance(&sh.kin).map_err(|_| singular.clone())?;
    for (gi, g) in groups.iter_mut().enumerate() {
        if !g.alive.iter().any(|&a| a) {
            continue;
        }
        rhs(l, model, sh, g, predicted);
        eliminate_vehicles(l, model, sh, g);
        reduce_bridge_rhs(l, model, sh, g);
        if let Some((_, i)) = poison.filter(|p| p.0 == gi) {
            g.y[0][i] = f64::NAN; // a planted failure (the batch's tests)
        }
        let failed = woodbury(l, sh, g);
        for (i, bad) in failed.into_iter().enumerate() {
            if bad && g.alive[i] {
                kill(g, lanes, i, singular.clone());
            }
        }
        back_substitute(l, model, sh, g);
        contact_forces(l, model, sh, g, cc, ck);
    }
    Ok(())
}

/// Which living lanes of `v` are zero: all of them, none, or some (the lanes that are not
/// living count as either).
#[derive(Clone, Copy)]
pub(super) enum Zeros {
    All,
    None,
    Some([bool; LANES]),
}

/// Is `v` zero in every living lane?
#[inline(always)]
pub(super) fn zero_where_alive(v: &Lv, alive: &[bool; LANES]) -> bool {
    // branch-free: four compares and ands
    ((v[0] == 0.0) | !alive[0])
        & ((v[1] == 0.0) | !alive[1])
        & ((v[2] == 0.0) | !alive[2])
        & ((v[3] == 0.0) | !alive[3])
}

#[inline(always)]
pub(super) fn zeros(v: &Lv, alive: &[bool; LANES]) -> Zeros {
    let z = [v[0] == 0.0, v[1] == 0.0, v[2] == 0.0, v[3] == 0.0];
    if (0..LANES).all(|i| z[i] || !alive[i]) {
        Zeros::All
    } else if (0..LANES).all(|i| !z[i] || !alive[i]) {
        Zeros::None
    } else {
        Zeros::Some(z)
    }
}

/// The five wheel sums of [`crate::model::kinematics`] (φ·q, φ·q̇, φ′·q, φ′·q̇, φ″·q) for every lane,
/// each with [`ldot`]'s association, in one pass.
#[inline(always)]
pub(super) fn wheel_sums<L: Lanes>(
    l: L,
    phi: &[f64],
    dphi: &[f64],
    ddphi: &[f64],
    q: &[Lv],
    qd: &[Lv],
) -> [L::V; 5] {
    let n = phi.len();
    let (dphi, ddphi, q, qd) = (&dphi[..n], &ddphi[..n], &q[..n], &qd[..n]);
    let nb = n / 4;
    // residue by residue (j ≡ r mod 4): five accumulators live at a time, each still the sum
    // over its residue in index order
    let mut part = [[l.zero(); 4]; 5];
    for r in 0..4 {
        let mut acc = [l.zero(); 5];
        let mut j = r;
        while j < nb * 4 {
            let (x, xd) = (l.load(&q[j]), l.load(&qd[j]));
            let (p, dp, ddp) = (l.splat(phi[j]), l.splat(dphi[j]), l.splat(ddphi[j]));
            acc[0] = l.mul_add(acc[0], p, x);
            acc[1] = l.mul_add(acc[1], p, xd);
            acc[2] = l.mul_add(acc[2], dp, x);
            acc[3] = l.mul_add(acc[3], dp, xd);
            acc[4] = l.mul_add(acc[4], ddp, x);
            j += 4;
        }
        for (p, a) in part.iter_mut().zip(acc) {
            p[r] = a;
        }
    }
    let mut out = [l.zero(); 5];
    for (o, a) in out.iter_mut().zip(&part) {
        *o = l.add(l.add(a[0], a[2]), l.add(a[1], a[3]));
    }
    for j in nb * 4..n {
        let (x, xd) = (l.load(&q[j]), l.load(&qd[j]));
        out[0] = l.add(out[0], l.mul(l.splat(phi[j]), x));
        out[1] = l.add(out[1], l.mul(l.splat(phi[j]), xd));
        out[2] = l.add(out[2], l.mul(l.splat(dphi[j]), x));
        out[3] = l.add(out[3], l.mul(l.splat(dphi[j]), xd));
        out[4] = l.add(out[4], l.mul(l.splat(ddphi[j]), x));
    }
    out
}

/// y_j ← y_j + x_j a (a per lane) over `y`, as [`crate::numeric::simd::axpy`] lane by lane; with
/// `skip_zero` (`alive` given), living lanes whose a is zero are left untouched, as the
/// unbatched step skips that update.
#[inline(always)]
pub(super) fn laxpy<L: Lanes>(
    l: L,
    y: &mut [Lv],
    a: &Lv,
    x: &[f64],
    skip_zero: Option<&[bool; LANES]>,
) {
    let z = skip_zero.map_or(Zeros::None, |alive| zeros(a, alive));
    match z {
        Zeros::All => {}
        Zeros::None => {
            let av = l.load(a);
            for (yj, &xj) in y.iter_mut().zip(x) {
                l.store(l.add(l.load(yj), l.mul(l.splat(xj), av)), yj);
            }
        }
        Zeros::Some(z) => {
            for (yj, &xj) in y.iter_mut().zip(x) {
                for i in 0..LANES {
                    if !z[i] {
                        yj[i] += xj * a[i];
                    }
                }
            }
        }
    }
}

/// e_kᵀ x of an attachment for every lane (`crate::model::vehicle::Attach::dot`).
#[inline(always)]
pub(super) fn attach_dot<L: Lanes>(l: L, e: &crate::model::vehicle::Attach, x: &[Lv]) -> L::V {
    l.add(
        l.mul(l.splat(e.coef[0]), l.load(&x[e.dof[0]])),
        l.mul(l.splat(e.coef[1]), l.load(&x[e.dof[1]])),
    )
}

/// y = A x for a column-major 6×6 A (a car), every lane, in registers (the chain of
/// `structured::mv`: from zero, column by column).
#[inline(always)]
pub(super) fn mv6<L: Lanes>(l: L, a: &[f64], x: &[Lv]) -> [L::V; 6] {
    let mut y = [l.zero(); 6];
    for (col, xj) in a.as_chunks::<6>().0.iter().zip(x).take(6) {
        let xv = l.load(xj);
        for (yi, &aij) in y.iter_mut().zip(col) {
            *yi = l.add(*yi, l.mul(l.splat(aij), xv));
        }
    }
    y
}

/// y ← y + A x for a column-major d×d A (d = y.len()), every lane, column by column.
#[inline(always)]
pub(super) fn mv_add<L: Lanes>(l: L, a: &[f64], x: &[Lv], y: &mut [Lv]) {
    let d = y.len();
    for (col, xj) in a.chunks_exact(d).zip(x) {
        let xv = l.load(xj);
        for (yi, &aij) in y.iter_mut().zip(col) {
            l.store(l.add(l.load(yi), l.mul(l.splat(aij), xv)), yi);
        }
    }
}

/// The right-hand side of `StructuredOn::rhs` for every lane of `g`, from the predictors
/// (`predicted`) or the state.
#[inline(always)]
pub(super) fn rhs<L: Lanes>(l: L, model: &Model, sh: &Shared<L>, g: &mut Group, predicted: bool) {
    let n = model.modes();
    let v = model.speed_m_s;
    let br = &model.bridge;
    let (u, ud) = if predicted {
        (&g.ut, &g.vt)
    } else {
        (&g.u, &g.ud)
    };
    let (q, qd) = (&u[..n], &ud[..n]);
    for j in 0..n {
        let w = br.omega[j];
        let (c1, c2, m) = (2.0 * br.xi[j] * w, w * w, -br.modal_mass_kg[j]);
        let s = l.add(
            l.mul(l.splat(c1), l.load(&qd[j])),
            l.mul(l.splat(c2), l.load(&q[j])),
        );
        l.store(l.mul(l.splat(m), s), &mut g.b[j]);
    }
    let neg = l.splat(-1.0);
    let gravity = l.load(&g.gravity);
    for (ui, unit) in model.train.units.iter().enumerate() {
        let o = model.unit_offset(ui);
        let d = unit.dofs;
        // at rest off the bridge on a zero rail in every lane: zero rows (as the unbatched
        // step; a lane at rest among moving ones gets the same zeros from the full rows)
        let alive = &g.alive;
        g.idle[ui] = unit.wheels.clone().all(|k| {
            sh.k.slot_of[k].is_none() && g.rail[k].iter().all(|r| zero_where_alive(r, alive))
        }) && u[o..o + d]
            .iter()
            .chain(&ud[o..o + d])
            .all(|x| zero_where_alive(x, alive));
        if g.idle[ui] {
            g.b[o..o + d].iter_mut().for_each(|x| *x = [0.0; LANES]);
            continue;
        }
        let (c, k) = (unit.damping.as_slice(), unit.stiffness.as_slice());
        if d == 6 {
            // `damping_stiffness_forces` of a car: −(C ẋ + K x), the two products apart
            let (cx, kx) = (mv6(l, c, &ud[o..o + d]), mv6(l, k, &u[o..o + d]));
            for r in 0..d {
                l.store(l.mul(neg, l.add(cx[r], kx[r])), &mut g.b[o + r]);
            }
        } else {
            // other units: one chain through C ẋ then K x from zero, negated
            let b = &mut g.b[o..o + d];
            b.iter_mut().for_each(|x| *x = [0.0; LANES]);
            mv_add(l, c, &ud[o..o + d], b);
            mv_add(l, k, &u[o..o + d], b);
            for x in b.iter_mut() {
                l.store(l.mul(neg, l.load(x)), x);
            }
        }
    }
    let (vv, v2) = (l.splat(v), l.splat(v * v));
    let two_v = l.splat(2.0 * v);
    for (k, wh) in model.train.wheels.iter().enumerate() {
        // the static load where it acts (×1 exactly), zero where not
        let stat = l.mul(l.splat(wh.static_load_n), gravity);
        if g.idle[wh.unit] {
            l.store(stat, &mut g.n_known[k]);
            continue;
        }
        let slot = sh.k.slot_of[k];
        let o = model.unit_offset(wh.unit);
        let (k1, c1) = (l.splat(wh.stiffness_n_m), l.splat(wh.damping_n_s_m));
        let e = &wh.attach;
        let ex = attach_dot(l, e, &u[o..]);
        let exd = attach_dot(l, e, &ud[o..]);
        let rail = &g.rail[k];
        let zero_rail = rail.iter().all(|r| zero_where_alive(r, &g.alive));
        if slot.is_none() && zero_rail {
            let nk = l.add(l.add(stat, l.mul(k1, ex)), l.mul(c1, exd));
            l.store(nk, &mut g.n_known[k]);
            continue;
        }
        let (r, r1, r2) = (l.load(&rail[0]), l.load(&rail[1]), l.load(&rail[2]));
        let (zw, zwd, zwdd) = match slot {
            Some(i) => {
                let win = sh.kin.window(i);
                let [w, wd, w1, w1d, w2] = wheel_sums(
                    l,
                    &sh.kin.phi(i)[win.clone()],
                    &sh.kin.dphi(i)[win.clone()],
                    &sh.kin.ddphi(i)[win.clone()],
                    &q[win.clone()],
                    &qd[win],
                );
                (
                    l.add(w, r),
                    l.add(l.add(wd, l.mul(vv, w1)), l.mul(vv, r1)),
                    l.add(l.add(l.mul(two_v, w1d), l.mul(v2, w2)), l.mul(v2, r2)),
                )
            }
            None => (r, l.mul(vv, r1), l.mul(v2, r2)),
        };
        let f = l.add(l.mul(k1, zw), l.mul(c1, zwd));
        for (d, c) in e.dof.iter().zip(e.coef) {
            let bi = &mut g.b[o + d];
            l.store(l.add(l.load(bi), l.mul(l.splat(c), f)), bi);
        }
        let nk = l.add(
            l.add(
                l.sub(stat, l.mul(l.splat(wh.mass_kg), zwdd)),
                l.mul(k1, l.sub(ex, zw)),
            ),
            l.mul(c1, l.sub(exd, zwd)),
        );
        l.store(nk, &mut g.n_known[k]);
        if let Some(i) = slot {
            let r = sh.kin.window(i);
            let nk = g.n_known[k];
            laxpy(l, &mut g.b[r.clone()], &nk, &sh.kin.phi(i)[r], None);
        }
    }
}

/// Stage 1 for every lane: y_u = A_v,u⁻¹ b_x,u.
#[inline(always)]
pub(super) fn eliminate_vehicles<L: Lanes>(l: L, model: &Model, sh: &Shared<L>, g: &mut Group) {
    let fac = &sh.k.fac[sh.k.cur];
    let n = model.modes();
    for (ui, unit) in model.train.units.iter().enumerate() {
        let d = unit.dofs;
        let out = &mut g.yx[unit.offset..unit.offset + d];
        out.iter_mut().for_each(|y| *y = [0.0; LANES]);
        if g.idle[ui] {
            continue;
        }
        let inv = &fac.ainv[sh.k.mat_at[ui]..sh.k.mat_at[ui] + d * d];
        let b = &g.b[n + unit.offset..n + unit.offset + d];
        if d == 6 {
            for (o, y) in out.iter_mut().zip(mv6(l, inv, b)) {
                l.store(y, o);
            }
        } else {
            mv_add(l, inv, b, out);
        }
    }
}

/// Stage 2 for every lane: b̂_q = b_q + Σ φ_k κ_k e_kᵀ y_u into `y`.
#[inline(always)]
pub(super) fn reduce_bridge_rhs<L: Lanes>(l: L, model: &Model, sh: &Shared<L>, g: &mut Group) {
    let n = model.modes();
    let wheels = &model.train.wheels;
    g.y.copy_from_slice(&g.b[..n]);
    for (i, &k) in sh.kin.on.iter().enumerate() {
        let wh = &wheels[k];
        let kappa = l.splat(sh.k.kappa[i]);
        let off = model.train.units[wh.unit].offset;
        let mut f = [0.0; LANES];
        l.store(
            l.mul(kappa, attach_dot(l, &wh.attach, &g.yx[off..])),
            &mut f,
        );
        let r = sh.kin.window(i);
        laxpy(
            l,
            &mut g.y[r.clone()],
            &f,
            &sh.kin.phi(i)[r],
            Some(&g.alive),
        );
    }
}

/// Stage 4 for every lane with the shared capacitance factors: y ← D⁻¹ŷ − D⁻¹Φᵀ s,
/// (I + G D⁻¹Φᵀ) s = G D⁻¹ ŷ. Returns the lanes whose s is not finite.
#[inline(always)]
pub(super) fn woodbury<L: Lanes>(l: L, sh: &Shared<L>, g: &mut Group) -> [bool; LANES] {
    let k = &sh.k;
    let n = k.n;
    let fac = &k.fac[k.cur];
    let w_on = sh.kin.on.len();
    for (y, &d) in g.y.iter_mut().zip(&fac.inv_d) {
        l.store(l.mul(l.load(y), l.splat(d)), y);
    }
    let mut bad = [false; LANES];
    if w_on == 0 {
        return bad;
    }
    for i in 0..w_on {
        let s = ldot(l, &k.g[i * n..(i + 1) * n], &g.y);
        l.store(s, &mut g.s[i]);
    }
    // each job's capacitance system, as `small_lu::solve_small` solves it alone
    let (lu, m) = (&k.cap[..w_on * w_on], w_on);
    let s = &mut g.s[..m];
    match k.cap_path {
        CapPath::Shared | CapPath::Large => {
            let large = k.cap_path == CapPath::Large;
            for col in 0..m {
                let p = k.lu_piv[col];
                if p != col {
                    s.swap(col, p);
                }
                let sc = l.load(&s[col]);
                for r in col + 1..m {
                    let f = lu[r * m + col];
                    if large && f == 0.0 {
                        continue; // `lu_solve_in_place` skips a zero multiplier
                    }
                    let v = l.sub(l.load(&s[r]), l.mul(l.splat(f), sc));
                    l.store(v, &mut s[r]);
                }
            }
            for r in (0..m).rev() {
                let mut acc = l.load(&s[r]);
                for c in r + 1..m {
                    acc = l.sub(acc, l.mul(l.splat(lu[r * m + c]), l.load(&s[c])));
                }
                let x = if large {
                    l.div(acc, l.splat(lu[r * m + r]))
                } else {
                    l.mul(acc, l.splat(k.lu_inv[r]))
                };
                l.store(x, &mut s[r]);
            }
            // (beyond 8 wheels the one-job solve leaves a non-finite x to the Newmark check)
            if !large {
                for x in s.iter() {
                    for (b, v) in bad.iter_mut().zip(x) {
                        *b |= !v.is_finite();
                    }
                }
            }
        }
        CapPath::PerJob => {
            let mut a = [0.0; 64];
            let mut x = [0.0; 8];
            for lane in 0..LANES {
                a[..m * m].copy_from_slice(&k.cap0[..m * m]);
                for (xi, si) in x.iter_mut().zip(s.iter()) {
                    *xi = si[lane];
                }
                bad[lane] = !solve_small(&mut a[..m * m], m, &mut x[..m]);
                for (xi, si) in x.iter().zip(s.iter_mut()) {
                    si[lane] = *xi;
                }
            }
        }
    }
    let neg = l.splat(-1.0);
    for (i, si) in s.iter().enumerate() {
        let r = sh.kin.window(i);
        let mut a = [0.0; LANES];
        l.store(l.mul(neg, l.load(si)), &mut a);
        laxpy(
            l,
            &mut g.y[r.clone()],
            &a,
            &k.phid[i * n + r.start..i * n + r.end],
            None,
        );
    }
    bad
}

/// Stage 5 for every lane: a_q = y, a_x = y_u − Σ_k A_v⁻¹ e_k (χ_k · a_q).
#[inline(always)]
pub(super) fn back_substitute<L: Lanes>(l: L, model: &Model, sh: &Shared<L>, g: &mut Group) {
    let k = &sh.k;
    let n = k.n;
    let fac = &k.fac[k.cur];
    let wheels = &model.train.wheels;
    g.a[..n].copy_from_slice(&g.y);
    g.a[n..].copy_from_slice(&g.yx);
    for (i, &kw) in sh.kin.on.iter().enumerate() {
        let r = sh.kin.window(i);
        let chi = &k.chi[i * n..(i + 1) * n];
        let mut c = [0.0; LANES];
        l.store(ldot(l, &chi[r.clone()], &g.a[r]), &mut c);
        let unit = &model.train.units[wheels[kw].unit];
        let o = n + unit.offset;
        let ae = &fac.ainv_e[k.vec_at[kw]..k.vec_at[kw] + unit.dofs];
        match zeros(&c, &g.alive) {
            Zeros::All => {}
            Zeros::None => {
                let cv = l.load(&c);
                for (x, &e) in g.a[o..o + unit.dofs].iter_mut().zip(ae) {
                    l.store(l.sub(l.load(x), l.mul(l.splat(e), cv)), x);
                }
            }
            Zeros::Some(z) => {
                for (x, &e) in g.a[o..o + unit.dofs].iter_mut().zip(ae) {
                    for lane in 0..LANES {
                        if !z[lane] {
                            x[lane] -= e * c[lane];
                        }
                    }
                }
            }
        }
    }
}

/// Contact forces of every wheel and lane from the solved accelerations
/// (`StructuredOn::contact_forces`).
#[inline(always)]
pub(super) fn contact_forces<L: Lanes>(
    l: L,
    model: &Model,
    sh: &Shared<L>,
    g: &mut Group,
    cc: f64,
    ck: f64,
) {
    let n = sh.k.n;
    let mut slot = 0;
    for (k, wh) in model.train.wheels.iter().enumerate() {
        let o = model.unit_offset(wh.unit);
        let kappa = cc * wh.damping_n_s_m + ck * wh.stiffness_n_m;
        let ex = attach_dot(l, &wh.attach, &g.a[o..]);
        let mut nk = l.add(l.load(&g.n_known[k]), l.mul(l.splat(kappa), ex));
        if sh.kin.on.get(slot) == Some(&k) {
            let r = sh.kin.window(slot);
            let psi = &sh.k.psi[slot * n..(slot + 1) * n];
            nk = l.sub(nk, ldot(l, &psi[r.clone()], &g.a[r]));
            slot += 1;
        }
        l.store(nk, &mut g.contact[k]);
    }
}
