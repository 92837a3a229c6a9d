//! `tbi export`: the records and summary of a results folder as Parquet or CSV tables.

use std::collections::HashSet;
use std::path::Path;

use crate::files::export::Format;
use crate::files::results::ResultsDir;

/// The keys of the jobs the statistics of `dir` count: those of its study, settled over its
/// adaptive rounds.
pub fn counted_keys(dir: &Path) -> anyhow::Result<HashSet<String>> {
    let study = crate::run::adaptive::study_of(&ResultsDir::new(dir))?;
    Ok(study.jobs().map(|j| j.key).collect())
}

pub fn export(dir: &Path, format: Format) -> anyhow::Result<u8> {
    let counted = counted_keys(dir)?;
    let out = crate::files::export::export(dir, format, &counted)?;
    for p in &out.written {
        eprintln!("wrote {}", p.display());
    }
    for n in &out.notes {
        eprintln!("note: {n}");
    }
    Ok(0)
}
