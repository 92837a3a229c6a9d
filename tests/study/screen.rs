//! `tbi screen`: the two stages against each other, determinism over threads, and the
//! catalogue errors (exit 2 naming file, row and column, nothing written).

use serde_json::{json, Value};

use crate::common::{tbi, write_text as write};

const BRIDGES: &str = "id,span_m,mass_per_length_kg_m,first_frequency_hz,damping_ratio
S10,10.0,10000.0,8.0,0.024
S15,15.0,12000.0,5.5,0.0135
S20,20.0,14000.0,4.0,0.01
S30,30.0,18000.0,3.3,0.01
";

/// Three formations: a regular articulated train (resonant), a short one, a conventional one.
fn trains_csv() -> String {
    let mut s = String::from("formation,position_m,load_n\n");
    for b in 0..12 {
        for a in [0.0, 3.0] {
            s += &format!("ART,{:.3},180000.0\n", b as f64 * 18.7 + a);
        }
    }
    for a in [0.0, 2.5, 15.0, 17.5] {
        s += &format!("SHORT,{a:.3},160000.0\n");
    }
    for c in 0..8 {
        for a in [0.0, 2.5, 21.0, 23.5] {
            s += &format!("CONV,{:.3},150000.0\n", c as f64 * 26.4 + a);
        }
    }
    s
}

#[test]
fn the_signature_stage_clears_no_pair_that_fails_exactly_and_threads_change_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let bridges = write(tmp.path(), "bridges.csv", BRIDGES);
    let trains = write(tmp.path(), "trains.csv", &trains_csv());
    let run = |out: &str, threads: &str| {
        tbi()
            .args([
                "screen",
                "--line-speed-km-h",
                "200",
                "--all-exact",
                "-q",
                "--threads",
                threads,
            ])
            .arg("--bridges")
            .arg(&bridges)
            .arg("--trains")
            .arg(&trains)
            .args(["--train", "HSLM-A3"])
            .arg("--out")
            .arg(tmp.path().join(out))
            .assert()
    };
    let code = run("a", "2").get_output().status.code();
    assert!(matches!(code, Some(0) | Some(1)), "{code:?}");
    run("b", "1");
    let (a, b) = (
        std::fs::read(tmp.path().join("a/screen.csv")).unwrap(),
        std::fs::read(tmp.path().join("b/screen.csv")).unwrap(),
    );
    assert_eq!(a, b, "the matrix depends on the threads");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("a/screen.json")).unwrap())
            .unwrap();
    assert_eq!(s["pairs"], 16);
    assert_eq!(s["cleared_by_signature_but_failing_exactly"], 0, "{s:#}");
    // every pair ran exactly (--all-exact): the estimate over the exact value, the stage the
    // estimate decided
    let mut rdr = csv::Reader::from_path(tmp.path().join("a/screen.csv")).unwrap();
    let heads = rdr.headers().unwrap().clone();
    let col = |n: &str| heads.iter().position(|h| h == n).unwrap();
    let mut fails = 0;
    for r in rdr.records() {
        let r = r.unwrap();
        let exact: f64 = r[col("exact_max_deck_accel_m_s2")].parse().unwrap();
        let est: f64 = r[col("estimate_m_s2")].parse().unwrap();
        assert!(exact > 0.0 && est > 0.0);
        if &r[col("verdict")] == "fail" {
            fails += 1;
            assert_eq!(&r[col("stage")], "exact");
        }
        if &r[col("stage")] == "signature" {
            assert!(est * 1.6 <= 3.5 && exact <= 3.5, "{r:?}");
        }
    }
    assert_eq!(fails, s["failed"].as_u64().unwrap());
    for f in ["report.md", "screen_heatmap.svg"] {
        assert!(tmp.path().join("a").join(f).exists(), "{f}");
    }
}

