//! The user's size, measured online (the thesis's constant hand offset came from fixed
//! proportions, 5.1.2.3 and 6.2): the height from the tracked head (standing on the floor: the
//! head's upper heights over the last seconds, so a crouch or a deep lean does not shrink the
//! body), and
//! the forearm-with-hand length from length candidates scored alongside each elbow round (by
//! their balanced coverage of the feature region, see `tracker.rs`), followed by a slow filter.
//!
//! The upper arm keeps its proportion of the height: it lies against the torso, which the
//! model's shoulders ellipsoid covers only in part, so a longer upper arm explains torso region
//! and its candidates drift long (+10 to +22 % on gestures and tall-long-arms, measured with
//! `ww eval`), while the forearm's far end is free against the background.

use std::collections::VecDeque;

use ww_model::body::{BodyDims, Proportions};

/// Candidate lengths relative to the current estimate.
const CANDIDATES: [f64; 5] = [0.9, 0.95, 1.0, 1.05, 1.1];
/// How far an observation moves the estimate.
const GAIN: f64 = 0.15;
/// The height's smoothing.
const HEIGHT_GAIN: f64 = 0.1;
/// Confident head heights kept for the standing height: 10 s at 30 fps. The upper body model
/// has no knees: a person who crouches lowers the head, and a height read from each frame's
/// head shrank the whole body with it (mocap-punch's boxer crouches by up to 43 cm for 4 s,
/// frames 300 to 420, which the proportions read as a user 46 cm shorter).
const HEIGHT_WINDOW: usize = 300;
/// The standing head is the window's head below which this share of it lies: the size holds
/// while the user stands for at least the rest of the window (a crouch of up to 8 s in 10), and
/// heads tracked too high on less than that do not lift it.
const HEIGHT_QUANTILE: f64 = 0.8;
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
    /// The last `HEIGHT_WINDOW` confident head heights, mm, and a buffer to rank them in.
    heads_mm: VecDeque<f64>,
    ranked_mm: Vec<f64>,
}

impl Lengths {
    /// Starts from a default height and the proportions.
    pub fn new(height_mm: f64, proportions: Proportions, enabled: bool) -> Self {
        let (heads_mm, ranked_mm) = (VecDeque::with_capacity(HEIGHT_WINDOW), Vec::with_capacity(HEIGHT_WINDOW));
        Self { proportions, height_mm, lower_scale: 1.0, enabled, heads_mm, ranked_mm }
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
            let standing = self.standing_head_mm(y);
            let h = BodyDims::height_from_head_centre(standing, &self.proportions).clamp(1300.0, 2300.0);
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

    /// Keeps `y` in the window and returns the window's standing head height.
    fn standing_head_mm(&mut self, y: f64) -> f64 {
        if self.heads_mm.len() == HEIGHT_WINDOW {
            self.heads_mm.pop_front();
        }
        self.heads_mm.push_back(y);
        self.ranked_mm.clear();
        self.ranked_mm.extend(self.heads_mm.iter().copied());
        let k = ((self.ranked_mm.len() - 1) as f64 * HEIGHT_QUANTILE).round() as usize;
        *self.ranked_mm.select_nth_unstable_by(k, f64::total_cmp).1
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

    #[test]
    fn a_crouch_does_not_shrink_the_body_and_a_shorter_user_is_found() {
        let p = Proportions::default();
        let head = |height: f64| BodyDims::from_height(height, &p).head_centre_height_mm();
        let mut l = Lengths::new(1750.0, p, false);
        for _ in 0..HEIGHT_WINDOW {
            l.observe(Some(head(1800.0)), false, &[]);
        }
        assert!((l.dims().height_mm - 1800.0).abs() < 1.0, "{}", l.dims().height_mm);
        // Four seconds with the head 40 cm lower.
        for _ in 0..120 {
            l.observe(Some(head(1800.0) - 400.0), false, &[]);
        }
        assert!((l.dims().height_mm - 1800.0).abs() < 1.0, "the crouch: {}", l.dims().height_mm);
        // A user who stays lower is a shorter user, once most of the window says so.
        for _ in 0..HEIGHT_WINDOW {
            l.observe(Some(head(1600.0)), false, &[]);
        }
        assert!((l.dims().height_mm - 1600.0).abs() < 1.0, "{}", l.dims().height_mm);
    }
}
