//! The production linear algebra of a Newmark step, exploiting the structure of the coupled
//! system (`docs/performance.md`).
//!
//! The effective matrix A = M + c_C C + c_K K (c_C = γh, c_K = βh²) has blocks
//!
//! * A_qq = D + Σ_k φ_k ψ_kᵀ, D diagonal (modal), one rank-one term per wheel on the span,
//!   ψ_k = (m_w + c_C c₁ + c_K k₁) φ_k + (2 c_C v m_w + c_K v c₁) φ′_k + c_K v² m_w φ″_k;
//! * A_qx = −Σ_k κ_k φ_k e_kᵀ, κ_k = c_C c₁ + c_K k₁;
//! * A_xq = Σ_k e_k χ_kᵀ, χ_k = −κ_k φ_k − c_K v c₁ φ′_k;
//! * A_xx = blockdiag(A_v,u), constant d×d per unit (d = 6 for a car, 4n + 2 for an
//!   articulated set of n bodies), inverted once per (c_C, c_K).
//!
//! Eliminating the vehicles leaves the Schur complement S = D + Φᵀ G (rows g_k = ψ_k +
//! κ_k Σ_{l ∈ unit(k)} H_kl χ_l, H_kl = e_kᵀ A_v⁻¹ e_l), solved by Sherman–Morrison–Woodbury
//! with a W×W capacitance matrix: O(n W² + W³ + Σ_u d_u²) per step, no allocation.
//!
//! The (c_C, c_K)-dependent factors are kept for three step sizes at once: the equilibrium
//! solve after an event (0, 0), the nominal step, and an event's sub-step, so an event costs
//! the factorisation of its two sub-steps only. The short kernels run on four-lane vectors (four
//! doubles; AVX or SSE2), bit-identical across widths.

use crate::model::kinematics::{wheel_motion, Kinematics};
use crate::model::Model;
use crate::numeric::simd::{axpy, dot, dots, scale_into, Baseline, Lanes};
use crate::numeric::small_lu::{invert_in_place, lu_factor, lu_factor_large, solve_small};
use crate::solve::newmark::{Kernel, Singular};

/// The blocks of the effective matrix that depend only on (c_C, c_K), factorised.
#[derive(Clone)]
pub(crate) struct Factors {
    pub(crate) coeffs: Option<(f64, f64)>,
    pub(crate) inv_d: Vec<f64>,
    /// A_v,u⁻¹ of every unit (d_u × d_u, column-major) from `mat_at[u]`.
    pub(crate) ainv: Vec<f64>,
    /// A_v,u⁻¹ e_k of every wheel (d_u entries of its unit) from `vec_at[k]`.
    pub(crate) ainv_e: Vec<f64>,
    /// H_kl, row k (global wheel), column l − first wheel of unit(k).
    pub(crate) h: Vec<f64>,
}

/// Which of the three factor sets: the equilibrium one (c_C = c_K = 0, after every event),
/// the nominal step's, and one for the sub-steps of an event.
const EQUILIBRIUM: usize = 0;
const NOMINAL: usize = 1;
const SCRATCH: usize = 2;

/// How the batched integration solves each job's capacitance system, so that it does what
/// `small_lu::solve_small` does on one job.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum CapPath {
    /// At most 8 wheels and no row swap: the shared factors of `small_lu::lu_factor`
    /// (reciprocal pivots; the unrolled path's bits).
    Shared,
    /// More than 8 wheels: the shared factors of `small_lu::lu_factor_large` (zero multipliers
    /// skipped, division by the pivots; `lu_solve_in_place`'s bits).
    Large,
    /// At most 8 wheels with a row swap (or singular): `solve_small` on each job (nalgebra's LU).
    PerJob,
}

