//! `tbi screen`: every train formation of a catalogue on every bridge of a catalogue, in two
//! stages (the signature estimate, then exact passages where it does not clear the limit by
//! the margin); the compatibility matrix, its summary and its report.

use std::path::{Path, PathBuf};

use crate::en1991::Deck;
use crate::io::input::InputError;
use crate::run::runner::worker_threads;
use crate::run::screen::{screen_shard, PairResult, ScreenOptions, Stage};
use crate::study::catalogue::{read_bridges, read_trains, Formation};
use crate::study::ShardSpec;

/// The margin by default: the estimate must be below limit / 1.6 to clear a pair. On the
/// committed example (1 050 pairs, every one also run exactly) the exact band acceleration over
/// the estimate reached 1.53 at the 99th percentile and 2.49 at most (higher modes and the
/// forced response the estimate leaves out), and no margin above 1.275 cleared a pair that
/// fails exactly (docs/screen.md).
pub const DEFAULT_MARGIN: f64 = 1.6;

/// What `tbi screen` was asked.
#[derive(Debug, Clone)]
pub struct ScreenArgs {
    pub bridges: PathBuf,
    pub trains: Option<PathBuf>,
    pub library_trains: Vec<String>,
    pub line_speed_km_h: f64,
    pub deck: Deck,
    pub margin: f64,
    pub all_exact: bool,
    pub out: PathBuf,
    pub threads: Option<usize>,
    pub quiet: bool,
    /// Run only the pairs k with k mod N = I into DIR/shards/I.csv.
    pub shard: Option<ShardSpec>,
    /// Join DIR/shards/*.csv into the outputs of an unsharded run.
    pub merge: bool,
}

/// A library train's axles as a formation.
fn library_formation(name: &str) -> anyhow::Result<Formation> {
    let v = super::trains::resolve_train(name)?;
    let canonical = tbi_solver::trains::names()
        .into_iter()
        .find(|k| k.eq_ignore_ascii_case(name))
        .map_or(name.to_string(), |k| k.to_string());
    let (x, p) = v.static_axles();
    Ok(Formation {
        name: canonical,
        axles: x.into_iter().zip(p).collect(),
    })
}

