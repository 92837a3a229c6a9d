//! The simulated rough-track increment: what the case's random roughness adds to each
//! quantity's dynamic factor, next to the λφ'' of EN 1991-2 Annex C that the design value
//! carries for it.
//!
//! The analysis of the sheet runs on the smooth track, as §6.4.6.5(3) intends (φ'dyn from the
//! smooth-track passage, φ'' for the irregularities). The rough-track study runs the
//! interaction trains at the same speeds and masses on `samples` realisations of the case's
//! roughness; realisation s is one track, the same at every speed and mass (its random
//! streams depend on the study seed and the sample index only). For a train and a quantity:
//!
//! * deflections, moments, shears, reactions: φ_s = max over the speeds and masses of
//!   y_rough/y_stat − 1 on track s, and the increment Δ_s = φ_s − φ'dyn (φ'dyn the smooth
//!   track's, same train, same quantity) — the term that stands where λφ'' stands in
//!   (1 + φ'dyn + λφ'');
//! * the deck acceleration: Δ_s = a_s/a_smooth − 1, a the largest over the speeds and masses
//!   (the reading that multiplies the acceleration by 1 + λφ'').
//!
//! The sheet gives the mean of Δ_s, its 95th and 98th percentiles (type 7, between order
//! statistics) and its largest, over the realisations whose jobs all succeeded.

use std::collections::BTreeMap;

use serde::Serialize;
use serde_json::{Map, Value};
use tbi_solver::Summary;

use crate::analysis::extremes::percentile;
use crate::files::records::{JobRecord, Status};

/// The rough-track part of the sheet.
#[derive(Debug, Clone, Serialize)]
pub struct RoughTrack {
    /// Track realisations, jobs, and the jobs that failed (a realisation with a failed job is
    /// left out of the statistics).
    pub samples: usize,
    pub samples_used: usize,
    pub jobs: usize,
    pub jobs_failed: usize,
    /// λφ'' of the design value (λ = ½ for carefully maintained track, 1 for standard).
    pub lambda_phi_dd: f64,
    pub rows: Vec<RoughRow>,
}

/// One train and quantity: the smooth track's value and the increment over the realisations.
#[derive(Debug, Clone, Serialize)]
pub struct RoughRow {
    pub train: String,
    /// `deflection`, `deflection_span2`, `deck_acceleration`, or a force output's id.
    pub id: String,
    pub quantity: String,
    /// φ'dyn on the smooth track (deck acceleration: its largest value, m/s²).
    pub smooth: f64,
    pub increment_mean: f64,
    pub increment_p95: f64,
    pub increment_p98: f64,
    pub increment_max: f64,
    /// The increment's mean over λφ'' (above 1: the code value is below the simulated one).
    pub mean_over_lambda_phi_dd: f64,
}

/// A quantity's value in a summary: (id, label, value); None where the summary lacks it.
type Quantity = (String, String, fn(&Summary, usize, &str) -> Option<f64>);

fn deflection_phi(s: &Summary, span: usize, _: &str) -> Option<f64> {
    let daf = match s.spans.get(span) {
        Some(p) => p.daf,
        None if span == 0 => s.daf,
        None => return None,
    };
    daf.is_finite().then_some(daf - 1.0)
}

fn force_phi(s: &Summary, _: usize, id: &str) -> Option<f64> {
    let f = s.forces.iter().find(|f| f.id == id)?;
    let a = f.amplification();
    a.is_finite().then_some(a - 1.0)
}

fn deck_acceleration(s: &Summary, _: usize, _: &str) -> Option<f64> {
    Some(s.max_deck_accel_en1990_m_s2)
}

