//! The lane peaks of the batched integration: [`super::recorder::Recorder`]'s peak updates on
//! four jobs at once, compare-and-blend lane by lane (the same comparisons on the same values,
//! so every job gets the bits of the one-job update).

use crate::error::SolveError;
use crate::numeric::simd::Lanes;

use super::recorder::Recorder;
use super::summary::Summary;

/// Four lanes of one quantity (the batched integration's jobs).
type Lv = [f64; 4];

/// `raise` lane by lane: where v > peak, peak ← v and time ← t.
#[inline(always)]
fn raise_lanes<L: Lanes>(l: L, peak: &mut Lv, time: &mut Lv, v: L::V, t: L::V) {
    let p = l.load(peak);
    l.store(l.select_gt(v, p, t, l.load(time)), time);
    l.store(l.select_gt(v, p, v, p), peak);
}

/// `raise` with a place, lane by lane: where v > peak, peak ← v, time ← t and place ← x.
#[inline(always)]
fn raise_at<L: Lanes>(l: L, [peak, time, place]: [&mut Lv; 3], v: L::V, t: L::V, x: L::V) {
    let p = l.load(peak);
    l.store(l.select_gt(v, p, t, l.load(time)), time);
    l.store(l.select_gt(v, p, x, l.load(place)), place);
    l.store(l.select_gt(v, p, v, p), peak);
}

/// The same for a least value: where v < least, least ← v, time ← t and place ← x.
#[inline(always)]
fn lower_at<L: Lanes>(l: L, [least, time, place]: [&mut Lv; 3], v: L::V, t: L::V, x: L::V) {
    let p = l.load(least);
    l.store(l.select_gt(p, v, t, l.load(time)), time);
    l.store(l.select_gt(p, v, x, l.load(place)), place);
    l.store(l.select_gt(p, v, v, p), least);
}

/// `peak = peak.max(v)` lane by lane.
#[inline(always)]
fn max_into<L: Lanes>(l: L, peak: &mut Lv, v: L::V) {
    l.store(l.max(l.load(peak), v), peak);
}

/// The peaks [`Recorder::observe_projected`] updates, for four jobs in vectors (lane l for job
/// l): a single span and no history, the batched integration's common case. Each update is
/// the scalar one lane by lane (the same comparisons on the same values, a maximum of
/// non-negative numbers, the first wheel of the least force), so every job's summary gets the
/// bits the scalar update gives (`tests/solver/batch.rs`).
#[derive(Debug, Clone)]
pub(crate) struct PeaksLanes {
    /// Mid-span deflection and acceleration: (peak, time) each.
    w: [Lv; 2],
    am: [Lv; 2],
    /// Deck, EN 1990 band: (peak, time, place); all modes: peak.
    band: [Lv; 3],
    all: Lv,
    /// End rotations, left and right.
    rot: [Lv; 2],
    /// Per car: whole-run acceleration and pitch acceleration, then on the bridge
    /// displacement, pitch, acceleration, pitch acceleration.
    cars: Vec<[Lv; 6]>,
    /// The train: whole-run acceleration and pitch acceleration, on the bridge acceleration,
    /// its time, its car (1-based), pitch acceleration.
    train: [Lv; 6],
    /// Contact: least force, its time, its wheel (1-based), largest force.
    contact: [Lv; 4],
    loss: [bool; 4],
}

impl PeaksLanes {
    /// Whether a recorder's peaks can be kept in lanes: one span, no history.
    pub(crate) fn applies(rec: &Recorder) -> bool {
        rec.spans.is_empty() && rec.history.is_none()
    }

