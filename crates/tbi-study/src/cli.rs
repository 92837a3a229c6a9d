//! The `tbi` command line (clap derive). Results go to files, progress and diagnostics to
//! stderr. Exit codes: 0 ok, 1 some jobs or checks failed, 2 bad input or I/O.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};

use crate::input::{load_case, InputError};
use crate::output::{print_summary, write_atomic, write_history_csv, write_json_atomic};

/// tbi — train–bridge dynamic interaction studies.
#[derive(Debug, Parser)]
#[command(name = "tbi", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one case (one train, one speed, one bridge, one track).
    Simulate {
        /// Case file (JSON; every field optional, defaults = the paper's case). `-` reads stdin.
        case: Option<PathBuf>,
        /// Output folder for summary.json and history.csv; `-` prints summary.json to stdout.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override the case's speed [m/s].
        #[arg(long, value_name = "M_PER_S")]
        speed: Option<f64>,
    },
    /// Run the built-in reference problems and print tbi against the references.
    Validate {
        /// Print the table as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Run the CLI; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            if let Some(input) = e.downcast_ref::<InputError>() {
                eprintln!("error: {input}");
            } else {
                eprintln!("error: {e:#}");
            }
            2
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<i32> {
    match cli.command {
        Command::Simulate { case, out, speed } => simulate(case, out, speed),
        Command::Validate { json } => validate(json),
    }
}

fn simulate(case: Option<PathBuf>, out: Option<PathBuf>, speed: Option<f64>) -> anyhow::Result<i32> {
    let mut c = load_case(case.as_ref())?;
    if let Some(v) = speed {
        c.speed_m_s = v;
        let file = case.clone().unwrap_or_else(|| PathBuf::from("--speed"));
        c.validate().map_err(|e| InputError::at(&file, e))?;
    }
    let want_history = matches!(&out, Some(d) if d.as_os_str() != "-");
    let outcome = match tbi_solver::simulate(&c, want_history) {
        Ok(o) => o,
        Err(tbi_solver::SolveError::Param(e)) => {
            return Err(InputError(format!("{}: {e}", case.map(|p| p.display().to_string()).unwrap_or_default())).into())
        }
        Err(e) => {
            eprintln!("error: solve failed: {e}");
            return Ok(1);
        }
    };
    match out {
        Some(dir) if dir.as_os_str() == "-" => {
            let text = serde_json::to_string_pretty(&outcome.summary)?;
            println!("{text}");
        }
        Some(dir) => {
            std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
            write_json_atomic(&dir.join("summary.json"), &outcome.summary)?;
            if let Some(h) = &outcome.history {
                let mut buf = Vec::new();
                write_history_csv(&mut buf, h)?;
                write_atomic(&dir.join("history.csv"), &buf)?;
            }
            let mut so = std::io::stdout().lock();
            print_summary(&outcome.summary, &mut so)?;
            writeln!(so, "wrote {}/summary.json and history.csv", dir.display())?;
        }
        None => print_summary(&outcome.summary, &mut std::io::stdout().lock())?,
    }
    Ok(0)
}

fn validate(json: bool) -> anyhow::Result<i32> {
    let checks = tbi_solver::validation::run_all();
    let failed = checks.iter().filter(|c| !c.pass).count();
    if json {
        println!("{}", serde_json::to_string_pretty(&checks)?);
    } else {
        let mut o = std::io::stdout().lock();
        writeln!(o, "{:<72} {:>14} {:>14} {:>10} {:>9}  result", "check", "tbi", "reference", "error", "tol")?;
        for c in &checks {
            writeln!(
                o,
                "{:<72} {:>14.6e} {:>14.6e} {:>10.2e} {:>9.1e}  {}",
                c.name,
                c.value,
                c.reference,
                c.error,
                c.tolerance,
                if c.pass { "ok" } else { "FAIL" }
            )?;
        }
        writeln!(o, "{} checks, {} failed", checks.len(), failed)?;
    }
    Ok(if failed == 0 { 0 } else { 1 })
}
