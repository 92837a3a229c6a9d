//! The registry of reported metrics and of the limits that apply to them.
//!
//! Every metric a study aggregates, tabulates or plots is declared once here, next to
//! [`Summary`]: its name (the `Summary` field and the column prefix of `summary.csv`), a title,
//! its SI unit, the unit and scale it is displayed in, an accessor, and the limits drawn on
//! its plots. The limits are the constants of [`crate::observe::comfort`] with their sources, the same
//! the comfort levels of a passage use.

use crate::observe::comfort::limits::*;
use crate::observe::response::Summary;

/// A limit that applies to a metric.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// The value, in the metric's SI unit.
    pub value: f64,
    /// A short label for plots ("EN 1990 very good").
    pub label: &'static str,
    /// Where the limit comes from.
    pub source: &'static str,
}

/// One reported metric.
#[derive(Debug, Clone, Copy)]
pub struct Metric {
    /// The `Summary` field and `summary.csv` column prefix.
    pub name: &'static str,
    /// A human title for plots and tables.
    pub title: &'static str,
    /// A short name for table headers.
    pub short: &'static str,
    /// The SI unit of the value ("-" for none).
    pub unit: &'static str,
    /// The unit the value is displayed in, and the factor from the SI unit to it.
    pub display_unit: &'static str,
    pub display_scale: f64,
    /// The value of one passage (a flag reads 1 or 0).
    pub get: fn(&Summary) -> f64,
    /// Whether the report plots it against the study's x axis.
    pub plotted: bool,
    /// Whether the report's table of grid points shows its mean.
    pub tabulated: bool,
    /// Whether its plots against speed mark the critical speeds (bridge responses).
    pub critical_speed_lines: bool,
    /// Whether the worst value is the smallest (a contact force), not the largest.
    pub worst_is_min: bool,
    /// The reported time of the peak within the passage \[s\], where the summary records it.
    pub time: Option<fn(&Summary) -> f64>,
    /// Where the peak occurs (a deck point, a car, a wheel), where the summary records it.
    pub place: Option<fn(&Summary) -> String>,
    /// Limits drawn on its plots.
    pub limits: &'static [Limit],
}

impl Metric {
    /// The display label with its unit, e.g. "deflection \[mm\]".
    pub fn axis_label(&self) -> String {
        if self.display_unit == "-" {
            format!("{} [-]", self.short)
        } else {
            format!("{} [{}]", self.short, self.display_unit)
        }
    }
}

const EN1990: &str = "EN 1990:2002/A1:2005, Annex A2, Table A2.9";
const EN1990_DECK: &str = "EN 1990:2002/A1:2005, A2.4.4.2.1(4)";
const SPERLING: &str = "Sperling ride index scale (e.g. Garg & Dukkipati 1984)";
const ISO2631: &str = "ISO 2631-1:1997, Annex C";

/// "mid-span", or "mid-span of span i" on a bridge of several spans (i = 0: not known).
fn midspan_of(s: &Summary, span: usize) -> String {
    if s.spans.len() > 1 && span > 0 {
        format!("mid-span of span {span}")
    } else {
        "mid-span".to_string()
    }
}

