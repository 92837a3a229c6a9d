//! Reports: well-formed self-contained HTML, parsable SVG, numbers equal to summary.csv; and
//! the committed paper results are what the current code produces.

use std::path::Path;

use serde_json::{json, Value};
use tbi_study::report::sig4;
use tbi_study::study::Study;

use crate::common;
use common::tbi;

fn run_small(dir: &Path) {
    let s = json!({
        "name": "report test",
        "description": "two classes, three speeds",
        "assumptions": ["a <tag> & an ampersand are escaped"],
        "seed": 11, "samples": 4,
        "base": {"vehicle": {"cars": 2}, "bridge": {"modes": 10}, "solver": {"dt_s": 5e-4}},
        "grid": [
            {"path": "speed_m_s", "values": [30, 60, 80]},
            {"path": "track.random", "values": [null, {"class": 4}], "labels": ["smooth", "FRA class 4"]}
        ],
        "keep_history": [{"speed_m_s": 80, "sample": 0}]
    });
    let f = dir.join("s.json");
    std::fs::write(&f, s.to_string()).unwrap();
    tbi()
        .args([
            "run",
            f.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
            "-q",
        ])
        .assert()
        .success();
}

#[test]
fn report_is_well_formed_self_contained_and_matches_summary_csv() {
    let tmp = tempfile::tempdir().unwrap();
    run_small(tmp.path());
    let out = tmp.path().join("out");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    // XHTML-compatible: the whole page parses as XML
    let body = html.trim_start_matches("<!DOCTYPE html>\n");
    let doc = roxmltree::Document::parse(body).expect("report.html is well-formed");
    let svgs: Vec<_> = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "svg")
        .collect();
    assert!(
        svgs.len() >= 7 + 5,
        "expected metric and history plots, got {}",
        svgs.len()
    );
    // no network: no external scripts, stylesheets or images
    for n in doc.descendants() {
        for a in ["src", "href"] {
            if let Some(v) = n.attribute(a) {
                assert!(!v.starts_with("http"), "external reference {a}={v}");
            }
        }
        assert_ne!(n.tag_name().name(), "script");
    }
    assert!(html.contains("a &lt;tag&gt; &amp; an ampersand"));
    // every plot file parses as SVG
    let mut n = 0;
    for e in std::fs::read_dir(out.join("plots")).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        let d =
            roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(d.root_element().tag_name().name(), "svg");
        n += 1;
    }
    assert!(n >= 12);
    // the "All grid points" table of report.md equals summary.csv
    // the version and the study hash change with every release or study edit: masked
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let md: String = md
        .lines()
        .map(|l| match l.strip_prefix("tbi ") {
            Some(rest) if rest.contains(" · study hash ") => {
                let after = rest.split(" · ").skip(2).collect::<Vec<_>>().join(" · ");
                format!("tbi VERSION · study hash HASH · {after}")
            }
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n";
    let table = md.split("## All grid points").nth(1).unwrap();
    let rows: Vec<Vec<String>> = table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| point"))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect();
    let mut rdr = csv::Reader::from_path(out.join("summary.csv")).unwrap();
    let head = rdr.headers().unwrap().clone();
    let recs: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), recs.len());
    let metrics: Vec<_> = tbi_solver::metrics::METRICS
        .iter()
        .filter(|m| m.tabulated)
        .collect();
    assert!(metrics.len() >= 5, "the table shows the main metrics");
    for (row, rec) in rows.iter().zip(&recs) {
        assert_eq!(row[0], rec[0].to_string());
        for (k, m) in metrics.iter().enumerate() {
            let col = head
                .iter()
                .position(|h| h == format!("{}_mean", m.name))
                .unwrap();
            let want = sig4(rec[col].parse::<f64>().unwrap() * m.display_scale);
            assert_eq!(row[5 + k], want, "point {} metric {}", &rec[0], m.name);
        }
    }
    // the HTML carries the same table cells
    for rec in &recs {
        let col = head.iter().position(|h| h == "daf_mean").unwrap();
        assert!(html.contains(&format!(
            "<td>{}</td>",
            sig4(rec[col].parse::<f64>().unwrap())
        )));
    }
}

/// The committed results folders of the paper's studies.
fn committed_dirs() -> Vec<std::path::PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../results/paper");
    let mut dirs: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("jobs.jsonl").exists())
        .collect();
    dirs.sort();
    dirs
}

