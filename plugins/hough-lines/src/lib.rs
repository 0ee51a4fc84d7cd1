//! The parallel-lines feature (thesis 4.1.3): a Hough transform of the extended motion
//! feature's pixels; lines that have a partner at the same angle within limb-width distance are
//! kept (limbs look like two parallel lines), and the stretches of them that edge pixels
//! support are drawn as the output.

#![no_std]

extern crate alloc;

use alloc::vec;
use alloc::vec::Vec;

use ww_plugin_guest::{InitError, Params, Plugin, to_grey};
use ww_plugin_motion_edge::motion_edge;

/// Angle bins over [0, 180) degrees.
const THETA_BINS: usize = 90;
/// Fixed-point scale of the cos/sin tables.
const TRIG_SHIFT: u32 = 12;
/// Radius bin, pixels.
const R_BIN: i32 = 2;
/// Edge pixels voted per frame at most (a strided subset beyond; bounds the time).
const MAX_VOTERS: usize = 24_000;
/// Lines considered per frame at most.
const MAX_PEAKS: usize = 192;

/// State: previous frame, accumulator and scratch, all allocated at init.
#[derive(Debug)]
pub struct HoughLines {
    width: usize,
    height: usize,
    channels: usize,
    motion_threshold: u8,
    edge_threshold: u8,
    line_votes: u16,
    min_width: i32,
    max_width: i32,
    grey: Vec<u8>,
    previous: Vec<u8>,
    edges: Vec<u8>,
    has_previous: bool,
    cos: [i32; THETA_BINS],
    sin: [i32; THETA_BINS],
    r_bins: usize,
    r_offset: i32,
    acc: Vec<u16>,
    voters: Vec<(u16, u16)>,
    peaks: Vec<(u16, usize, usize)>,
    keep: Vec<bool>,
}

/// A fixed-point sine on [0, pi) from its Taylor series (no libm, same bits natively and in wasm).
fn sin_fixed(i: usize) -> (i32, i32) {
    let x = core::f64::consts::PI * i as f64 / THETA_BINS as f64;
    let s = |x: f64| {
        let (x2, mut term, mut sum) = (x * x, x, x);
        for n in 1..12 {
            term *= -x2 / ((2 * n) as f64 * (2 * n + 1) as f64);
            sum += term;
        }
        sum
    };
    let scale = f64::from(1u32 << TRIG_SHIFT);
    let round = |v: f64| if v >= 0.0 { (v * scale + 0.5) as i32 } else { -((-v * scale + 0.5) as i32) };
    (round(s(core::f64::consts::FRAC_PI_2 - x)), round(s(x)))
}

impl Plugin for HoughLines {
    const NAME: &'static str = "hough-lines";
    const PARAMS: &'static str = "motion_threshold=15: grey-level change since the previous frame\n\
edge_threshold=12: grey-level difference to one of the four neighbours\n\
line_votes=40: edge pixels a line needs\n\
min_width=6: closest distance of two parallel lines (limb width), pixels\n\
max_width=60: farthest distance of two parallel lines, pixels\n";

    fn new(width: u32, height: u32, channels: u32, params: &Params<'_>) -> Result<Self, InitError> {
        params.only(&["motion_threshold", "edge_threshold", "line_votes", "min_width", "max_width"])?;
        let (w, h) = (width as usize, height as usize);
        let diag = (w * w + h * h) as f64;
        // Integer square root by Newton, to avoid libm.
        let mut d = diag / 2.0 + 1.0;
        for _ in 0..40 {
            d = 0.5 * (d + diag / d);
        }
        let r_max = d as i32 + 2;
        let r_bins = (2 * r_max / R_BIN + 1) as usize;
        let mut cos = [0; THETA_BINS];
        let mut sin = [0; THETA_BINS];
        for i in 0..THETA_BINS {
            (cos[i], sin[i]) = sin_fixed(i);
        }
        let min_width = params.u32("min_width", 6, 1, 400)? as i32;
        let max_width = params.u32("max_width", 60, 1, 400)? as i32;
        if min_width > max_width {
            return Err(InitError { message: "min_width must not exceed max_width", key: Some("min_width") });
        }
        Ok(Self {
            width: w,
            height: h,
            channels: channels as usize,
            motion_threshold: params.u32("motion_threshold", 15, 0, 255)? as u8,
            edge_threshold: params.u32("edge_threshold", 12, 0, 255)? as u8,
            line_votes: params.u32("line_votes", 40, 2, 10_000)? as u16,
            min_width,
            max_width,
            grey: vec![0; w * h],
            previous: vec![0; w * h],
            edges: vec![0; w * h],
            has_previous: false,
            cos,
            sin,
            r_bins,
            r_offset: r_max,
            acc: vec![0; THETA_BINS * r_bins],
            voters: Vec::with_capacity(MAX_VOTERS),
            peaks: Vec::with_capacity(MAX_PEAKS),
            keep: vec![false; MAX_PEAKS],
        })
    }

