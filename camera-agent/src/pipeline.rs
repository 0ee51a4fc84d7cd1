//! What an agent does with each frame: undistort it with the camera's table, run the feature
//! plugin, build the scoring maps, keep it in a short ring by frame index. No zenoh here, so it
//! is tested directly; buffers are recycled from frames that leave the ring.

use std::collections::VecDeque;
use std::sync::Arc;

use thiserror::Error;
use ww_model::camera::{PinholeCamera, RemapTable, TsaiCamera};
use ww_model::wire::{FrameSelector, PixelFormat, RawFrame, ScoreError};
use ww_scoring::FeatureMaps;

use crate::plugin::{FrameOutcome, PluginCode, PluginEngine, PluginError, PluginSlot, StageConfig};

/// A frame that cannot be processed.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum FrameError {
    /// Its size is not the camera's.
    #[error("frame {index} is {got_width}x{got_height}, camera {camera} takes {want_width}x{want_height}")]
    Size {
        /// Frame index.
        index: u64,
        /// The camera.
        camera: String,
        /// Width received.
        got_width: u32,
        /// Height received.
        got_height: u32,
        /// Width expected.
        want_width: u32,
        /// Height expected.
        want_height: u32,
    },
    /// Its pixel buffer does not match its size and format.
    #[error("frame {index}: {message}")]
    Pixels {
        /// Frame index.
        index: u64,
        /// What the remap said.
        message: String,
    },
}

/// One processed frame, as the scoring service sees it.
#[derive(Debug, Clone)]
pub struct ProcessedFrame {
    /// Frame index.
    pub index: u64,
    /// Capture time, microseconds since the Unix epoch.
    pub capture_time_us: u64,
    /// The feature image (0 or 255 per undistorted pixel).
    pub feature: Vec<u8>,
    /// Its scoring maps.
    pub maps: FeatureMaps,
}

/// The recent processed frames, oldest first.
#[derive(Debug)]
pub struct Ring {
    frames: VecDeque<Arc<ProcessedFrame>>,
    capacity: usize,
}

impl Ring {
    /// A ring of `capacity` frames.
    pub fn new(capacity: usize) -> Self {
        Self { frames: VecDeque::with_capacity(capacity + 1), capacity: capacity.max(1) }
    }

    /// Adds the newest frame; returns the one that fell out.
    pub fn push(&mut self, frame: Arc<ProcessedFrame>) -> Option<Arc<ProcessedFrame>> {
        self.frames.push_back(frame);
        if self.frames.len() > self.capacity { self.frames.pop_front() } else { None }
    }

    /// The frame a request names.
    pub fn get(&self, selector: FrameSelector) -> Result<Arc<ProcessedFrame>, ScoreError> {
        let newest = self.frames.back().ok_or(ScoreError::NoFrameYet)?;
        match selector {
            FrameSelector::Latest => Ok(newest.clone()),
            FrameSelector::Index(i) => {
                self.frames.iter().rev().find(|f| f.index == i).cloned().ok_or(ScoreError::FrameNotAvailable {
                    requested: i,
                    oldest: self.frames.front().map(|f| f.index),
                    newest: Some(newest.index),
                })
            }
        }
    }

    /// Index of the newest frame.
    pub fn newest(&self) -> Option<u64> {
        self.frames.back().map(|f| f.index)
    }
}

/// Undistortion, plugin and maps for one camera.
#[derive(Debug)]
pub struct Pipeline {
    camera: TsaiCamera,
    view: PinholeCamera,
    remap: RemapTable,
    stage: PluginSlot,
    grey_undistorted: Vec<u8>,
    undistorted: Vec<u8>,
    maps_params: (u16, f32),
    pool: Vec<ProcessedFrame>,
}

impl Pipeline {
    /// A pipeline for `camera` (its pinhole `view`) with the plugin `code`; `maps_params` are
    /// the distance cap (px) and the edge tolerance (px) of the scoring maps.
    pub fn new(
        camera: &TsaiCamera,
        view: PinholeCamera,
        engine: Arc<PluginEngine>,
        code: Arc<PluginCode>,
        params: Vec<u8>,
        maps_params: (u16, f32),
    ) -> Result<Self, PluginError> {
        let remap = RemapTable::new(camera, &view);
        let config = StageConfig { width: view.width_px, height: view.height_px, channels: 3, params };
        let stage = PluginSlot::new(engine, code, config)?;
        let n = view.width_px as usize * view.height_px as usize;
        Ok(Self {
            camera: camera.clone(),
            view,
            remap,
            stage,
            grey_undistorted: vec![0; n],
            undistorted: vec![0; n * 3],
            maps_params,
            pool: Vec::new(),
        })
    }

    /// The pinhole view frames are undistorted into.
    pub fn view(&self) -> &PinholeCamera {
        &self.view
    }

    /// The feature stage (to swap plugins, read its info).
    pub fn stage(&mut self) -> &mut PluginSlot {
        &mut self.stage
    }

    /// The feature stage's current plugin.
    pub fn stage_ref(&self) -> &PluginSlot {
        &self.stage
    }

    /// The last undistorted frame (RGB), for previews.
    pub fn undistorted(&self) -> &[u8] {
        &self.undistorted
    }

    /// Gives back a frame that left the ring, to reuse its buffers.
    pub fn recycle(&mut self, frame: Arc<ProcessedFrame>) {
        if let Ok(f) = Arc::try_unwrap(frame).map_err(drop)
            && self.pool.len() < 4
        {
            self.pool.push(f);
        }
    }

    /// Processes one raw frame.
    pub fn process(&mut self, raw: &RawFrame) -> Result<(ProcessedFrame, FrameOutcome), FrameError> {
        let (w, h) = (self.camera.width_px, self.camera.height_px);
        if raw.width != w || raw.height != h {
            return Err(FrameError::Size {
                index: raw.frame_index,
                camera: self.camera.name.clone(),
                got_width: raw.width,
                got_height: raw.height,
                want_width: w,
                want_height: h,
            });
        }
        let pixels =
            |e: ww_model::camera::RemapError| FrameError::Pixels { index: raw.frame_index, message: e.to_string() };
        match raw.format {
            PixelFormat::Rgb8 => self.remap.remap(&raw.pixels, 3, &mut self.undistorted).map_err(pixels)?,
            PixelFormat::Gray8 => {
                self.remap.remap(&raw.pixels, 1, &mut self.grey_undistorted).map_err(pixels)?;
                for (rgb, &g) in self.undistorted.chunks_exact_mut(3).zip(&self.grey_undistorted) {
                    rgb.fill(g);
                }
            }
        }
        let mut frame = self.pool.pop().unwrap_or_else(|| ProcessedFrame {
            index: 0,
            capture_time_us: 0,
            feature: Vec::new(),
            maps: FeatureMaps::new(self.maps_params.0, self.maps_params.1),
        });
        frame.index = raw.frame_index;
        frame.capture_time_us = raw.capture_time_us;
        frame.feature.resize(self.view.width_px as usize * self.view.height_px as usize, 0);
        let outcome = self.stage.process(&self.undistorted, &mut frame.feature);
        frame.maps.build(&frame.feature, self.view.width_px as usize);
        Ok((frame, outcome))
    }
}
