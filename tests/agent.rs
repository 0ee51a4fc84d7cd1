//! The router and a camera agent as real processes over loopback Zenoh: frames in, features,
//! previews and status out, scoring and plugin queries, bad input, overload, a router restart.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::time::{Duration, Instant};

use glam::DVec3;
use support::{Router, TempDir, start_agent};
use ww_model::config::Booth;
use ww_model::quadric::Ellipsoid;
use ww_model::wire::{
    FeatureFrame, FrameSelector, PixelFormat, RawFrame, ScoreError, ScoreMode, ScoreReply, ScoreRequest, WireEllipsoid,
    now_us,
};
use ww_sim::{Sim, SimScratch};
use zenoh::Wait;
use zenoh::query::{ConsolidationMode, QueryTarget};

const TIMEOUT: Duration = Duration::from_secs(30);

fn booth() -> Booth {
    Booth::load(&support::root().join("config/booth.toml")).unwrap()
}

/// Renders frames of the gestures scenario for one camera.
struct Frames {
    sim: Sim,
    cam: usize,
    scratch: SimScratch,
}

impl Frames {
    fn new(camera: &str) -> Self {
        let b = booth();
        let sim = Sim::load(&b, &support::root().join("config/scenarios/gestures.toml")).unwrap();
        let cam = sim.camera_index(camera, &b).unwrap();
        Self { sim, cam, scratch: SimScratch::default() }
    }

    fn raw(&mut self, index: u64) -> RawFrame {
        let (w, h) = self.sim.frame_size(self.cam);
        let mut rgb = vec![0; w * h * 3];
        self.sim.render(self.cam, index, true, &mut self.scratch, &mut rgb);
        RawFrame::new(index, now_us(), w as u32, h as u32, PixelFormat::Rgb8, rgb)
    }
}

fn status_until(
    sub: &zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    what: &str,
    ok: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let deadline = Instant::now() + TIMEOUT;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let s = sub.recv_timeout(left).unwrap().unwrap_or_else(|| panic!("no status with {what} within {TIMEOUT:?}"));
        let v: serde_json::Value = serde_json::from_slice(&s.payload().to_bytes()).unwrap();
        if ok(&v) {
            return v;
        }
    }
}

fn score(session: &zenoh::Session, req: &ScoreRequest) -> ScoreReply {
    let replies =
        session.get("ww/cam/left/score").payload(req.encode()).timeout(Duration::from_secs(10)).wait().unwrap();
    let reply = replies.recv_timeout(TIMEOUT).unwrap().expect("the agent answers");
    let sample = reply.result().expect("an ok reply");
    ScoreReply::decode(&sample.payload().to_bytes()).unwrap()
}

#[test]
fn router_serves_rest_and_the_websocket() {
    let router = Router::start();
    let body = http_get(router.rest_port, "/ww/anything");
    assert!(body.starts_with("HTTP/1.1 200") && body.ends_with("[]"), "{body}");
    std::net::TcpStream::connect(("127.0.0.1", router.ws_port)).expect("the websocket port listens");
}

fn http_get(port: u16, path: &str) -> String {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(TIMEOUT)).unwrap();
    write!(s, "GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n").unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    out
}

