//! Reference values from DESIGN.md section 3 and ../shared/notes/tsai-camera-model.md (Willson's C
//! code and a faithful Python port agree bit for bit on them).

use glam::{DVec2, DVec3};

use super::*;

pub(crate) fn right() -> TsaiCamera {
    TsaiCamera::new(
        "right",
        640,
        480,
        379.473768,
        2.736282e-6,
        1.036270,
        DVec2::new(320.343403, 262.032805),
        DVec3::new(1444.893629, 743.974924, 1037.472235),
        [[0.066938, -0.997542, 0.020700], [0.520781, 0.017234, -0.853517], [0.851062, 0.067913, 0.520654]],
    )
}

pub(crate) fn ceiling() -> TsaiCamera {
    TsaiCamera::new(
        "ceiling",
        640,
        480,
        444.273376,
        2.187971e-6,
        1.037047,
        DVec2::new(333.459571, 240.954616),
        DVec3::new(16.182921, -1218.654973, 2322.946311),
        [[0.998810, -0.022650, 0.043186], [-0.023280, 0.556689, 0.830395], [-0.042849, -0.830412, 0.555499]],
    )
}

pub(crate) fn left() -> TsaiCamera {
    TsaiCamera::new(
        "left",
        640,
        480,
        380.345847,
        3.203158e-6,
        1.044189,
        DVec2::new(329.840409, 229.709931),
        DVec3::new(-1350.195260, 824.911723, 1043.953462),
        [[0.016975, 0.999301, -0.033304], [-0.558968, -0.018133, -0.828991], [-0.829015, 0.032688, 0.558270]],
    )
}

fn assert_px(got: DVec2, want: (f64, f64), what: &str) {
    let err = (got - DVec2::new(want.0, want.1)).abs().max_element();
    assert!(err < 1e-6, "{what}: got ({:.9}, {:.9}), want ({}, {}), error {err:e}", got.x, got.y, want.0, want.1);
}

#[test]
fn world_to_pixel_matches_willson_for_every_reference_point() {
    type Row = ((f64, f64, f64), [(f64, f64); 3]);
    #[rustfmt::skip]
    let table: [Row; 8] = [
        ((0.0, 1600.0, 1000.0), [(289.664002, 243.433615), (340.058985, 379.195939), (381.135056, 222.162366)]),
        ((300.0, 1200.0, 800.0), [(381.806344, 311.668944), (416.853321, 267.503777), (276.787144, 221.546038)]),
        ((-300.0, 1200.0, 800.0), [(394.268182, 240.311691), (262.992866, 270.653404), (289.752017, 294.333615)]),
        ((0.0, 1000.0, 1000.0), [(430.041366, 241.155637), (341.694937, 277.380616), (238.739532, 224.665861)]),
        ((0.0, 0.0, 1000.0), [(620.757663, 240.364995), (342.887709, 181.499266), (50.760875, 228.921882)]),
        ((150.0, 1700.0, 1100.0), [(274.350696, 244.232423), (383.097903, 415.359678), (406.567597, 182.600486)]),
        ((-250.0, 900.0, 1300.0), [(450.734816, 153.590753), (294.524031, 310.761012), (233.956004, 205.875565)]),
        ((0.0, 0.0, 0.0), [(696.471519, 448.922474), (336.381445, 28.783219), (-16.382632, 432.285818)]),
    ];
    let cams = [right(), ceiling(), left()];
    for (p, want) in table {
        let p = DVec3::new(p.0, p.1, p.2);
        for (cam, w) in cams.iter().zip(want) {
            assert_px(cam.project_world_to_pixel(p), w, &format!("{} {p}", cam.name));
        }
    }
}

