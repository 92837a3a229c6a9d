//! The case schema: one train at one speed over one bridge on one track.
//!
//! Every field is optional and defaults to the paper's case (`shared/reference/MODEL.md` §1);
//! unknown fields are rejected. Units are SI and in the field names. Vertical displacements
//! are positive **downward**; pitch angles are positive when the **leading** end of a body
//! moves down (θ = (z_front − z_rear)/l, the paper's Eq. 14).
//!
//! [`Case::validate`] checks every range once and names the field that is wrong.

use serde::{Deserialize, Serialize};

use crate::error::ParamError;

/// Gravitational acceleration [m/s²].
pub const GRAVITY_M_S2: f64 = 9.81;

/// One simulation case. See the README's "Case schema" for every field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Case {
    /// Train speed v [m/s], ≥ 0 (0 gives the static solution).
    pub speed_m_s: f64,
    pub bridge: BridgeSpec,
    pub vehicle: VehicleSpec,
    pub track: TrackSpec,
    pub solver: SolverSpec,
}

impl Default for Case {
    fn default() -> Self {
        Case {
            speed_m_s: 80.0,
            bridge: BridgeSpec::default(),
            vehicle: VehicleSpec::default(),
            track: TrackSpec::default(),
            solver: SolverSpec::default(),
        }
    }
}

/// Modal damping: one ratio for every mode, or one per mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Damping {
    Uniform(f64),
    PerMode(Vec<f64>),
}

/// Simply supported Euler–Bernoulli bridge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BridgeSpec {
    /// Span L [m]. Paper: 30 m.
    pub span_m: f64,
    /// Young's modulus E [Pa]. MODEL.md §1: 29.43 GPa (assumed). Exclusive with `first_frequency_hz`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub youngs_modulus_pa: Option<f64>,
    /// Second moment of area I [m⁴]. MODEL.md §1: 4.2155 m⁴ (assumed). Exclusive with `first_frequency_hz`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_moment_m4: Option<f64>,
    /// Mass per length m [kg/m]. MODEL.md §1: 36 000 kg/m (assumed).
    pub mass_per_length_kg_m: f64,
    /// First bending frequency f₁ [Hz]; when given, EI = m (2 f₁ L²/π)².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_frequency_hz: Option<f64>,
    /// Modal damping ratio ξ [-], one value or one per mode. MODEL.md §1: 0.025 (assumed).
    pub damping_ratio: Damping,
    /// Number of modes n. Paper: 20.
    pub modes: usize,
    /// Number of equally spaced interior points (i·L/(p+1)) where the deck acceleration is
    /// tracked for its maximum over the span.
    pub deck_points: usize,
    /// Upper frequency [Hz] of the modes kept in the EN 1990 A2.4.4.2.1 deck acceleration;
    /// default max(30 Hz, 1.5 f₁, f₃).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deck_accel_cutoff_hz: Option<f64>,
}

impl Default for BridgeSpec {
    fn default() -> Self {
        BridgeSpec {
            span_m: 30.0,
            youngs_modulus_pa: None,
            second_moment_m4: None,
            mass_per_length_kg_m: 36_000.0,
            first_frequency_hz: None,
            damping_ratio: Damping::Uniform(0.025),
            modes: 20,
            deck_points: 15,
            deck_accel_cutoff_hz: None,
        }
    }
}

/// Default E [Pa] (MODEL.md §1).
pub const DEFAULT_YOUNGS_MODULUS_PA: f64 = 29.43e9;
/// Default I [m⁴] (MODEL.md §1).
pub const DEFAULT_SECOND_MOMENT_M4: f64 = 4.2155;

/// Which vehicle model runs over the bridge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum VehicleModel {
    /// Constant forces (no inertia), one per axle.
    MovingForce,
    /// Unsprung masses in permanent contact, one per axle.
    MovingMass,
    /// One sprung mass on a spring and damper, with an optional unsprung (wheel) mass.
    SprungMass,
    /// A train of 10-DOF cars (MODEL.md §1).
    #[default]
    Car10,
}

