//! Plots of error over time (PNG), drawn directly: two panels (hand error, angle error) with
//! axes, ticks and labels in a small built-in font.

use std::path::Path;

use ww_sim::image::{ImageError, write_png};

use crate::metrics::{FrameErrors, Summary};

/// Writes the plot.
pub fn errors_over_time(errors: &[FrameErrors], summary: &Summary, path: &Path) -> Result<(), ImageError> {
    let (w, h) = (1000usize, 560usize);
    let mut img = Canvas { w, h, px: vec![255u8; w * h * 3] };
    let title = format!("{} {} scheme {} frames", summary.scenario, summary.scheme, summary.frames);
    img.text(60, 8, &title, [0, 0, 0]);
    let hand: Vec<[f64; 2]> = errors.iter().map(|e| e.hand_cm).collect();
    let angle: Vec<[f64; 2]> = errors
        .iter()
        .map(|e| [0.5 * (e.angle_deg[0] + e.angle_deg[2]), 0.5 * (e.angle_deg[1] + e.angle_deg[3])])
        .collect();
    img.panel(30, 250, &hand, "hand error cm", 40.0);
    img.panel(300, 250, &angle, "angle error deg", 90.0);
    write_png(path, w as u32, h as u32, 3, &img.px)
}

struct Canvas {
    w: usize,
    h: usize,
    px: Vec<u8>,
}

const LEFT: usize = 60;
const RIGHT: usize = 20;
const COLOURS: [[u8; 3]; 2] = [[200, 40, 40], [40, 80, 200]];

impl Canvas {
    fn set(&mut self, x: usize, y: usize, c: [u8; 3]) {
        if x < self.w && y < self.h {
            let i = (y * self.w + x) * 3;
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3]) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            self.set((x0 + (x1 - x0) * t).round() as usize, (y0 + (y1 - y0) * t).round() as usize, c);
        }
    }

    fn text(&mut self, x: usize, y: usize, s: &str, c: [u8; 3]) {
        for (i, ch) in s.chars().enumerate() {
            let glyph = glyph(ch.to_ascii_lowercase());
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            self.set(x + i * 12 + col * 2 + dx, y + row * 2 + dy, c);
                        }
                    }
                }
            }
        }
    }

    /// A panel at `top` of height `height` with two series (left red, right blue).
    fn panel(&mut self, top: usize, height: usize, series: &[[f64; 2]], label: &str, y_max: f64) {
        let (x0, x1) = (LEFT as f64, (self.w - RIGHT) as f64);
        let (y0, y1) = ((top + height) as f64, (top + 20) as f64);
        self.text(LEFT, top, label, [0, 0, 0]);
        self.text(self.w - 200, top, "left", COLOURS[0]);
        self.text(self.w - 120, top, "right", COLOURS[1]);
        // Axes and a tick every quarter of the range.
        self.line((x0, y0), (x1, y0), [0, 0, 0]);
        self.line((x0, y0), (x0, y1), [0, 0, 0]);
        for q in 0..=4 {
            let v = y_max * f64::from(q) / 4.0;
            let y = y0 + (y1 - y0) * f64::from(q) / 4.0;
            self.line((x0 - 4.0, y), (x1, y), if q == 0 { [0, 0, 0] } else { [225, 225, 225] });
            self.text(8, (y as usize).saturating_sub(6), &format!("{v:.0}"), [0, 0, 0]);
        }
        let n = series.len().max(2);
        for q in 0..=5 {
            let f = (n - 1) * q / 5;
            let x = x0 + (x1 - x0) * q as f64 / 5.0;
            self.line((x, y0), (x, y0 + 4.0), [0, 0, 0]);
            self.text((x as usize).saturating_sub(12), y0 as usize + 8, &format!("{f}"), [0, 0, 0]);
        }
        for s in 0..2 {
            let point = |i: usize| {
                let v = series[i][s].clamp(0.0, y_max);
                (x0 + (x1 - x0) * i as f64 / (n - 1) as f64, y0 + (y1 - y0) * v / y_max)
            };
            for i in 1..series.len() {
                self.line(point(i - 1), point(i), COLOURS[s]);
            }
        }
    }
}

/// A 5x7 glyph (rows top to bottom, 5 bits each); unknown characters are blank.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e],
        '1' => [0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e],
        '2' => [0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f],
        '3' => [0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e],
        '4' => [0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02],
        '5' => [0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e],
        '6' => [0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e],
        '7' => [0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e],
        '9' => [0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c],
        'a' => [0x00, 0x00, 0x0e, 0x01, 0x0f, 0x11, 0x0f],
        'b' => [0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1e],
        'c' => [0x00, 0x00, 0x0e, 0x10, 0x10, 0x11, 0x0e],
        'd' => [0x01, 0x01, 0x0d, 0x13, 0x11, 0x11, 0x0f],
        'e' => [0x00, 0x00, 0x0e, 0x11, 0x1f, 0x10, 0x0e],
        'f' => [0x06, 0x09, 0x08, 0x1c, 0x08, 0x08, 0x08],
        'g' => [0x00, 0x0f, 0x11, 0x11, 0x0f, 0x01, 0x0e],
        'h' => [0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11],
        'i' => [0x04, 0x00, 0x0c, 0x04, 0x04, 0x04, 0x0e],
        'j' => [0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0c],
        'k' => [0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12],
        'l' => [0x0c, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e],
        'm' => [0x00, 0x00, 0x1a, 0x15, 0x15, 0x11, 0x11],
        'n' => [0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11],
        'o' => [0x00, 0x00, 0x0e, 0x11, 0x11, 0x11, 0x0e],
        'p' => [0x00, 0x00, 0x1e, 0x11, 0x1e, 0x10, 0x10],
        'q' => [0x00, 0x00, 0x0d, 0x13, 0x0f, 0x01, 0x01],
        'r' => [0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10],
        's' => [0x00, 0x00, 0x0e, 0x10, 0x0e, 0x01, 0x1e],
        't' => [0x08, 0x08, 0x1c, 0x08, 0x08, 0x09, 0x06],
        'u' => [0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0d],
        'v' => [0x00, 0x00, 0x11, 0x11, 0x11, 0x0a, 0x04],
        'w' => [0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0a],
        'x' => [0x00, 0x00, 0x11, 0x0a, 0x04, 0x0a, 0x11],
        'y' => [0x00, 0x00, 0x11, 0x11, 0x0f, 0x01, 0x0e],
        'z' => [0x00, 0x00, 0x1f, 0x02, 0x04, 0x08, 0x1f],
        '-' => [0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00],
        '.' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c],
        '%' => [0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03],
        '/' => [0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00],
        _ => [0; 7],
    }
}
