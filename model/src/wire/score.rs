//! The scoring service's request and reply (`{prefix}/cam/{id}/score`, postcard): the tracker
//! sends particles as world-space ellipsoids, each agent answers with raw counts per particle and
//! part for its own camera (DESIGN.md section 5), so the tracker can combine cameras properly.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use super::packed::{self, Record, put_u32, u32_at};
use super::{WIRE_VERSION, WireError, decode, encode};
use crate::quadric::Ellipsoid;

/// An ellipsoid on the wire (f32 is plenty for mm and halves the payload).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WireEllipsoid {
    /// Centre, world mm.
    pub centre_mm: [f32; 3],
    /// Semi-axes, mm.
    pub semi_axes_mm: [f32; 3],
    /// Local -> world rotation, quaternion x, y, z, w.
    pub rotation_xyzw: [f32; 4],
}

impl From<&Ellipsoid> for WireEllipsoid {
    fn from(e: &Ellipsoid) -> Self {
        let c = e.centre_mm.as_vec3().to_array();
        let s = e.semi_axes_mm.as_vec3().to_array();
        let r = e.rotation.as_quat().to_array();
        Self { centre_mm: c, semi_axes_mm: s, rotation_xyzw: r }
    }
}

impl WireEllipsoid {
    /// Back to an ellipsoid; `None` when a value is not finite or a semi-axis not positive.
    pub fn to_ellipsoid(&self) -> Option<Ellipsoid> {
        let finite = self.centre_mm.iter().chain(&self.semi_axes_mm).chain(&self.rotation_xyzw).all(|v| v.is_finite());
        let q = DQuat::from_xyzw(
            f64::from(self.rotation_xyzw[0]),
            f64::from(self.rotation_xyzw[1]),
            f64::from(self.rotation_xyzw[2]),
            f64::from(self.rotation_xyzw[3]),
        );
        if !finite || self.semi_axes_mm.iter().any(|&s| s <= 0.0) || q.length_squared() < 1e-6 {
            return None;
        }
        Some(Ellipsoid {
            centre_mm: DVec3::from_array(self.centre_mm.map(f64::from)),
            semi_axes_mm: DVec3::from_array(self.semi_axes_mm.map(f64::from)),
            rotation: q.normalize(),
        })
    }
}

impl Record for WireEllipsoid {
    const BYTES: usize = 40;

    fn write(&self, out: &mut [u8]) {
        let out = &mut out[..Self::BYTES];
        for (k, v) in self.centre_mm.iter().chain(&self.semi_axes_mm).chain(&self.rotation_xyzw).enumerate() {
            put_u32(out, 4 * k, v.to_bits());
        }
    }

    fn read(bytes: &[u8]) -> Option<Self> {
        let bytes = &bytes[..Self::BYTES];
        let f = |k: usize| f32::from_bits(u32_at(bytes, 4 * k));
        Some(Self {
            centre_mm: [f(0), f(1), f(2)],
            semi_axes_mm: [f(3), f(4), f(5)],
            rotation_xyzw: [f(6), f(7), f(8), f(9)],
        })
    }
}

/// Which frame to score against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrameSelector {
    /// The newest processed frame.
    Latest,
    /// A frame by index (from the agents' short ring of recent frames).
    Index(u64),
}

/// How the ellipsoids of a particle are scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ScoreMode {
    /// Each part on its own (the decomposed scheme).
    Parts,
    /// The parts of a particle together: edges occluded by nearer parts are left out, and the
    /// union's feature coverage is counted (the whole-body scheme's `L_body`).
    WholeBody,
}

