//! Study runner: expansion, determinism across thread counts, resume after SIGKILL, stable
//! keys, statistics, failure isolation and bad input.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command as StdCommand;
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use tbi_study::study::{sample_seed, Study, StudySpec};

use crate::common;
use common::{records_by_key, run_study, tbi, write_json as write};

fn spec(v: Value) -> StudySpec {
    serde_json::from_value(v).unwrap()
}

/// A small but non-trivial study: 3 speeds × (smooth, class 4, class 5) × 3 samples, 1 car.
fn small_study() -> Value {
    json!({
        "name": "small",
        "seed": 7,
        "samples": 3,
        "base": {"vehicle": {"cars": 1}, "bridge": {"modes": 8}, "solver": {"dt_s": 1e-3}},
        "grid": [
            {"path": "speed_m_s", "range": {"from": 40, "to": 80, "step": 20}},
            {"path": "track.random", "values": [null, {"class": 4}, {"class": 5}],
             "labels": ["smooth", "class 4", "class 5"]}
        ]
    })
}

/// A 60-job study (3 speeds × 2 classes × 10 samples, 2 cars, 10 modes), ~30 ms per job: long
/// enough to be interrupted mid-way. Written to `dir/s.json`.
fn sixty_job_study(dir: &Path, name: &str, seed: u64) -> PathBuf {
    let s = json!({
        "name": name, "seed": seed, "samples": 10,
        "base": {"vehicle": {"cars": 2}, "bridge": {"modes": 10}},
        "grid": [
            {"path": "speed_m_s", "values": [30, 50, 70]},
            {"path": "track.random.class", "values": [4, 6]}
        ]
    });
    write(dir, "s.json", &s)
}

/// `tbi run STUDY --out OUT -q`, which must succeed.
fn run_ok(study: &Path, out: &Path) {
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .success();
}

/// Start `tbi ARGS`, SIGKILL it once `records` has `lines` lines; returns the lines written.
fn run_and_sigkill(args: &[&str], records: &Path, lines: usize) -> usize {
    let bin = assert_cmd::cargo::cargo_bin("tbi");
    let mut child = StdCommand::new(&bin).args(args).spawn().unwrap();
    let t0 = Instant::now();
    while std::fs::read_to_string(records)
        .map(|t| t.lines().count())
        .unwrap_or(0)
        < lines
        && t0.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    std::fs::read_to_string(records).unwrap().lines().count()
}

/// jobs.jsonl as key → record without elapsed time.
fn records(dir: &Path) -> BTreeMap<String, Value> {
    records_by_key(&dir.join("jobs.jsonl"))
}

#[test]
fn job_counts_and_exact_ranges() {
    let s = Study::from_spec(
        Path::new("t.json"),
        spec(json!({
            "name": "counts", "seed": 1, "samples": 4,
            "grid": [
                {"path": "speed_m_s", "range": {"from": 5, "to": 90, "step": 5}},
                {"path": "track.random", "values": [null, {"class": 4}, {"class": 5}, {"class": 6}]},
                {"path": "bridge.damping_ratio", "range": {"from": 0.01, "to": 0.03, "step": 0.005}}
            ]
        })),
    )
    .unwrap();
    assert_eq!(s.axes[0].len(), 18);
    assert_eq!(s.axes[2].len(), 5);
    assert_eq!(s.point_count(), 18 * 4 * 5);
    // smooth points run once, random points `samples` times
    assert_eq!(s.job_count(), 18 * 5 * (1 + 3 * 4));
    let d: Vec<f64> = s.axes[2]
        .values
        .iter()
        .map(|v| v[0].as_f64().unwrap())
        .collect();
    assert_eq!(d, vec![0.01, 0.015, 0.02, 0.025, 0.03]);
    let r = tbi_study::study::RangeSpec {
        from: 0.1,
        to: 0.7,
        step: 0.1,
    };
    assert_eq!(
        r.values("x").unwrap(),
        vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    );
    let r = tbi_study::study::RangeSpec {
        from: 0.0,
        to: 1.0,
        step: 0.3,
    };
    assert_eq!(r.values("x").unwrap(), vec![0.0, 0.3, 0.6, 0.9]);
    // keys are unique
    let keys: std::collections::HashSet<_> = s.jobs().map(|j| j.key).collect();
    assert_eq!(keys.len(), s.job_count());
    // zipped axes move together
    let z = Study::from_spec(
        Path::new("t.json"),
        spec(json!({
            "name": "zip", "seed": 1,
            "grid": [
                {"path": "speed_m_s", "values": [60, 80]},
                {"zip": [
                    {"path": "track.defects.first_m", "values": [12.5, 0]},
                    {"path": "track.defects.spacing_m", "values": [1000, 5]}
                ], "name": "defect case", "labels": ["case 1", "case 2"]}
            ]
        })),
    )
    .unwrap();
    assert_eq!(z.point_count(), 4);
    assert_eq!(z.job_count(), 4);
    let c = z.point_case(3).unwrap();
    let d = c.track.defects.unwrap();
    assert_eq!((d.first_m, d.spacing_m), (Some(0.0), Some(5.0)));
}

#[test]
fn common_random_numbers_and_stable_keys() {
    let base = small_study();
    let s1 = Study::from_spec(Path::new("a.json"), spec(base.clone())).unwrap();
    // the same sample index has the same seed at every speed and class
    for j in s1.jobs() {
        if let Some(seed) = j.seed {
            assert_eq!(seed, sample_seed(7, j.sample));
        }
    }
    // adding a speed leaves the other jobs' keys and seeds unchanged
    let mut more = base.clone();
    more["grid"][0] = json!({"path": "speed_m_s", "values": [40, 50, 60, 80]});
    let s2 = Study::from_spec(Path::new("b.json"), spec(more)).unwrap();
    let k2: BTreeMap<_, _> = s2.jobs().map(|j| (j.key, j.seed)).collect();
    for j in s1.jobs() {
        assert_eq!(k2.get(&j.key), Some(&j.seed), "key {} changed", j.key);
    }
    assert_eq!(s2.job_count(), s1.job_count() + 7);
}

