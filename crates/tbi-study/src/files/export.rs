//! `tbi export DIR --format parquet|csv`: the records and the summary of a results folder as
//! typed columnar tables (`docs/records.md`, "Columnar exports").
//!
//! * `jobs.parquet` / `jobs.csv`: one row per job record in job order: `key`, `status`,
//!   `sample`, `seed`, `error`, `error_kind`, then every grid parameter as `param.<path>`, every random
//!   design parameter as `random.<path>` and every summary
//!   field, nested objects flattened with dotted names (`cars.0.max_body_accel_m_s2`), lists of
//!   numbers as list columns (Parquet) or JSON text (CSV).
//! * `summary.parquet`: `summary.csv` with typed columns.
//!
//! Column types follow the values: a column of JSON integers is Int64, of numbers Float64 (tbi
//! writes every float as a float, so a count is never confused with a measurement), of
//! booleans Boolean, anything else Utf8 (objects and mixed values as JSON text). Missing values
//! are nulls.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use arrow_array::builder::{Float64Builder, ListBuilder};
use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray,
};
use arrow_schema::{DataType, Field, Schema};
use serde_json::Value;

use crate::files::records::{read_all, Status};
use crate::files::results::ResultsDir;
use crate::io::input::InputError;

/// Export format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Parquet,
    Csv,
}

/// A table: column names in order, each row's values by column, and the typing rules.
#[derive(Debug)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<BTreeMap<String, Value>>,
    /// Columns of integers (counts); None: every column of JSON integers.
    pub int_columns: Option<Vec<String>>,
    /// The type of a column whose every value is missing (by name).
    pub empty_as: fn(&str) -> Kind,
}

impl Table {
    fn push_col(&mut self, name: &str) {
        if !self.columns.iter().any(|c| c == name) {
            self.columns.push(name.to_string());
        }
    }
}

/// Flatten `v` under `prefix` into `out`: objects by dotted names, lists of numbers kept as
/// lists, other lists by index.
fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, x, out);
            }
        }
        Value::Array(a) if !a.iter().all(Value::is_number) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&format!("{prefix}.{i}"), x, out);
            }
        }
        _ => out.push((prefix.to_string(), v.clone())),
    }
}

/// The job records of `dir` as a flat table. `counted`: the keys of the jobs of the folder's
/// (settled) study; a record is `in_statistics` when it is the first record of such a key and
/// succeeded — the records `summary.json` is computed from. The others (a failed job, a record
/// a narrower extension of the study left outside it, a duplicate) are kept and marked false.
pub fn jobs_table(dir: &ResultsDir, counted: &HashSet<String>) -> anyhow::Result<Table> {
    let records = read_all(&dir.jobs())?;
    let mut t = Table {
        empty_as: |c| match c {
            "seed" | "sample" => Kind::Int,
            "error" | "error_kind" | "key" | "status" => Kind::Text,
            _ => Kind::Float,
        },
        ..Default::default()
    };
    const HEAD: [&str; 6] = ["key", "status", "sample", "seed", "error", "error_kind"];
    for c in HEAD.iter().chain(&["in_statistics"]) {
        t.push_col(c);
    }
    let mut seen: HashSet<&str> = HashSet::new();
    for r in &records {
        let mut row = BTreeMap::new();
        let v = serde_json::to_value(r)?;
        for c in HEAD {
            row.insert(c.to_string(), v[c].clone());
        }
        let first = seen.insert(r.key.as_str());
        let counts = first && r.status == Status::Ok && counted.contains(&r.key);
        row.insert("in_statistics".to_string(), Value::Bool(counts));
        for (k, x) in &r.params {
            let name = format!("param.{k}");
            t.push_col(&name);
            // a structured parameter value (a track spectrum object, a list) stays one cell
            let cell = match x {
                Value::Object(_) => Value::String(x.to_string()),
                Value::Array(a) if !a.iter().all(Value::is_number) => Value::String(x.to_string()),
                _ => x.clone(),
            };
            row.insert(name, cell);
        }
        // the random design parameters of the sample
        for (k, x) in r.random.iter().flatten() {
            let name = format!("random.{k}");
            t.push_col(&name);
            row.insert(name, x.clone());
        }
        if let Some(s) = &r.summary {
            let mut flat = Vec::new();
            flatten("", &serde_json::to_value(s)?, &mut flat);
            for (k, x) in flat {
                t.push_col(&k);
                row.insert(k, x);
            }
        }
        t.rows.push(row);
    }
    Ok(t)
}

