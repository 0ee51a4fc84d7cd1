//! The fast scorer's pieces and the per-pixel reference on typical parts (forearm, upper arm,
//! head) over a textured feature map, side by side; and an elbow round's particles with and
//! without the repeated upper arm counted once a run; and the hull probe's cells classified and
//! counted.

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
    elbow_round(c, &view, &maps);
    probe_round(&view);
}

/// The hull probe's round: some 2200 cells of 100 mm around a person-sized blob of feature,
/// classified (the boxes, counting only the undecided) and counted, alternating round by round.
fn probe_round(view: &ww_model::camera::PinholeCamera) {
    let (w, h) = (view.width_px as usize, view.height_px as usize);
    let mut rng = Rng::new(5);
    let person = |x: f64, y: f64| ((x - 160.0) / 45.0).powi(2) + ((y - 120.0) / 95.0).powi(2) < 1.0;
    let feature: Vec<u8> = (0..w * h)
        .map(|i| if person((i % w) as f64, (i / w) as f64) ^ (rng.uniform() < 0.02) { 128 } else { 0 })
        .collect();
    let mut maps = FeatureMaps::new(6, 1.0);
    maps.build(&feature, w);
    let cells: Vec<Ellipsoid> = (0..13 * 13 * 13)
        .map(|k| Ellipsoid {
            centre_mm: DVec3::new(-600.0, 700.0, 400.0)
                + DVec3::new((k % 13) as f64, (k / 13 % 13) as f64, (k / 169) as f64) * 100.0,
            semi_axes_mm: DVec3::splat(50.0),
            rotation: DQuat::IDENTITY,
        })
        .collect();
    let mut scorer = Scorer::new(view);
    let decided = cells.iter().filter(|e| scorer.sphere_coverage(&maps, e, 0.4).is_some()).count();
    let mut times = [Vec::new(), Vec::new()];
    for _ in 0..200 {
        let start = std::time::Instant::now();
        for e in &cells {
            std::hint::black_box(scorer.classify_part(&maps, e, 0.4));
        }
        times[0].push(start.elapsed().as_secs_f64() * 1e6);
        let start = std::time::Instant::now();
        for e in &cells {
            std::hint::black_box(scorer.cover_part(&maps, e));
        }
        times[1].push(start.elapsed().as_secs_f64() * 1e6);
    }
    let [classified, counted] = times.map(|mut t| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    });
    println!(
        "probe_round_{}: classified {classified:.1} us, counted {counted:.1} us (medians of 200 alternating rounds): \
         {:.2}x; the boxes decided {decided} cells",
        cells.len(),
        counted / classified
    );
}

/// An elbow round's particles: the head and shoulders shared, the upper arm the same for runs
/// of five (resampled shoulders), the forearm new every time; scored with the repeated upper
/// arm counted once a run, and anew for every particle, side by side.
fn elbow_round(c: &mut Criterion, view: &ww_model::camera::PinholeCamera, maps: &FeatureMaps) {
    let mut rng = Rng::new(7);
    let head = Ellipsoid {
        centre_mm: DVec3::new(0.0, 1640.0, 1000.0),
        semi_axes_mm: DVec3::new(77.0, 110.0, 96.0),
        rotation: DQuat::IDENTITY,
    };
    let shoulders = Ellipsoid {
        centre_mm: DVec3::new(0.0, 1420.0, 1000.0),
        semi_axes_mm: DVec3::new(190.0, 60.0, 90.0),
        rotation: DQuat::IDENTITY,
    };
    let upper_arm = |rng: &mut Rng| Ellipsoid {
        centre_mm: DVec3::new(250.0, 1300.0, 1000.0) + DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 30.0,
        semi_axes_mm: DVec3::new(110.0, 48.0, 48.0),
        rotation: DQuat::from_rotation_z(1.4 + 0.2 * rng.normal()),
    };
    let mut particles = Vec::new();
    let mut upper = upper_arm(&mut rng);
    for k in 1..=200 {
        let forearm = Ellipsoid {
            centre_mm: DVec3::new(330.0, 1100.0, 950.0) + DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 60.0,
            semi_axes_mm: DVec3::new(150.0, 40.0, 40.0),
            rotation: DQuat::from_rotation_z(1.2 + 0.5 * rng.normal()),
        };
        particles.push([head, shoulders, upper, forearm]);
        if k % 5 == 0 {
            upper = upper_arm(&mut rng);
        }
    }
    let mut scorers = [Scorer::new(view), Scorer::new(view).with_layering(false)];
    let mut out = [PartCounts::default(); 4];
    let mut round = |scorer: &mut Scorer| {
        for parts in &particles {
            scorer.score_particle_in_context(maps, parts, 2, true, 0, &mut out);
        }
    };
    // The two ways alternate round by round (this machine's speed drifts within seconds), and
    // the ratio of their medians is printed.
    let mut times = [Vec::new(), Vec::new()];
    for _ in 0..400 {
        for (scorer, t) in scorers.iter_mut().zip(&mut times) {
            let start = std::time::Instant::now();
            round(scorer);
            t.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    let [layered, anew] = times.map(|mut t| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    });
    println!(
        "elbow_round_200: layered {layered:.1} us, anew {anew:.1} us (medians of 400 alternating rounds): {:.2}x",
        anew / layered
    );
    let mut g = c.benchmark_group("elbow_round_200");
    for (name, scorer) in ["layered", "anew"].into_iter().zip(&mut scorers) {
        g.bench_function(name, |b| b.iter(|| round(scorer)));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
