//! A results folder: every file name tbi writes there, in one place.
//!
//! ```text
//! DIR/study.json             the study as written, its hash and the tbi version (StudyHeader)
//! DIR/jobs.jsonl             one JobRecord per finished job, in job order once all are done
//! DIR/timings.jsonl          the wall time of each job (not a result; not committed)
//! DIR/histories/KEY.csv      time histories of the jobs the study keeps
//! DIR/summary.csv, .json     statistics per grid point (crate::analysis::stats)
//! DIR/report.html, .md       the report; DIR/plots/*.svg its figures
//! DIR/shards/I.jsonl         records of shard I of a sharded run (I.timings.jsonl its timings);
//!                            DIR/shards/meta.json the shard count
//! DIR/slurm/                 array.sbatch, merge.sbatch, study.json (the copy the tasks read), logs/
//! ```

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use crate::io::input::InputError;
use crate::io::output::write_json_atomic;
use crate::study::{Study, StudySpec};

/// The header of a results folder (`study.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyHeader {
    pub tbi_version: String,
    pub study_hash: String,
    pub jobs: usize,
    pub grid_points: usize,
    pub study: StudySpec,
    /// The hashes of the studies this folder held before it was extended, oldest first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub extends: Vec<String>,
}

impl StudyHeader {
    /// The header of a folder holding `study` (after the studies of `extends`).
    fn of(study: &Study, extends: Vec<String>) -> StudyHeader {
        StudyHeader {
            tbi_version: env!("CARGO_PKG_VERSION").to_string(),
            study_hash: study.hash.clone(),
            jobs: study.job_count(),
            grid_points: study.point_count(),
            study: study.spec.clone(),
            extends,
        }
    }
}

/// The output folder of `tbi simulate --out DIR`: one case.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CaseDir {
    root: PathBuf,
}

impl CaseDir {
    pub fn new(root: impl Into<PathBuf>) -> CaseDir {
        CaseDir { root: root.into() }
    }
    pub fn root(&self) -> &Path {
        &self.root
    }
    /// `summary.json`: the summary of the passage.
    pub fn summary_json(&self) -> PathBuf {
        self.root.join("summary.json")
    }
    /// `history.csv`: the time histories.
    pub fn history_csv(&self) -> PathBuf {
        self.root.join("history.csv")
    }
}

/// A results folder and the names of the files in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResultsDir {
    root: PathBuf,
}

