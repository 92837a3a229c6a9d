//! `tbi en1991` end to end on a small speed range: the study it writes and runs, the
//! verification sheet, resuming, and bad input.

use crate::common;

use common::{records, tbi, write_json};
use serde_json::{json, Value};

fn read(p: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn en1991_writes_a_verification_sheet_that_agrees_with_its_records() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_json(
        dir.path(),
        "bridge.json",
        &json!({"bridge": {"span_m": 15.0, "first_frequency_hz": 7.0,
            "mass_per_length_kg_m": 12000.0, "modes": 4}}),
    );
    let out = dir.path().join("out");
    // line speed 160 km/h: speeds 40 … 53.33 m/s
    let run = || {
        tbi()
            .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "160"])
            .args(["--bridge-type", "reinforced-concrete", "--quiet"])
            .args([
                "--end-rotation-limit-rad",
                "0.005",
                "--deck-end-overhang-m",
                "0.5",
            ])
            .args(["--train", "Shinkansen", "--comfort", "good"])
            .arg("--out")
            .arg(&out)
            .assert()
    };
    let first = run().get_output().clone();
    let code = first.status.code().unwrap();
    assert!(code == 0 || code == 1, "{first:?}");
    let sheet = read(&out.join("en1991.json"));
    assert_eq!(sheet["jobs_failed"], json!(0));
    let checks = sheet["checks"].as_array().unwrap();
    let by_id = |id: &str| {
        checks
            .iter()
            .find(|c| c["id"] == json!(id))
            .unwrap_or_else(|| panic!("check {id}"))
            .clone()
    };
    // the screen comes first: 7 Hz within [80/15, 94.76·15^−0.748] = [5.33, 12.6] Hz
    assert_eq!(checks[0]["id"], json!("screening"));
    assert_eq!(
        sheet["screening"]["dynamic_analysis_required"],
        json!(false)
    );
    let acc = &by_id("deck_acceleration");
    assert_eq!(acc["limit"], json!(3.5));
    // the governing deck acceleration is the largest over the records, with its train
    let recs = records(&out.join("jobs.jsonl"));
    assert_eq!(recs.len() as u64, sheet["jobs"].as_u64().unwrap());
    let best = recs
        .iter()
        .max_by(|a, b| {
            let f = |r: &Value| r["summary"]["max_deck_accel_en1990_m_s2"].as_f64().unwrap();
            f(a).total_cmp(&f(b))
        })
        .unwrap();
    assert_eq!(acc["value"], best["summary"]["max_deck_accel_en1990_m_s2"]);
    assert_eq!(acc["train"], best["params"]["vehicle.train"]);
    assert_eq!(acc["speed_m_s"], best["params"]["speed_m_s"]);
    assert_eq!(acc["pass"], json!(acc["value"].as_f64().unwrap() <= 3.5));
    assert_eq!(code == 0, acc["pass"] == json!(true));
    // φ'dyn = DAF − 1 of the governing job
    let phi = &by_id("phi_dyn_deflection");
    let best_daf = recs
        .iter()
        .map(|r| r["summary"]["daf"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(phi["value"].as_f64().unwrap(), best_daf - 1.0);
    // Φ₂ = 1.44/(√L − 0.2) + 0.82 at L_Φ = 15 m; φ'' of Annex C at 160 km/h (a = 1),
    // n₀ = 7 Hz, taken × ½ (carefully maintained track)
    let l = 15.0f64;
    let phi2 = 1.44 / (l.sqrt() - 0.2) + 0.82;
    let df = &sheet["dynamic_factor"];
    assert!((df["phi_2"].as_f64().unwrap() - phi2).abs() < 1e-15);
    assert_eq!(df["used"], df["phi_2"]);
    let dd = 0.56 * (-(l / 10.0).powi(2)).exp()
        + 0.50 * (7.0 * l / 80.0 - 1.0) * (-(l / 20.0).powi(2)).exp();
    let phi_dd = &sheet["phi_dd"];
    assert!(
        (phi_dd["value"].as_f64().unwrap() - dd).abs() < 1e-12,
        "{phi_dd}"
    );
    assert_eq!(phi_dd["factor"], json!(0.5));
    // LM71 on the mid-span moment: 250 (L − 3.2) + 80 (L²/8 − 1.6 L + 5.44) kN·m
    let m = 250e3 * (l - 3.2) + 80e3 * (l * l / 8.0 - 1.6 * l + 5.44);
    let lm = sheet["static"]["lm71"]["bending_moment_span1"]
        .as_f64()
        .unwrap();
    assert!((lm - m).abs() < 1e-12 * m, "{lm} vs {m}");
    assert_eq!(sheet["static"]["alpha"], json!(1.0));
    // L/600 under Φ × LM71, and the design deflection the larger of its two branches
    let d = by_id("deflection_l600");
    let lm_d = sheet["static"]["lm71"]["deflection_span1"]
        .as_f64()
        .unwrap();
    assert!((d["value"].as_f64().unwrap() - phi2 * lm_d).abs() < 1e-15);
    assert_eq!(d["limit"], json!(l / 600.0));
    let design = by_id("design_deflection")["value"].as_f64().unwrap();
    let dyn_branch = recs
        .iter()
        .map(|r| {
            let s = &r["summary"];
            s["max_midspan_deflection_m"].as_f64().unwrap()
                + 0.5 * dd * s["static_midspan_deflection_m"].as_f64().unwrap()
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (design - dyn_branch.max(phi2 * lm_d)).abs() < 1e-15,
        "{design}"
    );
    // comfort by deflection: Fig. A2.3 at 160 km/h rises from 900 at 12.4 m to 1196 at
    // 29.5 m; one span: k = 0.7; b_v = 1.3 m/s² (good): 0.7 × 945 / 1.3 = 509, below the
    // floor of 600
    let fig = 900.0 + (1196.0 - 900.0) * (l - 12.4) / (29.5 - 12.4);
    let c = by_id("comfort_deflection");
    assert!(
        (c["limit"].as_f64().unwrap() - (0.7 * fig / 1.3).max(600.0)).abs() < 1e-9,
        "{c}"
    );
    // measured 0
    assert!((c["value"].as_f64().unwrap() - l / (phi2 * lm_d)).abs() < 1e-12 * l / lm_d);
    assert_eq!(
        c["pass"],
        json!(c["value"].as_f64().unwrap() >= c["limit"].as_f64().unwrap())
    );
    // the end rotation under LM71 in its worst place, on the closed-form influence line of
    // a simply supported span: θ_A(x) = x (L − x)(2L − x)/(6 EI L) for a unit load at x,
    // EI from f₁ = (π/2L²) √(EI/m); the axle group scanned every 0.1 mm
    let ei =
        12000.0 * (2.0 * std::f64::consts::PI * 7.0 * l * l / std::f64::consts::PI.powi(2)).powi(2);
    let f = |x: f64| x * (l - x) * (2.0 * l - x);
    let big_f = |x: f64| l * l * x * x - l * x.powi(3) + x.powi(4) / 4.0;
    let theta = (0..=150_000)
        .map(|i| {
            let c = i as f64 * 1e-4;
            let axles: f64 = (0..4)
                .map(|k| c - 2.4 + 1.6 * k as f64)
                .filter(|x| (0.0..=l).contains(x))
                .map(|x| 250e3 * f(x))
                .sum();
            let (a, b) = ((c - 3.2).clamp(0.0, l), (c + 3.2).clamp(0.0, l));
            let q = 80e3 * (big_f(a) - big_f(0.0) + big_f(l) - big_f(b));
            (axles + q) / (6.0 * ei * l)
        })
        .fold(f64::NEG_INFINITY, f64::max);
    let er = by_id("end_rotation");
    // measured 1.7e-12 relative (the 0.1 mm scan)
    assert!(
        (er["value"].as_f64().unwrap() - phi2 * theta).abs() < 1e-10 * phi2 * theta,
        "{er} vs {}",
        phi2 * theta
    );
    assert_eq!(er["limit"], json!(0.005));
    let de = by_id("deck_end_vertical_displacement");
    assert!((de["value"].as_f64().unwrap() - 0.5 * er["value"].as_f64().unwrap()).abs() < 1e-18);
    assert_eq!(de["limit"], json!(0.003));
    // what the sheet does not assess, with reasons: no car body (moving forces only), no
    // transverse model; the end rotation is judged (its limit was given)
    let na: Vec<&str> = sheet["not_assessed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["id"].as_str().unwrap())
        .collect();
    assert!(na.contains(&"deck_twist"), "{na:?}");
    for id in [
        "end_rotation",
        "deck_end_vertical_displacement",
        "comfort_car_body",
    ] {
        assert!(!na.contains(&id), "{na:?}");
    }
    // comfort by car-body acceleration: the largest of the interaction train's jobs against
    // b_v = 1.3 m/s² (good)
    let cb = by_id("comfort_car_body");
    let best_cb = recs
        .iter()
        .filter(|r| r["params"]["vehicle.train"] == json!("Shinkansen"))
        .map(|r| r["summary"]["max_car_body_accel_m_s2"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(cb["value"].as_f64().unwrap(), best_cb);
    assert!(best_cb > 0.0);
    assert_eq!(cb["limit"], json!(1.3));
    assert_eq!(cb["train"], json!("Shinkansen"));
    // every speed from 40 m/s to 1.2 V, ten HSLM trains and the Shinkansen; the report has the sheet
    let speeds: std::collections::BTreeSet<String> = recs
        .iter()
        .map(|r| r["params"]["speed_m_s"].to_string())
        .collect();
    assert_eq!(speeds.len() as u64, sheet["speeds"].as_u64().unwrap());
    assert_eq!(sheet["trains"].as_array().unwrap().len(), 11);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("Verification sheet"));
    assert!(md.contains("HSLM-A10"));
    // the same command again resumes: nothing to run, the same sheet
    let before = sheet["checks"].clone();
    run();
    assert_eq!(read(&out.join("en1991.json"))["checks"], before);
}

#[test]
fn en1991_bad_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_json(
        dir.path(),
        "c.json",
        &json!({"bridge": {"span_m": 15.0}, "vehicle": {"train": "HSLM-A1"}}),
    );
    let out = dir.path().join("out");
    let a = tbi()
        .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "300"])
        .args(["--bridge-type", "steel-composite", "--out"])
        .arg(&out)
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(err.contains("c.json") && err.contains("`vehicle`"), "{err}");
    assert!(!out.exists());
}

#[test]
fn en1991_screen_takes_the_branches_of_fig_6_9() {
    let dir = tempfile::tempdir().unwrap();
    let screen = |bridge: Value, v: &str, extra: &[&str]| {
        let case = write_json(dir.path(), "s.json", &json!({ "bridge": bridge }));
        tbi()
            .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", v])
            .args(["--screen", "--json"])
            .args(extra)
            .assert()
    };
    let json_of = |a: assert_cmd::assert::Assert| -> Value {
        serde_json::from_slice(&a.code(0).get_output().stdout).unwrap()
    };
    // 20 m: Fig. 6.10 from 80/20 = 4 Hz to 94.76·20^−0.748 = 10.08 Hz
    let span =
        |f: f64| json!({"span_m": 20.0, "first_frequency_hz": f, "mass_per_length_kg_m": 15000.0});
    let r = json_of(screen(span(5.0), "160", &[]));
    assert_eq!(r["dynamic_analysis_required"], json!(false));
    assert_eq!(r["n0_lower_hz"], json!(4.0));
    assert!((r["n0_upper_hz"].as_f64().unwrap() - 94.76 * 20f64.powf(-0.748)).abs() < 1e-12);
    assert!((r["n0_hz"].as_f64().unwrap() - 5.0).abs() < 1e-9);
    assert_eq!(r["l_phi_m"], json!(20.0));
    assert!(r.get("v_over_n0_lim_m").is_none());
    // above the upper bound: an analysis (exit 0 all the same)
    let r = json_of(screen(span(12.0), "160", &[]));
    assert_eq!(r["dynamic_analysis_required"], json!(true));
    assert!(r["branch"].as_str().unwrap().contains("Note 7"), "{r}");
    // 250 km/h, n_T > 1.2 n₀: Annex F, Table F.1 (L ≥ 20 m, ζ ≥ 1 %, m ≥ 15 t/m) 7.50 m
    let mut b = span(10.0);
    b["torsional_frequency_hz"] = json!(13.0);
    let r = json_of(screen(
        b.clone(),
        "250",
        &["--bridge-type", "prestressed-concrete"],
    ));
    assert_eq!(r["v_over_n0_lim_m"], json!(7.5));
    assert_eq!(r["dynamic_analysis_required"], json!(false));
    // a continuous deck at 160 km/h: none (Note 5); L_Φ = 1.2 × 25 m
    let cont = json!({"spans_m": [25.0, 25.0], "continuity": "continuous"});
    let r = json_of(screen(cont, "160", &[]));
    assert_eq!(r["dynamic_analysis_required"], json!(false));
    assert!((r["l_phi_m"].as_f64().unwrap() - 30.0).abs() < 1e-12);
    // --out writes screen.json, the same as printed
    let out = dir.path().join("o");
    let case = write_json(dir.path(), "t.json", &json!({ "bridge": span(5.0) }));
    let printed = json_of(
        tbi()
            .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "160"])
            .args(["--screen", "--json", "--out"])
            .arg(&out)
            .assert(),
    );
    assert_eq!(read(&out.join("screen.json")), printed);
    // bad input: n_T missing where the branch needs it, a span outside Fig. 6.10, an edition
    let out = dir.path().join("none");
    for (bridge, v, extra, needle) in [
        (span(5.0), "250", vec![], "torsional_frequency_hz"),
        (json!({"span_m": 120.0}), "160", vec![], "4 … 100 m"),
        (span(5.0), "160", vec!["--edition", "2030"], "2030"),
        (span(5.0), "160", vec!["--alpha", "1.1"], "--alpha"),
    ] {
        let case = write_json(dir.path(), "bad.json", &json!({ "bridge": bridge }));
        let a = tbi()
            .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", v])
            .arg("--screen")
            .args(&extra)
            .arg("--out")
            .arg(&out)
            .assert();
        let err = String::from_utf8_lossy(&a.code(2).get_output().stderr).to_string();
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(!out.exists(), "{needle}");
    }
}

