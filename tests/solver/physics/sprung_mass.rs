//! The sprung mass (the paper's Fig. 4 benchmark).

use super::*;

// ---------------------------------------------------------------------------------------------
// 3. Sprung mass (the paper's Fig. 4 benchmark; docs/validation.md)
// ---------------------------------------------------------------------------------------------

const SM_L: f64 = 25.0;
const SM_EI: f64 = 2.87e9 * 2.90;
const SM_M: f64 = 2303.0;
const SM_MV: f64 = 5750.0;
const SM_KV: f64 = 1595e3;
const SM_V: f64 = 27.78;

/// Independent RK4 modal solution of the sprung mass on the undamped beam:
/// (max mid-span deflection, its time, max |z̈|, its time), sampled every RK4 step.
fn sprung_mass_rk4(modes: usize, dt: f64) -> (f64, f64, f64, f64) {
    let mm = 0.5 * SM_M * SM_L;
    let om2: Vec<f64> = (1..=modes)
        .map(|j| (j as f64 * PI / SM_L).powi(4) * SM_EI / SM_M)
        .collect();
    let n = modes;
    // state: q[0..n], qd[n..2n], z, zd   (z measured from static equilibrium, downward)
    let deriv = |t: f64, s: &[f64], d: &mut [f64]| -> f64 {
        let x = SM_V * t;
        let mut w = 0.0;
        let mut phi = vec![0.0; n];
        for j in 0..n {
            phi[j] = ((j + 1) as f64 * PI * x / SM_L).sin();
            w += phi[j] * s[j];
        }
        let nf = SM_MV * G + SM_KV * (s[2 * n] - w); // contact force, downward on the beam
        for j in 0..n {
            d[j] = s[n + j];
            d[n + j] = -om2[j] * s[j] + phi[j] * nf / mm;
        }
        d[2 * n] = s[2 * n + 1];
        let zdd = -SM_KV * (s[2 * n] - w) / SM_MV;
        d[2 * n + 1] = zdd;
        zdd
    };
    let t_end = SM_L / SM_V;
    let steps = (t_end / dt).round() as usize;
    let h = t_end / steps as f64;
    let dim = 2 * n + 2;
    let mut s = vec![0.0; dim];
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
    );
    let mid: Vec<f64> = (1..=n).map(|j| (j as f64 * PI * 0.5).sin()).collect();
    let (mut wmax, mut tw, mut amax, mut ta) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..steps {
        let t = i as f64 * h;
        let a = deriv(t, &s, &mut k1);
        if a.abs() > amax {
            amax = a.abs();
            ta = t;
        }
        for d in 0..dim {
            tmp[d] = s[d] + 0.5 * h * k1[d];
        }
        deriv(t + 0.5 * h, &tmp, &mut k2);
        for d in 0..dim {
            tmp[d] = s[d] + 0.5 * h * k2[d];
        }
        deriv(t + 0.5 * h, &tmp, &mut k3);
        for d in 0..dim {
            tmp[d] = s[d] + h * k3[d];
        }
        deriv(t + h, &tmp, &mut k4);
        for d in 0..dim {
            s[d] += h / 6.0 * (k1[d] + 2.0 * k2[d] + 2.0 * k3[d] + k4[d]);
        }
        let w: f64 = (0..n).map(|j| mid[j] * s[j]).sum();
        if w > wmax {
            wmax = w;
            tw = t + h;
        }
    }
    (wmax, tw, amax, ta)
}

fn sprung_mass_case(modes: usize, dt: f64) -> Case {
    Case {
        speed_m_s: Some(SM_V),
        bridge: BridgeSpec {
            span_m: Some(SM_L),
            youngs_modulus_pa: Some(2.87e9.into()),
            second_moment_m4: Some(2.90.into()),
            mass_per_length_kg_m: Some(SM_M.into()),
            damping_ratio: Some(Damping::Uniform(0.0)),
            modes: Some(modes),
            ..Default::default()
        },
        vehicle: VehicleSpec {
            model: Some(VehicleModel::SprungMass),
            mass_kg: Some(SM_MV),
            stiffness_n_m: Some(SM_KV),
            damping_n_s_m: Some(0.0),
            ..Default::default()
        },
        solver: SolverSpec {
            dt_s: Some(dt),
            ..Default::default()
        },
        ..Default::default()
    }
}

