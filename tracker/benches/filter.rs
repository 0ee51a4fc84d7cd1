//! One particle-filter step (transition, weights, estimate by the heaviest cluster,
//! systematic resampling) for the root's filter at 250 to 2000 particles, with synthetic
//! scores peaked at a moving head: the filter's own cost beside the scoring rounds it feeds.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec3;
use ww_model::config::{LikelihoodConfig, TransitionConfig};
use ww_tracker::filter::{Estimate, Filter, Space};
use ww_tracker::spaces::{Root, RootBounds, RootSpace};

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
}

criterion_group!(benches, bench);
criterion_main!(benches);
