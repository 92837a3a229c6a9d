//! The one-job recorder: the modal projections of each step, the peaks with their time and
//! place, the comfort meters and the history rows of one passage.

use crate::error::SolveError;
use crate::model::kinematics::{dot, wheel_motion, Kinematics};
use crate::model::Model;
use crate::numeric::simd::{self, Baseline, Lanes};
use crate::observe::comfort::{self, ComfortLevels, Meter};

use super::summary::{CarPeaks, History, SpanPeaks, Summary};

/// Contact forces N_k = R_k − m_w z̈_w + k₁(e_kᵀx − z_w) + c₁(e_kᵀẋ − ż_w) of every wheel
/// from the full state (u, u̇, ü) at the configuration `kin`.
#[doc(hidden)]
pub fn contact_forces_from_state(
    model: &Model,
    kin: &Kinematics,
    u: &[f64],
    ud: &[f64],
    a: &[f64],
    out: &mut [f64],
) {
    let n = model.modes();
    let (q, qd, qdd) = (&u[..n], &ud[..n], &a[..n]);
    let v = model.speed_m_s;
    let mut slot = 0;
    for (k, wh) in model.train.wheels.iter().enumerate() {
        let on = kin.on.get(slot) == Some(&k);
        let sl = on.then_some(slot);
        let (zw, zwd, mut zwdd) = wheel_motion(Baseline::default(), kin, sl, k, v, q, qd);
        if on {
            zwdd += dot(kin.phi(slot), qdd);
            slot += 1;
        }
        let o = model.unit_offset(wh.unit);
        let (ex, exd) = (wh.attach.dot(&u[o..]), wh.attach.dot(&ud[o..]));
        out[k] = wh.static_load_n - wh.mass_kg * zwdd
            + wh.stiffness_n_m * (ex - zw)
            + wh.damping_n_s_m * (exd - zwd);
    }
}

/// A peak and its time: raised to (v, t) when v exceeds it (the first instant is kept).
#[inline(always)]
fn raise(peak: &mut f64, time: &mut f64, v: f64, t: f64) {
    if v > *peak {
        *peak = v;
        *time = t;
    }
}

/// Σ a_j b_j over the even and over the odd indices j, four lanes at a time.
#[inline(always)]
fn lane_sums<L: Lanes>(l: L, a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = l.zero();
    for (x, y) in a.as_chunks::<4>().0.iter().zip(b.as_chunks::<4>().0.iter()) {
        acc = l.mul_add(acc, l.load(x), l.load(y));
    }
    let (mut even, mut odd) = l.pair_sums(acc);
    for j in n / 4 * 4..n {
        if j % 2 == 0 {
            even += a[j] * b[j];
        } else {
            odd += a[j] * b[j];
        }
    }
    (even, odd)
}

/// A state vector read entry by entry: entry i at `data[i * stride + offset]` (a plain slice,
/// or one lane of four-lane vectors in the batched integration).
#[derive(Clone, Copy)]
pub(crate) struct Strided<'a> {
    data: &'a [f64],
    stride: usize,
    offset: usize,
}

