//! ww-model: the shared vocabulary of the Watching Window booth.
//!
//! - [`camera`]: Willson's Tsai camera model (dpx = dpy = 1), the pinhole image every later stage
//!   works in, the undistortion remap table, N-view triangulation.
//! - [`quadric`]: ellipsoids as quadrics, eq. 18 transforms, outline conics and their pixel spans.
//! - [`body`]: the upper-body model (sizes, pose, forward kinematics, joint limits).
//! - [`quat`]: quaternion helpers of the transition function.
//! - [`config`]: the booth file, config/booth.toml, parsed and validated.
//! - [`rng`]: a seeded generator shared by the sim and the tracker; [`stats`]: quantiles.
//! - [`keys`]: every Zenoh key expression; [`wire`]: versioned postcard payloads.
//! - [`fuzz`]: bounded fuzzing (mutations, a runner, the decoders' properties).
//!
//! Frames and units are in the names: `camera_from_world`, `_mm`, `_px`, `_rad`.

pub mod body;
pub mod camera;
pub mod config;
pub mod fuzz;
pub mod keys;
pub mod quadric;
pub mod quat;
pub mod rng;
pub mod stats;
pub mod wire;
