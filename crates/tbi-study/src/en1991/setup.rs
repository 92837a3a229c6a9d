//! The set-up of the analysis: the deck type and its damping, the trains, the speeds and mass
//! variants of EN 1991-2 §6.4.6 for a case, as a study.

use std::path::Path;

use serde::Serialize;
use serde_json::{json, Value};
use tbi_solver::en1991::{additional_damping, table_6_6_damping, BridgeType};
use tbi_solver::params::{UnitModel, VehicleParams};

use crate::io::input::InputError;
use crate::report::sig4;
use crate::study::catalogue::Formation;
use crate::study::{AxisSpec, StudySpec};

/// Deck acceleration limit of EN 1990 A2.4.4.2.1(4)P.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Deck {
    /// Ballasted track: 3.5 m/s².
    Ballasted,
    /// Direct fastening (ballastless): 5 m/s².
    Ballastless,
}

impl Deck {
    pub fn limit_m_s2(self) -> f64 {
        match self {
            Deck::Ballasted => 3.5,
            Deck::Ballastless => 5.0,
        }
    }
    pub(crate) fn name(self) -> &'static str {
        match self {
            Deck::Ballasted => "ballasted",
            Deck::Ballastless => "ballastless (direct fastening)",
        }
    }
}

/// The bridge types of EN 1991-2 Table 6.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// Steel and composite.
    SteelComposite,
    /// Prestressed concrete.
    PrestressedConcrete,
    /// Filler beam and reinforced concrete.
    ReinforcedConcrete,
}

impl Kind {
    pub(crate) fn table(self) -> BridgeType {
        match self {
            Kind::SteelComposite => BridgeType::SteelComposite,
            Kind::PrestressedConcrete => BridgeType::PrestressedConcrete,
            Kind::ReinforcedConcrete => BridgeType::ReinforcedConcrete,
        }
    }
    pub(crate) fn name(self) -> &'static str {
        match self {
            Kind::SteelComposite => "steel and composite",
            Kind::PrestressedConcrete => "prestressed concrete",
            Kind::ReinforcedConcrete => "filler beam and reinforced concrete",
        }
    }
}

/// The options of `tbi en1991`.
#[derive(Debug, Clone)]
pub struct Options {
    pub line_speed_km_h: f64,
    pub bridge_type: Option<Kind>,
    pub deck: Deck,
    pub mass_kg_m: Option<(f64, f64)>,
    pub trains: Vec<String>,
    /// Trains given as axle lists (files or folders as `tbi screen` reads them), run as moving
    /// forces.
    pub train_files: Vec<std::path::PathBuf>,
    /// HSLM-B's N and d \[m\] for the simply supported spans below 7 m (from Fig. 6.14).
    pub hslm_b: Option<(usize, f64)>,
    pub step_km_h: f64,
    /// Track realisations for the simulated rough-track increment (None: the default,
    /// [`DEFAULT_ROUGHNESS_SAMPLES`], when the case has random roughness).
    pub roughness_samples: Option<usize>,
    /// Write the study (DIR/en1991_study.json) and stop: for `tbi slurm`.
    pub study_only: bool,
    /// The classification factor α of LM71 and SW/0.
    pub alpha: f64,
    pub maintenance: super::MaintenanceArg,
    pub edition: super::Edition,
    /// Fill over the deck \[m\] (Eq. 6.6).
    pub cover_depth_m: f64,
    /// The comfort level of EN 1990 Table A2.9 (b_v).
    pub comfort: Comfort,
    /// The end-rotation limit the National Annex sets \[rad\] (None: reported, not judged).
    pub end_rotation_limit_rad: Option<f64>,
    /// Distance from the bearing axis to the deck end \[m\] (None: the deck-end vertical
    /// displacement is not assessed).
    pub deck_end_overhang_m: Option<f64>,
    /// The length Table 6.6 (and Δζ) is entered with on a continuous deck.
    pub damping_length: DampingLength,
}

/// The length EN 1991-2 Table 6.6 and Eq. (6.13) are entered with on a continuous deck (a
/// series of simply supported spans takes each span's own length).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingLength {
    /// The determinant length L_Φ of Table 6.2 (the default).
    LPhi,
    /// The longest span.
    Longest,
}

/// The comfort levels of EN 1990 Table A2.9.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Comfort {
    /// b_v = 1.0 m/s².
    VeryGood,
    /// b_v = 1.3 m/s².
    Good,
    /// b_v = 2.0 m/s².
    Acceptable,
}

impl Comfort {
    pub fn b_v_m_s2(self) -> f64 {
        use tbi_solver::comfort::limits::*;
        match self {
            Comfort::VeryGood => EN1990_VERY_GOOD_M_S2,
            Comfort::Good => EN1990_GOOD_M_S2,
            Comfort::Acceptable => EN1990_ACCEPTABLE_M_S2,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Comfort::VeryGood => "very good",
            Comfort::Good => "good",
            Comfort::Acceptable => "acceptable",
        }
    }
}

impl Options {
    /// What the screen and the static part take of these options.
    pub fn screen(&self) -> super::ScreenOptions {
        super::ScreenOptions {
            line_speed_km_h: self.line_speed_km_h,
            bridge_type: self.bridge_type,
            maintenance: self.maintenance,
            edition: self.edition,
            cover_depth_m: self.cover_depth_m,
        }
    }
}

/// Track realisations of the rough-track study by default.
pub const DEFAULT_ROUGHNESS_SAMPLES: usize = 10;

/// The lowest speed of the series \[m/s\] (§6.4.6.2(3): dynamic analyses from 40 m/s).
pub const V_MIN_M_S: f64 = 40.0;
/// The most signature peaks a train without a regular load spacing is refined at (a regular
/// train's D/k, k = 1 … 6, are six a frequency).
pub const SIGNATURE_PEAKS: usize = 8;
/// The smallest signature peak refined, as a share of the train's largest over the analysis's
/// wavelengths.
pub const SIGNATURE_SHARE: f64 = 0.1;

