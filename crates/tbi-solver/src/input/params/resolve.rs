//! The resolvers: each schema block checked once, every default filled, an error naming the
//! field, the value and the accepted range.

use super::data::*;
use super::defaults;
use crate::error::ParamError;
use crate::input::case::{
    AmplitudeConvention, ArticulatedUnitSpec, AxlesUnitSpec, BridgeSpec, Car10Fields, Case,
    ContactModel, ContactSpec, Damping, DefectSpec, FlatShape, LayerSpec, LoadDistribution,
    PerSpan, RandomSpec, SolverMethod, SolverSpec, SpectrumKind, TrackSpec, TrackStructureKind,
    TrackStructureSpec, UnitSpec, VehicleModel, VehicleSpec, WheelDefectSpec,
};

fn positive(field: &str, v: f64) -> Result<f64, ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ParamError::range(field, v, "> 0 and finite"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<f64, ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(ParamError::range(field, v, ">= 0 and finite"))
    }
}

/// A ratio strictly between 0 and 1 (a centre of gravity between its two supports).
fn ratio(field: &str, v: f64) -> Result<f64, ParamError> {
    if v.is_finite() && v > 0.0 && v < 1.0 {
        Ok(v)
    } else {
        Err(ParamError::range(field, v, "in (0, 1)"))
    }
}

fn damping_ok(field: &str, x: f64) -> Result<f64, ParamError> {
    if x.is_finite() && (0.0..1.0).contains(&x) {
        Ok(x)
    } else {
        Err(ParamError::range(field, x, "in [0, 1)"))
    }
}

fn not_for(field: &str, present: bool, model: &str) -> Result<(), ParamError> {
    if present {
        Err(ParamError::invalid(
            field,
            format!("is not a parameter of vehicle model {model}"),
        ))
    } else {
        Ok(())
    }
}

impl Case {
    /// Check every field once and fill every default: the resolved parameters, or an error
    /// naming the field, the value and the accepted range.
    pub fn resolve(&self) -> Result<Params, ParamError> {
        resolve(self)
    }
}

/// [`Case::resolve`]: check every field and fill every default.
pub(super) fn resolve(case: &Case) -> Result<Params, ParamError> {
    let speed = non_negative("speed_m_s", case.speed_m_s.unwrap_or(defaults::SPEED_M_S))?;
    let bridge = resolve_bridge(&case.bridge)?;
    let vehicle = resolve_vehicle(&case.vehicle)?;
    let track = resolve_track(&case.track, bridge.length_m())?;
    let solver = resolve_solver(&case.solver, &vehicle)?;
    if !track.load_points.is_empty() && !vehicle.is_moving_forces() {
        return Err(ParamError::invalid(
            "track.load_distribution",
            "spreads moving forces (vehicle model \"moving_force\", an HSLM train or a train of \
             axle loads); this vehicle has inertia, whose wheels meet the rail at one point",
        ));
    }
    let contact = resolve_contact(case.contact.as_ref(), &vehicle)?;
    let wheel_defects = resolve_wheel_defects(case.contact.as_ref(), &contact, &vehicle)?;
    let mut track = track;
    {
        // every wheel's positions over the passage: the rear axle from −lead-in − train
        // length, the front one to L + train length + v·tail
        let len = vehicle.length_m();
        let lead = if case.track.structure.is_some() && case.track.lead_in_m.is_none() {
            track.lead_in_m.max(defaults::TRACK_SETTLE_M)
        } else {
            track.lead_in_m
        };
        let range = (-lead - len, bridge.length_m() + len + speed * solver.tail_s);
        track.measured = resolve_measured(&case.track, range)?;
    }
    if let Some(spec) = &case.track.structure {
        if contact == ContactParams::Rigid {
            return Err(ParamError::invalid(
                "track.structure",
                "a wheel on a flexible rail is a degree of freedom of its own: give \
                 contact.model \"hertz\" or \"linear\"",
            ));
        }
        // every wheel stays TRACK_END_MARGIN_M from the rail's free ends: the rear axle
        // starts lead-in + train length before the bridge, the front one ends train length
        // + v·tail past it
        // the train starts from its static state on the track and settles within a few
        // metres (measured: docs/validation.md): off the bridge
        if case.track.lead_in_m.is_none() {
            track.lead_in_m = track.lead_in_m.max(defaults::TRACK_SETTLE_M);
        } else if track.lead_in_m < defaults::TRACK_SETTLE_M {
            return Err(ParamError::range(
                "track.lead_in_m",
                track.lead_in_m,
                &format!(
                    ">= {} m with track.structure: the train starts from its static state on \
                     the track and settles over that distance before it reaches the bridge",
                    defaults::TRACK_SETTLE_M
                ),
            ));
        }
        let len = vehicle.length_m();
        let need =
            (track.lead_in_m + len).max(len + speed * solver.tail_s) + defaults::TRACK_END_MARGIN_M;
        track.structure = Some(resolve_structure(spec, need)?);
    }
    Ok(Params {
        speed_m_s: speed,
        bridge,
        vehicle,
        track,
        solver,
        contact,
        wheel_defects,
    })
}

/// `contact.wheel_defects`: each on a wheel that exists, with a contact law.
fn resolve_wheel_defects(
    c: Option<&ContactSpec>,
    contact: &ContactParams,
    vehicle: &VehicleParams,
) -> Result<Vec<WheelDefect>, ParamError> {
    let Some(list) = c.and_then(|c| c.wheel_defects.as_ref()) else {
        return Ok(Vec::new());
    };
    if list.is_empty() {
        return Ok(Vec::new());
    }
    if *contact == ContactParams::Rigid {
        return Err(ParamError::invalid(
            "contact.wheel_defects",
            "an out-of-round wheel needs a contact law that lets the wheel leave the rail: \
             give contact.model \"hertz\" or \"linear\"",
        ));
    }
    let radius = c
        .and_then(|c| c.wheel_radius_m)
        .unwrap_or(defaults::WHEEL_RADIUS_M);
    let axles = vehicle.axles_per_unit();
    list.iter()
        .enumerate()
        .map(|(i, d)| {
            let f = |name: &str| format!("contact.wheel_defects[{i}].{name}");
            let (car, wheelset, phase, own_radius) = match d {
                WheelDefectSpec::Flat {
                    car,
                    wheelset,
                    phase_deg,
                    wheel_radius_m,
                    ..
                }
                | WheelDefectSpec::Polygon {
                    car,
                    wheelset,
                    phase_deg,
                    wheel_radius_m,
                    ..
                } => (*car, *wheelset, *phase_deg, *wheel_radius_m),
            };
            let radius = match own_radius {
                Some(r) if !(r.is_finite() && (0.1..=1.5).contains(&r)) => {
                    return Err(ParamError::range(
                        &f("wheel_radius_m"),
                        r,
                        "in [0.1, 1.5] m",
                    ))
                }
                Some(r) => r,
                None => radius,
            };
            if car == 0 || car > axles.len() {
                return Err(ParamError::range(
                    &f("car"),
                    car as f64,
                    &format!("1 … {} (the units of this train)", axles.len()),
                ));
            }
            if wheelset == 0 || wheelset > axles[car - 1] {
                return Err(ParamError::range(
                    &f("wheelset"),
                    wheelset as f64,
                    &format!("1 … {} (the axles of car {car})", axles[car - 1]),
                ));
            }
            if !phase.is_finite() {
                return Err(ParamError::range(&f("phase_deg"), phase, "a finite angle"));
            }
            let kind = match *d {
                WheelDefectSpec::Flat {
                    length_m, shape, ..
                } => {
                    if !(length_m.is_finite() && length_m > 0.0 && length_m <= 0.25 * radius) {
                        return Err(ParamError::range(
                            &f("length_m"),
                            length_m,
                            &format!("in (0, R/4] = (0, {}] m", 0.25 * radius),
                        ));
                    }
                    match shape {
                        FlatShape::Fresh => WheelDefectKind::FreshFlat { length_m },
                        FlatShape::Rounded => WheelDefectKind::RoundedFlat { length_m },
                    }
                }
                WheelDefectSpec::Polygon {
                    order, amplitude_m, ..
                } => {
                    if !(1..=100).contains(&order) {
                        return Err(ParamError::range(&f("order"), order as f64, "1 … 100"));
                    }
                    if !(amplitude_m.is_finite() && amplitude_m > 0.0 && amplitude_m <= 5e-3) {
                        return Err(ParamError::range(
                            &f("amplitude_m"),
                            amplitude_m,
                            "in (0, 0.005] m",
                        ));
                    }
                    WheelDefectKind::Polygon { order, amplitude_m }
                }
            };
            Ok(WheelDefect {
                unit: car - 1,
                axle: wheelset - 1,
                radius_m: radius,
                phase_rad: phase.to_radians(),
                kind,
            })
        })
        .collect()
}

