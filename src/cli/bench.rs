//! `ww bench ...`: benchmarks that print ratios measured side by side in one run.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Subcommand;

use super::args::BoothArg;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// The fast scorer against the per-pixel reference on realistic particles.
    Scoring {
        /// Scenario whose frames and truth are used.
        #[arg(long, default_value = "gestures", value_parser = super::args::scenario)]
        scenario: PathBuf,
        /// Camera name.
        #[arg(long, default_value = "right")]
        camera: String,
        /// Frames scored.
        #[arg(long, default_value_t = 8)]
        frames: u64,
        /// Particles per frame (six parts each).
        #[arg(long, default_value_t = 200)]
        particles: usize,
        #[command(flatten)]
        booth: BoothArg,
    },
}

impl BenchCommand {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        match self {
            BenchCommand::Scoring { scenario, camera, frames, particles, booth } => {
                let booth = booth.load()?;
                booth.camera(&camera)?;
                let index = booth.cameras().iter().position(|c| c.name == camera).unwrap_or(0);
                let r = ww_camera_agent::bench::scoring(&booth, &scenario, index, frames, particles)?;
                println!(
                    "scoring, camera {camera}, {} parts ({frames} frames x {particles} particles x 6 parts)",
                    r.parts
                );
                println!("  fast (row intervals, prefix sums, distance map): {:8.2} us a part", r.fast_us);
                println!("  per-pixel reference:                             {:8.2} us a part", r.reference_us);
                println!(
                    "  ratio reference/fast: {:.1}x (target at least 20x); identical counts: {}",
                    r.ratio(),
                    r.identical
                );
                if !r.identical {
                    anyhow::bail!("the fast scorer and the reference disagree");
                }
            }
        }
        Ok(ExitCode::SUCCESS)
    }
}
