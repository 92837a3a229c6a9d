//! The exact modal solver of moving forces against references written here: the closed-form
//! modal response of a simply supported span to moving constant forces (Duhamel's integral in
//! closed form, superposed axle by axle), the Newmark path as Δt → 0 on one span, a series of
//! spans and a continuous deck, and the static correction against many modes.
//!
//! `cargo test --release -p tbi-solver --test solver exact_modal -- --nocapture` prints the
//! measured numbers.

use serde_json::{json, Value};
use tbi_solver::{simulate_with, Case, Options, Outcome, Params};

fn params(v: Value) -> Params {
    let case: Case = serde_json::from_value(v).expect("a valid case");
    case.resolve().expect("valid parameters")
}

fn run(v: Value, history: bool) -> Outcome {
    simulate_with(
        &params(v),
        &Options {
            history,
            ..Default::default()
        },
    )
    .expect("the passage runs")
}

/// The closed-form mid-span deflection and acceleration of a simply supported span
/// (φ_j = sin jπx/L, M_j = mL/2, ω_j = (jπ/L)²√(EI/m), ζ) under constant forces P_k at
/// offsets d_k behind the first axle moving at v, the first axle on the left support at t = 0.
struct ClosedForm {
    span_m: f64,
    mass_per_m: f64,
    omega: Vec<f64>,
    zeta: f64,
    speed_m_s: f64,
    axles: Vec<(f64, f64)>,
}

impl ClosedForm {
    /// (q_j, q̇_j, q̈_j) of mode j (1-based) at t for one unit force entering at t = 0:
    /// q̈ + 2ζω q̇ + ω² q = sin(Ω t)/M on [0, T], T = L/v, zero before; free motion after T.
    fn unit_mode(&self, j: usize, t: f64) -> (f64, f64, f64) {
        if t <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let m = 0.5 * self.mass_per_m * self.span_m;
        let w = self.omega[j - 1];
        let z = self.zeta;
        let wd = w * (1.0 - z * z).sqrt();
        let big = j as f64 * std::f64::consts::PI * self.speed_m_s / self.span_m;
        let den = (w * w - big * big).powi(2) + (2.0 * z * w * big).powi(2);
        // the steady harmonic part a sin Ωt + b cos Ωt
        let a = (w * w - big * big) / (m * den);
        let b = -2.0 * z * w * big / (m * den);
        // free part e^{−ζωt}(c cos ω_d t + s sin ω_d t) from q(0) = q̇(0) = 0
        let c = -b;
        let s = -(a * big - z * w * c) / wd;
        let forced = |t: f64| {
            let (sn, cs) = (big * t).sin_cos();
            let e = (-z * w * t).exp();
            let (sd, cd) = (wd * t).sin_cos();
            let q = a * sn + b * cs + e * (c * cd + s * sd);
            let qd = big * (a * cs - b * sn)
                + e * (-z * w * (c * cd + s * sd) + wd * (-c * sd + s * cd));
            (q, qd)
        };
        let t_exit = self.span_m / self.speed_m_s;
        let (q, qd) = if t <= t_exit {
            forced(t)
        } else {
            // free motion from the state at exit
            let (q0, v0) = forced(t_exit);
            let tau = t - t_exit;
            let e = (-z * w * tau).exp();
            let (sd, cd) = (wd * tau).sin_cos();
            let q = e * (q0 * cd + (v0 + z * w * q0) / wd * sd);
            let qd = e * (v0 * cd - (w * q0 + z * v0) * w / wd * sd);
            (q, qd)
        };
        let force = if t <= t_exit {
            (big * t).sin() / m
        } else {
            0.0
        };
        (q, qd, force - 2.0 * z * w * qd - w * w * q)
    }

    /// (deflection, acceleration) at mid-span at t.
    fn midspan(&self, t: f64) -> (f64, f64) {
        let (mut w, mut a) = (0.0, 0.0);
        for j in 1..=self.omega.len() {
            let phi = (j as f64 * std::f64::consts::FRAC_PI_2).sin();
            for &(d, p) in &self.axles {
                let (q, _, qdd) = self.unit_mode(j, t - d / self.speed_m_s);
                w += p * phi * q;
                a += p * phi * qdd;
            }
        }
        (w, a)
    }
}

const SPAN: f64 = 20.0;
const F1_HZ: f64 = 5.0;
const MASS: f64 = 15_000.0;
const ZETA: f64 = 0.01;

fn span_case(speed: f64, train: &str, modes: usize, solver: Value) -> Value {
    json!({
        "speed_m_s": speed,
        "bridge": {"span_m": SPAN, "first_frequency_hz": F1_HZ, "mass_per_length_kg_m": MASS,
                   "damping_ratio": ZETA, "modes": modes},
        "vehicle": {"train": train},
        "solver": solver,
    })
}

/// Column `name` of a history.
fn column(o: &Outcome, name: &str) -> Vec<f64> {
    let h = o.history.as_ref().expect("history recorded");
    let c = h.columns.iter().position(|c| c == name).expect("column");
    h.data.chunks(h.columns.len()).map(|r| r[c]).collect()
}

