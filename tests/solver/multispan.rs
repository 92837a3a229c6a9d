//! Bridges of several spans: a series of simply supported spans and beams continuous over their
//! supports, each against a reference written here: the moving-force closed form of a simply
//! supported span, the roots of the two-span frequency equation, 23PL³/(1536EI), the
//! finite-element model of `fe_beam` (modes, static solves) driving an independent modal
//! integration, the dense assembly, and convergence in Δt and in the number of modes.
//!
//! Tolerances sit within about 10× of the measured error, written beside each.

use std::f64::consts::PI;

use serde_json::{json, Value};
use tbi_solver::bridge::Bridge;
use tbi_solver::fe_beam::{BeamFe, Continuity, Span};
use tbi_solver::{simulate_model, Case, History, Method, Model, Outcome, Params};

fn params(v: Value) -> Params {
    let case: Case = serde_json::from_value(v).expect("a case");
    case.resolve().expect("a valid case")
}

fn run(p: &Params, method: Method) -> Outcome {
    simulate_model(&Model::new(p), true, method).expect("the passage runs")
}

fn col(h: &History, name: &str) -> Vec<f64> {
    h.column(name)
        .unwrap_or_else(|| panic!("history column {name}"))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// max |a − b| over `peak`.
fn worst_over_peak(a: &[f64], b: &[f64], peak: f64) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |e, (x, y)| e.max((x - y).abs()))
        / peak
}

/// q(t) and q̇(t) of q̈ + 2ξωq̇ + ω²q = F sin Ωt from rest (closed form).
fn sdof_sine(w: f64, xi: f64, f: f64, big: f64, t: f64) -> (f64, f64) {
    let d = (w * w - big * big).powi(2) + (2.0 * xi * w * big).powi(2);
    let a = f * (w * w - big * big) / d;
    let b = -f * 2.0 * xi * w * big / d;
    let wd = w * (1.0 - xi * xi).sqrt();
    let c1 = -b;
    let c2 = (xi * w * c1 - a * big) / wd;
    let e = (-xi * w * t).exp();
    let (s, c) = (wd * t).sin_cos();
    let q = e * (c1 * c + c2 * s) + a * (big * t).sin() + b * (big * t).cos();
    let qd = e * (-xi * w * (c1 * c + c2 * s) + wd * (-c1 * s + c2 * c))
        + a * big * (big * t).cos()
        - b * big * (big * t).sin();
    (q, qd)
}

/// Free vibration from (q₀, q̇₀) after time s.
fn sdof_free(w: f64, xi: f64, q0: f64, qd0: f64, s: f64) -> f64 {
    let wd = w * (1.0 - xi * xi).sqrt();
    (-xi * w * s).exp() * (q0 * (wd * s).cos() + (qd0 + xi * w * q0) / wd * (wd * s).sin())
}

/// Modal coordinate of sine mode j of a simply supported span under a force P entering at
/// time 0 at speed v (closed form, then free vibration once it leaves).
#[allow(clippy::too_many_arguments)]
fn span_mode(j: usize, l: f64, ei: f64, m: f64, xi: f64, p: f64, v: f64, t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let k = j as f64 * PI / l;
    let w = k * k * (ei / m).sqrt();
    let f = 2.0 * p / (m * l);
    let tau = l / v;
    if t <= tau {
        sdof_sine(w, xi, f, k * v, t).0
    } else {
        let (q0, qd0) = sdof_sine(w, xi, f, k * v, tau);
        sdof_free(w, xi, q0, qd0, t - tau)
    }
}

