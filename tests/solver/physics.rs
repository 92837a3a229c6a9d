//! Physics verification of the tbi solver against independent references.
//!
//! Every reference used here is implemented *inside this file* (closed-form modal moving-force
//! response, exact Euler–Bernoulli influence lines, an RK4 sprung-mass integrator, spectral
//! integrals), so that a bug in `tbi_solver::reference` or `tbi_solver::bridge::exact_influence`
//! cannot hide a bug in the solver. Conventions: displacements positive downward, t = 0 when
//! the first axle reaches the left support (history column `t_s`).
//!
//! Run with `cargo test --release -p tbi-solver --test physics -- --nocapture` to see the
//! measured numbers.

use std::f64::consts::PI;

use proptest::prelude::*;
use tbi_solver::bridge::{exact_influence, Bridge};
use tbi_solver::case::{
    AmplitudeConvention, BridgeSpec, Case, Damping, DefectSpec, RandomSpec, SolverMethod,
    SolverSpec, SpectrumKind, TrackSpec, VehicleModel, VehicleSpec,
};
use tbi_solver::kinematics::Kinematics;
use tbi_solver::monolithic::{static_solution, Monolithic};
use tbi_solver::newmark::Kernel;
use tbi_solver::params::RandomParams;
use tbi_solver::params::Spectrum;
use tbi_solver::structured::StructuredBaseline as Structured;
use tbi_solver::track::{Harmonics, RandomProfile, Side};
use tbi_solver::SolveError;
use tbi_solver::{simulate_model, simulate_with, History, Method, Model, Options, Outcome, Params};

// ---------------------------------------------------------------------------------------------
// Parameters, restated independently from docs/parameters.md (not read from the crate).
// ---------------------------------------------------------------------------------------------

const G: f64 = 9.81;
const SPAN: f64 = 30.0;
const E_PA: f64 = 29.43e9;
const I_M4: f64 = 4.2155;
const MASS_PER_M: f64 = 36_000.0;
const XI: f64 = 0.025;
const M0: f64 = 41_750.0;
const M1: f64 = 3_040.0;
const MW: f64 = 1_780.0;
/// Axle offsets behind the car's front axle [m] (Wu & Yang 2003; docs/parameters.md).
const CAR_AXLES: [f64; 4] = [0.0, 2.5, 17.5, 20.0];
/// Car period d [m].
const CAR_PERIOD: f64 = 24.0;
/// Newmark step of the paper [s].
const DT0: f64 = 2.5e-4;
/// Modes of the paper's bridge model.
const PAPER_MODES: usize = 20;

fn ei() -> f64 {
    E_PA * I_M4
}

/// R = (½(½m₀ + m₁) + m_w) g (paper Eq. 18).
fn axle_load() -> f64 {
    (0.5 * (0.5 * M0 + M1) + MW) * G
}

fn first_frequency_hz() -> f64 {
    (PI / SPAN).powi(2) * (ei() / MASS_PER_M).sqrt() / (2.0 * PI)
}

fn paper_train_axles(cars: usize) -> Vec<f64> {
    (0..cars)
        .flat_map(|c| CAR_AXLES.iter().map(move |o| c as f64 * CAR_PERIOD + o))
        .collect()
}

