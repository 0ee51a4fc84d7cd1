//! Scenario files: load, resolve relative paths, validate with errors that name the file and field.

mod schema;
#[cfg(test)]
mod tests;

pub use schema::*;

use std::path::{Path, PathBuf};

use ww_model::config::{ConfigError, parse_toml};

/// The booth's inside, mm: where a subject may stand (x, z) and the light may hang.
pub const FLOOR_X_MM: (f64, f64) = (-1300.0, 1300.0);
/// Allowed z range of the feet centre, mm.
pub const FLOOR_Z_MM: (f64, f64) = (300.0, 2500.0);

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Where it was read from.
    pub path: PathBuf,
    /// The file's content.
    pub file: ScenarioFile,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| ConfigError::Read { path: path.to_owned(), source })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates scenario TOML; `path` names it in errors and anchors relative paths.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ConfigError> {
        let file: ScenarioFile = parse_toml(text, path)?;
        validate(&file).map_err(|(field, problem)| ConfigError::Invalid { path: path.to_owned(), field, problem })?;
        Ok(Self { path: path.to_owned(), file })
    }

    /// Number of frames (`duration_s * fps`, rounded down, at least one).
    pub fn frame_count(&self) -> u64 {
        ((self.file.duration_s * self.file.fps).floor() as u64).max(1)
    }

    /// Capture time of a frame, seconds from the start.
    pub fn time_of(&self, frame: u64) -> f64 {
        frame as f64 / self.file.fps
    }

    /// A path from the file, resolved against the scenario's folder.
    pub fn resolve(&self, relative: &Path) -> PathBuf {
        if relative.is_absolute() {
            relative.to_owned()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join(relative)
        }
    }
}

type Problem = (String, String);

fn check(ok: bool, field: impl Into<String>, problem: impl FnOnce() -> String) -> Result<(), Problem> {
    if ok { Ok(()) } else { Err((field.into(), problem())) }
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn on_floor(field: &str, p: &[f64; 3]) -> Result<(), Problem> {
    check(
        finite3(p) && (FLOOR_X_MM.0..=FLOOR_X_MM.1).contains(&p[0]) && (FLOOR_Z_MM.0..=FLOOR_Z_MM.1).contains(&p[2]),
        field,
        || {
            format!(
                "[{}, {}, {}] is outside the booth's floor (x {} to {}, z {} to {} mm)",
                p[0], p[1], p[2], FLOOR_X_MM.0, FLOOR_X_MM.1, FLOOR_Z_MM.0, FLOOR_Z_MM.1
            )
        },
    )
}

fn validate(f: &ScenarioFile) -> Result<(), Problem> {
    check(!f.name.trim().is_empty(), "name", || "must not be empty".into())?;
    check(f.fps > 0.0 && f.fps <= 240.0, "fps", || format!("{} must be above 0 and at most 240", f.fps))?;
    check(f.duration_s > 0.0 && f.duration_s <= 3600.0, "duration_s", || {
        format!("{} must be above 0 and at most 3600", f.duration_s)
    })?;
    let s = &f.subject;
    check((1000.0..=2400.0).contains(&s.height_mm), "subject.height_mm", || {
        format!("{} mm is not a standing adult's height (1000 to 2400)", s.height_mm)
    })?;
    let overrides = [
        ("subject.shoulder_width_mm", s.shoulder_width_mm),
        ("subject.upper_arm_mm", s.upper_arm_mm),
        ("subject.forearm_mm", s.forearm_mm),
        ("subject.hand_mm", s.hand_mm),
        ("subject.head_mm", s.head_mm),
    ];
    for (field, v) in overrides {
        if let Some(v) = v {
            check(v > 0.0 && v < 0.5 * s.height_mm, field, || {
                format!("{v} mm must be above 0 and below half the height")
            })?;
        }
    }
    on_floor("subject.position_mm", &s.position_mm)?;
    check(s.yaw_deg.is_finite(), "subject.yaw_deg", || "must be a number".into())?;
    let r = &f.render;
    check((0.0..=50.0).contains(&r.noise_sigma), "render.noise_sigma", || {
        format!("{} must be 0 to 50", r.noise_sigma)
    })?;
    check((0.0..=0.5).contains(&r.flicker), "render.flicker", || format!("{} must be 0 to 0.5", r.flicker))?;
    check(finite3(&r.light_mm) && r.light_mm[1] > 0.0 && r.light_mm[1] < 2700.0, "render.light_mm", || {
        "the light must hang inside the booth (0 < y < 2700)".into()
    })?;
    match &f.motion {
        MotionSpec::Script { steps } => {
            check(!steps.is_empty(), "motion.steps", || "needs at least one step".into())?;
            for (i, step) in steps.iter().enumerate() {
                let field = |name: &str| format!("motion.steps[{i}].{name}");
                let secs = step.seconds();
                check(secs > 0.0 && secs.is_finite(), field("seconds"), || format!("{secs} must be above 0"))?;
                match step {
                    Step::ArmsUpDown { period_s: Some(p), .. } | Step::ArmsForwardBack { period_s: Some(p), .. } => {
                        check(*p >= 0.5 && *p <= 60.0, field("period_s"), || format!("{p} must be 0.5 to 60"))?;
                    }
                    Step::Reach { target_mm, .. } | Step::Point { target_mm, .. } => {
                        check(finite3(target_mm), field("target_mm"), || "must be three numbers".into())?;
                    }
                    Step::Walk { to_mm, .. } => on_floor(&field("to_mm"), to_mm)?,
                    Step::Turn { yaw_deg, .. } => {
                        check(yaw_deg.is_finite(), field("yaw_deg"), || "must be a number".into())?;
                    }
                    _ => {}
                }
            }
        }
        MotionSpec::Keyframes { frames } => {
            check(!frames.is_empty(), "motion.frames", || "needs at least one keyframe".into())?;
            for (i, k) in frames.iter().enumerate() {
                let field = |name: &str| format!("motion.frames[{i}].{name}");
                if i > 0 {
                    let prev = frames[i - 1].t_s;
                    check(k.t_s > prev, field("t_s"), || {
                        format!("{} must be after the previous keyframe's {prev}", k.t_s)
                    })?;
                }
                for (name, p) in [
                    ("left_elbow_mm", &k.left_elbow_mm),
                    ("left_palm_mm", &k.left_palm_mm),
                    ("right_elbow_mm", &k.right_elbow_mm),
                    ("right_palm_mm", &k.right_palm_mm),
                ] {
                    check(finite3(p), field(name), || "must be three numbers".into())?;
                }
                if let Some(root) = &k.root_mm {
                    on_floor(&field("root_mm"), root)?;
                }
            }
        }
        MotionSpec::Bvh { scale, offset_mm, yaw_deg, start_s, .. } => {
            check(*scale > 0.0 && scale.is_finite(), "motion.scale", || format!("{scale} must be above 0"))?;
            check(finite3(offset_mm) && yaw_deg.is_finite(), "motion.offset_mm", || "must be numbers".into())?;
            check(*start_s >= 0.0, "motion.start_s", || format!("{start_s} must be 0 or more"))?;
        }
        MotionSpec::Csv { scale, offset_mm, yaw_deg, .. } => {
            check(*scale > 0.0 && scale.is_finite(), "motion.scale", || format!("{scale} must be above 0"))?;
            check(finite3(offset_mm) && yaw_deg.is_finite(), "motion.offset_mm", || "must be numbers".into())?;
        }
    }
    Ok(())
}
