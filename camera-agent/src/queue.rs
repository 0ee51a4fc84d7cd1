//! A bounded queue of raw frames between the source and the frame loop: when it is full the
//! oldest frame is dropped (and counted), so an overloaded agent works on recent frames. It
//! also keeps the pixel buffers of frames that were processed or dropped, for the source to
//! decode the next frames into (a frame is some 0.9 MB; allocating it anew every frame cost
//! page faults).

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

use ww_model::wire::RawFrame;

/// The queue.
#[derive(Debug)]
pub struct FrameQueue {
    frames: Mutex<VecDeque<RawFrame>>,
    ready: Condvar,
    capacity: usize,
    dropped: AtomicU64,
    spare: Mutex<Vec<Vec<u8>>>,
}

impl FrameQueue {
    /// A queue holding at most `capacity` frames.
    pub fn new(capacity: usize) -> Self {
        Self {
            frames: Mutex::new(VecDeque::with_capacity(capacity + 1)),
            ready: Condvar::new(),
            capacity: capacity.max(1),
            dropped: AtomicU64::new(0),
            spare: Mutex::new(Vec::new()),
        }
    }

    /// Adds a frame, dropping the oldest when full.
    pub fn push(&self, frame: RawFrame) {
        let mut q = self.frames.lock().unwrap_or_else(|e| e.into_inner());
        q.push_back(frame);
        while q.len() > self.capacity {
            if let Some(old) = q.pop_front() {
                // `spare` is only ever locked alone or after `frames`: no lock-order cycle.
                self.recycle(old.pixels);
            }
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
        drop(q);
        self.ready.notify_one();
    }

    /// A buffer to decode the next frame into (a recycled one when there is one).
    pub fn spare_buffer(&self) -> Vec<u8> {
        self.spare.lock().unwrap_or_else(|e| e.into_inner()).pop().unwrap_or_default()
    }

    /// Keeps a frame's pixel buffer for [`Self::spare_buffer`] (a few at most).
    pub fn recycle(&self, buffer: Vec<u8>) {
        let mut spare = self.spare.lock().unwrap_or_else(|e| e.into_inner());
        if spare.len() <= self.capacity {
            spare.push(buffer);
        }
    }

    /// The oldest waiting frame, waiting at most `timeout` for one.
    pub fn pop(&self, timeout: Duration) -> Option<RawFrame> {
        let q = self.frames.lock().unwrap_or_else(|e| e.into_inner());
        let (mut q, _) = self.ready.wait_timeout_while(q, timeout, |q| q.is_empty()).unwrap_or_else(|e| e.into_inner());
        q.pop_front()
    }

    /// Frames dropped so far.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ww_model::wire::PixelFormat;

    #[test]
    fn overload_drops_the_oldest_and_counts() {
        let q = FrameQueue::new(2);
        for i in 0..5 {
            q.push(RawFrame::new(i, 0, 1, 1, PixelFormat::Gray8, vec![0]));
        }
        assert_eq!(q.dropped(), 3);
        assert_eq!(q.pop(Duration::ZERO).map(|f| f.frame_index), Some(3));
        assert_eq!(q.pop(Duration::ZERO).map(|f| f.frame_index), Some(4));
        assert!(q.pop(Duration::from_millis(1)).is_none());
    }

    #[test]
    fn buffers_of_dropped_and_recycled_frames_come_back() {
        let q = FrameQueue::new(1);
        assert_eq!(q.spare_buffer().capacity(), 0, "none kept yet");
        q.push(RawFrame::new(0, 0, 1, 1, PixelFormat::Gray8, Vec::with_capacity(100)));
        q.push(RawFrame::new(1, 0, 1, 1, PixelFormat::Gray8, vec![0]));
        assert_eq!(q.dropped(), 1);
        assert_eq!(q.spare_buffer().capacity(), 100, "the dropped frame's buffer");
        let f = q.pop(Duration::ZERO).unwrap();
        let ptr = f.pixels.as_ptr();
        q.recycle(f.pixels);
        let back = q.spare_buffer();
        assert_eq!(back.as_ptr(), ptr);
        // At most capacity + 1 kept.
        for _ in 0..5 {
            q.recycle(vec![0; 8]);
        }
        assert_eq!(q.spare.lock().unwrap().len(), 2);
    }
}
