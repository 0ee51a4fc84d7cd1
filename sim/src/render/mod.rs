//! The renderer: RGB frames through each camera's full Tsai model (distortion included).
//!
//! The booth is static, so each camera's view of it is traced once (colour lit and in shadow,
//! and the direction from the light to each pixel's surface, binned in an octahedral map). Per
//! frame the person's parts are binned into image tiles and into the light's direction cells,
//! so only pixels a part can cover are traced against it and only booth pixels a part can shade
//! are tested for shadow. Sensor noise comes from a table of
//! Gaussian draws, flicker from one gain per camera and frame: both seeded, so a scenario,
//! seed and frame always give the same bytes.

pub mod booth;
mod passes;
pub mod person;
pub mod seen;
pub mod shapes;

use glam::{DVec2, DVec3};
use ww_model::camera::TsaiCamera;
use ww_model::rng::Rng;

use crate::scenario::RenderSpec;
use person::Primitive;
use seen::Seen;

/// Share of light that is not direct (walls, ceiling).
const AMBIENT: f64 = 0.38;
/// Direct light's share.
const DIRECT: f64 = 0.72;
/// Direct light left in a shadow (light bounced from the screen and walls).
const SHADOW_FILL: f64 = 0.3;
/// Noise table size (a power of two).
const NOISE_LEN: usize = 1 << 20;
/// Fixed-point scale of the noise table and the flicker gain (a power of two).
const NOISE_SCALE: f64 = 256.0;
const NOISE_SHIFT: u32 = 8;

/// One camera's precomputed view of the static booth.
#[derive(Debug, Clone)]
struct CameraView {
    camera: TsaiCamera,
    width: usize,
    height: usize,
    origin: DVec3,
    /// Unit ray direction per pixel (f32: the cache is read every frame).
    dirs: Vec<[f32; 3]>,
    /// Ray parameter of the booth surface per pixel, mm.
    static_t: Vec<f32>,
    lit: Vec<[u8; 3]>,
    shadowed: Vec<[u8; 3]>,
    /// The light-direction cell of each pixel's surface point.
    light_cell: Vec<u16>,
    /// Unit direction from the light to the surface point, and the distance.
    from_light: Vec<[f32; 4]>,
    /// The pixels of each light cell: cell `c` holds `cell_pixels[cell_start[c]..cell_start[c + 1]]`
    /// (in pixel order, as `(x, y)`: no division per pixel), so the booth pass visits only the
    /// cells a shadow can fall in.
    cell_start: Vec<u32>,
    cell_pixels: Vec<[u16; 2]>,
}

/// Side of the square tiles the person's parts are binned into, pixels.
const TILE: usize = 16;
/// Cells across the octahedral map of directions from the light (about 1.6 degrees each).
const SHADOW_GRID: usize = 128;
/// Largest angle between a direction and its cell's centre direction (the test measures 0.033
/// rad below the horizontal; this leaves a margin).
const CELL_HALF_DIAGONAL_RAD: f64 = 0.036;

/// Scratch space reused from frame to frame (one per rendering thread).
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    boxes: Vec<Option<[usize; 4]>>,
    tiles: Vec<u64>,
    shadow_cells: Vec<u64>,
    /// Per pixel, the part the camera sees there (or `passes::NO_PART`).
    hit: Vec<u8>,
    /// Per booth anchor pixel, the part whose shadow falls there (or `passes::NO_PART`).
    shade_by: Vec<u8>,
    /// The parts seen from the camera, and from the light.
    seen: Vec<Seen>,
    seen_from_light: Vec<Seen>,
}

/// What a render did (for tests and benchmarks).
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct RenderStats {
    /// Pixels traced against every part their tile can hold (the adaptive passes test most
    /// pixels against one part instead, counted only in `person_tests`).
    pub traced: usize,
    /// Pixels showing the person.
    pub person: usize,
    /// Pixels in the person's shadow.
    pub shadow: usize,
    /// Part tests (cheap reject or exact) while tracing the person.
    pub person_tests: usize,
    /// Part tests while looking for shadows.
    pub shadow_tests: usize,
}

/// Renders the booth and a person through a set of cameras.
#[derive(Debug, Clone)]
pub struct Renderer {
    views: Vec<CameraView>,
    light: DVec3,
    shadows: bool,
    flicker: f64,
    seed: u64,
    noise: Vec<i16>,
    /// Centre direction of each light cell.
    cell_dirs: Vec<DVec3>,
}

