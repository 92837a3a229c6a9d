//! Monte Carlo with a stated confidence and uncertain design parameters, end to end: adaptive
//! rounds that give the same samples for any thread count, batch, kill and resume or shard
//! layout; the stopping rule against an independent Student-t computation; random
//! parameters in the records, common to the grid points, stratified under LHS; bad input;
//! extending a finished study in place.

use std::path::Path;
use std::process::Command as StdCommand;
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use statrs::distribution::{ContinuousCDF, StudentsT};
use tbi_study::design::Distribution;

use crate::common;
use common::{csv_rows, records_by_key, tbi, write_json as write};

fn run(study: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ];
    args.extend_from_slice(extra);
    tbi().args(args).assert().success();
}

/// Five speeds, class 4, rounds of 4 after 8, at most 24, until the mean DAF is known to
/// ±0.008: the points stop at different counts.
fn adaptive_study() -> Value {
    json!({
        "name": "adaptive", "seed": 5,
        "samples": {"min": 8, "max": 24, "batch": 4,
                    "until": [{"metric": "daf", "ci95_half_width": 0.008}]},
        "base": {"vehicle": {"cars": 1}, "bridge": {"modes": 6}, "track": {"random": {"class": 4}}},
        "grid": [{"path": "speed_m_s", "values": [40, 50, 60, 70, 80]}]
    })
}

/// The Student-t 95 % half-width of the mean of xs (n − 1 degrees of freedom).
fn half_width(xs: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let s = (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    StudentsT::new(0.0, 1.0, n - 1.0)
        .unwrap()
        .inverse_cdf(0.975)
        * s
        / n.sqrt()
}

#[test]
fn adaptive_rounds_stop_where_the_target_is_first_met_whatever_the_run_layout() {
    let tmp = tempfile::tempdir().unwrap();
    let study = write(tmp.path(), "a.json", &adaptive_study());
    // the plan states the least (first rounds) and the most jobs
    let a = tbi()
        .args(["plan", study.to_str().unwrap(), "--no-calibrate"])
        .assert()
        .success();
    let plan = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    assert!(
        plan.contains("40 jobs in the first rounds (the least), at most 120"),
        "{plan}"
    );
    let one = tmp.path().join("one");
    run(&study, &one, &["--threads", "1"]);
    let want = std::fs::read(one.join("summary.csv")).unwrap();

    // every point: met at the first complete round whose half-width is within the target, or
    // at max; checked against the records with an independent t quantile
    let recs = records_by_key(&one.join("jobs.jsonl"));
    let rows = csv_rows(&one.join("summary.csv"));
    let mut counts = Vec::new();
    for row in &rows {
        let speed: f64 = row["speed_m_s"].parse().unwrap();
        let mut daf: Vec<(u64, f64)> = recs
            .values()
            .filter(|r| r["params"]["speed_m_s"].as_f64() == Some(speed))
            .map(|r| {
                (
                    r["sample"].as_u64().unwrap(),
                    r["summary"]["daf"].as_f64().unwrap(),
                )
            })
            .collect();
        daf.sort_by_key(|x| x.0);
        let n = daf.len();
        assert_eq!(row["n_jobs"].parse::<usize>().unwrap(), n);
        assert!(daf.iter().enumerate().all(|(i, (s, _))| *s == i as u64));
        let xs: Vec<f64> = daf.iter().map(|x| x.1).collect();
        let rounds: Vec<usize> = (8..=24).step_by(4).collect();
        assert!(rounds.contains(&n), "{n} samples is not the end of a round");
        // no earlier round met the target
        for &k in rounds.iter().filter(|&&k| k < n) {
            assert!(
                half_width(&xs[..k]) > 0.008,
                "speed {speed}: met at {k} already"
            );
        }
        let h = half_width(&xs);
        // the summary's half-width equals the independent one (tbi rounds its t quantile to
        // 12 digits: ≤ 5e-12 relative, ≤ 1e-13 here)
        let got: f64 = row["daf_ci95_half_width"].parse().unwrap();
        assert!((got - h).abs() < 1e-12, "{got} vs {h}");
        match row["adaptive_state"].as_str() {
            "met" => assert!(h <= 0.008 && row["target_met"] == "true"),
            "max" => assert!(n == 24 && h > 0.008 && row["target_met"] == "false"),
            s => panic!("state {s}"),
        }
        counts.push(n);
    }
    assert!(
        counts.iter().min() < counts.iter().max(),
        "{counts:?}: rounds must differ"
    );

    // two threads with small batches: the same bytes
    let two = tmp.path().join("two");
    run(&study, &two, &["--threads", "2", "--batch", "3"]);
    assert_eq!(std::fs::read(two.join("summary.csv")).unwrap(), want);
    assert_eq!(
        std::fs::read(two.join("jobs.jsonl")).unwrap(),
        std::fs::read(one.join("jobs.jsonl")).unwrap()
    );

    // SIGKILL in the second round (after 45 records: the first rounds are 5 × 8), then resume
    let part = tmp.path().join("part");
    let bin = assert_cmd::cargo::cargo_bin("tbi");
    let mut child = StdCommand::new(&bin)
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            part.to_str().unwrap(),
            "-q",
            "--threads",
            "1",
            "--batch",
            "1",
        ])
        .spawn()
        .unwrap();
    let jobs = part.join("jobs.jsonl");
    let t0 = Instant::now();
    while std::fs::read_to_string(&jobs)
        .map(|t| t.lines().count())
        .unwrap_or(0)
        < 45
        && t0.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = std::fs::read_to_string(&jobs).unwrap().lines().count();
    assert!(
        kept < counts.iter().sum::<usize>(),
        "finished before the kill"
    );
    run(&study, &part, &[]);
    assert_eq!(std::fs::read(part.join("summary.csv")).unwrap(), want);

    // three shards, each running its points' rounds, then merged
    let sh = tmp.path().join("sharded");
    for i in 0..3 {
        run(&study, &sh, &["--shard", &format!("{i}/3")]);
    }
    tbi()
        .args(["merge", sh.to_str().unwrap()])
        .assert()
        .success();
    assert_eq!(std::fs::read(sh.join("summary.csv")).unwrap(), want);
    // summarize and report on the folder see the same rounds
    tbi()
        .args(["summarize", one.to_str().unwrap()])
        .assert()
        .success();
    assert_eq!(std::fs::read(one.join("summary.csv")).unwrap(), want);
}

