//! Arm clearance (`[tracker.likelihood] clearance_weight`): on the CMU boxer (the shipped
//! mocap-punch scenario's first five seconds), whose cross punches bring one forearm in front
//! of the other arm, an arm hypothesis lying on the other arm's estimate is scored down, and
//! the hands are closer to the truth than when an arm may lie on the other's outline (about
//! 12 against 17 cm mean after the first second with the torso lean, measured when the
//! clearance was added).
#![allow(clippy::unwrap_used)]
mod common;

use common::{hand_error_cm, shipped};
use ww_eval::run::{EvalOptions, evaluate};

#[test]
fn arms_kept_clear_of_each_other_follow_the_cross_punches() {
    let (mut booth, scenario) = shipped("mocap-punch.toml");
    let opts = EvalOptions { max_frames: Some(160), ..EvalOptions::default() };
    assert!(booth.file.tracker.likelihood.clearance_weight > 0.0, "the clearance is on by default");
    let with = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    booth.file.tracker.likelihood.clearance_weight = 0.0;
    let without = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    eprintln!("hands after the first second: {with:.2} cm with the clearance, {without:.2} cm without");
    assert!(with < 0.85 * without, "hands {with:.1} cm with the clearance, {without:.1} cm without");
}
