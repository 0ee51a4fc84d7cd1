//! `ww sim render | truth | video` as a user runs them, and their errors.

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
fn render_writes_the_frame_and_empty_leaves_the_person_out() {
    let dir = TempDir::new("sim-render");
    let (a, b) = (dir.0.join("a.png"), dir.0.join("b.png"));
    for (out, extra) in [(&a, None), (&b, Some("--empty"))] {
        let mut args = vec![
            "sim",
            "render",
            "--scenario",
            "config/scenarios/gestures.toml",
            "--camera",
            "left",
            "--frame",
            "40",
            "--out",
        ];
        args.push(out.to_str().unwrap());
        args.extend(extra);
        let o = ww(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let (ia, ib) = (ww_sim::image::read_png(&a).unwrap(), ww_sim::image::read_png(&b).unwrap());
    assert_eq!((ia.width, ia.height, ia.channels), (640, 480, 3));
    let differing = ia.data.chunks(3).zip(ib.data.chunks(3)).filter(|(x, y)| x != y).count();
    // The person (and their shadow) cover a few per cent of the frame.
    assert!(differing > 10_000 && differing < 150_000, "{differing} pixels differ");
}

#[test]
fn truth_prints_json_joints_in_mm() {
    let o = ww(&["sim", "truth", "--scenario", "config/scenarios/tall-long-arms.toml", "--frame", "0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["frame"], 0);
    assert!((v["segments"]["forearm_mm"].as_f64().unwrap() - 336.4).abs() < 1e-9);
    assert!((v["segments"]["height_mm"].as_f64().unwrap() - 1950.0).abs() < 1e-9);
    let head_y = v["joints_mm"]["head"][1].as_f64().unwrap();
    assert!((head_y - (1950.0 - 1950.0 / 16.0)).abs() < 1.0, "{head_y}");
}

#[test]
fn video_writes_one_png_per_frame() {
    let dir = TempDir::new("sim-video");
    let scenario = dir.0.join("short.toml");
    std::fs::write(
        &scenario,
        "name = \"short\"\nseed = 1\nduration_s = 0.2\n[subject]\nheight_mm = 1700.0\n[motion]\nkind = \"script\"\nsteps = [{ action = \"wave\", seconds = 1.0 }]\n",
    )
    .unwrap();
    let out = dir.0.join("frames");
    let o = ww(&[
        "sim",
        "video",
        "--scenario",
        scenario.to_str().unwrap(),
        "--camera",
        "right",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "frame_00000.png",
            "frame_00001.png",
            "frame_00002.png",
            "frame_00003.png",
            "frame_00004.png",
            "frame_00005.png"
        ]
    );
}

fn write_scenario(dir: &TempDir, name: &str, motion: &str) -> String {
    let p = dir.0.join(name);
    std::fs::write(
        &p,
        format!("name = \"x\"\nseed = 1\nduration_s = 1.0\n[subject]\nheight_mm = 1700.0\n[motion]\n{motion}\n"),
    )
    .unwrap();
    p.to_str().unwrap().to_owned()
}

#[test]
fn bad_input_gets_a_clear_error_and_exit_code_2() {
    let dir = TempDir::new("sim-errors");
    let header: String = {
        let mut h = vec!["t_s".to_owned()];
        for j in [
            "head",
            "neck",
            "left_shoulder",
            "left_elbow",
            "left_wrist",
            "right_shoulder",
            "right_elbow",
            "right_wrist",
        ] {
            for a in ["x", "y", "z"] {
                h.push(format!("{j}_{a}"));
            }
        }
        h.join(",")
    };
    let row = |t: &str| {
        std::iter::once(t.to_owned()).chain((0..24).map(|i| (i * 10).to_string())).collect::<Vec<_>>().join(",")
    };
    std::fs::write(
        dir.0.join("bad.csv"),
        format!("{header}\n{}\n{}\n", row("0.0"), row("0.1").replacen(",10,", ",ten,", 1)),
    )
    .unwrap();
    std::fs::write(dir.0.join("tiny.bvh"), "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n").unwrap();
    let missing_bvh = write_scenario(&dir, "missing.toml", "kind = \"bvh\"\npath = \"nope.bvh\"\njoint_map = \"cmu\"");
    let bad_csv = write_scenario(&dir, "badcsv.toml", "kind = \"csv\"\npath = \"bad.csv\"");
    let no_joint = write_scenario(&dir, "nojoint.toml", "kind = \"bvh\"\npath = \"tiny.bvh\"\njoint_map = \"cmu\"");
    let partial_map =
        write_scenario(&dir, "partial.toml", "kind = \"bvh\"\npath = \"tiny.bvh\"\njoint_map = { hips = \"Hips\" }");
    let bad_action =
        write_scenario(&dir, "action.toml", "kind = \"script\"\nsteps = [{ action = \"juggle\", seconds = 1.0 }]");
    let cases: Vec<(Vec<&str>, String)> = vec![
        (
            vec!["sim", "truth", "--scenario", "/nonexistent/s.toml", "--frame", "0"],
            "cannot read /nonexistent/s.toml".into(),
        ),
        (vec!["sim", "truth", "--scenario", &missing_bvh, "--frame", "0"], "cannot read BVH clip".into()),
        (
            vec!["sim", "truth", "--scenario", "gesturez", "--frame", "0"],
            "gesturez is neither a file nor a shipped scenario (clay, gestures, ".into(),
        ),
        (
            vec!["sim", "truth", "--scenario", &bad_csv, "--frame", "0"],
            "bad.csv:3: column head_y is \"ten\", not a number".into(),
        ),
        (
            vec!["sim", "truth", "--scenario", &no_joint, "--frame", "0"],
            "joint \"neck\" maps to \"Neck\", which the clip does not have".into(),
        ),
        (
            vec!["sim", "truth", "--scenario", &partial_map, "--frame", "0"],
            "joint \"neck\" is missing from the map".into(),
        ),
        (vec!["sim", "truth", "--scenario", &bad_action, "--frame", "0"], "unknown variant `juggle`".into()),
        (
            vec!["sim", "truth", "--scenario", "config/scenarios/gestures.toml", "--frame", "999999"],
            "--frame 999999 is past the end".into(),
        ),
        (
            vec![
                "sim",
                "render",
                "--scenario",
                "config/scenarios/gestures.toml",
                "--camera",
                "top",
                "--frame",
                "0",
                "--out",
                "/tmp/x.png",
            ],
            "known cameras: ceiling, right, left".into(),
        ),
    ];
    for (args, want) in cases {
        let o = ww(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(&want), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
}

#[test]
fn a_closed_stdout_ends_truth_quietly_instead_of_panicking() {
    // `ww sim truth ... | head`: the reader is gone before anything is written (its end of the
    // pipe is closed before the child starts), so the first write fails with a broken pipe.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(env!("CARGO_BIN_EXE_ww"))
        .args(["sim", "truth", "--scenario", "gestures", "--frame", "3"])
        .current_dir(support::root())
        .stdout(writer)
        .output()
        .expect("ww runs");
    assert!(o.status.success(), "status {:?}: {}", o.status, stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
}
