//! The track between wheel and deck (`track.structure`): the rail an Euler–Bernoulli beam on
//! discrete rail seats, each seat a pad (spring–damper) to a sleeper mass, for ballasted track
//! a ballast spring–damper to a ballast mass, and under the lowest mass a layer to the ground
//! (the approaches) or to the deck (the bridge, through its modes).
//!
//! The rail runs from −approach to L + approach (L the bridge length; each end rounded out to a
//! whole number of spacings from the bridge's left end, where a seat sits), its ends free, a
//! seat every a (the sleeper spacing) and two Hermite elements per spacing
//! (a node at every seat and one midway): EI w'''' + m ẅ = loads, w positive downward, θ = w′.
//! The unknowns (`dofs`, from the unloaded track's equilibrium under its own weight) are, node
//! by node, w and θ, then at a seat node its sleeper and ballast displacements: a symmetric
//! band of half-width 3 + (unknowns per seat), solved as such (never dense). A seat on the
//! bridge (0 ≤ x ≤ L) pulls the deck at its position with its bottom layer's force
//! k_d (y_b − w_d(x_s)) + c_d (ẏ_b − ẇ_d(x_s)), w_d = Σ_j φ_j(x_s) q_j: the track block couples to
//! the modes through those seats only ([`TrackLayer::deck_seats`]).

use nalgebra::DMatrix;

use crate::input::params::{Layer, TrackStructureParams};
use crate::model::bridge::Bridge;
use crate::numeric::banded::SymBanded;

/// Rail elements per sleeper spacing.
pub const ELEMENTS_PER_SPACING: usize = 2;

/// The track layer of one passage: its geometry, unknowns and constant matrices.
#[derive(Debug, Clone)]
pub struct TrackLayer {
    pub params: TrackStructureParams,
    /// The rail's left end (its first node and seat) \[m\].
    pub x0_m: f64,
    /// Element length a / [`ELEMENTS_PER_SPACING`] \[m\].
    pub element_m: f64,
    /// The w unknown of every rail node (θ follows it).
    pub node_dof: Vec<usize>,
    /// Per seat: its position \[m\], its node, its sleeper and ballast unknowns.
    pub seats: Vec<Seat>,
    /// The seats on the bridge: (seat index, the mode shapes φ_j at the seat).
    pub deck_seats: Vec<(usize, Vec<f64>)>,
    /// Mass, damping and stiffness of the track unknowns (the bottom layers' own terms
    /// included).
    pub mass: SymBanded,
    pub damping: SymBanded,
    pub stiffness: SymBanded,
    /// What the deck seats add to the modal damping and stiffness: Σ c_d φ φᵀ, Σ k_d φ φᵀ.
    pub modal_damping: DMatrix<f64>,
    pub modal_stiffness: DMatrix<f64>,
}

/// A rail seat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seat {
    pub x_m: f64,
    pub node: usize,
    pub sleeper: usize,
    pub ballast: Option<usize>,
    /// Its bottom layer: the subgrade's or (on the bridge) the deck layer's.
    pub bottom: Layer,
    pub on_bridge: bool,
    /// Its entry in [`TrackLayer::deck_seats`] (a seat on the bridge).
    pub deck: Option<usize>,
}

impl Seat {
    /// The unknown its bottom layer holds: the ballast, else the sleeper.
    pub fn lowest(&self) -> usize {
        self.ballast.unwrap_or(self.sleeper)
    }
}

