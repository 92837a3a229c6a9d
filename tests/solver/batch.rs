//! The batched integration (`tbi_solver::batch`): passages that differ only in their random
//! roughness integrated in lock-step. A job's result does not depend on its batch: the same
//! bits whatever the batch size, the companions and the lane a job lands in. Against the
//! unbatched solver (`simulate_with`, itself verified against closed forms and the dense
//! assembly in `tests/solver/physics/` and `tests/solver/multispan.rs`): a job without random roughness
//! is the batch's base passage, the unbatched bits exactly; a rough job is the base passage
//! plus √A times the response to its unit profile (the system is linear in the rail), equal to
//! the unbatched result within rounding — on cars, moving forces, articulated sets, bridges
//! of several spans, events, pivoting solves and histories.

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

/// The largest relative difference |x − y| / max(|x|, |y|) between the numbers of two JSON
/// values of the same shape (a difference in anything but a number is infinite), and where.
fn rel_diff(a: &Value, b: &Value) -> (f64, String) {
    let worst = |it: Vec<(f64, String)>| {
        it.into_iter()
            .fold((0.0, String::new()), |m, x| if x.0 > m.0 { x } else { m })
    };
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let d = if x == y {
                0.0
            } else {
                (x - y).abs() / x.abs().max(y.abs())
            };
            (d, String::new())
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => worst(
            x.iter()
                .zip(y)
                .enumerate()
                .map(|(i, (x, y))| {
                    let (d, at) = rel_diff(x, y);
                    (d, format!("[{i}]{at}"))
                })
                .collect(),
        ),
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => worst(
            x.iter()
                .map(|(k, v)| {
                    let (d, at) = y
                        .get(k)
                        .map_or((f64::INFINITY, String::new()), |w| rel_diff(v, w));
                    (d, format!(".{k}{at}"))
                })
                .collect(),
        ),
        _ if a == b => (0.0, String::new()),
        _ => (f64::INFINITY, String::new()),
    }
}

/// The largest difference of two histories' data, relative to each column's largest value.
fn history_diff(a: &tbi_solver::History, b: &tbi_solver::History) -> f64 {
    assert_eq!(a.columns, b.columns);
    let w = a.columns.len();
    (0..w)
        .map(|c| {
            let (ca, cb) = (
                a.data.iter().skip(c).step_by(w),
                b.data.iter().skip(c).step_by(w),
            );
            let scale = ca
                .clone()
                .chain(cb.clone())
                .fold(0.0f64, |m, x| m.max(x.abs()));
            let d = ca.zip(cb).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            if d == 0.0 {
                0.0
            } else {
                d / scale
            }
        })
        .fold(0.0, f64::max)
}

