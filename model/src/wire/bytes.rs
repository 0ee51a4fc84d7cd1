//! `#[serde(with = "bytes")]` for pixel buffers: serialised as one byte string instead of a
//! sequence of `u8` elements. In postcard both are a varint length and the raw bytes, so the
//! wire format is unchanged; encoding and decoding become a copy instead of a call per byte
//! (a 640x480 RGB frame is 921,600 of them).

use serde::de::{Error, SeqAccess, Visitor};
use serde::{Deserializer, Serializer};

/// Serialises `v` as a byte string.
pub fn serialize<S: Serializer>(v: &[u8], s: S) -> Result<S::Ok, S::Error> {
    s.serialize_bytes(v)
}

/// Deserialises a byte string (or, from formats that write one, a sequence of bytes).
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
    d.deserialize_byte_buf(BytesVisitor)
}

struct BytesVisitor;

impl<'de> Visitor<'de> for BytesVisitor {
    type Value = Vec<u8>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("bytes")
    }

    fn visit_bytes<E: Error>(self, v: &[u8]) -> Result<Vec<u8>, E> {
        Ok(v.to_vec())
    }

    fn visit_byte_buf<E: Error>(self, v: Vec<u8>) -> Result<Vec<u8>, E> {
        Ok(v)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<u8>, A::Error> {
        // The size hint comes from the payload: capped, so a forged length cannot reserve memory.
        let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 16));
        while let Some(b) = seq.next_element()? {
            out.push(b);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct AsSeq {
        id: u16,
        data: Vec<u8>,
    }

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct AsBytes {
        id: u16,
        #[serde(with = "super")]
        data: Vec<u8>,
    }

    #[test]
    fn byte_strings_keep_the_postcard_wire_format() {
        for len in [0usize, 1, 127, 128, 300, 70_000] {
            let data: Vec<u8> = (0..len).map(|i| (i * 7 % 251) as u8).collect();
            let seq = postcard::to_allocvec(&AsSeq { id: 3, data: data.clone() }).unwrap();
            let bytes = postcard::to_allocvec(&AsBytes { id: 3, data: data.clone() }).unwrap();
            assert_eq!(seq, bytes, "{len} bytes");
            let back: AsBytes = postcard::from_bytes(&seq).unwrap();
            assert_eq!(back.data, data);
        }
        // A length beyond the payload is an error, not an allocation.
        let mut forged = postcard::to_allocvec(&AsSeq { id: 3, data: vec![1, 2, 3] }).unwrap();
        forged.truncate(forged.len() - 1);
        assert!(postcard::from_bytes::<AsBytes>(&forged).is_err());
    }
}
