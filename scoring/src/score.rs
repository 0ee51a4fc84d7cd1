//! The fast scorer: per part, the rows its outline conic spans (O(rows)). On each row: the
//! inside run, and the boundary as runs (the span's two ends, and the stretches the rows above
//! and below do not cover), all counted with prefix sums of the feature, the distance map and
//! the matched flags. Identical to [`crate::reference`]: the same spans as the per-pixel test
//! (model/src/quadric/conic.rs) and integer sums; tested to be.

use glam::{DMat3, DMat4, DVec3};
use ww_model::camera::PinholeCamera;
use ww_model::quadric::{Conic, Ellipsoid, NEAR_PLANE_MM, Quadric};
use ww_model::wire::{BodyCounts, PartCounts};

use crate::maps::FeatureMaps;
use crate::runs::{Runs, boundary_ends, clipped_len, merge, subtract_from_all};
use crate::shared::SharedParts;

/// A part's rows in the image: unclipped spans from `top`, empty rows as `(1, 0)`; the rows
/// just outside the image come from the conic (a boundary pixel on the image's edge needs them).
#[derive(Debug, Default, Clone)]
pub(crate) struct PartSpans {
    /// The ellipsoid and image height these spans are of: a request repeats parts (every arm
    /// hypothesis carries the same head and shoulders), and their spans are kept.
    pub(crate) source: Option<(Ellipsoid, i32)>,
    top: i32,
    spans: Vec<(i32, i32)>,
    pub(crate) depth: f64,
    conic: Option<Conic>,
    height: i32,
}

impl PartSpans {
    pub(crate) fn at(&self, row: i32) -> Option<(i32, i32)> {
        if row < 0 || row >= self.height {
            return self.conic.as_ref().and_then(|c| c.row_span_fast(row)).map(|s| (s.first_col, s.last_col));
        }
        let i = row - self.top;
        if i < 0 { None } else { self.spans.get(i as usize).copied().filter(|s| s.0 <= s.1) }
    }

    /// Whether any image row holds some of it.
    pub(crate) fn projected(&self) -> bool {
        !self.spans.is_empty()
    }

    /// The image rows it spans, clipped to the image.
    pub(crate) fn rows(&self) -> std::ops::Range<i32> {
        self.top.max(0)..(self.top + self.spans.len() as i32).min(self.height)
    }

    /// Its inside pixels and inside feature pixels (clipped to the image).
    pub(crate) fn inside(&self, maps: &FeatureMaps) -> PartCounts {
        let w = maps.width() as i32;
        let mut out = PartCounts { projected: self.projected(), ..PartCounts::default() };
        for (row, &(a, b)) in (self.top..).zip(&self.spans) {
            let (x0, x1) = (a.max(0), b.min(w - 1));
            if x0 <= x1 {
                out.inside += (x1 - x0 + 1) as u32;
                out.inside_feature += maps.row_count(row as usize, x0 as usize, x1 as usize);
            }
        }
        out
    }
}

/// Scores ellipsoids against one camera's maps; reuses its buffers across calls.
#[derive(Debug, Clone)]
pub struct Scorer {
    pub(crate) camera_from_world: DMat4,
    world_from_camera_t: DMat4,
    pub(crate) k_inverse: DMat3,
    parts: Vec<PartSpans>,
    shared: SharedParts,
    runs: Vec<(i32, i32)>,
    scratch: Vec<(i32, i32)>,
    nearer: Vec<usize>,
    layering: bool,
}

impl Scorer {
    /// A scorer for one camera's pinhole view.
    pub fn new(view: &PinholeCamera) -> Self {
        let camera_from_world = view.camera_from_world();
        Self {
            camera_from_world,
            world_from_camera_t: camera_from_world.inverse().transpose(),
            k_inverse: view.k_inverse(),
            parts: Vec::new(),
            shared: SharedParts::default(),
            runs: Vec::new(),
            scratch: Vec::new(),
            nearer: Vec::new(),
            layering: true,
        }
    }

    /// Whether a repeated own part is counted once for its run of particles (on by default;
    /// off, each particle counts it anew: the same counts, for tests and the benches).
    pub fn with_layering(mut self, on: bool) -> Self {
        self.layering = on;
        self
    }