/// The committed results are what the current code writes, bit for bit: for every committed
/// study, the header is the study as the binary embeds it, the records are in job order, and
/// the first, a middle and the last job re-run now give the committed record line exactly.
/// A code change that changes results fails here until `make paper` is run.
#[test]
fn committed_paper_results_are_what_the_code_produces() {
    let dirs = committed_dirs();
    assert!(dirs.len() >= 9, "committed studies: {dirs:?}");
    for dir in &dirs {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let rd = tbi_study::results::ResultsDir::new(dir);
        let study = rd.study().unwrap();
        let text = std::fs::read_to_string(rd.jobs()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines.len(),
            study.job_count(),
            "{name}: not every job is committed"
        );
        // the header holds the embedded study (the one `make paper` runs)
        let file = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../studies/paper")
            .join(format!("{name}.json"));
        let now = Study::load(&file).unwrap();
        assert_eq!(
            now.hash, study.hash,
            "{name}: study.json is stale (run make paper)"
        );
        for (line, job) in lines.iter().zip(study.jobs()) {
            let key = serde_json::from_str::<Value>(line).unwrap()["key"].clone();
            assert_eq!(key, json!(job.key), "{name}: records not in job order");
        }
        let n = study.job_count();
        for i in [0, n / 2, n - 1] {
            let (rec, _, _) = tbi_study::runner::execute(&study, &study.job(i));
            let line = tbi_study::records::line(&rec).unwrap();
            assert_eq!(
                line.trim_end(),
                lines[i],
                "{name} job {i} ({}): committed record is stale (run make paper)",
                study.point_text(study.job(i).point)
            );
        }
    }
}

/// The Markdown report of a small deterministic study, against the committed snapshot
/// (`tests/snapshots/report_small.md`). A change of the report's text or numbers shows here
/// as a diff; after checking it, re-bless with `TBI_BLESS=1 cargo test --release --test report`.
#[test]
fn markdown_report_of_a_small_study_matches_its_snapshot() {
    let tmp = tempfile::tempdir().unwrap();
    let s = json!({
        "name": "snapshot",
        "description": "two cars at three speeds, smooth track",
        "assumptions": ["coarse: 6 modes, dt = 1 ms"],
        "seed": 3,
        "base": {"vehicle": {"cars": 2}, "bridge": {"modes": 6}, "solver": {"dt_s": 1e-3}},
        "grid": [{"path": "speed_m_s", "values": [40.0, 60.0, 80.0]}]
    });
    let study = tmp.path().join("study.json");
    std::fs::write(&study, serde_json::to_string_pretty(&s).unwrap()).unwrap();
    let out = tmp.path().join("out");
    tbi()
        .args(["run", "--quiet", "--threads", "1"])
        .arg(&study)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    // the version and the study hash change with every release or study edit: masked
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let md: String = md
        .lines()
        .map(|l| match l.strip_prefix("tbi ") {
            Some(rest) if rest.contains(" · study hash ") => {
                let after = rest.split(" · ").skip(2).collect::<Vec<_>>().join(" · ");
                format!("tbi VERSION · study hash HASH · {after}")
            }
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n";
    let snap = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/snapshots/report_small.md");
    if std::env::var("TBI_BLESS").as_deref() == Ok("1") {
        std::fs::write(&snap, &md).unwrap();
    }
    let want = std::fs::read_to_string(&snap).unwrap_or_default();
    if md != want {
        let first = md
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(md.lines().count().min(want.lines().count()));
        panic!(
            "report.md differs from {} from line {}:\n  now:      {:?}\n  snapshot: {:?}\n(re-bless with TBI_BLESS=1 after checking)",
            snap.display(),
            first + 1,
            md.lines().nth(first),
            want.lines().nth(first)
        );
    }
}

/// `tbi report DIR --pdf` without a Chromium to print with: a clear error that says what to
/// install, exit 2, and the HTML report written all the same.
#[test]
fn a_pdf_without_chromium_says_what_to_install() {
    let tmp = tempfile::tempdir().unwrap();
    let s = serde_json::json!({"name": "pdf", "seed": 1,
        "base": {"vehicle": {"cars": 1}, "bridge": {"modes": 4}, "solver": {"dt_s": 2e-3}},
        "grid": [{"path": "speed_m_s", "values": [40.0, 60.0]}]});
    let out = tmp.path().join("out");
    common::run_study(tmp.path(), "s.json", &s, &out).success();
    let empty = tmp.path().join("no-browsers");
    std::fs::create_dir(&empty).unwrap();
    let a = common::tbi()
        .env("TBI_CHROMIUM", "")
        .env("PATH", &empty)
        .args(["report", out.to_str().unwrap(), "--pdf"])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("needs headless Chromium") && err.contains("chromium"),
        "{err}"
    );
    assert!(out.join("report.html").exists() && !out.join("report.pdf").exists());
}