#[test]
fn threads_do_not_change_results_and_added_values_keep_results() {
    let tmp = tempfile::tempdir().unwrap();
    let study = write(tmp.path(), "s.json", &small_study());
    let (d1, d2) = (tmp.path().join("t1"), tmp.path().join("t2"));
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            d1.to_str().unwrap(),
            "--threads",
            "1",
            "-q",
        ])
        .assert()
        .success();
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            d2.to_str().unwrap(),
            "--threads",
            "2",
            "-q",
        ])
        .assert()
        .success();
    let (r1, r2) = (records(&d1), records(&d2));
    assert_eq!(r1.len(), 21);
    assert_eq!(r1, r2);
    assert_eq!(
        std::fs::read(d1.join("summary.csv")).unwrap(),
        std::fs::read(d2.join("summary.csv")).unwrap()
    );
    // a study with one more speed: the jobs it shares have identical records
    let mut more = small_study();
    more["grid"][0] = json!({"path": "speed_m_s", "values": [40, 50, 60, 80]});
    let study3 = write(tmp.path(), "s3.json", &more);
    let d3 = tmp.path().join("t3");
    tbi()
        .args([
            "run",
            study3.to_str().unwrap(),
            "--out",
            d3.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .success();
    let r3 = records(&d3);
    assert_eq!(r3.len(), 28);
    for (k, v) in &r1 {
        assert_eq!(r3.get(k), Some(v), "job {k} changed when a speed was added");
    }
    // a study that is not an extension (another seed) into the same folder is refused with
    // exit 2, naming what differs; the one with an added speed extends it
    let mut other = small_study();
    other["seed"] = json!(8);
    let study4 = write(tmp.path(), "s4.json", &other);
    tbi()
        .args([
            "run",
            study4.to_str().unwrap(),
            "--out",
            d1.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("different study"))
        .stderr(predicates::str::contains("`seed` differs"));
    tbi()
        .args([
            "run",
            study3.to_str().unwrap(),
            "--out",
            d1.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .success();
    assert_eq!(records(&d1), r3);
}

#[test]
fn jobs_are_numbered_in_point_then_sample_order_without_a_job_list() {
    // the jobs a study makes on demand are those of the explicit enumeration: grid points
    // first axis outermost, each point's samples in order (one job at a smooth point)
    let s = Study::from_spec(Path::new("t.json"), spec(small_study())).unwrap();
    let mut expect = Vec::new();
    for p in 0..s.point_count() {
        let n = if s.point_sampled(p) {
            s.spec.samples.first()
        } else {
            1
        };
        for k in 0..n {
            expect.push((p, k));
        }
    }
    let made: Vec<(usize, u64)> = s.jobs().map(|j| (j.point, j.sample)).collect();
    assert_eq!(made, expect);
    for (i, &(p, k)) in expect.iter().enumerate() {
        assert_eq!(s.job_position(i), (p, k));
        assert_eq!(s.job(i), s.make_job(p, k));
    }
    // levels: first axis outermost
    let sizes: Vec<usize> = s.axes.iter().map(|a| a.len()).collect();
    let mut p = 0;
    for a in 0..sizes[0] {
        for b in 0..sizes[1] {
            assert_eq!(s.point_levels(p), vec![a, b]);
            p += 1;
        }
    }
}

#[test]
fn a_billion_job_study_is_planned_at_once_and_refused_by_run() {
    let tmp = tempfile::tempdir().unwrap();
    // 1 000 speeds × 10⁶ samples of random roughness: 10⁹ jobs
    let huge = json!({
        "name": "huge", "seed": 1, "samples": 1_000_000,
        "base": {"track": {"random": {"class": 4}}},
        "grid": [{"path": "speed_m_s", "range": {"from": 10.0, "to": 109.9, "step": 0.1}}]
    });
    let study = write(tmp.path(), "huge.json", &huge);
    let t = Instant::now();
    let a = tbi()
        .args(["plan", "--no-calibrate", study.to_str().unwrap()])
        .assert()
        .success();
    let out = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    assert!(out.contains("jobs         1000000000\n"), "{out}");
    // measured 0.01 s and 7.5 MB (release build, AMD EPYC VM); the bound only catches a job list made
    // again (10⁹ jobs would take minutes and gigabytes)
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
    let dir = tmp.path().join("out");
    let a = run_study(tmp.path(), "huge.json", &huge, &dir).code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("huge.json")
            && err.contains("1000000000 jobs")
            && err.contains("more than the 10000000 a results folder holds"),
        "{err}"
    );
    assert!(!dir.exists(), "nothing written");
    // a grid of more points than a study holds is refused with the axes' sizes
    let grid = write(
        tmp.path(),
        "grid.json",
        &json!({
            "name": "grid", "seed": 1,
            "grid": [
                {"path": "speed_m_s", "range": {"from": 10.0, "to": 109.9, "step": 0.1}},
                {"path": "bridge.damping_ratio", "range": {"from": 0.0001, "to": 0.9999, "step": 0.0001}},
                {"path": "bridge.span_m", "values": [10.0, 20.0]}
            ]
        }),
    );
    let a = tbi()
        .args(["plan", "--no-calibrate", grid.to_str().unwrap()])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("grid.json")
            && err.contains(
                "19998000 points (axes of 1000 × 9999 × 2 values), more than the 10000000"
            ),
        "{err}"
    );
}

#[test]
fn absurd_thread_counts_are_capped_to_the_logical_cpus() {
    let tmp = tempfile::tempdir().unwrap();
    let study = write(tmp.path(), "s.json", &small_study());
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let run = |dir: &Path, threads: &str| {
        let a = tbi()
            .args([
                "run",
                study.to_str().unwrap(),
                "--out",
                dir.to_str().unwrap(),
            ])
            .args(["--threads", threads])
            .assert()
            .success();
        String::from_utf8_lossy(&a.get_output().stderr).to_string()
    };
    let (big, all) = (tmp.path().join("big"), tmp.path().join("all"));
    let err = run(&big, "100000");
    let note = format!(
        "--threads 100000 is more than the {cpus} logical CPUs of this machine; running {cpus} threads"
    );
    assert!(err.contains(&note), "no cap note: {err}");
    // 0 means all CPUs, silently
    assert!(!run(&all, "0").contains("note:"));
    let read = |d: &Path| std::fs::read(d.join("jobs.jsonl")).unwrap();
    assert_eq!(read(&big), read(&all));
}

#[test]
fn statistics_match_an_independent_computation() {
    let tmp = tempfile::tempdir().unwrap();
    let mut s = small_study();
    s["samples"] = json!(5);
    let study = write(tmp.path(), "s.json", &s);
    let d = tmp.path().join("out");
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .success();
    // samples at the rough points: the report says its plots show their band
    let report = std::fs::read_to_string(d.join("report.md")).unwrap();
    assert!(report.contains("mean over the Monte Carlo samples with the p05–p95 band"));
    let recs = records(&d);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    let mut checked = 0;
    for p in summary["points"].as_array().unwrap() {
        let params = &p["params"];
        let mut vals: Vec<(u64, f64)> = recs
            .values()
            .filter(|r| &r["params"] == params)
            .map(|r| {
                (
                    r["sample"].as_u64().unwrap(),
                    r["summary"]["max_car_body_accel_m_s2"].as_f64().unwrap(),
                )
            })
            .collect();
        vals.sort_by_key(|v| v.0);
        let x: Vec<f64> = vals.iter().map(|v| v.1).collect();
        let n = x.len() as f64;
        assert_eq!(p["n_ok"].as_u64().unwrap() as usize, x.len());
        let st = &p["stats"]["max_car_body_accel_m_s2"];
        let mean = x.iter().sum::<f64>() / n;
        assert!((st["mean"].as_f64().unwrap() - mean).abs() <= 1e-15 * mean.abs());
        let mut sorted = x.clone();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(st["min"].as_f64().unwrap(), sorted[0]);
        assert_eq!(st["max"].as_f64().unwrap(), *sorted.last().unwrap());
        if x.len() == 5 {
            let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
            assert!((st["std"].as_f64().unwrap() - var.sqrt()).abs() <= 1e-12 * var.sqrt());
            // median of 5 = 3rd; p05 = x0 + 0.2 (x1 − x0); p95 = x3 + 0.8 (x4 − x3)
            assert_eq!(st["p50"].as_f64().unwrap(), sorted[2]);
            let p05 = sorted[0] + 0.2 * (sorted[1] - sorted[0]);
            let p95 = sorted[3] + 0.8 * (sorted[4] - sorted[3]);
            assert!((st["p05"].as_f64().unwrap() - p05).abs() < 1e-15);
            assert!((st["p95"].as_f64().unwrap() - p95).abs() < 1e-15);
            // t(0.975, 4) = 2.776445105
            let half = 2.776445105 * var.sqrt() / n.sqrt();
            assert!((st["ci95_high"].as_f64().unwrap() - (mean + half)).abs() < 1e-9 * mean);
            assert!((st["ci95_low"].as_f64().unwrap() - (mean - half)).abs() < 1e-9 * mean);
            checked += 1;
        } else {
            assert_eq!(x.len(), 1, "smooth points run once");
            assert!(st["std"].is_null());
        }
    }
    assert_eq!(checked, 6);
    // summarize rebuilds the same files
    let before = std::fs::read(d.join("summary.csv")).unwrap();
    std::fs::remove_file(d.join("summary.csv")).unwrap();
    tbi()
        .args(["summarize", d.to_str().unwrap()])
        .assert()
        .success();
    assert_eq!(std::fs::read(d.join("summary.csv")).unwrap(), before);
}

#[test]
fn sigkill_then_resume_gives_the_uninterrupted_results() {
    let tmp = tempfile::tempdir().unwrap();
    let study = sixty_job_study(tmp.path(), "kill", 3);
    let full = tmp.path().join("full");
    run_ok(&study, &full);
    let want = records(&full);
    assert_eq!(want.len(), 60);

    let part = tmp.path().join("part");
    let jobs = part.join("jobs.jsonl");
    let got = run_and_sigkill(
        &[
            "run",
            study.to_str().unwrap(),
            "--out",
            part.to_str().unwrap(),
            "-q",
            "--threads",
            "1",
        ],
        &jobs,
        5,
    );
    assert!(got < 60, "the run finished before it could be killed");
    // simulate a kill mid-write: a truncated last line
    let mut text = std::fs::read_to_string(&jobs).unwrap();
    text.push_str("{\"key\":\"trunc");
    std::fs::write(&jobs, text).unwrap();
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            part.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .success();
    assert_eq!(records(&part), want);
    assert_eq!(
        std::fs::read(part.join("summary.csv")).unwrap(),
        std::fs::read(full.join("summary.csv")).unwrap()
    );
    // a third run has nothing to do
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            part.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .success();
    assert_eq!(records(&part).len(), 60);
}

#[test]
fn a_failing_job_is_recorded_and_the_study_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    // a 3 cm dip over 1 m at 90 m/s lifts the wheels: contact loss, treated as failure
    let s = json!({
        "name": "fail", "seed": 1,
        "base": {"vehicle": {"cars": 1}, "solver": {"fail_on_contact_loss": true},
                 "track": {"defects": {"depth_m": 0.03, "length_m": 1.0, "first_m": 10}}},
        "grid": [{"path": "speed_m_s", "values": [1, 90]}, {"path": "track.defects.depth_m", "values": [0.0, 0.03]}]
    });
    let study = write(tmp.path(), "s.json", &s);
    let d = tmp.path().join("out");
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .code(1);
    let recs = records(&d);
    assert_eq!(recs.len(), 4);
    let failed: Vec<&Value> = recs.values().filter(|r| r["status"] == "failed").collect();
    assert_eq!(failed.len(), 1);
    assert!(failed[0]["error"]
        .as_str()
        .unwrap()
        .contains("contact loss"));
    assert_eq!(failed[0]["params"]["speed_m_s"], json!(90.0));
    // the failure typed next to its message; a job that succeeded has no kind
    assert_eq!(failed[0]["error_kind"], "contact_loss");
    assert!(recs
        .values()
        .filter(|r| r["status"] == "ok")
        .all(|r| r.get("error_kind").is_none()));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["jobs_failed"], 1);
    assert_eq!(summary["jobs_ok"], 3);
    assert_eq!(summary["failures_by_kind"], json!({"contact_loss": 1}));
    // the export marks which records the statistics count: not the failed one, nor a record
    // of a job outside the study (appended by hand here)
    let mut text = std::fs::read_to_string(d.join("jobs.jsonl")).unwrap();
    let mut stray: Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    stray["key"] = json!("0123456789abcdef");
    text.push_str(&format!("{stray}\n"));
    std::fs::write(d.join("jobs.jsonl"), text).unwrap();
    tbi()
        .args(["export", d.to_str().unwrap(), "--format", "csv"])
        .assert()
        .success();
    let rows = common::csv_rows(&d.join("jobs.csv"));
    assert_eq!(rows.len(), 5);
    for row in &rows {
        let counted = row["status"] == "ok" && row["key"] != "0123456789abcdef";
        assert_eq!(row["in_statistics"], counted.to_string(), "{row:?}");
        assert_eq!(
            row["error_kind"],
            if row["status"] == "ok" {
                ""
            } else {
                "contact_loss"
            }
        );
    }
    // a folder without its summary: the Parquet export says what it left out
    std::fs::remove_file(d.join("summary.csv")).unwrap();
    let a = tbi()
        .args(["export", d.to_str().unwrap(), "--format", "parquet"])
        .assert()
        .success();
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("note: no summary.parquet") && err.contains("tbi summarize"),
        "{err}"
    );
    assert!(d.join("jobs.parquet").exists() && !d.join("summary.parquet").exists());
}

