#![no_main]
use std::sync::{LazyLock, Mutex, RwLock};

use ww_camera_agent::fuzz::{score_request, scoring_fixture};
use ww_camera_agent::pipeline::Ring;
use ww_camera_agent::service::ScoringService;

/// One camera's service with two processed frames in its ring, made once.
static FIXTURE: LazyLock<Mutex<(ScoringService, RwLock<Ring>)>> =
    LazyLock::new(|| Mutex::new(scoring_fixture().expect("the shipped booth and plugin")));

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut f = FIXTURE.lock().unwrap_or_else(|e| e.into_inner());
    let (service, ring) = &mut *f;
    let _scored = score_request(service, ring, data);
});
