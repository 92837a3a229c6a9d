//! The report assembled: the document built from the figures and tables, and written to `report.html` and `report.md`.

use std::path::Path;

use anyhow::Context;

use crate::analysis::stats::StudySummary;
use crate::files::results::ResultsDir;
use crate::io::output::write_atomic;
use crate::report::doc::{Document, Inline};
use crate::study::Study;

use super::*;

/// Build the report of a study as a document (its figures with their SVG; nothing written).
pub fn build_report(
    study: &Study,
    summary: &StudySummary,
    dir: &ResultsDir,
    records: &[&Path],
) -> anyhow::Result<Document> {
    let lay = layout(study);
    let xname = lay
        .x_axis
        .map(|a| study.axes[a].name.clone())
        .unwrap_or_else(|| "grid point".into());
    let xlabel = x_label(&xname);
    let vcr = critical_speeds(study);
    let vlines: Vec<(f64, String)> = if xname == "speed_m_s" {
        vcr.iter()
            .enumerate()
            .map(|(k, v)| (*v, format!("v_cr,{} = {:.1}", k + 1, v)))
            .collect()
    } else {
        vec![]
    };
    let mut doc = Document::new(study.spec.name.clone());
    if !study.spec.description.is_empty() {
        doc.text(study.spec.description.clone());
    }
    doc.text(format!(
        "tbi {} · study hash {} · {} grid points · {} jobs: {} ok, {} failed, {} missing · seed {} · samples per sampled grid point: {}",
        env!("CARGO_PKG_VERSION"),
        &summary.study_hash[..16],
        summary.points.len(),
        summary.jobs,
        summary.jobs_ok,
        summary.jobs_failed,
        summary.jobs_missing,
        study.spec.seed,
        study.spec.samples
    ));
    if !study.spec.assumptions.is_empty() {
        doc.heading("Assumptions");
        doc.list(study.spec.assumptions.clone());
    }
    if !vcr.is_empty() {
        let v: Vec<String> = vcr.iter().map(|v| format!("{v:.2}")).collect();
        doc.paragraph(vec![
            Inline::Text("Critical speeds v".into()),
            Inline::Sub("cr,k".into()),
            Inline::Text(" = d·f".into()),
            Inline::Sub("1".into()),
            Inline::Text(format!("/k (k = 1…4): {} m/s.", v.join(", "))),
        ]);
    }
    // a band only where a grid point has more than one sample to spread
    if summary.points.iter().any(|p| p.n_ok > 1) {
        doc.text("Plots show the mean over the Monte Carlo samples with the p05–p95 band; comfort limits dashed.");
    } else {
        doc.text("Plots show the one passage of each grid point (no Monte Carlo samples, so no band); comfort limits dashed.");
    }

    let mut figures = metric_figures(study, summary, &lay, &xlabel, &vlines)?;
    figures.extend(span_daf_figure(study, &lay, records, &xlabel, &vlines)?);
    figures.extend(effect_figures(study, summary, &lay, &xname)?);
    figures.extend(history_figures(study, dir)?);
    figures.extend(sobol_figures(study, summary)?);
    for (title, stem, svg) in figures {
        doc.figure(title, dir.plot_relative(&stem), svg);
    }

    for t in [
        table_peaks(study, summary, &lay, &xname),
        table_comfort(study, summary, &lay, &xname),
        table_convergence(study, summary, &lay, records)?,
        table_envelope(study, summary),
        table_adaptive(study, summary),
        table_characteristic(study, summary),
        table_spearman(study, summary),
        table_sobol(study, summary),
        // every grid point, up to a size a reader scrolls through (summary.csv has them all)
        (summary.points.len() <= MAX_POINTS_TABLE).then(|| table_points(study, summary)),
    ]
    .into_iter()
    .flatten()
    {
        doc.table(t);
    }
    Ok(doc)
}

/// Write report.html, report.md and plots/*.svg into `dir`.
pub fn write_report(
    study: &Study,
    summary: &StudySummary,
    dir: &ResultsDir,
    records: &[&Path],
) -> anyhow::Result<()> {
    let doc = build_report(study, summary, dir, records)?;
    let plots_dir = dir.plots();
    std::fs::create_dir_all(&plots_dir)
        .with_context(|| format!("cannot create {}", plots_dir.display()))?;
    for b in &doc.blocks {
        if let doc::Block::Figure { file, svg, .. } = b {
            write_atomic(&dir.root().join(file), svg.as_bytes())?;
        }
    }
    write_atomic(&dir.report_md(), doc::to_markdown(&doc).as_bytes())?;
    write_atomic(&dir.report_html(), doc::to_xhtml(&doc).as_bytes())?;
    Ok(())
}
