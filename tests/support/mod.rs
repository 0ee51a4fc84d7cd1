//! Shared helpers of the end-to-end tests: `ww` child processes that die with the test, free
//! loopback ports, a Zenoh test session, waiting on events under a timeout.

#![allow(dead_code, clippy::unwrap_used)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use zenoh::Wait;

/// The repository root (scenario and booth paths are relative to it).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A `ww` child process, killed when dropped; its stderr lines are collected.
pub struct Proc {
    pub child: Child,
    pub stderr: mpsc::Receiver<String>,
    pub name: String,
}

impl Proc {
    /// Starts `ww args...` from the repository root.
    pub fn spawn(name: &str, args: &[&str]) -> Self {
        Self::spawn_in(None, name, args)
    }

    /// Starts `ww args...` from the repository root, in network namespace `netns` if given
    /// (`ip netns exec`, which execs `ww`: killing the child kills `ww`).
    pub fn spawn_in(netns: Option<&str>, name: &str, args: &[&str]) -> Self {
        let ww = env!("CARGO_BIN_EXE_ww");
        let mut command = match netns {
            Some(ns) => {
                let mut c = Command::new("ip");
                c.args(["netns", "exec", ns, ww]);
                c
            }
            None => Command::new(ww),
        };
        let mut child = command
            .args(args)
            .current_dir(root())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("ww starts");
        let (tx, rx) = mpsc::channel();
        let err = child.stderr.take().expect("piped stderr");
        let label = name.to_owned();
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                if std::env::var_os("WW_TEST_VERBOSE").is_some() {
                    eprintln!("[{label}] {line}");
                }
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Self { child, stderr: rx, name: name.to_owned() }
    }

    /// Waits for the process to exit by itself, then returns its stdout.
    pub fn wait_output(mut self, timeout: Duration) -> (std::process::ExitStatus, String) {
        let status = exit_within(&mut self.child, timeout)
            .unwrap_or_else(|| panic!("{} did not exit within {timeout:?}", self.name));
        let mut out = String::new();
        if let Some(mut o) = self.child.stdout.take() {
            std::io::Read::read_to_string(&mut o, &mut out).ok();
        }
        (status, out)
    }

    /// Whether it is still running.
    pub fn alive(&mut self) -> bool {
        self.child.try_wait().ok().flatten().is_none()
    }

    /// Waits for a stderr line containing `needle`.
    pub fn wait_stderr(&self, needle: &str, timeout: Duration) -> String {
        self.try_wait_stderr(needle, timeout).unwrap_or_else(|why| panic!("{why}"))
    }

