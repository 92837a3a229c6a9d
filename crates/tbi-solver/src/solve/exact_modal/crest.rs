//! The crest search of the exact modal solvers, shared by the sine modes and the decks whose
//! modes are not sines (module docs of [`super::sines`] tell the method): the recorder's peak
//! groups as projections over (q, q̈) with their static corrections ([`Projections`]), the
//! per-sample tracking of each projection's largest sample and of its local maxima within the
//! crest band ([`Tracker`]), and the refinement of those maxima between the samples
//! ([`Tracker::refine`]) on the solver's own rates ([`Rates`]: closed-form phasors on sine
//! modes, the cubic sub-steps elsewhere).

use super::Correction;
use crate::model::statics::{StaticTrace, TraceCursor};
use crate::model::track::Side;
use crate::model::Model;
use crate::numeric::simd::Lanes;
use crate::observe::response::Recorder;

/// A local maximum of the samples of projection `i` (its samples n − 1, n, n + 1 `y`), with the
/// two steps around it: (start, length, the interval (or step) whose state holds over it, whether
/// it ends at a crossing).
pub(super) struct Candidate {
    pub(super) i: usize,
    pub(super) y: [f64; 3],
    pub(super) windows: [(f64, f64, usize, bool); 2],
}

/// The projections of the crest search: [`Columns`], each projection's peak group (its slot
/// padded to whole chunks of four; `(group, compared by magnitude)`), and each force output's
/// static extremes.
pub(super) struct Projections {
    pub(super) cols: Columns,
    pub(super) groups: Vec<Option<(usize, bool)>>,
    pub(super) force_statics: Vec<(f64, f64)>,
}

impl Projections {
    pub(super) fn new(model: &Model, rec: &mut Recorder, correction: &Correction) -> Projections {
        // each projection's columns over q_j and q̈_j (the projections are linear in both), mode
        // by mode: proj = Σ_j col_q[j] q_j + col_a[j] q̈_j (the statically corrected ones plus
        // their correction); the projections that read q (the displacements) first, so that the
        // accelerations' columns over q — zeros — are skipped
        let axles = model.train.axle_loads();
        let (br, n) = (&model.bridge, model.modes());
        let slots: Vec<usize> = rec.displacement_slots().map(|(s, _)| s).collect();
        let mut groups = rec.peak_groups();
        let np0 = groups.len();
        let (mut cq, mut ca) = (vec![vec![0.0; n]; np0], vec![vec![0.0; n]; np0]);
        let (mut unit, zero, mut col) = (vec![0.0; n], vec![0.0; n], vec![0.0; np0]);
        for j in 0..n {
            unit.fill(0.0);
            unit[j] = 1.0;
            rec.project_plain(&unit, &zero, &mut col);
            for (c, &x) in cq.iter_mut().zip(&col) {
                c[j] = x;
            }
            rec.project_plain(&zero, &unit, &mut col);
            for (c, &x) in ca.iter_mut().zip(&col) {
                c[j] = x;
            }
        }
        // (slot, row over F, trace) of each corrected projection, before the permutation
        let mut corrected: Vec<(usize, Vec<f64>, Option<StaticTrace>)> = slots
            .iter()
            .enumerate()
            .map(|(d, &slot)| {
                let trace = correction
                    .lines
                    .as_ref()
                    .map(|lines| StaticTrace::new(lines, d, &axles));
                let row = if trace.is_some() {
                    correction.rows[d].clone()
                } else {
                    vec![0.0; n]
                };
                (slot, row, trace)
            })
            .collect();
        // the force outputs: y = Σ_k P_k η(x_k) + Σ_j r_j (q_j − F_j/(M_j ω_j²)), twice (its
        // largest, and its largest negated: the smallest), each a group of its own
        let mut force_statics = Vec::new();
        if let Some(f) = &correction.forces {
            let (lines, rows, correct) = f.parts();
            let mut next = groups.iter().flatten().map(|g| g.0 + 1).max().unwrap_or(0);
            for (i, r) in rows.iter().enumerate() {
                let trace = StaticTrace::new(lines, i, &axles);
                let negated = trace.negated();
                // its static extremes, exact over every position of the train
                force_statics.push((trace.max().0, -negated.max().0));
                for (sign, tr) in [(1.0, trace), (-1.0, negated)] {
                    let slot = groups.len();
                    groups.push(Some((next, false)));
                    cq.push(r.iter().map(|x| sign * x).collect());
                    ca.push(vec![0.0; n]);
                    let row: Vec<f64> = (0..n)
                        .map(|j| {
                            let k = br.modal_mass_kg[j] * br.omega[j] * br.omega[j];
                            if correct {
                                sign * r[j] / k
                            } else {
                                0.0
                            }
                        })
                        .collect();
                    corrected.push((slot, row, correct.then_some(tr)));
                    next += 1;
                }
            }
        }
        let np = groups.len();
        let is_corrected = |i: usize| corrected.iter().any(|c| c.0 == i);
        let reads_q = |i: usize| cq[i].iter().any(|&x| x != 0.0) || is_corrected(i);
        let mut perm: Vec<usize> = (0..np).filter(|&i| reads_q(i)).collect();
        let ncq = perm.len().div_ceil(4);
        perm.extend((0..np).filter(|&i| !reads_q(i)));
        let at = |i: usize| perm.iter().position(|&p| p == i).expect("a projection");
        let chunks = np.div_ceil(4);
        let (mut col_q, mut col_a) = (vec![[0.0; 4]; ncq * n], vec![[0.0; 4]; chunks * n]);
        for (r, &i) in perm.iter().enumerate() {
            for j in 0..n {
                if r / 4 < ncq {
                    col_q[(r / 4) * n + j][r % 4] = cq[i][j];
                }
                col_a[(r / 4) * n + j][r % 4] = ca[i][j];
            }
        }
        let corrected = corrected
            .into_iter()
            .map(|(slot, row, trace)| Corrected {
                slot: at(slot),
                row,
                trace,
            })
            .collect();
        // padded to whole chunks with projections no peak reads
        let mut permuted: Vec<Option<(usize, bool)>> = perm.iter().map(|&i| groups[i]).collect();
        permuted.resize(chunks * 4, None);
        groups = permuted;
        let cols = Columns {
            n,
            ncq,
            col_q,
            col_a,
            corrected,
        };
        Projections {
            cols,
            groups,
            force_statics,
        }
    }
}