/// Equal within `tol` relative on every summary number and every history column; returns the
/// largest difference.
fn close(a: &Outcome, b: &Outcome, tol: f64, what: &str) -> f64 {
    let (sa, sb) = (
        serde_json::to_value(&a.summary).unwrap(),
        serde_json::to_value(&b.summary).unwrap(),
    );
    let (mut d, mut at) = rel_diff(&sa, &sb);
    match (&a.history, &b.history) {
        (Some(ha), Some(hb)) => {
            let dh = history_diff(ha, hb);
            if dh > d {
                (d, at) = (dh, "history".into());
            }
        }
        (None, None) => {}
        _ => panic!("{what}: one history missing"),
    }
    if d > 1e-13 {
        eprintln!("DIFF {what}: {d:e} at {at}");
    }
    assert!(
        d <= tol,
        "{what}: relative difference {d:e} at {at} > {tol:e}"
    );
    d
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

/// The largest relative difference measured between a rough job of a batch and the unbatched
/// solver over these tests: 6.4e-13 (the ISO 2631 W_k r.m.s., whose 0.4 Hz high-pass at
/// Δt = 2.5e-4 s carries rounding noise of that order in either solver; deck accelerations
/// 1.9e-13, histories below; 2026-12-18). The bound 1e-12 is twice the worst: the noise of
/// a high-pass filter run on sums in another order, not a difference of model.
const VS_UNBATCHED: f64 = 1e-12;

/// Every job of `jobs` in one batch: a smooth job the unbatched bits, a rough one the unbatched
/// result within [`VS_UNBATCHED`] and the bits of itself in a batch of one. Returns the largest
/// difference from the unbatched solver.
fn check_batch(what: &str, jobs: &[Params], history: &[bool]) -> f64 {
    let out = simulate_batch(jobs, history).expect("jobs share all but the roughness");
    assert_eq!(out.len(), jobs.len());
    let mut worst = 0.0f64;
    for (i, (p, o)) in jobs.iter().zip(out).enumerate() {
        let o = o.unwrap_or_else(|e| panic!("{what}: job {i} failed: {e}"));
        let h = history.get(i).copied().unwrap_or(false);
        let what = format!("{what}, job {i}");
        if p.track.roughness.random().is_none() {
            same(&alone(p, h), &o, &what);
            continue;
        }
        worst = worst.max(close(&alone(p, h), &o, VS_UNBATCHED, &what));
        let single = simulate_batch(std::slice::from_ref(p), &[h]).unwrap();
        let single = single.into_iter().next().unwrap().unwrap();
        same(&single, &o, &format!("{what} vs a batch of one"));
        if h {
            // with a history the peaks are updated job by job, without one (on one span) in
            // vectors: the same summary bits
            let plain = simulate_batch(std::slice::from_ref(p), &[false]).unwrap();
            let plain = plain.into_iter().next().unwrap().unwrap();
            assert_eq!(
                serde_json::to_string(&plain.summary).unwrap(),
                serde_json::to_string(&o.summary).unwrap(),
                "{what}: the summary with and without a history"
            );
        }
    }
    eprintln!("{what}: largest relative difference from the unbatched solver {worst:e}");
    worst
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
    // and once more without a history (its peaks in vectors): the unbatched bits too
    mixed.push(with_track(&lead, Value::Null));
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
    close(
        &alone,
        &self::alone(&target, true),
        VS_UNBATCHED,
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
    // the same wheel at the same step; the force (a small difference of the static load and
    // the dynamic part) within 1e-11 of the largest contact force of a gentle passage (a
    // scale of the forces; measured 2.9e-7 N on −631 N, 4e-12 of that scale)
    use tbi_solver::SolveError::ContactLoss;
    match (out[1].as_ref().unwrap_err(), &want) {
        (
            ContactLoss {
                wheel,
                force_n,
                time_s,
            },
            ContactLoss {
                wheel: w,
                force_n: f,
                time_s: t,
            },
        ) => {
            assert_eq!((wheel, time_s), (w, t));
            let scale = out[0].as_ref().unwrap().summary.max_contact_force_n;
            assert!((force_n - f).abs() <= 1e-11 * scale, "{force_n} vs {f}");
        }
        (got, _) => panic!("{got:?} instead of {want:?}"),
    }
    for i in [0, 2] {
        close(
            &alone(&gentle, false),
            out[i].as_ref().unwrap(),
            VS_UNBATCHED,
            "the gentle job",
        );
    }
}

#[test]
fn at_rest_every_job_of_a_batch_is_the_static_passage() {
    let jobs = rough_jobs(&json!({"speed_m_s": 0.0}), 3);
    check_batch("v = 0", &jobs, &[true]);
}

#[test]
fn the_per_job_capacitance_path_gives_the_unbatched_results_and_the_same_bits_in_any_batch() {
    // The path the batch takes when the shared LU of the capacitance matrix would swap rows:
    // each job's system solved alone (nalgebra's LU, as the unbatched step solves it). No
    // physical case reached it on demand, so it is forced here on the paper case.
    use tbi_solver::batch::testing::simulate_batch_planted;
    let paper = json!({"speed_m_s": 80.0});
    let jobs = rough_jobs(&paper, 6);
    let forced = simulate_batch_planted(&jobs, &[true], None, true).unwrap();
    let shared = simulate_batch(&jobs, &[true]).unwrap();
    let mut worst = 0.0f64;
    for (i, (f, s)) in forced.iter().zip(&shared).enumerate() {
        let (f, s) = (f.as_ref().unwrap(), s.as_ref().unwrap());
        let h = i == 0;
        worst = worst.max(close(
            &alone(&jobs[i], h),
            f,
            VS_UNBATCHED,
            &format!("job {i}, per-job path vs unbatched"),
        ));
        close(
            s,
            f,
            VS_UNBATCHED,
            &format!("job {i}, per-job vs shared path"),
        );
        // alone in a batch of one through the same path: the same bits
        let one = simulate_batch_planted(std::slice::from_ref(&jobs[i]), &[h], None, true).unwrap();
        same(
            one[0].as_ref().unwrap(),
            f,
            &format!("job {i}, per-job path alone"),
        );
    }
    eprintln!("per-job capacitance path vs unbatched: {worst:e}");
}

#[test]
fn a_passage_failing_mid_batch_fails_its_jobs_and_leaves_the_others_bit_for_bit() {
    use tbi_solver::batch::testing::{simulate_batch_planted, Planted};
    use tbi_solver::SolveError;
    // a lead-in, so that a smooth job shares the rough jobs' start (as in the test above)
    let paper = json!({"speed_m_s": 70.0, "track": {"lead_in_m": 40.0}});
    // jobs 1 and 2 are one sample at two classes: one unit passage; job 5 is smooth (the base
    // passage, which every rough job is made of too)
    let rough = |class: u64, seed: u64| with_track(&paper, json!({"class": class, "seed": seed}));
    let jobs = vec![
        rough(4, 1),
        rough(4, 2),
        rough(6, 2),
        rough(5, 3),
        rough(6, 4),
        with_track(&paper, Value::Null),
    ];
    let clean = simulate_batch(&jobs, &[false, true]).unwrap();
    // step 3000 (0.75 s, 52.5 m travelled): the first car is on the 25 m span
    let step = 3000;
    for kind in [Planted::NonFinite, Planted::Singular] {
        let out =
            simulate_batch_planted(&jobs, &[false, true], Some((2, step, kind)), false).unwrap();
        for (i, (o, c)) in out.iter().zip(&clean).enumerate() {
            if i == 1 || i == 2 {
                let e = o.as_ref().expect_err("a job of the failed passage");
                let ok = match (kind, e) {
                    // the step and its time, as the planted step reports them
                    (Planted::NonFinite, SolveError::NonFinite { step: s, time_s })
                    | (Planted::Singular, SolveError::Singular { step: s, time_s }) => {
                        *s == step - usize::from(kind == Planted::Singular) && time_s.is_finite()
                    }
                    _ => false,
                };
                assert!(ok, "{kind:?}: job {i} failed with {e:?}");
            } else {
                let o = o
                    .as_ref()
                    .unwrap_or_else(|e| panic!("{kind:?}: job {i} failed: {e}"));
                same(c.as_ref().unwrap(), o, &format!("{kind:?}: job {i}"));
            }
        }
    }
    // the base passage fails: every job is made of it
    let out =
        simulate_batch_planted(&jobs, &[], Some((5, step, Planted::NonFinite)), false).unwrap();
    assert!(out
        .iter()
        .all(|o| matches!(o, Err(SolveError::NonFinite { .. }))));
}