/// The quantities of the section: each span's mid-span deflection, the deck acceleration, and
/// every force output of the smooth-track summaries.
fn quantities(spans: usize, smooth: &[(&JobRecord, &Summary)]) -> Vec<(Quantity, usize)> {
    let mut q: Vec<(Quantity, usize)> = (0..spans)
        .map(|k| {
            let (id, label) = if spans == 1 {
                (
                    "deflection".to_string(),
                    "φ'dyn, mid-span deflection".to_string(),
                )
            } else {
                (
                    format!("deflection_span{}", k + 1),
                    format!("φ'dyn, mid-span deflection, span {}", k + 1),
                )
            };
            (
                (
                    id,
                    label,
                    deflection_phi as fn(&Summary, usize, &str) -> Option<f64>,
                ),
                k,
            )
        })
        .collect();
    q.push((
        (
            "deck_acceleration".into(),
            "deck acceleration (EN 1990 band), relative".into(),
            deck_acceleration,
        ),
        0,
    ));
    let mut forces: BTreeMap<String, String> = BTreeMap::new();
    for (_, s) in smooth {
        for f in &s.forces {
            forces
                .entry(f.id.clone())
                .or_insert_with(|| f.id.replace('_', " "));
        }
    }
    for (id, label) in forces {
        q.push(((id, format!("φ'dyn, {label}"), force_phi), 0));
    }
    q
}

/// The section from the smooth-track records of the analysis and the rough-track records of
/// a study of `samples` realisations.
pub fn rough_track(
    spans: usize,
    lambda_phi_dd: f64,
    interaction: &[String],
    train_of: impl Fn(&Map<String, Value>) -> String,
    (smooth, rough): (&[JobRecord], &[JobRecord]),
    samples: usize,
) -> RoughTrack {
    let ok = |r: &JobRecord| r.summary.is_some() && r.status != Status::Failed;
    let smooth_ok: Vec<(&JobRecord, &Summary)> = smooth
        .iter()
        .filter(|r| ok(r))
        .filter_map(|r| r.summary.as_ref().map(|s| (r, s)))
        .collect();
    // realisations with a failed job, or fewer jobs than the others, are left out
    let samples = samples.max(
        rough
            .iter()
            .map(|r| r.sample as usize + 1)
            .max()
            .unwrap_or(0),
    );
    let mut failed_sample = vec![false; samples];
    let mut count = vec![0usize; samples];
    for r in rough {
        count[r.sample as usize] += 1;
        if !ok(r) {
            failed_sample[r.sample as usize] = true;
        }
    }
    let full = count.iter().copied().max().unwrap_or(0);
    for (f, &c) in failed_sample.iter_mut().zip(&count) {
        *f |= c < full || c == 0;
    }
    let used = failed_sample.iter().filter(|f| !**f).count();
    let mut rows = Vec::new();
    for train in interaction {
        let mine: Vec<_> = smooth_ok
            .iter()
            .filter(|(r, _)| &train_of(&r.params) == train)
            .copied()
            .collect();
        for ((id, label, value), span) in quantities(spans, &mine) {
            let largest = |it: &mut dyn Iterator<Item = &Summary>| {
                it.filter_map(|s| value(s, span, &id))
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            let smooth_value = largest(&mut mine.iter().map(|(_, s)| *s));
            if !smooth_value.is_finite() {
                continue;
            }
            let mut per_sample = vec![f64::NEG_INFINITY; samples];
            for r in rough
                .iter()
                .filter(|r| ok(r) && &train_of(&r.params) == train)
            {
                if let Some(x) = r.summary.as_ref().and_then(|s| value(s, span, &id)) {
                    let e = &mut per_sample[r.sample as usize];
                    *e = e.max(x);
                }
            }
            let mut inc: Vec<f64> = per_sample
                .iter()
                .zip(&failed_sample)
                .filter(|(x, f)| !**f && x.is_finite())
                .map(|(&x, _)| {
                    if id == "deck_acceleration" {
                        x / smooth_value - 1.0
                    } else {
                        x - smooth_value
                    }
                })
                .collect();
            if inc.is_empty() {
                continue;
            }
            inc.sort_by(f64::total_cmp);
            let mean = inc.iter().sum::<f64>() / inc.len() as f64;
            rows.push(RoughRow {
                train: train.clone(),
                id: id.clone(),
                quantity: label,
                smooth: smooth_value,
                increment_mean: mean,
                increment_p95: percentile(&inc, 0.95),
                increment_p98: percentile(&inc, 0.98),
                increment_max: inc[inc.len() - 1],
                mean_over_lambda_phi_dd: mean / lambda_phi_dd,
            });
        }
    }
    RoughTrack {
        samples,
        samples_used: used,
        jobs: rough.len(),
        jobs_failed: rough.iter().filter(|r| !ok(r)).count(),
        lambda_phi_dd,
        rows,
    }
}
