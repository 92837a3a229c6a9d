//! The train signature and the DER estimate against exact modal passages.
//!
//! `cargo test --release -p tbi-solver --test solver signature -- --nocapture` prints the
//! measured ratios.

use serde_json::{json, Value};
use tbi_solver::signature::{der_influence, signature_n, signature_peaks_m, DerSpan};
use tbi_solver::{simulate_with, Case, Options, Outcome};

fn run(v: Value, history: bool) -> Outcome {
    let case: Case = serde_json::from_value(v).expect("a valid case");
    simulate_with(
        &case.resolve().expect("valid parameters"),
        &Options {
            history,
            ..Default::default()
        },
    )
    .expect("the passage runs")
}

#[test]
fn one_axle_leaves_the_span_vibrating_as_the_der_factor_says() {
    // one force, the first mode only, no damping: after the force has left, the mid-span
    // acceleration oscillates with the amplitude (4P/(mL)) A(K)
    let (span, mass, f1, p) = (20.0, 15_000.0, 5.0, 200e3);
    // (not 40 m/s: K = 0.2 there, cos(π/2K) = 0, a cancellation speed: no free vibration)
    for speed in [47.0, 100.0, 200.0, 150.0] {
        let tail = 0.6;
        let out = run(
            json!({
                "speed_m_s": speed,
                "bridge": {"span_m": span, "first_frequency_hz": f1, "mass_per_length_kg_m": mass,
                           "damping_ratio": 0.0, "modes": 1},
                "vehicle": {"model": "moving_force", "axles_m": [0.0], "force_n": p},
                "solver": {"method": "exact_modal", "dt_s": 2e-5, "tail_s": tail},
            }),
            true,
        );
        let h = out.history.as_ref().unwrap();
        let (ct, ca) = (
            h.columns.iter().position(|c| c == "t_s").unwrap(),
            h.columns
                .iter()
                .position(|c| c == "midspan_accel_m_s2")
                .unwrap(),
        );
        let t_exit = span / speed;
        let free = h
            .data
            .chunks(h.columns.len())
            .filter(|r| r[ct] > t_exit + 1e-9)
            .map(|r| r[ca].abs())
            .fold(0.0f64, f64::max);
        let der = DerSpan {
            span_m: span,
            mass_per_length_kg_m: mass,
            first_frequency_hz: f1,
            damping_ratio: 0.0,
        }
        .acceleration_m_s2(&[(0.0, p)], speed);
        let k = speed / f1 / (2.0 * span);
        println!("K = {k:.2}: free vibration {free:.6} m/s², DER {der:.6} m/s²");
        // measured: equal to 3e-7 (the samples at Δt = 2e-5 s miss the crest by (ωΔt)²/8)
        assert!((free - der).abs() / der < 1e-5, "K = {k}: {free} vs {der}");
    }
    // the factor's limit at K = 1 is π/4, approached from both sides
    let a = |k: f64| der_influence(10.0, 20.0 * k);
    assert!((a(1.0) - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    assert!((a(1.0 + 1e-4) - a(1.0 - 1e-4)).abs() < 1e-3);
}

#[test]
fn the_signature_of_a_regular_train_peaks_at_its_period_and_its_submultiples() {
    // N equal forces every d: G(λ) = N P at λ = d/k (all in phase), undamped
    let (n, d, p) = (16, 18.0, 170e3);
    let axles: Vec<(f64, f64)> = (0..n).map(|i| (i as f64 * d, p)).collect();
    for k in 1..=3 {
        let g = signature_n(&axles, d / k as f64, 0.0);
        assert!(
            (g - n as f64 * p).abs() / (n as f64 * p) < 1e-12,
            "k = {k}: {g}"
        );
    }
    // off resonance the phases cancel: half-way between d/1 and d/2 the sum stays small
    assert!(signature_n(&axles, d / 1.5, 0.0) < 2.0 * p);
    // damping: G(d) = P (1 − r^N)/(1 − r), r = e^{−2πζ d/λ} = e^{−2πζ}
    let zeta: f64 = 0.02;
    let r = (-2.0 * std::f64::consts::PI * zeta).exp();
    let g = signature_n(&axles, d, zeta);
    let closed = p * (1.0 - r.powi(n)) / (1.0 - r);
    assert!((g - closed).abs() / closed < 1e-12, "{g} vs {closed}");
}

/// The local maxima of G over an even grid of 1/λ in [1/hi, 1/lo] a thousandth of the
/// signature's own step apart (no refinement): the reference of `signature_peaks_m`.
fn dense_peaks(axles: &[(f64, f64)], zeta: f64, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let length = axles[axles.len() - 1].0 - axles[0].0;
    let cells = ((1.0 / lo - 1.0 / hi) * 8000.0 * length).ceil() as usize;
    let dk = (1.0 / lo - 1.0 / hi) / cells as f64;
    let g: Vec<f64> = (0..=cells)
        .map(|i| signature_n(axles, 1.0 / (1.0 / hi + dk * i as f64), zeta))
        .collect();
    (1..cells)
        .filter(|&i| g[i] >= g[i - 1] && g[i] > g[i + 1])
        .map(|i| (1.0 / (1.0 / hi + dk * i as f64), g[i]))
        .collect()
}

#[test]
fn the_signature_peaks_are_the_resonances_of_regular_and_irregular_trains() {
    let zeta = 0.015;
    // a regular train, 16 coaches of 18 m with two bogies of axles 3 m apart: the peaks at
    // 18/k
    let coach = |x0: f64, len: f64| [0.0, 3.0, len - 5.0, len - 2.0].map(|x| (x0 + x, 170e3));
    let regular: Vec<(f64, f64)> = (0..16).flat_map(|i| coach(18.0 * i as f64, 18.0)).collect();
    let peaks = signature_peaks_m(&regular, zeta, (4.0, 30.0), 8, 0.1);
    println!("regular: {peaks:?}");
    // every harmonic whose signature is a tenth of the largest or more is found (the bogies'
    // pattern leaves k = 3, 0.17 MN against 3.19 MN at k = 1, below); damping moves the peaks
    // off 18/k a little (the decay between axles depends on λ)
    let top = signature_n(&regular, 18.0, zeta);
    for k in 1..=7 {
        let d = 18.0 / k as f64;
        if d < 4.0 || signature_n(&regular, d, zeta) < 0.1 * top {
            continue;
        }
        let near = peaks
            .iter()
            .map(|l| (l - d).abs() / d)
            .fold(f64::INFINITY, f64::min);
        println!("18/{k}: {near:e}");
        // measured: ≤ 2.3e-3 (k = 2)
        assert!(near < 1e-2, "18/{k}: {near:e} in {peaks:?}");
    }
    // an irregular one: coaches of 14 … 26 m in a fixed pseudo-random order; every peak found
    // is next to a local maximum of a grid a thousand times finer (within a few of its steps)
    // and at least as high, and the largest of those is found
    let lengths = [
        21.0, 14.5, 26.0, 17.2, 23.9, 19.4, 15.8, 24.6, 20.1, 16.3, 25.2, 18.8,
    ];
    let mut x0 = 0.0;
    let irregular: Vec<(f64, f64)> = lengths
        .iter()
        .flat_map(|&len| {
            let c = coach(x0, len);
            x0 += len;
            c
        })
        .collect();
    let (lo, hi) = (3.0, 40.0);
    let peaks = signature_peaks_m(&irregular, zeta, (lo, hi), 8, 0.1);
    let dense = dense_peaks(&irregular, zeta, lo, hi);
    println!("irregular: {peaks:?}");
    assert!(!peaks.is_empty() && peaks.len() <= 8);
    let mut worst = 0.0f64;
    for &l in &peaks {
        let (dl, dg) = dense
            .iter()
            .map(|&(x, g)| ((x - l).abs() / l, g))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        let g = signature_n(&irregular, l, zeta);
        worst = worst.max(dl);
        // the refined peak is at least the dense grid's value there
        assert!(g >= dg * (1.0 - 1e-12), "{l}: {g} < {dg}");
    }
    println!("irregular: farthest from a dense-grid maximum {worst:e}");
    // measured: 4.9e-6 (the dense grid's own spacing is about 3e-6 of λ)
    assert!(worst < 5e-5, "{worst:e}");
    // (the same 5e-5: measured as the worst above)
    let top = dense.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!(
        peaks.iter().any(|l| (l - top.0).abs() / top.0 < 5e-5),
        "the largest at {} missing from {peaks:?}",
        top.0
    );
    // the axles in another order: the same peaks
    let mut shuffled = irregular.clone();
    shuffled.reverse();
    shuffled.swap(3, 17);
    assert_eq!(signature_peaks_m(&shuffled, zeta, (lo, hi), 8, 0.1), peaks);
}

/// Spans 10–40 m at the lower frequency bound of EN 1991-2 Fig. 6.10 (the most resonant
/// decks), 15 t/m, ζ = 1.5 %.
fn spans() -> Vec<(f64, f64)> {
    [10.0, 15.0, 20.0, 25.0, 30.0, 40.0]
        .iter()
        .map(|&l: &f64| {
            let f = if l <= 20.0 {
                80.0 / l
            } else {
                23.58 * l.powf(-0.592)
            };
            (l, f)
        })
        .collect()
}

#[test]
fn der_estimates_of_the_peak_acceleration_against_exact_passages() {
    let trains: Vec<String> = (1..=10)
        .map(|i| format!("HSLM-A{i}"))
        .chain(["ICE-2", "Talgo-350", "Eurostar", "AVE-S103", "Shinkansen"].map(String::from))
        .collect();
    let known = tbi_solver::trains::names();
    let (mass, zeta) = (15_000.0, 0.015);
    let speeds: Vec<f64> = (0..=15).map(|i| 40.0 + 4.0 * i as f64).collect();
    let mut ratios = Vec::new();
    for name in trains
        .iter()
        .filter(|t| known.iter().any(|k| k.eq_ignore_ascii_case(t)))
    {
        for &(span, f1) in &spans() {
            let case = |v: f64| {
                json!({
                    "speed_m_s": v,
                    "bridge": {"span_m": span, "first_frequency_hz": f1,
                               "mass_per_length_kg_m": mass, "damping_ratio": zeta, "modes": 1},
                    "vehicle": {"train": name, "model": "moving_force"},
                    "solver": {"dt_s": 5e-4},
                })
            };
            let first = run(case(speeds[0]), false).summary;
            let axles: Vec<(f64, f64)> = first
                .axle_positions_m
                .iter()
                .copied()
                .zip(first.static_axle_loads_n.iter().copied())
                .collect();
            let exact = speeds
                .iter()
                .map(|&v| run(case(v), false).summary.max_midspan_accel_m_s2)
                .fold(0.0f64, f64::max);
            let der = DerSpan {
                span_m: span,
                mass_per_length_kg_m: mass,
                first_frequency_hz: f1,
                damping_ratio: zeta,
            }
            .max_acceleration(&axles, &speeds)
            .0;
            ratios.push((der / exact, name.clone(), span));
        }
    }
    ratios.sort_by(|a, b| a.0.total_cmp(&b.0));
    let q = |f: f64| ratios[((ratios.len() - 1) as f64 * f).round() as usize].0;
    println!(
        "DER / exact (first mode, max over 40-100 m/s), {} pairs: min {:.3} ({} on {} m), \
         10 % {:.3}, median {:.3}, 90 % {:.3}, max {:.3} ({} on {} m)",
        ratios.len(),
        ratios[0].0,
        ratios[0].1,
        ratios[0].2,
        q(0.1),
        q(0.5),
        q(0.9),
        ratios[ratios.len() - 1].0,
        ratios[ratios.len() - 1].1,
        ratios[ratios.len() - 1].2
    );
    // measured over 90 pairs: min 0.955 (HSLM-A5 on 40 m), median 1.064, 90 % 1.284, max 2.46
    // (HSLM-A3 on 30 m): the estimate errs on the safe side but for a few per cent, which a
    // screen's margin must cover
    assert!(
        ratios[0].0 > 0.9,
        "an estimate more than 10 % below the exact peak"
    );
    assert!((1.0..1.15).contains(&q(0.5)) && ratios[ratios.len() - 1].0 < 3.0);
}
