//! The exact modal solver: a passage of moving forces with each mode advanced exactly.
//!
//! Forces without inertia leave the modes uncoupled:
//! M_j q̈_j + 2ζ_j ω_j M_j q̇_j + ω_j² M_j q_j = F_j(t), F_j(t) = Σ_k P_k φ_j(x_k(t)) over the
//! axles on the bridge. Between two events (an axle crossing a support) F_j is smooth, and the
//! solver steps to every event. Within a step each mode moves exactly — its state at the end of
//! a step of length h is z(h) = z_p(h) + Φ(h) (z₀ − z_p(0)), with z = (q, q̇), Φ(h) the free
//! damped motion and z_p a particular solution of the step's force:
//!
//! * on sine modes (a simply supported span, alone or in a series), φ_j = sin k_j ξ, the force
//!   of the axles on the span is exactly F_j(τ) = f cos Ω_j τ + g sin Ω_j τ with Ω_j = k_j v,
//!   f = Σ P φ_j(x) and g = Σ P φ′_j(x)/k_j at the step's start: the step is exact to round-off
//!   whatever its length, and the particular solution is Re[X e^{iΩτ}],
//!   X = (f − i g)/(M (ω² − Ω² + 2iζωΩ));
//! * on other modes (a continuous deck; and an undamped sine mode in exact resonance, Ω = ω,
//!   which has no harmonic particular solution), F_j is taken as the cubic Hermite
//!   interpolant of its values and rates at the ends of each sub-step (Ḟ_j = v Σ P φ′_j, from
//!   the same shape evaluation), with the exact particular solution of a cubic force
//!   a₀ + a₁τ + a₂τ² + a₃τ³ (per unit modal mass): q_p = c₀ + c₁τ + c₂τ² + c₃τ³,
//!   c₃ = a₃/ω², c₂ = (a₂ − 6ζω c₃)/ω², c₁ = (a₁ − 4ζω c₂ − 6c₃)/ω²,
//!   c₀ = (a₀ − 2ζω c₁ − 2c₂)/ω². The error of a cubic Hermite interpolant over a sub-step of
//!   length h is at most h⁴/384 · max|F⁗|; a mode's force varies along the deck no faster
//!   than its shape, with wavenumber β_j = (ω_j² m/EI)^¼, so the relative error is at most
//!   (v h β_max)⁴/384, and the sub-steps are cut so that it stays below
//!   [`FORCE_TOLERANCE`]. (A linear interpolant, the recurrence CALDINTAV and BeamDyn use,
//!   would need (v h β)²/8 below the same tolerance: about 150 times as many sub-steps at
//!   1e-8.)
//!
//! The outputs are the one-job recorder's, observed at the nominal times nΔt and at every
//! event, from q and q̈ = F/M − 2ζω q̇ − ω² q (F continuous at the supports, where φ = 0). The
//! static (mode-acceleration) correction adds to every displacement output (mid-span
//! deflections, end rotations) the part of the static response the kept modes miss: the exact
//! static value of the axles on the bridge (from the Euler–Bernoulli influence lines, by
//! Maxwell–Betti reciprocity from one static solve per output) less the same modes' static
//! value Σ_j φ_j(a) F_j/(M_j ω_j²).

use nalgebra::Complex;

use crate::error::SolveError;
use crate::model::kinematics::Kinematics;
use crate::model::statics::InfluenceLines;
use crate::model::track::{inside, Side};
use crate::model::Model;
use crate::observe::response::forces::ForceObs;
use crate::observe::response::Recorder;
use crate::solve::newmark::Schedule;

/// The largest relative error (v h β)⁴/384 of the cubic force of a sub-step on modes that are
/// not sines: one part in 10⁸ of the force of the highest mode.
pub const FORCE_TOLERANCE: f64 = 1e-8;

/// The free damped motion over h: Φ(h) (q, q̇) ↦ (q(h), q̇(h)).
fn free_motion(omega: f64, zeta: f64, h: f64) -> [[f64; 2]; 2] {
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    let e = (-zeta * omega * h).exp();
    let (s, c) = (wd * h).sin_cos();
    // sin(ω_d h)/ω_d, continuous as ω_d → 0
    let s_wd = if wd * h > 1e-8 { s / wd } else { h };
    [
        [e * (c + zeta * omega * s_wd), e * s_wd],
        [-e * omega * omega * s_wd, e * (c - zeta * omega * s_wd)],
    ]
}

