//! Scale-out over a Slurm job array: shard runs, merging, and sbatch scripts.
//!
//! * `tbi run STUDY --out DIR --shard I/N` runs shard I of N (a deterministic split balanced by
//!   estimated cost, [`Study::shards`]) into `DIR/shards/I.jsonl`; `DIR/shards/meta.json` fixes
//!   N for the folder. Records are appended line by line under an advisory lock, a truncated
//!   last line is dropped on re-run, finished jobs are skipped: a killed, requeued or repeated
//!   task never corrupts results.
//! * `tbi merge DIR` checks that every job is present exactly once across the shards; if not it
//!   names the shards with missing jobs and prints the `--array=` line that re-runs them
//!   (exit 1); otherwise it writes `jobs.jsonl` (in job order), the summaries and the report,
//!   as a local run does.
//! * `tbi slurm STUDY --out DIR --shards N` writes `DIR/slurm/array.sbatch` (an array of N
//!   tasks, each with the shard count baked in) and `DIR/slurm/merge.sbatch`; with `--submit`
//!   it submits both (`sbatch --parsable`, the merge with `--dependency=afterok:ID
//!   --kill-on-invalid-dep=yes`).

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::Context;
use serde::{Deserialize, Serialize};

use crate::files::records::{self, Status};
use crate::files::results::ResultsDir;
use crate::io::input::InputError;
use crate::io::output::{write_atomic, write_json_atomic};
use crate::run::runner::RunOptions;
use crate::study::{ShardSpec, Study, SHARD_RULE_VERSION};

/// `DIR/shards/meta.json`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ShardMeta {
    pub shards: usize,
    pub study_hash: String,
    /// The version of the rule that split the jobs into shards ([`SHARD_RULE_VERSION`]); 0 in
    /// folders sharded before it was recorded.
    #[serde(default)]
    pub shard_rule: u32,
}

/// The folder's shards must have been cut by this tbi's rule: a shard run or a merge with
/// another rule would put jobs in other shards and report them missing.
fn check_rule(dir: &ResultsDir, have: &ShardMeta) -> anyhow::Result<()> {
    if have.shard_rule == SHARD_RULE_VERSION {
        return Ok(());
    }
    let theirs = if have.shard_rule == 0 {
        "an unrecorded rule (an older tbi)".to_string()
    } else {
        format!("rule {}", have.shard_rule)
    };
    Err(InputError(format!(
        "{}: its shards were split by {theirs}, this tbi splits by rule {SHARD_RULE_VERSION}; finish the run (every shard and the merge) with the tbi that started it, or run the study again into a new folder",
        dir.root().display()
    ))
    .into())
}

/// Fix the shard count of a folder (or check it).
pub fn prepare_shards(study: &Study, dir: &ResultsDir, count: usize) -> anyhow::Result<()> {
    let sd = dir.shards();
    std::fs::create_dir_all(&sd).with_context(|| format!("cannot create {}", sd.display()))?;
    let meta_path = dir.shard_meta();
    let want = ShardMeta {
        shards: count,
        study_hash: study.hash.clone(),
        shard_rule: SHARD_RULE_VERSION,
    };
    if meta_path.exists() {
        let have: ShardMeta = serde_json::from_str(&std::fs::read_to_string(&meta_path)?)
            .with_context(|| format!("{} is not a shard header", meta_path.display()))?;
        check_rule(dir, &have)?;
        if have.study_hash != study.hash {
            return Err(InputError(format!(
                "{}: its shards were cut for another study (hash {}…; the folder was extended since, or holds another study); run the extended study unsharded, or into another folder",
                dir.root().display(),
                &have.study_hash[..12.min(have.study_hash.len())]
            ))
            .into());
        }
        if have.shards != count {
            return Err(InputError(format!(
                "{} is sharded {} ways, not {count}; use --shard I/{} or another --out folder",
                dir.root().display(),
                have.shards,
                have.shards
            ))
            .into());
        }
        return Ok(());
    }
    write_json_atomic(&meta_path, &want)
}

/// Run one shard; returns the runner's report.
pub fn run_shard(
    study: &Study,
    dir: &ResultsDir,
    shard: ShardSpec,
    threads: usize,
    quiet: bool,
    batch: usize,
) -> anyhow::Result<crate::run::runner::RunReport> {
    dir.prepare(study)?;
    prepare_shards(study, dir, shard.count)?;
    let opts = RunOptions {
        threads,
        quiet,
        records: dir.shard(shard.index),
        timings: dir.shard_timings(shard.index),
        subset: None,
        batch,
    };
    // a shard runs its grid points' adaptive rounds itself (they are all in this shard)
    let mut study = study.clone();
    crate::run::runner::run_rounds(&mut study, dir, &opts, Some(shard))
}