    /// Whether the last particle's repeated own part was counted with the shared parts.
    #[cfg(test)]
    pub(crate) fn layered(&self) -> bool {
        self.shared.layered()
    }

    /// Camera-space depth of an ellipsoid's centre, mm (the occlusion order).
    pub fn depth(&self, e: &Ellipsoid) -> f64 {
        self.camera_from_world.transform_point3(e.centre_mm).z
    }

    /// The outline conic of a world ellipsoid in this camera (None: behind or around it). The
    /// camera-space quadric is eq. 18 with the inverse transform precomputed; the near-plane test
    /// uses the ellipsoid's own extent along the camera's z.
    pub fn conic(&self, e: &Ellipsoid) -> Option<Conic> {
        let m = &self.camera_from_world;
        let z_row = DVec3::new(m.x_axis.z, m.y_axis.z, m.z_axis.z);
        let z_centre = z_row.dot(e.centre_mm) + m.w_axis.z;
        // Extent along z: |S R^T z_row| for x = c + R S u, |u| = 1.
        let local = e.rotation.inverse() * z_row * e.semi_axes_mm;
        if z_centre - local.length() < NEAR_PLANE_MM {
            return None;
        }
        let q = e.quadric().0;
        let q_cam = Quadric(self.world_from_camera_t * q * self.world_from_camera_t.transpose());
        let (a, b, c) = q_cam.blocks();
        if c <= 0.0 {
            return None;
        }
        let bbt = DMat3::from_cols(b * b.x, b * b.y, b * b.z);
        Some(Conic::from_matrix(self.k_inverse.transpose() * (bbt - a * c) * self.k_inverse))
    }

    /// Scores one part on its own.
    pub fn score_part(&mut self, maps: &FeatureMaps, e: &Ellipsoid) -> PartCounts {
        let mut out = [PartCounts::default()];
        self.score_particle(maps, std::slice::from_ref(e), false, &mut out);
        out[0]
    }

    /// One part's coverage on its own: [`Self::score_part`]'s `projected`, `inside` and
    /// `inside_feature`, the boundary left at zero (and not walked).
    pub fn cover_part(&mut self, maps: &FeatureMaps, e: &Ellipsoid) -> PartCounts {
        let mut out = [PartCounts::default()];
        self.score_particle_in_context(maps, std::slice::from_ref(e), 0, false, 1, &mut out);
        out[0]
    }

    /// Scores the parts of one particle into `out` (one entry per part). With `occlusion`, a
    /// part's boundary pixels inside a nearer part (by centre depth) are left out, and the
    /// union's counts are returned.
    pub fn score_particle(
        &mut self,
        maps: &FeatureMaps,
        parts: &[Ellipsoid],
        occlusion: bool,
        out: &mut [PartCounts],
    ) -> BodyCounts {
        self.score_particle_in_context(maps, parts, 0, occlusion, 0, out)
    }

