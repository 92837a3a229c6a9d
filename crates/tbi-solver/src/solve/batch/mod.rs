//! Batched integration: several passages that differ only in their random rail irregularity,
//! integrated in lock-step (`docs/performance.md`, "Batched integration").
//!
//! With the wheels always on the rail, the coupled matrices of a step depend on the wheel
//! positions, the speed, the bridge, the train and the step size — not on the rail, which
//! enters the right-hand side only. Jobs whose resolved parameters are equal but for the
//! roughness ([`shared_part`]) have the same model, the same event times and so the same steps:
//! the mode shapes at the wheels, the vehicle factorisations, the coupling rows, the capacitance
//! matrix and its LU are computed once per step for all of them.
//!
//! The system is linear in the rail, and a class's profile is √A times its unit profile (the
//! same phases with the spectrum's level A = 1, [`unit_profile`]). A batch integrates one base
//! passage (static loads, defects, no random roughness) and one passage per distinct unit
//! profile (the roughness alone); a rough job is base + √A × unit — its contact forces, the state
//! entries its recorder reads, its modal projections — and a job without roughness is the base
//! passage. The classes of one sample share one unit passage.
//!
//! The passages run four to a vector (AVX2 or SSE2 lanes), each lane doing exactly the IEEE
//! operations of the unbatched step in the same order (the kernel's four accumulators, its
//! matrix-vector chains; where the unbatched step skips work on a condition that differs between
//! lanes, the lanes that skip it keep their values exactly). The jobs are observed four to a
//! vector too: the combination, the comfort filters and the peaks (compare and blend). A job's
//! result is therefore a function of its parameters alone, the same bits whatever its batch, its
//! companions or its lane; a job without roughness equals the unbatched solver bit for bit, a
//! rough one within rounding (`tests/solver/batch.rs`).
//!
//! A passage that fails (a non-finite state, a singular solve of its own right-hand side) fails
//! the jobs made of it; a job that loses contact when asked to fail on it leaves alone; the
//! others go on. A shared factorisation that fails fails every job, as it would alone.

//!
//! The plan (this file: the lanes, passages, groups and their set-up), the step loop
//! (`step`) and the observation of the jobs (`observe`).

mod observe;
mod step;

use step::integrate;

use crate::error::SolveError;
use crate::input::params::{Integrator, Params, RandomParams, Roughness, Spectrum, TrackParams};
use crate::model::track::Track;
use crate::model::Model;
use crate::observe::comfort::MeterLanes;
use crate::observe::response::{PeaksLanes, Recorder};
use crate::solve::driver::Outcome;

/// Jobs per vector.
pub const LANES: usize = 4;

/// Four lanes of one quantity, lane l for job l of a group.
pub(super) type Lv = [f64; LANES];

/// The part of resolved parameters that the jobs of a batch share: all but the random
/// roughness (its class or spectrum, seed, harmonics, band, amplitude convention and fade-in
/// enter the rail profile only, i.e. the right-hand side).
pub fn shared_part(p: &Params) -> Params {
    let mut q = p.clone();
    q.track.roughness = Roughness::Smooth;
    q
}

/// Why parameters cannot be integrated as one batch.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BatchError {
    /// Job `index` differs from job 0 in more than the roughness.
    #[error("job {index} of the batch differs from job 0 in more than the random roughness")]
    NotShared { index: usize },
}

/// One integrated passage of a batch: the base passage (static loads, defects, no random
/// roughness) or the response to one unit random profile alone (no static loads, no defects).
pub(super) struct Lane {
    pub(super) track: Track,
    pub(super) flat: bool,
    /// The static wheel loads act (the base passage).
    pub(super) gravity: bool,
    pub(super) error: Option<SolveError>,
}

/// Where a job's response comes from: the base passage itself (a job without random
/// roughness), or the base passage plus `scale` times the response to the unit profile
/// integrated in lane `lane` (a rough job: its profile is `scale` times that unit profile).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Source {
    Base,
    Unit { lane: usize, scale: f64 },
}

/// One job of a batch: its source, its recorder, its fate.
pub(super) struct Job {
    pub(super) src: Source,
    pub(super) rec: Option<Recorder>,
    pub(super) error: Option<SolveError>,
}

