//! Fault injection with real processes over loopback Zenoh (issue 8, docs/reliability.md): an
//! agent that answers garbage, then too late; the router killed and restarted under a running
//! booth; plugins that spin, hot-swapped into a running agent. Nothing panics, nothing hangs.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};
use std::time::{Duration, Instant};

use support::{Proc, Router, TempDir, booth_with_longer_deadline, client_of, lockstep_sim, start_agent};
use zenoh::Wait;
use zenoh::query::{ConsolidationMode, QueryTarget};

const TIMEOUT: Duration = Duration::from_secs(60);
type Sub = zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

fn json(s: &zenoh::sample::Sample) -> serde_json::Value {
    serde_json::from_slice(&s.payload().to_bytes()).unwrap()
}

/// The next message on `sub` that satisfies `ok`, within `timeout`.
fn until(sub: &Sub, what: &str, timeout: Duration, ok: impl Fn(&serde_json::Value) -> bool) -> serde_json::Value {
    let deadline = Instant::now() + timeout;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let s = sub.recv_timeout(left).unwrap().unwrap_or_else(|| panic!("no message with {what} within {timeout:?}"));
        let v = json(&s);
        if ok(&v) {
            return v;
        }
    }
}

fn missing_reason(status: &serde_json::Value, camera: &str) -> Option<String> {
    status["cameras_missing"].as_array()?.iter().find(|m| m["camera"] == camera)?["reason"].as_str().map(str::to_owned)
}

fn in_use(status: &serde_json::Value) -> Vec<String> {
    status["cameras_in_use"].as_array().unwrap().iter().map(|c| c.as_str().unwrap().to_owned()).collect()
}

const GARBAGE: u8 = 0;
const SLOW: u8 = 1;

/// A camera agent of the test's own making for `right`: alive, reporting the frames it sees,
/// answering score queries with garbage or after the tracker's deadline.
struct FakeAgent {
    mode: Arc<AtomicU8>,
    _token: zenoh::liveliness::LivelinessToken,
    _queryable: zenoh::query::Queryable<()>,
    _frames: zenoh::pubsub::Subscriber<()>,
}

impl FakeAgent {
    fn start(session: &zenoh::Session, late_by: Duration) -> Self {
        let mode = Arc::new(AtomicU8::new(GARBAGE));
        let m = mode.clone();
        let queryable = session
            .declare_queryable("ww/cam/right/score")
            .callback(move |q| {
                if m.load(Ordering::Relaxed) == GARBAGE {
                    let _ = q.reply("ww/cam/right/score", b"\xff\xfegarbage".to_vec()).wait();
                } else {
                    // The injected fault: an answer that comes after the round is over.
                    std::thread::spawn(move || {
                        std::thread::sleep(late_by);
                        let _ = q.reply("ww/cam/right/score", b"late".to_vec()).wait();
                    });
                }
            })
            .wait()
            .unwrap();
        let s = session.clone();
        let frames = session
            .declare_subscriber("ww/cam/right/raw")
            .callback(move |sample| {
                if let Ok(f) = ww_model::wire::RawFrame::decode(&sample.payload().to_bytes()) {
                    let status = serde_json::json!({"frame": f.frame_index, "capture_time_us": f.capture_time_us});
                    let _ = s.put("ww/cam/right/status", status.to_string()).wait();
                }
            })
            .wait()
            .unwrap();
        let token = session.liveliness().declare_token("ww/alive/cam/right").wait().unwrap();
        Self { mode, _token: token, _queryable: queryable, _frames: frames }
    }
}

#[test]
fn an_agent_answering_garbage_then_too_late_is_left_out_and_the_tracker_goes_on() {
    let dir = TempDir::new("faults-agent");
    let booth = booth_with_longer_deadline(&dir);
    let router = Router::start();
    let endpoint = router.endpoint();
    let _left = start_agent(&router, "left", &["--booth", &booth]);
    let _ceiling = start_agent(&router, "ceiling", &["--booth", &booth]);
    let session = router.client();
    let fake = FakeAgent::start(&session, Duration::from_millis(600));
    let status = session.declare_subscriber("ww/tracker/status").wait().unwrap();
    let mut tracker = Proc::spawn("tracker", &["tracker", "--booth", &booth, "--connect", &endpoint]);
    tracker.wait_stderr("tracker: ready", TIMEOUT);
    let _sim = lockstep_sim(None, &endpoint, &["--repeat", "--booth", &booth]);

    // Garbage: reported as unreadable, the other two cameras carry on, frame after frame.
    let v = until(&status, "right unreadable", TIMEOUT, |v| {
        missing_reason(v, "right").is_some_and(|r| r.starts_with("unreadable reply"))
    });
    println!("garbage: {}", missing_reason(&v, "right").unwrap());
    let from = v["frame"].as_u64().unwrap();
    let v = until(&status, "20 more frames", TIMEOUT, |v| v["frame"].as_u64().is_some_and(|f| f >= from + 20));
    assert_eq!(in_use(&v), ["ceiling", "left"], "{v}");

    // Too late: left out at the deadline, no stall: each frame costs at most its rounds' deadlines.
    fake.mode.store(SLOW, Ordering::Relaxed);
    let v = until(&status, "right too late", TIMEOUT, |v| {
        missing_reason(v, "right").is_some_and(|r| r.starts_with("no answer within"))
    });
    println!("late: {}", missing_reason(&v, "right").unwrap());
    let (from, start) = (v["frame"].as_u64().unwrap(), Instant::now());
    let v = until(&status, "20 more frames", TIMEOUT, |v| v["frame"].as_u64().is_some_and(|f| f >= from + 20));
    let per_frame = start.elapsed() / 20;
    println!("20 frames with a late agent: {per_frame:?} a frame");
    assert_eq!(in_use(&v), ["ceiling", "left"], "{v}");
    // Three rounds of 200 ms deadlines, plus the work: well under two seconds a frame.
    assert!(per_frame < Duration::from_secs(2), "{per_frame:?} a frame: the late agent stalls the tracker");

    // Gone: no longer asked, nothing missing.
    drop(fake);
    let v =
        until(&status, "no camera missing", TIMEOUT, |v| v["cameras_missing"].as_array().is_some_and(Vec::is_empty));
    assert_eq!(in_use(&v), ["ceiling", "left"], "{v}");
    assert!(tracker.alive(), "the tracker is still running");
}