impl ResultsDir {
    pub fn new(root: impl Into<PathBuf>) -> ResultsDir {
        ResultsDir { root: root.into() }
    }
    /// The folder itself.
    pub fn root(&self) -> &Path {
        &self.root
    }
    /// `study.json`: the header.
    pub fn header(&self) -> PathBuf {
        self.root.join("study.json")
    }
    /// `jobs.jsonl`: the records of a local run, or of a merged sharded one.
    pub fn jobs(&self) -> PathBuf {
        self.root.join("jobs.jsonl")
    }
    /// `timings.jsonl`: the wall time of each job of a local run.
    pub fn timings(&self) -> PathBuf {
        self.root.join("timings.jsonl")
    }
    /// `histories/`.
    pub fn histories(&self) -> PathBuf {
        self.root.join("histories")
    }
    /// `histories/KEY.csv`: the time history of job `key`.
    pub fn history(&self, key: &str) -> PathBuf {
        self.histories().join(format!("{key}.csv"))
    }
    /// `summary.csv`.
    pub fn summary_csv(&self) -> PathBuf {
        self.root.join("summary.csv")
    }
    /// `summary.json`.
    pub fn summary_json(&self) -> PathBuf {
        self.root.join("summary.json")
    }
    /// `report.html`.
    pub fn report_html(&self) -> PathBuf {
        self.root.join("report.html")
    }
    /// `report.md`.
    pub fn report_md(&self) -> PathBuf {
        self.root.join("report.md")
    }
    /// `plots/`.
    pub fn plots(&self) -> PathBuf {
        self.root.join("plots")
    }
    /// `plots/NAME.svg`.
    pub fn plot(&self, name: &str) -> PathBuf {
        self.root.join(self.plot_relative(name))
    }
    /// `plots/NAME.svg` relative to the folder (as the report links it).
    pub fn plot_relative(&self, name: &str) -> String {
        format!("plots/{name}.svg")
    }
    /// `shards/`.
    pub fn shards(&self) -> PathBuf {
        self.root.join("shards")
    }
    /// `shards/I.jsonl`: the records of shard I.
    pub fn shard(&self, i: usize) -> PathBuf {
        self.shards().join(format!("{i}.jsonl"))
    }
    /// `shards/I.timings.jsonl`: the wall times of shard I's jobs.
    pub fn shard_timings(&self, i: usize) -> PathBuf {
        self.shards().join(format!("{i}.timings.jsonl"))
    }
    /// `shards/meta.json`: the shard count of the folder.
    pub fn shard_meta(&self) -> PathBuf {
        self.shards().join("meta.json")
    }
    /// `slurm/`.
    pub fn slurm(&self) -> PathBuf {
        self.root.join("slurm")
    }
    /// `slurm/logs/`.
    pub fn slurm_logs(&self) -> PathBuf {
        self.slurm().join("logs")
    }
    /// `slurm/array.sbatch`.
    pub fn slurm_array(&self) -> PathBuf {
        self.slurm().join("array.sbatch")
    }
    /// `slurm/merge.sbatch`.
    pub fn slurm_merge(&self) -> PathBuf {
        self.slurm().join("merge.sbatch")
    }
    /// `slurm/study.json`: the copy of the study the array tasks read.
    pub fn slurm_study(&self) -> PathBuf {
        self.slurm().join("study.json")
    }

    /// Remove every file and folder tbi writes here (for a fresh run); other files stay.
    pub fn clean(&self) -> anyhow::Result<()> {
        for p in [
            self.jobs(),
            self.timings(),
            self.header(),
            self.summary_csv(),
            self.summary_json(),
            self.report_html(),
            self.report_md(),
        ] {
            if p.exists() {
                std::fs::remove_file(&p)
                    .with_context(|| format!("cannot remove {}", p.display()))?;
            }
        }
        for d in [self.histories(), self.plots(), self.shards(), self.slurm()] {
            if d.exists() {
                std::fs::remove_dir_all(&d)
                    .with_context(|| format!("cannot remove {}", d.display()))?;
            }
        }
        Ok(())
    }

    /// Create the folder and write its header, or check that it holds the same study.
    pub fn prepare(&self, study: &Study) -> anyhow::Result<()> {
        study.check_runnable()?;
        self.create_or_check(study)
    }

    /// As [`ResultsDir::prepare`], but a study that extends the folder's one
    /// ([`crate::study::extension_error`]) is accepted: the header takes the new study (the
    /// old hash kept in `extends`), and the finished records stay, their keys being content
    /// hashes. A folder with unmerged shards is not extended (they were split for the old study);
    /// a merged one is, by this run, and its shards then refuse the new study.
    pub fn prepare_or_extend(&self, study: &Study) -> anyhow::Result<bool> {
        study.check_runnable()?;
        let head_path = self.header();
        if !head_path.exists() {
            self.create_or_check(study)?;
            return Ok(false);
        }
        let head = self.read_header()?;
        if head.study_hash == study.hash {
            return Ok(false);
        }
        let old = Study::from_spec(&head_path, head.study.clone())?;
        if let Some(why) = crate::study::extension_error(&old, study) {
            return Err(InputError(format!(
                "{} holds the results of a different study (`{}`, hash {}…) that {} does not extend: {why}; use another --out folder or remove it",
                self.root.display(),
                head.study.name,
                &head.study_hash[..12],
                study.file.display(),
            ))
            .into());
        }
        if self.shards().exists() && !self.jobs().exists() {
            return Err(InputError(format!(
                "{}: {} extends the folder's study, but the folder holds unmerged shards; merge them first (`tbi merge {}`), then extend it with a plain `tbi run`",
                self.root.display(),
                study.file.display(),
                self.root.display()
            ))
            .into());
        }
        let mut extends = head.extends.clone();
        extends.push(head.study_hash.clone());
        write_json_atomic(&head_path, &StudyHeader::of(study, extends))?;
        Ok(true)
    }

