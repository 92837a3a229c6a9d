//! The structured step against the monolithic (dense) assembly.

use super::*;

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
