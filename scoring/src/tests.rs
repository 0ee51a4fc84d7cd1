//! The fast scorer against the per-pixel reference, on random ellipsoids in every camera.

use std::path::Path;

use glam::{DQuat, DVec3};
use ww_model::camera::PinholeCamera;
use ww_model::config::Booth;
use ww_model::quadric::Ellipsoid;
use ww_model::rng::Rng;
use ww_model::wire::PartCounts;

use super::*;

fn views() -> Vec<PinholeCamera> {
    let booth = Booth::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/booth.toml")).unwrap();
    booth.cameras().iter().map(|c| booth.pinhole(c)).collect()
}

/// A feature image with blobs, lines and noise, like a motion-edge frame.
fn feature_image(rng: &mut Rng, w: usize, h: usize) -> Vec<u8> {
    let mut f = vec![0u8; w * h];
    for _ in 0..40 {
        let (x0, y0) = (rng.below(w), rng.below(h));
        let (len, horizontal) = (rng.below(120) + 5, rng.uniform() < 0.5);
        for k in 0..len {
            let (x, y) = if horizontal { (x0 + k, y0) } else { (x0, y0 + k) };
            if x < w && y < h {
                f[y * w + x] = 255;
            }
        }
    }
    for v in f.iter_mut() {
        if rng.uniform() < 0.01 {
            *v = 255;
        }
    }
    f
}

fn random_part(rng: &mut Rng) -> Ellipsoid {
    Ellipsoid {
        centre_mm: DVec3::new(rng.range(-500.0, 500.0), rng.range(700.0, 2000.0), rng.range(600.0, 1400.0)),
        semi_axes_mm: DVec3::new(rng.range(20.0, 250.0), rng.range(20.0, 120.0), rng.range(20.0, 120.0)),
        rotation: rng.rotation(),
    }
}

/// Scoring maps of a [`feature_image`] the size of `view`'s frame.
fn textured_maps(view: &PinholeCamera, rng: &mut Rng) -> FeatureMaps {
    let (w, h) = (view.width_px as usize, view.height_px as usize);
    let mut maps = FeatureMaps::new(12, 2.0);
    maps.build(&feature_image(rng, w, h), w);
    maps
}

/// `n` overlapping parts around one place, as a body.
fn body(rng: &mut Rng, n: usize) -> Vec<Ellipsoid> {
    let centre = DVec3::new(rng.range(-200.0, 200.0), rng.range(1100.0, 1500.0), rng.range(800.0, 1200.0));
    (0..n)
        .map(|_| Ellipsoid {
            centre_mm: centre + DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 150.0,
            ..random_part(rng)
        })
        .collect()
}

#[test]
fn fast_parts_scores_equal_the_per_pixel_reference() {
    let mut rng = Rng::new(99);
    let mut checked = 0;
    for view in views() {
        let maps = textured_maps(&view, &mut rng);
        let mut scorer = Scorer::new(&view);
        for _ in 0..60 {
            let parts = [random_part(&mut rng), random_part(&mut rng)];
            let mut fast = [PartCounts::default(); 2];
            let mut slow = [PartCounts::default(); 2];
            scorer.score_particle(&maps, &parts, false, &mut fast);
            reference::score_particle(&scorer, &maps, &parts, false, &mut slow);
            assert_eq!(fast, slow, "{}: {parts:?}", view.name);
            checked += usize::from(fast[0].boundary > 0 && fast[0].inside_feature > 0);
        }
    }
    assert!(checked > 100, "the parts must overlap features ({checked})");
}

#[test]
fn fast_whole_body_scores_with_occlusion_equal_the_reference() {
    let mut rng = Rng::new(5);
    let mut occluded = 0;
    for view in views() {
        let maps = textured_maps(&view, &mut rng);
        let mut scorer = Scorer::new(&view);
        for _ in 0..10 {
            let parts = body(&mut rng, 6);
            let mut fast = [PartCounts::default(); 6];
            let mut slow = [PartCounts::default(); 6];
            let fast_body = scorer.score_particle(&maps, &parts, true, &mut fast);
            let slow_body = reference::score_particle(&scorer, &maps, &parts, true, &mut slow);
            assert_eq!(fast, slow, "{}", view.name);
            assert_eq!(fast_body, slow_body, "{}", view.name);
            // Occlusion moves edges from the boundary to the occluded count: without it the
            // boundary is the two together, and nothing is occluded.
            let mut open = [PartCounts::default(); 6];
            scorer.score_particle(&maps, &parts, false, &mut open);
            for (o, f) in open.iter().zip(&fast) {
                assert_eq!(o.boundary, f.boundary + f.boundary_occluded, "{}", view.name);
                assert_eq!(o.boundary_occluded, 0);
            }
            occluded += fast.iter().map(|f| f.boundary_occluded).sum::<u32>();
        }
    }
    assert!(occluded > 1000, "the parts must occlude each other ({occluded})");
}

