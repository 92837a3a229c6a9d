//! Reports: `DIR/report.html` (self-contained, inline SVG, no network) and `DIR/report.md`
//! (plots in `DIR/plots/*.svg`), built from `summary.json`'s statistics, the job records (for
//! Monte Carlo convergence) and any kept time histories.
//!
//! The x axis of the plots is the study's speed axis when it has one (else the defect position
//! B, the depth ζ, the bridge mass, or the first numeric axis); every combination of the other
//! axes is a series (e.g. a track class), drawn as its mean with a p05–p95 band.

pub mod doc;
pub mod plot;

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;

use tbi_solver::metrics::{self, METRICS};

use crate::analysis::stats::{stats, StudySummary};
use crate::files::records::{self, Status};
use crate::files::results::ResultsDir;
use crate::io::output::write_atomic;
use crate::study::Study;
use doc::{Document, Inline, Table};
pub use plot::{plot_svg, Series};

/// Axes preferred as the x axis of plots, in order.
const X_PREFERENCE: &[&str] = &[
    "speed_m_s",
    "track.defects.first_m",
    "track.defects.depth_m",
    "bridge.mass_per_length_kg_m",
];

/// The most grid points the report lists one by one (beyond: summary.csv).
const MAX_POINTS_TABLE: usize = 400;

/// Format with 4 significant digits (the report's number format).
pub fn sig4(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let d = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{x:.d$}")
}

/// The x axis and the series of a study.
pub struct Layout {
    pub x_axis: Option<usize>,
    /// series name → grid points in x order
    pub series: Vec<(String, Vec<usize>)>,
}

/// Choose the x axis and group the grid points into series.
pub fn layout(study: &Study) -> Layout {
    let numeric = |a: usize| study.axes[a].values.iter().all(|v| v[0].as_f64().is_some());
    let x_axis = X_PREFERENCE
        .iter()
        .find_map(|p| {
            study
                .axes
                .iter()
                .position(|a| a.paths.len() == 1 && a.paths[0] == *p && a.len() > 1)
        })
        .filter(|&a| numeric(a))
        .or_else(|| (0..study.axes.len()).find(|&a| numeric(a) && study.axes[a].len() > 1));
    let mut groups: BTreeMap<Vec<usize>, Vec<usize>> = BTreeMap::new();
    for (p, lv) in study.points.iter().enumerate() {
        let key: Vec<usize> = lv
            .iter()
            .enumerate()
            .filter(|(a, _)| Some(*a) != x_axis)
            .map(|(_, l)| *l)
            .collect();
        groups.entry(key).or_default().push(p);
    }
    let series = groups
        .into_iter()
        .map(|(key, mut pts)| {
            if let Some(xa) = x_axis {
                pts.sort_by_key(|&p| study.points[p][xa]);
            }
            let names: Vec<String> = study
                .axes
                .iter()
                .enumerate()
                .filter(|(a, _)| Some(*a) != x_axis)
                .zip(&key)
                .map(|((_, ax), &l)| ax.labels[l].clone())
                .collect();
            let name = if names.is_empty() {
                "all".to_string()
            } else {
                names.join(" · ")
            };
            (name, pts)
        })
        .collect();
    Layout { x_axis, series }
}

fn stat(summary: &StudySummary, p: usize, metric: &str, field: &str) -> Option<f64> {
    summary.points[p].stats.get(metric)?.get(field)?.as_f64()
}

fn x_of(study: &Study, lay: &Layout, p: usize) -> f64 {
    match lay.x_axis {
        Some(a) => study.axes[a].values[study.points[p][a]][0]
            .as_f64()
            .unwrap_or(f64::NAN),
        None => p as f64,
    }
}

/// Series of the peak (over the x axis) of a metric's mean against the levels of axis `ea`,
/// one series per combination of the other axes.
fn effect_series(
    study: &Study,
    summary: &StudySummary,
    lay: &Layout,
    ea: usize,
    metric: &str,
) -> Vec<Series> {
    let mut groups: BTreeMap<Vec<usize>, BTreeMap<usize, f64>> = BTreeMap::new();
    for (p, lv) in study.points.iter().enumerate() {
        let Some(v) = stat(summary, p, metric, "mean") else {
            continue;
        };
        let key: Vec<usize> = lv
            .iter()
            .enumerate()
            .filter(|(a, _)| *a != ea && Some(*a) != lay.x_axis)
            .map(|(_, l)| *l)
            .collect();
        let e = groups
            .entry(key)
            .or_default()
            .entry(lv[ea])
            .or_insert(f64::NEG_INFINITY);
        *e = e.max(v);
    }
    groups
        .into_iter()
        .map(|(key, by_level)| {
            let names: Vec<String> = study
                .axes
                .iter()
                .enumerate()
                .filter(|(a, _)| *a != ea && Some(*a) != lay.x_axis)
                .zip(&key)
                .map(|((_, ax), &l)| ax.labels[l].clone())
                .collect();
            Series {
                name: if names.is_empty() {
                    "all".into()
                } else {
                    names.join(" · ")
                },
                x: by_level
                    .keys()
                    .map(|&l| study.axes[ea].values[l][0].as_f64().unwrap_or(f64::NAN))
                    .collect(),
                y: by_level.values().copied().collect(),
                lo: None,
                hi: None,
            }
        })
        .collect()
}

