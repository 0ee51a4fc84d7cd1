//! One evaluation run: the scenario rendered frame by frame, every camera's agent in process,
//! the tracker on every frame (lockstep), errors against the synthetic booth's truth.

use std::path::Path;
use std::time::Instant;

use thiserror::Error;
use ww_camera_agent::plugin::PluginError;
use ww_model::config::{Booth, ConfigError, Scheme};
use ww_model::wire::{PixelFormat, RawFrame};
use ww_sim::{Sim, SimError, SimScratch};
use ww_tracker::tracker::Tracker;

use crate::budget::{Ledger, charge};
use crate::local::LocalAgents;
use crate::metrics::{FrameErrors, Summary, frame_errors};

/// Why an evaluation could not run.
#[derive(Debug, Error)]
pub enum EvalError {
    /// The booth with the requested overrides is invalid.
    #[error(transparent)]
    Booth(#[from] ConfigError),
    /// The scenario is unusable.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The plugin could not start.
    #[error(transparent)]
    Plugin(#[from] PluginError),
}

/// What to run.
#[derive(Debug, Clone, Default)]
pub struct EvalOptions {
    /// Override the booth's scheme.
    pub scheme: Option<Scheme>,
    /// Override the particles per part (every filter; the whole-body filter gets three times).
    pub particles: Option<usize>,
    /// Override the feature plugin (a shipped name).
    pub plugin: Option<String>,
    /// Evaluate only the first frames.
    pub max_frames: Option<u64>,
    /// Print progress to stderr.
    pub progress: bool,
    /// Switch off the online length estimate.
    pub fixed_lengths: bool,
    /// Cameras left out of every round (degraded mode).
    pub mute: Vec<String>,
}

/// Frames of the empty booth shown to the agents first (a background model learns from them).
pub const PRELUDE_FRAMES: u64 = ww_sim::EMPTY_BOOTH_FRAMES;

/// The result of a run.
#[derive(Debug, Clone)]
pub struct EvalRun {
    /// The summary.
    pub summary: Summary,
    /// Every frame's errors.
    pub errors: Vec<FrameErrors>,
    /// Every frame's CPU by stage (the booth's rendering not counted).
    pub cpu: Vec<Ledger>,
}

/// The booth with the options applied.
pub fn configured_booth(booth: &Booth, opts: &EvalOptions) -> Result<Booth, ConfigError> {
    let mut file = booth.file.clone();
    if let Some(s) = opts.scheme {
        file.tracker.scheme = s;
    }
    if let Some(n) = opts.particles {
        file.tracker.particles = ww_model::config::ParticleCounts::per_part(n);
    }
    if let Some(p) = &opts.plugin {
        file.agent.plugin = p.clone();
        // Each shipped plugin's features want their own interior term.
        if let Some(interior) = ww_model::config::Interior::for_plugin(p) {
            file.tracker.likelihood.interior = interior;
        }
    }
    if opts.fixed_lengths {
        file.tracker.estimate_lengths = false;
    }
    Booth::from_file(file, &booth.source)
}

/// Runs a scenario file.
pub fn evaluate(booth: &Booth, scenario: &Path, opts: &EvalOptions) -> Result<EvalRun, EvalError> {
    let booth = configured_booth(booth, opts)?;
    let sim = Sim::load(&booth, scenario)?;
    let mut agents = LocalAgents::new(&booth, None)?;
    agents.muted = opts.mute.clone();
    let plugin = agents.cameras.first().map(|c| c.plugin()).unwrap_or_default();
    let mut tracker = Tracker::new(&booth);
    let n = opts.max_frames.map_or(sim.frame_count(), |m| m.min(sim.frame_count()));
    let sizes: Vec<(usize, usize)> = (0..booth.cameras().len()).map(|c| sim.frame_size(c)).collect();
    let mut buffers: Vec<(SimScratch, Vec<u8>)> =
        sizes.iter().map(|(w, h)| (SimScratch::default(), vec![0u8; w * h * 3])).collect();

    let start = Instant::now();
    let mut tracker_s = 0.0;
    let mut errors = Vec::with_capacity(n as usize);
    let mut cpu = Vec::with_capacity(n as usize);
    let mut last_progress = Instant::now();
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    for k in 0..PRELUDE_FRAMES + n {
        let before = agents.cpu();
        let (scenario_frame, with_person) = if k < PRELUDE_FRAMES { (0, false) } else { (k - PRELUDE_FRAMES, true) };
        // Every camera renders and runs its pipeline on its own thread.
        std::thread::scope(|s| {
            for ((cam, (scratch, rgb)), agent) in buffers.iter_mut().enumerate().zip(agents.cameras.iter_mut()) {
                let sim = &sim;
                let (w, h) = sizes[cam];
                s.spawn(move || {
                    sim.render(cam, scenario_frame, with_person, scratch, rgb);
                    let raw = RawFrame::new(k, 0, w as u32, h as u32, PixelFormat::Rgb8, std::mem::take(rgb));
                    agent.process(&raw);
                    *rgb = raw.pixels;
                });
            }
        });
        if !with_person {
            continue;
        }
        let t = Instant::now();
        let mut step_cpu_s = 0.0;
        let estimate = charge(&mut step_cpu_s, || tracker.step(k, &mut agents));
        tracker_s += t.elapsed().as_secs_f64();
        cpu.push(Ledger { tracker_s: step_cpu_s, ..agents.cpu().since(&before) });
        let truth = sim.truth(scenario_frame);
        errors.push(frame_errors(
            scenario_frame,
            &estimate.joints,
            &truth.joints_mm,
            estimate.tracking.all(),
            estimate.confidence,
        ));
        // A line redrawn every second on a terminal, a new line every ten seconds otherwise.
        let every = if terminal { 1.0 } else { 10.0 };
        if opts.progress && (last_progress.elapsed().as_secs_f64() >= every || scenario_frame + 1 == n) {
            let done = errors.len();
            let recent = &errors[done.saturating_sub(30)..];
            let err = recent.iter().flat_map(|e| e.hand_cm).sum::<f64>() / (2 * recent.len()).max(1) as f64;
            let line = format!(
                "{}: {done}/{n} frames, {:.1} fps, hand error {err:.1} cm (last 30 frames)",
                sim.scenario.file.name,
                done as f64 / start.elapsed().as_secs_f64()
            );
            if terminal {
                eprint!("\r{line}   ");
            } else {
                eprintln!("{line}");
            }
            last_progress = Instant::now();
        }
    }
    if opts.progress && terminal {
        eprintln!();
    }
    let wall = start.elapsed().as_secs_f64();
    let dims = tracker.dims();
    let cfg = booth.tracker();
    let scheme = match cfg.scheme {
        Scheme::Decomposed => "decomposed",
        Scheme::Whole => "whole",
    };
    let particles = match cfg.scheme {
        Scheme::Decomposed => cfg.particles.shoulder,
        Scheme::Whole => cfg.particles.whole,
    };
    let truth_dims = sim.dims;
    let summary = Summary::of(
        &sim.scenario.file.name,
        scheme,
        &plugin,
        &errors,
        tracker.losses(),
        (errors.len() as f64 / wall, errors.len() as f64 / tracker_s.max(1e-9)),
        particles,
        (dims.height_mm, [dims.upper_arm_mm, dims.forearm_mm]),
        [truth_dims.upper_arm_mm, truth_dims.forearm_mm],
    );
    Ok(EvalRun { summary, errors, cpu })
}
