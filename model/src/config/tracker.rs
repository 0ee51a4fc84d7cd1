//! The tracker's parameters in booth.toml (`[tracker]`). The particle filters read them; the
//! meaning of each is documented in docs/tracker.md.

use serde::{Deserialize, Serialize};

/// Which particle-filter scheme runs (section 4.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Chained filters: root, then both shoulders, then both elbows (the thesis's winner).
    #[default]
    Decomposed,
    /// One filter over the whole upper body, with occlusion and `L_body` (scheme A).
    Whole,
}

/// How the whole-body filter takes its estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WholeEstimate {
    /// The weighted mean of all particles (4.3.3.2).
    #[default]
    Mean,
    /// The weighted mean of the heaviest cluster of local maxima (4.3.4.2).
    Cluster,
}

/// Particles per filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleCounts {
    /// Root filter (head centre and torso yaw).
    pub root: usize,
    /// Each shoulder filter.
    pub shoulder: usize,
    /// Each elbow filter.
    pub elbow: usize,
    /// The whole-body filter.
    pub whole: usize,
}

impl ParticleCounts {
    /// `n` particles for every part's filter, three times as many for the whole-body filter
    /// (which covers all parts at once).
    pub fn per_part(n: usize) -> Self {
        Self { root: n, shoulder: n, elbow: n, whole: 3 * n }
    }
}

impl Default for ParticleCounts {
    fn default() -> Self {
        Self::per_part(500)
    }
}

/// How raw counts become a score in 0..1 and weights (docs/tracker.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LikelihoodConfig {
    /// Sharpening: weights are `exp(beta * (score - best score))`.
    pub beta: f64,
    /// Exponent of `L_edge`, matched boundary / boundary.
    #[serde(default = "one")]
    pub edge_weight: f64,
    /// What a part's inside should hold: no feature (edge plugins, the thesis's `L_notinside`)
    /// or feature region (region plugins such as the silhouette, `L_inside`).
    #[serde(default)]
    pub interior: Interior,
    /// Exponent of the interior term.
    #[serde(default = "half")]
    pub interior_weight: f64,
    /// Exponent of the whole-body term `L_body` (feature pixels the body explains).
    #[serde(default = "half")]
    pub body_weight: f64,
    /// Exponent of an arm hypothesis's overlap with the feature region (intersection over
    /// union of head, shoulders and the arm with the region) in the decomposed scheme; 0
    /// scores the arm's outline and inside only, as the thesis did.
    #[serde(default = "one")]
    pub overlap_weight: f64,
    /// Exponent of an arm hypothesis's clearance from the other arm's estimate in the
    /// decomposed scheme (axis distance over the sum of radii, capped at 1: limbs may touch but
    /// not pass through each other); 0 lets an arm lie on the other's outline.
    #[serde(default = "one")]
    pub clearance_weight: f64,
    /// Best score above which the filter counts as tracking (the thesis's 1.7 on its scale).
    pub tracking_threshold: f64,
    /// Best score below which a part counts as not moving and holds (the thesis's 1.2).
    pub zero_movement_threshold: f64,
    /// Best score the root (head and shoulders) must reach to start tracking from a search; it
    /// keeps tracking down to `tracking_threshold`. A first hit just above the tracking
    /// threshold is often a wrong place the search would have left a few frames later.
    #[serde(default = "root_acquire")]
    pub root_acquire_threshold: f64,
    /// Searching frames after which the root starts tracking at `tracking_threshold` even if
    /// it never reached `root_acquire_threshold` (features too poor for it).
    #[serde(default = "acquire_patience")]
    pub acquire_patience_frames: u32,
    /// Exponent of the root's "nothing above the head" term: `1 - feature share` inside a
    /// head-sized ellipsoid right above the head. A head and shoulders placed too low (the
    /// head on the neck, the shoulders on the chest) lie in the silhouette as well as the
    /// right place does; only the right place has no person above it. 0 turns it off.
    #[serde(default = "half")]
    pub root_above_weight: f64,
    /// Whole-body rounds (the arms, the whole-body scheme): how much a boundary pixel hidden
    /// by a nearer part counts as unmatched, `L_edge = matched / (visible + w hidden)`. At 0
    /// a hypothesis that hides a limb behind the body is judged by the few edges left in
    /// view, so hiding costs nothing (all three cameras are in front of the user).
    #[serde(default = "one")]
    pub occluded_weight: f64,
    /// Frames in a row a tracking filter's best score must stay below `tracking_threshold`
    /// before the track counts as lost and the search starts (1: at once, as the thesis).
    #[serde(default = "lose_after")]
    pub lose_after_frames: u32,
    /// Standard deviation, degrees, of a Gaussian prior on the torso's yaw about facing the
    /// screen (yaw 0), in the root's weights only (not its thresholds, not its explorers,
    /// docs/tracker.md "Torso yaw prior"): each root particle's score less
    /// `(yaw / sigma)^2 / (2 beta)`, so its weight is multiplied by `exp(-(yaw / sigma)^2 / 2)`.
    /// Where the head and shoulders say little about the turn (fists in front of the face),
    /// the yaw no longer drifts on its velocity to the bound. 0 turns it off.
    #[serde(default = "root_yaw_prior")]
    pub root_yaw_prior_deg: f64,
    /// The same prior on the torso's sideways lean (with `[tracker] torso_side_lean`): most of
    /// the time a user stands upright, and the head and shoulders alone trade a sway of the
    /// head against a lean. 0 turns it off.
    #[serde(default = "root_side_lean_prior")]
    pub root_side_lean_prior_deg: f64,
}

