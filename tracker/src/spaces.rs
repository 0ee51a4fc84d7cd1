//! The filters' state spaces: the root (head centre, torso yaw and leans), one joint's swing (a
//! shoulder or an elbow, within its table 8 limits), and the whole upper-body pose.

use glam::{DQuat, DVec3};
use ww_model::body::{ArmPose, JointLimits, Side, SwingLimit, UpperBodyPose, swing, swing_angles};
use ww_model::config::TransitionConfig;
use ww_model::quat;
use ww_model::rng::Rng;

use crate::filter::Space;

/// Where a head can be: above the floor inside the booth, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootBounds {
    /// Lower corner.
    pub min: DVec3,
    /// Upper corner.
    pub max: DVec3,
    /// Yaw range, radians.
    pub yaw: (f64, f64),
    /// Forward lean range, radians; None keeps the torso upright (the thesis's model).
    pub lean: Option<(f64, f64)>,
    /// Sideways lean range, radians; None keeps the torso upright sideways.
    pub side_lean: Option<(f64, f64)>,
}

/// The lean a root may take when `[tracker] torso_lean` is on: upright to 60 degrees forward
/// (the shipped mocap boxer leans up to 55).
pub const LEAN_RANGE_RAD: (f64, f64) = (0.0, 1.05);

/// The sideways lean a root may take when `[tracker] torso_side_lean` is on: 30 degrees either
/// way (the shipped mocap boxer sways by -11 to 25).
pub const SIDE_LEAN_RANGE_RAD: (f64, f64) = (-0.52, 0.52);

impl Default for RootBounds {
    fn default() -> Self {
        Self {
            min: DVec3::new(-1000.0, 1250.0, 400.0),
            max: DVec3::new(1000.0, 2050.0, 2200.0),
            yaw: (-1.2, 1.2),
            lean: None,
            side_lean: None,
        }
    }
}

/// The root state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// Head centre, mm.
    pub head_mm: DVec3,
    /// Torso yaw, radians.
    pub yaw_rad: f64,
    /// Forward lean of the neck and shoulders under the head, radians.
    pub lean_rad: f64,
    /// Sideways lean of the neck and shoulders under the head, radians.
    pub side_lean_rad: f64,
}

/// How a root moves in a frame: the head, the yaw and the two leans (forward, sideways).
pub type RootMotion = (DVec3, f64, [f64; 2]);

/// The root's space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootSpace {
    /// The search volume.
    pub bounds: RootBounds,
}

fn gaussian3(rng: &mut Rng) -> DVec3 {
    DVec3::new(rng.normal(), rng.normal(), rng.normal())
}

impl RootSpace {
    fn clamp(&self, r: Root) -> Root {
        let b = &self.bounds;
        Root {
            head_mm: r.head_mm.clamp(b.min, b.max),
            yaw_rad: r.yaw_rad.clamp(b.yaw.0, b.yaw.1),
            lean_rad: b.lean.map_or(0.0, |(lo, hi)| r.lean_rad.clamp(lo, hi)),
            side_lean_rad: b.side_lean.map_or(0.0, |(lo, hi)| r.side_lean_rad.clamp(lo, hi)),
        }
    }

    /// A normal draw of `sigma_rad` for the lean; nothing drawn (so the random stream is the
    /// upright model's) when the lean is off.
    fn lean_noise(&self, sigma_rad: f64, rng: &mut Rng) -> f64 {
        if self.bounds.lean.is_some() { rng.normal() * sigma_rad } else { 0.0 }
    }

    /// The same for the sideways lean.
    fn side_lean_noise(&self, sigma_rad: f64, rng: &mut Rng) -> f64 {
        if self.bounds.side_lean.is_some() { rng.normal() * sigma_rad } else { 0.0 }
    }
}

impl Space for RootSpace {
    type State = Root;
    type Motion = RootMotion;
    type Key = Root;

    fn still(&self) -> Self::Motion {
        (DVec3::ZERO, 0.0, [0.0; 2])
    }

