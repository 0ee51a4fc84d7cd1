//! From raw counts to a score in 0..1 and to weights (DESIGN.md section 5, thesis 4.2.2.6).
//!
//! Counts of all answering cameras are pooled before the ratios are taken, so a camera that
//! sees a part large counts more than one that sees it small, and a camera that does not see it
//! adds nothing. Score: `L_edge^we * L_interior^wi [* L_body^wb]` with
//! `L_edge = matched / (boundary + w_occluded hidden boundary)` and, by the configured interior, either
//! `L_notinside = 1 - inside feature / inside` (edge features: a limb's inside has no edges) or
//! `L_inside = inside feature / inside` (region features: a limb lies in the silhouette),
//! `L_body = feature the body covers / all feature`: a product, so a part must match edges and
//! not sit on features at once (a sum lets an empty place score half marks). Weights:
//! `exp(beta (score - best))`.

use ww_model::config::{Interior, LikelihoodConfig};
use ww_model::wire::{BodyCounts, PartCounts};

/// `x^w`, a weight of 1 (the shipped booth's edge and overlap weights) as `x` itself: what
/// `powf` returns for it (the exact result is representable), without the call.
#[inline]
pub(crate) fn weighted(x: f64, w: f64) -> f64 {
    if w == 1.0 { x } else { x.powf(w) }
}

/// Counts pooled over cameras (and parts).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Pooled {
    /// Boundary pixels in view.
    pub boundary: u64,
    /// Boundary pixels hidden by a nearer part (whole-body mode).
    pub occluded: u64,
    /// Matched boundary pixels.
    pub matched: u64,
    /// Inside pixels.
    pub inside: u64,
    /// Feature pixels inside.
    pub inside_feature: u64,
    /// Pixels inside the projected whole body (whole-body mode).
    pub body_inside: u64,
    /// Feature pixels the whole body covers (whole-body mode).
    pub body_feature: u64,
    /// All feature pixels of the frames (whole-body mode).
    pub feature_total: u64,
}

impl Pooled {
    /// Adds one camera's counts of one part.
    pub fn add(&mut self, c: &PartCounts) {
        if c.projected {
            self.boundary += u64::from(c.boundary);
            self.occluded += u64::from(c.boundary_occluded);
            self.matched += u64::from(c.boundary_matched);
            self.inside += u64::from(c.inside);
            self.inside_feature += u64::from(c.inside_feature);
        }
    }

    /// Adds one camera's whole-body counts.
    pub fn add_body(&mut self, b: &BodyCounts, feature_total: u32) {
        self.body_inside += u64::from(b.union_inside);
        self.body_feature += u64::from(b.union_feature);
        self.feature_total += u64::from(feature_total);
    }

    /// `L_edge`: matched boundary / (boundary in view + `occluded_weight` x hidden boundary),
    /// 0 when no camera saw an edge of it.
    pub fn edge(&self, occluded_weight: f64) -> f64 {
        if self.boundary == 0 {
            0.0
        } else {
            self.matched as f64 / (self.boundary as f64 + occluded_weight * self.occluded as f64)
        }
    }

    /// The share of feature pixels inside the projected part (0 when it covered none).
    pub fn filled(&self) -> f64 {
        if self.inside > 0 { self.inside_feature as f64 / self.inside as f64 } else { 0.0 }
    }

    /// The part score in 0..1 (0 when no camera saw an edge of it).
    pub fn score(&self, cfg: &LikelihoodConfig) -> f64 {
        if self.boundary == 0 {
            return 0.0;
        }
        let edge = self.edge(cfg.occluded_weight);
        let filled = self.filled();
        let interior = match cfg.interior {
            Interior::Empty if self.inside > 0 => 1.0 - filled,
            Interior::Empty => 0.0,
            Interior::Filled => filled,
        };
        weighted(edge, cfg.edge_weight) * weighted(interior, cfg.interior_weight)
    }

    /// How well the projected body and the feature region overlap: intersection over union,
    /// 0..1, pooled over cameras. Too short a limb leaves region unexplained, too long a limb
    /// covers background, so unlike a ratio over the part alone it has its peak at the right
    /// length (the online length estimate uses it).
    pub fn overlap(&self) -> f64 {
        let union = self.body_inside + self.feature_total - self.body_feature.min(self.feature_total);
        if union == 0 { 0.0 } else { self.body_feature as f64 / union as f64 }
    }