/// One train of the analysis.
#[derive(Debug, Clone, Serialize)]
pub struct TrainSetup {
    pub name: String,
    /// Whether its model is moving forces (Δζ applies).
    pub moving_forces: bool,
    /// ζ of Table 6.6 (or of the case) \[-\] (of the first span when they differ).
    pub damping_ratio: f64,
    /// Δζ of Eq. (6.13) added \[-\] (0 for interaction models; of the first span).
    pub additional_damping_ratio: f64,
    /// ζ + Δζ of every span \[-\] (one entry for one span or a continuous deck).
    pub damping_ratio_per_span: Vec<f64>,
    /// The regular load spacing D \[m\] its resonances are refined at (None: not regular).
    pub load_spacing_m: Option<f64>,
    /// Without a regular load spacing: the wavelengths λ \[m\] of its signature's largest peaks
    /// (for each refined frequency f at most [`SIGNATURE_PEAKS`], each at least
    /// [`SIGNATURE_SHARE`] of the largest over the wavelengths 40 m/s / f … v_max / f), all of
    /// them in increasing order; its resonances are refined at v = f λ as a regular train's at
    /// f D/k.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub signature_wavelengths_m: Vec<f64>,
    /// The same per refined frequency, in the order of the analysis's frequencies.
    #[serde(skip)]
    pub(crate) signature_peaks_m: Vec<Vec<f64>>,
    /// For a train other than HSLM-A: whether the HSLM covers it by the limits of EN 1991-2
    /// Annex E.1 (`Some(false)`: a limit exceeded; None: not determinable from its model,
    /// or an HSLM train itself), with the limits exceeded.
    pub covered_by_hslm: Option<bool>,
    pub hslm_limits_exceeded: Vec<String>,
    /// The `vehicle.units` of a train given as an axle list (`--train-file`; None for a train
    /// of the library): how its records are told apart.
    #[serde(skip)]
    pub(crate) units: Option<Value>,
}

/// The name of the train of a record's grid point `p`: its `vehicle.train`, or the train of
/// `trains` given as an axle list with its `vehicle.units` ("?" if neither).
pub(crate) fn train_name(trains: &[TrainSetup], p: &serde_json::Map<String, Value>) -> String {
    if let Some(n) = p.get("vehicle.train").and_then(Value::as_str) {
        return n.to_string();
    }
    p.get("vehicle.units")
        .and_then(|u| trains.iter().find(|t| t.units.as_ref() == Some(u)))
        .map_or_else(|| "?".to_string(), |t| t.name.clone())
}

/// The study of the analysis and what went into it.
pub struct Setup {
    pub spec: StudySpec,
    pub trains: Vec<TrainSetup>,
    pub speeds_m_s: Vec<f64>,
    pub first_frequency_hz: Vec<(String, f64)>,
    /// The longest span \[m\], and every span from the left end.
    pub span_m: f64,
    pub spans_m: Vec<f64>,
    pub continuity: tbi_solver::beam::span::Continuity,
    pub damping_source: String,
    /// The static part of the sheet.
    pub statics: super::StaticPart,
    /// The decision of Fig. 6.9, or why it could not be taken.
    pub screening: Result<super::ScreenReport, String>,
    /// The study of the interaction trains on the case's random roughness (the same speeds
    /// and masses, `samples` track realisations), or why there is none.
    pub rough: Result<StudySpec, String>,
}

pub(crate) fn bad(file: &Path, msg: impl std::fmt::Display) -> InputError {
    InputError::at(file, msg)
}

/// The regular load spacing of a train for its resonances: HSLM-A's coach length D, the car
/// period of identical cars, the pivot spacing of an articulated set, else none.
pub(crate) fn load_spacing(name: &str, v: &VehicleParams) -> Option<f64> {
    if let Some(t) = tbi_solver::trains::HSLM_A
        .iter()
        .find(|t| t.0.eq_ignore_ascii_case(name))
    {
        return Some(t.2);
    }
    if let Some(d) = tbi_solver::vehicle::Train::new(v).period_m {
        return Some(d);
    }
    let VehicleParams::Train(t) = v else {
        return None;
    };
    if let Some(d) = t.units.iter().find_map(|u| match &u.model {
        UnitModel::Articulated(a) => Some(a.pivot_spacing_m),
        _ => None,
    }) {
        return Some(d);
    }
    // cars of one length (their masses may differ): the car period
    let periods: Vec<f64> = t.units[..t.units.len() - 1]
        .iter()
        .filter(|u| matches!(u.model, UnitModel::Car10(_)))
        .map(|u| u.model.axle_span_m() + u.gap_m)
        .collect();
    (!periods.is_empty() && periods.iter().all(|d| (d - periods[0]).abs() < 1e-9))
        .then(|| periods[0])
}

pub(crate) fn is_moving_forces(v: &VehicleParams) -> bool {
    match v {
        VehicleParams::MovingForce(_) => true,
        VehicleParams::Train(t) => t
            .units
            .iter()
            .all(|u| matches!(u.model, UnitModel::Axles(_))),
        _ => false,
    }
}

/// The classification factor α within (0, 2].
pub fn check_alpha(alpha: f64) -> Result<(), InputError> {
    if alpha.is_finite() && alpha > 0.0 && alpha <= 2.0 {
        Ok(())
    } else {
        Err(InputError(format!(
            "--alpha: {alpha} is out of range (0, 2] (EN 1991-2 §6.3.2(3) lists 0.75 … 1.46)"
        )))
    }
}

