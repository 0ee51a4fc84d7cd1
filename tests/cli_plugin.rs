//! `ww plugin run | info` as a user runs them, and their errors.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

mod support;

use std::process::{Command, Output};

use support::TempDir;

fn ww(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ww")).args(args).current_dir(support::root()).output().expect("ww runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn info_lists_name_version_and_parameters() {
    let o = ww(&["plugin", "info", "plugins/dist/motion-edge.wasm"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("name         motion-edge") && out.contains("abi_version  1"), "{out}");
    assert!(out.contains("motion_threshold=15  grey-level change since the previous frame"), "{out}");
}

#[test]
fn run_writes_one_feature_png_per_frame() {
    let dir = TempDir::new("plugin-run");
    let frames = dir.0.join("frames");
    let o = ww(&[
        "sim",
        "video",
        "--scenario",
        "config/scenarios/examples/punch-csv.toml",
        "--camera",
        "left",
        "--out",
        frames.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Keep a short sequence.
    for e in std::fs::read_dir(&frames).unwrap() {
        let p = e.unwrap().path();
        if p.file_name().unwrap().to_str().unwrap() > "frame_00005.png" {
            std::fs::remove_file(p).unwrap();
        }
    }
    let out = dir.0.join("features");
    let o = ww(&[
        "plugin",
        "run",
        "plugins/dist/motion-edge.wasm",
        "--input",
        frames.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--param",
        "motion_threshold=10",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("motion-edge: 6 frames"));
    let img = ww_sim::image::read_png(&out.join("frame_00003.png")).unwrap();
    assert_eq!((img.width, img.height, img.channels), (640, 480, 1));
    assert!(img.data.contains(&255), "the moving person shows in the feature");
    assert!(img.data.iter().all(|&v| v == 0 || v == 255));
}

#[test]
fn broken_plugins_and_bad_input_exit_2_with_the_reason() {
    let dir = TempDir::new("plugin-errors");
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.0.join(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let not_wasm = write("text.wasm", b"this is not wasm");
    let abi2 = write(
        "abi2.wasm",
        &wat::parse_str(
            r#"(module (memory (export "memory") 1) (func (export "ww_abi_version") (result i32) (i32.const 2)))"#,
        )
        .unwrap(),
    );
    let no_name = write(
        "noname.wasm",
        &wat::parse_str(
            r#"(module (memory (export "memory") 1) (func (export "ww_abi_version") (result i32) (i32.const 1)))"#,
        )
        .unwrap(),
    );
    let trap_init = write(
        "trap.wasm",
        &wat::parse_str(
            r#"(module (memory (export "memory") 1)
  (func (export "ww_abi_version") (result i32) (i32.const 1))
  (func (export "ww_name_ptr") (result i32) (i32.const 0)) (func (export "ww_name_len") (result i32) (i32.const 4))
  (func (export "ww_params_ptr") (result i32) (i32.const 0)) (func (export "ww_params_len") (result i32) (i32.const 0))
  (func (export "ww_alloc_params") (param i32) (result i32) (i32.const 64))
  (func (export "ww_init") (param i32 i32 i32 i32) (result i32) unreachable)
  (func (export "ww_error_ptr") (result i32) (i32.const 0)) (func (export "ww_error_len") (result i32) (i32.const 0))
  (func (export "ww_error_key_ptr") (result i32) (i32.const 0)) (func (export "ww_error_key_len") (result i32) (i32.const 0))
  (func (export "ww_alloc_input") (param i32) (result i32) (i32.const 128))
  (func (export "ww_process") (result i32) (i32.const 0)))"#,
        )
        .unwrap(),
    );
    let frames = dir.0.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    ww_sim::image::write_png(&frames.join("a.png"), 8, 8, 3, &[100; 192]).unwrap();
    let out = dir.0.join("out");
    let (f, o) = (frames.to_str().unwrap(), out.to_str().unwrap());
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["plugin", "info", &not_wasm], "not a WebAssembly module"),
        (vec!["plugin", "info", &abi2], "plugin ABI version 2 is not supported: this host speaks version 1"),
        (vec!["plugin", "info", &no_name], "lacks the export ww_name_ptr"),
        (vec!["plugin", "info", "/nonexistent.wasm"], "cannot read /nonexistent.wasm"),
        (vec!["plugin", "run", &trap_init, "--input", f, "--out", o], "the plugin trapped"),
        (
            vec!["plugin", "run", "plugins/dist/motion-edge.wasm", "--input", f, "--out", o, "--param", "speed=2"],
            "unknown parameter \"speed\"",
        ),
        (
            vec!["plugin", "run", "plugins/dist/motion-edge.wasm", "--input", "/nonexistent", "--out", o],
            "cannot read the folder /nonexistent",
        ),
        (
            vec!["plugin", "run", "plugins/dist/motion-edge.wasm", "--input", f, "--out", o, "--param", "oops"],
            "expected KEY=VALUE",
        ),
    ];
    for (args, want) in cases {
        let r = ww(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(want), "{args:?}: {}", stderr(&r));
        assert!(!stderr(&r).contains("panicked"));
    }
}
