//! End-to-end tests of `tbi simulate` and `tbi validate` (the binary of crate tbi-study).
//!
//! Contract: `tbi simulate CASE.json --out DIR` writes DIR/summary.json and DIR/history.csv;
//! `--out -` prints the summary JSON on stdout; bad input exits with code 2, names the file and
//! the field (and the accepted range for range errors) on stderr, and writes nothing.

use std::path::Path;
use std::process::Command as StdCommand;

use serde_json::Value;

const SUMMARY_KEYS: [&str; 9] = [
    "daf",
    "max_midspan_deflection_m",
    "static_midspan_deflection_m",
    "max_midspan_accel_m_s2",
    "max_car_body_accel_m_s2",
    "max_car_body_pitch_accel_rad_s2",
    "min_contact_force_n",
    "contact_loss",
    "steps",
];

const HISTORY_COLUMNS: [&str; 7] = [
    "t_s",
    "midspan_deflection_m",
    "midspan_accel_m_s2",
    "car1_z_m",
    "car1_accel_m_s2",
    "car1_pitch_rad",
    "car1_pitch_accel_rad_s2",
];

/// A small smooth-track case: two cars at 70 m/s on the paper's bridge.
const SMOOTH_CASE: &str = r#"{ "speed_m_s": 70.0, "vehicle": { "model": "car10", "cars": 2 } }"#;

use crate::common;
use common::{tbi, write_text as write};

fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header line")
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|x| {
                    x.trim()
                        .parse::<f64>()
                        .unwrap_or_else(|e| panic!("bad number {x:?}: {e}"))
                })
                .collect::<Vec<f64>>()
        })
        .collect();
    (header, rows)
}

fn check_summary_keys(v: &Value) {
    let obj = v.as_object().expect("summary is a JSON object");
    for k in SUMMARY_KEYS {
        assert!(obj.contains_key(k), "summary lacks `{k}`: {v}");
    }
    for k in SUMMARY_KEYS
        .iter()
        .filter(|k| **k != "contact_loss" && **k != "steps")
    {
        assert!(
            obj[*k].is_f64() || obj[*k].is_i64() || obj[*k].is_u64(),
            "`{k}` is a number: {}",
            obj[*k]
        );
    }
    assert!(obj["contact_loss"].is_boolean());
    assert!(obj["steps"].is_u64());
}

