//! The same frames through the native build and the shipped wasm build of every plugin give
//! identical bytes. Frames come from the synthetic booth, undistorted as the agent does.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

use std::path::Path;

use ww_camera_agent::plugin::{Limits, PluginEngine, PluginInstance, shipped};
use ww_model::camera::RemapTable;
use ww_model::config::Booth;
use ww_plugin_guest::{Native, Plugin};
use ww_sim::{Sim, SimScratch};

/// Undistorted frames of one camera: `empty` frames of the empty booth, then `person` frames.
fn frames(camera: &str, empty: u64, person: u64) -> (u32, u32, Vec<Vec<u8>>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let booth = Booth::load(&root.join("config/booth.toml")).unwrap();
    let sim = Sim::load(&booth, &root.join("config/scenarios/gestures.toml")).unwrap();
    let cam_index = sim.camera_index(camera, &booth).unwrap();
    let cam = booth.camera(camera).unwrap();
    let view = booth.pinhole(cam);
    let table = RemapTable::new(cam, &view);
    let (w, h) = sim.frame_size(cam_index);
    let mut raw = vec![0u8; w * h * 3];
    let mut scratch = SimScratch::default();
    let mut out = Vec::new();
    for k in 0..empty + person {
        // Person frames from well into the script, where the arms move.
        let (frame, with_person) = if k < empty { (k, false) } else { (300 + 2 * k, true) };
        sim.render(cam_index, frame, with_person, &mut scratch, &mut raw);
        let mut und = vec![0u8; view.width_px as usize * view.height_px as usize * 3];
        table.remap(&raw, 3, &mut und).unwrap();
        out.push(und);
    }
    (view.width_px, view.height_px, out)
}

fn parity<P: Plugin>(wasm: &[u8], params: &[u8], camera: &str, empty: u64, person: u64) -> usize {
    let (w, h, frames) = frames(camera, empty, person);
    let engine = PluginEngine::new(Limits::default()).unwrap();
    let code = engine.load(wasm).unwrap();
    assert_eq!(code.info.name, P::NAME);
    let mut guest = PluginInstance::start(&engine, &code, w, h, 3, params).unwrap();
    let mut native = Native::<P>::new(w, h, 3, params).unwrap();
    let mut on = 0;
    for (k, f) in frames.iter().enumerate() {
        let a = native.process(f).unwrap().to_vec();
        let b = guest.process(f).unwrap();
        assert!(
            a == b,
            "{} frame {k}: wasm and native differ in {} pixels",
            P::NAME,
            a.iter().zip(b).filter(|(x, y)| x != y).count()
        );
        on += a.iter().filter(|&&v| v != 0).count();
    }
    on
}

#[test]
fn motion_edge_is_identical_in_wasm_and_native() {
    let on = parity::<ww_plugin_motion_edge::MotionEdge>(shipped::MOTION_EDGE, b"", "right", 0, 8);
    assert!(on > 1000, "the feature must not be empty ({on} pixels on)");
}

#[test]
fn hough_lines_is_identical_in_wasm_and_native() {
    let on = parity::<ww_plugin_hough_lines::HoughLines>(shipped::HOUGH_LINES, b"", "left", 0, 8);
    assert!(on > 200, "{on} pixels on");
}

#[test]
fn silhouette_is_identical_in_wasm_and_native() {
    let on = parity::<ww_plugin_silhouette::Silhouette>(shipped::SILHOUETTE, b"train_frames=10", "ceiling", 10, 6);
    assert!(on > 5000, "{on} pixels on");
}

/// The silhouette's per-pixel kernel, four lanes at a time, against its scalar reference:
/// the same foreground bytes and the same learned means, bit for bit, frame after frame.
#[test]
fn the_silhouettes_lane_kernel_is_its_scalar_reference() {
    use ww_plugin_silhouette::{Rule, classify, classify_lanes};
    let (w, h, frames) = frames("left", 1, 6);
    let n = (w * h) as usize;
    // A model from the empty booth's frame, with spreads and normalisers that vary per pixel
    // (and one odd pixel count, so the scalar tail runs too).
    let n = n - 3;
    let empty = &frames[0];
    let mean: [Vec<f32>; 3] = std::array::from_fn(|c| (0..n).map(|i| f32::from(empty[i * 3 + c])).collect());
    let inv_var: [Vec<f32>; 3] =
        std::array::from_fn(|c| (0..n).map(|i| 1.0 / (2.0 + ((i * 7 + c) % 13) as f32)).collect());
    let b2: Vec<f32> = (0..n).map(|i| 0.25 + (i % 5) as f32 * 0.3).collect();
    let rule = Rule { cd_threshold_sq: 36.0, min_brightness: 0.4, max_brightness: 1.6, learning_rate: 0.02 };
    let (mut m_ref, mut m_lanes) = (mean.clone(), mean);
    let (mut out_ref, mut out_lanes) = (vec![0u8; n], vec![1u8; n]);
    let mut foreground = 0;
    for f in &frames[1..] {
        let input = &f[..n * 3];
        let [a, b, c] = &mut m_ref;
        classify(input, &mut out_ref, [a, b, c], [&inv_var[0], &inv_var[1], &inv_var[2]], &b2, &rule);
        let [a, b, c] = &mut m_lanes;
        classify_lanes(input, &mut out_lanes, [a, b, c], [&inv_var[0], &inv_var[1], &inv_var[2]], &b2, &rule);
        assert!(
            out_ref == out_lanes,
            "{} pixels differ",
            out_ref.iter().zip(&out_lanes).filter(|(x, y)| x != y).count()
        );
        for c in 0..3 {
            assert!(
                m_ref[c].iter().zip(&m_lanes[c]).all(|(x, y)| x.to_bits() == y.to_bits()),
                "channel {c}'s means differ"
            );
        }
        foreground += out_ref.iter().filter(|&&v| v == 255).count();
    }
    // Both outcomes occur: the person is foreground, most of the booth is not.
    assert!(foreground > 5000 && foreground < 6 * n / 2, "{foreground} foreground pixels");
}
