//! The published messages have exactly the fields docs/tracker.md shows, with the same types
//! and array lengths: the documentation is the schema apps are written against.

use glam::{DQuat, DVec3};
use serde_json::Value;
use ww_model::body::{ArmPose, BodyDims, Proportions, UpperBodyPose, forward};
use ww_model::config::ParticleCounts;
use ww_tracker::output::{Latency, MissingCamera, Publisher, SCHEMA_VERSION, StatusMessage};
use ww_tracker::tracker::{FrameEstimate, Tracking};

/// The JSON blocks of docs/tracker.md, each with the key it documents (the last `ww/...` named
/// before the block).
fn documented() -> Vec<(String, Value)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/tracker.md");
    let text = std::fs::read_to_string(path).expect("docs/tracker.md");
    let mut out = Vec::new();
    let mut key = String::new();
    let mut block: Option<String> = None;
    for line in text.lines() {
        match &mut block {
            Some(b) if line.trim() == "```" => {
                let v: Value =
                    serde_json::from_str(b).unwrap_or_else(|e| panic!("docs/tracker.md: {key} example: {e}"));
                out.push((key.clone(), v));
                block = None;
            }
            Some(b) => {
                b.push_str(line);
                b.push('\n');
            }
            None if line.trim() == "```json" => block = Some(String::new()),
            None => {
                if let Some(start) = line.find("`ww/") {
                    let rest = &line[start + 1..];
                    key = rest[..rest.find('`').unwrap_or(rest.len())].to_owned();
                }
            }
        }
    }
    out
}

/// Same fields, types and array lengths (arrays of objects compare their first elements).
fn same_shape(path: &str, doc: &Value, real: &Value) -> Result<(), String> {
    match (doc, real) {
        (Value::Object(d), Value::Object(r)) => {
            let (dk, rk): (Vec<_>, Vec<_>) = (d.keys().collect(), r.keys().collect());
            if dk != rk {
                return Err(format!("{path}: documented fields {dk:?}, published {rk:?}"));
            }
            d.iter().try_for_each(|(k, v)| same_shape(&format!("{path}.{k}"), v, &r[k]))
        }
        (Value::Array(d), Value::Array(r)) => {
            if d.first().is_some_and(Value::is_object) || r.first().is_some_and(Value::is_object) {
                return match (d.first(), r.first()) {
                    (Some(a), Some(b)) => same_shape(&format!("{path}[0]"), a, b),
                    _ => Err(format!("{path}: give the example and the test one element each")),
                };
            }
            if d.len() != r.len() {
                return Err(format!("{path}: documented {} elements, published {}", d.len(), r.len()));
            }
            d.iter().zip(r).enumerate().try_for_each(|(i, (a, b))| same_shape(&format!("{path}[{i}]"), a, b))
        }
        (Value::Number(_), Value::Number(_))
        | (Value::Bool(_), Value::Bool(_))
        | (Value::String(_), Value::String(_)) => Ok(()),
        _ => Err(format!("{path}: documented {doc}, published {real}")),
    }
}

fn estimate() -> FrameEstimate {
    let dims = BodyDims::from_height(1750.0, &Proportions::default());
    let arm = ArmPose {
        shoulder: DQuat::from_rotation_z(0.3),
        elbow: DQuat::from_rotation_y(0.5),
        shoulder_offset_mm: DVec3::ZERO,
    };
    let pose = UpperBodyPose {
        head_mm: DVec3::new(10.0, 1640.0, 30.0),
        torso_yaw_rad: 0.05,
        torso_lean_rad: 0.07,
        torso_side_lean_rad: -0.04,
        left: arm,
        right: arm,
    };
    FrameEstimate {
        frame: 412,
        joints: forward(&dims, &pose).joints,
        pose,
        dims,
        tracking: Tracking { root: true, shoulders: [true, false], elbows: [true, true] },
        confidence: [0.7, 0.6, 0.5, 0.6, 0.5],
        cameras: vec!["ceiling".into(), "left".into()],
        missing: vec![("right".into(), "no answer within 100 ms".into())],
    }
}

#[test]
fn published_messages_match_the_documented_schemas() {
    let docs = documented();
    let e = estimate();
    let (hands, head, pose) = Publisher::new(1.0, 0.01).messages(&e, 1_765_700_000_123_456, "decomposed");
    let status = StatusMessage {
        version: SCHEMA_VERSION,
        fps: 29.8,
        latency_ms: Latency { last: 21.0, p50: 20.0, p99: 30.0 },
        cameras_in_use: e.cameras.clone(),
        cameras_missing: e
            .missing
            .iter()
            .map(|(c, r)| MissingCamera { camera: c.clone(), reason: r.clone() })
            .collect(),
        scheme: "decomposed",
        particles: ParticleCounts::default(),
        frames: 412,
        tracking: e.tracking.all(),
        losses: 0,
        frame: Some(412),
    };
    let published = [
        ("ww/hands", serde_json::to_value(&hands).unwrap()),
        ("ww/head", serde_json::to_value(&head).unwrap()),
        ("ww/pose", serde_json::to_value(&pose).unwrap()),
        ("ww/tracker/status", serde_json::to_value(&status).unwrap()),
    ];
    for (key, real) in &published {
        let doc = docs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v)
            .unwrap_or_else(|| panic!("docs/tracker.md has no {key} example"));
        same_shape(key, doc, real).unwrap();
        assert_eq!(real["version"], 1, "{key}");
    }
    // Units: metres, a hand at arm's length from the head.
    let palm = pose.joints_m["left_palm"];
    let head_m = pose.joints_m["head"];
    assert!((head_m[1] - 1.64).abs() < 1e-9 && (palm[1] - head_m[1]).abs() < 1.0, "{palm:?} {head_m:?}");
    // The right shoulder does not track: a hand tracks when its shoulder and elbow do.
    assert!(hands.left.tracking && !hands.right.tracking && !hands.tracking);
}

#[test]
fn a_changed_field_fails_the_check() {
    let doc: Value = serde_json::json!({ "a": [1.0, 2.0, 3.0], "b": { "c": true } });
    assert!(same_shape("x", &doc, &serde_json::json!({ "a": [1, 2, 3], "b": { "c": false } })).is_ok());
    assert!(same_shape("x", &doc, &serde_json::json!({ "a": [1, 2], "b": { "c": false } })).is_err());
    assert!(same_shape("x", &doc, &serde_json::json!({ "a": [1, 2, 3], "b": { "d": false } })).is_err());
    assert!(same_shape("x", &doc, &serde_json::json!({ "a": [1, 2, 3], "b": { "c": 1 } })).is_err());
}