impl<'a> Strided<'a> {
    pub(crate) fn plain(data: &'a [f64]) -> Strided<'a> {
        Strided {
            data,
            stride: 1,
            offset: 0,
        }
    }
    /// Lane `lane` of four-lane vectors.
    pub(crate) fn lane(data: &'a [[f64; 4]], lane: usize) -> Strided<'a> {
        Strided {
            data: data.as_flattened(),
            stride: 4,
            offset: lane,
        }
    }
    #[inline(always)]
    pub(crate) fn get(&self, i: usize) -> f64 {
        self.data[i * self.stride + self.offset]
    }
}

/// A displacement output of the recorder: what the static correction of the exact modal
/// solver corrects.
pub(crate) use crate::model::statics::StaticOutput as Displacement;

/// What the recorder reads of one span of a bridge of several: rows over the span's modes.
pub(super) struct SpanObs {
    modes: std::ops::Range<usize>,
    mid: Vec<f64>,
    /// Per deck point: φ over the span's modes, and the same zeroed outside the EN 1990 band.
    deck_all: Vec<f64>,
    deck_band: Vec<f64>,
    deck_x: Vec<f64>,
    /// φ′ at the left and right supports.
    ends: [Vec<f64>; 2],
}

/// Observer of the integration: tracks peaks and records histories without allocating (an
/// engine internal, public for the verification tests).
#[doc(hidden)]
pub struct Recorder {
    n: usize,
    mid_phi: Vec<f64>,
    /// φ_j(x_r) of the deck points x_r ≤ L/2 at `deck_phi\[r * n + j\]`; with
    /// φ_j(L − x) = (−1)^(j+1) φ_j(x), one pass gives x_r and, when `deck_mirror\[r\]`, the
    /// point L − x_r as well.
    deck_phi: Vec<f64>,
    pub(super) deck_mirror: Vec<bool>,
    /// Position of each deck row and of its mirror point \[m\].
    pub(super) deck_x: Vec<[f64; 2]>,
    deck_modes: usize,
    /// One span: φ′_j(0) = jπ/L (the end rotations; φ′_j(L) = (−1)^j φ′_j(0), j = 1, 2, …).
    end_dphi: Vec<f64>,
    /// Several spans: the observation rows of each.
    pub(super) spans: Vec<SpanObs>,
    /// (deflection, acceleration) at each span's middle at the last observed instant.
    span_now: Vec<f64>,
    pub(super) has_cars: bool,
    pub(super) history: Option<History>,
    pub(super) fail_on_contact_loss: bool,
    /// Contact forces of the last observed instant.
    pub contact_n: Vec<f64>,
    /// The rail's deflection under each wheel (a track layer; its history columns).
    rail_m: Option<Vec<f64>>,
    /// The forces of the seats on the deck at the instant observed next (a track layer: the
    /// force outputs' loads), (position, force).
    deck_loads: Option<Vec<(f64, f64)>>,
    /// Per car: (Sperling meter, W_k meter, unweighted meter, window \[t_in, t_out\] in t_sim).
    pub(super) meters: Vec<(Meter, Meter, Meter, f64, f64)>,
    /// State indices of each car body's bounce and pitch.
    pub(super) body_dofs: Vec<(usize, Option<usize>)>,
    /// Scratch for the projections of one instant ([`Recorder::project`]).
    proj: Vec<f64>,
    /// The projections that are displacements ([`Recorder::displacement_slots`]).
    displacement_slots: Vec<(usize, Displacement)>,
    /// The contact forces are the same at every instant ([`Recorder::set_contact_constant`]).
    contact_constant: bool,
    /// The comfort meters are fed by the batched integration (four jobs at a time), which
    /// hands their totals back before `finish`.
    pub(crate) external_meters: bool,
    pub summary: Summary,
    /// The moments, shears and reactions of a coupled passage (`solver.force_outputs`; the
    /// exact modal solver keeps its own).
    forces: Option<crate::observe::response::forces::ForceObs>,
}

impl Recorder {
    /// The recorder of a passage of `model` (with its history when `record_history`): the
    /// mode rows of a single span's observed points, the observers of a series' spans, the
    /// history's columns, the empty summary, each car's comfort meters, then the recorder.
    pub fn new(model: &Model, record_history: bool) -> Recorder {
        let n = model.modes();
        let br = &model.bridge;
        let SingleSpanRows {
            mid_phi,
            deck_phi,
            deck_mirror,
            deck_x,
            end_dphi,
        } = single_span_rows(model);
        let spans = span_observers(model);
        let has_cars = model.train.has_bodies();
        let history = record_history.then(|| history_columns(model));
        let summary = empty_summary(model);
        let meters = car_meters(model);
        let body_dofs = model
            .train
            .bodies
            .iter()
            .map(|b| {
                let o = model.unit_offset(b.unit);
                (o + b.bounce, b.pitch.map(|p| o + p))
            })
            .collect();
        let mut rec = Recorder {
            proj: Vec::new(),
            displacement_slots: Vec::new(),
            contact_constant: false,
            external_meters: false,
            meters,
            body_dofs,
            n,
            mid_phi,
            deck_phi,
            deck_mirror,
            deck_x,
            deck_modes: br.deck_modes,
            end_dphi,
            span_now: vec![0.0; 2 * spans.len()],
            spans,
            has_cars,
            history,
            fail_on_contact_loss: model.solver.fail_on_contact_loss,
            forces: (model.solver.force_outputs
                && model.solver.integrator == crate::input::params::Integrator::Newmark)
                .then(|| crate::observe::response::forces::ForceObs::new(model)),
            contact_n: vec![0.0; model.train.wheels.len()],
            rail_m: model
                .track_layer
                .as_ref()
                .map(|_| vec![0.0; model.train.wheels.len()]),
            deck_loads: model.track_layer.as_ref().map(|_| Vec::new()),
            summary,
        };
        rec.proj = vec![0.0; rec.projections()];
        rec.displacement_slots = rec.find_displacement_slots();
        rec
    }

    /// Observe the state at simulation time `t_sim`; `nominal` rows go to the history.
    pub fn observe(
        &mut self,
        model: &Model,
        t_sim: f64,
        u: &[f64],
        a: &[f64],
        contact: &[f64],
        nominal: bool,
    ) -> Result<(), SolveError> {
        self.observe_with(Baseline::default(), model, t_sim, u, a, contact, nominal)
    }

    /// [`Recorder::observe`] on `lanes`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn observe_with<L: Lanes>(
        &mut self,
        lanes: L,
        model: &Model,
        t_sim: f64,
        u: &[f64],
        a: &[f64],
        contact: &[f64],
        nominal: bool,
    ) -> Result<(), SolveError> {
        self.observe_corrected_with(lanes, model, t_sim, u, a, contact, nominal, &[])
    }

    /// [`Recorder::observe`] with `corr[i]` added to the i-th displacement output of
    /// [`Recorder::displacement_slots`] (the exact modal solver's static correction).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn observe_corrected(
        &mut self,
        model: &Model,
        t_sim: f64,
        u: &[f64],
        a: &[f64],
        contact: &[f64],
        nominal: bool,
        corr: &[f64],
    ) -> Result<(), SolveError> {
        let lanes = Baseline::default();
        self.observe_corrected_with(lanes, model, t_sim, u, a, contact, nominal, corr)
    }

