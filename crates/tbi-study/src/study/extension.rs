//! Extending a study in place: which changes keep a folder's finished jobs, and the reason
//! for any other.

use serde_json::Value;

use crate::study::design::Design;

use super::*;

/// Why `new` does not extend `old` (None when it does): `new` may add values to the grid's
/// axes (the axes themselves, their paths, names and the labels of the old values unchanged),
/// raise a fixed sample count, raise the `max` of adaptive samples (same `min` and `batch`) and
/// change the adaptive targets; everything else must be equal. Under `"design": "lhs"` a fixed
/// sample count cannot be raised (the hypercube spans all samples: every value would change).
pub fn extension_error(old: &Study, new: &Study) -> Option<String> {
    let (o, n) = (&old.spec, &new.spec);
    // everything but the grid and the samples
    let strip = |sp: &StudySpec| {
        let mut v = serde_json::to_value(sp).unwrap_or(Value::Null);
        if let Value::Object(m) = &mut v {
            m.remove("grid");
            m.remove("samples");
        }
        v
    };
    let (so, sn) = (strip(o), strip(n));
    if so != sn {
        let keys: std::collections::BTreeSet<String> = so
            .as_object()
            .into_iter()
            .chain(sn.as_object())
            .flat_map(|m| m.keys().cloned())
            .collect();
        let differ: Vec<String> = keys
            .into_iter()
            .filter(|k| so.get(k) != sn.get(k))
            .map(|k| format!("`{k}`"))
            .collect();
        return Some(format!(
            "{} differ{} (only grid values, samples and adaptive targets may be added)",
            differ.join(", "),
            if differ.len() == 1 { "s" } else { "" }
        ));
    }
    if old.axes.len() != new.axes.len() {
        return Some(format!(
            "the grid has {} axes, the folder's study {} (axes cannot be added or removed)",
            new.axes.len(),
            old.axes.len()
        ));
    }
    for (i, (a, b)) in old.axes.iter().zip(&new.axes).enumerate() {
        if a.paths != b.paths || a.name != b.name {
            return Some(format!(
                "`grid[{i}]` is `{}` ({}), the folder's study has `{}` ({})",
                b.name,
                b.paths.join(" + "),
                a.name,
                a.paths.join(" + ")
            ));
        }
        for (l, v) in a.values.iter().enumerate() {
            match b.values.iter().position(|w| w == v) {
                None => {
                    return Some(format!(
                        "`grid[{i}]` (`{}`) lacks the value {} of the folder's study (values can be added, not removed)",
                        a.name, a.labels[l]
                    ))
                }
                Some(m) if b.labels[m] != a.labels[l] => {
                    return Some(format!(
                        "`grid[{i}]` (`{}`) labels the value {} `{}`, the folder's study `{}`",
                        a.name, a.labels[l], b.labels[m], a.labels[l]
                    ))
                }
                Some(_) => {}
            }
        }
    }
    match (&o.samples, &n.samples) {
        (Samples::Fixed(x), Samples::Fixed(y)) => {
            if y < x {
                return Some(format!("`samples` is {y}, the folder's study has {x} (it may only grow)"));
            }
            if y > x && o.design == Design::Lhs && !o.random_parameters.is_empty() {
                return Some(format!(
                    "`samples` grows from {x} to {y} under `\"design\": \"lhs\"`: the Latin hypercube spans all the samples, so every value would change; use adaptive samples (each round its own hypercube) to grow an LHS study"
                ));
            }
        }
        (Samples::Adaptive(x), Samples::Adaptive(y)) => {
            if x.min != y.min || x.batch != y.batch {
                return Some(format!(
                    "`samples.min`/`samples.batch` are {}/{}, the folder's study has {}/{} (only `max` and `until` may change)",
                    y.min, y.batch, x.min, x.batch
                ));
            }
            if y.max < x.max {
                return Some(format!(
                    "`samples.max` is {}, the folder's study has {} (it may only grow)",
                    y.max, x.max
                ));
            }
            if y.max > x.max
                && o.design == Design::Lhs
                && !o.random_parameters.is_empty()
                && (x.max - x.min) % x.batch != 0
            {
                return Some(format!(
                    "`samples.max` grows from {} under `\"design\": \"lhs\"`, whose last round ({} samples) is shorter than `batch` ({}): a longer round is another Latin hypercube, so its samples would change; choose a `max` with (max − min) a multiple of `batch` from the start",
                    x.max,
                    (x.max - x.min) % x.batch,
                    x.batch
                ));
            }
        }
        (a, b) => {
            return Some(format!(
                "`samples` is {b}, the folder's study has {a} (fixed and adaptive samples cannot be exchanged)"
            ))
        }
    }
    None
}
