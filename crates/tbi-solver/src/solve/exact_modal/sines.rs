//! The exact modal solver on sine modes (one simply supported span, or a series of them): each
//! mode in closed form between two support crossings, sampled every Δt (or a few times a Δt,
//! [`samples_per_step`]), the peaks found between the samples.
//!
//! Between two crossings the force of mode j is F_j = Im(c_j e^{iΩ_j t}) (Ω_j = k_j v), and
//! the mode moves as q_j = Im P_j + Re H_j: a harmonic phasor P_j = X_j e^{iΩ_j t} and the free
//! phasor H_j = Z_j e^{λ_j τ} (λ = −ζω + iω_d, τ since the crossing), both carried from sample
//! to sample by their step factors: a sample costs two complex products per mode besides the
//! outputs.
//!
//! **One pass, peaks only.** The recorder's peaks are each the largest value (or magnitude)
//! over time of a group of its projections ([`Recorder::peak_groups`]): the mid-span
//! deflection, the mid-span acceleration, the deck points' accelerations (all modes; EN 1990
//! band), the end rotations, per span; with `solver.force_outputs` each moment, shear and
//! reaction is a pair of projections more (its largest and its smallest), each a group. The
//! pass computes every projection at every sample, four at a time (the corrected ones with
//! their static trace and the kept modes' static part), and keeps per projection its largest
//! sample and every local maximum of its samples within the crest band of its largest so far
//! ([`crest_band`]) — at a crossing, where the rate jumps, every sample within the band. At the
//! end a kept maximum within the band of its group's largest is refined in the step before and
//! after it, unless a bound of the output's curvature over the step shows that no crest there
//! can reach the group's largest: the crest is the root of the projection's rate (in closed
//! form from the phasors, the trace's rate included), found by the Illinois variant of regula
//! falsi; where the step ends at a crossing, the limit just before it is kept as well. The
//! recorder then observes those instants — the start, each group's largest sample, the refined
//! crests and limits — in time order: every peak of the summary is attained at one of them, so
//! the summary is that of observing every sample and every crest, at a few dozen observations
//! instead of thousands. With a history the recorder observes every sample as well (its rows
//! need them).

use nalgebra::Complex;

use super::crest::{samples_per_step, Rates, Search};
use super::Correction;
use crate::error::SolveError;
use crate::model::track::{inside_within, Side, EDGE_TOL_M};
use crate::model::Model;
use crate::numeric::simd::{self, Lanes};
use crate::observe::response::Recorder;
use crate::solve::newmark::Schedule;

/// One sine mode's constants for the closed form between two events: q = Im P + Re H with
/// P = X e^{iΩt} the harmonic part (X = c/(M(ω² − Ω² + 2iζωΩ)), F = Im(c e^{iΩt})) and
/// H = Z e^{λτ} the free part since the interval's start (λ = −ζω + iω_d); the phasors
/// ([`Ph`]) are carried from sample to sample by their step factors.
#[derive(Debug, Clone, Copy)]
pub(super) struct SineMode {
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
}

/// e^{ix} = cos x + i sin x (the bits of `Complex::new(0.0, x).exp()`, whose e^0 is 1 exactly,
/// without computing it).
#[inline]
fn cis(x: f64) -> Complex<f64> {
    Complex::new(x.cos(), x.sin())
}

