//! Running a study's jobs: in parallel over jobs (rayon; the solver stays single-threaded),
//! each result appended to a records file ([`crate::files::records`]) and flushed as the job ends,
//! so a crash loses only the jobs in flight and a re-run resumes.
//!
//! * The folder's header ([`ResultsDir::prepare`]) refuses a different study.
//! * On resume, a truncated last line (a kill mid-write) is dropped, finished keys are skipped.
//! * Time histories of the jobs the study keeps are written before their record.
//! * Ctrl-C: no new job starts; the ones running finish and are kept.
//! * Jobs that differ only in their random roughness run as batches (at most
//!   [`RunOptions::batch`] jobs integrated in lock-step, [`tbi_solver::batch`]); a batch is the
//!   scheduling unit and its records are written when it ends. A job's record does not depend
//!   on its batch: the same bits alone, in any batch, on any number of threads.

use std::collections::HashSet;
use std::io::IsTerminal;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::files::records::{self, Appender, ErrorKind, JobRecord, Status, Timing};
use crate::files::results::ResultsDir;
use crate::io::output::{write_atomic, write_history_csv};
use crate::study::{Job, Study};

/// Options of a run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub threads: usize,
    pub quiet: bool,
    /// Where records go (`DIR/jobs.jsonl` or a shard file).
    pub records: PathBuf,
    /// Where the wall times of the jobs go (`DIR/timings.jsonl` or a shard's).
    pub timings: PathBuf,
    /// Indices ([`Study::job`]) of the jobs this run owns; None = all.
    pub subset: Option<Vec<usize>>,
    /// Most jobs integrated together as one batch (1: every job alone in the batched engine,
    /// the same bits; 0: every job alone through the unbatched solver, the same numbers within
    /// rounding).
    pub batch: usize,
}

pub use crate::study::DEFAULT_BATCH;

/// What a run did.
#[derive(Debug, Clone, Default)]
pub struct RunReport {
    pub owned: usize,
    pub already_done: usize,
    pub ran: usize,
    pub failed: usize,
    pub failed_total: usize,
    pub interrupted: bool,
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// Set when the host handles Ctrl-C itself (the Python package): no handler of ours.
static EXTERNAL_INTERRUPT: AtomicBool = AtomicBool::new(false);

/// The host process handles Ctrl-C and calls [`request_interrupt`]; tbi installs no handler.
pub fn use_external_interrupt() {
    EXTERNAL_INTERRUPT.store(true, Ordering::SeqCst);
}

/// Stop starting new jobs (what Ctrl-C does); the jobs in flight finish and are recorded.
pub fn request_interrupt() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Forget an earlier interrupt, before a new run in the same process.
pub fn clear_interrupt() {
    INTERRUPTED.store(false, Ordering::SeqCst);
}

/// Install the Ctrl-C handler once (no new jobs start after it fires).
pub fn install_interrupt_handler() {
    if EXTERNAL_INTERRUPT.load(Ordering::SeqCst) {
        return;
    }
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if INTERRUPTED.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\ninterrupt: finishing the jobs in flight (Ctrl-C again to abort)");
        });
    });
}

/// The worker threads of a run: `None` or `Some(0)` → [`default_threads`]; a request above the
/// machine's logical CPUs is capped to them (more workers than CPUs only add contention: the
/// jobs are CPU-bound), with a one-line note on stderr unless `quiet`.
pub fn worker_threads(requested: Option<usize>, quiet: bool) -> usize {
    let cpus = logical_cpus();
    match requested {
        None | Some(0) => default_threads(),
        Some(n) if n > cpus => {
            if !quiet {
                eprintln!(
                    "note: --threads {n} is more than the {cpus} logical CPUs of this machine; running {cpus} threads"
                );
            }
            cpus
        }
        Some(n) => n,
    }
}

