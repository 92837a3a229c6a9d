//! A compatibility screen of train formations on bridges, in two stages: the DER estimate of
//! each pair's largest mid-span acceleration from the train's signature (no time integration),
//! then exact modal passages only for the pairs the estimate does not clear by the margin.
//!
//! Speeds: 40 m/s to 1.2 × the line speed. The estimate runs every 0.5 m/s; the exact stage
//! every 1 m/s, then every 0.1 m/s within ±1 m/s of the three worst speeds (the resonances). A
//! pair passes when its largest deck acceleration (EN 1990 band, every deck point of the span)
//! is at most the deck limit. Each pair is a function of its bridge and train alone: the result
//! does not depend on the threads or the order.

use rayon::prelude::*;
use serde::Serialize;
use tbi_solver::signature::DerSpan;

use crate::study::catalogue::{BridgeEntry, Formation};

/// How to screen.
#[derive(Debug, Clone, Copy)]
pub struct ScreenOptions {
    /// The line speed \[km/h\]; speeds run to 1.2 × it.
    pub line_speed_km_h: f64,
    /// The deck-acceleration limit \[m/s²\].
    pub limit_m_s2: f64,
    /// A pair is cleared by its estimate when estimate × margin ≤ limit.
    pub margin: f64,
    /// Run the exact stage for every pair (to check the margin).
    pub all_exact: bool,
}

/// Which stage decided a pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    Signature,
    Exact,
}

/// The screen of one bridge and one train.
#[derive(Debug, Clone, Serialize)]
pub struct PairResult {
    pub bridge: String,
    pub train: String,
    /// The DER estimate of the largest mid-span acceleration and its speed.
    pub estimate_m_s2: f64,
    pub estimate_speed_m_s: f64,
    /// The exact passages' largest deck acceleration (EN band) and its speed, when run.
    pub exact_m_s2: Option<f64>,
    pub exact_speed_m_s: Option<f64>,
    /// The decisive acceleration over the limit.
    pub ratio_to_limit: f64,
    pub pass: bool,
    pub stage: Stage,
    /// An exact passage that failed (its message); the pair is then not verified.
    pub error: Option<String>,
}

/// The speeds from `from` to `to` every `step` (the last one `to`).
fn speeds(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step + 1e-9).floor() as usize;
    let mut v: Vec<f64> = (0..=n).map(|i| from + step * i as f64).collect();
    if v.last().is_some_and(|&l| to - l > 1e-9) {
        v.push(to);
    }
    v
}

/// The case of one exact passage of `train` over `bridge` at `v`: every mode up to the EN 1990
/// band's upper frequency, max(30 Hz, 1.5 f₀, f₃).
fn passage_case(bridge: &BridgeEntry, train: &Formation, v: f64) -> serde_json::Value {
    let f1 = bridge.first_frequency_hz;
    let cutoff = (30.0f64).max(9.0 * f1);
    serde_json::json!({
        "speed_m_s": v,
        "bridge": {"span_m": bridge.span_m, "first_frequency_hz": f1,
                   "mass_per_length_kg_m": bridge.mass_per_length_kg_m,
                   "damping_ratio": bridge.damping_ratio, "max_frequency_hz": cutoff * (1.0 + 1e-9)},
        "vehicle": train.vehicle(),
    })
}

/// The largest EN-band deck acceleration of an exact passage \[m/s²\].
fn exact_passage(bridge: &BridgeEntry, train: &Formation, v: f64) -> Result<f64, String> {
    let case: tbi_solver::Case =
        serde_json::from_value(passage_case(bridge, train, v)).map_err(|e| e.to_string())?;
    let params = case.resolve().map_err(|e| e.to_string())?;
    let s = tbi_solver::simulate_with(&params, &tbi_solver::Options::default())
        .map_err(|e| e.to_string())?
        .summary;
    Ok(s.max_deck_accel_en1990_m_s2)
}

/// The exact stage: the largest deck acceleration over the speeds and where, refined at the
/// three worst coarse speeds.
fn exact_stage(bridge: &BridgeEntry, train: &Formation, v_max: f64) -> Result<(f64, f64), String> {
    let coarse = speeds(40.0, v_max, 1.0);
    let mut seen: Vec<(f64, f64)> = Vec::new();
    for &v in &coarse {
        seen.push((v, exact_passage(bridge, train, v)?));
    }
    let mut worst = seen.clone();
    worst.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.total_cmp(&b.0)));
    for &(v0, _) in worst.iter().take(3) {
        for v in speeds((v0 - 1.0).max(40.0), (v0 + 1.0).min(v_max), 0.1) {
            if !seen.iter().any(|s| (s.0 - v).abs() < 1e-9) {
                seen.push((v, exact_passage(bridge, train, v)?));
            }
        }
    }
    Ok(seen
        .into_iter()
        .fold((f64::NEG_INFINITY, f64::NAN), |best, (v, a)| {
            if a > best.0 || (a == best.0 && v < best.1) {
                (a, v)
            } else {
                best
            }
        }))
}

/// Screen one pair.
pub fn screen_pair(bridge: &BridgeEntry, train: &Formation, o: &ScreenOptions) -> PairResult {
    let v_max = 1.2 * o.line_speed_km_h / 3.6;
    let der = DerSpan {
        span_m: bridge.span_m,
        mass_per_length_kg_m: bridge.mass_per_length_kg_m,
        first_frequency_hz: bridge.first_frequency_hz,
        damping_ratio: bridge.damping_ratio,
    };
    let (estimate, estimate_speed) = der.max_acceleration(&train.axles, &speeds(40.0, v_max, 0.5));
    let cleared = estimate * o.margin <= o.limit_m_s2;
    let mut r = PairResult {
        bridge: bridge.id.clone(),
        train: train.name.clone(),
        estimate_m_s2: estimate,
        estimate_speed_m_s: estimate_speed,
        exact_m_s2: None,
        exact_speed_m_s: None,
        ratio_to_limit: estimate / o.limit_m_s2,
        pass: cleared,
        stage: Stage::Signature,
        error: None,
    };
    if cleared && !o.all_exact {
        return r;
    }
    match exact_stage(bridge, train, v_max) {
        Ok((a, v)) => {
            r.exact_m_s2 = Some(a);
            r.exact_speed_m_s = Some(v);
            if !cleared {
                r.stage = Stage::Exact;
                r.ratio_to_limit = a / o.limit_m_s2;
                r.pass = a <= o.limit_m_s2;
            }
        }
        Err(e) => {
            r.stage = Stage::Exact;
            r.pass = false;
            r.ratio_to_limit = f64::NAN;
            r.error = Some(e);
        }
    }
    r
}

/// Screen every bridge × train, bridges outermost (in catalogue order), on all threads.
pub fn screen(bridges: &[BridgeEntry], trains: &[Formation], o: &ScreenOptions) -> Vec<PairResult> {
    screen_shard(bridges, trains, o, 0, 1)
        .into_iter()
        .map(|(_, r)| r)
        .collect()
}

/// The pairs k (k = bridge × trains + train) with k mod `count` = `index`, with their k.
pub fn screen_shard(
    bridges: &[BridgeEntry],
    trains: &[Formation],
    o: &ScreenOptions,
    index: usize,
    count: usize,
) -> Vec<(usize, PairResult)> {
    let nt = trains.len();
    let pairs: Vec<usize> = (0..bridges.len() * nt)
        .filter(|k| k % count == index)
        .collect();
    pairs
        .par_iter()
        .map(|&k| (k, screen_pair(&bridges[k / nt], &trains[k % nt], o)))
        .collect()
}
