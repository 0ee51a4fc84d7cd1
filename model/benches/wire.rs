//! A scoring reply of 4000 parts (an arm round's in one camera) and a request of 4000
//! ellipsoids, encoded and decoded as the wire has them (fixed-width records) beside serde's
//! field-by-field form of the same values (wire version 4's), alternating, with the ratio of
//! the medians printed: this machine's speed drifts within seconds.

use std::hint::black_box;
use std::time::Instant;

use ww_model::rng::Rng;
use ww_model::wire::{
    BodyCounts, FrameSelector, PartCounts, ScoreMode, ScoreReply, ScoreRequest, Scores, WireEllipsoid,
};

fn median_us(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// Times `a` and `b` alternately, `rounds` times each; their medians in microseconds.
fn side_by_side(rounds: usize, mut a: impl FnMut(), mut b: impl FnMut()) -> (f64, f64) {
    let (mut ta, mut tb) = (Vec::with_capacity(rounds), Vec::with_capacity(rounds));
    for _ in 0..rounds {
        let t = Instant::now();
        a();
        ta.push(t.elapsed().as_secs_f64() * 1e6);
        let t = Instant::now();
        b();
        tb.push(t.elapsed().as_secs_f64() * 1e6);
    }
    (median_us(ta), median_us(tb))
}

/// Prints the encoding's and the decoding's medians (records, field by field) and their ratios.
fn print_ratios(encode: (f64, f64), decode: (f64, f64)) {
    for (what, (records, fields)) in [("encode", encode), ("decode", decode)] {
        println!("  {what}: records {records:.1} us, field by field {fields:.1} us: {:.2}x", fields / records);
    }
}

fn main() {
    let mut rng = Rng::new(5);
    let mut count = |scale: f64| (rng.uniform() * scale) as u32;
    let parts: Vec<PartCounts> = (0..4000)
        .map(|k: u32| PartCounts {
            projected: !k.is_multiple_of(9),
            inside: count(900.0),
            inside_feature: count(600.0),
            boundary: count(120.0),
            boundary_matched: count(100.0),
            boundary_dist_sum: count(4000.0),
            boundary_occluded: count(30.0),
        })
        .collect();
    let bodies: Vec<BodyCounts> =
        (0..2000).map(|_| BodyCounts { union_inside: count(9000.0), union_feature: count(7000.0) }).collect();
    let scores = Scores {
        frame_index: 77,
        capture_time_us: 1_766_000_000_000_000,
        feature_total: 11_000,
        parts_per_particle: 2,
        parts: parts.clone(),
        bodies: bodies.clone(),
    };
    let reply = ScoreReply::new(12, "ceiling", Ok(scores));
    let records = reply.encode();
    let fields = postcard::to_allocvec(&(&parts, &bodies)).unwrap_or_default();
    let (enc_records, enc_fields) = side_by_side(
        2000,
        || drop(black_box(reply.encode())),
        || drop(black_box(postcard::to_allocvec(&(&parts, &bodies)))),
    );
    let (dec_records, dec_fields) = side_by_side(
        2000,
        || drop(black_box(ScoreReply::decode(black_box(&records)))),
        || drop(black_box(postcard::from_bytes::<(Vec<PartCounts>, Vec<BodyCounts>)>(black_box(&fields)))),
    );
    println!(
        "reply of 4000 parts and 2000 bodies: {} bytes as records, {} field by field",
        records.len(),
        fields.len()
    );
    print_ratios((enc_records, enc_fields), (dec_records, dec_fields));

    let mut f = || rng.uniform() as f32;
    let ellipsoids: Vec<WireEllipsoid> = (0..4000)
        .map(|_| WireEllipsoid {
            centre_mm: [f() * 900.0, 1000.0 + f() * 900.0, 800.0 + f() * 400.0],
            semi_axes_mm: [100.0 + f() * 120.0, 40.0, 40.0],
            rotation_xyzw: [f(), f(), f(), 1.0],
        })
        .collect();
    let request = ScoreRequest::new(12, FrameSelector::Index(77), ScoreMode::WholeBody, 2, ellipsoids.clone());
    let records = request.encode();
    let fields = postcard::to_allocvec(&ellipsoids).unwrap_or_default();
    let (enc_records, enc_fields) = side_by_side(
        2000,
        || drop(black_box(request.encode())),
        || drop(black_box(postcard::to_allocvec(&ellipsoids))),
    );
    let (dec_records, dec_fields) = side_by_side(
        2000,
        || drop(black_box(ScoreRequest::decode(black_box(&records)))),
        || drop(black_box(postcard::from_bytes::<Vec<WireEllipsoid>>(black_box(&fields)))),
    );
    println!("request of 4000 ellipsoids: {} bytes as records, {} field by field", records.len(), fields.len());
    print_ratios((enc_records, enc_fields), (dec_records, dec_fields));
}