fn bad(dir: &Path, name: &str, text: &str, needles: &[&str]) {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    let out = dir.join(format!("{name}.out"));
    let a = tbi()
        .args([
            "run",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains(name),
        "{name}: stderr does not name the file: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "{name}: stderr lacks `{n}`: {err}");
    }
    assert!(!out.exists(), "{name}: output written for bad input");
    tbi()
        .args(["plan", p.to_str().unwrap(), "--no-calibrate"])
        .assert()
        .code(2);
}

#[test]
fn bad_study_input_exits_2_naming_file_and_path() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    bad(
        d,
        "malformed.json",
        "{\"name\": \"x\", \"seed\": 1,",
        &["EOF"],
    );
    bad(
        d,
        "unknown.json",
        r#"{"name":"x","seed":1,"smaples":3}"#,
        &["smaples"],
    );
    bad(
        d,
        "unknown_base.json",
        r#"{"name":"x","seed":1,"base":{"bridge":{"spam":1}}}"#,
        &["bridge.spam"],
    );
    bad(
        d,
        "nopath.json",
        r#"{"name":"x","seed":1,"grid":[{"path":"bridge.spann_m","values":[30]}]}"#,
        &["bridge.spann_m"],
    );
    bad(
        d,
        "empty.json",
        r#"{"name":"x","seed":1,"grid":[{"path":"speed_m_s","values":[]}]}"#,
        &["speed_m_s", "no values"],
    );
    bad(
        d,
        "step.json",
        r#"{"name":"x","seed":1,"grid":[{"path":"speed_m_s","range":{"from":5,"to":90,"step":0}}]}"#,
        &["speed_m_s", "step must be > 0"],
    );
    bad(
        d,
        "negsamples.json",
        r#"{"name":"x","seed":1,"samples":-3}"#,
        &["samples"],
    );
    bad(
        d,
        "positional.json",
        r#"["x", 1]"#,
        &["must be a JSON object", "got an array"],
    );
    bad(
        d,
        "positional_base.json",
        r#"{"name":"x","seed":1,"base":[60, {"span_m": 20}]}"#,
        &["field `base` must be a JSON object"],
    );
    bad(
        d,
        "range.json",
        r#"{"name":"x","seed":1,"grid":[{"path":"speed_m_s","values":[50,-5]}]}"#,
        &["speed_m_s", ">= 0"],
    );
}

