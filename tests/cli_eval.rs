//! `ww eval` as a user runs it: the tables it prints, the JSON it writes (the fields issue 7
//! names, and the per-frame errors), the plot.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::process::Command;

use serde_json::Value;
use support::TempDir;

/// A distribution's fields: shares in 0..1 that grow with the bound, a non-negative spread.
fn check_distribution(v: &Value, name: &str, frames: usize, per_frame: usize) {
    let d = &v[name];
    let share = |k: &str| {
        let s = d[k].as_f64().unwrap_or_else(|| panic!("{name}.{k} missing: {d}"));
        assert!((0.0..=1.0).contains(&s), "{name}.{k} = {s}");
        s
    };
    let shares = ["within_5", "within_10", "within_15", "within_20"].map(share);
    assert!(shares.windows(2).all(|w| w[0] <= w[1]), "{name}: {shares:?}");
    let (mean, std) = (d["mean"].as_f64().unwrap(), d["std"].as_f64().unwrap());
    assert!(mean.is_finite() && mean >= 0.0 && std >= 0.0, "{name}: mean {mean}, std {std}");
    assert_eq!(d["samples"].as_u64().unwrap() as usize, frames * per_frame, "{name}.samples");
}

#[test]
fn eval_prints_the_tables_and_writes_every_metric() {
    let dir = TempDir::new("cli-eval");
    let (json, plot) = (dir.0.join("run.json"), dir.0.join("run.png"));
    let frames = 60;
    let out = Command::new(env!("CARGO_BIN_EXE_ww"))
        .args(["eval", "--scenario", "tai-chi", "--particles", "200", "--frames", &frames.to_string()])
        .args(["--json", json.to_str().unwrap(), "--plot", plot.to_str().unwrap()])
        .current_dir(support::root())
        .output()
        .expect("ww runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    for line in ["hand error, cm", "thesis, 4 users", "tracking (table 5)", "shoulder line's yaw error"] {
        assert!(text.contains(line), "no {line:?} in:\n{text}");
    }

    let v: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(v["frames"].as_u64(), Some(frames as u64));
    assert_eq!(v["particles_per_part"].as_u64(), Some(200));
    assert!(v["fps"].as_f64().unwrap() > 0.0);
    let tracking = v["tracking_share"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&tracking), "tracking_share {tracking}");
    assert!(v["losses"].is_u64());
    // Both hands pooled, four arm parts pooled, one head and one shoulder line a frame.
    check_distribution(&v, "hand_error_cm", frames, 2);
    check_distribution(&v, "angle_error_deg", frames, 4);
    check_distribution(&v, "head_error_cm", frames, 1);
    check_distribution(&v, "shoulder_yaw_error_deg", frames, 1);

    let per_frame = v["per_frame"].as_array().unwrap();
    assert_eq!(per_frame.len(), frames);
    let mut yaw_sum = 0.0;
    for (i, f) in per_frame.iter().enumerate() {
        assert_eq!(f["frame"].as_u64(), Some(i as u64));
        let yaw = f["shoulder_yaw_deg"].as_f64().unwrap();
        assert!((0.0..=180.0).contains(&yaw), "frame {i}: yaw error {yaw}");
        yaw_sum += yaw;
        assert_eq!(f["hand_cm"].as_array().unwrap().len(), 2);
    }
    let yaw_mean = v["shoulder_yaw_error_deg"]["mean"].as_f64().unwrap();
    assert!((yaw_sum / frames as f64 - yaw_mean).abs() < 1e-9, "the summary is the frames' mean");

    let png = ww_sim::image::read_png(&plot).unwrap();
    assert!(png.width > 100 && png.height > 100, "{}x{}", png.width, png.height);
}
