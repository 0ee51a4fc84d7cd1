//! One SISR particle filter over a state space (section 4.3): propagate with the transition,
//! weigh by the scores, then one of three things:
//!
//! - tracking (best score above the tracking threshold): estimate by the heaviest cluster (or
//!   the weighted mean), systematic resampling;
//! - searching (below it: not yet found, or lost after `lose_after_frames` frames in a row
//!   below it; until then a tracking filter goes on tracking): the adapted resampling of 4.3.1 keeps the
//!   particles near the best and respreads the rest (half around the best, half anywhere in
//!   the limits), which is both the automatic initialisation and the recovery;
//! - holding (after tracking, the best score below the zero-movement threshold, 4.3.5.1): the
//!   part is not moving, so the estimate stays, nothing is resampled and the particles go back
//!   to where they were before the transition.

use ww_model::config::{LikelihoodConfig, TransitionConfig};
use ww_model::rng::Rng;

use crate::likelihood::weights;
use crate::particles::{ClusterScratch, adapted_keep, heaviest_cluster, systematic};

/// A state space: sampling, the transition, distances and averages.
pub trait Space {
    /// A state.
    type State: Copy + std::fmt::Debug;
    /// The motion between two estimates (the transition's velocity).
    type Motion: Copy + std::fmt::Debug;
    /// What [`Self::distance`] reads of a state, worked out once a particle before the
    /// clustering compares the particles with the clusters' seeds (a bone's direction, say,
    /// rather than its rotation).
    type Key: Copy + std::fmt::Debug;

    /// The motion of a state that does not move.
    fn still(&self) -> Self::Motion;
    /// A state anywhere in the allowed set (initialisation).
    fn random(&self, rng: &mut Rng) -> Self::State;
    /// A state near `around` (respreading while searching).
    fn near(&self, around: &Self::State, rng: &mut Rng) -> Self::State;
    /// An explorer's state while tracking `estimate`: anywhere by default.
    fn explore(&self, _estimate: &Self::State, rng: &mut Rng) -> Self::State {
        self.random(rng)
    }
    /// The transition: the own motion scaled by noise, a share of the parent's motion, diffusion,
    /// and the limits (eq. 31 to 34).
    fn propagate(
        &self,
        s: &Self::State,
        own: &Self::Motion,
        parent: &Self::Motion,
        t: &TransitionConfig,
        rng: &mut Rng,
    ) -> Self::State;
    /// The motion from `from` to `to`.
    fn motion(&self, from: &Self::State, to: &Self::State) -> Self::Motion;
    /// A state's clustering key.
    fn key(&self, s: &Self::State) -> Self::Key;
    /// The distance of two states from their keys.
    fn key_distance(&self, a: &Self::Key, b: &Self::Key) -> f64;
    /// Whether two keys are within `radius`: `key_distance(a, b) <= radius`, the same answer
    /// (a space may find it without the whole distance).
    fn key_within(&self, a: &Self::Key, b: &Self::Key, radius: f64) -> bool {
        self.key_distance(a, b) <= radius
    }
    /// A distance for clustering.
    fn distance(&self, a: &Self::State, b: &Self::State) -> f64 {
        self.key_distance(&self.key(a), &self.key(b))
    }
    /// The cluster radius.
    fn cluster_radius(&self) -> f64;
    /// The weighted mean of some states (weights need not sum to one).
    fn mean(&self, states: &[Self::State], weights: &[f64], members: &[usize]) -> Self::State;
}

/// What the last update did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// Estimating and resampling.
    Tracking,
    /// Respreading until the best score passes the tracking threshold.
    Searching,
    /// Not moving: the estimate holds.
    Holding,
}

/// How the estimate is taken while tracking.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimate {
    /// Weighted mean of the heaviest cluster (4.3.4.2).
    Cluster,
    /// Weighted mean of all particles (4.3.3.2, whole-body scheme option).
    Mean,
}

