//! N-view triangulation: the point nearest to all rays in the least-squares sense. For two rays
//! this is the midpoint of their common perpendicular, the thesis's construction (appendix B).

use glam::{DMat3, DVec3};
use thiserror::Error;

use super::Ray;

/// Why rays could not be triangulated.
#[derive(Debug, Error, PartialEq)]
pub enum TriangulateError {
    /// Fewer than two rays.
    #[error("triangulation needs at least two rays, got {count}")]
    TooFewRays { count: usize },
    /// The rays are (nearly) parallel: no unique nearest point.
    #[error(
        "the rays are parallel (condition {determinant:e}); use cameras that see the point from different directions"
    )]
    Degenerate { determinant: f64 },
}

/// The point minimising the sum of squared distances to the rays' lines:
/// `sum (I - d d^T) (p - o) = 0`.
pub fn triangulate(rays: &[Ray]) -> Result<DVec3, TriangulateError> {
    if rays.len() < 2 {
        return Err(TriangulateError::TooFewRays { count: rays.len() });
    }
    let mut a = DMat3::ZERO;
    let mut b = DVec3::ZERO;
    for ray in rays {
        let d = ray.direction;
        let m = DMat3::IDENTITY - outer(d, d);
        a += m;
        b += m * ray.origin;
    }
    let det = a.determinant();
    // With unit directions the matrix entries are O(n); a tiny determinant means parallel rays.
    let scale = (rays.len() as f64).powi(3);
    if det.abs() < 1e-10 * scale {
        return Err(TriangulateError::Degenerate { determinant: det });
    }
    Ok(a.inverse() * b)
}

/// The two-ray midpoint as the thesis computes it: closest points on both lines, halfway.
pub fn midpoint(a: &Ray, b: &Ray) -> Result<DVec3, TriangulateError> {
    let w0 = a.origin - b.origin;
    let (da, db) = (a.direction, b.direction);
    let (aa, ab, bb) = (da.dot(da), da.dot(db), db.dot(db));
    let (ad, bd) = (da.dot(w0), db.dot(w0));
    let denom = aa * bb - ab * ab;
    if denom.abs() < 1e-12 {
        return Err(TriangulateError::Degenerate { determinant: denom });
    }
    let s = (ab * bd - bb * ad) / denom;
    let t = (aa * bd - ab * ad) / denom;
    Ok((a.at(s) + b.at(t)) * 0.5)
}

fn outer(u: DVec3, v: DVec3) -> DMat3 {
    DMat3::from_cols(u * v.x, u * v.y, u * v.z)
}
