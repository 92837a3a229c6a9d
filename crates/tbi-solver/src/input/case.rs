//! The case schema: one train at one speed over one bridge on one track, as the user writes it.
//!
//! Every field is optional (absent = the default named in [`crate::input::params::defaults`], the
//! paper's case) and unknown fields are rejected. This file holds only the schema: no default
//! value, no range and no physical formula lives here. [`Case::resolve`] checks every field
//! once and turns the case into plain resolved [`crate::input::params::Params`].
//!
//! Units are SI and in the field names. Vertical displacements are positive **downward**;
//! pitch angles are positive when the **leading** end of a body moves down.

use serde::{Deserialize, Serialize};

/// One simulation case (`tbi simulate CASE.json`). See `docs/model.md` for the model and the
/// README's "Case schema" for every field.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Case {
    /// Train speed v \[m/s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_m_s: Option<f64>,
    pub bridge: BridgeSpec,
    pub vehicle: VehicleSpec,
    pub track: TrackSpec,
    pub solver: SolverSpec,
    /// The wheel–rail contact (default rigid and permanent).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactSpec>,
}

/// The wheel–rail contact model as written (`contact`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactModel {
    /// Rigid and permanent: each wheel follows the rail (the paper's model).
    #[default]
    Rigid,
    /// A unilateral linear spring: F = max(0, R + k_c δ′).
    Linear,
    /// Hertz: F = C_H δ^{3/2} for δ > 0, else 0.
    Hertz,
}

/// `contact` of a case.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSpec {
    /// `"rigid"` (default), `"linear"` or `"hertz"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<ContactModel>,
    /// Hertz: C_H \[N/m^1.5\]. Exclusive with `wheel_radius_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hertz_coefficient_n_m1_5: Option<f64>,
    /// Hertz (and the default linear stiffness): the wheel radius R \[m\], C_H from Zhai's
    /// G = 4.57 R^−0.149 × 10⁻⁸ m/N^{2/3}, C_H = G^{−3/2}. Default 0.46 m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel_radius_m: Option<f64>,
    /// Linear: k_c \[N/m\]. Default the Hertz tangent at each wheel's static load,
    /// 1.5 C_H^{2/3} R_k^{1/3}.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_n_m: Option<f64>,
    /// Out-of-round wheels (linear or Hertz contact only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel_defects: Option<Vec<WheelDefectSpec>>,
}

/// The shape of a wheel flat.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FlatShape {
    /// A fresh flat (a chord): the wheel centre's path over it.
    #[default]
    Fresh,
    /// A worn flat: a haversine of depth l²/(16R) over its length.
    Rounded,
}

/// One out-of-round wheel: `car` (1 = the first unit of the train: a car, an articulated set
/// or a group of axles) and `wheelset` (1 = that unit's first axle).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum WheelDefectSpec {
    /// A flat of length l.
    Flat {
        car: usize,
        wheelset: usize,
        length_m: f64,
        #[serde(default)]
        shape: FlatShape,
        /// The wheel's angle at the start, from the flat's centre to the contact point
        /// \[°\] (0: the flat meets the rail after one revolution).
        #[serde(default)]
        phase_deg: f64,
        /// This wheel's radius \[m\] (default `contact.wheel_radius_m`, else 0.46 m).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wheel_radius_m: Option<f64>,
    },
    /// A polygonal wheel: radius R + a cos(nθ + φ).
    Polygon {
        car: usize,
        wheelset: usize,
        order: usize,
        amplitude_m: f64,
        #[serde(default)]
        phase_deg: f64,
        /// This wheel's radius \[m\] (default `contact.wheel_radius_m`, else 0.46 m).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wheel_radius_m: Option<f64>,
    },
}

/// Modal damping as written: one ratio for every mode, or one per mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Damping {
    Uniform(f64),
    PerMode(Vec<f64>),
}

/// One value for every span, or one per span.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerSpan {
    One(f64),
    Each(Vec<f64>),
}

impl From<f64> for PerSpan {
    fn from(x: f64) -> PerSpan {
        PerSpan::One(x)
    }
}

pub use crate::beam::span::Continuity;

