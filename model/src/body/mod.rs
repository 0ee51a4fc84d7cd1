//! The upper-body model (section 4.2, appendix C): sizes, pose state, forward kinematics to six
//! ellipsoids and the joint points, and joint limits.

mod dims;
mod kinematics;
mod limits;
mod pose;

pub use dims::{BodyDims, Proportions, SegmentOverrides};
pub use kinematics::{
    BodyGeometry, JOINT_NAMES, Joints, PartId, Segment, TorsoFrame, forward, lower_arm, upper_arm, wrist_and_palm,
};
pub use limits::{JointLimits, JointLimitsConfig, LimitError, SwingLimit, SwingLimitConfig};
pub use pose::{ArmPose, Side, UpperBodyPose, swing, swing_angles};

use glam::DVec3;

impl UpperBodyPose {
    /// The pose whose forward kinematics points every bone where `joints` do: torso yaw from
    /// the shoulder line, swings from the bone directions. Bone lengths come from the model, so
    /// only directions are taken from `joints`.
    pub fn from_joints(joints: &Joints) -> Self {
        let [torso_yaw_rad, torso_lean_rad, torso_side_lean_rad] =
            torso_angles(joints.head, joints.left_shoulder, joints.right_shoulder);
        let to_torso = glam::DQuat::from_rotation_y(torso_yaw_rad).inverse();
        let arm = |side: Side| {
            let (s, e, p) = joints.arm(side);
            ArmPose::from_directions(side, to_torso * (e - s), to_torso * (p - e))
        };
        Self {
            head_mm: joints.head,
            torso_yaw_rad,
            torso_lean_rad,
            torso_side_lean_rad,
            left: arm(Side::Left),
            right: arm(Side::Right),
        }
    }
}

/// The torso's yaw (from the shoulder line) and forward lean (from where the shoulder line's
/// midpoint hangs under the head: behind it, leaning forward), radians, as the model defines
/// them (`TorsoFrame::new`).
pub fn torso_yaw_and_lean(head_mm: DVec3, left_shoulder_mm: DVec3, right_shoulder_mm: DVec3) -> [f64; 2] {
    let [yaw_rad, lean_rad, _] = torso_angles(head_mm, left_shoulder_mm, right_shoulder_mm);
    [yaw_rad, lean_rad]
}

/// [`torso_yaw_and_lean`] and the sideways lean (the shoulder line's midpoint toward the
/// torso's +x under the head), radians, as `TorsoFrame::leaning` defines them.
pub fn torso_angles(head_mm: DVec3, left_shoulder_mm: DVec3, right_shoulder_mm: DVec3) -> [f64; 3] {
    let yaw_rad = shoulder_line_yaw_rad(left_shoulder_mm, right_shoulder_mm);
    let below =
        glam::DQuat::from_rotation_y(yaw_rad).inverse() * (0.5 * (left_shoulder_mm + right_shoulder_mm) - head_mm);
    // `TorsoFrame::leaning` hangs the shoulder line along (cos l sin s, -cos l cos s, sin l).
    let side_lean_rad = below.x.atan2(-below.y);
    [yaw_rad, below.z.atan2(below.x.hypot(below.y)), side_lean_rad]
}

/// The turn about the vertical of the line from the left to the right shoulder, radians, as
/// `TorsoFrame::new` turns the torso (0 for a vertical line).
pub fn shoulder_line_yaw_rad(left_shoulder_mm: DVec3, right_shoulder_mm: DVec3) -> f64 {
    let across = right_shoulder_mm - left_shoulder_mm;
    (-across.z).atan2(across.x)
}

