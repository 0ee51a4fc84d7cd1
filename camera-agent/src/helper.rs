//! A request's particles in chunks, and a second scoring thread at idle priority that takes
//! chunks only while a core would otherwise be idle.
//!
//! Three agents share two cores in the one-machine booth, and a round ends with its slowest
//! camera: once the others have answered, a core waits. The helper fills that wait. At
//! `SCHED_IDLE` it never takes a core from a runnable thread, so while every agent is busy
//! it costs nothing. A chunk it holds when the scoring thread runs out is scored again by the
//! scoring thread, so a starved helper never delays an answer. Either thread's counts of a chunk
//! are the same (the scorer is exact), so the answer does not depend on who scored what.

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::thread::JoinHandle;

use ww_model::quadric::Ellipsoid;
use ww_model::wire::{BodyCounts, PartCounts, ScoreMode, ScoreRequest, WireEllipsoid};
use ww_scoring::Scorer;

use crate::pipeline::ProcessedFrame;

/// Particles a thread takes at a time: consecutive particles share parts (an arm round's
/// head and shoulders, an elbow round's upper arm), which a scorer keeps between them.
const CHUNK_PARTICLES: usize = 32;

/// One request against one frame, shared by the threads that score it.
#[derive(Debug)]
pub(crate) struct Job {
    req: ScoreRequest,
    frame: Arc<ProcessedFrame>,
    /// The valid shared parts, and whether all were.
    shared: Vec<Ellipsoid>,
    shared_valid: bool,
    next: AtomicUsize,
    chunks: usize,
    results: Mutex<Results>,
    /// Chunks a helper's counts were taken for.
    helped: AtomicUsize,
}

/// The counts so far, in request order; `done[c]`: chunk `c` is in.
#[derive(Debug, Default)]
struct Results {
    parts: Vec<PartCounts>,
    bodies: Vec<BodyCounts>,
    done: Vec<bool>,
}

impl Job {
    /// A job for `req` on `frame`.
    pub(crate) fn new(req: ScoreRequest, frame: Arc<ProcessedFrame>) -> Self {
        let shared: Vec<Ellipsoid> = req.shared.iter().filter_map(|w| w.to_ellipsoid()).collect();
        let shared_valid = shared.len() == req.shared.len();
        let particles = req.particles();
        let chunks = particles.div_ceil(CHUNK_PARTICLES);
        let bodies = if req.mode == ScoreMode::WholeBody { particles } else { 0 };
        let results = Results {
            parts: vec![PartCounts::default(); req.ellipsoids.len()],
            bodies: vec![BodyCounts::default(); bodies],
            done: vec![false; chunks],
        };
        Self {
            req,
            frame,
            shared,
            shared_valid,
            next: AtomicUsize::new(0),
            chunks,
            results: Mutex::new(results),
            helped: AtomicUsize::new(0),
        }
    }

    /// How many chunks it has.
    pub(crate) fn chunks(&self) -> usize {
        self.chunks
    }

    /// How many chunks a helper's counts were taken for.
    #[cfg(test)]
    pub(crate) fn helped(&self) -> usize {
        self.helped.load(Ordering::Relaxed)
    }

    /// The next chunk no thread has taken.
    pub(crate) fn claim(&self) -> Option<usize> {
        let c = self.next.fetch_add(1, Ordering::Relaxed);
        (c < self.chunks).then_some(c)
    }

    /// Chunk `c`'s particles.
    fn particles(&self, c: usize) -> Range<usize> {
        c * CHUNK_PARTICLES..((c + 1) * CHUNK_PARTICLES).min(self.req.particles())
    }