impl VehicleModel {
    pub fn name(self) -> &'static str {
        match self {
            VehicleModel::MovingForce => "moving_force",
            VehicleModel::MovingMass => "moving_mass",
            VehicleModel::SprungMass => "sprung_mass",
            VehicleModel::Car10 => "car10",
        }
    }
}

/// Vehicle parameters. Which fields apply depends on `model`; a field given for a model it
/// does not belong to is an error. Absent fields take the defaults listed in the README
/// (car10: Wu & Yang 2003 Shinkansen car, MODEL.md §1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleSpec {
    pub model: VehicleModel,
    // --- moving_force / moving_mass ---
    /// Axle force [N] (moving_force). Default: the car10 static axle load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_n: Option<f64>,
    /// Axle positions behind the first axle [m], each ≥ 0 (moving_force, moving_mass). Default [0].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axles_m: Option<Vec<f64>>,
    // --- moving_mass / sprung_mass ---
    /// Mass per axle (moving_mass) or sprung mass (sprung_mass) [kg]. Default 5750 kg (MODEL.md §4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Suspension stiffness [N/m] (sprung_mass). Default 1595 kN/m (MODEL.md §4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_n_m: Option<f64>,
    /// Suspension damping [N·s/m] (sprung_mass). Default 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_n_s_m: Option<f64>,
    /// Unsprung (wheel) mass [kg] (sprung_mass). Default 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unsprung_mass_kg: Option<f64>,
    // --- car10 ---
    /// Number of identical cars N_v. Paper: 5.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cars: Option<usize>,
    /// Distance from the rear axle of one car to the front axle of the next [m]. Paper: 4 m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap_m: Option<f64>,
    /// Car body mass m₀ [kg]. 41 750 kg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body_mass_kg: Option<f64>,
    /// Car body pitch inertia I₀ [kg·m²]. 2.08e6 kg·m².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body_pitch_inertia_kg_m2: Option<f64>,
    /// Bogie mass m₁ = m₂ [kg]. 3 040 kg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bogie_mass_kg: Option<f64>,
    /// Bogie pitch inertia I₁ = I₂ [kg·m²]. 3 930 kg·m².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bogie_pitch_inertia_kg_m2: Option<f64>,
    /// Wheelset mass m_w [kg]. 1 780 kg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheelset_mass_kg: Option<f64>,
    /// Secondary (body–bogie) stiffness per bogie [N/m]. 530 kN/m (the paper's k_p).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub secondary_stiffness_n_m: Option<f64>,
    /// Secondary (body–bogie) damping per bogie [N·s/m]. 90.2 kN·s/m (the paper's c_p).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub secondary_damping_n_s_m: Option<f64>,
    /// Primary (bogie–wheelset) stiffness per axle [N/m]. 1 180 kN/m (the paper's k_s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub primary_stiffness_n_m: Option<f64>,
    /// Primary (bogie–wheelset) damping per axle [N·s/m]. 39.2 kN·s/m (the paper's c_s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub primary_damping_n_s_m: Option<f64>,
    /// Distance between the bogie centres l₀ [m]. 17.5 m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bogie_distance_m: Option<f64>,
    /// Axle spacing within a bogie l₁ = l₂ [m]. 2.5 m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axle_spacing_m: Option<f64>,
    /// a₀: distance from the front bogie centre to the body centre of gravity, over l₀. 0.5.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body_cg_ratio: Option<f64>,
    /// a₁ = a₂: distance from the front axle to the bogie centre of gravity, over l₁. 0.5.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bogie_cg_ratio: Option<f64>,
}

/// Track: random roughness and/or deterministic defects, both optional (absent = smooth).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct TrackSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub defects: Option<DefectSpec>,
    /// Length of track before the bridge on which the train starts [m] (front axle at
    /// x = −lead_in_m at t_start). Default: 0 on a smooth approach, 40 m with random roughness.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lead_in_m: Option<f64>,
}

/// Spectrum family of the random roughness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumKind {
    /// Frýba's six-class FRA form S(n) = A n₂²(n² + n₁²)/(n⁴(n² + n₂²)) (MODEL.md §3).
    #[default]
    FraFryba,
    /// US FRA vertical-profile form S_v(Ω) = k A_v Ω_c²/(Ω²(Ω² + Ω_c²)) (MODEL.md §3).
    FraUs,
    /// Frýba's form with user-given A, n₁, n₂.
    Custom,
}