/// Run the screen and write DIR/screen.csv, screen.json, screen_heatmap.svg and report.md.
/// Exit code 1 when a pair fails.
pub fn screen_command(a: &ScreenArgs) -> anyhow::Result<u8> {
    if !(a.line_speed_km_h.is_finite() && a.line_speed_km_h > 120.0) {
        return Err(InputError(format!(
            "--line-speed-km-h: {}; accepted: above 120 km/h (the speeds run from 40 m/s to 1.2 × \
             the line speed)",
            a.line_speed_km_h
        ))
        .into());
    }
    if !(a.margin.is_finite() && a.margin >= 1.0) {
        return Err(InputError(format!("--margin: {}; accepted: >= 1", a.margin)).into());
    }
    let bridges = read_bridges(&a.bridges)?;
    let mut trains = match &a.trains {
        Some(p) => read_trains(p)?,
        None => Vec::new(),
    };
    for n in &a.library_trains {
        trains.push(library_formation(n)?);
    }
    if trains.is_empty() {
        return Err(InputError("no trains: give --trains FILE|DIR or --train NAME".into()).into());
    }
    let mut names: Vec<&str> = trains.iter().map(|t| t.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(InputError(format!("train `{}` is given twice", w[0])).into());
    }
    let o = ScreenOptions {
        line_speed_km_h: a.line_speed_km_h,
        limit_m_s2: a.deck.limit_m_s2(),
        margin: a.margin,
        all_exact: a.all_exact,
    };
    let fingerprint = serde_json::json!({
        "bridges": bridges.iter().map(|b| format!("{b:?}")).collect::<Vec<_>>(),
        "trains": trains.iter().map(|t| format!("{t:?}")).collect::<Vec<_>>(),
        "line_speed_km_h": a.line_speed_km_h, "limit_m_s2": o.limit_m_s2, "margin": o.margin,
        "all_exact": o.all_exact,
    });
    let shards_dir = a.out.join("shards");
    let start = std::time::Instant::now();
    let results = if a.merge {
        merge_shards(&shards_dir, &fingerprint, bridges.len() * trains.len())?
    } else {
        let threads = worker_threads(a.threads, a.quiet);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let (index, count) = a.shard.map_or((0, 1), |s| (s.index, s.count));
        let part = pool.install(|| screen_shard(&bridges, &trains, &o, index, count));
        if a.shard.is_some() {
            std::fs::create_dir_all(&shards_dir)
                .map_err(|e| InputError::at(&shards_dir, format!("cannot create: {e}")))?;
            let meta = serde_json::json!({"count": count, "inputs": fingerprint});
            std::fs::write(
                shards_dir.join(format!("{index}.json")),
                serde_json::to_string_pretty(&meta)? + "\n",
            )?;
            write_rows(&shards_dir.join(format!("{index}.csv")), &part)?;
            if !a.quiet {
                eprintln!(
                    "screen shard {index}/{count}: {} pairs -> {}",
                    part.len(),
                    shards_dir.display()
                );
            }
            return Ok(0);
        }
        part.into_iter().map(|(_, r)| r).collect()
    };
    let wall_s = start.elapsed().as_secs_f64();
    std::fs::create_dir_all(&a.out)
        .map_err(|e| InputError::at(&a.out, format!("cannot create: {e}")))?;
    write_csv(&a.out.join("screen.csv"), &results)?;
    let summary = summary_json(a, &o, bridges.len(), &trains, &results, wall_s);
    std::fs::write(
        a.out.join("screen.json"),
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    std::fs::write(
        a.out.join("screen_heatmap.svg"),
        heatmap_svg(
            &bridges.iter().map(|b| b.id.clone()).collect::<Vec<_>>(),
            &trains,
            &results,
        )?,
    )?;
    std::fs::write(
        a.out.join("report.md"),
        report_md(a, &o, &summary, &results),
    )?;
    let failed = results.iter().filter(|r| !r.pass).count();
    if !a.quiet {
        eprintln!(
            "screen: {} bridges × {} trains = {} pairs: {} cleared by the signature, {} by exact \
             passages, {failed} fail ({wall_s:.1} s) -> {}",
            bridges.len(),
            trains.len(),
            results.len(),
            results
                .iter()
                .filter(|r| r.stage == Stage::Signature)
                .count(),
            results
                .iter()
                .filter(|r| r.stage == Stage::Exact && r.pass)
                .count(),
            a.out.display()
        );
    }
    Ok(u8::from(failed > 0))
}

/// The columns of a pair's row.
const COLUMNS: [&str; 10] = [
    "bridge",
    "train",
    "verdict",
    "stage",
    "ratio_to_limit",
    "estimate_m_s2",
    "estimate_speed_m_s",
    "exact_max_deck_accel_m_s2",
    "exact_speed_m_s",
    "error",
];

/// A pair's row (floats in their shortest round-trip form).
fn row(r: &PairResult) -> Vec<String> {
    let f = |x: f64| format!("{x:?}");
    vec![
        r.bridge.clone(),
        r.train.clone(),
        if r.pass { "pass" } else { "fail" }.to_string(),
        match r.stage {
            Stage::Signature => "signature",
            Stage::Exact => "exact",
        }
        .to_string(),
        f(r.ratio_to_limit),
        f(r.estimate_m_s2),
        f(r.estimate_speed_m_s),
        r.exact_m_s2.map(f).unwrap_or_default(),
        r.exact_speed_m_s.map(f).unwrap_or_default(),
        r.error.clone().unwrap_or_default(),
    ]
}

fn write_csv(path: &Path, results: &[PairResult]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(COLUMNS)?;
    for r in results {
        w.write_record(row(r))?;
    }
    w.flush()?;
    Ok(())
}

/// A shard's rows: the pair index, then the pair's row.
fn write_rows(path: &Path, part: &[(usize, PairResult)]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(std::iter::once("pair").chain(COLUMNS))?;
    for (k, r) in part {
        w.write_record(std::iter::once(k.to_string()).chain(row(r)))?;
    }
    w.flush()?;
    Ok(())
}

/// The shards' rows back in pair order, every pair once, the shards of these very inputs.
fn merge_shards(
    dir: &Path,
    fingerprint: &serde_json::Value,
    pairs: usize,
) -> anyhow::Result<Vec<PairResult>> {
    let meta0 = dir.join("0.json");
    let text = std::fs::read_to_string(&meta0).map_err(|e| {
        InputError::at(
            &meta0,
            format!("cannot read ({e}): run the shards first (--shard I/N)"),
        )
    })?;
    let meta: serde_json::Value = serde_json::from_str(&text)?;
    let count = meta["count"].as_u64().unwrap_or(0) as usize;
    let mut all: Vec<Option<PairResult>> = vec![None; pairs];
    for i in 0..count {
        let m = dir.join(format!("{i}.json"));
        let mi: serde_json::Value = std::fs::read_to_string(&m)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .ok_or_else(|| {
                InputError::at(
                    &m,
                    format!("shard {i} of {count} missing: run --shard {i}/{count}"),
                )
            })?;
        if mi["inputs"] != *fingerprint || mi["count"].as_u64() != Some(count as u64) {
            return Err(InputError::at(
                &m,
                "this shard was run with other catalogues or options than the merge",
            )
            .into());
        }
        let path = dir.join(format!("{i}.csv"));
        let mut rdr = csv::Reader::from_path(&path)
            .map_err(|e| InputError::at(&path, format!("cannot read: {e}")))?;
        for rec in rdr.records() {
            let rec = rec?;
            let num = |j: usize| -> anyhow::Result<f64> { Ok(rec[j].parse::<f64>()?) };
            let opt = |j: usize| -> anyhow::Result<Option<f64>> {
                Ok(if rec[j].is_empty() {
                    None
                } else {
                    Some(rec[j].parse::<f64>()?)
                })
            };
            let k: usize = rec[0].parse()?;
            if k >= pairs {
                return Err(
                    InputError::at(&path, format!("pair {k} is not of these inputs")).into(),
                );
            }
            all[k] = Some(PairResult {
                bridge: rec[1].to_string(),
                train: rec[2].to_string(),
                pass: &rec[3] == "pass",
                stage: if &rec[4] == "signature" {
                    Stage::Signature
                } else {
                    Stage::Exact
                },
                ratio_to_limit: num(5)?,
                estimate_m_s2: num(6)?,
                estimate_speed_m_s: num(7)?,
                exact_m_s2: opt(8)?,
                exact_speed_m_s: opt(9)?,
                error: (!rec[10].is_empty()).then(|| rec[10].to_string()),
            });
        }
    }
    all.into_iter()
        .enumerate()
        .map(|(k, r)| {
            r.ok_or_else(|| {
                InputError::at(
                    dir,
                    format!("pair {k} is in no shard (a shard is incomplete)"),
                )
                .into()
            })
        })
        .collect()
}

/// The trains that no bridge accepts, the bridges that reject every train, the worst pairs.
fn summary_json(
    a: &ScreenArgs,
    o: &ScreenOptions,
    bridges: usize,
    trains: &[Formation],
    results: &[PairResult],
    wall_s: f64,
) -> serde_json::Value {
    let rejected_everywhere: Vec<&str> = trains
        .iter()
        .filter(|t| {
            results
                .iter()
                .filter(|r| r.train == t.name)
                .all(|r| !r.pass)
        })
        .map(|t| t.name.as_str())
        .collect();
    let mut worst: Vec<&PairResult> = results.iter().collect();
    worst.sort_by(|x, y| y.ratio_to_limit.total_cmp(&x.ratio_to_limit));
    let wrong_clear = results
        .iter()
        .filter(|r| r.stage == Stage::Signature && r.exact_m_s2.is_some_and(|e| e > o.limit_m_s2))
        .count();
    serde_json::json!({
        "bridges_file": a.bridges.display().to_string(),
        "trains_source": a.trains.as_ref().map(|p| p.display().to_string()),
        "library_trains": a.library_trains,
        "line_speed_km_h": a.line_speed_km_h,
        "speeds_m_s": [40.0, 1.2 * a.line_speed_km_h / 3.6],
        "deck": a.deck.name(), "limit_m_s2": o.limit_m_s2, "margin": o.margin,
        "all_exact": o.all_exact,
        "bridges": bridges, "trains": trains.len(), "pairs": results.len(),
        "cleared_by_signature": results.iter().filter(|r| r.stage == Stage::Signature).count(),
        "decided_by_exact": results.iter().filter(|r| r.stage == Stage::Exact).count(),
        "failed": results.iter().filter(|r| !r.pass).count(),
        "errors": results.iter().filter(|r| r.error.is_some()).count(),
        "cleared_by_signature_but_failing_exactly": if o.all_exact { Some(wrong_clear) } else { None },
        "trains_no_bridge_accepts": rejected_everywhere,
        "worst_pairs": worst.iter().take(10).map(|r| serde_json::json!({
            "bridge": r.bridge, "train": r.train, "ratio_to_limit": r.ratio_to_limit,
            "stage": r.stage})).collect::<Vec<_>>(),
        "wall_s": wall_s,
    })
}

fn report_md(
    a: &ScreenArgs,
    o: &ScreenOptions,
    s: &serde_json::Value,
    results: &[PairResult],
) -> String {
    let mut m = String::new();
    m += "# Network compatibility screen\n\n";
    m += &format!(
        "{} bridges × {} trains = {} pairs · line speed {:.1} km/h, speeds 40 to {:.2} m/s · \
         deck {} (limit {:.2} m/s²) · margin {}: a pair is cleared by its signature estimate \
         when estimate × margin ≤ limit, else decided by exact modal passages · wall time \
         {:.1} s\n\n",
        s["bridges"],
        s["trains"],
        s["pairs"],
        a.line_speed_km_h,
        1.2 * a.line_speed_km_h / 3.6,
        a.deck.name(),
        o.limit_m_s2,
        o.margin,
        s["wall_s"].as_f64().unwrap_or(0.0)
    );
    m += &format!(
        "{} cleared by the signature, {} decided by exact passages, **{} fail**.\n\n",
        s["cleared_by_signature"], s["decided_by_exact"], s["failed"]
    );
    m += "![acceleration over the limit](screen_heatmap.svg)\n\n";
    m += "## Worst pairs\n\n| bridge | train | acceleration / limit | stage |\n|---|---|---|---|\n";
    let mut worst: Vec<&PairResult> = results.iter().collect();
    worst.sort_by(|x, y| y.ratio_to_limit.total_cmp(&x.ratio_to_limit));
    for r in worst.iter().take(10) {
        m += &format!(
            "| {} | {} | {:.3} | {} |\n",
            r.bridge,
            r.train,
            r.ratio_to_limit,
            if r.stage == Stage::Signature {
                "signature"
            } else {
                "exact"
            }
        );
    }
    let none: Vec<String> = s["trains_no_bridge_accepts"]
        .as_array()
        .map(|v| {
            v.iter()
                .filter_map(|x| x.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    m += "\n## Trains no bridge accepts\n\n";
    m += &if none.is_empty() {
        "None.\n".to_string()
    } else {
        none.join(", ") + "\n"
    };
    m += "\nThe estimate is the DER decomposition of the first mode (docs/model.md); the exact \
          passages run every mode up to the EN 1990 band's upper frequency. Per pair: \
          `screen.csv`.\n";
    m
}

/// Bridges (rows) × trains (columns), coloured by the decisive acceleration over the limit.
fn heatmap_svg(
    bridges: &[String],
    trains: &[Formation],
    results: &[PairResult],
) -> anyhow::Result<String> {
    use plotters::prelude::*;
    let mut svg = String::new();
    {
        let (w, h) = (860u32, 140 + 14 * bridges.len().min(60) as u32);
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "deck acceleration / limit (green ≤ 1 < red)",
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(80)
            .build_cartesian_2d(0..trains.len(), 0..bridges.len())
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("train")
            .y_desc("bridge")
            .x_label_formatter(&|i| trains.get(*i).map_or(String::new(), |t| t.name.clone()))
            .y_label_formatter(&|i| bridges.get(*i).cloned().unwrap_or_default())
            .draw()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let colour = |r: f64| {
            if !r.is_finite() {
                RGBColor(128, 128, 128)
            } else if r <= 1.0 {
                let g = (255.0 * (1.0 - 0.6 * r)) as u8;
                RGBColor(40, g, 60)
            } else {
                let t = ((r - 1.0).min(1.0) * 155.0) as u8;
                RGBColor(255, 100 - t / 2, 60)
            }
        };
        chart
            .draw_series(results.iter().map(|r| {
                let b = bridges.iter().position(|x| *x == r.bridge).unwrap_or(0);
                let t = trains.iter().position(|x| x.name == r.train).unwrap_or(0);
                Rectangle::new([(t, b), (t + 1, b + 1)], colour(r.ratio_to_limit).filled())
            }))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(svg)
}