/// Contiguous x ranges (as text) of the points where `ok` holds.
fn ranges_text(xs: &[(f64, bool)]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut start: Option<f64> = None;
    let mut last = f64::NAN;
    for &(x, ok) in xs {
        match (ok, start) {
            (true, None) => start = Some(x),
            (false, Some(s)) => {
                out.push(if s == last {
                    sig4(s)
                } else {
                    format!("{}–{}", sig4(s), sig4(last))
                });
                start = None;
            }
            _ => {}
        }
        last = x;
    }
    if let Some(s) = start {
        out.push(if s == last {
            sig4(s)
        } else {
            format!("{}–{}", sig4(s), sig4(last))
        });
    }
    if out.is_empty() {
        "none".into()
    } else if out.len() == 1 && xs.iter().all(|x| x.1) {
        format!("all ({})", out[0])
    } else {
        out.join(", ")
    }
}

/// Critical speeds d·f₁/k of the study when every grid point has the same (a grid over the
/// bridge or the train has none common to all).
fn critical_speeds(study: &Study) -> Vec<f64> {
    let mut common: Option<Vec<f64>> = None;
    for p in 0..study.points.len() {
        let Ok(params) = study.point_params_resolved(p) else {
            return vec![];
        };
        let v = tbi_solver::critical_speeds_m_s(&params);
        match &common {
            None => common = Some(v),
            Some(c) if *c == v => {}
            Some(_) => return vec![],
        }
    }
    common.unwrap_or_default()
}

/// The human name of a study axis, with its unit (the axis name itself when it is not a known
/// parameter path, e.g. a name the study gave).
pub fn x_label(xname: &str) -> String {
    let known = match xname {
        "speed_m_s" => "train speed v [m/s]",
        "track.defects.first_m" => "defect position B [m]",
        "track.defects.depth_m" => "defect depth ζ [m]",
        "track.defects.length_m" => "defect length η [m]",
        "track.defects.spacing_m" => "defect spacing A [m]",
        "track.random" => "track",
        "track.random.class" => "FRA class",
        "track.random.amplitude" => "amplitude convention",
        "bridge.mass_per_length_kg_m" => "bridge mass per length [kg/m]",
        "bridge.modes" => "bridge modes",
        "bridge.damping_ratio" => "bridge damping ratio ξ [-]",
        "bridge.span_m" => "span L [m]",
        "bridge.first_frequency_hz" => "first bridge frequency f₁ [Hz]",
        "vehicle.cars" => "cars",
        "vehicle.gap_m" => "gap between cars [m]",
        "solver.dt_s" => "time step Δt [s]",
        _ => return xname.to_string(),
    };
    known.to_string()
}

/// The figures of the metrics against the x axis, one per plotted metric of the registry.
fn metric_figures(
    study: &Study,
    summary: &StudySummary,
    lay: &Layout,
    xlabel: &str,
    vlines: &[(f64, String)],
) -> anyhow::Result<Vec<(String, String, String)>> {
    let mut out = Vec::new();
    if lay.x_axis.is_none() {
        return Ok(out);
    }
    for mp in METRICS.iter().filter(|m| m.plotted) {
        let series: Vec<Series> = lay
            .series
            .iter()
            .map(|(name, pts)| {
                let pts: Vec<usize> = pts
                    .iter()
                    .copied()
                    .filter(|&p| stat(summary, p, mp.name, "mean").is_some())
                    .collect();
                let get = |f: &str| -> Vec<f64> {
                    pts.iter()
                        .map(|&p| {
                            stat(summary, p, mp.name, f).unwrap_or(f64::NAN) * mp.display_scale
                        })
                        .collect()
                };
                Series {
                    name: name.clone(),
                    x: pts.iter().map(|&p| x_of(study, lay, p)).collect(),
                    y: get("mean"),
                    lo: Some(get("p05")),
                    hi: Some(get("p95")),
                }
            })
            .filter(|s| !s.x.is_empty())
            .collect();
        if series.is_empty() {
            continue;
        }
        let limits: Vec<(f64, String)> = mp
            .limits
            .iter()
            .map(|l| (l.value * mp.display_scale, l.label.to_string()))
            .collect();
        let vl = if mp.critical_speed_lines {
            vlines.to_vec()
        } else {
            vec![]
        };
        let svg = plot_svg(mp.title, xlabel, &mp.axis_label(), &series, &limits, &vl)?;
        out.push((mp.title.to_string(), mp.name.to_string(), svg));
    }
    Ok(out)
}

