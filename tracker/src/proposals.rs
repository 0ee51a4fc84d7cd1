//! Hand proposals (docs/tracker.md, "Hand proposals"): some of each arm's explorers are drawn
//! with the hand at a place of the silhouettes' hull the body estimate leaves unexplained
//! ([`crate::hull`]) instead of anywhere. The explorers drawn anywhere rarely find an arm that
//! moved far in a few frames (a punch while both arm estimates sat on the other arm); these
//! start where the data says a limb is, and the scores decide as for any explorer.

use glam::DVec3;
use ww_model::body::{BodyDims, Joints, Side, TorsoFrame};
use ww_model::config::TransitionConfig;
use ww_model::rng::Rng;
use ww_model::wire::WireEllipsoid;

use crate::filter::Filter;
use crate::hull::{FILLED_SHARE, Hull};
use crate::reach::{reach, toward_target};
use crate::round::{Particles, Round};
use crate::spaces::{ShoulderSpace, SwingSpace};

/// The hull probe and the proposals' own random numbers (the filters' streams stay as they are
/// without proposals).
#[derive(Debug, Clone)]
pub struct Proposals {
    hull: Hull,
    share: f64,
    rng: Rng,
    ellipsoids: Vec<WireEllipsoid>,
}

/// One side's arm filters, shoulder and elbow (partitioned: particle i of each is one arm).
pub type ArmFilters<'a> = (&'a mut Filter<ShoulderSpace>, &'a mut Filter<SwingSpace>);

impl Proposals {
    /// Proposals for `share` of each arm filter's particles, the hull probed in cells of
    /// `cell_mm`.
    pub fn new(share: f64, cell_mm: f64, seed: u64) -> Self {
        Self { hull: Hull::new(cell_mm), share, rng: Rng::derive(seed, 0x4841_4e44), ellipsoids: Vec::new() }
    }

    /// The hull probe's round on `torso` (the last frame's: it goes out with the root's round),
    /// its cells only classified: seen or not, and filled or not.
    pub fn probe(&mut self, torso: &TorsoFrame, dims: &BodyDims) -> Particles<'_> {
        self.hull.push_cells(torso, dims, &mut self.ellipsoids);
        Particles::parts(1, &self.ellipsoids).cover_only(1).filled_share(FILLED_SHARE)
    }

    /// Reads the probe's `round`, finds the places the estimate `joints` (on this frame's
    /// `torso`) leaves unexplained, and redraws that many of each arm's explorers (after the
    /// transition) reaching for them, the targets taken in turn. A side without targets keeps
    /// its explorers.
    pub fn propose(
        &mut self,
        round: &Round,
        (torso, dims, joints): (&TorsoFrame, &BodyDims, &Joints),
        arms: [ArmFilters<'_>; 2],
        t: &TransitionConfig,
    ) {
        self.hull.read(round);
        self.hull.find_targets(torso, dims, joints);
        let jitter = 0.5 * self.hull.cell_mm();
        for (side, (shoulders, elbows)) in Side::BOTH.into_iter().zip(arms) {
            let targets = self.hull.targets(side);
            if targets.is_empty() {
                continue;
            }
            let n = shoulders.particles().len().min(elbows.particles().len());
            let wanted = (self.share * n as f64).round() as usize;
            let offset = shoulders.estimate.offset_mm;
            let limits = (shoulders.space.swing.limit, elbows.space.limit);
            let slots = proposal_slots(n, t).take(wanted);
            for (k, i) in slots.enumerate() {
                let j = DVec3::new(self.rng.range(-1.0, 1.0), self.rng.range(-1.0, 1.0), self.rng.range(-1.0, 1.0));
                let target = targets[k % targets.len()] + j * jitter;
                let clamp = |o| shoulders.space.clamp_offset(o);
                let offset = toward_target(torso, dims, side, offset, target, clamp);
                let (shoulder, elbow) = reach(torso, dims, side, offset, target, (&limits.0, &limits.1), &mut self.rng);
                shoulders.set_particle(i, shoulder);
                elbows.set_particle(i, elbow);
            }
        }
    }
}

/// The explorer positions a proposal may take: every other explorer first (so the explorers
/// drawn anywhere go on searching beside the proposals), then the rest.
fn proposal_slots(n: usize, t: &TransitionConfig) -> impl Iterator<Item = usize> {
    let explorers = move || (0..n).filter(move |&i| Filter::<SwingSpace>::is_explorer(i, t));
    let odd = explorers().enumerate().filter(|(k, _)| k % 2 == 1).map(|(_, i)| i);
    let even = explorers().enumerate().filter(|(k, _)| k % 2 == 0).map(|(_, i)| i);
    odd.chain(even)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proposals_take_every_other_explorer_first() {
        let t = TransitionConfig { explore_share: 0.1, ..TransitionConfig::default() };
        let slots: Vec<usize> = proposal_slots(50, &t).collect();
        assert_eq!(slots, [19, 39, 9, 29, 49]);
        let none = TransitionConfig { explore_share: 0.0, ..t };
        assert_eq!(proposal_slots(50, &none).count(), 0, "no explorers, no proposals");
    }
}
