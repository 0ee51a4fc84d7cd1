//! The scoring service: a request's particles scored against one frame of the ring.

use std::sync::{Arc, RwLock};

use ww_model::wire::{ScoreError, ScoreMode, ScoreReply, ScoreRequest, Scores};
use ww_scoring::Scorer;

use crate::helper::{Helper, Job, Worker};
use crate::pipeline::Ring;

/// Scores requests for one camera; reuses its buffers.
#[derive(Debug)]
pub struct ScoringService {
    camera: String,
    max_particles: u32,
    worker: Worker,
    helpers: Vec<Helper>,
    /// Chunks of the last request the helpers scored.
    #[cfg(test)]
    last_helped: usize,
}

impl ScoringService {
    /// A service for `camera` scoring with `scorer`.
    pub fn new(camera: &str, scorer: Scorer, max_particles: u32) -> Self {
        Self {
            camera: camera.to_owned(),
            max_particles,
            worker: Worker::new(scorer),
            helpers: Vec::new(),
            #[cfg(test)]
            last_helped: 0,
        }
    }

    /// With up to `n` more scoring threads at idle priority, which take a request's particles
    /// only while a core would otherwise be idle (`crate::helper`; Linux only, elsewhere none).
    /// The same scores either way.
    pub fn with_idle_helpers(self, n: usize) -> Self {
        self.with_helpers(n, true)
    }

    /// With `n` helpers, at idle priority or not (tests: helpers that surely run).
    pub(crate) fn with_helpers(mut self, n: usize, idle: bool) -> Self {
        self.helpers = (0..n).map_while(|_| Helper::start(&self.worker, idle)).collect();
        self
    }

    /// How many helper threads run.
    pub fn helpers(&self) -> usize {
        self.helpers.len()
    }

    /// Chunks of the last request a helper's counts were taken for.
    #[cfg(test)]
    pub(crate) fn last_helped(&self) -> usize {
        self.last_helped
    }

    /// Answers an encoded request (never fails: errors are replies).
    pub fn handle(&mut self, request: &[u8], ring: &RwLock<Ring>) -> ScoreReply {
        let req = match ScoreRequest::decode(request) {
            Ok(r) => r,
            Err(e) => return ScoreReply::new(0, &self.camera, Err(ScoreError::Malformed { message: e.to_string() })),
        };
        let id = req.request_id;
        let result = self.score(req, ring);
        ScoreReply::new(id, &self.camera, result)
    }

