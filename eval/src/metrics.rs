//! The thesis's measures (chapter 5): hand error in cm (mean, standard deviation, share within
//! 5, 10, 15, 20 cm; tables 1, 2, 6, 7), body-part angle error in degrees (tables 3, 4), share
//! of frames tracking and the number of losses (table 5).

use serde::Serialize;
use ww_model::body::{Joints, Side, shoulder_line_yaw_rad};

/// Distribution of one error (cm or degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Distribution {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Share (0..1) within 5.
    pub within_5: f64,
    /// Share within 10.
    pub within_10: f64,
    /// Share within 15.
    pub within_15: f64,
    /// Share within 20.
    pub within_20: f64,
    /// Samples.
    pub samples: usize,
}

impl Distribution {
    /// From samples.
    pub fn of(samples: &[f64]) -> Self {
        let n = samples.len();
        if n == 0 {
            return Self::default();
        }
        let mean = samples.iter().sum::<f64>() / n as f64;
        let std = (samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        let [median, p95] = ww_model::stats::quantiles(samples.iter().copied(), [0.5, 0.95]);
        let within = |t: f64| samples.iter().filter(|&&s| s <= t).count() as f64 / n as f64;
        Self {
            mean,
            std,
            median,
            p95,
            within_5: within(5.0),
            within_10: within(10.0),
            within_15: within(15.0),
            within_20: within(20.0),
            samples: n,
        }
    }
}

/// Per-frame errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameErrors {
    /// Frame index.
    pub frame: u64,
    /// Left and right palm error, cm.
    pub hand_cm: [f64; 2],
    /// Angle errors of the left and right upper arm and lower arm, degrees.
    pub angle_deg: [f64; 4],
    /// Head centre error, cm.
    pub head_cm: f64,
    /// The estimated and the true head centre, mm (where a wrong lock-on sits).
    pub head_mm: [[f64; 3]; 2],
    /// The estimated and the true left and right palm, mm (`[[left estimate, left truth],
    /// [right estimate, right truth]]`: where a lost hand went).
    pub palms_mm: [[[f64; 3]; 2]; 2],
    /// The same for the shoulder joints (where the torso's yaw put them).
    pub shoulders_mm: [[[f64; 3]; 2]; 2],
    /// Error of the shoulder line's direction about the vertical, degrees (0 to 180): how far
    /// the torso's yaw and the shoulder joints' offsets turned it from the true one.
    pub shoulder_yaw_deg: f64,
    /// Whether the tracker said it tracked.
    pub tracking: bool,
    /// The tracker's best scores: root, left and right shoulder, left and right elbow.
    pub best_scores: [f64; 5],
}

/// A point rounded to 0.1 mm (the JSON stays short).
fn tenth_mm(p: glam::DVec3) -> [f64; 3] {
    (p * 10.0).round().to_array().map(|v| v / 10.0)
}

/// Compares an estimate with the truth.
pub fn frame_errors(
    frame: u64,
    estimate: &Joints,
    truth: &Joints,
    tracking: bool,
    best_scores: [f64; 5],
) -> FrameErrors {
    let hand = |side: Side| estimate.palm(side).distance(truth.palm(side)) / 10.0;
    let angle = |a: glam::DVec3, b: glam::DVec3| a.angle_between(b).to_degrees();
    let (els, ele, elp) = estimate.arm(Side::Left);
    let (tls, tle, tlp) = truth.arm(Side::Left);
    let (ers, ere, erp) = estimate.arm(Side::Right);
    let (trs, tre, trp) = truth.arm(Side::Right);
    FrameErrors {
        frame,
        hand_cm: [hand(Side::Left), hand(Side::Right)],
        angle_deg: [
            angle(ele - els, tle - tls),
            angle(ere - ers, tre - trs),
            angle(elp - ele, tlp - tle),
            angle(erp - ere, trp - tre),
        ]
        .map(|a| if a.is_finite() { a } else { 180.0 }),
        head_cm: estimate.head.distance(truth.head) / 10.0,
        head_mm: [estimate.head, truth.head].map(tenth_mm),
        palms_mm: [Side::Left, Side::Right].map(|side| [estimate.palm(side), truth.palm(side)].map(tenth_mm)),
        shoulders_mm: [Side::Left, Side::Right].map(|side| [estimate.arm(side).0, truth.arm(side).0].map(tenth_mm)),
        shoulder_yaw_deg: shoulder_yaw_error_deg(estimate, truth),
        tracking,
        best_scores,
    }
}

