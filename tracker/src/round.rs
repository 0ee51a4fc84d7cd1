//! A scoring round: what it scores ([`Particles`]), what came back ([`Round`]), and the
//! [`Transport`] that runs it against the cameras (Zenoh agents, in-process agents in
//! `ww eval`, or a test double).

use ww_model::wire::{FrameSelector, ScoreMode, ScoreRequest, Scores, WireEllipsoid};

/// One camera's answer to a round.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraReply {
    /// The camera.
    pub camera: String,
    /// Its scores.
    pub scores: Scores,
}

/// The answers of one scoring round.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Round {
    /// Cameras that answered in time.
    pub replies: Vec<CameraReply>,
    /// Cameras that did not (left out of this round), with why.
    pub missing: Vec<(String, String)>,
}

/// What one round scores: `ellipsoids`, `parts_per_particle` a particle, each particle led by
/// the `shared` ones (whole-body mode only), which get no counts.
#[derive(Debug, Clone, Copy)]
pub struct Particles<'a> {
    /// How the parts of a particle are scored.
    pub mode: ScoreMode,
    /// The parts every particle starts with.
    pub shared: &'a [WireEllipsoid],
    /// Each particle's own parts.
    pub parts_per_particle: u16,
    /// The particles' own parts, particle by particle.
    pub ellipsoids: &'a [WireEllipsoid],
    /// Own parts (a bit each) counted for their coverage only: their boundary is not read.
    pub cover_only: u16,
    /// Set: the parts are only classified against this share of feature
    /// (`ScoreRequest::filled_share`).
    pub filled_share: Option<f64>,
}

impl<'a> Particles<'a> {
    /// Each part scored on its own.
    pub fn parts(parts_per_particle: u16, ellipsoids: &'a [WireEllipsoid]) -> Self {
        Self { mode: ScoreMode::Parts, shared: &[], parts_per_particle, ellipsoids, cover_only: 0, filled_share: None }
    }

    /// A particle's parts scored together, after `shared`.
    pub fn whole(shared: &'a [WireEllipsoid], parts_per_particle: u16, ellipsoids: &'a [WireEllipsoid]) -> Self {
        Self { mode: ScoreMode::WholeBody, shared, parts_per_particle, ellipsoids, cover_only: 0, filled_share: None }
    }

    /// With own part `k` counted for its coverage only where bit `k` is set.
    pub fn cover_only(self, cover_only: u16) -> Self {
        Self { cover_only, ..self }
    }

    /// With the parts (each counted for its coverage only, in parts mode) only classified
    /// against `share` of feature.
    pub fn filled_share(self, share: f64) -> Self {
        Self { filled_share: Some(share), ..self }
    }

    /// The scoring request `id` for frame `frame`.
    pub fn request(&self, id: u64, frame: u64) -> ScoreRequest {
        let ellipsoids = self.ellipsoids.to_vec();
        let req = ScoreRequest::new(id, FrameSelector::Index(frame), self.mode, self.parts_per_particle, ellipsoids)
            .with_shared(self.shared.to_vec())
            .with_cover_only(self.cover_only);
        ScoreRequest { filled_share: self.filled_share, ..req }
    }
}

/// How the tracker reaches the cameras.
pub trait Transport {
    /// Scores `particles` against frame `frame` in every camera that answers before the
    /// round's deadline.
    fn round(&mut self, frame: u64, particles: Particles<'_>) -> Round;

    /// Sends a round and returns before its answers where the transport can, so rounds started
    /// together are in flight together (Zenoh: a camera scores the second while the tracker
    /// reads the first). By default it runs the round at once. The answers are the same either
    /// way; cameras answer rounds in the order they were started.
    fn start(&mut self, frame: u64, particles: Particles<'_>) -> Pending {
        Pending::done(self.round(frame, particles))
    }
}

/// A round started and not yet read: [`Pending::wait`] gives its answers.
pub struct Pending(PendingRound);

enum PendingRound {
    Done(Round),
    InFlight(Box<dyn FnOnce() -> Round>),
}

impl Pending {
    /// A round already answered.
    pub fn done(round: Round) -> Self {
        Self(PendingRound::Done(round))
    }

    /// A round whose answers `collect` waits for.
    pub fn in_flight(collect: impl FnOnce() -> Round + 'static) -> Self {
        Self(PendingRound::InFlight(Box::new(collect)))
    }

    /// Its answers (waiting for them, up to the round's deadline).
    pub fn wait(self) -> Round {
        match self.0 {
            PendingRound::Done(round) => round,
            PendingRound::InFlight(collect) => collect(),
        }
    }
}

impl std::fmt::Debug for Pending {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            PendingRound::Done(round) => f.debug_tuple("Pending::Done").field(round).finish(),
            PendingRound::InFlight(_) => f.write_str("Pending::InFlight"),
        }
    }
}
