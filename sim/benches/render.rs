//! Rendering speed of the synthetic booth: one camera-frame with the person (target: at most
//! 10 ms on one core), against the exact passes and the static part alone (the empty booth) in
//! the same run.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use ww_model::config::Booth;
use ww_sim::{Sim, SimScratch};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let booth = Booth::load(&root.join("config/booth.toml")).expect("booth");
    let sim = Sim::load(&booth, &root.join("config/scenarios/gestures.toml")).expect("scenario");
    let mut scratch = SimScratch::default();
    let (w, h) = sim.frame_size(0);
    let mut out = vec![0u8; w * h * 3];
    let mut group = c.benchmark_group("sim_render_640x480");
    for (cam, name) in sim.camera_names().iter().enumerate() {
        let mut frame = 0;
        group.bench_function(format!("{name}_person"), |b| {
            b.iter(|| {
                frame = (frame + 7) % sim.frame_count();
                sim.render(cam, frame, true, &mut scratch, &mut out)
            })
        });
    }
    // The exact passes (the reference), in the same run.
    let mut frame = 0;
    group.bench_function("right_person_exact", |b| {
        b.iter(|| {
            frame = (frame + 7) % sim.frame_count();
            sim.render_exact(1, frame, true, &mut scratch, &mut out)
        })
    });
    group.bench_function("right_empty", |b| b.iter(|| sim.render(1, 0, false, &mut scratch, &mut out)));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
