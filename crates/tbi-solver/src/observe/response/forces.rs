//! The force outputs of a passage (`solver.force_outputs`): bending moments, shears and
//! reactions from the modal solution with the mode-acceleration correction, for the exact
//! modal solver (moving forces) and the coupled Newmark passage (the wheels' contact forces)
//! alike.

use crate::model::bridge::GAUSS5;
use crate::model::statics::InfluenceLines;
use crate::model::Model;

/// The force outputs of a passage: bending moments at mid-span and over the inner supports of
/// a continuous deck, shears next to the supports, reactions.
///
/// Mode j's contribution to output i is the output of the displacement field φ_j, which for
/// an eigenmode is the static response to the distributed load m ω_j² φ_j: by reciprocity
/// r_ij = ω_j² ∫ m(x) φ_j(x) η_i(x) dx, η_i the output's exact influence line (integrated
/// piece by piece, 5-point Gauss on 16 cells per piece). The output is then the exact static
/// value of the axles on the bridge plus the kept modes' dynamic part,
/// y_i = Σ_k P_k η_i(x_k) + Σ_j r_ij (q_j − F_j/(M_j ω_j²)) (mode acceleration), or the plain
/// modal sum Σ_j r_ij q_j without `solver.static_correction`.
pub(crate) struct ForceObs {
    /// The modes' dynamic part q_j − F_j/(M_j ω_j²) of the instant (scratch).
    dynamic: Vec<f64>,
    lines: InfluenceLines,
    rows: Vec<Vec<f64>>,
    exact: Vec<f64>,
    /// The static value of every output under the train's static loads (scratch).
    statics: Vec<f64>,
    correct: bool,
    peaks: Vec<crate::observe::response::ForcePeak>,
    /// Scratch of a coupled passage's instant: the wheels' loads and static loads on the
    /// bridge, their modal forces, the mode shapes at a wheel.
    loads: Vec<(f64, f64)>,
    static_loads: Vec<(f64, f64)>,
    fe: Vec<f64>,
    phi: Vec<f64>,
}

impl ForceObs {
    pub(crate) fn new(model: &Model) -> ForceObs {
        let br = &model.bridge;
        let n = model.modes();
        let outputs: Vec<_> = crate::model::statics::quantities(br)
            .into_iter()
            .filter(|q| {
                use crate::model::statics::StaticOutput as O;
                !matches!(
                    q.output,
                    O::Deflection { .. } | O::LeftRotation { .. } | O::RightRotation { .. }
                )
            })
            .collect();
        let outs: Vec<_> = outputs.iter().map(|q| q.output).collect();
        let lines = InfluenceLines::new(br, &outs);
        let mut phi = vec![0.0; n];
        let mut rows = vec![vec![0.0; n]; outs.len()];
        for (i, row) in rows.iter_mut().enumerate() {
            for (x0, x1, c) in lines.pieces(i) {
                let cells = 16;
                let h = (x1 - x0) / cells as f64;
                for cell in 0..cells {
                    for (t, g) in GAUSS5 {
                        let xi = (cell as f64 + t) * h;
                        let x = x0 + xi;
                        let eta = c[0] + xi * (c[1] + xi * (c[2] + xi * c[3]));
                        let m = br.spans[br.span_at(x)].mass_per_length_kg_m;
                        br.shapes(x, &mut phi);
                        for (r, p) in row.iter_mut().zip(&phi) {
                            *r += g * h * m * eta * p;
                        }
                    }
                }
            }
            for (r, w) in row.iter_mut().zip(&br.omega) {
                *r *= w * w;
            }
        }
        let peaks = outputs
            .iter()
            .map(|q| crate::observe::response::ForcePeak {
                id: q.id.clone(),
                unit: q.unit.to_string(),
                max: f64::NEG_INFINITY,
                min: f64::INFINITY,
                static_max: f64::NEG_INFINITY,
                static_min: f64::INFINITY,
                ..Default::default()
            })
            .collect();
        ForceObs {
            dynamic: vec![0.0; n],
            exact: vec![0.0; outs.len()],
            statics: vec![0.0; outs.len()],
            loads: Vec::with_capacity(model.train.wheels.len()),
            static_loads: Vec::with_capacity(model.train.wheels.len()),
            fe: vec![0.0; n],
            lines,
            rows,
            correct: model.solver.static_correction,
            peaks,
            phi,
        }
    }

