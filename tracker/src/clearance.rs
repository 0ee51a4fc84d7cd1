//! The two arms do not pass through each other.
//!
//! The decomposed scheme scores each arm on its own, against the head and shoulders only, so an
//! arm that has lost its limb can lie on the other arm's outline and score as well as that
//! arm does. In mocap-punch's cross punches the left forearm crosses in front of the right arm,
//! hides it in a camera, and the right arm's estimate jumped onto the left forearm. Two limbs
//! cannot share the same space, so an arm hypothesis is scored times its clearance from the
//! other arm's estimate: the distance between the limbs' axes (upper arms and forearms; the
//! hands may meet) over the sum of their radii, capped at 1 (touching is allowed, passing
//! through is not).

use glam::DVec3;
use ww_model::body::{BodyDims, Segment, wrist_and_palm};

/// A limb as a capsule: the segment from its joint to its end and its radius, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// Proximal end of the axis, world mm.
    pub start_mm: DVec3,
    /// Distal end of the axis, world mm.
    pub end_mm: DVec3,
    /// Radius, mm.
    pub radius_mm: f64,
}

/// An arm's upper arm and lower arm with hand.
pub type ArmCapsules = [Capsule; 2];

/// The capsules of one arm hypothesis, from its segments: the upper arm, and the forearm from
/// the elbow to the wrist. The hands are left out: they may come together (clay's hands hold a
/// ball between them, palm centres 14 cm apart, where the model's hand ellipsoids would overlap).
pub fn arm_capsules(upper: &Segment, lower: &Segment, dims: &BodyDims) -> ArmCapsules {
    let (wrist_mm, _) = wrist_and_palm(lower, dims);
    [
        Capsule { start_mm: upper.start_mm, end_mm: upper.end_mm, radius_mm: 0.5 * dims.upper_arm_width_mm },
        Capsule { start_mm: lower.start_mm, end_mm: wrist_mm, radius_mm: 0.5 * dims.lower_arm_width_mm },
    ]
}

/// How far `arm` keeps clear of `other`, 0..1: the smallest distance between their axes over
/// the sum of radii, over the pairs that can meet (a lower arm with the other's lower or upper
/// arm; the upper arms hang from opposite shoulders), capped at 1.
pub fn clearance(arm: &ArmCapsules, other: &ArmCapsules) -> f64 {
    let ratio = |a: &Capsule, b: &Capsule| {
        segment_distance(a.start_mm, a.end_mm, b.start_mm, b.end_mm) / (a.radius_mm + b.radius_mm)
    };
    ratio(&arm[1], &other[1]).min(ratio(&arm[1], &other[0])).min(ratio(&arm[0], &other[1])).min(1.0)
}

/// The smallest distance between the segments `p1..q1` and `p2..q2`.
pub fn segment_distance(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    const EPS: f64 = 1e-12;
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            // Parallel segments: any s, take the first end.
            let mut s = if denom > EPS { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s).distance(p2 + d2 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
        let n = 400;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            let a = p1.lerp(q1, i as f64 / n as f64);
            for j in 0..=n {
                best = best.min(a.distance(p2.lerp(q2, j as f64 / n as f64)));
            }
        }
        best
    }

    #[test]
    fn segment_distance_matches_a_dense_search() {
        let mut rng = ww_model::rng::Rng::new(7);
        let mut p = || DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 100.0;
        for _ in 0..40 {
            let (p1, q1, p2, q2) = (p(), p(), p(), p());
            let fast = segment_distance(p1, q1, p2, q2);
            let slow = naive(p1, q1, p2, q2);
            // The dense search overestimates by at most half a step along each segment.
            assert!(fast <= slow + 1e-9 && slow - fast < 0.6, "{fast} against {slow}");
        }
        // Crossing, parallel and degenerate cases.
        let (x, y, z) = (DVec3::X * 10.0, DVec3::Y * 10.0, DVec3::Z * 3.0);
        assert!((segment_distance(-x, x, -y + z, y + z) - 3.0).abs() < 1e-12);
        assert!((segment_distance(-x, x, -x + z, x + z) - 3.0).abs() < 1e-12);
        assert!((segment_distance(x, x, y, y) - x.distance(y)).abs() < 1e-12);
        assert!((segment_distance(2.0 * x, 3.0 * x, -x, x) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn clearance_is_one_apart_and_falls_as_the_limbs_pass_through() {
        let cap = |a: DVec3, b: DVec3| Capsule { start_mm: a, end_mm: b, radius_mm: 40.0 };
        let upper = cap(DVec3::new(200.0, 1400.0, 1000.0), DVec3::new(200.0, 1150.0, 1000.0));
        let arm = [upper, cap(upper.end_mm, DVec3::new(200.0, 1150.0, 600.0))];
        let at = |x: f64| {
            let upper = cap(DVec3::new(-200.0, 1400.0, 1000.0), DVec3::new(-200.0, 1150.0, 1000.0));
            [upper, cap(upper.end_mm, DVec3::new(x, 1150.0, 700.0))]
        };
        // The other forearm far across, touching, and half through.
        assert_eq!(clearance(&arm, &at(-200.0)), 1.0);
        assert!((clearance(&arm, &at(120.0)) - 1.0).abs() < 1e-9);
        let half = clearance(&arm, &at(160.0));
        assert!((half - 0.5).abs() < 1e-9, "{half}");
        assert_eq!(clearance(&arm, &at(200.0)), 0.0);
    }
}
