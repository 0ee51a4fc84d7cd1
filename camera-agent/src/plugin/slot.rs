//! The agent's running feature stage: the active plugin, the last good one to fall back to,
//! hot swaps between frames, and faults reported, never propagated.
//!
//! A swap is prepared while the old plugin serves (compiled and started on the caller's
//! thread, see [`Candidate::prepare`]), tried on the last frame, and installed between frames;
//! the new plugin starts with fresh state. A plugin that traps, overruns its deadline, exceeds
//! its memory or returns a bad output is stopped: the slot goes back to the previous good
//! plugin (or restarts this one fresh if there is none), and that frame's feature image is
//! empty.

use std::sync::Arc;

use super::PluginError;
use super::engine::{PluginCode, PluginEngine, PluginInfo};
use super::instance::PluginInstance;

/// After this many faults in a row without a good frame, the stage stops running plugins.
pub const MAX_CONSECUTIVE_FAULTS: u32 = 5;

/// The shape of frames a stage processes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StageConfig {
    /// Undistorted frame width.
    pub width: u32,
    /// Undistorted frame height.
    pub height: u32,
    /// Channels (3 for RGB).
    pub channels: u32,
    /// `key=value` lines for the plugin.
    pub params: Vec<u8>,
}

/// A plugin started and ready to take over (prepared off the frame path).
#[derive(Debug)]
pub struct Candidate {
    code: Arc<PluginCode>,
    params: Vec<u8>,
    instance: PluginInstance,
}

impl Candidate {
    /// Starts `code` for `config` (instantiation and init; the frame loop keeps running). The
    /// parameters in `config` are this plugin's own.
    pub fn prepare(engine: &PluginEngine, code: Arc<PluginCode>, config: &StageConfig) -> Result<Self, PluginError> {
        let instance =
            PluginInstance::start(engine, &code, config.width, config.height, config.channels, &config.params)?;
        Ok(Self { code, params: config.params.clone(), instance })
    }

    /// The candidate's metadata.
    pub fn info(&self) -> &PluginInfo {
        &self.code.info
    }
}

/// What happened to one frame.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FrameOutcome {
    /// The plugin produced the feature image.
    Ok,
    /// The plugin faulted; the image is empty; the stage now runs `now_running`.
    Fault {
        /// The fault.
        error: PluginError,
        /// The plugin that faulted.
        faulted: String,
        /// The plugin the stage runs from the next frame (None: stopped).
        now_running: Option<String>,
    },
    /// The stage is stopped after repeated faults; the image is empty.
    Stopped,
}

/// What a swap did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SwapReport {
    /// The plugin that was running.
    pub previous: PluginInfo,
    /// The plugin now running.
    pub current: PluginInfo,
    /// Whether it was tried on a frame first.
    pub smoke_tested: bool,
}

/// The running stage.
#[derive(Debug)]
pub struct PluginSlot {
    engine: Arc<PluginEngine>,
    config: StageConfig,
    code: Arc<PluginCode>,
    instance: Option<PluginInstance>,
    fallback: Option<(Arc<PluginCode>, Vec<u8>)>,
    last_frame: Vec<u8>,
    consecutive_faults: u32,
    /// Faults seen since the start.
    pub faults_total: u64,
}

impl PluginSlot {
    /// Starts the stage with `code`.
    pub fn new(engine: Arc<PluginEngine>, code: Arc<PluginCode>, config: StageConfig) -> Result<Self, PluginError> {
        let instance =
            PluginInstance::start(&engine, &code, config.width, config.height, config.channels, &config.params)?;
        Ok(Self {
            engine,
            config,
            code,
            instance: Some(instance),
            fallback: None,
            last_frame: Vec::new(),
            consecutive_faults: 0,
            faults_total: 0,
        })
    }

    /// The running plugin's metadata.
    pub fn info(&self) -> &PluginInfo {
        &self.code.info
    }

    /// The frame shape and the running plugin's parameters.
    pub fn config(&self) -> &StageConfig {
        &self.config
    }

    /// The engine (to prepare candidates).
    pub fn engine(&self) -> &Arc<PluginEngine> {
        &self.engine
    }

    /// Whether the stage stopped after repeated faults.
    pub fn is_stopped(&self) -> bool {
        self.instance.is_none()
    }

    /// Runs one frame into `out` (`width * height` bytes; zeros when the plugin faults).
    pub fn process(&mut self, frame: &[u8], out: &mut [u8]) -> FrameOutcome {
        let Some(instance) = self.instance.as_mut() else {
            out.fill(0);
            return FrameOutcome::Stopped;
        };
        match instance.process(frame) {
            Ok(feature) if feature.len() == out.len() => {
                out.copy_from_slice(feature);
                self.consecutive_faults = 0;
                self.last_frame.clear();
                self.last_frame.extend_from_slice(frame);
                FrameOutcome::Ok
            }
            Ok(feature) => {
                let error = PluginError::BadOutput {
                    message: format!("{} bytes for a {} byte image", feature.len(), out.len()),
                };
                out.fill(0);
                self.recover(error)
            }
            Err(PluginError::FrameSize { got, expected }) => {
                // The frame is wrong, not the plugin: nothing to recover.
                out.fill(0);
                FrameOutcome::Fault {
                    error: PluginError::FrameSize { got, expected },
                    faulted: self.code.info.name.clone(),
                    now_running: Some(self.code.info.name.clone()),
                }
            }
            Err(error) => {
                out.fill(0);
                self.recover(error)
            }
        }
    }

    /// Stops the faulted instance and starts the previous good plugin, or this one afresh.
    fn recover(&mut self, error: PluginError) -> FrameOutcome {
        let faulted = self.code.info.name.clone();
        self.faults_total += 1;
        self.consecutive_faults += 1;
        self.instance = None;
        if self.consecutive_faults >= MAX_CONSECUTIVE_FAULTS {
            return FrameOutcome::Fault { error, faulted, now_running: None };
        }
        if let Some((previous, params)) = self.fallback.take() {
            self.code = previous;
            self.config.params = params;
        }
        let c = &self.config;
        self.instance = PluginInstance::start(&self.engine, &self.code, c.width, c.height, c.channels, &c.params).ok();
        let now_running = self.instance.as_ref().map(|_| self.code.info.name.clone());
        FrameOutcome::Fault { error, faulted, now_running }
    }

    /// Installs a prepared candidate between frames after trying it on the last frame. On any
    /// failure the old plugin keeps running and the error says why.
    pub fn swap(&mut self, mut candidate: Candidate) -> Result<SwapReport, PluginError> {
        let smoke_tested = !self.last_frame.is_empty();
        if smoke_tested {
            let feature = candidate.instance.process(&self.last_frame)?;
            let pixels = self.config.width as usize * self.config.height as usize;
            if feature.len() != pixels {
                return Err(PluginError::BadOutput {
                    message: format!("{} bytes for a {pixels} byte image", feature.len()),
                });
            }
            // The trial frame is part of the new plugin's history; start it clean instead.
            let c = &self.config;
            candidate.instance =
                PluginInstance::start(&self.engine, &candidate.code, c.width, c.height, c.channels, &candidate.params)?;
        }
        let previous = std::mem::replace(&mut self.code, candidate.code);
        let previous_params = std::mem::replace(&mut self.config.params, candidate.params);
        let report = SwapReport { previous: previous.info.clone(), current: self.code.info.clone(), smoke_tested };
        self.fallback = Some((previous, previous_params));
        self.instance = Some(candidate.instance);
        self.consecutive_faults = 0;
        Ok(report)
    }
}