pub(crate) fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

/// Build the study of the analysis of `case` (the JSON of a case file), in stages: the
/// options checked, the case's contact and random roughness taken out, the trains named, the
/// bridge (with the short-span and mode checks), the damping, the mass variants and the
/// frequencies the speeds are refined at, the trains set up, the speeds, the grid, then the
/// study and its rough-track twin.
pub fn setup(file: &Path, case: &Value, o: &Options) -> Result<Setup, InputError> {
    // the fields only the screen reads stay out of the study's cases
    let original = case;
    let (case, _) = super::take_extra(file, case)?;
    let case = &case;
    let (v, v_max) = check_options(file, case, o)?;
    // the bridge as resolved with a stand-in train
    let mut base = case.clone();
    let Taken {
        contact,
        random_roughness,
        samples,
    } = take_contact_and_roughness(file, &mut base, o)?;
    let (names, formations) = train_names(o)?;
    let with_train = |b: &Value, train: &str| with_train(b, train, o.hslm_b, &formations);
    let resolve = |c: &Value, what: &str| resolve(file, c, what);
    let p0 = resolve(&with_train(&base, "HSLM-A1"), "with HSLM-A1")?;
    let spans_m: Vec<f64> = p0.bridge.spans.iter().map(|s| s.length_m).collect();
    let continuity = p0.bridge.continuity;
    let continuous =
        spans_m.len() > 1 && continuity == tbi_solver::beam::span::Continuity::Continuous;
    let span = spans_m.iter().cloned().fold(0.0, f64::max);
    check_short_spans(file, &spans_m, continuous, o)?;
    let bridge = tbi_solver::bridge::Bridge::new(&p0.bridge);
    let statics = super::static_part(&bridge, o.alpha, o.comfort.b_v_m_s2(), &o.screen());
    let screening = super::screen_case(file, original, &o.screen()).map_err(|e| e.0);
    check_modes(file, &bridge, continuous, &spans_m)?;
    let l_phi = statics.dynamic_factor.l_phi_m;
    let Damping {
        lengths: damping_lengths,
        zetas,
        source: damping_source,
    } = damping(file, case, o, continuous, l_phi, span, &spans_m)?;
    let MassVariants {
        masses,
        f0s,
        refine_hz,
    } = mass_variants(file, &mut base, o, &p0, &bridge, continuous, spans_m.len())?;
    let trains = train_setups(
        file,
        &base,
        (&names, &formations),
        contact.as_ref(),
        o,
        (&damping_lengths, &zetas),
        (&refine_hz, v_max),
    )?;
    let speeds = speed_series(o, v_max, &trains, &refine_hz);
    // the study
    base.as_object_mut()
        .expect("an object")
        .entry("bridge")
        .or_insert_with(|| json!({}));
    let grid = analysis_grid(
        file,
        &base,
        o,
        (&names, &trains, &formations),
        contact.as_ref(),
        &speeds,
        &masses,
    );
    let spec = StudySpec {
        name: "en1991".into(),
        description: format!(
            "EN 1991-2:2003 §6.4.6 dynamic analysis: line speed {} km/h, speeds {:.1}…{:.1} m/s ({} speeds), {} trains, {} deck",
            sig4(v),
            V_MIN_M_S,
            v_max,
            speeds.len(),
            names.len(),
            o.deck.name()
        ),
        assumptions: vec![
            format!("damping ζ: {damping_source}; plus Δζ of EN 1991-2 Eq. (6.13) for moving-force models only (recalled from the standard, not read verbatim)"),
            "deck acceleration: the modes up to max(30 Hz, 1.5 f₁, f₃) (EN 1991-2 §6.4.6.3.3(3)), limit EN 1990 A2.4.4.2.1(4)P".into(),
            "φ'dyn = max y_dyn / y_stat − 1 at mid-span, same train (EN 1991-2 Eq. 6.14)".into(),
            "speeds: 40 m/s to 1.2 × line speed (§6.4.6.2), refined at v = f₀ D / k for each train".into(),
        ]
        .into_iter()
        .chain(random_roughness.is_some().then(|| {
            "track: the case's random roughness is taken out of this study (φ'dyn on the smooth track, §6.4.6.5(3))".to_string()
        }))
        .collect(),
        seed: 1,
        samples: crate::study::Samples::Fixed(1),
        random_parameters: Vec::new(),
        design: Default::default(),
        base,
        grid,
        keep_history: Vec::new(),
    };
    let had_roughness = random_roughness.is_some();
    let rough = rough_spec(&spec, &trains, random_roughness, samples, file);
    if let (Some(n), Err(reason)) = (o.roughness_samples, &rough) {
        return Err(bad(file, format!("--roughness-samples {n}: {reason}")));
    }
    let mut spec = spec;
    if had_roughness && rough.is_ok() {
        spec.assumptions.push(
            "track: the interaction trains run on the case's random roughness in rough_track/ (the simulated increment next to λφ'')".into(),
        );
    }
    Ok(Setup {
        rough,
        spec,
        trains,
        speeds_m_s: speeds,
        first_frequency_hz: f0s,
        span_m: span,
        spans_m,
        continuity,
        damping_source,
        statics,
        screening,
    })
}

