//! Where a hand the arm filters have lost may be: the silhouettes' visual hull around the torso,
//! probed on a coarse grid, less what the body estimate explains (docs/tracker.md, "Hand
//! proposals").
//!
//! Every frame, a grid of small spheres around the torso (within an arm's reach of a shoulder)
//! is scored for its coverage only, in parts mode. The grid is laid on the last frame's torso,
//! so it goes out with the root's round; the cells are judged on this frame's estimate. A cell
//! is occupied when at least two cameras see it and each of them finds it mostly inside its
//! feature region: the intersection of the cameras' silhouettes, so a person's limbs are in it
//! wherever they are. Occupied cells away from the head, the shoulders, the trunk below them and
//! both arms' estimates are a part the model does not cover, usually a lost arm; of those within
//! an arm's reach and nearer its shoulder than the other, the ones that stick out farthest from
//! the torso's axis are where that arm's hand would be. Region features only: edge features fill
//! no hull.

use glam::DVec3;
use ww_model::body::{BodyDims, Joints, Side, TorsoFrame};
use ww_model::quadric::Ellipsoid;
use ww_model::wire::{Coverage, WireEllipsoid};

use crate::round::Round;

/// Share of a probe sphere's projected pixels that must be feature in every camera seeing it
/// (the agents classify the cells against it: `ScoreRequest::filled_share`).
pub(crate) const FILLED_SHARE: f64 = 0.4;
/// Cameras that must see a cell (fewer when fewer answer): two views fix a point.
const VIEWS_NEEDED: usize = 2;
/// Half the trunk's breadth and depth as fractions of the height: a chest is about 0.18 H
/// broad and 0.13 H deep (the shoulder joints sit wider, at 0.125 H each side).
const TRUNK_HALF_WIDTH: f64 = 0.09;
const TRUNK_HALF_DEPTH: f64 = 0.07;
/// How far past the model's reach the grid and the targets go, as a share of the reach: the
/// model's shoulder joint and arm lengths are estimates, and a torso turned further than the
/// root's yaw (a cross punch) puts the fist beyond the model's reach. Such a target gets an
/// arm pointing at it.
const BEYOND_REACH_SHARE: f64 = 0.25;
/// How far behind the shoulder line the grid reaches, as a share of the arm's reach: hands
/// rarely go far behind the back, and the cells there cost as much as any.
const BEHIND_REACH_SHARE: f64 = 0.4;
/// Targets a side keeps per frame, and how far apart they lie at least (in cells).
const MAX_TARGETS: usize = 3;
const TARGET_SEPARATION_CELLS: f64 = 2.0;
/// The nearest a target lies to its shoulder, as a share of the arm's reach: nearer, the cell
/// is the upper arm's, not the hand's.
const MIN_REACH_SHARE: f64 = 0.4;

/// The hull probe and the targets it found in the last frame.
#[derive(Debug, Clone)]
pub struct Hull {
    cell_mm: f64,
    /// The sizes the grid was laid out for (rebuilt when they change).
    built_for: Option<BodyDims>,
    /// Cell centres in the upright torso frame, relative to the neck joint, mm.
    cells_in_torso_mm: Vec<DVec3>,
    /// The same cells where the last [`Hull::push_cells`] put them, world mm.
    cells_in_world_mm: Vec<DVec3>,
    /// Per cell of the last probe.
    occupied: Vec<bool>,
    /// Per side, where its hand may be (world mm), best first.
    targets: [Vec<DVec3>; 2],
    /// Scratch: a side's candidates (distance from the torso's axis, cell index, place).
    candidates: Vec<(f64, usize, DVec3)>,
}

impl Hull {
    /// A probe with cells of `cell_mm`.
    pub fn new(cell_mm: f64) -> Self {
        Self {
            cell_mm: cell_mm.max(10.0),
            built_for: None,
            cells_in_torso_mm: Vec::new(),
            cells_in_world_mm: Vec::new(),
            occupied: Vec::new(),
            targets: [Vec::new(), Vec::new()],
            candidates: Vec::new(),
        }
    }

