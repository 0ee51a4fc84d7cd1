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
    /// Arm hypotheses (a left arm with the shared head and shoulders, with occlusion, as in
    /// the tracker's arm rounds): fast scorer, microseconds per hypothesis.
    pub arm_fast_us: f64,
    /// The same, per-pixel reference.
    pub arm_reference_us: f64,
    /// The distance transform of a frame's edges, unbounded reference, milliseconds.
    pub dt_exact_ms: f64,
    /// The same capped at the booth's distance cap, as the scoring maps build it.
    pub dt_capped_ms: f64,
    /// A frame's preparation in the agent, milliseconds: undistortion, the plugin, the maps.
    pub frame_ms: [f64; 3],
    /// Whether every count agreed.
    pub identical: bool,
}

impl ScoringBench {
    /// Reference time over fast time.
    pub fn ratio(&self) -> f64 {
        self.reference_us / self.fast_us
    }

    /// Reference time over fast time for arm hypotheses.
    pub fn arm_ratio(&self) -> f64 {
        self.arm_reference_us / self.arm_fast_us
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

/// Passes over each frame's arm hypotheses the fast scorer is timed over.
const ARM_PASSES: usize = 20;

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
    // Its own scorer, as an agent scoring one round: the shared parts stay from one hypothesis to the next.
    let mut arm_scorer = Scorer::new(&view);
    let (w, h) = sim.frame_size(camera);
    let mut raw = vec![0u8; w * h * 3];
    let mut und = vec![0u8; view.width_px as usize * view.height_px as usize * 3];
    let mut scratch = SimScratch::default();
    let mut maps = FeatureMaps::new(booth.file.agent.distance_cap_px, booth.file.agent.edge_tolerance_px);
    let mut rng = Rng::new(17);
    let (mut fast_s, mut ref_s, mut parts, mut identical) = (0.0, 0.0, 0usize, true);
    let mut fast_counts = [PartCounts::default(); 6];
    let mut ref_counts = [PartCounts::default(); 6];
    let (mut arm_fast_s, mut arm_ref_s, mut arms) = (0.0, 0.0, 0usize);
    let mut arm_hypotheses = Vec::with_capacity(particles);
    let (mut dt_exact_s, mut dt_capped_s, mut dt_scratch) = (0.0, 0.0, ww_scoring::dt::DtScratch::default());
    let mut frame_s = [0.0; 3];
    let mut squared = vec![0u32; view.width_px as usize * view.height_px as usize];
    let start_frame = sim.frame_count() / 4;
    for k in 0..frames {
        let frame = start_frame + 2 * k;
        // Two frames so the motion feature has a previous one.
        for f in [frame - 1, frame] {
            sim.render(camera, f, true, &mut scratch, &mut raw);
            // Sizes come from the same booth: the remap cannot fail.
            let t = Instant::now();
            let _ = remap.remap(&raw, 3, &mut und);
            frame_s[0] += t.elapsed().as_secs_f64();
            let t = Instant::now();
            let feature = plugin.process(&und)?;
            frame_s[1] += t.elapsed().as_secs_f64();
            let t = Instant::now();
            maps.build(feature, view.width_px as usize);
            frame_s[2] += t.elapsed().as_secs_f64();
            let edges: Vec<u8> = feature.iter().map(|&f| u8::from(f == ww_scoring::maps::EDGE)).collect();
            let (exact, capped, agree) =
                time_transforms(&edges, view.width_px as usize, maps.cap_px(), &mut squared, &mut dt_scratch);
            dt_exact_s += exact;
            dt_capped_s += capped;
            identical &= agree;
        }
        let truth = sim.truth(frame).joints_mm;
        let dims = BodyDims::from_height(sim.dims.height_mm, &booth.file.body.proportions);
        let base = UpperBodyPose::from_joints(&truth);
        let root = forward(&dims, &base);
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
            arm_hypotheses.push([root.parts[0], root.parts[1], g.parts[2], g.parts[4]]);
        }
        // A round of arm hypotheses, all by the fast scorer, then all by the reference (apart,
        // so neither evicts the other's data between hypotheses).
        // The fast round is timed over several passes: one takes only a few milliseconds.
        let mut fast_arm = Vec::with_capacity(arm_hypotheses.len());
        let t = Instant::now();
        for _ in 0..ARM_PASSES {
            fast_arm.clear();
            for arm in &arm_hypotheses {
                let body = arm_scorer.score_particle(&maps, arm, true, &mut fast_counts[..4]);
                fast_arm.push((fast_counts, body));
            }
        }
        arm_fast_s += t.elapsed().as_secs_f64() / ARM_PASSES as f64;
        let t = Instant::now();
        for (arm, (fast, fast_body)) in arm_hypotheses.iter().zip(&fast_arm) {
            let body = reference::score_particle(&arm_scorer, &maps, arm, true, &mut ref_counts[..4]);
            identical &= fast[..4] == ref_counts[..4] && *fast_body == body;
        }
        arm_ref_s += t.elapsed().as_secs_f64();
        arms += arm_hypotheses.len();
        arm_hypotheses.clear();
    }
    Ok(ScoringBench {
        parts,
        fast_us: fast_s * 1e6 / parts as f64,
        reference_us: ref_s * 1e6 / parts as f64,
        arm_fast_us: arm_fast_s * 1e6 / arms as f64,
        arm_reference_us: arm_ref_s * 1e6 / arms as f64,
        dt_exact_ms: dt_exact_s * 1e3 / (2 * frames) as f64,
        dt_capped_ms: dt_capped_s * 1e3 / (2 * frames) as f64,
        frame_ms: frame_s.map(|t| t * 1e3 / (2 * frames) as f64),
        identical,
    })
}

/// Seconds of the exact and the capped distance transform of `edges`, and whether they agree
/// up to the cap.
fn time_transforms(
    edges: &[u8],
    width: usize,
    cap_px: u16,
    out: &mut [u32],
    scratch: &mut ww_scoring::dt::DtScratch,
) -> (f64, f64, bool) {
    let t = Instant::now();
    ww_scoring::dt::squared_distance(edges, width, out, scratch);
    let exact_s = t.elapsed().as_secs_f64();
    let limit = u32::from(cap_px).pow(2);
    let exact: Vec<u32> = out.iter().map(|&d| d.min(limit + 1)).collect();
    let t = Instant::now();
    ww_scoring::dt::capped_squared_distance(edges, width, cap_px, out, scratch);
    let capped_s = t.elapsed().as_secs_f64();
    let agree = out.iter().zip(&exact).all(|(&c, &e)| c.min(limit + 1) == e);
    (exact_s, capped_s, agree)
}
