//! Writing results: JSON summaries and CSV histories.

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use tbi_solver::{History, Summary};

/// Write `value` as pretty JSON to `path` atomically (temp file, then rename).
pub fn write_json_atomic<T: serde::Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)? + "\n";
    write_atomic(path, text.as_bytes())
}

/// Write bytes to `path` atomically (temp file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp{}",
        path.extension().and_then(|e| e.to_str()).unwrap_or(""),
        std::process::id()
    ));
    {
        let mut f = std::fs::File::create(&tmp)
            .with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(bytes)
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        f.sync_all().ok();
    }
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// Write a history as CSV.
pub fn write_history_csv<W: Write>(out: W, h: &History) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(&h.columns)?;
    let mut row: Vec<String> = Vec::with_capacity(h.columns.len());
    for r in h.data.chunks(h.columns.len()) {
        row.clear();
        row.extend(r.iter().map(|x| format!("{x:e}")));
        w.write_record(&row)?;
    }
    w.flush()?;
    Ok(())
}

/// A human-readable summary.
pub fn print_summary(s: &Summary, out: &mut impl Write) -> std::io::Result<()> {
    writeln!(out, "DAF                               {:.4}", s.daf)?;
    writeln!(
        out,
        "max mid-span deflection           {:.4} mm (t = {:.3} s)",
        s.max_midspan_deflection_m * 1e3,
        s.time_of_max_deflection_s
    )?;
    writeln!(
        out,
        "static mid-span deflection        {:.4} mm",
        s.static_midspan_deflection_m * 1e3
    )?;
    writeln!(
        out,
        "max mid-span acceleration         {:.4} m/s2",
        s.max_midspan_accel_m_s2
    )?;
    writeln!(
        out,
        "max deck acceleration (<= {:.1} Hz) {:.4} m/s2 (all modes {:.4})",
        s.deck_accel_cutoff_hz, s.max_deck_accel_en1990_m_s2, s.max_deck_accel_m_s2
    )?;
    if s.cars.is_empty() {
        // moving forces and moving masses carry no car body
        writeln!(
            out,
            "max car-body acceleration         n/a (no car body in this vehicle model)"
        )?;
        writeln!(out, "max car-body pitch acceleration   n/a")?;
    } else {
        writeln!(
            out,
            "max car-body acceleration         {:.4} m/s2",
            s.max_car_body_accel_m_s2
        )?;
        writeln!(
            out,
            "max car-body pitch acceleration   {:.4} rad/s2",
            s.max_car_body_pitch_accel_rad_s2
        )?;
    }
    writeln!(
        out,
        "contact force min / max           {:.1} / {:.1} kN{}",
        s.min_contact_force_n / 1e3,
        s.max_contact_force_n / 1e3,
        if s.contact_loss { "  CONTACT LOSS" } else { "" }
    )?;
    if let Some(t) = &s.track {
        writeln!(
            out,
            "rail deflection under a wheel     {:.3} mm",
            t.max_rail_deflection_m * 1e3
        )?;
        writeln!(
            out,
            "rail-seat / ballast force (max)   {:.1} / {:.1} kN",
            t.max_rail_seat_force_n / 1e3,
            t.max_ballast_force_n / 1e3
        )?;
    }
    if let Some(rs) = &s.running_safety {
        writeln!(
            out,
            "wheel unloading dQ/Q0 (max)       {:.3}",
            rs.max_wheel_unloading_ratio
        )?;
        writeln!(
            out,
            "off the rail: longest / total     {:.4} / {:.4} s{}",
            rs.longest_contact_loss_s,
            rs.total_contact_loss_s,
            if rs.wheels_losing_contact.is_empty() {
                String::new()
            } else {
                format!(
                    " (wheels {})",
                    rs.wheels_losing_contact
                        .iter()
                        .map(|w| w.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        )?;
    }
    writeln!(
        out,
        "first bridge frequency            {:.3} Hz",
        s.first_frequency_hz
    )?;
    if !s.critical_speeds_m_s.is_empty() {
        let v: Vec<String> = s
            .critical_speeds_m_s
            .iter()
            .map(|v| format!("{v:.2}"))
            .collect();
        writeln!(
            out,
            "critical speeds d*f1/k (k=1..4)   {} m/s",
            v.join(", ")
        )?;
    }
    if s.spans.len() > 1 {
        print_spans(s, out)?;
    }
    writeln!(out, "time steps                        {}", s.steps)?;
    Ok(())
}

/// The per-span lines of a bridge of several spans, and which span governs each peak.
fn print_spans(s: &Summary, out: &mut impl Write) -> std::io::Result<()> {
    writeln!(
        out,
        "{:<5} {:>9} {:>9} {:>8} {:>12} {:>14}",
        "span", "start_m", "length_m", "DAF", "defl_mm", "deck_acc_m_s2"
    )?;
    for (k, sp) in s.spans.iter().enumerate() {
        writeln!(
            out,
            "{:<5} {:>9.2} {:>9.2} {:>8.4} {:>12.4} {:>14.4}",
            k + 1,
            sp.start_m,
            sp.length_m,
            sp.daf,
            sp.max_midspan_deflection_m * 1e3,
            sp.max_deck_accel_en1990_m_s2
        )?;
    }
    // the spans the recorder chose for the top-level peaks (1-based)
    writeln!(
        out,
        "governing span                    DAF: span {}, deflection: span {}, deck acceleration: span {}",
        s.span_of_max_daf,
        s.span_of_max_midspan_deflection,
        s.span_of_max_deck_accel_en1990
    )
}
