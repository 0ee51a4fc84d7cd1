//! From a round's replies to per-particle scores: each camera's counts pooled per particle
//! (replies of the wrong shape left out), then the root's and the arms' scores.

use ww_model::config::LikelihoodConfig;
use ww_model::wire::PartCounts;

use crate::likelihood::{Pooled, weighted};
use crate::round::{CameraReply, Round};

/// Ellipsoids per arm hypothesis: the upper arm and the forearm with hand. Every hypothesis of
/// a round is led by the head and shoulders of the estimate (sent once as the request's shared
/// parts), for occlusion and the overlap.
pub(crate) const ARM_PARTS: usize = 2;

/// A root particle as ellipsoids: head, shoulders, the space above the head, and with
/// `[tracker] root_chest` the chest.
pub(crate) const fn root_parts(chest: bool) -> usize {
    3 + chest as usize
}

/// Where the space above the head is among a root particle's parts; every other part is the
/// body's and pools.
pub(crate) const ROOT_ABOVE: usize = 2;

/// Per arm hypothesis, the arm's two parts pooled over cameras and the whole hypothesis's
/// overlap with the feature region.
pub(crate) fn pool_arms(round: &Round, particles: usize, out: &mut Vec<Pooled>) {
    out.clear();
    out.resize(particles, Pooled::default());
    for (reply, chunks) in well_formed(round, ARM_PARTS, particles) {
        let s = &reply.scores;
        if s.bodies.len() != particles {
            continue;
        }
        for (i, (chunk, body)) in chunks.zip(&s.bodies).enumerate() {
            out[i].add(&chunk[0]);
            out[i].add(&chunk[1]);
            out[i].add_body(body, s.feature_total);
        }
    }
}

/// The arm hypotheses' scores into `out`, block by block (one side's particles, one side's
/// length candidates): the parts' score times the overlap relative to the block's best
/// overlap, and the part scores of what is in view alone into `parts`. Relative, because the
/// other arm's region is never explained by one arm's hypothesis, so the absolute overlap
/// depends on the pose. The tracking thresholds read the in-view part score of the best
/// hypothesis: its combined score falls below it whenever another hypothesis overlaps more
/// (an arm laid over the torso's region), which had dropped whole arm filters into a search
/// for one frame (clay frame 635), and the hidden boundary's penalty, which ranks hiding a
/// limb below showing it, says nothing about how well the limb in view fits.
pub(crate) fn arm_scores(
    pooled: &[Pooled],
    blocks: &[usize],
    lik: &LikelihoodConfig,
    out: &mut Vec<f64>,
    parts: &mut Vec<f64>,
) {
    out.clear();
    parts.clear();
    let in_view = in_view(lik);
    let mut from = 0;
    for &n in blocks {
        let block = &pooled[from.min(pooled.len())..(from + n).min(pooled.len())];
        let best = block.iter().map(Pooled::overlap).fold(0.0, f64::max);
        for p in block {
            let relative = if best > 0.0 { p.overlap() / best } else { 0.0 };
            parts.push(p.score(&in_view));
            out.push(p.score(lik) * weighted(relative, lik.overlap_weight));
        }
        from += n;
    }
}

/// The likelihood of what is in view: hidden boundary pixels not counted.
fn in_view(lik: &LikelihoodConfig) -> LikelihoodConfig {
    LikelihoodConfig { occluded_weight: 0.0, ..*lik }
}

/// What the whole-body filter's thresholds read, per particle: the six parts' pooled score of
/// what is in view (hidden boundary not counted, no `L_body`), the arms' rule
/// ([`arm_scores`]).
pub(crate) fn whole_judged_scores(pooled: &[Pooled], lik: &LikelihoodConfig, out: &mut Vec<f64>) {
    let in_view = in_view(lik);
    out.clear();
    out.extend(pooled.iter().map(|p| p.score(&in_view)));
}

/// The root particles' scores into `scores`: head, shoulders and (with `chest`) the chest
/// pooled over cameras (into `pooled`), times `(1 - feature share above the head)^root_above_weight`
/// (the space above, pooled into `above` from the `side` cameras, or all when None).
pub(crate) fn root_scores(
    round: &Round,
    (particles, chest): (usize, bool),
    lik: &LikelihoodConfig,
    side: Option<&[String]>,
    [pooled, above]: [&mut Vec<Pooled>; 2],
    scores: &mut Vec<f64>,
) {
    for v in [&mut *pooled, &mut *above] {
        v.clear();
        v.resize(particles, Pooled::default());
    }
    for (reply, chunks) in well_formed(round, root_parts(chest), particles) {
        let sees_above = side.is_none_or(|side| side.contains(&reply.camera));
        for (i, chunk) in chunks.enumerate() {
            for (k, part) in chunk.iter().enumerate() {
                if k != ROOT_ABOVE {
                    pooled[i].add(part);
                } else if sees_above {
                    above[i].add(part);
                }
            }
        }
    }
    scores.clear();
    scores.extend(
        pooled.iter().zip(above.iter()).map(|(p, a)| p.score(lik) * weighted(1.0 - a.filled(), lik.root_above_weight)),
    );
}

