//! Motions: what the subject does over time. Every source ends in a [`BodyState`] (root,
//! facing, bone directions) that the subject's own bone lengths turn into a skeleton, so clips
//! and targets are retargeted onto the subject rather than copied.

pub(crate) mod bvh;
mod clip;
pub(crate) mod csv;
mod keyframes;
mod script;

pub use bvh::{Bvh, BvhError};
pub use clip::{ClipMotion, JointTrack, SemanticJoint, joint_map};
pub use csv::CsvError;
pub use keyframes::KeyframeMotion;
pub use script::ScriptMotion;

use glam::DVec3;
use thiserror::Error;

use crate::scenario::{MotionSpec, Scenario};
use crate::subject::{BodyState, SubjectDims, yaw_rotation};

/// Why a motion could not be set up.
#[derive(Debug, Error)]
pub enum MotionError {
    /// A BVH clip is unreadable or malformed.
    #[error(transparent)]
    Bvh(#[from] BvhError),
    /// A CSV file is unreadable or malformed.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// The joint map does not fit the clip.
    #[error("{path}: motion.joint_map: {problem}")]
    JointMap {
        /// The scenario file.
        path: String,
        /// What is missing or unknown.
        problem: String,
    },
}

/// A ready motion.
#[derive(Debug, Clone)]
pub enum Motion {
    /// Named actions.
    Script(ScriptMotion),
    /// Interpolated 3D targets.
    Keyframes(KeyframeMotion),
    /// A retargeted clip (BVH or CSV).
    Clip(ClipMotion),
}

impl Motion {
    /// Builds the scenario's motion for a subject of `dims` (reads clip files).
    pub fn new(scenario: &Scenario, dims: SubjectDims) -> Result<Self, MotionError> {
        let subject = &scenario.file.subject;
        Ok(match &scenario.file.motion {
            MotionSpec::Script { steps } => Motion::Script(ScriptMotion::new(steps, subject, dims)),
            MotionSpec::Keyframes { frames } => Motion::Keyframes(KeyframeMotion::new(frames, subject, dims)),
            MotionSpec::Bvh { path, joint_map: map, scale, offset_mm, yaw_deg, start_s } => {
                let file = scenario.resolve(path);
                let bvh = Bvh::load(&file)?;
                let map = joint_map(map)
                    .map_err(|problem| MotionError::JointMap { path: scenario.path.display().to_string(), problem })?;
                let tracks = bvh.tracks(&map).map_err(|problem| MotionError::JointMap {
                    path: scenario.path.display().to_string(),
                    problem: format!("{problem} (clip {})", file.display()),
                })?;
                let placement = clip::Placement {
                    scale: *scale,
                    offset_mm: DVec3::from_array(*offset_mm),
                    yaw_rad: yaw_deg.to_radians(),
                };
                Motion::Clip(ClipMotion::new(tracks, placement, *start_s))
            }
            MotionSpec::Csv { path, units, up, scale, offset_mm, yaw_deg } => {
                let file = scenario.resolve(path);
                let tracks = csv::load(&file, *units, *up)?;
                let placement = clip::Placement {
                    scale: *scale,
                    offset_mm: DVec3::from_array(*offset_mm),
                    yaw_rad: yaw_deg.to_radians(),
                };
                Motion::Clip(ClipMotion::new(tracks, placement, 0.0))
            }
        })
    }

    /// The body at `t_s` seconds from the scenario's start.
    pub fn state_at(&self, t_s: f64) -> BodyState {
        match self {
            Motion::Script(m) => m.state_at(t_s),
            Motion::Keyframes(m) => m.state_at(t_s),
            Motion::Clip(m) => m.state_at(t_s),
        }
    }
}

/// Both shoulder joints of an upright subject standing at `root` facing `yaw`.
pub(crate) fn standing_shoulders(dims: &SubjectDims, root: DVec3, yaw: f64) -> [DVec3; 2] {
    let neck = DVec3::new(root.x, dims.standing_pelvis_mm() + dims.torso_mm, root.z);
    let turn = yaw_rotation(yaw);
    [ww_model::body::Side::Left, ww_model::body::Side::Right].map(|side| {
        neck + turn
            * (side.rest_direction() * (0.5 * dims.shoulder_width_mm) - DVec3::new(0.0, dims.shoulder_drop_mm, 0.0))
    })
}

/// Catmull-Rom interpolation through `(t, value)` samples (held constant outside).
pub(crate) fn catmull_rom(times: &[f64], values: &[DVec3], t: f64) -> DVec3 {
    let n = times.len();
    if n == 1 || t <= times[0] {
        return values[0];
    }
    if t >= times[n - 1] {
        return values[n - 1];
    }
    let i = times.partition_point(|&x| x <= t) - 1;
    let (t1, t2) = (times[i], times[i + 1]);
    let u = (t - t1) / (t2 - t1);
    let p1 = values[i];
    let p2 = values[i + 1];
    // Tangents scaled to the uneven spacing; clamped at the ends.
    let m1 = if i == 0 { p2 - p1 } else { (p2 - values[i - 1]) * ((t2 - t1) / (t2 - times[i - 1])) };
    let m2 = if i + 2 >= n { p2 - p1 } else { (values[i + 2] - p1) * ((t2 - t1) / (times[i + 2] - t1)) };
    let (u2, u3) = (u * u, u * u * u);
    p1 * (2.0 * u3 - 3.0 * u2 + 1.0) + m1 * (u3 - 2.0 * u2 + u) + p2 * (-2.0 * u3 + 3.0 * u2) + m2 * (u3 - u2)
}
