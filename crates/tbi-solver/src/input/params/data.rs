//! The resolved data: plain parameters, no `Option`, each field with its unit, range and
//! default, and the constants of the spectra.

use super::defaults;
use super::resolve::resolve;
use crate::input::case::Case;

/// Gravitational acceleration \[m/s²\].
pub const GRAVITY_M_S2: f64 = 9.81;

/// Frýba's six-class FRA roughness coefficients A \[m³/cycle\] for classes 1…6.
pub const FRA_FRYBA_A: [f64; 6] = [15.53e-8, 8.85e-8, 4.92e-8, 2.75e-8, 1.57e-8, 0.98e-8];
/// Frýba's n₁ \[cycle/m\].
pub const FRA_FRYBA_N1: f64 = 0.0233;
/// Frýba's n₂ \[cycle/m\].
pub const FRA_FRYBA_N2: f64 = 0.131;
/// US FRA vertical-profile A_v \[cm²·rad/m\] for classes 1…6.
pub const FRA_US_AV: [f64; 6] = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339];
/// US FRA k.
pub const FRA_US_K: f64 = 0.25;
/// US FRA Ω_c \[rad/m\].
pub const FRA_US_OMEGA_C: f64 = 0.8245;

/// Everything one passage needs, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Train speed v \[m/s\], ≥ 0 (0 gives the static solution). Default 80 m/s.
    pub speed_m_s: f64,
    pub bridge: BridgeParams,
    pub vehicle: VehicleParams,
    pub track: TrackParams,
    pub solver: SolverParams,
    pub contact: ContactParams,
    /// Out-of-round wheels (with a contact law only).
    pub wheel_defects: Vec<WheelDefect>,
}

/// One out-of-round wheel, resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelDefect {
    /// The unit of the train (0 = the first) and its axle (0 = the first).
    pub unit: usize,
    pub axle: usize,
    /// The wheel radius R \[m\].
    pub radius_m: f64,
    /// The wheel's angle at the start from the defect's reference to the contact point \[rad\].
    pub phase_rad: f64,
    pub kind: WheelDefectKind,
}

/// The shape of a wheel defect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WheelDefectKind {
    /// A fresh flat of length l (a chord; half-angle α = asin(l/2R)).
    FreshFlat { length_m: f64 },
    /// A rounded flat of length l and depth l²/(16R).
    RoundedFlat { length_m: f64 },
    /// Radius R + a cos(nθ).
    Polygon { order: usize, amplitude_m: f64 },
}

impl WheelDefect {
    /// How far the wheel centre is lowered towards the rail \[m\] (negative: raised) when the
    /// wheel has rolled a distance s from the start.
    pub fn drop_m(&self, s: f64) -> f64 {
        let r = self.radius_m;
        let tau = std::f64::consts::TAU;
        // the contact point's angle from the defect's reference, in [−π, π)
        let psi =
            (s / r + self.phase_rad + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI;
        match self.kind {
            WheelDefectKind::FreshFlat { length_m } => {
                let alpha = (0.5 * length_m / r).asin();
                if psi.abs() < alpha {
                    // the wheel pivots on the flat's edge nearer the rail
                    r * (1.0 - (alpha - psi.abs()).cos())
                } else {
                    0.0
                }
            }
            WheelDefectKind::RoundedFlat { length_m } => {
                let x = psi * r;
                if x.abs() < 0.5 * length_m {
                    let depth = length_m * length_m / (16.0 * r);
                    0.5 * depth * (1.0 + (tau * x / length_m).cos())
                } else {
                    0.0
                }
            }
            WheelDefectKind::Polygon { order, amplitude_m } => {
                -amplitude_m * (order as f64 * psi).cos()
            }
        }
    }
}

/// The wheel–rail contact, resolved.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ContactParams {
    /// Each wheel follows the rail (z_w = w + r).
    #[default]
    Rigid,
    /// F = max(0, R_k + k_c (z_w − w − r)); `None`: k_c the Hertz tangent at R_k for
    /// `hertz_coefficient_n_m1_5`.
    Linear {
        stiffness_n_m: Option<f64>,
        hertz_coefficient_n_m1_5: f64,
    },
    /// F = C_H δ^{3/2}, δ = δ₀ + z_w − w − r, C_H δ₀^{3/2} = R_k.
    Hertz { hertz_coefficient_n_m1_5: f64 },
}

