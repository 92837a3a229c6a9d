//! A study sharded over a real Slurm job array (`tbi slurm --submit`) gives exactly the results
//! of a local run. Needs a running cluster: the test is ignored by a plain `cargo test` (it
//! shows as ignored, not as passed); `scripts/slurm-test.sh` (called by `make test`) brings a
//! cluster up with its own SLURM_CONF and runs it with `--ignored`, or reports it SKIPPED.

use std::process::Command as StdCommand;
use std::time::{Duration, Instant};

use serde_json::json;

use crate::common;
use common::{records_by_key as records, tbi};

#[test]
#[ignore = "needs a Slurm cluster: scripts/slurm-test.sh (make test) runs it"]
fn a_study_as_a_4_shard_slurm_array_equals_a_local_run() {
    let a = array_equals_local(
        json!({
            "name": "slurm integration",
            "seed": 5, "samples": 4,
            "base": {"vehicle": {"cars": 2}, "bridge": {"modes": 10}, "solver": {"dt_s": 5e-4}},
            "grid": [
                {"path": "speed_m_s", "values": [30, 50, 70, 90]},
                {"path": "track.random", "values": [null, {"class": 4}, {"class": 6}]}
            ]
        }),
        4,
    );
    assert_eq!(a, 4 + 8 * 4);
}

#[test]
#[ignore = "needs a Slurm cluster: scripts/slurm-test.sh (make test) runs it"]
fn an_adaptive_study_as_a_3_shard_slurm_array_equals_a_local_run() {
    // each array task runs its grid points' rounds to their end; the points stop at
    // different sample counts (measured: 16, 24, 24 at max, 16, 16)
    let n = array_equals_local(
        json!({
            "name": "slurm adaptive",
            "seed": 5,
            "samples": {"min": 8, "max": 24, "batch": 4,
                        "until": [{"metric": "daf", "ci95_half_width": 0.008}]},
            "base": {"vehicle": {"cars": 1}, "bridge": {"modes": 6}, "track": {"random": {"class": 4}}},
            "grid": [{"path": "speed_m_s", "values": [40, 50, 60, 70, 80]}]
        }),
        3,
    );
    assert_eq!(n, 16 + 24 + 24 + 16 + 16);
}

/// Run `study` locally and as an `shards`-task Slurm array with its merge job; the merged
/// records and summary must equal the local ones. Returns the number of jobs.
fn array_equals_local(study_json: serde_json::Value, shards: usize) -> usize {
    assert_eq!(
        std::env::var("TBI_SLURM").as_deref(),
        Ok("1"),
        "run through scripts/slurm-test.sh, which starts the cluster"
    );
    assert!(
        std::env::var("SLURM_CONF").is_ok_and(|c| !c.starts_with("/etc/")),
        "SLURM_CONF must point at the test cluster's own configuration"
    );
    // the compute "node" is this machine: a folder every task can reach
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("study.json");
    std::fs::write(&study, study_json.to_string()).unwrap();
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

    let dir = tmp.path().join("cluster");
    let out = tbi()
        .args([
            "slurm",
            study.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--shards",
            &shards.to_string(),
            "--submit",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    eprintln!("{text}");
    assert!(
        out.status.success(),
        "tbi slurm --submit failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = text
        .lines()
        .find(|l| l.starts_with("submitted array job"))
        .expect("job ids printed");
    let ids: Vec<&str> = line
        .split_whitespace()
        .filter(|w| w.chars().all(|c| c.is_ascii_digit()))
        .collect();
    assert_eq!(ids.len(), 2, "{line}");
    // wait until both jobs have left the queue
    let t0 = Instant::now();
    loop {
        let q = StdCommand::new("squeue")
            .args(["-h", "-j", &ids.join(",")])
            .output()
            .unwrap();
        if String::from_utf8_lossy(&q.stdout).trim().is_empty() {
            break;
        }
        // a node Slurm drained or took down (it could not bind the CPU set, a job failed to
        // launch) never runs the rest: fail now, with Slurm's reason, not after the timeout
        if let Some(why) = node_unusable() {
            let reasons = StdCommand::new("squeue")
                .args(["-h", "-j", &ids.join(","), "-o", "%i %T %r"])
                .output()
                .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
                .unwrap_or_default();
            panic!("Slurm cannot place the jobs: {why}; the queue: {reasons}");
        }
        assert!(
            t0.elapsed() < Duration::from_secs(600),
            "the array did not finish in 10 min"
        );
        std::thread::sleep(Duration::from_millis(300));
    }
    eprintln!(
        "array and merge done in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    for i in 0..shards {
        let log = std::fs::read_to_string(dir.join(format!("slurm/logs/{}_{i}.out", ids[0])))
            .unwrap_or_default();
        eprintln!("task {i}: {}", log.trim());
        assert!(
            dir.join(format!("shards/{i}.jsonl")).exists(),
            "shard {i} wrote nothing"
        );
    }
    let merged = dir.join("jobs.jsonl");
    assert!(merged.exists(), "the merge job wrote no jobs.jsonl");
    let (a, b) = (records(&merged), records(&local.join("jobs.jsonl")));
    assert_eq!(a, b, "merged results differ from the local run");
    assert_eq!(
        std::fs::read(dir.join("summary.csv")).unwrap(),
        std::fs::read(local.join("summary.csv")).unwrap()
    );
    assert!(dir.join("report.html").exists());
    a.len()
}

/// The node's state and Slurm's reason when it can run no job (drained, draining, down,
/// failed), else `None`.
fn node_unusable() -> Option<String> {
    let out = StdCommand::new("sinfo")
        .args(["-h", "-N", "-o", "%N|%T|%E"])
        .output()
        .ok()?;
    String::from_utf8_lossy(&out.stdout).lines().find_map(|l| {
        let f: Vec<&str> = l.split('|').collect();
        let state = f.get(1)?.to_lowercase();
        ["drain", "down", "fail", "not_responding"]
            .iter()
            .any(|b| state.contains(b))
            .then(|| format!("node {} is {} ({})", f[0], f[1], f.get(2).unwrap_or(&"")))
    })
}
