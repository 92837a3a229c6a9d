//! The train library: trains by name, as case-schema vehicles (`"vehicle": {"train": NAME}`).
//!
//! * `HSLM-A1` … `HSLM-A10`: the high-speed load models of EN 1991-2:2003 §6.4.6.1.1 and
//!   Annex E (Table E.1), point forces: a power car (axles at 0, 3, 14, 17 m), an end coach, N
//!   intermediate coaches of length D on shared (Jacobs) bogies of axle spacing d, an end
//!   coach and a power car again, every axle at P; 2N + 14 axles over 37.525 + D(N + 2) m.
//!   N, D, d, P per train are [`HSLM_A`] (EN 1991-2 Table E.1, cross-checked in the tests
//!   against two public transcriptions).
//! * `Shinkansen`: the train of the paper implemented, five 10-DOF cars after Wu & Yang (2003)
//!   4 m apart (the default vehicle).
//! * `ICE-2`, `Talgo-350`: real trains as axle loads, from the Spanish IAPF-07 Annex C
//!   (Ministerio de Fomento, *Instrucción de acciones a considerar en el proyecto de puentes de
//!   ferrocarril*, 2007), as transcribed in the xc FE package (`xcfem/xc`,
//!   `IAPF_rail_load_models.py`).
//! * `AVE-S103`: the Siemens Velaro E (ICE 3 family), eight 10-DOF cars with the suspension
//!   data of Goicolea (2014), *Simplified mechanical description of AVE S-103*, UPM, as
//!   transcribed (doubled to a plane model) in TTB-2D (Cantero, `TrainProp_AVE_S103_*`).
//! * `Eurostar`: a power car, nine trailers on ten shared (Jacobs) bogies and a power car,
//!   with the data of Doménech (2014, PhD thesis, Universitat Politècnica de València) as
//!   transcribed in TTB-2D (`TrainProp_Eurostar_*`); see `docs/parameters.md` for what was
//!   simplified.
//!
//! The library gives schema values, so a library train is checked and resolved exactly like
//! a vehicle the user writes.

use crate::input::case::{
    ArticulatedUnitSpec, AxlesUnitSpec, Car10UnitSpec, UnitSpec, VehicleModel, VehicleSpec,
};

/// One HSLM-A train: (name, N intermediate coaches, D coach length \[m\], d bogie axle
/// spacing \[m\], P axle load \[N\]). EN 1991-2:2003 Annex E, Table E.1.
pub const HSLM_A: [(&str, usize, f64, f64, f64); 10] = [
    ("HSLM-A1", 18, 18.0, 2.0, 170e3),
    ("HSLM-A2", 17, 19.0, 3.5, 200e3),
    ("HSLM-A3", 16, 20.0, 2.0, 180e3),
    ("HSLM-A4", 15, 21.0, 3.0, 190e3),
    ("HSLM-A5", 14, 22.0, 2.0, 170e3),
    ("HSLM-A6", 13, 23.0, 2.0, 180e3),
    ("HSLM-A7", 13, 24.0, 2.0, 190e3),
    ("HSLM-A8", 12, 25.0, 2.5, 190e3),
    ("HSLM-A9", 11, 26.0, 2.0, 210e3),
    ("HSLM-A10", 11, 27.0, 2.0, 210e3),
];

/// Power-car axles behind its first axle \[m\] (HSLM-A, every train).
const POWER_CAR_AXLES_M: [f64; 4] = [0.0, 3.0, 14.0, 17.0];
/// The coupling of power car and end coach behind the first axle \[m\].
const COUPLING_M: f64 = 18.7625;
/// From the coupling to the end coach's outer bogie axle \[m\].
const END_BOGIE_M: f64 = 1.7625;

/// The axle positions of an HSLM-A train with N intermediate coaches of length D on bogies of
/// axle spacing d, from its first axle \[m\], front to rear.
pub fn hslm_a_axles(n: usize, coach_m: f64, bogie_m: f64) -> Vec<f64> {
    let c1 = COUPLING_M;
    let c2 = c1 + coach_m * (n + 2) as f64;
    let mut x: Vec<f64> = POWER_CAR_AXLES_M.to_vec();
    x.extend([c1 + END_BOGIE_M, c1 + END_BOGIE_M + bogie_m]);
    for j in 1..=n + 1 {
        let centre = c1 + j as f64 * coach_m;
        x.extend([centre - 0.5 * bogie_m, centre + 0.5 * bogie_m]);
    }
    x.extend([c2 - END_BOGIE_M - bogie_m, c2 - END_BOGIE_M]);
    x.extend(POWER_CAR_AXLES_M.iter().map(|a| c2 + END_BOGIE_M + a));
    x
}

/// A library entry: its name, what it is and where its data come from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    pub name: &'static str,
    pub kind: &'static str,
    pub source: &'static str,
}

