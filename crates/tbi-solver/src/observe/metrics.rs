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
    /// Where the value is in the serialised [`Summary`] when it is not the top-level field of
    /// the metric's name: a JSON pointer to a nested field (absent parts read NaN), or
    /// `Derived` for a value computed from several entries (the force outputs' extremes).
    pub source: Source,
}

/// Where a metric's value is in a [`Summary`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The top-level field of the metric's name.
    Field,
    /// A nested field (JSON pointer into the serialised summary).
    Nested(&'static str),
    /// Computed from several entries (documented at the metric).
    Derived,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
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
        source: Source::Field,
    },
    Metric {
        name: "max_wheel_unloading_ratio",
        title: "Max wheel unloading ratio ΔQ/Q₀ (contact law; 1: a wheel left the rail)",
        short: "ΔQ/Q₀",
        unit: "-",
        display_unit: "-",
        display_scale: 1.0,
        get: |s| {
            s.running_safety
                .as_ref()
                .map_or(f64::NAN, |r| r.max_wheel_unloading_ratio)
        },
        plotted: true,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
        source: Source::Nested("/running_safety/max_wheel_unloading_ratio"),
    },
    Metric {
        name: "total_contact_loss_s",
        title: "Time off the rail, summed over the wheels (contact law)",
        short: "time off the rail",
        unit: "s",
        display_unit: "ms",
        display_scale: 1e3,
        get: |s| {
            s.running_safety
                .as_ref()
                .map_or(f64::NAN, |r| r.total_contact_loss_s)
        },
        plotted: true,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
        source: Source::Nested("/running_safety/total_contact_loss_s"),
    },
    Metric {
        name: "max_rail_deflection_m",
        title: "Track: max rail deflection under a wheel (track structure)",
        short: "rail deflection",
        unit: "m",
        display_unit: "mm",
        display_scale: 1e3,
        get: |s| {
            s.track
                .as_ref()
                .map_or(f64::NAN, |t| t.max_rail_deflection_m)
        },
        plotted: true,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
        source: Source::Nested("/track/max_rail_deflection_m"),
    },
    Metric {
        name: "max_rail_seat_force_n",
        title: "Track: max rail-seat (pad) force (track structure)",
        short: "rail-seat force",
        unit: "N",
        display_unit: "kN",
        display_scale: 1e-3,
        get: |s| {
            s.track
                .as_ref()
                .map_or(f64::NAN, |t| t.max_rail_seat_force_n)
        },
        plotted: true,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
        source: Source::Nested("/track/max_rail_seat_force_n"),
    },
    Metric {
        name: "max_ballast_force_n",
        title: "Track: max force under a sleeper, ballast or slab support (track structure)",
        short: "ballast force",
        unit: "N",
        display_unit: "kN",
        display_scale: 1e-3,
        get: |s| s.track.as_ref().map_or(f64::NAN, |t| t.max_ballast_force_n),
        plotted: true,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
        source: Source::Nested("/track/max_ballast_force_n"),
    },
    Metric {
        name: "track_sigma_d1_m",
        title:
            "Track: σ of the longitudinal level over the bridge, D1 band 3–25 m (random roughness)",
        short: "σ D1",
        unit: "m",
        display_unit: "mm",
        display_scale: 1e3,
        get: |s| s.track_sigma_d1_m.unwrap_or(f64::NAN),
        plotted: false,
        tabulated: false,
        critical_speed_lines: false,
        worst_is_min: false,
        time: None,
        place: None,
        limits: &[],
        source: Source::Field,
    },
    Metric {
        name: "max_span_bending_moment_n_m",
        title: "Max dynamic mid-span bending moment (any span; force outputs)",
        short: "M mid-span",
        unit: "N·m",
        display_unit: "kN·m",
        display_scale: 1e-3,
        get: |s| force_extreme(s, "bending_moment_span", Side::Max).0,
        plotted: false,
        tabulated: false,
        critical_speed_lines: true,
        worst_is_min: false,
        time: Some(|s| force_extreme(s, "bending_moment_span", Side::Max).1),
        place: Some(|s| force_extreme(s, "bending_moment_span", Side::Max).2),
        limits: &[],
        source: Source::Derived,
    },
    Metric {
        name: "min_support_bending_moment_n_m",
        title: "Min dynamic bending moment over an inner support (continuous deck; force outputs)",
        short: "M support",
        unit: "N·m",
        display_unit: "kN·m",
        display_scale: 1e-3,
        get: |s| force_extreme(s, "bending_moment_support", Side::Min).0,
        plotted: false,
        tabulated: false,
        critical_speed_lines: true,
        worst_is_min: true,
        time: Some(|s| force_extreme(s, "bending_moment_support", Side::Min).1),
        place: Some(|s| force_extreme(s, "bending_moment_support", Side::Min).2),
        limits: &[],
        source: Source::Derived,
    },
    Metric {
        name: "max_shear_n",
        title: "Max dynamic shear next to a support, either sign (force outputs)",
        short: "|V|",
        unit: "N",
        display_unit: "kN",
        display_scale: 1e-3,
        get: |s| force_extreme(s, "shear_", Side::Abs).0,
        plotted: false,
        tabulated: false,
        critical_speed_lines: true,
        worst_is_min: false,
        time: Some(|s| force_extreme(s, "shear_", Side::Abs).1),
        place: Some(|s| force_extreme(s, "shear_", Side::Abs).2),
        limits: &[],
        source: Source::Derived,
    },
    Metric {
        name: "max_reaction_n",
        title: "Max dynamic support reaction (force outputs)",
        short: "R",
        unit: "N",
        display_unit: "kN",
        display_scale: 1e-3,
        get: |s| force_extreme(s, "reaction_support", Side::Max).0,
        plotted: false,
        tabulated: false,
        critical_speed_lines: true,
        worst_is_min: false,
        time: Some(|s| force_extreme(s, "reaction_support", Side::Max).1),
        place: Some(|s| force_extreme(s, "reaction_support", Side::Max).2),
        limits: &[],
        source: Source::Derived,
    },
];

