//! Ray intersection with the person's shapes: ellipsoids, ellipsoids clipped to a cap (hair),
//! and round cones (two spheres joined by the cone tangent to both: tapered limbs).

use glam::{DMat3, DQuat, DVec3};

/// Hits closer than this to the ray's origin are ignored (mm).
pub(super) const EPS: f64 = 1e-6;

/// A shape in world space, with what its intersection needs precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// An ellipsoid.
    Ellipsoid(EllipsoidShape),
    /// An ellipsoid of which only the part with local `y > y_min` or local `z > z_min` exists
    /// (a hair cap open at the face).
    Cap {
        /// The full ellipsoid.
        ellipsoid: EllipsoidShape,
        /// Local y above which the cap exists, in units of the y semi-axis.
        y_min: f64,
        /// Local z above which the cap exists (toward the back of the head), in units of z.
        z_min: f64,
    },
    /// A round cone.
    RoundCone(RoundCone),
}

/// An ellipsoid: centre, semi-axes, rotation local -> world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipsoidShape {
    centre: DVec3,
    to_local: DMat3,
    to_world: DMat3,
    inv_semi: DVec3,
    semi: DVec3,
}

impl EllipsoidShape {
    /// An ellipsoid with semi-axes `semi` along its local axes.
    pub fn new(centre: DVec3, semi: DVec3, rotation: DQuat) -> Self {
        let to_world = DMat3::from_quat(rotation);
        Self { centre, to_local: to_world.transpose(), to_world, inv_semi: DVec3::ONE / semi, semi }
    }

    /// Entry parameter and the local unit-sphere point there.
    fn entry(&self, o: DVec3, d: DVec3) -> Option<(f64, DVec3)> {
        let lo = self.to_local * (o - self.centre) * self.inv_semi;
        let ld = self.to_local * d * self.inv_semi;
        let (a, b, c) = (ld.dot(ld), lo.dot(ld), lo.dot(lo) - 1.0);
        let disc = b * b - a * c;
        if disc <= 0.0 {
            return None;
        }
        let t = (-b - disc.sqrt()) / a;
        (t > EPS).then(|| (t, lo + ld * t))
    }

    fn normal(&self, unit_point: DVec3) -> DVec3 {
        (self.to_world * (unit_point * self.inv_semi)).normalize()
    }

    /// A sphere containing it.
    pub fn bound(&self) -> (DVec3, f64) {
        (self.centre, self.semi.max_element())
    }

    /// Centre, world -> local, local -> world, reciprocal semi-axes (`seen`).
    pub(super) fn parts(&self) -> (DVec3, DMat3, DMat3, DVec3) {
        (self.centre, self.to_local, self.to_world, self.inv_semi)
    }
}

/// A round cone's terms (`seen`).
#[derive(Debug, Clone, Copy)]
pub(super) struct ConeParts {
    pub a: DVec3,
    pub b: DVec3,
    pub ra: f64,
    pub rb: f64,
    pub axis: DVec3,
    pub length: f64,
    pub sin: f64,
    pub cos: f64,
}

/// Spheres at `a` (radius `ra`) and `b` (radius `rb`) and the cone tangent to both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoundCone {
    a: DVec3,
    b: DVec3,
    ra: f64,
    rb: f64,
    axis: DVec3,
    length: f64,
    sin_a: f64,
    cos_a: f64,
}

impl RoundCone {
    /// A round cone; the radii must be below the length apart (always true for limbs).
    pub fn new(a: DVec3, b: DVec3, ra: f64, rb: f64) -> Self {
        let length = (b - a).length().max(1e-9);
        let axis = (b - a) / length;
        let sin_a = ((ra - rb) / length).clamp(-0.999, 0.999);
        Self { a, b, ra, rb, axis, length, sin_a, cos_a: (1.0 - sin_a * sin_a).sqrt() }
    }

    /// The lateral surface is `rho cos(alpha) + x sin(alpha) = ra` for axial `x` between the
    /// two tangency circles, `ra sin(alpha)` and `L + rb sin(alpha)`.
    fn lateral(&self, o: DVec3, d: DVec3) -> Option<(f64, DVec3)> {
        let (s, c) = (self.sin_a, self.cos_a);
        let oa = o - self.a;
        let (x0, dx) = (oa.dot(self.axis), d.dot(self.axis));
        let (w0, w1) = (oa - self.axis * x0, d - self.axis * dx);
        let k = self.ra - x0 * s;
        let qa = c * c * w1.dot(w1) - dx * dx * s * s;
        let qb = c * c * w0.dot(w1) + k * dx * s;
        let qc = c * c * w0.dot(w0) - k * k;
        let disc = qb * qb - qa * qc;
        if disc < 0.0 || qa.abs() < 1e-15 {
            return None;
        }
        let r = disc.sqrt();
        let (t1, t2) = ((-qb - r) / qa, (-qb + r) / qa);
        let (lo, hi) = (self.ra * s, self.length + self.rb * s);
        for t in [t1.min(t2), t1.max(t2)] {
            if t <= EPS {
                continue;
            }
            let x = x0 + t * dx;
            if x >= lo && x <= hi {
                let w = w0 + w1 * t;
                let n = (w.normalize_or(self.axis.any_orthonormal_vector()) * c + self.axis * s).normalize();
                return Some((t, n));
            }
        }
        None
    }