/// The options of the analysis checked against the case; (line speed \[km/h\], the top speed
/// 1.2 × line speed \[m/s\]).
fn check_options(file: &Path, case: &Value, o: &Options) -> Result<(f64, f64), InputError> {
    check_alpha(o.alpha)?;
    for (name, v) in [
        ("--end-rotation-limit-rad", o.end_rotation_limit_rad),
        ("--deck-end-overhang-m", o.deck_end_overhang_m),
    ] {
        if let Some(x) = v {
            if !(x.is_finite() && x > 0.0) {
                return Err(InputError(format!("{name}: {x} must be a positive number")));
            }
        }
    }
    let Value::Object(case_map) = case else {
        return Err(bad(file, "a case must be a JSON object"));
    };
    for key in ["speed_m_s", "vehicle"] {
        if case_map.contains_key(key) {
            return Err(bad(
                file,
                format!("`{key}` is set by tbi en1991 (the HSLM trains and --train, speeds to 1.2 × --line-speed-km-h); remove it"),
            ));
        }
    }
    let v = o.line_speed_km_h;
    if !(v.is_finite() && v > 0.0 && v <= 600.0) {
        return Err(InputError(format!(
            "--line-speed-km-h: {v} is out of range (0, 600] km/h"
        )));
    }
    let v_max = 1.2 * v / 3.6;
    if v_max <= V_MIN_M_S {
        return Err(InputError(format!(
            "--line-speed-km-h: 1.2 × {v} km/h = {:.1} m/s is not above the 40 m/s where the speed series starts (EN 1991-2 §6.4.6.2(3))",
            v_max
        )));
    }
    if !(o.step_km_h > 0.0 && o.step_km_h <= 5.0) {
        return Err(InputError(format!(
            "--speed-step-km-h: {} is out of range (0, 5] km/h",
            o.step_km_h
        )));
    }
    if let Some((lo, hi)) = o.mass_kg_m {
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
            return Err(InputError(format!(
                "--mass-kg-m: {lo:?},{hi:?} must be LOW,HIGH with 0 < LOW ≤ HIGH [kg/m]"
            )));
        }
    }
    Ok((v, v_max))
}

/// What [`setup`] takes out of the case's base: the contact law (for the interaction trains),
/// the random roughness (for the rough-track study) and its realisations.
struct Taken {
    contact: Option<Value>,
    random_roughness: Option<Value>,
    samples: usize,
}

fn take_contact_and_roughness(
    file: &Path,
    base: &mut Value,
    o: &Options,
) -> Result<Taken, InputError> {
    // a contact law applies to the trains with wheels (interaction models); the moving-force
    // trains keep the rigid model, which is theirs
    let contact = base
        .as_object_mut()
        .and_then(|m| m.remove("contact"))
        .filter(|c| !c.is_null());
    // the analysis runs on the smooth track (φ'' stands for the irregularities, §6.4.6.5(3));
    // the case's random roughness goes to a study of its own, for the simulated increment
    let random_roughness = base
        .get_mut("track")
        .and_then(Value::as_object_mut)
        .and_then(|t| t.remove("random"))
        .filter(|r| !r.is_null());
    let samples = match (o.roughness_samples, &random_roughness) {
        (Some(n), None) => {
            return Err(bad(
                file,
                format!("--roughness-samples {n}: the case has no random roughness (track.random) to sample"),
            ))
        }
        (Some(n), Some(_)) if !(3..=1000).contains(&n) => {
            return Err(InputError(format!(
                "--roughness-samples: {n} is out of range [3, 1000] (percentiles need at least 3 realisations)"
            )))
        }
        (n, _) => n.unwrap_or(DEFAULT_ROUGHNESS_SAMPLES),
    };
    if random_roughness
        .as_ref()
        .is_some_and(|r| r.get("seed").is_some_and(|s| !s.is_null()))
    {
        return Err(bad(
            file,
            "track.random.seed: tbi en1991 runs the case's roughness as realisations whose seeds it sets (from the sample index); remove the seed",
        ));
    }
    Ok(Taken {
        contact,
        random_roughness,
        samples,
    })
}

/// `base` with the train `train`: a formation of `formations` by its name (an axle list), else
/// the library train (HSLM-B with its N and d when given).
fn with_train(
    b: &Value,
    train: &str,
    hslm_b: Option<(usize, f64)>,
    formations: &[Formation],
) -> Value {
    let mut c = b.clone();
    c["vehicle"] = match (formations.iter().find(|f| f.name == train), hslm_b) {
        (Some(f), _) => f.vehicle(),
        (None, Some((n, d))) if train == "HSLM-B" => {
            json!({ "train": train, "hslm_b": {"forces": n, "spacing_m": d} })
        }
        _ => json!({ "train": train }),
    };
    c
}

/// The case `c` resolved, its errors naming the file and `what` was being resolved.
fn resolve(file: &Path, c: &Value, what: &str) -> Result<tbi_solver::Params, InputError> {
    let case: tbi_solver::Case =
        serde_json::from_value(c.clone()).map_err(|e| bad(file, format!("{what}: {e}")))?;
    case.resolve()
        .map_err(|e| bad(file, format!("{what}: {e}")))
}

/// HSLM-B for the simply supported spans below 7 m (§6.4.6.1.1(5)): N and d from Fig. 6.14,
/// given, not chosen.
fn check_short_spans(
    file: &Path,
    spans_m: &[f64],
    continuous: bool,
    o: &Options,
) -> Result<(), InputError> {
    let short: Vec<usize> = if continuous {
        Vec::new()
    } else {
        (0..spans_m.len()).filter(|&k| spans_m[k] < 7.0).collect()
    };
    match (short.first(), o.hslm_b) {
        (Some(&k), None) => {
            return Err(bad(
                file,
                format!(
                    "bridge: {} is {} m long, below 7 m: EN 1991-2 §6.4.6.1.1(5) asks for HSLM-B there (N forces of 170 kN at spacing d, from Fig. 6.14 for the span and the speed). tbi has not read Fig. 6.14 in two independent sources and does not choose N and d: read them in the standard and give --hslm-b N,D",
                    if spans_m.len() > 1 { format!("span {}", k + 1) } else { "the span".into() },
                    sig4(spans_m[k])
                ),
            ))
        }
        (None, Some(_)) => {
            return Err(InputError(
                "--hslm-b: HSLM-B applies to simply supported spans below 7 m (EN 1991-2 §6.4.6.1.1(5)); this bridge has none".into(),
            ))
        }
        (_, Some((n, d))) if !((1..=1000).contains(&n) && d.is_finite() && d > 0.0 && d <= 100.0) => {
            return Err(InputError(format!(
                "--hslm-b: N = {n}, d = {d} m: give 1 ≤ N ≤ 1000 forces at 0 < d ≤ 100 m (EN 1991-2 Fig. 6.14 has N 10 … 20, d 3.5 … 6 m)"
            )))
        }
        _ => {}
    }
    Ok(())
}

