//! Newmark-β time integration of the coupled system M(t) ü + C(t) u̇ + K(t) u = F(t).
//!
//! Acceleration form, matrices at the end of the step: with predictors
//! ũ = u + h u̇ + h²(½ − β) ü, ũ̇ = u̇ + h(1 − γ) ü, solve
//! (M + γh C + βh² K) ü₁ = F − C ũ̇ − K ũ, then u₁ = ũ + βh² ü₁, u̇₁ = ũ̇ + γh ü₁.
//!
//! A step that would straddle an *event* (a wheel entering or leaving the span, a wheel
//! crossing a defect edge) is split there; after the event the accelerations are restarted
//! from equilibrium M ü = F − C u̇ − K u with the configuration just after it, which keeps the
//! scheme second-order across the discontinuity of the wheel velocity (v·w′ at the supports)
//! and of r″ (defect edges). Outputs are recorded at the nominal steps t_n = nΔt.

use crate::error::SolveError;
use crate::model::kinematics::Kinematics;
use crate::model::track::Side;
use crate::model::Model;
use crate::numeric::simd::{Baseline, Lanes};
use crate::observe::response::Recorder;

/// A linear system of the step could not be solved (singular or non-finite pivot).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Singular;

/// The linear algebra of one step; the structured kernel (`crate::solve::structured`) is the production one,
/// [`crate::solve::monolithic::Monolithic`] the dense reference.
pub trait Kernel {
    /// Set the effective-matrix coefficients A = M + cc·C + ck·K. Err if a vehicle block is singular.
    fn set_coefficients(&mut self, model: &Model, cc: f64, ck: f64) -> Result<(), Singular>;
    /// b = F − C u̇ − K u at the configuration `kin`.
    fn rhs(&mut self, model: &Model, kin: &Kinematics, u: &[f64], ud: &[f64], b: &mut [f64]);
    /// Solve A a = b at the configuration of the last `rhs`. Err if singular.
    fn solve(
        &mut self,
        model: &Model,
        kin: &Kinematics,
        b: &[f64],
        a: &mut [f64],
    ) -> Result<(), Singular>;
    /// Contact forces of every wheel at the state (u, u̇, ü) the last `solve` produced.
    fn contact_forces(
        &mut self,
        model: &Model,
        kin: &Kinematics,
        u: &[f64],
        ud: &[f64],
        a: &[f64],
        out: &mut [f64],
    ) {
        crate::observe::response::contact_forces_from_state(model, kin, u, ud, a, out);
    }
}

/// Integrate one passage with `kernel`, feeding every step to `rec`.
pub fn integrate<K: Kernel>(
    model: &Model,
    kernel: &mut K,
    rec: &mut Recorder,
) -> Result<usize, SolveError> {
    integrate_with(model, kernel, rec, Baseline::default())
}

/// The error of a singular step at simulation time t.
fn singular(model: &Model, t: f64, step: usize) -> SolveError {
    SolveError::Singular {
        time_s: t - model.t_shift_s,
        step,
    }
}

/// Accelerations from equilibrium M ü = F − C u̇ − K u at t, just after any event there
/// (zero for a train at rest off the span).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn equilibrate<K: Kernel, L: Lanes>(
    lanes: L,
    model: &Model,
    kernel: &mut K,
    kin: &mut Kinematics,
    t: f64,
    step: usize,
    (u, ud): (&[f64], &[f64]),
    a: &mut [f64],
    b: &mut [f64],
) -> Result<(), SolveError> {
    kin.update_with(lanes, model, t, Side::Right);
    kernel
        .set_coefficients(model, 0.0, 0.0)
        .map_err(|_| singular(model, t, step))?;
    kernel.rhs(model, kin, u, ud, b);
    kernel
        .solve(model, kin, b, a)
        .map_err(|_| singular(model, t, step))
}

/// One step of a passage's schedule.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step {
    /// The time at the end of the step (simulation time) and the step size \[s\].
    pub t_next: f64,
    pub h: f64,
    /// The step ends at an event (restart from equilibrium after it) / at a nominal time.
    pub is_event: bool,
    pub is_nominal: bool,
}

/// The steps of a passage: nominal steps of Δt to the end, split at every event, one step of the
/// nominal size again once a nominal time is reached (shared by the one-job and the batched
/// loops, so that both take the same steps).
pub(crate) struct Schedule {
    t: f64,
    k_nom: usize,
    at_nominal: bool,
    ev: usize,
}

impl Schedule {
    pub(crate) fn new() -> Schedule {
        Schedule {
            t: 0.0,
            k_nom: 0,
            at_nominal: true,
            ev: 0,
        }
    }