/// The angle between two body-part vectors, radians (the thesis's angle error, 5.1.1.1).
pub fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.angle_between(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use glam::{DQuat, DVec3};
    use std::f64::consts::FRAC_PI_2;

    fn dims() -> BodyDims {
        BodyDims::from_height(1750.0, &Proportions::default())
    }

    fn random_pose(rng: &mut Rng, limits: &JointLimits) -> UpperBodyPose {
        let arm = |rng: &mut Rng, side| ArmPose {
            shoulder: limits.shoulder(side).sample(rng),
            elbow: limits.elbow(side).sample(rng),
            shoulder_offset_mm: DVec3::ZERO,
        };
        UpperBodyPose {
            head_mm: DVec3::new(rng.range(-300.0, 300.0), rng.range(1500.0, 1800.0), rng.range(800.0, 1200.0)),
            torso_yaw_rad: rng.range(-0.8, 0.8),
            torso_lean_rad: rng.range(-0.3, 0.8),
            torso_side_lean_rad: rng.range(-0.4, 0.4),
            left: arm(rng, Side::Left),
            right: arm(rng, Side::Right),
        }
    }

    fn limits() -> JointLimits {
        JointLimits::from_config(&JointLimitsConfig::default()).unwrap()
    }

    /// Table 8 as printed: the tests of what the axes and the clamp mean use its ranges.
    fn table_8() -> JointLimits {
        JointLimits::from_config(&JointLimitsConfig::thesis_table_8()).unwrap()
    }

    #[test]
    fn standing_pose_has_hands_below_the_shoulders() {
        let d = dims();
        let head = DVec3::new(0.0, 1640.0, 1000.0);
        let g = forward(&d, &UpperBodyPose::standing(head));
        let j = g.joints;
        assert!((j.neck - (head - DVec3::new(0.0, d.neck_drop_mm, 0.0))).length() < 1e-9);
        // The user's left is world -x when facing the screen.
        assert!(j.left_shoulder.x < 0.0 && j.right_shoulder.x > 0.0);
        assert!((j.right_shoulder.x - 0.5 * d.shoulder_width_mm).abs() < 1e-9);
        let want = j.left_shoulder - DVec3::new(0.0, d.upper_arm_mm + d.palm_from_elbow_mm(), 0.0);
        assert!((j.left_palm - want).length() < 1e-9, "{} vs {want}", j.left_palm);
        assert!((j.right_wrist.y - (j.right_shoulder.y - d.upper_arm_mm - d.forearm_mm)).abs() < 1e-9);
    }

    #[test]
    fn t_pose_stretches_the_arms_sideways_to_half_the_span() {
        let d = dims();
        let mut pose = UpperBodyPose::standing(DVec3::new(0.0, 1640.0, 1000.0));
        pose.left = ArmPose::from_swings([0.0, 0.0], [0.0, 0.0]);
        pose.right = ArmPose::from_swings([0.0, 0.0], [0.0, 0.0]);
        let j = forward(&d, &pose).joints;
        let fingertip = j.right_shoulder.x + d.upper_arm_mm + d.lower_arm_mm();
        assert!((fingertip - 0.5 * d.height_mm).abs() < 1e-9, "arm span equals height");
        assert!((j.left_elbow - (j.left_shoulder - DVec3::X * d.upper_arm_mm)).length() < 1e-9);
    }

    #[test]
    fn table_8_axes_mean_forward_and_up_as_expected() {
        let d = dims();
        let mut pose = UpperBodyPose::standing(DVec3::new(0.0, 1640.0, 1000.0));
        // Left shoulder y = -90 degrees: the upper arm points at the screen (-z).
        pose.left = ArmPose::from_swings([-FRAC_PI_2, 0.0], [0.0, 0.0]);
        // Right shoulder z = +90 degrees: the arm points up.
        pose.right = ArmPose::from_swings([0.0, FRAC_PI_2], [0.0, 0.0]);
        let j = forward(&d, &pose).joints;
        assert!(((j.left_elbow - j.left_shoulder).normalize() - DVec3::NEG_Z).length() < 1e-9);
        assert!(((j.right_elbow - j.right_shoulder).normalize() - DVec3::Y).length() < 1e-9);
        let l = table_8();
        assert!(l.left_shoulder.contains(pose.left.shoulder));
        assert!(l.right_shoulder.contains(pose.right.shoulder));
        // 60 degrees backward exceeds the left shoulder's 45.
        assert!(!l.left_shoulder.contains(swing([60f64.to_radians(), 0.0])));
    }

    #[test]
    fn bones_keep_their_lengths_and_parts_sit_on_them() {
        let d = dims();
        let l = limits();
        let mut rng = Rng::new(5);
        for _ in 0..200 {
            let g = forward(&d, &random_pose(&mut rng, &l));
            let j = g.joints;
            for side in Side::BOTH {
                let (s, e, p) = j.arm(side);
                assert!(((e - s).length() - d.upper_arm_mm).abs() < 1e-9);
                assert!(((p - e).length() - d.palm_from_elbow_mm()).abs() < 1e-9);
                let upper = g.parts[PartId::upper_arm(side).index()];
                assert!((upper.centre_mm - (s + e) * 0.5).length() < 1e-9);
                // The ellipsoid's long axis runs along the bone.
                let axis = upper.rotation * DVec3::X;
                assert!(axis.cross((e - s).normalize()).length() < 1e-9);
            }
            assert!(((j.right_shoulder - j.left_shoulder).length() - d.shoulder_width_mm).abs() < 1e-9);
        }
    }

    #[test]
    fn pose_from_joints_reproduces_the_joints() {
        let d = dims();
        let l = limits();
        let mut rng = Rng::new(6);
        for _ in 0..200 {
            let pose = random_pose(&mut rng, &l);
            let j = forward(&d, &pose).joints;
            let back = forward(&d, &UpperBodyPose::from_joints(&j)).joints;
            for (a, b) in j.to_array().iter().zip(back.to_array()) {
                assert!((*a - b).length() < 1e-6, "{a} vs {b}");
            }
        }
    }

    #[test]
    fn yaw_turns_the_shoulder_line_about_the_vertical() {
        let d = dims();
        let mut pose = UpperBodyPose::standing(DVec3::new(0.0, 1640.0, 1000.0));
        pose.torso_yaw_rad = FRAC_PI_2;
        let j = forward(&d, &pose).joints;
        // Quarter turn about +y: the right shoulder moves from +x to -z.
        let across = (j.right_shoulder - j.left_shoulder).normalize();
        assert!((across - DVec3::NEG_Z).length() < 1e-9, "{across}");
    }

    #[test]
    fn a_forward_lean_puts_the_shoulders_behind_the_head_and_keeps_the_arms_frame() {
        let d = dims();
        let head = DVec3::new(0.0, 1640.0, 1000.0);
        let upright = forward(&d, &UpperBodyPose::standing(head)).joints;
        let mut pose = UpperBodyPose::standing(head);
        pose.torso_lean_rad = 20f64.to_radians();
        let leaning = forward(&d, &pose).joints;
        // Facing -z: behind is +z, by (neck drop + shoulder drop) * sin(lean).
        let drop = d.neck_drop_mm + d.shoulder_drop_mm;
        let mid = 0.5 * (leaning.left_shoulder + leaning.right_shoulder);
        assert!((mid.z - head.z - drop * 20f64.to_radians().sin()).abs() < 1e-9, "{mid}");
        assert!((mid.y - (head.y - drop * 20f64.to_radians().cos())).abs() < 1e-9, "{mid}");
        // The shoulder line stays level and as wide; the hanging arms still hang straight down.
        assert!(
            (leaning.right_shoulder - leaning.left_shoulder - (upright.right_shoulder - upright.left_shoulder))
                .length()
                < 1e-9
        );
        let arm = (leaning.left_elbow - leaning.left_shoulder).normalize();
        let upright_arm = (upright.left_elbow - upright.left_shoulder).normalize();
        assert!((arm - upright_arm).length() < 1e-9, "{arm} {upright_arm}");
        assert!((UpperBodyPose::from_joints(&leaning).torso_lean_rad - pose.torso_lean_rad).abs() < 1e-9);
    }

    #[test]
    fn a_sideways_lean_swings_the_shoulders_out_under_the_head_and_keeps_the_yaw() {
        let d = dims();
        let head = DVec3::new(0.0, 1640.0, 1000.0);
        let mut pose = UpperBodyPose::standing(head);
        pose.torso_yaw_rad = 0.3;
        pose.torso_lean_rad = 15f64.to_radians();
        pose.torso_side_lean_rad = 12f64.to_radians();
        let j = forward(&d, &pose).joints;
        // In the turned frame the shoulder line's midpoint hangs toward +x (the user's right).
        let drop = d.neck_drop_mm + d.shoulder_drop_mm;
        let below = DQuat::from_rotation_y(0.3).inverse() * (0.5 * (j.left_shoulder + j.right_shoulder) - head);
        let want = DVec3::new(
            15f64.to_radians().cos() * 12f64.to_radians().sin(),
            -15f64.to_radians().cos() * 12f64.to_radians().cos(),
            15f64.to_radians().sin(),
        ) * drop;
        assert!((below - want).length() < 1e-9, "{below} against {want}");
        // The shoulder line rolls as a body bent to its left does (the right shoulder higher)
        // and keeps its yaw.
        assert!(j.right_shoulder.y > j.left_shoulder.y + 50.0, "{} {}", j.right_shoulder, j.left_shoulder);
        let [yaw, lean, side] = torso_angles(j.head, j.left_shoulder, j.right_shoulder);
        assert!((yaw - 0.3).abs() < 1e-9 && (lean - 15f64.to_radians()).abs() < 1e-9, "{yaw} {lean}");
        assert!((side - 12f64.to_radians()).abs() < 1e-9, "{side}");
    }

    #[test]
    fn the_chest_hangs_below_the_shoulders_in_the_leaning_frame_and_is_wider_than_deep() {
        let d = dims();
        let head = DVec3::new(0.0, 1640.0, 1000.0);
        let upright = TorsoFrame::leaning(&d, head, 0.0, 0.0, 0.0);
        let (chest, shoulders) = (upright.chest_part(&d), upright.shoulders_part(&d));
        let below = shoulders.centre_mm - chest.centre_mm;
        assert!((below - DVec3::new(0.0, 0.12 * d.height_mm, 0.0)).length() < 1e-9, "{below}");
        let axes = chest.semi_axes_mm;
        assert!(axes.x > 1.5 * axes.z && axes.y > axes.z, "{axes}");
        // Turned and leaning, the chest keeps its place in the leaning frame.
        let leaning = TorsoFrame::leaning(&d, head, 0.4, 0.3, 0.2);
        let (chest, shoulders) = (leaning.chest_part(&d), leaning.shoulders_part(&d));
        let local = leaning.lean_rotation.inverse() * (shoulders.centre_mm - chest.centre_mm);
        assert!((local - DVec3::new(0.0, 0.12 * d.height_mm, 0.0)).length() < 1e-9, "{local}");
        assert!(chest.rotation.angle_between(leaning.lean_rotation) < 1e-9);
    }

    #[test]
    fn swing_limits_cannot_wrap_around() {
        let l = limits();
        let mut rng = Rng::new(9);
        for side in Side::BOTH {
            let lim = l.shoulder(side);
            for _ in 0..500 {
                let q = lim.sample(&mut rng);
                assert!(lim.contains(q));
                // The direction alone determines the swing: no second, wrapped representation.
                let dir = q * side.rest_direction();
                let again = crate::quat::rotation_between(side.rest_direction(), dir);
                assert_eq!(swing_angles(q).map(|a| (a * 1e9).round()), swing_angles(again).map(|a| (a * 1e9).round()));
            }
        }
        // Figure 15: each component inside its range, the combination over the cap.
        let cap = SwingLimit::from_config(&SwingLimitConfig {
            y_deg: [-120.0, 120.0],
            z_deg: [-120.0, 120.0],
            max_swing_deg: 150.0,
        })
        .unwrap();
        assert!(!cap.contains(swing([110f64.to_radians(), 110f64.to_radians()])));
        assert!(cap.contains(swing([110f64.to_radians(), 0.0])));
    }

    #[test]
    fn clamp_and_allowed_fraction_stay_on_the_boundary() {
        let l = table_8();
        let lim = l.left_shoulder;
        let inside = swing([-0.5, 0.2]);
        let outside = swing([1.5, 0.2]);
        assert!(!lim.contains(outside));
        let c = lim.clamp(outside);
        assert!(lim.contains(c));
        assert!((swing_angles(c)[0] - 45f64.to_radians()).abs() < 1e-9);
        let f = lim.allowed_fraction(inside, outside);
        let want = (45f64.to_radians() + 0.5) / 2.0;
        assert!((f - want).abs() < 1e-9, "{f} vs {want}");
        assert_eq!(lim.allowed_fraction(inside, swing([-0.2, 0.1])), 1.0);
        assert!(l.left_elbow.contains(DQuat::IDENTITY));
    }

    #[test]
    fn bad_limits_are_rejected() {
        let bad = SwingLimitConfig { y_deg: [10.0, -10.0], z_deg: [0.0, 1.0], max_swing_deg: 90.0 };
        assert!(matches!(SwingLimit::from_config(&bad), Err(LimitError::BadRange { axis: "y_deg", .. })));
        let bad = SwingLimitConfig { y_deg: [0.0, 10.0], z_deg: [0.0, 1.0], max_swing_deg: 180.0 };
        assert!(matches!(SwingLimit::from_config(&bad), Err(LimitError::BadMaxSwing { .. })));
        let bad = SwingLimitConfig { y_deg: [100.0, 120.0], z_deg: [100.0, 120.0], max_swing_deg: 120.0 };
        assert_eq!(SwingLimit::from_config(&bad), Err(LimitError::Empty));
    }
}
