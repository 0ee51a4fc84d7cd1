//! Recorded motion (BVH or CSV) as tracks of named joints, retargeted onto the subject: the
//! clip gives the root's path, the facing and every bone's direction; the subject's own bone
//! lengths give the skeleton.

use std::collections::BTreeMap;

use glam::{DQuat, DVec3};

use crate::scenario::JointMapSpec;
use crate::subject::{ArmDirs, BodyState, LegDirs};

/// The joints a clip can provide.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum SemanticJoint {
    /// Pelvis / hip centre.
    Hips,
    /// Base of the neck.
    Neck,
    /// Head.
    Head,
    /// Left shoulder joint.
    LeftShoulder,
    /// Left elbow.
    LeftElbow,
    /// Left wrist.
    LeftWrist,
    /// Right shoulder joint.
    RightShoulder,
    /// Right elbow.
    RightElbow,
    /// Right wrist.
    RightWrist,
    /// Left hip joint.
    LeftHip,
    /// Left knee.
    LeftKnee,
    /// Left ankle.
    LeftAnkle,
    /// Right hip joint.
    RightHip,
    /// Right knee.
    RightKnee,
    /// Right ankle.
    RightAnkle,
}

/// Number of [`SemanticJoint`]s.
pub const SEMANTIC_JOINTS: usize = 15;

impl SemanticJoint {
    /// All joints, in index order.
    pub const ALL: [SemanticJoint; SEMANTIC_JOINTS] = [
        SemanticJoint::Hips,
        SemanticJoint::Neck,
        SemanticJoint::Head,
        SemanticJoint::LeftShoulder,
        SemanticJoint::LeftElbow,
        SemanticJoint::LeftWrist,
        SemanticJoint::RightShoulder,
        SemanticJoint::RightElbow,
        SemanticJoint::RightWrist,
        SemanticJoint::LeftHip,
        SemanticJoint::LeftKnee,
        SemanticJoint::LeftAnkle,
        SemanticJoint::RightHip,
        SemanticJoint::RightKnee,
        SemanticJoint::RightAnkle,
    ];

    /// The joints a BVH joint map must name.
    pub const REQUIRED: [SemanticJoint; 9] = [
        SemanticJoint::Hips,
        SemanticJoint::Neck,
        SemanticJoint::Head,
        SemanticJoint::LeftShoulder,
        SemanticJoint::LeftElbow,
        SemanticJoint::LeftWrist,
        SemanticJoint::RightShoulder,
        SemanticJoint::RightElbow,
        SemanticJoint::RightWrist,
    ];

    /// The name used in joint-map tables.
    pub fn name(self) -> &'static str {
        match self {
            SemanticJoint::Hips => "hips",
            SemanticJoint::Neck => "neck",
            SemanticJoint::Head => "head",
            SemanticJoint::LeftShoulder => "left_shoulder",
            SemanticJoint::LeftElbow => "left_elbow",
            SemanticJoint::LeftWrist => "left_wrist",
            SemanticJoint::RightShoulder => "right_shoulder",
            SemanticJoint::RightElbow => "right_elbow",
            SemanticJoint::RightWrist => "right_wrist",
            SemanticJoint::LeftHip => "left_hip",
            SemanticJoint::LeftKnee => "left_knee",
            SemanticJoint::LeftAnkle => "left_ankle",
            SemanticJoint::RightHip => "right_hip",
            SemanticJoint::RightKnee => "right_knee",
            SemanticJoint::RightAnkle => "right_ankle",
        }
    }

    /// Index into joint arrays.
    pub fn index(self) -> usize {
        self as usize
    }

    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|j| j.name() == name)
    }
}

const CMU: [(&str, &str); 15] = [
    ("hips", "Hips"),
    ("neck", "Neck"),
    ("head", "Head"),
    ("left_shoulder", "LeftArm"),
    ("left_elbow", "LeftForeArm"),
    ("left_wrist", "LeftHand"),
    ("right_shoulder", "RightArm"),
    ("right_elbow", "RightForeArm"),
    ("right_wrist", "RightHand"),
    ("left_hip", "LeftUpLeg"),
    ("left_knee", "LeftLeg"),
    ("left_ankle", "LeftFoot"),
    ("right_hip", "RightUpLeg"),
    ("right_knee", "RightLeg"),
    ("right_ankle", "RightFoot"),
];

const CC_BASE: [(&str, &str); 15] = [
    ("hips", "CC_Base_Hip"),
    ("neck", "CC_Base_NeckTwist01"),
    ("head", "CC_Base_Head"),
    ("left_shoulder", "CC_Base_L_Upperarm"),
    ("left_elbow", "CC_Base_L_Forearm"),
    ("left_wrist", "CC_Base_L_Hand"),
    ("right_shoulder", "CC_Base_R_Upperarm"),
    ("right_elbow", "CC_Base_R_Forearm"),
    ("right_wrist", "CC_Base_R_Hand"),
    ("left_hip", "CC_Base_L_Thigh"),
    ("left_knee", "CC_Base_L_Calf"),
    ("left_ankle", "CC_Base_L_Foot"),
    ("right_hip", "CC_Base_R_Thigh"),
    ("right_knee", "CC_Base_R_Calf"),
    ("right_ankle", "CC_Base_R_Foot"),
];

