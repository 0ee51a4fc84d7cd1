//! Command-line definitions and dispatch.

mod args;
mod camera;
mod plugin;
mod sim;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Markerless head and hand tracking in a three-camera VR booth.
#[derive(Debug, Parser)]
#[command(name = "ww", version, about, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Camera model: project points, cast rays, triangulate, check a booth file.
    #[command(subcommand)]
    Camera(camera::CameraCommand),
    /// Synthetic booth: render frames, print ground truth, publish over Zenoh.
    #[command(subcommand)]
    Sim(sim::SimCommand),
    /// Feature plugins: run one over a PNG sequence, show its metadata.
    #[command(subcommand)]
    Plugin(plugin::PluginCommand),
}

impl Cli {
    /// Runs the chosen subcommand. Errors are reported once, by `main`, with exit code 2.
    pub fn run(self) -> anyhow::Result<ExitCode> {
        match self.command {
            Command::Camera(c) => c.run(),
            Command::Sim(c) => c.run(),
            Command::Plugin(c) => c.run(),
        }
    }
}