/// A sine mode's two phasors at an instant: P (harmonic) and H (free).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Ph {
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
            step_p: cis(big * dt),
            step_h: (lambda * dt).exp(),
        })
    }

    /// The phasors of a new interval at t, where the force becomes Im(c e^{iΩt}), from the
    /// state (q, q̇).
    fn restart(&self, t: f64, c: Complex<f64>, q: f64, qd: f64) -> Ph {
        let p = c * self.gain * cis(self.big * t);
        let a = q - p.im;
        let b = (qd - self.big * p.re + self.zeta_omega * a) / self.wd;
        Ph {
            p,
            h: Complex::new(a, -b),
        }
    }

    /// `ph` advanced by h (the nominal step when `nominal`).
    #[inline]
    fn advance(&self, ph: Ph, h: f64, nominal: bool) -> Ph {
        if nominal {
            Ph {
                p: ph.p * self.step_p,
                h: ph.h * self.step_h,
            }
        } else {
            self.at(ph, h)
        }
    }

    /// `ph` moved by s.
    #[inline]
    fn at(&self, ph: Ph, s: f64) -> Ph {
        Ph {
            p: ph.p * cis(self.big * s),
            h: ph.h * (self.lambda * s).exp(),
        }
    }

    /// (q̇, q⃛, Ḟ): the rates of q, q̈ and of the modal force.
    #[inline]
    fn rates(&self, ph: Ph) -> (f64, f64, f64) {
        let b3 = self.big * self.big * self.big;
        (
            self.big * ph.p.re + (self.lambda * ph.h).re,
            -b3 * ph.p.re + (self.lambda3 * ph.h).re,
            self.big * (ph.p * self.inv_gain).re,
        )
    }

    /// Bounds of |q̈| and |q⁗| while the interval of phasors `ph` lasts (|P| is constant there
    /// and |H| decreases), and of |F̈|.
    fn curvature_bounds(&self, ph: Ph) -> (f64, f64, f64) {
        let (b2, l2) = (self.big * self.big, self.lambda.norm_sqr());
        let (p, h) = (ph.p.norm(), ph.h.norm());
        (
            b2 * p + l2 * h,
            b2 * b2 * p + l2 * l2 * h,
            b2 * (ph.p * self.inv_gain).norm(),
        )
    }

    /// (q, q̈, F): what a sample reads.
    #[inline(always)]
    fn sample(&self, ph: Ph) -> (f64, f64, f64) {
        let h2 = self.lambda2.re * ph.h.re - self.lambda2.im * ph.h.im;
        let f = ph.p.re * self.inv_gain.im + ph.p.im * self.inv_gain.re;
        (ph.p.im + ph.h.re, -self.big * self.big * ph.p.im + h2, f)
    }

    /// (q, q̇, q̈, F).
    #[inline]
    fn state(&self, ph: Ph) -> (f64, f64, f64, f64) {
        let lh = self.lambda * ph.h;
        let l2h = self.lambda2 * ph.h;
        (
            ph.p.im + ph.h.re,
            self.big * ph.p.re + lh.re,
            -self.big * self.big * ph.p.im + l2h.re,
            (ph.p * self.inv_gain).im,
        )
    }
}

/// Four modes' values.
type Chunk = [f64; 4];

/// The phasors of every mode component by component, four modes a chunk (padded with zero
/// modes), for the nominal step's loop on [`Lanes`] ([`Ph`] elsewhere).
struct PhasorLanes {
    n: usize,
    pr: Vec<[f64; 4]>,
    pi: Vec<[f64; 4]>,
    hr: Vec<[f64; 4]>,
    hi: Vec<[f64; 4]>,
}

/// Each mode's nominal step factors and sample constants component by component, as
/// [`PhasorLanes`] holds the phasors (zero for the padding).
struct StepFactors {
    spr: Vec<[f64; 4]>,
    spi: Vec<[f64; 4]>,
    shr: Vec<[f64; 4]>,
    shi: Vec<[f64; 4]>,
    /// −Ω².
    nb2: Vec<[f64; 4]>,
    l2r: Vec<[f64; 4]>,
    l2i: Vec<[f64; 4]>,
    gr: Vec<[f64; 4]>,
    gi: Vec<[f64; 4]>,
}

/// `x` of each mode in chunks of four, padded with zeros.
fn chunked(modes: &[SineMode], x: fn(&SineMode) -> f64) -> Vec<[f64; 4]> {
    let mut out = vec![[0.0; 4]; modes.len().div_ceil(4)];
    for (j, m) in modes.iter().enumerate() {
        out[j / 4][j % 4] = x(m);
    }
    out
}

