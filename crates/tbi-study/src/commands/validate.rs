//! `tbi validate`: the built-in validation suite as a table or JSON.

use std::io::Write;

pub fn validate(json: bool) -> anyhow::Result<u8> {
    let checks = tbi_solver::verification::run_all();
    let failed = checks.iter().filter(|c| !c.pass).count();
    let mut o = std::io::stdout().lock();
    if json {
        writeln!(o, "{}", serde_json::to_string_pretty(&checks)?)?;
    } else {
        writeln!(
            o,
            "{:<72} {:>14} {:>14} {:>10} {:>9}  result",
            "check", "tbi", "reference", "error", "tol"
        )?;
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
        writeln!(
            o,
            "validate: {} passed, {} failed",
            checks.len() - failed,
            failed
        )?;
    }
    Ok(if failed == 0 { 0 } else { 1 })
}
