//! Bounded fuzzing, for the test suite and the cargo-fuzz targets in `fuzz/`: deterministic
//! mutations of valid inputs (so a few thousand cases get past the first checks), a runner that
//! names the case that failed, and the properties of this crate's decoders and parsers. A
//! property panics when it is broken; the decoders under test must never panic.

use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::path::Path;

use crate::rng::Rng;
use crate::wire::{FeatureFrame, RawFrame, ScoreReply, ScoreRequest};

/// Byte strings that sit on a decoder's edges: varints of 0, 127, 128, 2^32 - 1, 2^64 - 1 and an
/// unterminated one.
const EDGES: [&[u8]; 7] = [
    &[0],
    &[0x7f],
    &[0x80, 0x01],
    &[0xff, 0xff, 0xff, 0xff, 0x0f],
    &[0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x01],
    &[0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff],
    &[0x01, 0x00],
];

/// Numbers that sit on a text parser's or a validator's edges.
const NUMBERS: [&str; 12] =
    ["0", "-0", "-1", "1e309", "-1e309", "nan", "inf", "1e-320", "4294967296", "18446744073709551616", "0.5", "1e12"];

/// One to four byte mutations of `valid` into `out`: bit flips, random bytes, edge values
/// inserted, ranges deleted or duplicated, truncation.
pub fn mutate(valid: &[u8], rng: &mut Rng, out: &mut Vec<u8>) {
    out.clear();
    out.extend_from_slice(valid);
    for _ in 0..1 + rng.below(4) {
        let n = out.len();
        let at = rng.below(n + 1);
        match rng.below(7) {
            0 if n > 0 => {
                let i = rng.below(n);
                out[i] ^= 1 << rng.below(8);
            }
            1 if n > 0 => {
                let i = rng.below(n);
                out[i] = rng.next_u64() as u8;
            }
            2 => {
                let edge = EDGES[rng.below(EDGES.len())];
                out.splice(at..at, edge.iter().copied());
            }
            3 if n > 0 => {
                let end = (at + 1 + rng.below(16)).min(n);
                out.drain(at.min(end)..end);
            }
            4 => out.truncate(at),
            5 if n > 0 => {
                let end = (at + 1 + rng.below(32)).min(n);
                let chunk: Vec<u8> = out[at.min(end)..end].to_vec();
                out.splice(at..at, chunk);
            }
            _ => out.push(rng.next_u64() as u8),
        }
    }
}

/// A mutation of a text file: one of its numbers replaced by an edge value, a line deleted or
/// duplicated, or byte mutations (the result may not be UTF-8; the caller decides).
pub fn mutate_text(valid: &str, rng: &mut Rng, out: &mut Vec<u8>) {
    let lines: Vec<&str> = valid.lines().collect();
    match rng.below(4) {
        0 => {
            // Replace the k-th number (a run of digits, '.', '-', 'e').
            let spans: Vec<(usize, usize)> = number_spans(valid);
            out.clear();
            out.extend_from_slice(valid.as_bytes());
            if !spans.is_empty() {
                let (a, b) = spans[rng.below(spans.len())];
                out.splice(a..b, NUMBERS[rng.below(NUMBERS.len())].bytes());
            }
        }
        1 if !lines.is_empty() => {
            let skip = rng.below(lines.len());
            *out = lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .flat_map(|(_, l)| [*l, "\n"])
                .collect::<String>()
                .into_bytes();
        }
        2 if !lines.is_empty() => {
            let twice = rng.below(lines.len());
            *out = lines
                .iter()
                .enumerate()
                .flat_map(|(i, l)| if i == twice { vec![*l, "\n", *l, "\n"] } else { vec![*l, "\n"] })
                .collect::<String>()
                .into_bytes();
        }
        _ => mutate(valid.as_bytes(), rng, out),
    }
}

fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() {
            let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_digit() || matches!(b[j], b'.' | b'e' | b'E' | b'-' | b'+' | b'_')) {
                j += 1;
            }
            spans.push((start, j));
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

