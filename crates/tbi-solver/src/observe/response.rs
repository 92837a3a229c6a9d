//! Responses of one passage: peaks (the summary) and, on request, time histories.
//!
//! * Per span: mid-span deflection w(a + L/2) = Σ φ_j q_j (positive down) and acceleration;
//!   deck acceleration, max |ẅ| over `deck_points` interior points of the span, with all
//!   modes and with the modes up to the EN 1990 A2.4.4.2.1 cutoff (max(30 Hz, 1.5 f₁, f₃) by
//!   default); the rotations at its two supports θ = Σ φ_j′ q_j.
//! * DAF of a span = max_t of its mid-span deflection / max over train positions of the
//!   static one under the same axle loads, with the same modes (paper Eq. 25; → 1 as v → 0).
//!   The top-level DAF, deflection and deck accelerations are the maxima over the spans.
//! * Per car: body bounce z₀ and pitch θ₀, their accelerations and peaks. The peaks are taken
//!   over the car's time on the bridge (from its first axle entering the span to its last axle
//!   leaving it), the window of the comfort r.m.s. values too; the peak acceleration over the
//!   whole run (approach and tail included) is reported apart (`…_whole_run_…`).
//! * Contact forces N_k = R_k − m_w z̈_w + k₁(e_kᵀx − z_w) + c₁(e_kᵀẋ − ż_w), their minimum and
//!   whether any went below zero (the model assumes permanent contact).

use serde::{Deserialize, Serialize};

use crate::error::SolveError;
use crate::model::kinematics::{dot, wheel_motion, Kinematics};
use crate::model::Model;
use crate::numeric::simd::{self, Baseline, Lanes};
use crate::observe::comfort::{self, ComfortLevels, Meter};

/// Peaks of one car, over its time on the bridge (first axle in → last axle out) unless named
/// `whole_run`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CarPeaks {
    /// max |z̈₀| on the bridge \[m/s²\].
    pub max_body_accel_m_s2: f64,
    /// max |θ̈₀| on the bridge \[rad/s²\].
    pub max_body_pitch_accel_rad_s2: f64,
    /// max |z₀| on the bridge \[m\].
    pub max_body_displacement_m: f64,
    /// max |θ₀| on the bridge \[rad\].
    pub max_body_pitch_rad: f64,
    /// max |z̈₀| over the whole run (approach, bridge, tail) \[m/s²\].
    pub max_body_accel_whole_run_m_s2: f64,
    /// max |θ̈₀| over the whole run \[rad/s²\].
    pub max_body_pitch_accel_whole_run_rad_s2: f64,
    /// r.m.s. of z̈₀ while the car is on the span \[m/s²\].
    pub body_accel_rms_m_s2: f64,
    /// Sperling W_z of z̈₀ while the car is on the span.
    pub sperling_wz: f64,
    /// ISO 2631-1 W_k-weighted r.m.s. of z̈₀ while the car is on the span \[m/s²\].
    pub iso2631_wk_rms_m_s2: f64,
}

/// Peaks of one span (`spans` in the summary).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SpanPeaks {
    /// Left support, from the bridge's left end \[m\].
    pub start_m: f64,
    pub length_m: f64,
    /// max_t of the mid-span deflection \[m\], positive down, and its reported time \[s\].
    pub max_midspan_deflection_m: f64,
    pub time_of_max_deflection_s: f64,
    /// Largest static mid-span deflection under the same axle loads, same modes \[m\].
    pub static_midspan_deflection_m: f64,
    /// max / static mid-span deflection.
    pub daf: f64,
    /// max |ẅ| at mid-span, all modes \[m/s²\], and its reported time \[s\].
    pub max_midspan_accel_m_s2: f64,
    pub time_of_max_midspan_accel_s: f64,
    /// max over the span's deck points of |ẅ|, all modes \[m/s²\].
    pub max_deck_accel_m_s2: f64,
    /// max over the span's deck points of |ẅ|, modes up to `deck_accel_cutoff_hz` \[m/s²\].
    pub max_deck_accel_en1990_m_s2: f64,
    pub deck_accel_cutoff_hz: f64,
    /// Reported time \[s\] and position \[m, from the bridge's left end\] of that maximum.
    pub time_of_max_deck_accel_en1990_s: f64,
    pub position_of_max_deck_accel_en1990_m: f64,
    /// max |rotation| at the left and at the right support of the span \[rad\].
    pub max_left_end_rotation_rad: f64,
    pub max_right_end_rotation_rad: f64,
    /// The larger of the two \[rad\].
    pub max_end_rotation_rad: f64,
}

