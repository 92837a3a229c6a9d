//! A passage on a track layer ([`crate::model::track_layer`]): the wheels pressed by their
//! contact law on a rail that lies on discrete seats over the approaches and the bridge.
//!
//! The state has three blocks: the modes q (n), the units and wheels \[x; z\] as in
//! [`crate::solve::contact`], and the track unknowns t (rail w and θ at every node, sleepers,
//! ballast). Per wheel k the compression is δ_k = δ₀,k + z_k − N_k(x_k)·t − r_k − d_k (N_k the
//! rail's Hermite shape functions at the wheel): the deck no longer meets the wheels, it is
//! loaded by the bottom layers of the seats on it. Everything is linear but the contact
//! forces F_k, which load the wheel by −F_k and the rail by +F_k N_k: with g_k = e_{z_k} − N_k,
//!
//!   M a + C v + K u = f − Σ_k F_k g_k,   F_k = F(δ_k),   δ_k = δ₀,k + g_k·u − r_k − d_k.
//!
//! Newmark (the case's β, γ) with J₀ = M + γhC + βh²K: the accelerations at the step's end are
//! a = a₀ − Σ_l F_l J₀⁻¹g_l, a₀ = J₀⁻¹ b (b from the predictors), so that the compressions are
//! δ = δ_free − βh² A F with A_kl = g_k·J₀⁻¹g_l, and the step reduces to the W contact forces:
//! Newton on F − F(δ_free − βh² A F) = 0 with the Jacobian I + βh² diag(F′) A (W×W) until every
//! residual is below [`FORCE_TOLERANCE`] × the largest static wheel load, at least one
//! correction (a wheel off the rail has F = F′ = 0, its equation F = 0; no special case).
//!
//! J₀ is block diagonal, \[x; z\] apart from \[q; t\]: the small vehicle block by a dense LU; the
//! track block as a band bordered by the n modes (the deck seats' layers couple them): the band
//! by its Cholesky factor, then the n×n Schur complement S = A_qq − A_qt A_tt⁻¹ A_tq, factored
//! once per step length. J₀⁻¹g_l takes the vehicle block's column for z_l (once per step length)
//! and the track block's columns of the four rail unknowns under the wheel, kept while a wheel
//! is over them (a new column is one banded solve, every few steps per wheel). A step costs one
//! banded solve for a₀, the W×W system, and O(W·(n + n_t)) for a.
//!
//! The start is the static equilibrium of the train on the track (fixed-point iterations
//! between the track under the contact forces and the vehicles on their wheels, to 1e-13 of
//! the largest wheel load), at rest: a train at rest stays there to round-off.

use nalgebra::{DMatrix, DVector};

use crate::error::SolveError;
use crate::model::kinematics::Kinematics;
use crate::model::track::Side;
use crate::model::track_layer::TrackLayer;
use crate::model::Model;
use crate::numeric::banded::{BandedCholesky, SymBanded};
use crate::observe::response::{Recorder, TrackPeaks};
use crate::solve::contact::{
    linear_parts, static_loads, wheel_drop, SafetyTally, FORCE_TOLERANCE, MAX_ITERATIONS,
};
use crate::solve::newmark::Schedule;

/// The track block \[q; t\] of c_m M + c_c C + c_k K, factored: a band bordered by the modes.
pub(crate) struct Bordered {
    n: usize,
    nt: usize,
    band: BandedCholesky,
    /// A_tt⁻¹ A_tq, column-major (n columns of length n_t).
    y: Vec<f64>,
    /// Per column of `y`, the rows it is not negligible in: beyond them every entry is below
    /// 1e-17 of the column's largest (the deck's pull decays along the rail away from the
    /// bridge), and those products are skipped.
    y_rows: Vec<(usize, usize)>,
    schur: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    /// The coupling A_tq: per deck seat its lowest unknown, κ = c_c c_d + c_k k_d, and φ.
    coupling: Vec<(usize, f64, usize)>,
}

