//! Tsai's camera model exactly as Reg Willson's reference code (`cal_tran.c`), with dpx = dpy = 1.
//!
//! World millimetres -> camera millimetres (`p_c = R p_w + T`) -> undistorted sensor
//! (`Xu = f xc/zc`) -> distorted sensor (the cubic `Ru = Rd (1 + kappa1 Rd^2)`, solved in closed
//! form) -> frame-buffer pixel (`Xf = Xd sx + Cx`, `Yf = Yd + Cy`). Pixel coordinates are 0-based
//! with pixel centres on integers, as Willson's; columns grow to the right, rows downward.

use glam::{DMat3, DVec2, DVec3};

use super::ray::Ray;

/// sqrt(3), as Willson's `SQRT3`.
const SQRT3: f64 = 1.732_050_807_568_877_2;

/// One calibrated camera (Willson's `camera_parameters` + `calibration_constants`, dpx = dpy = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct TsaiCamera {
    /// Camera id, as in booth.toml (`left`, `right`, `ceiling`).
    pub name: String,
    /// Image size of the distorted frame, pixels.
    pub width_px: u32,
    /// Image height of the distorted frame, pixels.
    pub height_px: u32,
    /// Effective focal length; in pixels, because dpx = dpy = 1.
    pub f_px: f64,
    /// First radial distortion coefficient, 1/px^2, defined on the distorted side.
    pub kappa1_per_px2: f64,
    /// Horizontal scale-uncertainty factor.
    pub sx: f64,
    /// Principal point column (centre of radial distortion).
    pub cx_px: f64,
    /// Principal point row.
    pub cy_px: f64,
    /// Rotation world -> camera, rows as printed (not re-orthonormalised).
    camera_from_world_rotation: DMat3,
    /// Translation world -> camera, mm.
    camera_from_world_translation_mm: DVec3,
    /// General inverse of the rotation, as Willson's `camera_coord_to_world_coord` uses.
    world_from_camera_rotation: DMat3,
}