#[test]
fn shards_merge_to_the_local_results_and_missing_shards_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let study = write(tmp.path(), "s.json", &small_study());
    let local = tmp.path().join("local");
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            local.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .success();
    let d = tmp.path().join("sharded");
    let ds = d.to_str().unwrap();
    for i in [0, 1, 3] {
        tbi()
            .args([
                "run",
                study.to_str().unwrap(),
                "--out",
                ds,
                "--shard",
                &format!("{i}/4"),
                "-q",
            ])
            .assert()
            .success();
    }
    // shard 2 missing: named, with the --array line, exit 1, nothing merged
    let a = tbi().args(["merge", ds]).assert().code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(err.contains("shard 2"), "{err}");
    assert!(err.contains("--array=2"), "{err}");
    assert!(!d.join("jobs.jsonl").exists());
    // a different shard count into the same folder is refused
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            ds,
            "--shard",
            "1/3",
            "-q",
        ])
        .assert()
        .code(2);
    // shard 2 killed mid-run (simulated: half its records and a torn line), then re-run
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            ds,
            "--shard",
            "2/4",
            "-q",
        ])
        .assert()
        .success();
    let f = d.join("shards/2.jsonl");
    let text = std::fs::read_to_string(&f).unwrap();
    let keep: Vec<&str> = text.lines().take(text.lines().count() / 2).collect();
    std::fs::write(&f, keep.join("\n") + "\n{\"key\":\"torn").unwrap();
    tbi().args(["merge", ds]).assert().code(1);
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            ds,
            "--shard",
            "2/4",
            "-q",
        ])
        .assert()
        .success();
    // re-running a finished shard changes nothing
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            ds,
            "--shard",
            "0/4",
            "-q",
        ])
        .assert()
        .success();
    tbi().args(["merge", ds]).assert().success();
    let (m, l) = (records(&d), records(&local));
    assert_eq!(m, l);
    let n: usize = (0..4)
        .map(|i| {
            std::fs::read_to_string(d.join(format!("shards/{i}.jsonl")))
                .unwrap()
                .lines()
                .count()
        })
        .sum();
    assert_eq!(n, 21, "every job recorded exactly once across the shards");
    assert_eq!(
        std::fs::read(d.join("summary.csv")).unwrap(),
        std::fs::read(local.join("summary.csv")).unwrap()
    );
}

/// A folder sharded by another version of the shard rule (or by a tbi that did not record
/// it) is refused by name, for a shard run and a merge alike, and nothing is written.
#[test]
fn shards_split_by_another_rule_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let study = write(tmp.path(), "s.json", &small_study());
    let d = tmp.path().join("sharded");
    let ds = d.to_str().unwrap();
    let shard = |i: &str| {
        let mut c = tbi();
        c.args([
            "run",
            study.to_str().unwrap(),
            "--out",
            ds,
            "--shard",
            i,
            "-q",
        ]);
        c
    };
    shard("0/2").assert().success();
    let meta_path = d.join("shards/meta.json");
    let meta: Value = serde_json::from_str(&std::fs::read_to_string(&meta_path).unwrap()).unwrap();
    let ours = tbi_study::study::SHARD_RULE_VERSION;
    assert_eq!(meta["shard_rule"], ours);
    for (rule, says) in [(None, "an unrecorded rule"), (Some(99), "rule 99")] {
        let mut m = meta.clone();
        match rule {
            None => {
                m.as_object_mut().unwrap().remove("shard_rule");
            }
            Some(r) => m["shard_rule"] = json!(r),
        }
        std::fs::write(&meta_path, m.to_string()).unwrap();
        for a in [shard("1/2").assert(), tbi().args(["merge", ds]).assert()] {
            let a = a.code(2);
            let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
            assert!(
                err.contains(says) && err.contains(&format!("this tbi splits by rule {ours}")),
                "{err}"
            );
        }
        assert!(!d.join("shards/1.jsonl").exists() && !d.join("jobs.jsonl").exists());
    }
}