/// Zhai's Hertz coefficient for a wheel of radius R \[m\]: G = 4.57 R^−0.149 × 10⁻⁸
/// m/N^{2/3} (worn tread), C_H = G^{−3/2} \[N/m^1.5\].
pub fn hertz_coefficient_of_radius(radius_m: f64) -> f64 {
    let g = 4.57 * radius_m.powf(-0.149) * 1e-8;
    g.powf(-1.5)
}

pub use crate::beam::span::{Continuity, Span};

/// Damping of the bridge's modes.
#[derive(Debug, Clone, PartialEq)]
pub enum BridgeDamping {
    /// One ratio per span, each in [0, 1): a series gives each span's modes its ratio; a
    /// continuous beam gives mode j the ratios weighted by the mode's strain energy in each
    /// span, ξ_j = Σ_s ξ_s U_sj / Σ_s U_sj, U_sj = ∫_s EI φ_j″² dx.
    PerSpan(Vec<f64>),
    /// One ratio per mode (one span only).
    PerMode(Vec<f64>),
}

/// The bridge: one simply supported span, a series of simply supported spans end to end, or a
/// beam continuous over pinned supports, by modal superposition.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeParams {
    /// The spans from the left end, 1…100. Paper: one span of 30 m, EI = 29.43 GPa × 4.2155
    /// m⁴ and 36 000 kg/m (assumed; see `docs/parameters.md`).
    pub spans: Vec<Span>,
    /// How the spans join (no meaning for one span).
    pub continuity: Continuity,
    /// Number of modes: one entry per span of a series (one span: one entry), one entry for
    /// the whole continuous beam; each 1…1000, 1000 in all at most. Default 20 (the paper's).
    pub mode_counts: Vec<usize>,
    /// Modal damping. Default 0.025 on every span (assumed).
    pub damping: BridgeDamping,
    /// Number of interior deck points i·L/(p+1) of each span tracked for the deck
    /// acceleration, 1…999. Default 15.
    pub deck_points: usize,
    /// Upper frequency of the modes in the EN 1990 A2.4.4.2.1 deck acceleration \[Hz\], > 0.
    /// None: max(30 Hz, 1.5 f₁, f₃), per span of a series, of the whole continuous beam.
    pub deck_accel_cutoff_hz: Option<f64>,
    /// Sections x \[m\] from the left end with a bending moment and a shear among the force
    /// outputs, ascending, each strictly inside a span. Default none.
    pub sections_m: Vec<f64>,
}

impl BridgeParams {
    /// Number of modes n in all.
    pub fn modes(&self) -> usize {
        self.mode_counts.iter().sum()
    }

    /// Length of the bridge, the sum of the spans \[m\].
    pub fn length_m(&self) -> f64 {
        self.spans.iter().map(|s| s.length_m).sum()
    }

    /// Left end of every span from the bridge's left end \[m\].
    pub fn span_starts_m(&self) -> Vec<f64> {
        let mut x = 0.0;
        self.spans
            .iter()
            .map(|s| {
                let a = x;
                x += s.length_m;
                a
            })
            .collect()
    }

    /// The one span of a one-span bridge.
    pub fn single_span(&self) -> Option<&Span> {
        match self.spans.as_slice() {
            [s] => Some(s),
            _ => None,
        }
    }
}

/// The vehicle models.
#[derive(Debug, Clone, PartialEq)]
pub enum VehicleParams {
    /// Constant forces, one per axle.
    MovingForce(AxleLoads),
    /// Unsprung masses in permanent contact, one per axle; each weighs m g.
    MovingMass(AxleMasses),
    /// One sprung mass over an optional unsprung mass.
    SprungMass(SprungMassParams),
    /// A train of rigid-body units on wheelsets in permanent contact, front to rear.
    Train(TrainParams),
}

impl VehicleParams {
    /// Every axle a force without inertia (moving forces, or a train of axle-load units):
    /// the passages the exact modal solver integrates.
    pub fn is_moving_forces(&self) -> bool {
        match self {
            VehicleParams::MovingForce(_) => true,
            VehicleParams::MovingMass(_) | VehicleParams::SprungMass(_) => false,
            VehicleParams::Train(t) => t
                .units
                .iter()
                .all(|u| matches!(u.model, UnitModel::Axles(_))),
        }
    }
}

/// Moving forces.
#[derive(Debug, Clone, PartialEq)]
pub struct AxleLoads {
    /// Axle positions behind the first axle \[m\], each ≥ 0; 1…400 axles. Default \[0\].
    pub axles_m: Vec<f64>,
    /// Force of each axle \[N\], finite (positive = downward). Default: the car10 static axle load.
    pub loads_n: Vec<f64>,
}

