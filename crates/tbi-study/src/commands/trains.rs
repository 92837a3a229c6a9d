//! `tbi trains`: the train library, one train's axles, and a case's train against the HSLM
//! limits (EN 1991-2 Annex E.1).

use std::io::Write;
use std::path::Path;

use crate::io::input::{load_case, InputError};

/// `tbi trains [NAME] [--json]`.
fn resolve_train(n: &str) -> anyhow::Result<tbi_solver::params::VehicleParams> {
    let known = tbi_solver::trains::names();
    if !known.iter().any(|k| k.eq_ignore_ascii_case(n)) {
        return Err(InputError(format!(
            "train `{n}` is not in the library; it has: {}",
            known.join(", ")
        ))
        .into());
    }
    let case = tbi_solver::Case {
        vehicle: tbi_solver::case::VehicleSpec {
            train: Some(n.to_string()),
            ..Default::default()
        },
        ..Default::default()
    };
    Ok(case
        .resolve()
        .map_err(|e| InputError(format!("train `{n}`: {e}")))?
        .vehicle)
}

/// The train library: per train its name, model, number of axles, length \[m\], mass \[t\]
/// and source (axles, length and mass null for HSLM-B, whose N and d the user gives).
pub fn library() -> Vec<serde_json::Value> {
    tbi_solver::trains::entries()
        .iter()
        .map(|e| {
            let (axles, length, mass) = match resolve_train(e.name) {
                Ok(v) => {
                    let (x, p) = v.static_axles();
                    (
                        serde_json::json!(x.len()),
                        serde_json::json!(v.length_m()),
                        serde_json::json!(
                            p.iter().sum::<f64>() / tbi_solver::params::GRAVITY_M_S2 / 1e3
                        ),
                    )
                }
                Err(_) => Default::default(),
            };
            serde_json::json!({"name": e.name, "model": e.kind, "axles": axles,
                "length_m": length, "mass_t": mass, "source": e.source})
        })
        .collect()
}

/// One library train: name, source, axles from the first \[m\], loads \[N\], length \[m\].
pub fn library_train(n: &str) -> anyhow::Result<serde_json::Value> {
    let v = resolve_train(n)?;
    let e = tbi_solver::trains::entries()
        .into_iter()
        .find(|e| e.name.eq_ignore_ascii_case(n))
        .expect("resolved, so in the library");
    let (x, p) = v.static_axles();
    Ok(serde_json::json!({
        "name": e.name, "source": e.source, "axles_m": x, "loads_n": p,
        "length_m": v.length_m(),
    }))
}

pub fn trains(name: Option<&str>, json: bool) -> anyhow::Result<u8> {
    let mut o = std::io::stdout().lock();
    match name {
        None => {
            let lib = library();
            // columns as wide as their longest entry
            let width = |k: &str, head: &str| {
                lib.iter()
                    .map(|e| e[k].as_str().unwrap_or("").chars().count())
                    .chain([head.len()])
                    .max()
                    .unwrap_or(0)
            };
            let (wn, wm) = (width("name", "name"), width("model", "model"));
            writeln!(
                o,
                "{:<wn$} {:<wm$} {:>6} {:>10} {:>10}  source",
                "name", "model", "axles", "length_m", "mass_t"
            )?;
            for e in lib {
                let s = |k: &str| e[k].as_str().unwrap_or("").to_string();
                match (
                    e["axles"].as_u64(),
                    e["length_m"].as_f64(),
                    e["mass_t"].as_f64(),
                ) {
                    (Some(n), Some(l), Some(m)) => writeln!(
                        o,
                        "{:<wn$} {:<wm$} {:>6} {:>10.3} {:>10.1}  {}",
                        s("name"),
                        s("model"),
                        n,
                        l,
                        m,
                        s("source")
                    )?,
                    // (HSLM-B has no axles until its N and d are given)
                    _ => writeln!(
                        o,
                        "{:<wn$} {:<wm$} {:>6} {:>10} {:>10}  {}",
                        s("name"),
                        s("model"),
                        "N",
                        "(N-1) d",
                        "–",
                        s("source")
                    )?,
                }
            }
        }
        Some(n) => {
            let doc = library_train(n)?;
            if json {
                writeln!(o, "{}", serde_json::to_string_pretty(&doc)?)?;
            } else {
                let e = tbi_solver::trains::entries()
                    .into_iter()
                    .find(|e| e.name.eq_ignore_ascii_case(n))
                    .expect("resolved, so in the library");
                writeln!(o, "{} — {} ({})", e.name, e.kind, e.source)?;
                writeln!(o, "{:>4} {:>10} {:>10}", "axle", "x_m", "load_kN")?;
                let x = doc["axles_m"].as_array().cloned().unwrap_or_default();
                let p = doc["loads_n"].as_array().cloned().unwrap_or_default();
                for (k, (x, p)) in x.iter().zip(&p).enumerate() {
                    let (x, p) = (
                        x.as_f64().unwrap_or(f64::NAN),
                        p.as_f64().unwrap_or(f64::NAN),
                    );
                    writeln!(o, "{:>4} {:>10.4} {:>10.2}", k + 1, x, p / 1e3)?;
                }
            }
        }
    }
    Ok(0)
}

/// `tbi trains --check CASE.json`: the case's train against EN 1991-2 Annex E.1.
pub fn trains_check(case: &Path) -> anyhow::Result<u8> {
    let c = load_case(Some(&case.to_path_buf()))?;
    let p = c.resolve().map_err(|e| InputError::at(case, e))?;
    let checks = tbi_solver::en1991::annex_e_checks(&p.vehicle);
    let mut o = std::io::stdout().lock();
    writeln!(
        o,
        "{:<52} {:>16} {:>14}  covered by HSLM",
        "EN 1991-2 Annex E.1 limit", "limit", "train"
    )?;
    for k in &checks {
        writeln!(
            o,
            "{:<52} {:>16} {:>14}  {}",
            k.name,
            k.limit,
            k.value
                .map_or("–".to_string(), |v| format!("{v:.3} {}", k.unit)),
            match k.covered {
                Some(true) => "yes",
                Some(false) => "NO",
                None => "not determined",
            }
        )?;
    }
    let outside = checks.iter().filter(|k| k.covered == Some(false)).count();
    writeln!(
        o,
        "{}",
        if outside == 0 {
            "HSLM covers this train wherever its model tells (EN 1991-2 §6.4.6.1.1(6))".to_string()
        } else {
            format!("{outside} limit(s) exceeded: HSLM does not cover this train; analyse it as a real train (EN 1991-2 §6.4.6.1.1(6))")
        }
    )?;
    Ok(if outside == 0 { 0 } else { 1 })
}
