//! `tbi en1991`: the dynamic analysis of EN 1991-2:2003 §6.4.6 for the bridge of a case, as a
//! study that tbi writes and runs like any other (resumable, shardable with
//! `tbi slurm DIR/en1991_study.json --out DIR`), then a verification sheet (`DIR/en1991.json`)
//! and its report section.
//!
//! What it does, clause by clause (docs/en1991.md):
//! * trains: HSLM-A1 … A10 (§6.4.6.1.1(3), Annex E; Table 6.4 asks all ten for continuous
//!   or complex structures, and they cover the single critical train of a simple span), plus
//!   every `--train` of the library;
//! * speeds (§6.4.6.2(1), (3)): from 40 m/s to the maximum design speed 1.2 V in equal steps of
//!   at most 5 km/h, with extra speeds at each train's resonances v = f₀ D / k (k = 1 … 6, D
//!   the train's regular load spacing, f₀ of each mass variant) and half a step either side;
//! * damping (§6.4.6.3.1): the lower limit of Table 6.6 for `--bridge-type` and the span, plus
//!   for moving-force models only the additional Δζ of Eq. (6.13) (L < 30 m; recalled, not
//!   read, see docs) — never for an interaction model, whose cars model the interaction;
//! * mass (§6.4.6.3.2): with `--mass-kg-m LOW,HIGH` both bounds with the stiffness unchanged;
//! * deck acceleration (§6.4.6.5(1), EN 1990 A2.4.4.2.1(4)P): the modes up to
//!   max(30 Hz, 1.5 f₁, f₃), limit 3.5 m/s² (ballasted) or 5 m/s² (direct fastening);
//! * φ'dyn = max y_dyn / y_stat − 1 per train and speed (§6.4.6.5(3), Eq. 6.14), with y_stat
//!   the maximum static mid-span deflection of the same train.

use std::io::Write;
use std::path::Path;

use serde::Serialize;
use serde_json::{json, Map, Value};
use tbi_solver::en1991::{additional_damping, table_6_6_damping, BridgeType};
use tbi_solver::params::{UnitModel, VehicleParams};

use crate::files::records::{read_all, Status};
use crate::files::results::ResultsDir;
use crate::io::input::InputError;
use crate::report::doc::{Document, Table};
use crate::report::{plot_svg, sig4, Series};
use crate::study::{AxisSpec, Study, StudySpec};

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
    fn name(self) -> &'static str {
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
    fn table(self) -> BridgeType {
        match self {
            Kind::SteelComposite => BridgeType::SteelComposite,
            Kind::PrestressedConcrete => BridgeType::PrestressedConcrete,
            Kind::ReinforcedConcrete => BridgeType::ReinforcedConcrete,
        }
    }
    fn name(self) -> &'static str {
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
    pub step_km_h: f64,
    /// Write the study (DIR/en1991_study.json) and stop: for `tbi slurm`.
    pub study_only: bool,
}

/// The lowest speed of the series \[m/s\] (§6.4.6.2(3): dynamic analyses from 40 m/s).
pub const V_MIN_M_S: f64 = 40.0;

/// One train of the analysis.
#[derive(Debug, Clone, Serialize)]
pub struct TrainSetup {
    pub name: String,
    /// Whether its model is moving forces (Δζ applies).
    pub moving_forces: bool,
    /// ζ of Table 6.6 (or of the case) \[-\].
    pub damping_ratio: f64,
    /// Δζ of Eq. (6.13) added \[-\] (0 for interaction models).
    pub additional_damping_ratio: f64,
    /// The regular load spacing D \[m\] its resonances are refined at (None: not regular).
    pub load_spacing_m: Option<f64>,
    /// For a train other than HSLM-A: whether the HSLM covers it by the limits of EN 1991-2
    /// Annex E.1 (`Some(false)`: a limit exceeded; None: not determinable from its model,
    /// or an HSLM train itself), with the limits exceeded.
    pub covered_by_hslm: Option<bool>,
    pub hslm_limits_exceeded: Vec<String>,
}

/// The study of the analysis and what went into it.
pub struct Setup {
    pub spec: StudySpec,
    pub trains: Vec<TrainSetup>,
    pub speeds_m_s: Vec<f64>,
    pub first_frequency_hz: Vec<(String, f64)>,
    pub span_m: f64,
    pub damping_source: String,
}

fn bad(file: &Path, msg: impl std::fmt::Display) -> InputError {
    InputError::at(file, msg)
}

