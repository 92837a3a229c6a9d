//! EN 1991-2:2003 checks on trains.
//!
//! * Annex E.1: the limits within which the HSLM load models cover a real train (§6.4.6.1.1(6):
//!   a train outside them needs its own dynamic analysis): axle load P ≤ 170 kN, bogie axle
//!   spacing 2.5 ≤ d_BA ≤ 3.5 m, coach length 18 ≤ D ≤ 27 m (Table E.1, articulated and
//!   conventional trains), train length ≤ 400 m, total weight ≤ 10 000 kN, unsprung axle mass
//!   ≤ 2 t, and D/d_BA and (d_BS − d_BA)/d_BA not close to an integer (reported, not judged).
//!
//! What a vehicle model cannot tell (the bogies of a group of axle loads) is reported as not
//! determinable, never as covered.

use crate::input::params::{UnitModel, VehicleParams};

/// One limit of Annex E.1 against a train.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitCheck {
    /// What is checked, with the clause.
    pub name: &'static str,
    /// The limit as text ("≤ 170 kN").
    pub limit: &'static str,
    /// The train's governing value, in the unit of the limit (None: not determinable).
    pub value: Option<f64>,
    pub unit: &'static str,
    /// Whether the value is within the limit (None: not determinable or not judged).
    pub covered: Option<bool>,
}

