//! Wheel positions, rail profile and mode shapes at one instant, and the wheel motion.
//!
//! Wheel kinematics (paper Eqs. 1–3), wheel k at x_k(t) = x_front(t) − o_k:
//! z_wk = w(x_k) + r(x_k), ż_wk = ẇ + v(w′ + r′), z̈_wk = ẅ + 2v ẇ′ + v²(w″ + r″),
//! with w = φᵀq only while the wheel is on the bridge (0 ≤ x_k ≤ its length).

use crate::model::track::{inside, Side};
use crate::model::Model;
use crate::numeric::simd::{self, Baseline, Lanes};

/// Wheel positions, rail profile and mode shapes at one instant.
#[derive(Debug, Clone)]
pub struct Kinematics {
    n: usize,
    /// Position of every wheel \[m\].
    pub x: Vec<f64>,
    /// (r, r′, r″) under every wheel.
    pub rail: Vec<[f64; 3]>,
    /// Indices of the wheels on the span, in wheel order.
    pub on: Vec<usize>,
    /// Row stride of `phi` and `dphi`: n rounded up to a multiple of [`BLOCK`].
    stride: usize,
    /// φ(x_k) for on-span wheel slot i at `phi\[i*stride..i*stride + n\]` (the padding past n
    /// and the rows past the wheels on the span are scratch).
    pub phi: Vec<f64>,
    /// φ′(x_k), same layout; read through [`Kinematics::dphi`].
    dphi: Vec<f64>,
    /// φ″(x_k), same layout; read through [`Kinematics::ddphi`].
    ddphi: Vec<f64>,
    /// One simply supported span: −(jπ/L)², j = 1…n (zero-padded to `stride`), φ″_j = curv_j φ_j.
    curv: Vec<f64>,
    /// jπ/L, j = 1…n, zero-padded to `stride`.
    wavenumber: Vec<f64>,
    /// (sin, cos) of π o_k / L for every wheel (o_k its offset behind the first axle).
    offset_rot: Vec<(f64, f64)>,
    /// (sin θ, cos θ) of each on-span wheel, θ = πx/L.
    rot: Vec<(f64, f64)>,
    /// The modes that can be non-zero under on-span slot i: all of them, except on a series of
    /// simply supported spans, where only the wheel's span's (its rows are zero elsewhere).
    window: Vec<(usize, usize)>,
}

/// Modes whose shapes are evaluated together (one vector of four doubles).
const BLOCK: usize = 4;

impl Kinematics {
    pub fn new(model: &Model) -> Kinematics {
        let n = model.modes();
        let w = model.train.wheels.len();
        let k1 = std::f64::consts::PI / model.bridge.length_m;
        let stride = n.div_ceil(BLOCK) * BLOCK;
        let wavenumber: Vec<f64> = (1..=stride)
            .map(|j| if j <= n { k1 * j as f64 } else { 0.0 })
            .collect();
        Kinematics {
            n,
            stride,
            x: vec![0.0; w],
            rail: vec![[0.0; 3]; w],
            on: Vec::with_capacity(w),
            phi: vec![0.0; w * stride],
            dphi: vec![0.0; w * stride],
            ddphi: vec![0.0; w * stride],
            curv: wavenumber.iter().map(|k| -k * k).collect(),
            wavenumber,
            offset_rot: model
                .train
                .wheels
                .iter()
                .map(|wh| libm::sincos(k1 * wh.offset_m))
                .collect(),
            rot: vec![(0.0, 0.0); w],
            window: vec![(0, n); w],
        }
    }

    /// Evaluate at simulation time `t_sim`, on `side` of any event at that instant.
    ///
    /// One simply supported span: θ_k = π x_k/L = θ_front − π o_k/L: one sin/cos pair per instant, the wheels' by angle
    /// subtraction. The mode shapes of a wheel then follow four modes at a time: (sin jθ,
    /// cos jθ) for j = 1…4 by the double-angle formulas, and each next block of four by the
    /// rotation sin((j+4)θ) = sin jθ cos 4θ + cos jθ sin 4θ, cos((j+4)θ) = cos jθ cos 4θ −
    /// sin jθ sin 4θ (one vector operation per block, contiguous stores, a dependency chain
    /// of n/4 rotations), φ″ = curv∘φ. Other bridges: each wheel's span, then its shapes
    /// ([`crate::model::bridge::Bridge::shapes3_in_span`]).
    pub fn update(&mut self, model: &Model, t_sim: f64, side: Side) {
        self.update_with(Baseline::default(), model, t_sim, side);
    }

