//! The tracker's per-frame logic, independent of the network: the decomposed scheme (root, then
//! both shoulders, then both elbows, each one scoring round to every camera) or the whole-body
//! scheme (one round, six parts with occlusion). Scoring goes through a [`Transport`], so the
//! same code runs against Zenoh agents, in-process agents (`ww eval`) or a test double.

use glam::{DQuat, DVec3};
use ww_model::body::{
    BodyDims, JointLimits, Joints, Proportions, Segment, Side, TorsoFrame, UpperBodyPose, forward, lower_arm, upper_arm,
};
use ww_model::camera::PinholeCamera;
use ww_model::config::{Booth, Scheme, TrackerConfig, TransitionConfig, WholeEstimate};
use ww_model::quadric::Ellipsoid;
use ww_model::wire::WireEllipsoid;

pub use crate::round::{CameraReply, Particles, Round, Transport};

use crate::clearance::{ArmCapsules, arm_capsules, clearance};
use crate::filter::{Estimate, Filter, Regime};
use crate::lengths::Lengths;
use crate::likelihood::{Pooled, weighted};
use crate::proposals::Proposals;
use crate::scores::{
    ARM_PARTS, ROOT_ABOVE, add_prior, add_yaw_prior, arm_scores, candidate_scores, pool, pool_arms, root_parts,
    root_scores, whole_judged_scores,
};
use crate::spaces::{
    LEAN_RANGE_RAD, PoseSpace, Root, RootBounds, RootSpace, SIDE_LEAN_RANGE_RAD, Shoulder, ShoulderSpace, SwingSpace,
};

/// Which filters are tracking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Tracking {
    /// Root (head and torso).
    pub root: bool,
    /// Shoulders, left then right.
    pub shoulders: [bool; 2],
    /// Elbows, left then right.
    pub elbows: [bool; 2],
}

impl Tracking {
    /// All of them.
    pub fn all(&self) -> bool {
        self.root && self.shoulders.iter().chain(&self.elbows).all(|&t| t)
    }
}

/// The tracker's estimate for one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameEstimate {
    /// The frame.
    pub frame: u64,
    /// The pose.
    pub pose: UpperBodyPose,
    /// Its joints, mm.
    pub joints: Joints,
    /// The body sizes used.
    pub dims: BodyDims,
    /// Which filters track.
    pub tracking: Tracking,
    /// Best scores (0..1): root, left and right shoulder, left and right elbow (the whole-body
    /// score everywhere in that scheme).
    pub confidence: [f64; 5],
    /// Cameras that answered every round.
    pub cameras: Vec<String>,
    /// Cameras left out of some round, with why.
    pub missing: Vec<(String, String)>,
}

/// The tracker.
#[derive(Debug)]
pub struct Tracker {
    cfg: TrackerConfig,
    proportions: Proportions,
    root: Filter<RootSpace>,
    shoulders: [Filter<ShoulderSpace>; 2],
    elbows: [Filter<SwingSpace>; 2],
    whole: Option<Filter<PoseSpace>>,
    /// Hand proposals from the hull (None: off, or edge features, or the whole-body scheme).
    proposals: Option<Proposals>,
    lengths: Lengths,
    ellipsoids: Vec<WireEllipsoid>,
    /// The arm hypotheses of the last arm round as capsules (in the order of their ellipsoids).
    capsules: Vec<ArmCapsules>,
    pooled: Vec<Pooled>,
    above: Vec<Pooled>,
    /// Cameras whose view of the space above the head counts (None: every camera).
    side_cameras: Option<Vec<String>>,
    /// Every camera's working view: a head must lie in two of them (empty: no constraint).
    views: Vec<PinholeCamera>,
    scores: Vec<f64>,
    /// What the thresholds read: the arms' part scores alone, the root's scores without the
    /// yaw's prior.
    part_scores: Vec<f64>,
    /// [`Self::filter_losses`] at the first frame the whole body was tracked.
    losses_before_established: Option<u32>,
    log: RoundLog,
}