#[test]
fn series_of_spans_under_moving_forces_is_each_span_closed_form_shifted() {
    // three different spans (length, section, mass, damping), two forces 12 m apart
    let (lens, e, i, m, xi) = (
        [20.0, 25.0, 30.0],
        [3.0e10, 3.2e10, 2.9e10],
        [2.0, 3.5, 4.2],
        [25_000.0, 30_000.0, 36_000.0],
        [0.01, 0.02, 0.03],
    );
    let (p, v, modes, axles) = (150_000.0, 35.0, 6, [0.0, 12.0]);
    let prm = params(json!({
        "speed_m_s": v,
        "bridge": {"spans_m": lens, "youngs_modulus_pa": e, "second_moment_m4": i,
                   "mass_per_length_kg_m": m, "damping_ratio": xi, "modes": modes},
        "vehicle": {"model": "moving_force", "force_n": p, "axles_m": axles},
        "track": {"lead_in_m": 0.0},
        "solver": {"method": "newmark", "dt_s": 2.5e-5, "tail_s": 0.3},
    }));
    let out = run(&prm, Method::Structured);
    let h = out.history.expect("history");
    let t = col(&h, "t_s");
    let mut start = 0.0;
    for s in 0..3 {
        let (l, ei) = (lens[s], e[s] * i[s]);
        // Σ over both forces and the modes of weight(j) q_j(t), each force from when it
        // reaches the span
        let modal = |tt: f64, weight: &dyn Fn(usize) -> f64| -> f64 {
            axles
                .iter()
                .map(|o| {
                    let t_in = (start + o) / v;
                    (1..=modes)
                        .map(|j| weight(j) * span_mode(j, l, ei, m[s], xi[s], p, v, tt - t_in))
                        .sum::<f64>()
                })
                .sum()
        };
        let w_ref = |tt: f64| modal(tt, &|j| (j as f64 * PI / 2.0).sin());
        let rot_ref = |tt: f64, x: f64| {
            modal(tt, &|j| {
                let k = j as f64 * PI / l;
                k * (k * x).cos()
            })
        };
        let w = col(&h, &format!("span{}_midspan_deflection_m", s + 1));
        let reference: Vec<f64> = t.iter().map(|&tt| w_ref(tt)).collect();
        let peak = max_abs(&reference);
        let err = worst_over_peak(&w, &reference, peak);
        eprintln!("series span {}: history {err:.2e}", s + 1);
        // measured 3.5e-7, 9.2e-8, 5.9e-8 (Δt = 2.5e-5 s: the Newmark error of the history);
        // 1e-6 is 3× the worst
        assert!(
            err < 1e-6,
            "span {}: history error {err:.2e} of the peak",
            s + 1
        );
        let sp = &out.summary.spans[s];
        assert!((sp.start_m - start).abs() < 1e-12 && sp.length_m == l);
        assert!(
            (sp.max_midspan_deflection_m - peak).abs() < 1e-6 * peak,
            "span {} peak",
            s + 1
        );
        // the support rotations: the same closed form, θ = Σ (jπ/L) cos(jπx/L) q_j
        for (got, x) in [
            (sp.max_left_end_rotation_rad, 0.0),
            (sp.max_right_end_rotation_rad, l),
        ] {
            let r = t.iter().fold(0.0f64, |a, &tt| a.max(rot_ref(tt, x).abs()));
            eprintln!(
                "series span {}: rotation {:.2e}",
                s + 1,
                (got - r).abs() / r
            );
            // measured 8.4e-9 … 3.0e-7 (the peak between history rows counts too)
            assert!(
                (got - r).abs() < 3e-6 * r,
                "span {} rotation {got} vs {r}",
                s + 1
            );
        }
        start += l;
    }
}

/// The roots x = λL of tan x = tanh x (symmetric modes of two equal continuous spans), by
/// bisection of sin x − cos x tanh x on (kπ, kπ + π/2).
fn tan_tanh_roots(count: usize) -> Vec<f64> {
    (1..=count)
        .map(|k| {
            let g = |x: f64| x.sin() - x.cos() * x.tanh();
            let (mut a, mut b) = (k as f64 * PI + 1e-9, k as f64 * PI + 0.5 * PI - 1e-9);
            for _ in 0..200 {
                let c = 0.5 * (a + b);
                if g(a) * g(c) <= 0.0 {
                    b = c;
                } else {
                    a = c;
                }
            }
            0.5 * (a + b)
        })
        .collect()
}

