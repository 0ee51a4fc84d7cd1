//! Particle-filter mechanics shared by every filter: systematic resampling (eq. 6 and 7), the
//! adapted resampling of the automatic initialisation (4.3.1), and state estimation by
//! clustering local maxima (4.3.4.2).

use ww_model::rng::Rng;

/// Systematic resampling: `U_i = (i - 1) / N + U`, `U ~ [0, 1/N)`, each picks the particle whose
/// cumulative weight interval holds it. Indices into `out`.
pub fn systematic(weights: &[f64], rng: &mut Rng, out: &mut Vec<usize>) {
    let n = weights.len();
    out.clear();
    if n == 0 {
        return;
    }
    let step = 1.0 / n as f64;
    let mut u = rng.uniform() * step;
    let mut cumulative = weights[0];
    let mut j = 0;
    for _ in 0..n {
        while u > cumulative && j + 1 < n {
            j += 1;
            cumulative += weights[j];
        }
        out.push(j);
        u += step;
    }
}

/// The adapted resampling of 4.3.1: which particles to keep (weight within `1/N` of the best);
/// the caller respreads the rest.
pub fn adapted_keep(weights: &[f64], keep: &mut Vec<bool>) {
    let n = weights.len().max(1) as f64;
    let best = weights.iter().copied().fold(0.0, f64::max);
    keep.clear();
    keep.extend(weights.iter().map(|&w| best - w <= 1.0 / n));
}

/// The buffers [`heaviest_cluster`] reuses from frame to frame.
#[derive(Debug, Clone, Default)]
pub struct ClusterScratch {
    order: Vec<usize>,
    /// Seeds and their summed weights.
    seeds: Vec<(usize, f64)>,
    member_of: Vec<usize>,
}

/// Clusters particles around local maxima (heaviest first; a particle joins the first cluster
/// whose seed it is `within`, seed first), returning the member indices of the heaviest cluster.
pub fn heaviest_cluster(
    weights: &[f64],
    within: impl Fn(usize, usize) -> bool,
    scratch: &mut ClusterScratch,
    out: &mut Vec<usize>,
) {
    let ClusterScratch { order, seeds, member_of } = scratch;
    order.clear();
    order.extend(0..weights.len());
    order.sort_by(|&a, &b| weights[b].total_cmp(&weights[a]));
    // Particles are assigned in weight order.
    seeds.clear();
    member_of.clear();
    member_of.resize(weights.len(), usize::MAX);
    for &i in order.iter() {
        match seeds.iter().position(|&(s, _)| within(s, i)) {
            Some(c) => {
                seeds[c].1 += weights[i];
                member_of[i] = c;
            }
            None => {
                member_of[i] = seeds.len();
                seeds.push((i, weights[i]));
            } // Limit the work: beyond a few dozen clusters the tail is noise.
        }
        if seeds.len() > 64 {
            break;
        }
    }
    let best = seeds.iter().enumerate().max_by(|a, b| a.1.1.total_cmp(&b.1.1)).map_or(0, |(c, _)| c);
    out.clear();
    out.extend((0..weights.len()).filter(|&i| member_of[i] == best));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn systematic_resampling_copies_in_proportion_to_weight() {
        let mut rng = Rng::new(1);
        let w = [0.5, 0.25, 0.25, 0.0];
        let mut out = Vec::new();
        systematic(&w, &mut rng, &mut out);
        assert_eq!(out.len(), 4);
        assert_eq!(out.iter().filter(|&&i| i == 0).count(), 2);
        assert_eq!(out.iter().filter(|&&i| i == 1).count(), 1);
        assert!(!out.contains(&3), "a zero weight is never drawn");
    }

    #[test]
    fn adapted_resampling_keeps_only_the_near_best() {
        let mut keep = Vec::new();
        // 1/N = 0.25: kept are those within 0.25 of the best weight.
        adapted_keep(&[0.5, 0.3, 0.15, 0.05], &mut keep);
        assert_eq!(keep, [true, true, false, false]);
    }

    #[test]
    fn clustering_picks_the_heaviest_mode_not_the_highest_particle() {
        // One tall particle at 0, a broad mode of five at 10.
        let pos: [f64; 6] = [0.0, 10.0, 10.5, 9.5, 10.2, 9.8];
        let w = [0.3, 0.14, 0.14, 0.14, 0.14, 0.14];
        let (mut scratch, mut out) = (ClusterScratch::default(), Vec::new());
        heaviest_cluster(&w, |a, b| (pos[a] - pos[b]).abs() <= 2.0, &mut scratch, &mut out);
        assert_eq!(out, [1, 2, 3, 4, 5]);
        // The buffers are reused: a second, smaller set gives its own answer.
        heaviest_cluster(&w[..2], |a, b| (pos[a] - pos[b]).abs() <= 2.0, &mut scratch, &mut out);
        assert_eq!(out, [0]);
    }
}