/// The modes must reach the deck-acceleration cut-off max(30 Hz, 1.5 f₁, f₃), of every span of
/// a series, of the whole continuous deck.
fn check_modes(
    file: &Path,
    bridge: &tbi_solver::bridge::Bridge,
    continuous: bool,
    spans_m: &[f64],
) -> Result<(), InputError> {
    // the modes must reach the deck-acceleration cut-off max(30 Hz, 1.5 f₁, f₃), of every span
    // of a series, of the whole continuous deck
    for (k, bs) in bridge.spans.iter().enumerate() {
        let top = bs.modes.end - 1;
        let f_top = bridge.omega[top] / (2.0 * std::f64::consts::PI);
        let cutoff = bs.deck_cutoff_hz;
        if f_top < cutoff * (1.0 - 1e-12) {
            let n = bs.modes.len();
            let what = if continuous {
                "the continuous deck".to_string()
            } else if bridge.spans.len() > 1 {
                format!("span {}", k + 1)
            } else {
                "the span".to_string()
            };
            let need = if continuous || bridge.spans.len() == 1 {
                let f1 = bridge.omega[bs.modes.start] / (2.0 * std::f64::consts::PI);
                let per = if continuous { spans_m.len() } else { 1 };
                format!(
                    "give at least {} (or bridge.max_frequency_hz: {cutoff:.1})",
                    per * (cutoff / f1).sqrt().ceil() as usize
                )
            } else {
                format!("give more, or bridge.max_frequency_hz: {cutoff:.1}")
            };
            return Err(bad(
                file,
                format!(
                    "bridge.modes: {n} modes of {what} reach {f_top:.1} Hz; the deck acceleration needs the modes up to max(30 Hz, 1.5 f₁, f₃) = {cutoff:.1} Hz (EN 1991-2 §6.4.6.3.3(3)): {need}"
                ),
            ));
        }
    }
    Ok(())
}

/// The damping of the analysis: the lengths Table 6.6 is entered with, ζ at each, and where it
/// comes from.
struct Damping {
    lengths: Vec<f64>,
    zetas: Vec<f64>,
    source: String,
}

/// Table 6.6 for the bridge type (each span of a series at its own length, a continuous deck at
/// L_Φ or at its longest span), or one value the case gives.
fn damping(
    file: &Path,
    case: &Value,
    o: &Options,
    continuous: bool,
    l_phi: f64,
    span: f64,
    spans_m: &[f64],
) -> Result<Damping, InputError> {
    // damping: Table 6.6 for the bridge type (each span of a series at its own length, a
    // continuous deck at L_Φ or at its longest span), or one value the case gives
    let damping_lengths: Vec<f64> = if continuous {
        vec![match o.damping_length {
            DampingLength::LPhi => l_phi,
            DampingLength::Longest => span,
        }]
    } else {
        spans_m.to_vec()
    };
    let user_damping = case.pointer("/bridge/damping_ratio").cloned();
    let (zetas, damping_source): (Vec<f64>, String) = match (o.bridge_type, &user_damping) {
        (Some(_), Some(_)) => {
            return Err(bad(
                file,
                "bridge.damping_ratio and --bridge-type both give the damping; give one (--bridge-type takes EN 1991-2 Table 6.6)",
            ))
        }
        (None, None) => {
            return Err(InputError(
                "--bridge-type is required (EN 1991-2 Table 6.6 damping), unless the case gives bridge.damping_ratio".into(),
            ))
        }
        (Some(k), None) => (
            damping_lengths
                .iter()
                .map(|&l| table_6_6_damping(k.table(), l))
                .collect(),
            format!(
                "EN 1991-2 Table 6.6, {} bridge, L = {} m{}",
                k.name(),
                damping_lengths
                    .iter()
                    .map(|&l| sig4(l))
                    .collect::<Vec<_>>()
                    .join(" / "),
                if continuous {
                    match o.damping_length {
                        DampingLength::LPhi => " (L_Φ of the continuous deck; --damping-length longest takes the longest span)",
                        DampingLength::Longest => " (the longest span of the continuous deck, --damping-length longest)",
                    }
                } else if spans_m.len() > 1 {
                    " (each span at its own length)"
                } else {
                    ""
                }
            ),
        ),
        (None, Some(d)) => match d.as_f64() {
            Some(z) => (
                vec![z; damping_lengths.len()],
                "bridge.damping_ratio of the case".to_string(),
            ),
            None => {
                return Err(bad(
                    file,
                    "bridge.damping_ratio: give one value for tbi en1991 (Δζ is added to it for moving forces), or --bridge-type",
                ))
            }
        },
    };
    Ok(Damping {
        lengths: damping_lengths,
        zetas,
        source: damping_source,
    })
}

/// The mass variants (label, mass per length), the first frequency of each (or of the nominal
/// mass) and the frequencies the speeds are refined at.
struct MassVariants {
    masses: Vec<(String, f64)>,
    f0s: Vec<(String, f64)>,
    refine_hz: Vec<f64>,
}

