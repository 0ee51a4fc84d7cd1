//! Scoring rounds over Zenoh: one query to `{p}/cam/*/score` reaching every agent, answers
//! collected until each has replied or the round's deadline passes; a late camera is left out
//! of that round and named. Rounds started together are in flight together.

use std::collections::BTreeSet;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use ww_model::keys::Keys;
use ww_model::wire::ScoreReply;
use zenoh::handlers::FifoChannelHandler;
use zenoh::query::{ConsolidationMode, QueryTarget, Reply};
use zenoh::{Session, Wait};

use crate::round::Pending;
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
        self.start(frame, particles).wait()
    }

    fn start(&mut self, frame: u64, particles: Particles<'_>) -> Pending {
        let id = self.next_id;
        self.next_id += 1;
        let req = particles.request(id, frame);
        let live: BTreeSet<String> = self.live.lock().unwrap_or_else(|e| e.into_inner()).clone();
        let replies = self
            .session
            .get(self.keys.cam_score_all())
            .payload(req.encode())
            .target(QueryTarget::All)
            .consolidation(ConsolidationMode::None)
            .timeout(self.deadline)
            .wait();
        let (keys, deadline) = (self.keys.clone(), self.deadline);
        Pending::in_flight(move || match replies {
            Ok(replies) => collect(&replies, id, live, &keys, deadline),
            Err(e) => Round {
                missing: live.into_iter().map(|c| (c, format!("query failed: {e}"))).collect(),
                ..Round::default()
            },
        })
    }
}

/// Round `id`'s answers, until every agent has replied or the deadline has passed; the `live`
/// cameras that did not answer are named.
fn collect(
    replies: &FifoChannelHandler<Reply>,
    id: u64,
    live: BTreeSet<String>,
    keys: &Keys,
    deadline: Duration,
) -> Round {
    let mut round = Round::default();
    let mut answered = BTreeSet::new();
    while let Ok(reply) = replies.recv() {
        let Ok(sample) = reply.result() else { continue };
        let Some(camera) = keys.camera_of(sample.key_expr().as_str()).map(str::to_owned) else { continue };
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
            round.missing.push((camera, format!("no answer within {} ms", deadline.as_millis())));
        }
    }
    round
}
