//! The car parameters are one list (`input/car_schema.rs`): each is read, defaulted and checked
//! at every place of the schema it belongs to, refused where it does not, and documented.

use serde_json::{json, Value};
use tbi_solver::case::{Car10Fields, Case};
use tbi_solver::params::{UnitModel, VehicleParams};

/// The car parameters in the table's order.
fn names() -> Vec<&'static str> {
    Car10Fields::default().given().map(|(n, _)| n).collect()
}

/// The parameters an articulated set takes (its bogie centres are its pivots, its bogies
/// symmetric).
fn articulated_takes(name: &str) -> bool {
    !matches!(name, "bogie_distance_m" | "bogie_cg_ratio")
}

fn resolve(vehicle: Value) -> Result<tbi_solver::Params, String> {
    let case: Case = serde_json::from_value(json!({ "vehicle": vehicle }))
        .map_err(|e| format!("schema: {e}"))?;
    case.resolve().map_err(|e| e.field().to_string())
}

/// A valid value other than every default: 0.4 for a ratio (defaults 0.5), 1.7 otherwise (in
/// range for every other parameter, unlike every default, and below an articulated set's pivot
/// spacing as an axle spacing).
fn other_value(name: &str) -> f64 {
    if name.ends_with("_ratio") {
        0.4
    } else {
        1.7
    }
}

fn car_of(p: &tbi_solver::Params, unit: usize) -> UnitModel {
    match &p.vehicle {
        VehicleParams::Train(t) => t.units[unit].model.clone(),
        other => panic!("not a train: {other:?}"),
    }
}

#[test]
fn the_table_lists_every_car_parameter_once() {
    let n = names();
    assert_eq!(n.len(), 13);
    let mut sorted = n.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), n.len(), "a name twice: {n:?}");
}

#[test]
fn each_car_parameter_is_read_where_it_belongs() {
    let shorthand = resolve(json!({"model": "car10"})).unwrap();
    for name in names() {
        let x = other_value(name);
        // the car10 shorthand
        let p = resolve(json!({"model": "car10", name: x})).unwrap();
        assert_ne!(
            car_of(&p, 0),
            car_of(&shorthand, 0),
            "vehicle.{name} had no effect"
        );
        // a car10 unit: the same car as the shorthand with the same value
        let u = resolve(json!({"model": "train", "units": [{"type": "car10", name: x}]})).unwrap();
        assert_eq!(car_of(&u, 0), car_of(&p, 0), "units[0].{name}");
        // an articulated unit takes the shared ones, with the same meaning
        let a = resolve(
            json!({"model": "train", "units": [{"type": "articulated", "bodies": 2, name: x}]}),
        );
        if articulated_takes(name) {
            let plain =
                resolve(json!({"model": "train", "units": [{"type": "articulated", "bodies": 2}]}))
                    .unwrap();
            assert_ne!(
                car_of(&a.unwrap(), 0),
                car_of(&plain, 0),
                "articulated {name}"
            );
        } else {
            let e = a.unwrap_err();
            assert!(e.starts_with("schema:") && e.contains(name), "{name}: {e}");
        }
    }
}

#[test]
fn each_car_parameter_is_checked_and_named_in_the_error() {
    for name in names() {
        // −1 is outside every car parameter's range (> 0, ≥ 0 or in (0, 1))
        assert_eq!(
            resolve(json!({"model": "car10", name: -1.0})).unwrap_err(),
            format!("vehicle.{name}")
        );
        assert_eq!(
            resolve(json!({"model": "train", "units": [{"type": "car10"}, {"type": "car10", name: -1.0}]}))
                .unwrap_err(),
            format!("vehicle.units[1].{name}")
        );
        if articulated_takes(name) {
            assert_eq!(
                resolve(json!({"model": "train", "units": [{"type": "articulated", "bodies": 1, name: -1.0}]}))
                    .unwrap_err(),
                format!("vehicle.units[0].{name}")
            );
        }
        // a model without cars refuses it, naming it
        for model in ["moving_force", "moving_mass", "sprung_mass"] {
            assert_eq!(
                resolve(json!({"model": model, name: other_value(name)})).unwrap_err(),
                format!("vehicle.{name}"),
                "{model}"
            );
        }
    }
    // the ratio's upper end
    assert_eq!(
        resolve(json!({"model": "car10", "body_cg_ratio": 1.0})).unwrap_err(),
        "vehicle.body_cg_ratio"
    );
}

#[test]
fn each_car_parameter_is_documented() {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/parameters.md"
    ))
    .expect("docs/parameters.md");
    let articulated = &doc[doc
        .find("#### Articulated unit")
        .expect("the articulated section")..];
    for name in names() {
        assert!(
            doc.contains(&format!("`vehicle.{name}`")),
            "docs: vehicle.{name}"
        );
        if articulated_takes(name) {
            assert!(
                articulated.contains(&format!("`{name}`")),
                "docs, articulated: {name}"
            );
        }
    }
}