    fn random(&self, rng: &mut Rng) -> Root {
        let b = &self.bounds;
        self.clamp(Root {
            head_mm: DVec3::new(rng.range(b.min.x, b.max.x), rng.range(b.min.y, b.max.y), rng.range(b.min.z, b.max.z)),
            yaw_rad: rng.range(b.yaw.0, b.yaw.1),
            // Upright: a search draws no lean, it finds one by climbing (`near`, the swarm) from
            // where the head and shoulders already fit. Roots drawn with random leans (a spread
            // of 14 degrees) let a wrong lean explain the search's first hits: gestures seed 2
            // started 8 cm off and lost 2 tracks (2.97 cm), against 1.95 cm and none upright.
            lean_rad: 0.0,
            side_lean_rad: 0.0,
        })
    }

    /// A head anywhere in the booth, the torso turned about as the estimate's: the explorers
    /// look for a head elsewhere (tai-chi seed 3 had locked on the neck), and the yaw, weakly
    /// seen by head and shoulders alone, stays where the arms fit it. Explorers of any yaw had
    /// turned clay's torso 28 degrees in one frame with the arms up (frame 648), which threw
    /// both arms off.
    ///
    /// Half of them are turners instead: the estimate's head and leans with a yaw anywhere in
    /// its range. The yaw runs on its velocity, and a turn the root overshot had no particle
    /// near the right yaw to come back by (mocap-punch seed 6, frames 59 to 77: 60 to 100
    /// degrees off while the boxer turned back, the root's best score down from 0.59 to 0.43).
    /// A turner that scores better anchors the swarm, which climbs from it (docs/tracker.md,
    /// "Turners").
    fn explore(&self, estimate: &Root, rng: &mut Rng) -> Root {
        if rng.uniform() < 0.5 {
            let b = &self.bounds;
            return self.clamp(Root {
                head_mm: estimate.head_mm + gaussian3(rng) * 30.0,
                yaw_rad: rng.range(b.yaw.0, b.yaw.1),
                ..*estimate
            });
        }
        let head = self.random(rng).head_mm;
        self.clamp(Root {
            head_mm: head,
            yaw_rad: estimate.yaw_rad + rng.normal() * 0.2,
            lean_rad: estimate.lean_rad + self.lean_noise(0.1, rng),
            side_lean_rad: estimate.side_lean_rad + self.side_lean_noise(0.1, rng),
        })
    }

    fn near(&self, around: &Root, rng: &mut Rng) -> Root {
        self.clamp(Root {
            head_mm: around.head_mm + gaussian3(rng) * 80.0,
            yaw_rad: around.yaw_rad + rng.normal() * 0.2,
            lean_rad: around.lean_rad + self.lean_noise(0.1, rng),
            side_lean_rad: around.side_lean_rad + self.side_lean_noise(0.1, rng),
        })
    }

    fn propagate(
        &self,
        s: &Root,
        own: &Self::Motion,
        _parent: &Self::Motion,
        t: &TransitionConfig,
        rng: &mut Rng,
    ) -> Root {
        let v = 1.0 + t.velocity_sigma * rng.normal();
        let head = s.head_mm + own.0 * v + gaussian3(rng) * t.position_diffusion_mm;
        let yaw = s.yaw_rad + own.1 * v + rng.normal() * t.yaw_diffusion_deg.to_radians();
        let lean = s.lean_rad + own.2[0] * v + self.lean_noise(t.lean_diffusion_deg.to_radians(), rng);
        let side = s.side_lean_rad + own.2[1] * v + self.side_lean_noise(t.lean_diffusion_deg.to_radians(), rng);
        self.clamp(Root { head_mm: head, yaw_rad: yaw, lean_rad: lean, side_lean_rad: side })
    }

    fn motion(&self, from: &Root, to: &Root) -> Self::Motion {
        let leans = [to.lean_rad - from.lean_rad, to.side_lean_rad - from.side_lean_rad];
        (to.head_mm - from.head_mm, to.yaw_rad - from.yaw_rad, leans)
    }

    fn key(&self, s: &Root) -> Root {
        *s
    }