#[test]
fn en1991_checks_every_span_of_a_series_and_of_a_continuous_deck() {
    let dir = tempfile::tempdir().unwrap();
    // EI = 7.386e9 N·m², m = 10 t/m: f₁ = π/(2L²) √(EI/m) = 9.375 Hz at 12 m, 6.0 Hz at 15 m
    let (ei, m) = (7.386e9f64, 1e4f64);
    let f1 = |l: f64| std::f64::consts::PI / (2.0 * l * l) * (ei / m).sqrt();
    let sheet_of = |name: &str, bridge: Value, extra: &[&str]| {
        let case = write_json(
            dir.path(),
            &format!("{name}.json"),
            &json!({ "bridge": bridge }),
        );
        let out = dir.path().join(name);
        let a = tbi()
            .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "160"])
            .args(["--bridge-type", "reinforced-concrete", "--quiet", "--out"])
            .arg(&out)
            .args(extra)
            .assert();
        let code = a.get_output().status.code().unwrap();
        assert!(code == 0 || code == 1, "{:?}", a.get_output());
        let recs = records(&out.join("jobs.jsonl"));
        (read(&out.join("en1991.json")), recs)
    };
    let check = |sheet: &Value, id: &str| {
        sheet["checks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == json!(id))
            .unwrap_or_else(|| panic!("check {id}"))
            .clone()
    };
    // Table 6.6 (reinforced concrete, L < 20 m): ζ = 1.5 + 0.07 (20 − L) %; Δζ of Eq. (6.13)
    let zeta = |l: f64| (1.5 + 0.07 * (20.0 - l)) / 100.0;
    let dzeta = |l: f64| {
        (0.0187 * l - 0.00064 * l * l)
            / (1.0 - 0.0441 * l - 0.0044 * l * l + 0.000255 * l.powi(3))
            / 100.0
    };
    let close = |a: &Value, b: f64| (a.as_f64().unwrap() - b).abs() < 1e-15;

    // a series of a 12 m and a 15 m span
    let series = json!({"spans_m": [12.0, 15.0], "youngs_modulus_pa": ei,
        "second_moment_m4": 1.0, "mass_per_length_kg_m": m, "modes": 4});
    let (sheet, recs) = sheet_of("series", series, &[]);
    assert_eq!(sheet["spans_m"], json!([12.0, 15.0]));
    // each span damped at its own length
    let z = &sheet["trains"][0]["damping_ratio_per_span"];
    assert!(
        close(&z[0], zeta(12.0) + dzeta(12.0)) && close(&z[1], zeta(15.0) + dzeta(15.0)),
        "{z}"
    );
    // per-span checks, each the largest of its span over the records
    for (k, id) in [(0, "phi_dyn_deflection"), (1, "phi_dyn_deflection_span2")] {
        let c = check(&sheet, id);
        let best = recs
            .iter()
            .map(|r| r["summary"]["spans"][k]["daf"].as_f64().unwrap())
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(c["value"].as_f64().unwrap(), best - 1.0, "{id}");
        assert_eq!(c["span"], json!(k + 1));
    }
    for id in [
        "design_deflection_span2",
        "deflection_l600_span2",
        "comfort_deflection_span2",
    ] {
        assert_eq!(check(&sheet, id)["span"], json!(2), "{id}");
    }
    assert_eq!(
        check(&sheet, "deflection_l600_span2")["limit"],
        json!(15.0 / 600.0)
    );
    // two spans: k = 0.7 in the comfort check's wording
    assert!(check(&sheet, "comfort_deflection")
        .to_string()
        .contains("k = 0.7000"));
    // the governing check is the one with the highest utilisation, with its span
    let gov = sheet["governing_check"].as_str().unwrap();
    let u = |c: &Value| c["utilisation"].as_f64().unwrap_or(f64::NEG_INFINITY);
    let top = sheet["checks"]
        .as_array()
        .unwrap()
        .iter()
        .max_by(|a, b| u(a).total_cmp(&u(b)))
        .unwrap();
    assert_eq!(top["id"], json!(gov));
    assert_eq!(sheet["governing_span"], top["span"]);
    // the speeds are refined at the resonances of both spans: f₁(12 m) D/4 for HSLM-A4
    // (D = 21 m) and f₁(15 m) D/3
    let speeds: Vec<f64> = recs
        .iter()
        .map(|r| r["params"]["speed_m_s"].as_f64().unwrap())
        .collect();
    for v in [f1(12.0) * 21.0 / 4.0, f1(15.0) * 21.0 / 3.0] {
        let v = (v * 1e4).round() / 1e4;
        assert!(speeds.contains(&v), "{v}");
    }

    // a deck continuous over two 15 m spans: L_Φ = 1.2 × 15 = 18 m, damped at L_Φ
    let cont = json!({"spans_m": [15.0, 15.0], "continuity": "continuous",
        "youngs_modulus_pa": ei, "second_moment_m4": 1.0, "mass_per_length_kg_m": m,
        "modes": 8});
    let (sheet, recs) = sheet_of("continuous", cont.clone(), &[]);
    // moments, shears and reactions of the moving-force trains: φ'dyn like for like (the
    // dynamic extreme over the static extreme of the same sign, the same train) and the
    // design value against Φ × (LM71 "+" SW/0)
    let c = check(&sheet, "phi_dyn_bending_moment_support2");
    let amp = |f: &Value| {
        let g = |k: &str| f[k].as_f64().unwrap();
        if g("static_max").abs() >= g("static_min").abs() {
            g("max") / g("static_max")
        } else {
            g("min") / g("static_min")
        }
    };
    let best = recs
        .iter()
        .flat_map(|r| r["summary"]["forces"].as_array().unwrap().iter())
        .filter(|f| f["id"] == json!("bending_moment_support2"))
        .map(amp)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(c["value"].as_f64().unwrap(), best - 1.0);
    let d = check(&sheet, "design_bending_moment_support2");
    let phi_static = sheet["static"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["id"] == json!("bending_moment_support2"))
        .unwrap()["phi_times_static"]
        .as_f64()
        .unwrap();
    // a hogging moment: the design value is the more negative of the two branches
    assert!(
        phi_static < 0.0 && d["value"].as_f64().unwrap() <= phi_static,
        "{d}"
    );
    for id in ["phi_dyn_shear_span2_right", "design_reaction_support3"] {
        check(&sheet, id);
    }
    assert!(close(&sheet["dynamic_factor"]["l_phi_m"], 18.0));
    let z = &sheet["trains"][0]["damping_ratio_per_span"];
    assert_eq!(z.as_array().unwrap().len(), 1);
    assert!(close(&z[0], zeta(18.0) + dzeta(18.0)), "{z}");
    assert!(check(&sheet, "design_deflection_span2")
        .to_string()
        .contains("SW/0"));
    // or at the longest span
    let (sheet, _) = sheet_of("longest", cont, &["--damping-length", "longest"]);
    let z = &sheet["trains"][0]["damping_ratio_per_span"];
    assert!(close(&z[0], zeta(15.0) + dzeta(15.0)), "{z}");
    assert!(sheet["damping"].as_str().unwrap().contains("longest"));
}

