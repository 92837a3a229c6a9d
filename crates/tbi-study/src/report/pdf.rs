//! A report printed to PDF by headless Chromium (the page's print stylesheet: A4, a page per
//! section, figures and table rows kept whole, table heads repeated).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::io::input::InputError;

/// The Chromium to print with: `TBI_CHROMIUM`, else `chromium`, `chromium-browser` or
/// `google-chrome` on PATH.
pub fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TBI_CHROMIUM").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|b| std::env::split_paths(&path).map(move |d| d.join(b)))
        .find(|p| p.is_file())
}

/// Print `html` to `pdf` (written whole or not at all); an error that says what to install
/// when no Chromium is found.
pub fn print_pdf(html: &Path, pdf: &Path) -> anyhow::Result<()> {
    let chromium = find_chromium().ok_or_else(|| {
        InputError(format!(
            "{}: printing a PDF needs headless Chromium, and none was found (install Debian's `chromium` package, or set TBI_CHROMIUM to the browser's path); {} is written",
            pdf.display(),
            html.display()
        ))
    })?;
    let html = std::fs::canonicalize(html)?;
    let part = pdf.with_extension("pdf.part");
    let profile = tempfile_dir(pdf)?;
    let out = Command::new(&chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-pdf-header-footer",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--print-to-pdf={}", part.display()))
        .arg(format!("file://{}", html.display()))
        .output();
    let _ = std::fs::remove_dir_all(&profile);
    let out = out.map_err(|e| anyhow::anyhow!("cannot run {}: {e}", chromium.display()))?;
    let ok = out.status.success() && part.metadata().is_ok_and(|m| m.len() > 0);
    if !ok {
        let _ = std::fs::remove_file(&part);
        anyhow::bail!(
            "{} failed to print {} ({}): {}",
            chromium.display(),
            html.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .last()
                .unwrap_or("")
        );
    }
    std::fs::rename(&part, pdf)?;
    Ok(())
}

/// A fresh browser profile folder beside the PDF (removed after printing).
fn tempfile_dir(pdf: &Path) -> anyhow::Result<PathBuf> {
    let dir = pdf.with_extension(format!("chromium-profile-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}

/// The number of pages of a PDF (its `/Type /Page` objects).
pub fn pdf_pages(bytes: &[u8]) -> usize {
    let text = String::from_utf8_lossy(bytes);
    text.matches("/Type /Page").count() - text.matches("/Type /Pages").count()
}