/// A projection with a static part: its position, its row over the modal forces (the kept
/// modes' static part, subtracted) and its static trace under the whole train (none without
/// the correction).
pub(super) struct Corrected {
    pub(super) slot: usize,
    pub(super) row: Vec<f64>,
    pub(super) trace: Option<StaticTrace>,
}

/// The projections as columns over q and q̈, four projections at a time (padded to a multiple
/// of four), mode by mode: chunk c's column over mode j at `c n + j`; the first `ncq` chunks
/// hold every projection that reads q (the displacements and forces), so the others skip their
/// zero columns over q.
pub(super) struct Columns {
    pub(super) n: usize,
    ncq: usize,
    col_q: Vec<[f64; 4]>,
    col_a: Vec<[f64; 4]>,
    pub(super) corrected: Vec<Corrected>,
}

impl Columns {
    /// Projection i's columns over q_j and q̈_j.
    pub(super) fn coef(&self, i: usize, j: usize) -> (f64, f64) {
        let (c, l) = (i / 4, i % 4);
        let q = if c < self.ncq {
            self.col_q[c * self.n + j][l]
        } else {
            0.0
        };
        (q, self.col_a[c * self.n + j][l])
    }

    /// The projections at (q, q̈, F) into `proj` (four at a time), the corrected ones with their
    /// static values `exact` (in the order of `corrected`).
    #[inline(always)]
    pub(super) fn project<L: Lanes>(
        &self,
        l: L,
        (q, qdd, fe): (&[f64], &[f64], &[f64]),
        exact: &[f64],
        proj: &mut [[f64; 4]],
    ) {
        // the common mode counts with the loop over the modes unrolled (the same operations in
        // the same order)
        match self.n {
            1 => self.project_modes::<L, 1>(l, q, qdd, proj),
            2 => self.project_modes::<L, 2>(l, q, qdd, proj),
            3 => self.project_modes::<L, 3>(l, q, qdd, proj),
            4 => self.project_modes::<L, 4>(l, q, qdd, proj),
            5 => self.project_modes::<L, 5>(l, q, qdd, proj),
            6 => self.project_modes::<L, 6>(l, q, qdd, proj),
            7 => self.project_modes::<L, 7>(l, q, qdd, proj),
            8 => self.project_modes::<L, 8>(l, q, qdd, proj),
            9 => self.project_modes::<L, 9>(l, q, qdd, proj),
            10 => self.project_modes::<L, 10>(l, q, qdd, proj),
            11 => self.project_modes::<L, 11>(l, q, qdd, proj),
            12 => self.project_modes::<L, 12>(l, q, qdd, proj),
            _ => self.project_any(l, q, qdd, proj),
        }
        for (k, e) in self.corrected.iter().zip(exact) {
            proj[k.slot / 4][k.slot % 4] +=
                e - k.row.iter().zip(fe).map(|(r, f)| r * f).sum::<f64>();
        }
    }
}