/// Euler–Bernoulli bridge: one simply supported span, a series of simply supported spans, or
/// a beam continuous over its supports.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BridgeSpec {
    /// Span L \[m\] of a one-span bridge (shorthand for `spans_m: [L]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub span_m: Option<f64>,
    /// Spans L₁, L₂, … \[m\] from the left end. Exclusive with `span_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spans_m: Option<Vec<f64>>,
    /// How the spans join: `"simply_supported"` (default) or `"continuous"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuity: Option<Continuity>,
    /// Young's modulus E \[Pa\], one or one per span. Exclusive with `first_frequency_hz`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub youngs_modulus_pa: Option<PerSpan>,
    /// Second moment of area I \[m⁴\], one or one per span. Exclusive with
    /// `first_frequency_hz`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_moment_m4: Option<PerSpan>,
    /// Mass per length m \[kg/m\], one or one per span.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_per_length_kg_m: Option<PerSpan>,
    /// First bending frequency f₁ \[Hz\] of a one-span bridge; when given, EI follows from it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_frequency_hz: Option<f64>,
    /// Damping ratio ξ \[-\]: one value; or, on one span, one per mode; or, on several
    /// spans, one per span.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<Damping>,
    /// Number of modes: of the span, of each span of a series, of the whole continuous beam.
    /// Exclusive with `max_frequency_hz`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modes: Option<usize>,
    /// Keep every mode up to this frequency \[Hz\] instead of a count.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_frequency_hz: Option<f64>,
    /// Number of equally spaced interior points (i·L/(p+1)) of each span where the deck
    /// acceleration is tracked for its maximum over the span.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deck_points: Option<usize>,
    /// Upper frequency \[Hz\] of the modes kept in the EN 1990 A2.4.4.2.1 deck acceleration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deck_accel_cutoff_hz: Option<f64>,
    /// Sections x \[m\] from the bridge's left end where the force outputs
    /// (`solver.force_outputs`) add the bending moment and the shear (just right of x); each
    /// strictly inside a span, at most 100.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sections_m: Option<Vec<f64>>,
}

/// Which vehicle model runs over the bridge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VehicleModel {
    /// Constant forces (no inertia), one per axle.
    MovingForce,
    /// Unsprung masses in permanent contact, one per axle.
    MovingMass,
    /// One sprung mass on a spring and damper, with an optional unsprung (wheel) mass.
    SprungMass,
    /// A train of identical 10-DOF cars.
    Car10,
    /// A train composed of units (`units`): 10-DOF cars and groups of moving axle loads.
    Train,
}

impl VehicleModel {
    /// The schema name of the model.
    pub fn name(self) -> &'static str {
        match self {
            VehicleModel::MovingForce => "moving_force",
            VehicleModel::MovingMass => "moving_mass",
            VehicleModel::SprungMass => "sprung_mass",
            VehicleModel::Car10 => "car10",
            VehicleModel::Train => "train",
        }
    }
}

