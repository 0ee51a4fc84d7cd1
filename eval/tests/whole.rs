//! The whole-body scheme (thesis scheme A) tracks: its thresholds read the in-view score of the
//! parts, as the arms' do. Read with `L_body` and the hidden boundary's penalty, its best score
//! sat near 0.2, below the tracking threshold, and it searched for the whole run (gestures:
//! 0 % of frames tracked, 42.9 cm).
#![allow(clippy::unwrap_used)]
mod common;

use common::shipped;
use ww_eval::run::{EvalOptions, evaluate};
use ww_model::config::Scheme;

#[test]
fn the_whole_body_scheme_tracks_gestures() {
    let (booth, scenario) = shipped("gestures.toml");
    let opts = EvalOptions { scheme: Some(Scheme::Whole), max_frames: Some(210), ..EvalOptions::default() };
    let run = evaluate(&booth, &scenario, &opts).unwrap();
    // After the first four seconds (the search finds the person, the height settles).
    let settled = &run.errors[120..];
    let tracked = settled.iter().filter(|e| e.tracking).count() as f64 / settled.len() as f64;
    assert!(tracked > 0.9, "tracked on {:.0} % of the frames", 100.0 * tracked);
    let head_cm = settled.iter().map(|e| e.head_cm).sum::<f64>() / settled.len() as f64;
    assert!(head_cm < 5.0, "head {head_cm:.1} cm off on average");
    // Measured: 7.4 cm, the head 0.8 cm (the searching filter: 36.6 cm over frames 0 to 200).
    let hands: Vec<f64> = settled.iter().flat_map(|e| e.hand_cm).collect();
    let hand_cm = hands.iter().sum::<f64>() / hands.len() as f64;
    assert!(hand_cm < 15.0, "hands {hand_cm:.1} cm off on average");
}
