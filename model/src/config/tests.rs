use std::path::{Path, PathBuf};

use glam::DVec3;

use super::*;

fn shipped_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/booth.toml")
}

fn shipped_text() -> String {
    std::fs::read_to_string(shipped_path()).unwrap()
}

fn load_with(edit: impl Fn(String) -> String) -> Result<Booth, ConfigError> {
    Booth::from_toml(&edit(shipped_text()), Path::new("test-booth.toml"))
}

#[test]
fn shipped_booth_holds_appendix_a_exactly() {
    let booth = Booth::load(&shipped_path()).unwrap();
    let names: Vec<&str> = booth.cameras().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["ceiling", "right", "left"]);
    use crate::camera::tests::{ceiling, left, right};
    for reference in [right(), ceiling(), left()] {
        let cam = booth.camera(&reference.name).unwrap();
        assert_eq!(cam, &reference, "{} differs from appendix A", reference.name);
    }
    // And the projection reference value goes through the loaded camera.
    let p = booth.camera("right").unwrap().project_world_to_pixel(DVec3::new(0.0, 1600.0, 1000.0));
    assert!((p.x - 289.664002).abs() < 1e-6 && (p.y - 243.433615).abs() < 1e-6);
    assert_eq!(booth.file.limits, crate::body::JointLimitsConfig::default());
    // The shipped limits only widen table 8, never narrow it.
    let (shipped, table) = (booth.file.limits, crate::body::JointLimitsConfig::thesis_table_8());
    for (s, t) in [
        (shipped.left_shoulder, table.left_shoulder),
        (shipped.right_shoulder, table.right_shoulder),
        (shipped.left_elbow, table.left_elbow),
        (shipped.right_elbow, table.right_elbow),
    ] {
        assert!(s.y_deg[0] <= t.y_deg[0] && s.y_deg[1] >= t.y_deg[1], "{s:?} narrower than {t:?}");
        assert!(s.z_deg[0] <= t.z_deg[0] && s.z_deg[1] >= t.z_deg[1], "{s:?} narrower than {t:?}");
        assert!(s.max_swing_deg >= t.max_swing_deg);
    }
    assert_eq!(booth.file.body, BodyConfig::default());
    assert_eq!(booth.file.tracker, TrackerConfig::default());
}

#[test]
fn unknown_fields_are_rejected_with_file_and_line() {
    let err = load_with(|t| t.replace("sx = 1.036270", "sx = 1.036270\nfocal = 3.0")).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, ConfigError::Parse { .. }), "{msg}");
    assert!(msg.starts_with("test-booth.toml:"), "{msg}");
    assert!(msg.contains("unknown field `focal`"), "{msg}");
    let ConfigError::Parse { line, .. } = err else { unreachable!() };
    let want = shipped_text().lines().position(|l| l == "sx = 1.036270").unwrap() + 2;
    assert_eq!(line, want);
    let err = load_with(|t| t.replace("[tracker.likelihood]", "[tracker.likelihood]\nbetta = 3.0")).unwrap_err();
    assert!(err.to_string().contains("unknown field `betta`"), "{err}");
}

#[test]
fn a_rotation_that_is_not_orthonormal_is_named() {
    let err =
        load_with(|t| t.replace("[0.066938, -0.997542, 0.020700]", "[0.076938, -0.997542, 0.020700]")).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("camera[1].r_rows (\"right\")"), "{msg}");
    assert!(msg.contains("not orthonormal"), "{msg}");
    // Rounded to 6 decimals as printed passes; a reflection does not.
    let err =
        load_with(|t| t.replace("[0.998810, -0.022650, 0.043186]", "[-0.998810, 0.022650, -0.043186]")).unwrap_err();
    assert!(err.to_string().contains("reflection"), "{err}");
}

