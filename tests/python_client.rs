//! `examples/python/hands.py` with the real `eclipse-zenoh` 1.10.2 from PyPI against a running
//! `ww demo`: an app in another language gets the hands. The package is installed into a
//! virtual environment in the temp folder on first use (pip needs the registry then).

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use support::{Proc, free_port};

/// A Python with eclipse-zenoh 1.10.2, made once. The tests of this file run on parallel
/// threads: on a new machine both made the environment at once, and one failed.
fn python() -> PathBuf {
    static PYTHON: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PYTHON.get_or_init(make_python).clone()
}

fn make_python() -> PathBuf {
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

/// The example through the shipped secure router (docs/security.md): with the app user's
/// credentials it prints what the tracker user publishes; a wrong password, or none, ends it at
/// once with exit code 2 and the reason.
#[test]
fn the_python_example_logs_in_to_the_secure_router() {
    use zenoh::Wait;

    let py = python();
    let hands_py = support::root().join("examples/python/hands.py");
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let router = support::secure_router(&endpoint, &[]);

    for (creds, why) in
        [(&["--user", "app", "--password", "wrong"][..], "check --user"), (&[][..], "does it want --user")]
    {
        let out = Command::new(&py).arg(&hands_py).args(["--connect", &endpoint]).args(creds).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{creds:?}: {err}");
        assert!(err.contains("cannot reach the router") && err.contains(why), "{creds:?}: {err}");
    }

    // The tracker's user publishes hands until the app has printed three.
    let mut c = zenoh::Config::from_file(support::root().join("config/zenoh/secure/tracker.json5")).unwrap();
    c.insert_json5("connect/endpoints", &format!(r#"["{endpoint}"]"#)).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    let tracker = zenoh::open(c).wait().unwrap();
    let mut app = Command::new(&py)
        .arg(&hands_py)
        .args(["--connect", &endpoint, "--user", "app", "--count", "3"])
        .env("WW_PASSWORD", "example-app-password")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Its lines as they come: a message put before its subscription reached the router is
    // lost, so the tracker puts again whenever no line came for a tracker's frame time.
    let stdout = app.stdout.take().unwrap();
    let (tx, lines) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufRead::lines(std::io::BufReader::new(stdout)).map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    let mut printed = Vec::new();
    for frame in 1u64.. {
        assert!(std::time::Instant::now() < deadline, "the app printed {printed:?} in 60 s");
        let msg = format!(
            r#"{{"version":1,"frame":{frame},"tracking":true,"left":{{"position_m":[-0.3,1.2,0.8]}},"right":{{"position_m":[0.3,1.2,0.8]}}}}"#
        );
        tracker.put("ww/hands", msg).wait().unwrap();
        match lines.recv_timeout(Duration::from_millis(30)) {
            Ok(line) => printed.push(line),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
        }
        if printed.len() == 3 {
            break;
        }
    }
    // Anything more it prints before it exits (it stops after three, so nothing).
    while let Ok(line) = lines.recv_timeout(Duration::from_secs(30)) {
        printed.push(line);
    }
    let out = app.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(printed.len(), 3, "{printed:?}");
    assert!(printed.iter().all(|l| l.ends_with("left -0.300 +1.200 +0.800 right +0.300 +1.200 +0.800")), "{printed:?}");
    drop(router);
}