#[test]
fn simulate_writes_summary_and_history() {
    let tmp = tempfile::tempdir().unwrap();
    let case_path = write(tmp.path(), "case.json", SMOOTH_CASE);
    let out = tmp.path().join("out");
    tbi()
        .arg("simulate")
        .arg(&case_path)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();

    // summary.json
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json written");
    let s: Value = serde_json::from_str(&text).expect("summary.json is JSON");
    check_summary_keys(&s);
    let f = |k: &str| s[k].as_f64().unwrap();
    assert!(f("daf") > 1.0 && f("daf") < 3.0, "daf {}", f("daf"));
    assert!(
        (f("daf") - f("max_midspan_deflection_m") / f("static_midspan_deflection_m")).abs() < 1e-12
    );
    assert!(f("static_midspan_deflection_m") > 1e-3 && f("static_midspan_deflection_m") < 3e-3);
    assert!(f("min_contact_force_n") > 0.0 && f("min_contact_force_n") < 134_765.0);
    assert_eq!(s["contact_loss"], Value::Bool(false));
    let steps = s["steps"].as_u64().unwrap();
    assert!(steps > 1000);

    // the same numbers as the library
    let case: tbi_solver::Case = serde_json::from_str(SMOOTH_CASE).unwrap();
    let lib = tbi_solver::simulate(&case).unwrap();
    assert_eq!(f("daf"), lib.daf);
    assert_eq!(f("max_car_body_accel_m_s2"), lib.max_car_body_accel_m_s2);
    assert_eq!(steps as usize, lib.steps);

    // history.csv
    let text = std::fs::read_to_string(out.join("history.csv")).expect("history.csv written");
    let (header, rows) = parse_csv(&text);
    for c in HISTORY_COLUMNS {
        assert!(
            header.iter().any(|h| h == c),
            "history lacks column {c}: {header:?}"
        );
    }
    assert!(header.iter().any(|h| h == "car2_accel_m_s2"), "{header:?}");
    assert!(rows.len() > 1000);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    let ic = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (it, iw, ia) = (ic("t_s"), ic("midspan_deflection_m"), ic("car1_accel_m_s2"));
    assert_eq!(
        rows[0][it], 0.0,
        "a smooth case starts with the first axle at the support, t = 0"
    );
    let dt = 2.5e-4;
    for (i, r) in rows.iter().enumerate().take(rows.len() - 1) {
        assert!(
            (r[it] - i as f64 * dt).abs() < 1e-9,
            "row {i}: t = {}",
            r[it]
        );
    }
    let duration = s["duration_s"].as_f64().unwrap_or((30.0 + 44.0) / 70.0);
    assert!((rows.last().unwrap()[it] - duration).abs() < 1e-9);
    // nominal rows bracket the summary peaks (the summary also sees event sub-steps)
    let wmax = rows.iter().map(|r| r[iw]).fold(f64::NEG_INFINITY, f64::max);
    let amax = rows.iter().map(|r| r[ia].abs()).fold(0.0, f64::max);
    assert!(wmax <= f("max_midspan_deflection_m") * (1.0 + 1e-12));
    assert!((wmax - f("max_midspan_deflection_m")).abs() < 1e-3 * wmax);
    assert!(
        amax <= f("max_car_body_accel_m_s2") * (1.0 + 1e-12)
            && amax > 0.5 * f("max_car_body_accel_m_s2")
    );
    // the car starts at rest
    assert_eq!(rows[0][ia], 0.0);
    assert_eq!(rows[0][iw], 0.0);
}

#[test]
fn simulate_out_dash_prints_json() {
    let tmp = tempfile::tempdir().unwrap();
    let case_path = write(tmp.path(), "case.json", SMOOTH_CASE);
    let assert = tbi()
        .current_dir(tmp.path())
        .arg("simulate")
        .arg(&case_path)
        .arg("--out")
        .arg("-")
        .assert()
        .success();
    let stdout = &assert.get_output().stdout;
    let s: Value = serde_json::from_slice(stdout).expect("stdout is exactly one JSON document");
    check_summary_keys(&s);
    let case: tbi_solver::Case = serde_json::from_str(SMOOTH_CASE).unwrap();
    let lib = tbi_solver::simulate(&case).unwrap();
    assert_eq!(s["daf"].as_f64().unwrap(), lib.daf);
    // nothing but the case file in the working directory (no folder named "-")
    let entries: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
}

#[test]
fn validate_exits_zero() {
    let assert = tbi().arg("validate").arg("--json").assert().success();
    let v: Value =
        serde_json::from_slice(&assert.get_output().stdout).expect("validate --json prints JSON");
    let checks = v.as_array().expect("a list of checks");
    assert!(checks.len() >= 5);
    for c in checks {
        assert_eq!(c["pass"], Value::Bool(true), "failed check: {c}");
    }
    tbi().arg("validate").assert().success().code(0);
}

