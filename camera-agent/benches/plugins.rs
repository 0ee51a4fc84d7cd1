//! Every shipped plugin in wasm (the real host: copy in, call under the deadline, checked copy
//! out) against the same code natively, on 640x480 undistorted frames of the synthetic booth.
//! Prints the wasm/native ratio of per-frame medians measured interleaved in one run (target at
//! most 1.5), and criterion's numbers for each.

use std::path::Path;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use ww_camera_agent::plugin::{Limits, PluginEngine, PluginInstance, shipped};
use ww_model::camera::RemapTable;
use ww_model::config::Booth;
use ww_plugin_guest::{Native, Plugin};
use ww_sim::{Sim, SimScratch};

fn frames(n: u64) -> (u32, u32, Vec<Vec<u8>>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let booth = Booth::load(&root.join("config/booth.toml")).expect("booth");
    let sim = Sim::load(&booth, &root.join("config/scenarios/gestures.toml")).expect("scenario");
    let cam = &booth.cameras()[1];
    let view = booth.pinhole(cam);
    let table = RemapTable::new(cam, &view);
    let mut raw = vec![0u8; 640 * 480 * 3];
    let mut scratch = SimScratch::default();
    let out = (0..n)
        .map(|k| {
            sim.render(1, 300 + k, true, &mut scratch, &mut raw);
            let mut und = vec![0u8; view.width_px as usize * view.height_px as usize * 3];
            table.remap(&raw, 3, &mut und).expect("remap");
            und
        })
        .collect();
    (view.width_px, view.height_px, out)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn compare<P: Plugin>(c: &mut Criterion, wasm: &[u8], params: &[u8], frames: &[Vec<u8>], w: u32, h: u32) {
    let engine = PluginEngine::new(Limits { frame_deadline_ms: 1000, memory_mib: 64 }).expect("engine");
    let code = engine.load(wasm).expect("plugin");
    let mut guest = PluginInstance::start(&engine, &code, w, h, 3, params).expect("start");
    let mut native = Native::<P>::new(w, h, 3, params).expect("native");
    // Interleaved, so both see the same machine load.
    let (mut tw, mut tn) = (Vec::new(), Vec::new());
    for round in 0..6 {
        for f in frames {
            let t = Instant::now();
            std::hint::black_box(native.process(f));
            let native_s = t.elapsed().as_secs_f64();
            let t = Instant::now();
            std::hint::black_box(guest.process(f).map(|o| o[0]).ok());
            let wasm_s = t.elapsed().as_secs_f64();
            if round > 0 {
                tn.push(native_s);
                tw.push(wasm_s);
            }
        }
    }
    let (mw, mn) = (median(tw), median(tn));
    println!(
        "{:<12} wasm {:7.3} ms  native {:7.3} ms  ratio wasm/native {:.2} (target <= 1.5)",
        P::NAME,
        mw * 1e3,
        mn * 1e3,
        mw / mn
    );
    let mut group = c.benchmark_group(format!("plugin_{}", P::NAME));
    let mut k = 0;
    group.bench_function("wasm", |b| {
        b.iter(|| {
            k = (k + 1) % frames.len();
            guest.process(&frames[k]).map(|o| o[0]).ok()
        })
    });
    group.bench_function("native", |b| {
        b.iter(|| {
            k = (k + 1) % frames.len();
            native.process(&frames[k]).map(|o| o[0])
        })
    });
    group.finish();
}

fn bench(c: &mut Criterion) {
    let (w, h, frames) = frames(16);
    compare::<ww_plugin_motion_edge::MotionEdge>(c, shipped::MOTION_EDGE, b"", &frames, w, h);
    compare::<ww_plugin_hough_lines::HoughLines>(c, shipped::HOUGH_LINES, b"", &frames, w, h);
    compare::<ww_plugin_silhouette::Silhouette>(c, shipped::SILHOUETTE, b"train_frames=8", &frames, w, h);
}

criterion_group!(benches, bench);
criterion_main!(benches);