/// A particle filter.
#[derive(Debug, Clone)]
pub struct Filter<S: Space> {
    /// The state space.
    pub space: S,
    particles: Vec<S::State>,
    before: Vec<S::State>,
    weights: Vec<f64>,
    /// The current estimate.
    pub estimate: S::State,
    last_estimate: S::State,
    /// The estimate's motion over the last frame.
    pub velocity: S::Motion,
    /// What the last update did.
    pub regime: Regime,
    /// Whether it has ever tracked (holding needs something to hold).
    pub ever_tracked: bool,
    /// Best score of the last update.
    pub best_score: f64,
    /// Tracking frames in a row whose best score was below the tracking threshold.
    poor_frames: u32,
    /// Times it went from tracking to searching.
    pub losses: u32,
    /// Best score to start tracking from a search (None: the tracking threshold), and the
    /// searching frames after which the tracking threshold does.
    pub acquire: Option<(f64, u32)>,
    /// The explorers form a swarm that searches beside the track: half of them are drawn
    /// around the best explorer of the last frame that lay away from the estimate, half
    /// anywhere (the search's own rule, 4.3.1, on a few particles), and they count from the
    /// frame after they were drawn: they take part in the resampling but not in that frame's
    /// estimate. For the root: a swarm climbs to a better place far faster than independent
    /// draws find it, and one lucky draw must not move the whole body.
    pub explorer_swarm: bool,
    /// The best explorer away from the estimate in the last update (the swarm's anchor).
    swarm_anchor: Option<S::State>,
    /// The explorers' stride in the last transition (0: none).
    explore_stride: usize,
    /// The weights the estimate uses when explorers wait.
    estimate_weights: Vec<f64>,
    /// The particles' clustering keys (reused).
    keys: Vec<S::Key>,
    searching_frames: u32,
    estimate_mode: Estimate,
    rng: Rng,
    /// The estimate when the frame began (for a velocity after [`Self::adopt_estimate`]).
    frame_start: S::State,
    indices: Vec<usize>,
    /// Where the last update's particles came from (identity when it did not resample).
    origin: Vec<usize>,
    keep: Vec<bool>,
    cluster: ClusterScratch,
    members: Vec<usize>,
}

impl<S: Space> Filter<S> {
    /// `n` particles spread over the whole space.
    pub fn new(space: S, n: usize, seed: u64, estimate_mode: Estimate) -> Self {
        let mut rng = Rng::new(seed);
        let particles: Vec<S::State> = (0..n.max(1)).map(|_| space.random(&mut rng)).collect();
        let estimate = particles[0];
        let velocity = space.still();
        Self {
            space,
            before: particles.clone(),
            weights: vec![1.0 / n.max(1) as f64; n.max(1)],
            particles,
            estimate,
            last_estimate: estimate,
            velocity,
            regime: Regime::Searching,
            ever_tracked: false,
            best_score: 0.0,
            poor_frames: 0,
            losses: 0,
            acquire: None,
            explorer_swarm: false,
            swarm_anchor: None,
            explore_stride: 0,
            estimate_weights: Vec::new(),
            keys: Vec::new(),
            searching_frames: 0,
            estimate_mode,
            rng,
            frame_start: estimate,
            indices: Vec::new(),
            origin: Vec::new(),
            keep: Vec::new(),
            cluster: ClusterScratch::default(),
            members: Vec::new(),
        }
    }

    /// The particles (after [`Self::propagate`]: the ones to score).
    pub fn particles(&self) -> &[S::State] {
        &self.particles
    }

    /// Replaces particle `i` (after the transition, before scoring): a proposal drawn from the
    /// data. Out of range does nothing.
    pub fn set_particle(&mut self, i: usize, state: S::State) {
        if let Some(p) = self.particles.get_mut(i) {
            *p = state;
        }
    }

    /// Whether the last update was tracking.
    pub fn tracking(&self) -> bool {
        self.regime == Regime::Tracking
    }

    /// The transition for every particle, with the parent's motion over the last frame; every
    /// `1 / explore_share`-th particle is drawn anywhere instead.
    pub fn propagate(&mut self, parent: &S::Motion, t: &TransitionConfig) {
        self.before.clone_from(&self.particles);
        self.frame_start = self.last_estimate;
        let own = if self.regime == Regime::Tracking { self.velocity } else { self.space.still() };
        self.explore_stride = Self::explore_stride(t);
        let anchor = if self.explorer_swarm { self.swarm_anchor } else { None };
        for (i, p) in self.particles.iter_mut().enumerate() {
            *p = if Self::is_explorer(i, t) {
                match anchor {
                    // Every other explorer climbs from the anchor.
                    Some(a) if (i / self.explore_stride).is_multiple_of(2) => self.space.near(&a, &mut self.rng),
                    _ => self.space.explore(&self.estimate, &mut self.rng),
                }
            } else {
                self.space.propagate(p, &own, parent, t, &mut self.rng)
            };
        }
    }