/// A spec struct of the schema with the car parameters of [`car_schema`](crate::input::car_schema)
/// appended (all optional, left out of the JSON when absent) and its `car10_fields()`:
/// `shared` appends the parameters an articulated set takes, `car10` those of a 10-DOF car.
macro_rules! spec_with_car_fields {
    (
        ($(#[$sm:meta])* pub struct $name:ident { $($(#[$fm:meta])* pub $f:ident: $t:ty,)* },
         $which:ident)
        shared [$($s:ident: $sk:ident = $sd:ident, $sdoc:literal;)*]
        car10 [$($c:ident: $ck:ident = $cd:ident, $cdoc:literal;)*]
    ) => {
        spec_with_car_fields!(@struct $which ($(#[$sm])*) $name [$($(#[$fm])* pub $f: $t,)*]
            [$($s $sdoc)*] [$($c $cdoc)*]);
    };
    (@struct car10 ($($sm:tt)*) $name:ident [$($field:tt)*] [$($s:ident $sdoc:literal)*]
        [$($c:ident $cdoc:literal)*]) => {
        $($sm)*
        pub struct $name {
            $($field)*
            $(
                #[doc = $sdoc]
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $s: Option<f64>,
            )*
            $(
                #[doc = $cdoc]
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $c: Option<f64>,
            )*
        }

        impl $name {
            /// Its car parameters as written.
            pub fn car10_fields(&self) -> Car10Fields {
                Car10Fields {
                    $($s: self.$s,)*
                    $($c: self.$c,)*
                }
            }
        }
    };
    (@struct shared ($($sm:tt)*) $name:ident [$($field:tt)*] [$($s:ident $sdoc:literal)*]
        [$($c:ident $cdoc:literal)*]) => {
        $($sm)*
        pub struct $name {
            $($field)*
            $(
                #[doc = $sdoc]
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $s: Option<f64>,
            )*
        }

        impl $name {
            /// Its car parameters as written (those of a 10-DOF car only absent).
            pub fn car10_fields(&self) -> Car10Fields {
                Car10Fields {
                    $($s: self.$s,)*
                    $($c: None,)*
                }
            }
        }
    };
}

/// The car parameters as written (a car10 unit's, an articulated unit's or the car10
/// shorthand's), one field per entry of the car table.
macro_rules! car_fields_struct {
    (() shared [$($s:ident: $sk:ident = $sd:ident, $sdoc:literal;)*]
        car10 [$($c:ident: $ck:ident = $cd:ident, $cdoc:literal;)*]) => {
        /// The car parameters as written (a car10 unit's, an articulated unit's or the car10
        /// shorthand's).
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct Car10Fields {
            $(#[doc = $sdoc] pub $s: Option<f64>,)*
            $(#[doc = $cdoc] pub $c: Option<f64>,)*
        }

        impl Car10Fields {
            /// Each parameter's schema name and whether it is given.
            pub fn given(&self) -> impl Iterator<Item = (&'static str, bool)> {
                [$((stringify!($s), self.$s.is_some()),)* $((stringify!($c), self.$c.is_some()),)*]
                    .into_iter()
            }
        }
    };
}

crate::input::car_schema::car_table!(car_fields_struct!());

crate::input::car_schema::car_table!(spec_with_car_fields!(
    /// Vehicle parameters as written. Which fields apply depends on `model`; a field given for a
    /// model it does not belong to is an error.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    pub struct VehicleSpec {
        #[serde(skip_serializing_if = "Option::is_none")]
        pub model: Option<VehicleModel>,
        /// A train of the library (`tbi trains`), e.g. "HSLM-A4", in its own model; with
        /// `model: "moving_force"` its static axle loads as moving forces.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub train: Option<String>,
        /// The units of a `train` model, front to rear.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub units: Option<Vec<UnitSpec>>,
        /// The N forces and their spacing d of `train: "HSLM-B"` (EN 1991-2 Fig. 6.14 gives them
        /// from the span; tbi takes them as given).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub hslm_b: Option<HslmBSpec>,
        // --- moving_force / moving_mass ---
        /// Axle force \[N\] (moving_force).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub force_n: Option<f64>,
        /// Axle positions behind the first axle \[m\] (moving_force, moving_mass).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub axles_m: Option<Vec<f64>>,
        // --- moving_mass / sprung_mass ---
        /// Mass per axle (moving_mass) or sprung mass (sprung_mass) \[kg\].
        #[serde(skip_serializing_if = "Option::is_none")]
        pub mass_kg: Option<f64>,
        /// Suspension stiffness \[N/m\] (sprung_mass).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub stiffness_n_m: Option<f64>,
        /// Suspension damping \[N·s/m\] (sprung_mass).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub damping_n_s_m: Option<f64>,
        /// Unsprung (wheel) mass \[kg\] (sprung_mass).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub unsprung_mass_kg: Option<f64>,
        // --- car10 ---
        /// Number of identical cars N_v.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub cars: Option<usize>,
        /// Distance from the rear axle of one car to the front axle of the next \[m\].
        #[serde(skip_serializing_if = "Option::is_none")]
        pub gap_m: Option<f64>,
    },
    car10
));

/// HSLM-B: N point forces of 170 kN at a uniform spacing d.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HslmBSpec {
    /// N, the number of forces.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forces: Option<usize>,
    /// d, their spacing \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing_m: Option<f64>,
}

/// One unit of a `train`, by its `type`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum UnitSpec {
    /// A 10-DOF car; every car10 parameter may be given (absent = the default car's).
    Car10(Car10UnitSpec),
    /// An articulated set: n bodies on n + 1 two-axle bogies, the inner bogies shared (Jacobs
    /// bogies); absent parameters are the default car's.
    Articulated(ArticulatedUnitSpec),
    /// A group of moving axle loads (no inertia): a load model or a locomotive as forces.
    Axles(AxlesUnitSpec),
}

crate::input::car_schema::car_table!(spec_with_car_fields!(
    /// An articulated set as a train unit, `count` times.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    pub struct ArticulatedUnitSpec {
        /// How many of this unit in a row.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub count: Option<usize>,
        /// From this unit's rear axle to the next unit's front axle \[m\].
        #[serde(skip_serializing_if = "Option::is_none")]
        pub gap_m: Option<f64>,
        /// Number of bodies n (n + 1 bogies).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub bodies: Option<usize>,
        /// Distance between the two bogie pivots of one body \[m\].
        #[serde(skip_serializing_if = "Option::is_none")]
        pub pivot_spacing_m: Option<f64>,
    },
    shared
));

crate::input::car_schema::car_table!(spec_with_car_fields!(
    /// A 10-DOF car as a train unit, `count` times.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    pub struct Car10UnitSpec {
        /// How many of this unit in a row.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub count: Option<usize>,
        /// From this unit's rear axle to the next unit's front axle \[m\].
        #[serde(skip_serializing_if = "Option::is_none")]
        pub gap_m: Option<f64>,
    },
    car10
));