/// The logical CPUs this process may run on (1 when unknown).
pub fn logical_cpus() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Default thread count: `SLURM_CPUS_PER_TASK` when set, else all cores.
pub fn default_threads() -> usize {
    std::env::var("SLURM_CPUS_PER_TASK")
        .ok()
        .and_then(|s| s.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// The load tables of the moving-force passages on decks whose modes are not sines, shared
/// by the jobs of this process (the same train on the same deck at every speed reads one;
/// a table is a function of what it is keyed by, so no job's numbers depend on another's).
static LOADS: std::sync::LazyLock<tbi_solver::LoadCache> =
    std::sync::LazyLock::new(tbi_solver::LoadCache::default);

/// Run one job, catching panics: its record, its history when kept, and its wall time in s.
pub fn execute(study: &Study, job: &Job) -> (JobRecord, Option<tbi_solver::History>, f64) {
    execute_with(study, job, false)
}

/// [`execute`] through the unbatched solver (`tbi_solver::simulate_with`, `--batch 0`): a
/// rough job's numbers then equal the batched engine's within rounding, not bit for bit.
pub fn execute_unbatched(
    study: &Study,
    job: &Job,
) -> (JobRecord, Option<tbi_solver::History>, f64) {
    execute_with(study, job, true)
}

fn execute_with(
    study: &Study,
    job: &Job,
    unbatched: bool,
) -> (JobRecord, Option<tbi_solver::History>, f64) {
    let t0 = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(
        || -> Result<tbi_solver::Outcome, Failure> {
            let params = study.job_params(job).map_err(Failure::param)?;
            // a job without random roughness is the batched engine's base passage: the
            // unbatched solver's bits, at the unbatched cost
            if unbatched || params.track.roughness.random().is_none() {
                let opts = tbi_solver::Options {
                    history: job.keep_history,
                    ..Default::default()
                };
                return tbi_solver::simulate_with_loads(&params, &opts, &LOADS)
                    .map_err(Failure::solve);
            }
            // the batched engine on a batch of one: the bits the job has in any batch
            let out =
                tbi_solver::simulate_batch(std::slice::from_ref(&params), &[job.keep_history])
                    .map_err(|e| Failure {
                        kind: ErrorKind::Param,
                        message: e.to_string(),
                    })?;
            out.into_iter()
                .next()
                .expect("one outcome")
                .map_err(Failure::solve)
        },
    ));
    let outcome = result.unwrap_or_else(|p| Err(Failure::panic(p)));
    let (rec, history) = record(study, job, outcome);
    (rec, history, t0.elapsed().as_secs_f64())
}

/// Why a job failed: its kind and the message recorded for it.
#[derive(Debug, Clone)]
struct Failure {
    kind: ErrorKind,
    message: String,
}

impl Failure {
    fn param(e: crate::io::input::InputError) -> Failure {
        Failure {
            kind: ErrorKind::Param,
            message: e.0,
        }
    }
    fn solve(e: tbi_solver::SolveError) -> Failure {
        Failure {
            kind: ErrorKind::of_solve(&e),
            message: e.to_string(),
        }
    }
    fn panic(p: Box<dyn std::any::Any + Send>) -> Failure {
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        Failure {
            kind: ErrorKind::Panic,
            message: format!("panic: {msg}"),
        }
    }
}

/// A job's record (and history) from its outcome or the reason it failed.
fn record(
    study: &Study,
    job: &Job,
    outcome: Result<tbi_solver::Outcome, Failure>,
) -> (JobRecord, Option<tbi_solver::History>) {
    let (status, error, error_kind, summary, history) = match outcome {
        Ok(o) => (Status::Ok, None, None, Some(o.summary), o.history),
        Err(e) => (Status::Failed, Some(e.message), Some(e.kind), None, None),
    };
    (
        JobRecord {
            key: job.key.clone(),
            params: study.point_params(job.point),
            sample: job.sample,
            seed: job.seed,
            random: (!job.random.is_empty()).then(|| study.random_map(&job.random)),
            status,
            error,
            error_kind,
            summary,
        },
        history,
    )
}

/// Run a batch of jobs ([`Study::batches`]: one family) together: each job's record, history
/// and a share of the wall time. A single job runs alone; a job whose parameters do not
/// resolve fails on its own; if the batch cannot run as one (a panic), every job is run alone,
/// so that one bad job never takes its companions with it.
pub fn execute_batch(
    study: &Study,
    jobs: &[&Job],
) -> Vec<(JobRecord, Option<tbi_solver::History>, f64)> {
    if jobs.len() <= 1 {
        return jobs.iter().map(|j| execute(study, j)).collect();
    }
    let t0 = Instant::now();
    // everything that could panic inside the guard: resolving and integrating
    let result = catch_unwind(AssertUnwindSafe(|| {
        let params: Vec<Result<tbi_solver::Params, Failure>> = jobs
            .iter()
            .map(|j| study.job_params(j).map_err(Failure::param))
            .collect();
        let ok: Vec<usize> = (0..jobs.len()).filter(|&i| params[i].is_ok()).collect();
        if ok.len() <= 1 {
            return None; // nothing to share: each job alone (a batch of one, the same bits)
        }
        let batch: Vec<tbi_solver::Params> = ok
            .iter()
            .map(|&i| params[i].clone().expect("resolved"))
            .collect();
        let history: Vec<bool> = ok.iter().map(|&i| jobs[i].keep_history).collect();
        let outcomes = tbi_solver::simulate_batch(&batch, &history).ok()?;
        Some((params, ok.len(), outcomes))
    }));
    let Ok(Some((params, ran, outcomes))) = result else {
        return jobs.iter().map(|j| execute(study, j)).collect();
    };
    // the batch's wall time shared by the jobs it integrated
    let share = t0.elapsed().as_secs_f64() / ran as f64;
    let mut outcomes = outcomes.into_iter();
    jobs.iter()
        .zip(&params)
        .map(|(job, p)| {
            let outcome = match p {
                Err(e) => Err(e.clone()),
                Ok(_) => outcomes
                    .next()
                    .expect("one outcome per resolved job")
                    .map_err(Failure::solve),
            };
            let elapsed_s = if p.is_ok() { share } else { 0.0 };
            let (rec, history) = record(study, job, outcome);
            (rec, history, elapsed_s)
        })
        .collect()
}

/// Run the jobs of `study` that are not yet in `opts.records`.
pub fn run(study: &Study, dir: &ResultsDir, opts: &RunOptions) -> anyhow::Result<RunReport> {
    install_interrupt_handler();
    // One writer per records file: an advisory lock, held for the whole run.
    let appender = Appender::open(&opts.records)?;
    let timings = Mutex::new(Appender::open(&opts.timings)?);
    let dropped = records::repair(&opts.records)?;
    if dropped > 0 && !opts.quiet {
        eprintln!(
            "{}: dropped a truncated last line ({dropped} bytes) from an interrupted run",
            opts.records.display()
        );
    }
    let owned: Vec<usize> = opts
        .subset
        .clone()
        .unwrap_or_else(|| (0..study.job_count()).collect());
    let owned_keys: Vec<String> = owned.iter().map(|&i| study.job(i).key).collect();
    let owned_set: HashSet<&str> = owned_keys.iter().map(String::as_str).collect();
    let mut done: HashSet<String> = HashSet::new();
    let mut failed_before = 0;
    records::for_each(&opts.records, |r| {
        if owned_set.contains(r.key.as_str())
            && done.insert(r.key.clone())
            && r.status == Status::Failed
        {
            failed_before += 1;
        }
    })?;
    let pending: Vec<usize> = owned
        .iter()
        .zip(&owned_keys)
        .filter(|(_, k)| !done.contains(*k))
        .map(|(&i, _)| i)
        .collect();
    drop(owned_set);
    // Batches of one family, longest first, so the slow end of a speed grid does not run
    // alone at the end (the order of the records changes, their content does not).
    let workers = opts.threads.max(1);
    let mut batches = study.batches(&pending, opts.batch, workers);
    batches.sort_by(|a, b| {
        study
            .batch_cost(b)
            .total_cmp(&study.batch_cost(a))
            .then(a[0].cmp(&b[0]))
    });
    let mut report = RunReport {
        owned: owned.len(),
        already_done: owned.len() - pending.len(),
        ..Default::default()
    };
    if pending.is_empty() {
        report.failed_total = failed_before;
        return Ok(report);
    }
    let writer = Mutex::new(appender);
    if !study.spec.keep_history.is_empty() && pending.iter().any(|&i| study.job(i).keep_history) {
        let h = dir.histories();
        std::fs::create_dir_all(&h)
            .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", h.display()))?;
    }
    // The bar advances by each job's estimated cost, so its ETA holds when the longest jobs
    // run first; its message counts jobs.
    let cost = |i: usize| study.point_cost[study.job_point(i)].round().max(1.0) as u64;
    let bar = progress_bar(pending.iter().map(|&i| cost(i)).sum(), opts.quiet);
    let total = pending.len();
    bar.set_message(progress_message(0, total, 0, 0.0, 0.0));
    if report.already_done > 0 && !opts.quiet {
        bar.println(format!(
            "resuming: {} of {} jobs already done",
            report.already_done,
            owned.len()
        ));
    }
    let failed = AtomicUsize::new(0);
    let ran = AtomicUsize::new(0);
    let io_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .build()?;
    // Dynamic scheduling from one queue in longest-first order (greedy LPT): each worker takes
    // the next pending batch when it is free, so the slow batches start first and the tail is
    // short.
    let next = AtomicUsize::new(0);
    let workers = workers.min(batches.len());
    let work = || loop {
        let slot = next.fetch_add(1, Ordering::SeqCst);
        let Some(batch) = batches.get(slot) else {
            return;
        };
        if INTERRUPTED.load(Ordering::SeqCst) || io_error.lock().unwrap().is_some() {
            return;
        }
        let made: Vec<Job> = batch.iter().map(|&i| study.job(i)).collect();
        let jobs: Vec<&Job> = made.iter().collect();
        let results = if opts.batch == 0 {
            jobs.iter().map(|j| execute_unbatched(study, j)).collect()
        } else {
            execute_batch(study, &jobs)
        };
        for ((rec, hist, elapsed_s), (&i, job)) in results.into_iter().zip(batch.iter().zip(&jobs))
        {
            let res = (|| -> anyhow::Result<()> {
                if let Some(h) = hist {
                    let mut buf = Vec::new();
                    write_history_csv(&mut buf, &h)?;
                    write_atomic(&dir.history(&job.key), &buf)?;
                }
                writer.lock().unwrap().append(&rec)?;
                timings.lock().unwrap().append(&Timing {
                    key: rec.key.clone(),
                    elapsed_s,
                })
            })();
            if let Err(e) = res {
                *io_error.lock().unwrap() = Some(e);
                return;
            }
            let done = ran.fetch_add(1, Ordering::SeqCst) + 1;
            if rec.status == Status::Failed {
                failed.fetch_add(1, Ordering::SeqCst);
                if opts.quiet {
                    eprintln!(
                        "job {} failed: {}",
                        rec.key,
                        rec.error.as_deref().unwrap_or("")
                    );
                } else {
                    bar.println(format!(
                        "job {} ({}, sample {}) failed: {}",
                        rec.key,
                        study.point_text(job.point),
                        job.sample,
                        rec.error.as_deref().unwrap_or("")
                    ));
                }
            }
            bar.inc(cost(i));
            bar.set_message(progress_message(
                done,
                total,
                failed.load(Ordering::SeqCst),
                bar.position() as f64 / bar.length().unwrap_or(1).max(1) as f64,
                bar.elapsed().as_secs_f64(),
            ));
        }
    };
    pool.scope(|sc| {
        for _ in 0..workers {
            sc.spawn(|_| work());
        }
    });
    bar.finish_and_clear();
    if let Some(e) = io_error.into_inner().unwrap() {
        return Err(e);
    }
    report.ran = ran.into_inner();
    report.failed = failed.into_inner();
    report.failed_total = failed_before + report.failed;
    report.interrupted = INTERRUPTED.load(Ordering::SeqCst);
    drop(writer);
    if !report.interrupted && report.ran == pending.len() {
        // every owned job is done: the records in job order, whatever the completion order
        let keys: Vec<&str> = owned_keys.iter().map(String::as_str).collect();
        records::rewrite_in_order(&opts.records, &keys)?;
    }
    Ok(report)
}

/// Run `study` round by round: the jobs there are, then the adaptive rounds their records call
/// for ([`crate::run::adaptive::settle`]), until no round is added, a job fails to be written or
/// the run is interrupted. With `shard`, only the jobs of that shard (its grid points' rounds
/// under adaptive samples, [`Study::shards`]). A study with a fixed number of samples runs in
/// one round. `study` ends settled on the records.
pub fn run_rounds(
    study: &mut Study,
    dir: &ResultsDir,
    opts: &RunOptions,
    shard: Option<crate::study::ShardSpec>,
) -> anyhow::Result<RunReport> {
    let mut total = RunReport::default();
    let mut first = true;
    // the rounds the records of an earlier run call for, then one settle after each round
    crate::run::adaptive::settle(study, &[&opts.records])?;
    loop {
        let mut o = opts.clone();
        if let Some(sh) = shard {
            o.subset = Some(study.shards(sh.count).swap_remove(sh.index));
        }
        let rep = run(study, dir, &o)?;
        if first {
            total.already_done = rep.already_done;
            first = false;
        }
        total.owned = rep.owned;
        total.ran += rep.ran;
        total.failed += rep.failed;
        total.failed_total = rep.failed_total;
        total.interrupted = rep.interrupted;
        if rep.interrupted || !crate::run::adaptive::settle(study, &[&opts.records])? {
            return Ok(total);
        }
    }
}

/// The progress bar's message: jobs done (and failed), the rate, and the time left, estimated
/// from the share of the estimated cost done so far. No estimate before 2 % of the cost or 2 s:
/// the first jobs to finish say little (the pool starts, the longest batches run first).
pub fn progress_message(
    done: usize,
    total: usize,
    failed: usize,
    share: f64,
    elapsed_s: f64,
) -> String {
    let mut m = format!("{done}/{total} jobs");
    if failed > 0 {
        m += &format!(", {failed} failed");
    }
    if elapsed_s > 0.0 {
        m += &format!(", {:.1} jobs/s", done as f64 / elapsed_s);
    }
    if share >= 0.02 && elapsed_s >= 2.0 && share < 1.0 {
        let left = elapsed_s * (1.0 - share) / share;
        m += &format!(", ETA {}", short_duration(left));
    } else if share < 1.0 {
        m += ", ETA estimating…";
    }
    m
}

/// A duration as `1h02m`, `3m05s` or `42s`.
fn short_duration(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    match (s / 3600, s / 60 % 60, s % 60) {
        (0, 0, sec) => format!("{sec}s"),
        (0, min, sec) => format!("{min}m{sec:02}s"),
        (h, min, _) => format!("{h}h{min:02}m"),
    }
}

/// A progress bar on stderr over `len` units of estimated cost, hidden when stderr is not a
/// terminal or when quiet.
pub fn progress_bar(len: u64, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(len),
        if quiet || !std::io::stderr().is_terminal() {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        },
    );
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {msg}")
            .expect("template")
            .progress_chars("=> "),
    );
    bar
}

