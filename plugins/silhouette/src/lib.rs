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
//! compared squared), so the wasm build gives the same bits as the native one.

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
    cd_threshold_sq: f32,
    min_brightness: f32,
    max_brightness: f32,
    output: Output,
    edge_threshold: u8,
    width: usize,
    mask: Vec<u8>,
    grey: Vec<u8>,
    learning_rate: f32,
    frames_seen: u32,
    /// Mean colour per pixel and channel.
    mean: Vec<f32>,
    /// 1 / s^2 per pixel and channel.
    inv_var: Vec<f32>,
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
        Ok(Self {
            channels: 3,
            train_frames: params.u32("train_frames", 30, 4, 10_000)?,
            cd_threshold_sq: cd * cd,
            min_brightness: params.f32("min_brightness", 0.4, 0.0, 1.0)?,
            max_brightness: params.f32("max_brightness", 1.6, 1.0, 100.0)?,
            output: match params.u32("output", 2, 0, 2)? {
                0 => Output::Mask,
                1 => Output::Edges,
                _ => Output::Regions,
            },
            edge_threshold: params.u32("edge_threshold", 12, 0, 255)? as u8,
            width: width as usize,
            mask: vec![0; n],
            grey: vec![0; n],
            learning_rate: params.f32("learning_rate", 0.02, 0.0, 1.0)?,
            frames_seen: 0,
            mean: vec![0.0; n * 3],
            inv_var: vec![0.0; n * 3],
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
                let (_, cd2) = distortions(px, &self.mean[i * 3..i * 3 + 3], &self.inv_var[i * 3..i * 3 + 3]);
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
        let lr = self.learning_rate;
        let (cd_sq, min_b, max_b) = (self.cd_threshold_sq, self.min_brightness, self.max_brightness);
        // Zipped per-pixel slices: no index arithmetic or bounds check per pixel (this loop runs
        // over every pixel of every frame).
        let pixels = input.chunks_exact(self.channels).zip(output.iter_mut());
        let model = self.mean.chunks_exact_mut(3).zip(self.inv_var.chunks_exact(3)).zip(&self.b2);
        for ((px, out), ((e, iv), &b2)) in pixels.zip(model) {
            let (alpha, cd2) = distortions(px, e, iv);
            if cd2 > cd_sq * b2 || alpha < min_b || alpha > max_b {
                *out = 255;
            } else {
                *out = 0;
                for (m, &v) in e.iter_mut().zip(px) {
                    *m += lr * (f32::from(v) - *m);
                }
            }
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

fn finish_mean(sum: &[f32], sum_sq: &[f32], n: u32, mean: &mut [f32], inv_var: &mut [f32]) {
    let n = n as f32;
    for i in 0..mean.len() {
        let m = sum[i] / n;
        let var = (sum_sq[i] / n - m * m).max(MIN_SIGMA * MIN_SIGMA);
        mean[i] = m;
        inv_var[i] = 1.0 / var;
    }
}

/// Brightness distortion alpha and squared chromaticity distortion of pixel `px` against mean
/// `e` with inverse variances `iv` (Horprasert eq. 3 and 4).
#[inline]
fn distortions(px: &[u8], e: &[f32], iv: &[f32]) -> (f32, f32) {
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