fn root_yaw_prior() -> f64 {
    45.0
}

fn root_side_lean_prior() -> f64 {
    10.0
}

fn lose_after() -> u32 {
    2
}

fn root_acquire() -> f64 {
    0.5
}
fn acquire_patience() -> u32 {
    30
}

/// The interior term of a part's score.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interior {
    /// `L_notinside` = interior without feature / interior: a limb's inside is free of edges
    /// (motion-edge, hough-lines; the thesis).
    Empty,
    /// `L_inside` = interior with feature / interior: a limb lies inside the silhouette.
    #[default]
    Filled,
}

impl Interior {
    /// The natural term for a shipped plugin's features (None for an unknown plugin).
    pub fn for_plugin(name: &str) -> Option<Self> {
        match name {
            "motion-edge" | "hough-lines" => Some(Self::Empty),
            "silhouette" => Some(Self::Filled),
            _ => None,
        }
    }
}

fn one() -> f64 {
    1.0
}
fn half() -> f64 {
    0.5
}

impl Default for LikelihoodConfig {
    fn default() -> Self {
        Self {
            beta: 30.0,
            edge_weight: 1.0,
            interior: Interior::Filled,
            interior_weight: 0.5,
            body_weight: 0.5,
            overlap_weight: 1.0,
            clearance_weight: one(),
            tracking_threshold: 0.35,
            zero_movement_threshold: 0.12,
            root_acquire_threshold: root_acquire(),
            acquire_patience_frames: acquire_patience(),
            root_above_weight: 0.5,
            occluded_weight: one(),
            lose_after_frames: lose_after(),
            root_yaw_prior_deg: root_yaw_prior(),
            root_side_lean_prior_deg: root_side_lean_prior(),
        }
    }
}

/// The transition (section 4.3.2): velocity from the last two estimates, scaled by Gaussian
/// noise, a share of the parent's velocity, and a small diffusion so a still filter keeps a
/// spread.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransitionConfig {
    /// Standard deviation of the velocity's scale (the thesis's V, around 1). 0.7 by default
    /// (the thesis: a variance of 1, "a complete acceleration or deceleration"): at 0.5 few
    /// particles kept up with a motion that stops or turns back within a frame or two, such as
    /// a boxer's punches and turns (docs/tracker.md, "The velocity's spread").
    pub velocity_sigma: f64,
    /// Mean share of the parent joint's velocity (the thesis's H).
    pub parent_share: f64,
    /// Diffusion of joint swings per frame, degrees.
    pub swing_diffusion_deg: f64,
    /// Diffusion of the head position per frame, mm.
    pub position_diffusion_mm: f64,
    /// Diffusion of the torso yaw per frame, degrees.
    pub yaw_diffusion_deg: f64,
    /// Diffusion of the torso's forward lean per frame, degrees.
    #[serde(default = "default_lean_diffusion")]
    pub lean_diffusion_deg: f64,
    /// Share of each arm filter's (and the whole-body filter's) particles drawn anywhere in the
    /// allowed set every frame instead of from the transition, so a better-scoring place
    /// elsewhere is found even while the filter tracks a wrong one (0 is the thesis's filter;
    /// the root has its own share).
    #[serde(default = "default_explore")]
    pub explore_share: f64,
    /// Share of the root's (head and shoulders) particles drawn anywhere in the booth every
    /// frame while it tracks. A root that locked on a wrong place is found wrong when an
    /// explorer scores better elsewhere: resampling then moves particles there, and the
    /// estimate follows a frame later, once those copies scored well too (a single explorer
    /// never moves the estimate by itself). 0.05 by default: without it tai-chi seed 3 kept
    /// its head on the neck, 30 cm off, for the whole run (docs/tracker.md).
    #[serde(default = "default_root_explore")]
    pub root_explore_share: f64,
    /// Diffusion of a shoulder joint's offset per frame, mm (with `[tracker] shoulder_offset`).
    #[serde(default = "default_shoulder_offset_diffusion")]
    pub shoulder_offset_diffusion_mm: f64,
    /// Share of a shoulder joint's offset taken back toward the model's place per frame.
    #[serde(default = "default_shoulder_offset_return")]
    pub shoulder_offset_return: f64,
}

