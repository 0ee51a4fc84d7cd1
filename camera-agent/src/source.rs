//! Where an agent's frames come from: `zenoh` (`{p}/cam/{id}/raw`: the synthetic booth, a
//! replay or a network camera), `dir:PATH` (a PNG sequence played at `fps`), or
//! `v4l2:/dev/videoN` (a webcam; cargo feature `v4l2`).

use std::path::PathBuf;
use std::str::FromStr;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use ww_model::keys::Keys;
use ww_model::wire::{PixelFormat, RawFrame, now_us};
use zenoh::{Session, Wait};

use crate::queue::FrameQueue;

/// Reports a refused frame (counted as bad, with the reason).
pub type BadFrameHook = Arc<dyn Fn(String) + Send + Sync>;

/// A frame source.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// Raw frames over Zenoh.
    Zenoh,
    /// A PNG sequence, sorted by name.
    Dir {
        /// The folder.
        path: PathBuf,
        /// Frames per second.
        fps: f64,
        /// Start again at the end.
        repeat: bool,
    },
    /// A V4L2 webcam.
    V4l2 {
        /// The device.
        device: PathBuf,
    },
}

impl FromStr for Source {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        if s == "zenoh" {
            return Ok(Source::Zenoh);
        }
        if let Some(path) = s.strip_prefix("dir:") {
            if path.is_empty() {
                return Err("dir: needs a folder, e.g. dir:recordings/left".into());
            }
            return Ok(Source::Dir { path: path.into(), fps: 30.0, repeat: false });
        }
        if let Some(device) = s.strip_prefix("v4l2:") {
            if device.is_empty() {
                return Err("v4l2: needs a device, e.g. v4l2:/dev/video0".into());
            }
            return Ok(Source::V4l2 { device: device.into() });
        }
        Err(format!("unknown source {s:?}; use zenoh, dir:PATH or v4l2:/dev/videoN"))
    }
}

/// What keeps a source running (dropped when the agent stops).
#[derive(Debug)]
pub enum SourceGuard {
    /// The raw-frame subscriber.
    Subscriber(zenoh::pubsub::Subscriber<()>),
    /// The reader thread.
    Thread(std::thread::JoinHandle<()>),
}

/// Starts `source`, pushing frames into `queue`.
pub fn start_source(
    source: &Source,
    session: &Session,
    keys: &Keys,
    camera: &str,
    queue: Arc<FrameQueue>,
    bad: BadFrameHook,
    stop: &AtomicBool,
) -> Result<SourceGuard, String> {
    let _ = stop;
    match source {
        Source::Zenoh => {
            let key = keys.cam_raw(camera);
            let sub = session
                .declare_subscriber(&key)
                .callback(move |sample| {
                    match RawFrame::decode_pieces(sample.payload().slices(), queue.spare_buffer()) {
                        Ok(frame) => queue.push(frame),
                        Err(e) => bad(format!("raw frame on {}: {e}", sample.key_expr())),
                    }
                })
                .wait()
                .map_err(|e| format!("subscribing to {key}: {e}"))?;
            Ok(SourceGuard::Subscriber(sub))
        }
        Source::Dir { path, fps, repeat } => {
            let files = crate::plugin::png_files(path).map_err(|e| e.to_string())?;
            let (fps, repeat) = (*fps, *repeat);
            let handle = std::thread::Builder::new()
                .name("ww-dir-source".into())
                .spawn(move || play_dir(&files, fps, repeat, &queue, &bad))
                .map_err(|e| e.to_string())?;
            Ok(SourceGuard::Thread(handle))
        }
        Source::V4l2 { device } => crate::v4l2::start(device, queue, bad),
    }
}

fn play_dir(files: &[PathBuf], fps: f64, repeat: bool, queue: &FrameQueue, bad: &BadFrameHook) {
    let period = std::time::Duration::from_secs_f64(1.0 / fps.max(0.1));
    let start = std::time::Instant::now();
    let mut index = 0u64;
    loop {
        for path in files {
            match ww_sim::image::read_png(path) {
                Ok(img) => {
                    let format = if img.channels == 1 { PixelFormat::Gray8 } else { PixelFormat::Rgb8 };
                    queue.push(RawFrame::new(index, now_us(), img.width, img.height, format, img.data));
                }
                Err(e) => bad(e.to_string()),
            }
            index += 1;
            if let Some(wait) = (start + period.mul_f64(index as f64)).checked_duration_since(std::time::Instant::now())
            {
                std::thread::sleep(wait);
            }
        }
        if !repeat {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sources_parse_with_clear_errors() {
        assert_eq!("zenoh".parse::<Source>(), Ok(Source::Zenoh));
        assert_eq!(
            "dir:rec/left".parse::<Source>(),
            Ok(Source::Dir { path: "rec/left".into(), fps: 30.0, repeat: false })
        );
        assert_eq!("v4l2:/dev/video2".parse::<Source>(), Ok(Source::V4l2 { device: "/dev/video2".into() }));
        assert!("usb".parse::<Source>().unwrap_err().contains("use zenoh, dir:PATH or v4l2:/dev/videoN"));
        assert!("dir:".parse::<Source>().is_err());
    }
}
