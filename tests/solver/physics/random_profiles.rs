//! Random profiles: spectra, phases, seeds.

use super::*;

// ---------------------------------------------------------------------------------------------
// 9. Random profiles
// ---------------------------------------------------------------------------------------------

pub(super) fn spec(class: u32, seed: u64, conv: AmplitudeConvention) -> RandomSpec {
    RandomSpec {
        spectrum: Some(SpectrumKind::FraFryba),
        class: Some(class),
        seed: Some(seed),
        amplitude: Some(conv),
        ..Default::default()
    }
}

/// Frýba's FRA PSD, restated from Frýba (1996), docs/model.md.
fn fryba_psd(a: f64, n: f64) -> f64 {
    let (n1, n2) = (0.0233, 0.131);
    a * n2 * n2 * (n * n + n1 * n1) / (n.powi(4) * (n * n + n2 * n2))
}

const FRYBA_A: [f64; 6] = [15.53e-8, 8.85e-8, 4.92e-8, 2.75e-8, 1.57e-8, 0.98e-8];

#[test]
fn random_harmonics_are_seeded_and_follow_the_spectrum() {
    let h1 = harmonics_of(&spec(4, 1, AmplitudeConvention::Paper));
    let h1b = harmonics_of(&spec(4, 1, AmplitudeConvention::Paper));
    let h2 = harmonics_of(&spec(4, 2, AmplitudeConvention::Paper));
    assert_eq!(h1, h1b, "same seed, same harmonics");
    assert_eq!(h1.amplitude, h2.amplitude);
    assert_ne!(h1.phase, h2.phase, "different seed, different phases");
    let same = h1
        .phase
        .iter()
        .zip(&h2.phase)
        .filter(|(a, b)| a == b)
        .count();
    assert_eq!(same, 0);
    assert_eq!(h1.amplitude.len(), 180);
    for p in &h1.phase {
        assert!((0.0..2.0 * PI).contains(p));
    }
    // phases look uniform: mean ≈ π, no obvious clustering
    let mean = h1.phase.iter().sum::<f64>() / 180.0;
    assert!((mean - PI).abs() < 0.5, "phase mean {mean}");
    // profiles: same seed identical, different seed different
    let p1 = RandomProfile::new(h1.clone(), 0.0, 20.0, 500.0);
    let p1b = RandomProfile::new(h1b, 0.0, 20.0, 500.0);
    let p2 = RandomProfile::new(h2, 0.0, 20.0, 500.0);
    let mut dmax: f64 = 0.0;
    for i in 0..2000 {
        let x = 0.25 * i as f64 + 0.1;
        assert_eq!(p1.eval(x), p1b.eval(x));
        dmax = dmax.max((p1.eval(x).0 - p2.eval(x).0).abs());
    }
    assert!(
        dmax > 1e-3,
        "different seeds give different profiles: {dmax}"
    );

    // amplitudes from the independently written PSD, midpoint wavenumbers (both conventions)
    let dn = (0.131 - 0.0233) / 180.0;
    let one = harmonics_of(&spec(4, 1, AmplitudeConvention::OneSided));
    for k in 0..180 {
        let nk = 0.0233 + (k as f64 + 0.5) * dn;
        assert!(rel(h1.wavenumber[k], 2.0 * PI * nk) < 1e-12);
        assert!(rel(h1.amplitude[k], (4.0 * fryba_psd(2.75e-8, nk) * dn).sqrt()) < 1e-12);
        assert!(rel(one.amplitude[k], (2.0 * fryba_psd(2.75e-8, nk) * dn).sqrt()) < 1e-12);
        assert_eq!(one.phase[k], h1.phase[k]);
    }
    // the spectrum type agrees with our formula
    let s = spectrum_of(&spec(4, 1, AmplitudeConvention::Paper));
    for n in [0.03, 0.05, 0.1, 0.13] {
        assert!(rel(s.psd(n), fryba_psd(2.75e-8, n)) < 1e-12);
    }
    // US FRA form converted to m²/(cycle/m): S(n) = 2π·1e-4·k A_v Ω_c²/(Ω²(Ω² + Ω_c²)), Ω = 2πn
    let us = spectrum_of(&RandomSpec {
        spectrum: Some(SpectrumKind::FraUs),
        class: Some(4),
        ..Default::default()
    });
    for n in [0.03, 0.05, 0.1] {
        let om = 2.0 * PI * n;
        let oc: f64 = 0.8245;
        let sv = 0.25 * 0.5376 * oc * oc / (om * om * (om * om + oc * oc));
        assert!(rel(us.psd(n), 2.0 * PI * 1e-4 * sv) < 1e-12);
    }
    // one-sided variance = ∫ S dn over the band (midpoint rule vs fine Simpson quadrature)
    let m = 200_000;
    let hq = (0.131 - 0.0233) / m as f64;
    let mut integral = fryba_psd(2.75e-8, 0.0233) + fryba_psd(2.75e-8, 0.131);
    for i in 1..m {
        integral += if i % 2 == 1 { 4.0 } else { 2.0 } * fryba_psd(2.75e-8, 0.0233 + i as f64 * hq);
    }
    integral *= hq / 3.0;
    println!(
        "one-sided variance Σa²/2 = {:.6e} m², ∫S dn = {integral:.6e} m² (rel {:.2e}); σ = {:.3} mm (paper convention {:.3} mm)",
        one.variance(),
        rel(one.variance(), integral),
        one.variance().sqrt() * 1e3,
        h1.variance().sqrt() * 1e3
    );
    // measured 1.6e-4 (midpoint rule over 180 harmonics against Simpson's rule)
    assert!(rel(one.variance(), integral) < 1e-3);
}