/// Directions from the light are binned in an octahedral map with the light's "down" (-y) at
/// its centre: directions below the horizontal fill the continuous inner diamond.
/// The direction at the centre of a light cell (inverse of [`light_cell`]).
fn cell_direction(cell: usize) -> DVec3 {
    let n = SHADOW_GRID as f64;
    let u = ((cell % SHADOW_GRID) as f64 + 0.5) / n * 2.0 - 1.0;
    let v = ((cell / SHADOW_GRID) as f64 + 0.5) / n * 2.0 - 1.0;
    let z = 1.0 - u.abs() - v.abs();
    let (x, y) = if z < 0.0 { ((1.0 - v.abs()) * u.signum(), (1.0 - u.abs()) * v.signum()) } else { (u, v) };
    // Back from the map's frame (x, z, -y) to the world.
    DVec3::new(x, -z, y).normalize()
}

fn light_cell(dir: DVec3) -> u16 {
    let (x, y, z) = (dir.x, dir.z, -dir.y);
    let l1 = x.abs() + y.abs() + z.abs();
    let (mut u, mut v) = (x / l1, y / l1);
    if z < 0.0 {
        (u, v) = ((1.0 - v.abs()) * u.signum(), (1.0 - u.abs()) * v.signum());
    }
    let n = SHADOW_GRID as f64;
    let cu = ((u * 0.5 + 0.5) * n).clamp(0.0, n - 1.0) as usize;
    let cv = ((v * 0.5 + 0.5) * n).clamp(0.0, n - 1.0) as usize;
    (cv * SHADOW_GRID + cu) as u16
}

impl Renderer {
    /// Traces the static booth for every camera (the expensive part, done once).
    pub fn new(cameras: &[TsaiCamera], spec: &RenderSpec, seed: u64) -> Self {
        let light = DVec3::from_array(spec.light_mm);
        let views = cameras.iter().map(|c| CameraView::new(c, light)).collect();
        let mut rng = Rng::derive(seed, 0x6e_6f69_7365);
        let noise = (0..NOISE_LEN)
            .map(|_| (rng.normal() * spec.noise_sigma * NOISE_SCALE).round().clamp(-32000.0, 32000.0) as i16)
            .collect();
        let cell_dirs = (0..SHADOW_GRID * SHADOW_GRID).map(cell_direction).collect();
        Self { views, light, shadows: spec.shadows, flicker: spec.flicker, seed, noise, cell_dirs }
    }

    /// Frame size of a camera, pixels.
    pub fn size(&self, camera: usize) -> (usize, usize) {
        (self.views[camera].width, self.views[camera].height)
    }

    /// Renders camera `camera`'s frame `frame` with the person `prims` (empty: the empty booth)
    /// into `out` (RGB, `width * height * 3` bytes), with the adaptive passes. At most 64 parts.
    pub fn render(
        &self,
        camera: usize,
        prims: &[Primitive],
        frame: u64,
        scratch: &mut Scratch,
        out: &mut [u8],
    ) -> RenderStats {
        let stats = self.render_with(camera, prims, true, scratch, out);
        self.sensor(camera, frame, out);
        stats
    }

    /// [`Self::render`] without the sensor's flicker and noise: the lit booth with the person
    /// and its shadow (what a recording keeps; [`Self::sensor`] finishes the frame).
    pub fn render_scene(
        &self,
        camera: usize,
        prims: &[Primitive],
        scratch: &mut Scratch,
        out: &mut [u8],
    ) -> RenderStats {
        self.render_with(camera, prims, true, scratch, out)
    }

    /// A camera's view of the lit, empty booth (RGB, `width * height * 3` bytes): every frame
    /// before the person, its shadow and the sensor.
    pub fn lit_booth(&self, camera: usize) -> &[u8] {
        self.views[camera].lit.as_flattened()
    }

    /// [`Self::render`] with every pixel tested against every part: the reference.
    pub fn render_exact(
        &self,
        camera: usize,
        prims: &[Primitive],
        frame: u64,
        scratch: &mut Scratch,
        out: &mut [u8],
    ) -> RenderStats {
        let stats = self.render_with(camera, prims, false, scratch, out);
        self.sensor(camera, frame, out);
        stats
    }

