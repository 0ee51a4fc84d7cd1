//! Joint limits (section 4.2.2.3, table 8) as swing limits: a joint's swing is its rotation
//! vector `(0, y, z)` about the parent frame's y and z axes, and the allowed set is a rectangle
//! in that plane intersected with a disc of radius below pi. The rotation-vector map is one to
//! one inside that disc, so the region cannot wrap around the way independent Euler
//! thresholds do (figure 15).

use glam::DQuat;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::{Side, pose};
use crate::rng::Rng;

/// A limit as written in booth.toml.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwingLimitConfig {
    /// Allowed swing about the parent's y axis, degrees `[min, max]`.
    pub y_deg: [f64; 2],
    /// Allowed swing about the parent's z axis, degrees `[min, max]`.
    pub z_deg: [f64; 2],
    /// Largest total swing angle, degrees (below 180, so the region stays one piece).
    pub max_swing_deg: f64,
}

/// All four limited joints, as written in booth.toml.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimitsConfig {
    /// Left shoulder.
    pub left_shoulder: SwingLimitConfig,
    /// Right shoulder.
    pub right_shoulder: SwingLimitConfig,
    /// Left elbow.
    pub left_elbow: SwingLimitConfig,
    /// Right elbow.
    pub right_elbow: SwingLimitConfig,
}

impl JointLimitsConfig {
    /// Table 8 of the thesis as printed, with the total swing capped (shoulder 170, elbow 160
    /// degrees). It excludes natural poses (see `Default`), so it is kept for reference only.
    pub fn thesis_table_8() -> Self {
        Self {
            left_shoulder: SwingLimitConfig { y_deg: [-120.0, 45.0], z_deg: [-90.0, 90.0], max_swing_deg: 170.0 },
            right_shoulder: SwingLimitConfig { y_deg: [-45.0, 120.0], z_deg: [-90.0, 90.0], max_swing_deg: 170.0 },
            left_elbow: SwingLimitConfig { y_deg: [-180.0, 0.0], z_deg: [-180.0, 0.0], max_swing_deg: 160.0 },
            right_elbow: SwingLimitConfig { y_deg: [0.0, 180.0], z_deg: [0.0, 180.0], max_swing_deg: 160.0 },
        }
    }
}

impl Default for JointLimitsConfig {
    /// Table 8 widened where it excludes natural poses (docs/tracker.md): a hanging arm may
    /// swing 20 degrees past vertical toward the body and cross 90 degrees in front of the
    /// chest; the elbow may bend in any direction because the two-DOF shoulder has no
    /// upper-arm twist to turn a one-axis elbow with.
    fn default() -> Self {
        Self {
            left_shoulder: SwingLimitConfig { y_deg: [-120.0, 90.0], z_deg: [-90.0, 110.0], max_swing_deg: 170.0 },
            right_shoulder: SwingLimitConfig { y_deg: [-90.0, 120.0], z_deg: [-110.0, 90.0], max_swing_deg: 170.0 },
            left_elbow: SwingLimitConfig { y_deg: [-180.0, 180.0], z_deg: [-180.0, 180.0], max_swing_deg: 160.0 },
            right_elbow: SwingLimitConfig { y_deg: [-180.0, 180.0], z_deg: [-180.0, 180.0], max_swing_deg: 160.0 },
        }
    }
}

/// A limit that cannot be used.
#[derive(Debug, Error, PartialEq)]
pub enum LimitError {
    /// `min > max` or a value outside [-180, 180].
    #[error("{axis} range [{min}, {max}] degrees must have min <= max within [-180, 180]")]
    BadRange { axis: &'static str, min: f64, max: f64 },
    /// The swing cap is not in (0, 180).
    #[error("max_swing_deg {value} must be above 0 and below 180")]
    BadMaxSwing { value: f64 },
    /// Rectangle and disc do not overlap.
    #[error("the y and z ranges do not overlap the disc of radius max_swing_deg")]
    Empty,
}

/// A checked swing limit, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingLimit {
    y: (f64, f64),
    z: (f64, f64),
    max_swing: f64,
}