/// `contact`: the model and its coefficient (exclusive ways of giving it refused together).
fn resolve_contact(
    c: Option<&ContactSpec>,
    vehicle: &VehicleParams,
) -> Result<ContactParams, ParamError> {
    let Some(c) = c else {
        return Ok(ContactParams::Rigid);
    };
    let model = c.model.unwrap_or_default();
    let given = [
        (
            "hertz_coefficient_n_m1_5",
            c.hertz_coefficient_n_m1_5.is_some(),
        ),
        ("wheel_radius_m", c.wheel_radius_m.is_some()),
        ("stiffness_n_m", c.stiffness_n_m.is_some()),
    ];
    let allowed: &[&str] = match model {
        ContactModel::Rigid => &[],
        ContactModel::Hertz => &["hertz_coefficient_n_m1_5", "wheel_radius_m"],
        ContactModel::Linear => &[
            "hertz_coefficient_n_m1_5",
            "wheel_radius_m",
            "stiffness_n_m",
        ],
    };
    for (name, g) in given {
        if g && !allowed.contains(&name) {
            return Err(ParamError::invalid(
                &format!("contact.{name}"),
                format!(
                    "does not apply to contact model \"{}\"",
                    match model {
                        ContactModel::Rigid => "rigid",
                        ContactModel::Linear => "linear",
                        ContactModel::Hertz => "hertz",
                    }
                ),
            ));
        }
    }
    let has_defects = c.wheel_defects.as_ref().is_some_and(|d| !d.is_empty());
    if c.hertz_coefficient_n_m1_5.is_some() && c.wheel_radius_m.is_some() && !has_defects {
        return Err(ParamError::invalid(
            "contact.wheel_radius_m",
            "gives C_H a second time (next to contact.hertz_coefficient_n_m1_5): give one",
        ));
    }
    if model == ContactModel::Linear
        && c.stiffness_n_m.is_some()
        && (c.hertz_coefficient_n_m1_5.is_some() || (c.wheel_radius_m.is_some() && !has_defects))
    {
        return Err(ParamError::invalid(
            "contact.stiffness_n_m",
            "given next to a Hertz coefficient or wheel radius, which only serve to default it: \
             give one",
        ));
    }
    if model != ContactModel::Rigid && vehicle.is_moving_forces() {
        return Err(ParamError::invalid(
            "contact.model",
            "a contact model needs wheels with mass: this vehicle is moving forces (use \
             \"moving_mass\", \"sprung_mass\", \"car10\" or a train with cars)",
        ));
    }
    let radius = match c.wheel_radius_m {
        Some(r) if !(r.is_finite() && (0.1..=1.5).contains(&r)) => {
            return Err(ParamError::range(
                "contact.wheel_radius_m",
                r,
                "in [0.1, 1.5] m",
            ))
        }
        Some(r) => r,
        None => defaults::WHEEL_RADIUS_M,
    };
    let ch = match c.hertz_coefficient_n_m1_5 {
        Some(x) => positive("contact.hertz_coefficient_n_m1_5", x)?,
        None => hertz_coefficient_of_radius(radius),
    };
    Ok(match model {
        ContactModel::Rigid => ContactParams::Rigid,
        ContactModel::Hertz => ContactParams::Hertz {
            hertz_coefficient_n_m1_5: ch,
        },
        ContactModel::Linear => ContactParams::Linear {
            stiffness_n_m: c
                .stiffness_n_m
                .map(|k| positive("contact.stiffness_n_m", k))
                .transpose()?,
            hertz_coefficient_n_m1_5: ch,
        },
    })
}

/// One value per span from one value or a list (checked with `check` as `field[i]`).
fn per_span(
    field: &str,
    given: Option<&PerSpan>,
    default: f64,
    spans: usize,
    check: fn(&str, f64) -> Result<f64, ParamError>,
) -> Result<Vec<f64>, ParamError> {
    match given {
        None => Ok(vec![default; spans]),
        Some(PerSpan::One(x)) => Ok(vec![check(field, *x)?; spans]),
        Some(PerSpan::Each(v)) => {
            if v.len() != spans {
                return Err(ParamError::invalid(
                    field,
                    format!(
                        "has {} values for {spans} span(s); give one value or one per span",
                        v.len()
                    ),
                ));
            }
            v.iter()
                .enumerate()
                .map(|(i, x)| check(&format!("{field}[{i}]"), *x))
                .collect()
        }
    }
}

/// A list of damping ratios that must have `len` values, one per `per` (mode or span).
fn damping_list(v: &[f64], len: usize, per: &str) -> Result<Vec<f64>, ParamError> {
    if v.len() != len {
        return Err(ParamError::invalid(
            "bridge.damping_ratio",
            format!(
                "has {} values for {len} {per}s; give one value or one per {per}",
                v.len()
            ),
        ));
    }
    v.iter()
        .enumerate()
        .map(|(i, x)| damping_ok(&format!("bridge.damping_ratio[{i}]"), *x))
        .collect()
}

/// Most doubles the mode tables and the deck rows of a bridge may take (256 MiB).
const MAX_BRIDGE_DOUBLES: usize = 1 << 25;

/// The mode shape table and the deck observation rows must fit in [`MAX_BRIDGE_DOUBLES`].
fn check_size(doubles: usize) -> Result<(), ParamError> {
    if doubles > MAX_BRIDGE_DOUBLES {
        return Err(ParamError::invalid(
            "bridge.modes",
            format!(
                "the mode shapes and deck points would take {} MiB (at most {} MiB): give fewer modes or deck points",
                (doubles * 8) >> 20,
                (MAX_BRIDGE_DOUBLES * 8) >> 20
            ),
        ));
    }
    Ok(())
}

/// Most modes a bridge may have in all.
const MAX_MODES: usize = 1000;

