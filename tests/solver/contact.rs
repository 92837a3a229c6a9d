//! The wheel–rail contact laws against references written here: equilibrium at rest, the
//! rigid model as the limit of a stiff linear contact, an independent fourth-order
//! Runge–Kutta integration of a sprung mass with Hertz contact on a one-mode span over a deep
//! dip (the wheel leaves the rail, flies and lands), and the order of convergence in Δt.
//!
//! `cargo test --release -p tbi-solver --test solver contact -- --nocapture` prints the
//! measured numbers.

use serde_json::{json, Value};
use tbi_solver::{simulate_with, Case, Options, Outcome};

fn run(v: Value) -> Outcome {
    let case: Case = serde_json::from_value(v).expect("a valid case");
    let p = case.resolve().expect("valid parameters");
    simulate_with(
        &p,
        &Options {
            history: true,
            ..Default::default()
        },
    )
    .expect("the passage runs")
}

fn column(o: &Outcome, name: &str) -> Vec<f64> {
    let h = o.history.as_ref().expect("history recorded");
    let c = h
        .columns
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("column {name}: {:?}", h.columns));
    h.data.chunks(h.columns.len()).map(|r| r[c]).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// a 20 m span of one mode, a sprung mass on an unsprung wheel
const L: f64 = 20.0;
const MASS_PER_M: f64 = 15_000.0;
const F1: f64 = 5.0;
const ZETA: f64 = 0.02;
const BODY: f64 = 20_000.0;
const K1: f64 = 2.0e6;
const C1: f64 = 4.0e4;
const WHEEL: f64 = 1_500.0;
const CH: f64 = 9.0e10;
const V: f64 = 30.0;
const LEAD: f64 = 10.0;
// a dip of 3 mm over 0.5 m, 8 m into the span: v² r″ reaches 30² × 0.0015 × (2π/0.5)² ≈ 210
// m/s², far beyond g, so the wheel leaves the rail
const DIP_M: f64 = 3e-3;
const DIP_LEN: f64 = 0.5;
const DIP_AT: f64 = 8.0;

fn sprung(contact: Value, dt: f64, dip: bool) -> Value {
    let mut c = json!({
        "speed_m_s": V,
        "bridge": {"span_m": L, "first_frequency_hz": F1, "mass_per_length_kg_m": MASS_PER_M,
                   "damping_ratio": ZETA, "modes": 1},
        "vehicle": {"model": "sprung_mass", "mass_kg": BODY, "stiffness_n_m": K1,
                    "damping_n_s_m": C1, "unsprung_mass_kg": WHEEL},
        "track": {"lead_in_m": LEAD},
        "solver": {"dt_s": dt},
        "contact": contact,
    });
    if dip {
        c["track"]["defects"] = json!({"depth_m": DIP_M, "length_m": DIP_LEN,
            "first_m": DIP_AT, "count": 1});
    }
    c
}