/// Run a loaded study into `out` (summaries and report at the end); the exit code.
pub fn run_loaded(
    study: &Study,
    out: &std::path::Path,
    threads: Option<usize>,
    quiet: bool,
    batch: usize,
) -> anyhow::Result<u8> {
    let dir = ResultsDir::new(out);
    if dir.prepare_or_extend(study)? && !quiet {
        eprintln!(
            "{}: extending the folder's study; its finished jobs are kept",
            out.display()
        );
    }
    let opts = RunOptions {
        threads: worker_threads(threads, quiet),
        quiet,
        records: dir.jobs(),
        timings: dir.timings(),
        subset: None,
        batch,
    };
    let t0 = std::time::Instant::now();
    let mut settled = study.clone();
    let rep = run_rounds(&mut settled, &dir, &opts, None)?;
    let study = &settled;
    let summary = crate::analysis::stats::write_summaries(study, &dir, &[&opts.records])?;
    crate::report::write_report(study, &summary, &dir, &[&opts.records])?;
    if !quiet {
        eprintln!(
            "{}: {} jobs ({} run now, {} already done), {} failed, {:.1} s",
            study.spec.name,
            rep.owned,
            rep.ran,
            rep.already_done,
            rep.failed_total,
            t0.elapsed().as_secs_f64()
        );
        eprintln!(
            "wrote {}/summary.csv, summary.json, report.html and report.md",
            out.display()
        );
    }
    if rep.interrupted {
        eprintln!(
            "interrupted: {} of {} jobs finished; run the same command again to resume",
            summary.jobs_ok + summary.jobs_failed,
            summary.jobs
        );
        return Ok(130);
    }
    Ok(if rep.failed_total > 0 { 1 } else { 0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_progress_message_gives_a_rate_and_an_eta_only_once_it_means_something() {
        assert_eq!(
            progress_message(0, 40, 0, 0.0, 0.0),
            "0/40 jobs, ETA estimating…"
        );
        // 1 % of the cost after 1 s: no estimate yet
        assert_eq!(
            progress_message(1, 40, 0, 0.01, 1.0),
            "1/40 jobs, 1.0 jobs/s, ETA estimating…"
        );
        // a quarter of the cost in 30 s: 90 s left
        assert_eq!(
            progress_message(10, 40, 1, 0.25, 30.0),
            "10/40 jobs, 1 failed, 0.3 jobs/s, ETA 1m30s"
        );
        assert_eq!(short_duration(3725.0), "1h02m");
        assert_eq!(short_duration(42.4), "42s");
    }
}