impl TrackLayer {
    /// The track of `p` under a bridge of length `bridge.length_m` (`bridge` None: no bridge,
    /// every seat on the ground), the rail from −approach to length + approach.
    pub fn new(p: &TrackStructureParams, bridge: Option<&Bridge>) -> TrackLayer {
        let length = bridge.map_or(0.0, |b| b.length_m);
        let a = p.sleeper_spacing_m;
        // a seat at the bridge's left end, whole spacings from there to both rail ends
        let left = (p.approach_m / a - 1e-9).ceil();
        let x0 = -left * a;
        let nseats = left as usize + ((length + p.approach_m) / a - 1e-9).ceil() as usize + 1;
        let nnodes = (nseats - 1) * ELEMENTS_PER_SPACING + 1;
        let per_seat = if p.ballast.is_some() { 2 } else { 1 };
        let mut node_dof = Vec::with_capacity(nnodes);
        let mut seats = Vec::with_capacity(nseats);
        let mut next = 0;
        for i in 0..nnodes {
            node_dof.push(next);
            next += 2;
            if i % ELEMENTS_PER_SPACING == 0 {
                let x = x0 + (i / ELEMENTS_PER_SPACING) as f64 * a;
                let on_bridge = bridge.is_some() && (0.0..=length).contains(&x);
                seats.push(Seat {
                    x_m: x,
                    node: i,
                    sleeper: next,
                    ballast: p.ballast.map(|_| next + 1),
                    bottom: if on_bridge { p.deck_layer } else { p.subgrade },
                    on_bridge,
                    deck: None,
                });
                next += per_seat;
            }
        }
        let n = next;
        let band = 3 + per_seat;
        let (mut m, mut c, mut k) = (
            SymBanded::zeros(n, band),
            SymBanded::zeros(n, band),
            SymBanded::zeros(n, band),
        );
        let le = a / ELEMENTS_PER_SPACING as f64;
        let (ke, me) = rail_element(
            p.rail_bending_stiffness_n_m2,
            p.rail_mass_per_length_kg_m,
            le,
        );
        for e in 0..nnodes - 1 {
            let d = [
                node_dof[e],
                node_dof[e] + 1,
                node_dof[e + 1],
                node_dof[e + 1] + 1,
            ];
            for r in 0..4 {
                for s in 0..=r {
                    k.add(d[r], d[s], ke[r][s]);
                    m.add(d[r], d[s], me[r][s]);
                }
            }
        }
        let spring = |mat: &mut SymBanded, i: usize, j: usize, v: f64| {
            mat.add(i, i, v);
            mat.add(j, j, v);
            mat.add(i, j, -v);
        };
        let modes = bridge.map_or(0, |b| b.modes());
        let mut deck_seats = Vec::new();
        let mut modal_damping = DMatrix::zeros(modes, modes);
        let mut modal_stiffness = DMatrix::zeros(modes, modes);
        for (si, s) in seats.iter().enumerate() {
            let w = node_dof[s.node];
            spring(&mut k, w, s.sleeper, p.pad.stiffness_n_m);
            spring(&mut c, w, s.sleeper, p.pad.damping_n_s_m);
            m.add(s.sleeper, s.sleeper, p.sleeper_mass_kg);
            if let (Some(b), Some((mb, layer))) = (s.ballast, p.ballast) {
                spring(&mut k, s.sleeper, b, layer.stiffness_n_m);
                spring(&mut c, s.sleeper, b, layer.damping_n_s_m);
                m.add(b, b, mb);
            }
            let low = s.lowest();
            k.add(low, low, s.bottom.stiffness_n_m);
            c.add(low, low, s.bottom.damping_n_s_m);
            if s.on_bridge {
                let b = bridge.expect("a seat on the bridge");
                let mut phi = vec![0.0; modes];
                b.shapes(s.x_m, &mut phi);
                for i in 0..modes {
                    for j in 0..modes {
                        modal_stiffness[(i, j)] += s.bottom.stiffness_n_m * phi[i] * phi[j];
                        modal_damping[(i, j)] += s.bottom.damping_n_s_m * phi[i] * phi[j];
                    }
                }
                deck_seats.push((si, phi));
            }
        }
        for (i, (si, _)) in deck_seats.iter().enumerate() {
            seats[*si].deck = Some(i);
        }
        TrackLayer {
            params: *p,
            x0_m: x0,
            element_m: le,
            node_dof,
            seats,
            deck_seats,
            mass: m,
            damping: c,
            stiffness: k,
            modal_damping,
            modal_stiffness,
        }
    }