/// `summary.csv` of `dir` as a table (typed on export): the grid point and the job counts as
/// integers, statistics and numeric axis values as floats, labels as strings.
pub fn summary_table(dir: &ResultsDir) -> anyhow::Result<Table> {
    csv_table(&dir.summary_csv(), |c| {
        if c == "point" || c.starts_with("n_") {
            Kind::Int
        } else {
            Kind::Float
        }
    })
}

/// A CSV file as a table: a numeric column is Int64 where `numeric(column)` says so (and every
/// value is an integer), Float64 otherwise; an empty cell or a non-finite number is a null.
fn csv_table(path: &Path, numeric: fn(&str) -> Kind) -> anyhow::Result<Table> {
    let mut rdr =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let columns: Vec<String> = rdr.headers()?.iter().map(str::to_string).collect();
    let ints = columns
        .iter()
        .filter(|c| numeric(c) == Kind::Int)
        .cloned()
        .collect();
    let mut t = Table {
        columns,
        int_columns: Some(ints),
        empty_as: |_| Kind::Float,
        ..Default::default()
    };
    for rec in rdr.records() {
        let rec = rec?;
        let row = t
            .columns
            .iter()
            .zip(rec.iter())
            .filter(|(_, x)| !x.is_empty())
            .map(|(c, x)| {
                // numbers as JSON numbers: integers stay integers, the rest floats
                let v = if let Ok(i) = x.parse::<i64>() {
                    Value::from(i)
                } else if let Ok(f) = x.parse::<f64>() {
                    serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number)
                } else {
                    Value::String(x.to_string())
                };
                (c.clone(), v)
            })
            .collect();
        t.rows.push(row);
    }
    Ok(t)
}

impl Default for Table {
    fn default() -> Self {
        Table {
            columns: Vec::new(),
            rows: Vec::new(),
            int_columns: None,
            empty_as: |_| Kind::Float,
        }
    }
}

/// A column type.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Kind {
    Int,
    #[default]
    Float,
    Bool,
    FloatList,
    Text,
}

fn kind_of(t: &Table, col: &str) -> Kind {
    let vals: Vec<&Value> = t
        .rows
        .iter()
        .filter_map(|r| r.get(col))
        .filter(|v| !v.is_null())
        .collect();
    if vals.is_empty() {
        return (t.empty_as)(col);
    }
    let int_col = t
        .int_columns
        .as_ref()
        .is_none_or(|c| c.iter().any(|n| n == col));
    if int_col && vals.iter().all(|v| v.is_i64() || v.is_u64()) {
        Kind::Int
    } else if vals.iter().all(|v| v.is_number()) {
        Kind::Float
    } else if vals.iter().all(|v| v.is_boolean()) {
        Kind::Bool
    } else if vals
        .iter()
        .all(|v| v.as_array().is_some_and(|a| a.iter().all(Value::is_number)))
    {
        Kind::FloatList
    } else {
        Kind::Text
    }
}

fn text_of(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        _ => v.to_string(),
    }
}

/// The table as an Arrow record batch with typed columns.
pub fn to_batch(t: &Table) -> anyhow::Result<RecordBatch> {
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    for col in &t.columns {
        let cells: Vec<Option<&Value>> = t
            .rows
            .iter()
            .map(|r| r.get(col).filter(|v| !v.is_null()))
            .collect();
        let kind = kind_of(t, col);
        let (dt, arr): (DataType, ArrayRef) = match kind {
            Kind::Int => (
                DataType::Int64,
                Arc::new(Int64Array::from(
                    cells
                        .iter()
                        .map(|c| c.and_then(|v| v.as_i64()))
                        .collect::<Vec<_>>(),
                )),
            ),
            Kind::Float => (
                DataType::Float64,
                Arc::new(Float64Array::from(
                    cells
                        .iter()
                        .map(|c| c.and_then(|v| v.as_f64()))
                        .collect::<Vec<_>>(),
                )),
            ),
            Kind::Bool => (
                DataType::Boolean,
                Arc::new(BooleanArray::from(
                    cells
                        .iter()
                        .map(|c| c.and_then(|v| v.as_bool()))
                        .collect::<Vec<_>>(),
                )),
            ),
            Kind::FloatList => {
                let mut b = ListBuilder::new(Float64Builder::new());
                for c in &cells {
                    match c.and_then(|v| v.as_array()) {
                        Some(a) => {
                            for x in a {
                                b.values().append_option(x.as_f64());
                            }
                            b.append(true);
                        }
                        None => b.append(false),
                    }
                }
                let arr = b.finish();
                (arr.data_type().clone(), Arc::new(arr))
            }
            Kind::Text => (
                DataType::Utf8,
                Arc::new(StringArray::from(
                    cells.iter().map(|c| c.map(text_of)).collect::<Vec<_>>(),
                )),
            ),
        };
        fields.push(Field::new(col, dt, true));
        arrays.push(arr);
    }
    Ok(RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)?)
}