#[test]
fn random_profile_sample_variance_matches_theory() {
    let xlen = 50_000.0;
    let dx = 0.5;
    let n = (xlen / dx) as usize;
    for seed in [1u64, 2, 3] {
        let h = harmonics_of(&spec(4, seed, AmplitudeConvention::Paper));
        let (mut s1, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let (r, _, _) = h.eval(i as f64 * dx);
            s1 += r;
            s2 += r * r;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        let th = h.variance();
        let th_sum: f64 = h.amplitude.iter().map(|a| a * a / 2.0).sum();
        println!(
            "seed {seed}: sample variance over {xlen} m = {var:.5e} m², Σa²/2 = {th:.5e} m² (rel {:.2e}), mean {mean:.2e} m",
            rel(var, th)
        );
        assert!(rel(th, th_sum) < 1e-12);
        // measured: variance within 9.7e-4 … 1.6e-3, mean within 1.3e-4 σ (seeds 1–3)
        assert!(rel(var, th) < 0.015, "seed {seed}: {var} vs {th}");
        assert!(mean.abs() < 1e-3 * th.sqrt(), "seed {seed}: mean {mean}");
    }
}

#[test]
fn random_classes_and_conventions_scale_exactly() {
    let h4 = harmonics_of(&spec(4, 11, AmplitudeConvention::Paper));
    let h5 = harmonics_of(&spec(5, 11, AmplitudeConvention::Paper));
    let h6 = harmonics_of(&spec(6, 11, AmplitudeConvention::Paper));
    assert_eq!(h4.phase, h5.phase);
    assert_eq!(h4.phase, h6.phase);
    assert!(rel(h5.variance() / h4.variance(), FRYBA_A[4] / FRYBA_A[3]) < 1e-12);
    assert!(rel(h6.variance() / h4.variance(), FRYBA_A[5] / FRYBA_A[3]) < 1e-12);
    let one = harmonics_of(&spec(4, 11, AmplitudeConvention::OneSided));
    assert!(
        rel(h4.variance(), 2.0 * one.variance()) < 1e-12,
        "paper = 2 × one-sided variance"
    );
    // profiles are proportional (same phases, amplitudes scaled by √(A ratio))
    let (p4, p5, p6) = (
        RandomProfile::new(h4, 0.0, 0.0, 300.0),
        RandomProfile::new(h5, 0.0, 0.0, 300.0),
        RandomProfile::new(h6, 0.0, 0.0, 300.0),
    );
    let (k5, k6) = (
        (FRYBA_A[4] / FRYBA_A[3]).sqrt(),
        (FRYBA_A[5] / FRYBA_A[3]).sqrt(),
    );
    let scale = p4.harmonics.variance().sqrt();
    for i in 1..1000 {
        let x = 0.29 * i as f64;
        let (a, b, c) = (p4.eval(x), p5.eval(x), p6.eval(x));
        assert!((b.0 - k5 * a.0).abs() < 1e-12 * scale);
        assert!((c.0 - k6 * a.0).abs() < 1e-12 * scale);
        assert!((b.2 - k5 * a.2).abs() < 1e-9 * scale);
    }
}

#[test]
fn tabulated_profile_matches_direct_sum_and_fades_in() {
    let h = harmonics_of(&spec(4, 5, AmplitudeConvention::Paper));
    let (x0, fade, xhi) = (-40.0, 20.0, 400.0);
    let p = RandomProfile::new(h, x0, fade, xhi);
    // amplitude scales of r, r′, r″
    let sig: [f64; 3] = {
        let hs = &p.harmonics;
        let mut s = [0.0; 3];
        for k in 0..hs.amplitude.len() {
            let (a, w) = (hs.amplitude[k], hs.wavenumber[k]);
            s[0] += 0.5 * a * a;
            s[1] += 0.5 * (a * w).powi(2);
            s[2] += 0.5 * (a * w * w).powi(2);
        }
        [s[0].sqrt(), s[1].sqrt(), s[2].sqrt()]
    };
    let mut err = [0.0f64; 3];
    let mut state: u64 = 0x2545F4914F6CDD1D;
    for _ in 0..20_000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let x = x0 + (xhi - x0) * (state >> 11) as f64 / (1u64 << 53) as f64;
        let (a, b) = (p.eval(x), p.eval_direct(x));
        err[0] = err[0].max((a.0 - b.0).abs() / sig[0]);
        err[1] = err[1].max((a.1 - b.1).abs() / sig[1]);
        err[2] = err[2].max((a.2 - b.2).abs() / sig[2]);
    }
    println!(
        "tabulated vs direct: max error / rms: r {:.2e}, r′ {:.2e}, r″ {:.2e}",
        err[0], err[1], err[2]
    );
    // measured: 2.0e-12, 2.3e-10, 3.5e-8 of the r.m.s. values
    assert!(err[0] < 2e-11 && err[1] < 2e-9 && err[2] < 3e-7, "{err:?}");
    // zero before the start of the fade-in
    for x in [-1000.0, -41.0, -40.000001, -40.0] {
        assert_eq!(p.eval(x), (0.0, 0.0, 0.0), "x = {x}");
        assert_eq!(p.eval_direct(x), (0.0, 0.0, 0.0), "x = {x}");
    }
    // continuous (r, r′, r″) at both ends of the window
    for xe in [x0, x0 + fade] {
        for e in [1e-4, 1e-6] {
            let (a, b) = (p.eval_direct(xe - e), p.eval_direct(xe + e));
            assert!(
                (a.0 - b.0).abs() < 10.0 * e * sig[1] + 1e-15,
                "r jump at {xe}"
            );
            assert!(
                (a.1 - b.1).abs() < 10.0 * e * sig[2] + 1e-15,
                "r′ jump at {xe}"
            );
            assert!(
                (a.2 - b.2).abs() < 1e4 * e * sig[2],
                "r″ jump at {xe}: {} vs {}",
                a.2,
                b.2
            );
            let (c, d) = (p.eval(xe - e), p.eval(xe + e));
            assert!(
                (c.2 - d.2).abs() < 1e4 * e * sig[2],
                "tabulated r″ jump at {xe}"
            );
        }
    }
    // after the window the profile is the plain harmonic sum
    let x = x0 + fade + 3.3;
    let (a, b) = (p.eval_direct(x), p.harmonics.eval(x));
    assert_eq!(a, b);
}