#[test]
fn hslm_a1_on_a_span_matches_the_closed_form_at_resonance_cancellation_and_between() {
    // HSLM-A1: d = 18 m; on 20 m at f₁ = 5 Hz resonance at v = d f₁ = 90 m/s (and 45 m/s for
    // k = 2), the first mode cancelled at v = 2 f₁ L/3 = 66.7 m/s; 73 m/s in between
    for speed in [45.0, 66.666_666_666_666_67, 73.0, 90.0] {
        let out = run(
            span_case(
                speed,
                "HSLM-A1",
                3,
                json!({"method": "exact_modal", "static_correction": false, "dt_s": 1e-3}),
            ),
            true,
        );
        let s = &out.summary;
        let ei = (F1_HZ * 2.0 * SPAN * SPAN / std::f64::consts::PI).powi(2) * MASS;
        let cf = ClosedForm {
            span_m: SPAN,
            mass_per_m: MASS,
            omega: (1..=3)
                .map(|j| (j as f64 * std::f64::consts::PI / SPAN).powi(2) * (ei / MASS).sqrt())
                .collect(),
            zeta: ZETA,
            speed_m_s: speed,
            axles: s
                .axle_positions_m
                .iter()
                .copied()
                .zip(s.static_axle_loads_n.iter().copied())
                .collect(),
        };
        let (t, w, a) = (
            column(&out, "t_s"),
            column(&out, "midspan_deflection_m"),
            column(&out, "midspan_accel_m_s2"),
        );
        let (mut ew, mut ea, mut wmax, mut amax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for i in 0..t.len() {
            let (wc, ac) = cf.midspan(t[i]);
            ew = ew.max((w[i] - wc).abs());
            ea = ea.max((a[i] - ac).abs());
            wmax = wmax.max(wc.abs());
            amax = amax.max(ac.abs());
        }
        // the peaks where the solver found them, against the closed form there
        let (wc, _) = cf.midspan(s.time_of_max_deflection_s);
        let (_, ac) = cf.midspan(s.time_of_max_midspan_accel_s);
        let pw = (s.max_midspan_deflection_m - wc).abs() / wc.abs();
        let pa = (s.max_midspan_accel_m_s2 - ac.abs()).abs() / ac.abs();
        println!(
            "v = {speed:.2} m/s: {} rows, history error {:.2e} (w), {:.2e} (a) of the peak; \
             peaks {pw:.2e}, {pa:.2e}",
            t.len(),
            ew / wmax,
            ea / amax
        );
        // measured: histories ≤ 6e-13 of the peak, peaks ≤ 4e-13 (round-off of the sums over
        // about 50 axles and of the modal steps); exact to round-off whatever Δt (here 1 ms)
        assert!(
            ew / wmax < 1e-10 && ea / amax < 1e-10,
            "history off at v = {speed}"
        );
        assert!(pw < 1e-9 && pa < 1e-9, "peaks off at v = {speed}");
    }
}

/// Relative difference.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn newmark_converges_to_the_exact_solver_at_second_order_on_a_span() {
    let exact = |dt: f64| {
        run(
            span_case(
                73.0,
                "HSLM-A1",
                3,
                json!({"method": "exact_modal", "static_correction": false, "dt_s": dt}),
            ),
            false,
        )
        .summary
    };
    let newmark = |dt: f64| {
        run(
            span_case(73.0, "HSLM-A1", 3, json!({"method": "newmark", "dt_s": dt})),
            false,
        )
        .summary
    };
    let mut errs = Vec::new();
    for dt in [4e-4, 2e-4, 1e-4] {
        let (e, n) = (exact(dt), newmark(dt));
        let ew = rel(n.max_midspan_deflection_m, e.max_midspan_deflection_m);
        let ea = rel(n.max_midspan_accel_m_s2, e.max_midspan_accel_m_s2);
        println!("dt = {dt:e}: Newmark vs exact, deflection {ew:.3e}, acceleration {ea:.3e}");
        errs.push((ew, ea));
    }
    // the exact peaks are the true crests; Newmark's are sampled every Δt: the gap is its own
    // error and its sampling error, both ∝ Δt²
    for w in errs.windows(2) {
        let ratio = w[0].1 / w[1].1;
        // measured ratios 3.91, 4.01 for the acceleration
        assert!(
            (3.5..4.5).contains(&ratio),
            "acceleration error ratio {ratio}"
        );
    }
    // measured at 1e-4 s: acceleration 1.9e-4, deflection 1.7e-6
    assert!(errs[2].1 < 1e-3 && errs[2].0 < 2e-5);
}

fn deck_case(continuity: &str, solver: Value) -> Value {
    // a short train of moving forces keeps the fine-Δt Newmark runs short
    json!({
        "speed_m_s": 62.0,
        "bridge": {"spans_m": [15.0, 20.0, 15.0], "continuity": continuity, "modes": 6,
                   "damping_ratio": 0.015},
        "vehicle": {"model": "moving_force", "axles_m": [0.0, 3.0, 16.0, 19.0, 26.0, 29.0],
                    "force_n": 170e3},
        "solver": solver,
    })
}

#[test]
fn a_series_and_a_continuous_deck_agree_with_newmark_at_fine_steps() {
    // Newmark at Δt and Δt/2, Richardson-extrapolated at the common instants ((4 N(Δt/2) −
    // N(Δt))/3, fourth order), against the exact solver's history at Δt
    for continuity in ["simply_supported", "continuous"] {
        let dt = 1e-5;
        let hist = |solver: Value| run(deck_case(continuity, solver), true);
        let e = hist(json!({"method": "exact_modal", "static_correction": false, "dt_s": dt}));
        let n1 = hist(json!({"method": "newmark", "dt_s": dt}));
        let n2 = hist(json!({"method": "newmark", "dt_s": dt / 2.0}));
        let mut worst = 0.0f64;
        for span in 1..=3 {
            for q in ["deflection_m", "accel_m_s2"] {
                let name = format!("span{span}_midspan_{q}");
                let (ce, c1, c2) = (column(&e, &name), column(&n1, &name), column(&n2, &name));
                let peak = ce.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let (mut plain, mut extrapolated) = (0.0f64, 0.0f64);
                // rows at nΔt (the last, at the end of the passage, off the grid, left out)
                for (i, x) in ce.iter().enumerate().take(ce.len() - 1).skip(1) {
                    let (a, b) = (c1[i], c2[2 * i]);
                    plain = plain.max((a - x).abs());
                    extrapolated = extrapolated.max(((4.0 * b - a) / 3.0 - x).abs());
                }
                println!(
                    "{continuity}, {name}: Newmark {:.2e}, extrapolated {:.2e} of the peak",
                    plain / peak,
                    extrapolated / peak
                );
                worst = worst.max(extrapolated / peak);
            }
        }
        // measured: the extrapolated Newmark histories within 5.3e-8 (series, sine modes in
        // closed form) and 2.2e-8 (continuous: the load table's cubic Hermite pieces, nodes up
        // to the sub-step apart whatever Δt, (Δs β)⁴/384 ≤ 1e-8 of the highest mode's force;
        // 1.5e-10 when the sub-steps were cut at every Δt = 1e-5 s, 2.6e-8 with linear ones)
        // of the peak, plain Newmark at Δt = 1e-5 s within 1.6e-4 / 7e-6
        let tol = if continuity == "continuous" {
            2e-7
        } else {
            5e-7
        };
        assert!(worst < tol, "{continuity}: {worst:e}");
    }
}

