//! Versioned binary payloads (postcard) shared by the nodes. Each payload starts with its wire
//! version; a decoder refuses other versions with both numbers in the message, and checks sizes
//! so that a truncated or malicious payload is an error, never a panic.

mod bytes;
mod feature;
mod score;

pub use feature::FeatureFrame;
pub use score::{
    BodyCounts, FrameSelector, PartCounts, ScoreError, ScoreMode, ScoreReply, ScoreRequest, Scores, WireEllipsoid,
};

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Version of every postcard payload defined here (2: part counts carry the occluded
/// boundary).
pub const WIRE_VERSION: u16 = 2;
/// Largest frame side accepted from the wire, pixels.
pub const MAX_FRAME_SIDE: u32 = 8192;

/// A payload that cannot be used.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum WireError {
    /// Another wire version.
    #[error("wire version {got} is not supported (this build speaks version {expected})")]
    Version {
        /// Version in the payload.
        got: u16,
        /// Version this build speaks.
        expected: u16,
    },
    /// Not a valid payload of this type (truncated, garbage).
    #[error("malformed {what}: {message}")]
    Malformed {
        /// Payload type.
        what: &'static str,
        /// What the decoder said.
        message: String,
    },
    /// Inconsistent sizes.
    #[error("{what}: {message}")]
    Size {
        /// Payload type.
        what: &'static str,
        /// What does not add up.
        message: String,
    },
}

/// Decodes the version prefix and then the payload.
pub fn decode<T: for<'de> Deserialize<'de>>(bytes: &[u8], what: &'static str) -> Result<T, WireError> {
    let (version, _) =
        postcard::take_from_bytes::<u16>(bytes).map_err(|e| WireError::Malformed { what, message: e.to_string() })?;
    if version != WIRE_VERSION {
        return Err(WireError::Version { got: version, expected: WIRE_VERSION });
    }
    postcard::from_bytes(bytes).map_err(|e| WireError::Malformed { what, message: e.to_string() })
}

/// Encodes a payload (whose first field is its version).
pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    // Serialising plain structs into a Vec cannot fail.
    postcard::to_allocvec(value).unwrap_or_default()
}

/// Pixel layout of a raw frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PixelFormat {
    /// 8-bit RGB, interleaved.
    Rgb8,
    /// 8-bit grey.
    Gray8,
}

impl PixelFormat {
    /// Bytes per pixel.
    pub fn channels(self) -> usize {
        match self {
            PixelFormat::Rgb8 => 3,
            PixelFormat::Gray8 => 1,
        }
    }
}

/// One camera frame as captured (`{prefix}/cam/{id}/raw`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RawFrame {
    /// Always [`WIRE_VERSION`] when encoded here.
    pub version: u16,
    /// Frame index, shared by all cameras of one capture instant.
    pub frame_index: u64,
    /// Capture time, microseconds since the Unix epoch.
    pub capture_time_us: u64,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Pixel layout.
    pub format: PixelFormat,
    /// The pixels, rows top to bottom.
    #[serde(with = "bytes")]
    pub pixels: Vec<u8>,
}

impl RawFrame {
    /// A frame of the current version.
    pub fn new(
        frame_index: u64,
        capture_time_us: u64,
        width: u32,
        height: u32,
        format: PixelFormat,
        pixels: Vec<u8>,
    ) -> Self {
        Self { version: WIRE_VERSION, frame_index, capture_time_us, width, height, format, pixels }
    }

    /// Encodes to postcard.
    pub fn encode(&self) -> Vec<u8> {
        encode(self)
    }

    /// Decodes and checks the sizes.
    pub fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        let f: Self = decode(bytes, "raw frame")?;
        if f.width == 0 || f.height == 0 || f.width > MAX_FRAME_SIDE || f.height > MAX_FRAME_SIDE {
            return Err(WireError::Size {
                what: "raw frame",
                message: format!("size {}x{} is not usable", f.width, f.height),
            });
        }
        let want = f.width as usize * f.height as usize * f.format.channels();
        if f.pixels.len() != want {
            return Err(WireError::Size {
                what: "raw frame",
                message: format!(
                    "{} pixel bytes for {}x{} {:?} (expected {want})",
                    f.pixels.len(),
                    f.width,
                    f.height,
                    f.format
                ),
            });
        }
        Ok(f)
    }
}

/// Microseconds since the Unix epoch, now.
pub fn now_us() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_micros() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_frames_round_trip_and_check_sizes() {
        let f = RawFrame::new(7, 123, 4, 2, PixelFormat::Rgb8, vec![9; 24]);
        assert_eq!(RawFrame::decode(&f.encode()).unwrap(), f);
        let short = RawFrame::new(7, 123, 4, 2, PixelFormat::Rgb8, vec![9; 23]);
        assert!(matches!(RawFrame::decode(&short.encode()), Err(WireError::Size { .. })));
        let bytes = f.encode();
        assert!(matches!(RawFrame::decode(&bytes[..bytes.len() - 3]), Err(WireError::Malformed { .. })));
        assert!(matches!(RawFrame::decode(&[]), Err(WireError::Malformed { .. })));
        let mut other = f.clone();
        other.version = WIRE_VERSION - 1;
        assert_eq!(
            RawFrame::decode(&encode(&other)),
            Err(WireError::Version { got: WIRE_VERSION - 1, expected: WIRE_VERSION })
        );
        let huge = RawFrame { width: 100_000, ..f };
        assert!(matches!(RawFrame::decode(&huge.encode()), Err(WireError::Size { .. })));
    }
}
