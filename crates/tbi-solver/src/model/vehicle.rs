//! Vehicles as units of rigid bodies on wheels that stay on the rail.
//!
//! Every model is a list of *units* (d DOFs each: 6 for a 10-DOF car, 4n + 2 for an
//! articulated set of n bodies, 1 for a sprung mass; a group of moving loads has one padding
//! DOF, decoupled with unit mass and stiffness, that stays at zero) and *wheels*. Vehicle DOFs
//! are measured from static equilibrium on a rigid smooth rail, so gravity and the static
//! spring preloads cancel; the weight reaches the bridge once, through the static wheel loads
//! R_k.
//!
//! A wheel k at x_k = x_front − o_k has z_wk = w(x_k) + r(x_k) and is tied to its unit by a
//! spring k₁ and damper c₁ to the point z = e_kᵀ x of the unit (e_k the attachment pattern).
//! Its contact force on the rail (downward) is
//!
//! N_k = R_k − m_w z̈_wk + k₁(e_kᵀx − z_wk) + c₁(e_kᵀẋ − ż_wk).
//!
//! The 10-DOF car (`docs/model.md`; the paper's Fig. 1): DOFs x = \[z₀, θ₀, z₁, θ₁, z₂, θ₂\]
//! (body bounce/pitch, front bogie, rear bogie), four wheelsets constrained to the rail.
//! A point at s metres ahead of a body's centre of gravity moves z + s·θ (θ > 0 = nose down).
//! Secondary (body–bogie) springs k₂, c₂ link the body at the bogie centres to the bogies;
//! primary (bogie–wheelset) springs k₁, c₁ link each bogie at its axles to the wheelsets.
//!
//! The articulated set of n bodies: DOFs \[z_b0, θ_b0, …, z_b(n−1), θ_b(n−1), z_g0, θ_g0, …,
//! z_gn, θ_gn\] (bodies, then bogies, front to rear); body i rests through one secondary
//! link each on bogie i (its front pivot, a·l_p ahead of its centre of gravity) and bogie
//! i + 1 (its rear pivot, (1 − a)·l_p behind), so an inner bogie has two secondary links.

use std::ops::Range;

use nalgebra::{DMatrix, DVector};

use crate::input::params::{
    ArticulatedParams, AxleLoads, AxleMasses, Car10Params, SprungMassParams, TrainParams,
    UnitModel, VehicleParams, GRAVITY_M_S2,
};

/// One rigid-body unit (car, articulated set, sprung mass, or a carrier of moving loads).
#[derive(Debug, Clone)]
pub struct Unit {
    /// Number of DOFs d (≥ 1; a carrier of moving loads has one padding DOF).
    pub dofs: usize,
    /// Offset of the unit's first DOF among the vehicle DOFs.
    pub offset: usize,
    /// d × d mass, damping and stiffness matrices (symmetric).
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    /// Indices of this unit's wheels in [`Train::wheels`].
    pub wheels: Range<usize>,
}

/// One wheel (wheelset) in permanent contact.
#[derive(Debug, Clone)]
pub struct Wheel {
    pub unit: usize,
    /// Distance behind the train's first axle \[m\].
    pub offset_m: f64,
    /// Wheel (unsprung) mass m_w \[kg\].
    pub mass_kg: f64,
    /// Primary stiffness k₁ \[N/m\].
    pub stiffness_n_m: f64,
    /// Primary damping c₁ \[N·s/m\].
    pub damping_n_s_m: f64,
    /// Attachment pattern e_k in the unit's DOFs.
    pub attach: Attach,
    /// Static load R_k \[N\].
    pub static_load_n: f64,
}

/// An attachment pattern e_k with at most two non-zero entries (a bogie's bounce and pitch, or
/// a sprung mass's bounce) as (DOF, coefficient) pairs in the unit's DOFs; a padding pair has
/// coefficient 0 (and DOF 0, which every unit has).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attach {
    pub dof: [usize; 2],
    pub coef: [f64; 2],
}

impl Attach {
    /// No attachment (a moving load).
    pub const NONE: Attach = Attach {
        dof: [0; 2],
        coef: [0.0; 2],
    };

    /// z + s·θ of the body whose bounce is DOF `bounce` and pitch DOF `bounce + 1`.
    pub fn point(bounce: usize, s: f64) -> Attach {
        Attach {
            dof: [bounce, bounce + 1],
            coef: [1.0, s],
        }
    }

    /// e_kᵀ x for a unit's DOFs `x`.
    #[inline]
    pub fn dot(&self, x: &[f64]) -> f64 {
        self.coef[0] * x[self.dof[0]] + self.coef[1] * x[self.dof[1]]
    }