#[test]
fn en1991_short_spans_need_hslm_b_with_n_and_d_given() {
    let dir = tempfile::tempdir().unwrap();
    let case = |l: f64| {
        write_json(
            dir.path(),
            &format!("s{l}.json"),
            &json!({"bridge": {"span_m": l, "first_frequency_hz": 20.0,
                "mass_per_length_kg_m": 10000.0, "modes": 3}}),
        )
    };
    let en = |l: f64, extra: &[&str], out: &std::path::Path| {
        tbi()
            .args([
                "en1991",
                case(l).to_str().unwrap(),
                "--line-speed-km-h",
                "200",
            ])
            .args(["--bridge-type", "reinforced-concrete", "--quiet", "--out"])
            .arg(out)
            .args(extra)
            .assert()
    };
    // a 5 m span without N and d: refused, saying what to give, nothing written
    let out = dir.path().join("a");
    let a = en(5.0, &[], &out).code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("below 7 m") && err.contains("--hslm-b N,D"),
        "{err}"
    );
    assert!(!out.exists());
    // HSLM-B on a span that does not need it: refused
    let a = en(15.0, &["--hslm-b", "10,3.5"], &out).code(2);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("--hslm-b"));
    assert!(!out.exists());
    // with N and d: HSLM-B runs next to HSLM-A, with its spacing for the resonances
    let a = en(5.0, &["--hslm-b", "10,3.5"], &out);
    let code = a.get_output().status.code().unwrap();
    assert!(code == 0 || code == 1);
    let sheet = read(&out.join("en1991.json"));
    let b = sheet["trains"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["name"] == json!("HSLM-B"))
        .expect("HSLM-B among the trains")
        .clone();
    assert_eq!(b["load_spacing_m"], json!(3.5));
    assert_eq!(b["moving_forces"], json!(true));
    let recs = records(&out.join("jobs.jsonl"));
    let rb: Vec<&Value> = recs
        .iter()
        .filter(|r| r["params"]["vehicle.train"] == json!("HSLM-B"))
        .collect();
    assert!(!rb.is_empty());
    // ten forces of 170 kN
    let loads = rb[0]["summary"]["static_axle_loads_n"].as_array().unwrap();
    assert_eq!(loads.len(), 10);
    assert!(loads.iter().all(|p| p.as_f64() == Some(170e3)));
    // HSLM-B runs at every speed of the shared speed axis
    assert_eq!(rb.len() as u64, sheet["speeds"].as_u64().unwrap());
}