#[test]
fn shards_are_balanced_and_cover_every_job_once() {
    let s = Study::from_spec(
        Path::new("t.json"),
        spec(json!({"name": "b", "seed": 1, "samples": 5,
            "grid": [{"path": "speed_m_s", "range": {"from": 10, "to": 90, "step": 10}},
                     {"path": "track.random.class", "values": [4, 5]}]})),
    )
    .unwrap();
    for n in [1, 3, 8] {
        let sh = s.shards(n);
        let mut all: Vec<usize> = sh.iter().flatten().copied().collect();
        all.sort_unstable();
        assert_eq!(all, (0..s.job_count()).collect::<Vec<_>>());
        let c = s.shard_costs(&sh);
        let (lo, hi) = c
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
        // shards take whole batches (longest first): the spread is at most one batch
        let all: Vec<usize> = (0..s.job_count()).collect();
        let max_batch = s
            .batches(&all, tbi_study::runner::DEFAULT_BATCH, n)
            .iter()
            .map(|b| s.batch_cost(b))
            .fold(0.0, f64::max);
        assert!(
            hi - lo <= max_batch,
            "{n} shards: spread {} > largest batch {}",
            hi - lo,
            max_batch
        );
        assert_eq!(s.shards(n), sh, "the split is deterministic");
    }
}

#[test]
fn slurm_scripts_bake_in_the_shard_count_and_user_lines() {
    let tmp = tempfile::tempdir().unwrap();
    let study = write(tmp.path(), "s.json", &small_study());
    let d = tmp.path().join("c");
    let a = tbi()
        .args([
            "slurm",
            study.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
            "--shards",
            "6",
            "--throttle",
            "2",
            "--cpus-per-task",
            "2",
            "--sbatch",
            "--account=abc",
            "--sbatch",
            "--time=01:00:00",
        ])
        .assert()
        .success();
    let out = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    let arr = std::fs::read_to_string(d.join("slurm/array.sbatch")).unwrap();
    let mer = std::fs::read_to_string(d.join("slurm/merge.sbatch")).unwrap();
    assert!(arr.contains("#SBATCH --array=0-5%2"));
    assert!(arr.contains("#SBATCH --cpus-per-task=2"));
    assert!(arr.contains("#SBATCH --account=abc") && mer.contains("#SBATCH --account=abc"));
    assert!(arr.contains("#SBATCH --time=01:00:00"));
    assert!(arr.contains("--shard \"${SLURM_ARRAY_TASK_ID}/6\""));
    assert!(mer.contains(" merge "));
    assert!(out.contains("--kill-on-invalid-dep=yes"));
    assert!(
        !d.join("shards/0.jsonl").exists(),
        "nothing runs without --submit"
    );
}

#[test]
fn a_shard_killed_by_sigkill_and_rerun_merges_to_the_local_results() {
    let tmp = tempfile::tempdir().unwrap();
    let study = sixty_job_study(tmp.path(), "kill shard", 9);
    let local = tmp.path().join("local");
    run_ok(&study, &local);
    let d = tmp.path().join("sh");
    let ds = d.to_str().unwrap().to_string();
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            &ds,
            "--shard",
            "0/2",
            "-q",
        ])
        .assert()
        .success();
    let f = d.join("shards/1.jsonl");
    let partial = run_and_sigkill(
        &[
            "run",
            study.to_str().unwrap(),
            "--out",
            &ds,
            "--shard",
            "1/2",
            "-q",
            "--threads",
            "1",
        ],
        &f,
        3,
    );
    assert!(partial < 30, "shard 1 finished before it was killed");
    tbi().args(["merge", &ds]).assert().code(1);
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            &ds,
            "--shard",
            "1/2",
            "-q",
        ])
        .assert()
        .success();
    tbi().args(["merge", &ds]).assert().success();
    assert_eq!(records(&d), records(&local));
    let n: usize = (0..2)
        .map(|i| {
            std::fs::read_to_string(d.join(format!("shards/{i}.jsonl")))
                .unwrap()
                .lines()
                .count()
        })
        .sum();
    assert_eq!(n, 60, "each job exactly once");
}

#[test]
fn ctrl_c_stops_cleanly_keeping_finished_jobs() {
    let tmp = tempfile::tempdir().unwrap();
    let study = sixty_job_study(tmp.path(), "interrupt", 4);
    let full = tmp.path().join("full");
    run_ok(&study, &full);
    let d = tmp.path().join("int");
    let jobs = d.join("jobs.jsonl");
    let bin = assert_cmd::cargo::cargo_bin("tbi");
    let mut child = StdCommand::new(&bin)
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
            "-q",
            "--threads",
            "1",
        ])
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while std::fs::read_to_string(&jobs)
        .map(|t| t.lines().count())
        .unwrap_or(0)
        < 3
        && t0.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(5));
    }
    let ok = StdCommand::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "interrupted run exits 130");
    let text = std::fs::read_to_string(&jobs).unwrap();
    assert!(text.ends_with('\n'), "no torn line after a clean stop");
    let n = text.lines().count();
    assert!((3..60).contains(&n), "{n} jobs kept");
    for l in text.lines() {
        serde_json::from_str::<Value>(l).expect("every kept record is whole");
    }
    // the partial summary counts what is missing
    let sm: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(sm["jobs_missing"].as_u64().unwrap() as usize, 60 - n);
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .success();
    assert_eq!(records(&d), records(&full));
}