    /// The dense pattern in `d` DOFs.
    pub fn dense(&self, d: usize) -> DVector<f64> {
        let mut e = DVector::zeros(d);
        for (dof, c) in self.dof.iter().zip(self.coef) {
            e[*dof] += c;
        }
        e
    }
}

/// A car body, for the riding-comfort metrics: which unit DOFs are its bounce and pitch, and
/// its first and last axle (the car is on the bridge from the first entering to the last
/// leaving).
#[derive(Debug, Clone, PartialEq)]
pub struct CarBody {
    pub unit: usize,
    /// Bounce DOF in the unit.
    pub bounce: usize,
    /// Pitch DOF in the unit (none for a sprung mass).
    pub pitch: Option<usize>,
    /// First and last axle of the body behind the train's first axle \[m\].
    pub axles_m: (f64, f64),
}

/// A train of units.
#[derive(Debug, Clone)]
pub struct Train {
    pub units: Vec<Unit>,
    pub wheels: Vec<Wheel>,
    /// The car bodies, front to rear (none for moving loads).
    pub bodies: Vec<CarBody>,
    /// Load period d \[m\] for critical speeds (car period, or None for one axle group).
    pub period_m: Option<f64>,
}

impl Train {
    /// Build from resolved parameters.
    pub fn new(p: &VehicleParams) -> Train {
        let body = match p {
            VehicleParams::MovingForce(a) => axle_loads(a),
            VehicleParams::MovingMass(AxleMasses { axles_m, masses_kg }) => {
                let mut b = axle_loads(&AxleLoads {
                    axles_m: axles_m.clone(),
                    loads_n: masses_kg.iter().map(|m| m * GRAVITY_M_S2).collect(),
                });
                for (axle, m) in b.axles.iter_mut().zip(masses_kg) {
                    axle.mass_kg = *m;
                }
                b
            }
            VehicleParams::SprungMass(s) => sprung_mass(s),
            VehicleParams::Train(t) => return Self::units(t),
        };
        Self::assemble(&[(0.0, body)], None)
    }

    /// Every wheel's load spread over `points` (position relative to the wheel, positive
    /// behind it \[m\]; fraction of the load): one force per point, the train shifted so that
    /// the first point is at offset 0 (it reaches the bridge first). Only for wheels without
    /// inertia (moving forces); unchanged without points.
    pub fn distributed(mut self, points: &[(f64, f64)]) -> Train {
        if points.is_empty() {
            return self;
        }
        let shift = -points.iter().map(|p| p.0).fold(0.0, f64::min);
        let mut wheels = Vec::with_capacity(self.wheels.len() * points.len());
        for unit in &mut self.units {
            let first = wheels.len();
            for w in &self.wheels[unit.wheels.clone()] {
                debug_assert!(w.mass_kg == 0.0 && w.stiffness_n_m == 0.0);
                for &(dx, f) in points {
                    wheels.push(Wheel {
                        offset_m: w.offset_m + dx + shift,
                        static_load_n: w.static_load_n * f,
                        ..w.clone()
                    });
                }
            }
            unit.wheels = first..wheels.len();
        }
        self.wheels = wheels;
        self
    }

    /// A train of units front to rear, each unit's front axle `gap_m` behind the rear axle of
    /// the unit before it.
    fn units(t: &TrainParams) -> Train {
        let bodies: Vec<(f64, Body)> = t
            .unit_fronts_m()
            .into_iter()
            .zip(&t.units)
            .map(|(front, unit)| {
                let body = match &unit.model {
                    UnitModel::Car10(c) => car10(c),
                    UnitModel::Articulated(a) => articulated(a),
                    UnitModel::Axles(a) => axle_loads(a),
                };
                (front, body)
            })
            .collect();
        // A train of identical cars has a load period: the car length plus the gap (a group of
        // axle loads has none: its own spacing is what it is).
        let period_m = (t.units.windows(2).all(|w| w[0] == w[1])
            && matches!(t.units[0].model, UnitModel::Car10(_)))
        .then(|| t.units[0].model.axle_span_m() + t.units[0].gap_m);
        Self::assemble(&bodies, period_m)
    }

