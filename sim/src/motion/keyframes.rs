//! Keyframed motion: elbow and palm targets (and optionally head and root) at given times,
//! interpolated smoothly. Each bone points toward its target; the subject's lengths are kept.

use glam::DVec3;

use super::{catmull_rom, standing_shoulders};
use crate::scenario::{Keyframe, SubjectSpec};
use crate::subject::{ArmDirs, BodyState, LegDirs, SubjectDims};

/// Interpolated keyframes.
#[derive(Debug, Clone)]
pub struct KeyframeMotion {
    times: Vec<f64>,
    elbows: [Vec<DVec3>; 2],
    palms: [Vec<DVec3>; 2],
    heads: Option<Vec<DVec3>>,
    roots: Vec<DVec3>,
    yaw_rad: f64,
    dims: SubjectDims,
}

impl KeyframeMotion {
    /// From validated keyframes (times strictly increasing).
    pub fn new(frames: &[Keyframe], subject: &SubjectSpec, dims: SubjectDims) -> Self {
        let v = DVec3::from_array;
        let start_root = DVec3::new(subject.position_mm[0], 0.0, subject.position_mm[2]);
        // A keyframe without a root keeps the previous one.
        let mut root = start_root;
        let roots = frames
            .iter()
            .map(|k| {
                if let Some(r) = k.root_mm {
                    root = DVec3::new(r[0], 0.0, r[2]);
                }
                root
            })
            .collect();
        // Heads: all or nothing, so that the interpolation is well defined.
        let heads = frames.iter().map(|k| k.head_mm.map(v)).collect::<Option<Vec<_>>>();
        Self {
            times: frames.iter().map(|k| k.t_s).collect(),
            elbows: [
                frames.iter().map(|k| v(k.left_elbow_mm)).collect(),
                frames.iter().map(|k| v(k.right_elbow_mm)).collect(),
            ],
            palms: [
                frames.iter().map(|k| v(k.left_palm_mm)).collect(),
                frames.iter().map(|k| v(k.right_palm_mm)).collect(),
            ],
            heads,
            roots,
            yaw_rad: subject.yaw_deg.to_radians(),
            dims,
        }
    }

    /// The body at `t_s`.
    pub fn state_at(&self, t_s: f64) -> BodyState {
        let root = catmull_rom(&self.times, &self.roots, t_s);
        let shoulders = standing_shoulders(&self.dims, root, self.yaw_rad);
        let arms = [0, 1].map(|i| {
            let elbow_target = catmull_rom(&self.times, &self.elbows[i], t_s);
            let palm_target = catmull_rom(&self.times, &self.palms[i], t_s);
            let upper = (elbow_target - shoulders[i]).normalize_or(DVec3::NEG_Y);
            let elbow = shoulders[i] + upper * self.dims.upper_arm_mm;
            ArmDirs { upper, fore: (palm_target - elbow).normalize_or(upper) }
        });
        let head_dir = match &self.heads {
            Some(heads) => {
                let neck = DVec3::new(root.x, self.dims.standing_pelvis_mm() + self.dims.torso_mm, root.z);
                (catmull_rom(&self.times, heads, t_s) - neck).normalize_or(DVec3::Y)
            }
            None => DVec3::Y,
        };
        BodyState {
            root_mm: root,
            yaw_rad: self.yaw_rad,
            torso_dir: DVec3::Y,
            head_dir,
            arms,
            legs: [LegDirs::STRAIGHT; 2],
            pelvis_raise_mm: 0.0,
        }
    }
}
