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
//! The outputs are the one-job recorder's, from q and q̈ = F/M − 2ζω q̇ − ω² q (F continuous at
//! the supports, where φ = 0), each peak found between the samples (nΔt, or a few a Δt) by the crest search
//! (`crest.rs`) and observed at the instant it is attained (every sample too with a history). The
//! static (mode-acceleration) correction adds to every displacement output (mid-span
//! deflections, end rotations) the part of the static response the kept modes miss: the exact
//! static value of the axles on the bridge (from the Euler–Bernoulli influence lines, by
//! Maxwell–Betti reciprocity from one static solve per output) less the same modes' static
//! value Σ_j φ_j(a) F_j/(M_j ω_j²).

use crate::error::SolveError;
use crate::model::statics::InfluenceLines;
use crate::model::track::Side;
use crate::model::Model;
use crate::observe::response::forces::ForceObs;
use crate::observe::response::Recorder;
mod crest;
mod load_table;
mod sines;

use crate::numeric::simd;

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

/// A cubic force's sub-step of length h, per unit modal mass: the force's coefficients a
/// (a₀ + a₁τ + a₂τ² + a₃τ³, from its values f₀, f₁ and rates ḟ₀, ḟ₁ at the ends) and those c
/// of the particular solution q_p = c₀ + c₁τ + c₂τ² + c₃τ³.
#[inline]
fn cubic_parts(
    omega: f64,
    zeta: f64,
    mass: f64,
    h: f64,
    (f0, df0): (f64, f64),
    (f1, df1): (f64, f64),
) -> ([f64; 4], [f64; 4]) {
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
    ([a0, a1, a2, a3], [c0, c1, c2, c3])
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
    f0: (f64, f64),
    f1: (f64, f64),
) -> [f64; 2] {
    let (_, [c0, c1, c2, c3]) = cubic_parts(omega, zeta, mass, h, f0, f1);
    let zp_h = [
        c0 + h * (c1 + h * (c2 + h * c3)),
        c1 + h * (2.0 * c2 + 3.0 * h * c3),
    ];
    let d = apply(free, [z[0] - c0, z[1] - c1]);
    [zp_h[0] + d[0], zp_h[1] + d[1]]
}

/// The state r into a sub-step of length h of [`cubic_step`] (`free` = Φ(r)): (q, q̇, F, Ḟ).
#[allow(clippy::too_many_arguments)]
fn cubic_at(
    (omega, zeta, mass): (f64, f64, f64),
    h: f64,
    r: f64,
    free: &[[f64; 2]; 2],
    z: [f64; 2],
    f0: (f64, f64),
    f1: (f64, f64),
) -> [f64; 4] {
    let ([a0, a1, a2, a3], [c0, c1, c2, c3]) = cubic_parts(omega, zeta, mass, h, f0, f1);
    let zp = [
        c0 + r * (c1 + r * (c2 + r * c3)),
        c1 + r * (2.0 * c2 + 3.0 * r * c3),
    ];
    let d = apply(free, [z[0] - c0, z[1] - c1]);
    [
        zp[0] + d[0],
        zp[1] + d[1],
        mass * (a0 + r * (a1 + r * (a2 + r * a3))),
        mass * (a1 + r * (2.0 * a2 + 3.0 * r * a3)),
    ]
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

/// A step of length h in equal sub-steps of at most `max_advance` of travel at v: their count
/// and length (the pass and the crest search's re-run cut a step alike).
fn sub_steps(v: f64, h: f64, max_advance: f64) -> (usize, f64) {
    let parts = ((v * h / max_advance).ceil() as usize).max(1);
    (parts, h / parts as f64)
}

/// [`integrate`] on a given load table (continuous decks; an undamped sine mode in exact
/// resonance) (the same train on the same deck at any speed):
/// the nominal steps, cut at every support crossing (and, with force outputs, every section
/// crossing), in equal sub-steps of at most the table's node spacing in travel, the load's
/// values and rates at their ends read from the table; the peaks found between the samples by
/// the crest search ([`crest`]) on the sub-steps' exact solutions ([`CubicRates`]).
pub(crate) fn integrate_on(
    model: &Model,
    rec: &mut Recorder,
    load: &ModalLoad,
) -> Result<usize, SolveError> {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = simd::Avx::detect() {
        // SAFETY: the token proves the CPU has AVX2.
        return unsafe { integrate_on_avx2(model, rec, load, avx) };
    }
    integrate_on_lanes(model, rec, load, simd::Baseline::default())
}

/// [`integrate_on`] compiled with AVX2 on [`simd::Avx`] lanes (the same results bit for bit).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_on_avx2(
    model: &Model,
    rec: &mut Recorder,
    load: &ModalLoad,
    avx: simd::Avx,
) -> Result<usize, SolveError> {
    integrate_on_lanes(model, rec, load, avx)
}

