//! The per-frame passes over a camera's pixels (over the lit booth): the person traced against
//! its parts, then the booth's pixels in the person's shadow darkened.
//!
//! Two ways, the same shapes and shading. The exact passes test every pixel against every part
//! its tile can hold (and every booth pixel against every part that can shade it): the
//! reference. The adaptive passes first do that on every other pixel of every other row (the
//! anchors); a pixel between anchors that all saw the same part (or none, or the same part's
//! shadow, or none) is tested against that part alone, and every other pixel as in the exact
//! pass. A part thinner than two pixels that falls between anchors is lost; nothing the person
//! is made of is that thin at the booth's distances (the test measures how many pixels differ).
//! A first level of anchors four pixels apart tested fewer parts still (0.40 of the exact
//! passes' tests against 0.51) but took longer (0.81 of the exact passes' time against 0.74;
//! why was not measured), and was not kept.

use glam::DVec3;

use super::person::Primitive;
use super::seen::Seen;
use super::{CameraView, RenderStats, Renderer, Scratch, TILE, shade};

/// No part at this pixel (in `Scratch::hit`), or no part shades it (`Scratch::shade_by`).
pub(super) const NO_PART: u8 = u8::MAX;

/// The anchors around a pixel that is not one (every coordinate even), or `None` when one of
/// them is outside the frame.
#[inline]
fn anchors_around(x: usize, y: usize, width: usize, height: usize) -> Option<([usize; 4], usize)> {
    let xs = if x & 1 == 1 { [x - 1, x + 1] } else { [x, x] };
    let ys = if y & 1 == 1 { [y - 1, y + 1] } else { [y, y] };
    if xs[1] >= width || ys[1] >= height {
        return None;
    }
    let at = |xx: usize, yy: usize| yy * width + xx;
    match (x & 1, y & 1) {
        (1, 1) => Some(([at(xs[0], ys[0]), at(xs[1], ys[0]), at(xs[0], ys[1]), at(xs[1], ys[1])], 4)),
        (1, _) => Some(([at(xs[0], y), at(xs[1], y), 0, 0], 2)),
        _ => Some(([at(x, ys[0]), at(x, ys[1]), 0, 0], 2)),
    }
}

/// The one value every anchor holds, if they agree.
#[inline]
fn agreed(values: &[u8], anchors: &[usize]) -> Option<u8> {
    let first = values[anchors[0]];
    anchors[1..].iter().all(|&a| values[a] == first).then_some(first)
}

impl Renderer {
    /// The nearest part along pixel `(x, y)`'s ray among the tile's `bits`: its index, ray
    /// parameter and normal.
    #[inline]
    fn trace_pixel(
        view: &CameraView,
        seen: &[Seen],
        boxes: &[Option<[usize; 4]>],
        bits: u64,
        (x, y): (usize, usize),
        stats: &mut RenderStats,
    ) -> Option<(usize, f64, DVec3)> {
        let idx = y * view.width + x;
        let d = DVec3::from_array(view.dirs[idx].map(f64::from));
        let mut best = None;
        let mut t_max = f64::from(view.static_t[idx]);
        let mut rest = bits;
        while rest != 0 {
            let i = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            let Some([bx0, bx1, by0, by1]) = boxes[i] else { continue };
            if x < bx0 || x > bx1 || y < by0 || y > by1 {
                continue;
            }
            let shape = &seen[i];
            stats.person_tests += 1;
            if !shape.may_hit(d, 0.0) {
                continue;
            }
            if let Some((t, normal)) = shape.intersect(d, t_max) {
                t_max = t;
                best = Some((i, t, normal));
            }
        }
        stats.traced += 1;
        best
    }

    /// Writes a person pixel (counted in the booth's pass).
    #[inline]
    fn put_person(
        &self,
        view: &CameraView,
        prims: &[Primitive],
        idx: usize,
        (i, t, normal): (usize, f64, DVec3),
        hit: &mut [u8],
        out: &mut [u8],
    ) {
        let d = DVec3::from_array(view.dirs[idx].map(f64::from));
        let c = shade(prims[i].albedo, normal, view.origin + d * t, self.light, 1.0);
        out[idx * 3..idx * 3 + 3].copy_from_slice(&c);
        hit[idx] = i as u8;
    }