/// Mass variants keep the stiffness (a bridge given by f₁ gets its EI at the nominal mass, in
/// `base`); the resonances are refined at each span's first bending frequency (a series) or the
/// first band of a continuous deck (modes up to 1.5 f₁, as many as the spans).
fn mass_variants(
    file: &Path,
    base: &mut Value,
    o: &Options,
    p0: &tbi_solver::Params,
    bridge: &tbi_solver::bridge::Bridge,
    continuous: bool,
    n_spans: usize,
) -> Result<MassVariants, InputError> {
    let with_train = |b: &Value, train: &str| with_train(b, train, o.hslm_b, &[]);
    let resolve = |c: &Value, what: &str| resolve(file, c, what);
    // mass variants keep the stiffness: a bridge given by f₁ gets its EI at the nominal mass
    let mut masses: Vec<(String, f64)> = Vec::new();
    if let Some((lo, hi)) = o.mass_kg_m {
        if let Some(b) = base.get_mut("bridge").and_then(Value::as_object_mut) {
            if matches!(b.get("mass_per_length_kg_m"), Some(Value::Array(a)) if a.windows(2).any(|w| w[0] != w[1]))
            {
                return Err(bad(
                    file,
                    "bridge.mass_per_length_kg_m: --mass-kg-m LOW,HIGH gives every span one mass; the case's spans have different masses (run the bounds as two cases)",
                ));
            }
            if b.remove("first_frequency_hz").is_some() {
                b.insert(
                    "youngs_modulus_pa".into(),
                    json!(p0.bridge.spans[0].flexural_rigidity_n_m2),
                );
                b.insert("second_moment_m4".into(), json!(1.0));
            }
        }
        masses.push(("lower-bound mass".into(), lo));
        masses.push(("upper-bound mass".into(), hi));
    }
    // the frequencies the resonances are refined at, per mass variant: each span's first
    // bending frequency (a series), the first band of a continuous deck (modes up to 1.5 f₁,
    // as many as the spans)
    let resonant = |b: &tbi_solver::bridge::Bridge| -> Vec<f64> {
        let hz = |j: usize| b.omega[j] / (2.0 * std::f64::consts::PI);
        if continuous {
            let f1 = hz(0);
            (0..b.modes().min(n_spans))
                .map(hz)
                .filter(|&f| f <= 1.5 * f1)
                .collect()
        } else {
            b.spans.iter().map(|s| hz(s.modes.start)).collect()
        }
    };
    let mut f0s: Vec<(String, f64)> = Vec::new();
    let mut refine_hz: Vec<f64> = Vec::new();
    if masses.is_empty() {
        f0s.push(("nominal mass".into(), bridge.first_frequency_hz()));
        refine_hz.extend(resonant(bridge));
    } else {
        for (label, m) in &masses {
            let mut c = base.clone();
            c["bridge"]["mass_per_length_kg_m"] = json!(m);
            let p = resolve(&with_train(&c, "HSLM-A1"), &format!("with the {label}"))?;
            let b = tbi_solver::bridge::Bridge::new(&p.bridge);
            f0s.push((label.clone(), b.first_frequency_hz()));
            refine_hz.extend(resonant(&b));
        }
    }
    Ok(MassVariants {
        masses,
        f0s,
        refine_hz,
    })
}

/// The trains of the analysis: HSLM-A1 … A10, HSLM-B when given, each `--train` of the library
/// once, then the formations of every `--train-file` (their names must differ from the
/// library's and from each other's).
fn train_names(o: &Options) -> Result<(Vec<String>, Vec<Formation>), InputError> {
    // trains
    let mut names: Vec<String> = tbi_solver::trains::HSLM_A
        .iter()
        .map(|t| t.0.to_string())
        .collect();
    if o.hslm_b.is_some() {
        names.push("HSLM-B".to_string());
    }
    for t in &o.trains {
        if t.eq_ignore_ascii_case("HSLM-B") {
            return Err(InputError(
                "--train HSLM-B: give HSLM-B's N and d with --hslm-b N,D (it is run for the simply supported spans below 7 m)".into(),
            ));
        }
        let canonical = tbi_solver::trains::names()
            .into_iter()
            .find(|n| n.eq_ignore_ascii_case(t))
            .ok_or_else(|| {
                InputError(format!(
                    "--train: `{t}` is not in the library; it has {}",
                    tbi_solver::trains::names().join(", ")
                ))
            })?
            .to_string();
        if !names.contains(&canonical) {
            names.push(canonical);
        }
    }
    let mut formations: Vec<Formation> = Vec::new();
    for path in &o.train_files {
        for f in crate::study::catalogue::read_trains(path)? {
            let clash = tbi_solver::trains::names()
                .into_iter()
                .any(|n| n.eq_ignore_ascii_case(&f.name))
                || f.name.eq_ignore_ascii_case("HSLM-B");
            if clash || names.iter().any(|n| n.eq_ignore_ascii_case(&f.name)) {
                return Err(InputError::at(
                    path,
                    format!(
                        "--train-file: formation `{}` has the name of {}; rename it (the sheet tells the trains apart by name)",
                        f.name,
                        if clash { "a train of the library" } else { "another train of the analysis" }
                    ),
                ));
            }
            // the sheet tells a formation's records apart by its axles
            if let Some(same) = formations.iter().find(|g| g.axles == f.axles) {
                return Err(InputError::at(
                    path,
                    format!(
                        "--train-file: formation `{}` has the axles and loads of `{}`; give each train once",
                        f.name, same.name
                    ),
                ));
            }
            names.push(f.name.clone());
            formations.push(f);
        }
    }
    Ok((names, formations))
}

