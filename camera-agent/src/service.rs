//! The scoring service: a request's particles scored against one frame of the ring.

use std::sync::RwLock;

use ww_model::quadric::Ellipsoid;
use ww_model::wire::{BodyCounts, PartCounts, ScoreError, ScoreMode, ScoreReply, ScoreRequest, Scores};
use ww_scoring::Scorer;

use crate::pipeline::Ring;

/// Scores requests for one camera; reuses its buffers.
#[derive(Debug)]
pub struct ScoringService {
    camera: String,
    scorer: Scorer,
    max_particles: u32,
    shared: Vec<Ellipsoid>,
    parts: Vec<Ellipsoid>,
    valid: Vec<bool>,
    counts: Vec<PartCounts>,
}

impl ScoringService {
    /// A service for `camera` scoring with `scorer`.
    pub fn new(camera: &str, scorer: Scorer, max_particles: u32) -> Self {
        Self {
            camera: camera.to_owned(),
            scorer,
            max_particles,
            shared: Vec::new(),
            parts: Vec::new(),
            valid: Vec::new(),
            counts: Vec::new(),
        }
    }

    /// Answers an encoded request (never fails: errors are replies).
    pub fn handle(&mut self, request: &[u8], ring: &RwLock<Ring>) -> ScoreReply {
        let req = match ScoreRequest::decode(request) {
            Ok(r) => r,
            Err(e) => return ScoreReply::new(0, &self.camera, Err(ScoreError::Malformed { message: e.to_string() })),
        };
        let result = self.score(&req, ring);
        ScoreReply::new(req.request_id, &self.camera, result)
    }

    fn score(&mut self, req: &ScoreRequest, ring: &RwLock<Ring>) -> Result<Scores, ScoreError> {
        let particles = req.particles();
        if particles as u64 > u64::from(self.max_particles) {
            return Err(ScoreError::TooManyParticles {
                got: particles.min(u32::MAX as usize) as u32,
                limit: self.max_particles,
            });
        }
        // Shared parts lead every particle. An invalid one is left out, as an invalid own part
        // is, and the union (which would have held it) is reported empty.
        self.shared.clear();
        self.shared.extend(req.shared.iter().filter_map(|w| w.to_ellipsoid()));
        let shared_valid = self.shared.len() == req.shared.len();
        // Hold the frame, not the lock, while scoring.
        let frame = ring.read().unwrap_or_else(|e| e.into_inner()).get(req.frame)?;
        let ppp = usize::from(req.parts_per_particle);
        let context = self.shared.len();
        let occlusion = req.mode == ScoreMode::WholeBody;
        let mut scores = Scores {
            frame_index: frame.index,
            capture_time_us: frame.capture_time_us,
            feature_total: frame.maps.feature_total(),
            parts_per_particle: req.parts_per_particle,
            parts: Vec::with_capacity(req.ellipsoids.len()),
            bodies: if occlusion { Vec::with_capacity(particles) } else { Vec::new() },
        };
        for particle in req.ellipsoids.chunks_exact(ppp) {
            self.parts.clear();
            self.parts.extend_from_slice(&self.shared);
            self.valid.clear();
            for w in particle {
                match w.to_ellipsoid() {
                    Some(e) => {
                        self.parts.push(e);
                        self.valid.push(true);
                    }
                    None => self.valid.push(false),
                }
            }
            self.counts.clear();
            self.counts.resize(self.parts.len(), PartCounts::default());
            let body =
                self.scorer.score_particle_in_context(&frame.maps, &self.parts, context, occlusion, &mut self.counts);
            // Invalid ellipsoids (NaN, non-positive axes) count as not projected.
            let mut k = context;
            for &ok in &self.valid {
                if ok {
                    scores.parts.push(self.counts[k]);
                    k += 1;
                } else {
                    scores.parts.push(PartCounts::default());
                }
            }
            if occlusion {
                let valid = shared_valid && self.valid.iter().all(|&v| v);
                scores.bodies.push(if valid { body } else { BodyCounts::default() });
            }
        }
        Ok(scores)
    }
}