/// The angle about the vertical (y) between two joint sets' shoulder lines, left to right,
/// degrees in 0..=180 (0 when a line is vertical: no direction to compare).
fn shoulder_yaw_error_deg(estimate: &Joints, truth: &Joints) -> f64 {
    let heading = |j: &Joints| {
        let d = j.right_shoulder - j.left_shoulder;
        (d.x != 0.0 || d.z != 0.0).then(|| shoulder_line_yaw_rad(j.left_shoulder, j.right_shoulder))
    };
    let (Some(e), Some(t)) = (heading(estimate), heading(truth)) else { return 0.0 };
    let diff = (e - t).rem_euclid(std::f64::consts::TAU);
    diff.min(std::f64::consts::TAU - diff).to_degrees()
}

/// The summary of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Scheme.
    pub scheme: String,
    /// Feature plugin.
    pub plugin: String,
    /// Frames evaluated.
    pub frames: usize,
    /// Hand error, cm (both hands pooled).
    pub hand_error_cm: Distribution,
    /// Body-part angle error, degrees (four arm parts pooled).
    pub angle_error_deg: Distribution,
    /// Head error, cm.
    pub head_error_cm: Distribution,
    /// Shoulder line's yaw error, degrees (the torso's turn; `within_*` are 5 to 20 degrees).
    pub shoulder_yaw_error_deg: Distribution,
    /// Share of frames the tracker tracked.
    pub tracking_share: f64,
    /// Lost tracks.
    pub losses: u32,
    /// Frames per second of the whole evaluation (rendering included).
    pub fps: f64,
    /// Frames per second of the tracker's steps (scoring included).
    pub tracker_fps: f64,
    /// Particles per part.
    pub particles_per_part: usize,
    /// The user's height as measured, mm.
    pub measured_height_mm: f64,
    /// The arm lengths as measured, mm: upper arm, forearm.
    pub measured_arm_mm: [f64; 2],
    /// The truth's arm lengths, mm.
    pub true_arm_mm: [f64; 2],
    /// Median best elbow score (the arm hypotheses' score) of the frames whose hands are
    /// both within 5 cm, and of those with a hand more than 20 cm off: where the tracking and
    /// zero-movement thresholds sit on the score scale (docs/tracker.md).
    pub arm_score_median: ArmScores,
}

/// Median best arm scores on and off target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct ArmScores {
    /// Both hands within 5 cm.
    pub on_target: Option<f64>,
    /// A hand more than 20 cm off.
    pub off_target: Option<f64>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied()
}

impl Summary {
    /// Summarises per-frame errors.
    #[allow(clippy::too_many_arguments)]
    pub fn of(
        scenario: &str,
        scheme: &str,
        plugin: &str,
        errors: &[FrameErrors],
        losses: u32,
        fps: (f64, f64),
        particles_per_part: usize,
        measured: (f64, [f64; 2]),
        true_arm_mm: [f64; 2],
    ) -> Self {
        let hands: Vec<f64> = errors.iter().flat_map(|e| e.hand_cm).collect();
        let angles: Vec<f64> = errors.iter().flat_map(|e| e.angle_deg).collect();
        let heads: Vec<f64> = errors.iter().map(|e| e.head_cm).collect();
        let yaws: Vec<f64> = errors.iter().map(|e| e.shoulder_yaw_deg).collect();
        Self {
            scenario: scenario.to_owned(),
            scheme: scheme.to_owned(),
            plugin: plugin.to_owned(),
            frames: errors.len(),
            hand_error_cm: Distribution::of(&hands),
            angle_error_deg: Distribution::of(&angles),
            head_error_cm: Distribution::of(&heads),
            shoulder_yaw_error_deg: Distribution::of(&yaws),
            tracking_share: errors.iter().filter(|e| e.tracking).count() as f64 / errors.len().max(1) as f64,
            losses,
            fps: fps.0,
            tracker_fps: fps.1,
            particles_per_part,
            measured_height_mm: measured.0,
            measured_arm_mm: measured.1,
            true_arm_mm,
            arm_score_median: ArmScores {
                on_target: median(
                    errors
                        .iter()
                        .filter(|e| e.hand_cm.iter().all(|&h| h <= 5.0))
                        .flat_map(|e| [e.best_scores[3], e.best_scores[4]])
                        .collect(),
                ),
                off_target: median(
                    errors
                        .iter()
                        .filter(|e| e.hand_cm.iter().any(|&h| h > 20.0))
                        .flat_map(|e| [e.best_scores[3], e.best_scores[4]])
                        .collect(),
                ),
            },
        }
    }
}

