//! Forward kinematics of the upper-body model (section 4.2.2.2, eq. 19 to 23): from a pose to
//! the six world ellipsoids and the joint points. The pieces are exposed separately because the
//! decomposed filter scores one link of the chain at a time.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use super::{BodyDims, Side, UpperBodyPose};
use crate::quadric::Ellipsoid;

/// The root of the chain: head centre, neck joint and the torso's rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorsoFrame {
    /// Head centre, world mm.
    pub head_mm: DVec3,
    /// Neck joint (base of the neck), world mm.
    pub neck_mm: DVec3,
    /// Torso -> world rotation (yaw only): the frame the arms' swings are measured in.
    pub rotation: DQuat,
    /// The yaw and the two leans: the frame the neck, the shoulder line and the chest hang in.
    pub lean_rotation: DQuat,
}

impl TorsoFrame {
    /// Eq. 19: the neck joint hangs below the head centre; the torso turns by `yaw_rad`. A
    /// forward lean (`lean_rad` > 0) tips the neck and the shoulder line back under a head held
    /// forward, as a boxer's guard does (the thesis's model is upright: 0).
    pub fn new(dims: &BodyDims, head_mm: DVec3, yaw_rad: f64, lean_rad: f64) -> Self {
        Self::leaning(dims, head_mm, yaw_rad, lean_rad, 0.0)
    }

    /// [`Self::new`] with a sideways lean too: `side_lean_rad` > 0 tips the neck and the
    /// shoulder line toward the torso's +x (the user's right) under the head, as a head swayed
    /// to the left over the hips does; the shoulder line tilts with it.
    pub fn leaning(dims: &BodyDims, head_mm: DVec3, yaw_rad: f64, lean_rad: f64, side_lean_rad: f64) -> Self {
        let rotation = DQuat::from_rotation_y(yaw_rad);
        // The torso frame faces -z, so a rotation by -lean about x moves what hangs below back (+z).
        // The sideways lean turns the forward-leaning torso about its front-to-back axis (z):
        // what hangs below (-y) swings toward +x, and the shoulder line rolls but keeps its
        // yaw, so the yaw stays the shoulder line's (`torso_angles`). Upright sideways, no
        // third factor: the frame keeps the bits it had before the sideways lean.
        let lean_rotation = if side_lean_rad == 0.0 {
            rotation * DQuat::from_rotation_x(-lean_rad)
        } else {
            rotation * DQuat::from_rotation_z(side_lean_rad) * DQuat::from_rotation_x(-lean_rad)
        };
        let neck_mm = head_mm - lean_rotation * DVec3::new(0.0, dims.neck_drop_mm, 0.0);
        Self { head_mm, neck_mm, rotation, lean_rotation }
    }

    /// Eq. 20: a shoulder joint, offset from the neck joint in the torso frame.
    pub fn shoulder_mm(&self, dims: &BodyDims, side: Side) -> DVec3 {
        let offset =
            side.rest_direction() * (0.5 * dims.shoulder_width_mm) - DVec3::new(0.0, dims.shoulder_drop_mm, 0.0);
        self.neck_mm + self.lean_rotation * offset
    }

    /// Eq. 21: the head ellipsoid, centred on the head centre.
    pub fn head_part(&self, dims: &BodyDims) -> Ellipsoid {
        Ellipsoid {
            centre_mm: self.head_mm,
            semi_axes_mm: DVec3::new(dims.head_width_mm, dims.head_height_mm, dims.head_depth_mm) * 0.5,
            rotation: self.rotation,
        }
    }

    /// The head ellipsoid moved up by a head's height: the space right above the head, where a
    /// silhouette has nothing (the root's "nothing above the head" term).
    pub fn above_head_part(&self, dims: &BodyDims) -> Ellipsoid {
        let head = self.head_part(dims);
        Ellipsoid { centre_mm: head.centre_mm + self.rotation * DVec3::new(0.0, dims.head_height_mm, 0.0), ..head }
    }

    /// The flat ellipsoid across both shoulders, centred on the shoulder line.
    pub fn shoulders_part(&self, dims: &BodyDims) -> Ellipsoid {
        Ellipsoid {
            centre_mm: self.neck_mm - self.lean_rotation * DVec3::new(0.0, dims.shoulder_drop_mm, 0.0),
            semi_axes_mm: DVec3::new(
                0.5 * (dims.shoulder_width_mm + dims.upper_arm_width_mm),
                0.5 * dims.shoulders_height_mm,
                0.5 * dims.shoulders_depth_mm,
            ),
            rotation: self.lean_rotation,
        }
    }