/// Structured step kernel (see module docs), its short kernels on `L`.
pub(crate) struct StructuredOn<L: Lanes> {
    pub(crate) lanes: L,
    pub(crate) n: usize,
    /// Factor sets (see [`EQUILIBRIUM`]) and the one in use: a step of the nominal size, an
    /// equilibrium solve and a split step around an event each find theirs without
    /// refactorising the first two.
    pub(crate) fac: [Factors; 3],
    pub(crate) cur: usize,
    /// Consecutive steps the current set has served.
    pub(crate) steady: usize,
    /// φ_l / D for on-span slot l (W × n).
    pub(crate) phid: Vec<f64>,
    pub(crate) hw: usize,
    pub(crate) slot_of: Vec<Option<usize>>,
    /// Units at rest off the span on a zero rail at the current configuration.
    pub(crate) idle: Vec<bool>,
    pub(crate) g: Vec<f64>,
    pub(crate) chi: Vec<f64>,
    pub(crate) kappa: Vec<f64>,
    /// ψ rows of the on-span slots (W × n), for the contact forces.
    pub(crate) psi: Vec<f64>,
    /// Contact force of each wheel from the predictors (the part known before the solve).
    pub(crate) n_known: Vec<f64>,
    pub(crate) cap: Vec<f64>,
    pub(crate) s: Vec<f64>,
    pub(crate) y: Vec<f64>,
    /// y_u = A_v,u⁻¹ b_x,u of every unit, at the units' vehicle-DOF offsets.
    pub(crate) yx: Vec<f64>,
    /// Where unit u's inverse starts in `Factors::ainv`.
    pub(crate) mat_at: Vec<usize>,
    /// Where wheel k's A_v⁻¹ e_k starts in `Factors::ainv_e`.
    pub(crate) vec_at: Vec<usize>,
    /// Scratch for A_v,u.
    pub(crate) work: Vec<f64>,
    /// The LU factors of `cap` for the batched integration (pivot reciprocals and swaps), the
    /// capacitance matrix before them, and how each job's right-hand side is to be solved.
    pub(crate) lu_inv: Vec<f64>,
    pub(crate) lu_piv: Vec<usize>,
    pub(crate) cap0: Vec<f64>,
    pub(crate) cap_path: CapPath,
    /// Take [`CapPath::PerJob`] whatever the factors (the batch's tests of that path).
    pub(crate) per_job_capacitance: bool,
}

/// The structured kernel on the baseline lanes: the same arithmetic as the production step
/// loop (bit for bit, whatever the vector width), for tests and references.
pub struct StructuredBaseline(StructuredOn<Baseline>);

impl StructuredBaseline {
    pub fn new(model: &Model) -> StructuredBaseline {
        StructuredBaseline(StructuredOn::with_lanes(model, Baseline::default()))
    }
}

impl Kernel for StructuredBaseline {
    fn set_coefficients(&mut self, model: &Model, cc: f64, ck: f64) -> Result<(), Singular> {
        self.0.set_coefficients(model, cc, ck)
    }
    fn rhs(&mut self, model: &Model, kin: &Kinematics, u: &[f64], ud: &[f64], b: &mut [f64]) {
        self.0.rhs(model, kin, u, ud, b)
    }
    fn solve(
        &mut self,
        model: &Model,
        kin: &Kinematics,
        b: &[f64],
        a: &mut [f64],
    ) -> Result<(), Singular> {
        self.0.solve(model, kin, b, a)
    }
    fn contact_forces(
        &mut self,
        model: &Model,
        kin: &Kinematics,
        u: &[f64],
        ud: &[f64],
        a: &[f64],
        out: &mut [f64],
    ) {
        self.0.contact_forces(model, kin, u, ud, a, out)
    }
}