/// Run `tbi simulate` on bad input and check the contract: exit 2, stderr names the file and
/// every string in `needles`, nothing written.
fn bad_input(name: &str, text: &str, needles: &[&str]) {
    for pre_existing in [false, true] {
        let tmp = tempfile::tempdir().unwrap();
        let case_path = write(tmp.path(), name, text);
        let out = tmp.path().join("out");
        if pre_existing {
            std::fs::create_dir(&out).unwrap();
        }
        let assert = tbi()
            .current_dir(tmp.path())
            .arg("simulate")
            .arg(&case_path)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(
            stderr.contains(name),
            "{name}: stderr does not name the file: {stderr}"
        );
        for n in needles {
            assert!(stderr.contains(n), "{name}: stderr lacks {n:?}: {stderr}");
        }
        if pre_existing {
            let left: Vec<_> = std::fs::read_dir(&out).unwrap().collect();
            assert!(
                left.is_empty(),
                "{name}: the out dir must stay empty, has {left:?}"
            );
        } else {
            assert!(!out.exists(), "{name}: the out dir must not be created");
        }
        // no stray files next to the case either
        let entries: Vec<_> = std::fs::read_dir(tmp.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            entries.len(),
            1 + pre_existing as usize,
            "{name}: {entries:?}"
        );
    }
}

#[test]
fn malformed_json_is_rejected() {
    bad_input(
        "malformed.json",
        r#"{ "speed_m_s": 60.0, "bridge": { "modes": 20 "#,
        &["line"],
    );
    bad_input("not_json.json", "speed = 60", &[]);
}

#[test]
fn a_case_must_be_a_json_object() {
    // serde would read a struct from an array of its fields in order: 60 m/s on a 20 m span
    bad_input(
        "positional.json",
        r#"[60, {"span_m": 20}]"#,
        &["must be a JSON object", "got an array"],
    );
    bad_input(
        "number.json",
        "60",
        &["must be a JSON object", "got a number"],
    );
}

#[test]
fn unknown_top_level_field_is_rejected() {
    bad_input(
        "unknown_top.json",
        r#"{ "speed_m_s": 60.0, "spam": 1 }"#,
        &["spam"],
    );
}

#[test]
fn unknown_nested_field_is_rejected() {
    bad_input(
        "unknown_nested.json",
        r#"{ "bridge": { "span_m": 30.0, "spam": 1 } }"#,
        &["bridge", "spam"],
    );
    bad_input(
        "unknown_deep.json",
        r#"{ "track": { "defects": { "depth_m": 0.005, "spam": true } } }"#,
        &["defects", "spam"],
    );
}

#[test]
fn wrong_type_is_rejected() {
    bad_input(
        "wrong_type.json",
        r#"{ "speed_m_s": "fast" }"#,
        &["speed_m_s"],
    );
}

#[test]
fn negative_speed_is_rejected() {
    bad_input(
        "negative_speed.json",
        r#"{ "speed_m_s": -10.0 }"#,
        &["speed_m_s", ">= 0", "-10"],
    );
}

#[test]
fn negative_span_is_rejected() {
    bad_input(
        "negative_span.json",
        r#"{ "bridge": { "span_m": -30.0 } }"#,
        &["bridge.span_m", "> 0", "-30"],
    );
}

#[test]
fn zero_modes_is_rejected() {
    bad_input(
        "zero_modes.json",
        r#"{ "bridge": { "modes": 0 } }"#,
        &["bridge.modes", "1..=1000"],
    );
}

#[test]
fn missing_case_file_is_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let assert = tbi()
        .arg("simulate")
        .arg(tmp.path().join("no_such_case.json"))
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(stderr.contains("no_such_case.json"), "{stderr}");
    assert!(!out.exists());
}

/// A crate of its own (`examples/library-call`, depending on `tbi-solver` by path) makes the
/// one-line `tbi_solver::simulate` call and gets the DAF `tbi simulate` writes, bit for bit.
#[test]
fn an_external_crate_gets_the_same_daf_as_the_cli() {
    let tmp = tempfile::tempdir().unwrap();
    let case_path = write(tmp.path(), "case.json", SMOOTH_CASE);
    let exe = Path::new(env!("CARGO_BIN_EXE_tbi")).with_file_name("tbi-library-call");
    assert!(
        exe.exists(),
        "{} is missing: build the workspace first (cargo build --release --workspace)",
        exe.display()
    );
    let lib = StdCommand::new(&exe).arg(&case_path).output().unwrap();
    assert!(
        lib.status.success(),
        "{}",
        String::from_utf8_lossy(&lib.stderr)
    );
    let daf_lib: f64 = String::from_utf8(lib.stdout)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let out = tbi()
        .arg("simulate")
        .arg(&case_path)
        .args(["--out", "-"])
        .assert()
        .success();
    let s: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let daf_cli = s["daf"].as_f64().unwrap();
    assert_eq!(
        daf_lib.to_bits(),
        daf_cli.to_bits(),
        "{daf_lib} vs {daf_cli}"
    );
}