    /// Number of probe cells (after [`Self::push_cells`]).
    pub fn cells(&self) -> usize {
        self.cells_in_torso_mm.len()
    }

    fn layout(&mut self, dims: &BodyDims) {
        if self.built_for.is_some_and(|b| b == *dims) {
            return;
        }
        self.built_for = Some(*dims);
        self.cells_in_torso_mm.clear();
        let reach = (1.0 + BEYOND_REACH_SHARE) * dims.reach_mm();
        let half = 0.5 * dims.shoulder_width_mm;
        let shoulders = Side::BOTH.map(|s| s.rest_direction() * half - DVec3::new(0.0, dims.shoulder_drop_mm, 0.0));
        let c = self.cell_mm;
        let steps = |extent: f64| (extent / c).ceil() as i32;
        let (nx, ny) = (steps(half + reach), steps(reach + dims.shoulder_drop_mm));
        for ix in -nx..=nx {
            for iy in -ny..=ny {
                for iz in -ny..=steps(BEHIND_REACH_SHARE * reach) {
                    let p = DVec3::new(f64::from(ix), f64::from(iy), f64::from(iz)) * c;
                    if shoulders.iter().any(|s| p.distance(*s) <= reach + 0.5 * c) {
                        self.cells_in_torso_mm.push(p);
                    }
                }
            }
        }
    }

    /// The probe's spheres on `torso`, one part each, into `out` (cleared first). They stay
    /// where they are put: [`Self::find_targets`] judges them on another torso too.
    pub fn push_cells(&mut self, torso: &TorsoFrame, dims: &BodyDims, out: &mut Vec<WireEllipsoid>) {
        self.layout(dims);
        self.cells_in_world_mm.clear();
        self.cells_in_world_mm.extend(self.cells_in_torso_mm.iter().map(|c| torso.neck_mm + torso.rotation * *c));
        out.clear();
        let r = 0.5 * self.cell_mm;
        out.extend(self.cells_in_world_mm.iter().map(|&centre_mm| {
            let e = Ellipsoid { centre_mm, semi_axes_mm: DVec3::splat(r), rotation: glam::DQuat::IDENTITY };
            WireEllipsoid::from(&e)
        }));
    }

    /// Reads the probe round's counts (one part per cell): which cells are occupied. A reply of
    /// another shape is left out; with no usable reply nothing is occupied.
    pub fn read(&mut self, round: &Round) {
        let n = self.cells_in_world_mm.len();
        let usable = move |s: &&ww_model::wire::Scores| s.parts_per_particle == 1 && s.parts.len() == n;
        let replies = || round.replies.iter().map(|r| &r.scores).filter(usable);
        let needed = VIEWS_NEEDED.min(replies().count()).max(1);
        self.occupied.clear();
        self.occupied.extend((0..n).map(|i| {
            let mut seen = 0;
            for s in replies() {
                match Coverage::of(&s.parts[i], FILLED_SHARE) {
                    Coverage::Unseen => {}
                    Coverage::Open => return false,
                    Coverage::Filled => seen += 1,
                }
            }
            seen >= needed
        }));
    }

