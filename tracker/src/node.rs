//! The tracker on Zenoh (`ww tracker`): discovers camera agents by liveliness, follows their
//! status to learn which frames they hold, runs the filters on the newest frame every live
//! agent has (waiting at most the round deadline for late ones), and publishes `{p}/hands`,
//! `{p}/head`, `{p}/pose` and `{p}/tracker/status`.

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use serde::Deserialize;
use thiserror::Error;
use ww_model::config::{Booth, Scheme};
use ww_model::keys::Keys;
use ww_model::wire::now_us;
use zenoh::bytes::Encoding;
use zenoh::sample::SampleKind;
use zenoh::{Session, Wait};

use crate::output::{Latency, MissingCamera, Publisher, SCHEMA_VERSION, StatusMessage};
use crate::tracker::Tracker;
use crate::transport::{LiveCameras, ZenohTransport};

/// Why the tracker could not run.
#[derive(Debug, Error)]
pub enum TrackerError {
    /// A Zenoh declaration failed.
    #[error("zenoh: {context}: {message}")]
    Zenoh {
        /// What was being declared.
        context: String,
        /// What Zenoh said.
        message: String,
    },
}

fn zerr(context: impl Into<String>) -> impl FnOnce(zenoh::Error) -> TrackerError {
    let context = context.into();
    move |e| TrackerError::Zenoh { context, message: e.to_string() }
}

#[derive(Deserialize)]
struct AgentFrame {
    frame: Option<u64>,
    capture_time_us: Option<u64>,
}

/// What the agents have told us.
#[derive(Debug, Default)]
struct Frames {
    newest: BTreeMap<String, (u64, u64)>,
}