    /// Number of track unknowns.
    pub fn dofs(&self) -> usize {
        self.mass.size()
    }

    /// The rail's right end \[m\].
    pub fn x_end_m(&self) -> f64 {
        self.x0_m + (self.node_dof.len() - 1) as f64 * self.element_m
    }

    /// The four unknowns (w, θ of the element's nodes) and Hermite shape functions of the rail
    /// at `x` (the first or last element beyond the ends).
    #[inline]
    pub fn rail_shape(&self, x: f64) -> ([usize; 4], [f64; 4]) {
        let le = self.element_m;
        let ne = self.node_dof.len() - 1;
        let e = (((x - self.x0_m) / le).floor().max(0.0) as usize).min(ne - 1);
        let xi = (x - self.x0_m - e as f64 * le) / le;
        let (x2, x3) = (xi * xi, xi * xi * xi);
        let (a, b) = (self.node_dof[e], self.node_dof[e + 1]);
        (
            [a, a + 1, b, b + 1],
            [
                1.0 - 3.0 * x2 + 2.0 * x3,
                le * (xi - 2.0 * x2 + x3),
                3.0 * x2 - 2.0 * x3,
                le * (x3 - x2),
            ],
        )
    }

    /// The rail's deflection at `x` for track unknowns `u`.
    pub fn rail_at(&self, u: &[f64], x: f64) -> f64 {
        let (d, n) = self.rail_shape(x);
        (0..4).map(|i| n[i] * u[d[i]]).sum()
    }

    /// Per seat, the force in its pad and in the layer under its sleeper (the ballast's, or
    /// for slab track the bottom layer's), compression positive \[N\], for track unknowns
    /// `u`, `v` and the deck's deflection and velocity under each seat `deck(seat)`.
    pub fn seat_forces(
        &self,
        u: &[f64],
        v: &[f64],
        deck: impl Fn(usize) -> (f64, f64),
        mut each: impl FnMut(usize, f64, f64),
    ) {
        let p = &self.params;
        for (si, s) in self.seats.iter().enumerate() {
            let w = self.node_dof[s.node];
            let pad = p.pad.stiffness_n_m * (u[w] - u[s.sleeper])
                + p.pad.damping_n_s_m * (v[w] - v[s.sleeper]);
            let under = match (s.ballast, p.ballast) {
                (Some(b), Some((_, l))) => {
                    l.stiffness_n_m * (u[s.sleeper] - u[b])
                        + l.damping_n_s_m * (v[s.sleeper] - v[b])
                }
                _ => {
                    let (wd, vd) = if s.on_bridge { deck(si) } else { (0.0, 0.0) };
                    s.bottom.stiffness_n_m * (u[s.sleeper] - wd)
                        + s.bottom.damping_n_s_m * (v[s.sleeper] - vd)
                }
            };
            each(si, pad, under);
        }
    }
}

/// Stiffness and consistent mass of a Hermite beam element of length l (unknowns w₁, θ₁, w₂,
/// θ₂, θ = w′).
fn rail_element(ei: f64, m: f64, l: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let (l2, l3) = (l * l, l * l * l);
    let k = ei / l3;
    let ke = [
        [12.0 * k, 6.0 * l * k, -12.0 * k, 6.0 * l * k],
        [6.0 * l * k, 4.0 * l2 * k, -6.0 * l * k, 2.0 * l2 * k],
        [-12.0 * k, -6.0 * l * k, 12.0 * k, -6.0 * l * k],
        [6.0 * l * k, 2.0 * l2 * k, -6.0 * l * k, 4.0 * l2 * k],
    ];
    let c = m * l / 420.0;
    let me = [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
    ];
    (ke, me)
}