    /// [`Self::score_particle`] where the first `context` parts (an arm hypothesis's head and
    /// shoulders) are there only to occlude and for the union: their counts, `out[..context]`,
    /// are left as they are, which saves correcting them for the other parts' occlusion. Own
    /// part `k` (`parts[context + k]`) with bit `k` of `cover_only` set is counted for its
    /// coverage only: its boundary counts are zero, and not walked (it still occludes).
    pub fn score_particle_in_context(
        &mut self,
        maps: &FeatureMaps,
        parts: &[Ellipsoid],
        context: usize,
        occlusion: bool,
        cover_only: u16,
        out: &mut [PartCounts],
    ) -> BodyCounts {
        let (w, h) = (maps.width() as i32, maps.height() as i32);
        self.parts.resize_with(parts.len(), PartSpans::default);
        // First every part's spans (kept from the last particle when the part is the same);
        // `kept` counts the leading parts the last particle had too.
        let mut kept = 0;
        for (i, e) in parts.iter().enumerate() {
            if self.parts[i].source == Some((*e, h)) {
                kept += usize::from(kept == i);
                continue;
            }
            let conic = self.conic(e);
            let depth = self.depth(e);
            let p = &mut self.parts[i];
            p.source = Some((*e, h));
            p.spans.clear();
            p.top = 0;
            p.depth = f64::INFINITY;
            p.conic = conic;
            p.height = h;
            if let Some(conic) = conic {
                p.depth = depth;
                p.top = conic.row_spans_into(h as u32, &mut p.spans);
            }
        }
        // With occlusion, shared leading parts (an arm hypothesis's head and shoulders) are
        // counted once per frame and corrected only where the other parts reach; an own part
        // repeated from the last particle (an elbow round's upper arm) is counted with them.
        let shared = if occlusion {
            self.shared.prepare(&self.parts, kept, self.layering, maps, &mut self.runs, &mut self.scratch)
        } else {
            0
        };
        if shared > context {
            out[context..shared].copy_from_slice(&self.shared.active().counts()[context..]);
        }
        for (i, counts) in out.iter_mut().enumerate().take(parts.len()).skip(shared.max(context)) {
            let part = &self.parts[i];
            *counts = part.inside(maps);
            if !counts.projected || covers_only(cover_only, i - context) {
                continue;
            }
            // The parts nearer than this one (by centre depth), once for all its rows.
            self.nearer.clear();
            if occlusion {
                let depth = part.depth;
                self.nearer.extend((0..self.parts.len()).filter(|&j| j != i && self.parts[j].depth < depth));
            }
            if self.nearer.len() <= Runs::MAX_COVERS {
                add_boundary(&self.parts, i, &self.nearer, maps, counts);
                continue;
            }
            // More occluders than the small runs hold (only a request with many parts).
            for y in part.rows() {
                counts.boundary_occluded +=
                    occluded_runs(&self.parts, i, y, self.parts.len(), w, &mut self.runs, &mut self.scratch);
                for &(r0, r1) in &self.runs {
                    add_run(maps, y, r0, r1, w, counts);
                }
            }
        }
        if !occlusion {
            return BodyCounts::default();
        }
        if shared > 0 {
            let kept = self.shared.active();
            kept.occlude(&self.parts, maps, context, out, &mut self.runs, &mut self.scratch);
            // Kept own parts counted for their coverage only lose their boundary after its
            // correction, which takes from it.
            for (k, counts) in out[context..shared.max(context)].iter_mut().enumerate() {
                if covers_only(cover_only, k) {
                    *counts = PartCounts {
                        boundary: 0,
                        boundary_matched: 0,
                        boundary_dist_sum: 0,
                        boundary_occluded: 0,
                        ..*counts
                    };
                }
            }
            return kept.union_with(&self.parts, maps, &mut self.runs);
        }
        self.union(maps)
    }

    /// Pixels and feature pixels inside the union of the stored parts.
    fn union(&mut self, maps: &FeatureMaps) -> BodyCounts {
        let mut body = BodyCounts::default();
        for y in live_rows(&self.parts, maps.height() as i32) {
            row_union(&self.parts, y, maps.width() as i32, &mut self.runs);
            add_union(maps, y, &self.runs, &mut body);
        }
        body
    }
}

/// Whether own part `k` is counted for its coverage only.
fn covers_only(cover_only: u16, k: usize) -> bool {
    k < 16 && cover_only & (1 << k) != 0
}

/// The image rows some of `parts` cover.
pub(crate) fn live_rows(parts: &[PartSpans], height: i32) -> std::ops::Range<i32> {
    let live = || parts.iter().filter(|p| p.projected());
    let top = live().map(|p| p.top).min().unwrap_or(0);
    let bottom = live().map(|p| p.top + p.spans.len() as i32).max().unwrap_or(0);
    top.max(0)..bottom.min(height)
}

/// The union of `parts` on image row `y`, clipped to the image, as sorted disjoint runs.
pub(crate) fn row_union(parts: &[PartSpans], y: i32, width: i32, runs: &mut Vec<(i32, i32)>) {
    runs.clear();
    // One or two runs (an arm's two parts) stay in registers: pushed and read back, their
    // narrow stores stall the wide loads of the general merge.
    let (mut first, mut second) = (None, None);
    for p in parts {
        let Some((a, b)) = p.at(y) else { continue };
        let (a, b) = (a.max(0), b.min(width - 1));
        if a > b {
            continue;
        }
        if first.is_none() {
            first = Some((a, b));
        } else if second.is_none() {
            second = Some((a, b));
        } else {
            runs.push((a, b));
        }
    }
    match (first, second) {
        (None, _) => {}
        (Some(first), None) => runs.push(first),
        (Some(first), Some(second)) if runs.is_empty() => {
            let (first, second) = if second < first { (second, first) } else { (first, second) };
            if second.0 <= first.1 + 1 {
                runs.push((first.0, first.1.max(second.1)));
            } else {
                runs.extend([first, second]);
            }
        }
        (Some(first), Some(second)) => {
            runs.extend([first, second]);
            merge(runs);
        }
    }
}

