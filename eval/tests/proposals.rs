//! Hand proposals (`[tracker.proposals]`): on the CMU boxer (the shipped mocap-punch scenario's
//! first four seconds), whose punches leave an arm estimate behind on the other arm, some
//! explorers reaching for the silhouettes' unexplained hull find the punching fist: the hands
//! are closer to the truth than with the explorers drawn anywhere (about 15 against 23 cm mean
//! after the first second, measured when the proposals were added).
#![allow(clippy::unwrap_used)]
use std::path::Path;

use ww_eval::run::{EvalOptions, EvalRun, evaluate};
use ww_model::config::Booth;

/// The run's mean hand error after the first second, cm.
fn hand_error_cm(run: &EvalRun) -> f64 {
    let hands: Vec<f64> = run.errors[30..].iter().flat_map(|e| e.hand_cm).collect();
    hands.iter().sum::<f64>() / hands.len() as f64
}

#[test]
fn proposals_find_the_punching_fist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let scenario = root.join("config/scenarios/mocap-punch.toml");
    let opts = EvalOptions { max_frames: Some(120), ..EvalOptions::default() };
    let mut booth = Booth::load(&root.join("config/booth.toml")).unwrap();
    assert!(booth.file.tracker.proposals.share > 0.0, "proposals are on by default");
    let with = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    booth.file.tracker.proposals.share = 0.0;
    let without = hand_error_cm(&evaluate(&booth, &scenario, &opts).unwrap());
    assert!(with < 0.8 * without, "hands {with:.1} cm with proposals, {without:.1} cm without");
}