    /// Positions the transition draws anywhere (see [`Self::propagate`]).
    pub fn is_explorer(i: usize, t: &TransitionConfig) -> bool {
        let stride = Self::explore_stride(t);
        stride > 0 && i % stride == stride - 1
    }

    /// Every `stride`-th particle explores (0: none).
    fn explore_stride(t: &TransitionConfig) -> usize {
        if t.explore_share > 0.0 { (1.0 / t.explore_share).round().max(1.0) as usize } else { 0 }
    }

    /// Draws the particles at the explorer positions anywhere (the partner filter of a
    /// partitioned pair explores together with this one).
    pub fn explore_with(&mut self, t: &TransitionConfig) {
        for i in 0..self.particles.len() {
            if Self::is_explorer(i, t) {
                self.particles[i] = self.space.random(&mut self.rng);
            }
        }
    }

    /// Reorders the particles as a partner filter's resampling did (partitioned sampling: a
    /// pair's halves travel together). `origin` holds, per new position, the old one.
    pub fn follow(&mut self, origin: &[usize]) {
        if origin.len() != self.particles.len() {
            return;
        }
        self.before.clear();
        self.before.extend(origin.iter().map(|&i| self.particles[i]));
        std::mem::swap(&mut self.particles, &mut self.before);
    }

    /// Per position after the last update, the position it was resampled from.
    pub fn origin(&self) -> &[usize] {
        &self.origin
    }

    /// The last update's normalised weights and its estimate's members (before resampling).
    pub fn last_weights(&self) -> (&[f64], &[usize]) {
        (&self.weights, &self.members)
    }

    /// Replaces the estimate by the weighted mean of `members` of the current particles, with
    /// a partner filter's last weights (which say more, having seen the whole limb). Call
    /// before [`Self::follow`], while the particles are still in the partner's order.
    pub fn adopt_estimate(&mut self, weights: &[f64], members: &[usize]) {
        if members.is_empty() || weights.len() != self.particles.len() {
            return;
        }
        self.estimate = self.space.mean(&self.particles, weights, members);
        if self.regime == Regime::Tracking {
            self.velocity = self.space.motion(&self.frame_start, &self.estimate);
        }
        self.last_estimate = self.estimate;
    }

    /// Weighs the particles by their scores and updates the estimate (see the module doc).
    pub fn update(&mut self, scores: &[f64], cfg: &LikelihoodConfig) -> Regime {
        self.update_judged(scores, scores, cfg)
    }

