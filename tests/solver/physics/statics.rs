//! Statics: influence lines, static deflections and FE modes.

use super::*;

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
pub(super) fn static_residual_accels<K: Kernel>(m: &Model, kernel: &mut K, u: &[f64]) -> Vec<f64> {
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