/// Numbers that are floats in the schema are written as floats everywhere (`60.0`, not `60`),
/// whatever the study file wrote, so that typed readers (polars, pandas) load the files
/// without options; integers stay integers. `60` and `60.0` are the same study.
#[test]
fn floats_are_written_as_floats() {
    let tmp = tempfile::tempdir().unwrap();
    let s = json!({
        "name": "floats", "seed": 1,
        "base": {"vehicle": {"cars": 1, "gap_m": 4}, "bridge": {"modes": 6, "span_m": 30},
                 "solver": {"dt_s": 1e-3}},
        "grid": [{"path": "speed_m_s", "values": [60, 70.5]},
                 {"path": "bridge.damping_ratio", "range": {"from": 0, "to": 0.02, "step": 0.02}}],
        "keep_history": [{"speed_m_s": 60, "bridge.damping_ratio": 0}]
    });
    let out = tmp.path().join("out");
    run_study(tmp.path(), "s.json", &s, &out).success();
    let jobs = std::fs::read_to_string(out.join("jobs.jsonl")).unwrap();
    for line in jobs.lines() {
        let v: Value = serde_json::from_str(line).unwrap();
        for path in ["speed_m_s", "bridge.damping_ratio"] {
            assert!(v["params"][path].is_f64(), "{path} in {line}");
        }
        assert!(v["summary"]["deck_accel_cutoff_hz"].is_f64());
        assert!(v["summary"]["steps"].is_u64());
        assert!(v["sample"].is_u64());
    }
    assert!(jobs.contains("\"speed_m_s\":60.0"), "{jobs}");
    let head: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let base = &head["study"]["base"];
    assert!(base["vehicle"]["gap_m"].is_f64() && base["bridge"]["span_m"].is_f64());
    assert!(base["vehicle"]["cars"].is_u64() && base["bridge"]["modes"].is_u64());
    assert_eq!(head["study"]["grid"][0]["values"], json!([60.0, 70.5]));
    assert_eq!(head["study"]["keep_history"][0]["speed_m_s"], json!(60.0));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for p in summary["points"].as_array().unwrap() {
        assert!(p["params"]["speed_m_s"].is_f64());
        assert!(p["stats"]["daf"]["mean"].is_f64());
        assert!(p["n_ok"].is_u64());
    }
    // the same study with the floats written as floats is the same study (same hash, keys)
    let mut s2 = s.clone();
    s2["grid"][0]["values"] = json!([60.0, 70.5]);
    s2["base"]["vehicle"]["gap_m"] = json!(4.0);
    let a = Study::from_spec(Path::new("a"), spec(s)).unwrap();
    let b = Study::from_spec(Path::new("b"), spec(s2)).unwrap();
    assert_eq!(a.hash, b.hash);
    assert_eq!(
        a.jobs().map(|j| j.key).collect::<Vec<_>>(),
        b.jobs().map(|j| j.key).collect::<Vec<_>>()
    );
}

/// Nothing the user wrote is silently ignored: a keep_history entry that names no axis or
/// matches no job, a study given to `tbi simulate` (or a case to `tbi run`), and a report of a
/// folder without finished jobs are errors that say what is wrong (exit 2, nothing written).
#[test]
fn nothing_is_silently_ignored() {
    let tmp = tempfile::tempdir().unwrap();
    let base = json!({"name": "k", "seed": 1, "base": {"vehicle": {"cars": 1}, "bridge": {"modes": 4}},
                      "grid": [{"path": "speed_m_s", "values": [60, 80]}]});
    for (entry, want) in [
        (
            json!({"bridge.modes": 4}),
            "`bridge.modes` is not a grid axis",
        ),
        (json!({"speed_m_s": 70}), "matches no job"),
        (json!({"speed_m_s": 60, "sample": 3}), "matches no job"),
        (json!({"sample": "first"}), "must be a sample index"),
    ] {
        let mut s = base.clone();
        s["keep_history"] = json!([entry]);
        let out = tmp.path().join("k-out");
        let a = run_study(tmp.path(), "k.json", &s, &out).code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(
            err.contains("keep_history[0]") && err.contains(want),
            "{err}"
        );
        assert!(!out.exists(), "nothing written for a bad study");
    }
    // a study file given to simulate, a case file given to run
    let study = write(tmp.path(), "study.json", &base);
    let a = tbi()
        .args(["simulate", study.to_str().unwrap()])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("study file") && err.contains("tbi run"),
        "{err}"
    );
    let case = write(tmp.path(), "case.json", &json!({"speed_m_s": 60}));
    let a = tbi()
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            tmp.path().join("c").to_str().unwrap(),
        ])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("case file") && err.contains("tbi simulate"),
        "{err}"
    );
    // report and summarize of a folder that has a header but no finished job
    let out = tmp.path().join("empty");
    std::fs::create_dir_all(&out).unwrap();
    let st = Study::from_spec(&study, spec(base.clone())).unwrap();
    tbi_study::results::ResultsDir::new(&out)
        .prepare(&st)
        .unwrap();
    for cmd in ["report", "summarize"] {
        let a = tbi().args([cmd, out.to_str().unwrap()]).assert().code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(err.contains("no finished jobs"), "{cmd}: {err}");
        assert!(!out.join("report.html").exists() && !out.join("summary.csv").exists());
    }
}

/// The envelope of a study: each metric's worst value over all jobs, from the job that gives
/// it (checked against the records independently), with the time of the peak in that job.
#[test]
fn the_envelope_names_the_job_and_the_time_of_each_worst_value() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    run_study(tmp.path(), "s.json", &small_study(), &out).success();
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let recs = records(&out);
    let env = summary["envelope"].as_array().unwrap();
    for (metric, time, worst_is_min) in [
        ("daf", Some("time_of_max_deflection_s"), false),
        (
            "max_car_body_accel_m_s2",
            Some("time_of_max_car_body_accel_s"),
            false,
        ),
        (
            "min_contact_force_n",
            Some("time_of_min_contact_force_s"),
            true,
        ),
        ("sperling_wz", None, false),
    ] {
        let e = env.iter().find(|e| e["metric"] == metric).expect(metric);
        let (key, best) = recs
            .iter()
            .map(|(k, r)| (k, r["summary"][metric].as_f64().unwrap()))
            .fold((None, f64::NAN), |(bk, bv), (k, v)| {
                let better = bv.is_nan() || if worst_is_min { v < bv } else { v > bv };
                if better {
                    (Some(k), v)
                } else {
                    (bk, bv)
                }
            });
        assert_eq!(e["value"].as_f64().unwrap(), best, "{metric}");
        let rec = &recs[key.unwrap()];
        assert_eq!(e["value"], rec["summary"][metric], "{metric}");
        assert_eq!(e["sample"], rec["sample"], "{metric}");
        assert_eq!(e["params"], rec["params"], "{metric}");
        match time {
            Some(t) => assert_eq!(e["time_s"], rec["summary"][t], "{metric}"),
            None => assert!(e["time_s"].is_null()),
        }
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Envelope of the study"));
}