/// The regular load spacing of a train for its resonances: HSLM-A's coach length D, the car
/// period of identical cars, the pivot spacing of an articulated set, else none.
fn load_spacing(name: &str, v: &VehicleParams) -> Option<f64> {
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

fn is_moving_forces(v: &VehicleParams) -> bool {
    match v {
        VehicleParams::MovingForce(_) => true,
        VehicleParams::Train(t) => t
            .units
            .iter()
            .all(|u| matches!(u.model, UnitModel::Axles(_))),
        _ => false,
    }
}

fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

/// Build the study of the analysis of `case` (the JSON of a case file).
pub fn setup(file: &Path, case: &Value, o: &Options) -> Result<Setup, InputError> {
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
    // the bridge as resolved with a stand-in train
    let mut base = case.clone();
    let with_train = |b: &Value, train: &str| -> Value {
        let mut c = b.clone();
        c["vehicle"] = json!({ "train": train });
        c
    };
    let resolve = |c: &Value, what: &str| -> Result<tbi_solver::Params, InputError> {
        let case: tbi_solver::Case =
            serde_json::from_value(c.clone()).map_err(|e| bad(file, format!("{what}: {e}")))?;
        case.resolve()
            .map_err(|e| bad(file, format!("{what}: {e}")))
    };
    let p0 = resolve(&with_train(&base, "HSLM-A1"), "with HSLM-A1")?;
    let Some(&span0) = p0.bridge.single_span() else {
        return Err(bad(
            file,
            format!(
                "bridge.spans_m: tbi en1991 checks one simply supported span today; the case has {} spans (run a study over the HSLM trains instead)",
                p0.bridge.spans.len()
            ),
        ));
    };
    let span = span0.length_m;
    let bridge = tbi_solver::bridge::Bridge::new(&p0.bridge);
    // the modes must reach the deck-acceleration cut-off max(30 Hz, 1.5 f₁, f₃)
    let n = bridge.modes();
    let f_top = bridge.omega[n - 1] / (2.0 * std::f64::consts::PI);
    let cutoff = bridge.deck_cutoff_hz;
    if f_top < cutoff * (1.0 - 1e-12) {
        let f1 = bridge.first_frequency_hz();
        let need = (cutoff / f1).sqrt().ceil() as usize;
        return Err(bad(
            file,
            format!(
                "bridge.modes: {n} modes reach {f_top:.1} Hz; the deck acceleration needs the modes up to max(30 Hz, 1.5 f₁, f₃) = {cutoff:.1} Hz (EN 1991-2 §6.4.6.3.3(3)): give at least {need}"
            ),
        ));
    }
    // damping: Table 6.6 for the bridge type, or one value the case gives
    let user_damping = case.pointer("/bridge/damping_ratio").cloned();
    let (zeta, damping_source) = match (o.bridge_type, &user_damping) {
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
            table_6_6_damping(k.table(), span),
            format!(
                "EN 1991-2 Table 6.6, {} bridge, L = {} m",
                k.name(),
                sig4(span)
            ),
        ),
        (None, Some(d)) => match d.as_f64() {
            Some(z) => (z, "bridge.damping_ratio of the case".to_string()),
            None => {
                return Err(bad(
                    file,
                    "bridge.damping_ratio: give one value for tbi en1991 (Δζ is added to it for moving forces), or --bridge-type",
                ))
            }
        },
    };
    // mass variants keep the stiffness: a bridge given by f₁ gets its EI at the nominal mass
    let mut masses: Vec<(String, f64)> = Vec::new();
    if let Some((lo, hi)) = o.mass_kg_m {
        if let Some(b) = base.get_mut("bridge").and_then(Value::as_object_mut) {
            if b.remove("first_frequency_hz").is_some() {
                b.insert(
                    "youngs_modulus_pa".into(),
                    json!(span0.flexural_rigidity_n_m2),
                );
                b.insert("second_moment_m4".into(), json!(1.0));
            }
        }
        masses.push(("lower-bound mass".into(), lo));
        masses.push(("upper-bound mass".into(), hi));
    }
    let ei = span0.flexural_rigidity_n_m2;
    let f_of = |m: f64| std::f64::consts::PI / (2.0 * span * span) * (ei / m).sqrt();
    let f0s: Vec<(String, f64)> = if masses.is_empty() {
        vec![("nominal mass".into(), bridge.first_frequency_hz())]
    } else {
        masses.iter().map(|(l, m)| (l.clone(), f_of(*m))).collect()
    };
    // trains
    let mut names: Vec<String> = tbi_solver::trains::HSLM_A
        .iter()
        .map(|t| t.0.to_string())
        .collect();
    for t in &o.trains {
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
    let mut trains = Vec::new();
    for name in &names {
        let p = resolve(&with_train(&base, name), &format!("--train {name}"))?;
        let mf = is_moving_forces(&p.vehicle);
        let (covered, exceeded) = if name.starts_with("HSLM-A") {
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
        trains.push(TrainSetup {
            name: name.clone(),
            moving_forces: mf,
            damping_ratio: zeta,
            additional_damping_ratio: if mf { additional_damping(span) } else { 0.0 },
            load_spacing_m: load_spacing(name, &p.vehicle),
            covered_by_hslm: covered,
            hslm_limits_exceeded: exceeded,
        });
    }
    // speeds: the equal series and the refinements at every train's resonances
    let step = o.step_km_h / 3.6;
    let cells = ((v_max - V_MIN_M_S) / step - 1e-9).ceil() as usize;
    let mut speeds: Vec<f64> = (0..=cells)
        .map(|i| round4(V_MIN_M_S + (v_max - V_MIN_M_S) * i as f64 / cells as f64))
        .collect();
    let h = 0.5 * (v_max - V_MIN_M_S) / cells as f64;
    for t in &trains {
        let Some(d) = t.load_spacing_m else { continue };
        for (_, f0) in &f0s {
            for k in 1..=6 {
                let vr = f0 * d / k as f64;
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
    // the study
    base.as_object_mut()
        .expect("an object")
        .entry("bridge")
        .or_insert_with(|| json!({}));
    let mut grid = vec![AxisSpec {
        name: Some("train".into()),
        labels: Some(names.clone()),
        zip: Some(vec![
            AxisSpec {
                path: Some("vehicle.train".into()),
                values: Some(names.iter().map(|n| json!(n)).collect()),
                ..Default::default()
            },
            AxisSpec {
                path: Some("bridge.damping_ratio".into()),
                values: Some(
                    trains
                        .iter()
                        .map(|t| json!(t.damping_ratio + t.additional_damping_ratio))
                        .collect(),
                ),
                ..Default::default()
            },
        ]),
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
        ],
        seed: 1,
        samples: crate::study::Samples::Fixed(1),
        random_parameters: Vec::new(),
        design: Default::default(),
        base,
        grid,
        keep_history: Vec::new(),
    };
    Ok(Setup {
        spec,
        trains,
        speeds_m_s: speeds,
        first_frequency_hz: f0s,
        span_m: span,
        damping_source,
    })
}

/// One check of the verification sheet.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    pub check: String,
    pub clause: String,
    pub value: f64,
    pub unit: String,
    /// The limit (None: a value the design uses, not judged here).
    pub limit: Option<f64>,
    pub pass: Option<bool>,
    pub train: String,
    pub speed_m_s: f64,
    pub speed_km_h: f64,
    pub mass: Option<String>,
    /// Reported time of the maximum in the governing job \[s\] (t = 0: first axle on the bridge).
    pub time_s: f64,
    pub position_m: Option<f64>,
}

/// One train's governing values.
#[derive(Debug, Clone, Serialize)]
pub struct TrainRow {
    pub train: String,
    pub damping_ratio: f64,
    pub max_deck_accel_m_s2: f64,
    pub speed_of_max_deck_accel_m_s: f64,
    pub phi_dyn: f64,
    pub speed_of_phi_dyn_m_s: f64,
    pub jobs_failed: usize,
}

/// The verification sheet, `DIR/en1991.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Sheet {
    pub standard: &'static str,
    pub line_speed_km_h: f64,
    pub max_design_speed_m_s: f64,
    pub span_m: f64,
    pub first_frequency_hz: Vec<(String, f64)>,
    pub damping: String,
    pub deck: String,
    pub deck_accel_limit_m_s2: f64,
    pub speeds: usize,
    pub jobs: usize,
    pub jobs_failed: usize,
    pub trains: Vec<TrainSetup>,
    pub checks: Vec<Check>,
    pub per_train: Vec<TrainRow>,
    pub pass: bool,
    /// Wall time of this invocation \[s\] (a resumed run counts only what it ran).
    pub wall_time_s: f64,
    /// Sum of the wall times of every job, from the timings file \[s\] (one thread's worth).
    pub job_time_s: f64,
}

/// Run the analysis into `out`; the process exit code (1 if a check fails or jobs failed).
pub fn run(
    file: &Path,
    case: &Value,
    out: &Path,
    o: &Options,
    threads: Option<usize>,
    quiet: bool,
) -> anyhow::Result<u8> {
    let t0 = std::time::Instant::now();
    let setup = setup(file, case, o)?;
    let study_file = out.join("en1991_study.json");
    let study = Study::from_spec(&study_file, setup.spec.clone())?;
    // refuse a folder of another study before writing anything into it
    ResultsDir::new(out).prepare(&study)?;
    crate::io::output::write_json_atomic(&study_file, &setup.spec)?;
    if o.study_only {
        eprintln!(
            "wrote {} ({} jobs); run it with `tbi run` or `tbi slurm`, then this command again for the sheet",
            study_file.display(),
            study.jobs.len()
        );
        return Ok(0);
    }
    let code = crate::run::runner::run_loaded(
        &study,
        out,
        threads,
        quiet,
        crate::run::runner::DEFAULT_BATCH,
    )?;
    if code == 130 {
        return Ok(code);
    }
    let dir = ResultsDir::new(out);
    let records = read_all(&dir.jobs())?;
    let sheet = verify(
        &study,
        &setup,
        &dir,
        &records,
        o,
        t0.elapsed().as_secs_f64(),
    )?;
    crate::io::output::write_json_atomic(&out.join("en1991.json"), &sheet)?;
    write_report(&study, &setup, &sheet, &dir, &records)?;
    let mut so = std::io::stdout().lock();
    for c in &sheet.checks {
        writeln!(
            so,
            "{:<44} {:>10} {:<6} {:>8} {:<5} {} at {:.2} m/s ({:.1} km/h){}",
            c.check,
            sig4(c.value),
            c.unit,
            c.limit.map_or("–".into(), sig4),
            match c.pass {
                Some(true) => "ok",
                Some(false) => "FAIL",
                None => "",
            },
            c.train,
            c.speed_m_s,
            c.speed_km_h,
            c.mass.as_ref().map_or(String::new(), |m| format!(", {m}"))
        )?;
    }
    writeln!(
        so,
        "wrote {}/en1991.json and report.html ({} jobs, {:.1} s)",
        out.display(),
        sheet.jobs,
        sheet.wall_time_s
    )?;
    Ok(if sheet.pass && code == 0 { 0 } else { 1 })
}

/// Σ elapsed_s of a timings file (0 when it is missing).
fn read_timings(path: &Path) -> f64 {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str::<crate::files::records::Timing>(l).ok())
        .map(|t| t.elapsed_s)
        .sum()
}

fn verify(
    study: &Study,
    setup: &Setup,
    dir: &ResultsDir,
    records: &[crate::files::records::JobRecord],
    o: &Options,
    wall_time_s: f64,
) -> anyhow::Result<Sheet> {
    let limit = o.deck.limit_m_s2();
    let train_of = |p: &Map<String, Value>| {
        p.get("vehicle.train")
            .and_then(Value::as_str)
            .unwrap_or("?")
            .to_string()
    };
    let speed_of = |p: &Map<String, Value>| {
        p.get("speed_m_s")
            .and_then(Value::as_f64)
            .unwrap_or(f64::NAN)
    };
    let mass_of = |p: &Map<String, Value>| {
        let m = p.get("bridge.mass_per_length_kg_m")?.as_f64()?;
        let (lo, _) = o.mass_kg_m?;
        Some(
            if m == lo {
                "lower-bound mass"
            } else {
                "upper-bound mass"
            }
            .to_string(),
        )
    };
    let failed = records
        .iter()
        .filter(|r| r.status == Status::Failed)
        .count();
    let ok: Vec<_> = records
        .iter()
        .filter_map(|r| r.summary.as_ref().map(|s| (r, s)))
        .collect();
    let mut checks = Vec::new();
    if let Some((r, s)) = ok.iter().max_by(|a, b| {
        a.1.max_deck_accel_en1990_m_s2
            .total_cmp(&b.1.max_deck_accel_en1990_m_s2)
    }) {
        let v = speed_of(&r.params);
        checks.push(Check {
            check: "max deck acceleration".into(),
            clause: "EN 1991-2 §6.4.6.5(1); EN 1990 A2.4.4.2.1(4)P".into(),
            value: s.max_deck_accel_en1990_m_s2,
            unit: "m/s²".into(),
            limit: Some(limit),
            pass: Some(s.max_deck_accel_en1990_m_s2 <= limit),
            train: train_of(&r.params),
            speed_m_s: v,
            speed_km_h: v * 3.6,
            mass: mass_of(&r.params),
            time_s: s.time_of_max_deck_accel_en1990_s,
            position_m: Some(s.position_of_max_deck_accel_en1990_m),
        });
    }
    if let Some((r, s)) = ok.iter().max_by(|a, b| a.1.daf.total_cmp(&b.1.daf)) {
        let v = speed_of(&r.params);
        checks.push(Check {
            check: "φ'dyn = max y_dyn/y_stat − 1 (mid-span)".into(),
            clause: "EN 1991-2 §6.4.6.5(3), Eq. (6.14)".into(),
            value: s.daf - 1.0,
            unit: "-".into(),
            limit: None,
            pass: None,
            train: train_of(&r.params),
            speed_m_s: v,
            speed_km_h: v * 3.6,
            mass: mass_of(&r.params),
            time_s: s.time_of_max_deflection_s,
            position_m: Some(0.5 * setup.span_m),
        });
    }
    let per_train = setup
        .trains
        .iter()
        .map(|t| {
            let mine: Vec<_> = ok
                .iter()
                .filter(|(r, _)| train_of(&r.params) == t.name)
                .collect();
            let acc = mine.iter().max_by(|a, b| {
                a.1.max_deck_accel_en1990_m_s2
                    .total_cmp(&b.1.max_deck_accel_en1990_m_s2)
            });
            let daf = mine.iter().max_by(|a, b| a.1.daf.total_cmp(&b.1.daf));
            TrainRow {
                train: t.name.clone(),
                damping_ratio: t.damping_ratio + t.additional_damping_ratio,
                max_deck_accel_m_s2: acc.map_or(f64::NAN, |x| x.1.max_deck_accel_en1990_m_s2),
                speed_of_max_deck_accel_m_s: acc.map_or(f64::NAN, |x| speed_of(&x.0.params)),
                phi_dyn: daf.map_or(f64::NAN, |x| x.1.daf - 1.0),
                speed_of_phi_dyn_m_s: daf.map_or(f64::NAN, |x| speed_of(&x.0.params)),
                jobs_failed: records
                    .iter()
                    .filter(|r| r.status == Status::Failed && train_of(&r.params) == t.name)
                    .count(),
            }
        })
        .collect();
    let pass = failed == 0
        && records.len() == study.jobs.len()
        && checks.iter().all(|c| c.pass != Some(false));
    Ok(Sheet {
        standard: "EN 1991-2:2003 §6.4.6 (with EN 1990:2002 A2.4.4.2.1)",
        line_speed_km_h: o.line_speed_km_h,
        max_design_speed_m_s: 1.2 * o.line_speed_km_h / 3.6,
        span_m: setup.span_m,
        first_frequency_hz: setup.first_frequency_hz.clone(),
        damping: setup.damping_source.clone(),
        deck: o.deck.name().into(),
        deck_accel_limit_m_s2: limit,
        speeds: setup.speeds_m_s.len(),
        jobs: study.jobs.len(),
        jobs_failed: failed,
        trains: setup.trains.clone(),
        checks,
        per_train,
        pass,
        wall_time_s,
        job_time_s: read_timings(&dir.timings()),
    })
}

/// The report: the verification sheet and per-train table, the deck acceleration and φ'dyn
/// against speed (one curve per train and mass variant), then the study's own report.
fn write_report(
    study: &Study,
    setup: &Setup,
    sheet: &Sheet,
    dir: &ResultsDir,
    records: &[crate::files::records::JobRecord],
) -> anyhow::Result<()> {
    let summary = crate::analysis::stats::write_summaries(study, dir, &[&dir.jobs()])?;
    let generic = crate::report::build_report(study, &summary, dir, &[&dir.jobs()])?;
    let mut doc = Document::new("EN 1991-2 dynamic analysis");
    doc.text(format!(
        "{} · line speed {} km/h, maximum design speed {:.2} m/s · span {} m · f₀ {} · damping: {} · deck {} (limit {} m/s²) · {} speeds × {} trains, {} jobs ({} failed) · wall time {:.1} s (jobs {:.1} s on one thread)",
        sheet.standard,
        sig4(sheet.line_speed_km_h),
        sheet.max_design_speed_m_s,
        sig4(sheet.span_m),
        setup
            .first_frequency_hz
            .iter()
            .map(|(l, f)| format!("{} Hz ({l})", sig4(*f)))
            .collect::<Vec<_>>()
            .join(", "),
        sheet.damping,
        sheet.deck,
        sig4(sheet.deck_accel_limit_m_s2),
        sheet.speeds,
        sheet.trains.len(),
        sheet.jobs,
        sheet.jobs_failed,
        sheet.wall_time_s,
        sheet.job_time_s
    ));
    doc.heading(format!(
        "Verification sheet: {}",
        if sheet.pass {
            "all checks pass"
        } else {
            "NOT VERIFIED"
        }
    ));
    doc.table(Table {
        title: "Checks".into(),
        note: "Governing train, speed and time (t = 0 when the first axle reaches the bridge)."
            .into(),
        head: [
            "check",
            "clause",
            "value",
            "limit",
            "result",
            "train",
            "speed [m/s]",
            "speed [km/h]",
            "mass",
            "time [s]",
            "at x [m]",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows: sheet
            .checks
            .iter()
            .map(|c| {
                vec![
                    c.check.clone(),
                    c.clause.clone(),
                    format!("{} {}", sig4(c.value), c.unit),
                    c.limit
                        .map_or("–".into(), |l| format!("{} {}", sig4(l), c.unit)),
                    match c.pass {
                        Some(true) => "pass".into(),
                        Some(false) => "FAIL".into(),
                        None => "(design value)".into(),
                    },
                    c.train.clone(),
                    format!("{:.2}", c.speed_m_s),
                    format!("{:.1}", c.speed_km_h),
                    c.mass.clone().unwrap_or_else(|| "nominal".into()),
                    format!("{:.3}", c.time_s),
                    c.position_m.map_or("–".into(), |x| format!("{x:.2}")),
                ]
            })
            .collect(),
        left_cols: 2,
    });
    doc.table(Table {
        title: "Per train".into(),
        note: "ζ includes Δζ for moving-force models. A real train that HSLM does not cover (EN 1991-2 §6.4.6.1.1(6)) needs its own analysis: it is one of the rows here.".into(),
        head: [
            "train",
            "model",
            "ζ",
            "max deck accel [m/s²]",
            "at v [m/s]",
            "φ'dyn",
            "at v [m/s]",
            "failed jobs",
            "covered by HSLM (Annex E.1)",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows: sheet
            .per_train
            .iter()
            .zip(&sheet.trains)
            .map(|(r, t)| {
                vec![
                    r.train.clone(),
                    if t.moving_forces {
                        "moving forces"
                    } else {
                        "interaction"
                    }
                    .into(),
                    format!("{:.5}", r.damping_ratio),
                    sig4(r.max_deck_accel_m_s2),
                    format!("{:.2}", r.speed_of_max_deck_accel_m_s),
                    sig4(r.phi_dyn),
                    format!("{:.2}", r.speed_of_phi_dyn_m_s),
                    r.jobs_failed.to_string(),
                    match t.covered_by_hslm {
                        _ if t.name.starts_with("HSLM-A") => "–".to_string(),
                        Some(true) => "yes".into(),
                        Some(false) => format!("no: {}", t.hslm_limits_exceeded.join("; ")),
                        None => "not determined".into(),
                    },
                ]
            })
            .collect(),
        left_cols: 2,
    });
    // curves against speed, one per train and mass variant
    // (train rank, curve name) → (speed [km/h], deck acceleration, φ'dyn)
    type Curves = std::collections::BTreeMap<(usize, String), Vec<(f64, f64, f64)>>;
    let mut curves = Curves::new();
    for r in records {
        let Some(s) = &r.summary else { continue };
        let train = r
            .params
            .get("vehicle.train")
            .and_then(Value::as_str)
            .unwrap_or("?");
        let rank = sheet
            .trains
            .iter()
            .position(|t| t.name == train)
            .unwrap_or(usize::MAX);
        let m = r
            .params
            .get("bridge.mass_per_length_kg_m")
            .map(|v| format!(" · m = {} kg/m", v))
            .unwrap_or_default();
        let v = r
            .params
            .get("speed_m_s")
            .and_then(Value::as_f64)
            .unwrap_or(f64::NAN);
        curves
            .entry((rank, format!("{train}{m}")))
            .or_default()
            .push((v * 3.6, s.max_deck_accel_en1990_m_s2, s.daf - 1.0));
    }
    let series = |pick: fn(&(f64, f64, f64)) -> f64| -> Vec<Series> {
        curves
            .iter()
            .map(|((_, name), pts)| {
                let mut pts = pts.clone();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    name: name.clone(),
                    x: pts.iter().map(|p| p.0).collect(),
                    y: pts.iter().map(pick).collect(),
                    lo: None,
                    hi: None,
                }
            })
            .collect()
    };
    let acc = plot_svg(
        "Deck acceleration (EN 1990 A2.4.4.2.1)",
        "train speed v [km/h]",
        "max deck acceleration [m/s²]",
        &series(|p| p.1),
        &[(
            sheet.deck_accel_limit_m_s2,
            format!(
                "{} m/s² ({})",
                sig4(sheet.deck_accel_limit_m_s2),
                sheet.deck
            ),
        )],
        &[(sheet.line_speed_km_h * 1.2, "1.2 V".into())],
    )?;
    doc.figure(
        "Deck acceleration against speed",
        dir.plot_relative("en1991_deck_accel"),
        acc,
    );
    let phi = plot_svg(
        "φ'dyn = max y_dyn/y_stat − 1",
        "train speed v [km/h]",
        "φ'dyn [-]",
        &series(|p| p.2),
        &[],
        &[(sheet.line_speed_km_h * 1.2, "1.2 V".into())],
    )?;
    doc.figure(
        "φ'dyn against speed",
        dir.plot_relative("en1991_phi_dyn"),
        phi,
    );
    doc.heading("The study");
    doc.blocks.extend(generic.blocks);
    std::fs::create_dir_all(dir.plots())?;
    for b in &doc.blocks {
        if let crate::report::doc::Block::Figure { file, svg, .. } = b {
            crate::io::output::write_atomic(&dir.root().join(file), svg.as_bytes())?;
        }
    }
    crate::io::output::write_atomic(
        &dir.report_md(),
        crate::report::doc::to_markdown(&doc).as_bytes(),
    )?;
    crate::io::output::write_atomic(
        &dir.report_html(),
        crate::report::doc::to_xhtml(&doc).as_bytes(),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(v: f64) -> Options {
        Options {
            line_speed_km_h: v,
            bridge_type: Some(Kind::PrestressedConcrete),
            deck: Deck::Ballasted,
            mass_kg_m: None,
            trains: Vec::new(),
            step_km_h: 5.0,
            study_only: false,
        }
    }

    fn bridge() -> Value {
        json!({"bridge": {"span_m": 20.0, "first_frequency_hz": 5.0,
            "mass_per_length_kg_m": 15000.0, "modes": 4}})
    }

    /// The speed series: 40 m/s to 1.2 V in equal steps ≤ 5 km/h, every HSLM-A resonance
    /// f₀D/k in range present with half a step either side; Table 6.6 ζ plus Δζ for the
    /// moving-force HSLM, ζ alone for an interaction train.
    #[test]
    fn speeds_damping_and_trains_follow_the_clauses() {
        let mut o = opts(300.0);
        o.trains = vec!["eurostar".into()];
        let s = setup(Path::new("case.json"), &bridge(), &o).unwrap();
        let v = &s.speeds_m_s;
        assert_eq!(v[0], 40.0);
        assert!((v.last().unwrap() - 100.0).abs() < 1e-9);
        assert!(v.windows(2).all(|w| w[1] > w[0]));
        // the equal series: 44 steps of 60/44 m/s = 4.909 km/h ≤ 5 km/h
        let base = 60.0 / 44.0;
        for i in 0..=44 {
            let x = round4(40.0 + base * i as f64);
            assert!(v.iter().any(|y| (y - x).abs() < 1e-9), "series speed {x}");
        }
        // no gap wider than the series step (speeds rounded to 1e-4 m/s), below 5 km/h
        let steps_ok = v.windows(2).all(|w| w[1] - w[0] <= base + 2e-4);
        assert!(steps_ok && base + 2e-4 < 5.0 / 3.6, "series step");
        for t in &tbi_solver::trains::HSLM_A {
            for k in 1..=6 {
                let vr = 5.0 * t.2 / k as f64;
                if (40.0..=100.0).contains(&vr) {
                    assert!(v.iter().any(|y| (y - vr).abs() < 1e-4), "{} k = {k}", t.0);
                    for x in [vr - 0.5 * base, vr + 0.5 * base] {
                        if (40.0..=100.0).contains(&x) {
                            assert!(v.iter().any(|y| (y - x).abs() < 1e-4));
                        }
                    }
                }
            }
        }
        // damping: 1.0 % (Table 6.6, L = 20 m) + Δζ(20 m) for HSLM; 1.0 % for the Eurostar
        assert_eq!(s.trains.len(), 11);
        let dz = additional_damping(20.0);
        assert!((dz - 0.00296).abs() < 1e-5, "{dz}");
        for t in &s.trains[..10] {
            assert!(t.moving_forces);
            assert_eq!(t.damping_ratio, 0.010);
            assert_eq!(t.additional_damping_ratio, dz);
        }
        let e = &s.trains[10];
        assert_eq!(e.name, "Eurostar");
        assert!(!e.moving_forces);
        assert_eq!(e.additional_damping_ratio, 0.0);
        assert_eq!(e.load_spacing_m, Some(18.7));
        // the Eurostar against Annex E.1: 18.7 m coaches within 18 … 27 m (Table E.1), axle
        // loads ≤ 153.8 kN within 170 kN, 3.0 m bogies, 1.9 t wheelsets: covered
        assert_eq!(
            e.covered_by_hslm,
            Some(true),
            "{:?}",
            e.hslm_limits_exceeded
        );
        assert!(s.trains[0].covered_by_hslm.is_none());
        // the zip axis carries ζ + Δζ per train
        let zip = s.spec.grid[0].zip.as_ref().unwrap();
        let z = zip[1].values.as_ref().unwrap();
        assert_eq!(z[0].as_f64().unwrap(), 0.010 + dz);
        assert_eq!(z[10].as_f64().unwrap(), 0.010);
    }

    /// Mass bounds keep EI: a bridge given by f₁ is rewritten with its EI at the nominal mass,
    /// and the bounds' frequencies scale as 1/√m.
    #[test]
    fn mass_bounds_keep_the_stiffness() {
        let mut o = opts(300.0);
        o.mass_kg_m = Some((13_500.0, 16_500.0));
        let s = setup(Path::new("case.json"), &bridge(), &o).unwrap();
        let b = &s.spec.base["bridge"];
        assert!(b.get("first_frequency_hz").is_none());
        let f: Vec<f64> = s.first_frequency_hz.iter().map(|x| x.1).collect();
        assert!((f[0] - 5.0 * (15_000.0f64 / 13_500.0).sqrt()).abs() < 1e-12);
        assert!((f[1] - 5.0 * (15_000.0f64 / 16_500.0).sqrt()).abs() < 1e-12);
        assert_eq!(s.spec.grid.len(), 3);
    }

    #[test]
    fn bad_input_names_the_option_or_field() {
        let f = Path::new("case.json");
        let err = |c: &Value, o: &Options| setup(f, c, o).err().unwrap().0;
        assert!(err(&json!({"vehicle": {}}), &opts(300.0)).contains("`vehicle`"));
        assert!(err(&json!({"speed_m_s": 50.0}), &opts(300.0)).contains("`speed_m_s`"));
        assert!(err(&bridge(), &opts(100.0)).contains("--line-speed-km-h"));
        let mut o = opts(300.0);
        o.step_km_h = 10.0;
        assert!(err(&bridge(), &o).contains("--speed-step-km-h"));
        let mut o = opts(300.0);
        o.bridge_type = None;
        assert!(err(&bridge(), &o).contains("--bridge-type"));
        let mut c = bridge();
        c["bridge"]["damping_ratio"] = json!(0.02);
        assert!(err(&c, &opts(300.0)).contains("both give the damping"));
        let mut o = opts(300.0);
        o.mass_kg_m = Some((2.0, 1.0));
        assert!(err(&bridge(), &o).contains("--mass-kg-m"));
        let mut o = opts(300.0);
        o.trains = vec!["TGV-X".into()];
        assert!(err(&bridge(), &o).contains("--train"));
        // 2 modes of a 5 Hz bridge reach 20 Hz, below the 45 Hz of f₃
        let mut c = bridge();
        c["bridge"]["modes"] = json!(2);
        let e = err(&c, &opts(300.0));
        assert!(
            e.contains("bridge.modes") && e.contains("at least 3"),
            "{e}"
        );
        // one simply supported span only (today)
        let c = json!({"bridge": {"spans_m": [20.0, 20.0], "continuity": "continuous"}});
        let e = err(&c, &opts(300.0));
        assert!(e.contains("bridge.spans_m") && e.contains("2 spans"), "{e}");
    }
}
