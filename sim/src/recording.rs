//! Booth frames rendered ahead and replayed: the synthetic cameras' footage.
//!
//! A real booth's cameras expose and deliver frames on their own hardware; the synthetic booth
//! traces them on the CPU the agents and the tracker run on (in `ww demo`, about a third of
//! it). A recording renders the frames before publishing starts and keeps each camera frame as
//! the runs of pixels where the person or its shadow changed the lit booth. Replaying one is a
//! copy of the lit booth, of those runs, and the sensor's flicker and noise, which depend only
//! on the seed, camera and frame: the bytes are the ones [`Sim::render`] gives.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::{Sim, SimScratch};

/// One camera frame before the sensor, as the pixels that differ from the lit booth.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
struct SparseFrame {
    /// Runs of changed pixels: first pixel index and length, in pixel order.
    runs: Vec<[u32; 2]>,
    /// The runs' RGB bytes, one after the other.
    rgb: Vec<u8>,
}

impl SparseFrame {
    /// The runs where `scene` (RGB) differs from `lit` (RGB, the same size).
    fn diff(lit: &[u8], scene: &[u8]) -> Self {
        let mut frame = Self::default();
        let mut open: Option<u32> = None;
        for (i, (l, s)) in lit.chunks_exact(3).zip(scene.chunks_exact(3)).enumerate() {
            // Frames are at most 8192 pixels a side (the booth check), so indices fit u32.
            let i = i as u32;
            match (l == s, open) {
                (false, None) => open = Some(i),
                (true, Some(start)) => {
                    frame.runs.push([start, i - start]);
                    open = None;
                }
                _ => {}
            }
        }
        if let Some(start) = open {
            frame.runs.push([start, (lit.len() / 3) as u32 - start]);
        }
        frame.runs.shrink_to_fit();
        // Kept for the whole run: sized once, exactly.
        frame.rgb.reserve_exact(frame.runs.iter().map(|&[_, len]| len as usize * 3).sum());
        for &[start, len] in &frame.runs {
            let (a, b) = (start as usize * 3, (start + len) as usize * 3);
            frame.rgb.extend_from_slice(&scene[a..b]);
        }
        frame
    }

    /// Writes the frame over `out`, which holds the lit booth.
    fn apply(&self, out: &mut [u8]) {
        let mut at = 0;
        for &[start, len] in &self.runs {
            let (a, n) = (start as usize * 3, len as usize * 3);
            out[a..a + n].copy_from_slice(&self.rgb[at..at + n]);
            at += n;
        }
    }

    fn bytes(&self) -> usize {
        self.runs.len() * 8 + self.rgb.len()
    }
}

/// Scene frames `0..` of every camera, rendered ahead; a frame not recorded (past the end, or
/// past the memory budget) is rendered when it is wanted.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Per scene frame, every camera's frame (in booth order), or `None`.
    frames: Vec<Option<Vec<SparseFrame>>>,
}

/// What [`Sim::record`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordReport {
    /// Scene frames recorded (every camera's).
    pub frames: u64,
    /// Memory the recording holds, bytes.
    pub bytes: usize,
    /// Wall time, s.
    pub elapsed_s: f64,
}

impl Recording {
    /// Scene frames recorded.
    pub fn frames(&self) -> u64 {
        self.frames.iter().filter(|f| f.is_some()).count() as u64
    }

    fn get(&self, frame: u64, camera: usize) -> Option<&SparseFrame> {
        self.frames.get(usize::try_from(frame).ok()?)?.as_ref()?.get(camera)
    }
}

