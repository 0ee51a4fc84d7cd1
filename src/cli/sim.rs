//! `ww sim ...`: the synthetic booth from the command line.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Subcommand;
use ww_sim::publish::{Pacing, PublishOptions, publish};
use ww_sim::{Sim, SimScratch, image};

use super::args::BoothArg;

#[derive(Debug, Subcommand)]
pub enum SimCommand {
    /// Render one camera frame to a PNG.
    Render {
        /// Scenario: a file, or a shipped name such as gestures.
        #[arg(long, value_parser = super::args::scenario)]
        scenario: PathBuf,
        /// Camera name from the booth file.
        #[arg(long)]
        camera: String,
        /// Frame index (0-based).
        #[arg(long)]
        frame: u64,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        /// The booth without the person.
        #[arg(long)]
        empty: bool,
        #[command(flatten)]
        booth: BoothArg,
    },
    /// Print the ground truth of a frame as JSON (joints in mm, booth frame).
    Truth {
        /// Scenario: a file, or a shipped name such as gestures.
        #[arg(long, value_parser = super::args::scenario)]
        scenario: PathBuf,
        /// Frame index (0-based).
        #[arg(long)]
        frame: u64,
        #[command(flatten)]
        booth: BoothArg,
    },
    /// Publish every camera's raw frames and the ground truth over Zenoh.
    Publish {
        /// Scenario: a file, or a shipped name such as gestures.
        #[arg(long, value_parser = super::args::scenario)]
        scenario: PathBuf,
        /// Pace at the scenario's frame rate, skipping frames when behind (the default).
        #[arg(long, conflicts_with = "lockstep")]
        realtime: bool,
        /// Publish each frame once the consumers (tracker, else agents) processed the last.
        #[arg(long)]
        lockstep: bool,
        /// Start again from frame 0 at the end.
        #[arg(long)]
        repeat: bool,
        /// Stop after this many frames with the person.
        #[arg(long)]
        frames: Option<u64>,
        /// Frames of the empty booth before the person steps in (background models learn).
        #[arg(long, default_value_t = ww_sim::EMPTY_BOOTH_FRAMES)]
        empty_frames: u64,
        /// Wait for this many camera agents before the first frame.
        #[arg(long, default_value_t = 0)]
        wait_agents: usize,
        /// Wait for the tracker before the first frame.
        #[arg(long)]
        wait_tracker: bool,
        /// Lockstep: longest wait for the consumers per frame, ms.
        #[arg(long, default_value_t = 2000)]
        ack_timeout_ms: u64,
        /// Lockstep: frames published ahead of the consumers (2 lets the booth and the agents
        /// work on the next frame while the tracker works on this one).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=8))]
        in_flight: u64,
        /// Render the scenario's first N frames before publishing and replay them when due (the
        /// same bytes, with no tracing beside the consumers, as a camera's own hardware would
        /// deliver them); frames past N are traced when due. At most 3 GiB is kept.
        #[arg(long, default_value_t = 0, value_name = "FRAMES")]
        record: u64,
        #[command(flatten)]
        booth: BoothArg,
        #[command(flatten)]
        zenoh: ww_net::ZenohArgs,
    },
    /// Render every frame of one camera as a PNG sequence.
    Video {
        /// Scenario: a file, or a shipped name such as gestures.
        #[arg(long, value_parser = super::args::scenario)]
        scenario: PathBuf,
        /// Camera name from the booth file.
        #[arg(long)]
        camera: String,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        booth: BoothArg,
    },
}

fn load(booth: &BoothArg, scenario: &std::path::Path) -> anyhow::Result<(ww_model::config::Booth, Sim)> {
    let booth = booth.load()?;
    let sim = Sim::load(&booth, scenario)?;
    Ok((booth, sim))
}

/// Most memory a recording holds: some 8000 frames of gestures' three cameras (370 KB a frame).
const RECORD_MAX_BYTES: usize = 3 << 30;

/// Renders `frames` frames ahead on every core, with a progress line a second.
fn record_ahead(sim: &Sim, frames: u64, stop: &std::sync::atomic::AtomicBool) -> ww_sim::Recording {
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let wanted = frames.min(sim.frame_count());
    eprintln!("sim: recording {wanted} frames of {} cameras ahead ({threads} threads)", sim.camera_names().len());
    let (recording, report) =
        sim.record(frames, threads, RECORD_MAX_BYTES, stop, |done, of| eprintln!("sim: recording, {done}/{of} frames"));
    eprintln!(
        "sim: recorded {} frames in {:.1} s ({:.0} MB){}",
        report.frames,
        report.elapsed_s,
        report.bytes as f64 / 1e6,
        if report.frames < wanted { "; the memory budget is spent, later frames are traced when due" } else { "" }
    );
    recording
}