impl<L: Lanes> StructuredOn<L> {
    /// Factorise the constant blocks at (c_C, c_K) into factor set `slot`.
    #[inline(never)]
    fn factorise(&mut self, model: &Model, slot: usize, cc: f64, ck: f64) -> Result<(), Singular> {
        let br = &model.bridge;
        let f = &mut self.fac[slot];
        f.coeffs = None;
        for j in 0..self.n {
            let w = br.omega[j];
            let d = br.modal_mass_kg[j] * (1.0 + cc * 2.0 * br.xi[j] * w + ck * w * w);
            f.inv_d[j] = 1.0 / d;
        }
        let wheels = &model.train.wheels;
        for (u, unit) in model.train.units.iter().enumerate() {
            let d = unit.dofs;
            let (m, c, k) = (
                unit.mass.as_slice(),
                unit.damping.as_slice(),
                unit.stiffness.as_slice(),
            );
            let a = &mut self.work[..d * d];
            for (i, a) in a.iter_mut().enumerate() {
                *a = m[i] + cc * c[i] + ck * k[i];
            }
            let inv = &mut f.ainv[self.mat_at[u]..self.mat_at[u] + d * d];
            if !invert_in_place(a, d, inv) {
                return Err(Singular);
            }
            for kw in unit.wheels.clone() {
                let e = &wheels[kw].attach;
                let out = &mut f.ainv_e[self.vec_at[kw]..self.vec_at[kw] + d];
                for (r, o) in out.iter_mut().enumerate() {
                    *o = e.coef[0] * inv[e.dof[0] * d + r] + e.coef[1] * inv[e.dof[1] * d + r];
                }
            }
            for kw in unit.wheels.clone() {
                let ek = &wheels[kw].attach;
                for l in unit.wheels.clone() {
                    let el = &f.ainv_e[self.vec_at[l]..self.vec_at[l] + d];
                    f.h[kw * self.hw + (l - unit.wheels.start)] = ek.dot(el);
                }
            }
        }
        f.coeffs = Some((cc, ck));
        Ok(())
    }

    /// The factor set for (c_C, c_K): the equilibrium set for (0, 0); else the nominal set if
    /// it matches, else the scratch set, refactorised if needed. A scratch set that served
    /// several consecutive steps is a step size in steady use: it becomes the nominal set.
    #[inline(never)]
    fn select(&mut self, model: &Model, cc: f64, ck: f64) -> Result<(), Singular> {
        let key = Some((cc, ck));
        if self.cur == SCRATCH && self.steady > 1 {
            self.fac.swap(NOMINAL, SCRATCH);
        }
        let slot = if cc == 0.0 && ck == 0.0 {
            EQUILIBRIUM
        } else if self.fac[NOMINAL].coeffs == key || self.fac[NOMINAL].coeffs.is_none() {
            NOMINAL
        } else {
            SCRATCH
        };
        if self.fac[slot].coeffs != key {
            self.factorise(model, slot, cc, ck)?;
        }
        self.cur = slot;
        self.steady = 0;
        Ok(())
    }

    pub(crate) fn with_lanes(model: &Model, lanes: L) -> StructuredOn<L> {
        let n = model.modes();
        let nw = model.train.wheels.len();
        let nu = model.train.units.len();
        let hw = model
            .train
            .units
            .iter()
            .map(|u| u.wheels.len())
            .max()
            .unwrap_or(0);
        let mut mat_at = Vec::with_capacity(nu);
        let mut vec_at = vec![0; nw];
        let (mut mats, mut vecs) = (0, 0);
        for unit in &model.train.units {
            mat_at.push(mats);
            mats += unit.dofs * unit.dofs;
            for k in unit.wheels.clone() {
                vec_at[k] = vecs;
                vecs += unit.dofs;
            }
        }
        let dmax = model.train.max_unit_dofs();
        let factors = Factors {
            coeffs: None,
            inv_d: vec![0.0; n],
            ainv: vec![0.0; mats],
            ainv_e: vec![0.0; vecs],
            h: vec![0.0; nw * hw],
        };
        StructuredOn {
            lanes,
            n,
            fac: [factors.clone(), factors.clone(), factors],
            cur: EQUILIBRIUM,
            steady: 0,
            phid: vec![0.0; nw * n],
            hw,
            slot_of: vec![None; nw],
            idle: vec![false; nu],
            g: vec![0.0; nw * n],
            chi: vec![0.0; nw * n],
            kappa: vec![0.0; nw],
            psi: vec![0.0; nw * n],
            n_known: vec![0.0; nw],
            cap: vec![0.0; nw * nw],
            s: vec![0.0; nw],
            y: vec![0.0; n],
            yx: vec![0.0; model.train.dofs()],
            mat_at,
            vec_at,
            work: vec![0.0; dmax * dmax],
            lu_inv: vec![0.0; nw],
            lu_piv: vec![0; nw],
            cap0: vec![0.0; nw * nw],
            cap_path: CapPath::Shared,
            per_job_capacitance: false,
        }
    }
}

