//! Silhouette from Horprasert, Harwood and Davis's statistical background model (1999).
//!
//! Each pixel's background is its mean colour E and per-channel spread s over the first
//! `train_frames` frames. A frame's pixel I is compared by its brightness distortion
//! `alpha = argmin |I - alpha E|` (in units of s) and its chromaticity distortion
//! `CD = |I - alpha E|` (in units of s), the latter normalised by its own spread over training
//! (`b`). Foreground: a chromaticity change (`CD / b > cd_threshold`), or a pixel darker than
//! any shadow (`alpha < min_brightness`). Everything else, shadows (darker, same
//! chromaticity) and highlights included, is background, and background pixels update the
//! model's mean at `learning_rate`. Unlike the motion feature it stays on a user who holds still.
//!
//! Arithmetic is f32 in a fixed order without square roots (the chromaticity distortion is
//! compared squared), so the wasm build gives the same bits as the native one.

#![no_std]

extern crate alloc;

use alloc::vec;
use alloc::vec::Vec;

use ww_plugin_guest::{InitError, Params, Plugin};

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
learning_rate=0.02: how fast background pixels update the model's mean\n";

    fn new(width: u32, height: u32, channels: u32, params: &Params<'_>) -> Result<Self, InitError> {
        params.only(&["train_frames", "cd_threshold", "min_brightness", "learning_rate"])?;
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
        } else {
            self.classify(input, output);
        }
        self.frames_seen = self.frames_seen.saturating_add(1);
    }
}

impl Silhouette {
    fn classify(&mut self, input: &[u8], output: &mut [u8]) {
        let lr = self.learning_rate;
        for (i, (px, out)) in input.chunks_exact(self.channels).zip(output.iter_mut()).enumerate() {
            let e = &mut self.mean[i * 3..i * 3 + 3];
            let (alpha, cd2) = distortions(px, e, &self.inv_var[i * 3..i * 3 + 3]);
            let foreground = cd2 > self.cd_threshold_sq * self.b2[i] || alpha < self.min_brightness;
            if foreground {
                *out = 255;
            } else {
                *out = 0;
                for c in 0..3 {
                    e[c] += lr * (f32::from(px[c]) - e[c]);
                }
            }
        }
    }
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
        let mut p = Native::<Silhouette>::new(w as u32, h as u32, 3, b"train_frames=10").unwrap();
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
    fn grey_frames_and_bad_parameters_are_refused() {
        assert!(Native::<Silhouette>::new(8, 8, 1, b"").is_err());
        assert!(Native::<Silhouette>::new(8, 8, 3, b"min_brightness=2").is_err());
        assert!(Native::<Silhouette>::new(8, 8, 3, b"train_frames=2").is_err());
    }
}
