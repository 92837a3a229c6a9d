//! Convergence in Δt and with the number of modes.

use super::*;

// ---------------------------------------------------------------------------------------------
// 4. Convergence in Δt
// ---------------------------------------------------------------------------------------------

struct Run {
    t: Vec<f64>,
    w: Vec<f64>,
    acc: Vec<Vec<f64>>,
}

fn car_run(dt: f64, split: bool, cars: usize) -> Run {
    let case = Case {
        speed_m_s: Some(80.0),
        vehicle: VehicleSpec {
            cars: Some(cars),
            ..Default::default()
        },
        track: TrackSpec {
            defects: Some(DefectSpec::default()),
            ..Default::default()
        },
        solver: SolverSpec {
            dt_s: Some(dt),
            split_events: Some(split),
            ..Default::default()
        },
        ..Default::default()
    };
    let h = sim(&case, true).unwrap().history.unwrap();
    Run {
        t: col(&h, "t_s"),
        w: col(&h, "midspan_deflection_m"),
        acc: (1..=cars)
            .map(|c| col(&h, &format!("car{c}_accel_m_s2")))
            .collect(),
    }
}

/// (deflection error / peak, body-acceleration error / peak) of `run` against `reference`
/// at the common samples.
fn history_errors(run: &Run, reference: &Run, ratio: usize) -> (f64, f64) {
    let mut ew: f64 = 0.0;
    let mut ea: f64 = 0.0;
    let mut n = 0;
    for (i, &t) in run.t.iter().enumerate() {
        let j = i * ratio;
        if j >= reference.t.len() {
            break;
        }
        assert!(
            (reference.t[j] - t).abs() < 1e-9,
            "sample {i}: t {t} vs {}",
            reference.t[j]
        );
        ew = ew.max((run.w[i] - reference.w[j]).abs());
        for c in 0..run.acc.len() {
            ea = ea.max((run.acc[c][i] - reference.acc[c][j]).abs());
        }
        n += 1;
    }
    assert!(n + 2 >= run.t.len());
    let pw = max_abs(&reference.w);
    let pa = reference.acc.iter().map(|a| max_abs(a)).fold(0.0, f64::max);
    (ew / pw, ea / pa)
}

#[test]
fn newmark_converges_second_order_in_dt() {
    let cars = 5;
    let refine = 16usize;
    let reference = car_run(DT0 / refine as f64, true, cars);
    let factors = [2.0, 1.0, 0.5, 0.25];
    let mut rows = Vec::new();
    for split in [true, false] {
        let mut errs = Vec::new();
        for f in factors {
            let dt = DT0 * f;
            let ratio = (dt / (DT0 / refine as f64)).round() as usize;
            let run = car_run(dt, split, cars);
            errs.push(history_errors(&run, &reference, ratio));
        }
        for (i, f) in factors.iter().enumerate() {
            let (ew, ea) = errs[i];
            let ratios = if i > 0 {
                format!(
                    "  ratios w {:.2}, a {:.2}",
                    errs[i - 1].0 / ew,
                    errs[i - 1].1 / ea
                )
            } else {
                String::new()
            };
            println!(
                "split_events = {split:5}: dt = {:.4e} s  err w/peak = {ew:.3e}, err body accel/peak = {ea:.3e}{ratios}",
                DT0 * f
            );
        }
        rows.push(errs);
    }
    // with event splitting: second order for both quantities
    let errs = &rows[0];
    for i in 1..errs.len() {
        let rw = errs[i - 1].0 / errs[i].0;
        let ra = errs[i - 1].1 / errs[i].1;
        assert!(
            (3.0..=5.0).contains(&rw),
            "deflection error ratio {rw:.2} at dt = {}",
            DT0 * factors[i]
        );
        assert!(
            (3.0..=5.0).contains(&ra),
            "body acceleration error ratio {ra:.2} at dt = {}",
            DT0 * factors[i]
        );
    }
    // at the paper's Δt the split scheme is accurate: measured 2.4e-5 (deflection) and 3.3e-5
    // (body acceleration) of the peaks
    assert!(
        errs[1].0 < 2e-4 && errs[1].1 < 3e-4,
        "errors at dt0: {:?}",
        errs[1]
    );
    // without splitting the error is never smaller than with it (reported, order not asserted)
    let nosplit = &rows[1];
    for i in 0..factors.len() {
        assert!(nosplit[i].1 >= 0.5 * errs[i].1);
    }
}

// ---------------------------------------------------------------------------------------------
// 5. Convergence with the number of modes
// ---------------------------------------------------------------------------------------------

#[test]
fn modal_truncation_converges() {
    let mut res = Vec::new();
    for modes in [5usize, 10, 20, 40] {
        let case = Case {
            speed_m_s: Some(80.0),
            bridge: BridgeSpec {
                modes: Some(modes),
                ..Default::default()
            },
            track: TrackSpec {
                defects: Some(DefectSpec::default()),
                ..Default::default()
            },
            ..Default::default()
        };
        let s = sim(&case, false).unwrap().summary;
        println!(
            "modes = {modes:2}: DAF = {:.7}, max w = {:.7e} m, static = {:.7e} m",
            s.daf, s.max_midspan_deflection_m, s.static_midspan_deflection_m
        );
        res.push((s.daf, s.max_midspan_deflection_m));
    }
    let d = |i: usize, k: usize| -> (f64, f64) {
        (
            (res[i].0 - res[k].0).abs() / res[k].0,
            (res[i].1 - res[k].1).abs() / res[k].1,
        )
    };
    let (d1, d2, d3) = (d(0, 1), d(1, 2), d(2, 3));
    println!(
        "modes: successive rel. differences DAF {:.2e} {:.2e} {:.2e}; max w {:.2e} {:.2e} {:.2e}",
        d1.0, d2.0, d3.0, d1.1, d2.1, d3.1
    );
    assert!(d2.0 < d1.0 && d3.0 < d2.0, "DAF differences must shrink");
    assert!(
        d2.1 < d1.1 && d3.1 < d2.1,
        "max deflection differences must shrink"
    );
    // measured: DAF 6.3e-8, max w 1.6e-6
    assert!(d3.0 < 1e-6 && d3.1 < 2e-5, "20 vs 40 modes: {d3:?}");
}
