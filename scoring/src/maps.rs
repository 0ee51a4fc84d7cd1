//! The per-frame scoring maps an agent builds once from the feature image: row prefix sums of
//! the feature and each pixel's distance to the nearest edge pixel (1/16 px, capped).
//!
//! A feature image has two levels (plugins/README.md): [`EDGE`] (255) marks edges, any other
//! nonzero value marks a feature region without an edge (a silhouette's interior). Inside counts
//! and the whole-body coverage count every nonzero pixel; the boundary match measures the
//! distance to edge pixels only. Plugins that only output 0 and 255 have edges everywhere.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::dt::{DtScratch, capped_squared_distance};

/// Source of [`FeatureMaps::generation`]: every build of any maps gets a new one.
static GENERATIONS: AtomicU64 = AtomicU64::new(1);

/// The feature value of an edge pixel; other nonzero values are region without an edge.
pub const EDGE: u8 = 255;

/// Distances are stored in 1/16 pixel.
pub const DIST_SCALE: u32 = 16;

/// Scoring maps of one frame.
#[derive(Debug, Clone, Default)]
pub struct FeatureMaps {
    width: usize,
    height: usize,
    feature: Vec<u8>,
    edge: Vec<u8>,
    /// Per row, `width + 1` prefix sums of (feature, distance, matched), interleaved so one
    /// cache line serves all three lookups of a run.
    prefix: Vec<[u32; 3]>,
    dist: Vec<u16>,
    feature_total: u32,
    cap_px: u16,
    tolerance_16: u16,
    squared: Vec<u32>,
    scratch: DtScratch,
    lut: Vec<u16>,
    generation: u64,
}

impl FeatureMaps {
    /// Empty maps; [`Self::build`] sizes them. Distances are capped at `cap_px`; a pixel within
    /// `tolerance_px` of a feature pixel counts as matched.
    pub fn new(cap_px: u16, tolerance_px: f32) -> Self {
        Self { cap_px, tolerance_16: (tolerance_px * DIST_SCALE as f32).round() as u16, ..Self::default() }
    }

    /// Builds the maps from a feature image (`width * height` bytes: nonzero = feature,
    /// [`EDGE`] = edge), reusing every buffer.
    pub fn build(&mut self, feature: &[u8], width: usize) {
        let height = feature.len() / width;
        let n = width * height;
        self.width = width;
        self.height = height;
        self.feature.clear();
        self.feature.extend(feature[..n].iter().map(|&f| u8::from(f != 0)));
        self.edge.clear();
        self.edge.extend(feature[..n].iter().map(|&f| u8::from(f == EDGE)));
        self.squared.resize(n, 0);
        capped_squared_distance(&self.edge, width, self.cap_px, &mut self.squared, &mut self.scratch);
        let cap = u32::from(self.cap_px);
        let lut_len = (cap * cap + 1) as usize;
        if self.lut.len() != lut_len {
            self.lut = (0..lut_len).map(|d2| ((d2 as f64).sqrt() * f64::from(DIST_SCALE)).round() as u16).collect();
        }
        let capped = (cap * DIST_SCALE) as u16;
        self.dist.resize(n, 0);
        for (d, &s) in self.dist.iter_mut().zip(&self.squared) {
            *d = if (s as usize) < lut_len { self.lut[s as usize] } else { capped };
        }
        // Row prefix sums of the feature, the distance and "matched": every run is two lookups.
        self.prefix.resize((width + 1) * height, [0; 3]);
        let mut total = 0u32;
        for y in 0..height {
            let (f_row, d_row) = (&self.feature[y * width..(y + 1) * width], &self.dist[y * width..(y + 1) * width]);
            let pre = &mut self.prefix[y * (width + 1)..(y + 1) * (width + 1)];
            pre[0] = [0; 3];
            let mut acc = [0u32; 3];
            for ((p, &f), &d) in pre[1..].iter_mut().zip(f_row).zip(d_row) {
                acc[0] += u32::from(f);
                acc[1] += u32::from(d);
                acc[2] += u32::from(d <= self.tolerance_16);
                *p = acc;
            }
            total += acc[0];
        }
        self.feature_total = total;
        self.generation = GENERATIONS.fetch_add(1, Ordering::Relaxed);
    }