impl StepFactors {
    fn new(modes: &[SineMode]) -> StepFactors {
        StepFactors {
            spr: chunked(modes, |m| m.step_p.re),
            spi: chunked(modes, |m| m.step_p.im),
            shr: chunked(modes, |m| m.step_h.re),
            shi: chunked(modes, |m| m.step_h.im),
            nb2: chunked(modes, |m| -m.big * m.big),
            l2r: chunked(modes, |m| m.lambda2.re),
            l2i: chunked(modes, |m| m.lambda2.im),
            gr: chunked(modes, |m| m.inv_gain.re),
            gi: chunked(modes, |m| m.inv_gain.im),
        }
    }
}

impl PhasorLanes {
    fn from(ph: &[Ph]) -> PhasorLanes {
        let c = ph.len().div_ceil(4);
        let mut l = PhasorLanes {
            n: ph.len(),
            pr: vec![[0.0; 4]; c],
            pi: vec![[0.0; 4]; c],
            hr: vec![[0.0; 4]; c],
            hi: vec![[0.0; 4]; c],
        };
        l.write(ph);
        l
    }

    fn get(&self, j: usize) -> Ph {
        let (c, k) = (j / 4, j % 4);
        Ph {
            p: Complex::new(self.pr[c][k], self.pi[c][k]),
            h: Complex::new(self.hr[c][k], self.hi[c][k]),
        }
    }

    fn set(&mut self, j: usize, ph: Ph) {
        let (c, k) = (j / 4, j % 4);
        (self.pr[c][k], self.pi[c][k], self.hr[c][k], self.hi[c][k]) =
            (ph.p.re, ph.p.im, ph.h.re, ph.h.im);
    }

    fn read(&self, out: &mut [Ph]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.get(j);
        }
    }

    fn write(&mut self, ph: &[Ph]) {
        for (j, &p) in ph.iter().enumerate() {
            self.set(j, p);
        }
    }

    /// Every mode advanced by the nominal step and sampled into (q, q̈, F) (chunks of four,
    /// as the phasors): the operations of [`SineMode::advance`] and [`SineMode::sample`], in
    /// their order, four modes at a time.
    #[inline(always)]
    fn advance_sample<L: Lanes>(
        &mut self,
        l: L,
        k: &StepFactors,
        (q, qdd, fe): (&mut [Chunk], &mut [Chunk], &mut [Chunk]),
    ) {
        let c = self.pr.len();
        let (pr, pi, hr, hi) = (
            &mut self.pr[..c],
            &mut self.pi[..c],
            &mut self.hr[..c],
            &mut self.hi[..c],
        );
        let (spr, spi, shr, shi) = (&k.spr[..c], &k.spi[..c], &k.shr[..c], &k.shi[..c]);
        let (nb2, l2r, l2i, gr, gi) = (
            &k.nb2[..c],
            &k.l2r[..c],
            &k.l2i[..c],
            &k.gr[..c],
            &k.gi[..c],
        );
        let (q, qdd, fe) = (&mut q[..c], &mut qdd[..c], &mut fe[..c]);
        for j in 0..c {
            let (a, b) = (l.load(&pr[j]), l.load(&pi[j]));
            let (sr, si) = (l.load(&spr[j]), l.load(&spi[j]));
            let p_re = l.sub(l.mul(a, sr), l.mul(b, si));
            let p_im = l.add(l.mul(a, si), l.mul(b, sr));
            let (a, b) = (l.load(&hr[j]), l.load(&hi[j]));
            let (sr, si) = (l.load(&shr[j]), l.load(&shi[j]));
            let h_re = l.sub(l.mul(a, sr), l.mul(b, si));
            let h_im = l.add(l.mul(a, si), l.mul(b, sr));
            l.store(p_re, &mut pr[j]);
            l.store(p_im, &mut pi[j]);
            l.store(h_re, &mut hr[j]);
            l.store(h_im, &mut hi[j]);
            let h2 = l.sub(l.mul(l.load(&l2r[j]), h_re), l.mul(l.load(&l2i[j]), h_im));
            l.store(
                l.add(l.mul(p_re, l.load(&gi[j])), l.mul(p_im, l.load(&gr[j]))),
                &mut fe[j],
            );
            l.store(l.add(p_im, h_re), &mut q[j]);
            l.store(l.add(l.mul(l.load(&nb2[j]), p_im), h2), &mut qdd[j]);
        }
        debug_assert!(self.n <= 4 * c);
    }
}