/// What merging found.
#[derive(Debug, Clone, Default)]
pub struct MergeCheck {
    pub shards: usize,
    pub jobs: usize,
    pub present: usize,
    /// Shards with missing jobs, and how many each misses.
    pub missing: Vec<(usize, usize)>,
    /// Jobs recorded more than once (kept once).
    pub duplicates: usize,
    pub failed: usize,
}

/// The `--array=` value that re-runs `shards`.
pub fn array_line(shards: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < shards.len() {
        let mut j = i;
        while j + 1 < shards.len() && shards[j + 1] == shards[j] + 1 {
            j += 1;
        }
        parts.push(if j > i + 1 {
            format!("{}-{}", shards[i], shards[j])
        } else if j == i + 1 {
            format!("{},{}", shards[i], shards[j])
        } else {
            shards[i].to_string()
        });
        i = j + 1;
    }
    parts.join(",")
}

/// Check and merge the shards of `dir`. Writes jobs.jsonl, summaries and report only when every
/// job is present.
pub fn merge(study: &Study, dir: &ResultsDir) -> anyhow::Result<MergeCheck> {
    let meta_path = dir.shard_meta();
    let meta: ShardMeta =
        serde_json::from_str(&std::fs::read_to_string(&meta_path).map_err(|e| {
            InputError(format!(
                "{}: cannot read ({e}); no shards were run into {}",
                meta_path.display(),
                dir.root().display()
            ))
        })?)
        .with_context(|| format!("{} is not a shard header", meta_path.display()))?;
    check_rule(dir, &meta)?;
    if meta.study_hash != study.hash {
        return Err(InputError(format!(
            "{}: the shards belong to another study",
            dir.root().display()
        ))
        .into());
    }
    // the adaptive rounds the shards ran (each shard settled its own points)
    let mut settled = study.clone();
    let files: Vec<std::path::PathBuf> = (0..meta.shards).map(|s| dir.shard(s)).collect();
    let refs: Vec<&Path> = files.iter().map(|f| f.as_path()).collect();
    crate::run::adaptive::settle(&mut settled, &refs)?;
    let study = &settled;
    let shards = study.shards(meta.shards);
    let index: HashMap<String, usize> = study.jobs().enumerate().map(|(i, j)| (j.key, i)).collect();
    // each job's first record: (shard, offset, length, failed), not the record itself (a
    // study of 10⁷ jobs has tens of gigabytes of records)
    let mut found: Vec<Option<(usize, u64, usize, bool)>> = vec![None; study.job_count()];
    let mut check = MergeCheck {
        shards: meta.shards,
        jobs: study.job_count(),
        ..Default::default()
    };
    for s in 0..meta.shards {
        records::for_each_at(&dir.shard(s), |r, at, n| {
            if let Some(&j) = index.get(r.key.as_str()) {
                if found[j].is_some() {
                    check.duplicates += 1;
                } else {
                    found[j] = Some((s, at, n, r.status == Status::Failed));
                }
            }
        })?;
    }
    drop(index);
    for (s, jobs) in shards.iter().enumerate() {
        let miss = jobs.iter().filter(|&&j| found[j].is_none()).count();
        if miss > 0 {
            check.missing.push((s, miss));
        }
    }
    check.present = found.iter().filter(|f| f.is_some()).count();
    check.failed = found.iter().filter(|f| f.is_some_and(|r| r.3)).count();
    if !check.missing.is_empty() {
        return Ok(check);
    }
    let jobs = dir.jobs();
    let lines: Vec<(usize, u64, usize)> = found
        .iter()
        .flatten()
        .map(|&(s, at, n, _)| (s, at, n))
        .collect();
    drop(found);
    let refs: Vec<&Path> = files.iter().map(|f| f.as_path()).collect();
    records::write_lines_from(&jobs, &refs, &lines)?;
    let summary = crate::analysis::stats::write_summaries(study, dir, &[&jobs])?;
    crate::report::write_report(study, &summary, dir, &[&jobs])?;
    Ok(check)
}

/// Options of `tbi slurm`.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    pub shards: usize,
    pub throttle: Option<usize>,
    pub cpus_per_task: usize,
    pub sbatch_lines: Vec<String>,
    pub merge_dependency: MergeDependency,
    pub submit: bool,
}

