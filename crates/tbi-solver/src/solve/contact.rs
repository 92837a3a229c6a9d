//! A passage with a wheel–rail contact law (`contact.model` `"linear"` or `"hertz"`): every
//! wheel becomes a degree of freedom of its own, held to its unit by the primary suspension
//! and pressed on the rail by the contact force F(δ), which vanishes when the wheel leaves the
//! rail ([`crate::model::contact`]).
//!
//! The state is \[q; x; z\]: the bridge's modal coordinates, the units' DOFs (as in the rigid
//! model) and one displacement z_k per wheel, all from the static equilibrium of the train on
//! a smooth rigid rail. Per wheel k (mass m_w, primary k₁, c₁ to the unit points e_k·x, static
//! load R_k, position x_k, rail profile r_k, deck deflection w_k = Σ_j q_j φ_j(x_k)):
//!
//!   m_w z̈_k + c₁ (ż_k − e_k·ẋ) + k₁ (z_k − e_k·x) = R_k − F_k,
//!   M_j q̈_j + 2ζ_j ω_j M_j q̇_j + ω_j² M_j q_j = Σ_k F_k φ_j(x_k),
//!   F_k = F(δ_k), δ_k = δ₀,k + z_k − w_k − r_k − d_k, F(δ₀,k) = R_k;
//!
//! d_k the drop of an out-of-round wheel's centre (`contact.wheel_defects`, a function of the
//! distance the wheel has rolled); the units' equations are those of the rigid model with z_k
//! in place of w_k + r_k. The
//! linear parts M, C, K are constant; the contact forces are the only non-linear term.
//!
//! Newmark (β, γ of `solver`, average acceleration by default) on the whole state, each step
//! solved for the accelerations at its end by Newton-type iterations: the residual
//! R(a) = M a + C v(a) + K u(a) − f − B F(u(a)) with u(a) = u* + βh²a, v(a) = v* + γh a, the
//! Jacobian M + γh C + βh² (K + Σ_k F′(δ_k) g_k g_kᵀ), g_k = ∂δ_k/∂u (+1 on z_k, −φ_j(x_k) on
//! q_j). The iterations stop when, after at least one correction, every residual is below
//! [`FORCE_TOLERANCE`] × max R_k, at most [`MAX_ITERATIONS`] (else the job fails with the
//! reason). A wheel that lifts off has
//! F = F′ = 0: the Jacobian of the free wheel is its mass and suspension alone, and the
//! iterations find the flight and the landing without a special case. Steps end at every
//! support crossing and defect edge (the force's rate jumps there), without a restart.
//!
//! The Jacobian is factored anew only when a wheel leaves or meets the rail, enters or leaves
//! the bridge, the step length changes, or after eight uses (a chord method: the residual
//! decides convergence). Cost: a dense LU of the whole system now and then, dense products every
//! iteration; about 20 times the structured rigid kernel per step.

use nalgebra::{DMatrix, DVector};

use crate::error::SolveError;
use crate::model::kinematics::Kinematics;
use crate::model::track::Side;
use crate::model::Model;
use crate::observe::response::Recorder;
use crate::solve::newmark::Schedule;

/// Newton's tolerance: the largest residual force over the largest static wheel load.
pub const FORCE_TOLERANCE: f64 = 1e-10;

/// Newton iterations of one step at most.
pub const MAX_ITERATIONS: usize = 50;

/// The constant linear parts M, C, K of the state \[q; x; z\].
pub(crate) fn linear_parts(model: &Model) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let nv = model.dofs();
    let nd = nv + model.train.wheels.len();
    let (mut m, mut c, mut k) = crate::solve::monolithic::bridge_and_units(model, nd);
    // each wheel: its mass, and the primary link to its unit (whose e eᵀ part the unit's
    // own matrices hold already)
    for (kw, wh) in model.train.wheels.iter().enumerate() {
        let z = nv + kw;
        let o = model.unit_offset(wh.unit);
        m[(z, z)] = wh.mass_kg;
        k[(z, z)] = wh.stiffness_n_m;
        c[(z, z)] = wh.damping_n_s_m;
        for (&d, &e) in wh.attach.dof.iter().zip(&wh.attach.coef) {
            if e != 0.0 {
                k[(z, o + d)] -= wh.stiffness_n_m * e;
                k[(o + d, z)] -= wh.stiffness_n_m * e;
                c[(z, o + d)] -= wh.damping_n_s_m * e;
                c[(o + d, z)] -= wh.damping_n_s_m * e;
            }
        }
    }
    (m, c, k)
}

