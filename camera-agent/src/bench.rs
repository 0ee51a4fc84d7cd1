//! `ww bench scoring`: the fast scorer against the per-pixel reference on realistic particles
//! (the tracker's body model jittered around the synthetic booth's truth, scored against
//! motion-edge features of its frames), timed side by side in one run.

use std::path::Path;
use std::time::Instant;

use ww_model::body::{BodyDims, JointLimits, UpperBodyPose, forward};
use ww_model::camera::RemapTable;
use ww_model::config::Booth;
use ww_model::rng::Rng;
use ww_model::wire::PartCounts;
use ww_scoring::{FeatureMaps, Scorer, reference};
use ww_sim::{Sim, SimError, SimScratch};

use crate::plugin::{Limits, PluginEngine, PluginError, PluginInstance, shipped};

/// What the benchmark measured.
#[derive(Debug, Clone, PartialEq)]
pub struct ScoringBench {
    /// Parts scored by each scorer.
    pub parts: usize,
    /// Fast scorer, microseconds per part.
    pub fast_us: f64,
    /// Per-pixel reference, microseconds per part.
    pub reference_us: f64,
    /// Whether every count agreed.
    pub identical: bool,
}

impl ScoringBench {
    /// Reference time over fast time.
    pub fn ratio(&self) -> f64 {
        self.reference_us / self.fast_us
    }
}

/// Why the benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The scenario could not be loaded.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The plugin could not run.
    #[error(transparent)]
    Plugin(#[from] PluginError),
}

/// Runs the benchmark on `frames` frames of `scenario` in camera `camera` with `particles`
/// particles of six parts each.
pub fn scoring(
    booth: &Booth,
    scenario: &Path,
    camera: usize,
    frames: u64,
    particles: usize,
) -> Result<ScoringBench, BenchError> {
    let sim = Sim::load(booth, scenario)?;
    let cam = &booth.cameras()[camera];
    let view = booth.pinhole(cam);
    let remap = RemapTable::new(cam, &view);
    let engine = PluginEngine::new(Limits::default())?;
    let code = engine.load(shipped::MOTION_EDGE)?;
    let mut plugin = PluginInstance::start(&engine, &code, view.width_px, view.height_px, 3, b"")?;
    let limits = JointLimits::from_config(&booth.file.limits)
        .map_err(|(_, e)| PluginError::Engine { message: e.to_string() })?;
    let mut scorer = Scorer::new(&view);
    let (w, h) = sim.frame_size(camera);
    let mut raw = vec![0u8; w * h * 3];
    let mut und = vec![0u8; view.width_px as usize * view.height_px as usize * 3];
    let mut scratch = SimScratch::default();
    let mut maps = FeatureMaps::new(booth.file.agent.distance_cap_px, booth.file.agent.edge_tolerance_px);
    let mut rng = Rng::new(17);
    let (mut fast_s, mut ref_s, mut parts, mut identical) = (0.0, 0.0, 0usize, true);
    let mut fast_counts = [PartCounts::default(); 6];
    let mut ref_counts = [PartCounts::default(); 6];
    let start_frame = sim.frame_count() / 4;
    for k in 0..frames {
        let frame = start_frame + 2 * k;
        // Two frames so the motion feature has a previous one.
        for f in [frame - 1, frame] {
            sim.render(camera, f, true, &mut scratch, &mut raw);
            // Sizes come from the same booth: the remap cannot fail.
            let _ = remap.remap(&raw, 3, &mut und);
            let feature = plugin.process(&und)?;
            maps.build(feature, view.width_px as usize);
        }
        let truth = sim.truth(frame).joints_mm;
        let dims = BodyDims::from_height(sim.dims.height_mm, &booth.file.body.proportions);
        let base = UpperBodyPose::from_joints(&truth);
        for _ in 0..particles {
            let mut pose = base;
            pose.head_mm += glam::DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 30.0;
            for side in ww_model::body::Side::BOTH {
                let jitter = |rng: &mut Rng, q: glam::DQuat| {
                    let d =
                        ww_model::quat::from_rotation_vector(glam::DVec3::new(0.0, rng.normal(), rng.normal()) * 0.15);
                    q * d
                };
                let a = pose.arm_mut(side);
                a.shoulder = limits.shoulder(side).clamp(jitter(&mut rng, a.shoulder));
                a.elbow = limits.elbow(side).clamp(jitter(&mut rng, a.elbow));
            }
            let g = forward(&dims, &pose);
            let t = Instant::now();
            scorer.score_particle(&maps, &g.parts, false, &mut fast_counts);
            fast_s += t.elapsed().as_secs_f64();
            let t = Instant::now();
            reference::score_particle(&scorer, &maps, &g.parts, false, &mut ref_counts);
            ref_s += t.elapsed().as_secs_f64();
            identical &= fast_counts == ref_counts;
            parts += g.parts.len();
        }
    }
    Ok(ScoringBench {
        parts,
        fast_us: fast_s * 1e6 / parts as f64,
        reference_us: ref_s * 1e6 / parts as f64,
        identical,
    })
}
