//! The track layer (`track.structure`) against references written here: the static deflection
//! of a rail on discrete seats against the continuous Winkler beam, the share of an axle load
//! the seat under it carries, a constant load moving along the track against the steady state
//! of a beam on an elastic foundation, a train at rest, convergence in Δt and bad input.
//!
//! `cargo test --release -p tbi-solver --test solver track_layer -- --nocapture` prints the
//! measured numbers.

use serde_json::{json, Value};
use tbi_solver::params::TrackStructureParams;
use tbi_solver::solve::track::static_track_deflection;
use tbi_solver::track_layer::TrackLayer;
use tbi_solver::{simulate_with, Case, Options, Outcome};

fn params(v: Value) -> tbi_solver::Params {
    let case: Case = serde_json::from_value(v).expect("a valid case");
    case.resolve().expect("valid parameters")
}

fn structure(s: Value) -> TrackStructureParams {
    params(json!({"contact": {"model": "hertz"}, "track": {"structure": s}}))
        .track
        .structure
        .expect("a track structure")
}

fn run(v: Value, dt: f64) -> Outcome {
    let mut v = v;
    if v.get("solver").is_none() {
        v["solver"] = json!({});
    }
    v["solver"]["dt_s"] = json!(dt);
    simulate_with(
        &params(v),
        &Options {
            history: true,
            ..Default::default()
        },
    )
    .expect("the passage runs")
}

/// The seat stiffness of `p`: pad, ballast and subgrade in series.
fn seat_stiffness(p: &TrackStructureParams) -> f64 {
    let mut flex = 1.0 / p.pad.stiffness_n_m + 1.0 / p.subgrade.stiffness_n_m;
    if let Some((_, b)) = p.ballast {
        flex += 1.0 / b.stiffness_n_m;
    }
    1.0 / flex
}

/// w(x) of an infinite Euler–Bernoulli beam on a Winkler foundation k \[N/m²\] under P at 0.
fn winkler(p: f64, k: f64, ei: f64, x: f64) -> f64 {
    let beta = (k / (4.0 * ei)).powf(0.25);
    let bx = beta * x.abs();
    p * beta / (2.0 * k) * (-bx).exp() * (bx.cos() + bx.sin())
}