fn check_frame(sim: &Sim, frame: u64) -> anyhow::Result<()> {
    if frame >= sim.frame_count() {
        bail!(
            "--frame {frame} is past the end: {} has frames 0 to {} ({} s at {} fps)",
            sim.scenario.path.display(),
            sim.frame_count() - 1,
            sim.scenario.file.duration_s,
            sim.scenario.file.fps
        );
    }
    Ok(())
}

impl SimCommand {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        match self {
            SimCommand::Render { scenario, camera, frame, out, empty, booth } => {
                let (booth, sim) = load(&booth, &scenario)?;
                check_frame(&sim, frame)?;
                let cam = sim.camera_index(&camera, &booth)?;
                let (w, h) = sim.frame_size(cam);
                let mut rgb = vec![0; w * h * 3];
                sim.render(cam, frame, !empty, &mut SimScratch::default(), &mut rgb);
                image::write_png(&out, w as u32, h as u32, 3, &rgb)?;
                outln!("{}", out.display());
            }
            SimCommand::Truth { scenario, frame, booth } => {
                let (_, sim) = load(&booth, &scenario)?;
                check_frame(&sim, frame)?;
                outln!("{}", serde_json::to_string_pretty(&sim.truth(frame))?);
            }
            SimCommand::Publish {
                scenario,
                realtime: _,
                lockstep,
                repeat,
                frames,
                empty_frames,
                wait_agents,
                wait_tracker,
                ack_timeout_ms,
                in_flight,
                record,
                booth,
                zenoh,
            } => {
                let (_, sim) = load(&booth, &scenario)?;
                let stop = ww_net::stop_on_signal();
                let recording = (record > 0).then(|| std::sync::Arc::new(record_ahead(&sim, record, &stop)));
                let keys = zenoh.keys()?;
                let session = zenoh::Wait::wait(zenoh::open(zenoh.zenoh_config()?)).map_err(|e| {
                    anyhow::anyhow!("cannot open a zenoh session (connect {}): {e}", zenoh.endpoints().join(", "))
                })?;
                let opts = PublishOptions {
                    pacing: if lockstep { Pacing::Lockstep } else { Pacing::Realtime },
                    repeat,
                    max_frames: frames,
                    empty_frames,
                    ack_timeout: std::time::Duration::from_millis(ack_timeout_ms),
                    progress: true,
                    wait_agents,
                    wait_tracker,
                    in_flight,
                    recording,
                };
                eprintln!(
                    "sim: publishing {} ({} frames at {} fps) on {}/cam/*/raw",
                    sim.scenario.file.name,
                    sim.frame_count(),
                    sim.scenario.file.fps,
                    keys.prefix()
                );
                let report = publish(&sim, &session, &keys, &opts, &stop)?;
                outln!(
                    "published {} frames in {:.1} s ({:.1} fps), {} skipped, {} lockstep stalls",
                    report.frames,
                    report.elapsed_s,
                    report.frames as f64 / report.elapsed_s.max(1e-9),
                    report.skipped,
                    report.stalls
                );
            }
            SimCommand::Video { scenario, camera, out, booth } => {
                let (booth, sim) = load(&booth, &scenario)?;
                let cam = sim.camera_index(&camera, &booth)?;
                std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
                let (w, h) = sim.frame_size(cam);
                let mut rgb = vec![0; w * h * 3];
                let mut scratch = SimScratch::default();
                let n = sim.frame_count();
                let start = Instant::now();
                for frame in 0..n {
                    sim.render(cam, frame, true, &mut scratch, &mut rgb);
                    image::write_png(&out.join(format!("frame_{frame:05}.png")), w as u32, h as u32, 3, &rgb)?;
                    if frame % 30 == 29 || frame + 1 == n {
                        eprint!("\r{camera}: {}/{n} frames ({:.1} s)", frame + 1, start.elapsed().as_secs_f64());
                    }
                }
                eprintln!();
                outln!("{} frames in {}", n, out.display());
            }
        }
        Ok(ExitCode::SUCCESS)
    }
}