impl TsaiCamera {
    /// Builds a camera from the printed parameters. `r_rows` are the rows of R (world to camera).
    /// The caller validates (see `config::booth`); this constructor only stores.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        width_px: u32,
        height_px: u32,
        f_px: f64,
        kappa1_per_px2: f64,
        sx: f64,
        principal_point_px: DVec2,
        t_mm: DVec3,
        r_rows: [[f64; 3]; 3],
    ) -> Self {
        let r = DMat3::from_cols_array_2d(&r_rows).transpose();
        Self {
            name: name.into(),
            width_px,
            height_px,
            f_px,
            kappa1_per_px2,
            sx,
            cx_px: principal_point_px.x,
            cy_px: principal_point_px.y,
            camera_from_world_rotation: r,
            camera_from_world_translation_mm: t_mm,
            world_from_camera_rotation: r.inverse(),
        }
    }

    /// R (world to camera) as stored.
    pub fn camera_from_world_rotation(&self) -> DMat3 {
        self.camera_from_world_rotation
    }

    /// T (world to camera), mm.
    pub fn camera_from_world_translation_mm(&self) -> DVec3 {
        self.camera_from_world_translation_mm
    }

    /// `p_c = R p_w + T`.
    pub fn camera_from_world(&self, p_world_mm: DVec3) -> DVec3 {
        self.camera_from_world_rotation * p_world_mm + self.camera_from_world_translation_mm
    }

    /// `p_w = R^-1 (p_c - T)`, with the general inverse of the printed R.
    pub fn world_from_camera(&self, p_camera_mm: DVec3) -> DVec3 {
        self.world_from_camera_rotation * (p_camera_mm - self.camera_from_world_translation_mm)
    }

    /// Camera centre in the world, `O = -R^-1 T`.
    pub fn centre_in_world_mm(&self) -> DVec3 {
        self.world_from_camera(DVec3::ZERO)
    }

    /// Undistorted sensor -> distorted sensor: Willson's `undistorted_to_distorted_sensor_coord`
    /// (Devernay's closed-form Cardan solution of `Ru = Rd (1 + kappa1 Rd^2)`).
    pub fn distort_sensor(&self, undistorted: DVec2) -> DVec2 {
        distort_sensor(self.kappa1_per_px2, undistorted)
    }

    /// Distorted sensor -> undistorted sensor: `Xu = Xd (1 + kappa1 (Xd^2 + Yd^2))`.
    pub fn undistort_sensor(&self, distorted: DVec2) -> DVec2 {
        distorted * (1.0 + self.kappa1_per_px2 * distorted.length_squared())
    }

    /// Frame-buffer pixel -> distorted sensor coordinates (dpx = dpy = 1).
    pub fn sensor_from_pixel(&self, pixel: DVec2) -> DVec2 {
        DVec2::new((pixel.x - self.cx_px) / self.sx, pixel.y - self.cy_px)
    }

    /// Distorted sensor -> frame-buffer pixel.
    pub fn pixel_from_sensor(&self, distorted: DVec2) -> DVec2 {
        DVec2::new(distorted.x * self.sx + self.cx_px, distorted.y + self.cy_px)
    }

    /// World point -> distorted pixel (Willson's `world_coord_to_image_coord`). As in Willson's
    /// code there is no clipping and no `zc > 0` check: see [`Self::is_in_front`].
    pub fn project_world_to_pixel(&self, p_world_mm: DVec3) -> DVec2 {
        let p_c = self.camera_from_world(p_world_mm);
        let undistorted = DVec2::new(self.f_px * p_c.x / p_c.z, self.f_px * p_c.y / p_c.z);
        self.pixel_from_sensor(self.distort_sensor(undistorted))
    }

    /// Whether a world point lies in front of the camera (`zc > 0`), kept separate from
    /// projection so the projection stays bit-for-bit Willson's.
    pub fn is_in_front(&self, p_world_mm: DVec3) -> bool {
        self.camera_from_world(p_world_mm).z > 0.0
    }

    /// Distorted pixel -> world ray from the camera centre (closed form, no solver).
    pub fn ray_through_pixel(&self, pixel: DVec2) -> Ray {
        let undistorted = self.undistort_sensor(self.sensor_from_pixel(pixel));
        let origin = self.centre_in_world_mm();
        let through = self.world_from_camera(DVec3::new(undistorted.x, undistorted.y, self.f_px));
        Ray::new(origin, through - origin)
    }
}

/// Willson's `undistorted_to_distorted_sensor_coord` for a given kappa1 (sensor units).
pub fn distort_sensor(kappa1: f64, undistorted: DVec2) -> DVec2 {
    let (xu, yu) = (undistorted.x, undistorted.y);
    if (xu == 0.0 && yu == 0.0) || kappa1 == 0.0 {
        return undistorted;
    }
    let ru = xu.hypot(yu);
    let c = 1.0 / kappa1;
    let d = -c * ru;
    let q = c / 3.0;
    let r = -d / 2.0;
    let disc = q * q * q + r * r;
    let rd = if disc >= 0.0 {
        // One real root: always the case for kappa1 > 0.
        let disc = disc.abs().sqrt();
        let s = cbrt(r + disc);
        let t = cbrt(r - disc);
        let rd = s + t;
        if rd < 0.0 {
            // kappa1 < 0 and Ru beyond the fold-back radius: clamp there, as Willson does.
            (-1.0 / (3.0 * kappa1)).abs().sqrt()
        } else {
            rd
        }
    } else {
        // Three real roots (kappa1 < 0): the smaller positive one.
        let disc = (-disc).abs().sqrt();
        let s = cbrt(r.hypot(disc));
        let t = disc.atan2(r) / 3.0;
        -s * t.cos() + SQRT3 * s * t.sin()
    };
    let lambda = rd / ru;
    DVec2::new(xu * lambda, yu * lambda)
}

/// Odd cube root, as Willson's `CBRT` macro (`pow(x, 1/3)` with the sign restored).
fn cbrt(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else if x > 0.0 {
        x.powf(1.0 / 3.0)
    } else {
        -(-x).powf(1.0 / 3.0)
    }
}