    /// Which build these maps hold (0: never built): a scorer's counts of one build are not
    /// reused for another.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    #[inline]
    fn run(&self, y: usize, x0: usize, x1: usize, k: usize) -> u32 {
        let base = y * (self.width + 1);
        self.prefix[base + x1 + 1][k] - self.prefix[base + x0][k]
    }

    /// (feature, distance sum, matched) over columns `x0..=x1` of row `y`.
    #[inline]
    pub fn row_sums(&self, y: usize, x0: usize, x1: usize) -> [u32; 3] {
        let base = y * (self.width + 1);
        let (a, b) = (self.prefix[base + x0], self.prefix[base + x1 + 1]);
        [b[0] - a[0], b[1] - a[1], b[2] - a[2]]
    }

    /// Sum of distances (1/16 px) over columns `x0..=x1` of row `y`.
    pub fn row_dist(&self, y: usize, x0: usize, x1: usize) -> u32 {
        self.run(y, x0, x1, 1)
    }

    /// Matched pixels (within the tolerance of a feature pixel) over columns `x0..=x1` of row `y`.
    pub fn row_matched(&self, y: usize, x0: usize, x1: usize) -> u32 {
        self.run(y, x0, x1, 2)
    }

    /// Whether pixel `(x, y)` is within the tolerance of an edge pixel.
    pub fn is_matched(&self, x: usize, y: usize) -> bool {
        self.dist(x, y) <= self.tolerance_16
    }

    /// Width, pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height, pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Feature pixels in the frame.
    pub fn feature_total(&self) -> u32 {
        self.feature_total
    }

    /// Whether pixel `(x, y)` is a feature pixel.
    pub fn is_feature(&self, x: usize, y: usize) -> bool {
        self.feature[y * self.width + x] != 0
    }

    /// Feature pixels in columns `x0..=x1` of row `y` (two prefix lookups).
    pub fn row_count(&self, y: usize, x0: usize, x1: usize) -> u32 {
        self.run(y, x0, x1, 0)
    }

    /// Distance of pixel `(x, y)` to the nearest edge pixel, 1/16 px, capped.
    pub fn dist(&self, x: usize, y: usize) -> u16 {
        self.dist[y * self.width + x]
    }

    /// The distance cap, pixels.
    pub fn cap_px(&self) -> u16 {
        self.cap_px
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefix_sums_and_distances_agree_with_direct_counting() {
        let (w, h) = (20usize, 10usize);
        let mut f = vec![0u8; w * h];
        f[3 * w + 5] = 255;
        f[3 * w + 9] = 1;
        f[7 * w + 19] = 255;
        let mut m = FeatureMaps::new(4, 2.0);
        m.build(&f, w);
        assert_eq!(m.feature_total(), 3);
        assert_eq!(m.row_count(3, 0, 19), 2);
        assert_eq!(m.row_count(3, 6, 9), 1);
        assert_eq!(m.row_count(3, 6, 8), 0);
        assert_eq!(m.dist(5, 3), 0);
        assert_eq!(m.dist(5, 5), 32, "two pixels below the feature pixel");
        assert_eq!(m.dist(6, 4), 23, "sqrt(2) in 1/16 px");
        assert_eq!(m.dist(0, 9), 64, "far away: the cap of 4 px");
        assert_eq!(m.row_dist(5, 4, 6), 36 + 32 + 36, "sqrt(5), 2, sqrt(5) px in 1/16 px");
        assert_eq!(m.row_matched(5, 0, 19), 2, "columns 5 and 19 of row 5 are within 2 px of an edge (9 is region)");
        assert!(m.is_matched(6, 4) && !m.is_matched(0, 9));
        // Region pixels (nonzero, not 255) count as feature but are no edges.
        let mut r = vec![0u8; w * h];
        r[2 * w + 2] = 128;
        r[2 * w + 3] = EDGE;
        let mut m2 = FeatureMaps::new(4, 2.0);
        m2.build(&r, w);
        assert_eq!(m2.feature_total(), 2);
        assert!(m2.is_feature(2, 2) && m2.is_feature(3, 2));
        assert_eq!(m2.dist(3, 2), 0);
        assert_eq!(m2.dist(2, 2), 16, "one pixel from the edge pixel, not zero on the region pixel");
        // Rebuilding reuses buffers and forgets the old frame.
        m.build(&vec![0u8; w * h], w);
        assert_eq!(m.feature_total(), 0);
        assert_eq!(m.dist(5, 3), 64);
    }
}
