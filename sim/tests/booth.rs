//! The synthetic booth end to end: ground truth against rendered pixels, determinism, and the
//! BVH and CSV importers on the shipped files.

#![allow(clippy::unwrap_used)] // tests unwrap: a failure is the assertion

use std::path::{Path, PathBuf};

use glam::DVec2;
use ww_model::body::Side;
use ww_model::config::Booth;
use ww_sim::{Sim, SimScratch};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn booth() -> Booth {
    Booth::load(&root().join("config/booth.toml")).unwrap()
}

fn sim(name: &str) -> Sim {
    Sim::load(&booth(), &root().join("config/scenarios").join(name)).unwrap()
}

fn render(sim: &Sim, cam: usize, frame: u64, person: bool) -> Vec<u8> {
    let (w, h) = sim.frame_size(cam);
    let mut out = vec![0; w * h * 3];
    sim.render(cam, frame, person, &mut SimScratch::default(), &mut out);
    out
}

#[test]
fn ground_truth_joints_land_on_person_pixels_in_every_camera() {
    let booth = booth();
    let mut checked = 0;
    for (scenario, frames) in [
        ("gestures.toml", [0u64, 150, 420, 700, 1000]),
        ("mocap-punch.toml", [0, 100, 200, 300, 420]),
        ("tall-long-arms.toml", [30, 200, 500, 700, 900]),
        ("walk-and-wave.toml", [20, 60, 200, 500, 800]),
    ] {
        let sim = sim(scenario);
        for frame in frames {
            let truth = sim.truth(frame);
            for (cam_index, cam) in booth.cameras().iter().enumerate() {
                let with = render(&sim, cam_index, frame, true);
                let without = render(&sim, cam_index, frame, false);
                let (w, h) = sim.frame_size(cam_index);
                for (name, p) in ww_model::body::JOINT_NAMES.iter().zip(truth.joints_mm.to_array()) {
                    let px = cam.project_world_to_pixel(p);
                    if !(px.x >= 1.0 && px.y >= 1.0 && px.x < w as f64 - 2.0 && px.y < h as f64 - 2.0) {
                        continue;
                    }
                    let (x, y) = (px.x.round() as usize, px.y.round() as usize);
                    let differs = (y - 1..=y + 1).any(|yy| {
                        (x - 1..=x + 1).any(|xx| {
                            let i = (yy * w + xx) * 3;
                            with[i..i + 3] != without[i..i + 3]
                        })
                    });
                    assert!(differs, "{scenario} frame {frame}: {name} at {px} in {} is not on the person", cam.name);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 500, "checked {checked} joint projections");
}

#[test]
fn a_limb_leaving_the_frame_is_drawn_up_to_the_frames_edge() {
    // tall-long-arms, frames 100 to 115: the hands rise out of the ceiling camera's frame, the
    // elbows stay in it. Every point of a forearm (elbow to wrist) inside the frame is person.
    let booth = booth();
    let sim = sim("tall-long-arms.toml");
    let cam = &booth.cameras()[0];
    let (w, h) = sim.frame_size(0);
    let (mut checked, mut out_of_frame) = (0, 0);
    for frame in (100..=115).step_by(3) {
        let truth = sim.truth(frame).joints_mm;
        let (with, without) = (render(&sim, 0, frame, true), render(&sim, 0, frame, false));
        for side in [Side::Left, Side::Right] {
            let (_, elbow, _) = truth.arm(side);
            let wrist = match side {
                Side::Left => truth.left_wrist,
                Side::Right => truth.right_wrist,
            };
            let px = cam.project_world_to_pixel(wrist);
            out_of_frame += usize::from(px.y >= h as f64 || px.x < 0.0 || px.x >= w as f64);
            for k in 0..=20 {
                let px = cam.project_world_to_pixel(elbow.lerp(wrist, f64::from(k) / 20.0));
                if !(px.x >= 2.0 && px.y >= 2.0 && px.x < w as f64 - 3.0 && px.y < h as f64 - 3.0) {
                    continue;
                }
                let i = (px.y.round() as usize * w + px.x.round() as usize) * 3;
                assert_ne!(with[i..i + 3], without[i..i + 3], "frame {frame} {side:?} forearm at {px}");
                checked += 1;
            }
        }
    }
    assert!(out_of_frame >= 4, "the wrists should leave the frame: {out_of_frame}");
    assert!(checked > 100, "{checked}");
}

#[test]
fn the_adaptive_passes_match_the_exact_render_but_for_a_few_pixels_at_half_the_tests() {
    let mut scratch = SimScratch::default();
    let (mut tests, mut exact_tests) = (0usize, 0usize);
    for (scenario, frames) in
        [("gestures.toml", [100u64, 600]), ("mocap-punch.toml", [150, 300]), ("clay.toml", [100, 300])]
    {
        let sim = sim(scenario);
        for frame in frames {
            for cam in 0..sim.camera_names().len() {
                let (w, h) = sim.frame_size(cam);
                let (mut fast, mut exact) = (vec![0; w * h * 3], vec![0; w * h * 3]);
                let a = sim.render(cam, frame, true, &mut scratch, &mut fast);
                let b = sim.render_exact(cam, frame, true, &mut scratch, &mut exact);
                let differ = fast.chunks(3).zip(exact.chunks(3)).filter(|(x, y)| x != y).count();
                assert!(b.person > 10_000 && b.shadow > 1_000, "{scenario} {frame} {cam}: {b:?}");
                // Measured: 0 to 5 pixels a frame here (a part's edge between two anchors).
                assert!(differ <= 20, "{scenario} frame {frame} camera {cam}: {differ} pixels differ");
                assert!(a.person.abs_diff(b.person) <= 10, "{a:?} against {b:?}");
                tests += a.person_tests + a.shadow_tests;
                exact_tests += b.person_tests + b.shadow_tests;
            }
        }
    }
    // Measured: 0.50 of the exact passes' tests on these frames.
    assert!(tests * 10 < exact_tests * 6, "{tests} tests against {exact_tests}");
}

#[test]
fn rendering_is_deterministic() {
    let a = sim("gestures.toml");
    let b = sim("gestures.toml");
    for cam in 0..3 {
        let first = render(&a, cam, 77, true);
        assert_eq!(first, render(&a, cam, 77, true), "same sim, same frame");
        assert_eq!(first, render(&b, cam, 77, true), "fresh sim, same frame");
        assert_ne!(first, render(&a, cam, 78, true), "the next frame differs");
    }
    // Noise and flicker change from frame to frame even in the empty booth.
    assert_ne!(render(&a, 0, 1, false), render(&a, 0, 2, false));
}

#[test]
fn noise_has_the_scenarios_sigma() {
    let s = sim("gestures.toml");
    let (a, b) = (render(&s, 1, 10, false), render(&s, 1, 11, false));
    // The difference of two frames has twice the variance of one frame's noise, plus flicker.
    let diffs: Vec<f64> =
        a.iter().zip(&b).filter(|(x, _)| **x > 20 && **x < 235).map(|(x, y)| f64::from(*x) - f64::from(*y)).collect();
    let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
    let var = diffs.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / diffs.len() as f64;
    let sigma = (var / 2.0).sqrt();
    assert!((1.6..2.6).contains(&sigma), "measured noise sigma {sigma}, scenario says 2.0");
}

#[test]
fn bvh_clip_is_retargeted_with_the_subjects_bone_lengths() {
    let s = sim("mocap-punch.toml");
    for frame in (0..s.frame_count()).step_by(37) {
        let j = s.truth(frame).joints_mm;
        for side in Side::BOTH {
            let (sh, el, palm) = j.arm(side);
            assert!(((el - sh).length() - s.dims.upper_arm_mm).abs() < 1e-6);
            assert!(((palm - el).length() - s.dims.palm_from_elbow_mm()).abs() < 1e-6);
        }
        assert!(j.head.y > 1200.0 && j.head.y < 1780.0, "frame {frame}: head at {}", j.head);
        // Placed in the booth and facing the screen on average.
        assert!(j.neck.z > 300.0 && j.neck.z < 1800.0 && j.neck.x.abs() < 800.0, "{}", j.neck);
    }
    let j0 = s.truth(0).joints_mm;
    assert!(j0.left_shoulder.x < j0.right_shoulder.x, "the actor faces the screen after yaw 90");
}

#[test]
fn csv_import_of_the_same_clip_matches_the_bvh() {
    let bvh = sim("mocap-punch.toml");
    let csv = sim("examples/punch-csv.toml");
    for frame in [0u64, 30, 60, 89] {
        let (a, b) = (bvh.truth(frame).joints_mm, csv.truth(frame).joints_mm);
        for side in Side::BOTH {
            let (sa, ea, pa) = a.arm(side);
            let (sb, eb, pb) = b.arm(side);
            let angle = |u: glam::DVec3, v: glam::DVec3| u.angle_between(v).to_degrees();
            assert!(
                angle(ea - sa, eb - sb) < 3.0,
                "frame {frame} {side:?} upper arm {:.1} deg",
                angle(ea - sa, eb - sb)
            );
            assert!(angle(pa - ea, pb - eb) < 3.0, "frame {frame} {side:?} forearm");
        }
        let flat = |p: glam::DVec3| DVec2::new(p.x, p.z);
        assert!(flat(a.neck).distance(flat(b.neck)) < 120.0, "frame {frame}: {} vs {}", a.neck, b.neck);
    }
}

#[test]
fn keyframes_point_bones_at_their_targets() {
    let s = sim("examples/point-keyframes.toml");
    // At t = 2 s the right palm target is (350, 1500, 550): the forearm points at it.
    let j = s.truth(60).joints_mm;
    let target = glam::DVec3::new(350.0, 1500.0, 550.0);
    let dir = (j.right_palm - j.right_elbow).normalize();
    assert!(dir.angle_between(target - j.right_elbow) < 0.02, "{}", dir.angle_between(target - j.right_elbow));
}
