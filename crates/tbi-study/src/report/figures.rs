//! The report's figures: metrics against x with their bands and limits, per-span DAF, effects, Sobol indices and kept histories.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;

use tbi_solver::metrics::{self, METRICS};

use crate::analysis::sobol::{Index, Indices};
use crate::analysis::stats::{MetricStats, StudySummary};
use crate::files::records::{self, Status};
use crate::files::results::ResultsDir;
use crate::report::plot::{plot_svg, Series};
use crate::study::Study;

use super::*;

/// Series of the peak (over the x axis) of a metric's mean against the levels of axis `ea`,
/// one series per combination of the other axes.
pub(crate) fn effect_series(
    study: &Study,
    summary: &StudySummary,
    lay: &Layout,
    ea: usize,
    metric: &str,
) -> Vec<Series> {
    let mut groups: BTreeMap<Vec<usize>, BTreeMap<usize, f64>> = BTreeMap::new();
    for p in 0..study.point_count() {
        let lv = study.point_levels(p);
        let Some(v) = stat(summary, p, metric).map(|x| x.stats.mean) else {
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

/// The figures of the metrics against the x axis, one per plotted metric of the registry.
pub(crate) fn metric_figures(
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
                    .filter(|&p| stat(summary, p, mp.name).is_some())
                    .collect();
                let get = |f: fn(&MetricStats) -> f64| -> Vec<f64> {
                    pts.iter()
                        .map(|&p| stat(summary, p, mp.name).map_or(f64::NAN, f) * mp.display_scale)
                        .collect()
                };
                Series {
                    name: name.clone(),
                    x: pts.iter().map(|&p| x_of(study, lay, p)).collect(),
                    y: get(|x| x.stats.mean),
                    lo: Some(get(|x| x.stats.p05)),
                    hi: Some(get(|x| x.stats.p95)),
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
pub(crate) const MAX_SPAN_CURVES: usize = 24;

/// Bridges of several spans: the DAF of every span against the x axis (mean over the samples),
/// one curve per series and span, read from the records.
pub(crate) fn span_daf_figure(
    study: &Study,
    lay: &Layout,
    records: &[&Path],
    xlabel: &str,
    vlines: &[(f64, String)],
) -> anyhow::Result<Option<(String, String, String)>> {
    if lay.x_axis.is_none() {
        return Ok(None);
    }
    let key_point: BTreeMap<String, usize> = study.jobs().map(|j| (j.key, j.point)).collect();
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
pub(crate) fn effect_figures(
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

/// Bar plots of the Sobol indices of the key metrics, one per metric at the first sampled
/// point of each series (all points' indices are in summary.json).
pub(crate) fn sobol_figures(
    study: &Study,
    s: &StudySummary,
) -> anyhow::Result<Vec<(String, String, String)>> {
    if study.spec.design != crate::study::design::Design::Saltelli {
        return Ok(Vec::new());
    }
    let params = &study.spec.random_parameters;
    let cats: Vec<String> = params.iter().map(|r| r.path.clone()).collect();
    let mut out = Vec::new();
    for p in point_rows(study, s).take(4) {
        let pt = &s.points[p];
        for m in KEY_METRICS {
            let group = |which: fn(&Indices) -> Index, name: &str| {
                let none = Index {
                    value: f64::NAN,
                    ci95_low: f64::NAN,
                    ci95_high: f64::NAN,
                };
                let v: Vec<Index> = params
                    .iter()
                    .map(|r| sobol_index(pt, m, &r.path).map_or(none, |ix| which(&ix)))
                    .collect();
                plot::Bars {
                    name: name.into(),
                    y: v.iter().map(|x| x.value).collect(),
                    lo: v.iter().map(|x| x.ci95_low).collect(),
                    hi: v.iter().map(|x| x.ci95_high).collect(),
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
                &[
                    group(|ix| ix.first, "first order"),
                    group(|ix| ix.total, "total"),
                ],
            )?;
            out.push((title, format!("sobol_{m}_{p}"), svg));
        }
    }
    Ok(out)
}

/// Plots of the kept time histories: one figure per quantity, the kept jobs overlaid.
pub(crate) fn history_figures(
    study: &Study,
    dir: &ResultsDir,
) -> anyhow::Result<Vec<(String, String, String)>> {
    let kept: Vec<crate::study::Job> = study
        .jobs()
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

pub(crate) fn rdr_len_hint(p: &Path) -> usize {
    std::fs::metadata(p)
        .map(|m| m.len() as usize / 200)
        .unwrap_or(0)
}