    /// Traces the person: `scratch.hit` holds each pixel's part (or [`NO_PART`]).
    pub(super) fn trace_person(
        &self,
        view: &CameraView,
        prims: &[Primitive],
        adaptive: bool,
        scratch: &mut Scratch,
        out: &mut [u8],
        stats: &mut RenderStats,
    ) {
        let tw = view.width.div_ceil(TILE);
        let Scratch { tiles, boxes, seen, hit, .. } = scratch;
        let tile_pixels = |t: usize, step: usize| {
            let (tx, ty) = (t % tw, t / tw);
            let ys = (ty * TILE..((ty + 1) * TILE).min(view.height)).step_by(step);
            ys.flat_map(move |y| (tx * TILE..((tx + 1) * TILE).min(view.width)).step_by(step).map(move |x| (x, y)))
        };
        let live = || tiles.iter().enumerate().filter(|(_, b)| **b != 0).map(|(t, b)| (t, *b));
        if !adaptive {
            for (t, bits) in live() {
                for (x, y) in tile_pixels(t, 1) {
                    if let Some(h) = Self::trace_pixel(view, seen, boxes, bits, (x, y), stats) {
                        self.put_person(view, prims, y * view.width + x, h, hit, out);
                    }
                }
            }
            return;
        }
        // Anchors first (tiles start at even pixels, so a tile's anchors are its own).
        for (t, bits) in live() {
            for (x, y) in tile_pixels(t, 2) {
                if let Some(h) = Self::trace_pixel(view, seen, boxes, bits, (x, y), stats) {
                    self.put_person(view, prims, y * view.width + x, h, hit, out);
                }
            }
        }
        for (t, bits) in live() {
            for (x, y) in tile_pixels(t, 1) {
                if x & 1 == 0 && y & 1 == 0 {
                    continue;
                }
                let idx = y * view.width + x;
                let around = anchors_around(x, y, view.width, view.height);
                let same = around.and_then(|(a, n)| agreed(hit, &a[..n]));
                let found = match same {
                    Some(NO_PART) => None,
                    Some(part) => {
                        let i = usize::from(part);
                        let d = DVec3::from_array(view.dirs[idx].map(f64::from));
                        stats.person_tests += 1;
                        match seen[i].intersect(d, f64::from(view.static_t[idx])) {
                            Some((t, normal)) => Some((i, t, normal)),
                            None => Self::trace_pixel(view, seen, boxes, bits, (x, y), stats),
                        }
                    }
                    None => Self::trace_pixel(view, seen, boxes, bits, (x, y), stats),
                };
                if let Some(h) = found {
                    self.put_person(view, prims, idx, h, hit, out);
                }
            }
        }
    }

    /// The part whose shadow falls on booth pixel `idx` (the first found), or [`NO_PART`].
    #[inline]
    fn shadow_at(view: &CameraView, seen: &[Seen], cells: &[u64], idx: usize, stats: &mut RenderStats) -> u8 {
        let mut rest = cells[usize::from(view.light_cell[idx])];
        if rest == 0 {
            return NO_PART;
        }
        let [dx, dy, dz, dist] = view.from_light[idx].map(f64::from);
        let dir = DVec3::new(dx, dy, dz);
        while rest != 0 {
            let i = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            stats.shadow_tests += 1;
            if seen[i].may_hit(dir, 0.0) && seen[i].intersect(dir, dist - 1.0).is_some() {
                return i as u8;
            }
        }
        NO_PART
    }

    /// Darkens the booth pixels in the person's shadow (`out` holds the lit booth and the
    /// person). Only the light cells a part can shade are visited, pixel by pixel as the
    /// reference did over the whole frame: the same pixels, the same tests.
    pub(super) fn shade_booth(
        &self,
        view: &CameraView,
        prims: &[Primitive],
        adaptive: bool,
        scratch: &mut Scratch,
        out: &mut [u8],
        stats: &mut RenderStats,
    ) {
        let Scratch { seen_from_light, shadow_cells, hit, shade_by, .. } = scratch;
        seen_from_light.clear();
        seen_from_light.extend(prims.iter().map(|p| Seen::new(&p.shape, self.light)));
        if !(self.shadows && self.shadow_grid(prims, seen_from_light, shadow_cells)) {
            return;
        }
        let (w, h) = (view.width, view.height);
        let seen = &seen_from_light[..];
        let live = || (0..shadow_cells.len()).filter(|&c| shadow_cells[c] != 0).flat_map(|c| view.cell_pixels(c));
        if adaptive {
            shade_by.clear();
            shade_by.resize(w * h, NO_PART);
            for &[x, y] in live() {
                let (x, y) = (usize::from(x), usize::from(y));
                let idx = y * w + x;
                if x & 1 == 0 && y & 1 == 0 && hit[idx] == NO_PART {
                    shade_by[idx] = Self::shadow_at(view, seen, shadow_cells, idx, stats);
                }
            }
        }
        for &[x, y] in live() {
            let (x, y) = (usize::from(x), usize::from(y));
            let idx = y * w + x;
            if hit[idx] != NO_PART {
                continue;
            }
            let by = if !adaptive {
                Self::shadow_at(view, seen, shadow_cells, idx, stats)
            } else if x & 1 == 0 && y & 1 == 0 {
                shade_by[idx]
            } else {
                // Anchors on the person say nothing about the booth behind it.
                let around = anchors_around(x, y, w, h)
                    .filter(|(a, n)| a[..*n].iter().all(|&i| hit[i] == NO_PART))
                    .and_then(|(a, n)| agreed(shade_by, &a[..n]));
                match around {
                    Some(NO_PART) => NO_PART,
                    Some(part) => {
                        let [dx, dy, dz, dist] = view.from_light[idx].map(f64::from);
                        stats.shadow_tests += 1;
                        if seen[usize::from(part)].intersect(DVec3::new(dx, dy, dz), dist - 1.0).is_some() {
                            part
                        } else {
                            Self::shadow_at(view, seen, shadow_cells, idx, stats)
                        }
                    }
                    None => Self::shadow_at(view, seen, shadow_cells, idx, stats),
                }
            };
            if by != NO_PART {
                stats.shadow += 1;
                out[idx * 3..idx * 3 + 3].copy_from_slice(&view.shadowed[idx]);
            }
        }
    }
}
