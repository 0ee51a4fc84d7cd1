//! The CPU a frame's work costs, stage by stage, counted in process by each thread's own CPU
//! clock: every camera's features, its scoring rounds by kind, and the tracker's step. Summed
//! over the cameras and divided by the cores, it is the least wall time a frame can take on
//! this machine however the stages overlap (`ww bench budget`).

use ww_model::wire::ScoreMode;
use ww_tracker::tracker::Particles;

/// The kinds of scoring round.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoundKind {
    /// Parts scored on their own (the root's round).
    Parts,
    /// Parts only classified (the hull probe).
    Probe,
    /// Arm hypotheses after shared parts (the shoulders' and the elbows' rounds).
    Arms,
    /// Whole bodies (the whole-body scheme's round).
    Whole,
}

impl RoundKind {
    /// Every kind, in the order they are reported.
    pub const ALL: [RoundKind; 4] = [RoundKind::Parts, RoundKind::Probe, RoundKind::Arms, RoundKind::Whole];

    /// What a round of `particles` is.
    pub fn of(particles: &Particles<'_>) -> Self {
        match (particles.mode, particles.filled_share.is_some(), particles.shared.is_empty()) {
            (ScoreMode::Parts, true, _) => RoundKind::Probe,
            (ScoreMode::Parts, false, _) => RoundKind::Parts,
            (ScoreMode::WholeBody, _, false) => RoundKind::Arms,
            (ScoreMode::WholeBody, _, true) => RoundKind::Whole,
        }
    }

    /// Its column heading.
    pub fn name(self) -> &'static str {
        match self {
            RoundKind::Parts => "root",
            RoundKind::Probe => "probe",
            RoundKind::Arms => "arms",
            RoundKind::Whole => "whole",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// CPU seconds spent, by stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Ledger {
    /// Every camera's pipeline (undistortion, plugin, scoring maps).
    pub features_s: f64,
    /// Every camera's scoring (the request's decoding, the counts, the reply's encoding), by
    /// [`RoundKind`].
    pub rounds_s: [f64; 4],
    /// The tracker's steps on their own thread (the requests' encoding and the replies'
    /// reading included, the cameras' scoring not).
    pub tracker_s: f64,
}

impl Ledger {
    /// Adds another ledger's seconds.
    pub fn add(&mut self, other: &Ledger) {
        self.features_s += other.features_s;
        for (a, b) in self.rounds_s.iter_mut().zip(other.rounds_s) {
            *a += b;
        }
        self.tracker_s += other.tracker_s;
    }

    /// Adds a round's seconds.
    pub fn add_round(&mut self, kind: RoundKind, seconds: f64) {
        self.rounds_s[kind.index()] += seconds;
    }

    /// A round kind's seconds.
    pub fn round_s(&self, kind: RoundKind) -> f64 {
        self.rounds_s[kind.index()]
    }

    /// Every stage's seconds.
    pub fn total_s(&self) -> f64 {
        self.features_s + self.rounds_s.iter().sum::<f64>() + self.tracker_s
    }

    /// This ledger less an earlier reading of the same one.
    pub fn since(&self, earlier: &Ledger) -> Ledger {
        let mut rounds_s = self.rounds_s;
        for (a, b) in rounds_s.iter_mut().zip(earlier.rounds_s) {
            *a -= b;
        }
        Ledger {
            features_s: self.features_s - earlier.features_s,
            rounds_s,
            tracker_s: self.tracker_s - earlier.tracker_s,
        }
    }
}

/// The calling thread's CPU time so far, seconds (None where the system has no such clock).
#[cfg(unix)]
#[allow(unsafe_code)]
pub fn thread_cpu_s() -> Option<f64> {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid timespec for the call to write; the clock id is a constant.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0;
    ok.then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
}

/// The calling thread's CPU time so far, seconds (None where the system has no such clock).
#[cfg(not(unix))]
pub fn thread_cpu_s() -> Option<f64> {
    None
}

/// Runs `f`, adding the CPU time the calling thread spent in it to `*seconds`.
pub fn charge<T>(seconds: &mut f64, f: impl FnOnce() -> T) -> T {
    let before = thread_cpu_s();
    let out = f();
    if let (Some(a), Some(b)) = (before, thread_cpu_s()) {
        *seconds += b - a;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use ww_model::wire::WireEllipsoid;

    #[test]
    fn the_thread_clock_counts_work_and_not_sleep() {
        let Some(start) = thread_cpu_s() else { return };
        let mut busy = 0.0;
        let mut x = 1.0f64;
        charge(&mut busy, || {
            while thread_cpu_s().is_some_and(|t| t - start < 0.02) {
                x = (x * 1.000_001).sqrt() + 1.0;
            }
        });
        assert!(x > 1.0);
        assert!((0.02..0.5).contains(&busy), "20 ms of work counted as {busy} s");
        let mut idle = 0.0;
        charge(&mut idle, || std::thread::sleep(std::time::Duration::from_millis(30)));
        assert!(idle < 0.01, "a 30 ms sleep counted as {idle} s of CPU");
    }

    #[test]
    fn rounds_are_told_apart_by_their_request() {
        let one = WireEllipsoid { centre_mm: [0.0; 3], semi_axes_mm: [1.0; 3], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] };
        let e = [one; 2];
        assert_eq!(RoundKind::of(&Particles::parts(2, &e)), RoundKind::Parts);
        assert_eq!(RoundKind::of(&Particles::parts(1, &e).filled_share(0.4)), RoundKind::Probe);
        assert_eq!(RoundKind::of(&Particles::whole(&e[..1], 2, &e)), RoundKind::Arms);
        assert_eq!(RoundKind::of(&Particles::whole(&[], 2, &e)), RoundKind::Whole);
    }

    #[test]
    fn a_ledger_less_its_earlier_reading_is_what_came_between() {
        let mut l = Ledger::default();
        l.add_round(RoundKind::Arms, 0.5);
        l.features_s = 0.25;
        let earlier = l;
        l.add_round(RoundKind::Arms, 0.125);
        l.add_round(RoundKind::Parts, 1.0);
        l.tracker_s += 2.0;
        let d = l.since(&earlier);
        assert_eq!(d.round_s(RoundKind::Arms), 0.125);
        assert_eq!(d.round_s(RoundKind::Parts), 1.0);
        assert_eq!((d.features_s, d.tracker_s), (0.0, 2.0));
        assert_eq!(d.total_s(), 3.125);
    }
}