#[test]
fn two_equal_continuous_spans_have_the_analytic_frequencies_and_23pl3_over_1536ei() {
    let (l, ei, m): (f64, f64, f64) = (30.0, 29.43e9 * 4.2155, 36_000.0);
    let n = 12;
    let prm = params(json!({
        "bridge": {"spans_m": [l, l], "continuity": "continuous", "youngs_modulus_pa": 29.43e9,
                   "second_moment_m4": 4.2155, "mass_per_length_kg_m": m, "modes": n}
    }));
    let br = Bridge::new(&prm.bridge);
    let c = (ei / m).sqrt();
    let mut reference: Vec<f64> = (1..=n)
        .map(|j| (j as f64 * PI / l).powi(2) * c)
        .chain(tan_tanh_roots(n).iter().map(|x| (x / l).powi(2) * c))
        .collect();
    reference.sort_by(f64::total_cmp);
    let worst = br
        .omega
        .iter()
        .zip(&reference)
        .fold(0.0f64, |e, (a, b)| e.max((a - b).abs() / b));
    eprintln!("two spans: frequencies {worst:.2e}");
    // measured 3.4e-15 (round-off); 3e-14 is 10× it
    assert!(worst < 3e-14, "frequencies off by {worst:.2e}");

    // a central point load on span 1: the modal static deflection with n modes converges to
    // 23PL³/(1536EI), the error falling about as n⁻³ (the modal loads decay as j⁻⁴)
    let exact = 23.0 * l.powi(3) / (1536.0 * ei);
    let err = |modes: usize| {
        let p = params(json!({
            "bridge": {"spans_m": [l, l], "continuity": "continuous",
                       "youngs_modulus_pa": 29.43e9, "second_moment_m4": 4.2155,
                       "mass_per_length_kg_m": m, "modes": modes}
        }));
        let b = Bridge::new(&p.bridge);
        (b.modal_influence(0.5 * l, 0.5 * l) - exact).abs() / exact
    };
    let (e20, e40, e80) = (err(20), err(40), err(80));
    eprintln!("23PL³/1536EI: {e20:.2e} {e40:.2e} {e80:.2e}");
    // measured 2.1e-4, 2.8e-5, 3.5e-6: rates 2.95 and 2.97
    assert!(e80 < 1e-5, "80 modes: {e80:.2e}");
    let (r1, r2) = ((e20 / e40).log2(), (e40 / e80).log2());
    assert!(r1 > 2.7 && r2 > 2.7, "rates {r1:.2} {r2:.2}");
}

#[test]
fn three_unequal_continuous_spans_analytic_modes_and_statics_equal_fe() {
    let spans = [
        Span {
            length_m: 24.0,
            flexural_rigidity_n_m2: 6.0e10,
            mass_per_length_kg_m: 20_000.0,
        },
        Span {
            length_m: 36.0,
            flexural_rigidity_n_m2: 1.5e11,
            mass_per_length_kg_m: 28_000.0,
        },
        Span {
            length_m: 30.0,
            flexural_rigidity_n_m2: 9.0e10,
            mass_per_length_kg_m: 24_000.0,
        },
    ];
    let n = 8;
    let spec = |modes: usize| {
        json!({
            "bridge": {"spans_m": [24.0, 36.0, 30.0], "continuity": "continuous",
                       "youngs_modulus_pa": [6.0e10, 1.5e11, 9.0e10], "second_moment_m4": 1.0,
                       "mass_per_length_kg_m": [20000.0, 28000.0, 24000.0], "modes": modes}
        })
    };
    let br = Bridge::new(&params(spec(n)).bridge);
    let fe = BeamFe::new(&spans, Continuity::Continuous, 80);
    let (w_fe, vecs) = fe.modes();
    let xs: Vec<f64> = (0..=900).map(|i| 90.0 * i as f64 / 900.0).collect();
    let (mut worst_f, mut worst_shape, mut worst_m) = (0.0f64, 0.0f64, 0.0f64);
    let mut phi = vec![0.0; n];
    let ours: Vec<Vec<f64>> = xs
        .iter()
        .map(|&x| {
            br.shapes(x, &mut phi);
            phi.clone()
        })
        .collect();
    for j in 0..n {
        worst_f = worst_f.max((br.omega[j] - w_fe[j]).abs() / w_fe[j]);
        // the FE shape scaled to ours by least squares (ours: largest |φ| = 1)
        let raw: Vec<f64> = xs.iter().map(|&x| fe.deflection_at(&vecs[j], x)).collect();
        let s = raw.iter().zip(&ours).map(|(r, o)| r * o[j]).sum::<f64>()
            / ours.iter().map(|o| o[j] * o[j]).sum::<f64>();
        for (r, o) in raw.iter().zip(&ours) {
            worst_shape = worst_shape.max((o[j] - r / s).abs());
        }
        // modal mass ∫ m φ² dx: the FE vector is mass-normalised (φᵀMφ = 1), so scaled by
        // 1/s its modal mass is 1/s²
        worst_m = worst_m.max((br.modal_mass_kg[j] * s * s - 1.0).abs());
    }
    eprintln!("frequencies {worst_f:.2e}, shapes {worst_shape:.2e}, modal masses {worst_m:.2e}");
    // measured 1.8e-7, 3.3e-7 of the peak (80 elements per span: the FE error) and 1.8e-8;
    // each bound within 10× of its measured value
    assert!(worst_f < 1e-6, "frequencies {worst_f:.2e}");
    assert!(worst_shape < 3e-6, "shapes {worst_shape:.2e}");
    assert!(worst_m < 2e-7, "modal masses {worst_m:.2e}");

    // static deflections under point loads: the modal influence with many modes against the
    // FE static solve
    let br = Bridge::new(&params(spec(120)).bridge);
    let mut worst = 0.0f64;
    for (load, at) in [(12.0, 12.0), (42.0, 42.0), (42.0, 75.0), (80.0, 30.0)] {
        let u = fe.static_point_load(load, 1.0);
        let w_fe = fe.deflection_at(&u, at);
        let w_modal = br.modal_influence(at, load);
        let w_max = (0..=90)
            .map(|i| fe.deflection_at(&u, i as f64).abs())
            .fold(0.0, f64::max);
        worst = worst.max((w_modal - w_fe).abs() / w_max);
    }
    eprintln!("three spans: statics {worst:.2e}");
    // measured 6.3e-6 of the largest deflection (120 modes: the modal truncation)
    assert!(worst < 2e-5, "static deflections {worst:.2e}");
}