/// Moving unsprung masses.
#[derive(Debug, Clone, PartialEq)]
pub struct AxleMasses {
    /// Axle positions behind the first axle \[m\], each ≥ 0; 1…400 axles. Default \[0\].
    pub axles_m: Vec<f64>,
    /// Mass of each axle \[kg\], > 0. Default 5750 kg.
    pub masses_kg: Vec<f64>,
}

/// One sprung mass m_v on a spring k_v and damper c_v over an unsprung mass m_u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SprungMassParams {
    /// m_v \[kg\], > 0. Default 5750 kg.
    pub mass_kg: f64,
    /// k_v \[N/m\], > 0. Default 1595 kN/m.
    pub stiffness_n_m: f64,
    /// c_v \[N·s/m\], ≥ 0. Default 0.
    pub damping_n_s_m: f64,
    /// m_u \[kg\], ≥ 0. Default 0.
    pub unsprung_mass_kg: f64,
}

/// A train: units front to rear.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainParams {
    /// The units, front to rear (1…100).
    pub units: Vec<TrainUnit>,
}

/// One unit of a train.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainUnit {
    pub model: UnitModel,
    /// Distance from this unit's rear axle to the next unit's front axle \[m\], ≥ 0 (for the
    /// last unit it sets the load period of a train of identical units). Paper: 4 m.
    pub gap_m: f64,
}

/// The rigid-body model of one unit.
#[derive(Debug, Clone, PartialEq)]
pub enum UnitModel {
    /// The 10-DOF car (body, two bogies, four wheelsets).
    Car10(Car10Params),
    /// An articulated set: bodies sharing (Jacobs) bogies.
    Articulated(ArticulatedParams),
    /// Moving axle loads (no inertia), positions behind the unit's first axle.
    Axles(AxleLoads),
}

/// The checked car structs, one field per entry of the car table
/// ([`car_schema`](crate::input::car_schema)): `Car10Params` with every entry and its defaults,
/// `ArticulatedParams` with the shared entries and its own two.
macro_rules! car_params_structs {
    (() shared [$($s:ident: $sk:ident = $sd:ident, $sdoc:literal;)*]
        car10 [$($c:ident: $ck:ident = $cd:ident, $cdoc:literal;)*]) => {
        /// The 10-DOF car. Defaults: Wu & Yang (2003), a Shinkansen car.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Car10Params {
            $(#[doc = $sdoc] pub $s: f64,)*
            $(#[doc = $cdoc] pub $c: f64,)*
        }

        impl Default for Car10Params {
            /// Wu & Yang (2003), a Shinkansen car.
            fn default() -> Self {
                Car10Params {
                    $($s: defaults::$sd,)*
                    $($c: defaults::$cd,)*
                }
            }
        }

        /// An articulated set of n bodies on n + 1 two-axle bogies: body i rests on bogies i
        /// and i + 1 (front to rear), so the inner bogies carry the ends of two bodies. Absent
        /// parameters take the default car's values (a Shinkansen car; the pivot spacing its
        /// bogie distance).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct ArticulatedParams {
            /// Number of bodies n, 1…30.
            pub bodies: usize,
            /// Distance between the two pivots (bogie centres) of one body \[m\], > 0; also
            /// the distance between consecutive bogie centres.
            pub pivot_spacing_m: f64,
            $(#[doc = $sdoc] pub $s: f64,)*
        }

        impl ArticulatedParams {
            /// The set of `bodies` bodies at `pivot_spacing_m` with the shared parameters of
            /// `car`.
            pub fn from_car(bodies: usize, pivot_spacing_m: f64, car: &Car10Params) -> Self {
                ArticulatedParams {
                    bodies,
                    pivot_spacing_m,
                    $($s: car.$s,)*
                }
            }
        }
    };
}

crate::input::car_schema::car_table!(car_params_structs!());

impl ArticulatedParams {
    /// Static load of each axle \[N\], front to rear: a bogie carries its own weight and, from
    /// each body resting on it, that body's share by the lever rule (the front pivot (1 − a)
    /// of the body, the rear pivot a), half on each of its axles, plus the wheelset.
    pub fn static_axle_loads_n(&self) -> Vec<f64> {
        let n = self.bodies;
        let a = self.body_cg_ratio;
        let g = GRAVITY_M_S2;
        let mut loads = Vec::with_capacity(2 * (n + 1));
        for j in 0..=n {
            let mut carried = self.bogie_mass_kg;
            if j < n {
                carried += (1.0 - a) * self.body_mass_kg; // front pivot of body j
            }
            if j > 0 {
                carried += a * self.body_mass_kg; // rear pivot of body j − 1
            }
            let axle = (0.5 * carried + self.wheelset_mass_kg) * g;
            loads.extend([axle, axle]);
        }
        loads
    }

    /// Axle positions behind the set's front axle \[m\]: bogie j's axles at j·l_p and
    /// j·l_p + l₁.
    pub fn axle_offsets_m(&self) -> Vec<f64> {
        (0..=self.bodies)
            .flat_map(|j| {
                let x = j as f64 * self.pivot_spacing_m;
                [x, x + self.axle_spacing_m]
            })
            .collect()
    }

    /// Distance from the front axle to the rear axle of the set \[m\].
    pub fn axle_span_m(&self) -> f64 {
        self.bodies as f64 * self.pivot_spacing_m + self.axle_spacing_m
    }
}

/// The rail the wheels follow.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackParams {
    /// Track before the bridge on which the train starts \[m\], ≥ 0 (front axle at −lead_in at
    /// the start). Default 0 m on a smooth approach, 40 m with random roughness.
    pub lead_in_m: f64,
    pub roughness: Roughness,
    /// Cosine dips after the paper's Eqs. (29)–(32), start positions resolved. Default none.
    pub defects: Vec<DefectParams>,
    /// The points each axle load is spread over: (position relative to the axle, positive
    /// behind it \[m\], fraction of the load), fractions summing to 1. Empty: a point load.
    pub load_points: Vec<(f64, f64)>,
    /// The track between wheel and deck (rail on discrete seats), or none (the wheels on the
    /// deck, the paper's model).
    pub structure: Option<TrackStructureParams>,
    /// A measured level of the rail, or none.
    pub measured: Option<MeasuredParams>,
}