/// Every peak of a summary (mid-span, deck and band accelerations, corrected deflection, per
/// span, end rotations) and every force output's extremes, each against the same of `fine`:
/// the largest relative difference, and where.
fn worst_peak_gap(s: &tbi_solver::Summary, fine: &tbi_solver::Summary) -> (f64, String) {
    let mut worst = (0.0f64, String::new());
    let mut see = |what: String, a: f64, b: f64, scale: f64| {
        let d = (a - b).abs() / scale;
        if d > worst.0 {
            worst = (d, what);
        }
    };
    for (a, b, name) in [
        (
            s.max_midspan_accel_m_s2,
            fine.max_midspan_accel_m_s2,
            "midspan accel",
        ),
        (
            s.max_deck_accel_m_s2,
            fine.max_deck_accel_m_s2,
            "deck accel",
        ),
        (
            s.max_deck_accel_en1990_m_s2,
            fine.max_deck_accel_en1990_m_s2,
            "band accel",
        ),
        (
            s.max_midspan_deflection_m,
            fine.max_midspan_deflection_m,
            "deflection",
        ),
    ] {
        see(name.into(), a, b, b.abs());
    }
    for (i, (a, b)) in s.spans.iter().zip(&fine.spans).enumerate() {
        for (x, y, name) in [
            (
                a.max_midspan_deflection_m,
                b.max_midspan_deflection_m,
                "deflection",
            ),
            (
                a.max_midspan_accel_m_s2,
                b.max_midspan_accel_m_s2,
                "midspan accel",
            ),
            (a.max_deck_accel_m_s2, b.max_deck_accel_m_s2, "deck accel"),
            (
                a.max_left_end_rotation_rad,
                b.max_left_end_rotation_rad,
                "left rotation",
            ),
            (
                a.max_right_end_rotation_rad,
                b.max_right_end_rotation_rad,
                "right rotation",
            ),
        ] {
            see(format!("span {} {name}", i + 1), x, y, y.abs());
        }
    }
    assert_eq!(s.forces.len(), fine.forces.len());
    for (a, b) in s.forces.iter().zip(&fine.forces) {
        let scale = b.max.abs().max(b.min.abs());
        see(format!("{} max", b.id), a.max, b.max, scale);
        see(format!("{} min", b.id), a.min, b.min, scale);
    }
    worst
}

#[test]
fn a_continuous_deck_has_its_peaks_between_the_samples() {
    // The deck of three continuous spans with force outputs and a section in the middle span
    // (its shear jumps as each axle passes): the crests are found between the samples on the
    // cubic sub-steps' exact solutions, and the limits on both sides of a crossing taken, so
    // Δt = 1 ms gives the peaks of 0.1 ms. When the continuous deck's peaks were its samples',
    // the 2 × 30 m deck of the EN example had its all-mode deck acceleration 1.8e-3 low at 1 ms
    // and a shear at the end support 8.9e-3 low
    let case = |dt: f64| {
        let mut c = deck_case(
            "continuous",
            json!({"method": "exact_modal", "force_outputs": true, "dt_s": dt}),
        );
        c["bridge"]["sections_m"] = json!([21.0]);
        c
    };
    let fine = run(case(1e-4), false).summary;
    for speed in [62.0, 83.0] {
        let at = |dt: f64, history: bool| {
            let mut c = case(dt);
            c["speed_m_s"] = json!(speed);
            run(c, history).summary
        };
        let fine = if speed == 62.0 {
            fine.clone()
        } else {
            at(1e-4, false)
        };
        let coarse = at(1e-3, false);
        let (gap, what) = worst_peak_gap(&coarse, &fine);
        println!("{speed} m/s: Δt 1 ms against 0.1 ms: {gap:.1e} ({what})");
        // measured: 4.3e-9 and 1.1e-8 (the load table's interpolation: where a sub-step holds a node of
        // the table, the force is the cubic through its ends, within 1e-8 of the table's)
        assert!(gap < 3e-8, "{speed}: {gap:e} ({what})");
        // every peak is attained at an instant the search observes: observing every sample
        // too (a history) changes none
        let (gap, what) = worst_peak_gap(&at(1e-3, true), &coarse);
        println!("{speed} m/s: every sample observed too: {gap:.1e} ({what})");
        // measured: 0 (the same peaks, bit for bit)
        assert!(gap < 1e-12, "{speed}: {gap:e} ({what})");
    }
}

#[test]
fn the_static_correction_converges_with_few_modes() {
    // a slow passage: the deflection is mostly static, where modal truncation shows
    let deflection = |modes: usize, correction: bool, continuity: &str| {
        let mut c = deck_case(
            continuity,
            json!({"method": "exact_modal", "static_correction": correction, "dt_s": 5e-4}),
        );
        c["speed_m_s"] = json!(20.0);
        c["bridge"]["modes"] = json!(modes);
        run(c, false).summary.spans[1].max_midspan_deflection_m
    };
    for continuity in ["simply_supported", "continuous"] {
        let converged = deflection(60, true, continuity);
        let converged_plain = deflection(60, false, continuity);
        // with 60 modes both agree (the missing static part is below 1e-6)
        assert!(rel(converged_plain, converged) < 1e-5);
        for modes in [1, 2, 3] {
            // modes counts per span of a series, of the whole beam when continuous
            let plain = rel(deflection(modes, false, continuity), converged);
            let corrected = rel(deflection(modes, true, continuity), converged);
            println!(
                "{continuity}, {modes} modes: error {plain:.2e} plain, {corrected:.2e} corrected"
            );
            assert!(
                corrected < plain / 10.0,
                "{continuity} {modes}: {corrected} vs {plain}"
            );
        }
    }
}

#[test]
fn auto_takes_the_exact_solver_for_moving_forces_only() {
    let base = span_case(73.0, "HSLM-A2", 4, json!({}));
    let auto = run(base.clone(), false).summary;
    let mut c = base.clone();
    c["solver"] = json!({"method": "exact_modal"});
    let exact = run(c, false).summary;
    assert_eq!(auto, exact);
    // a Newmark setting written keeps Newmark
    let mut c = base.clone();
    c["solver"] = json!({"newmark_beta": 0.25});
    let mut n = base;
    n["solver"] = json!({"method": "newmark"});
    assert_eq!(run(c, false).summary, run(n, false).summary);
}