impl<L: Lanes> Kernel for StructuredOn<L> {
    #[inline(always)]
    fn set_coefficients(&mut self, model: &Model, cc: f64, ck: f64) -> Result<(), Singular> {
        if self.fac[self.cur].coeffs == Some((cc, ck)) {
            self.steady += 1;
            return Ok(());
        }
        self.select(model, cc, ck)
    }

    #[inline(always)]
    fn rhs(&mut self, model: &Model, kin: &Kinematics, u: &[f64], ud: &[f64], b: &mut [f64]) {
        let n = self.n;
        let v = model.speed_m_s;
        let br = &model.bridge;
        let (q, qd) = (&u[..n], &ud[..n]);
        for j in 0..n {
            let w = br.omega[j];
            b[j] = -br.modal_mass_kg[j] * (2.0 * br.xi[j] * w * qd[j] + w * w * q[j]);
        }
        self.slot_of.iter_mut().for_each(|s| *s = None);
        for (i, &k) in kin.on.iter().enumerate() {
            self.slot_of[k] = Some(i);
        }
        // A unit at rest in static equilibrium, all wheels off the span on a zero rail, stays
        // there exactly this step: its rows are zero (cars waiting on a smooth approach).
        for (ui, unit) in model.train.units.iter().enumerate() {
            let o = model.unit_offset(ui);
            let d = unit.dofs;
            let dofs = o..o + d;
            self.idle[ui] = u[dofs.clone()]
                .iter()
                .chain(&ud[dofs.clone()])
                .all(|x| *x == 0.0)
                && unit
                    .wheels
                    .clone()
                    .all(|k| self.slot_of[k].is_none() && kin.rail[k] == [0.0; 3]);
            if self.idle[ui] {
                b[dofs].iter_mut().for_each(|x| *x = 0.0);
                continue;
            }
            // b_x = −(C ẋ + K x)
            let (c, k) = (unit.damping.as_slice(), unit.stiffness.as_slice());
            let (x, xd) = (&u[o..o + d], &ud[o..o + d]);
            damping_stiffness_forces(c, k, xd, x, &mut b[dofs]);
        }
        for (k, wh) in model.train.wheels.iter().enumerate() {
            if self.idle[wh.unit] {
                self.n_known[k] = wh.static_load_n;
                continue;
            }
            let slot = self.slot_of[k];
            let o = model.unit_offset(wh.unit);
            let (k1, c1) = (wh.stiffness_n_m, wh.damping_n_s_m);
            let e = &wh.attach;
            let ex = e.dot(&u[o..]);
            let exd = e.dot(&ud[o..]);
            if slot.is_none() && kin.rail[k] == [0.0; 3] {
                // off the span on a zero rail: z_w = ż_w = z̈_w = 0
                self.n_known[k] = wh.static_load_n + k1 * ex + c1 * exd;
                continue;
            }
            let (zw, zwd, zwdd) = wheel_motion(self.lanes, kin, slot, k, v, q, qd);
            let f = k1 * zw + c1 * zwd;
            for (d, c) in e.dof.iter().zip(e.coef) {
                b[o + d] += c * f;
            }
            let nk = wh.static_load_n - wh.mass_kg * zwdd + k1 * (ex - zw) + c1 * (exd - zwd);
            self.n_known[k] = nk;
            if let Some(i) = slot {
                let r = kin.window(i);
                axpy(self.lanes, &mut b[r.clone()], nk, &kin.phi(i)[r]);
            }
        }
    }

    #[inline(always)]
    fn solve(
        &mut self,
        model: &Model,
        kin: &Kinematics,
        b: &[f64],
        a: &mut [f64],
    ) -> Result<(), Singular> {
        let (cc, ck) = self.fac[self.cur]
            .coeffs
            .expect("coefficients set before solve");
        self.eliminate_vehicles(model, b);
        self.reduce_bridge_rhs(model, kin, b, cc, ck);
        self.coupling_rows(model, kin, cc, ck);
        self.woodbury(kin)?;
        self.back_substitute(model, kin, a);
        Ok(())
    }