#[test]
fn bad_catalogues_exit_2_naming_file_row_and_column_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let trains = write(tmp.path(), "trains.csv", &trains_csv());
    let good = write(tmp.path(), "good.csv", BRIDGES);
    let cases: [(&str, &str, &[&str]); 4] = [
        (
            "missing.csv",
            "id,span_m,mass_per_length_kg_m,damping_ratio\nA,10.0,1.0e4,0.02\n",
            &["missing.csv", "`first_frequency_hz`", "missing"],
        ),
        (
            "negative.csv",
            "id,span_m,mass_per_length_kg_m,first_frequency_hz,damping_ratio\nA,10.0,1.0e4,8.0,0.02\nB,-3.0,1.0e4,8.0,0.02\n",
            &["negative.csv", "row 3", "`span_m`", "-3", "accepted"],
        ),
        (
            "duplicate.csv",
            "id,span_m,mass_per_length_kg_m,first_frequency_hz,damping_ratio\nA,10.0,1.0e4,8.0,0.02\nA,12.0,1.0e4,7.0,0.02\n",
            &["duplicate.csv", "row 3", "`id`", "row 2"],
        ),
        (
            "unknown.csv",
            "id,span_m,mass_per_length_kg_m,first_frequency_hz,damping_ratio,colour\nA,10.0,1.0e4,8.0,0.02,red\n",
            &["unknown.csv", "`colour`", "not known"],
        ),
    ];
    for (name, text, needles) in cases {
        let bad = write(tmp.path(), name, text);
        let out = tmp.path().join(format!("out_{name}"));
        let a = tbi()
            .args(["screen", "--line-speed-km-h", "200"])
            .arg("--bridges")
            .arg(&bad)
            .arg("--trains")
            .arg(&trains)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        for n in needles {
            assert!(err.contains(n), "{name}: `{n}` not in {err}");
        }
        assert!(!out.exists(), "{name}: something was written");
    }
    // an axle file with decreasing positions, in a folder of formations
    let dir = tmp.path().join("formations");
    std::fs::create_dir(&dir).unwrap();
    write(&dir, "ok.csv", "position_m,load_n\n0.0,1.5e5\n2.5,1.5e5\n");
    write(
        &dir,
        "back.csv",
        "position_m,load_n\n0.0,1.5e5\n5.0,1.5e5\n4.0,1.5e5\n",
    );
    let out = tmp.path().join("out_back");
    let a = tbi()
        .args(["screen", "--line-speed-km-h", "200"])
        .arg("--bridges")
        .arg(&good)
        .arg("--trains")
        .arg(&dir)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    for n in ["back.csv", "row 4", "`position_m`", "front to rear"] {
        assert!(err.contains(n), "`{n}` not in {err}");
    }
    assert!(!out.exists());
}

#[test]
fn three_shards_merged_are_the_unsharded_matrix_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let bridges = write(tmp.path(), "bridges.csv", BRIDGES);
    let trains = write(tmp.path(), "trains.csv", &trains_csv());
    let screen = |out: &str, extra: &[&str]| {
        tbi()
            .args(["screen", "--line-speed-km-h", "200", "-q"])
            .arg("--bridges")
            .arg(&bridges)
            .arg("--trains")
            .arg(&trains)
            .arg("--out")
            .arg(tmp.path().join(out))
            .args(extra)
            .assert()
    };
    screen("whole", &[]);
    for i in 0..3 {
        screen("sharded", &["--shard", &format!("{i}/3")]).success();
    }
    // a merge of the shards of other options is refused, naming the shard
    let a = screen("sharded", &["--merge", "--margin", "2.0"]).code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("other catalogues or options"));
    screen("sharded", &["--merge"]);
    let (a, b) = (
        std::fs::read(tmp.path().join("whole/screen.csv")).unwrap(),
        std::fs::read(tmp.path().join("sharded/screen.csv")).unwrap(),
    );
    assert_eq!(a, b, "sharded screen differs");
    // a missing shard is named
    std::fs::remove_file(tmp.path().join("sharded/shards/1.json")).unwrap();
    let a = screen("sharded", &["--merge"]).code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("shard 1 of 3 missing"));
}