#[test]
fn intermediate_values_of_the_head_point() {
    let head = DVec3::new(0.0, 1600.0, 1000.0);
    #[rustfmt::skip]
    let table = [
        (right(), (-130.473571, -81.967676, 1666.787035), (-29.704633, -18.661402), (-29.605606, -18.599190)),
        (ceiling(), (23.128921, 502.442427, 1549.786111), (6.630311, 144.033936), (6.363660, 138.241323)),
        (left(), (215.382340, -33.092077, 1654.524262), (49.512588, -7.607283), (49.123910, -7.547565)),
    ];
    for (cam, pc, u, d) in table {
        let got_pc = cam.camera_from_world(head);
        assert!((got_pc - DVec3::new(pc.0, pc.1, pc.2)).abs().max_element() < 1e-6, "{} pc {got_pc}", cam.name);
        let got_u = DVec2::new(cam.f_px * got_pc.x / got_pc.z, cam.f_px * got_pc.y / got_pc.z);
        assert_px(got_u, u, "undistorted sensor");
        assert_px(cam.distort_sensor(got_u), d, "distorted sensor");
    }
}

#[test]
fn distortion_solver_branches() {
    let k = 2.736282e-6;
    #[rustfmt::skip]
    let table = [
        (k, (-130.5, -82.0), (-123.338877149, -77.500290622)),
        (k, (100.0, 0.0), (97.466467218, 0.0)),
        (k, (600.0, -400.0), (381.149459943, -254.099639962)),
        (k, (0.001, 0.002), (0.001000000, 0.002000000)),
        (-k, (100.0, 50.0), (103.828420256, 51.914210128)),     // three real roots
        (-k, (200.0, 0.0), (235.938096032, 0.0)),
        (-k, (300.0, 100.0), (331.116025613, 110.372008538)),   // beyond the fold: clamped
        (0.0, (12.5, -7.0), (12.5, -7.0)),                      // no distortion
    ];
    for (kappa, u, d) in table {
        let got = distort_sensor(kappa, DVec2::new(u.0, u.1));
        let err = (got - DVec2::new(d.0, d.1)).abs().max_element();
        assert!(err < 1e-8, "kappa {kappa} {u:?}: got {got}, want {d:?}");
    }
    // The clamp puts the radius exactly at the fold-back radius.
    let got = distort_sensor(-k, DVec2::new(300.0, 100.0));
    assert!((got.length() - (1.0 / (3.0 * k)).sqrt()).abs() < 1e-9);
    assert_eq!(distort_sensor(k, DVec2::ZERO), DVec2::ZERO);
}

#[test]
fn distortion_round_trips_closed_form_undistortion() {
    let cam = left();
    for i in 0..50 {
        let u = DVec2::new(-400.0 + 16.0 * f64::from(i), 300.0 - 11.0 * f64::from(i));
        let back = cam.undistort_sensor(cam.distort_sensor(u));
        assert!((back - u).length() < 1e-9, "{u} -> {back}");
    }
}

#[test]
fn camera_centres_and_rays_match_willson() {
    #[rustfmt::skip]
    let table = [
        (right(), (-1367.119117, 1358.063369, 64.919770), [
            ((320.0, 240.0), (0.819342319, 0.067668872, 0.569297012)),
            ((0.0, 0.0), (0.136117892, 0.666651037, 0.732835803)),
            ((639.0, 479.0), (0.787435600, -0.611403069, -0.078303659))]),
        (ceiling(), (55.003284, 2607.781674, -279.129719), [
            ((320.0, 240.0), (-0.071958169, -0.830590378, 0.552215217)),
            ((0.0, 0.0), (-0.635262164, -0.769891174, -0.060906183)),
            ((639.0, 479.0), (0.540124991, -0.305163469, 0.784308773))]),
        (left(), (1349.472845, 1330.085028, 56.069552), [
            ((320.0, 240.0), (-0.843999892, 0.007416614, 0.536292062)),
            ((0.0, 0.0), (-0.190209453, -0.649519489, 0.736169001)),
            ((639.0, 479.0), (-0.747698652, 0.645163376, -0.157197150))]),
    ];
    for (cam, o, rays) in table {
        let centre = cam.centre_in_world_mm();
        assert!((centre - DVec3::new(o.0, o.1, o.2)).abs().max_element() < 1e-5, "{} centre {centre}", cam.name);
        for (px, d) in rays {
            let ray = cam.ray_through_pixel(DVec2::new(px.0, px.1));
            assert!(
                (ray.direction - DVec3::new(d.0, d.1, d.2)).abs().max_element() < 1e-8,
                "{} {px:?} {}",
                cam.name,
                ray.direction
            );
            assert!((ray.origin - centre).length() < 1e-9);
        }
    }
}

