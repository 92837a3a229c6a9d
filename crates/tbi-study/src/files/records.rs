//! The records format: `jobs.jsonl` (and the shard files), one JSON object per finished job
//! and line, appended and flushed as each job ends. A kill mid-write leaves at most a
//! truncated last line, which [`repair`] drops before a resumed run appends. Once every job of
//! a file is done the file is rewritten in job order ([`rewrite_in_order`]), so a finished
//! run's records do not depend on completion order. Records hold no wall-clock data: the time
//! each job took goes to a separate timings file ([`Timing`]). The fields are documented in
//! `docs/records.md`.

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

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
    /// Stable key: a hash of the job's parameters and sample index.
    pub key: String,
    /// The grid point's parameters, path → value as written in the study.
    pub params: Map<String, Value>,
    /// Sample index at the grid point (0 for a deterministic point).
    pub sample: u64,
    /// Roughness seed of the sample (None without random roughness).
    pub seed: Option<u64>,
    /// The values of the study's random parameters in this sample, path → value (absent
    /// without random parameters).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<Map<String, Value>>,
    pub status: Status,
    /// Why the job failed.
    pub error: Option<String>,
    /// What kind of failure that was (absent for a job that succeeded, and in records written
    /// before the kinds were recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_kind: Option<ErrorKind>,
    /// The passage's summary (None when failed).
    pub summary: Option<tbi_solver::Summary>,
}

/// The kind of a job's failure: bad parameters (nothing ran), a non-finite state, a singular
/// solve, a contact loss the case asked to treat as failure, contact iterations that did not
/// converge, or a panic of the engine (a bug).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorKind {
    Param,
    NonFinite,
    Singular,
    ContactLoss,
    NoConvergence,
    Panic,
}

impl ErrorKind {
    /// The name in records, summaries and exports (`non_finite`, …).
    pub fn name(self) -> &'static str {
        match self {
            ErrorKind::Param => "param",
            ErrorKind::NonFinite => "non_finite",
            ErrorKind::Singular => "singular",
            ErrorKind::ContactLoss => "contact_loss",
            ErrorKind::NoConvergence => "no_convergence",
            ErrorKind::Panic => "panic",
        }
    }

    /// The kind of a solver error.
    pub fn of_solve(e: &tbi_solver::SolveError) -> ErrorKind {
        match e.kind() {
            "non_finite" => ErrorKind::NonFinite,
            "singular" => ErrorKind::Singular,
            "no_convergence" => ErrorKind::NoConvergence,
            _ => ErrorKind::ContactLoss,
        }
    }
}

/// One line of a timings file: the wall time of a job (not part of the results).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    pub key: String,
    /// Wall time of the job \[s\].
    pub elapsed_s: f64,
}

/// Rewrite a records file with its records in the order of `keys` (records of other keys
/// after them, in file order), atomically.
pub fn rewrite_in_order(path: &Path, keys: &[&str]) -> anyhow::Result<()> {
    let rank: std::collections::HashMap<&str, usize> =
        keys.iter().enumerate().map(|(i, k)| (*k, i)).collect();
    // each parsable line's rank, offset and length (a few words a record, not the record: a
    // finished study of 10⁶ jobs has gigabytes of records); an unparsable line is left out, as
    // every reader of records skips it
    let mut lines: Vec<(usize, u64, usize)> = Vec::new();
    for_each_at(path, |r, at, n| {
        lines.push((
            rank.get(r.key.as_str()).copied().unwrap_or(usize::MAX),
            at,
            n,
        ))
    })?;
    // in job order (a stable sort: repeats and unknown keys keep their file order, last)
    lines.sort_by_key(|l| l.0);
    let lines: Vec<(usize, u64, usize)> = lines.into_iter().map(|(_, at, n)| (0, at, n)).collect();
    write_lines_from(path, &[path], &lines)
}

