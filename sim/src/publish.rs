//! `ww sim publish`: the synthetic booth as three network cameras. Publishes every camera's
//! raw frame (`{prefix}/cam/{id}/raw`, versioned postcard) and the ground truth
//! (`{prefix}/sim/truth`, JSON) per frame, either in real time or in lockstep with the
//! consumers.
//!
//! The booth is shown empty for `empty_frames` frames first: a person steps into a running
//! booth, and background models (the silhouette plugin) learn from those frames. Frame indices
//! on the wire increase for the whole run (across the prelude and `repeat`), and the truth of a
//! frame carries the same index as its raw frames.
//!
//! Lockstep: after frame k the publisher waits until the tracker (if one holds its liveliness
//! token) has published `{prefix}/hands` for frame k, or else until every live camera agent has
//! reported frame k in its status. With nobody listening it runs flat out. A consumer that does
//! not answer within the timeout is counted as a stall and the run goes on.
//!
//! With a [`Recording`] (`ww sim publish --record N`, which `ww demo` uses) the frames it holds
//! are replayed instead of traced: the same bytes, without the tracing's CPU beside the
//! consumers.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use serde::Deserialize;
use thiserror::Error;
use ww_model::keys::Keys;
use ww_model::wire::{PixelFormat, RawFrame, now_us};
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::SampleKind;
use zenoh::{Session, Wait};

use crate::{Recording, Sim, SimScratch};

/// How frames are paced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pacing {
    /// At the scenario's frame rate; frames are skipped when rendering falls behind.
    Realtime,
    /// Each frame once the consumers have processed the previous one; nothing is skipped.
    Lockstep,
}

/// Publishing options.
#[derive(Debug, Clone)]
pub struct PublishOptions {
    /// Pacing.
    pub pacing: Pacing,
    /// Start again at frame 0 after the last frame.
    pub repeat: bool,
    /// Stop after this many frames with the person (the empty prelude not counted).
    pub max_frames: Option<u64>,
    /// Frames of the empty booth before the person appears.
    pub empty_frames: u64,
    /// Lockstep: how long to wait for the consumers per frame.
    pub ack_timeout: Duration,
    /// Lockstep: frames published ahead of the consumers (1: each frame waits for the last to
    /// be processed; 2: the booth renders and the agents prepare the next frame while the
    /// tracker works on this one).
    pub in_flight: u64,
    /// Print a progress line every second to stderr.
    pub progress: bool,
    /// Before the first frame, wait (up to `ack_timeout` times 10) for this many camera agents.
    pub wait_agents: usize,
    /// Before the first frame, wait (as above) for the tracker.
    pub wait_tracker: bool,
    /// Frames rendered ahead ([`Sim::record`]), replayed instead of traced when they are due.
    pub recording: Option<Arc<Recording>>,
}

impl Default for PublishOptions {
    fn default() -> Self {
        Self {
            pacing: Pacing::Realtime,
            repeat: false,
            max_frames: None,
            empty_frames: crate::EMPTY_BOOTH_FRAMES,
            ack_timeout: Duration::from_secs(2),
            progress: true,
            wait_agents: 0,
            wait_tracker: false,
            in_flight: 1,
            recording: None,
        }
    }
}

/// What a run did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PublishReport {
    /// Frames with the person published (each on every camera).
    pub frames: u64,
    /// Frames skipped to keep real time.
    pub skipped: u64,
    /// Lockstep waits that timed out.
    pub stalls: u64,
    /// Wall time, s.
    pub elapsed_s: f64,
}

/// Why publishing stopped early.
#[derive(Debug, Error)]
pub enum PublishError {
    /// A Zenoh declaration or put failed.
    #[error("zenoh: {context}: {message}")]
    Zenoh {
        /// What was being done.
        context: String,
        /// What Zenoh said.
        message: String,
    },
}

fn zerr(context: impl Into<String>) -> impl FnOnce(zenoh::Error) -> PublishError {
    let context = context.into();
    move |e| PublishError::Zenoh { context, message: e.to_string() }
}

/// Frame acknowledgements seen by the lockstep wait.
#[derive(Debug, Default)]
struct Acks {
    tracker_alive: bool,
    agents_alive: BTreeMap<String, Option<u64>>,
    hands_frame: Option<u64>,
}

impl Acks {
    /// Whether frame `k` has been processed by whoever is listening.
    fn done(&self, k: u64) -> bool {
        if self.tracker_alive {
            return self.hands_frame.is_some_and(|f| f >= k);
        }
        self.agents_alive.values().all(|f| f.is_some_and(|f| f >= k))
    }
}

#[derive(Deserialize)]
struct FrameField {
    frame: u64,
}