    fn score(&mut self, req: ScoreRequest, ring: &RwLock<Ring>) -> Result<Scores, ScoreError> {
        let particles = req.particles();
        if particles as u64 > u64::from(self.max_particles) {
            return Err(ScoreError::TooManyParticles {
                got: particles.min(u32::MAX as usize) as u32,
                limit: self.max_particles,
            });
        }
        // Hold the frame, not the lock, while scoring. Shared parts lead every particle; an
        // invalid one is left out, as an invalid own part is, and the union (which would have
        // held it) is reported empty.
        let frame = ring.read().unwrap_or_else(|e| e.into_inner()).get(req.frame)?;
        let (frame_index, capture_time_us) = (frame.index, frame.capture_time_us);
        let feature_total = frame.maps.feature_total();
        let (parts_per_particle, occlusion) = (req.parts_per_particle, req.mode == ScoreMode::WholeBody);
        let job = Arc::new(Job::new(req, frame));
        let helpers = if job.chunks() > 1 { &self.helpers[..] } else { &[] };
        for helper in helpers {
            helper.offer(&job);
        }
        let (parts, bodies) = job.run(&mut self.worker);
        for helper in helpers {
            helper.withdraw();
        }
        #[cfg(test)]
        {
            self.last_helped = job.helped();
        }
        Ok(Scores {
            frame_index,
            capture_time_us,
            feature_total,
            parts_per_particle,
            parts,
            bodies: if occlusion { bodies } else { Vec::new() },
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use glam::{DQuat, DVec3};
    use ww_model::quadric::Ellipsoid;
    use ww_model::wire::{FrameSelector, PartCounts, ScoreMode, WireEllipsoid};

    use super::*;
    use crate::fuzz::{scoring_fixture, scoring_fixture_with};
    use crate::helper::{Job, idle_priority};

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

    /// An arm round as the tracker sends it: head and shoulders shared, then `n` particles of
    /// an upper arm repeated in runs of five and a forearm each; every 37th forearm invalid.
    fn arm_round(n: usize, cover_only: u16) -> ScoreRequest {
        let mut rng = ww_model::rng::Rng::new(7);
        let part = |rng: &mut ww_model::rng::Rng, x: f64, y: f64, axes: [f64; 3]| {
            WireEllipsoid::from(&Ellipsoid {
                centre_mm: DVec3::new(x + rng.range(-60.0, 60.0), y + rng.range(-60.0, 60.0), 1000.0),
                semi_axes_mm: DVec3::from_array(axes),
                rotation: rng.rotation(),
            })
        };
        let shared =
            vec![part(&mut rng, 0.0, 1600.0, [90.0, 120.0, 100.0]), part(&mut rng, 0.0, 1350.0, [200.0, 90.0, 100.0])];
        let mut parts = Vec::new();
        let mut upper = part(&mut rng, 250.0, 1250.0, [45.0, 140.0, 45.0]);
        for i in 0..n {
            if i % 5 == 0 {
                upper = part(&mut rng, 250.0, 1250.0, [45.0, 140.0, 45.0]);
            }
            let forearm = part(&mut rng, 300.0, 1000.0, [40.0, 130.0, 40.0]);
            let forearm =
                if i % 37 == 3 { WireEllipsoid { semi_axes_mm: [0.0, 1.0, 1.0], ..forearm } } else { forearm };
            parts.extend([upper, forearm]);
        }
        ScoreRequest::new(9, FrameSelector::Index(1), ScoreMode::WholeBody, 2, parts)
            .with_shared(shared)
            .with_cover_only(cover_only)
    }

    #[test]
    fn helpers_give_the_scores_of_one_thread() {
        let (mut alone, ring) = scoring_fixture_with(2_000).unwrap();
        let (helped, _) = scoring_fixture_with(2_000).unwrap();
        // At normal priority, so that they surely run beside the scoring thread.
        let mut helped = helped.with_helpers(2, false);
        assert_eq!(helped.helpers(), 2);
        let mut chunks_helped = 0;
        for (k, req) in [arm_round(700, 0), arm_round(700, 0b10), arm_round(33, 0)].iter().cycle().take(60).enumerate()
        {
            let want = alone.handle(&req.encode(), &ring).result.unwrap();
            assert!(want.parts.iter().filter(|c| c.inside > 0).count() > req.particles(), "{k}: the parts are in view");
            let got = helped.handle(&req.encode(), &ring).result.unwrap();
            assert_eq!(got, want, "request {k}");
            chunks_helped += helped.last_helped();
            if k >= 5 && chunks_helped > 0 {
                break;
            }
        }
        assert!(chunks_helped > 0, "the helpers scored no chunk in 60 requests");
    }

    #[test]
    fn chunks_a_starved_helper_holds_are_scored_by_the_scoring_thread() {
        let (mut alone, ring) = scoring_fixture_with(2_000).unwrap();
        let req = arm_round(200, 0);
        let want = alone.handle(&req.encode(), &ring).result.unwrap();
        let frame = ring.read().unwrap().get(FrameSelector::Index(1)).unwrap();
        let job = Job::new(req, frame);
        // A helper took the first two chunks and never ran again.
        assert_eq!((job.claim(), job.claim()), (Some(0), Some(1)));
        let (parts, bodies) = job.run(&mut alone.worker.clone());
        assert_eq!((parts, bodies), (want.parts, want.bodies));
        assert_eq!(job.helped(), 0);
    }

    #[test]
    fn probe_cells_classified_against_a_share_classify_as_their_counts() {
        let (mut service, ring) = scoring_fixture_with(4_000).unwrap();
        let mut helped = scoring_fixture_with(4_000).unwrap().0.with_helpers(1, false);
        // Cells of 100 mm all over the booth, some out of the camera's view, one invalid.
        let mut cells: Vec<WireEllipsoid> = (0..2000)
            .map(|k| {
                let at = DVec3::new((k % 10) as f64 * 300.0, (k / 10 % 20) as f64 * 120.0, (k / 200) as f64 * 300.0);
                WireEllipsoid::from(&Ellipsoid {
                    centre_mm: DVec3::new(-1500.0, 200.0, -200.0) + at,
                    semi_axes_mm: DVec3::splat(50.0),
                    rotation: DQuat::IDENTITY,
                })
            })
            .collect();
        cells[17].semi_axes_mm[0] = -1.0;
        let counted = ScoreRequest::new(1, FrameSelector::Index(1), ScoreMode::Parts, 1, cells).with_cover_only(1);
        let want = scores(&mut service, &ring, &counted);
        let classified = counted.clone().with_filled_share(0.4);
        let got = scores(&mut service, &ring, &classified);
        assert_eq!(got, scores(&mut helped, &ring, &classified), "helpers classify as the scoring thread");
        let class = |c: &PartCounts| ww_model::wire::Coverage::of(c, 0.4);
        let classes: Vec<_> = want.iter().map(class).collect();
        assert_eq!(got.iter().map(class).collect::<Vec<_>>(), classes);
        assert_eq!(got[17], PartCounts::default(), "an invalid cell is not seen");
        let stand_ins = got.iter().zip(&want).filter(|(g, w)| g != w).count();
        assert!(stand_ins > 1000, "{stand_ins} of 2000 cells were decided without their counts");
        let unseen = classes.iter().filter(|&&c| c == ww_model::wire::Coverage::Unseen).count();
        assert!((10..1900).contains(&unseen), "{unseen} of 2000 cells out of view");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_helper_thread_runs_at_idle_priority() {
        let policy = std::thread::spawn(|| {
            assert!(idle_priority(), "sched_setscheduler(SCHED_IDLE) refused");
            // Field 41 of the thread's stat is its policy; SCHED_IDLE is 5.
            let stat = std::fs::read_to_string("/proc/thread-self/stat").unwrap();
            let after = &stat[stat.rfind(')').unwrap() + 2..];
            after.split(' ').nth(41 - 3).unwrap().to_owned()
        })
        .join()
        .unwrap();
        assert_eq!(policy, "5");
    }
}
