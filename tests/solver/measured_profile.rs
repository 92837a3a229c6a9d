//! A measured level of the rail (`track.profile`): the model's profile against the band of the
//! record it was given (irregular spacing, a slope and a ripple outside the band), and bad
//! records.
//!
//! `cargo test --release -p tbi-solver --test solver measured -- --nocapture` prints the numbers.

use serde_json::json;
use tbi_solver::case::MeasuredProfileSpec;
use tbi_solver::{Case, Model};

const PI: f64 = std::f64::consts::PI;

/// (amplitude, wavelength, phase) of the record's parts in the default band [1, 70] m, and out
/// of it (a 0.5 m ripple and a slope that the band drops).
const IN_BAND: [(f64, f64, f64); 3] = [(0.002, 5.0, 0.3), (0.004, 20.0, 1.1), (0.0015, 2.0, 2.0)];

fn truth(x: f64) -> (f64, f64, f64) {
    let (mut r, mut r1, mut r2) = (0.0, 0.0, 0.0);
    for (a, l, p) in IN_BAND {
        let k = 2.0 * PI / l;
        r += a * (k * x + p).cos();
        r1 -= a * k * (k * x + p).sin();
        r2 -= a * k * k * (k * x + p).cos();
    }
    (r, r1, r2)
}

/// A record from −250 to 350 m at irregular spacing about `h`, with a 0.5 m ripple of
/// amplitude `ripple` and a slope (both outside the band).
fn record(h: f64, ripple: f64) -> MeasuredProfileSpec {
    let (mut x, mut z) = (Vec::new(), Vec::new());
    let mut xi = -250.0;
    let mut i = 0u64;
    while xi < 350.0 {
        x.push(xi);
        z.push(truth(xi).0 + ripple * (2.0 * PI * xi / 0.5).cos() + 2e-5 * xi);
        // a spacing that wanders ±20 % (a fixed pseudo-random sequence)
        i = i
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        xi += h * (0.8 + 0.4 * ((i >> 11) as f64 / (1u64 << 53) as f64));
    }
    MeasuredProfileSpec { x_m: x, z_m: z }
}

fn case_with(profile: MeasuredProfileSpec) -> Case {
    let mut c: Case =
        serde_json::from_value(json!({"speed_m_s": 60.0, "vehicle": {"cars": 1}})).expect("a case");
    c.track.profile = Some(profile);
    c
}

#[test]
fn the_model_follows_the_band_of_the_measured_record() {
    let mut line = String::new();
    // (spacing, ripple, allowed level, slope and curvature error of the largest value):
    // measured 5.7e-3, 3.3e-3, 5.3e-3 at 0.05 m with the ripple (the linear resampling of an
    // irregular record), 2.6e-2, 2.5e-2, 2.7e-2 at 0.25 m without (with it about 1e-1: a 0.5 m
    // wave sampled every 0.25 m aliases into the band)
    for (h, ripple, tol) in [
        (0.05, 0.001, [1.2e-2, 1e-2, 1.2e-2]),
        (0.25, 0.0, [5e-2, 5e-2, 5e-2]),
    ] {
        let model = Model::new(&case_with(record(h, ripple)).resolve().expect("valid"));
        let (mut e0, mut e1, mut e2) = (0.0f64, 0.0f64, 0.0f64);
        let (s0, s1, s2) = (
            0.0045,
            0.0045 * 2.0 * PI / 2.0,
            0.0045 * (2.0 * PI / 2.0f64).powi(2),
        );
        // over the passage after the fade-in (the level is faded in from the front axle's start
        // at −40 m over 20 m; the wheels run to 55 m), away from the record's ends
        for i in 0..=700 {
            let x = -15.0 + 0.1 * i as f64;
            let (r, r1, r2) = model.track.eval(x, tbi_solver::track::Side::Right);
            let (t, t1, t2) = truth(x);
            e0 = e0.max((r - t).abs() / s0);
            e1 = e1.max((r1 - t1).abs() / s1);
            e2 = e2.max((r2 - t2).abs() / s2);
        }
        line += &format!(" spacing {h} m, ripple {ripple} m: level {e0:.1e}, slope {e1:.1e}, curvature {e2:.1e};");
        assert!(
            e0 < tol[0] && e1 < tol[1] && e2 < tol[2],
            "{h}: {e0} {e1} {e2}"
        );
    }
    println!("measured level against its band (of the largest value):{line}");
}

