//! `ww bench ...`: benchmarks that print ratios measured side by side in one run.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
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
    /// The CPU a frame's work costs at each particle count, counted in process by each
    /// thread's own clock (every camera's features and scoring rounds, the tracker), against
    /// the cores' budget at 30 fps: the least wall time a frame can take on this machine.
    Budget {
        /// Scenario whose frames are tracked.
        #[arg(long, default_value = "gestures", value_parser = super::args::scenario)]
        scenario: PathBuf,
        /// Particles per part, one run each.
        #[arg(long, value_delimiter = ',', default_value = "500,1000")]
        particles: Vec<usize>,
        /// Frames tracked a run.
        #[arg(long, default_value_t = 150)]
        frames: u64,
        /// Frames left out at the start of a run (the search before the first lock).
        #[arg(long, default_value_t = 30)]
        skip: u64,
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
            BenchCommand::Budget { scenario, particles, frames, skip, booth } => {
                budget(&booth.load()?, &scenario, &particles, frames, skip)?
            }
            BenchCommand::Pipeline { particles, seconds, booth_run } => pipeline(&particles, seconds, &booth_run)?,
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// `ww bench budget`: one in-process run a particle count, then the table of CPU a frame.
fn budget(
    booth: &ww_model::config::Booth,
    scenario: &std::path::Path,
    particles: &[usize],
    frames: u64,
    skip: u64,
) -> anyhow::Result<()> {
    use ww_eval::budget::{Ledger, RoundKind, thread_cpu_s};
    anyhow::ensure!(thread_cpu_s().is_some(), "this system has no per-thread CPU clock to count with");
    anyhow::ensure!(skip < frames, "--skip {skip} leaves none of the {frames} frames to count");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (mut rows, mut last) = (Vec::new(), 0);
    for &n in particles {
        eprintln!("bench budget: {n} particles a part, {frames} frames");
        let opts = ww_eval::run::EvalOptions {
            particles: Some(n),
            max_frames: Some(frames),
            progress: true,
            ..Default::default()
        };
        let run = ww_eval::run::evaluate(booth, scenario, &opts)
            .with_context(|| format!("tracking {} at {n} particles", scenario.display()))?;
        let counted = &run.cpu[(skip as usize).min(run.cpu.len())..];
        anyhow::ensure!(
            !counted.is_empty(),
            "the scenario has only {} frames, none after --skip {skip}",
            run.cpu.len()
        );
        let mut sum = Ledger::default();
        for frame in counted {
            sum.add(frame);
        }
        let totals: Vec<f64> = counted.iter().map(|f| f.total_s() * 1e3).collect();
        let [p50, p90] = ww_model::stats::quantiles(totals.iter().copied(), [0.5, 0.9]);
        rows.push((n, counted.len(), sum, p50, p90));
        last = run.cpu.len();
    }
    let kinds: Vec<RoundKind> =
        RoundKind::ALL.into_iter().filter(|&k| rows.iter().any(|r| r.2.round_s(k) > 0.0)).collect();
    outln!(
        "CPU a frame in process, ms ({}, frames {} to {last}; every camera's threads and the tracker's)",
        scenario.file_stem().map_or_else(|| scenario.display().to_string(), |s| s.to_string_lossy().into()),
        skip + 1
    );
    let heads: String = kinds.iter().map(|k| format!("{:>8}", k.name())).collect();
    outln!("  particles  features{heads}  tracker     total  (p50 / p90)   floor on {cores} cores");
    for (n, count, sum, p50, p90) in &rows {
        let ms = |s: f64| s * 1e3 / *count as f64;
        let cols: String = kinds.iter().map(|&k| format!("{:8.1}", ms(sum.round_s(k)))).collect();
        let total = ms(sum.total_s());
        outln!(
            "  {n:9}  {:8.1}{cols}  {:7.1}  {total:8.1}  ({p50:.1} / {p90:.1})  {:11.1}",
            ms(sum.features_s),
            ms(sum.tracker_s),
            total / cores as f64
        );
    }
    outln!(
        "30 fps gives a frame 33.3 ms of wall time, {:.1} ms of CPU on {cores} cores. The floor is the total spread evenly over the cores: no overlap of the stages brings a frame under it.",
        1000.0 / 30.0 * cores as f64
    );
    outln!(
        "Not counted: the booth's rendering, Zenoh's threads and the router, moving frames and requests between processes."
    );
    Ok(())
}

/// `ww bench pipeline`: one booth run a particle count, then the table.
fn pipeline(particles: &[usize], seconds: f64, booth_run: &super::demo::BoothRunArgs) -> anyhow::Result<()> {
    use super::machine::CpuTicks;
    let stop = ww_net::stop_on_signal();
    let mut rows = Vec::new();
    for &n in particles {
        eprintln!("bench pipeline: {n} particles a part, {seconds:.0} s");
        // The machine's CPU ticks and the frames with truth, at the first second with a tracked
        // frame and at the last.
        let mut window: Option<[(CpuTicks, usize); 2]> = None;
        let (watch, _) = booth_run.run(Some(n), Some(seconds), &stop, |w, t_s| {
            if (t_s as u64).is_multiple_of(5) {
                eprintln!("  {t_s:3.0} s: {} frames with truth", w.tracking.1);
            }
            if let Some(now) = CpuTicks::read().filter(|_| w.tracking.1 > 0) {
                let reading = (now, w.tracking.1);
                window = Some([window.map_or(reading, |[first, _]| first), reading]);
            }
        })?;
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            anyhow::bail!("stopped");
        }
        // fps over the frames with truth (not the start-up, the empty booth or the shutdown).
        let fps = watch.tracked_fps();
        let [p50, p90, p99] = ww_model::stats::quantiles(watch.arrival_ms.iter().copied(), [0.5, 0.9, 0.99]);
        let err = ww_eval::metrics::Distribution::of(&watch.errors_cm);
        let cpu = window.filter(|[a, b]| b.1 > a.1).map(|[(a, fa), (b, fb)]| {
            let (share, busy_s) = b.since(&a);
            let (steal, total) = (b.steal.saturating_sub(a.steal), b.total.saturating_sub(a.total).max(1));
            (share, busy_s * 1e3 / (fb - fa) as f64, steal as f64 / total as f64)
        });
        rows.push((n, watch.tracking.1, fps, p50, p90, p99, err.mean, cpu));
    }
    let pacing = if booth_run.realtime() { "real time (frames skipped when behind)" } else { "lockstep (every frame)" };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    outln!("pipeline end to end, {pacing}, {seconds:.0} s a run; latency: frame capture to ww/hands at an app");
    outln!("  particles  frames     fps   p50 ms   p90 ms   p99 ms   hand error cm   CPU busy   CPU ms a frame");
    for (n, frames, fps, p50, p90, p99, err, cpu) in rows {
        let cpu = cpu.map_or_else(
            || format!("{:>9}   {:>14}", "n/a", "n/a"),
            |(share, ms, steal)| {
                let stolen = if steal >= 0.01 { format!("   ({:.0} % stolen)", steal * 100.0) } else { String::new() };
                format!("{:8.0} %   {ms:14.1}{stolen}", share * 100.0)
            },
        );
        outln!("  {n:9}  {frames:6}  {fps:6.1}  {p50:7.0}  {p90:7.0}  {p99:7.0}  {err:14.2}  {cpu}");
    }
    outln!("targets (DESIGN.md section 11): 30 fps at 1000 particles a part; the demo 25 fps at 500, p99 under 50 ms");
    outln!(
        "CPU: all {cores} cores of the machine (/proc/stat) from the first second with a tracked frame to the last; 30 fps leaves {:.1} ms a frame",
        1000.0 / 30.0 * cores as f64
    );
    Ok(())
}
