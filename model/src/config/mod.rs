//! booth.toml: the cameras, the body model, the joint limits and the tracker's parameters.
//! Parsing rejects unknown fields; every error names the file, the field and what is wrong.

mod agent;
#[cfg(test)]
mod tests;
mod tracker;

pub use agent::AgentConfig;
pub use tracker::{
    Interior, LikelihoodConfig, ParticleCounts, ProposalConfig, Scheme, TrackerConfig, TransitionConfig, WholeEstimate,
};

use std::path::{Path, PathBuf};

use glam::{DMat3, DVec2, DVec3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::body::{BodyDims, JointLimits, JointLimitsConfig, Proportions};
use crate::camera::{PinholeCamera, TsaiCamera, UndistortedView};

/// Largest deviation of `R R^T` from the identity accepted for a printed rotation.
pub const ORTHONORMAL_TOLERANCE: f64 = 1e-4;

/// A problem with a configuration file.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {path}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The TOML does not parse or does not fit the schema (unknown field, wrong type, ...).
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// A value parses but is not usable.
    #[error("{path}: {field}: {problem}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted path of the field, e.g. `camera[2].r_rows`.
        field: String,
        /// What is wrong and what would be right.
        problem: String,
    },
}

/// One camera as printed by Willson's `print_cp_cc_data` (appendix A), dpx = dpy = 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    /// Camera id (`left`, `right`, `ceiling`); also the Zenoh key segment.
    pub name: String,
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
    /// Focal length; the thesis prints "[mm]" but with dpx = dpy = 1 it is pixels.
    pub f_px: f64,
    /// Radial distortion, 1/px^2 (printed as 1/mm^2).
    pub kappa1_per_px2: f64,
    /// Translation world -> camera, mm.
    pub t_mm: [f64; 3],
    /// Rotation world -> camera, rows as printed.
    pub r_rows: [[f64; 3]; 3],
    /// Horizontal scale factor.
    pub sx: f64,
    /// Principal point column.
    pub cx_px: f64,
    /// Principal point row.
    pub cy_px: f64,
}

impl CameraConfig {
    /// The camera model.
    pub fn to_camera(&self) -> TsaiCamera {
        TsaiCamera::new(
            self.name.clone(),
            self.width_px,
            self.height_px,
            self.f_px,
            self.kappa1_per_px2,
            self.sx,
            DVec2::new(self.cx_px, self.cy_px),
            DVec3::from_array(self.t_mm),
            self.r_rows,
        )
    }
}

/// The body model's defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyConfig {
    /// Height assumed before the tracker has measured the user, mm.
    pub default_height_mm: f64,
    /// Segment sizes as fractions of the height.
    pub proportions: Proportions,
}

impl Default for BodyConfig {
    fn default() -> Self {
        Self { default_height_mm: 1750.0, proportions: Proportions::default() }
    }
}

/// booth.toml as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoothFile {
    /// The calibrated cameras.
    pub camera: Vec<CameraConfig>,
    /// The undistorted image every camera's frames are remapped into.
    #[serde(default)]
    pub undistorted: UndistortedView,
    /// Body-model defaults.
    #[serde(default)]
    pub body: BodyConfig,
    /// Joint limits (table 8).
    #[serde(default)]
    pub limits: JointLimitsConfig,
    /// Tracker parameters.
    #[serde(default)]
    pub tracker: TrackerConfig,
    /// Camera-agent parameters.
    #[serde(default)]
    pub agent: AgentConfig,
}

/// A validated booth.
#[derive(Debug, Clone)]
pub struct Booth {
    /// Where it was read from (for messages).
    pub source: PathBuf,
    /// The file's content.
    pub file: BoothFile,
    cameras: Vec<TsaiCamera>,
    /// Checked joint limits.
    pub limits: JointLimits,
}

/// No camera of that name.
#[derive(Debug, Error, PartialEq, Eq)]
#[error("no camera named {name:?} in {path}; known cameras: {known}")]
pub struct UnknownCamera {
    /// The name asked for.
    pub name: String,
    /// The booth file.
    pub path: String,
    /// The names that exist, comma separated.
    pub known: String,
}

