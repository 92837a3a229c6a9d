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
//! * on other modes (a continuous deck), F_j is taken linear between the ends of each sub-step,
//!   with the particular solution of F = a + bτ: q_p = (a + bτ)/(Mω²) − 2ζb/(Mω³),
//!   q̇_p = b/(Mω²). The error of a linear interpolant over a sub-step of length h is at most
//!   (vh)²/8 · max|∂²F_j/∂x²| ≤ (v h β_j)²/8 · max|F_j|-scale, β_j the mode's largest
//!   wavenumber; the sub-steps are cut so that (v h β_max)²/8 ≤ [`FORCE_TOLERANCE`].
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
use crate::model::track::Side;
use crate::model::Model;
use crate::observe::response::Recorder;
use crate::solve::newmark::Schedule;

/// The largest relative error (v h β)²/8 of the linear force of a step on modes that are not
/// sines: one part in 10⁸ of the force of the highest mode.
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

/// One mode's exact step of length h under a harmonic force f cos Ωτ + g sin Ωτ:
/// z(h) = Φ z₀ + h_f f + h_g g.
#[derive(Debug, Clone, Copy)]
struct HarmonicStep {
    h: f64,
    free: [[f64; 2]; 2],
    unit_f: [f64; 2],
    unit_g: [f64; 2],
    /// cos Ωh, sin Ωh (the force at the step's end).
    rot: (f64, f64),
}

impl HarmonicStep {
    /// None when the force resonates with an undamped mode (Ω = ω, ζ = 0): no harmonic
    /// particular solution; the step is then taken as linear.
    fn new(omega: f64, zeta: f64, mass: f64, big_omega: f64, h: f64) -> Option<HarmonicStep> {
        let d = Complex::new(
            omega * omega - big_omega * big_omega,
            2.0 * zeta * omega * big_omega,
        ) * mass;
        if d.norm() <= 1e-12 * mass * omega * omega {
            return None;
        }
        let free = free_motion(omega, zeta, h);
        let (s, c) = (big_omega * h).sin_cos();
        let at = |x: Complex<f64>, e: Complex<f64>| -> [f64; 2] {
            let v = x * e;
            [v.re, (Complex::new(0.0, big_omega) * v).re]
        };
        let rot = Complex::new(c, s);
        let one = Complex::new(1.0, 0.0);
        let unit = |x: Complex<f64>| {
            let zp0 = at(x, one);
            let zph = at(x, rot);
            let back = apply(&free, zp0);
            [zph[0] - back[0], zph[1] - back[1]]
        };
        Some(HarmonicStep {
            h,
            free,
            unit_f: unit(one / d),
            unit_g: unit(Complex::new(0.0, -1.0) / d),
            rot: (c, s),
        })
    }

    #[inline]
    fn advance(&self, z: [f64; 2], f: f64, g: f64) -> ([f64; 2], f64) {
        let m = apply(&self.free, z);
        (
            [
                m[0] + self.unit_f[0] * f + self.unit_g[0] * g,
                m[1] + self.unit_f[1] * f + self.unit_g[1] * g,
            ],
            f * self.rot.0 + g * self.rot.1,
        )
    }
}

/// One mode's exact step under a force linear from f₀ to f₁ over h.
fn linear_step(
    omega: f64,
    zeta: f64,
    mass: f64,
    h: f64,
    z: [f64; 2],
    f0: f64,
    f1: f64,
) -> [f64; 2] {
    let k = mass * omega * omega;
    let b = (f1 - f0) / h;
    let shift = 2.0 * zeta * b / (mass * omega * omega * omega);
    let zp0 = [f0 / k - shift, b / k];
    let zph = [f1 / k - shift, b / k];
    let free = free_motion(omega, zeta, h);
    let d = apply(&free, [z[0] - zp0[0], z[1] - zp0[1]]);
    [zph[0] + d[0], zph[1] + d[1]]
}

/// How a mode is stepped.
enum ModeStepping {
    /// Sine modes: harmonic steps, the nominal step's coefficients kept.
    Harmonic(Vec<Option<HarmonicStep>>),
    /// Other modes: linear force over sub-steps of at most this length in x \[m\].
    Linear { max_advance_m: f64 },
}