fn default_lean_diffusion() -> f64 {
    2.0
}
fn default_explore() -> f64 {
    0.1
}
fn default_root_explore() -> f64 {
    0.05
}
fn default_shoulder_offset_diffusion() -> f64 {
    8.0
}
fn default_shoulder_offset_return() -> f64 {
    0.1
}

impl Default for TransitionConfig {
    fn default() -> Self {
        Self {
            velocity_sigma: 0.7,
            parent_share: 0.3,
            swing_diffusion_deg: 4.0,
            position_diffusion_mm: 12.0,
            yaw_diffusion_deg: 2.0,
            lean_diffusion_deg: default_lean_diffusion(),
            explore_share: default_explore(),
            root_explore_share: default_root_explore(),
            shoulder_offset_diffusion_mm: default_shoulder_offset_diffusion(),
            shoulder_offset_return: default_shoulder_offset_return(),
        }
    }
}

/// `[tracker.proposals]`: hand proposals from the silhouettes' hull (docs/tracker.md, "Hand
/// proposals"). Region features only (`likelihood.interior = "filled"`); the decomposed scheme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProposalConfig {
    /// Share of each arm filter's particles drawn every frame with the hand at a place of the
    /// hull the estimate leaves unexplained, taken from the explorers (`transition.explore_share`
    /// caps it); 0 turns the hull probe off.
    #[serde(default = "default_proposal_share")]
    pub share: f64,
    /// Size of the hull probe's cells, mm: one scoring round of spheres this wide on a grid
    /// around the torso, within an arm's reach of a shoulder.
    #[serde(default = "default_cell")]
    pub cell_mm: f64,
    /// Below 1, the probe runs only on frames after one where an arm filter was not tracking
    /// or its best in-view score was below this: faster (the probe is more parts than the
    /// root's round), less accurate (docs/tracker.md, "Hand proposals"). 1 (the default)
    /// probes every frame.
    #[serde(default = "default_probe_below")]
    pub probe_below: f64,
}

fn default_proposal_share() -> f64 {
    0.05
}
fn default_probe_below() -> f64 {
    1.0
}
fn default_cell() -> f64 {
    100.0
}

impl Default for ProposalConfig {
    fn default() -> Self {
        Self { share: default_proposal_share(), cell_mm: default_cell(), probe_below: default_probe_below() }
    }
}

/// `[tracker]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackerConfig {
    /// Filter scheme.
    #[serde(default)]
    pub scheme: Scheme,
    /// The whole-body scheme's estimate.
    #[serde(default)]
    pub whole_estimate: WholeEstimate,
    /// Seed of the filters' random numbers (runs are reproducible).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// How long a scoring round waits for the cameras, ms; late cameras are left out.
    #[serde(default = "default_deadline")]
    pub round_deadline_ms: u64,
    /// Particles per filter.
    #[serde(default)]
    pub particles: ParticleCounts,
    /// Likelihood shaping.
    #[serde(default)]
    pub likelihood: LikelihoodConfig,
    /// The transition function.
    #[serde(default)]
    pub transition: TransitionConfig,
    /// Estimate the user's segment lengths online once tracking is stable.
    #[serde(default = "yes")]
    pub estimate_lengths: bool,
    /// Track the torso's forward lean (the neck and shoulders behind a head held forward) as
    /// part of the root; off, the root is the thesis's upright torso (docs/tracker.md, "Torso
    /// lean").
    #[serde(default = "yes")]
    pub torso_lean: bool,
    /// Track the torso's sideways lean too (the neck and shoulders swung out under a head
    /// swayed over the hips, the shoulder line rolled with them; docs/tracker.md, "Sideways lean").
    #[serde(default = "yes")]
    pub torso_side_lean: bool,
    /// Score the root with a chest ellipsoid below the shoulders too (pooled with the head and
    /// shoulders): the trunk's outline tells a turn of the torso from a roll of the shoulder
    /// line (docs/tracker.md, "Chest"). The decomposed scheme only.
    #[serde(default = "yes")]
    pub root_chest: bool,
    /// Let each shoulder joint move off the model's place (forward and back, up and down, a
    /// little sideways) with its arm, placed by the arm's scores: the shoulder girdle's give,
    /// and the torso's turn the root sees only weakly (docs/tracker.md, "Shoulder offsets").
    /// Off is the thesis's model: the joints fixed to the torso (eq. 20).
    #[serde(default = "yes")]
    pub shoulder_offset: bool,
    /// Hand proposals from the silhouettes' hull.
    #[serde(default)]
    pub proposals: ProposalConfig,
    /// One Euro smoothing of the published points: minimum cutoff, Hz.
    #[serde(default = "default_min_cutoff")]
    pub smoothing_min_cutoff_hz: f64,
    /// One Euro smoothing: speed coefficient.
    #[serde(default = "default_beta")]
    pub smoothing_beta: f64,
}

