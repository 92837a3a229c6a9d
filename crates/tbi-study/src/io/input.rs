//! Reading user files with errors that name the file, the field, the value and the range.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use tbi_solver::Case;

/// Bad user input (exit code 2). The message is complete and ready to print.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

impl InputError {
    pub fn at(file: &Path, msg: impl std::fmt::Display) -> Self {
        InputError(format!("{}: {msg}", file.display()))
    }
}

/// Read a file, or standard input for `-`.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    if path.as_os_str() == "-" {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
            .map_err(|e| InputError::at(path, format!("cannot read standard input: {e}")))?;
        return Ok(s);
    }
    std::fs::read_to_string(path).map_err(|e| InputError::at(path, format!("cannot read: {e}")))
}

/// What a JSON value is, in words (for "must be an object, got …").
fn kind_of(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

/// The error for a case or study that is not a JSON object. serde reads a struct from an array
/// of its fields in order, so `[60, {"span_m": 20}]` would otherwise be a case at 60 m/s.
fn not_an_object(file: &Path, what: &str, v: &serde_json::Value) -> InputError {
    InputError::at(
        file,
        format!(
            "{what}must be a JSON object ({{\"field\": value, …}}), got {}",
            kind_of(v)
        ),
    )
}

/// Deserialize JSON text into the struct `T`, naming the path of a wrong field; the text must
/// be a JSON object.
pub fn parse_json<T: DeserializeOwned>(file: &Path, text: &str) -> Result<T, InputError> {
    let head = text.trim_start().chars().next();
    if head.is_some() && head != Some('{') {
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(text) {
            return Err(not_an_object(file, "", &v));
        }
    }
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path.is_empty() || path == "." || path == "?" {
            InputError::at(file, format!("{inner}"))
        } else {
            InputError::at(file, format!("field `{path}`: {inner}"))
        }
    })
}

/// Deserialize a JSON value into the struct `T`, naming the path of a wrong field; the value
/// must be a JSON object.
pub fn from_value<T: DeserializeOwned>(
    file: &Path,
    what: &str,
    value: serde_json::Value,
) -> Result<T, InputError> {
    if !value.is_object() {
        return Err(not_an_object(file, what, &value));
    }
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path.is_empty() || path == "." || path == "?" {
            InputError::at(file, format!("{what}{inner}"))
        } else {
            InputError::at(file, format!("{what}field `{path}`: {inner}"))
        }
    })
}

/// Load a case file (`None`: the paper's default case). Its parameters are checked when the
/// caller resolves it.
pub fn load_case(path: Option<&PathBuf>) -> Result<Case, InputError> {
    let Some(path) = path else {
        return Ok(Case::default());
    };
    let text = read_text(path)?;
    if let Ok(serde_json::Value::Object(m)) = serde_json::from_str::<serde_json::Value>(&text) {
        let study_keys = ["grid", "base", "samples", "keep_history"];
        if study_keys.iter().any(|k| m.contains_key(*k)) {
            return Err(InputError::at(
                path,
                "this is a study file (it has `grid`, `base` or `samples`), not a case; run it with `tbi run FILE --out DIR` (or `tbi plan FILE`)",
            ));
        }
    }
    let mut case: Case = parse_json(path, &text)?;
    let dir = if path.as_os_str() == "-" {
        PathBuf::from(".")
    } else {
        path.parent().map(Path::to_path_buf).unwrap_or_default()
    };
    read_profile_file(&mut case, &dir, path)?;
    Ok(case)
}

/// Read `track.profile_file` (relative to `dir`, the folder of the case or study file `from`)
/// into `track.profile`: a CSV file with a header naming the columns `x_m` (position) and `z_m`
/// (level, positive downward), one point per row. Errors name the file, the row and the column.
pub fn read_profile_file(case: &mut Case, dir: &Path, from: &Path) -> Result<(), InputError> {
    let Some(name) = case.track.profile_file.clone() else {
        return Ok(());
    };
    let file = dir.join(&name);
    if let Some(inline) = &case.track.profile {
        // already read (a study's header holds the numbers next to the name): the file, where
        // it can still be read, must hold the same numbers; a folder moved away from its record
        // keeps what it was run with
        if !file.exists() {
            return Ok(());
        }
        let mut again = case.clone();
        again.track.profile = None;
        read_profile_file(&mut again, dir, from)?;
        if again.track.profile.as_ref() != Some(inline) {
            return Err(InputError::at(
                from,
                format!(
                    "field `track.profile_file` ({}) differs from the `track.profile` next to it \
                     (the file changed after the study was run, or both were given): give one",
                    file.display()
                ),
            ));
        }
        return Ok(());
    }
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(&file)
        .map_err(|e| {
            InputError::at(
                from,
                format!("track.profile_file {}: cannot read: {e}", file.display()),
            )
        })?;
    let at = |m: String| InputError::at(&file, m);
    let headers = rd
        .headers()
        .map_err(|e| at(format!("cannot read the header: {e}")))?
        .clone();
    let col = |h: &str| {
        headers.iter().position(|c| c == h).ok_or_else(|| {
            at(format!(
                "no column `{h}` in the header ({}): a measured level has the columns x_m \
                 (position, m) and z_m (level, m, positive downward)",
                headers.iter().collect::<Vec<_>>().join(", ")
            ))
        })
    };
    let (cx, cz) = (col("x_m")?, col("z_m")?);
    let (mut x, mut z) = (Vec::new(), Vec::new());
    for (i, rec) in rd.records().enumerate() {
        let row = i + 2;
        let rec = rec.map_err(|e| at(format!("row {row}: {e}")))?;
        let get = |c: usize, name: &str| -> Result<f64, InputError> {
            let t = rec.get(c).unwrap_or("");
            let v: f64 = t
                .parse()
                .map_err(|_| at(format!("row {row}, column {name}: `{t}` is not a number")))?;
            if !v.is_finite() {
                return Err(at(format!("row {row}, column {name}: {t} is not finite")));
            }
            Ok(v)
        };
        let (xi, zi) = (get(cx, "x_m")?, get(cz, "z_m")?);
        if let Some(&prev) = x.last() {
            if xi <= prev {
                return Err(at(format!(
                    "row {row}, column x_m: {xi} after {prev}: positions must increase"
                )));
            }
        }
        x.push(xi);
        z.push(zi);
    }
    case.track.profile = Some(tbi_solver::case::MeasuredProfileSpec { x_m: x, z_m: z });
    Ok(())
}