#[test]
fn a_static_axle_load_on_discrete_seats_is_the_winkler_beam_to_the_seat_spacing() {
    let p = structure(json!({}));
    let layer = TrackLayer::new(&p, None);
    let a = p.sleeper_spacing_m;
    let k = seat_stiffness(&p) / a;
    let ei = p.rail_bending_stiffness_n_m2;
    let beta = (k / (4.0 * ei)).powf(0.25);
    let load = 100e3;
    let w0 = winkler(load, k, ei, 0.0);
    // the load over a seat (x = 0 is one) and midway between two
    let on = static_track_deflection(&layer, &[(0.0, load)]);
    let mid = static_track_deflection(&layer, &[(0.5 * a, load)]);
    let w_on = layer.rail_at(&on, 0.0);
    let w_mid = layer.rail_at(&mid, 0.5 * a);
    println!(
        "Winkler: βa = {:.3}, w0 = {:.4e} m; over a seat {:+.2e}, midway {:+.2e}",
        beta * a,
        w0,
        w_on / w0 - 1.0,
        w_mid / w0 - 1.0
    );
    // discrete seats: stiffer over a seat, softer midway, the continuous beam between
    assert!(w_on < w0 && w0 < w_mid);
    // measured −2.0e-3 and +3.8e-3 at βa = 0.69 (the default track)
    assert!((w_on / w0 - 1.0).abs() < 6e-3 && (w_mid / w0 - 1.0).abs() < 1.2e-2);
    // the same foundation modulus on seats four times closer: the difference shrinks
    let fine = TrackStructureParams {
        sleeper_spacing_m: a / 4.0,
        pad: tbi_solver::params::Layer {
            stiffness_n_m: p.pad.stiffness_n_m / 4.0,
            ..p.pad
        },
        ballast: p.ballast.map(|(m, b)| {
            (
                m,
                tbi_solver::params::Layer {
                    stiffness_n_m: b.stiffness_n_m / 4.0,
                    ..b
                },
            )
        }),
        subgrade: tbi_solver::params::Layer {
            stiffness_n_m: p.subgrade.stiffness_n_m / 4.0,
            ..p.subgrade
        },
        ..p
    };
    let lf = TrackLayer::new(&fine, None);
    let on_f = static_track_deflection(&lf, &[(0.0, load)]);
    let mid_f = static_track_deflection(&lf, &[(0.125 * a, load)]);
    let (e_on, e_mid) = (
        lf.rail_at(&on_f, 0.0) / w0 - 1.0,
        lf.rail_at(&mid_f, 0.125 * a) / w0 - 1.0,
    );
    println!("  seats at a/4: over a seat {e_on:+.2e}, midway {e_mid:+.2e}");
    // as (βa)⁴: 1/256 of the difference at a (measured 1/322 and 1/300)
    assert!(e_on.abs() < (w_on / w0 - 1.0).abs() / 150.0);
    assert!(e_mid.abs() < (w_mid / w0 - 1.0).abs() / 150.0);
    // the deflection line at the seats against the continuous one
    let mut worst = 0.0f64;
    for i in 1..=8 {
        let x = i as f64 * a;
        worst = worst.max((layer.rail_at(&on, x) - winkler(load, k, ei, x)).abs() / w0);
    }
    println!("  deflection line 0.6–4.8 m: within {worst:.1e} of w0");
    // measured 9.4e-4
    assert!(worst < 5e-3, "{worst}");
    // the seats carry the load: their forces sum to it (equilibrium), and the seat under the
    // load carries βa/2 of it on the continuous beam
    let mut total = 0.0;
    let mut under = 0.0;
    let zero = vec![0.0; layer.dofs()];
    layer.seat_forces(
        &on,
        &zero,
        |_| (0.0, 0.0),
        |si, pad, _| {
            total += pad;
            if layer.seats[si].x_m.abs() < 1e-9 {
                under = pad;
            }
        },
    );
    let share = under / load;
    println!(
        "  seat share {share:.3} (continuous βa/2 = {:.3}); seat forces sum to {:.1e} off",
        beta * a / 2.0,
        total / load - 1.0
    );
    // measured 3.2e-14 and 0.345 against 0.346 (3e-3)
    assert!((total / load - 1.0).abs() < 1e-12);
    assert!((share - beta * a / 2.0).abs() < 1e-2 * share, "{share}");
}

/// w(0) under a load P moving at v on an infinite beam (EI, m) on a Kelvin foundation (k, c
/// per metre), in its steady state: (P/π) ∫₀^∞ D/(D² + E²) dκ, D = EIκ⁴ − m v² κ² + k,
/// E = c v κ, by Simpson's rule to κ = 60 β and the tail ∫ dκ/(EI κ⁴) beyond.
fn moving_load_steady_state(p: f64, ei: f64, m: f64, k: f64, c: f64, v: f64) -> f64 {
    let beta = (k / (4.0 * ei)).powf(0.25);
    let top = 60.0 * beta;
    let n = 60_000;
    let h = top / n as f64;
    let f = |x: f64| {
        let d = ei * x.powi(4) - m * v * v * x * x + k;
        let e = c * v * x;
        d / (d * d + e * e)
    };
    let mut s = f(0.0) + f(top);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    p / std::f64::consts::PI * (s * h / 3.0 + 1.0 / (3.0 * ei * top.powi(3)))
}

