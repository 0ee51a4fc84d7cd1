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
    /// The whole booth end to end (router, booth, three agents, tracker as processes, as
    /// `ww demo`) at several particle counts: fps, and latency from frame capture to
    /// `ww/hands` arriving at an app.
    Pipeline {
        /// Particles per part, one run each.
        #[arg(long, value_delimiter = ',', default_value = "250,500,1000,2000")]
        particles: Vec<usize>,
        /// Seconds each run lasts (the empty booth first; fps and latency count from the first
        /// tracked frame).
        #[arg(long, default_value_t = 20.0)]
        seconds: f64,
        #[command(flatten)]
        booth_run: super::demo::BoothRunArgs,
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
                outln!(
                    "scoring, camera {camera}, {} parts ({frames} frames x {particles} particles x 6 parts)",
                    r.parts
                );
                outln!("  fast (row intervals, prefix sums, distance map): {:8.2} us a part", r.fast_us);
                outln!("  per-pixel reference:                             {:8.2} us a part", r.reference_us);
                outln!(
                    "  ratio reference/fast: {:.1}x (target at least 20x); identical counts: {}",
                    r.ratio(),
                    r.identical
                );
                outln!(
                    "arm hypotheses (head and shoulders shared, occlusion): fast {:.2} us, reference {:.2} us a hypothesis, ratio {:.1}x",
                    r.arm_fast_us,
                    r.arm_reference_us,
                    r.arm_ratio()
                );
                outln!(
                    "distance transform of a frame's edges: unbounded {:.2} ms, capped {:.2} ms, ratio {:.1}x",
                    r.dt_exact_ms,
                    r.dt_capped_ms,
                    r.dt_exact_ms / r.dt_capped_ms
                );
                let [remap, plugin, maps] = r.frame_ms;
                outln!(
                    "a frame in the agent: undistortion {remap:.2} ms, motion-edge plugin {plugin:.2} ms, scoring maps {maps:.2} ms"
                );
                if !r.identical {
                    anyhow::bail!("the fast scorer and the reference disagree");
                }
            }
            BenchCommand::Pipeline { particles, seconds, booth_run } => pipeline(&particles, seconds, &booth_run)?,
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// `ww bench pipeline`: one booth run a particle count, then the table.
fn pipeline(particles: &[usize], seconds: f64, booth_run: &super::demo::BoothRunArgs) -> anyhow::Result<()> {
    let stop = ww_net::stop_on_signal();
    let mut rows = Vec::new();
    for &n in particles {
        eprintln!("bench pipeline: {n} particles a part, {seconds:.0} s");
        let (watch, _) = booth_run.run(Some(n), Some(seconds), &stop, |w, t_s| {
            if (t_s as u64).is_multiple_of(5) {
                eprintln!("  {t_s:3.0} s: {} frames with truth", w.tracking.1);
            }
        })?;
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            anyhow::bail!("stopped");
        }
        // fps over the frames with truth (not the start-up, the empty booth or the shutdown).
        let fps = watch.tracked_fps();
        let [p50, p90, p99] = ww_model::stats::quantiles(watch.arrival_ms.iter().copied(), [0.5, 0.9, 0.99]);
        let err = ww_eval::metrics::Distribution::of(&watch.errors_cm);
        rows.push((n, watch.tracking.1, fps, p50, p90, p99, err.mean));
    }
    let pacing = if booth_run.realtime() { "real time (frames skipped when behind)" } else { "lockstep (every frame)" };
    outln!("pipeline end to end, {pacing}, {seconds:.0} s a run; latency: frame capture to ww/hands at an app");
    outln!("  particles  frames     fps   p50 ms   p90 ms   p99 ms   hand error cm");
    for (n, frames, fps, p50, p90, p99, err) in rows {
        outln!("  {n:9}  {frames:6}  {fps:6.1}  {p50:7.0}  {p90:7.0}  {p99:7.0}  {err:14.2}");
    }
    outln!("targets (DESIGN.md section 11): 30 fps at 1000 particles a part; the demo 25 fps at 500, p99 under 50 ms");
    Ok(())
}