/// The state of a group of [`LANES`] integrated passages, one [`Lv`] per quantity.
pub(super) struct Group {
    /// Indices into the lanes of the batch (None: padding).
    pub(super) jobs: [Option<usize>; LANES],
    /// Lanes still integrating.
    pub(super) alive: [bool; LANES],
    /// 1 where the static loads act, 0 where not.
    pub(super) gravity: Lv,
    pub(super) u: Vec<Lv>,
    pub(super) ud: Vec<Lv>,
    pub(super) a: Vec<Lv>,
    pub(super) ut: Vec<Lv>,
    pub(super) vt: Vec<Lv>,
    pub(super) b: Vec<Lv>,
    pub(super) y: Vec<Lv>,
    pub(super) yx: Vec<Lv>,
    pub(super) s: Vec<Lv>,
    pub(super) n_known: Vec<Lv>,
    pub(super) contact: Vec<Lv>,
    /// (r, r′, r″) under every wheel.
    pub(super) rail: Vec<[Lv; 3]>,
    /// Units at rest in every lane (their rows are zero this step).
    pub(super) idle: Vec<bool>,
    /// When the lanes of the group that have a random profile have it on one grid: the lane
    /// whose profile each vector lane reads (None: no profile, a zero rail; padding reads the
    /// first profile), for the rail in vectors, their table cells interleaved lane by lane,
    /// and 1 where the lane has the defects.
    pub(super) grid: Option<[Option<usize>; LANES]>,
    pub(super) cells: Vec<[Lv; 6]>,
    pub(super) defect_mask: Lv,
    /// The recorders' modal projections of the current instant.
    pub(super) proj: Vec<Lv>,
}

/// How an observed group's states come from the integrated passages (the same operations in
/// every case: base, or base + scale × unit, lane by lane).
#[derive(Debug, Clone, Copy)]
pub(super) enum Combine {
    /// Every lane rough, its unit passage in lane i of integration group k: whole vectors.
    Aligned(usize),
    /// Every lane rough (padding reads lane 0's passage): unit values gathered
    /// (integration group, lane) into a vector.
    Gather([(usize, usize); LANES]),
    /// Some lane is the base passage itself: lane by lane.
    Mixed,
}

/// Four jobs of a batch observed together: their combined state (only the entries the
/// recorders read), contact forces, projections and comfort meters.
pub(super) struct ObsGroup {
    /// Indices into the jobs of the batch (None: padding).
    pub(super) jobs: [Option<usize>; LANES],
    pub(super) alive: [bool; LANES],
    /// How the lanes' states are combined from the passages.
    pub(super) combine: Combine,
    pub(super) scale: Lv,
    pub(super) u: Vec<Lv>,
    pub(super) a: Vec<Lv>,
    pub(super) contact: Vec<Lv>,
    /// The recorders' modal projections of the current instant.
    pub(super) proj: Vec<Lv>,
    /// The comfort meters of every car (Sperling, W_k, unweighted), four jobs each.
    pub(super) meters: Vec<[MeterLanes; 3]>,
    /// The peaks in vectors (one span, no history), else None: each job's recorder.
    pub(super) peaks: Option<PeaksLanes>,
}

impl Group {
    fn new(model: &Model, jobs: [Option<usize>; LANES]) -> Group {
        let (nd, n, nw) = (model.dofs(), model.modes(), model.train.wheels.len());
        let z = [0.0; LANES];
        Group {
            jobs,
            alive: jobs.map(|j| j.is_some()),
            gravity: z,
            u: vec![z; nd],
            ud: vec![z; nd],
            a: vec![z; nd],
            ut: vec![z; nd],
            vt: vec![z; nd],
            b: vec![z; nd],
            y: vec![z; n],
            yx: vec![z; model.train.dofs()],
            s: vec![z; nw],
            n_known: vec![z; nw],
            contact: vec![z; nw],
            rail: vec![[z; 3]; nw],
            idle: vec![false; model.train.units.len()],
            grid: None,
            cells: Vec::new(),
            defect_mask: z,
            proj: Vec::new(),
        }
    }
}