    fn render_with(
        &self,
        camera: usize,
        prims: &[Primitive],
        adaptive: bool,
        scratch: &mut Scratch,
        out: &mut [u8],
    ) -> RenderStats {
        let view = &self.views[camera];
        let n = view.width * view.height;
        assert_eq!(out.len(), n * 3, "output buffer must be width * height * 3 bytes");
        assert!(prims.len() <= 64, "at most 64 parts");
        let mut stats = RenderStats::default();
        scratch.hit.clear();
        scratch.hit.resize(n, passes::NO_PART);
        // The lit booth everywhere first; the person and the shadows are written over it.
        out.copy_from_slice(view.lit.as_flattened());
        Self::bin_parts(view, prims, scratch);
        self.trace_person(view, prims, adaptive, scratch, out, &mut stats);
        stats.person = scratch.hit.iter().filter(|&&h| h != passes::NO_PART).count();
        self.shade_booth(view, prims, adaptive, scratch, out, &mut stats);
        stats
    }

    /// Bins the parts' image boxes into tiles and sees every part from the camera.
    fn bin_parts(view: &CameraView, prims: &[Primitive], scratch: &mut Scratch) {
        let (tw, th) = (view.width.div_ceil(TILE), view.height.div_ceil(TILE));
        scratch.tiles.clear();
        scratch.tiles.resize(tw * th, 0);
        scratch.boxes.clear();
        for (i, p) in prims.iter().enumerate() {
            let [s0, s1] = p.shape.hull_spheres();
            // The union of the end spheres' images, clipped only then: a limb whose far end is
            // out of the frame still covers the pixels between its near end and the frame's
            // edge (clipping each sphere first lost them: tall-long-arms frame 107 rendered the
            // ceiling camera's forearms cut off past the elbow).
            let b = view.clip(view.sphere_image(s0.0, s0.1).union(view.sphere_image(s1.0, s1.1)));
            if let Some([x0, x1, y0, y1]) = b {
                for ty in y0 / TILE..=y1 / TILE {
                    for tx in x0 / TILE..=x1 / TILE {
                        scratch.tiles[ty * tw + tx] |= 1 << i;
                    }
                }
            }
            scratch.boxes.push(b);
        }
        scratch.seen.clear();
        scratch.seen.extend(prims.iter().map(|p| Seen::new(&p.shape, view.origin)));
    }

    /// Marks, for every part, the light-direction cells its shadow can fall in. False when
    /// there is nothing to shade.
    fn shadow_grid(&self, prims: &[Primitive], seen: &[Seen], cells: &mut Vec<u64>) -> bool {
        cells.clear();
        cells.resize(SHADOW_GRID * SHADOW_GRID, 0);
        let n = SHADOW_GRID as f64;
        for (i, p) in prims.iter().enumerate() {
            let (mut lo, mut hi) = (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN));
            let mut everywhere = false;
            for (sc, sr) in p.shape.hull_spheres() {
                let sv = sc - self.light;
                let sd = sv.length();
                if sd <= sr * 1.05 {
                    everywhere = true;
                    break;
                }
                let sa = sv / sd;
                let f1 = sa.any_orthonormal_vector();
                let f2 = sa.cross(f1);
                let rim = sr * sd / (sd * sd - sr * sr).sqrt();
                for k in 0..16 {
                    let a = f64::from(k) * std::f64::consts::TAU / 16.0;
                    let dir = (sc + (f1 * a.cos() + f2 * a.sin()) * rim - self.light).normalize();
                    // Near or above the horizontal the map folds: cover everything instead.
                    if dir.y > -0.05 {
                        everywhere = true;
                    }
                    let c = usize::from(light_cell(dir));
                    let uv = DVec2::new((c % SHADOW_GRID) as f64, (c / SHADOW_GRID) as f64);
                    lo = lo.min(uv);
                    hi = hi.max(uv);
                }
            }
            let (u0, u1, v0, v1) = if everywhere {
                (0, SHADOW_GRID - 1, 0, SHADOW_GRID - 1)
            } else {
                let margin = 1.0 + 0.05 * (hi - lo).max_element();
                let c = |x: f64| x.clamp(0.0, n - 1.0) as usize;
                (c(lo.x - margin), c(hi.x + margin), c(lo.y - margin), c(hi.y + margin))
            };
            // Keep the cells whose centre ray passes within the part plus a cell's width.
            let (bc, br) = p.shape.bound();
            let margin = ((bc - self.light).length() + br) * CELL_HALF_DIAGONAL_RAD;
            for v in v0..=v1 {
                for u in u0..=u1 {
                    let cell = v * SHADOW_GRID + u;
                    if everywhere || seen[i].may_hit(self.cell_dirs[cell], margin) {
                        cells[cell] |= 1 << i;
                    }
                }
            }
        }
        !prims.is_empty()
    }

    /// Flicker (one gain per camera and frame) and sensor noise, in place. The noise is a window
    /// of the seeded table starting at a per-frame random offset (two plain loops, vectorised).
    pub fn sensor(&self, camera: usize, frame: u64, out: &mut [u8]) {
        let mut rng = Rng::derive(self.seed, (frame << 8) | camera as u64);
        let gain = (1.0 + self.flicker * rng.normal()).clamp(0.5, 1.5);
        let g = (gain * NOISE_SCALE).round() as i32;
        let start = rng.below(NOISE_LEN);
        let first = (NOISE_LEN - start).min(out.len());
        let (head, tail) = out.split_at_mut(first);
        apply_sensor(head, &self.noise[start..start + first], g);
        for (chunk, noise) in tail.chunks_mut(NOISE_LEN).zip(std::iter::repeat(&self.noise[..])) {
            apply_sensor(chunk, &noise[..chunk.len()], g);
        }
    }
}

