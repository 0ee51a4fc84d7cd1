//! `ww demo`: the whole booth on one machine. The router, the synthetic booth, three camera
//! agents and the tracker run as child processes of this binary over loopback Zenoh; this
//! process watches `ww/hands` against `ww/sim/truth`, prints a line a second and a summary.
//! Children stop when their standard input closes (`ww_net::STOP_ON_STDIN_EOF`), so none is
//! left behind however the demo ends.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitCode, Stdio};
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use serde_json::Value;
use zenoh::Wait;

use super::args::BoothArg;

/// `nice`, to start the synthetic booth at a lower priority.
const NICE: &str = "/usr/bin/nice";
/// The synthetic booth's niceness in the demo.
const SIM_NICE: &str = "10";

/// Demo arguments.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Stop after this many seconds (the scenario repeats); default: one pass of the scenario.
    #[arg(long)]
    seconds: Option<f64>,
    /// Particles per body part instead of the booth's.
    #[arg(long)]
    particles: Option<usize>,
    #[command(flatten)]
    booth_run: BoothRunArgs,
}

/// How the booth runs on this machine: shared by `ww demo` and `ww bench pipeline`.
#[derive(Debug, Clone, clap::Args)]
pub struct BoothRunArgs {
    /// Scenario: any scenario file, or a shipped name such as gestures.
    #[arg(long, default_value = "gestures", value_parser = super::args::scenario)]
    scenario: PathBuf,
    /// Pace the booth at the scenario's frame rate and skip the frames the machine cannot keep
    /// up with (default: each frame waits until the tracker has published the last, so every
    /// frame is tracked, slower than real time on a small machine).
    #[arg(long)]
    realtime: bool,
    /// The router's port on 127.0.0.1.
    #[arg(long, default_value_t = 7447)]
    port: u16,
    /// The router's REST address (server-sent events for browsers and curl).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1:8000")]
    rest: String,
    /// The router's websocket (remote-api) address.
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1:10000")]
    websocket: String,
    /// Lockstep: frames the booth publishes ahead of the tracker (1: one at a time, the lowest
    /// latency; 2: the booth and the agents prepare the next frame while the tracker works,
    /// more frames a second, each waiting longer).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=8))]
    in_flight: u64,
    /// Also serve the web viewer (`--viewer` alone: on 127.0.0.1:8080); open it in a browser.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8080")]
    viewer: Option<String>,
    /// Trace each booth frame while the pipeline runs, instead of rendering the frames ahead
    /// and replaying them (the cameras' simulation then takes CPU the agents and the tracker
    /// need; on real booth PCs each camera has its own hardware).
    #[arg(long)]
    live_render: bool,
    /// Show every child's log lines.
    #[arg(long)]
    verbose: bool,
    #[command(flatten)]
    booth: BoothArg,
}

/// Frames the booth renders ahead for a run of `seconds` (`None`: one pass of the scenario):
/// half again the scenario's rate, since a lockstep pipeline may run faster than real time;
/// frames past them are traced when due.
fn frames_ahead(scenario: &Path, seconds: Option<f64>) -> anyhow::Result<u64> {
    let scenario = ww_sim::Scenario::load(scenario)?;
    Ok(seconds.map_or(scenario.frame_count(), |s| (s * scenario.file.fps * 1.5).ceil() as u64))
}

/// A child `ww` process; its stdin is the stop pipe, its stderr lines arrive on a channel.
struct Node {
    name: String,
    child: Child,
    lines: mpsc::Receiver<String>,
    /// Its lines are printed as they come.
    verbose: bool,
}

impl Node {
    fn spawn(name: &str, args: &[&str], verbose: bool) -> anyhow::Result<Self> {
        Self::spawn_at(name, args, verbose, None)
    }