/// The mean and the swing (max − min) of the rail's deflection under a constant load moving
/// at `frac` of the critical speed on seats every `a`, from 35 m after the start over 25
/// spacings, with the steady state of the continuous beam on the same foundation.
fn moving_load(a: f64, frac: f64) -> (f64, f64, f64) {
    // rail pads to a rigid base through a light sleeper: a Kelvin foundation (k, c per metre)
    let (kp, cp) = (1.3e8 * a / 0.6, 5.0e4 * a / 0.6);
    let s = json!({"model": "slab", "pad": {"stiffness_n_m": kp, "damping_n_s_m": cp},
        "sleeper": {"mass_kg": 1.0, "spacing_m": a},
        "subgrade": {"stiffness_n_m": 1e13, "damping_n_s_m": 0.0},
        "deck_layer": {"stiffness_n_m": 1e13, "damping_n_s_m": 0.0}});
    let p = structure(s.clone());
    let (ei, m) = (p.rail_bending_stiffness_n_m2, p.rail_mass_per_length_kg_m);
    let k = seat_stiffness(&p) / a;
    let c = cp / a;
    let v = frac * (4.0 * k * ei / (m * m)).powf(0.25);
    let mass = 10_000.0;
    let w_ss = moving_load_steady_state(mass * 9.81, ei, m, k, c, v);
    let case = json!({"speed_m_s": v,
        // a short stiff bridge ahead (never reached in the window)
        "bridge": {"span_m": 5.0, "first_frequency_hz": 80.0, "mass_per_length_kg_m": 1e5,
                   "modes": 1},
        // a constant force: a heavy body on a soft spring over a 1 kg wheel
        "vehicle": {"model": "sprung_mass", "mass_kg": mass - 1.0, "stiffness_n_m": 1e5,
                    "damping_n_s_m": 0.0, "unsprung_mass_kg": 1.0},
        "contact": {"model": "linear", "stiffness_n_m": 1e9},
        "track": {"lead_in_m": 60.0, "structure": s},
        "solver": {"dt_s": 0.02 * a / v}});
    let o = simulate_with(
        &params(case),
        &Options {
            history: true,
            ..Default::default()
        },
    )
    .expect("runs");
    let h = o.history.expect("a history");
    let (t, w) = (
        h.column("t_s").expect("t"),
        h.column("wheel1_rail_deflection_m").expect("rail"),
    );
    let under: Vec<f64> = t
        .iter()
        .zip(&w)
        .filter(|(t, _)| (-25.0..-25.0 + 25.0 * a).contains(&(v * **t)))
        .map(|(_, w)| *w)
        .collect();
    let mean = under.iter().sum::<f64>() / under.len() as f64;
    let swing = under.iter().fold(f64::NEG_INFINITY, |m, w| m.max(*w))
        - under.iter().fold(f64::INFINITY, |m, w| m.min(*w));
    (mean, swing, w_ss)
}

#[test]
fn a_load_moving_along_the_track_reaches_the_steady_state_of_the_beam_on_a_foundation() {
    // (seat spacing, fraction of the critical speed, allowed |mean/steady − 1|): measured
    // +1.04e-3, +1.15e-3, +1.43e-3 on seats every 0.6 m (the seats' stiffening, with a swing
    // of 1.0–1.8 % as the load passes them) and −4.8e-5 on seats every 0.15 m (swing 5.5e-5)
    for (a, frac, tol) in [
        (0.6, 0.1, 3e-3),
        (0.6, 0.3, 3e-3),
        (0.6, 0.5, 3e-3),
        (0.15, 0.5, 2.5e-4),
    ] {
        let (mean, swing, w_ss) = moving_load(a, frac);
        println!(
            "moving load, seats every {a} m, v = {frac} v_cr: mean under the load {mean:.5e} m, \
             steady state {w_ss:.5e} m: {:+.2e}; swing {:.1e} of it",
            mean / w_ss - 1.0,
            swing / w_ss
        );
        assert!(
            (mean / w_ss - 1.0).abs() < tol,
            "{a} {frac}: {mean} vs {w_ss}"
        );
    }
}

#[test]
fn a_train_at_rest_on_the_track_stays_at_rest() {
    // the paper's five cars with Hertz contact on the default ballasted track, held at
    // (almost) zero speed for 0.3 s: the contact forces stay the static loads and the rail
    // under the wheels its static deflection
    let p = params(json!({"speed_m_s": 20.0, "contact": {"model": "hertz"},
        "bridge": {"modes": 4}, "track": {"structure": {}}}));
    let mut model = tbi_solver::Model::new(&p);
    model.speed_m_s = 1e-12;
    model.t_end_s = 0.3;
    model.events_s.clear();
    let o = tbi_solver::simulate_model(&model, true, tbi_solver::Method::Structured).expect("runs");
    let h = o.history.expect("a history");
    let loads = &o.summary.static_axle_loads_n;
    let (mut force, mut rail, mut body) = (0.0f64, 0.0f64, 0.0f64);
    for (w, &load) in loads.iter().enumerate().take(4) {
        let f = h
            .column(&format!("wheel{}_contact_n", w + 1))
            .expect("force");
        let r = h
            .column(&format!("wheel{}_rail_deflection_m", w + 1))
            .expect("rail");
        for (fi, ri) in f.iter().zip(&r) {
            force = force.max((fi - load).abs() / load);
            rail = rail.max((ri - r[0]).abs() / r[0]);
        }
    }
    let z = h.column("car1_z_m").expect("body");
    for zi in &z {
        body = body.max((zi - z[0]).abs() / z[0].abs());
    }
    println!(
        "at rest on the track: forces within {force:.1e} of the static loads, rail {rail:.1e} \
         and body {body:.1e} of their static displacements ({:.3e} m, {:.3e} m)",
        h.column("wheel1_rail_deflection_m").unwrap()[0],
        z[0]
    );
    // measured 3.0e-14, 4.8e-14 and 0
    assert!(
        force < 1e-12 && rail < 1e-12 && body < 1e-12,
        "{force} {rail} {body}"
    );
}