#[test]
fn agent_processes_frames_publishes_features_and_scores_particles() {
    let router = Router::start();
    let _agent = start_agent(&router, "left", &["--plugin", "plugins/dist/motion-edge.wasm"]);
    let session = router.client();
    let status = session.declare_subscriber("ww/cam/left/status").wait().unwrap();
    let feature = session.declare_subscriber("ww/cam/left/feature").wait().unwrap();
    let preview = session.declare_subscriber("ww/cam/left/preview").wait().unwrap();
    let mut frames = Frames::new("left");
    // Publish until the agent has processed frame 88 (its subscription may take a moment); the
    // arms rise fastest around frame 90. `k` is then the frame the status says it holds, not the
    // last one published (that may still be in the plugin).
    let mut published = 84;
    let deadline = Instant::now() + TIMEOUT;
    let k = loop {
        session.put("ww/cam/left/raw", frames.raw(published).encode()).wait().unwrap();
        if let Ok(Some(s)) = status.recv_timeout(Duration::from_millis(500)) {
            let v: serde_json::Value = serde_json::from_slice(&s.payload().to_bytes()).unwrap();
            if let Some(held) = v["frame"].as_u64().filter(|&f| f >= 88) {
                assert_eq!(v["plugin"]["name"], "motion-edge");
                assert_eq!(v["camera"], "left");
                break held;
            }
        }
        assert!(Instant::now() < deadline, "the agent did not process frames");
        published += 1;
    };
    let f = FeatureFrame::decode(&feature.recv_timeout(TIMEOUT).unwrap().unwrap().payload().to_bytes()).unwrap();
    // Features come at the booth's working size (the undistorted view), not the camera's.
    let view = booth().file.undistorted;
    assert_eq!((f.width, f.height), (view.width_px, view.height_px));
    assert!(f.width >= 160 && f.height >= 120, "{}x{}", f.width, f.height);
    let p = preview.recv_timeout(TIMEOUT).unwrap().unwrap();
    assert!(p.payload().to_bytes().starts_with(b"\x89PNG"), "previews are PNG");

    // Score the truth's left forearm against the same part moved 25 cm away.
    let truth = frames.sim.truth(k).joints_mm;
    let along = |a: DVec3, b: DVec3| Ellipsoid {
        centre_mm: (a + b) * 0.5,
        semi_axes_mm: DVec3::new(0.5 * (b - a).length(), 35.0, 35.0),
        rotation: glam::DQuat::from_rotation_arc(DVec3::X, (b - a).normalize()),
    };
    let right_part = along(truth.left_elbow, truth.left_palm);
    let wrong_part = Ellipsoid { centre_mm: right_part.centre_mm + DVec3::new(0.0, 250.0, 0.0), ..right_part };
    let req = ScoreRequest::new(
        7,
        FrameSelector::Index(k),
        ScoreMode::Parts,
        1,
        vec![(&right_part).into(), (&wrong_part).into()],
    );
    let reply = score(&session, &req);
    assert_eq!((reply.request_id, reply.camera.as_str()), (7, "left"));
    let s = reply.result.unwrap();
    assert_eq!(s.frame_index, k);
    assert_eq!(s.parts.len(), 2);
    let ratio = |c: &ww_model::wire::PartCounts| f64::from(c.boundary_matched) / f64::from(c.boundary.max(1));
    assert!(s.parts[0].projected && s.parts[0].boundary > 20, "{:?}", s.parts[0]);
    assert!(ratio(&s.parts[0]) > ratio(&s.parts[1]) + 0.1, "the true forearm matches edges better: {:?}", s.parts);

    // Errors are replies, not silence.
    let missing = score(
        &session,
        &ScoreRequest::new(8, FrameSelector::Index(1), ScoreMode::Parts, 1, vec![(&right_part).into()]),
    );
    assert!(matches!(missing.result, Err(ScoreError::FrameNotAvailable { requested: 1, .. })), "{missing:?}");
    let replies =
        session.get("ww/cam/left/score").payload(vec![1u8, 2, 3]).timeout(Duration::from_secs(10)).wait().unwrap();
    let garbage =
        ScoreReply::decode(&replies.recv_timeout(TIMEOUT).unwrap().unwrap().result().unwrap().payload().to_bytes())
            .unwrap();
    assert!(matches!(garbage.result, Err(ScoreError::Malformed { .. })), "{garbage:?}");
    let whole = vec![WireEllipsoid::from(&right_part); 6];
    let body = score(&session, &ScoreRequest::new(9, FrameSelector::Latest, ScoreMode::WholeBody, 6, whole));
    assert_eq!(body.result.unwrap().bodies.len(), 1);

    // Shared parts (an arm round's head and shoulders) are sent once and get no counts; each
    // particle's own parts and its union count as if the particle carried them.
    let (right, wrong) = (WireEllipsoid::from(&right_part), WireEllipsoid::from(&wrong_part));
    let carried = vec![wrong, right, right, wrong, wrong, wrong];
    let full = score(&session, &ScoreRequest::new(10, FrameSelector::Index(k), ScoreMode::WholeBody, 3, carried))
        .result
        .unwrap();
    let shared =
        ScoreRequest::new(11, FrameSelector::Index(k), ScoreMode::WholeBody, 2, vec![right, right, wrong, wrong])
            .with_shared(vec![wrong]);
    let shared = score(&session, &shared).result.unwrap();
    assert_eq!(shared.parts_per_particle, 2);
    assert_eq!(shared.parts, [&full.parts[1..3], &full.parts[4..6]].concat());
    assert_eq!(shared.bodies, full.bodies);
    assert!(full.bodies[0].union_feature > 0, "{:?}", full.bodies);
}

#[test]
fn too_many_particles_are_refused_by_the_configured_limit() {
    let dir = TempDir::new("agent-limit");
    let text = std::fs::read_to_string(support::root().join("config/booth.toml"))
        .unwrap()
        .replace("max_particles = 20000", "max_particles = 3");
    let booth_path = dir.0.join("booth.toml");
    std::fs::write(&booth_path, text).unwrap();
    let router = Router::start();
    let _agent = start_agent(&router, "left", &["--booth", booth_path.to_str().unwrap()]);
    let session = router.client();
    let status = session.declare_subscriber("ww/cam/left/status").wait().unwrap();
    let mut frames = Frames::new("left");
    let deadline = Instant::now() + TIMEOUT;
    let mut k = 0;
    loop {
        session.put("ww/cam/left/raw", frames.raw(k).encode()).wait().unwrap();
        if let Ok(Some(s)) = status.recv_timeout(Duration::from_millis(500)) {
            let v: serde_json::Value = serde_json::from_slice(&s.payload().to_bytes()).unwrap();
            if v["frame"].as_u64().is_some() {
                break;
            }
        }
        assert!(Instant::now() < deadline);
        k += 1;
    }
    let e = Ellipsoid {
        centre_mm: DVec3::new(0.0, 1400.0, 1000.0),
        semi_axes_mm: DVec3::splat(50.0),
        rotation: glam::DQuat::IDENTITY,
    };
    let reply =
        score(&session, &ScoreRequest::new(1, FrameSelector::Latest, ScoreMode::Parts, 1, vec![(&e).into(); 4]));
    assert_eq!(reply.result, Err(ScoreError::TooManyParticles { got: 4, limit: 3 }));
}