/// A reader that closes the pipe early (`tbi validate --json | head -1`) is no error.
#[test]
fn a_closed_stdout_pipe_exits_quietly() {
    let mut child = StdCommand::new(env!("CARGO_BIN_EXE_tbi"))
        .args(["validate", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // close the read end before tbi writes
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {err}", out.status.code());
    assert!(!err.contains("error") && !err.contains("panicked"), "{err}");
}

/// `tbi --help` says what tbi does in one line and lists every command with one line each.
#[test]
fn help_says_what_tbi_does_and_lists_the_commands() {
    let out = tbi().arg("--help").assert().success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    let first = text.lines().next().unwrap();
    assert!(
        first.starts_with("tbi: ") && first.contains("bridge"),
        "{first}"
    );
    for cmd in [
        "simulate",
        "plan",
        "run",
        "merge",
        "slurm",
        "summarize",
        "paper",
        "report",
        "validate",
    ] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{cmd} ")))
            .unwrap_or_else(|| panic!("no line for {cmd} in:\n{text}"));
        assert!(line.trim().len() > cmd.len() + 10, "{line}");
    }
}

/// `tbi trains` lists the library; `tbi trains NAME --json` prints one train's axles from its
/// first axle and its loads; a case names a library train by `vehicle.train`.
#[test]
fn the_train_library_from_the_command_line() {
    let out = tbi().arg("trains").assert().success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    for n in 1..=10 {
        assert!(text.contains(&format!("HSLM-A{n} ")), "{text}");
    }
    assert!(text.contains("Shinkansen"));
    // an aligned table: every row's axle count ends where the header's `axles` ends
    let header: Vec<char> = text.lines().next().unwrap().chars().collect();
    let end = (0..header.len())
        .find(|&i| header[i..].starts_with(&['a', 'x', 'l', 'e', 's']))
        .unwrap()
        + 5;
    for line in text.lines().skip(1) {
        let c: Vec<char> = line.chars().collect();
        assert!(
            (c[end - 1].is_ascii_digit() || c[end - 1] == 'N')
                && c[end] == ' '
                && c[end - 7] == ' ',
            "axle column not aligned:\n{text}"
        );
    }
    let out = tbi()
        .args(["trains", "HSLM-A4", "--json"])
        .assert()
        .success();
    let v: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["name"], "HSLM-A4");
    let axles = v["axles_m"].as_array().unwrap();
    assert_eq!(axles.len(), 44);
    assert_eq!(axles[0].as_f64(), Some(0.0));
    assert_eq!(v["length_m"].as_f64(), Some(394.525));
    assert!(v["loads_n"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p.as_f64() == Some(190e3)));
    assert!(v["source"].as_str().unwrap().contains("EN 1991-2"));
    // `tbi trains NAME` of an unknown name says so, naming what the user wrote (no option)
    let a = tbi().args(["trains", "nope"]).assert().code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("train `nope` is not in the library") && !err.contains("--train"),
        "{err}"
    );
    // unknown train, and a train with other vehicle fields: exit 2 naming the field
    let tmp = tempfile::tempdir().unwrap();
    let bad = write(
        tmp.path(),
        "nob.json",
        r#"{"vehicle": {"train": "HSLM-B", "hslm_b": {"forces": 10}}}"#,
    );
    let a = tbi().arg("simulate").arg(&bad).assert().code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("vehicle.hslm_b.spacing_m: missing") && !err.contains("NaN"),
        "{err}"
    );
    let bad = write(
        tmp.path(),
        "bad.json",
        r#"{"vehicle": {"train": "Orient Express"}}"#,
    );
    let a = tbi().arg("simulate").arg(&bad).assert().code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("vehicle.train") && err.contains("HSLM-A1"),
        "{err}"
    );
    let bad = write(
        tmp.path(),
        "bad2.json",
        r#"{"vehicle": {"train": "HSLM-A1", "cars": 3}}"#,
    );
    let a = tbi().arg("simulate").arg(&bad).assert().code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("with `train`") && err.contains("also given: cars"),
        "{err}"
    );
    // the same from a study: a base `vehicle.cars` next to a `vehicle.train` axis is named
    let study = write(
        tmp.path(),
        "study.json",
        r#"{"name": "t", "seed": 1, "base": {"vehicle": {"cars": 3}},
            "grid": [{"path": "vehicle.train", "values": ["HSLM-A1"]}]}"#,
    );
    let a = tbi()
        .args(["plan", study.to_str().unwrap(), "--no-calibrate"])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("vehicle.train=HSLM-A1") || err.contains("HSLM-A1"),
        "{err}"
    );
    assert!(err.contains("also given: cars"), "{err}");
    // the paper's train through the library is the default vehicle, bit for bit
    let lib = write(
        tmp.path(),
        "lib.json",
        r#"{"speed_m_s": 70.0, "vehicle": {"train": "Shinkansen"}}"#,
    );
    let def = write(tmp.path(), "def.json", r#"{"speed_m_s": 70.0}"#);
    let run = |p: &Path| -> Value {
        let o = tbi()
            .arg("simulate")
            .arg(p)
            .args(["--out", "-"])
            .assert()
            .success();
        serde_json::from_slice(&o.get_output().stdout).unwrap()
    };
    assert_eq!(run(&lib), run(&def));
    // as moving forces: the static axle loads of the cars
    let mf = write(
        tmp.path(),
        "mf.json",
        r#"{"speed_m_s": 70.0, "vehicle": {"train": "Shinkansen", "model": "moving_force"}}"#,
    );
    let s = run(&mf);
    assert_eq!(s["static_axle_loads_n"], run(&def)["static_axle_loads_n"]);
    assert_eq!(s["cars"], serde_json::json!([]));
}

