//! Reports: `DIR/report.html` (self-contained, inline SVG, no network) and `DIR/report.md`
//! (plots in `DIR/plots/*.svg`), built from `summary.json`'s statistics, the job records (for
//! Monte Carlo convergence) and any kept time histories.
//!
//! The x axis of the plots is the study's speed axis when it has one (else the defect position
//! B, the depth ζ, the bridge mass, or the first numeric axis); every combination of the other
//! axes is a series (e.g. a track class), drawn as its mean with a p05–p95 band.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use plotters::prelude::*;
use serde_json::Value;

use crate::output::write_atomic;
use crate::runner::{for_each_record, Status};
use crate::stats::{stats, StudySummary};
use crate::study::Study;

/// Axes preferred as the x axis of plots, in order.
const X_PREFERENCE: &[&str] = &[
    "speed_m_s",
    "track.defects.first_m",
    "track.defects.depth_m",
    "bridge.mass_per_length_kg_m",
];

/// A comfort or safety limit drawn on a plot.
struct Limit {
    value: f64,
    label: &'static str,
}

struct MetricPlot {
    metric: &'static str,
    title: &'static str,
    unit: &'static str,
    limits: Vec<Limit>,
    scale: f64,
}

fn metric_plots() -> Vec<MetricPlot> {
    let l = |value, label| Limit { value, label };
    vec![
        MetricPlot {
            metric: "daf",
            title: "Dynamic amplification factor (mid-span deflection)",
            unit: "DAF [-]",
            limits: vec![],
            scale: 1.0,
        },
        MetricPlot {
            metric: "max_car_body_accel_m_s2",
            title: "Max car-body vertical acceleration",
            unit: "acceleration [m/s²]",
            limits: vec![
                l(0.49, "0.49 m/s² SNCF/THSR"),
                l(1.0, "1.0 EN 1990 very good"),
                l(1.3, "1.3 good"),
                l(2.0, "2.0 acceptable"),
            ],
            scale: 1.0,
        },
        MetricPlot {
            metric: "max_car_body_pitch_accel_rad_s2",
            title: "Max car-body pitch acceleration",
            unit: "pitch acceleration [rad/s²]",
            limits: vec![],
            scale: 1.0,
        },
        MetricPlot {
            metric: "max_deck_accel_en1990_m_s2",
            title: "Max deck acceleration (EN 1990 A2.4.4.2.1 band)",
            unit: "acceleration [m/s²]",
            limits: vec![l(3.5, "3.5 m/s² ballasted"), l(5.0, "5 m/s² ballastless")],
            scale: 1.0,
        },
        MetricPlot {
            metric: "max_midspan_deflection_m",
            title: "Max mid-span deflection",
            unit: "deflection [mm]",
            limits: vec![],
            scale: 1e3,
        },
        MetricPlot {
            metric: "sperling_wz",
            title: "Sperling ride index W_z (worst car, on the span)",
            unit: "W_z [-]",
            limits: vec![
                l(2.5, "2.5 excellent"),
                l(2.75, "2.75 good"),
                l(3.0, "3.0 acceptable"),
            ],
            scale: 1.0,
        },
        MetricPlot {
            metric: "iso2631_wk_rms_m_s2",
            title: "ISO 2631-1 W_k-weighted r.m.s. car-body acceleration (worst car)",
            unit: "a_wk r.m.s. [m/s²]",
            limits: vec![
                l(0.315, "0.315 not uncomfortable"),
                l(0.63, "0.63 a little uncomfortable"),
            ],
            scale: 1.0,
        },
    ]
}

/// Colour-blind-friendly categorical palette (Okabe–Ito, then tab10 tones).
const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(127, 127, 127),
];