/// Every train of the library.
pub fn entries() -> Vec<Entry> {
    let mut v: Vec<Entry> = HSLM_A
        .iter()
        .map(|t| Entry {
            name: t.0,
            kind: "moving forces (load model)",
            source: "EN 1991-2:2003 Annex E, Table E.1 (HSLM-A)",
        })
        .collect();
    v.push(Entry {
        name: "HSLM-B",
        kind: "moving forces (N × 170 kN at d)",
        source: "EN 1991-2:2003 §6.4.6.1.1, Fig. 6.14 (HSLM-B; N and d given)",
    });
    v.push(Entry {
        name: "Shinkansen",
        kind: "5 × 10-DOF car (interaction model)",
        source: "Wu & Yang, Engineering Structures 25 (2003) 251-265; the paper's train",
    });
    v.push(Entry {
        name: "ICE-2",
        kind: "axle loads: 2 PC + 12 coaches",
        source: "IAPF-07 Annex C (Spain, 2007), via xcfem/xc IAPF_rail_load_models.py",
    });
    v.push(Entry {
        name: "Talgo-350",
        kind: "axle loads: 2 × (PC, 12 Talgo axles, PC)",
        source: "IAPF-07 Annex C (Spain, 2007), via xcfem/xc IAPF_rail_load_models.py",
    });
    v.push(Entry {
        name: "AVE-S103",
        kind: "8 × 10-DOF car (interaction model)",
        source: "Goicolea (2014), UPM report on the AVE S-103, via TTB-2D (Cantero) TrainProp_AVE_S103_*",
    });
    v.push(Entry {
        name: "Eurostar",
        kind: "PC + 9 articulated + PC (interaction)",
        source: "Doménech (2014), PhD thesis UPV, via TTB-2D (Cantero) TrainProp_Eurostar_*",
    });
    v
}

/// The names of the library's trains.
pub fn names() -> Vec<&'static str> {
    entries().iter().map(|e| e.name).collect()
}

/// HSLM-B's axle load \[N\] (EN 1991-2 §6.4.6.1.1(3)).
pub const HSLM_B_FORCE_N: f64 = 170e3;

/// The schema vehicle of HSLM-B with N forces at spacing d, or why not.
pub fn hslm_b(forces: usize, spacing_m: f64) -> VehicleSpec {
    VehicleSpec {
        model: Some(VehicleModel::MovingForce),
        axles_m: Some((0..forces).map(|k| k as f64 * spacing_m).collect()),
        force_n: Some(HSLM_B_FORCE_N),
        ..Default::default()
    }
}

/// The schema vehicle of a library train (names compare case-insensitively). HSLM-B needs its
/// N and d: see [`hslm_b`].
pub fn spec(name: &str) -> Option<VehicleSpec> {
    if let Some(&(_, n, d, b, p)) = HSLM_A.iter().find(|t| t.0.eq_ignore_ascii_case(name)) {
        return Some(VehicleSpec {
            model: Some(VehicleModel::MovingForce),
            axles_m: Some(hslm_a_axles(n, d, b)),
            force_n: Some(p),
            ..Default::default()
        });
    }
    if name.eq_ignore_ascii_case("Shinkansen") {
        return Some(VehicleSpec {
            model: Some(VehicleModel::Car10),
            cars: Some(5),
            ..Default::default()
        });
    }
    let units = match name.to_ascii_lowercase().as_str() {
        "ice-2" => ice2(),
        "talgo-350" => talgo350(),
        "ave-s103" => ave_s103(),
        "eurostar" => eurostar(),
        _ => return None,
    };
    Some(VehicleSpec {
        model: Some(VehicleModel::Train),
        units: Some(units),
        ..Default::default()
    })
}

fn axles(axles_m: Vec<f64>, load_n: f64, count: usize, gap_m: Option<f64>) -> UnitSpec {
    UnitSpec::Axles(AxlesUnitSpec {
        count: Some(count),
        gap_m,
        axles_m: Some(axles_m),
        loads_n: Some(vec![load_n]),
    })
}

/// ICE 2 (IAPF-07 Annex C): power cars of 4 × 195 kN (bogies 3.00 m, pivots 11.46 m), twelve
/// coaches of 4 × 112 kN (bogies 2.50 m, pivots 19.00 m) every 26.40 m, 4.85 m from a power
/// car's last axle to a coach's first.
fn ice2() -> Vec<UnitSpec> {
    let power = vec![0.0, 3.0, 11.46, 14.46];
    let coach = vec![0.0, 2.5, 19.0, 21.5];
    vec![
        axles(power.clone(), 195e3, 1, Some(4.85)),
        axles(coach.clone(), 112e3, 11, Some(4.9)),
        axles(coach, 112e3, 1, Some(4.85)),
        axles(power, 195e3, 1, None),
    ]
}