/// `tbi trains --check CASE.json` prints each Annex E limit and exits 1 when HSLM does not
/// cover the train.
#[test]
fn trains_check_reports_the_annex_e_limits() {
    let tmp = tempfile::tempdir().unwrap();
    let ok = write(tmp.path(), "ok.json", r#"{"vehicle": {"cars": 8}}"#);
    let out = tbi()
        .args(["trains", "--check"])
        .arg(&ok)
        .assert()
        .success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    for want in [
        "axle load P",
        "bogie axle spacing",
        "coach length",
        "train length",
        "HSLM covers",
    ] {
        assert!(text.contains(want), "{want}: {text}");
    }
    let heavy = write(
        tmp.path(),
        "heavy.json",
        r#"{"vehicle": {"body_mass_kg": 80000.0}}"#,
    );
    let out = tbi()
        .args(["trains", "--check"])
        .arg(&heavy)
        .assert()
        .code(1);
    let text = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    assert!(
        text.contains("NO") && text.contains("does not cover"),
        "{text}"
    );
}

#[test]
fn bad_bridges_of_several_spans_are_rejected() {
    for (name, json, parts) in [
        (
            "span_and_spans.json",
            r#"{ "bridge": { "span_m": 30.0, "spans_m": [30.0, 30.0] } }"#,
            &["bridge.spans_m", "not both"][..],
        ),
        (
            "negative_second_span.json",
            r#"{ "bridge": { "spans_m": [30.0, -5.0] } }"#,
            &["bridge.spans_m[1]", "> 0", "-5"][..],
        ),
        (
            "no_spans.json",
            r#"{ "bridge": { "spans_m": [] } }"#,
            &["bridge.spans_m", "1 to 100 spans"][..],
        ),
        (
            "per_span_mismatch.json",
            r#"{ "bridge": { "spans_m": [30.0, 30.0], "mass_per_length_kg_m": [1e4, 2e4, 3e4] } }"#,
            &["bridge.mass_per_length_kg_m", "3 values for 2 span(s)"][..],
        ),
        (
            "bad_per_span_value.json",
            r#"{ "bridge": { "spans_m": [30.0, 30.0], "youngs_modulus_pa": [3e10, 0.0] } }"#,
            &["bridge.youngs_modulus_pa[1]", "> 0"][..],
        ),
        (
            "damping_per_span_mismatch.json",
            r#"{ "bridge": { "spans_m": [30.0, 30.0], "damping_ratio": [0.02, 0.03, 0.04] } }"#,
            &["bridge.damping_ratio", "3 values for 2 spans"][..],
        ),
        (
            "frequency_of_two_spans.json",
            r#"{ "bridge": { "spans_m": [30.0, 30.0], "first_frequency_hz": 3.0 } }"#,
            &["bridge.first_frequency_hz", "one span"][..],
        ),
        (
            "unknown_continuity.json",
            r#"{ "bridge": { "spans_m": [30.0, 30.0], "continuity": "hinged" } }"#,
            &["continuity", "simply_supported", "continuous"][..],
        ),
        (
            "modes_and_max_frequency.json",
            r#"{ "bridge": { "modes": 10, "max_frequency_hz": 40.0 } }"#,
            &["bridge.max_frequency_hz", "not both"][..],
        ),
        (
            "max_frequency_keeps_nothing.json",
            r#"{ "bridge": { "spans_m": [30.0, 30.0], "continuity": "continuous", "max_frequency_hz": 1.0 } }"#,
            &["bridge.max_frequency_hz", "keeps no mode"][..],
        ),
        (
            "table_too_large.json",
            r#"{ "bridge": { "spans_m": [30.0, 30.0, 30.0], "continuity": "continuous", "modes": 1000 } }"#,
            &["bridge.modes", "MiB", "fewer modes"][..],
        ),
        (
            "too_many_modes.json",
            r#"{ "bridge": { "spans_m": [30.0, 30.0, 30.0], "modes": 400 } }"#,
            &["bridge.modes", "1200", "at most 1000"][..],
        ),
    ] {
        bad_input(name, json, parts);
    }
}

/// The text summary of a moving-force train over two spans: no car-body figure ("n/a", not a
/// zero) and the span that governs each peak, checked against the span lines it prints.
#[test]
fn the_text_summary_names_the_governing_span_and_says_na_without_car_bodies() {
    let tmp = tempfile::tempdir().unwrap();
    let case = write(
        tmp.path(),
        "two.json",
        r#"{ "speed_m_s": 40.0, "bridge": { "spans_m": [15.0, 25.0] },
             "vehicle": { "train": "HSLM-A1" } }"#,
    );
    let a = tbi().arg("simulate").arg(&case).assert().success();
    let text = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    assert!(
        text.contains("max car-body acceleration         n/a"),
        "{text}"
    );
    assert!(
        !text.contains("car-body acceleration         0.0000"),
        "{text}"
    );
    // the span lines: span, start, length, DAF, deflection, deck acceleration
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| l.starts_with("1 ") || l.starts_with("2 "))
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2, "{text}");
    let arg_max = |c: usize| if rows[1][c] > rows[0][c] { 2 } else { 1 };
    let line = text
        .lines()
        .find(|l| l.starts_with("governing span"))
        .unwrap();
    assert_eq!(
        line.split_whitespace()
            .skip(2)
            .collect::<Vec<_>>()
            .join(" "),
        format!(
            "DAF: span {}, deflection: span {}, deck acceleration: span {}",
            arg_max(3),
            arg_max(4),
            arg_max(5)
        )
    );
    // the longer span deflects more under the same train
    assert_eq!(arg_max(4), 2);
}