/// The thesis's own numbers (decomposed scheme B, four users; scheme A on one sequence).
pub mod thesis {
    /// Table 6 and 7 (decomposed, all four users): hand error cm mean, std, within 5/10/15/20.
    pub const HAND_CM: (f64, f64, [f64; 4]) = (14.22683, 10.5657, [0.1578947, 0.40, 0.6631579, 0.7684211]);
    /// Table 6 and 7: angle error degrees mean, std, within 5/10/15/20.
    pub const ANGLE_DEG: (f64, f64, [f64; 4]) = (24.08291, 24.30338, [0.09210526, 0.2815789, 0.4842105, 0.5921053]);
    /// Table 1 and 2, scheme A: hand error mean, std, within 5/10/15/20.
    pub const HAND_CM_A: (f64, f64, [f64; 4]) = (24.767186, 25.585963, [0.1470588, 0.2941176, 0.55882353, 0.5882353]);
    /// Table 1 and 2, scheme B on the same sequence.
    pub const HAND_CM_B: (f64, f64, [f64; 4]) = (11.37441, 9.117545, [0.3055556, 0.58333333, 0.7777778, 0.86111111]);
    /// Table 3 and 4, scheme A: angle error.
    pub const ANGLE_DEG_A: (f64, f64, [f64; 4]) = (41.25354, 46.08328, [0.1029412, 0.308824, 0.4411765, 0.54411765]);
    /// Table 3 and 4, scheme B.
    pub const ANGLE_DEG_B: (f64, f64, [f64; 4]) = (17.07226, 19.31595, [0.1527778, 0.4444444, 0.6666667, 0.73611111]);
    /// Table 5: tracking share and losses, schemes A and B.
    pub const TRACKING: [(f64, u32); 2] = [(0.75, 3), (0.8333333, 2)];
    /// Section 5.2: frames per second with 150 particles on one 2 GHz PC.
    pub const FPS: f64 = 5.1;
    /// Particles per part in the thesis's evaluation.
    pub const PARTICLES: usize = 150;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distributions_count_shares() {
        let d = Distribution::of(&[1.0, 4.0, 6.0, 12.0, 30.0]);
        assert!((d.mean - 10.6).abs() < 1e-12);
        assert_eq!((d.within_5, d.within_10, d.within_15, d.within_20), (0.4, 0.6, 0.8, 0.8));
        assert_eq!(d.median, 6.0);
    }

    #[test]
    fn the_shoulder_yaw_error_is_the_turn_about_the_vertical() {
        use glam::{DQuat, DVec3};
        let joints = |yaw_deg: f64, lift_mm: f64| {
            let turn = DQuat::from_rotation_y(yaw_deg.to_radians());
            let mut j = Joints::from_array([DVec3::ZERO; 10]);
            j.left_shoulder = turn * DVec3::new(-200.0, 1400.0, 0.0);
            j.right_shoulder = turn * DVec3::new(200.0, 1400.0 + lift_mm, 0.0);
            j
        };
        let err = |a: &Joints, b: &Joints| shoulder_yaw_error_deg(a, b);
        assert!(err(&joints(0.0, 0.0), &joints(0.0, 0.0)).abs() < 1e-9);
        // A raised shoulder tilts the line but does not turn it.
        assert!(err(&joints(0.0, 80.0), &joints(0.0, 0.0)).abs() < 1e-9);
        assert!((err(&joints(35.0, 0.0), &joints(-60.0, 0.0)) - 95.0).abs() < 1e-9);
        // Across the wrap: 170 and -170 are 20 degrees apart; a line turned round is 180 off.
        assert!((err(&joints(170.0, 0.0), &joints(-170.0, 0.0)) - 20.0).abs() < 1e-9);
        assert!((err(&joints(180.0, 0.0), &joints(0.0, 0.0)) - 180.0).abs() < 1e-9);
    }
}