/// The wheels on each span just after t (`Side::Right`: a wheel on a support enters the span
/// to its right), as (wheel, span).
fn wheels_on(model: &Model, t: f64, on: &mut Vec<(usize, usize)>) {
    wheels_on_side(model, t, Side::Right, on);
}

/// How near a node a wheel counts as on it at a crossing \[m\]: the schedule ends a step at a
/// crossing within 10⁻⁶ Δt of a nominal instant on that instant, so at the step's end the
/// wheel is up to v 10⁻⁶ Δt from the node (twice that is kept, and never less than
/// [`EDGE_TOL_M`]). Elsewhere no wheel comes that near a node.
pub(super) fn crossing_tol_m(model: &Model) -> f64 {
    EDGE_TOL_M + 2e-6 * model.solver.dt_s * model.speed_m_s.abs()
}

/// The wheels on each span at t, a wheel on a support counted on the span to its `side` (Left:
/// the limit before a crossing at t, a wheel leaving at t still on).
pub(super) fn wheels_on_side(model: &Model, t: f64, side: Side, on: &mut Vec<(usize, usize)>) {
    let br = &model.bridge;
    let tol = crossing_tol_m(model);
    on.clear();
    for k in 0..model.train.wheels.len() {
        let x = model.wheel_x(k, t);
        if let Some(s) = br
            .spans
            .iter()
            .position(|sp| inside_within(x, sp.start_m, sp.end_m(), side, tol))
        {
            on.push((k, s));
        }
    }
}

/// The phasors of every mode at the start of each interval between two crossings (the
/// restarts): the state anywhere is the interval's phasors moved by the time since.
struct Intervals {
    n: usize,
    t: Vec<f64>,
    ph: Vec<Ph>,
    /// Each mode's [`SineMode::curvature_bounds`] over the interval.
    bounds: Vec<(f64, f64, f64)>,
}

impl Intervals {
    fn push(&mut self, modes: &[SineMode], t: f64, ph: &[Ph]) {
        self.t.push(t);
        self.ph.extend_from_slice(ph);
        self.bounds
            .extend(modes.iter().zip(ph).map(|(m, &p)| m.curvature_bounds(p)));
    }

    /// The phasors at t in interval e.
    fn at(&self, modes: &[SineMode], e: usize, t: f64, out: &mut [Ph]) {
        let s = t - self.t[e];
        let start = &self.ph[e * self.n..(e + 1) * self.n];
        for ((o, m), &ph) in out.iter_mut().zip(modes).zip(start) {
            *o = m.at(ph, s);
        }
    }
}

/// Scratch of one evaluation of the state for the recorder.
struct Eval {
    q: Vec<f64>,
    qdd: Vec<f64>,
    fe: Vec<f64>,
    loads: Vec<(f64, f64)>,
}

impl Eval {
    fn new(n: usize) -> Eval {
        Eval {
            q: vec![0.0; n],
            qdd: vec![0.0; n],
            fe: vec![0.0; n],
            loads: Vec::new(),
        }
    }

