//! Arm clearance (`[tracker.likelihood] clearance_weight`): on the CMU boxer (the shipped
//! mocap-punch scenario), whose cross punches bring one forearm in front of the other arm, an
//! arm hypothesis lying on the other arm's estimate is scored down, and the hands are closer
//! to the truth than when an arm may lie on the other's outline. Over the whole clip with the
//! torso yaw prior (`ww eval`, seeds 1 to 4): 7.86 / 8.47 / 6.73 / 8.12 cm against 9.0 / 8.9 /
//! 10.2 / 9.5 without. With the torso's sideways lean, which keeps the shoulders under the
//! swaying boxer and so the arms off each other more often, the gain is smaller: 6.56 / 6.08 /
//! 8.14 / 8.25 against 6.83 / 6.60 / 8.49 / 7.55, and this test (seed 1, after the first
//! second) 6.74 against 7.04 cm.
#![allow(clippy::unwrap_used)]
mod common;

use common::{hand_error_cm, shipped};
use ww_eval::run::{EvalOptions, evaluate};

#[test]
fn arms_kept_clear_of_each_other_follow_the_cross_punches() {
    let (mut booth, scenario) = shipped("mocap-punch.toml");
    let opts = EvalOptions::default();
    assert!(booth.file.tracker.likelihood.clearance_weight > 0.0, "the clearance is on by default");
    let with = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    booth.file.tracker.likelihood.clearance_weight = 0.0;
    let without = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    eprintln!("hands after the first second, whole clip: {with:.2} cm with the clearance, {without:.2} cm without");
    assert!(with < 0.98 * without, "hands {with:.2} cm with the clearance, {without:.2} cm without");
}