#[test]
fn random_parameters_are_recorded_common_to_the_grid_points_and_stratified_by_lhs() {
    let tmp = tempfile::tempdir().unwrap();
    let damping = json!({"uniform": {"low": 0.01, "high": 0.03}});
    let mass = json!({"truncated_normal": {"mean": 15000.0, "std": 1500.0, "low": 12000.0, "high": 18000.0}});
    let n = 10;
    for design in ["mc", "lhs"] {
        let s = json!({
            "name": design, "seed": 3, "samples": n, "design": design,
            "base": {"vehicle": {"cars": 1}, "bridge": {"modes": 4}},
            "random_parameters": [
                {"path": "bridge.damping_ratio", "distribution": damping},
                {"path": "bridge.mass_per_length_kg_m", "distribution": mass}
            ],
            "grid": [{"path": "speed_m_s", "values": [50.0, 70.0]}]
        });
        let f = write(tmp.path(), &format!("{design}.json"), &s);
        let out = tmp.path().join(design);
        run(&f, &out, &[]);
        let recs = records_by_key(&out.join("jobs.jsonl"));
        // a smooth track with random parameters runs n samples per point
        assert_eq!(recs.len(), 2 * n);
        let value = |speed: f64, sample: u64, path: &str| -> f64 {
            let r = recs
                .values()
                .find(|r| r["params"]["speed_m_s"].as_f64() == Some(speed) && r["sample"] == sample)
                .unwrap();
            assert!(r["seed"].is_null(), "no roughness, no roughness seed");
            r["random"][path].as_f64().unwrap()
        };
        let dists: [Distribution; 2] = [
            serde_json::from_value(damping.clone()).unwrap(),
            serde_json::from_value(mass.clone()).unwrap(),
        ];
        for (k, path) in ["bridge.damping_ratio", "bridge.mass_per_length_kg_m"]
            .iter()
            .enumerate()
        {
            let xs: Vec<f64> = (0..n as u64).map(|i| value(50.0, i, path)).collect();
            // common random numbers: the same values at the other speed
            for (i, x) in xs.iter().enumerate() {
                assert_eq!(value(70.0, i as u64, path), *x);
            }
            let mut strata: Vec<usize> = xs
                .iter()
                .map(|&x| (dists[k].cdf(x) * n as f64).floor() as usize)
                .collect();
            strata.sort_unstable();
            strata.dedup();
            if design == "lhs" {
                assert_eq!(strata, (0..n).collect::<Vec<_>>(), "{path}");
            } else {
                // all ten strata hit by ten independent draws has probability 10!/10¹⁰ = 4e-4
                assert!(
                    strata.len() < n,
                    "MC fills the strata unevenly (this draw: {strata:?})"
                );
            }
        }
        // the columnar export carries them as columns
        tbi()
            .args(["export", out.to_str().unwrap(), "--format", "csv"])
            .assert()
            .success();
        for row in csv_rows(&out.join("jobs.csv")) {
            let r = &recs[&row["key"]];
            for path in ["bridge.damping_ratio", "bridge.mass_per_length_kg_m"] {
                let got: f64 = row[&format!("random.{path}")].parse().unwrap();
                assert_eq!(got, r["random"][path].as_f64().unwrap());
            }
        }
        // the parameters reach the model: the DAFs of the samples differ
        let dafs: Vec<f64> = recs
            .values()
            .map(|r| r["summary"]["daf"].as_f64().unwrap())
            .collect();
        assert!(dafs.iter().any(|d| *d != dafs[0]));
    }
}