/// The same passage by RK4 at step `h`: (t, mid-span deflection, contact force) at every
/// step, t reported (0 when the wheel reaches the span).
fn rk4(static_load: f64, h: f64) -> Vec<(f64, f64, f64)> {
    let mb = 0.5 * MASS_PER_M * L;
    let w = 2.0 * std::f64::consts::PI * F1;
    let d0 = (static_load / CH).powf(2.0 / 3.0);
    let rail = |x: f64| {
        if (DIP_AT..=DIP_AT + DIP_LEN).contains(&x) {
            0.5 * DIP_M * (1.0 - (2.0 * std::f64::consts::PI * (x - DIP_AT) / DIP_LEN).cos())
        } else {
            0.0
        }
    };
    let phi = |x: f64| {
        if (0.0..=L).contains(&x) {
            (std::f64::consts::PI * x / L).sin()
        } else {
            0.0
        }
    };
    // state [q, q̇, z_b, ż_b, z_w, ż_w]
    let force = |t: f64, s: &[f64; 6]| {
        let x = -LEAD + V * t;
        let delta = d0 + s[4] - s[0] * phi(x) - rail(x);
        if delta > 0.0 {
            CH * delta.powf(1.5)
        } else {
            0.0
        }
    };
    let rate = |t: f64, s: &[f64; 6]| -> [f64; 6] {
        let x = -LEAD + V * t;
        let f = force(t, s);
        let susp = K1 * (s[2] - s[4]) + C1 * (s[3] - s[5]);
        [
            s[1],
            (f * phi(x) - 2.0 * ZETA * w * mb * s[1] - w * w * mb * s[0]) / mb,
            s[3],
            -susp / BODY,
            s[5],
            (susp + static_load - f) / WHEEL,
        ]
    };
    let t_end = (LEAD + L) / V;
    let steps = (t_end / h).round() as usize;
    let mut s = [0.0; 6];
    let mut out = Vec::with_capacity(steps + 1);
    out.push((-LEAD / V, 0.0, force(0.0, &s)));
    for i in 0..steps {
        let t = i as f64 * h;
        let add = |a: &[f64; 6], b: &[f64; 6], k: f64| std::array::from_fn(|j| a[j] + k * b[j]);
        let k1 = rate(t, &s);
        let k2 = rate(t + 0.5 * h, &add(&s, &k1, 0.5 * h));
        let k3 = rate(t + 0.5 * h, &add(&s, &k2, 0.5 * h));
        let k4 = rate(t + h, &add(&s, &k3, h));
        s = std::array::from_fn(|j| s[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
        let t1 = t + h;
        out.push((t1 - LEAD / V, s[0] * phi(L / 2.0), force(t1, &s)));
    }
    out
}

#[test]
fn a_train_at_rest_on_the_rail_stays_at_rest() {
    // the paper's five cars with Hertz contact: over the lead-in (smooth rigid rail) every
    // contact force is the wheel's static load and the cars do not move
    let o = run(json!({"speed_m_s": 20.0, "track": {"lead_in_m": 10.0},
        "contact": {"model": "hertz"}, "bridge": {"modes": 4}}));
    let t = column(&o, "t_s");
    let loads = &o.summary.static_axle_loads_n;
    let mut worst = 0.0f64;
    for (w, &r) in loads.iter().enumerate().take(4) {
        let f = column(&o, &format!("wheel{}_contact_n", w + 1));
        for (ti, fi) in t.iter().zip(&f) {
            // before the front axle reaches the bridge
            if *ti < -0.01 {
                worst = worst.max(rel(*fi, r));
            }
        }
    }
    let z = column(&o, "car1_z_m");
    let zmax = t
        .iter()
        .zip(&z)
        .filter(|(t, _)| **t < -0.01)
        .fold(0.0f64, |m, (_, z)| m.max(z.abs()));
    println!("at rest: contact force within {worst:.1e} of the static load, body {zmax:.1e} m");
    // measured 1.1e-15 and 9.3e-20 m
    assert!(worst < 1e-14, "{worst:e}");
    assert!(zmax < 1e-18, "{zmax:e}");
}

#[test]
fn a_stiff_linear_contact_tends_to_the_rigid_model() {
    let case = |contact: Value| {
        // Δt resolves the contact frequency √(k_c/m_w) of the stiffest law (ω Δt = 0.15)
        run(
            json!({"speed_m_s": 40.0, "bridge": {"modes": 6}, "solver": {"dt_s": 2e-5},
            "vehicle": {"model": "car10", "cars": 1},
            "track": {"defects": {"depth_m": 1e-3, "length_m": 1.0, "first_m": 10.0, "count": 1}},
            "contact": contact}),
        )
        .summary
    };
    let rigid = case(json!({"model": "rigid"}));
    let mut last: Option<[f64; 3]> = None;
    for k in [1e9, 1e10, 1e11] {
        let s = case(json!({"model": "linear", "stiffness_n_m": k}));
        let e = [
            rel(s.max_midspan_deflection_m, rigid.max_midspan_deflection_m),
            rel(s.max_car_body_accel_m_s2, rigid.max_car_body_accel_m_s2),
            rel(
                s.max_deck_accel_en1990_m_s2,
                rigid.max_deck_accel_en1990_m_s2,
            ),
        ];
        println!(
            "k_c = {k:.0e}: deflection, car body, deck accel off rigid by {:.2e} {:.2e} {:.2e}",
            e[0], e[1], e[2]
        );
        // the deflection converges as 1/k_c (measured 3.6e-6, 3.2e-7, 3.3e-8)
        if let Some(p) = last {
            assert!(e[0] < p[0] / 5.0, "{k}: {e:?} vs {p:?}");
        }
        last = Some(e);
    }
    // the car body within 7.0e-4 at 1e10 and 1e11 N/m (1.9e-2 at 1e9). The deck
    // acceleration is printed, not compared: a wheel entering a deflected span changes its
    // vertical velocity there, and a compliant contact passes that impulse to the deck as a
    // force oscillation whose peak grows as √k_c (the modal acceleration carries the force
    // itself), which the rigid model does not have (measured 23 %, 52 %, 39 % off)
    let e = last.expect("three stiffnesses");
    assert!(e[0] < 3e-7 && e[1] < 7e-3, "{e:?}");
}

#[test]
fn hertz_contact_over_a_deep_dip_agrees_with_runge_kutta_through_flight_and_landing() {
    let dt = 2e-5;
    let o = run(sprung(
        json!({"model": "hertz", "hertz_coefficient_n_m1_5": CH}),
        dt,
        true,
    ));
    let r = o.summary.static_axle_loads_n[0];
    let reference = rk4(r, 2e-6);
    let (t, w, f) = (
        column(&o, "t_s"),
        column(&o, "midspan_deflection_m"),
        column(&o, "wheel1_contact_n"),
    );
    // the RK4 samples at the Newmark instants (every 10th, t from the same start)
    let at = |ti: f64| {
        let i = ((ti + LEAD / V) / 2e-6).round() as usize;
        reference[i.min(reference.len() - 1)]
    };
    let flight = |f: &[f64], h: f64| f.iter().filter(|x| **x <= 0.0).count() as f64 * h;
    let ref_f: Vec<f64> = reference.iter().map(|x| x.2).collect();
    let (fl, fl_ref) = (flight(&f, dt), flight(&ref_f, 2e-6));
    let wmax = w.iter().fold(0.0f64, |m, x| m.max(*x));
    let wmax_ref = reference.iter().fold(0.0f64, |m, x| m.max(x.1));
    let fmax = f.iter().fold(0.0f64, |m, x| m.max(*x));
    let fmax_ref = ref_f.iter().fold(0.0f64, |m, x| m.max(*x));
    let mut hist = 0.0f64;
    for (ti, wi) in t.iter().zip(&w) {
        hist = hist.max((wi - at(*ti).1).abs());
    }
    println!(
        "flight {fl:.5} s (RK4 {fl_ref:.5} s); peak contact force {fmax:.1} N (RK4 {fmax_ref:.1}, {:.2e}); \
         max deflection {:.2e} off, history {:.2e} of the peak",
        rel(fmax, fmax_ref),
        rel(wmax, wmax_ref),
        hist / wmax_ref
    );
    assert!(o.summary.contact_loss);
    assert_eq!(o.summary.min_contact_force_n, 0.0);
    // the running-safety summary: the wheel left the rail (ΔQ/Q₀ = 1) for the flight above
    let rs = o
        .summary
        .running_safety
        .as_ref()
        .expect("a contact law reports it");
    assert_eq!(rs.max_wheel_unloading_ratio, 1.0);
    assert_eq!(rs.wheels_losing_contact, vec![1]);
    assert!(
        (rs.total_contact_loss_s - fl).abs() < 1.5 * dt,
        "{rs:?} vs {fl}"
    );
    assert!(rs.longest_contact_loss_s <= rs.total_contact_loss_s + 1e-12);
    // the wheel bounces: several flights, the longest against the reference's
    let longest_ref = ref_f
        .iter()
        .fold((0usize, 0usize), |(run, best), f| {
            let run = if *f <= 0.0 { run + 1 } else { 0 };
            (run, best.max(run))
        })
        .1 as f64
        * 2e-6;
    println!(
        "flights: longest {:.5} s (RK4 {longest_ref:.5} s)",
        rs.longest_contact_loss_s
    );
    assert!(
        (rs.longest_contact_loss_s - longest_ref).abs() < 2e-4,
        "{rs:?} vs {longest_ref}"
    );
    assert!(fl_ref > 1e-3, "the reference flies: {fl_ref}");
    // measured: flight 0.02238 s against 0.02235 s (3e-5 s, under two steps), the landing
    // force 6.4e-5, the deflection history 1.2e-5 of its peak (Newmark's second order at
    // Δt = 2e-5 s, first order over the take-off and landing steps)
    assert!((fl - fl_ref).abs() < 2e-4, "{fl} vs {fl_ref}");
    assert!(rel(fmax, fmax_ref) < 6e-4, "{fmax} vs {fmax_ref}");
    assert!(hist / wmax_ref < 1.2e-4, "{hist}");
    // the rigid model pulls the wheel down into the dip: tension at the wheel
    let rigid = run(sprung(json!({"model": "rigid"}), dt, true)).summary;
    assert!(rigid.min_contact_force_n < 0.0);
}

#[test]
fn the_contact_passage_converges_at_second_order_away_from_contact_loss() {
    // a shallow dip (no loss of contact): the histories of the mid-span deflection and of the
    // contact force at Δt and Δt/2 against Δt/8, at the instants common to all
    let hist = |dt: f64| {
        let mut c = sprung(
            json!({"model": "hertz", "hertz_coefficient_n_m1_5": CH}),
            dt,
            true,
        );
        c["track"]["defects"]["depth_m"] = json!(2e-4);
        let o = run(c);
        assert!(!o.summary.contact_loss);
        (
            column(&o, "midspan_deflection_m"),
            column(&o, "wheel1_contact_n"),
        )
    };
    let dt = 2e-4;
    let fine = hist(dt / 8.0);
    let err = |k: usize| {
        let (w, f) = hist(dt / k as f64);
        let stride = 8 / k;
        let e = |a: &[f64], b: &[f64]| {
            let peak = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            a.iter()
                .enumerate()
                .take(a.len() - 1)
                .map(|(i, x)| (x - b[i * stride]).abs())
                .fold(0.0f64, f64::max)
                / peak
        };
        (e(&w, &fine.0), e(&f, &fine.1))
    };
    let (e1, e2) = (err(1), err(2));
    let order = ((e1.0 / e2.0).log2(), (e1.1 / e2.1).log2());
    println!("Δt = 2e-4 / 1e-4 s: deflection {:.2e} / {:.2e}, contact force {:.2e} / {:.2e}: orders {:.2} {:.2}", e1.0, e2.0, e1.1, e2.1, order.0, order.1);
    // measured: orders 2.10 and 2.13 (against Δt/8)
    assert!(order.0 > 1.7 && order.1 > 1.7, "{order:?}");
}

/// Two orders of convergence and the change they end with.
pub(crate) type Orders = (f64, f64, f64);

/// The orders of convergence in Δt of the contact force of passages at Δt, Δt/2, Δt/4, Δt/8
/// (`outs`, with their histories), in three windows of the coarse run's instants: before the
/// first loss of contact of the finest run (to 5 ms before it), around the flights (to 20 ms
/// after the last instant off the rail) and after them. Per window: the
/// two orders log₂(d₁/d₂), log₂(d₂/d₃) of the largest changes d_i between runs i and i + 1 (over
/// the finest run's largest force), and d₃; then the first and last instant off the rail.
pub(crate) fn orders_around_a_flight(outs: &[Outcome]) -> ([Orders; 3], (f64, f64)) {
    assert_eq!(outs.len(), 4);
    let t = column(&outs[0], "t_s");
    let force: Vec<Vec<f64>> = outs.iter().map(|o| column(o, "wheel1_contact_n")).collect();
    // the instants without contact on the finest run, at the coarse instants (its every 8th row)
    let lost: Vec<usize> = (0..t.len())
        .filter(|&r| force[3].get(8 * r).is_some_and(|&f| f <= 0.0))
        .collect();
    let (first, last) = (lost[0], *lost.last().expect("a flight"));
    let window = |r: usize| {
        if t[r] + 5e-3 < t[first] {
            0
        } else if t[r] <= t[last] + 20e-3 {
            1
        } else {
            2
        }
    };
    let scale = force[3].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = |i: usize, w: usize| {
        let step = 1 << i;
        (0..t.len() - 1)
            .filter(|&r| window(r) == w)
            .map(|r| (force[i][r * step] - force[i + 1][2 * r * step]).abs())
            .fold(0.0f64, f64::max)
            / scale
    };
    let order = |w: usize| {
        let (d1, d2, d3) = (diff(0, w), diff(1, w), diff(2, w));
        ((d1 / d2).log2(), (d2 / d3).log2(), d3)
    };
    ([order(0), order(1), order(2)], (t[first], t[last]))
}

#[test]
fn the_contact_passage_converges_at_second_order_through_a_flight() {
    // a sprung mass at 30 m/s on the rigid rail, Hertz contact; a dip of 3 mm over 0.3 m 8 m
    // into the span (v² r″ ≈ 590 m/s² ≫ g): the wheel leaves the rail, lands, and hops again
    // until its bounces die out. The steps do not end where the contact opens or closes:
    // F = C_H δ^{3/2} is continuous with its slope at δ = 0, so a step across the instant
    // keeps a local error of O(Δt^{5/2})
    let outs: Vec<Outcome> = [1e-4, 5e-5, 2.5e-5, 1.25e-5]
        .iter()
        .map(|&dt| {
            run(json!({"speed_m_s": 30.0, "contact": {"model": "hertz"},
                "bridge": {"span_m": 20.0, "modes": 2},
                "vehicle": {"model": "sprung_mass", "mass_kg": 20000.0, "stiffness_n_m": 2.0e6,
                            "damping_n_s_m": 4.0e4, "unsprung_mass_kg": 1500.0},
                "track": {"defects": {"depth_m": 3e-3, "length_m": 0.3, "first_m": 8.0, "count": 1}},
                "solver": {"dt_s": dt}}))
        })
        .collect();
    assert!(outs.iter().all(|o| o.summary.contact_loss));
    let ([before, around, after], (t0, t1)) = orders_around_a_flight(&outs);
    println!(
        "rigid rail, contact force in Δt, orders (change at the finest pair): before the loss {:.2}, {:.2} ({:.1e}); around the flights {:.2}, {:.2} ({:.1e}); after them {:.2}, {:.2} ({:.1e}); off the rail between {t0:.4} and {t1:.4} s",
        before.0, before.1, before.2, around.0, around.1, around.2, after.0, after.1, after.2
    );
    // measured: before 2.00, 2.00 (2.3e-10 of the peak force); around 1.83, 2.06 (1.1e-3);
    // after 1.79, 1.97 (5.6e-4); off the rail between 0.2675 and 0.5242 s (several hops)
    for (what, o) in [("before", before), ("around", around), ("after", after)] {
        assert!(o.0 > 1.6 && o.1 > 1.8, "{what}: {o:?}");
    }
}

#[test]
fn contact_settings_that_cannot_apply_are_refused() {
    let err = |v: Value| {
        let case: Case = serde_json::from_value(v).unwrap();
        case.resolve().unwrap_err().to_string()
    };
    // moving forces have no wheel to press on the rail
    let e = err(json!({"vehicle": {"train": "HSLM-A1"}, "contact": {"model": "hertz"}}));
    assert!(
        e.contains("contact.model") && e.contains("moving forces"),
        "{e}"
    );
    // a field of another law, C_H twice, a radius out of range
    let e = err(json!({"contact": {"model": "hertz", "stiffness_n_m": 1e9}}));
    assert!(e.contains("contact.stiffness_n_m"), "{e}");
    let e = err(json!({"contact": {"model": "hertz", "wheel_radius_m": 0.46,
        "hertz_coefficient_n_m1_5": 9e10}}));
    assert!(e.contains("contact.wheel_radius_m"), "{e}");
    let e = err(json!({"contact": {"model": "hertz", "wheel_radius_m": 5.0}}));
    assert!(
        e.contains("contact.wheel_radius_m") && e.contains("5"),
        "{e}"
    );
    let e = err(json!({"contact": {"model": "rigid", "wheel_radius_m": 0.46}}));
    assert!(
        e.contains("contact.wheel_radius_m") && e.contains("rigid"),
        "{e}"
    );
}

#[test]
fn the_hertz_coefficient_of_a_wheel_radius_is_that_of_the_formula() {
    // G = 4.57 R^−0.149 × 10⁻⁸ m/N^⅔, C_H = G^−3/2; at R = 0.46 m and a 100 kN wheel load the
    // tangent 1.5 C_H^⅔ R^⅓ lies in the 1.0–1.5e9 N/m usually quoted for the linearised
    // contact (a plausibility check of the recalled formula, not a second source)
    let ch = tbi_solver::params::hertz_coefficient_of_radius(0.46);
    let g: f64 = 4.57 * 0.46f64.powf(-0.149) * 1e-8;
    assert!((ch - g.powf(-1.5)).abs() < 1e-6 * ch);
    let kt = tbi_solver::model::contact::hertz_tangent_n_m(ch, 100e3);
    println!("C_H(0.46 m) = {ch:.4e} N/m^1.5, tangent at 100 kN {kt:.3e} N/m");
    assert!((1.0e9..=1.6e9).contains(&kt), "{kt}");
}

/// The contact force of a quarter car (the sprung mass over its wheel) rolling on a rigid
/// smooth rail with a fresh flat on the wheel, by RK4 at step h over `duration` s: the peak
/// contact force. The wheel centre's path over the flat: pivoting on the flat's edge nearer
/// the rail, it is lowered by R (1 − cos(α − |ψ|)) for |ψ| < α = asin(l/2R), ψ the contact
/// point's angle from the flat's centre.
fn rk4_flat(static_load: f64, v: f64, length: f64, phase: f64, h: f64, duration: f64) -> f64 {
    let r = 0.46;
    let alpha = (0.5 * length / r).asin();
    let drop = |s: f64| {
        let tau = std::f64::consts::TAU;
        let psi = (s / r + phase + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI;
        if psi.abs() < alpha {
            r * (1.0 - (alpha - psi.abs()).cos())
        } else {
            0.0
        }
    };
    let d0 = (static_load / CH).powf(2.0 / 3.0);
    let force = |t: f64, s: &[f64; 4]| {
        let delta = d0 + s[2] - drop(v * t);
        if delta > 0.0 {
            CH * delta.powf(1.5)
        } else {
            0.0
        }
    };
    // [z_b, ż_b, z_w, ż_w]
    let rate = |t: f64, s: &[f64; 4]| -> [f64; 4] {
        let susp = K1 * (s[0] - s[2]) + C1 * (s[1] - s[3]);
        [
            s[1],
            -susp / BODY,
            s[3],
            (susp + static_load - force(t, s)) / WHEEL,
        ]
    };
    let mut s = [0.0; 4];
    let mut peak = 0.0f64;
    let steps = (duration / h) as usize;
    for i in 0..steps {
        let t = i as f64 * h;
        let add = |a: &[f64; 4], b: &[f64; 4], k: f64| std::array::from_fn(|j| a[j] + k * b[j]);
        let k1 = rate(t, &s);
        let k2 = rate(t + 0.5 * h, &add(&s, &k1, 0.5 * h));
        let k3 = rate(t + 0.5 * h, &add(&s, &k2, 0.5 * h));
        let k4 = rate(t + h, &add(&s, &k3, h));
        s = std::array::from_fn(|j| s[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
        peak = peak.max(force(t + h, &s));
    }
    peak
}

#[test]
fn a_wheel_flat_hammers_the_rail_as_runge_kutta_says() {
    // a 50 mm fresh flat at 10, 20, 30 m/s over a 20 m lead-in (rigid smooth rail before the
    // bridge): the largest contact force there against RK4 of the same quarter car
    let length = 0.05;
    // Δt = 2e-6 s: at 20 m/s the peak is the landing after a flight, and Δt = 1e-5 s puts it
    // 12.5 % high (1e-4 at 10 and 30 m/s, where it is the first blow)
    let dt = 2e-6;
    for v in [10.0, 20.0, 30.0] {
        let o = run(json!({
            "speed_m_s": v,
            "bridge": {"span_m": L, "first_frequency_hz": F1, "mass_per_length_kg_m": MASS_PER_M,
                       "damping_ratio": ZETA, "modes": 1},
            "vehicle": {"model": "sprung_mass", "mass_kg": BODY, "stiffness_n_m": K1,
                        "damping_n_s_m": C1, "unsprung_mass_kg": WHEEL},
            "track": {"lead_in_m": 20.0},
            "solver": {"dt_s": dt},
            "contact": {"model": "hertz", "hertz_coefficient_n_m1_5": CH, "wheel_radius_m": 0.46,
                        "wheel_defects": [{"type": "flat", "car": 1, "wheelset": 1,
                                           "length_m": length, "phase_deg": 90.0}]},
        }));
        let r = o.summary.static_axle_loads_n[0];
        let (t, f) = (column(&o, "t_s"), column(&o, "wheel1_contact_n"));
        let lead = 20.0 / v;
        let peak = t
            .iter()
            .zip(&f)
            .filter(|(t, _)| **t < -1e-9)
            .fold(0.0f64, |m, (_, f)| m.max(*f));
        let reference = rk4_flat(r, v, length, 90f64.to_radians(), 1e-6, lead);
        println!(
            "v = {v} m/s: peak contact force {:.3} × static (RK4 {:.3}), {:.2e} apart",
            peak / r,
            reference / r,
            rel(peak, reference)
        );
        assert!(peak > 1.2 * r, "the flat hits: {}", peak / r);
        // measured 1.3e-4 at most (20 m/s)
        assert!(rel(peak, reference) < 1.5e-3, "{v}: {peak} vs {reference}");
    }
}

#[test]
fn wheel_defect_paths_and_bad_defects() {
    use tbi_solver::params::{WheelDefect, WheelDefectKind};
    let r = 0.46;
    let d = |kind| WheelDefect {
        unit: 0,
        axle: 0,
        radius_m: r,
        phase_rad: 0.0,
        kind,
    };
    let rev = std::f64::consts::TAU * r;
    // a fresh 50 mm flat: the chord's depth R(1 − cos α) ≈ l²/8R at its centre, nothing a
    // quarter turn away, the same one revolution on
    let fresh = d(WheelDefectKind::FreshFlat { length_m: 0.05 });
    let depth = r * (1.0 - (0.025f64 / r).asin().cos());
    assert!((fresh.drop_m(0.0) - depth).abs() < 1e-15);
    assert!((depth - 0.05 * 0.05 / (8.0 * r)).abs() < 1e-3 * depth);
    assert_eq!(fresh.drop_m(0.25 * rev), 0.0);
    assert!((fresh.drop_m(rev) - depth).abs() < 1e-12);
    // a rounded flat: l²/16R at its centre; a polygon: −a cos(nθ)
    let rounded = d(WheelDefectKind::RoundedFlat { length_m: 0.05 });
    assert!((rounded.drop_m(0.0) - 0.05 * 0.05 / (16.0 * r)).abs() < 1e-15);
    let poly = d(WheelDefectKind::Polygon {
        order: 3,
        amplitude_m: 1e-4,
    });
    assert!((poly.drop_m(rev / 6.0) - 1e-4).abs() < 1e-15);
    // bad defects name the field
    let err = |defects: Value, model: &str| {
        let case: Case = serde_json::from_value(json!({
            "vehicle": {"model": "car10", "cars": 2},
            "contact": {"model": model, "wheel_defects": defects}
        }))
        .unwrap();
        case.resolve().unwrap_err().to_string()
    };
    let flat = |car: usize, wheelset: usize| json!([{"type": "flat", "car": car, "wheelset": wheelset, "length_m": 0.05}]);
    let e = err(flat(3, 1), "hertz");
    assert!(
        e.contains("contact.wheel_defects[0].car") && e.contains("1 … 2"),
        "{e}"
    );
    let e = err(flat(1, 5), "hertz");
    assert!(
        e.contains("contact.wheel_defects[0].wheelset") && e.contains("1 … 4"),
        "{e}"
    );
    let e = err(flat(1, 1), "rigid");
    assert!(
        e.contains("contact.wheel_defects") && e.contains("hertz"),
        "{e}"
    );
    let e = err(
        json!([{"type": "polygon", "car": 1, "wheelset": 1, "order": 0, "amplitude_m": 1e-4}]),
        "linear",
    );
    assert!(e.contains("contact.wheel_defects[0].order"), "{e}");
    let e = err(
        json!([{"type": "flat", "car": 2, "wheelset": 3, "length_m": 0.05, "wheel_radius_m": 3.0}]),
        "hertz",
    );
    assert!(e.contains("contact.wheel_defects[0].wheel_radius_m"), "{e}");
    // a wheel's own radius: the flat's depth follows it
    let case: Case = serde_json::from_value(json!({
        "vehicle": {"model": "car10", "cars": 2},
        "contact": {"model": "hertz", "wheel_defects": [
            {"type": "flat", "car": 2, "wheelset": 3, "length_m": 0.05, "wheel_radius_m": 0.40},
            {"type": "flat", "car": 1, "wheelset": 1, "length_m": 0.05}]}
    }))
    .unwrap();
    let p = case.resolve().unwrap();
    assert_eq!(
        (p.wheel_defects[0].radius_m, p.wheel_defects[1].radius_m),
        (0.40, 0.46)
    );
    assert_eq!((p.wheel_defects[0].unit, p.wheel_defects[0].axle), (1, 2));
}

#[test]
fn hertz_at_small_amplitude_is_the_linear_contact_with_its_tangent() {
    // the dynamic part of the largest contact force over a shallow dip, Hertz against the
    // linear law with the default stiffness (the Hertz tangent at the static load): the gap
    // comes from the curvature of the Hertz law, so it vanishes with the dip
    let dynamic = |model: &str, depth: f64| {
        let mut c = sprung(
            json!({"model": model, "hertz_coefficient_n_m1_5": CH}),
            1e-4,
            true,
        );
        c["track"]["defects"]["depth_m"] = json!(depth);
        let s = run(c).summary;
        s.max_contact_force_n - s.static_axle_loads_n[0]
    };
    let gap = |depth: f64| rel(dynamic("hertz", depth), dynamic("linear", depth));
    let (a, b) = (gap(1e-4), gap(1e-5));
    println!("Hertz against its tangent: {a:.2e} at 0.1 mm, {b:.2e} at 0.01 mm");
    // measured 2.2e-2 at 0.1 mm, 3.4e-4 at 0.01 mm
    assert!(b < a / 5.0 && b < 3.4e-3, "{a} {b}");
}
