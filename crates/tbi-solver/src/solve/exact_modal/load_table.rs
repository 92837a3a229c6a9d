//! The modal load of a train of moving forces as a function of its position: what the exact
//! solver integrates on modes that are not sines (a continuous deck).
//!
//! F_j(s) = Σ_k P_k φ_j(s − d_k) over the axles on the deck, s the front axle's position and
//! d_k each axle's distance behind it, does not depend on the speed: the passage at speed v
//! reads F_j(x₀ + v t) and its rate v F′_j. The table holds F_j and F′_j at nodes along s —
//! every position where an axle crosses a support (F′ jumps there: the node keeps the rate on
//! either side) and, between two of them, equal divisions no longer than the sub-step
//! `max_advance_m` — and the load between two nodes is their cubic Hermite interpolant, whose
//! error is bounded as in the module above ((Δs β)⁴/384 of the force of the highest mode).
//! Before the first axle reaches the deck and after the last has left, the load is zero.
//!
//! Built once, the table serves every speed of the same train on the same deck: a passage
//! costs no mode-shape evaluation beyond it.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use crate::model::bridge::Bridge;
use crate::model::track::{inside, Side, EDGE_TOL_M};
use crate::model::Model;
use crate::numeric::{hermite, hermite_rates};

/// The modal forces F_j(s) and their rates F′_j(s) = dF_j/ds at the nodes (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalLoad {
    n: usize,
    /// The nodes' front-axle positions, increasing \[m\].
    s_m: Vec<f64>,
    /// Whether an axle crosses a support at the node.
    event: Vec<bool>,
    /// F_j at node k, `k n + j` \[N\].
    f: Vec<f64>,
    /// F′_j on the piece before node k and on the piece after it \[N/m\].
    d_before: Vec<f64>,
    d_after: Vec<f64>,
}

impl ModalLoad {
    /// The table of `model`'s train on its deck, nodes at most `max_advance_m` apart.
    pub fn new(model: &Model, max_advance_m: f64) -> ModalLoad {
        let br = &model.bridge;
        let n = model.modes();
        let supports: Vec<f64> = std::iter::once(0.0)
            .chain(br.spans.iter().map(|s| s.end_m()))
            .collect();
        let mut events: Vec<f64> = model
            .train
            .wheels
            .iter()
            .flat_map(|w| supports.iter().map(move |p| p + w.offset_m))
            .collect();
        events.sort_by(f64::total_cmp);
        events.dedup_by(|a, b| (*a - *b).abs() <= EDGE_TOL_M);
        let mut s_m = Vec::new();
        let mut event = Vec::new();
        for w in events.windows(2) {
            let parts = ((w[1] - w[0]) / max_advance_m).ceil().max(1.0) as usize;
            for i in 0..parts {
                s_m.push(w[0] + (w[1] - w[0]) * i as f64 / parts as f64);
                event.push(i == 0);
            }
        }
        if let Some(&last) = events.last() {
            s_m.push(last);
            event.push(true);
        }
        let mut t = ModalLoad {
            n,
            f: vec![0.0; s_m.len() * n],
            d_before: vec![0.0; s_m.len() * n],
            d_after: vec![0.0; s_m.len() * n],
            s_m,
            event,
        };
        let mut scratch = vec![0.0; 3 * n];
        let mut f_before = vec![0.0; n];
        for k in 0..t.s_m.len() {
            let rows = k * n..(k + 1) * n;
            let s = t.s_m[k];
            axle_sums(
                model,
                s,
                Side::Right,
                &mut scratch,
                &mut t.f[rows.clone()],
                &mut t.d_after[rows.clone()],
            );
            if t.event[k] {
                // the rate on the piece before (F itself is continuous, φ = 0 at a support:
                // only the rate is kept)
                axle_sums(
                    model,
                    s,
                    Side::Left,
                    &mut scratch,
                    &mut f_before,
                    &mut t.d_before[rows],
                );
            } else {
                let (after, before) = (&t.d_after, &mut t.d_before);
                before[rows.clone()].copy_from_slice(&after[rows]);
            }
        }
        t
    }

    /// The nodes' positions \[m\].
    pub fn nodes_m(&self) -> &[f64] {
        &self.s_m
    }

    /// Whether an axle crosses a support at node k.
    pub fn is_event(&self, k: usize) -> bool {
        self.event[k]
    }