#[test]
fn en1991_gives_the_case_contact_law_to_the_interaction_trains_only() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_json(
        dir.path(),
        "c.json",
        &json!({"bridge": {"span_m": 15.0, "first_frequency_hz": 7.0,
            "mass_per_length_kg_m": 12000.0, "modes": 4, "sections_m": [4.0]},
            "contact": {"model": "hertz"}}),
    );
    let out = dir.path().join("out");
    let a = tbi()
        .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "160"])
        .args([
            "--bridge-type",
            "reinforced-concrete",
            "--quiet",
            "--train",
            "Shinkansen",
        ])
        .arg("--out")
        .arg(&out)
        .assert();
    let code = a.get_output().status.code().unwrap();
    assert!(code == 0 || code == 1, "{:?}", a.get_output());
    let recs = records(&out.join("jobs.jsonl"));
    // the screen decides on the bridge whatever the contact
    let sheet = read(&out.join("en1991.json"));
    assert!(
        sheet["screening"].get("not_decided").is_none(),
        "{}",
        sheet["screening"]
    );
    for r in &recs {
        let interaction = r["params"]["vehicle.train"] == json!("Shinkansen");
        // the HSLM trains stay moving forces on the rigid model; the Shinkansen's wheels ride
        // on Hertz contact and report their running safety
        assert_eq!(
            r["params"]["contact"],
            if interaction {
                json!({"model": "hertz"})
            } else {
                Value::Null
            }
        );
        assert_eq!(r["summary"].get("running_safety").is_some(), interaction);
        // every train has the section's moment: its static extreme is the influence line
        // η(a) = a (L − x)/L (a ≤ x), x (L − a)/L (a ≥ x) under the train's static axle loads,
        // here maximised over the train's positions every 1 mm
        let f = r["summary"]["forces"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["id"] == json!("bending_moment_section1"))
            .unwrap_or_else(|| panic!("no section moment: {}", r["params"]))
            .clone();
        let num = |v: &Value| v.as_f64().unwrap();
        let (l, x) = (15.0, 4.0);
        let eta = |a: f64| {
            if !(0.0..=l).contains(&a) {
                0.0
            } else if a <= x {
                a * (l - x) / l
            } else {
                x * (l - a) / l
            }
        };
        let axles: Vec<f64> = r["summary"]["axle_positions_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(num)
            .collect();
        let loads: Vec<f64> = r["summary"]["static_axle_loads_n"]
            .as_array()
            .unwrap()
            .iter()
            .map(num)
            .collect();
        let reach = axles.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        let mut best = 0.0f64;
        for i in 0..=((l + reach) * 1000.0) as usize {
            let front = i as f64 * 1e-3;
            let m: f64 = axles
                .iter()
                .zip(&loads)
                .map(|(a, p)| p * eta(front - a.abs()))
                .sum();
            best = best.max(m);
        }
        // measured: up to 4.2e-4 (HSLM at the top speeds: the exact solver takes the extremes
        // at its samples, and the line's kink at x falls between two), 8.4e-5 for the Shinkansen
        // (Newmark's steps), 4e-16 where a sample meets the kink
        let got = num(&f["static_max"]);
        assert!(
            (got - best).abs() <= 2e-3 * best,
            "{}: {got} vs {best}",
            r["params"]
        );
        assert!(num(&f["max"]) > 0.0);
    }
    for id in [
        "phi_dyn_bending_moment_section1",
        "design_bending_moment_section1",
        "design_shear_section1",
    ] {
        assert!(
            sheet["checks"]
                .as_array()
                .unwrap()
                .iter()
                .any(|c| c["id"] == json!(id)),
            "{id} among the checks"
        );
    }
}