/// Publishes the scenario until it ends (or forever with `repeat`) or `stop` is set.
pub fn publish(
    sim: &Sim,
    session: &Session,
    keys: &Keys,
    opts: &PublishOptions,
    stop: &AtomicBool,
) -> Result<PublishReport, PublishError> {
    let _token = session.liveliness().declare_token(keys.alive_sim()).wait().map_err(zerr("liveliness token"))?;
    let congestion = match opts.pacing {
        Pacing::Realtime => CongestionControl::Drop,
        Pacing::Lockstep => CongestionControl::Block,
    };
    let names = sim.camera_names().to_vec();
    let mut publishers = Vec::new();
    for name in &names {
        let key = keys.cam_raw(name);
        publishers
            .push(session.declare_publisher(key.clone()).congestion_control(congestion).wait().map_err(zerr(key))?);
    }
    // The truth is small and every frame's is wanted (`ww demo` scores each frame with it): it
    // blocks rather than drops, on its own priority so it does not queue behind the frames.
    let truth_pub = session
        .declare_publisher(keys.sim_truth())
        .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
        .congestion_control(CongestionControl::Block)
        .priority(Priority::DataHigh)
        .wait()
        .map_err(zerr(keys.sim_truth()))?;

    let acks = Arc::new((Mutex::new(Acks::default()), Condvar::new()));
    let _subs = ack_subscribers(session, keys, &acks)?;
    if opts.wait_agents > 0 || opts.wait_tracker {
        let (lock, cvar) = &*acks;
        let guard = lock.lock().unwrap_or_else(|e| e.into_inner());
        let (guard, waited) = cvar
            .wait_timeout_while(guard, opts.ack_timeout * 10, |a| {
                (a.agents_alive.len() < opts.wait_agents || (opts.wait_tracker && !a.tracker_alive))
                    && !stop.load(Ordering::Relaxed)
            })
            .unwrap_or_else(|e| e.into_inner());
        if waited.timed_out() && opts.progress {
            eprintln!(
                "sim: starting without every consumer: {} of {} agents, tracker {}",
                guard.agents_alive.len(),
                opts.wait_agents,
                if guard.tracker_alive { "up" } else { "missing" }
            );
        }
    }

    let period = Duration::from_secs_f64(1.0 / sim.scenario.file.fps);
    let n = sim.frame_count();
    let mut buffers: Vec<(SimScratch, Vec<u8>)> = (0..names.len())
        .map(|cam| {
            let (w, h) = sim.frame_size(cam);
            (SimScratch::default(), vec![0u8; w * h * 3])
        })
        .collect();
    let start = Instant::now();
    let mut report = PublishReport::default();
    let (mut last_progress, mut published_since) = (Instant::now(), 0u64);
    // `seq` is the wire frame index; the scenario frame follows from it.
    let mut seq = 0u64;
    // Real time: tick t is due at start + t * period.
    let mut tick = 0u64;
    // The scene frame of wire frame `seq` (`None`: the empty booth), or `Err` past the end.
    let scene_of = |seq: u64| match seq.checked_sub(opts.empty_frames) {
        Some(k) if k >= n && !opts.repeat => Err(()),
        Some(k) => Ok(Some(k % n)),
        None => Ok(None),
    };
    // The wire frame already rendered into `buffers` (lockstep renders the next frame while
    // the last is being tracked, as a camera exposes its next frame meanwhile).
    let mut rendered: Option<u64> = None;
    let live = Recording::default();
    let recording = opts.recording.as_deref().unwrap_or(&live);
    while !stop.load(Ordering::Relaxed) {
        let Ok(frame) = scene_of(seq) else { break };
        if rendered != Some(seq) {
            render_all(sim, recording, frame, &mut buffers);
        }
        // Stamped when the frame is complete, as a camera driver stamps a frame it delivers.
        let capture_us = now_us();
        // The truth first: it is small, and a consumer scoring the tracker's answer for this
        // frame mostly has it before the answer (not always: it may take another path, and
        // `ww demo` holds answers until their truth comes).
        if let Some(k) = frame {
            let truth = crate::Truth { frame: seq, ..sim.truth(k) };
            truth_pub.put(serde_json::to_vec(&truth).unwrap_or_default()).wait().map_err(zerr("put truth"))?;
            report.frames += 1;
        }
        for (cam, publisher) in publishers.iter().enumerate() {
            let (w, h) = sim.frame_size(cam);
            let raw = RawFrame::new(
                seq,
                capture_us,
                w as u32,
                h as u32,
                PixelFormat::Rgb8,
                std::mem::take(&mut buffers[cam].1),
            );
            let bytes = raw.encode();
            buffers[cam].1 = raw.pixels;
            publisher.put(bytes).wait().map_err(zerr(format!("put {}", keys.cam_raw(&names[cam]))))?;
        }
        published_since += 1;
        if opts.max_frames.is_some_and(|m| report.frames >= m) {
            break;
        }
        match opts.pacing {
            Pacing::Lockstep => {
                if let Ok(next) = scene_of(seq + 1) {
                    render_all(sim, recording, next, &mut buffers);
                    rendered = Some(seq + 1);
                }
                let (lock, cvar) = &*acks;
                let guard = lock.lock().unwrap_or_else(|e| e.into_inner());
                // Frame seq + 1 may go out once frame seq + 1 - in_flight is processed.
                let due = (seq + 1).checked_sub(opts.in_flight.max(1));
                let (guard, timeout) = cvar
                    .wait_timeout_while(guard, opts.ack_timeout, |a| {
                        due.is_some_and(|k| !a.done(k)) && !stop.load(Ordering::Relaxed)
                    })
                    .unwrap_or_else(|e| e.into_inner());
                drop(guard);
                if timeout.timed_out() {
                    report.stalls += 1;
                }
                seq += 1;
            }
            Pacing::Realtime => {
                // Publish the frame due next; frames whose time has already passed are skipped.
                let now_tick = (start.elapsed().as_secs_f64() / period.as_secs_f64()).floor() as u64;
                let next = (tick + 1).max(now_tick);
                report.skipped += next - (tick + 1);
                seq += next - tick;
                tick = next;
                if let Some(wait) = (start + period.mul_f64(tick as f64)).checked_duration_since(Instant::now()) {
                    std::thread::sleep(wait);
                }
            }
        }
        if opts.progress && last_progress.elapsed() >= Duration::from_secs(1) {
            let fps = published_since as f64 / last_progress.elapsed().as_secs_f64();
            let at = frame.map_or_else(|| "empty booth".to_owned(), |k| format!("frame {k}/{n}"));
            eprintln!("sim: {at}, {fps:.1} fps, {} skipped, {} stalls", report.skipped, report.stalls);
            last_progress = Instant::now();
            published_since = 0;
        }
    }
    report.elapsed_s = start.elapsed().as_secs_f64();
    Ok(report)
}

