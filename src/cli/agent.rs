//! `ww agent`.

use std::path::PathBuf;
use std::process::ExitCode;

use ww_camera_agent::node::{AgentOptions, run};
use ww_camera_agent::source::Source;

use super::args::BoothArg;

/// Camera agent arguments.
#[derive(Debug, clap::Args)]
pub struct AgentArgs {
    /// The camera's name in the booth file.
    #[arg(long)]
    camera: String,
    /// Where frames come from: zenoh, dir:PATH or v4l2:/dev/videoN.
    #[arg(long, default_value = "zenoh")]
    source: Source,
    /// A plugin file instead of the booth's `[agent] plugin`.
    #[arg(long)]
    plugin: Option<PathBuf>,
    /// dir: frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// dir: start again at the end.
    #[arg(long)]
    repeat: bool,
    #[command(flatten)]
    booth: BoothArg,
    #[command(flatten)]
    zenoh: ww_net::ZenohArgs,
}

impl AgentArgs {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        let booth = self.booth.load()?;
        booth.camera(&self.camera)?;
        let source = match self.source {
            Source::Dir { path, .. } => Source::Dir { path, fps: self.fps, repeat: self.repeat },
            other => other,
        };
        let keys = self.zenoh.keys()?;
        let session = zenoh::Wait::wait(zenoh::open(self.zenoh.zenoh_config()?)).map_err(|e| {
            anyhow::anyhow!("cannot open a zenoh session (connect {}): {e}", self.zenoh.endpoints().join(", "))
        })?;
        let stop = ww_net::stop_on_signal();
        eprintln!("agent {}: starting ({:?} source, booth {})", self.camera, source, booth.source.display());
        let options = AgentOptions { camera: self.camera.clone(), source, plugin: self.plugin };
        run(&booth, &options, &session, &keys, &stop)?;
        eprintln!("agent {}: stopped", self.camera);
        Ok(ExitCode::SUCCESS)
    }
}
