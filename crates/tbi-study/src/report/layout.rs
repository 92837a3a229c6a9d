//! The plots' layout: which axis is x, which combinations are series, and the labels.

use std::collections::BTreeMap;

use crate::analysis::stats::{MetricStats, StudySummary};
use crate::study::Study;

/// Axes preferred as the x axis of plots, in order.
pub(crate) const X_PREFERENCE: &[&str] = &[
    "speed_m_s",
    "track.defects.first_m",
    "track.defects.depth_m",
    "bridge.mass_per_length_kg_m",
];

/// The most grid points the report lists one by one (beyond: summary.csv).
pub(crate) const MAX_POINTS_TABLE: usize = 400;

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
    for p in 0..study.point_count() {
        let key: Vec<usize> = study
            .point_levels(p)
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
                pts.sort_by_key(|&p| study.point_levels(p)[xa]);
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

/// The statistics of `metric` at point `p` (None without values).
pub(crate) fn stat<'a>(
    summary: &'a StudySummary,
    p: usize,
    metric: &str,
) -> Option<&'a MetricStats> {
    summary.points[p].stats.get(metric)?.as_ref()
}

pub(crate) fn x_of(study: &Study, lay: &Layout, p: usize) -> f64 {
    match lay.x_axis {
        Some(a) => study.axes[a].values[study.point_levels(p)[a]][0]
            .as_f64()
            .unwrap_or(f64::NAN),
        None => p as f64,
    }
}

/// Contiguous x ranges (as text) of the points where `ok` holds.
pub(crate) fn ranges_text(xs: &[(f64, bool)]) -> String {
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
pub(crate) fn critical_speeds(study: &Study) -> Vec<f64> {
    let mut common: Option<Vec<f64>> = None;
    for p in 0..study.point_count() {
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