/// The Annex E.1 checks of a vehicle.
pub fn annex_e_checks(v: &VehicleParams) -> Vec<LimitCheck> {
    let (_, loads) = v.static_axles();
    let p_max = loads.iter().copied().fold(0.0, f64::max);
    let weight = loads.iter().sum::<f64>();
    let length = v.length_m();
    // bogie axle spacing, unsprung mass and coach length of the car units (a conventional
    // car's length is its axle span plus the gap; an articulated coach's is its pivot spacing)
    let cars: Vec<(f64, f64, f64)> = match v {
        VehicleParams::Train(t) => t
            .units
            .iter()
            .filter_map(|u| match &u.model {
                UnitModel::Car10(c) => Some((
                    c.axle_spacing_m,
                    c.wheelset_mass_kg,
                    u.model.axle_span_m() + u.gap_m,
                )),
                UnitModel::Articulated(a) => {
                    Some((a.axle_spacing_m, a.wheelset_mass_kg, a.pivot_spacing_m))
                }
                UnitModel::Axles(_) => None,
            })
            .collect(),
        _ => Vec::new(),
    };
    let coach: Vec<f64> = cars.iter().map(|c| c.2).collect();
    let range = |v: &[f64]| -> Option<(f64, f64)> {
        (!v.is_empty()).then(|| {
            (
                v.iter().copied().fold(f64::INFINITY, f64::min),
                v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            )
        })
    };
    let d_ba = range(&cars.iter().map(|c| c.0).collect::<Vec<_>>());
    let d_coach = range(&coach);
    let unsprung = range(&cars.iter().map(|c| c.1).collect::<Vec<_>>());
    let mut out = vec![
        LimitCheck {
            name: "axle load P (E.1)",
            limit: "≤ 170 kN",
            value: Some(p_max / 1e3),
            unit: "kN",
            covered: Some(p_max <= 170e3 * (1.0 + 1e-12)),
        },
        LimitCheck {
            name: "total weight (E.1)",
            limit: "≤ 10 000 kN",
            value: Some(weight / 1e3),
            unit: "kN",
            covered: Some(weight <= 10_000e3),
        },
        LimitCheck {
            name: "train length, first to last axle (E.1)",
            limit: "≤ 400 m",
            value: Some(length),
            unit: "m",
            covered: Some(length <= 400.0),
        },
    ];
    let worst_of = |r: Option<(f64, f64)>, lo: f64, hi: f64| -> (Option<f64>, Option<bool>) {
        match r {
            None => (None, None),
            Some((a, b)) => {
                let out_lo = a < lo - 1e-9;
                let value = if out_lo { a } else { b };
                (Some(value), Some(a >= lo - 1e-9 && b <= hi + 1e-9))
            }
        }
    };
    let (v_dba, c_dba) = worst_of(d_ba, 2.5, 3.5);
    out.push(LimitCheck {
        name: "bogie axle spacing d_BA (E.1)",
        limit: "2.5 … 3.5 m",
        value: v_dba,
        unit: "m",
        covered: c_dba,
    });
    let (v_d, c_d) = worst_of(d_coach, 18.0, 27.0);
    out.push(LimitCheck {
        name: "coach length D (Table E.1, conventional/articulated)",
        limit: "18 … 27 m",
        value: v_d,
        unit: "m",
        covered: c_d,
    });
    out.push(LimitCheck {
        name: "unsprung axle mass (E.1)",
        limit: "≤ 2 t",
        value: unsprung.map(|(_, b)| b / 1e3),
        unit: "t",
        covered: unsprung.map(|(_, b)| b <= 2000.0),
    });
    // D/d_BA: how far from an integer (reported; the standard gives no number for "close")
    let ratio = match (d_coach, d_ba) {
        (Some((_, d)), Some((_, b))) => Some(d / b),
        _ => None,
    };
    out.push(LimitCheck {
        name: "D/d_BA, not close to an integer (E.1; not judged)",
        limit: "not an integer",
        value: ratio,
        unit: "-",
        covered: None,
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::case::{Case, VehicleSpec};

    fn checks(v: VehicleSpec) -> Vec<LimitCheck> {
        let case = Case {
            vehicle: v,
            ..Default::default()
        };
        annex_e_checks(&case.resolve().unwrap().vehicle)
    }

    fn covered(c: &[LimitCheck], name: &str) -> Option<bool> {
        c.iter().find(|k| k.name.starts_with(name)).unwrap().covered
    }

    #[test]
    fn annex_e_limits() {
        // the paper's cars: R = 134.765 kN, d_BA = 2.5 m, D = 24 m, m_w = 1.78 t
        let c = checks(VehicleSpec::default());
        assert!(c.iter().all(|k| k.covered != Some(false)), "{c:?}");
        let p = c[0].value.unwrap();
        assert!((p - 134.764875).abs() < 1e-9);
        // a heavy car: (½(½·80 t + 3.04 t) + 1.78 t) g = 228.6 kN > 170 kN
        let heavy = checks(VehicleSpec {
            body_mass_kg: Some(80_000.0),
            ..Default::default()
        });
        assert_eq!(covered(&heavy, "axle load"), Some(false));
        // a 2 m bogie, a 3 m unsprung... each limit on its own
        let short = checks(VehicleSpec {
            axle_spacing_m: Some(2.0),
            ..Default::default()
        });
        assert_eq!(covered(&short, "bogie axle spacing"), Some(false));
        let long = checks(VehicleSpec {
            cars: Some(20),
            ..Default::default()
        });
        assert_eq!(covered(&long, "train length"), Some(false)); // 20·24 − 4 = 476 m
                                                                 // HSLM-A1 itself: P = 170 kN and 397.525 m are within; its bogies are not modelled
        let a1 = checks(VehicleSpec {
            train: Some("HSLM-A1".into()),
            ..Default::default()
        });
        assert_eq!(covered(&a1, "axle load"), Some(true));
        assert_eq!(covered(&a1, "train length"), Some(true));
        assert_eq!(covered(&a1, "bogie axle spacing"), None);
    }
}

/// Bridge types of EN 1991-2 Table 6.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BridgeType {
    SteelComposite,
    PrestressedConcrete,
    ReinforcedConcrete,
}

/// The lower limit of the damping ratio ζ of EN 1991-2:2003 Table 6.6 for a span L \[m\], as
/// a ratio (not %): steel and composite 0.5 + 0.125(20 − L) % for L < 20 m, else 0.5 %;
/// prestressed concrete 1.0 + 0.07(20 − L) %, else 1.0 %; filler beam and reinforced concrete
/// 1.5 + 0.07(20 − L) %, else 1.5 %.
pub fn table_6_6_damping(kind: BridgeType, span_m: f64) -> f64 {
    let short = (20.0 - span_m).max(0.0);
    let percent = match kind {
        BridgeType::SteelComposite => 0.5 + 0.125 * short,
        BridgeType::PrestressedConcrete => 1.0 + 0.07 * short,
        BridgeType::ReinforcedConcrete => 1.5 + 0.07 * short,
    };
    percent / 100.0
}

/// The additional damping Δζ for vehicle–bridge interaction that EN 1991-2 §6.4.6.3.1(3),
/// Eq. (6.13), allows with moving-force models only, spans L < 30 m, as a ratio:
/// Δζ = (0.0187 L − 0.00064 L²) / (1 − 0.0441 L − 0.0044 L² + 0.000255 L³) %; 0 from 30 m.
/// (Recalled from the standard, not read verbatim: docs/parameters.md says so.)
pub fn additional_damping(span_m: f64) -> f64 {
    if !(span_m > 0.0 && span_m < 30.0) {
        return 0.0;
    }
    let l = span_m;
    let percent =
        (0.0187 * l - 0.00064 * l * l) / (1.0 - 0.0441 * l - 0.0044 * l * l + 0.000255 * l * l * l);
    percent / 100.0
}

#[cfg(test)]
mod damping_tests {
    use super::*;

    #[test]
    fn table_6_6_and_the_additional_damping() {
        use BridgeType::*;
        // at and beyond 20 m the constants, below it the slopes (Table 6.6)
        for (k, at20) in [
            (SteelComposite, 0.005),
            (PrestressedConcrete, 0.010),
            (ReinforcedConcrete, 0.015),
        ] {
            assert!((table_6_6_damping(k, 20.0) - at20).abs() < 1e-15);
            assert!((table_6_6_damping(k, 45.0) - at20).abs() < 1e-15);
        }
        assert!((table_6_6_damping(SteelComposite, 10.0) - 0.01750).abs() < 1e-15);
        assert!((table_6_6_damping(PrestressedConcrete, 10.0) - 0.0170).abs() < 1e-15);
        assert!((table_6_6_damping(ReinforcedConcrete, 5.0) - 0.0255).abs() < 1e-15);
        // Δζ: zero at 0 and from 30 m; the curve of Fig. 6.15 peaks near 0.65 % around 15 m
        assert_eq!(additional_damping(30.0), 0.0);
        let peak = (1..300)
            .map(|i| (i as f64 * 0.1, additional_damping(i as f64 * 0.1)))
            .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        assert!((peak.1 - 0.0065).abs() < 0.0005, "{peak:?}");
        assert!((peak.0 - 15.0).abs() < 3.0, "{peak:?}");
    }
}
