//! Hand proposals (`[tracker.proposals]`): on the CMU boxer (the shipped mocap-punch scenario),
//! whose punches leave an arm estimate behind on the other arm, some explorers reaching for the
//! silhouettes' unexplained hull find the punching fist: the hands are closer to the truth than
//! with the explorers drawn anywhere. Measured when the proposals were added: about 15 against
//! 23 cm mean over the first four seconds. With the torso's sideways lean the first four
//! seconds no longer tell (6.0 against 5.9 cm), so the test takes the whole clip. With the chest
//! in the root (`ww eval`, seeds 1 to 8): 6.33 / 5.99 / 6.93 / 6.97 / 5.45 / 6.89 / 7.02 / 6.57
//! cm against 6.69 / 7.55 / 8.40 / 8.48 / 7.12 / 7.47 / 13.01 / 7.84 without (6.52 against 8.32
//! mean). Seed 1 gains least (5 %), so the test pools seeds 1 and 2 (after the first second 6.18
//! against 6.95 cm) and asks for 5 %.
#![allow(clippy::unwrap_used)]
mod common;

use common::{hand_error_cm, shipped};
use ww_eval::run::{EvalOptions, evaluate};

#[test]
fn proposals_find_the_punching_fist() {
    let (mut booth, scenario) = shipped("mocap-punch.toml");
    let opts = EvalOptions::default();
    assert!(booth.file.tracker.proposals.share > 0.0, "proposals are on by default");
    let on = booth.file.tracker.proposals.share;
    let mut pooled = |share: f64| {
        booth.file.tracker.proposals.share = share;
        [1, 2]
            .map(|seed| {
                booth.file.tracker.seed = seed;
                hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap())
            })
            .iter()
            .sum::<f64>()
            / 2.0
    };
    let with = pooled(on);
    let without = pooled(0.0);
    eprintln!(
        "hands after the first second, whole clip, seeds 1 and 2: {with:.2} cm with proposals, {without:.2} cm without"
    );
    assert!(with < 0.95 * without, "hands {with:.2} cm with proposals, {without:.2} cm without");
}