/// A random profile's unit profile (the same phases, band, harmonics, convention and fade-in
/// with the spectrum's level A set to 1) and the factor √A that scales it to the profile: the
/// harmonic amplitudes √(c A S₁(n_k) Δn) are √A times those of the unit spectrum S₁.
pub fn unit_profile(r: &RandomParams) -> (RandomParams, f64) {
    let mut unit = r.clone();
    let level = match &mut unit.spectrum {
        Spectrum::Fryba { a, .. } => std::mem::replace(a, 1.0),
        Spectrum::FraUs { av_cm2_rad_m } => std::mem::replace(av_cm2_rad_m, 1.0),
    };
    (unit, level.sqrt())
}

/// Integrate passages that differ only in their roughness as one batch (see module docs):
/// one outcome per job, in order. A job without random roughness equals
/// [`crate::solve::simulate_with`] on its parameters bit for bit; a rough job is the base passage
/// plus √A times the response to its unit profile ([`unit_profile`]), which equals
/// [`crate::solve::simulate_with`] within rounding (≤ 1e-12 relative, `tests/solver/batch.rs`) and does
/// not depend on the batch. `history[i]` asks for job i's time histories.
pub fn simulate_batch(
    params: &[Params],
    history: &[bool],
) -> Result<Vec<Result<Outcome, SolveError>>, BatchError> {
    simulate_batch_hooked(params, history, Hooks::default())
}

/// What the tests of the batch's failure handling plant in a batch ([`testing`]); nothing in
/// a production run.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Hooks {
    /// The passage (lane index), the step and the kind of a planted failure.
    pub(super) fault: Option<(usize, usize, testing::Planted)>,
    /// Solve every capacitance system job by job (the path taken when the shared LU would
    /// swap rows).
    pub(super) per_job_capacitance: bool,
}

/// Hooks for the tests of the batch's failure handling (not part of the model): a failure
/// planted in one passage of a batch, and the per-job capacitance solve forced. Physical
/// inputs do not reach these cases on demand: a unit passage is the response to an A = 1
/// profile (never non-finite), and partial pivoting of the capacitance matrix I + G D⁻¹Φᵀ did
/// not swap rows in any case tried (bridges of 300 to 20 000 kg/m, primary suspensions up to
/// 10¹⁴ N/m, moving and sprung masses).
#[doc(hidden)]
pub mod testing {
    use super::*;

    /// A planted failure.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Planted {
        /// The passage's accelerations turn non-finite after the solve of the step.
        NonFinite,
        /// The passage's right-hand side turns non-finite before its capacitance solve (a
        /// solve that fails for this passage alone).
        Singular,
    }

    /// [`simulate_batch`] with a failure planted at step `step` in the passage job `job` is
    /// made of (its unit passage; the base passage for a smooth job), and with the
    /// capacitance systems solved job by job when `per_job_capacitance`.
    pub fn simulate_batch_planted(
        params: &[Params],
        history: &[bool],
        fault: Option<(usize, usize, Planted)>,
        per_job_capacitance: bool,
    ) -> Result<Vec<Result<Outcome, SolveError>>, BatchError> {
        simulate_batch_hooked(
            params,
            history,
            Hooks {
                fault,
                per_job_capacitance,
            },
        )
    }
}