/// Integrate a passage of moving forces exactly, feeding every step to `rec`.
pub(crate) fn integrate(model: &Model, rec: &mut Recorder) -> Result<usize, SolveError> {
    let br = &model.bridge;
    let n = model.modes();
    let v = model.speed_m_s;
    let dt = model.solver.dt_s;
    let (omega, zeta, mass) = (&br.omega, &br.xi, &br.modal_mass_kg);
    let loads: Vec<f64> = model.train.wheels.iter().map(|w| w.static_load_n).collect();
    let stepping = if br.has_sine_modes() {
        ModeStepping::Harmonic(
            (0..n)
                .map(|j| HarmonicStep::new(omega[j], zeta[j], mass[j], br.wavenumber[j] * v, dt))
                .collect(),
        )
    } else {
        // β_j = (ω_j² m/EI)^¼, the largest over the spans
        let beta = br
            .spans
            .iter()
            .map(|s| (omega[n - 1].powi(2) * s.mass_per_length_kg_m / s.ei_n_m2).powf(0.25))
            .fold(0.0, f64::max);
        ModeStepping::Linear {
            max_advance_m: (8.0 * FORCE_TOLERANCE).sqrt() / beta,
        }
    };
    let outputs = rec.displacement_outputs();
    let statics = model
        .solver
        .static_correction
        .then(|| InfluenceLines::new(&model.bridge, &outputs));
    let events = model.support_events_s();

    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let (mut f, mut g, mut f_end) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut kin = Kinematics::new(model);
    let mut on_loads: Vec<(f64, f64)> = Vec::new();
    let mut exact = vec![0.0; outputs.len()];
    let mut corr = vec![0.0; outputs.len()];
    // the outputs' modal rows c_ij (output i of a unit mode j), divided by M_j ω_j²: the kept
    // modes' static value of output i is Σ_j rows[i][j] F_j
    let mut rows = vec![vec![0.0; n]; outputs.len()];
    if statics.is_some() {
        let (mut unit, mut col) = (vec![0.0; n], vec![0.0; outputs.len()]);
        for j in 0..n {
            unit.fill(0.0);
            unit[j] = 1.0;
            rec.displacements(&unit, &mut col);
            for (row, c) in rows.iter_mut().zip(&col) {
                row[j] = c / (mass[j] * omega[j] * omega[j]);
            }
        }
    }

    // the modal forces (f, g) of the axles on the bridge at t on `side`
    let forces = |kin: &mut Kinematics, t: f64, side: Side, f: &mut [f64], g: &mut [f64]| {
        kin.update(model, t, side);
        f.fill(0.0);
        g.fill(0.0);
        for (slot, &k) in kin.on.iter().enumerate() {
            let p = loads[k];
            for (j, (fj, gj)) in f.iter_mut().zip(g.iter_mut()).enumerate() {
                *fj += p * kin.phi(slot)[j];
                let kw = br.wavenumber[j];
                if kw > 0.0 {
                    *gj += p * kin.dphi(slot)[j] / kw;
                }
            }
        }
    };
    // the observation at t of (q, q̇) under the modal force `fe` of the axles on the bridge
    let contact = loads.clone();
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
        if let Some(st) = &statics {
            on_loads.clear();
            on_loads.extend(kin.on.iter().map(|&k| (kin.x[k], loads[k])));
            st.eval(&on_loads, &mut exact);
            for ((c, e), row) in corr.iter_mut().zip(&exact).zip(&rows) {
                *c = e - row.iter().zip(fe).map(|(r, f)| r * f).sum::<f64>();
            }
            rec.observe_corrected(model, t, q, qdd, &contact, nominal, &corr)
        } else {
            rec.observe(model, t, q, qdd, &contact, nominal)
        }
    };

    forces(&mut kin, 0.0, Side::Right, &mut f, &mut g);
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
            forces(&mut kin, t, Side::Right, &mut f, &mut g);
        }
        match &stepping {
            ModeStepping::Harmonic(nominal) => {
                for j in 0..n {
                    let st = match nominal[j] {
                        Some(s) if s.h == h => Some(s),
                        _ => HarmonicStep::new(omega[j], zeta[j], mass[j], br.wavenumber[j] * v, h),
                    };
                    let (z, fe) = match st {
                        Some(st) => st.advance([q[j], qd[j]], f[j], g[j]),
                        None => {
                            // undamped resonance: the harmonic force, linear over the step
                            let (s, c) = (br.wavenumber[j] * v * h).sin_cos();
                            let fe = f[j] * c + g[j] * s;
                            (
                                linear_step(omega[j], zeta[j], mass[j], h, [q[j], qd[j]], f[j], fe),
                                fe,
                            )
                        }
                    };
                    (q[j], qd[j], f_end[j]) = (z[0], z[1], fe);
                }
                // the configuration at the step's end: the static correction's loads, and
                // the next step's forces
                forces(&mut kin, step.t_next, Side::Left, &mut f, &mut g);
            }
            ModeStepping::Linear { max_advance_m } => {
                let parts = ((v * h / max_advance_m).ceil() as usize).max(1);
                let hs = h / parts as f64;
                for p in 1..=parts {
                    let t1 = if p == parts {
                        step.t_next
                    } else {
                        t + p as f64 * hs
                    };
                    forces(&mut kin, t1, Side::Left, &mut f_end, &mut g);
                    for j in 0..n {
                        let z = linear_step(
                            omega[j],
                            zeta[j],
                            mass[j],
                            hs,
                            [q[j], qd[j]],
                            f[j],
                            f_end[j],
                        );
                        (q[j], qd[j]) = (z[0], z[1]);
                    }
                    f.copy_from_slice(&f_end);
                }
            }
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
    Ok(steps)
}
