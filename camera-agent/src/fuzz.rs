//! Bounded fuzzing of what an agent takes from outside (score requests, plugin modules), for
//! the test suite and the cargo-fuzz targets in `fuzz/`. A property panics only when the code
//! under test does, or when it answers inconsistently.

use std::sync::{Arc, RwLock};

use ww_model::config::Booth;
use ww_model::wire::{PixelFormat, RawFrame, ScoreError, ScoreRequest};
use ww_scoring::Scorer;

use crate::pipeline::{Pipeline, Ring};
use crate::plugin::{Candidate, Limits, PluginEngine, StageConfig, shipped};
use crate::service::ScoringService;

/// Score requests: always a reply, never a panic; it names the request (or 0 when unreadable)
/// and says "malformed" exactly when the request does not decode. Returns whether it was scored.
pub fn score_request(service: &mut ScoringService, ring: &RwLock<Ring>, bytes: &[u8]) -> bool {
    let reply = service.handle(bytes, ring);
    match ScoreRequest::decode(bytes) {
        Ok(r) => {
            assert_eq!(reply.request_id, r.request_id);
            assert!(!matches!(reply.result, Err(ScoreError::Malformed { .. })), "{reply:?}");
            if let Ok(s) = &reply.result {
                assert_eq!(s.parts_per_particle, r.parts_per_particle);
            }
        }
        Err(_) => assert!(matches!(reply.result, Err(ScoreError::Malformed { .. })), "{reply:?}"),
    }
    reply.result.is_ok()
}

/// Plugin modules: loading, and starting what loads on a small frame, never panic. Returns
/// whether the module loaded.
pub fn plugin_module(engine: &PluginEngine, bytes: &[u8]) -> bool {
    let Ok(code) = engine.load(bytes) else { return false };
    let config = StageConfig { width: 32, height: 24, channels: 3, params: Vec::new() };
    let _ = Candidate::prepare(engine, code, &config);
    true
}

/// The shipped booth's `left` camera as an agent holds it: a scoring service (64 particles at
/// most) and a ring with two processed frames (0 and 1) of a fixed pattern, through the
/// shipped motion-edge plugin.
pub fn scoring_fixture() -> Result<(ScoringService, RwLock<Ring>), String> {
    scoring_fixture_with(64)
}

/// [`scoring_fixture`] with a service taking up to `max_particles` a request.
pub fn scoring_fixture_with(max_particles: u32) -> Result<(ScoringService, RwLock<Ring>), String> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let booth = Booth::load(&root.join("config/booth.toml")).map_err(|e| e.to_string())?;
    let cam = booth.camera("left").map_err(|e| e.to_string())?;
    let view = booth.pinhole(cam);
    let engine = PluginEngine::new(Limits::default()).map_err(|e| e.to_string())?;
    let code = engine.load(shipped::MOTION_EDGE).map_err(|e| e.to_string())?;
    let mut pipeline =
        Pipeline::new(cam, view.clone(), engine, code, Vec::new(), (6, 1.0)).map_err(|e| e.to_string())?;
    let ring = RwLock::new(Ring::new(4));
    for k in 0..2u64 {
        let n = cam.width_px as usize * cam.height_px as usize * 3;
        let pixels = (0..n).map(|i| ((i as u64 * 31 + k * 7) % 251) as u8).collect();
        let raw = RawFrame::new(k, 1_000 * k, cam.width_px, cam.height_px, PixelFormat::Rgb8, pixels);
        let (frame, _) = pipeline.process(&raw).map_err(|e| e.to_string())?;
        ring.write().unwrap_or_else(|e| e.into_inner()).push(Arc::new(frame));
    }
    Ok((ScoringService::new("left", Scorer::new(&view), max_particles), ring))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use ww_model::fuzz::{mutate, run};
    use ww_model::quadric::Ellipsoid;
    use ww_model::wire::{FrameSelector, ScoreMode, WireEllipsoid};

    use super::*;

    #[test]
    fn score_requests_are_answered_without_panics() {
        let (mut service, ring) = scoring_fixture().unwrap();
        let head = WireEllipsoid::from(&Ellipsoid {
            centre_mm: glam::DVec3::new(0.0, 1600.0, 1000.0),
            semi_axes_mm: glam::DVec3::new(90.0, 120.0, 100.0),
            rotation: glam::DQuat::IDENTITY,
        });
        let seeds = [
            ScoreRequest::new(1, FrameSelector::Index(1), ScoreMode::Parts, 2, vec![head; 8]).encode(),
            ScoreRequest::new(2, FrameSelector::Latest, ScoreMode::WholeBody, 3, vec![head; 9]).encode(),
            ScoreRequest::new(3, FrameSelector::Latest, ScoreMode::WholeBody, 2, vec![head; 6])
                .with_shared(vec![head; 2])
                .encode(),
        ];
        let case = |rng: &mut ww_model::rng::Rng, out: &mut Vec<u8>| mutate(&seeds[rng.below(seeds.len())], rng, out);
        let scored = run("score request service", 3_000, 21, case, |b| score_request(&mut service, &ring, b));
        assert!((150..2_900).contains(&scored), "{scored} of 3000 mutated requests scored");
    }

    #[test]
    fn plugin_modules_load_without_panics() {
        let engine = PluginEngine::new(Limits { frame_deadline_ms: 50, memory_mib: 64 }).unwrap();
        // Half the cases keep the module's length (byte changes only), so section sizes still
        // add up and the mutations reach code, names and data, not just the section headers.
        let case = |rng: &mut ww_model::rng::Rng, out: &mut Vec<u8>| {
            if rng.below(2) == 0 {
                mutate(shipped::SILHOUETTE, rng, out);
            } else {
                out.clear();
                out.extend_from_slice(shipped::SILHOUETTE);
                for _ in 0..1 + rng.below(3) {
                    let i = rng.below(out.len());
                    out[i] = rng.next_u64() as u8;
                }
            }
        };
        let loaded = run("plugin module", 300, 22, case, |b| plugin_module(&engine, b));
        // Both sides of validation are reached (mutations in data and names still load).
        assert!((10..290).contains(&loaded), "{loaded} of 300 mutated modules load");
    }
}
