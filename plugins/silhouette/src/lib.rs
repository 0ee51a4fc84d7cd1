//! Silhouette from Horprasert, Harwood and Davis's statistical background model (1999).
//!
//! Each pixel's background is its mean colour E and per-channel spread s over the first
//! `train_frames` frames. A frame's pixel I is compared by its brightness distortion
//! `alpha = argmin |I - alpha E|` (in units of s) and its chromaticity distortion
//! `CD = |I - alpha E|` (in units of s), the latter normalised by its own spread over training
//! (`b`). Foreground: a chromaticity change (`CD / b > cd_threshold`), or a pixel darker than
//! any shadow (`alpha < min_brightness`) or brighter than any highlight (`alpha >
//! max_brightness`). Everything else, shadows (darker, same
//! chromaticity) and highlights included, is background, and background pixels update the
//! model's mean at `learning_rate`. Unlike the motion feature it stays on a user who holds still.
//!
//! The silhouette's edges are the analogue of the extended motion feature with "moved" replaced
//! by "foreground": foreground pixels with a background 4-neighbour (the outline) or a
//! foreground 4-neighbour differing by more than `edge_threshold` grey levels (a limb in front
//! of the body). `output=2` (the default) gives both levels of the feature image
//! (plugins/README.md): 255 on those edges, 128 on the rest of the silhouette, so the scorer
//! matches outlines against edges and counts the silhouette inside a part. `output=1` gives
//! the edges alone, `output=0` the mask alone (255).
//!
//! Arithmetic is f32 in a fixed order without square roots (the chromaticity distortion is
//! compared squared), so the wasm build gives the same bits as the native one. The per-pixel
//! kernel ([`classify`], the scalar reference) runs four pixels at a time ([`classify_lanes`]:
//! simd128 instructions in wasm, plain lanes the compiler vectorises natively) over a model
//! kept in one plane a channel; each lane does the reference's operations in its order, and
//! `camera-agent/tests/parity.rs` checks the bits on the booth's frames.

#![no_std]

extern crate alloc;

use alloc::vec;
use alloc::vec::Vec;

use ww_plugin_guest::{InitError, Params, Plugin, to_grey};

/// The feature value of silhouette pixels that are not edges (`output=2`).
const REGION: u8 = 128;

/// What the plugin writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Output {
    /// 255 on the silhouette.
    Mask,
    /// 255 on its outline and inner edges.
    Edges,
    /// Edges 255, the rest of the silhouette 128.
    Regions,
}

/// Smallest spread per channel, grey levels (a saturated or noise-free pixel still has some).
const MIN_SIGMA: f32 = 1.5;
/// Smallest normaliser of the chromaticity distortion (squared).
const MIN_B2: f32 = 0.25;

/// Per-pixel model and training sums, allocated at init.
#[derive(Debug)]
pub struct Silhouette {
    channels: usize,
    train_frames: u32,
    /// The thresholds and the learning rate of the per-pixel model.
    rule: Rule,
    output: Output,
    edge_threshold: u8,
    width: usize,
    mask: Vec<u8>,
    grey: Vec<u8>,
    frames_seen: u32,
    /// Mean colour per channel and pixel: one plane a channel, so the per-pixel loop reads
    /// each channel as a row of lanes (it vectorises).
    mean: [Vec<f32>; 3],
    /// 1 / s^2 per channel and pixel, planes as `mean`.
    inv_var: [Vec<f32>; 3],
    /// Mean of CD^2 per pixel.
    b2: Vec<f32>,
    /// Training sums: colour, colour squared, CD^2.
    sum: Vec<f32>,
    sum_sq: Vec<f32>,
    sum_cd: Vec<f32>,
}