/// Drop a truncated last line (no newline) from a records file; returns the bytes dropped.
/// Only the file's tail is read (back to its last newline).
pub fn repair(path: &Path) -> anyhow::Result<usize> {
    use std::io::{Read, Seek, SeekFrom};
    if !path.exists() {
        return Ok(0);
    }
    let mut f = OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    let len = f.metadata()?.len();
    // back from the end, 64 kB at a time, to the last newline
    let mut end = len;
    let keep = loop {
        if end == 0 {
            break 0;
        }
        let start = end.saturating_sub(1 << 16);
        let mut chunk = vec![0u8; (end - start) as usize];
        f.seek(SeekFrom::Start(start))?;
        f.read_exact(&mut chunk)
            .with_context(|| format!("cannot read {}", path.display()))?;
        if let Some(i) = chunk.iter().rposition(|&b| b == b'\n') {
            break start + i as u64 + 1;
        }
        end = start;
    };
    let dropped = (len - keep) as usize;
    if dropped > 0 {
        f.set_len(keep)
            .with_context(|| format!("cannot truncate {}", path.display()))?;
    }
    Ok(dropped)
}

/// Stream the records of a file to `f`, skipping unparsable lines (counted in the return).
pub fn for_each(path: &Path, mut f: impl FnMut(JobRecord)) -> anyhow::Result<usize> {
    if !path.exists() {
        return Ok(0);
    }
    let file = File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let mut bad = 0;
    for line in BufReader::new(file).lines() {
        let line = line.with_context(|| format!("cannot read {}", path.display()))?;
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

/// Stream the records of a file to `f` with the byte offset and length of each line,
/// skipping unparsable lines (counted in the return).
pub fn for_each_at(path: &Path, mut f: impl FnMut(JobRecord, u64, usize)) -> anyhow::Result<usize> {
    if !path.exists() {
        return Ok(0);
    }
    let file = File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let mut reader = BufReader::new(file);
    let (mut offset, mut buf, mut bad) = (0u64, String::new(), 0);
    loop {
        buf.clear();
        let n = reader
            .read_line(&mut buf)
            .with_context(|| format!("cannot read {}", path.display()))?;
        if n == 0 {
            break;
        }
        if !buf.trim().is_empty() {
            match serde_json::from_str::<JobRecord>(&buf) {
                Ok(r) => f(r, offset, n),
                Err(_) => bad += 1,
            }
        }
        offset += n as u64;
    }
    Ok(bad)
}

/// Write to `out`, in the order of `lines`, the records at (file, offset, length) of `files`
/// (each read back and written in its canonical form), atomically: a merged or reordered
/// records file without holding its records.
pub fn write_lines_from(
    out: &Path,
    files: &[&Path],
    lines: &[(usize, u64, usize)],
) -> anyhow::Result<()> {
    use std::io::{Read, Seek, SeekFrom};
    let tmp = out.with_extension(format!("jsonl.tmp{}", std::process::id()));
    {
        let mut src: Vec<File> = files
            .iter()
            .map(|p| File::open(p).with_context(|| format!("cannot open {}", p.display())))
            .collect::<anyhow::Result<_>>()?;
        let w = File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut w = std::io::BufWriter::new(w);
        let mut bytes = Vec::new();
        for &(f, at, n) in lines {
            bytes.resize(n, 0);
            src[f].seek(SeekFrom::Start(at))?;
            src[f]
                .read_exact(&mut bytes)
                .with_context(|| format!("cannot read {}", files[f].display()))?;
            let r: JobRecord = serde_json::from_slice(&bytes)?;
            w.write_all(line(&r)?.as_bytes())
                .with_context(|| format!("cannot write {}", tmp.display()))?;
        }
        let w = w
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", tmp.display()))?;
        w.sync_all().ok();
    }
    std::fs::rename(&tmp, out).with_context(|| format!("cannot write {}", out.display()))?;
    Ok(())
}

/// Every record of a file, in file order.
pub fn read_all(path: &Path) -> anyhow::Result<Vec<JobRecord>> {
    let mut out = Vec::new();
    for_each(path, |r| out.push(r))?;
    Ok(out)
}

/// One JSON line of a record.
pub fn line(r: &JobRecord) -> anyhow::Result<String> {
    Ok(serde_json::to_string(r)? + "\n")
}

/// An append-only records file held under an advisory lock for one writer.
pub struct Appender {
    file: File,
    path: std::path::PathBuf,
}

impl Appender {
    /// Open (creating) `path` for appending and take its lock; an error if another process
    /// holds it.
    pub fn open(path: &Path) -> anyhow::Result<Appender> {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        if let Err(e) = file.try_lock() {
            return Err(crate::io::input::InputError(format!(
                "{} is being written by another tbi process ({e}); wait for it or stop it",
                path.display()
            ))
            .into());
        }
        Ok(Appender {
            file,
            path: path.to_path_buf(),
        })
    }

    /// Append one record and flush it.
    pub fn append<T: Serialize>(&mut self, r: &T) -> anyhow::Result<()> {
        let text = serde_json::to_string(r)? + "\n";
        self.file
            .write_all(text.as_bytes())
            .and_then(|_| self.file.flush())
            .with_context(|| format!("cannot write {}", self.path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(key: &str) -> JobRecord {
        JobRecord {
            key: key.into(),
            params: Map::new(),
            sample: 0,
            seed: None,
            random: None,
            status: Status::Ok,
            error: None,
            error_kind: None,
            summary: None,
        }
    }

    #[test]
    fn repair_drops_only_a_torn_last_line_and_records_round_trip() {
        let p = std::env::temp_dir().join(format!("tbi-records-{}.jsonl", std::process::id()));
        let _ = std::fs::remove_file(&p);
        {
            let mut a = Appender::open(&p).unwrap();
            a.append(&record("a")).unwrap();
            a.append(&record("b")).unwrap();
        }
        let whole = std::fs::read(&p).unwrap();
        assert_eq!(repair(&p).unwrap(), 0);
        std::fs::write(&p, [&whole[..], b"{\"key\":\"c\",\"par"].concat()).unwrap();
        assert_eq!(repair(&p).unwrap(), 15);
        assert_eq!(std::fs::read(&p).unwrap(), whole);
        let all = read_all(&p).unwrap();
        assert_eq!(all, vec![record("a"), record("b")]);
        rewrite_in_order(&p, &["b", "a"]).unwrap();
        assert_eq!(read_all(&p).unwrap(), vec![record("b"), record("a")]);
        std::fs::remove_file(&p).unwrap();
    }

    #[test]
    fn a_long_torn_tail_and_the_order_of_repeats_unknown_keys_and_bad_lines() {
        let p = std::env::temp_dir().join(format!("tbi-records-tail-{}.jsonl", std::process::id()));
        let _ = std::fs::remove_file(&p);
        let mut text = String::new();
        for k in ["c", "x", "a", "c", "b"] {
            text.push_str(&line(&record(k)).unwrap());
        }
        text.push_str("not a record\n");
        let whole = text.clone();
        // a torn last line longer than the 64 kB the repair reads at a time
        text.push_str(&"{\"key\": \"d\"".repeat(20_000));
        std::fs::write(&p, &text).unwrap();
        assert_eq!(repair(&p).unwrap(), text.len() - whole.len());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), whole);
        // in key order; the repeat of c after the first (stable), the unknown x last, the
        // bad line dropped (as the old whole-file rewrite did)
        rewrite_in_order(&p, &["a", "b", "c"]).unwrap();
        let keys: Vec<String> = read_all(&p).unwrap().into_iter().map(|r| r.key).collect();
        assert_eq!(keys, ["a", "b", "c", "c", "x"]);
        // a file without any newline is dropped whole
        std::fs::write(&p, "{\"key\"").unwrap();
        assert_eq!(repair(&p).unwrap(), 6);
        assert_eq!(std::fs::read(&p).unwrap().len(), 0);
        std::fs::remove_file(&p).unwrap();
    }
}