#[test]
fn bad_adaptive_and_random_parameter_input_exits_2_naming_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let base = json!({"name": "bad", "seed": 1, "base": {"bridge": {"modes": 4}},
                      "grid": [{"path": "speed_m_s", "values": [50.0]}]});
    let cases: Vec<(Value, &str)> = vec![
        (
            json!({"samples": {"min": 1, "max": 10, "batch": 2, "until": [{"metric": "daf", "ci95_half_width": 0.01}]}}),
            "samples.min",
        ),
        (
            json!({"samples": {"min": 5, "max": 4, "batch": 2, "until": [{"metric": "daf", "ci95_half_width": 0.01}]}}),
            "samples.max",
        ),
        (
            json!({"samples": {"min": 5, "max": 10, "batch": 2, "until": [{"metric": "dafx", "ci95_half_width": 0.01}]}}),
            "`dafx` is not a metric",
        ),
        (
            json!({"samples": {"min": 5, "max": 10, "batch": 2, "until": [{"metric": "daf"}]}}),
            "samples.until[0]",
        ),
        (
            json!({"samples": {"min": 5, "max": 10, "batch": 2, "until": [{"metric": "daf", "ci95_half_width": -1.0}]}}),
            "finite and > 0",
        ),
        (
            json!({"random_parameters": [{"path": "speed_m_s", "distribution": {"uniform": {"low": 1.0, "high": 2.0}}}]}),
            "also set by the grid axis",
        ),
        (
            json!({"random_parameters": [{"path": "bridge.damping_ratio", "distribution": {"normal": {"mean": 0.02, "std": 0.0}}}]}),
            "random_parameters[0].distribution",
        ),
        (
            json!({"random_parameters": [{"path": "bridge.modes", "distribution": {"uniform": {"low": 4.0, "high": 8.0}}}]}),
            "random_parameters[0].path",
        ),
        (
            json!({"random_parameters": [{"path": "bridge.no_such_field", "distribution": {"uniform": {"low": 4.0, "high": 8.0}}}]}),
            "no_such_field",
        ),
        (json!({"design": "sobol"}), "unknown variant `sobol`"),
        (json!({"design": "lhs"}), "`random_parameters` is empty"),
        (
            json!({"design": "saltelli"}),
            "`random_parameters` is empty",
        ),
        (json!({"samples": 2.5}), "whole number"),
        (
            json!({"samples": {"min": 5, "max": 10, "batch": 2, "untill": []}}),
            "unknown field `untill`",
        ),
    ];
    for (i, (extra, needle)) in cases.into_iter().enumerate() {
        let mut s = base.clone();
        for (k, v) in extra.as_object().unwrap() {
            s[k] = v.clone();
        }
        let f = write(tmp.path(), &format!("b{i}.json"), &s);
        let out = tmp.path().join(format!("o{i}"));
        let a = tbi()
            .args([
                "run",
                f.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "-q",
            ])
            .assert()
            .code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(err.contains(needle), "case {i}: {err}");
        assert!(
            err.contains(&format!("b{i}.json")),
            "case {i} names the file: {err}"
        );
        assert!(!out.exists(), "case {i} wrote {}", out.display());
    }
}