    /// Units from their body models, each with its first axle at `front` behind the train's.
    fn assemble(parts: &[(f64, Body)], period_m: Option<f64>) -> Train {
        let mut units = Vec::with_capacity(parts.len());
        let mut wheels = Vec::new();
        let mut bodies = Vec::new();
        let mut offset = 0;
        for (u, (front, body)) in parts.iter().enumerate() {
            let first = wheels.len();
            for (a, axle) in body.axles.iter().enumerate() {
                wheels.push(Wheel {
                    unit: u,
                    offset_m: front + axle.offset_m,
                    mass_kg: axle.mass_kg,
                    stiffness_n_m: axle.stiffness_n_m,
                    damping_n_s_m: axle.damping_n_s_m,
                    attach: axle.attach,
                    static_load_n: body.loads_n[a],
                });
            }
            for (bounce, pitch, axles) in &body.cars {
                bodies.push(CarBody {
                    unit: u,
                    bounce: *bounce,
                    pitch: *pitch,
                    axles_m: (
                        front + body.axles[axles.start].offset_m,
                        front + body.axles[axles.end - 1].offset_m,
                    ),
                });
            }
            let d = body.mass.nrows();
            units.push(Unit {
                dofs: d,
                offset,
                mass: body.mass.clone(),
                damping: body.damping.clone(),
                stiffness: body.stiffness.clone(),
                wheels: first..wheels.len(),
            });
            offset += d;
        }
        Train {
            units,
            wheels,
            bodies,
            period_m,
        }
    }

    /// Distance from the first to the last axle \[m\].
    pub fn length_m(&self) -> f64 {
        self.wheels.iter().map(|w| w.offset_m).fold(0.0, f64::max)
    }

    /// Total static load Σ R_k \[N\].
    pub fn total_load_n(&self) -> f64 {
        self.wheels.iter().map(|w| w.static_load_n).sum()
    }

    /// Every wheel's (offset behind the front \[m\], static load \[N\]).
    pub fn axle_loads(&self) -> Vec<(f64, f64)> {
        self.wheels
            .iter()
            .map(|w| (w.offset_m, w.static_load_n))
            .collect()
    }

    /// Whether the train has car bodies (cars, a sprung mass), not only moving loads.
    pub fn has_bodies(&self) -> bool {
        !self.bodies.is_empty()
    }

    /// Total number of vehicle DOFs.
    pub fn dofs(&self) -> usize {
        self.units.iter().map(|u| u.dofs).sum()
    }

    /// The largest unit's number of DOFs.
    pub fn max_unit_dofs(&self) -> usize {
        self.units.iter().map(|u| u.dofs).max().unwrap_or(0)
    }
}

/// One axle of a unit's body model.
struct BodyAxle {
    offset_m: f64,
    mass_kg: f64,
    stiffness_n_m: f64,
    damping_n_s_m: f64,
    attach: Attach,
}

/// The matrices, axles, static axle loads and car bodies of one unit.
struct Body {
    mass: DMatrix<f64>,
    damping: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    axles: Vec<BodyAxle>,
    loads_n: Vec<f64>,
    /// (bounce DOF, pitch DOF, its axles) of each car body.
    cars: Vec<(usize, Option<usize>, Range<usize>)>,
}

impl Body {
    /// A body of `d` DOFs with the given diagonal mass and no springs yet.
    fn new(masses: &[f64]) -> Body {
        let d = masses.len();
        Body {
            mass: DMatrix::from_diagonal(&DVector::from_column_slice(masses)),
            damping: DMatrix::zeros(d, d),
            stiffness: DMatrix::zeros(d, d),
            axles: Vec::new(),
            loads_n: Vec::new(),
            cars: Vec::new(),
        }
    }

    /// A spring-damper (k, c) on the relative displacement gᵀx: K += k g gᵀ, C += c g gᵀ.
    fn link(&mut self, g: &[(usize, f64)], k: f64, c: f64) {
        for &(r, a) in g {
            for &(s, b) in g {
                self.stiffness[(r, s)] += k * a * b;
                self.damping[(r, s)] += c * a * b;
            }
        }
    }

    /// A wheelset under the bogie point `attach`, on its primary suspension (k₁, c₁).
    fn wheel(&mut self, offset_m: f64, mass_kg: f64, k1: f64, c1: f64, attach: Attach) {
        let g: Vec<(usize, f64)> = attach
            .dof
            .iter()
            .zip(attach.coef)
            .filter(|(_, c)| *c != 0.0)
            .map(|(d, c)| (*d, c))
            .collect();
        self.link(&g, k1, c1);
        self.axles.push(BodyAxle {
            offset_m,
            mass_kg,
            stiffness_n_m: k1,
            damping_n_s_m: c1,
            attach,
        });
    }
}

/// Moving axle loads as a unit: one padding DOF (unit mass and stiffness, no coupling, stays
/// at zero), massless wheels attached to nothing.
fn axle_loads(a: &AxleLoads) -> Body {
    let mut b = Body::new(&[1.0]);
    b.stiffness[(0, 0)] = 1.0;
    for &o in &a.axles_m {
        b.axles.push(BodyAxle {
            offset_m: o,
            mass_kg: 0.0,
            stiffness_n_m: 0.0,
            damping_n_s_m: 0.0,
            attach: Attach::NONE,
        });
    }
    b.loads_n = a.loads_n.clone();
    b
}

