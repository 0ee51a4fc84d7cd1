//! Shared by the eval tests that run a shipped scenario with two settings side by side.
#![allow(dead_code, clippy::unwrap_used)]
use std::path::{Path, PathBuf};

use ww_eval::run::EvalRun;
use ww_model::config::Booth;

/// The repository's root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The shipped booth and the path of a shipped scenario.
pub fn shipped(scenario: &str) -> (Booth, PathBuf) {
    let root = root();
    (Booth::load(&root.join("config/booth.toml")).unwrap(), root.join("config/scenarios").join(scenario))
}

/// The middle value.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The run's mean hand error after the first second (the search and the height settling), cm.
pub fn hand_error_cm(run: &EvalRun) -> f64 {
    let hands: Vec<f64> = run.errors[30..].iter().flat_map(|e| e.hand_cm).collect();
    hands.iter().sum::<f64>() / hands.len() as f64
}