    /// The peaks so far of four recorders (of one model).
    pub(crate) fn new(recs: [&Recorder; 4]) -> PeaksLanes {
        let s = recs.map(|r| &r.summary);
        let lanes = |f: &dyn Fn(&Summary) -> f64| [f(s[0]), f(s[1]), f(s[2]), f(s[3])];
        let nc = s[0].cars.len();
        PeaksLanes {
            w: [
                lanes(&|s| s.max_midspan_deflection_m),
                lanes(&|s| s.time_of_max_deflection_s),
            ],
            am: [
                lanes(&|s| s.max_midspan_accel_m_s2),
                lanes(&|s| s.time_of_max_midspan_accel_s),
            ],
            band: [
                lanes(&|s| s.max_deck_accel_en1990_m_s2),
                lanes(&|s| s.time_of_max_deck_accel_en1990_s),
                lanes(&|s| s.position_of_max_deck_accel_en1990_m),
            ],
            all: lanes(&|s| s.max_deck_accel_m_s2),
            rot: [
                lanes(&|s| s.spans[0].max_left_end_rotation_rad),
                lanes(&|s| s.spans[0].max_right_end_rotation_rad),
            ],
            cars: (0..nc)
                .map(|c| {
                    [
                        lanes(&|s| s.cars[c].max_body_accel_whole_run_m_s2),
                        lanes(&|s| s.cars[c].max_body_pitch_accel_whole_run_rad_s2),
                        lanes(&|s| s.cars[c].max_body_displacement_m),
                        lanes(&|s| s.cars[c].max_body_pitch_rad),
                        lanes(&|s| s.cars[c].max_body_accel_m_s2),
                        lanes(&|s| s.cars[c].max_body_pitch_accel_rad_s2),
                    ]
                })
                .collect(),
            train: [
                lanes(&|s| s.max_car_body_accel_whole_run_m_s2),
                lanes(&|s| s.max_car_body_pitch_accel_whole_run_rad_s2),
                lanes(&|s| s.max_car_body_accel_m_s2),
                lanes(&|s| s.time_of_max_car_body_accel_s),
                lanes(&|s| s.car_of_max_car_body_accel as f64),
                lanes(&|s| s.max_car_body_pitch_accel_rad_s2),
            ],
            contact: [
                lanes(&|s| s.min_contact_force_n),
                lanes(&|s| s.time_of_min_contact_force_s),
                lanes(&|s| s.wheel_of_min_contact_force as f64),
                lanes(&|s| s.max_contact_force_n),
            ],
            loss: s.map(|s| s.contact_loss),
        }
    }

    /// Lane `i`'s peaks into `rec`'s summary.
    pub(crate) fn store(&self, i: usize, rec: &mut Recorder) {
        let s = &mut rec.summary;
        (s.max_midspan_deflection_m, s.time_of_max_deflection_s) = (self.w[0][i], self.w[1][i]);
        (s.max_midspan_accel_m_s2, s.time_of_max_midspan_accel_s) = (self.am[0][i], self.am[1][i]);
        s.max_deck_accel_en1990_m_s2 = self.band[0][i];
        s.time_of_max_deck_accel_en1990_s = self.band[1][i];
        s.position_of_max_deck_accel_en1990_m = self.band[2][i];
        s.max_deck_accel_m_s2 = self.all[i];
        s.spans[0].max_left_end_rotation_rad = self.rot[0][i];
        s.spans[0].max_right_end_rotation_rad = self.rot[1][i];
        for (p, c) in s.cars.iter_mut().zip(&self.cars) {
            p.max_body_accel_whole_run_m_s2 = c[0][i];
            p.max_body_pitch_accel_whole_run_rad_s2 = c[1][i];
            p.max_body_displacement_m = c[2][i];
            p.max_body_pitch_rad = c[3][i];
            p.max_body_accel_m_s2 = c[4][i];
            p.max_body_pitch_accel_rad_s2 = c[5][i];
        }
        s.max_car_body_accel_whole_run_m_s2 = self.train[0][i];
        s.max_car_body_pitch_accel_whole_run_rad_s2 = self.train[1][i];
        s.max_car_body_accel_m_s2 = self.train[2][i];
        s.time_of_max_car_body_accel_s = self.train[3][i];
        s.car_of_max_car_body_accel = self.train[4][i] as usize;
        s.max_car_body_pitch_accel_rad_s2 = self.train[5][i];
        s.min_contact_force_n = self.contact[0][i];
        s.time_of_min_contact_force_s = self.contact[1][i];
        s.wheel_of_min_contact_force = self.contact[2][i] as usize;
        s.max_contact_force_n = self.contact[3][i];
        s.contact_loss = self.loss[i];
    }

