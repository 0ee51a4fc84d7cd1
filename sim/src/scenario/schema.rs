//! The scenario file's schema (documented in config/scenarios/README.md). Every table rejects
//! unknown fields.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name, used in reports.
    pub name: String,
    /// Seed of all randomness (sensor noise, flicker).
    pub seed: u64,
    /// Frames per second.
    #[serde(default = "default_fps")]
    pub fps: f64,
    /// Length of the scenario.
    pub duration_s: f64,
    /// The person.
    pub subject: SubjectSpec,
    /// Image formation.
    #[serde(default)]
    pub render: RenderSpec,
    /// How the person moves.
    pub motion: MotionSpec,
}

fn default_fps() -> f64 {
    30.0
}

/// `[subject]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubjectSpec {
    /// Standing height.
    pub height_mm: f64,
    /// Shoulder joint to shoulder joint (default H/4).
    pub shoulder_width_mm: Option<f64>,
    /// Shoulder to elbow (default H/8).
    pub upper_arm_mm: Option<f64>,
    /// Elbow to wrist (default 0.15 H).
    pub forearm_mm: Option<f64>,
    /// Wrist to fingertip (default H/10).
    pub hand_mm: Option<f64>,
    /// Chin to crown (default H/8).
    pub head_mm: Option<f64>,
    /// Feet centre on the floor at the start, mm (y is ignored: the feet are on the floor).
    #[serde(default = "default_position")]
    pub position_mm: [f64; 3],
    /// Facing: 0 faces the screen (-z); positive turns toward the user's left.
    #[serde(default)]
    pub yaw_deg: f64,
    /// Skin colour.
    #[serde(default = "default_skin")]
    pub skin_rgb: [u8; 3],
    /// Shirt colour (torso and upper arms).
    #[serde(default = "default_shirt")]
    pub shirt_rgb: [u8; 3],
    /// Trousers colour.
    #[serde(default = "default_trousers")]
    pub trousers_rgb: [u8; 3],
    /// Hair colour.
    #[serde(default = "default_hair")]
    pub hair_rgb: [u8; 3],
}

fn default_position() -> [f64; 3] {
    [0.0, 0.0, 1000.0]
}
fn default_skin() -> [u8; 3] {
    [214, 166, 134]
}
fn default_shirt() -> [u8; 3] {
    [46, 84, 150]
}
fn default_trousers() -> [u8; 3] {
    [48, 48, 58]
}
fn default_hair() -> [u8; 3] {
    [58, 40, 28]
}

/// `[render]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSpec {
    /// Standard deviation of the sensor noise, grey levels, per channel and pixel.
    #[serde(default = "default_noise")]
    pub noise_sigma: f64,
    /// Standard deviation of the relative brightness change from frame to frame.
    #[serde(default = "default_flicker")]
    pub flicker: f64,
    /// Whether the person casts shadows on the walls and the floor.
    #[serde(default = "default_true")]
    pub shadows: bool,
    /// Position of the point light, mm.
    #[serde(default = "default_light")]
    pub light_mm: [f64; 3],
}

fn default_noise() -> f64 {
    2.0
}
fn default_flicker() -> f64 {
    0.01
}
fn default_true() -> bool {
    true
}
fn default_light() -> [f64; 3] {
    [300.0, 2550.0, 250.0]
}

impl Default for RenderSpec {
    fn default() -> Self {
        Self { noise_sigma: default_noise(), flicker: default_flicker(), shadows: true, light_mm: default_light() }
    }
}

/// `[motion]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotionSpec {
    /// A sequence of named actions.
    Script {
        /// The actions, one after the other.
        steps: Vec<Step>,
    },
    /// 3D targets at given times, interpolated smoothly; bone lengths are kept.
    Keyframes {
        /// The keyframes, in time order.
        frames: Vec<Keyframe>,
    },
    /// A BVH motion-capture clip.
    Bvh {
        /// The clip (relative paths resolve against the scenario's folder).
        path: PathBuf,
        /// `"cmu"`, `"cc_base"`, or a table from joint names to clip joint names.
        joint_map: JointMapSpec,
        /// Clip units to millimetres (a clip in centimetres needs 10).
        #[serde(default = "default_scale")]
        scale: f64,
        /// Added to the clip's root after scaling and turning, mm.
        #[serde(default)]
        offset_mm: [f64; 3],
        /// Turns the clip about the vertical, degrees.
        #[serde(default)]
        yaw_deg: f64,
        /// Clip time at the scenario's start, seconds.
        #[serde(default)]
        start_s: f64,
    },
    /// Joint positions over time from a CSV file.
    Csv {
        /// The file (relative paths resolve against the scenario's folder).
        path: PathBuf,
        /// Units of the positions.
        #[serde(default)]
        units: Units,
        /// Which axis is up in the file.
        #[serde(default)]
        up: UpAxis,
        /// Extra scale after the unit conversion.
        #[serde(default = "default_scale")]
        scale: f64,
        /// Added after scaling and turning, mm.
        #[serde(default)]
        offset_mm: [f64; 3],
        /// Turns the data about the vertical, degrees.
        #[serde(default)]
        yaw_deg: f64,
    },
}

