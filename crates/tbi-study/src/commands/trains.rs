//! `tbi trains`: the train library, one train's axles, and a case's train against the HSLM
//! limits (EN 1991-2 Annex E.1).

use std::io::Write;
use std::path::Path;

use crate::io::input::{load_case, InputError};

/// A library train by name (any case), resolved; an unknown name names the library.
pub(super) fn resolve_train(n: &str) -> anyhow::Result<tbi_solver::params::VehicleParams> {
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

/// The wavelengths of a printed signature: 4 to 30 m every 0.25 m.
fn signature_wavelengths() -> Vec<f64> {
    (0..=104).map(|i| 4.0 + 0.25 * i as f64).collect()
}

/// `tbi trains NAME --signature`: the train's signature G(λ), undamped and damped, and with a
/// bridge the DER estimate of its largest mid-span acceleration and the speed of it.
pub fn trains_signature(
    name: &str,
    json: bool,
    damping_ratio: Option<f64>,
    plot: Option<&Path>,
    bridge: Option<&std::path::PathBuf>,
    line_speed_km_h: f64,
) -> anyhow::Result<u8> {
    use tbi_solver::signature::{signature_n, DerSpan};
    let v = resolve_train(name)?;
    let (x, p) = v.static_axles();
    let axles: Vec<(f64, f64)> = x.into_iter().zip(p).collect();
    let der = match bridge {
        None => None,
        Some(path) => {
            let case = load_case(Some(path))?;
            let params = case
                .resolve()
                .map_err(|e| InputError(format!("{}: {e}", path.display())))?;
            let br = tbi_solver::bridge::Bridge::new(&params.bridge);
            if !(br.is_single_span() && br.has_sine_modes()) {
                return Err(InputError(format!(
                    "{}: bridge: the DER estimate is for one simply supported span; this bridge \
                     has {} spans",
                    path.display(),
                    br.spans.len()
                ))
                .into());
            }
            if !(line_speed_km_h.is_finite() && line_speed_km_h > 40.0 * 3.6 / 1.2) {
                return Err(InputError(format!(
                    "--line-speed-km-h: {line_speed_km_h} km/h; accepted: above 120 km/h (the \
                     speeds run from 40 m/s to 1.2 × the line speed)"
                ))
                .into());
            }
            let sp = &br.spans[0];
            Some(DerSpan {
                span_m: sp.length_m,
                mass_per_length_kg_m: sp.mass_per_length_kg_m,
                first_frequency_hz: br.first_frequency_hz(),
                damping_ratio: br.xi[0],
            })
        }
    };
    let zeta = damping_ratio
        .or(der.map(|d| d.damping_ratio))
        .unwrap_or(0.01);
    if !(zeta.is_finite() && (0.0..1.0).contains(&zeta)) {
        return Err(InputError(format!("--damping-ratio: {zeta}; accepted: in [0, 1)")).into());
    }
    let lambdas = signature_wavelengths();
    let g0: Vec<f64> = lambdas
        .iter()
        .map(|&l| signature_n(&axles, l, 0.0))
        .collect();
    let gz: Vec<f64> = lambdas
        .iter()
        .map(|&l| signature_n(&axles, l, zeta))
        .collect();
    let estimate = der.map(|d| {
        let v_max = 1.2 * line_speed_km_h / 3.6;
        let n = ((v_max - 40.0) / 0.5).floor() as usize;
        let speeds: Vec<f64> = (0..=n).map(|i| 40.0 + 0.5 * i as f64).collect();
        let span = DerSpan {
            damping_ratio: zeta,
            ..d
        };
        (span, span.max_acceleration(&axles, &speeds), v_max)
    });
    if let Some(path) = plot {
        let series = [
            crate::report::plot::Series {
                name: "undamped".into(),
                x: lambdas.clone(),
                y: g0.iter().map(|g| g / 1e3).collect(),
                lo: None,
                hi: None,
            },
            crate::report::plot::Series {
                name: format!("ζ = {zeta}"),
                x: lambdas.clone(),
                y: gz.iter().map(|g| g / 1e3).collect(),
                lo: None,
                hi: None,
            },
        ];
        let svg = crate::report::plot::plot_svg(
            &format!("{name}: signature (DER)"),
            "wavelength λ = v/f₀ [m]",
            "G(λ) [kN]",
            &series,
            &[],
            &[],
        )?;
        std::fs::write(path, svg)
            .map_err(|e| InputError(format!("{}: cannot write: {e}", path.display())))?;
    }
    let mut o = std::io::stdout().lock();
    if json {
        let mut out = serde_json::json!({
            "name": name, "damping_ratio": zeta, "wavelength_m": lambdas,
            "signature_undamped_n": g0, "signature_damped_n": gz,
        });
        if let Some((span, (a, v), v_max)) = estimate {
            out["bridge_estimate"] = serde_json::json!({
                "span_m": span.span_m, "first_frequency_hz": span.first_frequency_hz,
                "mass_per_length_kg_m": span.mass_per_length_kg_m, "damping_ratio": span.damping_ratio,
                "speeds_m_s": [40.0, v_max], "max_midspan_accel_m_s2": a, "speed_m_s": v,
            });
        }
        writeln!(o, "{}", serde_json::to_string_pretty(&out)?)?;
        return Ok(0);
    }
    writeln!(
        o,
        "{name}: signature G(λ) of the DER decomposition (ERRI D214), undamped and at ζ = {zeta}"
    )?;
    writeln!(o, "{:>8} {:>14} {:>14}", "λ [m]", "G₀ [kN]", "G_ζ [kN]")?;
    for i in (0..lambdas.len()).step_by(2) {
        writeln!(
            o,
            "{:>8.2} {:>14.1} {:>14.1}",
            lambdas[i],
            g0[i] / 1e3,
            gz[i] / 1e3
        )?;
    }
    if let Some((span, (a, v), v_max)) = estimate {
        writeln!(
            o,
            "DER estimate on the {:.2} m span (f₀ {:.3} Hz, {:.0} kg/m, ζ {}): largest mid-span \
             acceleration {a:.3} m/s² at {v:.2} m/s ({:.1} km/h), speeds 40 to {v_max:.2} m/s \
             every 0.5 m/s (first mode only; a screen, not a verification)",
            span.span_m,
            span.first_frequency_hz,
            span.mass_per_length_kg_m,
            span.damping_ratio,
            v * 3.6
        )?;
    }
    Ok(0)
}