#[test]
fn the_track_passage_converges_at_second_order_in_the_time_step() {
    // one car at 60 m/s over a 20 m span on the default ballasted track, Hertz contact (the
    // wheels stay on the rail): the histories at the coarsest step's instants
    let case = json!({"speed_m_s": 60.0, "contact": {"model": "hertz"},
        "bridge": {"span_m": 20.0, "modes": 4},
        "vehicle": {"cars": 1}, "track": {"structure": {}}});
    let dts = [1e-4, 5e-5, 2.5e-5, 1.25e-5];
    let runs: Vec<tbi_solver::History> = dts
        .iter()
        .map(|&dt| run(case.clone(), dt).history.expect("a history"))
        .collect();
    let mut line = String::new();
    for name in [
        "midspan_deflection_m",
        "wheel1_contact_n",
        "wheel1_rail_deflection_m",
    ] {
        let cols: Vec<Vec<f64>> = runs.iter().map(|h| h.column(name).expect(name)).collect();
        let scale = cols[3].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        // the largest difference between successive steps at the coarse instants
        let diff = |i: usize| {
            let step = 1 << i;
            (0..cols[0].len() - 1)
                .map(|r| (cols[i][r * step] - cols[i + 1][2 * r * step]).abs())
                .fold(0.0f64, f64::max)
                / scale
        };
        let (d1, d2, d3) = (diff(0), diff(1), diff(2));
        let (o1, o2) = ((d1 / d2).log2(), (d2 / d3).log2());
        line += &format!(" {name}: orders {o1:.2}, {o2:.2} (changes {d1:.1e} … {d3:.1e});");
        // measured 2.00, 2.00; 1.81, 1.93; 1.81, 1.94
        assert!(o1 > 1.7 && o2 > 1.85, "{name}: {d1} {d2} {d3}");
    }
    println!("track passage in Δt:{line}");
}

#[test]
fn track_settings_that_cannot_apply_are_refused() {
    let err = |v: Value| {
        let case: Case = serde_json::from_value(v).unwrap();
        case.resolve().unwrap_err().to_string()
    };
    let hz = |s: Value| json!({"contact": {"model": "hertz"}, "track": {"structure": s}});
    // a rigid contact glues the wheel to a rail that moves under it
    let e = err(json!({"track": {"structure": {}}}));
    assert!(
        e.contains("track.structure") && e.contains("contact.model"),
        "{e}"
    );
    let e = err(hz(json!({"pad": {"stiffness_n_m": -1e8}})));
    assert!(
        e.contains("track.structure.pad.stiffness_n_m") && e.contains("-100000000"),
        "{e}"
    );
    let e = err(hz(json!({"ballast": {"damping_n_s_m": -1.0}})));
    assert!(e.contains("track.structure.ballast.damping_n_s_m"), "{e}");
    let e = err(hz(json!({"model": "slab", "ballast": {"mass_kg": 500.0}})));
    assert!(
        e.contains("track.structure.ballast") && e.contains("slab"),
        "{e}"
    );
    let e = err(json!({"contact": {"model": "hertz"},
        "track": {"lead_in_m": 5.0, "structure": {}}}));
    assert!(e.contains("track.lead_in_m") && e.contains(">= 10"), "{e}");
    let e = err(hz(json!({"approach_m": 1e5})));
    assert!(
        e.contains("track.structure.approach_m") && e.contains("5000"),
        "{e}"
    );
    let e = err(hz(json!({"sleeper": {"spacing_m": 5.0}})));
    assert!(e.contains("track.structure.sleeper.spacing_m"), "{e}");
    // the five cars (116 m) start 10 m before the bridge and every wheel stays 15 m from a
    // rail end: 60 m of track is too short
    let e = err(hz(json!({"approach_m": 60.0})));
    assert!(
        e.contains("track.structure.approach_m") && e.contains(">= 141.0"),
        "{e}"
    );
    let unknown = serde_json::from_value::<Case>(
        json!({"contact": {"model": "hertz"}, "track": {"structure": {"rail": {"mass": 60.0}}}}),
    )
    .unwrap_err()
    .to_string();
    assert!(unknown.contains("unknown field `mass`"), "{unknown}");
}