impl Columns {
    /// Σ_j col_a\[j\] q̈_j + col_q\[j\] q_j of every chunk, for N modes.
    #[inline(always)]
    fn project_modes<L: Lanes, const N: usize>(
        &self,
        l: L,
        q: &[f64],
        qdd: &[f64],
        proj: &mut [[f64; 4]],
    ) {
        let (q, qdd): (&[f64; N], &[f64; N]) = (
            q[..N].try_into().expect("N modes"),
            qdd[..N].try_into().expect("N modes"),
        );
        let (xa, xq) = (qdd.map(|x| l.splat(x)), q.map(|x| l.splat(x)));
        for (out, cols) in proj.iter_mut().zip(self.col_a.as_chunks::<N>().0) {
            let mut acc = l.zero();
            for (col, &x) in cols.iter().zip(&xa) {
                acc = l.add(acc, l.mul(l.load(col), x));
            }
            l.store(acc, out);
        }
        // the chunks that read q (the first `ncq`)
        for (out, cols) in proj.iter_mut().zip(self.col_q.as_chunks::<N>().0) {
            let mut acc = l.load(out);
            for (col, &x) in cols.iter().zip(&xq) {
                acc = l.add(acc, l.mul(l.load(col), x));
            }
            l.store(acc, out);
        }
    }

    /// [`Columns::project_modes`] for any number of modes.
    #[inline(always)]
    fn project_any<L: Lanes>(&self, l: L, q: &[f64], qdd: &[f64], proj: &mut [[f64; 4]]) {
        let n = self.n;
        let (qdd, q) = (&qdd[..n], &q[..n]);
        for (out, cols) in proj.iter_mut().zip(self.col_a.chunks_exact(n)) {
            let mut acc = l.zero();
            for (col, &x) in cols.iter().zip(qdd) {
                acc = l.add(acc, l.mul(l.load(col), l.splat(x)));
            }
            l.store(acc, out);
        }
        for (out, cols) in proj.iter_mut().zip(self.col_q.chunks_exact(n)) {
            let mut acc = l.load(out);
            for (col, &x) in cols.iter().zip(q) {
                acc = l.add(acc, l.mul(l.load(col), l.splat(x)));
            }
            l.store(acc, out);
        }
    }
}

/// The fewest samples a period of the fastest component ([`fastest_rad_s`]) the crest search
/// takes: its band ([`crest_band`]) rests on the samples resolving every component, and at
/// under three a period (a 180 Hz mode at Δt = 2 ms) a peak was found 2e-5 low.
pub(crate) const MIN_SAMPLES_PER_PERIOD: f64 = 5.0;

/// The fastest component of the outputs \[rad/s\]: the highest damped mode or, on sine modes,
/// the fastest force (Ω_j = k_j v). (A continuous deck's modal force varies along it no faster
/// than its shapes, β_j v with β_j = (ω_j² m/EI)^¼, below ω_j at the speeds of trains: its modes
/// set the pace.)
fn fastest_rad_s(model: &Model) -> f64 {
    let br = &model.bridge;
    (0..br.modes())
        .map(|j| {
            let wd = br.omega[j] * (1.0 - br.xi[j] * br.xi[j]).sqrt();
            wd.max(br.wavenumber[j] * model.speed_m_s)
        })
        .fold(0.0, f64::max)
}

/// How many samples a step Δt of the outputs takes: one, unless Δt samples the fastest
/// component fewer than [`MIN_SAMPLES_PER_PERIOD`] times a period (modes far above the EN 1990
/// band, 2 kHz at 20 modes of a 5 Hz span); then as many as bring it there.
pub(crate) fn samples_per_step(model: &Model, dt: f64) -> usize {
    let fastest = fastest_rad_s(model);
    let samples = 2.0 * std::f64::consts::PI / (fastest * dt);
    if samples >= MIN_SAMPLES_PER_PERIOD {
        1
    } else {
        (MIN_SAMPLES_PER_PERIOD / samples).ceil() as usize
    }
}