#[test]
fn a_part_on_a_drawn_outline_matches_its_edges() {
    // Draw the exact boundary of a part as the feature: every boundary pixel matches, and the
    // inside holds exactly the boundary's feature pixels.
    let view = &views()[1];
    let (w, h) = (view.width_px as usize, view.height_px as usize);
    let part = Ellipsoid {
        centre_mm: DVec3::new(0.0, 1300.0, 1000.0),
        semi_axes_mm: DVec3::new(60.0, 200.0, 60.0),
        rotation: DQuat::IDENTITY,
    };
    let mut scorer = Scorer::new(view);
    let conic = scorer.conic(&part).unwrap();
    let mut f = vec![0u8; w * h];
    for y in 0..h as i32 {
        for x in 0..w as i32 {
            let inside = conic.is_inside(x, y);
            let edge = inside
                && (!conic.is_inside(x - 1, y)
                    || !conic.is_inside(x + 1, y)
                    || !conic.is_inside(x, y - 1)
                    || !conic.is_inside(x, y + 1));
            if edge {
                f[y as usize * w + x as usize] = 255;
            }
        }
    }
    let mut maps = FeatureMaps::new(12, 2.0);
    maps.build(&f, w);
    let c = scorer.score_part(&maps, &part);
    let mut r = [PartCounts::default()];
    reference::score_particle(&scorer, &maps, &[part], false, &mut r);
    assert_eq!(c, r[0], "fast and reference");
    assert!(c.projected && c.boundary > 50);
    assert_eq!(c.boundary_matched, c.boundary);
    assert_eq!(c.boundary_dist_sum, 0);
    assert_eq!(c.inside_feature, c.boundary);
    assert_eq!(maps.feature_total(), c.boundary);
    // Moved 40 mm across the image (along the camera's row axis), the edges leave the feature.
    let across = DVec3::new(0.520781, 0.017234, -0.853517);
    let moved = Ellipsoid { centre_mm: part.centre_mm + across * 40.0, ..part };
    let m = scorer.score_part(&maps, &moved);
    assert!(m.boundary_matched < c.boundary_matched / 2, "{m:?}");
}

#[test]
fn parts_behind_the_camera_do_not_project() {
    let view = &views()[0];
    let mut maps = FeatureMaps::new(12, 2.0);
    maps.build(&vec![0u8; (view.width_px * view.height_px) as usize], view.width_px as usize);
    let mut scorer = Scorer::new(view);
    let behind = Ellipsoid {
        centre_mm: DVec3::new(0.0, 2600.0, -800.0),
        semi_axes_mm: DVec3::splat(50.0),
        rotation: DQuat::IDENTITY,
    };
    assert_eq!(scorer.score_part(&maps, &behind), PartCounts::default());
}

#[test]
fn parts_repeated_across_particles_and_frames_score_as_if_new() {
    // Arm hypotheses share the head and shoulders; the scorer keeps their spans and their counts
    // with occlusion, and must still count them against the current maps and with the current
    // particle's other parts (nearer or farther, overlapping or not).
    let mut rng = Rng::new(9);
    for view in views() {
        let (w, h) = (view.width_px as usize, view.height_px as usize);
        let mut maps = FeatureMaps::new(12, 2.0);
        let mut scorer = Scorer::new(&view);
        let mut context_scorer = Scorer::new(&view);
        let centre = DVec3::new(0.0, 1300.0, 1000.0);
        let shared: Vec<Ellipsoid> = (0..2)
            .map(|_| Ellipsoid {
                centre_mm: centre + DVec3::new(rng.normal(), 0.0, rng.normal()) * 80.0,
                ..random_part(&mut rng)
            })
            .collect();
        for frame in 0..3 {
            maps.build(&feature_image(&mut rng, w, h), w);
            for k in 0..30 {
                let mut parts = shared.clone();
                // Now and then only the first part is shared, or none is.
                if k % 7 == 3 {
                    parts[1].centre_mm.x += 40.0;
                }
                if k % 11 == 5 {
                    parts[0].centre_mm.y -= 30.0;
                }
                parts.extend((0..2).map(|_| Ellipsoid {
                    centre_mm: centre + DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 150.0,
                    ..random_part(&mut rng)
                }));
                let (mut fast, mut slow) = ([PartCounts::default(); 4], [PartCounts::default(); 4]);
                let fast_body = scorer.score_particle(&maps, &parts, true, &mut fast);
                let slow_body = reference::score_particle(&scorer, &maps, &parts, true, &mut slow);
                assert_eq!(fast, slow, "{} frame {frame}", view.name);
                assert_eq!(fast_body, slow_body, "{} frame {frame}", view.name);
                // The head and shoulders as context only (an arm round's request): the same
                // counts for the arm's parts and the same union.
                let mut own = [PartCounts::default(); 4];
                let body = context_scorer.score_particle_in_context(&maps, &parts, 2, true, 0, &mut own);
                assert_eq!(own[2..], slow[2..], "{} frame {frame}, in context", view.name);
                assert_eq!(body, slow_body, "{} frame {frame}, in context", view.name);
            }
            // A parts-mode round (no occlusion, a shorter particle) between arm rounds, as the
            // tracker's root rounds come between them.
            let (mut fast, mut slow) = ([PartCounts::default(); 2], [PartCounts::default(); 2]);
            scorer.score_particle(&maps, &shared, false, &mut fast);
            reference::score_particle(&scorer, &maps, &shared, false, &mut slow);
            assert_eq!(fast, slow, "{} frame {frame}, parts mode", view.name);
        }
    }
}