#[test]
fn after_a_router_restart_every_node_reconnects_and_tracking_resumes_within_5_s() {
    let dir = TempDir::new("faults-router");
    let booth = booth_with_longer_deadline(&dir);
    let router = Router::start();
    let (port, rest, ws) = (router.port, router.rest_port, router.ws_port);
    let endpoint = router.endpoint();
    let mut agents: Vec<Proc> =
        ["left", "right", "ceiling"].iter().map(|c| start_agent(&router, c, &["--booth", &booth])).collect();
    let mut tracker = Proc::spawn("tracker", &["tracker", "--booth", &booth, "--connect", &endpoint]);
    tracker.wait_stderr("tracker: ready", TIMEOUT);
    let mut sim = lockstep_sim(None, &endpoint, &["--repeat", "--booth", &booth]);
    let session = router.client();
    let hands = session.declare_subscriber("ww/hands").wait().unwrap();
    let before = until(&hands, "tracked hands", TIMEOUT * 2, |v| v["tracking"] == true);
    println!("tracking before the restart at frame {}", before["frame"]);

    drop(hands);
    drop(session);
    drop(router); // killed
    let router = Router::start_on(port, rest, ws);
    let back = Instant::now();
    let session = client_of(&router.endpoint());
    let hands = session.declare_subscriber("ww/hands").wait().unwrap();
    let after = until(&hands, "tracked hands after the restart", Duration::from_secs(30), |v| v["tracking"] == true);
    let took = back.elapsed();
    println!("tracking again {took:?} after the router was back, frame {}", after["frame"]);
    assert!(took < Duration::from_secs(5), "tracking resumed only after {took:?}");
    for p in agents.iter_mut().chain([&mut tracker, &mut sim]) {
        assert!(p.alive(), "{} survived the router's restart", p.name);
    }
}

#[test]
fn a_plugin_that_spins_is_stopped_at_the_deadline_and_the_previous_one_runs_on() {
    let router = Router::start();
    let agent = start_agent(&router, "left", &["--plugin", "plugins/dist/motion-edge.wasm"]);
    let session = router.client();
    let status = session.declare_subscriber("ww/cam/left/status").wait().unwrap();
    let _sim = Proc::spawn(
        "sim",
        &["sim", "publish", "--scenario", "gestures", "--realtime", "--repeat", "--connect", &router.endpoint()],
    );
    let swap = |wasm: Vec<u8>| -> serde_json::Value {
        let replies = session
            .get("ww/cam/left/plugin")
            .payload(wasm)
            .timeout(Duration::from_secs(20))
            .target(QueryTarget::All)
            .consolidation(ConsolidationMode::None)
            .wait()
            .unwrap();
        let r = replies.recv_timeout(TIMEOUT).unwrap().expect("the agent answers");
        serde_json::from_slice(&r.result().unwrap().payload().to_bytes()).unwrap()
    };
    until(&status, "frames processed", TIMEOUT, |v| v["frames_processed"].as_u64().is_some_and(|n| n > 0));

    // Spins from its first frame: the swap's trial frame is stopped at the deadline, refused.
    let always = wat::parse_str(
        std::fs::read_to_string(support::root().join("tests/data/spins-on-third-frame.wat"))
            .unwrap()
            .replace("(i32.const 3)", "(i32.const 1)"),
    )
    .unwrap();
    let start = Instant::now();
    let refused = swap(always);
    println!("swap of a plugin that always spins: {refused} in {:?}", start.elapsed());
    assert_eq!(refused["ok"], false, "{refused}");
    assert!(start.elapsed() < Duration::from_secs(10), "the refusal took {:?}", start.elapsed());
    let v = until(&status, "frames after the refusal", TIMEOUT, |v| v["plugin"]["name"] == "motion-edge");
    let n = v["frames_processed"].as_u64().unwrap();
    until(&status, "more frames", TIMEOUT, |v| v["frames_processed"].as_u64().is_some_and(|m| m > n + 5));

    // Spins on its third frame: accepted, stopped at that frame's deadline, motion-edge back.
    let later = wat::parse_file(support::root().join("tests/data/spins-on-third-frame.wat")).unwrap();
    let accepted = swap(later);
    assert_eq!((accepted["ok"].as_bool(), accepted["name"].as_str()), (Some(true), Some("spinner")), "{accepted}");
    let v = until(&status, "motion-edge back", TIMEOUT, |v| {
        v["plugin"]["name"] == "motion-edge" && v["plugin"]["faults"].as_u64().is_some_and(|f| f >= 1)
    });
    println!("after the spin: {}", v["last_error"]);
    assert!(v["last_error"].as_str().unwrap().contains("spinner stopped"), "{v}");
    let n = v["frames_processed"].as_u64().unwrap();
    until(&status, "frames after the revert", TIMEOUT, |v| v["frames_processed"].as_u64().is_some_and(|m| m > n + 5));
    drop(agent);
}