#[test]
fn bad_focal_length_empty_image_and_duplicates_are_named() {
    let err = load_with(|t| t.replace("f_px = 380.345847", "f_px = -1.0")).unwrap_err();
    assert!(err.to_string().contains("camera[2].f_px (\"left\"): focal length -1 must be above 0"), "{err}");
    let err = load_with(|t| t.replacen("width_px = 640", "width_px = 0", 1)).unwrap_err();
    assert!(err.to_string().contains("camera[0].width_px (\"ceiling\"): empty image 0x480"), "{err}");
    let err = load_with(|t| t.replace("name = \"left\"", "name = \"right\"")).unwrap_err();
    assert!(err.to_string().contains("camera[2].name: duplicate camera \"right\", also camera[1]"), "{err}");
    let err = load_with(|t| t.replace("name = \"left\"", "name = \"le ft\"")).unwrap_err();
    assert!(err.to_string().contains("camera[2].name"), "{err}");
}

#[test]
fn bad_limits_body_and_tracker_values_are_named() {
    let err = load_with(|t| t.replace("y_deg = [-90.0, 120.0]", "y_deg = [120.0, -90.0]")).unwrap_err();
    assert!(err.to_string().contains("limits.right_shoulder: y_deg range [120, -90]"), "{err}");
    let err = load_with(|t| t.replace("default_height_mm = 1750.0", "default_height_mm = 17.5")).unwrap_err();
    assert!(err.to_string().contains("body.default_height_mm"), "{err}");
    let err = load_with(|t| t.replace("hand = 0.10", "hand = 0.30")).unwrap_err();
    assert!(err.to_string().contains("body.proportions.hand"), "{err}");
    let err = load_with(|t| t.replace("elbow = 500", "elbow = 0")).unwrap_err();
    assert!(err.to_string().contains("tracker.particles.elbow: 0 particles"), "{err}");
    let err = load_with(|t| t.replace("elbow = 500", "elbow = 499")).unwrap_err();
    assert!(err.to_string().contains("499 elbow particles but 500 shoulder particles"), "{err}");
    let err = load_with(|t| t.replace("overlap_weight = 1.0", "overlap_weight = -1.0")).unwrap_err();
    assert!(err.to_string().contains("tracker.likelihood.overlap_weight"), "{err}");
    let err = load_with(|t| t.replace("clearance_weight = 1.0", "clearance_weight = -0.5")).unwrap_err();
    assert!(err.to_string().contains("tracker.likelihood.clearance_weight: -0.5 must be 0 or above"), "{err}");
    let err = load_with(|t| t.replace("share = 0.05", "share = 1.5")).unwrap_err();
    assert!(err.to_string().contains("tracker.proposals.share: 1.5 must be 0 to 1"), "{err}");
    let err = load_with(|t| t.replace("cell_mm = 100.0", "cell_mm = 5.0")).unwrap_err();
    assert!(err.to_string().contains("tracker.proposals.cell_mm: 5 mm"), "{err}");
    let err = load_with(|t| t.replace("probe_below = 1.0", "probe_below = 1.2")).unwrap_err();
    assert!(err.to_string().contains("tracker.proposals.probe_below: 1.2 must be 0 to 1"), "{err}");
    let err = load_with(|t| t.replace("cell_mm = 100.0", "cell_size = 100.0")).unwrap_err();
    assert!(err.to_string().contains("unknown field `cell_size`"), "{err}");
    let err = load_with(|t| t.replace("scheme = \"decomposed\"", "scheme = \"both\"")).unwrap_err();
    assert!(err.to_string().contains("unknown variant `both`"), "{err}");
}

#[test]
fn missing_file_and_no_cameras_give_clear_errors() {
    let err = Booth::load(Path::new("/nonexistent/booth.toml")).unwrap_err();
    assert!(err.to_string().starts_with("cannot read /nonexistent/booth.toml"), "{err}");
    let err = Booth::from_toml("camera = []", Path::new("x.toml")).unwrap_err();
    assert!(err.to_string().contains("x.toml: camera: no [[camera]] entries"), "{err}");
}

#[test]
fn unknown_camera_lists_the_known_ones() {
    let booth = Booth::load(&shipped_path()).unwrap();
    let err = booth.camera("front").unwrap_err();
    assert!(err.to_string().contains("known cameras: ceiling, right, left"), "{err}");
}

#[test]
fn line_column_counts_from_one() {
    assert_eq!(line_column("ab\ncd", 0), (1, 1));
    assert_eq!(line_column("ab\ncd", 4), (2, 2));
}