    /// The piece holding s (None before the first node and after the last), a node counted
    /// on `side` of it; `hint` is where the last search ended (a walk along increasing s is a
    /// comparison or two a call).
    pub fn piece_at(&self, hint: &mut usize, s: f64, side: Side) -> Option<usize> {
        let nodes = &self.s_m;
        let mut k = (*hint).min(nodes.len());
        // back over every node above s (and, for the left side, at it)
        while k > 0
            && (nodes[k - 1] > s + EDGE_TOL_M
                || (side == Side::Left && nodes[k - 1] >= s - EDGE_TOL_M))
        {
            k -= 1;
        }
        // the first node above s (Right) or at or above it (Left)
        while k < nodes.len()
            && (nodes[k] < s - EDGE_TOL_M
                || (side == Side::Right && (nodes[k] - s).abs() <= EDGE_TOL_M))
        {
            k += 1;
        }
        *hint = k;
        (k > 0 && k < nodes.len()).then(|| k - 1)
    }

    /// F_j and F′_j at s on piece `piece` (between nodes `piece` and `piece + 1`; None: before
    /// the first node or after the last, where the load is zero), by the piece's cubic Hermite
    /// interpolant (also a hair outside the piece, where a step ends within the schedule's
    /// snap of a node).
    pub fn eval(&self, piece: Option<usize>, s: f64, f: &mut [f64], d: &mut [f64]) {
        let n = self.n;
        let Some(p) = piece.filter(|&p| p + 1 < self.s_m.len()) else {
            f[..n].fill(0.0);
            d[..n].fill(0.0);
            return;
        };
        let (s0, s1) = (self.s_m[p], self.s_m[p + 1]);
        let (h, u) = (s1 - s0, (s - s0) / (s1 - s0));
        let (w, g) = (hermite(u, h), hermite_rates(u, h));
        let (fa, da) = (
            &self.f[p * n..(p + 1) * n],
            &self.d_after[p * n..(p + 1) * n],
        );
        let (fb, db) = (
            &self.f[(p + 1) * n..(p + 2) * n],
            &self.d_before[(p + 1) * n..(p + 2) * n],
        );
        for j in 0..n {
            f[j] = w[0] * fa[j] + w[1] * da[j] + w[2] * fb[j] + w[3] * db[j];
            d[j] = g[0] * fa[j] + g[1] * da[j] + g[2] * fb[j] + g[3] * db[j];
        }
    }
}

/// Σ_k P_k φ_j(x_k) and Σ_k P_k φ′_j(x_k) over the axles on the deck with the front axle at s
/// (an axle on a support counted on `side` of it, as the kinematics count it).
fn axle_sums(model: &Model, s: f64, side: Side, scratch: &mut [f64], f: &mut [f64], d: &mut [f64]) {
    let br = &model.bridge;
    let n = model.modes();
    f[..n].fill(0.0);
    d[..n].fill(0.0);
    let (phi, rest) = scratch.split_at_mut(n);
    let (dphi, ddphi) = rest.split_at_mut(n);
    for w in &model.train.wheels {
        let x = s - w.offset_m;
        if !inside(x, 0.0, br.length_m, side) {
            continue;
        }
        br.shapes3_in_span(br.span_on_side(x, side), x, phi, dphi, ddphi);
        for j in 0..n {
            f[j] += w.static_load_n * phi[j];
            d[j] += w.static_load_n * dphi[j];
        }
    }
}

/// What a load table is a function of: the deck's shapes, the axles (distance behind the
/// front, static load) and the node spacing (the axles and the spacing compared bit for bit,
/// the shapes as equal values, [`Bridge::same_shapes`]).
#[derive(Debug, Clone)]
struct LoadKey {
    bridge: Bridge,
    axles: Vec<(u64, u64)>,
    spacing: u64,
}

impl LoadKey {
    fn of(model: &Model, spacing_m: f64) -> LoadKey {
        LoadKey {
            bridge: model.bridge.clone(),
            axles: model
                .train
                .wheels
                .iter()
                .map(|w| (w.offset_m.to_bits(), w.static_load_n.to_bits()))
                .collect(),
            spacing: spacing_m.to_bits(),
        }
    }

