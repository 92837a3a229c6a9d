//! The passage driver: a resolved case (or a built model) through the step loop to its
//! [`Outcome`]. The integrator ([`super::newmark`]) and the observer
//! ([`crate::observe::response::Recorder`]) meet here and only here.

use crate::error::SolveError;
use crate::input::case::Case;
use crate::input::params::Integrator;
use crate::input::params::Params;
use crate::model::{self as model_layer, bridge, statics, vehicle, Model};
use crate::numeric::simd;
use crate::observe::response::{self, History, Summary};
use crate::solve::exact_modal::LoadCache;
use crate::solve::{contact, exact_modal, monolithic, newmark, structured};
use crate::Error;

/// The result of one passage.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub summary: Summary,
    /// Time histories at the nominal steps, when asked for.
    pub history: Option<History>,
}

/// Which linear algebra to use for the Newmark steps (a passage that resolved to the exact
/// modal solver, `solver.method`, runs that whatever the method).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Method {
    /// Structured elimination + Sherman–Morrison–Woodbury (production); on x86-64 the step
    /// loop runs with AVX2 when the CPU has it (bit-identical to the baseline build).
    #[default]
    Structured,
    /// The structured solver compiled for the baseline ISA only (to check that the AVX2
    /// step loop gives identical numbers).
    StructuredBaseline,
    /// Dense assembly and LU of the whole system (reference).
    Monolithic,
}

/// How to run a passage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Record time histories at the nominal steps.
    pub history: bool,
    /// The linear algebra of the steps.
    pub kernel: Method,
}

/// Resolve and simulate a case with the production solver: the summary of the passage.
pub fn simulate(case: &Case) -> Result<Summary, Error> {
    let params = case.resolve()?;
    Ok(simulate_with(&params, &Options::default())?.summary)
}

/// Critical speeds v_cr,k = d·f₁/k (k = 1…4) of resolved parameters \[m/s\]: d the load
/// period of a train of identical units, f₁ the first bridge frequency; empty without a period.
pub fn critical_speeds_m_s(params: &Params) -> Vec<f64> {
    model_layer::critical_speeds(
        &bridge::Bridge::new(&params.bridge),
        &vehicle::Train::new(&params.vehicle),
    )
}

/// Simulate resolved parameters.
pub fn simulate_with(params: &Params, options: &Options) -> Result<Outcome, SolveError> {
    let model = Model::new(params);
    simulate_model(&model, options.history, options.kernel)
}

/// [`simulate_with`], a continuous deck's load table read from (or kept in) `loads`: the
/// passages of a speed sweep share one (the same bits as without the cache).
pub fn simulate_with_loads(
    params: &Params,
    options: &Options,
    loads: &LoadCache,
) -> Result<Outcome, SolveError> {
    let model = Model::new(params);
    simulate_model_with(&model, options.history, options.kernel, Some(loads))
}

/// Whether the production step loop runs on AVX2 on this CPU (else on the baseline lanes;
/// both give the same bits).
#[doc(hidden)]
pub fn uses_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        simd::Avx::detect().is_some()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Simulate a built model.
#[doc(hidden)]
pub fn simulate_model(model: &Model, history: bool, method: Method) -> Result<Outcome, SolveError> {
    simulate_model_with(model, history, method, None)
}

/// [`simulate_model`] with the load tables of `loads`.
fn simulate_model_with(
    model: &Model,
    history: bool,
    method: Method,
    loads: Option<&LoadCache>,
) -> Result<Outcome, SolveError> {
    let exact_static = model.solver.integrator == Integrator::ExactModal
        && model.solver.static_correction
        && model.speed_m_s > 0.0;
    // the DAF's reference: the exact static maximum when the displacements are corrected,
    // else the same modes' (paper Eq. 25)
    let static_max = if exact_static {
        statics::exact_static_max_midspans(model)
    } else {
        statics::static_max_midspans(model)
    };
    let mut rec = response::Recorder::new(model, history);
    if model.speed_m_s == 0.0 {
        // static passage: the dynamic response equals the static one
        // (the peaks set before `finish`, which then takes the maxima over the spans)
        for (sp, st) in rec.summary.spans.iter_mut().zip(&static_max) {
            sp.max_midspan_deflection_m = *st;
        }
        rec.summary.max_midspan_deflection_m = static_max[0];
        let (summary, hist) = rec.finish(model, &static_max, 0);
        let mut summary = summary;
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
    if let Some(layer) = &model.track_layer {
        let steps = crate::solve::track::integrate(model, layer, &mut rec)?;
        let (summary, history) = rec.finish(model, &static_max, steps);
        return Ok(Outcome { summary, history });
    }
    if !model.contact.is_rigid() {
        let steps = contact::integrate(model, &mut rec)?;
        let (summary, history) = rec.finish(model, &static_max, steps);
        return Ok(Outcome { summary, history });
    }
    if model.solver.integrator == Integrator::ExactModal {
        let steps = exact_modal::integrate(model, &mut rec, loads)?;
        let (summary, history) = rec.finish(model, &static_max, steps);
        return Ok(Outcome { summary, history });
    }
    let steps = match method {
        Method::Structured => integrate_fastest(model, &mut rec)?,
        Method::StructuredBaseline => {
            let mut k = structured::StructuredBaseline::new(model);
            newmark::integrate(model, &mut k, &mut rec)?
        }
        Method::Monolithic => {
            let mut k = monolithic::Monolithic::new(model);
            newmark::integrate(model, &mut k, &mut rec)?
        }
    };
    let (summary, history) = rec.finish(model, &static_max, steps);
    Ok(Outcome { summary, history })
}

/// The production step loop on the widest vectors the CPU has: with AVX2, the same source
/// compiled a second time with AVX2 enabled (the step functions are `#\[inline(always)\]` into
/// it) and its kernels on [`simd::Avx`] lanes, chosen at run time; otherwise the baseline
/// build on [`simd::Baseline`] lanes. Rust never fuses a multiply and an add and the kernels
/// reduce their four lanes in one fixed order, so both give bit-identical results.
fn integrate_fastest(model: &Model, rec: &mut response::Recorder) -> Result<usize, SolveError> {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = simd::Avx::detect() {
        let mut k = structured::StructuredOn::with_lanes(model, avx);
        // SAFETY: the token proves the CPU has AVX2.
        return unsafe { integrate_avx2(model, &mut k, rec, avx) };
    }
    let mut k = structured::StructuredOn::with_lanes(model, simd::Baseline::default());
    newmark::integrate(model, &mut k, rec)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_avx2(
    model: &Model,
    kernel: &mut structured::StructuredOn<simd::Avx>,
    rec: &mut response::Recorder,
    avx: simd::Avx,
) -> Result<usize, SolveError> {
    newmark::integrate_with(model, kernel, rec, avx)
}