/// Each train's setup: its model, its damping (with Δζ for moving forces), its load spacing and
/// whether HSLM covers it (Annex E).
fn train_setups(
    file: &Path,
    base: &Value,
    (names, formations): (&[String], &[Formation]),
    contact: Option<&Value>,
    o: &Options,
    (damping_lengths, zetas): (&[f64], &[f64]),
    (refine_hz, v_max): (&[f64], f64),
) -> Result<Vec<TrainSetup>, InputError> {
    let with_train = |b: &Value, train: &str| with_train(b, train, o.hslm_b, formations);
    let resolve = |c: &Value, what: &str| resolve(file, c, what);
    let mut trains = Vec::new();
    for name in names {
        let formation = formations.iter().find(|f| &f.name == name);
        let what = match formation {
            Some(_) => format!("--train-file formation {name}"),
            None => format!("--train {name}"),
        };
        let p = resolve(&with_train(base, name), &what)?;
        let mf = is_moving_forces(&p.vehicle);
        if let (Some(c), false) = (&contact, mf) {
            let mut with = with_train(base, name);
            with["contact"] = (*c).clone();
            resolve(&with, &format!("--train {name} with the case's contact"))?;
        }
        // the HSLM trains of the library are the model itself (a formation's name says nothing)
        let (covered, exceeded) = if formation.is_none() && name.starts_with("HSLM-") {
            (None, Vec::new())
        } else {
            let checks = tbi_solver::en1991::annex_e_checks(&p.vehicle);
            let exceeded: Vec<String> = checks
                .iter()
                .filter(|c| c.covered == Some(false))
                .map(|c| c.name.to_string())
                .collect();
            let all_known = checks
                .iter()
                .all(|c| c.covered.is_some() || c.limit == "not an integer");
            let covered = if !exceeded.is_empty() {
                Some(false)
            } else {
                all_known.then_some(true)
            };
            (covered, exceeded)
        };
        let dz: Vec<f64> = damping_lengths
            .iter()
            .map(|&l| if mf { additional_damping(l) } else { 0.0 })
            .collect();
        let load_spacing_m = match (name.as_str(), o.hslm_b) {
            ("HSLM-B", Some((_, d))) => Some(d),
            _ => load_spacing(name, &p.vehicle),
        };
        // without one regular spacing, the resonances are the signature's peaks over the
        // wavelengths v/f of the analysis, frequency by frequency (its damping that of the
        // first span)
        let signature_peaks_m: Vec<Vec<f64>> = match load_spacing_m {
            Some(_) => Vec::new(),
            None => {
                let (x, loads) = p.vehicle.static_axles();
                let axles: Vec<(f64, f64)> = x.into_iter().zip(loads).collect();
                refine_hz
                    .iter()
                    .map(|&f| {
                        tbi_solver::signature::signature_peaks_m(
                            &axles,
                            zetas[0] + dz[0],
                            (V_MIN_M_S / f, v_max / f),
                            SIGNATURE_PEAKS,
                            SIGNATURE_SHARE,
                        )
                    })
                    .collect()
            }
        };
        let mut signature_wavelengths_m: Vec<f64> =
            signature_peaks_m.iter().flatten().copied().collect();
        signature_wavelengths_m.sort_by(f64::total_cmp);
        signature_wavelengths_m.dedup();
        trains.push(TrainSetup {
            name: name.clone(),
            moving_forces: mf,
            damping_ratio: zetas[0],
            additional_damping_ratio: dz[0],
            damping_ratio_per_span: zetas.iter().zip(&dz).map(|(z, d)| z + d).collect(),
            load_spacing_m,
            signature_wavelengths_m,
            signature_peaks_m,
            covered_by_hslm: covered,
            hslm_limits_exceeded: exceeded,
            units: formation.map(|f| f.vehicle()["units"].clone()),
        });
    }
    Ok(trains)
}

/// The speeds: the equal series from 40 m/s to `v_max` and the refinements at every train's
/// resonances — v = f₀ D / k (k = 1 … 6) with a regular load spacing D, else v = f₀ λ at its
/// signature's peaks — with a half step either side.
fn speed_series(o: &Options, v_max: f64, trains: &[TrainSetup], refine_hz: &[f64]) -> Vec<f64> {
    // speeds: the equal series and the refinements at every train's resonances
    let step = o.step_km_h / 3.6;
    let cells = ((v_max - V_MIN_M_S) / step - 1e-9).ceil() as usize;
    let mut speeds: Vec<f64> = (0..=cells)
        .map(|i| round4(V_MIN_M_S + (v_max - V_MIN_M_S) * i as f64 / cells as f64))
        .collect();
    let h = 0.5 * (v_max - V_MIN_M_S) / cells as f64;
    for t in trains {
        for (i, f0) in refine_hz.iter().enumerate() {
            // f D/k with a regular spacing D, else f λ at the signature's peaks for f
            let resonances: Vec<f64> = match t.load_spacing_m {
                Some(d) => (1..=6).map(|k| f0 * d / k as f64).collect(),
                None => t
                    .signature_peaks_m
                    .get(i)
                    .map_or_else(Vec::new, |p| p.iter().map(|l| f0 * l).collect()),
            };
            for vr in resonances {
                for x in [vr - h, vr, vr + h] {
                    if (V_MIN_M_S..=v_max).contains(&x) {
                        speeds.push(round4(x));
                    }
                }
            }
        }
    }
    speeds.sort_by(f64::total_cmp);
    speeds.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    speeds
}