    /// The whole-body score in 0..1: the part terms times `L_body`.
    pub fn body_score(&self, cfg: &LikelihoodConfig) -> f64 {
        let body = if self.feature_total > 0 { self.body_feature as f64 / self.feature_total as f64 } else { 0.0 };
        self.score(cfg) * weighted(body, cfg.body_weight)
    }
}

/// Normalised weights `exp(beta (s - max s))`, into `out`; returns the best score.
pub fn weights(scores: &[f64], beta: f64, out: &mut Vec<f64>) -> f64 {
    let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    out.clear();
    out.extend(scores.iter().map(|&s| (beta * (s - best)).exp()));
    let sum: f64 = out.iter().sum();
    if sum > 0.0 && sum.is_finite() {
        out.iter_mut().for_each(|w| *w /= sum);
    } else {
        let n = out.len().max(1) as f64;
        out.iter_mut().for_each(|w| *w = 1.0 / n);
    }
    best
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn a_weight_of_one_is_the_power_to_the_bit() {
        let mut rng = ww_model::rng::Rng::new(3);
        let xs = (0..100_000).map(|k| if k % 2 == 0 { rng.uniform() } else { rng.range(0.0, 1e6) });
        for x in xs.chain([0.0, -0.0, 1.0, f64::MIN_POSITIVE, 5e-324, f64::MAX]) {
            assert_eq!(weighted(x, 1.0).to_bits(), x.powf(1.0).to_bits(), "{x:e}");
            assert_eq!(weighted(x, 0.5).to_bits(), x.powf(0.5).to_bits(), "{x:e}");
        }
    }

    /// A projected part's counts (test data for the scorers of other modules too).
    pub(crate) fn counts(boundary: u32, matched: u32, inside: u32, inside_feature: u32) -> PartCounts {
        PartCounts {
            projected: true,
            inside,
            inside_feature,
            boundary,
            boundary_matched: matched,
            boundary_dist_sum: 0,
            boundary_occluded: 0,
        }
    }

    #[test]
    fn pooling_weighs_cameras_by_what_they_see() {
        let mut cfg = LikelihoodConfig { interior: Interior::Empty, ..LikelihoodConfig::default() };
        let mut p = Pooled::default();
        p.add(&counts(100, 90, 1000, 50));
        p.add(&counts(10, 0, 100, 100));
        p.add(&PartCounts::default());
        assert_eq!(p.boundary, 110);
        let edge: f64 = 90.0 / 110.0;
        let notinside: f64 = 1.0 - 150.0 / 1100.0;
        assert!((p.score(&cfg) - edge * notinside.sqrt()).abs() < 1e-12);
        cfg.interior = Interior::Filled;
        assert!((p.score(&cfg) - edge * (150.0f64 / 1100.0).sqrt()).abs() < 1e-12);
        assert_eq!(Pooled::default().score(&cfg), 0.0);
    }

    #[test]
    fn a_hidden_boundary_counts_against_the_edge_term_by_its_weight() {
        // A forearm in view (100 boundary pixels, 90 matched) against one behind the torso
        // whose 10 boundary pixels left in view all match (90 hidden).
        let visible = counts(100, 90, 1000, 900);
        let hidden = PartCounts { boundary_occluded: 90, ..counts(10, 10, 1000, 1000) };
        let score = |c: &PartCounts, w: f64| {
            let mut p = Pooled::default();
            p.add(c);
            p.score(&LikelihoodConfig { occluded_weight: w, ..LikelihoodConfig::default() })
        };
        // Without the weight, hiding wins: its few edges in view all match.
        assert!(score(&hidden, 0.0) > score(&visible, 0.0));
        // At 0.5 the hidden edges count half as unmatched: 10 / (10 + 45).
        assert!(
            (Pooled { boundary: 10, matched: 10, occluded: 90, ..Pooled::default() }.edge(0.5) - 10.0 / 55.0).abs()
                < 1e-12
        );
        assert!(score(&visible, 0.5) > score(&hidden, 0.5));
        // A part with nothing hidden scores the same at any weight.
        assert_eq!(score(&visible, 0.0), score(&visible, 1.0));
    }

    #[test]
    fn weights_are_sharpened_and_normalised() {
        let mut w = Vec::new();
        let best = weights(&[0.5, 0.6, 0.2], 30.0, &mut w);
        assert_eq!(best, 0.6);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(w[1] > 0.9 && w[2] < 1e-4);
    }
}