/// The constraint that a head lies in the view of at least two cameras (all of them when
/// there are fewer): the scores of other heads are set to 0. Without it a head seen by one
/// camera alone slides along that camera's rays onto the person, where it scores as well as
/// the right place does in that one view (tall-long-arms, seed 2: a root locked 147 cm off,
/// out of the ceiling and right cameras' frames, because only the left camera's counts were
/// pooled for it). Two views fix a point; asking for all three kept a person entering at the
/// booth's edge from being found (walk-and-wave: the head 46 cm off for 27 frames).
/// Every list in `scores` (one score per particle each) gets the same zeros, from one
/// projection of each head.
fn out_of_view_scores_nothing(views: &[PinholeCamera], heads: impl Iterator<Item = DVec3>, scores: &mut [&mut [f64]]) {
    let needed = views.len().min(2);
    if needed == 0 {
        return;
    }
    let particles = scores.iter().map(|s| s.len()).max().unwrap_or(0);
    for (i, head) in heads.take(particles).enumerate() {
        let seen = views
            .iter()
            .filter(|v| {
                let in_camera = v.camera_point(head);
                in_camera.z > 0.0 && v.contains(v.pixel_from_camera(in_camera))
            })
            .count();
        if seen < needed {
            for score in scores.iter_mut().filter_map(|s| s.get_mut(i)) {
                *score = 0.0;
            }
        }
    }
}

fn swing_filter(limit: ww_model::body::SwingLimit, side: Side, n: usize, seed: u64) -> Filter<SwingSpace> {
    Filter::new(SwingSpace { limit, rest: side.rest_direction() }, n, seed, Estimate::Cluster)
}

fn shoulder_filter(
    limit: ww_model::body::SwingLimit,
    side: Side,
    offset: bool,
    n: usize,
    seed: u64,
) -> Filter<ShoulderSpace> {
    let swing = SwingSpace { limit, rest: side.rest_direction() };
    Filter::new(ShoulderSpace { swing, offset }, n, seed, Estimate::Cluster)
}

impl Tracker {
    /// A tracker for a booth (its limits, body proportions and `[tracker]` parameters).
    pub fn new(booth: &Booth) -> Self {
        let mut t = Self::with_config(
            *booth.tracker(),
            booth.limits,
            booth.file.body.proportions,
            booth.file.body.default_height_mm,
        );
        t.views = booth.cameras().iter().map(|c| booth.pinhole(c)).collect();
        // The space above the head is seen against the background only by cameras looking
        // across the booth: from above, it lies over the head itself.
        t.side_cameras = Some(
            booth
                .cameras()
                .iter()
                .filter(|c| c.camera_from_world_rotation().row(2).y.abs() < SIDE_VIEW_MAX_SIN)
                .map(|c| c.name.clone())
                .collect(),
        );
        t
    }