    /// N_k = N_k(predictors) − ψ_k·q̈ + κ_k e_k·ẍ: the contact force is linear in the solved
    /// accelerations (u = ũ + c_K ü, u̇ = ũ̇ + c_C ü), so one dot product per wheel on the span.
    #[inline(always)]
    fn contact_forces(
        &mut self,
        model: &Model,
        kin: &Kinematics,
        _u: &[f64],
        _ud: &[f64],
        a: &[f64],
        out: &mut [f64],
    ) {
        let n = self.n;
        let fac = &self.fac[self.cur];
        let (cc, ck) = fac.coeffs.expect("coefficients set before solve");
        let mut slot = 0;
        for (k, wh) in model.train.wheels.iter().enumerate() {
            let o = model.unit_offset(wh.unit);
            let kappa = cc * wh.damping_n_s_m + ck * wh.stiffness_n_m;
            let ex = wh.attach.dot(&a[o..]);
            let mut nk = self.n_known[k] + kappa * ex;
            if kin.on.get(slot) == Some(&k) {
                let r = kin.window(slot);
                let psi = &self.psi[slot * n..(slot + 1) * n];
                nk -= dot(self.lanes, &psi[r.clone()], &a[r]);
                slot += 1;
            }
            out[k] = nk;
        }
    }
}

/// The stages of the structured solve of A a = b (module docs), in order.
impl<L: Lanes> StructuredOn<L> {
    /// Stage 1, vehicle elimination: y_u = A_v,u⁻¹ b_x,u for every unit.
    #[inline(always)]
    fn eliminate_vehicles(&mut self, model: &Model, b: &[f64]) {
        let fac = &self.fac[self.cur];
        let n = self.n;
        for (ui, unit) in model.train.units.iter().enumerate() {
            let d = unit.dofs;
            let y = &mut self.yx[unit.offset..unit.offset + d];
            if self.idle[ui] {
                y.iter_mut().for_each(|y| *y = 0.0);
                continue;
            }
            let inv = &fac.ainv[self.mat_at[ui]..self.mat_at[ui] + d * d];
            matvec(inv, &b[n + unit.offset..n + unit.offset + d], y);
        }
    }

    /// Stage 2, the reduced bridge right-hand side b̂_q = b_q − A_qx y
    /// (= b_q + Σ φ_k κ_k e_kᵀ y_u), and
    /// κ_k of every wheel on the span.
    #[inline(always)]
    fn reduce_bridge_rhs(&mut self, model: &Model, kin: &Kinematics, b: &[f64], cc: f64, ck: f64) {
        let n = self.n;
        let wheels = &model.train.wheels;
        self.y[..n].copy_from_slice(&b[..n]);
        for (i, &k) in kin.on.iter().enumerate() {
            let wh = &wheels[k];
            let kappa = cc * wh.damping_n_s_m + ck * wh.stiffness_n_m;
            self.kappa[i] = kappa;
            let f = kappa * wh.attach.dot(&self.yx[model.train.units[wh.unit].offset..]);
            if f != 0.0 {
                let r = kin.window(i);
                axpy(self.lanes, &mut self.y[r.clone()], f, &kin.phi(i)[r]);
            }
        }
    }