#[test]
fn exact_modal_settings_that_cannot_apply_are_refused() {
    let err = |v: Value| {
        let case: Case = serde_json::from_value(v).unwrap();
        case.resolve().unwrap_err().to_string()
    };
    let msg = err(json!({"solver": {"method": "exact_modal"}}));
    assert!(
        msg.contains("solver.method") && msg.contains("moving forces"),
        "{msg}"
    );
    let msg = err(json!({"vehicle": {"train": "HSLM-A1"},
                          "solver": {"method": "exact_modal", "newmark_beta": 0.25}}));
    assert!(msg.contains("solver.newmark_beta"), "{msg}");
    let msg = err(json!({"solver": {"static_correction": true}}));
    assert!(msg.contains("solver.static_correction"), "{msg}");
}

#[test]
fn three_and_five_point_load_distribution() {
    // one axle of 200 kN on a 20 m span; EI from f₁ = 5 Hz and 15 t/m
    let case = |track: Value| {
        json!({
            "speed_m_s": 10.0,
            "bridge": {"span_m": SPAN, "first_frequency_hz": F1_HZ, "mass_per_length_kg_m": MASS,
                       "damping_ratio": ZETA, "modes": 4},
            "vehicle": {"model": "moving_force", "axles_m": [0.0], "force_n": 200e3},
            "track": track,
        })
    };
    let ei = (F1_HZ * 2.0 * SPAN * SPAN / std::f64::consts::PI).powi(2) * MASS;
    // a load at x ≤ L/2 deflects the middle by x(3L² − 4x²)/(48 EI)
    let mid = |x: f64| {
        let x = x.min(SPAN - x);
        x * (3.0 * SPAN * SPAN - 4.0 * x * x) / (48.0 * ei)
    };
    let p = 200e3;
    let s = run(case(json!({"load_distribution": "three_point"})), false).summary;
    assert_eq!(s.static_axle_loads_n, vec![0.25 * p, 0.5 * p, 0.25 * p]);
    assert_eq!(s.axle_positions_m, vec![0.0, 0.6, 1.2]);
    // the exact static maximum: the middle point at mid-span (the sum is symmetric there)
    let a = 0.6;
    let expect = p * (0.5 * mid(SPAN / 2.0) + 0.25 * (mid(SPAN / 2.0 - a) + mid(SPAN / 2.0 + a)));
    let got = s.static_midspan_deflection_m;
    // measured 2e-16 relative (golden-section to the symmetric maximum)
    assert!(rel(got, expect) < 1e-9, "{got} vs {expect}");
    // five points: the reactions of a rail on a Winkler foundation, w ∝ e^{−β|x|}(cos βx +
    // sin β|x|), β = (k/(4EI))^¼, k = seat stiffness / spacing, normalised over the five
    let (ei_r, seat, a): (f64, f64, f64) = (6.4e6, 80e6, 0.65);
    let s = run(
        case(
            json!({"load_distribution": "five_point", "sleeper_spacing_m": a,
                    "rail_bending_stiffness_n_m2": ei_r, "rail_seat_stiffness_n_m": seat}),
        ),
        false,
    )
    .summary;
    let beta = (seat / a / (4.0 * ei_r)).powf(0.25);
    let w: Vec<f64> = (-2..=2)
        .map(|i| {
            let x = (i as f64 * a * beta).abs();
            (-x).exp() * (x.cos() + x.sin())
        })
        .collect();
    let total: f64 = w.iter().sum();
    for (k, (load, wi)) in s.static_axle_loads_n.iter().zip(&w).enumerate() {
        assert!(rel(*load, p * wi / total) < 1e-12, "point {k}: {load}");
    }
    assert!(rel(s.static_axle_loads_n.iter().sum::<f64>(), p) < 1e-12);
    // settings that cannot apply are refused, naming the field
    let err = |v: Value| {
        let case: Case = serde_json::from_value(v).unwrap();
        case.resolve().unwrap_err().to_string()
    };
    let msg = err(json!({"track": {"load_distribution": "three_point"}}));
    assert!(msg.contains("track.load_distribution"), "{msg}");
    let msg = err(case(
        json!({"load_distribution": "three_point", "rail_seat_stiffness_n_m": 1e8}),
    ));
    assert!(msg.contains("track.rail_seat_stiffness_n_m"), "{msg}");
    let msg = err(case(json!({"sleeper_spacing_m": 0.6})));
    assert!(msg.contains("track.sleeper_spacing_m"), "{msg}");
}

/// The peaks of a summary the sampling must not change: mid-span, deck (all modes, EN 1990
/// band), the statically corrected mid-span deflection and the end rotations.
fn peaks(s: &tbi_solver::Summary) -> [f64; 6] {
    let sp = &s.spans[0];
    [
        s.max_midspan_accel_m_s2,
        s.max_deck_accel_m_s2,
        s.max_deck_accel_en1990_m_s2,
        s.max_midspan_deflection_m,
        sp.max_left_end_rotation_rad,
        sp.max_right_end_rotation_rad,
    ]
}

#[test]
fn the_peaks_do_not_depend_on_the_sampling_step() {
    // the crests are found between the samples (the corrected outputs with their correction's
    // rate): every Δt gives the same peaks. 52 m/s under HSLM-A4 with six modes has its
    // all-mode deck crest just after an axle's entry, where the rate jumps and the samples
    // around show no local maximum
    for (speed, train, modes) in [
        (73.0, "HSLM-A4", 3),
        (90.0, "HSLM-A4", 3),
        (52.0, "HSLM-A4", 6),
        (66.7, "HSLM-A1", 6),
        (84.0, "HSLM-A9", 6),
        // 20 modes: the highest (2 kHz) sampled half a time a period at 1 ms (the search
        // samples it five times a period); HSLM-A1 at 70 m/s had its mid-span acceleration
        // 2.3e-3 low when the aliased modes were searched at Δt's own samples
        (73.0, "HSLM-A4", 20),
        (70.0, "HSLM-A1", 20),
    ] {
        let at = |dt: f64| {
            peaks(
                &run(
                    span_case(
                        speed,
                        train,
                        modes,
                        json!({"method": "exact_modal", "dt_s": dt}),
                    ),
                    false,
                )
                .summary,
            )
        };
        let fine = at(2.5e-5);
        for dt in [1e-3, 2e-3] {
            let coarse = at(dt);
            let d: Vec<f64> = fine.iter().zip(&coarse).map(|(f, c)| rel(*c, *f)).collect();
            println!("{train} at {speed} m/s, {modes} modes: Δt {dt} s against 25 µs: {d:?}");
            // measured: ≤ 3.3e-12 over all seven cases and both steps
            assert!(d.iter().all(|x| *x < 3e-11), "{d:?}");
        }
    }
}

