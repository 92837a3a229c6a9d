//! `tbi._tbi`: the native part of the Python package `tbi` (the Python layer in
//! `python/tbi/__init__.py` turns its JSON text and flat arrays into dicts, NumPy arrays and
//! DataFrames). Every function runs the same Rust code as the `tbi` binary: same numbers,
//! same files, same error messages (bad input raises `ValueError`).

use std::path::PathBuf;
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use tbi_study::input::InputError;

// A failed integration, raised with (message, kind): the Python layer turns it into
// `tbi.SolveError`, a RuntimeError with the kind (`non_finite`, `singular`, `contact_loss`,
// `no_convergence`).
pyo3::create_exception!(_tbi, SolveFailure, PyRuntimeError);

/// Bad input (a `ParamError` or `InputError` anywhere in the chain) → ValueError, else
/// RuntimeError; the message as the CLI prints it.
fn py_err(e: anyhow::Error) -> PyErr {
    let input = e.downcast_ref::<InputError>().is_some()
        || e.chain()
            .any(|c| c.downcast_ref::<tbi_solver::ParamError>().is_some());
    let msg = match e.downcast_ref::<InputError>() {
        Some(i) => i.to_string(),
        None => format!("{e:#}"),
    };
    if input {
        PyValueError::new_err(msg)
    } else {
        PyRuntimeError::new_err(msg)
    }
}

/// The resolved parameters of a case given as JSON text (`label` names it in errors) or, with
/// `text = None`, read from the file `label`.
fn params_of(text: Option<&str>, label: &str) -> anyhow::Result<tbi_solver::Params> {
    let file = PathBuf::from(label);
    let case: tbi_solver::Case = match text {
        Some(t) => {
            // a measured level's file relative to the folder of `label` (the working folder
            // for a label that names no file)
            let mut c: tbi_solver::Case = tbi_study::input::parse_json(&file, t)?;
            let dir = file
                .parent()
                .filter(|d| d.is_dir())
                .map(PathBuf::from)
                .unwrap_or_else(|| PathBuf::from("."));
            tbi_study::input::read_profile_file(&mut c, &dir, &file)?;
            c
        }
        None => tbi_study::input::load_case(Some(&file))?,
    };
    Ok(case.resolve().map_err(|e| InputError::at(&file, e))?)
}

/// simulate(text, label, history) -> (summary JSON, history columns, history data row-major)
#[pyfunction]
#[pyo3(signature = (text, label, history=false))]
fn simulate(
    py: Python<'_>,
    text: Option<String>,
    label: String,
    history: bool,
) -> PyResult<(String, Vec<String>, Vec<f64>)> {
    let params = params_of(text.as_deref(), &label).map_err(py_err)?;
    let opts = tbi_solver::Options {
        history,
        ..Default::default()
    };
    let out = py
        .detach(|| tbi_solver::simulate_with(&params, &opts))
        .map_err(|e| SolveFailure::new_err((format!("solve failed: {e}"), e.kind())))?;
    let summary =
        serde_json::to_string(&out.summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let (cols, data) = match out.history {
        Some(h) => (h.columns, h.data),
        None => (Vec::new(), Vec::new()),
    };
    Ok((summary, cols, data))
}

/// run(text, label, out, threads, progress, batch) -> exit code (0 ok, 1 jobs failed); Ctrl-C
/// stops starting batches, keeps the finished jobs and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (text, label, out, threads=None, progress=true, batch=tbi_study::runner::DEFAULT_BATCH))]
fn run(
    py: Python<'_>,
    text: Option<String>,
    label: String,
    out: PathBuf,
    threads: Option<usize>,
    progress: bool,
    batch: usize,
) -> PyResult<u8> {
    if !(1..=1024).contains(&batch) {
        return Err(PyValueError::new_err(format!(
            "batch = {batch}: the jobs integrated together must be 1 to 1024 (1 = one at a time)"
        )));
    }
    let file = PathBuf::from(&label);
    let spec: tbi_study::study::StudySpec = match &text {
        Some(t) => tbi_study::input::parse_json(&file, t),
        None => {
            tbi_study::input::read_text(&file).and_then(|t| tbi_study::input::parse_json(&file, &t))
        }
    }
    .map_err(|e| py_err(e.into()))?;
    let study = tbi_study::study::Study::from_spec(&file, spec).map_err(|e| py_err(e.into()))?;
    tbi_study::runner::use_external_interrupt();
    tbi_study::runner::clear_interrupt();
    let worker = std::thread::spawn(move || {
        tbi_study::commands::run_loaded(&study, &out, threads, !progress, batch)
    });
    let mut interrupted = None;
    while !worker.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(20)));
        if interrupted.is_none() {
            if let Err(e) = py.check_signals() {
                tbi_study::runner::request_interrupt();
                interrupted = Some(e);
            }
        }
    }
    let code = worker
        .join()
        .map_err(|_| PyRuntimeError::new_err("the study runner panicked"))?
        .map_err(py_err)?;
    match interrupted {
        Some(e) => Err(e),
        None if code == 130 => Err(PyKeyboardInterrupt::new_err(
            "interrupted: the finished jobs are kept; run again to resume",
        )),
        None => Ok(code),
    }
}

/// export_parquet(out_dir, jobs_path, summary_path): the job records and the summary of a
/// results folder as Parquet files.
#[pyfunction]
#[pyo3(signature = (dir, jobs, summary=None))]
fn export_parquet(dir: PathBuf, jobs: PathBuf, summary: Option<PathBuf>) -> PyResult<()> {
    let rd = tbi_study::results::ResultsDir::new(&dir);
    if !rd.jobs().exists() {
        return Err(PyValueError::new_err(format!(
            "{}: no jobs.jsonl (run the study first, or `tbi merge` its shards)",
            dir.display()
        )));
    }
    let counted = tbi_study::commands::counted_keys(&dir).map_err(py_err)?;
    tbi_study::export::write_jobs_parquet(&dir, &jobs, &counted).map_err(py_err)?;
    if let Some(s) = summary {
        if !rd.summary_csv().exists() {
            return Err(PyValueError::new_err(format!(
                "{}: no summary.csv (run `tbi summarize {}`)",
                dir.display(),
                dir.display()
            )));
        }
        tbi_study::export::write_summary_parquet(&dir, &s).map_err(py_err)?;
    }
    Ok(())
}

/// trains() -> JSON list of the library; train(name) -> JSON of one train.
#[pyfunction]
fn trains() -> PyResult<String> {
    serde_json::to_string(&tbi_study::commands::library())
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

#[pyfunction]
fn train(name: &str) -> PyResult<String> {
    let t = tbi_study::commands::library_train(name).map_err(py_err)?;
    Ok(t.to_string())
}

/// validate() -> JSON list of the built-in reference checks.
#[pyfunction]
fn validate(py: Python<'_>) -> PyResult<String> {
    let checks = py.detach(tbi_solver::verification::run_all);
    serde_json::to_string(&checks).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The version of the Rust crates.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _tbi(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(export_parquet, m)?)?;
    m.add_function(wrap_pyfunction!(trains, m)?)?;
    m.add_function(wrap_pyfunction!(train, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add("SolveFailure", m.py().get_type::<SolveFailure>())?;
    Ok(())
}