    /// Stage 3, the coupling rows of the wheels on the span: ψ_k and χ_k, then the
    /// Schur-complement rows
    /// g_k = ψ_k + κ_k Σ_l H_kl χ_l over the wheels l of the same unit.
    #[inline(always)]
    pub(crate) fn coupling_rows(&mut self, model: &Model, kin: &Kinematics, cc: f64, ck: f64) {
        let n = self.n;
        let fac = &self.fac[self.cur];
        let v = model.speed_m_s;
        let wheels = &model.train.wheels;
        let w_on = kin.on.len();
        for (i, &k) in kin.on.iter().enumerate() {
            let wh = &wheels[k];
            let (mw, k1, c1) = (wh.mass_kg, wh.stiffness_n_m, wh.damping_n_s_m);
            let al = mw + cc * c1 + ck * k1;
            let be = 2.0 * cc * v * mw + ck * v * c1;
            let ga = ck * v * v * mw;
            let kap = self.kappa[i];
            let ch = ck * v * c1;
            let (phi, dphi, ddphi) = (kin.phi(i), kin.dphi(i), kin.ddphi(i));
            let g = &mut self.g[i * n..(i + 1) * n];
            let chi = &mut self.chi[i * n..(i + 1) * n];
            let psi = &mut self.psi[i * n..(i + 1) * n];
            let l = self.lanes;
            let (alv, bev, gav) = (l.splat(al), l.splat(be), l.splat(ga));
            let (nkv, chv) = (l.splat(-kap), l.splat(ch));
            let blocks = g
                .as_chunks_mut::<4>()
                .0
                .iter_mut()
                .zip(psi.as_chunks_mut::<4>().0.iter_mut())
                .zip(chi.as_chunks_mut::<4>().0.iter_mut())
                .zip(
                    phi.as_chunks::<4>()
                        .0
                        .iter()
                        .zip(dphi.as_chunks::<4>().0.iter()),
                )
                .zip(ddphi.as_chunks::<4>().0.iter());
            for ((((gb, pb), cb), (fb, dfb)), ddb) in blocks {
                let (f, df) = (l.load(fb), l.load(dfb));
                let gv = l.add(
                    l.add(l.mul(alv, f), l.mul(bev, df)),
                    l.mul(gav, l.load(ddb)),
                );
                l.store(gv, gb);
                l.store(gv, pb);
                l.store(l.sub(l.mul(nkv, f), l.mul(chv, df)), cb);
            }
            for j in n / 4 * 4..n {
                let (f, df) = (phi[j], dphi[j]);
                g[j] = al * f + be * df + ga * ddphi[j];
                psi[j] = g[j];
                chi[j] = -kap * f - ch * df;
            }
        }
        // the wheels of one unit on the span are consecutive slots
        let mut first = 0;
        for i in 0..w_on {
            let k = kin.on[i];
            let ui = wheels[k].unit;
            if wheels[kin.on[first]].unit != ui {
                first = i;
            }
            if self.kappa[i] == 0.0 {
                continue;
            }
            let start = model.train.units[ui].wheels.start;
            for l in first..w_on {
                let kl = kin.on[l];
                if wheels[kl].unit != ui {
                    break;
                }
                let f = self.kappa[i] * fac.h[k * self.hw + (kl - start)];
                let chi = &self.chi[l * n..(l + 1) * n];
                axpy(self.lanes, &mut self.g[i * n..(i + 1) * n], f, chi);
            }
        }
    }

    /// Stage 4, Sherman–Morrison–Woodbury with the W×W capacitance matrix:
    /// S⁻¹b̂ = D⁻¹b̂ − D⁻¹Φᵀ(I + G D⁻¹ Φᵀ)⁻¹ G D⁻¹ b̂, into `y`.
    #[inline(always)]
    fn woodbury(&mut self, kin: &Kinematics) -> Result<(), Singular> {
        let n = self.n;
        let fac = &self.fac[self.cur];
        let w_on = kin.on.len();
        for (yb, db) in self
            .y
            .as_chunks_mut::<4>()
            .0
            .iter_mut()
            .zip(fac.inv_d.as_chunks::<4>().0.iter())
        {
            let l = self.lanes;
            l.store(l.mul(l.load(yb), l.load(db)), yb);
        }
        for j in n / 4 * 4..n {
            self.y[j] *= fac.inv_d[j];
        }
        if w_on > 0 {
            scale_rows(self.lanes, kin, &fac.inv_d, &mut self.phid, n);
            // g_i against four rows of φ∘D⁻¹ per pass
            let lanes = self.lanes;
            let pd = |l: usize| &self.phid[l * n..(l + 1) * n];
            for i in 0..w_on {
                let gi = &self.g[i * n..(i + 1) * n];
                let row = &mut self.cap[i * w_on..(i + 1) * w_on];
                let l = cap_blocks(lanes, kin, gi, &self.phid, n, row);
                let sy = match w_on - l {
                    0 => dots(lanes, gi, [&self.y[..n]])[0],
                    1 => {
                        let [c0, sy] = dots(lanes, gi, [pd(l), &self.y[..n]]);
                        row[l] = c0;
                        sy
                    }
                    2 => {
                        let [c0, c1, sy] = dots(lanes, gi, [pd(l), pd(l + 1), &self.y[..n]]);
                        row[l..].copy_from_slice(&[c0, c1]);
                        sy
                    }
                    _ => {
                        let [c0, c1, c2, sy] =
                            dots(lanes, gi, [pd(l), pd(l + 1), pd(l + 2), &self.y[..n]]);
                        row[l..].copy_from_slice(&[c0, c1, c2]);
                        sy
                    }
                };
                self.s[i] = sy;
                row[i] += 1.0;
            }
            if !solve_small(&mut self.cap[..w_on * w_on], w_on, &mut self.s[..w_on]) {
                return Err(Singular);
            }
            for l in 0..w_on {
                let sl = self.s[l];
                let r = kin.window(l);
                let pd = &self.phid[l * n..(l + 1) * n];
                axpy(self.lanes, &mut self.y[r.clone()], -sl, &pd[r]);
            }
        }
        Ok(())
    }

