//! Several hosts on one machine: the router, the camera PC (three agents and the synthetic
//! booth) and the tracker PC each in their own network namespace, joined by veth links. The
//! tracker's link is cut for longer than Zenoh's lease and restored: tracking resumes, and
//! every process is still running. Needs root (ip netns); CI runs as root.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::process::Command;
use std::time::{Duration, Instant};

use support::{Proc, client_of, lockstep_sim};
use zenoh::Wait;

const TIMEOUT: Duration = Duration::from_secs(90);

fn ip(args: &[&str]) {
    let out = Command::new("ip").args(args).output().expect("ip (iproute2) runs");
    assert!(out.status.success(), "ip {}: {}", args.join(" "), String::from_utf8_lossy(&out.stderr));
}

/// Namespaces `{tag}-router`, `{tag}-cams`, `{tag}-tracker`, linked to the router's by veth
/// pairs (10.77.1.0/24 cams, 10.77.2.0/24 tracker), and the test's own link to the router
/// (10.77.3.0/24). Removed when dropped, with every link in them.
struct Hosts {
    tag: String,
}

impl Hosts {
    fn new() -> Self {
        let tag = format!("ww{}", std::process::id() % 100_000);
        let hosts = Self { tag };
        let r = hosts.ns("router");
        for n in ["router", "cams", "tracker"] {
            ip(&["netns", "add", &hosts.ns(n)]);
            ip(&["-n", &hosts.ns(n), "link", "set", "lo", "up"]);
        }
        for (subnet, there) in [(1, Some(hosts.ns("cams"))), (2, Some(hosts.ns("tracker"))), (3, None)] {
            let (a, b) = (format!("{}r{subnet}", hosts.tag), format!("{}h{subnet}", hosts.tag));
            ip(&["link", "add", &a, "type", "veth", "peer", "name", &b]);
            ip(&["link", "set", &a, "netns", &r]);
            ip(&["-n", &r, "addr", "add", &format!("10.77.{subnet}.1/24"), "dev", &a]);
            ip(&["-n", &r, "link", "set", &a, "up"]);
            match &there {
                Some(ns) => {
                    ip(&["link", "set", &b, "netns", ns]);
                    ip(&["-n", ns, "addr", "add", &format!("10.77.{subnet}.2/24"), "dev", &b]);
                    ip(&["-n", ns, "link", "set", &b, "up"]);
                }
                None => {
                    ip(&["addr", "add", &format!("10.77.{subnet}.2/24"), "dev", &b]);
                    ip(&["link", "set", &b, "up"]);
                }
            }
        }
        hosts
    }

    fn ns(&self, n: &str) -> String {
        format!("{}-{n}", self.tag)
    }

    /// The router's end of the tracker's link.
    fn tracker_link(&self) -> String {
        format!("{}r2", self.tag)
    }
}

impl Drop for Hosts {
    fn drop(&mut self) {
        for n in ["router", "cams", "tracker"] {
            let _ = Command::new("ip").args(["netns", "del", &self.ns(n)]).status();
        }
        let _ = Command::new("ip").args(["link", "del", &format!("{}h3", self.tag)]).status();
    }
}

type Sub = zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

/// The next tracked `ww/hands` within `timeout`; the frame.
fn tracked(hands: &Sub, timeout: Duration) -> Option<u64> {
    let deadline = Instant::now() + timeout;
    loop {
        let s = hands.recv_timeout(deadline.saturating_duration_since(Instant::now())).ok()??;
        let v: serde_json::Value = serde_json::from_slice(&s.payload().to_bytes()).unwrap();
        if v["tracking"] == true {
            return v["frame"].as_u64();
        }
    }
}

#[test]
fn a_cut_link_to_the_tracker_pc_heals_and_tracking_resumes() {
    let hosts = Hosts::new();
    let (r, cams, tr) = (hosts.ns("router"), hosts.ns("cams"), hosts.ns("tracker"));
    let router = Proc::spawn_in(
        Some(&r),
        "router",
        &["router", "--listen", "tcp/0.0.0.0:7447", "--rest", "127.0.0.1:8000", "--websocket", "127.0.0.1:10000"],
    );
    router.wait_stderr("router: ready", TIMEOUT);
    let at_cams = "tcp/10.77.1.1:7447";
    let mut procs = Vec::new();
    for cam in ["left", "right", "ceiling"] {
        let p = Proc::spawn_in(Some(&cams), cam, &["agent", "--camera", cam, "--connect", at_cams]);
        p.wait_stderr(&format!("agent {cam}: ready"), TIMEOUT);
        procs.push(p);
    }
    let tracker =
        Proc::spawn_in(Some(&tr), "tracker", &["tracker", "--particles", "250", "--connect", "tcp/10.77.2.1:7447"]);
    tracker.wait_stderr("tracker: ready", TIMEOUT);
    procs.push(tracker);
    procs.push(lockstep_sim(Some(&cams), at_cams, &["--repeat"]));

    let session = client_of("tcp/10.77.3.1:7447");
    let hands = session.declare_subscriber("ww/hands").wait().unwrap();
    let before = tracked(&hands, TIMEOUT).expect("tracking across three hosts");
    println!("tracking across namespaces, frame {before}");

    // Cut for 12 s, past Zenoh's 10 s lease: the sessions over it are closed, not just stalled.
    let link = hosts.tracker_link();
    ip(&["-n", &r, "link", "set", &link, "down"]);
    let cut = Instant::now();
    // What was already past the link arrives at once; then nothing may, until it is back.
    while hands.recv_timeout(Duration::from_millis(500)).ok().flatten().is_some() {}
    let quiet = tracked(&hands, Duration::from_secs(12).saturating_sub(cut.elapsed()));
    ip(&["-n", &r, "link", "set", &link, "up"]);
    let restored = Instant::now();
    let after = tracked(&hands, TIMEOUT).expect("tracking resumes after the link is back");
    let took = restored.elapsed();
    println!("link down {:?}; tracking again {took:?} after it came back, frame {after}", restored - cut);
    assert_eq!(quiet, None, "hands kept coming through a cut link");
    assert!(after > before, "frames moved on: {before} -> {after}");
    assert!(took < Duration::from_secs(20), "tracking took {took:?} to resume");
    for p in procs.iter_mut() {
        assert!(p.alive(), "{} survived the cut", p.name);
    }
    drop(router);
}