impl Sim {
    /// Renders scene frames `0..count` (at most the scenario's) of every camera on `threads`
    /// threads, keeping at most about `max_bytes`, until `stop` is set. `progress` is called
    /// about once a second with the frames done and the frames wanted.
    pub fn record(
        &self,
        count: u64,
        threads: usize,
        max_bytes: usize,
        stop: &AtomicBool,
        mut progress: impl FnMut(u64, u64),
    ) -> (Recording, RecordReport) {
        let start = Instant::now();
        let count = count.min(self.frame_count());
        let cameras = self.camera_names().len();
        let mut recording = Recording { frames: vec![None; count as usize] };
        let next = AtomicU64::new(0);
        // Counted by the workers before they take the next frame, so a budget spent stops each
        // of them at once.
        let spent = AtomicUsize::new(0);
        let (tx, rx) = mpsc::channel::<(u64, Vec<SparseFrame>)>();
        std::thread::scope(|s| {
            for _ in 0..threads.max(1) {
                let (tx, next, spent) = (tx.clone(), &next, &spent);
                s.spawn(move || {
                    let mut scratch = SimScratch::default();
                    let mut outs: Vec<Vec<u8>> = (0..cameras)
                        .map(|cam| {
                            let (w, h) = self.frame_size(cam);
                            vec![0u8; w * h * 3]
                        })
                        .collect();
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= count || spent.load(Ordering::Relaxed) >= max_bytes || stop.load(Ordering::Relaxed) {
                            return;
                        }
                        self.build_person(k, true, &mut scratch);
                        let frames = outs
                            .iter_mut()
                            .enumerate()
                            .map(|(cam, out)| {
                                self.renderer.render_scene(cam, &scratch.prims, &mut scratch.render, out);
                                SparseFrame::diff(self.renderer.lit_booth(cam), out)
                            })
                            .collect::<Vec<_>>();
                        spent.fetch_add(frames.iter().map(SparseFrame::bytes).sum(), Ordering::Relaxed);
                        if tx.send((k, frames)).is_err() {
                            return;
                        }
                    }
                });
            }
            drop(tx);
            let (mut done, mut last) = (0u64, Instant::now());
            for (k, frames) in rx {
                recording.frames[k as usize] = Some(frames);
                done += 1;
                if last.elapsed() >= Duration::from_secs(1) {
                    progress(done, count);
                    last = Instant::now();
                }
            }
        });
        let report = RecordReport {
            frames: recording.frames(),
            bytes: spent.into_inner(),
            elapsed_s: start.elapsed().as_secs_f64(),
        };
        (recording, report)
    }

    /// Camera `camera`'s frame `frame` (`None`: the empty booth) into `out`: replayed from
    /// `recording` when it holds the frame, rendered otherwise. The same bytes either way.
    pub fn frame_into(
        &self,
        recording: &Recording,
        camera: usize,
        frame: Option<u64>,
        scratch: &mut SimScratch,
        out: &mut [u8],
    ) {
        match frame.and_then(|k| Some((k, recording.get(k, camera)?))) {
            Some((k, sparse)) => {
                out.copy_from_slice(self.renderer.lit_booth(camera));
                sparse.apply(out);
                self.renderer.sensor(camera, k, out);
            }
            // Not recorded, or the empty booth (nothing to trace there).
            None => {
                self.render(camera, frame.unwrap_or(0), frame.is_some(), scratch, out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sim(name: &str) -> Sim {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../config");
        let booth = ww_model::config::Booth::load(std::path::Path::new(&format!("{root}/booth.toml"))).unwrap();
        Sim::load(&booth, std::path::Path::new(&format!("{root}/scenarios/{name}.toml"))).unwrap()
    }

    #[test]
    fn a_replayed_frame_is_the_rendered_frame() {
        let sim = sim("mocap-punch");
        let (recording, report) = sim.record(6, 2, usize::MAX, &AtomicBool::new(false), |_, _| {});
        assert_eq!(report.frames, 6);
        let mut scratch = SimScratch::default();
        for cam in 0..sim.camera_names().len() {
            let (w, h) = sim.frame_size(cam);
            let (mut rendered, mut replayed) = (vec![0u8; w * h * 3], vec![1u8; w * h * 3]);
            // Recorded frames, one past the recording (rendered), and the empty booth.
            for frame in [Some(0), Some(5), Some(6), None] {
                sim.render(cam, frame.unwrap_or(0), frame.is_some(), &mut scratch, &mut rendered);
                sim.frame_into(&recording, cam, frame, &mut scratch, &mut replayed);
                assert!(rendered == replayed, "camera {cam} frame {frame:?} differs");
            }
        }
        // The person changes some of the frame, not all of it: the recording is sparse.
        let (w, h) = sim.frame_size(0);
        let per_frame = report.bytes as f64 / (6.0 * sim.camera_names().len() as f64);
        assert!(per_frame > 1000.0 && per_frame < (w * h * 3) as f64 * 0.5, "{per_frame} bytes a camera frame");
    }

    #[test]
    fn the_memory_budget_stops_the_recording_and_the_rest_is_rendered() {
        let sim = sim("gestures");
        let (recording, report) = sim.record(40, 1, 1, &AtomicBool::new(false), |_, _| {});
        assert_eq!(report.frames, 1, "one thread stops after the first frame over the budget");
        assert_eq!(recording.frames(), 1);
        let (w, h) = sim.frame_size(1);
        let (mut rendered, mut replayed) = (vec![0u8; w * h * 3], vec![0u8; w * h * 3]);
        let mut scratch = SimScratch::default();
        sim.render(1, 30, true, &mut scratch, &mut rendered);
        sim.frame_into(&recording, 1, Some(30), &mut scratch, &mut replayed);
        assert!(rendered == replayed);
    }

    #[test]
    fn runs_cover_changes_at_both_ends() {
        let lit = [0u8; 12];
        let scene = [9, 9, 9, 0, 0, 0, 0, 0, 0, 7, 0, 0];
        let sparse = SparseFrame::diff(&lit, &scene);
        assert_eq!(sparse.runs, vec![[0, 1], [3, 1]]);
        let mut out = lit;
        sparse.apply(&mut out);
        assert_eq!(out, scene);
    }
}
