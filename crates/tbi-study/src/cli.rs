//! The `tbi` command line (clap derive). Results go to files, progress and diagnostics to
//! stderr. Exit codes: 0 ok, 1 some jobs or checks failed, 2 bad input or I/O.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};

use crate::input::{load_case, InputError};
use crate::output::{print_summary, write_atomic, write_history_csv, write_json_atomic};
use crate::runner::{default_threads, prepare_dir, read_header, RunOptions};
use crate::study::Study;

/// tbi — train–bridge dynamic interaction studies.
#[derive(Debug, Parser)]
#[command(name = "tbi", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one case (one train, one speed, one bridge, one track).
    Simulate {
        /// Case file (JSON; every field optional, defaults = the paper's case). `-` reads stdin.
        case: Option<PathBuf>,
        /// Output folder for summary.json and history.csv; `-` prints summary.json to stdout.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override the case's speed [m/s].
        #[arg(long, value_name = "M_PER_S")]
        speed: Option<f64>,
    },
    /// Print a study's axes, grid points, jobs, time steps and an estimate of the wall time.
    Plan {
        /// Study file (JSON).
        study: PathBuf,
        /// Threads the estimate assumes (default: as `tbi run` would use).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Skip the short calibration run (no wall-time estimate).
        #[arg(long)]
        no_calibrate: bool,
    },
    /// Run a study's jobs in parallel into DIR (resumes if DIR holds a partial run).
    Run {
        /// Study file (JSON).
        study: PathBuf,
        /// Results folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Worker threads (default: SLURM_CPUS_PER_TASK, else all cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Run only shard I of N (0-based, e.g. "$SLURM_ARRAY_TASK_ID/8") into DIR/shards/I.jsonl.
        #[arg(long, value_name = "I/N")]
        shard: Option<crate::study::ShardSpec>,
    },
    /// Check that every shard of DIR is complete, then write jobs.jsonl, summaries and report.
    Merge {
        /// Results folder with shards/.
        dir: PathBuf,
    },
    /// Write (and with --submit, submit) a Slurm array script of N shards and a merge job.
    Slurm {
        /// Study file (JSON).
        study: PathBuf,
        /// Results folder (on a file system the compute nodes share).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Number of array tasks (shards).
        #[arg(long, value_name = "N")]
        shards: usize,
        /// Run at most K tasks at once (`--array=0-(N-1)%K`).
        #[arg(long, value_name = "K")]
        throttle: Option<usize>,
        /// CPUs per task (tbi sizes its thread pool from SLURM_CPUS_PER_TASK).
        #[arg(long, value_name = "C", default_value_t = 1)]
        cpus_per_task: usize,
        /// An extra #SBATCH line for both scripts, e.g. --sbatch "--account=abc" --sbatch "--time=02:00:00".
        #[arg(long = "sbatch", value_name = "LINE", allow_hyphen_values = true)]
        sbatch_lines: Vec<String>,
        /// How the merge job depends on the array.
        #[arg(long, value_enum, default_value = "afterok")]
        merge_after: crate::cluster::MergeDependency,
        /// Submit both scripts with sbatch --parsable and print the job ids.
        #[arg(long)]
        submit: bool,
    },
    /// Rebuild summary.csv and summary.json of DIR from its job records (also of a partial run).
    Summarize {
        /// Results folder.
        dir: PathBuf,
    },
    /// Run the paper's reference studies (embedded in the binary) into OUT/<study>/ with reports.
    Paper {
        /// Results folder.
        #[arg(long, value_name = "DIR", default_value = "results/paper")]
        out: PathBuf,
        /// Run every paper study (Figs. 4, 6-16 and the mass calibration), not only Figs. 6, 9, 10, 12.
        #[arg(long)]
        all: bool,
        /// Discard earlier results in the study folders first (recompute everything).
        #[arg(long)]
        fresh: bool,
        /// Worker threads (default: SLURM_CPUS_PER_TASK, else all cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Write DIR/report.html (self-contained) and DIR/report.md from DIR's results.
    Report {
        /// Results folder.
        dir: PathBuf,
    },
    /// Run the built-in reference problems and print tbi against the references.
    Validate {
        /// Print the table as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Run the CLI; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            if let Some(input) = e.downcast_ref::<InputError>() {
                eprintln!("error: {input}");
            } else {
                eprintln!("error: {e:#}");
            }
            2
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<i32> {
    match cli.command {
        Command::Simulate { case, out, speed } => simulate(case, out, speed),
        Command::Validate { json } => validate(json),
        Command::Plan {
            study,
            threads,
            no_calibrate,
        } => plan(&study, threads, !no_calibrate),
        Command::Run {
            study,
            out,
            threads,
            quiet,
            shard: None,
        } => run_study(&study, &out, threads, quiet),
        Command::Run {
            study,
            out,
            threads,
            quiet,
            shard: Some(shard),
        } => run_shard(&study, &out, threads, quiet, shard),
        Command::Merge { dir } => merge(&dir),
        Command::Slurm {
            study,
            out,
            shards,
            throttle,
            cpus_per_task,
            sbatch_lines,
            merge_after,
            submit,
        } => slurm(
            &study,
            &out,
            crate::cluster::SlurmOptions {
                shards,
                throttle,
                cpus_per_task,
                sbatch_lines,
                merge_dependency: merge_after,
                submit,
            },
        ),
        Command::Summarize { dir } => summarize(&dir).map(|_| 0),
        Command::Report { dir } => report(&dir).map(|_| 0),
        Command::Paper {
            out,
            all,
            fresh,
            threads,
            quiet,
        } => paper(&out, all, fresh, threads, quiet),
    }
}

fn simulate(
    case: Option<PathBuf>,
    out: Option<PathBuf>,
    speed: Option<f64>,
) -> anyhow::Result<i32> {
    let mut c = load_case(case.as_ref())?;
    if let Some(v) = speed {
        c.speed_m_s = v;
        let file = case.clone().unwrap_or_else(|| PathBuf::from("--speed"));
        c.validate().map_err(|e| InputError::at(&file, e))?;
    }
    let want_history = matches!(&out, Some(d) if d.as_os_str() != "-");
    let outcome = match tbi_solver::simulate(&c, want_history) {
        Ok(o) => o,
        Err(tbi_solver::SolveError::Param(e)) => {
            return Err(InputError(format!(
                "{}: {e}",
                case.map(|p| p.display().to_string()).unwrap_or_default()
            ))
            .into())
        }
        Err(e) => {
            eprintln!("error: solve failed: {e}");
            return Ok(1);
        }
    };
    match out {
        Some(dir) if dir.as_os_str() == "-" => {
            let text = serde_json::to_string_pretty(&outcome.summary)?;
            println!("{text}");
        }
        Some(dir) => {
            std::fs::create_dir_all(&dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            write_json_atomic(&dir.join("summary.json"), &outcome.summary)?;
            if let Some(h) = &outcome.history {
                let mut buf = Vec::new();
                write_history_csv(&mut buf, h)?;
                write_atomic(&dir.join("history.csv"), &buf)?;
            }
            let mut so = std::io::stdout().lock();
            print_summary(&outcome.summary, &mut so)?;
            writeln!(so, "wrote {}/summary.json and history.csv", dir.display())?;
        }
        None => print_summary(&outcome.summary, &mut std::io::stdout().lock())?,
    }
    Ok(0)
}

fn validate(json: bool) -> anyhow::Result<i32> {
    let checks = tbi_solver::validation::run_all();
    let failed = checks.iter().filter(|c| !c.pass).count();
    if json {
        println!("{}", serde_json::to_string_pretty(&checks)?);
    } else {
        let mut o = std::io::stdout().lock();
        writeln!(
            o,
            "{:<72} {:>14} {:>14} {:>10} {:>9}  result",
            "check", "tbi", "reference", "error", "tol"
        )?;
        for c in &checks {
            writeln!(
                o,
                "{:<72} {:>14.6e} {:>14.6e} {:>10.2e} {:>9.1e}  {}",
                c.name,
                c.value,
                c.reference,
                c.error,
                c.tolerance,
                if c.pass { "ok" } else { "FAIL" }
            )?;
        }
        writeln!(
            o,
            "validate: {} passed, {} failed",
            checks.len() - failed,
            failed
        )?;
    }
    Ok(if failed == 0 { 0 } else { 1 })
}

fn plan(file: &std::path::Path, threads: Option<usize>, calibrate: bool) -> anyhow::Result<i32> {
    let study = Study::load(file)?;
    let threads = threads.unwrap_or_else(default_threads).max(1);
    let mut o = std::io::stdout().lock();
    writeln!(o, "study        {}", study.spec.name)?;
    writeln!(o, "seed         {}", study.spec.seed)?;
    writeln!(
        o,
        "samples      {} per grid point with random roughness",
        study.spec.samples
    )?;
    for a in &study.axes {
        let shown: Vec<&str> = a.labels.iter().map(|s| s.as_str()).collect();
        let text = if shown.len() > 12 {
            format!(
                "{} … {} ({} values)",
                shown[..6].join(", "),
                shown[shown.len() - 3..].join(", "),
                shown.len()
            )
        } else {
            format!("{} ({} values)", shown.join(", "), shown.len())
        };
        writeln!(
            o,
            "axis         {} [{}]: {}",
            a.name,
            a.paths.join(" + "),
            text
        )?;
    }
    let random = study.point_random.iter().filter(|r| **r).count();
    writeln!(
        o,
        "grid points  {} ({} with random roughness)",
        study.points.len(),
        random
    )?;
    writeln!(o, "jobs         {}", study.jobs.len())?;
    let steps = study.total_steps();
    writeln!(o, "time steps   {steps}")?;
    if calibrate {
        // Calibrate on the study's cheapest job that integrates anything.
        if let Some(job) = study
            .jobs
            .iter()
            .filter(|j| study.point_steps[j.point] > 0)
            .min_by_key(|j| study.point_steps[j.point])
        {
            let t0 = std::time::Instant::now();
            let (rec, _) = crate::runner::execute(&study, job);
            let el = t0.elapsed().as_secs_f64();
            let ns = rec
                .summary
                .map_or(study.point_steps[job.point], |s| s.steps)
                .max(1);
            let per_step = el / ns as f64;
            let wall = steps as f64 * per_step / threads as f64;
            writeln!(
                o,
                "calibration  {:.2} µs per step (one job of {} steps, {:.3} s)",
                per_step * 1e6,
                ns,
                el
            )?;
            writeln!(
                o,
                "estimate     {} on {} thread(s)",
                human_time(wall),
                threads
            )?;
        }
    }
    Ok(0)
}

fn human_time(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

fn run_study(
    file: &std::path::Path,
    out: &std::path::Path,
    threads: Option<usize>,
    quiet: bool,
) -> anyhow::Result<i32> {
    let study = Study::load(file)?;
    run_loaded(&study, out, threads, quiet)
}

fn run_loaded(
    study: &Study,
    out: &std::path::Path,
    threads: Option<usize>,
    quiet: bool,
) -> anyhow::Result<i32> {
    let study = study.clone();
    prepare_dir(&study, out)?;
    let opts = RunOptions {
        threads: threads.unwrap_or_else(default_threads),
        quiet,
        records: out.join("jobs.jsonl"),
        subset: None,
    };
    let t0 = std::time::Instant::now();
    let rep = crate::runner::run(&study, out, &opts)?;
    let summary = write_summaries(&study, out, &[&opts.records])?;
    crate::report::write_report(&study, &summary, out, &[&opts.records])?;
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

/// Aggregate `files` and write DIR/summary.csv and DIR/summary.json.
pub fn write_summaries(
    study: &Study,
    dir: &std::path::Path,
    files: &[&std::path::Path],
) -> anyhow::Result<crate::stats::StudySummary> {
    let s = crate::stats::aggregate(study, files)?;
    write_atomic(&dir.join("summary.csv"), &crate::stats::write_csv(&s)?)?;
    write_json_atomic(&dir.join("summary.json"), &s)?;
    Ok(s)
}

/// Rebuild the study of a results folder from its header.
pub fn study_of_dir(dir: &std::path::Path) -> anyhow::Result<Study> {
    let head = read_header(dir)?;
    Ok(Study::from_spec(&dir.join("study.json"), head.study)?)
}

fn summarize(dir: &std::path::Path) -> anyhow::Result<crate::stats::StudySummary> {
    let study = study_of_dir(dir)?;
    let records = dir.join("jobs.jsonl");
    let s = write_summaries(&study, dir, &[&records])?;
    eprintln!(
        "{}: {} of {} jobs recorded ({} ok, {} failed); wrote {}/summary.csv and summary.json",
        study.spec.name,
        s.jobs_ok + s.jobs_failed,
        s.jobs,
        s.jobs_ok,
        s.jobs_failed,
        dir.display()
    );
    Ok(s)
}

fn report(dir: &std::path::Path) -> anyhow::Result<()> {
    let study = study_of_dir(dir)?;
    let records = dir.join("jobs.jsonl");
    let s = write_summaries(&study, dir, &[&records])?;
    crate::report::write_report(&study, &s, dir, &[&records])?;
    eprintln!("wrote {}/report.html and report.md", dir.display());
    Ok(())
}

/// The paper's studies, embedded: (file stem, JSON, part of the reference set).
pub const PAPER_STUDIES: &[(&str, &str, bool)] = &[
    (
        "fig06_09_10",
        include_str!("../../../studies/paper/fig06_09_10.json"),
        true,
    ),
    (
        "fig12",
        include_str!("../../../studies/paper/fig12.json"),
        true,
    ),
    (
        "fig04",
        include_str!("../../../studies/paper/fig04.json"),
        false,
    ),
    (
        "fig07_08",
        include_str!("../../../studies/paper/fig07_08.json"),
        false,
    ),
    (
        "fig13_14",
        include_str!("../../../studies/paper/fig13_14.json"),
        false,
    ),
    (
        "fig15",
        include_str!("../../../studies/paper/fig15.json"),
        false,
    ),
    (
        "fig16",
        include_str!("../../../studies/paper/fig16.json"),
        false,
    ),
    (
        "calibration_mass",
        include_str!("../../../studies/paper/calibration_mass.json"),
        false,
    ),
];

fn paper(
    out: &std::path::Path,
    all: bool,
    fresh: bool,
    threads: Option<usize>,
    quiet: bool,
) -> anyhow::Result<i32> {
    let mut worst = 0;
    for (stem, text, reference) in PAPER_STUDIES {
        if !all && !reference {
            continue;
        }
        let file = PathBuf::from(format!("studies/paper/{stem}.json (embedded)"));
        let spec = crate::input::parse_json(&file, text)?;
        let study = Study::from_spec(&file, spec)?;
        let dir = out.join(stem);
        if fresh {
            for f in [
                "jobs.jsonl",
                "study.json",
                "summary.csv",
                "summary.json",
                "report.html",
                "report.md",
            ] {
                let p = dir.join(f);
                if p.exists() {
                    std::fs::remove_file(&p)
                        .with_context(|| format!("cannot remove {}", p.display()))?;
                }
            }
            for d in ["histories", "plots", "shards"] {
                let p = dir.join(d);
                if p.exists() {
                    std::fs::remove_dir_all(&p)
                        .with_context(|| format!("cannot remove {}", p.display()))?;
                }
            }
        }
        if !quiet {
            eprintln!("== {} -> {}", study.spec.name, dir.display());
        }
        let code = run_loaded(&study, &dir, threads, quiet)?;
        worst = worst.max(code);
    }
    Ok(worst)
}

fn run_shard(
    file: &std::path::Path,
    out: &std::path::Path,
    threads: Option<usize>,
    quiet: bool,
    shard: crate::study::ShardSpec,
) -> anyhow::Result<i32> {
    let study = Study::load(file)?;
    let t0 = std::time::Instant::now();
    let rep = crate::cluster::run_shard(
        &study,
        out,
        shard,
        threads.unwrap_or_else(default_threads),
        quiet,
    )?;
    eprintln!(
        "{} shard {}/{}: {} jobs ({} run now, {} already done), {} failed, {:.1} s -> {}",
        study.spec.name,
        shard.index,
        shard.count,
        rep.owned,
        rep.ran,
        rep.already_done,
        rep.failed_total,
        t0.elapsed().as_secs_f64(),
        crate::cluster::shard_file(out, shard.index).display()
    );
    if rep.interrupted {
        return Ok(130);
    }
    Ok(if rep.failed_total > 0 { 1 } else { 0 })
}

fn merge(dir: &std::path::Path) -> anyhow::Result<i32> {
    let study = study_of_dir(dir)?;
    let c = crate::cluster::merge(&study, dir)?;
    if !c.missing.is_empty() {
        let ids: Vec<usize> = c.missing.iter().map(|m| m.0).collect();
        eprintln!(
            "{}: {} of {} jobs present; {} shard(s) incomplete:",
            dir.display(),
            c.present,
            c.jobs,
            c.missing.len()
        );
        for (s, n) in &c.missing {
            eprintln!(
                "  shard {s}: {n} job(s) missing ({})",
                crate::cluster::shard_file(dir, *s).display()
            );
        }
        eprintln!(
            "re-run them with:\n  sbatch --array={} {}/slurm/array.sbatch\nor locally: tbi run STUDY --out {} --shard I/{}",
            crate::cluster::array_line(&ids),
            dir.display(),
            dir.display(),
            c.shards
        );
        return Ok(1);
    }
    if c.duplicates > 0 {
        eprintln!(
            "note: {} job(s) were recorded twice (a re-run task); each is kept once",
            c.duplicates
        );
    }
    eprintln!(
        "{}: merged {} shards, {} jobs ({} failed); wrote jobs.jsonl, summary.csv, summary.json, report.html, report.md",
        dir.display(),
        c.shards,
        c.jobs,
        c.failed
    );
    Ok(if c.failed > 0 { 1 } else { 0 })
}

fn slurm(
    file: &std::path::Path,
    out: &std::path::Path,
    o: crate::cluster::SlurmOptions,
) -> anyhow::Result<i32> {
    if o.shards == 0 || o.shards > 100_000 {
        return Err(InputError(format!("--shards must be in 1..=100000, got {}", o.shards)).into());
    }
    if o.cpus_per_task == 0 {
        return Err(InputError("--cpus-per-task must be >= 1".into()).into());
    }
    let study = Study::load(file)?;
    let shards = study.shards(o.shards);
    let costs = study.shard_costs(&shards);
    let (lo, hi) = costs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), c| (a.min(*c), b.max(*c)));
    let ids = crate::cluster::slurm(&study, out, &o)?;
    let sdir = out.join("slurm");
    let mut so = std::io::stdout().lock();
    writeln!(
        so,
        "{} jobs in {} shards ({} to {} jobs each; estimated cost spread {:.1} %)",
        study.jobs.len(),
        o.shards,
        shards.iter().map(|s| s.len()).min().unwrap_or(0),
        shards.iter().map(|s| s.len()).max().unwrap_or(0),
        if hi > 0.0 {
            100.0 * (hi - lo) / hi
        } else {
            0.0
        }
    )?;
    for f in ["array.sbatch", "merge.sbatch"] {
        let p = sdir.join(f);
        writeln!(so, "---- {} ----", p.display())?;
        write!(so, "{}", std::fs::read_to_string(&p)?)?;
    }
    match ids {
        Some((a, m)) => {
            writeln!(so, "submitted array job {a} and merge job {m}")?;
            writeln!(so, "follow:   squeue -j {a},{m}")?;
            writeln!(so, "logs:     {}/logs/", sdir.display())?;
            writeln!(
                so,
                "results:  {}/report.html once job {m} has run",
                out.display()
            )?;
        }
        None => {
            writeln!(
                so,
                "submit with:  sbatch {}/array.sbatch, then",
                sdir.display()
            )?;
            writeln!(so, "              sbatch --dependency=afterok:<ARRAY_ID> --kill-on-invalid-dep=yes {}/merge.sbatch", sdir.display())?;
            writeln!(so, "(or run again with --submit)")?;
        }
    }
    Ok(0)
}