/// The summary of one passage (`summary.json`). Fields added later read as their defaults
/// from older records.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Summary {
    /// Dynamic amplification factor of the mid-span deflection.
    pub daf: f64,
    /// max_t w(L/2, t) \[m\], positive down.
    pub max_midspan_deflection_m: f64,
    /// Reported time of that maximum \[s\] (t = 0: first axle at the left support).
    pub time_of_max_deflection_s: f64,
    /// Largest static mid-span deflection under the same axle loads \[m\].
    pub static_midspan_deflection_m: f64,
    /// max |ẅ(L/2)| with all modes \[m/s²\].
    pub max_midspan_accel_m_s2: f64,
    /// max over the deck points of |ẅ| with all modes \[m/s²\].
    pub max_deck_accel_m_s2: f64,
    /// max over the deck points of |ẅ| with the modes up to `deck_accel_cutoff_hz` \[m/s²\].
    pub max_deck_accel_en1990_m_s2: f64,
    /// Cutoff of the EN 1990 deck acceleration \[Hz\].
    pub deck_accel_cutoff_hz: f64,
    /// Max over cars of the body's peak |vertical acceleration| while the car is on the bridge
    /// (for a sprung mass, the mass's) \[m/s²\].
    pub max_car_body_accel_m_s2: f64,
    /// Max over cars of the body's peak |pitch acceleration| on the bridge \[rad/s²\].
    pub max_car_body_pitch_accel_rad_s2: f64,
    /// Max over cars of the body's peak |vertical acceleration| over the whole run (the rough
    /// approach and the tail included) \[m/s²\].
    pub max_car_body_accel_whole_run_m_s2: f64,
    /// Max over cars of the body's peak |pitch acceleration| over the whole run \[rad/s²\].
    pub max_car_body_pitch_accel_whole_run_rad_s2: f64,
    /// Max over cars of the r.m.s. body acceleration on the span \[m/s²\].
    pub car_body_accel_rms_m_s2: f64,
    /// Max over cars of the Sperling ride index W_z (r.m.s. form).
    pub sperling_wz: f64,
    /// Max over cars of the ISO 2631-1 W_k-weighted r.m.s. body acceleration \[m/s²\].
    pub iso2631_wk_rms_m_s2: f64,
    /// Comfort levels these values fall in.
    pub comfort: ComfortLevels,
    /// Smallest contact force of any wheel \[N\].
    pub min_contact_force_n: f64,
    /// Largest contact force of any wheel \[N\].
    pub max_contact_force_n: f64,
    /// Any contact force below zero.
    pub contact_loss: bool,
    /// First bending frequency f₁ \[Hz\].
    pub first_frequency_hz: f64,
    /// Critical speeds v_cr,k = d f₁/k, k = 1…4 \[m/s\] (empty without a car period).
    pub critical_speeds_m_s: Vec<f64>,
    /// Time steps taken (including event sub-steps).
    pub steps: usize,
    /// Simulated duration \[s\].
    pub duration_s: f64,
    /// Per-car peaks, one per car body front to rear (a 10-DOF car, each body of an
    /// articulated set, a sprung mass; moving loads have none).
    pub cars: Vec<CarPeaks>,
    /// Reported time of the largest |mid-span acceleration| \[s\].
    pub time_of_max_midspan_accel_s: f64,
    /// Reported time of the largest EN 1990 deck acceleration \[s\] and the deck point where it
    /// occurs, from the left support \[m\].
    pub time_of_max_deck_accel_en1990_s: f64,
    pub position_of_max_deck_accel_en1990_m: f64,
    /// Reported time of the largest car-body acceleration on the bridge \[s\] and the car (1 = the
    /// first) it occurs in.
    pub time_of_max_car_body_accel_s: f64,
    pub car_of_max_car_body_accel: usize,
    /// Reported time of the smallest contact force \[s\] and its wheel (1 = the first axle).
    pub time_of_min_contact_force_s: f64,
    pub wheel_of_min_contact_force: usize,
    /// Axle positions behind the first axle, front to rear \[m\].
    pub axle_positions_m: Vec<f64>,
    /// Static load of each axle, front to rear \[N\].
    pub static_axle_loads_n: Vec<f64>,
    /// Natural frequency of every mode, in mode order \[Hz\] (a series: span by span).
    pub modes_hz: Vec<f64>,
    /// Per span, from the left end.
    pub spans: Vec<SpanPeaks>,
    /// The span (1 = the first) of the top-level `daf`, `max_midspan_deflection_m` and
    /// `max_deck_accel_en1990_m_s2`.
    pub span_of_max_daf: usize,
    pub span_of_max_midspan_deflection: usize,
    pub span_of_max_deck_accel_en1990: usize,
    /// max |rotation| at any support of any span \[rad\] (EN 1990 A2.4.4.3.2).
    pub max_end_rotation_rad: f64,
}

/// Time histories at the nominal steps (`history.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    pub columns: Vec<String>,
    /// Row-major values, `columns.len()` per row.
    pub data: Vec<f64>,
}

impl History {
    pub fn rows(&self) -> usize {
        self.data.len() / self.columns.len().max(1)
    }
    /// Column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.columns.iter().position(|x| x == name)?;
        let w = self.columns.len();
        Some(self.data.iter().skip(c).step_by(w).copied().collect())
    }
}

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

