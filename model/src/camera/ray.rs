//! A half-line in world space.

use glam::DVec3;

/// A ray `origin + t * direction`, `t >= 0`, direction of unit length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Start point, mm.
    pub origin: DVec3,
    /// Unit direction.
    pub direction: DVec3,
}

impl Ray {
    /// A ray through `origin` along `direction` (normalised here; a zero direction gives NaNs,
    /// which the callers exclude by construction).
    pub fn new(origin: DVec3, direction: DVec3) -> Self {
        Self { origin, direction: direction.normalize() }
    }

    /// The point at parameter `t` (mm along the ray).
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.direction * t
    }

    /// Distance from a point to the ray's line.
    pub fn distance_to(&self, p: DVec3) -> f64 {
        let v = p - self.origin;
        (v - self.direction * v.dot(self.direction)).length()
    }
}