#[test]
fn many_overlapping_parts_take_the_general_path_and_agree() {
    // More nearer parts than a row's small runs take (whole particles of 12 parts, and arm
    // particles sharing 9): the scorer falls back to its general vectors, with the same counts.
    let mut rng = Rng::new(21);
    for view in views() {
        let maps = textured_maps(&view, &mut rng);
        let mut scorer = Scorer::new(&view);
        let centre = DVec3::new(0.0, 1300.0, 1000.0);
        let around = |rng: &mut Rng, spread: f64| Ellipsoid {
            centre_mm: centre + DVec3::new(rng.normal(), rng.normal(), rng.normal()) * spread,
            ..random_part(rng)
        };
        let shared: Vec<Ellipsoid> = (0..9).map(|_| around(&mut rng, 60.0)).collect();
        let mut occluded = 0;
        for k in 0..20 {
            let mut parts = if k % 2 == 0 { Vec::new() } else { shared.clone() };
            while parts.len() < 12 {
                parts.push(around(&mut rng, 60.0));
            }
            let (mut fast, mut slow) = ([PartCounts::default(); 12], [PartCounts::default(); 12]);
            let fast_body = scorer.score_particle(&maps, &parts, true, &mut fast);
            let slow_body = reference::score_particle(&scorer, &maps, &parts, true, &mut slow);
            assert_eq!(fast, slow, "{} particle {k}", view.name);
            assert_eq!(fast_body, slow_body, "{} particle {k}", view.name);
            occluded += fast.iter().map(|f| f.boundary_occluded).sum::<u32>();
        }
        assert!(occluded > 500, "{}: the parts must occlude each other ({occluded})", view.name);
    }
}

#[test]
fn parts_repeated_behind_changing_ones_score_as_if_new() {
    // An elbow round: the upper arm repeats for runs of hypotheses (resampled shoulders) while
    // the forearm changes every time; the scorer keeps the repeated part's own counts and must
    // still correct them for each particle's nearer parts and for a new frame's maps.
    let mut rng = Rng::new(31);
    let (mut repeats, mut layered) = (0, 0);
    for view in views() {
        let (w, h) = (view.width_px as usize, view.height_px as usize);
        let mut maps = FeatureMaps::new(12, 2.0);
        let mut scorer = Scorer::new(&view);
        let mut unlayered = Scorer::new(&view).with_layering(false);
        let centre = DVec3::new(0.0, 1300.0, 1000.0);
        let around = |rng: &mut Rng, spread: f64| Ellipsoid {
            centre_mm: centre + DVec3::new(rng.normal(), rng.normal(), rng.normal()) * spread,
            ..random_part(rng)
        };
        let mut head = around(&mut rng, 80.0);
        let shoulders = around(&mut rng, 80.0);
        let mut upper = around(&mut rng, 120.0);
        for frame in 0..3 {
            maps.build(&feature_image(&mut rng, w, h), w);
            for k in 0..40 {
                if k % 5 == 4 {
                    upper = around(&mut rng, 120.0);
                } else {
                    repeats += 1;
                }
                if k % 7 == 6 {
                    head = around(&mut rng, 80.0);
                }
                let parts = [head, shoulders, upper, around(&mut rng, 150.0)];
                let (mut fast, mut slow) = ([PartCounts::default(); 4], [PartCounts::default(); 4]);
                let fast_body = scorer.score_particle_in_context(&maps, &parts, 2, true, 0, &mut fast);
                layered += usize::from(scorer.layered());
                let slow_body = reference::score_particle(&scorer, &maps, &parts, true, &mut slow);
                assert_eq!(fast[2..], slow[2..], "{} frame {frame} particle {k}", view.name);
                assert_eq!(fast_body, slow_body, "{} frame {frame} particle {k}", view.name);
                // Each particle counted anew: the same counts.
                let mut anew = [PartCounts::default(); 4];
                let anew_body = unlayered.score_particle_in_context(&maps, &parts, 2, true, 0, &mut anew);
                assert!(!unlayered.layered());
                assert_eq!((anew[2..].to_vec(), anew_body), (fast[2..].to_vec(), fast_body));
                // Without occlusion too (nothing nearer to correct for).
                scorer.score_particle(&maps, &parts, false, &mut fast);
                reference::score_particle(&scorer, &maps, &parts, false, &mut slow);
                assert_eq!(fast, slow, "{} frame {frame} particle {k}, parts mode", view.name);
            }
        }
    }
    assert!(repeats > 250, "{repeats} repeats");
    // Most repeats are counted in the second layer; after the head changed, the first layer is
    // rebuilt with the upper arm in it, until the upper arm changes.
    assert!(layered > repeats / 3, "{layered} of {repeats} repeats layered");
}