impl Plugin for Silhouette {
    const NAME: &'static str = "silhouette";
    const PARAMS: &'static str = "train_frames=30: frames of the empty booth the model learns from first\n\
cd_threshold=6: chromaticity distortion (in its own spreads) above which a pixel is foreground\n\
min_brightness=0.4: brightness (1 = the background's) below which a pixel is too dark to be a shadow\n\
max_brightness=1.6: brightness above which a pixel is too bright to be a highlight\n\
learning_rate=0.02: how fast background pixels update the model's mean\n\
output=2: 2 edges 255 and the rest of the silhouette 128, 1 the edges alone, 0 the mask alone\n\
edge_threshold=12: grey-level step between foreground neighbours that makes an inner edge\n";

    fn new(width: u32, height: u32, channels: u32, params: &Params<'_>) -> Result<Self, InitError> {
        params.only(&[
            "train_frames",
            "cd_threshold",
            "min_brightness",
            "max_brightness",
            "learning_rate",
            "output",
            "edge_threshold",
        ])?;
        if channels != 3 {
            return Err(InitError::new("the silhouette model needs colour (3 channels)"));
        }
        let n = width as usize * height as usize;
        let cd = params.f32("cd_threshold", 6.0, 0.1, 1000.0)?;
        let train_frames = params.u32("train_frames", 30, 4, 10_000)?;
        let min_brightness = params.f32("min_brightness", 0.4, 0.0, 1.0)?;
        let max_brightness = params.f32("max_brightness", 1.6, 1.0, 100.0)?;
        let output = params.u32("output", 2, 0, 2)?;
        let edge_threshold = params.u32("edge_threshold", 12, 0, 255)? as u8;
        let learning_rate = params.f32("learning_rate", 0.02, 0.0, 1.0)?;
        Ok(Self {
            channels: 3,
            train_frames,
            rule: Rule { cd_threshold_sq: cd * cd, min_brightness, max_brightness, learning_rate },
            output: match output {
                0 => Output::Mask,
                1 => Output::Edges,
                _ => Output::Regions,
            },
            edge_threshold,
            width: width as usize,
            mask: vec![0; n],
            grey: vec![0; n],
            frames_seen: 0,
            mean: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            inv_var: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            b2: vec![MIN_B2; n],
            sum: vec![0.0; n * 3],
            sum_sq: vec![0.0; n * 3],
            sum_cd: vec![0.0; n],
        })
    }

    fn process(&mut self, input: &[u8], output: &mut [u8]) {
        let half = self.train_frames / 2;
        let k = self.frames_seen;
        if k < half {
            // First half of training: colour mean and spread.
            accumulate(input, &mut self.sum, &mut self.sum_sq);
            if k + 1 == half {
                finish_mean(&self.sum, &self.sum_sq, half, &mut self.mean, &mut self.inv_var);
            }
            output.fill(0);
        } else if k < self.train_frames {
            // Second half: the spread of the chromaticity distortion with that mean.
            for (i, px) in input.chunks_exact(self.channels).enumerate() {
                let (m, iv) = (&self.mean, &self.inv_var);
                let (_, cd2) = distortions(px, [m[0][i], m[1][i], m[2][i]], [iv[0][i], iv[1][i], iv[2][i]]);
                self.sum_cd[i] += cd2;
            }
            if k + 1 == self.train_frames {
                let m = (self.train_frames - half) as f32;
                for (b2, sum) in self.b2.iter_mut().zip(&self.sum_cd) {
                    *b2 = (sum / m).max(MIN_B2);
                }
            }
            output.fill(0);
        } else if self.output == Output::Mask {
            self.classify(input, output);
        } else {
            let mut mask = core::mem::take(&mut self.mask);
            self.classify(input, &mut mask);
            to_grey(input, self.channels, &mut self.grey);
            let region = if self.output == Output::Regions { REGION } else { 0 };
            silhouette_edges(&mask, &self.grey, self.width, self.edge_threshold, region, output);
            self.mask = mask;
        }
        self.frames_seen = self.frames_seen.saturating_add(1);
    }
}

impl Silhouette {
    fn classify(&mut self, input: &[u8], output: &mut [u8]) {
        let [m0, m1, m2] = &mut self.mean;
        let [v0, v1, v2] = &self.inv_var;
        classify_lanes(input, output, [m0, m1, m2], [v0, v1, v2], &self.b2, &self.rule);
    }
}

/// How [`classify`] judges a pixel and learns the background.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule {
    /// The chromaticity distortion's threshold, squared (in its own spreads).
    pub cd_threshold_sq: f32,
    /// Brightness below which a pixel is too dark to be a shadow.
    pub min_brightness: f32,
    /// Brightness above which a pixel is too bright to be a highlight.
    pub max_brightness: f32,
    /// How fast background pixels update the mean.
    pub learning_rate: f32,
}

