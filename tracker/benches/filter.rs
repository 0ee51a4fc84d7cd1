//! One particle-filter step (transition, weights, estimate by the heaviest cluster,
//! systematic resampling) for the root's filter at 250 to 2000 particles, with synthetic
//! scores peaked at a moving head: the filter's own cost beside the scoring rounds it feeds.
//! And an elbow filter's clustering from the bones' directions, the seeds compared by the
//! angles' cosines against the angles themselves, side by side.

use std::time::Instant;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec3;
use ww_model::body::{JointLimits, JointLimitsConfig, Side};
use ww_model::config::{LikelihoodConfig, TransitionConfig};
use ww_model::rng::Rng;
use ww_tracker::filter::{Estimate, Filter, Space};
use ww_tracker::particles::{ClusterScratch, heaviest_cluster};
use ww_tracker::spaces::{Root, RootBounds, RootSpace, SwingSpace};

fn bench(c: &mut Criterion) {
    let (t, lik) = (TransitionConfig::default(), LikelihoodConfig::default());
    let mut group = c.benchmark_group("root filter step");
    for n in [250usize, 500, 1000, 2000] {
        let mut f = Filter::new(RootSpace { bounds: RootBounds::default() }, n, 1, Estimate::Cluster);
        let mut scores = Vec::with_capacity(n);
        let mut k = 0u32;
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| {
                k += 1;
                let target = Root {
                    head_mm: DVec3::new(f64::from(k % 200), 1600.0, 1000.0),
                    yaw_rad: 0.0,
                    lean_rad: 0.0,
                    side_lean_rad: 0.0,
                };
                f.propagate(&(DVec3::ZERO, 0.0, [0.0; 2]), &t);
                scores.clear();
                let space = f.space;
                scores
                    .extend(f.particles().iter().map(|p| 0.8 * (-(space.distance(p, &target) / 100.0).powi(2)).exp()));
                f.update(&scores, &lik)
            })
        });
    }
    group.finish();
    clustering();
}

/// 1000 elbow swings around three poses, weighted toward one, clustered from their keys (the
/// bone directions once a particle) with the seeds compared by the angles' cosines
/// (`Space::key_within`) and by the angles themselves (`acos`), alternating; the same members
/// both ways, and the ratio of the medians printed.
fn clustering() {
    let limits = JointLimits::from_config(&JointLimitsConfig::default()).expect("the default joint limits");
    let space = SwingSpace { limit: limits.left_elbow, rest: Side::Left.rest_direction() };
    let mut rng = Rng::new(11);
    let poses: Vec<_> = (0..3).map(|_| space.random(&mut rng)).collect();
    let swings: Vec<_> = (0..1000).map(|i| space.near(&poses[i % 3], &mut rng)).collect();
    let weights: Vec<f64> = (0..1000).map(|i| if i % 3 == 0 { 2.0 } else { 1.0 } * rng.uniform()).collect();
    let (mut scratch, mut by_cosine, mut by_angle, mut keys) = (ClusterScratch::default(), vec![], vec![], vec![]);
    let radius = space.cluster_radius();
    let mut times = [Vec::new(), Vec::new()];
    for _ in 0..300 {
        let t = Instant::now();
        keys.clear();
        keys.extend(swings.iter().map(|q| space.key(q)));
        heaviest_cluster(&weights, |a, b| space.key_within(&keys[a], &keys[b], radius), &mut scratch, &mut by_cosine);
        times[0].push(t.elapsed().as_secs_f64() * 1e6);
        let t = Instant::now();
        keys.clear();
        keys.extend(swings.iter().map(|q| space.key(q)));
        heaviest_cluster(
            &weights,
            |a, b| space.key_distance(&keys[a], &keys[b]) <= radius,
            &mut scratch,
            &mut by_angle,
        );
        times[1].push(t.elapsed().as_secs_f64() * 1e6);
    }
    assert_eq!(by_cosine, by_angle, "the same cluster both ways");
    let [cosine, angle] = times.map(|mut t| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    });
    println!(
        "clustering 1000 elbow swings ({} in the heaviest cluster): by cosines {cosine:.1} us, by angles {angle:.1} us: {:.2}x",
        by_cosine.len(),
        angle / cosine
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
