//! Moving forces against the closed form, and the DAF → 1 as v → 0.

use super::*;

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