#[test]
fn rough_track_train_starts_in_equilibrium() {
    // with roughness the front axle starts where the fade-in starts, so the first steps are at rest
    let case = Case {
        speed_m_s: Some(60.0),
        track: TrackSpec {
            random: Some(RandomSpec {
                class: Some(4),
                ..Default::default()
            }),
            ..Default::default()
        },
        ..Default::default()
    };
    let out = sim(&case, true).unwrap();
    let h = out.history.unwrap();
    let t = col(&h, "t_s");
    let a = col(&h, "car1_accel_m_s2");
    assert!(
        (t[0] + 40.0 / 60.0).abs() < 1e-9,
        "lead-in of 40 m: t0 = {}",
        t[0]
    );
    assert_eq!(a[0], 0.0);
    // the start-up is smooth: the first 10 ms are far below the later level
    let early = max_abs(&a[..40]);
    let later = max_abs(&a);
    println!("rough start: max |car1 accel| in the first 10 ms {early:.2e}, over the run {later:.3e} m/s², first step {:.2e}", a[1].abs());
    // measured: 4.1e-5 and 9.3e-10 of the run's peak
    assert!(early < 4e-4 * later, "start-up jolt: {early} vs {later}");
    assert!(a[1].abs() < 1e-8 * later, "first step: {}", a[1]);
}
