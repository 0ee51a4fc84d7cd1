//! The host against the shipped plugins and deliberately broken ones (WAT compiled here).

use std::sync::Arc;
use std::time::Instant;

use super::*;

const W: u32 = 32;
const H: u32 = 24;

/// A minimal plugin implementing the ABI, with `process_body` as the body of `ww_process`.
fn wat_plugin(version: u32, process_body: &str) -> Vec<u8> {
    let text = format!(
        r#"(module
  (memory (export "memory") 1)
  (global $calls (mut i32) (i32.const 0))
  (data (i32.const 16) "broken")
  (func (export "ww_abi_version") (result i32) (i32.const {version}))
  (func (export "ww_name_ptr") (result i32) (i32.const 16))
  (func (export "ww_name_len") (result i32) (i32.const 6))
  (func (export "ww_params_ptr") (result i32) (i32.const 0))
  (func (export "ww_params_len") (result i32) (i32.const 0))
  (func (export "ww_alloc_params") (param i32) (result i32) (i32.const 1024))
  (func (export "ww_init") (param i32 i32 i32 i32) (result i32) (i32.const 0))
  (func (export "ww_error_ptr") (result i32) (i32.const 0))
  (func (export "ww_error_len") (result i32) (i32.const 0))
  (func (export "ww_error_key_ptr") (result i32) (i32.const 0))
  (func (export "ww_error_key_len") (result i32) (i32.const 0))
  (func (export "ww_alloc_input") (param i32) (result i32) (i32.const 4096))
  (func (export "ww_process") (result i32) {process_body})
)"#
    );
    wat::parse_str(text).expect("valid WAT")
}

const GOOD: &str = "(i32.const 8192)";
const TRAP: &str = "unreachable";
const SPIN: &str = "(loop $l (br $l)) (i32.const 0)";
const GROW: &str = "(if (i32.eq (memory.grow (i32.const 2000)) (i32.const -1)) (then unreachable)) (i32.const 8192)";
const BAD_OUTPUT: &str = "(i32.sub (i32.mul (memory.size) (i32.const 65536)) (i32.const 10))";
const TRAP_ON_THIRD: &str = "(global.set $calls (i32.add (global.get $calls) (i32.const 1))) \
    (if (i32.ge_u (global.get $calls) (i32.const 3)) (then unreachable)) (i32.const 8192)";

fn engine() -> Arc<PluginEngine> {
    PluginEngine::new(Limits { frame_deadline_ms: 50, memory_mib: 64 }).unwrap()
}

fn config() -> StageConfig {
    StageConfig { width: W, height: H, channels: 3, params: Vec::new() }
}

fn frame(k: u8) -> Vec<u8> {
    // A small bright square moving one pixel a frame over a textured background.
    let mut f: Vec<u8> = (0..(W * H * 3) as usize).map(|i| ((i * 37) % 23) as u8 + 40).collect();
    for y in 8..14 {
        for x in (4 + k as usize)..(10 + k as usize) {
            for c in 0..3 {
                f[(y * W as usize + x) * 3 + c] = 230;
            }
        }
    }
    f
}

#[test]
fn shipped_plugins_load_with_their_metadata() {
    let e = engine();
    for (name, bytes) in [
        ("motion-edge", shipped::MOTION_EDGE),
        ("hough-lines", shipped::HOUGH_LINES),
        ("silhouette", shipped::SILHOUETTE),
    ] {
        let code = e.load(bytes).unwrap();
        assert_eq!(code.info.name, name);
        assert_eq!(code.info.abi_version, ABI_VERSION);
        assert_eq!(code.info.sha256.len(), 64);
        assert!(!code.info.params.is_empty(), "{name} documents its parameters");
    }
    let me = e.load(shipped::MOTION_EDGE).unwrap();
    let names: Vec<&str> = me.info.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["motion_threshold", "edge_threshold"]);
    assert_eq!(me.info.params[0].default, "15");
}