    /// [`Recorder::observe_corrected`] on `lanes` (no correction when `corr` is empty).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn observe_corrected_with<L: Lanes>(
        &mut self,
        lanes: L,
        model: &Model,
        t_sim: f64,
        u: &[f64],
        a: &[f64],
        contact: &[f64],
        nominal: bool,
        corr: &[f64],
    ) -> Result<(), SolveError> {
        let n = self.n;
        if let Some(f) = &mut self.forces {
            match &self.deck_loads {
                Some(deck) => f.observe_deck_loads(model, t_sim, &u[..n], deck),
                None => f.observe_wheels(model, t_sim, &u[..n], contact),
            }
        }
        let mut proj = std::mem::take(&mut self.proj);
        self.project(lanes, &u[..n], &a[..n], &mut proj);
        if !corr.is_empty() {
            for ((slot, _), c) in self.displacement_slots().zip(corr) {
                proj[slot] += c;
            }
        }
        let out = self.observe_projected(
            model,
            t_sim,
            Strided::plain(u),
            Strided::plain(a),
            contact,
            nominal,
            &proj,
        );
        self.proj = proj;
        out
    }

    /// The projections that are displacements, with what each is: the mid-span deflection of
    /// the first span (the top-level one), then per span (one span: the bridge) its mid-span
    /// deflection (several spans) and its left and right end rotations.
    pub(crate) fn displacement_slots(&self) -> impl Iterator<Item = (usize, Displacement)> + '_ {
        self.displacement_slots.iter().copied()
    }

    /// [`Recorder::displacement_slots`], built once.
    fn find_displacement_slots(&self) -> Vec<(usize, Displacement)> {
        let mut slots = vec![(0, Displacement::Deflection { span: 0 })];
        if self.spans.is_empty() {
            let at = 2 + 4 * self.deck_mirror.len();
            slots.push((at, Displacement::LeftRotation { span: 0 }));
            slots.push((at + 1, Displacement::RightRotation { span: 0 }));
        } else {
            let mut at = 2;
            for (span, ob) in self.spans.iter().enumerate() {
                slots.push((at, Displacement::Deflection { span }));
                at += 2 + 2 * ob.deck_x.len();
                slots.push((at, Displacement::LeftRotation { span }));
                slots.push((at + 1, Displacement::RightRotation { span }));
                at += 2;
            }
        }
        slots
    }

    /// The projections of (q, q̈) into `out` (length [`Recorder::projections`]): the same
    /// values the peaks are taken of; with (q̇, q⃛) their time derivatives.
    pub(crate) fn project_plain(&self, q: &[f64], qdd: &[f64], out: &mut [f64]) {
        let n = self.n;
        self.project(Baseline::default(), &q[..n], &qdd[..n], out);
    }

    /// The displacement outputs, in the order of [`Recorder::displacement_slots`].
    pub(crate) fn displacement_outputs(&self) -> Vec<Displacement> {
        self.displacement_slots().map(|(_, d)| d).collect()
    }

    /// The displacement outputs of modal coordinates `q` (same order).
    pub(crate) fn displacements(&mut self, q: &[f64], out: &mut [f64]) {
        let n = self.n;
        let mut proj = std::mem::take(&mut self.proj);
        self.project(Baseline::default(), &q[..n], &q[..n], &mut proj);
        for ((slot, _), o) in self.displacement_slots().zip(out.iter_mut()) {
            *o = proj[slot];
        }
        self.proj = proj;
    }

    /// Per car: its comfort window [t_in, t_out] (simulation time), the state index of its
    /// bounce, and its three meters (Sperling, W_k, unweighted).
    pub(crate) fn car_meters(&self) -> impl Iterator<Item = ((f64, f64), usize, [&Meter; 3])> + '_ {
        self.meters
            .iter()
            .zip(&self.body_dofs)
            .map(|(m, d)| ((m.3, m.4), d.0, [&m.0, &m.1, &m.2]))
    }

    /// The entries of the state vectors (u and ü) that [`Recorder::observe_projected`] reads
    /// besides the projections: every car body's bounce and pitch.
    pub(crate) fn state_read(&self) -> Vec<usize> {
        let mut need: Vec<usize> = Vec::new();
        for &(o, op) in &self.body_dofs {
            need.push(o);
            need.extend(op);
        }
        need.sort_unstable();
        need.dedup();
        need
    }

    /// Hand back car `c`'s meter `k` totals (the batched integration).
    pub(crate) fn set_meter_totals(
        &mut self,
        c: usize,
        k: usize,
        (sum_sq, count, quiet): (f64, usize, bool),
    ) {
        let m = &mut self.meters[c];
        [&mut m.0, &mut m.1, &mut m.2][k].set_totals(sum_sq, count, quiet);
    }

    /// Length of the projection vector of [`Recorder::project`].
    pub(crate) fn projections(&self) -> usize {
        if self.spans.is_empty() {
            2 + 4 * self.deck_mirror.len() + 2
        } else {
            2 + self
                .spans
                .iter()
                .map(|ob| 4 + 2 * ob.deck_x.len())
                .sum::<usize>()
        }
    }

    /// What the summary takes of each projection of [`Recorder::project`]: `Some((group,
    /// abs))` when a peak of the summary is the largest value (`abs`: the largest magnitude) over
    /// time of the projections of `group`, None when no peak reads it (the mirror entries of a
    /// deck point without a mirror). The exact modal solver's peaks-only pass
    /// (`solve::exact_modal::sines`) observes the instants where each group peaks, and must
    /// follow [`Recorder::observe_projected`]: a new projection needs its group here.
    pub(crate) fn peak_groups(&self) -> Vec<Option<(usize, bool)>> {
        let mut g = vec![Some((0, false)), Some((1, true))];
        if self.spans.is_empty() {
            // deck rows: (band at x, band at L − x, all at x, all at L − x); the mirror entries
            // of an unpaired row are not read
            for &paired in &self.deck_mirror {
                let m = |group| paired.then_some((group, true));
                g.extend([Some((2, true)), m(2), Some((3, true)), m(3)]);
            }
            g.extend([Some((4, true)), Some((5, true))]);
        } else {
            let mut next = 2;
            for ob in &self.spans {
                let (w, a, all, band, left, right) =
                    (next, next + 1, next + 2, next + 3, next + 4, next + 5);
                next += 6;
                g.extend([Some((w, false)), Some((a, true))]);
                for _ in &ob.deck_x {
                    g.extend([Some((all, true)), Some((band, true))]);
                }
                g.extend([Some((left, true)), Some((right, true))]);
            }
        }
        debug_assert_eq!(g.len(), self.projections());
        g
    }

    /// Whether every instant must be observed: a history is recorded.
    pub(crate) fn records_history(&self) -> bool {
        self.history.is_some()
    }

    /// The modal projections of (q, q̈) the peaks need: mid-span deflection and acceleration;
    /// one span: per deck row (band at x, band at L − x, all modes at x, at L − x) then the two
    /// end rotations (signed); several spans: per span (deflection, acceleration, per deck
    /// point (all modes, band), left and right end rotation, signed).
    #[inline(always)]
    fn project<L: Lanes>(&self, lanes: L, q: &[f64], qdd: &[f64], out: &mut [f64]) {
        let n = self.n;
        out[0] = simd::dot(lanes, &self.mid_phi, q);
        out[1] = simd::dot(lanes, &self.mid_phi, qdd);
        let mut at = 2;
        if self.spans.is_empty() {
            // deck accelerations: one pass per mirror pair, odd and even modes apart, the
            // EN 1990 band being the modes up to `deck_modes`
            let m = self.deck_modes.min(n);
            for phi in self.deck_phi.chunks_exact(n) {
                let (mut odd, mut even) = (0.0, 0.0); // modes j = 1, 3, … and 2, 4, …
                for j in 0..m {
                    if j % 2 == 0 {
                        odd += phi[j] * qdd[j];
                    } else {
                        even += phi[j] * qdd[j];
                    }
                }
                out[at] = odd + even;
                out[at + 1] = odd - even;
                let (lane0, lane1) = lane_sums(lanes, &phi[m..], &qdd[m..]);
                let (o, e) = if m.is_multiple_of(2) {
                    (lane0, lane1)
                } else {
                    (lane1, lane0)
                };
                let (odd, even) = (odd + o, even + e);
                out[at + 2] = odd + even;
                out[at + 3] = odd - even;
                at += 4;
            }
            // φ′_j(0) = jπ/L, φ′_j(L) = (−1)^j jπ/L: one pass, odd and even modes apart
            let (odd, even) = lane_sums(lanes, &self.end_dphi, q);
            out[at] = odd + even;
            out[at + 1] = even - odd;
        } else {
            for ob in &self.spans {
                let r = ob.modes.clone();
                let (q, qdd) = (&q[r.clone()], &qdd[r]);
                let m = q.len();
                out[at] = simd::dot(lanes, &ob.mid, q);
                out[at + 1] = simd::dot(lanes, &ob.mid, qdd);
                at += 2;
                for p in 0..ob.deck_x.len() {
                    let rows = p * m..(p + 1) * m;
                    out[at] = simd::dot(lanes, &ob.deck_all[rows.clone()], qdd);
                    out[at + 1] = simd::dot(lanes, &ob.deck_band[rows], qdd);
                    at += 2;
                }
                out[at] = simd::dot(lanes, &ob.ends[0], q);
                out[at + 1] = simd::dot(lanes, &ob.ends[1], q);
                at += 2;
            }
        }
    }

    /// [`Recorder::project`] of four jobs at once, lane l of every vector for job l: each lane
    /// the same operations in the same order (the batched integration).
    #[inline(always)]
    pub(crate) fn project_lanes<L: Lanes>(
        &self,
        l: L,
        q: &[[f64; 4]],
        qdd: &[[f64; 4]],
        out: &mut [[f64; 4]],
    ) {
        use crate::numeric::simd::{lane_sums as lsums, ldot};
        let n = self.n;
        l.store(ldot(l, &self.mid_phi, q), &mut out[0]);
        l.store(ldot(l, &self.mid_phi, qdd), &mut out[1]);
        let mut at = 2;
        if self.spans.is_empty() {
            let m = self.deck_modes.min(n);
            for phi in self.deck_phi.chunks_exact(n) {
                let (mut odd, mut even) = (l.zero(), l.zero());
                for j in 0..m {
                    let t = l.mul(l.splat(phi[j]), l.load(&qdd[j]));
                    if j % 2 == 0 {
                        odd = l.add(odd, t);
                    } else {
                        even = l.add(even, t);
                    }
                }
                l.store(l.add(odd, even), &mut out[at]);
                l.store(l.sub(odd, even), &mut out[at + 1]);
                let (lane0, lane1) = lsums(l, &phi[m..], &qdd[m..]);
                let (o, e) = if m.is_multiple_of(2) {
                    (lane0, lane1)
                } else {
                    (lane1, lane0)
                };
                let (odd, even) = (l.add(odd, o), l.add(even, e));
                l.store(l.add(odd, even), &mut out[at + 2]);
                l.store(l.sub(odd, even), &mut out[at + 3]);
                at += 4;
            }
            let (odd, even) = lsums(l, &self.end_dphi, q);
            l.store(l.add(odd, even), &mut out[at]);
            l.store(l.sub(even, odd), &mut out[at + 1]);
        } else {
            for ob in &self.spans {
                let r = ob.modes.clone();
                let (q, qdd) = (&q[r.clone()], &qdd[r]);
                let m = q.len();
                l.store(ldot(l, &ob.mid, q), &mut out[at]);
                l.store(ldot(l, &ob.mid, qdd), &mut out[at + 1]);
                at += 2;
                for p in 0..ob.deck_x.len() {
                    let rows = p * m..(p + 1) * m;
                    l.store(ldot(l, &ob.deck_all[rows.clone()], qdd), &mut out[at]);
                    l.store(ldot(l, &ob.deck_band[rows], qdd), &mut out[at + 1]);
                    at += 2;
                }
                l.store(ldot(l, &ob.ends[0], q), &mut out[at]);
                l.store(ldot(l, &ob.ends[1], q), &mut out[at + 1]);
                at += 2;
            }
        }
    }

    /// Update the peaks, meters and history from the state at `t_sim`: `u`, `a` the state,
    /// `proj` the projections of [`Recorder::project`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn observe_projected(
        &mut self,
        model: &Model,
        t_sim: f64,
        u: Strided,
        a: Strided,
        contact: &[f64],
        nominal: bool,
        proj: &[f64],
    ) -> Result<(), SolveError> {
        let s = &mut self.summary;
        let t_rep = t_sim - model.t_shift_s;
        let (w_mid, a_mid) = (proj[0], proj[1]);
        raise(
            &mut s.max_midspan_deflection_m,
            &mut s.time_of_max_deflection_s,
            w_mid,
            t_rep,
        );
        raise(
            &mut s.max_midspan_accel_m_s2,
            &mut s.time_of_max_midspan_accel_s,
            a_mid.abs(),
            t_rep,
        );
        if self.spans.is_empty() {
            self.observe_single_span(&proj[2..], t_rep);
        } else {
            self.observe_series(&proj[2..], t_rep);
        }
        let s = &mut self.summary;
        if self.has_cars {
            for (c, peaks) in s.cars.iter_mut().enumerate() {
                let (o, op) = self.body_dofs[c];
                let (acc, pitch_acc) = (a.get(o).abs(), op.map_or(0.0, |p| a.get(p).abs()));
                peaks.max_body_accel_whole_run_m_s2 = peaks.max_body_accel_whole_run_m_s2.max(acc);
                peaks.max_body_pitch_accel_whole_run_rad_s2 =
                    peaks.max_body_pitch_accel_whole_run_rad_s2.max(pitch_acc);
                s.max_car_body_accel_whole_run_m_s2 = s.max_car_body_accel_whole_run_m_s2.max(acc);
                s.max_car_body_pitch_accel_whole_run_rad_s2 =
                    s.max_car_body_pitch_accel_whole_run_rad_s2.max(pitch_acc);
                // on the bridge: the car's comfort window [t_in, t_out]
                let (t_in, t_out) = (self.meters[c].3, self.meters[c].4);
                if t_sim < t_in - 1e-12 || t_sim > t_out + 1e-12 {
                    continue;
                }
                peaks.max_body_displacement_m = peaks.max_body_displacement_m.max(u.get(o).abs());
                peaks.max_body_pitch_rad = peaks
                    .max_body_pitch_rad
                    .max(op.map_or(0.0, |p| u.get(p).abs()));
                peaks.max_body_accel_m_s2 = peaks.max_body_accel_m_s2.max(acc);
                peaks.max_body_pitch_accel_rad_s2 =
                    peaks.max_body_pitch_accel_rad_s2.max(pitch_acc);
                if acc > s.max_car_body_accel_m_s2 {
                    s.max_car_body_accel_m_s2 = acc;
                    s.time_of_max_car_body_accel_s = t_rep;
                    s.car_of_max_car_body_accel = c + 1;
                }
                s.max_car_body_pitch_accel_rad_s2 =
                    s.max_car_body_pitch_accel_rad_s2.max(pitch_acc);
            }
        }
        // contact forces (computed by the kernel; constant ones once, at the first instant)
        if !(self.contact_constant && s.min_contact_force_n.is_finite()) {
            self.observe_contact(contact, t_rep)?;
        }
        self.record(model, t_sim, t_rep, u, a, nominal, (w_mid, a_mid));
        Ok(())
    }

    /// The deck and end-rotation peaks of a single span from its projections after mid-span
    /// (`proj`: each deck point's band and all-mode accelerations with its mirror's, then the
    /// two end rotations).
    #[inline(always)]
    fn observe_single_span(&mut self, proj: &[f64], t_rep: f64) {
        let s = &mut self.summary;
        let mut at = 0;
        let (mut band_max, mut all_max) = (0.0f64, 0.0f64);
        let mut band_at = 0.0;
        for (&paired, xs) in self.deck_mirror.iter().zip(&self.deck_x) {
            let band = [proj[at], proj[at + 1]];
            let all = [proj[at + 2], proj[at + 3]];
            at += 4;
            let k = if paired { 2 } else { 1 };
            for ((b, x), p) in band.iter().zip(&all).zip(xs).take(k) {
                if b.abs() > band_max {
                    band_max = b.abs();
                    band_at = *p;
                }
                all_max = all_max.max(x.abs());
            }
        }
        if band_max > s.max_deck_accel_en1990_m_s2 {
            s.max_deck_accel_en1990_m_s2 = band_max;
            s.time_of_max_deck_accel_en1990_s = t_rep;
            s.position_of_max_deck_accel_en1990_m = band_at;
        }
        s.max_deck_accel_m_s2 = s.max_deck_accel_m_s2.max(all_max);
        let sp = &mut s.spans[0];
        let (r0, r1) = (proj[at].abs(), proj[at + 1].abs());
        sp.max_left_end_rotation_rad = sp.max_left_end_rotation_rad.max(r0);
        sp.max_right_end_rotation_rad = sp.max_right_end_rotation_rad.max(r1);
    }

    /// The per-span peaks of a series of spans from their projections after the bridge's
    /// mid-span (`proj`: per span its mid-span deflection and acceleration, each deck point's
    /// all-mode and band accelerations, its two end rotations).
    #[inline(always)]
    fn observe_series(&mut self, proj: &[f64], t_rep: f64) {
        let s = &mut self.summary;
        let mut at = 0;
        for (i, (ob, sp)) in self.spans.iter().zip(s.spans.iter_mut()).enumerate() {
            let (w, acc) = (proj[at], proj[at + 1]);
            at += 2;
            self.span_now[2 * i] = w;
            self.span_now[2 * i + 1] = acc;
            raise(
                &mut sp.max_midspan_deflection_m,
                &mut sp.time_of_max_deflection_s,
                w,
                t_rep,
            );
            raise(
                &mut sp.max_midspan_accel_m_s2,
                &mut sp.time_of_max_midspan_accel_s,
                acc.abs(),
                t_rep,
            );
            for &x in &ob.deck_x {
                let (all, band) = (proj[at].abs(), proj[at + 1].abs());
                at += 2;
                sp.max_deck_accel_m_s2 = sp.max_deck_accel_m_s2.max(all);
                if band > sp.max_deck_accel_en1990_m_s2 {
                    sp.max_deck_accel_en1990_m_s2 = band;
                    sp.time_of_max_deck_accel_en1990_s = t_rep;
                    sp.position_of_max_deck_accel_en1990_m = x;
                }
            }
            let (r0, r1) = (proj[at].abs(), proj[at + 1].abs());
            at += 2;
            sp.max_left_end_rotation_rad = sp.max_left_end_rotation_rad.max(r0);
            sp.max_right_end_rotation_rad = sp.max_right_end_rotation_rad.max(r1);
        }
    }

    /// The contact forces of an instant: their extremes, and a loss of contact.
    #[inline(always)]
    fn observe_contact(&mut self, contact: &[f64], t_rep: f64) -> Result<(), SolveError> {
        let s = &mut self.summary;
        self.contact_n.copy_from_slice(contact);
        let (lo, hi) = contact
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &nk| {
                (lo.min(nk), hi.max(nk))
            });
        if lo < s.min_contact_force_n {
            s.min_contact_force_n = lo;
            s.time_of_min_contact_force_s = t_rep;
            s.wheel_of_min_contact_force = contact.iter().position(|&nk| nk == lo).unwrap_or(0) + 1;
        }
        s.max_contact_force_n = s.max_contact_force_n.max(hi);
        if lo < 0.0 {
            if !s.contact_loss && self.fail_on_contact_loss {
                let k = contact.iter().position(|&nk| nk < 0.0).unwrap_or(0);
                return Err(SolveError::ContactLoss {
                    wheel: k + 1,
                    force_n: contact[k],
                    time_s: t_rep,
                });
            }
            s.contact_loss = true;
        }
        Ok(())
    }

    /// The meters and the history row of an instant.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn record(
        &mut self,
        model: &Model,
        t_sim: f64,
        t_rep: f64,
        u: Strided,
        a: Strided,
        nominal: bool,
        (w_mid, a_mid): (f64, f64),
    ) {
        if nominal {
            for (c, m) in self.meters.iter_mut().enumerate() {
                if self.external_meters || t_sim > m.4 + 1e-12 {
                    continue; // the car's window is over: its meters are final
                }
                let acc = a.get(self.body_dofs[c].0);
                let inside = t_sim >= m.3 - 1e-12;
                m.0.push(acc, inside);
                m.1.push(acc, inside);
                m.2.push(acc, inside);
            }
            if let Some(h) = &mut self.history {
                h.data.extend_from_slice(&[t_rep, w_mid, a_mid]);
                h.data.extend_from_slice(&self.span_now);
                for &(o, op) in &self.body_dofs {
                    let (p, pa) = op.map_or((0.0, 0.0), |p| (u.get(p), a.get(p)));
                    h.data.extend_from_slice(&[u.get(o), a.get(o), p, pa]);
                }
                for w in model.train.units[0].wheels.clone() {
                    h.data.push(self.contact_n[w]);
                }
                if let Some(r) = &self.rail_m {
                    for w in model.train.units[0].wheels.clone() {
                        h.data.push(r[w]);
                    }
                }
            }
        }
    }

    /// The forces of the seats on the deck at the instant observed next (a track layer).
    pub(crate) fn set_deck_loads(&mut self, loads: impl Iterator<Item = (f64, f64)>) {
        if let Some(d) = &mut self.deck_loads {
            d.clear();
            d.extend(loads);
        }
    }

    /// The rail's deflection under every wheel at the instant observed next (a track layer).
    pub(crate) fn set_rail_deflections(&mut self, rail_m: &[f64]) {
        if let Some(r) = &mut self.rail_m {
            r.copy_from_slice(rail_m);
        }
    }

    /// The contact forces will be the same at every instant (moving forces): the recorder
    /// takes their extremes at the first and skips them after.
    pub(crate) fn set_contact_constant(&mut self) {
        self.contact_constant = true;
    }

    /// Finish: DAF and bookkeeping.
    ///
    /// `static_max`: the static mid-span deflection of each span.
    pub fn finish(
        mut self,
        model: &Model,
        static_max: &[f64],
        steps: usize,
    ) -> (Summary, Option<History>) {
        if let Some(f) = self.forces.take() {
            self.summary.forces = f.into_peaks();
        }
        let (lo, hi) = crate::model::track::D1_WAVELENGTHS_M;
        self.summary.track_sigma_d1_m =
            model.track.band_sigma_m(0.0, model.bridge.length_m, lo, hi);
        let s = &mut self.summary;
        let ratio = |d: f64, st: f64| if st != 0.0 { d / st } else { f64::NAN };
        if self.spans.is_empty() {
            s.static_midspan_deflection_m = static_max[0];
            s.daf = ratio(s.max_midspan_deflection_m, static_max[0]);
            let sp = &mut s.spans[0];
            sp.static_midspan_deflection_m = static_max[0];
            sp.daf = s.daf;
            sp.max_midspan_deflection_m = s.max_midspan_deflection_m;
            sp.time_of_max_deflection_s = s.time_of_max_deflection_s;
            sp.max_midspan_accel_m_s2 = s.max_midspan_accel_m_s2;
            sp.time_of_max_midspan_accel_s = s.time_of_max_midspan_accel_s;
            sp.max_deck_accel_m_s2 = s.max_deck_accel_m_s2;
            sp.max_deck_accel_en1990_m_s2 = s.max_deck_accel_en1990_m_s2;
            sp.time_of_max_deck_accel_en1990_s = s.time_of_max_deck_accel_en1990_s;
            sp.position_of_max_deck_accel_en1990_m = s.position_of_max_deck_accel_en1990_m;
        } else {
            // the top level: the maxima over the spans, and which span
            for (sp, &st) in s.spans.iter_mut().zip(static_max) {
                sp.static_midspan_deflection_m = st;
                sp.daf = ratio(sp.max_midspan_deflection_m, st);
            }
            let spans = &s.spans;
            let top = |f: &dyn Fn(&SpanPeaks) -> f64| {
                let (mut best, mut at) = (f64::NEG_INFINITY, 0);
                for (i, sp) in spans.iter().enumerate() {
                    if f(sp) > best {
                        (best, at) = (f(sp), i);
                    }
                }
                at
            };
            let i_daf = top(&|sp| {
                if sp.daf.is_nan() {
                    f64::NEG_INFINITY
                } else {
                    sp.daf
                }
            });
            let i_w = top(&|sp| sp.max_midspan_deflection_m);
            let i_deck = top(&|sp| sp.max_deck_accel_en1990_m_s2);
            let i_acc = top(&|sp| sp.max_midspan_accel_m_s2);
            s.span_of_max_daf = i_daf + 1;
            s.span_of_max_midspan_deflection = i_w + 1;
            s.span_of_max_deck_accel_en1990 = i_deck + 1;
            s.daf = s.spans[i_daf].daf;
            s.max_midspan_deflection_m = s.spans[i_w].max_midspan_deflection_m;
            s.time_of_max_deflection_s = s.spans[i_w].time_of_max_deflection_s;
            s.static_midspan_deflection_m =
                s.spans[top(&|sp| sp.static_midspan_deflection_m)].static_midspan_deflection_m;
            s.max_midspan_accel_m_s2 = s.spans[i_acc].max_midspan_accel_m_s2;
            s.time_of_max_midspan_accel_s = s.spans[i_acc].time_of_max_midspan_accel_s;
            s.max_deck_accel_m_s2 = s.spans[top(&|sp| sp.max_deck_accel_m_s2)].max_deck_accel_m_s2;
            s.max_deck_accel_en1990_m_s2 = s.spans[i_deck].max_deck_accel_en1990_m_s2;
            s.time_of_max_deck_accel_en1990_s = s.spans[i_deck].time_of_max_deck_accel_en1990_s;
            s.position_of_max_deck_accel_en1990_m =
                s.spans[i_deck].position_of_max_deck_accel_en1990_m;
            s.deck_accel_cutoff_hz = s.spans[i_deck].deck_accel_cutoff_hz;
        }
        if self.spans.is_empty() {
            s.span_of_max_daf = 1;
            s.span_of_max_midspan_deflection = 1;
            s.span_of_max_deck_accel_en1990 = 1;
        }
        for sp in &mut s.spans {
            sp.max_end_rotation_rad = sp
                .max_left_end_rotation_rad
                .max(sp.max_right_end_rotation_rad);
            s.max_end_rotation_rad = s.max_end_rotation_rad.max(sp.max_end_rotation_rad);
        }
        s.steps = steps;
        s.duration_s = model.t_end_s;
        for (c, m) in self.meters.iter().enumerate() {
            let car = &mut s.cars[c];
            car.sperling_wz = comfort::sperling_wz(m.0.rms());
            car.iso2631_wk_rms_m_s2 = m.1.rms();
            car.body_accel_rms_m_s2 = m.2.rms();
            s.sperling_wz = s.sperling_wz.max(car.sperling_wz);
            s.iso2631_wk_rms_m_s2 = s.iso2631_wk_rms_m_s2.max(car.iso2631_wk_rms_m_s2);
            s.car_body_accel_rms_m_s2 = s.car_body_accel_rms_m_s2.max(car.body_accel_rms_m_s2);
        }
        s.comfort = ComfortLevels {
            sncf_0_49_ok: s.max_car_body_accel_m_s2 <= comfort::limits::SNCF_BODY_ACCEL_M_S2,
            en1990_level: comfort::en1990_level(s.max_car_body_accel_m_s2).to_string(),
            deck_ballasted_ok: s.max_deck_accel_en1990_m_s2 <= comfort::limits::DECK_BALLASTED_M_S2,
            deck_ballastless_ok: s.max_deck_accel_en1990_m_s2
                <= comfort::limits::DECK_BALLASTLESS_M_S2,
            sperling_level: comfort::sperling_level(s.sperling_wz).to_string(),
            iso2631_level: comfort::iso2631_level(s.iso2631_wk_rms_m_s2).to_string(),
        };
        (self.summary, self.history)
    }
}