#[test]
fn trains_signature_table_json_plot_and_bridge_estimate() {
    let tmp = tempfile::tempdir().unwrap();
    // HSLM-A1: 18 coaches of d = 18 m: the undamped signature peaks at λ = d/k (all the
    // coach bogies in phase), far above its value between
    let out = tbi()
        .args(["trains", "HSLM-A1", "--signature", "--json"])
        .assert()
        .success();
    let v: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let lambda: Vec<f64> = v["wavelength_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let g0 = v["signature_undamped_n"].as_array().unwrap();
    let at = |l: f64| {
        let i = lambda.iter().position(|&x| (x - l).abs() < 1e-9).unwrap();
        g0[i].as_f64().unwrap()
    };
    assert!(at(18.0) > 3.0 * at(13.5), "{} vs {}", at(18.0), at(13.5));
    assert!(at(9.0) > 3.0 * at(13.5));
    assert_eq!(v["damping_ratio"].as_f64(), Some(0.01));
    // with a bridge: the estimate and its speed, inside 40 m/s … 1.2 V
    let bridge = write(
        tmp.path(),
        "b.json",
        r#"{"bridge": {"span_m": 20.0, "first_frequency_hz": 4.0, "damping_ratio": 0.015}}"#,
    );
    let svg = tmp.path().join("sig.svg");
    let out = tbi()
        .args([
            "trains",
            "HSLM-A1",
            "--signature",
            "--json",
            "--line-speed-km-h",
            "250",
        ])
        .arg("--bridge")
        .arg(&bridge)
        .arg("--plot")
        .arg(&svg)
        .assert()
        .success();
    let v: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let est = &v["bridge_estimate"];
    let speed = est["speed_m_s"].as_f64().unwrap();
    assert!(
        (40.0..=250.0 * 1.2 / 3.6 + 1e-9).contains(&speed),
        "{speed}"
    );
    assert!(est["max_midspan_accel_m_s2"].as_f64().unwrap() > 0.0);
    assert_eq!(est["damping_ratio"].as_f64(), Some(0.015));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    // bad input: exit 2, the option named
    let a = tbi()
        .args(["trains", "HSLM-A1", "--signature", "--damping-ratio", "1.5"])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("--damping-ratio"));
    let series = write(
        tmp.path(),
        "s.json",
        r#"{"bridge": {"spans_m": [20.0, 20.0]}}"#,
    );
    let a = tbi()
        .args(["trains", "HSLM-A1", "--signature", "--bridge"])
        .arg(&series)
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("one simply supported span"));
}