/// Spans and continuity as study axes: every job runs on its own bridge (the spans and their
/// starts in its summary), the report draws the DAF of every span, and a job equals
/// `tbi simulate` of its case.
#[test]
fn spans_and_continuity_are_study_axes() {
    let dir = tempfile::tempdir().unwrap();
    let s = json!({
        "name": "spans", "seed": 1,
        "base": {"bridge": {"modes": 4}, "vehicle": {"cars": 1}, "solver": {"dt_s": 1e-3}},
        "grid": [
            {"path": "bridge.spans_m", "values": [[30.0], [20.0, 25.0], [15.0, 15.0, 15.0]]},
            {"path": "bridge.continuity", "values": ["simply_supported", "continuous"]},
            {"path": "speed_m_s", "values": [50.0, 70.0]}
        ]
    });
    let out = dir.path().join("out");
    run_study(dir.path(), "s.json", &s, &out).success();
    let recs = records(&out);
    assert_eq!(recs.len(), 12);
    for r in recs.values() {
        let spans = r["params"]["bridge.spans_m"].as_array().unwrap();
        let got = r["summary"]["spans"].as_array().unwrap();
        assert_eq!(got.len(), spans.len());
        let mut start = 0.0;
        for (g, l) in got.iter().zip(spans) {
            assert_eq!(g["start_m"].as_f64().unwrap(), start);
            assert_eq!(g["length_m"], *l);
            assert!(g["daf"].as_f64().unwrap() > 0.9);
            start += l.as_f64().unwrap();
        }
        // modes: 4 per span of a series, 4 for a continuous beam (one span: 4)
        let n = r["summary"]["modes_hz"].as_array().unwrap().len();
        let continuous = r["params"]["bridge.continuity"] == "continuous" && spans.len() > 1;
        assert_eq!(n, if continuous { 4 } else { 4 * spans.len() });
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("DAF of each span") && out.join("plots/daf_per_span.svg").exists());
    // one job against tbi simulate of the same case
    let r = recs
        .values()
        .find(|r| r["params"]["bridge.spans_m"].as_array().unwrap().len() == 3)
        .unwrap();
    let case = json!({
        "speed_m_s": r["params"]["speed_m_s"],
        "bridge": {"modes": 4, "spans_m": r["params"]["bridge.spans_m"],
                   "continuity": r["params"]["bridge.continuity"]},
        "vehicle": {"cars": 1}, "solver": {"dt_s": 1e-3}
    });
    let c = write(dir.path(), "case.json", &case);
    let sim = dir.path().join("sim");
    tbi()
        .args([
            "simulate",
            c.to_str().unwrap(),
            "--out",
            sim.to_str().unwrap(),
        ])
        .assert()
        .success();
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(sim.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary, r["summary"]);
}

/// Batching is a way of running, not part of the results: a study run job by job, in batches of
/// 2 and of 32, on 1 and 2 threads, gives the same records and byte-identical summaries; run
/// through the unbatched solver (`--batch 0`) its numbers are the same within 1e-12 relative
/// (the rough jobs: base passage plus scaled unit response against a direct integration;
/// measured 1.0e-13).
#[test]
fn batch_size_and_threads_do_not_change_a_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let study = write(tmp.path(), "s.json", &small_study());
    let mut outs = Vec::new();
    for (batch, threads) in [("1", "1"), ("2", "2"), ("32", "1"), ("32", "2")] {
        let d = tmp.path().join(format!("b{batch}-t{threads}"));
        tbi()
            .args([
                "run",
                study.to_str().unwrap(),
                "--out",
                d.to_str().unwrap(),
                "--batch",
                batch,
                "--threads",
                threads,
                "-q",
            ])
            .assert()
            .success();
        outs.push(d);
    }
    let want = records(&outs[0]);
    assert_eq!(want.len(), 21);
    for d in &outs[1..] {
        assert_eq!(records(d), want, "{}", d.display());
        for f in ["summary.csv", "summary.json", "jobs.jsonl"] {
            assert!(
                std::fs::read(d.join(f)).unwrap() == std::fs::read(outs[0].join(f)).unwrap(),
                "{}: {f} differs from the run job by job",
                d.display()
            );
        }
    }
    let direct = tmp.path().join("unbatched");
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            direct.to_str().unwrap(),
            "--batch",
            "0",
            "-q",
        ])
        .assert()
        .success();
    let got = records(&direct);
    assert_eq!(got.len(), want.len());
    // the largest relative difference of the numbers of two values of the same shape
    fn diff(a: &Value, b: &Value) -> f64 {
        match (a, b) {
            (Value::Number(x), Value::Number(y)) => {
                let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                if x == y {
                    0.0
                } else {
                    (x - y).abs() / x.abs().max(y.abs())
                }
            }
            (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
                x.iter().zip(y).map(|(x, y)| diff(x, y)).fold(0.0, f64::max)
            }
            (Value::Object(x), Value::Object(y)) if x.len() == y.len() => x
                .iter()
                .map(|(k, v)| y.get(k).map_or(f64::INFINITY, |w| diff(v, w)))
                .fold(0.0, f64::max),
            _ if a == b => 0.0,
            _ => f64::INFINITY,
        }
    }
    let worst = want
        .iter()
        .map(|(key, r)| diff(&r["summary"], &got[key]["summary"]))
        .fold(0.0, f64::max);
    assert!(worst <= 1e-12, "unbatched vs batched: {worst:e}");
    // a batch size out of range is refused before anything runs
    let bad = tmp.path().join("bad");
    tbi()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            bad.to_str().unwrap(),
            "--batch",
            "1025",
        ])
        .assert()
        .code(2);
    assert!(!bad.exists());
}

