//! ww-camera-agent: frame sources, undistortion, the wasmtime feature-plugin host and the scoring service. Not implemented yet: issues 4 and 5.