    /// Stores chunk `c`'s counts unless another thread's are in.
    fn store(&self, c: usize, worker: &Worker, helper: bool) {
        let mut r = self.results.lock().unwrap_or_else(PoisonError::into_inner);
        if r.done[c] {
            return;
        }
        r.done[c] = true;
        if helper {
            self.helped.fetch_add(1, Ordering::Relaxed);
        }
        let range = self.particles(c);
        let ppp = usize::from(self.req.parts_per_particle);
        r.parts[range.start * ppp..range.end * ppp].copy_from_slice(&worker.out_parts);
        if !r.bodies.is_empty() {
            r.bodies[range].copy_from_slice(&worker.out_bodies);
        }
    }

    /// Scores every chunk with `worker`, with whatever help comes, and returns the counts.
    pub(crate) fn run(&self, worker: &mut Worker) -> (Vec<PartCounts>, Vec<BodyCounts>) {
        while let Some(c) = self.claim() {
            worker.score(self, c);
            self.store(c, worker, false);
        }
        // The chunks a helper still holds: scored here too, so a starved helper costs no wait.
        for c in 0..self.chunks {
            if !self.results.lock().unwrap_or_else(PoisonError::into_inner).done[c] {
                worker.score(self, c);
                self.store(c, worker, false);
            }
        }
        // Every chunk is in, so a helper's late chunk is dropped.
        let mut r = self.results.lock().unwrap_or_else(PoisonError::into_inner);
        (std::mem::take(&mut r.parts), std::mem::take(&mut r.bodies))
    }
}

/// One thread's scorer and buffers.
#[derive(Debug, Clone)]
pub(crate) struct Worker {
    scorer: Scorer,
    parts: Vec<Ellipsoid>,
    valid: Vec<bool>,
    counts: Vec<PartCounts>,
    out_parts: Vec<PartCounts>,
    out_bodies: Vec<BodyCounts>,
}

impl Worker {
    pub(crate) fn new(scorer: Scorer) -> Self {
        Self {
            scorer,
            parts: Vec::new(),
            valid: Vec::new(),
            counts: Vec::new(),
            out_parts: Vec::new(),
            out_bodies: Vec::new(),
        }
    }

    /// Scores chunk `c` of `job` into `out_parts` and `out_bodies`.
    fn score(&mut self, job: &Job, c: usize) {
        let req = &job.req;
        let ppp = usize::from(req.parts_per_particle);
        let context = job.shared.len();
        let occlusion = req.mode == ScoreMode::WholeBody;
        let range = job.particles(c);
        self.out_parts.clear();
        self.out_bodies.clear();
        let ellipsoids = &req.ellipsoids[range.start * ppp..range.end * ppp];
        if let Some(share) = req.filled_share {
            // Only classified (the hull probe's cells): every part on its own, coverage only.
            let (maps, scorer) = (&job.frame.maps, &mut self.scorer);
            let mut classify = |w: &WireEllipsoid| w.to_ellipsoid().map(|e| scorer.classify_part(maps, &e, share));
            self.out_parts.extend(ellipsoids.iter().map(|w| classify(w).unwrap_or_default()));
            return;
        }
        for particle in ellipsoids.chunks_exact(ppp) {
            self.parts.clear();
            self.parts.extend_from_slice(&job.shared);
            self.valid.clear();
            for w in particle {
                match w.to_ellipsoid() {
                    Some(e) => {
                        self.parts.push(e);
                        self.valid.push(true);
                    }
                    None => self.valid.push(false),
                }
            }
            self.counts.clear();
            self.counts.resize(self.parts.len(), PartCounts::default());
            let cover_only = own_cover_only(&self.valid, req.cover_only);
            let body = self.scorer.score_particle_in_context(
                &job.frame.maps,
                &self.parts,
                context,
                occlusion,
                cover_only,
                &mut self.counts,
            );
            // Invalid ellipsoids (NaN, non-positive axes) count as not projected.
            let mut k = context;
            for &ok in &self.valid {
                if ok {
                    self.out_parts.push(self.counts[k]);
                    k += 1;
                } else {
                    self.out_parts.push(PartCounts::default());
                }
            }
            if occlusion {
                let valid = job.shared_valid && self.valid.iter().all(|&v| v);
                self.out_bodies.push(if valid { body } else { BodyCounts::default() });
            }
        }
    }
}