#[test]
fn extending_the_fig6_study_runs_exactly_the_new_jobs_and_keeps_the_old_records() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let tmp = tempfile::tempdir().unwrap();
    // the committed results of the Fig. 6 study (make run regenerates them)
    let dir = tmp.path().join("fig6");
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["study.json", "jobs.jsonl"] {
        std::fs::copy(root.join("results/paper/fig06_09_10").join(f), dir.join(f)).unwrap();
    }
    let old_lines: Vec<String> = std::fs::read_to_string(dir.join("jobs.jsonl"))
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    let header_text = std::fs::read_to_string(dir.join("study.json")).unwrap();
    let old_head: Value = serde_json::from_str(&header_text).unwrap();
    let spec: Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("studies/paper/fig06_09_10.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(old_lines.len(), 1342);

    // refused: another base, a removed speed, fewer samples; the folder unchanged
    let refuse = |name: &str, edit: &dyn Fn(&mut Value), needle: &str| {
        let mut s = spec.clone();
        edit(&mut s);
        let f = write(tmp.path(), name, &s);
        let a = tbi()
            .args([
                "run",
                f.to_str().unwrap(),
                "--out",
                dir.to_str().unwrap(),
                "-q",
            ])
            .assert()
            .code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(err.contains(needle), "{name}: {err}");
        assert_eq!(
            std::fs::read_to_string(dir.join("study.json")).unwrap(),
            header_text,
            "{name} rewrote the header"
        );
        assert!(!dir.join("summary.csv").exists(), "{name} wrote a summary");
    };
    refuse(
        "base.json",
        &|s| s["base"]["bridge"]["modes"] = json!(10),
        "`base` differs",
    );
    refuse(
        "fewer_speeds.json",
        &|s| {
            s["grid"][0]["values"].as_array_mut().unwrap().pop();
        },
        "lacks the value 90",
    );
    refuse(
        "fewer_samples.json",
        &|s| s["samples"] = json!(10),
        "may only grow",
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("jobs.jsonl"))
            .unwrap()
            .lines()
            .count(),
        1342
    );

    // one more speed and 10 more samples: 22 speeds × 3 classes × 10 + (1 + 3 × 30) new jobs
    let mut ext = spec.clone();
    ext["grid"][0]["values"]
        .as_array_mut()
        .unwrap()
        .push(json!(95));
    ext["samples"] = json!(30);
    let f = write(tmp.path(), "extended.json", &ext);
    let a = tbi()
        .args([
            "run",
            f.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--threads",
            "2",
        ])
        .assert()
        .success();
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    let new_jobs = 22 * 3 * 10 + 1 + 3 * 30;
    assert!(
        err.contains(&format!(
            "{} jobs ({new_jobs} run now, 1342 already done)",
            1342 + new_jobs
        )),
        "{err}"
    );
    let text = std::fs::read_to_string(dir.join("jobs.jsonl")).unwrap();
    let lines: std::collections::HashSet<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1342 + new_jobs);
    for l in &old_lines {
        assert!(
            lines.contains(l.as_str()),
            "an old record changed: {}",
            &l[..60]
        );
    }
    let head: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).unwrap()).unwrap();
    assert_eq!(head["extends"], json!([old_head["study_hash"]]));
    // the extended folder equals a fresh run of the extended study
    let fresh = tmp.path().join("fresh");
    run(&f, &fresh, &["--threads", "2"]);
    assert_eq!(
        std::fs::read(fresh.join("summary.csv")).unwrap(),
        std::fs::read(dir.join("summary.csv")).unwrap()
    );
    assert_eq!(
        std::fs::read(fresh.join("jobs.jsonl")).unwrap(),
        std::fs::read(dir.join("jobs.jsonl")).unwrap()
    );
}