/// The reference: classifies every pixel of `input` (RGB) into `output` (255 foreground, 0
/// background) against the model planes `mean` and `inv_var` and the normalisers `b2`, and
/// moves the mean of background pixels towards them.
pub fn classify(input: &[u8], output: &mut [u8], mean: [&mut [f32]; 3], inv_var: [&[f32]; 3], b2: &[f32], rule: &Rule) {
    let [m0, m1, m2] = mean;
    let [v0, v1, v2] = inv_var;
    let pixels = input.chunks_exact(3).zip(output.iter_mut());
    let means = m0.iter_mut().zip(m1.iter_mut()).zip(m2.iter_mut());
    let spreads = v0.iter().zip(v1).zip(v2).zip(b2);
    for ((px, out), (((e0, e1), e2), (((&iv0, &iv1), &iv2), &b2))) in pixels.zip(means.zip(spreads)) {
        let (alpha, cd2) = distortions(px, [*e0, *e1, *e2], [iv0, iv1, iv2]);
        let foreground = cd2 > rule.cd_threshold_sq * b2 || alpha < rule.min_brightness || alpha > rule.max_brightness;
        *out = if foreground { 255 } else { 0 };
        if !foreground {
            for (m, &v) in [e0, e1, e2].into_iter().zip(px) {
                *m += rule.learning_rate * (f32::from(v) - *m);
            }
        }
    }
}

/// Pixels [`classify_lanes`] takes at once.
const LANES: usize = 4;

/// [`classify`] four pixels at a time, with no branch: simd128 instructions in wasm
/// (`wasm::four`), plain lanes natively (`four`, which the compiler vectorises), and the
/// reference for the last pixels when the count is not a multiple of four. Each lane does the
/// reference's operations in its order, so the bits are the reference's (checked in
/// `camera-agent/tests/parity.rs` on the booth's frames).
pub fn classify_lanes(
    input: &[u8],
    output: &mut [u8],
    mean: [&mut [f32]; 3],
    inv_var: [&[f32]; 3],
    b2: &[f32],
    rule: &Rule,
) {
    let [m0, m1, m2] = mean;
    let [v0, v1, v2] = inv_var;
    // The pixels every slice holds (the reference zips them, so it stops there too).
    let n = [output.len(), input.len() / 3, b2.len(), m0.len(), m1.len(), m2.len(), v0.len(), v1.len(), v2.len()]
        .into_iter()
        .min()
        .unwrap_or(0);
    let full = n / LANES * LANES;
    {
        // Fixed-size chunks: the lanes' indices are constants, with no bounds checks.
        let pixels = input[..full * 3].as_chunks::<{ 3 * LANES }>().0.iter();
        let pixels = pixels.zip(output[..full].as_chunks_mut::<LANES>().0);
        let means = m0[..full].as_chunks_mut::<LANES>().0.iter_mut().zip(m1[..full].as_chunks_mut::<LANES>().0);
        let means = means.zip(m2[..full].as_chunks_mut::<LANES>().0);
        let spreads = v0[..full].as_chunks::<LANES>().0.iter().zip(v1[..full].as_chunks::<LANES>().0);
        let spreads = spreads.zip(v2[..full].as_chunks::<LANES>().0).zip(b2[..full].as_chunks::<LANES>().0);
        for ((px, out), (((e0, e1), e2), (((iv0, iv1), iv2), b2))) in pixels.zip(means.zip(spreads)) {
            #[cfg(target_arch = "wasm32")]
            wasm::four(px, out, [e0, e1, e2], [iv0, iv1, iv2], b2, rule);
            #[cfg(not(target_arch = "wasm32"))]
            four(px, out, [e0, e1, e2], [iv0, iv1, iv2], b2, rule);
        }
    }
    classify(
        &input[full * 3..n * 3],
        &mut output[full..n],
        [&mut m0[full..n], &mut m1[full..n], &mut m2[full..n]],
        [&v0[full..n], &v1[full..n], &v2[full..n]],
        &b2[full..n],
        rule,
    );
}

type Lanes = [f32; LANES];

/// [`four`] in simd128 instructions.
#[cfg(target_arch = "wasm32")]
mod wasm {
    use core::arch::wasm32::{
        f32x4_add, f32x4_convert_u32x4, f32x4_div, f32x4_gt, f32x4_lt, f32x4_mul, f32x4_splat, f32x4_sub,
        i8x16_narrow_i16x8, i8x16_shuffle, i16x8_narrow_i32x4, i32x4_extract_lane, u16x8_extend_high_u8x16,
        u16x8_extend_low_u8x16, u32x4_extend_high_u16x8, u32x4_extend_low_u16x8, v128, v128_bitselect, v128_load,
        v128_or, v128_store,
    };