/// A measured level of the rail (`track.profile`), checked: positions strictly increasing,
/// every value finite, the record covering every wheel over the passage.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredParams {
    pub x_m: Vec<f64>,
    /// Level, positive downward \[m\].
    pub z_m: Vec<f64>,
    /// The wavelengths kept \[m\].
    pub min_wavelength_m: f64,
    pub max_wavelength_m: f64,
    /// The positions the wheels take over the passage \[m\].
    pub wheel_range_m: (f64, f64),
}

/// A spring and a dashpot in parallel, per rail seat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    pub stiffness_n_m: f64,
    pub damping_n_s_m: f64,
}

/// `track.structure` resolved: every value per rail seat of the one rail line of the 2-D
/// model, which carries whole axles (both rails of a track together).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackStructureParams {
    /// Ballasted (a ballast mass under each sleeper) or slab (none).
    pub kind: crate::input::case::TrackStructureKind,
    /// Rail bending stiffness E·I \[N·m²\] and mass per length \[kg/m\].
    pub rail_bending_stiffness_n_m2: f64,
    pub rail_mass_per_length_kg_m: f64,
    pub pad: Layer,
    pub sleeper_mass_kg: f64,
    /// Seat spacing a \[m\].
    pub sleeper_spacing_m: f64,
    /// Ballast mass \[kg\] and the layer from the sleeper to it (ballasted only).
    pub ballast: Option<(f64, Layer)>,
    /// The layer from the lowest mass to the ground (approaches) and to the deck (bridge).
    pub subgrade: Layer,
    pub deck_layer: Layer,
    /// Track before and after the bridge \[m\].
    pub approach_m: f64,
}

/// Random roughness, or none.
#[derive(Debug, Clone, PartialEq)]
pub enum Roughness {
    Smooth,
    Random(RandomParams),
}

impl Roughness {
    /// The random profile's parameters, if any.
    pub fn random(&self) -> Option<&RandomParams> {
        match self {
            Roughness::Smooth => None,
            Roughness::Random(r) => Some(r),
        }
    }
}

/// A one-sided PSD S(n) \[m²/(cycle/m)\], n in cycle/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spectrum {
    /// S(n) = A n₂²(n² + n₁²)/(n⁴(n² + n₂²)) (Frýba; A \[m³/cycle\], n₁, n₂ \[cycle/m\]).
    Fryba { a: f64, n1: f64, n2: f64 },
    /// S(n) = 2π·10⁻⁴ · k A_v Ω_c²/(Ω²(Ω² + Ω_c²)), Ω = 2πn (US FRA; A_v \[cm²·rad/m\]).
    FraUs { av_cm2_rad_m: f64 },
}