/// Talgo 350 (IAPF-07 Annex C): two rakes 7.15 m apart, each a power car (bogies 2.65 m,
/// pivots 11.00 m), 12 single Talgo axles (8.97, 9 × 13.14, 8.97 m apart) and a power car, every
/// axle 170 kN.
fn talgo350() -> Vec<UnitSpec> {
    let power = [0.0, 2.65, 11.0, 13.65];
    let mut rake: Vec<f64> = power.to_vec();
    let mut x = 13.65 + 5.48;
    rake.push(x);
    for d in std::iter::once(8.97)
        .chain(std::iter::repeat_n(13.14, 9))
        .chain(std::iter::once(8.97))
    {
        x += d;
        rake.push(x);
    }
    let rear = x + 5.47;
    rake.extend(power.iter().map(|a| rear + a));
    vec![axles(rake, 170e3, 2, Some(7.15))]
}

/// A Velaro E car of TTB-2D's data (Goicolea 2014): every car 17.375 m between pivots, 2.5 m
/// bogies, 4.90 m between cars; the middle cars 4 and 5 lighter.
fn ave_car(middle: bool, gap_m: Option<f64>) -> UnitSpec {
    UnitSpec::Car10(Car10UnitSpec {
        count: Some(1),
        gap_m,
        body_mass_kg: Some(if middle { 41_200.0 } else { 47_800.0 }),
        body_pitch_inertia_kg_m2: Some(if middle { 1_687_552.0 } else { 1_957_888.0 }),
        bogie_mass_kg: Some(3_500.0),
        bogie_pitch_inertia_kg_m2: Some(if middle { 1_372.0 } else { 1_715.0 }),
        wheelset_mass_kg: Some(1_800.0),
        secondary_stiffness_n_m: Some(7.0e5),
        secondary_damping_n_s_m: Some(4.0e4),
        primary_stiffness_n_m: Some(2.4e6),
        primary_damping_n_s_m: Some(2.0e4),
        bogie_distance_m: Some(17.375),
        axle_spacing_m: Some(2.5),
        body_cg_ratio: Some(0.5),
        bogie_cg_ratio: Some(0.5),
    })
}

fn ave_s103() -> Vec<UnitSpec> {
    let gap = Some(4.9);
    vec![
        ave_car(false, gap),
        ave_car(false, gap),
        ave_car(false, gap),
        ave_car(true, gap),
        ave_car(true, gap),
        ave_car(false, gap),
        ave_car(false, gap),
        ave_car(false, None),
    ]
}

/// A Eurostar power car of TTB-2D's data (Doménech 2014).
fn eurostar_power_car(gap_m: Option<f64>) -> UnitSpec {
    UnitSpec::Car10(Car10UnitSpec {
        count: Some(1),
        gap_m,
        body_mass_kg: Some(51_500.0),
        body_pitch_inertia_kg_m2: Some(1.05e6),
        bogie_mass_kg: Some(2_200.0),
        bogie_pitch_inertia_kg_m2: Some(1_900.0),
        wheelset_mass_kg: Some(1_700.0),
        secondary_stiffness_n_m: Some(3.26e6),
        secondary_damping_n_s_m: Some(9.0e4),
        primary_stiffness_n_m: Some(2.6e6),
        primary_damping_n_s_m: Some(1.2e4),
        bogie_distance_m: Some(14.0),
        axle_spacing_m: Some(3.0),
        body_cg_ratio: Some(0.5),
        bogie_cg_ratio: Some(0.5),
    })
}

/// Eurostar: power car, nine trailers on ten shared bogies 18.7 m apart (the intermediate
/// trailers' data, EC2–EC8 of the source, for every body), power car; the gaps from the
/// source's power-car and end-trailer overhangs.
fn eurostar() -> Vec<UnitSpec> {
    vec![
        eurostar_power_car(Some(7.075)),
        UnitSpec::Articulated(ArticulatedUnitSpec {
            count: Some(1),
            gap_m: Some(6.54),
            bodies: Some(9),
            body_mass_kg: Some(22_525.0),
            body_pitch_inertia_kg_m2: Some(810_000.0),
            pivot_spacing_m: Some(18.7),
            bogie_mass_kg: Some(2_900.0),
            bogie_pitch_inertia_kg_m2: Some(2_508.0),
            wheelset_mass_kg: Some(1_900.0),
            axle_spacing_m: Some(3.0),
            primary_stiffness_n_m: Some(2.0e6),
            primary_damping_n_s_m: Some(1.2e4),
            secondary_stiffness_n_m: Some(5.8e5),
            secondary_damping_n_s_m: Some(0.0),
            body_cg_ratio: Some(8.926 / 18.7),
        }),
        eurostar_power_car(None),
    ]
}