    /// Finds, per side, the occupied cells (where they were probed) the estimate (`joints`, on
    /// `torso`) does not explain that lie within that arm's reach (and a little beyond) and
    /// nearer its shoulder than the other, and keeps those that stick out farthest from the
    /// torso's axis as the side's targets: a hand is a limb's end, and the trunk's unmodelled
    /// parts (the hips, which turn apart from the shoulders) lie near the axis.
    pub fn find_targets(&mut self, torso: &TorsoFrame, dims: &BodyDims, joints: &Joints) {
        let margin = 0.5 * self.cell_mm;
        let grow = |e: Ellipsoid| Ellipsoid { semi_axes_mm: e.semi_axes_mm + DVec3::splat(margin), ..e };
        let (head, shoulders) = (grow(torso.head_part(dims)), grow(torso.shoulders_part(dims)));
        let trunk = DVec3::new(TRUNK_HALF_WIDTH, 0.0, TRUNK_HALF_DEPTH) * dims.height_mm + DVec3::splat(margin);
        let shoulder_line = torso.shoulder_mm(dims, Side::Left).midpoint(torso.shoulder_mm(dims, Side::Right));
        let arms = Side::BOTH.map(|side| {
            let (s, e, p) = joints.arm(side);
            let tip = e + (p - e).normalize_or_zero() * dims.lower_arm_mm();
            [(s, e, 0.5 * dims.upper_arm_width_mm + margin), (e, tip, 0.5 * dims.lower_arm_width_mm + margin)]
        });
        let explained = |p: DVec3| {
            if head.contains(p) || shoulders.contains(p) {
                return true;
            }
            let local = torso.lean_rotation.inverse() * (p - shoulder_line);
            if local.y <= 0.0 && local.x.abs() <= trunk.x && local.z.abs() <= trunk.z {
                return true;
            }
            arms.iter().flatten().any(|&(a, b, r)| segment_distance(p, a, b) <= r)
        };
        let up = torso.lean_rotation * DVec3::Y;
        let (reach, far) = (dims.reach_mm(), (1.0 + BEYOND_REACH_SHARE) * dims.reach_mm());
        for side in Side::BOTH {
            let shoulder = joints.arm(side).0;
            let other = joints.arm(side.other()).0;
            self.candidates.clear();
            let occupied = self.cells_in_world_mm.iter().zip(&self.occupied).enumerate().filter(|(_, (_, o))| **o);
            for (k, (&p, _)) in occupied {
                let d = p.distance(shoulder);
                // A place nearer the other shoulder is the other arm's: with both arms free to
                // take any unexplained place, a lost arm's region drew the other arm off its own.
                if d <= far && d >= MIN_REACH_SHARE * reach && d <= p.distance(other) && !explained(p) {
                    // How far it sticks out of the body: from the torso's axis.
                    let from_axis = p - torso.neck_mm;
                    self.candidates.push((from_axis.reject_from_normalized(up).length(), k, p));
                }
            }
            // Farthest first, ties in grid order (no allocation, unlike a stable sort).
            self.candidates.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            let targets = &mut self.targets[side.index()];
            targets.clear();
            let apart = TARGET_SEPARATION_CELLS * self.cell_mm;
            for &(_, _, p) in &self.candidates {
                if targets.len() == MAX_TARGETS {
                    break;
                }
                if targets.iter().all(|t: &DVec3| t.distance(p) >= apart) {
                    targets.push(p);
                }
            }
        }
    }

    /// A side's targets from the last [`Self::find_targets`], best first.
    pub fn targets(&self, side: Side) -> &[DVec3] {
        &self.targets[side.index()]
    }

    /// The probe's cell size, mm.
    pub fn cell_mm(&self) -> f64 {
        self.cell_mm
    }
}

