//! Quadrics (section 4.2.2.1): ellipsoids as 4x4 symmetric matrices, their Euclidean transform
//! (eq. 18), and their outline conic in the pinhole image (section 4.2.2.4, DESIGN.md section 5).

mod conic;
#[cfg(test)]
mod tests;

pub use conic::{ColumnSpan, Conic, RowSpan};

use glam::{DMat3, DMat4, DQuat, DVec3};
use thiserror::Error;

use crate::camera::{PinholeCamera, Ray};

/// Parts closer to the camera plane than this are treated as behind the camera.
pub const NEAR_PLANE_MM: f64 = 10.0;

/// An ellipsoid: centre, semi-axes along its local x, y, z, and the rotation local -> world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipsoid {
    /// Centre, mm.
    pub centre_mm: DVec3,
    /// Semi-axes a, b, c along the local x, y, z axes, mm.
    pub semi_axes_mm: DVec3,
    /// Local -> world rotation.
    pub rotation: DQuat,
}

impl Ellipsoid {
    /// The world-space quadric `Q = T^-T diag(1/a^2, 1/b^2, 1/c^2, -1) T^-1` with `T = [R c; 0 1]`,
    /// in closed form: `A = R D R^T`, `b = -A c`, `c' = c^T A c - 1`.
    pub fn quadric(&self) -> Quadric {
        let r = DMat3::from_quat(self.rotation);
        let inv_sq = DVec3::ONE / (self.semi_axes_mm * self.semi_axes_mm);
        let a = r * DMat3::from_diagonal(inv_sq) * r.transpose();
        let b = -(a * self.centre_mm);
        let c = self.centre_mm.dot(a * self.centre_mm) - 1.0;
        Quadric::from_blocks(a, b, c)
    }

    /// Whether a world point lies inside (or on) the ellipsoid.
    pub fn contains(&self, p_mm: DVec3) -> bool {
        let local = self.rotation.inverse() * (p_mm - self.centre_mm) / self.semi_axes_mm;
        local.length_squared() <= 1.0
    }

    /// Ray-ellipsoid intersection in the ellipsoid's unit-sphere frame: the reference the conic is
    /// tested against. True when the ray's line meets the solid at some `t > 0`.
    pub fn is_hit_by(&self, ray: &Ray) -> bool {
        let inv = self.rotation.inverse();
        let o = inv * (ray.origin - self.centre_mm) / self.semi_axes_mm;
        let d = inv * ray.direction / self.semi_axes_mm;
        let (a, b, c) = (d.dot(d), 2.0 * o.dot(d), o.dot(o) - 1.0);
        let disc = b * b - 4.0 * a * c;
        if disc <= 0.0 {
            return false;
        }
        let far = (-b + disc.sqrt()) / (2.0 * a);
        far > 0.0
    }
}

/// Why a quadric has no outline conic in a camera.
#[derive(Debug, Error, PartialEq)]
pub enum ProjectError {
    /// Part of the ellipsoid lies behind (or too close to) the camera plane.
    #[error("ellipsoid reaches z = {z_min_mm:.1} mm in camera space, behind the near plane")]
    BehindCamera { z_min_mm: f64 },
    /// The camera centre is inside the ellipsoid.
    #[error("the camera centre lies inside the ellipsoid")]
    CameraInside,
    /// The quadric is not a proper ellipsoid (singular).
    #[error("the quadric is degenerate")]
    Degenerate,
}

/// A symmetric 4x4 quadric `X^T Q X = 0`, negative inside for ellipsoids built here.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadric(pub DMat4);

impl Quadric {
    /// `[[A, b], [b^T, c]]`.
    pub fn from_blocks(a: DMat3, b: DVec3, c: f64) -> Self {
        Self(DMat4::from_cols(a.x_axis.extend(b.x), a.y_axis.extend(b.y), a.z_axis.extend(b.z), b.extend(c)))
    }

    /// The blocks `(A, b, c)`.
    pub fn blocks(&self) -> (DMat3, DVec3, f64) {
        let m = &self.0;
        let a = DMat3::from_cols(m.x_axis.truncate(), m.y_axis.truncate(), m.z_axis.truncate());
        (a, m.w_axis.truncate(), m.w_axis.w)
    }

    /// `X^T Q X` for the point `(p, 1)`.
    pub fn value_at(&self, p: DVec3) -> f64 {
        let x = p.extend(1.0);
        x.dot(self.0 * x)
    }

    /// Eq. 18: the quadric after the point transform `X' = T X`, `Q' = T^-T Q T^-1`.
    pub fn transformed(&self, t: DMat4) -> Self {
        let t_inv = t.inverse();
        Self(t_inv.transpose() * self.0 * t_inv)
    }

    /// The range of `z` the solid covers, from the dual quadric: the planes `z = k` tangent to it
    /// satisfy `pi^T Q^-1 pi = 0` with `pi = (0, 0, 1, -k)`.
    pub fn z_extent(&self) -> Option<(f64, f64)> {
        let dual = self.0.inverse();
        if !dual.is_finite() {
            return None;
        }
        // pi^T D pi = D22 - 2 k D23 + k^2 D33
        let (d22, d23, d33) = (dual.z_axis.z, dual.w_axis.z, dual.w_axis.w);
        let disc = d23 * d23 - d33 * d22;
        if d33 == 0.0 || disc < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        let (k1, k2) = ((d23 - s) / d33, (d23 + s) / d33);
        Some((k1.min(k2), k1.max(k2)))
    }

    /// The outline conic in `camera`'s undistorted pixel space (DESIGN.md section 5):
    /// with the quadric in camera coordinates `[[A, b], [b^T, c]]`, `C = K^-T (b b^T - c A) K^-1`,
    /// and `p^T C p > 0` inside.
    pub fn outline_conic(&self, camera: &PinholeCamera) -> Result<Conic, ProjectError> {
        let in_camera = self.transformed(camera.camera_from_world());
        in_camera.outline_conic_in_camera(camera.k_inverse())
    }

    /// As [`Self::outline_conic`] for a quadric already in camera coordinates.
    pub fn outline_conic_in_camera(&self, k_inverse: DMat3) -> Result<Conic, ProjectError> {
        let (a, b, c) = self.blocks();
        if c <= 0.0 {
            return Err(ProjectError::CameraInside);
        }
        let (z_min, _) = self.z_extent().ok_or(ProjectError::Degenerate)?;
        if z_min < NEAR_PLANE_MM {
            return Err(ProjectError::BehindCamera { z_min_mm: z_min });
        }
        let bbt = DMat3::from_cols(b * b.x, b * b.y, b * b.z);
        let m = bbt - a * c;
        Ok(Conic::from_matrix(k_inverse.transpose() * m * k_inverse))
    }
}