    /// The batched integration's share of stage 4: φ∘D⁻¹ of the wheels on the span, the
    /// capacitance matrix I + G D⁻¹ Φᵀ (each entry the same dot product as in [`Self::woodbury`];
    /// kept in `cap0`) and, as [`CapPath`] says, its LU factors (`cap`, `lu_inv`, `lu_piv`), once
    /// for every job of a batch.
    #[inline(always)]
    pub(crate) fn capacitance(&mut self, kin: &Kinematics) -> Result<(), Singular> {
        let n = self.n;
        let fac = &self.fac[self.cur];
        let w_on = kin.on.len();
        scale_rows(self.lanes, kin, &fac.inv_d, &mut self.phid, n);
        let lanes = self.lanes;
        let pd = |l: usize| &self.phid[l * n..(l + 1) * n];
        for i in 0..w_on {
            let gi = &self.g[i * n..(i + 1) * n];
            let row = &mut self.cap[i * w_on..(i + 1) * w_on];
            let l = cap_blocks(lanes, kin, gi, &self.phid, n, row);
            match w_on - l {
                0 => {}
                1 => row[l] = dots(lanes, gi, [pd(l)])[0],
                2 => row[l..].copy_from_slice(&dots(lanes, gi, [pd(l), pd(l + 1)])),
                _ => row[l..].copy_from_slice(&dots(lanes, gi, [pd(l), pd(l + 1), pd(l + 2)])),
            }
            row[i] += 1.0;
        }
        let m2 = w_on * w_on;
        self.cap0[..m2].copy_from_slice(&self.cap[..m2]);
        self.cap_path = if w_on > 8 {
            if !lu_factor_large(&mut self.cap[..m2], w_on, &mut self.lu_piv) {
                return Err(Singular);
            }
            CapPath::Large
        } else if lu_factor(
            &mut self.cap[..m2],
            w_on,
            &mut self.lu_inv,
            &mut self.lu_piv,
        ) && (0..w_on).all(|c| self.lu_piv[c] == c)
            && !self.per_job_capacitance
        {
            CapPath::Shared
        } else {
            CapPath::PerJob
        };
        Ok(())
    }

    /// Stage 5, back-substitution: a_q = y, and the vehicles
    /// a_x = y_u − Σ_k A_v⁻¹ e_k (χ_k · a_q).
    #[inline(always)]
    fn back_substitute(&mut self, model: &Model, kin: &Kinematics, a: &mut [f64]) {
        let n = self.n;
        let fac = &self.fac[self.cur];
        let wheels = &model.train.wheels;
        a[..n].copy_from_slice(&self.y[..n]);
        a[n..].copy_from_slice(&self.yx);
        for (i, &k) in kin.on.iter().enumerate() {
            let r = kin.window(i);
            let chi = &self.chi[i * n..(i + 1) * n];
            let c = dot(self.lanes, &chi[r.clone()], &a[r]);
            if c != 0.0 {
                let unit = &model.train.units[wheels[k].unit];
                let o = n + unit.offset;
                let ae = &fac.ainv_e[self.vec_at[k]..self.vec_at[k] + unit.dofs];
                for (x, e) in a[o..o + unit.dofs].iter_mut().zip(ae) {
                    *x -= e * c;
                }
            }
        }
    }
}