    /// Whether the table of `model` with nodes `spacing_m` apart is this key's.
    fn matches(&self, model: &Model, spacing_m: f64) -> bool {
        self.spacing == spacing_m.to_bits()
            && self.axles.len() == model.train.wheels.len()
            && self
                .axles
                .iter()
                .zip(&model.train.wheels)
                .all(|(a, w)| *a == (w.offset_m.to_bits(), w.static_load_n.to_bits()))
            && self.bridge.same_shapes(&model.bridge)
    }
}

/// Load tables shared by the passages of a study: the same train on the same deck at every
/// speed (and every mass variant whose shapes come out the same bits) reads one table. The
/// `capacity` tables used last are kept, within [`LoadCache::BUDGET_BYTES`] (a table larger
/// than that serves its own passage only). A table is a function of its key alone, so a
/// passage's numbers do not depend on which passage built it, nor on the order they ran in.
#[derive(Debug)]
pub struct LoadCache {
    capacity: usize,
    entries: Mutex<VecDeque<(LoadKey, Arc<ModalLoad>)>>,
}

impl Default for LoadCache {
    fn default() -> LoadCache {
        LoadCache::new(16)
    }
}

impl ModalLoad {
    /// The memory the table holds \[bytes\].
    pub fn bytes(&self) -> usize {
        8 * (self.s_m.len() + self.f.len() + self.d_before.len() + self.d_after.len())
            + self.event.len()
    }
}

impl LoadCache {
    /// The most memory the kept tables hold together \[bytes\].
    pub const BUDGET_BYTES: usize = 256 << 20;

    /// A cache of at most `capacity` tables (at least one).
    pub fn new(capacity: usize) -> LoadCache {
        LoadCache {
            capacity: capacity.max(1),
            entries: Mutex::new(VecDeque::new()),
        }
    }

    /// The table of `model`'s train on its deck with nodes `spacing_m` apart: the kept one,
    /// else built (outside the lock) and kept.
    pub(crate) fn get(&self, model: &Model, spacing_m: f64) -> Arc<ModalLoad> {
        {
            let mut e = self.entries.lock().unwrap_or_else(|p| p.into_inner());
            if let Some(i) = e.iter().position(|(k, _)| k.matches(model, spacing_m)) {
                let hit = e.remove(i).expect("present");
                let table = hit.1.clone();
                e.push_front(hit);
                return table;
            }
        }
        let table = Arc::new(ModalLoad::new(model, spacing_m));
        let mut e = self.entries.lock().unwrap_or_else(|p| p.into_inner());
        if table.bytes() <= Self::BUDGET_BYTES
            && !e.iter().any(|(k, _)| k.matches(model, spacing_m))
        {
            e.push_front((LoadKey::of(model, spacing_m), table.clone()));
            e.truncate(self.capacity);
            // the oldest out until the rest fits the budget
            while e.iter().map(|(_, t)| t.bytes()).sum::<usize>() > Self::BUDGET_BYTES {
                e.pop_back();
            }
        }
        table
    }

    /// How many tables are kept.
    pub fn len(&self) -> usize {
        self.entries.lock().unwrap_or_else(|p| p.into_inner()).len()
    }

    /// Whether no table is kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The piece of a position does not depend on where the last search ended.
    #[test]
    fn the_piece_of_a_position_is_the_same_from_any_hint() {
        let t = ModalLoad {
            n: 1,
            s_m: vec![0.0, 1.0, 2.0, 3.0],
            event: vec![true, false, true, true],
            f: vec![0.0; 4],
            d_before: vec![0.0; 4],
            d_after: vec![0.0; 4],
        };
        let cases = [
            (-0.5, Side::Right, None),
            (0.0, Side::Left, None),
            (0.0, Side::Right, Some(0)),
            (0.5, Side::Left, Some(0)),
            (1.0, Side::Left, Some(0)),
            (1.0, Side::Right, Some(1)),
            (1.0 + 1e-12, Side::Left, Some(0)),
            (2.5, Side::Right, Some(2)),
            (3.0, Side::Left, Some(2)),
            (3.0, Side::Right, None),
            (4.0, Side::Left, None),
        ];
        for (s, side, want) in cases {
            for hint in 0..=5 {
                let mut h = hint;
                assert_eq!(
                    t.piece_at(&mut h, s, side),
                    want,
                    "s {s}, {side:?}, hint {hint}"
                );
            }
        }
    }
}