/// The grid of the analysis: the trains (each with its vehicle, HSLM-B's N and d, the case's
/// contact law for the interaction trains, the force outputs where the exact solver runs, and
/// its damping with Δζ), the speeds, and the mass variants.
fn analysis_grid(
    file: &Path,
    base: &Value,
    o: &Options,
    (names, trains, formations): (&[String], &[TrainSetup], &[Formation]),
    contact: Option<&Value>,
    speeds: &[f64],
    masses: &[(String, f64)],
) -> Vec<AxisSpec> {
    let hslm_b_spec = |n: usize, d: f64| json!({"forces": n, "spacing_m": d});
    let with_train = |b: &Value, train: &str| with_train(b, train, o.hslm_b, formations);
    let resolve = |c: &Value, what: &str| resolve(file, c, what);
    let mut grid = vec![AxisSpec {
        name: Some("train".into()),
        labels: Some(names.to_vec()),
        zip: Some(
            [AxisSpec {
                path: Some("vehicle.train".into()),
                values: Some(
                    trains
                        .iter()
                        .map(|t| match t.units {
                            Some(_) => Value::Null,
                            None => json!(t.name),
                        })
                        .collect(),
                ),
                ..Default::default()
            }]
            .into_iter()
            // the trains given as axle lists: a train of one unit of moving axle loads
            .chain(
                (!formations.is_empty())
                    .then(|| {
                        [
                            (
                                "vehicle.model",
                                (|t| t.units.as_ref().map(|_| json!("train")))
                                    as fn(&TrainSetup) -> Option<Value>,
                            ),
                            ("vehicle.units", |t| t.units.clone()),
                        ]
                        .map(|(path, value)| AxisSpec {
                            path: Some(path.into()),
                            values: Some(
                                trains
                                    .iter()
                                    .map(|t| value(t).unwrap_or(Value::Null))
                                    .collect(),
                            ),
                            ..Default::default()
                        })
                    })
                    .into_iter()
                    .flatten(),
            )
            .chain(o.hslm_b.map(|(n, d)| {
                AxisSpec {
                    path: Some("vehicle.hslm_b".into()),
                    values: Some(
                        names
                            .iter()
                            .map(|t| {
                                if t == "HSLM-B" {
                                    hslm_b_spec(n, d)
                                } else {
                                    Value::Null
                                }
                            })
                            .collect(),
                    ),
                    ..Default::default()
                }
            }))
            .chain(contact.as_ref().map(|c| {
                AxisSpec {
                    path: Some("contact".into()),
                    values: Some(
                        trains
                            .iter()
                            .map(|t| {
                                if t.moving_forces {
                                    Value::Null
                                } else {
                                    (*c).clone()
                                }
                            })
                            .collect(),
                    ),
                    ..Default::default()
                }
            }))
            .chain([
                AxisSpec {
                    // moments, shears and reactions wherever the exact modal solver runs
                    path: Some("solver.force_outputs".into()),
                    values: Some(
                        names
                            .iter()
                            .map(|n| {
                                let mut c = with_train(base, n);
                                c["solver"]["force_outputs"] = json!(true);
                                json!(resolve(&c, n).is_ok())
                            })
                            .collect(),
                    ),
                    ..Default::default()
                },
                AxisSpec {
                    path: Some("bridge.damping_ratio".into()),
                    values: Some(
                        trains
                            .iter()
                            .map(|t| {
                                let z = &t.damping_ratio_per_span;
                                if z.iter().all(|x| *x == z[0]) {
                                    json!(z[0])
                                } else {
                                    json!(z)
                                }
                            })
                            .collect(),
                    ),
                    ..Default::default()
                },
            ])
            .collect(),
        ),
        ..Default::default()
    }];
    grid.push(AxisSpec {
        path: Some("speed_m_s".into()),
        values: Some(speeds.iter().map(|v| json!(v)).collect()),
        ..Default::default()
    });
    if !masses.is_empty() {
        grid.push(AxisSpec {
            path: Some("bridge.mass_per_length_kg_m".into()),
            values: Some(masses.iter().map(|m| json!(m.1)).collect()),
            labels: Some(masses.iter().map(|m| m.0.clone()).collect()),
            ..Default::default()
        });
    }
    grid
}

/// The rough-track study: `spec` for its interaction trains only, with the case's random
/// roughness back in the base and `samples` realisations at every point (the same
/// realisation, sample s, at every speed and mass: its envelope is that track's); or why there
/// is none.
fn rough_spec(
    spec: &StudySpec,
    trains: &[TrainSetup],
    random: Option<Value>,
    samples: usize,
    file: &Path,
) -> Result<StudySpec, String> {
    let Some(random) = random else {
        return Err(format!(
            "the case ({}) has no random roughness (track.random): give one for the simulated rough-track increment",
            file.display()
        ));
    };
    let keep: Vec<usize> = (0..trains.len())
        .filter(|&i| !trains[i].moving_forces)
        .collect();
    if keep.is_empty() {
        return Err(
            "every train of the analysis is a moving-force model, which the roughness does not reach: add an interaction train (--train)"
                .into(),
        );
    }
    let mut rough = spec.clone();
    let pick = |v: &Vec<Value>| keep.iter().map(|&i| v[i].clone()).collect::<Vec<Value>>();
    let train_axis = &mut rough.grid[0];
    if let Some(l) = &mut train_axis.labels {
        *l = keep.iter().map(|&i| l[i].clone()).collect();
    }
    for a in train_axis.zip.iter_mut().flatten() {
        if let Some(v) = &mut a.values {
            *v = pick(v);
        }
    }
    rough.base["track"]["random"] = random;
    for a in &mut rough.assumptions {
        if a.starts_with("track: the case's random roughness is taken out") {
            *a = format!(
                "track: the case's random roughness, {samples} realisations (one per sample, the same at every speed and mass), the interaction trains only"
            );
        }
    }
    rough.name = "en1991_rough_track".into();
    rough.description = format!(
        "{}; the interaction trains on {samples} realisations of the case's random roughness (the simulated rough-track increment)",
        spec.description
    );
    rough.samples = crate::study::Samples::Fixed(samples as u64);
    Ok(rough)
}