    use super::{LANES, Lanes, Rule};

    fn load(v: &Lanes) -> v128 {
        // SAFETY: `v` is 16 readable bytes; wasm loads need no alignment.
        unsafe { v128_load(v.as_ptr().cast()) }
    }

    fn store(v: v128, to: &mut Lanes) {
        // SAFETY: `to` is 16 writable bytes; wasm stores need no alignment.
        unsafe { v128_store(to.as_mut_ptr().cast(), v) }
    }

    /// The reference's operations, in its order, on four lanes.
    #[inline(always)]
    pub(super) fn four(
        px: &[u8; 3 * LANES],
        out: &mut [u8; LANES],
        e: [&mut Lanes; 3],
        iv: [&Lanes; 3],
        b2: &Lanes,
        rule: &Rule,
    ) {
        let mut bytes = [0u8; 16];
        bytes[..3 * LANES].copy_from_slice(px);
        // SAFETY: `bytes` is 16 readable bytes.
        let rgb = unsafe { v128_load(bytes.as_ptr().cast()) };
        // Planes: red of the four pixels, then green, then blue.
        let planar = i8x16_shuffle::<0, 3, 6, 9, 1, 4, 7, 10, 2, 5, 8, 11, 12, 13, 14, 15>(rgb, rgb);
        let (low, high) = (u16x8_extend_low_u8x16(planar), u16x8_extend_high_u8x16(planar));
        let i = [
            f32x4_convert_u32x4(u32x4_extend_low_u16x8(low)),
            f32x4_convert_u32x4(u32x4_extend_high_u16x8(low)),
            f32x4_convert_u32x4(u32x4_extend_low_u16x8(high)),
        ];
        let m = [load(e[0]), load(e[1]), load(e[2])];
        let s = [load(iv[0]), load(iv[1]), load(iv[2])];
        let (mul, add, sub) = (f32x4_mul, f32x4_add, f32x4_sub);
        let num = add(add(mul(mul(i[0], m[0]), s[0]), mul(mul(i[1], m[1]), s[1])), mul(mul(i[2], m[2]), s[2]));
        let den = add(add(mul(mul(m[0], m[0]), s[0]), mul(mul(m[1], m[1]), s[1])), mul(mul(m[2], m[2]), s[2]));
        let alpha = v128_bitselect(f32x4_div(num, den), f32x4_splat(1.0), f32x4_gt(den, f32x4_splat(0.0)));
        let d = [sub(i[0], mul(alpha, m[0])), sub(i[1], mul(alpha, m[1])), sub(i[2], mul(alpha, m[2]))];
        let cd2 = add(add(mul(mul(d[0], d[0]), s[0]), mul(mul(d[1], d[1]), s[1])), mul(mul(d[2], d[2]), s[2]));
        let foreground = v128_or(
            v128_or(
                f32x4_gt(cd2, mul(f32x4_splat(rule.cd_threshold_sq), load(b2))),
                f32x4_lt(alpha, f32x4_splat(rule.min_brightness)),
            ),
            f32x4_gt(alpha, f32x4_splat(rule.max_brightness)),
        );
        // All-ones lanes narrow to 255, zero lanes to 0.
        let narrow = i16x8_narrow_i32x4(foreground, foreground);
        let narrow = i8x16_narrow_i16x8(narrow, narrow);
        *out = i32x4_extract_lane::<0>(narrow).to_le_bytes();
        let lr = f32x4_splat(rule.learning_rate);
        for (c, plane) in e.into_iter().enumerate() {
            let learned = add(m[c], mul(lr, sub(i[c], m[c])));
            store(v128_bitselect(m[c], learned, foreground), plane);
        }
    }
}

/// One value a lane.
#[inline(always)]
fn lanes(f: impl FnMut(usize) -> f32) -> Lanes {
    core::array::from_fn(f)
}