fn apply(m: &[[f64; 2]; 2], z: [f64; 2]) -> [f64; 2] {
    [
        m[0][0] * z[0] + m[0][1] * z[1],
        m[1][0] * z[0] + m[1][1] * z[1],
    ]
}

/// One mode's exact step over h under the cubic Hermite force with values f₀, f₁ and rates
/// ḟ₀, ḟ₁ at the ends, with the free motion `free` = Φ(h) of the mode.
#[allow(clippy::too_many_arguments)]
#[inline]
fn cubic_step(
    omega: f64,
    zeta: f64,
    mass: f64,
    h: f64,
    free: &[[f64; 2]; 2],
    z: [f64; 2],
    (f0, df0): (f64, f64),
    (f1, df1): (f64, f64),
) -> [f64; 2] {
    // the force per unit modal mass as a₀ + a₁τ + a₂τ² + a₃τ³
    let (a0, a1) = (f0 / mass, df0 / mass);
    let slope = (f1 - f0) / (h * mass);
    let a2 = (3.0 * slope - 2.0 * a1 - df1 / mass) / h;
    let a3 = (a1 + df1 / mass - 2.0 * slope) / (h * h);
    let (w2, tz) = (omega * omega, 2.0 * zeta * omega);
    let c3 = a3 / w2;
    let c2 = (a2 - 3.0 * tz * c3) / w2;
    let c1 = (a1 - 2.0 * tz * c2 - 6.0 * c3) / w2;
    let c0 = (a0 - tz * c1 - 2.0 * c2) / w2;
    let zp_h = [
        c0 + h * (c1 + h * (c2 + h * c3)),
        c1 + h * (2.0 * c2 + 3.0 * h * c3),
    ];
    let d = apply(free, [z[0] - c0, z[1] - c1]);
    [zp_h[0] + d[0], zp_h[1] + d[1]]
}

/// The static correction of the displacement outputs (or none), and the observation through it.
struct Correction {
    lines: Option<InfluenceLines>,
    /// Output i's modal row over M_j ω_j²: the kept modes' static value is Σ_j rows[i][j] F_j.
    rows: Vec<Vec<f64>>,
    exact: Vec<f64>,
    corr: Vec<f64>,
    contact: Vec<f64>,
    /// The moments, shears and reactions (`solver.force_outputs`).
    forces: Option<ForceObs>,
}

impl Correction {
    fn new(model: &Model, rec: &mut Recorder) -> Correction {
        let br = &model.bridge;
        let n = model.modes();
        let outputs = rec.displacement_outputs();
        let lines = model
            .solver
            .static_correction
            .then(|| InfluenceLines::new(br, &outputs));
        let mut rows = vec![vec![0.0; n]; outputs.len()];
        if lines.is_some() {
            let (mut unit, mut col) = (vec![0.0; n], vec![0.0; outputs.len()]);
            for j in 0..n {
                unit.fill(0.0);
                unit[j] = 1.0;
                rec.displacements(&unit, &mut col);
                for (row, c) in rows.iter_mut().zip(&col) {
                    row[j] = c / (br.modal_mass_kg[j] * br.omega[j] * br.omega[j]);
                }
            }
        }
        Correction {
            lines,
            rows,
            exact: vec![0.0; outputs.len()],
            corr: vec![0.0; outputs.len()],
            contact: model.train.wheels.iter().map(|w| w.static_load_n).collect(),
            forces: model.solver.force_outputs.then(|| ForceObs::new(model)),
        }
    }

    /// Hand the force peaks to the recorder's summary.
    fn finish(self, rec: &mut Recorder) {
        if let Some(f) = self.forces {
            rec.summary.forces = f.into_peaks();
        }
    }