#[test]
fn measured_records_that_cannot_apply_are_refused() {
    let err = |c: Case| c.resolve().unwrap_err().to_string();
    let mut bad = record(0.25, 0.0);
    bad.x_m[10] = bad.x_m[9];
    let e = err(case_with(bad));
    assert!(
        e.contains("track.profile: x_m[10]") && e.contains("increase"),
        "{e}"
    );
    let mut nan = record(0.25, 0.0);
    nan.z_m[7] = f64::NAN;
    let e = err(case_with(nan));
    assert!(e.contains("z_m[7]") && e.contains("finite"), "{e}");
    // a record that ends before the last wheel leaves the bridge
    let mut short = record(0.25, 0.0);
    let keep = short.x_m.iter().position(|&x| x > 40.0).unwrap();
    short.x_m.truncate(keep);
    short.z_m.truncate(keep);
    let e = err(case_with(short));
    assert!(e.contains("covers") && e.contains("wheels run over"), "{e}");
    // a band the spacing cannot carry
    let mut c = case_with(record(0.25, 0.0));
    c.track.profile_band_m = Some([0.3, 70.0]);
    let e = err(c);
    assert!(
        e.contains("track.profile_band_m") && e.contains("twice"),
        "{e}"
    );
    // a file name reaches the solver only through tbi's readers
    let mut c = case_with(record(0.25, 0.0));
    c.track.profile = None;
    c.track.profile_file = Some("rec.csv".into());
    let e = err(c);
    assert!(
        e.contains("track.profile_file") && e.contains("track.profile"),
        "{e}"
    );
}

#[test]
fn the_wheels_follow_a_measured_level() {
    // a moving mass on a rigid contact over a stiff short span, a measured level of one 10 m
    // cosine of 2 mm: the wheel follows the rail, N = m g − m v² r″, so the contact force swings
    // by m v² a κ² about the weight once the level is faded in (over the 40 m lead-in's first
    // 20 m)
    let (a, lambda, v, m) = (0.002, 10.0, 20.0, 5000.0);
    let kappa = 2.0 * PI / lambda;
    let x: Vec<f64> = (0..=4000).map(|i| -200.0 + 0.1 * i as f64).collect();
    let z: Vec<f64> = x.iter().map(|x| a * (kappa * x).cos()).collect();
    let mut c: Case = serde_json::from_value(json!({"speed_m_s": v,
        "bridge": {"span_m": 10.0, "first_frequency_hz": 80.0, "mass_per_length_kg_m": 1e5,
                   "modes": 1},
        "vehicle": {"model": "moving_mass", "mass_kg": m}}))
    .unwrap();
    c.track.profile = Some(MeasuredProfileSpec { x_m: x, z_m: z });
    let p = c.resolve().expect("valid");
    assert_eq!(p.track.lead_in_m, 40.0);
    let o = tbi_solver::simulate_with(&p, &Default::default()).expect("runs");
    let g = 9.81;
    let swing = m * v * v * a * kappa * kappa;
    let (hi, lo) = (o.summary.max_contact_force_n, o.summary.min_contact_force_n);
    println!(
        "a moving mass over a measured 10 m wave: contact force {lo:.2} … {hi:.2} N against \
         {:.2} … {:.2} N ({:+.1e}, {:+.1e} of the swing)",
        m * g - swing,
        m * g + swing,
        (lo - (m * g - swing)) / swing,
        (hi - (m * g + swing)) / swing
    );
    // measured 4.6e-4 and 7.7e-6 of the swing (the stiff deck's own motion)
    assert!((hi - (m * g + swing)).abs() < 5e-3 * swing, "{hi}");
    assert!((lo - (m * g - swing)).abs() < 5e-3 * swing, "{lo}");
}