/// Moving axle loads as a train unit, `count` times.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AxlesUnitSpec {
    /// How many of this unit in a row.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// From this unit's rear axle to the next unit's front axle \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap_m: Option<f64>,
    /// Axle positions behind the unit's first axle \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axles_m: Option<Vec<f64>>,
    /// Load of each axle \[N\] (one value for all, or one per axle).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loads_n: Option<Vec<f64>>,
}

/// Track: random roughness and/or deterministic defects, both optional (absent = smooth).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub defects: Option<DefectSpec>,
    /// Length of track before the bridge on which the train starts \[m\] (front axle at
    /// x = −lead_in_m at the start).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lead_in_m: Option<f64>,
    /// How each axle load reaches the deck through rails, sleepers and ballast (moving
    /// forces): `none` (default, a point load), `three_point` (EN 1991-2 §6.4.6.4: 25 / 50 / 25 %
    /// at −a, 0, +a), `five_point` (the five sleeper reactions of a rail on a Winkler
    /// foundation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_distribution: Option<LoadDistribution>,
    /// Sleeper spacing a \[m\] of the distribution. Default 0.6 m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sleeper_spacing_m: Option<f64>,
    /// Bending stiffness EI of one rail \[N·m²\] (five_point). Default 210 GPa × 30.38e-6 m⁴
    /// (a 60E1 rail).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rail_bending_stiffness_n_m2: Option<f64>,
    /// Stiffness of one rail seat (pad, sleeper, ballast) \[N/m\] (five_point). Default 100e6.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rail_seat_stiffness_n_m: Option<f64>,
    /// A measured longitudinal level of the rail: a CSV file with the columns `x_m` (position,
    /// the bridge's left end at 0) and `z_m` (the level, positive downward), read by tbi's
    /// command line, studies and Python (relative to the case or study file) into
    /// `track.profile`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile_file: Option<String>,
    /// A measured level given inline (what `profile_file` is read into).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<MeasuredProfileSpec>,
    /// The wavelengths \[λ_min, λ_max\] kept of the measured level \[m\]. Default \[1, 70\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile_band_m: Option<[f64; 2]>,
    /// A track between wheel and deck: the rail a beam on discrete rail seats (pad, sleeper,
    /// ballast) over the bridge and its approaches (needs `contact.model` linear or hertz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub structure: Option<TrackStructureSpec>,
}

/// `track.structure`: the rail, its seats and the layers under them, per rail seat of the one
/// rail line of the 2-D model (both rails of an axle together).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackStructureSpec {
    /// `ballasted` (rail, pad, sleeper, ballast mass, subgrade) or `slab` (rail, pad, the
    /// sleeper or slab block on a support layer). Default ballasted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<TrackStructureKind>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rail: Option<RailSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pad: Option<LayerSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sleeper: Option<SleeperSpec>,
    /// The ballast under each sleeper: its mass and the spring–damper from the sleeper to it
    /// (ballasted only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ballast: Option<BallastSpec>,
    /// The layer from the lowest mass to the ground on the approaches.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub subgrade: Option<LayerSpec>,
    /// The layer from the lowest mass to the deck on the bridge (default: the subgrade's
    /// values for ballasted track, 240 MN/m and 1.2 MN·s/m for slab track).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deck_layer: Option<LayerSpec>,
    /// Track modelled before and after the bridge \[m\] (default: as much as the passage
    /// needs, every wheel at least 15 m from a free rail end).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub approach_m: Option<f64>,
}

/// A measured level of the rail: positions (increasing) and levels (positive downward) \[m\].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredProfileSpec {
    pub x_m: Vec<f64>,
    pub z_m: Vec<f64>,
}

/// The kind of track structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackStructureKind {
    Ballasted,
    Slab,
}

/// `track.structure.rail`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RailSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub youngs_modulus_pa: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_moment_m4: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_per_length_kg_m: Option<f64>,
}