/// The share of an output's largest sampled value above which a crest between two samples is
/// refined: a crest of a component sampled S times a period is seen at ≥ cos(π/S) of its height,
/// so a crest that could carry the maximum is sampled at ≥ cos(π/S) of the largest sample; S is
/// that of the fastest component, at least [`MIN_SAMPLES_PER_PERIOD`] ([`samples_per_step`]),
/// and 5 % is kept in hand.
pub(super) fn crest_band(model: &Model, dt: f64) -> f64 {
    let samples = 2.0 * std::f64::consts::PI / (fastest_rad_s(model) * dt);
    // (below two samples a period no crest is seen at any share: every local maximum kept;
    // the solvers sample at least MIN_SAMPLES_PER_PERIOD times)
    if samples >= 2.0 {
        0.95 * (std::f64::consts::PI / samples).cos()
    } else {
        0.0
    }
}

/// A passage's crest search set up: the crossings its steps end at, whether every sample goes
/// to the recorder too (a history), the projections, the force outputs' static extremes, the
/// tracker and the static traces.
pub(super) struct Search {
    pub(super) events: Vec<f64>,
    pub(super) every: bool,
    pub(super) cols: Columns,
    pub(super) force_statics: Vec<(f64, f64)>,
    pub(super) tracker: Tracker,
    pub(super) traces: Traces,
}

impl Search {
    /// The search of a passage sampled every `dt`, its displacement outputs corrected by
    /// `correction`.
    pub(super) fn new(
        model: &Model,
        rec: &mut Recorder,
        correction: &Correction,
        dt: f64,
    ) -> Search {
        // the steps end at every support crossing (the force's slope jumps there) and, with
        // force outputs at sections, at every section crossing (a shear jumps there)
        let events = if correction.forces.is_some() && !model.bridge.sections_m.is_empty() {
            model.support_and_section_events_s()
        } else {
            model.support_events_s()
        };
        // the projections over (q, q̈) of every peak group, with their static corrections
        let Projections {
            cols,
            groups,
            force_statics,
        } = Projections::new(model, rec, correction);
        let traces = Traces::new(&cols);
        Search {
            events,
            // every sample to the recorder too: its history rows
            every: rec.records_history(),
            cols,
            force_statics,
            tracker: Tracker::new(groups, crest_band(model, dt)),
            traces,
        }
    }
}

/// The static traces of the corrected projections along the passage (a cursor each).
pub(super) struct Traces {
    cursor: Vec<TraceCursor>,
    /// Their values at the last [`Traces::at`], in the order of [`Columns::corrected`].
    pub(super) exact: Vec<f64>,
}

impl Traces {
    pub(super) fn new(cols: &Columns) -> Traces {
        Traces {
            cursor: cols
                .corrected
                .iter()
                .map(|k| {
                    k.trace
                        .as_ref()
                        .map_or_else(TraceCursor::default, |tr| tr.cursor())
                })
                .collect(),
            exact: vec![0.0; cols.corrected.len()],
        }
    }

    /// The traces at t; at a crossing (`after`) their limits just after it, the side the
    /// samples' state takes (a shear or a reaction jumps there, and the position of an axle on
    /// the node is the node only to rounding).
    #[inline(always)]
    pub(super) fn at(&mut self, model: &Model, cols: &Columns, t: f64, after: bool) {
        let s = model.x_front0_m + model.speed_m_s * t;
        let tol = super::sines::crossing_tol_m(model);
        for ((k, c), e) in cols
            .corrected
            .iter()
            .zip(self.cursor.iter_mut())
            .zip(self.exact.iter_mut())
        {
            if let Some(tr) = &k.trace {
                *e = if after {
                    tr.value_after(c, s, tol)
                } else {
                    tr.value_along(c, s)
                };
            }
        }
    }
}