/// How the merge job waits for the array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MergeDependency {
    /// Run after every task succeeded; cancelled if one fails (`--kill-on-invalid-dep=yes`).
    Afterok,
    /// Run after every task ended, whatever their state; the merge names missing shards.
    Afterany,
}

impl std::str::FromStr for MergeDependency {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "afterok" => Ok(MergeDependency::Afterok),
            "afterany" => Ok(MergeDependency::Afterany),
            _ => Err(format!("`{s}` is not afterok or afterany")),
        }
    }
}

fn shell_quote(s: &str) -> String {
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-:=+,@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// A value of an `#SBATCH` directive: as it is, or in double quotes when it holds white space
/// or quotes (sbatch reads directives word by word and honours double quotes).
fn sbatch_value(s: &str) -> String {
    if s.chars()
        .any(|c| c.is_whitespace() || c == '"' || c == '\'')
    {
        format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
    } else {
        s.to_string()
    }
}

/// The two sbatch scripts (array, merge) for a study.
pub fn slurm_scripts(
    study_file: &Path,
    dir: &ResultsDir,
    tbi: &Path,
    name: &str,
    o: &SlurmOptions,
) -> (String, String) {
    let logs = dir.slurm_logs();
    let dir = dir.root();
    let job = format!(
        "tbi-{}",
        name.chars()
            .map(|c| if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            })
            .collect::<String>()
            .trim_matches('-')
            .chars()
            .take(40)
            .collect::<String>()
    );
    let mut a = String::new();
    let _ = writeln!(a, "#!/bin/bash");
    let _ = writeln!(
        a,
        "# tbi study array: {} shards of {}",
        o.shards,
        study_file.display()
    );
    let _ = writeln!(a, "#SBATCH --job-name={job}");
    let throttle = o.throttle.map(|k| format!("%{k}")).unwrap_or_default();
    let _ = writeln!(a, "#SBATCH --array=0-{}{}", o.shards - 1, throttle);
    let _ = writeln!(a, "#SBATCH --cpus-per-task={}", o.cpus_per_task);
    let _ = writeln!(a, "#SBATCH --ntasks=1");
    let _ = writeln!(
        a,
        "#SBATCH --output={}",
        sbatch_value(&format!("{}/%A_%a.out", logs.display()))
    );
    for l in &o.sbatch_lines {
        let _ = writeln!(a, "#SBATCH {}", l.trim_start_matches("#SBATCH").trim());
    }
    let _ = writeln!(a, "set -euo pipefail");
    let _ = writeln!(
        a,
        "# the shard count is part of the command: re-running a subset (--array=2,5) keeps the split"
    );
    let _ = writeln!(
        a,
        "exec {} run {} --out {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{}\" --quiet",
        shell_quote(&tbi.display().to_string()),
        shell_quote(&study_file.display().to_string()),
        shell_quote(&dir.display().to_string()),
        o.shards
    );
    let mut m = String::new();
    let _ = writeln!(m, "#!/bin/bash");
    let _ = writeln!(
        m,
        "# tbi study merge: checks every shard and writes jobs.jsonl, summaries and report"
    );
    let _ = writeln!(m, "#SBATCH --job-name={job}-merge");
    let _ = writeln!(m, "#SBATCH --cpus-per-task=1");
    let _ = writeln!(m, "#SBATCH --ntasks=1");
    let _ = writeln!(
        m,
        "#SBATCH --output={}",
        sbatch_value(&format!("{}/merge_%j.out", logs.display()))
    );
    for l in &o.sbatch_lines {
        let _ = writeln!(m, "#SBATCH {}", l.trim_start_matches("#SBATCH").trim());
    }
    let _ = writeln!(m, "set -euo pipefail");
    let _ = writeln!(
        m,
        "exec {} merge {}",
        shell_quote(&tbi.display().to_string()),
        shell_quote(&dir.display().to_string())
    );
    (a, m)
}

