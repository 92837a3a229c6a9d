//! Running a study's jobs: in parallel over jobs (rayon; the solver stays single-threaded),
//! each result appended to a JSON-lines file and flushed as the job ends, so a crash loses
//! only the jobs in flight and a re-run resumes.
//!
//! * `DIR/study.json`: the study as written, its hash and the tbi version; a different study
//!   into the same folder is refused.
//! * `DIR/jobs.jsonl` (or a shard file): one [`JobRecord`] per finished job. On resume, a
//!   truncated last line (a kill mid-write) is dropped, finished keys are skipped.
//! * `DIR/histories/KEY.csv`: time histories of the jobs the study asks to keep, written
//!   before their record.
//! * Ctrl-C: no new job starts; the ones running finish and are kept.

use std::collections::HashSet;
use std::fs::OpenOptions;
use std::io::{BufRead, BufReader, IsTerminal, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::input::InputError;
use crate::output::{write_atomic, write_history_csv, write_json_atomic};
use crate::study::{Job, Study, StudySpec};

/// Status of a finished job.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Ok,
    Failed,
}

/// One line of `jobs.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobRecord {
    pub key: String,
    pub params: Map<String, Value>,
    pub sample: u64,
    pub seed: Option<u64>,
    pub status: Status,
    pub error: Option<String>,
    pub summary: Option<tbi_solver::Summary>,
    pub elapsed_s: f64,
}

/// The header of a results folder (`study.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyHeader {
    pub tbi_version: String,
    pub study_hash: String,
    pub jobs: usize,
    pub grid_points: usize,
    pub study: StudySpec,
}

/// Options of a run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub threads: usize,
    pub quiet: bool,
    /// Where records go (`DIR/jobs.jsonl` or a shard file).
    pub records: PathBuf,
    /// Indices (into `study.jobs`) of the jobs this run owns; None = all.
    pub subset: Option<Vec<usize>>,
}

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

/// Install the Ctrl-C handler once (no new jobs start after it fires).
pub fn install_interrupt_handler() {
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

/// Default thread count: `SLURM_CPUS_PER_TASK` when set, else all cores.
pub fn default_threads() -> usize {
    std::env::var("SLURM_CPUS_PER_TASK")
        .ok()
        .and_then(|s| s.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Create the folder and write `study.json`, or check that the folder holds the same study.
pub fn prepare_dir(study: &Study, dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let head_path = dir.join("study.json");
    if head_path.exists() {
        let text = std::fs::read_to_string(&head_path)?;
        let head: StudyHeader = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a tbi study header", head_path.display()))?;
        if head.study_hash != study.hash {
            return Err(InputError(format!(
                "{} holds the results of a different study (`{}`, hash {}…), not of {} (hash {}…); use another --out folder or remove it",
                dir.display(),
                head.study.name,
                &head.study_hash[..12],
                study.file.display(),
                &study.hash[..12]
            ))
            .into());
        }
        return Ok(());
    }
    let head = StudyHeader {
        tbi_version: env!("CARGO_PKG_VERSION").to_string(),
        study_hash: study.hash.clone(),
        jobs: study.jobs.len(),
        grid_points: study.points.len(),
        study: study.spec.clone(),
    };
    write_json_atomic(&head_path, &head)
}

/// Read the header of a results folder.
pub fn read_header(dir: &Path) -> anyhow::Result<StudyHeader> {
    let p = dir.join("study.json");
    let text = std::fs::read_to_string(&p).map_err(|e| {
        InputError(format!(
            "{}: cannot read ({e}); is this a tbi results folder?",
            p.display()
        ))
    })?;
    serde_json::from_str(&text)
        .with_context(|| format!("{} is not a tbi study header", p.display()))
}

/// Drop a truncated last line (no newline) from a records file; returns bytes dropped.
pub fn repair_records(path: &Path) -> anyhow::Result<usize> {
    if !path.exists() {
        return Ok(0);
    }
    let bytes = std::fs::read(path)?;
    let keep = match bytes.iter().rposition(|&b| b == b'\n') {
        Some(i) => i + 1,
        None => 0,
    };
    let dropped = bytes.len() - keep;
    if dropped > 0 {
        let f = OpenOptions::new().write(true).open(path)?;
        f.set_len(keep as u64)?;
    }
    Ok(dropped)
}

/// Stream the records of a file to `f`, skipping unparsable lines (counted in the return).
pub fn for_each_record(path: &Path, mut f: impl FnMut(JobRecord)) -> anyhow::Result<usize> {
    if !path.exists() {
        return Ok(0);
    }
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let mut bad = 0;
    for line in BufReader::new(file).lines() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<JobRecord>(&line) {
            Ok(r) => f(r),
            Err(_) => bad += 1,
        }
    }
    Ok(bad)
}

/// Run one job, catching panics.
pub fn execute(study: &Study, job: &Job) -> (JobRecord, Option<tbi_solver::History>) {
    let t0 = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(
        || -> Result<tbi_solver::Outcome, String> {
            let case = study.job_case(job).map_err(|e| e.0)?;
            tbi_solver::simulate(&case, job.keep_history).map_err(|e| e.to_string())
        },
    ));
    let (status, error, summary, history) = match result {
        Ok(Ok(o)) => (Status::Ok, None, Some(o.summary), o.history),
        Ok(Err(e)) => (Status::Failed, Some(e), None, None),
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            (Status::Failed, Some(format!("panic: {msg}")), None, None)
        }
    };
    (
        JobRecord {
            key: job.key.clone(),
            params: study.point_params(job.point),
            sample: job.sample,
            seed: job.seed,
            status,
            error,
            summary,
            elapsed_s: t0.elapsed().as_secs_f64(),
        },
        history,
    )
}

