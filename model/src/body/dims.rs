//! Body sizes from the user's height (da Vinci's proportions, section 4.2.1.1) with named
//! widths the thesis leaves open, and per-segment overrides.

use serde::{Deserialize, Serialize};

/// Segment sizes as fractions of the height. The lengths are da Vinci's; the widths, depths and
/// vertical offsets are anthropometric defaults (the thesis is silent on them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Proportions {
    /// Shoulder joint to shoulder joint (da Vinci: 1/4).
    pub shoulder_width: f64,
    /// Shoulder joint to elbow (da Vinci: 1/8).
    pub upper_arm: f64,
    /// Elbow to fingertip (da Vinci: 1/4).
    pub lower_arm_with_hand: f64,
    /// Wrist to fingertip (da Vinci: 1/10).
    pub hand: f64,
    /// Chin to crown (da Vinci: 1/8).
    pub head_height: f64,
    /// Head breadth (ear to ear).
    pub head_width: f64,
    /// Head length (glabella to back of the head).
    pub head_depth: f64,
    /// Head centre to the neck joint (base of the neck), straight down the torso.
    pub neck_drop: f64,
    /// Neck joint to the line through both shoulder joints.
    pub shoulder_drop: f64,
    /// Vertical thickness of the shoulders ellipsoid.
    pub shoulders_height: f64,
    /// Front-to-back depth of the shoulders ellipsoid.
    pub shoulders_depth: f64,
    /// Diameter of the upper-arm ellipsoid.
    pub upper_arm_width: f64,
    /// Diameter of the lower-arm (forearm and hand) ellipsoid.
    pub lower_arm_width: f64,
}

impl Default for Proportions {
    fn default() -> Self {
        Self {
            shoulder_width: 0.25,
            upper_arm: 0.125,
            lower_arm_with_hand: 0.25,
            hand: 0.10,
            head_height: 0.125,
            head_width: 0.088,
            head_depth: 0.11,
            neck_drop: 0.095,
            shoulder_drop: 0.02,
            shoulders_height: 0.07,
            shoulders_depth: 0.12,
            upper_arm_width: 0.055,
            lower_arm_width: 0.045,
        }
    }
}

/// Segment lengths measured on a particular person, overriding the proportions.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentOverrides {
    /// Shoulder joint to shoulder joint, mm.
    pub shoulder_width_mm: Option<f64>,
    /// Shoulder joint to elbow, mm.
    pub upper_arm_mm: Option<f64>,
    /// Elbow to wrist, mm.
    pub forearm_mm: Option<f64>,
    /// Wrist to fingertip, mm.
    pub hand_mm: Option<f64>,
    /// Chin to crown, mm.
    pub head_mm: Option<f64>,
}

/// The sizes of one person, mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BodyDims {
    /// Standing height.
    pub height_mm: f64,
    /// Chin to crown.
    pub head_height_mm: f64,
    /// Head breadth.
    pub head_width_mm: f64,
    /// Head length front to back.
    pub head_depth_mm: f64,
    /// Head centre to neck joint.
    pub neck_drop_mm: f64,
    /// Neck joint to shoulder line.
    pub shoulder_drop_mm: f64,
    /// Shoulder joint to shoulder joint.
    pub shoulder_width_mm: f64,
    /// Shoulders ellipsoid thickness.
    pub shoulders_height_mm: f64,
    /// Shoulders ellipsoid depth.
    pub shoulders_depth_mm: f64,
    /// Shoulder joint to elbow.
    pub upper_arm_mm: f64,
    /// Elbow to wrist.
    pub forearm_mm: f64,
    /// Wrist to fingertip.
    pub hand_mm: f64,
    /// Upper-arm diameter.
    pub upper_arm_width_mm: f64,
    /// Lower-arm diameter.
    pub lower_arm_width_mm: f64,
}