    /// The same at a lower priority (`nice`, when the system has it).
    fn spawn_at(name: &str, args: &[&str], verbose: bool, nice: Option<&str>) -> anyhow::Result<Self> {
        let exe = std::env::current_exe().context("cannot find the ww executable")?;
        let mut command = match nice.filter(|_| Path::new(NICE).exists()) {
            Some(n) => {
                let mut c = Command::new(NICE);
                c.args(["-n", n]).arg(exe);
                c
            }
            None => Command::new(exe),
        };
        let mut child = command
            .args(args)
            .env(ww_net::STOP_ON_STDIN_EOF, "1")
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("cannot start the {name}"))?;
        let (tx, lines) = mpsc::channel();
        let err = child.stderr.take().context("no stderr pipe")?;
        let label = name.to_owned();
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                if verbose {
                    eprintln!("[{label}] {line}");
                }
                let _ = tx.send(line);
            }
        });
        Ok(Self { name: name.to_owned(), child, lines, verbose })
    }

    /// Waits for a log line containing `needle`; the child's last lines explain a failure.
    fn wait_for(&mut self, needle: &str, timeout: Duration) -> anyhow::Result<()> {
        self.wait_showing(needle, None, &std::sync::atomic::AtomicBool::new(false), timeout)
    }

    /// [`Self::wait_for`], printing the lines that contain `show` (progress) meanwhile and
    /// giving up quietly once `stop` is set.
    fn wait_showing(
        &mut self,
        needle: &str,
        show: Option<&str>,
        stop: &std::sync::atomic::AtomicBool,
        timeout: Duration,
    ) -> anyhow::Result<()> {
        let deadline = Instant::now() + timeout;
        let mut last = Vec::new();
        loop {
            if stop.load(Ordering::Relaxed) {
                return Ok(());
            }
            // In slices, so a stop is seen within a tenth of a second.
            let slice = deadline.saturating_duration_since(Instant::now()).min(Duration::from_millis(100));
            match self.lines.recv_timeout(slice) {
                Ok(line) if line.contains(needle) => return Ok(()),
                Ok(line) => {
                    if show.is_some_and(|s| line.contains(s)) && !self.verbose {
                        eprintln!("demo: {line}");
                    }
                    last.push(line);
                }
                Err(mpsc::RecvTimeoutError::Timeout) if Instant::now() < deadline => {}
                Err(_) => {
                    let status = self.child.try_wait().ok().flatten();
                    let why = status.map_or_else(
                        || format!("did not get ready within {timeout:?}"),
                        |s| format!("exited ({s}) before it was ready"),
                    );
                    let tail = last.iter().rev().take(5).rev().cloned().collect::<Vec<_>>().join("\n  ");
                    bail!("the {} {why}; its last lines:\n  {tail}", self.name);
                }
            }
        }
    }

    fn exited(&mut self) -> bool {
        self.child.try_wait().ok().flatten().is_some()
    }

    /// Closes the stop pipe and waits a little; kills it if it does not stop.
    fn stop(&mut self) {
        drop(self.child.stdin.take());
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if self.exited() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// All children, stopped in reverse start order when dropped.
#[derive(Default)]
struct Nodes(Vec<Node>);

impl Drop for Nodes {
    fn drop(&mut self) {
        for n in self.0.iter_mut().rev() {
            n.stop();
        }
    }
}

fn palm(v: &Value) -> Option<[f64; 3]> {
    let a = v.as_array()?;
    Some([a.first()?.as_f64()?, a.get(1)?.as_f64()?, a.get(2)?.as_f64()?])
}

fn dist_cm(a: [f64; 3], b: [f64; 3]) -> f64 {
    100.0 * ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The newest hands: frame, both palms (m), their errors (cm) when the truth is known.
type LastHands = (u64, [[f64; 3]; 2], Option<[f64; 2]>);

/// What the demo has seen.
#[derive(Default)]
pub(crate) struct Watch {
    truth: BTreeMap<u64, [[f64; 3]; 2]>,
    pub(crate) errors_cm: Vec<f64>,
    /// Frames with truth tracked, and all frames with truth.
    pub(crate) tracking: (usize, usize),
    latency_ms: Vec<f64>,
    /// Capture to arrival of `ww/hands` here, per message with truth, ms.
    pub(crate) arrival_ms: Vec<f64>,
    /// When the first and the last `ww/hands` with truth arrived.
    tracked_span: Option<(Instant, Instant)>,
    last_status: Option<Value>,
    last_hands: Option<LastHands>,
    /// Hands that came before their frame's truth (the truth travels through the router, the
    /// hands can overtake it), by frame.
    pending: BTreeMap<u64, Hands>,
}

/// One `ww/hands` message as the demo scores it.
#[derive(Debug, Clone, Copy)]
struct Hands {
    palms_m: [[f64; 3]; 2],
    tracking: bool,
    /// Capture to arrival here, ms.
    arrival_ms: Option<f64>,
    arrived: Instant,
}

/// Hands kept waiting for their truth; older ones are dropped unscored (the empty booth's
/// frames before the person steps in have no truth).
const PENDING_HANDS: usize = 64;

impl Watch {
    /// Frames with truth a second, from the first to the last (start-up and shutdown left out).
    pub(crate) fn tracked_fps(&self) -> f64 {
        self.tracked_span.map_or(0.0, |(first, last)| {
            self.tracking.1.saturating_sub(1) as f64 / (last - first).as_secs_f64().max(1e-9)
        })
    }

    fn truth(&mut self, v: &Value) {
        let j = &v["joints_mm"];
        if let (Some(f), Some(l), Some(r)) = (v["frame"].as_u64(), palm(&j["left_palm"]), palm(&j["right_palm"])) {
            self.truth.insert(f, [l.map(|x| x / 1000.0), r.map(|x| x / 1000.0)]);
            while self.truth.len() > 600 {
                self.truth.pop_first();
            }
            if let Some(h) = self.pending.remove(&f) {
                self.score(f, h);
            }
        }
    }

    fn hands(&mut self, v: &Value) {
        let (Some(f), Some(l), Some(r)) = (v["frame"].as_u64(), palm(&v["left"]["raw_m"]), palm(&v["right"]["raw_m"]))
        else {
            return;
        };
        let arrival_ms =
            v["capture_time_us"].as_u64().map(|c| ww_model::wire::now_us().saturating_sub(c) as f64 / 1000.0);
        let h = Hands {
            palms_m: [l, r],
            tracking: v["tracking"].as_bool() == Some(true),
            arrival_ms,
            arrived: Instant::now(),
        };
        if self.truth.contains_key(&f) {
            self.score(f, h);
        } else {
            self.last_hands = Some((f, [l, r], None));
            self.pending.insert(f, h);
            while self.pending.len() > PENDING_HANDS {
                self.pending.pop_first();
            }
        }
    }

    /// Scores hands against their frame's truth, if it is there.
    fn score(&mut self, f: u64, h: Hands) {
        let Some(t) = self.truth.get(&f) else { return };
        let [l, r] = h.palms_m;
        let e = [dist_cm(l, t[0]), dist_cm(r, t[1])];
        if let Some(ms) = h.arrival_ms {
            self.arrival_ms.push(ms);
        }
        self.tracked_span =
            Some(self.tracked_span.map_or((h.arrived, h.arrived), |(a, b)| (a.min(h.arrived), b.max(h.arrived))));
        self.errors_cm.extend(e);
        self.tracking.1 += 1;
        if h.tracking {
            self.tracking.0 += 1;
        }
        if self.last_hands.is_none_or(|(last, _, _)| last <= f) {
            self.last_hands = Some((f, [l, r], Some(e)));
        }
    }

    fn line(&self, t_s: f64) -> String {
        let s = self.last_status.as_ref();
        let fps = s.and_then(|s| s["fps"].as_f64()).unwrap_or(0.0);
        let lat = |k: &str| s.and_then(|s| s["latency_ms"][k].as_f64()).unwrap_or(0.0);
        let cams = s.and_then(|s| s["cameras_in_use"].as_array().map(Vec::len)).unwrap_or(0);
        let hands = match &self.last_hands {
            Some((f, [l, r], err)) => {
                let e = |i: usize| err.map_or_else(|| "   -   ".to_owned(), |e| format!("{:5.1} cm", e[i]));
                format!(
                    "frame {f:5}  left ({:+.2} {:+.2} {:+.2}) m err {}  right ({:+.2} {:+.2} {:+.2}) m err {}",
                    l[0],
                    l[1],
                    l[2],
                    e(0),
                    r[0],
                    r[1],
                    r[2],
                    e(1)
                )
            }
            None => "waiting for ww/hands".to_owned(),
        };
        format!(
            "{t_s:5.0} s  {fps:5.1} fps  latency p50 {:3.0} ms p99 {:3.0} ms  {cams} cameras  {hands}",
            lat("p50"),
            lat("p99")
        )
    }
}

impl DemoArgs {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        let stop = ww_net::stop_on_signal();
        let (watch, elapsed) = self.booth_run.run(self.particles, self.seconds, &stop, |watch, t_s| {
            // With stdout closed these lines are dropped; the summary's write then ends the demo
            // quietly.
            let _ = super::write_stdout(format_args!("{}\n", watch.line(t_s)));
        })?;
        if watch.tracking.1 == 0 {
            eprintln!("demo: stopped before a frame with the person was tracked");
        } else {
            outln!("{}", summary(&watch, elapsed));
        }
        Ok(ExitCode::SUCCESS)
    }
}

impl BoothRunArgs {
    /// Whether the booth is paced in real time.
    pub(crate) fn realtime(&self) -> bool {
        self.realtime
    }

    /// Runs the booth with `particles` a part (default: the booth's) for `seconds` (default:
    /// one pass of the scenario) or until `stop`, calling `each_second` with what was seen so
    /// far; returns it and the seconds the booth ran.
    pub(crate) fn run(
        &self,
        particles: Option<usize>,
        seconds: Option<f64>,
        stop: &std::sync::atomic::AtomicBool,
        mut each_second: impl FnMut(&Watch, f64),
    ) -> anyhow::Result<(Watch, f64)> {
        let booth_file = self.booth.booth.to_string_lossy().into_owned();
        let booth = self.booth.load()?;
        let scenario = self.scenario.to_string_lossy().into_owned();
        // Read before anything starts: a bad scenario file is reported at once.
        let ahead = if self.live_render { 0 } else { frames_ahead(&self.scenario, seconds)? };
        let endpoint = format!("tcp/127.0.0.1:{}", self.port);
        let v = self.verbose;
        let mut nodes = Nodes::default();
        let ready = Duration::from_secs(60);

        eprintln!("demo: router on {endpoint}");
        let mut router = Node::spawn(
            "router",
            &["router", "--listen", &endpoint, "--rest", &self.rest, "--websocket", &self.websocket],
            v,
        )?;
        router.wait_for("router: ready", ready)?;
        nodes.0.push(router);
        // All on one machine: peers, so frames and scores go straight from node to node over
        // loopback instead of through the router: 12.2 and 13.5 fps against 11.0 and 11.2 as
        // clients (`ww demo --seconds 30`, alternating runs). Across PCs nodes are the router's
        // clients (docs/reliability.md).
        let common = ["--booth", booth_file.as_str(), "--connect", endpoint.as_str(), "--mode", "peer"];
        let cameras: Vec<String> = booth.cameras().iter().map(|c| c.name.clone()).collect();
        for cam in &cameras {
            let mut args = vec!["agent", "--camera", cam.as_str()];
            args.extend(common);
            let mut agent = Node::spawn(&format!("agent {cam}"), &args, v)?;
            agent.wait_for(&format!("agent {cam}: ready"), ready)?;
            nodes.0.push(agent);
        }
        eprintln!("demo: {} camera agents ready ({})", cameras.len(), cameras.join(", "));
        let particles = particles.map(|n| n.to_string());
        let mut args = vec!["tracker"];
        args.extend(common);
        if let Some(p) = &particles {
            args.extend(["--particles", p.as_str()]);
        }
        let mut tracker = Node::spawn("tracker", &args, v)?;
        tracker.wait_for("tracker: ready", ready)?;
        nodes.0.push(tracker);
        if let Some(addr) = &self.viewer {
            let rest = format!("http://{}", self.rest);
            let args = ["viewer", "--listen", addr.as_str(), "--rest", rest.as_str(), "--booth", booth_file.as_str()];
            let mut viewer = Node::spawn("viewer", &args, v)?;
            viewer.wait_for("viewer: ready", ready)?;
            nodes.0.push(viewer);
            eprintln!("demo: viewer on http://{addr}");
        }

        let session = zenoh::open(ww_net::ZenohArgs::connecting_to(&endpoint).zenoh_config()?)
            .wait()
            .map_err(|e| anyhow::anyhow!("cannot connect to the demo's router at {endpoint}: {e}"))?;
        let hands = session.declare_subscriber("ww/hands").wait().map_err(|e| anyhow::anyhow!("{e}"))?;
        let truth = session.declare_subscriber("ww/sim/truth").wait().map_err(|e| anyhow::anyhow!("{e}"))?;
        let status = session.declare_subscriber("ww/tracker/status").wait().map_err(|e| anyhow::anyhow!("{e}"))?;

        let wait = cameras.len().to_string();
        let pacing = if self.realtime { "--realtime" } else { "--lockstep" };
        let mut args = vec![
            "sim",
            "publish",
            "--scenario",
            scenario.as_str(),
            pacing,
            "--wait-agents",
            wait.as_str(),
            "--wait-tracker",
        ];
        let in_flight = self.in_flight.to_string();
        if !self.realtime {
            args.extend(["--in-flight", in_flight.as_str()]);
        }
        args.extend(common);
        if seconds.is_some() {
            args.push("--repeat");
        }
        let ahead = ahead.to_string();
        args.extend(["--record", ahead.as_str()]);
        // The booth stands in for the cameras, which have their own hardware: it renders in
        // the time the agents and the tracker leave rather than competing with them for it.
        let mut sim = Node::spawn_at("sim", &args, v, Some(SIM_NICE))?;
        // Rendering ahead takes some 10 ms a frame on two cores; the run's clock starts after it.
        let recorded = sim.wait_showing("sim: publishing", Some("sim: record"), stop, Duration::from_secs(900));
        nodes.0.push(sim);
        recorded?;
        if stop.load(Ordering::Relaxed) {
            return Ok((Watch::default(), 0.0)); // Ctrl-C while rendering ahead
        }
        eprintln!("demo: publishing {scenario}; Ctrl-C stops");

        let start = Instant::now();
        let mut watch = Watch::default();
        let mut next_line = start + Duration::from_secs(1);
        let json = |s: zenoh::sample::Sample| serde_json::from_slice::<Value>(&s.payload().to_bytes()).ok();
        while !stop.load(Ordering::Relaxed) {
            if seconds.is_some_and(|s| start.elapsed().as_secs_f64() >= s) {
                break;
            }
            if let Some(n) = nodes.0.iter_mut().find_map(|n| n.exited().then_some(&n.name)) {
                if n == "sim" {
                    break; // one pass of the scenario is over
                }
                bail!("the {n} stopped unexpectedly (run with --verbose to see its log)");
            }
            // Wait for the next hands message (or a twentieth of a second), then take what else came.
            if let Ok(Some(v)) = hands.recv_timeout(Duration::from_millis(50)).map(|s| s.and_then(json)) {
                watch.hands(&v);
            }
            while let Ok(Some(s)) = truth.try_recv() {
                if let Some(v) = json(s) {
                    watch.truth(&v);
                }
            }
            while let Ok(Some(s)) = hands.try_recv() {
                if let Some(v) = json(s) {
                    watch.hands(&v);
                }
            }
            while let Ok(Some(s)) = status.try_recv() {
                if let Some(v) = json(s) {
                    if let Some(l) = v["latency_ms"]["last"].as_f64() {
                        watch.latency_ms.push(l);
                    }
                    watch.last_status = Some(v);
                }
            }
            if Instant::now() >= next_line {
                each_second(&watch, start.elapsed().as_secs_f64());
                next_line += Duration::from_secs(1);
            }
        }
        let elapsed = start.elapsed().as_secs_f64();
        drop(nodes);
        Ok((watch, elapsed))
    }
}

fn summary(w: &Watch, elapsed_s: f64) -> String {
    let d = ww_eval::metrics::Distribution::of(&w.errors_cm);
    let [p50, p99] = ww_model::stats::quantiles(w.latency_ms.iter().copied(), [0.5, 0.99]);
    let frames = w.tracking.1;
    format!(
        "\nsummary: {frames} frames with truth in {elapsed_s:.0} s ({:.1} fps)\n  hand error, cm   mean {:.2}  std {:.2}  <5cm {:.1}%  <10cm {:.1}%  <20cm {:.1}%\n  tracking          {:.1}% of frames\n  latency, ms       p50 {:.0}  p99 {:.0} (capture to ww/hands)",
        frames as f64 / elapsed_s.max(1e-9),
        d.mean,
        d.std,
        100.0 * d.within_5,
        100.0 * d.within_10,
        100.0 * d.within_20,
        100.0 * w.tracking.0 as f64 / frames.max(1) as f64,
        p50,
        p99,
    )
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::Watch;

    fn truth(frame: u64, left_x_mm: f64) -> serde_json::Value {
        json!({"frame": frame, "joints_mm": {"left_palm": [left_x_mm, 1000.0, 1000.0], "right_palm": [300.0, 1000.0, 1000.0]}})
    }

    fn hands(frame: u64, left_x_m: f64) -> serde_json::Value {
        json!({"frame": frame, "tracking": true,
               "left": {"raw_m": [left_x_m, 1.0, 1.0]}, "right": {"raw_m": [0.3, 1.0, 1.0]}})
    }

    #[test]
    fn hands_that_overtake_their_truth_are_scored_when_it_comes() {
        let mut w = Watch::default();
        w.truth(&truth(1, -300.0));
        w.hands(&hands(1, -0.29)); // truth first: scored at once
        w.hands(&hands(2, -0.25)); // before its truth
        assert_eq!(w.tracking, (1, 1));
        w.truth(&truth(2, -300.0));
        assert_eq!(w.tracking, (2, 2));
        let left: Vec<f64> = w.errors_cm.iter().step_by(2).copied().collect();
        assert_eq!(left.len(), 2);
        assert!((left[0] - 1.0).abs() < 1e-9 && (left[1] - 5.0).abs() < 1e-9, "{left:?}");
        // A truth for a frame nobody answered scores nothing.
        w.truth(&truth(3, -300.0));
        assert_eq!(w.tracking, (2, 2));
    }
}
