//! The feature-plugin host (DESIGN.md section 6): WebAssembly core modules run by wasmtime,
//! sandboxed (epoch deadline per frame, memory cap, checked output) and hot-swappable.
//! The ABI is documented in plugins/README.md.

mod batch;
mod engine;
mod error;
mod instance;
mod slot;
#[cfg(test)]
mod tests;

pub use batch::{BatchError, BatchReport, png_files, run_sequence};
pub use engine::{ABI_VERSION, Limits, ParamDoc, PluginCode, PluginEngine, PluginInfo};
pub use error::PluginError;
pub use instance::PluginInstance;
pub use slot::{Candidate, FrameOutcome, MAX_CONSECUTIVE_FAULTS, PluginSlot, StageConfig, SwapReport};

/// The plugins shipped in plugins/dist, built from plugins/ (plugins/build.sh).
pub mod shipped {
    /// The extended motion feature.
    pub const MOTION_EDGE: &[u8] = include_bytes!("../../../plugins/dist/motion-edge.wasm");
    /// The parallel-lines feature.
    pub const HOUGH_LINES: &[u8] = include_bytes!("../../../plugins/dist/hough-lines.wasm");
    /// The statistical background model.
    pub const SILHOUETTE: &[u8] = include_bytes!("../../../plugins/dist/silhouette.wasm");

    /// Every shipped plugin, by name.
    pub const ALL: [(&str, &[u8]); 3] =
        [("motion-edge", MOTION_EDGE), ("hough-lines", HOUGH_LINES), ("silhouette", SILHOUETTE)];

    /// A shipped plugin by name.
    pub fn by_name(name: &str) -> Option<&'static [u8]> {
        ALL.iter().find(|(n, _)| *n == name).map(|&(_, wasm)| wasm)
    }
}
