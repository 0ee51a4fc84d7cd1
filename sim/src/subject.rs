//! The simulated person: sizes (da Vinci's arm and head lengths with the scenario's overrides,
//! anthropometric heights for the rest), the pose state motions produce, and the full-body
//! skeleton built from it. Independent of the tracker's six-ellipsoid model.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};
use ww_model::body::{Joints, Side};

use crate::scenario::SubjectSpec;

/// The subject's segment sizes, mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SubjectDims {
    /// Standing height.
    pub height_mm: f64,
    /// Shoulder joint to shoulder joint.
    pub shoulder_width_mm: f64,
    /// Shoulder to elbow.
    pub upper_arm_mm: f64,
    /// Elbow to wrist.
    pub forearm_mm: f64,
    /// Wrist to fingertip.
    pub hand_mm: f64,
    /// Chin to crown.
    pub head_mm: f64,
    /// Base of the neck to the head centre.
    pub neck_to_head_mm: f64,
    /// Base of the neck down to the shoulder line.
    pub shoulder_drop_mm: f64,
    /// Hip-joint centre to the base of the neck.
    pub torso_mm: f64,
    /// Hip joint to hip joint.
    pub hip_width_mm: f64,
    /// Hip to knee.
    pub thigh_mm: f64,
    /// Knee to ankle.
    pub shin_mm: f64,
    /// Ankle above the floor.
    pub ankle_mm: f64,
}

impl SubjectDims {
    /// Sizes for a scenario's subject.
    pub fn of(s: &SubjectSpec) -> Self {
        let h = s.height_mm;
        let head = s.head_mm.unwrap_or(h / 8.0);
        // Anthropometric heights above the floor (fractions of H): base of the neck 0.83,
        // shoulder joints 0.815, hip joints 0.53, knees 0.285, ankles 0.039.
        Self {
            height_mm: h,
            shoulder_width_mm: s.shoulder_width_mm.unwrap_or(h / 4.0),
            upper_arm_mm: s.upper_arm_mm.unwrap_or(h / 8.0),
            forearm_mm: s.forearm_mm.unwrap_or(0.15 * h),
            hand_mm: s.hand_mm.unwrap_or(h / 10.0),
            head_mm: head,
            neck_to_head_mm: (h - 0.5 * head) - 0.83 * h,
            shoulder_drop_mm: 0.015 * h,
            torso_mm: 0.30 * h,
            hip_width_mm: 0.18 * h,
            thigh_mm: 0.245 * h,
            shin_mm: 0.246 * h,
            ankle_mm: 0.039 * h,
        }
    }

    /// Elbow to the palm centre along the forearm (the point the tracker reports).
    pub fn palm_from_elbow_mm(&self) -> f64 {
        self.forearm_mm + 0.5 * self.hand_mm
    }

    /// Height of the hip joints when standing straight.
    pub fn standing_pelvis_mm(&self) -> f64 {
        self.ankle_mm + self.thigh_mm + self.shin_mm
    }
}

/// One arm's bone directions, world frame, unit length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmDirs {
    /// Shoulder to elbow.
    pub upper: DVec3,
    /// Elbow to wrist (and on to the palm: the wrist is straight).
    pub fore: DVec3,
}

/// One leg's bone directions, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegDirs {
    /// Hip to knee.
    pub thigh: DVec3,
    /// Knee to ankle.
    pub shin: DVec3,
}

impl LegDirs {
    /// Straight down.
    pub const STRAIGHT: LegDirs = LegDirs { thigh: DVec3::NEG_Y, shin: DVec3::NEG_Y };
}

/// What a motion gives for one instant: the root, facing and bone directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Feet centre on the floor (x, z; y ignored), mm: where the pelvis stands over.
    pub root_mm: DVec3,
    /// Facing; 0 looks at the screen (-z).
    pub yaw_rad: f64,
    /// Hip-joint centre to the base of the neck, world.
    pub torso_dir: DVec3,
    /// Base of the neck to the head centre, world.
    pub head_dir: DVec3,
    /// Left then right arm.
    pub arms: [ArmDirs; 2],
    /// Left then right leg.
    pub legs: [LegDirs; 2],
    /// Extra pelvis height over the standing one (negative for a crouch), mm.
    pub pelvis_raise_mm: f64,
}

