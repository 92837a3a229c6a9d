//! Unit tests of the study's pure functions.

use super::*;
use serde_json::{json, Map, Value};

#[test]
fn ranges_are_exact_in_decimal_and_inclusive() {
    let r = |from, to, step| RangeSpec { from, to, step }.values("r");
    assert_eq!(
        r(0.1, 0.7, 0.1).unwrap(),
        [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    );
    assert_eq!(r(45.0, 140.0, 5.0).unwrap().len(), 20);
    assert_eq!(r(1.0, 1.0, 0.5).unwrap(), [1.0]);
    // the last value is kept when round-off puts it a hair past `to`
    assert_eq!(*r(0.0, 0.3, 0.1).unwrap().last().unwrap(), 0.3);
    assert!(r(0.0, 1.0, 0.0).unwrap_err().contains("step must be > 0"));
    assert!(r(2.0, 1.0, 0.5).unwrap_err().contains("must be >= from"));
    assert!(r(f64::NAN, 1.0, 0.5).unwrap_err().contains("finite"));
    assert!(r(0.0, 1e7, 1.0).unwrap_err().contains("more than 1e6"));
}

#[test]
fn set_path_creates_merges_replaces_and_removes() {
    let mut v = json!({"track": {"random": {"class": 4}}, "speed_m_s": 1.0});
    set_path(&mut v, "bridge.modes", &json!(10));
    set_path(&mut v, "track.random", &json!({"harmonics": 90}));
    set_path(&mut v, "speed_m_s", &json!(60.0));
    assert_eq!(
        v,
        json!({"track": {"random": {"class": 4, "harmonics": 90}}, "speed_m_s": 60.0,
               "bridge": {"modes": 10}})
    );
    set_path(&mut v, "track.random", &Value::Null);
    assert_eq!(v["track"], json!({}));
    // a scalar in the way becomes an object
    let mut w = json!({"a": 1});
    set_path(&mut w, "a.b", &json!(2));
    assert_eq!(w, json!({"a": {"b": 2}}));
}

#[test]
fn shard_specs_parse_or_say_why_not() {
    let s: ShardSpec = "3/8".parse().unwrap();
    assert_eq!((s.index, s.count), (3, 8));
    assert_eq!(" 0 / 1 ".parse::<ShardSpec>().unwrap().count, 1);
    for (bad, why) in [
        ("3", "is not I/N"),
        ("a/2", "index `a`"),
        ("1/b", "count `b`"),
        ("0/0", "in 1..=100000"),
        ("2/2", "in 0..2"),
    ] {
        let e = bad.parse::<ShardSpec>().unwrap_err();
        assert!(e.contains(why), "{bad}: {e}");
    }
}

#[test]
fn keys_and_seeds_depend_only_on_parameters_and_sample() {
    let mut a = Map::new();
    a.insert("speed_m_s".into(), json!(60));
    let mut b = Map::new();
    b.insert("speed_m_s".into(), json!(60));
    assert_eq!(job_key(&a, 0), job_key(&b, 0));
    assert_ne!(job_key(&a, 0), job_key(&a, 1));
    b.insert("speed_m_s".into(), json!(65));
    assert_ne!(job_key(&a, 0), job_key(&b, 0));
    assert_eq!(job_key(&a, 0).len(), 16);
    assert_eq!(sample_seed(7, 3), sample_seed(7, 3));
    assert_ne!(sample_seed(7, 3), sample_seed(7, 4));
    assert_ne!(sample_seed(7, 3), sample_seed(8, 3));
}

#[test]
fn the_round_of_a_sample_is_the_round_that_holds_it() {
    let ad = |min, max, batch| {
        Samples::Adaptive(AdaptiveSpec {
            min,
            max,
            batch,
            until: Vec::new(),
        })
    };
    for samples in [
        Samples::Fixed(7),
        ad(10, 25, 10),
        ad(4, 40, 4),
        ad(5, 5, 3),
        ad(3, 11, 5),
    ] {
        let rounds = samples.rounds();
        let most = samples.most();
        for s in 0..most + 3 {
            let want = rounds.iter().copied().find(|(f, n)| s >= *f && s < f + n);
            assert_eq!(samples.round_of(s), want, "{samples:?} sample {s}");
        }
    }
}

#[test]
fn labels_of_values() {
    assert_eq!(value_label(&Value::Null), "none");
    assert_eq!(value_label(&json!("class 4")), "class 4");
    assert_eq!(value_label(&json!(77.5)), "77.5");
    // floats always read as floats, integers as integers
    assert_eq!(value_label(&json!(60.0)), "60.0");
    assert_eq!(value_label(&json!(6.0e7)), "60000000.0");
    assert_eq!(value_label(&json!(4)), "4");
    assert_eq!(value_label(&json!({"class": 4})), r#"{"class":4}"#);
    assert_eq!(decimals(0.125), 3);
    assert_eq!(decimals(5.0), 0);
}