/// Most curves of the DAF-per-span figure.
const MAX_SPAN_CURVES: usize = 24;

/// Bridges of several spans: the DAF of every span against the x axis (mean over the samples),
/// one curve per series and span, read from the records.
fn span_daf_figure(
    study: &Study,
    lay: &Layout,
    records: &[&Path],
    xlabel: &str,
    vlines: &[(f64, String)],
) -> anyhow::Result<Option<(String, String, String)>> {
    if lay.x_axis.is_none() {
        return Ok(None);
    }
    let key_point: BTreeMap<&str, usize> = study
        .jobs
        .iter()
        .map(|j| (j.key.as_str(), j.point))
        .collect();
    // point → span → (sum, count) of the DAF
    let mut acc: BTreeMap<usize, Vec<(f64, usize)>> = BTreeMap::new();
    for f in records {
        records::for_each(f, |r| {
            if let (Some(&p), Status::Ok, Some(sm)) =
                (key_point.get(r.key.as_str()), r.status, r.summary.as_ref())
            {
                if sm.spans.len() > 1 {
                    let v = acc.entry(p).or_default();
                    v.resize(v.len().max(sm.spans.len()), (0.0, 0));
                    for (i, sp) in sm.spans.iter().enumerate() {
                        if sp.daf.is_finite() {
                            v[i].0 += sp.daf;
                            v[i].1 += 1;
                        }
                    }
                }
            }
        })?;
    }
    if acc.is_empty() {
        return Ok(None);
    }
    let mut series = Vec::new();
    for (name, pts) in &lay.series {
        let spans = pts
            .iter()
            .filter_map(|p| acc.get(p).map(Vec::len))
            .max()
            .unwrap_or(0);
        for i in 0..spans {
            let (x, y): (Vec<f64>, Vec<f64>) = pts
                .iter()
                .filter_map(|p| {
                    let (sum, n) = *acc.get(p)?.get(i)?;
                    (n > 0).then(|| (x_of(study, lay, *p), sum / n as f64))
                })
                .unzip();
            if !x.is_empty() {
                series.push(Series {
                    name: if name == "all" {
                        format!("span {}", i + 1)
                    } else {
                        format!("{name} · span {}", i + 1)
                    },
                    x,
                    y,
                    lo: None,
                    hi: None,
                });
            }
        }
    }
    series.truncate(MAX_SPAN_CURVES);
    let title = "DAF of each span";
    let svg = plot_svg(title, xlabel, "DAF [-]", &series, &[], vlines)?;
    Ok(Some((title.to_string(), "daf_per_span".to_string(), svg)))
}

/// Effect of the defect position B or depth ζ when they are axes but not the x axis: per
/// series, the peak over the x axis of the mean, against B or ζ.
fn effect_figures(
    study: &Study,
    summary: &StudySummary,
    lay: &Layout,
    xname: &str,
) -> anyhow::Result<Vec<(String, String, String)>> {
    let mut out = Vec::new();
    for (path, what) in [
        ("track.defects.first_m", "defect position B [m]"),
        ("track.defects.depth_m", "defect depth ζ [m]"),
    ] {
        let Some(ea) = study
            .axes
            .iter()
            .position(|a| a.paths.len() == 1 && a.paths[0] == path && a.len() > 1)
        else {
            continue;
        };
        if Some(ea) == lay.x_axis {
            continue;
        }
        for name in ["max_car_body_accel_m_s2", "daf"] {
            let m = metrics::metric(name).expect("a registered metric");
            let series = effect_series(study, summary, lay, ea, m.name);
            if series.is_empty() {
                continue;
            }
            let t = format!(
                "{} against the {what} (peak over {})",
                m.title,
                x_label(xname)
            );
            // the first two limits (SNCF, EN 1990 very good for the car body)
            let limits: Vec<(f64, String)> = m
                .limits
                .iter()
                .take(2)
                .map(|l| (l.value * m.display_scale, l.label.to_string()))
                .collect();
            let svg = plot_svg(&t, what, &m.axis_label(), &series, &limits, &[])?;
            let stem = format!(
                "effect_{}_{}",
                path.rsplit('.').next().unwrap_or(path),
                m.name
            );
            out.push((t, stem, svg));
        }
    }
    Ok(out)
}

