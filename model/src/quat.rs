//! Quaternion helpers for joint orientations (section 4.2.1.3) and the transition function
//! (eq. 30 to 34): differences, the thesis's scaled rotation, swing-twist splitting.

use glam::{DQuat, DVec3};

/// Eq. 10 / 30: the rotation taking `from` to `to`, `to * from^*` (so `to = d * from`).
pub fn difference(to: DQuat, from: DQuat) -> DQuat {
    canonical(to * from.conjugate())
}

/// Eq. 31's "value multiplied with a quaternion": every component but the real one is scaled,
/// then the result normalised. For small rotations this scales the angle by about `s`; a
/// negative `s` reverses the rotation.
pub fn scale_vector_part(q: DQuat, s: f64) -> DQuat {
    let q = canonical(q);
    let scaled = DQuat::from_xyzw(q.x * s, q.y * s, q.z * s, q.w);
    if scaled.length_squared() == 0.0 { DQuat::IDENTITY } else { scaled.normalize() }
}

/// The rotation about the same axis with its angle multiplied by `s` exactly (`q^s`); eq. 33's
/// `(lambda / beta) Q` uses it to shorten a step to the largest one the limits allow.
pub fn scaled_rotation(q: DQuat, s: f64) -> DQuat {
    let v = rotation_vector(q);
    from_rotation_vector(v * s)
}

/// The rotation angle of `q` in `[0, pi]`.
pub fn angle(q: DQuat) -> f64 {
    let q = canonical(q);
    2.0 * q.xyz().length().atan2(q.w)
}

/// Axis times angle (the log map), angle in `[0, pi]`.
pub fn rotation_vector(q: DQuat) -> DVec3 {
    let q = canonical(q);
    let s = q.xyz().length();
    if s < 1e-15 {
        return q.xyz() * 2.0;
    }
    q.xyz() * (2.0 * s.atan2(q.w) / s)
}

/// The rotation of angle `|v|` about `v` (the exp map).
pub fn from_rotation_vector(v: DVec3) -> DQuat {
    let angle = v.length();
    if angle < 1e-15 {
        return DQuat::from_xyzw(v.x * 0.5, v.y * 0.5, v.z * 0.5, 1.0).normalize();
    }
    DQuat::from_axis_angle(v / angle, angle)
}

/// Splits `q = swing * twist` where `twist` rotates about `axis` and `swing`'s axis is
/// perpendicular to it.
pub fn swing_twist(q: DQuat, axis: DVec3) -> (DQuat, DQuat) {
    let q = canonical(q);
    let axis = axis.normalize();
    let p = axis * q.xyz().dot(axis);
    let twist = DQuat::from_xyzw(p.x, p.y, p.z, q.w);
    let twist = if twist.length_squared() < 1e-30 { DQuat::IDENTITY } else { twist.normalize() };
    (canonical(q * twist.conjugate()), twist)
}

/// The shortest rotation taking unit vector `from` onto unit vector `to`.
pub fn rotation_between(from: DVec3, to: DVec3) -> DQuat {
    DQuat::from_rotation_arc(from.normalize(), to.normalize())
}

/// The same rotation with `w >= 0`, so differences and logs take the short way round.
pub fn canonical(q: DQuat) -> DQuat {
    if q.w < 0.0 { -q } else { q }
}

/// Eq. 31 and 32: the predicted orientation from the current one, its own angular velocity
/// scaled by the noise draw `v`, and a share `h` of the parent's velocity.
pub fn predict(current: DQuat, velocity: DQuat, v: f64, parent_velocity: DQuat, h: f64) -> DQuat {
    let own = scale_vector_part(velocity, v);
    let parent = scale_vector_part(parent_velocity, h);
    canonical((parent * own * current).normalize())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn close(a: DQuat, b: DQuat) -> bool {
        canonical(a).abs_diff_eq(canonical(b), 1e-12)
    }

    #[test]
    fn difference_recovers_the_step() {
        let a = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        let d = DQuat::from_axis_angle(DVec3::Y, 0.2);
        let b = d * a;
        assert!(close(difference(b, a), d));
        assert!(close(difference(b, a) * a, b));
    }

    #[test]
    fn scale_vector_part_behaves_as_the_thesis_says() {
        let q = DQuat::from_axis_angle(DVec3::Z, 0.1);
        // Small angle: the angle scales about linearly and the axis is kept.
        let s = scale_vector_part(q, 2.0);
        assert!((angle(s) - 0.2).abs() < 1e-3);
        assert!(rotation_vector(s).normalize().abs_diff_eq(DVec3::Z, 1e-12));
        assert!(close(scale_vector_part(q, 0.0), DQuat::IDENTITY));
        assert!(close(scale_vector_part(q, -1.0), q.conjugate()));
    }

    #[test]
    fn scaled_rotation_scales_the_angle_exactly() {
        let q = DQuat::from_axis_angle(DVec3::X, 1.2);
        assert!((angle(scaled_rotation(q, 0.25)) - 0.3).abs() < 1e-12);
        assert!(close(scaled_rotation(q, 1.0), q));
    }

    #[test]
    fn rotation_vector_round_trips() {
        for v in [DVec3::new(0.3, -0.2, 0.9), DVec3::new(1e-9, 0.0, 0.0), DVec3::new(0.0, 3.0, 0.0)] {
            let back = rotation_vector(from_rotation_vector(v));
            assert!((back - v).length() < 1e-9, "{v} -> {back}");
        }
        assert!((angle(DQuat::from_axis_angle(DVec3::Y, PI)) - PI).abs() < 1e-12);
    }

    #[test]
    fn swing_twist_splits_into_perpendicular_and_axial_parts() {
        let q = DQuat::from_axis_angle(DVec3::Y, 0.5) * DQuat::from_axis_angle(DVec3::X, 0.8);
        let (swing, twist) = swing_twist(q, DVec3::X);
        assert!(close(swing * twist, q));
        assert!(rotation_vector(twist).normalize().abs_diff_eq(DVec3::X, 1e-9));
        assert!(rotation_vector(swing).dot(DVec3::X).abs() < 1e-12);
        // The swing takes the axis where q takes it.
        assert!((swing * DVec3::X - q * DVec3::X).length() < 1e-12);
    }

    #[test]
    fn predict_applies_own_and_parent_velocity() {
        let cur = DQuat::from_axis_angle(DVec3::Z, FRAC_PI_2 * 0.1);
        let vel = DQuat::from_axis_angle(DVec3::Z, 0.05);
        let next = predict(cur, vel, 1.0, DQuat::IDENTITY, 0.0);
        assert!(close(next, vel * cur));
        let still = predict(cur, vel, 0.0, DQuat::IDENTITY, 0.0);
        assert!(close(still, cur));
        let par = DQuat::from_axis_angle(DVec3::Y, 0.04);
        let with_parent = predict(cur, DQuat::IDENTITY, 1.0, par, 1.0);
        assert!(close(with_parent, par * cur));
    }
}