    /// A sphere containing it.
    pub fn bound(&self) -> (DVec3, f64) {
        ((self.a + self.b) * 0.5, 0.5 * self.length + self.ra.max(self.rb))
    }

    pub(super) fn parts(&self) -> ConeParts {
        ConeParts {
            a: self.a,
            b: self.b,
            ra: self.ra,
            rb: self.rb,
            axis: self.axis,
            length: self.length,
            sin: self.sin_a,
            cos: self.cos_a,
        }
    }
}

/// Squared distance between a ray (unit `d`, `t >= 0`) and the segment `a b`: the minimum of
/// a convex quadratic over `s in [0, 1], t >= 0`, from the interior optimum and the three edges.
fn ray_segment_distance_sq(o: DVec3, d: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let ao = o - a;
    let (abab, abd, aod, aoab) = (ab.dot(ab), ab.dot(d), ao.dot(d), ao.dot(ab));
    let dist = |s: f64, t: f64| ((o + d * t) - (a + ab * s)).length_squared();
    // Edges s = 0 and s = 1 (t optimal and clamped), and t = 0 (s optimal and clamped).
    let mut best = dist(0.0, (-aod).max(0.0)).min(dist(1.0, (abd - aod).max(0.0)));
    best = best.min(dist((aoab / abab.max(1e-12)).clamp(0.0, 1.0), 0.0));
    let denom = abab - abd * abd;
    if denom > 1e-12 {
        let s = (aoab - aod * abd) / denom;
        let t = s * abd - aod;
        if (0.0..=1.0).contains(&s) && t >= 0.0 {
            best = best.min(dist(s, t));
        }
    }
    best
}

fn sphere(o: DVec3, d: DVec3, centre: DVec3, r: f64) -> Option<(f64, DVec3)> {
    let oc = o - centre;
    let b = oc.dot(d);
    let c = oc.dot(oc) - r * r;
    let disc = b * b - c;
    if disc <= 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t > EPS).then(|| (t, (oc + d * t) / r))
}

impl Shape {
    /// Nearest entry `t` (along the unit direction `d`) and outward normal, if below `t_max`.
    pub fn intersect(&self, o: DVec3, d: DVec3, t_max: f64) -> Option<(f64, DVec3)> {
        let hit = match self {
            Shape::Ellipsoid(e) => e.entry(o, d).map(|(t, p)| (t, e.normal(p))),
            Shape::Cap { ellipsoid, y_min, z_min } => ellipsoid
                .entry(o, d)
                .filter(|(_, p)| p.y > *y_min || p.z > *z_min)
                .map(|(t, p)| (t, ellipsoid.normal(p))),
            Shape::RoundCone(rc) => {
                let mut best: Option<(f64, DVec3)> = None;
                for h in [sphere(o, d, rc.a, rc.ra), sphere(o, d, rc.b, rc.rb), rc.lateral(o, d)].into_iter().flatten()
                {
                    if best.is_none_or(|b| h.0 < b.0) {
                        best = Some(h);
                    }
                }
                best
            }
        };
        hit.filter(|(t, _)| *t < t_max)
    }

    /// A sphere containing the shape.
    pub fn bound(&self) -> (DVec3, f64) {
        match self {
            Shape::Ellipsoid(e) | Shape::Cap { ellipsoid: e, .. } => e.bound(),
            Shape::RoundCone(rc) => rc.bound(),
        }
    }

    /// Spheres whose convex hull contains the shape (one for ellipsoids, the two end spheres for
    /// round cones): their images bound the shape's image much tighter than one sphere.
    pub fn hull_spheres(&self) -> [(DVec3, f64); 2] {
        match self {
            Shape::Ellipsoid(e) | Shape::Cap { ellipsoid: e, .. } => [e.bound(); 2],
            Shape::RoundCone(rc) => [(rc.a, rc.ra), (rc.b, rc.rb)],
        }
    }

    /// A cheap, conservative test: false only if the ray cannot come within `margin` of the
    /// shape (so `margin = 0` rejects rays that cannot hit it).
    pub fn may_hit(&self, o: DVec3, d: DVec3, margin: f64) -> bool {
        let (c, r) = self.bound();
        let r = r + margin;
        let oc = c - o;
        let along = oc.dot(d);
        if along < -r || oc.length_squared() - along * along > r * r {
            return false;
        }
        match self {
            Shape::Ellipsoid(_) | Shape::Cap { .. } => true,
            Shape::RoundCone(rc) => {
                let r = rc.ra.max(rc.rb) + margin;
                ray_segment_distance_sq(o, d, rc.a, rc.b) <= r * r
            }
        }
    }

