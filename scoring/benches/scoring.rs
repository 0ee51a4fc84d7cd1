//! The fast scorer's pieces and the per-pixel reference on typical parts (forearm, upper arm,
//! head) over a textured feature map, side by side.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{DQuat, DVec3};
use ww_model::config::Booth;
use ww_model::quadric::Ellipsoid;
use ww_model::rng::Rng;
use ww_model::wire::PartCounts;
use ww_scoring::{FeatureMaps, Scorer, reference};

fn bench(c: &mut Criterion) {
    let booth = Booth::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/booth.toml")).expect("booth");
    let view = booth.pinhole(&booth.cameras()[1]);
    let (w, h) = (view.width_px as usize, view.height_px as usize);
    let mut rng = Rng::new(3);
    let feature: Vec<u8> = (0..w * h).map(|_| u8::from(rng.uniform() < 0.03)).collect();
    let mut maps = FeatureMaps::new(12, 2.0);
    maps.build(&feature, w);
    let mut scorer = Scorer::new(&view);
    let parts = [
        (
            "forearm",
            Ellipsoid {
                centre_mm: DVec3::new(200.0, 1150.0, 900.0),
                semi_axes_mm: DVec3::new(220.0, 40.0, 40.0),
                rotation: DQuat::from_rotation_z(0.7),
            },
        ),
        (
            "upper_arm",
            Ellipsoid {
                centre_mm: DVec3::new(250.0, 1350.0, 1000.0),
                semi_axes_mm: DVec3::new(110.0, 48.0, 48.0),
                rotation: DQuat::from_rotation_z(1.4),
            },
        ),
        (
            "head",
            Ellipsoid {
                centre_mm: DVec3::new(0.0, 1640.0, 1000.0),
                semi_axes_mm: DVec3::new(77.0, 110.0, 96.0),
                rotation: DQuat::IDENTITY,
            },
        ),
        (
            // A hull probe's cell (docs/tracker.md, "Hand proposals").
            "probe_cell",
            Ellipsoid {
                centre_mm: DVec3::new(300.0, 1300.0, 1200.0),
                semi_axes_mm: DVec3::splat(50.0),
                rotation: DQuat::IDENTITY,
            },
        ),
    ];
    let mut g = c.benchmark_group("score_part");
    for (name, e) in &parts {
        g.bench_function(format!("{name}_conic"), |b| b.iter(|| scorer.conic(e)));
        g.bench_function(format!("{name}_fast"), |b| b.iter(|| scorer.score_part(&maps, e)));
        g.bench_function(format!("{name}_cover"), |b| b.iter(|| scorer.cover_part(&maps, e)));
        let mut out = [PartCounts::default()];
        g.bench_function(format!("{name}_reference"), |b| {
            b.iter(|| reference::score_particle(&scorer, &maps, std::slice::from_ref(e), false, &mut out))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