/// The body of [`integrate_on`], the crest search's tracking on lanes `l`.
#[inline(always)]
fn integrate_on_lanes<L: simd::Lanes>(
    model: &Model,
    rec: &mut Recorder,
    load: &ModalLoad,
    l: L,
) -> Result<usize, SolveError> {
    let br = &model.bridge;
    let n = model.modes();
    let v = model.speed_m_s;
    // the samples: Δt's own, or `per` of them a Δt where Δt would sample the fastest mode fewer
    // than MIN_SAMPLES_PER_PERIOD times a period (the history keeps Δt's rows)
    let per = crest::samples_per_step(model, model.solver.dt_s);
    let dt = model.solver.dt_s / per as f64;
    let (omega, zeta, mass) = (&br.omega, &br.xi, &br.modal_mass_kg);
    let max_advance = max_advance_m(model);
    let mut correction = Correction::new(model, rec);
    let crest::Search {
        events,
        every,
        cols,
        force_statics,
        mut tracker,
        mut traces,
    } = crest::Search::new(model, rec, &correction, dt);
    let mut rates = CubicRates::new(model, load, max_advance);

    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let (mut f, mut f_end) = (vec![0.0; n], vec![0.0; n]);
    let (mut df, mut df_end) = (vec![0.0; n], vec![0.0; n]);
    let mut on: Vec<(usize, usize)> = Vec::new();
    let mut loads: Vec<(f64, f64)> = Vec::new();
    // Φ(h) of every mode for the last sub-step length (the nominal one, mostly)
    let mut free: (f64, Vec<[[f64; 2]; 2]>) = (f64::NAN, vec![[[0.0; 2]; 2]; n]);
    let accelerations = |q: &[f64], qd: &[f64], fe: &[f64], qdd: &mut [f64]| {
        for j in 0..n {
            qdd[j] =
                fe[j] / mass[j] - 2.0 * zeta[j] * omega[j] * qd[j] - omega[j] * omega[j] * q[j];
        }
    };

    rates.forces(0.0, Side::Right, &mut f, &mut df);
    accelerations(&q, &qd, &f, &mut qdd);
    // the first instant
    sines::wheels_on_side(model, 0.0, Side::Right, &mut on);
    sines::loads_at(model, (0.0, Side::Right), &on, &mut loads);
    correction.observe(model, rec, 0.0, &q, &qdd, &f, &loads, true)?;
    traces.at(model, &cols, 0.0, false);
    cols.project(l, (&q, &qdd, &f), &traces.exact, &mut tracker.proj);
    tracker.first();
    let mut schedule = Schedule::new();
    let mut steps = 0;
    let mut nominal_samples = 0usize;
    let mut t = 0.0;
    // the load at the step's start is that at the last step's end unless an axle crossed a
    // support or a section there (then the configuration after it)
    let mut fresh = true;
    while let Some(step) = schedule.next_in(dt, model.t_end_s, &events) {
        let h = step.h;
        if !fresh {
            rates.forces(t, Side::Right, &mut f, &mut df);
        }
        // (the load at the step's start as the pass has it: after the crossing at the first
        // step and after an event, else the last step's end, read on the left)
        rates.push_step((t, h, step.t_next), !fresh || steps == 0, &q, &qd);
        let (parts, hs) = sub_steps(v, h, max_advance);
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
            rates.forces(t1, Side::Left, &mut f_end, &mut df_end);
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
        let t1 = step.t_next;
        accelerations(&q, &qd, &f_end, &mut qdd);
        if step.is_nominal {
            nominal_samples += 1;
        }
        if every {
            // (the state after a crossing: the loads on its far side)
            let row = step.is_nominal
                && (nominal_samples.is_multiple_of(per) || t1 >= model.t_end_s - 1e-6 * dt);
            sines::wheels_on_side(model, t1, Side::Right, &mut on);
            sines::loads_at(model, (t1, Side::Right), &on, &mut loads);
            correction.observe(model, rec, t1, &q, &qdd, &f_end, &loads, row)?;
        }
        traces.at(model, &cols, t1, step.is_event);
        cols.project(l, (&q, &qdd, &f_end), &traces.exact, &mut tracker.proj);
        tracker.sample(l, t1, h, steps - 1, step.is_event);
        schedule.advance(&step);
        t = t1;
        fresh = !step.is_event;
    }

    // each group's largest sample, and the kept maxima within its band refined
    let group_best = tracker.group_best();
    let mut instants: Vec<(f64, usize, Side)> = Vec::new();
    tracker.refine(model, &cols, &group_best, &mut rates, &mut instants);
    // the groups' largest samples (the recorder saw them if it saw every sample): in the step
    // that ends there
    if !every {
        for &(_, i) in &group_best {
            if let Some(i) = i {
                let tb = tracker.t_best(i);
                if tb > 0.0 {
                    let e = rates.starts.partition_point(|&(s, _)| s < tb) - 1;
                    instants.push((tb, e, Side::Right));
                }
            }
        }
    }
    // the recorder observes them in time order
    instants.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (ti, e, side) in instants {
        rates.state(e, ti, (&mut q, &mut qd, &mut f));
        accelerations(&q, &qd, &f, &mut qdd);
        sines::wheels_on_side(model, ti, side, &mut on);
        sines::loads_at(model, (ti, side), &on, &mut loads);
        correction.observe(model, rec, ti, &q, &qdd, &f, &loads, false)?;
    }
    if let Some(fo) = &mut correction.forces {
        for (i, &(max, min)) in force_statics.iter().enumerate() {
            fo.set_static_extremes(i, max, min);
        }
    }
    correction.finish(rec);
    Ok(steps)
}

