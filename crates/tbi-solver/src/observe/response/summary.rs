//! What a passage reports: the summary (peaks with their time and place, per span and per
//! car, comfort levels) and, on request, time histories.

use serde::{Deserialize, Serialize};

use crate::observe::comfort::ComfortLevels;

/// Peaks of one car, over its time on the bridge (first axle in → last axle out) unless named
/// `whole_run`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CarPeaks {
    /// max |z̈₀| on the bridge \[m/s²\].
    pub max_body_accel_m_s2: f64,
    /// max |θ̈₀| on the bridge \[rad/s²\].
    pub max_body_pitch_accel_rad_s2: f64,
    /// max |z₀| on the bridge \[m\].
    pub max_body_displacement_m: f64,
    /// max |θ₀| on the bridge \[rad\].
    pub max_body_pitch_rad: f64,
    /// max |z̈₀| over the whole run (approach, bridge, tail) \[m/s²\].
    pub max_body_accel_whole_run_m_s2: f64,
    /// max |θ̈₀| over the whole run \[rad/s²\].
    pub max_body_pitch_accel_whole_run_rad_s2: f64,
    /// r.m.s. of z̈₀ while the car is on the span \[m/s²\].
    pub body_accel_rms_m_s2: f64,
    /// Sperling W_z of z̈₀ while the car is on the span.
    pub sperling_wz: f64,
    /// ISO 2631-1 W_k-weighted r.m.s. of z̈₀ while the car is on the span \[m/s²\].
    pub iso2631_wk_rms_m_s2: f64,
}

/// The peaks of one force output of the exact modal solver (`forces` in the summary, with
/// `solver.force_outputs`): its dynamic extremes with their times, and the extremes of its
/// static value under the same axle loads as they move.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ForcePeak {
    /// The quantity's id (`bending_moment_span1`, `shear_span1_left`, `reaction_support2`,
    /// `bending_moment_support2`, …) and its unit (N·m or N).
    pub id: String,
    pub unit: String,
    pub max: f64,
    pub time_of_max_s: f64,
    pub min: f64,
    pub time_of_min_s: f64,
    pub static_max: f64,
    pub static_min: f64,
}

impl ForcePeak {
    /// The dynamic extreme on the side of the larger static extreme, over that static extreme
    /// (φ'dyn + 1 like for like).
    pub fn amplification(&self) -> f64 {
        if self.static_max.abs() >= self.static_min.abs() {
            self.max / self.static_max
        } else {
            self.min / self.static_min
        }
    }
}

/// Peaks of one span (`spans` in the summary).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SpanPeaks {
    /// Left support, from the bridge's left end \[m\].
    pub start_m: f64,
    pub length_m: f64,
    /// max_t of the mid-span deflection \[m\], positive down, and its reported time \[s\].
    pub max_midspan_deflection_m: f64,
    pub time_of_max_deflection_s: f64,
    /// Largest static mid-span deflection under the same axle loads, same modes \[m\].
    pub static_midspan_deflection_m: f64,
    /// max / static mid-span deflection.
    pub daf: f64,
    /// max |ẅ| at mid-span, all modes \[m/s²\], and its reported time \[s\].
    pub max_midspan_accel_m_s2: f64,
    pub time_of_max_midspan_accel_s: f64,
    /// max over the span's deck points of |ẅ|, all modes \[m/s²\].
    pub max_deck_accel_m_s2: f64,
    /// max over the span's deck points of |ẅ|, modes up to `deck_accel_cutoff_hz` \[m/s²\].
    pub max_deck_accel_en1990_m_s2: f64,
    pub deck_accel_cutoff_hz: f64,
    /// Reported time \[s\] and position \[m, from the bridge's left end\] of that maximum.
    pub time_of_max_deck_accel_en1990_s: f64,
    pub position_of_max_deck_accel_en1990_m: f64,
    /// max |rotation| at the left and at the right support of the span \[rad\].
    pub max_left_end_rotation_rad: f64,
    pub max_right_end_rotation_rad: f64,
    /// The larger of the two \[rad\].
    pub max_end_rotation_rad: f64,
}