/// Four pixels of [`classify_lanes`] in plain lanes, which the native compiler vectorises; wasm's
/// lane conversions come out scalar that way, so wasm has its own ([`wasm::four`]).
#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn four(px: &[u8; 3 * LANES], out: &mut [u8; LANES], e: [&mut Lanes; 3], iv: [&Lanes; 3], b2: &Lanes, rule: &Rule) {
    let i: [Lanes; 3] = core::array::from_fn(|c| lanes(|l| f32::from(px[l * 3 + c])));
    let m: [Lanes; 3] = [*e[0], *e[1], *e[2]];
    let s: [Lanes; 3] = [*iv[0], *iv[1], *iv[2]];
    // The reference's expressions (distortions()), lane by lane.
    let num = lanes(|l| i[0][l] * m[0][l] * s[0][l] + i[1][l] * m[1][l] * s[1][l] + i[2][l] * m[2][l] * s[2][l]);
    let den = lanes(|l| m[0][l] * m[0][l] * s[0][l] + m[1][l] * m[1][l] * s[1][l] + m[2][l] * m[2][l] * s[2][l]);
    let alpha = lanes(|l| if den[l] > 0.0 { num[l] / den[l] } else { 1.0 });
    let d: [Lanes; 3] = core::array::from_fn(|c| lanes(|l| i[c][l] - alpha[l] * m[c][l]));
    let cd2 = lanes(|l| d[0][l] * d[0][l] * s[0][l] + d[1][l] * d[1][l] * s[1][l] + d[2][l] * d[2][l] * s[2][l]);
    let foreground: [bool; LANES] = core::array::from_fn(|l| {
        (cd2[l] > rule.cd_threshold_sq * b2[l]) | (alpha[l] < rule.min_brightness) | (alpha[l] > rule.max_brightness)
    });
    for l in 0..LANES {
        out[l] = if foreground[l] { 255 } else { 0 };
    }
    for (c, plane) in e.into_iter().enumerate() {
        for l in 0..LANES {
            let learned = m[c][l] + rule.learning_rate * (i[c][l] - m[c][l]);
            plane[l] = if foreground[l] { m[c][l] } else { learned };
        }
    }
}

/// Foreground pixels with a background 4-neighbour, or a foreground 4-neighbour whose grey level
/// differs by more than `edge`; the border rows and columns are 0.
pub fn silhouette_edges(mask: &[u8], grey: &[u8], width: usize, edge: u8, region: u8, out: &mut [u8]) {
    // The image border has no neighbours to compare: foreground there is region.
    for (o, &m) in out.iter_mut().zip(mask) {
        *o = if m == 0 { 0 } else { region };
    }
    let height = mask.len() / width;
    if width < 3 || height < 3 {
        return;
    }
    for y in 1..height - 1 {
        let (m_up, m_row, m_down) = three_rows(mask, y, width);
        let (g_up, g_row, g_down) = three_rows(grey, y, width);
        let out_row = &mut out[y * width..(y + 1) * width];
        for x in 1..width - 1 {
            if m_row[x] == 0 {
                continue;
            }
            let g = g_row[x];
            let differs = |m: u8, other: u8| m == 0 || g.abs_diff(other) > edge;
            if differs(m_row[x - 1], g_row[x - 1])
                || differs(m_row[x + 1], g_row[x + 1])
                || differs(m_up[x], g_up[x])
                || differs(m_down[x], g_down[x])
            {
                out_row[x] = 255;
            }
        }
    }
}

/// Rows `y - 1`, `y` and `y + 1` of an image `width` wide.
fn three_rows(v: &[u8], y: usize, width: usize) -> (&[u8], &[u8], &[u8]) {
    let (above, rest) = v[(y - 1) * width..(y + 2) * width].split_at(width);
    let (row, below) = rest.split_at(width);
    (above, row, below)
}

fn accumulate(input: &[u8], sum: &mut [f32], sum_sq: &mut [f32]) {
    for ((v, s), q) in input.iter().zip(sum.iter_mut()).zip(sum_sq.iter_mut()) {
        let v = f32::from(*v);
        *s += v;
        *q += v * v;
    }
}

/// The mean and inverse variance planes from the interleaved training sums.
fn finish_mean(sum: &[f32], sum_sq: &[f32], n: u32, mean: &mut [Vec<f32>; 3], inv_var: &mut [Vec<f32>; 3]) {
    let n = n as f32;
    for i in 0..sum.len() {
        let m = sum[i] / n;
        let var = (sum_sq[i] / n - m * m).max(MIN_SIGMA * MIN_SIGMA);
        mean[i % 3][i / 3] = m;
        inv_var[i % 3][i / 3] = 1.0 / var;
    }
}