/// Which extreme of the force outputs a metric takes.
#[derive(Clone, Copy)]
enum Side {
    Max,
    Min,
    /// The larger magnitude of max and min (the value keeps its magnitude only).
    Abs,
}

/// The extreme over the force outputs whose id starts with `prefix`: (value, time, id); NaN,
/// NaN, "" when the summary has none (no `solver.force_outputs`, or no such output). Ties keep
/// the first output in the summary's order.
fn force_extreme(s: &Summary, prefix: &str, side: Side) -> (f64, f64, String) {
    let mut best: Option<(f64, f64, &str)> = None;
    for f in s.forces.iter().filter(|f| f.id.starts_with(prefix)) {
        let (v, t) = match side {
            Side::Max => (f.max, f.time_of_max_s),
            Side::Min => (f.min, f.time_of_min_s),
            Side::Abs if f.max.abs() >= f.min.abs() => (f.max.abs(), f.time_of_max_s),
            Side::Abs => (f.min.abs(), f.time_of_min_s),
        };
        let better = match (best, side) {
            (None, _) => true,
            (Some((b, _, _)), Side::Min) => v < b,
            (Some((b, _, _)), _) => v > b,
        };
        if better {
            best = Some((v, t, &f.id));
        }
    }
    best.map_or((f64::NAN, f64::NAN, String::new()), |(v, t, id)| {
        (v, t, id.to_string())
    })
}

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
        let mut s: Summary = serde_json::from_value(v).unwrap();
        // the nested parts, their numbers all different too
        s.running_safety = Some(crate::observe::response::RunningSafety {
            max_wheel_unloading_ratio: x + 1.0,
            longest_contact_loss_s: x + 2.0,
            total_contact_loss_s: x + 3.0,
            wheels_losing_contact: vec![1],
        });
        // an optional field, absent by default
        s.track_sigma_d1_m = Some(x + 4.0);
        s.track = Some(crate::observe::response::TrackPeaks {
            max_rail_deflection_m: x + 5.0,
            max_rail_seat_force_n: x + 6.0,
            max_ballast_force_n: x + 7.0,
        });
        let json = serde_json::to_value(&s).unwrap();
        let mut names = std::collections::HashSet::new();
        for m in METRICS {
            assert!(names.insert(m.name), "metric {} registered twice", m.name);
            let field = match m.source {
                Source::Field => json.get(m.name),
                Source::Nested(p) => {
                    assert!(json.get(m.name).is_none(), "{}: also a field", m.name);
                    json.pointer(p)
                }
                Source::Derived => {
                    // computed from several entries: tested below; its name is no field
                    assert!(json.get(m.name).is_none(), "{}: also a field", m.name);
                    continue;
                }
            }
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
        // without the nested part: NaN (not assessed), not a number of another passage
        let plain = Summary::default();
        for m in METRICS.iter().filter(|m| m.source != Source::Field) {
            assert!((m.get)(&plain).is_nan(), "{}", m.name);
        }
    }

    /// The force metrics: the extreme of the outputs of their kind, with its time and output,
    /// on a summary written by hand (two spans of a continuous deck).
    #[test]
    fn force_metrics_take_the_extreme_of_their_outputs() {
        use crate::observe::response::ForcePeak;
        let peak = |id: &str, max: f64, min: f64| ForcePeak {
            id: id.into(),
            unit: "N".into(),
            max,
            time_of_max_s: max.abs() / 1e6,
            min,
            time_of_min_s: min.abs() / 1e6,
            static_max: 1.0,
            static_min: -1.0,
        };
        let s = Summary {
            forces: vec![
                peak("bending_moment_span1", 3.0e6, -0.1e6),
                peak("bending_moment_span2", 3.5e6, -0.2e6),
                peak("bending_moment_support2", 0.3e6, -4.0e6),
                peak("shear_span1_left", 0.6e6, -0.1e6),
                peak("shear_span1_right", 0.2e6, -0.9e6),
                peak("shear_span2_left", 0.8e6, -0.3e6),
                peak("reaction_support1", 0.7e6, 0.0),
                peak("reaction_support2", 1.9e6, 0.1e6),
                peak("reaction_support3", 0.7e6, 0.0),
            ],
            ..Default::default()
        };
        let read = |name: &str| {
            let m = metric(name).unwrap();
            ((m.get)(&s), (m.time.unwrap())(&s), (m.place.unwrap())(&s))
        };
        assert_eq!(
            read("max_span_bending_moment_n_m"),
            (3.5e6, 3.5, "bending_moment_span2".into())
        );
        assert_eq!(
            read("min_support_bending_moment_n_m"),
            (-4.0e6, 4.0, "bending_moment_support2".into())
        );
        // the larger magnitude of either sign: 0.9 MN of the right end of span 1
        assert_eq!(
            read("max_shear_n"),
            (0.9e6, 0.9, "shear_span1_right".into())
        );
        assert_eq!(
            read("max_reaction_n"),
            (1.9e6, 1.9, "reaction_support2".into())
        );
    }
}