/// The mode rows of a single span's observed points (empty for a series of spans, whose
/// spans observe themselves): mid-span, the deck points in mirror pairs about mid-span, the
/// slope at the left end.
struct SingleSpanRows {
    mid_phi: Vec<f64>,
    deck_phi: Vec<f64>,
    deck_mirror: Vec<bool>,
    deck_x: Vec<[f64; 2]>,
    end_dphi: Vec<f64>,
}

/// The mode rows, value and slope, of span `s` at `x`.
fn rows3(br: &crate::model::bridge::Bridge, s: usize, x: f64) -> (Vec<f64>, Vec<f64>) {
    let n = br.modes();
    let (mut p, mut d, mut dd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    br.shapes3_in_span(s, x, &mut p, &mut d, &mut dd);
    (p, d)
}

fn single_span_rows(model: &Model) -> SingleSpanRows {
    let n = model.modes();
    let br = &model.bridge;
    let mut mid_phi = vec![0.0; n];
    br.shapes(br.spans[0].midspan_m(), &mut mid_phi);
    // deck points grouped in mirror pairs about mid-span (a point without a mirror
    // among the others stands alone)
    let (mut deck_phi, mut deck_mirror, mut deck_x) = (Vec::new(), Vec::new(), Vec::new());
    let pts: &[f64] = if br.is_single_span() {
        &br.spans[0].deck_points_m
    } else {
        &[]
    };
    let span_l = br.length_m;
    let tol = 1e-9 * span_l;
    let mut used = vec![false; pts.len()];
    for (p, &x) in pts.iter().enumerate() {
        if used[p] {
            continue;
        }
        used[p] = true;
        let mirror = (0..pts.len())
            .find(|&o| !used[o] && (pts[o] - (span_l - x)).abs() <= tol && x < pts[o]);
        if let Some(o) = mirror {
            used[o] = true;
        }
        let mut row = vec![0.0; n];
        br.shapes(x, &mut row);
        deck_phi.extend(row);
        deck_mirror.push(mirror.is_some());
        deck_x.push([x, span_l - x]);
    }
    let end_dphi = if br.is_single_span() {
        rows3(br, 0, 0.0).1
    } else {
        vec![]
    };
    SingleSpanRows {
        mid_phi,
        deck_phi,
        deck_mirror,
        deck_x,
        end_dphi,
    }
}

/// The observers of each span of a series (none for a single span): mid-span, the deck points
/// (all modes and the EN 1990 band), the end slopes, in the span's modes.
fn span_observers(model: &Model) -> Vec<SpanObs> {
    let br = &model.bridge;
    if br.is_single_span() {
        vec![]
    } else {
        br.spans
            .iter()
            .enumerate()
            .map(|(s, sp)| {
                let r = sp.modes.clone();
                let (mut deck_all, mut deck_band) = (Vec::new(), Vec::new());
                for &x in &sp.deck_points_m {
                    let p = rows3(br, s, x).0;
                    deck_all.extend_from_slice(&p[r.clone()]);
                    deck_band.extend(r.clone().map(
                        |j| {
                            if br.in_deck_band[j] {
                                p[j]
                            } else {
                                0.0
                            }
                        },
                    ));
                }
                SpanObs {
                    mid: rows3(br, s, sp.midspan_m()).0[r.clone()].to_vec(),
                    deck_all,
                    deck_band,
                    deck_x: sp.deck_points_m.clone(),
                    ends: [
                        rows3(br, s, sp.start_m).1[r.clone()].to_vec(),
                        rows3(br, s, sp.end_m()).1[r.clone()].to_vec(),
                    ],
                    modes: r,
                }
            })
            .collect()
    }
}

/// The history's columns and its storage for the passage's nominal steps.
fn history_columns(model: &Model) -> History {
    let br = &model.bridge;
    let has_cars = model.train.has_bodies();
    let mut cols: Vec<String> = ["t_s", "midspan_deflection_m", "midspan_accel_m_s2"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    if !br.is_single_span() {
        for i in 1..=br.spans.len() {
            cols.push(format!("span{i}_midspan_deflection_m"));
            cols.push(format!("span{i}_midspan_accel_m_s2"));
        }
    }
    if has_cars {
        for c in 1..=model.train.bodies.len() {
            for s in ["z_m", "accel_m_s2", "pitch_rad", "pitch_accel_rad_s2"] {
                cols.push(format!("car{c}_{s}"));
            }
        }
    }
    for w in model.train.units[0].wheels.clone() {
        cols.push(format!("wheel{}_contact_n", w + 1));
    }
    if model.track_layer.is_some() {
        for w in model.train.units[0].wheels.clone() {
            cols.push(format!("wheel{}_rail_deflection_m", w + 1));
        }
    }
    let rows = model.nominal_steps() + 2;
    History {
        data: Vec::with_capacity(rows * cols.len()),
        columns: cols,
    }
}

/// The summary before the first observation: every peak at its identity, the passage's
/// constants (frequencies, critical speeds, axles, spans) filled.
fn empty_summary(model: &Model) -> Summary {
    let br = &model.bridge;
    let nc = model.train.bodies.len();
    Summary {
        min_contact_force_n: f64::INFINITY,
        max_contact_force_n: f64::NEG_INFINITY,
        max_midspan_deflection_m: f64::NEG_INFINITY,
        first_frequency_hz: br.first_frequency_hz(),
        deck_accel_cutoff_hz: br.deck_cutoff_hz,
        critical_speeds_m_s: model.critical_speeds_m_s(),
        cars: vec![CarPeaks::default(); nc],
        axle_positions_m: model.train.wheels.iter().map(|w| w.offset_m).collect(),
        static_axle_loads_n: model.train.wheels.iter().map(|w| w.static_load_n).collect(),
        modes_hz: br.frequencies_hz(),
        spans: br
            .spans
            .iter()
            .map(|sp| SpanPeaks {
                start_m: sp.start_m,
                length_m: sp.length_m,
                max_midspan_deflection_m: f64::NEG_INFINITY,
                deck_accel_cutoff_hz: sp.deck_cutoff_hz,
                ..SpanPeaks::default()
            })
            .collect(),
        ..Summary::default()
    }
}

/// Each car's comfort meters (Sperling, ISO W_k, unweighted) with the window its body is over
/// the bridge.
fn car_meters(model: &Model) -> Vec<(Meter, Meter, Meter, f64, f64)> {
    let br = &model.bridge;
    let nc = model.train.bodies.len();
    let dt = model.solver.dt_s;
    let sperling = comfort::sperling_sections();
    let wk = comfort::iso_wk_sections();
    // the unweighted meter runs no section (a unit section would return its input)
    let unit: [comfort::Analog; 0] = [];
    let v = model.speed_m_s.max(f64::MIN_POSITIVE);
    (0..nc)
        .map(|c| {
            let (first, last) = model.train.bodies[c].axles_m;
            let t_in = (first - model.x_front0_m) / v;
            let t_out = (br.length_m + last - model.x_front0_m) / v;
            (
                Meter::new(&sperling, dt),
                Meter::new(&wk, dt),
                Meter::new(&unit, dt),
                t_in,
                t_out,
            )
        })
        .collect()
}