/// One plotted line with an optional band.
pub struct Series {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub lo: Option<Vec<f64>>,
    pub hi: Option<Vec<f64>>,
}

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

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Draw a line plot as an SVG string.
pub fn plot_svg(
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    limits: &[(f64, String)],
    vlines: &[(f64, String)],
) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (860, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let xs = series.iter().flat_map(|s| s.x.iter().copied());
        let (mut x0, mut x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        if !x0.is_finite() {
            (x0, x1) = (0.0, 1.0);
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        let ys = series.iter().flat_map(|s| {
            s.y.iter()
                .chain(s.lo.iter().flatten())
                .chain(s.hi.iter().flatten())
                .copied()
                .filter(|v| v.is_finite())
        });
        let (mut y0, mut y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
        if !y0.is_finite() {
            (y0, y1) = (0.0, 1.0);
        }
        // show the first limit always, further ones when the data come within 60 % of them
        for (i, (v, _)) in limits.iter().enumerate() {
            if i == 0 || *v <= y1 / 0.6 {
                y1 = y1.max(*v * 1.05);
                y0 = y0.min(*v);
            }
        }
        let pad = 0.06 * (y1 - y0).max(1e-12);
        let (y0, y1) = (
            if y0 >= 0.0 {
                (y0 - pad).max(0.0)
            } else {
                y0 - pad
            },
            y1 + pad,
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .x_desc(xlabel)
            .y_desc(ylabel)
            .label_style(("sans-serif", 14))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        for (i, s) in series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()].to_rgba();
            if let (Some(lo), Some(hi)) = (&s.lo, &s.hi) {
                let mut pts: Vec<(f64, f64)> =
                    s.x.iter().copied().zip(hi.iter().copied()).collect();
                pts.extend(s.x.iter().copied().zip(lo.iter().copied()).rev());
                if lo.iter().zip(hi).any(|(a, b)| b > a) {
                    chart
                        .draw_series(std::iter::once(Polygon::new(pts, color.mix(0.18).filled())))
                        .map_err(|e| anyhow::anyhow!("{e}"))?;
                }
            }
            let line: Vec<(f64, f64)> = s.x.iter().copied().zip(s.y.iter().copied()).collect();
            chart
                .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
                .map_err(|e| anyhow::anyhow!("{e}"))?
                .label(s.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            if line.len() <= 60 {
                chart
                    .draw_series(line.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
            }
        }
        for (i, (v, label)) in limits.iter().enumerate() {
            if *v > y1 || *v < y0 {
                continue;
            }
            let style = RGBColor(200, 30, 30)
                .mix(0.85 - 0.15 * i as f64)
                .stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(vec![(x0, *v), (x1, *v)], 6, 4, style))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (x0 + 0.62 * (x1 - x0), *v + 0.012 * (y1 - y0)),
                    ("sans-serif", 12).into_font().color(&RGBColor(170, 20, 20)),
                )))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        for (v, label) in vlines {
            if *v < x0 || *v > x1 {
                continue;
            }
            let style = RGBColor(40, 40, 160).mix(0.7).stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(vec![(*v, y0), (*v, y1)], 4, 4, style))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (
                        if *v > x0 + 0.85 * (x1 - x0) {
                            *v - 0.14 * (x1 - x0)
                        } else {
                            *v + 0.005 * (x1 - x0)
                        },
                        y1 - 0.04 * (y1 - y0),
                    ),
                    ("sans-serif", 12).into_font().color(&RGBColor(40, 40, 160)),
                )))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(svg)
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

/// Critical speeds d·f₁/k of the study's first grid point.
fn critical_speeds(study: &Study) -> Vec<f64> {
    let Ok(case) = study.point_case(0) else {
        return vec![];
    };
    let f1 = tbi_solver::bridge::Bridge::from_spec(&case.bridge).first_frequency_hz();
    tbi_solver::vehicle::Train::from_spec(&case.vehicle)
        .period_m
        .map(|d| (1..=4).map(|k| d * f1 / k as f64).collect())
        .unwrap_or_default()
}

