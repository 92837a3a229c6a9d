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
    parse_json(path, &text)
}
