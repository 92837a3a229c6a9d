//! Defect timing.

use super::*;

// ---------------------------------------------------------------------------------------------
// 8. Defect timing
// ---------------------------------------------------------------------------------------------

#[test]
fn defect_entry_times_and_contact_force_jumps() {
    let v = 80.0;
    let base = Case {
        speed_m_s: Some(v),
        ..Default::default()
    };
    let defect = Case {
        track: TrackSpec {
            defects: Some(DefectSpec {
                depth_m: Some(0.005),
                length_m: Some(5.0),
                first_m: Some(12.5),
                spacing_m: Some(1000.0),
                count: None,
            }),
            ..Default::default()
        },
        ..base.clone()
    };
    let hs = sim(&base, true).unwrap().history.unwrap();
    let hd = sim(&defect, true).unwrap().history.unwrap();
    let t = col(&hd, "t_s");
    assert_eq!(t, col(&hs, "t_s"));
    let dt = DT0;
    let (zeta, eta, c0) = (0.005, 5.0, 12.5);
    let kk = 2.0 * PI / eta;
    let jump = MW * v * v * 0.5 * zeta * kk * kk;
    // refined: the wheel shares the r″ jump with the bridge's local mass (20 modes)
    let phi2: f64 = (1..=20)
        .map(|j| (j as f64 * PI * c0 / SPAN).sin().powi(2))
        .sum();
    let jump_refined = jump / (1.0 + MW * phi2 / (0.5 * MASS_PER_M * SPAN));
    let r = axle_load();
    for (w, o) in CAR_AXLES.iter().enumerate() {
        let t_in = (c0 + o) / v;
        let t_out = (c0 + eta + o) / v;
        let expect = [0.15625, 0.1875, 0.375, 0.40625][w];
        assert!((t_in - expect).abs() < 1e-12);
        let name = format!("wheel{}_contact_n", w + 1);
        let (nd, ns) = (col(&hd, &name), col(&hs, &name));
        let diff: Vec<f64> = nd.iter().zip(&ns).map(|(a, b)| a - b).collect();
        // before the first wheel reaches the defect, nothing differs
        let before = t.iter().zip(&diff).filter(|(ti, _)| **ti <= 0.15625 + 1e-9);
        let pre = before.map(|(_, d)| d.abs()).fold(0.0, f64::max);
        assert!(
            pre <= 1e-9 * r,
            "{name}: difference {pre} N before 0.15625 s"
        );
        // step-to-step changes of the difference
        let steps: Vec<(usize, f64)> = diff.windows(2).map(|p| p[1] - p[0]).enumerate().collect();
        let i_in = (t_in / dt).round() as usize;
        let i_out = (t_out / dt).round() as usize;
        let (jmax, dmax) = steps
            .iter()
            .max_by(|a, b| a.1.abs().partial_cmp(&b.1.abs()).unwrap())
            .copied()
            .unwrap();
        let exit_step = steps[i_out].1;
        println!(
            "{name}: entry t = {t_in:.5} s (sample {i_in}); largest change of the difference over the run at step {jmax} \
             [{:.5}, {:.5}] s: {dmax:.1} N; r″-jump m_w v² ζ/2 (2π/η)² = {jump:.1} N (ratio {:.4}), \
             with bridge local mass {jump_refined:.1} N (ratio {:.4}); exit step {i_out}: {exit_step:.1} N",
            t[jmax],
            t[jmax + 1],
            dmax.abs() / jump,
            dmax.abs() / jump_refined
        );
        assert!(
            t[jmax] <= t_in + 1e-9 && t_in <= t[jmax + 1] + 1e-9,
            "{name}: largest change at [{}, {}] does not straddle the entry {t_in}",
            t[jmax],
            t[jmax + 1]
        );
        assert!(dmax < 0.0, "entering the dip unloads the wheel");
        // The sampled change lies between the instantaneous jump of a wheel that shares its
        // r″-jump with the bridge's local modal mass (J/(1 + m_w Σφ²/M_m)) and the bare r″-jump J
        // (the high modes excited by the step partly ring out within one step).
        assert!(
            rel(dmax.abs(), jump) < 0.05,
            "{name}: jump {dmax} vs {jump}"
        );
        assert!(
            dmax.abs() >= jump_refined * (1.0 - 1e-3) && dmax.abs() <= jump * (1.0 + 1e-3),
            "{name}: jump {dmax} outside [{jump_refined}, {jump}]"
        );
        // leaving the dip reloads it by about the same amount
        assert!(
            exit_step > 0.0 && rel(exit_step, jump) < 0.05,
            "{name}: exit {exit_step}"
        );
        assert_eq!(
            jmax, i_in,
            "{name}: the sample at the entry records the state just before it"
        );
    }
    // the car-body acceleration equals the smooth one until wheel 1 reaches the defect
    let (ad, asm) = (col(&hd, "car1_accel_m_s2"), col(&hs, "car1_accel_m_s2"));
    let mut after: f64 = 0.0;
    for i in 0..t.len() {
        let d = (ad[i] - asm[i]).abs();
        if t[i] <= 0.15625 + 1e-9 {
            assert!(
                d <= 1e-12,
                "car1 accel differs at t = {} before the defect: {d}",
                t[i]
            );
        } else if t[i] < 0.15625 + 0.02 {
            after = after.max(d);
        }
    }
    let total = ad
        .iter()
        .zip(&asm)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("car1 body acceleration: defect − smooth, max in the 20 ms after entry {after:.3e}, over the run {total:.3e} m/s²");
    assert!(after > 1e-4, "car body must depart after entry: {after}");
    // sign conventions: the leading wheel drops into the dip, so the body first moves down
    // (z > 0) nose-first (θ > 0)
    let (zd, zs) = (col(&hd, "car1_z_m"), col(&hs, "car1_z_m"));
    let (pd, ps) = (col(&hd, "car1_pitch_rad"), col(&hs, "car1_pitch_rad"));
    let i1 = (0.15625 / dt).round() as usize;
    for i in i1 + 5..i1 + 100 {
        assert!(
            zd[i] - zs[i] > 0.0,
            "body moves down into the dip at t = {}",
            t[i]
        );
        assert!(pd[i] - ps[i] > 0.0, "nose down (θ > 0) at t = {}", t[i]);
    }
    println!(
        "car1 25 ms after entry: Δz = {:.3e} m, Δθ = {:.3e} rad",
        zd[i1 + 100] - zs[i1 + 100],
        pd[i1 + 100] - ps[i1 + 100]
    );
    assert!(total > 0.05, "the defect excites the car body: {total}");
}
