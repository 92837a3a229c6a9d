//! Riding comfort of the car body (`docs/model.md`): frequency-weighted r.m.s. accelerations and
//! the comfort levels they fall in.
//!
//! * Sperling ride index (r.m.s. form): W_z = 4.42 · a_w^0.3, a_w the r.m.s. of the vertical
//!   car-body acceleration weighted by B_s(f) = 0.588 √[(1.911 f² + (0.25 f²)²) /
//!   ((1 − 0.277 f²)² + (1.563 f − 0.0368 f³)²)], which is |H(jf)| of the rational
//!   H(p) = 0.588 (1.3824 p + 0.25 p²)/(1 + 1.563 p + 0.277 p² + 0.0368 p³), p = s/2π.
//! * ISO 2631-1 W_k (ISO 8041-1 form): H_h·H_l·H_t·H_s (band limits 0.4–100 Hz, transition
//!   f₃ = f₄ = 12.5 Hz, upward step f₅ = 2.37, f₆ = 3.35 Hz).
//!
//! Both filters are discretised by the bilinear transform at the integration's Δt and run
//! during the integration (no history needed). The r.m.s. of each car is taken over the time
//! its axles are on the span (first axle enters → last axle leaves).

use serde::{Deserialize, Serialize};

use limits::*;

/// The comfort and deck limits, each with its source.
pub mod limits {
    /// SNCF / Taiwan HSR car-body acceleration limit (0.05 g) \[m/s²\], the paper's criterion.
    pub const SNCF_BODY_ACCEL_M_S2: f64 = 0.49;
    /// EN 1990 Annex A2 Table A2.9: car-body vertical acceleration for "very good" comfort \[m/s²\].
    pub const EN1990_VERY_GOOD_M_S2: f64 = 1.0;
    /// EN 1990 Annex A2 Table A2.9: "good" \[m/s²\].
    pub const EN1990_GOOD_M_S2: f64 = 1.3;
    /// EN 1990 Annex A2 Table A2.9: "acceptable" \[m/s²\].
    pub const EN1990_ACCEPTABLE_M_S2: f64 = 2.0;
    /// EN 1990 A2.4.4.2.1(4): peak deck acceleration on ballasted track \[m/s²\].
    pub const DECK_BALLASTED_M_S2: f64 = 3.5;
    /// EN 1990 A2.4.4.2.1(4): peak deck acceleration on ballastless track \[m/s²\].
    pub const DECK_BALLASTLESS_M_S2: f64 = 5.0;
    /// Sperling ride index scale: "excellent" below.
    pub const SPERLING_EXCELLENT: f64 = 2.5;
    /// Sperling: "good" below.
    pub const SPERLING_GOOD: f64 = 2.75;
    /// Sperling: "acceptable" below.
    pub const SPERLING_ACCEPTABLE: f64 = 3.0;
    /// ISO 2631-1 Annex C: "not uncomfortable" below \[m/s²\].
    pub const ISO2631_NOT_UNCOMFORTABLE_M_S2: f64 = 0.315;
    /// ISO 2631-1 Annex C: "a little uncomfortable" below \[m/s²\].
    pub const ISO2631_LITTLE_UNCOMFORTABLE_M_S2: f64 = 0.63;
    /// ISO 2631-1 Annex C: "fairly uncomfortable" below \[m/s²\].
    pub const ISO2631_FAIRLY_UNCOMFORTABLE_M_S2: f64 = 1.0;
    /// ISO 2631-1 Annex C: "uncomfortable" below \[m/s²\].
    pub const ISO2631_UNCOMFORTABLE_M_S2: f64 = 1.6;
    /// ISO 2631-1 Annex C: "very uncomfortable" below \[m/s²\].
    pub const ISO2631_VERY_UNCOMFORTABLE_M_S2: f64 = 2.5;
}

/// A rational analog transfer function N(s)/D(s), coefficients in ascending powers of s.
#[derive(Debug, Clone, PartialEq)]
pub struct Analog {
    pub num: Vec<f64>,
    pub den: Vec<f64>,
}