/// Resolves a joint map (preset or table) into our joints -> clip joint names. Errors name the
/// missing or unknown joint.
pub fn joint_map(spec: &JointMapSpec) -> Result<BTreeMap<SemanticJoint, String>, String> {
    let pairs: Vec<(String, String)> = match spec {
        JointMapSpec::Preset(p) => {
            let table: &[(&str, &str)] = match p.as_str() {
                "cmu" => &CMU,
                "cc_base" => &CC_BASE,
                other => return Err(format!("unknown preset {other:?}; use \"cmu\", \"cc_base\" or a table")),
            };
            table.iter().map(|(a, b)| ((*a).to_owned(), (*b).to_owned())).collect()
        }
        JointMapSpec::Table(t) => t.iter().map(|(a, b)| (a.clone(), b.clone())).collect(),
    };
    let mut map = BTreeMap::new();
    for (ours, theirs) in pairs {
        let joint = SemanticJoint::from_name(&ours).ok_or_else(|| {
            let known: Vec<&str> = SemanticJoint::ALL.iter().map(|j| j.name()).collect();
            format!("unknown joint {ours:?}; known joints: {}", known.join(", "))
        })?;
        map.insert(joint, theirs);
    }
    for required in SemanticJoint::REQUIRED {
        if !map.contains_key(&required) {
            return Err(format!("joint {:?} is missing from the map", required.name()));
        }
    }
    Ok(map)
}

/// Positions of the semantic joints over time, in the clip's own units and frame.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTrack {
    /// Time of each frame, s, increasing.
    pub times_s: Vec<f64>,
    /// Per frame, per [`SemanticJoint`] index, the position (absent joints stay `None`).
    pub frames: Vec<[Option<DVec3>; SEMANTIC_JOINTS]>,
}

/// How a clip is placed in the booth: `p' = R_y(yaw) (scale p) + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Clip units to mm.
    pub scale: f64,
    /// Offset after turning, mm.
    pub offset_mm: DVec3,
    /// Turn about the vertical.
    pub yaw_rad: f64,
}

/// A retargeted clip.
#[derive(Debug, Clone)]
pub struct ClipMotion {
    track: JointTrack,
    placement: Placement,
    start_s: f64,
}

impl ClipMotion {
    /// A clip starting at `start_s` of its own time.
    pub fn new(track: JointTrack, placement: Placement, start_s: f64) -> Self {
        Self { track, placement, start_s }
    }

    /// Clip duration, s.
    pub fn duration_s(&self) -> f64 {
        self.track.times_s.last().copied().unwrap_or(0.0) - self.track.times_s.first().copied().unwrap_or(0.0)
    }

    fn joints_at(&self, t_s: f64) -> [Option<DVec3>; SEMANTIC_JOINTS] {
        let (times, frames) = (&self.track.times_s, &self.track.frames);
        let t = self.track.times_s[0] + self.start_s + t_s;
        let j = times.partition_point(|&x| x <= t).clamp(1, frames.len().max(2) - 1).min(frames.len() - 1);
        let i = j.saturating_sub(1);
        let span = times[j] - times[i];
        let w = if span > 0.0 { ((t - times[i]) / span).clamp(0.0, 1.0) } else { 0.0 };
        let turn = DQuat::from_rotation_y(self.placement.yaw_rad);
        let place = |p: DVec3| turn * (p * self.placement.scale) + self.placement.offset_mm;
        std::array::from_fn(|k| match (frames[i][k], frames[j][k]) {
            (Some(a), Some(b)) => Some(place(a.lerp(b, w))),
            (Some(a), None) => Some(place(a)),
            _ => None,
        })
    }

    /// The retargeted body at `t_s` seconds from the scenario's start.
    pub fn state_at(&self, t_s: f64) -> BodyState {
        use SemanticJoint as J;
        let p = self.joints_at(t_s);
        let get = |j: J| p[j.index()];
        let dir = |a: J, b: J, fallback: DVec3| match (get(a), get(b)) {
            (Some(a), Some(b)) => (b - a).normalize_or(fallback),
            _ => fallback,
        };
        let neck = get(J::Neck).unwrap_or(DVec3::ZERO);
        let root = get(J::Hips).unwrap_or(neck);
        let across = match (get(J::LeftShoulder), get(J::RightShoulder)) {
            (Some(l), Some(r)) => r - l,
            _ => DVec3::X,
        };
        let yaw_rad = (-across.z).atan2(across.x);
        let arm = |s: J, e: J, w: J| ArmDirs { upper: dir(s, e, DVec3::NEG_Y), fore: dir(e, w, DVec3::NEG_Y) };
        let leg = |h: J, k: J, a: J| LegDirs { thigh: dir(h, k, DVec3::NEG_Y), shin: dir(k, a, DVec3::NEG_Y) };
        BodyState {
            root_mm: DVec3::new(root.x, 0.0, root.z),
            yaw_rad,
            torso_dir: if get(J::Hips).is_some() { dir(J::Hips, J::Neck, DVec3::Y) } else { DVec3::Y },
            head_dir: dir(J::Neck, J::Head, DVec3::Y),
            arms: [
                arm(J::LeftShoulder, J::LeftElbow, J::LeftWrist),
                arm(J::RightShoulder, J::RightElbow, J::RightWrist),
            ],
            legs: [leg(J::LeftHip, J::LeftKnee, J::LeftAnkle), leg(J::RightHip, J::RightKnee, J::RightAnkle)],
            pelvis_raise_mm: 0.0,
        }
    }
}
