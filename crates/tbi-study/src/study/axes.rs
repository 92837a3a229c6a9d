//! Axes resolved: values from lists or exact decimal ranges, typed by the schema, checked
//! against the case, and the dotted paths they set.

use std::path::Path;

use serde::Serialize;
use serde_json::{Map, Value};
use tbi_solver::Case;

use crate::io::input::{from_value, InputError};

use super::*;

/// A resolved axis: one or more paths whose values move together.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    pub name: String,
    pub paths: Vec<String>,
    /// The values of each level, one per path: `values[level][path]`.
    pub values: Vec<Vec<Value>>,
    pub labels: Vec<String>,
}

impl Axis {
    pub fn len(&self) -> usize {
        self.values.len()
    }
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// A compact text of a value for labels and CSV cells.
pub fn value_label(v: &Value) -> String {
    match v {
        Value::Null => "none".into(),
        Value::String(s) => s.clone(),
        // as written: a float as a float (60.0 → "60.0", 6e7 → "60000000.0"), an integer as
        // an integer (a class, a count)
        Value::Number(n) => n.to_string(),
        other => other.to_string(),
    }
}

pub(crate) fn number_value(x: f64) -> Value {
    if x.fract() == 0.0 && x.abs() < 9e15 {
        Value::from(x as i64)
    } else {
        Value::from(x)
    }
}

/// Set `path` (dotted) in `root` to `value`: null removes, objects merge into objects, other
/// values replace. Intermediate objects are created.
pub fn set_path(root: &mut Value, path: &str, value: &Value) {
    let mut cur = root;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        if !cur.is_object() {
            *cur = Value::Object(Map::new());
        }
        let obj = cur.as_object_mut().expect("object");
        if i + 1 == parts.len() {
            match value {
                Value::Null => {
                    obj.remove(*p);
                }
                Value::Object(new) => {
                    let slot = obj
                        .entry(p.to_string())
                        .or_insert_with(|| Value::Object(Map::new()));
                    if let Value::Object(existing) = slot {
                        for (k, v) in new {
                            set_path_in_map(existing, k, v);
                        }
                    } else {
                        *slot = value.clone();
                    }
                }
                _ => {
                    obj.insert(p.to_string(), value.clone());
                }
            }
            return;
        }
        cur = obj
            .entry(p.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
    }
}

pub(crate) fn set_path_in_map(map: &mut Map<String, Value>, key: &str, v: &Value) {
    let mut tmp = Value::Object(std::mem::take(map));
    set_path(&mut tmp, key, v);
    if let Value::Object(m) = tmp {
        *map = m;
    }
}

/// `v` set at `path` of `base` in its schema types: numbers as the case schema reads them (a
/// float field gives a float), objects and lists field by field; None when the result is no
/// valid case (the caller reports that error).
pub(crate) fn typed_value(base: &Value, path: &str, v: &Value) -> Option<Value> {
    let mut c = base.clone();
    set_path(&mut c, path, v);
    let case: Case = serde_json::from_value(c).ok()?;
    let typed = serde_json::to_value(&case).ok()?;
    let pointer = format!("/{}", path.replace('.', "/"));
    Some(retype(v, typed.pointer(&pointer)))
}

/// `v` with its numbers replaced by those of `typed` at the same place.
pub(crate) fn retype(v: &Value, typed: Option<&Value>) -> Value {
    match (v, typed) {
        (Value::Number(_), Some(t @ Value::Number(_))) => t.clone(),
        (Value::Object(m), Some(Value::Object(t))) => Value::Object(
            m.iter()
                .map(|(k, x)| (k.clone(), retype(x, t.get(k))))
                .collect(),
        ),
        (Value::Array(a), Some(Value::Array(t))) if a.len() == t.len() => {
            Value::Array(a.iter().zip(t).map(|(x, y)| retype(x, Some(y))).collect())
        }
        _ => v.clone(),
    }
}

/// The values of an axis (and of its zipped axes) in their schema types.
pub(crate) fn canonical_axis(a: &mut AxisSpec, base: &Value) {
    if let Some(zip) = a.zip.as_mut() {
        for s in zip.iter_mut() {
            canonical_axis(s, base);
        }
    }
    if let (Some(path), Some(values)) = (a.path.as_ref(), a.values.as_mut()) {
        for v in values.iter_mut() {
            if let Some(c) = typed_value(base, path, v) {
                *v = c;
            }
        }
    }
}

pub(crate) fn resolve_axis(
    file: &Path,
    at: &str,
    a: &AxisSpec,
    base: &Value,
) -> Result<Axis, InputError> {
    let err = |m: String| InputError::at(file, format!("{at}: {m}"));
    if let Some(zip) = &a.zip {
        if a.path.is_some() || a.values.is_some() || a.range.is_some() || a.catalogue.is_some() {
            return Err(err(
                "an axis has either `zip` or `path` with `values`/`range`/`catalogue`, not both"
                    .into(),
            ));
        }
        if zip.is_empty() {
            return Err(err("`zip` is empty".into()));
        }
        let subs: Vec<Axis> = zip
            .iter()
            .enumerate()
            .map(|(i, s)| {
                if s.zip.is_some() {
                    Err(err("nested `zip` is not supported".into()))
                } else {
                    resolve_axis(file, &format!("{at}.zip[{i}]"), s, base)
                }
            })
            .collect::<Result<_, _>>()?;
        let n = subs[0].len();
        if let Some(bad) = subs.iter().find(|s| s.len() != n) {
            return Err(err(format!(
                "zipped axes must have equal lengths: `{}` has {} values, `{}` has {}",
                subs[0].name,
                n,
                bad.name,
                bad.len()
            )));
        }
        let name = a.name.clone().unwrap_or_else(|| {
            subs.iter()
                .map(|s| s.name.as_str())
                .collect::<Vec<_>>()
                .join("+")
        });
        let values: Vec<Vec<Value>> = (0..n)
            .map(|l| subs.iter().map(|s| s.values[l][0].clone()).collect())
            .collect();
        let labels = match &a.labels {
            Some(l) => check_labels(file, at, l, n)?,
            None => (0..n)
                .map(|l| {
                    subs.iter()
                        .map(|s| s.labels[l].clone())
                        .collect::<Vec<_>>()
                        .join("/")
                })
                .collect(),
        };
        return Ok(Axis {
            name,
            paths: subs.iter().flat_map(|s| s.paths.clone()).collect(),
            values,
            labels,
        });
    }
    let path = a
        .path
        .clone()
        .ok_or_else(|| err("an axis needs a `path` (or a `zip` of axes)".into()))?;
    if path.is_empty() || path.split('.').any(|p| p.is_empty()) {
        return Err(err(format!("path `{path}` is not a dotted path")));
    }
    if let Some(c) = &a.catalogue {
        if a.values.is_some() || a.range.is_some() {
            return Err(err(format!(
                "axis `{path}`: give `catalogue`, `values` or `range`, one of them"
            )));
        }
        return catalogue_axis(file, at, a, &path, c, base);
    }
    let values: Vec<Value> = match (&a.values, &a.range) {
        (Some(_), Some(_)) => {
            return Err(err(format!(
                "axis `{path}`: give `values` or `range`, not both"
            )))
        }
        (None, None) => return Err(err(format!("axis `{path}`: give `values` or `range`"))),
        (Some(v), None) => v.clone(),
        (None, Some(r)) => r
            .values(&format!("axis `{path}` range"))
            .map_err(err)?
            .into_iter()
            .map(number_value)
            .collect(),
    };
    if values.is_empty() {
        return Err(err(format!("axis `{path}` has no values")));
    }
    // range values in their schema types too (a float field: 40 → 40.0)
    let values: Vec<Value> = values
        .into_iter()
        .map(|v| typed_value(base, &path, &v).unwrap_or(v))
        .collect();
    let labels = values.iter().map(value_label).collect();
    checked_axis(file, at, a, (path, values, labels), None, base)
}

/// The axis of `values` on `path` (labelled `labels` unless the spec gives its own): the path
/// must exist in the case schema, every value applied to the base must parse (an error names
/// the value by its label, and the catalogue `source` it came from).
fn checked_axis(
    file: &Path,
    at: &str,
    a: &AxisSpec,
    (path, values, labels): (String, Vec<Value>, Vec<String>),
    source: Option<&Path>,
    base: &Value,
) -> Result<Axis, InputError> {
    let err = |m: String| InputError::at(file, format!("{at}: {m}"));
    let of = source.map_or(String::new(), |s| format!(" of {}", s.display()));
    for (v, l) in values.iter().zip(&labels) {
        let mut c = base.clone();
        set_path(&mut c, &path, v);
        if let Err(e) = from_value::<Case>(file, "", c) {
            return Err(err(format!(
                "axis `{path}` = {l}{of}: {}",
                strip_file(file, &e.0)
            )));
        }
    }
    let labels = match &a.labels {
        Some(l) => check_labels(file, at, l, values.len())?,
        None => labels,
    };
    Ok(Axis {
        name: a.name.clone().unwrap_or_else(|| path.clone()),
        paths: vec![path],
        values: values.into_iter().map(|v| vec![v]).collect(),
        labels,
    })
}

pub(crate) fn strip_file(file: &Path, msg: &str) -> String {
    msg.strip_prefix(&format!("{}: ", file.display()))
        .unwrap_or(msg)
        .to_string()
}

pub(crate) fn check_labels(
    file: &Path,
    at: &str,
    l: &[String],
    n: usize,
) -> Result<Vec<String>, InputError> {
    if l.len() != n {
        return Err(InputError::at(
            file,
            format!("{at}: `labels` has {} entries for {n} values", l.len()),
        ));
    }
    Ok(l.to_vec())
}

/// An axis whose values come from a catalogue file (`AxisSpec::catalogue`): the bridges of a
/// bridge CSV on `bridge`, or the formations of a train catalogue on `vehicle`, each value
/// checked against the case schema like any other.
fn catalogue_axis(
    file: &Path,
    at: &str,
    a: &AxisSpec,
    path: &str,
    catalogue: &str,
    base: &Value,
) -> Result<Axis, InputError> {
    let err = |m: String| InputError::at(file, format!("{at}: {m}"));
    let source = file.parent().unwrap_or(Path::new(".")).join(catalogue);
    let (path, values, labels): (String, Vec<Value>, Vec<String>) = match path {
        "bridge" => {
            let rows = crate::study::catalogue::read_bridges(&source)?;
            (
                path.to_string(),
                rows.iter()
                    .map(|b| {
                        serde_json::json!({
                            "span_m": b.span_m,
                            "mass_per_length_kg_m": b.mass_per_length_kg_m,
                            "first_frequency_hz": b.first_frequency_hz,
                            "damping_ratio": b.damping_ratio,
                        })
                    })
                    .collect(),
                rows.iter().map(|b| b.id.clone()).collect(),
            )
        }
        "vehicle" | "vehicle.train" => {
            let trains = crate::study::catalogue::read_trains(&source)?;
            (
                "vehicle".to_string(),
                trains
                    .iter()
                    .map(|t| t.vehicle())
                    .collect(),
                trains.iter().map(|t| t.name.clone()).collect(),
            )
        }
        other => {
            return Err(err(format!(
                "axis `{other}`: a `catalogue` fills `bridge` (a bridge CSV) or `vehicle` (train formations), not `{other}`"
            )))
        }
    };
    if values.is_empty() {
        return Err(err(format!(
            "axis `{path}`: the catalogue {} has no entries",
            source.display()
        )));
    }
    checked_axis(file, at, a, (path, values, labels), Some(&source), base)
}