    /// (q, q̈, F) of the modes at phasors `ph` and the loads on the bridge at t (`on`: the
    /// wheels there; at a crossing, the limit on `side` of it).
    fn state(
        &mut self,
        model: &Model,
        (t, side): (f64, Side),
        modes: &[SineMode],
        ph: &[Ph],
        on: &[(usize, usize)],
    ) {
        for (j, (m, &ph)) in modes.iter().zip(ph).enumerate() {
            (self.q[j], self.qdd[j], self.fe[j]) = m.sample(ph);
        }
        loads_at(model, (t, side), on, &mut self.loads);
    }
}

/// The loads (position, force) of the wheels `on` at t, each kept on its span: a wheel on a
/// support or a section at a crossing is there to rounding, and its influence is the limit on
/// `side` of it — a hair (10⁻¹² of the span) off the node, since the influence lines read a
/// point on a node in the element to its left, and a shear's line jumps there.
#[inline]
pub(super) fn loads_at(
    model: &Model,
    (t, side): (f64, Side),
    on: &[(usize, usize)],
    loads: &mut Vec<(f64, f64)>,
) {
    let (wheels, br) = (&model.train.wheels, &model.bridge);
    let tol = crossing_tol_m(model);
    loads.clear();
    loads.extend(on.iter().map(|&(k, s)| {
        let sp = &br.spans[s];
        let hair = 1e-12 * sp.length_m;
        let mut x = model.wheel_x(k, t).clamp(sp.start_m + hair, sp.end_m());
        if let Some(&c) = br.sections_m.iter().find(|&&c| (x - c).abs() <= tol) {
            x = match side {
                Side::Right => c + hair,
                Side::Left => c - hair,
            };
        }
        (x, wheels[k].static_load_n)
    }));
}

/// The crest search's rates on the phasors: the intervals' curvature bounds, and each mode's
/// phasors moved from the interval's start.
struct PhasorRates<'a> {
    modes: &'a [SineMode],
    intervals: &'a Intervals,
    start: &'a mut [Ph],
}

impl Rates for PhasorRates<'_> {
    #[inline(always)]
    fn bounds(&self, e: usize) -> Option<&[(f64, f64, f64)]> {
        let n = self.intervals.n;
        Some(&self.intervals.bounds[e * n..(e + 1) * n])
    }

    #[inline(always)]
    fn window(&mut self, ta: f64, _h: f64, e: usize) {
        self.intervals.at(self.modes, e, ta, self.start);
    }

    #[inline(always)]
    fn rates(&mut self, s: f64, out: &mut [(f64, f64, f64)]) {
        for ((o, m), &ph) in out.iter_mut().zip(self.modes).zip(self.start.iter()) {
            *o = m.rates(m.at(ph, s));
        }
    }
}

/// [`super::integrate`] on sine modes: each mode in closed form between the support crossings,
/// sampled at the nominal instants (a few a Δt where Δt does not resolve the fastest mode) and
/// at every crossing, the peaks found between the samples
/// (module docs). None when a mode has no harmonic particular solution (undamped, in exact
/// resonance).
pub(super) fn integrate_sines(
    model: &Model,
    rec: &mut Recorder,
) -> Result<Option<usize>, SolveError> {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = simd::Avx::detect() {
        // SAFETY: the token proves the CPU has AVX2.
        return unsafe { integrate_sines_avx2(model, rec, avx) };
    }
    integrate_sines_on(model, rec, simd::Baseline::default())
}

/// [`integrate_sines`] compiled with AVX2 on [`simd::Avx`] lanes (the same source: the lanes do
/// the same IEEE operations in the same order, so the results are the baseline build's bit for
/// bit).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_sines_avx2(
    model: &Model,
    rec: &mut Recorder,
    avx: simd::Avx,
) -> Result<Option<usize>, SolveError> {
    integrate_sines_on(model, rec, avx)
}

