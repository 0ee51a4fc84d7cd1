//! A sphere's coverage class without walking its outline's rows: the hull probe only asks
//! whether a camera sees a cell and whether the cell is mostly feature there (docs/agent.md,
//! "Classified parts"). Two pixel boxes bound the outline's pixels, a square inside it and the
//! rectangle around it, and their counts (a row's two prefix lookups each) decide most cells;
//! the rest are counted exactly. Exact: a decided cell has the class its exact counts give.

use glam::{DMat3, DVec3};
use ww_model::quadric::{Conic, Ellipsoid, NEAR_PLANE_MM};
use ww_model::wire::{Coverage, PartCounts};

use crate::maps::FeatureMaps;
use crate::score::Scorer;

/// How far (px) the boxes keep from the outline, inside and out: far beyond the difference
/// between this sphere's conic and the scorer's general one (rounding, some 1e-10 px).
const MARGIN_PX: f64 = 1e-3;

/// How far (mm) past the near plane a sphere must lie for the boxes, so that the exact path
/// projects it too.
const NEAR_MARGIN_MM: f64 = 1.0;

/// Image pixels in columns `x0..=x1` and rows `y0..=y1` (already clipped; empty when reversed).
#[derive(Debug, Clone, Copy)]
struct PixelBox {
    x0: i32,
    x1: i32,
    y0: i32,
    y1: i32,
}

impl PixelBox {
    /// The pixel centres in the closed ranges `[u0, u1] x [v0, v1]`, clipped to `w x h`.
    fn closed((u0, u1): (f64, f64), (v0, v1): (f64, f64), w: i32, h: i32) -> Self {
        if !(u0 <= u1 && v0 <= v1) {
            return Self { x0: 0, x1: -1, y0: 0, y1: -1 };
        }
        Self { x0: ceil_in(u0, w), x1: floor_in(u1, w), y0: ceil_in(v0, h), y1: floor_in(v1, h) }
    }

    /// Pixels and feature pixels.
    fn counts(&self, maps: &FeatureMaps) -> (u32, u32) {
        if self.x0 > self.x1 || self.y0 > self.y1 {
            return (0, 0);
        }
        let (x0, x1) = (self.x0 as usize, self.x1 as usize);
        let feature = (self.y0..=self.y1).map(|y| maps.row_count(y as usize, x0, x1)).sum();
        ((self.x1 - self.x0 + 1) as u32 * (self.y1 - self.y0 + 1) as u32, feature)
    }
}

/// `ceil(t)` clamped to `0..=size`, and `floor(t)` clamped to `-1..size`, by truncation: `floor`
/// and `ceil` are library calls without SSE4.1 on x86-64.
fn ceil_in(t: f64, size: i32) -> i32 {
    let t = t.clamp(0.0, f64::from(size));
    let i = t as i32;
    if f64::from(i) < t { i + 1 } else { i }
}

fn floor_in(t: f64, size: i32) -> i32 {
    let t = t.clamp(-1.0, f64::from(size - 1));
    // Every t here is at least -1, where truncation and floor agree but on (-1, 0).
    let i = t as i32;
    if f64::from(i) > t { i - 1 } else { i }
}

impl Scorer {
    /// Part `e`'s coverage class against `share` of feature (see [`Coverage::of`]) as counts:
    /// the stand-ins of [`Coverage::stand_in`] where the boxes decide, else its exact coverage
    /// counts ([`Scorer::cover_part`]). Either way the class is the exact counts' class.
    pub fn classify_part(&mut self, maps: &FeatureMaps, e: &Ellipsoid, share: f64) -> PartCounts {
        match self.sphere_coverage(maps, e, share) {
            Some(class) => class.stand_in(),
            None => self.cover_part(maps, e),
        }
    }