#[test]
fn sprung_mass_benchmark() {
    let dt = 1e-4;
    let s = sim(&sprung_mass_case(20, dt), false).unwrap().summary;
    let (wr, twr, ar, tar) = sprung_mass_rk4(20, 1e-5);
    let stat = SM_MV * G * SM_L.powi(3) / (48.0 * SM_EI);
    println!(
        "sprung mass: tbi max w = {:.6} mm at {:.4} s, max |z̈| = {:.6} m/s², static = {:.6} mm",
        s.max_midspan_deflection_m * 1e3,
        s.time_of_max_deflection_s,
        s.max_car_body_accel_m_s2,
        s.static_midspan_deflection_m * 1e3
    );
    println!(
        "sprung mass: own RK4 (20 modes, 1e-5 s) max w = {:.6} mm at {twr:.4} s, max |z̈| = {ar:.6} m/s² at {tar:.4} s",
        wr * 1e3
    );
    // the benchmark's reference numbers (docs/validation.md), given to 4 and 3 digits (rounding
    // alone allows 2.1e-4 and 3.4e-3); measured 1.6e-4 and 4.7e-5
    assert!(rel(s.max_midspan_deflection_m, 2.407e-3) < 1e-3);
    assert!(rel(s.max_car_body_accel_m_s2, 0.148) < 4e-3);
    assert!(
        (s.time_of_max_deflection_s - 0.371).abs() <= 5.0 * dt,
        "time of max deflection {}",
        s.time_of_max_deflection_s
    );
    assert!(rel(s.static_midspan_deflection_m, stat) < 1e-4);
    assert!((stat - 2.206e-3).abs() < 0.5e-6);
    // own RK4 reference (much tighter); measured 4.2e-6 and 1.4e-5
    assert!(rel(s.max_midspan_deflection_m, wr) < 5e-5, "vs RK4 {wr}");
    assert!(rel(s.max_car_body_accel_m_s2, ar) < 1e-4, "vs RK4 {ar}");
    assert!((s.time_of_max_deflection_s - twr).abs() <= 3.0 * dt);
}

/// Independent RK4 modal solution of one unsprung mass m in permanent contact crossing the
/// undamped benchmark beam: M q̈ = f with M = M_m I + m φφᵀ (inverted by Sherman–Morrison),
/// f = −M_m ω² q + φ m (g − 2v φ′ᵀq̇ − v² φ″ᵀq). Returns samples every `every` steps:
/// (t, mid-span deflection, contact force N = m(g − z̈_w)).
fn moving_mass_rk4(v: f64, mass: f64, modes: usize, h: f64, every: usize) -> Vec<(f64, f64, f64)> {
    let n = modes;
    let mm = 0.5 * SM_M * SM_L;
    let om2: Vec<f64> = (1..=n)
        .map(|j| (j as f64 * PI / SM_L).powi(4) * SM_EI / SM_M)
        .collect();
    // returns q̈ and the contact force
    let accel = |t: f64, q: &[f64], qd: &[f64], qdd: &mut [f64]| -> f64 {
        let x = v * t;
        let mut phi = vec![0.0; n];
        let (mut d2q, mut d1qd) = (0.0, 0.0);
        for j in 0..n {
            let k = (j + 1) as f64 * PI / SM_L;
            let (sn, cs) = (k * x).sin_cos();
            phi[j] = sn;
            d1qd += k * cs * qd[j]; // φ′ᵀq̇
            d2q += -k * k * sn * q[j]; // φ″ᵀq
        }
        let known = 2.0 * v * d1qd + v * v * d2q; // z̈_w − φᵀq̈
        let mut f: Vec<f64> = (0..n)
            .map(|j| -mm * om2[j] * q[j] + phi[j] * mass * (G - known))
            .collect();
        let pf: f64 = (0..n).map(|j| phi[j] * f[j]).sum();
        let pp: f64 = phi.iter().map(|p| p * p).sum();
        let c = mass * pf / (mm + mass * pp);
        for j in 0..n {
            f[j] = (f[j] - c * phi[j]) / mm;
            qdd[j] = f[j];
        }
        let pq: f64 = (0..n).map(|j| phi[j] * qdd[j]).sum();
        mass * (G - known - pq)
    };
    let steps = ((SM_L / v) / h).floor() as usize;
    let mid: Vec<f64> = (1..=n).map(|j| (j as f64 * PI * 0.5).sin()).collect();
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let mut out = Vec::new();
    let mut a = vec![vec![0.0; n]; 4];
    let (mut tq, mut tqd) = (vec![0.0; n], vec![0.0; n]);
    let mut kq = vec![vec![0.0; n]; 4];
    for i in 0..=steps {
        let t = i as f64 * h;
        let nf = accel(t, &q, &qd, &mut a[0]);
        if i % every == 0 {
            out.push((t, (0..n).map(|j| mid[j] * q[j]).sum(), nf));
        }
        if i == steps {
            break;
        }
        kq[0].copy_from_slice(&qd);
        for st in 1..4 {
            let c = if st == 3 { h } else { 0.5 * h };
            for j in 0..n {
                tq[j] = q[j] + c * kq[st - 1][j];
                tqd[j] = qd[j] + c * a[st - 1][j];
            }
            kq[st].copy_from_slice(&tqd);
            accel(t + c, &tq, &tqd, &mut a[st]);
        }
        for j in 0..n {
            q[j] += h / 6.0 * (kq[0][j] + 2.0 * kq[1][j] + 2.0 * kq[2][j] + kq[3][j]);
            qd[j] += h / 6.0 * (a[0][j] + 2.0 * a[1][j] + 2.0 * a[2][j] + a[3][j]);
        }
    }
    out
}