/// The body of [`integrate_sines`].
#[inline(always)]
fn integrate_sines_on<L: Lanes>(
    model: &Model,
    rec: &mut Recorder,
    l: L,
) -> Result<Option<usize>, SolveError> {
    let br = &model.bridge;
    let n = model.modes();
    let v = model.speed_m_s;
    // the samples: Δt's own, or `per` of them a Δt where Δt would sample the fastest component
    // fewer than MIN_SAMPLES_PER_PERIOD times a period (the history keeps Δt's rows)
    let per = samples_per_step(model, model.solver.dt_s);
    let dt = model.solver.dt_s / per as f64;
    let span_of: Vec<usize> = (0..n)
        .map(|j| {
            br.spans
                .iter()
                .position(|s| s.modes.contains(&j))
                .unwrap_or(0)
        })
        .collect();
    let Some(modes) = (0..n)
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
    let mut correction = Correction::new(model, rec);
    let Search {
        events,
        every,
        cols,
        force_statics,
        mut tracker,
        mut traces,
    } = Search::new(model, rec, &correction, dt);

    // a new interval at t: the wheels on each span just after t, each mode's force coefficient
    // c_j = Σ P_k e^{iθ_kj}, θ_kj = k_j (x₀ − d_k − x_s), and the modes restarted from (q, q̇)
    let mut on: Vec<(usize, usize)> = Vec::new();
    // each wheel's term P_k e^{iθ_kj} of each mode's coefficient, once a passage (it depends on
    // the positions only)
    let span_of_ref = &span_of;
    let terms: Vec<Complex<f64>> = wheels
        .iter()
        .flat_map(|w| {
            (0..n).map(move |j| {
                let sp = &br.spans[span_of_ref[j]];
                let theta = br.wavenumber[j] * (model.x_front0_m - w.offset_m - sp.start_m);
                cis(theta) * w.static_load_n
            })
        })
        .collect();
    let restart = |t: f64, on: &mut Vec<(usize, usize)>, ph: &mut [Ph]| {
        wheels_on(model, t, on);
        for (j, (m, ph)) in modes.iter().zip(ph.iter_mut()).enumerate() {
            let mut c = Complex::new(0.0, 0.0);
            for &(k, s) in on.iter() {
                if s == span_of[j] {
                    c += terms[k * n + j];
                }
            }
            let (q, qd, _, _) = m.state(*ph);
            *ph = m.restart(t, c, q, qd);
        }
    };

    let mut ev = Eval::new(n);
    let mut intervals = Intervals {
        n,
        t: Vec::new(),
        ph: Vec::new(),
        bounds: Vec::new(),
    };
    let mut loads: Vec<(f64, f64)> = Vec::new();
    let mut ph_now = vec![Ph::default(); n];
    let factors = StepFactors::new(&modes);
    let finite_at = |ph: &[Ph], t: f64, steps: usize| {
        let sum: f64 = ph.iter().map(|p| p.p.re + p.p.im + p.h.re + p.h.im).sum();
        if sum.is_finite() {
            Ok(())
        } else {
            Err(SolveError::NonFinite {
                time_s: t - model.t_shift_s,
                step: steps,
            })
        }
    };
    // (q, q̈, F) of the modes in chunks of four (as the phasor lanes; the padding stays zero)
    let (mut q4, mut qdd4, mut fe4) = (
        vec![[0.0; 4]; n.div_ceil(4)],
        vec![[0.0; 4]; n.div_ceil(4)],
        vec![[0.0; 4]; n.div_ceil(4)],
    );

    restart(0.0, &mut on, &mut ph_now);
    finite_at(&ph_now, 0.0, 0)?;
    let mut lanes = PhasorLanes::from(&ph_now);
    intervals.push(&modes, 0.0, &ph_now);
    ev.state(model, (0.0, Side::Right), &modes, &ph_now, &on);
    // the first instant (the constant contact forces are taken there)
    correction.observe(model, rec, 0.0, &ev.q, &ev.qdd, &ev.fe, &ev.loads, true)?;
    traces.at(model, &cols, 0.0, false);
    cols.project(
        l,
        (&ev.q, &ev.qdd, &ev.fe),
        &traces.exact,
        &mut tracker.proj,
    );
    tracker.first();

    let mut schedule = Schedule::new();
    let mut steps = 0;
    // the nominal samples so far (a history row at every `per`-th)
    let mut nominal_samples = 0usize;
    while let Some(step) = schedule.next_in(dt, model.t_end_s, &events) {
        let nominal_h = step.h == dt;
        let e_now = intervals.t.len() - 1;
        if nominal_h {
            lanes.advance_sample(l, &factors, (&mut q4, &mut qdd4, &mut fe4));
        } else {
            for (j, m) in modes.iter().enumerate() {
                let ph = m.advance(lanes.get(j), step.h, false);
                lanes.set(j, ph);
                let (c, k) = (j / 4, j % 4);
                (q4[c][k], qdd4[c][k], fe4[c][k]) = m.sample(ph);
            }
        }
        let (q, qdd, fe) = (
            &q4.as_flattened()[..n],
            &qdd4.as_flattened()[..n],
            &fe4.as_flattened()[..n],
        );
        let t = step.t_next;
        steps += 1;
        // (a nominal step multiplies by factors of modulus at most one: the phasors stay
        // finite from one restart to the next, so they are checked there and after the other
        // steps; a non-finite state is reported at the restart's step, not the next one)
        if !nominal_h && !q.iter().chain(qdd).sum::<f64>().is_finite() {
            return Err(SolveError::NonFinite {
                time_s: t - model.t_shift_s,
                step: steps,
            });
        }
        if step.is_nominal {
            nominal_samples += 1;
        }
        if every {
            let row = step.is_nominal
                && (nominal_samples.is_multiple_of(per) || t >= model.t_end_s - 1e-6 * dt);
            loads_at(model, (t, Side::Right), &on, &mut loads);
            correction.observe(model, rec, t, q, qdd, fe, &loads, row)?;
        }
        traces.at(model, &cols, t, step.is_event);
        cols.project(l, (q, qdd, fe), &traces.exact, &mut tracker.proj);
        tracker.sample(l, t, step.h, e_now, step.is_event);
        schedule.advance(&step);
        if step.is_event {
            lanes.read(&mut ph_now);
            restart(t, &mut on, &mut ph_now);
            finite_at(&ph_now, t, steps)?;
            lanes.write(&ph_now);
            intervals.push(&modes, t, &ph_now);
        }
    }

    // each group's largest sample, and the kept maxima within its band refined
    let group_best = tracker.group_best();
    let mut start = vec![Ph::default(); n];
    // (time, interval) of every instant the recorder observes
    let mut instants: Vec<(f64, usize, Side)> = Vec::new();
    tracker.refine(
        model,
        &cols,
        &group_best,
        &mut PhasorRates {
            modes: &modes,
            intervals: &intervals,
            start: &mut start,
        },
        &mut instants,
    );
    // the groups' largest samples (the recorder saw them if it saw every sample)
    if !every {
        for &(_, i) in &group_best {
            if let Some(i) = i {
                let tb = tracker.t_best(i);
                if tb > 0.0 {
                    // the interval starting at or before the sample (at a crossing, the one
                    // it starts: the state is continuous there)
                    let e = intervals.t.partition_point(|&s| s <= tb) - 1;
                    instants.push((tb, e, Side::Right));
                }
            }
        }
    }
    // the recorder observes them in time order
    instants.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (t, e, side) in instants {
        intervals.at(&modes, e, t, &mut start);
        wheels_on_side(model, t, side, &mut on);
        ev.state(model, (t, side), &modes, &start, &on);
        correction.observe(model, rec, t, &ev.q, &ev.qdd, &ev.fe, &ev.loads, false)?;
    }
    if let Some(f) = &mut correction.forces {
        for (i, &(max, min)) in force_statics.iter().enumerate() {
            f.set_static_extremes(i, max, min);
        }
    }
    correction.finish(rec);
    Ok(Some(steps))
}
