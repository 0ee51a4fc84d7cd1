//! A bounded queue of raw frames between the source and the frame loop: when it is full the
//! oldest frame is dropped (and counted), so an overloaded agent works on recent frames.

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
}

impl FrameQueue {
    /// A queue holding at most `capacity` frames.
    pub fn new(capacity: usize) -> Self {
        Self {
            frames: Mutex::new(VecDeque::with_capacity(capacity + 1)),
            ready: Condvar::new(),
            capacity: capacity.max(1),
            dropped: AtomicU64::new(0),
        }
    }

    /// Adds a frame, dropping the oldest when full.
    pub fn push(&self, frame: RawFrame) {
        let mut q = self.frames.lock().unwrap_or_else(|e| e.into_inner());
        q.push_back(frame);
        while q.len() > self.capacity {
            q.pop_front();
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
        drop(q);
        self.ready.notify_one();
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
}
