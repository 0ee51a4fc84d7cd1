use glam::{DMat4, DQuat, DVec2, DVec3};

use super::*;
use crate::camera::{PinholeCamera, TsaiCamera, UndistortedView};
use crate::rng::Rng;

fn cameras() -> Vec<TsaiCamera> {
    use crate::camera::tests::{ceiling, left, right};
    vec![right(), ceiling(), left()]
}

fn random_ellipsoid(rng: &mut Rng) -> Ellipsoid {
    Ellipsoid {
        centre_mm: DVec3::new(rng.range(-400.0, 400.0), rng.range(800.0, 1900.0), rng.range(700.0, 1300.0)),
        semi_axes_mm: DVec3::new(rng.range(30.0, 250.0), rng.range(30.0, 250.0), rng.range(30.0, 250.0)),
        rotation: rng.rotation(),
    }
}

#[test]
fn ellipsoid_quadric_is_zero_on_the_surface_and_negative_inside() {
    let mut rng = Rng::new(11);
    for _ in 0..50 {
        let e = random_ellipsoid(&mut rng);
        let q = e.quadric();
        assert!(q.value_at(e.centre_mm) < 0.0);
        let dir = DVec3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
        let surface = e.centre_mm + e.rotation * (dir * e.semi_axes_mm);
        assert!(q.value_at(surface).abs() < 1e-9, "{}", q.value_at(surface));
        assert!(q.value_at(e.centre_mm + e.rotation * (dir * e.semi_axes_mm * 1.01)) > 0.0);
        assert!(e.contains(e.centre_mm + e.rotation * (dir * e.semi_axes_mm * 0.99)));
    }
}

#[test]
fn transform_by_eq_18_moves_the_quadric_with_its_points() {
    let mut rng = Rng::new(12);
    for _ in 0..20 {
        let e = random_ellipsoid(&mut rng);
        let rot = rng.rotation();
        let shift = DVec3::new(rng.range(-500.0, 500.0), rng.range(-500.0, 500.0), rng.range(-500.0, 500.0));
        let t = DMat4::from_rotation_translation(rot, shift);
        let moved = e.quadric().transformed(t);
        let direct = Ellipsoid {
            centre_mm: rot * e.centre_mm + shift,
            semi_axes_mm: e.semi_axes_mm,
            rotation: rot * e.rotation,
        }
        .quadric();
        assert!((moved.0 - direct.0).abs().to_cols_array().iter().all(|&d| d < 1e-9));
    }
}

#[test]
fn z_extent_of_a_sphere_is_its_depth_range() {
    let s = Ellipsoid {
        centre_mm: DVec3::new(5.0, -3.0, 1000.0),
        semi_axes_mm: DVec3::splat(100.0),
        rotation: DQuat::IDENTITY,
    };
    let (lo, hi) = s.quadric().z_extent().unwrap();
    assert!((lo - 900.0).abs() < 1e-6 && (hi - 1100.0).abs() < 1e-6, "{lo} {hi}");
}

/// Whether the ray-test result differs anywhere within one pixel of `(col, row)`.
fn near_outline(hit: &dyn Fn(i32, i32) -> bool, col: i32, row: i32) -> bool {
    let centre = hit(col, row);
    (-1..=1).any(|dy| (-1..=1).any(|dx| hit(col + dx, row + dy) != centre))
}

#[test]
fn conic_inside_set_equals_ray_ellipsoid_hits_except_at_the_outline() {
    let mut rng = Rng::new(2024);
    let view = UndistortedView { width_px: 640, height_px: 480, focal_scale: 0.8 };
    let mut tested = 0;
    for cam in cameras() {
        let pinhole = PinholeCamera::of(&cam, view);
        for _ in 0..40 {
            let e = random_ellipsoid(&mut rng);
            let conic = e.quadric().outline_conic(&pinhole).expect("ellipsoids in the booth are in view");
            assert!(conic.is_ellipse());
            let hit = |c: i32, r: i32| e.is_hit_by(&pinhole.ray_through_pixel(DVec2::new(f64::from(c), f64::from(r))));
            let (v1, v2) = conic.row_extent().unwrap();
            let (u1, u2) = conic.column_extent().unwrap();
            let mut inside = 0;
            for row in (v1.floor() as i32 - 2).max(0)..=(v2.ceil() as i32 + 2).min(479) {
                for col in (u1.floor() as i32 - 2).max(0)..=(u2.ceil() as i32 + 2).min(639) {
                    let by_conic = conic.is_inside(col, row);
                    inside += usize::from(by_conic);
                    if by_conic != hit(col, row) {
                        assert!(
                            near_outline(&hit, col, row),
                            "{} pixel ({col},{row}) disagrees away from the outline",
                            cam.name
                        );
                    }
                }
            }
            tested += inside;
        }
    }
    assert!(tested > 100_000, "the random ellipsoids must cover many pixels, covered {tested}");
}