/// How the harmonic amplitudes follow from the PSD.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum AmplitudeConvention {
    /// a_k = √(4 S(n_k) Δn): the paper's Eq. (27); variance 2∫S dn.
    #[default]
    Paper,
    /// a_k = √(2 S(n_k) Δn): one-sided PSD; variance ∫S dn.
    OneSided,
}

/// Random roughness by spectral representation r(x) = Σ a_k cos(2π n_k x + φ_k).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomSpec {
    pub spectrum: SpectrumKind,
    /// FRA class 1 (worst) … 6 (best) for `fra_fryba` and `fra_us`. Default 4.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub class: Option<u32>,
    /// Roughness coefficient A [m³/cycle] (custom only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roughness_coefficient_m3_cycle: Option<f64>,
    /// n₁ [cycle/m] (custom only; fra_fryba uses 0.0233).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n1_cycle_m: Option<f64>,
    /// n₂ [cycle/m] (custom only; fra_fryba uses 0.131).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n2_cycle_m: Option<f64>,
    /// Seed of the phase stream (ChaCha8, portable).
    pub seed: u64,
    /// Number of harmonics N. Paper: 180.
    pub harmonics: usize,
    /// Lower band limit [cycle/m]. Paper: 0.0233.
    pub n_min_cycle_m: f64,
    /// Upper band limit [cycle/m]. Paper: 0.131.
    pub n_max_cycle_m: f64,
    pub amplitude: AmplitudeConvention,
    /// Length over which the roughness fades in, from the train's start position [m]
    /// (C² window, so no start-up jolt). Must be ≤ the lead-in. Default 20 m.
    pub fade_in_m: f64,
}

impl Default for RandomSpec {
    fn default() -> Self {
        RandomSpec {
            spectrum: SpectrumKind::FraFryba,
            class: None,
            roughness_coefficient_m3_cycle: None,
            n1_cycle_m: None,
            n2_cycle_m: None,
            seed: 1,
            harmonics: 180,
            n_min_cycle_m: 0.0233,
            n_max_cycle_m: 0.131,
            amplitude: AmplitudeConvention::Paper,
            fade_in_m: 20.0,
        }
    }
}

/// Deterministic defects after the paper's Eqs. (29)–(32): cosine dips of depth ζ and
/// length η starting at C = B + k(A + η), k = 0 … N_i, N_i = floor((L − B)/(A + η)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DefectSpec {
    /// Depth ζ [m], positive = a dip. Paper: 0.005 m.
    pub depth_m: f64,
    /// Length η [m]. MODEL.md: 5 m.
    pub length_m: f64,
    /// Position B of the first defect from the left support [m]. Case 1: 12.5 m.
    pub first_m: f64,
    /// Rail length A between two defects [m]; A ≥ L gives a single defect. Default 1000 m.
    pub spacing_m: f64,
    /// Number of defects, overriding N_i + 1 of Eq. (32).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
}

impl Default for DefectSpec {
    fn default() -> Self {
        DefectSpec {
            depth_m: 0.005,
            length_m: 5.0,
            first_m: 12.5,
            spacing_m: 1000.0,
            count: None,
        }
    }
}

/// Time integration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSpec {
    /// Time step Δt [s]. Paper: 2.5e-4 s.
    pub dt_s: f64,
    /// Newmark β. Paper: 1/4 (average acceleration).
    pub newmark_beta: f64,
    /// Newmark γ. Paper: 1/2.
    pub newmark_gamma: f64,
    /// Free-vibration tail after the last axle leaves the bridge [s]. Default 0.
    pub tail_s: f64,
    /// Split a step where a wheel enters/leaves the span or a defect edge, and restart the
    /// accelerations from equilibrium there (keeps Newmark second-order). Default true.
    pub split_events: bool,
    /// Treat a negative contact force as a failed solve. Default false (flag only).
    pub fail_on_contact_loss: bool,
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            dt_s: 2.5e-4,
            newmark_beta: 0.25,
            newmark_gamma: 0.5,
            tail_s: 0.0,
            split_events: true,
            fail_on_contact_loss: false,
        }
    }
}