/// The summary of one passage (`summary.json`). Fields added later read as their defaults
/// from older records.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Summary {
    /// Dynamic amplification factor of the mid-span deflection.
    pub daf: f64,
    /// max_t w(L/2, t) \[m\], positive down.
    pub max_midspan_deflection_m: f64,
    /// Reported time of that maximum \[s\] (t = 0: first axle at the left support).
    pub time_of_max_deflection_s: f64,
    /// Largest static mid-span deflection under the same axle loads \[m\].
    pub static_midspan_deflection_m: f64,
    /// max |ẅ(L/2)| with all modes \[m/s²\].
    pub max_midspan_accel_m_s2: f64,
    /// max over the deck points of |ẅ| with all modes \[m/s²\].
    pub max_deck_accel_m_s2: f64,
    /// max over the deck points of |ẅ| with the modes up to `deck_accel_cutoff_hz` \[m/s²\].
    pub max_deck_accel_en1990_m_s2: f64,
    /// Cutoff of the EN 1990 deck acceleration \[Hz\].
    pub deck_accel_cutoff_hz: f64,
    /// Max over cars of the body's peak |vertical acceleration| while the car is on the bridge
    /// (for a sprung mass, the mass's) \[m/s²\].
    pub max_car_body_accel_m_s2: f64,
    /// Max over cars of the body's peak |pitch acceleration| on the bridge \[rad/s²\].
    pub max_car_body_pitch_accel_rad_s2: f64,
    /// Max over cars of the body's peak |vertical acceleration| over the whole run (the rough
    /// approach and the tail included) \[m/s²\].
    pub max_car_body_accel_whole_run_m_s2: f64,
    /// Max over cars of the body's peak |pitch acceleration| over the whole run \[rad/s²\].
    pub max_car_body_pitch_accel_whole_run_rad_s2: f64,
    /// Max over cars of the r.m.s. body acceleration on the span \[m/s²\].
    pub car_body_accel_rms_m_s2: f64,
    /// Max over cars of the Sperling ride index W_z (r.m.s. form).
    pub sperling_wz: f64,
    /// Max over cars of the ISO 2631-1 W_k-weighted r.m.s. body acceleration \[m/s²\].
    pub iso2631_wk_rms_m_s2: f64,
    /// Comfort levels these values fall in.
    pub comfort: ComfortLevels,
    /// Smallest contact force of any wheel \[N\].
    pub min_contact_force_n: f64,
    /// Largest contact force of any wheel \[N\].
    pub max_contact_force_n: f64,
    /// Any contact force below zero.
    pub contact_loss: bool,
    /// First bending frequency f₁ \[Hz\].
    pub first_frequency_hz: f64,
    /// Critical speeds v_cr,k = d f₁/k, k = 1…4 \[m/s\] (empty without a car period).
    pub critical_speeds_m_s: Vec<f64>,
    /// Time steps taken (including event sub-steps).
    pub steps: usize,
    /// Simulated duration \[s\].
    pub duration_s: f64,
    /// Per-car peaks, one per car body front to rear (a 10-DOF car, each body of an
    /// articulated set, a sprung mass; moving loads have none).
    pub cars: Vec<CarPeaks>,
    /// Reported time of the largest |mid-span acceleration| \[s\].
    pub time_of_max_midspan_accel_s: f64,
    /// Reported time of the largest EN 1990 deck acceleration \[s\] and the deck point where it
    /// occurs, from the left support \[m\].
    pub time_of_max_deck_accel_en1990_s: f64,
    pub position_of_max_deck_accel_en1990_m: f64,
    /// Reported time of the largest car-body acceleration on the bridge \[s\] and the car (1 = the
    /// first) it occurs in.
    pub time_of_max_car_body_accel_s: f64,
    pub car_of_max_car_body_accel: usize,
    /// Reported time of the smallest contact force \[s\] and its wheel (1 = the first axle).
    pub time_of_min_contact_force_s: f64,
    pub wheel_of_min_contact_force: usize,
    /// Axle positions behind the first axle, front to rear \[m\].
    pub axle_positions_m: Vec<f64>,
    /// Static load of each axle, front to rear \[N\].
    pub static_axle_loads_n: Vec<f64>,
    /// Natural frequency of every mode, in mode order \[Hz\] (a series: span by span).
    pub modes_hz: Vec<f64>,
    /// Per span, from the left end.
    pub spans: Vec<SpanPeaks>,
    /// The span (1 = the first) of the top-level `daf`, `max_midspan_deflection_m` and
    /// `max_deck_accel_en1990_m_s2`.
    pub span_of_max_daf: usize,
    pub span_of_max_midspan_deflection: usize,
    pub span_of_max_deck_accel_en1990: usize,
    /// max |rotation| at any support of any span \[rad\] (EN 1990 A2.4.4.3.2).
    pub max_end_rotation_rad: f64,
    /// Moments, shears and reactions (`solver.force_outputs`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub forces: Vec<ForcePeak>,
    /// Running safety with a contact law (`contact.model` linear or Hertz; absent with rigid
    /// contact, whose contact forces are `min_contact_force_n`, `max_contact_force_n`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub running_safety: Option<RunningSafety>,
    /// The standard deviation of the rail's longitudinal level over the bridge in the D1 band
    /// of EN 13848-1 (wavelengths 3–25 m) \[m\], for reading an FRA class against the track
    /// quality levels: the random and measured profiles' harmonics of those wavelengths (an
    /// ideal band-pass), defects excluded. Absent without random roughness or a measured level.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_sigma_d1_m: Option<f64>,
    /// The track layer's peaks (`track.structure`; absent without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track: Option<TrackPeaks>,
}

/// The largest responses of a track layer over a passage (every seat of the modelled
/// track, approaches included).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TrackPeaks {
    /// max over wheels and time of the rail's deflection under a wheel \[m\].
    pub max_rail_deflection_m: f64,
    /// max over seats and time of the rail-seat (pad) force, compression positive \[N\].
    pub max_rail_seat_force_n: f64,
    /// max over seats and time of the force under a sleeper: in the ballast (ballasted
    /// track) or in the support layer (slab track), compression positive \[N\].
    pub max_ballast_force_n: f64,
}

/// The wheels' running safety over a passage with a contact law.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RunningSafety {
    /// max over wheels and time of ΔQ/Q₀ = (Q₀ − Q)/Q₀, Q₀ the wheel's static load (1: the
    /// wheel left the rail).
    pub max_wheel_unloading_ratio: f64,
    /// The longest time one wheel was off the rail, and the total over all wheels \[s\].
    pub longest_contact_loss_s: f64,
    pub total_contact_loss_s: f64,
    /// The wheels that left the rail (1 = the first axle).
    pub wheels_losing_contact: Vec<usize>,
}

/// Time histories at the nominal steps (`history.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    pub columns: Vec<String>,
    /// Row-major values, `columns.len()` per row.
    pub data: Vec<f64>,
}

impl History {
    pub fn rows(&self) -> usize {
        self.data.len() / self.columns.len().max(1)
    }
    /// Column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.columns.iter().position(|x| x == name)?;
        let w = self.columns.len();
        Some(self.data.iter().skip(c).step_by(w).copied().collect())
    }
}