/// A scoring request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScoreRequest {
    /// Always [`WIRE_VERSION`] when encoded here.
    pub version: u16,
    /// Echoed in the reply.
    pub request_id: u64,
    /// The frame.
    pub frame: FrameSelector,
    /// The mode.
    pub mode: ScoreMode,
    /// Whole-body mode: ellipsoids every particle starts with (an arm hypothesis's head and
    /// shoulders), sent once. They occlude and belong to each particle's union like its own
    /// parts, but get no counts of their own. Empty in parts mode.
    #[serde(with = "packed")]
    pub shared: Vec<WireEllipsoid>,
    /// Each particle's own ellipsoids (after the shared ones).
    pub parts_per_particle: u16,
    /// `particles * parts_per_particle` ellipsoids, particle by particle.
    #[serde(with = "packed")]
    pub ellipsoids: Vec<WireEllipsoid>,
    /// Bit `k` set: own part `k` of every particle is counted for its coverage only
    /// (`projected`, `inside`, `inside_feature`; the boundary counts are zero and cost nothing).
    /// For parts whose outline nobody reads: the hull probe's cells, the space above the head.
    pub cover_only: u16,
    /// Set: the parts (every one counted for its coverage only, in parts mode) are only
    /// classified against this share of feature ([`Coverage`]), as the hull probe reads them: not seen
    /// (`inside == 0`), seen and filled (`inside_feature >= share * inside`, in f64), or seen
    /// and not. A part's counts are then its exact counts or, where the agent decided without
    /// counting, stand-ins that classify the same: zeros (not seen), `inside = 1` with
    /// `inside_feature = 1` (filled) or `0` (not).
    pub filled_share: Option<f64>,
}

impl ScoreRequest {
    /// A request of the current version.
    pub fn new(
        request_id: u64,
        frame: FrameSelector,
        mode: ScoreMode,
        parts_per_particle: u16,
        ellipsoids: Vec<WireEllipsoid>,
    ) -> Self {
        Self {
            version: WIRE_VERSION,
            request_id,
            frame,
            mode,
            shared: Vec::new(),
            parts_per_particle,
            ellipsoids,
            cover_only: 0,
            filled_share: None,
        }
    }

    /// With the own parts of `cover_only`'s bits counted for their coverage only.
    pub fn with_cover_only(mut self, cover_only: u16) -> Self {
        self.cover_only = cover_only;
        self
    }

    /// With the parts only classified against `share` of feature (see [`Self::filled_share`]).
    pub fn with_filled_share(mut self, share: f64) -> Self {
        self.filled_share = Some(share);
        self
    }

    /// With `shared` ellipsoids leading every particle (whole-body mode).
    pub fn with_shared(mut self, shared: Vec<WireEllipsoid>) -> Self {
        self.shared = shared;
        self
    }

    /// Number of particles.
    pub fn particles(&self) -> usize {
        self.ellipsoids.len() / usize::from(self.parts_per_particle.max(1))
    }

    /// Encodes to postcard.
    pub fn encode(&self) -> Vec<u8> {
        encode(self)
    }

    /// Decodes and checks the shape.
    pub fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        let r: Self = decode(bytes, "score request")?;
        let ppp = usize::from(r.parts_per_particle);
        let size = |message: String| Err(WireError::Size { what: "score request", message });
        if ppp == 0 || ppp > 16 || !r.ellipsoids.len().is_multiple_of(ppp) {
            return size(format!(
                "{} ellipsoids do not split into particles of {ppp} parts (1 to 16)",
                r.ellipsoids.len()
            ));
        }
        if r.shared.len() + ppp > 16 {
            return size(format!("{} shared and {ppp} own parts: a particle has at most 16", r.shared.len()));
        }
        if ppp < 16 && r.cover_only >> ppp != 0 {
            return size(format!("cover_only {:#06x} names parts past a particle's {ppp}", r.cover_only));
        }
        if !r.shared.is_empty() && r.mode == ScoreMode::Parts {
            return size(format!("{} shared parts in parts mode (they only count in whole-body mode)", r.shared.len()));
        }
        if let Some(share) = r.filled_share {
            let every_part = if ppp == 16 { u16::MAX } else { (1 << ppp) - 1 };
            if !(0.0..=1.0).contains(&share) || r.mode != ScoreMode::Parts || r.cover_only != every_part {
                return size(format!(
                    "filled_share {share} needs a share from 0 to 1, parts mode and every part counted for its \
                     coverage only (cover_only {:#06x}, {ppp} parts)",
                    r.cover_only
                ));
            }
        }
        Ok(r)
    }
}