fn positive(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::range(field, v, "> 0 and finite"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::range(field, v, ">= 0 and finite"))
    }
}

fn not_for(field: &str, present: bool, model: &str) -> Result<(), ParamError> {
    if present {
        Err(ParamError::invalid(
            field,
            format!("is not a parameter of vehicle model {model}"),
        ))
    } else {
        Ok(())
    }
}

impl Case {
    /// Check every field once; the error names the field, the value and the accepted range.
    pub fn validate(&self) -> Result<(), ParamError> {
        non_negative("speed_m_s", self.speed_m_s)?;
        self.bridge.validate()?;
        self.vehicle.validate()?;
        self.track.validate(self.bridge.span_m)?;
        self.solver.validate()?;
        Ok(())
    }
}

impl BridgeSpec {
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("bridge.span_m", self.span_m)?;
        positive("bridge.mass_per_length_kg_m", self.mass_per_length_kg_m)?;
        if self.modes == 0 || self.modes > 1000 {
            return Err(ParamError::range("bridge.modes", self.modes, "in 1..=1000"));
        }
        if let Some(f) = self.first_frequency_hz {
            positive("bridge.first_frequency_hz", f)?;
            if self.youngs_modulus_pa.is_some() || self.second_moment_m4.is_some() {
                return Err(ParamError::invalid(
                    "bridge.first_frequency_hz",
                    "give either first_frequency_hz or youngs_modulus_pa/second_moment_m4, not both",
                ));
            }
        }
        if let Some(e) = self.youngs_modulus_pa {
            positive("bridge.youngs_modulus_pa", e)?;
        }
        if let Some(i) = self.second_moment_m4 {
            positive("bridge.second_moment_m4", i)?;
        }
        match &self.damping_ratio {
            Damping::Uniform(x) => damping_ok("bridge.damping_ratio", *x)?,
            Damping::PerMode(v) => {
                if v.len() != self.modes {
                    return Err(ParamError::invalid(
                        "bridge.damping_ratio",
                        format!(
                            "per-mode list has {} values but modes = {}; give one value or one per mode",
                            v.len(),
                            self.modes
                        ),
                    ));
                }
                for (j, x) in v.iter().enumerate() {
                    damping_ok(&format!("bridge.damping_ratio[{j}]"), *x)?;
                }
            }
        }
        if self.deck_points == 0 || self.deck_points > 999 {
            return Err(ParamError::range(
                "bridge.deck_points",
                self.deck_points,
                "in 1..=999",
            ));
        }
        if let Some(f) = self.deck_accel_cutoff_hz {
            positive("bridge.deck_accel_cutoff_hz", f)?;
        }
        Ok(())
    }

    /// Flexural rigidity EI [N·m²].
    pub fn flexural_rigidity(&self) -> f64 {
        match self.first_frequency_hz {
            Some(f1) => {
                let l = self.span_m;
                let root = 2.0 * f1 * l * l / std::f64::consts::PI;
                self.mass_per_length_kg_m * root * root
            }
            None => {
                self.youngs_modulus_pa.unwrap_or(DEFAULT_YOUNGS_MODULUS_PA)
                    * self.second_moment_m4.unwrap_or(DEFAULT_SECOND_MOMENT_M4)
            }
        }
    }

    /// Modal damping ratio of mode j (0-based).
    pub fn damping_of_mode(&self, j: usize) -> f64 {
        match &self.damping_ratio {
            Damping::Uniform(x) => *x,
            Damping::PerMode(v) => v[j],
        }
    }
}

fn damping_ok(field: &str, x: f64) -> Result<(), ParamError> {
    if x.is_finite() && (0.0..1.0).contains(&x) {
        Ok(())
    } else {
        Err(ParamError::range(field, x, "in [0, 1)"))
    }
}

/// The resolved car10 parameters (defaults filled in).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CarParams {
    pub cars: usize,
    pub gap_m: f64,
    pub body_mass_kg: f64,
    pub body_pitch_inertia_kg_m2: f64,
    pub bogie_mass_kg: f64,
    pub bogie_pitch_inertia_kg_m2: f64,
    pub wheelset_mass_kg: f64,
    pub secondary_stiffness_n_m: f64,
    pub secondary_damping_n_s_m: f64,
    pub primary_stiffness_n_m: f64,
    pub primary_damping_n_s_m: f64,
    pub bogie_distance_m: f64,
    pub axle_spacing_m: f64,
    pub body_cg_ratio: f64,
    pub bogie_cg_ratio: f64,
}

