//! What can go wrong with a plugin, in words a user can act on.

use thiserror::Error;

/// A plugin that cannot be loaded, started or run.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum PluginError {
    /// The bytes are not a WebAssembly module.
    #[error("not a WebAssembly module: {message}")]
    NotWasm {
        /// What the validator said.
        message: String,
    },
    /// The module speaks another ABI version.
    #[error(
        "plugin ABI version {found} is not supported: this host speaks version {expected} (rebuild the plugin against ww-plugin-guest {expected})"
    )]
    AbiMismatch {
        /// Version in the plugin.
        found: u32,
        /// Version of this host.
        expected: u32,
    },
    /// An export is missing or has the wrong signature.
    #[error("the plugin lacks the export {name} ({detail}); is it built with ww_plugin_guest::export_plugin!?")]
    MissingExport {
        /// The export.
        name: &'static str,
        /// What was found instead.
        detail: String,
    },
    /// The plugin refused its parameters or frame size.
    #[error("the plugin refused to start: {message}")]
    Init {
        /// The plugin's message (and parameter).
        message: String,
    },
    /// A parameter the plugin does not declare.
    #[error("unknown parameter {key:?}; {plugin} takes: {known}")]
    UnknownParam {
        /// The parameter given.
        key: String,
        /// The plugin's name.
        plugin: String,
        /// The parameters it declares.
        known: String,
    },
    /// The plugin trapped (a bug in the plugin: out-of-bounds access, panic, ...).
    #[error("the plugin trapped: {message}")]
    Trap {
        /// The trap.
        message: String,
    },
    /// The plugin ran past its per-call deadline.
    #[error("the plugin did not finish within {budget_ms} ms and was stopped")]
    Timeout {
        /// The budget.
        budget_ms: u64,
    },
    /// The plugin asked for more memory than allowed.
    #[error("the plugin asked for more than its {limit_mib} MiB of memory and was stopped")]
    MemoryLimit {
        /// The cap.
        limit_mib: u64,
    },
    /// The plugin returned an output outside its memory or of the wrong size.
    #[error("the plugin returned a bad output: {message}")]
    BadOutput {
        /// What was wrong.
        message: String,
    },
    /// The frame does not fit the plugin's configured size.
    #[error("frame of {got} bytes, the plugin was started for {expected}")]
    FrameSize {
        /// Bytes given.
        got: usize,
        /// Bytes expected.
        expected: usize,
    },
    /// The engine could not be created (host problem).
    #[error("wasm engine: {message}")]
    Engine {
        /// What wasmtime said.
        message: String,
    },
}

impl PluginError {
    /// Whether this is a run-time fault of a running plugin (stop it and fall back), as opposed
    /// to a refusal at load.
    pub fn is_fault(&self) -> bool {
        matches!(
            self,
            PluginError::Trap { .. }
                | PluginError::Timeout { .. }
                | PluginError::MemoryLimit { .. }
                | PluginError::BadOutput { .. }
        )
    }
}