/// The crest search's rates on a deck whose modes are not sines: the state anywhere in a step
/// from the state at its start, by the step's cubic sub-steps — the pass's own arithmetic up
/// to the sub-step that holds the instant, then that sub-step's exact solution part of the way
/// ([`cubic_at`]).
struct CubicRates<'a> {
    model: &'a Model,
    load: &'a ModalLoad,
    max_advance: f64,
    hint: usize,
    /// Each step's start and length.
    starts: Vec<(f64, f64)>,
    /// Each step's end as the schedule gave it (the start plus the length to rounding).
    ends: Vec<f64>,
    /// Whether its load at the start was read on the right of the instant (the first step's
    /// and after a crossing) or is the last step's end, read on the left.
    right: Vec<bool>,
    /// Its state (q, q̇) at the start, mode by mode.
    z0: Vec<[f64; 2]>,
    /// The prepared step: its index, sub-step length and count, each sub-step's starting state
    /// (parts × n) and the load's (F, Ḟ) at the sub-steps' ends ((parts + 1) × n).
    e: usize,
    hs: f64,
    parts: usize,
    subs: Vec<[f64; 2]>,
    nodes: Vec<(f64, f64)>,
    f: Vec<f64>,
    df: Vec<f64>,
}

impl<'a> CubicRates<'a> {
    fn new(model: &'a Model, load: &'a ModalLoad, max_advance: f64) -> CubicRates<'a> {
        let n = model.modes();
        CubicRates {
            model,
            load,
            max_advance,
            hint: 0,
            starts: Vec::new(),
            ends: Vec::new(),
            right: Vec::new(),
            z0: Vec::new(),
            e: usize::MAX,
            hs: 0.0,
            parts: 0,
            subs: Vec::new(),
            nodes: Vec::new(),
            f: vec![0.0; n],
            df: vec![0.0; n],
        }
    }

    /// The load's values and time rates at t, an axle on a support on `side` of it.
    fn forces(&mut self, t: f64, side: Side, f: &mut [f64], df: &mut [f64]) {
        let (v, s) = (
            self.model.speed_m_s,
            self.model.x_front0_m + self.model.speed_m_s * t,
        );
        let piece = self.load.piece_at(&mut self.hint, s, side);
        self.load.eval(piece, s, f, df);
        for d in df.iter_mut() {
            *d *= v;
        }
    }

    /// A step of the pass: its start t, length h, whether its load at the start was read on
    /// the right, and the state there.
    fn push_step(&mut self, (t, h, t_next): (f64, f64, f64), right: bool, q: &[f64], qd: &[f64]) {
        self.starts.push((t, h));
        self.ends.push(t_next);
        self.right.push(right);
        self.z0.extend(q.iter().zip(qd).map(|(&a, &b)| [a, b]));
    }

    /// Step e's sub-steps as the pass took them: the state at each one's start and the load at
    /// their ends.
    fn prepare(&mut self, e: usize) {
        if self.e == e {
            return;
        }
        let br = &self.model.bridge;
        let n = self.model.modes();
        let (t, h) = self.starts[e];
        let (parts, hs) = sub_steps(self.model.speed_m_s, h, self.max_advance);
        let (mut f, mut df) = (std::mem::take(&mut self.f), std::mem::take(&mut self.df));
        self.nodes.clear();
        self.subs.clear();
        let side = if self.right[e] {
            Side::Right
        } else {
            Side::Left
        };
        self.forces(t, side, &mut f, &mut df);
        self.nodes.extend(f.iter().zip(&df).map(|(&a, &b)| (a, b)));
        let mut z: Vec<[f64; 2]> = self.z0[e * n..(e + 1) * n].to_vec();
        let free: Vec<[[f64; 2]; 2]> = (0..n)
            .map(|j| free_motion(br.omega[j], br.xi[j], hs))
            .collect();
        for p in 1..=parts {
            self.subs.extend_from_slice(&z);
            let t1 = if p == parts {
                self.ends[e]
            } else {
                t + p as f64 * hs
            };
            self.forces(t1, Side::Left, &mut f, &mut df);
            let base = (p - 1) * n;
            for j in 0..n {
                z[j] = cubic_step(
                    br.omega[j],
                    br.xi[j],
                    br.modal_mass_kg[j],
                    hs,
                    &free[j],
                    z[j],
                    self.nodes[base + j],
                    (f[j], df[j]),
                );
            }
            self.nodes.extend(f.iter().zip(&df).map(|(&a, &b)| (a, b)));
        }
        (self.f, self.df) = (f, df);
        (self.e, self.hs, self.parts) = (e, hs, parts);
    }

    /// Each mode's (q, q̇, F, Ḟ) at s into the prepared step.
    fn at(&self, s: f64, mut each: impl FnMut(usize, [f64; 4])) {
        let br = &self.model.bridge;
        let n = self.model.modes();
        let p = ((s / self.hs) as usize).min(self.parts - 1);
        let r = s - p as f64 * self.hs;
        for j in 0..n {
            let (w, z, m) = (br.omega[j], br.xi[j], br.modal_mass_kg[j]);
            each(
                j,
                cubic_at(
                    (w, z, m),
                    self.hs,
                    r,
                    &free_motion(w, z, r),
                    self.subs[p * n + j],
                    self.nodes[p * n + j],
                    self.nodes[(p + 1) * n + j],
                ),
            );
        }
    }

    /// (q, q̇, F) of every mode at t in step e.
    fn state(&mut self, e: usize, t: f64, (q, qd, f): (&mut [f64], &mut [f64], &mut [f64])) {
        self.prepare(e);
        let s = t - self.starts[e].0;
        self.at(s, |j, [a, b, c, _]| {
            (q[j], qd[j], f[j]) = (a, b, c);
        });
    }
}

impl crest::Rates for CubicRates<'_> {
    fn bounds(&self, _e: usize) -> Option<&[(f64, f64, f64)]> {
        None
    }

    fn window(&mut self, _ta: f64, _h: f64, e: usize) {
        self.prepare(e);
    }

    fn rates(&mut self, s: f64, out: &mut [(f64, f64, f64)]) {
        let br = &self.model.bridge;
        self.at(s, |j, [q, qd, f, fd]| {
            let (w, z, m) = (br.omega[j], br.xi[j], br.modal_mass_kg[j]);
            let qdd = f / m - 2.0 * z * w * qd - w * w * q;
            let jerk = fd / m - 2.0 * z * w * qdd - w * w * qd;
            out[j] = (qd, jerk, fd);
        });
    }
}
