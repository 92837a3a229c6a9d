//! Catalogues of bridges and trains for network screens: a bridge CSV (one simply supported
//! span per row) and train formations as axle lists (one CSV with a `formation` column, or a
//! folder of CSV files, one formation each). Every error names the file, the row (the line of
//! the file) and the column.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::io::input::InputError;

/// One bridge of a catalogue: a simply supported span.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeEntry {
    pub id: String,
    pub span_m: f64,
    pub mass_per_length_kg_m: f64,
    pub first_frequency_hz: f64,
    pub damping_ratio: f64,
}

/// One train formation: its axles (position behind the first axle \[m\], load \[N\]).
#[derive(Debug, Clone, PartialEq)]
pub struct Formation {
    pub name: String,
    pub axles: Vec<(f64, f64)>,
}

/// The columns of a bridge catalogue.
pub const BRIDGE_COLUMNS: [&str; 5] = [
    "id",
    "span_m",
    "mass_per_length_kg_m",
    "first_frequency_hz",
    "damping_ratio",
];

/// A CSV file's header and records, each with its line number.
struct Table {
    file: PathBuf,
    columns: HashMap<String, usize>,
    rows: Vec<(u64, csv::StringRecord)>,
}

impl Table {
    fn read(file: &Path, required: &[&str], optional: &[&str]) -> Result<Table, InputError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(file)
            .map_err(|e| InputError::at(file, format!("cannot read: {e}")))?;
        let header = reader
            .headers()
            .map_err(|e| InputError::at(file, format!("header: {e}")))?
            .clone();
        let mut columns = HashMap::new();
        for (i, h) in header.iter().enumerate() {
            if !required.contains(&h) && !optional.contains(&h) {
                return Err(InputError::at(
                    file,
                    format!(
                        "column `{h}` is not known; the columns are {}",
                        required
                            .iter()
                            .chain(optional)
                            .map(|c| format!("`{c}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
            if columns.insert(h.to_string(), i).is_some() {
                return Err(InputError::at(file, format!("column `{h}` appears twice")));
            }
        }
        if let Some(missing) = required.iter().find(|c| !columns.contains_key(**c)) {
            return Err(InputError::at(
                file,
                format!("column `{missing}` is missing"),
            ));
        }
        let mut rows = Vec::new();
        for rec in reader.records() {
            let rec = rec.map_err(|e| InputError::at(file, format!("{e}")))?;
            let line = rec.position().map_or(0, |p| p.line());
            rows.push((line, rec));
        }
        if rows.is_empty() {
            return Err(InputError::at(file, "no rows"));
        }
        Ok(Table {
            file: file.to_path_buf(),
            columns,
            rows,
        })
    }

    fn text<'a>(&self, row: &'a csv::StringRecord, col: &str) -> &'a str {
        self.columns
            .get(col)
            .and_then(|&i| row.get(i))
            .unwrap_or("")
    }

    /// The number in `col` of a row, checked by `ok` (its rule in words for the message).
    fn number(
        &self,
        (line, row): &(u64, csv::StringRecord),
        col: &str,
        ok: fn(f64) -> bool,
        rule: &str,
    ) -> Result<f64, InputError> {
        let t = self.text(row, col);
        let at =
            |msg: String| InputError::at(&self.file, format!("row {line}, column `{col}`: {msg}"));
        let v: f64 = t
            .parse()
            .map_err(|_| at(format!("`{t}` is not a number")))?;
        if v.is_finite() && ok(v) {
            Ok(v)
        } else {
            Err(at(format!("{v}; accepted: {rule}")))
        }
    }
}

/// Read a bridge catalogue.
pub fn read_bridges(file: &Path) -> Result<Vec<BridgeEntry>, InputError> {
    let t = Table::read(file, &BRIDGE_COLUMNS, &[])?;
    let mut seen: HashMap<String, u64> = HashMap::new();
    let mut out = Vec::new();
    for r in &t.rows {
        let id = t.text(&r.1, "id").to_string();
        if id.is_empty() {
            return Err(InputError::at(
                file,
                format!("row {}, column `id`: empty", r.0),
            ));
        }
        if let Some(first) = seen.insert(id.clone(), r.0) {
            return Err(InputError::at(
                file,
                format!(
                    "row {}, column `id`: `{id}` is already the id of row {first}",
                    r.0
                ),
            ));
        }
        out.push(BridgeEntry {
            id,
            span_m: t.number(r, "span_m", |v| v > 0.0 && v <= 200.0, "in (0, 200] m")?,
            mass_per_length_kg_m: t.number(r, "mass_per_length_kg_m", |v| v > 0.0, "> 0 kg/m")?,
            first_frequency_hz: t.number(r, "first_frequency_hz", |v| v > 0.0, "> 0 Hz")?,
            damping_ratio: t.number(
                r,
                "damping_ratio",
                |v| (0.0..1.0).contains(&v),
                "in [0, 1)",
            )?,
        });
    }
    Ok(out)
}

impl Formation {
    /// The formation as the `vehicle` of a case: one unit of moving axle loads.
    pub fn vehicle(&self) -> serde_json::Value {
        let (x, p): (Vec<f64>, Vec<f64>) = self.axles.iter().copied().unzip();
        serde_json::json!({"model": "train", "units": [{"type": "axles", "axles_m": x, "loads_n": p}]})
    }
}

/// Axles from (line, position, load) rows of one formation: positions non-decreasing, loads
/// positive, shifted so that the first axle is at 0.
fn formation(file: &Path, name: &str, rows: &[(u64, f64, f64)]) -> Result<Formation, InputError> {
    for w in rows.windows(2) {
        if w[1].1 < w[0].1 {
            return Err(InputError::at(
                file,
                format!(
                    "row {}, column `position_m`: {} comes after {} (row {}): the axles of \
                     formation `{name}` must be listed front to rear, positions non-decreasing",
                    w[1].0, w[1].1, w[0].1, w[0].0
                ),
            ));
        }
    }
    let first = rows[0].1;
    Ok(Formation {
        name: name.to_string(),
        axles: rows.iter().map(|&(_, x, p)| (x - first, p)).collect(),
    })
}

/// Read train formations: one CSV with columns `formation`, `position_m`, `load_n`; one CSV with
/// `position_m`, `load_n` only (a formation named after the file); or a folder of CSV files
/// (each a formation named after the file) with `position_m`, `load_n`.
pub fn read_trains(path: &Path) -> Result<Vec<Formation>, InputError> {
    let rows_of = |t: &Table| -> Result<Vec<(u64, f64, f64)>, InputError> {
        t.rows
            .iter()
            .map(|r| {
                Ok((
                    r.0,
                    t.number(r, "position_m", |_| true, "a position in m")?,
                    t.number(r, "load_n", |v| v > 0.0, "> 0 N")?,
                ))
            })
            .collect()
    };
    if path.is_dir() {
        let mut files: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(|e| InputError::at(path, format!("cannot read the folder: {e}")))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "csv"))
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(InputError::at(path, "no .csv file in the folder"));
        }
        files
            .iter()
            .map(|f| {
                let t = Table::read(f, &["position_m", "load_n"], &[])?;
                let name = f
                    .file_stem()
                    .map_or(String::new(), |s| s.to_string_lossy().into());
                formation(f, &name, &rows_of(&t)?)
            })
            .collect()
    } else {
        let t = Table::read(path, &["position_m", "load_n"], &["formation"])?;
        if !t.columns.contains_key("formation") {
            // one formation, named after the file
            let name = path
                .file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().into());
            return Ok(vec![formation(path, &name, &rows_of(&t)?)?]);
        }
        let all = rows_of(&t)?;
        let mut order: Vec<String> = Vec::new();
        let mut groups: HashMap<String, Vec<(u64, f64, f64)>> = HashMap::new();
        let mut last: Option<String> = None;
        for (r, row) in t.rows.iter().zip(all) {
            let name = t.text(&r.1, "formation").to_string();
            if name.is_empty() {
                return Err(InputError::at(
                    path,
                    format!("row {}, column `formation`: empty", r.0),
                ));
            }
            if groups.contains_key(&name) && last.as_deref() != Some(name.as_str()) {
                return Err(InputError::at(
                    path,
                    format!(
                        "row {}, column `formation`: the rows of `{name}` must be together",
                        r.0
                    ),
                ));
            }
            if !groups.contains_key(&name) {
                order.push(name.clone());
            }
            groups.entry(name.clone()).or_default().push(row);
            last = Some(name);
        }
        order
            .iter()
            .map(|n| formation(path, n, &groups[n]))
            .collect()
    }
}