fn write_parquet(path: &Path, t: &Table) -> anyhow::Result<()> {
    let batch = to_batch(t)?;
    let tmp = path.with_extension("parquet.tmp");
    let file =
        std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None)?;
    w.write(&batch)?;
    w.close()?;
    std::fs::rename(&tmp, path)?;
    Ok(())
}

fn write_csv(path: &Path, t: &Table) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&t.columns)?;
    for r in &t.rows {
        let cells: Vec<String> = t
            .columns
            .iter()
            .map(|c| match r.get(c) {
                None | Some(Value::Null) => String::new(),
                // floats as Rust's shortest round-trip form, as summary.csv
                Some(Value::Number(n)) if n.is_f64() => format!("{:?}", n.as_f64().unwrap()),
                Some(v) => text_of(v),
            })
            .collect();
        w.write_record(&cells)?;
    }
    crate::io::output::write_atomic(path, &w.into_inner()?)?;
    Ok(())
}

/// Write the job records of `dir` to the Parquet file `path` (`counted`: [`jobs_table`]).
pub fn write_jobs_parquet(
    dir: &Path,
    path: &Path,
    counted: &HashSet<String>,
) -> anyhow::Result<()> {
    write_parquet(path, &jobs_table(&ResultsDir::new(dir), counted)?)
}

/// What an export wrote, and what it left out and why.
#[derive(Debug, Default)]
pub struct Exported {
    pub written: Vec<PathBuf>,
    pub notes: Vec<String>,
}

/// Write the summary of `dir` (its summary.csv) to the Parquet file `path`.
pub fn write_summary_parquet(dir: &Path, path: &Path) -> anyhow::Result<()> {
    write_parquet(path, &summary_table(&ResultsDir::new(dir))?)
}

/// Export the results of `dir` (`counted`: [`jobs_table`]); the files written and notes on
/// what was left out.
pub fn export(dir: &Path, format: Format, counted: &HashSet<String>) -> anyhow::Result<Exported> {
    let rd = ResultsDir::new(dir);
    if !rd.jobs().exists() {
        return Err(InputError(format!(
            "{}: no jobs.jsonl (run the study first, or `tbi merge` its shards)",
            dir.display()
        ))
        .into());
    }
    let jobs = jobs_table(&rd, counted)?;
    let mut written = Vec::new();
    let mut notes = Vec::new();
    match format {
        Format::Parquet => {
            let p = dir.join("jobs.parquet");
            write_parquet(&p, &jobs)?;
            written.push(p);
            if rd.summary_csv().exists() {
                let p = dir.join("summary.parquet");
                write_parquet(&p, &summary_table(&rd)?)?;
                written.push(p);
            } else {
                notes.push(format!(
                    "no summary.parquet: {} has no summary.csv yet (a partial run); `tbi summarize {}` writes it",
                    dir.display(),
                    dir.display()
                ));
            }
            // the kept time histories, one file each beside its CSV (every column float64)
            if let Ok(entries) = std::fs::read_dir(rd.histories()) {
                let mut csvs: Vec<PathBuf> = entries
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|x| x == "csv"))
                    .collect();
                csvs.sort();
                for c in csvs {
                    let p = c.with_extension("parquet");
                    write_parquet(&p, &csv_table(&c, |_| Kind::Float)?)?;
                    written.push(p);
                }
            }
        }
        Format::Csv => {
            let p = dir.join("jobs.csv");
            write_csv(&p, &jobs)?;
            written.push(p);
        }
    }
    Ok(Exported { written, notes })
}
