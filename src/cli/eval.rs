//! `ww eval`: a scenario in lockstep through in-process agents and the tracker, with the
//! thesis's tables, JSON and plots.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use ww_eval::run::{EvalOptions, evaluate};
use ww_model::config::Scheme;

use super::args::{BoothArg, SchemeArg};

/// Evaluation arguments.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// Scenario: any scenario file, or a shipped name such as gestures.
    #[arg(long, default_value = "gestures", value_parser = super::args::scenario)]
    scenario: PathBuf,
    /// Particle-filter scheme (default: the booth's).
    #[arg(long, value_enum)]
    scheme: Option<SchemeArg>,
    /// Particles per body part (default: the booth's).
    #[arg(long)]
    particles: Option<usize>,
    /// Feature plugin (a shipped name; default: the booth's).
    #[arg(long)]
    plugin: Option<String>,
    /// Only the first N frames.
    #[arg(long)]
    frames: Option<u64>,
    /// Keep the proportions fixed (no online length estimate).
    #[arg(long)]
    fixed_lengths: bool,
    /// The tracker's random seed instead of the booth's `[tracker] seed` (the arms' results move
    /// by centimetres from seed to seed: compare changes over several).
    #[arg(long)]
    seed: Option<u64>,
    /// Leave a camera out of every round (repeatable).
    #[arg(long = "mute", value_name = "CAMERA")]
    mute: Vec<String>,
    /// Write every metric as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Plot hand and angle error over time here (PNG).
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    booth: BoothArg,
}

impl EvalArgs {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        let mut booth = self.booth.load()?;
        if let Some(seed) = self.seed {
            booth.file.tracker.seed = seed;
        }
        for m in &self.mute {
            booth.camera(m)?;
        }
        let opts = EvalOptions {
            scheme: self.scheme.map(Scheme::from),
            particles: self.particles,
            plugin: self.plugin.clone(),
            max_frames: self.frames,
            progress: true,
            fixed_lengths: self.fixed_lengths,
            mute: self.mute.clone(),
        };
        let run = evaluate(&booth, &self.scenario, &opts)?;
        out!("{}", ww_eval::report::tables(&run.summary));
        if let Some(path) = &self.json {
            let body = ww_eval::report::json(&run)?;
            std::fs::write(path, body).with_context(|| format!("cannot write {}", path.display()))?;
            outln!("metrics written to {}", path.display());
        }
        if let Some(path) = &self.plot {
            ww_eval::plot::errors_over_time(&run.errors, &run.summary, path)?;
            outln!("plot written to {}", path.display());
        }
        Ok(ExitCode::SUCCESS)
    }
}