    /// Whether a point is inside (for tests and the truth check).
    pub fn contains(&self, p: DVec3) -> bool {
        match self {
            Shape::Ellipsoid(e) | Shape::Cap { ellipsoid: e, .. } => {
                (e.to_local * (p - e.centre) * e.inv_semi).length_squared() <= 1.0
            }
            Shape::RoundCone(rc) => {
                // Inside some sphere swept along the axis with the tangent cone's radius.
                let x = (p - rc.a).dot(rc.axis);
                let rho = ((p - rc.a) - rc.axis * x).length();
                if (p - rc.a).length() <= rc.ra || (p - rc.b).length() <= rc.rb {
                    return true;
                }
                let (lo, hi) = (rc.ra * rc.sin_a, rc.length + rc.rb * rc.sin_a);
                x >= lo && x <= hi && rho * rc.cos_a + x * rc.sin_a <= rc.ra
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_cone_of_equal_radii_is_a_capsule() {
        let rc = Shape::RoundCone(RoundCone::new(DVec3::ZERO, DVec3::new(0.0, 100.0, 0.0), 10.0, 10.0));
        // Side hit on the cylinder part.
        let (t, n) = rc.intersect(DVec3::new(-50.0, 50.0, 0.0), DVec3::X, f64::MAX).unwrap();
        assert!((t - 40.0).abs() < 1e-9 && (n - DVec3::NEG_X).length() < 1e-9);
        // End cap.
        let (t, _) = rc.intersect(DVec3::new(0.0, 200.0, 0.0), DVec3::NEG_Y, f64::MAX).unwrap();
        assert!((t - 90.0).abs() < 1e-9);
        assert!(rc.intersect(DVec3::new(-50.0, 50.0, 11.0), DVec3::X, f64::MAX).is_none());
    }

    #[test]
    fn round_cone_hits_agree_with_its_inside_test() {
        let rc = Shape::RoundCone(RoundCone::new(DVec3::new(5.0, 0.0, 0.0), DVec3::new(0.0, 300.0, 40.0), 40.0, 18.0));
        let mut rng = ww_model::rng::Rng::new(4);
        let mut hits = 0;
        for _ in 0..2000 {
            let o = DVec3::new(rng.range(-400.0, 400.0), rng.range(-200.0, 500.0), -600.0);
            let target = DVec3::new(rng.range(-60.0, 60.0), rng.range(-60.0, 360.0), rng.range(-60.0, 100.0));
            let d = (target - o).normalize();
            match rc.intersect(o, d, f64::MAX) {
                Some((t, n)) => {
                    hits += 1;
                    // Just before the hit: outside; just after: inside; the normal faces the ray.
                    assert!(!rc.contains(o + d * (t - 0.01)), "outside before the hit");
                    assert!(rc.contains(o + d * (t + 0.01)), "inside after the hit");
                    assert!(n.dot(d) < 0.0);
                }
                None => {
                    // A miss never passes through the inside.
                    for k in 0..200 {
                        assert!(!rc.contains(o + d * (f64::from(k) * 5.0)));
                    }
                }
            }
        }
        assert!(hits > 200, "{hits}");
    }

    #[test]
    fn may_hit_never_rejects_a_hit() {
        let shapes = [
            Shape::RoundCone(RoundCone::new(DVec3::new(5.0, 0.0, 0.0), DVec3::new(0.0, 300.0, 40.0), 40.0, 18.0)),
            Shape::Ellipsoid(EllipsoidShape::new(
                DVec3::new(0.0, 100.0, 0.0),
                DVec3::new(80.0, 40.0, 20.0),
                DQuat::from_rotation_z(0.4),
            )),
        ];
        let mut rng = ww_model::rng::Rng::new(8);
        let (mut hits, mut rejected) = (0, 0);
        for shape in &shapes {
            for _ in 0..4000 {
                let o = DVec3::new(rng.range(-400.0, 400.0), rng.range(-200.0, 500.0), -600.0);
                let target = DVec3::new(rng.range(-200.0, 200.0), rng.range(-200.0, 500.0), rng.range(-60.0, 100.0));
                let d = (target - o).normalize();
                let hit = shape.intersect(o, d, f64::MAX).is_some();
                let may = shape.may_hit(o, d, 0.0);
                assert!(!hit || may);
                hits += usize::from(hit);
                rejected += usize::from(!may);
            }
        }
        assert!(hits > 300 && rejected > 2000, "{hits} hits, {rejected} rejected");
    }

    #[test]
    fn cap_is_open_at_the_face() {
        let e = EllipsoidShape::new(DVec3::ZERO, DVec3::splat(100.0), DQuat::IDENTITY);
        let cap = Shape::Cap { ellipsoid: e, y_min: 0.2, z_min: 0.3 };
        // From the front (-z) at the face's height: open.
        assert!(cap.intersect(DVec3::new(0.0, 0.0, -500.0), DVec3::Z, f64::MAX).is_none());
        // From above: hair.
        assert!(cap.intersect(DVec3::new(0.0, 500.0, 0.0), DVec3::NEG_Y, f64::MAX).is_some());
        // From behind: hair.
        assert!(cap.intersect(DVec3::new(0.0, 0.0, 500.0), DVec3::NEG_Z, f64::MAX).is_some());
    }
}