/// Random roughness by spectral representation.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomParams {
    /// The PSD: Frýba FRA class 1…6 (default class 4), US FRA class 1…6, or custom A, n₁, n₂.
    pub spectrum: Spectrum,
    /// Seed of the ChaCha8 phase stream. Default 1 (a study sets it per sample).
    pub seed: u64,
    /// Harmonics N, 1…100 000. Default 180 (paper).
    pub harmonics: usize,
    /// Band \[n_min, n_max\] \[cycle/m\], 0 < n_min < n_max ≤ 10. Default \[0.0233, 0.131\] (paper).
    pub n_min_cycle_m: f64,
    pub n_max_cycle_m: f64,
    /// The factor c of the harmonic amplitudes a_k = √(c S(n_k) Δn): 4 for the paper's
    /// convention (Eq. 27; variance 2∫S dn, the default), 2 for a one-sided PSD (variance ∫S dn).
    pub amplitude_psd_factor: f64,
    /// Fade-in length from the train's start position \[m\], 0 ≤ fade_in ≤ lead_in. Default 20 m.
    pub fade_in_m: f64,
}

/// One cosine dip r = ½ζ(1 − cos(2π(x − C)/η)) on \[C, C + η\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefectParams {
    /// Start C \[m\], from the left support.
    pub start_m: f64,
    /// Length η \[m\], > 0.
    pub length_m: f64,
    /// Depth ζ \[m\] in \[−0.1, 0.1\], positive = a dip.
    pub depth_m: f64,
}

/// Time integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverParams {
    /// Time step Δt \[s\] in (0, 0.1]. Default 2.5e-4 s (paper).
    pub dt_s: f64,
    /// Newmark β in \[(γ + ½)²/4, ½\] (unconditionally stable). Default ¼ (paper).
    pub newmark_beta: f64,
    /// Newmark γ in \[½, 1\]. Default ½ (paper).
    pub newmark_gamma: f64,
    /// Free-vibration tail after the last axle leaves the bridge \[s\], ≥ 0. Default 0.
    pub tail_s: f64,
    /// Split steps at wheel entry/exit and defect edges, restarting from equilibrium. Default true.
    pub split_events: bool,
    /// Treat a negative contact force as a failed solve. Default false (flag only).
    pub fail_on_contact_loss: bool,
    /// The integration the passage runs (`solver.method` resolved).
    pub integrator: Integrator,
    /// The exact modal solver corrects the displacement outputs statically. Default true.
    pub static_correction: bool,
    /// The exact modal solver reports moments, shears and reactions (`Summary::forces`).
    /// Default false.
    pub force_outputs: bool,
}

/// The integration a passage runs, as resolved from `solver.method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Newmark-β on the coupled bridge–vehicle system.
    Newmark,
    /// The modes advanced exactly step by step under moving forces.
    ExactModal,
}

impl Params {
    /// The resolved paper case (every default).
    pub fn paper() -> Params {
        resolve(&Case::default()).expect("the default case is valid")
    }

    /// Simulated duration \[s\]: the time for the train to travel lead-in + span + its length,
    /// plus the tail (0 for v = 0).
    pub fn passage_duration_s(&self) -> f64 {
        if self.speed_m_s <= 0.0 {
            return 0.0;
        }
        let len = self.vehicle.length_m();
        (self.track.lead_in_m + self.bridge.length_m() + len) / self.speed_m_s + self.solver.tail_s
    }

    /// Nominal number of time steps (without event sub-steps).
    pub fn nominal_steps(&self) -> usize {
        (self.passage_duration_s() / self.solver.dt_s).ceil() as usize
    }
}

impl Car10Params {
    /// Static load of each of the four axles \[N\] (paper Eq. 18): each bogie carries half the
    /// body, each axle half its bogie, plus its wheelset.
    pub fn static_axle_loads_n(&self) -> [f64; 4] {
        let (a0, a1) = (self.body_cg_ratio, self.bogie_cg_ratio);
        let (b0, b1) = (1.0 - a0, 1.0 - a1);
        let (m0, m1, mw) = (self.body_mass_kg, self.bogie_mass_kg, self.wheelset_mass_kg);
        let g = GRAVITY_M_S2;
        [
            (b1 * (b0 * m0 + m1) + mw) * g,
            (a1 * (b0 * m0 + m1) + mw) * g,
            (b1 * (a0 * m0 + m1) + mw) * g,
            (a1 * (a0 * m0 + m1) + mw) * g,
        ]
    }

