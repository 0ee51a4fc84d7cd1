//! Shapes seen from one origin: every ray of a camera (and every shadow ray from the light)
//! starts at the same point, so each shape's origin-dependent terms are computed once per
//! frame and a ray costs a few dot products with its direction. [`Shape::intersect`] and
//! [`Shape::may_hit`] stay the reference these are tested against.
//!
//! Directions must be unit vectors (the cached pixel rays are).

use glam::{DMat3, DVec3};

use super::shapes::{EPS, Shape};

/// A shape seen from a fixed origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seen {
    /// The bounding sphere's centre from the origin, and `|oc|^2`.
    bound_oc: DVec3,
    bound_oc2: f64,
    bound_r: f64,
    kind: Kind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Ellipsoid(Ellipsoid),
    Cap { ellipsoid: Ellipsoid, y_min: f64, z_min: f64 },
    RoundCone(Cone),
}

/// `unit = m (x - centre)`, `m = diag(1 / semi) to_local`, maps the ellipsoid to the unit sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ellipsoid {
    m: DMat3,
    /// The origin in unit-sphere coordinates, and `|lo|^2 - 1`.
    lo: DVec3,
    c: f64,
    /// Unit-sphere point -> world normal direction: `to_world diag(1 / semi)`.
    normal_from_unit: DMat3,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Cone {
    axis: DVec3,
    ra: f64,
    rb: f64,
    /// The origin from the end spheres' centres, and `|o - x|^2 - r^2` for each.
    oa: DVec3,
    ob: DVec3,
    ca: f64,
    cb: f64,
    /// Segment terms: `ab`, `|ab|^2`, `ao . ab`, `|ao|^2` (ao = origin - a).
    ab: DVec3,
    abab: f64,
    aoab: f64,
    aoao: f64,
    /// Lateral surface: axial origin `x0`, radial origin `w0`, `k = ra - x0 sin`, `qc`,
    /// `cos^2`, `sin`, and the tangency range.
    x0: f64,
    w0: DVec3,
    k: f64,
    qc: f64,
    cos2: f64,
    sin: f64,
    cos: f64,
    lo: f64,
    hi: f64,
    hull_r: f64,
}

impl Seen {
    /// `shape` seen from `origin`.
    pub fn new(shape: &Shape, origin: DVec3) -> Self {
        let (centre, bound_r) = shape.bound();
        let bound_oc = centre - origin;
        let kind = match shape {
            Shape::Ellipsoid(e) => Kind::Ellipsoid(Ellipsoid::new(e, origin)),
            Shape::Cap { ellipsoid, y_min, z_min } => {
                Kind::Cap { ellipsoid: Ellipsoid::new(ellipsoid, origin), y_min: *y_min, z_min: *z_min }
            }
            Shape::RoundCone(rc) => {
                let p = rc.parts();
                let (oa, ob) = (origin - p.a, origin - p.b);
                let ab = p.b - p.a;
                let x0 = oa.dot(p.axis);
                let w0 = oa - p.axis * x0;
                let k = p.ra - x0 * p.sin;
                let cos2 = p.cos * p.cos;
                Kind::RoundCone(Cone {
                    axis: p.axis,
                    ra: p.ra,
                    rb: p.rb,
                    oa,
                    ob,
                    ca: oa.dot(oa) - p.ra * p.ra,
                    cb: ob.dot(ob) - p.rb * p.rb,
                    ab,
                    abab: ab.dot(ab),
                    aoab: oa.dot(ab),
                    aoao: oa.dot(oa),
                    x0,
                    w0,
                    k,
                    qc: cos2 * w0.dot(w0) - k * k,
                    cos2,
                    sin: p.sin,
                    cos: p.cos,
                    lo: p.ra * p.sin,
                    hi: p.length + p.rb * p.sin,
                    hull_r: p.ra.max(p.rb),
                })
            }
        };
        Self { bound_oc, bound_oc2: bound_oc.length_squared(), bound_r, kind }
    }

