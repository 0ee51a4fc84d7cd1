//! `ww tracker`.

use std::process::ExitCode;

use ww_model::config::Scheme;

use super::args::{BoothArg, SchemeArg};

/// Tracker arguments.
#[derive(Debug, clap::Args)]
pub struct TrackerArgs {
    /// Filter scheme instead of the booth's `[tracker] scheme`.
    #[arg(long, value_enum)]
    scheme: Option<SchemeArg>,
    /// Particles per body part instead of the booth's (every filter; the whole-body filter
    /// gets three times as many).
    #[arg(long)]
    particles: Option<usize>,
    /// Stop after this many frames (default: run until interrupted).
    #[arg(long)]
    frames: Option<u64>,
    #[command(flatten)]
    booth: BoothArg,
    #[command(flatten)]
    zenoh: ww_net::ZenohArgs,
}

impl TrackerArgs {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        let mut booth = self.booth.load()?;
        if let Some(s) = self.scheme {
            booth.file.tracker.scheme = Scheme::from(s);
        }
        if let Some(n) = self.particles {
            booth.file.tracker.particles = ww_model::config::ParticleCounts::per_part(n);
            let source = booth.source.clone();
            booth = ww_model::config::Booth::from_file(booth.file, &source)?;
        }
        let keys = self.zenoh.keys()?;
        let session = zenoh::Wait::wait(zenoh::open(self.zenoh.zenoh_config()?)).map_err(|e| {
            anyhow::anyhow!("cannot open a zenoh session (connect {}): {e}", self.zenoh.endpoints().join(", "))
        })?;
        let stop = ww_net::stop_on_signal();
        eprintln!("tracker: starting (booth {})", booth.source.display());
        ww_tracker::node::run(&booth, &session, &keys, &stop, self.frames)?;
        eprintln!("tracker: stopped");
        Ok(ExitCode::SUCCESS)
    }
}
