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
//!   interpolant of its values and rates at the ends of each sub-step (Ḟ_j = v F′_j), read
//!   from the train's load table ([`ModalLoad`]: F_j(s) and F′_j(s) = Σ P φ′_j along the front
//!   axle's position s, cubic Hermite between nodes at most the sub-step apart, built once for
//!   a train on a deck and shared by every speed through a [`LoadCache`]), with the exact
//!   particular solution of a cubic force
//!   a₀ + a₁τ + a₂τ² + a₃τ³ (per unit modal mass): q_p = c₀ + c₁τ + c₂τ² + c₃τ³,
//!   c₃ = a₃/ω², c₂ = (a₂ − 6ζω c₃)/ω², c₁ = (a₁ − 4ζω c₂ − 6c₃)/ω²,
//!   c₀ = (a₀ − 2ζω c₁ − 2c₂)/ω². The error of a cubic Hermite interpolant over a sub-step of
//!   length h is at most h⁴/384 · max|F⁗|; a mode's force varies along the deck no faster
//!   than its shape, with wavenumber β_j = (ω_j² m/EI)^¼, so the relative error is at most
//!   (v h β_max)⁴/384, and the sub-steps are cut so that it stays below
//!   [`FORCE_TOLERANCE`]; the load table's own interpolation (nodes as far apart, the same
//!   bound) adds as much again at most, so the force is within about twice that tolerance
//!   (2.2e-8 of the peak acceleration against extrapolated Newmark). (A linear interpolant, the recurrence CALDINTAV and BeamDyn use,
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

use crate::error::SolveError;
use crate::model::statics::InfluenceLines;
use crate::model::track::{inside, Side};
use crate::model::Model;
use crate::observe::response::forces::ForceObs;
use crate::observe::response::Recorder;
mod crest;
mod load_table;
mod sines;

use crate::solve::newmark::Schedule;

pub use load_table::{LoadCache, ModalLoad};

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

/// Integrate a passage of moving forces exactly, feeding every step to `rec`; the load table
/// of a deck whose modes are not sines from `loads` when given (shared by the passages of a
/// study), else built for this passage.
pub(crate) fn integrate(
    model: &Model,
    rec: &mut Recorder,
    loads: Option<&LoadCache>,
) -> Result<usize, SolveError> {
    rec.set_contact_constant();
    if model.bridge.has_sine_modes() {
        if let Some(steps) = sines::integrate_sines(model, rec)? {
            return Ok(steps);
        }
    }
    let spacing = max_advance_m(model);
    match loads {
        Some(cache) => integrate_on(model, rec, &cache.get(model, spacing)),
        None => integrate_on(model, rec, &ModalLoad::new(model, spacing)),
    }
}

/// The sub-step along the deck: (Δs β_max)⁴/384 ≤ [`FORCE_TOLERANCE`], β = (ω² m/EI)^¼ of
/// the highest mode on the softest span.
pub fn max_advance_m(model: &Model) -> f64 {
    let br = &model.bridge;
    let omega_max = br.omega.iter().fold(0.0f64, |m, &w| m.max(w));
    let beta = br
        .spans
        .iter()
        .map(|s| (omega_max * omega_max * s.mass_per_length_kg_m / s.ei_n_m2).powf(0.25))
        .fold(0.0, f64::max);
    (384.0 * FORCE_TOLERANCE).powf(0.25) / beta
}

/// [`integrate`] on a given load table (continuous decks; an undamped sine mode in exact
/// resonance) (the same train on the same deck at any speed):
/// the nominal steps, cut at every support crossing, in equal sub-steps of at most the table's
/// node spacing in travel, the load's values and rates at their ends read from the table.
pub(crate) fn integrate_on(
    model: &Model,
    rec: &mut Recorder,
    load: &ModalLoad,
) -> Result<usize, SolveError> {
    let br = &model.bridge;
    let n = model.modes();
    let v = model.speed_m_s;
    let dt = model.solver.dt_s;
    let (omega, zeta, mass) = (&br.omega, &br.xi, &br.modal_mass_kg);
    let x0 = model.x_front0_m;
    let max_advance = max_advance_m(model);
    let events = model.support_events_s();
    let mut correction = Correction::new(model, rec);

    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let (mut f, mut f_end) = (vec![0.0; n], vec![0.0; n]);
    let (mut df, mut df_end) = (vec![0.0; n], vec![0.0; n]);
    let mut on_loads: Vec<(f64, f64)> = Vec::new();
    // Φ(h) of every mode for the last sub-step length (the nominal one, mostly)
    let mut free: (f64, Vec<[[f64; 2]; 2]>) = (f64::NAN, vec![[[0.0; 2]; 2]; n]);
    // the load's values and time rates at t, an axle on a support on `side` of it
    let mut hint = 0;
    let mut forces = |t: f64, side: Side, f: &mut [f64], df: &mut [f64]| {
        let s = x0 + v * t;
        let piece = load.piece_at(&mut hint, s, side);
        load.eval(piece, s, f, df);
        for d in df.iter_mut() {
            *d *= v;
        }
    };
    // the observation at t of (q, q̇) under the modal force `fe`, the axles on the deck on
    // `side` of a support
    let mut observe = |rec: &mut Recorder,
                       t: f64,
                       side: Side,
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
        for (k, w) in model.train.wheels.iter().enumerate() {
            let x = model.wheel_x(k, t);
            if inside(x, 0.0, br.length_m, side) {
                on_loads.push((x, w.static_load_n));
            }
        }
        correction.observe(model, rec, t, q, qdd, fe, &on_loads, nominal)
    };

    forces(0.0, Side::Right, &mut f, &mut df);
    observe(rec, 0.0, Side::Right, &q, &qd, &f, &mut qdd, true)?;
    let mut schedule = Schedule::new();
    let mut steps = 0;
    let mut t = 0.0;
    // the load at the step's start is that at the last step's end unless an axle crossed a
    // support there (then the configuration after it)
    let mut fresh = true;
    while let Some(step) = schedule.next_in(dt, model.t_end_s, &events) {
        let h = step.h;
        if !fresh {
            forces(t, Side::Right, &mut f, &mut df);
        }
        let parts = ((v * h / max_advance).ceil() as usize).max(1);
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
            forces(t1, Side::Left, &mut f_end, &mut df_end);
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
            step.t_next,
            Side::Left,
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