/// Write report.html, report.md and plots/*.svg into `dir`.
pub fn write_report(
    study: &Study,
    summary: &StudySummary,
    dir: &Path,
    records: &[&Path],
) -> anyhow::Result<()> {
    let lay = layout(study);
    let plots_dir = dir.join("plots");
    std::fs::create_dir_all(&plots_dir)
        .with_context(|| format!("cannot create {}", plots_dir.display()))?;
    let xname = lay
        .x_axis
        .map(|a| study.axes[a].name.clone())
        .unwrap_or_else(|| "grid point".into());
    let xlabel = match xname.as_str() {
        "speed_m_s" => "train speed v [m/s]".to_string(),
        "track.defects.first_m" => "defect position B [m]".to_string(),
        "track.defects.depth_m" => "defect depth ζ [m]".to_string(),
        "bridge.mass_per_length_kg_m" => "bridge mass per length [kg/m]".to_string(),
        other => other.to_string(),
    };
    let vcr = critical_speeds(study);
    let vlines: Vec<(f64, String)> = if xname == "speed_m_s" {
        vcr.iter()
            .enumerate()
            .map(|(k, v)| (*v, format!("v_cr,{} = {:.1}", k + 1, v)))
            .collect()
    } else {
        vec![]
    };
    let mut md = String::new();
    let mut html = String::new();
    let _ = writeln!(md, "# {}\n", study.spec.name);
    if !study.spec.description.is_empty() {
        let _ = writeln!(md, "{}\n", study.spec.description);
    }
    let meta = format!(
        "tbi {} · study hash {} · {} grid points · {} jobs: {} ok, {} failed, {} missing · seed {} · {} samples per rough grid point",
        env!("CARGO_PKG_VERSION"),
        &summary.study_hash[..16],
        summary.points.len(),
        summary.jobs,
        summary.jobs_ok,
        summary.jobs_failed,
        summary.jobs_missing,
        study.spec.seed,
        study.spec.samples
    );
    let _ = writeln!(md, "{meta}\n");
    if !study.spec.assumptions.is_empty() {
        let _ = writeln!(md, "## Assumptions\n");
        for a in &study.spec.assumptions {
            let _ = writeln!(md, "- {a}");
        }
        md.push('\n');
    }
    if !vcr.is_empty() {
        let v: Vec<String> = vcr.iter().map(|v| format!("{v:.2}")).collect();
        let _ = writeln!(
            md,
            "Critical speeds v_cr,k = d·f₁/k (k = 1…4): {} m/s.\n",
            v.join(", ")
        );
    }
    let _ = writeln!(md, "Plots show the mean over the Monte Carlo samples with the p05–p95 band; comfort limits dashed.\n");

    // plots
    let mut figures: Vec<(String, String)> = Vec::new();
    if lay.x_axis.is_some() {
        for mp in metric_plots() {
            let series: Vec<Series> = lay
                .series
                .iter()
                .map(|(name, pts)| {
                    let pts: Vec<usize> = pts
                        .iter()
                        .copied()
                        .filter(|&p| stat(summary, p, mp.metric, "mean").is_some())
                        .collect();
                    let get = |f: &str| -> Vec<f64> {
                        pts.iter()
                            .map(|&p| stat(summary, p, mp.metric, f).unwrap_or(f64::NAN) * mp.scale)
                            .collect()
                    };
                    Series {
                        name: name.clone(),
                        x: pts.iter().map(|&p| x_of(study, &lay, p)).collect(),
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
                .map(|l| (l.value, l.label.to_string()))
                .collect();
            let vl = if mp.metric == "daf" || mp.metric == "max_midspan_deflection_m" {
                vlines.clone()
            } else {
                vec![]
            };
            let svg = plot_svg(mp.title, &xlabel, mp.unit, &series, &limits, &vl)?;
            let file = format!("{}.svg", mp.metric);
            write_atomic(&plots_dir.join(&file), svg.as_bytes())?;
            let _ = writeln!(md, "## {}\n\n![{}](plots/{})\n", mp.title, mp.title, file);
            figures.push((mp.title.to_string(), svg));
        }
    }
    // effect of the defect position B or depth ζ when they are axes but not the x axis:
    // per series, the peak over the x axis of the mean, against B or ζ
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
        for (metric, title, unit) in [
            (
                "max_car_body_accel_m_s2",
                "Max car-body vertical acceleration",
                "acceleration [m/s²]",
            ),
            ("daf", "DAF", "DAF [-]"),
        ] {
            let series = effect_series(study, summary, &lay, ea, metric);
            if series.is_empty() {
                continue;
            }
            let t = format!("{title} against the {what} (peak over {xname})");
            let limits: Vec<(f64, String)> = if metric == "daf" {
                vec![]
            } else {
                vec![
                    (0.49, "0.49 m/s² SNCF/THSR".into()),
                    (1.0, "1.0 EN 1990 very good".into()),
                ]
            };
            let svg = plot_svg(&t, what, unit, &series, &limits, &[])?;
            let file = format!(
                "effect_{}_{metric}.svg",
                path.rsplit('.').next().unwrap_or(path)
            );
            write_atomic(&plots_dir.join(&file), svg.as_bytes())?;
            let _ = writeln!(md, "## {t}\n\n![{t}](plots/{file})\n");
            figures.push((t, svg));
        }
    }
    // time histories
    let hist = history_figures(study, dir)?;
    for (title, file, svg) in &hist {
        write_atomic(&plots_dir.join(file), svg.as_bytes())?;
        let _ = writeln!(md, "## {title}\n\n![{title}](plots/{file})\n");
    }

    // tables
    let mut tables_md = String::new();
    let mut tables_html = String::new();
    table_peaks(
        study,
        summary,
        &lay,
        &xname,
        &mut tables_md,
        &mut tables_html,
    );
    table_comfort(
        study,
        summary,
        &lay,
        &xname,
        &mut tables_md,
        &mut tables_html,
    );
    table_convergence(
        study,
        summary,
        &lay,
        records,
        &mut tables_md,
        &mut tables_html,
    )?;
    table_points(study, summary, &mut tables_md, &mut tables_html);
    md.push_str(&tables_md);
    write_atomic(&dir.join("report.md"), md.as_bytes())?;

    // HTML (XHTML-compatible, so it parses as XML)
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>{}</title>\n<style>\nbody{{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}}\ntable{{border-collapse:collapse;margin:1em 0;font-size:0.9em}}\nth,td{{border:1px solid #bbb;padding:3px 8px;text-align:right}}\nth{{background:#eee}}\ntd.l,th.l{{text-align:left}}\nfigure{{margin:1.5em 0;page-break-inside:avoid}}\nsvg{{max-width:100%;height:auto}}\n@media print{{body{{max-width:none}}}}\n</style>\n</head>\n<body>\n",
        esc(&study.spec.name)
    );
    let _ = writeln!(html, "<h1>{}</h1>", esc(&study.spec.name));
    if !study.spec.description.is_empty() {
        let _ = writeln!(html, "<p>{}</p>", esc(&study.spec.description));
    }
    let _ = writeln!(html, "<p>{}</p>", esc(&meta));
    if !study.spec.assumptions.is_empty() {
        html.push_str("<h2>Assumptions</h2>\n<ul>\n");
        for a in &study.spec.assumptions {
            let _ = writeln!(html, "<li>{}</li>", esc(a));
        }
        html.push_str("</ul>\n");
    }
    if !vcr.is_empty() {
        let v: Vec<String> = vcr.iter().map(|v| format!("{v:.2}")).collect();
        let _ = writeln!(
            html,
            "<p>Critical speeds v<sub>cr,k</sub> = d·f<sub>1</sub>/k (k = 1…4): {} m/s.</p>",
            v.join(", ")
        );
    }
    html.push_str("<p>Plots show the mean over the Monte Carlo samples with the p05–p95 band; comfort limits dashed.</p>\n");
    for (title, svg) in figures
        .iter()
        .map(|(t, s)| (t, s))
        .chain(hist.iter().map(|(t, _, s)| (t, s)))
    {
        let _ = writeln!(
            html,
            "<figure>\n<figcaption><b>{}</b></figcaption>\n{}\n</figure>",
            esc(title),
            strip_xml_decl(svg)
        );
    }
    html.push_str(&tables_html);
    html.push_str("</body>\n</html>\n");
    write_atomic(&dir.join("report.html"), html.as_bytes())?;
    Ok(())
}

fn strip_xml_decl(svg: &str) -> &str {
    if svg.starts_with("<?xml") {
        svg.find("?>").map_or(svg, |i| svg[i + 2..].trim_start())
    } else {
        svg
    }
}

fn html_table(head: &[String], rows: &[Vec<String>], left_cols: usize) -> String {
    let mut h = String::from("<table>\n<tr>");
    for (i, c) in head.iter().enumerate() {
        let _ = write!(
            h,
            "<th{}>{}</th>",
            if i < left_cols { " class=\"l\"" } else { "" },
            esc(c)
        );
    }
    h.push_str("</tr>\n");
    for r in rows {
        h.push_str("<tr>");
        for (i, c) in r.iter().enumerate() {
            let _ = write!(
                h,
                "<td{}>{}</td>",
                if i < left_cols { " class=\"l\"" } else { "" },
                esc(c)
            );
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    h
}

fn md_table(head: &[String], rows: &[Vec<String>]) -> String {
    let mut m = format!(
        "| {} |\n|{}|\n",
        head.join(" | "),
        head.iter().map(|_| "---").collect::<Vec<_>>().join("|")
    );
    for r in rows {
        let _ = writeln!(m, "| {} |", r.join(" | "));
    }
    m.push('\n');
    m
}

fn emit(
    title: &str,
    note: &str,
    head: Vec<String>,
    rows: Vec<Vec<String>>,
    left: usize,
    md: &mut String,
    html: &mut String,
) {
    let _ = writeln!(md, "## {title}\n");
    if !note.is_empty() {
        let _ = writeln!(md, "{note}\n");
    }
    md.push_str(&md_table(&head, &rows));
    let _ = writeln!(html, "<h2>{}</h2>", esc(title));
    if !note.is_empty() {
        let _ = writeln!(html, "<p>{}</p>", esc(note));
    }
    html.push_str(&html_table(&head, &rows, left));
}

fn table_peaks(
    study: &Study,
    s: &StudySummary,
    lay: &Layout,
    xname: &str,
    md: &mut String,
    html: &mut String,
) {
    let Some(_) = lay.x_axis else { return };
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
    emit(
        "Peaks per series",
        "Mean over samples; p95 of the DAF at the peak.",
        vec![
            "series".into(),
            "peak DAF (mean)".into(),
            format!("at {xname}"),
            "DAF p95 there".into(),
            "peak car-body accel (mean) [m/s²]".into(),
            format!("at {xname}"),
        ],
        rows,
        1,
        md,
        html,
    );
}

fn table_comfort(
    study: &Study,
    s: &StudySummary,
    lay: &Layout,
    xname: &str,
    md: &mut String,
    html: &mut String,
) {
    let Some(_) = lay.x_axis else { return };
    let limits: [(&str, &str, f64); 6] = [
        ("max_car_body_accel_m_s2", "body ≤ 0.49 (SNCF)", 0.49),
        (
            "max_car_body_accel_m_s2",
            "body ≤ 1.0 (EN 1990 very good)",
            1.0,
        ),
        ("max_car_body_accel_m_s2", "body ≤ 1.3 (good)", 1.3),
        ("max_car_body_accel_m_s2", "body ≤ 2.0 (acceptable)", 2.0),
        ("max_deck_accel_en1990_m_s2", "deck ≤ 3.5 (ballasted)", 3.5),
        ("max_deck_accel_en1990_m_s2", "deck ≤ 5 (ballastless)", 5.0),
    ];
    let mut rows = Vec::new();
    for (name, pts) in &lay.series {
        let mut r = vec![name.clone()];
        for (m, _, lim) in limits {
            let xs: Vec<(f64, bool)> = pts
                .iter()
                .filter_map(|&p| stat(s, p, m, "p95").map(|v| (x_of(study, lay, p), v <= lim)))
                .collect();
            r.push(ranges_text(&xs));
        }
        rows.push(r);
    }
    let mut head = vec!["series".to_string()];
    head.extend(limits.iter().map(|l| l.1.to_string()));
    emit(
        &format!("Where each comfort level is met ({xname})"),
        "A grid point meets a level when the p95 over the samples of its peak acceleration is within the limit.",
        head,
        rows,
        1,
        md,
        html,
    );
}

fn table_convergence(
    study: &Study,
    s: &StudySummary,
    lay: &Layout,
    records: &[&Path],
    md: &mut String,
    html: &mut String,
) -> anyhow::Result<()> {
    if study.spec.samples < 2 || !study.point_random.iter().any(|r| *r) {
        return Ok(());
    }
    // per series: the random point with the largest mean DAF
    let mut chosen: BTreeMap<usize, String> = BTreeMap::new();
    for (name, pts) in &lay.series {
        if let Some((p, _)) = pts
            .iter()
            .filter(|&&p| study.point_random[p])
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
        for_each_record(f, |r| {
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
                let hw = |st: crate::stats::Stats| st.ci95_high.map_or(f64::NAN, |h| h - st.mean);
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
    emit(
        "Monte Carlo convergence",
        "Mean and 95 % confidence half-width using the first k samples, at each series' peak-DAF grid point.",
        vec![
            "series".into(),
            "grid point".into(),
            "k".into(),
            "DAF mean".into(),
            "DAF CI half-width".into(),
            "body accel mean [m/s²]".into(),
            "body accel CI half-width".into(),
        ],
        rows,
        2,
        md,
        html,
    );
    Ok(())
}

/// Columns of the per-point table: (metric, header).
pub const POINT_TABLE: &[(&str, &str)] = &[
    ("daf", "DAF mean"),
    ("max_midspan_deflection_m", "max deflection mean [m]"),
    ("max_car_body_accel_m_s2", "body accel mean [m/s²]"),
    (
        "max_car_body_pitch_accel_rad_s2",
        "pitch accel mean [rad/s²]",
    ),
    ("max_deck_accel_en1990_m_s2", "deck accel mean [m/s²]"),
    ("sperling_wz", "Sperling W_z mean"),
];

fn table_points(study: &Study, s: &StudySummary, md: &mut String, html: &mut String) {
    let mut head: Vec<String> = vec!["point".into()];
    head.extend(study.axes.iter().map(|a| a.name.clone()));
    head.extend(["n ok", "n failed"].map(String::from));
    head.extend(POINT_TABLE.iter().map(|(_, h)| h.to_string()));
    let rows: Vec<Vec<String>> = s
        .points
        .iter()
        .map(|p| {
            let mut r = vec![p.index.to_string()];
            r.extend(p.labels.iter().cloned());
            r.push(p.n_ok.to_string());
            r.push(p.n_failed.to_string());
            for (m, _) in POINT_TABLE {
                r.push(stat(s, p.index, m, "mean").map_or("–".into(), sig4));
            }
            r
        })
        .collect();
    emit(
        "All grid points",
        "Means over the samples, 4 significant digits; the full statistics are in summary.csv.",
        head,
        rows,
        1 + study.axes.len(),
        md,
        html,
    );
}

/// Plots of the kept time histories: one figure per quantity, the kept jobs overlaid.
fn history_figures(study: &Study, dir: &Path) -> anyhow::Result<Vec<(String, String, String)>> {
    let hdir = dir.join("histories");
    let kept: Vec<&crate::study::Job> = study
        .jobs
        .iter()
        .filter(|j| j.keep_history && hdir.join(format!("{}.csv", j.key)).exists())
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
        let mut rdr = csv::Reader::from_path(hdir.join(format!("{}.csv", j.key)))?;
        let head: Vec<String> = rdr.headers()?.iter().map(String::from).collect();
        let mut cols: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        let step = 1.max(rdr_len_hint(&hdir.join(format!("{}.csv", j.key))) / 4000);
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
            format!("history_{col}.svg"),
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

/// Values of the "All grid points" table as the report prints them, for tests.
pub fn point_table_values(s: &StudySummary) -> Vec<Vec<String>> {
    s.points
        .iter()
        .map(|p| {
            POINT_TABLE
                .iter()
                .map(|(m, _)| {
                    p.stats
                        .get(*m)
                        .and_then(|v| v.get("mean"))
                        .and_then(Value::as_f64)
                        .map_or("–".into(), sig4)
                })
                .collect()
        })
        .collect()
}