/// `v' = clamp((v g + n + s/2) / s)`, all in the table's fixed point `s = NOISE_SCALE`.
fn apply_sensor(out: &mut [u8], noise: &[i16], gain: i32) {
    const HALF: i32 = NOISE_SCALE as i32 / 2;
    for (v, &n) in out.iter_mut().zip(noise) {
        *v = ((i32::from(*v) * gain + i32::from(n) + HALF) >> NOISE_SHIFT).clamp(0, 255) as u8;
    }
}

impl CameraView {
    fn new(camera: &TsaiCamera, light: DVec3) -> Self {
        let (width, height) = (camera.width_px as usize, camera.height_px as usize);
        let n = width * height;
        let origin = camera.centre_in_world_mm();
        let mut view = Self {
            camera: camera.clone(),
            width,
            height,
            origin,
            dirs: Vec::with_capacity(n),
            static_t: Vec::with_capacity(n),
            lit: Vec::with_capacity(n),
            shadowed: Vec::with_capacity(n),
            light_cell: Vec::with_capacity(n),
            from_light: Vec::with_capacity(n),
            cell_start: Vec::new(),
            cell_pixels: Vec::new(),
        };
        for y in 0..height {
            for x in 0..width {
                let d = camera.ray_through_pixel(DVec2::new(x as f64, y as f64)).direction.as_vec3().as_dvec3();
                view.dirs.push(d.as_vec3().to_array());
                match booth::trace(origin, d) {
                    Some(hit) => {
                        view.static_t.push(hit.t as f32);
                        view.lit.push(shade(hit.albedo, hit.normal, hit.point, light, 1.0));
                        view.shadowed.push(shade(hit.albedo, hit.normal, hit.point, light, SHADOW_FILL));
                        let to = hit.point - light;
                        let dist = to.length();
                        let dir = (to / dist).as_vec3();
                        view.light_cell.push(light_cell(dir.as_dvec3()));
                        view.from_light.push([dir.x, dir.y, dir.z, dist as f32]);
                    }
                    None => {
                        view.static_t.push(f32::MAX);
                        view.lit.push([0, 0, 0]);
                        view.shadowed.push([0, 0, 0]);
                        view.light_cell.push(0);
                        view.from_light.push([0.0, 1.0, 0.0, 0.0]);
                    }
                }
            }
        }
        // Pixels by light cell (a counting sort).
        let cells = SHADOW_GRID * SHADOW_GRID;
        view.cell_start = vec![0; cells + 1];
        for &c in &view.light_cell {
            view.cell_start[usize::from(c) + 1] += 1;
        }
        for c in 0..cells {
            view.cell_start[c + 1] += view.cell_start[c];
        }
        let mut next = view.cell_start.clone();
        view.cell_pixels = vec![[0; 2]; n];
        for (idx, &c) in view.light_cell.iter().enumerate() {
            let slot = &mut next[usize::from(c)];
            // Cameras are at most MAX_FRAME_SIDE (8192) pixels a side (the booth check).
            view.cell_pixels[*slot as usize] = [(idx % width) as u16, (idx / width) as u16];
            *slot += 1;
        }
        view
    }