/// The rough-track increment: the sheet's numbers recomputed from the two studies' records,
/// the analysis on the smooth track, and the increment proportional to the roughness'
/// amplitude as it goes to zero (A × 4: amplitudes × 2).
#[test]
fn en1991_rough_track_increment_agrees_with_its_records_and_scales_with_the_roughness() {
    let dir = tempfile::tempdir().unwrap();
    let run = |a: f64, name: &str| {
        let case = write_json(
            dir.path(),
            &format!("{name}.json"),
            &json!({"bridge": {"span_m": 15.0, "first_frequency_hz": 7.0,
                "mass_per_length_kg_m": 12000.0, "modes": 4},
                "track": {"random": {"spectrum": "custom", "roughness_coefficient_m3_cycle": a}}}),
        );
        let out = dir.path().join(name);
        let o = tbi()
            .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "150"])
            .args(["--bridge-type", "reinforced-concrete", "--quiet"])
            .args(["--train", "Shinkansen", "--roughness-samples", "3"])
            .arg("--out")
            .arg(&out)
            .assert()
            .get_output()
            .clone();
        assert!(matches!(o.status.code(), Some(0 | 1)), "{o:?}");
        out
    };
    let out = run(1e-12, "small");
    let sheet = read(&out.join("en1991.json"));
    let rt = &sheet["rough_track"];
    assert_eq!(rt["samples"], json!(3));
    assert_eq!(rt["samples_used"], json!(3));
    assert_eq!(rt["jobs_failed"], json!(0));
    // the analysis' own study has no roughness; the rough one has it, Shinkansen only
    let study = read(&out.join("en1991_study.json"));
    assert!(study["base"]["track"].get("random").is_none(), "{study}");
    let smooth = records(&out.join("jobs.jsonl"));
    let rough = records(&out.join("rough_track/jobs.jsonl"));
    assert!(rough
        .iter()
        .all(|r| r["params"]["vehicle.train"] == json!("Shinkansen")));
    let speeds = smooth
        .iter()
        .filter(|r| r["params"]["vehicle.train"] == json!("Shinkansen"))
        .count();
    assert_eq!(rough.len(), 3 * speeds);
    // the deflection's increment from the records: per realisation the largest DAF less the
    // smooth track's largest (same train)
    let largest = |it: &mut dyn Iterator<Item = &Value>| {
        it.map(|r| r["summary"]["daf"].as_f64().unwrap())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let phi_smooth = largest(
        &mut smooth
            .iter()
            .filter(|r| r["params"]["vehicle.train"] == json!("Shinkansen")),
    ) - 1.0;
    let inc: Vec<f64> = (0..3)
        .map(|s| largest(&mut rough.iter().filter(|r| r["sample"] == json!(s))) - 1.0 - phi_smooth)
        .collect();
    let rows = rt["rows"].as_array().unwrap();
    let row = |id: &str| {
        rows.iter()
            .find(|r| r["id"] == json!(id))
            .unwrap_or_else(|| panic!("row {id}"))
    };
    let d = row("deflection");
    assert_eq!(d["smooth"].as_f64().unwrap(), phi_smooth);
    let mean = inc.iter().sum::<f64>() / 3.0;
    assert!((d["increment_mean"].as_f64().unwrap() - mean).abs() <= 1e-15);
    let max = inc.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(d["increment_max"].as_f64().unwrap(), max);
    // a small roughness gives a small increment, and four times the PSD (twice the
    // amplitudes, the same phases) twice the increment
    assert!(mean.abs() < 1e-3, "{mean}");
    let out4 = run(4e-12, "four");
    let rt4 = read(&out4.join("en1991.json"))["rough_track"].clone();
    for r in rows {
        let r4 = rt4["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["id"] == r["id"])
            .unwrap();
        let (m, m4) = (
            r["increment_mean"].as_f64().unwrap(),
            r4["increment_mean"].as_f64().unwrap(),
        );
        // measured: within 5.5e-3 of 2 for the mid-span deflection, 1.4e-3 for the reactions
        // and shears, 1.1e-10 for the deck acceleration and the mid-span moment (their
        // largest stays at the same instant)
        let tol = match r["id"].as_str().unwrap() {
            "deflection" => 2e-2,
            "deck_acceleration" | "bending_moment_span1" => 1e-9,
            _ => 1e-2,
        };
        assert!((m4 / m - 2.0).abs() < tol, "{}: {m} → {m4}", r["id"]);
    }
    // --roughness-samples without roughness, or out of range: exit 2, nothing written
    let plain = write_json(
        dir.path(),
        "plain.json",
        &json!({"bridge": {"span_m": 15.0, "first_frequency_hz": 7.0,
            "mass_per_length_kg_m": 12000.0, "modes": 4}}),
    );
    let seeded = write_json(
        dir.path(),
        "seeded.json",
        &json!({"bridge": {"span_m": 15.0, "first_frequency_hz": 7.0,
            "mass_per_length_kg_m": 12000.0, "modes": 4},
            "track": {"random": {"class": 4, "seed": 7}}}),
    );
    let small = dir.path().join("small.json");
    let cases: [(&std::path::Path, &[&str], &str); 4] = [
        (
            &plain,
            &["--roughness-samples", "3", "--train", "Shinkansen"],
            "--roughness-samples 3: the case",
        ),
        (
            &small,
            &["--roughness-samples", "2", "--train", "Shinkansen"],
            "out of range [3, 1000]",
        ),
        // only moving-force trains: nothing to sample
        (&small, &["--roughness-samples", "3"], "moving-force model"),
        (&seeded, &["--train", "Shinkansen"], "track.random.seed"),
    ];
    for (case, args, words) in cases {
        let bad = dir.path().join("bad");
        let a = tbi()
            .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "150"])
            .args(["--bridge-type", "reinforced-concrete"])
            .args(args)
            .arg("--out")
            .arg(&bad)
            .assert()
            .code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(err.contains(words), "{err}");
        assert!(!bad.exists());
    }
}