/// What the refinement needs of a solver: bounds of each mode's curvature over an interval
/// (none: every kept maximum is refined), and each mode's rates anywhere inside a step.
pub(super) trait Rates {
    /// Bounds of |q̈_j|, |q⁗_j| and |F̈_j| of every mode over interval (or step) `e`.
    fn bounds(&self, e: usize) -> Option<&[(f64, f64, f64)]>;
    /// Prepare the step [ta, ta + h] of interval (or step) `e` for [`Rates::rates`].
    fn window(&mut self, ta: f64, h: f64, e: usize);
    /// Each mode's (q̇, q⃛, Ḟ) at s into the prepared step.
    fn rates(&mut self, s: f64, out: &mut [(f64, f64, f64)]);
}

/// Each projection's largest sample and its local maxima within the crest band, sample by
/// sample, four projections at a time: the samples n − 1, n and n + 1 (`y_prev`, `y_now`,
/// `y_next`), sample n a candidate once n + 1 is known.
pub(super) struct Tracker {
    pub(super) groups: Vec<Option<(usize, bool)>>,
    chunks: usize,
    sign: Vec<[f64; 4]>,
    best: Vec<[f64; 4]>,
    t_best: Vec<[f64; 4]>,
    keep: f64,
    y_prev: Vec<[f64; 4]>,
    y_now: Vec<[f64; 4]>,
    y_next: Vec<[f64; 4]>,
    /// The projections of the sample to track, filled by [`Columns::project`].
    pub(super) proj: Vec<[f64; 4]>,
    flags: Vec<[f64; 4]>,
    candidates: Vec<Candidate>,
    /// The step before sample n: (start, length, interval).
    prev_step: Option<(f64, f64, usize)>,
    /// Sample n is at a crossing.
    now_is_event: bool,
    t_now: f64,
}

impl Tracker {
    /// A tracker of `groups` (padded to whole chunks) with the crest band `band`.
    pub(super) fn new(groups: Vec<Option<(usize, bool)>>, band: f64) -> Tracker {
        let chunks = groups.len() / 4;
        // a projection's value as its group compares it: x, or its magnitude (the sign bit
        // cleared by a mask of −0.0); projections no peak reads start at +∞ and never take
        // part
        let sign: Vec<[f64; 4]> = groups
            .chunks_exact(4)
            .map(|g| {
                std::array::from_fn(|k| {
                    if matches!(g[k], Some((_, true))) {
                        -0.0
                    } else {
                        0.0
                    }
                })
            })
            .collect();
        // per projection: its largest sample, when, and the interval then
        let best: Vec<[f64; 4]> = groups
            .chunks_exact(4)
            .map(|g| {
                std::array::from_fn(|k| {
                    if g[k].is_some() {
                        f64::NEG_INFINITY
                    } else {
                        f64::INFINITY
                    }
                })
            })
            .collect();
        Tracker {
            groups,
            chunks,
            sign,
            best,
            t_best: vec![[0.0; 4]; chunks],
            // a sample within the band of a largest: at least best − (1 − band)|best|
            keep: 1.0 - band,
            y_prev: vec![[0.0; 4]; chunks],
            y_now: vec![[0.0; 4]; chunks],
            y_next: vec![[0.0; 4]; chunks],
            proj: vec![[0.0; 4]; chunks],
            flags: vec![[0.0; 4]; chunks],
            candidates: Vec::new(),
            prev_step: None,
            now_is_event: false,
            t_now: 0.0,
        }
    }

    fn within(&self, y: f64, best: f64) -> bool {
        y >= best - self.keep * best.abs()
    }

    /// The first sample (t = 0), from [`Tracker::proj`].
    pub(super) fn first(&mut self) {
        let (proj, sign) = (&self.proj, &self.sign);
        for c in 0..self.chunks {
            for k in 0..4 {
                let p = proj[c][k];
                self.y_now[c][k] = if sign[c][k].is_sign_negative() {
                    p.abs()
                } else {
                    p
                };
                self.best[c][k] = self.best[c][k].max(self.y_now[c][k]);
            }
        }
    }