    /// [`Shape::may_hit`] for a ray from the origin.
    #[inline]
    pub fn may_hit(&self, d: DVec3, margin: f64) -> bool {
        let r = self.bound_r + margin;
        let along = self.bound_oc.dot(d);
        if along < -r || self.bound_oc2 - along * along > r * r {
            return false;
        }
        match &self.kind {
            Kind::Ellipsoid(_) | Kind::Cap { .. } => true,
            Kind::RoundCone(c) => {
                let r = c.hull_r + margin;
                c.segment_distance_sq(d) <= r * r
            }
        }
    }

    /// [`Shape::intersect`] for a ray from the origin.
    #[inline]
    pub fn intersect(&self, d: DVec3, t_max: f64) -> Option<(f64, DVec3)> {
        let hit = match &self.kind {
            Kind::Ellipsoid(e) => e.entry(d).map(|(t, p)| (t, e.normal(p))),
            Kind::Cap { ellipsoid, y_min, z_min } => {
                ellipsoid.entry(d).filter(|(_, p)| p.y > *y_min || p.z > *z_min).map(|(t, p)| (t, ellipsoid.normal(p)))
            }
            Kind::RoundCone(c) => {
                let mut best: Option<(f64, DVec3)> = None;
                let spheres = [sphere(c.oa, c.ca, c.ra, d), sphere(c.ob, c.cb, c.rb, d)];
                for h in spheres.into_iter().chain([c.lateral(d)]).flatten() {
                    if best.is_none_or(|b| h.0 < b.0) {
                        best = Some(h);
                    }
                }
                best
            }
        };
        hit.filter(|(t, _)| *t < t_max)
    }
}

impl Ellipsoid {
    fn new(e: &super::shapes::EllipsoidShape, origin: DVec3) -> Self {
        let (centre, to_local, to_world, inv_semi) = e.parts();
        let m = DMat3::from_diagonal(inv_semi) * to_local;
        let lo = m * (origin - centre);
        Self { m, lo, c: lo.dot(lo) - 1.0, normal_from_unit: to_world * DMat3::from_diagonal(inv_semi) }
    }

    #[inline]
    fn entry(&self, d: DVec3) -> Option<(f64, DVec3)> {
        let ld = self.m * d;
        let (a, b) = (ld.dot(ld), self.lo.dot(ld));
        let disc = b * b - a * self.c;
        if disc <= 0.0 {
            return None;
        }
        let t = (-b - disc.sqrt()) / a;
        (t > EPS).then(|| (t, self.lo + ld * t))
    }

    #[inline]
    fn normal(&self, unit_point: DVec3) -> DVec3 {
        (self.normal_from_unit * unit_point).normalize()
    }
}

impl Cone {
    /// Squared distance from the ray to the segment, as `ray_segment_distance_sq` computes
    /// it, with the origin's terms precomputed: `|ao + d t - ab s|^2` expands into scalars.
    #[inline]
    fn segment_distance_sq(&self, d: DVec3) -> f64 {
        let (abd, aod) = (self.ab.dot(d), self.oa.dot(d));
        let dist = |s: f64, t: f64| {
            self.aoao + t * t + s * s * self.abab + 2.0 * t * aod - 2.0 * s * self.aoab - 2.0 * t * s * abd
        };
        let mut best = dist(0.0, (-aod).max(0.0)).min(dist(1.0, (abd - aod).max(0.0)));
        best = best.min(dist((self.aoab / self.abab.max(1e-12)).clamp(0.0, 1.0), 0.0));
        let denom = self.abab - abd * abd;
        if denom > 1e-12 {
            let s = (self.aoab - aod * abd) / denom;
            let t = s * abd - aod;
            if (0.0..=1.0).contains(&s) && t >= 0.0 {
                best = best.min(dist(s, t));
            }
        }
        best.max(0.0)
    }