/// Raw counts of one part in one camera (DESIGN.md section 5). Distances are in 1/16 pixel.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PartCounts {
    /// Whether the part projected (in front of the camera, overlapping the image).
    pub projected: bool,
    /// Pixels inside the outline.
    pub inside: u32,
    /// Of those, feature pixels.
    pub inside_feature: u32,
    /// Boundary pixels (inside, with a 4-neighbour outside), occluded ones left out.
    pub boundary: u32,
    /// Of those, within the edge tolerance of a feature pixel.
    pub boundary_matched: u32,
    /// Sum over the boundary of the distance to the nearest feature pixel, capped, 1/16 px.
    pub boundary_dist_sum: u32,
    /// Boundary pixels left out because a nearer part covers them (whole-body mode).
    pub boundary_occluded: u32,
}

impl Record for PartCounts {
    const BYTES: usize = 25;

    fn write(&self, out: &mut [u8]) {
        let out = &mut out[..Self::BYTES];
        out[0] = u8::from(self.projected);
        for (k, v) in [
            self.inside,
            self.inside_feature,
            self.boundary,
            self.boundary_matched,
            self.boundary_dist_sum,
            self.boundary_occluded,
        ]
        .into_iter()
        .enumerate()
        {
            put_u32(out, 1 + 4 * k, v);
        }
    }

    fn read(bytes: &[u8]) -> Option<Self> {
        let bytes = &bytes[..Self::BYTES];
        let projected = match bytes[0] {
            0 => false,
            1 => true,
            _ => return None,
        };
        let u = |k: usize| u32_at(bytes, 1 + 4 * k);
        Some(Self {
            projected,
            inside: u(0),
            inside_feature: u(1),
            boundary: u(2),
            boundary_matched: u(3),
            boundary_dist_sum: u(4),
            boundary_occluded: u(5),
        })
    }
}

/// A part's coverage class against a share of feature: how the hull probe reads a cell's counts
/// (tracker/src/hull.rs), and what a request with [`ScoreRequest::filled_share`] asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coverage {
    /// No pixel of it in the image.
    Unseen,
    /// Seen, with less than the share of its pixels feature.
    Open,
    /// Seen, at least the share of its pixels feature.
    Filled,
}

impl Coverage {
    /// The class of exact counts: seen when a pixel is inside, filled when
    /// `inside_feature >= share * inside` (the probe's own test, in f64).
    pub fn of(counts: &PartCounts, share: f64) -> Self {
        if !counts.projected || counts.inside == 0 {
            Self::Unseen
        } else if f64::from(counts.inside_feature) < share * f64::from(counts.inside) {
            Self::Open
        } else {
            Self::Filled
        }
    }

    /// The smallest counts of this class (the stand-ins of [`ScoreRequest::filled_share`]).
    pub fn stand_in(self) -> PartCounts {
        let (projected, inside, inside_feature) = match self {
            Self::Unseen => (false, 0, 0),
            Self::Open => (true, 1, 0),
            Self::Filled => (true, 1, 1),
        };
        PartCounts { projected, inside, inside_feature, ..PartCounts::default() }
    }
}

/// Counts of a particle's parts together (whole-body mode).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BodyCounts {
    /// Pixels inside the union of the parts.
    pub union_inside: u32,
    /// Of those, feature pixels.
    pub union_feature: u32,
}

impl Record for BodyCounts {
    const BYTES: usize = 8;

    fn write(&self, out: &mut [u8]) {
        let out = &mut out[..Self::BYTES];
        put_u32(out, 0, self.union_inside);
        put_u32(out, 4, self.union_feature);
    }

    fn read(bytes: &[u8]) -> Option<Self> {
        let bytes = &bytes[..Self::BYTES];
        Some(Self { union_inside: u32_at(bytes, 0), union_feature: u32_at(bytes, 4) })
    }
}

/// Why an agent could not score.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum ScoreError {
    /// The frame is not (or no longer) in the ring.
    FrameNotAvailable {
        /// The frame asked for.
        requested: u64,
        /// Oldest frame held.
        oldest: Option<u64>,
        /// Newest frame held.
        newest: Option<u64>,
    },
    /// No frame has been processed yet.
    NoFrameYet,
    /// The request could not be decoded.
    Malformed {
        /// What was wrong.
        message: String,
    },
    /// More particles than the agent accepts.
    TooManyParticles {
        /// Particles sent.
        got: u32,
        /// The agent's limit.
        limit: u32,
    },
}

