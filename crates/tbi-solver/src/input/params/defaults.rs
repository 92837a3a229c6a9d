//! Default values of every optional field of the schema, with their sources.

use crate::input::case::{AmplitudeConvention, SpectrumKind, VehicleModel};

/// Train speed \[m/s\] (80 m/s, the speed of the paper's defect studies).
pub const SPEED_M_S: f64 = 80.0;
/// Span L \[m\] (paper: 30 m).
pub const SPAN_M: f64 = 30.0;
/// Young's modulus E \[Pa\] (assumed: the paper does not state E and I separately).
pub const YOUNGS_MODULUS_PA: f64 = 29.43e9;
/// Second moment of area I \[m⁴\] (assumed, with E).
pub const SECOND_MOMENT_M4: f64 = 4.2155;
/// Mass per length m \[kg/m\] (assumed: 36 t/m).
pub const MASS_PER_LENGTH_KG_M: f64 = 36_000.0;
/// Modal damping ratio ξ \[-\] (assumed: 2.5 %).
pub const DAMPING_RATIO: f64 = 0.025;
/// Number of modes n (paper: 20).
pub const MODES: usize = 20;
/// Interior deck points where the deck acceleration is tracked.
pub const DECK_POINTS: usize = 15;
/// EN 1990 A2.4.4.2.1 deck-acceleration band: modes up to max(30 Hz, 1.5 f₁, f₃) \[Hz\].
pub const DECK_ACCEL_MIN_CUTOFF_HZ: f64 = 30.0;

/// Cars in a car10 train (paper: 5).
pub const CARS: usize = 5;
/// Gap from one car's rear axle to the next car's front axle \[m\] (paper: 4 m).
pub const GAP_M: f64 = 4.0;
/// Car body mass m₀ \[kg\] (Wu & Yang 2003).
pub const BODY_MASS_KG: f64 = 41_750.0;
/// Car body pitch inertia I₀ \[kg·m²\] (Wu & Yang 2003).
pub const BODY_PITCH_INERTIA_KG_M2: f64 = 2.08e6;
/// Bogie mass \[kg\] (Wu & Yang 2003).
pub const BOGIE_MASS_KG: f64 = 3_040.0;
/// Bogie pitch inertia \[kg·m²\] (Wu & Yang 2003).
pub const BOGIE_PITCH_INERTIA_KG_M2: f64 = 3_930.0;
/// Wheelset mass \[kg\] (Wu & Yang 2003).
pub const WHEELSET_MASS_KG: f64 = 1_780.0;
/// Secondary stiffness per bogie \[N/m\] (Wu & Yang 2003; the paper's k_p).
pub const SECONDARY_STIFFNESS_N_M: f64 = 530e3;
/// Secondary damping per bogie \[N·s/m\] (Wu & Yang 2003; the paper's c_p).
pub const SECONDARY_DAMPING_N_S_M: f64 = 90.2e3;
/// Primary stiffness per axle \[N/m\] (Wu & Yang 2003; the paper's k_s).
pub const PRIMARY_STIFFNESS_N_M: f64 = 1_180e3;
/// Primary damping per axle \[N·s/m\] (Wu & Yang 2003; the paper's c_s).
pub const PRIMARY_DAMPING_N_S_M: f64 = 39.2e3;
/// Bogie centre distance l₀ \[m\] (Wu & Yang 2003).
pub const BOGIE_DISTANCE_M: f64 = 17.5;
/// Axle spacing in a bogie \[m\] (Wu & Yang 2003).
pub const AXLE_SPACING_M: f64 = 2.5;
/// Body centre-of-gravity ratio a₀ (symmetric car).
pub const BODY_CG_RATIO: f64 = 0.5;
/// Bogie centre-of-gravity ratio a₁ (symmetric bogie).
pub const BOGIE_CG_RATIO: f64 = 0.5;

/// Moving/sprung mass \[kg\] (the sprung-mass benchmark of the paper's §3, Fig. 4).
pub const MASS_KG: f64 = 5750.0;
/// Sprung-mass suspension stiffness \[N/m\] (the same benchmark).
pub const STIFFNESS_N_M: f64 = 1595e3;

/// Lead-in on a smooth approach \[m\].
pub const LEAD_IN_SMOOTH_M: f64 = 0.0;
/// Lead-in with random roughness \[m\] (room for the fade-in and the settling of the cars).
pub const LEAD_IN_ROUGH_M: f64 = 40.0;
/// FRA class of the random roughness.
pub const ROUGHNESS_CLASS: u32 = 4;
/// Seed of the phase stream (a study sets it per sample).
pub const ROUGHNESS_SEED: u64 = 1;
/// Harmonics N (paper: 180).
pub const HARMONICS: usize = 180;
/// Lower band limit \[cycle/m\] (paper: 0.0233).
pub const N_MIN_CYCLE_M: f64 = 0.0233;
/// Upper band limit \[cycle/m\] (paper: 0.131).
pub const N_MAX_CYCLE_M: f64 = 0.131;
/// Fade-in length of the roughness \[m\].
pub const FADE_IN_M: f64 = 20.0;
/// Spectrum of the random roughness: Frýba's FRA classes.
pub const SPECTRUM: SpectrumKind = SpectrumKind::FraFryba;
/// Amplitude convention: the paper's Eq. (27).
pub const AMPLITUDE: AmplitudeConvention = AmplitudeConvention::Paper;
/// Vehicle model: a train of 10-DOF cars.
pub const VEHICLE_MODEL: VehicleModel = VehicleModel::Car10;
/// Axle positions of moving forces/masses \[m\]: one axle.
pub const AXLES_M: [f64; 1] = [0.0];
/// Sprung-mass suspension damping \[N·s/m\] and unsprung mass \[kg\].
pub const SPRUNG_DAMPING_N_S_M: f64 = 0.0;
pub const UNSPRUNG_MASS_KG: f64 = 0.0;
/// Free-vibration tail \[s\], event splitting, contact loss as a failure.
pub const TAIL_S: f64 = 0.0;
pub const SPLIT_EVENTS: bool = true;
pub const STATIC_CORRECTION: bool = true;
pub const FAIL_ON_CONTACT_LOSS: bool = false;