/// φ_l∘D⁻¹ of every wheel slot l on the span into `phid` (rows of n).
#[inline(always)]
fn scale_rows<L: Lanes>(lanes: L, kin: &Kinematics, inv_d: &[f64], phid: &mut [f64], n: usize) {
    for l in 0..kin.on.len() {
        scale_into(lanes, &mut phid[l * n..(l + 1) * n], kin.phi(l), inv_d);
    }
}

/// Row i of the capacitance matrix over the whole blocks of four wheels: g_i against four rows
/// of φ∘D⁻¹ per pass, into `row`; returns the first wheel left (the caller does the rest, 0–3
/// wheels, over all modes). Shared by the one-job solve and the batched integration, so both
/// compute every entry with the same dot product.
#[inline(always)]
fn cap_blocks<L: Lanes>(
    lanes: L,
    kin: &Kinematics,
    gi: &[f64],
    phid: &[f64],
    n: usize,
    row: &mut [f64],
) -> usize {
    let pd = |l: usize| &phid[l * n..(l + 1) * n];
    let mut l = 0;
    while l + 4 <= kin.on.len() {
        // φ_l∘D⁻¹ is zero outside slot l's window: the dots run over the four windows' span
        // (all modes but on a series of simply supported spans)
        let lo = (l..l + 4).map(|m| kin.window(m).start).min().unwrap_or(0);
        let hi = (l..l + 4).map(|m| kin.window(m).end).max().unwrap_or(n);
        let w = lo..hi;
        let d = dots(
            lanes,
            &gi[w.clone()],
            [
                &pd(l)[w.clone()],
                &pd(l + 1)[w.clone()],
                &pd(l + 2)[w.clone()],
                &pd(l + 3)[w],
            ],
        );
        row[l..l + 4].copy_from_slice(&d);
        l += 4;
    }
    l
}

/// y = A x for a d×d column-major A (d = y.len() = x.len()).
#[inline(always)]
fn matvec(a: &[f64], x: &[f64], y: &mut [f64]) {
    match y.len() {
        6 => {
            let y: &mut [f64; 6] = y.try_into().expect("6 entries");
            *y = mv::<6>(a, x);
        }
        _ => {
            y.iter_mut().for_each(|y| *y = 0.0);
            mv_add(a, x, y);
        }
    }
}

/// b = −(C ẋ + K x) for a unit's d×d column-major C and K.
#[inline(always)]
fn damping_stiffness_forces(c: &[f64], k: &[f64], xd: &[f64], x: &[f64], b: &mut [f64]) {
    match b.len() {
        6 => {
            let (cx, kx) = (mv::<6>(c, xd), mv::<6>(k, x));
            for ((b, c), k) in b.iter_mut().zip(cx).zip(kx) {
                *b = -(c + k);
            }
        }
        _ => {
            b.iter_mut().for_each(|b| *b = 0.0);
            mv_add(c, xd, b);
            mv_add(k, x, b);
            b.iter_mut().for_each(|b| *b = -*b);
        }
    }
}

/// A x for a compile-time size (unrolled; the 6 DOFs of a car).
#[inline(always)]
fn mv<const D: usize>(a: &[f64], x: &[f64]) -> [f64; D] {
    let a: &[[f64; D]] = a.as_chunks::<D>().0;
    let mut y = [0.0; D];
    for (col, xj) in a.iter().zip(x).take(D) {
        for (yi, aij) in y.iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
    y
}

/// y += A x, any size.
#[inline(always)]
fn mv_add(a: &[f64], x: &[f64], y: &mut [f64]) {
    let d = y.len();
    for (col, xj) in a.chunks_exact(d).zip(x) {
        for (yi, aij) in y.iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
}
