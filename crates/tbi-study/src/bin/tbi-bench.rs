//! `tbi-bench`: the performance figures of the README (run by `make bench`).
//!
//! Prints, for the paper's case (5 cars, 20 modes, Δt = 2.5e-4 s): µs per time step and
//! passages per second at 20 and 80 m/s; the cost per step against the number of modes and
//! of cars, for trains and for bridges of several spans; and the throughput of a 200-job study on 1 and 2 threads with the speedup.
//! Each figure is the best of several repetitions (least disturbed by other load).
//! `--quick`: fewer repetitions, no Fig. 6 grid; `--solver`: the paper-case lines only;
//! `--contact-only`: the paper-case lines and the contact laws' cost per step;
//! `--batch-only K [--classes]`: one batch of K paper-case jobs, nothing else (for a profiler);
//! `--fig6-only`: the full Fig. 6 study batched and unbatched, nothing else.

use std::path::Path;
use std::time::Instant;

use serde_json::json;
use tbi_solver::case::Case;
use tbi_study::study::{Study, StudySpec};

fn best_of<F: FnMut() -> usize>(reps: usize, mut f: F) -> (f64, usize) {
    let mut best = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..reps {
        let t = Instant::now();
        steps = f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, steps)
}

fn per_step(case: &Case, reps: usize) -> (f64, f64) {
    let (t, steps) = best_of(reps, || tbi_solver::simulate(case).unwrap().steps);
    (t * 1e6 / steps as f64, 1.0 / t)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    // `--solver`: only the paper-case figures (a fast loop while optimising the solver)
    let solver_only = std::env::args().any(|a| a == "--solver");
    let reps = if quick { 2 } else { 5 };
    println!(
        "tbi-bench {} ({} reps, best of)",
        env!("CARGO_PKG_VERSION"),
        reps
    );
    println!(
        "machine: {} logical CPUs",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!();
    if std::env::args().any(|a| a == "--batch-only") {
        batch_sizes(1);
    }
    if std::env::args().any(|a| a == "--fig6-only") {
        let fig6 = Study::load(Path::new("studies/paper/fig06_09_10.json")).unwrap();
        study_throughput("full Fig. 6 study (studies/paper/fig06_09_10.json)", fig6);
        return;
    }
    // warm-up: the first passage of a process runs on a cold CPU (frequency ramp, caches)
    let _ = tbi_solver::simulate(&Case::at_speed(80.0));
    println!("paper case (5 cars, 20 modes, dt = 2.5e-4 s), smooth track / class 4 + defect:");
    for v in [20.0, 80.0] {
        let smooth = Case {
            speed_m_s: Some(v),
            ..Default::default()
        };
        let mut rough: Case = serde_json::from_value(json!({
            "speed_m_s": v,
            "track": {"random": {"class": 4}, "defects": {}}
        }))
        .unwrap();
        rough.speed_m_s = Some(v);
        let (us, pps) = per_step(&smooth, reps);
        let (us_r, pps_r) = per_step(&rough, reps);
        println!(
            "  v = {v:>4} m/s   smooth {us:6.3} us/step {pps:8.2} passages/s   rough+defect {us_r:6.3} us/step {pps_r:8.2} passages/s"
        );
    }
    contact_laws(reps);
    if std::env::args().any(|a| a == "--contact-only") {
        return;
    }
    batch_sizes(reps);
    if solver_only {
        return;
    }
    println!();
    println!("cost per step vs modes (5 cars, 80 m/s):");
    for n in [10, 20, 40, 80] {
        let mut c = Case::default();
        c.bridge.modes = Some(n);
        let (us, _) = per_step(&c, reps);
        println!("  {n:>3} modes   {us:7.3} us/step");
    }
    println!("cost per step vs cars (20 modes, 80 m/s):");
    for cars in [1, 5, 10, 20] {
        let mut c = Case::default();
        c.vehicle.cars = Some(cars);
        let (us, _) = per_step(&c, reps);
        println!("  {cars:>3} cars    {us:7.3} us/step");
    }
    println!("trains (20 modes, 80 m/s, smooth):");
    for (label, vehicle) in [
        (
            "identical-car train (5 x car10)",
            json!({"model": "car10", "cars": 5}),
        ),
        (
            "heterogeneous 5-unit train (heavy car10 loco, 3 cars, axle group)",
            json!({"model": "train", "units": [
                {"type": "car10", "body_mass_kg": 60000.0, "gap_m": 3.0},
                {"type": "car10", "count": 3},
                {"type": "axles", "axles_m": [0.0, 2.5, 15.0, 17.5], "loads_n": [150e3]}
            ]}),
        ),
        (
            "8-body articulated set (9 Jacobs bogies, 18 axles, 34 DOFs)",
            json!({"model": "train", "units": [
                {"type": "articulated", "bodies": 8, "pivot_spacing_m": 18.7,
                 "axle_spacing_m": 3.0, "body_mass_kg": 30000.0}
            ]}),
        ),
        (
            "Eurostar (power car, 9-body articulated set, power car)",
            json!({"train": "Eurostar"}),
        ),
        (
            "HSLM-A1 as moving forces (50 axles)",
            json!({"train": "HSLM-A1"}),
        ),
    ] {
        let c: Case =
            serde_json::from_value(json!({"speed_m_s": 80.0, "vehicle": vehicle})).unwrap();
        let (us, pps) = per_step(&c, reps);
        println!("  {label:<66} {us:7.3} us/step {pps:8.2} passages/s");
    }
    println!("bridges (paper train: 5 cars, 80 m/s, smooth; 30 m spans, about 20 modes per span):");
    for (label, bridge) in [
        ("single span (20 modes)", json!({})),
        (
            "two-span continuous deck (40 modes)",
            json!({"spans_m": [30.0, 30.0], "continuity": "continuous", "modes": 40}),
        ),
        (
            "5-span series of simply supported spans (20 modes each)",
            json!({"spans_m": [30.0, 30.0, 30.0, 30.0, 30.0]}),
        ),
        (
            "5-span continuous deck (100 modes)",
            json!({"spans_m": [30.0, 30.0, 30.0, 30.0, 30.0], "continuity": "continuous",
                   "modes": 100}),
        ),
    ] {
        let c: Case = serde_json::from_value(json!({"speed_m_s": 80.0, "bridge": bridge})).unwrap();
        let (us, pps) = per_step(&c, reps);
        println!("  {label:<66} {us:7.3} us/step {pps:8.2} passages/s");
    }
    println!();
    // Studies through the runner (the scheduler and record streaming of `tbi run`).
    let bench200: StudySpec = serde_json::from_value(json!({
        "name": "bench200", "seed": 1, "samples": 10,
        "base": {"track": {"random": {"class": 4}}},
        "grid": [{"path": "speed_m_s", "range": {"from": 45, "to": 140, "step": 5}}]
    }))
    .unwrap();
    study_throughput(
        "study of 200 jobs (20 speeds 45-140 m/s x class 4 x 10 samples)",
        Study::from_spec(Path::new("bench"), bench200).unwrap(),
    );
    if !quick {
        // the paper's full Fig. 6, 9, 10 study as committed (22 speeds x smooth + 3 classes x 20)
        let fig6 = Study::load(Path::new("studies/paper/fig06_09_10.json")).unwrap();
        study_throughput("full Fig. 6 study (studies/paper/fig06_09_10.json)", fig6);
    }
}

/// The wheel–rail contact laws on the paper case (smooth and class 4 + defect at 20 and 80
/// m/s): µs per step of rigid, linear and Hertz contact (the dense Newton–Newmark step).
fn contact_laws(reps: usize) {
    println!("contact laws, paper case (5 cars, 20 modes, dt = 2.5e-4 s):");
    for v in [20.0, 80.0] {
        for (track, label) in [
            (json!({}), "smooth"),
            (
                json!({"random": {"class": 4}, "defects": {}}),
                "rough+defect",
            ),
        ] {
            let line: Vec<String> = ["rigid", "linear", "hertz"]
                .iter()
                .map(|m| {
                    let c: Case = serde_json::from_value(json!({
                        "speed_m_s": v, "track": track, "contact": {"model": m}
                    }))
                    .unwrap();
                    let (us, _) = per_step(&c, reps.min(2));
                    format!("{m} {us:7.3}")
                })
                .collect();
            println!("  v = {v:>4} m/s {label:<13} us/step: {}", line.join("   "));
        }
    }
    // the track layer: on the paper case (its 5 cars need 141 m of track on each side) and
    // on a 30 m span with 60 m approaches under one car, next to rigid, linear and Hertz contact
    // on the rail without a track
    for (label, base) in [
        ("paper case (5 cars, 30 m, 20 modes)", json!({})),
        (
            "1 car, 30 m span, 60 m approaches",
            json!({"vehicle": {"cars": 1}}),
        ),
    ] {
        println!("track layer, {label}, dt = 2.5e-4 s, smooth, us/step:");
        for v in [20.0, 80.0] {
            let mut cells = Vec::new();
            for (name, contact, structure) in [
                ("rigid", "rigid", None),
                ("linear", "linear", None),
                ("hertz", "hertz", None),
                ("linear+ballasted", "linear", Some(json!({}))),
                ("hertz+ballasted", "hertz", Some(json!({}))),
                ("hertz+slab", "hertz", Some(json!({"model": "slab"}))),
            ] {
                let mut c = base.clone();
                c["speed_m_s"] = json!(v);
                c["contact"] = json!({"model": contact});
                if let Some(mut s) = structure {
                    if base.get("vehicle").is_some() {
                        s["approach_m"] = json!(60.0);
                    }
                    c["track"] = json!({"structure": s});
                }
                let c: Case = serde_json::from_value(c).unwrap();
                let (us, _) = per_step(&c, reps.min(2));
                cells.push(format!("{name} {us:.2}"));
            }
            println!("  v = {v:>4} m/s  {}", cells.join("   "));
        }
    }
}

/// The batched integration: µs per job-step of the paper case at 80 m/s for batches of 1 … 32
/// jobs against the unbatched solver: on class 4 (every job its own seed), and on classes 4,
/// 5, 6 of each sample (three jobs share one integration of their unit profile), as the
/// runner batches the Fig. 6 study.
fn batch_sizes(reps: usize) {
    let job = |class: u64, seed: u64| -> tbi_solver::Params {
        let c: Case = serde_json::from_value(json!({
            "speed_m_s": 80.0, "track": {"random": {"class": class, "seed": seed}}
        }))
        .unwrap();
        c.resolve().unwrap()
    };
    let one_class: Vec<tbi_solver::Params> = (0..32).map(|s| job(4, s)).collect();
    let classes: Vec<tbi_solver::Params> = (0..33).map(|i| job(4 + i % 3, i / 3)).collect();
    let jobs = if std::env::args().any(|a| a == "--classes") {
        &classes
    } else {
        &one_class
    };
    // `--batch-only K`: one batch of K jobs and nothing else (for a profiler or `perf stat`)
    let args: Vec<String> = std::env::args().collect();
    if let Some(k) = args
        .iter()
        .position(|a| a == "--batch-only")
        .and_then(|i| args.get(i + 1))
        .and_then(|k| k.parse::<usize>().ok())
    {
        let k = k.clamp(1, jobs.len());
        let t = Instant::now();
        let out = tbi_solver::simulate_batch(&jobs[..k], &[]).unwrap();
        let steps = out[0].as_ref().unwrap().summary.steps;
        let us = t.elapsed().as_secs_f64() * 1e6 / (steps * k) as f64;
        println!("batch of {k}: {us:.3} us/job-step ({steps} steps)");
        std::process::exit(0);
    }
    let (t1, steps) = best_of(reps, || {
        tbi_solver::simulate_with(&jobs[0], &Default::default())
            .unwrap()
            .summary
            .steps
    });
    let single = t1 * 1e6 / steps as f64;
    println!();
    println!("batched integration (paper case, 80 m/s, one thread):");
    println!("  unbatched       {single:7.3} us/job-step");
    println!("  batch size      class 4, own seeds                 classes 4, 5, 6 of each seed");
    for k in [1usize, 2, 4, 8, 16, 32] {
        let mut row = format!("  batch of {k:>2}  ");
        for jobs in [&one_class, &classes] {
            let (t, steps) = best_of(reps, || {
                let out = tbi_solver::simulate_batch(&jobs[..k], &[]).unwrap();
                out[0].as_ref().unwrap().summary.steps
            });
            let us = t * 1e6 / (steps * k) as f64;
            row += &format!("   {us:7.3} us/job-step {:5.2}x unbatched", single / us);
        }
        println!("{row}");
    }
}

fn study_throughput(label: &str, study: Study) {
    let steps = study.total_steps();
    println!("{label}: {} jobs, {steps} steps", study.job_count());
    // unbatched and batched, 1 and 2 threads, interleaved (unbatched 1 and 2, batched 1 and 2)
    let mut base = [0.0; 2];
    let mut one = 0.0;
    // batch 0: every job through the unbatched solver (`tbi run --batch 0`)
    for (b, batch) in [0, tbi_study::runner::DEFAULT_BATCH]
        .into_iter()
        .enumerate()
    {
        for (ti, threads) in [1usize, 2].into_iter().enumerate() {
            let dir = std::env::temp_dir().join(format!(
                "tbi-bench-{}-{threads}-{batch}",
                std::process::id()
            ));
            let _ = std::fs::remove_dir_all(&dir);
            let dir = tbi_study::results::ResultsDir::new(dir);
            dir.prepare(&study).unwrap();
            let opts = tbi_study::runner::RunOptions {
                threads,
                quiet: true,
                records: dir.jobs(),
                timings: dir.timings(),
                subset: None,
                batch,
            };
            let t0 = Instant::now();
            tbi_study::runner::run(&study, &dir, &opts).unwrap();
            let t = t0.elapsed().as_secs_f64();
            let _ = std::fs::remove_dir_all(dir.root());
            if b == 0 {
                base[ti] = t;
            }
            if ti == 0 {
                one = t;
            }
            let mode = if batch == 0 {
                "unbatched".to_string()
            } else {
                format!("batch {batch}")
            };
            println!(
                "  {mode:<10} {threads} thread(s): {t:7.2} s  {:7.1} jobs/s  {:.3} us/job-step  {:.2}x the unbatched on {threads} thread(s){}",
                study.job_count() as f64 / t,
                t * 1e6 / steps as f64 * threads as f64,
                base[ti] / t,
                if threads > 1 {
                    format!(", {:.2}x its one thread", one / t)
                } else {
                    String::new()
                }
            );
        }
    }
}