/// `bridge.sections_m`: finite, strictly inside a span (1 mm away from every support),
/// ascending at least 1 mm apart, not within 1 mm of a mid-span unless on it, at most 100.
fn resolve_sections(given: Option<&[f64]>, spans: &[Span]) -> Result<Vec<f64>, ParamError> {
    let Some(xs) = given else {
        return Ok(Vec::new());
    };
    if xs.len() > 100 {
        return Err(ParamError::range(
            "bridge.sections_m",
            xs.len(),
            "at most 100 sections",
        ));
    }
    let length: f64 = spans.iter().map(|s| s.length_m).sum();
    let mut supports = vec![0.0];
    for s in spans {
        supports.push(supports.last().copied().unwrap_or(0.0) + s.length_m);
    }
    for (i, &x) in xs.iter().enumerate() {
        let field = format!("bridge.sections_m[{i}]");
        if !x.is_finite() || x <= 0.0 || x >= length {
            return Err(ParamError::invalid(
                &field,
                format!("{x} m is not inside the bridge (0, {length}) m"),
            ));
        }
        if let Some(s) = supports.iter().find(|&&s| (x - s).abs() < 1e-3) {
            return Err(ParamError::invalid(
                &field,
                format!(
                    "{x} m is at the support at {s} m (a section must lie inside a span: the shears next to the supports and the reactions are outputs already)"
                ),
            ));
        }
        // a node 1 mm or less from another would make a needle-thin element of the beam the
        // influence lines are built on (a mid-span itself is fine: the mid-span node)
        if let Some(m) = spans
            .iter()
            .scan(0.0, |start, sp| {
                let mid = *start + 0.5 * sp.length_m;
                *start += sp.length_m;
                Some(mid)
            })
            .find(|&m| x != m && (x - m).abs() < 1e-3)
        {
            return Err(ParamError::invalid(
                &field,
                format!("{x} m is within 1 mm of the mid-span at {m} m: give the mid-span itself or a point further away"),
            ));
        }
        if i > 0 && x - xs[i - 1] < 1e-3 && x > xs[i - 1] {
            return Err(ParamError::invalid(
                &field,
                format!(
                    "{x} m is within 1 mm of the section before it ({} m)",
                    xs[i - 1]
                ),
            ));
        }
        if i > 0 && x <= xs[i - 1] {
            return Err(ParamError::invalid(
                &field,
                format!(
                    "{x} m: the sections must ascend without repeats (after {} m)",
                    xs[i - 1]
                ),
            ));
        }
    }
    Ok(xs.to_vec())
}

fn resolve_bridge(b: &BridgeSpec) -> Result<BridgeParams, ParamError> {
    let lengths = match (b.span_m, &b.spans_m) {
        (Some(_), Some(_)) => {
            return Err(ParamError::invalid(
                "bridge.spans_m",
                "give either span_m (one span) or spans_m, not both",
            ))
        }
        (Some(l), None) => vec![positive("bridge.span_m", l)?],
        (None, None) => vec![defaults::SPAN_M],
        (None, Some(v)) => {
            if v.is_empty() || v.len() > 100 {
                return Err(ParamError::range(
                    "bridge.spans_m",
                    format!("{} spans", v.len()),
                    "1 to 100 spans",
                ));
            }
            v.iter()
                .enumerate()
                .map(|(i, l)| positive(&format!("bridge.spans_m[{i}]"), *l))
                .collect::<Result<_, _>>()?
        }
    };
    let ns = lengths.len();
    let continuity = b.continuity.unwrap_or_default();
    let m = per_span(
        "bridge.mass_per_length_kg_m",
        b.mass_per_length_kg_m.as_ref(),
        defaults::MASS_PER_LENGTH_KG_M,
        ns,
        positive,
    )?;
    let ei: Vec<f64> = match b.first_frequency_hz {
        Some(f) => {
            positive("bridge.first_frequency_hz", f)?;
            if b.youngs_modulus_pa.is_some() || b.second_moment_m4.is_some() {
                return Err(ParamError::invalid(
                    "bridge.first_frequency_hz",
                    "give either first_frequency_hz or youngs_modulus_pa/second_moment_m4, not both",
                ));
            }
            if ns > 1 {
                return Err(ParamError::invalid(
                    "bridge.first_frequency_hz",
                    format!("applies to one span, the bridge has {ns}: give youngs_modulus_pa and second_moment_m4"),
                ));
            }
            let root = 2.0 * f * lengths[0] * lengths[0] / std::f64::consts::PI;
            vec![m[0] * root * root]
        }
        None => {
            let e = per_span(
                "bridge.youngs_modulus_pa",
                b.youngs_modulus_pa.as_ref(),
                defaults::YOUNGS_MODULUS_PA,
                ns,
                positive,
            )?;
            let i = per_span(
                "bridge.second_moment_m4",
                b.second_moment_m4.as_ref(),
                defaults::SECOND_MOMENT_M4,
                ns,
                positive,
            )?;
            e.iter().zip(&i).map(|(e, i)| e * i).collect()
        }
    };
    let spans: Vec<Span> = (0..ns)
        .map(|s| Span {
            length_m: lengths[s],
            flexural_rigidity_n_m2: ei[s],
            mass_per_length_kg_m: m[s],
        })
        .collect();
    let continuous = ns > 1 && continuity == Continuity::Continuous;
    let mode_counts = match (b.modes, b.max_frequency_hz) {
        (Some(_), Some(_)) => {
            return Err(ParamError::invalid(
                "bridge.max_frequency_hz",
                "give either modes (a count) or max_frequency_hz, not both",
            ))
        }
        (count, None) => {
            let n = count.unwrap_or(defaults::MODES);
            if n == 0 || n > MAX_MODES {
                return Err(ParamError::range("bridge.modes", n, "in 1..=1000"));
            }
            if continuous {
                vec![n]
            } else {
                vec![n; ns]
            }
        }
        (None, Some(f)) => {
            let f = positive("bridge.max_frequency_hz", f)?;
            let counts = if continuous {
                vec![crate::beam::continuous::ContinuousBeam {
                    spans: spans.clone(),
                }
                .count_below(2.0 * std::f64::consts::PI * f * (1.0 + 1e-12))]
            } else {
                spans
                    .iter()
                    .map(|s| crate::beam::span::sine_modes_below(s, f))
                    .collect()
            };
            if let Some(s) = counts.iter().position(|&n| n == 0) {
                let f1 = if continuous {
                    crate::beam::continuous::ContinuousBeam {
                        spans: spans.clone(),
                    }
                    .frequencies(1)[0]
                        / (2.0 * std::f64::consts::PI)
                } else {
                    crate::beam::span::sine_frequency_hz(&spans[s], 1)
                };
                return Err(ParamError::invalid(
                    "bridge.max_frequency_hz",
                    format!(
                        "{f} Hz keeps no mode{}; the first is at {f1:.3} Hz",
                        if continuous {
                            String::new()
                        } else {
                            format!(" of span {}", s + 1)
                        }
                    ),
                ));
            }
            counts
        }
    };
    if mode_counts.iter().sum::<usize>() > MAX_MODES {
        return Err(ParamError::range(
            if b.max_frequency_hz.is_some() {
                "bridge.max_frequency_hz"
            } else {
                "bridge.modes"
            },
            mode_counts.iter().sum::<usize>(),
            "at most 1000 modes in all",
        ));
    }
    let n_modes: usize = mode_counts.iter().sum();
    let damping = match &b.damping_ratio {
        None => BridgeDamping::PerSpan(vec![defaults::DAMPING_RATIO; ns]),
        Some(Damping::Uniform(x)) => {
            BridgeDamping::PerSpan(vec![damping_ok("bridge.damping_ratio", *x)?; ns])
        }
        // a list: one per mode on one span, one per span on several
        Some(Damping::PerMode(v)) if ns == 1 => {
            BridgeDamping::PerMode(damping_list(v, n_modes, "mode")?)
        }
        Some(Damping::PerMode(v)) => BridgeDamping::PerSpan(damping_list(v, ns, "span")?),
    };
    let deck_points = b.deck_points.unwrap_or(defaults::DECK_POINTS);
    if deck_points == 0 || deck_points > 999 {
        return Err(ParamError::range(
            "bridge.deck_points",
            deck_points,
            "in 1..=999",
        ));
    }
    let deck_accel_cutoff_hz = match b.deck_accel_cutoff_hz {
        Some(f) => Some(positive("bridge.deck_accel_cutoff_hz", f)?),
        None => None,
    };
    let sections_m = resolve_sections(b.sections_m.as_deref(), &spans)?;
    let params = BridgeParams {
        sections_m,
        spans,
        continuity: if ns > 1 {
            continuity
        } else {
            Continuity::SimplySupported
        },
        mode_counts,
        damping,
        deck_points,
        deck_accel_cutoff_hz,
    };
    if continuous {
        // the analytic modes must exist (a layout whose mode is clamped in a whole span has
        // none by this method)
        let (omega, _) = crate::beam::continuous::exact_modes(&params.spans, params.modes())
            .map_err(|m| ParamError::invalid("bridge.spans_m", m))?;
        let table: usize = params
            .spans
            .iter()
            .map(|s| crate::beam::continuous::table_cells(s, omega[omega.len() - 1]) + 1)
            .sum::<usize>()
            * 3
            * params.modes();
        check_size(table + 2 * params.spans.len() * deck_points * params.modes())?;
    } else {
        check_size(2 * deck_points * params.modes())?;
    }
    Ok(params)
}