/// The batches of a study: the jobs of one family (all but the roughness equal) together, in
/// sample order, at most `max` each, halved until every worker has one; shards take whole batches.
#[test]
fn batches_hold_one_family_and_shards_take_whole_batches() {
    let s = Study::from_spec(Path::new("s.json"), spec(small_study())).unwrap();
    // per speed: the smooth point (no lead-in) alone, classes 4 and 5 one family
    let families: std::collections::BTreeSet<usize> = s.point_family.iter().copied().collect();
    assert_eq!(families.len(), 6);
    let all: Vec<usize> = (0..s.job_count()).collect();
    for (max, workers) in [(1, 1), (4, 1), (32, 1), (32, 8), (32, 40)] {
        let b = s.batches(&all, max, workers);
        let mut seen: Vec<usize> = b.concat();
        seen.sort_unstable();
        assert_eq!(seen, all, "max {max}, workers {workers}: every job once");
        for batch in &b {
            assert!(!batch.is_empty() && batch.len() <= max);
            let order = |j: usize| (s.job(j).sample, j);
            assert!(
                batch.windows(2).all(|w| order(w[0]) < order(w[1])),
                "sample order"
            );
            let f = s.point_family[s.job(batch[0]).point];
            assert!(batch.iter().all(|&j| s.point_family[s.job(j).point] == f));
        }
        let expect = match (max, workers) {
            (1, _) => 21,
            (4, _) => 3 + 3 * 2, // three singles, three families of 6 in 4 + 2
            (32, 1) => 6,
            (32, 8) => 8, // 6, then two of the families of 6 halved (3 + 3)
            _ => 21,      // halved down to single jobs
        };
        assert_eq!(b.len(), expect, "max {max}, workers {workers}");
    }
    // shards: every job in one shard, and no batch of a shard split over two
    let shards = s.shards(2);
    let mut seen: Vec<usize> = shards.concat();
    seen.sort_unstable();
    assert_eq!(seen, all);
    for batch in s.batches(&all, tbi_study::runner::DEFAULT_BATCH, 2) {
        let holder = shards.iter().position(|sh| sh.contains(&batch[0])).unwrap();
        assert!(batch.iter().all(|j| shards[holder].contains(j)));
    }
}

#[test]
fn force_outputs_and_running_safety_reach_the_statistics() {
    // the metrics of nested summary parts: each point's statistics equal the records' value
    // (one job a point), and a point without them reads null, not a number of another passage
    let tmp = tempfile::tempdir().unwrap();
    let study = json!({
        "name": "nested metrics", "seed": 1,
        "base": {"bridge": {"span_m": 15.0, "modes": 4}, "vehicle": {"train": "HSLM-A1"}},
        "grid": [
            {"path": "speed_m_s", "values": [70.0, 90.0]},
            {"path": "solver.force_outputs", "values": [true, false]}
        ]
    });
    let out = tmp.path().join("forces");
    run_study(tmp.path(), "forces.json", &study, &out).success();
    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let recs = records_by_key(&out.join("jobs.jsonl"));
    let mut seen = 0;
    for p in summary["points"].as_array().unwrap() {
        let st = &p["stats"];
        let rec = recs.values().find(|r| r["params"] == p["params"]).unwrap();
        let forces = rec["summary"]["forces"].as_array();
        match forces {
            Some(f) => {
                seen += 1;
                let of = |id: &str| {
                    f.iter().find(|x| x["id"] == id).unwrap()["max"]
                        .as_f64()
                        .unwrap()
                };
                assert_eq!(
                    st["max_span_bending_moment_n_m"]["mean"].as_f64().unwrap(),
                    of("bending_moment_span1")
                );
                let reaction = of("reaction_support1").max(of("reaction_support2"));
                assert_eq!(st["max_reaction_n"]["mean"].as_f64().unwrap(), reaction);
                assert!(st["max_shear_n"]["mean"].as_f64().unwrap() > 0.0);
                // one span: no inner support
                assert!(st["min_support_bending_moment_n_m"]["mean"].is_null());
                // and every output's own extremes, each a metric of its own with its unit
                for x in f {
                    let (id, unit) = (x["id"].as_str().unwrap(), x["unit"].as_str().unwrap());
                    let u = if unit == "N" { "n" } else { "n_m" };
                    for side in ["max", "min"] {
                        assert_eq!(
                            st[format!("{id}_{side}_{u}")]["mean"],
                            x[side],
                            "{id} {side}"
                        );
                    }
                }
            }
            None => {
                assert!(st["max_span_bending_moment_n_m"]["mean"].is_null(), "{p}");
                assert!(st["bending_moment_span1_max_n_m"]["mean"].is_null(), "{p}");
            }
        }
        assert!(st["max_wheel_unloading_ratio"]["mean"].is_null());
    }
    assert_eq!(seen, 2);
    // the force outputs' metrics follow the registry's, in the summary's order of the outputs
    let names: Vec<&str> = summary["metrics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    let first = names
        .iter()
        .position(|n| *n == "bending_moment_span1_max_n_m")
        .expect("a force output's metric");
    assert_eq!(names[first + 1], "bending_moment_span1_min_n_m");
    assert_eq!(first, tbi_solver::metrics::METRICS.len());
    // their columns in summary.csv, and the envelope's worst over the study
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .contains("shear_span1_left_min_n_mean"));
    let env = summary["envelope"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["metric"] == "reaction_support2_max_n")
        .unwrap();
    let worst = recs
        .values()
        .filter_map(|r| r["summary"]["forces"].as_array())
        .flatten()
        .filter(|x| x["id"] == "reaction_support2")
        .map(|x| x["max"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(env["value"].as_f64().unwrap(), worst);
    assert_eq!(env["worst"], "max");
    // a contact law: the running safety's numbers
    let study = json!({
        "name": "running safety", "seed": 1,
        "base": {"speed_m_s": 60.0, "bridge": {"span_m": 15.0, "modes": 4},
                 "vehicle": {"model": "sprung_mass"},
                 "track": {"defects": {"depth_m": 0.004, "length_m": 1.0, "first_m": 6.0, "count": 1}}},
        "grid": [{"path": "contact.model", "values": ["rigid", "hertz"]}]
    });
    let out = tmp.path().join("contact");
    run_study(tmp.path(), "contact.json", &study, &out).success();
    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let recs = records_by_key(&out.join("jobs.jsonl"));
    let mut with_law = 0;
    for p in summary["points"].as_array().unwrap() {
        let st = &p["stats"]["max_wheel_unloading_ratio"]["mean"];
        let rec = recs.values().find(|r| r["params"] == p["params"]).unwrap();
        match rec["summary"]["running_safety"].as_object() {
            Some(rs) => {
                with_law += 1;
                let want = rs["max_wheel_unloading_ratio"].as_f64().unwrap();
                assert!(want > 0.0);
                assert_eq!(st.as_f64().unwrap(), want);
            }
            None => assert!(st.is_null(), "{p}"),
        }
    }
    assert_eq!(with_law, 1, "the Hertz point has its running safety");
}
