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
    /// Stable id: `screening`, `deck_acceleration`, `phi_dyn_deflection`, `deflection_l600`
    /// (one per span: `deflection_l600_span2` beyond the first).
    pub id: String,
    pub check: String,
    pub clause: String,
    pub value: f64,
    pub unit: String,
    /// The limit (None: a value the design uses, not judged here).
    pub limit: Option<f64>,
    pub pass: Option<bool>,
    /// The train or static load model of the governing case.
    pub train: String,
    /// The governing speed (None: a static check).
    pub speed_m_s: Option<f64>,
    pub speed_km_h: Option<f64>,
    pub mass: Option<String>,
    /// Reported time of the maximum in the governing job \[s\] (t = 0: first axle on the
    /// bridge; None: a static check).
    pub time_s: Option<f64>,
    pub position_m: Option<f64>,
    /// The span the value belongs to (1 = the first; None: the whole deck).
    pub span: Option<usize>,
    /// How much of the limit is used: value/limit, or limit/value for a check of a lower
    /// bound (comfort by L/δ); None without a limit.
    pub utilisation: Option<f64>,
}

/// A check of the standard the sheet does not assess, and why.
#[derive(Debug, Clone, Serialize)]
pub struct NotAssessed {
    pub id: String,
    pub check: String,
    pub clause: String,
    pub reason: String,
}

/// A check without a train or a speed: a static load model's effect against its limit.
fn static_check(
    id: impl Into<String>,
    check: impl Into<String>,
    clause: &str,
    (value, unit): (f64, &str),
    limit: Option<f64>,
    train: String,
    position_m: Option<f64>,
) -> Check {
    Check {
        id: id.into(),
        check: check.into(),
        clause: clause.into(),
        value,
        unit: unit.into(),
        limit,
        pass: limit.map(|l| value <= l),
        train,
        speed_m_s: None,
        speed_km_h: None,
        mass: None,
        time_s: None,
        position_m,
        span: None,
        utilisation: None,
    }
}

/// The limit of the vertical displacement of the deck end relative to the adjacent
/// construction \[m\]: 3 mm up to 160 km/h, 2 mm above (EN 1991-2 §6.5.4.5.2(2)).
pub fn deck_end_vertical_limit_m(line_speed_km_h: f64) -> f64 {
    if line_speed_km_h <= 160.0 {
        3e-3
    } else {
        2e-3
    }
}