    /// [`Kinematics::update`] on the widest lanes the CPU has (AVX2 when present, else the
    /// baseline): the same bits either way (tested).
    pub fn update_widest(&mut self, model: &Model, t_sim: f64, side: Side) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx) = simd::Avx::detect() {
            return self.update_with(avx, model, t_sim, side);
        }
        self.update(model, t_sim, side)
    }

    /// [`Kinematics::update`] on `lanes`.
    #[inline(always)]
    pub(crate) fn update_with<L: Lanes>(
        &mut self,
        lanes: L,
        model: &Model,
        t_sim: f64,
        side: Side,
    ) {
        if !model.bridge.is_single_span() {
            return self.update_spans(model, t_sim, side);
        }
        let l = model.bridge.length_m;
        let k1 = std::f64::consts::PI / l;
        let x_front = model.x_front0_m + model.speed_m_s * t_sim;
        let (sf, cf) = libm::sincos(k1 * x_front);
        self.place_wheels(model, t_sim, side);
        for k in 0..self.x.len() {
            if inside(self.x[k], 0.0, l, side) {
                let i = self.on.len();
                self.on.push(k);
                let (so, co) = self.offset_rot[k];
                self.rot[i] = (sf * co - cf * so, cf * co + sf * so);
            }
        }
        let np = self.stride;
        for (i, &(s, c)) in self.rot[..self.on.len()].iter().enumerate() {
            let (s2, c2) = (2.0 * s * c, (c - s) * (c + s));
            let (s3, c3) = (s2 * c + c2 * s, c2 * c - s2 * s);
            let (s4, c4) = (2.0 * s2 * c2, (c2 - s2) * (c2 + s2));
            let mut sv = lanes.vector([s, s2, s3, s4]);
            let mut cv = lanes.vector([c, c2, c3, c4]);
            let (s4, c4) = (lanes.splat(s4), lanes.splat(c4));
            let rows = i * np..(i + 1) * np;
            let (phi, dphi, ddphi) = (
                &mut self.phi[rows.clone()],
                &mut self.dphi[rows.clone()],
                &mut self.ddphi[rows],
            );
            for (((p, d), dd), (kw, cu)) in phi
                .as_chunks_mut::<BLOCK>()
                .0
                .iter_mut()
                .zip(dphi.as_chunks_mut::<BLOCK>().0.iter_mut())
                .zip(ddphi.as_chunks_mut::<BLOCK>().0.iter_mut())
                .zip(
                    self.wavenumber
                        .as_chunks::<BLOCK>()
                        .0
                        .iter()
                        .zip(self.curv.as_chunks::<BLOCK>().0.iter()),
                )
            {
                lanes.store(sv, p);
                lanes.store(lanes.mul(lanes.load(kw), cv), d);
                lanes.store(lanes.mul(lanes.load(cu), sv), dd);
                let sn = lanes.add(lanes.mul(sv, c4), lanes.mul(cv, s4));
                cv = lanes.sub(lanes.mul(cv, c4), lanes.mul(sv, s4));
                sv = sn;
            }
        }
    }

    /// Every wheel's position and the rail under it; no wheel on the bridge yet.
    #[inline(always)]
    fn place_wheels(&mut self, model: &Model, t_sim: f64, side: Side) {
        self.on.clear();
        // a smooth rail stays zero under every wheel (`rail` is zero from `new`)
        let flat = model.track.random.is_none()
            && model.track.measured.is_none()
            && model.track.defects.is_empty();
        for k in 0..self.x.len() {
            let x = model.wheel_x(k, t_sim);
            self.x[k] = x;
            if !flat {
                let (r, r1, r2) = model.track.eval(x, side);
                self.rail[k] = [r, r1, r2];
            }
        }
    }

    /// [`Kinematics::update`] for a bridge of several spans.
    #[inline(never)]
    fn update_spans(&mut self, model: &Model, t_sim: f64, side: Side) {
        let br = &model.bridge;
        let l = br.length_m;
        self.place_wheels(model, t_sim, side);
        let np = self.stride;
        for k in 0..self.x.len() {
            let x = self.x[k];
            if inside(x, 0.0, l, side) {
                let i = self.on.len();
                self.on.push(k);
                // at an inner support, the span on `side` of it
                let s = br.span_on_side(x, side);
                self.window[i] = if br.has_sine_modes() {
                    (br.spans[s].modes.start, br.spans[s].modes.end)
                } else {
                    (0, self.n)
                };
                let rows = i * np..(i + 1) * np;
                br.shapes3_in_span(
                    s,
                    x,
                    &mut self.phi[rows.clone()],
                    &mut self.dphi[rows.clone()],
                    &mut self.ddphi[rows],
                );
            }
        }
    }

    /// φ of on-span slot i.
    #[inline]
    pub fn phi(&self, i: usize) -> &[f64] {
        &self.phi[i * self.stride..i * self.stride + self.n]
    }
    /// φ′ of on-span slot i.
    #[inline]
    pub fn dphi(&self, i: usize) -> &[f64] {
        &self.dphi[i * self.stride..i * self.stride + self.n]
    }
    /// The modes that can be non-zero under on-span slot i (see `window`).
    #[inline]
    pub fn window(&self, i: usize) -> std::ops::Range<usize> {
        self.window[i].0..self.window[i].1
    }
    /// φ″ of on-span slot i.
    #[inline]
    pub fn ddphi(&self, i: usize) -> &[f64] {
        &self.ddphi[i * self.stride..i * self.stride + self.n]
    }
}

