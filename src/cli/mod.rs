//! Command-line definitions and dispatch.

/// `print!` / `println!` that return [`StdoutClosed`] from the calling function when the reader
/// of stdout has gone (`ww sim truth | head`) instead of panicking, and any other write error
/// as it is.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*))?
    };
}
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

mod agent;
mod args;
mod bench;
mod camera;
mod demo;
mod eval;
mod machine;
mod plugin;
mod router;
mod sim;
mod tracker;
mod viewer;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// The reader of stdout has gone: the command stops quietly, as Unix tools do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StdoutClosed;

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("stdout was closed")
    }
}

impl std::error::Error for StdoutClosed {}

/// Writes to stdout; a closed pipe becomes [`StdoutClosed`].
pub fn write_stdout(text: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    match stdout.write_fmt(text).and_then(|()| stdout.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(StdoutClosed.into()),
        other => Ok(other?),
    }
}

/// Markerless head and hand tracking in a three-camera VR booth.
#[derive(Debug, Parser)]
#[command(name = "ww", version, about, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The whole booth on this machine: router, synthetic booth, three agents and the tracker,
    /// with a line a second of fps, latency and hand error.
    Demo(demo::DemoArgs),
    /// Camera model: project points, cast rays, triangulate, check a booth file.
    #[command(subcommand)]
    Camera(camera::CameraCommand),
    /// Synthetic booth: render frames, print ground truth, publish over Zenoh.
    #[command(subcommand)]
    Sim(sim::SimCommand),
    /// Feature plugins: run one over a PNG sequence, show its metadata.
    #[command(subcommand)]
    Plugin(plugin::PluginCommand),
    /// The Zenoh router, with the REST and websocket plugins.
    Router(router::RouterArgs),
    /// A camera agent: frames in, feature plugin, scoring service.
    Agent(agent::AgentArgs),
    /// Benchmarks that print ratios measured side by side.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// Evaluate the tracker on a scenario against its ground truth (the thesis's tables).
    Eval(eval::EvalArgs),
    /// The tracker: finds the person in every agent's features, publishes head and hands.
    Tracker(tracker::TrackerArgs),
    /// The live web viewer: cameras, features, the pose in 3D, status, plugin switching.
    Viewer(viewer::ViewerArgs),
}

impl Cli {
    /// Runs the chosen subcommand. Errors are reported once, by `main`, with exit code 2.
    pub fn run(self) -> anyhow::Result<ExitCode> {
        match self.command {
            Command::Demo(c) => c.run(),
            Command::Camera(c) => c.run(),
            Command::Sim(c) => c.run(),
            Command::Plugin(c) => c.run(),
            Command::Router(c) => c.run(),
            Command::Agent(c) => c.run(),
            Command::Bench(c) => c.run(),
            Command::Eval(c) => c.run(),
            Command::Tracker(c) => c.run(),
            Command::Viewer(c) => c.run(),
        }
    }
}