#[test]
fn plugin_query_reports_and_hot_swaps_refusing_broken_plugins() {
    let router = Router::start();
    let _agent = start_agent(&router, "left", &["--plugin", "plugins/dist/motion-edge.wasm"]);
    let session = router.client();
    // "ready" means the agent declared its queryables, not that the router has passed them on:
    // a query sent before that ends at once with no reply. The liveliness token, declared after
    // them on the same link, says they have arrived.
    let alive = session.liveliness().declare_subscriber("ww/alive/cam/left").history(true).wait().unwrap();
    alive.recv_timeout(TIMEOUT).unwrap().expect("the agent's liveliness token");
    let ask = |payload: Option<Vec<u8>>| -> serde_json::Value {
        let mut get = session
            .get("ww/cam/left/plugin")
            .timeout(Duration::from_secs(20))
            .target(QueryTarget::All)
            .consolidation(ConsolidationMode::None);
        if let Some(p) = payload {
            get = get.payload(p);
        }
        let replies = get.wait().unwrap();
        let r = replies.recv_timeout(TIMEOUT).unwrap().expect("the agent answers");
        serde_json::from_slice(&r.result().unwrap().payload().to_bytes()).unwrap()
    };
    let info = ask(None);
    assert_eq!((info["ok"].as_bool(), info["name"].as_str()), (Some(true), Some("motion-edge")));
    let silhouette = std::fs::read(support::root().join("plugins/dist/silhouette.wasm")).unwrap();
    let swapped = ask(Some(silhouette));
    assert_eq!(swapped["ok"], true, "{swapped}");
    assert_eq!((swapped["name"].as_str(), swapped["previous"].as_str()), (Some("silhouette"), Some("motion-edge")));
    assert_eq!(ask(None)["name"], "silhouette");
    let refused = ask(Some(b"not a plugin".to_vec()));
    assert_eq!(refused["ok"], false);
    assert!(refused["error"].as_str().unwrap().contains("not a WebAssembly module"), "{refused}");
    assert_eq!(ask(None)["name"], "silhouette", "the running plugin is untouched");
}

#[test]
fn bad_frames_overload_and_a_router_restart_do_not_stop_the_agent() {
    let router = Router::start();
    let (port, rest, ws) = (router.port, router.rest_port, router.ws_port);
    let agent = start_agent(&router, "left", &[]);
    let session = router.client();
    let status = session.declare_subscriber("ww/cam/left/status").wait().unwrap();
    let mut frames = Frames::new("left");
    let good = frames.raw(10);
    let wrong_size = RawFrame::new(11, now_us(), 320, 240, PixelFormat::Rgb8, vec![0; 320 * 240 * 3]);
    let deadline = Instant::now() + TIMEOUT;
    loop {
        session.put("ww/cam/left/raw", wrong_size.encode()).wait().unwrap();
        session.put("ww/cam/left/raw", b"garbage".to_vec()).wait().unwrap();
        if let Ok(Some(s)) = status.recv_timeout(Duration::from_millis(300)) {
            let v: serde_json::Value = serde_json::from_slice(&s.payload().to_bytes()).unwrap();
            if v["frames_bad"].as_u64().is_some_and(|b| b >= 2) {
                break;
            }
        }
        assert!(Instant::now() < deadline, "bad frames must be counted");
    }
    // A burst of frames faster than the agent works: the oldest are dropped and counted.
    for i in 0..30 {
        let f = RawFrame { frame_index: 100 + i, ..good.clone() };
        session.put("ww/cam/left/raw", f.encode()).wait().unwrap();
    }
    let v = status_until(&status, "dropped frames", |v| {
        v["frames_dropped"].as_u64().is_some_and(|d| d > 0) && v["frame"].as_u64().is_some_and(|f| f >= 100)
    });
    assert!(v["last_error"].as_str().unwrap_or("").contains("raw frame") || v["frames_bad"].as_u64().unwrap() >= 2);

    // Restart the router on the same port: the agent comes back by itself.
    drop(session);
    drop(router);
    let router = Router::start_on(port, rest, ws);
    let session = router.client();
    let status = session.declare_subscriber("ww/cam/left/status").wait().unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut k = 500;
    loop {
        let f = RawFrame { frame_index: k, ..good.clone() };
        session.put("ww/cam/left/raw", f.encode()).wait().unwrap();
        if let Ok(Some(s)) = status.recv_timeout(Duration::from_millis(300)) {
            let v: serde_json::Value = serde_json::from_slice(&s.payload().to_bytes()).unwrap();
            if v["frame"].as_u64().is_some_and(|f| f >= 500) {
                break;
            }
        }
        assert!(Instant::now() < deadline, "the agent did not come back after the router restart");
        k += 1;
    }
    drop(agent);
}