#[test]
fn a_history_keeps_its_rows_when_the_search_samples_more() {
    // 20 modes at Δt = 1 ms: the solver takes ten samples a Δt (2 kHz sampled five times a
    // period), and the history keeps one row a Δt — those of a run at Δt = 0.1 ms, every tenth
    let case = |dt: f64| {
        span_case(
            73.0,
            "HSLM-A4",
            20,
            json!({"method": "exact_modal", "dt_s": dt}),
        )
    };
    let (coarse, fine) = (run(case(1e-3), true), run(case(1e-4), true));
    assert_eq!(coarse.summary.steps, fine.summary.steps);
    let (tc, tf) = (column(&coarse, "t_s"), column(&fine, "t_s"));
    let rows: Vec<usize> = (0..tf.len())
        .filter(|i| i % 10 == 0 || *i == tf.len() - 1)
        .collect();
    assert_eq!(tc.len(), rows.len());
    // the same samples (1 ms / 10 is 0.1 ms to the bit): the rows are equal, bit for bit
    for name in ["t_s", "midspan_deflection_m", "midspan_accel_m_s2"] {
        let (c, f) = (column(&coarse, name), column(&fine, name));
        let kept: Vec<f64> = rows.iter().map(|&i| f[i]).collect();
        assert_eq!(c, kept, "{name}");
    }
    // the peaks are the same too (the same samples, the same crests)
    assert_eq!(peaks(&coarse.summary), peaks(&fine.summary));
}

#[test]
fn an_axle_crossing_within_the_schedule_snap_of_a_sample_is_on_the_span() {
    // The schedule ends a step at a crossing within 1e-6 Δt of a nominal instant on that
    // instant: the second axle, 12.00000004 m behind the first, enters at 80 m/s 0.5 ns after
    // the sample at 150 ms, and the step ends 4e-8 m before it reaches the support. The sine
    // solver's restart there left it off the span until the next crossing: the mid-span
    // deflection came out 38 % high and the deck acceleration 2.8 times. Against the axles
    // 12 m apart (no snap) the peaks now agree to the 4e-8 m
    let case = |d: f64| {
        json!({
            "speed_m_s": 80.0,
            "bridge": {"span_m": SPAN, "first_frequency_hz": F1_HZ,
                       "mass_per_length_kg_m": MASS, "damping_ratio": ZETA, "modes": 3},
            "vehicle": {"model": "moving_force", "axles_m": [0.0, d], "force_n": 170e3},
            "solver": {"method": "exact_modal", "force_outputs": true},
        })
    };
    let snapped = run(case(12.000_000_04), false).summary;
    let plain = run(case(12.0), false).summary;
    let (gap, what) = worst_peak_gap(&snapped, &plain);
    println!("snapped crossing against 12 m: {gap:.1e} ({what})");
    // measured: 7.4e-9 (the deck acceleration; the spacings differ by 3e-9 of themselves)
    assert!(gap < 5e-8, "{gap:e} ({what})");
}

#[test]
fn force_peaks_do_not_depend_on_the_sampling_step() {
    // moments, shears and reactions of a span and a series are projections of the one-pass
    // search like the others, with the limits on both sides of an axle's crossing of a support
    // (a shear or reaction jumps there): their extremes at Δt = 1 ms equal those at 10 µs, and
    // their static extremes are exact (the traces' maxima); under HSLM-A4
    let series = json!({"spans_m": [15.0, 20.0], "modes": 6, "damping_ratio": 0.013});
    // sections at 7 and 13 m of the 20 m span: their shears jump as each axle passes (the steps
    // end there too)
    let sections = json!({"span_m": SPAN, "first_frequency_hz": F1_HZ,
                          "mass_per_length_kg_m": MASS, "damping_ratio": ZETA, "modes": 6,
                          "sections_m": [7.0, 13.0]});
    // three spans with a section in the first and one in the second, under HSLM-A9: the
    // shear at 5 m peaks as an axle crosses it, the limit just after the crossing; it was 0.58 %
    // low at 1 ms (1.2e-4 at 10 µs) when the samples took the trace's piece on the side the
    // rounding of the axle's position gave
    let series_sections = json!({"spans_m": [12.0, 18.0, 12.0], "modes": 9,
                                 "damping_ratio": 0.02, "sections_m": [5.0, 20.0]});
    for (speed, train, bridge) in [
        (100.0, "HSLM-A4", None),
        (73.0, "HSLM-A4", Some(series)),
        (88.0, "HSLM-A4", Some(sections)),
        (110.0, "HSLM-A9", Some(series_sections)),
    ] {
        let at = |dt: f64| {
            let mut case = span_case(
                speed,
                train,
                6,
                json!({"method": "exact_modal", "force_outputs": true, "dt_s": dt}),
            );
            if let Some(b) = &bridge {
                case["bridge"] = b.clone();
            }
            run(case, false).summary.forces
        };
        let (fine, coarse) = (at(1e-5), at(1e-3));
        let mut worst = 0.0f64;
        for (f, c) in fine.iter().zip(&coarse) {
            let scale = f.max.abs().max(f.min.abs());
            let d = [f.max - c.max, f.min - c.min, f.static_max - c.static_max]
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()))
                / scale;
            println!("{speed} m/s, {}: Δt 1 ms against 10 µs {d:.1e}", f.id);
            worst = worst.max(d);
        }
        // measured: ≤ 2.8e-12 (the sampled force peaks had the shear at the first support 0.64 %
        // low, and its static extreme 0.49 %)
        assert!(worst < 3e-11, "{speed}: {worst:e}");
    }
}

#[test]
fn observing_only_the_peaks_instants_gives_the_peaks_of_every_sample() {
    // without a history the recorder observes only the start, each group's largest sample and
    // the refined crests; with one it observes every sample as well: the same peaks (to the
    // round-off of a state recomputed from its interval's phasors) and the same peak times
    for (speed, train) in [(52.0, "HSLM-A4"), (73.0, "HSLM-A4"), (100.0, "HSLM-A10")] {
        let case = span_case(speed, train, 6, json!({"method": "exact_modal"}));
        let (all, few) = (run(case.clone(), true).summary, run(case, false).summary);
        let d: Vec<f64> = peaks(&all)
            .iter()
            .zip(&peaks(&few))
            .map(|(a, b)| rel(*b, *a))
            .collect();
        println!("{train} at {speed} m/s: peaks-only against every sample: {d:?}");
        // measured: ≤ 1.6e-15
        assert!(d.iter().all(|x| *x < 1e-13), "{d:?}");
        let dt = (all.time_of_max_midspan_accel_s - few.time_of_max_midspan_accel_s).abs();
        assert!(dt < 1e-9, "{dt}");
        assert_eq!(all.steps, few.steps);
    }
}