    fn key_distance(&self, a: &Root, b: &Root) -> f64 {
        // 100 mm of head position weighs as much as 0.35 rad (20 degrees) of yaw, and as a
        // lean of 0.5 rad (which moves the shoulders by about 100 mm).
        a.head_mm.distance(b.head_mm)
            + (a.yaw_rad - b.yaw_rad).abs() * 285.0
            + (a.lean_rad - b.lean_rad).abs() * 200.0
            + (a.side_lean_rad - b.side_lean_rad).abs() * 200.0
    }

    fn cluster_radius(&self) -> f64 {
        60.0
    }

    fn mean(&self, states: &[Root], weights: &[f64], members: &[usize]) -> Root {
        let (mut head, mut yaw, mut lean, mut side, mut sum) = (DVec3::ZERO, 0.0, 0.0, 0.0, 0.0);
        for &i in members {
            head += states[i].head_mm * weights[i];
            yaw += states[i].yaw_rad * weights[i];
            lean += states[i].lean_rad * weights[i];
            side += states[i].side_lean_rad * weights[i];
            sum += weights[i];
        }
        if sum <= 0.0 {
            return states[members.first().copied().unwrap_or(0)];
        }
        Root { head_mm: head / sum, yaw_rad: yaw / sum, lean_rad: lean / sum, side_lean_rad: side / sum }
    }
}

/// One joint's swing within its limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingSpace {
    /// Table 8's limit for this joint.
    pub limit: SwingLimit,
    /// The rest direction of the bone (to measure angles between swings).
    pub rest: DVec3,
}

impl SwingSpace {
    /// Keeps a proposal inside the limits: the allowed fraction of the step (eq. 33) times a
    /// uniform draw (eq. 34).
    fn constrain(&self, from: DQuat, to: DQuat, rng: &mut Rng) -> DQuat {
        let (to, _) = quat::swing_twist(to, DVec3::X);
        if self.limit.contains(to) {
            return to;
        }
        if !self.limit.contains(from) {
            return self.limit.clamp(to);
        }
        let fraction = self.limit.allowed_fraction(from, to) * rng.uniform();
        let [fy, fz] = swing_angles(from);
        let [ty, tz] = swing_angles(to);
        swing([fy + (ty - fy) * fraction, fz + (tz - fz) * fraction])
    }
}

impl Space for SwingSpace {
    type State = DQuat;
    type Motion = DQuat;
    /// The bone's direction.
    type Key = DVec3;

    fn still(&self) -> DQuat {
        DQuat::IDENTITY
    }

    fn random(&self, rng: &mut Rng) -> DQuat {
        self.limit.sample(rng)
    }

    fn near(&self, around: &DQuat, rng: &mut Rng) -> DQuat {
        let [y, z] = swing_angles(*around);
        let spread = 20f64.to_radians();
        self.limit.clamp(swing([y + rng.normal() * spread, z + rng.normal() * spread]))
    }

    fn propagate(&self, s: &DQuat, own: &DQuat, parent: &DQuat, t: &TransitionConfig, rng: &mut Rng) -> DQuat {
        let v = 1.0 + t.velocity_sigma * rng.normal();
        let h = t.parent_share * (1.0 + t.velocity_sigma * rng.normal());
        let moved = quat::predict(*s, *own, v, *parent, h);
        let d = t.swing_diffusion_deg.to_radians();
        let diffused = quat::from_rotation_vector(DVec3::new(0.0, rng.normal() * d, rng.normal() * d)) * moved;
        self.constrain(*s, diffused, rng)
    }

    fn motion(&self, from: &DQuat, to: &DQuat) -> DQuat {
        quat::difference(*to, *from)
    }

    fn key(&self, s: &DQuat) -> DVec3 {
        *s * self.rest
    }

    fn key_distance(&self, a: &DVec3, b: &DVec3) -> f64 {
        a.angle_between(*b)
    }

    fn key_within(&self, a: &DVec3, b: &DVec3, radius: f64) -> bool {
        angle_within_by_cosine(a, b, radius).unwrap_or_else(|| self.key_distance(a, b) <= radius)
    }

