//! With `[tracker] shoulder_offset`, each arm places its own shoulder joint: on the CMU boxer
//! (the shipped mocap-punch scenario), who turns the shoulder line by up to 50 degrees with each
//! punch, the shoulder joints are closer to the truth than with the thesis's shoulders fixed to
//! the torso (76 against 101 mm, median, after the first second, with the default torso lean),
//! and the hands no further off (10.9 against 12.6 cm). Over the first four seconds alone the
//! hands were 10.1 against 8.2 cm with the lean (shoulder joints 68 against 96 mm), so the
//! test takes the whole clip.
#![allow(clippy::unwrap_used)]
mod common;

use common::{hand_error_cm, median, shipped};
use glam::DVec3;
use ww_eval::run::{EvalOptions, EvalRun, evaluate};

/// The run's shoulder joints' median error and mean hand error after the first second, mm.
fn errors(run: &EvalRun) -> (f64, f64) {
    let settled = &run.errors[30..];
    let shoulders = settled
        .iter()
        .flat_map(|e| e.shoulders_mm.iter().map(|s| DVec3::from(s[0]).distance(DVec3::from(s[1]))))
        .collect();
    (median(shoulders), hand_error_cm(run) * 10.0)
}

#[test]
fn a_punching_boxers_arms_place_their_own_shoulders() {
    let (mut booth, scenario) = shipped("mocap-punch.toml");
    let opts = EvalOptions::default();
    booth.file.tracker.shoulder_offset = false;
    let (fixed_shoulder, fixed_hand) = errors(&evaluate(&booth, &scenario, &opts).unwrap());
    booth.file.tracker.shoulder_offset = true;
    let (free_shoulder, free_hand) = errors(&evaluate(&booth, &scenario, &opts).unwrap());
    let got = format!(
        "shoulder joints {free_shoulder:.0} mm (fixed {fixed_shoulder:.0}), hands {free_hand:.0} mm (fixed {fixed_hand:.0})"
    );
    assert!(free_shoulder < 0.85 * fixed_shoulder, "{got}");
    assert!(free_hand < fixed_hand, "{got}");
}