    /// The sample at t (from [`Tracker::proj`]) that ends the step of length h in interval
    /// (or step) `e`, at a crossing if `is_event`: each projection's largest so far, and sample
    /// n a candidate where it is a local maximum within the band of its projection's largest
    /// (at a crossing, where the rate jumps, whatever its neighbours).
    #[inline(always)]
    pub(super) fn sample<L: Lanes>(&mut self, l: L, t: f64, h: f64, e: usize, is_event: bool) {
        let chunks = self.chunks;
        let (keep_v, t_v) = (l.splat(self.keep), l.splat(t));
        let event_m = if self.now_is_event {
            l.gt(l.splat(1.0), l.zero())
        } else {
            l.zero()
        };
        {
            // (equal lengths stated once: no bounds check in the loop)
            let (proj, sign, y_now, y_prev) = (
                &self.proj[..chunks],
                &self.sign[..chunks],
                &self.y_now[..chunks],
                &self.y_prev[..chunks],
            );
            let (y_next, best, t_best, flags) = (
                &mut self.y_next[..chunks],
                &mut self.best[..chunks],
                &mut self.t_best[..chunks],
                &mut self.flags[..chunks],
            );
            let mut any = l.zero();
            for c in 0..chunks {
                // the sample as its group compares it (its magnitude: the sign bit cleared)
                let y1 = l.and_not(l.load(&sign[c]), l.load(&proj[c]));
                l.store(y1, &mut y_next[c]);
                let (y, yp, b) = (l.load(&y_now[c]), l.load(&y_prev[c]), l.load(&best[c]));
                // (y ≥ yp and y > y1) or at a crossing, and y ≥ b − keep |b|
                let local = l.or(l.and_not(l.gt(yp, y), l.gt(y, y1)), event_m);
                let thr = l.sub(b, l.mul(keep_v, l.abs(b)));
                let flag = l.and_not(l.gt(thr, y), local);
                // the largest sample and when
                let up = l.gt(y1, b);
                l.store(l.blend(up, y1, b), &mut best[c]);
                l.store(l.blend(up, t_v, l.load(&t_best[c])), &mut t_best[c]);
                l.store(flag, &mut flags[c]);
                any = l.or(any, flag);
            }
            // (the flags are rare: one test a sample, the chunks scanned only then)
            if l.any(any) {
                if let Some((t_prev, h_prev, e_prev)) = self.prev_step {
                    for (c, f) in flags.iter().enumerate() {
                        for (k, &f) in f.iter().enumerate() {
                            if f.to_bits() != 0 {
                                self.candidates.push(Candidate {
                                    i: 4 * c + k,
                                    y: [y_prev[c][k], y_now[c][k], y_next[c][k]],
                                    windows: [
                                        (t_prev, h_prev, e_prev, self.now_is_event),
                                        (self.t_now, h, e, is_event),
                                    ],
                                });
                            }
                        }
                    }
                }
            }
        }
        std::mem::swap(&mut self.y_prev, &mut self.y_now);
        std::mem::swap(&mut self.y_now, &mut self.y_next);
        self.prev_step = Some((self.t_now, h, e));
        self.now_is_event = is_event;
        self.t_now = t;
    }

    /// Each group's largest sample: its value and the projection that has it.
    pub(super) fn group_best(&self) -> Vec<(f64, Option<usize>)> {
        let get = |i: usize| self.best[i / 4][i % 4];
        let ng = self
            .groups
            .iter()
            .flatten()
            .map(|g| g.0 + 1)
            .max()
            .unwrap_or(0);
        let mut group_best: Vec<(f64, Option<usize>)> = vec![(f64::NEG_INFINITY, None); ng];
        for (i, g) in self.groups.iter().enumerate() {
            if let Some((g, _)) = *g {
                if get(i) > group_best[g].0 {
                    group_best[g] = (get(i), Some(i));
                }
            }
        }
        group_best
    }

    /// When projection i had its largest sample.
    pub(super) fn t_best(&self, i: usize) -> f64 {
        self.t_best[i / 4][i % 4]
    }