/// The car10 shorthand's fields of a vehicle spec, as (name, given).
fn car_fields(v: &VehicleSpec) -> impl Iterator<Item = (&'static str, bool)> {
    [("cars", v.cars.is_some()), ("gap_m", v.gap_m.is_some())]
        .into_iter()
        .chain(v.car10_fields().given())
}

fn resolve_axles(v: &VehicleSpec) -> Result<Vec<f64>, ParamError> {
    let Some(axles) = &v.axles_m else {
        return Ok(defaults::AXLES_M.to_vec());
    };
    if axles.is_empty() || axles.len() > 400 {
        return Err(ParamError::range(
            "vehicle.axles_m",
            format!("{} axles", axles.len()),
            "a list of 1..=400 positions",
        ));
    }
    for (i, a) in axles.iter().enumerate() {
        non_negative(&format!("vehicle.axles_m[{i}]"), *a)?;
    }
    Ok(axles.clone())
}

fn resolve_vehicle(v: &VehicleSpec) -> Result<VehicleParams, ParamError> {
    if let Some(name) = &v.train {
        return resolve_library_train(v, name);
    }
    let kind = v.model.unwrap_or(defaults::VEHICLE_MODEL);
    let model = kind.name();
    if v.hslm_b.is_some() {
        return Err(ParamError::invalid(
            "vehicle.hslm_b",
            "only with `train: \"HSLM-B\"`",
        ));
    }
    if kind != VehicleModel::Train {
        not_for("vehicle.units", v.units.is_some(), model)?;
    }
    let car_field = car_fields(v).find(|(_, p)| *p).map(|(n, _)| n);
    // the moving-load and sprung-mass fields, which a car or a train of units does not take
    let no_load_fields = |why: &str| -> Result<(), ParamError> {
        for (f, present) in [
            ("vehicle.force_n", v.force_n.is_some()),
            ("vehicle.axles_m", v.axles_m.is_some()),
            ("vehicle.mass_kg", v.mass_kg.is_some()),
            ("vehicle.stiffness_n_m", v.stiffness_n_m.is_some()),
            ("vehicle.damping_n_s_m", v.damping_n_s_m.is_some()),
            ("vehicle.unsprung_mass_kg", v.unsprung_mass_kg.is_some()),
        ] {
            if present {
                return Err(ParamError::invalid(
                    f,
                    format!("is not a parameter of vehicle model {model}{why}"),
                ));
            }
        }
        Ok(())
    };
    let no_car_fields = || match car_field {
        Some(f) => not_for(&format!("vehicle.{f}"), true, model),
        None => Ok(()),
    };
    match kind {
        VehicleModel::MovingForce | VehicleModel::MovingMass => {
            no_car_fields()?;
            not_for("vehicle.stiffness_n_m", v.stiffness_n_m.is_some(), model)?;
            not_for("vehicle.damping_n_s_m", v.damping_n_s_m.is_some(), model)?;
            not_for(
                "vehicle.unsprung_mass_kg",
                v.unsprung_mass_kg.is_some(),
                model,
            )?;
            let axles_m = resolve_axles(v)?;
            let n = axles_m.len();
            if kind == VehicleModel::MovingForce {
                not_for("vehicle.mass_kg", v.mass_kg.is_some(), model)?;
                let f = match v.force_n {
                    Some(f) if !f.is_finite() => {
                        return Err(ParamError::range("vehicle.force_n", f, "finite"))
                    }
                    Some(f) => f,
                    None => Car10Params::default().static_axle_loads_n()[0],
                };
                Ok(VehicleParams::MovingForce(AxleLoads {
                    axles_m,
                    loads_n: vec![f; n],
                }))
            } else {
                not_for("vehicle.force_n", v.force_n.is_some(), model)?;
                let m = positive("vehicle.mass_kg", v.mass_kg.unwrap_or(defaults::MASS_KG))?;
                Ok(VehicleParams::MovingMass(AxleMasses {
                    axles_m,
                    masses_kg: vec![m; n],
                }))
            }
        }
        VehicleModel::SprungMass => {
            no_car_fields()?;
            not_for("vehicle.force_n", v.force_n.is_some(), model)?;
            not_for("vehicle.axles_m", v.axles_m.is_some(), model)?;
            Ok(VehicleParams::SprungMass(SprungMassParams {
                mass_kg: positive("vehicle.mass_kg", v.mass_kg.unwrap_or(defaults::MASS_KG))?,
                stiffness_n_m: positive(
                    "vehicle.stiffness_n_m",
                    v.stiffness_n_m.unwrap_or(defaults::STIFFNESS_N_M),
                )?,
                damping_n_s_m: non_negative(
                    "vehicle.damping_n_s_m",
                    v.damping_n_s_m.unwrap_or(defaults::SPRUNG_DAMPING_N_S_M),
                )?,
                unsprung_mass_kg: non_negative(
                    "vehicle.unsprung_mass_kg",
                    v.unsprung_mass_kg.unwrap_or(defaults::UNSPRUNG_MASS_KG),
                )?,
            }))
        }
        VehicleModel::Car10 => {
            no_load_fields("")?;
            let cars = v.cars.unwrap_or(defaults::CARS);
            if cars == 0 || cars > 100 {
                return Err(ParamError::range("vehicle.cars", cars, "in 1..=100"));
            }
            let gap = non_negative("vehicle.gap_m", v.gap_m.unwrap_or(defaults::GAP_M))?;
            let car = resolve_car10(&v.car10_fields(), "vehicle")?;
            Ok(VehicleParams::Train(TrainParams {
                units: vec![
                    TrainUnit {
                        model: UnitModel::Car10(car),
                        gap_m: gap,
                    };
                    cars
                ],
            }))
        }
        VehicleModel::Train => {
            no_car_fields()?;
            no_load_fields(" (give it per unit)")?;
            let specs = v.units.as_ref().ok_or_else(|| {
                ParamError::invalid("vehicle.units", "required for vehicle model train")
            })?;
            let mut units = Vec::new();
            for (i, u) in specs.iter().enumerate() {
                let at = format!("vehicle.units[{i}]");
                let (count, gap, model) = match u {
                    UnitSpec::Car10(c) => (
                        c.count,
                        c.gap_m,
                        UnitModel::Car10(resolve_car10(&c.car10_fields(), &at)?),
                    ),
                    UnitSpec::Articulated(a) => (
                        a.count,
                        a.gap_m,
                        UnitModel::Articulated(resolve_articulated(a, &at)?),
                    ),
                    UnitSpec::Axles(a) => (
                        a.count,
                        a.gap_m,
                        UnitModel::Axles(resolve_axle_unit(a, &at)?),
                    ),
                };
                let count = count.unwrap_or(1);
                if count == 0 || count > 100 {
                    return Err(ParamError::range(
                        &format!("{at}.count"),
                        count,
                        "in 1..=100",
                    ));
                }
                let gap_m = non_negative(&format!("{at}.gap_m"), gap.unwrap_or(defaults::GAP_M))?;
                units.extend(std::iter::repeat_n(TrainUnit { model, gap_m }, count));
            }
            if units.is_empty() || units.len() > 100 {
                return Err(ParamError::range(
                    "vehicle.units",
                    format!("{} units", units.len()),
                    "1..=100 units (counts included)",
                ));
            }
            Ok(VehicleParams::Train(TrainParams { units }))
        }
    }
}

