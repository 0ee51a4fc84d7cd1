//! The shipped secure deployment (config/zenoh/router-secure.json5 and secure/*.json5): the
//! whole booth runs through it with every node logged in; an app gets the hands but its own
//! publications, score queries and plugin swaps go nowhere; a wrong password or none is refused;
//! an admin may swap a plugin. The TLS variant (make-test-certs.sh, --tls-cert/--tls-key,
//! --tls-ca) carries the same traffic encrypted.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::time::{Duration, Instant};

use support::{Proc, TempDir, free_port};
use zenoh::Wait;
use zenoh::query::{ConsolidationMode, QueryTarget};

const TIMEOUT: Duration = Duration::from_secs(60);

/// A session of the test as `role` (secure/ROLE.json5) through the router at `endpoint`.
fn login(role: &str, endpoint: &str, tls_ca: Option<&str>) -> zenoh::Result<zenoh::Session> {
    let mut c = zenoh::Config::from_file(support::root().join(format!("config/zenoh/secure/{role}.json5"))).unwrap();
    c.insert_json5("connect/endpoints", &format!(r#"["{endpoint}"]"#)).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    if let Some(ca) = tls_ca {
        c.insert_json5("transport/link/tls/root_ca_certificate", &format!("{ca:?}")).unwrap();
    }
    zenoh::open(c).wait()
}

fn as_user(user: &str, password: &str, endpoint: &str) -> zenoh::Result<zenoh::Session> {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", r#""client""#).unwrap();
    c.insert_json5("connect/endpoints", &format!(r#"["{endpoint}"]"#)).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    if !user.is_empty() {
        c.insert_json5("transport/auth/usrpwd/user", &format!("{user:?}")).unwrap();
        c.insert_json5("transport/auth/usrpwd/password", &format!("{password:?}")).unwrap();
    }
    zenoh::open(c).wait()
}

/// Starts a node with its role's credentials; the ready line proves it logged in.
fn node(name: &str, role: &str, endpoint: &str, args: &[&str], ready: &str, tls_ca: Option<&str>) -> Proc {
    let file = format!("config/zenoh/secure/{role}.json5");
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--zenoh-config", &file, "--connect", endpoint]);
    if let Some(ca) = tls_ca {
        all.extend(["--tls-ca", ca]);
    }
    let p = Proc::spawn(name, &all);
    if !ready.is_empty() {
        p.wait_stderr(ready, TIMEOUT);
    }
    p
}

/// The booth's processes, logged in: three agents, the tracker, the synthetic booth in lockstep.
fn booth(endpoint: &str, tls_ca: Option<&str>) -> Vec<Proc> {
    let mut procs = Vec::new();
    for cam in ["left", "right", "ceiling"] {
        let ready = format!("agent {cam}: ready");
        procs.push(node(cam, &format!("agent-{cam}"), endpoint, &["agent", "--camera", cam], &ready, tls_ca));
    }
    procs.push(node("tracker", "tracker", endpoint, &["tracker", "--particles", "250"], "tracker: ready", tls_ca));
    let sim =
        ["sim", "publish", "--scenario", "gestures", "--lockstep", "--wait-agents", "3", "--wait-tracker", "--repeat"];
    procs.push(node("sim", "camera", endpoint, &sim, "", tls_ca));
    procs
}

fn json(s: &zenoh::sample::Sample) -> serde_json::Value {
    serde_json::from_slice(&s.payload().to_bytes()).unwrap()
}

/// Replies to a query (none within the timeout is an empty list).
fn ask(session: &zenoh::Session, key: &str, payload: Option<Vec<u8>>) -> Vec<serde_json::Value> {
    let mut get = session
        .get(key)
        .timeout(Duration::from_secs(15))
        .target(QueryTarget::All)
        .consolidation(ConsolidationMode::None);
    if let Some(p) = payload {
        get = get.payload(p);
    }
    let replies = get.wait().unwrap();
    let mut out = Vec::new();
    while let Ok(r) = replies.recv() {
        if let Ok(sample) = r.result() {
            out.push(serde_json::from_slice(&sample.payload().to_bytes()).unwrap_or(serde_json::Value::Null));
        }
    }
    out
}

/// Every `ww/hands` message on `sub` until `n` of them were tracked.
fn hands_until_tracked(
    sub: &zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    n: usize,
) -> Vec<serde_json::Value> {
    let deadline = Instant::now() + TIMEOUT * 2;
    let mut out: Vec<serde_json::Value> = Vec::new();
    while out.iter().filter(|v| v["tracking"].as_bool() == Some(true)).count() < n {
        let s = sub
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
            .unwrap()
            .unwrap_or_else(|| panic!("only {} ww/hands messages in time", out.len()));
        out.push(json(&s));
    }
    out
}

#[test]
fn the_secure_router_runs_the_booth_and_lets_nobody_else_in() {
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let router = support::secure_router(&endpoint, &[]);

    // Refused at the door: a wrong password, an unknown user, no credentials.
    for (user, password) in [("app", "wrong"), ("nobody", "example-app-password"), ("", "")] {
        assert!(as_user(user, password, &endpoint).is_err(), "{user:?} with {password:?} must be refused");
    }

    let _booth = booth(&endpoint, None);
    let app = login("app", &endpoint, None).expect("the app logs in");
    let hands = app.declare_subscriber("ww/hands").wait().unwrap();
    let first = hands_until_tracked(&hands, 5);
    println!("app receives tracked hands, frame {}", first.last().unwrap()["frame"]);

    // An app's publication on ww/hands is dropped by the router: the app's subscriber would see
    // it locally, so another session watches.
    let admin = login("admin", &endpoint, None).expect("the admin logs in");
    let watch = admin.declare_subscriber("ww/hands").wait().unwrap();
    let forged = br#"{"version":1,"frame":999999999,"forged":true}"#;
    for _ in 0..5 {
        app.put("ww/hands", forged.to_vec()).wait().unwrap();
    }
    let seen = hands_until_tracked(&watch, 20);
    assert!(seen.iter().all(|v| v["forged"].is_null()), "a forged ww/hands got through");
    // Garbage raw frames from the app never reach the agent (its bad-frame count stays 0).
    for _ in 0..5 {
        app.put("ww/cam/left/raw", b"garbage".to_vec()).wait().unwrap();
    }
    let status = admin.declare_subscriber("ww/cam/left/status").wait().unwrap();
    for _ in 0..2 {
        let s = status.recv_timeout(TIMEOUT).unwrap().expect("agent status reaches the admin");
        assert_eq!(json(&s)["frames_bad"], 0, "the app's garbage frame reached the agent: {}", json(&s));
    }

    // Queries an app may not make get no answer: scores, the plugin, a plugin swap.
    assert!(ask(&app, "ww/cam/*/score", Some(b"x".to_vec())).is_empty(), "an app's score query was answered");
    assert!(ask(&app, "ww/cam/left/plugin", None).is_empty(), "an app's plugin query was answered");
    let wasm = std::fs::read(support::root().join("plugins/dist/hough-lines.wasm")).unwrap();
    assert!(ask(&app, "ww/cam/left/plugin", Some(wasm.clone())).is_empty(), "an app swapped a plugin");
    let info = ask(&admin, "ww/cam/left/plugin", None);
    assert_eq!(info.len(), 1, "{info:?}");
    let running = info[0]["name"].as_str().unwrap().to_owned();
    assert_ne!(running, "hough-lines", "the app's swap must not have taken effect");

    // The admin may swap it.
    let swapped = ask(&admin, "ww/cam/left/plugin", Some(wasm));
    assert_eq!(
        (swapped[0]["ok"].as_bool(), swapped[0]["name"].as_str()),
        (Some(true), Some("hough-lines")),
        "{swapped:?}"
    );
    assert_eq!(ask(&admin, "ww/cam/left/plugin", None)[0]["name"], "hough-lines");
    drop(router);
}

#[test]
fn the_tls_variant_carries_the_booth_and_refuses_an_unknown_ca() {
    let dir = TempDir::new("tls");
    let certs = dir.0.join("certs");
    let made = std::process::Command::new(support::root().join("config/zenoh/make-test-certs.sh"))
        .arg(&certs)
        .status()
        .unwrap();
    assert!(made.success(), "make-test-certs.sh failed");
    let path = |f: &str| certs.join(f).to_str().unwrap().to_owned();
    let endpoint = format!("tls/127.0.0.1:{}", free_port());
    let (cert, key, ca) = (path("server.pem"), path("server-key.pem"), path("ca.pem"));
    let router = support::secure_router(&endpoint, &["--tls-cert", &cert, "--tls-key", &key]);

    // A client that does not trust the router's CA cannot connect (it trusts another CA).
    let other = dir.0.join("other");
    let made = std::process::Command::new(support::root().join("config/zenoh/make-test-certs.sh"))
        .arg(&other)
        .status()
        .unwrap();
    assert!(made.success());
    let other_ca = other.join("ca.pem").to_str().unwrap().to_owned();
    assert!(login("app", &endpoint, Some(&other_ca)).is_err(), "a client trusting another CA connected");

    let _booth = booth(&endpoint, Some(&ca));
    let app = login("app", &endpoint, Some(&ca)).expect("the app logs in over TLS");
    let hands = app.declare_subscriber("ww/hands").wait().unwrap();
    let got = hands_until_tracked(&hands, 5);
    println!("tracked hands over TLS, frame {}", got.last().unwrap()["frame"]);
    drop(router);
}