/// `track.profile_file`: a measured level read relative to the case file; a bad record (a
/// missing file, positions that go back, a level that is not a number, a missing column) exits
/// with code 2 naming the file, the row and the column, and writes nothing; a study reads it
/// once into its base and refuses an axis over it.
#[test]
fn a_measured_level_is_read_from_its_file_and_bad_records_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let mut rows = String::from("x_m,z_m\n");
    let mut x = -150.0f64;
    while x < 220.0 {
        let z = 0.003 * (2.0 * std::f64::consts::PI * x / 12.0).cos();
        rows += &format!("{x:.3},{z:.6e}\n");
        x += 0.25;
    }
    std::fs::create_dir(tmp.path().join("rec")).unwrap();
    write(&tmp.path().join("rec"), "line.csv", &rows);
    let case =
        r#"{"speed_m_s": 50.0, "vehicle": {"cars": 1}, "track": {"profile_file": "rec/line.csv"}}"#;
    let case_path = write(tmp.path(), "case.json", case);
    let out = tmp.path().join("out");
    tbi()
        .args(["simulate", case_path.to_str().unwrap(), "--out"])
        .arg(&out)
        .assert()
        .success();
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // a 12 m wave of 3 mm: σ = 3/√2 mm over whole periods, over the 30 m span a little off
    let sigma = s["track_sigma_d1_m"].as_f64().unwrap();
    assert!(
        (sigma / (0.003 / 2f64.sqrt()) - 1.0).abs() < 0.05,
        "{sigma}"
    );
    // a study reads the file into its base
    let study = r#"{"name": "measured", "seed": 1, "base": {"vehicle": {"cars": 1}, "track": {"profile_file": "rec/line.csv"}},
        "grid": [{"path": "speed_m_s", "values": [40.0, 50.0]}]}"#;
    let study_path = write(tmp.path(), "study.json", study);
    let sd = tmp.path().join("study_out");
    tbi()
        .args(["run", study_path.to_str().unwrap(), "-q", "--out"])
        .arg(&sd)
        .assert()
        .success();
    // the folder reopens from its header (which holds the numbers next to the file's name)
    tbi().args(["summarize"]).arg(&sd).assert().success();
    // resuming the study after its record changed is running another study: refused
    let mut changed: Vec<&str> = rows.lines().collect();
    changed[1] = "-150.000,0.01";
    write(
        &tmp.path().join("rec"),
        "line.csv",
        &(changed.join("\n") + "\n"),
    );
    let a = tbi()
        .args(["run", study_path.to_str().unwrap(), "-q", "--out"])
        .arg(&sd)
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(err.contains("`base` differs"), "{err}");
    println!("resumed after the record changed: {err}");
    write(&tmp.path().join("rec"), "line.csv", &rows);
    tbi()
        .args(["run", study_path.to_str().unwrap(), "-q", "--out"])
        .arg(&sd)
        .assert()
        .success();
    let axis = r#"{"name": "m", "seed": 1, "base": {"track": {"profile_file": "rec/line.csv"}},
        "grid": [{"path": "track.profile_file", "values": ["a.csv", "b.csv"]}]}"#;
    let axis_path = write(tmp.path(), "axis.json", axis);
    let a = tbi()
        .args(["plan", axis_path.to_str().unwrap()])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("track.profile_file") && err.contains("one study per record"),
        "{err}"
    );
    // bad records
    for (name, body, needles) in [
        (
            "back.csv",
            "x_m,z_m\n0.0,0.0\n0.5,0.001\n0.4,0.0\n",
            vec!["row 4", "x_m", "increase"],
        ),
        (
            "nan.csv",
            "x_m,z_m\n0.0,0.0\n0.5,NaN\n",
            vec!["row 3", "z_m", "not finite"],
        ),
        (
            "text.csv",
            "x_m,z_m\n0.0,0.0\n0.5,abc\n",
            vec!["row 3", "z_m", "`abc`"],
        ),
        ("cols.csv", "x,z\n0.0,0.0\n", vec!["no column `x_m`"]),
    ] {
        write(tmp.path(), name, body);
        let c = format!(r#"{{"track": {{"profile_file": "{name}"}}}}"#);
        let cp = write(tmp.path(), "bad_case.json", &c);
        let o = tmp.path().join(format!("out_{name}"));
        let a = tbi()
            .args(["simulate", cp.to_str().unwrap(), "--out"])
            .arg(&o)
            .assert()
            .code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(err.contains(name), "{name}: {err}");
        for n in needles {
            assert!(err.contains(n), "{name}: lacks {n:?}: {err}");
        }
        assert!(!o.exists(), "{name}: wrote {o:?}");
    }
    let c = write(
        tmp.path(),
        "missing.json",
        r#"{"track": {"profile_file": "none.csv"}}"#,
    );
    let a = tbi()
        .args(["simulate", c.to_str().unwrap(), "--out", "-"])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("none.csv") && err.contains("cannot read"),
        "{err}"
    );
}
