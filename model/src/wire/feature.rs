//! Feature images on the wire (`{prefix}/cam/{id}/feature`): one bit per pixel, rows top to
//! bottom, most significant bit first (a 640x480 image is 38 400 bytes).

use serde::{Deserialize, Serialize};

use super::{MAX_FRAME_SIDE, WIRE_VERSION, WireError, decode, encode};

/// A bit-packed feature image.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FeatureFrame {
    /// Always [`WIRE_VERSION`] when encoded here.
    pub version: u16,
    /// Frame index.
    pub frame_index: u64,
    /// Capture time, microseconds since the Unix epoch.
    pub capture_time_us: u64,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `ceil(width * height / 8)` bytes.
    #[serde(with = "super::bytes")]
    pub bits: Vec<u8>,
}

impl FeatureFrame {
    /// Packs a feature image (nonzero = on) into `bits`, reusing its allocation.
    pub fn pack(
        frame_index: u64,
        capture_time_us: u64,
        width: u32,
        height: u32,
        feature: &[u8],
        mut bits: Vec<u8>,
    ) -> Self {
        bits.clear();
        bits.extend(
            feature.chunks(8).map(|c| c.iter().enumerate().fold(0u8, |b, (i, &v)| b | (u8::from(v != 0) << (7 - i)))),
        );
        Self { version: WIRE_VERSION, frame_index, capture_time_us, width, height, bits }
    }

    /// Unpacks into `out` (`width * height` bytes of 0 or 255).
    pub fn unpack(&self, out: &mut Vec<u8>) {
        let n = self.width as usize * self.height as usize;
        out.clear();
        out.extend((0..n).map(|i| if self.bits[i / 8] & (0x80 >> (i % 8)) != 0 { 255 } else { 0 }));
    }

    /// Encodes to postcard.
    pub fn encode(&self) -> Vec<u8> {
        encode(self)
    }

    /// Decodes and checks the sizes.
    pub fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        let f: Self = decode(bytes, "feature frame")?;
        let n = f.width as usize * f.height as usize;
        if f.width == 0
            || f.height == 0
            || f.width > MAX_FRAME_SIDE
            || f.height > MAX_FRAME_SIDE
            || f.bits.len() != n.div_ceil(8)
        {
            return Err(WireError::Size {
                what: "feature frame",
                message: format!("{} bytes for {}x{}", f.bits.len(), f.width, f.height),
            });
        }
        Ok(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packs_and_unpacks() {
        let feature: Vec<u8> = (0..37).map(|i| if i % 3 == 0 { 255 } else { 0 }).collect();
        let f = FeatureFrame::pack(3, 4, 37, 1, &feature, Vec::new());
        assert_eq!(f.bits.len(), 5);
        let g = FeatureFrame::decode(&f.encode()).unwrap();
        let mut out = Vec::new();
        g.unpack(&mut out);
        assert_eq!(out, feature);
        let bad = FeatureFrame { bits: vec![0; 4], ..f };
        assert!(FeatureFrame::decode(&bad.encode()).is_err());
    }
}