impl Bordered {
    /// Factor the track block of c_m M + c_c C + c_k K for the bridge of `model`.
    pub(crate) fn new(
        model: &Model,
        layer: &TrackLayer,
        (cm, cc, ck): (f64, f64, f64),
    ) -> Option<Bordered> {
        let n = model.modes();
        let nt = layer.dofs();
        let a_tt = SymBanded::zeros(nt, layer.stiffness.half_bandwidth())
            .plus_scaled(cm, &layer.mass)
            .plus_scaled(cc, &layer.damping)
            .plus_scaled(ck, &layer.stiffness);
        let chol = a_tt.cholesky()?;
        let coupling: Vec<(usize, f64, usize)> = layer
            .deck_seats
            .iter()
            .enumerate()
            .map(|(i, (si, _))| {
                let s = &layer.seats[*si];
                (
                    s.lowest(),
                    cc * s.bottom.damping_n_s_m + ck * s.bottom.stiffness_n_m,
                    i,
                )
            })
            .collect();
        // A_qq: the modal terms and what the deck seats add
        let br = &model.bridge;
        let mut a_qq = DMatrix::zeros(n, n);
        for j in 0..n {
            let w = br.omega[j];
            let mj = br.modal_mass_kg[j];
            a_qq[(j, j)] = cm * mj + cc * mj * 2.0 * br.xi[j] * w + ck * mj * w * w;
        }
        a_qq += cc * &layer.modal_damping + ck * &layer.modal_stiffness;
        let mut y = vec![0.0; n * nt];
        for j in 0..n {
            let col = &mut y[j * nt..(j + 1) * nt];
            for &(d, kappa, i) in &coupling {
                col[d] += -kappa * layer.deck_seats[i].1[j];
            }
            chol.solve_mut(col);
        }
        let y_rows = (0..n)
            .map(|j| {
                let col = &y[j * nt..(j + 1) * nt];
                let big = col.iter().fold(0.0f64, |m, x| m.max(x.abs())) * 1e-17;
                let lo = col.iter().position(|x| x.abs() > big).unwrap_or(0);
                let hi = col.iter().rposition(|x| x.abs() > big).map_or(0, |i| i + 1);
                (lo, hi.max(lo))
            })
            .collect();
        // S = A_qq − A_qt Y, (A_qt Y)_ij = Σ_s −κ_s φ_si Y_{d_s, j}
        let mut s = a_qq;
        for &(d, kappa, i) in &coupling {
            let phi = &layer.deck_seats[i].1;
            for c in 0..n {
                let ydj = y[c * nt + d];
                for r in 0..n {
                    s[(r, c)] += kappa * phi[r] * ydj;
                }
            }
        }
        Some(Bordered {
            n,
            nt,
            band: chol,
            y,
            y_rows,
            schur: s.lu(),
            coupling,
        })
    }

    /// Solve the track block for (r_q, r_t) in place.
    pub(crate) fn solve(&self, layer: &TrackLayer, rq: &mut [f64], rt: &mut [f64]) -> bool {
        let (n, nt) = (self.n, self.nt);
        self.band.solve_mut(rt);
        if n == 0 {
            return true;
        }
        for &(d, kappa, i) in &self.coupling {
            let phi = &layer.deck_seats[i].1;
            let yd = rt[d];
            for j in 0..n {
                rq[j] += kappa * phi[j] * yd;
            }
        }
        let mut x = nalgebra::DVectorViewMut::from_slice(rq, n);
        if !self.schur.solve_mut(&mut x) {
            return false;
        }
        for (j, (&xj, &(lo, hi))) in rq.iter().zip(&self.y_rows).enumerate() {
            if xj != 0.0 {
                for (r, y) in rt[lo..hi].iter_mut().zip(&self.y[j * nt + lo..j * nt + hi]) {
                    *r -= y * xj;
                }
            }
        }
        true
    }
}

/// The static deflection of the track unknowns under point loads (position \[m\], force \[N\],
/// downward) on the rail, the deck rigid (q = 0): for tests and the docs' checks.
pub fn static_track_deflection(layer: &TrackLayer, loads: &[(f64, f64)]) -> Vec<f64> {
    let mut u = vec![0.0; layer.dofs()];
    for &(x, f) in loads {
        let (d, nn) = layer.rail_shape(x);
        for i in 0..4 {
            u[d[i]] += f * nn[i];
        }
    }
    let k = SymBanded::zeros(layer.dofs(), layer.stiffness.half_bandwidth())
        .plus_scaled(1.0, &layer.stiffness);
    k.cholesky()
        .expect("the track is grounded")
        .solve_mut(&mut u);
    u
}

/// Everything of one step length: the factored blocks and the vehicle block's columns.
struct Factors {
    h: f64,
    xz: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    track: Bordered,
    /// J_xz⁻¹ e_{z_k} per wheel (column-major, length n_xz each).
    cz: Vec<f64>,
    /// Cached track columns J⁻¹ e_p (q part then t part) of rail unknowns p under the wheels.
    slot: Vec<usize>,
    cols: Vec<Vec<f64>>,
    owner: Vec<usize>,
}

const NONE: usize = usize::MAX;

impl Factors {
    fn new(
        model: &Model,
        layer: &TrackLayer,
        jxz: &DMatrix<f64>,
        h: f64,
        t_sim: f64,
        steps: usize,
    ) -> Result<Factors, SolveError> {
        let (beta, gamma) = (model.solver.newmark_beta, model.solver.newmark_gamma);
        let singular = SolveError::Singular {
            time_s: t_sim - model.t_shift_s,
            step: steps,
        };
        let track =
            Bordered::new(model, layer, (1.0, gamma * h, beta * h * h)).ok_or(singular.clone())?;
        let nxz = jxz.nrows();
        let nw = model.train.wheels.len();
        let xz = jxz.clone().lu();
        let mut cz = vec![0.0; nxz * nw];
        let nu = nxz - nw;
        for k in 0..nw {
            let mut e = DVector::zeros(nxz);
            e[nu + k] = 1.0;
            if !xz.solve_mut(&mut e) {
                return Err(singular);
            }
            cz[k * nxz..(k + 1) * nxz].copy_from_slice(e.as_slice());
        }
        Ok(Factors {
            h,
            xz,
            track,
            cz,
            slot: vec![NONE; layer.dofs()],
            cols: Vec::new(),
            owner: Vec::new(),
        })
    }