/// Mid-span deflection of span 1 of a two-span continuous beam under a moving force, by an
/// independent modal solution: the FE modes (80 elements per span, mass-normalised) and RK4 on
/// q̈_j + 2ξω_j q̇_j + ω_j² q_j = P φ_j(vt), at the times `t`.
fn fe_modal_moving_force(
    spans: &[Span],
    modes: usize,
    xi: f64,
    p: f64,
    v: f64,
    at_m: f64,
    t: &[f64],
) -> Vec<f64> {
    let fe = BeamFe::new(spans, Continuity::Continuous, 80);
    let (w, vecs) = fe.modes();
    let total: f64 = spans.iter().map(|s| s.length_m).sum();
    let phi_at: Vec<f64> = (0..modes)
        .map(|j| fe.deflection_at(&vecs[j], at_m))
        .collect();
    let force = |j: usize, tt: f64| {
        let x = v * tt;
        if (0.0..=total).contains(&x) {
            p * fe.deflection_at(&vecs[j], x)
        } else {
            0.0
        }
    };
    let (mut q, mut qd) = (vec![0.0; modes], vec![0.0; modes]);
    let mut out = Vec::with_capacity(t.len());
    let mut now = 0.0;
    let h_max = 2.5e-5;
    for &target in t {
        while now < target - 1e-12 {
            let h = (target - now).min(h_max);
            for j in 0..modes {
                let acc = |tt: f64, y: f64, yd: f64| {
                    force(j, tt) - 2.0 * xi * w[j] * yd - w[j] * w[j] * y
                };
                let (y, yd) = (q[j], qd[j]);
                let k1 = (yd, acc(now, y, yd));
                let k2 = (
                    yd + 0.5 * h * k1.1,
                    acc(now + 0.5 * h, y + 0.5 * h * k1.0, yd + 0.5 * h * k1.1),
                );
                let k3 = (
                    yd + 0.5 * h * k2.1,
                    acc(now + 0.5 * h, y + 0.5 * h * k2.0, yd + 0.5 * h * k2.1),
                );
                let k4 = (yd + h * k3.1, acc(now + h, y + h * k3.0, yd + h * k3.1));
                q[j] = y + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                qd[j] = yd + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            }
            now += h;
        }
        out.push((0..modes).map(|j| phi_at[j] * q[j]).sum());
    }
    out
}