    /// Waits for a stderr line containing `needle`; else says why not: the time ran out, or
    /// the process closed its stderr (exited) first, with its last lines.
    pub fn try_wait_stderr(&self, needle: &str, timeout: Duration) -> Result<String, String> {
        let deadline = Instant::now() + timeout;
        let mut seen: Vec<String> = Vec::new();
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.stderr.recv_timeout(left) {
                Ok(line) if line.contains(needle) => return Ok(line),
                Ok(line) => seen.push(line),
                Err(e) => {
                    let why = match e {
                        mpsc::RecvTimeoutError::Timeout => format!("within {timeout:?}"),
                        mpsc::RecvTimeoutError::Disconnected => "before it closed its stderr".to_owned(),
                    };
                    let last = seen[seen.len().saturating_sub(5)..].join("\n  ");
                    return Err(format!(
                        "{}: no stderr line with {needle:?} {why}; its last lines:\n  {last}",
                        self.name
                    ));
                }
            }
        }
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The child's exit status once it exits, or None after `timeout` (std has no timed wait, so
/// this polls every 20 ms).
pub fn exit_within(child: &mut Child, timeout: Duration) -> Option<std::process::ExitStatus> {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("try_wait") {
            return Some(status);
        }
        if start.elapsed() > timeout {
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A free TCP port on 127.0.0.1 (bound and released; the caller binds it next).
pub fn free_port() -> u16 {
    let [port] = free_ports();
    port
}

/// `N` different free loopback ports: all held until all are chosen, so none comes twice.
pub fn free_ports<const N: usize>() -> [u16; N] {
    let held: [std::net::TcpListener; N] =
        std::array::from_fn(|_| std::net::TcpListener::bind("127.0.0.1:0").expect("bind"));
    held.map(|l| l.local_addr().expect("addr").port())
}

/// A test session listening on `port` (peers and clients connect to it as to a router).
pub fn listening_session(port: u16) -> zenoh::Session {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", r#""peer""#).unwrap();
    c.insert_json5("listen/endpoints", &format!(r#"["tcp/127.0.0.1:{port}"]"#)).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    zenoh::open(c).wait().expect("test session opens")
}

/// A scratch folder removed when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(label: &str) -> Self {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let p = std::env::temp_dir().join(format!("ww-test-{label}-{}-{nanos}", std::process::id()));
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A router on free loopback ports.
pub struct Router {
    pub proc: Proc,
    pub port: u16,
    pub rest_port: u16,
    pub ws_port: u16,
}

impl Router {
    /// Starts `ww router` and waits until it listens. Free ports can be taken by another test
    /// between their choice and the router's bind, so a router that exits before it is ready
    /// is started again on new ones.
    pub fn start() -> Self {
        let mut why = String::new();
        for _ in 0..3 {
            let [port, rest_port, ws_port] = free_ports();
            match Self::try_start_on(port, rest_port, ws_port) {
                Ok(router) => return router,
                Err(e) => why = e,
            }
        }
        panic!("{why}")
    }

    /// Starts `ww router` on the given ports.
    pub fn start_on(port: u16, rest_port: u16, ws_port: u16) -> Self {
        Self::try_start_on(port, rest_port, ws_port).unwrap_or_else(|why| panic!("{why}"))
    }

    fn try_start_on(port: u16, rest_port: u16, ws_port: u16) -> Result<Self, String> {
        let listen = format!("tcp/127.0.0.1:{port}");
        let rest = format!("127.0.0.1:{rest_port}");
        let ws = format!("127.0.0.1:{ws_port}");
        let proc = Proc::spawn("router", &["router", "--listen", &listen, "--rest", &rest, "--websocket", &ws]);
        proc.try_wait_stderr("router: ready", Duration::from_secs(30))?;
        Ok(Self { proc, port, rest_port, ws_port })
    }

    /// Its endpoint.
    pub fn endpoint(&self) -> String {
        format!("tcp/127.0.0.1:{}", self.port)
    }

    /// A client session of the test through this router.
    pub fn client(&self) -> zenoh::Session {
        client_of(&self.endpoint())
    }
}

/// The shipped secure router (`config/zenoh/router-secure.json5`, docs/security.md) listening
/// on `endpoint`, its REST and websocket on free loopback ports, with `extra` arguments (the
/// TLS files); waits until it is ready.
pub fn secure_router(endpoint: &str, extra: &[&str]) -> Proc {
    let (rest, ws) = (format!("127.0.0.1:{}", free_port()), format!("127.0.0.1:{}", free_port()));
    let mut args =
        vec!["router", "--config", "config/zenoh/router-secure.json5", "--listen", endpoint, "--rest", &rest];
    args.extend_from_slice(&["--websocket", &ws]);
    args.extend_from_slice(extra);
    let proc = Proc::spawn("router", &args);
    proc.wait_stderr("router: ready", Duration::from_secs(60));
    proc
}

/// A client session of the test through the router at `endpoint`.
pub fn client_of(endpoint: &str) -> zenoh::Session {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", r#""client""#).unwrap();
    c.insert_json5("connect/endpoints", &format!(r#"["{endpoint}"]"#)).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    zenoh::open(c).wait().expect("test client connects")
}

/// Starts `ww agent --camera CAMERA` through `router` and waits until it is ready.
pub fn start_agent(router: &Router, camera: &str, extra: &[&str]) -> Proc {
    let endpoint = router.endpoint();
    let mut args = vec!["agent", "--camera", camera, "--connect", endpoint.as_str()];
    args.extend_from_slice(extra);
    let proc = Proc::spawn(&format!("agent-{camera}"), &args);
    proc.wait_stderr(&format!("agent {camera}: ready"), Duration::from_secs(30));
    proc
}

/// The shipped booth with a longer round deadline (a loaded 2-core machine), written to `dir`.
pub fn booth_with_longer_deadline(dir: &TempDir) -> String {
    let text = std::fs::read_to_string(root().join("config/booth.toml"))
        .unwrap()
        .replace("round_deadline_ms = 100", "round_deadline_ms = 200");
    let path = dir.0.join("booth.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

/// `ww sim publish` of gestures in lockstep through `endpoint`, once three agents and the
/// tracker are there; `extra` adds arguments (`--repeat`, `--booth FILE`, ...).
pub fn lockstep_sim(netns: Option<&str>, endpoint: &str, extra: &[&str]) -> Proc {
    let mut args = vec![
        "sim",
        "publish",
        "--scenario",
        "gestures",
        "--lockstep",
        "--wait-agents",
        "3",
        "--wait-tracker",
        "--connect",
        endpoint,
    ];
    args.extend_from_slice(extra);
    Proc::spawn_in(netns, "sim", &args)
}