/// Dot product with four independent accumulators on the baseline lanes ([`simd::dot`]).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    simd::dot(Baseline::default(), a, b)
}

/// The five sums of a wheel on the span in one pass over the modes, four lanes each (as
/// [`dot`]): (φ·q, φ·q̇, φ′·q, φ′·q̇, φ″·q).
#[inline(always)]
fn wheel_sums<L: Lanes>(
    l: L,
    phi: &[f64],
    dphi: &[f64],
    c: &[f64],
    q: &[f64],
    qd: &[f64],
) -> [f64; 5] {
    let n = phi.len();
    let (dphi, c, q, qd) = (&dphi[..n], &c[..n], &q[..n], &qd[..n]);
    // c = φ″
    let mut acc = [l.zero(); 5];
    let chunks = phi
        .as_chunks::<4>()
        .0
        .iter()
        .zip(dphi.as_chunks::<4>().0.iter())
        .zip(c.as_chunks::<4>().0.iter())
        .zip(
            q.as_chunks::<4>()
                .0
                .iter()
                .zip(qd.as_chunks::<4>().0.iter()),
        );
    for (((p, dp), cj), (x, xd)) in chunks {
        let (p, dp, x, xd) = (l.load(p), l.load(dp), l.load(x), l.load(xd));
        acc[0] = l.mul_add(acc[0], p, x);
        acc[1] = l.mul_add(acc[1], p, xd);
        acc[2] = l.mul_add(acc[2], dp, x);
        acc[3] = l.mul_add(acc[3], dp, xd);
        acc[4] = l.mul_add(acc[4], l.load(cj), x);
    }
    // a loop, not `acc.map`: the array map is not inlined into the step
    let mut out = [0.0; 5];
    for (o, a) in out.iter_mut().zip(acc) {
        *o = l.sum(a);
    }
    for j in n / 4 * 4..n {
        out[0] += phi[j] * q[j];
        out[1] += phi[j] * qd[j];
        out[2] += dphi[j] * q[j];
        out[3] += dphi[j] * qd[j];
        out[4] += c[j] * q[j];
    }
    out
}

/// Wheel displacement, velocity and the part of the acceleration not proportional to q̈
/// (z_w, ż_w, z̈_w − φᵀq̈) from bridge state (q, q̇).
#[inline(always)]
pub(crate) fn wheel_motion<L: Lanes>(
    l: L,
    kin: &Kinematics,
    slot: Option<usize>,
    k: usize,
    v: f64,
    q: &[f64],
    qd: &[f64],
) -> (f64, f64, f64) {
    let [r, r1, r2] = kin.rail[k];
    match slot {
        Some(i) => {
            let win = kin.window(i);
            let [w, wd, w1, w1d, w2] = wheel_sums(
                l,
                &kin.phi(i)[win.clone()],
                &kin.dphi(i)[win.clone()],
                &kin.ddphi(i)[win.clone()],
                &q[win.clone()],
                &qd[win],
            );
            (
                w + r,
                wd + v * w1 + v * r1,
                2.0 * v * w1d + v * v * w2 + v * v * r2,
            )
        }
        None => (r, v * r1, v * v * r2),
    }
}
