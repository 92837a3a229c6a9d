//! Reference problems with known answers, used by `tbi validate` and the tests.
//!
//! * A train of constant forces on a damped simply supported beam: the modal closed form
//!   (Frýba, *Vibration of solids and structures under moving loads*, 1972, §1): for each mode,
//!   q̈ + 2ξω q̇ + ω² q = (2P/(mL)) sin(jπ(vt − o)/L) while the force is on the span, free
//!   damped vibration after it leaves; superposed over forces and modes.
//! * The sprung-mass benchmark of the paper's §3 (Fig. 4) with the reference values of an independent RK4 modal solution (`docs/validation.md`).

/// (q, q̇) at time τ of q̈ + 2ξωq̇ + ω²q = F₀ sin(Ωτ), q(0) = q̇(0) = 0.
pub fn sdof_sine_response(omega: f64, xi: f64, f0: f64, big_omega: f64, tau: f64) -> (f64, f64) {
    let w2 = omega * omega;
    let o2 = big_omega * big_omega;
    let det = (w2 - o2).powi(2) + (2.0 * xi * omega * big_omega).powi(2);
    if det < 1e-20 * w2 * w2 {
        // undamped resonance: q = F₀/(2ω²)(sin ωτ − ωτ cos ωτ)
        let (s, c) = (omega * tau).sin_cos();
        let q = f0 / (2.0 * w2) * (s - omega * tau * c);
        let qd = f0 / (2.0 * w2) * (omega * omega * tau * s);
        return (q, qd);
    }
    let a = f0 * (w2 - o2) / det;
    let b = -f0 * 2.0 * xi * omega * big_omega / det;
    let wd = omega * (1.0 - xi * xi).sqrt();
    let c1 = -b;
    let c2 = (xi * omega * c1 - a * big_omega) / wd;
    let (s, c) = (big_omega * tau).sin_cos();
    let (sd, cd) = (wd * tau).sin_cos();
    let e = (-xi * omega * tau).exp();
    let q = a * s + b * c + e * (c1 * cd + c2 * sd);
    let qd = a * big_omega * c - b * big_omega * s
        + e * ((-xi * omega * c1 + wd * c2) * cd + (-xi * omega * c2 - wd * c1) * sd);
    (q, qd)
}

/// q at time τ of the free damped oscillator from (q₀, q̇₀).
pub fn sdof_free(omega: f64, xi: f64, q0: f64, qd0: f64, tau: f64) -> f64 {
    let wd = omega * (1.0 - xi * xi).sqrt();
    let (s, c) = (wd * tau).sin_cos();
    (-xi * omega * tau).exp() * (q0 * c + (qd0 + xi * omega * q0) / wd * s)
}

/// Beam data for the closed form.
#[derive(Debug, Clone, Copy)]
pub struct Beam {
    pub span_m: f64,
    pub ei_n_m2: f64,
    pub mass_per_length_kg_m: f64,
    pub damping_ratio: f64,
    pub modes: usize,
}

/// Closed-form deflection at `x_m` and time t (t = 0: first force at the left support) under
/// forces `forces` = (offset behind the first \[m\], P \[N\]) moving at `v` \[m/s\].
pub fn moving_forces_deflection(
    beam: &Beam,
    forces: &[(f64, f64)],
    v: f64,
    x_m: f64,
    t: f64,
) -> f64 {
    let l = beam.span_m;
    let m = beam.mass_per_length_kg_m;
    let mut w = 0.0;
    for j in 1..=beam.modes {
        let kj = j as f64 * std::f64::consts::PI / l;
        let omega = kj * kj * (beam.ei_n_m2 / m).sqrt();
        let big = kj * v;
        let mut q = 0.0;
        for &(o, p) in forces {
            let t_in = o / v;
            let t_out = (o + l) / v;
            if t <= t_in {
                continue;
            }
            let f0 = 2.0 * p / (m * l);
            if t <= t_out {
                q += sdof_sine_response(omega, beam.damping_ratio, f0, big, t - t_in).0;
            } else {
                let (q0, qd0) =
                    sdof_sine_response(omega, beam.damping_ratio, f0, big, t_out - t_in);
                q += sdof_free(omega, beam.damping_ratio, q0, qd0, t - t_out);
            }
        }
        w += (kj * x_m).sin() * q;
    }
    w
}

/// The sprung-mass benchmark (`docs/validation.md`): beam, vehicle and speed.
pub mod sprung_mass_benchmark {
    pub const SPAN_M: f64 = 25.0;
    pub const YOUNGS_MODULUS_PA: f64 = 2.87e9;
    pub const SECOND_MOMENT_M4: f64 = 2.90;
    pub const MASS_PER_LENGTH_KG_M: f64 = 2303.0;
    pub const MASS_KG: f64 = 5750.0;
    pub const STIFFNESS_N_M: f64 = 1595e3;
    pub const SPEED_M_S: f64 = 27.78;
    /// Max mid-span deflection \[m\] (independent RK4 modal solution, Δt = 1e-5 s, 10–20 modes).
    pub const MAX_DEFLECTION_M: f64 = 2.407e-3;
    /// Time of that maximum \[s\].
    pub const TIME_OF_MAX_DEFLECTION_S: f64 = 0.371;
    /// Max |acceleration| of the sprung mass \[m/s²\].
    pub const MAX_MASS_ACCEL_M_S2: f64 = 0.148;
    /// Static mid-span deflection m_v g L³/(48 EI) \[m\].
    pub const STATIC_DEFLECTION_M: f64 = 2.206e-3;
}