#[test]
fn printed_camera_locations_agree_within_2e3_mm() {
    // Appendix A prints the camera locations; -R^-1 T reproduces them to 2e-3 mm.
    let printed = [
        (right(), DVec3::new(-1367.119028, 1358.063220, 64.921325)),
        (ceiling(), DVec3::new(55.002249, 2607.781380, -279.127965)),
        (left(), DVec3::new(1349.472737, 1330.084560, 56.069743)),
    ];
    for (cam, o) in printed {
        assert!((cam.centre_in_world_mm() - o).length() < 2.5e-3, "{}", cam.name);
    }
}

#[test]
fn ray_through_projection_passes_through_the_point() {
    for cam in [right(), ceiling(), left()] {
        for p in [DVec3::new(0.0, 1600.0, 1000.0), DVec3::new(-250.0, 900.0, 1300.0)] {
            let ray = cam.ray_through_pixel(cam.project_world_to_pixel(p));
            assert!(ray.distance_to(p) < 1e-6, "{} {p}: {}", cam.name, ray.distance_to(p));
        }
    }
}

#[test]
fn three_view_triangulation_recovers_points() {
    let cams = [right(), ceiling(), left()];
    for p in [DVec3::new(0.0, 1600.0, 1000.0), DVec3::new(300.0, 1200.0, 800.0), DVec3::new(-250.0, 900.0, 1300.0)] {
        let rays: Vec<Ray> = cams.iter().map(|c| c.ray_through_pixel(c.project_world_to_pixel(p))).collect();
        let got = triangulate(&rays).unwrap();
        assert!((got - p).length() < 1e-6, "{p}: {got}");
        // Two views: the least-squares point is the thesis's midpoint.
        let two = triangulate(&rays[..2]).unwrap();
        let mid = midpoint(&rays[0], &rays[1]).unwrap();
        assert!((two - mid).length() < 1e-6, "{two} vs {mid}");
    }
}

#[test]
fn triangulation_of_skew_rays_is_the_common_perpendicular_midpoint() {
    let a = Ray::new(DVec3::new(0.0, 0.0, 0.0), DVec3::X);
    let b = Ray::new(DVec3::new(0.0, 10.0, 4.0), DVec3::Z);
    let p = triangulate(&[a, b]).unwrap();
    assert!((p - DVec3::new(0.0, 5.0, 0.0)).length() < 1e-12, "{p}");
}

#[test]
fn triangulation_rejects_degenerate_input() {
    let a = Ray::new(DVec3::ZERO, DVec3::X);
    assert_eq!(triangulate(&[a]), Err(TriangulateError::TooFewRays { count: 1 }));
    let b = Ray::new(DVec3::new(0.0, 1.0, 0.0), DVec3::X);
    assert!(matches!(triangulate(&[a, b]), Err(TriangulateError::Degenerate { .. })));
}

#[test]
fn pinhole_projection_equals_undistorted_tsai() {
    for cam in [right(), ceiling(), left()] {
        let view = PinholeCamera::of(&cam, UndistortedView { width_px: 800, height_px: 600, focal_scale: 0.9 });
        for p in [DVec3::new(0.0, 1600.0, 1000.0), DVec3::new(300.0, 1200.0, 800.0)] {
            let und = view.project_world_to_pixel(p);
            // Mapping the undistorted pixel back to the distorted image gives Willson's pixel.
            let dist = cam.distorted_pixel_from_undistorted(&view, und);
            assert!((dist - cam.project_world_to_pixel(p)).length() < 1e-9);
            assert!((cam.undistorted_pixel_from_distorted(&view, dist) - und).length() < 1e-9);
            let ray = view.ray_through_pixel(und);
            assert!(ray.distance_to(p) < 1e-6);
        }
        let k = view.k();
        assert!((k * view.k_inverse()).abs_diff_eq(glam::DMat3::IDENTITY, 1e-12));
        assert_eq!(k.col(0).x, 0.9 * cam.f_px * cam.sx);
        assert_eq!(k.col(2).x, cam.cx_px + 80.0);
    }
}