/// An `articulated` unit: the bodies count required (1…30), the rest defaulting to the default
/// car's values, ranges as for a car10.
fn resolve_articulated(a: &ArticulatedUnitSpec, at: &str) -> Result<ArticulatedParams, ParamError> {
    let f = |name: &str| format!("{at}.{name}");
    let bodies = a.bodies.ok_or_else(|| {
        ParamError::invalid(&f("bodies"), "required for a unit of type articulated")
    })?;
    if bodies == 0 || bodies > 30 {
        return Err(ParamError::range(&f("bodies"), bodies, "in 1..=30"));
    }
    // the shared parameters resolve exactly as a car10's (same names, ranges and defaults)
    let car = resolve_car10(&a.car10_fields(), at)?;
    let pivot_spacing_m = positive(
        &f("pivot_spacing_m"),
        a.pivot_spacing_m.unwrap_or(defaults::BOGIE_DISTANCE_M),
    )?;
    if pivot_spacing_m <= car.axle_spacing_m {
        return Err(ParamError::range(
            &f("pivot_spacing_m"),
            pivot_spacing_m,
            &format!(
                "greater than axle_spacing_m = {:?} (bogies may not overlap)",
                car.axle_spacing_m
            ),
        ));
    }
    Ok(ArticulatedParams::from_car(bodies, pivot_spacing_m, &car))
}

/// An `axles` unit: positions ≥ 0, one load for all axles or one per axle, finite.
fn resolve_axle_unit(a: &AxlesUnitSpec, at: &str) -> Result<AxleLoads, ParamError> {
    let axles = a.axles_m.clone().ok_or_else(|| {
        ParamError::invalid(
            &format!("{at}.axles_m"),
            "required for a unit of type axles",
        )
    })?;
    if axles.is_empty() || axles.len() > 400 {
        return Err(ParamError::range(
            &format!("{at}.axles_m"),
            format!("{} axles", axles.len()),
            "a list of 1..=400 positions",
        ));
    }
    for (k, x) in axles.iter().enumerate() {
        non_negative(&format!("{at}.axles_m[{k}]"), *x)?;
    }
    let loads = a.loads_n.clone().ok_or_else(|| {
        ParamError::invalid(
            &format!("{at}.loads_n"),
            "required for a unit of type axles",
        )
    })?;
    let loads = match loads.len() {
        1 => vec![loads[0]; axles.len()],
        n if n == axles.len() => loads,
        n => {
            return Err(ParamError::invalid(
                &format!("{at}.loads_n"),
                format!(
                    "has {n} loads for {} axles; give one, or one per axle",
                    axles.len()
                ),
            ))
        }
    };
    for (k, p) in loads.iter().enumerate() {
        if !p.is_finite() {
            return Err(ParamError::range(
                &format!("{at}.loads_n[{k}]"),
                p,
                "finite",
            ));
        }
    }
    Ok(AxleLoads {
        axles_m: axles,
        loads_n: loads,
    })
}

/// A train of the library, in its own model or (`model: "moving_force"`) as the moving forces
/// of its static axle loads.
fn resolve_library_train(v: &VehicleSpec, name: &str) -> Result<VehicleParams, ParamError> {
    if name.eq_ignore_ascii_case("HSLM-B") {
        let b = v.hslm_b.clone().ok_or_else(|| {
            ParamError::invalid(
                "vehicle.hslm_b",
                "HSLM-B needs {\"forces\": N, \"spacing_m\": d} (EN 1991-2 Fig. 6.14 gives them from the span)",
            )
        })?;
        let n = b.forces.unwrap_or(0);
        if n == 0 || n > 400 {
            return Err(ParamError::range("vehicle.hslm_b.forces", n, "in 1..=400"));
        }
        let d = b.spacing_m.ok_or_else(|| {
            ParamError::invalid(
                "vehicle.hslm_b.spacing_m",
                "missing: HSLM-B needs the spacing d of its forces in m (EN 1991-2 Fig. 6.14 gives it from the span)",
            )
        })?;
        let d = positive("vehicle.hslm_b.spacing_m", d)?;
        let mut others = v.clone();
        (others.train, others.model, others.hslm_b) = (None, None, None);
        if others != VehicleSpec::default()
            || !matches!(v.model, None | Some(VehicleModel::MovingForce))
        {
            return Err(ParamError::invalid(
                "vehicle",
                "with `train: \"HSLM-B\"`, give only `hslm_b` (and at most model \"moving_force\")",
            ));
        }
        return resolve_vehicle(&crate::input::trains::hslm_b(n, d));
    }
    if v.hslm_b.is_some() {
        return Err(ParamError::invalid(
            "vehicle.hslm_b",
            "only with `train: \"HSLM-B\"`",
        ));
    }
    let spec = crate::input::trains::spec(name).ok_or_else(|| {
        ParamError::invalid(
            "vehicle.train",
            format!(
                "`{name}` is not in the library; it has {}",
                crate::input::trains::names().join(", ")
            ),
        )
    })?;
    let mut others = v.clone();
    others.train = None;
    others.model = None;
    if others != VehicleSpec::default() {
        return Err(ParamError::invalid(
            "vehicle",
            format!(
                "with `train`, give at most `model` (\"moving_force\" for the static axle loads as forces); also given: {}",
                given_fields(&format!("{others:?}")).join(", ")
            ),
        ));
    }
    let natural = resolve_vehicle(&spec)?;
    match v.model {
        None => Ok(natural),
        Some(VehicleModel::MovingForce) => {
            let (axles_m, loads_n) = natural.static_axles();
            Ok(VehicleParams::MovingForce(AxleLoads { axles_m, loads_n }))
        }
        Some(m) if Some(m) == spec.model => Ok(natural),
        Some(_) => Err(ParamError::invalid(
            "vehicle.model",
            format!(
                "train `{name}` is a {} model; give no model, or \"moving_force\"",
                spec.model.map_or("car10", |k| k.name())
            ),
        )),
    }
}

/// `resolve_car10`, written from the car table: each parameter's default filled and its range
/// checked, in the table's order.
macro_rules! car10_resolver {
    (() shared [$($s:ident: $sk:ident = $sd:ident, $sdoc:literal;)*]
        car10 [$($c:ident: $ck:ident = $cd:ident, $cdoc:literal;)*]) => {
        /// The car10 parameters of `v` (fields under `at`), defaults filled, ranges checked.
        fn resolve_car10(v: &Car10Fields, at: &str) -> Result<Car10Params, ParamError> {
            let d = Car10Params::default();
            let f = |name: &str| format!("{at}.{name}");
            Ok(Car10Params {
                $($s: $sk(&f(stringify!($s)), v.$s.unwrap_or(d.$s))?,)*
                $($c: $ck(&f(stringify!($c)), v.$c.unwrap_or(d.$c))?,)*
            })
        }
    };
}

crate::input::car_schema::car_table!(car10_resolver!());

fn resolve_track(t: &TrackSpec, span_m: f64) -> Result<TrackParams, ParamError> {
    let default_lead = if t.random.is_some() || t.profile.is_some() || t.profile_file.is_some() {
        defaults::LEAD_IN_ROUGH_M
    } else {
        defaults::LEAD_IN_SMOOTH_M
    };
    let lead = non_negative("track.lead_in_m", t.lead_in_m.unwrap_or(default_lead))?;
    let roughness = match &t.random {
        None => Roughness::Smooth,
        Some(r) => {
            let p = resolve_random(r)?;
            if p.fade_in_m > lead {
                return Err(ParamError::range(
                    "track.random.fade_in_m",
                    p.fade_in_m,
                    &format!("<= track.lead_in_m ({lead} m)"),
                ));
            }
            Roughness::Random(p)
        }
    };
    let defects = match &t.defects {
        None => Vec::new(),
        Some(d) => resolve_defects(d, span_m)?,
    };
    Ok(TrackParams {
        lead_in_m: lead,
        roughness,
        defects,
        load_points: resolve_load_points(t)?,
        structure: None,
        measured: None,
    })
}

