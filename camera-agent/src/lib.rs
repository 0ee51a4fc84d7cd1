//! ww-camera-agent: one camera's node (`ww agent`).
//!
//! Frames come from a [`source`] into a bounded [`queue`]; the [`pipeline`] undistorts each with
//! the camera's table, runs the [`plugin`] (sandboxed wasm, hot-swappable), builds the scoring
//! maps and keeps the frame in a short ring; the [`service`] scores the tracker's particles
//! against a frame of the ring, in chunks that an idle-priority helper thread shares; [`node`] wires it all to Zenoh.

pub mod bench;
pub mod fuzz;
mod helper;
pub mod node;
pub mod pipeline;
pub mod plugin;
pub mod queue;
pub mod service;
pub mod source;
mod v4l2;