    /// [`Self::update`] with the tracking and zero-movement thresholds reading `judged` (one
    /// per particle) at the best-scored particle instead of the best score itself: for scores
    /// that carry a factor relative to the round's best (the arms' overlap), which says how
    /// the particles rank but not how well the best one fits.
    pub fn update_judged(&mut self, scores: &[f64], judged: &[f64], cfg: &LikelihoodConfig) -> Regime {
        let top = weights(scores, cfg.beta, &mut self.weights);
        let best = judged.get(self.best_index()).copied().unwrap_or(top);
        self.best_score = best;
        self.origin.clear();
        self.origin.extend(0..self.particles.len());
        let was_tracking = self.regime == Regime::Tracking;
        if self.ever_tracked && best < cfg.zero_movement_threshold && self.regime != Regime::Searching {
            self.members.clear();
            self.particles.clone_from(&self.before);
            self.velocity = self.space.still();
            self.regime = Regime::Holding;
            return self.regime;
        }
        // Hysteresis: from a search, tracking starts at the acquire threshold (or the tracking
        // threshold once the search has gone on long enough).
        let searching = self.regime == Regime::Searching;
        let threshold = match self.acquire {
            Some((acquire, patience)) if searching && self.searching_frames < patience => acquire,
            _ => cfg.tracking_threshold,
        };
        // A track is lost only after `lose_after_frames` frames in a row below the threshold:
        // one poor frame (a limb passing in front of the body) otherwise respread the particles
        // of an arm that was right, and the next estimate jumped (gestures frame 1058: 2.6 cm
        // off, then 44 cm).
        let below = best < threshold;
        let grace = below && !searching && self.poor_frames + 1 < cfg.lose_after_frames;
        self.poor_frames = if below && !searching { self.poor_frames + 1 } else { 0 };
        if below && !grace {
            self.poor_frames = 0;
            // Counts the searching frames in a row that passed the tracking threshold.
            let passed = searching && best >= cfg.tracking_threshold;
            self.searching_frames = if passed { self.searching_frames.saturating_add(1) } else { 0 };
            if self.regime != Regime::Searching {
                // Tracking or holding, now searching: a lost track.
                self.losses += 1;
            }
            self.regime = Regime::Searching;
            let best_i = self.best_index();
            self.members.clear();
            self.members.push(best_i);
            self.estimate = self.particles[best_i];
            self.velocity = self.space.still();
            self.last_estimate = self.estimate;
            self.note_swarm();
            adapted_keep(&self.weights, &mut self.keep);
            let anchor = self.particles[best_i];
            for (i, p) in self.particles.iter_mut().enumerate() {
                if !self.keep[i] {
                    *p = if i % 2 == 0 {
                        self.space.near(&anchor, &mut self.rng)
                    } else {
                        self.space.random(&mut self.rng)
                    };
                }
            }
            return self.regime;
        }
        self.regime = Regime::Tracking;
        self.searching_frames = 0;
        self.ever_tracked = true;
        let stride = self.explore_stride;
        let estimate_weights = if self.explorer_swarm && stride > 0 && self.weights.len() >= stride {
            self.estimate_weights.clone_from(&self.weights);
            for w in self.estimate_weights.iter_mut().skip(stride - 1).step_by(stride) {
                *w = 0.0;
            }
            &self.estimate_weights
        } else {
            &self.weights
        };
        self.estimate = match self.estimate_mode {
            Estimate::Cluster => {
                let space = &self.space;
                self.keys.clear();
                self.keys.extend(self.particles.iter().map(|p| space.key(p)));
                let keys = &self.keys;
                let radius = space.cluster_radius();
                heaviest_cluster(
                    estimate_weights,
                    |a, b| space.key_within(&keys[a], &keys[b], radius),
                    &mut self.cluster,
                    &mut self.members,
                );
                self.space.mean(&self.particles, estimate_weights, &self.members)
            }
            Estimate::Mean => {
                self.members.clear();
                self.members.extend(0..self.particles.len());
                self.space.mean(&self.particles, estimate_weights, &self.members)
            }
        };
        self.velocity =
            if was_tracking { self.space.motion(&self.last_estimate, &self.estimate) } else { self.space.still() };
        self.last_estimate = self.estimate;
        self.note_swarm();
        systematic(&self.weights, &mut self.rng, &mut self.indices);
        self.origin.clone_from(&self.indices);
        self.before.clear();
        self.before.extend(self.indices.iter().map(|&i| self.particles[i]));
        std::mem::swap(&mut self.particles, &mut self.before);
        self.regime
    }

    /// Keeps the best scored explorer that lies away from the estimate as the swarm's anchor
    /// (none when every explorer is near it: the swarm then starts anew anywhere).
    fn note_swarm(&mut self) {
        let stride = self.explore_stride;
        if !self.explorer_swarm || stride == 0 {
            return;
        }
        let away = 3.0 * self.space.cluster_radius();
        let mut best: Option<(f64, usize)> = None;
        for i in (stride - 1..self.particles.len()).step_by(stride) {
            let w = self.weights[i];
            if best.is_none_or(|(b, _)| w > b) && self.space.distance(&self.particles[i], &self.estimate) > away {
                best = Some((w, i));
            }
        }
        self.swarm_anchor = best.map(|(_, i)| self.particles[i]);
    }

    fn best_index(&self) -> usize {
        self.weights.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map_or(0, |(i, _)| i)
    }