    /// Observe (q, q̈) at t, the modal forces `fe` of the `loads` (position, force) on the
    /// bridge.
    #[allow(clippy::too_many_arguments)]
    fn observe(
        &mut self,
        model: &Model,
        rec: &mut Recorder,
        t: f64,
        q: &[f64],
        qdd: &[f64],
        fe: &[f64],
        loads: &[(f64, f64)],
        nominal: bool,
    ) -> Result<(), SolveError> {
        if let Some(f) = &mut self.forces {
            f.observe(model, t - model.t_shift_s, q, fe, loads, None);
        }
        let Some(lines) = &self.lines else {
            return rec.observe(model, t, q, qdd, &self.contact, nominal);
        };
        lines.eval(loads, &mut self.exact);
        for ((c, e), row) in self.corr.iter_mut().zip(&self.exact).zip(&self.rows) {
            *c = e - row.iter().zip(fe).map(|(r, f)| r * f).sum::<f64>();
        }
        rec.observe_corrected(model, t, q, qdd, &self.contact, nominal, &self.corr)
    }
}

/// Integrate a passage of moving forces exactly, feeding every step to `rec`.
pub(crate) fn integrate(model: &Model, rec: &mut Recorder) -> Result<usize, SolveError> {
    rec.set_contact_constant();
    if model.bridge.has_sine_modes() {
        if let Some(steps) = integrate_sines(model, rec)? {
            return Ok(steps);
        }
    }
    integrate_steps(model, rec)
}

/// One sine mode's motion between two events in closed form: q = Im P + Re H with
/// P = X e^{iΩt} the harmonic part (X = c/(M(ω² − Ω² + 2iζωΩ)), F = Im(c e^{iΩt})) and
/// H = Z e^{λτ} the free part since the interval's start (λ = −ζω + iω_d); both phasors are
/// carried from sample to sample by their step factors.
#[derive(Debug, Clone, Copy)]
struct SineMode {
    zeta_omega: f64,
    wd: f64,
    /// Ω = k v.
    big: f64,
    lambda: Complex<f64>,
    lambda2: Complex<f64>,
    lambda3: Complex<f64>,
    /// 1/(M(ω² − Ω² + 2iζωΩ)).
    gain: Complex<f64>,
    inv_gain: Complex<f64>,
    /// e^{iΩΔt}, e^{λΔt} of the nominal step.
    step_p: Complex<f64>,
    step_h: Complex<f64>,
    p: Complex<f64>,
    h: Complex<f64>,
}

impl SineMode {
    /// None for an undamped mode in exact resonance (no harmonic particular solution).
    fn new(omega: f64, zeta: f64, mass: f64, big: f64, dt: f64) -> Option<SineMode> {
        let d = Complex::new(omega * omega - big * big, 2.0 * zeta * omega * big) * mass;
        if d.norm() <= 1e-12 * mass * omega * omega {
            return None;
        }
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let lambda = Complex::new(-zeta * omega, wd);
        Some(SineMode {
            zeta_omega: zeta * omega,
            wd,
            big,
            lambda,
            lambda2: lambda * lambda,
            lambda3: lambda * lambda * lambda,
            gain: Complex::new(1.0, 0.0) / d,
            inv_gain: d,
            step_p: Complex::new(0.0, big * dt).exp(),
            step_h: (lambda * dt).exp(),
            p: Complex::new(0.0, 0.0),
            h: Complex::new(0.0, 0.0),
        })
    }

    /// A new interval at t, where the force becomes Im(c e^{iΩt}), from the state (q, q̇).
    fn restart(&mut self, t: f64, c: Complex<f64>, q: f64, qd: f64) {
        self.p = c * self.gain * Complex::new(0.0, self.big * t).exp();
        let a = q - self.p.im;
        let b = (qd - self.big * self.p.re + self.zeta_omega * a) / self.wd;
        self.h = Complex::new(a, -b);
    }

    /// Advance by h (the nominal step when `nominal`).
    #[inline]
    fn advance(&mut self, h: f64, nominal: bool) {
        if nominal {
            self.p *= self.step_p;
            self.h *= self.step_h;
        } else {
            self.p *= Complex::new(0.0, self.big * h).exp();
            self.h *= (self.lambda * h).exp();
        }
    }

    /// This mode `s` after its last sample (the phasors moved, the sample kept).
    fn at(&self, s: f64) -> SineMode {
        let mut m = *self;
        m.p *= Complex::new(0.0, self.big * s).exp();
        m.h *= (self.lambda * s).exp();
        m
    }

    /// (q̇, q⃛): the rates of q and q̈.
    #[inline]
    fn rates(&self) -> (f64, f64) {
        let b3 = self.big * self.big * self.big;
        (
            self.big * self.p.re + (self.lambda * self.h).re,
            -b3 * self.p.re + (self.lambda3 * self.h).re,
        )
    }