/// Run the jobs of `study` that are not yet in `opts.records`.
pub fn run(study: &Study, dir: &Path, opts: &RunOptions) -> anyhow::Result<RunReport> {
    install_interrupt_handler();
    if let Some(parent) = opts.records.parent() {
        std::fs::create_dir_all(parent)?;
    }
    // One writer per records file: an advisory lock, held for the whole run.
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&opts.records)
        .with_context(|| format!("cannot open {}", opts.records.display()))?;
    if let Err(e) = file.try_lock() {
        return Err(InputError(format!(
            "{} is being written by another tbi process ({e}); wait for it or stop it",
            opts.records.display()
        ))
        .into());
    }
    let dropped = repair_records(&opts.records)?;
    if dropped > 0 && !opts.quiet {
        eprintln!(
            "{}: dropped a truncated last line ({dropped} bytes) from an interrupted run",
            opts.records.display()
        );
    }
    let owned: Vec<usize> = opts
        .subset
        .clone()
        .unwrap_or_else(|| (0..study.jobs.len()).collect());
    let owned_keys: HashSet<&str> = owned.iter().map(|&i| study.jobs[i].key.as_str()).collect();
    let mut done: HashSet<String> = HashSet::new();
    let mut failed_before = 0;
    for_each_record(&opts.records, |r| {
        if owned_keys.contains(r.key.as_str())
            && done.insert(r.key.clone())
            && r.status == Status::Failed
        {
            failed_before += 1;
        }
    })?;
    let mut pending: Vec<usize> = owned
        .iter()
        .copied()
        .filter(|&i| !done.contains(&study.jobs[i].key))
        .collect();
    // Longest jobs first, so the slow end of a speed grid does not run alone at the end
    // (the order of the records changes, their content does not).
    pending.sort_by(|&a, &b| {
        let (ca, cb) = (
            study.point_cost[study.jobs[a].point],
            study.point_cost[study.jobs[b].point],
        );
        cb.total_cmp(&ca).then(a.cmp(&b))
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
    let writer = Mutex::new(file);
    let hist_dir = dir.join("histories");
    if pending.iter().any(|&i| study.jobs[i].keep_history) {
        std::fs::create_dir_all(&hist_dir)?;
    }
    let bar = progress_bar(pending.len() as u64, opts.quiet);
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
    // the next pending job when it is free, so the slow jobs start first and the tail is short.
    let next = AtomicUsize::new(0);
    let workers = opts.threads.max(1).min(pending.len());
    let work = || loop {
        let slot = next.fetch_add(1, Ordering::SeqCst);
        let Some(&i) = pending.get(slot) else {
            return;
        };
        {
            if INTERRUPTED.load(Ordering::SeqCst) || io_error.lock().unwrap().is_some() {
                return;
            }
            let job = &study.jobs[i];
            let (rec, hist) = execute(study, job);
            let res = (|| -> anyhow::Result<()> {
                if let Some(h) = hist {
                    let mut buf = Vec::new();
                    write_history_csv(&mut buf, &h)?;
                    write_atomic(&hist_dir.join(format!("{}.csv", job.key)), &buf)?;
                }
                let line = serde_json::to_string(&rec)? + "\n";
                let mut f = writer.lock().unwrap();
                f.write_all(line.as_bytes())?;
                f.flush()?;
                Ok(())
            })();
            if let Err(e) = res {
                *io_error.lock().unwrap() = Some(e);
                return;
            }
            ran.fetch_add(1, Ordering::SeqCst);
            if rec.status == Status::Failed {
                let nf = failed.fetch_add(1, Ordering::SeqCst) + 1;
                bar.set_message(format!("failed: {nf}"));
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
            bar.inc(1);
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
    Ok(report)
}

/// A progress bar on stderr, hidden when stderr is not a terminal or when quiet.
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
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} jobs  {per_sec}  ETA {eta}  {msg}",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    bar.set_message("failed: 0");
    bar
}