/// Every metric of a passage, in report order.
pub const METRICS: &[Metric] = &[
    Metric {
        name: "daf",
        title: "Dynamic amplification factor (mid-span deflection)",
        short: "DAF",
        unit: "-",
        display_unit: "-",
        display_scale: 1.0,
        get: |s| s.daf,
        plotted: true,
        tabulated: true,
        critical_speed_lines: true,
        worst_is_min: false,
        // the time of the largest deflection of the span with the largest DAF
        time: Some(|s| match s.spans.get(s.span_of_max_daf.wrapping_sub(1)) {
            Some(sp) if s.spans.len() > 1 => sp.time_of_max_deflection_s,
            _ => s.time_of_max_deflection_s,
        }),
        place: Some(|s| midspan_of(s, s.span_of_max_daf)),
        limits: &[],
    },
    Metric {
        name: "max_midspan_deflection_m",
        title: "Max mid-span deflection",
        short: "deflection",
        unit: "m",
        display_unit: "mm",
        display_scale: 1e3,
        get: |s| s.max_midspan_deflection_m,
        plotted: true,
        tabulated: true,
        critical_speed_lines: true,
        worst_is_min: false,
        time: Some(|s| s.time_of_max_deflection_s),
        place: Some(|s| midspan_of(s, s.span_of_max_midspan_deflection)),
        limits: &[],
    },
    Metric {
        name: "max_midspan_accel_m_s2",
        title: "Max mid-span acceleration (all modes)",
        short: "mid-span acceleration",
        unit: "m/s²",
        display_unit: "m/s²",
        display_scale: 1.0,
        get: |s| s.max_midspan_accel_m_s2,
        plotted: false,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: Some(|s| s.time_of_max_midspan_accel_s),
        place: Some(|s| midspan_of(s, 0)),
        limits: &[],
    },
    Metric {
        name: "max_deck_accel_m_s2",
        title: "Max deck acceleration (all modes)",
        short: "deck acceleration",
        unit: "m/s²",
        display_unit: "m/s²",
        display_scale: 1.0,
        get: |s| s.max_deck_accel_m_s2,
        plotted: false,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
    },
    Metric {
        name: "max_deck_accel_en1990_m_s2",
        title: "Max deck acceleration (EN 1990 A2.4.4.2.1 band)",
        short: "deck acceleration",
        unit: "m/s²",
        display_unit: "m/s²",
        display_scale: 1.0,
        get: |s| s.max_deck_accel_en1990_m_s2,
        plotted: true,
        tabulated: true,
        critical_speed_lines: false,
        worst_is_min: false,
        time: Some(|s| s.time_of_max_deck_accel_en1990_s),
        place: Some(|s| {
            if s.spans.len() > 1 {
                format!(
                    "x = {:.3} m (span {})",
                    s.position_of_max_deck_accel_en1990_m, s.span_of_max_deck_accel_en1990
                )
            } else {
                format!("x = {:.3} m", s.position_of_max_deck_accel_en1990_m)
            }
        }),
        limits: &[
            Limit {
                value: DECK_BALLASTED_M_S2,
                label: "3.5 m/s² ballasted",
                source: EN1990_DECK,
            },
            Limit {
                value: DECK_BALLASTLESS_M_S2,
                label: "5 m/s² ballastless",
                source: EN1990_DECK,
            },
        ],
    },
    Metric {
        name: "max_end_rotation_rad",
        title: "Max rotation at a support (any span's end)",
        short: "end rotation",
        unit: "rad",
        display_unit: "mrad",
        display_scale: 1e3,
        get: |s| s.max_end_rotation_rad,
        plotted: false,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
    },
    Metric {
        name: "max_car_body_accel_m_s2",
        title: "Max car-body vertical acceleration",
        short: "body acceleration",
        unit: "m/s²",
        display_unit: "m/s²",
        display_scale: 1.0,
        get: |s| s.max_car_body_accel_m_s2,
        plotted: true,
        tabulated: true,
        critical_speed_lines: false,
        worst_is_min: false,
        time: Some(|s| s.time_of_max_car_body_accel_s),
        place: Some(|s| match s.car_of_max_car_body_accel {
            0 => "no car body".to_string(),
            c => format!("car {c}"),
        }),
        limits: &[
            Limit {
                value: SNCF_BODY_ACCEL_M_S2,
                label: "0.49 m/s² SNCF/THSR",
                source: "SNCF / Taiwan HSR criterion (0.05 g), the paper's limit",
            },
            Limit {
                value: EN1990_VERY_GOOD_M_S2,
                label: "1.0 EN 1990 very good",
                source: EN1990,
            },
            Limit {
                value: EN1990_GOOD_M_S2,
                label: "1.3 good",
                source: EN1990,
            },
            Limit {
                value: EN1990_ACCEPTABLE_M_S2,
                label: "2.0 acceptable",
                source: EN1990,
            },
        ],
    },
    Metric {
        name: "max_car_body_pitch_accel_rad_s2",
        title: "Max car-body pitch acceleration",
        short: "pitch acceleration",
        unit: "rad/s²",
        display_unit: "rad/s²",
        display_scale: 1.0,
        get: |s| s.max_car_body_pitch_accel_rad_s2,
        plotted: true,
        tabulated: true,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
    },
    Metric {
        name: "max_car_body_accel_whole_run_m_s2",
        title: "Max car-body vertical acceleration over the whole run (approach and tail included)",
        short: "body acceleration, whole run",
        unit: "m/s²",
        display_unit: "m/s²",
        display_scale: 1.0,
        get: |s| s.max_car_body_accel_whole_run_m_s2,
        plotted: false,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
    },
    Metric {
        name: "car_body_accel_rms_m_s2",
        title: "R.m.s. car-body acceleration on the span (worst car)",
        short: "body acceleration r.m.s.",
        unit: "m/s²",
        display_unit: "m/s²",
        display_scale: 1.0,
        get: |s| s.car_body_accel_rms_m_s2,
        plotted: false,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
    },
    Metric {
        name: "sperling_wz",
        title: "Sperling ride index W_z (worst car, on the span)",
        short: "Sperling W_z",
        unit: "-",
        display_unit: "-",
        display_scale: 1.0,
        get: |s| s.sperling_wz,
        plotted: true,
        tabulated: true,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[
            Limit {
                value: SPERLING_EXCELLENT,
                label: "2.5 excellent",
                source: SPERLING,
            },
            Limit {
                value: SPERLING_GOOD,
                label: "2.75 good",
                source: SPERLING,
            },
            Limit {
                value: SPERLING_ACCEPTABLE,
                label: "3.0 acceptable",
                source: SPERLING,
            },
        ],
    },
    Metric {
        name: "iso2631_wk_rms_m_s2",
        title: "ISO 2631-1 W_k-weighted r.m.s. car-body acceleration (worst car)",
        short: "a_wk r.m.s.",
        unit: "m/s²",
        display_unit: "m/s²",
        display_scale: 1.0,
        get: |s| s.iso2631_wk_rms_m_s2,
        plotted: true,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[
            Limit {
                value: ISO2631_NOT_UNCOMFORTABLE_M_S2,
                label: "0.315 not uncomfortable",
                source: ISO2631,
            },
            Limit {
                value: ISO2631_LITTLE_UNCOMFORTABLE_M_S2,
                label: "0.63 a little uncomfortable",
                source: ISO2631,
            },
        ],
    },
    Metric {
        name: "min_contact_force_n",
        title: "Min wheel–rail contact force",
        short: "min contact force",
        unit: "N",
        display_unit: "kN",
        display_scale: 1e-3,
        get: |s| s.min_contact_force_n,
        plotted: false,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: true,
        time: Some(|s| s.time_of_min_contact_force_s),
        place: Some(|s| format!("wheel {}", s.wheel_of_min_contact_force)),
        limits: &[],
    },
    Metric {
        name: "max_contact_force_n",
        title: "Max wheel–rail contact force",
        short: "max contact force",
        unit: "N",
        display_unit: "kN",
        display_scale: 1e-3,
        get: |s| s.max_contact_force_n,
        plotted: false,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
    },
    Metric {
        name: "contact_loss",
        title: "Contact loss (any wheel force below zero), share of samples",
        short: "contact loss",
        unit: "-",
        display_unit: "-",
        display_scale: 1.0,
        get: |s| if s.contact_loss { 1.0 } else { 0.0 },
        plotted: false,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
    },
];