    /// The chest below the shoulders ellipsoid, in the leaning frame: the upper trunk, wider
    /// than deep, so its outline turns with the torso. The shoulders ellipsoid alone is flat
    /// and thin, and a roll of it traded against a turn (docs/tracker.md, "Chest"); the chest
    /// outline below it tells the two apart. Sizes are shares of the body height (full width
    /// 0.19, height 0.18, depth 0.12; its centre 0.12 below the shoulders ellipsoid's).
    pub fn chest_part(&self, dims: &BodyDims) -> Ellipsoid {
        let h = dims.height_mm;
        let shoulders = self.shoulders_part(dims);
        Ellipsoid {
            centre_mm: shoulders.centre_mm - self.lean_rotation * DVec3::new(0.0, CHEST_BELOW * h, 0.0),
            semi_axes_mm: DVec3::new(CHEST_WIDTH, CHEST_HEIGHT, CHEST_DEPTH) * (0.5 * h),
            rotation: self.lean_rotation,
        }
    }
}

/// The chest ellipsoid's full width, height and depth, and its centre's drop below the
/// shoulders ellipsoid's centre, as shares of the body height ([`TorsoFrame::chest_part`]).
const CHEST_WIDTH: f64 = 0.19;
const CHEST_HEIGHT: f64 = 0.18;
const CHEST_DEPTH: f64 = 0.12;
const CHEST_BELOW: f64 = 0.12;

/// One arm segment: its ellipsoid, proximal and distal joints and its frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// The ellipsoid, rotating about `start_mm` (eq. 23's `z_bp`).
    pub part: Ellipsoid,
    /// Proximal joint, world mm.
    pub start_mm: DVec3,
    /// Distal end, world mm.
    pub end_mm: DVec3,
    /// Segment frame -> world; the rest direction maps onto the bone direction.
    pub frame: DQuat,
}

impl Segment {
    /// Unit bone direction.
    pub fn direction(&self) -> DVec3 {
        (self.end_mm - self.start_mm).normalize()
    }

    fn along(start_mm: DVec3, frame: DQuat, side: Side, length_mm: f64, width_mm: f64) -> Self {
        let dir = frame * side.rest_direction();
        Self {
            part: Ellipsoid {
                centre_mm: start_mm + dir * (0.5 * length_mm),
                semi_axes_mm: DVec3::new(0.5 * length_mm, 0.5 * width_mm, 0.5 * width_mm),
                rotation: frame,
            },
            start_mm,
            end_mm: start_mm + dir * length_mm,
            frame,
        }
    }
}

/// The upper arm from the shoulder joint (moved by `offset_mm` in the leaning torso frame, see
/// [`ArmPose::shoulder_offset_mm`](super::ArmPose)) with the shoulder's swing (torso frame).
pub fn upper_arm(torso: &TorsoFrame, dims: &BodyDims, side: Side, shoulder: DQuat, offset_mm: DVec3) -> Segment {
    let frame = (torso.rotation * shoulder).normalize();
    let start_mm = torso.shoulder_mm(dims, side) + torso.lean_rotation * offset_mm;
    Segment::along(start_mm, frame, side, dims.upper_arm_mm, dims.upper_arm_width_mm)
}

/// The lower arm (forearm and hand) from the elbow with the elbow's swing (upper-arm frame).
pub fn lower_arm(upper: &Segment, dims: &BodyDims, side: Side, elbow: DQuat) -> Segment {
    let frame = (upper.frame * elbow).normalize();
    Segment::along(upper.end_mm, frame, side, dims.lower_arm_mm(), dims.lower_arm_width_mm)
}

/// Points on a lower arm: wrist and palm centre.
pub fn wrist_and_palm(lower: &Segment, dims: &BodyDims) -> (DVec3, DVec3) {
    let dir = lower.direction();
    (lower.start_mm + dir * dims.forearm_mm, lower.start_mm + dir * dims.palm_from_elbow_mm())
}

/// The named joint points of the upper body, world mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joints {
    /// Head centre.
    pub head: DVec3,
    /// Base of the neck.
    pub neck: DVec3,
    /// Left shoulder joint.
    pub left_shoulder: DVec3,
    /// Left elbow.
    pub left_elbow: DVec3,
    /// Left wrist.
    pub left_wrist: DVec3,
    /// Left palm centre (the reported hand point).
    pub left_palm: DVec3,
    /// Right shoulder joint.
    pub right_shoulder: DVec3,
    /// Right elbow.
    pub right_elbow: DVec3,
    /// Right wrist.
    pub right_wrist: DVec3,
    /// Right palm centre.
    pub right_palm: DVec3,
}

