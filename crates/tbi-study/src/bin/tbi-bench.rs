//! `tbi-bench`: the performance figures of the README (run by `make bench`).
//!
//! Prints, for the paper's case (5 cars, 20 modes, Δt = 2.5e-4 s): µs per time step and
//! passages per second at 20 and 80 m/s; the cost per step against the number of modes and
//! of cars; and the throughput of a 200-job study on 1 and 2 threads with the speedup.
//! Each figure is the best of several repetitions (least disturbed by other load).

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
    let (t, steps) = best_of(reps, || {
        tbi_solver::simulate(case, false).unwrap().summary.steps
    });
    (t * 1e6 / steps as f64, 1.0 / t)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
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
    println!("paper case (5 cars, 20 modes, dt = 2.5e-4 s), smooth track / class 4 + defect:");
    for v in [20.0, 80.0] {
        let smooth = Case {
            speed_m_s: v,
            ..Default::default()
        };
        let mut rough: Case = serde_json::from_value(json!({
            "speed_m_s": v,
            "track": {"random": {"class": 4}, "defects": {}}
        }))
        .unwrap();
        rough.speed_m_s = v;
        let (us, pps) = per_step(&smooth, reps);
        let (us_r, pps_r) = per_step(&rough, reps);
        println!(
            "  v = {v:>4} m/s   smooth {us:6.3} us/step {pps:8.2} passages/s   rough+defect {us_r:6.3} us/step {pps_r:8.2} passages/s"
        );
    }
    println!();
    println!("cost per step vs modes (5 cars, 80 m/s):");
    for n in [10, 20, 40, 80] {
        let mut c = Case::default();
        c.bridge.modes = n;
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
    println!();
    // A 200-job study: 20 speeds × class 4 × 10 samples, 5 cars, 20 modes.
    let spec: StudySpec = serde_json::from_value(json!({
        "name": "bench200", "seed": 1, "samples": 10,
        "base": {"track": {"random": {"class": 4}}},
        "grid": [{"path": "speed_m_s", "range": {"from": 45, "to": 140, "step": 5}}]
    }))
    .unwrap();
    let study = Study::from_spec(Path::new("bench200"), spec).unwrap();
    assert_eq!(study.jobs.len(), 200);
    let steps = study.total_steps();
    let mut t1 = 0.0;
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (t, _) = best_of(if quick { 1 } else { 2 }, || {
            use rayon::prelude::*;
            pool.install(|| {
                study
                    .jobs
                    .par_iter()
                    .map(|j| {
                        tbi_study::runner::execute(&study, j)
                            .0
                            .summary
                            .map_or(0, |s| s.steps)
                    })
                    .sum::<usize>()
            })
        });
        if threads == 1 {
            t1 = t;
        }
        println!(
            "study of 200 jobs ({steps} steps) on {threads} thread(s): {t:.2} s, {:.1} jobs/s, {:.3} us/step{}",
            200.0 / t,
            t * 1e6 / steps as f64,
            if threads > 1 { format!(", speedup {:.2}", t1 / t) } else { String::new() }
        );
    }
}
