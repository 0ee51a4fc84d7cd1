//! `ww sim publish` as a separate process over loopback Zenoh: frames and truth arrive decoded,
//! and lockstep never runs ahead of a slow consumer.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use support::{Proc, free_port, listening_session};
use ww_model::wire::{PixelFormat, RawFrame};
use zenoh::Wait;

const TIMEOUT: Duration = Duration::from_secs(60);

#[test]
fn realtime_publishing_delivers_every_camera_and_the_truth() {
    let port = free_port();
    let session = listening_session(port);
    let raw = session.declare_subscriber("ww/cam/*/raw").wait().unwrap();
    let truth = session.declare_subscriber("ww/sim/truth").wait().unwrap();
    // A liveliness token makes the publisher wait for this consumer before frame 0.
    let _token = session.liveliness().declare_token("ww/alive/cam/test").wait().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let publisher = Proc::spawn(
        "sim",
        &[
            "sim",
            "publish",
            "--scenario",
            "config/scenarios/gestures.toml",
            "--frames",
            "6",
            "--wait-agents",
            "1",
            "--connect",
            &endpoint,
        ],
    );
    let mut frames: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    let deadline = Instant::now() + TIMEOUT;
    while frames.values().map(Vec::len).sum::<usize>() < 18 {
        let sample =
            raw.recv_timeout(deadline.saturating_duration_since(Instant::now())).unwrap().expect("raw frames arrive");
        let cam = sample.key_expr().as_str().split('/').nth(2).unwrap().to_owned();
        let f = RawFrame::decode(&sample.payload().to_bytes()).expect("a valid raw frame");
        assert_eq!((f.width, f.height, f.format), (640, 480, PixelFormat::Rgb8));
        assert!(f.capture_time_us > 1_700_000_000_000_000, "capture time is wall-clock microseconds");
        frames.entry(cam).or_default().push(f.frame_index);
    }
    assert_eq!(frames.keys().collect::<Vec<_>>(), ["ceiling", "left", "right"]);
    for (cam, idx) in &frames {
        assert!(idx.windows(2).all(|w| w[0] < w[1]), "{cam}: frame indices increase: {idx:?}");
    }
    let t = truth.recv_timeout(TIMEOUT).unwrap().expect("truth arrives");
    assert_eq!(t.encoding(), &zenoh::bytes::Encoding::APPLICATION_JSON);
    let v: serde_json::Value = serde_json::from_slice(&t.payload().to_bytes()).unwrap();
    assert!(v["joints_mm"]["left_palm"].as_array().unwrap().len() == 3, "{v}");
    // The empty booth comes first, and the truth carries the raw frames' index.
    assert!(v["frame"].as_u64().unwrap() >= ww_sim::EMPTY_BOOTH_FRAMES, "{v}");
    let (status, out) = publisher.wait_output(TIMEOUT);
    assert!(status.success());
    assert!(out.contains("published 6 frames"), "{out}");
}

#[test]
fn lockstep_waits_for_a_slow_tracker() {
    let port = free_port();
    let session = listening_session(port);
    let raw = session.declare_subscriber("ww/cam/*/raw").wait().unwrap();
    let _token = session.liveliness().declare_token("ww/alive/tracker").wait().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let publisher = Proc::spawn(
        "sim",
        &[
            "sim",
            "publish",
            "--scenario",
            "config/scenarios/gestures.toml",
            "--lockstep",
            "--frames",
            "5",
            "--empty-frames",
            "0",
            "--wait-tracker",
            "--connect",
            &endpoint,
        ],
    );
    let mut seen: BTreeMap<u64, usize> = BTreeMap::new();
    let mut acked: Option<u64> = None;
    let deadline = Instant::now() + TIMEOUT;
    while acked != Some(4) {
        let sample =
            raw.recv_timeout(deadline.saturating_duration_since(Instant::now())).unwrap().expect("frames arrive");
        let f = RawFrame::decode(&sample.payload().to_bytes()).unwrap();
        // Never a frame beyond the one after the last acknowledged.
        let allowed = acked.map_or(0, |a| a + 1);
        assert!(f.frame_index <= allowed, "frame {} arrived before frame {allowed} was acknowledged", f.frame_index);
        let n = seen.entry(f.frame_index).or_default();
        *n += 1;
        if *n == 3 {
            if f.frame_index == 2 {
                // A slow frame: a publisher that did not wait would send frame 3 meanwhile.
                std::thread::sleep(Duration::from_millis(400));
                assert!(raw.try_recv().unwrap().is_none(), "nothing may arrive while frame 2 is being processed");
            }
            let ack = serde_json::json!({ "frame": f.frame_index }).to_string();
            session.put("ww/hands", ack).wait().unwrap();
            acked = Some(f.frame_index);
        }
    }
    let (status, out) = publisher.wait_output(TIMEOUT);
    assert!(status.success());
    assert!(out.contains("published 5 frames") && out.contains(", 0 lockstep stalls"), "{out}");
}