/// `track.profile` (with `profile_band_m`), checked; `range` the positions every wheel takes
/// over the passage, which the record must cover.
fn resolve_measured(
    t: &TrackSpec,
    range: (f64, f64),
) -> Result<Option<MeasuredParams>, ParamError> {
    let Some(m) = &t.profile else {
        if t.profile_file.is_some() {
            return Err(ParamError::invalid(
                "track.profile_file",
                "is read by tbi's command line, studies and Python (relative to the case or \
                 study file); a library caller gives the level itself as track.profile \
                 {\"x_m\": [...], \"z_m\": [...]}",
            ));
        }
        if t.profile_band_m.is_some() {
            return Err(ParamError::invalid(
                "track.profile_band_m",
                "applies with a measured level (track.profile_file)",
            ));
        }
        return Ok(None);
    };
    let name = if t.profile_file.is_some() {
        format!(
            "track.profile_file ({})",
            t.profile_file.as_deref().unwrap_or("")
        )
    } else {
        "track.profile".to_string()
    };
    if m.x_m.len() != m.z_m.len() {
        return Err(ParamError::invalid(
            &name,
            format!("{} positions but {} levels", m.x_m.len(), m.z_m.len()),
        ));
    }
    if m.x_m.len() < 8 {
        return Err(ParamError::invalid(
            &name,
            format!("{} points: a measured level needs at least 8", m.x_m.len()),
        ));
    }
    for (i, (&x, &z)) in m.x_m.iter().zip(&m.z_m).enumerate() {
        if !x.is_finite() {
            return Err(ParamError::range(&format!("{name}: x_m[{i}]"), x, "finite"));
        }
        if !z.is_finite() {
            return Err(ParamError::range(&format!("{name}: z_m[{i}]"), z, "finite"));
        }
        if i > 0 && x <= m.x_m[i - 1] {
            return Err(ParamError::range(
                &format!("{name}: x_m[{i}]"),
                x,
                &format!(
                    "> x_m[{}] = {} (positions must increase)",
                    i - 1,
                    m.x_m[i - 1]
                ),
            ));
        }
    }
    let [lo, hi] = t.profile_band_m.unwrap_or(defaults::PROFILE_BAND_M);
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(ParamError::invalid(
            "track.profile_band_m",
            format!("[{lo}, {hi}]: give 0 < λ_min < λ_max in m"),
        ));
    }
    let spacing = m.x_m.windows(2).map(|w| w[1] - w[0]).fold(0.0f64, f64::max);
    if lo < 2.0 * spacing {
        return Err(ParamError::invalid(
            "track.profile_band_m",
            format!(
                "λ_min = {lo} m is shorter than twice the record's largest spacing ({spacing} m): \
                 the record cannot carry it; give λ_min >= {} m",
                2.0 * spacing
            ),
        ));
    }
    let (first, last) = (m.x_m[0], m.x_m[m.x_m.len() - 1]);
    let used = (last.min(range.1 + 2.0 * hi) - first.max(range.0 - 2.0 * hi)).max(0.0);
    if used < hi {
        return Err(ParamError::invalid(
            "track.profile_band_m",
            format!(
                "λ_max = {hi} m is longer than the {used:.1} m of record used (the wheels' range \
                 ± 2 λ_max): give a shorter λ_max or a longer record"
            ),
        ));
    }
    if first > range.0 || last < range.1 {
        return Err(ParamError::invalid(
            &name,
            format!(
                "covers {first} … {last} m, but the wheels run over {:.2} … {:.2} m in this \
                 passage (the record must cover them)",
                range.0, range.1
            ),
        ));
    }
    Ok(Some(MeasuredParams {
        x_m: m.x_m.clone(),
        z_m: m.z_m.clone(),
        min_wavelength_m: lo,
        max_wavelength_m: hi,
        wheel_range_m: range,
    }))
}

/// `track.structure` with every default; `need` the approach the passage needs \[m\].
fn resolve_structure(
    s: &TrackStructureSpec,
    need: f64,
) -> Result<TrackStructureParams, ParamError> {
    let kind = s.model.unwrap_or(TrackStructureKind::Ballasted);
    let f = |name: &str| format!("track.structure.{name}");
    let layer = |name: &str, l: Option<&LayerSpec>, k: f64, c: f64| -> Result<Layer, ParamError> {
        let l = l.cloned().unwrap_or_default();
        Ok(Layer {
            stiffness_n_m: positive(
                &f(&format!("{name}.stiffness_n_m")),
                l.stiffness_n_m.unwrap_or(k),
            )?,
            damping_n_s_m: non_negative(
                &f(&format!("{name}.damping_n_s_m")),
                l.damping_n_s_m.unwrap_or(c),
            )?,
        })
    };
    let rail = s.rail.clone().unwrap_or_default();
    let e = positive(
        &f("rail.youngs_modulus_pa"),
        rail.youngs_modulus_pa.unwrap_or(2.059e11),
    )?;
    let i = positive(
        &f("rail.second_moment_m4"),
        rail.second_moment_m4
            .unwrap_or(defaults::TRACK_RAIL_BENDING_STIFFNESS_N_M2 / 2.059e11),
    )?;
    let sleeper = s.sleeper.clone().unwrap_or_default();
    let spacing = sleeper
        .spacing_m
        .unwrap_or(defaults::TRACK_SLEEPER_SPACING_M);
    if !(spacing.is_finite() && (0.1..=2.0).contains(&spacing)) {
        return Err(ParamError::range(
            &f("sleeper.spacing_m"),
            spacing,
            "in [0.1, 2] m",
        ));
    }
    let ballast = match (kind, &s.ballast) {
        (TrackStructureKind::Slab, Some(_)) => {
            return Err(ParamError::invalid(
                &f("ballast"),
                "slab track has no ballast: its sleeper (or slab block) rests on \
                 track.structure.subgrade and deck_layer",
            ))
        }
        (TrackStructureKind::Slab, None) => None,
        (TrackStructureKind::Ballasted, b) => {
            let b = b.clone().unwrap_or_default();
            Some((
                positive(
                    &f("ballast.mass_kg"),
                    b.mass_kg.unwrap_or(defaults::TRACK_BALLAST_MASS_KG),
                )?,
                layer(
                    "ballast",
                    Some(&LayerSpec {
                        stiffness_n_m: b.stiffness_n_m,
                        damping_n_s_m: b.damping_n_s_m,
                    }),
                    defaults::TRACK_BALLAST_STIFFNESS_N_M,
                    defaults::TRACK_BALLAST_DAMPING_N_S_M,
                )?,
            ))
        }
    };
    let subgrade = layer(
        "subgrade",
        s.subgrade.as_ref(),
        defaults::TRACK_SUBGRADE_STIFFNESS_N_M,
        defaults::TRACK_SUBGRADE_DAMPING_N_S_M,
    )?;
    let deck_layer = match kind {
        TrackStructureKind::Ballasted => layer(
            "deck_layer",
            s.deck_layer.as_ref(),
            subgrade.stiffness_n_m,
            subgrade.damping_n_s_m,
        )?,
        TrackStructureKind::Slab => layer(
            "deck_layer",
            s.deck_layer.as_ref(),
            defaults::TRACK_SLAB_DECK_STIFFNESS_N_M,
            defaults::TRACK_SLAB_DECK_DAMPING_N_S_M,
        )?,
    };
    let approach = match s.approach_m {
        None => need,
        Some(a) if a.is_finite() && a >= need && a <= 5000.0 => a,
        Some(a) if a.is_finite() && a > 5000.0 => {
            return Err(ParamError::range(&f("approach_m"), a, "<= 5000 m"))
        }
        Some(a) => {
            return Err(ParamError::range(
                &f("approach_m"),
                a,
                &format!(
                    ">= {need:.1} m: the train's wheels run that far beyond the bridge ends in \
                     this passage, and every wheel must stay {} m from a free rail end",
                    defaults::TRACK_END_MARGIN_M
                ),
            ))
        }
    };
    Ok(TrackStructureParams {
        kind,
        rail_bending_stiffness_n_m2: e * i,
        rail_mass_per_length_kg_m: positive(
            &f("rail.mass_per_length_kg_m"),
            rail.mass_per_length_kg_m
                .unwrap_or(defaults::TRACK_RAIL_MASS_KG_M),
        )?,
        pad: layer(
            "pad",
            s.pad.as_ref(),
            defaults::TRACK_PAD_STIFFNESS_N_M,
            defaults::TRACK_PAD_DAMPING_N_S_M,
        )?,
        sleeper_mass_kg: positive(
            &f("sleeper.mass_kg"),
            sleeper.mass_kg.unwrap_or(defaults::TRACK_SLEEPER_MASS_KG),
        )?,
        sleeper_spacing_m: spacing,
        ballast,
        subgrade,
        deck_layer,
        approach_m: approach,
    })
}

