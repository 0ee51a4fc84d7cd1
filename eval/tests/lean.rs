//! With `[tracker] torso_lean` (on by default), the tracker's torso leans: a boxer holding the head forward of
//! the shoulders (the CMU clip's seconds 10 to 13, 30 to 55 degrees) is tracked with the
//! shoulders behind the head, not straight below it as the thesis's upright model puts them.
#![allow(clippy::unwrap_used)]
mod common;

use common::{median, shipped};
use glam::DVec3;
use ww_eval::run::{EvalOptions, evaluate};
use ww_model::body::torso_yaw_and_lean;

/// Forward lean of the shoulder line's midpoint under the head, degrees.
fn lean_deg(head: [f64; 3], left: [f64; 3], right: [f64; 3]) -> f64 {
    torso_yaw_and_lean(head.into(), left.into(), right.into())[1].to_degrees()
}

#[test]
fn a_leaning_boxer_is_tracked_with_the_shoulders_behind_the_head() {
    let (booth, scenario) = shipped("examples/boxer-leaning.toml");
    assert!(booth.file.tracker.torso_lean, "the lean is on by default");
    let run = evaluate(&booth, &scenario, &EvalOptions::default()).unwrap();
    // After the first second (the search and the height settling).
    let settled = &run.errors[30..];
    let lean = |k: usize| -> Vec<f64> {
        settled.iter().map(|e| lean_deg(e.head_mm[k], e.shoulders_mm[0][k], e.shoulders_mm[1][k])).collect()
    };
    let (estimated, truth) = (median(lean(0)), median(lean(1)));
    assert!(truth > 30.0, "the clip should lean 30 degrees or more, truth {truth:.1}");
    assert!((estimated - truth).abs() < 15.0, "estimated lean {estimated:.1} degrees, truth {truth:.1}");
    // The shoulder joints follow: the upright model put them 172 mm off here (median), the
    // leaning one 91 mm.
    let shoulder_mm = median(
        settled
            .iter()
            .flat_map(|e| e.shoulders_mm.iter().map(|s| DVec3::from(s[0]).distance(DVec3::from(s[1]))))
            .collect(),
    );
    assert!(shoulder_mm < 125.0, "shoulder joints {shoulder_mm:.0} mm off (median)");
}