    fn cluster_radius(&self) -> f64 {
        12f64.to_radians()
    }

    fn mean(&self, states: &[DQuat], weights: &[f64], members: &[usize]) -> DQuat {
        mean_swing(|i| states[i], weights, members)
    }
}

/// Whether `a.angle_between(b) <= radius` (as `acos` gives it) from the angle's cosine alone,
/// when the cosine lies clear of `cos(radius)`'s bounds `1 - r^2/2 <= cos r <= 1 - r^2/2 + r^4/24`
/// (None: within a hair of them, or not a number; the caller takes the angle). The slack, 1e-12,
/// is far beyond the rounding of the cosine, the bounds and `acos`, so the answer is the angle's.
fn angle_within_by_cosine(a: &DVec3, b: &DVec3, radius: f64) -> Option<bool> {
    const SLACK: f64 = 1e-12;
    if radius < 0.0 {
        return Some(false);
    }
    // The cosine as `angle_between` computes it.
    let cos = a.dot(*b) / (a.length_squared() * b.length_squared()).sqrt();
    let r2 = radius * radius;
    let lower = 1.0 - 0.5 * r2;
    if cos >= lower + r2 * r2 / 24.0 + SLACK {
        Some(true)
    } else if cos <= lower - SLACK {
        Some(false)
    } else {
        None
    }
}

/// A shoulder: the upper arm's swing and the shoulder joint's offset from the model's place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shoulder {
    /// Torso frame -> upper-arm frame.
    pub swing: DQuat,
    /// The joint's offset in the leaning torso frame, mm ([`ww_model::body::ArmPose`]).
    pub offset_mm: DVec3,
}

/// How far a shoulder joint may move off the model's place (torso frame, mm, each way):
/// sideways, up and down, forward and back. The shoulder girdle gives some 10 cm forward and
/// back and up; a torso turned 30 degrees more than the root's moves a shoulder joint by about
/// 10 cm forward or back.
pub const SHOULDER_OFFSET_MAX_MM: DVec3 = DVec3::new(40.0, 60.0, 130.0);

/// Spread of the offset drawn around a searching estimate, mm.
const SHOULDER_OFFSET_NEAR_MM: f64 = 25.0;

/// A shoulder's swing within its limits and, when `offset` is on, its joint's offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShoulderSpace {
    /// The swing's space.
    pub swing: SwingSpace,
    /// Whether the joint may move; off, the offset stays zero and the random numbers drawn are
    /// the swing's alone (the thesis's fixed shoulder).
    pub offset: bool,
}

impl ShoulderSpace {
    fn offset_noise(&self, sigma_mm: f64, rng: &mut Rng) -> DVec3 {
        if self.offset { gaussian3(rng) * sigma_mm } else { DVec3::ZERO }
    }

    /// An offset within the bounds (zero when the joint is fixed).
    pub fn clamp_offset(&self, o: DVec3) -> DVec3 {
        if self.offset { o.clamp(-SHOULDER_OFFSET_MAX_MM, SHOULDER_OFFSET_MAX_MM) } else { DVec3::ZERO }
    }
}

impl Space for ShoulderSpace {
    type State = Shoulder;
    /// The swing's motion: the joint's place has no velocity (below).
    type Motion = DQuat;
    /// The bone's direction and the joint's place.
    type Key = (DVec3, DVec3);

    fn still(&self) -> DQuat {
        self.swing.still()
    }

    fn random(&self, rng: &mut Rng) -> Shoulder {
        Shoulder { swing: self.swing.random(rng), offset_mm: DVec3::ZERO }
    }

    /// An explorer swings anywhere from the estimate's joint: the joint's place is the slow
    /// part of an arm, its swing the fast one.
    fn explore(&self, estimate: &Shoulder, rng: &mut Rng) -> Shoulder {
        Shoulder { swing: self.swing.random(rng), offset_mm: estimate.offset_mm }
    }