fn continuous_deck(setup: &Setup) -> bool {
    setup.spans_m.len() > 1 && setup.continuity == tbi_solver::beam::span::Continuity::Continuous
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
    /// The edition the clauses are quoted from (`--edition`).
    pub edition: Edition,
    /// The comfort level of EN 1990 Table A2.9 and its b_v \[m/s²\] (`--comfort`).
    pub comfort: Comfort,
    pub comfort_b_v_m_s2: f64,
    pub line_speed_km_h: f64,
    pub max_design_speed_m_s: f64,
    /// The longest span \[m\], every span, and how they join.
    pub span_m: f64,
    pub spans_m: Vec<f64>,
    pub continuity: tbi_solver::beam::span::Continuity,
    /// The judged check with the highest utilisation, and its span.
    pub governing_check: Option<String>,
    pub governing_span: Option<usize>,
    pub first_frequency_hz: Vec<(String, f64)>,
    pub damping: String,
    pub deck: String,
    pub deck_accel_limit_m_s2: f64,
    pub speeds: usize,
    pub jobs: usize,
    pub jobs_failed: usize,
    pub trains: Vec<TrainSetup>,
    /// The decision of EN 1991-2 Fig. 6.9 (`tbi en1991 --screen`), or why it was not taken.
    pub screening: Value,
    pub dynamic_factor: DynamicFactor,
    pub phi_dd: PhiDd,
    #[serde(rename = "static")]
    pub statics: StaticSection,
    pub checks: Vec<Check>,
    /// The checks of EN 1991-2 / EN 1990 this sheet does not assess, each with the reason
    /// (a missing input, a model tbi does not have).
    pub not_assessed: Vec<NotAssessed>,
    pub per_train: Vec<TrainRow>,
    /// The simulated rough-track increment next to λφ'' (the case's random roughness on the
    /// interaction trains; None: not assessed, the reason in `not_assessed`).
    pub rough_track: Option<super::RoughTrack>,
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
    // the rough-track study in a folder of its own
    let rough_dir = out.join(ROUGH_DIR);
    let rough_file = rough_dir.join("en1991_rough_study.json");
    let rough = match &setup.rough {
        Ok(spec) => Some(Study::from_spec(&rough_file, spec.clone())?),
        Err(_) => None,
    };
    // refuse a folder of another study (either) before writing anything into one
    ResultsDir::new(out).check(&study)?;
    if let Some(r) = &rough {
        ResultsDir::new(&rough_dir).check(r)?;
    }
    ResultsDir::new(out).prepare(&study)?;
    if let Some(r) = &rough {
        ResultsDir::new(&rough_dir).prepare(r)?;
    }
    crate::io::output::write_json_atomic(&study_file, &setup.spec)?;
    if let (Some(r), Ok(spec)) = (&rough, &setup.rough) {
        crate::io::output::write_json_atomic(&rough_file, spec)?;
        if o.study_only {
            eprintln!(
                "wrote {} ({} jobs, the rough track); run it into {} too",
                rough_file.display(),
                r.job_count(),
                rough_dir.display()
            );
        }
    }
    if o.study_only {
        eprintln!(
            "wrote {} ({} jobs); run it with `tbi run` or `tbi slurm`, then this command again for the sheet",
            study_file.display(),
            study.job_count()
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
    let mut code = code;
    let rough_records = match &rough {
        Some(r) => {
            let c = crate::run::runner::run_loaded(
                r,
                &rough_dir,
                threads,
                quiet,
                crate::run::runner::DEFAULT_BATCH,
            )?;
            if c == 130 {
                return Ok(c);
            }
            code = code.max(c);
            Some(read_all(&ResultsDir::new(&rough_dir).jobs())?)
        }
        None => None,
    };
    let dir = ResultsDir::new(out);
    let records = read_all(&dir.jobs())?;
    let sheet = verify(
        &study,
        &setup,
        &dir,
        (&records, rough_records.as_deref()),
        o,
        t0.elapsed().as_secs_f64(),
    )?;
    crate::io::output::write_json_atomic(&out.join("en1991.json"), &sheet)?;
    write_report(&study, &setup, &sheet, &dir, &records)?;
    let mut so = std::io::stdout().lock();
    for c in &sheet.checks {
        writeln!(
            so,
            "{:<44} {:>10} {:<6} {:>8} {:<5} {}{}{}",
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
            match (c.speed_m_s, c.speed_km_h) {
                (Some(v), Some(k)) => format!(" at {v:.2} m/s ({k:.1} km/h)"),
                _ => String::new(),
            },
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

/// The folder of the rough-track study inside the analysis' folder.
pub const ROUGH_DIR: &str = "rough_track";

pub(crate) fn verify(
    study: &Study,
    setup: &Setup,
    dir: &ResultsDir,
    (records, rough): (
        &[crate::files::records::JobRecord],
        Option<&[crate::files::records::JobRecord]>,
    ),
    o: &Options,
    wall_time_s: f64,
) -> anyhow::Result<Sheet> {
    let limit = o.deck.limit_m_s2();
    let train_of = |p: &Map<String, Value>| super::setup::train_name(&setup.trains, p);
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
    let mut skip_early = Vec::new();
    let screening = match &setup.screening {
        Ok(r) => {
            checks.push(Check {
                id: "screening".into(),
                check: format!(
                    "dynamic analysis required? {}",
                    if r.dynamic_analysis_required {
                        "yes"
                    } else {
                        "no"
                    }
                ),
                clause: r.clause.into(),
                value: r.n0_hz,
                unit: "Hz".into(),
                limit: None,
                pass: None,
                train: "-".into(),
                speed_m_s: None,
                speed_km_h: None,
                mass: None,
                time_s: None,
                position_m: None,
                span: None,
                utilisation: None,
            });
            serde_json::to_value(r)?
        }
        Err(e) => {
            skip_early.push(NotAssessed {
                id: "screening".into(),
                check: "dynamic analysis required? (Fig. 6.9)".into(),
                clause: o.edition.clause(Rule::Screening).into(),
                reason: e.clone(),
            });
            serde_json::json!({ "not_decided": e })
        }
    };
    let st = &setup.statics;
    let lam_dd = st.phi_dd.factor * st.phi_dd.value;
    // the 2003 text judges the computed peak as it is; the 2023 text (as source A reads it)
    // multiplies it by 1 + λφ'' for the track irregularities the analysis leaves out
    let acc_factor = match o.edition {
        Edition::E2003 => 1.0,
        Edition::E2023 => 1.0 + lam_dd,
    };
    if let Some((r, s)) = ok.iter().max_by(|a, b| {
        a.1.max_deck_accel_en1990_m_s2
            .total_cmp(&b.1.max_deck_accel_en1990_m_s2)
    }) {
        let v = speed_of(&r.params);
        let a = acc_factor * s.max_deck_accel_en1990_m_s2;
        checks.push(Check {
            id: "deck_acceleration".into(),
            check: match o.edition {
                Edition::E2003 if setup.spans_m.len() > 1 => format!(
                    "max deck acceleration (span {})",
                    s.span_of_max_deck_accel_en1990
                ),
                Edition::E2003 => "max deck acceleration".into(),
                Edition::E2023 => format!(
                    "max deck acceleration × (1 + {}φ'') = × {}",
                    sig4(st.phi_dd.factor),
                    sig4(acc_factor)
                ),
            },
            clause: o.edition.clause(Rule::DeckAcceleration).into(),
            value: a,
            unit: "m/s²".into(),
            limit: Some(limit),
            pass: Some(a <= limit),
            train: train_of(&r.params),
            speed_m_s: Some(v),
            speed_km_h: Some(v * 3.6),
            mass: mass_of(&r.params),
            time_s: Some(s.time_of_max_deck_accel_en1990_s),
            position_m: Some(s.position_of_max_deck_accel_en1990_m),
            span: (s.span_of_max_deck_accel_en1990 > 0).then_some(s.span_of_max_deck_accel_en1990),
            utilisation: None,
        });
    }
    // per span: φ'dyn of the mid-span deflection and the design deflection of §6.4.6.5(3),
    // max[(1 + φ'dyn + λφ'') y_stat of the worst train and speed, Φ × LM71 (or SW/0)]; per
    // job y_dyn + λφ'' y_stat, as y_stat is the train's
    let starts: Vec<f64> = setup
        .spans_m
        .iter()
        .scan(0.0, |x, l| {
            let a = *x;
            *x += l;
            Some(a)
        })
        .collect();
    let suffix = |k: usize| {
        if k == 0 {
            String::new()
        } else {
            format!("_span{}", k + 1)
        }
    };
    let many = setup.spans_m.len() > 1;
    let span_word = |k: usize| {
        if many {
            format!(", span {}", k + 1)
        } else {
            String::new()
        }
    };
    // φ'dyn of a quantity (a design value, not judged) with the job that governs it
    let phi_dyn_check = |id: String,
                         check: String,
                         value: f64,
                         (params, time): (&Map<String, Value>, f64),
                         (position_m, span): (Option<f64>, Option<usize>)| {
        let v = speed_of(params);
        Check {
            id,
            check,
            clause: "EN 1991-2 §6.4.6.5(3), Eq. (6.14)".into(),
            value,
            unit: "-".into(),
            limit: None,
            pass: None,
            train: train_of(params),
            speed_m_s: Some(v),
            speed_km_h: Some(v * 3.6),
            mass: mass_of(params),
            time_s: Some(time),
            position_m,
            span,
            utilisation: None,
        }
    };
    // a design value: max[(1 + φ'dyn + λφ'') × train, Φ × static model] on the side of the
    // static model's governing effect; (train branch, static branch, unit), the governing
    // job's parameters and time, (position, span)
    let model = if continuous_deck(setup) {
        "Φ × (LM71 \"+\" SW/0)"
    } else {
        "Φ × LM71"
    };
    let design_check = |id: String,
                        what: &str,
                        (dynamic, stat, unit): (f64, f64, &str),
                        (params, time): (&Map<String, Value>, f64),
                        (position_m, span): (Option<f64>, Option<usize>),
                        note: &str| {
        let governs = dynamic.abs() >= stat.abs();
        let v = speed_of(params);
        Check {
            id,
            check: format!(
                "design value, {what}: max[(1 + φ'dyn + {}φ'') × train, {model}] = {}{note}",
                sig4(st.phi_dd.factor),
                if governs { "the train" } else { model }
            ),
            clause: "EN 1991-2:2003 §6.4.6.5(3)".into(),
            value: if governs { dynamic } else { stat },
            unit: unit.into(),
            limit: None,
            pass: None,
            train: if governs {
                train_of(params)
            } else {
                format!("{model} (α = {})", sig4(st.statics.alpha))
            },
            speed_m_s: governs.then_some(v),
            speed_km_h: governs.then_some(v * 3.6),
            mass: if governs { mass_of(params) } else { None },
            time_s: governs.then_some(time),
            position_m,
            span,
            utilisation: None,
        }
    };
    for (k, (&start, &len)) in starts.iter().zip(&setup.spans_m).enumerate() {
        let mid = start + 0.5 * len;
        let of = |s: &tbi_solver::Summary| match s.spans.get(k) {
            Some(p) => (
                p.daf,
                p.max_midspan_deflection_m,
                p.static_midspan_deflection_m,
                p.time_of_max_deflection_s,
            ),
            None => (
                s.daf,
                s.max_midspan_deflection_m,
                s.static_midspan_deflection_m,
                s.time_of_max_deflection_s,
            ),
        };
        if let Some((r, s)) = ok.iter().max_by(|a, b| of(a.1).0.total_cmp(&of(b.1).0)) {
            let (daf, _, _, t) = of(s);
            checks.push(phi_dyn_check(
                format!("phi_dyn_deflection{}", suffix(k)),
                format!("φ'dyn = max y_dyn/y_stat − 1 (mid-span{})", span_word(k)),
                daf - 1.0,
                (&r.params, t),
                (Some(mid), Some(k + 1)),
            ));
        }
        let design = |s: &tbi_solver::Summary| {
            let (_, y, y0, _) = of(s);
            y + lam_dd * y0
        };
        if let Some((r, s)) = ok.iter().max_by(|a, b| design(a.1).total_cmp(&design(b.1))) {
            let dynamic = design(s);
            let stat = st
                .statics
                .rows
                .iter()
                .find(|r| r.id == format!("deflection_span{}", k + 1))
                .map_or(f64::NAN, |r| r.phi_times_static);
            checks.push(design_check(
                format!("design_deflection{}", suffix(k)),
                &format!("deflection, mid-span{}", span_word(k)),
                (dynamic, stat, "m"),
                (&r.params, of(s).3),
                (Some(mid), Some(k + 1)),
                "",
            ));
        }
    }
    // moments, shears and reactions (every train: the exact modal solver's force outputs for
    // moving forces, the coupled passage's from the wheels' contact forces for interaction
    // trains): φ'dyn like for like and the design value max[dynamic + λφ'' static of the same
    // train, Φ × (LM71 "+" SW/0)] on the side of the governing static effect
    for row in st
        .statics
        .rows
        .iter()
        .filter(|r| !(r.id.starts_with("deflection_") || r.id.starts_with("rotation_")))
    {
        let of = |s: &tbi_solver::Summary| s.forces.iter().find(|f| f.id == row.id).cloned();
        let with: Vec<_> = ok
            .iter()
            .filter_map(|(r, s)| of(s).map(|f| (r, f)))
            .collect();
        let Some((r, f)) = with
            .iter()
            .max_by(|a, b| a.1.amplification().total_cmp(&b.1.amplification()))
        else {
            continue;
        };
        let span = row
            .id
            .split("span")
            .nth(1)
            .and_then(|t| t.split('_').next())
            .and_then(|k| k.parse::<usize>().ok());
        let at = |f: &tbi_solver::response::ForcePeak| {
            if f.static_max.abs() >= f.static_min.abs() {
                f.time_of_max_s
            } else {
                f.time_of_min_s
            }
        };
        // (a job without the output: a train the force outputs could not be given to)
        let trains_note = if with.len() < ok.len() {
            " (the trains with force outputs)"
        } else {
            ""
        };
        checks.push(phi_dyn_check(
            format!("phi_dyn_{}", row.id),
            format!("φ'dyn, {}{trains_note}", row.label),
            f.amplification() - 1.0,
            (&r.params, at(f)),
            (None, span),
        ));
        // the trains' branch, signed on the side of the static model's governing effect
        let sign = row.phi_times_static.signum();
        let branch = |f: &tbi_solver::response::ForcePeak| {
            if sign >= 0.0 {
                f.max + lam_dd * f.static_max
            } else {
                f.min + lam_dd * f.static_min
            }
        };
        let (r, f) = with
            .iter()
            .max_by(|a, b| (sign * branch(&a.1)).total_cmp(&(sign * branch(&b.1))))
            .expect("not empty");
        checks.push(design_check(
            format!("design_{}", row.id),
            &row.label,
            (branch(f), row.phi_times_static, row.unit),
            (&r.params, at(f)),
            (None, span),
            trains_note,
        ));
    }
    for d in &st.deflection {
        checks.push(Check {
            id: if d.span == 1 {
                "deflection_l600".into()
            } else {
                format!("deflection_l600_span{}", d.span)
            },
            check: format!(
                "deflection under Φ × α × {} ≤ L/600 (span {})",
                d.load_model, d.span
            ),
            clause: st.deflection_clause.into(),
            value: d.deflection_m,
            unit: "m".into(),
            limit: Some(d.limit_m),
            pass: Some(d.deflection_m <= d.limit_m),
            train: format!(
                "{} (α = {}, Φ = {})",
                d.load_model,
                sig4(st.statics.alpha),
                sig4(st.dynamic_factor.per_span[d.span - 1].used)
            ),
            speed_m_s: None,
            speed_km_h: None,
            mass: None,
            time_s: None,
            position_m: Some(d.position_m),
            span: Some(d.span),
            utilisation: None,
        });
    }
    let mut not_assessed = skip_early;
    let mut skip = |id: &str, check: &str, rule: Rule, reason: String| {
        not_assessed.push(NotAssessed {
            id: id.into(),
            check: check.into(),
            clause: o.edition.clause(rule).into(),
            reason,
        })
    };
    // passenger comfort by deflection, per span
    for c in &st.comfort {
        let id = if c.span == 1 {
            "comfort_deflection".to_string()
        } else {
            format!("comfort_deflection_span{}", c.span)
        };
        let what = format!(
            "comfort: L/δ under Φ × LM71 (α = 1) ≥ required (span {}, k = {}, b_v = {} m/s²)",
            c.span,
            sig4(c.k),
            sig4(c.b_v_m_s2)
        );
        match c.required {
            // L/δ ≥ required, written as δ/L ≤ 1/required so that the value is a load effect
            Some(req) => checks.push(Check {
                pass: Some(c.span_over_deflection >= req),
                span: Some(c.span),
                ..static_check(
                    id,
                    what,
                    o.edition.clause(Rule::ComfortDeflection),
                    (c.span_over_deflection, "-"),
                    Some(req),
                    format!("LM71 (α = 1) × Φ, {} km/h", sig4(o.line_speed_km_h)),
                    None,
                )
            }),
            None => skip(
                &id,
                &what,
                Rule::ComfortDeflection,
                format!(
                    "outside Fig. A2.3 (L = {} m, V = {} km/h; the figure covers L ≤ 120 m, \
                     V ≤ 350 km/h): a dynamic vehicle–bridge interaction analysis is required \
                     (A2.4.4.3.2(6))",
                    sig4(c.span_m),
                    sig4(o.line_speed_km_h)
                ),
            ),
        }
    }
    // car-body accelerations of interaction trains
    let interaction: Vec<_> = ok
        .iter()
        .filter(|(r, _)| {
            setup
                .trains
                .iter()
                .any(|t| t.name == train_of(&r.params) && !t.moving_forces)
        })
        .collect();
    let b_v = o.comfort.b_v_m_s2();
    if let Some((r, s)) = interaction.iter().max_by(|a, b| {
        a.1.max_car_body_accel_m_s2
            .total_cmp(&b.1.max_car_body_accel_m_s2)
    }) {
        let v = speed_of(&r.params);
        checks.push(Check {
            id: "comfort_car_body".into(),
            check: format!(
                "comfort: max car-body vertical acceleration ≤ b_v ({}, speeds to 1.2 V)",
                o.comfort.name()
            ),
            clause: o.edition.clause(Rule::ComfortCarBody).into(),
            value: s.max_car_body_accel_m_s2,
            unit: "m/s²".into(),
            limit: Some(b_v),
            pass: Some(s.max_car_body_accel_m_s2 <= b_v),
            train: train_of(&r.params),
            speed_m_s: Some(v),
            speed_km_h: Some(v * 3.6),
            mass: mass_of(&r.params),
            time_s: Some(s.time_of_max_car_body_accel_s),
            position_m: None,
            span: None,
            utilisation: None,
        });
    } else {
        skip(
            "comfort_car_body",
            "comfort: max car-body vertical acceleration ≤ b_v",
            Rule::ComfortCarBody,
            "every train of the analysis is a moving-force model (no car body); add an \
             interaction train with --trains (a library train with suspension)"
                .into(),
        );
    }
    // end rotation and the deck-end vertical displacement
    let er = &st.end_rotation;
    let er_train = format!("LM71 (α = {}) × Φ", sig4(st.statics.alpha));
    let er_span = er
        .id
        .trim_start_matches("rotation_span")
        .split('_')
        .next()
        .and_then(|k| k.parse::<usize>().ok());
    checks.push(Check {
        span: er_span,
        ..static_check(
            "end_rotation",
            format!("end rotation at a deck end under Φ × α × LM71 ({})", er.id),
            o.edition.clause(Rule::EndRotation),
            (er.rotation_rad, "rad"),
            o.end_rotation_limit_rad,
            er_train.clone(),
            Some(er.position_m),
        )
    });
    if o.end_rotation_limit_rad.is_none() {
        skip(
            "end_rotation",
            "end rotation at a deck end against its limit",
            Rule::EndRotation,
            "the National Annex sets the limit: give it with --end-rotation-limit-rad (the \
             rotation is reported above)"
                .into(),
        );
    }
    match o.deck_end_overhang_m {
        Some(h) => {
            let lim = deck_end_vertical_limit_m(o.line_speed_km_h);
            checks.push(Check {
                span: er_span,
                ..static_check(
                    "deck_end_vertical_displacement",
                    format!(
                        "deck-end vertical displacement θ × {} m ≤ {} mm",
                        sig4(h),
                        sig4(lim * 1e3)
                    ),
                    o.edition.clause(Rule::DeckEndDisplacement),
                    (er.rotation_rad * h, "m"),
                    Some(lim),
                    er_train,
                    Some(er.position_m),
                )
            });
        }
        None => skip(
            "deck_end_vertical_displacement",
            "deck-end vertical displacement relative to the adjacent construction",
            Rule::DeckEndDisplacement,
            "needs the distance from the bearing axis to the deck end: give \
             --deck-end-overhang-m"
                .into(),
        ),
    }
    skip(
        "deck_twist",
        "deck twist over 3 m",
        Rule::DeckTwist,
        "the bridge is a line beam: tbi has no transverse (torsional) model of the deck".into(),
    );
    skip(
        "deck_end_longitudinal_displacement",
        "deck-end longitudinal displacement δ_H",
        Rule::DeckEndDisplacement,
        "needs the longitudinal track–bridge interaction, which tbi does not model".into(),
    );
    skip(
        "transverse_deformation",
        "horizontal rotation, radius and first lateral frequency (Table A2.8)",
        Rule::DeckTwist,
        "the bridge is a vertical line beam: tbi has no lateral model of the deck".into(),
    );
    // the simulated rough-track increment next to λφ''
    let rough_track = match (&setup.rough, rough) {
        (Ok(spec), Some(rough)) => {
            let samples = match spec.samples {
                crate::study::Samples::Fixed(n) => n as usize,
                crate::study::Samples::Adaptive(_) => 0,
            };
            let interaction: Vec<String> = setup
                .trains
                .iter()
                .filter(|t| !t.moving_forces)
                .map(|t| t.name.clone())
                .collect();
            Some(super::rough_track(
                setup.spans_m.len(),
                lam_dd,
                &interaction,
                train_of,
                (records, rough),
                samples,
            ))
        }
        (Err(reason), _) => {
            skip(
                "rough_track_increment",
                "simulated rough-track increment next to λφ''",
                Rule::PhiDd,
                reason.clone(),
            );
            None
        }
        (Ok(_), None) => None,
    };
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
    for c in &mut checks {
        c.utilisation = c.limit.map(|l| {
            if c.id.starts_with("comfort_deflection") {
                l / c.value
            } else {
                c.value / l
            }
        });
    }
    let governing = checks
        .iter()
        .filter(|c| c.utilisation.is_some_and(f64::is_finite))
        .max_by(|a, b| a.utilisation.unwrap().total_cmp(&b.utilisation.unwrap()));
    let governing_check = governing.map(|c| c.id.clone());
    let governing_span = governing.and_then(|c| c.span);
    // (the rough-track study's jobs count too: a failed or missing one fails the sheet, as in
    // the analysis, though the increment itself is not judged)
    let pass = failed == 0
        && records.len() == study.job_count()
        && rough_track
            .as_ref()
            .is_none_or(|r| r.jobs_failed == 0 && r.samples_used == r.samples)
        && checks.iter().all(|c| c.pass != Some(false));
    Ok(Sheet {
        standard: match o.edition {
            Edition::E2003 => "EN 1991-2:2003 §6.4 and §6.5.4.5 with EN 1990:2002+A1 A2.4.4",
            Edition::E2023 => "EN 1991-2:2023 §8.4 with EN 1990:2023 A.2.9.4",
        },
        edition: o.edition,
        comfort: o.comfort,
        comfort_b_v_m_s2: o.comfort.b_v_m_s2(),
        line_speed_km_h: o.line_speed_km_h,
        max_design_speed_m_s: 1.2 * o.line_speed_km_h / 3.6,
        span_m: setup.span_m,
        spans_m: setup.spans_m.clone(),
        continuity: setup.continuity,
        governing_check,
        governing_span,
        first_frequency_hz: setup.first_frequency_hz.clone(),
        damping: setup.damping_source.clone(),
        deck: o.deck.name().into(),
        deck_accel_limit_m_s2: limit,
        speeds: setup.speeds_m_s.len(),
        jobs: study.job_count(),
        jobs_failed: failed,
        trains: setup.trains.clone(),
        screening,
        dynamic_factor: st.dynamic_factor.clone(),
        phi_dd: st.phi_dd.clone(),
        statics: st.statics.clone(),
        checks,
        not_assessed,
        per_train,
        rough_track,
        pass,
        wall_time_s,
        job_time_s: read_timings(&dir.timings()),
    })
}