impl Analog {
    /// H(j2πf).
    pub fn response(&self, f_hz: f64) -> (f64, f64) {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let eval = |c: &[f64]| {
            // Σ c_i (jw)^i
            let (mut re, mut im) = (0.0, 0.0);
            let (mut pr, mut pi) = (1.0, 0.0);
            for &ci in c {
                re += ci * pr;
                im += ci * pi;
                let npr = -pi * w;
                let npi = pr * w;
                pr = npr;
                pi = npi;
            }
            (re, im)
        };
        let (nr, ni) = eval(&self.num);
        let (dr, di) = eval(&self.den);
        let d2 = dr * dr + di * di;
        ((nr * dr + ni * di) / d2, (ni * dr - nr * di) / d2)
    }

    /// |H(j2πf)|.
    pub fn magnitude(&self, f_hz: f64) -> f64 {
        let (r, i) = self.response(f_hz);
        (r * r + i * i).sqrt()
    }
}

/// Largest section order the fixed-size digital filter holds.
const MAX_ORDER: usize = 2;

/// A digital filter section (order ≤ 2), fixed-size (no heap): the bilinear transform of an
/// analog section, realised as the trapezoidal rule on the section's state-space form
/// (x′ = A x + B u, y = C x + D u; the trapezoidal rule is the bilinear transform) and stepped
/// in increments, x ← x + P x + Q ū with ū the mean of the last two inputs. At the meters'
/// sampling rate (Δt ≈ 10⁻⁴ s, poles of 0.4 … 100 Hz) the poles of a direct form crowd
/// z = 1 and its states cancel each other in every output; here the states are the analog
/// ones and each step adds a small increment, so the rounding noise stays near the unit
/// roundoff (`tests` below: 10⁻¹⁴ of the output where the transposed direct form gave
/// 10⁻¹¹ for W_k and 10⁻⁹ for Sperling's third-order section).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Digital {
    p: [[f64; MAX_ORDER]; MAX_ORDER],
    q: [f64; MAX_ORDER],
    c: [f64; MAX_ORDER],
    d: f64,
    x: [f64; MAX_ORDER],
    u_prev: f64,
}

impl Digital {
    /// Bilinear transform s = (2/Δt)(1 − z⁻¹)/(1 + z⁻¹) of an analog section (order ≤ 2,
    /// numerator degree ≤ denominator degree) in the form above.
    pub fn bilinear(h: &Analog, dt: f64) -> Digital {
        let m = h
            .den
            .iter()
            .rposition(|&c| c != 0.0)
            .expect("a non-zero denominator");
        assert!(
            m <= MAX_ORDER,
            "filter sections are of order <= {MAX_ORDER}"
        );
        assert!(
            h.num.iter().rposition(|&c| c != 0.0).unwrap_or(0) <= m,
            "a proper section"
        );
        let lead = h.den[m];
        let al = |i: usize| h.den[i] / lead;
        let be = |i: usize| h.num.get(i).copied().unwrap_or(0.0) / lead;
        let mut f = Digital {
            p: [[0.0; MAX_ORDER]; MAX_ORDER],
            q: [0.0; MAX_ORDER],
            c: [0.0; MAX_ORDER],
            d: be(m),
            x: [0.0; MAX_ORDER],
            u_prev: 0.0,
        };
        let th = 0.5 * dt;
        match m {
            0 => {}
            1 => {
                // x′ = −α₀ x + u, y = (β₀ − β₁α₀) x + β₁ u
                let (a0, den) = (al(0), 1.0 + th * al(0));
                f.p[0][0] = -dt * a0 / den;
                f.q[0] = dt / den;
                f.c[0] = be(0) - be(1) * a0;
            }
            _ => {
                // controllable form: x₁′ = x₂, x₂′ = −α₀ x₁ − α₁ x₂ + u,
                // y = (β₀ − β₂α₀) x₁ + (β₁ − β₂α₁) x₂ + β₂ u;
                // (I − Δt/2 A)⁻¹ = [[1 + th α₁, th], [−th α₀, 1]] / det
                let (a0, a1) = (al(0), al(1));
                let det = 1.0 + th * a1 + th * th * a0;
                let mi = [
                    [(1.0 + th * a1) / det, th / det],
                    [-th * a0 / det, 1.0 / det],
                ];
                let a = [[0.0, 1.0], [-a0, -a1]];
                for ((p, q), mr) in f.p.iter_mut().zip(f.q.iter_mut()).zip(&mi) {
                    for (col, pc) in p.iter_mut().enumerate() {
                        *pc = dt * (mr[0] * a[0][col] + mr[1] * a[1][col]);
                    }
                    *q = dt * mr[1];
                }
                f.c = [be(0) - be(2) * a0, be(1) - be(2) * a1];
            }
        }
        f
    }