    fn near(&self, around: &Shoulder, rng: &mut Rng) -> Shoulder {
        let swing = self.swing.near(&around.swing, rng);
        let offset = around.offset_mm + self.offset_noise(SHOULDER_OFFSET_NEAR_MM, rng);
        Shoulder { swing, offset_mm: self.clamp_offset(offset) }
    }

    fn propagate(&self, s: &Shoulder, own: &DQuat, parent: &DQuat, t: &TransitionConfig, rng: &mut Rng) -> Shoulder {
        let swing = self.swing.propagate(&s.swing, own, parent, t, rng);
        if !self.offset {
            return Shoulder { swing, offset_mm: DVec3::ZERO };
        }
        // No velocity: the joint's place is seen only through its arm, and its own motion
        // amplified the drift. The pull back keeps a place the arm does not hold near the model's.
        let kept = s.offset_mm * (1.0 - t.shoulder_offset_return);
        let offset = kept + self.offset_noise(t.shoulder_offset_diffusion_mm, rng);
        Shoulder { swing, offset_mm: self.clamp_offset(offset) }
    }

    fn motion(&self, from: &Shoulder, to: &Shoulder) -> DQuat {
        self.swing.motion(&from.swing, &to.swing)
    }

    fn key(&self, s: &Shoulder) -> (DVec3, DVec3) {
        (self.swing.key(&s.swing), s.offset_mm)
    }

    fn key_distance(&self, a: &(DVec3, DVec3), b: &(DVec3, DVec3)) -> f64 {
        // 50 mm of the joint's place weighs as much as 10 degrees of swing.
        self.swing.key_distance(&a.0, &b.0) + a.1.distance(b.1) / 290.0
    }

    fn key_within(&self, a: &(DVec3, DVec3), b: &(DVec3, DVec3), radius: f64) -> bool {
        // The swing's angle within what the offset leaves of the radius (the sum's rounding is
        // far inside the cosine's slack).
        let left = radius - a.1.distance(b.1) / 290.0;
        angle_within_by_cosine(&a.0, &b.0, left).unwrap_or_else(|| self.key_distance(a, b) <= radius)
    }

    fn cluster_radius(&self) -> f64 {
        self.swing.cluster_radius()
    }

    fn mean(&self, states: &[Shoulder], weights: &[f64], members: &[usize]) -> Shoulder {
        let (mut offset, mut sum) = (DVec3::ZERO, 0.0);
        for &i in members {
            offset += states[i].offset_mm * weights[i];
            sum += weights[i];
        }
        let offset_mm = if sum > 0.0 { offset / sum } else { DVec3::ZERO };
        Shoulder { swing: mean_swing(|i| states[i].swing, weights, members), offset_mm }
    }
}

/// Weighted mean of the swings `swing_of(i)` of the members: sign-aligned quaternion average,
/// normalised, twist removed.
fn mean_swing(swing_of: impl Fn(usize) -> DQuat, weights: &[f64], members: &[usize]) -> DQuat {
    let Some(&first) = members.first() else { return DQuat::IDENTITY };
    let reference = swing_of(first);
    let mut acc = glam::DVec4::ZERO;
    for &i in members {
        let q = swing_of(i);
        let q = if q.dot(reference) < 0.0 { -q } else { q };
        acc += glam::DVec4::new(q.x, q.y, q.z, q.w) * weights[i];
    }
    if acc.length_squared() < 1e-24 {
        return reference;
    }
    let q = DQuat::from_vec4(acc).normalize();
    quat::swing_twist(q, DVec3::X).0
}

/// The whole upper body (scheme A).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSpace {
    /// The root's space.
    pub root: RootSpace,
    /// The joints' limits.
    pub limits: JointLimits,
}

/// The whole pose's motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseMotion {
    root: RootMotion,
    joints: [DQuat; 4],
}

impl PoseSpace {
    fn joint_spaces(&self) -> [SwingSpace; 4] {
        [
            SwingSpace { limit: self.limits.left_shoulder, rest: Side::Left.rest_direction() },
            SwingSpace { limit: self.limits.right_shoulder, rest: Side::Right.rest_direction() },
            SwingSpace { limit: self.limits.left_elbow, rest: Side::Left.rest_direction() },
            SwingSpace { limit: self.limits.right_elbow, rest: Side::Right.rest_direction() },
        ]
    }
}