fn yes() -> bool {
    true
}
fn default_min_cutoff() -> f64 {
    1.5
}
fn default_beta() -> f64 {
    0.02
}

fn default_seed() -> u64 {
    1
}

fn default_deadline() -> u64 {
    // With 25 ms the demo on a loaded 2-core machine left every camera out of every round.
    100
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            scheme: Scheme::default(),
            whole_estimate: WholeEstimate::default(),
            seed: default_seed(),
            round_deadline_ms: default_deadline(),
            particles: ParticleCounts::default(),
            likelihood: LikelihoodConfig::default(),
            transition: TransitionConfig::default(),
            estimate_lengths: true,
            torso_lean: true,
            torso_side_lean: true,
            root_chest: true,
            shoulder_offset: true,
            proposals: ProposalConfig::default(),
            smoothing_min_cutoff_hz: default_min_cutoff(),
            smoothing_beta: default_beta(),
        }
    }
}

impl TrackerConfig {
    /// Checks ranges; the error names the field.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let p = &self.particles;
        for (name, n) in [
            ("particles.root", p.root),
            ("particles.shoulder", p.shoulder),
            ("particles.elbow", p.elbow),
            ("particles.whole", p.whole),
        ] {
            if n == 0 || n > 100_000 {
                return Err((name, format!("{n} particles: use 1 to 100000")));
            }
        }
        if p.shoulder != p.elbow {
            // Partitioned sampling pairs shoulder particle i with elbow particle i.
            return Err((
                "particles.elbow",
                format!("{} elbow particles but {} shoulder particles: the two must be equal", p.elbow, p.shoulder),
            ));
        }
        if self.round_deadline_ms == 0 || self.round_deadline_ms > 10_000 {
            return Err(("round_deadline_ms", format!("{} ms: use 1 to 10000", self.round_deadline_ms)));
        }
        let l = &self.likelihood;
        if !(l.beta > 0.0 && l.beta.is_finite()) {
            return Err(("likelihood.beta", format!("{} must be above 0", l.beta)));
        }
        if !(l.zero_movement_threshold.is_finite() && l.tracking_threshold.is_finite())
            || l.zero_movement_threshold >= l.tracking_threshold
        {
            return Err(("likelihood.zero_movement_threshold", "must be below likelihood.tracking_threshold".into()));
        }
        if !(l.root_acquire_threshold.is_finite() && l.root_acquire_threshold >= l.tracking_threshold) {
            return Err((
                "likelihood.root_acquire_threshold",
                format!("{} must be at least likelihood.tracking_threshold", l.root_acquire_threshold),
            ));
        }
        let pr = &self.proposals;
        if !(0.0..=1.0).contains(&pr.share) {
            return Err(("proposals.share", format!("{} must be 0 to 1", pr.share)));
        }
        if !(20.0..=500.0).contains(&pr.cell_mm) {
            return Err(("proposals.cell_mm", format!("{} mm: use 20 to 500", pr.cell_mm)));
        }
        if !(0.0..=1.0).contains(&pr.probe_below) {
            return Err(("proposals.probe_below", format!("{} must be 0 to 1 (1: every frame)", pr.probe_below)));
        }
        for (name, w) in [
            ("likelihood.edge_weight", l.edge_weight),
            ("likelihood.interior_weight", l.interior_weight),
            ("likelihood.body_weight", l.body_weight),
            ("likelihood.overlap_weight", l.overlap_weight),
            ("likelihood.clearance_weight", l.clearance_weight),
            ("likelihood.root_above_weight", l.root_above_weight),
        ] {
            if !(w.is_finite() && w >= 0.0) {
                return Err((name, format!("{w} must be 0 or above")));
            }
        }
        Ok(())
    }
}