#[test]
fn the_rail_ends_are_far_enough_not_to_matter() {
    // one car at 70 m/s over a 20 m span: the default approach (every wheel 15 m from a free
    // rail end) against 30 m more on each side
    let case = |extra: f64| {
        let base = json!({"speed_m_s": 70.0, "contact": {"model": "hertz"},
            "bridge": {"span_m": 20.0, "modes": 4}, "vehicle": {"cars": 1},
            "track": {"structure": {}}});
        let need = params(base.clone()).track.structure.unwrap().approach_m;
        let mut c = base;
        c["track"]["structure"]["approach_m"] = json!(need + extra);
        run(c, 1e-4).summary
    };
    let (near, far) = (case(0.0), case(30.0));
    let t = |s: &tbi_solver::Summary| s.track.unwrap();
    let pairs = [
        (near.max_midspan_deflection_m, far.max_midspan_deflection_m),
        (near.max_deck_accel_m_s2, far.max_deck_accel_m_s2),
        (near.max_contact_force_n, far.max_contact_force_n),
        (near.min_contact_force_n, far.min_contact_force_n),
        (
            t(&near).max_rail_seat_force_n,
            t(&far).max_rail_seat_force_n,
        ),
        (t(&near).max_ballast_force_n, t(&far).max_ballast_force_n),
    ];
    let worst = pairs
        .iter()
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / b.abs()));
    println!("rail ends 15 m from the wheels against 45 m: every peak within {worst:.1e}");
    // measured 2.6e-6 (the largest seat force; the deck deflection 1.7e-13)
    assert!(worst < 2e-5, "{pairs:?}");
}

#[test]
fn the_default_track_is_zhai_2004_as_two_transcriptions_give_it() {
    // Zhai, Wang & Lin (2004), per rail (per rail seat, per half sleeper), as read in TTB-2D
    // (`TrackProp_Zhai_et_al_NoBallastOnBridge.m`) and in its Python port
    // (`ttb2d/track_properties.py`): (E, I, m_r, k_p, c_p, m_s, m_b, k_b, c_b, k_f, c_f, slab
    // deck k, c)
    let ttb2d = [
        2.059e11, 3.217e-5, 60.64, 6.5e7, 7.5e4, 125.5, 531.4, 137.75e6, 5.88e4, 77.5e6, 3.115e4,
        120e6, 60e4,
    ];
    let python_port = [
        2.059e11, 3.217e-5, 60.64, 6.5e7, 7.5e4, 125.5, 531.4, 137.75e6, 5.88e4, 77.5e6, 3.115e4,
        120e6, 60e4,
    ];
    assert_eq!(ttb2d, python_port);
    let [e, i, mr, kp, cp, ms, mb, kb, cb, kf, cf, kd, cd] = ttb2d;
    let p = structure(json!({}));
    // the one rail line of the 2-D model carries the axle: every value twice the per-rail one
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs();
    assert!(close(p.rail_bending_stiffness_n_m2, 2.0 * e * i));
    assert!(close(p.rail_mass_per_length_kg_m, 2.0 * mr));
    assert!(close(p.pad.stiffness_n_m, 2.0 * kp) && close(p.pad.damping_n_s_m, 2.0 * cp));
    assert!(close(p.sleeper_mass_kg, 2.0 * ms) && close(p.sleeper_spacing_m, 0.6));
    let (m, b) = p.ballast.expect("ballasted by default");
    assert!(
        close(m, 2.0 * mb) && close(b.stiffness_n_m, 2.0 * kb) && close(b.damping_n_s_m, 2.0 * cb)
    );
    assert!(close(p.subgrade.stiffness_n_m, 2.0 * kf) && close(p.subgrade.damping_n_s_m, 2.0 * cf));
    assert_eq!(p.deck_layer, p.subgrade);
    let slab = structure(json!({"model": "slab"}));
    assert!(slab.ballast.is_none());
    assert!(
        close(slab.deck_layer.stiffness_n_m, 2.0 * kd)
            && close(slab.deck_layer.damping_n_s_m, 2.0 * cd)
    );
}