impl Default for CarParams {
    /// Wu & Yang (2003), a Shinkansen car (MODEL.md §1).
    fn default() -> Self {
        CarParams {
            cars: 5,
            gap_m: 4.0,
            body_mass_kg: 41_750.0,
            body_pitch_inertia_kg_m2: 2.08e6,
            bogie_mass_kg: 3_040.0,
            bogie_pitch_inertia_kg_m2: 3_930.0,
            wheelset_mass_kg: 1_780.0,
            secondary_stiffness_n_m: 530e3,
            secondary_damping_n_s_m: 90.2e3,
            primary_stiffness_n_m: 1_180e3,
            primary_damping_n_s_m: 39.2e3,
            bogie_distance_m: 17.5,
            axle_spacing_m: 2.5,
            body_cg_ratio: 0.5,
            bogie_cg_ratio: 0.5,
        }
    }
}

impl CarParams {
    /// Static load of each of the four axles [N] (paper Eq. 18).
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

    /// Axle positions behind the car's front axle [m]: 0, l₁, a₁l₁ + l₀ − a₂l₂... (paper Eq. 15).
    pub fn axle_offsets_m(&self) -> [f64; 4] {
        let (a, l0, l1) = (
            self.bogie_cg_ratio,
            self.bogie_distance_m,
            self.axle_spacing_m,
        );
        let rear_bogie = a * l1 + l0;
        [0.0, l1, rear_bogie - a * l1, rear_bogie + (1.0 - a) * l1]
    }

    /// Distance from front axle to rear axle of one car [m].
    pub fn axle_span_m(&self) -> f64 {
        self.axle_offsets_m()[3]
    }

    /// Car period d = axle span + gap [m]: the load period of the train (v_cr = d·f/k).
    pub fn period_m(&self) -> f64 {
        self.axle_span_m() + self.gap_m
    }
}

impl VehicleSpec {
    /// The car10 parameters with defaults filled in.
    pub fn car_params(&self) -> CarParams {
        let d = CarParams::default();
        CarParams {
            cars: self.cars.unwrap_or(d.cars),
            gap_m: self.gap_m.unwrap_or(d.gap_m),
            body_mass_kg: self.body_mass_kg.unwrap_or(d.body_mass_kg),
            body_pitch_inertia_kg_m2: self
                .body_pitch_inertia_kg_m2
                .unwrap_or(d.body_pitch_inertia_kg_m2),
            bogie_mass_kg: self.bogie_mass_kg.unwrap_or(d.bogie_mass_kg),
            bogie_pitch_inertia_kg_m2: self
                .bogie_pitch_inertia_kg_m2
                .unwrap_or(d.bogie_pitch_inertia_kg_m2),
            wheelset_mass_kg: self.wheelset_mass_kg.unwrap_or(d.wheelset_mass_kg),
            secondary_stiffness_n_m: self
                .secondary_stiffness_n_m
                .unwrap_or(d.secondary_stiffness_n_m),
            secondary_damping_n_s_m: self
                .secondary_damping_n_s_m
                .unwrap_or(d.secondary_damping_n_s_m),
            primary_stiffness_n_m: self
                .primary_stiffness_n_m
                .unwrap_or(d.primary_stiffness_n_m),
            primary_damping_n_s_m: self
                .primary_damping_n_s_m
                .unwrap_or(d.primary_damping_n_s_m),
            bogie_distance_m: self.bogie_distance_m.unwrap_or(d.bogie_distance_m),
            axle_spacing_m: self.axle_spacing_m.unwrap_or(d.axle_spacing_m),
            body_cg_ratio: self.body_cg_ratio.unwrap_or(d.body_cg_ratio),
            bogie_cg_ratio: self.bogie_cg_ratio.unwrap_or(d.bogie_cg_ratio),
        }
    }

