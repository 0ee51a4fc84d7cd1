//! The extended motion feature (thesis 4.1.2): a pixel is on when it changed since the previous
//! frame by more than `motion_threshold` AND it lies on an edge, i.e. differs from one of its
//! four neighbours by more than `edge_threshold`. The previous frame's arms and weak shadows
//! (low contrast against the booth) drop out.

#![no_std]

extern crate alloc;

use alloc::vec;
use alloc::vec::Vec;

use ww_plugin_guest::{InitError, Params, Plugin, to_grey};

/// State: the previous frame in grey.
#[derive(Debug)]
pub struct MotionEdge {
    width: usize,
    channels: usize,
    motion_threshold: u8,
    edge_threshold: u8,
    grey: Vec<u8>,
    previous: Vec<u8>,
    has_previous: bool,
}

impl Plugin for MotionEdge {
    const NAME: &'static str = "motion-edge";
    const PARAMS: &'static str = "motion_threshold=15: grey-level change since the previous frame\n\
edge_threshold=12: grey-level difference to one of the four neighbours\n";

    fn new(width: u32, height: u32, channels: u32, params: &Params<'_>) -> Result<Self, InitError> {
        params.only(&["motion_threshold", "edge_threshold"])?;
        let pixels = width as usize * height as usize;
        Ok(Self {
            width: width as usize,
            channels: channels as usize,
            motion_threshold: params.u32("motion_threshold", 15, 0, 255)? as u8,
            edge_threshold: params.u32("edge_threshold", 12, 0, 255)? as u8,
            grey: vec![0; pixels],
            previous: vec![0; pixels],
            has_previous: false,
        })
    }

    fn process(&mut self, input: &[u8], output: &mut [u8]) {
        to_grey(input, self.channels, &mut self.grey);
        if self.has_previous {
            motion_edge(&self.grey, &self.previous, self.width, self.motion_threshold, self.edge_threshold, output);
        } else {
            output.fill(0);
        }
        core::mem::swap(&mut self.grey, &mut self.previous);
        self.has_previous = true;
    }
}

/// The kernel: `out = 255` where `|g - p| > motion` and some 4-neighbour differs from `g` by more
/// than `edge`; the border rows and columns are 0. Written over zipped row slices so there are
/// no bounds checks in the loop and it vectorises (SSE natively, simd128 in wasm).
pub fn motion_edge(grey: &[u8], previous: &[u8], width: usize, motion: u8, edge: u8, out: &mut [u8]) {
    let height = grey.len() / width;
    out.fill(0);
    if width < 3 || height < 3 {
        return;
    }
    let inner = width - 2;
    for y in 1..height - 1 {
        let row = y * width;
        let up = &grey[row - width + 1..row - width + 1 + inner];
        let down = &grey[row + width + 1..row + width + 1 + inner];
        let left = &grey[row..row + inner];
        let here = &grey[row + 1..row + 1 + inner];
        let right = &grey[row + 2..row + 2 + inner];
        let prev = &previous[row + 1..row + 1 + inner];
        let o = &mut out[row + 1..row + 1 + inner];
        for ((((((o, &g), &p), &l), &r), &u), &d) in
            o.iter_mut().zip(here).zip(prev).zip(left).zip(right).zip(up).zip(down)
        {
            let moved = g.abs_diff(p) > motion;
            let d = g.abs_diff(l).max(g.abs_diff(r)).max(g.abs_diff(u)).max(g.abs_diff(d));
            *o = if moved && d > edge { 255 } else { 0 };
        }
    }
}

#[cfg(feature = "export")]
ww_plugin_guest::export_plugin!(MotionEdge);

#[cfg(test)]
mod tests {
    use super::*;
    use ww_plugin_guest::Native;

    #[test]
    fn a_moving_edge_is_on_and_a_static_one_is_off() {
        let (w, h) = (16usize, 8usize);
        let frame = |step: usize| -> Vec<u8> {
            // A bright square at a moving position and a static bright bar at the top.
            let mut f = vec![40u8; w * h];
            for y in 3..6 {
                for x in step..step + 3 {
                    f[y * w + x] = 200;
                }
            }
            for x in 0..w {
                f[w + x] = 220;
            }
            f
        };
        let mut p = Native::<MotionEdge>::new(w as u32, h as u32, 1, b"").unwrap();
        assert!(p.process(&frame(2)).unwrap().iter().all(|&v| v == 0), "first frame: no motion yet");
        let out = p.process(&frame(4)).unwrap().to_vec();
        assert_eq!(out[4 * w + 6], 255, "the square's right edge moved here");
        assert_eq!(out[4 * w + 4], 0, "its new left edge was inside it before: no change");
        assert_eq!(out[4 * w + 2], 0, "where the square was: changed, but no edge now");
        assert!(out[w..2 * w].iter().all(|&v| v == 0), "the static bar does not move");
        assert!(p.process(&frame(4)[1..]).is_none(), "a wrong-sized frame is refused");
    }

    #[test]
    fn thresholds_come_from_the_parameters() {
        assert!(Native::<MotionEdge>::new(8, 8, 3, b"motion_threshold=300").is_err());
        assert!(Native::<MotionEdge>::new(8, 8, 3, b"speed=3").is_err());
        assert!(Native::<MotionEdge>::new(8, 8, 3, b"motion_threshold=30\nedge_threshold=5").is_ok());
    }
}