/// What the recorder reads of one span of a bridge of several: rows over the span's modes.
struct SpanObs {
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
    deck_mirror: Vec<bool>,
    /// Position of each deck row and of its mirror point \[m\].
    deck_x: Vec<[f64; 2]>,
    deck_modes: usize,
    /// One span: φ′_j(0) = jπ/L (the end rotations; φ′_j(L) = (−1)^j φ′_j(0), j = 1, 2, …).
    end_dphi: Vec<f64>,
    /// Several spans: the observation rows of each.
    spans: Vec<SpanObs>,
    /// (deflection, acceleration) at each span's middle at the last observed instant.
    span_now: Vec<f64>,
    has_cars: bool,
    history: Option<History>,
    fail_on_contact_loss: bool,
    /// Contact forces of the last observed instant.
    pub contact_n: Vec<f64>,
    /// Per car: (Sperling meter, W_k meter, unweighted meter, window \[t_in, t_out\] in t_sim).
    meters: Vec<(Meter, Meter, Meter, f64, f64)>,
    /// State indices of each car body's bounce and pitch.
    body_dofs: Vec<(usize, Option<usize>)>,
    /// Scratch for the projections of one instant ([`Recorder::project`]).
    proj: Vec<f64>,
    /// The comfort meters are fed by the batched integration (four jobs at a time), which
    /// hands their totals back before `finish`.
    pub(crate) external_meters: bool,
    pub summary: Summary,
}

impl Recorder {
    pub fn new(model: &Model, record_history: bool) -> Recorder {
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
        let rows3 = |s: usize, x: f64| {
            let (mut p, mut d, mut dd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            br.shapes3_in_span(s, x, &mut p, &mut d, &mut dd);
            (p, d)
        };
        let end_dphi = if br.is_single_span() {
            rows3(0, 0.0).1
        } else {
            vec![]
        };
        let spans = if br.is_single_span() {
            vec![]
        } else {
            br.spans
                .iter()
                .enumerate()
                .map(|(s, sp)| {
                    let r = sp.modes.clone();
                    let (mut deck_all, mut deck_band) = (Vec::new(), Vec::new());
                    for &x in &sp.deck_points_m {
                        let p = rows3(s, x).0;
                        deck_all.extend_from_slice(&p[r.clone()]);
                        deck_band.extend(r.clone().map(|j| {
                            if br.in_deck_band[j] {
                                p[j]
                            } else {
                                0.0
                            }
                        }));
                    }
                    SpanObs {
                        mid: rows3(s, sp.midspan_m()).0[r.clone()].to_vec(),
                        deck_all,
                        deck_band,
                        deck_x: sp.deck_points_m.clone(),
                        ends: [
                            rows3(s, sp.start_m).1[r.clone()].to_vec(),
                            rows3(s, sp.end_m()).1[r.clone()].to_vec(),
                        ],
                        modes: r,
                    }
                })
                .collect()
        };
        let has_cars = model.train.has_bodies();
        let history = record_history.then(|| {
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
            let rows = model.nominal_steps() + 2;
            History {
                data: Vec::with_capacity(rows * cols.len()),
                columns: cols,
            }
        });
        let nc = model.train.bodies.len();
        let summary = Summary {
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
        };
        let dt = model.solver.dt_s;
        let sperling = comfort::sperling_sections();
        let wk = comfort::iso_wk_sections();
        let unit = [comfort::Analog {
            num: vec![1.0],
            den: vec![1.0],
        }];
        let v = model.speed_m_s.max(f64::MIN_POSITIVE);
        let meters = (0..nc)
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
            .collect();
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
            contact_n: vec![0.0; model.train.wheels.len()],
            summary,
        };
        rec.proj = vec![0.0; rec.projections()];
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
        let n = self.n;
        let mut proj = std::mem::take(&mut self.proj);
        self.project(lanes, &u[..n], &a[..n], &mut proj);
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
        let mut at = 2;
        // the deck rows of one span (none on several: their peaks are per span)
        let (mut band_max, mut all_max) = (0.0f64, 0.0f64);
        let mut band_at = 0.0;
        if self.spans.is_empty() {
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
        }
        if band_max > s.max_deck_accel_en1990_m_s2 {
            s.max_deck_accel_en1990_m_s2 = band_max;
            s.time_of_max_deck_accel_en1990_s = t_rep;
            s.position_of_max_deck_accel_en1990_m = band_at;
        }
        s.max_deck_accel_m_s2 = s.max_deck_accel_m_s2.max(all_max);
        if self.spans.is_empty() {
            let sp = &mut s.spans[0];
            let (r0, r1) = (proj[at].abs(), proj[at + 1].abs());
            sp.max_left_end_rotation_rad = sp.max_left_end_rotation_rad.max(r0);
            sp.max_right_end_rotation_rad = sp.max_right_end_rotation_rad.max(r1);
        } else {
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
        // contact forces (computed by the kernel)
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
            }
        }
        Ok(())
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
/// bits the scalar update gives (`tests/batch.rs`).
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