    /// Axle positions behind the car's front axle \[m\] (paper Eq. 15): 0, l₁, and the rear
    /// bogie's two axles l₀ behind the front bogie's.
    pub fn axle_offsets_m(&self) -> [f64; 4] {
        let (a, l0, l1) = (
            self.bogie_cg_ratio,
            self.bogie_distance_m,
            self.axle_spacing_m,
        );
        let rear_bogie = a * l1 + l0;
        [0.0, l1, rear_bogie - a * l1, rear_bogie + (1.0 - a) * l1]
    }

    /// Distance from the front axle to the rear axle of one car \[m\].
    pub fn axle_span_m(&self) -> f64 {
        self.axle_offsets_m()[3]
    }
}

impl UnitModel {
    /// Distance from the unit's front axle to its rear axle \[m\].
    pub fn axle_span_m(&self) -> f64 {
        match self {
            UnitModel::Car10(c) => c.axle_span_m(),
            UnitModel::Articulated(a) => a.axle_span_m(),
            UnitModel::Axles(a) => a.axles_m.iter().copied().fold(0.0, f64::max),
        }
    }

    /// Axle positions behind the unit's first axle \[m\] and static axle loads \[N\].
    pub fn static_axles(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            UnitModel::Car10(c) => (
                c.axle_offsets_m().to_vec(),
                c.static_axle_loads_n().to_vec(),
            ),
            UnitModel::Articulated(a) => (a.axle_offsets_m(), a.static_axle_loads_n()),
            UnitModel::Axles(a) => (a.axles_m.clone(), a.loads_n.clone()),
        }
    }
}

impl TrainParams {
    /// The position of each unit's first axle behind the train's first axle \[m\].
    pub fn unit_fronts_m(&self) -> Vec<f64> {
        let mut front = 0.0;
        self.units
            .iter()
            .map(|u| {
                let f = front;
                front += u.model.axle_span_m() + u.gap_m;
                f
            })
            .collect()
    }

    /// Distance from the first to the last axle of the train \[m\].
    pub fn length_m(&self) -> f64 {
        match (self.unit_fronts_m().last(), self.units.last()) {
            (Some(front), Some(u)) => front + u.model.axle_span_m(),
            _ => 0.0,
        }
    }
}

impl VehicleParams {
    /// The number of axles of every unit, front to rear (the model's wheels in that order).
    pub fn axles_per_unit(&self) -> Vec<usize> {
        match self {
            VehicleParams::MovingForce(a) => vec![a.axles_m.len()],
            VehicleParams::MovingMass(a) => vec![a.axles_m.len()],
            VehicleParams::SprungMass(_) => vec![1],
            VehicleParams::Train(t) => t
                .units
                .iter()
                .map(|u| match &u.model {
                    UnitModel::Car10(_) => 4,
                    UnitModel::Articulated(a) => a.static_axle_loads_n().len(),
                    UnitModel::Axles(a) => a.axles_m.len(),
                })
                .collect(),
        }
    }

    /// Axle positions behind the first axle \[m\] and static axle loads \[N\], front to rear.
    pub fn static_axles(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            VehicleParams::MovingForce(a) => (a.axles_m.clone(), a.loads_n.clone()),
            VehicleParams::MovingMass(a) => (
                a.axles_m.clone(),
                a.masses_kg.iter().map(|m| m * GRAVITY_M_S2).collect(),
            ),
            VehicleParams::SprungMass(s) => (
                vec![0.0],
                vec![(s.mass_kg + s.unsprung_mass_kg) * GRAVITY_M_S2],
            ),
            VehicleParams::Train(t) => {
                let (mut x, mut p) = (Vec::new(), Vec::new());
                for (u, front) in t.units.iter().zip(t.unit_fronts_m()) {
                    let (ax, ld) = u.model.static_axles();
                    x.extend(ax.iter().map(|a| front + a));
                    p.extend(ld);
                }
                (x, p)
            }
        }
    }

    /// Distance from the first to the last axle \[m\].
    pub fn length_m(&self) -> f64 {
        let last = |a: &[f64]| a.iter().copied().fold(0.0, f64::max);
        match self {
            VehicleParams::MovingForce(a) => last(&a.axles_m),
            VehicleParams::MovingMass(a) => last(&a.axles_m),
            VehicleParams::SprungMass(_) => 0.0,
            VehicleParams::Train(t) => t.length_m(),
        }
    }
}
