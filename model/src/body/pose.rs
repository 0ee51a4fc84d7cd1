//! The pose state (section 4.2.1.2, simplified H-Anim chain): the head centre and torso yaw as
//! the root, two DOF per shoulder (upper-arm direction) and two per elbow (forearm direction
//! relative to the upper arm, which carries the upper arm's twist).

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::quat;

/// Which arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The user's left (world -x when facing the screen).
    Left,
    /// The user's right (world +x when facing the screen).
    Right,
}

impl Side {
    /// Both sides, left first.
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// The bone direction of this side's arm at rest (arms stretched sideways, T-pose), in the
    /// torso frame. Swings are measured from it.
    pub fn rest_direction(self) -> DVec3 {
        match self {
            Side::Left => DVec3::NEG_X,
            Side::Right => DVec3::X,
        }
    }

    /// Index in `[left, right]` arrays.
    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// `"left"` or `"right"`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// One arm: two swing rotations (no twist about their own rest axis), and where its shoulder
/// joint sits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArmPose {
    /// Torso frame -> upper-arm frame; takes the rest direction onto the upper-arm direction.
    pub shoulder: DQuat,
    /// Upper-arm frame -> forearm frame; takes the rest direction onto the forearm direction
    /// expressed in the upper-arm frame.
    pub elbow: DQuat,
    /// The shoulder joint's offset from where eq. 20 puts it, in the (leaning) torso frame, mm:
    /// the give of the shoulder girdle (a punch pushes the shoulder forward). Zero is the
    /// thesis's model.
    #[serde(default)]
    pub shoulder_offset_mm: DVec3,
}

impl ArmPose {
    /// From swing angles in the joint's frame: components of the rotation vector about the
    /// frame's y and z axes (the table 8 axes), radians.
    pub fn from_swings(shoulder_yz_rad: [f64; 2], elbow_yz_rad: [f64; 2]) -> Self {
        Self { shoulder: swing(shoulder_yz_rad), elbow: swing(elbow_yz_rad), shoulder_offset_mm: DVec3::ZERO }
    }

    /// The arm hanging straight down, elbow straight.
    pub fn hanging(side: Side) -> Self {
        let down = match side {
            Side::Left => std::f64::consts::FRAC_PI_2,
            Side::Right => -std::f64::consts::FRAC_PI_2,
        };
        Self::from_swings([0.0, down], [0.0, 0.0])
    }

    /// The swing rotations that point the upper arm along `upper_dir` and the forearm along
    /// `forearm_dir`, both given in the torso frame.
    pub fn from_directions(side: Side, upper_dir: DVec3, forearm_dir: DVec3) -> Self {
        let rest = side.rest_direction();
        let shoulder = quat::rotation_between(rest, upper_dir);
        let forearm_in_upper = shoulder.inverse() * forearm_dir;
        let elbow = quat::rotation_between(rest, forearm_in_upper);
        Self { shoulder, elbow, shoulder_offset_mm: DVec3::ZERO }
    }
}

/// The swing with rotation vector `(0, y, z)`.
pub fn swing(yz_rad: [f64; 2]) -> DQuat {
    quat::from_rotation_vector(DVec3::new(0.0, yz_rad[0], yz_rad[1]))
}

/// The rotation-vector components `(y, z)` of a swing (its twist about x removed first).
pub fn swing_angles(q: DQuat) -> [f64; 2] {
    let (s, _) = quat::swing_twist(q, DVec3::X);
    let v = quat::rotation_vector(s);
    [v.y, v.z]
}

/// The full upper-body state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UpperBodyPose {
    /// Head centre (the root), world mm.
    pub head_mm: DVec3,
    /// Torso rotation about world y; 0 faces the screen (-z).
    pub torso_yaw_rad: f64,
    /// Forward lean of the neck and shoulders under the head, radians (0 upright; see
    /// [`super::TorsoFrame::new`]).
    #[serde(default)]
    pub torso_lean_rad: f64,
    /// Sideways lean of the neck and shoulders under the head, radians (0 upright; see
    /// [`super::TorsoFrame::leaning`]).
    #[serde(default)]
    pub torso_side_lean_rad: f64,
    /// Left arm.
    pub left: ArmPose,
    /// Right arm.
    pub right: ArmPose,
}

impl UpperBodyPose {
    /// Standing with the head at `head_mm`, facing the screen, arms hanging.
    pub fn standing(head_mm: DVec3) -> Self {
        Self {
            head_mm,
            torso_yaw_rad: 0.0,
            torso_lean_rad: 0.0,
            torso_side_lean_rad: 0.0,
            left: ArmPose::hanging(Side::Left),
            right: ArmPose::hanging(Side::Right),
        }
    }

    /// One arm.
    pub fn arm(&self, side: Side) -> &ArmPose {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }

    /// One arm, mutable.
    pub fn arm_mut(&mut self, side: Side) -> &mut ArmPose {
        match side {
            Side::Left => &mut self.left,
            Side::Right => &mut self.right,
        }
    }

    /// The torso rotation (yaw about world y).
    pub fn torso_rotation(&self) -> DQuat {
        DQuat::from_rotation_y(self.torso_yaw_rad)
    }
}