    /// The next step, or None at the end of the passage.
    #[inline(always)]
    pub(crate) fn next(&mut self, model: &Model) -> Option<Step> {
        self.next_in(model.solver.dt_s, model.t_end_s, &model.events_s)
    }

    /// The next step of nominal steps `dt` to `t_end`, split at the sorted `events`.
    #[inline(always)]
    pub(crate) fn next_in(&mut self, dt: f64, t_end: f64, events: &[f64]) -> Option<Step> {
        let snap = 1e-6 * dt;
        if self.t >= t_end - snap {
            return None;
        }
        while self.ev < events.len() && events[self.ev] <= self.t + snap {
            self.ev += 1;
        }
        let t_nom = (((self.k_nom + 1) as f64) * dt).min(t_end);
        let (t_next, is_event, is_nominal) = match events.get(self.ev) {
            Some(&te) if te < t_nom - snap => (te, true, false),
            Some(&te) if te <= t_nom + snap => (t_nom, true, true),
            _ => (t_nom, false, true),
        };
        let h = if self.at_nominal && is_nominal && t_nom < t_end {
            dt
        } else {
            t_next - self.t
        };
        Some(Step {
            t_next,
            h,
            is_event,
            is_nominal,
        })
    }

    /// The step was taken.
    #[inline(always)]
    pub(crate) fn advance(&mut self, step: &Step) {
        self.t = step.t_next;
        if step.is_nominal {
            self.k_nom += 1;
        }
        self.at_nominal = step.is_nominal;
    }
}

/// [`integrate`] with the kinematics and the recorder on `lanes`.
#[inline(always)]
pub(crate) fn integrate_with<K: Kernel, L: Lanes>(
    model: &Model,
    kernel: &mut K,
    rec: &mut Recorder,
    lanes: L,
) -> Result<usize, SolveError> {
    let nd = model.dofs();
    let spec = &model.solver;
    let (beta, gamma) = (spec.newmark_beta, spec.newmark_gamma);
    let mut u = vec![0.0; nd];
    let mut ud = vec![0.0; nd];
    let mut a = vec![0.0; nd];
    let mut ut = vec![0.0; nd];
    let mut vt = vec![0.0; nd];
    let mut b = vec![0.0; nd];
    let mut kin = Kinematics::new(model);
    let mut contact = vec![0.0; model.train.wheels.len()];

    equilibrate(
        lanes,
        model,
        kernel,
        &mut kin,
        0.0,
        0,
        (&u, &ud),
        &mut a,
        &mut b,
    )?;
    kernel.contact_forces(model, &kin, &u, &ud, &a, &mut contact);
    rec.observe_with(lanes, model, 0.0, &u, &a, &contact, true)?;

    let mut schedule = Schedule::new();
    let mut steps = 0;
    while let Some(step) = schedule.next(model) {
        let Step {
            t_next,
            h,
            is_event,
            is_nominal,
        } = step;
        kernel
            .set_coefficients(model, gamma * h, beta * h * h)
            .map_err(|_| singular(model, t_next, steps))?;
        let c1 = h * h * (0.5 - beta);
        let c2 = h * (1.0 - gamma);
        for i in 0..nd {
            ut[i] = u[i] + h * ud[i] + c1 * a[i];
            vt[i] = ud[i] + c2 * a[i];
        }
        kin.update_with(lanes, model, t_next, Side::Left);
        kernel.rhs(model, &kin, &ut, &vt, &mut b);
        kernel
            .solve(model, &kin, &b, &mut a)
            .map_err(|_| singular(model, t_next, steps))?;
        let (bh2, gh) = (beta * h * h, gamma * h);
        let mut finite = true;
        for i in 0..nd {
            u[i] = ut[i] + bh2 * a[i];
            ud[i] = vt[i] + gh * a[i];
            finite &= a[i].is_finite();
        }
        steps += 1;
        if !finite {
            return Err(SolveError::NonFinite {
                time_s: t_next - model.t_shift_s,
                step: steps,
            });
        }
        kernel.contact_forces(model, &kin, &u, &ud, &a, &mut contact);
        rec.observe_with(lanes, model, t_next, &u, &a, &contact, is_nominal)?;
        schedule.advance(&step);
        let t = t_next;
        if is_event {
            equilibrate(
                lanes,
                model,
                kernel,
                &mut kin,
                t,
                steps,
                (&u, &ud),
                &mut a,
                &mut b,
            )?;
            kernel.contact_forces(model, &kin, &u, &ud, &a, &mut contact);
            rec.observe_with(lanes, model, t, &u, &a, &contact, false)?;
        }
    }
    Ok(steps)
}