/// The metric of a name.
pub fn metric(name: &str) -> Option<&'static Metric> {
    METRICS.iter().find(|m| m.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every registered metric reads the `Summary` field of its name: a summary whose numeric
    /// fields all differ (filled through its serialised form, so a new field is included
    /// without editing this test), serialised, gives each metric's value under its name.
    /// Renaming a field without the registry (or the reverse) fails here.
    #[test]
    fn every_metric_reads_the_summary_field_of_its_name() {
        let mut v = serde_json::to_value(Summary::default()).unwrap();
        let mut x = 1.0;
        for (_, f) in v.as_object_mut().unwrap().iter_mut() {
            if f.is_f64() {
                x += 1.0;
                *f = serde_json::json!(x);
            } else if f.is_boolean() {
                *f = serde_json::json!(true);
            }
        }
        let s: Summary = serde_json::from_value(v).unwrap();
        let json = serde_json::to_value(&s).unwrap();
        let mut names = std::collections::HashSet::new();
        for m in METRICS {
            assert!(names.insert(m.name), "metric {} registered twice", m.name);
            let field = json
                .get(m.name)
                .unwrap_or_else(|| panic!("metric {} is no Summary field", m.name));
            let want = match field {
                serde_json::Value::Bool(b) => f64::from(u8::from(*b)),
                v => v.as_f64().expect("a number"),
            };
            assert_eq!((m.get)(&s), want, "metric {} reads another field", m.name);
            assert!(m.display_scale > 0.0 && !m.title.is_empty());
            for l in m.limits {
                assert!(l.value > 0.0 && !l.source.is_empty(), "{}: {l:?}", m.name);
                // a label states its value: it cannot go stale when the constant changes
                let shown = format!("{}", l.value * m.display_scale);
                assert!(l.label.starts_with(&shown), "{}: {l:?}", m.name);
            }
        }
        assert_eq!(metric("daf").unwrap().name, "daf");
        assert!(metric("no_such_metric").is_none());
    }
}