    /// (q, q̇, q̈, F).
    #[inline]
    fn state(&self) -> (f64, f64, f64, f64) {
        let lh = self.lambda * self.h;
        let l2h = self.lambda2 * self.h;
        (
            self.p.im + self.h.re,
            self.big * self.p.re + lh.re,
            -self.big * self.big * self.p.im + l2h.re,
            (self.p * self.inv_gain).im,
        )
    }
}

/// [`integrate`] on sine modes: each mode in closed form between the support crossings,
/// sampled at the nominal instants and at every crossing. None when a mode has no harmonic
/// particular solution (undamped, in exact resonance).
fn integrate_sines(model: &Model, rec: &mut Recorder) -> Result<Option<usize>, SolveError> {
    let br = &model.bridge;
    let n = model.modes();
    let v = model.speed_m_s;
    let dt = model.solver.dt_s;
    let span_of: Vec<usize> = (0..n)
        .map(|j| {
            br.spans
                .iter()
                .position(|s| s.modes.contains(&j))
                .unwrap_or(0)
        })
        .collect();
    let Some(mut modes) = (0..n)
        .map(|j| {
            SineMode::new(
                br.omega[j],
                br.xi[j],
                br.modal_mass_kg[j],
                br.wavenumber[j] * v,
                dt,
            )
        })
        .collect::<Option<Vec<SineMode>>>()
    else {
        return Ok(None);
    };
    let wheels = &model.train.wheels;
    let events = model.support_events_s();
    let mut correction = Correction::new(model, rec);
    let (mut q, mut qd, mut qdd, mut fe) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // the wheels on the bridge in the current interval, with their span
    let mut on: Vec<(usize, usize)> = Vec::new();
    let mut loads: Vec<(f64, f64)> = Vec::new();
    let mut coef = vec![Complex::new(0.0, 0.0); n];

    // a new interval at t: the wheels on each span just after t, each mode's force coefficient
    // c_j = Σ P_k e^{iθ_kj}, θ_kj = k_j (x₀ − d_k − x_s), and the modes restarted from (q, q̇)
    let restart = |t: f64,
                   on: &mut Vec<(usize, usize)>,
                   coef: &mut [Complex<f64>],
                   modes: &mut [SineMode],
                   q: &[f64],
                   qd: &[f64]| {
        on.clear();
        for k in 0..wheels.len() {
            let x = model.wheel_x(k, t);
            if let Some(s) = br
                .spans
                .iter()
                .position(|sp| inside(x, sp.start_m, sp.end_m(), Side::Right))
            {
                on.push((k, s));
            }
        }
        for (j, c) in coef.iter_mut().enumerate() {
            let sp = &br.spans[span_of[j]];
            *c = Complex::new(0.0, 0.0);
            for &(k, s) in on.iter() {
                if s == span_of[j] {
                    let theta =
                        br.wavenumber[j] * (model.x_front0_m - wheels[k].offset_m - sp.start_m);
                    *c += Complex::new(0.0, theta).exp() * wheels[k].static_load_n;
                }
            }
        }
        for (j, m) in modes.iter_mut().enumerate() {
            m.restart(t, coef[j], q[j], qd[j]);
        }
    };
    let sample = |t: f64,
                  on: &[(usize, usize)],
                  modes: &[SineMode],
                  q: &mut [f64],
                  qd: &mut [f64],
                  qdd: &mut [f64],
                  fe: &mut [f64],
                  loads: &mut Vec<(f64, f64)>| {
        for (j, m) in modes.iter().enumerate() {
            (q[j], qd[j], qdd[j], fe[j]) = m.state();
        }
        loads.clear();
        loads.extend(
            on.iter()
                .map(|&(k, _)| (model.wheel_x(k, t), wheels[k].static_load_n)),
        );
    };

    // the crests between the samples: every output's value and rate at each sample (the
    // recorder's projections of (q, q̈) and of (q̇, q⃛)); where a rate changes sign near the
    // output's largest value so far, the crest is found inside the step and observed too
    let np = rec.projections();
    let (mut val, mut rate) = (vec![0.0; np], vec![0.0; np]);
    let (mut val0, mut rate0) = (vec![0.0; np], vec![0.0; np]);
    let mut largest = vec![0.0f64; np];
    let (mut qd_s, mut jerk) = (vec![0.0; n], vec![0.0; n]);
    let band = crest_band(model, dt);
    // each output's rows over q and over q̈ (the projections are linear in both): output i
    // = rows_q[i]·q + rows_a[i]·q̈
    let (mut rows_q, mut rows_a) = (vec![0.0; np * n], vec![0.0; np * n]);
    {
        let (mut unit, zero, mut col) = (vec![0.0; n], vec![0.0; n], vec![0.0; np]);
        for j in 0..n {
            unit.fill(0.0);
            unit[j] = 1.0;
            rec.project_plain(&unit, &zero, &mut col);
            for i in 0..np {
                rows_q[i * n + j] = col[i];
            }
            rec.project_plain(&zero, &unit, &mut col);
            for i in 0..np {
                rows_a[i * n + j] = col[i];
            }
        }
    }
    // every output's value at a sample (q, q̈ as sampled) and, when asked, its rate
    let values = |modes: &[SineMode],
                  q: &[f64],
                  qdd: &[f64],
                  qd: &mut [f64],
                  jerk: &mut [f64],
                  val: &mut [f64],
                  rate: Option<&mut [f64]>| {
        let dot2 = |i: usize, x: &[f64], y: &[f64]| -> f64 {
            let (rq, ra) = (&rows_q[i * n..(i + 1) * n], &rows_a[i * n..(i + 1) * n]);
            (0..n).map(|j| rq[j] * x[j] + ra[j] * y[j]).sum()
        };
        for (i, v) in val.iter_mut().enumerate() {
            *v = dot2(i, q, qdd);
        }
        if let Some(rate) = rate {
            for (j, m) in modes.iter().enumerate() {
                (qd[j], jerk[j]) = m.rates();
            }
            for (i, r) in rate.iter_mut().enumerate() {
                *r = dot2(i, qd, jerk);
            }
        }
    };
    // scratch of the refinement
    let (mut qc, mut qdc, mut qddc, mut fec) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut lc: Vec<(f64, f64)> = Vec::new();
    let mut inside: Vec<SineMode> = modes.clone();

    // two passes over the same samples: the first finds each output's largest sampled value,
    // the second observes and refines the crests within `crest_band` of it
    let mut steps = 0;
    for pass in 0..2 {
        let record = pass == 1;
        q.fill(0.0);
        qd.fill(0.0);
        restart(0.0, &mut on, &mut coef, &mut modes, &q, &qd);
        sample(
            0.0, &on, &modes, &mut q, &mut qd, &mut qdd, &mut fe, &mut loads,
        );
        if record {
            correction.observe(model, rec, 0.0, &q, &qdd, &fe, &loads, true)?;
        }
        {
            values(
                &modes,
                &q,
                &qdd,
                &mut qd_s,
                &mut jerk,
                &mut val0,
                record.then_some(&mut rate0[..]),
            );
        }
        let mut schedule = Schedule::new();
        steps = 0;
        let mut t_prev = 0.0;
        let mut before = modes.clone();
        while let Some(step) = schedule.next_in(dt, model.t_end_s, &events) {
            let nominal_h = step.h == dt;
            before.copy_from_slice(&modes);
            for m in modes.iter_mut() {
                m.advance(step.h, nominal_h);
            }
            let t = step.t_next;
            sample(
                t, &on, &modes, &mut q, &mut qd, &mut qdd, &mut fe, &mut loads,
            );
            steps += 1;
            if !q.iter().chain(&qdd).all(|x| x.is_finite()) {
                return Err(SolveError::NonFinite {
                    time_s: t - model.t_shift_s,
                    step: steps,
                });
            }
            if record {
                correction.observe(model, rec, t, &q, &qdd, &fe, &loads, step.is_nominal)?;
            }
            {
                values(
                    &modes,
                    &q,
                    &qdd,
                    &mut qd_s,
                    &mut jerk,
                    &mut val,
                    record.then_some(&mut rate[..]),
                );
            }
            for i in 0..np {
                if !record {
                    largest[i] = largest[i].max(val[i].abs()).max(val0[i].abs());
                    continue;
                }
                let crest = rate0[i] * rate[i] < 0.0
                    && val0[i].abs().max(val[i].abs()) >= band * largest[i];
                if !crest {
                    continue;
                }
                // the rate's root in (0, h) by the Illinois variant of regula falsi
                // output i's rate alone: its rows over (q̇, q⃛)
                let (row_q, row_a) = (&rows_q[i * n..(i + 1) * n], &rows_a[i * n..(i + 1) * n]);
                let rate_at = |s: f64| {
                    let mut r = 0.0;
                    for (j, m) in before.iter().enumerate() {
                        let (qd1, jerk1) = m.at(s).rates();
                        r += row_q[j] * qd1 + row_a[j] * jerk1;
                    }
                    r
                };
                let (mut a, mut b, mut fa, mut fb) = (0.0, step.h, rate0[i], rate[i]);
                let mut side = 0i8;
                let mut s_star = 0.5 * step.h;
                for _ in 0..60 {
                    s_star = (fa * b - fb * a) / (fa - fb);
                    let fs = rate_at(s_star);
                    if fs * fb > 0.0 {
                        (b, fb) = (s_star, fs);
                        if side == -1 {
                            fa *= 0.5;
                        }
                        side = -1;
                    } else if fa * fs > 0.0 {
                        (a, fa) = (s_star, fs);
                        if side == 1 {
                            fb *= 0.5;
                        }
                        side = 1;
                    } else {
                        break;
                    }
                    if b - a < 1e-12 * step.h {
                        break;
                    }
                }
                for (m, b) in inside.iter_mut().zip(&before) {
                    *m = b.at(s_star);
                }
                sample(
                    t_prev + s_star,
                    &on,
                    &inside,
                    &mut qc,
                    &mut qdc,
                    &mut qddc,
                    &mut fec,
                    &mut lc,
                );
                correction.observe(model, rec, t_prev + s_star, &qc, &qddc, &fec, &lc, false)?;
            }
            std::mem::swap(&mut val, &mut val0);
            std::mem::swap(&mut rate, &mut rate0);
            schedule.advance(&step);
            t_prev = t;
            if step.is_event {
                restart(t, &mut on, &mut coef, &mut modes, &q, &qd);
                // the rates after the crossing (the force's slope changes there)
                values(
                    &modes,
                    &q,
                    &qdd,
                    &mut qd_s,
                    &mut jerk,
                    &mut val0,
                    record.then_some(&mut rate0[..]),
                );
            }
        }
    }
    correction.finish(rec);
    Ok(Some(steps))
}