#[test]
fn an_adaptive_study_extends_to_a_higher_max_and_new_targets_but_not_an_lhs_sample_count() {
    let tmp = tempfile::tempdir().unwrap();
    let s = adaptive_study();
    let f = write(tmp.path(), "a.json", &s);
    let dir = tmp.path().join("a");
    run(&f, &dir, &[]);
    let before = records_by_key(&dir.join("jobs.jsonl"));
    // a higher max and a second, tighter target
    let mut ext = s.clone();
    ext["samples"]["max"] = json!(40);
    ext["samples"]["until"] = json!([{"metric": "daf", "ci95_half_width": 0.006},
                                     {"metric": "max_car_body_accel_m_s2", "ci95_half_width_rel": 0.2}]);
    let g = write(tmp.path(), "ext.json", &ext);
    run(&g, &dir, &[]);
    let after = records_by_key(&dir.join("jobs.jsonl"));
    assert!(after.len() > before.len());
    for (k, r) in &before {
        assert_eq!(&after[k], r);
    }
    let fresh = tmp.path().join("fresh");
    run(&g, &fresh, &[]);
    assert_eq!(
        std::fs::read(fresh.join("summary.csv")).unwrap(),
        std::fs::read(dir.join("summary.csv")).unwrap()
    );
    // an adaptive study may keep the history of a sample of a later round
    let mut keep = s.clone();
    keep["keep_history"] = json!([{"speed_m_s": 40.0, "sample": 20}]);
    let k = write(tmp.path(), "keep.json", &keep);
    tbi()
        .args(["plan", k.to_str().unwrap(), "--no-calibrate"])
        .assert()
        .success();
    // min and batch fixed; an LHS study's fixed count cannot grow
    let mut bad = s.clone();
    bad["samples"]["batch"] = json!(8);
    let h = write(tmp.path(), "bad.json", &bad);
    let a = tbi()
        .args([
            "run",
            h.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr)
        .contains("only `max` and `until` may change"));
    let lhs = json!({"name": "l", "seed": 1, "samples": 4, "design": "lhs",
        "base": {"vehicle": {"cars": 1}, "bridge": {"modes": 4}},
        "random_parameters": [{"path": "bridge.damping_ratio", "distribution": {"uniform": {"low": 0.01, "high": 0.03}}}],
        "grid": [{"path": "speed_m_s", "values": [50.0]}]});
    let l = write(tmp.path(), "l.json", &lhs);
    let ld = tmp.path().join("l");
    run(&l, &ld, &[]);
    let mut more = lhs.clone();
    more["samples"] = json!(8);
    let m = write(tmp.path(), "m.json", &more);
    let a = tbi()
        .args([
            "run",
            m.to_str().unwrap(),
            "--out",
            ld.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr)
        .contains("Latin hypercube spans all the samples"));
    // nor an adaptive LHS study's max when its last round is short (another hypercube)
    let mut short = lhs.clone();
    short["samples"] = json!({"min": 4, "max": 10, "batch": 4,
                              "until": [{"metric": "daf", "ci95_half_width": 1e-9}]});
    let sh = write(tmp.path(), "short.json", &short);
    let sd = tmp.path().join("short");
    run(&sh, &sd, &[]);
    assert_eq!(records_by_key(&sd.join("jobs.jsonl")).len(), 10);
    short["samples"]["max"] = json!(12);
    let sh2 = write(tmp.path(), "short2.json", &short);
    let a = tbi()
        .args([
            "run",
            sh2.to_str().unwrap(),
            "--out",
            sd.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("last round (2 samples)"));
}

#[test]
fn a_saltelli_study_gives_sobol_indices_equal_to_a_recomputation_from_its_records() {
    let tmp = tempfile::tempdir().unwrap();
    let n = 12usize;
    let s = json!({
        "name": "saltelli", "seed": 4, "samples": n, "design": "saltelli",
        "base": {"vehicle": {"cars": 1}, "bridge": {"modes": 4}, "track": {"random": {"class": 4}}},
        "random_parameters": [
            {"path": "bridge.damping_ratio", "distribution": {"uniform": {"low": 0.01, "high": 0.04}}},
            {"path": "bridge.mass_per_length_kg_m", "distribution": {"lognormal": {"mean": 25000.0, "std": 2500.0}}}
        ],
        "grid": [{"path": "speed_m_s", "values": [70.0]}]
    });
    let f = write(tmp.path(), "s.json", &s);
    let out = tmp.path().join("o");
    run(&f, &out, &[]);
    let recs = records_by_key(&out.join("jobs.jsonl"));
    let d = 2;
    assert_eq!(recs.len(), n * (d + 2));
    let mut by_sample: Vec<&Value> = recs.values().collect();
    by_sample.sort_by_key(|r| r["sample"].as_u64().unwrap());
    let paths = ["bridge.damping_ratio", "bridge.mass_per_length_kg_m"];
    let x = |r: &Value, k: usize| r["random"][paths[k]].as_f64().unwrap();
    let (mut ya, mut yb, mut yab) = (Vec::new(), Vec::new(), vec![Vec::new(); d]);
    for row in by_sample.chunks(d + 2) {
        let (a, b) = (row[0], row[1]);
        // one roughness per row (the seed of sample `row`); AB(i) is A with column i from B
        assert!(row.iter().all(|r| r["seed"] == a["seed"]));
        let b_row = row[0]["sample"].as_u64().unwrap() / (d as u64 + 2);
        assert_eq!(a["seed"], json!(tbi_study::study::sample_seed(4, b_row)));
        for i in 0..d {
            for k in 0..d {
                let want = if k == i { x(b, k) } else { x(a, k) };
                assert_eq!(x(row[2 + i], k), want);
            }
        }
        let daf = |r: &Value| r["summary"]["daf"].as_f64().unwrap();
        ya.push(daf(a));
        yb.push(daf(b));
        for i in 0..d {
            yab[i].push(daf(row[2 + i]));
        }
    }
    // Jansen's total and Saltelli's first-order estimators written out again
    let all: Vec<f64> = ya.iter().chain(&yb).copied().collect();
    let m = all.iter().sum::<f64>() / all.len() as f64;
    let v = all.iter().map(|y| (y - m).powi(2)).sum::<f64>() / (all.len() as f64 - 1.0);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let sob = &summary["points"][0]["sobol"]["daf"];
    assert_eq!(sob["rows"], json!(n));
    for i in 0..d {
        let total: f64 =
            (0..n).map(|r| (ya[r] - yab[i][r]).powi(2)).sum::<f64>() / (2.0 * n as f64) / v;
        let first: f64 = (0..n)
            .map(|r| (yb[r] - m) * (yab[i][r] - ya[r]))
            .sum::<f64>()
            / n as f64
            / v;
        let ix = &sob["indices"][paths[i]];
        // the same sums, possibly in another order: equal to rounding (12 terms of O(1e-3))
        assert!(
            (ix["total"]["value"].as_f64().unwrap() - total).abs() < 1e-12,
            "{ix}"
        );
        assert!(
            (ix["first"]["value"].as_f64().unwrap() - first).abs() < 1e-12,
            "{ix}"
        );
        let (lo, hi) = (
            ix["total"]["ci95_low"].as_f64().unwrap(),
            ix["total"]["ci95_high"].as_f64().unwrap(),
        );
        assert!(lo <= total && total <= hi && lo >= 0.0, "{ix}");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Sobol indices") && out.join("plots/sobol_daf_0.svg").exists());
    // the design needs random parameters and a fixed count
    let mut bad = s.clone();
    bad["samples"] = json!({"min": 4, "max": 8, "batch": 2, "until": [{"metric": "daf", "ci95_half_width": 0.1}]});
    let g = write(tmp.path(), "bad.json", &bad);
    let a = tbi()
        .args([
            "run",
            g.to_str().unwrap(),
            "--out",
            tmp.path().join("b").to_str().unwrap(),
            "-q",
        ])
        .assert()
        .code(2);
    assert!(
        String::from_utf8_lossy(&a.get_output().stderr).contains("fixed number of base samples")
    );
}

#[test]
fn a_merged_sharded_folder_extends_and_its_shards_then_refuse_the_new_study() {
    let tmp = tempfile::tempdir().unwrap();
    let s = json!({"name": "m", "seed": 2, "samples": 3,
        "base": {"vehicle": {"cars": 1}, "bridge": {"modes": 4}, "track": {"random": {"class": 4}}},
        "grid": [{"path": "speed_m_s", "values": [50.0, 60.0]}]});
    let f = write(tmp.path(), "s.json", &s);
    let dir = tmp.path().join("d");
    // unmerged shards: no extension
    run(&f, &dir, &["--shard", "0/2"]);
    let mut ext = s.clone();
    ext["samples"] = json!(5);
    let g = write(tmp.path(), "ext.json", &ext);
    let a = tbi()
        .args([
            "run",
            g.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "-q",
        ])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("merge them first"));
    run(&f, &dir, &["--shard", "1/2"]);
    tbi()
        .args(["merge", dir.to_str().unwrap()])
        .assert()
        .success();
    run(&g, &dir, &[]);
    assert_eq!(records_by_key(&dir.join("jobs.jsonl")).len(), 10);
    let a = tbi()
        .args([
            "run",
            g.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--shard",
            "0/2",
            "-q",
        ])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("cut for another study"));
}