impl Booth {
    /// Reads and validates a booth file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| ConfigError::Read { path: path.to_owned(), source })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates booth TOML; `path` is only used in messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ConfigError> {
        let file: BoothFile = parse_toml(text, path)?;
        Self::from_file(file, path)
    }

    /// Validates a parsed file.
    pub fn from_file(file: BoothFile, path: &Path) -> Result<Self, ConfigError> {
        let invalid = |field: String, problem: String| ConfigError::Invalid { path: path.to_owned(), field, problem };
        if file.camera.is_empty() {
            return Err(invalid("camera".into(), "no [[camera]] entries; the booth needs at least one".into()));
        }
        for (i, cam) in file.camera.iter().enumerate() {
            validate_camera(cam)
                .map_err(|(field, problem)| invalid(format!("camera[{i}].{field} ({:?})", cam.name), problem))?;
            if let Some(j) = file.camera[..i].iter().position(|c| c.name == cam.name) {
                return Err(invalid(
                    format!("camera[{i}].name"),
                    format!("duplicate camera {:?}, also camera[{j}]", cam.name),
                ));
            }
        }
        let v = &file.undistorted;
        if v.width_px == 0 || v.height_px == 0 {
            return Err(invalid("undistorted".into(), "empty image: width_px and height_px must be above 0".into()));
        }
        let max = crate::wire::MAX_FRAME_SIDE;
        if v.width_px > max || v.height_px > max {
            return Err(invalid(
                "undistorted".into(),
                format!("{}x{} is larger than frames can be ({max} pixels a side)", v.width_px, v.height_px),
            ));
        }
        if !(v.focal_scale > 0.0 && v.focal_scale.is_finite()) {
            return Err(invalid("undistorted.focal_scale".into(), format!("{} must be above 0", v.focal_scale)));
        }
        validate_body(&file.body).map_err(|(field, problem)| invalid(format!("body.{field}"), problem))?;
        let limits = JointLimits::from_config(&file.limits)
            .map_err(|(joint, e)| invalid(format!("limits.{joint}"), e.to_string()))?;
        file.tracker.validate().map_err(|(field, problem)| invalid(format!("tracker.{field}"), problem))?;
        file.agent.validate().map_err(|(field, problem)| invalid(format!("agent.{field}"), problem))?;
        let cameras = file.camera.iter().map(CameraConfig::to_camera).collect();
        Ok(Self { source: path.to_owned(), file, cameras, limits })
    }

    /// All cameras, in file order.
    pub fn cameras(&self) -> &[TsaiCamera] {
        &self.cameras
    }

    /// A camera by name, or an error listing the known names.
    pub fn camera(&self, name: &str) -> Result<&TsaiCamera, UnknownCamera> {
        self.cameras.iter().find(|c| c.name == name).ok_or_else(|| UnknownCamera {
            name: name.to_owned(),
            path: self.source.display().to_string(),
            known: self.cameras.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "),
        })
    }

    /// The pinhole image of a camera.
    pub fn pinhole(&self, camera: &TsaiCamera) -> PinholeCamera {
        PinholeCamera::of(camera, self.file.undistorted)
    }

    /// Default body sizes.
    pub fn default_dims(&self) -> BodyDims {
        BodyDims::from_height(self.file.body.default_height_mm, &self.file.body.proportions)
    }

    /// Tracker parameters.
    pub fn tracker(&self) -> &TrackerConfig {
        &self.file.tracker
    }
}

/// Parses TOML into `T`, turning the parser's byte span into a line and column.
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((1, 1), |span| line_column(text, span.start));
        ConfigError::Parse { path: path.to_owned(), line, column, message: e.message().to_owned() }
    })
}

/// 1-based line and column of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(before.len(), |nl| before.len() - nl - 1) + 1;
    (line, column)
}

fn validate_camera(c: &CameraConfig) -> Result<(), (&'static str, String)> {
    if c.name.is_empty() || !c.name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_') {
        return Err((
            "name",
            format!("{:?} must be non-empty ASCII letters, digits, '-' or '_' (it is a Zenoh key segment)", c.name),
        ));
    }
    if c.width_px == 0 || c.height_px == 0 {
        return Err(("width_px", format!("empty image {}x{}: both sizes must be above 0", c.width_px, c.height_px)));
    }
    let max = crate::wire::MAX_FRAME_SIDE;
    if c.width_px > max || c.height_px > max {
        return Err((
            "width_px",
            format!("{}x{} is larger than frames can be ({max} pixels a side)", c.width_px, c.height_px),
        ));
    }
    if !(c.f_px > 0.0 && c.f_px.is_finite()) {
        return Err(("f_px", format!("focal length {} must be above 0", c.f_px)));
    }
    if !(c.sx > 0.0 && c.sx.is_finite()) {
        return Err(("sx", format!("scale factor {} must be above 0", c.sx)));
    }
    if !c.kappa1_per_px2.is_finite() {
        return Err(("kappa1_per_px2", "must be a finite number".into()));
    }
    if !(c.cx_px.is_finite() && c.cy_px.is_finite() && c.t_mm.iter().all(|v| v.is_finite())) {
        return Err(("cx_px", "principal point and translation must be finite".into()));
    }
    let r = DMat3::from_cols_array_2d(&c.r_rows).transpose();
    let deviation = (r * r.transpose() - DMat3::IDENTITY).abs().to_cols_array().into_iter().fold(0.0, f64::max);
    if deviation.is_nan() || deviation > ORTHONORMAL_TOLERANCE {
        return Err((
            "r_rows",
            format!(
                "rotation not orthonormal: R R^T differs from I by {deviation:.2e} (tolerance {ORTHONORMAL_TOLERANCE:e}); check the rows"
            ),
        ));
    }
    if r.determinant() <= 0.0 {
        return Err(("r_rows", format!("determinant {:.6} is not +1: a reflection, not a rotation", r.determinant())));
    }
    Ok(())
}

fn validate_body(b: &BodyConfig) -> Result<(), (&'static str, String)> {
    if !(b.default_height_mm > 500.0 && b.default_height_mm < 2600.0) {
        return Err(("default_height_mm", format!("{} mm is not a human height (500 to 2600)", b.default_height_mm)));
    }
    let p = &b.proportions;
    let fields = [
        ("proportions.shoulder_width", p.shoulder_width),
        ("proportions.upper_arm", p.upper_arm),
        ("proportions.lower_arm_with_hand", p.lower_arm_with_hand),
        ("proportions.hand", p.hand),
        ("proportions.head_height", p.head_height),
        ("proportions.head_width", p.head_width),
        ("proportions.head_depth", p.head_depth),
        ("proportions.neck_drop", p.neck_drop),
        ("proportions.shoulder_drop", p.shoulder_drop),
        ("proportions.shoulders_height", p.shoulders_height),
        ("proportions.shoulders_depth", p.shoulders_depth),
        ("proportions.upper_arm_width", p.upper_arm_width),
        ("proportions.lower_arm_width", p.lower_arm_width),
    ];
    for (name, v) in fields {
        if !(v > 0.0 && v < 1.0) {
            return Err((name, format!("{v} must be a fraction of the height between 0 and 1")));
        }
    }
    if p.hand >= p.lower_arm_with_hand {
        return Err(("proportions.hand", "the hand must be shorter than the lower arm with hand".into()));
    }
    Ok(())
}
