//! The user's size, measured online (the thesis's constant hand offset came from fixed
//! proportions, 5.1.2.3 and 6.2): the height from the tracked head (standing on the floor), and
//! the forearm-with-hand length from length candidates scored alongside each elbow round (by
//! their balanced coverage of the feature region, see `tracker.rs`), followed by a slow filter.
//!
//! The upper arm keeps its proportion of the height: it lies against the torso, which the
//! model's shoulders ellipsoid covers only in part, so a longer upper arm explains torso region
//! and its candidates drift long (+10 to +22 % on gestures and tall-long-arms, measured with
//! `ww eval`), while the forearm's far end is free against the background.

use ww_model::body::{BodyDims, Proportions};

/// Candidate lengths relative to the current estimate.
const CANDIDATES: [f64; 5] = [0.9, 0.95, 1.0, 1.05, 1.1];
/// How far an observation moves the estimate.
const GAIN: f64 = 0.15;
/// The height's smoothing.
const HEIGHT_GAIN: f64 = 0.1;
/// How far the forearm may depart from the proportions: some four standard deviations of the
/// forearm-to-height ratio among adults.
const SCALE_RANGE: [f64; 2] = [0.8, 1.2];
/// A candidate set this flat says nothing.
const MIN_CONTRAST: f64 = 0.01;

/// The size estimate.
#[derive(Debug, Clone)]
pub struct Lengths {
    proportions: Proportions,
    height_mm: f64,
    lower_scale: f64,
    enabled: bool,
}

impl Lengths {
    /// Starts from a default height and the proportions.
    pub fn new(height_mm: f64, proportions: Proportions, enabled: bool) -> Self {
        Self { proportions, height_mm, lower_scale: 1.0, enabled }
    }

    /// The sizes in use.
    pub fn dims(&self) -> BodyDims {
        let d = BodyDims::from_height(self.height_mm, &self.proportions);
        BodyDims { forearm_mm: d.forearm_mm * self.lower_scale, hand_mm: d.hand_mm * self.lower_scale, ..d }
    }

    /// Forearm-with-hand length candidates (relative to the current length) to score this
    /// frame (none when the estimate is off).
    pub fn lower_candidates(&self) -> &'static [f64] {
        if self.enabled { &CANDIDATES } else { &[] }
    }

    /// One frame's evidence: the head height (when the root tracks) and the candidates' scores
    /// (used when all filters track and move).
    pub fn observe(&mut self, head_y_mm: Option<f64>, arms_stable: bool, lower: &[f64]) {
        if let Some(y) = head_y_mm {
            let h = BodyDims::height_from_head_centre(y, &self.proportions).clamp(1300.0, 2300.0);
            self.height_mm += HEIGHT_GAIN * (h - self.height_mm);
        }
        if !(self.enabled && arms_stable) {
            return;
        }
        let (Some(best), Some(lo)) =
            (lower.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)), lower.iter().copied().reduce(f64::min))
        else {
            return;
        };
        if best.1 - lo < MIN_CONTRAST {
            return;
        }
        self.lower_scale =
            (self.lower_scale * (1.0 + GAIN * (CANDIDATES[best.0] - 1.0))).clamp(SCALE_RANGE[0], SCALE_RANGE[1]);
    }

    /// The current forearm-with-hand length relative to the proportions.
    pub fn lower_scale(&self) -> f64 {
        self.lower_scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn height_follows_the_head_and_the_forearm_follows_the_best_candidate() {
        let p = Proportions::default();
        let mut l = Lengths::new(1750.0, p, true);
        let head = BodyDims::from_height(1950.0, &p).head_centre_height_mm();
        for _ in 0..100 {
            // The longest candidate always scores best.
            l.observe(Some(head), true, &[0.3, 0.35, 0.4, 0.45, 0.5]);
        }
        assert!((l.dims().height_mm - 1950.0).abs() < 1.0, "{}", l.dims().height_mm);
        assert_eq!(l.lower_scale(), SCALE_RANGE[1], "up to the bound");
        let d = l.dims();
        let base = BodyDims::from_height(d.height_mm, &p);
        assert_eq!(d.upper_arm_mm, base.upper_arm_mm, "the upper arm keeps its proportion");
        assert!((d.forearm_mm / base.forearm_mm - l.lower_scale()).abs() < 1e-12);
        // A flat candidate set, or arms not stable: no change.
        let before = l.lower_scale();
        l.observe(None, true, &[0.5; 5]);
        l.observe(None, false, &[0.9, 0.1, 0.1, 0.1, 0.1]);
        assert_eq!(l.lower_scale(), before);
        // Off: no candidates.
        assert!(Lengths::new(1750.0, p, false).lower_candidates().is_empty());
    }
}
