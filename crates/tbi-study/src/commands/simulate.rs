//! `tbi simulate`: one case, its summary (and history) to a folder or stdout.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;

use crate::files::results::CaseDir;
use crate::io::input::{load_case, InputError};
use crate::io::output::{print_summary, write_atomic, write_history_csv, write_json_atomic};

pub fn simulate(
    case: Option<PathBuf>,
    out: Option<PathBuf>,
    speed: Option<f64>,
) -> anyhow::Result<u8> {
    let mut c = load_case(case.as_ref())?;
    let file = case
        .clone()
        .unwrap_or_else(|| PathBuf::from("(default case)"));
    if let Some(v) = speed {
        c.speed_m_s = Some(v);
    }
    let params = c.resolve().map_err(|e| {
        let at = if speed.is_some() && e.field() == "speed_m_s" {
            PathBuf::from("--speed")
        } else {
            file.clone()
        };
        InputError::at(&at, e)
    })?;
    let to_dir = out.as_ref().filter(|d| d.as_os_str() != "-");
    let opts = tbi_solver::Options {
        history: to_dir.is_some(),
        ..Default::default()
    };
    let outcome = match tbi_solver::simulate_with(&params, &opts) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: solve failed: {e}");
            return Ok(1);
        }
    };
    let mut so = std::io::stdout().lock();
    match (&out, to_dir) {
        (_, Some(dir)) => {
            let cd = CaseDir::new(dir);
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            write_json_atomic(&cd.summary_json(), &outcome.summary)?;
            if let Some(h) = &outcome.history {
                let mut buf = Vec::new();
                write_history_csv(&mut buf, h)?;
                write_atomic(&cd.history_csv(), &buf)?;
            }
            print_summary(&outcome.summary, &mut so)?;
            writeln!(
                so,
                "wrote {} and {}",
                cd.summary_json().display(),
                cd.history_csv().display()
            )?;
        }
        (Some(_), None) => {
            let text = serde_json::to_string_pretty(&outcome.summary)?;
            writeln!(so, "{text}")?;
        }
        (None, None) => print_summary(&outcome.summary, &mut so)?,
    }
    Ok(0)
}
