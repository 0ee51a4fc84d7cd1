//! The web viewer in a real browser: `ww demo --viewer` runs the whole booth and the viewer;
//! Debian's chromium, driven by playwright-core (tests/viewer/check.mjs), loads the page, sees
//! the hands update and the feature images arrive, switches a camera's plugin from the page and
//! writes a screenshot. The switch is then checked at the agent itself, over Zenoh.
//! tests/viewer/setup.sh installs chromium and playwright-core when they are missing.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::process::{Command, Stdio};
use std::time::Duration;

use support::{Proc, client_of, free_port};
use zenoh::Wait;

const CAMERA: &str = "left";
const PLUGIN: &str = "hough-lines";

#[test]
fn the_viewer_shows_the_booth_live_and_switches_a_plugin_in_chromium() {
    let setup = Command::new(support::root().join("tests/viewer/setup.sh")).status().unwrap();
    assert!(setup.success(), "tests/viewer/setup.sh failed (chromium from apt, playwright-core from npm)");

    let port = free_port();
    let (rest, ws, viewer) = (free_port(), free_port(), free_port());
    let (port_s, rest_s, ws_s, viewer_s) =
        (port.to_string(), format!("127.0.0.1:{rest}"), format!("127.0.0.1:{ws}"), format!("127.0.0.1:{viewer}"));
    let demo = Proc::spawn(
        "demo",
        &[
            "demo",
            "--seconds",
            "300",
            "--particles",
            "250",
            "--port",
            &port_s,
            "--rest",
            &rest_s,
            "--websocket",
            &ws_s,
            "--viewer",
            &viewer_s,
        ],
    );
    demo.wait_stderr(&format!("demo: viewer on http://{viewer_s}"), Duration::from_secs(120));
    // The booth renders its frames ahead first (some 15 s here, more on a busy machine).
    demo.wait_stderr("demo: publishing", Duration::from_secs(180));

    let screenshot = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer.png");
    let _ = std::fs::remove_file(&screenshot);
    let mut node = Command::new("node")
        .arg(support::root().join("tests/viewer/check.mjs"))
        .args([&format!("http://{viewer_s}"), screenshot.to_str().unwrap(), CAMERA, PLUGIN])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("node starts (Debian: apt install nodejs npm)");
    let Some(status) = support::exit_within(&mut node, Duration::from_secs(180)) else {
        let _ = node.kill();
        panic!("the browser check did not finish within 180 s");
    };
    let out = node.wait_with_output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    println!("{stdout}");
    assert!(status.success(), "the browser check failed:\n{stdout}\n{stderr}");
    for step in ["page loaded", "hands update", "feature images arrive", "plugin switch", "screenshot"] {
        assert!(stdout.contains(&format!("viewer check: {step}")), "no {step:?} step:\n{stdout}");
    }

    let png = std::fs::read(&screenshot).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 20_000, "screenshot {} bytes", png.len());
    println!("screenshot: {}", screenshot.display());

    // The switch made from the page is what the agent runs now.
    let session = client_of(&format!("tcp/127.0.0.1:{port}"));
    let replies = session.get(format!("ww/cam/{CAMERA}/plugin")).timeout(Duration::from_secs(10)).wait().unwrap();
    let reply = replies.recv_timeout(Duration::from_secs(10)).unwrap().expect("the agent answers");
    let info: serde_json::Value = serde_json::from_slice(&reply.result().unwrap().payload().to_bytes()).unwrap();
    assert_eq!(info["name"], PLUGIN, "{info}");
    drop(demo);
}