fn joints_of(p: &UpperBodyPose) -> [DQuat; 4] {
    [p.left.shoulder, p.right.shoulder, p.left.elbow, p.right.elbow]
}

fn pose_from(root: Root, j: [DQuat; 4]) -> UpperBodyPose {
    UpperBodyPose {
        head_mm: root.head_mm,
        torso_yaw_rad: root.yaw_rad,
        torso_lean_rad: root.lean_rad,
        torso_side_lean_rad: root.side_lean_rad,
        left: ArmPose { shoulder: j[0], elbow: j[2], shoulder_offset_mm: DVec3::ZERO },
        right: ArmPose { shoulder: j[1], elbow: j[3], shoulder_offset_mm: DVec3::ZERO },
    }
}

fn root_of(p: &UpperBodyPose) -> Root {
    Root {
        head_mm: p.head_mm,
        yaw_rad: p.torso_yaw_rad,
        lean_rad: p.torso_lean_rad,
        side_lean_rad: p.torso_side_lean_rad,
    }
}

impl Space for PoseSpace {
    type State = UpperBodyPose;
    type Motion = PoseMotion;
    /// The root, and the four bones' directions.
    type Key = (Root, [DVec3; 4]);

    fn still(&self) -> PoseMotion {
        PoseMotion { root: (DVec3::ZERO, 0.0, [0.0; 2]), joints: [DQuat::IDENTITY; 4] }
    }

    fn random(&self, rng: &mut Rng) -> UpperBodyPose {
        let root = self.root.random(rng);
        let s = self.joint_spaces();
        pose_from(root, [s[0].random(rng), s[1].random(rng), s[2].random(rng), s[3].random(rng)])
    }

    fn near(&self, around: &UpperBodyPose, rng: &mut Rng) -> UpperBodyPose {
        let root = self.root.near(&root_of(around), rng);
        let s = self.joint_spaces();
        let j = joints_of(around);
        pose_from(root, [s[0].near(&j[0], rng), s[1].near(&j[1], rng), s[2].near(&j[2], rng), s[3].near(&j[3], rng)])
    }

    fn propagate(
        &self,
        p: &UpperBodyPose,
        own: &PoseMotion,
        _parent: &PoseMotion,
        t: &TransitionConfig,
        rng: &mut Rng,
    ) -> UpperBodyPose {
        let root = self.root.propagate(&root_of(p), &own.root, &(DVec3::ZERO, 0.0, [0.0; 2]), t, rng);
        let s = self.joint_spaces();
        let j = joints_of(p);
        let yaw = DQuat::from_rotation_y(own.root.1);
        // Shoulders follow the torso's yaw, elbows their shoulder (eq. 32).
        let parents = [yaw, yaw, own.joints[0], own.joints[1]];
        let mut out = [DQuat::IDENTITY; 4];
        for k in 0..4 {
            out[k] = s[k].propagate(&j[k], &own.joints[k], &parents[k], t, rng);
        }
        pose_from(root, out)
    }

    fn motion(&self, from: &UpperBodyPose, to: &UpperBodyPose) -> PoseMotion {
        let (a, b) = (joints_of(from), joints_of(to));
        PoseMotion {
            root: self.root.motion(&root_of(from), &root_of(to)),
            joints: [0, 1, 2, 3].map(|k| quat::difference(b[k], a[k])),
        }
    }

    fn key(&self, p: &UpperBodyPose) -> (Root, [DVec3; 4]) {
        let (s, j) = (self.joint_spaces(), joints_of(p));
        (root_of(p), [0, 1, 2, 3].map(|k| s[k].key(&j[k])))
    }

    fn key_distance(&self, a: &(Root, [DVec3; 4]), b: &(Root, [DVec3; 4])) -> f64 {
        let s = self.joint_spaces();
        self.root.key_distance(&a.0, &b.0) + (0..4).map(|k| s[k].key_distance(&a.1[k], &b.1[k]) * 300.0).sum::<f64>()
    }

