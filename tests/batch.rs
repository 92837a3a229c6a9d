//! The batched integration (`tbi_solver::batch`): passages that differ only in their random
//! roughness integrated in lock-step give, job by job, the unbatched solver's result bit for
//! bit — whatever the batch size, the companions and the lane a job lands in — on cars, moving
//! forces, articulated sets, bridges of several spans, events, pivoting solves and histories.
//!
//! The reference is the unbatched production solver (`simulate_with`), itself verified against
//! closed forms and the dense assembly in `tests/physics.rs` and `tests/multispan.rs`. The
//! measured difference is exactly zero on every case, so the tests assert equality of the
//! serialised summaries and of the history data.

use serde_json::{json, Value};
use tbi_solver::{simulate_batch, simulate_with, Case, Options, Outcome, Params};

fn params(v: Value) -> Params {
    let case: Case = serde_json::from_value(v).expect("a case");
    case.resolve().expect("a valid case")
}

/// `base` with the roughness `random` (null = smooth).
fn with_track(base: &Value, random: Value) -> Params {
    let mut v = base.clone();
    let track = v
        .as_object_mut()
        .unwrap()
        .entry("track")
        .or_insert_with(|| json!({}));
    track["random"] = random;
    params(v)
}

fn alone(p: &Params, history: bool) -> Outcome {
    simulate_with(
        p,
        &Options {
            history,
            ..Default::default()
        },
    )
    .expect("the passage runs")
}

fn same(a: &Outcome, b: &Outcome, what: &str) {
    let (sa, sb) = (
        serde_json::to_string(&a.summary).unwrap(),
        serde_json::to_string(&b.summary).unwrap(),
    );
    assert!(sa == sb, "{what}: summaries differ\n{sa}\n{sb}");
    match (&a.history, &b.history) {
        (Some(ha), Some(hb)) => {
            assert_eq!(ha.columns, hb.columns, "{what}: history columns");
            let bits =
                |h: &tbi_solver::History| h.data.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert!(bits(ha) == bits(hb), "{what}: history data differ");
        }
        (None, None) => {}
        _ => panic!("{what}: one history missing"),
    }
}

/// Roughness of every class and several seeds on a base case.
fn rough_jobs(base: &Value, n: usize) -> Vec<Params> {
    (0..n)
        .map(|i| {
            with_track(
                base,
                json!({"class": 4 + (i % 3) as u64, "seed": 11 + i as u64}),
            )
        })
        .collect()
}

fn check_batch(what: &str, jobs: &[Params], history: &[bool]) {
    let out = simulate_batch(jobs, history).expect("jobs share all but the roughness");
    assert_eq!(out.len(), jobs.len());
    for (i, (p, o)) in jobs.iter().zip(out).enumerate() {
        let o = o.unwrap_or_else(|e| panic!("{what}: job {i} failed: {e}"));
        let h = history.get(i).copied().unwrap_or(false);
        same(&alone(p, h), &o, &format!("{what}, job {i}"));
    }
}

#[test]
fn a_batch_gives_every_job_the_unbatched_bits() {
    // the paper's case (5 cars, 20 modes), 7 jobs: two groups of four lanes, one padded
    let paper = json!({"speed_m_s": 80.0});
    check_batch(
        "paper case",
        &rough_jobs(&paper, 7),
        &[true, false, false, true],
    );
    // defects (events, equilibrium restarts) on a rough track, 45 m/s
    let defects = json!({"speed_m_s": 45.0, "track": {"defects": {"first_m": 5.0}}});
    check_batch("defects", &rough_jobs(&defects, 5), &[]);
    // a smooth job among rough ones (the same lead-in): its cars wait at rest while the
    // others already move on the faded-in roughness
    let lead = json!({"speed_m_s": 70.0, "track": {"lead_in_m": 40.0}});
    let mut mixed = rough_jobs(&lead, 3);
    mixed.insert(1, with_track(&lead, Value::Null));
    check_batch("smooth among rough", &mixed, &[false, true]);
}