#[test]
fn moving_mass_matches_independent_rk4() {
    // The moving mass exercises the wheel-inertia terms m_w(φᵀq̈ + 2v φ′ᵀq̇ + v² φ″ᵀq) that
    // the moving-force and sprung-mass checks do not.
    let mass = 5750.0;
    let mut contact_errs = Vec::new();
    // 20 modes: the deflection; 5 modes: the contact force, whose high-mode content (undamped,
    // thousands of periods of mode 20 per passage) no method resolves in phase.
    for (v, dt, modes) in [
        (27.78, 1e-4, 20),
        (60.0, 1e-4, 20),
        (27.78, 1e-4, 5),
        (60.0, 1e-4, 5),
        (60.0, 5e-5, 5),
    ] {
        let mut case = sprung_mass_case(modes, dt);
        case.speed_m_s = Some(v);
        case.vehicle = VehicleSpec {
            model: Some(VehicleModel::MovingMass),
            mass_kg: Some(mass),
            ..Default::default()
        };
        let h = sim(&case, true).unwrap().history.unwrap();
        let (t, w, nf) = (
            col(&h, "t_s"),
            col(&h, "midspan_deflection_m"),
            col(&h, "wheel1_contact_n"),
        );
        let every = (dt / 1e-5f64).round() as usize;
        let reference = moving_mass_rk4(v, mass, modes, 1e-5, every);
        let peak = reference.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
        let (mut ew, mut en): (f64, f64) = (0.0, 0.0);
        let mut cnt = 0;
        for (i, r) in reference.iter().enumerate() {
            if i >= t.len() {
                break;
            }
            assert!((t[i] - r.0).abs() < 1e-9);
            ew = ew.max((w[i] - r.1).abs());
            en = en.max((nf[i] - r.2).abs());
            cnt += 1;
        }
        assert!(cnt + 2 >= t.len());
        let wmax = max_abs(&w);
        let nmin = nf.iter().cloned().fold(f64::INFINITY, f64::min);
        let rmin = reference.iter().map(|r| r.2).fold(f64::INFINITY, f64::min);
        println!(
            "moving mass v = {v}, dt = {dt:.0e}, {modes} modes: max w tbi {:.6e} m, RK4 {peak:.6e} m; history err/peak {:.2e}; \
             contact force err/(mg) {:.2e}; min contact tbi {nmin:.1} N, RK4 {rmin:.1} N",
            wmax,
            ew / peak,
            en / (mass * G)
        );
        // measured 3.2e-6 … 3.0e-5 of the peak
        assert!(
            ew < 2e-4 * peak,
            "v = {v}: deflection history error {:.3e} of the peak",
            ew / peak
        );
        if modes == 5 {
            // measured 2.4e-4 … 9.8e-4 of mg (the 20-mode runs reach 2.1e-2: mode 20 is
            // under-resolved by Δt, see the convergence test)
            assert!(
                en < 2e-3 * mass * G,
                "v = {v}: contact force error {:.3e} of mg",
                en / (mass * G)
            );
            contact_errs.push(en);
        }
    }
    // second order in Δt for the contact force too
    let ratio = contact_errs[1] / contact_errs[2];
    assert!(
        (3.0..=5.0).contains(&ratio),
        "contact-force error ratio {ratio}"
    );
}