/// The yaw frame: torso -> world rotation about the vertical.
pub fn yaw_rotation(yaw_rad: f64) -> DQuat {
    DQuat::from_rotation_y(yaw_rad)
}

/// Every point of the full-body skeleton, world mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Skeleton {
    /// The ten joints the ground truth reports.
    pub joints: Joints,
    /// Hip-joint centre.
    pub pelvis: DVec3,
    /// Left and right hip joints.
    pub hips: [DVec3; 2],
    /// Left and right knees.
    pub knees: [DVec3; 2],
    /// Left and right ankles.
    pub ankles: [DVec3; 2],
    /// Torso frame -> world (yaw, then the lean that takes up onto `torso_dir`).
    pub torso_rotation: DQuat,
    /// Head frame -> world.
    pub head_rotation: DQuat,
    /// Forearm directions, left then right.
    pub fore_dirs: [DVec3; 2],
    /// Palm normals (the bend plane's normal, or the torso's forward when straight).
    pub palm_normals: [DVec3; 2],
    /// Facing direction on the floor.
    pub forward: DVec3,
}

impl Skeleton {
    /// Builds the skeleton: lengths from `dims`, directions from `state`.
    pub fn build(dims: &SubjectDims, state: &BodyState) -> Self {
        let yaw = yaw_rotation(state.yaw_rad);
        let lean = DQuat::from_rotation_arc(DVec3::Y, state.torso_dir.normalize());
        let torso_rotation = lean * yaw;
        let forward = yaw * DVec3::NEG_Z;
        // The pelvis stands on the lower leg: the feet stay on the floor.
        let drop = |l: &LegDirs| -(l.thigh.y * dims.thigh_mm + l.shin.y * dims.shin_mm);
        let leg_height = drop(&state.legs[0]).max(drop(&state.legs[1]));
        let pelvis = DVec3::new(state.root_mm.x, dims.ankle_mm + leg_height + state.pelvis_raise_mm, state.root_mm.z);
        let neck = pelvis + state.torso_dir.normalize() * dims.torso_mm;
        let head = neck + state.head_dir.normalize() * dims.neck_to_head_mm;
        let head_rotation = DQuat::from_rotation_arc(DVec3::Y, state.head_dir.normalize()) * yaw;
        let mut shoulders = [DVec3::ZERO; 2];
        let mut elbows = [DVec3::ZERO; 2];
        let mut wrists = [DVec3::ZERO; 2];
        let mut palms = [DVec3::ZERO; 2];
        let mut fore_dirs = [DVec3::ZERO; 2];
        let mut palm_normals = [DVec3::ZERO; 2];
        for side in Side::BOTH {
            let i = side.index();
            let arm = &state.arms[i];
            let (upper, fore) = (arm.upper.normalize(), arm.fore.normalize());
            shoulders[i] = neck
                + torso_rotation
                    * (side.rest_direction() * (0.5 * dims.shoulder_width_mm)
                        - DVec3::new(0.0, dims.shoulder_drop_mm, 0.0));
            elbows[i] = shoulders[i] + upper * dims.upper_arm_mm;
            wrists[i] = elbows[i] + fore * dims.forearm_mm;
            palms[i] = wrists[i] + fore * (0.5 * dims.hand_mm);
            fore_dirs[i] = fore;
            let bend = upper.cross(fore);
            palm_normals[i] = if bend.length() > 0.05 {
                bend.normalize()
            } else {
                // Straight arm: the palm faces the body's side.
                (torso_rotation * side.rest_direction()).cross(fore).cross(fore).normalize_or(DVec3::X)
            };
        }
        let mut hips = [DVec3::ZERO; 2];
        let mut knees = [DVec3::ZERO; 2];
        let mut ankles = [DVec3::ZERO; 2];
        for side in Side::BOTH {
            let i = side.index();
            hips[i] = pelvis + yaw * (side.rest_direction() * (0.5 * dims.hip_width_mm));
            knees[i] = hips[i] + state.legs[i].thigh.normalize() * dims.thigh_mm;
            ankles[i] = knees[i] + state.legs[i].shin.normalize() * dims.shin_mm;
        }
        let joints = Joints {
            head,
            neck,
            left_shoulder: shoulders[0],
            left_elbow: elbows[0],
            left_wrist: wrists[0],
            left_palm: palms[0],
            right_shoulder: shoulders[1],
            right_elbow: elbows[1],
            right_wrist: wrists[1],
            right_palm: palms[1],
        };
        Self { joints, pelvis, hips, knees, ankles, torso_rotation, head_rotation, fore_dirs, palm_normals, forward }
    }
}