/// The request's coverage-only bits over a particle's valid own parts (an invalid part is not
/// among the scored parts, so the bits after it move down).
fn own_cover_only(valid: &[bool], cover_only: u16) -> u16 {
    if cover_only == 0 || valid.iter().all(|&v| v) {
        return cover_only;
    }
    let mut out = 0;
    let mut k = 0;
    for (i, &ok) in valid.iter().enumerate() {
        if ok {
            out |= ((cover_only >> i) & 1) << k;
            k += 1;
        }
    }
    out
}

/// The helper thread: offered each job, it scores chunks until none are left.
#[derive(Debug)]
pub(crate) struct Helper {
    slot: Arc<Slot>,
    thread: Option<JoinHandle<()>>,
}

#[derive(Debug, Default)]
struct Slot {
    state: Mutex<SlotState>,
    wake: Condvar,
}

#[derive(Debug, Default)]
struct SlotState {
    job: Option<Arc<Job>>,
    offered: u64,
    stop: bool,
}

impl Helper {
    /// Starts a helper scoring with a copy of `worker`, at idle priority with `idle`; None where
    /// its thread cannot be put there (it would compete with the scoring threads, which is slower).
    pub(crate) fn start(worker: &Worker, idle: bool) -> Option<Self> {
        let slot = Arc::new(Slot::default());
        let (s, mut worker) = (slot.clone(), worker.clone());
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let thread = std::thread::Builder::new()
            .name("ww-score-helper".into())
            .spawn(move || {
                let ready = !idle || idle_priority();
                let _ = ready_tx.send(ready);
                if ready {
                    help(&s, &mut worker);
                }
            })
            .ok()?;
        if ready_rx.recv().unwrap_or(false) {
            Some(Self { slot, thread: Some(thread) })
        } else {
            let _ = thread.join();
            None
        }
    }

    /// Lets the helper take chunks of `job`.
    pub(crate) fn offer(&self, job: &Arc<Job>) {
        let mut s = self.slot.state.lock().unwrap_or_else(PoisonError::into_inner);
        s.job = Some(job.clone());
        s.offered += 1;
        self.slot.wake.notify_one();
    }

    /// Takes back the job (its frame is no longer held for the helper).
    pub(crate) fn withdraw(&self) {
        self.slot.state.lock().unwrap_or_else(PoisonError::into_inner).job = None;
    }
}

impl Drop for Helper {
    fn drop(&mut self) {
        {
            let mut s = self.slot.state.lock().unwrap_or_else(PoisonError::into_inner);
            s.stop = true;
            s.job = None;
            self.slot.wake.notify_one();
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The helper's loop: each job offered, chunk by chunk, until told to stop.
fn help(slot: &Slot, worker: &mut Worker) {
    let mut seen = 0;
    loop {
        let job = {
            let guard = slot.state.lock().unwrap_or_else(PoisonError::into_inner);
            let s =
                slot.wake.wait_while(guard, |s| !s.stop && s.offered == seen).unwrap_or_else(PoisonError::into_inner);
            if s.stop {
                return;
            }
            seen = s.offered;
            s.job.clone()
        };
        let Some(job) = job else { continue };
        while let Some(c) = job.claim() {
            worker.score(&job, c);
            job.store(c, worker, true);
        }
    }
}

/// Puts the calling thread at `SCHED_IDLE`: it runs only on a core nothing else wants.
#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
pub(crate) fn idle_priority() -> bool {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: `param` is a valid sched_param for the call's duration; pid 0 is the calling
    // thread, whose policy alone changes.
    unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) == 0 }
}

#[cfg(not(target_os = "linux"))]
pub(crate) fn idle_priority() -> bool {
    false
}