#[test]
fn an_undamped_mode_in_exact_resonance_is_stepped_by_cubic_forces_and_agrees() {
    // one force at v = 2 f₁ L: the first mode's forcing frequency πv/L equals ω₁; with ζ = 0
    // there is no harmonic particular solution and the passage is stepped with a cubic Hermite force
    // (sub-steps within the stated bound); against ζ = 1e-7 in closed form
    let case = |zeta: f64| {
        json!({
            "speed_m_s": 2.0 * F1_HZ * SPAN,
            "bridge": {"span_m": SPAN, "first_frequency_hz": F1_HZ, "mass_per_length_kg_m": MASS,
                       "damping_ratio": zeta, "modes": 2},
            "vehicle": {"model": "moving_force", "axles_m": [0.0], "force_n": 200e3},
            "solver": {"method": "exact_modal", "static_correction": false, "tail_s": 0.3},
        })
    };
    let (a, b) = (
        run(case(0.0), false).summary,
        run(case(1e-7), false).summary,
    );
    let d = [
        rel(a.max_midspan_deflection_m, b.max_midspan_deflection_m),
        rel(a.max_midspan_accel_m_s2, b.max_midspan_accel_m_s2),
    ];
    println!("undamped resonance, cubic steps against ζ = 1e-7 closed form: {d:?}");
    // measured 1.6e-7 for both (of the order of what ζ = 1e-7 itself removes over the
    // passage and tail, ζω₁t ≈ 1.2e-6 at the end)
    assert!(d.iter().all(|x| *x < 2e-6), "{d:?}");
}

/// One force output of a summary by id.
fn force(s: &tbi_solver::Summary, id: &str) -> tbi_solver::response::ForcePeak {
    s.forces
        .iter()
        .find(|f| f.id == id)
        .unwrap_or_else(|| panic!("force output {id}"))
        .clone()
}

#[test]
fn moments_shears_and_reactions_converge_with_few_modes_to_the_influence_lines() {
    // one 200 kN force crawling over the deck at 2 m/s (quasi-static, f₁ = 5 Hz): the dynamic
    // moments, shears and reactions approach their static influence-line values, written here
    // in closed form; with the mode-acceleration correction already with one or two modes,
    // without it slowly (moments as 1/j², shears and reactions as 1/j)
    let p = 200e3;
    let crawl = |continuity: &str, modes: usize, correction: bool| {
        let spans = if continuity == "continuous" {
            json!([SPAN, SPAN])
        } else {
            json!([SPAN])
        };
        run(
            json!({
                "speed_m_s": 2.0,
                "bridge": {"spans_m": spans, "continuity": continuity,
                           "youngs_modulus_pa": 2.4317e10, "second_moment_m4": 1.0,
                           "mass_per_length_kg_m": MASS, "damping_ratio": ZETA, "modes": modes},
                "vehicle": {"model": "moving_force", "axles_m": [0.0], "force_n": p},
                "solver": {"method": "exact_modal", "static_correction": correction,
                           "force_outputs": true, "dt_s": 1e-3},
            }),
            false,
        )
        .summary
    };
    // a simply supported span: M(L/2) = PL/4, the shear next to the left support P (the
    // force just inside it), the reactions P
    let l = SPAN;
    let closed = [
        ("bending_moment_span1", p * l / 4.0),
        ("shear_span1_left", p),
        ("reaction_support1", p),
        ("reaction_support2", p),
    ];
    for modes in [1, 2, 4] {
        let (c, plain) = (
            crawl("simply_supported", modes, true),
            crawl("simply_supported", modes, false),
        );
        for (id, exact) in closed {
            let (fc, fp) = (force(&c, id), force(&plain, id));
            let (ec, ep) = (rel(fc.max, exact), rel(fp.max, exact));
            println!(
                "SS, {modes} modes, {id}: corrected {ec:.2e}, plain {ep:.2e}; static {:.2e}",
                rel(fc.static_max, exact)
            );
            // the static value, the influence line at the samples (every 2 mm, mid-span and
            // the supports among them): measured 2.9e-16
            assert!(rel(fc.static_max, exact) < 1e-13, "{id}: {}", fc.static_max);
            // measured: corrected within 1.9e-4 of the static value whatever the modes (the
            // dynamic part of a 2 m/s passage itself), plain 1.9e-1 … 3.6e-1 with one mode,
            // 2.5e-2 … 9.8e-2 with four
            assert!(ec < 2e-3, "{id} {modes}: {ec:e}");
            if modes == 1 {
                assert!(ep > 10.0 * ec, "{id}: plain {ep:e} vs corrected {ec:e}");
            }
        }
    }
    // two continuous spans: the support moment of a force at a from the end support,
    // M_B = −P a (L² − a²)/(4L²), is most negative at a = L/√3: −PL/(6√3)
    let mb = -p * l / (6.0 * 3f64.sqrt());
    for modes in [2, 4] {
        let s = crawl("continuous", modes, true);
        let f = force(&s, "bending_moment_support2");
        let (ed, es) = (rel(f.min, mb), rel(f.static_min, mb));
        println!("continuous, {modes} modes: M_B dynamic {ed:.2e}, static {es:.2e} off −PL/(6√3)");
        // measured: dynamic 5.1e-4 / 4.9e-4 (two / four modes), static 1.1e-8 (sampled every
        // 2 mm about a smooth minimum)
        assert!(es < 1e-7, "{}", f.static_min);
        assert!(ed < 5e-3, "{modes}: {}", f.min);
        // the ratio of like to like: dynamic extreme over static extreme of the same sign
        assert!((f.amplification() - f.min / f.static_min).abs() < 1e-15);
    }
}