impl SwingLimit {
    /// Validates a config entry.
    pub fn from_config(c: &SwingLimitConfig) -> Result<Self, LimitError> {
        let range = |axis: &'static str, r: [f64; 2]| {
            if !(r[0] <= r[1] && r[0] >= -180.0 && r[1] <= 180.0) {
                return Err(LimitError::BadRange { axis, min: r[0], max: r[1] });
            }
            Ok((r[0].to_radians(), r[1].to_radians()))
        };
        let y = range("y_deg", c.y_deg)?;
        let z = range("z_deg", c.z_deg)?;
        if !(c.max_swing_deg > 0.0 && c.max_swing_deg < 180.0) {
            return Err(LimitError::BadMaxSwing { value: c.max_swing_deg });
        }
        let limit = Self { y, z, max_swing: c.max_swing_deg.to_radians() };
        // The rectangle's point closest to the origin must lie in the disc.
        let nearest = (clamp_range(0.0, y), clamp_range(0.0, z));
        if nearest.0.hypot(nearest.1) > limit.max_swing {
            return Err(LimitError::Empty);
        }
        Ok(limit)
    }

    /// Whether the swing (its twist ignored) is allowed.
    pub fn contains(&self, q: DQuat) -> bool {
        let [y, z] = pose::swing_angles(q);
        self.contains_angles(y, z)
    }

    /// Whether the swing angles are allowed.
    pub fn contains_angles(&self, y: f64, z: f64) -> bool {
        let eps = 1e-12;
        y >= self.y.0 - eps
            && y <= self.y.1 + eps
            && z >= self.z.0 - eps
            && z <= self.z.1 + eps
            && y.hypot(z) <= self.max_swing + eps
    }

    /// The nearest allowed swing in the rotation-vector plane (rectangle, then disc).
    pub fn clamp(&self, q: DQuat) -> DQuat {
        let [y, z] = pose::swing_angles(q);
        let (y, z) = self.clamp_angles(y, z);
        pose::swing([y, z])
    }

    fn clamp_angles(&self, y: f64, z: f64) -> (f64, f64) {
        let (mut y, mut z) = (clamp_range(y, self.y), clamp_range(z, self.z));
        let r = y.hypot(z);
        if r > self.max_swing {
            // Shrink toward the rectangle's point nearest the origin, which is inside the disc.
            let (ny, nz) = (clamp_range(0.0, self.y), clamp_range(0.0, self.z));
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                let (ty, tz) = (ny + (y - ny) * mid, nz + (z - nz) * mid);
                if ty.hypot(tz) <= self.max_swing { lo = mid } else { hi = mid }
            }
            (y, z) = (ny + (y - ny) * lo, nz + (z - nz) * lo);
        }
        (y, z)
    }

    /// A uniformly random allowed swing (uniform over the rotation-vector region), for the
    /// automatic initialisation (section 4.3.1).
    pub fn sample(&self, rng: &mut Rng) -> DQuat {
        loop {
            let y = rng.range(self.y.0, self.y.1);
            let z = rng.range(self.z.0, self.z.1);
            if y.hypot(z) <= self.max_swing {
                return pose::swing([y, z]);
            }
        }
    }

    /// Section 4.3.2.1 / eq. 33: the largest fraction `lambda / beta` of the step `from -> to`
    /// (interpolated along the rotation-vector plane) that stays inside, 1 if `to` is inside.
    pub fn allowed_fraction(&self, from: DQuat, to: DQuat) -> f64 {
        let [fy, fz] = pose::swing_angles(from);
        let [ty, tz] = pose::swing_angles(to);
        if self.contains_angles(ty, tz) {
            return 1.0;
        }
        if !self.contains_angles(fy, fz) {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if self.contains_angles(fy + (ty - fy) * mid, fz + (tz - fz) * mid) { lo = mid } else { hi = mid }
        }
        lo
    }

    /// The y range, radians.
    pub fn y_range(&self) -> (f64, f64) {
        self.y
    }

    /// The z range, radians.
    pub fn z_range(&self) -> (f64, f64) {
        self.z
    }
}

fn clamp_range(v: f64, r: (f64, f64)) -> f64 {
    v.clamp(r.0, r.1)
}

/// The checked limits of all four joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Left shoulder.
    pub left_shoulder: SwingLimit,
    /// Right shoulder.
    pub right_shoulder: SwingLimit,
    /// Left elbow.
    pub left_elbow: SwingLimit,
    /// Right elbow.
    pub right_elbow: SwingLimit,
}

impl JointLimits {
    /// Validates all four; the error names the joint.
    pub fn from_config(c: &JointLimitsConfig) -> Result<Self, (&'static str, LimitError)> {
        let check = |name: &'static str, l: &SwingLimitConfig| SwingLimit::from_config(l).map_err(|e| (name, e));
        Ok(Self {
            left_shoulder: check("left_shoulder", &c.left_shoulder)?,
            right_shoulder: check("right_shoulder", &c.right_shoulder)?,
            left_elbow: check("left_elbow", &c.left_elbow)?,
            right_elbow: check("right_elbow", &c.right_elbow)?,
        })
    }

    /// The shoulder limit of a side.
    pub fn shoulder(&self, side: Side) -> &SwingLimit {
        match side {
            Side::Left => &self.left_shoulder,
            Side::Right => &self.right_shoulder,
        }
    }

    /// The elbow limit of a side.
    pub fn elbow(&self, side: Side) -> &SwingLimit {
        match side {
            Side::Left => &self.left_elbow,
            Side::Right => &self.right_elbow,
        }
    }
}
