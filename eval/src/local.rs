//! In-process camera agents: the same pipeline and scoring service as `ww agent`, called
//! directly instead of over Zenoh, so an evaluation is deterministic and every frame is
//! processed (lockstep).

use std::sync::{Arc, RwLock};

use ww_camera_agent::pipeline::{Pipeline, Ring};
use ww_camera_agent::plugin::{Limits, PluginEngine, PluginError, shipped};
use ww_camera_agent::service::ScoringService;
use ww_model::config::Booth;
use ww_model::wire::{RawFrame, ScoreReply};
use ww_scoring::Scorer;
use ww_tracker::tracker::{CameraReply, Particles, Round, Transport};

use crate::budget::{Ledger, RoundKind, charge};

/// One camera's agent, in process.
#[derive(Debug)]
pub struct LocalCamera {
    /// The camera's name.
    pub name: String,
    pipeline: Pipeline,
    ring: RwLock<Ring>,
    service: ScoringService,
    /// The CPU its threads spent on its work so far.
    pub cpu: Ledger,
}

impl LocalCamera {
    /// Runs one raw frame through the pipeline into the ring.
    pub fn process(&mut self, raw: &RawFrame) {
        let processed = charge(&mut self.cpu.features_s, || self.pipeline.process(raw));
        if let Ok((frame, _)) = processed {
            let evicted = self.ring.write().unwrap_or_else(|e| e.into_inner()).push(Arc::new(frame));
            if let Some(old) = evicted {
                self.pipeline.recycle(old);
            }
        }
    }

    /// The plugin's name.
    pub fn plugin(&self) -> String {
        self.pipeline.stage_ref().info().name.clone()
    }

    fn score(&mut self, request: &[u8], kind: RoundKind) -> ScoreReply {
        let mut seconds = 0.0;
        let reply = charge(&mut seconds, || self.service.handle(request, &self.ring));
        self.cpu.add_round(kind, seconds);
        reply
    }
}

/// Every camera's agent, and the tracker's transport to them.
#[derive(Debug)]
pub struct LocalAgents {
    /// The cameras, in booth order.
    pub cameras: Vec<LocalCamera>,
    next_id: u64,
    /// Cameras to leave out of the rounds (degraded-mode experiments).
    pub muted: Vec<String>,
}

impl LocalAgents {
    /// One agent per booth camera with the named shipped plugin (or the booth's).
    pub fn new(booth: &Booth, plugin: Option<&str>) -> Result<Self, PluginError> {
        let cfg = &booth.file.agent;
        let name = plugin.unwrap_or(&cfg.plugin);
        let bytes = shipped::by_name(name)
            .ok_or_else(|| PluginError::NotWasm { message: format!("no shipped plugin named {name}") })?;
        let engine = PluginEngine::new(Limits {
            frame_deadline_ms: cfg.frame_deadline_ms.max(1000),
            memory_mib: cfg.memory_mib,
        })?;
        let code = engine.load(bytes)?;
        let mut cameras = Vec::new();
        for cam in booth.cameras() {
            let view = booth.pinhole(cam);
            let params = cfg.params_blob(&code.info.name);
            let pipeline = Pipeline::new(
                cam,
                view.clone(),
                engine.clone(),
                code.clone(),
                params,
                (cfg.distance_cap_px, cfg.edge_tolerance_px),
            )?;
            cameras.push(LocalCamera {
                name: cam.name.clone(),
                pipeline,
                ring: RwLock::new(Ring::new(cfg.ring_frames)),
                service: ScoringService::new(&cam.name, Scorer::new(&view), cfg.max_particles),
                cpu: Ledger::default(),
            });
        }
        Ok(Self { cameras, next_id: 1, muted: Vec::new() })
    }

    /// The CPU every camera's threads spent so far.
    pub fn cpu(&self) -> Ledger {
        let mut all = Ledger::default();
        for c in &self.cameras {
            all.add(&c.cpu);
        }
        all
    }
}

impl Transport for LocalAgents {
    fn round(&mut self, frame: u64, particles: Particles<'_>) -> Round {
        let id = self.next_id;
        self.next_id += 1;
        let bytes = particles.request(id, frame).encode();
        let kind = RoundKind::of(&particles);
        let muted = self.muted.clone();
        let replies: Vec<(String, std::thread::Result<ScoreReply>)> = std::thread::scope(|s| {
            let handles: Vec<_> = self
                .cameras
                .iter_mut()
                .filter(|c| !muted.contains(&c.name))
                .map(|c| {
                    let bytes = &bytes;
                    (c.name.clone(), s.spawn(move || c.score(bytes, kind)))
                })
                .collect();
            handles.into_iter().map(|(name, h)| (name, h.join())).collect()
        });
        let mut round = Round::default();
        for (camera, reply) in replies {
            match reply.map(|r| r.result) {
                Ok(Ok(scores)) => round.replies.push(CameraReply { camera, scores }),
                Ok(Err(e)) => round.missing.push((camera, e.to_string())),
                // A bug, not bad input: said, not hidden in worse numbers.
                Err(_) => round.missing.push((camera, "scoring panicked".into())),
            }
        }
        for m in &muted {
            round.missing.push((m.clone(), "muted".into()));
        }
        round
    }
}