/// The share of an output's largest sampled value above which a crest between two samples is
/// refined: a crest of a component sampled S times a period is seen at ≥ cos(π/S) of its height,
/// so a crest that could carry the maximum is sampled at ≥ cos(π/S) of the largest sample; S is
/// that of the fastest component (the highest mode or the fastest force), and 5 % is kept in
/// hand. Below two samples a period every sign change is refined.
fn crest_band(model: &Model, dt: f64) -> f64 {
    let br = &model.bridge;
    let fastest = (0..br.modes())
        .map(|j| {
            let wd = br.omega[j] * (1.0 - br.xi[j] * br.xi[j]).sqrt();
            wd.max(br.wavenumber[j] * model.speed_m_s)
        })
        .fold(0.0, f64::max);
    let samples = 2.0 * std::f64::consts::PI / (fastest * dt);
    if samples >= 2.0 {
        0.95 * (std::f64::consts::PI / samples).cos()
    } else {
        0.0
    }
}

/// [`integrate`] step by step, the modal force linear over each sub-step (continuous decks;
/// an undamped sine mode in exact resonance).
fn integrate_steps(model: &Model, rec: &mut Recorder) -> Result<usize, SolveError> {
    let br = &model.bridge;
    let n = model.modes();
    let v = model.speed_m_s;
    let dt = model.solver.dt_s;
    let (omega, zeta, mass) = (&br.omega, &br.xi, &br.modal_mass_kg);
    let loads: Vec<f64> = model.train.wheels.iter().map(|w| w.static_load_n).collect();
    // the sub-steps: (v h β_max)⁴/384 ≤ FORCE_TOLERANCE, β = (ω² m/EI)^¼ of the highest mode
    // on the softest span
    let omega_max = omega.iter().fold(0.0f64, |m, &w| m.max(w));
    let beta = br
        .spans
        .iter()
        .map(|s| (omega_max * omega_max * s.mass_per_length_kg_m / s.ei_n_m2).powf(0.25))
        .fold(0.0, f64::max);
    let max_advance_m = (384.0 * FORCE_TOLERANCE).powf(0.25) / beta;
    let events = model.support_events_s();
    let mut correction = Correction::new(model, rec);

    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let (mut f, mut f_end) = (vec![0.0; n], vec![0.0; n]);
    let (mut df, mut df_end) = (vec![0.0; n], vec![0.0; n]);
    let mut kin = Kinematics::new(model);
    let mut on_loads: Vec<(f64, f64)> = Vec::new();
    // Φ(h) of every mode for the last sub-step length (the nominal one, mostly)
    let mut free: (f64, Vec<[[f64; 2]; 2]>) = (f64::NAN, vec![[[0.0; 2]; 2]; n]);

    // the modal forces of the axles on the bridge at t on `side`, and their rates
    let forces = |kin: &mut Kinematics, t: f64, side: Side, f: &mut [f64], df: &mut [f64]| {
        kin.update(model, t, side);
        f.fill(0.0);
        df.fill(0.0);
        for (slot, &k) in kin.on.iter().enumerate() {
            for ((fj, dfj), (phi, dphi)) in f
                .iter_mut()
                .zip(df.iter_mut())
                .zip(kin.phi(slot).iter().zip(kin.dphi(slot)))
            {
                *fj += loads[k] * phi;
                *dfj += loads[k] * v * dphi;
            }
        }
    };
    // the observation at t of (q, q̇) under the modal force `fe` of the axles on the bridge
    let mut observe = |rec: &mut Recorder,
                       kin: &Kinematics,
                       t: f64,
                       q: &[f64],
                       qd: &[f64],
                       fe: &[f64],
                       qdd: &mut [f64],
                       nominal: bool|
     -> Result<(), SolveError> {
        for j in 0..n {
            qdd[j] =
                fe[j] / mass[j] - 2.0 * zeta[j] * omega[j] * qd[j] - omega[j] * omega[j] * q[j];
        }
        on_loads.clear();
        on_loads.extend(kin.on.iter().map(|&k| (kin.x[k], loads[k])));
        correction.observe(model, rec, t, q, qdd, fe, &on_loads, nominal)
    };

    forces(&mut kin, 0.0, Side::Right, &mut f, &mut df);
    observe(rec, &kin, 0.0, &q, &qd, &f, &mut qdd, true)?;
    let mut schedule = Schedule::new();
    let mut steps = 0;
    let mut t = 0.0;
    // the forces at the step's start are those at the last step's end unless an axle crossed
    // a support there (then the configuration after it)
    let mut fresh = true;
    while let Some(step) = schedule.next_in(dt, model.t_end_s, &events) {
        let h = step.h;
        if !fresh {
            forces(&mut kin, t, Side::Right, &mut f, &mut df);
        }
        let parts = ((v * h / max_advance_m).ceil() as usize).max(1);
        let hs = h / parts as f64;
        if hs != free.0 {
            free.0 = hs;
            for (m, j) in free.1.iter_mut().zip(0..n) {
                *m = free_motion(omega[j], zeta[j], hs);
            }
        }
        for p in 1..=parts {
            let t1 = if p == parts {
                step.t_next
            } else {
                t + p as f64 * hs
            };
            forces(&mut kin, t1, Side::Left, &mut f_end, &mut df_end);
            for j in 0..n {
                let z = cubic_step(
                    omega[j],
                    zeta[j],
                    mass[j],
                    hs,
                    &free.1[j],
                    [q[j], qd[j]],
                    (f[j], df[j]),
                    (f_end[j], df_end[j]),
                );
                (q[j], qd[j]) = (z[0], z[1]);
            }
            f.copy_from_slice(&f_end);
            df.copy_from_slice(&df_end);
        }
        steps += 1;
        if !q.iter().chain(&qd).all(|x| x.is_finite()) {
            return Err(SolveError::NonFinite {
                time_s: step.t_next - model.t_shift_s,
                step: steps,
            });
        }
        observe(
            rec,
            &kin,
            step.t_next,
            &q,
            &qd,
            &f_end,
            &mut qdd,
            step.is_nominal,
        )?;
        schedule.advance(&step);
        t = step.t_next;
        fresh = !step.is_event;
    }
    correction.finish(rec);
    Ok(steps)
}