    /// Filter one sample.
    #[inline]
    pub fn step(&mut self, u: f64) -> f64 {
        // over the full MAX_ORDER: the coefficients past the section's order are zero, so its
        // extra states stay exactly zero (branch-free)
        let (p, q, x) = (&self.p, &self.q, &mut self.x);
        let ub = 0.5 * (self.u_prev + u);
        let d0 = p[0][0] * x[0] + p[0][1] * x[1] + q[0] * ub;
        let d1 = p[1][0] * x[0] + p[1][1] * x[1] + q[1] * ub;
        x[0] += d0;
        x[1] += d1;
        self.u_prev = u;
        self.c[0] * x[0] + self.c[1] * x[1] + self.d * u
    }
}

/// The Sperling weighting B_s as an analog filter in s.
pub fn sperling_weighting() -> Analog {
    let tp = 2.0 * std::f64::consts::PI;
    let alpha = 1.911f64.sqrt();
    Analog {
        num: vec![0.0, 0.588 * alpha / tp, 0.588 * 0.25 / (tp * tp)],
        den: vec![1.0, 1.563 / tp, 0.277 / (tp * tp), 0.0368 / (tp * tp * tp)],
    }
}

/// The Sperling weighting as the cascade the meters run: the real pole with the zero at
/// s = 0, then the complex pole pair with the other zero. Mathematically the product is
/// [`sperling_weighting`] (the bilinear transform maps a product to the product); in floating
/// point two short sections are better conditioned than one of third order (see
/// [`Digital`]).
pub fn sperling_sections() -> Vec<Analog> {
    let tp = 2.0 * std::f64::consts::PI;
    let alpha = 1.911f64.sqrt();
    // D(p) = 1 + 1.563 p + 0.277 p² + 0.0368 p³ = (1 − p/r)(1 + β p + γ p²), r its real root
    let d = |p: f64| 1.0 + p * (1.563 + p * (0.277 + p * 0.0368));
    let d1 = |p: f64| 1.563 + p * (2.0 * 0.277 + p * 3.0 * 0.0368);
    let mut r = -0.75; // D(−1) < 0 < D(−0.5); D is increasing there
    for _ in 0..8 {
        r -= d(r) / d1(r);
    }
    let (beta, gamma) = (1.563 + 1.0 / r, -0.0368 * r);
    vec![
        Analog {
            num: vec![0.0, 0.588 / tp],
            den: vec![1.0, -1.0 / (r * tp)],
        },
        Analog {
            num: vec![alpha, 0.25 / tp],
            den: vec![1.0, beta / tp, gamma / (tp * tp)],
        },
    ]
}

/// The closed-form Sperling weighting |B_s(f)| (`docs/model.md`).
pub fn sperling_magnitude(f: f64) -> f64 {
    let f2 = f * f;
    0.588
        * ((1.911 * f2 + (0.25 * f2).powi(2))
            / ((1.0 - 0.277 * f2).powi(2) + (1.563 * f - 0.0368 * f2 * f).powi(2)))
        .sqrt()
}

