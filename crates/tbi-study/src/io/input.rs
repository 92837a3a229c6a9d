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

/// Deserialize JSON text into `T`, naming the path of a wrong field.
pub fn parse_json<T: DeserializeOwned>(file: &Path, text: &str) -> Result<T, InputError> {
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

/// Deserialize a JSON value into `T`, naming the path of a wrong field.
pub fn from_value<T: DeserializeOwned>(
    file: &Path,
    what: &str,
    value: serde_json::Value,
) -> Result<T, InputError> {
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
