//! ww-camera-agent: one camera's node. Frame sources, undistortion, the wasmtime feature-plugin
//! host and (issue 5) the scoring service.

pub mod plugin;