impl std::fmt::Display for ScoreError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ScoreError::FrameNotAvailable { requested, oldest, newest } => {
                write!(f, "frame {requested} is not available (held: {oldest:?} to {newest:?})")
            }
            ScoreError::NoFrameYet => f.write_str("no frame processed yet"),
            ScoreError::Malformed { message } => write!(f, "malformed request: {message}"),
            ScoreError::TooManyParticles { got, limit } => write!(f, "{got} particles, the limit is {limit}"),
        }
    }
}

/// Successful scores.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Scores {
    /// The frame scored.
    pub frame_index: u64,
    /// Its capture time, microseconds since the Unix epoch.
    pub capture_time_us: u64,
    /// Feature pixels in the whole frame.
    pub feature_total: u32,
    /// Parts per particle (the request's own parts; shared parts get no counts).
    pub parts_per_particle: u16,
    /// Per particle and own part, particle by particle.
    #[serde(with = "packed")]
    pub parts: Vec<PartCounts>,
    /// Per particle (whole-body mode only).
    #[serde(with = "packed")]
    pub bodies: Vec<BodyCounts>,
}

/// A scoring reply.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScoreReply {
    /// Always [`WIRE_VERSION`] when encoded here.
    pub version: u16,
    /// The request's id.
    pub request_id: u64,
    /// The answering camera.
    pub camera: String,
    /// The scores, or why not.
    pub result: Result<Scores, ScoreError>,
}

impl ScoreReply {
    /// A reply of the current version.
    pub fn new(request_id: u64, camera: &str, result: Result<Scores, ScoreError>) -> Self {
        Self { version: WIRE_VERSION, request_id, camera: camera.to_owned(), result }
    }

    /// Encodes to postcard.
    pub fn encode(&self) -> Vec<u8> {
        encode(self)
    }

    /// Decodes.
    pub fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        decode(bytes, "score reply")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_and_replies_round_trip() {
        let e = Ellipsoid {
            centre_mm: DVec3::new(1.0, 2.0, 3.0),
            semi_axes_mm: DVec3::new(4.0, 5.0, 6.0),
            rotation: DQuat::from_rotation_y(0.3),
        };
        let w = WireEllipsoid::from(&e);
        let back = w.to_ellipsoid().unwrap();
        assert!((back.centre_mm - e.centre_mm).length() < 1e-5 && back.rotation.angle_between(e.rotation) < 1e-6);
        let req = ScoreRequest::new(9, FrameSelector::Index(4), ScoreMode::Parts, 2, vec![w; 6]);
        assert_eq!(ScoreRequest::decode(&req.encode()).unwrap(), req);
        assert_eq!(req.particles(), 3);
        let odd = ScoreRequest::new(9, FrameSelector::Latest, ScoreMode::Parts, 4, vec![w; 6]);
        assert!(matches!(ScoreRequest::decode(&odd.encode()), Err(WireError::Size { .. })));
        let arms =
            ScoreRequest::new(9, FrameSelector::Latest, ScoreMode::WholeBody, 2, vec![w; 6]).with_shared(vec![w; 2]);
        assert_eq!(ScoreRequest::decode(&arms.encode()).unwrap(), arms);
        let many =
            ScoreRequest::new(9, FrameSelector::Latest, ScoreMode::WholeBody, 2, vec![w; 6]).with_shared(vec![w; 15]);
        assert!(matches!(ScoreRequest::decode(&many.encode()), Err(WireError::Size { .. })));
        let parts = ScoreRequest::new(9, FrameSelector::Latest, ScoreMode::Parts, 2, vec![w; 6]).with_shared(vec![w]);
        assert!(matches!(ScoreRequest::decode(&parts.encode()), Err(WireError::Size { .. })));
        let cover = ScoreRequest::new(9, FrameSelector::Latest, ScoreMode::Parts, 2, vec![w; 6]).with_cover_only(0b10);
        assert_eq!(ScoreRequest::decode(&cover.encode()).unwrap(), cover);
        let past = ScoreRequest::new(9, FrameSelector::Latest, ScoreMode::Parts, 2, vec![w; 6]).with_cover_only(0b100);
        let err = ScoreRequest::decode(&past.encode()).unwrap_err();
        assert!(err.to_string().contains("cover_only 0x0004 names parts past a particle's 2"), "{err}");
        let rep = ScoreReply::new(9, "left", Err(ScoreError::TooManyParticles { got: 9, limit: 2 }));
        assert_eq!(ScoreReply::decode(&rep.encode()).unwrap(), rep);
        let bad = WireEllipsoid { semi_axes_mm: [0.0, 1.0, 1.0], ..w };
        assert!(bad.to_ellipsoid().is_none());
    }

