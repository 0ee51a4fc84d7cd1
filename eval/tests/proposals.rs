//! Hand proposals (`[tracker.proposals]`): on the CMU boxer (the shipped mocap-punch scenario),
//! whose punches leave an arm estimate behind on the other arm, some explorers reaching for the
//! silhouettes' unexplained hull find the punching fist: the hands are closer to the truth than
//! with the explorers drawn anywhere. Measured when the proposals were added: about 15 against
//! 23 cm mean over the first four seconds. With the torso's sideways lean the first four
//! seconds no longer tell (6.0 against 5.9 cm: the arms no longer fall onto each other there),
//! so the test takes the whole clip: `ww eval`, seeds 1 to 4, 6.56 / 6.08 / 8.14 / 8.25 cm
//! against 9.43 / 8.35 / 8.85 / 8.72 without.
#![allow(clippy::unwrap_used)]
mod common;

use common::{hand_error_cm, shipped};
use ww_eval::run::{EvalOptions, evaluate};

#[test]
fn proposals_find_the_punching_fist() {
    let (mut booth, scenario) = shipped("mocap-punch.toml");
    let opts = EvalOptions::default();
    assert!(booth.file.tracker.proposals.share > 0.0, "proposals are on by default");
    let with = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    booth.file.tracker.proposals.share = 0.0;
    let without = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    eprintln!("hands after the first second, whole clip: {with:.2} cm with proposals, {without:.2} cm without");
    assert!(with < 0.85 * without, "hands {with:.1} cm with proposals, {without:.1} cm without");
}