/// The torso yaw's prior (`[tracker.likelihood] root_yaw_prior_deg`, off at 0) on the root's
/// scores: each scoring particle's score less `(yaw / sigma)^2 / (2 beta)`, so its weight
/// `exp(beta score)` is multiplied by `exp(-(yaw / sigma)^2 / 2)`. A particle that scores
/// nothing (its head out of view) stays at 0, and the particles `explorer` names (the root's
/// explorers, drawn anywhere) are judged by the likelihood alone: they search for a better
/// place than the track's, and a prior on their random yaws kept them from finding it
/// (tai-chi seed 2 kept a head 21 cm below and behind the true one for the whole run).
pub(crate) fn add_yaw_prior(
    scores: &mut [f64],
    yaws_rad: impl Iterator<Item = f64>,
    explorer: impl Fn(usize) -> bool,
    lik: &LikelihoodConfig,
) {
    add_prior(scores, yaws_rad, explorer, lik.root_yaw_prior_deg, lik.beta);
}

/// A zero-mean Gaussian prior of `sigma_deg` (off at 0) on the values of the root's scoring,
/// non-explorer particles, as [`add_yaw_prior`] describes.
pub(crate) fn add_prior(
    scores: &mut [f64],
    values_rad: impl Iterator<Item = f64>,
    explorer: impl Fn(usize) -> bool,
    sigma_deg: f64,
    beta: f64,
) {
    if sigma_deg <= 0.0 {
        return;
    }
    let sigma_rad = sigma_deg.to_radians();
    for (i, (s, value_rad)) in scores.iter_mut().zip(values_rad).enumerate() {
        if *s > 0.0 && !explorer(i) {
            *s -= 0.5 * (value_rad / sigma_rad).powi(2) / beta;
        }
    }
}

/// The replies whose counts have the shape asked for (`ppp` parts for each of `particles`), with
/// their counts a particle at a time; a reply of another shape (a confused or hostile agent)
/// is ignored.
pub(crate) fn well_formed(
    round: &Round,
    ppp: usize,
    particles: usize,
) -> impl Iterator<Item = (&CameraReply, std::slice::ChunksExact<'_, PartCounts>)> {
    round.replies.iter().filter_map(move |reply| {
        let s = &reply.scores;
        (usize::from(s.parts_per_particle) == ppp && s.parts.len() == particles * ppp)
            .then(|| (reply, s.parts.chunks_exact(ppp)))
    })
}

/// Pools every answering camera's counts per particle (its `ppp` parts together).
pub(crate) fn pool(round: &Round, ppp: usize, particles: usize, out: &mut Vec<Pooled>) {
    out.clear();
    out.resize(particles, Pooled::default());
    for (_, chunks) in well_formed(round, ppp, particles) {
        for (i, chunk) in chunks.enumerate() {
            for c in chunk {
                out[i].add(c);
            }
        }
    }
}