    /// Puts a state in as the estimate (tests).
    pub fn seed_estimate(&mut self, s: S::State) {
        self.estimate = s;
        self.last_estimate = s;
        for p in &mut self.particles {
            *p = self.space.near(&s, &mut self.rng);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line from 0 to 100: the smallest space the filter mechanics can be seen on.
    #[derive(Debug, Clone, Copy)]
    struct Line;

    impl Space for Line {
        type State = f64;
        type Motion = f64;
        type Key = f64;
        fn still(&self) -> f64 {
            0.0
        }
        fn random(&self, rng: &mut Rng) -> f64 {
            100.0 * rng.uniform()
        }
        fn near(&self, around: &f64, rng: &mut Rng) -> f64 {
            (around + 2.0 * rng.normal()).clamp(0.0, 100.0)
        }
        fn propagate(&self, s: &f64, own: &f64, parent: &f64, t: &TransitionConfig, rng: &mut Rng) -> f64 {
            let v = own * (1.0 + t.velocity_sigma * rng.normal()) + t.parent_share * parent;
            (s + v + t.swing_diffusion_deg * rng.normal()).clamp(0.0, 100.0)
        }
        fn motion(&self, from: &f64, to: &f64) -> f64 {
            to - from
        }
        fn key(&self, s: &f64) -> f64 {
            *s
        }
        fn key_distance(&self, a: &f64, b: &f64) -> f64 {
            (a - b).abs()
        }
        fn cluster_radius(&self) -> f64 {
            3.0
        }
        fn mean(&self, states: &[f64], weights: &[f64], members: &[usize]) -> f64 {
            let w: f64 = members.iter().map(|&i| weights[i]).sum();
            members.iter().map(|&i| states[i] * weights[i]).sum::<f64>() / w
        }
    }

    fn transition() -> TransitionConfig {
        TransitionConfig {
            velocity_sigma: 0.2,
            parent_share: 0.0,
            swing_diffusion_deg: 0.5,
            explore_share: 0.0,
            ..TransitionConfig::default()
        }
    }

    /// Thresholds on the test scores' scale; a track is lost at the first poor frame.
    fn likelihood() -> LikelihoodConfig {
        LikelihoodConfig {
            tracking_threshold: 0.8,
            zero_movement_threshold: 0.3,
            lose_after_frames: 1,
            ..LikelihoodConfig::default()
        }
    }

    #[test]
    fn a_track_is_lost_only_after_the_configured_poor_frames_in_a_row() {
        let t = transition();
        let lik = LikelihoodConfig { lose_after_frames: 2, ..likelihood() };
        let mut f = Filter::new(Line, 200, 4, Estimate::Cluster);
        f.seed_estimate(40.0);
        let step = |f: &mut Filter<Line>, height: f64| {
            f.propagate(&0.0, &t);
            let s = scores(f, 40.0, height);
            f.update(&s, &lik)
        };
        for _ in 0..5 {
            step(&mut f, 1.0);
        }
        // One poor frame (between the thresholds) keeps the track and its estimate...
        assert_eq!(step(&mut f, 0.5), Regime::Tracking);
        assert!((f.estimate - 40.0).abs() < 2.0, "{}", f.estimate);
        // ...and a good one after it starts the count again.
        assert_eq!(step(&mut f, 1.0), Regime::Tracking);
        assert_eq!(step(&mut f, 0.5), Regime::Tracking);
        assert_eq!(f.losses, 0);
        // Two in a row lose it.
        assert_eq!(step(&mut f, 0.5), Regime::Searching);
        assert_eq!(f.losses, 1);
        // Searching, a poor frame is no grace: the search goes on.
        assert_eq!(step(&mut f, 0.5), Regime::Searching);
        assert_eq!(f.losses, 1);
    }

    /// A score peaked at `at`: 1 there, falling off over some 5 units.
    fn scores(f: &Filter<Line>, at: f64, height: f64) -> Vec<f64> {
        f.particles().iter().map(|p| height * (-((p - at) / 5.0).powi(2)).exp()).collect()
    }

    #[test]
    fn the_thresholds_read_the_judged_score_of_the_best_particle() {
        let (t, lik) = (transition(), likelihood());
        let mut judged_filter = Filter::new(Line, 200, 5, Estimate::Cluster);
        judged_filter.seed_estimate(40.0);
        let mut plain = judged_filter.clone();
        for _ in 0..5 {
            for f in [&mut judged_filter, &mut plain] {
                f.propagate(&0.0, &t);
                let s = scores(f, 40.0, 1.0);
                f.update(&s, &lik);
            }
        }
        assert!(judged_filter.tracking() && plain.tracking());
        // One round where every combined score is scaled down to 0.6 of the part score (the
        // arms' overlap relative to an outlier that overlaps more): the ranking is unchanged,
        // and the part score of the best particle (1.0 at the target) keeps the track.
        for f in [&mut judged_filter, &mut plain] {
            f.propagate(&0.0, &t);
        }
        let parts = scores(&judged_filter, 40.0, 1.0);
        let combined: Vec<f64> = parts.iter().map(|s| s * 0.6).collect();
        assert_eq!(judged_filter.update_judged(&combined, &parts, &lik), Regime::Tracking);
        assert!(judged_filter.best_score > 0.9, "{}", judged_filter.best_score);
        assert!((judged_filter.estimate - 40.0).abs() < 2.0, "{}", judged_filter.estimate);
        let combined: Vec<f64> = scores(&plain, 40.0, 0.6);
        assert_eq!(plain.update(&combined, &lik), Regime::Searching);
        assert_eq!((judged_filter.losses, plain.losses), (0, 1));
        // A judged score that is poor itself still loses the track.
        judged_filter.propagate(&0.0, &t);
        let parts = scores(&judged_filter, 40.0, 0.5);
        assert_eq!(judged_filter.update_judged(&parts, &parts, &lik), Regime::Searching);
    }

    #[test]
    fn finds_the_target_by_itself_then_follows_its_motion() {
        let (t, lik) = (transition(), likelihood());
        let mut f = Filter::new(Line, 200, 7, Estimate::Cluster);
        // Initialisation: no prior, the adapted resampling spreads until it finds 70.
        let mut frames = 0;
        while f.regime != Regime::Tracking {
            f.propagate(&0.0, &t);
            let s = scores(&f, 70.0, 1.0);
            f.update(&s, &lik);
            frames += 1;
            assert!(frames < 30, "found within 30 frames");
        }
        assert!((f.estimate - 70.0).abs() < 3.0, "{}", f.estimate);
        // A target moving 1 unit a frame: the velocity term keeps up.
        for k in 1..=20 {
            f.propagate(&0.0, &t);
            let s = scores(&f, 70.0 + f64::from(k), 1.0);
            f.update(&s, &lik);
        }
        assert_eq!(f.regime, Regime::Tracking);
        assert!((f.estimate - 90.0).abs() < 2.0, "{}", f.estimate);
        assert!((f.velocity - 1.0).abs() < 0.6, "velocity {}", f.velocity);
    }

    #[test]
    fn a_search_starts_tracking_at_the_acquire_threshold_and_keeps_it_down_to_the_tracking_one() {
        let (t, lik) = (transition(), likelihood());
        let search = |acquire: Option<(f64, u32)>, height: f64| {
            let mut f = Filter::new(Line, 200, 5, Estimate::Cluster);
            f.acquire = acquire;
            let mut frames = 0;
            while f.regime != Regime::Tracking && frames < 60 {
                f.propagate(&0.0, &t);
                let s = scores(&f, 30.0, height);
                f.update(&s, &lik);
                frames += 1;
            }
            (f, frames)
        };
        // A target scoring 0.85 at best: above the tracking threshold (0.8), below the acquire
        // threshold (0.9). Without hysteresis it is taken at once; with it, only after the
        // patience of 10 frames that pass the tracking threshold.
        let (_, plain) = search(None, 0.85);
        let (f, patient) = search(Some((0.9, 10)), 0.85);
        assert_eq!(f.regime, Regime::Tracking);
        assert!(plain < 10 && patient >= 10 + plain, "{plain} frames without, {patient} with");
        assert!((f.estimate - 30.0).abs() < 3.0, "{}", f.estimate);
        // A target that reaches the acquire threshold is taken as soon as it does.
        let (mut f, frames) = search(Some((0.9, 10)), 1.0);
        assert!(frames < 10, "{frames}");
        // Once tracking, a score between the thresholds keeps the track.
        for _ in 0..5 {
            f.propagate(&0.0, &t);
            let s = scores(&f, 30.0, 0.85);
            assert_eq!(f.update(&s, &lik), Regime::Tracking);
        }
        assert_eq!(f.losses, 0);
    }

    #[test]
    fn zero_movement_holds_and_a_lost_track_searches_again() {
        let (t, lik) = (transition(), likelihood());
        let mut f = Filter::new(Line, 200, 3, Estimate::Cluster);
        f.seed_estimate(40.0);
        for _ in 0..5 {
            f.propagate(&0.0, &t);
            let s = scores(&f, 40.0, 1.0);
            f.update(&s, &lik);
        }
        assert!(f.tracking());
        // The feature vanishes (a still user under a motion feature): the estimate holds and
        // the particles go back to where they were.
        let held = f.estimate;
        let before: Vec<f64> = f.particles().to_vec();
        f.propagate(&0.0, &t);
        let s = scores(&f, 40.0, 0.1);
        assert_eq!(f.update(&s, &lik), Regime::Holding);
        assert_eq!((f.estimate, f.velocity), (held, 0.0));
        assert_eq!(f.particles(), &before[..]);
        // Between the thresholds: the track is lost, and the particles far below the best
        // (the adapted resampling's 1/N) are respread, half near the best, half anywhere.
        f.propagate(&0.0, &t);
        let s: Vec<f64> = f.particles().iter().map(|p| 0.5 * (-((p - 40.0) / 0.3).powi(2)).exp()).collect();
        assert_eq!(f.update(&s, &lik), Regime::Searching);
        assert_eq!(f.losses, 1);
        let far = f.particles().iter().filter(|p| (*p - 40.0).abs() > 10.0).count();
        assert!(far > 50, "half the respread particles go anywhere: {far} of 200 far");
    }

    #[test]
    fn the_heaviest_cluster_wins_over_the_best_particle_and_runs_repeat() {
        let lik = likelihood();
        let run = || {
            let mut f = Filter::new(Line, 300, 11, Estimate::Cluster);
            f.propagate(&0.0, &transition());
            // A broad mode at 30 and a narrow, slightly higher one at 80.
            let s: Vec<f64> = f
                .particles()
                .iter()
                .map(|p| (0.95 * (-((p - 30.0) / 8.0).powi(2)).exp()).max((-((p - 80.0) / 0.3).powi(2)).exp()))
                .collect();
            f.update(&s, &LikelihoodConfig { beta: 5.0, ..lik });
            f.estimate
        };
        let e = run();
        assert!((e - 30.0).abs() < 3.0, "the broad mode carries more weight: {e}");
        assert_eq!(e, run(), "same seed, same result");
    }

    #[test]
    fn a_swarm_leaves_a_wrong_place_for_a_better_one_a_frame_after_finding_it() {
        let lik = likelihood();
        // A wrong place at 20 (0.85) and the right one at 80 (1.0).
        let bimodal = |f: &Filter<Line>| -> Vec<f64> {
            let g = |p: f64, at: f64| (-((p - at) / 3.0).powi(2)).exp();
            f.particles().iter().map(|&p| (0.85 * g(p, 20.0)).max(g(p, 80.0))).collect()
        };
        let run = |share: f64| {
            let t = TransitionConfig { explore_share: share, ..transition() };
            let mut f = Filter::new(Line, 200, 9, Estimate::Cluster);
            f.explorer_swarm = true;
            f.seed_estimate(20.0);
            let mut found = None;
            for frame in 0..90 {
                f.propagate(&0.0, &t);
                let s = bimodal(&f);
                let before = f.estimate;
                // The first frame an explorer is the best particle: the estimate stays.
                let best = (0..s.len()).max_by(|&a, &b| s[a].total_cmp(&s[b])).unwrap_or(0);
                let explorer_first = found.is_none() && Filter::<Line>::is_explorer(best, &t) && s[best] > 0.9;
                f.update(&s, &lik);
                if explorer_first {
                    assert!((f.estimate - before).abs() < 5.0, "moved with the explorer: {before} -> {}", f.estimate);
                    found = Some(frame);
                }
                if (f.estimate - 80.0).abs() < 3.0 {
                    return (Some(frame), found);
                }
            }
            (None, found)
        };
        assert_eq!(run(0.0).0, None, "without explorers the wrong place holds");
        let (moved, found) = run(0.05);
        let (moved, found) = (moved.expect("the swarm finds the better place"), found.expect("an explorer found it"));
        assert!(moved > found && moved <= found + 3, "found at {found}, moved at {moved}");
    }

    #[test]
    fn a_partner_follows_the_resampling_and_explorers_are_spread() {
        let (t, lik) = (transition(), likelihood());
        let mut a = Filter::new(Line, 100, 1, Estimate::Cluster);
        let mut b = Filter::new(Line, 100, 2, Estimate::Cluster);
        // Pair i of a and b is one hypothesis; b's halves are tagged by their index.
        let tags: Vec<f64> = b.particles().to_vec();
        a.propagate(&0.0, &t);
        let s = scores(&a, 50.0, 1.0);
        a.update(&s, &lik);
        b.follow(a.origin());
        for (k, &o) in a.origin().iter().enumerate() {
            assert_eq!(b.particles()[k], tags[o]);
        }
        let t = TransitionConfig { explore_share: 0.1, ..t };
        let explorers = (0..100).filter(|&i| Filter::<Line>::is_explorer(i, &t)).count();
        assert_eq!(explorers, 10);
    }
}