    fn process(&mut self, input: &[u8], output: &mut [u8]) {
        to_grey(input, self.channels, &mut self.grey);
        output.fill(0);
        if self.has_previous {
            motion_edge(
                &self.grey,
                &self.previous,
                self.width,
                self.motion_threshold,
                self.edge_threshold,
                &mut self.edges,
            );
            self.vote();
            self.find_peaks();
            self.pair_up();
            self.draw(output);
        }
        core::mem::swap(&mut self.grey, &mut self.previous);
        self.has_previous = true;
    }
}

impl HoughLines {
    fn radius_bin(&self, x: i32, y: i32, t: usize) -> usize {
        let r = (x * self.cos[t] + y * self.sin[t]) >> TRIG_SHIFT;
        ((r + self.r_offset) / R_BIN) as usize
    }

    fn vote(&mut self) {
        self.acc.fill(0);
        self.voters.clear();
        let total = self.edges.iter().filter(|&&e| e != 0).count();
        let stride = total.div_ceil(MAX_VOTERS).max(1);
        let mut seen = 0usize;
        for (i, &e) in self.edges.iter().enumerate() {
            if e != 0 {
                if seen.is_multiple_of(stride) {
                    self.voters.push(((i % self.width) as u16, (i / self.width) as u16));
                }
                seen += 1;
            }
        }
        for vi in 0..self.voters.len() {
            let (x, y) = (i32::from(self.voters[vi].0), i32::from(self.voters[vi].1));
            for t in 0..THETA_BINS {
                let r = self.radius_bin(x, y, t);
                let cell = &mut self.acc[t * self.r_bins + r];
                *cell = cell.saturating_add(stride as u16);
            }
        }
    }

    fn find_peaks(&mut self) {
        self.peaks.clear();
        let rb = self.r_bins;
        for t in 0..THETA_BINS {
            for r in 1..rb - 1 {
                let v = self.acc[t * rb + r];
                if v < self.line_votes {
                    continue;
                }
                let mut is_max = true;
                for dt in [THETA_BINS - 1, 0, 1] {
                    let tt = (t + dt) % THETA_BINS;
                    for rr in [r - 1, r, r + 1] {
                        let u = self.acc[tt * rb + rr];
                        // Ties go to the earlier cell, so a plateau gives one peak.
                        if u > v || (u == v && (tt * rb + rr) < (t * rb + r)) {
                            is_max = false;
                        }
                    }
                }
                if is_max {
                    if self.peaks.len() == MAX_PEAKS {
                        // Keep the strongest: replace the weakest if this one beats it.
                        let (weakest, _) = self
                            .peaks
                            .iter()
                            .enumerate()
                            .fold((0, u16::MAX), |m, (i, p)| if p.0 < m.1 { (i, p.0) } else { m });
                        if self.peaks[weakest].0 < v {
                            self.peaks[weakest] = (v, t, r);
                        }
                    } else {
                        self.peaks.push((v, t, r));
                    }
                }
            }
        }
    }

    fn pair_up(&mut self) {
        let n = self.peaks.len();
        self.keep[..n].fill(false);
        for i in 0..n {
            for j in i + 1..n {
                let (_, ti, ri) = self.peaks[i];
                let (_, tj, rj) = self.peaks[j];
                let dt = ti.abs_diff(tj);
                if dt.min(THETA_BINS - dt) > 1 {
                    continue;
                }
                // Across the 0/180 wrap the radius changes sign.
                let wrapped = dt > 1;
                let (ri, rj) = (ri as i32 * R_BIN - self.r_offset, rj as i32 * R_BIN - self.r_offset);
                let gap = if wrapped { (ri + rj).abs() } else { (ri - rj).abs() };
                if gap >= self.min_width && gap <= self.max_width {
                    self.keep[i] = true;
                    self.keep[j] = true;
                }
            }
        }
    }