/// Runs `property` on `cases` mutations (`mutate_case` builds each from the rng), seeded, so a
/// failure is reproducible; a panic is re-raised after printing the case (hex, first 256 bytes).
/// Returns how many cases the property says the code under test accepted: a bounded run should
/// reach both sides of a validator, so callers check the count is neither 0 nor `cases`.
pub fn run(
    name: &str,
    cases: usize,
    seed: u64,
    mut mutate_case: impl FnMut(&mut Rng, &mut Vec<u8>),
    mut property: impl FnMut(&[u8]) -> bool,
) -> usize {
    let mut rng = Rng::new(seed);
    let mut input = Vec::new();
    let mut accepted = 0;
    for case in 0..cases {
        mutate_case(&mut rng, &mut input);
        match catch_unwind(AssertUnwindSafe(|| property(&input))) {
            Ok(took) => accepted += usize::from(took),
            Err(panic) => {
                let hex: String = input.iter().take(256).map(|b| format!("{b:02x}")).collect();
                eprintln!("fuzz {name}: case {case} of seed {seed} failed; input ({} bytes): {hex}", input.len());
                resume_unwind(panic);
            }
        }
    }
    accepted
}

/// Decoding an encoding and encoding it again gives the same bytes (NaN-safe, unlike `==`).
fn round_trips<E: std::fmt::Debug>(encoded: &[u8], again: impl Fn(&[u8]) -> Result<Vec<u8>, E>) {
    match again(encoded) {
        Ok(b) => assert_eq!(b, encoded, "an encoding decodes to something else"),
        Err(e) => panic!("an encoding does not decode: {e:?}"),
    }
}

/// Raw frames: decoding never panics; what decodes re-encodes to an equal frame of a consistent
/// size. Each property returns whether the input was accepted.
pub fn raw_frame(bytes: &[u8]) -> bool {
    let Ok(f) = RawFrame::decode(bytes) else { return false };
    round_trips(&f.encode(), |b| RawFrame::decode(b).map(|f| f.encode()));
    assert_eq!(f.pixels.len(), f.width as usize * f.height as usize * f.format.channels(), "{f:?}");
    true
}

/// Feature frames: as raw frames, and the bits cover the image.
pub fn feature_frame(bytes: &[u8]) -> bool {
    let Ok(f) = FeatureFrame::decode(bytes) else { return false };
    round_trips(&f.encode(), |b| FeatureFrame::decode(b).map(|f| f.encode()));
    let mut image = Vec::new();
    f.unpack(&mut image);
    assert_eq!(image.len(), f.width as usize * f.height as usize);
    true
}

/// Score requests: never panic; what decodes splits into whole particles and round-trips.
pub fn score_request(bytes: &[u8]) -> bool {
    let Ok(r) = ScoreRequest::decode(bytes) else { return false };
    assert_eq!(r.particles() * usize::from(r.parts_per_particle), r.ellipsoids.len());
    round_trips(&r.encode(), |b| ScoreRequest::decode(b).map(|r| r.encode()));
    true
}

/// Score replies: never panic; what decodes round-trips.
pub fn score_reply(bytes: &[u8]) -> bool {
    let Ok(r) = ScoreReply::decode(bytes) else { return false };
    round_trips(&r.encode(), |b| ScoreReply::decode(b).map(|r| r.encode()));
    true
}

