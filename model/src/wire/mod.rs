//! Versioned binary payloads (postcard) shared by the nodes. Each payload starts with its wire
//! version; a decoder refuses other versions with both numbers in the message, and checks sizes
//! so that a truncated or malicious payload is an error, never a panic.

mod bytes;
mod feature;
mod packed;
mod score;

pub use feature::FeatureFrame;
pub use score::{
    BodyCounts, Coverage, FrameSelector, PartCounts, ScoreError, ScoreMode, ScoreReply, ScoreRequest, Scores,
    WireEllipsoid,
};

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Version of every postcard payload defined here (2: part counts carry the occluded
/// boundary; 3: score requests carry shared parts once; 4: coverage-only parts; 5: the
/// scoring round's ellipsoids and counts as fixed-width records; 6: parts only classified
/// against a share of feature).
pub const WIRE_VERSION: u16 = 6;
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
        check_size(f.width, f.height, f.format, f.pixels.len())?;
        Ok(f)
    }

    /// [`Self::decode`] for a payload in pieces (a fragmented Zenoh payload), the pixels copied
    /// into `pixels`'s buffer (cleared first): one copy, and no allocation once the buffer is as
    /// large as a frame, instead of joining the pieces and allocating the pixels.
    pub fn decode_pieces<'a>(
        mut pieces: impl Iterator<Item = &'a [u8]>,
        mut pixels: Vec<u8>,
    ) -> Result<Self, WireError> {
        let first = pieces.next().unwrap_or_default();
        let Ok((head, rest)) = postcard::take_from_bytes::<RawFrameHead>(first) else {
            // The fields before the pixels are not all in the first piece: join them (rare).
            let mut joined = first.to_vec();
            pieces.for_each(|p| joined.extend_from_slice(p));
            return Self::decode(&joined);
        };
        if head.version != WIRE_VERSION {
            return Err(WireError::Version { got: head.version, expected: WIRE_VERSION });
        }
        // Checked before anything is reserved: a forged length cannot claim memory.
        check_size(head.width, head.height, head.format, head.pixel_len)?;
        pixels.clear();
        pixels.reserve_exact(head.pixel_len);
        for piece in std::iter::once(rest).chain(pieces) {
            let take = piece.len().min(head.pixel_len - pixels.len());
            pixels.extend_from_slice(&piece[..take]);
        }
        if pixels.len() != head.pixel_len {
            let message = format!("{} of {} pixel bytes", pixels.len(), head.pixel_len);
            return Err(WireError::Malformed { what: "raw frame", message });
        }
        Ok(Self {
            version: head.version,
            frame_index: head.frame_index,
            capture_time_us: head.capture_time_us,
            width: head.width,
            height: head.height,
            format: head.format,
            pixels,
        })
    }
}

/// A [`RawFrame`]'s fields before the pixels, and the pixels' length: the same postcard layout
/// (a byte string is its varint length, then the bytes).
#[derive(Deserialize)]
struct RawFrameHead {
    version: u16,
    frame_index: u64,
    capture_time_us: u64,
    width: u32,
    height: u32,
    format: PixelFormat,
    pixel_len: usize,
}

/// Whether a frame's size is usable and `pixel_len` bytes fill it exactly.
fn check_size(width: u32, height: u32, format: PixelFormat, pixel_len: usize) -> Result<(), WireError> {
    if width == 0 || height == 0 || width > MAX_FRAME_SIDE || height > MAX_FRAME_SIDE {
        return Err(WireError::Size { what: "raw frame", message: format!("size {width}x{height} is not usable") });
    }
    let want = width as usize * height as usize * format.channels();
    if pixel_len != want {
        return Err(WireError::Size {
            what: "raw frame",
            message: format!("{pixel_len} pixel bytes for {width}x{height} {format:?} (expected {want})"),
        });
    }
    Ok(())
}

/// Microseconds since the Unix epoch, now.
pub fn now_us() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_micros() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_frames_decode_from_pieces_into_the_given_buffer() {
        let pixels: Vec<u8> = (0..4 * 3 * 3).map(|i| i as u8).collect();
        let frame = RawFrame::new(7, 99, 4, 3, PixelFormat::Rgb8, pixels);
        let bytes = frame.encode();
        let buffer = Vec::with_capacity(64);
        let ptr = buffer.as_ptr();
        // Split after the fields, inside the pixels, and at the end.
        let cut = bytes.len() - 36 + 5;
        let pieces = [&bytes[..bytes.len() - 36], &bytes[bytes.len() - 36..cut], &bytes[cut..]];
        let decoded = RawFrame::decode_pieces(pieces.into_iter(), buffer).unwrap();
        assert_eq!(decoded, frame);
        assert_eq!(decoded.pixels.as_ptr(), ptr, "the given buffer is reused");
        // The fields themselves split: joined first, same frame.
        let decoded = RawFrame::decode_pieces([&bytes[..3], &bytes[3..]].into_iter(), Vec::new()).unwrap();
        assert_eq!(decoded, frame);
        // Too few pixels, a forged size, another version.
        let short = RawFrame::decode_pieces(std::iter::once(&bytes[..bytes.len() - 1]), Vec::new());
        assert!(matches!(short, Err(WireError::Malformed { .. })), "{short:?}");
        let mut forged = RawFrame::new(7, 99, 8000, 8000, PixelFormat::Rgb8, Vec::new()).encode();
        forged.extend_from_slice(&[0; 16]);
        assert!(matches!(
            RawFrame::decode_pieces(std::iter::once(&forged[..]), Vec::new()),
            Err(WireError::Size { .. })
        ));
        let mut old = bytes.clone();
        old[0] = 1;
        assert!(matches!(
            RawFrame::decode_pieces(std::iter::once(&old[..]), Vec::new()),
            Err(WireError::Version { got: 1, .. })
        ));
    }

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