#[test]
fn every_documented_parameter_is_accepted_at_its_default() {
    let e = engine();
    for bytes in [shipped::MOTION_EDGE, shipped::HOUGH_LINES, shipped::SILHOUETTE] {
        let code = e.load(bytes).unwrap();
        let blob: Vec<String> = code.info.params.iter().map(|p| format!("{}={}", p.name, p.default)).collect();
        let started = PluginInstance::start(&e, &code, W, H, 3, blob.join("\n").as_bytes());
        assert!(started.is_ok(), "{}: {:?} with {blob:?}", code.info.name, started.err());
    }
}

#[test]
fn refusals_at_load_say_why() {
    let e = engine();
    assert!(matches!(e.load(b"hello, not wasm"), Err(PluginError::NotWasm { .. })));
    let err = e.load(&wat_plugin(2, GOOD)).unwrap_err();
    assert_eq!(err, PluginError::AbiMismatch { found: 2, expected: 1 });
    assert!(err.to_string().contains("ABI version 2") && err.to_string().contains("speaks version 1"), "{err}");
    let only_version = wat::parse_str(
        r#"(module (memory (export "memory") 1) (func (export "ww_abi_version") (result i32) (i32.const 1)))"#,
    )
    .unwrap();
    let err = e.load(&only_version).unwrap_err();
    assert!(matches!(err, PluginError::MissingExport { name: "ww_name_ptr", .. }), "{err}");
    let imports = wat::parse_str(r#"(module (import "env" "f" (func)) (memory (export "memory") 1))"#).unwrap();
    assert!(matches!(e.load(&imports), Err(PluginError::MissingExport { .. })));
}

#[test]
fn parameters_are_checked_against_the_plugins_declaration() {
    let e = engine();
    let code = e.load(shipped::MOTION_EDGE).unwrap();
    let err = PluginInstance::start(&e, &code, W, H, 3, b"speed=3").unwrap_err();
    assert!(
        err.to_string().contains("unknown parameter \"speed\"; motion-edge takes: motion_threshold, edge_threshold"),
        "{err}"
    );
    let err = PluginInstance::start(&e, &code, W, H, 3, b"motion_threshold=999").unwrap_err();
    assert_eq!(err, PluginError::Init { message: "motion_threshold: not a whole number in range".into() });
    assert!(PluginInstance::start(&e, &code, W, H, 3, b"motion_threshold=20").is_ok());
}

fn run_fault(body: &str) -> PluginError {
    let e = engine();
    let code = e.load(&wat_plugin(1, body)).unwrap();
    let mut p = PluginInstance::start(&e, &code, W, H, 3, b"").unwrap();
    p.process(&frame(0)).unwrap_err()
}

#[test]
fn a_trapping_plugin_is_stopped() {
    assert!(matches!(run_fault(TRAP), PluginError::Trap { .. }));
}

#[test]
fn a_spinning_plugin_is_stopped_at_its_deadline() {
    let start = Instant::now();
    assert_eq!(run_fault(SPIN), PluginError::Timeout { budget_ms: 50 });
    let ms = start.elapsed().as_millis();
    assert!(ms < 1000, "stopped after {ms} ms");
}

#[test]
fn an_over_allocating_plugin_is_stopped() {
    assert_eq!(run_fault(GROW), PluginError::MemoryLimit { limit_mib: 64 });
}

#[test]
fn an_output_outside_memory_is_refused() {
    let err = run_fault(BAD_OUTPUT);
    assert!(matches!(err, PluginError::BadOutput { .. }), "{err}");
    assert!(err.to_string().contains("outside the plugin's 65536 bytes"), "{err}");
}

#[test]
fn a_broken_swap_is_refused_and_the_old_plugin_keeps_running() {
    let e = engine();
    let good = e.load(shipped::MOTION_EDGE).unwrap();
    let mut slot = PluginSlot::new(e.clone(), good, config()).unwrap();
    let mut out = vec![0u8; (W * H) as usize];
    assert_eq!(slot.process(&frame(0), &mut out), FrameOutcome::Ok);
    assert_eq!(slot.process(&frame(1), &mut out), FrameOutcome::Ok);
    assert!(out.contains(&255), "motion-edge sees the moving square");
    for body in [SPIN, TRAP, GROW, BAD_OUTPUT] {
        let broken = e.load(&wat_plugin(1, body)).unwrap();
        let candidate = Candidate::prepare(&e, broken, slot.config()).unwrap();
        let err = slot.swap(candidate).unwrap_err();
        assert!(err.is_fault(), "{body}: {err}");
        assert_eq!(slot.info().name, "motion-edge");
        assert_eq!(slot.process(&frame(2), &mut out), FrameOutcome::Ok, "still serving after refusing {body}");
    }
}

#[test]
fn a_plugin_that_faults_later_is_replaced_by_the_previous_good_one() {
    let e = engine();
    let mut slot = PluginSlot::new(e.clone(), e.load(shipped::MOTION_EDGE).unwrap(), config()).unwrap();
    let mut out = vec![0u8; (W * H) as usize];
    slot.process(&frame(0), &mut out);
    let late = e.load(&wat_plugin(1, TRAP_ON_THIRD)).unwrap();
    let report = slot.swap(Candidate::prepare(&e, late, slot.config()).unwrap()).unwrap();
    assert!(report.smoke_tested);
    assert_eq!((report.previous.name.as_str(), report.current.name.as_str()), ("motion-edge", "broken"));
    assert_eq!(slot.process(&frame(1), &mut out), FrameOutcome::Ok);
    assert_eq!(slot.process(&frame(2), &mut out), FrameOutcome::Ok);
    match slot.process(&frame(3), &mut out) {
        FrameOutcome::Fault { error, faulted, now_running } => {
            assert!(matches!(error, PluginError::Trap { .. }));
            assert_eq!(faulted, "broken");
            assert_eq!(now_running.as_deref(), Some("motion-edge"));
        }
        other => panic!("expected a fault, got {other:?}"),
    }
    assert!(out.iter().all(|&v| v == 0), "the faulted frame's image is empty");
    assert_eq!(slot.info().name, "motion-edge");
    assert_eq!(slot.process(&frame(4), &mut out), FrameOutcome::Ok);
    assert_eq!(slot.faults_total, 1);
}

#[test]
fn a_plugin_that_always_faults_is_stopped_after_a_few_tries() {
    let e = engine();
    let mut slot = PluginSlot::new(e.clone(), e.load(&wat_plugin(1, TRAP)).unwrap(), config()).unwrap();
    let mut out = vec![7u8; (W * H) as usize];
    for _ in 0..MAX_CONSECUTIVE_FAULTS {
        assert!(matches!(slot.process(&frame(0), &mut out), FrameOutcome::Fault { .. }));
    }
    assert!(slot.is_stopped());
    assert_eq!(slot.process(&frame(0), &mut out), FrameOutcome::Stopped);
    assert!(out.iter().all(|&v| v == 0));
}

#[test]
fn a_swapped_in_plugin_starts_with_fresh_state() {
    let e = engine();
    let code = e.load(shipped::MOTION_EDGE).unwrap();
    let mut slot = PluginSlot::new(e.clone(), code.clone(), config()).unwrap();
    let mut out = vec![0u8; (W * H) as usize];
    slot.process(&frame(0), &mut out);
    slot.process(&frame(1), &mut out);
    assert!(out.iter().any(|&v| v != 0));
    slot.swap(Candidate::prepare(&e, code, slot.config()).unwrap()).unwrap();
    // Fresh motion-edge: no previous frame yet, so the first image is empty.
    assert_eq!(slot.process(&frame(2), &mut out), FrameOutcome::Ok);
    assert!(out.iter().all(|&v| v == 0), "no memory of the frames before the swap");
    slot.process(&frame(3), &mut out);
    assert!(out.iter().any(|&v| v != 0));
}