impl BodyDims {
    /// Sizes of a person of `height_mm` with the given proportions.
    pub fn from_height(height_mm: f64, p: &Proportions) -> Self {
        let h = height_mm;
        Self {
            height_mm: h,
            head_height_mm: p.head_height * h,
            head_width_mm: p.head_width * h,
            head_depth_mm: p.head_depth * h,
            neck_drop_mm: p.neck_drop * h,
            shoulder_drop_mm: p.shoulder_drop * h,
            shoulder_width_mm: p.shoulder_width * h,
            shoulders_height_mm: p.shoulders_height * h,
            shoulders_depth_mm: p.shoulders_depth * h,
            upper_arm_mm: p.upper_arm * h,
            forearm_mm: (p.lower_arm_with_hand - p.hand) * h,
            hand_mm: p.hand * h,
            upper_arm_width_mm: p.upper_arm_width * h,
            lower_arm_width_mm: p.lower_arm_width * h,
        }
    }

    /// The same person with some segments measured.
    pub fn with_overrides(mut self, o: &SegmentOverrides) -> Self {
        if let Some(v) = o.shoulder_width_mm {
            self.shoulder_width_mm = v;
        }
        if let Some(v) = o.upper_arm_mm {
            self.upper_arm_mm = v;
        }
        if let Some(v) = o.forearm_mm {
            self.forearm_mm = v;
        }
        if let Some(v) = o.hand_mm {
            self.hand_mm = v;
        }
        if let Some(v) = o.head_mm {
            self.head_height_mm = v;
        }
        self
    }

    /// Elbow to fingertip (the lower-arm ellipsoid's length).
    pub fn lower_arm_mm(&self) -> f64 {
        self.forearm_mm + self.hand_mm
    }

    /// Elbow to the palm centre along the forearm axis (0.2 H for da Vinci).
    pub fn palm_from_elbow_mm(&self) -> f64 {
        self.forearm_mm + 0.5 * self.hand_mm
    }

    /// Shoulder joint to palm centre with the arm straight.
    pub fn reach_mm(&self) -> f64 {
        self.upper_arm_mm + self.palm_from_elbow_mm()
    }

    /// The standing height implied by a head centre at `head_y_mm` above the floor: the head
    /// centre sits half a head below the crown.
    pub fn height_from_head_centre(head_y_mm: f64, p: &Proportions) -> f64 {
        head_y_mm / (1.0 - 0.5 * p.head_height)
    }

    /// Head centre height above the floor for a standing person.
    pub fn head_centre_height_mm(&self) -> f64 {
        self.height_mm - 0.5 * self.head_height_mm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn da_vinci_proportions_hold() {
        let d = BodyDims::from_height(1800.0, &Proportions::default());
        // Arm span equals the height.
        let span = d.shoulder_width_mm + 2.0 * (d.upper_arm_mm + d.lower_arm_mm());
        assert!((span - 1800.0).abs() < 1e-9);
        assert!((d.palm_from_elbow_mm() - 0.2 * 1800.0).abs() < 1e-9);
        assert!((d.forearm_mm - 0.15 * 1800.0).abs() < 1e-9);
        assert!((d.head_height_mm - 225.0).abs() < 1e-9);
    }

    #[test]
    fn overrides_replace_only_the_named_segments() {
        let base = BodyDims::from_height(1950.0, &Proportions::default());
        let o = SegmentOverrides { forearm_mm: Some(base.forearm_mm * 1.15), ..Default::default() };
        let d = base.with_overrides(&o);
        assert!((d.forearm_mm - 1.15 * 0.15 * 1950.0).abs() < 1e-9);
        assert_eq!(d.upper_arm_mm, base.upper_arm_mm);
        assert_eq!(d.hand_mm, base.hand_mm);
    }

    #[test]
    fn height_from_head_inverts_head_centre_height() {
        let p = Proportions::default();
        let d = BodyDims::from_height(1720.0, &p);
        let h = BodyDims::height_from_head_centre(d.head_centre_height_mm(), &p);
        assert!((h - 1720.0).abs() < 1e-9);
    }
}
