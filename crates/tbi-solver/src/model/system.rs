//! The model of one passage, built from resolved [`Params`]: bridge, train, track, the
//! start position, the duration and the event times.
//!
//! Time: the simulation starts (t_sim = 0) with the front axle at x = −lead_in, the train at
//! rest relative to static equilibrium on a rigid smooth rail, moving at constant speed v.
//! Reported times are t = t_sim − lead_in/v, so t = 0 when the first axle reaches the bridge.
//! The run ends when the last axle leaves the bridge (the right end of its last span), plus the
//! optional tail.

use crate::input::params::{Params, SolverParams};
use crate::model::bridge::Bridge;
use crate::model::track::Track;
use crate::model::vehicle::Train;

/// Everything one passage needs.
#[derive(Debug, Clone)]
pub struct Model {
    /// v \[m/s\].
    pub speed_m_s: f64,
    pub bridge: Bridge,
    pub train: Train,
    pub track: Track,
    /// Time integration parameters.
    pub solver: SolverParams,
    /// The wheel–rail contact law (rigid: the wheels follow the rail).
    pub contact: crate::model::contact::Contact,
    /// The track between wheel and deck (`track.structure`), if any.
    pub track_layer: Option<crate::model::track_layer::TrackLayer>,
    /// The out-of-round wheels: (wheel index, its defect).
    pub wheel_defects: Vec<(usize, crate::input::params::WheelDefect)>,
    /// Front axle position at t_sim = 0 \[m\].
    pub x_front0_m: f64,
    /// End of the simulation, t_sim \[s\].
    pub t_end_s: f64,
    /// Shift between simulation and reported time: t = t_sim − t_shift \[s\].
    pub t_shift_s: f64,
    /// Times t_sim where a wheel crosses a support or a defect edge, sorted.
    pub events_s: Vec<f64>,
    nominal_steps: usize,
}

impl Model {
    /// Build the model of resolved parameters.
    pub fn new(p: &Params) -> Model {
        let bridge = Bridge::new(&p.bridge);
        let train = Train::new(&p.vehicle).distributed(&p.track.load_points);
        let v = p.speed_m_s;
        let lead = p.track.lead_in_m;
        let x0 = -lead;
        let t_end = p.passage_duration_s();
        let t_shift = if v > 0.0 { lead / v } else { 0.0 };
        let track = Track::new(&p.track, x0, track_end_m(x0, v, t_end));
        let events = if v > 0.0 && p.solver.split_events {
            // every support: a wheel's φ′ (a series) or φ‴ (continuous) jumps there (on a track
            // layer the wheels never meet the deck: only the rail's defect edges)
            let mut positions = if p.track.structure.is_some() {
                Vec::new()
            } else {
                support_positions(&bridge)
            };
            positions.extend(track.edges());
            crossing_times(&train, &positions, x0, v, t_end)
        } else {
            Vec::new()
        };
        let contact = crate::model::contact::Contact::new(&p.contact, &train);
        let wheel_defects = p
            .wheel_defects
            .iter()
            .map(|d| (train.units[d.unit].wheels.start + d.axle, *d))
            .collect();
        let track_layer = p
            .track
            .structure
            .as_ref()
            .map(|s| crate::model::track_layer::TrackLayer::new(s, Some(&bridge)));
        Model {
            speed_m_s: v,
            contact,
            track_layer,
            wheel_defects,
            bridge,
            train,
            track,
            solver: p.solver,
            x_front0_m: x0,
            t_end_s: t_end,
            t_shift_s: t_shift,
            events_s: events,
            nominal_steps: p.nominal_steps(),
        }
    }

    /// The rail profile of track parameters `p` over this passage (the model's own track is
    /// that of its parameters; the batched integration builds each job's from its own).
    pub fn track_of(&self, p: &crate::input::params::TrackParams) -> Track {
        Track::new(
            p,
            self.x_front0_m,
            track_end_m(self.x_front0_m, self.speed_m_s, self.t_end_s),
        )
    }

    /// The times t_sim where a wheel crosses a support or one of `bridge.sections_m`, sorted:
    /// where an output with a section (its shear) jumps.
    pub fn support_and_section_events_s(&self) -> Vec<f64> {
        if self.speed_m_s <= 0.0 {
            return Vec::new();
        }
        let mut positions = support_positions(&self.bridge);
        positions.extend(&self.bridge.sections_m);
        crossing_times(
            &self.train,
            &positions,
            self.x_front0_m,
            self.speed_m_s,
            self.t_end_s,
        )
    }

    /// The times t_sim where a wheel crosses a support, sorted (whether or not the steps are
    /// split at events).
    pub fn support_events_s(&self) -> Vec<f64> {
        if self.speed_m_s <= 0.0 {
            return Vec::new();
        }
        crossing_times(
            &self.train,
            &support_positions(&self.bridge),
            self.x_front0_m,
            self.speed_m_s,
            self.t_end_s,
        )
    }

    /// Number of modes n.
    pub fn modes(&self) -> usize {
        self.bridge.modes()
    }

    /// Size of the state vector: n modes + the DOFs of every unit.
    pub fn dofs(&self) -> usize {
        self.modes() + self.train.dofs()
    }

    /// Offset of unit `u`'s DOFs in the state vector.
    pub fn unit_offset(&self, u: usize) -> usize {
        self.modes() + self.train.units[u].offset
    }

    /// Position of wheel `k` at simulation time t \[m\].
    #[inline]
    pub fn wheel_x(&self, k: usize, t_sim: f64) -> f64 {
        self.x_front0_m + self.speed_m_s * t_sim - self.train.wheels[k].offset_m
    }

    /// Nominal number of time steps (without event sub-steps).
    pub fn nominal_steps(&self) -> usize {
        self.nominal_steps
    }

    /// Critical speeds v_cr,k = d f₁/k, k = 1…4 \[m/s\], d the load period of a train of
    /// identical units (empty without one).
    pub fn critical_speeds_m_s(&self) -> Vec<f64> {
        critical_speeds(&self.bridge, &self.train)
    }
}

/// Every support's position \[m\].
fn support_positions(bridge: &Bridge) -> Vec<f64> {
    std::iter::once(0.0)
        .chain(bridge.spans.iter().map(|s| s.end_m()))
        .collect()
}

/// The times in (0, t_end) where a wheel of `train` is at one of `positions`, sorted, the
/// coincident ones (within 1e-12 s) once.
fn crossing_times(train: &Train, positions: &[f64], x0: f64, v: f64, t_end: f64) -> Vec<f64> {
    let mut events = Vec::new();
    for w in &train.wheels {
        for p in positions {
            let t = (p - x0 + w.offset_m) / v;
            if t > 0.0 && t < t_end {
                events.push(t);
            }
        }
    }
    events.sort_by(|a, b| a.partial_cmp(b).unwrap());
    events.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    events
}

/// The largest position a wheel reaches in a passage from x0 at v for t_end, with a margin.
fn track_end_m(x0: f64, v: f64, t_end: f64) -> f64 {
    x0 + v * t_end + 1.0
}

/// v_cr,k = d f₁/k, k = 1…4 \[m/s\], of a bridge and a train with a load period d (empty
/// without one).
pub fn critical_speeds(bridge: &Bridge, train: &Train) -> Vec<f64> {
    let f1 = bridge.first_frequency_hz();
    train
        .period_m
        .map(|d| (1..=4).map(|k| d * f1 / k as f64).collect())
        .unwrap_or_default()
}