/// Runs until `stop` is set (or after `max_frames` frames).
pub fn run(
    booth: &Booth,
    session: &Session,
    keys: &Keys,
    stop: &AtomicBool,
    max_frames: Option<u64>,
) -> Result<(), TrackerError> {
    let cfg = *booth.tracker();
    let live: LiveCameras = Arc::new(Mutex::new(BTreeSet::new()));
    let frames = Arc::new((Mutex::new(Frames::default()), Condvar::new()));

    let (l, f, k) = (live.clone(), frames.clone(), keys.clone());
    let _alive = session
        .liveliness()
        .declare_subscriber(keys.alive_cam_all())
        .history(true)
        .callback(move |s| {
            let Some(cam) = k.camera_of_alive(s.key_expr().as_str()).map(str::to_owned) else { return };
            let mut live = l.lock().unwrap_or_else(|e| e.into_inner());
            if s.kind() == SampleKind::Put {
                live.insert(cam);
            } else {
                live.remove(&cam);
                f.0.lock().unwrap_or_else(|e| e.into_inner()).newest.remove(&cam);
            }
            f.1.notify_all();
        })
        .wait()
        .map_err(zerr("liveliness subscriber"))?;
    let (f, k) = (frames.clone(), keys.clone());
    let _status = session
        .declare_subscriber(keys.cam_status_all())
        .callback(move |s| {
            let Some(cam) = k.camera_of(s.key_expr().as_str()).map(str::to_owned) else { return };
            let Ok(a) = serde_json::from_slice::<AgentFrame>(&s.payload().to_bytes()) else { return };
            if let (Some(frame), Some(t)) = (a.frame, a.capture_time_us) {
                f.0.lock().unwrap_or_else(|e| e.into_inner()).newest.insert(cam, (frame, t));
                f.1.notify_all();
            }
        })
        .wait()
        .map_err(zerr("status subscriber"))?;
    let _token = session.liveliness().declare_token(keys.alive_tracker()).wait().map_err(zerr("liveliness token"))?;
    let json = |key: String| {
        session.declare_publisher(key.clone()).encoding(Encoding::APPLICATION_JSON).wait().map_err(zerr(key))
    };
    let (hands_pub, head_pub, pose_pub, status_pub) =
        (json(keys.hands())?, json(keys.head())?, json(keys.pose())?, json(keys.tracker_status())?);

    let deadline = Duration::from_millis(cfg.round_deadline_ms);
    let mut transport = ZenohTransport::new(session.clone(), keys.clone(), deadline, live.clone());
    let mut tracker = Tracker::new(booth);
    let mut publisher = Publisher::new(cfg.smoothing_min_cutoff_hz, cfg.smoothing_beta);
    let scheme = match cfg.scheme {
        Scheme::Decomposed => "decomposed",
        Scheme::Whole => "whole",
    };
    eprintln!("tracker: ready ({scheme}, particles {:?})", cfg.particles);
    let mut last: Option<u64> = None;
    let mut processed = 0u64;
    let mut latencies: VecDeque<f64> = VecDeque::with_capacity(300);
    let mut window = (Instant::now(), 0u64, 0.0f64);
    while !stop.load(Ordering::Relaxed) && max_frames.is_none_or(|m| processed < m) {
        // The newest frame an agent holds that is newer than the last one processed.
        let (lock, cvar) = &*frames;
        let guard = lock.lock().unwrap_or_else(|e| e.into_inner());
        let (guard, _) = cvar
            .wait_timeout_while(guard, Duration::from_millis(200), |f| {
                f.newest.values().map(|v| v.0).max().is_none_or(|k| last.is_some_and(|l| k <= l))
            })
            .unwrap_or_else(|e| e.into_inner());
        let Some(&(frame, capture_us)) = guard.newest.values().max_by_key(|v| v.0) else { continue };
        if last.is_some_and(|l| frame <= l) {
            continue;
        }
        // Give the other live agents until the deadline to hold it too.
        let live_now: BTreeSet<String> = live.lock().unwrap_or_else(|e| e.into_inner()).clone();
        let (guard, _) = cvar
            .wait_timeout_while(guard, deadline, |f| {
                live_now.iter().any(|c| f.newest.get(c).is_none_or(|v| v.0 < frame))
            })
            .unwrap_or_else(|e| e.into_inner());
        drop(guard);
        let estimate = tracker.step(frame, &mut transport);
        let (hands, head, pose) = publisher.messages(&estimate, capture_us, scheme);
        for (p, body) in [
            (&hands_pub, serde_json::to_vec(&hands)),
            (&head_pub, serde_json::to_vec(&head)),
            (&pose_pub, serde_json::to_vec(&pose)),
        ] {
            if let Ok(body) = body {
                let _ = p.put(body).wait();
            }
        }
        let latency_ms = now_us().saturating_sub(capture_us) as f64 / 1000.0;
        if latencies.len() == 300 {
            latencies.pop_front();
        }
        latencies.push_back(latency_ms);
        last = Some(frame);
        processed += 1;
        window.1 += 1;
        if window.0.elapsed() >= Duration::from_secs(1) {
            window.2 = window.1 as f64 / window.0.elapsed().as_secs_f64();
            window = (Instant::now(), 0, window.2);
        }
        let status = StatusMessage {
            version: SCHEMA_VERSION,
            fps: window.2,
            latency_ms: percentiles(&latencies, latency_ms),
            cameras_in_use: estimate.cameras.clone(),
            cameras_missing: estimate
                .missing
                .iter()
                .map(|(camera, reason)| MissingCamera { camera: camera.clone(), reason: reason.clone() })
                .collect(),
            scheme,
            particles: cfg.particles,
            frames: processed,
            tracking: estimate.tracking.all(),
            losses: tracker.losses(),
            frame: last,
        };
        if let Ok(body) = serde_json::to_vec(&status) {
            let _ = status_pub.put(body).wait();
        }
    }
    Ok(())
}

fn percentiles(samples: &VecDeque<f64>, last: f64) -> Latency {
    let [p50, p99] = ww_model::stats::quantiles(samples.iter().copied(), [0.5, 0.99]);
    Latency { last, p50, p99 }
}
