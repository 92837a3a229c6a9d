//! `tbi en1991` end to end on a small speed range: the study it writes and runs, the
//! verification sheet, resuming, and bad input.

use crate::common;

use common::{tbi, write_json};
use serde_json::{json, Value};

fn read(p: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn en1991_writes_a_verification_sheet_that_agrees_with_its_records() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_json(
        dir.path(),
        "bridge.json",
        &json!({"bridge": {"span_m": 15.0, "first_frequency_hz": 7.0,
            "mass_per_length_kg_m": 12000.0, "modes": 4}}),
    );
    let out = dir.path().join("out");
    // line speed 160 km/h: speeds 40 … 53.33 m/s
    let run = || {
        tbi()
            .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "160"])
            .args(["--bridge-type", "reinforced-concrete", "--quiet", "--out"])
            .arg(&out)
            .assert()
    };
    let first = run().get_output().clone();
    let code = first.status.code().unwrap();
    assert!(code == 0 || code == 1, "{first:?}");
    let sheet = read(&out.join("en1991.json"));
    assert_eq!(sheet["jobs_failed"], json!(0));
    let checks = sheet["checks"].as_array().unwrap();
    let acc = &checks[0];
    assert_eq!(acc["limit"], json!(3.5));
    // the governing deck acceleration is the largest over the records, with its train
    let text = std::fs::read_to_string(out.join("jobs.jsonl")).unwrap();
    let recs: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(recs.len() as u64, sheet["jobs"].as_u64().unwrap());
    let best = recs
        .iter()
        .max_by(|a, b| {
            let f = |r: &Value| r["summary"]["max_deck_accel_en1990_m_s2"].as_f64().unwrap();
            f(a).total_cmp(&f(b))
        })
        .unwrap();
    assert_eq!(acc["value"], best["summary"]["max_deck_accel_en1990_m_s2"]);
    assert_eq!(acc["train"], best["params"]["vehicle.train"]);
    assert_eq!(acc["speed_m_s"], best["params"]["speed_m_s"]);
    assert_eq!(acc["pass"], json!(acc["value"].as_f64().unwrap() <= 3.5));
    assert_eq!(code == 0, acc["pass"] == json!(true));
    // φ'dyn = DAF − 1 of the governing job
    let phi = &checks[1];
    let best_daf = recs
        .iter()
        .map(|r| r["summary"]["daf"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(phi["value"].as_f64().unwrap(), best_daf - 1.0);
    // every speed from 40 m/s to 1.2 V, ten trains; the report has the sheet
    let speeds: std::collections::BTreeSet<String> = recs
        .iter()
        .map(|r| r["params"]["speed_m_s"].to_string())
        .collect();
    assert_eq!(speeds.len() as u64, sheet["speeds"].as_u64().unwrap());
    assert_eq!(sheet["trains"].as_array().unwrap().len(), 10);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("Verification sheet"));
    assert!(md.contains("HSLM-A10"));
    // the same command again resumes: nothing to run, the same sheet
    let before = sheet["checks"].clone();
    run();
    assert_eq!(read(&out.join("en1991.json"))["checks"], before);
}

#[test]
fn en1991_bad_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_json(
        dir.path(),
        "c.json",
        &json!({"bridge": {"span_m": 15.0}, "vehicle": {"train": "HSLM-A1"}}),
    );
    let out = dir.path().join("out");
    let a = tbi()
        .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "300"])
        .args(["--bridge-type", "steel-composite", "--out"])
        .arg(&out)
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(err.contains("c.json") && err.contains("`vehicle`"), "{err}");
    assert!(!out.exists());
}
