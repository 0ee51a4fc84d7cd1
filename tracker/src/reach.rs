//! An arm reaching for a point: the shoulder and elbow swings that put the palm centre at a
//! target (two-bone inverse kinematics), the elbow's place on its circle drawn at random. The
//! hand proposals ([`crate::hull`]) use it to turn a place into arm hypotheses.

use std::f64::consts::PI;

use glam::{DQuat, DVec3};
use ww_model::body::{BodyDims, Side, SwingLimit, TorsoFrame, upper_arm};
use ww_model::quat::rotation_between;
use ww_model::rng::Rng;

use crate::spaces::Shoulder;

/// Spread of the elbow's angle on its circle around the lowest place, radians: an elbow
/// mostly hangs below the line from shoulder to hand.
const ELBOW_SPREAD_RAD: f64 = 0.9;

/// Elbow places drawn until one lies within the limits (else the last, clamped).
const ELBOW_TRIES: usize = 4;

/// Swings of an arm whose shoulder joint is offset by `offset_mm` and whose palm centre reaches
/// `target_mm` (or points at it, when it is out of reach), within the limits. The elbow lies on
/// the circle of its possible places: around its lowest place for most draws, anywhere for one
/// in four, redrawn a few times while the limits would bend it. The caller may first move the
/// joint toward a far target ([`toward_target`]).
pub fn reach(
    torso: &TorsoFrame,
    dims: &BodyDims,
    side: Side,
    offset_mm: DVec3,
    target_mm: DVec3,
    limits: (&SwingLimit, &SwingLimit),
    rng: &mut Rng,
) -> (Shoulder, DQuat) {
    let joint = torso.shoulder_mm(dims, side) + torso.lean_rotation * offset_mm;
    let (l1, l2) = (dims.upper_arm_mm, dims.palm_from_elbow_mm());
    let to_target = target_mm - joint;
    let axis = to_target.try_normalize().unwrap_or(torso.rotation * DVec3::NEG_Z);
    let d = to_target.length().clamp((l1 - l2).abs() + 1.0, l1 + l2 - 1.0);
    // Law of cosines: the elbow's distance along the axis and off it.
    let along = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
    let off = (l1 * l1 - along * along).max(0.0).sqrt();
    let down = DVec3::NEG_Y - axis * axis.dot(DVec3::NEG_Y);
    let p = down.try_normalize().unwrap_or_else(|| axis.any_orthonormal_vector());
    let q = axis.cross(p);
    let rest = side.rest_direction();
    let mut best = (Shoulder { swing: DQuat::IDENTITY, offset_mm }, DQuat::IDENTITY);
    for _ in 0..ELBOW_TRIES {
        let phi = if rng.below(4) == 0 { rng.range(-PI, PI) } else { rng.normal() * ELBOW_SPREAD_RAD };
        let elbow_mm = joint + axis * along + (p * phi.cos() + q * phi.sin()) * off;
        let upper_in_torso = torso.rotation.inverse() * (elbow_mm - joint);
        let free_swing = rotation_between(rest, upper_in_torso);
        let swing = limits.0.clamp(free_swing);
        let upper = upper_arm(torso, dims, side, swing, offset_mm);
        let fore_in_upper = upper.frame.inverse() * (target_mm - upper.end_mm);
        let free_elbow =
            if fore_in_upper.length_squared() > 1e-6 { rotation_between(rest, fore_in_upper) } else { DQuat::IDENTITY };
        let elbow = limits.1.clamp(free_elbow);
        best = (Shoulder { swing, offset_mm }, elbow);
        if limits.0.contains(free_swing) && limits.1.contains(free_elbow) {
            break;
        }
    }
    best
}

/// A shoulder joint's offset moved toward a target beyond the arm's reach by the shortfall, as
/// far as `clamp` allows (a shoulder pushed forward with a punch, or a torso turned further
/// than the root's yaw); the offset as it is for a target in reach.
pub fn toward_target(
    torso: &TorsoFrame,
    dims: &BodyDims,
    side: Side,
    offset_mm: DVec3,
    target_mm: DVec3,
    clamp: impl Fn(DVec3) -> DVec3,
) -> DVec3 {
    let joint = torso.shoulder_mm(dims, side) + torso.lean_rotation * offset_mm;
    let to_target = target_mm - joint;
    let short = to_target.length() - dims.reach_mm();
    if short <= 0.0 {
        return offset_mm;
    }
    let step_in_torso = torso.lean_rotation.inverse() * (to_target.normalize() * short);
    clamp(offset_mm + step_in_torso)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ww_model::body::{JointLimits, JointLimitsConfig, Proportions, lower_arm, wrist_and_palm};

    #[test]
    fn the_palm_lands_on_a_reachable_target() {
        let dims = BodyDims::from_height(1750.0, &Proportions::default());
        let torso = TorsoFrame::new(&dims, DVec3::new(0.0, 1640.0, 1000.0), 0.3, 0.0);
        let limits = JointLimits::from_config(&JointLimitsConfig::default()).expect("the default limits");
        let mut rng = Rng::new(3);
        let targets = [
            // A punch at head height in front of the right shoulder, a hand on the hip, a hand
            // raised beside the head.
            (Side::Right, torso.shoulder_mm(&dims, Side::Right) + DVec3::new(0.0, 150.0, -550.0)),
            (Side::Left, torso.shoulder_mm(&dims, Side::Left) + DVec3::new(-60.0, -450.0, -100.0)),
            (Side::Left, torso.shoulder_mm(&dims, Side::Left) + DVec3::new(-150.0, 500.0, 0.0)),
        ];
        for (side, target) in targets {
            let mut landed = 0;
            let (sl, el) = (limits.shoulder(side), limits.elbow(side));
            for _ in 0..50 {
                let offset = DVec3::new(0.0, 20.0, -40.0);
                let (shoulder, elbow) = reach(&torso, &dims, side, offset, target, (sl, el), &mut rng);
                assert!(sl.contains(shoulder.swing) && el.contains(elbow));
                let upper = upper_arm(&torso, &dims, side, shoulder.swing, shoulder.offset_mm);
                let (_, palm) = wrist_and_palm(&lower_arm(&upper, &dims, side, elbow), &dims);
                landed += usize::from(palm.distance(target) < 1.0);
            }
            // The limits clamp some elbow places (an elbow raised behind the back); most land.
            assert!(landed >= 40, "{landed} of 50 landed for {side:?} at {target}");
        }
    }

    #[test]
    fn an_unreachable_target_gets_a_straight_arm_pointing_at_it() {
        let dims = BodyDims::from_height(1750.0, &Proportions::default());
        let torso = TorsoFrame::new(&dims, DVec3::new(0.0, 1640.0, 1000.0), 0.0, 0.0);
        let limits = JointLimits::from_config(&JointLimitsConfig::default()).expect("the default limits");
        let joint = torso.shoulder_mm(&dims, Side::Right);
        let target = joint + DVec3::new(0.0, 0.0, -2000.0);
        let (sl, el) = (&limits.right_shoulder, &limits.right_elbow);
        let (shoulder, elbow) = reach(&torso, &dims, Side::Right, DVec3::ZERO, target, (sl, el), &mut Rng::new(1));
        let upper = upper_arm(&torso, &dims, Side::Right, shoulder.swing, DVec3::ZERO);
        let (_, palm) = wrist_and_palm(&lower_arm(&upper, &dims, Side::Right, elbow), &dims);
        let toward = (palm - joint).normalize().dot(DVec3::NEG_Z);
        assert!(toward > 0.999, "{toward}");
        assert!((palm.distance(joint) - dims.reach_mm()).abs() < 5.0);
    }
}