#[test]
fn coverage_only_parts_count_the_references_inside_and_no_boundary() {
    // The parts a request marks cover-only get the reference's inside counts and zero
    // boundary; the parts beside them are counted as if none were marked, with and without
    // occlusion (a cover-only part still occludes), and in an arm round's context.
    let mut rng = Rng::new(17);
    let mut covered = 0;
    for view in views() {
        let maps = textured_maps(&view, &mut rng);
        let mut scorer = Scorer::new(&view);
        for round in 0..40 {
            let parts = body(&mut rng, 4);
            let (occlusion, context) = (round % 2 == 1, if round % 4 == 3 { 2 } else { 0 });
            let mask = 1 + rng.below(3) as u16; // own part 0, 1 or both
            let mut full = [PartCounts::default(); 4];
            let mut cover = [PartCounts::default(); 4];
            let full_body = scorer.score_particle_in_context(&maps, &parts, context, occlusion, 0, &mut full);
            let body = scorer.score_particle_in_context(&maps, &parts, context, occlusion, mask, &mut cover);
            let mut slow = [PartCounts::default(); 4];
            reference::score_particle(&scorer, &maps, &parts, occlusion, &mut slow);
            assert_eq!(body, full_body, "{}: the union", view.name);
            // The same particle again: its leading parts' counts are kept from the call before
            // (with occlusion), and their marks still apply.
            let mut again = [PartCounts::default(); 4];
            scorer.score_particle_in_context(&maps, &parts, context, occlusion, mask, &mut again);
            assert_eq!(again[context..], cover[context..], "{}: scored again", view.name);
            // The same leading parts with a new last part: the kept ones (marked or not) are
            // corrected for it before the marks clear their boundaries.
            let mut changed = parts.clone();
            changed[3] = Ellipsoid {
                centre_mm: parts[3].centre_mm + DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 100.0,
                ..random_part(&mut rng)
            };
            let (mut next, mut next_full) = ([PartCounts::default(); 4], [PartCounts::default(); 4]);
            scorer.score_particle_in_context(&maps, &changed, context, occlusion, mask, &mut next);
            let mut fresh = Scorer::new(&view);
            fresh.score_particle_in_context(&maps, &changed, context, occlusion, 0, &mut next_full);
            for k in 0..4 - context {
                let (c, f) = (next[context + k], next_full[context + k]);
                if mask & (1 << k) == 0 {
                    assert_eq!(c, f, "{}: own part {k} unmarked, last part new", view.name);
                } else {
                    assert_eq!(
                        (c.inside, c.inside_feature, c.boundary, c.boundary_occluded),
                        (f.inside, f.inside_feature, 0, 0)
                    );
                }
            }
            for k in 0..4 - context {
                let (c, f, r) = (cover[context + k], full[context + k], slow[context + k]);
                if mask & (1 << k) == 0 {
                    assert_eq!(c, f, "{}: own part {k} unmarked", view.name);
                    continue;
                }
                assert_eq!((c.projected, c.inside, c.inside_feature), (r.projected, r.inside, r.inside_feature));
                assert_eq!((c.boundary, c.boundary_matched, c.boundary_dist_sum, c.boundary_occluded), (0, 0, 0, 0));
                covered += usize::from(r.boundary > 0 && c.inside_feature > 0);
            }
        }
        let cell = Ellipsoid {
            centre_mm: DVec3::new(0.0, 1300.0, 1000.0),
            semi_axes_mm: DVec3::splat(50.0),
            ..random_part(&mut rng)
        };
        let (c, f) = (scorer.cover_part(&maps, &cell), scorer.score_part(&maps, &cell));
        assert_eq!((c.inside, c.inside_feature, c.boundary), (f.inside, f.inside_feature, 0), "{}: a cell", view.name);
        assert!(f.boundary > 0, "{}: the cell is in view", view.name);
    }
    assert!(covered > 40, "marked parts must have had a boundary and feature inside ({covered})");
}