    /// The class of a sphere well in front of the camera from its boxes, when they decide it
    /// (None: not a sphere, near the camera, or between the boxes' bounds).
    pub fn sphere_coverage(&self, maps: &FeatureMaps, e: &Ellipsoid, share: f64) -> Option<Coverage> {
        let r = e.semi_axes_mm.x;
        if e.semi_axes_mm.y != r || e.semi_axes_mm.z != r {
            return None;
        }
        let c = self.camera_from_world.transform_point3(e.centre_mm);
        if !c.is_finite() || c.z - r < NEAR_PLANE_MM + NEAR_MARGIN_MM {
            return None;
        }
        // The cone of rays touching the sphere, (d.c)^2 > (|c|^2 - r^2) |d|^2, in pixels.
        let s = c.length_squared() - r * r;
        let cone = DMat3::from_cols(c * c.x, c * c.y, c * c.z) - DMat3::from_diagonal(DVec3::splat(s));
        let outline = Conic::from_matrix(self.k_inverse.transpose() * cone * self.k_inverse);
        let (w, h) = (maps.width() as i32, maps.height() as i32);
        let (Some((v0, v1)), Some((u0, u1))) = (outline.row_extent(), outline.column_extent()) else {
            return None;
        };
        let (n_out, f_out) =
            PixelBox::closed((u0 - MARGIN_PX, u1 + MARGIN_PX), (v0 - MARGIN_PX, v1 + MARGIN_PX), w, h).counts(maps);
        if n_out == 0 {
            return Some(Coverage::Unseen);
        }
        // The largest square around the centre inside: its worst corner, F(centre + (s, +-s)) =
        // F(centre) + s^2 (a + c - 2|b|), still positive.
        let (cu, cv) = outline.centre()?;
        let m = outline.matrix();
        let worst = m.x_axis.x + m.y_axis.y - 2.0 * m.y_axis.x.abs();
        let peak = outline.value(cu, cv);
        if !(worst < 0.0 && peak > 0.0) {
            return None;
        }
        let half = (peak / -worst).sqrt() * (1.0 - 1e-9) - MARGIN_PX;
        let (n_in, f_in) = PixelBox::closed((cu - half, cu + half), (cv - half, cv + half), w, h).counts(maps);
        if n_in == 0 {
            return None;
        }
        // The exact counts lie between the boxes': feature from f_in to f_out, the rest from
        // n_in - f_in to n_out - f_out. The test `feature < share * inside` is decided when it
        // holds by half a pixel at the corner least in its favour (so no rounding can flip it).
        let margin = |feature: u32, rest: u32| share * f64::from(feature + rest) - f64::from(feature);
        if margin(f_out, n_in - f_in) >= 0.5 {
            Some(Coverage::Open)
        } else if margin(f_in, n_out - f_out) <= -0.5 {
            Some(Coverage::Filled)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::{DQuat, DVec3};
    use ww_model::config::Booth;
    use ww_model::quadric::Ellipsoid;
    use ww_model::rng::Rng;

    use ww_model::wire::Coverage;

    use crate::{FeatureMaps, Scorer};

    /// A feature image of filled discs and speckle, as a silhouette plugin's output.
    fn blobs(w: usize, h: usize, rng: &mut Rng) -> Vec<u8> {
        let discs: Vec<(f64, f64, f64)> =
            (0..12).map(|_| (rng.range(0.0, w as f64), rng.range(0.0, h as f64), rng.range(4.0, 40.0))).collect();
        (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f64, (i / w) as f64);
                let inside = discs.iter().any(|&(cx, cy, r)| (x - cx).powi(2) + (y - cy).powi(2) < r * r);
                if inside ^ (rng.uniform() < 0.02) { 128 } else { 0 }
            })
            .collect()
    }

    #[test]
    fn spheres_classify_as_their_exact_counts_and_most_without_counting() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let booth = Booth::load(&root.join("config/booth.toml")).expect("the shipped booth");
        let mut rng = Rng::new(11);
        let (mut decided, mut total, mut classes) = (0, 0, [0; 3]);
        for camera in booth.cameras() {
            let view = booth.pinhole(camera);
            let (w, h) = (view.width_px as usize, view.height_px as usize);
            let mut maps = FeatureMaps::new(6, 1.0);
            maps.build(&blobs(w, h, &mut rng), w);
            let mut scorer = Scorer::new(&view);
            for k in 0..3000 {
                // Cells of the probe's size and some larger, all over the booth, some out of
                // view or near a camera; one in four at a pixel-exact share of 0 or 1.
                let r = if k % 5 == 0 { rng.range(5.0, 400.0) } else { 50.0 };
                let centre = DVec3::new(rng.range(-1500.0, 1500.0), rng.range(0.0, 2600.0), rng.range(-500.0, 2600.0));
                let e = Ellipsoid { centre_mm: centre, semi_axes_mm: DVec3::splat(r), rotation: DQuat::IDENTITY };
                let share = match k % 4 {
                    0 => [0.0, 1.0][k % 8 / 4],
                    _ => rng.range(0.05, 0.95),
                };
                let exact = Coverage::of(&scorer.cover_part(&maps, &e), share);
                let fast = scorer.sphere_coverage(&maps, &e, share);
                if let Some(class) = fast {
                    assert_eq!(class, exact, "{} camera, sphere {e:?}, share {share}", camera.name);
                    decided += 1;
                }
                assert_eq!(Coverage::of(&scorer.classify_part(&maps, &e, share), share), exact);
                classes[exact as usize] += 1;
                total += 1;
            }
        }
        assert!(classes.iter().all(|&n| n > 300), "every class is tested: {classes:?}");
        assert!(decided * 10 > total * 6, "the boxes decided {decided} of {total}");
        // Not a sphere: always counted.
        let view = booth.pinhole(&booth.cameras()[0]);
        let mut maps = FeatureMaps::new(6, 1.0);
        maps.build(&vec![128; (view.width_px * view.height_px) as usize], view.width_px as usize);
        let egg = Ellipsoid {
            centre_mm: DVec3::new(0.0, 1300.0, 1000.0),
            semi_axes_mm: DVec3::new(50.0, 50.0, 60.0),
            rotation: DQuat::IDENTITY,
        };
        assert_eq!(Scorer::new(&view).sphere_coverage(&maps, &egg, 0.4), None);
    }
}