    /// The kept maxima within the band of their group's largest (`group_best`), refined in
    /// the step before and after each: the instants (time, interval, side) the recorder is to
    /// observe — each crest inside a step (the root of the projection's rate, by the Illinois
    /// variant of regula falsi) and the limit before a crossing that ends a step. A step is
    /// ruled out where the solver bounds the curvature (`rates.bounds`) and no crest inside
    /// can reach the group's largest.
    #[inline(always)]
    pub(super) fn refine<R: Rates>(
        &self,
        model: &Model,
        cols: &Columns,
        group_best: &[(f64, Option<usize>)],
        rates: &mut R,
        instants: &mut Vec<(f64, usize, Side)>,
    ) {
        let v = model.speed_m_s;
        let n = cols.n;
        let np = self.groups.len();
        let group_of = |i: usize| self.groups[i].map(|g| g.0);
        // a trace's piece inside the step [ta, ta + h] at s into it: where the step ends at a
        // crossing the trace jumps (or its slope does), and the step's side is the one before
        let piece_in_step = |tr: &StaticTrace, ta: f64, h: f64, s: f64| {
            tr.piece(model.x_front0_m + v * (ta + s.clamp(1e-9 * h, h - 1e-9 * h)))
        };
        // each output's columns over (q̇, q⃛) give its rate
        let corrected_at: Vec<Option<&Corrected>> = (0..np)
            .map(|i| cols.corrected.iter().find(|k| k.slot == i))
            .collect();
        let mut mode_rates = vec![(0.0, 0.0, 0.0); n];
        for c in &self.candidates {
            let Some(g) = group_of(c.i) else { continue };
            if !self.within(c.y[1], group_best[g].0) {
                continue;
            }
            for (w, &(ta, h, e, to_event)) in c.windows.iter().enumerate() {
                let corrected = corrected_at[c.i];
                // a crest inside the step is at most the larger end's value plus h²/8 of a
                // bound of the output's curvature there (from the interval's phasors): no crest
                // inside can reach the group's largest below that
                if let Some(bounds) = rates.bounds(e) {
                    // (a trace's pieces meet where an axle is on a node of its influence line,
                    // a mid-span or a section inside the step: its slope may jump there — a
                    // moment's does — and no bound of its curvature holds across: no skip)
                    let kink = corrected.and_then(|k| k.trace.as_ref()).is_some_and(|tr| {
                        piece_in_step(tr, ta, h, 0.0) != piece_in_step(tr, ta, h, h)
                    });
                    let mut curv = 0.0;
                    for (j, &(qdd_b, snap_b, ff_b)) in bounds.iter().enumerate() {
                        let (cq, ca) = cols.coef(c.i, j);
                        curv += cq.abs() * qdd_b + ca.abs() * snap_b;
                        if let Some(k) = corrected {
                            curv += k.row[j].abs() * ff_b;
                        }
                    }
                    if let Some(tr) = corrected.and_then(|k| k.trace.as_ref()) {
                        let ends = [0.0, h].map(|s| {
                            let x = model.x_front0_m + v * (ta + s);
                            tr.curvature(piece_in_step(tr, ta, h, s), x).abs()
                        });
                        curv += v * v * ends[0].max(ends[1]);
                    }
                    // (a step ending at a crossing ends at the limit before it, which its end
                    // sample — the value after — does not bound: no skip there)
                    if !to_event
                        && !kink
                        && c.y[w].max(c.y[w + 1]) + 0.125 * h * h * curv < group_best[g].0
                    {
                        continue;
                    }
                }
                if to_event {
                    // the limit before the crossing that ends the step (a reaction or a shear
                    // jumps there, and its largest may be the value just before)
                    instants.push((ta + h, e, Side::Left));
                }
                rates.window(ta, h, e);
                let mut rate_at = |s: f64| -> f64 {
                    rates.rates(s, &mut mode_rates);
                    let mut r = 0.0;
                    let mut f_rate = 0.0;
                    for (j, &(qd1, jerk1, df1)) in mode_rates.iter().enumerate() {
                        let (cq, ca) = cols.coef(c.i, j);
                        r += cq * qd1 + ca * jerk1;
                        f_rate += df1 * corrected.map_or(0.0, |k| k.row[j]);
                    }
                    r -= f_rate;
                    if let Some(tr) = corrected.and_then(|k| k.trace.as_ref()) {
                        let x = model.x_front0_m + v * (ta + s);
                        r += v * tr.value_rate(piece_in_step(tr, ta, h, s), x).1;
                    }
                    r
                };
                let (fa0, fb0) = (rate_at(0.0), rate_at(h));
                if fa0 * fb0 >= 0.0 {
                    continue; // no crest inside: the samples at the ends are the extremes there
                }
                // the rate's root in (0, h) by the Illinois variant of regula falsi
                let (mut a, mut b, mut fa, mut fb) = (0.0, h, fa0, fb0);
                let mut side = 0i8;
                let mut s_star = 0.5 * h;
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
                    if b - a < 1e-12 * h {
                        break;
                    }
                }
                instants.push((ta + s_star, e, Side::Right));
            }
        }
    }
}