#[test]
fn moments_shears_and_reactions_under_a_track_are_those_of_the_seat_loads() {
    // a sprung mass crawling at 2 m/s over a stiff 20 m span on the default ballasted track:
    // the deck carries the seats' forces, so the mid-span moment's peak is that of the static
    // seat loads of the rail under the wheel (a rail on the same seats on rigid ground, the
    // load at every position near mid-span), below PL/4, and the reaction that of the seat
    // loads on the span, below the load (part of them rest on the approach)
    let span = 20.0;
    let o = run(
        json!({"speed_m_s": 2.0,
            "bridge": {"span_m": span, "first_frequency_hz": 30.0, "mass_per_length_kg_m": 2e4,
                       "modes": 12},
            "vehicle": {"model": "sprung_mass", "mass_kg": 10000.0, "stiffness_n_m": 1e6,
                        "damping_n_s_m": 2e4, "unsprung_mass_kg": 1000.0},
            "contact": {"model": "linear", "stiffness_n_m": 1e9},
            "track": {"structure": {}}, "solver": {"force_outputs": true}}),
        2e-3,
    );
    let load = 11_000.0 * 9.81;
    let p = structure(json!({}));
    let layer = TrackLayer::new(&p, None);
    let zero = vec![0.0; layer.dofs()];
    // Σ F_s w(x_s) of the static seat loads on the span under the load at x, w an influence line
    let on_span = |x: f64, w: &dyn Fn(f64) -> f64| {
        let u = static_track_deflection(&layer, &[(x, load)]);
        let mut sum = 0.0;
        layer.seat_forces(
            &u,
            &zero,
            |_| (0.0, 0.0),
            |si, _, under| {
                let xs = layer.seats[si].x_m;
                if (0.0..=span).contains(&xs) {
                    sum += under * w(xs);
                }
            },
        );
        sum
    };
    let largest = |from: f64, to: f64, w: &dyn Fn(f64) -> f64| {
        let steps = ((to - from) / 0.01).round() as usize;
        (0..=steps)
            .map(|i| on_span(from + 0.01 * i as f64, w))
            .fold(0.0f64, f64::max)
    };
    // the mid-span moment, the load every 1 cm from 9 to 11 m; the first reaction, from −2 to
    // 4 m (part of its seat loads are on the approach near the end)
    let m_ref = largest(9.0, 11.0, &|xs| {
        if xs <= 0.5 * span {
            xs * 0.5
        } else {
            (span - xs) * 0.5
        }
    });
    let r_ref = largest(-2.0, 4.0, &|xs| (span - xs) / span);
    let get = |id: &str| {
        o.summary
            .forces
            .iter()
            .find(|f| f.id == id)
            .unwrap_or_else(|| panic!("{id}: {:?}", o.summary.forces))
            .clone()
    };
    let m = get("bending_moment_span1");
    let r = get("reaction_support1");
    let pl4 = load * span / 4.0;
    println!(
        "under a track: mid-span moment {:.6e} N·m, static seat loads {m_ref:.6e} ({:+.1e}), \
         PL/4 {pl4:.6e}; reaction {:.6e} N, static seat loads {r_ref:.6e} ({:+.1e}), P {load:.6e}",
        m.max,
        m.max / m_ref - 1.0,
        r.max,
        r.max / r_ref - 1.0
    );
    // measured −1.6e-5 and −1.5e-4 (the stiff deck's own deflection, the 1 cm scan)
    assert!(m_ref < pl4 && r_ref < load);
    assert!((m.max / m_ref - 1.0).abs() < 2e-4, "{} vs {m_ref}", m.max);
    assert!((r.max / r_ref - 1.0).abs() < 2e-3, "{} vs {r_ref}", r.max);
    // the static extremes are those of the axle load itself
    assert!((m.static_max / pl4 - 1.0).abs() < 1e-9, "{}", m.static_max);
}