/// The contact state of every wheel at displacement `u` with the wheels placed in `kin`:
/// forces F_k and tangents F′(δ_k).
fn contact_forces(
    model: &Model,
    kin: &Kinematics,
    slot_of: &[Option<usize>],
    preload: &[f64],
    u: &DVector<f64>,
    f: &mut [f64],
    kt: &mut [f64],
) {
    let nv = model.dofs();
    let n = model.modes();
    for k in 0..f.len() {
        let w = slot_of[k].map_or(0.0, |slot| {
            kin.phi(slot)
                .iter()
                .zip(&u.as_slice()[..n])
                .map(|(p, q)| p * q)
                .sum()
        });
        let delta = preload[k] + u[nv + k] - w - kin.rail[k][0] - wheel_drop(model, kin, k);
        (f[k], kt[k]) = model.contact.force(k, delta);
    }
}

/// Every wheel's static load R_k \[N\], its static compression δ₀,k \[m\] and Newton's force
/// tolerance ([`FORCE_TOLERANCE`] × the largest load, at least 1 N).
pub(crate) fn static_loads(model: &Model) -> (Vec<f64>, Vec<f64>, f64) {
    let loads: Vec<f64> = model.train.wheels.iter().map(|w| w.static_load_n).collect();
    let preload = loads
        .iter()
        .enumerate()
        .map(|(i, &r)| model.contact.preload_m(i, r))
        .collect();
    let tol = FORCE_TOLERANCE * loads.iter().fold(0.0f64, |a, &r| a.max(r.abs())).max(1.0);
    (loads, preload, tol)
}

/// How far wheel `k`'s centre is lowered by the defects of its own tread at the position in
/// `kin` (an out-of-round wheel; 0 for a round one).
pub(crate) fn wheel_drop(model: &Model, kin: &Kinematics, k: usize) -> f64 {
    model
        .wheel_defects
        .iter()
        .filter(|(kw, _)| *kw == k)
        .map(|(_, d)| d.drop_m(kin.x[k] - model.wheel_x(k, 0.0)))
        .sum()
}

/// The on-bridge slot of every wheel (None off the bridge) after `kin` was updated.
fn slots(kin: &Kinematics, slot_of: &mut [Option<usize>]) {
    slot_of.fill(None);
    for (slot, &kw) in kin.on.iter().enumerate() {
        slot_of[kw] = Some(slot);
    }
}

/// The wheels' running safety over a passage with a contact law: ΔQ/Q₀ and, per wheel, the
/// current and longest flight and the total time off the rail (the contact and the track
/// passages both keep it).
pub(crate) struct SafetyTally {
    lost: bool,
    unloading: f64,
    flight: Vec<f64>,
    longest: Vec<f64>,
    total: Vec<f64>,
}

impl SafetyTally {
    pub(crate) fn new(wheels: usize) -> SafetyTally {
        SafetyTally {
            lost: false,
            unloading: 0.0,
            flight: vec![0.0; wheels],
            longest: vec![0.0; wheels],
            total: vec![0.0; wheels],
        }
    }

    /// A step of length h ending with contact forces `force` (static loads `loads`).
    pub(crate) fn step(&mut self, h: f64, loads: &[f64], force: &[f64]) {
        self.lost |= force.iter().any(|&f| f <= 0.0);
        for (k, (&r, &f)) in loads.iter().zip(force).enumerate() {
            if r > 0.0 {
                self.unloading = self.unloading.max((r - f) / r);
            }
            // a wheel off the rail over the step (counted whole when it is off at its end)
            if f <= 0.0 {
                self.flight[k] += h;
                self.total[k] += h;
                self.longest[k] = self.longest[k].max(self.flight[k]);
            } else {
                self.flight[k] = 0.0;
            }
        }
    }