#[test]
fn moving_force_on_two_continuous_spans_matches_an_independent_fe_modal_solution() {
    let (l, e, i, m, xi, p, v, n): (f64, f64, f64, f64, f64, f64, f64, usize) =
        (25.0, 3.0e10, 2.5, 25_000.0, 0.02, 150_000.0, 45.0, 6);
    let prm = params(json!({
        "speed_m_s": v,
        "bridge": {"spans_m": [l, l], "continuity": "continuous", "youngs_modulus_pa": e,
                   "second_moment_m4": i, "mass_per_length_kg_m": m, "damping_ratio": xi,
                   "modes": n},
        "vehicle": {"model": "moving_force", "force_n": p, "axles_m": [0.0]},
        "track": {"lead_in_m": 0.0},
        "solver": {"method": "newmark", "dt_s": 5e-5, "tail_s": 0.2},
    }));
    let out = run(&prm, Method::Structured);
    let h = out.history.expect("history");
    let t: Vec<f64> = col(&h, "t_s").into_iter().step_by(20).collect();
    let spans = [Span {
        length_m: l,
        flexural_rigidity_n_m2: e * i,
        mass_per_length_kg_m: m,
    }; 2];
    for (s, at) in [(1, 0.5 * l), (2, 1.5 * l)] {
        let w: Vec<f64> = col(&h, &format!("span{s}_midspan_deflection_m"))
            .into_iter()
            .step_by(20)
            .collect();
        let reference = fe_modal_moving_force(&spans, n, xi, p, v, at, &t);
        let peak = max_abs(&reference);
        let err = worst_over_peak(&w, &reference, peak);
        eprintln!("FE modal moving force span {s}: {err:.2e}");
        // measured 7.7e-7 (span 1), 7.6e-7 (span 2)
        assert!(err < 5e-6, "span {s}: {err:.2e} of the peak");
    }
}

fn continuous_train_case(dt: f64, modes: usize, spans: &[f64], continuity: &str) -> Params {
    params(json!({
        "speed_m_s": 70.0,
        "bridge": {"spans_m": spans, "continuity": continuity, "modes": modes},
        "vehicle": {"cars": 2},
        "track": {"random": {"spectrum": "fra_us", "class": 4, "seed": 7, "harmonics": 400},
                  "defects": {"depth_m": 0.002, "length_m": 0.6, "first_m": 27.0, "count": 2,
                              "spacing_m": 25.0}},
        "solver": {"dt_s": dt},
    }))
}

/// Worst difference of two histories' columns over their peaks.
fn history_difference(a: &History, b: &History, names: &[&str]) -> f64 {
    names
        .iter()
        .map(|c| {
            let (x, y) = (col(a, c), col(b, c));
            worst_over_peak(&x, &y, max_abs(&y).max(1e-300))
        })
        .fold(0.0, f64::max)
}

#[test]
fn structured_solve_equals_the_dense_assembly_on_series_and_continuous_bridges() {
    let names = [
        "span1_midspan_deflection_m",
        "span2_midspan_deflection_m",
        "car1_accel_m_s2",
        "car2_pitch_accel_rad_s2",
        "wheel1_contact_n",
    ];
    for continuity in ["continuous", "simply_supported"] {
        let p = continuous_train_case(1e-3, 8, &[24.0, 30.0, 20.0], continuity);
        let (a, b) = (run(&p, Method::Structured), run(&p, Method::Monolithic));
        let d = history_difference(
            a.history.as_ref().unwrap(),
            b.history.as_ref().unwrap(),
            &names,
        );
        eprintln!("{continuity}: structured vs dense {d:.2e}");
        // measured 1.3e-15 (continuous), 1.1e-15 (series)
        assert!(d < 1e-14, "{continuity}: structured vs dense {d:.2e}");
        assert_eq!(a.summary.spans.len(), 3);
    }
}