/// Length candidates: each candidate's balanced coverage, averaged over the sides that count
/// (`k` candidates a side, left then right); empty when none counts. Balanced coverage is
/// feature pixels minus background pixels inside the arm, pooled over cameras: a longer
/// forearm gains while the pixels it adds are mostly feature, so the peak is where the added
/// pixels turn to background, the region's end. Neither the filter's score nor the overlap
/// will do: the score's interior term favours a short limb (the whole of a short one lies
/// inside the region), and the overlap a long one (the whole silhouette is large, so covering
/// a little more of it outweighs adding background at the thin tip); both ran to the bounds.
pub(crate) fn candidate_scores(pooled: &[Pooled], k: usize, sides: [bool; 2]) -> Vec<f64> {
    let used = sides.iter().filter(|&&s| s).count();
    if k == 0 || pooled.len() < 2 * k || used == 0 {
        return Vec::new();
    }
    let balanced = |p: &Pooled| 2.0 * p.inside_feature as f64 - p.inside as f64;
    let per_side = |s: usize| {
        let values: Vec<f64> = pooled[s * k..(s + 1) * k].iter().map(balanced).collect();
        // Relative to the side's largest magnitude, so the contrast test is scale-free.
        let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
        values.into_iter().map(move |v| v / scale)
    };
    let mut out = vec![0.0; k];
    for s in (0..2).filter(|&s| sides[s]) {
        for (o, v) in out.iter_mut().zip(per_side(s)) {
            *o += v / used as f64;
        }
    }
    out
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::likelihood::tests::counts as part;
    use ww_model::wire::Scores;

    #[test]
    fn the_yaw_prior_scales_the_weights_by_a_gaussian_of_the_yaw() {
        let lik = LikelihoodConfig { root_yaw_prior_deg: 45.0, ..LikelihoodConfig::default() };
        let yaws = [0.0, 45f64.to_radians(), -90f64.to_radians(), 0.3, 0.5];
        let mut scores = vec![0.5, 0.5, 0.5, 0.0, 0.5];
        add_yaw_prior(&mut scores, yaws.into_iter(), |i| i == 4, &lik);
        assert_eq!(scores[0], 0.5, "facing the screen: no change");
        // One sigma: the weight exp(beta s) falls by exp(-1/2); two sigma by exp(-2).
        assert!(((lik.beta * (scores[1] - 0.5)).exp() - (-0.5f64).exp()).abs() < 1e-12, "{}", scores[1]);
        assert!(((lik.beta * (scores[2] - 0.5)).exp() - (-2.0f64).exp()).abs() < 1e-12, "{}", scores[2]);
        assert_eq!(scores[3], 0.0, "a particle that scores nothing stays at nothing");
        assert_eq!(scores[4], 0.5, "an explorer is judged by the likelihood alone");
        // Off at 0.
        let mut same = vec![0.5, 0.5];
        add_yaw_prior(
            &mut same,
            [0.4, 0.8].into_iter(),
            |_| false,
            &LikelihoodConfig { root_yaw_prior_deg: 0.0, ..lik },
        );
        assert_eq!(same, [0.5, 0.5]);
    }

    /// A camera's reply to a root round of 1000 feature pixels.
    fn root_reply(camera: &str, chest: bool, parts: Vec<PartCounts>) -> CameraReply {
        CameraReply {
            camera: camera.into(),
            scores: Scores {
                frame_index: 1,
                capture_time_us: 0,
                feature_total: 1000,
                parts_per_particle: root_parts(chest) as u16,
                parts,
                bodies: Vec::new(),
            },
        }
    }

    #[test]
    fn feature_above_the_head_lowers_a_root_score() {
        // Two root particles with the same head and shoulders counts; above the first nothing,
        // above the second a quarter feature. Two cameras: their counts pool.
        let camera = |name: &str, above_feature: u32| {
            let parts = vec![
                part(100, 80, 400, 360),
                part(200, 150, 900, 810),
                part(0, 0, 200, 0),
                part(100, 80, 400, 360),
                part(200, 150, 900, 810),
                part(0, 0, 200, above_feature),
            ];
            root_reply(name, false, parts)
        };
        let round = Round { replies: vec![camera("left", 100), camera("right", 0)], missing: Vec::new() };
        let lik = LikelihoodConfig::default();
        let (mut pooled, mut above, mut scores) = (Vec::new(), Vec::new(), Vec::new());
        root_scores(&round, (2, false), &lik, None, [&mut pooled, &mut above], &mut scores);
        let plain = pooled[0].score(&lik);
        assert!(plain > 0.5, "{plain}");
        assert_eq!(scores[0], plain, "nothing above: the head and shoulders' score");
        assert!((scores[1] - plain * 0.75f64.sqrt()).abs() < 1e-12, "{} for {plain}", scores[1]);
        // Switched off, the space above does not count.
        let off = LikelihoodConfig { root_above_weight: 0.0, ..lik };
        root_scores(&round, (2, false), &off, None, [&mut pooled, &mut above], &mut scores);
        assert_eq!(scores[0], scores[1]);
        // Only the side cameras' view of the space above counts.
        let right = ["right".to_owned()];
        root_scores(&round, (2, false), &lik, Some(&right), [&mut pooled, &mut above], &mut scores);
        assert_eq!(scores[0], scores[1]);
        // A reply of the wrong shape is left out.
        let mut bad = round.clone();
        bad.replies[0].scores.parts.pop();
        root_scores(&bad, (2, false), &lik, None, [&mut pooled, &mut above], &mut scores);
        assert_eq!(pooled[0].boundary, 300);
    }

    #[test]
    fn a_chest_pools_with_the_head_and_shoulders_and_the_space_above_stays_apart() {
        let parts =
            vec![part(100, 80, 400, 360), part(200, 150, 900, 810), part(0, 0, 200, 50), part(300, 120, 1500, 600)];
        let reply = root_reply("left", true, parts);
        let round = Round { replies: vec![reply], missing: Vec::new() };
        let lik = LikelihoodConfig::default();
        let (mut pooled, mut above, mut scores) = (Vec::new(), Vec::new(), Vec::new());
        root_scores(&round, (1, true), &lik, None, [&mut pooled, &mut above], &mut scores);
        assert_eq!((pooled[0].boundary, pooled[0].matched, pooled[0].inside), (600, 350, 2800));
        assert_eq!((above[0].inside, above[0].inside_feature), (200, 50));
        // A chest that fits worse than the head and shoulders lowers the score.
        let without_chest = {
            let mut p = Pooled::default();
            p.add(&part(100, 80, 400, 360));
            p.add(&part(200, 150, 900, 810));
            p.score(&lik)
        };
        assert!(scores[0] < without_chest, "{} against {without_chest}", scores[0]);
        // Read without the chest, the four-part reply is the wrong shape and left out.
        root_scores(&round, (1, false), &lik, None, [&mut pooled, &mut above], &mut scores);
        assert_eq!(pooled[0].boundary, 0);
    }

    #[test]
    fn the_whole_body_filter_is_judged_by_what_is_in_view() {
        // A pose whose torso outline is half hidden by the arms, covering 60 % of the region.
        let pose = Pooled {
            boundary: 600,
            matched: 480,
            occluded: 400,
            inside: 5000,
            inside_feature: 4500,
            body_inside: 5000,
            body_feature: 4500,
            feature_total: 7500,
        };
        let lik = LikelihoodConfig {
            interior: ww_model::config::Interior::Filled,
            edge_weight: 1.0,
            interior_weight: 0.5,
            occluded_weight: 1.0,
            body_weight: 1.0,
            tracking_threshold: 0.35,
            ..LikelihoodConfig::default()
        };
        let mut judged = Vec::new();
        whole_judged_scores(&[pose], &lik, &mut judged);
        let in_view = pose.score(&LikelihoodConfig { occluded_weight: 0.0, ..lik });
        assert_eq!(judged, [in_view]);
        // The full score, which the weights read, takes the hidden outline and the region left
        // unexplained off: it falls below the tracking threshold where the judged one does not.
        let full = pose.body_score(&lik);
        assert!(full < lik.tracking_threshold && judged[0] > lik.tracking_threshold, "{full} and {judged:?}");
    }

    #[test]
    fn arm_scores_rank_a_hidden_arm_below_a_visible_one_and_judge_what_is_in_view() {
        // One block of three arm hypotheses (pooled upper arm and forearm): in view and well
        // matched; behind the torso, its few edges in view all matched; and one that covers
        // more of the region (an arm over the torso) with a worse outline.
        let pooled = |boundary: u64, matched: u64, occluded: u64, body_feature: u64| Pooled {
            boundary,
            matched,
            occluded,
            inside: 1000,
            inside_feature: 900,
            body_inside: 2000,
            body_feature,
            feature_total: 2000,
        };
        let arms = [pooled(200, 180, 0, 1500), pooled(20, 20, 180, 1500), pooled(200, 120, 0, 1800)];
        let lik = LikelihoodConfig { occluded_weight: 1.0, ..LikelihoodConfig::default() };
        let (mut combined, mut in_view) = (Vec::new(), Vec::new());
        arm_scores(&arms, &[3], &lik, &mut combined, &mut in_view);
        assert!(combined[0] > combined[1], "hiding must not pay: {combined:?}");
        // Without the hidden boundary's weight the hidden arm wins, as it did.
        let (mut blind, mut ignored) = (Vec::new(), Vec::new());
        arm_scores(&arms, &[3], &LikelihoodConfig { occluded_weight: 0.0, ..lik }, &mut blind, &mut ignored);
        assert!(blind[1] > blind[0], "{blind:?}");
        // The thresholds read the outline in view, without the overlap's or the hidden
        // boundary's factors: the visible arm keeps 0.9 * sqrt(0.9) though the third
        // hypothesis overlaps more.
        assert!((in_view[0] - 0.9 * 0.9f64.sqrt()).abs() < 1e-12, "{in_view:?}");
        assert!(combined[0] < in_view[0]);
        assert!((in_view[1] - 0.9f64.sqrt()).abs() < 1e-12, "{in_view:?}");
    }
}