/// Every camera's frame (the empty booth for `None`), replayed or rendered, one thread per
/// camera.
fn render_all(sim: &Sim, recording: &Recording, frame: Option<u64>, buffers: &mut [(SimScratch, Vec<u8>)]) {
    std::thread::scope(|s| {
        for (cam, (scratch, out)) in buffers.iter_mut().enumerate() {
            s.spawn(move || sim.frame_into(recording, cam, frame, scratch, out));
        }
    });
}

type Subscribers = (zenoh::pubsub::Subscriber<()>, zenoh::pubsub::Subscriber<()>, zenoh::pubsub::Subscriber<()>);

fn ack_subscribers(
    session: &Session,
    keys: &Keys,
    acks: &Arc<(Mutex<Acks>, Condvar)>,
) -> Result<Subscribers, PublishError> {
    let notify = |acks: &Arc<(Mutex<Acks>, Condvar)>, f: &dyn Fn(&mut Acks)| {
        let (lock, cvar) = &**acks;
        f(&mut lock.lock().unwrap_or_else(|e| e.into_inner()));
        cvar.notify_all();
    };
    let (a, k) = (acks.clone(), keys.clone());
    let alive = session
        .liveliness()
        .declare_subscriber(keys.alive_all())
        .history(true)
        .callback(move |sample| {
            let key = sample.key_expr().as_str().to_owned();
            let up = sample.kind() == SampleKind::Put;
            notify(&a, &|acks| {
                if key == k.alive_tracker() {
                    acks.tracker_alive = up;
                } else if let Some(cam) = k.camera_of_alive(&key) {
                    if up {
                        acks.agents_alive.entry(cam.to_owned()).or_insert(None);
                    } else {
                        acks.agents_alive.remove(cam);
                    }
                }
            });
        })
        .wait()
        .map_err(zerr("liveliness subscriber"))?;
    let a = acks.clone();
    let hands = session
        .declare_subscriber(keys.hands())
        .callback(move |sample| {
            if let Ok(f) = serde_json::from_slice::<FrameField>(&sample.payload().to_bytes()) {
                notify(&a, &|acks| acks.hands_frame = Some(acks.hands_frame.map_or(f.frame, |h| h.max(f.frame))));
            }
        })
        .wait()
        .map_err(zerr("hands subscriber"))?;
    let (a, k) = (acks.clone(), keys.clone());
    let status = session
        .declare_subscriber(keys.cam_status_all())
        .callback(move |sample| {
            let Some(cam) = k.camera_of(sample.key_expr().as_str()).map(str::to_owned) else { return };
            if let Ok(f) = serde_json::from_slice::<FrameField>(&sample.payload().to_bytes()) {
                notify(&a, &|acks| {
                    if let Some(slot) = acks.agents_alive.get_mut(&cam) {
                        *slot = Some(slot.map_or(f.frame, |s| s.max(f.frame)));
                    }
                });
            }
        })
        .wait()
        .map_err(zerr("status subscriber"))?;
    Ok((alive, hands, status))
}