    /// Observe (q, F) at reported time t: `loads` (position, force) the forces on the bridge
    /// (F their modal forces), `static_loads` the train's static loads at the same instant
    /// for the static extremes (None: `loads` themselves, as for moving forces).
    pub(crate) fn observe(
        &mut self,
        model: &Model,
        t: f64,
        q: &[f64],
        fe: &[f64],
        loads: &[(f64, f64)],
        static_loads: Option<&[(f64, f64)]>,
    ) {
        let br = &model.bridge;
        self.lines.eval(loads, &mut self.exact);
        match static_loads {
            Some(s) => self.lines.eval(s, &mut self.statics),
            None => self.statics.copy_from_slice(&self.exact),
        }
        // the mode-acceleration form's modal part, or the plain modal coordinates
        for (j, d) in self.dynamic.iter_mut().enumerate() {
            *d = if self.correct {
                q[j] - fe[j] / (br.modal_mass_kg[j] * br.omega[j] * br.omega[j])
            } else {
                q[j]
            };
        }
        for (((p, row), &exact), &st) in self
            .peaks
            .iter_mut()
            .zip(&self.rows)
            .zip(&self.exact)
            .zip(&self.statics)
        {
            let static_part = if self.correct { exact } else { 0.0 };
            let y = static_part
                + row
                    .iter()
                    .zip(&self.dynamic)
                    .map(|(r, d)| r * d)
                    .sum::<f64>();
            if y > p.max {
                (p.max, p.time_of_max_s) = (y, t);
            }
            if y < p.min {
                (p.min, p.time_of_min_s) = (y, t);
            }
            p.static_max = p.static_max.max(st);
            p.static_min = p.static_min.min(st);
        }
    }

    /// Observe an instant of a coupled (Newmark) passage: the wheels on the bridge at
    /// simulation time `t_sim` press on it with their contact forces `contact` (positive
    /// downward); their modal forces F_j = Σ_k N_k φ_j(x_k).
    pub(crate) fn observe_wheels(&mut self, model: &Model, t_sim: f64, q: &[f64], contact: &[f64]) {
        let br = &model.bridge;
        self.loads.clear();
        self.static_loads.clear();
        self.fe.iter_mut().for_each(|f| *f = 0.0);
        for (k, x) in wheels_on_bridge(model, t_sim) {
            self.loads.push((x, contact[k]));
            self.static_loads
                .push((x, model.train.wheels[k].static_load_n));
            br.shapes(x, &mut self.phi);
            for (f, p) in self.fe.iter_mut().zip(&self.phi) {
                *f += contact[k] * p;
            }
        }
        self.observe_gathered(model, t_sim, q);
    }

    /// [`ForceObs::observe`] of the loads, static loads and modal forces gathered in the
    /// scratch vectors (`loads`, `static_loads`, `fe`) at simulation time `t_sim`.
    fn observe_gathered(&mut self, model: &Model, t_sim: f64, q: &[f64]) {
        let (loads, statics, fe) = (
            std::mem::take(&mut self.loads),
            std::mem::take(&mut self.static_loads),
            std::mem::take(&mut self.fe),
        );
        self.observe(
            model,
            t_sim - model.t_shift_s,
            q,
            &fe,
            &loads,
            Some(&statics),
        );
        (self.loads, self.static_loads, self.fe) = (loads, statics, fe);
    }

    /// Observe an instant of a passage on a track layer: the deck carries the forces of the
    /// seats on it, `deck` (position, force, positive downward); the static extremes are those
    /// of the train's static axle loads on the bridge at the same instant.
    pub(crate) fn observe_deck_loads(
        &mut self,
        model: &Model,
        t_sim: f64,
        q: &[f64],
        deck: &[(f64, f64)],
    ) {
        let br = &model.bridge;
        self.loads.clear();
        self.static_loads.clear();
        self.fe.iter_mut().for_each(|f| *f = 0.0);
        for (k, x) in wheels_on_bridge(model, t_sim) {
            self.static_loads
                .push((x, model.train.wheels[k].static_load_n));
        }
        for &(x, f) in deck {
            self.loads.push((x, f));
            br.shapes(x, &mut self.phi);
            for (fe, p) in self.fe.iter_mut().zip(&self.phi) {
                *fe += f * p;
            }
        }
        self.observe_gathered(model, t_sim, q);
    }

    /// What the exact modal solver needs to form the outputs itself: the influence lines, each
    /// output's row over the modes (r_ij) and whether the static correction applies.
    pub(crate) fn parts(&self) -> (&InfluenceLines, &[Vec<f64>], bool) {
        (&self.lines, &self.rows, self.correct)
    }

    /// Set output i's static extremes (the exact ones over every train position, which the
    /// exact modal solver knows from the output's static trace).
    pub(crate) fn set_static_extremes(&mut self, i: usize, max: f64, min: f64) {
        self.peaks[i].static_max = max;
        self.peaks[i].static_min = min;
    }

    /// The peaks of every output, in the order of the bridge's quantities.
    pub(crate) fn into_peaks(self) -> Vec<crate::observe::response::ForcePeak> {
        self.peaks
    }
}

/// The wheels on the bridge at simulation time `t_sim`, with their positions: a wheel at a bridge
/// end (the instant of an event, within rounding) counts as on it, at the end — its influence is
/// the limit from inside, as the exact solver takes it there.
fn wheels_on_bridge(model: &Model, t_sim: f64) -> impl Iterator<Item = (usize, f64)> + '_ {
    let length = model.bridge.length_m;
    (0..model.train.wheels.len()).filter_map(move |k| {
        let x = model.wheel_x(k, t_sim);
        (-1e-9..=length + 1e-9)
            .contains(&x)
            .then(|| (k, x.clamp(0.0, length)))
    })
}
