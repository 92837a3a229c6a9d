//! # tbi-solver — train–bridge dynamic interaction, pure numerics
//!
//! A simply supported Euler–Bernoulli bridge by modal superposition, crossed at constant speed
//! by moving forces, moving masses, a sprung mass or a train of 10-DOF cars whose wheelsets stay
//! on the rail; rail irregularities (random by spectral representation, deterministic defects);
//! the coupled system integrated by Newmark-β. No threads, no files, no CLI.
//!
//! **Sign convention:** vertical displacements positive **downward** (deflection, wheel and body
//! motion, rail irregularity = a dip); pitch positive when the leading end moves down.
//!
//! Principal types, one file per concept:
//! * [`case::Case`] — the JSON-facing parameters, validated once ([`case::Case::validate`]);
//! * [`model::Model`] — the resolved model; [`bridge::Bridge`], [`vehicle::Train`], [`track::Track`];
//! * [`newmark::integrate`] — the time integration, over a [`newmark::Kernel`]:
//!   [`structured::Structured`] (production) or [`monolithic::Monolithic`] (dense reference);
//! * [`simd`] — the four-lane vector kernels of the step loop (AVX at run time, SSE2 baseline,
//!   bit-identical);
//! * [`response::Summary`], [`response::History`] — the results;
//! * [`reference`] — closed forms and benchmarks with known answers.
//!
//! ```
//! let case = tbi_solver::case::Case { speed_m_s: 60.0, ..Default::default() };
//! let out = tbi_solver::simulate(&case, false).unwrap();
//! assert!(out.summary.daf > 1.0);
//! ```
//!
//! # References
//! * The paper implemented: `shared/reference/paper.txt`; parameters `shared/reference/MODEL.md`.
//! * L. Frýba, *Dynamics of Railway Bridges*, Thomas Telford, 1996 (FRA spectra, moving loads).
//! * Y.B. Yang, J.D. Yau, Y.S. Wu, *Vehicle–Bridge Interaction Dynamics*, World Scientific, 2004.
//! * N.M. Newmark, A method of computation for structural dynamics, J. Eng. Mech. 85 (1959).

pub mod bridge;
pub mod case;
pub mod comfort;
pub mod error;
pub mod model;
pub mod monolithic;
pub mod newmark;
pub mod reference;
pub mod response;
pub mod simd;
pub mod statics;
pub mod structured;
pub mod track;
pub mod validation;
pub mod vehicle;

pub use case::Case;
pub use error::{ParamError, SolveError};
pub use model::Model;
pub use response::{History, Summary};

/// The result of one passage.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub summary: Summary,
    /// Time histories at the nominal steps, when asked for.
    pub history: Option<History>,
}

/// Which linear algebra to use for the steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Structured elimination + Sherman–Morrison–Woodbury (production); on x86-64 the step
    /// loop runs with AVX2 when the CPU has it (bit-identical to the baseline build).
    Structured,
    /// The structured solver compiled for the baseline ISA only (to check that the AVX2
    /// step loop gives identical numbers).
    StructuredBaseline,
    /// Dense assembly and LU of the whole system (reference).
    Monolithic,
}

/// Validate, resolve and simulate a case with the production solver.
pub fn simulate(case: &Case, history: bool) -> Result<Outcome, SolveError> {
    let model = Model::new(case)?;
    simulate_model(&model, history, Method::Structured)
}

/// Simulate a resolved model.
pub fn simulate_model(model: &Model, history: bool, method: Method) -> Result<Outcome, SolveError> {
    let (static_max, _) = statics::static_max_midspan(model);
    let mut rec = response::Recorder::new(model, history);
    if model.speed_m_s == 0.0 {
        // static passage: the dynamic response equals the static one
        let (summary, hist) = rec.finish(model, static_max, 0);
        let mut summary = summary;
        summary.max_midspan_deflection_m = static_max;
        summary.daf = 1.0;
        summary.min_contact_force_n = model
            .train
            .wheels
            .iter()
            .map(|w| w.static_load_n)
            .fold(f64::INFINITY, f64::min);
        summary.max_contact_force_n = model
            .train
            .wheels
            .iter()
            .map(|w| w.static_load_n)
            .fold(f64::NEG_INFINITY, f64::max);
        summary.contact_loss = summary.min_contact_force_n < 0.0;
        return Ok(Outcome {
            summary,
            history: hist,
        });
    }
    let steps = match method {
        Method::Structured => integrate_fastest(model, &mut rec)?,
        Method::StructuredBaseline => {
            let mut k = structured::Structured::new(model);
            newmark::integrate(model, &mut k, &mut rec)?
        }
        Method::Monolithic => {
            let mut k = monolithic::Monolithic::new(model);
            newmark::integrate(model, &mut k, &mut rec)?
        }
    };
    let (summary, history) = rec.finish(model, static_max, steps);
    Ok(Outcome { summary, history })
}

/// The production step loop on the widest vectors the CPU has: with AVX2, the same source
/// compiled a second time with AVX2 enabled (the step functions are `#[inline(always)]` into
/// it) and its kernels on [`simd::Avx`] lanes, chosen at run time; otherwise the baseline
/// build on [`simd::Baseline`] lanes. Rust never fuses a multiply and an add and the kernels
/// reduce their four lanes in one fixed order, so both give bit-identical results.
fn integrate_fastest(model: &Model, rec: &mut response::Recorder) -> Result<usize, SolveError> {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = simd::Avx::detect() {
        let mut k = structured::Structured::with_lanes(model, avx);
        // SAFETY: the token proves the CPU has AVX2.
        return unsafe { integrate_avx2(model, &mut k, rec, avx) };
    }
    let mut k = structured::Structured::new(model);
    newmark::integrate(model, &mut k, rec)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_avx2(
    model: &Model,
    kernel: &mut structured::Structured<simd::Avx>,
    rec: &mut response::Recorder,
    avx: simd::Avx,
) -> Result<usize, SolveError> {
    newmark::integrate_with(model, kernel, rec, avx)
}