#[test]
fn newmark_force_outputs_agree_with_the_exact_solver_and_interaction_trains_have_them() {
    // The same moving forces through both solvers: Newmark's force outputs come from the
    // wheels' contact forces (here the static loads) at each step, the exact solver's from
    // its modal load; a series and a continuous deck at 62 m/s
    for continuity in ["simply_supported", "continuous"] {
        let exact = run(
            deck_case(
                continuity,
                json!({"method": "exact_modal", "force_outputs": true, "dt_s": 2e-5}),
            ),
            false,
        )
        .summary;
        let newmark = run(
            deck_case(
                continuity,
                json!({"method": "newmark", "force_outputs": true, "dt_s": 2e-5}),
            ),
            false,
        )
        .summary;
        assert_eq!(exact.forces.len(), newmark.forces.len());
        let mut worst = 0.0f64;
        for (e, n) in exact.forces.iter().zip(&newmark.forces) {
            assert_eq!(e.id, n.id);
            let scale = e.max.abs().max(e.min.abs());
            let d = (e.max - n.max).abs().max((e.min - n.min).abs()) / scale;
            // the static extremes: the exact solver's exact over every train position (its
            // static traces on a series), Newmark's at its steps (a shear's line jumps at a
            // support, by up to v·Δt/L = 8.3e-5 per axle between two steps); measured ≤ 1.4e-4
            let ds = (e.static_max - n.static_max)
                .abs()
                .max((e.static_min - n.static_min).abs())
                / scale;
            println!("{continuity}, {}: dynamic {d:.2e}, static {ds:.2e}", e.id);
            worst = worst.max(d);
            assert!(ds < 5e-4, "{}: static {ds:e}", e.id);
        }
        // measured: within 1.4e-5 of each output's peak (Newmark's error at Δt = 2e-5 s),
        // except the shears just past the piers of the series, 5.8e-5 (Newmark reads a wheel on
        // a pier in the span before it, and sees the jump a step late; the exact solver takes
        // the limits on both sides); the continuous deck within 3.7e-5 (3.1e-4 at the first
        // support when its exact solver observed the entry a step late)
        let tol = if continuity == "continuous" {
            3e-4
        } else {
            5e-4
        };
        assert!(worst < tol, "{continuity}: {worst:e}");
    }
    // an interaction train crawling (2 m/s): its wheels press with their static loads, the
    // moments, shears and reactions are the influence-line values of the static axle loads
    let crawl = run(
        json!({
            "speed_m_s": 2.0,
            "bridge": {"span_m": SPAN, "first_frequency_hz": F1_HZ, "mass_per_length_kg_m": MASS,
                       "damping_ratio": ZETA, "modes": 4},
            "vehicle": {"model": "sprung_mass", "mass_kg": 40000.0, "unsprung_mass_kg": 2000.0},
            "solver": {"force_outputs": true},
        }),
        false,
    )
    .summary;
    let p = crawl.static_axle_loads_n[0];
    for (id, exact) in [
        ("bending_moment_span1", p * SPAN / 4.0),
        ("shear_span1_left", p),
        ("reaction_support1", p),
    ] {
        let f = force(&crawl, id);
        let (ed, es) = (rel(f.max, exact), rel(f.static_max, exact));
        println!("sprung mass at 2 m/s, {id}: dynamic {ed:.2e}, static {es:.2e}");
        // measured: static exact (0), dynamic 3.9e-4 for the moment (the crawl's own
        // dynamics and the sprung mass's bounce on the deflecting deck), 0 for the shear and
        // reaction (their peak is the entry instant, before any dynamics)
        assert!(es < 1e-12, "{id}: static {es:e}");
        assert!(ed < 4e-3, "{id}: dynamic {ed:e}");
    }
}

#[test]
fn moments_and_shears_at_given_sections_follow_their_influence_lines() {
    // one 200 kN force crawling (2 m/s) over a simply supported span and over two continuous
    // spans, sections given: the moment at x peaks at P x (L − x)/L (the force at x) and the
    // shear just right of x ranges over −P x/L … P (L − x)/L; written here in closed form for the
    // span, and for the continuous deck against the mid-span output at the same place
    let p = 200e3;
    let crawl = |spans: Value, continuity: &str, sections: Value| {
        run(
            json!({
                "speed_m_s": 2.0,
                "bridge": {"spans_m": spans, "continuity": continuity, "sections_m": sections,
                           "youngs_modulus_pa": 2.4317e10, "second_moment_m4": 1.0,
                           "mass_per_length_kg_m": MASS, "damping_ratio": ZETA, "modes": 4},
                "vehicle": {"model": "moving_force", "axles_m": [0.0], "force_n": p},
                "solver": {"method": "exact_modal", "force_outputs": true, "dt_s": 1e-3},
            }),
            false,
        )
        .summary
    };
    let l = SPAN;
    let xs = [0.25 * l, 0.6 * l];
    let s = crawl(json!([l]), "simply_supported", json!(xs));
    for (i, &x) in xs.iter().enumerate() {
        let m = force(&s, &format!("bending_moment_section{}", i + 1));
        let v = force(&s, &format!("shear_section{}", i + 1));
        let (m_exact, v_hi, v_lo) = (p * x * (l - x) / l, p * (l - x) / l, -p * x / l);
        println!(
            "section at {x} m: M static {:.1e}, dynamic {:.1e}; V static {:.1e} / {:.1e}",
            rel(m.static_max, m_exact),
            rel(m.max, m_exact),
            rel(v.static_max, v_hi),
            rel(v.static_min, v_lo)
        );
        // measured: the static moment 2.5e-14 / 4.5e-14 (the force passes the node), the
        // shear's upper extreme 1.3e-4 / 2.5e-4 (sampled 2 mm after the jump at x: 2 mm over
        // L − x), its lower 7.5e-14, the dynamic moment 1.2e-4 / 1.6e-4 (the crawl's own
        // dynamics, as at mid-span)
        assert!(rel(m.static_max, m_exact) < 1e-12, "{}", m.static_max);
        assert!(rel(v.static_max, v_hi) < 5e-4 && rel(v.static_min, v_lo) < 5e-4);
        assert!(rel(m.max, m_exact) < 2e-3, "{}", m.max);
    }
    // a section at mid-span of a continuous deck's second span: the same line as the mid-span
    // output (another mesh, the same beam)
    let s = crawl(json!([l, l]), "continuous", json!([1.5 * l]));
    let (a, b) = (
        force(&s, "bending_moment_section1"),
        force(&s, "bending_moment_span2"),
    );
    println!(
        "continuous: section vs mid-span moment {:.1e}",
        rel(a.max, b.max)
    );
    // measured 0 (the same node, the same load steps)
    assert!(rel(a.max, b.max) < 1e-12 && rel(a.static_min, b.static_min) < 1e-12);
    // sections that are not inside a span are refused, naming the entry
    for (bad, says) in [
        (json!([0.0]), "sections_m[0]"),
        (json!([l, 5.0]), "sections_m[0]"),
        (json!([5.0, 5.0]), "sections_m[1]"),
        (json!([5.0, 5.0005]), "sections_m[1]"),
        (json!([10.0004]), "within 1 mm of the mid-span"),
    ] {
        let c: Case =
            serde_json::from_value(json!({"bridge": {"spans_m": [l, l], "sections_m": bad}}))
                .unwrap();
        let e = c.resolve().unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    }
}

