//! Trains of the library and compositions, articulated sets, real trains.

use super::statics::static_residual_accels;
use super::*;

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
