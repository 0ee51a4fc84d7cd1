//! `ww camera ...` as a user runs it: outputs, exit codes, error messages.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

use std::process::{Command, Output};

fn ww(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ww"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the ww binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn project_prints_willsons_pixel() {
    let o = ww(&["camera", "project", "--camera", "right", "--point", "0,1600,1000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), "289.664002 243.433615\n");
    let o = ww(&["camera", "project", "--camera", "left", "--point", "-250,900,1300"]);
    assert_eq!(stdout(&o), "233.956004 205.875565\n");
}

#[test]
fn ray_prints_origin_and_unit_direction() {
    let o = ww(&["camera", "ray", "--camera", "ceiling", "--pixel", "0,0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stdout(&o),
        "origin_mm 55.003284 2607.781674 -279.129719\ndirection -0.635262164 -0.769891174 -0.060906183\n"
    );
}

#[test]
fn triangulate_inverts_projection_over_three_cameras() {
    let mut args = vec!["camera", "triangulate"];
    let pixels: Vec<String> = ["right", "ceiling", "left"]
        .iter()
        .map(|cam| {
            let o = ww(&["camera", "project", "--camera", cam, "--point", "300,1200,800"]);
            format!("{cam}:{}", stdout(&o).trim().replace(' ', ","))
        })
        .collect();
    for p in &pixels {
        args.extend(["--pixel", p.as_str()]);
    }
    let o = ww(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let xyz: Vec<f64> = stdout(&o).split_whitespace().map(|v| v.parse().unwrap()).collect();
    assert!(
        (xyz[0] - 300.0).abs() < 1e-3 && (xyz[1] - 1200.0).abs() < 1e-3 && (xyz[2] - 800.0).abs() < 1e-3,
        "{xyz:?}"
    );
}

#[test]
fn check_reports_centres_fov_and_up() {
    let o = ww(&["camera", "check"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("3 cameras, valid"), "{out}");
    assert!(out.contains("centre_mm       -1367.119 1358.063 64.920"), "{out}");
    assert!(out.contains("world up        toward column 0"), "{out}");
    assert!(out.contains("world up        toward column 639"), "{out}");
    assert!(out.contains("world up        toward row 479 (down the image)"), "{out}");
}

#[test]
fn bad_input_exits_2_with_a_message_that_names_the_problem() {
    let cases: [(&[&str], &str); 6] = [
        (&["camera", "project", "--camera", "front", "--point", "0,0,0"], "known cameras: ceiling, right, left"),
        (&["camera", "project", "--camera", "right", "--point", "0,x,0"], "'--point <X,Y,Z>': \"x\" is not a number"),
        (
            &["camera", "ray", "--camera", "right", "--pixel", "1"],
            "'--pixel <U,V>': expected 2 comma-separated numbers",
        ),
        (&["camera", "triangulate", "--pixel", "right:1,2"], "at least two rays"),
        (&["camera", "triangulate", "--pixel", "right1,2", "--pixel", "left:3,4"], "expected NAME:U,V"),
        (&["camera", "check", "--booth", "/nonexistent/booth.toml"], "cannot read /nonexistent/booth.toml"),
    ];
    for (args, want) in cases {
        let o = ww(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = stderr(&o);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_broken_booth_file_is_reported_with_field_and_line() {
    let dir = std::env::temp_dir().join(format!("ww-cli-camera-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/config/booth.toml")).unwrap();
    let bad = dir.join("booth.toml");
    std::fs::write(&bad, text.replace("f_px = 379.473768", "f_px = 0.0")).unwrap();
    let o = ww(&["camera", "check", "--booth", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("camera[1].f_px (\"right\"): focal length 0 must be above 0"), "{}", stderr(&o));
    std::fs::write(&bad, text.replace("sx = 1.036270", "sx = 1.036270\nsy = 1.0")).unwrap();
    let o = ww(&["camera", "check", "--booth", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("booth.toml:") && err.contains("unknown field `sy`"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