/// The load table of a continuous deck against the axle sums Σ P φ_j(s − d_k) evaluated
/// directly, between its nodes; the same table at every speed; the rate's jump where an axle
/// crosses a support, and the cubic's error shrinking as the fourth power of the node spacing.
#[test]
fn the_load_table_interpolates_the_axle_sums_and_serves_every_speed() {
    use tbi_solver::solve::exact_modal::{max_advance_m, ModalLoad};
    let model_at = |v: f64| {
        let mut c = deck_case("continuous", json!({"method": "exact_modal"}));
        c["speed_m_s"] = json!(v);
        tbi_solver::Model::new(&params(c))
    };
    let model = model_at(62.0);
    let ds = max_advance_m(&model);
    let table = ModalLoad::new(&model, ds);
    // the same table at another speed (it is a function of the position only)
    assert_eq!(ModalLoad::new(&model_at(95.0), ds), table);
    let br = &model.bridge;
    let n = model.modes();
    // the axle sums, computed here from the bridge's shapes (a wheel on a support: φ = 0)
    let direct = |s: f64| {
        let (mut f, mut d) = (vec![0.0; n], vec![0.0; n]);
        let (mut phi, mut dphi, mut dd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for w in &model.train.wheels {
            let x = s - w.offset_m;
            if x <= 0.0 || x >= br.length_m {
                continue;
            }
            br.shapes3_in_span(br.span_at(x), x, &mut phi, &mut dphi, &mut dd);
            for j in 0..n {
                f[j] += w.static_load_n * phi[j];
                d[j] += w.static_load_n * dphi[j];
            }
        }
        (f, d)
    };
    let p_max = model
        .train
        .wheels
        .iter()
        .map(|w| w.static_load_n)
        .sum::<f64>();
    let (mut f, mut d) = (vec![0.0; n], vec![0.0; n]);
    // the largest errors of F and F′ over every piece (three points each), per N of the train
    let errors = |t: &ModalLoad| {
        let (mut f, mut d) = (vec![0.0; n], vec![0.0; n]);
        let (mut wf, mut wd) = (0.0f64, 0.0f64);
        let nodes = t.nodes_m();
        for k in 0..nodes.len() - 1 {
            for u in [0.13, 0.5, 0.87] {
                let s = nodes[k] + u * (nodes[k + 1] - nodes[k]);
                t.eval(Some(k), s, &mut f, &mut d);
                let (fe, de) = direct(s);
                for j in 0..n {
                    wf = wf.max((f[j] - fe[j]).abs() / p_max);
                    wd = wd.max((d[j] - de[j]).abs() / p_max);
                }
            }
        }
        (wf, wd)
    };
    let (worst_f, worst_d) = errors(&table);
    println!("table: F {worst_f:.2e}, F' {worst_d:.2e} per m of the total load");
    // measured: 4.6e-9 of the train's total load in F, 1.3e-7 per m in F′ (the bound is 1e-8
    // of the highest mode's force, which is below the total load)
    assert!(worst_f < 1e-8 && worst_d < 1e-6);
    let nodes = table.nodes_m();
    // where the front axle reaches the left support the first axle enters: the rate jumps
    // from 0 to P φ′(0⁺) while F stays 0
    let first = nodes
        .iter()
        .position(|&s| s.abs() < 1e-12)
        .expect("a node at s = 0");
    assert!(table.is_event(first));
    table.eval(Some(first), 0.0, &mut f, &mut d);
    assert!(f.iter().all(|x| x.abs() < 1e-6 * p_max));
    let (_, d_in) = direct(1e-9);
    assert!(d_in.iter().any(|x| x.abs() > 1e-3 * p_max));
    for j in 0..n {
        assert!(
            (d[j] - d_in[j]).abs() <= 1e-6 * p_max,
            "mode {j}: {} {}",
            d[j],
            d_in[j]
        );
    }
    table.eval(first.checked_sub(1), 0.0, &mut f, &mut d);
    assert!(d.iter().all(|&x| x == 0.0));
    // a node spacing halved: the interpolation error down about 16 times
    let (worst_fine, _) = errors(&ModalLoad::new(&model, ds / 2.0));
    let ratio = worst_f / worst_fine;
    println!("halved spacing: F error ratio {ratio:.1}");
    // measured 16.0
    assert!((14.0..18.0).contains(&ratio), "{ratio}");
}

/// A speed sweep on a continuous deck through one load cache: one table for every speed, and
/// every passage the bits it has without the cache.
#[test]
fn a_sweep_shares_one_load_table_with_the_same_bits() {
    let cache = tbi_solver::LoadCache::new(4);
    for v in [48.0, 62.0, 77.5] {
        let mut c = deck_case("continuous", json!({"method": "exact_modal"}));
        c["speed_m_s"] = json!(v);
        let p = params(c);
        let o = Options::default();
        let shared = tbi_solver::simulate_with_loads(&p, &o, &cache).expect("runs");
        let alone = simulate_with(&p, &o).expect("runs");
        assert_eq!(
            serde_json::to_string(&shared.summary).unwrap(),
            serde_json::to_string(&alone.summary).unwrap(),
            "{v} m/s"
        );
    }
    assert_eq!(cache.len(), 1);
    // another train: a table of its own
    let mut c = deck_case("continuous", json!({"method": "exact_modal"}));
    c["vehicle"]["force_n"] = json!(200e3);
    tbi_solver::simulate_with_loads(&params(c), &Options::default(), &cache).expect("runs");
    assert_eq!(cache.len(), 2);
}
