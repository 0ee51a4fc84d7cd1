//! The undistortion lookup table: built once per camera, it remaps whole frames from the
//! distorted Tsai image into the camera's pinhole image (bilinear, 8-bit fixed-point weights).

use glam::DVec2;
use thiserror::Error;

use super::{PinholeCamera, TsaiCamera};

/// Marks an output pixel whose source lies outside the distorted frame.
const OUTSIDE: u32 = u32::MAX;

/// One output pixel: the top-left source tap and the bilinear weights in 1/256.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Tap {
    src_index: u32,
    wx: u16,
    wy: u16,
}

/// Wrong buffer sizes handed to [`RemapTable::remap`].
#[derive(Debug, Error, PartialEq, Eq)]
pub enum RemapError {
    /// The source frame does not have `width * height * channels` bytes.
    #[error("source frame has {got} bytes, expected {expected} ({width}x{height}x{channels})")]
    SourceSize { got: usize, expected: usize, width: u32, height: u32, channels: usize },
    /// The destination buffer does not have the undistorted image's size.
    #[error("destination buffer has {got} bytes, expected {expected}")]
    DestinationSize { got: usize, expected: usize },
    /// Channels outside 1..=4.
    #[error("unsupported channel count {channels} (1 to 4)")]
    Channels { channels: usize },
}

/// Per-pixel source positions for remapping a distorted frame into the pinhole image.
#[derive(Debug, Clone, PartialEq)]
pub struct RemapTable {
    src_width: u32,
    src_height: u32,
    dst_width: u32,
    dst_height: u32,
    taps: Vec<Tap>,
}

impl RemapTable {
    /// Builds the table for `camera`'s distorted frame and its pinhole `view`.
    pub fn new(camera: &TsaiCamera, view: &PinholeCamera) -> Self {
        let (sw, sh) = (camera.width_px, camera.height_px);
        let mut taps = Vec::with_capacity(view.width_px as usize * view.height_px as usize);
        for row in 0..view.height_px {
            for col in 0..view.width_px {
                let src = camera.distorted_pixel_from_undistorted(view, DVec2::new(f64::from(col), f64::from(row)));
                taps.push(tap_for(src, sw, sh));
            }
        }
        Self { src_width: sw, src_height: sh, dst_width: view.width_px, dst_height: view.height_px, taps }
    }

    /// Output (undistorted) size, pixels.
    pub fn output_size(&self) -> (u32, u32) {
        (self.dst_width, self.dst_height)
    }

    /// Input (distorted) size, pixels.
    pub fn input_size(&self) -> (u32, u32) {
        (self.src_width, self.src_height)
    }

    /// Whether the output pixel at `index` (row-major) has image data behind it.
    pub fn is_covered(&self, index: usize) -> bool {
        self.taps.get(index).is_some_and(|t| t.src_index != OUTSIDE)
    }

    /// Remaps `src` (distorted, interleaved, `channels` bytes per pixel) into `dst` (undistorted,
    /// same channels). Pixels with no source are set to 0. The caller owns both buffers.
    pub fn remap(&self, src: &[u8], channels: usize, dst: &mut [u8]) -> Result<(), RemapError> {
        if !(1..=4).contains(&channels) {
            return Err(RemapError::Channels { channels });
        }
        let expected_src = self.src_width as usize * self.src_height as usize * channels;
        if src.len() != expected_src {
            return Err(RemapError::SourceSize {
                got: src.len(),
                expected: expected_src,
                width: self.src_width,
                height: self.src_height,
                channels,
            });
        }
        let expected_dst = self.taps.len() * channels;
        if dst.len() != expected_dst {
            return Err(RemapError::DestinationSize { got: dst.len(), expected: expected_dst });
        }
        match channels {
            1 => self.remap_fixed::<1>(src, dst),
            3 => self.remap_fixed::<3>(src, dst),
            _ => self.remap_reference(src, channels, dst),
        }
        Ok(())
    }

    /// The per-channel definition (any channel count): four taps, 8-bit weights, rounded.
    pub(crate) fn remap_reference(&self, src: &[u8], channels: usize, dst: &mut [u8]) {
        let stride = self.src_width as usize * channels;
        for (tap, out) in self.taps.iter().zip(dst.chunks_exact_mut(channels)) {
            if tap.src_index == OUTSIDE {
                out.fill(0);
                continue;
            }
            let base = tap.src_index as usize * channels;
            let [w00, w10, w01, w11] = tap.weights();
            for (c, o) in out.iter_mut().enumerate() {
                let p00 = u32::from(src[base + c]);
                let p10 = u32::from(src[base + channels + c]);
                let p01 = u32::from(src[base + stride + c]);
                let p11 = u32::from(src[base + stride + channels + c]);
                *o = ((w00 * p00 + w10 * p10 + w01 * p01 + w11 * p11 + 32768) >> 16) as u8;
            }
        }
    }

    /// The same for `C` channels known at compile time: one bounds check per source row pair
    /// instead of one per tap and channel, and the channel loop unrolled: the agent undistorts
    /// every frame (`ww bench scoring` times it; `remap_fixed_equals_the_reference` checks it).
    fn remap_fixed<const C: usize>(&self, src: &[u8], dst: &mut [u8]) {
        let stride = self.src_width as usize * C;
        for (tap, out) in self.taps.iter().zip(dst.chunks_exact_mut(C)) {
            let base = tap.src_index as usize * C;
            // Taps keep their 2x2 neighbourhood inside the frame (`tap_for`), so only an
            // outside tap misses here.
            let (Some(top), Some(bottom)) =
                (src.get(base..base + 2 * C), src.get(base + stride..base + stride + 2 * C))
            else {
                out.fill(0);
                continue;
            };
            let [w00, w10, w01, w11] = tap.weights();
            for c in 0..C {
                let v = w00 * u32::from(top[c])
                    + w10 * u32::from(top[C + c])
                    + w01 * u32::from(bottom[c])
                    + w11 * u32::from(bottom[C + c]);
                out[c] = ((v + 32768) >> 16) as u8;
            }
        }
    }
}

impl Tap {
    /// Bilinear weights of the four source pixels (top left, top right, bottom left, bottom
    /// right), summing to 65536.
    #[inline]
    fn weights(&self) -> [u32; 4] {
        let (wx, wy) = (u32::from(self.wx), u32::from(self.wy));
        [(256 - wx) * (256 - wy), wx * (256 - wy), (256 - wx) * wy, wx * wy]
    }
}

/// The tap for a source position, or `OUTSIDE`. All four taps are kept inside the frame.
fn tap_for(src: DVec2, width: u32, height: u32) -> Tap {
    let (w, h) = (f64::from(width), f64::from(height));
    if !(src.x >= 0.0 && src.y >= 0.0 && src.x <= w - 1.0 && src.y <= h - 1.0) || width < 2 || height < 2 {
        return Tap { src_index: OUTSIDE, wx: 0, wy: 0 };
    }
    let x0 = (src.x.floor() as u32).min(width - 2);
    let y0 = (src.y.floor() as u32).min(height - 2);
    let fx = ((src.x - f64::from(x0)) * 256.0).round().clamp(0.0, 256.0) as u16;
    let fy = ((src.y - f64::from(y0)) * 256.0).round().clamp(0.0, 256.0) as u16;
    Tap { src_index: y0 * width + x0, wx: fx, wy: fy }
}