fn default_scale() -> f64 {
    1.0
}

/// Length units of a CSV file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Units {
    /// Millimetres.
    #[default]
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
}

impl Units {
    /// Millimetres per unit.
    pub fn to_mm(self) -> f64 {
        match self {
            Units::Mm => 1.0,
            Units::Cm => 10.0,
            Units::M => 1000.0,
        }
    }
}

/// The up axis of a CSV file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum UpAxis {
    /// y up (as the booth).
    #[default]
    #[serde(rename = "y")]
    Y,
    /// z up (converted with x kept: (x, y, z) -> (x, z, -y)).
    #[serde(rename = "z")]
    Z,
}

/// A joint map: a preset name or an explicit table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum JointMapSpec {
    /// `"cmu"` or `"cc_base"`.
    Preset(String),
    /// Our joint name -> the clip's joint name.
    Table(BTreeMap<String, String>),
}

/// Which arm an action uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmChoice {
    /// The left arm.
    Left,
    /// The right arm.
    #[default]
    Right,
    /// Both arms.
    Both,
}

/// One arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arm {
    /// The left arm.
    Left,
    /// The right arm.
    Right,
}

/// The actions an arm can do while the other is held still.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmAction {
    /// Hanging, relaxed.
    Still,
    /// Up and down at the side.
    ArmsUpDown,
    /// Forward and back.
    ArmsForwardBack,
    /// Waving.
    Wave,
    /// Small kneading movements in front of the chest.
    Clay,
    /// Slow small arcs.
    TaiChi,
}

/// One scripted action; `seconds` is its length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "action", rename_all = "snake_case", deny_unknown_fields)]
pub enum Step {
    /// Stand relaxed.
    Still {
        /// Length, s.
        seconds: f64,
    },
    /// Both arms up at the sides and down again.
    ArmsUpDown {
        /// Length, s.
        seconds: f64,
        /// One cycle, s.
        period_s: Option<f64>,
    },
    /// Both arms forward to shoulder height and back down.
    ArmsForwardBack {
        /// Length, s.
        seconds: f64,
        /// One cycle, s.
        period_s: Option<f64>,
    },
    /// Wave with one or both arms.
    Wave {
        /// Length, s.
        seconds: f64,
        /// Which arm waves.
        #[serde(default)]
        arm: ArmChoice,
    },
    /// Reach a point with the palm and come back.
    Reach {
        /// Length, s.
        seconds: f64,
        /// Where the palm goes, mm.
        target_mm: [f64; 3],
        /// Which arm reaches.
        #[serde(default)]
        arm: ArmChoice,
    },
    /// Point the straight arm at a point.
    Point {
        /// Length, s.
        seconds: f64,
        /// What is pointed at, mm.
        target_mm: [f64; 3],
        /// Which arm points.
        #[serde(default)]
        arm: ArmChoice,
    },
    /// Knead a virtual ball of clay in front of the chest: small movements.
    Clay {
        /// Length, s.
        seconds: f64,
    },
    /// Tai chi: slow and small.
    TaiChi {
        /// Length, s.
        seconds: f64,
    },
    /// Hold one arm still while the other does something.
    OneArmStill {
        /// Length, s.
        seconds: f64,
        /// The arm that is held still.
        arm: Arm,
        /// What the other arm does.
        other: ArmAction,
    },
    /// Walk to a point on the floor (y ignored).
    Walk {
        /// Length, s.
        seconds: f64,
        /// Where the feet centre ends, mm.
        to_mm: [f64; 3],
    },
    /// Turn to face `yaw_deg` (absolute: 0 faces the screen).
    Turn {
        /// Length, s.
        seconds: f64,
        /// Facing at the end, degrees.
        yaw_deg: f64,
    },
}

impl Step {
    /// The step's length.
    pub fn seconds(&self) -> f64 {
        match *self {
            Step::Still { seconds }
            | Step::ArmsUpDown { seconds, .. }
            | Step::ArmsForwardBack { seconds, .. }
            | Step::Wave { seconds, .. }
            | Step::Reach { seconds, .. }
            | Step::Point { seconds, .. }
            | Step::Clay { seconds }
            | Step::TaiChi { seconds }
            | Step::OneArmStill { seconds, .. }
            | Step::Walk { seconds, .. }
            | Step::Turn { seconds, .. } => seconds,
        }
    }
}

/// One keyframe: 3D targets for the arms, optionally head and root.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keyframe {
    /// Time, s.
    pub t_s: f64,
    /// Left elbow target, mm.
    pub left_elbow_mm: [f64; 3],
    /// Left palm target, mm.
    pub left_palm_mm: [f64; 3],
    /// Right elbow target, mm.
    pub right_elbow_mm: [f64; 3],
    /// Right palm target, mm.
    pub right_palm_mm: [f64; 3],
    /// Head centre target, mm.
    pub head_mm: Option<[f64; 3]>,
    /// Feet centre, mm (y ignored).
    pub root_mm: Option<[f64; 3]>,
}
