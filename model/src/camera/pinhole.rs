//! The ideal pinhole image of a Tsai camera: everything after the undistortion remap (plugins,
//! Hough lines, conic projection, scoring) works in this pixel space.

use glam::{DMat3, DMat4, DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::{Ray, TsaiCamera};

/// Size and scale of the undistorted image relative to the distorted one. Barrel distortion
/// pushes the corners outward, so a larger image (or a smaller focal scale) keeps them in view.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UndistortedView {
    /// Width of the undistorted image, pixels.
    pub width_px: u32,
    /// Height of the undistorted image, pixels.
    pub height_px: u32,
    /// Multiplies the focal length of K (1.0 = same scale as the centre of the distorted image).
    pub focal_scale: f64,
}

impl Default for UndistortedView {
    fn default() -> Self {
        Self { width_px: 640, height_px: 480, focal_scale: 0.8 }
    }
}

/// A pinhole camera: `pixel = K (xc/zc, yc/zc, 1)` with `K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PinholeCamera {
    /// Camera id.
    pub name: String,
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
    /// Focal length along columns, pixels (`focal_scale * f * sx`).
    pub fx_px: f64,
    /// Focal length along rows, pixels (`focal_scale * f`).
    pub fy_px: f64,
    /// Principal point column.
    pub cx_px: f64,
    /// Principal point row.
    pub cy_px: f64,
    camera_from_world: DMat4,
    world_from_camera: DMat4,
}

impl PinholeCamera {
    /// The pinhole image of `camera` with the given view. The principal point moves by half the
    /// size difference so the optical axis stays at the same place relative to the image centre.
    pub fn of(camera: &TsaiCamera, view: UndistortedView) -> Self {
        let pad_x = (f64::from(view.width_px) - f64::from(camera.width_px)) / 2.0;
        let pad_y = (f64::from(view.height_px) - f64::from(camera.height_px)) / 2.0;
        let r = camera.camera_from_world_rotation();
        let t = camera.camera_from_world_translation_mm();
        let camera_from_world =
            DMat4::from_cols(r.x_axis.extend(0.0), r.y_axis.extend(0.0), r.z_axis.extend(0.0), t.extend(1.0));
        Self {
            name: camera.name.clone(),
            width_px: view.width_px,
            height_px: view.height_px,
            fx_px: view.focal_scale * camera.f_px * camera.sx,
            fy_px: view.focal_scale * camera.f_px,
            cx_px: camera.cx_px + pad_x,
            cy_px: camera.cy_px + pad_y,
            camera_from_world,
            world_from_camera: camera_from_world.inverse(),
        }
    }

    /// K.
    pub fn k(&self) -> DMat3 {
        DMat3::from_cols(
            DVec3::new(self.fx_px, 0.0, 0.0),
            DVec3::new(0.0, self.fy_px, 0.0),
            DVec3::new(self.cx_px, self.cy_px, 1.0),
        )
    }

    /// K^-1 in closed form.
    pub fn k_inverse(&self) -> DMat3 {
        DMat3::from_cols(
            DVec3::new(1.0 / self.fx_px, 0.0, 0.0),
            DVec3::new(0.0, 1.0 / self.fy_px, 0.0),
            DVec3::new(-self.cx_px / self.fx_px, -self.cy_px / self.fy_px, 1.0),
        )
    }

    /// The 4x4 world -> camera transform (R and T as printed).
    pub fn camera_from_world(&self) -> DMat4 {
        self.camera_from_world
    }

    /// World point -> camera coordinates, mm.
    pub fn camera_point(&self, p_world_mm: DVec3) -> DVec3 {
        self.camera_from_world.transform_point3(p_world_mm)
    }

    /// Camera coordinates -> undistorted pixel.
    pub fn pixel_from_camera(&self, p_camera_mm: DVec3) -> DVec2 {
        DVec2::new(
            self.fx_px * p_camera_mm.x / p_camera_mm.z + self.cx_px,
            self.fy_px * p_camera_mm.y / p_camera_mm.z + self.cy_px,
        )
    }

    /// World point -> undistorted pixel (no clipping; check [`Self::camera_point`]'s z first).
    pub fn project_world_to_pixel(&self, p_world_mm: DVec3) -> DVec2 {
        self.pixel_from_camera(self.camera_point(p_world_mm))
    }

    /// Undistorted pixel -> world ray from the camera centre.
    pub fn ray_through_pixel(&self, pixel: DVec2) -> Ray {
        let dir_camera = self.k_inverse() * pixel.extend(1.0);
        let origin = self.world_from_camera.transform_point3(DVec3::ZERO);
        let through = self.world_from_camera.transform_point3(dir_camera);
        Ray::new(origin, through - origin)
    }

    /// Whether a pixel position lies inside the image (pixel centres at integers).
    pub fn contains(&self, pixel: DVec2) -> bool {
        pixel.x >= -0.5
            && pixel.y >= -0.5
            && pixel.x < f64::from(self.width_px) - 0.5
            && pixel.y < f64::from(self.height_px) - 0.5
    }
}

impl TsaiCamera {
    /// Undistorted pixel of `view` -> distorted pixel of this camera (where the remap samples).
    pub fn distorted_pixel_from_undistorted(&self, view: &PinholeCamera, undistorted_px: DVec2) -> DVec2 {
        // (u - cx') / fx' = xc/zc, and Xu = f xc/zc.
        let xu = (undistorted_px.x - view.cx_px) / view.fx_px * self.f_px;
        let yu = (undistorted_px.y - view.cy_px) / view.fy_px * self.f_px;
        self.pixel_from_sensor(self.distort_sensor(DVec2::new(xu, yu)))
    }

    /// Distorted pixel of this camera -> undistorted pixel of `view` (closed form).
    pub fn undistorted_pixel_from_distorted(&self, view: &PinholeCamera, distorted_px: DVec2) -> DVec2 {
        let u = self.undistort_sensor(self.sensor_from_pixel(distorted_px));
        DVec2::new(u.x / self.f_px * view.fx_px + view.cx_px, u.y / self.f_px * view.fy_px + view.cy_px)
    }
}