    #[test]
    fn a_filled_share_needs_every_part_counted_for_its_coverage_in_parts_mode() {
        let w =
            WireEllipsoid { centre_mm: [0.0, 1.0, 2.0], semi_axes_mm: [50.0; 3], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] };
        let cells = |ppp: u16, cover_only: u16| {
            ScoreRequest::new(9, FrameSelector::Latest, ScoreMode::Parts, ppp, vec![w; 6]).with_cover_only(cover_only)
        };
        let probe = cells(1, 1).with_filled_share(0.4);
        assert_eq!(ScoreRequest::decode(&probe.encode()).unwrap().filled_share, Some(0.4));
        assert_eq!(
            ScoreRequest::decode(&cells(2, 0b11).with_filled_share(1.0).encode()).unwrap().filled_share,
            Some(1.0)
        );
        let refused = [
            cells(1, 0).with_filled_share(0.4),
            cells(2, 0b01).with_filled_share(0.4),
            cells(1, 1).with_filled_share(1.5),
            cells(1, 1).with_filled_share(f64::NAN),
            ScoreRequest { mode: ScoreMode::WholeBody, ..cells(1, 1).with_filled_share(0.4) },
        ];
        for req in refused {
            let err = ScoreRequest::decode(&req.encode()).unwrap_err();
            assert!(err.to_string().contains("needs a share from 0 to 1, parts mode and every part"), "{err}");
        }
    }

    #[test]
    fn counts_travel_as_fixed_width_records() {
        let part = |k: u32| PartCounts {
            projected: k.is_multiple_of(2),
            inside: k,
            inside_feature: k / 2,
            boundary: 3 * k,
            boundary_matched: k + 1,
            boundary_dist_sum: u32::MAX - k,
            boundary_occluded: 7 * k,
        };
        let parts: Vec<PartCounts> = (0..300).map(part).collect();
        let bodies = (0..150).map(|k| BodyCounts { union_inside: k * 11, union_feature: k }).collect();
        let scores =
            Scores { frame_index: 5, capture_time_us: 6, feature_total: 7, parts_per_particle: 2, parts, bodies };
        let reply = ScoreReply::new(3, "ceiling", Ok(scores));
        let bytes = reply.encode();
        assert_eq!(ScoreReply::decode(&bytes).unwrap(), reply);
        // 25 bytes a part and 8 a body, and a few dozen for the rest.
        let records = 300 * PartCounts::BYTES + 150 * BodyCounts::BYTES;
        assert!((records..records + 40).contains(&bytes.len()), "{} bytes", bytes.len());
        // A `projected` flag other than 0 or 1 is refused, not read as true.
        let first_flag = bytes.len() - records - 2;
        assert_eq!(bytes[first_flag], 1, "part 0 projected");
        let mut flagged = bytes.clone();
        flagged[first_flag] = 2;
        let err = ScoreReply::decode(&flagged).unwrap_err();
        assert!(matches!(err, WireError::Malformed { .. }), "{err}");
        let e = WireEllipsoid {
            centre_mm: [1.5, -2.0, 3e3],
            semi_axes_mm: [4.0, 5.0, 6.0],
            rotation_xyzw: [0.0, 0.6, 0.0, 0.8],
        };
        let req =
            ScoreRequest::new(9, FrameSelector::Latest, ScoreMode::WholeBody, 1, vec![e; 50]).with_shared(vec![e]);
        let bytes = req.encode();
        assert_eq!(ScoreRequest::decode(&bytes).unwrap(), req);
        assert!((51 * WireEllipsoid::BYTES..51 * WireEllipsoid::BYTES + 30).contains(&bytes.len()), "{}", bytes.len());
    }
}
