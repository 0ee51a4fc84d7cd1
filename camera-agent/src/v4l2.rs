//! The webcam source (cargo feature `v4l2`, which needs libclang to build the V4L2 bindings).

use std::path::Path;
use std::sync::Arc;

use crate::queue::FrameQueue;
use crate::source::{BadFrameHook, SourceGuard};

/// Without the `v4l2` feature: a clear error.
#[cfg(not(feature = "v4l2"))]
pub fn start(device: &Path, _queue: Arc<FrameQueue>, _bad: BadFrameHook) -> Result<SourceGuard, String> {
    Err(format!(
        "{} needs the v4l2 source: build with `cargo build --release --features v4l2` (needs libclang-dev)",
        device.display()
    ))
}

#[cfg(feature = "v4l2")]
pub use capture::start;

#[cfg(feature = "v4l2")]
mod capture {
    use super::*;
    use v4l::buffer::Type;
    use v4l::io::traits::CaptureStream;
    use v4l::prelude::*;
    use v4l::video::Capture;
    use ww_model::wire::{PixelFormat, RawFrame, now_us};

    /// Opens the device at 640x480 YUYV and streams frames (converted to RGB) into the queue.
    pub fn start(device: &Path, queue: Arc<FrameQueue>, bad: BadFrameHook) -> Result<SourceGuard, String> {
        let dev = Device::with_path(device).map_err(|e| format!("{}: {e}", device.display()))?;
        let mut fmt = dev.format().map_err(|e| format!("{}: reading the format: {e}", device.display()))?;
        fmt.width = 640;
        fmt.height = 480;
        fmt.fourcc = v4l::FourCC::new(b"YUYV");
        let fmt = dev.set_format(&fmt).map_err(|e| format!("{}: setting 640x480 YUYV: {e}", device.display()))?;
        if fmt.fourcc != v4l::FourCC::new(b"YUYV") {
            return Err(format!("{}: the camera does not offer YUYV (it offers {})", device.display(), fmt.fourcc));
        }
        let (w, h) = (fmt.width, fmt.height);
        let name = device.display().to_string();
        let handle = std::thread::Builder::new()
            .name("ww-v4l2".into())
            .spawn(move || {
                let mut stream = match MmapStream::with_buffers(&dev, Type::VideoCapture, 4) {
                    Ok(s) => s,
                    Err(e) => return bad(format!("{name}: starting the stream: {e}")),
                };
                let mut index = 0u64;
                loop {
                    match stream.next() {
                        Ok((buf, _meta)) => {
                            let mut rgb = vec![0u8; w as usize * h as usize * 3];
                            yuyv_to_rgb(buf, &mut rgb);
                            queue.push(RawFrame::new(index, now_us(), w, h, PixelFormat::Rgb8, rgb));
                            index += 1;
                        }
                        Err(e) => {
                            bad(format!("{name}: {e}"));
                            return;
                        }
                    }
                }
            })
            .map_err(|e| e.to_string())?;
        Ok(SourceGuard::Thread(handle))
    }

    /// YUYV 4:2:2 (BT.601, limited range) to RGB.
    fn yuyv_to_rgb(yuyv: &[u8], rgb: &mut [u8]) {
        for (pair, out) in yuyv.chunks_exact(4).zip(rgb.chunks_exact_mut(6)) {
            let (u, v) = (f32::from(pair[1]) - 128.0, f32::from(pair[3]) - 128.0);
            for (k, y) in [pair[0], pair[2]].into_iter().enumerate() {
                let y = 1.164 * (f32::from(y) - 16.0);
                out[3 * k] = (y + 1.596 * v).clamp(0.0, 255.0) as u8;
                out[3 * k + 1] = (y - 0.392 * u - 0.813 * v).clamp(0.0, 255.0) as u8;
                out[3 * k + 2] = (y + 2.017 * u).clamp(0.0, 255.0) as u8;
            }
        }
    }
}
