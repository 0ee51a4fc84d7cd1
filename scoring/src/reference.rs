//! The per-pixel reference (the thesis's solve of the conic for every pixel of the bounding
//! box): the definition the fast scorer must reproduce, and the benchmark baseline.

use ww_model::quadric::{Conic, Ellipsoid};
use ww_model::wire::{BodyCounts, PartCounts};

use crate::maps::FeatureMaps;
use crate::score::Scorer;

/// Scores the parts of one particle pixel by pixel. Same definitions as the fast scorer: inside
/// is `p^T C p > 0` at the pixel centre; a boundary pixel is inside with a 4-neighbour outside;
/// with `occlusion`, boundary pixels inside a nearer part (by centre depth) are left out and
/// counted as occluded.
pub fn score_particle(
    scorer: &Scorer,
    maps: &FeatureMaps,
    parts: &[Ellipsoid],
    occlusion: bool,
    out: &mut [PartCounts],
) -> BodyCounts {
    let (w, h) = (maps.width() as i32, maps.height() as i32);
    let conics: Vec<Option<(Conic, f64)>> =
        parts.iter().map(|e| scorer.conic(e).map(|c| (c, scorer.depth(e)))).collect();
    for (i, c) in conics.iter().enumerate() {
        out[i] = PartCounts::default();
        let Some((conic, depth)) = c else { continue };
        let (Some((v0, v1)), Some((u0, u1))) = (conic.row_extent(), conic.column_extent()) else { continue };
        let rows = (v0.floor() as i32 - 1).max(0)..=(v1.ceil() as i32 + 1).min(h - 1);
        let cols = (u0.floor() as i32 - 1).max(0)..=(u1.ceil() as i32 + 1).min(w - 1);
        for y in rows {
            for x in cols.clone() {
                if !conic.is_inside(x, y) {
                    continue;
                }
                out[i].projected = true;
                out[i].inside += 1;
                out[i].inside_feature += u32::from(maps.is_feature(x as usize, y as usize));
                let edge = !conic.is_inside(x - 1, y)
                    || !conic.is_inside(x + 1, y)
                    || !conic.is_inside(x, y - 1)
                    || !conic.is_inside(x, y + 1);
                let hidden = occlusion
                    && conics
                        .iter()
                        .enumerate()
                        .any(|(j, o)| j != i && o.as_ref().is_some_and(|(oc, od)| od < depth && oc.is_inside(x, y)));
                if edge && hidden {
                    out[i].boundary_occluded += 1;
                }
                if edge && !hidden {
                    out[i].boundary += 1;
                    out[i].boundary_matched += u32::from(maps.is_matched(x as usize, y as usize));
                    out[i].boundary_dist_sum += u32::from(maps.dist(x as usize, y as usize));
                }
            }
        }
    }
    let mut body = BodyCounts::default();
    if occlusion {
        for y in 0..h {
            for x in 0..w {
                if conics.iter().flatten().any(|(c, _)| c.is_inside(x, y)) {
                    body.union_inside += 1;
                    body.union_feature += u32::from(maps.is_feature(x as usize, y as usize));
                }
            }
        }
    }
    body
}