    /// Draws the kept lines where edge pixels (within one pixel) support them.
    fn draw(&self, out: &mut [u8]) {
        let (w, h) = (self.width as i32, self.height as i32);
        let edge_near = |x: i32, y: i32| {
            (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (xx, yy) = (x + dx, y + dy);
                    xx >= 0 && yy >= 0 && xx < w && yy < h && self.edges[(yy * w + xx) as usize] != 0
                })
            })
        };
        for (k, &(_, t, rb)) in self.peaks.iter().enumerate() {
            if !self.keep[k] {
                continue;
            }
            // The line x cos + y sin = r, r at the bin centre, in 1/4096 pixels.
            let r = (rb as i32 * R_BIN - self.r_offset) * (1 << TRIG_SHIFT) + (R_BIN << TRIG_SHIFT) / 2;
            let (c, s) = (self.cos[t], self.sin[t]);
            if s.abs() >= c.abs() {
                for x in 0..w {
                    let y = (r - x * c) / s;
                    if y >= 0 && y < h && edge_near(x, y) {
                        out[(y * w + x) as usize] = 255;
                    }
                }
            } else {
                for y in 0..h {
                    let x = (r - y * s) / c;
                    if x >= 0 && x < w && edge_near(x, y) {
                        out[(y * w + x) as usize] = 255;
                    }
                }
            }
        }
    }
}

ww_plugin_guest::export_plugin!(HoughLines);

#[cfg(test)]
mod tests {
    use super::*;
    use ww_plugin_guest::Native;

    fn frame_with_bars(w: usize, h: usize, x0: usize, gap: usize) -> Vec<u8> {
        // Two vertical bright bars `gap` apart (a limb's two outlines) on a dark background.
        let mut f = vec![30u8; w * h];
        for y in 5..h - 5 {
            for x in [x0, x0 + gap] {
                for dx in 0..3 {
                    f[y * w + x + dx] = 220;
                }
            }
        }
        f
    }

    #[test]
    fn parallel_moving_lines_are_kept_and_a_lone_line_is_not() {
        let (w, h) = (96usize, 80usize);
        let mut p =
            Native::<HoughLines>::new(w as u32, h as u32, 1, b"line_votes=30\nmin_width=6\nmax_width=40").unwrap();
        p.process(&frame_with_bars(w, h, 20, 20)).unwrap();
        let out = p.process(&frame_with_bars(w, h, 26, 20)).unwrap().to_vec();
        let on = out.iter().filter(|&&v| v != 0).count();
        assert!(on > 100, "both outlines of the moving limb are drawn: {on}");
        // Drawn pixels lie on the bars' edges (columns 25..=29 and 45..=49 after the move).
        for (i, &v) in out.iter().enumerate() {
            if v != 0 {
                let x = i % w;
                assert!((18..=31).contains(&x) || (38..=51).contains(&x), "pixel at column {x}");
            }
        }
        // One moving bar alone has two outlines 3 px apart: below min_width, so nothing.
        let single = |x0: usize| {
            let mut f = vec![30u8; w * h];
            for y in 5..h - 5 {
                for dx in 0..3 {
                    f[y * w + x0 + dx] = 220;
                }
            }
            f
        };
        let mut q =
            Native::<HoughLines>::new(w as u32, h as u32, 1, b"line_votes=30\nmin_width=6\nmax_width=40").unwrap();
        q.process(&single(20)).unwrap();
        let out = q.process(&single(26)).unwrap();
        assert!(out.iter().all(|&v| v == 0), "a lone bar has no partner");
    }

    #[test]
    fn trig_tables_are_accurate() {
        for i in 0..THETA_BINS {
            let (c, s) = sin_fixed(i);
            let norm_sq =
                (f64::from(c) * f64::from(c) + f64::from(s) * f64::from(s)) / f64::from(1u32 << (2 * TRIG_SHIFT));
            assert!((norm_sq - 1.0).abs() < 2e-3, "{i}: {norm_sq}");
        }
        assert!(Native::<HoughLines>::new(10, 10, 3, b"min_width=50\nmax_width=10").is_err());
    }
}
