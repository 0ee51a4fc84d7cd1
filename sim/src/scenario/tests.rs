use std::path::Path;

use super::*;

fn scenarios_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/scenarios")
}

const MINIMAL: &str = r#"
name = "t"
seed = 1
duration_s = 2.0
[subject]
height_mm = 1750.0
[motion]
kind = "script"
steps = [{ action = "still", seconds = 2.0 }]
"#;

fn parse(text: &str) -> Result<Scenario, ConfigError> {
    Scenario::from_toml(text, Path::new("s.toml"))
}

#[test]
fn every_shipped_scenario_parses() {
    let mut names = Vec::new();
    for dir in [scenarios_dir(), scenarios_dir().join("examples")] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
                names.push(s.file.name.clone());
            }
        }
    }
    names.sort();
    for want in ["gestures", "clay", "tai-chi", "still-arm", "tall-long-arms", "walk-and-wave", "mocap-punch"] {
        assert!(names.iter().any(|n| n == want), "{want} missing from {names:?}");
    }
}

#[test]
fn defaults_apply() {
    let s = parse(MINIMAL).unwrap();
    assert_eq!(s.file.fps, 30.0);
    assert_eq!(s.file.subject.position_mm, [0.0, 0.0, 1000.0]);
    assert_eq!(s.file.render, RenderSpec::default());
    assert_eq!(s.frame_count(), 60);
    assert!((s.time_of(15) - 0.5).abs() < 1e-12);
}

#[test]
fn unknown_fields_and_actions_name_the_line() {
    let e =
        parse(&MINIMAL.replace("height_mm = 1750.0", "height_mm = 1750.0\nweight_kg = 80")).unwrap_err().to_string();
    assert!(e.starts_with("s.toml:7:") && e.contains("unknown field `weight_kg`"), "{e}");
    let e = parse(&MINIMAL.replace("\"still\"", "\"jump\"")).unwrap_err().to_string();
    // Internally tagged tables report the enclosing [motion] table's line.
    assert!(e.starts_with("s.toml:7:") && e.contains("unknown variant `jump`, expected one of `still`"), "{e}");
    let e = parse(&MINIMAL.replace("seconds = 2.0 }", "seconds = 2.0, arm = \"left\" }")).unwrap_err().to_string();
    assert!(e.contains("unknown field `arm`"), "{e}");
    let e = parse(&MINIMAL.replace("kind = \"script\"", "kind = \"video\"")).unwrap_err().to_string();
    assert!(e.contains("unknown variant `video`"), "{e}");
    let e = parse(&MINIMAL.replace("[motion]", "[render]\nnoise = 3\n[motion]")).unwrap_err().to_string();
    assert!(e.contains("unknown field `noise`"), "{e}");
}

#[test]
fn bad_values_name_the_field() {
    let cases = [
        (MINIMAL.replace("height_mm = 1750.0", "height_mm = 175.0"), "s.toml: subject.height_mm: 175 mm"),
        (MINIMAL.replace("duration_s = 2.0", "duration_s = 0.0"), "s.toml: duration_s:"),
        (MINIMAL.replace("seconds = 2.0 }", "seconds = -1.0 }"), "s.toml: motion.steps[0].seconds:"),
        (
            MINIMAL.replace("height_mm = 1750.0", "height_mm = 1750.0\nposition_mm = [0.0, 0.0, 5000.0]"),
            "subject.position_mm",
        ),
        (MINIMAL.replace("height_mm = 1750.0", "height_mm = 1750.0\nforearm_mm = 0.0"), "subject.forearm_mm"),
        (MINIMAL.replace("[motion]", "[render]\nflicker = 2.0\n[motion]"), "render.flicker"),
        (
            MINIMAL.replace(
                r#"{ action = "still", seconds = 2.0 }"#,
                r#"{ action = "walk", seconds = 2.0, to_mm = [9000.0, 0.0, 1000.0] }"#,
            ),
            "motion.steps[0].to_mm",
        ),
    ];
    for (text, want) in cases {
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains(want), "{want}: {e}");
    }
}

#[test]
fn keyframes_must_be_in_time_order() {
    let text = MINIMAL.replace(
        "kind = \"script\"\nsteps = [{ action = \"still\", seconds = 2.0 }]",
        "kind = \"keyframes\"\nframes = [\n{ t_s = 1.0, left_elbow_mm = [0,0,0], left_palm_mm = [0,0,0], right_elbow_mm = [0,0,0], right_palm_mm = [0,0,0] },\n{ t_s = 0.5, left_elbow_mm = [0,0,0], left_palm_mm = [0,0,0], right_elbow_mm = [0,0,0], right_palm_mm = [0,0,0] }]",
    );
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("motion.frames[1].t_s: 0.5 must be after the previous keyframe's 1"), "{e}");
}

#[test]
fn relative_paths_resolve_against_the_scenario_folder() {
    let s = Scenario::load(&scenarios_dir().join("mocap-punch.toml")).unwrap();
    let MotionSpec::Bvh { path, .. } = &s.file.motion else { panic!("mocap-punch is a BVH scenario") };
    assert!(s.resolve(path).exists(), "{}", s.resolve(path).display());
}
