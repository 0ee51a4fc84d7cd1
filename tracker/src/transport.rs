//! Scoring rounds over Zenoh: one query to `{p}/cam/*/score` reaching every agent, answers
//! collected until each has replied or the round's deadline passes; a late camera is left out
//! of that round and named.

use std::collections::BTreeSet;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use ww_model::keys::Keys;
use ww_model::wire::ScoreReply;
use zenoh::query::{ConsolidationMode, QueryTarget};
use zenoh::{Session, Wait};

use crate::tracker::{CameraReply, Particles, Round, Transport};

/// The cameras whose agents are alive (kept up to date by a liveliness subscriber).
pub type LiveCameras = Arc<Mutex<BTreeSet<String>>>;

/// The Zenoh transport.
#[derive(Debug)]
pub struct ZenohTransport {
    session: Session,
    keys: Keys,
    deadline: Duration,
    live: LiveCameras,
    next_id: u64,
}

impl ZenohTransport {
    /// Rounds through `session` with a per-round deadline.
    pub fn new(session: Session, keys: Keys, deadline: Duration, live: LiveCameras) -> Self {
        Self { session, keys, deadline, live, next_id: 1 }
    }
}

impl Transport for ZenohTransport {
    fn round(&mut self, frame: u64, particles: Particles<'_>) -> Round {
        let id = self.next_id;
        self.next_id += 1;
        let req = particles.request(id, frame);
        let mut round = Round::default();
        let live: BTreeSet<String> = self.live.lock().unwrap_or_else(|e| e.into_inner()).clone();
        let replies = match self
            .session
            .get(self.keys.cam_score_all())
            .payload(req.encode())
            .target(QueryTarget::All)
            .consolidation(ConsolidationMode::None)
            .timeout(self.deadline)
            .wait()
        {
            Ok(r) => r,
            Err(e) => {
                round.missing = live.into_iter().map(|c| (c, format!("query failed: {e}"))).collect();
                return round;
            }
        };
        let mut answered = BTreeSet::new();
        while let Ok(reply) = replies.recv() {
            let Ok(sample) = reply.result() else { continue };
            let Some(camera) = self.keys.camera_of(sample.key_expr().as_str()).map(str::to_owned) else { continue };
            match ScoreReply::decode(&sample.payload().to_bytes()) {
                Ok(r) if r.request_id == id => match r.result {
                    Ok(scores) => {
                        answered.insert(camera.clone());
                        round.replies.push(CameraReply { camera, scores });
                    }
                    Err(e) => round.missing.push((camera.clone(), e.to_string())),
                },
                Ok(_) => round.missing.push((camera, "answered another request".into())),
                Err(e) => round.missing.push((camera, format!("unreadable reply: {e}"))),
            }
        }
        for camera in live {
            if !answered.contains(&camera) && !round.missing.iter().any(|(c, _)| c == &camera) {
                round.missing.push((camera, format!("no answer within {} ms", self.deadline.as_millis())));
            }
        }
        round
    }
}