#[test]
fn batches_of_other_trains_and_bridges_give_the_unbatched_bits() {
    for (what, base) in [
        (
            "moving forces (HSLM-A1)",
            json!({"speed_m_s": 90.0, "vehicle": {"train": "HSLM-A1"}}),
        ),
        (
            "articulated set (34-DOF unit)",
            json!({"speed_m_s": 60.0, "vehicle": {"model": "train", "units": [
                {"type": "articulated", "bodies": 8, "pivot_spacing_m": 18.7,
                 "axle_spacing_m": 3.0, "body_mass_kg": 30000.0}]}}),
        ),
        (
            "continuous two-span deck",
            json!({"speed_m_s": 75.0, "bridge": {"spans_m": [25.0, 30.0],
                   "continuity": "continuous", "modes": 16}}),
        ),
        (
            "series of three spans",
            json!({"speed_m_s": 65.0, "bridge": {"spans_m": [20.0, 25.0, 30.0], "modes": 8}}),
        ),
        (
            // more than 8 wheels on the bridge: the pivoting LU path of the capacitance solve
            "60 m span, up to 12 wheels on it",
            json!({"speed_m_s": 85.0, "bridge": {"span_m": 60.0}, "vehicle": {"cars": 3}}),
        ),
    ] {
        check_batch(what, &rough_jobs(&base, 5), &[false, false, true]);
    }
}

#[test]
fn a_job_has_the_same_bits_alone_in_a_batch_of_3_and_of_32() {
    let base = json!({"speed_m_s": 77.5, "vehicle": {"cars": 3}});
    let pool = rough_jobs(&base, 40);
    let target = with_track(&base, json!({"class": 5, "seed": 4242}));
    let alone = simulate_batch(std::slice::from_ref(&target), &[true]).unwrap();
    let alone = alone.into_iter().next().unwrap().unwrap();
    // in a batch of 3 in the middle lane, and of 32 in lane 29 with other companions
    let three = vec![pool[0].clone(), target.clone(), pool[1].clone()];
    let mut many: Vec<Params> = pool[5..36].to_vec();
    many.insert(29, target.clone());
    assert_eq!(many.len(), 32);
    for (what, jobs, at) in [("batch of 3", three, 1), ("batch of 32", many, 29)] {
        let mut h = vec![false; jobs.len()];
        h[at] = true;
        let out = simulate_batch(&jobs, &h).unwrap();
        let o = out.into_iter().nth(at).unwrap().unwrap();
        same(&alone, &o, what);
    }
    same(
        &alone,
        &self::alone(&target, true),
        "batch of 1 vs unbatched",
    );
}

#[test]
fn jobs_that_differ_in_more_than_the_roughness_are_refused() {
    let a = with_track(&json!({"speed_m_s": 60.0}), json!({"class": 4}));
    let b = with_track(&json!({"speed_m_s": 61.0}), json!({"class": 4}));
    let err = simulate_batch(&[a, b], &[]).unwrap_err();
    assert_eq!(err, tbi_solver::batch::BatchError::NotShared { index: 1 });
    assert!(simulate_batch(&[], &[]).unwrap().is_empty());
}

#[test]
fn a_failing_job_leaves_the_batch_and_the_others_finish() {
    // contact loss treated as failure: a very rough job loses contact, the gentle ones do not
    let base = json!({"speed_m_s": 85.0, "solver": {"fail_on_contact_loss": true}});
    let gentle = with_track(&base, json!({"class": 6, "seed": 1}));
    let harsh = with_track(
        &base,
        json!({"spectrum": "custom", "roughness_coefficient_m3_cycle": 2.75e-5,
               "n1_cycle_m": 0.0233, "n2_cycle_m": 0.131, "seed": 2}),
    );
    let jobs = vec![gentle.clone(), harsh.clone(), gentle.clone()];
    let out = simulate_batch(&jobs, &[]).unwrap();
    let want = simulate_with(&harsh, &Options::default()).unwrap_err();
    assert_eq!(out[1].as_ref().unwrap_err(), &want);
    for i in [0, 2] {
        same(
            &alone(&gentle, false),
            out[i].as_ref().unwrap(),
            "the gentle job",
        );
    }
}

#[test]
fn at_rest_every_job_of_a_batch_is_the_static_passage() {
    let jobs = rough_jobs(&json!({"speed_m_s": 0.0}), 3);
    check_batch("v = 0", &jobs, &[true]);
}