    /// Keep the columns of `needed` (sorted, deduplicated), computing the missing ones.
    fn columns(&mut self, layer: &TrackLayer, needed: &[usize]) -> bool {
        let (n, nt) = (self.track.n, self.track.nt);
        // free the columns no wheel is over any more
        let mut free = Vec::new();
        for i in 0..self.owner.len() {
            let p = self.owner[i];
            if p == NONE {
                free.push(i);
            } else if needed.binary_search(&p).is_err() {
                self.slot[p] = NONE;
                self.owner[i] = NONE;
                free.push(i);
            }
        }
        for &p in needed {
            if self.slot[p] != NONE {
                continue;
            }
            let i = match free.pop() {
                Some(i) => i,
                None => {
                    self.cols.push(vec![0.0; n + nt]);
                    self.owner.push(NONE);
                    self.cols.len() - 1
                }
            };
            let col = &mut self.cols[i];
            col.fill(0.0);
            col[n + p] = 1.0;
            let (q, t) = col.split_at_mut(n);
            if !self.track.solve(layer, q, t) {
                return false;
            }
            self.slot[p] = i;
            self.owner[i] = p;
        }
        true
    }

    fn col(&self, p: usize) -> &[f64] {
        &self.cols[self.slot[p]]
    }
}

/// Integrate a passage on the track layer `layer`, feeding every step to `rec`.
pub(crate) fn integrate(
    model: &Model,
    layer: &TrackLayer,
    rec: &mut Recorder,
) -> Result<usize, SolveError> {
    let n = model.modes();
    let nv = model.dofs();
    let nw = model.train.wheels.len();
    let nxz = nv - n + nw;
    let nu = nxz - nw;
    let nt = layer.dofs();
    let (beta, gamma) = (model.solver.newmark_beta, model.solver.newmark_gamma);
    // the vehicle block [x; z] (its rows and columns of the contact model's linear parts)
    let (m_all, c_all, k_all) = linear_parts(model);
    let sub = |a: &DMatrix<f64>| a.view((n, n), (nxz, nxz)).into_owned();
    let (mxz, cxz, kxz) = (sub(&m_all), sub(&c_all), sub(&k_all));
    let (loads, preload, tol) = static_loads(model);
    let rmax = tol / FORCE_TOLERANCE;
    let mut f_xz = DVector::zeros(nxz);
    for (k, &r) in loads.iter().enumerate() {
        f_xz[nu + k] = r;
    }
    let br = &model.bridge;
    let mut kin = Kinematics::new(model);
    let shapes = |kin: &Kinematics| -> Vec<([usize; 4], [f64; 4])> {
        kin.x.iter().map(|&x| layer.rail_shape(x)).collect()
    };

    // the static equilibrium of the train on the track
    let mut q = vec![0.0; n];
    let mut t = vec![0.0; nt];
    let mut xz = DVector::zeros(nxz);
    let mut force = loads.clone();
    kin.update(model, 0.0, Side::Right);
    {
        let stat = Bordered::new(model, layer, (0.0, 0.0, 1.0)).ok_or(SolveError::Singular {
            time_s: -model.t_shift_s,
            step: 0,
        })?;
        let sh = shapes(&kin);
        let kxx = kxz.view((0, 0), (nu, nu)).into_owned();
        let kxx_lu = kxx.lu();
        let mut converged = false;
        for _ in 0..200 {
            q.fill(0.0);
            t.fill(0.0);
            for (k, (d, nn)) in sh.iter().enumerate() {
                for i in 0..4 {
                    t[d[i]] += force[k] * nn[i];
                }
            }
            if !stat.solve(layer, &mut q, &mut t) {
                return Err(SolveError::Singular {
                    time_s: -model.t_shift_s,
                    step: 0,
                });
            }
            for (k, (d, nn)) in sh.iter().enumerate() {
                if force[k] <= 0.0 && loads[k] > 0.0 {
                    return Err(SolveError::NoConvergence {
                        time_s: -model.t_shift_s,
                        step: 0,
                        iterations: 0,
                        residual_n: force[k],
                    });
                }
                let rail: f64 = (0..4).map(|i| nn[i] * t[d[i]]).sum();
                xz[nu + k] = rail + model.contact.preload_m(k, force[k]) - preload[k];
            }
            // the units on their wheels: K_xx x = −K_xz z
            if nu > 0 {
                let z = xz.rows(nu, nw).into_owned();
                let mut rhs = -(kxz.view((0, nu), (nu, nw)) * &z);
                if !kxx_lu.solve_mut(&mut rhs) {
                    return Err(SolveError::Singular {
                        time_s: -model.t_shift_s,
                        step: 0,
                    });
                }
                xz.rows_mut(0, nu).copy_from(&rhs);
            }
            // the wheels' equilibrium: F_k = R_k − (K_zx x + K_zz z)_k
            let kz = kxz.rows(nu, nw) * &xz;
            let mut change = 0.0f64;
            for k in 0..nw {
                let f = loads[k] - kz[k];
                change = change.max((f - force[k]).abs());
                force[k] = f;
            }
            if change <= 1e-13 * rmax {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(SolveError::NoConvergence {
                time_s: -model.t_shift_s,
                step: 0,
                iterations: 200,
                residual_n: f64::NAN,
            });
        }
        // the track under the final forces
        q.fill(0.0);
        t.fill(0.0);
        for (k, (d, nn)) in sh.iter().enumerate() {
            for i in 0..4 {
                t[d[i]] += force[k] * nn[i];
            }
        }
        stat.solve(layer, &mut q, &mut t);
    }
    let (mut vq, mut aq) = (vec![0.0; n], vec![0.0; n]);
    let (mut vt, mut at) = (vec![0.0; nt], vec![0.0; nt]);
    let (mut vxz, mut axz) = (DVector::zeros(nxz), DVector::zeros(nxz));
    let mut u_obs = vec![0.0; nv];
    let mut a_obs = vec![0.0; nv];
    let observe = |rec: &mut Recorder,
                   u_obs: &mut Vec<f64>,
                   a_obs: &mut Vec<f64>,
                   q: &[f64],
                   aq: &[f64],
                   xz: &DVector<f64>,
                   axz: &DVector<f64>,
                   force: &[f64],
                   t_sim: f64,
                   nominal: bool| {
        u_obs[..n].copy_from_slice(q);
        a_obs[..n].copy_from_slice(aq);
        u_obs[n..].copy_from_slice(&xz.as_slice()[..nu]);
        a_obs[n..].copy_from_slice(&axz.as_slice()[..nu]);
        rec.observe(model, t_sim, u_obs, a_obs, force, nominal)
    };
    let mut peaks = TrackPeaks::default();
    // the deck's deflection and velocity under each deck seat, once per observed instant
    let mut deck_wv = vec![(0.0, 0.0); layer.deck_seats.len()];
    let mut rail_under = vec![0.0; nw];
    let settle_s = if model.speed_m_s > 0.0 {
        crate::input::params::defaults::TRACK_SETTLE_M / model.speed_m_s
    } else {
        0.0
    };
    let mut record_track =
        |rec: &mut Recorder,
         peaks: &mut TrackPeaks,
         t: &[f64],
         vt: &[f64],
         q: &[f64],
         vq: &[f64],
         kin: &Kinematics,
         t_sim: f64| {
            for (r, &x) in rail_under.iter_mut().zip(&kin.x) {
                *r = layer.rail_at(t, x);
            }
            rec.set_rail_deflections(&rail_under);
            for (wv, (_, phi)) in deck_wv.iter_mut().zip(&layer.deck_seats) {
                *wv = (
                    phi.iter().zip(q).map(|(p, x)| p * x).sum(),
                    phi.iter().zip(vq).map(|(p, x)| p * x).sum(),
                );
            }
            // the seats' pull on the deck, k_d (y_b − w_d) + c_d (ẏ_b − ẇ_d) (the force outputs' loads)
            rec.set_deck_loads(layer.deck_seats.iter().zip(&deck_wv).map(
                |((si, _), &(wd, vd))| {
                    let s = &layer.seats[*si];
                    let low = s.lowest();
                    (
                        s.x_m,
                        s.bottom.stiffness_n_m * (t[low] - wd)
                            + s.bottom.damping_n_s_m * (vt[low] - vd),
                    )
                },
            ));
            // the peaks once the train has settled from its static start
            if t_sim < settle_s {
                return;
            }
            for &r in &rail_under {
                peaks.max_rail_deflection_m = peaks.max_rail_deflection_m.max(r);
            }
            layer.seat_forces(
                t,
                vt,
                |s| deck_wv[layer.seats[s].deck.expect("a seat on the bridge")],
                |_, pad, under| {
                    peaks.max_rail_seat_force_n = peaks.max_rail_seat_force_n.max(pad);
                    peaks.max_ballast_force_n = peaks.max_ballast_force_n.max(under);
                },
            );
        };
    record_track(rec, &mut peaks, &t, &vt, &q, &vq, &kin, 0.0);
    observe(
        rec, &mut u_obs, &mut a_obs, &q, &aq, &xz, &axz, &force, 0.0, true,
    )?;

    let mut safety = SafetyTally::new(nw);
    let mut schedule = Schedule::new();
    let mut steps = 0;
    let mut nominal: Option<Factors> = None;
    let mut other: Option<Factors> = None;
    // work vectors
    let (mut qs, mut vqs) = (vec![0.0; n], vec![0.0; n]);
    let (mut ts, mut vts) = (vec![0.0; nt], vec![0.0; nt]);
    let (mut bq, mut bt) = (vec![0.0; n], vec![0.0; nt]);
    let mut needed: Vec<usize> = Vec::with_capacity(4 * nw);
    let mut a_mat = DMatrix::zeros(nw, nw);
    let mut delta_free = vec![0.0; nw];
    // the final accelerations of the track block: from the kept columns (4 per wheel, each of
    // length n + n_t) or by a second solve of the block (about (2p + 2) n_t plus the modes'
    // border): whichever costs fewer operations
    let band_cost = (2 * layer.stiffness.half_bandwidth() + 2) * nt + 2 * n * nt;
    let second_solve = 4 * nw * (n + nt) > band_cost;
    let (mut bq_keep, mut bt_keep) = (vec![0.0; n], vec![0.0; nt]);
    // the step's work vectors, allocated once
    let (mut xzs, mut vxzs, mut bxz) = (
        DVector::zeros(nxz),
        DVector::zeros(nxz),
        DVector::zeros(nxz),
    );
    let mut sh: Vec<([usize; 4], [f64; 4])> = Vec::with_capacity(nw);
    let (mut fl, mut kt, mut r_newton) = (vec![0.0; nw], vec![0.0; nw], vec![0.0; nw]);
    let mut jac = vec![0.0; nw * nw];
    let jxz_of = |h: f64| &mxz + gamma * h * &cxz + beta * h * h * &kxz;
    while let Some(step) = schedule.next_in(model.solver.dt_s, model.t_end_s, &model.events_s) {
        let h = step.h;
        steps += 1;
        let t_next = step.t_next;
        let fail_singular = || SolveError::Singular {
            time_s: t_next - model.t_shift_s,
            step: steps,
        };
        // the factors of this step length (the nominal one kept, one other: the sub-steps at
        // an event)
        let slot = if h == model.solver.dt_s {
            &mut nominal
        } else {
            &mut other
        };
        if slot.as_ref().is_none_or(|f| f.h != h) {
            *slot = Some(Factors::new(model, layer, &jxz_of(h), h, t_next, steps)?);
        }
        let fac = slot.as_mut().expect("set");
        let s = beta * h * h;
        // predictors
        let pred = |u: &[f64], v: &[f64], a: &[f64], us: &mut [f64], vs: &mut [f64]| {
            for i in 0..u.len() {
                us[i] = u[i] + h * v[i] + h * h * (0.5 - beta) * a[i];
                vs[i] = v[i] + h * (1.0 - gamma) * a[i];
            }
        };
        pred(&q, &vq, &aq, &mut qs, &mut vqs);
        pred(&t, &vt, &at, &mut ts, &mut vts);
        pred(
            xz.as_slice(),
            vxz.as_slice(),
            axz.as_slice(),
            xzs.as_mut_slice(),
            vxzs.as_mut_slice(),
        );
        // b = f − C v* − K u*, block by block
        for j in 0..n {
            let (w, mj) = (br.omega[j], br.modal_mass_kg[j]);
            bq[j] = -(mj * 2.0 * br.xi[j] * w * vqs[j] + mj * w * w * qs[j]);
            for i in 0..n {
                bq[j] -=
                    layer.modal_damping[(j, i)] * vqs[i] + layer.modal_stiffness[(j, i)] * qs[i];
            }
        }
        layer.damping.mul_vec2(&vts, &layer.stiffness, &ts, &mut bt);
        bt.iter_mut().for_each(|b| *b = -*b);
        for (si, phi) in &layer.deck_seats {
            let st = &layer.seats[*si];
            let low = st.lowest();
            let (kd, cd) = (st.bottom.stiffness_n_m, st.bottom.damping_n_s_m);
            let (mut wd, mut vd) = (0.0, 0.0);
            for j in 0..n {
                wd += phi[j] * qs[j];
                vd += phi[j] * vqs[j];
                bq[j] += phi[j] * (cd * vts[low] + kd * ts[low]);
            }
            bt[low] += cd * vd + kd * wd;
        }
        bxz.copy_from(&f_xz);
        bxz.gemv(-1.0, &cxz, &vxzs, 1.0);
        bxz.gemv(-1.0, &kxz, &xzs, 1.0);
        // a₀ (the track block's right-hand side kept when a second solve is the cheaper way
        // to the final accelerations)
        if second_solve {
            bq_keep.copy_from_slice(&bq);
            bt_keep.copy_from_slice(&bt);
        }
        if !fac.xz.solve_mut(&mut bxz) || !fac.track.solve(layer, &mut bq, &mut bt) {
            return Err(fail_singular());
        }
        // a₀, solved in place
        let (a0xz, a0q, a0t) = (&bxz, &bq, &bt);
        // the wheels over the rail at the step's end
        kin.update(model, t_next, Side::Left);
        sh.clear();
        sh.extend(kin.x.iter().map(|&x| layer.rail_shape(x)));
        needed.clear();
        for (d, _) in &sh {
            needed.extend_from_slice(d);
        }
        needed.sort_unstable();
        needed.dedup();
        if !fac.columns(layer, &needed) {
            return Err(fail_singular());
        }
        // δ_free and A
        for k in 0..nw {
            let (d, nn) = &sh[k];
            let rail: f64 = (0..4).map(|i| nn[i] * (ts[d[i]] + s * a0t[d[i]])).sum();
            delta_free[k] = preload[k] + xzs[nu + k] + s * a0xz[nu + k]
                - rail
                - kin.rail[k][0]
                - wheel_drop(model, &kin, k);
            for l in 0..nw {
                let (dl, nl) = &sh[l];
                let mut v = fac.cz[l * nxz + nu + k];
                for j in 0..4 {
                    let col = &fac.col(dl[j])[n..];
                    let mut r = 0.0;
                    for i in 0..4 {
                        r += nn[i] * col[d[i]];
                    }
                    v += nl[j] * r;
                }
                a_mat[(k, l)] = v;
            }
        }
        // Newton on the contact forces
        let mut converged = false;
        let mut residual = f64::INFINITY;
        for it in 0..=MAX_ITERATIONS {
            for k in 0..nw {
                let mut d = delta_free[k];
                for l in 0..nw {
                    d -= s * a_mat[(k, l)] * force[l];
                }
                (fl[k], kt[k]) = model.contact.force(k, d);
            }
            residual = force
                .iter()
                .zip(&fl)
                .fold(0.0f64, |m, (f, g)| m.max((f - g).abs()));
            if residual <= tol && it > 0 {
                converged = true;
                break;
            }
            // the W×W Jacobian I + βh² diag(F′) A, row-major, solved in place
            for k in 0..nw {
                for l in 0..nw {
                    let e = s * kt[k] * a_mat[(k, l)];
                    jac[k * nw + l] = if k == l { 1.0 + e } else { e };
                }
                r_newton[k] = force[k] - fl[k];
            }
            if !crate::numeric::small_lu::solve_small(&mut jac, nw, &mut r_newton) {
                return Err(fail_singular());
            }
            for k in 0..nw {
                force[k] -= r_newton[k];
            }
            if !force.iter().all(|f| f.is_finite()) {
                return Err(SolveError::NonFinite {
                    time_s: t_next - model.t_shift_s,
                    step: steps,
                });
            }
        }
        if !converged {
            return Err(SolveError::NoConvergence {
                time_s: t_next - model.t_shift_s,
                step: steps,
                iterations: MAX_ITERATIONS,
                residual_n: residual,
            });
        }
        // a = a₀ − Σ_l F_l J₀⁻¹ g_l
        axz.copy_from(a0xz);
        if !second_solve {
            aq.copy_from_slice(a0q);
            at.copy_from_slice(a0t);
        }
        for l in 0..nw {
            let fk = force[l];
            if fk == 0.0 {
                continue;
            }
            for (a, c) in axz.iter_mut().zip(&fac.cz[l * nxz..(l + 1) * nxz]) {
                *a -= fk * c;
            }
            let (dl, nl) = &sh[l];
            if second_solve {
                // the contact loads on the rail, to solve the track block once more
                for j in 0..4 {
                    bt_keep[dl[j]] += fk * nl[j];
                }
                continue;
            }
            for j in 0..4 {
                let w = fk * nl[j];
                let col = fac.col(dl[j]);
                for (a, c) in aq.iter_mut().zip(&col[..n]) {
                    *a += w * c;
                }
                for (a, c) in at.iter_mut().zip(&col[n..]) {
                    *a += w * c;
                }
            }
        }
        if second_solve {
            aq.copy_from_slice(&bq_keep);
            at.copy_from_slice(&bt_keep);
            if !fac.track.solve(layer, &mut aq, &mut at) {
                return Err(fail_singular());
            }
        }
        let corr = |us: &[f64], vs: &[f64], a: &[f64], u: &mut [f64], v: &mut [f64]| {
            for i in 0..u.len() {
                u[i] = us[i] + s * a[i];
                v[i] = vs[i] + gamma * h * a[i];
            }
        };
        corr(&qs, &vqs, &aq, &mut q, &mut vq);
        corr(&ts, &vts, &at, &mut t, &mut vt);
        corr(
            xzs.as_slice(),
            vxzs.as_slice(),
            axz.as_slice(),
            xz.as_mut_slice(),
            vxz.as_mut_slice(),
        );
        if !(q.iter().chain(&t).all(|x| x.is_finite()) && xz.iter().all(|x| x.is_finite())) {
            return Err(SolveError::NonFinite {
                time_s: t_next - model.t_shift_s,
                step: steps,
            });
        }
        safety.step(h, &loads, &force);
        record_track(rec, &mut peaks, &t, &vt, &q, &vq, &kin, t_next);
        observe(
            rec,
            &mut u_obs,
            &mut a_obs,
            &q,
            &aq,
            &xz,
            &axz,
            &force,
            t_next,
            step.is_nominal,
        )?;
        schedule.advance(&step);
    }
    safety.finish(rec);
    rec.summary.track = Some(peaks);
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::case::Case;

    /// The same passage by a monolithic dense assembly of the same equations: M, C, K of the
    /// whole state \[q; x; z; t\], the static state by Newton on K u + Σ F(δ) g = f, every step by
    /// Newton on the whole residual with the dense Jacobian M + γhC + βh²(K + Σ F′ g gᵀ).
    fn dense_reference(model: &Model, layer: &TrackLayer) -> crate::observe::response::Summary {
        let n = model.modes();
        let nv = model.dofs();
        let nw = model.train.wheels.len();
        let nxz = nv - n + nw;
        let nu = nxz - nw;
        let nt = layer.dofs();
        let nd = n + nxz + nt;
        let (beta, gamma) = (model.solver.newmark_beta, model.solver.newmark_gamma);
        let (m_all, c_all, k_all) = linear_parts(model);
        let mut m = DMatrix::zeros(nd, nd);
        let mut c = DMatrix::zeros(nd, nd);
        let mut k = DMatrix::zeros(nd, nd);
        // q and [x; z]: the contact model's linear parts (their rows are the same order)
        m.view_mut((0, 0), (n + nxz, n + nxz)).copy_from(&m_all);
        c.view_mut((0, 0), (n + nxz, n + nxz)).copy_from(&c_all);
        k.view_mut((0, 0), (n + nxz, n + nxz)).copy_from(&k_all);
        let o = n + nxz;
        for i in 0..nt {
            for j in 0..nt {
                m[(o + i, o + j)] = layer.mass.get(i, j);
                c[(o + i, o + j)] = layer.damping.get(i, j);
                k[(o + i, o + j)] = layer.stiffness.get(i, j);
            }
        }
        // the deck seats: k_d (y_b − φ·q)² / 2 split into its q–q, q–t and t–t parts (the t–t
        // part is in the band already)
        for (si, phi) in &layer.deck_seats {
            let s = &layer.seats[*si];
            let b = o + s.lowest();
            for (mat, v) in [
                (&mut k, s.bottom.stiffness_n_m),
                (&mut c, s.bottom.damping_n_s_m),
            ] {
                for i in 0..n {
                    for j in 0..n {
                        mat[(i, j)] += v * phi[i] * phi[j];
                    }
                    mat[(i, b)] -= v * phi[i];
                    mat[(b, i)] -= v * phi[i];
                }
            }
        }
        let loads: Vec<f64> = model.train.wheels.iter().map(|w| w.static_load_n).collect();
        let preload: Vec<f64> = (0..nw)
            .map(|i| model.contact.preload_m(i, loads[i]))
            .collect();
        let mut f = DVector::zeros(nd);
        for kw in 0..nw {
            f[n + nu + kw] = loads[kw];
        }
        let mut kin = Kinematics::new(model);
        // g_k at the wheels' positions in `kin`
        let g_of = |kin: &Kinematics| -> Vec<DVector<f64>> {
            (0..nw)
                .map(|kw| {
                    let mut g = DVector::zeros(nd);
                    g[n + nu + kw] = 1.0;
                    let (d, nn) = layer.rail_shape(kin.x[kw]);
                    for i in 0..4 {
                        g[o + d[i]] -= nn[i];
                    }
                    g
                })
                .collect()
        };
        let delta = |kin: &Kinematics, g: &[DVector<f64>], u: &DVector<f64>, kw: usize| {
            preload[kw] + g[kw].dot(u) - kin.rail[kw][0] - wheel_drop(model, kin, kw)
        };
        // the static state: Newton on K u + Σ F g − f = 0 (from u = 0: F = R there)
        kin.update(model, 0.0, Side::Right);
        let g = g_of(&kin);
        let mut u = DVector::zeros(nd);
        for _ in 0..50 {
            let mut r = &k * &u - &f;
            let mut jac = k.clone();
            for kw in 0..nw {
                let (fk, kt) = model.contact.force(kw, preload[kw] + g[kw].dot(&u));
                r += fk * &g[kw];
                jac += kt * &g[kw] * g[kw].transpose();
            }
            if r.amax() < 1e-13 * loads[0] {
                break;
            }
            let du = jac.lu().solve(&r).expect("static Jacobian");
            u -= du;
        }
        let mut v = DVector::zeros(nd);
        let mut a = DVector::zeros(nd);
        let mut rec = Recorder::new(model, false);
        let obs = |rec: &mut Recorder,
                   u: &DVector<f64>,
                   a: &DVector<f64>,
                   fc: &[f64],
                   t: f64,
                   nom: bool| {
            let mut uo: Vec<f64> = u.as_slice()[..n].to_vec();
            uo.extend_from_slice(&u.as_slice()[n..n + nu]);
            let mut ao: Vec<f64> = a.as_slice()[..n].to_vec();
            ao.extend_from_slice(&a.as_slice()[n..n + nu]);
            rec.observe(model, t, &uo, &ao, fc, nom).expect("observed");
        };
        let fc0: Vec<f64> = (0..nw)
            .map(|kw| model.contact.force(kw, delta(&kin, &g, &u, kw)).0)
            .collect();
        obs(&mut rec, &u, &a, &fc0, 0.0, true);
        let mut schedule = Schedule::new();
        let mut steps = 0;
        while let Some(step) = schedule.next_in(model.solver.dt_s, model.t_end_s, &model.events_s) {
            let h = step.h;
            steps += 1;
            let us = &u + h * &v + h * h * (0.5 - beta) * &a;
            let vs = &v + h * (1.0 - gamma) * &a;
            kin.update(model, step.t_next, Side::Left);
            let g = g_of(&kin);
            let jl = &m + gamma * h * &c + beta * h * h * &k;
            let mut fc = vec![0.0; nw];
            for _ in 0..60 {
                let uu = &us + beta * h * h * &a;
                let vv = &vs + gamma * h * &a;
                let mut r = &m * &a + &c * &vv + &k * &uu - &f;
                let mut jac = jl.clone();
                for kw in 0..nw {
                    let (fk, kt) = model.contact.force(kw, delta(&kin, &g, &uu, kw));
                    fc[kw] = fk;
                    r += fk * &g[kw];
                    jac += beta * h * h * kt * &g[kw] * g[kw].transpose();
                }
                if r.amax() < 1e-13 * loads[0] {
                    break;
                }
                a -= jac.lu().solve(&r).expect("Jacobian");
            }
            u = &us + beta * h * h * &a;
            v = &vs + gamma * h * &a;
            obs(&mut rec, &u, &a, &fc, step.t_next, step.is_nominal);
            schedule.advance(&step);
        }
        let static_max = crate::model::statics::static_max_midspans(model);
        rec.finish(model, &static_max, steps).0
    }

    fn model_of(v: serde_json::Value) -> Model {
        let case: Case = serde_json::from_value(v).expect("a case");
        Model::new(&case.resolve().expect("valid"))
    }

    /// The structured step (band bordered by the modes, the contact forces by Newton on W
    /// unknowns) against the dense monolithic assembly: the same peaks to 5e-11 (measured
    /// 7.0e-12, 2.7e-12 and 1.1e-12 — a sprung mass, three moving masses, ten (whose final
    /// accelerations come from the second banded solve); the structured Newton stops at 1e-10
    /// of the wheel load, the dense at 1e-13).
    #[test]
    fn the_structured_track_step_is_the_dense_assembly() {
        for vehicle in [
            serde_json::json!({"model": "sprung_mass", "mass_kg": 12000.0, "stiffness_n_m": 1.5e6,
                "damping_n_s_m": 2.0e4, "unsprung_mass_kg": 1500.0}),
            serde_json::json!({"model": "moving_mass", "mass_kg": 8000.0, "axles_m": [0.0, 2.5, 5.5]}),
            // enough wheels for the final accelerations to come from a second banded solve
            serde_json::json!({"model": "moving_mass", "mass_kg": 6000.0,
                "axles_m": [0.0, 1.5, 3.0, 4.5, 6.0, 7.5, 9.0, 10.5, 12.0, 13.5]}),
        ] {
            let model = model_of(serde_json::json!({
                "speed_m_s": 40.0,
                "bridge": {"span_m": 6.0, "modes": 3, "first_frequency_hz": 12.0,
                           "mass_per_length_kg_m": 8000.0},
                "vehicle": vehicle,
                "track": {"lead_in_m": 10.0,
                          "defects": {"depth_m": 0.002, "length_m": 1.0, "first_m": 2.5, "count": 1},
                          "structure": {"sleeper": {"spacing_m": 2.0}}},
                "solver": {"dt_s": 2e-3},
                "contact": {"model": "hertz"}
            }));
            let layer = model.track_layer.as_ref().expect("a track layer");
            let mut rec = Recorder::new(&model, false);
            let steps = integrate(&model, layer, &mut rec).expect("runs");
            let static_max = crate::model::statics::static_max_midspans(&model);
            let fast = rec.finish(&model, &static_max, steps).0;
            let dense = dense_reference(&model, layer);
            let pairs = [
                (
                    fast.max_midspan_deflection_m,
                    dense.max_midspan_deflection_m,
                ),
                (fast.max_deck_accel_m_s2, dense.max_deck_accel_m_s2),
                (fast.max_contact_force_n, dense.max_contact_force_n),
                (fast.min_contact_force_n, dense.min_contact_force_n),
            ];
            let mut worst = 0.0f64;
            for (a, b) in pairs {
                worst = worst.max((a - b).abs() / b.abs());
            }
            println!(
                "track layer, structured vs dense: {worst:.1e} ({} track unknowns)",
                layer.dofs()
            );
            assert!(worst < 5e-11, "{worst:e}: {pairs:?}");
        }
    }
}