    /// The tangent cone between the end spheres (see `RoundCone::lateral`); `d` is a unit
    /// vector, so `|w1|^2 = 1 - dx^2` and `w0 . w1 = w0 . d` (`w0` is normal to the axis).
    #[inline]
    fn lateral(&self, d: DVec3) -> Option<(f64, DVec3)> {
        let dx = d.dot(self.axis);
        let s = self.sin;
        let qa = self.cos2 * (1.0 - dx * dx) - dx * dx * s * s;
        let qb = self.cos2 * self.w0.dot(d) + self.k * dx * s;
        let disc = qb * qb - qa * self.qc;
        if disc < 0.0 || qa.abs() < 1e-15 {
            return None;
        }
        let r = disc.sqrt();
        let (t1, t2) = ((-qb - r) / qa, (-qb + r) / qa);
        for t in [t1.min(t2), t1.max(t2)] {
            if t <= EPS {
                continue;
            }
            let x = self.x0 + t * dx;
            if x >= self.lo && x <= self.hi {
                let w = self.w0 + (d - self.axis * dx) * t;
                let n = (w.normalize_or(self.axis.any_orthonormal_vector()) * self.cos + self.axis * s).normalize();
                return Some((t, n));
            }
        }
        None
    }
}

/// A sphere seen from the origin: `oc` = origin - centre, `c = |oc|^2 - r^2`.
#[inline]
fn sphere(oc: DVec3, c: f64, r: f64, d: DVec3) -> Option<(f64, DVec3)> {
    let b = oc.dot(d);
    let disc = b * b - c;
    if disc <= 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t > EPS).then(|| (t, (oc + d * t) / r))
}

#[cfg(test)]
mod tests {
    use glam::DQuat;

    use super::super::shapes::{EllipsoidShape, RoundCone};
    use super::*;

    #[test]
    fn seen_shapes_agree_with_the_reference() {
        let shapes = [
            Shape::RoundCone(RoundCone::new(DVec3::new(5.0, 0.0, 0.0), DVec3::new(0.0, 300.0, 40.0), 40.0, 18.0)),
            Shape::RoundCone(RoundCone::new(DVec3::new(0.0, 0.0, 0.0), DVec3::new(10.0, -250.0, 0.0), 25.0, 25.0)),
            Shape::Ellipsoid(EllipsoidShape::new(
                DVec3::new(0.0, 100.0, 0.0),
                DVec3::new(80.0, 40.0, 20.0),
                DQuat::from_rotation_z(0.4),
            )),
            Shape::Cap {
                ellipsoid: EllipsoidShape::new(DVec3::new(0.0, 50.0, 0.0), DVec3::splat(90.0), DQuat::IDENTITY),
                y_min: 0.2,
                z_min: 0.3,
            },
        ];
        let mut rng = ww_model::rng::Rng::new(12);
        let (mut hits, mut rejected) = (0, 0);
        for shape in &shapes {
            for _ in 0..20 {
                let o = DVec3::new(rng.range(-1500.0, 1500.0), rng.range(-500.0, 2500.0), rng.range(-2000.0, -400.0));
                let seen = Seen::new(shape, o);
                for _ in 0..500 {
                    let target =
                        DVec3::new(rng.range(-200.0, 200.0), rng.range(-300.0, 500.0), rng.range(-100.0, 100.0));
                    let d = (target - o).normalize();
                    for margin in [0.0, 30.0] {
                        assert_eq!(
                            seen.may_hit(d, margin),
                            shape.may_hit(o, d, margin),
                            "{shape:?} from {o} along {d}"
                        );
                    }
                    let (want, got) = (shape.intersect(o, d, f64::MAX), seen.intersect(d, f64::MAX));
                    match (want, got) {
                        (None, None) => rejected += 1,
                        (Some((tw, nw)), Some((tg, ng))) => {
                            hits += 1;
                            assert!((tw - tg).abs() < 1e-6 * tw.max(1.0), "t {tw} against {tg}");
                            assert!(nw.distance(ng) < 1e-6, "normal {nw} against {ng}");
                        }
                        _ => panic!("{shape:?} from {o} along {d}: {want:?} against {got:?}"),
                    }
                }
            }
        }
        assert!(hits > 2000 && rejected > 2000, "{hits} hits, {rejected} misses");
    }
}