/// The ISO 2631-1 W_k weighting as a cascade of analog sections.
pub fn iso_wk_sections() -> Vec<Analog> {
    let w = |f: f64| 2.0 * std::f64::consts::PI * f;
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    let q1 = std::f64::consts::FRAC_1_SQRT_2;
    let q2 = q1;
    let (q4, q5, q6) = (0.63, 0.91, 0.91);
    vec![
        // H_h = s²/(s² + ω1 s/Q1 + ω1²)
        Analog {
            num: vec![0.0, 0.0, 1.0],
            den: vec![w1 * w1, w1 / q1, 1.0],
        },
        // H_l = 1/(1 + s/(Q2 ω2) + (s/ω2)²)
        Analog {
            num: vec![1.0],
            den: vec![1.0, 1.0 / (q2 * w2), 1.0 / (w2 * w2)],
        },
        // H_t = (1 + s/ω3)/(1 + s/(Q4 ω4) + (s/ω4)²)
        Analog {
            num: vec![1.0, 1.0 / w3],
            den: vec![1.0, 1.0 / (q4 * w4), 1.0 / (w4 * w4)],
        },
        // H_s = (1 + s/(Q5 ω5) + (s/ω5)²)/(1 + s/(Q6 ω6) + (s/ω6)²) · (ω5/ω6)²
        Analog {
            num: [1.0, 1.0 / (q5 * w5), 1.0 / (w5 * w5)]
                .iter()
                .map(|c| c * (w5 / w6).powi(2))
                .collect(),
            den: vec![1.0, 1.0 / (q6 * w6), 1.0 / (w6 * w6)],
        },
    ]
}

/// |W_k(f)| of the analog cascade.
pub fn iso_wk_magnitude(f: f64) -> f64 {
    iso_wk_sections().iter().map(|s| s.magnitude(f)).product()
}

/// A streaming weighted r.m.s. meter over a time window (no filter = unweighted).
#[derive(Debug, Clone)]
pub struct Meter {
    sections: Vec<Digital>,
    sum_sq: f64,
    count: usize,
    /// No non-zero sample yet: every filter state is exactly zero, so a zero sample gives a
    /// zero output without running the filters (a car waiting at rest on the approach).
    quiet: bool,
}

impl Meter {
    pub fn new(sections: &[Analog], dt: f64) -> Meter {
        Meter {
            sections: sections.iter().map(|s| Digital::bilinear(s, dt)).collect(),
            sum_sq: 0.0,
            count: 0,
            quiet: true,
        }
    }
    /// Feed one sample; it counts toward the r.m.s. when `inside` the window.
    #[inline]
    pub fn push(&mut self, x: f64, inside: bool) {
        if self.quiet && x == 0.0 {
            self.count += usize::from(inside);
            return;
        }
        self.quiet = false;
        let mut y = x;
        for s in &mut self.sections {
            y = s.step(y);
        }
        if inside {
            self.sum_sq += y * y;
            self.count += 1;
        }
    }
    /// Set the running totals (the batched integration's meters hand theirs back).
    pub(crate) fn set_totals(&mut self, sum_sq: f64, count: usize, quiet: bool) {
        self.sum_sq = sum_sq;
        self.count = count;
        self.quiet = quiet;
    }

    pub fn rms(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            (self.sum_sq / self.count as f64).sqrt()
        }
    }
}

/// A [`Meter`] of four jobs at once, lane l for job l: the same sections and, lane by lane, the
/// same operations as [`Meter::push`] (the batched integration).
#[derive(Debug, Clone)]
pub(crate) struct MeterLanes {
    /// The sections' coefficients.
    coef: Vec<Digital>,
    /// The states (x₁, x₂, previous input) of each section, lane by lane.
    state: Vec<[[f64; 4]; MAX_ORDER + 1]>,
    /// Scratch: the states before a sample, for the lanes that must keep them.
    saved: Vec<[[f64; 4]; MAX_ORDER + 1]>,
    sum_sq: [f64; 4],
    count: [usize; 4],
    quiet: [bool; 4],
}

