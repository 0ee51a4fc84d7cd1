//! ww-sim: the synthetic booth.
//!
//! A scenario file (subject, render settings, motion) drives a person richer than the
//! tracker's model (tapered limbs, torso, neck, head with hair, hands, legs, feet) in a textured
//! booth with the red calibration dots and a shadow-casting light, rendered through each
//! camera's full Tsai model with sensor noise and flicker. Every frame comes with the ground
//! truth of every joint. Deterministic from the scenario and its seed.

pub mod fuzz;
pub mod image;
pub mod motion;
pub mod publish;
pub mod recording;
pub mod render;
pub mod scenario;
pub mod subject;

use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;
use ww_model::body::Joints;
use ww_model::config::{Booth, ConfigError, UnknownCamera};

pub use motion::{Motion, MotionError};
pub use recording::{RecordReport, Recording};
pub use render::{RenderStats, Renderer};
pub use scenario::Scenario;
pub use subject::{Skeleton, SubjectDims};

/// Frames of the empty booth shown before the person (publishing and `ww eval`): a person
/// steps into a running booth, and background models learn from these frames.
pub const EMPTY_BOOTH_FRAMES: u64 = 40;

/// Why the sim cannot run a scenario.
#[derive(Debug, Error)]
pub enum SimError {
    /// The scenario file is unreadable or invalid.
    #[error(transparent)]
    Scenario(#[from] ConfigError),
    /// The motion (clip, joint map) is unusable.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// No such camera in the booth.
    #[error(transparent)]
    UnknownCamera(#[from] UnknownCamera),
}

/// The subject's segment lengths in the ground truth, mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segments {
    /// Standing height.
    pub height_mm: f64,
    /// Shoulder joint to shoulder joint.
    pub shoulder_width_mm: f64,
    /// Shoulder to elbow.
    pub upper_arm_mm: f64,
    /// Elbow to wrist.
    pub forearm_mm: f64,
    /// Wrist to fingertip.
    pub hand_mm: f64,
    /// Chin to crown.
    pub head_mm: f64,
    /// Elbow to palm centre.
    pub palm_from_elbow_mm: f64,
}

/// Ground truth of one frame (`ww sim truth`, `ww/sim/truth`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Frame index.
    pub frame: u64,
    /// Capture time from the scenario's start, s.
    pub time_s: f64,
    /// Every joint, booth frame, mm.
    pub joints_mm: Joints,
    /// The subject's sizes.
    pub segments: Segments,
}

/// Per-thread scratch for rendering.
#[derive(Debug, Default, Clone)]
pub struct SimScratch {
    prims: Vec<render::person::Primitive>,
    render: render::Scratch,
}

/// A scenario ready to render.
#[derive(Debug, Clone)]
pub struct Sim {
    /// The scenario.
    pub scenario: Scenario,
    /// The subject's sizes.
    pub dims: SubjectDims,
    motion: Motion,
    renderer: Renderer,
    camera_names: Vec<String>,
}

impl Sim {
    /// Loads a scenario file for a booth.
    pub fn load(booth: &Booth, path: &Path) -> Result<Self, SimError> {
        Self::new(booth, Scenario::load(path)?)
    }

    /// Prepares a scenario: motion (reads clips) and the static booth for every camera.
    pub fn new(booth: &Booth, scenario: Scenario) -> Result<Self, SimError> {
        let dims = SubjectDims::of(&scenario.file.subject);
        let motion = Motion::new(&scenario, dims)?;
        let renderer = Renderer::new(booth.cameras(), &scenario.file.render, scenario.file.seed);
        let camera_names = booth.cameras().iter().map(|c| c.name.clone()).collect();
        Ok(Self { scenario, dims, motion, renderer, camera_names })
    }

    /// Number of frames.
    pub fn frame_count(&self) -> u64 {
        self.scenario.frame_count()
    }

    /// Camera names, in booth order.
    pub fn camera_names(&self) -> &[String] {
        &self.camera_names
    }

    /// A camera's index by name.
    pub fn camera_index(&self, name: &str, booth: &Booth) -> Result<usize, SimError> {
        booth.camera(name)?;
        Ok(self.camera_names.iter().position(|n| n == name).unwrap_or(0))
    }

    /// Frame size of a camera.
    pub fn frame_size(&self, camera: usize) -> (usize, usize) {
        self.renderer.size(camera)
    }

    /// The subject's skeleton at a frame.
    pub fn skeleton(&self, frame: u64) -> Skeleton {
        Skeleton::build(&self.dims, &self.motion.state_at(self.scenario.time_of(frame)))
    }

    /// Ground truth of a frame.
    pub fn truth(&self, frame: u64) -> Truth {
        let d = &self.dims;
        Truth {
            frame,
            time_s: self.scenario.time_of(frame),
            joints_mm: self.skeleton(frame).joints,
            segments: Segments {
                height_mm: d.height_mm,
                shoulder_width_mm: d.shoulder_width_mm,
                upper_arm_mm: d.upper_arm_mm,
                forearm_mm: d.forearm_mm,
                hand_mm: d.hand_mm,
                head_mm: d.head_mm,
                palm_from_elbow_mm: d.palm_from_elbow_mm(),
            },
        }
    }

    /// Renders one camera's frame (RGB, `width * height * 3` bytes) with or without the person.
    pub fn render(
        &self,
        camera: usize,
        frame: u64,
        with_person: bool,
        scratch: &mut SimScratch,
        out: &mut [u8],
    ) -> RenderStats {
        self.build_person(frame, with_person, scratch);
        self.renderer.render(camera, &scratch.prims, frame, &mut scratch.render, out)
    }

    /// [`Self::render`] with every pixel traced against every part (the reference the
    /// adaptive passes are tested against).
    pub fn render_exact(
        &self,
        camera: usize,
        frame: u64,
        with_person: bool,
        scratch: &mut SimScratch,
        out: &mut [u8],
    ) -> RenderStats {
        self.build_person(frame, with_person, scratch);
        self.renderer.render_exact(camera, &scratch.prims, frame, &mut scratch.render, out)
    }

    fn build_person(&self, frame: u64, with_person: bool, scratch: &mut SimScratch) {
        if with_person {
            render::person::build(&self.skeleton(frame), &self.dims, &self.scenario.file.subject, &mut scratch.prims);
        } else {
            scratch.prims.clear();
        }
    }
}
