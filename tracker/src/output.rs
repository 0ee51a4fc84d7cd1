//! What the tracker publishes for apps (JSON, metres, booth frame), documented in
//! docs/tracker.md: `{p}/hands`, `{p}/head`, `{p}/pose`, `{p}/tracker/status`.

use serde::Serialize;
use ww_model::body::JOINT_NAMES;

use crate::smoothing::OneEuro;
use crate::tracker::{FrameEstimate, Tracking};

/// Schema version of every JSON payload here.
pub const SCHEMA_VERSION: u16 = 1;

fn m(p: glam::DVec3) -> [f64; 3] {
    let r = |v: f64| (v / 1000.0 * 1e5).round() / 1e5;
    [r(p.x), r(p.y), r(p.z)]
}

/// One hand.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Hand {
    /// Palm centre, smoothed (One Euro), metres.
    pub position_m: [f64; 3],
    /// Palm centre, this frame's estimate, metres.
    pub raw_m: [f64; 3],
    /// 0..1: the lower arm's best score.
    pub confidence: f64,
    /// Whether the arm's filters track.
    pub tracking: bool,
}

/// `{p}/hands`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct HandsMessage {
    /// Schema version.
    pub version: u16,
    /// Frame index.
    pub frame: u64,
    /// Capture time of the frame, microseconds since the Unix epoch.
    pub capture_time_us: u64,
    /// Left hand.
    pub left: Hand,
    /// Right hand.
    pub right: Hand,
    /// Whether every filter tracks.
    pub tracking: bool,
}

/// `{p}/head`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct HeadMessage {
    /// Schema version.
    pub version: u16,
    /// Frame index.
    pub frame: u64,
    /// Capture time, microseconds since the Unix epoch.
    pub capture_time_us: u64,
    /// Head centre, smoothed, metres.
    pub position_m: [f64; 3],
    /// Head centre, this frame's estimate, metres.
    pub raw_m: [f64; 3],
    /// 0..1: the root filter's best score.
    pub confidence: f64,
    /// Whether the root filter tracks.
    pub tracking: bool,
}

/// `{p}/pose`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PoseMessage {
    /// Schema version.
    pub version: u16,
    /// Frame index.
    pub frame: u64,
    /// Capture time, microseconds since the Unix epoch.
    pub capture_time_us: u64,
    /// Every joint, metres, by name.
    pub joints_m: std::collections::BTreeMap<&'static str, [f64; 3]>,
    /// Torso yaw, degrees.
    pub torso_yaw_deg: f64,
    /// Forward lean of the neck and shoulders under the head, degrees (0 upright).
    pub torso_lean_deg: f64,
    /// Sideways lean of the neck and shoulders under the head, degrees (0 upright; positive
    /// toward the user's right).
    pub torso_side_lean_deg: f64,
    /// Body sizes used, mm.
    pub dims_mm: Dims,
    /// Which filters track.
    pub tracking: Tracking,
    /// Best scores: root, shoulders, elbows.
    pub confidence: [f64; 5],
    /// The scheme.
    pub scheme: &'static str,
}

/// Sizes in the pose message.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Dims {
    /// Height.
    pub height: f64,
    /// Shoulder to elbow.
    pub upper_arm: f64,
    /// Elbow to wrist.
    pub forearm: f64,
    /// Wrist to fingertip.
    pub hand: f64,
}

/// Latency percentiles, ms.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Default)]
pub struct Latency {
    /// The last frame's.
    pub last: f64,
    /// Median over the last seconds.
    pub p50: f64,
    /// 99th percentile over the last seconds.
    pub p99: f64,
}

/// `{p}/tracker/status`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StatusMessage {
    /// Schema version.
    pub version: u16,
    /// Frames processed in the last second.
    pub fps: f64,
    /// Capture to publication, ms.
    pub latency_ms: Latency,
    /// Cameras that answered every round of the last frame.
    pub cameras_in_use: Vec<String>,
    /// Cameras left out of a round of the last frame, with why.
    pub cameras_missing: Vec<MissingCamera>,
    /// The scheme.
    pub scheme: &'static str,
    /// Particles per filter.
    pub particles: ww_model::config::ParticleCounts,
    /// Frames processed.
    pub frames: u64,
    /// Whether every filter tracks.
    pub tracking: bool,
    /// Lost tracks so far.
    pub losses: u32,
    /// The last frame processed.
    pub frame: Option<u64>,
}

/// A camera left out of a round.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct MissingCamera {
    /// Its name in the booth file.
    pub camera: String,
    /// Why: no answer within the deadline, an error it sent, an unreadable reply.
    pub reason: String,
}

/// The smoothing state and message building.
#[derive(Debug, Clone)]
pub struct Publisher {
    head: OneEuro,
    hands: [OneEuro; 2],
}

impl Publisher {
    /// One Euro filters with these parameters.
    pub fn new(min_cutoff_hz: f64, beta: f64) -> Self {
        Self {
            head: OneEuro::new(min_cutoff_hz, beta),
            hands: [OneEuro::new(min_cutoff_hz, beta), OneEuro::new(min_cutoff_hz, beta)],
        }
    }

    /// The three app messages for one estimate.
    pub fn messages(
        &mut self,
        e: &FrameEstimate,
        capture_time_us: u64,
        scheme: &'static str,
    ) -> (HandsMessage, HeadMessage, PoseMessage) {
        let t = capture_time_us as f64 * 1e-6;
        let j = &e.joints;
        let hand = |f: &mut OneEuro, p: glam::DVec3, confidence: f64, tracking: bool| Hand {
            position_m: m(f.filter(t, p)),
            raw_m: m(p),
            confidence: (confidence * 1000.0).round() / 1000.0,
            tracking,
        };
        let [lf, rf] = &mut self.hands;
        let hands = HandsMessage {
            version: SCHEMA_VERSION,
            frame: e.frame,
            capture_time_us,
            left: hand(lf, j.left_palm, e.confidence[3], e.tracking.shoulders[0] && e.tracking.elbows[0]),
            right: hand(rf, j.right_palm, e.confidence[4], e.tracking.shoulders[1] && e.tracking.elbows[1]),
            tracking: e.tracking.all(),
        };
        let head = HeadMessage {
            version: SCHEMA_VERSION,
            frame: e.frame,
            capture_time_us,
            position_m: m(self.head.filter(t, j.head)),
            raw_m: m(j.head),
            confidence: (e.confidence[0] * 1000.0).round() / 1000.0,
            tracking: e.tracking.root,
        };
        let joints_m = JOINT_NAMES.iter().copied().zip(j.to_array().map(m)).collect();
        let pose = PoseMessage {
            version: SCHEMA_VERSION,
            frame: e.frame,
            capture_time_us,
            joints_m,
            torso_yaw_deg: e.pose.torso_yaw_rad.to_degrees(),
            torso_lean_deg: e.pose.torso_lean_rad.to_degrees(),
            torso_side_lean_deg: e.pose.torso_side_lean_rad.to_degrees(),
            dims_mm: Dims {
                height: e.dims.height_mm,
                upper_arm: e.dims.upper_arm_mm,
                forearm: e.dims.forearm_mm,
                hand: e.dims.hand_mm,
            },
            tracking: e.tracking,
            confidence: e.confidence,
            scheme,
        };
        (hands, head, pose)
    }
}