#[test]
fn en1991_runs_trains_given_as_axle_lists_like_the_same_train_of_the_library() {
    // HSLM-A1's axles (as `tbi trains --json` prints them) written as an axle list under
    // another name: the sheet runs it as moving forces beside the library's HSLM-A1, with the
    // same damping (Δζ), the same peaks and the same φ'dyn
    let dir = tempfile::tempdir().unwrap();
    let a = tbi()
        .args(["trains", "HSLM-A1", "--json"])
        .assert()
        .success();
    let a1: Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
    let rows: String = a1["axles_m"]
        .as_array()
        .unwrap()
        .iter()
        .zip(a1["loads_n"].as_array().unwrap())
        .map(|(x, p)| format!("{},{}\n", x.as_f64().unwrap(), p.as_f64().unwrap()))
        .collect();
    let csv = dir.path().join("a1_axles.csv");
    std::fs::write(&csv, format!("position_m,load_n\n{rows}")).unwrap();
    let case = write_json(
        dir.path(),
        "bridge.json",
        &json!({"bridge": {"span_m": 15.0, "first_frequency_hz": 7.0,
            "mass_per_length_kg_m": 12000.0, "modes": 4}}),
    );
    let run_with = |file: &std::path::Path, out: &std::path::Path| {
        tbi()
            .args(["en1991", case.to_str().unwrap(), "--line-speed-km-h", "160"])
            .args(["--bridge-type", "reinforced-concrete", "--quiet"])
            .arg("--train-file")
            .arg(file)
            .arg("--out")
            .arg(out)
            .assert()
    };
    let out = dir.path().join("out");
    let run = run_with(&csv, &out);
    let code = run.get_output().status.code().unwrap();
    assert!(code == 0 || code == 1, "{:?}", run.get_output());
    let sheet = read(&out.join("en1991.json"));
    assert_eq!(sheet["jobs_failed"], json!(0));
    let train = |name: &str| {
        sheet["per_train"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["train"] == json!(name))
            .unwrap_or_else(|| panic!("{name} in {}", sheet["per_train"]))
            .clone()
    };
    let (lib, list) = (train("HSLM-A1"), train("a1_axles"));
    assert_eq!(lib["damping_ratio"], list["damping_ratio"]);
    for k in ["max_deck_accel_m_s2", "phi_dyn"] {
        let (x, y) = (lib[k].as_f64().unwrap(), list[k].as_f64().unwrap());
        // measured: equal to round-off (the same axles and loads through the same solver)
        assert!((x - y).abs() <= 1e-12 * x.abs(), "{k}: {x} vs {y}");
    }
    assert_eq!(
        lib["speed_of_max_deck_accel_m_s"],
        list["speed_of_max_deck_accel_m_s"]
    );
    let setup_of = |name: &str| {
        sheet["trains"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["name"] == json!(name))
            .unwrap_or_else(|| panic!("{name} in {}", sheet["trains"]))
            .clone()
    };
    let setup = setup_of("a1_axles");
    assert_eq!(setup["moving_forces"], json!(true));
    // an axle list has no load spacing: its resonances are refined at its signature's peaks,
    // which for HSLM-A1's axles include d/3 = 6 m (d = 18 m, its coach length; the only d/k
    // among the analysis's wavelengths v/f, up to 1.2 × 160 km/h over 7 Hz = 7.6 m), and the
    // library's train has none, its speeds refined at f d/k
    assert!(setup.get("load_spacing_m").is_none_or(|d| d.is_null()));
    let peaks: Vec<f64> = setup["signature_wavelengths_m"]
        .as_array()
        .expect("signature peaks")
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let near = peaks
        .iter()
        .map(|l| (l - 6.0).abs() / 6.0)
        .fold(f64::INFINITY, f64::min);
    // measured: 1.7e-3 (damping moves the peak off d/3)
    assert!(near < 1e-2, "{peaks:?}");
    assert!(setup_of("HSLM-A1").get("signature_wavelengths_m").is_none());
    // every record of the axle list is told apart from HSLM-A1's: as many as each train has
    let recs = records(&out.join("jobs.jsonl"));
    let of = |units: bool| {
        recs.iter()
            .filter(|r| {
                r["params"]
                    .get("vehicle.units")
                    .is_some_and(|u| !u.is_null())
                    == units
            })
            .count()
    };
    assert_eq!(of(true) * 10, of(false));
    // a formation named as a library train is refused, naming the file; nothing is written
    let clash = dir.path().join("HSLM-A2.csv");
    std::fs::write(&clash, format!("position_m,load_n\n{rows}")).unwrap();
    let out2 = dir.path().join("out2");
    // exit 2, the file and the reason named, nothing written
    let refused = |file: &std::path::Path, needles: [&str; 2]| {
        let a = run_with(file, &out2).code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(needles.iter().all(|n| err.contains(n)), "{err}");
        assert!(!out2.exists());
    };
    refused(&clash, ["HSLM-A2.csv", "a train of the library"]);
    // two formations with the same axles and loads cannot be told apart: refused
    let twice: String = ["a", "b"]
        .iter()
        .flat_map(|f| rows.lines().map(move |r| format!("{f},{r}\n")))
        .collect();
    let both = dir.path().join("twice.csv");
    std::fs::write(&both, format!("formation,position_m,load_n\n{twice}")).unwrap();
    refused(&both, ["twice.csv", "`b` has the axles and loads of `a`"]);
}
