//! Unit tests of the EN 1991-2 set-up and sheet.

use super::*;
use serde_json::{json, Value};
use std::path::Path;
use tbi_solver::en1991::additional_damping;

fn opts(v: f64) -> Options {
    Options {
        line_speed_km_h: v,
        bridge_type: Some(Kind::PrestressedConcrete),
        deck: Deck::Ballasted,
        mass_kg_m: None,
        trains: Vec::new(),
        train_files: Vec::new(),
        hslm_b: None,
        step_km_h: 5.0,
        roughness_samples: None,
        study_only: false,
        alpha: 1.0,
        maintenance: MaintenanceArg::Careful,
        edition: Edition::E2003,
        cover_depth_m: 0.0,
        comfort: Comfort::VeryGood,
        end_rotation_limit_rad: None,
        deck_end_overhang_m: None,
        damping_length: DampingLength::LPhi,
    }
}

fn bridge() -> Value {
    json!({"bridge": {"span_m": 20.0, "first_frequency_hz": 5.0,
        "mass_per_length_kg_m": 15000.0, "modes": 4}})
}

/// The speed series: 40 m/s to 1.2 V in equal steps ≤ 5 km/h, every HSLM-A resonance
/// f₀D/k in range present with half a step either side; Table 6.6 ζ plus Δζ for the
/// moving-force HSLM, ζ alone for an interaction train.
#[test]
fn speeds_damping_and_trains_follow_the_clauses() {
    let mut o = opts(300.0);
    o.trains = vec!["eurostar".into()];
    let s = setup(Path::new("case.json"), &bridge(), &o).unwrap();
    let v = &s.speeds_m_s;
    assert_eq!(v[0], 40.0);
    assert!((v.last().unwrap() - 100.0).abs() < 1e-9);
    assert!(v.windows(2).all(|w| w[1] > w[0]));
    // the equal series: 44 steps of 60/44 m/s = 4.909 km/h ≤ 5 km/h
    let base = 60.0 / 44.0;
    for i in 0..=44 {
        let x = round4(40.0 + base * i as f64);
        assert!(v.iter().any(|y| (y - x).abs() < 1e-9), "series speed {x}");
    }
    // no gap wider than the series step (speeds rounded to 1e-4 m/s), below 5 km/h
    let steps_ok = v.windows(2).all(|w| w[1] - w[0] <= base + 2e-4);
    assert!(steps_ok && base + 2e-4 < 5.0 / 3.6, "series step");
    for t in &tbi_solver::trains::HSLM_A {
        for k in 1..=6 {
            let vr = 5.0 * t.2 / k as f64;
            if (40.0..=100.0).contains(&vr) {
                assert!(v.iter().any(|y| (y - vr).abs() < 1e-4), "{} k = {k}", t.0);
                for x in [vr - 0.5 * base, vr + 0.5 * base] {
                    if (40.0..=100.0).contains(&x) {
                        assert!(v.iter().any(|y| (y - x).abs() < 1e-4));
                    }
                }
            }
        }
    }
    // damping: 1.0 % (Table 6.6, L = 20 m) + Δζ(20 m) for HSLM; 1.0 % for the Eurostar
    assert_eq!(s.trains.len(), 11);
    let dz = additional_damping(20.0);
    assert!((dz - 0.00296).abs() < 1e-5, "{dz}");
    for t in &s.trains[..10] {
        assert!(t.moving_forces);
        assert_eq!(t.damping_ratio, 0.010);
        assert_eq!(t.additional_damping_ratio, dz);
    }
    let e = &s.trains[10];
    assert_eq!(e.name, "Eurostar");
    assert!(!e.moving_forces);
    assert_eq!(e.additional_damping_ratio, 0.0);
    assert_eq!(e.load_spacing_m, Some(18.7));
    // the Eurostar against Annex E.1: 18.7 m coaches within 18 … 27 m (Table E.1), axle
    // loads ≤ 153.8 kN within 170 kN, 3.0 m bogies, 1.9 t wheelsets: covered
    assert_eq!(
        e.covered_by_hslm,
        Some(true),
        "{:?}",
        e.hslm_limits_exceeded
    );
    assert!(s.trains[0].covered_by_hslm.is_none());
    // the zip axis carries ζ + Δζ per train, and the force outputs where the exact modal
    // solver runs (the moving-force trains)
    let zip = s.spec.grid[0].zip.as_ref().unwrap();
    let of = |path: &str| {
        zip.iter()
            .find(|a| a.path.as_deref() == Some(path))
            .and_then(|a| a.values.clone())
            .unwrap_or_else(|| panic!("{path} in the train axis"))
    };
    let z = of("bridge.damping_ratio");
    assert_eq!(z[0].as_f64().unwrap(), 0.010 + dz);
    assert_eq!(z[10].as_f64().unwrap(), 0.010);
    // moments, shears and reactions for every train, moving forces and interaction alike
    let f = of("solver.force_outputs");
    assert_eq!((&f[0], &f[10]), (&json!(true), &json!(true)));
}