#[test]
fn row_and_column_spans_hold_exactly_the_per_pixel_inside_set() {
    let mut rng = Rng::new(77);
    let view = UndistortedView { width_px: 640, height_px: 480, focal_scale: 0.8 };
    for cam in cameras() {
        let pinhole = PinholeCamera::of(&cam, view);
        for _ in 0..30 {
            let e = random_ellipsoid(&mut rng);
            let conic = e.quadric().outline_conic(&pinhole).unwrap();
            let mut by_rows = std::collections::BTreeSet::new();
            for span in conic.row_spans(480) {
                assert!(!conic.is_inside(span.first_col - 1, span.row), "left of the span must be outside");
                assert!(!conic.is_inside(span.last_col + 1, span.row), "right of the span must be outside");
                for col in span.first_col.max(0)..=span.last_col.min(639) {
                    by_rows.insert((col, span.row));
                }
            }
            let mut by_cols = std::collections::BTreeSet::new();
            for span in conic.column_spans(640) {
                assert!(!conic.is_inside(span.col, span.first_row - 1));
                assert!(!conic.is_inside(span.col, span.last_row + 1));
                for row in span.first_row.max(0)..=span.last_row.min(479) {
                    by_cols.insert((span.col, row));
                }
            }
            let mut reference = std::collections::BTreeSet::new();
            for row in 0..480 {
                for col in 0..640 {
                    if conic.is_inside(col, row) {
                        reference.insert((col, row));
                    }
                }
            }
            assert_eq!(by_rows, reference, "{}: row spans", cam.name);
            let fast = bulk_spans(&conic, 480, &mut Vec::new());
            assert_eq!(fast, conic.row_spans(480).collect::<Vec<_>>(), "{}: fast row spans", cam.name);
            assert_eq!(by_cols, reference, "{}: column spans", cam.name);
        }
    }
}

#[test]
fn parts_behind_the_camera_or_around_it_are_rejected() {
    let cams = cameras();
    let pinhole = PinholeCamera::of(&cams[0], UndistortedView::default());
    let centre = cams[0].centre_in_world_mm();
    let around = Ellipsoid { centre_mm: centre, semi_axes_mm: DVec3::splat(100.0), rotation: DQuat::IDENTITY };
    assert_eq!(around.quadric().outline_conic(&pinhole), Err(ProjectError::CameraInside));
    // Behind: mirror a point in front through the camera centre.
    let front = DVec3::new(0.0, 1400.0, 1000.0);
    let behind =
        Ellipsoid { centre_mm: centre * 2.0 - front, semi_axes_mm: DVec3::splat(100.0), rotation: DQuat::IDENTITY };
    assert!(matches!(behind.quadric().outline_conic(&pinhole), Err(ProjectError::BehindCamera { .. })));
    // Straddling the camera plane.
    let axis = (front - centre).normalize();
    let side = axis.cross(DVec3::Y).normalize();
    let straddle = Ellipsoid {
        centre_mm: centre + axis * 100.0 + side * 400.0,
        semi_axes_mm: DVec3::splat(200.0),
        rotation: DQuat::IDENTITY,
    };
    assert!(matches!(straddle.quadric().outline_conic(&pinhole), Err(ProjectError::BehindCamera { .. })));
}

#[test]
fn conic_centre_is_near_the_projected_centre_of_a_sphere() {
    let cams = cameras();
    for cam in &cams {
        let pinhole = PinholeCamera::of(cam, UndistortedView::default());
        let p = DVec3::new(0.0, 1500.0, 1000.0);
        let s = Ellipsoid { centre_mm: p, semi_axes_mm: DVec3::splat(5.0), rotation: DQuat::IDENTITY };
        let (u, v) = s.quadric().outline_conic(&pinhole).unwrap().centre().unwrap();
        let want = pinhole.project_world_to_pixel(p);
        assert!((DVec2::new(u, v) - want).length() < 0.05, "{}: {u},{v} vs {want}", cam.name);
    }
}

/// [`Conic::row_spans_into`]'s non-empty rows as spans (`spans` is its buffer).
fn bulk_spans(conic: &Conic, height: u32, spans: &mut Vec<(i32, i32)>) -> Vec<RowSpan> {
    let top = conic.row_spans_into(height, spans);
    (top..)
        .zip(spans.iter())
        .filter(|(_, s)| s.0 <= s.1)
        .map(|(row, &(first_col, last_col))| RowSpan { row, first_col, last_col })
        .collect()
}

#[test]
fn bulk_row_spans_are_the_checked_row_spans() {
    // Small, large and far parts at both working sizes, thousands of them: the bulk sweep must
    // give exactly the per-pixel checked spans, row for row.
    let mut rng = Rng::new(5);
    let mut spans = Vec::new();
    let (mut rows, mut disagreeing) = (0usize, 0usize);
    for (width, height, focal_scale) in [(320, 240, 0.46), (640, 480, 0.8)] {
        let view = UndistortedView { width_px: width, height_px: height, focal_scale };
        for cam in cameras() {
            let pinhole = PinholeCamera::of(&cam, view);
            for i in 0..1500 {
                let mut e = random_ellipsoid(&mut rng);
                if i % 3 == 0 {
                    e.semi_axes_mm = DVec3::new(rng.range(8.0, 40.0), rng.range(8.0, 40.0), rng.range(8.0, 40.0));
                }
                if i % 5 == 0 {
                    e.centre_mm += DVec3::new(rng.range(-1500.0, 1500.0), rng.range(-800.0, 800.0), 0.0);
                }
                let Ok(conic) = e.quadric().outline_conic(&pinhole) else { continue };
                let got = bulk_spans(&conic, height, &mut spans);
                let want: Vec<RowSpan> = conic.row_spans(height).collect();
                assert_eq!(got, want, "{}: {e:?}", cam.name);
                assert!(spans.first().is_none_or(|s| s.0 <= s.1) && spans.last().is_none_or(|s| s.0 <= s.1));
                rows += want.len();
                disagreeing += want.iter().filter(|s| conic.row_span_fast(s.row) != Some(**s)).count();
            }
        }
    }
    assert!(rows > 200_000, "{rows} rows compared");
    assert_eq!(disagreeing, 0, "row_span_fast must agree too");
}