    fn cluster_radius(&self) -> f64 {
        150.0
    }

    fn mean(&self, states: &[UpperBodyPose], weights: &[f64], members: &[usize]) -> UpperBodyPose {
        let roots: Vec<Root> = states.iter().map(root_of).collect();
        let root = self.root.mean(&roots, weights, members);
        let joint = |k: usize| mean_swing(|i| joints_of(&states[i])[k], weights, members);
        pose_from(root, [joint(0), joint(1), joint(2), joint(3)])
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use ww_model::body::JointLimitsConfig;

    use super::*;

    fn spaces(offset: bool) -> (SwingSpace, ShoulderSpace) {
        let limits = JointLimits::from_config(&JointLimitsConfig::default()).unwrap();
        let swing = SwingSpace { limit: limits.left_shoulder, rest: Side::Left.rest_direction() };
        (swing, ShoulderSpace { swing, offset })
    }

    #[test]
    fn keys_within_the_radius_answer_as_their_distances_do() {
        let (swing, shoulder) = spaces(true);
        let mut rng = Rng::new(17);
        let (mut decided, mut typical, mut pairs, mut inside) = (0, 0, 0, 0);
        for k in 0..40_000 {
            let a = rng.rotation() * DVec3::Y;
            // Pairs at any angle, and pairs a hair either side of the radius.
            let radius = if k % 2 == 0 { swing.cluster_radius() } else { rng.range(0.0, 3.5) };
            let angle = match k % 3 {
                0 => rng.range(0.0, std::f64::consts::PI),
                _ => radius + rng.range(-1e-9, 1e-9) * if k % 5 == 0 { 1.0 } else { 1e-6 },
            };
            let axis = a.any_orthonormal_vector();
            let b = DQuat::from_axis_angle(axis, angle) * a * rng.range(0.5, 2.0);
            let want = swing.key_distance(&a, &b) <= radius;
            assert_eq!(swing.key_within(&a, &b, radius), want, "{a} {b} radius {radius}");
            // At the clustering radius and any angle: what the filters compare.
            if k % 6 == 0 {
                decided += usize::from(angle_within_by_cosine(&a, &b, radius).is_some());
                typical += 1;
            }
            inside += usize::from(want);
            pairs += 1;
            let offsets =
                (rng.rotation() * DVec3::X * rng.range(0.0, 80.0), rng.rotation() * DVec3::Z * rng.range(0.0, 80.0));
            let (ka, kb) = ((a, offsets.0), (b, offsets.1));
            let want = shoulder.key_distance(&ka, &kb) <= radius;
            assert_eq!(shoulder.key_within(&ka, &kb, radius), want, "{ka:?} {kb:?} radius {radius}");
        }
        assert!(inside * 4 > pairs && inside * 4 < pairs * 3, "{inside} of {pairs} within");
        assert!(decided * 100 >= typical * 99, "the cosine decided {decided} of {typical}");
    }

    #[test]
    fn a_fixed_shoulder_draws_the_swings_random_numbers_and_stays_in_place() {
        let (swing, shoulder) = spaces(false);
        let t = TransitionConfig::default();
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        let (mut q, mut s) = (swing.random(&mut a), shoulder.random(&mut b));
        assert_eq!(q, s.swing);
        let turn = DQuat::from_rotation_y(0.1);
        for _ in 0..50 {
            q = swing.propagate(&q, &turn, &DQuat::IDENTITY, &t, &mut a);
            s = shoulder.propagate(&s, &turn, &shoulder.still(), &t, &mut b);
            assert_eq!(q, s.swing);
            assert_eq!(s.offset_mm, DVec3::ZERO);
            q = swing.near(&q, &mut a);
            s = shoulder.near(&s, &mut b);
            assert_eq!((q, s.offset_mm), (s.swing, DVec3::ZERO));
        }
    }

    #[test]
    fn a_free_shoulder_wanders_within_its_bounds_and_returns_to_the_models_place() {
        let (_, shoulder) = spaces(true);
        let t = TransitionConfig::default();
        let mut rng = Rng::new(3);
        let still = shoulder.still();
        // A wide diffusion reaches the bounds and stays inside them.
        let wide = TransitionConfig { shoulder_offset_diffusion_mm: 200.0, ..t };
        let mut s = Shoulder { swing: DQuat::IDENTITY, offset_mm: DVec3::ZERO };
        let mut reached = DVec3::ZERO;
        for _ in 0..200 {
            s = shoulder.propagate(&s, &still, &still, &wide, &mut rng);
            assert!(s.offset_mm.abs().cmple(SHOULDER_OFFSET_MAX_MM).all(), "{:?}", s.offset_mm);
            reached = reached.max(s.offset_mm.abs());
        }
        assert_eq!(reached, SHOULDER_OFFSET_MAX_MM);
        // Unheld by any score, a joint pushed 120 mm forward comes back within a second.
        let mut s = Shoulder { swing: DQuat::IDENTITY, offset_mm: DVec3::new(0.0, 0.0, -120.0) };
        for _ in 0..30 {
            s = shoulder.propagate(&s, &still, &still, &t, &mut rng);
        }
        assert!(s.offset_mm.length() < 50.0, "{:?}", s.offset_mm);
        // The weighted mean of two joints' places, and their distance counts.
        let a = Shoulder { swing: DQuat::IDENTITY, offset_mm: DVec3::new(0.0, 0.0, 90.0) };
        let b = Shoulder { swing: DQuat::IDENTITY, offset_mm: DVec3::ZERO };
        let m = shoulder.mean(&[a, b], &[1.0, 2.0], &[0, 1]);
        assert!((m.offset_mm.z - 30.0).abs() < 1e-9);
        assert!(shoulder.distance(&a, &b) > shoulder.cluster_radius());
    }

    #[test]
    fn a_root_leans_sideways_only_when_allowed_and_within_its_range() {
        let upright = RootSpace { bounds: RootBounds { lean: Some(LEAN_RANGE_RAD), ..RootBounds::default() } };
        let sideways = RootSpace { bounds: RootBounds { side_lean: Some(SIDE_LEAN_RANGE_RAD), ..upright.bounds } };
        let t = TransitionConfig { lean_diffusion_deg: 20.0, ..TransitionConfig::default() };
        let start = Root { head_mm: DVec3::new(0.0, 1640.0, 1000.0), yaw_rad: 0.0, lean_rad: 0.2, side_lean_rad: 0.0 };
        let still = upright.still();
        let (mut a, mut b) = (start, start);
        let (mut ra, mut rb) = (Rng::new(4), Rng::new(4));
        let mut widest: f64 = 0.0;
        for _ in 0..300 {
            a = upright.propagate(&a, &still, &still, &t, &mut ra);
            b = sideways.propagate(&b, &still, &still, &t, &mut rb);
            assert_eq!(a.side_lean_rad, 0.0);
            assert!((SIDE_LEAN_RANGE_RAD.0..=SIDE_LEAN_RANGE_RAD.1).contains(&b.side_lean_rad), "{b:?}");
            widest = widest.max(b.side_lean_rad.abs());
        }
        assert_eq!(widest, SIDE_LEAN_RANGE_RAD.1, "a wide diffusion reaches the bound");
        // Searches start upright; the lean moves with its own motion.
        assert_eq!(sideways.random(&mut rb).side_lean_rad, 0.0);
        let moved = Root { side_lean_rad: 0.1, ..start };
        let motion = sideways.motion(&start, &moved);
        assert_eq!(motion.2, [0.0, 0.1]);
        let calm = TransitionConfig { lean_diffusion_deg: 0.0, velocity_sigma: 0.0, ..t };
        let next = sideways.propagate(&moved, &motion, &still, &calm, &mut rb);
        assert!((next.side_lean_rad - 0.2).abs() < 1e-12, "{next:?}");
        assert!(sideways.distance(&start, &moved) > 0.0);
    }
}