    /// Axle positions behind the first axle for the moving-load models.
    pub fn axles(&self) -> Vec<f64> {
        self.axles_m.clone().unwrap_or_else(|| vec![0.0])
    }

    fn car_fields_present(&self) -> Option<&'static str> {
        let fields: [(&'static str, bool); 15] = [
            ("cars", self.cars.is_some()),
            ("gap_m", self.gap_m.is_some()),
            ("body_mass_kg", self.body_mass_kg.is_some()),
            (
                "body_pitch_inertia_kg_m2",
                self.body_pitch_inertia_kg_m2.is_some(),
            ),
            ("bogie_mass_kg", self.bogie_mass_kg.is_some()),
            (
                "bogie_pitch_inertia_kg_m2",
                self.bogie_pitch_inertia_kg_m2.is_some(),
            ),
            ("wheelset_mass_kg", self.wheelset_mass_kg.is_some()),
            (
                "secondary_stiffness_n_m",
                self.secondary_stiffness_n_m.is_some(),
            ),
            (
                "secondary_damping_n_s_m",
                self.secondary_damping_n_s_m.is_some(),
            ),
            (
                "primary_stiffness_n_m",
                self.primary_stiffness_n_m.is_some(),
            ),
            (
                "primary_damping_n_s_m",
                self.primary_damping_n_s_m.is_some(),
            ),
            ("bogie_distance_m", self.bogie_distance_m.is_some()),
            ("axle_spacing_m", self.axle_spacing_m.is_some()),
            ("body_cg_ratio", self.body_cg_ratio.is_some()),
            ("bogie_cg_ratio", self.bogie_cg_ratio.is_some()),
        ];
        fields.iter().find(|(_, p)| *p).map(|(n, _)| *n)
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        let model = self.model.name();
        let car_field = self.car_fields_present();
        let opt_pos = |field: &str, v: Option<f64>| -> Result<(), ParamError> {
            v.map_or(Ok(()), |x| positive(field, x))
        };
        let opt_nonneg = |field: &str, v: Option<f64>| -> Result<(), ParamError> {
            v.map_or(Ok(()), |x| non_negative(field, x))
        };
        match self.model {
            VehicleModel::MovingForce | VehicleModel::MovingMass => {
                if let Some(f) = car_field {
                    not_for(&format!("vehicle.{f}"), true, model)?;
                }
                not_for("vehicle.stiffness_n_m", self.stiffness_n_m.is_some(), model)?;
                not_for("vehicle.damping_n_s_m", self.damping_n_s_m.is_some(), model)?;
                not_for(
                    "vehicle.unsprung_mass_kg",
                    self.unsprung_mass_kg.is_some(),
                    model,
                )?;
                if self.model == VehicleModel::MovingForce {
                    not_for("vehicle.mass_kg", self.mass_kg.is_some(), model)?;
                    if let Some(f) = self.force_n {
                        if !f.is_finite() {
                            return Err(ParamError::range("vehicle.force_n", f, "finite"));
                        }
                    }
                } else {
                    not_for("vehicle.force_n", self.force_n.is_some(), model)?;
                    opt_pos("vehicle.mass_kg", self.mass_kg)?;
                }
                if let Some(axles) = &self.axles_m {
                    if axles.is_empty() || axles.len() > 400 {
                        return Err(ParamError::range(
                            "vehicle.axles_m",
                            format!("{} axles", axles.len()),
                            "a list of 1..=400 positions",
                        ));
                    }
                    for (i, a) in axles.iter().enumerate() {
                        non_negative(&format!("vehicle.axles_m[{i}]"), *a)?;
                    }
                }
            }
            VehicleModel::SprungMass => {
                if let Some(f) = car_field {
                    not_for(&format!("vehicle.{f}"), true, model)?;
                }
                not_for("vehicle.force_n", self.force_n.is_some(), model)?;
                not_for("vehicle.axles_m", self.axles_m.is_some(), model)?;
                opt_pos("vehicle.mass_kg", self.mass_kg)?;
                opt_pos("vehicle.stiffness_n_m", self.stiffness_n_m)?;
                opt_nonneg("vehicle.damping_n_s_m", self.damping_n_s_m)?;
                opt_nonneg("vehicle.unsprung_mass_kg", self.unsprung_mass_kg)?;
            }
            VehicleModel::Car10 => {
                not_for("vehicle.force_n", self.force_n.is_some(), model)?;
                not_for("vehicle.axles_m", self.axles_m.is_some(), model)?;
                not_for("vehicle.mass_kg", self.mass_kg.is_some(), model)?;
                not_for("vehicle.stiffness_n_m", self.stiffness_n_m.is_some(), model)?;
                not_for("vehicle.damping_n_s_m", self.damping_n_s_m.is_some(), model)?;
                not_for(
                    "vehicle.unsprung_mass_kg",
                    self.unsprung_mass_kg.is_some(),
                    model,
                )?;
                let c = self.car_params();
                if c.cars == 0 || c.cars > 100 {
                    return Err(ParamError::range("vehicle.cars", c.cars, "in 1..=100"));
                }
                non_negative("vehicle.gap_m", c.gap_m)?;
                positive("vehicle.body_mass_kg", c.body_mass_kg)?;
                positive(
                    "vehicle.body_pitch_inertia_kg_m2",
                    c.body_pitch_inertia_kg_m2,
                )?;
                positive("vehicle.bogie_mass_kg", c.bogie_mass_kg)?;
                positive(
                    "vehicle.bogie_pitch_inertia_kg_m2",
                    c.bogie_pitch_inertia_kg_m2,
                )?;
                non_negative("vehicle.wheelset_mass_kg", c.wheelset_mass_kg)?;
                positive("vehicle.secondary_stiffness_n_m", c.secondary_stiffness_n_m)?;
                non_negative("vehicle.secondary_damping_n_s_m", c.secondary_damping_n_s_m)?;
                positive("vehicle.primary_stiffness_n_m", c.primary_stiffness_n_m)?;
                non_negative("vehicle.primary_damping_n_s_m", c.primary_damping_n_s_m)?;
                positive("vehicle.bogie_distance_m", c.bogie_distance_m)?;
                positive("vehicle.axle_spacing_m", c.axle_spacing_m)?;
                for (f, r) in [
                    ("vehicle.body_cg_ratio", c.body_cg_ratio),
                    ("vehicle.bogie_cg_ratio", c.bogie_cg_ratio),
                ] {
                    if !(r.is_finite() && r > 0.0 && r < 1.0) {
                        return Err(ParamError::range(f, r, "in (0, 1)"));
                    }
                }
            }
        }
        Ok(())
    }
}