/// The load points of `track.load_distribution`: three (25 / 50 / 25 % at −a, 0, +a) or the
/// five sleeper reactions of a rail on a Winkler foundation, w ∝ e^{−β|x|}(cos βx + sin β|x|)
/// with β = (k/(4 EI))^¼, k = seat stiffness / a, at x = 0, ±a, ±2a, normalised to sum 1.
fn resolve_load_points(t: &TrackSpec) -> Result<Vec<(f64, f64)>, ParamError> {
    let kind = t.load_distribution.unwrap_or(LoadDistribution::None);
    let a = t.sleeper_spacing_m.unwrap_or(defaults::SLEEPER_SPACING_M);
    if !(a.is_finite() && a > 0.0 && a <= 2.0) {
        return Err(ParamError::range(
            "track.sleeper_spacing_m",
            a,
            "in (0, 2] m",
        ));
    }
    let five_only = [
        (
            "track.rail_bending_stiffness_n_m2",
            t.rail_bending_stiffness_n_m2.is_some(),
        ),
        (
            "track.rail_seat_stiffness_n_m",
            t.rail_seat_stiffness_n_m.is_some(),
        ),
    ];
    if kind != LoadDistribution::FivePoint {
        if let Some((f, _)) = five_only.iter().find(|f| f.1) {
            return Err(ParamError::invalid(
                f,
                "applies to track.load_distribution \"five_point\" only",
            ));
        }
    }
    if kind == LoadDistribution::None && t.sleeper_spacing_m.is_some() {
        return Err(ParamError::invalid(
            "track.sleeper_spacing_m",
            "applies with track.load_distribution \"three_point\" or \"five_point\"",
        ));
    }
    Ok(match kind {
        LoadDistribution::None => Vec::new(),
        LoadDistribution::ThreePoint => vec![(-a, 0.25), (0.0, 0.5), (a, 0.25)],
        LoadDistribution::FivePoint => {
            let ei = positive(
                "track.rail_bending_stiffness_n_m2",
                t.rail_bending_stiffness_n_m2
                    .unwrap_or(defaults::RAIL_BENDING_STIFFNESS_N_M2),
            )?;
            let seat = positive(
                "track.rail_seat_stiffness_n_m",
                t.rail_seat_stiffness_n_m
                    .unwrap_or(defaults::RAIL_SEAT_STIFFNESS_N_M),
            )?;
            let beta = (seat / a / (4.0 * ei)).powf(0.25);
            let w = |x: f64| {
                let bx = beta * x.abs();
                (-bx).exp() * (bx.cos() + bx.sin())
            };
            let total: f64 = (-2..=2).map(|i| w(i as f64 * a)).sum();
            (-2..=2)
                .map(|i| (i as f64 * a, w(i as f64 * a) / total))
                .collect()
        }
    })
}

fn resolve_random(r: &RandomSpec) -> Result<RandomParams, ParamError> {
    let kind = r.spectrum.unwrap_or(defaults::SPECTRUM);
    let spectrum = match kind {
        SpectrumKind::FraFryba | SpectrumKind::FraUs => {
            for (f, present) in [
                (
                    "track.random.roughness_coefficient_m3_cycle",
                    r.roughness_coefficient_m3_cycle.is_some(),
                ),
                ("track.random.n1_cycle_m", r.n1_cycle_m.is_some()),
                ("track.random.n2_cycle_m", r.n2_cycle_m.is_some()),
            ] {
                if present {
                    return Err(ParamError::invalid(
                        f,
                        "only for spectrum \"custom\" (the FRA spectra fix it by class)",
                    ));
                }
            }
            let c = r.class.unwrap_or(defaults::ROUGHNESS_CLASS);
            if !(1..=6).contains(&c) {
                return Err(ParamError::range("track.random.class", c, "in 1..=6"));
            }
            let i = c as usize - 1;
            if kind == SpectrumKind::FraFryba {
                Spectrum::Fryba {
                    a: FRA_FRYBA_A[i],
                    n1: FRA_FRYBA_N1,
                    n2: FRA_FRYBA_N2,
                }
            } else {
                Spectrum::FraUs {
                    av_cm2_rad_m: FRA_US_AV[i],
                }
            }
        }
        SpectrumKind::Custom => {
            if r.class.is_some() {
                return Err(ParamError::invalid(
                    "track.random.class",
                    "not used with spectrum \"custom\"; give roughness_coefficient_m3_cycle, n1_cycle_m, n2_cycle_m",
                ));
            }
            let a = r.roughness_coefficient_m3_cycle.ok_or_else(|| {
                ParamError::invalid(
                    "track.random.roughness_coefficient_m3_cycle",
                    "required for spectrum \"custom\"",
                )
            })?;
            Spectrum::Fryba {
                a: non_negative("track.random.roughness_coefficient_m3_cycle", a)?,
                n1: positive(
                    "track.random.n1_cycle_m",
                    r.n1_cycle_m.unwrap_or(FRA_FRYBA_N1),
                )?,
                n2: positive(
                    "track.random.n2_cycle_m",
                    r.n2_cycle_m.unwrap_or(FRA_FRYBA_N2),
                )?,
            }
        }
    };
    let harmonics = r.harmonics.unwrap_or(defaults::HARMONICS);
    if harmonics == 0 || harmonics > 100_000 {
        return Err(ParamError::range(
            "track.random.harmonics",
            harmonics,
            "in 1..=100000",
        ));
    }
    let n_min = positive(
        "track.random.n_min_cycle_m",
        r.n_min_cycle_m.unwrap_or(defaults::N_MIN_CYCLE_M),
    )?;
    let n_max = r.n_max_cycle_m.unwrap_or(defaults::N_MAX_CYCLE_M);
    if !(n_max.is_finite() && n_max > n_min) {
        return Err(ParamError::range(
            "track.random.n_max_cycle_m",
            n_max,
            &format!("> n_min_cycle_m ({n_min})"),
        ));
    }
    if n_max > 10.0 {
        return Err(ParamError::range(
            "track.random.n_max_cycle_m",
            n_max,
            "<= 10 cycle/m (wavelengths >= 0.1 m)",
        ));
    }
    Ok(RandomParams {
        spectrum,
        seed: r.seed.unwrap_or(defaults::ROUGHNESS_SEED),
        harmonics,
        n_min_cycle_m: n_min,
        n_max_cycle_m: n_max,
        amplitude_psd_factor: match r.amplitude.unwrap_or(defaults::AMPLITUDE) {
            AmplitudeConvention::Paper => 4.0,
            AmplitudeConvention::OneSided => 2.0,
        },
        fade_in_m: non_negative(
            "track.random.fade_in_m",
            r.fade_in_m.unwrap_or(defaults::FADE_IN_M),
        )?,
    })
}