    /// [`Recorder::observe_projected`] of four jobs (`rec`: any of their recorders, for the
    /// model's layout): `u`, `a` the states, `contact` the forces, `proj` the projections, lane
    /// l for job l. Returns each living lane's failure (contact loss when asked to fail on it).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn observe<L: Lanes>(
        &mut self,
        l: L,
        rec: &Recorder,
        t_sim: f64,
        t_rep: f64,
        u: &[Lv],
        a: &[Lv],
        contact: &[Lv],
        proj: &[Lv],
        alive: [bool; 4],
    ) -> [Option<SolveError>; 4] {
        let t = l.splat(t_rep);
        let [w, wt] = &mut self.w;
        raise_lanes(l, w, wt, l.load(&proj[0]), t);
        let [am, amt] = &mut self.am;
        raise_lanes(l, am, amt, l.abs(l.load(&proj[1])), t);
        // the deck rows: this instant's largest band value (the first place that has it) and
        // all-modes value
        let mut at = 2;
        let (mut bmax, mut bat, mut amax) = (l.zero(), l.zero(), l.zero());
        for (&paired, xs) in rec.deck_mirror.iter().zip(&rec.deck_x) {
            let k = if paired { 2 } else { 1 };
            for r in 0..k {
                let b = l.abs(l.load(&proj[at + r]));
                let x = l.abs(l.load(&proj[at + 2 + r]));
                bat = l.select_gt(b, bmax, l.splat(xs[r]), bat);
                bmax = l.select_gt(b, bmax, b, bmax);
                amax = l.max(amax, x);
            }
            at += 4;
        }
        let [peak, time, place] = &mut self.band;
        raise_at(l, [peak, time, place], bmax, t, bat);
        max_into(l, &mut self.all, amax);
        max_into(l, &mut self.rot[0], l.abs(l.load(&proj[at])));
        max_into(l, &mut self.rot[1], l.abs(l.load(&proj[at + 1])));
        if rec.has_cars {
            for (c, peaks) in self.cars.iter_mut().enumerate() {
                let (o, op) = rec.body_dofs[c];
                let acc = l.abs(l.load(&a[o]));
                let pitch_acc = match op {
                    Some(p) => l.abs(l.load(&a[p])),
                    None => l.zero(),
                };
                max_into(l, &mut peaks[0], acc);
                max_into(l, &mut peaks[1], pitch_acc);
                max_into(l, &mut self.train[0], acc);
                max_into(l, &mut self.train[1], pitch_acc);
                let (t_in, t_out) = (rec.meters[c].3, rec.meters[c].4);
                if t_sim < t_in - 1e-12 || t_sim > t_out + 1e-12 {
                    continue;
                }
                max_into(l, &mut peaks[2], l.abs(l.load(&u[o])));
                let pitch = match op {
                    Some(p) => l.abs(l.load(&u[p])),
                    None => l.zero(),
                };
                max_into(l, &mut peaks[3], pitch);
                max_into(l, &mut peaks[4], acc);
                max_into(l, &mut peaks[5], pitch_acc);
                let [_, _, peak, time, car, _] = &mut self.train;
                raise_at(l, [peak, time, car], acc, t, l.splat((c + 1) as f64));
                max_into(l, &mut self.train[5], pitch_acc);
            }
        }
        // contact forces: the least (its first wheel) and the largest
        let (mut lo, mut hi) = (l.splat(f64::INFINITY), l.splat(f64::NEG_INFINITY));
        let mut wheel = l.zero();
        for (k, f) in contact.iter().enumerate() {
            let f = l.load(f);
            wheel = l.select_gt(lo, f, l.splat((k + 1) as f64), wheel);
            lo = l.min(lo, f);
            hi = l.max(hi, f);
        }
        let [least, time, place, _] = &mut self.contact;
        lower_at(l, [least, time, place], lo, t, wheel);
        max_into(l, &mut self.contact[3], hi);
        let mut out = [None, None, None, None];
        let lo = l.to_array(lo);
        for i in 0..4 {
            if !alive[i] || lo[i] >= 0.0 {
                continue;
            }
            if !self.loss[i] && rec.fail_on_contact_loss {
                let k = contact.iter().position(|f| f[i] < 0.0).unwrap_or(0);
                out[i] = Some(SolveError::ContactLoss {
                    wheel: k + 1,
                    force_n: contact[k][i],
                    time_s: t_rep,
                });
                continue;
            }
            self.loss[i] = true;
        }
        out
    }
}