    /// Into the summary of `rec`.
    pub(crate) fn finish(self, rec: &mut Recorder) {
        if self.lost {
            rec.summary.contact_loss = true;
        }
        let nw = self.total.len();
        rec.summary.running_safety = Some(crate::observe::response::RunningSafety {
            max_wheel_unloading_ratio: self.unloading,
            longest_contact_loss_s: self.longest.iter().fold(0.0, |a: f64, b| a.max(*b)),
            total_contact_loss_s: self.total.iter().sum(),
            wheels_losing_contact: (0..nw)
                .filter(|&k| self.total[k] > 0.0)
                .map(|k| k + 1)
                .collect(),
        });
    }
}

/// Integrate a passage with a contact law, feeding every step to `rec`.
pub(crate) fn integrate(model: &Model, rec: &mut Recorder) -> Result<usize, SolveError> {
    let nv = model.dofs();
    let nw = model.train.wheels.len();
    let nd = nv + nw;
    let (beta, gamma) = (model.solver.newmark_beta, model.solver.newmark_gamma);
    let (m, c, k) = linear_parts(model);
    let (loads, preload, tol) = static_loads(model);
    // the external loads: every wheel's static load
    let mut f_ext = DVector::zeros(nd);
    for (kw, &r) in loads.iter().enumerate() {
        f_ext[nv + kw] = r;
    }
    let mut kin = Kinematics::new(model);
    let (mut fc, mut kt) = (vec![0.0; nw], vec![0.0; nw]);
    let mut slot_of: Vec<Option<usize>> = vec![None; nw];
    // out += sign × B F: +F φ on the modes, −F on the wheel
    let apply_contact = |kin: &Kinematics, fc: &[f64], sign: f64, out: &mut DVector<f64>| {
        for (kw, &fk) in fc.iter().enumerate() {
            out[nv + kw] -= sign * fk;
        }
        for (slot, &kw) in kin.on.iter().enumerate() {
            for (j, p) in kin.phi(slot).iter().enumerate() {
                out[j] += sign * fc[kw] * p;
            }
        }
    };
    let mut safety = SafetyTally::new(nw);
    let mut u = DVector::zeros(nd);
    let mut vel = DVector::zeros(nd);
    // the initial accelerations from the equations of motion
    kin.update(model, 0.0, Side::Right);
    slots(&kin, &mut slot_of);
    contact_forces(model, &kin, &slot_of, &preload, &u, &mut fc, &mut kt);
    let mut rhs = f_ext.clone();
    apply_contact(&kin, &fc, 1.0, &mut rhs);
    // a massless wheel (no unsprung mass) is held by its springs alone: no acceleration of
    // its own at the start
    let mut m0 = m.clone();
    for kw in 0..nw {
        if m0[(nv + kw, nv + kw)] == 0.0 {
            m0[(nv + kw, nv + kw)] = 1.0;
            rhs[nv + kw] = 0.0;
        }
    }
    let mut acc = m0.lu().solve(&rhs).ok_or(SolveError::Singular {
        time_s: -model.t_shift_s,
        step: 0,
    })?;
    rec.observe(model, 0.0, u.as_slice(), acc.as_slice(), &fc, true)?;
    let mut schedule = Schedule::new();
    let mut steps = 0;
    let mut jac_lin: Option<(f64, DMatrix<f64>)> = None;
    // the factored Jacobian (chord method, kept over iterations and steps): the wheels in
    // contact and on the bridge it was built for, the step length, how often it was used
    type Factored = (
        Vec<bool>,
        Vec<usize>,
        f64,
        usize,
        nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    );
    let mut factored: Option<Factored> = None;
    // the step's work vectors, allocated once
    let (mut u_pred, mut v_pred) = (DVector::zeros(nd), DVector::zeros(nd));
    let (mut a, mut uu, mut vv, mut r) = (
        DVector::zeros(nd),
        DVector::zeros(nd),
        DVector::zeros(nd),
        DVector::zeros(nd),
    );
    let mut g: Vec<(usize, f64)> = Vec::with_capacity(model.modes() + 1);
    while let Some(step) = schedule.next_in(model.solver.dt_s, model.t_end_s, &model.events_s) {
        let h = step.h;
        steps += 1;
        let t = step.t_next;
        let fail = |iterations: usize, residual_n: f64| SolveError::NoConvergence {
            time_s: t - model.t_shift_s,
            step: steps,
            iterations,
            residual_n,
        };
        if jac_lin.as_ref().is_none_or(|(hh, _)| *hh != h) {
            jac_lin = Some((h, &m + gamma * h * &c + beta * h * h * &k));
        }
        let jl = &jac_lin.as_ref().expect("set").1;
        // u* = u + h v + h²(½ − β) a, v* = v + h(1 − γ) a
        u_pred.copy_from(&u);
        u_pred.axpy(h, &vel, 1.0);
        u_pred.axpy(h * h * (0.5 - beta), &acc, 1.0);
        v_pred.copy_from(&vel);
        v_pred.axpy(h * (1.0 - gamma), &acc, 1.0);
        kin.update(model, t, Side::Left);
        slots(&kin, &mut slot_of);
        a.copy_from(&acc);
        let mut converged = false;
        let mut residual = f64::INFINITY;
        for it in 0..=MAX_ITERATIONS {
            uu.copy_from(&u_pred);
            uu.axpy(beta * h * h, &a, 1.0);
            vv.copy_from(&v_pred);
            vv.axpy(gamma * h, &a, 1.0);
            contact_forces(model, &kin, &slot_of, &preload, &uu, &mut fc, &mut kt);
            // R = M a + C v + K u − f − B F
            r.gemv(1.0, &m, &a, 0.0);
            r.gemv(1.0, &c, &vv, 1.0);
            r.gemv(1.0, &k, &uu, 1.0);
            r.axpy(-1.0, &f_ext, 1.0);
            apply_contact(&kin, &fc, -1.0, &mut r);
            // converged once a correction has been applied and the residual is below the
            // tolerance (the correction of the first iteration is always taken, so that a
            // state in equilibrium stays there to round-off); u, v and the forces are then
            // those of the accelerations a
            residual = r.amax();
            if residual <= tol && it > 0 {
                converged = true;
                break;
            }
            // the Jacobian: the linear part and Σ F′ g gᵀ, factored anew when a wheel leaves or
            // meets the rail, enters or leaves the bridge, the step length changes, or after
            // eight uses (a chord method: the residual, not the Jacobian, decides convergence,
            // and the wheels move a few millimetres a step)
            let stale = match &factored {
                None => true,
                Some((set, on, hh, since, _)) => {
                    set.iter().zip(&kt).any(|(s, k)| *s != (*k > 0.0))
                        || *on != kin.on
                        || *hh != h
                        || *since >= 8
                }
            };
            if stale {
                let mut jac = jl.clone();
                let s = beta * h * h;
                for (kw, &ktk) in kt.iter().enumerate() {
                    if ktk == 0.0 {
                        continue;
                    }
                    g.clear();
                    g.push((nv + kw, 1.0));
                    if let Some(slot) = slot_of[kw] {
                        g.extend(kin.phi(slot).iter().enumerate().map(|(j, p)| (j, -p)));
                    }
                    for &(i, gi) in &g {
                        for &(j, gj) in &g {
                            jac[(i, j)] += s * ktk * gi * gj;
                        }
                    }
                }
                let set = kt.iter().map(|&x| x > 0.0).collect();
                factored = Some((set, kin.on.clone(), h, 0, jac.lu()));
            }
            let (_, _, _, since, lu) = factored.as_mut().expect("factored");
            *since += 1;
            if !lu.solve_mut(&mut r) {
                return Err(SolveError::Singular {
                    time_s: t - model.t_shift_s,
                    step: steps,
                });
            }
            a -= &r;
            if !a.iter().all(|x| x.is_finite()) {
                return Err(SolveError::NonFinite {
                    time_s: t - model.t_shift_s,
                    step: steps,
                });
            }
        }
        if !converged {
            return Err(fail(MAX_ITERATIONS, residual));
        }
        u.copy_from(&uu);
        vel.copy_from(&vv);
        acc.copy_from(&a);
        safety.step(h, &loads, &fc);
        rec.observe(model, t, u.as_slice(), acc.as_slice(), &fc, step.is_nominal)?;
        schedule.advance(&step);
    }
    safety.finish(rec);
    Ok(steps)
}