/// A spring–damper layer per rail seat.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LayerSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_n_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_n_s_m: Option<f64>,
}

/// `track.structure.sleeper`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SleeperSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing_m: Option<f64>,
}

/// `track.structure.ballast`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BallastSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_n_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_n_s_m: Option<f64>,
}

/// How an axle load reaches the deck (`track.load_distribution`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadDistribution {
    None,
    ThreePoint,
    FivePoint,
}

/// Spectrum family of the random roughness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumKind {
    /// Frýba's six-class FRA form S(n) = A n₂²(n² + n₁²)/(n⁴(n² + n₂²)).
    FraFryba,
    /// US FRA vertical-profile form S_v(Ω) = k A_v Ω_c²/(Ω²(Ω² + Ω_c²)).
    FraUs,
    /// Frýba's form with user-given A, n₁, n₂.
    Custom,
}

/// How the harmonic amplitudes follow from the PSD.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AmplitudeConvention {
    /// a_k = √(4 S(n_k) Δn): the paper's Eq. (27); variance 2∫S dn.
    Paper,
    /// a_k = √(2 S(n_k) Δn): one-sided PSD; variance ∫S dn.
    OneSided,
}

/// Random roughness by spectral representation r(x) = Σ a_k cos(2π n_k x + φ_k).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spectrum: Option<SpectrumKind>,
    /// FRA class 1 (worst) … 6 (best) for `fra_fryba` and `fra_us`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub class: Option<u32>,
    /// Roughness coefficient A \[m³/cycle\] (custom only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roughness_coefficient_m3_cycle: Option<f64>,
    /// n₁ \[cycle/m\] (custom only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n1_cycle_m: Option<f64>,
    /// n₂ \[cycle/m\] (custom only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n2_cycle_m: Option<f64>,
    /// Seed of the phase stream (ChaCha8, portable).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Number of harmonics N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub harmonics: Option<usize>,
    /// Lower band limit \[cycle/m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n_min_cycle_m: Option<f64>,
    /// Upper band limit \[cycle/m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n_max_cycle_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<AmplitudeConvention>,
    /// Length over which the roughness fades in, from the train's start position \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fade_in_m: Option<f64>,
}

/// Deterministic defects after the paper's Eqs. (29)–(32): cosine dips of depth ζ and length η.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DefectSpec {
    /// Depth ζ \[m\], positive = a dip.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depth_m: Option<f64>,
    /// Length η \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// Position B of the first defect from the left support \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_m: Option<f64>,
    /// Rail length A between two defects \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing_m: Option<f64>,
    /// Number of defects, overriding N_i + 1 of Eq. (32).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
}

/// Time integration.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSpec {
    /// Time step Δt \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt_s: Option<f64>,
    /// Newmark β.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub newmark_beta: Option<f64>,
    /// Newmark γ.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub newmark_gamma: Option<f64>,
    /// Free-vibration tail after the last axle leaves the bridge \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tail_s: Option<f64>,
    /// Split a step where a wheel enters/leaves the span or a defect edge, and restart the
    /// accelerations from equilibrium there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub split_events: Option<bool>,
    /// Treat a negative contact force as a failed solve.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fail_on_contact_loss: Option<bool>,
    /// How a passage is integrated: `auto` (the exact modal solver for moving forces unless a
    /// Newmark setting is given, else Newmark), `newmark`, or `exact_modal`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<SolverMethod>,
    /// The exact modal solver's static (mode-acceleration) correction of the deflections and
    /// end rotations. Default true.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_correction: Option<bool>,
    /// Also report the dynamic bending moments at mid-span, the shears next to the supports,
    /// the support reactions and (continuous decks) the support moments, each with its static
    /// value under the same train (`summary.forces`): from the modal load of the moving forces
    /// (exact modal solver) or the wheels' contact forces (Newmark). Default false.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_outputs: Option<bool>,
}

/// The integration of a passage as written (`solver.method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SolverMethod {
    /// The exact modal solver where it applies (moving forces, no Newmark setting given),
    /// else Newmark.
    #[default]
    Auto,
    /// Newmark-β on the coupled system (every vehicle model).
    Newmark,
    /// Each mode advanced exactly between the steps (moving forces only).
    ExactModal,
}

impl Case {
    /// The paper's case at speed `v` \[m/s\] (every other field at its default).
    pub fn at_speed(v: f64) -> Case {
        Case {
            speed_m_s: Some(v),
            ..Case::default()
        }
    }
}
