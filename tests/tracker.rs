//! The whole pipeline as real processes over loopback Zenoh: router, three camera agents, the
//! synthetic booth in lockstep and `ww tracker`. The tracker finds the person by itself and
//! publishes hands near the truth; with an agent killed it goes on with two cameras and says
//! which one is missing; a restarted agent is used again.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use support::{Proc, Router, TempDir, booth_with_longer_deadline, lockstep_sim, start_agent};
use zenoh::Wait;

const TIMEOUT: Duration = Duration::from_secs(60);

type Sub = zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

fn json(s: &zenoh::sample::Sample) -> serde_json::Value {
    serde_json::from_slice(&s.payload().to_bytes()).unwrap()
}

/// Hand and head positions by frame (m), from `ww/hands` and `ww/head` against `ww/sim/truth`.
#[derive(Default)]
struct Errors {
    truth: BTreeMap<u64, [[f64; 3]; 3]>,
    estimate: BTreeMap<u64, [Option<[f64; 3]>; 3]>,
    newest_head: Option<serde_json::Value>,
}

/// Which errors a median is taken over.
#[derive(Clone, Copy)]
enum Over {
    /// The worse hand's error, a value a frame.
    WorseHand,
    /// Both hands' errors, two values a frame.
    BothHands,
    /// The head's error.
    Head,
}

impl Errors {
    fn drain(&mut self, truth: &Sub, hands: &Sub, head: &Sub) {
        let p = |v: &serde_json::Value| -> [f64; 3] { [0, 1, 2].map(|i| v[i].as_f64().unwrap()) };
        while let Ok(Some(s)) = truth.try_recv() {
            let v = json(&s);
            let j = &v["joints_mm"];
            let mm = |a: [f64; 3]| a.map(|x| x / 1000.0);
            self.truth.insert(
                v["frame"].as_u64().unwrap(),
                [mm(p(&j["left_palm"])), mm(p(&j["right_palm"])), mm(p(&j["head"]))],
            );
        }
        while let Ok(Some(s)) = hands.try_recv() {
            let v = json(&s);
            let e = self.estimate.entry(v["frame"].as_u64().unwrap()).or_default();
            e[0] = Some(p(&v["left"]["raw_m"]));
            e[1] = Some(p(&v["right"]["raw_m"]));
        }
        while let Ok(Some(s)) = head.try_recv() {
            let v = json(&s);
            self.estimate.entry(v["frame"].as_u64().unwrap()).or_default()[2] = Some(p(&v["raw_m"]));
            self.newest_head = Some(v);
        }
    }

    /// The median over frames in `range` of the errors `over` names, m, and how many there were.
    fn median(&self, range: std::ops::Range<u64>, over: Over) -> (f64, usize) {
        let dist =
            |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        let by_frame: Vec<(u64, Vec<f64>)> = self
            .estimate
            .range(range)
            .filter_map(|(f, est)| {
                let t = self.truth.get(f)?;
                let err = |i: usize| est[i].map(|e| dist(e, t[i]));
                let errors = match over {
                    Over::WorseHand => vec![err(0)?.max(err(1)?)],
                    Over::BothHands => vec![err(0)?, err(1)?],
                    Over::Head => vec![err(2)?],
                };
                Some((*f, errors))
            })
            .collect();
        // Shown on failure (cargo test prints a failing test's output).
        let round = |e: &Vec<f64>| e.iter().map(|e| (e * 100.0).round() / 100.0).collect::<Vec<_>>();
        println!(
            "errors by frame (m): {:?}",
            by_frame.iter().step_by(5).map(|(f, e)| (f, round(e))).collect::<Vec<_>>()
        );
        let mut e: Vec<f64> = by_frame.into_iter().flat_map(|(_, e)| e).collect();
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
    head: &Sub,
    what: &str,
    ok: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let deadline = Instant::now() + TIMEOUT * 3;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let s = status.recv_timeout(left).unwrap().unwrap_or_else(|| panic!("no tracker status with {what} in time"));
        errors.drain(truth, hands, head);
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
    let booth = booth_with_longer_deadline(&dir);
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
    let _sim = lockstep_sim(None, &endpoint, &["--booth", &booth]);
    let mut errors = Errors::default();

    // All three cameras: found without a calibration pose, hands near the truth.
    let v = status_until(&status, &mut errors, &truth, &hands, &head, "frame 150", |v| {
        v["frame"].as_u64().is_some_and(|f| f >= 150)
    });
    assert_eq!(in_use(&v), ["ceiling", "left", "right"], "{v}");
    assert_eq!(v["scheme"], "decomposed");
    let (median, n) = errors.median(60..151, Over::WorseHand);
    assert!(n > 60, "hands and truth matched for {n} frames");
    assert!(median < 0.10, "median hand error {median:.3} m with three cameras");
    let (median, _) = errors.median(60..151, Over::Head);
    assert!(median < 0.05, "median head error {median:.3} m with three cameras");
    let h = errors.newest_head.as_ref().expect("ww/head is published");
    assert!(h["tracking"].as_bool().unwrap(), "{h}");

    // One camera gone: reported missing, tracking goes on with the other two.
    right.child.kill().unwrap();
    let killed = Instant::now();
    right.child.wait().unwrap();
    let v = status_until(&status, &mut errors, &truth, &hands, &head, "right missing", |v| {
        v["cameras_missing"].as_array().is_some_and(|m| m.iter().any(|c| c["camera"] == "right"))
            || (in_use(v).len() == 2 && !in_use(v).contains(&"right".to_owned()))
    });
    let noticed = killed.elapsed();
    println!("on two cameras {noticed:?} after the kill: {v}");
    assert!(noticed < Duration::from_secs(1), "the tracker went on without the killed agent only after {noticed:?}");
    let gone_at = v["frame"].as_u64().unwrap();
    let v = status_until(&status, &mut errors, &truth, &hands, &head, "90 frames on two cameras", |v| {
        v["frame"].as_u64().is_some_and(|f| f >= gone_at + 90)
    });
    assert_eq!(in_use(&v), ["ceiling", "left"], "{v}");
    // Two views leave an arm's pose ambiguous at times (docs/tracker.md, "Working resolution"):
    // the head must stay on the truth, and the hands, pooled, near it.
    let window = gone_at + 10..gone_at + 91;
    let (median, n) = errors.median(window.clone(), Over::Head);
    assert!(n > 40, "head and truth matched for {n} frames on two cameras");
    assert!(median < 0.05, "median head error {median:.3} m with two cameras");
    let (median, _) = errors.median(window, Over::BothHands);
    assert!(median < 0.15, "median hand error {median:.3} m (both hands) with two cameras");

    // Back: the restarted agent answers again and is in use.
    right = agent("right");
    let v = status_until(&status, &mut errors, &truth, &hands, &head, "right back in use", |v| {
        in_use(v).contains(&"right".to_owned())
    });
    assert_eq!(in_use(&v).len(), 3, "{v}");
    drop(right);
}