/// Distance from `p` to the segment `a`..`b`.
fn segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::round::CameraReply;
    use ww_model::body::{Proportions, UpperBodyPose, forward};
    use ww_model::wire::{PartCounts, Scores};

    /// One camera's counts for the probe: every cell inside one of `solids` filled, the rest
    /// empty; `seen` false leaves the cells out of this camera's view.
    fn camera(name: &str, cells: &[WireEllipsoid], solids: &[(DVec3, f64)], seen: bool) -> CameraReply {
        let parts = cells
            .iter()
            .map(|e| {
                let c = DVec3::from(e.centre_mm.map(f64::from));
                let filled = solids.iter().any(|(p, r)| c.distance(*p) <= *r);
                let inside = if seen { 50 } else { 0 };
                PartCounts {
                    projected: seen,
                    inside,
                    inside_feature: if filled { inside } else { 0 },
                    ..PartCounts::default()
                }
            })
            .collect();
        let scores = Scores {
            frame_index: 1,
            capture_time_us: 0,
            feature_total: 0,
            parts_per_particle: 1,
            parts,
            bodies: Vec::new(),
        };
        CameraReply { camera: name.into(), scores }
    }

    #[test]
    fn a_lost_fist_is_the_targets_and_the_trunk_and_explained_arms_are_not() {
        let dims = BodyDims::from_height(1750.0, &Proportions::default());
        let pose = UpperBodyPose::standing(DVec3::new(0.0, 1640.0, 1000.0));
        let torso = TorsoFrame::new(&dims, pose.head_mm, 0.0, 0.0);
        let joints = forward(&dims, &pose).joints;
        let mut hull = Hull::new(100.0);
        let mut cells = Vec::new();
        hull.push_cells(&torso, &dims, &mut cells);
        assert_eq!(cells.len(), hull.cells());
        assert!((1000..4000).contains(&cells.len()), "{} cells", cells.len());
        // The person: the trunk below the shoulders, both arms as the estimate has them, and a
        // fist punching at head height in front of the right shoulder, which no arm explains.
        let right = torso.shoulder_mm(&dims, Side::Right);
        let fist = right + DVec3::new(-100.0, 150.0, -500.0);
        let mut solids = vec![(torso.neck_mm - DVec3::new(0.0, 300.0, 0.0), 150.0), (fist, 80.0)];
        for side in Side::BOTH {
            let (s, e, p) = joints.arm(side);
            solids.extend([(s.midpoint(e), 60.0), (e.midpoint(p), 60.0), (p, 60.0)]);
        }
        let round = Round {
            replies: vec![
                camera("a", &cells, &solids, true),
                camera("b", &cells, &solids, true),
                camera("c", &cells, &solids, true),
            ],
            missing: Vec::new(),
        };
        hull.read(&round);
        hull.find_targets(&torso, &dims, &joints);
        let near_fist = |t: &[DVec3]| t.first().is_some_and(|p| p.distance(fist) < 100.0);
        assert!(near_fist(hull.targets(Side::Right)), "right: {:?}, fist at {fist}", hull.targets(Side::Right));
        // Nearer the right shoulder, so not the left arm's; and nothing else is unexplained.
        assert!(hull.targets(Side::Left).is_empty(), "left: {:?}", hull.targets(Side::Left));
        assert!(hull.targets(Side::Right).iter().all(|p| p.distance(fist) < 150.0), "{:?}", hull.targets(Side::Right));

        // A camera that finds the fist empty makes it unoccupied: the hull is the intersection.
        let without_fist = &solids[..1];
        let mut round = round;
        round.replies[1] = camera("b", &cells, without_fist, true);
        hull.read(&round);
        hull.find_targets(&torso, &dims, &joints);
        assert!(hull.targets(Side::Right).is_empty(), "{:?}", hull.targets(Side::Right));
        // Out of a camera's view, two cameras decide.
        round.replies[1] = camera("b", &cells, &solids, false);
        hull.read(&round);
        hull.find_targets(&torso, &dims, &joints);
        assert!(near_fist(hull.targets(Side::Right)));
        // Cells laid on the last frame's torso are judged where they were probed: with the
        // person turned and moved since, the fist is still the right arm's target, and the
        // trunk, now where this frame's torso says, is still explained.
        let turned = TorsoFrame::new(&dims, pose.head_mm + DVec3::new(150.0, 0.0, -100.0), 0.3, 0.0);
        hull.push_cells(&turned, &dims, &mut cells);
        let seen = |name| camera(name, &cells, &solids, true);
        let moved = Round { replies: vec![seen("a"), seen("b"), seen("c")], missing: Vec::new() };
        hull.read(&moved);
        hull.find_targets(&torso, &dims, &joints);
        assert!(near_fist(hull.targets(Side::Right)), "{:?}, fist at {fist}", hull.targets(Side::Right));
        assert!(hull.targets(Side::Left).is_empty(), "left: {:?}", hull.targets(Side::Left));
        assert!(hull.targets(Side::Right).iter().all(|p| p.distance(fist) < 150.0), "{:?}", hull.targets(Side::Right));
        hull.push_cells(&torso, &dims, &mut cells);

        // A reply of another shape is left out; with one camera left, it alone decides.
        round.replies[0].scores.parts.pop();
        round.replies[2].scores.parts_per_particle = 2;
        hull.read(&round);
        hull.find_targets(&torso, &dims, &joints);
        assert!(hull.targets(Side::Right).is_empty(), "camera b saw nothing");
    }
}