/// Defect depth ζ \[m\] (paper: 5 mm).
pub const DEFECT_DEPTH_M: f64 = 0.005;
/// Defect length η \[m\] (assumed: 5 m).
pub const DEFECT_LENGTH_M: f64 = 5.0;
/// First defect position B \[m\] (paper, case 1: 12.5 m).
pub const DEFECT_FIRST_M: f64 = 12.5;
/// Rail length A between defects \[m\] (≥ L: a single defect).
pub const DEFECT_SPACING_M: f64 = 1000.0;

/// Time step Δt \[s\] (paper: 2.5e-4 s).
pub const DT_S: f64 = 2.5e-4;
/// The sampling step of the exact modal solver \[s\] (its peaks are found between samples).
pub const EXACT_MODAL_DT_S: f64 = 1e-3;
/// Newmark β (paper: 1/4, average acceleration).
pub const NEWMARK_BETA: f64 = 0.25;
/// Newmark γ (paper: 1/2).
pub const NEWMARK_GAMMA: f64 = 0.5;

/// Sleeper spacing of the axle-load distribution \[m\].
pub const SLEEPER_SPACING_M: f64 = 0.6;
/// Bending stiffness of one 60E1 rail: 210 GPa × 30.38e-6 m⁴ \[N·m²\].
pub const RAIL_BENDING_STIFFNESS_N_M2: f64 = 210e9 * 30.38e-6;
/// Stiffness of one rail seat (pad, sleeper and ballast in series) \[N/m\].
pub const RAIL_SEAT_STIFFNESS_N_M: f64 = 100e6;

/// Wheel radius R of the contact models \[m\] (a nominal 0.92 m wheel; assumed).
pub const WHEEL_RADIUS_M: f64 = 0.46;

// The track layer (`track.structure`): Zhai, Wang & Lin (2004), per rail seat of one rail,
// doubled for the one rail line of the 2-D model, which carries whole axles (docs/parameters.md).
/// Rail: E = 2.059e11 Pa, I = 3.217e-5 m⁴ per rail; two rails \[N·m²\].
pub const TRACK_RAIL_BENDING_STIFFNESS_N_M2: f64 = 2.0 * 2.059e11 * 3.217e-5;
/// Rail mass: 60.64 kg/m per rail; two rails \[kg/m\].
pub const TRACK_RAIL_MASS_KG_M: f64 = 2.0 * 60.64;
/// Rail pad: 6.5e7 N/m and 7.5e4 N·s/m per rail seat; two seats.
pub const TRACK_PAD_STIFFNESS_N_M: f64 = 2.0 * 6.5e7;
pub const TRACK_PAD_DAMPING_N_S_M: f64 = 2.0 * 7.5e4;
/// Sleeper: 125.5 kg per half sleeper; a whole sleeper \[kg\], at 0.6 m.
pub const TRACK_SLEEPER_MASS_KG: f64 = 2.0 * 125.5;
pub const TRACK_SLEEPER_SPACING_M: f64 = 0.6;
/// Ballast under a rail seat: 531.4 kg, 137.75e6 N/m, 5.88e4 N·s/m; two seats.
pub const TRACK_BALLAST_MASS_KG: f64 = 2.0 * 531.4;
pub const TRACK_BALLAST_STIFFNESS_N_M: f64 = 2.0 * 137.75e6;
pub const TRACK_BALLAST_DAMPING_N_S_M: f64 = 2.0 * 5.88e4;
/// Subgrade (sub-ballast) under a rail seat: 77.5e6 N/m, 3.115e4 N·s/m; two seats.
pub const TRACK_SUBGRADE_STIFFNESS_N_M: f64 = 2.0 * 77.5e6;
pub const TRACK_SUBGRADE_DAMPING_N_S_M: f64 = 2.0 * 3.115e4;
/// Non-ballasted deck, the pad under a sleeper: 120e6 N/m, 60e4 N·s/m per rail seat; two.
pub const TRACK_SLAB_DECK_STIFFNESS_N_M: f64 = 2.0 * 120e6;
pub const TRACK_SLAB_DECK_DAMPING_N_S_M: f64 = 2.0 * 60e4;
/// Rail modelled beyond the farthest wheel on each side, so that its free ends do not matter
/// \[m\] (measured: docs/validation.md).
pub const TRACK_END_MARGIN_M: f64 = 15.0;
/// Travel over which a train started from its static state on a track layer settles \[m\]:
/// the default lead-in with `track.structure`, and where the track's peaks start (measured:
/// the rail under a load at half the critical speed within 2e-3 of its steady state 5–10 m
/// after the start, 5.7e-2 over the first 5 m).
pub const TRACK_SETTLE_M: f64 = 10.0;
/// The wavelengths kept of a measured level \[m\]: from 1 m (four samples of a recording at
/// the usual 0.25 m) to 70 m (the upper end of EN 13848-1's D2 band; recalled): tbi's choice.
pub const PROFILE_BAND_M: [f64; 2] = [1.0, 70.0];
