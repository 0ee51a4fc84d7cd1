//! `examples/python/hands.py` with the real `eclipse-zenoh` 1.10.2 from PyPI against a running
//! `ww demo`: an app in another language gets the hands. The package is installed into a
//! virtual environment in the temp folder on first use (pip needs the registry then).

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use support::{Proc, free_port};

/// A Python with eclipse-zenoh 1.10.2, made once.
fn python() -> PathBuf {
    let venv = std::env::temp_dir().join("ww-test-python-zenoh-1.10.2");
    let py = venv.join("bin/python3");
    let has = |py: &PathBuf| Command::new(py).args(["-c", "import zenoh"]).status().is_ok_and(|s| s.success());
    if !has(&py) {
        let made = Command::new("python3").args(["-m", "venv"]).arg(&venv).status().unwrap();
        assert!(made.success(), "python3 -m venv failed (Debian: apt install python3-venv)");
        let pip =
            Command::new(&py).args(["-m", "pip", "install", "--quiet", "eclipse-zenoh==1.10.2"]).status().unwrap();
        assert!(pip.success(), "pip install eclipse-zenoh==1.10.2 failed");
    }
    assert!(has(&py));
    py
}

#[test]
fn the_python_example_prints_hands_from_a_running_demo() {
    let py = python();
    let port = free_port();
    let (rest, ws) = (format!("127.0.0.1:{}", free_port()), format!("127.0.0.1:{}", free_port()));
    let port_s = port.to_string();
    let demo = Proc::spawn(
        "demo",
        &["demo", "--seconds", "120", "--particles", "250", "--port", &port_s, "--rest", &rest, "--websocket", &ws],
    );
    demo.wait_stderr("demo: publishing", Duration::from_secs(120));
    let out = Command::new(py)
        .arg(support::root().join("examples/python/hands.py"))
        .args(["--connect", &format!("tcp/127.0.0.1:{port}"), "--count", "20"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 20, "{text}");
    let mut last_frame = None;
    for line in &lines {
        // frame K tracking B left x y z right x y z
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!((f[0], f[2], f[4], f[8]), ("frame", "tracking", "left", "right"), "{line}");
        let frame: u64 = f[1].parse().unwrap();
        assert!(last_frame.is_none_or(|l| frame > l), "frames increase: {line}");
        last_frame = Some(frame);
        for v in f[5..8].iter().chain(&f[9..12]) {
            let v: f64 = v.parse().unwrap();
            assert!(v.abs() < 3.0, "a position in metres inside the booth: {line}");
        }
    }
}