    /// A tracker from its parts.
    pub fn with_config(
        cfg: TrackerConfig,
        limits: JointLimits,
        proportions: Proportions,
        default_height_mm: f64,
    ) -> Self {
        let p = &cfg.particles;
        let seed = cfg.seed;
        let bounds = RootBounds {
            lean: cfg.torso_lean.then_some(LEAN_RANGE_RAD),
            side_lean: cfg.torso_side_lean.then_some(SIDE_LEAN_RANGE_RAD),
            ..RootBounds::default()
        };
        let root_space = RootSpace { bounds };
        let whole = (cfg.scheme == Scheme::Whole).then(|| {
            // The whole-body scheme keeps the torso upright sideways (its results are the ones
            // measured before the sideways lean).
            let root = RootSpace { bounds: RootBounds { side_lean: None, ..bounds } };
            Filter::new(
                PoseSpace { root, limits },
                p.whole,
                seed ^ 0x5a5a,
                match cfg.whole_estimate {
                    WholeEstimate::Mean => Estimate::Mean,
                    WholeEstimate::Cluster => Estimate::Cluster,
                },
            )
        });
        let mut root = Filter::new(root_space, p.root, seed, Estimate::Cluster);
        root.acquire = Some((cfg.likelihood.root_acquire_threshold, cfg.likelihood.acquire_patience_frames));
        root.explorer_swarm = true;
        let pr = cfg.proposals;
        let proposals = (cfg.scheme == Scheme::Decomposed
            && cfg.likelihood.interior == ww_model::config::Interior::Filled
            && pr.share > 0.0)
            .then(|| Proposals::new(pr.share, pr.cell_mm, seed));
        Self {
            proposals,
            root,
            shoulders: [
                shoulder_filter(limits.left_shoulder, Side::Left, cfg.shoulder_offset, p.shoulder, seed + 1),
                shoulder_filter(limits.right_shoulder, Side::Right, cfg.shoulder_offset, p.shoulder, seed + 2),
            ],
            elbows: [
                swing_filter(limits.left_elbow, Side::Left, p.elbow, seed + 3),
                swing_filter(limits.right_elbow, Side::Right, p.elbow, seed + 4),
            ],
            whole,
            lengths: Lengths::new(default_height_mm, proportions, cfg.estimate_lengths),
            proportions,
            cfg,
            ellipsoids: Vec::new(),
            capsules: Vec::new(),
            pooled: Vec::new(),
            above: Vec::new(),
            side_cameras: None,
            views: Vec::new(),
            scores: Vec::new(),
            part_scores: Vec::new(),
            losses_before_established: None,
            log: RoundLog::default(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &TrackerConfig {
        &self.cfg
    }

    /// Lost tracks so far: filters that went from tracking to searching once the whole body
    /// had been tracked (every filter at once). Before that the filters are still finding the
    /// person: an arm that locks on while the root is searching and drops again a frame later
    /// (clay seed 2, frame 1) has not lost a track. 0 until then.
    pub fn losses(&self) -> u32 {
        self.losses_before_established.map_or(0, |before| self.filter_losses() - before)
    }

    /// Every filter's drops from tracking to searching, the first frames' included.
    fn filter_losses(&self) -> u32 {
        match &self.whole {
            Some(w) => w.losses,
            None => {
                let arms = self.shoulders.iter().map(|f| f.losses).chain(self.elbows.iter().map(|f| f.losses));
                self.root.losses + arms.sum::<u32>()
            }
        }
    }

    /// The body sizes in use.
    pub fn dims(&self) -> BodyDims {
        self.lengths.dims()
    }

    /// Processes frame `frame`.
    pub fn step(&mut self, frame: u64, transport: &mut dyn Transport) -> FrameEstimate {
        self.log = RoundLog::default();
        let mut e = match self.whole.take() {
            Some(mut whole) => {
                let e = self.step_whole(&mut whole, frame, transport);
                self.whole = Some(whole);
                e
            }
            None => self.step_decomposed(frame, transport),
        };
        if self.losses_before_established.is_none() && e.tracking.all() {
            self.losses_before_established = Some(self.filter_losses());
        }
        e.cameras = std::mem::take(&mut self.log.cameras);
        e.cameras.sort();
        e.missing = std::mem::take(&mut self.log.missing);
        e
    }

    fn step_decomposed(&mut self, frame: u64, transport: &mut dyn Transport) -> FrameEstimate {
        let cfg = self.cfg;
        let dims = self.lengths.dims();
        let t = &cfg.transition;
        let lik = &cfg.likelihood;

        // The hull probe goes out with the root's round, on the last frame's torso. With
        // `probe_below` under 1 the hull is probed only when the last frame left an arm in doubt
        // (not tracking, or scoring below it): faster, and less accurate.
        let arms = self.shoulders.iter().map(|f| (f.regime, f.best_score));
        let mut arms = arms.chain(self.elbows.iter().map(|f| (f.regime, f.best_score)));
        let below = cfg.proposals.probe_below;
        let doubtful = below >= 1.0 || arms.any(|(regime, best)| regime != Regime::Tracking || best < below);
        let last = self.root.estimate;
        let last_torso = TorsoFrame::leaning(&dims, last.head_mm, last.yaw_rad, last.lean_rad, last.side_lean_rad);

        // Root phase: head, shoulders and chest ellipsoids of every root particle. The root's explorers
        // (none by default) are a swarm searching beside the track (`explorer_swarm`): a wrong
        // place the root locked on is left once the swarm finds a better one, and a far-off
        // explorer that scores well once does not move the whole body. Heads seen by fewer
        // than two cameras score nothing.
        let root_t = TransitionConfig { explore_share: t.root_explore_share, ..*t };
        self.root.propagate(&(glam::DVec3::ZERO, 0.0, [0.0; 2]), &root_t);
        self.ellipsoids.clear();
        for r in self.root.particles() {
            let torso = TorsoFrame::leaning(&dims, r.head_mm, r.yaw_rad, r.lean_rad, r.side_lean_rad);
            self.ellipsoids.push((&torso.head_part(&dims)).into());
            self.ellipsoids.push((&torso.shoulders_part(&dims)).into());
            self.ellipsoids.push((&torso.above_head_part(&dims)).into());
            if cfg.root_chest {
                self.ellipsoids.push((&torso.chest_part(&dims)).into());
            }
        }
        let ppp = root_parts(cfg.root_chest);
        // The space above the head is read for its coverage only.
        let particles = Particles::parts(ppp as u16, &self.ellipsoids).cover_only(1 << ROOT_ABOVE);
        let root_round = transport.start(frame, particles);
        let probe_round = match &mut self.proposals {
            Some(proposals) if doubtful => Some(transport.start(frame, proposals.probe(&last_torso, &dims))),
            _ => None,
        };
        let round = root_round.wait();
        self.log.note(&round);
        let (pooled, above) = (&mut self.pooled, &mut self.above);
        let side = self.side_cameras.as_deref();
        let shape = (self.root.particles().len(), cfg.root_chest);
        root_scores(&round, shape, lik, side, [pooled, above], &mut self.scores);
        let heads = self.root.particles().iter().map(|r| r.head_mm);
        out_of_view_scores_nothing(&self.views, heads, &mut [&mut self.scores]);
        // The yaw's prior ranks the turns; the thresholds read the scores without it (how well
        // the best particle fits), in `part_scores` until the arm rounds.
        self.part_scores.clone_from(&self.scores);
        let yaws = self.root.particles().iter().map(|r| r.yaw_rad);
        let explorer = |i| Filter::<RootSpace>::is_explorer(i, &root_t);
        add_yaw_prior(&mut self.scores, yaws, explorer, lik);
        let sides = self.root.particles().iter().map(|r| r.side_lean_rad);
        add_prior(&mut self.scores, sides, explorer, lik.root_side_lean_prior_deg, lik.beta);
        self.root.update_judged(&self.scores, &self.part_scores, lik);
        let root = self.root.estimate;
        let head_mm = root.head_mm;
        let torso = TorsoFrame::leaning(&dims, head_mm, root.yaw_rad, root.lean_rad, root.side_lean_rad);
        let yaw_velocity = DQuat::from_rotation_y(self.root.velocity.1);

        // The arms by partitioned sampling: shoulder particle i and elbow particle i are one
        // arm hypothesis. Shoulder phase: the upper arms move, each arm is scored whole (its
        // forearm at its own elbow, which is relative to the upper arm and moves along), and
        // the elbows follow their shoulders through the resampling. Elbow phase: the forearms
        // move and the arms are scored again. An upper arm whose own outline is ambiguous
        // (against the torso) is placed by the whole arm, and an explorer pair can find an arm
        // anywhere at once.
        for side in Side::BOTH {
            let i = side.index();
            self.shoulders[i].propagate(&yaw_velocity, t);
            self.elbows[i].explore_with(t);
        }
        // Each arm's estimate before this frame's rounds, on this frame's root, as capsules:
        // the other arm's hypotheses must keep clear of it.
        let estimates = Side::BOTH.map(|side| {
            let i = side.index();
            let [upper, lower] =
                arm_segments(&torso, &dims, side, &self.shoulders[i].estimate, self.elbows[i].estimate);
            arm_capsules(&upper, &lower, &dims)
        });
        // The probe's places are judged on the estimate before this frame's arm rounds, on
        // this frame's root.
        if let Some(pending) = probe_round {
            let round = pending.wait();
            self.log.note(&round);
            let joints = forward(&dims, &self.pose(&root)).joints;
            if let Some(proposals) = &mut self.proposals {
                let [ls, rs] = &mut self.shoulders;
                let [le, re] = &mut self.elbows;
                proposals.propose(&round, (&torso, &dims, &joints), [(ls, le), (rs, re)], t);
            }
        }
        push_hypotheses(&mut self.ellipsoids, &mut self.capsules, &torso, &dims, &self.shoulders, &self.elbows);
        let shared = torso_parts(&torso, &dims);
        let round = transport.round(frame, Particles::whole(&shared, ARM_PARTS as u16, &self.ellipsoids));
        self.log.note(&round);
        pool_arms(&round, self.ellipsoids.len() / ARM_PARTS, &mut self.pooled);
        let blocks = [self.shoulders[0].particles().len(), self.shoulders[1].particles().len()];
        arm_scores(&self.pooled, &blocks, lik, &mut self.scores, &mut self.part_scores);
        self.keep_clear(&estimates);
        let (scores, parts) = (&self.scores, &self.part_scores);
        let mut from = 0;
        for i in 0..2 {
            let n = self.shoulders[i].particles().len();
            self.shoulders[i].update_judged(&scores[from..from + n], &parts[from..from + n], lik);
            self.elbows[i].follow(self.shoulders[i].origin());
            from += n;
        }

        // Elbow phase.
        for side in Side::BOTH {
            let parent = self.shoulders[side.index()].velocity;
            self.elbows[side.index()].propagate(&parent, t);
        }
        let lower_candidates = self.lengths.lower_candidates();
        push_hypotheses(&mut self.ellipsoids, &mut self.capsules, &torso, &dims, &self.shoulders, &self.elbows);
        let candidates_from = self.ellipsoids.len() / ARM_PARTS;
        for side in Side::BOTH {
            let i = side.index();
            for &scale in lower_candidates {
                let d = BodyDims { forearm_mm: dims.forearm_mm * scale, hand_mm: dims.hand_mm * scale, ..dims };
                push_arm(&mut self.ellipsoids, &torso, &d, side, &self.shoulders[i].estimate, self.elbows[i].estimate);
            }
        }
        let shared = torso_parts(&torso, &dims);
        let round = transport.round(frame, Particles::whole(&shared, ARM_PARTS as u16, &self.ellipsoids));
        self.log.note(&round);
        pool_arms(&round, self.ellipsoids.len() / ARM_PARTS, &mut self.pooled);
        let blocks = [
            self.elbows[0].particles().len(),
            self.elbows[1].particles().len(),
            lower_candidates.len(),
            lower_candidates.len(),
        ];
        arm_scores(&self.pooled, &blocks, lik, &mut self.scores, &mut self.part_scores);
        self.keep_clear(&estimates);
        let (scores, parts) = (&self.scores, &self.part_scores);
        let mut from = 0;
        for i in 0..2 {
            let n = self.elbows[i].particles().len();
            self.elbows[i].update_judged(&scores[from..from + n], &parts[from..from + n], lik);
            // The shoulder's estimate from the same arm hypotheses as the elbow's.
            if self.elbows[i].tracking() {
                let (w, members) = self.elbows[i].last_weights();
                self.shoulders[i].adopt_estimate(w, members);
            }
            self.shoulders[i].follow(self.elbows[i].origin());
            from += n;
        }

        let tracking = Tracking {
            root: self.root.tracking(),
            shoulders: [self.shoulders[0].tracking(), self.shoulders[1].tracking()],
            elbows: [self.elbows[0].tracking(), self.elbows[1].tracking()],
        };
        let pose = self.pose(&root);
        let joints = forward(&dims, &pose).joints;
        // Sizes: the height from the head; the forearm from the candidates of the arms whose
        // forearm is clear of the torso (over the torso, a longer forearm explains torso region
        // the model does not cover and would drift long), once every filter tracks and moves.
        let clear = [Side::Left, Side::Right].map(|side| forearm_clear_of_torso(&joints, &torso, &dims, side));
        let lower_scores = candidate_scores(&self.pooled[candidates_from..], lower_candidates.len(), clear);
        let moving = self.shoulders.iter().all(|f| f.regime == Regime::Tracking)
            && self.elbows.iter().all(|f| f.regime == Regime::Tracking);
        // The height from confident heads only: a root tracked at a doubtful score is the one
        // that can drift, and the body model's size would follow it.
        let confident = tracking.root && self.root.best_score >= lik.root_acquire_threshold;
        self.lengths.observe(confident.then_some(head_mm.y), tracking.all() && moving, &lower_scores);
        FrameEstimate {
            frame,
            joints,
            pose,
            dims,
            tracking,
            confidence: [
                self.root.best_score,
                self.shoulders[0].best_score,
                self.shoulders[1].best_score,
                self.elbows[0].best_score,
                self.elbows[1].best_score,
            ],
            cameras: Vec::new(),
            missing: Vec::new(),
        }
    }

    /// Scales the arm hypotheses' scores (both sides' blocks, first in `scores`, in the order
    /// of `capsules`) by their clearance from the other arm's estimate to the power
    /// `clearance_weight`. The in-view part scores the tracking thresholds read stay as they are.
    fn keep_clear(&mut self, estimates: &[ArmCapsules; 2]) {
        let w = self.cfg.likelihood.clearance_weight;
        if w == 0.0 {
            return;
        }
        let left = self.shoulders[Side::Left.index()].particles().len();
        for (k, (score, arm)) in self.scores.iter_mut().zip(&self.capsules).enumerate() {
            let side = if k < left { Side::Left } else { Side::Right };
            let c = clearance(arm, &estimates[side.other().index()]);
            if c < 1.0 {
                *score *= weighted(c, w);
            }
        }
    }

    fn step_whole(
        &mut self,
        whole: &mut Filter<PoseSpace>,
        frame: u64,
        transport: &mut dyn Transport,
    ) -> FrameEstimate {
        let cfg = self.cfg;
        let dims = self.lengths.dims();
        let still = crate::filter::Space::still(&whole.space);
        whole.propagate(&still, &cfg.transition);
        self.ellipsoids.clear();
        for p in whole.particles() {
            for e in &forward(&dims, p).parts {
                self.ellipsoids.push(WireEllipsoid::from(e as &Ellipsoid));
            }
        }
        let round = transport.round(frame, Particles::whole(&[], 6, &self.ellipsoids));
        self.log.note(&round);
        let n = whole.particles().len();
        pool(&round, 6, n, &mut self.pooled);
        for reply in &round.replies {
            for (i, b) in reply.scores.bodies.iter().enumerate().take(n) {
                self.pooled[i].add_body(b, reply.scores.feature_total);
            }
        }
        self.scores.clear();
        self.scores.extend(self.pooled.iter().map(|p| p.body_score(&cfg.likelihood)));
        // The thresholds read the parts' score of what is in view, as the arms' do: `L_body`
        // and the hidden boundary's penalty rank the hypotheses but put the best at some 0.2,
        // below the tracking threshold, where it searched for ever (docs/tracker.md, "Schemes").
        whole_judged_scores(&self.pooled, &cfg.likelihood, &mut self.part_scores);
        let heads = whole.particles().iter().map(|p| p.head_mm);
        out_of_view_scores_nothing(&self.views, heads, &mut [&mut self.scores, &mut self.part_scores]);
        whole.update_judged(&self.scores, &self.part_scores, &cfg.likelihood);
        let pose = whole.estimate;
        let t = whole.tracking();
        let c = whole.best_score;
        self.lengths.observe(t.then_some(pose.head_mm.y), false, &[]);
        FrameEstimate {
            frame,
            joints: forward(&dims, &pose).joints,
            pose,
            dims,
            tracking: Tracking { root: t, shoulders: [t; 2], elbows: [t; 2] },
            confidence: [c; 5],
            cameras: Vec::new(),
            missing: Vec::new(),
        }
    }

    /// The arms' estimates on a root.
    fn pose(&self, root: &Root) -> UpperBodyPose {
        UpperBodyPose {
            head_mm: root.head_mm,
            torso_yaw_rad: root.yaw_rad,
            torso_lean_rad: root.lean_rad,
            torso_side_lean_rad: root.side_lean_rad,
            left: arm_pose(&self.shoulders[0].estimate, self.elbows[0].estimate),
            right: arm_pose(&self.shoulders[1].estimate, self.elbows[1].estimate),
        }
    }

    /// The proportions in use.
    pub fn proportions(&self) -> &Proportions {
        &self.proportions
    }
}

/// Which cameras answered every round of a frame, and which were left out of one, with why.
#[derive(Debug, Clone, Default)]
struct RoundLog {
    cameras: Vec<String>,
    missing: Vec<(String, String)>,
    rounds: usize,
}

impl RoundLog {
    fn note(&mut self, round: &Round) {
        let answered = round.replies.iter().map(|r| r.camera.as_str());
        if self.rounds == 0 {
            self.cameras = answered.map(str::to_owned).collect();
        } else {
            let answered: Vec<&str> = answered.collect();
            self.cameras.retain(|c| answered.contains(&c.as_str()));
        }
        self.rounds += 1;
        for m in &round.missing {
            if !self.missing.iter().any(|(c, _)| c == &m.0) {
                self.missing.push(m.clone());
            }
        }
    }
}

/// The head and shoulders every arm hypothesis of a round shares.
fn torso_parts(torso: &TorsoFrame, dims: &BodyDims) -> [WireEllipsoid; 2] {
    [(&torso.head_part(dims)).into(), (&torso.shoulders_part(dims)).into()]
}

fn arm_pose(shoulder: &Shoulder, elbow: DQuat) -> ww_model::body::ArmPose {
    ww_model::body::ArmPose { shoulder: shoulder.swing, elbow, shoulder_offset_mm: shoulder.offset_mm }
}

/// One arm hypothesis's upper arm and lower arm with hand.
fn arm_segments(torso: &TorsoFrame, dims: &BodyDims, side: Side, shoulder: &Shoulder, elbow: DQuat) -> [Segment; 2] {
    let upper = upper_arm(torso, dims, side, shoulder.swing, shoulder.offset_mm);
    let lower = lower_arm(&upper, dims, side, elbow);
    [upper, lower]
}

/// One arm hypothesis as [`ARM_PARTS`] ellipsoids; returns its segments.
fn push_arm(
    out: &mut Vec<WireEllipsoid>,
    torso: &TorsoFrame,
    dims: &BodyDims,
    side: Side,
    shoulder: &Shoulder,
    elbow: DQuat,
) -> [Segment; 2] {
    let segments = arm_segments(torso, dims, side, shoulder, elbow);
    out.extend(segments.each_ref().map(|s| WireEllipsoid::from(&s.part)));
    segments
}

/// Every arm hypothesis of both sides (shoulder particle i with elbow particle i): its
/// ellipsoids into `ellipsoids` and its capsules into `capsules`, both cleared first.
fn push_hypotheses(
    ellipsoids: &mut Vec<WireEllipsoid>,
    capsules: &mut Vec<ArmCapsules>,
    torso: &TorsoFrame,
    dims: &BodyDims,
    shoulders: &[Filter<ShoulderSpace>; 2],
    elbows: &[Filter<SwingSpace>; 2],
) {
    ellipsoids.clear();
    capsules.clear();
    for side in Side::BOTH {
        let i = side.index();
        for (q, e) in shoulders[i].particles().iter().zip(elbows[i].particles()) {
            let [upper, lower] = push_arm(ellipsoids, torso, dims, side, q, *e);
            capsules.push(arm_capsules(&upper, &lower, dims));
        }
    }
}

/// Largest sine of a camera's optical axis against the horizontal for its view of the space
/// above the head to count (45 degrees).
const SIDE_VIEW_MAX_SIN: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Whether an arm's elbow and palm are both clear of the torso: above the shoulders, or out
/// to the side beyond the shoulder by more than a forearm's width.
fn forearm_clear_of_torso(joints: &Joints, torso: &TorsoFrame, dims: &BodyDims, side: Side) -> bool {
    let (shoulder, elbow, palm) = match side {
        Side::Left => (joints.left_shoulder, joints.left_elbow, joints.left_palm),
        Side::Right => (joints.right_shoulder, joints.right_elbow, joints.right_palm),
    };
    let across = torso.rotation * glam::DVec3::X;
    let side_of = |p: glam::DVec3| (p - joints.neck).dot(across).abs();
    let clear = |p: glam::DVec3| p.y > shoulder.y || side_of(p) > side_of(shoulder) + 2.0 * dims.lower_arm_width_mm;
    clear(elbow) && clear(palm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::round::CameraReply;
    use ww_model::wire::{BodyCounts, PartCounts, Scores};

    #[test]
    fn a_head_seen_by_fewer_than_two_cameras_scores_nothing() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let booth = Booth::load(&root.join("config/booth.toml")).expect("the shipped booth");
        let tracker = Tracker::new(&booth);
        assert_eq!(tracker.views.len(), 3);
        // tall-long-arms' head, and where seed 2 once locked: seen by the left camera only.
        let heads = [DVec3::new(0.0, 1828.0, 1100.0), DVec3::new(-1000.0, 2050.0, 2195.0)];
        let (mut scores, mut judged) = (vec![0.7, 0.6], vec![0.5, 0.4]);
        out_of_view_scores_nothing(&tracker.views, heads.into_iter(), &mut [&mut scores, &mut judged]);
        assert_eq!(scores, [0.7, 0.0]);
        assert_eq!(judged, [0.5, 0.0], "every list gets the same zeros");
        let mut scores = vec![0.7, 0.6];
        out_of_view_scores_nothing(&[], heads.into_iter(), &mut [&mut scores]);
        assert_eq!(scores, [0.7, 0.6], "no views, no constraint");
    }

    /// Three cameras that find every part exactly where it is sent (every outline pixel on an
    /// edge, every inside pixel feature, nothing above the head), counting the hull probe's
    /// rounds (parts mode, one part a particle).
    struct Perfect {
        probes: usize,
    }

    impl Transport for Perfect {
        fn round(&mut self, frame: u64, particles: Particles<'_>) -> Round {
            let ppp = usize::from(particles.parts_per_particle);
            let parts_mode = particles.mode == ww_model::wire::ScoreMode::Parts;
            self.probes += usize::from(parts_mode && ppp == 1);
            let part = |k: usize| {
                // The root's third part is the space above the head: empty.
                let root = ppp == root_parts(false) || ppp == root_parts(true);
                let above = parts_mode && root && k % ppp == crate::scores::ROOT_ABOVE;
                PartCounts {
                    projected: true,
                    inside: 100,
                    inside_feature: if above { 0 } else { 100 },
                    boundary: 40,
                    boundary_matched: 40,
                    ..PartCounts::default()
                }
            };
            let n = particles.ellipsoids.len() / ppp.max(1);
            let scores = Scores {
                frame_index: frame,
                capture_time_us: 0,
                feature_total: 100,
                parts_per_particle: particles.parts_per_particle,
                parts: (0..particles.ellipsoids.len()).map(part).collect(),
                bodies: if parts_mode {
                    Vec::new()
                } else {
                    vec![BodyCounts { union_inside: 100, union_feature: 100 }; n]
                },
            };
            let replies =
                ["ceiling", "left", "right"].map(|c| CameraReply { camera: c.into(), scores: scores.clone() });
            Round { replies: replies.into(), missing: Vec::new() }
        }
    }

    #[test]
    fn the_hull_is_probed_only_while_an_arm_is_in_doubt() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/booth.toml");
        let run = |probe_below: f64| {
            let mut booth = Booth::load(&path).expect("the shipped booth");
            booth.file.tracker.proposals.probe_below = probe_below;
            let mut tracker = Tracker::new(&booth);
            let mut cameras = Perfect { probes: 0 };
            let tracked: Vec<bool> = (0..30).map(|k| tracker.step(k, &mut cameras).tracking.all()).collect();
            (cameras.probes, tracked)
        };
        let shipped = Booth::load(&path).expect("the shipped booth").file.tracker.proposals.probe_below;
        let (every, _) = run(shipped);
        assert_eq!(every, 30, "the shipped booth probes every frame");
        // Every arm tracks at a score of 1 from the first frames on: a gated probe stops.
        let (gated, tracked) = run(0.7);
        assert!(tracked[5..].iter().all(|&t| t), "{tracked:?}");
        assert!((1..=5).contains(&gated), "{gated} probes in 30 frames");
    }
}