/// Mass bounds keep EI: a bridge given by f₁ is rewritten with its EI at the nominal mass,
/// and the bounds' frequencies scale as 1/√m.
#[test]
fn mass_bounds_keep_the_stiffness() {
    let mut o = opts(300.0);
    o.mass_kg_m = Some((13_500.0, 16_500.0));
    let s = setup(Path::new("case.json"), &bridge(), &o).unwrap();
    let b = &s.spec.base["bridge"];
    assert!(b.get("first_frequency_hz").is_none());
    let f: Vec<f64> = s.first_frequency_hz.iter().map(|x| x.1).collect();
    assert!((f[0] - 5.0 * (15_000.0f64 / 13_500.0).sqrt()).abs() < 1e-12);
    assert!((f[1] - 5.0 * (15_000.0f64 / 16_500.0).sqrt()).abs() < 1e-12);
    assert_eq!(s.spec.grid.len(), 3);
}

#[test]
fn bad_input_names_the_option_or_field() {
    let f = Path::new("case.json");
    let err = |c: &Value, o: &Options| setup(f, c, o).err().unwrap().0;
    assert!(err(&json!({"vehicle": {}}), &opts(300.0)).contains("`vehicle`"));
    assert!(err(&json!({"speed_m_s": 50.0}), &opts(300.0)).contains("`speed_m_s`"));
    assert!(err(&bridge(), &opts(100.0)).contains("--line-speed-km-h"));
    let mut o = opts(300.0);
    o.step_km_h = 10.0;
    assert!(err(&bridge(), &o).contains("--speed-step-km-h"));
    let mut o = opts(300.0);
    o.bridge_type = None;
    assert!(err(&bridge(), &o).contains("--bridge-type"));
    let mut c = bridge();
    c["bridge"]["damping_ratio"] = json!(0.02);
    assert!(err(&c, &opts(300.0)).contains("both give the damping"));
    let mut o = opts(300.0);
    o.mass_kg_m = Some((2.0, 1.0));
    assert!(err(&bridge(), &o).contains("--mass-kg-m"));
    let mut o = opts(300.0);
    o.trains = vec!["TGV-X".into()];
    assert!(err(&bridge(), &o).contains("--train"));
    // 2 modes of a 5 Hz bridge reach 20 Hz, below the 45 Hz of f₃
    let mut c = bridge();
    c["bridge"]["modes"] = json!(2);
    let e = err(&c, &opts(300.0));
    assert!(
        e.contains("bridge.modes") && e.contains("at least 3"),
        "{e}"
    );
    // a continuous deck with too few modes for its cut-off names the deck
    let c = json!({"bridge": {"spans_m": [20.0, 20.0], "continuity": "continuous", "modes": 2}});
    let e = err(&c, &opts(300.0));
    assert!(
        e.contains("bridge.modes") && e.contains("continuous deck"),
        "{e}"
    );
    // mass bounds cannot stand for spans of different masses
    let c = json!({"bridge": {"spans_m": [20.0, 20.0], "mass_per_length_kg_m": [1e4, 2e4]}});
    let mut o = opts(300.0);
    o.mass_kg_m = Some((1e4, 2e4));
    let e = err(&c, &o);
    assert!(e.contains("bridge.mass_per_length_kg_m"), "{e}");
}