impl MeterLanes {
    /// Four fresh copies of `m`'s filter (its totals and states must be those of a new meter).
    pub(crate) fn new(m: &Meter) -> MeterLanes {
        MeterLanes {
            coef: m.sections.clone(),
            state: vec![[[0.0; 4]; MAX_ORDER + 1]; m.sections.len()],
            saved: vec![[[0.0; 4]; MAX_ORDER + 1]; m.sections.len()],
            sum_sq: [0.0; 4],
            count: [0; 4],
            quiet: [true; 4],
        }
    }

    /// Feed one sample per lane (`Meter::push` lane by lane).
    #[inline(always)]
    pub(crate) fn push<L: crate::numeric::simd::Lanes>(
        &mut self,
        l: L,
        x: &[f64; 4],
        inside: bool,
    ) {
        // lanes still quiet on a zero sample only count it, their states untouched
        let hold = [
            self.quiet[0] && x[0] == 0.0,
            self.quiet[1] && x[1] == 0.0,
            self.quiet[2] && x[2] == 0.0,
            self.quiet[3] && x[3] == 0.0,
        ];
        if hold == [true; 4] {
            if inside {
                self.count.iter_mut().for_each(|c| *c += 1);
            }
            return;
        }
        let held = hold.contains(&true);
        if held {
            self.saved.copy_from_slice(&self.state);
        }
        let half = l.splat(0.5);
        let mut y = l.load(x);
        for (f, z) in self.coef.iter().zip(self.state.iter_mut()) {
            // `Digital::step` in vectors
            let u = y;
            let (x0, x1) = (l.load(&z[0]), l.load(&z[1]));
            let ub = l.mul(half, l.add(l.load(&z[2]), u));
            let d0 = l.add(
                l.add(l.mul(l.splat(f.p[0][0]), x0), l.mul(l.splat(f.p[0][1]), x1)),
                l.mul(l.splat(f.q[0]), ub),
            );
            let d1 = l.add(
                l.add(l.mul(l.splat(f.p[1][0]), x0), l.mul(l.splat(f.p[1][1]), x1)),
                l.mul(l.splat(f.q[1]), ub),
            );
            let (x0, x1) = (l.add(x0, d0), l.add(x1, d1));
            l.store(x0, &mut z[0]);
            l.store(x1, &mut z[1]);
            l.store(u, &mut z[2]);
            y = l.add(
                l.add(l.mul(l.splat(f.c[0]), x0), l.mul(l.splat(f.c[1]), x1)),
                l.mul(l.splat(f.d), u),
            );
        }
        let mut yy = [0.0; 4];
        l.store(y, &mut yy);
        for i in 0..4 {
            if hold[i] {
                if inside {
                    self.count[i] += 1;
                }
                continue;
            }
            self.quiet[i] = false;
            if inside {
                self.sum_sq[i] += yy[i] * yy[i];
                self.count[i] += 1;
            }
        }
        if held {
            for (z, s) in self.state.iter_mut().zip(&self.saved) {
                for (zi, si) in z.iter_mut().zip(s) {
                    for i in 0..4 {
                        if hold[i] {
                            zi[i] = si[i];
                        }
                    }
                }
            }
        }
    }

    /// Lane `i`'s totals (sum of squares, count, quiet).
    pub(crate) fn totals(&self, i: usize) -> (f64, usize, bool) {
        (self.sum_sq[i], self.count[i], self.quiet[i])
    }
}

/// Sperling W_z from the weighted r.m.s. acceleration \[m/s²\].
pub fn sperling_wz(aw_rms: f64) -> f64 {
    4.42 * libm::pow(aw_rms, 0.3)
}