    /// The pixels of light cell `cell`.
    fn cell_pixels(&self, cell: usize) -> &[[u16; 2]] {
        &self.cell_pixels[self.cell_start[cell] as usize..self.cell_start[cell + 1] as usize]
    }

    /// A pixel box (unclipped) that holds a sphere's image. The sphere's tangent cone is
    /// sampled around its rim and each sample projected through the full model; a margin
    /// covers the sampling.
    fn sphere_image(&self, centre: DVec3, radius: f64) -> ImageBox {
        let v = centre - self.origin;
        let dist = v.length();
        if dist <= radius * 1.05 {
            return ImageBox::Everywhere;
        }
        let axis = v / dist;
        let e1 = axis.any_orthonormal_vector();
        let e2 = axis.cross(e1);
        let rim = radius * dist / (dist * dist - radius * radius).sqrt();
        let (mut lo, mut hi) = (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN));
        for k in 0..16 {
            let a = f64::from(k) * std::f64::consts::TAU / 16.0;
            let p = centre + (e1 * a.cos() + e2 * a.sin()) * rim;
            if !self.camera.is_in_front(p) {
                return ImageBox::Everywhere;
            }
            let px = self.camera.project_world_to_pixel(p);
            lo = lo.min(px);
            hi = hi.max(px);
        }
        let margin = 2.0 + 0.03 * (hi - lo).max_element();
        ImageBox::Box(lo - margin, hi + margin)
    }

    /// `[x0, x1, y0, y1]` (inclusive) of a box clipped to the frame, or `None` outside it.
    fn clip(&self, b: ImageBox) -> Option<[usize; 4]> {
        let (w, h) = (self.width as f64, self.height as f64);
        match b {
            ImageBox::Everywhere => Some([0, self.width - 1, 0, self.height - 1]),
            ImageBox::Box(lo, hi) => {
                let (x0, x1) = (lo.x.max(0.0), hi.x.min(w - 1.0));
                let (y0, y1) = (lo.y.max(0.0), hi.y.min(h - 1.0));
                (x0 <= x1 && y0 <= y1).then(|| [x0 as usize, x1.ceil() as usize, y0 as usize, y1.ceil() as usize])
            }
        }
    }
}

/// Where a shape's image can lie, pixels, before clipping to the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ImageBox {
    /// Anywhere (the shape reaches behind or around the camera).
    Everywhere,
    /// Inside the box from the first corner to the second.
    Box(DVec2, DVec2),
}

impl ImageBox {
    fn union(self, other: Self) -> Self {
        match (self, other) {
            (Self::Box(a0, a1), Self::Box(b0, b1)) => Self::Box(a0.min(b0), a1.max(b1)),
            _ => Self::Everywhere,
        }
    }
}

/// Lambert shading with a point light; `direct` scales the direct light (1 lit, less in shadow).
fn shade(albedo: DVec3, normal: DVec3, point: DVec3, light: DVec3, direct: f64) -> [u8; 3] {
    let to_light = light - point;
    let dist = to_light.length();
    let lambert = normal.dot(to_light / dist).max(0.0);
    let falloff = 1.0 / (1.0 + (dist / 4500.0).powi(2));
    let c = albedo * (AMBIENT + DIRECT * direct * lambert * falloff) * 255.0;
    // `+ 0.5` and truncation: the rounding of non-negative values without libm's call.
    [c.x, c.y, c.z].map(|v| (v.clamp(0.0, 255.0) + 0.5) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn light_cells_hold_their_directions_within_the_margin() {
        let mut rng = Rng::new(3);
        let mut worst: f64 = 0.0;
        for _ in 0..100_000 {
            let d = DVec3::new(rng.normal(), -rng.normal().abs() - 0.06, rng.normal()).normalize();
            let c = cell_direction(usize::from(light_cell(d)));
            worst = worst.max(d.angle_between(c));
        }
        assert!(worst < CELL_HALF_DIAGONAL_RAD, "worst {worst}");
        assert!(worst > 0.5 * CELL_HALF_DIAGONAL_RAD, "the margin should not be loose: {worst}");
    }
}