/// One sprung mass m_v on k_v, c_v over an unsprung mass m_u (the paper's Fig. 3).
fn sprung_mass(p: &SprungMassParams) -> Body {
    let mut b = Body::new(&[p.mass_kg]);
    let attach = Attach {
        dof: [0, 0],
        coef: [1.0, 0.0],
    };
    b.wheel(
        0.0,
        p.unsprung_mass_kg,
        p.stiffness_n_m,
        p.damping_n_s_m,
        attach,
    );
    b.loads_n = vec![(p.mass_kg + p.unsprung_mass_kg) * GRAVITY_M_S2];
    b.cars.push((0, None, 0..1));
    b
}

/// The 10-DOF car.
fn car10(p: &Car10Params) -> Body {
    let (a0, a1) = (p.body_cg_ratio, p.bogie_cg_ratio);
    let (b0, b1) = (1.0 - a0, 1.0 - a1);
    let (l0, l1) = (p.bogie_distance_m, p.axle_spacing_m);
    let (m0, i0, m1, i1) = (
        p.body_mass_kg,
        p.body_pitch_inertia_kg_m2,
        p.bogie_mass_kg,
        p.bogie_pitch_inertia_kg_m2,
    );
    let mut b = Body::new(&[m0, i0, m1, i1, m1, i1]);
    let (k2, c2) = (p.secondary_stiffness_n_m, p.secondary_damping_n_s_m);
    // Secondary links: body point (z₀ + d θ₀) minus bogie bounce; d = +a₀l₀ front, −b₀l₀ rear.
    b.link(&[(0, 1.0), (1, a0 * l0), (2, -1.0)], k2, c2);
    b.link(&[(0, 1.0), (1, -b0 * l0), (4, -1.0)], k2, c2);
    // Primary links: bogie point z_b + σ θ_b; σ = +a₁l₁ (leading axle), −b₁l₁ (trailing).
    let offsets = p.axle_offsets_m();
    let (k1, c1, mw) = (
        p.primary_stiffness_n_m,
        p.primary_damping_n_s_m,
        p.wheelset_mass_kg,
    );
    for (a, (bogie, sigma)) in [(2, a1 * l1), (2, -b1 * l1), (4, a1 * l1), (4, -b1 * l1)]
        .into_iter()
        .enumerate()
    {
        b.wheel(offsets[a], mw, k1, c1, Attach::point(bogie, sigma));
    }
    b.loads_n = p.static_axle_loads_n().to_vec();
    b.cars.push((0, Some(1), 0..4));
    b
}

/// The articulated set (module docs): n bodies on n + 1 bogies.
fn articulated(p: &ArticulatedParams) -> Body {
    let n = p.bodies;
    let a = p.body_cg_ratio;
    let (lp, l1) = (p.pivot_spacing_m, p.axle_spacing_m);
    let mut masses = Vec::with_capacity(4 * n + 2);
    for _ in 0..n {
        masses.extend([p.body_mass_kg, p.body_pitch_inertia_kg_m2]);
    }
    for _ in 0..=n {
        masses.extend([p.bogie_mass_kg, p.bogie_pitch_inertia_kg_m2]);
    }
    let mut b = Body::new(&masses);
    let bogie = |j: usize| 2 * n + 2 * j;
    let (k2, c2) = (p.secondary_stiffness_n_m, p.secondary_damping_n_s_m);
    for i in 0..n {
        let body = 2 * i;
        b.link(&[(body, 1.0), (body + 1, a * lp), (bogie(i), -1.0)], k2, c2);
        b.link(
            &[
                (body, 1.0),
                (body + 1, -(1.0 - a) * lp),
                (bogie(i + 1), -1.0),
            ],
            k2,
            c2,
        );
    }
    let offsets = p.axle_offsets_m();
    for j in 0..=n {
        for (s, sigma) in [0.5 * l1, -0.5 * l1].into_iter().enumerate() {
            b.wheel(
                offsets[2 * j + s],
                p.wheelset_mass_kg,
                p.primary_stiffness_n_m,
                p.primary_damping_n_s_m,
                Attach::point(bogie(j), sigma),
            );
        }
    }
    b.loads_n = p.static_axle_loads_n();
    for i in 0..n {
        b.cars.push((2 * i, Some(2 * i + 1), 2 * i..2 * i + 4));
    }
    b
}
