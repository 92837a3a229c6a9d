//! The report in a real browser: headless Chromium renders `report.html` with no console
//! error and every figure drawn with a non-zero size. Needs Chromium: the test is ignored by a
//! plain `cargo test`; `scripts/browser-test.sh` (called by `make test`) installs Debian's
//! chromium when missing and runs it with `--ignored`, or reports it SKIPPED.

use std::path::Path;
use std::process::Command as StdCommand;

use serde_json::{json, Value};

use crate::common;
use common::run_study;

/// Run Chromium headless on `page` and return the DOM after its scripts ran.
fn dump_dom(chromium: &str, page: &Path, profile: &Path) -> (String, String) {
    let out = StdCommand::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1200,900",
            "--virtual-time-budget=3000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs");
    (
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
#[ignore = "needs Chromium: scripts/browser-test.sh (make test) runs it"]
fn the_report_renders_in_a_headless_browser_without_errors() {
    let chromium = std::env::var("TBI_CHROMIUM").expect("TBI_CHROMIUM: the chromium binary");
    let tmp = tempfile::tempdir().unwrap();
    // speeds × (smooth, rough) with samples, a kept history: every kind of figure and table
    let s = json!({
        "name": "browser check", "seed": 3, "samples": 3,
        "assumptions": ["a <tag> & an ampersand"],
        "base": {"vehicle": {"cars": 2}, "bridge": {"modes": 8}, "solver": {"dt_s": 1e-3}},
        "grid": [{"path": "speed_m_s", "values": [20.0, 40.0, 60.0, 80.0]},
                 {"path": "track.random", "values": [null, {"class": 4}], "labels": ["smooth", "FRA class 4"]}],
        "keep_history": [{"speed_m_s": 80.0, "sample": 0}]
    });
    let out = tmp.path().join("out");
    run_study(tmp.path(), "s.json", &s, &out).success();
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    let figures = report.matches("<figure>").count();
    assert!(figures >= 8, "{figures} figures");
    // the same page with a probe that records errors and the size of every figure's SVG
    // (no `<` or `&` in the script: it parses the same as HTML and as XHTML)
    let probe = r#"<script>
var tbiErrors = [];
window.addEventListener('error', function (e) { tbiErrors.push(String(e.message)); });
var oe = console.error; console.error = function () { tbiErrors.push(Array.from(arguments).join(' ')); oe.apply(console, arguments); };
window.addEventListener('load', function () {
  var sizes = Array.from(document.querySelectorAll('figure svg')).map(function (s) {
    var r = s.getBoundingClientRect(); return [r.width, r.height]; });
  var pre = document.createElementNS('http://www.w3.org/1999/xhtml', 'pre');
  pre.setAttribute('id', 'tbi-check');
  pre.textContent = JSON.stringify({errors: tbiErrors, sizes: sizes});
  document.body.appendChild(pre);
});
</script>"#;
    let page = out.join("check.html");
    std::fs::write(
        &page,
        report.replacen("<body>", &format!("<body>\n{probe}"), 1),
    )
    .unwrap();
    let (dom, log) = dump_dom(&chromium, &page, &tmp.path().join("profile"));
    assert!(
        !dom.contains("parsererror"),
        "the XHTML does not parse:\n{dom}"
    );
    let start = dom.find("<pre id=\"tbi-check\">").expect("the probe ran") + 20;
    let end = start + dom[start..].find("</pre>").unwrap();
    let check: Value = serde_json::from_str(&dom[start..end].replace("&quot;", "\"")).unwrap();
    assert_eq!(check["errors"], json!([]), "console errors; log:\n{log}");
    let sizes = check["sizes"].as_array().unwrap();
    assert_eq!(sizes.len(), figures, "every figure has an SVG");
    for (i, wh) in sizes.iter().enumerate() {
        let (w, h) = (wh[0].as_f64().unwrap(), wh[1].as_f64().unwrap());
        assert!(w > 100.0 && h > 50.0, "figure {i}: {w} x {h} px");
    }
    for line in log.lines().filter(|l| l.contains(":CONSOLE")) {
        assert!(!line.to_lowercase().contains("error"), "console: {line}");
    }
    // printed: the print rules are in the page, tables carry their head for repetition, and
    // Chromium's A4 PDF has at least a page per two figures (each capped at 120 mm, kept whole)
    for rule in [
        "figure,tr{page-break-inside:avoid;break-inside:avoid}",
        "thead{display:table-header-group}",
        "figure+h2{page-break-before:always;break-before:page}",
    ] {
        assert!(report.contains(rule), "no print rule {rule}");
    }
    assert_eq!(
        report.matches("<table>").count(),
        report.matches("<thead>").count()
    );
    common::tbi()
        .env("TBI_CHROMIUM", &chromium)
        .args(["report", out.to_str().unwrap(), "--pdf"])
        .assert()
        .success();
    let pdf = std::fs::read(out.join("report.pdf")).unwrap();
    assert!(pdf.starts_with(b"%PDF"));
    let pages = tbi_study::report::pdf_pages(&pdf);
    println!("report.pdf: {pages} pages for {figures} figures");
    assert!(
        pages >= figures.div_ceil(2) && pages <= figures + 8,
        "{pages} pages"
    );
}