fn simulate_batch_hooked(
    params: &[Params],
    history: &[bool],
    hooks: Hooks,
) -> Result<Vec<Result<Outcome, SolveError>>, BatchError> {
    let Some(first) = params.first() else {
        return Ok(Vec::new());
    };
    let shared = shared_part(first);
    if let Some(index) = params.iter().position(|p| shared_part(p) != shared) {
        return Err(BatchError::NotShared { index });
    }
    let keep = |i: usize| history.get(i).copied().unwrap_or(false);
    if shared.solver.integrator == Integrator::ExactModal
        || shared.contact != crate::input::params::ContactParams::Rigid
        || shared.track.structure.is_some()
        || shared.track.measured.is_some()
        || shared.solver.force_outputs
    {
        // moving forces: no rail enters, and each passage is cheap alone; a contact law: the
        // wheels are degrees of freedom, which the lanes do not carry; force outputs: the
        // one-job recorder computes them from each job's contact forces
        let options = |i| crate::solve::Options {
            history: keep(i),
            ..Default::default()
        };
        return Ok((0..params.len())
            .map(|i| crate::solve::simulate_with(&params[i], &options(i)))
            .collect());
    }
    let model = Model::new(&shared);
    if model.speed_m_s == 0.0 {
        // at rest the rail does not enter: each job is the static passage
        return Ok((0..params.len())
            .map(|i| {
                let mut out = crate::solve::simulate_model(
                    &model,
                    keep(i),
                    crate::solve::Method::Structured,
                )?;
                out.summary.track_sigma_d1_m = track_sigma_d1(&model, &params[i]);
                Ok(out)
            })
            .collect());
    }
    // one lane per distinct unit profile, in order of first use, then the base passage
    let mut units: Vec<RandomParams> = Vec::new();
    let mut jobs: Vec<Job> = params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let src = match p.track.roughness.random() {
                None => Source::Base,
                Some(r) => {
                    let (unit, scale) = unit_profile(r);
                    let lane = units.iter().position(|u| *u == unit).unwrap_or_else(|| {
                        units.push(unit);
                        units.len() - 1
                    });
                    Source::Unit { lane, scale }
                }
            };
            Job {
                src,
                rec: Some(Recorder::new(&model, keep(i))),
                error: None,
            }
        })
        .collect();
    let mut lanes: Vec<Lane> = units
        .into_iter()
        .map(|unit| {
            let track = model.track_of(&TrackParams {
                roughness: Roughness::Random(unit),
                defects: Vec::new(),
                ..shared.track.clone()
            });
            Lane {
                flat: false,
                track,
                gravity: false,
                error: None,
            }
        })
        .collect();
    let base = model.track_of(&shared.track);
    lanes.push(Lane {
        flat: base.defects.is_empty(),
        track: base,
        gravity: true,
        error: None,
    });
    let static_max = crate::model::statics::static_max_midspans(&model);
    // a planted failure: in the passage of the job it names
    let hooks = Hooks {
        fault: hooks.fault.map(|(job, step, kind)| {
            let lane = match jobs[job].src {
                Source::Base => lanes.len() - 1,
                Source::Unit { lane, .. } => lane,
            };
            (lane, step, kind)
        }),
        ..hooks
    };
    let steps = integrate_fastest(&model, &mut lanes, &mut jobs, hooks);
    let base = lanes.len() - 1;
    Ok(jobs
        .into_iter()
        .zip(params)
        .map(|(job, p)| {
            // the job's own failure, else that of a passage it is made of
            let lane_error = match job.src {
                Source::Base => lanes[base].error.clone(),
                Source::Unit { lane, .. } => lanes[lane]
                    .error
                    .clone()
                    .or_else(|| lanes[base].error.clone()),
            };
            match job.error.or(lane_error) {
                Some(e) => Err(e),
                None => {
                    let rec = job.rec.expect("a recorder while no error");
                    let (mut summary, history) = rec.finish(&model, &static_max, steps);
                    summary.track_sigma_d1_m = track_sigma_d1(&model, p);
                    Ok(Outcome { summary, history })
                }
            }
        })
        .collect())
}

/// A job's `track_sigma_d1_m`: the batch's shared model is smooth, so from the job's own
/// profile, as its own model has it (the same harmonics, fade and interval: the same bits).
fn track_sigma_d1(model: &Model, p: &Params) -> Option<f64> {
    p.track.roughness.random().map(|r| {
        crate::model::track::band_sigma_m(
            &crate::model::track::Harmonics::new(r),
            (model.x_front0_m, r.fade_in_m),
            (0.0, model.bridge.length_m),
            crate::model::track::D1_WAVELENGTHS_M,
        )
    })
}

/// The batched step loop on the widest lanes the CPU has (as `crate::solve::driver::integrate_fastest`).
pub(super) fn integrate_fastest(
    model: &Model,
    lanes: &mut [Lane],
    jobs: &mut [Job],
    hooks: Hooks,
) -> usize {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = crate::numeric::simd::Avx::detect() {
        // SAFETY: the token proves the CPU has AVX2.
        return unsafe { integrate_avx2(model, lanes, jobs, avx, hooks) };
    }
    integrate(
        model,
        lanes,
        jobs,
        crate::numeric::simd::Baseline::default(),
        hooks,
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn integrate_avx2(
    model: &Model,
    lanes: &mut [Lane],
    jobs: &mut [Job],
    avx: crate::numeric::simd::Avx,
    hooks: Hooks,
) -> usize {
    integrate(model, lanes, jobs, avx, hooks)
}