impl TrackSpec {
    /// The lead-in actually used [m].
    pub fn lead_in(&self) -> f64 {
        self.lead_in_m
            .unwrap_or(if self.random.is_some() { 40.0 } else { 0.0 })
    }

    pub fn validate(&self, span_m: f64) -> Result<(), ParamError> {
        if let Some(l) = self.lead_in_m {
            non_negative("track.lead_in_m", l)?;
        }
        if let Some(r) = &self.random {
            r.validate()?;
            if r.fade_in_m > self.lead_in() {
                return Err(ParamError::range(
                    "track.random.fade_in_m",
                    r.fade_in_m,
                    &format!("<= track.lead_in_m ({} m)", self.lead_in()),
                ));
            }
        }
        if let Some(d) = &self.defects {
            d.validate(span_m)?;
        }
        Ok(())
    }
}

impl RandomSpec {
    pub fn validate(&self) -> Result<(), ParamError> {
        match self.spectrum {
            SpectrumKind::FraFryba | SpectrumKind::FraUs => {
                if let Some(c) = self.class {
                    if !(1..=6).contains(&c) {
                        return Err(ParamError::range("track.random.class", c, "in 1..=6"));
                    }
                }
                for (f, present) in [
                    (
                        "track.random.roughness_coefficient_m3_cycle",
                        self.roughness_coefficient_m3_cycle.is_some(),
                    ),
                    ("track.random.n1_cycle_m", self.n1_cycle_m.is_some()),
                    ("track.random.n2_cycle_m", self.n2_cycle_m.is_some()),
                ] {
                    if present {
                        return Err(ParamError::invalid(
                            f,
                            "only for spectrum \"custom\" (the FRA spectra fix it by class)",
                        ));
                    }
                }
            }
            SpectrumKind::Custom => {
                if self.class.is_some() {
                    return Err(ParamError::invalid(
                        "track.random.class",
                        "not used with spectrum \"custom\"; give roughness_coefficient_m3_cycle, n1_cycle_m, n2_cycle_m",
                    ));
                }
                let a = self.roughness_coefficient_m3_cycle.ok_or_else(|| {
                    ParamError::invalid(
                        "track.random.roughness_coefficient_m3_cycle",
                        "required for spectrum \"custom\"",
                    )
                })?;
                non_negative("track.random.roughness_coefficient_m3_cycle", a)?;
                positive("track.random.n1_cycle_m", self.n1_cycle_m.unwrap_or(0.0233))?;
                positive("track.random.n2_cycle_m", self.n2_cycle_m.unwrap_or(0.131))?;
            }
        }
        if self.harmonics == 0 || self.harmonics > 100_000 {
            return Err(ParamError::range(
                "track.random.harmonics",
                self.harmonics,
                "in 1..=100000",
            ));
        }
        positive("track.random.n_min_cycle_m", self.n_min_cycle_m)?;
        if !(self.n_max_cycle_m.is_finite() && self.n_max_cycle_m > self.n_min_cycle_m) {
            return Err(ParamError::range(
                "track.random.n_max_cycle_m",
                self.n_max_cycle_m,
                &format!("> n_min_cycle_m ({})", self.n_min_cycle_m),
            ));
        }
        if self.n_max_cycle_m > 10.0 {
            return Err(ParamError::range(
                "track.random.n_max_cycle_m",
                self.n_max_cycle_m,
                "<= 10 cycle/m (wavelengths >= 0.1 m)",
            ));
        }
        non_negative("track.random.fade_in_m", self.fade_in_m)?;
        Ok(())
    }
}