/// Adds the pixels and feature pixels of disjoint in-image `runs` of row `y` to `body`.
pub(crate) fn add_union(maps: &FeatureMaps, y: i32, runs: &[(i32, i32)], body: &mut BodyCounts) {
    for &(a, b) in runs {
        body.union_inside += (b - a + 1) as u32;
        body.union_feature += maps.row_count(y as usize, a as usize, b as usize);
    }
}

/// The boundary runs of `parts[i]` on row `y` (its span's ends and what the rows above and
/// below do not cover), less the pixels inside nearer parts among `parts[..occluders]`, into
/// `runs` (empty when the part has no span there). Returns how many boundary pixels inside
/// the image (width `w`) the nearer parts covered.
pub(crate) fn occluded_runs(
    parts: &[PartSpans],
    i: usize,
    y: i32,
    occluders: usize,
    w: i32,
    runs: &mut Vec<(i32, i32)>,
    scratch: &mut Vec<(i32, i32)>,
) -> u32 {
    runs.clear();
    let Some((a, b)) = parts[i].at(y) else { return 0 };
    let (l, r) = boundary_ends((a, b), parts[i].at(y - 1), parts[i].at(y + 1));
    if r <= l + 1 {
        runs.push((a, b));
    } else {
        runs.push((a, l));
        runs.push((r, b));
    }
    let all = clipped_len(runs, w);
    let depth = parts[i].depth;
    for (j, other) in parts[..occluders].iter().enumerate() {
        if j == i || other.depth >= depth {
            continue;
        }
        if let Some(cover) = other.at(y) {
            subtract_from_all(runs, cover, scratch);
        }
    }
    all - clipped_len(runs, w)
}

/// Counts the boundary of `parts[i]` on its rows into `counts`, less (and counted as occluded)
/// the pixels inside the parts `nearer` (at most [`Runs::MAX_COVERS`]): the same pixels as
/// [`occluded_runs`], without its vectors.
fn add_boundary(parts: &[PartSpans], i: usize, nearer: &[usize], maps: &FeatureMaps, counts: &mut PartCounts) {
    debug_assert!(nearer.len() <= Runs::MAX_COVERS);
    let w = maps.width() as i32;
    let part = &parts[i];
    let mut runs = Runs::new();
    for y in part.rows() {
        let Some(span) = part.at(y) else { continue };
        runs.set_boundary(span, part.at(y - 1), part.at(y + 1));
        let mut unoccluded = None;
        for &j in nearer {
            if let Some(cover) = parts[j].at(y).filter(|&c| runs.touches(c)) {
                unoccluded.get_or_insert_with(|| clipped_len(runs.as_slice(), w));
                runs.subtract(cover);
            }
        }
        if let Some(all) = unoccluded {
            counts.boundary_occluded += all - clipped_len(runs.as_slice(), w);
        }
        for &(r0, r1) in runs.as_slice() {
            add_run(maps, y, r0, r1, w, counts);
        }
    }
}

/// Counts the boundary run `x0..=x1` of row `y` (clipped to the image).
#[inline]
pub(crate) fn add_run(maps: &FeatureMaps, y: i32, x0: i32, x1: i32, w: i32, counts: &mut PartCounts) {
    let (x0, x1) = (x0.max(0), x1.min(w - 1));
    if x0 > x1 {
        return;
    }
    let [_, dist, matched] = maps.row_sums(y as usize, x0 as usize, x1 as usize);
    counts.boundary += (x1 - x0 + 1) as u32;
    counts.boundary_matched += matched;
    counts.boundary_dist_sum += dist;
}
