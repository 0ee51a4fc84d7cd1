//! Cameras: Willson's Tsai model, its pinhole image, the undistortion table, triangulation.

mod pinhole;
mod ray;
mod remap;
mod summary;
mod triangulate;
mod tsai;

#[cfg(test)]
pub(crate) mod tests;

pub use pinhole::{PinholeCamera, UndistortedView};
pub use ray::Ray;
pub use remap::{RemapError, RemapTable};
pub use summary::{CameraSummary, UP_REFERENCE_MM};
pub use triangulate::{TriangulateError, midpoint, triangulate};
pub use tsai::{TsaiCamera, distort_sensor};
