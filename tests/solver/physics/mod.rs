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

mod convergence;
mod defects;
mod moving_forces;
mod properties;
mod random_profiles;
mod sprung_mass;
mod statics;
mod structured;
mod trains;
