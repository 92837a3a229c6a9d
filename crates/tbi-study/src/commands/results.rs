//! The commands on a results folder: `tbi run`, `tbi summarize`, `tbi report`, and `tbi paper`
//! (the paper's studies, embedded in the binary).

use std::path::{Path, PathBuf};

use crate::analysis::stats::write_summaries;
use crate::files::results::ResultsDir;
use crate::io::input::InputError;
use crate::run::runner::run_loaded;
use crate::study::Study;

pub fn run_study(
    file: &Path,
    out: &Path,
    threads: Option<usize>,
    quiet: bool,
    batch: usize,
) -> anyhow::Result<u8> {
    let study = Study::load(file)?;
    run_loaded(&study, out, threads, quiet, batch)
}

/// The study of a results folder that holds finished jobs; an error that says what to do
/// when it holds none.
fn finished_study(rd: &ResultsDir) -> anyhow::Result<Study> {
    let study = crate::run::adaptive::study_of(rd)?;
    let jobs = rd.jobs();
    let n = crate::files::records::read_all(&jobs)?.len();
    if n == 0 {
        let hint = if rd.shards().exists() {
            format!(
                "it holds shards: merge them with `tbi merge {}`",
                rd.root().display()
            )
        } else {
            "run the study first (`tbi run STUDY --out DIR`)".to_string()
        };
        return Err(InputError(format!(
            "{}: no finished jobs ({} is missing or empty); {hint}",
            rd.root().display(),
            jobs.display()
        ))
        .into());
    }
    Ok(study)
}

pub fn summarize(dir: &Path) -> anyhow::Result<u8> {
    let rd = ResultsDir::new(dir);
    let study = finished_study(&rd)?;
    let s = write_summaries(&study, &rd, &[&rd.jobs()])?;
    eprintln!(
        "{}: {} of {} jobs recorded ({} ok, {} failed); wrote {}/summary.csv and summary.json",
        study.spec.name,
        s.jobs_ok + s.jobs_failed,
        s.jobs,
        s.jobs_ok,
        s.jobs_failed,
        dir.display()
    );
    Ok(0)
}

pub fn report(dir: &Path, pdf: bool) -> anyhow::Result<u8> {
    let rd = ResultsDir::new(dir);
    let study = finished_study(&rd)?;
    let s = write_summaries(&study, &rd, &[&rd.jobs()])?;
    crate::report::write_report(&study, &s, &rd, &[&rd.jobs()])?;
    eprintln!("wrote {}/report.html and report.md", dir.display());
    if pdf {
        let out = dir.join("report.pdf");
        crate::report::print_pdf(&dir.join("report.html"), &out)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(0)
}

/// The paper's studies, embedded: (file stem, JSON, part of the reference set).
pub const PAPER_STUDIES: &[(&str, &str, bool)] = &[
    (
        "fig06_09_10",
        include_str!("../../../../studies/paper/fig06_09_10.json"),
        true,
    ),
    (
        "fig12",
        include_str!("../../../../studies/paper/fig12.json"),
        true,
    ),
    (
        "fig04",
        include_str!("../../../../studies/paper/fig04.json"),
        false,
    ),
    (
        "fig07_08",
        include_str!("../../../../studies/paper/fig07_08.json"),
        false,
    ),
    (
        "fig13_14",
        include_str!("../../../../studies/paper/fig13_14.json"),
        false,
    ),
    (
        "fig15",
        include_str!("../../../../studies/paper/fig15.json"),
        false,
    ),
    (
        "fig16",
        include_str!("../../../../studies/paper/fig16.json"),
        false,
    ),
    (
        "calibration_mass",
        include_str!("../../../../studies/paper/calibration_mass.json"),
        false,
    ),
    (
        "spectrum_sensitivity",
        include_str!("../../../../studies/paper/spectrum_sensitivity.json"),
        false,
    ),
];

pub fn paper(
    out: &Path,
    all: bool,
    fresh: bool,
    threads: Option<usize>,
    quiet: bool,
) -> anyhow::Result<u8> {
    let mut worst = 0;
    for (stem, text, reference) in PAPER_STUDIES {
        if !all && !reference {
            continue;
        }
        let file = PathBuf::from(format!("studies/paper/{stem}.json (embedded)"));
        let spec = crate::io::input::parse_json(&file, text)?;
        let study = Study::from_spec(&file, spec)?;
        let dir = out.join(stem);
        if fresh {
            ResultsDir::new(&dir).clean()?;
        }
        if !quiet {
            eprintln!("== {} -> {}", study.spec.name, dir.display());
        }
        let code = run_loaded(
            &study,
            &dir,
            threads,
            quiet,
            crate::run::runner::DEFAULT_BATCH,
        )?;
        worst = worst.max(code);
    }
    Ok(worst)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `tbi paper --all` regenerates every study of `studies/paper/`, with the file's text.
    #[test]
    fn every_paper_study_file_is_embedded() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../studies/paper");
        let mut files: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .collect();
        files.sort();
        let mut embedded: Vec<String> = PAPER_STUDIES.iter().map(|s| s.0.to_string()).collect();
        embedded.sort();
        assert_eq!(files, embedded);
        for (stem, text, _) in PAPER_STUDIES {
            let on_disk = std::fs::read_to_string(dir.join(format!("{stem}.json"))).unwrap();
            assert_eq!(&on_disk, text, "{stem}");
        }
    }
}
