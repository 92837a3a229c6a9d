//! The report's tables: peaks, comfort, envelope, convergence, adaptive rounds, characteristic values, sensitivities and grid points.

use std::collections::BTreeMap;
use std::path::Path;

use tbi_solver::metrics::{self, METRICS};

use crate::analysis::stats::{stats, StudySummary};
use crate::files::records::{self, Status};
use crate::report::doc::Table;
use crate::study::Study;

use super::*;

pub(crate) fn table_peaks(
    study: &Study,
    s: &StudySummary,
    lay: &Layout,
    xname: &str,
) -> Option<Table> {
    lay.x_axis?;
    let mut rows = Vec::new();
    for (name, pts) in &lay.series {
        let best = pts
            .iter()
            .filter_map(|&p| stat(s, p, "daf").map(|x| (p, x.stats.mean)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let body = pts
            .iter()
            .filter_map(|&p| stat(s, p, "max_car_body_accel_m_s2").map(|x| (p, x.stats.mean)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let (Some((p, d)), Some((pb, b))) = (best, body) {
            rows.push(vec![
                name.clone(),
                sig4(d),
                sig4(x_of(study, lay, p)),
                sig4(stat(s, p, "daf").map(|x| x.stats.p95).unwrap_or(f64::NAN)),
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
pub(crate) fn comfort_limits() -> Vec<(&'static str, String, f64)> {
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

pub(crate) fn table_comfort(
    study: &Study,
    s: &StudySummary,
    lay: &Layout,
    xname: &str,
) -> Option<Table> {
    lay.x_axis?;
    let limits = comfort_limits();
    let mut rows = Vec::new();
    for (name, pts) in &lay.series {
        let mut r = vec![name.clone()];
        for (m, _, lim) in &limits {
            let xs: Vec<(f64, bool)> = pts
                .iter()
                .filter_map(|&p| {
                    stat(s, p, m)
                        .map(|x| x.stats.p95)
                        .map(|v| (x_of(study, lay, p), v <= *lim))
                })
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
pub(crate) fn table_envelope(study: &Study, s: &StudySummary) -> Option<Table> {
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

pub(crate) fn table_convergence(
    study: &Study,
    s: &StudySummary,
    lay: &Layout,
    records: &[&Path],
) -> anyhow::Result<Option<Table>> {
    if study.spec.samples.most() < 2 || !(0..study.point_count()).any(|p| study.point_sampled(p)) {
        return Ok(None);
    }
    // per series: the random point with the largest mean DAF
    let mut chosen: BTreeMap<usize, String> = BTreeMap::new();
    for (name, pts) in &lay.series {
        if let Some((p, _)) = pts
            .iter()
            .filter(|&&p| study.point_sampled(p))
            .filter_map(|&p| stat(s, p, "daf").map(|x| (p, x.stats.mean)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
        {
            chosen.insert(p, name.clone());
        }
    }
    let key_point: BTreeMap<String, usize> = chosen
        .keys()
        .flat_map(|&p| (0..study.point_job_count(p)).map(move |s| (p, s)))
        .map(|(p, s)| (study.make_job(p, s).key, p))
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
pub(crate) const KEY_METRICS: [&str; 2] = ["daf", "max_car_body_accel_m_s2"];

pub(crate) fn metric_label(name: &str) -> String {
    METRICS
        .iter()
        .find(|m| m.name == name)
        .map_or(name.to_string(), |m| m.axis_label())
}

/// The sampled grid points a table shows (up to [`MAX_POINTS_TABLE`]).
pub(crate) fn point_rows(study: &Study, s: &StudySummary) -> impl Iterator<Item = usize> {
    (0..s.points.len())
        .filter(|&p| study.point_sampled(p))
        .take(MAX_POINTS_TABLE)
        .collect::<Vec<_>>()
        .into_iter()
}

/// Adaptive samples: the samples each point used and the half-widths reached.
pub(crate) fn table_adaptive(study: &Study, s: &StudySummary) -> Option<Table> {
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
pub(crate) fn table_characteristic(study: &Study, s: &StudySummary) -> Option<Table> {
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
                let st = stat(s, p, m);
                for f in [
                    st.map(|x| x.stats.p95),
                    st.and_then(|x| x.p95_upper95),
                    st.and_then(|x| x.gumbel_p95),
                    st.and_then(|x| x.gumbel_p99),
                    st.and_then(|x| x.gumbel_ks_d),
                ] {
                    r.push(fmt(f));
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
pub(crate) fn table_spearman(study: &Study, s: &StudySummary) -> Option<Table> {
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
                            .copied()
                            .flatten()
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

/// The Sobol indices of a metric and parameter at a point (None without them).
pub(crate) fn sobol_index(
    pt: &crate::analysis::stats::PointSummary,
    metric: &str,
    path: &str,
) -> Option<crate::analysis::sobol::Indices> {
    *pt.sobol.as_ref()?.get(metric)?.indices.get(path)?
}

/// Sobol indices (Saltelli design): first-order and total per parameter, with intervals.
pub(crate) fn table_sobol(study: &Study, s: &StudySummary) -> Option<Table> {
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
    let fmt = |x: Option<crate::analysis::sobol::Index>| {
        x.map_or("–".into(), |i| {
            format!("{:.3} [{:.3}, {:.3}]", i.value, i.ci95_low, i.ci95_high)
        })
    };
    let mut rows = Vec::new();
    for p in point_rows(study, s) {
        let pt = &s.points[p];
        for m in KEY_METRICS {
            let used = pt
                .sobol
                .as_ref()
                .and_then(|x| x.get(m))
                .map_or(0, |x| x.rows);
            for r in params {
                let mut row = vec![p.to_string()];
                row.extend(pt.labels.iter().cloned());
                row.push(metric_label(m));
                row.push(r.path.clone());
                row.push(used.to_string());
                let ix = sobol_index(pt, m, &r.path);
                row.push(fmt(ix.map(|i| i.first)));
                row.push(fmt(ix.map(|i| i.total)));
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

pub(crate) fn point_table_metrics() -> impl Iterator<Item = &'static metrics::Metric> {
    METRICS.iter().filter(|m| m.tabulated)
}

pub(crate) fn table_points(study: &Study, s: &StudySummary) -> Table {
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
                    stat(s, p.index, m.name)
                        .map(|x| x.stats.mean)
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
