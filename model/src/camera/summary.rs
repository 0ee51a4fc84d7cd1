//! What `ww camera check` reports about a camera: where it is, what it sees, which way is up.

use glam::{DVec2, DVec3};

use super::TsaiCamera;

/// The point at which "which way is up" is measured: a standing user's head.
pub const UP_REFERENCE_MM: DVec3 = DVec3::new(0.0, 1600.0, 1000.0);

/// A camera's placement and view, derived from its calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraSummary {
    /// Camera centre, world mm.
    pub centre_mm: DVec3,
    /// Field of view of the pinhole (undistorted) model, degrees across columns and rows.
    pub fov_pinhole_deg: (f64, f64),
    /// Field of view of the real lens (through the distortion), degrees across columns and rows.
    pub fov_lens_deg: (f64, f64),
    /// Image motion (columns, rows) of the reference point moved 100 mm up.
    pub up_px_per_100mm: DVec2,
    /// Whether the reference point is in front of the camera and inside its frame.
    pub sees_reference: bool,
}

impl CameraSummary {
    /// Derives the summary.
    pub fn of(cam: &TsaiCamera) -> Self {
        let (w, h) = (f64::from(cam.width_px), f64::from(cam.height_px));
        let fx = cam.f_px * cam.sx;
        let fov_pinhole_deg =
            ((2.0 * (0.5 * w / fx).atan()).to_degrees(), (2.0 * (0.5 * h / cam.f_px).atan()).to_degrees());
        let across = |a: DVec2, b: DVec2| {
            cam.ray_through_pixel(a).direction.angle_between(cam.ray_through_pixel(b).direction).to_degrees()
        };
        let fov_lens_deg = (
            across(DVec2::new(-0.5, cam.cy_px), DVec2::new(w - 0.5, cam.cy_px)),
            across(DVec2::new(cam.cx_px, -0.5), DVec2::new(cam.cx_px, h - 0.5)),
        );
        let p0 = cam.project_world_to_pixel(UP_REFERENCE_MM);
        let p1 = cam.project_world_to_pixel(UP_REFERENCE_MM + DVec3::new(0.0, 100.0, 0.0));
        let sees_reference = cam.is_in_front(UP_REFERENCE_MM) && p0.x >= 0.0 && p0.y >= 0.0 && p0.x < w && p0.y < h;
        Self {
            centre_mm: cam.centre_in_world_mm(),
            fov_pinhole_deg,
            fov_lens_deg,
            up_px_per_100mm: p1 - p0,
            sees_reference,
        }
    }

    /// "toward column 0", "down the rows", ...: the dominant direction of world up in the image.
    pub fn up_direction(&self, cam: &TsaiCamera) -> String {
        let d = self.up_px_per_100mm;
        if d.x.abs() >= d.y.abs() {
            if d.x < 0.0 { "toward column 0".into() } else { format!("toward column {}", cam.width_px - 1) }
        } else if d.y < 0.0 {
            "toward row 0 (up the image)".into()
        } else {
            format!("toward row {} (down the image)", cam.height_px - 1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::tests::{ceiling, left, right};

    #[test]
    fn world_up_runs_where_the_notes_say() {
        let (r, c, l) = (right(), ceiling(), left());
        let sr = CameraSummary::of(&r);
        assert_eq!(sr.up_direction(&r), "toward column 0");
        assert!((sr.up_px_per_100mm.x + 23.0).abs() < 0.5, "{}", sr.up_px_per_100mm);
        assert_eq!(CameraSummary::of(&l).up_direction(&l), "toward column 639");
        let sc = CameraSummary::of(&c);
        assert_eq!(sc.up_direction(&c), "toward row 479 (down the image)");
        assert!((sc.up_px_per_100mm.y - 21.8).abs() < 0.5);
        assert!(sr.sees_reference && sc.sees_reference);
    }

    #[test]
    fn fields_of_view_match_the_notes() {
        let s = CameraSummary::of(&right());
        assert!(
            (s.fov_pinhole_deg.0 - 78.3).abs() < 0.1 && (s.fov_pinhole_deg.1 - 64.6).abs() < 0.1,
            "{:?}",
            s.fov_pinhole_deg
        );
        // Barrel distortion widens the lens's view beyond the pinhole's.
        assert!(s.fov_lens_deg.0 > s.fov_pinhole_deg.0 + 8.0, "{:?}", s.fov_lens_deg);
        let c = CameraSummary::of(&ceiling());
        assert!((c.fov_pinhole_deg.0 - 69.6).abs() < 0.1);
    }
}
