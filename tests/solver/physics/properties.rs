//! Property tests.

use super::random_profiles::spec;
use super::*;

// ---------------------------------------------------------------------------------------------
// 10. Property tests
// ---------------------------------------------------------------------------------------------

fn bridge40() -> Bridge {
    let case = Case {
        bridge: BridgeSpec {
            modes: Some(40),
            ..Default::default()
        },
        ..Default::default()
    };
    Bridge::new(&params(&case).bridge)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn modal_influence_is_symmetric_and_converges_to_exact(a in 0.0f64..30.0, x in 0.0f64..30.0) {
        let b = bridge40();
        let scale = SPAN.powi(3) / (48.0 * ei());
        let m1 = b.modal_influence(a, x);
        let m2 = b.modal_influence(x, a);
        prop_assert!((m1 - m2).abs() <= 1e-12 * scale, "Maxwell symmetry: {} vs {}", m1, m2);
        let ex = influence_exact(SPAN, ei(), a, x);
        prop_assert!((m1 - ex).abs() <= 2e-5 * scale, "modal {} vs exact {}", m1, ex);
        let exc = exact_influence(SPAN, ei(), a, x);
        prop_assert!((exc - ex).abs() <= 1e-12 * scale, "crate exact {} vs ours {}", exc, ex);
    }

    #[test]
    fn tabulated_profile_agrees_with_direct_sum(seed in 0u64..1000, x in 0.0f64..200.0) {
        let h = harmonics_of(&spec(4, seed, AmplitudeConvention::Paper));
        let sd = h.variance().sqrt();
        let p = RandomProfile::new(h, -1.0, 0.0, 201.0);
        let (a, b) = (p.eval(x), p.eval_direct(x));
        prop_assert!((a.0 - b.0).abs() <= 1e-9 * sd, "r {} vs {}", a.0, b.0);
    }
}

/// The mode shapes the step loop uses (sin jθ by blocks of four modes rotated by 4θ, the
/// wheels' θ by angle subtraction from the front axle's) against direct sines and cosines,
/// for mode counts that fill the blocks partly and wholly, every wheel on the span.
#[test]
fn mode_shapes_by_recurrence_match_direct_sines() {
    for modes in [1, 2, 3, 5, 20, 80] {
        let mut case = Case::default();
        case.bridge.modes = Some(modes);
        case.speed_m_s = Some(20.0);
        let m = model_of(&case);
        let l = m.bridge.length_m;
        let mut kin = Kinematics::new(&m);
        let mut worst: f64 = 0.0;
        let mut seen = 0;
        for step in 0..4000 {
            let t = step as f64 * 1.37e-3 * m.t_end_s;
            kin.update(&m, t, Side::Left);
            // the AVX lanes give the same bits
            if tbi_solver::uses_avx2() {
                let mut k2 = Kinematics::new(&m);
                k2.update_widest(&m, t, Side::Left);
                assert_eq!(k2.on, kin.on);
                for i in 0..kin.on.len() {
                    for (p, q) in [(kin.phi(i), k2.phi(i)), (kin.dphi(i), k2.dphi(i))] {
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(p), bits(q));
                    }
                }
            }
            for (i, &k) in kin.on.iter().enumerate() {
                let x = m.wheel_x(k, t);
                for j in 0..modes {
                    let kj = (j + 1) as f64 * PI / l;
                    let (s, c) = (kj * x).sin_cos();
                    worst = worst.max((kin.phi(i)[j] - s).abs());
                    worst = worst.max((kin.dphi(i)[j] / kj - c).abs());
                }
                seen += 1;
            }
        }
        println!(
            "{modes} modes: max |error| of φ and φ′/(jπ/L) {worst:.2e} over {seen} wheel positions"
        );
        assert!(seen > 1000);
        // a few ulp per rotation, n/4 rotations
        assert!(
            worst < 1e-14 * (1.0 + modes as f64 / 4.0),
            "{modes} modes: {worst:e}"
        );
    }
}
