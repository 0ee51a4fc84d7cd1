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
            let cover_only = self.own_cover_only(req.cover_only);
            let body = self.scorer.score_particle_in_context(
                &frame.maps,
                &self.parts,
                context,
                occlusion,
                cover_only,
                &mut self.counts,
            );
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

    /// The request's coverage-only bits over this particle's valid own parts (an invalid part
    /// is not among `self.parts`, so the bits after it move down).
    fn own_cover_only(&self, cover_only: u16) -> u16 {
        if cover_only == 0 || self.valid.iter().all(|&v| v) {
            return cover_only;
        }
        let mut out = 0;
        let mut k = 0;
        for (i, &ok) in self.valid.iter().enumerate() {
            if ok {
                out |= ((cover_only >> i) & 1) << k;
                k += 1;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use glam::{DQuat, DVec3};
    use ww_model::wire::{FrameSelector, ScoreMode, WireEllipsoid};

    use super::*;
    use crate::fuzz::scoring_fixture;

    fn scores(service: &mut ScoringService, ring: &RwLock<Ring>, req: &ScoreRequest) -> Vec<PartCounts> {
        let reply = service.handle(&req.encode(), ring);
        reply.result.unwrap().parts
    }

    #[test]
    fn a_cover_only_bit_stays_with_its_part_after_an_invalid_one() {
        let (mut service, ring) = scoring_fixture().unwrap();
        let part = |x: f64| {
            WireEllipsoid::from(&Ellipsoid {
                centre_mm: DVec3::new(x, 1300.0, 1000.0),
                semi_axes_mm: DVec3::new(80.0, 150.0, 80.0),
                rotation: DQuat::IDENTITY,
            })
        };
        let invalid = WireEllipsoid { semi_axes_mm: [0.0, 1.0, 1.0], ..part(0.0) };
        let req = |parts: Vec<WireEllipsoid>, cover_only| {
            ScoreRequest::new(1, FrameSelector::Index(1), ScoreMode::Parts, 3, parts).with_cover_only(cover_only)
        };
        let full = scores(&mut service, &ring, &req(vec![part(-150.0), part(0.0), part(150.0)], 0));
        assert!(full.iter().all(|c| c.boundary > 0), "{full:?}");
        // The first part invalid, the third cover-only: the second keeps its boundary.
        let got = scores(&mut service, &ring, &req(vec![invalid, part(0.0), part(150.0)], 0b100));
        assert_eq!(got[0], PartCounts::default(), "an invalid part is not projected");
        assert_eq!(got[1], full[1], "the unmarked part after the invalid one");
        assert_eq!((got[2].inside, got[2].inside_feature), (full[2].inside, full[2].inside_feature));
        assert_eq!((got[2].boundary, got[2].boundary_matched, got[2].boundary_dist_sum), (0, 0, 0));
    }
}