#[test]
fn continuous_beam_with_the_train_converges_in_time_step_and_modes() {
    let spans = [30.0, 30.0];
    let daf = |dt: f64, modes: usize| {
        let p = continuous_train_case(dt, modes, &spans, "continuous");
        run(&p, Method::Structured).summary
    };
    // Δt: Newmark average acceleration is second order
    let (s1, s2, s3) = (daf(1e-3, 10), daf(5e-4, 10), daf(2.5e-4, 10));
    let d1 = (s1.max_midspan_deflection_m - s2.max_midspan_deflection_m).abs();
    let d2 = (s2.max_midspan_deflection_m - s3.max_midspan_deflection_m).abs();
    let a1 = (s1.max_car_body_accel_m_s2 - s2.max_car_body_accel_m_s2).abs();
    let a2 = (s2.max_car_body_accel_m_s2 - s3.max_car_body_accel_m_s2).abs();
    eprintln!(
        "Δt ratios {} {}, change {:e}",
        d1 / d2,
        a1 / a2,
        d2 / s3.max_midspan_deflection_m
    );
    // measured ratios 11.1 (deflection: the peak's sampling adds to the Newmark error) and 5.1
    // (body acceleration); the last change 3.6e-5 of the deflection
    assert!(
        d1 / d2 > 3.0 && a1 / a2 > 3.0,
        "Δt ratios {} {}",
        d1 / d2,
        a1 / a2
    );
    assert!(d2 < 1e-4 * s3.max_midspan_deflection_m, "Δt change {d2:e}");
    // modes: the deflection settles as modes are added (their static share falls as j⁻⁴)
    let w: Vec<f64> = [4, 8, 16]
        .iter()
        .map(|&n| daf(5e-4, n).max_midspan_deflection_m)
        .collect();
    let (c1, c2) = ((w[0] - w[1]).abs(), (w[1] - w[2]).abs());
    eprintln!("modes: {:e} {:e}", c1 / w[2], c2 / w[2]);
    // measured 5.0e-3 and 2.0e-4 of the deflection
    assert!(c2 < 0.3 * c1 && c2 < 5e-4 * w[2], "modes: {c1:e} {c2:e}");
}

#[test]
fn at_rest_every_span_has_daf_one_and_the_largest_static_deflection_names_its_span() {
    // unequal spans: the long middle one sags most under the train at rest
    let p = params(json!({
        "speed_m_s": 0.0,
        "bridge": {"spans_m": [20.0, 40.0, 25.0], "continuity": "continuous", "modes": 12},
        "vehicle": {"cars": 2}
    }));
    let s = run(&p, Method::Structured).summary;
    assert_eq!(s.spans.len(), 3);
    for sp in &s.spans {
        assert_eq!(sp.daf, 1.0);
        assert_eq!(sp.max_midspan_deflection_m, sp.static_midspan_deflection_m);
    }
    assert_eq!(s.daf, 1.0);
    assert_eq!(s.span_of_max_midspan_deflection, 2);
    assert_eq!(
        s.max_midspan_deflection_m,
        s.spans[1].static_midspan_deflection_m
    );
    assert_eq!(
        s.static_midspan_deflection_m,
        s.spans[1].static_midspan_deflection_m
    );
}

#[test]
fn a_wheel_on_an_inner_support_takes_the_span_on_the_side_of_the_event() {
    use tbi_solver::kinematics::Kinematics;
    use tbi_solver::track::Side;
    // one force over two 30 m spans of a series, 3 modes each, a few ulps either side of x = 30
    let p = params(json!({
        "speed_m_s": 20.0,
        "bridge": {"spans_m": [30.0, 30.0], "modes": 3},
        "vehicle": {"model": "moving_force", "force_n": 1e5, "axles_m": [0.0]},
        "track": {"lead_in_m": 0.0}
    }));
    let model = Model::new(&p);
    let mut kin = Kinematics::new(&model);
    let k = PI / 30.0;
    for x in [30.0 - 4e-14, 30.0, 30.0 + 4e-14] {
        for (side, left) in [(Side::Left, true), (Side::Right, false)] {
            kin.update(&model, x / 20.0, side);
            assert_eq!(kin.on, vec![0]);
            let d = kin.dphi(0);
            // span 1 at its right end: φ′_j = (−1)^j jπ/L; span 2 at its left end: jπ/L
            let (want, zero) = if left {
                ([-k, 2.0 * k, -3.0 * k], &d[3..])
            } else {
                ([k, 2.0 * k, 3.0 * k], &d[..3])
            };
            let got = if left { &d[..3] } else { &d[3..] };
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-12 * k, "x = {x}, {side:?}: {d:?}");
            }
            assert!(zero.iter().all(|z| *z == 0.0), "x = {x}, {side:?}: {d:?}");
        }
    }
}