impl DefectSpec {
    pub fn validate(&self, span_m: f64) -> Result<(), ParamError> {
        if !self.depth_m.is_finite() || self.depth_m.abs() > 0.1 {
            return Err(ParamError::range(
                "track.defects.depth_m",
                self.depth_m,
                "in [-0.1, 0.1] m",
            ));
        }
        positive("track.defects.length_m", self.length_m)?;
        if !(self.first_m.is_finite() && self.first_m >= 0.0 && self.first_m <= span_m) {
            return Err(ParamError::range(
                "track.defects.first_m",
                self.first_m,
                &format!("in [0, span_m = {span_m}]"),
            ));
        }
        non_negative("track.defects.spacing_m", self.spacing_m)?;
        if let Some(c) = self.count {
            if c > 10_000 {
                return Err(ParamError::range("track.defects.count", c, "<= 10000"));
            }
        }
        Ok(())
    }

    /// Start positions C of the defects (Eqs. 31–32).
    pub fn starts(&self, span_m: f64) -> Vec<f64> {
        let pitch = self.spacing_m + self.length_m;
        let n = match self.count {
            Some(c) => c,
            None => ((span_m - self.first_m) / pitch + 1e-12).floor() as usize + 1,
        };
        (0..n).map(|k| self.first_m + k as f64 * pitch).collect()
    }
}

impl SolverSpec {
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= 0.1) {
            return Err(ParamError::range("solver.dt_s", self.dt_s, "in (0, 0.1] s"));
        }
        if !(self.newmark_gamma.is_finite()
            && self.newmark_gamma >= 0.5
            && self.newmark_gamma <= 1.0)
        {
            return Err(ParamError::range(
                "solver.newmark_gamma",
                self.newmark_gamma,
                "in [0.5, 1] (unconditional stability needs γ >= 1/2)",
            ));
        }
        let beta_min = 0.25 * (self.newmark_gamma + 0.5).powi(2);
        if !(self.newmark_beta.is_finite()
            && self.newmark_beta >= beta_min - 1e-12
            && self.newmark_beta <= 0.5)
        {
            return Err(ParamError::range(
                "solver.newmark_beta",
                self.newmark_beta,
                &format!("in [(γ+1/2)²/4 = {beta_min}, 0.5] (unconditionally stable)"),
            ));
        }
        non_negative("solver.tail_s", self.tail_s)?;
        Ok(())
    }
}