/// A wheel that leaves the rail of the track over a deep dip and lands again: the order in Δt
/// before the contact opens, around the flight, and after the landing.
/// A sprung mass at 30 m/s on the default ballasted track, Hertz contact; a dip of 3 mm over
/// 0.3 m 8 m into the span (v² r″ ≈ 590 m/s² ≫ g: the wheel flies, 3.8 ms).
fn flight_case() -> Value {
    json!({"speed_m_s": 30.0, "contact": {"model": "hertz"},
        "bridge": {"span_m": 20.0, "modes": 2},
        "vehicle": {"model": "sprung_mass", "mass_kg": 20000.0, "stiffness_n_m": 2.0e6,
                    "damping_n_s_m": 4.0e4, "unsprung_mass_kg": 1500.0},
        "track": {"structure": {},
                  "defects": {"depth_m": 3e-3, "length_m": 0.3, "first_m": 8.0, "count": 1}}})
}

/// The orders in Δt of the contact force of [`flight_case`] at the four steps `dts` (halving),
/// before, around and after the flight (`contact::orders_around_a_flight`), printed.
fn flight_orders(dts: &[f64; 4]) -> [super::contact::Orders; 3] {
    let outs: Vec<Outcome> = dts.iter().map(|&dt| run(flight_case(), dt)).collect();
    assert!(
        outs.iter().all(|o| o.summary.contact_loss),
        "the wheel leaves the rail"
    );
    let ([before, around, after], (t0, t1)) = super::contact::orders_around_a_flight(&outs);
    println!(
        "track, Δt {dts:?}, contact force, orders (change at the finest pair): before the loss {:.2}, {:.2} ({:.1e}); around it {:.2}, {:.2} ({:.1e}); after it {:.2}, {:.2} ({:.1e}); off the rail between {t0:.4} and {t1:.4} s",
        before.0, before.1, before.2, around.0, around.1, around.2, after.0, after.1, after.2
    );
    [before, around, after]
}

#[test]
fn the_track_passage_in_dt_before_around_and_after_a_contact_loss() {
    let [before, around, after] = flight_orders(&[1e-4, 5e-5, 2.5e-5, 1.25e-5]);
    // measured: before the loss 1.55, 1.59 (changes of 7.7e-6 of the peak force); around it
    // 1.07, 1.80; after the landing 0.06, 0.94 with 9.9e-4 of the peak left. The loss is not
    // the cause: the same passage over a 0.3 mm dip, without a loss, gives 1.55, 1.59 before
    // and 0.79, 1.75 after the dip's place, and the rigid rail through the same flight is second
    // order (`contact::the_contact_passage_converges_at_second_order_through_a_flight`). These
    // steps do not resolve the rail on its pads: ten times smaller, the same passage is second
    // order before, around and after the flight
    // (`the_track_passage_is_second_order_through_a_flight_once_the_rail_is_resolved`)
    assert!(before.0 > 1.4 && before.1 > 1.4, "before {before:?}");
    assert!(around.0 > 0.8 && around.1 > 1.5, "around {around:?}");
    assert!(after.1 > 0.7 && after.2 < 5e-3, "after {after:?}");
}

#[test]
fn the_track_passage_is_second_order_through_a_flight_once_the_rail_is_resolved() {
    // the passage of the test above at Δt ten times smaller: 1e-5 … 1.25e-6 s
    let [before, around, after] = flight_orders(&[1e-5, 5e-6, 2.5e-6, 1.25e-6]);
    // measured, in the windows of the coarse test (to 5 ms before the loss, to 20 ms after the
    // landing): around the flight 1.88, 1.99 (1.1e-5 of the peak force), after it 1.86, 1.87
    // (1.3e-5): second order through the flight, as on the rigid rail, once the steps resolve
    // the rail on its pads. Before it 1.55, 1.37, at changes of 2.4e-7 of the peak: the start's
    // settling on the track and the sleeper passing, still short of second order at these
    // steps but 32 times below the changes at the coarse steps (7.7e-6 at 1.25e-5 s)
    for (what, o) in [("around", around), ("after", after)] {
        assert!(o.0 > 1.7 && o.1 > 1.7, "{what}: {o:?}");
    }
    assert!(
        before.0 > 1.2 && before.1 > 1.2 && before.2 < 1e-6,
        "before: {before:?}"
    );
}
