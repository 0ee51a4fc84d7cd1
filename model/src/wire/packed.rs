//! The scoring round's long arrays (the particles' ellipsoids out, their counts back) as one
//! byte string each of fixed-width little-endian records, written and read in a plain loop:
//! serde's visit of every field of every record was the tracker's largest single item (the
//! replies' decoding, docs/speed.md). Used with `#[serde(with = "packed")]`.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserializer, Visitor};
use serde::ser::Serializer;

/// A value with a fixed-width byte form.
pub trait Record: Sized {
    /// Bytes one record takes.
    const BYTES: usize;
    /// Writes the record into `out` (exactly [`Self::BYTES`] long).
    fn write(&self, out: &mut [u8]);
    /// The record in `bytes` (exactly [`Self::BYTES`] long); `None` if the bytes are no such
    /// record (a flag other than 0 or 1).
    fn read(bytes: &[u8]) -> Option<Self>;
}

/// Serialises the records as one byte string.
pub fn serialize<S: Serializer, T: Record>(items: &[T], serializer: S) -> Result<S::Ok, S::Error> {
    let mut bytes = vec![0u8; items.len() * T::BYTES];
    for (item, out) in items.iter().zip(bytes.chunks_exact_mut(T::BYTES)) {
        item.write(out);
    }
    serializer.serialize_bytes(&bytes)
}

/// Reads the records back from one byte string.
pub fn deserialize<'de, D: Deserializer<'de>, T: Record>(deserializer: D) -> Result<Vec<T>, D::Error> {
    deserializer.deserialize_bytes(Records(PhantomData))
}

struct Records<T>(PhantomData<T>);

impl<T: Record> Visitor<'_> for Records<T> {
    type Value = Vec<T>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a byte string of {}-byte records", T::BYTES)
    }

    fn visit_bytes<E: de::Error>(self, bytes: &[u8]) -> Result<Vec<T>, E> {
        if !bytes.len().is_multiple_of(T::BYTES) {
            return Err(E::custom(format!("{} bytes do not split into records of {}", bytes.len(), T::BYTES)));
        }
        let mut out = Vec::with_capacity(bytes.len() / T::BYTES);
        for (i, record) in bytes.chunks_exact(T::BYTES).enumerate() {
            match T::read(record) {
                Some(r) => out.push(r),
                None => return Err(E::custom(format!("record {i} is malformed"))),
            }
        }
        Ok(out)
    }
}

/// The little-endian u32 at `bytes[at..at + 4]` (the caller has checked the length, so that
/// the compiler drops the bounds checks).
#[inline]
pub(crate) fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

/// Writes `v` little-endian at `out[at..at + 4]`.
#[inline]
pub(crate) fn put_u32(out: &mut [u8], at: usize, v: u32) {
    out[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    use super::*;

    #[derive(Debug, Clone, Copy, PartialEq)]
    struct Flagged(bool, u32);

    impl Record for Flagged {
        const BYTES: usize = 5;
        fn write(&self, out: &mut [u8]) {
            out[0] = u8::from(self.0);
            put_u32(out, 1, self.1);
        }
        fn read(bytes: &[u8]) -> Option<Self> {
            let flag = match bytes[0] {
                0 => false,
                1 => true,
                _ => return None,
            };
            Some(Flagged(flag, u32_at(bytes, 1)))
        }
    }

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Holder {
        before: u16,
        #[serde(with = "super")]
        items: Vec<Flagged>,
        after: u16,
    }

    #[test]
    fn records_round_trip_and_bad_bytes_are_errors() {
        let h = Holder { before: 7, items: vec![Flagged(true, 1), Flagged(false, u32::MAX)], after: 9 };
        let bytes = postcard::to_allocvec(&h).unwrap();
        // The two fields, the string's length and two records of five bytes.
        assert_eq!(bytes.len(), 1 + 1 + 10 + 1);
        assert_eq!(postcard::from_bytes::<Holder>(&bytes).unwrap(), h);
        let mut flag = bytes.clone();
        flag[2] = 2;
        let err = postcard::from_bytes::<Holder>(&flag).unwrap_err();
        assert!(matches!(err, postcard::Error::SerdeDeCustom), "{err}");
        // Nine bytes: not whole records.
        let short = [&[7u8, 9][..], &bytes[3..12], &[9]].concat();
        assert!(postcard::from_bytes::<Holder>(&short).is_err());
        let empty = Holder { before: 1, items: Vec::new(), after: 2 };
        assert_eq!(postcard::from_bytes::<Holder>(&postcard::to_allocvec(&empty).unwrap()).unwrap(), empty);
    }
}
