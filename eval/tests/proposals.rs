//! Hand proposals (`[tracker.proposals]`): on the CMU boxer (the shipped mocap-punch scenario's
//! first four seconds), whose punches leave an arm estimate behind on the other arm, some
//! explorers reaching for the silhouettes' unexplained hull find the punching fist: the hands
//! are closer to the truth than with the explorers drawn anywhere (about 15 against 23 cm mean
//! after the first second, measured when the proposals were added).
#![allow(clippy::unwrap_used)]
mod common;

use common::{hand_error_cm, shipped};
use ww_eval::run::{EvalOptions, evaluate};

#[test]
fn proposals_find_the_punching_fist() {
    let (mut booth, scenario) = shipped("mocap-punch.toml");
    let opts = EvalOptions { max_frames: Some(120), ..EvalOptions::default() };
    assert!(booth.file.tracker.proposals.share > 0.0, "proposals are on by default");
    let with = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    booth.file.tracker.proposals.share = 0.0;
    let without = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    assert!(with < 0.8 * without, "hands {with:.1} cm with proposals, {without:.1} cm without");
}