fn col(h: &History, name: &str) -> Vec<f64> {
    h.column(name)
        .unwrap_or_else(|| panic!("history has no column {name}; columns {:?}", h.columns))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The largest difference of two runs' histories, column by column relative to the column's
/// peak (the time column excluded).
fn worst_history_difference(ha: &History, hb: &History) -> f64 {
    assert_eq!(ha.columns, hb.columns);
    let mut worst: f64 = 0.0;
    for name in ha.columns.iter().filter(|c| *c != "t_s") {
        let (x, y) = (col(ha, name), col(hb, name));
        let peak = max_abs(&y).max(1e-300);
        let d = x
            .iter()
            .zip(&y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
            / peak;
        worst = worst.max(d);
    }
    worst
}

// ---------------------------------------------------------------------------------------------
// Running cases
// ---------------------------------------------------------------------------------------------

/// The resolved parameters of a case (every case here is valid).
fn params(case: &Case) -> Params {
    case.resolve().expect("a valid case")
}

/// The model of a case.
fn model_of(case: &Case) -> Model {
    Model::new(&params(case))
}

/// Simulate a case with the production solver, with or without histories.
fn sim(case: &Case, history: bool) -> Result<Outcome, SolveError> {
    simulate_with(
        &params(case),
        &Options {
            history,
            ..Default::default()
        },
    )
}

/// The resolved random roughness of a spec.
fn random_of(spec: &RandomSpec) -> RandomParams {
    let case = Case {
        track: TrackSpec {
            random: Some(spec.clone()),
            ..Default::default()
        },
        ..Default::default()
    };
    params(&case).track.roughness.random().unwrap().clone()
}

fn harmonics_of(spec: &RandomSpec) -> Harmonics {
    Harmonics::new(&random_of(spec))
}

fn spectrum_of(spec: &RandomSpec) -> Spectrum {
    random_of(spec).spectrum
}

// ---------------------------------------------------------------------------------------------
// Independent closed forms
// ---------------------------------------------------------------------------------------------

/// Exact EB influence line: mid-span deflection of a simply supported beam under a unit load at
/// x [m/N]: x(3L² − 4x²)/(48EI) for x ≤ L/2, symmetric; 0 off the span.
fn midspan_influence_exact(l: f64, ei: f64, x: f64) -> f64 {
    if !(0.0..=l).contains(&x) {
        return 0.0;
    }
    let s = if x <= 0.5 * l { x } else { l - x };
    s * (3.0 * l * l - 4.0 * s * s) / (48.0 * ei)
}

/// Exact EB influence line at a general point a under a unit load at x [m/N], written from the
/// textbook formula for the left part of the beam, w(a) = P b a (L² − a² − b²)/(6 L EI), a ≤ x,
/// b = L − x, and Maxwell symmetry otherwise.
fn influence_exact(l: f64, ei: f64, a: f64, x: f64) -> f64 {
    if !(0.0..=l).contains(&x) || !(0.0..=l).contains(&a) {
        return 0.0;
    }
    let (aa, xx) = if a <= x { (a, x) } else { (x, a) };
    let b = l - xx;
    b * aa * (l * l - aa * aa - b * b) / (6.0 * l * ei)
}

/// (q, q̇) at τ of q̈ + 2ξωq̇ + ω²q = f₀ sin(Ωτ), q(0) = q̇(0) = 0, written from the complex
/// particular solution q_p = Im(f₀ e^{iΩτ}/(ω² − Ω² + 2iξωΩ)) plus the damped homogeneous part.
fn sdof_sine(omega: f64, xi: f64, f0: f64, big: f64, tau: f64) -> (f64, f64) {
    let (dr, di) = (omega * omega - big * big, 2.0 * xi * omega * big);
    let den = dr * dr + di * di;
    assert!(
        den > 0.0,
        "exact undamped resonance is not used in these tests"
    );
    // C = f0 / (dr + i di)
    let (cr, ci) = (f0 * dr / den, -f0 * di / den);
    let (s, c) = (big * tau).sin_cos();
    let qp = cr * s + ci * c;
    let qpd = big * (cr * c - ci * s);
    let wd = omega * (1.0 - xi * xi).sqrt();
    let a = -ci; // q_h(0) = −q_p(0)
    let b = (-big * cr + xi * omega * a) / wd; // q̇_h(0) = −q̇_p(0)
    let e = (-xi * omega * tau).exp();
    let (sd, cd) = (wd * tau).sin_cos();
    let qh = e * (a * cd + b * sd);
    let qhd = e * ((-xi * omega * a + wd * b) * cd + (-xi * omega * b - wd * a) * sd);
    (qp + qh, qpd + qhd)
}

/// Free damped vibration from (q₀, q̇₀) after a time s.
fn sdof_free(omega: f64, xi: f64, q0: f64, qd0: f64, s: f64) -> f64 {
    let wd = omega * (1.0 - xi * xi).sqrt();
    let (sn, cs) = (wd * s).sin_cos();
    (-xi * omega * s).exp() * (q0 * cs + (qd0 + xi * omega * q0) / wd * sn)
}

/// Closed-form modal mid-span deflection at time t under equal forces P at `axles` (offsets
/// behind the first) moving at v over the paper bridge, `modes` modes, damping ξ.
struct MovingForces {
    l: f64,
    v: f64,
    p: f64,
    axles: Vec<f64>,
    /// (ω_j, Ω_j, φ_j(L/2), state at exit (q, q̇) per unit f₀).
    modes: Vec<(f64, f64, f64, (f64, f64))>,
    f0: f64,
    xi: f64,
}

impl MovingForces {
    fn new(axles: &[f64], p: f64, v: f64, modes: usize) -> Self {
        let l = SPAN;
        let xi = XI;
        let c = (ei() / MASS_PER_M).sqrt();
        let modes = (1..=modes)
            .map(|j| {
                let kj = j as f64 * PI / l;
                let omega = kj * kj * c;
                let big = kj * v;
                let exit = sdof_sine(omega, xi, 1.0, big, l / v);
                (omega, big, (kj * 0.5 * l).sin(), exit)
            })
            .collect();
        MovingForces {
            l,
            v,
            p,
            axles: axles.to_vec(),
            modes,
            f0: 2.0 * p / (MASS_PER_M * l),
            xi,
        }
    }

    fn midspan(&self, t: f64) -> f64 {
        let t_on = self.l / self.v;
        let mut w = 0.0;
        for &(omega, big, phi_mid, (qe, qde)) in &self.modes {
            if phi_mid.abs() < 1e-12 {
                continue; // even modes have a node at mid-span
            }
            let mut q = 0.0;
            for &o in &self.axles {
                let tau = t - o / self.v;
                if tau <= 0.0 {
                    continue;
                }
                if tau <= t_on {
                    q += sdof_sine(omega, self.xi, self.f0, big, tau).0;
                } else {
                    q += sdof_free(omega, self.xi, self.f0 * qe, self.f0 * qde, tau - t_on);
                }
            }
            w += phi_mid * q;
        }
        w
    }

    /// Exact static maximum of the mid-span deflection under the same forces, scanning the
    /// front-axle position at 1 mm and refining by golden section.
    fn static_max_exact(&self) -> f64 {
        let len = self.axles.iter().cloned().fold(0.0, f64::max);
        let f = |xf: f64| -> f64 {
            self.axles
                .iter()
                .map(|o| self.p * midspan_influence_exact(self.l, ei(), xf - o))
                .sum()
        };
        let h = 1e-3;
        let n = ((self.l + len) / h).ceil() as usize;
        let (mut best, mut xb) = (f64::NEG_INFINITY, 0.0);
        for i in 0..=n {
            let x = i as f64 * h;
            let w = f(x);
            if w > best {
                best = w;
                xb = x;
            }
        }
        golden_max(&f, xb - h, xb + h).max(best)
    }
}

fn golden_max(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..80 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    f(0.5 * (a + b))
}

fn moving_force_case(axles: Vec<f64>, p: f64, v: f64) -> Case {
    Case {
        speed_m_s: Some(v),
        vehicle: VehicleSpec {
            model: Some(VehicleModel::MovingForce),
            force_n: Some(p),
            axles_m: Some(axles),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Run tbi on moving forces and compare with the closed form: (history error / peak, DAF, DAF_ref).
fn moving_force_errors(label: &str, axles: Vec<f64>, v: f64) -> (f64, f64, f64) {
    let p = axle_load();
    let case = moving_force_case(axles.clone(), p, v);
    let out = sim(&case, true).expect("moving-force case runs");
    let h = out.history.expect("history");
    let t = col(&h, "t_s");
    let w = col(&h, "midspan_deflection_m");
    assert!(
        t[0].abs() < 1e-12,
        "history starts at t = 0 (first force at the support)"
    );
    let cf = MovingForces::new(&axles, p, v, case.bridge.modes.unwrap_or(PAPER_MODES));
    let wref: Vec<f64> = t.iter().map(|&ti| cf.midspan(ti)).collect();
    let peak = max_abs(&wref);
    let err = w
        .iter()
        .zip(&wref)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / peak;
    // continuous-time maximum of the closed form, refined around the sampled maximum
    let imax = wref
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.partial_cmp(b.1).unwrap())
        .unwrap()
        .0;
    let (ta, tb) = (t[imax.saturating_sub(1)], t[(imax + 1).min(t.len() - 1)]);
    let wmax_ref = (0..=400)
        .map(|i| cf.midspan(ta + (tb - ta) * i as f64 / 400.0))
        .fold(f64::NEG_INFINITY, f64::max);
    let stat = cf.static_max_exact();
    let daf_ref = wmax_ref / stat;
    let s = &out.summary;
    println!(
        "{label} v = {v:.2} m/s: history err/peak = {err:.3e}, DAF tbi = {:.6}, closed form = {daf_ref:.6} \
         (rel {:.2e}); static tbi = {:.6e} m, exact = {stat:.6e} m",
        s.daf,
        rel(s.daf, daf_ref),
        s.static_midspan_deflection_m
    );
    // the solver's static reference (same modes) against the exact influence lines; measured
    // 2.0e-5 (a single force: 20 modes truncate a point load most) and 8.8e-7 (the train)
    assert!(
        rel(s.static_midspan_deflection_m, stat) < 1e-4,
        "{label} v={v}: static {} vs exact {stat}",
        s.static_midspan_deflection_m
    );
    (err, s.daf, daf_ref)
}

// ---------------------------------------------------------------------------------------------
// 1. Moving forces against the closed form
// ---------------------------------------------------------------------------------------------

#[test]
fn closed_form_helper_matches_duhamel_quadrature() {
    // Check the test's own closed form against Duhamel's integral by Simpson quadrature, so the
    // reference used below is itself verified.
    let c = (ei() / MASS_PER_M).sqrt();
    for (j, v) in [(1usize, 77.76), (1, 20.0), (3, 100.0)] {
        let kj = j as f64 * PI / SPAN;
        let (omega, big) = (kj * kj * c, kj * v);
        let wd = omega * (1.0 - XI * XI).sqrt();
        let duhamel = |tau: f64| -> f64 {
            let n = 20_000;
            let h = tau / n as f64;
            let f = |s: f64| {
                (big * s).sin() * (-XI * omega * (tau - s)).exp() * (wd * (tau - s)).sin() / wd
            };
            let mut acc = f(0.0) + f(tau);
            for i in 1..n {
                acc += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
            }
            acc * h / 3.0
        };
        let taus: Vec<f64> = (1..=12).map(|i| i as f64 * SPAN / v / 12.0).collect();
        let qd: Vec<f64> = taus.iter().map(|&t| duhamel(t)).collect();
        let peak = max_abs(&qd);
        for (t, q) in taus.iter().zip(&qd) {
            let (qc, _) = sdof_sine(omega, XI, 1.0, big, *t);
            assert!(
                (qc - q).abs() < 1e-9 * peak,
                "mode {j}, v {v}, τ {t}: closed {qc} vs Duhamel {q}"
            );
        }
        // velocity by central difference of the closed form
        let t = 0.37 * SPAN / v;
        let e = 1e-6;
        let num = (sdof_sine(omega, XI, 1.0, big, t + e).0
            - sdof_sine(omega, XI, 1.0, big, t - e).0)
            / (2.0 * e);
        let (_, qdot) = sdof_sine(omega, XI, 1.0, big, t);
        assert!((num - qdot).abs() < 1e-6 * qdot.abs().max(peak * omega));
    }
}

#[test]
fn moving_single_force_matches_closed_form() {
    for v in [20.0, 50.0, 100.0] {
        let (err, daf, daf_ref) = moving_force_errors("single force", vec![0.0], v);
        // measured: history 2.9e-6 … 7.6e-6 of the peak, DAF 1.5e-5 … 2.2e-5 (Δt = 2.5e-4 s)
        assert!(err < 1e-4, "v = {v}: history error {err:.3e} of the peak");
        assert!(
            rel(daf, daf_ref) < 2e-4,
            "v = {v}: DAF {daf} vs closed form {daf_ref}"
        );
    }
}

#[test]
fn moving_train_of_forces_matches_closed_form() {
    let vcr = CAR_PERIOD * first_frequency_hz();
    assert!((vcr - 77.76).abs() < 0.01, "v_cr = {vcr}");
    for v in [40.0, vcr] {
        let (err, daf, daf_ref) =
            moving_force_errors("paper train (20 forces)", paper_train_axles(5), v);
        // measured: history 4.0e-6 (40 m/s) and 2.3e-5 (77.76 m/s, resonance) of the peak,
        // DAF 1.0e-6 … 1.7e-6
        assert!(err < 2e-4, "v = {v}: history error {err:.3e} of the peak");
        assert!(
            rel(daf, daf_ref) < 2e-5,
            "v = {v}: DAF {daf} vs closed form {daf_ref}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 2. DAF → 1 as v → 0
// ---------------------------------------------------------------------------------------------

#[test]
fn daf_tends_to_one_as_speed_tends_to_zero() {
    // Quasi-static theory: the dynamic part of the response is O(α²), α = v/(2 f₁ L) the speed
    // parameter (damped bridge, load crossing slowly), so |DAF − 1| ≲ a few α².
    let mut devs = Vec::new();
    for v in [1.0, 0.5, 0.25] {
        let case = Case {
            speed_m_s: Some(v),
            solver: SolverSpec {
                dt_s: Some(0.01),
                ..Default::default()
            },
            ..Default::default()
        };
        let s = sim(&case, false).unwrap().summary;
        let alpha = v / (2.0 * first_frequency_hz() * SPAN);
        let dev = (s.daf - 1.0).abs();
        println!(
            "slow crossing v = {v} m/s: DAF = {:.7}, |DAF − 1| = {dev:.3e} = {:.2} α² (α = {alpha:.2e})",
            s.daf,
            dev / (alpha * alpha)
        );
        assert!(dev < 10.0 * alpha * alpha, "v = {v}: |DAF − 1| = {dev}");
        devs.push((v, dev));
    }
    for w in devs.windows(2) {
        assert!(
            w[1].1 < w[0].1 / 2.5,
            "|DAF − 1| must fall about quadratically with v: {devs:?}"
        );
    }
    // measured: 9.0e-6 (0.5 m/s) and 1.9e-6 (0.25 m/s)
    assert!(devs[1].1 < 9e-5 && devs[2].1 < 2e-5, "{devs:?}");
}

// ---------------------------------------------------------------------------------------------
// 3. Sprung mass (the paper's Fig. 4 benchmark; docs/validation.md)
// ---------------------------------------------------------------------------------------------

const SM_L: f64 = 25.0;
const SM_EI: f64 = 2.87e9 * 2.90;
const SM_M: f64 = 2303.0;
const SM_MV: f64 = 5750.0;
const SM_KV: f64 = 1595e3;
const SM_V: f64 = 27.78;

/// Independent RK4 modal solution of the sprung mass on the undamped beam:
/// (max mid-span deflection, its time, max |z̈|, its time), sampled every RK4 step.
fn sprung_mass_rk4(modes: usize, dt: f64) -> (f64, f64, f64, f64) {
    let mm = 0.5 * SM_M * SM_L;
    let om2: Vec<f64> = (1..=modes)
        .map(|j| (j as f64 * PI / SM_L).powi(4) * SM_EI / SM_M)
        .collect();
    let n = modes;
    // state: q[0..n], qd[n..2n], z, zd   (z measured from static equilibrium, downward)
    let deriv = |t: f64, s: &[f64], d: &mut [f64]| -> f64 {
        let x = SM_V * t;
        let mut w = 0.0;
        let mut phi = vec![0.0; n];
        for j in 0..n {
            phi[j] = ((j + 1) as f64 * PI * x / SM_L).sin();
            w += phi[j] * s[j];
        }
        let nf = SM_MV * G + SM_KV * (s[2 * n] - w); // contact force, downward on the beam
        for j in 0..n {
            d[j] = s[n + j];
            d[n + j] = -om2[j] * s[j] + phi[j] * nf / mm;
        }
        d[2 * n] = s[2 * n + 1];
        let zdd = -SM_KV * (s[2 * n] - w) / SM_MV;
        d[2 * n + 1] = zdd;
        zdd
    };
    let t_end = SM_L / SM_V;
    let steps = (t_end / dt).round() as usize;
    let h = t_end / steps as f64;
    let dim = 2 * n + 2;
    let mut s = vec![0.0; dim];
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
    );
    let mid: Vec<f64> = (1..=n).map(|j| (j as f64 * PI * 0.5).sin()).collect();
    let (mut wmax, mut tw, mut amax, mut ta) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..steps {
        let t = i as f64 * h;
        let a = deriv(t, &s, &mut k1);
        if a.abs() > amax {
            amax = a.abs();
            ta = t;
        }
        for d in 0..dim {
            tmp[d] = s[d] + 0.5 * h * k1[d];
        }
        deriv(t + 0.5 * h, &tmp, &mut k2);
        for d in 0..dim {
            tmp[d] = s[d] + 0.5 * h * k2[d];
        }
        deriv(t + 0.5 * h, &tmp, &mut k3);
        for d in 0..dim {
            tmp[d] = s[d] + h * k3[d];
        }
        deriv(t + h, &tmp, &mut k4);
        for d in 0..dim {
            s[d] += h / 6.0 * (k1[d] + 2.0 * k2[d] + 2.0 * k3[d] + k4[d]);
        }
        let w: f64 = (0..n).map(|j| mid[j] * s[j]).sum();
        if w > wmax {
            wmax = w;
            tw = t + h;
        }
    }
    (wmax, tw, amax, ta)
}

fn sprung_mass_case(modes: usize, dt: f64) -> Case {
    Case {
        speed_m_s: Some(SM_V),
        bridge: BridgeSpec {
            span_m: Some(SM_L),
            youngs_modulus_pa: Some(2.87e9.into()),
            second_moment_m4: Some(2.90.into()),
            mass_per_length_kg_m: Some(SM_M.into()),
            damping_ratio: Some(Damping::Uniform(0.0)),
            modes: Some(modes),
            ..Default::default()
        },
        vehicle: VehicleSpec {
            model: Some(VehicleModel::SprungMass),
            mass_kg: Some(SM_MV),
            stiffness_n_m: Some(SM_KV),
            damping_n_s_m: Some(0.0),
            ..Default::default()
        },
        solver: SolverSpec {
            dt_s: Some(dt),
            ..Default::default()
        },
        ..Default::default()
    }
}

#[test]
fn sprung_mass_benchmark() {
    let dt = 1e-4;
    let s = sim(&sprung_mass_case(20, dt), false).unwrap().summary;
    let (wr, twr, ar, tar) = sprung_mass_rk4(20, 1e-5);
    let stat = SM_MV * G * SM_L.powi(3) / (48.0 * SM_EI);
    println!(
        "sprung mass: tbi max w = {:.6} mm at {:.4} s, max |z̈| = {:.6} m/s², static = {:.6} mm",
        s.max_midspan_deflection_m * 1e3,
        s.time_of_max_deflection_s,
        s.max_car_body_accel_m_s2,
        s.static_midspan_deflection_m * 1e3
    );
    println!(
        "sprung mass: own RK4 (20 modes, 1e-5 s) max w = {:.6} mm at {twr:.4} s, max |z̈| = {ar:.6} m/s² at {tar:.4} s",
        wr * 1e3
    );
    // the benchmark's reference numbers (docs/validation.md), given to 4 and 3 digits (rounding
    // alone allows 2.1e-4 and 3.4e-3); measured 1.6e-4 and 4.7e-5
    assert!(rel(s.max_midspan_deflection_m, 2.407e-3) < 1e-3);
    assert!(rel(s.max_car_body_accel_m_s2, 0.148) < 4e-3);
    assert!(
        (s.time_of_max_deflection_s - 0.371).abs() <= 5.0 * dt,
        "time of max deflection {}",
        s.time_of_max_deflection_s
    );
    assert!(rel(s.static_midspan_deflection_m, stat) < 1e-4);
    assert!((stat - 2.206e-3).abs() < 0.5e-6);
    // own RK4 reference (much tighter); measured 4.2e-6 and 1.4e-5
    assert!(rel(s.max_midspan_deflection_m, wr) < 5e-5, "vs RK4 {wr}");
    assert!(rel(s.max_car_body_accel_m_s2, ar) < 1e-4, "vs RK4 {ar}");
    assert!((s.time_of_max_deflection_s - twr).abs() <= 3.0 * dt);
}

/// Independent RK4 modal solution of one unsprung mass m in permanent contact crossing the
/// undamped benchmark beam: M q̈ = f with M = M_m I + m φφᵀ (inverted by Sherman–Morrison),
/// f = −M_m ω² q + φ m (g − 2v φ′ᵀq̇ − v² φ″ᵀq). Returns samples every `every` steps:
/// (t, mid-span deflection, contact force N = m(g − z̈_w)).
fn moving_mass_rk4(v: f64, mass: f64, modes: usize, h: f64, every: usize) -> Vec<(f64, f64, f64)> {
    let n = modes;
    let mm = 0.5 * SM_M * SM_L;
    let om2: Vec<f64> = (1..=n)
        .map(|j| (j as f64 * PI / SM_L).powi(4) * SM_EI / SM_M)
        .collect();
    // returns q̈ and the contact force
    let accel = |t: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]| -> f64 {
        let x = v * t;
        let mut phi = vec![0.0; n];
        let (mut d2q, mut d1qd) = (0.0, 0.0);
        for j in 0..n {
            let k = (j + 1) as f64 * PI / SM_L;
            let (sn, cs) = (k * x).sin_cos();
            phi[j] = sn;
            d1qd += k * cs * qd[j]; // φ′ᵀq̇
            d2q += -k * k * sn * q[j]; // φ″ᵀq
        }
        let known = 2.0 * v * d1qd + v * v * d2q; // z̈_w − φᵀq̈
        let mut f: Vec<f64> = (0..n)
            .map(|j| -mm * om2[j] * q[j] + phi[j] * mass * (G - known))
            .collect();
        let pf: f64 = (0..n).map(|j| phi[j] * f[j]).sum();
        let pp: f64 = phi.iter().map(|p| p * p).sum();
        let c = mass * pf / (mm + mass * pp);
        for j in 0..n {
            f[j] = (f[j] - c * phi[j]) / mm;
            qdd[j] = f[j];
        }
        let pq: f64 = (0..n).map(|j| phi[j] * qdd[j]).sum();
        mass * (G - known - pq)
    };
    let steps = ((SM_L / v) / h).floor() as usize;
    let mid: Vec<f64> = (1..=n).map(|j| (j as f64 * PI * 0.5).sin()).collect();
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let mut out = Vec::new();
    let mut a = vec![vec![0.0; n]; 4];
    let (mut tq, mut tqd) = (vec![0.0; n], vec![0.0; n]);
    let mut kq = vec![vec![0.0; n]; 4];
    for i in 0..=steps {
        let t = i as f64 * h;
        let nf = accel(t, &q, &qd, &mut a[0]);
        if i % every == 0 {
            out.push((t, (0..n).map(|j| mid[j] * q[j]).sum(), nf));
        }
        if i == steps {
            break;
        }
        kq[0].copy_from_slice(&qd);
        for st in 1..4 {
            let c = if st == 3 { h } else { 0.5 * h };
            for j in 0..n {
                tq[j] = q[j] + c * kq[st - 1][j];
                tqd[j] = qd[j] + c * a[st - 1][j];
            }
            kq[st].copy_from_slice(&tqd);
            accel(t + c, &tq, &tqd, &mut a[st]);
        }
        for j in 0..n {
            q[j] += h / 6.0 * (kq[0][j] + 2.0 * kq[1][j] + 2.0 * kq[2][j] + kq[3][j]);
            qd[j] += h / 6.0 * (a[0][j] + 2.0 * a[1][j] + 2.0 * a[2][j] + a[3][j]);
        }
    }
    out
}

#[test]
fn moving_mass_matches_independent_rk4() {
    // The moving mass exercises the wheel-inertia terms m_w(φᵀq̈ + 2v φ′ᵀq̇ + v² φ″ᵀq) that
    // the moving-force and sprung-mass checks do not.
    let mass = 5750.0;
    let mut contact_errs = Vec::new();
    // 20 modes: the deflection; 5 modes: the contact force, whose high-mode content (undamped,
    // thousands of periods of mode 20 per passage) no method resolves in phase.
    for (v, dt, modes) in [
        (27.78, 1e-4, 20),
        (60.0, 1e-4, 20),
        (27.78, 1e-4, 5),
        (60.0, 1e-4, 5),
        (60.0, 5e-5, 5),
    ] {
        let mut case = sprung_mass_case(modes, dt);
        case.speed_m_s = Some(v);
        case.vehicle = VehicleSpec {
            model: Some(VehicleModel::MovingMass),
            mass_kg: Some(mass),
            ..Default::default()
        };
        let h = sim(&case, true).unwrap().history.unwrap();
        let (t, w, nf) = (
            col(&h, "t_s"),
            col(&h, "midspan_deflection_m"),
            col(&h, "wheel1_contact_n"),
        );
        let every = (dt / 1e-5f64).round() as usize;
        let reference = moving_mass_rk4(v, mass, modes, 1e-5, every);
        let peak = reference.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
        let (mut ew, mut en): (f64, f64) = (0.0, 0.0);
        let mut cnt = 0;
        for (i, r) in reference.iter().enumerate() {
            if i >= t.len() {
                break;
            }
            assert!((t[i] - r.0).abs() < 1e-9);
            ew = ew.max((w[i] - r.1).abs());
            en = en.max((nf[i] - r.2).abs());
            cnt += 1;
        }
        assert!(cnt + 2 >= t.len());
        let wmax = max_abs(&w);
        let nmin = nf.iter().cloned().fold(f64::INFINITY, f64::min);
        let rmin = reference.iter().map(|r| r.2).fold(f64::INFINITY, f64::min);
        println!(
            "moving mass v = {v}, dt = {dt:.0e}, {modes} modes: max w tbi {:.6e} m, RK4 {peak:.6e} m; history err/peak {:.2e}; \
             contact force err/(mg) {:.2e}; min contact tbi {nmin:.1} N, RK4 {rmin:.1} N",
            wmax,
            ew / peak,
            en / (mass * G)
        );
        // measured 3.2e-6 … 3.0e-5 of the peak
        assert!(
            ew < 2e-4 * peak,
            "v = {v}: deflection history error {:.3e} of the peak",
            ew / peak
        );
        if modes == 5 {
            // measured 2.4e-4 … 9.8e-4 of mg (the 20-mode runs reach 2.1e-2: mode 20 is
            // under-resolved by Δt, see the convergence test)
            assert!(
                en < 2e-3 * mass * G,
                "v = {v}: contact force error {:.3e} of mg",
                en / (mass * G)
            );
            contact_errs.push(en);
        }
    }
    // second order in Δt for the contact force too
    let ratio = contact_errs[1] / contact_errs[2];
    assert!(
        (3.0..=5.0).contains(&ratio),
        "contact-force error ratio {ratio}"
    );
}

// ---------------------------------------------------------------------------------------------
// 4. Convergence in Δt
// ---------------------------------------------------------------------------------------------

struct Run {
    t: Vec<f64>,
    w: Vec<f64>,
    acc: Vec<Vec<f64>>,
}

fn car_run(dt: f64, split: bool, cars: usize) -> Run {
    let case = Case {
        speed_m_s: Some(80.0),
        vehicle: VehicleSpec {
            cars: Some(cars),
            ..Default::default()
        },
        track: TrackSpec {
            defects: Some(DefectSpec::default()),
            ..Default::default()
        },
        solver: SolverSpec {
            dt_s: Some(dt),
            split_events: Some(split),
            ..Default::default()
        },
        ..Default::default()
    };
    let h = sim(&case, true).unwrap().history.unwrap();
    Run {
        t: col(&h, "t_s"),
        w: col(&h, "midspan_deflection_m"),
        acc: (1..=cars)
            .map(|c| col(&h, &format!("car{c}_accel_m_s2")))
            .collect(),
    }
}

/// (deflection error / peak, body-acceleration error / peak) of `run` against `reference`
/// at the common samples.
fn history_errors(run: &Run, reference: &Run, ratio: usize) -> (f64, f64) {
    let mut ew: f64 = 0.0;
    let mut ea: f64 = 0.0;
    let mut n = 0;
    for (i, &t) in run.t.iter().enumerate() {
        let j = i * ratio;
        if j >= reference.t.len() {
            break;
        }
        assert!(
            (reference.t[j] - t).abs() < 1e-9,
            "sample {i}: t {t} vs {}",
            reference.t[j]
        );
        ew = ew.max((run.w[i] - reference.w[j]).abs());
        for c in 0..run.acc.len() {
            ea = ea.max((run.acc[c][i] - reference.acc[c][j]).abs());
        }
        n += 1;
    }
    assert!(n + 2 >= run.t.len());
    let pw = max_abs(&reference.w);
    let pa = reference.acc.iter().map(|a| max_abs(a)).fold(0.0, f64::max);
    (ew / pw, ea / pa)
}

#[test]
fn newmark_converges_second_order_in_dt() {
    let cars = 5;
    let refine = 16usize;
    let reference = car_run(DT0 / refine as f64, true, cars);
    let factors = [2.0, 1.0, 0.5, 0.25];
    let mut rows = Vec::new();
    for split in [true, false] {
        let mut errs = Vec::new();
        for f in factors {
            let dt = DT0 * f;
            let ratio = (dt / (DT0 / refine as f64)).round() as usize;
            let run = car_run(dt, split, cars);
            errs.push(history_errors(&run, &reference, ratio));
        }
        for (i, f) in factors.iter().enumerate() {
            let (ew, ea) = errs[i];
            let ratios = if i > 0 {
                format!(
                    "  ratios w {:.2}, a {:.2}",
                    errs[i - 1].0 / ew,
                    errs[i - 1].1 / ea
                )
            } else {
                String::new()
            };
            println!(
                "split_events = {split:5}: dt = {:.4e} s  err w/peak = {ew:.3e}, err body accel/peak = {ea:.3e}{ratios}",
                DT0 * f
            );
        }
        rows.push(errs);
    }
    // with event splitting: second order for both quantities
    let errs = &rows[0];
    for i in 1..errs.len() {
        let rw = errs[i - 1].0 / errs[i].0;
        let ra = errs[i - 1].1 / errs[i].1;
        assert!(
            (3.0..=5.0).contains(&rw),
            "deflection error ratio {rw:.2} at dt = {}",
            DT0 * factors[i]
        );
        assert!(
            (3.0..=5.0).contains(&ra),
            "body acceleration error ratio {ra:.2} at dt = {}",
            DT0 * factors[i]
        );
    }
    // at the paper's Δt the split scheme is accurate: measured 2.4e-5 (deflection) and 3.3e-5
    // (body acceleration) of the peaks
    assert!(
        errs[1].0 < 2e-4 && errs[1].1 < 3e-4,
        "errors at dt0: {:?}",
        errs[1]
    );
    // without splitting the error is never smaller than with it (reported, order not asserted)
    let nosplit = &rows[1];
    for i in 0..factors.len() {
        assert!(nosplit[i].1 >= 0.5 * errs[i].1);
    }
}

// ---------------------------------------------------------------------------------------------
// 5. Convergence with the number of modes
// ---------------------------------------------------------------------------------------------

#[test]
fn modal_truncation_converges() {
    let mut res = Vec::new();
    for modes in [5usize, 10, 20, 40] {
        let case = Case {
            speed_m_s: Some(80.0),
            bridge: BridgeSpec {
                modes: Some(modes),
                ..Default::default()
            },
            track: TrackSpec {
                defects: Some(DefectSpec::default()),
                ..Default::default()
            },
            ..Default::default()
        };
        let s = sim(&case, false).unwrap().summary;
        println!(
            "modes = {modes:2}: DAF = {:.7}, max w = {:.7e} m, static = {:.7e} m",
            s.daf, s.max_midspan_deflection_m, s.static_midspan_deflection_m
        );
        res.push((s.daf, s.max_midspan_deflection_m));
    }
    let d = |i: usize, k: usize| -> (f64, f64) {
        (
            (res[i].0 - res[k].0).abs() / res[k].0,
            (res[i].1 - res[k].1).abs() / res[k].1,
        )
    };
    let (d1, d2, d3) = (d(0, 1), d(1, 2), d(2, 3));
    println!(
        "modes: successive rel. differences DAF {:.2e} {:.2e} {:.2e}; max w {:.2e} {:.2e} {:.2e}",
        d1.0, d2.0, d3.0, d1.1, d2.1, d3.1
    );
    assert!(d2.0 < d1.0 && d3.0 < d2.0, "DAF differences must shrink");
    assert!(
        d2.1 < d1.1 && d3.1 < d2.1,
        "max deflection differences must shrink"
    );
    // measured: DAF 6.3e-8, max w 1.6e-6
    assert!(d3.0 < 1e-6 && d3.1 < 2e-5, "20 vs 40 modes: {d3:?}");
}

// ---------------------------------------------------------------------------------------------
// 6. Statics
// ---------------------------------------------------------------------------------------------

#[test]
fn static_axle_loads() {
    let model = model_of(&Case::default());
    let r = axle_load();
    assert!((r - 134_764.875).abs() < 1e-6);
    assert!((r / 1e3 - 134.76).abs() < 0.005, "R = {r} N ≈ 134.76 kN");
    assert_eq!(model.train.wheels.len(), 20);
    for (k, w) in model.train.wheels.iter().enumerate() {
        assert!(
            rel(w.static_load_n, r) < 1e-12,
            "wheel {k}: {}",
            w.static_load_n
        );
        let expect = (k / 4) as f64 * CAR_PERIOD + CAR_AXLES[k % 4];
        assert!(
            (w.offset_m - expect).abs() < 1e-12,
            "wheel {k} offset {}",
            w.offset_m
        );
    }
    assert!(rel(model.train.total_load_n(), 20.0 * r) < 1e-12);
}

#[test]
fn static_sag_of_coupled_train_equals_exact_influence_lines() {
    let model = model_of(&Case::default());
    let n = model.modes();
    let r = axle_load();
    let axles = paper_train_axles(5);
    let mid: Vec<f64> = (1..=n).map(|j| (j as f64 * PI * 0.5).sin()).collect();
    let exact_at = |a: f64, xf: f64| -> f64 {
        axles
            .iter()
            .map(|o| r * influence_exact(SPAN, ei(), a, xf - o))
            .sum()
    };
    let mut worst_body: f64 = 0.0;
    for xf in [3.7, 15.0, 27.3, 40.0, 61.1, 88.8, 121.9, 140.0] {
        let u = static_solution(&model, xf).expect("static solve");
        let w: f64 = (0..n).map(|j| mid[j] * u[j]).sum();
        let we = exact_at(0.5 * SPAN, xf);
        println!(
            "static: front axle at {xf:6.1} m: coupled {w:.6e} m, exact {we:.6e} m, rel {:.2e}",
            rel(w, we)
        );
        // measured ≤ 1.5e-5 (20 modes; the largest near the entry, x_f = 15 m)
        assert!(rel(w, we) < 1e-4, "front axle at {xf}: {w} vs {we}");
        // cross-check the crate's exact influence with ours
        let wc: f64 = axles
            .iter()
            .map(|o| r * exact_influence(SPAN, ei(), 0.5 * SPAN, xf - o))
            .sum();
        assert!(rel(wc, we) < 1e-12);
        // the statically determinate cars follow the rail: body bounce = mean of its wheel
        // deflections, pitch = (front − rear bogie)/l₀
        for c in 0..5 {
            let o = model.unit_offset(c);
            let zw: Vec<f64> = (0..4)
                .map(|a| exact_at(xf - axles[4 * c + a], xf))
                .collect();
            let (zb1, zb2) = (0.5 * (zw[0] + zw[1]), 0.5 * (zw[2] + zw[3]));
            let z0 = 0.5 * (zb1 + zb2);
            let th0 = (zb1 - zb2) / 17.5;
            let scale = we.abs().max(1e-6);
            worst_body = worst_body
                .max((u[o] - z0).abs() / scale)
                .max((u[o + 2] - zb1).abs() / scale)
                .max((u[o + 4] - zb2).abs() / scale);
            // measured: body and bogie displacements within 4.1e-5 of the sag (20 modes)
            assert!(
                (u[o] - z0).abs() < 1e-4 * scale,
                "car {c}: z0 {} vs {z0}",
                u[o]
            );
            assert!(
                (u[o + 1] - th0).abs() * 17.5 < 1e-4 * scale,
                "car {c}: θ0 {} vs {th0}",
                u[o + 1]
            );
            assert!((u[o + 2] - zb1).abs() < 1e-4 * scale);
            assert!((u[o + 4] - zb2).abs() < 1e-4 * scale);
        }
    }
    println!(
        "static: body and bogie displacements vs exact, worst {worst_body:.2e} of the mid-span sag"
    );
    // the largest static deflection (docs/parameters.md quotes the paper's ≈ 2.23 mm)
    let cf = MovingForces::new(&axles, r, 1.0, 1);
    let smax = cf.static_max_exact();
    let (tbi_max, _) = tbi_solver::statics::static_max_midspan(&model);
    println!("static max: exact {smax:.6e} m, tbi (20 modes) {tbi_max:.6e} m");
    // measured 8.8e-7 (20 modes against the exact influence lines)
    assert!(rel(tbi_max, smax) < 1e-5);
    // Hand check: the worst position puts the rear bogie of one car and the front bogie of the
    // next symmetrically about mid-span (axles at ±2 m and ±4.5 m): R·2(13·2024 + 10.5·2259)/(48EI).
    let hand =
        r * 2.0 * (13.0 * (2700.0 - 4.0 * 169.0) + 10.5 * (2700.0 - 4.0 * 110.25)) / (48.0 * ei());
    assert!(rel(smax, hand) < 1e-6, "exact max {smax} vs hand {hand}");
    // the paper's "≈ 2.23 mm"; the exact value is 2.2645 mm (1.5 % higher).
    assert!(rel(smax, 2.23e-3) < 0.02);
}

/// Accelerations of a train standing still in its static equilibrium, with a given kernel.
fn static_residual_accels<K: Kernel>(m: &Model, kernel: &mut K, u: &[f64]) -> Vec<f64> {
    let nd = m.dofs();
    let mut kin = Kinematics::new(m);
    kin.update(m, 0.0, Side::Left);
    let ud = vec![0.0; nd];
    let mut b = vec![0.0; nd];
    let mut a = vec![0.0; nd];
    kernel.set_coefficients(m, 0.0, 0.0).unwrap();
    kernel.rhs(m, &kin, u, &ud, &mut b);
    kernel.solve(m, &kin, &b, &mut a).unwrap();
    a
}

#[test]
fn train_at_rest_in_static_equilibrium_stays_there() {
    let model = model_of(&Case::default());
    let n = model.modes();
    for xf in [10.0, 33.3, 62.0, 100.0] {
        let u = static_solution(&model, xf).unwrap();
        let u = u.as_slice().to_vec();
        let mut m = model.clone();
        m.speed_m_s = 0.0;
        m.x_front0_m = xf;
        let a_s = static_residual_accels(&m, &mut Structured::new(&m), &u);
        let a_m = static_residual_accels(&m, &mut Monolithic::new(&m), &u);
        let worst_s = max_abs(&a_s);
        let worst_m = max_abs(&a_m);
        // mid-span acceleration
        let amid: f64 = (0..n)
            .map(|j| (j as f64 * PI * 0.5 + PI * 0.5).sin() * a_s[j])
            .sum();
        println!("at rest, front axle {xf} m: max |accel| structured {worst_s:.2e}, monolithic {worst_m:.2e} (m/s², rad/s²)");
        // measured ≤ 1.8e-15 (round-off of the static solve)
        assert!(worst_s < 2e-14, "structured: {a_s:?}");
        assert!(worst_m < 2e-14, "monolithic: {a_m:?}");
        assert!(amid.abs() < 2e-14);
        // and the static state is not trivial
        assert!(max_abs(&u[..n]) > 1e-4);
    }
}

#[test]
fn train_crawling_on_rigid_smooth_approach_has_no_accelerations() {
    for v in [1.0, 20.0] {
        let lead = 100.0;
        let case = Case {
            speed_m_s: Some(v),
            track: TrackSpec {
                lead_in_m: Some(lead),
                ..Default::default()
            },
            ..Default::default()
        };
        let mut model = model_of(&case);
        // stop with the first axle 5 m before the bridge
        model.t_end_s = (lead - 5.0) / v;
        model.solver.dt_s = if v < 10.0 { 0.01 } else { 1e-3 };
        let out = simulate_model(&model, true, Method::Structured).unwrap();
        let h = out.history.unwrap();
        let s = out.summary;
        assert!(s.steps > 100);
        let t = col(&h, "t_s");
        assert!(
            (t[0] + lead / v).abs() < 1e-9,
            "t starts at −lead/v: {}",
            t[0]
        );
        assert!(*t.last().unwrap() < 0.0);
        for c in 1..=5 {
            for name in ["z_m", "accel_m_s2", "pitch_rad", "pitch_accel_rad_s2"] {
                let x = col(&h, &format!("car{c}_{name}"));
                assert_eq!(max_abs(&x), 0.0, "car{c}_{name}");
            }
        }
        assert_eq!(max_abs(&col(&h, "midspan_deflection_m")), 0.0);
        // (the on-bridge peaks are zero by construction here: the whole-run ones are the test)
        assert_eq!(s.max_car_body_accel_whole_run_m_s2, 0.0);
        assert_eq!(s.max_car_body_pitch_accel_whole_run_rad_s2, 0.0);
        assert_eq!(s.max_car_body_accel_m_s2, 0.0);
        assert_eq!(s.max_midspan_accel_m_s2, 0.0);
        assert!(rel(s.min_contact_force_n, axle_load()) < 1e-12);
        assert!(rel(s.max_contact_force_n, axle_load()) < 1e-12);
    }
}

// ---------------------------------------------------------------------------------------------
// 7. Structured vs monolithic
// ---------------------------------------------------------------------------------------------

#[test]
fn structured_kernel_matches_monolithic_reference() {
    let case = Case {
        speed_m_s: Some(60.0),
        vehicle: VehicleSpec {
            cars: Some(5),
            ..Default::default()
        },
        track: TrackSpec {
            random: Some(RandomSpec {
                class: Some(5),
                seed: Some(7),
                ..Default::default()
            }),
            defects: Some(DefectSpec::default()),
            ..Default::default()
        },
        ..Default::default()
    };
    let model = model_of(&case);
    let a = simulate_model(&model, true, Method::Structured).unwrap();
    let b = simulate_model(&model, true, Method::Monolithic).unwrap();
    let (ha, hb) = (a.history.unwrap(), b.history.unwrap());
    assert_eq!(ha.columns, hb.columns);
    assert_eq!(ha.rows(), hb.rows());
    assert_eq!(a.summary.steps, b.summary.steps);
    let worst = worst_history_difference(&ha, &hb);
    println!("structured vs monolithic (class 5 + defect, 5 cars, 60 m/s): worst rel. history difference {worst:.2e}");
    // measured: histories within 9.5e-15 of their peaks
    assert!(worst < 1e-13, "worst history difference {worst:.3e}");
    assert!(rel(a.summary.daf, b.summary.daf) < 1e-13);
    assert!(
        rel(
            a.summary.max_car_body_accel_m_s2,
            b.summary.max_car_body_accel_m_s2
        ) < 1e-13
    );
    assert!(
        a.summary.max_car_body_accel_m_s2 > 0.05,
        "the rough track excites the cars"
    );
}

#[test]
fn structured_kernel_matches_monolithic_for_simple_vehicles() {
    // moving masses (wheel inertia only) and a sprung mass with unsprung mass and damping,
    // over a rough track with a defect
    let track = TrackSpec {
        random: Some(RandomSpec {
            class: Some(4),
            seed: Some(3),
            ..Default::default()
        }),
        defects: Some(DefectSpec::default()),
        ..Default::default()
    };
    let vehicles = [
        VehicleSpec {
            model: Some(VehicleModel::MovingMass),
            mass_kg: Some(2000.0),
            axles_m: Some(vec![0.0, 3.0, 11.0]),
            ..Default::default()
        },
        VehicleSpec {
            model: Some(VehicleModel::SprungMass),
            mass_kg: Some(20_000.0),
            stiffness_n_m: Some(1.0e6),
            damping_n_s_m: Some(2.0e4),
            unsprung_mass_kg: Some(1500.0),
            ..Default::default()
        },
    ];
    for vehicle in vehicles {
        let case = Case {
            speed_m_s: Some(45.0),
            vehicle: vehicle.clone(),
            track: track.clone(),
            ..Default::default()
        };
        let model = model_of(&case);
        let a = simulate_model(&model, true, Method::Structured).unwrap();
        let b = simulate_model(&model, true, Method::Monolithic).unwrap();
        let (ha, hb) = (a.history.unwrap(), b.history.unwrap());
        let worst = worst_history_difference(&ha, &hb);
        println!(
            "structured vs monolithic, {:?}: worst rel. history difference {worst:.2e}",
            vehicle.model
        );
        // measured 3.8e-15 (moving mass), 1.5e-14 (sprung mass)
        assert!(worst < 2e-13, "{:?}: {worst}", vehicle.model);
    }
}

#[test]
fn vector_width_does_not_change_a_single_bit() {
    // the production step loop runs with AVX2 where the CPU has it; the baseline build of the
    // same source must give the same numbers exactly (no FMA, no reassociation)
    let case: Case = serde_json::from_value(serde_json::json!({
        "speed_m_s": 70.0,
        "track": {"random": {"class": 4, "seed": 3}, "defects": {}}
    }))
    .unwrap();
    let model = model_of(&case);
    let a = simulate_model(&model, true, Method::Structured).unwrap();
    let b = simulate_model(&model, true, Method::StructuredBaseline).unwrap();
    // bits, not ==: −0.0 and +0.0 differ, NaN equals itself (the summary's JSON is exact)
    assert_eq!(
        serde_json::to_string(&a.summary).unwrap(),
        serde_json::to_string(&b.summary).unwrap()
    );
    let (ha, hb) = (a.history.unwrap(), b.history.unwrap());
    assert_eq!(ha.columns, hb.columns);
    let bits = |h: &History| h.data.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&ha), bits(&hb));
}

#[test]
fn deck_points_by_mirror_pairs_equal_the_direct_sum() {
    // the recorder evaluates the deck points two at a time through φ_j(L − x) = (−1)^(j+1) φ_j(x);
    // feed it arbitrary modal accelerations and compare with Σ_j φ_j(x_p) q̈_j point by point
    for (points, modes) in [(15usize, 20usize), (9, 7), (4, 5), (1, 3)] {
        let case: Case = serde_json::from_value(serde_json::json!({
            "speed_m_s": 75.0, "bridge": {"deck_points": points, "modes": modes}
        }))
        .unwrap();
        let model = model_of(&case);
        let br = &model.bridge;
        let n = model.modes();
        let m = br.deck_modes.min(n);
        let mut rec = tbi_solver::response::Recorder::new(&model, false);
        let u = vec![0.0; model.dofs()];
        let contact = vec![1.0; model.train.wheels.len()];
        let (mut want_all, mut want_band) = (0.0f64, 0.0f64);
        for step in 0..50 {
            let mut a = vec![0.0; model.dofs()];
            for (j, aj) in a[..n].iter_mut().enumerate() {
                *aj = ((step * 7 + j * 13) as f64 * 0.37).sin() / (j + 1) as f64;
            }
            rec.observe(&model, step as f64 * 1e-3, &u, &a, &contact, true)
                .unwrap();
            for &x in &br.spans[0].deck_points_m {
                let mut phi = vec![0.0; n];
                br.shapes(x, &mut phi);
                let all: f64 = phi.iter().zip(&a[..n]).map(|(p, q)| p * q).sum();
                let band: f64 = phi[..m].iter().zip(&a[..m]).map(|(p, q)| p * q).sum();
                want_all = want_all.max(all.abs());
                want_band = want_band.max(band.abs());
            }
        }
        let s = &rec.summary;
        assert!(
            rel(s.max_deck_accel_m_s2, want_all) < 1e-12,
            "{points} points, {modes} modes"
        );
        assert!(
            rel(s.max_deck_accel_en1990_m_s2, want_band) < 1e-12,
            "{points} points"
        );
    }
}

#[test]
fn bridge_given_by_first_frequency() {
    let case = Case {
        bridge: BridgeSpec {
            first_frequency_hz: Some(3.24),
            ..Default::default()
        },
        ..Default::default()
    };
    let model = model_of(&case);
    assert!(rel(model.bridge.first_frequency_hz(), 3.24) < 1e-12);
    // EI = m (2 f₁ L²/π)²; with f₁ = 3.24 Hz this is the default E·I (docs/parameters.md) to 4 digits
    let ei_f = MASS_PER_M * (2.0 * 3.24 * SPAN * SPAN / PI).powi(2);
    assert!(rel(model.bridge.spans[0].ei_n_m2, ei_f) < 1e-12);
    assert!(rel(model.bridge.spans[0].ei_n_m2, ei()) < 1e-4);
    for (j, w) in model.bridge.omega.iter().enumerate() {
        let jj = (j + 1) as f64;
        assert!(rel(*w, jj * jj * 2.0 * PI * 3.24) < 1e-12);
    }
    let s = sim(&case, false).unwrap().summary;
    assert!(rel(s.critical_speeds_m_s[0], 24.0 * 3.24) < 1e-12);
    assert!(rel(s.critical_speeds_m_s[1], 24.0 * 3.24 / 2.0) < 1e-12);
}

#[test]
fn deck_acceleration_bookkeeping() {
    let case = Case {
        track: TrackSpec {
            defects: Some(DefectSpec::default()),
            ..Default::default()
        },
        ..Default::default()
    };
    let model = model_of(&case);
    // EN 1990 A2.4.4.2.1 cutoff max(30 Hz, 1.5 f₁, f₃) = max(30, 4.86, 29.16) = 30 Hz → modes 1–3
    assert!(rel(model.bridge.deck_cutoff_hz, 30.0) < 1e-12);
    assert_eq!(model.bridge.deck_modes, 3);
    let s = sim(&case, true).unwrap().summary;
    // the 15 deck points i·L/16 include mid-span (summed in another order: round-off apart)
    assert!(s.max_deck_accel_m_s2 >= s.max_midspan_accel_m_s2 * (1.0 - 1e-12));
    assert!(s.max_deck_accel_en1990_m_s2 <= s.max_deck_accel_m_s2 * (1.0 + 1e-12));
    assert!(s.max_deck_accel_en1990_m_s2 > 0.0);
    println!(
        "deck accel (case 1, 80 m/s): mid-span {:.3} m/s², deck all modes {:.3}, EN 1990 (≤ 30 Hz) {:.3}",
        s.max_midspan_accel_m_s2, s.max_deck_accel_m_s2, s.max_deck_accel_en1990_m_s2
    );
}

// ---------------------------------------------------------------------------------------------
// 8. Defect timing
// ---------------------------------------------------------------------------------------------

#[test]
fn defect_entry_times_and_contact_force_jumps() {
    let v = 80.0;
    let base = Case {
        speed_m_s: Some(v),
        ..Default::default()
    };
    let defect = Case {
        track: TrackSpec {
            defects: Some(DefectSpec {
                depth_m: Some(0.005),
                length_m: Some(5.0),
                first_m: Some(12.5),
                spacing_m: Some(1000.0),
                count: None,
            }),
            ..Default::default()
        },
        ..base.clone()
    };
    let hs = sim(&base, true).unwrap().history.unwrap();
    let hd = sim(&defect, true).unwrap().history.unwrap();
    let t = col(&hd, "t_s");
    assert_eq!(t, col(&hs, "t_s"));
    let dt = DT0;
    let (zeta, eta, c0) = (0.005, 5.0, 12.5);
    let kk = 2.0 * PI / eta;
    let jump = MW * v * v * 0.5 * zeta * kk * kk;
    // refined: the wheel shares the r″ jump with the bridge's local mass (20 modes)
    let phi2: f64 = (1..=20)
        .map(|j| (j as f64 * PI * c0 / SPAN).sin().powi(2))
        .sum();
    let jump_refined = jump / (1.0 + MW * phi2 / (0.5 * MASS_PER_M * SPAN));
    let r = axle_load();
    for (w, o) in CAR_AXLES.iter().enumerate() {
        let t_in = (c0 + o) / v;
        let t_out = (c0 + eta + o) / v;
        let expect = [0.15625, 0.1875, 0.375, 0.40625][w];
        assert!((t_in - expect).abs() < 1e-12);
        let name = format!("wheel{}_contact_n", w + 1);
        let (nd, ns) = (col(&hd, &name), col(&hs, &name));
        let diff: Vec<f64> = nd.iter().zip(&ns).map(|(a, b)| a - b).collect();
        // before the first wheel reaches the defect, nothing differs
        let before = t.iter().zip(&diff).filter(|(ti, _)| **ti <= 0.15625 + 1e-9);
        let pre = before.map(|(_, d)| d.abs()).fold(0.0, f64::max);
        assert!(
            pre <= 1e-9 * r,
            "{name}: difference {pre} N before 0.15625 s"
        );
        // step-to-step changes of the difference
        let steps: Vec<(usize, f64)> = diff.windows(2).map(|p| p[1] - p[0]).enumerate().collect();
        let i_in = (t_in / dt).round() as usize;
        let i_out = (t_out / dt).round() as usize;
        let (jmax, dmax) = steps
            .iter()
            .max_by(|a, b| a.1.abs().partial_cmp(&b.1.abs()).unwrap())
            .copied()
            .unwrap();
        let exit_step = steps[i_out].1;
        println!(
            "{name}: entry t = {t_in:.5} s (sample {i_in}); largest change of the difference over the run at step {jmax} \
             [{:.5}, {:.5}] s: {dmax:.1} N; r″-jump m_w v² ζ/2 (2π/η)² = {jump:.1} N (ratio {:.4}), \
             with bridge local mass {jump_refined:.1} N (ratio {:.4}); exit step {i_out}: {exit_step:.1} N",
            t[jmax],
            t[jmax + 1],
            dmax.abs() / jump,
            dmax.abs() / jump_refined
        );
        assert!(
            t[jmax] <= t_in + 1e-9 && t_in <= t[jmax + 1] + 1e-9,
            "{name}: largest change at [{}, {}] does not straddle the entry {t_in}",
            t[jmax],
            t[jmax + 1]
        );
        assert!(dmax < 0.0, "entering the dip unloads the wheel");
        // The sampled change lies between the instantaneous jump of a wheel that shares its
        // r″-jump with the bridge's local modal mass (J/(1 + m_w Σφ²/M_m)) and the bare r″-jump J
        // (the high modes excited by the step partly ring out within one step).
        assert!(
            rel(dmax.abs(), jump) < 0.05,
            "{name}: jump {dmax} vs {jump}"
        );
        assert!(
            dmax.abs() >= jump_refined * (1.0 - 1e-3) && dmax.abs() <= jump * (1.0 + 1e-3),
            "{name}: jump {dmax} outside [{jump_refined}, {jump}]"
        );
        // leaving the dip reloads it by about the same amount
        assert!(
            exit_step > 0.0 && rel(exit_step, jump) < 0.05,
            "{name}: exit {exit_step}"
        );
        assert_eq!(
            jmax, i_in,
            "{name}: the sample at the entry records the state just before it"
        );
    }
    // the car-body acceleration equals the smooth one until wheel 1 reaches the defect
    let (ad, asm) = (col(&hd, "car1_accel_m_s2"), col(&hs, "car1_accel_m_s2"));
    let mut after: f64 = 0.0;
    for i in 0..t.len() {
        let d = (ad[i] - asm[i]).abs();
        if t[i] <= 0.15625 + 1e-9 {
            assert!(
                d <= 1e-12,
                "car1 accel differs at t = {} before the defect: {d}",
                t[i]
            );
        } else if t[i] < 0.15625 + 0.02 {
            after = after.max(d);
        }
    }
    let total = ad
        .iter()
        .zip(&asm)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("car1 body acceleration: defect − smooth, max in the 20 ms after entry {after:.3e}, over the run {total:.3e} m/s²");
    assert!(after > 1e-4, "car body must depart after entry: {after}");
    // sign conventions: the leading wheel drops into the dip, so the body first moves down
    // (z > 0) nose-first (θ > 0)
    let (zd, zs) = (col(&hd, "car1_z_m"), col(&hs, "car1_z_m"));
    let (pd, ps) = (col(&hd, "car1_pitch_rad"), col(&hs, "car1_pitch_rad"));
    let i1 = (0.15625 / dt).round() as usize;
    for i in i1 + 5..i1 + 100 {
        assert!(
            zd[i] - zs[i] > 0.0,
            "body moves down into the dip at t = {}",
            t[i]
        );
        assert!(pd[i] - ps[i] > 0.0, "nose down (θ > 0) at t = {}", t[i]);
    }
    println!(
        "car1 25 ms after entry: Δz = {:.3e} m, Δθ = {:.3e} rad",
        zd[i1 + 100] - zs[i1 + 100],
        pd[i1 + 100] - ps[i1 + 100]
    );
    assert!(total > 0.05, "the defect excites the car body: {total}");
}

// ---------------------------------------------------------------------------------------------
// 9. Random profiles
// ---------------------------------------------------------------------------------------------

fn spec(class: u32, seed: u64, conv: AmplitudeConvention) -> RandomSpec {
    RandomSpec {
        spectrum: Some(SpectrumKind::FraFryba),
        class: Some(class),
        seed: Some(seed),
        amplitude: Some(conv),
        ..Default::default()
    }
}

/// Frýba's FRA PSD, restated from Frýba (1996), docs/model.md.
fn fryba_psd(a: f64, n: f64) -> f64 {
    let (n1, n2) = (0.0233, 0.131);
    a * n2 * n2 * (n * n + n1 * n1) / (n.powi(4) * (n * n + n2 * n2))
}

const FRYBA_A: [f64; 6] = [15.53e-8, 8.85e-8, 4.92e-8, 2.75e-8, 1.57e-8, 0.98e-8];

#[test]
fn random_harmonics_are_seeded_and_follow_the_spectrum() {
    let h1 = harmonics_of(&spec(4, 1, AmplitudeConvention::Paper));
    let h1b = harmonics_of(&spec(4, 1, AmplitudeConvention::Paper));
    let h2 = harmonics_of(&spec(4, 2, AmplitudeConvention::Paper));
    assert_eq!(h1, h1b, "same seed, same harmonics");
    assert_eq!(h1.amplitude, h2.amplitude);
    assert_ne!(h1.phase, h2.phase, "different seed, different phases");
    let same = h1
        .phase
        .iter()
        .zip(&h2.phase)
        .filter(|(a, b)| a == b)
        .count();
    assert_eq!(same, 0);
    assert_eq!(h1.amplitude.len(), 180);
    for p in &h1.phase {
        assert!((0.0..2.0 * PI).contains(p));
    }
    // phases look uniform: mean ≈ π, no obvious clustering
    let mean = h1.phase.iter().sum::<f64>() / 180.0;
    assert!((mean - PI).abs() < 0.5, "phase mean {mean}");
    // profiles: same seed identical, different seed different
    let p1 = RandomProfile::new(h1.clone(), 0.0, 20.0, 500.0);
    let p1b = RandomProfile::new(h1b, 0.0, 20.0, 500.0);
    let p2 = RandomProfile::new(h2, 0.0, 20.0, 500.0);
    let mut dmax: f64 = 0.0;
    for i in 0..2000 {
        let x = 0.25 * i as f64 + 0.1;
        assert_eq!(p1.eval(x), p1b.eval(x));
        dmax = dmax.max((p1.eval(x).0 - p2.eval(x).0).abs());
    }
    assert!(
        dmax > 1e-3,
        "different seeds give different profiles: {dmax}"
    );

    // amplitudes from the independently written PSD, midpoint wavenumbers (both conventions)
    let dn = (0.131 - 0.0233) / 180.0;
    let one = harmonics_of(&spec(4, 1, AmplitudeConvention::OneSided));
    for k in 0..180 {
        let nk = 0.0233 + (k as f64 + 0.5) * dn;
        assert!(rel(h1.wavenumber[k], 2.0 * PI * nk) < 1e-12);
        assert!(rel(h1.amplitude[k], (4.0 * fryba_psd(2.75e-8, nk) * dn).sqrt()) < 1e-12);
        assert!(rel(one.amplitude[k], (2.0 * fryba_psd(2.75e-8, nk) * dn).sqrt()) < 1e-12);
        assert_eq!(one.phase[k], h1.phase[k]);
    }
    // the spectrum type agrees with our formula
    let s = spectrum_of(&spec(4, 1, AmplitudeConvention::Paper));
    for n in [0.03, 0.05, 0.1, 0.13] {
        assert!(rel(s.psd(n), fryba_psd(2.75e-8, n)) < 1e-12);
    }
    // US FRA form converted to m²/(cycle/m): S(n) = 2π·1e-4·k A_v Ω_c²/(Ω²(Ω² + Ω_c²)), Ω = 2πn
    let us = spectrum_of(&RandomSpec {
        spectrum: Some(SpectrumKind::FraUs),
        class: Some(4),
        ..Default::default()
    });
    for n in [0.03, 0.05, 0.1] {
        let om = 2.0 * PI * n;
        let oc: f64 = 0.8245;
        let sv = 0.25 * 0.5376 * oc * oc / (om * om * (om * om + oc * oc));
        assert!(rel(us.psd(n), 2.0 * PI * 1e-4 * sv) < 1e-12);
    }
    // one-sided variance = ∫ S dn over the band (midpoint rule vs fine Simpson quadrature)
    let m = 200_000;
    let hq = (0.131 - 0.0233) / m as f64;
    let mut integral = fryba_psd(2.75e-8, 0.0233) + fryba_psd(2.75e-8, 0.131);
    for i in 1..m {
        integral += if i % 2 == 1 { 4.0 } else { 2.0 } * fryba_psd(2.75e-8, 0.0233 + i as f64 * hq);
    }
    integral *= hq / 3.0;
    println!(
        "one-sided variance Σa²/2 = {:.6e} m², ∫S dn = {integral:.6e} m² (rel {:.2e}); σ = {:.3} mm (paper convention {:.3} mm)",
        one.variance(),
        rel(one.variance(), integral),
        one.variance().sqrt() * 1e3,
        h1.variance().sqrt() * 1e3
    );
    // measured 1.6e-4 (midpoint rule over 180 harmonics against Simpson's rule)
    assert!(rel(one.variance(), integral) < 1e-3);
}

#[test]
fn random_profile_sample_variance_matches_theory() {
    let xlen = 50_000.0;
    let dx = 0.5;
    let n = (xlen / dx) as usize;
    for seed in [1u64, 2, 3] {
        let h = harmonics_of(&spec(4, seed, AmplitudeConvention::Paper));
        let (mut s1, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let (r, _, _) = h.eval(i as f64 * dx);
            s1 += r;
            s2 += r * r;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        let th = h.variance();
        let th_sum: f64 = h.amplitude.iter().map(|a| a * a / 2.0).sum();
        println!(
            "seed {seed}: sample variance over {xlen} m = {var:.5e} m², Σa²/2 = {th:.5e} m² (rel {:.2e}), mean {mean:.2e} m",
            rel(var, th)
        );
        assert!(rel(th, th_sum) < 1e-12);
        // measured: variance within 9.7e-4 … 1.6e-3, mean within 1.3e-4 σ (seeds 1–3)
        assert!(rel(var, th) < 0.015, "seed {seed}: {var} vs {th}");
        assert!(mean.abs() < 1e-3 * th.sqrt(), "seed {seed}: mean {mean}");
    }
}

#[test]
fn random_classes_and_conventions_scale_exactly() {
    let h4 = harmonics_of(&spec(4, 11, AmplitudeConvention::Paper));
    let h5 = harmonics_of(&spec(5, 11, AmplitudeConvention::Paper));
    let h6 = harmonics_of(&spec(6, 11, AmplitudeConvention::Paper));
    assert_eq!(h4.phase, h5.phase);
    assert_eq!(h4.phase, h6.phase);
    assert!(rel(h5.variance() / h4.variance(), FRYBA_A[4] / FRYBA_A[3]) < 1e-12);
    assert!(rel(h6.variance() / h4.variance(), FRYBA_A[5] / FRYBA_A[3]) < 1e-12);
    let one = harmonics_of(&spec(4, 11, AmplitudeConvention::OneSided));
    assert!(
        rel(h4.variance(), 2.0 * one.variance()) < 1e-12,
        "paper = 2 × one-sided variance"
    );
    // profiles are proportional (same phases, amplitudes scaled by √(A ratio))
    let (p4, p5, p6) = (
        RandomProfile::new(h4, 0.0, 0.0, 300.0),
        RandomProfile::new(h5, 0.0, 0.0, 300.0),
        RandomProfile::new(h6, 0.0, 0.0, 300.0),
    );
    let (k5, k6) = (
        (FRYBA_A[4] / FRYBA_A[3]).sqrt(),
        (FRYBA_A[5] / FRYBA_A[3]).sqrt(),
    );
    let scale = p4.harmonics.variance().sqrt();
    for i in 1..1000 {
        let x = 0.29 * i as f64;
        let (a, b, c) = (p4.eval(x), p5.eval(x), p6.eval(x));
        assert!((b.0 - k5 * a.0).abs() < 1e-12 * scale);
        assert!((c.0 - k6 * a.0).abs() < 1e-12 * scale);
        assert!((b.2 - k5 * a.2).abs() < 1e-9 * scale);
    }
}

#[test]
fn tabulated_profile_matches_direct_sum_and_fades_in() {
    let h = harmonics_of(&spec(4, 5, AmplitudeConvention::Paper));
    let (x0, fade, xhi) = (-40.0, 20.0, 400.0);
    let p = RandomProfile::new(h, x0, fade, xhi);
    // amplitude scales of r, r′, r″
    let sig: [f64; 3] = {
        let hs = &p.harmonics;
        let mut s = [0.0; 3];
        for k in 0..hs.amplitude.len() {
            let (a, w) = (hs.amplitude[k], hs.wavenumber[k]);
            s[0] += 0.5 * a * a;
            s[1] += 0.5 * (a * w).powi(2);
            s[2] += 0.5 * (a * w * w).powi(2);
        }
        [s[0].sqrt(), s[1].sqrt(), s[2].sqrt()]
    };
    let mut err = [0.0f64; 3];
    let mut state: u64 = 0x2545F4914F6CDD1D;
    for _ in 0..20_000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let x = x0 + (xhi - x0) * (state >> 11) as f64 / (1u64 << 53) as f64;
        let (a, b) = (p.eval(x), p.eval_direct(x));
        err[0] = err[0].max((a.0 - b.0).abs() / sig[0]);
        err[1] = err[1].max((a.1 - b.1).abs() / sig[1]);
        err[2] = err[2].max((a.2 - b.2).abs() / sig[2]);
    }
    println!(
        "tabulated vs direct: max error / rms: r {:.2e}, r′ {:.2e}, r″ {:.2e}",
        err[0], err[1], err[2]
    );
    // measured: 2.0e-12, 2.3e-10, 3.5e-8 of the r.m.s. values
    assert!(err[0] < 2e-11 && err[1] < 2e-9 && err[2] < 3e-7, "{err:?}");
    // zero before the start of the fade-in
    for x in [-1000.0, -41.0, -40.000001, -40.0] {
        assert_eq!(p.eval(x), (0.0, 0.0, 0.0), "x = {x}");
        assert_eq!(p.eval_direct(x), (0.0, 0.0, 0.0), "x = {x}");
    }
    // continuous (r, r′, r″) at both ends of the window
    for xe in [x0, x0 + fade] {
        for e in [1e-4, 1e-6] {
            let (a, b) = (p.eval_direct(xe - e), p.eval_direct(xe + e));
            assert!(
                (a.0 - b.0).abs() < 10.0 * e * sig[1] + 1e-15,
                "r jump at {xe}"
            );
            assert!(
                (a.1 - b.1).abs() < 10.0 * e * sig[2] + 1e-15,
                "r′ jump at {xe}"
            );
            assert!(
                (a.2 - b.2).abs() < 1e4 * e * sig[2],
                "r″ jump at {xe}: {} vs {}",
                a.2,
                b.2
            );
            let (c, d) = (p.eval(xe - e), p.eval(xe + e));
            assert!(
                (c.2 - d.2).abs() < 1e4 * e * sig[2],
                "tabulated r″ jump at {xe}"
            );
        }
    }
    // after the window the profile is the plain harmonic sum
    let x = x0 + fade + 3.3;
    let (a, b) = (p.eval_direct(x), p.harmonics.eval(x));
    assert_eq!(a, b);
}

#[test]
fn rough_track_train_starts_in_equilibrium() {
    // with roughness the front axle starts where the fade-in starts, so the first steps are at rest
    let case = Case {
        speed_m_s: Some(60.0),
        track: TrackSpec {
            random: Some(RandomSpec {
                class: Some(4),
                ..Default::default()
            }),
            ..Default::default()
        },
        ..Default::default()
    };
    let out = sim(&case, true).unwrap();
    let h = out.history.unwrap();
    let t = col(&h, "t_s");
    let a = col(&h, "car1_accel_m_s2");
    assert!(
        (t[0] + 40.0 / 60.0).abs() < 1e-9,
        "lead-in of 40 m: t0 = {}",
        t[0]
    );
    assert_eq!(a[0], 0.0);
    // the start-up is smooth: the first 10 ms are far below the later level
    let early = max_abs(&a[..40]);
    let later = max_abs(&a);
    println!("rough start: max |car1 accel| in the first 10 ms {early:.2e}, over the run {later:.3e} m/s², first step {:.2e}", a[1].abs());
    // measured: 4.1e-5 and 9.3e-10 of the run's peak
    assert!(early < 4e-4 * later, "start-up jolt: {early} vs {later}");
    assert!(a[1].abs() < 1e-8 * later, "first step: {}", a[1]);
}

// ---------------------------------------------------------------------------------------------
// 10. Property tests
// ---------------------------------------------------------------------------------------------

fn bridge40() -> Bridge {
    let case = Case {
        bridge: BridgeSpec {
            modes: Some(40),
            ..Default::default()
        },
        ..Default::default()
    };
    Bridge::new(&params(&case).bridge)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn modal_influence_is_symmetric_and_converges_to_exact(a in 0.0f64..30.0, x in 0.0f64..30.0) {
        let b = bridge40();
        let scale = SPAN.powi(3) / (48.0 * ei());
        let m1 = b.modal_influence(a, x);
        let m2 = b.modal_influence(x, a);
        prop_assert!((m1 - m2).abs() <= 1e-12 * scale, "Maxwell symmetry: {} vs {}", m1, m2);
        let ex = influence_exact(SPAN, ei(), a, x);
        prop_assert!((m1 - ex).abs() <= 2e-5 * scale, "modal {} vs exact {}", m1, ex);
        let exc = exact_influence(SPAN, ei(), a, x);
        prop_assert!((exc - ex).abs() <= 1e-12 * scale, "crate exact {} vs ours {}", exc, ex);
    }

    #[test]
    fn tabulated_profile_agrees_with_direct_sum(seed in 0u64..1000, x in 0.0f64..200.0) {
        let h = harmonics_of(&spec(4, seed, AmplitudeConvention::Paper));
        let sd = h.variance().sqrt();
        let p = RandomProfile::new(h, -1.0, 0.0, 201.0);
        let (a, b) = (p.eval(x), p.eval_direct(x));
        prop_assert!((a.0 - b.0).abs() <= 1e-9 * sd, "r {} vs {}", a.0, b.0);
    }
}

/// The mode shapes the step loop uses (sin jθ by blocks of four modes rotated by 4θ, the
/// wheels' θ by angle subtraction from the front axle's) against direct sines and cosines,
/// for mode counts that fill the blocks partly and wholly, every wheel on the span.
#[test]
fn mode_shapes_by_recurrence_match_direct_sines() {
    for modes in [1, 2, 3, 5, 20, 80] {
        let mut case = Case::default();
        case.bridge.modes = Some(modes);
        case.speed_m_s = Some(20.0);
        let m = model_of(&case);
        let l = m.bridge.length_m;
        let mut kin = Kinematics::new(&m);
        let mut worst: f64 = 0.0;
        let mut seen = 0;
        for step in 0..4000 {
            let t = step as f64 * 1.37e-3 * m.t_end_s;
            kin.update(&m, t, Side::Left);
            // the AVX lanes give the same bits
            if tbi_solver::uses_avx2() {
                let mut k2 = Kinematics::new(&m);
                k2.update_widest(&m, t, Side::Left);
                assert_eq!(k2.on, kin.on);
                for i in 0..kin.on.len() {
                    for (p, q) in [(kin.phi(i), k2.phi(i)), (kin.dphi(i), k2.dphi(i))] {
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(p), bits(q));
                    }
                }
            }
            for (i, &k) in kin.on.iter().enumerate() {
                let x = m.wheel_x(k, t);
                for j in 0..modes {
                    let kj = (j + 1) as f64 * PI / l;
                    let (s, c) = (kj * x).sin_cos();
                    worst = worst.max((kin.phi(i)[j] - s).abs());
                    worst = worst.max((kin.dphi(i)[j] / kj - c).abs());
                }
                seen += 1;
            }
        }
        println!(
            "{modes} modes: max |error| of φ and φ′/(jπ/L) {worst:.2e} over {seen} wheel positions"
        );
        assert!(seen > 1000);
        // a few ulp per rotation, n/4 rotations
        assert!(
            worst < 1e-14 * (1.0 + modes as f64 / 4.0),
            "{modes} modes: {worst:e}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 11. Trains of the library and compositions
// ---------------------------------------------------------------------------------------------

/// HSLM-A1 as an independent public transcription lists it (CALDINTAV,
/// `caldintav/trains/a01.def`, axle positions [m]; every axle 170 kN).
const CALDINTAV_A1: [f64; 50] = [
    0.0, 3.0, 14.0, 17.0, 20.525, 22.525, 35.7625, 37.7625, 53.7625, 55.7625, 71.7625, 73.7625,
    89.7625, 91.7625, 107.7625, 109.7625, 125.7625, 127.7625, 143.7625, 145.7625, 161.7625,
    163.7625, 179.7625, 181.7625, 197.7625, 199.7625, 215.7625, 217.7625, 233.7625, 235.7625,
    251.7625, 253.7625, 269.7625, 271.7625, 287.7625, 289.7625, 305.7625, 307.7625, 323.7625,
    325.7625, 341.7625, 343.7625, 359.7625, 361.7625, 375.0, 377.0, 380.525, 383.525, 394.525,
    397.525,
];

/// HSLM-A1 from the library, run as moving forces by the solver, against the closed-form modal
/// superposition of this file with the axles of the independent transcription above.
#[test]
fn hslm_a1_from_the_library_matches_the_closed_form() {
    for v in [200.0 / 3.6, 300.0 / 3.6] {
        // 8 modes (to 207 Hz) at Δt = 2.5e-5 s: every kept mode resolved in time (ωΔt ≤ 0.033),
        // so that the accelerations too can be compared with the exact modal solution
        let case = Case {
            speed_m_s: Some(v),
            vehicle: VehicleSpec {
                train: Some("HSLM-A1".into()),
                ..Default::default()
            },
            bridge: BridgeSpec {
                modes: Some(8),
                ..Default::default()
            },
            solver: SolverSpec {
                // the Newmark path against the closed form (the exact one: `exact_modal`)
                method: Some(SolverMethod::Newmark),
                dt_s: Some(2.5e-5),
                ..Default::default()
            },
            ..Default::default()
        };
        let out = sim(&case, true).unwrap();
        let h = out.history.unwrap();
        let (t, w) = (col(&h, "t_s"), col(&h, "midspan_deflection_m"));
        let cf = MovingForces::new(&CALDINTAV_A1, 170e3, v, 8);
        let wref: Vec<f64> = t.iter().map(|&ti| cf.midspan(ti)).collect();
        let a = col(&h, "midspan_accel_m_s2");
        let peak = max_abs(&wref);
        let err = w
            .iter()
            .zip(&wref)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / peak;
        // accelerations: central second differences of the closed form at the same instants
        let e = 2e-5;
        let aref: Vec<f64> = t
            .iter()
            .map(|&ti| (cf.midspan(ti + e) - 2.0 * cf.midspan(ti) + cf.midspan(ti - e)) / (e * e))
            .collect();
        let apeak = max_abs(&aref);
        let aerr = a
            .iter()
            .zip(&aref)
            .skip(1)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / apeak;
        println!(
            "HSLM-A1 at {:.0} km/h: deflection history err/peak {err:.2e}, acceleration {aerr:.2e} (peak {apeak:.3} m/s²)",
            v * 3.6
        );
        // measured: deflection 2.7e-7 / 1.0e-7, acceleration 4.2e-5 / 1.2e-4 of their peaks
        // (200 / 300 km/h; at Δt = 1e-4 s both are 16× larger: Newmark's second order)
        assert!(err < 3e-6, "{v}: deflection {err:e}");
        assert!(aerr < 1e-3, "{v}: acceleration {aerr:e}");
        assert_eq!(out.summary.axle_positions_m.len(), 50);
    }
}

/// HSLM-A4 and A10 (CALDINTAV `a04.def`, `a10.def`) and A2 and A8 (SincBridgeDynamics.jl
/// `src/TRAIN_MODELS.jl`): two more independent public transcriptions, axle positions [m].
const CALDINTAV_A4: [f64; 44] = [
    0.0, 3.0, 14.0, 17.0, 20.525, 23.525, 38.2625, 41.2625, 59.2625, 62.2625, 80.2625, 83.2625,
    101.2625, 104.2625, 122.2625, 125.2625, 143.2625, 146.2625, 164.2625, 167.2625, 185.2625,
    188.2625, 206.2625, 209.2625, 227.2625, 230.2625, 248.2625, 251.2625, 269.2625, 272.2625,
    290.2625, 293.2625, 311.2625, 314.2625, 332.2625, 335.2625, 353.2625, 356.2625, 371.0, 374.0,
    377.525, 380.525, 391.525, 394.525,
];
const CALDINTAV_A10: [f64; 36] = [
    0.0, 3.0, 14.0, 17.0, 20.525, 22.525, 44.7625, 46.7625, 71.7625, 73.7625, 98.7625, 100.7625,
    125.7625, 127.7625, 152.7625, 154.7625, 179.7625, 181.7625, 206.7625, 208.7625, 233.7625,
    235.7625, 260.7625, 262.7625, 287.7625, 289.7625, 314.7625, 316.7625, 341.7625, 343.7625,
    366.0, 368.0, 371.525, 374.525, 385.525, 388.525,
];
const SINC_A2: [f64; 48] = [
    0.0, 3.0, 14.0, 17.0, 20.525, 24.025, 36.0125, 39.5125, 55.0125, 58.5125, 74.0125, 77.5125,
    93.0125, 96.5125, 112.0125, 115.5125, 131.0125, 134.5125, 150.0125, 153.5125, 169.0125,
    172.5125, 188.0125, 191.5125, 207.0125, 210.5125, 226.0125, 229.5125, 245.0125, 248.5125,
    264.0125, 267.5125, 283.0125, 286.5125, 302.0125, 305.5125, 321.0125, 324.5125, 340.0125,
    343.5125, 359.0125, 362.5125, 374.5, 378.0, 381.525, 384.525, 395.525, 398.525,
];
const SINC_A8: [f64; 38] = [
    0.0, 3.0, 14.0, 17.0, 20.525, 23.025, 42.5125, 45.0125, 67.5125, 70.0125, 92.5125, 95.0125,
    117.5125, 120.0125, 142.5125, 145.0125, 167.5125, 170.0125, 192.5125, 195.0125, 217.5125,
    220.0125, 242.5125, 245.0125, 267.5125, 270.0125, 292.5125, 295.0125, 317.5125, 320.0125,
    342.5125, 345.0125, 364.5, 367.0, 370.525, 373.525, 384.525, 387.525,
];

/// EN 1991-2 Table E.1 restated: (N, D [m], d [m], P [kN]) of HSLM-A1 … A10.
const HSLM_TABLE: [(usize, f64, f64, f64); 10] = [
    (18, 18.0, 2.0, 170.0),
    (17, 19.0, 3.5, 200.0),
    (16, 20.0, 2.0, 180.0),
    (15, 21.0, 3.0, 190.0),
    (14, 22.0, 2.0, 170.0),
    (13, 23.0, 2.0, 180.0),
    (13, 24.0, 2.0, 190.0),
    (12, 25.0, 2.5, 190.0),
    (11, 26.0, 2.0, 210.0),
    (11, 27.0, 2.0, 210.0),
];

fn library_axles(name: &str) -> (Vec<f64>, Vec<f64>) {
    let case = Case {
        vehicle: VehicleSpec {
            train: Some(name.into()),
            ..Default::default()
        },
        ..Default::default()
    };
    params(&case).vehicle.static_axles()
}

#[test]
fn hslm_a_trains_follow_the_table_the_layout_rule_and_two_transcriptions() {
    for (i, &(n, d, _, p)) in HSLM_TABLE.iter().enumerate() {
        let (x, loads) = library_axles(&format!("HSLM-A{}", i + 1));
        assert_eq!(x.len(), 2 * n + 14, "A{}: 2N + 14 axles", i + 1);
        let length = 37.525 + d * (n + 2) as f64;
        assert!(
            (x.last().unwrap() - length).abs() < 1e-9,
            "A{}: length",
            i + 1
        );
        assert!(loads.iter().all(|l| *l == p * 1e3), "A{}: loads", i + 1);
        assert!(
            x.windows(2).all(|w| w[1] > w[0]),
            "A{}: axles in order",
            i + 1
        );
    }
    for (name, want) in [
        ("HSLM-A1", &CALDINTAV_A1[..]),
        ("HSLM-A4", &CALDINTAV_A4[..]),
        ("HSLM-A10", &CALDINTAV_A10[..]),
        ("HSLM-A2", &SINC_A2[..]),
        ("HSLM-A8", &SINC_A8[..]),
    ] {
        let (x, _) = library_axles(name);
        assert_eq!(x.len(), want.len(), "{name}");
        for (k, (a, b)) in x.iter().zip(want).enumerate() {
            // the transcriptions give 4 decimals
            assert!((a - b).abs() < 1e-9, "{name} axle {k}: {a} vs {b}");
        }
    }
}

/// A `train` of identical car10 units is the `car10` model, bit for bit.
#[test]
fn a_composition_of_identical_car10_units_equals_the_car10_model() {
    let units: Case = serde_json::from_value(serde_json::json!({
        "speed_m_s": 70.0,
        "track": {"random": {"class": 5, "seed": 3}},
        "vehicle": {"model": "train", "units": [
            {"type": "car10", "count": 2, "gap_m": 4.0},
            {"type": "car10", "gap_m": 4.0}
        ]}
    }))
    .unwrap();
    let shorthand: Case = serde_json::from_value(serde_json::json!({
        "speed_m_s": 70.0,
        "track": {"random": {"class": 5, "seed": 3}},
        "vehicle": {"model": "car10", "cars": 3}
    }))
    .unwrap();
    let (a, b) = (sim(&units, true).unwrap(), sim(&shorthand, true).unwrap());
    assert_eq!(
        serde_json::to_string(&a.summary).unwrap(),
        serde_json::to_string(&b.summary).unwrap()
    );
    let bits = |h: &History| h.data.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.history.unwrap()), bits(&b.history.unwrap()));
}

/// A heterogeneous train (a heavy car10 locomotive, two cars, a group of axle loads): the
/// structured solve equals the dense reference, and its static axle loads are those of its
/// units.
#[test]
fn a_heterogeneous_train_structured_equals_dense_and_carries_its_loads() {
    let case: Case = serde_json::from_value(serde_json::json!({
        "speed_m_s": 60.0,
        "track": {"random": {"class": 4, "seed": 2}},
        "bridge": {"modes": 10},
        "vehicle": {"model": "train", "units": [
            {"type": "car10", "body_mass_kg": 60000.0, "gap_m": 3.0},
            {"type": "car10", "count": 2, "gap_m": 4.0},
            {"type": "axles", "axles_m": [0.0, 2.5, 15.0, 17.5], "loads_n": [150e3]}
        ]}
    }))
    .unwrap();
    let m = model_of(&case);
    let a = simulate_model(&m, true, Method::Structured).unwrap();
    let b = simulate_model(&m, true, Method::Monolithic).unwrap();
    let (ha, hb) = (a.history.unwrap(), b.history.unwrap());
    let worst = worst_history_difference(&ha, &hb);
    println!(
        "heterogeneous train: structured vs monolithic worst rel. history difference {worst:.2e}"
    );
    // measured 1.2e-14
    assert!(worst < 1e-12, "{worst:e}");
    // loads: the locomotive's axles carry (b1(b0 m0 + m1) + mw) g with m0 = 60 t
    let s = &a.summary;
    assert_eq!(s.static_axle_loads_n.len(), 16);
    let loco = (0.5 * (0.5 * 60000.0 + M1) + MW) * G;
    assert!(rel(s.static_axle_loads_n[0], loco) < 1e-14);
    assert!(rel(s.static_axle_loads_n[4], axle_load()) < 1e-14);
    assert!(s.static_axle_loads_n[12..].iter().all(|p| *p == 150e3));
    // positions: 20 m per car (axle span) + gaps 3, 4, 4
    assert_eq!(s.axle_positions_m[4], 23.0);
    assert_eq!(s.axle_positions_m[8], 47.0);
    assert_eq!(s.axle_positions_m[12], 71.0);
    assert_eq!(*s.axle_positions_m.last().unwrap(), 88.5);
    // no load period for a train of different units, nor for a group of axle loads
    assert!(s.critical_speeds_m_s.is_empty());
    let axles: Case = serde_json::from_value(serde_json::json!({
        "speed_m_s": 60.0,
        "vehicle": {"model": "train", "units": [
            {"type": "axles", "count": 2, "axles_m": [0.0, 3.0], "loads_n": [100e3]}
        ]}
    }))
    .unwrap();
    assert!(sim(&axles, false)
        .unwrap()
        .summary
        .critical_speeds_m_s
        .is_empty());
}

/// HSLM-B: N forces of 170 kN at the spacing d the user gives; without them, or given without
/// `train: "HSLM-B"`, an error that names the field.
#[test]
fn hslm_b_is_n_forces_at_d() {
    let case: Case = serde_json::from_value(serde_json::json!({
        "vehicle": {"train": "HSLM-B", "hslm_b": {"forces": 12, "spacing_m": 3.25}}
    }))
    .unwrap();
    let (x, p) = params(&case).vehicle.static_axles();
    assert_eq!(x.len(), 12);
    for (k, xk) in x.iter().enumerate() {
        assert_eq!(*xk, k as f64 * 3.25);
    }
    assert!(p.iter().all(|&pk| pk == 170e3));
    for (v, field) in [
        (serde_json::json!({"train": "HSLM-B"}), "vehicle.hslm_b"),
        (
            serde_json::json!({"train": "HSLM-B", "hslm_b": {"forces": 0, "spacing_m": 3.0}}),
            "vehicle.hslm_b.forces",
        ),
        (
            serde_json::json!({"train": "HSLM-B", "hslm_b": {"forces": 10}}),
            "vehicle.hslm_b.spacing_m",
        ),
        (
            serde_json::json!({"hslm_b": {"forces": 10, "spacing_m": 3.0}}),
            "vehicle.hslm_b",
        ),
        (
            serde_json::json!({"train": "HSLM-A1", "hslm_b": {"forces": 10, "spacing_m": 3.0}}),
            "vehicle.hslm_b",
        ),
    ] {
        let c: Case = serde_json::from_value(serde_json::json!({ "vehicle": v })).unwrap();
        let e = c.resolve().unwrap_err();
        assert_eq!(e.field(), field, "{e}");
    }
}

// ---------------------------------------------------------------------------------------------
// Articulated sets: n bodies on n + 1 shared two-axle bogies
// ---------------------------------------------------------------------------------------------

/// An articulated set's parameters, restated here (not read from the crate).
struct Artic {
    n: usize,
    mb: f64,
    ib: f64,
    lp: f64,
    mg: f64,
    ig: f64,
    mw: f64,
    l1: f64,
    k1: f64,
    c1: f64,
    k2: f64,
    c2: f64,
    a: f64,
}

const ARTIC: Artic = Artic {
    n: 3,
    mb: 30_000.0,
    ib: 1.2e6,
    lp: 18.7,
    mg: 2_600.0,
    ig: 2_400.0,
    mw: 1_900.0,
    l1: 3.0,
    k1: 2.0e6,
    c1: 2.5e4,
    k2: 6.0e5,
    c2: 3.0e4,
    a: 0.4,
};

fn artic_json(p: &Artic) -> serde_json::Value {
    serde_json::json!({"type": "articulated", "bodies": p.n, "body_mass_kg": p.mb,
        "body_pitch_inertia_kg_m2": p.ib, "pivot_spacing_m": p.lp, "bogie_mass_kg": p.mg,
        "bogie_pitch_inertia_kg_m2": p.ig, "wheelset_mass_kg": p.mw, "axle_spacing_m": p.l1,
        "primary_stiffness_n_m": p.k1, "primary_damping_n_s_m": p.c1,
        "secondary_stiffness_n_m": p.k2, "secondary_damping_n_s_m": p.c2,
        "body_cg_ratio": p.a})
}

/// The set's mass, damping and stiffness matrices written from its springs independently of
/// the crate: DOFs [bodies (z, θ)…, bogies (z, θ)…]; a point s ahead of a centre of gravity
/// moves z + sθ. K and C from the potential energy V = ½Σ k δ² and the dissipation function by
/// polarisation (K_rs = V(e_r + e_s) − V(e_r) − V(e_s), exact for a quadratic form).
fn artic_matrices(p: &Artic) -> (Vec<f64>, Vec<f64>, Vec<f64>, usize) {
    let d = 4 * p.n + 2;
    let body = |x: &[f64], i: usize, s: f64| x[2 * i] + s * x[2 * i + 1];
    let bogie = |x: &[f64], j: usize, s: f64| x[2 * p.n + 2 * j] + s * x[2 * p.n + 2 * j + 1];
    // every spring as (stiffness, damping, stretch(x)); wheels held at zero
    let energy = |x: &[f64], damping: bool| -> f64 {
        let (k1, k2) = if damping { (p.c1, p.c2) } else { (p.k1, p.k2) };
        let mut e = 0.0;
        for i in 0..p.n {
            let front = body(x, i, p.a * p.lp) - bogie(x, i, 0.0);
            let rear = body(x, i, -(1.0 - p.a) * p.lp) - bogie(x, i + 1, 0.0);
            e += 0.5 * k2 * (front * front + rear * rear);
        }
        for j in 0..=p.n {
            for s in [0.5 * p.l1, -0.5 * p.l1] {
                let st = bogie(x, j, s);
                e += 0.5 * k1 * st * st;
            }
        }
        e
    };
    let unit = |r: usize, s: Option<usize>| {
        let mut x = vec![0.0; d];
        x[r] += 1.0;
        if let Some(s) = s {
            x[s] += 1.0;
        }
        x
    };
    let form = |damping: bool| -> Vec<f64> {
        let mut m = vec![0.0; d * d];
        for r in 0..d {
            for s in 0..d {
                m[r * d + s] = if r == s {
                    2.0 * energy(&unit(r, None), damping)
                } else {
                    energy(&unit(r, Some(s)), damping)
                        - energy(&unit(r, None), damping)
                        - energy(&unit(s, None), damping)
                };
            }
        }
        m
    };
    let mut mass = vec![0.0; d * d];
    for i in 0..p.n {
        mass[2 * i * d + 2 * i] = p.mb;
        mass[(2 * i + 1) * d + 2 * i + 1] = p.ib;
    }
    for j in 0..=p.n {
        let o = 2 * p.n + 2 * j;
        mass[o * d + o] = p.mg;
        mass[(o + 1) * d + o + 1] = p.ig;
    }
    (mass, form(true), form(false), d)
}

/// End bogies of an articulated set carry their share of one body (the lever rule), inner
/// bogies the shares of two; the axles sit at j·l_p + {0, l₁}.
#[test]
fn articulated_set_static_loads_and_layout_by_hand() {
    let p = &ARTIC;
    let case: Case = serde_json::from_value(serde_json::json!({
        "vehicle": {"model": "train", "units": [artic_json(p)]}
    }))
    .unwrap();
    let (x, loads) = params(&case).vehicle.static_axles();
    assert_eq!(x.len(), 2 * (p.n + 1));
    // bogie 0 carries (1 − a) of body 0; bogie 3 a of body 2; bogies 1 and 2 a + (1 − a) = 1
    let shares = [1.0 - p.a, 1.0, 1.0, p.a];
    for j in 0..=p.n {
        let axle = ((shares[j] * p.mb + p.mg) / 2.0 + p.mw) * G;
        for s in 0..2 {
            assert!(rel(loads[2 * j + s], axle) < 1e-14, "bogie {j}");
            let want = j as f64 * p.lp + s as f64 * p.l1;
            assert!((x[2 * j + s] - want).abs() < 1e-12, "axle {}", 2 * j + s);
        }
    }
    let total: f64 = loads.iter().sum();
    let hand = (p.n as f64 * p.mb + (p.n + 1) as f64 * (p.mg + 2.0 * p.mw)) * G;
    assert!(rel(total, hand) < 1e-14);
    // the matrices of the crate equal the ones written here from the springs
    let model = model_of(&case);
    let (mass, damp, stiff, d) = artic_matrices(p);
    let u = &model.train.units[0];
    assert_eq!(u.dofs, d);
    let mut worst: f64 = 0.0;
    for r in 0..d {
        for s in 0..d {
            let i = r * d + s;
            worst = worst
                .max((u.mass[(r, s)] - mass[i]).abs() / p.mb)
                .max((u.damping[(r, s)] - damp[i]).abs() / (p.c2 * p.lp * p.lp))
                .max((u.stiffness[(r, s)] - stiff[i]).abs() / (p.k2 * p.lp * p.lp));
        }
    }
    println!("articulated matrices: crate vs springs written here {worst:.1e}");
    // measured 8.9e-17 (round-off of the polarisation)
    assert!(worst < 1e-15, "{worst:e}");
    // n bodies for the comfort metrics, each on the bridge from its front bogie's first axle
    // to its rear bogie's last
    assert_eq!(model.train.bodies.len(), p.n);
    assert_eq!(model.train.bodies[1].axles_m, (p.lp, 2.0 * p.lp + p.l1));
}

/// A train of a locomotive (car10), an articulated set and a group of axle loads standing
/// still on the bridge in its static equilibrium stays there (both kernels), and its sag
/// equals the sum of the exact influence lines of its static axle loads.
#[test]
fn articulated_and_heterogeneous_trains_at_rest_stay_in_equilibrium() {
    let case: Case = serde_json::from_value(serde_json::json!({
        "bridge": {"span_m": 60.0},
        "vehicle": {"model": "train", "units": [
            {"type": "car10", "body_mass_kg": 60000.0, "gap_m": 3.5},
            artic_json(&ARTIC),
            {"type": "axles", "axles_m": [0.0, 2.5], "loads_n": [150e3, 120e3]}
        ]}
    }))
    .unwrap();
    let model = model_of(&case);
    let n = model.modes();
    let (x, loads) = params(&case).vehicle.static_axles();
    let l = 60.0;
    let mut worst_sag: f64 = 0.0;
    for xf in [20.0, 45.0, 70.0, 110.0] {
        let u = static_solution(&model, xf).unwrap();
        let u = u.as_slice().to_vec();
        let mut m = model.clone();
        m.speed_m_s = 0.0;
        m.x_front0_m = xf;
        let a_s = static_residual_accels(&m, &mut Structured::new(&m), &u);
        let a_m = static_residual_accels(&m, &mut Monolithic::new(&m), &u);
        println!(
            "at rest, front axle {xf} m: max |accel| structured {:.1e}, monolithic {:.1e}",
            max_abs(&a_s),
            max_abs(&a_m)
        );
        // measured ≤ 3.4e-14 (round-off of the static solve of 36 DOFs)
        assert!(
            max_abs(&a_s) < 3e-13,
            "structured at {xf}: {:e}",
            max_abs(&a_s)
        );
        assert!(
            max_abs(&a_m) < 3e-13,
            "monolithic at {xf}: {:e}",
            max_abs(&a_m)
        );
        let w: f64 = (0..n)
            .map(|j| ((j + 1) as f64 * PI * 0.5).sin() * u[j])
            .sum();
        let we: f64 = x
            .iter()
            .zip(&loads)
            .map(|(o, r)| r * influence_exact(l, ei(), 0.5 * l, xf - o))
            .sum();
        worst_sag = worst_sag.max(rel(w, we));
    }
    println!("heterogeneous + articulated train at rest: sag vs influence lines {worst_sag:.2e}");
    // measured 2.2e-6 (20 modes)
    assert!(worst_sag < 2e-5, "{worst_sag:e}");
}

/// An articulated set crossing a rough bridge: the production (structured) solve against the
/// dense reference solve of the equations assembled from the matrices and attachments written
/// in this file.
#[test]
fn articulated_set_crossing_matches_an_independent_dense_assembly() {
    let p = &ARTIC;
    let case: Case = serde_json::from_value(serde_json::json!({
        "speed_m_s": 70.0,
        "bridge": {"modes": 10},
        "track": {"random": {"class": 4, "seed": 5}, "defects": {}},
        "vehicle": {"model": "train", "units": [
            {"type": "car10", "gap_m": 4.0},
            artic_json(p)
        ]}
    }))
    .unwrap();
    let model = model_of(&case);
    let mut reference = model.clone();
    let (mass, damp, stiff, d) = artic_matrices(p);
    {
        let u = &mut reference.train.units[1];
        u.mass = nalgebra::DMatrix::from_row_slice(d, d, &mass);
        u.damping = nalgebra::DMatrix::from_row_slice(d, d, &damp);
        u.stiffness = nalgebra::DMatrix::from_row_slice(d, d, &stiff);
        // wheel 2j + s of the set under bogie j at ±l₁/2 (the leading axle ahead)
        let first = u.wheels.start;
        for j in 0..=p.n {
            for s in 0..2 {
                let w = &mut reference.train.wheels[first + 2 * j + s];
                w.attach.dof = [2 * p.n + 2 * j, 2 * p.n + 2 * j + 1];
                w.attach.coef = [1.0, if s == 0 { 0.5 } else { -0.5 } * p.l1];
            }
        }
    }
    let a = simulate_model(&model, true, Method::Structured).unwrap();
    let b = simulate_model(&reference, true, Method::Monolithic).unwrap();
    let (ha, hb) = (a.history.unwrap(), b.history.unwrap());
    assert_eq!(ha.columns, hb.columns);
    let worst = worst_history_difference(&ha, &hb);
    println!("articulated set: structured vs independent dense assembly {worst:.2e}");
    // measured 4.8e-15 (round-off of two eliminations of the same equations); 5e-14 is 10× it
    assert!(worst < 5e-14, "{worst:e}");
    // four car bodies (the car and the set's three), the set's excited by the rough track
    assert_eq!(a.summary.cars.len(), 1 + p.n);
    assert!(a.summary.cars[2].max_body_accel_m_s2 > 0.01);
    assert!(rel(a.summary.daf, b.summary.daf) < 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Real trains of the library
// ---------------------------------------------------------------------------------------------

/// ICE 2 and Talgo 350 of the Spanish IAPF-07 Annex C as transcribed in the xc FE package
/// (`xcfem/xc`, `python_modules/actions/railway_traffic/IAPF_rail_load_models.py`,
/// `cargasTrenICE2`, `cargasTrenTalgo350`): axle positions [m].
const XC_ICE2: [f64; 56] = [
    0.0, 3.0, 11.46, 14.46, 19.31, 21.81, 38.31, 40.81, 45.71, 48.21, 64.71, 67.21, 72.11, 74.61,
    91.11, 93.61, 98.51, 101.01, 117.51, 120.01, 124.91, 127.41, 143.91, 146.41, 151.31, 153.81,
    170.31, 172.81, 177.71, 180.21, 196.71, 199.21, 204.11, 206.61, 223.11, 225.61, 230.51, 233.01,
    249.51, 252.01, 256.91, 259.41, 275.91, 278.41, 283.31, 285.81, 302.31, 304.81, 309.71, 312.21,
    328.71, 331.21, 336.06, 339.06, 347.52, 350.52,
];
const XC_TALGO350: [f64; 40] = [
    0.0, 2.65, 11.0, 13.65, 19.13, 28.1, 41.24, 54.38, 67.52, 80.66, 93.8, 106.94, 120.08, 133.22,
    146.36, 155.33, 160.8, 163.45, 171.8, 174.45, 181.6, 184.25, 192.6, 195.25, 200.73, 209.7,
    222.84, 235.98, 249.12, 262.26, 275.4, 288.54, 301.68, 314.82, 327.96, 336.93, 342.4, 345.05,
    353.4, 356.05,
];

/// CALDINTAV's `ave.def` (a TGV-family articulated train, the same power car and trailer pitch
/// as the Eurostar): its first power car's axles and the pitch of its shared trailer bogies [m].
const CALDINTAV_TGV_POWER_CAR: [f64; 4] = [0.0, 3.0, 14.0, 17.0];
const CALDINTAV_TGV_TRAILER_PITCH: f64 = 38.98 - 20.28;

#[test]
fn real_trains_equal_their_transcriptions_and_published_dimensions() {
    // ICE 2: the xc list, the loads 195 kN (power cars) and 112 kN (coaches); and, from the
    // published dimensions (coach length 26.40 m; power-car axle load 19.5 t), the repeat
    // length of the coaches and the total
    let (x, p) = library_axles("ICE-2");
    assert_eq!(x.len(), XC_ICE2.len());
    for (k, (a, b)) in x.iter().zip(&XC_ICE2).enumerate() {
        assert!((a - b).abs() < 1e-9, "ICE-2 axle {k}: {a} vs {b}");
        let want = if !(4..52).contains(&k) { 195e3 } else { 112e3 };
        assert_eq!(p[k], want, "ICE-2 load {k}");
    }
    for c in 0..11 {
        assert!((x[4 + 4 * (c + 1)] - x[4 + 4 * c] - 26.40).abs() < 1e-9);
    }
    assert!((p.iter().sum::<f64>() - 6936e3).abs() < 1e-6);
    // Talgo 350: the xc list, 170 kN everywhere, the Talgo module of 13.14 m
    let (x, p) = library_axles("Talgo-350");
    assert_eq!(x.len(), XC_TALGO350.len());
    for (k, (a, b)) in x.iter().zip(&XC_TALGO350).enumerate() {
        assert!((a - b).abs() < 1e-9, "Talgo-350 axle {k}: {a} vs {b}");
    }
    assert!(p.iter().all(|&pk| pk == 170e3));
    assert!((x[7] - x[6] - 13.14).abs() < 1e-9);
    // AVE S103 (Velaro E): 8 cars of 17.375 m between pivots and 24.775 m per car (published
    // ICE 3 dimensions: intermediate car 24 775 mm, pivots 17 375 mm), axle loads from the
    // masses (body, two bogies, four wheelsets over four axles)
    let (x, p) = library_axles("AVE-S103");
    assert_eq!(x.len(), 32);
    for c in 0..8 {
        let front = c as f64 * 24.775;
        for (a, o) in [0.0, 2.5, 17.375, 19.875].iter().enumerate() {
            assert!(
                (x[4 * c + a] - front - o).abs() < 1e-9,
                "AVE car {c} axle {a}"
            );
        }
        let mass = if c == 3 || c == 4 {
            41_200.0 + 2.0 * 3_500.0 + 4.0 * 1_800.0
        } else {
            47_800.0 + 2.0 * 3_500.0 + 4.0 * 1_800.0
        };
        for a in 0..4 {
            assert!(rel(p[4 * c + a], mass * G / 4.0) < 1e-14);
        }
    }
    // Eurostar: power car, 9 articulated trailers on 10 bogies, power car; the power car's
    // axles and the trailer pitch equal CALDINTAV's TGV-family file
    let (x, _) = library_axles("Eurostar");
    assert_eq!(x.len(), 4 + 20 + 4);
    for (a, b) in x[..4].iter().zip(CALDINTAV_TGV_POWER_CAR) {
        assert!((a - b).abs() < 1e-12);
    }
    for j in 0..9 {
        let pitch = x[4 + 2 * (j + 1)] - x[4 + 2 * j];
        assert!(
            (pitch - CALDINTAV_TGV_TRAILER_PITCH).abs() < 1e-9,
            "bogie {j}"
        );
    }
    let model = model_of(&Case {
        vehicle: VehicleSpec {
            train: Some("Eurostar".into()),
            ..Default::default()
        },
        ..Default::default()
    });
    assert_eq!(model.train.bodies.len(), 11);
    assert_eq!(model.train.units[1].dofs, 4 * 9 + 2);
}

/// A real train as moving forces (ICE 2, two load levels) against the closed form, superposed
/// over its two groups of axles.
#[test]
fn ice2_as_moving_forces_matches_the_closed_form() {
    let v = 250.0 / 3.6;
    let case: Case = serde_json::from_value(serde_json::json!({
        "speed_m_s": v,
        "vehicle": {"train": "ICE-2", "model": "moving_force"},
        "bridge": {"modes": 8},
        "solver": {"method": "newmark", "dt_s": 1.25e-5}
    }))
    .unwrap();
    let out = sim(&case, true).unwrap();
    let h = out.history.unwrap();
    let (t, w, a) = (
        col(&h, "t_s"),
        col(&h, "midspan_deflection_m"),
        col(&h, "midspan_accel_m_s2"),
    );
    let power: Vec<f64> = XC_ICE2[..4].iter().chain(&XC_ICE2[52..]).copied().collect();
    let coaches = XC_ICE2[4..52].to_vec();
    let (cf_p, cf_c) = (
        MovingForces::new(&power, 195e3, v, 8),
        MovingForces::new(&coaches, 112e3, v, 8),
    );
    let wref = |ti: f64| cf_p.midspan(ti) + cf_c.midspan(ti);
    let e = 5e-6;
    let aref: Vec<f64> = t
        .iter()
        .map(|&ti| (wref(ti + e) - 2.0 * wref(ti) + wref(ti - e)) / (e * e))
        .collect();
    let wr: Vec<f64> = t.iter().map(|&ti| wref(ti)).collect();
    let err = w
        .iter()
        .zip(&wr)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / max_abs(&wr);
    let aerr = a
        .iter()
        .zip(&aref)
        .skip(1)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / max_abs(&aref);
    println!("ICE-2 at 250 km/h: deflection history err/peak {err:.2e}, acceleration {aerr:.2e}");
    // measured: deflection 1.7e-8, acceleration 3.2e-5 of their peaks at Δt = 1.25e-5 s (the
    // reference's second difference at ε = 5e-6 s; at ε = 2e-5 s it adds 6e-5)
    assert!(err < 1e-7, "deflection {err:e}");
    assert!(aerr < 1e-4, "acceleration {aerr:e}");
}