/// Build the report of a study as a document (its figures with their SVG; nothing written).
pub fn build_report(
    study: &Study,
    summary: &StudySummary,
    dir: &ResultsDir,
    records: &[&Path],
) -> anyhow::Result<Document> {
    let lay = layout(study);
    let xname = lay
        .x_axis
        .map(|a| study.axes[a].name.clone())
        .unwrap_or_else(|| "grid point".into());
    let xlabel = x_label(&xname);
    let vcr = critical_speeds(study);
    let vlines: Vec<(f64, String)> = if xname == "speed_m_s" {
        vcr.iter()
            .enumerate()
            .map(|(k, v)| (*v, format!("v_cr,{} = {:.1}", k + 1, v)))
            .collect()
    } else {
        vec![]
    };
    let mut doc = Document::new(study.spec.name.clone());
    if !study.spec.description.is_empty() {
        doc.text(study.spec.description.clone());
    }
    doc.text(format!(
        "tbi {} · study hash {} · {} grid points · {} jobs: {} ok, {} failed, {} missing · seed {} · samples per sampled grid point: {}",
        env!("CARGO_PKG_VERSION"),
        &summary.study_hash[..16],
        summary.points.len(),
        summary.jobs,
        summary.jobs_ok,
        summary.jobs_failed,
        summary.jobs_missing,
        study.spec.seed,
        study.spec.samples
    ));
    if !study.spec.assumptions.is_empty() {
        doc.heading("Assumptions");
        doc.list(study.spec.assumptions.clone());
    }
    if !vcr.is_empty() {
        let v: Vec<String> = vcr.iter().map(|v| format!("{v:.2}")).collect();
        doc.paragraph(vec![
            Inline::Text("Critical speeds v".into()),
            Inline::Sub("cr,k".into()),
            Inline::Text(" = d·f".into()),
            Inline::Sub("1".into()),
            Inline::Text(format!("/k (k = 1…4): {} m/s.", v.join(", "))),
        ]);
    }
    doc.text("Plots show the mean over the Monte Carlo samples with the p05–p95 band; comfort limits dashed.");

    let mut figures = metric_figures(study, summary, &lay, &xlabel, &vlines)?;
    figures.extend(span_daf_figure(study, &lay, records, &xlabel, &vlines)?);
    figures.extend(effect_figures(study, summary, &lay, &xname)?);
    figures.extend(history_figures(study, dir)?);
    figures.extend(sobol_figures(study, summary)?);
    for (title, stem, svg) in figures {
        doc.figure(title, dir.plot_relative(&stem), svg);
    }

    for t in [
        table_peaks(study, summary, &lay, &xname),
        table_comfort(study, summary, &lay, &xname),
        table_convergence(study, summary, &lay, records)?,
        table_envelope(study, summary),
        table_adaptive(study, summary),
        table_characteristic(study, summary),
        table_spearman(study, summary),
        table_sobol(study, summary),
        // every grid point, up to a size a reader scrolls through (summary.csv has them all)
        (summary.points.len() <= MAX_POINTS_TABLE).then(|| table_points(study, summary)),
    ]
    .into_iter()
    .flatten()
    {
        doc.table(t);
    }
    Ok(doc)
}

/// Write report.html, report.md and plots/*.svg into `dir`.
pub fn write_report(
    study: &Study,
    summary: &StudySummary,
    dir: &ResultsDir,
    records: &[&Path],
) -> anyhow::Result<()> {
    let doc = build_report(study, summary, dir, records)?;
    let plots_dir = dir.plots();
    std::fs::create_dir_all(&plots_dir)
        .with_context(|| format!("cannot create {}", plots_dir.display()))?;
    for b in &doc.blocks {
        if let doc::Block::Figure { file, svg, .. } = b {
            write_atomic(&dir.root().join(file), svg.as_bytes())?;
        }
    }
    write_atomic(&dir.report_md(), doc::to_markdown(&doc).as_bytes())?;
    write_atomic(&dir.report_html(), doc::to_xhtml(&doc).as_bytes())?;
    Ok(())
}