fn resolve_defects(d: &DefectSpec, span_m: f64) -> Result<Vec<DefectParams>, ParamError> {
    let depth = d.depth_m.unwrap_or(defaults::DEFECT_DEPTH_M);
    if !depth.is_finite() || depth.abs() > 0.1 {
        return Err(ParamError::range(
            "track.defects.depth_m",
            depth,
            "in [-0.1, 0.1] m",
        ));
    }
    let length = positive(
        "track.defects.length_m",
        d.length_m.unwrap_or(defaults::DEFECT_LENGTH_M),
    )?;
    let first = d.first_m.unwrap_or(defaults::DEFECT_FIRST_M);
    if !(first.is_finite() && (0.0..=span_m).contains(&first)) {
        return Err(ParamError::range(
            "track.defects.first_m",
            first,
            &format!("in [0, the bridge length {span_m} m]"),
        ));
    }
    let spacing = non_negative(
        "track.defects.spacing_m",
        d.spacing_m.unwrap_or(defaults::DEFECT_SPACING_M),
    )?;
    if let Some(c) = d.count {
        if c > 10_000 {
            return Err(ParamError::range("track.defects.count", c, "<= 10000"));
        }
    }
    Ok(defect_starts(first, spacing, length, span_m, d.count)
        .into_iter()
        .map(|c| DefectParams {
            start_m: c,
            length_m: length,
            depth_m: depth,
        })
        .collect())
}

/// Which integration `solver.method` asks for: `auto` takes the exact modal solver for moving
/// forces unless a Newmark setting is written; a setting of the other method is refused.
fn resolve_integrator(s: &SolverSpec, vehicle: &VehicleParams) -> Result<Integrator, ParamError> {
    let newmark_set: Vec<&str> = [
        ("newmark_beta", s.newmark_beta.is_some()),
        ("newmark_gamma", s.newmark_gamma.is_some()),
        ("split_events", s.split_events.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, given)| given.then_some(name))
    .collect();
    let forces = vehicle.is_moving_forces();
    let integrator = match s.method.unwrap_or_default() {
        SolverMethod::Newmark => Integrator::Newmark,
        SolverMethod::Auto if !forces || !newmark_set.is_empty() => Integrator::Newmark,
        SolverMethod::Auto => Integrator::ExactModal,
        SolverMethod::ExactModal => {
            if !forces {
                return Err(ParamError::invalid(
                    "solver.method",
                    "\"exact_modal\" needs moving forces (vehicle model \"moving_force\", an HSLM \
                     train or a train of axle loads); this vehicle has inertia: use \"newmark\" \
                     or \"auto\"",
                ));
            }
            if let Some(name) = newmark_set.first() {
                return Err(ParamError::invalid(
                    &format!("solver.{name}"),
                    "a Newmark setting, but solver.method is \"exact_modal\" (which steps \
                     exactly to every support crossing): remove it or use \"newmark\"",
                ));
            }
            Integrator::ExactModal
        }
    };
    for (name, given) in [("static_correction", s.static_correction.is_some())] {
        if integrator == Integrator::Newmark && given {
            return Err(ParamError::invalid(
                &format!("solver.{name}"),
                "applies to the exact modal solver only (moving forces, solver.method \"auto\" \
                 or \"exact_modal\"); this passage runs Newmark",
            ));
        }
    }
    Ok(integrator)
}

fn resolve_solver(s: &SolverSpec, vehicle: &VehicleParams) -> Result<SolverParams, ParamError> {
    let integrator = resolve_integrator(s, vehicle)?;
    // the exact modal solver samples the outputs every Δt and finds the crests in between
    let dt = s.dt_s.unwrap_or(match integrator {
        Integrator::Newmark => defaults::DT_S,
        Integrator::ExactModal => defaults::EXACT_MODAL_DT_S,
    });
    if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
        return Err(ParamError::range("solver.dt_s", dt, "in (0, 0.1] s"));
    }
    let gamma = s.newmark_gamma.unwrap_or(defaults::NEWMARK_GAMMA);
    if !(gamma.is_finite() && (0.5..=1.0).contains(&gamma)) {
        return Err(ParamError::range(
            "solver.newmark_gamma",
            gamma,
            "in [0.5, 1] (unconditional stability needs γ >= 1/2)",
        ));
    }
    let beta = s.newmark_beta.unwrap_or(defaults::NEWMARK_BETA);
    let beta_min = 0.25 * (gamma + 0.5).powi(2);
    if !(beta.is_finite() && beta >= beta_min - 1e-12 && beta <= 0.5) {
        return Err(ParamError::range(
            "solver.newmark_beta",
            beta,
            &format!("in [(γ+1/2)²/4 = {beta_min}, 0.5] (unconditionally stable)"),
        ));
    }
    Ok(SolverParams {
        dt_s: dt,
        newmark_beta: beta,
        newmark_gamma: gamma,
        tail_s: non_negative("solver.tail_s", s.tail_s.unwrap_or(defaults::TAIL_S))?,
        split_events: s.split_events.unwrap_or(defaults::SPLIT_EVENTS),
        fail_on_contact_loss: s
            .fail_on_contact_loss
            .unwrap_or(defaults::FAIL_ON_CONTACT_LOSS),
        integrator,
        static_correction: s.static_correction.unwrap_or(defaults::STATIC_CORRECTION),
        force_outputs: s.force_outputs.unwrap_or(false),
    })
}

/// Start positions C of the defects (paper Eqs. 31–32): C = B + k(A + η), k = 0 … N_i with
/// N_i = floor((L − B)/(A + η)), or `count` defects when given.
fn defect_starts(
    first_m: f64,
    spacing_m: f64,
    length_m: f64,
    span_m: f64,
    count: Option<usize>,
) -> Vec<f64> {
    let pitch = spacing_m + length_m;
    let n = match count {
        Some(c) => c,
        None => ((span_m - first_m) / pitch + 1e-12).floor() as usize + 1,
    };
    (0..n).map(|k| first_m + k as f64 * pitch).collect()
}

/// The fields set (`Some`) in the derived `Debug` text of a schema struct whose fields are all
/// options (`VehicleSpec { model: None, cars: Some(3), … }` → `["cars"]`): names what the user
/// wrote without spelling the schema's fields once more.
fn given_fields(debug: &str) -> Vec<String> {
    let Some(inner) = debug.find('{').map(|i| &debug[i + 1..]) else {
        return Vec::new();
    };
    let (mut depth, mut out, mut start) = (0usize, Vec::new(), 0usize);
    let bytes = inner.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'{' | b'(' | b'[' => depth += 1,
            b'}' | b')' | b']' if depth > 0 => depth -= 1,
            b',' if depth == 0 => start = i + 1,
            b':' if depth == 0 => {
                let name = inner[start..i].trim();
                if inner[i + 1..].trim_start().starts_with("Some(") {
                    out.push(name.to_string());
                }
            }
            _ => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn given_fields_names_the_set_options_at_the_top_level_only() {
        let v = VehicleSpec {
            cars: Some(3),
            gap_m: Some(1.5),
            axles_m: Some(vec![0.0, 2.5]),
            ..Default::default()
        };
        assert_eq!(
            given_fields(&format!("{v:?}")),
            ["axles_m", "cars", "gap_m"]
        );
        assert!(given_fields(&format!("{:?}", VehicleSpec::default())).is_empty());
    }
}