/// Write (and optionally submit) the scripts. Returns (array id, merge id) when submitted.
pub fn slurm(
    study: &Study,
    dir: &ResultsDir,
    o: &SlurmOptions,
) -> anyhow::Result<Option<(String, String)>> {
    let abs = |p: &Path| -> anyhow::Result<PathBuf> {
        Ok(if p.is_absolute() {
            p.to_path_buf()
        } else {
            std::env::current_dir()?.join(p)
        })
    };
    let dir = ResultsDir::new(abs(dir.root())?);
    dir.prepare(study)?;
    prepare_shards(study, &dir, o.shards)?;
    let logs = dir.slurm_logs();
    std::fs::create_dir_all(&logs).with_context(|| format!("cannot create {}", logs.display()))?;
    // the tasks read a copy of the study, so editing the original later changes nothing
    let copy = dir.slurm_study();
    write_atomic(&copy, serde_json::to_string_pretty(&study.spec)?.as_bytes())?;
    let tbi = std::env::current_exe().context("cannot locate the tbi binary")?;
    let (array, merge) = slurm_scripts(&copy, &dir, &tbi, &study.spec.name, o);
    let (ap, mp) = (dir.slurm_array(), dir.slurm_merge());
    write_atomic(&ap, array.as_bytes())?;
    write_atomic(&mp, merge.as_bytes())?;
    if !o.submit {
        return Ok(None);
    }
    let sbatch = |args: &[&str]| -> anyhow::Result<String> {
        let out = Command::new("sbatch")
            .args(args)
            .output()
            .context("cannot run sbatch (is Slurm installed and on PATH?)")?;
        if !out.status.success() {
            anyhow::bail!(
                "sbatch {} failed: {}",
                args.join(" "),
                String::from_utf8_lossy(&out.stderr).trim()
            );
        }
        let id = String::from_utf8_lossy(&out.stdout)
            .trim()
            .split(';')
            .next()
            .unwrap_or("")
            .to_string();
        if id.is_empty() {
            anyhow::bail!("sbatch {} printed no job id", args.join(" "));
        }
        Ok(id)
    };
    let aid = sbatch(&["--parsable", &ap.display().to_string()])?;
    let dep = match o.merge_dependency {
        MergeDependency::Afterok => vec![
            format!("--dependency=afterok:{aid}"),
            "--kill-on-invalid-dep=yes".to_string(),
        ],
        MergeDependency::Afterany => vec![format!("--dependency=afterany:{aid}")],
    };
    let mut margs: Vec<&str> = vec!["--parsable"];
    margs.extend(dep.iter().map(|s| s.as_str()));
    let mp_s = mp.display().to_string();
    margs.push(&mp_s);
    let mid = sbatch(&margs)?;
    Ok(Some((aid, mid)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_lines_compress_runs() {
        assert_eq!(array_line(&[0, 1, 2, 5, 7, 8]), "0-2,5,7,8");
        assert_eq!(array_line(&[3]), "3");
        assert_eq!(array_line(&[]), "");
    }

    #[test]
    fn shell_quoting_keeps_plain_words_and_quotes_the_rest() {
        assert_eq!(shell_quote("/a/b-c_d.json"), "/a/b-c_d.json");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote("$HOME"), "'$HOME'");
    }

    #[test]
    fn merge_dependencies_parse() {
        assert_eq!(
            "afterok".parse::<MergeDependency>(),
            Ok(MergeDependency::Afterok)
        );
        assert_eq!(
            "afterany".parse::<MergeDependency>(),
            Ok(MergeDependency::Afterany)
        );
        assert!("after".parse::<MergeDependency>().is_err());
    }

    #[test]
    fn sbatch_scripts_carry_the_shard_count_and_the_user_lines() {
        let o = SlurmOptions {
            shards: 4,
            throttle: Some(2),
            cpus_per_task: 3,
            sbatch_lines: vec!["--account=abc".into(), "#SBATCH --time=01:00:00".into()],
            merge_dependency: MergeDependency::Afterok,
            submit: false,
        };
        let dir = ResultsDir::new("/scratch/out dir");
        let (a, m) = slurm_scripts(
            Path::new("/scratch/study.json"),
            &dir,
            Path::new("/opt/tbi"),
            "Fig. 6 study",
            &o,
        );
        for want in [
            "#SBATCH --job-name=tbi-fig--6-study",
            "#SBATCH --array=0-3%2",
            "#SBATCH --cpus-per-task=3",
            "#SBATCH --account=abc",
            "#SBATCH --time=01:00:00",
            "#SBATCH --output=\"/scratch/out dir/slurm/logs/%A_%a.out\"",
            "exec /opt/tbi run /scratch/study.json --out '/scratch/out dir' --shard \"${SLURM_ARRAY_TASK_ID}/4\" --quiet",
        ] {
            assert!(a.lines().any(|l| l == want), "array script lacks {want:?}:\n{a}");
        }
        assert!(m.contains("#SBATCH --job-name=tbi-fig--6-study-merge"));
        assert!(
            m.lines()
                .any(|l| l == "exec /opt/tbi merge '/scratch/out dir'"),
            "{m}"
        );
    }
}