fn table_peaks(study: &Study, s: &StudySummary, lay: &Layout, xname: &str) -> Option<Table> {
    lay.x_axis?;
    let mut rows = Vec::new();
    for (name, pts) in &lay.series {
        let best = pts
            .iter()
            .filter_map(|&p| stat(s, p, "daf", "mean").map(|v| (p, v)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let body = pts
            .iter()
            .filter_map(|&p| stat(s, p, "max_car_body_accel_m_s2", "mean").map(|v| (p, v)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let (Some((p, d)), Some((pb, b))) = (best, body) {
            rows.push(vec![
                name.clone(),
                sig4(d),
                sig4(x_of(study, lay, p)),
                sig4(stat(s, p, "daf", "p95").unwrap_or(f64::NAN)),
                sig4(b),
                sig4(x_of(study, lay, pb)),
            ]);
        }
    }
    Some(Table {
        title: "Peaks per series".into(),
        note: "Mean over samples; p95 of the DAF at the peak.".into(),
        head: vec![
            "series".into(),
            "peak DAF (mean)".into(),
            format!("at {}", x_label(xname)),
            "DAF p95 there".into(),
            "peak car-body accel (mean) [m/s²]".into(),
            format!("at {}", x_label(xname)),
        ],
        rows,
        left_cols: 1,
    })
}

/// The comfort and deck limits of the registry's acceleration metrics, as (metric, header,
/// limit in the metric's SI unit).
fn comfort_limits() -> Vec<(&'static str, String, f64)> {
    ["max_car_body_accel_m_s2", "max_deck_accel_en1990_m_s2"]
        .iter()
        .filter_map(|n| metrics::metric(n))
        .flat_map(|m| {
            let what = if m.name.contains("deck") {
                "deck"
            } else {
                "body"
            };
            m.limits
                .iter()
                .map(move |l| (m.name, format!("{what} ≤ {}", l.label), l.value))
        })
        .collect()
}

fn table_comfort(study: &Study, s: &StudySummary, lay: &Layout, xname: &str) -> Option<Table> {
    lay.x_axis?;
    let limits = comfort_limits();
    let mut rows = Vec::new();
    for (name, pts) in &lay.series {
        let mut r = vec![name.clone()];
        for (m, _, lim) in &limits {
            let xs: Vec<(f64, bool)> = pts
                .iter()
                .filter_map(|&p| stat(s, p, m, "p95").map(|v| (x_of(study, lay, p), v <= *lim)))
                .collect();
            r.push(ranges_text(&xs));
        }
        rows.push(r);
    }
    let mut head = vec!["series".to_string()];
    head.extend(limits.iter().map(|l| l.1.clone()));
    Some(Table {
        title: format!("Where each comfort level is met ({})", x_label(xname)),
        note: "A grid point meets a level when the p95 over the samples of its peak acceleration is within the limit.".into(),
        head,
        rows,
        left_cols: 1,
    })
}

/// The envelope: each metric's worst value over the study, the job and the time and place.
fn table_envelope(study: &Study, s: &StudySummary) -> Option<Table> {
    let rows: Vec<Vec<String>> = s
        .envelope
        .iter()
        .filter_map(|e| {
            let m = metrics::metric(&e.metric)?;
            Some(vec![
                format!("{} ({})", m.title, e.worst),
                if m.display_unit == "-" {
                    sig4(e.value * m.display_scale)
                } else {
                    format!("{} {}", sig4(e.value * m.display_scale), m.display_unit)
                },
                study.point_text(e.point),
                e.sample.to_string(),
                e.time_s.map_or("–".into(), |t| format!("{t:.4} s")),
                e.place.clone().unwrap_or_else(|| "–".into()),
            ])
        })
        .collect();
    (!rows.is_empty()).then(|| Table {
        title: "Envelope of the study".into(),
        note: "For each metric the worst value over every job, the grid point and sample it comes from, and, within that passage, the time (t = 0: first axle on the bridge) and the place.".into(),
        head: ["metric", "worst", "grid point", "sample", "time", "where"]
            .map(String::from)
            .to_vec(),
        rows,
        left_cols: 1,
    })
}

fn table_convergence(
    study: &Study,
    s: &StudySummary,
    lay: &Layout,
    records: &[&Path],
) -> anyhow::Result<Option<Table>> {
    if study.spec.samples.most() < 2 || !(0..study.points.len()).any(|p| study.point_sampled(p)) {
        return Ok(None);
    }
    // per series: the random point with the largest mean DAF
    let mut chosen: BTreeMap<usize, String> = BTreeMap::new();
    for (name, pts) in &lay.series {
        if let Some((p, _)) = pts
            .iter()
            .filter(|&&p| study.point_sampled(p))
            .filter_map(|&p| stat(s, p, "daf", "mean").map(|v| (p, v)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
        {
            chosen.insert(p, name.clone());
        }
    }
    let key_point: BTreeMap<&str, usize> = study
        .jobs
        .iter()
        .filter(|j| chosen.contains_key(&j.point))
        .map(|j| (j.key.as_str(), j.point))
        .collect();
    let mut vals: BTreeMap<usize, BTreeMap<u64, (f64, f64)>> = BTreeMap::new();
    for f in records {
        records::for_each(f, |r| {
            if let (Some(&p), Status::Ok, Some(sm)) =
                (key_point.get(r.key.as_str()), r.status, r.summary.as_ref())
            {
                vals.entry(p)
                    .or_default()
                    .entry(r.sample)
                    .or_insert((sm.daf, sm.max_car_body_accel_m_s2));
            }
        })?;
    }
    let mut rows = Vec::new();
    for (p, name) in &chosen {
        let Some(v) = vals.get(p) else { continue };
        let all: Vec<(f64, f64)> = v.values().copied().collect();
        let mut k = 2;
        let mut ks = Vec::new();
        while k < all.len() {
            ks.push(k);
            k *= 2;
        }
        ks.push(all.len());
        for k in ks {
            let d: Vec<f64> = all[..k].iter().map(|x| x.0).collect();
            let b: Vec<f64> = all[..k].iter().map(|x| x.1).collect();
            if let (Some(sd), Some(sb)) = (stats(&d), stats(&b)) {
                let hw = |st: crate::analysis::stats::Stats| {
                    st.ci95_high.map_or(f64::NAN, |h| h - st.mean)
                };
                rows.push(vec![
                    name.clone(),
                    study.point_text(*p),
                    k.to_string(),
                    sig4(sd.mean),
                    sig4(hw(sd)),
                    sig4(sb.mean),
                    sig4(hw(sb)),
                ]);
            }
        }
    }
    Ok(Some(Table {
        title: "Monte Carlo convergence".into(),
        note: "Mean and 95 % confidence half-width using the first k samples, at each series' peak-DAF grid point.".into(),
        head: vec![
            "series".into(),
            "grid point".into(),
            "k".into(),
            "DAF mean".into(),
            "DAF CI half-width".into(),
            "body accel mean [m/s²]".into(),
            "body accel CI half-width".into(),
        ],
        rows,
        left_cols: 2,
    }))
}

/// The metrics of the per-point table (registry order).
/// The metrics of the characteristic-value and sensitivity tables.
const KEY_METRICS: [&str; 2] = ["daf", "max_car_body_accel_m_s2"];

fn metric_label(name: &str) -> String {
    METRICS
        .iter()
        .find(|m| m.name == name)
        .map_or(name.to_string(), |m| m.axis_label())
}

/// The sampled grid points a table shows (up to [`MAX_POINTS_TABLE`]).
fn point_rows(study: &Study, s: &StudySummary) -> impl Iterator<Item = usize> {
    (0..s.points.len())
        .filter(|&p| study.point_sampled(p))
        .take(MAX_POINTS_TABLE)
        .collect::<Vec<_>>()
        .into_iter()
}

/// Adaptive samples: the samples each point used and the half-widths reached.
fn table_adaptive(study: &Study, s: &StudySummary) -> Option<Table> {
    let crate::study::Samples::Adaptive(a) = &study.spec.samples else {
        return None;
    };
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(study.axes.iter().map(|a| x_label(&a.name)));
    head.extend(["n", "state"].map(String::from));
    for t in &a.until {
        head.push(format!("{} ±95 %", metric_label(&t.metric)));
        head.push("target".into());
    }
    let rows = point_rows(study, s)
        .filter_map(|p| {
            let pt = &s.points[p];
            let ad = pt.adaptive.as_ref()?;
            let mut r = vec![p.to_string()];
            r.extend(pt.labels.iter().cloned());
            r.push(ad.samples.to_string());
            r.push(ad.state.to_string());
            for t in &ad.targets {
                r.push(t.half_width.map_or("–".into(), sig4));
                r.push(t.target_half_width.map_or("–".into(), sig4));
            }
            Some(r)
        })
        .collect();
    Some(Table {
        title: "Adaptive samples".into(),
        note: format!(
            "Rounds of {} after {} samples, at most {}, until every Student-t 95 % half-width of the mean is within its target; state: met, max (stopped at the most samples) or running.",
            a.batch, a.min, a.max
        ),
        head,
        rows,
        left_cols: 1 + study.axes.len(),
    })
}

/// Characteristic values: the distribution-free bound and the Gumbel fractiles.
fn table_characteristic(study: &Study, s: &StudySummary) -> Option<Table> {
    if study.spec.samples.most() < 3 || !(0..s.points.len()).any(|p| study.point_sampled(p)) {
        return None;
    }
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(study.axes.iter().map(|a| x_label(&a.name)));
    head.push("n".into());
    for m in KEY_METRICS {
        let l = metric_label(m);
        head.extend([
            format!("{l} p95"),
            "upper bound".into(),
            "Gumbel p95".into(),
            "Gumbel p99".into(),
            "KS D".into(),
        ]);
    }
    let fmt = |v: Option<f64>| v.map_or("–".to_string(), sig4);
    let rows = point_rows(study, s)
        .map(|p| {
            let pt = &s.points[p];
            let mut r = vec![p.to_string()];
            r.extend(pt.labels.iter().cloned());
            r.push(pt.n_ok.to_string());
            for m in KEY_METRICS {
                for f in [
                    "p95",
                    "p95_upper95",
                    "gumbel_p95",
                    "gumbel_p99",
                    "gumbel_ks_d",
                ] {
                    r.push(fmt(stat(s, p, m, f)));
                }
            }
            r
        })
        .collect();
    Some(Table {
        title: "Characteristic values".into(),
        note: "The characteristic (95 %) value used is the distribution-free upper bound of the 95 % fractile at 95 % confidence (an order statistic; it needs at least 59 samples, – below). Below 59 samples, or to extrapolate to the 99 % fractile, the Gumbel (EV1) maximum-likelihood fit is shown, with its Kolmogorov–Smirnov distance D from the samples as the figure of fit (the probability-plot correlation is in summary.json). p95 is the empirical fractile.".into(),
        head,
        rows,
        left_cols: 1 + study.axes.len(),
    })
}

/// Spearman rank correlations of the key metrics with the random parameters.
fn table_spearman(study: &Study, s: &StudySummary) -> Option<Table> {
    let params = &study.spec.random_parameters;
    if params.is_empty() {
        return None;
    }
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(study.axes.iter().map(|a| x_label(&a.name)));
    for m in KEY_METRICS {
        for r in params {
            head.push(format!("ρ({}, {})", metric_label(m), r.path));
        }
        head.push(format!("{} dominant", metric_label(m)));
    }
    let rows = point_rows(study, s)
        .map(|p| {
            let pt = &s.points[p];
            let mut row = vec![p.to_string()];
            row.extend(pt.labels.iter().cloned());
            for m in KEY_METRICS {
                let rho: Vec<Option<f64>> = params
                    .iter()
                    .map(|r| {
                        pt.spearman
                            .as_ref()
                            .and_then(|sp| sp.get(m))
                            .and_then(|v| v.get(&r.path))
                            .and_then(|v| v.as_f64())
                    })
                    .collect();
                row.extend(
                    rho.iter()
                        .map(|v| v.map_or("–".into(), |x| format!("{x:.3}"))),
                );
                let dom = rho
                    .iter()
                    .enumerate()
                    .filter_map(|(k, v)| v.map(|x| (k, x.abs())))
                    .max_by(|a, b| a.1.total_cmp(&b.1));
                row.push(dom.map_or("–".into(), |(k, _)| params[k].path.clone()));
            }
            row
        })
        .collect();
    Some(Table {
        title: "Sensitivity to the random parameters".into(),
        note: "Spearman rank correlation ρ of each metric with each random parameter over the samples of a point (all metrics in summary.json); dominant: the largest |ρ|. The roughness of a sample is independent of its parameters and acts as noise.".into(),
        head,
        rows,
        left_cols: 1 + study.axes.len(),
    })
}

/// The Sobol index `which` (`first`/`total`) of a metric and parameter at a point: (value,
/// low, high).
fn sobol_index(
    pt: &crate::analysis::stats::PointSummary,
    metric: &str,
    path: &str,
    which: &str,
) -> Option<(f64, f64, f64)> {
    let ix = pt
        .sobol
        .as_ref()?
        .get(metric)?
        .get("indices")?
        .get(path)?
        .get(which)?;
    let f = |k: &str| ix.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    Some((f("value"), f("ci95_low"), f("ci95_high")))
}

/// Sobol indices (Saltelli design): first-order and total per parameter, with intervals.
fn table_sobol(study: &Study, s: &StudySummary) -> Option<Table> {
    if study.spec.design != crate::study::design::Design::Saltelli {
        return None;
    }
    let params = &study.spec.random_parameters;
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(study.axes.iter().map(|a| x_label(&a.name)));
    head.extend(
        [
            "metric",
            "parameter",
            "rows",
            "S first order [95 %]",
            "S total [95 %]",
        ]
        .map(String::from),
    );
    let fmt = |x: Option<(f64, f64, f64)>| {
        x.map_or("–".into(), |(v, l, h)| format!("{v:.3} [{l:.3}, {h:.3}]"))
    };
    let mut rows = Vec::new();
    for p in point_rows(study, s) {
        let pt = &s.points[p];
        for m in KEY_METRICS {
            let used = pt
                .sobol
                .as_ref()
                .and_then(|x| x.get(m))
                .and_then(|x| x.get("rows"))
                .and_then(|x| x.as_u64())
                .unwrap_or(0);
            for r in params {
                let mut row = vec![p.to_string()];
                row.extend(pt.labels.iter().cloned());
                row.push(metric_label(m));
                row.push(r.path.clone());
                row.push(used.to_string());
                row.push(fmt(sobol_index(pt, m, &r.path, "first")));
                row.push(fmt(sobol_index(pt, m, &r.path, "total")));
                rows.push(row);
            }
        }
    }
    Some(Table {
        title: "Sobol indices".into(),
        note: "First-order (Saltelli 2010) and total (Jansen) Sobol indices from the Saltelli design, with 95 % bootstrap intervals (1000 resamplings of the rows). The roughness of a row is held fixed within it: the total index is that of the parameter with the roughness among the other inputs; the first-order index includes the parameter's interaction with the roughness; 1 − Σ total bounds from below the share of the roughness alone.".into(),
        head,
        rows,
        left_cols: 3 + study.axes.len(),
    })
}

/// Bar plots of the Sobol indices of the key metrics, one per metric at the first sampled
/// point of each series (all points' indices are in summary.json).
fn sobol_figures(study: &Study, s: &StudySummary) -> anyhow::Result<Vec<(String, String, String)>> {
    if study.spec.design != crate::study::design::Design::Saltelli {
        return Ok(Vec::new());
    }
    let params = &study.spec.random_parameters;
    let cats: Vec<String> = params.iter().map(|r| r.path.clone()).collect();
    let mut out = Vec::new();
    for p in point_rows(study, s).take(4) {
        let pt = &s.points[p];
        for m in KEY_METRICS {
            let group = |which: &str, name: &str| {
                let v: Vec<(f64, f64, f64)> = params
                    .iter()
                    .map(|r| {
                        sobol_index(pt, m, &r.path, which).unwrap_or((f64::NAN, f64::NAN, f64::NAN))
                    })
                    .collect();
                plot::Bars {
                    name: name.into(),
                    y: v.iter().map(|x| x.0).collect(),
                    lo: v.iter().map(|x| x.1).collect(),
                    hi: v.iter().map(|x| x.2).collect(),
                }
            };
            let title = format!(
                "Sobol indices of {} at {}",
                metric_label(m),
                study.point_text(p)
            );
            let svg = plot::bars_svg(
                &title,
                "Sobol index [-]",
                &cats,
                &[group("first", "first order"), group("total", "total")],
            )?;
            out.push((title, format!("sobol_{m}_{p}"), svg));
        }
    }
    Ok(out)
}

fn point_table_metrics() -> impl Iterator<Item = &'static metrics::Metric> {
    METRICS.iter().filter(|m| m.tabulated)
}

fn table_points(study: &Study, s: &StudySummary) -> Table {
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(study.axes.iter().map(|a| x_label(&a.name)));
    head.extend(["n ok", "n failed"].map(String::from));
    head.extend(point_table_metrics().map(|m| format!("{} mean", m.axis_label())));
    let rows: Vec<Vec<String>> = s
        .points
        .iter()
        .map(|p| {
            let mut r = vec![p.index.to_string()];
            r.extend(p.labels.iter().cloned());
            r.push(p.n_ok.to_string());
            r.push(p.n_failed.to_string());
            for m in point_table_metrics() {
                r.push(
                    stat(s, p.index, m.name, "mean")
                        .map_or("–".into(), |v| sig4(v * m.display_scale)),
                );
            }
            r
        })
        .collect();
    Table {
        title: "All grid points".into(),
        note:
            "Means over the samples, 4 significant digits; the full statistics are in summary.csv."
                .into(),
        head,
        rows,
        left_cols: 1 + study.axes.len(),
    }
}

/// Plots of the kept time histories: one figure per quantity, the kept jobs overlaid.
fn history_figures(
    study: &Study,
    dir: &ResultsDir,
) -> anyhow::Result<Vec<(String, String, String)>> {
    let kept: Vec<&crate::study::Job> = study
        .jobs
        .iter()
        .filter(|j| j.keep_history && dir.history(&j.key).exists())
        .collect();
    if kept.is_empty() {
        return Ok(vec![]);
    }
    let quantities: [(&str, &str, &str, f64); 5] = [
        (
            "midspan_deflection_m",
            "Mid-span deflection",
            "deflection [mm]",
            1e3,
        ),
        (
            "car1_z_m",
            "Car 1 body vertical displacement",
            "displacement [mm]",
            1e3,
        ),
        (
            "car1_accel_m_s2",
            "Car 1 body vertical acceleration",
            "acceleration [m/s²]",
            1.0,
        ),
        ("car1_pitch_rad", "Car 1 body pitch", "pitch [mrad]", 1e3),
        (
            "car1_pitch_accel_rad_s2",
            "Car 1 body pitch acceleration",
            "pitch acceleration [rad/s²]",
            1.0,
        ),
    ];
    let mut data: Vec<(String, BTreeMap<String, Vec<f64>>)> = Vec::new();
    for j in kept.iter().take(8) {
        let path = dir.history(&j.key);
        let mut rdr = csv::Reader::from_path(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let head: Vec<String> = rdr.headers()?.iter().map(String::from).collect();
        let mut cols: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        let step = 1.max(rdr_len_hint(&path) / 4000);
        for (i, rec) in rdr.records().enumerate() {
            if i % step != 0 {
                continue;
            }
            let rec = rec?;
            for (h, v) in head.iter().zip(rec.iter()) {
                cols.entry(h.clone())
                    .or_default()
                    .push(v.parse().unwrap_or(f64::NAN));
            }
        }
        let mut label = study.point_text(j.point);
        if j.seed.is_some() {
            label.push_str(&format!(", sample {}", j.sample));
        }
        data.push((label, cols));
    }
    let mut out = Vec::new();
    for (col, title, unit, scale) in quantities {
        let series: Vec<Series> = data
            .iter()
            .filter_map(|(label, cols)| {
                let t = cols.get("t_s")?;
                let y = cols.get(col)?;
                Some(Series {
                    name: label.clone(),
                    x: t.clone(),
                    y: y.iter().map(|v| v * scale).collect(),
                    lo: None,
                    hi: None,
                })
            })
            .collect();
        if series.is_empty() {
            continue;
        }
        let svg = plot_svg(
            title,
            "time t [s] (0: first axle on the bridge)",
            unit,
            &series,
            &[],
            &[],
        )?;
        out.push((
            format!("{title} (time history)"),
            format!("history_{col}"),
            svg,
        ));
    }
    Ok(out)
}

fn rdr_len_hint(p: &Path) -> usize {
    std::fs::metadata(p)
        .map(|m| m.len() as usize / 200)
        .unwrap_or(0)
}