/// Booth files: parsing and validation never panic; a booth that validates gives every camera a
/// pinhole view with finite intrinsics.
pub fn booth_toml(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(bytes);
    let Ok(booth) = crate::config::Booth::from_toml(&text, Path::new("fuzz.toml")) else { return false };
    for camera in booth.cameras() {
        let view = booth.pinhole(camera);
        assert!(view.fx_px.is_finite() && view.fy_px.is_finite() && view.cx_px.is_finite(), "{view:?}");
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::{FrameSelector, PixelFormat, ScoreMode, WireEllipsoid};

    const CASES: usize = 20_000;

    #[test]
    fn mutations_are_deterministic_and_varied() {
        let valid = b"a valid input of some length";
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let mut seen = std::collections::BTreeSet::new();
        let (mut r1, mut r2) = (Rng::new(7), Rng::new(7));
        for _ in 0..200 {
            mutate(valid, &mut r1, &mut a);
            mutate(valid, &mut r2, &mut b);
            assert_eq!(a, b);
            seen.insert(a.clone());
        }
        assert!(seen.len() > 150, "{} distinct mutations of 200", seen.len());
        let mut t = Vec::new();
        let mut numbers_replaced = 0;
        for _ in 0..200 {
            mutate_text("x = 12.5\ny = [1, 2]\n", &mut r1, &mut t);
            numbers_replaced +=
                usize::from(NUMBERS.iter().any(|n| String::from_utf8_lossy(&t).contains(n) && *n != "0.5"));
        }
        assert!(numbers_replaced > 20, "{numbers_replaced}");
    }

    #[test]
    fn a_broken_property_is_reported() {
        let caught = catch_unwind(|| {
            run(
                "demo",
                100,
                1,
                |rng, out| mutate(b"abc", rng, out),
                |b| {
                    assert!(b.len() < 4, "too long");
                    true
                },
            );
        });
        assert!(caught.is_err(), "a mutation longer than 3 bytes must be found");
    }

    #[test]
    fn raw_frames_decode_without_panics() {
        let valid = RawFrame::new(7, 1_000, 8, 6, PixelFormat::Rgb8, (0..144).map(|i| i as u8).collect()).encode();
        run("raw frame", CASES, 1, |rng, out| mutate(&valid, rng, out), raw_frame);
    }

    #[test]
    fn feature_frames_decode_without_panics() {
        let valid = FeatureFrame::pack(3, 9, 10, 5, &[255; 50], Vec::new()).encode();
        run("feature frame", CASES, 2, |rng, out| mutate(&valid, rng, out), feature_frame);
    }

    #[test]
    fn score_requests_decode_without_panics() {
        let e = WireEllipsoid {
            centre_mm: [0.0, 1500.0, 1000.0],
            semi_axes_mm: [90.0, 120.0, 100.0],
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        };
        let valid = ScoreRequest::new(5, FrameSelector::Index(3), ScoreMode::Parts, 2, vec![e; 6]).encode();
        run("score request", CASES, 3, |rng, out| mutate(&valid, rng, out), score_request);
    }

    #[test]
    fn score_replies_decode_without_panics() {
        let valid =
            ScoreReply::new(5, "left", Err(crate::wire::ScoreError::TooManyParticles { got: 4, limit: 3 })).encode();
        run("score reply", CASES, 4, |rng, out| mutate(&valid, rng, out), score_reply);
    }

    #[test]
    fn booth_files_parse_without_panics() {
        let shipped = include_str!("../../config/booth.toml");
        let valid = run("booth.toml", 3_000, 5, |rng, out| mutate_text(shipped, rng, out), booth_toml);
        // Both sides of the validator are reached.
        assert!((300..2_700).contains(&valid), "{valid} of 3000 mutated booth files validate");
    }

    #[test]
    fn an_oversized_image_in_a_booth_file_is_refused() {
        // Found while writing these tests: sizes were only checked for zero, and an agent would
        // then have tried to allocate a remap table of billions of pixels.
        let shipped = include_str!("../../config/booth.toml");
        for (from, to) in [("width_px = 320\n", "width_px = 3000000000\n"), ("width_px = 640\n", "width_px = 100000\n")]
        {
            assert!(shipped.contains(from), "{from}");
            let e = crate::config::Booth::from_toml(&shipped.replacen(from, to, 1), Path::new("b.toml")).unwrap_err();
            assert!(e.to_string().contains("larger than frames can be"), "{e}");
        }
    }
}
