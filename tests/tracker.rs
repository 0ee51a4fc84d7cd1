//! The whole pipeline as real processes over loopback Zenoh: router, three camera agents, the
//! synthetic booth in lockstep and `ww tracker`. The tracker finds the person by itself and
//! publishes hands near the truth; with an agent killed it goes on with two cameras and says
//! which one is missing; a restarted agent is used again.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use support::{Proc, Router, TempDir, start_agent};
use zenoh::Wait;

const TIMEOUT: Duration = Duration::from_secs(60);

/// The shipped booth (500 particles a part) with a longer round deadline, for a loaded machine.
fn small_booth(dir: &TempDir) -> String {
    let text = std::fs::read_to_string(support::root().join("config/booth.toml"))
        .unwrap()
        .replace("round_deadline_ms = 100", "round_deadline_ms = 200");
    let path = dir.0.join("booth.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

type Sub = zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

fn json(s: &zenoh::sample::Sample) -> serde_json::Value {
    serde_json::from_slice(&s.payload().to_bytes()).unwrap()
}

/// Hand errors (m, the worse hand) by frame, from `ww/hands` against `ww/sim/truth`.
#[derive(Default)]
struct Errors {
    truth: BTreeMap<u64, [[f64; 3]; 2]>,
    hands: BTreeMap<u64, [[f64; 3]; 2]>,
}

impl Errors {
    fn drain(&mut self, truth: &Sub, hands: &Sub) {
        let p = |v: &serde_json::Value| -> [f64; 3] { [0, 1, 2].map(|i| v[i].as_f64().unwrap()) };
        while let Ok(Some(s)) = truth.try_recv() {
            let v = json(&s);
            let j = &v["joints_mm"];
            let mm = |a: [f64; 3]| a.map(|x| x / 1000.0);
            self.truth.insert(v["frame"].as_u64().unwrap(), [mm(p(&j["left_palm"])), mm(p(&j["right_palm"]))]);
        }
        while let Ok(Some(s)) = hands.try_recv() {
            let v = json(&s);
            self.hands.insert(v["frame"].as_u64().unwrap(), [p(&v["left"]["raw_m"]), p(&v["right"]["raw_m"])]);
        }
    }

    /// The median over frames in `range` of the worse hand's error, m.
    fn median(&self, range: std::ops::Range<u64>) -> (f64, usize) {
        let dist =
            |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        let by_frame: Vec<(u64, f64)> = self
            .hands
            .range(range)
            .filter_map(|(f, h)| self.truth.get(f).map(|t| (*f, dist(h[0], t[0]).max(dist(h[1], t[1])))))
            .collect();
        // Shown on failure (cargo test prints a failing test's output).
        println!(
            "hand error by frame (m): {:?}",
            by_frame.iter().step_by(5).map(|(f, e)| (f, (e * 100.0).round() / 100.0)).collect::<Vec<_>>()
        );
        let mut e: Vec<f64> = by_frame.iter().map(|(_, e)| *e).collect();
        e.sort_by(f64::total_cmp);
        (e.get(e.len() / 2).copied().unwrap_or(f64::INFINITY), e.len())
    }
}

/// Waits for a tracker status that satisfies `ok`, collecting errors meanwhile.
fn status_until(
    status: &Sub,
    errors: &mut Errors,
    truth: &Sub,
    hands: &Sub,
    what: &str,
    ok: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let deadline = Instant::now() + TIMEOUT * 3;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let s = status.recv_timeout(left).unwrap().unwrap_or_else(|| panic!("no tracker status with {what} in time"));
        errors.drain(truth, hands);
        let v = json(&s);
        if std::env::var_os("WW_TEST_VERBOSE").is_some() {
            eprintln!(
                "status {} in use {} missing {} tracking {}",
                v["frame"], v["cameras_in_use"], v["cameras_missing"], v["tracking"]
            );
        }
        if ok(&v) {
            return v;
        }
    }
}

fn in_use(v: &serde_json::Value) -> Vec<String> {
    v["cameras_in_use"].as_array().unwrap().iter().map(|c| c.as_str().unwrap().to_owned()).collect()
}

#[test]
fn tracker_finds_the_person_degrades_without_a_camera_and_takes_it_back() {
    let dir = TempDir::new("tracker");
    let booth = small_booth(&dir);
    let router = Router::start();
    let endpoint = router.endpoint();
    let agent = |cam: &str| start_agent(&router, cam, &["--booth", &booth]);
    let (_left, mut right, _ceiling) = (agent("left"), agent("right"), agent("ceiling"));
    let session = router.client();
    let status = session.declare_subscriber("ww/tracker/status").wait().unwrap();
    let truth = session.declare_subscriber("ww/sim/truth").wait().unwrap();
    let hands = session.declare_subscriber("ww/hands").wait().unwrap();
    let head = session.declare_subscriber("ww/head").wait().unwrap();
    let tracker = Proc::spawn("tracker", &["tracker", "--booth", &booth, "--connect", &endpoint]);
    tracker.wait_stderr("tracker: ready", TIMEOUT);
    let _sim = Proc::spawn(
        "sim",
        &[
            "sim",
            "publish",
            "--scenario",
            "gestures",
            "--lockstep",
            "--wait-agents",
            "3",
            "--wait-tracker",
            "--booth",
            &booth,
            "--connect",
            &endpoint,
        ],
    );
    let mut errors = Errors::default();

    // All three cameras: found without a calibration pose, hands near the truth.
    let v = status_until(&status, &mut errors, &truth, &hands, "frame 150", |v| {
        v["frame"].as_u64().is_some_and(|f| f >= 150)
    });
    assert_eq!(in_use(&v), ["ceiling", "left", "right"], "{v}");
    assert_eq!(v["scheme"], "decomposed");
    let (median, n) = errors.median(60..151);
    assert!(n > 60, "hands and truth matched for {n} frames");
    assert!(median < 0.10, "median hand error {median:.3} m with three cameras");
    let mut newest_head = None;
    while let Ok(Some(s)) = head.try_recv() {
        newest_head = Some(json(&s));
    }
    let h = newest_head.expect("ww/head is published");
    assert!(h["tracking"].as_bool().unwrap() && (h["position_m"][1].as_f64().unwrap() - 1.64).abs() < 0.1, "{h}");

    // One camera gone: reported missing, tracking goes on with the other two.
    right.child.kill().unwrap();
    right.child.wait().unwrap();
    let v = status_until(&status, &mut errors, &truth, &hands, "right missing", |v| {
        v["cameras_missing"].as_array().is_some_and(|m| m.iter().any(|c| c["camera"] == "right"))
            || (in_use(v).len() == 2 && !in_use(v).contains(&"right".to_owned()))
    });
    let gone_at = v["frame"].as_u64().unwrap();
    let v = status_until(&status, &mut errors, &truth, &hands, "90 frames on two cameras", |v| {
        v["frame"].as_u64().is_some_and(|f| f >= gone_at + 90)
    });
    assert_eq!(in_use(&v), ["ceiling", "left"], "{v}");
    let (median, n) = errors.median(gone_at + 10..gone_at + 91);
    assert!(n > 40, "hands and truth matched for {n} frames on two cameras");
    assert!(median < 0.15, "median hand error {median:.3} m with two cameras");

    // Back: the restarted agent answers again and is in use.
    right = agent("right");
    let v = status_until(&status, &mut errors, &truth, &hands, "right back in use", |v| {
        in_use(v).contains(&"right".to_owned())
    });
    assert_eq!(in_use(&v).len(), 3, "{v}");
    drop(right);
}