#[test]
fn remap_moves_a_dot_to_its_undistorted_position() {
    let cam = right();
    let view = PinholeCamera::of(&cam, UndistortedView { width_px: 640, height_px: 480, focal_scale: 1.0 });
    let table = RemapTable::new(&cam, &view);
    // A bright 5x5 square around a distorted pixel far from the centre.
    let (sx, sy) = (80usize, 420usize);
    let mut src = vec![0u8; 640 * 480];
    for y in sy - 2..=sy + 2 {
        for x in sx - 2..=sx + 2 {
            src[y * 640 + x] = 255;
        }
    }
    let mut dst = vec![0u8; 640 * 480];
    table.remap(&src, 1, &mut dst).unwrap();
    let want = cam.undistorted_pixel_from_distorted(&view, DVec2::new(sx as f64, sy as f64));
    // Centroid of the remapped blob.
    let (mut sum, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for (i, &v) in dst.iter().enumerate() {
        let v = f64::from(v);
        sum += v;
        cx += v * (i % 640) as f64;
        cy += v * (i / 640) as f64;
    }
    let got = DVec2::new(cx / sum, cy / sum);
    assert!((got - want).length() < 0.6, "centroid {got}, expected {want}");
    assert!(want.distance(DVec2::new(sx as f64, sy as f64)) > 10.0, "the test point must move");
}

#[test]
fn remap_checks_buffer_sizes_and_zeroes_uncovered_pixels() {
    let cam = ceiling();
    let view = PinholeCamera::of(&cam, UndistortedView { width_px: 900, height_px: 700, focal_scale: 1.0 });
    let table = RemapTable::new(&cam, &view);
    let src = vec![200u8; 640 * 480 * 3];
    let mut dst = vec![7u8; 900 * 700 * 3];
    table.remap(&src, 3, &mut dst).unwrap();
    assert_eq!(&dst[..3], &[0, 0, 0], "the corner of a large view has no source");
    assert!(!table.is_covered(0));
    let centre = (350 * 900 + 450) * 3;
    assert_eq!(&dst[centre..centre + 3], &[200, 200, 200]);
    assert!(matches!(table.remap(&src[1..], 3, &mut dst), Err(RemapError::SourceSize { .. })));
    assert!(matches!(table.remap(&src, 3, &mut dst[1..]), Err(RemapError::DestinationSize { .. })));
    assert!(matches!(table.remap(&src, 5, &mut dst), Err(RemapError::Channels { channels: 5 })));
}

#[test]
fn remap_fixed_equals_the_reference() {
    // A view larger than the camera's, so some pixels have no source.
    let cam = ceiling();
    let view = PinholeCamera::of(&cam, UndistortedView { width_px: 700, height_px: 500, focal_scale: 0.8 });
    let table = RemapTable::new(&cam, &view);
    assert!(!table.is_covered(0) && table.is_covered(250 * 700 + 350));
    let mut rng = crate::rng::Rng::new(4);
    for channels in [1usize, 3] {
        let src: Vec<u8> = (0..640 * 480 * channels).map(|_| rng.below(256) as u8).collect();
        let (mut fast, mut reference) = (vec![1u8; 700 * 500 * channels], vec![2u8; 700 * 500 * channels]);
        table.remap(&src, channels, &mut fast).unwrap();
        table.remap_reference(&src, channels, &mut reference);
        assert_eq!(fast, reference, "{channels} channels");
    }
}

#[test]
fn the_shipped_working_views_have_image_behind_every_pixel() {
    // A pixel of the pinhole view with no camera pixel behind it is black: a part reaching
    // there would be scored against nothing (config/booth.toml, `[undistorted]`).
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let booth = crate::config::Booth::load(&root.join("config/booth.toml")).expect("the shipped booth");
    for cam in booth.cameras() {
        let table = RemapTable::new(cam, &booth.pinhole(cam));
        let (w, h) = table.output_size();
        let uncovered = (0..(w * h) as usize).filter(|&i| !table.is_covered(i)).count();
        assert_eq!(uncovered, 0, "{}: {uncovered} of {} pixels have no image behind them", cam.name, w * h);
    }
}