    /// What [`ResultsDir::prepare`] checks, writing nothing: the study can run, and the folder
    /// is absent or holds the same study.
    pub fn check(&self, study: &Study) -> anyhow::Result<()> {
        study.check_runnable()?;
        if self.header().exists() {
            self.check_header(study)?;
        }
        Ok(())
    }

    fn create_or_check(&self, study: &Study) -> anyhow::Result<()> {
        std::fs::create_dir_all(&self.root)
            .with_context(|| format!("cannot create {}", self.root.display()))?;
        let head_path = self.header();
        if head_path.exists() {
            return self.check_header(study);
        }
        write_json_atomic(&head_path, &StudyHeader::of(study, Vec::new()))
    }

    /// The folder's header is that of `study`.
    fn check_header(&self, study: &Study) -> anyhow::Result<()> {
        let head = self.read_header()?;
        if head.study_hash != study.hash {
            return Err(InputError(format!(
                "{} holds the results of a different study (`{}`, hash {}…), not of {} (hash {}…); use another --out folder or remove it",
                self.root.display(),
                head.study.name,
                &head.study_hash[..12],
                study.file.display(),
                &study.hash[..12]
            ))
            .into());
        }
        Ok(())
    }

    /// Read the header.
    pub fn read_header(&self) -> anyhow::Result<StudyHeader> {
        let p = self.header();
        let text = std::fs::read_to_string(&p).map_err(|e| {
            InputError(format!(
                "{}: cannot read ({e}); is this a tbi results folder?",
                p.display()
            ))
        })?;
        serde_json::from_str(&text)
            .with_context(|| format!("{} is not a tbi study header", p.display()))
    }

    /// The study of this folder, rebuilt from its header.
    /// The study of the folder (before any adaptive round: [`crate::run::adaptive::study_of`]
    /// settles it on the folder's records).
    pub fn study(&self) -> anyhow::Result<Study> {
        let head = self.read_header()?;
        Ok(Study::from_spec(&self.header(), head.study)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_are_the_documented_ones() {
        let d = ResultsDir::new("out");
        let rel = |p: PathBuf| p.strip_prefix("out").unwrap().display().to_string();
        assert_eq!(rel(d.header()), "study.json");
        assert_eq!(rel(d.jobs()), "jobs.jsonl");
        assert_eq!(rel(d.history("ab12")), "histories/ab12.csv");
        assert_eq!(rel(d.shard(3)), "shards/3.jsonl");
        assert_eq!(rel(d.shard_meta()), "shards/meta.json");
        assert_eq!(rel(d.plot("daf")), "plots/daf.svg");
        assert_eq!(rel(d.slurm_array()), "slurm/array.sbatch");
        assert_eq!(rel(d.slurm_logs()), "slurm/logs");
    }

    #[test]
    fn clean_removes_only_what_tbi_writes() {
        let tmp = std::env::temp_dir().join(format!("tbi-results-{}", std::process::id()));
        let d = ResultsDir::new(&tmp);
        std::fs::create_dir_all(d.plots()).unwrap();
        std::fs::create_dir_all(d.shards()).unwrap();
        for f in [d.jobs(), d.summary_csv(), d.plot("x"), d.shard(0)] {
            std::fs::write(f, "x").unwrap();
        }
        let mine = tmp.join("notes.txt");
        std::fs::write(&mine, "keep").unwrap();
        d.clean().unwrap();
        assert!(!d.jobs().exists() && !d.plots().exists() && !d.shards().exists());
        assert!(mine.exists());
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}