/// Catalogues as study axes: every bridge of a bridge CSV × every formation of a train
/// catalogue, each job the exact passage of that formation on that bridge (its peak against a
/// case written out by hand), labelled by id and name; a bad catalogue is exit 2 naming the
/// file, row and column, nothing written.
#[test]
fn catalogues_are_study_axes() {
    use crate::common::{records, run_study, write_text};
    let tmp = tempfile::tempdir().unwrap();
    write_text(
        tmp.path(),
        "bridges.csv",
        "id,span_m,mass_per_length_kg_m,first_frequency_hz,damping_ratio\n\
         B1,12.0,9000.0,8.0,0.02\nB2,21.5,14000.0,4.6,0.015\n",
    );
    write_text(
        tmp.path(),
        "trains.csv",
        "formation,position_m,load_n\nT1,0.0,180000.0\nT1,2.5,180000.0\nT1,14.0,160000.0\n\
         T2,0.0,200000.0\nT2,3.0,200000.0\n",
    );
    let study = json!({
        "name": "catalogues", "seed": 1,
        "base": {"bridge": {"modes": 4}},
        "grid": [
            {"path": "bridge", "catalogue": "bridges.csv"},
            {"path": "vehicle.train", "catalogue": "trains.csv"},
            {"path": "speed_m_s", "values": [55.0]}
        ]
    });
    let out = tmp.path().join("out");
    run_study(tmp.path(), "cat.json", &study, &out).success();
    let recs = records(&out.join("jobs.jsonl"));
    assert_eq!(recs.len(), 4);
    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["axes"][0]["labels"], json!(["B1", "B2"]));
    assert_eq!(summary["axes"][1]["labels"], json!(["T1", "T2"]));
    // B2 × T1 by hand
    let rec = recs
        .iter()
        .find(|r| {
            r["params"]["bridge"]["span_m"] == json!(21.5)
                && r["params"]["vehicle"]["units"][0]["axles_m"] == json!([0.0, 2.5, 14.0])
        })
        .expect("the B2 × T1 job");
    let case: tbi_solver::Case = serde_json::from_value(json!({
        "speed_m_s": 55.0,
        "bridge": {"modes": 4, "span_m": 21.5, "mass_per_length_kg_m": 14000.0,
                   "first_frequency_hz": 4.6, "damping_ratio": 0.015},
        "vehicle": {"model": "train", "units": [{"type": "axles", "axles_m": [0.0, 2.5, 14.0],
                    "loads_n": [180000.0, 180000.0, 160000.0]}]}
    }))
    .unwrap();
    let want = tbi_solver::simulate(&case).unwrap();
    assert_eq!(
        rec["summary"]["max_deck_accel_en1990_m_s2"]
            .as_f64()
            .unwrap(),
        want.max_deck_accel_en1990_m_s2
    );
    // a catalogue without its `damping_ratio` column, and one on a path it cannot fill
    write_text(
        tmp.path(),
        "bad.csv",
        "id,span_m,mass_per_length_kg_m,first_frequency_hz\nB1,12.0,9000.0,8.0\n",
    );
    for (axis, words) in [
        (
            json!({"path": "bridge", "catalogue": "bad.csv"}),
            "damping_ratio",
        ),
        (
            json!({"path": "speed_m_s", "catalogue": "bridges.csv"}),
            "fills `bridge`",
        ),
    ] {
        let study = json!({"name": "bad", "seed": 1, "base": {}, "grid": [axis]});
        let bad = tmp.path().join("bad_out");
        let a = run_study(tmp.path(), "bad.json", &study, &bad).code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(err.contains(words), "{err}");
        assert!(!bad.exists());
    }
}