/// Joint names, in the order of [`Joints`] and of the CSV columns.
pub const JOINT_NAMES: [&str; 10] = [
    "head",
    "neck",
    "left_shoulder",
    "left_elbow",
    "left_wrist",
    "left_palm",
    "right_shoulder",
    "right_elbow",
    "right_wrist",
    "right_palm",
];

impl Joints {
    /// The points in [`JOINT_NAMES`] order.
    pub fn to_array(&self) -> [DVec3; 10] {
        [
            self.head,
            self.neck,
            self.left_shoulder,
            self.left_elbow,
            self.left_wrist,
            self.left_palm,
            self.right_shoulder,
            self.right_elbow,
            self.right_wrist,
            self.right_palm,
        ]
    }

    /// From points in [`JOINT_NAMES`] order.
    pub fn from_array(p: [DVec3; 10]) -> Self {
        Self {
            head: p[0],
            neck: p[1],
            left_shoulder: p[2],
            left_elbow: p[3],
            left_wrist: p[4],
            left_palm: p[5],
            right_shoulder: p[6],
            right_elbow: p[7],
            right_wrist: p[8],
            right_palm: p[9],
        }
    }

    /// Shoulder, elbow and palm of one side.
    pub fn arm(&self, side: Side) -> (DVec3, DVec3, DVec3) {
        match side {
            Side::Left => (self.left_shoulder, self.left_elbow, self.left_palm),
            Side::Right => (self.right_shoulder, self.right_elbow, self.right_palm),
        }
    }

    /// The palm centre of one side.
    pub fn palm(&self, side: Side) -> DVec3 {
        self.arm(side).2
    }
}

/// The six body parts, in a fixed order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartId {
    /// Head ellipsoid.
    Head,
    /// Ellipsoid across both shoulders.
    Shoulders,
    /// Left upper arm.
    LeftUpperArm,
    /// Right upper arm.
    RightUpperArm,
    /// Left forearm with hand.
    LeftLowerArm,
    /// Right forearm with hand.
    RightLowerArm,
}

impl PartId {
    /// All parts, in index order.
    pub const ALL: [PartId; 6] = [
        PartId::Head,
        PartId::Shoulders,
        PartId::LeftUpperArm,
        PartId::RightUpperArm,
        PartId::LeftLowerArm,
        PartId::RightLowerArm,
    ];

    /// Index into [`BodyGeometry::parts`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The upper arm of a side.
    pub fn upper_arm(side: Side) -> Self {
        match side {
            Side::Left => PartId::LeftUpperArm,
            Side::Right => PartId::RightUpperArm,
        }
    }

    /// The lower arm of a side.
    pub fn lower_arm(side: Side) -> Self {
        match side {
            Side::Left => PartId::LeftLowerArm,
            Side::Right => PartId::RightLowerArm,
        }
    }
}

/// Everything forward kinematics gives for one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyGeometry {
    /// The joint points.
    pub joints: Joints,
    /// The six ellipsoids, indexed by [`PartId::index`].
    pub parts: [Ellipsoid; 6],
}

/// Forward kinematics of the whole chain.
pub fn forward(dims: &BodyDims, pose: &UpperBodyPose) -> BodyGeometry {
    let torso =
        TorsoFrame::leaning(dims, pose.head_mm, pose.torso_yaw_rad, pose.torso_lean_rad, pose.torso_side_lean_rad);
    let arm = |side: Side| {
        let a = pose.arm(side);
        let upper = upper_arm(&torso, dims, side, a.shoulder, a.shoulder_offset_mm);
        let lower = lower_arm(&upper, dims, side, a.elbow);
        let (wrist, palm) = wrist_and_palm(&lower, dims);
        (upper, lower, wrist, palm)
    };
    let (lu, ll, lw, lp) = arm(Side::Left);
    let (ru, rl, rw, rp) = arm(Side::Right);
    BodyGeometry {
        joints: Joints {
            head: torso.head_mm,
            neck: torso.neck_mm,
            left_shoulder: lu.start_mm,
            left_elbow: lu.end_mm,
            left_wrist: lw,
            left_palm: lp,
            right_shoulder: ru.start_mm,
            right_elbow: ru.end_mm,
            right_wrist: rw,
            right_palm: rp,
        },
        parts: [torso.head_part(dims), torso.shoulders_part(dims), lu.part, ru.part, ll.part, rl.part],
    }
}