/// Comfort levels of one passage (limits: [`crate::observe::metrics`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ComfortLevels {
    /// Max car-body vertical acceleration ≤ 0.49 m/s² (0.05 g; SNCF, Taiwan HSR; the paper's limit).
    pub sncf_0_49_ok: bool,
    /// EN 1990 A2 Table A2.9 level of the max car-body acceleration: "very good" (≤ 1.0),
    /// "good" (≤ 1.3), "acceptable" (≤ 2.0), "not acceptable".
    pub en1990_level: String,
    /// Deck acceleration (EN 1990 A2.4.4.2.1, modes ≤ cutoff) ≤ 3.5 m/s² (ballasted track).
    pub deck_ballasted_ok: bool,
    /// Deck acceleration ≤ 5 m/s² (ballastless track).
    pub deck_ballastless_ok: bool,
    /// Sperling scale: "excellent" (< 2.5), "good" (< 2.75), "acceptable" (< 3.0), "poor".
    pub sperling_level: String,
    /// ISO 2631-1 Annex C: "not uncomfortable" (< 0.315), "a little uncomfortable" (< 0.63),
    /// "fairly uncomfortable" (< 1.0), "uncomfortable" (< 1.6), "very uncomfortable" (< 2.5),
    /// "extremely uncomfortable".
    pub iso2631_level: String,
}

/// EN 1990 A2 level of a car-body acceleration \[m/s²\].
pub fn en1990_level(a: f64) -> &'static str {
    if a <= EN1990_VERY_GOOD_M_S2 {
        "very good"
    } else if a <= EN1990_GOOD_M_S2 {
        "good"
    } else if a <= EN1990_ACCEPTABLE_M_S2 {
        "acceptable"
    } else {
        "not acceptable"
    }
}

/// Sperling level of W_z.
pub fn sperling_level(wz: f64) -> &'static str {
    if wz < SPERLING_EXCELLENT {
        "excellent"
    } else if wz < SPERLING_GOOD {
        "good"
    } else if wz < SPERLING_ACCEPTABLE {
        "acceptable"
    } else {
        "poor"
    }
}