/// Two-bone inverse kinematics: the elbow for a palm target, with the elbow bent toward `pole`.
/// Unreachable targets straighten the arm toward them.
pub fn solve_arm(shoulder: DVec3, target: DVec3, upper_mm: f64, lower_mm: f64, pole: DVec3) -> ArmDirs {
    let to = target - shoulder;
    let dist = to.length().max(1e-6);
    let dir = to / dist;
    let reach = upper_mm + lower_mm;
    if dist >= reach * 0.9999 {
        return ArmDirs { upper: dir, fore: dir };
    }
    let dist = dist.max((upper_mm - lower_mm).abs() + 1e-3);
    // Angle at the shoulder between the target direction and the upper arm.
    let cos_a = ((upper_mm * upper_mm + dist * dist - lower_mm * lower_mm) / (2.0 * upper_mm * dist)).clamp(-1.0, 1.0);
    let sin_a = (1.0 - cos_a * cos_a).sqrt();
    let bend = (pole - dir * pole.dot(dir)).normalize_or(dir.any_orthonormal_vector());
    let upper = (dir * cos_a + bend * sin_a).normalize();
    let elbow = shoulder + upper * upper_mm;
    let fore = (shoulder + dir * dist - elbow).normalize();
    ArmDirs { upper, fore }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(h: f64) -> SubjectSpec {
        toml::from_str(&format!("height_mm = {h}")).unwrap()
    }

    fn standing(dims: &SubjectDims) -> BodyState {
        let _ = dims;
        BodyState {
            root_mm: DVec3::new(0.0, 0.0, 1000.0),
            yaw_rad: 0.0,
            torso_dir: DVec3::Y,
            head_dir: DVec3::Y,
            arms: [ArmDirs { upper: DVec3::NEG_Y, fore: DVec3::NEG_Y }; 2],
            legs: [LegDirs::STRAIGHT; 2],
            pelvis_raise_mm: 0.0,
        }
    }

    #[test]
    fn standing_subject_has_anthropometric_heights() {
        let d = SubjectDims::of(&spec(1800.0));
        let s = Skeleton::build(&d, &standing(&d));
        assert!((s.joints.head.y - (1800.0 - 112.5)).abs() < 1e-9);
        assert!((s.joints.neck.y - 0.83 * 1800.0).abs() < 1e-9);
        assert!((s.joints.left_shoulder.y - 0.815 * 1800.0).abs() < 1e-9);
        assert!((s.pelvis.y - 0.53 * 1800.0).abs() < 1e-9);
        assert!(s.ankles[0].y > 0.0 && (s.ankles[0].y - d.ankle_mm).abs() < 1e-9);
        assert!(s.joints.left_shoulder.x < 0.0, "the left side is -x when facing the screen");
        assert!(((s.joints.left_palm - s.joints.left_elbow).length() - d.palm_from_elbow_mm()).abs() < 1e-9);
    }

    #[test]
    fn overrides_change_the_segments() {
        let mut sp = spec(1950.0);
        sp.forearm_mm = Some(0.15 * 1950.0 * 1.15);
        let d = SubjectDims::of(&sp);
        assert!((d.forearm_mm - 336.375).abs() < 1e-9);
        assert!((d.upper_arm_mm - 243.75).abs() < 1e-9);
    }

    #[test]
    fn ik_reaches_reachable_targets_and_bends_toward_the_pole() {
        let s = DVec3::new(200.0, 1400.0, 1000.0);
        let target = DVec3::new(250.0, 1300.0, 700.0);
        let a = solve_arm(s, target, 220.0, 350.0, DVec3::new(1.0, -1.0, 0.0));
        let elbow = s + a.upper * 220.0;
        assert!((elbow + a.fore * 350.0 - target).length() < 1e-6);
        assert!((elbow - s).dot(DVec3::new(1.0, -1.0, 0.0)) > 0.0);
        let far = solve_arm(s, DVec3::new(2000.0, 1400.0, 1000.0), 220.0, 350.0, DVec3::NEG_Y);
        assert!((far.upper - DVec3::X).length() < 1e-9 && (far.fore - DVec3::X).length() < 1e-9);
    }
}
