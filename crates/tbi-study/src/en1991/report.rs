//! The sheet's report section: tables and plots of the checks.

use serde_json::Value;

use crate::files::results::ResultsDir;
use crate::report::doc::{Document, Table};
use crate::report::{plot_svg, sig4, Series};
use crate::study::Study;

use super::*;

/// The report: the verification sheet and per-train table, the deck acceleration and φ'dyn
/// against speed (one curve per train and mass variant), then the study's own report.
pub(crate) fn write_report(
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
        "{} · line speed {} km/h, maximum design speed {:.2} m/s · {} · f₀ {} · damping: {} · deck {} (limit {} m/s²) · {} speeds × {} trains, {} jobs ({} failed) · wall time {:.1} s (jobs {:.1} s on one thread)",
        sheet.standard,
        sig4(sheet.line_speed_km_h),
        sheet.max_design_speed_m_s,
        if sheet.spans_m.len() == 1 {
            format!("span {} m", sig4(sheet.span_m))
        } else {
            format!(
                "{} spans of {} m, {}{}",
                sheet.spans_m.len(),
                sheet
                    .spans_m
                    .iter()
                    .map(|l| sig4(*l))
                    .collect::<Vec<_>>()
                    .join(" + "),
                match sheet.continuity {
                    tbi_solver::beam::span::Continuity::Continuous => "continuous",
                    _ => "simply supported",
                },
                sheet
                    .governing_span
                    .map_or(String::new(), |k| format!(", span {k} governs"))
            )
        },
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
    doc.heading("Is a dynamic analysis required?");
    match &setup.screening {
        Ok(r) => {
            doc.text(format!(
                "{}: {}. {}",
                r.clause,
                if r.dynamic_analysis_required {
                    "a dynamic analysis is required"
                } else {
                    "no dynamic analysis is required (the analysis below is run all the same)"
                },
                r.per_span
                    .iter()
                    .map(|s| format!("Span {:?}: {}.", s.spans, s.branch))
                    .collect::<Vec<_>>()
                    .join(" ")
            ));
        }
        Err(e) => doc.text(format!("Not decided: {e}")),
    }
    let st = &setup.statics;
    doc.heading("Static load models and the dynamic factor");
    doc.text(format!(
        "{}: L_Φ = {} m, Φ₂ = {}, Φ₃ = {}, Φ used = {} ({} maintenance, cover {} m). {}: φ'' = {} at {} m/s, n₀ = {} Hz, taken × {}. {}: LM71 and SW/0 × α = {} in their most unfavourable positions on the influence lines.",
        st.dynamic_factor.clause,
        sig4(st.dynamic_factor.l_phi_m),
        sig4(st.dynamic_factor.phi_2),
        sig4(st.dynamic_factor.phi_3),
        sig4(st.dynamic_factor.used),
        match st.phi_dd.maintenance {
            MaintenanceArg::Careful => "careful",
            MaintenanceArg::Standard => "standard",
        },
        sig4(st.dynamic_factor.cover_depth_m),
        st.phi_dd.clause,
        sig4(st.phi_dd.value),
        sig4(st.phi_dd.speed_m_s),
        sig4(st.phi_dd.n0_hz),
        sig4(st.phi_dd.factor),
        st.statics.clause,
        sig4(st.statics.alpha)
    ));
    doc.table(Table {
        title: "Static envelopes".into(),
        note: "LM71: the middle of the four axles at x; SW/0: the start of its first load at x. Moments sagging positive, reactions upward positive.".into(),
        head: ["quantity", "unit", "LM71 max", "at x [m]", "LM71 min", "at x [m]", "SW/0 max", "SW/0 min", "Φ × governing"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        rows: st
            .statics
            .rows
            .iter()
            .map(|r| {
                vec![
                    r.label.clone(),
                    r.unit.to_string(),
                    sig4(r.lm71_max),
                    format!("{:.2}", r.lm71_max_at_m),
                    sig4(r.lm71_min),
                    format!("{:.2}", r.lm71_min_at_m),
                    sig4(r.sw0_max),
                    sig4(r.sw0_min),
                    sig4(r.phi_times_static),
                ]
            })
            .collect(),
        left_cols: 2,
    });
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
                        None if c.id == "screening" => "(decision)".into(),
                        None if c.limit.is_some() => "(not judged)".into(),
                        None => "(design value)".into(),
                    },
                    c.train.clone(),
                    c.speed_m_s.map_or("–".into(), |v| format!("{v:.2}")),
                    c.speed_km_h.map_or("–".into(), |v| format!("{v:.1}")),
                    match (c.mass.clone(), c.speed_m_s) {
                        (Some(m), _) => m,
                        (None, Some(_)) => "nominal".into(),
                        (None, None) => "–".into(),
                    },
                    c.time_s.map_or("–".into(), |t| format!("{t:.3}")),
                    c.position_m.map_or("–".into(), |x| format!("{x:.2}")),
                ]
            })
            .collect(),
        left_cols: 2,
    });
    doc.table(Table {
        title: "Not assessed".into(),
        note: "Checks of the standard this sheet does not make, and what it would take.".into(),
        head: ["check", "clause", "reason"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        rows: sheet
            .not_assessed
            .iter()
            .map(|n| vec![n.check.clone(), n.clause.clone(), n.reason.clone()])
            .collect(),
        left_cols: 3,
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
    if let Some(rt) = &sheet.rough_track {
        doc.table(Table {
            title: "Rough track: the simulated increment next to λφ''".into(),
            note: format!(
                "The analysis above runs on the smooth track (φ'' stands for the irregularities, EN 1991-2 §6.4.6.5(3)). Here the interaction trains ran at the same speeds and masses on {} realisations of the case's random roughness ({} used: a realisation with a failed job is left out; {} of {} jobs failed). Increment: the realisation's φ (largest over speeds and masses) − φ'dyn of the smooth track; for the deck acceleration its relative growth. λφ'' = {}.",
                rt.samples,
                rt.samples_used,
                rt.jobs_failed,
                rt.jobs,
                sig4(rt.lambda_phi_dd)
            ),
            head: [
                "train",
                "quantity",
                "smooth",
                "increment mean",
                "95 %",
                "98 %",
                "largest",
                "mean / λφ''",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            rows: rt
                .rows
                .iter()
                .map(|r| {
                    vec![
                        r.train.clone(),
                        r.quantity.clone(),
                        sig4(r.smooth),
                        sig4(r.increment_mean),
                        sig4(r.increment_p95),
                        sig4(r.increment_p98),
                        sig4(r.increment_max),
                        sig4(r.mean_over_lambda_phi_dd),
                    ]
                })
                .collect(),
            left_cols: 2,
        });
    }
    // curves against speed, one per train and mass variant
    // (train rank, curve name) → (speed [km/h], deck acceleration, φ'dyn)
    type Curves = std::collections::BTreeMap<(usize, String), Vec<(f64, f64, f64)>>;
    let mut curves = Curves::new();
    for r in records {
        let Some(s) = &r.summary else { continue };
        let train = super::setup::train_name(&sheet.trains, &r.params);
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
    // the design deflection of every span against speed, the largest over the trains and mass
    // variants, with Φ × LM71 (× SW/0 on a continuous deck)
    let st = &setup.statics;
    let lam_dd = st.phi_dd.factor * st.phi_dd.value;
    let mut design: std::collections::BTreeMap<usize, std::collections::BTreeMap<u64, (f64, f64)>> =
        Default::default();
    for r in records {
        let Some(s) = &r.summary else { continue };
        let v = r
            .params
            .get("speed_m_s")
            .and_then(Value::as_f64)
            .unwrap_or(f64::NAN);
        for (k, p) in s.spans.iter().enumerate() {
            let y = p.max_midspan_deflection_m + lam_dd * p.static_midspan_deflection_m;
            let e = design
                .entry(k)
                .or_default()
                .entry(v.to_bits())
                .or_insert((v * 3.6, y));
            e.1 = e.1.max(y);
        }
    }
    let mut envelope: Vec<Series> = design
        .iter()
        .map(|(k, pts)| {
            let mut pts: Vec<(f64, f64)> = pts.values().copied().collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series {
                name: format!(
                    "span {}: max (1 + φ'dyn + {}φ'') y_stat",
                    k + 1,
                    sig4(st.phi_dd.factor)
                ),
                x: pts.iter().map(|p| p.0).collect(),
                y: pts.iter().map(|p| p.1 * 1e3).collect(),
                lo: None,
                hi: None,
            }
        })
        .collect();
    if sheet.spans_m.len() == 1 {
        envelope.truncate(1);
    }
    let mut lines: Vec<(f64, String)> = Vec::new();
    for row in st
        .statics
        .rows
        .iter()
        .filter(|r| r.id.starts_with("deflection_span"))
    {
        let y = row.phi_times_static * 1e3;
        if lines.iter().all(|(l, _)| (l - y).abs() > 1e-9 * y.abs()) {
            lines.push((y, format!("Φ × static model, {}", row.label)));
        }
    }
    let env = plot_svg(
        "Design deflection (EN 1991-2 §6.4.6.5(3))",
        "train speed v [km/h]",
        "mid-span deflection [mm]",
        &envelope,
        &lines,
        &[(sheet.line_speed_km_h * 1.2, "1.2 V".into())],
    )?;
    doc.figure(
        "Design deflection against speed: the trains' branch against Φ × LM71",
        dir.plot_relative("en1991_design_deflection"),
        env,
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