/// Brightness distortion alpha and squared chromaticity distortion of pixel `px` against mean
/// `e` with inverse variances `iv` (Horprasert eq. 3 and 4).
#[inline]
fn distortions(px: &[u8], e: [f32; 3], iv: [f32; 3]) -> (f32, f32) {
    let (i0, i1, i2) = (f32::from(px[0]), f32::from(px[1]), f32::from(px[2]));
    let num = i0 * e[0] * iv[0] + i1 * e[1] * iv[1] + i2 * e[2] * iv[2];
    let den = e[0] * e[0] * iv[0] + e[1] * e[1] * iv[1] + e[2] * e[2] * iv[2];
    let alpha = if den > 0.0 { num / den } else { 1.0 };
    let d0 = i0 - alpha * e[0];
    let d1 = i1 - alpha * e[1];
    let d2 = i2 - alpha * e[2];
    (alpha, d0 * d0 * iv[0] + d1 * d1 * iv[1] + d2 * d2 * iv[2])
}

ww_plugin_guest::export_plugin!(Silhouette);

#[cfg(test)]
mod tests {
    use super::*;
    use ww_plugin_guest::Native;

    fn noisy(base: [u8; 3], n: usize, k: u32) -> Vec<u8> {
        // A deterministic +-2 grey-level pattern.
        (0..n * 3).map(|i| (i32::from(base[i % 3]) + ((i as i32 * 7 + k as i32 * 13) % 5) - 2) as u8).collect()
    }

    #[test]
    fn person_is_foreground_shadow_is_not_and_stillness_keeps_it() {
        let (w, h) = (8usize, 4usize);
        let n = w * h;
        let wall = [180u8, 170, 150];
        let mut p = Native::<Silhouette>::new(w as u32, h as u32, 3, b"train_frames=10\noutput=0").unwrap();
        for k in 0..10 {
            assert!(p.process(&noisy(wall, n, k)).unwrap().iter().all(|&v| v == 0));
        }
        let mut frame = noisy(wall, n, 10);
        // Pixel 0: a blue shirt. Pixel 1: a shadow (same chromaticity, 40 % darker).
        frame[..3].copy_from_slice(&[40, 70, 150]);
        frame[3..6].copy_from_slice(&[108, 102, 90]);
        for k in 0..60 {
            // The person holds still for 60 frames: the silhouette stays.
            let out = p.process(&frame).unwrap();
            assert_eq!(out[0], 255, "frame {k}: the shirt is foreground");
            assert_eq!(out[1], 0, "frame {k}: the shadow is background");
            assert!(out[2..].iter().all(|&v| v == 0), "frame {k}: the wall is background");
        }
    }

    #[test]
    fn edges_mode_outlines_the_foreground() {
        let (w, h) = (10usize, 10usize);
        let wall = [180u8, 170, 150];
        let mut p = Native::<Silhouette>::new(w as u32, h as u32, 3, b"train_frames=4\noutput=1").unwrap();
        let mut regions = Native::<Silhouette>::new(w as u32, h as u32, 3, b"train_frames=4").unwrap();
        for k in 0..4 {
            p.process(&noisy(wall, w * h, k)).unwrap();
            regions.process(&noisy(wall, w * h, k)).unwrap();
        }
        // A 4x4 blue block: its 12 outline pixels are on, its 4 inner ones off.
        let mut frame = noisy(wall, w * h, 5);
        for y in 3..7 {
            for x in 3..7 {
                frame[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&[40, 70, 150]);
            }
        }
        let out = p.process(&frame).unwrap();
        let on: Vec<usize> = (0..w * h).filter(|&i| out[i] == 255).collect();
        assert_eq!(on.len(), 12, "{on:?}");
        assert_eq!(out[4 * w + 4], 0, "inside the block");
        assert_eq!(out[3 * w + 3], 255, "its corner");
        // The default output adds the silhouette's inside as region (128).
        let both = regions.process(&frame).unwrap();
        assert_eq!(both[4 * w + 4], 128, "inside the block");
        assert_eq!(both[3 * w + 3], 255, "its corner");
        assert_eq!(both.iter().filter(|&&v| v == 128).count(), 4);
        assert_eq!(both.iter().filter(|&&v| v == 255).count(), 12);
    }

    #[test]
    fn grey_frames_and_bad_parameters_are_refused() {
        assert!(Native::<Silhouette>::new(8, 8, 1, b"").is_err());
        assert!(Native::<Silhouette>::new(8, 8, 3, b"min_brightness=2").is_err());
        assert!(Native::<Silhouette>::new(8, 8, 3, b"train_frames=2").is_err());
    }
}