/// ISO 2631-1 Annex C level of a W_k-weighted r.m.s. \[m/s²\].
pub fn iso2631_level(a: f64) -> &'static str {
    if a < ISO2631_NOT_UNCOMFORTABLE_M_S2 {
        "not uncomfortable"
    } else if a < ISO2631_LITTLE_UNCOMFORTABLE_M_S2 {
        "a little uncomfortable"
    } else if a < ISO2631_FAIRLY_UNCOMFORTABLE_M_S2 {
        "fairly uncomfortable"
    } else if a < ISO2631_UNCOMFORTABLE_M_S2 {
        "uncomfortable"
    } else if a < ISO2631_VERY_UNCOMFORTABLE_M_S2 {
        "very uncomfortable"
    } else {
        "extremely uncomfortable"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steady-state gain of a meter's filters for a sine of frequency f (r.m.s. ratio).
    fn digital_gain(sections: &[Analog], f: f64, dt: f64) -> f64 {
        let mut m = Meter::new(sections, dt);
        let settle = (10.0 / f).max(20.0);
        let total = settle + 20.0 / f;
        let n = (total / dt) as usize;
        for i in 0..n {
            let t = i as f64 * dt;
            m.push((2.0 * std::f64::consts::PI * f * t).sin(), t >= settle);
        }
        m.rms() * std::f64::consts::SQRT_2
    }

    #[test]
    fn iso_wk_matches_the_iso_8041_values() {
        // ISO 8041 tabulated |W_k|: ≈ 0.482 at 1 Hz, 0.965 at 4 Hz, 0.988 at 10 Hz
        for (f, want) in [(1.0, 0.482), (4.0, 0.965), (10.0, 0.988)] {
            let got = iso_wk_magnitude(f);
            assert!((got - want).abs() < 0.005, "|Wk({f})| = {got}, want {want}");
        }
        // the bilinear discretisation at Δt = 2.5e-4 s keeps the gain within 0.5 %
        let s = iso_wk_sections();
        for f in [0.5, 1.0, 4.0, 10.0, 30.0] {
            let (d, a) = (digital_gain(&s, f, 2.5e-4), iso_wk_magnitude(f));
            assert!(
                (d / a - 1.0).abs() < 5e-3,
                "f = {f}: digital {d}, analog {a}"
            );
        }
    }

    #[test]
    fn sperling_filter_is_the_closed_form_weighting() {
        let h = sperling_weighting();
        for f in [0.3, 1.0, 2.0, 5.0, 10.0, 20.0] {
            let (a, c) = (h.magnitude(f), sperling_magnitude(f));
            assert!((a / c - 1.0).abs() < 1e-12, "f = {f}: {a} vs {c}");
        }
        assert!((sperling_wz(1.0) - 4.42).abs() < 1e-12);
        // the cascade the meters run is the same weighting: its product against the closed
        // form (measured ≤ 4e-16) and its bilinear discretisation (warping ≤ 0.5 %)
        let s = sperling_sections();
        for f in [0.05, 0.3, 1.0, 2.0, 5.0, 10.0, 20.0, 80.0] {
            let a: f64 = s.iter().map(|s| s.magnitude(f)).product();
            let c = sperling_magnitude(f);
            assert!((a / c - 1.0).abs() < 4e-15, "f = {f}: {a} vs {c}");
            let d = digital_gain(&s, f, 2.5e-4);
            assert!((d / c - 1.0).abs() < 5e-3, "f = {f}: digital {d} vs {c}");
        }
    }

    /// The meters' rounding noise: a linear filter's output to 3x is 3 times its output to x in
    /// exact arithmetic, so the largest difference of the two outputs, relative to the largest
    /// output, measures the rounding (10 s of a car-body-like signal, 0.7 … 15 Hz, at
    /// Δt = 2.5e-4 and 1e-4 s). Measured: Sperling 8.9e-15 / 1.0e-14, W_k 8.3e-15 / 1.4e-14;
    /// the transposed direct form II of the same bilinear filters gave 5.6e-10 / 4.8e-9 for
    /// the third-order Sperling section, 8.9e-13 / 4.1e-12 for its two sections and
    /// 1.7e-11 / 5.0e-11 for W_k.
    #[test]
    fn the_meters_round_like_a_well_conditioned_filter() {
        for dt in [2.5e-4, 1e-4] {
            for (what, sections) in [
                ("Sperling", sperling_sections()),
                ("W_k", iso_wk_sections()),
            ] {
                let digital: Vec<Digital> =
                    sections.iter().map(|s| Digital::bilinear(s, dt)).collect();
                let (mut f1, mut f3) = (digital.clone(), digital);
                let (mut diff, mut peak) = (0.0f64, 0.0f64);
                for i in 0..(10.0 / dt) as usize {
                    let t = i as f64 * dt;
                    let x = (2.0 * std::f64::consts::PI * 0.7 * t).sin()
                        + 0.5 * (2.0 * std::f64::consts::PI * 3.1 * t + 1.0).sin()
                        + 0.2 * (2.0 * std::f64::consts::PI * 15.0 * t + 2.0).sin();
                    let (mut y1, mut y3) = (x, 3.0 * x);
                    for (a, b) in f1.iter_mut().zip(f3.iter_mut()) {
                        y1 = a.step(y1);
                        y3 = b.step(y3);
                    }
                    diff = diff.max((y3 - 3.0 * y1).abs());
                    peak = peak.max(y1.abs());
                }
                let d = diff / peak;
                assert!(d < 1e-13, "{what}, dt = {dt}: {d:e}");
            }
        }
    }

    #[test]
    fn levels_follow_the_limits() {
        assert_eq!(en1990_level(0.99), "very good");
        assert_eq!(en1990_level(1.2), "good");
        assert_eq!(en1990_level(2.0), "acceptable");
        assert_eq!(en1990_level(2.01), "not acceptable");
        assert_eq!(sperling_level(2.6), "good");
        assert_eq!(iso2631_level(0.2), "not uncomfortable");
    }
}
