//! The Slurm commands: `tbi run --shard`, `tbi merge` and `tbi slurm`.

use std::io::Write;
use std::path::Path;

use crate::files::results::ResultsDir;
use crate::io::input::InputError;
use crate::run::runner::worker_threads;
use crate::study::Study;

pub fn run_shard(
    file: &Path,
    out: &Path,
    threads: Option<usize>,
    quiet: bool,
    shard: crate::study::ShardSpec,
    batch: usize,
) -> anyhow::Result<u8> {
    let study = Study::load(file)?;
    let t0 = std::time::Instant::now();
    let dir = ResultsDir::new(out);
    let rep = crate::run::cluster::run_shard(
        &study,
        &dir,
        shard,
        worker_threads(threads, quiet),
        quiet,
        batch,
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
        dir.shard(shard.index).display()
    );
    if rep.interrupted {
        return Ok(130);
    }
    Ok(if rep.failed_total > 0 { 1 } else { 0 })
}

pub fn merge(dir: &Path) -> anyhow::Result<u8> {
    let rd = ResultsDir::new(dir);
    let study = rd.study()?;
    let c = crate::run::cluster::merge(&study, &rd)?;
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
                rd.shard(*s).display()
            );
        }
        eprintln!(
            "re-run them with:\n  sbatch --array={} {}\nor locally: tbi run STUDY --out {} --shard I/{}",
            crate::run::cluster::array_line(&ids),
            rd.slurm_array().display(),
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

pub fn slurm(file: &Path, out: &Path, o: crate::run::cluster::SlurmOptions) -> anyhow::Result<u8> {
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
    let rd = ResultsDir::new(out);
    let ids = crate::run::cluster::slurm(&study, &rd, &o)?;
    let mut so = std::io::stdout().lock();
    writeln!(
        so,
        "{} jobs in {} shards ({} to {} jobs each; estimated cost spread {:.1} %)",
        study.job_count(),
        o.shards,
        shards.iter().map(|s| s.len()).min().unwrap_or(0),
        shards.iter().map(|s| s.len()).max().unwrap_or(0),
        if hi > 0.0 {
            100.0 * (hi - lo) / hi
        } else {
            0.0
        }
    )?;
    for p in [rd.slurm_array(), rd.slurm_merge()] {
        writeln!(so, "---- {} ----", p.display())?;
        write!(so, "{}", std::fs::read_to_string(&p)?)?;
    }
    match ids {
        Some((a, m)) => {
            writeln!(so, "submitted array job {a} and merge job {m}")?;
            writeln!(so, "follow:   squeue -j {a},{m}")?;
            writeln!(so, "logs:     {}", rd.slurm_logs().display())?;
            writeln!(
                so,
                "results:  {} once job {m} has run",
                rd.report_html().display()
            )?;
        }
        None => {
            writeln!(
                so,
                "submit with:  sbatch {}, then",
                rd.slurm_array().display()
            )?;
            writeln!(
                so,
                "              sbatch --dependency=afterok:<ARRAY_ID> --kill-on-invalid-dep=yes {}",
                rd.slurm_merge().display()
            )?;
            writeln!(so, "(or run again with --submit)")?;
        }
    }
    Ok(0)
}
