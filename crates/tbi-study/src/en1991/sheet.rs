//! The verification: running the study, reading its records, and the checks of the sheet
//! (`en1991.json`).

use std::io::Write;
use std::path::Path;

use serde::Serialize;
use serde_json::{Map, Value};

use crate::files::records::{read_all, Status};
use crate::files::results::ResultsDir;
use crate::report::sig4;
use crate::study::Study;

use super::*;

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
pub(crate) fn read_timings(path: &Path) -> f64 {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str::<crate::files::records::Timing>(l).ok())
        .map(|t| t.elapsed_s)
        .sum()
}

pub(crate) fn verify(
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
